"""An LQ law designed against the semi-active constraint: the weights of an ``lq`` law
(synthesis/semiactive.py) searched with the clipping in the loop.

A clipped LQ (Tseng and Hedrick 1994's "clipped optimal") computes the LQ state feedback of the
car as if the damper were an actuator and lets the damper drop every non-dissipative demand; its
weights are those of the active design, so the loop it was designed for is not the one it runs.
Here the weights (q_travel, q_tyre, r) are chosen for the loop that does run: each candidate law
drives the sampled linear quarter car (synthesis.sa_bound.QuarterCar) through the MR damper's
quasi-static dissipative band (synthesis.sa_bound.Envelope): the demand f_c when it opposes the
extension rate v, clamped to c_lo |v| <= |f| <= f_y + c_hi |v|, else the 0 V force -c_lo v (what
the clipped-optimal voltage law does with a damper that follows its voltage at once). Score: the
W_k mean square relative to the passive car's on the same records, plus a steep penalty where the
suspension travel or the dynamic tyre load rms exceeds its limit x passive (``limits``, default
1.0 and 1.08: margin under the 1.1 acceptance; the passive damper is near the tyre-load optimum,
so the tyre limit cannot be much tighter). Search: Nelder-Mead over log10 of the three weights from the given
start, on ``seeds`` ISO records (``iso_road``; design-time records, not the test roads of the
scenario). The law runs on the exact states here; the firmware's estimator (the washed-out
integrator, the low-passed derivative) and the Spencer damper's hysteresis and voltage filter
are left to the SIL check (docs/DESIGN_NOTES.md gives both figures).
"""

from __future__ import annotations

import math

import numpy as np
import scipy.optimize as so

from ..models.comfort import weighted
from .sa_bound import Envelope, QuarterCar, _outputs
from .semiactive import lq_gains

ISO_GD0 = {"A": 16e-6, "B": 64e-6, "C": 256e-6, "D": 1024e-6, "E": 4096e-6}  # [m^3] Gd(n0), n0 = 0.1


def iso_road(road_class: str, speed_mps: float, duration_s: float, dt: float, seed: int, n_min=0.01, n_max=10.0):
    """An ISO 8608 road profile r(t) [m], (N,) at dt: Gd(n) = Gd(n0) (n / n0)^-2 from n_min to
    n_max [cycles/m], random phases (numpy default_rng(seed)), one component per frequency bin."""
    N = int(round(duration_s / dt))
    f = np.fft.rfftfreq(N, dt)  # [Hz]
    n = f / speed_mps
    df = f[1] - f[0]
    band = (n >= n_min) & (n <= n_max)
    G = np.zeros_like(f)
    G[band] = ISO_GD0[road_class] * (n[band] / 0.1) ** -2.0 / speed_mps  # [m^2/Hz] temporal
    amp = np.sqrt(2.0 * G * df)
    ph = np.random.default_rng(seed).uniform(0.0, 2.0 * np.pi, len(f))
    # sum of a_j cos(2 pi f_j t + ph_j) over the band, by the inverse real FFT (the band lies
    # below Nyquist: n_max V < 1 / (2 dt) for road speeds; the Nyquist bin is excluded)
    band &= np.arange(len(f)) < (N + 1) // 2
    X = np.where(band, amp * np.exp(1j * ph), 0.0) * (N / 2.0)
    return np.fft.irfft(X, n=N)


