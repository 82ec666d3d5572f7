"""Design files (designs/*.yaml): which plant, which measurements, which weights; and the
synthesis + discretization pipeline that turns one into a checked discrete controller.

Output of ``run_design``: a ``Design`` with the continuous controller (SI: measurements -> N),
the discrete one at the firmware rate, gamma, order and the discrete closed-loop check.

A design's name is its file's name (``designs/quarter_hinf.yaml`` -> ``quarter_hinf``: the gain
header, the firmware's design table and the scenarios' ``controller:`` use it), so a copy under a
new name is a new design. The name must be a C identifier (lower case). The ``design:`` key is
optional and descriptive: when it differs from the file name, a note says which name is used.
"""

from __future__ import annotations

import re
import sys
from dataclasses import dataclass, field
from pathlib import Path

import control
import numpy as np

from ..config.errors import ConfigError, DamperctlError
from ..config.files import Field, check, is_finite_number, load_yaml, project_path
from ..config.params import load_params
from ..config.root import root
from ..models import build_model
from . import hinf
from . import weights as W
from .discrete import discrete_closed_loop, discretize_controller, spectral_radius


COMMON_SPEC = {
    "design": Field(str, required=False, default=None),  # descriptive: the name is the file name
    "description": Field(str, required=False, default=""),
    "plant": Field(str),
    "variants": Field(dict, required=False, default={}),
    # your car: parameter values replacing the parameter file's (SI), e.g. {m: 1100.0, k: 22000.0}
    "parameters": Field(dict, required=False, default={}),
    # acceptance limits of `damperctl try` (reports/acceptance.py), beside the scenario's defaults
    "limits": Field(list, required=False, default=[]),
    "method": Field(str, choices=("hinf", "lqg", "semiactive", "law")),
    "measurements": Field(list),
    "sensor_ranges": Field(dict),
    "discretization": Field(dict),
    # semi-active: also emit <design>_clipped (clipped-optimal law on the measured device force)
    "clipped": Field(dict, required=False, default=None),
    # the actuator the design is for: a variant of the parameter file's actuator.variants
    # (models/actuators.py); its lag and delay enter the synthesis and every linear check
    "actuator": Field(str, required=False, default="ideal"),
    # order of the Pade approximation of the actuator's delay in the synthesis
    "actuator_pade_order": Field(int, required=False, default=2, lo=1, hi=6),
    # road preview feedforward over the ROAD_PREVIEW buffer, added to this design's feedback
    # (synthesis/preview.py PREVIEW_SPEC; docs/DESIGN_NOTES.md "Preview control")
    "preview": Field(dict, required=False, default=None),
}
METHOD_SPECS = {
    "hinf": {
        "scaling": Field(dict),
        "road_filter": Field(dict),
        "performance": Field(list),
        "weights": Field(dict),
        "gamma_factor": Field(float, lo=1.0, hi=10.0),
        # robustness additions (synthesis/hinf.py): body-force disturbance weight and the
        # accelerometer washout inside the design; optional so that a thesis-only design loads
        "body_force": Field(dict, required=False, default=None),
        "accel_highpass": Field(dict, required=False, default=None),
    },
    "lqg": {
        "known_input": Field((str, type(None)), required=False, default=None),
        "regulated": Field(dict),
        "control_weight": Field(float, positive=True),
        "ground_noise": Field(float, positive=True),
        "sensor_noise": Field(dict),
        # a vehicle: the road r = 1 / (s + 2 pi corner_hz) w, w of intensity ground_noise (synthesis/lqg.py)
        "road_filter": Field(dict, required=False, default=None),
    },
    # semi-active laws for an MR-damper car (synthesis/semiactive.py)
    "semiactive": {
        "law": Field(dict),
        "estimator": Field(dict),
        "voltage_law": Field(str, choices=("clipped_optimal", "modified_clipped")),
        "v_max": Field(float, positive=True, hi=1000.0),
        # [N] limit of f_c (u_min/u_max of the header); the modified clipped law gives v_max at it
        "force_limit": Field(float, positive=True, hi=1e6, required=False, default=None),
    },
    # the same laws on a force-actuated car, not clipped (active skyhook / groundhook baselines)
    "law": {
        "law": Field(dict),
        "estimator": Field(dict),
    },
}
DESIGN_SPEC = {**COMMON_SPEC, **METHOD_SPECS["hinf"]}  # kept for tuning overrides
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
    inputs: list = field(default_factory=list)  # files the design was made from
    method: str = "hinf"
    clipped: dict | None = None  # {v_max} for a semi-active (clipped) variant
    known_input: str | None = None
    actuator: object = None  # models.actuators.ActuatorDynamics the design is for (None: ideal)
    preview: object = None  # synthesis.preview.PreviewGains: the road preview feedforward (None: none)
    law: dict | None = None  # method law: the checked law (synthesis/semiactive.py)

    @property
    def order(self):
        return self.K.nstates

    def summary(self):
        if self.method == "semiactive":
            law = self.clipped["law"]
            pars = ", ".join(f"{k} {v:g}" for k, v in law.items() if k != "type")
            return (
                f"{self.name}: semi-active {law['type']} law ({pars}), order {self.order}, discrete at "
                f"{1 / self.dt:.0f} Hz, MR voltage by the {self.clipped['voltage_law']} law"
            )
        if self.method == "hinf":
            head = f"{self.name}: gamma {self.gamma:.4g} (opt {self.gamma_opt:.4g})"
        elif self.method == "law":
            law = self.law
            pars = ", ".join(f"{k} {v:g}" for k, v in law.items() if k != "type")
            head = f"{self.name}: active {law['type']} law ({pars})"
        else:
            head = f"{self.name}: LQG"
        return (
            f"{head}, order {self.order}, discrete at {1 / self.dt:.0f} Hz, "
            f"closed-loop spectral radius {self.discrete_radius:.6f}"
        )


