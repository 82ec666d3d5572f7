"""Robustness of a vehicle controller, judged as a vehicle engineer would (``damperctl robustness``).

Every figure is computed on the *sampled* loop the firmware and simulator run (ZOH plant at the
firmware rate, accelerations measured with the force of the previous period, the discrete
controller of the gain header; see ``synthesis.discrete``):

- ``static_stiffness_ratio``: per corner, the closed-loop static stiffness (a steady upward force
  at the body point of that corner's actuator over the stroke it causes) divided by the passive
  one. Below 1 the controller cancels part of the spring; a payload then sags more than on the
  passive car.
- ``payload``: steady sag [m, compression positive] of every stroke under +100 kg on the quarter
  car body (+200 kg at the half car's centre of mass), controlled and passive.
- ``accel_bias``: steady force [N] and stroke [m] with a 0.05 m/s^2 (5 mg) bias on every
  accelerometer at once.
- ``slowest_time_constant_s``: -dt / ln|lambda| of the slowest discrete closed-loop pole.
- ``delay_margin_s``: the largest extra delay of the actuator commands (whole periods, all
  actuators at once and each alone) the sampled loop stays stable with (``delay_margin``).
- ``disk_margin``: balanced (skew 0) disk margin at the plant input, the loop broken at every
  actuator at once (python-control's ``disk_margins``: an AB13MD mu upper bound over one complex
  scalar per loop) and at each actuator alone (the others closed); as the gain interval
  [(1 - a/2)/(1 + a/2), (1 + a/2)/(1 - a/2)] and the phase 2 atan(a/2) the disk allows.
- ``parameter_box``: the controller fixed, the car varied over sprung mass -10 %/+40 %, tyre
  stiffness +-20 %, spring +-10 %, passive damping +-30 %: the 16 corners plus seeded uniform
  random points; stability and the W_k comfort ratio against the passive car with the same
  parameters on ISO 8608 class C at 72 km/h (linear, sampled loop).
"""

from __future__ import annotations

import copy
import itertools

import control
import numpy as np

from ..models import build_model
from ..models import metric_table as T
from ..models import roles as R
from ..models.assembly import GRAVITY
from ..models.statespace import first_order, signal_rows
from .analysis import linear_metrics
from .discrete import discrete_closed_loop, sampled_plant, spectral_radius
from .hinf import accelerometers, corner_forces

BIAS_MPS2 = 0.05
BOX = {"sprung_mass": (0.9, 1.4), "tyre_stiffness": (0.8, 1.2), "spring": (0.9, 1.1), "damping": (0.7, 1.3)}
BOX_ROAD = ("C", 72.0)  # ISO class, speed [km/h]
N_RANDOM = 200
BOX_NF = 300  # frequency points of the box's ISO integrals (0.05-150 Hz, log-spaced)
VEHICLE_DESIGNS = (
    "quarter_hinf",
    "quarter_passenger_hinf",
    "half_hinf",
    "half_passenger_hinf",
    # the same cars designed for their realistic actuator (models/actuators.py)
    "quarter_hinf_act",
    "quarter_passenger_hinf_act",
    "half_hinf_act",
    "half_passenger_hinf_act",
    "full_car_hinf",
    "full_car_hinf_act",
)
# The limits a car controller is held to (issue "controllers that survive a real car"); the
# verdict line and the tests use them, the report shows them beside the figures.
LIMITS = {
    "static_stiffness_ratio_min": 0.9,
    "slowest_time_constant_s_max": 2.0,
    "disk_gain_lo_max": 0.5,
    "disk_gain_hi_min": 2.0,
    "disk_phase_deg_min": 30.0,
    "box_points_min": 200,
    "box_worst_wk_ratio_max": 0.85,
    "delay_margin_s_min": 0.010,
}


def payload_mass(plant) -> float:
    """Payload of the robustness check [kg]: 100 per corner (actuator) pair: 100 on a quarter car,
    200 on a half car."""
    return 100.0 if len(plant.model.actuators) == 1 else 200.0


def stroke_signals(plant):
    """The suspension travel outputs (role susp_travel), one per corner, in output order."""
    return R.names_with_role([plant.signal(s) for s in plant.default_outputs], "susp_travel")


