"""Robustness sweeps (issue 10): sweep files, their points, and the runs of a batch of points.

A sweep file (sweeps/<name>.yaml, docs/SWEEPS.md) names one or more designs (a scenario and the
case of it under test), the scenario's passive case as the baseline, a base road and axes that
vary the car and the road: a grid, or seeded Monte Carlo samples. The controller is fixed (the
firmware's generated gains); the car varies through a plant file the host models build from the
design's parameter file with the point's overrides, given inline to ``damperctl-sil-inproc
--batch`` (docs/INTERFACES.md, "Batch mode"). Nothing here talks to Dask: ``run_points`` is the
task a Dask worker runs (sil/sweep_run.py), and the serial benchmark calls it directly.
"""

from __future__ import annotations

import copy
import dataclasses
import functools
import hashlib
import itertools
import json
import math
import os
import subprocess
import zlib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..config.errors import ConfigError, DamperctlError
from ..config.files import ID, ID_PATTERN, Field, check, file_sha256, load_yaml
from ..config.params import load_params
from ..config.root import find_root, root
from ..models import metric_table as T
from .metrics import FINAL_S
from .scenario import load_scenario, preview_args, sim_road_args


@dataclass(frozen=True)
class Axis:
    kind: type  # float, int or str
    lo: float | None = None  # allowed range of the values (inclusive)
    hi: float | None = None
    choices: tuple | None = None
    doc: str = ""


# Every axis a sweep may vary. Plant axes change the plant file the host models build (both the
# passive and the controlled car of a point); sensor axes are simulator options (sensor rows in
# m/s^2, resp. m); road axes change the base road.
AXES = {
    "payload_kg": Axis(
        float,
        0.0,
        3000.0,
        doc="mass added to the chassis (the parameter of role sprung_mass) [kg]; "
        "the car is loaded at rest "
        "(deviations from the loaded static equilibrium; static tyre loads "
        "include it)",
    ),
    "tyre_stiffness_scale": Axis(
        float, 0.2, 5.0, doc="every tyre stiffness (parameters of role tyre_stiffness) times this"
    ),
    "spring_scale": Axis(float, 0.2, 5.0, doc="every suspension spring (parameters of role spring) times this"),
    "damping_scale": Axis(
        float, 0.0, 5.0, doc="every passive suspension damper (parameters of role damper) times this (worn: < 1)"
    ),
    "mr_force_scale": Axis(
        float,
        0.05,
        5.0,
        doc="MR damper force parameters (c0a c0b k0 c1a c1b k1 alpha_a alpha_b) times this (plants with an MR damper)",
    ),
    "f_max_n": Axis(float, 1.0, 1e5, doc="force limit of every ideal_force actuator [N]"),
    "road_class": Axis(str, choices=tuple("ABCDEFGH"), doc="ISO 8608 road class"),
    "speed_kmh": Axis(float, 1.0, 250.0, doc="vehicle speed [km/h]"),
    "road_seed": Axis(int, 0, 2**31 - 1, doc="seed of the ISO road (and of the sensor noise)"),
    "accel_noise_mps2": Axis(float, 0.0, 10.0, doc="Gaussian noise sigma on every m/s^2 sensor [m/s^2]"),
    "accel_bias_mps2": Axis(float, -10.0, 10.0, doc="constant bias on every m/s^2 sensor [m/s^2]"),
    "travel_noise_m": Axis(float, 0.0, 0.05, doc="Gaussian noise sigma on every sensor in m [m]"),
    "travel_bias_m": Axis(float, -0.05, 0.05, doc="constant bias on every sensor in m [m]"),
    "preview_noise_m": Axis(
        float,
        0.0,
        0.1,
        doc="height noise sigma of the road preview sensor [m] (the runs whose scenario case has a "
        "`preview:` sensor; the others have none)",
    ),
}
PLANT_AXES = ("payload_kg", "tyre_stiffness_scale", "spring_scale", "damping_scale", "mr_force_scale", "f_max_n")
# plant axis -> the parameter role (models.roles.PARAMETER_ROLES) it acts on: scaled, or added to
AXIS_ROLES = {
    "payload_kg": "sprung_mass",
    "tyre_stiffness_scale": "tyre_stiffness",
    "spring_scale": "spring",
    "damping_scale": "damper",
}
MR_FORCE_KEYS = ("c0a", "c0b", "k0", "c1a", "c1b", "k1", "alpha_a", "alpha_b")

SWEEP_SPEC = {
    "sweep": ID,
    "description": Field(str, required=False, default=""),
    "designs": Field(list),
    "baseline": Field(str, required=False, default="passive"),
    "road": Field(str),
    "duration_s": Field(float, required=False, default=None, positive=True, hi=3600.0),
    "timeout_s": Field(float, required=False, default=120.0, positive=True, hi=3600.0),
    "sampling": Field(str, choices=("grid", "monte_carlo")),
    "points": Field(int, required=False, default=None, lo=1, hi=10_000_000),
    "seed": Field(int, required=False, default=None, lo=0),
    "batch_points": Field(int, required=False, default=20, lo=1, hi=100_000),
    "axes": Field(dict),
}
DESIGN_SPEC = {"scenario": Field(str), "case": ID, "id": Field(str, required=False, default=None, pattern=ID_PATTERN)}
STATUS_OK = "ok"


