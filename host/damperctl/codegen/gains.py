"""Emitters for the firmware gain headers and the simulator's plant files.

Both are deterministic for given coefficients (fixed ordering, float32 printed with 9 significant
digits, plant values with repr) and stamped with the sha256 of their inputs: the parameter file,
the design file and every module of the generator (codegen/stamp.py). codegen/generate.py decides
when they are written (the committed files are the shipped controllers).
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import numpy as np

from .stamp import input_hash  # noqa: F401  (the one stamp; re-exported for plant variants)


def _f32(v) -> str:
    s = "%.9g" % np.float32(v)
    if "e" not in s and "." not in s and "n" not in s:
        s += ".0"
    return s + "f"


def _c_array(name, values, per_line=6, ctype="float"):
    vals = [(_f32(v) if ctype == "float" else str(int(v))) for v in np.asarray(values).ravel()]
    if not vals:
        vals = ["0"]  # C forbids empty initialisers; never read (dimension 0)
    lines = [", ".join(vals[i : i + per_line]) for i in range(0, len(vals), per_line)]
    body = ",\n    ".join(lines)
    return f"static const {ctype} {name}[{max(1, len(vals))}] = {{\n    {body}\n}};\n"


def write_if_changed(path: Path, text: str) -> bool:
    """Write atomically, only when the content differs (keeps make's timestamps quiet)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    if path.exists() and path.read_text() == text:
        return False
    tmp = path.with_suffix(path.suffix + ".tmp")
    tmp.write_text(text)
    tmp.replace(path)
    return True


OUTPUT_KINDS = {
    "force": "FW_OUTPUT_FORCE",
    "clipped": "FW_OUTPUT_CLIPPED_VOLTAGE",
    "constant_voltage": "FW_OUTPUT_CONSTANT_VOLTAGE",
    "modified_clipped": "FW_OUTPUT_MODIFIED_CLIPPED_VOLTAGE",
}
VOLTAGE_LAW_KINDS = {"clipped_optimal": "clipped", "modified_clipped": "modified_clipped"}


def firmware_variants(name: str, clipped: dict | None):
    """(name, output kind) of every firmware controller a design yields: the design itself (force
    output) and, for a semi-active design (a `clipped` section), <name>_clipped and, when the
    design's own plant has the MR damper (no `clipped.plant`), <name>_passive_on. A semi-active
    law (method semiactive: ``clipped`` carries its ``voltage_law``) is one controller, <name>,
    with that voltage law."""
    if clipped and clipped.get("voltage_law"):
        return [(name, VOLTAGE_LAW_KINDS[clipped["voltage_law"]])]
    out = [(name, "force")]
    if clipped:
        out.append((name + "_clipped", "clipped"))
        if clipped.get("plant") is None:
            out.append((name + "_passive_on", "constant_voltage"))
    return out


def clipped_io(design):
    """(Kd, measurements, ranges, force index) of the clipped variant. When ``clipped.plant`` names
    another plant (an active design reused on an MR-damper plant: "clipped H-infinity"), its sensor
    list must be the design's plus the damper force; the controller ignores that extra input (zero
    column) and the clipped law uses it."""
    import control
    from ..models import build_model
    from ..config.params import load_params
    from ..config.root import root

    c = design.clipped
    if "plant" not in c:
        return design.Kd, design.measurements, design.sensor_ranges, design.measurements.index(design.known_input)
    plant = build_model(load_params(root() / c["plant"]))
    meas = plant.default_sensors
    extra = [m for m in meas if m not in design.measurements]
    if meas[: len(design.measurements)] != design.measurements or extra != ["damper_force"]:
        raise ValueError(f"{c['plant']}: sensors {meas} must be {design.measurements} + ['damper_force']")
    Kd = design.Kd
    Kc = control.ss(
        Kd.A, np.hstack([Kd.B, np.zeros((Kd.nstates, 1))]), Kd.C, np.hstack([Kd.D, np.zeros((Kd.noutputs, 1))]), Kd.dt
    )
    ranges = dict(design.sensor_ranges, damper_force=tuple(c["force_range"]))
    return Kc, meas, ranges, meas.index("damper_force")


def firmware_controller(design, kind: str = "force"):
    """What a firmware variant runs: (Kd synthesized, measurements, ranges, force index or None,
    Realization or None). The realization (codegen/realize.py) is the structured, anti-windup form;
    a constant-voltage variant has none (its A, B, C, D are not used)."""
    from .realize import realize

    Kd, meas, ranges = design.Kd, design.measurements, design.sensor_ranges
    force_idx = None
    if kind in ("clipped", "modified_clipped"):
        Kd, meas, ranges, i = clipped_io(design)
        force_idx = [i] * Kd.noutputs
    real = None if kind == "constant_voltage" else realize(Kd.A, Kd.B, Kd.C, Kd.D, anti_windup=True)
    return Kd, meas, ranges, force_idx, real


def _realization_comment(real, nx_syn):
    from .realize import DELTA_MAX

    if real is None:
        return " * realization: dense, as synthesized (A, B, C, D unused by the constant-voltage law)\n"
    g = real.groups
    notes = "".join(f" * NOTE (structural decision without margin): {n}\n" for n in real.notes)
    return (
        notes + f" * realization: {real.form} (eigenvector condition number {real.cond:.3g}), order {real.order} "
        f"of {nx_syn} synthesized,\n"
        f" *   {len(g)} row groups of A ({sum(1 for r in g if r[0] == 2)} of two rows), "
        f"{real.packed_A().size} stored entries of A, {sum(real.delta)} groups ({sum(r[0] for r, d in zip(g, real.delta) if d)} rows) "
        f"stored as A - I (an eigenvalue within DELTA_MAX {DELTA_MAX:g} of 1: x+ = x + ((A - I) x + B w))\n"
        f" * anti-windup: observer form, x+ = Ak x + Bk y + L (u_applied - v), v = Ck x + Dk y "
        f"(L: DARE, codegen/realize.py)\n"
    )


def firmware_limit(macro: str) -> int:
    """A size limit of the firmware, read from firmware/core/fw_config.h (its one definition): the
    project's, else (a project folder of its own designs only, built against this source tree's
    firmware) the one beside this package."""
    import re
    from pathlib import Path

    from ..config.errors import DamperctlError
    from ..config.root import root

    rel = Path("firmware") / "core" / "fw_config.h"
    found = [p for p in (root() / rel, Path(__file__).resolve().parents[3] / rel) if p.is_file()]
    if not found:
        raise DamperctlError(f"{rel} not found (in {root()} or beside the damperctl package): no firmware limits")
    text = found[0].read_text()
    m = re.search(rf"#define\s+{macro}\s+(\d+)", text)
    if not m:
        raise ValueError(f"firmware/core/fw_config.h defines no {macro}")
    return int(m.group(1))


def gains_header(design, digest: str, name: str | None = None, kind: str = "force") -> str:
    """C header text for a ``Design`` (see firmware/core/fw_gains.h for the struct)."""
    Kd, meas, ranges, force_idx, real = firmware_controller(design, kind)
    nx_syn, ny, nu = Kd.nstates, Kd.ninputs, Kd.noutputs
    if real is not None:
        nx, A_st, B_st, C_st = real.order, real.packed_A(), real.B, real.C
    else:
        nx, A_st, B_st, C_st = nx_syn, Kd.A, Kd.B, Kd.C
    n = name or design.name
    cap = firmware_limit("FW_MAX_NX")
    if nx > cap:
        # the firmware would refuse the controller at init and run passive: never ship that
        from ..config.errors import DamperctlError

        raise DamperctlError(
            f"{design.path}: realized controller {n} has {nx} states, the firmware holds at most "
            f"{cap} (firmware/core/fw_config.h FW_MAX_NX); lower the order (e.g. actuator_pade_order)"
        )
    v_max = float(design.clipped["v_max"]) if design.clipped else 0.0
    f_max = [
        design.plant.params.devices["hydraulic"]["u_max"] if a.kind == "hydraulic" else a.f_max
        for a in design.plant.model.actuators
    ]  # [N], or [m] for a displacement-commanded actuator
    if design.clipped and design.clipped.get("force_limit"):
        f_max = [float(design.clipped["force_limit"])] * len(f_max)  # a semi-active law's own limit
    lo = [ranges[m][0] for m in meas]
    hi = [ranges[m][1] for m in meas]
    guard = f"DAMPERCTL_GEN_{n.upper()}_GAINS_H"
    from ..config.root import root

    def rel(p):
        p = Path(p).resolve()
        return p.relative_to(root()).as_posix() if p.is_relative_to(root()) else p.name

    out = [
        f"/* GENERATED by damperctl gains from {', '.join(rel(p) for p in design.inputs)} -- do not edit */\n",
        f"/* input sha256: {digest} */\n",
        f'#ifndef {guard}\n#define {guard}\n\n#include "fw_gains.h"\n\n',
        f"/* {design.summary()}\n",
        f" * measurements y: {', '.join(m + ' [' + ('N' if m == 'damper_force' else design.plant.signal(m).unit) + ']' for m in meas)}\n",
        f" * outputs u: {', '.join(a.name + ' force [N]' for a in design.plant.model.actuators)}"
        f"{'; MR damper voltage by the ' + ('modified clipped-optimal law (v_max |f_c| / u_max)' if kind == 'modified_clipped' else 'clipped-optimal law') + ' on y[' + str(force_idx[0]) + ']' if force_idx else ''}"
        f"{'; MR damper held at v_max (passive-on)' if kind == 'constant_voltage' else ''}\n",
        _realization_comment(real, nx_syn),
        " */\n",
        _c_array(f"{n}_A", A_st),
        _c_array(f"{n}_B", B_st),
        _c_array(f"{n}_C", C_st),
        _c_array(f"{n}_D", Kd.D),
        _c_array(f"{n}_u_min", [-f for f in f_max]),
        _c_array(f"{n}_u_max", f_max),
        _c_array(f"{n}_y_min", lo),
        _c_array(f"{n}_y_max", hi),
        (_c_array(f"{n}_force_y_index", force_idx, ctype="int8_t") if force_idx else ""),
        (
            f"static const fw_row_group_t {n}_groups[{len(real.groups)}] = {{\n    "
            + ", ".join(f"{{{r}, {c0}, {nc}, {int(d)}}}" for (r, c0, nc), d in zip(real.groups, real.delta))
            + "\n};\n"
            if real and real.groups
            else ""
        ),
        f"\nstatic const fw_gains_t {n}_gains = {{\n",
        f'    "{n}", "{digest}",\n',
        f"    {nx}, {ny}, {nu}, {_f32(design.dt)},\n",
        f"    {n}_A, {n}_B, {n}_C, {n}_D,\n",
        f"    {n}_u_min, {n}_u_max, {n}_y_min, {n}_y_max,\n",
        f"    {OUTPUT_KINDS[kind]}, {_f32(v_max)}, {n + '_force_y_index' if force_idx else '0'},\n",
        (
            f"    {len(real.groups)}, {n}_groups, 1\n}};\n\n"
            if real and real.groups
            else f"    0, 0, {1 if real else 0}\n}};\n\n"
        ),
        _preview_block(design, digest, n) if (design.preview is not None and n == design.name) else "",
        f"#endif /* {guard} */\n",
    ]
    return "".join(out)


def _preview_block(design, digest: str, n: str) -> str:
    """The road preview feedforward of a design (firmware/core/preview.h fw_preview_gains_t)."""
    pv = design.preview
    s = pv.spec
    f = pv.figures
    nu, n_taps = pv.taps.shape
    if pv.estimator is not None:  # wheelbase preview: the front road's estimator
        est = pv.estimator
        ne, ni = est.B.shape
        est_arrays = (
            _c_array(f"{n}_est_A", est.A.ravel())
            + _c_array(f"{n}_est_B", est.B.ravel())
            + _c_array(f"{n}_est_c", est.c)
        )
        est_row = f"    {pv.delay}, {ne}, {ni}, {n}_est_A, {n}_est_B, {n}_est_c\n"
        head = (
            f"/* wheelbase preview (synthesis/preview.py synthesize_wheelbase): H2 taps over {s['time_s']:g} s, every "
            f"{s['tap_s']:g} s, on the front road estimated\n * {pv.delay} samples before the rear axle meets it "
            f"(Kalman filter, {ne} states), for ISO {s['road_class']} at {s['speed_kmh']:g} km/h; predicted (sampled "
            "loop, ratios to passive, with the\n * feedback alone in brackets): "
            + ", ".join(
                f"{k[: -len('_ratio_with_noise')]} {f[k]:.3f} ({f[k[: -len('_with_noise')].replace('_ratio', '_feedback_ratio')]:.3f})"
                for k in f
                if k.endswith("_ratio_with_noise")
            )
            + " */\n"
        )
    else:
        est_arrays, est_row, head = "", "    0, 0, 0, 0, 0, 0\n", None
    if head is not None:
        return "".join(
            [
                '#include "preview.h"\n\n',
                head,
                _c_array(f"{n}_preview_g", pv.taps.ravel()),
                est_arrays,
                f"static const fw_preview_gains_t {n}_preview = {{\n",
                f'    "{n}", "{digest}",\n',
                f"    {nu}, {n_taps}, {pv.tap_step}, {n}_preview_g,\n",
                f"    0, {_f32(1.0)}, {_f32(s['fade_s'])},\n",
                est_row,
                "};\n\n",
            ]
        )
    return "".join(
        [
            '#include "preview.h"\n\n',
            f"/* road preview (synthesis/preview.py): H2 taps over {s['time_s']:g} s, every {s['tap_s']:g} s, for ISO "
            f"{s['road_class']} at {s['speed_kmh']:g} km/h,\n",
            f" * q_travel {s['q_travel']:g}, q_tyre {s['q_tyre']:g}, height noise {s['noise_m']:g} m; predicted (sampled "
            f"loop): W_k {f['wk_ratio']:.3f} (with noise {f['wk_ratio_with_noise']:.3f}; feedback alone "
            f"{f['feedback_wk_ratio']:.3f}),\n * travel {f['travel_ratio']:.3f}, tyre load {f['tyre_ratio']:.3f} x passive */\n",
            _c_array(f"{n}_preview_g", pv.taps.ravel()),
            f"static const fw_preview_gains_t {n}_preview = {{\n",
            f'    "{n}", "{digest}",\n',
            f"    {nu}, {n_taps}, {pv.tap_step}, {n}_preview_g,\n",
            f"    0, {_f32(s['blend'])}, {_f32(s['fade_s'])},\n",
            est_row,
            "};\n\n",
        ]
    )


def designs_table(names, digests, previews=()) -> str:
    """fw_designs.c: every design's gains (fw_designs) and the road preview gains of the designs
    that have them (fw_previews, firmware/core/preview.h; ``previews``: their names)."""
    h = hashlib.sha256("".join(digests).encode()).hexdigest()
    inc = "".join(f'#include "{n}_gains.h"\n' for n in names)
    rows = "".join(f"    &{n}_gains,\n" for n in names)
    prow = "".join(f"    &{n}_preview,\n" for n in previews)
    return (
        f"/* GENERATED by damperctl gains: every design -- do not edit */\n/* input sha256: {h} */\n"
        f'#include "fw_gains.h"\n#include "preview.h"\n{inc}\nconst fw_gains_t *const fw_designs[] = {{\n{rows}    0\n}};\n'
        f"const unsigned fw_n_designs = {len(names)}u;\n"
        f"const fw_preview_gains_t *const fw_previews[] = {{\n{prow}    0\n}};\n"
        f"const unsigned fw_n_previews = {len(previews)}u;\n"
    )


def _signal_row(sig):
    return {
        "name": sig.name,
        "unit": sig.unit,
        "role": sig.role,
        "location": sig.location,
        **{k: [float(v) for v in getattr(sig, k)] for k in ("q", "v", "a", "r", "rd", "f")},
        "static": float(sig.static),
        "ag": float(sig.ag),
    }


def _actuator(a, plant):
    d = {"name": a.name, "type": a.kind, "f_max": float(a.f_max), "location": a.location}
    if a.kind == "mr_damper":
        mr = plant.params.devices["mr_damper"]
        d["mr"] = {k: float(v) for k, v in mr.items() if k != "r_coil"}
        if mr.get("r_coil") is not None:  # the coil's resistance [ohm]: its power v^2 / R (metrics)
            d["coil_resistance_ohm"] = float(mr["r_coil"])
    elif a.kind == "hydraulic":
        d["hydraulic"] = {k: float(plant.params.devices["hydraulic"][k]) for k in ("a1", "a2", "a3")}
    from ..models.actuators import variants_of

    variants = variants_of(plant.params)
    if variants and a.kind == "ideal_force":
        # realistic actuators for the same position (damperctl-sim --actuator NAME)
        d["variants"] = {k: v.plant_file_entry(a.f_max) for k, v in sorted(variants.items())}
    return d


def plant_file(plant, digest: str) -> str:
    """The simulator's JSON plant file (docs/INTERFACES.md), with the role tags (models.roles):
    the plant's kind, each coordinate's kind, each row's role and location, each parameter's."""
    from ..models.plant import check_plant

    check_plant(plant)
    m = plant.model
    mat = lambda a: [[float(v) for v in row] for row in np.asarray(a)]  # noqa: E731
    d = {
        "generated_by": "damperctl gains -- do not edit",
        "input_sha256": digest,
        "name": m.name,
        "kind": plant.kind,
        "dof": list(m.dof),
        "dof_kinds": list(m.dof_kinds),
        "dof_bodies": list(m.dof_bodies),
        "M": mat(m.M),
        "C": mat(m.C),
        "K": mat(m.K),
        "road_inputs": [
            {"name": r.name, "offset_m": float(r.offset_m), "lateral_m": float(r.lateral_m)} for r in m.roads
        ],
        "Kr": mat(m.Kr),
        "Cr": mat(m.Cr),
        "actuators": [_actuator(a, plant) for a in m.actuators],
        "Bf": mat(m.Bf),
        "Bg": [float(v) for v in (m.Bg if m.Bg is not None else np.zeros(m.n))],
        "sensors": [_signal_row(plant.signal(s)) for s in plant.default_sensors],
        "outputs": [_signal_row(plant.signal(s)) for s in plant.default_outputs],
        "parameters": [
            {"name": k, "role": t.role, "location": t.location, "value": float(plant.params.values[k])}
            for k, t in sorted(plant.parameters.items())
        ],
    }
    return json.dumps(d, indent=1) + "\n"
