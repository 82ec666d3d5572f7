"""Semi-active laws for an MR-damper car (method ``semiactive`` of a design file), and the same
laws on a force-actuated car (method ``law``: the active baselines, issue 24).

Every law here gives the demanded damper force f_c as a linear function of three estimated
signals of one corner, and the firmware's voltage law (``voltage_law`` of the design file:
``clipped_optimal``, Dyke et al. 1996, or ``modified_clipped``, Yoshida and Dyke 2004) turns f_c
and the measured damper force into the MR voltage; so the damper follows f_c only while f_c is
dissipative (the semi-active constraint). The estimates, from the car's own sensors
[body_acc, susp_travel, damper_force]:

    v_s = s / (s + w_i)^2 body_acc     body velocity (integrator with washout: zero DC gain)
    v_r = s w_d / (s + w_d) susp_travel suspension extension rate
    v_u = v_s - v_r                     wheel velocity
    a_s = w_d^2 / (s + w_d)^2 body_acc  body acceleration, low-passed at the derivative corner

The force f acts on the body upward and on the wheel downward (the plant's actuator convention),
so a force against the body's motion is -c v_s and one against the wheel's is +c v_u:

    skyhook      f_c = -c_sky v_s                                (Karnopp et al. 1974)
    groundhook   f_c = +c_ground v_u                             (Valasek et al. 1997)
    hybrid       f_c = -alpha c_sky v_s + (1 - alpha) c_ground v_u (Ahmadian 1999)
    add          f_c = -c_add a_s     acceleration-driven damper (Savaresi et al. 2005); with the
                                       clipped law and c_add large it is the ADD's switching rule
                                       c_max when a_s v_r > 0 (the damper force opposes v_r)
    linear       f_c = g_vs v_s + g_vu v_u + g_as a_s + g_tr travel  any other combination (for
                                       instance a fit to the semi-active bound's force history)
    lq           f_c = -K x, the LQ state feedback of the car's linear model (``lq_gains``):
                 cost E[a_s^2 + q_travel travel^2 + q_tyre tyre_defl^2 + r f^2], f the damper's
                 whole force on the car without a damper (c = 0: the MR car). x = [travel,
                 tyre_defl, v_s, v_u]; the tyre deflection is not measured, so its gain is left
                 out of f_c (``lq_gains`` returns it beside the kept ones). Clipped by the
                 voltage law, this is the clipped LQ of the semi-active literature (e.g. Tseng
                 and Hedrick 1994); weights chosen for the clipped car: docs/DESIGN_NOTES.md.

Method ``law`` (``law_controller``): the same law, the same estimator and the same gains on a car
with an ideal force actuator measuring [body_acc, susp_travel] (``ACTIVE_MEASUREMENTS``): f_c goes
to the actuator as it is, not clipped by a damper's dissipative band (active skyhook, active
groundhook). Such a law can destabilise the car: its design gets the closed-loop checks of any
active design (synthesis/design.py).

On a car with several actuators (``vehicle_law_controller``: half, full and passenger cars) the
law runs once per actuator, on that corner's signals, with the same gains at every corner: its
travel sensor (role ``susp_travel`` at the actuator's location) and the body's vertical
acceleration at the actuator's upper point, mixed from the car's accelerometers by the model's
geometry (``corner_mixing``). A body accelerometer (heave, pitch, roll) observes its own
coordinate; a seat accelerometer (a body of role ``seat``) is taken as the acceleration of the
point its seat is mounted at on the body: exact below the seat mode (about 2 Hz on the passenger
models), a quasi-static approximation above it, which the closed-loop checks of the design judge.
On the quarter car the mixing is the identity and the controller is ``law_controller``'s.
"""

from __future__ import annotations

import control
import numpy as np

from ..config.errors import ConfigError
from ..config.files import Field, check

LAWS = ("skyhook", "groundhook", "hybrid", "add", "linear", "lq")
VOLTAGE_LAWS = ("clipped_optimal", "modified_clipped")
MEASUREMENTS = ["body_acc", "susp_travel", "damper_force"]
ACTIVE_MEASUREMENTS = MEASUREMENTS[:2]  # method law: the force-actuated car measures no damper force

