"""`damperctl gains`: the shipped gain headers and plant files, and their check on this machine.

The generated files (firmware/gen/*_gains.h, fw_designs.c, sim/plants/*.json) are committed: they
are the controllers the project tested (golden logs, `make run`, PIL), and what a user builds and
flashes. Synthesis in double precision is not bit-reproducible across BLAS kernels and thread
counts, so regenerating on another machine gives other last bits; the firmware must not silently
become another controller (docs/DESIGN_NOTES.md, "Shipped controllers"). Hence:

- ``generate``: a file whose input stamp (codegen/stamp.py: its input files and every module of
  the generator) matches the one committed is kept as it is, without synthesis. A file whose
  inputs changed (a user's new design, an edited parameter file, a changed generator) is
  synthesized and written, and what changed is reported (order, closed-loop difference): commit
  it (and `make golden`) to ship it. ``regenerate=True`` rewrites every file from this machine.
- ``check`` (`damperctl gains --check`): synthesizes every design afresh and compares it with the
  shipped header: byte identity, realized order, closed-loop frequency response [dB], spectral
  radius and the linear comfort figure.
"""

from __future__ import annotations

import re
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..config.root import root
from . import gains as emit
from .stamp import input_hash

FRF_TOL_DB = 0.01  # a regenerated controller within this of the shipped one is the same controller
BAND_HZ = (0.1, 0.4)  # [Hz] lower edge; upper edge as a fraction of the firmware rate
N_FREQ = 400


def _log(msg):
    print(f"gains: {msg}", file=sys.stderr, flush=True)


def _rel(p: Path) -> str:
    p = Path(p).resolve()
    return p.relative_to(root()).as_posix() if p.is_relative_to(root()) else str(p)


# --- what a design yields, without synthesizing it ----------------------------------------------


def design_inputs(path) -> list[Path]:
    """The files a design's gains are made from: its parameter file, the design file and the
    clipped variant's plant file (the generator's own modules are added by ``input_hash``)."""
    from ..synthesis.design import load_design_file

    d = load_design_file(path)
    files = [(root() / d["plant"]).resolve(), Path(path).resolve()]
    c = d.get("clipped")
    if isinstance(c, dict) and isinstance(c.get("plant"), str):
        files.append((root() / c["plant"]).resolve())
    return files


def variant_names(path) -> list[tuple[str, str]]:
    from ..synthesis.design import load_design_file

    d = load_design_file(path)
    if d.get("method") == "semiactive":
        return emit.firmware_variants(d["design"], {"voltage_law": d.get("voltage_law")})
    return emit.firmware_variants(d["design"], d.get("clipped"))


_STAMP = re.compile(r"^/\* input sha256: ([0-9a-f]{64}) \*/$", re.M)
_HEX64 = re.compile(r"[0-9a-f]{64}")  # the stamp, in the comment and in the gains struct


def header_stamp(path: Path) -> str | None:
    try:
        m = _STAMP.search(path.read_text())
    except (OSError, UnicodeDecodeError):
        return None
    return m.group(1) if m else None


def plant_stamp(path: Path) -> str | None:
    import json

    try:
        return json.loads(path.read_text()).get("input_sha256")
    except (OSError, ValueError, AttributeError):
        return None


# --- a header read back: the controller the firmware runs ----------------------------------------


@dataclass
class HeaderController:
    name: str
    nx: int
    ny: int
    nu: int
    dt: float
    A: np.ndarray
    B: np.ndarray  # nx x nw ([Bk L] with anti-windup)
    C: np.ndarray
    D: np.ndarray
    text: str

    def unsaturated(self, ny: int | None = None):
        """(A, B, C, D) of the unsaturated map, the first ``ny`` measurement columns."""
        ny = self.ny if ny is None else ny
        return self.A, self.B[:, :ny], self.C, self.D[:, :ny]


_ARRAY = re.compile(r"static const (?:float|int8_t) (\w+)\[(\d+)\] = \{([^}]*)\};")
_GROUPS = re.compile(r"static const fw_row_group_t \w+_groups\[\d+\] = \{(.*?)\n\};", re.S)
_DIMS = re.compile(r"^\s+(\d+), (\d+), (\d+), ([-+0-9.eE]+)f,$", re.M)