@dataclass
class Run:
    """One run of every point: a design's controlled car, or a baseline (passive) car."""

    run: str  # row id within a point: design id, or "passive@<plant>"
    role: str  # "design" or "baseline"
    controller: str
    plant: str  # plant file stem (sim/plants/<plant>.json) of the nominal car
    params: str  # its parameter file, relative to the project root
    baseline: str | None = None  # design runs: the run id of their passive car
    # simulator options of the case (actuator_args: its actuator variant, e.g. --actuator realistic)
    sim_args: list = dataclasses.field(default_factory=list)
    # the case's road preview sensor (scenario PREVIEW_SPEC, checked; None: none) and the preview
    # time of its controller [s] (the bound it is measured against; None: no preview)
    preview: dict | None = None
    preview_s: float | None = None


@dataclass
class Sweep:
    name: str
    path: Path
    description: str
    sampling: str
    n_points: int
    seed: int | None
    axes: dict  # name -> checked spec {"kind": uniform|normal|choice|values|value, ...}
    runs: list  # Run, baselines first, then designs in file order
    road: dict  # base road entry (the scenarios' road with duration_s replaced)
    rate_hz: float
    substeps: int
    timeout_s: float
    batch_points: int
    text_sha256: str  # of the sweep file's bytes (resume checks it)

    @property
    def designs(self):
        return [r for r in self.runs if r.role == "design"]


def actuator_args(case: dict) -> list:
    """Simulator options of a scenario case's actuator variant (``actuator: realistic``: the plant
    file's variant in place of every actuator's device; none for the ideal one)."""
    return ["--actuator", case["actuator"]] if case.get("actuator") not in (None, "ideal") else []


def _err(path, key, value, problem):
    return ConfigError(path, key, value, problem)


def _check_axis_value(path, key, v, ax: Axis):
    """One value of an axis, type- and range-checked (ConfigError names file, key, value)."""
    if ax.kind is str:
        if not isinstance(v, str) or v not in ax.choices:
            raise _err(path, key, v, f"must be one of {', '.join(ax.choices)}")
        return v
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise _err(path, key, v, f"expected a number ({ax.kind.__name__})")
    if ax.kind is int:
        if isinstance(v, float) and not v.is_integer():
            raise _err(path, key, v, "expected an integer")
        v = int(v)
    else:
        v = float(v)
        if not math.isfinite(v):
            raise _err(path, key, v, "must be finite")
    if (ax.lo is not None and v < ax.lo) or (ax.hi is not None and v > ax.hi):
        raise _err(path, key, v, f"out of range [{ax.lo:g}, {ax.hi:g}]")
    return v


def _pair(path, key, v, what="[lo, hi]"):
    if not isinstance(v, list) or len(v) != 2:
        raise _err(path, key, v, f"expected {what}")
    return v