def _spec(raw):
    method = raw.get("method") if isinstance(raw, dict) else None
    return {**COMMON_SPEC, **(METHOD_SPECS.get(method, {}) if isinstance(method, str) else {})}


NAME = re.compile(r"[a-z_][a-z0-9_]*")
_noted: set = set()


def load_design_file(path):
    path = Path(path)
    raw = load_yaml(path)
    d = check(path, "", raw, _spec(raw))
    name = path.stem
    if not NAME.fullmatch(name):
        raise ConfigError(
            path,
            "file name",
            name,
            "a design is named after its file, which must be a lower-case "
            "C identifier (letters, digits, _), e.g. designs/my_design.yaml",
        )
    if d["design"] is not None and d["design"] != name and path.resolve() not in _noted:
        _noted.add(path.resolve())
        print(
            f"note: {path}: design: {d['design']!r} is not the file name; the design is named {name!r} "
            "(after its file)",
            file=sys.stderr,
        )
    d["design"] = name
    return d


def apply_parameters(params, values: dict, path) -> None:
    """Replace parameter values of loaded ``params`` (config.params.PlantParams) by ``values``
    {name: SI value}: a design's ``parameters:`` (your car on a shipped parameter file). Unknown
    names and out-of-range values are ConfigError naming ``path`` and ``parameters.<name>``."""
    from ..config.files import check_value
    from ..config.params import PLANT_PARAMETERS

    spec = PLANT_PARAMETERS[params.plant]
    for name, v in values.items():
        if name not in spec:
            raise ConfigError(
                path,
                f"parameters.{name}",
                v,
                f"unknown parameter for plant {params.plant} (allowed: {', '.join(spec)})",
            )
        params.values[name] = float(check_value(path, f"parameters.{name}", v, spec[name]))


def design_actuator(path, d, params):
    """The ActuatorDynamics of a design's ``actuator:`` (None for the ideal actuator)."""
    from ..models.actuators import IDEAL, variants_of

    name = d.get("actuator") or IDEAL
    if name == IDEAL:
        return None
    variants = variants_of(params)
    if name not in variants:
        raise ConfigError(
            path,
            "actuator",
            name,
            f"no such actuator variant in {params.path.name} (known: {', '.join([IDEAL, *sorted(variants)])})",
        )
    return variants[name]


def _referenced(load, target, by, key, **kw):
    """load(target, **kw); its ConfigError names the referencing file and key as well."""
    try:
        return load(target, **kw)
    except ConfigError as e:
        raise ConfigError(e.path, f"{e.key} (in the file {by} names as {key})", e.value, e.problem) from None


def _preview_roles(plant) -> dict:
    """The outputs a wheelbase preview is designed for, by their declared roles: comfort (the
    seats' accelerations, or the body's without seats), suspension travel, tyre load."""
    sig = [plant.signal(o) for o in plant.default_outputs]
    seats = [s.name for s in sig if s.role == "seat_acc"]
    return {
        "comfort": seats or [s.name for s in sig if s.role == "body_acc"],
        "travel": [s.name for s in sig if s.role == "susp_travel"],
        "tyre": [s.name for s in sig if s.role == "tyre_load"],
    }