def read_header(text: str, name: str) -> HeaderController:
    """Parse a gains header written by ``emit.gains_header`` back into matrices (float32 values)."""
    arrays = {
        m.group(1): np.array(
            [float(v.strip().rstrip("f")) for v in m.group(3).split(",") if v.strip()], dtype=np.float32
        ).astype(float)
        for m in _ARRAY.finditer(text)
    }
    dims = _DIMS.search(text)
    if dims is None or f"{name}_A" not in arrays:
        raise ValueError(f"not a damperctl gains header for {name}")
    nx, ny, nu, dt = int(dims.group(1)), int(dims.group(2)), int(dims.group(3)), float(dims.group(4))
    g = _GROUPS.search(text)
    A = np.zeros((nx, nx))
    packed = arrays[f"{name}_A"]
    if g is not None:
        # {rows, col0, ncol, delta}; a header from before delta groups has no fourth field (delta 0)
        groups = [
            tuple(int(x or 0) for x in t) for t in re.findall(r"\{(\d+), (\d+), (\d+)(?:, ([01]))?\}", g.group(1))
        ]
        r = k = 0
        for rows, col0, ncol, delta in groups:
            A[r : r + rows, col0 : col0 + ncol] = packed[k : k + rows * ncol].reshape(rows, ncol)
            if delta:  # A - I stored (fw_gains.h): the controller's A has the 1 back
                for i in range(rows):
                    A[r + i, r + i] += 1.0
            r, k = r + rows, k + rows * ncol
    elif nx:
        A = packed[: nx * nx].reshape(nx, nx)
    B = arrays[f"{name}_B"].reshape(nx, -1) if nx else np.zeros((0, ny))
    C = arrays[f"{name}_C"][: nu * nx].reshape(nu, nx) if nx else np.zeros((nu, 0))
    D = arrays[f"{name}_D"][: nu * ny].reshape(nu, ny)
    return HeaderController(name, nx, ny, nu, dt, A, B, C, D, text)


# --- the closed loop a controller makes with its design's plant ----------------------------------


def _sampled_plant(design):
    """(Ag, Bg, Cg): the ZOH-sampled plant from actuator commands to the design's measurements,
    state [x; u_prev] (measured accelerations see the command of the previous period, as the
    simulator computes them), no direct term."""
    import control

    meas = design.measurements
    if design.plant.model.Bg is not None:  # building: ground-motion plant
        from ..models.building import building_ss

        A, Bu, _, Cy, Dyu, _ = building_ss(design.plant, meas)
        Gd = control.c2d(control.ss(A, Bu, Cy, Dyu), design.dt, method="zoh")
        n, nu = Gd.A.shape[0], Bu.shape[1]
        Ag = np.block([[Gd.A, np.zeros((n, nu))], [np.zeros((nu, n + nu))]])
        Bg = np.vstack([Gd.B, np.eye(nu)])
        Cg = np.hstack([Gd.C, Dyu])
        return Ag, Bg, Cg
    from ..synthesis.discrete import sampled_plant

    Ad, _, Bu, C, _ = sampled_plant(design.plant, meas, [], design.dt, getattr(design, "actuator", None))
    return Ad, Bu, C


def loop_figures(design, ctrl):
    """(spectral radius, input sensitivity sigma values [dB] (n_f x nu), frequencies [Hz]) of the
    sampled loop u = K y + d of ``ctrl`` = (A, B, C, D) with the design's plant."""
    Ak, Bk, Ck, Dk = ctrl
    Ag, Bg, Cg = _sampled_plant(design)
    nk = Ak.shape[0]
    Acl = np.block([[Ag + Bg @ Dk @ Cg, Bg @ Ck], [Bk @ Cg, Ak]]) if nk else Ag + Bg @ Dk @ Cg
    Bcl = np.vstack([Bg, np.zeros((nk, Bg.shape[1]))])
    Ccl = np.hstack([Dk @ Cg, Ck]) if nk else Dk @ Cg
    rho = float(np.max(np.abs(np.linalg.eigvals(Acl))))
    f = np.geomspace(BAND_HZ[0], BAND_HZ[1] / design.dt, N_FREQ)
    nu = Bg.shape[1]
    I_cl = np.eye(Acl.shape[0])
    sig = []
    for fi in f:
        z = np.exp(2j * np.pi * fi * design.dt)
        S = np.eye(nu) + Ccl @ np.linalg.solve(z * I_cl - Acl, Bcl)
        sig.append(np.linalg.svd(S, compute_uv=False))
    return rho, 20 * np.log10(np.maximum(np.array(sig), 1e-300)), f