def check_axis(path, name, spec, sampling):
    """An axis entry of the sweep file -> {"kind": ..., ...}. Monte Carlo: {uniform: [lo, hi]},
    {normal: [mean, std], within: [lo, hi]} (truncated normal), {choice: [v, ...]}, {value: v}.
    Grid: [v, ...], {values: [v, ...]}, {linspace: [lo, hi, n]}, {value: v}."""
    key = f"axes.{name}"
    if name not in AXES:
        raise _err(path, key, spec, f"unknown axis (known: {', '.join(AXES)})")
    ax = AXES[name]
    if sampling == "grid" and isinstance(spec, list):
        spec = {"values": spec}
    if not isinstance(spec, dict) or len(set(spec) - {"within"}) != 1:
        allowed = (
            "uniform, normal (+ within), choice, value"
            if sampling == "monte_carlo"
            else "a list of values, values, linspace, value"
        )
        raise _err(path, key, spec, f"expected one of: {allowed}")
    kinds = {"monte_carlo": ("uniform", "normal", "choice", "value"), "grid": ("values", "linspace", "value")}[sampling]
    kind = next(k for k in spec if k != "within")
    if kind not in kinds:
        raise _err(path, f"{key}.{kind}", spec[kind], f"not a {sampling} axis kind (allowed: {', '.join(kinds)})")
    if "within" in spec and kind != "normal":
        raise _err(path, f"{key}.within", spec["within"], "only with normal")
    v = spec[kind]
    k = f"{key}.{kind}"
    if kind == "value":
        return {"kind": "value", "value": _check_axis_value(path, k, v, ax)}
    if kind in ("choice", "values"):
        if not isinstance(v, list) or not v:
            raise _err(path, k, v, "expected a non-empty list")
        vals = [_check_axis_value(path, f"{k}[{i}]", x, ax) for i, x in enumerate(v)]
        if len(set(vals)) != len(vals):
            raise _err(path, k, v, "repeated value")
        return {"kind": kind, "values": vals}
    if ax.kind is str:
        raise _err(path, k, v, f"a {ax.kind.__name__} axis takes choice/values/value")
    if kind == "linspace":
        if not isinstance(v, list) or len(v) != 3:
            raise _err(path, k, v, "expected [lo, hi, n]")
        lo, hi = (_check_axis_value(path, f"{k}[{i}]", v[i], ax) for i in (0, 1))
        n = v[2]
        if isinstance(n, bool) or not isinstance(n, int) or n < 1:
            raise _err(path, f"{k}[2]", n, "expected a count >= 1")
        if hi < lo or (n > 1 and hi == lo):
            raise _err(path, k, v, "needs lo < hi (or n = 1)")
        vals = [lo] if n == 1 else np.linspace(lo, hi, n).tolist()
        if ax.kind is int:
            vals = sorted({int(round(x)) for x in vals})
        return {"kind": "values", "values": vals}
    if kind == "uniform":
        lo, hi = (_check_axis_value(path, f"{k}[{i}]", x, ax) for i, x in enumerate(_pair(path, k, v)))
        if not hi > lo:
            raise _err(path, k, v, "needs lo < hi")
        return {"kind": "uniform", "lo": lo, "hi": hi}
    # normal: [mean, std] truncated to `within` (default: the axis's range)
    mean, std = _pair(path, k, v, "[mean, std]")
    mean = _check_axis_value(path, f"{k}[0]", mean, ax)
    if isinstance(std, bool) or not isinstance(std, (int, float)) or not std > 0 or not math.isfinite(std):
        raise _err(path, f"{k}[1]", std, "std must be a number > 0")
    w = spec.get("within", [ax.lo, ax.hi])
    lo, hi = (
        _check_axis_value(path, f"{key}.within[{i}]", x, ax) for i, x in enumerate(_pair(path, f"{key}.within", w))
    )
    if not (lo < hi and lo <= mean <= hi):
        raise _err(path, f"{key}.within", w, f"needs lo < hi with the mean {mean:g} inside")
    if ax.kind is int:
        raise _err(path, k, v, "normal is for real-valued axes")
    return {"kind": "normal", "mean": float(mean), "std": float(std), "lo": float(lo), "hi": float(hi)}


@functools.cache
def plant_params_index(root_dir: str) -> dict:
    """{plant file stem: parameter file (relative)} for the vehicle parameter files of params/."""
    from ..models import build_model

    out = {}
    for p in sorted((Path(root_dir) / "params").glob("*.yaml")):
        try:
            prm = load_params(p)
        except ConfigError:
            continue
        try:
            plant = build_model(prm)
        except (KeyError, ValueError):
            continue
        if plant.kind == "vehicle":
            out[plant.model.name] = str(p.relative_to(root_dir))
    return out