def comfort_signal(plant):
    """The metric a design's comfort is judged by: the W_k RMS of the comfort role (the worst seat,
    else the body; models.roles.comfort_role), its key in the metric table."""
    role = R.comfort_role([plant.signal(s) for s in plant.default_outputs])
    return next(
        m.key for m in T.metrics_for(plant.kind, "linear") if m.role == role and m.stat == "rms" and m.weighting == "wk"
    )


def _no_controller(plant, sensors, dt):
    return control.ss([], [], [], np.zeros((len(plant.model.actuators), len(sensors))), dt)


def loaded_loop(plant, Kd, sensors, outputs, dt, forces, offsets):
    """Sampled closed loop from [generalized forces (columns of ``forces``, n x nF) [N];
    sensor offsets (columns of ``offsets``, ny x nb) [SI]] to [outputs; actuator forces].

    The plant is ZOH-sampled with the extra forces held like the actuator force; the
    accelerations use the forces of the previous period, as the simulator measures them."""
    model = plant.model
    n, n_r, n_a = model.n, len(model.roads), len(model.actuators)
    A, B = first_order(model)
    Minv = np.linalg.inv(model.M)
    names = list(outputs) + list(sensors)
    C, D = signal_rows(model, [plant.signal(s) for s in names])
    BF = np.vstack([np.zeros((n, forces.shape[1])), Minv @ forces])
    DF = np.array([plant.signal(s).a @ Minv @ forces for s in names])
    G = control.ss(A, np.hstack([B[:, 2 * n_r :], BF]), C, np.hstack([D[:, 2 * n_r :], DF]))
    Gd = control.c2d(G, dt, method="zoh")
    m = n_a + forces.shape[1]
    # state [x; inputs of the previous period]
    Ad = np.block([[Gd.A, np.zeros((2 * n, m))], [np.zeros((m, 2 * n + m))]])
    Bd = np.vstack([Gd.B, np.eye(m)])
    Cd = np.hstack([G.C, G.D])
    no = len(outputs)
    Cy = Cd[no:]
    Bu, BFd = Bd[:, :n_a], Bd[:, n_a:]
    Ak, Bk, Ck, Dk = Kd.A, Kd.B, Kd.C, Kd.D
    nk, nb = Ak.shape[0], offsets.shape[1]
    Acl = np.block([[Ad + Bu @ Dk @ Cy, Bu @ Ck], [Bk @ Cy, Ak]])
    Bcl = np.block([[BFd, Bu @ Dk @ offsets], [np.zeros((nk, BFd.shape[1])), Bk @ offsets]])
    Ccl = np.vstack([np.hstack([Cd[:no], np.zeros((no, nk))]), np.hstack([Dk @ Cy, Ck])])
    Dcl = np.vstack([np.zeros((no, BFd.shape[1] + nb)), np.hstack([np.zeros((n_a, BFd.shape[1])), Dk @ offsets])])
    return control.ss(Acl, Bcl, Ccl, Dcl, dt)


def _dc(sys):
    """Steady-state gain of a stable discrete system (z = 1)."""
    n = sys.A.shape[0]
    return sys.C @ np.linalg.solve(np.eye(n) - sys.A, sys.B) + sys.D


def static_figures(plant, Kd, sensors, dt):
    """Static stiffness ratio per corner, payload sag and accelerometer-bias response (module doc)."""
    model = plant.model
    strokes = stroke_signals(plant)
    n_a, ns = len(model.actuators), len(strokes)
    weight = np.zeros((model.n, 1))
    weight[model.sprung_heave(), 0] = -payload_mass(plant) * GRAVITY  # at the CoM: heave only
    forces = np.hstack([corner_forces(model), weight])
    offsets = np.zeros((len(sensors), 1))
    offsets[accelerometers(plant, sensors), 0] = BIAS_MPS2
    G = _dc(loaded_loop(plant, Kd, sensors, strokes, dt, forces, offsets))
    P = _dc(loaded_loop(plant, _no_controller(plant, sensors, dt), sensors, strokes, dt, forces, offsets))
    return {
        "static_stiffness_ratio": [float(P[i, i] / G[i, i]) for i in range(ns)],
        "payload": {
            "mass_kg": payload_mass(plant),
            "sag_m": [float(-G[i, n_a]) for i in range(ns)],
            "passive_sag_m": [float(-P[i, n_a]) for i in range(ns)],
        },
        "accel_bias": {
            "bias_mps2": BIAS_MPS2,
            "force_n": [float(G[ns + j, n_a + 1]) for j in range(n_a)],
            "stroke_m": [float(G[i, n_a + 1]) for i in range(ns)],
        },
    }