LAW_SPECS = {
    "skyhook": {"c_sky": Field(float, lo=0.0, hi=1e6)},
    "groundhook": {"c_ground": Field(float, lo=0.0, hi=1e6)},
    "hybrid": {
        "c_sky": Field(float, lo=0.0, hi=1e6),
        "c_ground": Field(float, lo=0.0, hi=1e6),
        "alpha": Field(float, lo=0.0, hi=1.0),
    },
    "add": {"c_add": Field(float, lo=0.0, hi=1e7)},
    "linear": {
        "g_vs": Field(float, lo=-1e6, hi=1e6, required=False, default=0.0),
        "g_vu": Field(float, lo=-1e6, hi=1e6, required=False, default=0.0),
        "g_as": Field(float, lo=-1e7, hi=1e7, required=False, default=0.0),
        "g_tr": Field(float, lo=-1e8, hi=1e8, required=False, default=0.0),
    },
    "lq": {
        "q_travel": Field(float, lo=0.0, hi=1e12),  # [1/s^4] on travel^2 [m^2] (body_acc^2: weight 1)
        "q_tyre": Field(float, lo=0.0, hi=1e12),  # [1/s^4] on tyre_defl^2 [m^2]
        "r": Field(float, positive=True, hi=1.0),  # [1/kg^2] on f^2 [N^2]
    },
}
ESTIMATOR_SPEC = {
    "integrator_hz": Field(float, lo=0.01, hi=5.0),  # w_i / 2 pi
    "derivative_hz": Field(float, lo=1.0, hi=200.0),  # w_d / 2 pi
}


def law_gains(law: dict, plant=None) -> tuple[float, float, float, float]:
    """(g_vs, g_vu, g_as, g_tr) of a checked law: f_c = g_vs v_s + g_vu v_u + g_as a_s + g_tr travel
    [N]; ``plant`` (models.plant.Plant, the MR car): the car an ``lq`` law is computed for."""
    t = law["type"]
    if t == "skyhook":
        return -law["c_sky"], 0.0, 0.0, 0.0
    if t == "groundhook":
        return 0.0, law["c_ground"], 0.0, 0.0
    if t == "hybrid":
        a = law["alpha"]
        return -a * law["c_sky"], (1.0 - a) * law["c_ground"], 0.0, 0.0
    if t == "add":
        return 0.0, 0.0, -law["c_add"], 0.0
    if t == "lq":
        if plant is None:
            raise ValueError("an lq law needs the plant it is computed for")
        g = lq_gains(plant, law)
        return g["v_s"], g["v_u"], 0.0, g["travel"]
    return law["g_vs"], law["g_vu"], law["g_as"], law.get("g_tr", 0.0)


def lq_gains(plant, law: dict) -> dict:
    """LQ state feedback of a quarter car (module docstring, ``lq``): the gains of f_c [N] on
    travel [m], tyre_defl [m], v_s and v_u [m/s] (f_c = sum of gain x signal), minimising
    E[a_s^2 + q_travel travel^2 + q_tyre tyre_defl^2 + r f^2] with the road at rest (the road's
    motion is the disturbance, it does not change the regulator). ``plant``: the car without a
    passive damper (models.plant.Plant of the MR parameter file)."""
    from ..models.statespace import first_order, signal_rows

    model = plant.model
    if model.n != 2 or len(model.actuators) != 1:
        raise ValueError("the lq law is a quarter-car law (two masses, one damper)")
    A, Bu = first_order(model)
    B = Bu[:, -1:]
    rows = [plant.signal(n) for n in ("body_acc", "susp_travel", "tyre_defl")]
    C, Dall = signal_rows(model, rows)
    D = Dall[:, -1:]
    W = np.diag([1.0, law["q_travel"], law["q_tyre"]])
    Q, N = C.T @ W @ C, C.T @ W @ D
    R = D.T @ W @ D + law["r"]
    K, _, _ = control.lqr(A, B, Q, R, N)  # f = -K x, x = [q_body, q_wheel, v_body, v_wheel]
    # the same state in the law's coordinates: [travel, tyre_defl, v_s, v_u] = T x (road at rest)
    Cq, _ = signal_rows(model, [plant.signal("susp_travel"), plant.signal("tyre_defl")])
    T = np.vstack([Cq, np.hstack([np.zeros((2, 2)), np.eye(2)])])
    g = -(np.asarray(K) @ np.linalg.inv(T)).ravel()
    return {"travel": float(g[0]), "tyre_defl": float(g[1]), "v_s": float(g[2]), "v_u": float(g[3])}