def run_design(path, overrides: dict | None = None) -> Design:
    """Synthesize the design of file ``path``; ``overrides`` replaces top-level keys (tuning)."""
    path = Path(path)
    d = load_design_file(path)
    if overrides:
        d = check(path, "", {k: v for k, v in {**d, **overrides}.items() if v is not None}, _spec(d))
    plant_path = project_path(path, "plant", d["plant"], [root()], "parameter file")
    from ..config.params import VARIANT_KEYS

    check(path, "variants", d["variants"], {k: Field(str, required=False, choices=v) for k, v in VARIANT_KEYS.items()})
    params = _referenced(load_params, plant_path, path, "plant", overrides=d["variants"])
    apply_parameters(params, d["parameters"], path)
    plant = build_model(params)
    meas = d["measurements"]
    for i, m in enumerate(meas):
        if not isinstance(m, str):
            raise ConfigError(path, f"measurements[{i}]", m, "expected a signal name")
        if m not in plant.signals:
            raise ConfigError(
                path, f"measurements[{i}]", m, f"plant has no such signal (has: {', '.join(plant.signals)})"
            )
    if meas != plant.default_sensors:
        raise ConfigError(
            path,
            "measurements",
            meas,
            f"must be the plant's sensor list {plant.default_sensors} (the simulator publishes those)",
        )
    ranges = {}
    extra = sorted(set(map(str, d["sensor_ranges"])) - set(map(str, meas)))
    if extra:
        raise ConfigError(
            path,
            f"sensor_ranges.{extra[0]}",
            d["sensor_ranges"].get(extra[0]),
            f"unknown key: not a measurement (measurements: {', '.join(map(str, meas))})",
        )
    for m in meas:
        r = d["sensor_ranges"].get(m)
        if not (isinstance(r, list) and len(r) == 2 and all(is_finite_number(v) for v in r) and r[0] < r[1]):
            raise ConfigError(path, f"sensor_ranges.{m}", r, "expected [min, max] with min < max")
        ranges[m] = (float(r[0]), float(r[1]))
    disc = check(
        path,
        "discretization",
        d["discretization"],
        {"rate_hz": Field(float, lo=50.0, hi=100000.0), "method": Field(str, choices=("tustin", "zoh"))},
    )
    if d["method"] == "semiactive":
        return _semiactive_design(path, d, plant_path, plant, meas, ranges, disc)
    clipped = _check_clipped(path, d, meas)
    act = design_actuator(path, d, params)
    if act is not None and d["method"] != "hinf":
        raise ConfigError(path, "actuator", d["actuator"], "an actuator variant is for H-infinity designs")
    law = _check_law_design(path, d, plant, meas) if d["method"] == "law" else None
    try:
        if d["method"] == "lqg":
            K, gamma, gopt = _lqg(path, d, plant, meas), float("nan"), float("nan")
        elif law is not None:
            from .semiactive import vehicle_law_controller

            K, gamma, gopt = vehicle_law_controller(law[0], law[1], plant, meas), float("nan"), float("nan")
        else:
            K, gamma, gopt = _hinf(path, d, plant, meas, act)
        dt = 1.0 / disc["rate_hz"]
        Kd = discretize_controller(K, dt, disc["method"])
        if plant.model.Bg is not None:
            from .lqg import building_closed_loop

            known = d.get("known_input")
            cl = building_closed_loop(plant, K, meas, [], known)
            cmax = float(np.max(np.real(np.linalg.eigvals(cl.A))))
            rho = _building_discrete_radius(plant, Kd, meas, dt)
        else:
            from .analysis import closed_loop

            if act is not None:
                act.delay_samples(dt)  # a whole number of periods (ValueError otherwise)
            rho = spectral_radius(discrete_closed_loop(plant, Kd, meas, [], dt, actuator=act))
            if act is None:
                cl = closed_loop(plant, K, meas, [])
                cmax = float(np.max(np.real(np.linalg.eigvals(cl.A))))
            else:  # the loop with the actuator's lag and exact delay exists sampled only
                cmax = float(np.log(rho) / dt) if rho > 0 else -np.inf
    except (np.linalg.LinAlgError, ValueError, ArithmeticError) as e:
        # valid but extreme numbers (weights, scalings, noise) can break the numerics
        raise DamperctlError(
            f"{path}: synthesis failed numerically ({type(e).__name__}: {e}); check the "
            "magnitudes of weights, scalings and noise levels"
        ) from None
    if not np.isfinite(cmax) or cmax >= 0:
        raise DamperctlError(f"{path}: continuous closed loop unstable (max real part {cmax:g})")
    if not np.isfinite(rho) or rho >= 1.0:
        raise DamperctlError(
            f"{path}: discrete controller at {disc['rate_hz']:g} Hz does not stabilise the "
            f"ZOH-sampled plant (spectral radius {rho:.6f})"
        )
    preview = None
    if d["preview"] is not None:
        from .preview import PREVIEW_SPEC, synthesize, synthesize_wheelbase

        spec = check(path, "preview", d["preview"], PREVIEW_SPEC)
        if clipped is not None or act is not None or plant.model.Bg is not None:
            raise ConfigError(
                path, "preview", "...", "road preview is for a force-actuated car with the ideal actuator"
            )
        try:
            if spec["source"] == "wheelbase":
                preview = synthesize_wheelbase(plant, Kd, meas, dt, spec, _preview_roles(plant))
            else:
                preview = synthesize(plant, Kd, meas, dt, spec)
        except ValueError as e:
            raise ConfigError(path, "preview", "...", str(e)) from None
    return Design(
        d["design"],
        path,
        plant_path,
        plant,
        meas,
        ranges,
        K,
        Kd,
        dt,
        gamma,
        gopt,
        rho,
        cmax,
        inputs=[plant_path, path],
        method=d["method"],
        clipped=clipped,
        known_input=d.get("known_input"),
        actuator=act,
        preview=preview,
        law=None if law is None else law[0],
    )


