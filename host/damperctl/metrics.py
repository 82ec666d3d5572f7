"""Metrics of a run, from its log alone (the truth the simulator logged, the commands the
firmware logged), never from the linear model."""
from __future__ import annotations

import numpy as np

from .comfort import wk_rms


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


def vehicle_metrics(arr, rate_hz):
    """The quarter-car metric set (SI): see issue 2 / README."""
    z = arr["z"]
    seqs = arr["sensor_seqs"]
    missing = sum(1 for s in set(seqs) if s not in arr["answered"])
    static_tyre = arr["static"]["tyre_load"]
    return {
        "body_acc_rms": rms(z["body_acc"]),
        "body_acc_wk_rms": wk_rms(z["body_acc"], rate_hz, settle_s=0.0),
        "body_acc_peak": peak(z["body_acc"]),
        "susp_travel_rms": rms(z["susp_travel"]),
        "susp_travel_peak": peak(z["susp_travel"]),
        "tyre_load_rms_ratio": rms(z["tyre_load"]) / static_tyre,
        "force_rms": rms(arr["force"]),
        "steps": len(set(seqs)),
        "commands_missing": missing,
    }
