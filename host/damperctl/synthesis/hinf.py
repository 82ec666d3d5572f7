"""H-infinity mixed-sensitivity synthesis (thesis ch. 3-4) through slycot's SB10AD.

Generalized plant P: [w; u] -> [z; y], all signals scaled to order one (``scales``):

    w = [w_road, w_F_1 .. w_F_na, n_1 .. n_ny]   road, body force per corner, measurement noise
    u = f / force_scale                          actuator force(s), kN by default
    z = [W_p(s) p for each performance signal p, W_u u_j for each actuator]
    y = [HP(y_1) + W_n n_1, ...]                 measurements; accelerometers washed out

Road: ISO 8608 roads are integrated white noise in velocity; the design road is
r = a_r / (s + w_0) w_road with the corner w_0 at ISO 8608's lowest band (0.011 cycles/m, 0.1 Hz
at 36 km/h), so the synthesis sees long-wave content that moves the body with the road
(r_dot = -w_0 r + a_r w_road drives the tyre damper). Without it the low-frequency stroke is
invisible to the design and a spring-cancelling controller looks optimal. One road feeds every
wheel by default (no wheelbase delay, no second track: the design never sees pitch or roll from
the road); ``road_per_wheel`` (design key ``road_filter.per_wheel``) gives each road input its own
filter and w_road_j, so the worst case covers every phase between the wheels, the delayed rear
axle and the other track among them (the full car, docs/DESIGN_NOTES.md full_car_hinf).

Body force (payload, load transfer): W_F(s) = g_F w_F / (s + w_F) at the body point of each
actuator. Its weighted stroke makes a controller that cancels the spring's static stiffness
infinitely costly: a payload must sag about as on the passive car.

Accelerometer washout ("high-pass on the acceleration channels inside the design"): every
measured acceleration (m/s^2, and rad/s^2 of the half car's pitch) passes HP(s) = s / (s + w_h) before the noise is added, so the synthesized
controller sees the accelerometer only above w_h and cannot invert HP without amplifying
noise at DC; the firmware controller is K_core(s) HP(s): zero DC gain from every
accelerometer, hence no steady force from a bias or slow drift.

SB10AD is run first with gamma bisection (job=4 at each trial, bounded start) to estimate
gamma_opt, then at ``gamma_factor`` x gamma_opt: a suboptimal, well conditioned controller that
float32 firmware can carry (docs/DESIGN_NOTES.md). Closed loop convention: positive feedback, u = K y.
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np
import slycot

from ..config.errors import DamperctlError
from ..models.statespace import first_order, signal_rows
from . import weights as W


class SynthesisError(DamperctlError):
    pass


@dataclass
class HinfResult:
    K: control.StateSpace  # controller in SI units: measurements [SI] -> force [N]
    gamma: float  # achieved gamma of the suboptimal controller
    gamma_opt: float  # bisection estimate of the optimum
    order: int
    rcond: np.ndarray
    generalized_plant: control.StateSpace
    z_names: list
    measurement_names: list


def _ss(tf):
    return control.tf2ss(tf) if isinstance(tf, control.TransferFunction) else tf


def corner_forces(model):
    """(n, n_a) generalized force of a unit upward force [N] at the body point of each actuator
    (payload, load transfer): the body rows of the actuator input matrix."""
    body = model.sprung_coordinates()  # the coordinates of the body of role "sprung" (models.assembly)
    F = np.zeros((model.n, len(model.actuators)))
    F[body] = model.Bf[body]
    return F


def accelerometers(plant, measurements):
    """Indices of the measurements in m/s^2."""
    return [i for i, m in enumerate(measurements) if plant.signal(m).unit == "m/s^2"]


def accelerations(plant, measurements):
    """Indices of the measured accelerations, linear (m/s^2) and angular (rad/s^2): the channels
    the washout acts on (an angular acceleration is a difference of accelerometers)."""
    return [i for i, m in enumerate(measurements) if plant.signal(m).unit in ("m/s^2", "rad/s^2")]


def measurement_washout(plant, measurements, f_c):
    """Diagonal pre-filter of the controller: s / (s + 2 pi f_c) on each measured acceleration, 1 on
    the other measurements (``f_c`` None: identity)."""
    acc = accelerations(plant, measurements) if f_c else []
    blocks = [
        control.tf2ss(W.washout(f_c)) if i in acc else control.ss([], [], [], [[1.0]]) for i in range(len(measurements))
    ]
    return control.append(*blocks)


def generalized_plant(
    plant,
    measurements,
    perf,
    weights,
    noise_gain,
    scales,
    road_w0,
    road_gain,
    body_force=None,
    accel_highpass_hz=None,
    actuator=None,
    pade_order=2,
    road_per_wheel=False,
):
    """Build the generalized plant P: [w; u] -> [z; y] (see module docstring).

    ``perf``: list of (signal name, weight system) for the weighted performance outputs;
    ``weights['W_u']``: weight on the (scaled) control; ``scales``: signal name -> multiplier
    (SI -> design units), ``scales['force']`` = N per design unit of u and of w_F;
    ``body_force``: {"gain": g_F [design force units], "f_c": [Hz]} or None;
    ``accel_highpass_hz``: washout corner of the accelerometers [Hz] or None;
    ``actuator``: models.actuators.ActuatorDynamics between u and the car's force (None: ideal):
    its lag states and its delay as a Pade approximation of ``pade_order``, so u is the command
    and W_u weighs the command. ``road_per_wheel``: one road shaping filter and disturbance per
    road input (independent wheels: every pitch and roll pattern of a delayed two-track road is
    among them) instead of one road under every wheel.
    Returns (P, z_names, w_names).
    """
    model = plant.model
    n_r, n_a, ny = len(model.roads), len(model.actuators), len(measurements)
    A, B = first_order(model)
    names = [s for s, _ in perf] + list(measurements)
    C, D = signal_rows(model, [plant.signal(s) for s in names])
    Minv = np.linalg.inv(model.M)
    Fc = corner_forces(model)
    BF = np.vstack([np.zeros((model.n, n_a)), Minv @ Fc])
    DF = np.array([plant.signal(s).a @ Minv @ Fc for s in names])  # accelerations feel F at once
    S = np.diag([scales.get(s, 1.0) for s in names])
    fs = scales["force"]
    u_names = [f"u{j}" for j in range(n_a)]
    fa_names = [f"fa{j}" for j in range(n_a)]  # the force the actuators apply (= u when ideal)
    F_names = [f"F{j}" for j in range(n_a)]
    s_names = [f"s{i}" for i in range(len(names))]
    nF = n_a if body_force else 0
    G = control.ss(
        A,
        np.hstack([B[:, : 2 * n_r], B[:, 2 * n_r :] * fs, BF[:, :nF] * fs]),
        S @ C,
        S @ np.hstack([D[:, : 2 * n_r], D[:, 2 * n_r :] * fs, DF[:, :nF] * fs]),
        inputs=[f"r{j}" for j in range(n_r)] + [f"rd{j}" for j in range(n_r)] + fa_names + F_names[:nF],
        outputs=s_names,
        name="G",
    )
    # road shaping state r_s: every road input sees it (wheelbase delays ignored in the design),
    # or (road_per_wheel) one state and one disturbance per road input
    if road_per_wheel and n_r > 1:
        eye = np.eye(n_r)
        R = control.ss(
            -road_w0 * eye,
            road_gain * eye,
            np.vstack([eye, -road_w0 * eye]),
            np.vstack([np.zeros((n_r, n_r)), road_gain * eye]),
            inputs=[f"w_road{j}" for j in range(n_r)],
            outputs=[f"r{j}" for j in range(n_r)] + [f"rd{j}" for j in range(n_r)],
            name="R",
        )
        road_w = [f"w_road{j}" for j in range(n_r)]
    else:
        R = control.ss(
            [[-road_w0]],
            [[road_gain]],
            np.vstack([np.ones((n_r, 1)), -road_w0 * np.ones((n_r, 1))]),
            np.vstack([np.zeros((n_r, 1)), road_gain * np.ones((n_r, 1))]),
            inputs=["w_road"],
            outputs=[f"r{j}" for j in range(n_r)] + [f"rd{j}" for j in range(n_r)],
            name="R",
        )
        road_w = ["w_road"]
    blocks, w_names = [G, R], list(road_w)
    blocks.append(_actuator_block(actuator, n_a, pade_order, u_names, fa_names))
    for j in range(nF):
        wf = control.tf2ss(W.lowpass1(body_force["gain"], body_force["f_c"]))
        blocks.append(control.ss(wf, inputs=[f"wF{j}"], outputs=[F_names[j]], name=f"WF{j}"))
        w_names.append(f"wF{j}")
    acc = accelerations(plant, measurements) if accel_highpass_hz else []
    npf = len(perf)
    for i in range(ny):
        meas_sig = s_names[npf + i]
        if i in acc:
            hp = control.tf2ss(W.washout(accel_highpass_hz))
            blocks.append(control.ss(hp, inputs=[meas_sig], outputs=[f"h{i}"], name=f"HP{i}"))
            meas_sig = f"h{i}"
        blocks.append(
            control.ss([], [], [], [[1.0, noise_gain]], inputs=[meas_sig, f"n{i}"], outputs=[f"y{i}"], name=f"Y{i}")
        )
        w_names.append(f"n{i}")
    for k, (_, wt) in enumerate(perf):
        blocks.append(control.ss(_ss(wt), inputs=[s_names[k]], outputs=[f"z{k}"], name=f"Wz{k}"))
    for j in range(n_a):
        blocks.append(control.ss(_ss(weights["W_u"]), inputs=[u_names[j]], outputs=[f"zu{j}"], name=f"Wu{j}"))
    z = [f"z{k}" for k in range(npf)] + [f"zu{j}" for j in range(n_a)]
    P = control.interconnect(
        blocks, inplist=w_names + u_names, outlist=z + [f"y{i}" for i in range(ny)], check_unused=False
    )
    P = control.ss(P.A, P.B, P.C, P.D)
    z_names = [f"W*{s}" for s, _ in perf] + [f"W_u*u{j}" for j in range(n_a)]
    return P, z_names, w_names


def _actuator_block(actuator, n_a, pade_order, u_names, fa_names):
    """u -> applied force: identity (ideal), else Pade delay then lag (models/actuators.py)."""
    from ..models.actuators import lag_ss, pade_ss

    parts = []
    if actuator is not None:
        parts = [x for x in (pade_ss(actuator.delay_s, pade_order, n_a), lag_ss(actuator, n_a)) if x is not None]
    sys = control.ss([], [], [], np.eye(n_a))
    for x in parts:
        sys = control.series(sys, x)
    return control.ss(sys.A, sys.B, sys.C, sys.D, inputs=u_names, outputs=fa_names, name="ACT")


def _sb10ad(P, nmeas, ncon, gamma):
    A, B, C, D = (np.asarray(M, dtype=float) for M in (P.A, P.B, P.C, P.D))
    return slycot.sb10ad(A.shape[0], B.shape[1], C.shape[0], ncon, nmeas, gamma, A, B, C, D, job=4)


# SB10AD "succeeds" below the optimum too, with a singular X or Y Riccati solution (half_hinf:
# rcond(X) ~ 1e-19 over gamma 300..342, feasible or not by rounding, so the bisection ended
# anywhere in that band: gamma_opt 293 with one BLAS, 314 with another). Above the optimum the
# rcond rises from 0 roughly linearly (1e-9 at 0.4 % above it): a gamma counts as feasible only when
# both Riccati solutions have rcond >= RICCATI_RCOND_MIN, 7 decades above the singular ones.
RICCATI_RCOND_MIN = 1e-12
GAMMA_REL_TOL = 1e-5  # bisection bracket [relative]; gamma moves the FRF by ~7 dB per unit relative


def _feasible(P, nmeas, ncon, gamma):
    try:
        out = _sb10ad(P, nmeas, ncon, gamma)
    except Exception:  # slycot raises SlycotArithmeticError / ValueError: no controller at gamma
        return None
    rcond = np.asarray(out[-1], dtype=float)
    if rcond.size >= 4 and min(rcond[2], rcond[3]) < RICCATI_RCOND_MIN:
        return None
    return out if np.max(np.real(np.linalg.eigvals(out[5]))) < 0 else None


def synthesize(P, nmeas, ncon, gamma_factor=1.1, gamma_max=1e4, rel_tol=GAMMA_REL_TOL):
    """Suboptimal H-infinity controller of P at gamma_factor x the optimum.

    The optimum is bracketed by bisection on log(gamma) with SB10AD job=4 (suboptimal at a given
    gamma) between gamma_max and 1e-6: bounded, so an infeasible design fails instead of hanging.
    Feasible means: SB10AD finds a controller, both Riccati solutions are well conditioned
    (RICCATI_RCOND_MIN) and the closed loop is stable. Returns (K, CL, gamma, gamma_opt, rcond) in
    the generalized plant's (scaled) units.
    """
    if _feasible(P, nmeas, ncon, gamma_max) is None:
        raise SynthesisError(
            f"no stabilizing H-infinity controller with gamma <= {gamma_max:g}: "
            "check the weights (stabilisability, D12/D21 rank)"
        )
    lo, hi = 1e-6, gamma_max
    while hi / lo > 1 + rel_tol:
        mid = np.sqrt(lo * hi)
        if _feasible(P, nmeas, ncon, mid) is None:
            lo = mid
        else:
            hi = mid
    gopt = hi
    gamma = gamma_factor * gopt
    out = _feasible(P, nmeas, ncon, gamma)
    if out is None:
        raise SynthesisError(f"no suboptimal controller at gamma = {gamma:g} (gamma_opt ~ {gopt:g})")
    _, Ak, Bk, Ck, Dk, Ac, Bc, Cc, Dc, rcond = out
    return control.ss(Ak, Bk, Ck, Dk), control.ss(Ac, Bc, Cc, Dc), gamma, gopt, rcond


def scale_controller(Ks, meas_scales, force_scale):
    """Controller in SI: f [N] = force_scale * Ks(diag(meas_scales) y)."""
    Sy = np.diag(meas_scales)
    return control.ss(Ks.A, Ks.B @ Sy, force_scale * Ks.C, force_scale * Ks.D @ Sy)
