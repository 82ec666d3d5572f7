"""The wheelbase preview's whole sampled loop on a car other than the one it was designed on
(issue 23): plant, feedback, road estimator, the buffer of estimates and the feedforward taps,
as the firmware runs them (firmware/core/fw_app.c, preview.c), as one linear map per period.

On the nominal car the estimator uses the force commands as known inputs, so its estimate does
not depend on them and the feedforward stays outside the feedback loop (synthesis/preview.py):
the loop's eigenvalues are the feedback loop's, the estimator's and the buffer's zeros. On
another car (other sprung mass, spring, tyre, damper) the estimator's model is wrong, the
feedforward force leaks into the estimate, and estimate -> buffer -> taps -> force -> car ->
measurements -> estimate is a loop with a wheelbase of delay in it, which can be unstable while
the feedback alone is not. ``loop_matrix`` builds that loop; its spectral radius < 1 is
stability of the linear loop.

What this does not model: the force limit (saturation), the fade of the feedforward (alpha: 1
here, its worst case), the firmware's float32 arithmetic, the actuator's dynamics (the design is
for the ideal actuator) and a speed other than the design's (the delay D is the design's).

Firmware order per sample k (fw_app_on_sample): the estimator takes y_k and the previous
period's applied force u_{k-1}, x_k = A x_{k-1} + B [y_k; u_{k-1}], r_hat_k = c . x_k, written at
buffer sample k + D; then the feedforward u_ff(k) = sum_i g_i buf(k + i s) = sum_i g_i
r_hat(k + i s - D) ((n - 1) s <= D: every tap reads an estimate already made), added to the
feedback's u_fb(k) = Ck xk_k + Dk y_k.
"""

from __future__ import annotations

import numpy as np

from .discrete import sampled_plant


def loop_matrix(car, Kd, sensors, dt, preview) -> np.ndarray:
    """The autonomous map of the loop's state (module doc) over one period, without road.

    Parameters
    ----------
    car : Plant
        The car the loop runs on (models.build_model of a parameter set).
    Kd : StateSpace
        The design's discrete feedback (ny inputs, nu outputs).
    sensors : list of str
        The design's measurements, in its order.
    dt : float
        [s] period.
    preview : PreviewGains
        The design's wheelbase preview (synthesis/preview.py: taps (nu, n), tap_step, delay D,
        estimator A, B, c of the nominal car).

    Returns
    -------
    ndarray, shape (m, m)
        State [x (plant), xk (feedback), e (estimator), u_prev (nu), R (D + 1 estimates: r_hat_k
        .. r_hat_k-D)] at k -> at k + 1.
    """
    est, taps, s, D = preview.estimator, np.asarray(preview.taps, float), int(preview.tap_step), int(preview.delay)
    if est is None or D <= 0:
        raise ValueError("loop_matrix: a wheelbase preview (estimator and delay) is needed")
    Ad, _, Bu, C, _ = sampled_plant(car, sensors, [], dt)
    Ak, Bk, Ck, Dk = (np.atleast_2d(np.asarray(m, float)) for m in (Kd.A, Kd.B, Kd.C, Kd.D))
    nx, nk, ne, nu = Ad.shape[0], Ak.shape[0], est.A.shape[0], Bu.shape[1]
    nr = D + 1
    n_taps = taps.shape[1]
    if (n_taps - 1) * s > D:
        raise ValueError("loop_matrix: a tap reads beyond the estimates made (n - 1) s > D")
    ny = C.shape[0]
    o = np.cumsum([0, nx, nk, ne, nu, nr])
    m = o[-1]
    M = np.zeros((m, m))
    X, XK, E, U, R = (slice(o[i], o[i + 1]) for i in range(5))
    # y_k = C x_k (no road): rows of M in terms of the old state
    Y = np.zeros((ny, m))
    Y[:, X] = C
    # e_k = A e_{k-1} + B [y_k; u_{k-1}]
    Bey, Beu = est.B[:, :ny], est.B[:, ny:]
    Enew = np.zeros((ne, m))
    Enew[:, E] = est.A
    Enew += Bey @ Y
    Enew[:, U] += Beu
    rk = est.c @ Enew  # r_hat_k
    # R_k = [r_hat_k, R_{k-1}[0 .. D-1]]
    Rnew = np.zeros((nr, m))
    Rnew[0] = rk
    Rnew[1:, R] = np.eye(nr)[:-1]
    # u_ff(k) = sum_i g_i r_hat(k + i s - D) = sum_i g_i R_k[D - i s]
    Uff = np.zeros((nu, m))
    for i in range(n_taps):
        Uff += np.outer(taps[:, i], Rnew[D - i * s])
    Ufb = np.zeros((nu, m))
    Ufb[:, XK] = Ck
    Ufb += Dk @ Y
    Unew = Ufb + Uff
    M[X] = Bu @ Unew
    M[X, X] += Ad
    M[XK] = Bk @ Y
    M[XK, XK] += Ak
    M[E] = Enew
    M[U] = Unew
    M[R] = Rnew
    return M


def spectral_radius(M) -> float:
    return float(np.max(np.abs(np.linalg.eigvals(M)))) if M.size else 0.0