def comfort_figure(design, ctrl) -> float | None:
    """Linear ISO C 72 km/h body W_k rms / passive of the sampled loop (vehicles), else None."""
    if design.plant.model.Bg is not None:
        return None
    import control
    from ..synthesis.analysis import linear_metrics

    Ak, Bk, Ck, Dk = ctrl
    K = control.ss(Ak, Bk, Ck, Dk, design.dt)
    a = linear_metrics(
        design.plant, K, design.measurements, "C", 20.0, dt=design.dt, actuator=getattr(design, "actuator", None)
    )
    p = linear_metrics(design.plant, None, [], "C", 20.0)
    return float(a["body_acc_wk_rms"] / p["body_acc_wk_rms"])


def compare(design, old: HeaderController, new: HeaderController) -> dict:
    """The differences that matter between two headers of one firmware design."""
    ny = len(design.measurements)
    rho_o, s_o, _ = loop_figures(design, old.unsaturated(ny))
    rho_n, s_n, _ = loop_figures(design, new.unsaturated(ny))
    c_o, c_n = comfort_figure(design, old.unsaturated(ny)), comfort_figure(design, new.unsaturated(ny))
    return {
        "identical": old.text == new.text,
        "order": new.nx,
        "shipped_order": old.nx,
        "max_frf_db": float(np.max(np.abs(s_n - s_o))),
        "rho": rho_n,
        "shipped_rho": rho_o,
        "comfort": c_n,
        "shipped_comfort": c_o,
    }


def within_tolerance(row: dict) -> bool:
    return row["identical"] or (row["order"] == row["shipped_order"] and row["max_frf_db"] <= FRF_TOL_DB)


# --- generation -----------------------------------------------------------------------------------


def _designs(paths):
    return sorted(Path(p).resolve() for p in (paths or (root() / "designs").glob("*.yaml")))


def _plant_variants(params_path):
    from ..config.params import load_params

    base = load_params(params_path)
    # one plant file per device variant (building: mr_damper, ideal_force, hydraulic, none)
    return (
        [{"device": d} for d in ("mr_damper", "ideal_force", "hydraulic", "none")]
        if base.plant == "building"
        else [None]
    )


def generate(designs=None, fw_dir=None, plant_dir=None, regenerate=False) -> list[Path]:
    """Bring firmware/gen/ and sim/plants/ up to date with their inputs (module docstring).
    Returns the files written."""
    from ..config.params import load_params
    from ..models import build_model
    from ..synthesis.design import run_design

    fw_dir = Path(fw_dir) if fw_dir else root() / "firmware" / "gen"
    plant_dir = Path(plant_dir) if plant_dir else root() / "sim" / "plants"
    names, digests, written, previews = [], [], [], []
    for p in _designs(designs):
        digest = input_hash(design_inputs(p))
        variants = variant_names(p)
        paths = {name: fw_dir / f"{name}_gains.h" for name, _ in variants}
        stamps = {name: header_stamp(f) for name, f in paths.items()}
        if not regenerate and all(s == digest for s in stamps.values()):
            _log(f"{p.stem}: {', '.join(_rel(f) for f in paths.values())} up to date (input sha256 {digest[:12]})")
        else:
            d = run_design(p)
            _log(d.summary())
            for name, kind in variants:
                text = emit.gains_header(d, digest, name, kind)
                old = paths[name].read_text() if paths[name].is_file() else None
                if old is not None and old != text:
                    try:
                        row = compare(d, read_header(old, name), read_header(text, name))
                        why = "inputs changed" if stamps[name] != digest else "regenerated on this machine"
                        if _HEX64.sub("", old) == _HEX64.sub("", text):
                            _log(
                                f"{name}: {why}, coefficients identical (only the input stamp differs); "
                                f"commit {_rel(paths[name])}"
                            )
                        else:
                            _log(
                                f"{name}: {why}: order {row['shipped_order']} -> {row['order']}, closed loop differs "
                                f"by up to {row['max_frf_db']:.3g} dB; commit {_rel(paths[name])} and run "
                                "`make golden` to ship it"
                            )
                    except ValueError:
                        pass
                if emit.write_if_changed(paths[name], text):
                    written.append(paths[name])
        for name, _ in variants:
            names.append(name)
            digests.append(digest)
            if "fw_preview_gains_t" in paths[name].read_text():
                previews.append(name)
    table = fw_dir / "fw_designs.c"
    if emit.write_if_changed(table, emit.designs_table(names, digests, previews)):
        written.append(table)
    for p in sorted((root() / "params").glob("*.yaml")):
        digest = input_hash([p])
        for over in _plant_variants(p):
            plant = build_model(load_params(p, overrides=over))
            path = plant_dir / f"{plant.model.name}.json"
            if not regenerate and plant_stamp(path) == digest:
                continue
            if emit.write_if_changed(path, emit.plant_file(plant, digest)):
                written.append(path)
    for w in written:
        _log(f"wrote {_rel(w)}")
    if not written:
        _log("all generated files up to date")
    return written


