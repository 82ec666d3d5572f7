"""Frequency responses of a car to its road, per road track: the model's response to each track's
lead road and the multi-input H1 estimate from a log (one definition for the family report's SIL
check, reports/family.py, and the scenario and log-report plots, reports/plots.py and
reports/report.py).

A road with one track (every wheel on the same profile, the rear wheels later) has one input to
estimate against, the front wheel's road; a two-track road (ISO with ``track_m``) has two partially
coherent ones, and a single-input estimate against one of them folds the other's part into it (on
the full car: wrong by tens of dB in roll).
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import scipy.signal

from ..models.statespace import road_input_responses
from ..synthesis.analysis import road_tracks


def track_groups(offsets_m, tracks=None):
    """The independent road inputs: one group per track, [(lead, [(j, dx_m), ...])], ``lead`` the
    road input of the track's front wheel (its log column is the track's reference signal) and
    each member j of the track with its distance ``dx_m`` [m] behind the lead (it sees the lead's
    road delayed by dx / V). ``offsets_m`` [m]: each road input's distance behind the front axle;
    ``tracks``: the track of each road input (synthesis.analysis.road_tracks), None for one track
    under every wheel."""
    off = [float(x) for x in offsets_m]
    tr = [0] * len(off) if tracks is None else list(tracks)
    groups = []
    for t in sorted(set(tr)):
        js = [j for j in range(len(off)) if tr[j] == t]
        lead = min(js, key=lambda j: (off[j], j))
        groups.append((lead, [(j, off[j] - off[lead]) for j in js]))
    return groups


def road_track_groups(plant, tracks=None):
    """``track_groups`` of a plant (models.plant.Plant): its road inputs' offsets."""
    return track_groups([r.offset_m for r in plant.model.roads], tracks)


def plant_file_groups(plant_file: dict, road: dict):
    """(groups, names) of a log's road columns: ``track_groups`` from the plant file's
    ``road_inputs`` (offset_m, lateral_m) and the scenario road entry's ``track_m`` (a two-track
    road when set; the tracks assigned as the simulator does, synthesis.analysis.road_tracks), and
    the road input names."""
    inputs = plant_file.get("road_inputs") or [{"name": "road", "offset_m": 0.0, "lateral_m": 0.0}]
    roads = [SimpleNamespace(name=r["name"], lateral_m=float(r.get("lateral_m", 0.0))) for r in inputs]
    model = SimpleNamespace(model=SimpleNamespace(name=plant_file.get("name", "?"), roads=roads))
    tracks = road_tracks(model, road.get("track_m"))
    return track_groups([r.get("offset_m", 0.0) for r in inputs], tracks), [r["name"] for r in inputs]


def track_frequency_response(cl, freqs_hz, plant, groups, speed_mps):
    """(n_out, n_tracks, n_f) model response of ``cl`` (inputs [r; r_dot; ...]) to each track's
    lead road displacement, every wheel of the track seeing it delayed by its distance behind the
    lead (``track_groups``)."""
    f = np.asarray(freqs_hz, dtype=float)
    H = road_input_responses(cl, f, len(plant.model.roads))  # (n_out, n_r, n_f)
    out = np.zeros((H.shape[0], len(groups), len(f)), dtype=complex)
    for t, (_, members) in enumerate(groups):
        for j, dx in members:
            out[:, t, :] += H[:, j, :] * np.exp(-2j * np.pi * f * dx / speed_mps)
    return out


def estimate_track_frf(arr, output, rate_hz, leads, nperseg=8192):
    """Multi-input H1 estimate (n_tracks, n_f) of ``output`` against the road of each track's
    lead wheel (log columns ``leads``): at each frequency H = S_rr^-1 S_ry, S_rr the (n_t, n_t)
    cross-spectral matrix of the track inputs. On one track it is the single-input H1
    S_ry / S_rr; on two partially coherent tracks it separates what each track causes (a
    single-input estimate against one track would fold the other track's part into it).
    Returns (f [Hz], H [(output unit)/m], shape (n_tracks, n_f); NaN where S_rr is singular)."""
    r = [arr["road"][:, j] for j in leads]
    y = arr["z"][output]
    n = len(r)
    f = None
    G = None
    Sy = None
    for a in range(n):
        fa, Pay = scipy.signal.csd(r[a], y, fs=rate_hz, nperseg=nperseg)
        if G is None:
            f = fa
            G = np.zeros((len(f), n, n), dtype=complex)
            Sy = np.zeros((len(f), n), dtype=complex)
        Sy[:, a] = Pay
        for b in range(n):
            G[:, a, b] = scipy.signal.csd(r[a], r[b], fs=rate_hz, nperseg=nperseg)[1]
    H = np.full((len(f), n), np.nan + 0j)
    ok = np.abs(np.linalg.det(G)) > 0
    H[ok] = np.linalg.solve(G[ok], Sy[ok][..., None])[..., 0]
    return f, H.T
