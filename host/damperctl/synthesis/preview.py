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