PREVIEW_TAP_TOL = 1e-5  # relative, of the largest tap: float32 rounding is 6e-8


def preview_taps(text: str, name: str):
    """The road preview taps of a header (``<name>_preview_g``), None without them."""
    m = re.search(rf"static const float {re.escape(name)}_preview_g\[\d+\] = \{{([^}}]*)\}};", text)
    if m is None:
        return None
    return np.array([float(v.strip().rstrip("f")) for v in m.group(1).split(",") if v.strip()])


def check(designs=None, fw_dir=None) -> dict:
    """Synthesize every design afresh and compare with the shipped headers:
    ``{"designs": {firmware design: {"identical", "order", "shipped_order", "max_frf_db", "rho",
    "shipped_rho", "comfort", "shipped_comfort", "ok"}}}``."""
    from ..synthesis.design import run_design

    fw_dir = Path(fw_dir) if fw_dir else root() / "firmware" / "gen"
    out = {}
    for p in _designs(designs):
        d = run_design(p)
        digest = input_hash(design_inputs(p))
        for name, kind in variant_names(p):
            f = fw_dir / f"{name}_gains.h"
            text = emit.gains_header(d, digest, name, kind)
            if not f.is_file():
                out[name] = {
                    "identical": False,
                    "order": read_header(text, name).nx,
                    "shipped_order": None,
                    "max_frf_db": None,
                    "rho": None,
                    "shipped_rho": None,
                    "ok": False,
                    "reason": f"{_rel(f)} missing: not shipped (damperctl gains writes it)",
                }
                continue
            shipped = f.read_text()
            row = compare(d, read_header(shipped, name), read_header(text, name))
            if d.preview is not None and name == d.name:
                # the road preview taps (no closed loop to compare: their own relative difference)
                a, b = preview_taps(shipped, name), preview_taps(text, name)
                if a is None or a.shape != b.shape:
                    row["reason"] = "the shipped header has no (or other) road preview taps"
                else:
                    row["preview_max_rel"] = float(np.max(np.abs(a - b)) / max(np.max(np.abs(b)), 1e-30))
                    if row["preview_max_rel"] > PREVIEW_TAP_TOL:
                        row["reason"] = f"road preview taps differ by {row['preview_max_rel']:.2e} (relative)"
            if header_stamp(f) != digest:
                row["reason"] = "the shipped header was made from other inputs (its input sha256 differs)"
            row["ok"] = within_tolerance(row) and "reason" not in row
            out[name] = row
            _log(
                f"{name}: {'identical' if row['identical'] else 'differs'}, order {row['order']} "
                f"(shipped {row['shipped_order']}), closed loop {row['max_frf_db']:.2e} dB, rho {row['rho']:.6f} "
                f"(shipped {row['shipped_rho']:.6f})" + ("" if row["ok"] else "  <-- " + _why(row))
            )
    return {"tolerance_db": FRF_TOL_DB, "designs": out}


def _why(row) -> str:
    if row.get("reason"):
        return row["reason"]
    if row["order"] != row["shipped_order"]:
        return f"realized order {row['order']} here, {row['shipped_order']} shipped"
    return f"closed loop differs by {row['max_frf_db']:.3g} dB (> {FRF_TOL_DB} dB)"