def slowest_time_constant(sys) -> float:
    """-dt / ln|lambda| of the slowest pole of a discrete system [s] (inf if marginal)."""
    lam = np.abs(np.linalg.eigvals(sys.A))
    lam = lam[lam > 1e-12]
    if lam.size == 0:
        return 0.0
    top = float(np.max(lam))
    return float("inf") if top >= 1.0 else float(-sys.dt / np.log(top))


def disk_interval(alpha: float):
    """Gain interval and phase [deg] a balanced disk margin ``alpha`` guarantees."""
    lo = (1 - alpha / 2) / (1 + alpha / 2)
    hi = (1 + alpha / 2) / (1 - alpha / 2) if alpha < 2 else float("inf")
    return [max(lo, 0.0), hi], float(np.degrees(2 * np.arctan(alpha / 2)))


def input_loop(plant, Kd, sensors, dt, actuator=None):
    """Loop transfer at the plant input, negative-feedback convention: L(z) = -Kd(z) Gd(z); Gd with
    the actuator's lag and delay (models.actuators.ActuatorDynamics, None: ideal)."""
    Ad, _, Bu, C, _ = sampled_plant(plant, sensors, [], dt, actuator)
    Gd = control.ss(Ad, Bu, C, np.zeros((C.shape[0], Bu.shape[1])), dt)
    return -Kd * Gd


def siso_disk_margin(l_jw) -> float:
    """Balanced disk margin of a SISO loop from its frequency response: 1 / max |(1 - L)/(1 + L)| / 2."""
    return float(1.0 / np.max(0.5 * np.abs((1 - l_jw) / (1 + l_jw))))


def one_loop_response(H, j):
    """Frequency response of the loop broken at input j only, the other loops closed:
    l_j = L_jj - L_jo (I + L_oo)^-1 L_oj, with H (n, n, nf) the response of L."""
    o = [i for i in range(H.shape[0]) if i != j]
    if not o:
        return H[j, j]
    out = np.empty(H.shape[2], dtype=complex)
    for k in range(H.shape[2]):
        M = H[:, :, k]
        out[k] = M[j, j] - M[j, o] @ np.linalg.solve(np.eye(len(o)) + M[np.ix_(o, o)], M[o, j])
    return out


def disk_margins(L, dt, n_freq=2000):
    """Disk margins of the discrete loop L at all inputs at once and at each input alone."""
    omega = np.geomspace(1e-2, np.pi / dt * 0.999, n_freq)
    alpha_all = float(control.disk_margins(L, omega, skew=0.0)[0])
    gain, phase = disk_interval(alpha_all)
    H = L(np.exp(1j * omega * dt))
    H = H.reshape(L.noutputs, L.ninputs, -1)
    per = []
    for j in range(L.ninputs):
        a = siso_disk_margin(one_loop_response(H, j))
        g, p = disk_interval(a)
        per.append({"actuator": j, "alpha": a, "gain": g, "phase_deg": p})
    return {"alpha": alpha_all, "gain": gain, "phase_deg": phase, "per_loop": per}


DELAY_MAX_S = 0.05  # [s] delays searched for the delay margin


def _delayed_loop_radius(Ad, Bu, C, Kd, delayed, n):
    """Spectral radius of the sampled loop with the actuator commands of the channels ``delayed``
    (bool per actuator) held back by n extra samples (a shift register per channel)."""
    Ak, Bk, Ck, Dk = (np.atleast_2d(np.asarray(m, dtype=float)) for m in (Kd.A, Kd.B, Kd.C, Kd.D))
    nx, nk, nu = Ad.shape[0], Ak.shape[0], Bu.shape[1]
    S = np.diag(np.asarray(delayed, dtype=float))
    N = nx + nk + n * nu
    A = np.zeros((N, N))
    # u = Ck xk + Dk C x; applied: (I - S) u + S d_n
    Uu = np.hstack([Dk @ C, Ck])  # u over [x; xk]
    A[:nx, : nx + nk] = Bu @ (np.eye(nu) - S) @ Uu if n else Bu @ Uu
    A[:nx, :nx] += Ad
    A[nx : nx + nk, :nx] = Bk @ C
    A[nx : nx + nk, nx : nx + nk] = Ak
    if n:
        o = nx + nk
        A[:nx, o + (n - 1) * nu : o + n * nu] = Bu @ S
        A[o : o + nu, : nx + nk] = Uu  # d_1 = u
        for i in range(1, n):
            A[o + i * nu : o + (i + 1) * nu, o + (i - 1) * nu : o + i * nu] = np.eye(nu)
    return float(np.max(np.abs(np.linalg.eigvals(A))))


