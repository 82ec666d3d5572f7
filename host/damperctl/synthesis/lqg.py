"""H2/LQG design with acceleration feedback (thesis 6.2, Dyke et al. 1996), through python-control.

LQR on regulated outputs z (weights Q_z, control weight r), the estimator a Kalman filter with the
ground acceleration as process noise and white sensor noise. For a force device the measured
device force is a *known input* of the estimator (thesis eqs. 6.14-6.17):
    x^_dot = A x^ + B f + L (y - C x^ - D f),   f_c = -K x^
so the controller's inputs are [y; f_measured] and its output the desired force f_c. For the
hydraulic actuator the force is a state (measured), the input is the command u, and the
controller is the usual observer-based one on its own output.

The disturbance is the plant's own (``disturbance_ss``): the ground acceleration of the building
(white), or on a vehicle the road, a first-order filtered white noise r = 1 / (s + w_r) w (the
ISO roads are integrated white noise; the corner w_r keeps the road state stable, as the
H-infinity design's ``road_filter``), its velocity r_dot = -w_r r + w: the road is a state of the
estimator, w its process noise.
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np

from ..config.errors import DamperctlError
from ..models.building import building_ss


@dataclass
class LqgResult:
    K: control.StateSpace  # controller: measurements [SI] -> command
    K_lqr: np.ndarray
    L: np.ndarray
    cost_weights: dict


def vehicle_ss(plant, signals, road_corner_hz):
    """(A, Bu, Bw, C, Du, Dw) of a vehicle with each road input as a state: x = [q; q_dot; r],
    r (n_r,) with r_i_dot = -w_r r_i + w_i (w white, [m/s], independent per road input: the rear
    wheel's delayed copy of the front road and the two tracks' coherence are left out, as the
    H-infinity design road's ``per_wheel``), inputs the actuator forces [N] (Bu) and w (Bw, n_r
    columns); outputs ``signals`` (names of the plant's signals, SI). The shapes of
    ``building_ss``."""
    from ..models.statespace import first_order, signal_rows

    model = plant.model
    nr = len(model.roads)
    wr = 2 * np.pi * road_corner_hz
    A0, B0 = first_order(model)
    n = A0.shape[0]
    Br, Brd, Bu = B0[:, :nr], B0[:, nr : 2 * nr], B0[:, 2 * nr :]
    A = np.block([[A0, Br - wr * Brd], [np.zeros((nr, n)), -wr * np.eye(nr)]])
    C0, D0 = signal_rows(model, [plant.signal(s) for s in signals])
    C = np.hstack([C0, D0[:, :nr] - wr * D0[:, nr : 2 * nr]])
    Bw = np.vstack([Brd, np.eye(nr)])
    return A, np.vstack([Bu, np.zeros((nr, Bu.shape[1]))]), Bw, C, D0[:, 2 * nr :], D0[:, nr : 2 * nr]


def disturbance_ss(plant, signals, road_corner_hz=None):
    """(A, Bu, Bd, C, Du, Dd) of the plant with its disturbance input d: the building's ground
    acceleration (``building_ss``), or a vehicle's filtered road (``vehicle_ss``, needs
    ``road_corner_hz``)."""
    if plant.model.Bg is not None:
        return building_ss(plant, signals)
    if road_corner_hz is None:
        raise DamperctlError("a vehicle LQG needs the road filter's corner (road_filter.corner_hz)")
    return vehicle_ss(plant, signals, road_corner_hz)


def lqg(plant, measurements, known_input, regulated, r, ground_noise, sensor_noise, road_corner_hz=None):
    """``regulated``: {signal: weight}; ``sensor_noise``: {signal: sigma}; ``known_input``: the
    measurement that is the device force (None for the hydraulic actuator and a force-actuated
    car); ``ground_noise``: the disturbance's white-noise intensity (ground acceleration
    [(m/s^2)^2 s], road [(m/s)^2 s]); ``road_corner_hz``: a vehicle's road filter corner."""
    est_meas = [m for m in measurements if m != known_input]
    zs = list(regulated)
    A, Bu, Bg, Cz, Dz, _ = disturbance_ss(plant, zs, road_corner_hz)
    Qz = np.diag([regulated[z] for z in zs])
    Q = Cz.T @ Qz @ Cz
    Q = 0.5 * (Q + Q.T)  # symmetric to the last bit (slycot checks; rounding of the product breaks it)
    N = Cz.T @ Qz @ Dz
    n_u = Bu.shape[1]
    R = r * np.eye(n_u) + Dz.T @ Qz @ Dz
    try:
        K_lqr, _, _ = control.lqr(A, Bu, Q, R, N)
    except Exception as e:  # slycot / numpy errors name no file: say which step failed
        raise DamperctlError(f"LQR failed: {e}") from None
    _, _, _, Cy, Dy, Dyg = disturbance_ss(plant, est_meas, road_corner_hz)
    V = np.diag([sensor_noise[m] ** 2 for m in est_meas])
    # ground acceleration is the process noise; absolute accelerations and relative displacements
    # have no direct term in it (Dyg = 0), so process and sensor noise are uncorrelated
    if np.any(np.abs(Dyg) > 1e-9):
        raise DamperctlError(
            f"measurements {est_meas} depend directly on the disturbance input: "
            "the Kalman filter here assumes uncorrelated process and sensor noise"
        )
    W = ground_noise * np.eye(Bg.shape[1])  # one white input per road (a building: the ground)
    try:
        L, _, _ = control.lqe(A, Bg, Cy, W, V)
    except Exception as e:
        raise DamperctlError(f"Kalman filter design failed: {e}") from None
    if known_input is not None:
        # inputs [y_est; f]: x^_dot = (A - L Cy) x^ + L y + (Bu - L Dy) f ; f_c = -K x^
        Ak = A - L @ Cy
        Bk_y = L
        Bk_f = Bu - L @ Dy
        B_full = np.zeros((A.shape[0], len(measurements)))
        for j, m in enumerate(measurements):
            B_full[:, j] = Bk_f[:, 0] if m == known_input else Bk_y[:, est_meas.index(m)]
        K = control.ss(Ak, B_full, -K_lqr, np.zeros((n_u, len(measurements))))
    else:
        Ak = A - Bu @ K_lqr - L @ (Cy - Dy @ K_lqr)
        K = control.ss(Ak, L, -K_lqr, np.zeros((n_u, len(measurements))))
    if np.max(np.real(np.linalg.eigvals(A - Bu @ K_lqr))) >= 0 or np.max(np.real(np.linalg.eigvals(A - L @ Cy))) >= 0:
        raise DamperctlError("LQG: regulator or estimator not stable")
    return LqgResult(K, K_lqr, L, {"regulated": regulated, "r": r})


def building_closed_loop(plant, K, measurements, outputs, known_input):
    """Closed loop a_g -> [outputs; command] with an ideal device (force = command) or the
    hydraulic actuator (its model inside ``building_ss``). K positive-feedback form u = K y."""
    A, Bu, Bg, C, Du, Dg = building_ss(plant, list(outputs) + list(measurements))
    no = len(outputs)
    Cy, Dyu, Dyg = C[no:], Du[no:], Dg[no:]
    Ak, Bk, Ck = K.A, K.B, K.C
    # u = Ck xk (the LQG controller is strictly proper: Dk = 0); measurements y = Cy x + Dyu u + Dyg a_g
    Acl = np.block([[A, Bu @ Ck], [Bk @ Cy, Ak + Bk @ Dyu @ Ck]])
    Bcl = np.vstack([Bg, Bk @ Dyg])
    Ccl = np.vstack([np.hstack([C[:no], Du[:no] @ Ck]), np.hstack([np.zeros((1, A.shape[0])), Ck])])
    Dcl = np.vstack([Dg[:no], [[0.0]]])
    return control.ss(Acl, Bcl, Ccl, Dcl)