def load_sweep(path) -> Sweep:
    path = Path(path)
    d = check(path, "", load_yaml(path), SWEEP_SPEC)
    if path.stem != d["sweep"]:
        raise _err(path, "sweep", d["sweep"], f"must equal the file name {path.stem!r}")
    sampling = d["sampling"]
    if sampling == "monte_carlo":
        for k in ("points", "seed"):
            if d[k] is None:
                raise _err(path, k, None, "missing required key (monte_carlo sampling)")
    elif d["points"] is not None or d["seed"] is not None:
        k = "points" if d["points"] is not None else "seed"
        raise _err(path, k, d[k], "grid sampling has as many points as the axes' product; no points/seed")
    if not d["axes"]:
        raise _err(path, "axes", d["axes"], "no axes")
    axes = {name: check_axis(path, name, spec, sampling) for name, spec in d["axes"].items()}
    if not d["designs"]:
        raise _err(path, "designs", d["designs"], "no designs")
    index = plant_params_index(str(root()))
    baselines, designs, first = {}, [], None
    for i, e in enumerate(d["designs"]):
        e = check(path, f"designs[{i}]", e, DESIGN_SPEC)
        sp = root() / e["scenario"]
        if not sp.exists():
            raise _err(path, f"designs[{i}].scenario", e["scenario"], f"no such file ({sp})")
        scn = load_scenario(sp)
        cases = {c["id"]: c for c in scn.cases}
        for key, cid in (("case", e["case"]), ("baseline", d["baseline"])):
            if cid not in cases:
                raise _err(
                    path,
                    f"designs[{i}].case" if key == "case" else "baseline",
                    cid,
                    f"no case of {e['scenario']} (cases: {', '.join(cases)})",
                )
        case, base = cases[e["case"]], cases[d["baseline"]]
        if base["controller"] != "passive":
            raise _err(path, "baseline", d["baseline"], f"case of {e['scenario']} is not passive")
        if case["controller"] == "passive":
            raise _err(path, f"designs[{i}].case", e["case"], "is the passive car: name a controlled case")
        road = next((r for r in scn.roads if r["id"] == d["road"]), None)
        if road is None:
            raise _err(
                path, "road", d["road"], f"no road of {e['scenario']} (roads: {', '.join(r['id'] for r in scn.roads)})"
            )
        if road["type"] == "earthquake":
            raise _err(path, "road", d["road"], "sweeps cover the vehicle designs (not earthquake roads)")
        road = dict(road, duration_s=d["duration_s"] or road["duration_s"])
        sig = (json.dumps(road, sort_keys=True), scn.rate_hz, scn.substeps)
        if first is None:
            first = sig
        elif sig != first:
            raise _err(
                path,
                f"designs[{i}].scenario",
                e["scenario"],
                "road, rate or substeps differ from the first design's: a point is one road for every design",
            )
        runs = []
        for c in (base, case):
            stem = scn.case_plant_file(c).stem
            if stem not in index:
                raise _err(
                    path,
                    f"designs[{i}].scenario",
                    e["scenario"],
                    f"plant {stem!r} is built by no vehicle parameter file of params/",
                )
            runs.append((stem, c["controller"]))
        (b_stem, _), (d_stem, ctl) = runs
        bid = f"passive@{b_stem}"
        baselines.setdefault(bid, Run(bid, "baseline", "passive", b_stem, index[b_stem]))
        did = e["id"] or ctl
        if any(r.run == did for r in designs):
            raise _err(path, f"designs[{i}].id", did, "duplicate design id")
        designs.append(
            Run(
                did,
                "design",
                ctl,
                d_stem,
                index[d_stem],
                baseline=bid,
                sim_args=actuator_args(case),
                preview=case["preview"],
                preview_s=case["preview_s"],
            )
        )
    cars = list(baselines.values()) + designs
    if "preview_noise_m" in axes and not any(r.preview for r in designs):
        raise _err(
            path,
            "axes.preview_noise_m",
            d["axes"]["preview_noise_m"],
            "no design case of this sweep has a road preview sensor (`preview:`): the axis would change nothing",
        )
    for r in cars:
        for name in axes:  # a role axis must change every car of the sweep
            try:
                axis_parameters(str(root() / r.params), name)
            except DamperctlError as e:
                raise _err(path, f"axes.{name}", d["axes"][name], str(e)) from None
    if "mr_force_scale" in axes and not any("mr_damper" in _base_params(str(root() / r.params)).devices for r in cars):
        raise _err(
            path,
            "axes.mr_force_scale",
            d["axes"]["mr_force_scale"],
            "no car of this sweep has an MR damper: the axis would change nothing",
        )
    n = 1
    for a in axes.values():
        n *= len(a["values"]) if a["kind"] == "values" else 1
    n_points = d["points"] if sampling == "monte_carlo" else n
    return Sweep(
        d["sweep"],
        path,
        d["description"],
        sampling,
        n_points,
        d["seed"],
        axes,
        list(baselines.values()) + designs,
        road,
        scn.rate_hz,
        scn.substeps,
        d["timeout_s"],
        d["batch_points"],
        hashlib.sha256(path.read_bytes()).hexdigest(),
    )


def _axis_rng(seed: int, name: str):
    # one stream per axis (seed, crc32 of its name): adding an axis leaves the others' draws alone
    return np.random.default_rng([seed, zlib.crc32(name.encode())])


def axis_samples(sweep: Sweep, name: str, n: int):
    """The first n Monte Carlo values of one axis (prefix-stable: n smaller gives a prefix)."""
    a = sweep.axes[name]
    ax = AXES[name]
    if a["kind"] == "value":
        return [a["value"]] * n
    rng = _axis_rng(sweep.seed, name)
    if a["kind"] == "choice":
        idx = rng.integers(0, len(a["values"]), size=sweep.n_points)[:n]
        return [a["values"][i] for i in idx]
    u = rng.random(size=sweep.n_points)[:n]
    if a["kind"] == "uniform":
        if ax.kind is int:
            return [int(min(a["hi"], a["lo"] + math.floor(x * (a["hi"] - a["lo"] + 1)))) for x in u]
        return (a["lo"] + u * (a["hi"] - a["lo"])).tolist()
    from scipy.special import ndtr, ndtri

    lo, hi = ndtr((a["lo"] - a["mean"]) / a["std"]), ndtr((a["hi"] - a["mean"]) / a["std"])
    x = a["mean"] + a["std"] * ndtri(lo + u * (hi - lo))  # inverse-CDF truncated normal
    return np.clip(x, a["lo"], a["hi"]).tolist()


def points(sweep: Sweep, max_points: int | None = None) -> list:
    """[(point id, {axis: value})] in point id order (ids from 0). Grid: the product of the axes
    in file order, the last axis varying fastest."""
    n = sweep.n_points if max_points is None else min(max_points, sweep.n_points)
    names = list(sweep.axes)
    if sweep.sampling == "grid":
        lists = [a["values"] if a["kind"] == "values" else [a["value"]] for a in sweep.axes.values()]
        return [(i, dict(zip(names, combo))) for i, combo in enumerate(itertools.islice(itertools.product(*lists), n))]
    cols = {name: axis_samples(sweep, name, n) for name in names}
    return [(i, {name: cols[name][i] for name in names}) for i in range(n)]