def _check_law_design(path, d, plant, meas):
    """(law, estimator) of a method ``law`` design, checked: a law of synthesis/semiactive.py on a
    force-actuated car whose accelerometers observe the body at every actuator and which measures
    every actuator's travel (semiactive.corner_mixing)."""
    from . import semiactive as SA

    if getattr(plant, "device", None) == "mr_damper" or plant.model.Bg is not None:
        raise ConfigError(
            path, "plant", d["plant"], "method law is for a force-actuated car (an MR car: method semiactive)"
        )
    if d["clipped"] is not None:
        raise ConfigError(path, "clipped", d["clipped"], "a clipped law is method semiactive on the MR car")
    law = SA.check_law(path, d["law"])
    try:
        SA.corner_mixing(plant, meas)  # every corner's body acceleration and travel from the sensors
        if law["type"] == "lq" and len(plant.model.actuators) != 1:
            raise ValueError("the lq law is a quarter-car law (two masses, one damper)")
    except ValueError as e:
        raise ConfigError(path, "measurements", meas, f"method law: {e}") from None
    return law, SA.check_estimator(path, d["estimator"])


def _semiactive_design(path, d, plant_path, plant, meas, ranges, disc):
    """A semi-active law (synthesis/semiactive.py): the demanded force f_c from the car's sensors,
    discretized; its firmware variant is the design itself with the design's voltage law. No
    closed-loop stability check of the linear law: the damper follows f_c only while it is
    dissipative, and a dissipative device cannot destabilise the car."""
    from . import semiactive as SA

    if getattr(plant, "device", None) != "mr_damper" or meas != SA.MEASUREMENTS:
        raise ConfigError(
            path,
            "plant",
            d["plant"],
            f"a semi-active law needs an MR-damper car measuring {SA.MEASUREMENTS} (e.g. params/quarter_car_mr.yaml)",
        )
    law = SA.check_law(path, d["law"])
    est = SA.check_estimator(path, d["estimator"])
    K = SA.semiactive_controller(law, est, plant)
    dt = 1.0 / disc["rate_hz"]
    Kd = discretize_controller(K, dt, disc["method"])
    rho = float(np.max(np.abs(np.linalg.eigvals(Kd.A))))  # the law's own filters
    return Design(
        d["design"],
        path,
        plant_path,
        plant,
        meas,
        ranges,
        K,
        Kd,
        dt,
        float("nan"),
        float("nan"),
        rho,
        float(np.max(np.real(np.linalg.eigvals(K.A)))),
        inputs=[plant_path, path],
        method="semiactive",
        clipped={
            "v_max": d["v_max"],
            "voltage_law": d["voltage_law"],
            "law": law,
            "estimator": est,
            "force_limit": d["force_limit"],
        },
        known_input="damper_force",
    )


