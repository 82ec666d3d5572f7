"""Design files (designs/*.yaml): which plant, which measurements, which weights; and the
synthesis + discretization pipeline that turns one into a checked discrete controller.

Output of ``run_design``: a ``Design`` with the continuous controller (SI: measurements -> N),
the discrete one at the firmware rate, gamma, order and the discrete closed-loop check.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import control
import numpy as np

from .config import Field, check, load_yaml
from .errors import ConfigError, DamperctlError
from .models import build_model
from .params import load_params
from .synthesis import hinf
from .synthesis import weights as W
from .synthesis.discrete import discrete_closed_loop, discretize_controller, spectral_radius

ROOT = Path(__file__).resolve().parents[2]

DESIGN_SPEC = {
    "design": Field(str),
    "description": Field(str, required=False, default=""),
    "plant": Field(str),
    "variants": Field(dict, required=False, default={}),
    "method": Field(str, choices=("hinf",)),
    "measurements": Field(list),
    "sensor_ranges": Field(dict),
    "scaling": Field(dict),
    "road_filter": Field(dict),
    "performance": Field(list),
    "weights": Field(dict),
    "gamma_factor": Field(float, lo=1.0, hi=10.0),
    "discretization": Field(dict),
}
WEIGHT_NAMES = ("W_zs", "W_zu", "W_zs2", "W_u", "W_n")


@dataclass
class Design:
    name: str
    path: Path
    plant_path: Path
    plant: object
    measurements: list
    sensor_ranges: dict
    K: control.StateSpace
    Kd: control.StateSpace
    dt: float
    gamma: float
    gamma_opt: float
    discrete_radius: float
    continuous_cl_max_real: float
    inputs: list = field(default_factory=list)      # files the design was made from

    @property
    def order(self):
        return self.K.nstates

    def summary(self):
        return (f"{self.name}: gamma {self.gamma:.4g} (opt {self.gamma_opt:.4g}), order {self.order}, "
                f"discrete at {1 / self.dt:.0f} Hz, closed-loop spectral radius {self.discrete_radius:.6f}")


def load_design_file(path):
    path = Path(path)
    d = check(path, "", load_yaml(path), DESIGN_SPEC)
    if path.stem != d["design"]:
        raise ConfigError(path, "design", d["design"], f"must equal the file name {path.stem!r}")
    return d


def run_design(path, overrides: dict | None = None) -> Design:
    """Synthesize the design of file ``path``; ``overrides`` replaces top-level keys (tuning)."""
    path = Path(path)
    d = load_design_file(path)
    if overrides:
        d = check(path, "", {**d, **overrides}, DESIGN_SPEC)
    plant_path = (ROOT / d["plant"]).resolve()
    if not plant_path.exists():
        raise ConfigError(path, "plant", d["plant"], "no such parameter file")
    params = load_params(plant_path, overrides=d["variants"])
    plant = build_model(params)
    meas = d["measurements"]
    for i, m in enumerate(meas):
        if m not in plant.signals:
            raise ConfigError(path, f"measurements[{i}]", m, f"plant has no such signal (has: {', '.join(plant.signals)})")
    if meas != plant.default_sensors:
        raise ConfigError(path, "measurements", meas,
                          f"must be the plant's sensor list {plant.default_sensors} (the simulator publishes those)")
    ranges = {}
    for m in meas:
        r = d["sensor_ranges"].get(m)
        if not (isinstance(r, list) and len(r) == 2 and all(isinstance(v, (int, float)) for v in r) and r[0] < r[1]):
            raise ConfigError(path, f"sensor_ranges.{m}", r, "expected [min, max] with min < max")
        ranges[m] = (float(r[0]), float(r[1]))
    scales = {k: float(v) for k, v in d["scaling"].items()}
    if "force" not in scales:
        raise ConfigError(path, "scaling.force", None, "missing: newtons per design unit of force")
    wts = {}
    for name in WEIGHT_NAMES:
        if name not in d["weights"]:
            raise ConfigError(path, f"weights.{name}", None, "missing weight")
        wts[name] = W.from_config(path, f"weights.{name}", d["weights"][name])
    unknown = set(d["weights"]) - set(WEIGHT_NAMES)
    if unknown:
        k = sorted(unknown)[0]
        raise ConfigError(path, f"weights.{k}", d["weights"][k], f"unknown weight (allowed: {', '.join(WEIGHT_NAMES)})")
    perf = []
    for i, p in enumerate(d["performance"]):
        p = check(path, f"performance[{i}]", p, {"signal": Field(str), "weight": Field(str, choices=WEIGHT_NAMES)})
        if p["signal"] not in plant.signals:
            raise ConfigError(path, f"performance[{i}].signal", p["signal"], "plant has no such signal")
        perf.append((p["signal"], wts[p["weight"]]))
    rf = check(path, "road_filter", d["road_filter"], {"corner_hz": Field(float, positive=True), "gain": Field(float, positive=True)})
    disc = check(path, "discretization", d["discretization"],
                 {"rate_hz": Field(float, lo=50.0, hi=100000.0), "method": Field(str, choices=("tustin", "zoh"))})
    n_gain = float(np.abs(wts["W_n"](0)))
    P, _ = hinf.generalized_plant(plant, meas, perf, {"W_u": wts["W_u"]}, n_gain, scales,
                                  2 * np.pi * rf["corner_hz"], rf["gain"])
    try:
        Ks, _, gamma, gopt, _ = hinf.synthesize(P, len(meas), len(plant.model.actuators), d["gamma_factor"])
    except hinf.SynthesisError as e:
        raise DamperctlError(f"{path}: {e}") from None
    K = hinf.scale_controller(Ks, [scales.get(m, 1.0) for m in meas], scales["force"])
    dt = 1.0 / disc["rate_hz"]
    Kd = discretize_controller(K, dt, disc["method"])
    from .analysis import closed_loop
    cl = closed_loop(plant, K, meas, [])
    cmax = float(np.max(np.real(np.linalg.eigvals(cl.A))))
    dcl = discrete_closed_loop(plant, Kd, meas, [], dt)
    rho = spectral_radius(dcl)
    if cmax >= 0:
        raise DamperctlError(f"{path}: continuous closed loop unstable (max real part {cmax:g})")
    if rho >= 1.0:
        raise DamperctlError(f"{path}: discrete controller at {disc['rate_hz']:g} Hz does not stabilise the "
                             f"ZOH-sampled plant (spectral radius {rho:.6f})")
    return Design(d["design"], path, plant_path, plant, meas, ranges, K, Kd, dt, gamma, gopt, rho, cmax,
                  inputs=[plant_path, path])