# --- the runs of a point ----------------------------------------------------------------------------


def weighting_sos_list(name: str, rate_hz: float) -> list:
    """A weighting of the metric table (models.comfort.weighting_sos) as second-order sections
    [b0 b1 b2 a0 a1 a2]: the filter of the log path, run by the batch."""
    from ..models.comfort import weighting_sos

    return weighting_sos(name, rate_hz).tolist()


def wk_sos(rate_hz: float) -> list:
    """The W_k filter of models.comfort.wk_filter as second-order sections [b0 b1 b2 a0 a1 a2]."""
    return weighting_sos_list("wk", rate_hz)


def plan(sweep: Sweep) -> dict:
    """Everything a worker needs to run points of this sweep (plain data, small, picklable)."""
    return {
        "name": sweep.name,
        "root": str(root()),
        "runs": [dataclasses.asdict(r) for r in sweep.runs],
        "road": sweep.road,
        "rate_hz": sweep.rate_hz,
        "substeps": sweep.substeps,
        "timeout_s": sweep.timeout_s,
        "axes": list(sweep.axes),
        "wk_sos": wk_sos(sweep.rate_hz),
        "sos": {w: weighting_sos_list(w, sweep.rate_hz) for w in T.WEIGHTINGS},
        "binary_sha256": binary_sha256(root()),
    }


def inproc_binary(root_dir: Path) -> Path:
    """build/cmake/sil/damperctl-sil-inproc (sil/: where plant and firmware meet)."""
    return Path(root_dir) / "build" / "cmake" / "sil" / "damperctl-sil-inproc"


def binary_sha256(root_dir, binary=None) -> str:
    """sha256 of the in-process SIL binary: the project's (``inproc_binary``), or ``binary`` (an
    out-of-tree controller's build, sil/external.py)."""
    p = Path(binary) if binary else inproc_binary(root_dir)
    if not p.exists():
        raise DamperctlError(f"{p} missing: run `make build`" if not binary else f"{p} missing: rebuild the controller")
    return file_sha256(p)


def plan_binary(pl: dict, root_dir) -> Path:
    """The in-process SIL binary a plan's runs go through: its ``binary`` (an out-of-tree
    controller built with the firmware core, sil/external.py), else the project's."""
    return Path(pl["binary"]) if pl.get("binary") else inproc_binary(root_dir)


def worker_root(hint: str) -> Path:
    """The project root on this worker: $DAMPERCTL_ROOT, else the client's root when it is one here."""
    if os.environ.get("DAMPERCTL_ROOT"):
        return find_root()
    return find_root(explicit=hint)


@functools.lru_cache(maxsize=16)
def _base_params(params_path: str):
    return load_params(params_path)


@functools.lru_cache(maxsize=16)
def _parameter_tags(params_path: str) -> dict:
    from ..models import build_model

    return build_model(_base_params(params_path)).parameters


def axis_parameters(params_path: str, axis: str) -> list:
    """The parameters (names, sorted) a plant axis changes on this parameter file's plant, found by
    their role tags (AXIS_ROLES); [] for axes that are no parameter's. An axis that would change
    nothing on this plant is an error, never a silent no-op (DamperctlError naming axis, role, file)."""
    role = AXIS_ROLES.get(axis)
    if role is None:  # device axes (mr_force_scale, f_max_n): the cars with that device (load_sweep checks one has)
        return []
    from ..models.roles import parameters_with_role

    names = parameters_with_role(_parameter_tags(params_path), role)
    if not names:
        raise DamperctlError(
            f"axis {axis}: the plant of {params_path} has no parameter of role {role!r}: the axis would change nothing"
        )
    if axis == "payload_kg" and len(names) != 1:
        raise DamperctlError(
            f"axis {axis}: the plant of {params_path} has {len(names)} parameters of role "
            f"{role!r} ({', '.join(names)}); a payload needs one sprung body"
        )
    return names


def variant_params(params_path: str, values: dict):
    """The parameter set of a point: the file's values with the plant axes applied to the
    parameters of their role (``axis_parameters``)."""
    p = _base_params(params_path)
    v = dict(p.values)
    if values.get("payload_kg"):
        v[axis_parameters(params_path, "payload_kg")[0]] += values["payload_kg"]
    for axis in ("tyre_stiffness_scale", "spring_scale", "damping_scale"):
        if axis in values:
            for k in axis_parameters(params_path, axis):
                v[k] *= values[axis]
    act = dict(p.actuator)
    if "f_max_n" in values:
        act["f_max"] = float(values["f_max_n"])
    devices = copy.deepcopy(p.devices)
    if "mr_force_scale" in values and "mr_damper" in devices:
        for k in MR_FORCE_KEYS:
            devices["mr_damper"][k] *= values["mr_force_scale"]
    return dataclasses.replace(p, values=v, actuator=act, devices=devices)


