"""Road preview feedforward on top of a robust feedback (docs/DESIGN_NOTES.md "Preview control").

The firmware adds u_ff(k) = sum_i g_i r(t_k + i tau) to the design's feedback force, r the road
height the front wheel will meet (from the ROAD_PREVIEW buffer, firmware/core/preview.h), tau the
tap spacing, over the preview horizon T = (n - 1) tau. The taps g are the H2-optimal ones for the
sampled closed loop of the plant with the design's discrete feedback Kd (the loop the firmware and
the simulator run, synthesis/discrete.py): the feedforward enters outside the loop, so the
feedback's stability, margins and every robustness figure that does not involve the road (payload
sag, sensor bias) stay exactly the feedback's, and the optimal preview is linear in g:

    z(w) = (H_zr(w) + H_zu(w) F(w)) r(w),   F(w) = sum_i g_i e^{j w i tau}

with z the comfort output (body acceleration through ISO 2631-1 W_k), suspension travel and tyre
load, each over its passive rms (the ratios of the acceptance), travel and tyre load weighted by
q_travel, q_tyre. The cost is the ISO 8608 road's stationary variance of z plus the variance the
sensor's height noise causes through F (white in space over the point spacing, its variance
reduced by the firmware's frame fusion to blend / (2 - blend) s^2), on a grid from 0.05 Hz to the
Nyquist frequency: a linear least-squares problem in g (no iteration, reproducible). The noise
term keeps F from amplifying what lies above the road's content (without it the taps grow to
1e12 N/m in alternating signs).

Why H2 and not H-infinity preview: the acceptance is a stationary rms (W_k, travel, tyre load on
a random road), which is an H2 norm of the loop from the road, and the road ahead is a measured
signal, not an unknown worst case: H2 preview minimises exactly the figure that is judged, and a
worst-case (H-infinity) preview would spend force on the single worst road frequency instead. The
robustness against the plant's uncertainty stays with the feedback (H-infinity, unchanged).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..config.files import Field
from ..models.comfort import wk_magnitude
from .analysis import iso_temporal_psd
from .discrete import sampled_plant

PREVIEW_SPEC = {
    "time_s": Field(float, lo=0.0, hi=0.25),  # [s] preview horizon T
    "tap_s": Field(float, positive=True, hi=0.05),  # [s] between taps (a multiple of the period)
    "speed_kmh": Field(float, positive=True, hi=300.0),  # the road the taps are designed for
    "road_class": Field(str, required=False, default="C", choices=tuple("ABCDEFGH")),
    "q_travel": Field(float, lo=0.0, hi=1e6),  # weight of (travel / passive)^2 against (W_k / passive)^2
    "q_tyre": Field(float, lo=0.0, hi=1e6),  # weight of (tyre load / passive)^2
    "noise_m": Field(float, required=False, default=0.0, lo=0.0, hi=0.1),  # [m] the sensor's height noise
    "spacing_m": Field(float, required=False, default=0.05, positive=True, hi=10.0),  # [m] its point spacing
    "blend": Field(float, required=False, default=0.3, positive=True, hi=1.0),  # firmware frame fusion
    "fade_s": Field(float, required=False, default=0.05, positive=True, hi=1.0),  # [s] fade in / out
    # where the road ahead comes from: the ROAD_PREVIEW sensor, or (half / full car) the front
    # axle's road estimated from the car's own measurements, met by the rear axle a wheelbase later
    "source": Field(str, required=False, default="sensor", choices=("sensor", "wheelbase")),
    # wheelbase: the estimator's measurement noise [SI], one sigma per design measurement (in the
    # design's order): the Kalman filter's R and the noise the taps are designed against
    "est_noise": Field(list, required=False, default=None),
    # wheelbase: the road corner of the estimator's road model r' = -2 pi f_c r + w [Hz]
    "est_corner_hz": Field(float, required=False, default=0.1, positive=True, hi=10.0),
    # wheelbase: [Hz] first-order washout of the estimate (its slow drift after a payload or a
    # sensor bias, which the zero static gain alone would turn into a force when it ramps)
    "est_washout_hz": Field(float, required=False, default=0.3, positive=True, hi=10.0),
    # wheelbase: the actuators (plant names) that get the feedforward (default: every one)
    "actuators": Field(list, required=False, default=None),
    # wheelbase: weight of (feedforward force rms / f_max)^2 against the comfort terms
    "q_force": Field(float, required=False, default=0.0, lo=0.0, hi=1e6),
}
OUTPUTS = ("body_acc", "susp_travel", "tyre_load")
F_LO = 0.05  # [Hz]
F_METRIC_HI = 150.0  # [Hz] the metric integrals' upper end (synthesis/analysis.py)


@dataclass
class PreviewGains:
    taps: np.ndarray  # [N/m] (nu, n_taps)
    tap_step: int  # [samples]
    spec: dict
    figures: dict = field(default_factory=dict)  # predicted ratios to passive (linear, sampled loop)
    delay: int = 0  # [samples] wheelbase preview: the rear axle meets the front road D samples later (0: sensor)
    estimator: object = None  # RoadEstimator of the front road (wheelbase preview; None: the sensor's)


def _responses(plant, Kd, sensors, dt, f):
    """(H_zr, H_zu, H_zr passive) on the frequencies f [Hz]: (3, nf) each, the sampled loop with
    u = Kd y + u_ff (one actuator)."""
    Ad, Bw, Bu, C, Dw = sampled_plant(plant, sensors, list(OUTPUTS), dt)
    no = len(OUTPUTS)
    Cy, Dyw = C[no:], Dw[no:]
    Ak, Bk, Ck, Dk = Kd.A, Kd.B, Kd.C, Kd.D
    nk = Ak.shape[0]
    Acl = np.block([[Ad + Bu @ Dk @ Cy, Bu @ Ck], [Bk @ Cy, Ak]])
    Bcl = np.vstack([Bw + Bu @ Dk @ Dyw, Bk @ Dyw])
    Bff = np.vstack([Bu, np.zeros((nk, Bu.shape[1]))])
    Ccl = np.hstack([C[:no], np.zeros((no, nk))])
    w = 2 * np.pi * f
    z = np.exp(1j * w * dt)
    Hr, Hu, H0 = (np.zeros((no, len(f)), complex) for _ in range(3))
    for k in range(len(f)):
        rhs = np.column_stack([Bcl[:, 0] + 1j * w[k] * Bcl[:, 1], Bff[:, 0]])
        X = np.linalg.solve(z[k] * np.eye(Acl.shape[0]) - Acl, rhs)
        Hr[:, k] = Ccl @ X[:, 0] + Dw[:no, 0] + 1j * w[k] * Dw[:no, 1]
        Hu[:, k] = Ccl @ X[:, 1]
        x0 = np.linalg.solve(z[k] * np.eye(Ad.shape[0]) - Ad, Bw[:, 0] + 1j * w[k] * Bw[:, 1])
        H0[:, k] = C[:no] @ x0 + Dw[:no, 0] + 1j * w[k] * Dw[:no, 1]
    return Hr, Hu, H0


def synthesize(plant, Kd, sensors, dt, spec) -> PreviewGains:
    """The H2 preview taps of the module docstring for a one-actuator, one-road car."""
    if len(plant.model.actuators) != 1 or len(plant.model.roads) != 1:
        raise ValueError("preview synthesis: one actuator and one road input (quarter car)")
    tap_step = int(round(spec["tap_s"] / dt))
    if tap_step < 1 or abs(tap_step * dt - spec["tap_s"]) > 1e-9:
        raise ValueError(f"preview.tap_s {spec['tap_s']} is not a multiple of the period {dt}")
    n = int(round(spec["time_s"] / spec["tap_s"])) + 1
    V = spec["speed_kmh"] / 3.6
    nyq = 0.5 / dt
    f = np.unique(np.concatenate([np.geomspace(F_LO, F_METRIC_HI, 1500), np.linspace(F_METRIC_HI, 0.9999 * nyq, 700)]))
    df = np.gradient(f)
    Hr, Hu, H0 = _responses(plant, Kd, sensors, dt, f)
    G = iso_temporal_psd(spec["road_class"], V, f)
    wk = wk_magnitude(f)
    m = f <= F_METRIC_HI

    def rms(H, wt=1.0, psd=G):
        wt = np.broadcast_to(wt, f.shape)
        return float(np.sqrt(np.trapezoid(((wt * np.abs(H)) ** 2 * psd)[m], f[m])))

    passive = [rms(H0[0], wk), rms(H0[1]), rms(H0[2])]
    weights = [wk / passive[0], np.sqrt(spec["q_travel"]) / passive[1], np.sqrt(spec["q_tyre"]) / passive[2]]
    b = spec["blend"]
    noise_psd = 2.0 * spec["noise_m"] ** 2 * b / (2.0 - b) * spec["spacing_m"] / V  # one-sided [m^2/Hz]
    Phi = np.exp(1j * np.outer(2 * np.pi * f, np.arange(n) * tap_step * dt))  # (nf, n)
    rows, rhs = [], []
    for o in range(3):
        wt = np.broadcast_to(weights[o], f.shape)
        s = np.sqrt(G * df) * wt
        A = (s * Hu[o])[:, None] * Phi
        rows += [A.real, A.imag]
        rhs += [-(s * Hr[o]).real, -(s * Hr[o]).imag]
        if noise_psd > 0:
            A = (np.sqrt(noise_psd * df) * wt * Hu[o])[:, None] * Phi
            rows += [A.real, A.imag]
            rhs += [np.zeros(len(f))] * 2
    # zero static gain (sum g_i = 0): a constant road height needs no force (the spring carries
    # the car over it), and on long undulations a nonzero sum pushes the body against the road's
    # slow rise and fall: the stroke of the long-wave road. Solved in the null space of the sum.
    N = np.vstack([np.eye(n - 1), -np.ones((1, n - 1))])  # g = N c: sum g = 0
    c, *_ = np.linalg.lstsq(np.vstack(rows) @ N, np.concatenate(rhs), rcond=None)
    g = N @ c
    F = Phi @ g
    H = Hr + Hu * F
    noise = np.full_like(f, noise_psd)
    # the long-wave road (content down to 0.001 cycles/m) with the same taps: its travel ratio
    lw = f >= 0.001 * V
    f_lw = np.geomspace(0.001 * V, F_LO, 200)[:-1]
    Hr_lw, Hu_lw, H0_lw = _responses(plant, Kd, sensors, dt, f_lw)
    Phi_lw = np.exp(1j * np.outer(2 * np.pi * f_lw, np.arange(n) * tap_step * dt))
    G_lw = iso_temporal_psd(spec["road_class"], V, f_lw)

    def lw_rms(H_low, H_high):
        low = np.trapezoid(np.abs(H_low) ** 2 * G_lw, f_lw)
        return float(np.sqrt(low + np.trapezoid((np.abs(H_high) ** 2 * G)[m & lw], f[m & lw])))

    figs = {
        "travel_lw_ratio": lw_rms(Hr_lw[1] + Hu_lw[1] * (Phi_lw @ g), H[1]) / lw_rms(H0_lw[1], H0[1]),
        "wk_ratio": rms(H[0], wk) / passive[0],
        "travel_ratio": rms(H[1]) / passive[1],
        "tyre_ratio": rms(H[2]) / passive[2],
        "feedback_wk_ratio": rms(Hr[0], wk) / passive[0],
        "wk_ratio_with_noise": float(np.hypot(rms(H[0], wk), rms(Hu[0] * F, wk, noise))) / passive[0],
    }
    return PreviewGains(g[None, :], tap_step, dict(spec), figs)


# --- wheelbase preview (half / full car): the rear axle meets the front axle's road ---------------


@dataclass
class RoadEstimator:
    """The front road's estimate from the car's own measurements (firmware/core/preview.h):
    x_k = A x_k-1 + B v_k, r_hat_k = c . x_k [m], v_k = [y_k; u_k-1] (the design's measurements
    and the force commands of the previous period)."""

    A: np.ndarray  # (n, n)
    B: np.ndarray  # (n, ny + nu)
    c: np.ndarray  # (n,)


def road_estimator(plant, sensors, dt, noise, corner_hz, road_class, speed_mps, washout_hz) -> RoadEstimator:
    """Steady-state Kalman filter of the front road height on the ZOH-sampled plant
    (synthesis/discrete.sampled_plant, the model the taps are designed on), every road input a
    first-order state r+ = a r + xi, a = exp(-2 pi f_c dt), xi white with the ISO road's
    velocity spectrum (its r_dot input taken as the state's increment over the period). The
    filter uses the force commands as known inputs, so on the nominal plant its estimate does
    not depend on them: the feedforward it drives stays outside the feedback loop. The estimate
    is washed out at ``washout_hz`` (first order): what drifts slowly in it (a payload's sag or
    an accelerometer bias read as road) does not reach the taps."""
    from scipy.linalg import solve_discrete_are

    Ad, Bw, Bu, C, Dw = sampled_plant(plant, sensors, [], dt)
    nr = len(plant.model.roads)
    N = Ad.shape[0]
    a = float(np.exp(-2 * np.pi * corner_hz * dt))
    # the ISO displacement PSD G(f) = c / f^2 (one-sided): velocity PSD (2 pi)^2 c, two-sided q
    q = 0.5 * (2 * np.pi) ** 2 * float(iso_temporal_psd(road_class, speed_mps, np.array([1.0]))[0])
    Br, Brd = Bw[:, :nr], Bw[:, nr:]
    A = np.block([[Ad, Br + Brd * (a - 1.0) / dt], [np.zeros((nr, N)), a * np.eye(nr)]])
    B = np.vstack([Bu, np.zeros((nr, Bu.shape[1]))])
    G = np.vstack([Brd / dt, np.eye(nr)])
    Cy = np.hstack([C, Dw[:, :nr] + Dw[:, nr:] * (a - 1.0) / dt])
    Q = G @ (q * dt * np.eye(nr)) @ G.T
    R = np.diag(np.asarray(noise, float) ** 2)
    P = solve_discrete_are(A.T, Cy.T, Q + 1e-18 * np.eye(A.shape[0]), R)
    L = P @ Cy.T @ np.linalg.inv(Cy @ P @ Cy.T + R)
    IL = np.eye(A.shape[0]) - L @ Cy
    c = np.zeros(A.shape[0])
    c[N] = 1.0  # the front road (the plant's first road input, offset 0)
    Ae, Be = IL @ A, np.hstack([L, IL @ B])
    # washout r - lp, lp_k = lp_k-1 + b (r_k - lp_k-1): one more state, the same form
    b = 1.0 - float(np.exp(-2 * np.pi * washout_hz * dt))
    n = Ae.shape[0]
    Aw = np.block([[Ae, np.zeros((n, 1))], [b * (c @ Ae)[None, :], np.array([[1.0 - b]])]])
    Bw_ = np.vstack([Be, b * (c @ Be)[None, :]])
    return RoadEstimator(Aw, Bw_, np.concatenate([c, [-1.0]]))


def _est_response(est: RoadEstimator, z, V):
    """r_hat(z) of the estimator for the input V (ny + nu, nf) at z = e^{j w dt}."""
    n = est.A.shape[0]
    out = np.zeros(V.shape[1], complex)
    for k in range(V.shape[1]):
        x = np.linalg.solve(np.eye(n) - est.A / z[k], est.B @ V[:, k])
        out[k] = est.c @ x
    return out


def synthesize_wheelbase(plant, Kd, sensors, dt, spec, roles) -> PreviewGains:
    """H2 taps of the wheelbase preview: every actuator's feedforward over the front road the
    estimator has seen, u_ff,a(k) = sum_i g_a,i r_hat(k - D + i s), D = wheelbase / (V dt) samples
    (the rear axle meets at sample k the road the front axle met at k - D), on the sampled closed
    loop with the feedback Kd, the rear road the front one delayed by the wheelbase. Cost: every
    comfort output (``roles["comfort"]``, W_k) over its passive rms, travel and tyre load outputs
    weighted by q_travel, q_tyre over theirs, plus the measurement noise through the estimator
    and the taps; zero static gain per actuator. ``roles``: {"comfort", "travel", "tyre"}: names."""
    roads = plant.model.roads
    if len(roads) != 2 or roads[0].offset_m != 0.0 or not roads[1].offset_m > 0.0:
        raise ValueError("wheelbase preview: a car with a front and a rear road input (half car)")
    nu, ny = len(plant.model.actuators), len(sensors)
    noise = spec["est_noise"]
    if noise is None or len(noise) != ny or not all(isinstance(v, (int, float)) and v > 0 for v in noise):
        raise ValueError(f"preview.est_noise: one positive sigma per measurement ({', '.join(sensors)})")
    tap_step = int(round(spec["tap_s"] / dt))
    if tap_step < 1 or abs(tap_step * dt - spec["tap_s"]) > 1e-9:
        raise ValueError(f"preview.tap_s {spec['tap_s']} is not a multiple of the period {dt}")
    V = spec["speed_kmh"] / 3.6
    T = roads[1].offset_m / V
    D = int(round(T / dt))
    n = int(round(spec["time_s"] / spec["tap_s"])) + 1
    if (n - 1) * tap_step > D:
        raise ValueError(
            f"preview.time_s {spec['time_s']:g}: the rear axle meets the front road {D * dt:g} s later "
            f"at {spec['speed_kmh']:g} km/h (wheelbase {roads[1].offset_m:g} m): at most that"
        )
    names = [a.name for a in plant.model.actuators]
    act = names if spec["actuators"] is None else spec["actuators"]
    if not act or any(a not in names for a in act) or len(set(act)) != len(act):
        raise ValueError(f"preview.actuators {act}: distinct names of the plant's actuators ({', '.join(names)})")
    on = [names.index(a) for a in act]
    est = road_estimator(
        plant, sensors, dt, noise, spec["est_corner_hz"], spec["road_class"], V, spec["est_washout_hz"]
    )
    outs = list(roles["comfort"]) + list(roles["travel"]) + list(roles["tyre"])
    no, nc, nt = len(outs), len(roles["comfort"]), len(roles["travel"])
    nyq = 0.5 / dt
    f = np.unique(np.concatenate([np.geomspace(F_LO, F_METRIC_HI, 1200), np.linspace(F_METRIC_HI, 0.9999 * nyq, 400)]))
    w = 2 * np.pi * f
    z = np.exp(1j * w * dt)
    df = np.gradient(f)
    L = _loop_responses(plant, Kd, sensors, outs, dt, f, T)
    Hr, Hu, H0 = L["Hr"], L["Hu"], L["H0"]
    # the estimate of the front road (per unit front road): from the measurements and the
    # previous period's force commands of the loop
    rhat = _est_response(est, z, np.vstack([L["Yr"], L["Ur"] / z]))
    # and of a unit feedforward force: 0 on the nominal plant (the known input), reported
    leak = max(
        float(np.max(np.abs(_est_response(est, z, np.vstack([L["Yu"][:, a], L["Uu"][:, a] / z]))))) for a in range(nu)
    )
    G = iso_temporal_psd(spec["road_class"], V, f)
    wk = wk_magnitude(f)
    m = f <= F_METRIC_HI

    def rms(H, wt=1.0, psd=G):
        wt = np.broadcast_to(wt, f.shape)
        return float(np.sqrt(np.trapezoid(((wt * np.abs(H)) ** 2 * psd)[m], f[m])))

    wts = []
    for o in range(no):
        base = wk if o < nc else np.ones_like(f)
        q = 1.0 if o < nc else (spec["q_travel"] if o < nc + nt else spec["q_tyre"])
        wts.append(base * np.sqrt(q) / rms(H0[o], wk if o < nc else 1.0))
    lag = np.exp(1j * np.outer(w, (np.arange(n) * tap_step - D) * dt))  # (nf, n): r_hat(k - D + i s)
    # the estimate's response to each measurement's noise (white over the sample rate)
    noise_rows = []
    for j in range(ny):
        e = np.zeros((ny + nu, len(f)), complex)
        e[j] = 1.0
        noise_rows.append((2.0 * noise[j] ** 2 * dt, _est_response(est, z, e)))
    rows, rhs = [], []
    for o in range(no):
        s = np.sqrt(G * df) * wts[o]
        A = np.hstack([(s * Hu[o, a] * rhat)[:, None] * lag for a in on])
        rows += [A.real, A.imag]
        rhs += [-(s * Hr[o]).real, -(s * Hr[o]).imag]
        for psd, rn in noise_rows:
            A = np.hstack([(np.sqrt(psd * df) * wts[o] * Hu[o, a] * rn)[:, None] * lag for a in on])
            rows += [A.real, A.imag]
            rhs += [np.zeros(len(f))] * 2
    if spec["q_force"] > 0:  # the feedforward's own force, over the actuator's limit
        for a in on:
            s = np.sqrt(G * df * spec["q_force"]) / plant.model.actuators[a].f_max
            A = np.zeros((len(f), len(on) * n), complex)
            A[:, on.index(a) * n : (on.index(a) + 1) * n] = (s * rhat)[:, None] * lag
            rows += [A.real, A.imag]
            rhs += [np.zeros(len(f))] * 2
    Z = np.vstack([np.eye(n - 1), -np.ones((1, n - 1))])  # zero static gain per actuator
    Nsp = np.kron(np.eye(len(on)), Z)
    cz, *_ = np.linalg.lstsq(np.vstack(rows) @ Nsp, np.concatenate(rhs), rcond=None)
    g = np.zeros((nu, n))
    g[on] = (Nsp @ cz).reshape(len(on), n)
    F = lag @ g.T  # (nf, nu)
    H = Hr + sum(Hu[:, a] * (F[:, a] * rhat) for a in range(nu))
    figs = {"delay_samples": float(D), "estimator_u_leak_m_per_n": leak}
    for a in range(nu):  # the force command (feedback and feedforward) [N rms]
        Ua = L["Ur"][a] + sum(L["Uu"][a, b] * F[:, b] * rhat for b in range(nu))
        figs[f"force_rms_{names[a]}"] = rms(Ua)
        figs[f"force_rms_{names[a]}_feedback"] = rms(L["Ur"][a])
    for o, name in enumerate(outs):
        wt = wk if o < nc else 1.0
        noisevar = sum(
            rms(sum(Hu[o, a] * F[:, a] for a in range(nu)) * rn, wt, np.full_like(f, psd)) ** 2
            for psd, rn in noise_rows
        )
        figs[f"{name}_ratio"] = rms(H[o], wt) / rms(H0[o], wt)
        figs[f"{name}_feedback_ratio"] = rms(Hr[o], wt) / rms(H0[o], wt)
        figs[f"{name}_ratio_with_noise"] = float(np.sqrt(rms(H[o], wt) ** 2 + noisevar)) / rms(H0[o], wt)
    return PreviewGains(g, tap_step, dict(spec), figs, delay=D, estimator=est)


def _loop_responses(plant, Kd, sensors, outs, dt, f, T):
    """The sampled loop u = Kd y + u_ff on the frequencies f [Hz], the front road r and the rear
    road r e^{-j w T}: per unit front road the outputs Hr (no, nf), measurements Yr (ny, nf) and
    force commands Ur (nu, nf); per unit feedforward force of actuator a Hu (no, nu, nf), Yu
    (ny, nu, nf), Uu (nu, nu, nf) (the command: the feedback's plus the feedforward); the
    passive plant's outputs H0 (no, nf)."""
    Ad, Bw, Bu, C, Dw = sampled_plant(plant, sensors, outs, dt)
    no, nu = len(outs), Bu.shape[1]
    Cy, Dyw = C[no:], Dw[no:]
    Ak, Bk, Ck, Dk = Kd.A, Kd.B, Kd.C, Kd.D
    nk = Ak.shape[0]
    Acl = np.block([[Ad + Bu @ Dk @ Cy, Bu @ Ck], [Bk @ Cy, Ak]])
    Bcl = np.vstack([Bw + Bu @ Dk @ Dyw, Bk @ Dyw])
    Bff = np.vstack([Bu, np.zeros((nk, nu))])
    Cz = np.hstack([C[:no], np.zeros((no, nk))])
    Cyc = np.hstack([Cy, np.zeros((Cy.shape[0], nk))])
    Cu = np.hstack([Dk @ Cy, Ck])
    w = 2 * np.pi * f
    z = np.exp(1j * w * dt)
    nf, ny = len(f), Cy.shape[0]
    out = {
        k: np.zeros(s, complex)
        for k, s in (
            ("Hr", (no, nf)),
            ("Yr", (ny, nf)),
            ("Ur", (nu, nf)),
            ("Hu", (no, nu, nf)),
            ("Yu", (ny, nu, nf)),
            ("Uu", (nu, nu, nf)),
            ("H0", (no, nf)),
        )
    }
    eye, eye0 = np.eye(Acl.shape[0]), np.eye(Ad.shape[0])
    for k in range(nf):
        d = np.exp(-1j * w[k] * T)
        wv = np.concatenate([np.array([1.0, d]), 1j * w[k] * np.array([1.0, d])])  # [r_f, r_r, rd_f, rd_r]
        M = np.linalg.solve(z[k] * eye - Acl, np.column_stack([Bcl @ wv, Bff]))
        xr, xu = M[:, 0], M[:, 1:]
        out["Hr"][:, k] = Cz @ xr + Dw[:no] @ wv
        out["Yr"][:, k] = Cyc @ xr + Dyw @ wv
        out["Ur"][:, k] = Cu @ xr + Dk @ Dyw @ wv
        out["Hu"][:, :, k] = Cz @ xu
        out["Yu"][:, :, k] = Cyc @ xu
        out["Uu"][:, :, k] = Cu @ xu + np.eye(nu)
        x0 = np.linalg.solve(z[k] * eye0 - Ad, Bw @ wv)
        out["H0"][:, k] = C[:no] @ x0 + Dw[:no] @ wv
    return out