def delay_margin(plant, Kd, sensors, dt, max_s=DELAY_MAX_S, actuator=None) -> dict:
    """Delay margins of the sampled loop [s]: the largest extra transport delay of the actuator
    commands (a whole number of periods: exact in the sampled loop, no Pade) for which the loop
    and every shorter delay stay stable, with the delay in every actuator at once (a bus or drive
    latency) and in each actuator alone; ``max_s`` when no delay up to it destabilises.
    ``delay_margin_s`` is the smallest of them. With ``actuator``: the delay beyond its own."""
    Ad, _, Bu, C, _ = sampled_plant(plant, sensors, [], dt, actuator)
    nu = Bu.shape[1]
    n_max = int(round(max_s / dt))

    def margin(delayed):
        for n in range(n_max + 1):
            if _delayed_loop_radius(Ad, Bu, C, Kd, delayed, n) >= 1.0:
                return (n - 1) * dt if n else 0.0
        return n_max * dt

    all_s = margin([True] * nu)
    per = [margin([i == j for i in range(nu)]) for j in range(nu)] if nu > 1 else [all_s]
    return {
        "delay_margin_s": float(min([all_s] + per)),
        "delay_margin": {
            "all_actuators_s": float(all_s),
            "per_actuator_s": [float(v) for v in per],
            "resolution_s": float(dt),
            "searched_up_to_s": float(n_max * dt),
        },
    }


def fast_disk_alpha(L, dt, n_freq=400):
    """A cheap lower bound of the all-loops disk margin (for tuning): 1 / max sigma_max((S - T)/2)
    (exact for one loop, conservative for several)."""
    omega = np.geomspace(5e-2, np.pi / dt * 0.99, n_freq)
    H = L(np.exp(1j * omega * dt)).reshape(L.noutputs, L.ninputs, -1)
    eye = np.eye(L.ninputs)
    peak = 0.0
    for k in range(H.shape[2]):
        S = np.linalg.inv(eye + H[:, :, k])
        peak = max(peak, np.linalg.norm(0.5 * (2 * S - eye), 2))  # S - T = 2 S - I
    return float(1.0 / peak)


# box factor -> the parameter roles (models.roles.PARAMETER_ROLES) it scales: the sprung mass with
# its inertias by the same factor (a load spread like the chassis)
BOX_ROLES = {
    "sprung_mass": ("sprung_mass", "pitch_inertia", "roll_inertia"),
    "tyre_stiffness": ("tyre_stiffness",),
    "spring": ("spring",),
    "damping": ("damper",),
}


def scaled_params(params, factors: dict, tags: dict | None = None):
    """A copy of vehicle parameters with the box factors applied to the parameters of their roles
    (BOX_ROLES; ``tags``: the plant's parameter tags, default: built from ``params``): sprung mass
    (and its inertias), tyre stiffness, spring stiffness, passive damping (every corner). A factor
    whose roles no parameter has is a ValueError (it would change nothing)."""
    tags = tags if tags is not None else build_model(params).parameters
    p = copy.deepcopy(params)
    v = p.values
    for factor, value in sorted(factors.items()):
        keys = [k for role in BOX_ROLES[factor] for k in R.parameters_with_role(tags, role)]
        if not keys:
            raise ValueError(
                f"{params.path}: no parameter of role {' / '.join(BOX_ROLES[factor])} for the box factor {factor}"
            )
        for k in keys:
            v[k] *= value
    return p


def box_points(n_random=N_RANDOM, seed=0):
    """The box's corners, then ``n_random`` seeded uniform points inside it (factor dicts)."""
    keys = list(BOX)
    pts = [dict(zip(keys, c)) for c in itertools.product(*(BOX[k] for k in keys))]
    rng = np.random.default_rng(seed)
    for _ in range(n_random):
        pts.append({k: float(rng.uniform(*BOX[k])) for k in keys})
    return pts


