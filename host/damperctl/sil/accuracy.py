"""float32 firmware against a float64 evaluation of the synthesized controller (issue 14, item 2).

For each firmware design: the scenario run that uses it (its ISO road; the earthquake for the
building), in process (damperctl-sil-inproc: plant, sensor noise and the float32 firmware core,
messages encoded and decoded as over LCM), with the firmware's input and command of every step
logged (--io-csv). The same sensor sequence goes through the synthesized controller (Ak, Bk, Ck,
Dk: not balanced, not modal) in float64, in its own coordinates and in the anti-windup observer
form closed on the firmware's logged command u_f32:
    v = Ck x + Dk y,   x+ = Ak x + Bk y + L (u_f32 - v)
With exact arithmetic v = u_f32 at every unsaturated step, whatever L; the loop through L keeps
the replay well posed for an unstable controller (building_bracing_lqg's Ak has spectral radius
1.0013: replayed open loop, any rounding difference grows by 1.0013^k). float32_rel_error is the
worst output's max |u_f32 - v| / max |v| over the unsaturated steps in CONTROL mode, from the
open-loop replay (x+ = Ak x + Bk y, no feedback of the firmware's command: rounding differences
accumulate, the stricter figure) where Ak is stable and nothing saturated, else from the replay
closed on the command (float32_rel_error_method says which; both are given where both apply).
The float32 firmware here is the host build of firmware/core (x86-64, no fused multiply-add); the
target build fuses a * b + c, which changes each multiply-add's rounding, not its size.
"""

from __future__ import annotations

import subprocess
import tempfile
from pathlib import Path

import numpy as np

from ..config.root import root
from . import lcmio
from .scenario import load_scenario, sim_road_args

MAX_SECONDS = 20.0  # [s] of the scenario road (the ISO roads are 60 s; 20 s hold every mode)


def design_variants():
    """{firmware design name: (Design, kind)} for every design file."""
    from ..codegen.gains import firmware_variants
    from ..synthesis.design import run_design

    out = {}
    for p in sorted((root() / "designs").glob("*.yaml")):
        d = run_design(p)
        for name, kind in firmware_variants(d.name, d.clipped):
            out[name] = (d, kind)
    return out


def scenario_run_for(name):
    """(scenario, road, case) running firmware design `name` (an ISO road where there is one): the
    `make run` scenarios first, then the sweeps' scenarios (designs only a sweep runs)."""
    files = sorted((root() / "scenarios").glob("*.yaml")) + sorted((root() / "sweeps" / "scenarios").glob("*.yaml"))
    for p in files:
        scn = load_scenario(p)
        case = next((c for c in scn.cases if c["controller"] == name), None)
        if case is None:
            continue
        road = next((r for r in scn.roads if r["type"] == "iso"), scn.roads[0])
        return scn, dict(road, duration_s=min(road["duration_s"], MAX_SECONDS)), case
    return None


def float64_reference(Kd, y, L=None, u_fb=None):
    """v[k] = Ck x + Dk y[k] in float64 with x+ = Ak x + Bk y[k] + L (u_fb[k] - v[k]) (the observer
    form closed on a given command), or x+ = Ak x + Bk y[k] when L is None (open loop)."""
    A, B, C, D = (np.asarray(m, dtype=float) for m in (Kd.A, Kd.B, Kd.C, Kd.D))
    x = np.zeros(A.shape[0])
    out = np.empty((len(y), C.shape[0]))
    for k, yk in enumerate(y):
        v = C @ x + D @ yk
        out[k] = v
        x = A @ x + B @ yk + (L @ (u_fb[k] - v) if L is not None else 0.0)
    return out


def _rel(u32, v, ok):
    return max(
        float(np.max(np.abs(u32[ok, i] - v[ok, i])) / float(np.max(np.abs(v[ok, i])))) for i in range(v.shape[1])
    )


def float32_error(name, variants=None, workdir: Path | None = None):
    """{"float32_rel_error", "steps", "saturated_steps", "scenario", "road", "case"} for one design,
    or None (constant voltage: no state-space output; no scenario runs it)."""
    from ..codegen.gains import firmware_controller

    variants = variants or design_variants()
    if name not in variants:
        return None
    d, kind = variants[name]
    if kind == "constant_voltage":
        return None
    found = scenario_run_for(name)
    if found is None:
        return None
    scn, road, case = found
    Kd, _, _, _, real = firmware_controller(d, kind)
    with tempfile.TemporaryDirectory(prefix="damperctl-acc-", dir=workdir) as td:
        io = Path(td) / "io.csv"
        subprocess.run(
            [
                lcmio.binary("sil/damperctl-sil-inproc"),
                "--plant",
                str(scn.case_plant_file(case)),
                *sim_road_args(road),
                "--rate",
                repr(scn.rate_hz),
                "--substeps",
                str(scn.substeps),
                "--controller",
                name,
                "--io-csv",
                str(io),
                "--feedback-only",  # Kd alone: without a design's preview feedforward (half_preview's)
            ],
            check=True,
            capture_output=True,
            timeout=600,
            env=lcmio.env_with_lcm_lib(),
        )
        rows = np.loadtxt(io, delimiter=",", ndmin=2)
    ny, nu = Kd.ninputs, Kd.noutputs
    k, mode, y, u32 = rows[:, 0].astype(int), rows[:, 1].astype(int), rows[:, 2 : 2 + ny], rows[:, 2 + ny : 2 + ny + nu]
    if not np.array_equal(k, np.arange(len(k))):
        raise RuntimeError(f"{name}: the firmware did not answer every sample")
    f_max = np.array(
        [
            d.plant.params.devices["hydraulic"]["u_max"] if a.kind == "hydraulic" else a.f_max
            for a in d.plant.model.actuators
        ],
        dtype=np.float32,
    ).astype(float)
    y = y.astype(np.float32).astype(float)
    v = float64_reference(Kd, y, real.L_synth, u32)
    sat = np.any(np.abs(u32) >= f_max, axis=1)
    ok = (mode == 0) & ~sat
    closed = _rel(u32, v, ok)
    out = {
        "float32_rel_error": closed,
        "float32_rel_error_method": "closed_on_command",
        "float32_rel_error_closed_on_command": closed,
        "steps": int(ok.sum()),
        "saturated_steps": int(sat.sum()),
        "scenario": scn.name,
        "road": road["id"],
        "case": case["id"],
        "order_synthesized": int(Kd.nstates),
        "synthesized_spectral_radius": float(np.max(np.abs(np.linalg.eigvals(np.asarray(Kd.A)))))
        if Kd.nstates
        else 0.0,
    }
    if out["synthesized_spectral_radius"] < 1.0 and out["saturated_steps"] == 0:
        out["float32_rel_error_open_loop"] = _rel(u32, float64_reference(Kd, y), ok)
        out["float32_rel_error"], out["float32_rel_error_method"] = out["float32_rel_error_open_loop"], "open_loop"
    return out