@functools.lru_cache(maxsize=64)
def _plant_text(params_path: str, overrides: tuple) -> str:
    from ..codegen import gains as codegen
    from ..models import build_model

    prm = variant_params(params_path, dict(overrides))
    tag = hashlib.sha256(json.dumps([Path(params_path).name, overrides]).encode()).hexdigest()
    return codegen.plant_file(build_model(prm), tag if overrides else codegen.input_hash([params_path]))


def plant_json(root_dir, params_rel: str, values: dict) -> str:
    """The plant file (text) of a point's car: nominal when no plant axis is set."""
    over = tuple(sorted((k, values[k]) for k in PLANT_AXES if k in values))
    return _plant_text(str(Path(root_dir) / params_rel), over)


def check_nominal_plants(sweep: Sweep):
    """The plant each run's parameter file builds must be sim/plants/<plant>.json as the build has
    it (else the firmware's gains and the sweep's cars come from different sources)."""
    for r in sweep.runs:
        f = root() / "sim" / "plants" / f"{r.plant}.json"
        if not f.exists():
            raise DamperctlError(f"{f} missing: run `make gains`")
        if plant_json(root(), r.params, {}) != f.read_text():
            raise DamperctlError(f"{f} is not what {r.params} builds now: run `make gains` (and `make build`)")


def _per_sensor(plant: dict, unit: str, value: float) -> str:
    return ",".join(repr(float(value)) if s["unit"] == unit else "0" for s in plant["sensors"])


def sim_args_of(plant: dict, values: dict) -> list:
    """Simulator options of a point's sensor axes (per-sensor lists in the plant's sensor order)."""
    noise = {"m/s^2": values.get("accel_noise_mps2", 0.0), "m": values.get("travel_noise_m", 0.0)}
    bias = {"m/s^2": values.get("accel_bias_mps2", 0.0), "m": values.get("travel_bias_m", 0.0)}
    out = []
    for opt, d in (("--sensor-noise", noise), ("--sensor-bias", bias)):
        if any(d.values()):
            vals = [float(d.get(s["unit"], 0.0)) for s in plant["sensors"]]
            out += [opt, ",".join(repr(v) for v in vals)]
    return out


def road_of(base: dict, values: dict) -> dict:
    road = dict(base)
    if "road_class" in values:
        road["class"] = values["road_class"]
    if "road_seed" in values:
        road["seed"] = int(values["road_seed"])
    if "speed_kmh" in values:
        road["speed_kmh"] = float(values["speed_kmh"])
    if road["type"] != "iso" and ({"road_class", "road_seed"} & set(values)):
        raise DamperctlError(f"road_class / road_seed need an ISO base road (got {road['type']})")
    return road


def weighted_outputs(plant: dict) -> dict:
    """{weighting: [output names]}: the outputs a sweep-path metric of the table reads weighted
    (models.metric_table), in the plant's output order."""
    from ..models import roles as R

    outs = R.tagged_outputs(plant)
    kind = T.plant_kind(plant)
    out = {}
    for met in T.metrics_for(kind, "sweep"):
        if met.weighting:
            names = out.setdefault(met.weighting, [])
            names += [R.name_of(r) for r in T.select(met, outs, []) if R.name_of(r) not in names]
    return {w: [o["name"] for o in outs if o["name"] in names] for w, names in out.items() if names}


def job_of(pl: dict, run: dict, values: dict, plant_text: str, job_id) -> dict:
    plant = json.loads(plant_text)
    road = road_of(pl["road"], values)
    args = [
        *sim_road_args(road),
        "--rate",
        repr(pl["rate_hz"]),
        "--substeps",
        str(pl["substeps"]),
        "--controller",
        run["controller"],
        *run.get("sim_args", []),
        *sim_args_of(plant, values),
        *preview_args(run.get("preview"), values.get("preview_noise_m")),
    ]
    sos = pl.get("sos") or {"wk": pl["wk_sos"]}
    return {
        "id": job_id,
        "args": args,
        "plant": plant,
        "timeout_s": pl["timeout_s"],
        "final_s": FINAL_S,
        "filters": {
            w: {"sos": sos[w], "outputs": names, "running_rms_s": T.MTVV_S}
            for w, names in weighted_outputs(plant).items()
        },
    }


def _num(v):
    return float("nan") if v is None else float(v)


def _crest(peak, rms):
    """peak / rms, 0 for a zero signal (models.comfort.crest_factor's definition)."""
    if peak is None or rms is None:
        return float("nan")
    return float(peak) / float(rms) if rms > 0 else 0.0