def parameter_box(plant, Kd, sensors, dt, n_random=N_RANDOM, seed=0, progress=None, actuator=None):
    """Stability and W_k ratio of the fixed controller over the parameter box (module doc)."""
    key = comfort_signal(plant)
    road, kmh = BOX_ROAD
    worst, worst_pt, stable, rows = -np.inf, None, True, []
    for pt in box_points(n_random, seed):
        car = build_model(scaled_params(plant.params, pt, plant.parameters))
        rho = spectral_radius(discrete_closed_loop(car, Kd, sensors, [], dt, actuator=actuator))
        ok = rho < 1.0
        ratio = float("inf")
        if ok:
            a = linear_metrics(car, Kd, sensors, road, kmh / 3.6, nf=BOX_NF, dt=dt, actuator=actuator)
            p = linear_metrics(car, None, [], road, kmh / 3.6, nf=BOX_NF)
            ratio = float(max(x / y for x, y in zip(np.atleast_1d(a[key]), np.atleast_1d(p[key]))))
        stable &= ok
        rows.append({**pt, "stable": ok, "spectral_radius": float(rho), "wk_ratio": ratio})
        if ratio > worst:
            worst, worst_pt = ratio, pt
        if progress:
            progress()
    return {
        "points": len(rows),
        "all_stable": bool(stable),
        "worst_wk_ratio": float(worst),
        "worst_point": worst_pt,
        "metric": key,
        "road": f"ISO {road} {kmh:g} km/h",
        "seed": seed,
        "ranges": {k: list(v) for k, v in BOX.items()},
    }, rows


def robustness(design, n_random=N_RANDOM, seed=0, progress=None):
    """Every robustness figure of a vehicle design (module doc), controlled and passive, on the
    car with the actuator the design is for (``design.actuator``; the static figures are DC
    values, where a lag of unit DC gain and a delay change nothing)."""
    plant, Kd, dt, meas = design.plant, design.Kd, design.dt, design.measurements
    act = getattr(design, "actuator", None)
    out = {"design": design.name, "actuator": _actuator_json(act)}
    out.update(static_figures(plant, Kd, meas, dt))
    cl = discrete_closed_loop(plant, Kd, meas, [], dt, actuator=act)
    out["slowest_time_constant_s"] = slowest_time_constant(cl)
    out["passive_slowest_time_constant_s"] = slowest_time_constant(
        discrete_closed_loop(plant, _no_controller(plant, meas, dt), meas, [], dt)
    )
    out["disk_margin"] = disk_margins(input_loop(plant, Kd, meas, dt, act), dt)
    out.update(delay_margin(plant, Kd, meas, dt, actuator=act))
    out["parameter_box"], rows = parameter_box(plant, Kd, meas, dt, n_random, seed, progress, actuator=act)
    out["actuator_curve"] = actuator_curve(design)
    return out, rows


def _actuator_json(act):
    from ..models.actuators import IDEAL

    if act is None:
        return {"name": IDEAL}
    return {
        "name": act.name,
        "order": act.order,
        "bandwidth_hz": act.bandwidth_hz,
        "delay_s": act.delay_s,
        "rate_max": act.rate_max,
    }


CURVE_BANDWIDTHS_HZ = (2.0, 3.0, 4.0, 5.0, 7.0, 10.0, 12.0, 15.0, 20.0, 25.0, 30.0, 40.0, 50.0)
CURVE_DELAYS_MS = tuple(range(0, 21))
CURVE_NF = 400


