"""ISO 2631-1 frequency weighting W_k (vertical, seated) and weighted RMS.

W_k = H_h H_l H_t H_s with the band-limiting high-pass (0.4 Hz) and low-pass (100 Hz), the
acceleration-velocity transition (12.5 Hz) and the upward step (2.37/3.35 Hz); H_s is not
normalised to unit DC gain (MODELS.md section 2). Check values |W_k|: 1 Hz 0.4825,
6.31 Hz 1.054, 100 Hz 0.0887 (ISO 8041 Annex B).
"""
from __future__ import annotations

import numpy as np
import scipy.signal

SQRT_HALF = 1.0 / np.sqrt(2.0)


def wk_transfer():
    """(num, den) polynomial coefficients of W_k(s) (s in rad/s), highest power first."""
    w = lambda f: 2 * np.pi * f  # noqa: E731
    w1, w2, w3, w4, w5, w6 = w(0.4), w(100.0), w(12.5), w(12.5), w(2.37), w(3.35)
    q1 = q2 = SQRT_HALF
    q4, q5, q6 = 0.63, 0.91, 0.91
    parts = [
        ([1, 0, 0], [1, w1 / q1, w1 ** 2]),                         # H_h
        ([w2 ** 2], [1, w2 / q2, w2 ** 2]),                         # H_l
        ([1 / w3, 1], [1 / w4 ** 2, 1 / (q4 * w4), 1]),             # H_t
        ([1, w5 / q5, w5 ** 2], [1, w6 / q6, w6 ** 2]),             # H_s
    ]
    num, den = np.array([1.0]), np.array([1.0])
    for n, d in parts:
        num, den = np.polymul(num, n), np.polymul(den, d)
    return num, den


def wk_magnitude(freqs_hz):
    num, den = wk_transfer()
    s = 2j * np.pi * np.asarray(freqs_hz, dtype=float)
    return np.abs(np.polyval(num, s) / np.polyval(den, s))


def wk_filter(acc, fs):
    """Apply W_k to an acceleration time history [m/s^2] sampled at fs [Hz] (bilinear, prewarped
    at 12.5 Hz; fs should be >= 1 kHz so the 100 Hz band edge is represented)."""
    num, den = wk_transfer()
    z, p, k = scipy.signal.bilinear_zpk(*scipy.signal.tf2zpk(num, den), fs)
    sos = scipy.signal.zpk2sos(z, p, k)
    return scipy.signal.sosfilt(sos, np.asarray(acc, dtype=float))


def wk_rms(acc, fs, settle_s=2.0):
    """W_k-weighted RMS [m/s^2], discarding the first ``settle_s`` seconds of filter transient."""
    y = wk_filter(acc, fs)
    n0 = min(int(settle_s * fs), len(y) // 2)
    return float(np.sqrt(np.mean(y[n0:] ** 2)))
