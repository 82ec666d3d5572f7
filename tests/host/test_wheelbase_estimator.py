"""The wheelbase preview's front-road estimator (synthesis/preview.py road_estimator, issue 23) on
the half car with passengers: it takes the force commands as known inputs, so a force moves the
measurements but not the estimate (the feedforward it drives stays outside the feedback loop);
it follows the front road in the band the preview acts in and washes out the slow drift; a
wrong estimator noise list is refused naming the field."""

import numpy as np
import pytest

from damperctl.config.params import load_params
from damperctl.config.root import root
from damperctl.models import build_model
from damperctl.synthesis.discrete import sampled_plant
from damperctl.synthesis.preview import PREVIEW_SPEC, _est_response, road_estimator, synthesize_wheelbase

SENSORS = ["passenger_acc_1", "passenger_acc_2", "susp_travel_front", "susp_travel_rear"]
NOISE = [0.02, 0.02, 2e-4, 2e-4]
DT, V = 1e-3, 20.0
F = np.array([0.1, 0.5, 2.0, 3.0, 5.0, 8.0, 12.0, 20.0])  # [Hz]


@pytest.fixture(scope="module")
def car():
    plant = build_model(load_params(root() / "params" / "half_car_passenger.yaml"))
    est = road_estimator(plant, SENSORS, DT, NOISE, 0.1, "C", V, 1.0)
    Ad, Bw, Bu, C, Dw = sampled_plant(plant, SENSORS, [], DT)
    z = np.exp(2j * np.pi * F * DT)
    T = plant.model.roads[1].offset_m / V  # the rear wheel meets the front road T later
    n = Ad.shape[0]
    Yu = np.zeros((len(SENSORS), Bu.shape[1], len(F)), complex)
    Yr = np.zeros((len(SENSORS), len(F)), complex)
    for k, f in enumerate(F):
        w = 2 * np.pi * f
        Yu[:, :, k] = C @ np.linalg.solve(z[k] * np.eye(n) - Ad, Bu)
        wv = np.array([1.0, np.exp(-1j * w * T), 1j * w, 1j * w * np.exp(-1j * w * T)])
        Yr[:, k] = C @ np.linalg.solve(z[k] * np.eye(n) - Ad, Bw @ wv) + Dw @ wv
    return plant, est, z, Yu, Yr


def test_a_force_moves_the_measurements_not_the_estimate(car):
    _, est, z, Yu, _ = car
    for a in range(Yu.shape[1]):
        e = np.zeros((Yu.shape[1], len(F)))
        e[a] = 1.0
        leak = np.abs(_est_response(est, z, np.vstack([Yu[:, a], e / z])))  # [m/N]
        travel = np.abs(Yu[2:, a])  # [m/N] what the same force does to the travel sensors
        assert np.all(leak < 1e-9 * travel.max(axis=0)), (a, leak, travel)
        # without the commands as inputs the estimate would move: the check can fail
        blind = np.abs(_est_response(est, z, np.vstack([Yu[:, a], 0 * e])))
        assert np.all(blind > 1e-3 * travel.max(axis=0))


def test_the_estimate_follows_the_front_road_in_band_and_washes_out_the_drift(car):
    _, est, z, _, Yr = car
    g = np.abs(_est_response(est, z, np.vstack([Yr, np.zeros((2, len(F)))])))  # per m of front road
    band = (F >= 2.0) & (F <= 20.0)
    assert np.all((g[band] > 0.6) & (g[band] < 1.1)), g
    assert g[F == 0.1][0] < 0.2, g  # the 1 Hz washout: a slow drift is not road


def test_a_wrong_noise_list_is_refused_by_name(car):
    plant = car[0]
    spec = {k: f.default for k, f in PREVIEW_SPEC.items() if not f.required}
    spec.update(time_s=0.145, tap_s=0.005, speed_kmh=72.0, q_travel=0.1, q_tyre=0.3, est_noise=[0.02, 0.02])
    roles = {"comfort": ["passenger_acc_2"], "travel": [], "tyre": []}
    with pytest.raises(ValueError, match=r"preview\.est_noise"):
        synthesize_wheelbase(plant, None, SENSORS, DT, spec, roles)