def actuator_curve(design, bandwidths_hz=CURVE_BANDWIDTHS_HZ, delays_ms=CURVE_DELAYS_MS, nf=CURVE_NF):
    """The design's comfort figure (W_k RMS of its comfort role / passive, worst corner or seat;
    ISO C 72 km/h, linear sampled loop) on other actuators: a first-order lag of each bandwidth
    without delay, and the ideal actuator behind each whole-period delay. An unstable loop has no
    figure (None) and ``stable`` false. Also the figure on the ideal actuator and on every actuator
    variant of the design's parameter file."""
    from ..models.actuators import IDEAL_ACTUATOR, first_order_lag, pure_delay

    plant, Kd, dt, meas = design.plant, design.Kd, design.dt, design.measurements
    key = comfort_signal(plant)
    road, kmh = BOX_ROAD
    p = linear_metrics(plant, None, [], road, kmh / 3.6, nf=nf)

    def ratio(act):
        rho = spectral_radius(discrete_closed_loop(plant, Kd, meas, [], dt, actuator=act))
        if not rho < 1.0:
            return None, float(rho)
        a = linear_metrics(plant, Kd, meas, road, kmh / 3.6, nf=nf, dt=dt, actuator=act)
        return float(max(x / y for x, y in zip(np.atleast_1d(a[key]), np.atleast_1d(p[key])))), float(rho)

    def row(x, act):
        r, rho = ratio(act)
        return {**x, "wk_ratio": r, "stable": r is not None, "spectral_radius": rho}

    from ..models.actuators import variants_of

    variants = variants_of(plant.params)
    return {
        "metric": key,
        "road": f"ISO {road} {kmh:g} km/h",
        "model": "linear sampled loop (lag and delay of the actuator; no rate or force limit)",
        "ideal_wk_ratio": ratio(IDEAL_ACTUATOR)[0],
        "variants": {k: row({}, v) for k, v in sorted(variants.items())},
        "bandwidth": [row({"bandwidth_hz": float(b)}, first_order_lag(b)) for b in bandwidths_hz],
        "delay": [row({"delay_s": d / 1e3}, pure_delay(d / 1e3)) for d in delays_ms],
    }


def verdict(r) -> dict:
    """Each robustness limit of ``LIMITS`` with the design's figure and whether it holds."""
    L, dm, box = LIMITS, r["disk_margin"], r["parameter_box"]
    return {
        "static_stiffness_ratio": (min(r["static_stiffness_ratio"]) >= L["static_stiffness_ratio_min"]),
        "slowest_time_constant_s": r["slowest_time_constant_s"] <= L["slowest_time_constant_s_max"],
        "disk_margin": (
            dm["gain"][0] <= L["disk_gain_lo_max"]
            and dm["gain"][1] >= L["disk_gain_hi_min"]
            and dm["phase_deg"] >= L["disk_phase_deg_min"]
        ),
        "parameter_box": (
            box["all_stable"]
            and box["points"] >= L["box_points_min"]
            and box["worst_wk_ratio"] <= L["box_worst_wk_ratio_max"]
        ),
        "delay_margin_s": r["delay_margin_s"] >= L["delay_margin_s_min"],
    }


def write_robustness(design_path, out_dir, n_random=N_RANDOM, seed=0):
    """Synthesize ``design_path``, compute its robustness and write <out_dir>/<design>.json and
    <design>_box.csv (one row per parameter-box point). Returns the figures with ``verdict``."""
    import csv
    import json
    from pathlib import Path

    from .design import run_design

    des = run_design(design_path)
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    bar = _progress(16 + n_random, f"robustness {des.name}")
    r, rows = robustness(des, n_random, seed, progress=bar.update if bar else None)
    if bar:
        bar.close()
    r["verdict"] = verdict(r)
    r["limits"] = dict(LIMITS)
    (out_dir / f"{des.name}.json").write_text(json.dumps(r, indent=1) + "\n")
    with open(out_dir / f"{des.name}_box.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    dm, box = r["disk_margin"], r["parameter_box"]
    ok = all(r["verdict"].values())
    r["verdict_line"] = (
        f"{des.name}: {'PASS' if ok else 'FAIL'}  static stiffness x{min(r['static_stiffness_ratio']):.2f} (>= 0.9), "
        f"slowest {r['slowest_time_constant_s']:.2f} s (<= 2), disk margin gain [{dm['gain'][0]:.2f}, {dm['gain'][1]:.2f}] "
        f"phase {dm['phase_deg']:.0f} deg (>= [0.5, 2], 30), box {box['points']} points "
        f"{'all stable' if box['all_stable'] else 'UNSTABLE'} worst W_k x{box['worst_wk_ratio']:.3f} (<= 0.85), "
        f"delay margin {1e3 * r['delay_margin_s']:.0f} ms (>= 10)"
        f" -> {out_dir / (des.name + '.json')}"
    )
    return r


def _progress(total, desc, unit="car"):
    """A progress bar on stderr (config.progress: tqdm on a terminal, plain lines elsewhere)."""
    from ..config.progress import Progress

    return Progress(total, desc, unit=unit)