# statistic -> f(stats, weighted stats, row, result): the sweep path's implementation of the table's
# statistics (models.metric_table.STATISTICS) from a batch result (docs/INTERFACES.md, "Batch mode")
SWEEP_STATS = {
    "rms": lambda st, w, row, res: _num((w or st)["rms"]),
    "peak": lambda st, w, row, res: _num((w or st)["peak"]),
    "final": lambda st, w, row, res: _num(st["final"]),
    "rms_over_static": lambda st, w, row, res: _num(st["rms"]) / row["static"],
    "vdv": lambda st, w, row, res: _num(w["vdv"]),
    "mtvv": lambda st, w, row, res: _num(w["mtvv"]),
    "crest_factor": lambda st, w, row, res: _crest(w["peak"], w["rms"]),
    "energy": lambda st, w, row, res: _num(st.get("energy")),
    "power_rms": lambda st, w, row, res: _num(st.get("power_rms")),
    "power_peak": lambda st, w, row, res: _num(st.get("power_peak")),
    "power_positive_mean": lambda st, w, row, res: _num(st.get("power_positive_mean")),
    "electrical_power_mean": lambda st, w, row, res: (
        _num(st.get("voltage_sq_mean")) / row["coil_resistance_ohm"] if row.get("coil_resistance_ohm") else None
    ),
    "energy_per_100km": lambda st, w, row, res: T.per_100km(_num(st.get("power_positive_mean")), res.get("speed_mps")),
}


def table_values(res: dict, plant: dict, path: str = "sweep") -> list:
    """[(metric, rows, values)] of every metric of the table on the sweep path, from a batch result."""
    from ..models import roles as R

    outs, acts = R.tagged_outputs(plant), R.tagged_actuators(plant)
    fst = res.get("filtered_stats", {})
    out, done = [], {}
    for met in T.metrics_for(T.plant_kind(plant), path):
        rows = T.select(met, outs, acts)
        if met.of:  # derived from the metrics above (models.metric_table.derive): one column
            v = T.derive(met, done)
            out.append((met, rows[:1] if v is not None else [], [v] if v is not None else []))
            continue
        vals = []
        for row in rows:
            name = R.name_of(row)
            st = res["forces"][name] if met.role == "actuator_force" else res["outputs"][name]
            w = fst.get(met.weighting, {}).get(name) if met.weighting else None
            if met.weighting and w is None:
                raise DamperctlError(f"batch result has no {met.weighting}-weighted statistics of {name} ({met.key})")
            vals.append(SWEEP_STATS[met.stat](st, w, row, res))
        if any(v is None for v in vals):  # no value on this run (a per-distance metric standing still)
            continue
        out.append((met, rows, vals))
        done[met.key] = T.shaped(met, vals)
    return out


def result_metrics(res: dict, plant: dict) -> dict:
    """The metric set of the table's sweep path (models.metric_table; the same definitions as the
    log path, sil.metrics) from a batch result's statistics, lists flattened to one column per
    corner / seat / actuator (``<key>_<location>``)."""
    m = {}
    for met, rows, vals in table_values(res, plant):
        m.update(T.flat(met, rows, vals))
    return m


def bump_stop_columns(plant: dict) -> list:
    """[(column, bump stop [m])] of a plant's peak suspension travel columns (``result_metrics``
    layout) with the bump stop of each corner (models.roles.bump_stops; none declared: [])."""
    from ..models import roles as R

    stops = R.bump_stops(plant)
    met = T.find("susp_travel", "peak")
    if not stops or "sweep" not in met.paths:
        return []
    rows = T.select(met, R.tagged_outputs(plant), [])
    cols = list(T.flat(met, rows, [0.0] * len(rows)))
    return [(c, R.bump_stop_at(stops, R.location_of(r))) for c, r in zip(cols, rows)]


def flag_bump_stop(row: dict, plant: dict) -> None:
    """Set ``past_bump_stop`` (True when a corner's peak travel exceeds its bump stop) and
    ``peak_travel_m`` (the worst corner's) on an ok result row of a plant that declares a stop."""
    cols = [(c, stop) for c, stop in bump_stop_columns(plant) if stop is not None and c in row]
    if not cols:
        return
    row["peak_travel_m"] = max(row[c] for c, _ in cols)
    row["past_bump_stop"] = any(row[c] > stop for c, stop in cols)


def ratio_columns(plant: dict) -> list:
    """The metric columns of a plant with a ratio column (controlled / passive): metrics whose
    table entry allows it (not the actuator force, zero on the passive car; not the final means)."""
    from ..models import roles as R

    outs, acts = R.tagged_outputs(plant), R.tagged_actuators(plant)
    cols = []
    for met in T.metrics_for(T.plant_kind(plant), "sweep"):
        if met.ratio:
            rows = T.select(met, outs, acts)
            cols += list(T.flat(met, rows, [0.0] * len(rows)))
    return cols


# the firmware supervisor at the end of a run (the batch result's "supervisor", fw_app_status):
# its trips (entries into FAILSAFE), its state (0 INIT, 1 RUN, 2 FAILSAFE, 3 PASSIVE) and the
# FW_FAULT_* bits of its latest fault (sil.external.fault_text names them)
SUPERVISOR = {"supervisor_trips": "faults", "supervisor_state": "state", "supervisor_fault_reason": "fault_reason"}
COUNTS = ("steps", "commands_missing", "commands_invalid", *SUPERVISOR)


