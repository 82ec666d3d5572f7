"""Metrics of a run, from its log alone (the truth the simulator logged, the commands the
firmware logged), never from the linear model."""
from __future__ import annotations

import numpy as np

from ..models.comfort import shock_metrics, wk_rms


def log_arrays(log, plant_file: dict):
    """Time series from a decoded log (``lcmio.read_log``) and the plant file it ran against.

    Returns dict: t [s], z {output name: array}, force (n, n_u) [N], power (n, n_u) [W],
    road (n, n_r) [m], sensor_seqs, answered (set of sample_seq answered by a command)."""
    truth = sorted(log["TRUTH"], key=lambda m: m.seq)
    names = [o["name"] for o in plant_file["outputs"]]
    t = np.array([m.utime for m in truth]) * 1e-6
    Z = np.array([m.z[:m.n_z] for m in truth]) if truth else np.zeros((0, len(names)))
    nu = truth[0].n_u if truth else 0
    force = np.array([m.force_applied[:nu] for m in truth]) if truth else np.zeros((0, 0))
    power = np.array([m.power[:nu] for m in truth]) if truth else np.zeros((0, 0))
    nr = truth[0].n_r if truth else 0
    road = np.array([m.road[:nr] for m in truth]) if truth else np.zeros((0, 0))
    return {"t": t, "z": {n: Z[:, i] for i, n in enumerate(names)}, "force": force, "power": power,
            "road": road, "sensor_seqs": [m.seq for m in log["SENSORS"]],
            "answered": {m.sample_seq for m in log["COMMANDS"]},
            "static": {o["name"]: o["static"] for o in plant_file["outputs"]}}


def rms(x):
    x = np.asarray(x, dtype=float)
    return float(np.sqrt(np.mean(x ** 2))) if x.size else float("nan")


def peak(x):
    x = np.asarray(x, dtype=float)
    return float(np.max(np.abs(x))) if x.size else float("nan")


FINAL_S = 1.0  # [s] window of the *_final metrics


def final_mean(x, rate_hz, window_s=FINAL_S):
    """Mean of the last round(window_s * rate_hz) samples (the last second: a settled value)."""
    x = np.asarray(x, dtype=float)
    n = min(len(x), int(round(window_s * rate_hz)))
    return float(np.mean(x[-n:])) if n > 0 else float("nan")


def _named(z, prefix):
    return [n for n in z if n == prefix or n.startswith(prefix + "_")]


def _per(values, force_list=False):
    return values if (len(values) > 1 or force_list) else values[0]


def vehicle_metrics(arr, rate_hz):
    """The vehicle metric set (SI). Per-wheel metrics (travel, tyre load) are lists [front, rear]
    on the half car and scalars on the quarter car; passenger metrics are lists, one per seat.
    ISO 2631-1 shock metrics of every run (W_k-weighted, models.comfort.shock_metrics):
    *_vdv [m/s^1.75], *_mtvv [m/s^2] (largest 1 s running RMS), *_crest_factor [-]."""
    z = arr["z"]
    seqs = arr["sensor_seqs"]
    missing = sum(1 for s in set(seqs) if s not in arr["answered"])
    travel, tyres = _named(z, "susp_travel"), _named(z, "tyre_load")
    m = {
        "body_acc_rms": rms(z["body_acc"]),
        "body_acc_wk_rms": wk_rms(z["body_acc"], rate_hz, settle_s=0.0),
        "body_acc_peak": peak(z["body_acc"]),
        "susp_travel_rms": _per([rms(z[n]) for n in travel]),
        "susp_travel_peak": _per([peak(z[n]) for n in travel]),
        "tyre_load_rms_ratio": _per([rms(z[n]) / arr["static"][n] for n in tyres]),
        "force_rms": _per([rms(arr["force"][:, j]) for j in range(arr["force"].shape[1])] or [0.0]),
        # signed means over the last second (payload sag, the steady force a sensor bias leaves)
        "susp_travel_final": _per([final_mean(z[n], rate_hz) for n in travel]),
        "force_final": _per([final_mean(arr["force"][:, j], rate_hz) for j in range(arr["force"].shape[1])] or [0.0]),
        "steps": len(set(seqs)),
        "commands_missing": missing,
    }
    if "pitch_acc" in z:
        m["pitch_acc_rms"] = rms(z["pitch_acc"])
    shock = shock_metrics(z["body_acc"], rate_hz)
    m.update({f"body_acc_{k}": v for k, v in shock.items()})
    seats = _named(z, "passenger_acc")
    if seats:
        m["passenger_acc_rms"] = [rms(z[n]) for n in seats]
        m["passenger_acc_wk_rms"] = [wk_rms(z[n], rate_hz, settle_s=0.0) for n in seats]
        per_seat = [shock_metrics(z[n], rate_hz) for n in seats]
        for k in ("vdv", "mtvv", "crest_factor"):
            m[f"passenger_acc_{k}"] = [s[k] for s in per_seat]
    return m


def building_metrics(arr, log, rate_hz):
    """Floor metrics (lists over floors 1-3, SI), peak device force, the energy the device put
    into the structure over the run (a damper must not: <= 0), and the commanded voltages."""
    z = arr["z"]
    seqs = arr["sensor_seqs"]
    floors = (1, 2, 3)
    dt = 1.0 / rate_hz
    force = arr["force"]
    volts = sorted({round(float(c.voltage[0]), 6) for c in log["COMMANDS"] if c.n_u > 0}) if log else []
    m = {
        "peak_disp_m": [peak(z[f"disp{i}"]) for i in floors],
        "peak_drift_m": [peak(z[f"drift{i}"]) for i in floors],
        "peak_abs_acc_mps2": [peak(z[f"abs_acc{i}"]) for i in floors],
        "rms_disp_m": [rms(z[f"disp{i}"]) for i in floors],
        "rms_abs_acc_mps2": [rms(z[f"abs_acc{i}"]) for i in floors],
        "peak_force_n": peak(force[:, 0]) if force.size else 0.0,
        "device_energy_j": float(np.sum(arr["power"][:, 0]) * dt) if arr["power"].size else 0.0,
        "command_voltages_v": volts,
        "steps": len(set(seqs)),
        "commands_missing": sum(1 for s in set(seqs) if s not in arr["answered"]),
    }
    return m


def run_metrics(road_type, decoded, plant_file, rate_hz):
    """(arrays, metrics) of one decoded log: building metrics for earthquake runs, vehicle ones
    otherwise. The one place runner, PIL and report choose the metric set."""
    arr = log_arrays(decoded, plant_file)
    if road_type == "earthquake":
        return arr, building_metrics(arr, decoded, rate_hz)
    return arr, vehicle_metrics(arr, rate_hz)
