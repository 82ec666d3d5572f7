"""The design road of the H-infinity synthesis (synthesis/hinf.py ``road_per_wheel``, design key
``road_filter.per_wheel``): one road under every wheel cannot move a symmetric full car in roll;
one independent road per wheel can, and each w_road_j drives wheel j's road alone."""

from __future__ import annotations

import numpy as np

from damperctl.config.params import load_params
from damperctl.models import build_model
from damperctl.synthesis import hinf
from damperctl.synthesis import weights as W


def _plant_P(root, per_wheel):
    plant = build_model(load_params(root / "params" / "full_car.yaml"))
    perf = [("roll_acc", W.lowpass1(1.0, 10.0)), ("tyre_defl_fl", W.lowpass1(1.0, 10.0))]
    meas = list(plant.default_sensors)
    P, _, w_names = hinf.generalized_plant(
        plant,
        meas,
        perf,
        {"W_u": W.lowpass1(1.0, 10.0)},
        0.1,
        {"force": 1000.0},
        2 * np.pi * 0.1,
        1.0,
        road_per_wheel=per_wheel,
    )
    return plant, P, w_names


def _dc_like(P, i_out, i_in, f_hz=1.0):
    return abs(P(2j * np.pi * f_hz)[i_out, i_in])


def test_one_road_cannot_roll_a_symmetric_car(root):
    plant, P, w = _plant_P(root, False)
    assert [x for x in w if x.startswith("w_road")] == ["w_road"]
    assert _dc_like(P, 0, 0) < 1e-9 * _dc_like(P, 1, 0)  # roll_acc silent, the tyre moves


def test_per_wheel_roads_excite_roll_and_only_their_wheel(root):
    plant, P, w = _plant_P(root, True)
    roads = [x for x in w if x.startswith("w_road")]
    assert roads == [f"w_road{j}" for j in range(len(plant.model.roads))]
    fl = [r.name for r in plant.model.roads].index("fl")
    assert _dc_like(P, 0, w.index(roads[fl])) > 1e-3  # a left-wheel road rolls the body
    # the front-left tyre deflection sees its own road at 10 Hz far more than the rear-right one
    rr = [r.name for r in plant.model.roads].index("rr")
    assert _dc_like(P, 1, w.index(roads[fl]), 10.0) > 10 * _dc_like(P, 1, w.index(roads[rr]), 10.0)