def comfort_columns(plant: dict) -> list:
    """The columns of the comfort figure: the W_k RMS of the plant's comfort role (the seats when
    it has seats, else the body; models.roles.comfort_role)."""
    from ..models import roles as R

    outs = R.tagged_outputs(plant)
    role = R.comfort_role(outs)
    met = next(
        m
        for m in T.metrics_for(T.plant_kind(plant), "sweep")
        if m.role == role and m.stat == "rms" and m.weighting == "wk"
    )
    rows = T.select(met, outs, [])
    return list(T.flat(met, rows, [0.0] * len(rows)))


def wk_ratio(design: dict, base: dict, plant: dict) -> float:
    """The comfort figure of a design on a point: W_k RMS controlled / passive on the same car and
    road; the worst seat's when the plant has passengers, else the body's (``comfort_columns``)."""
    keys = comfort_columns(plant)
    return max(design[k] / base[k] if base.get(k) else float("nan") for k in keys)


def _failed_row(row: dict, status: str, message: str) -> dict:
    row.update(status=status, exit_code=-1, message=message)
    return row


def run_points(pl: dict, pts: list) -> list:
    """The Dask task: every run of the given points through one ``damperctl-sil-inproc --batch``
    process. Returns one row (dict) per (point, run); a run that fails is a row with its status
    and message. Never raises for a run's failure (only when this worker cannot run at all)."""
    rdir = worker_root(pl["root"])
    exe = plan_binary(pl, rdir)
    sha = binary_sha256(rdir, exe)
    if sha != pl["binary_sha256"]:
        raise DamperctlError(
            f"worker {os.uname().nodename}: {exe} differs from the client's "
            f"build (sha256 {sha[:12]} vs {pl['binary_sha256'][:12]}): same commit, `make build`"
        )
    jobs, rows, plants = [], [], {}
    for pid, values in pts:
        for run in pl["runs"]:
            row = {
                "point": pid,
                "run": run["run"],
                "role": run["role"],
                "controller": run["controller"],
                "plant": run["plant"],
                **{a: values[a] for a in pl["axes"]},
            }
            rows.append(row)
            try:
                text = plant_json(rdir, run["params"], values)
                job = job_of(pl, run, values, text, len(jobs))
            except (DamperctlError, ConfigError, ValueError, ArithmeticError) as e:
                _failed_row(row, "bad_point", str(e))
                continue
            plants[len(jobs)] = (row, job["plant"])
            jobs.append(job)
    env = dict(os.environ)
    done = {}
    if jobs:
        text = "".join(json.dumps(j) + "\n" for j in jobs)
        timeout = 30 + len(jobs) * (pl["timeout_s"] + 5)
        try:
            p = subprocess.run(
                [str(exe), "--batch", "-"],
                input=text,
                capture_output=True,
                text=True,
                timeout=timeout,
                env=env,
            )
            for line in p.stdout.splitlines():
                if line.strip():
                    r = json.loads(line)
                    done[r["id"]] = r
            tail = f"batch exited {p.returncode}: {p.stderr.strip()[-300:]}"
            if p.returncode < 0:
                # killed by a signal (the worker going down, Ctrl-C): no run failed, the task did;
                # raising lets Dask run it again elsewhere instead of recording failed rows
                raise DamperctlError(f"damperctl-sil-inproc --batch killed by signal {-p.returncode}")
        except subprocess.TimeoutExpired:
            tail = f"batch process timed out after {timeout:.0f} s"
    plant_of = {}
    for jid, (row, plant) in plants.items():
        plant_of[(row["point"], row["run"])] = plant
        r = done.get(jid)
        if r is None:
            _failed_row(row, "error", f"no result from the batch process ({tail})")
            continue
        row.update(status=r["status"], exit_code=int(r["exit_code"]), message=r["message"])
        sup = r.get("supervisor") or {}
        for k in COUNTS:
            row[k] = int(sup.get(SUPERVISOR[k], -1)) if k in SUPERVISOR else int(r.get(k) or 0)  # -1: not reported
        if r["status"] == STATUS_OK:
            row.update(result_metrics(r, plant))
            flag_bump_stop(row, plant)
    # ratios: each design row against its baseline row of the same point
    by = {(row["point"], row["run"]): row for row in rows}
    for run in pl["runs"]:
        if run["role"] != "design":
            continue
        for pid, _ in pts:
            row, base = by[(pid, run["run"])], by[(pid, run["baseline"])]
            if row["status"] != STATUS_OK or base["status"] != STATUS_OK:
                if row["status"] == STATUS_OK:
                    _failed_row(row, "baseline_failed", f"its passive run {run['baseline']}: {base['message']}")
                continue
            plant = plant_of[(pid, run["run"])]
            for k in ratio_columns(plant):
                if k in row:
                    b = base.get(k)
                    row[f"ratio_{k}"] = row[k] / b if b else float("nan")
            row["wk_ratio"] = wk_ratio(row, base, plant)
    return rows
