"""The SIL-vs-model frequency-response check (reports/family.py ``frf_check``, the scenario limit
``frf_check_db``) on a road with more than one independent input.

A sampled linear car is driven by a known road, its outputs computed by simulation, and the check
must find that the "log" matches the model within a small fraction of its 1 dB tolerance. On the
full car the road has two partially coherent tracks (left and right): a single-input estimate
against the front-left road, compared with a model in which every wheel sees that one road, is
wrong by tens of dB in roll (the old check reported 196 dB for the full car). The half car (one
track, two wheels a wheelbase apart) must still pass as before. The road here is not the
simulator's: two filtered noises mixed to a coherence of 0.6 between the tracks, each rear wheel
its track's front road delayed by a whole number of samples (the wheelbase at the test speed).
"""

from __future__ import annotations

import control
import numpy as np
import pytest
import scipy.signal

from damperctl.config.params import load_params
from damperctl.models import build_model
from damperctl.reports.family import FRF_TOL_DB, frf_check, road_track_groups
from damperctl.synthesis.analysis import closed_loop, road_tracks

DT = 1e-3  # [s]
DURATION_S = 600.0  # [s] 72 Welch averages: the H1 scatter where |H| is small (the low-frequency
# accelerations, near the wheelbase notches) stays well inside the tolerance
NPERSEG = 65536  # [samples] 4 x the check's segment (FRF_NPERSEG): the passive half car's sharp body
# resonance needs the resolution (a resolution bias of 1.6 dB at 16384), 17 averages


def _road(n, seed):
    """A random profile [m] shaped like an ISO 8608 road in time (displacement PSD ~ f^-2:
    integrated white noise band-passed to 0.3-40 Hz), 1 cm rms."""
    rng = np.random.default_rng(seed)
    b, a = scipy.signal.butter(2, [0.3, 40.0], btype="bandpass", fs=1.0 / DT)
    x = scipy.signal.lfilter(b, a, np.cumsum(rng.standard_normal(n)))
    return 0.01 * x / np.std(x)


def _simulate(plant, outputs, two_track):
    """(arr, cl, speed, tracks): the sampled passive car driven by its road, as log arrays."""
    roads = plant.model.roads
    wheelbase = max(r.offset_m for r in roads)
    lag = int(round(wheelbase / (20.0 * DT)))  # [samples] ~20 m/s, a whole number of samples
    speed = wheelbase / (lag * DT)
    n = int(DURATION_S / DT) + lag
    left = _road(n, 1)
    right = 0.6 * left + 0.8 * _road(n, 2) if two_track else left
    tracks = road_tracks(plant, 1.8 if two_track else None)
    R = np.zeros((n - lag, len(roads)))
    for j, r in enumerate(roads):
        prof = right if (tracks is not None and tracks[j] == 1) else left
        d = int(round(r.offset_m / speed / DT))
        R[:, j] = prof[lag - d : n - d]
    Rdot = np.gradient(R, DT, axis=0)
    cl = control.c2d(closed_loop(plant, None, [], outputs), DT, method="zoh")
    y = control.forced_response(cl, U=np.hstack([R, Rdot]).T, squeeze=False).outputs
    arr = {"road": R, "z": {o: y[i] for i, o in enumerate(outputs)}}
    return arr, cl, speed, tracks


@pytest.mark.parametrize(
    "params, outputs, two_track",
    [
        ("full_car", ["body_acc", "pitch_acc", "roll_acc"], True),
        ("half_car", ["body_acc", "pitch_acc"], False),
    ],
    ids=["full_car_two_tracks", "half_car_one_track"],
)
def test_frf_check_matches_a_known_linear_car(root, params, outputs, two_track):
    plant = build_model(load_params(root / "params" / f"{params}.yaml"))
    arr, cl, speed, tracks = _simulate(plant, outputs, two_track)
    res = frf_check(arr, cl, plant, outputs, 1.0 / DT, speed, tracks, nperseg=NPERSEG)
    assert res["max_abs_db"] <= 0.5 * FRF_TOL_DB, res
    assert res["pass"]
    # one reference input per track: the full car's front-left and front-right roads
    assert [plant.model.roads[g[0]].name for g in road_track_groups(plant, tracks)] == (
        ["fl", "fr"] if two_track else [plant.model.roads[0].name]
    )


def test_frf_check_sees_a_wrong_model(root):
    """The check can fail: the same log against a model whose roll response is 20 % low."""
    plant = build_model(load_params(root / "params" / "full_car.yaml"))
    outputs = ["body_acc", "roll_acc"]
    arr, cl, speed, tracks = _simulate(plant, outputs, True)
    arr["z"]["roll_acc"] = 1.25 * arr["z"]["roll_acc"]
    res = frf_check(arr, cl, plant, outputs, 1.0 / DT, speed, tracks, nperseg=NPERSEG)
    assert res["output"] == "roll_acc" and res["max_abs_db"] >= 20 * np.log10(1.25) - 0.5 * FRF_TOL_DB
    assert not res["pass"]


@pytest.mark.parametrize("track_m, leads", [(1.8, ["fl", "fr"]), (None, ["fl"])], ids=["two_tracks", "one_track"])
def test_log_plots_group_the_plant_files_roads_as_the_model_does(root, track_m, leads):
    """The log report's FRF figure (reports/report.py frf_figure) takes its tracks from the plant
    file and the road entry (reports.frf.plant_file_groups): the same groups as the model side
    (road_track_groups of the built plant), a rear wheel its wheelbase behind its track's lead."""
    import json

    from damperctl.reports.frf import plant_file_groups

    plant = build_model(load_params(root / "params" / "full_car.yaml"))
    pf = json.loads((root / "sim" / "plants" / "full_car.json").read_text())
    road = {"id": "iso", "type": "iso", "track_m": track_m} if track_m else {"id": "iso", "type": "iso"}
    groups, names = plant_file_groups(pf, road)
    assert groups == road_track_groups(plant, road_tracks(plant, track_m))
    assert [names[g[0]] for g in groups] == leads
    wheelbase = max(r.offset_m for r in plant.model.roads)
    assert all(dx in (0.0, pytest.approx(wheelbase)) for _, members in groups for _, dx in members)
    assert sum(len(m) for _, m in groups) == 4


def test_log_plots_refuse_a_centre_line_wheel_on_a_two_track_road():
    """A plant file whose road input sits on the centre line has no track on a two-track road: a
    ValueError naming the input, not a silent one-track estimate."""
    from damperctl.reports.frf import plant_file_groups

    pf = {"name": "odd", "road_inputs": [{"name": "front", "offset_m": 0.0, "lateral_m": 0.0}]}
    with pytest.raises(ValueError, match="'front'"):
        plant_file_groups(pf, {"track_m": 1.5})
    assert plant_file_groups(pf, {})[0] == [(0, [(0, 0.0)])]