def clipped_run(
    car: QuarterCar,
    plant,
    road,
    rd,
    gains: dict | None,
    env: Envelope | None,
    eta: float | None = None,
    with_force: bool = False,
):
    """(body_acc, travel, tyre_load) (N, 3) of the car whose damper follows ``gains`` (lq_gains:
    f_c on travel, v_s, v_u; the tyre deflection unmeasured, left out) inside the band ``env``;
    ``gains`` None: the band's own force (a zero-width band is a passive damper); ``env`` None:
    an ideal actuator, f = f_c (the active loop the clipped LQ is designed for). ``eta`` [1/s]:
    the damper as the firmware drives it instead: the clipped-optimal switching (full voltage
    while (f_c - f) f > 0, else 0 V) and the voltage filter of the Spencer model (its eta), the
    band's voltage-dependent share theta following the switch through eta / (s + eta):
    f = -c_lo v - theta (f_y sign(v) + (c_hi - c_lo) v). ``with_force``: also the damper force
    [N] and the extension rate [m/s], (N,) each."""
    from ..models.statespace import signal_rows

    Cs, _ = signal_rows(plant.model, [plant.signal("susp_travel")])
    ctr = Cs[0].tolist()
    nq = plant.model.n
    g_tr, g_vs, g_vu = (0.0, 0.0, 0.0) if gains is None else (gains["travel"], gains["v_s"], gains["v_u"])
    Ad, bd = car.Ad.tolist(), car.Bd.tolist()
    g = car.g.tolist()
    active = env is None
    c_lo, c_hi, f_y = (0.0, 0.0, 0.0) if active else (env.c_lo, env.c_hi, env.f_y)
    n = car.n
    rn = range(n)
    x = [0.0] * n
    X = np.zeros((len(road), n))
    F = np.zeros(len(road))
    V = np.zeros(len(road))
    rl, rdl = road.tolist(), rd.tolist()
    th, a_eta = 0.0, (0.0 if eta is None else 1.0 - math.exp(-eta * car.dt))
    f = 0.0
    for k in range(len(road)):
        X[k] = x
        v = sum(g[i] * x[i] for i in rn)
        tr = sum(ctr[i] * x[i] for i in rn)
        fc = g_tr * tr + g_vs * x[nq] + g_vu * x[nq + 1]
        if active:
            f = fc
        elif eta is not None:
            th += a_eta * ((1.0 if (fc - f) * f > 0.0 else 0.0) - th)
            f = -c_lo * v - th * (math.copysign(f_y, v) * min(1.0, abs(v) / env.eps) + (c_hi - c_lo) * v)
        elif fc * v < 0.0:  # dissipative demand: the damper follows it inside its band
            mag = min(max(abs(fc), c_lo * abs(v)), f_y + c_hi * abs(v))
            f = math.copysign(mag, fc)
        else:
            f = -c_lo * v
        F[k], V[k] = f, v
        x = [sum(Ad[i][j] * x[j] for j in rn) + bd[i][0] * rl[k] + bd[i][1] * rdl[k] + bd[i][2] * f for i in rn]
    Y = _outputs(car, X, F, road, rd)
    return (Y, F, V) if with_force else Y


def _ms(Y, dt, k0):
    aw = weighted("wk", Y[:, 0], 1.0 / dt)
    return np.array([np.mean(aw[k0:] ** 2), np.mean(Y[k0:, 1] ** 2), np.mean(Y[k0:, 2] ** 2)])


def tune_lq(
    plant,
    env: Envelope | None,
    c_passive: float,
    start: dict,
    seeds=(11, 12),
    speed_mps=20.0,
    duration_s=20.0,
    dt=1e-3,
    settle_s=2.0,
    limits=(1.0, 1.08),
    maxfev=120,
    eta=None,
):
    """Weights {q_travel, q_tyre, r} of an ``lq`` law searched against the clipping (module
    docstring) from ``start`` (``env`` None: on the active loop, the clipped LQ's weights; ``eta``:
    the clipped-optimal switching and the damper's voltage filter, ``clipped_run``); returns (weights, figures): figures = rms ratios to passive
    {wk, travel, tyre} of the result on the design records (their mean over ``seeds``)."""
    car = QuarterCar(plant, dt)
    k0 = int(round(settle_s / dt))
    roads = []
    for s in seeds:
        r = iso_road("C", speed_mps, duration_s, dt, s)
        rd = np.gradient(r, dt)
        ref = _ms(clipped_run(car, plant, r, rd, None, Envelope(c_passive, c_passive, 0.0)), dt, k0)
        roads.append((r, rd, ref))
    keys = ("q_travel", "q_tyre", "r")

    def figures(w):
        g = lq_gains(plant, w)
        rs = [_ms(clipped_run(car, plant, r, rd, g, env, eta), dt, k0) / ref for r, rd, ref in roads]
        return np.sqrt(np.mean(rs, axis=0))

    def cost(z):
        w = {k: float(10.0**v) for k, v in zip(keys, z)}
        try:
            fig = figures(w)
        except Exception:  # an LQ problem without a stabilising solution
            return 1e3
        pen = sum(max(0.0, fig[i] / lim - 1.0) ** 2 for i, lim in zip((1, 2), limits))
        return float(fig[0] ** 2 + 1e3 * pen)

    z0 = np.log10([start[k] for k in keys])
    res = so.minimize(cost, z0, method="Nelder-Mead", options={"maxfev": maxfev, "xatol": 0.02, "fatol": 1e-5})
    w = {k: float(f"{10.0**v:.4g}") for k, v in zip(keys, res.x)}
    fig = figures(w)
    return w, {"wk": float(fig[0]), "travel": float(fig[1]), "tyre": float(fig[2])}
