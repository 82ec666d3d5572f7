"""Linear analysis of passive and closed-loop plants: frequency responses to the road and RMS
values on ISO 8608 roads (used to tune designs and to check the SIL results against)."""
from __future__ import annotations

import control
import numpy as np

from ..models.comfort import wk_magnitude
from ..models.statespace import plant_ss, road_frequency_response

ISO_CLASSES = "ABCDEFGH"
N0 = 0.1  # [cycles/m] ISO 8608 reference spatial frequency


def iso_gd_n0(road_class: str) -> float:
    """Geometric-mean G_d(n0) [m^3] of an ISO 8608 class: A 16e-6, x4 per class."""
    return 16e-6 * 4.0 ** ISO_CLASSES.index(road_class)


def iso_temporal_psd(road_class, speed_mps, freqs_hz):
    """One-sided displacement PSD [m^2/Hz] of the road seen at speed V: G_d(f/V) / V."""
    n = np.asarray(freqs_hz) / speed_mps
    return iso_gd_n0(road_class) * (n / N0) ** -2 / speed_mps


def closed_loop(plant, K, sensors, outputs):
    """Closed loop [r; r_dot] -> outputs + actuator forces, K: sensors [SI] -> forces [N],
    positive feedback f = K y. ``K=None`` gives the passive plant (f = 0)."""
    model = plant.model
    n_r, n_a = len(model.roads), len(model.actuators)
    G = plant_ss(plant, list(outputs) + list(sensors))
    no = len(outputs)
    A, B, C, D = G.A, G.B, G.C, G.D
    Bw, Bu = B[:, :2 * n_r], B[:, 2 * n_r:]
    Cz, Cy = C[:no], C[no:]
    Dzw, Dzu, Dyw, Dyu = D[:no, :2 * n_r], D[:no, 2 * n_r:], D[no:, :2 * n_r], D[no:, 2 * n_r:]
    if K is None:
        return control.ss(A, Bw, np.vstack([Cz, np.zeros((n_a, A.shape[0]))]),
                          np.vstack([Dzw, np.zeros((n_a, 2 * n_r))]))
    Ak, Bk, Ck, Dk = K.A, K.B, K.C, K.D
    # f = Ck xk + Dk y, y = Cy x + Dyw w + Dyu f  ->  f = E (Ck xk + Dk Cy x + Dk Dyw w)
    E = np.linalg.inv(np.eye(n_a) - Dk @ Dyu)
    Fx, Fk, Fw = E @ Dk @ Cy, E @ Ck, E @ Dk @ Dyw
    Acl = np.block([[A + Bu @ Fx, Bu @ Fk],
                    [Bk @ (Cy + Dyu @ Fx), Ak + Bk @ Dyu @ Fk]])
    Bcl = np.vstack([Bw + Bu @ Fw, Bk @ (Dyw + Dyu @ Fw)])
    Ccl = np.vstack([np.hstack([Cz + Dzu @ Fx, Dzu @ Fk]), np.hstack([Fx, Fk])])
    Dcl = np.vstack([Dzw + Dzu @ Fw, Fw])
    return control.ss(Acl, Bcl, Ccl, Dcl)


def iso_rms(cl, outputs, road_class, speed_mps, weighted=(), f_lo=0.05, f_hi=150.0, nf=4000,
            n_roads=1, road_delays_s=None):
    """RMS of each closed-loop output (and force) on an ISO road, from the PSD integral.

    ``weighted``: output names whose RMS is also reported W_k weighted (key name + '_wk').
    ``road_delays_s``: per road input delay [s] (rear wheel), default none.
    """
    f = np.geomspace(f_lo, f_hi, nf)
    gains = None
    if road_delays_s is not None:
        gains = np.array([np.exp(-2j * np.pi * f * d) for d in road_delays_s])
    H = road_frequency_response(cl, f, n_roads, gains)
    G = iso_temporal_psd(road_class, speed_mps, f)
    names = list(outputs) + [f"force{j}" for j in range(H.shape[0] - len(outputs))]
    out = {}
    for i, name in enumerate(names):
        out[name] = float(np.sqrt(np.trapezoid(np.abs(H[i]) ** 2 * G, f)))
        if name in weighted:
            out[name + "_wk"] = float(np.sqrt(np.trapezoid((wk_magnitude(f) * np.abs(H[i])) ** 2 * G, f)))
    return out


def road_delays(plant, speed_mps):
    """Delay [s] of each road input behind the front one at speed V: offset / V."""
    return [r.offset_m / speed_mps for r in plant.model.roads]


def linear_metrics(plant, K, sensors, road_class, speed_mps, nf=2000, dt=None, n_min=None):
    """Predicted vehicle metrics (names as ``metrics.vehicle_metrics``) on an ISO road from the
    linear model: the passive plant with K=None. Rear roads delayed by offset / V.
    With ``dt``, K is the discrete controller and the loop is the sampled one the firmware and
    simulator run (``synthesis.discrete.discrete_closed_loop``). ``n_min`` [cycles/m]: the road's
    lowest spatial frequency (default: content from 0.05 Hz)."""
    outs = plant.default_outputs
    if dt is not None and K is not None:
        from .discrete import discrete_closed_loop
        cl = discrete_closed_loop(plant, K, sensors, outs, dt)
    else:
        cl = closed_loop(plant, K, sensors, outs)
    weighted = [o for o in outs if o == "body_acc" or o.startswith("passenger_acc")]
    r = iso_rms(cl, outs, road_class, speed_mps, weighted=weighted, nf=nf,
                f_lo=0.05 if n_min is None else n_min * speed_mps, n_roads=len(plant.model.roads),
                road_delays_s=road_delays(plant, speed_mps))
    per = lambda prefix: [o for o in outs if o == prefix or o.startswith(prefix + "_")]  # noqa: E731
    one = lambda v: v if len(v) > 1 else v[0]  # noqa: E731
    m = {"body_acc_rms": r["body_acc"], "body_acc_wk_rms": r["body_acc_wk"],
         "susp_travel_rms": one([r[o] for o in per("susp_travel")]),
         "tyre_load_rms_ratio": one([r[o] / plant.signal(o).static for o in per("tyre_load")]),
         "force_rms": one([r[f"force{j}"] for j in range(len(plant.model.actuators))])}
    if "pitch_acc" in outs:
        m["pitch_acc_rms"] = r["pitch_acc"]
    seats = per("passenger_acc")
    if seats:
        m["passenger_acc_rms"] = [r[o] for o in seats]
        m["passenger_acc_wk_rms"] = [r[o + "_wk"] for o in seats]
    return m


def ratios(active: dict, passive: dict) -> dict:
    """Element-wise active / passive for the metrics both have (lists compared per entry)."""
    out = {}
    for k, a in active.items():
        p = passive.get(k)
        if isinstance(a, list):
            out[k] = [x / y if y else float("nan") for x, y in zip(a, p)]
        elif isinstance(a, (int, float)) and p:
            out[k] = a / p
    return out