CLIPPED_SPEC = {
    "v_max": Field(float, positive=True, hi=1000.0),
    "plant": Field(str, required=False),
    "force_range": Field(list, required=False),
}


def _check_clipped(path, d, meas):
    """The `clipped` section (semi-active variants, codegen.gains.clipped_io): v_max; either the
    design's own measured damper force (lqg known_input) or another plant with force_range."""
    if d.get("clipped") is None:
        return None
    c = check(path, "clipped", d["clipped"], CLIPPED_SPEC)
    if c["plant"] is None:
        c.pop("plant")
        if d.get("known_input") not in meas:
            raise ConfigError(
                path,
                "clipped",
                d["clipped"],
                "without `plant`, the design must measure the damper force as its known_input (method lqg)",
            )
        c.pop("force_range")
        return c
    p = project_path(path, "clipped.plant", c["plant"], [root()], "parameter file")
    fr = c["force_range"]
    if not (isinstance(fr, list) and len(fr) == 2 and all(is_finite_number(v) for v in fr) and fr[0] < fr[1]):
        raise ConfigError(path, "clipped.force_range", fr, "expected [min, max] [N] with min < max")
    other = build_model(_referenced(load_params, p, path, "clipped.plant"))
    want = list(meas) + ["damper_force"]
    if other.default_sensors != want:
        raise ConfigError(
            path,
            "clipped.plant",
            c["plant"],
            f"its sensors {other.default_sensors} must be the design's plus damper_force ({want})",
        )
    return c


def _numbers(path, key, d):
    """{name: float} of a mapping of numbers (scaling, regulated), named errors otherwise."""
    if not isinstance(d, dict):
        raise ConfigError(path, key, d, "expected a mapping name: number")
    out = {}
    for k, v in d.items():
        if not isinstance(k, str):
            raise ConfigError(path, f"{key}.{k!r}", k, "keys must be strings")
        if not is_finite_number(v) or not v > 0:
            raise ConfigError(path, f"{key}.{k}", v, "expected a positive finite number")
        out[k] = float(v)
    return out


def _building_discrete_radius(plant, Kd, meas, dt):
    """Spectral radius of the sampled building loop: ZOH plant, measurements at t_k with the
    command held from the previous period (as the simulator measures)."""
    from ..models.building import building_ss

    A, Bu, _, Cy, Dyu, _ = building_ss(plant, meas)
    Gd = control.c2d(control.ss(A, Bu, Cy, Dyu), dt, method="zoh")
    n, nk = A.shape[0], Kd.nstates
    # state [x; u_prev; xk]; u_k = Ck xk + Dk y_k, y_k = Cy x + Dyu u_prev
    Ck, Dk = Kd.C, Kd.D
    Acl = np.zeros((n + 1 + nk, n + 1 + nk))
    Acl[:n, :n] = Gd.A + Gd.B @ Dk @ Cy
    Acl[:n, n : n + 1] = Gd.B @ Dk @ Dyu
    Acl[:n, n + 1 :] = Gd.B @ Ck
    Acl[n : n + 1, :n] = Dk @ Cy
    Acl[n : n + 1, n : n + 1] = Dk @ Dyu
    Acl[n : n + 1, n + 1 :] = Ck
    Acl[n + 1 :, :n] = Kd.B @ Cy
    Acl[n + 1 :, n : n + 1] = Kd.B @ Dyu
    Acl[n + 1 :, n + 1 :] = Kd.A
    return float(np.max(np.abs(np.linalg.eigvals(Acl))))


def _lqg(path, d, plant, meas):
    from .lqg import lqg

    known = d["known_input"]
    if known is not None and known not in meas:
        raise ConfigError(path, "known_input", known, "must be one of the measurements")
    regulated = _numbers(path, "regulated", d["regulated"])
    for k in regulated:
        if k not in plant.signals:
            raise ConfigError(path, f"regulated.{k}", regulated[k], "plant has no such signal")
    noise = {}
    for m in meas:
        if m == known:
            continue
        v = d["sensor_noise"].get(m)
        if not is_finite_number(v) or not v > 0:
            raise ConfigError(path, f"sensor_noise.{m}", v, "expected a positive sigma [SI]")
        noise[m] = float(v)
    corner = None
    if plant.model.Bg is None:
        if d["road_filter"] is None:
            raise ConfigError(path, "road_filter", None, "a vehicle LQG needs road_filter: {corner_hz} [Hz]")
        corner = check(path, "road_filter", d["road_filter"], {"corner_hz": Field(float, positive=True, hi=10.0)})[
            "corner_hz"
        ]
    elif d["road_filter"] is not None:
        raise ConfigError(path, "road_filter", d["road_filter"], "a building's disturbance is the ground acceleration")
    try:
        return lqg(plant, meas, known, regulated, d["control_weight"], d["ground_noise"], noise, corner).K
    except DamperctlError as e:
        raise DamperctlError(f"{path}: {e}") from None


