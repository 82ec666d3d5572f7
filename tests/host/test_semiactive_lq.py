"""The LQ laws of the MR quarter car (synthesis/semiactive.py law ``lq``, synthesis/sa_lq.py):
the gains are the Riccati solution of the quarter car written by hand in the law's coordinates
(an independent derivation of the equations of motion), the closed loop of the full-state LQ is
stable, a costly force asks for nothing, and the semi-active simulation of the design search only
ever dissipates and reduces to the passive car when its band has zero width."""

import numpy as np
import pytest
import scipy.linalg as sla

from damperctl.config.root import root
from damperctl.synthesis import sa_bound as B
from damperctl.synthesis import sa_lq as L
from damperctl.synthesis import semiactive as SA
from damperctl.synthesis.design import run_design

W = {"q_travel": 1958.0, "q_tyre": 7727.0, "r": 2.668e-10}


@pytest.fixture(scope="module")
def plant():
    return run_design(root() / "designs" / "quarter_mr_lq.yaml").plant


def _hand_model(p):
    """x = [travel, tyre_defl, v_s, v_u], road at rest: m a_s = -k travel + f,
    m_t a_u = k travel - k_t tyre_defl - c_t v_u - f (the MR car: no passive damper)."""
    v = p.params.values
    m, mt, k, kt, ct = v["m"], v["m_t"], v["k"], v["k_t"], v["c_t"]
    A = np.array([[0, 0, 1, -1], [0, 0, 0, 1], [-k / m, 0, 0, 0], [k / mt, -kt / mt, 0, -ct / mt]])
    B = np.array([[0.0], [0.0], [1 / m], [-1 / mt]])
    return A, B, m


def test_lq_gains_are_the_riccati_solution_of_the_hand_written_car(plant):
    A, Bm, m = _hand_model(plant)
    # cost a_s^2 + q_tr travel^2 + q_ty tyre^2 + r f^2, a_s = (-k travel + f) / m
    Ca = A[2:3, :]
    Da = Bm[2:3, :]
    Q = Ca.T @ Ca + np.diag([W["q_travel"], W["q_tyre"], 0.0, 0.0])
    N = Ca.T @ Da
    R = Da.T @ Da + W["r"]
    P = sla.solve_continuous_are(A, Bm, Q, R, s=N)
    K = np.linalg.solve(R, Bm.T @ P + N.T)  # f = -K x
    g = SA.lq_gains(plant, W)
    np.testing.assert_allclose([g["travel"], g["tyre_defl"], g["v_s"], g["v_u"]], -K.ravel(), rtol=1e-6)
    assert np.all(np.linalg.eigvals(A - Bm @ K).real < 0)


def test_lq_skyhook_sign_and_costly_force_asks_for_nothing(plant):
    g = SA.lq_gains(plant, W)
    assert g["v_s"] < 0  # against the body's velocity, as a skyhook
    big = max(abs(x) for x in g.values())
    g = SA.lq_gains(plant, {"q_travel": 0.0, "q_tyre": 0.0, "r": 1e4})
    assert max(abs(x) for x in g.values()) < 1e-6 * big


def test_lq_design_file_feeds_travel_and_velocities(plant):
    d = run_design(root() / "designs" / "quarter_mr_lq.yaml")
    g = SA.lq_gains(plant, d.clipped["law"])
    # at DC the estimates of v_s, v_u vanish (washout) and the demand is the travel gain alone
    dc = d.K(0.0)
    np.testing.assert_allclose(np.real(dc).ravel()[:2], [0.0, g["travel"]], atol=1e-6 * abs(g["travel"]))


def _road(seconds=4.0, dt=1e-3):
    r = L.iso_road("C", 20.0, seconds, dt, 5)
    return r, np.gradient(r, dt)


def test_zero_width_band_is_the_passive_car(plant):
    car = B.QuarterCar(plant, 1e-3)
    r, rd = _road()
    band = B.Envelope(1000.0, 1000.0, 0.0)
    passive = L.clipped_run(car, plant, r, rd, None, band)
    law = L.clipped_run(car, plant, r, rd, SA.lq_gains(plant, W), band)
    np.testing.assert_allclose(law, passive, rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("eta", [None, 190.0])
def test_semiactive_run_never_supplies_power(plant, eta):
    car = B.QuarterCar(plant, 1e-3)
    r, rd = _road()
    env = B.envelope(plant.params.devices["mr_damper"], 2.25)
    Y, F, V = L.clipped_run(car, plant, r, rd, SA.lq_gains(plant, W), env, eta, with_force=True)
    act = L.clipped_run(car, plant, r, rd, SA.lq_gains(plant, W), None)
    assert np.all(np.isfinite(Y))
    assert np.all(F * V <= 1e-9)  # [W] the damper only absorbs
    hi = env.f_y + env.c_hi * np.abs(V)
    assert np.all(np.abs(F) <= hi + 1e-9) and np.all(np.abs(F) >= env.c_lo * np.abs(V) - 1e-9)
    # the active loop of the same law is not the clipped one (the clipping acts)
    assert np.max(np.abs(act[:, 0] - Y[:, 0])) > 0.01 * np.max(np.abs(act[:, 0]))


def test_iso_road_has_the_class_spectrum():
    dt, V = 1e-3, 20.0
    r = L.iso_road("C", V, 200.0, dt, 3)
    f = np.fft.rfftfreq(len(r), dt)
    P = 2 * np.abs(np.fft.rfft(r)) ** 2 * dt / len(r)  # one-sided [m^2/Hz]
    band = (f > 1.0) & (f < 10.0)
    n = f[band] / V
    G = L.ISO_GD0["C"] * (n / 0.1) ** -2 / V
    assert np.mean(P[band]) == pytest.approx(np.mean(G), rel=0.05)