def check_law(path, raw) -> dict:
    """The design file's ``law`` mapping, checked: {type, <its parameters>}."""
    if not isinstance(raw, dict) or raw.get("type") not in LAWS:
        got = raw.get("type") if isinstance(raw, dict) else raw
        raise ConfigError(path, "law.type", got, f"expected one of {', '.join(LAWS)}")
    spec = {"type": Field(str, choices=LAWS), **LAW_SPECS[raw["type"]]}
    return check(path, "law", raw, spec)


def check_estimator(path, raw) -> dict:
    return check(path, "estimator", raw, ESTIMATOR_SPEC)


def estimator_ss(integrator_hz: float, derivative_hz: float) -> control.StateSpace:
    """[v_s; v_u; a_s; travel] from [body_acc; susp_travel] (continuous, SI; module docstring)."""
    wi, wd = 2 * np.pi * integrator_hz, 2 * np.pi * derivative_hz
    # states: x1, x2 (v_s = s/(s+wi)^2 a: x1' = -wi x1 + a, x2' = -wi x2 + x1, v_s = x1 - wi x2),
    # x3 (travel low-pass: v_r = wd (travel - x3), x3' = wd (travel - x3)), x4, x5 (a_s: two
    # first-order low-passes at wd in series, a_s = x5)
    A = np.zeros((5, 5))
    A[0, 0], A[1, 0], A[1, 1], A[2, 2] = -wi, 1.0, -wi, -wd
    A[3, 3], A[4, 3], A[4, 4] = -wd, wd, -wd
    B = np.zeros((5, 2))
    B[0, 0], B[2, 1], B[3, 0] = 1.0, wd, wd
    v_s = np.array([1.0, -wi, 0.0, 0.0, 0.0])
    v_r_C, v_r_D = np.array([0.0, 0.0, -wd, 0.0, 0.0]), np.array([0.0, wd])
    C = np.vstack([v_s, v_s - v_r_C, [0.0, 0.0, 0.0, 0.0, 1.0], np.zeros(5)])
    D = np.vstack([[0.0, 0.0], -v_r_D, [0.0, 0.0], [0.0, 1.0]])
    return control.ss(A, B, C, D)


def law_controller(law: dict, estimator: dict, plant=None) -> control.StateSpace:
    """K(s): [body_acc, susp_travel] -> f_c [N], the law's demanded force (1 output, 2 inputs,
    continuous, SI). States the law does not use are removed (an ADD needs only the acceleration
    low-pass). ``plant``: the car an ``lq`` law is computed for."""
    g = np.array(law_gains(law, plant))
    est = estimator_ss(estimator["integrator_hz"], estimator["derivative_hz"])
    C = g @ est.C
    D = g @ est.D
    used = np.ones(5, dtype=bool)
    if g[0] == 0.0 and g[1] == 0.0:
        used[:3] = False  # no velocity: only the acceleration low-pass
    if g[1] == 0.0:
        used[2] = False  # no wheel velocity: no travel derivative
    if g[2] == 0.0:
        used[3:] = False
    if not used.any() and g[3] == 0.0:
        used[3:] = True  # an all-zero law keeps the low-pass (f_c = 0)
    idx = np.flatnonzero(used)
    return control.ss(est.A[np.ix_(idx, idx)], est.B[idx], C[None, idx], D[None, :])


def semiactive_controller(law: dict, estimator: dict, plant=None) -> control.StateSpace:
    """K(s): [body_acc, susp_travel, damper_force] -> f_c [N]: ``law_controller`` with a zero
    damper-force column (the voltage law uses the measured force, the demand does not)."""
    K = law_controller(law, estimator, plant)
    z = np.zeros((K.nstates, 1))
    return control.ss(K.A, np.hstack([K.B, z]), K.C, np.hstack([K.D, [[0.0]]]))


ACCELEROMETER_ROLES = ("body_acc", "pitch_acc", "roll_acc", "seat_acc")