def _hinf(path, d, plant, meas, act=None):
    scales = _numbers(path, "scaling", d["scaling"])
    if "force" not in scales:
        raise ConfigError(path, "scaling.force", None, "missing: newtons per design unit of force")
    wts = {}
    bad = [k for k in d["weights"] if not isinstance(k, str)]
    if bad:
        raise ConfigError(path, f"weights.{bad[0]!r}", bad[0], "keys must be weight names (strings)")
    for name in WEIGHT_NAMES:
        if name not in d["weights"]:
            raise ConfigError(path, f"weights.{name}", None, "missing weight")
        wts[name] = W.from_config(path, f"weights.{name}", d["weights"][name])
    # beside the thesis's five, a design may name more performance weights (e.g. W_zs_rear: a rear
    # stroke weighted apart from the front one); each must be used by a performance entry
    extra = sorted(k for k in d["weights"] if k not in WEIGHT_NAMES)
    for k in extra:
        if not (k.startswith("W_") and k[2:].replace("_", "").isalnum()):
            raise ConfigError(path, f"weights.{k}", d["weights"][k], "a weight name is W_<letters, digits, _>")
        if not any(isinstance(p, dict) and p.get("weight") == k for p in d["performance"]):
            raise ConfigError(path, f"weights.{k}", d["weights"][k], "unused: no performance entry names this weight")
        wts[k] = W.from_config(path, f"weights.{k}", d["weights"][k])
    names = WEIGHT_NAMES + tuple(extra)
    perf = []
    for i, p in enumerate(d["performance"]):
        p = check(path, f"performance[{i}]", p, {"signal": Field(str), "weight": Field(str, choices=names)})
        if p["signal"] not in plant.signals:
            raise ConfigError(path, f"performance[{i}].signal", p["signal"], "plant has no such signal")
        perf.append((p["signal"], wts[p["weight"]]))
    rf = check(
        path,
        "road_filter",
        d["road_filter"],
        {
            "corner_hz": Field(float, positive=True),
            "gain": Field(float, positive=True),
            # one independent road disturbance per road input (synthesis/hinf.py), so the design
            # sees the pitch and roll a delayed, two-track road excites; default one for all
            "per_wheel": Field(bool, required=False, default=False),
        },
    )
    bf = (
        None
        if d["body_force"] is None
        else check(
            path,
            "body_force",
            d["body_force"],
            {"gain": Field(float, positive=True), "f_c": Field(float, positive=True)},
        )
    )
    hp = (
        None
        if d["accel_highpass"] is None
        else check(path, "accel_highpass", d["accel_highpass"], {"f_c": Field(float, positive=True)})["f_c"]
    )
    if hp is not None and not hinf.accelerometers(plant, meas):
        raise ConfigError(path, "accel_highpass", d["accel_highpass"], "the design measures no acceleration")
    n_gain = float(np.abs(wts["W_n"](0)))
    P, _, _ = hinf.generalized_plant(
        plant,
        meas,
        perf,
        {"W_u": wts["W_u"]},
        n_gain,
        scales,
        2 * np.pi * rf["corner_hz"],
        rf["gain"],
        body_force=bf,
        accel_highpass_hz=hp,
        actuator=act,
        pade_order=d.get("actuator_pade_order") or 2,
        road_per_wheel=bool(rf.get("per_wheel")),
    )
    try:
        Ks, _, gamma, gopt, _ = hinf.synthesize(P, len(meas), len(plant.model.actuators), d["gamma_factor"])
    except hinf.SynthesisError as e:
        raise DamperctlError(f"{path}: {e}") from None
    K = hinf.scale_controller(Ks, [scales.get(m, 1.0) for m in meas], scales["force"])
    if hp is not None:  # the firmware controller is K_core(s) HP(s): zero DC gain from accelerometers
        K = control.series(hinf.measurement_washout(plant, meas, hp), K)
    return K, gamma, gopt
