"""H-infinity mixed-sensitivity synthesis (thesis ch. 3-4) through slycot's SB10AD.

Generalized plant (all signals scaled to order one, see ``Scaling``):

    w = [w_road, n_1 .. n_ny]          road shaping input and measurement noises
    u = f / force_scale                actuator force(s) in kN by default
    z = [W_zs x_body, W_zu d_tyre, W_zs2 a_body, (W_zs2 a_pitch), W_u u]
    y = [y_1 + W_n n_1, ...]           the design's measurements, scaled

The road displacement is white noise through r = a_r / (s + w_0) (ISO 8608 roads are integrated
white noise in velocity, w_0 keeps the plant stabilisable); the tyre damper sees
r_dot = -w_0 r + a_r w_road. SB10AD is run first with gamma bisection (job=1, bounded start) to
estimate gamma_opt, then at ``gamma_factor`` x gamma_opt with job=4: a suboptimal, well
conditioned controller that float32 firmware can carry (MODELS.md section 3).
Closed loop convention: positive feedback, u = K y.
"""
from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np
import slycot

from ..config.errors import DamperctlError
from ..models.statespace import first_order, signal_rows


class SynthesisError(DamperctlError):
    pass


@dataclass
class HinfResult:
    K: control.StateSpace        # controller in SI units: measurements [SI] -> force [N]
    gamma: float                 # achieved gamma of the suboptimal controller
    gamma_opt: float             # bisection estimate of the optimum
    order: int
    rcond: np.ndarray
    generalized_plant: control.StateSpace
    z_names: list
    measurement_names: list


def _ss(tf):
    return control.tf2ss(tf) if isinstance(tf, control.TransferFunction) else tf


def generalized_plant(plant, measurements, perf, weights, noise_gain, scales, road_w0, road_gain):
    """Build the generalized plant P: [w; u] -> [z; y] (see module docstring).

    ``perf``: list of (signal name, weight system) for the weighted performance outputs;
    ``weights['W_u']``: weight on the (scaled) control; ``scales``: signal name -> multiplier
    (SI -> design units), ``scales['force']`` = N per design unit of u.
    """
    model = plant.model
    n_r, n_a = len(model.roads), len(model.actuators)
    A, B = first_order(model)
    names = [s for s, _ in perf] + list(measurements)
    C, D = signal_rows(model, [plant.signal(s) for s in names])
    S = np.diag([scales.get(s, 1.0) for s in names])
    C, D = S @ C, S @ D
    n = A.shape[0]
    # Road shaping state r_s (one road; every road input sees it, delays ignored in design).
    Ar = np.array([[-road_w0]])
    # plant inputs [r; r_dot; f]; r = r_s, r_dot = -w0 r_s + a_r w; f = force_scale u
    Br_r = np.ones((n_r, 1))
    Brd_r = -road_w0 * np.ones((n_r, 1))
    Brd_w = road_gain * np.ones((n_r, 1))
    Bmech_r, Bmech_rd, Bmech_f = B[:, :n_r], B[:, n_r:2 * n_r], B[:, 2 * n_r:]
    Dr, Drd, Df = D[:, :n_r], D[:, n_r:2 * n_r], D[:, 2 * n_r:]
    fs = scales["force"]
    A0 = np.block([[A, Bmech_r @ Br_r + Bmech_rd @ Brd_r], [np.zeros((1, n)), Ar]])
    Bw0 = np.vstack([Bmech_rd @ Brd_w, [[road_gain]]])
    Bu0 = np.vstack([Bmech_f * fs, np.zeros((1, n_a))])
    C0 = np.hstack([C, Dr @ Br_r + Drd @ Brd_r])
    Dw0 = Drd @ Brd_w
    Du0 = Df * fs
    base = control.ss(A0, np.hstack([Bw0, Bu0]), C0, np.hstack([Dw0, Du0]))
    # Weights on the performance channels and on u.
    npf, ny = len(perf), len(measurements)
    Wz = control.append(*[_ss(w) for _, w in perf], *[_ss(weights["W_u"])] * n_a)
    # Assemble with interconnect-free algebra: z_perf = Wz_perf(base_perf), z_u = W_u u.
    # P inputs [w_road, noises(ny), u(n_a)], outputs [z(npf + n_a), y(ny)]
    nw = 1 + ny
    # Stack: base_ext outputs [perf(npf), u(n_a), y(ny)] from inputs [w_road, noise(ny), u]
    Cb, Db = base.C, base.D
    C_ext = np.vstack([Cb[:npf], np.zeros((n_a, Cb.shape[1])), Cb[npf:]])
    D_ext = np.zeros((npf + n_a + ny, nw + n_a))
    D_ext[:npf, 0] = Db[:npf, 0]
    D_ext[:npf, nw:] = Db[:npf, 1:]
    D_ext[npf:npf + n_a, nw:] = np.eye(n_a)
    D_ext[npf + n_a:, 0] = Db[npf:, 0]
    D_ext[npf + n_a:, 1:1 + ny] = noise_gain * np.eye(ny)
    D_ext[npf + n_a:, nw:] = Db[npf:, 1:]
    B_ext = np.zeros((base.A.shape[0], nw + n_a))
    B_ext[:, 0] = base.B[:, 0]
    B_ext[:, nw:] = base.B[:, 1:]
    ext = control.ss(base.A, B_ext, C_ext, D_ext)
    Wfull = control.append(Wz, control.ss(np.zeros((0, 0)), np.zeros((0, ny)), np.zeros((ny, 0)), np.eye(ny)))
    P = control.series(ext, Wfull)
    z_names = [f"W*{s}" for s, _ in perf] + [f"W_u*u{j}" for j in range(n_a)]
    return P, z_names


def _sb10ad(P, nmeas, ncon, gamma):
    A, B, C, D = (np.asarray(M, dtype=float) for M in (P.A, P.B, P.C, P.D))
    return slycot.sb10ad(A.shape[0], B.shape[1], C.shape[0], ncon, nmeas, gamma, A, B, C, D, job=4)


def _feasible(P, nmeas, ncon, gamma):
    try:
        out = _sb10ad(P, nmeas, ncon, gamma)
    except Exception:  # slycot raises SlycotArithmeticError / ValueError: no controller at gamma
        return None
    return out if np.max(np.real(np.linalg.eigvals(out[5]))) < 0 else None


def synthesize(P, nmeas, ncon, gamma_factor=1.1, gamma_max=1e4, rel_tol=1e-3):
    """Suboptimal H-infinity controller of P at gamma_factor x the optimum.

    The optimum is bracketed by bisection on log(gamma) with SB10AD job=4 (suboptimal at a given
    gamma) between gamma_max and 1e-6: bounded, so an infeasible design fails instead of hanging.
    Returns (K, CL, gamma, gamma_opt, rcond) in the generalized plant's (scaled) units.
    """
    if _feasible(P, nmeas, ncon, gamma_max) is None:
        raise SynthesisError(f"no stabilizing H-infinity controller with gamma <= {gamma_max:g}: "
                             "check the weights (stabilisability, D12/D21 rank)")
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