def _observed_row(plant, name) -> np.ndarray:
    """(n,) the body-point coordinates whose acceleration accelerometer ``name`` gives: its own
    coordinate row on the sprung body; a seat's (body role ``seat``): the row of the point its seat
    connection is mounted at on the sprung body (module docstring). ValueError otherwise."""
    model = plant.model
    sig = plant.signal(name)
    if np.any(sig.q) or np.any(sig.v) or np.any(sig.r) or np.any(sig.rd) or np.any(sig.f):
        raise ValueError(f"measurement {name} is not a pure acceleration of the car's coordinates")
    i = np.flatnonzero(sig.a)
    if len(i) != 1:
        raise ValueError(f"measurement {name} is not the acceleration of one coordinate")
    owner = model.dof_bodies[int(i[0])]
    roles = {b.name: b.role for b in model.bodies}
    if roles[owner] == "sprung":
        return np.asarray(sig.a, dtype=float) / float(sig.a[i[0]])
    if roles[owner] == "seat" and model.dof_kinds[int(i[0])] == "heave":
        for con in model.connections:
            pts = [con.upper, con.lower]
            bodies = [getattr(p, "body", None) for p in pts]
            if owner in bodies:
                other = pts[1 - bodies.index(owner)]
                if roles.get(getattr(other, "body", None)) == "sprung":
                    return model.point_row(other)
    raise ValueError(f"measurement {name}: an accelerometer on {owner!r}, neither the sprung body nor a seat on it")


def corner_mixing(plant, measurements) -> list:
    """Per actuator (the plant's order): (w, j_travel), w (n_meas,) the weights that give the
    body's vertical acceleration at the actuator's upper point from the measurements (zero on
    non-accelerometers), j_travel the index of the corner's travel measurement (role susp_travel
    at the actuator's location). ValueError naming the corner when the accelerometers do not
    observe its body point or it has no travel sensor."""
    model = plant.model
    sigs = [plant.signal(m) for m in measurements]
    acc = [k for k, s in enumerate(sigs) if s.role in ACCELEROMETER_ROLES]
    if not acc:
        raise ValueError(f"a law needs an accelerometer (roles {', '.join(ACCELEROMETER_ROLES)}) among {measurements}")
    rows = np.array([_observed_row(plant, measurements[k]) for k in acc])  # (n_acc, n)
    travel = [k for k, s in enumerate(sigs) if s.role == "susp_travel"]
    out = []
    for act in model.actuators:
        where = act.location or act.name
        p = model.point_row(act.upper)
        x, *_ = np.linalg.lstsq(rows.T, p, rcond=None)
        if np.linalg.norm(rows.T @ x - p) > 1e-9 * max(1.0, np.linalg.norm(p)):
            raise ValueError(
                f"the accelerometers {[measurements[k] for k in acc]} do not observe the body at actuator {where}"
            )
        mine = [k for k in travel if sigs[k].location == act.location]
        if len(mine) != 1:
            raise ValueError(f"actuator {where}: expected one susp_travel measurement at its location, got {len(mine)}")
        w = np.zeros(len(measurements))
        w[acc] = np.where(np.abs(x) < 1e-12, 0.0, x)
        out.append((w, mine[0]))
    return out


def vehicle_law_controller(law: dict, estimator: dict, plant, measurements) -> control.StateSpace:
    """K(s): measurements -> one f_c [N] per actuator (continuous, SI): ``law_controller`` per
    corner on [corner body acceleration, corner travel] (``corner_mixing``), block-diagonal. An
    ``lq`` law is a quarter-car law (``lq_gains``)."""
    if law["type"] == "lq" and len(plant.model.actuators) != 1:
        raise ValueError("the lq law is a quarter-car law (two masses, one damper)")
    mix = corner_mixing(plant, measurements)
    ks, ms = [], []
    for w, j in mix:
        ks.append(law_controller(law, estimator, plant))
        m = np.zeros((2, len(measurements)))
        m[0], m[1, j] = w, 1.0
        ms.append(m)
    if len(ks) == 1 and np.array_equal(ms[0], np.eye(2)):
        return ks[0]  # the quarter car: law_controller as it is
    from scipy.linalg import block_diag

    M = np.vstack(ms)
    A = block_diag(*[k.A for k in ks])
    B = block_diag(*[k.B for k in ks]) @ M
    C = block_diag(*[k.C for k in ks])
    D = block_diag(*[k.D for k in ks]) @ M
    return control.ss(A, B, C, D)
