"""The semi-active bound (synthesis/sa_bound.py) on cases with a known answer: a zero-width band
is the passive car (checked against an independent continuous simulation), an unconstrained
force reaches the least-squares optimum of the same cost, and the MR band lies between them."""

import numpy as np
import pytest
import scipy.linalg
import scipy.signal

from damperctl.config.params import load_params
from damperctl.config.root import root
from damperctl.models import build_model
from damperctl.models.comfort import weighted
from damperctl.models.statespace import plant_ss
from damperctl.synthesis import sa_bound as B

pytestmark = pytest.mark.slow  # the semi-active bound's optimisation (not in make test-fast)

DT = 0.001


@pytest.fixture(scope="module")
def plant():
    return build_model(load_params(root() / "params" / "quarter_car_mr.yaml"))


def _road(seconds, seed):
    """A rough random road [m] (integrated white velocity, low-passed): any record will do."""
    rng = np.random.default_rng(seed)
    n = int(seconds / DT)
    v = scipy.signal.lfilter([1.0], [1.0, -0.999], rng.standard_normal(n)) * 2e-4
    return scipy.signal.lfilter([0.2], [1.0, -0.8], v)


def test_zero_width_band_is_the_passive_car(plant):
    """f_y = 0, c_lo = c_hi = 1000: every theta gives the passive damper; the sampled model's
    outputs equal a continuous simulation (scipy lsim) of the car with c = 1000 N s/m added."""
    road = _road(3.0, 1)
    rd = np.gradient(road, DT)
    car = B.QuarterCar(plant, DT)
    env = B.Envelope(1000.0, 1000.0, 0.0)
    rng = np.random.default_rng(2)
    outs = []
    for theta in (np.zeros(len(road)), rng.uniform(0, 1, len(road))):
        X, f, _ = B._simulate(car, road, rd, theta, env, 1.0)
        outs.append(B._outputs(car, X, f, road, rd))
    np.testing.assert_allclose(outs[0], outs[1], rtol=0, atol=1e-12)
    # independent: the continuous car with f = -c v_rel closed analytically
    G = plant_ss(plant, list(B.QuarterCar.OUT) + ["susp_travel"])
    A, Bm, C, D = (np.asarray(m) for m in (G.A, G.B, G.C, G.D))
    gv = car.g
    Acl = A - 1000.0 * np.outer(Bm[:, 2], gv)
    Ccl = C[:3] - 1000.0 * np.outer(D[:3, 2], gv)
    t = np.arange(len(road)) * DT
    _, y, _ = scipy.signal.lsim((Acl, Bm[:, :2], Ccl, D[:3, :2]), np.column_stack([road, rd]), t, interp=False)
    for i in range(3):
        err = np.max(np.abs(y[:, i] - outs[0][:, i])) / np.max(np.abs(y[:, i]))
        assert err < 2e-2, (B.QuarterCar.OUT[i], err)  # explicit force vs exact closed loop


def test_zero_width_band_bound_is_passive(plant):
    road = _road(4.0, 3)
    r = B.bound(plant, road, DT, B.Envelope(1000.0, 1000.0, 0.0), 1000.0, settle_s=1.0, maxiter=20)
    for k in ("body_acc_wk_rms_ratio", "susp_travel_rms_ratio", "tyre_load_rms_ratio_ratio"):
        assert r[k] == pytest.approx(1.0, abs=1e-9), k


def test_gradient_matches_finite_differences(plant):
    road = _road(1.5, 4)
    rd = np.gradient(road, DT)
    car = B.QuarterCar(plant, DT)
    env = B.Envelope(600.0, 900.0, 300.0)
    ref = B.passive_reference(car, road, rd, 1000.0, 200)
    p = B.Problem(car, road, rd, env, ref, limit=0.9, k0=200)  # tight limits: penalties active
    theta = np.random.default_rng(5).uniform(0.2, 0.8, len(road))
    _, g = p.cost_grad(theta)
    for k in (250, 700, 1200):
        h = 1e-5
        tp, tm = theta.copy(), theta.copy()
        tp[k] += h
        tm[k] -= h
        fd = (p.cost(p.stats(tp)[0]) - p.cost(p.stats(tm)[0])) / (2 * h)
        assert g[k] == pytest.approx(fd, rel=1e-4, abs=1e-10), k


def test_unconstrained_force_reaches_the_least_squares_optimum(plant):
    """No band (env None), no limits: min mean(W_k a)^2 / ref + rho mean(f^2) is least squares in
    f; its closed-form optimum (impulse-response matrix) is what the optimizer must approach."""
    road = _road(0.6, 6)
    rd = np.gradient(road, DT)
    car = B.QuarterCar(plant, DT)
    N, k0 = len(road), 100
    ref = B.passive_reference(car, road, rd, 1000.0, k0)
    rho = 1e-4
    p = B.Problem(car, road, rd, None, ref, limit=float("inf"), k0=k0, active_scale=100.0, rho=rho)
    theta, res = B.solve(p, maxiter=3000)
    J_opt = p.cost(p.stats(theta)[0])
    # closed form: a = a0 + H f (H lower-triangular), W_k linear: aw = aw0 + W H f
    X0, f0, _ = B._simulate(car, road, rd, np.zeros(N), None, 1.0)
    a0 = B._outputs(car, X0, f0, road, rd)[:, 0]
    e = np.zeros(N)
    e[0] = 1.0
    X, f, _ = B._simulate(car, np.zeros(N), np.zeros(N), e, None, 1.0)
    h = weighted("wk", B._outputs(car, X, f, np.zeros(N), np.zeros(N))[:, 0], 1.0 / DT)
    W = scipy.linalg.toeplitz(h, np.zeros(N))  # LTI: W_k of the body acceleration per unit force
    aw0 = weighted("wk", a0, 1.0 / DT)
    M = N - k0
    S = slice(k0, None)
    # J(f) = |aw0 + W f|^2_S / (M ref) + rho |f|^2_S / M
    Aq = np.vstack([W[S] / np.sqrt(M * ref["aw"]), np.sqrt(rho / M) * np.eye(N)[S]])
    bq = np.concatenate([-aw0[S] / np.sqrt(M * ref["aw"]), np.zeros(M)])
    f_ls = np.linalg.lstsq(Aq, bq, rcond=None)[0]
    J_ls = float(np.sum((Aq @ f_ls - bq) ** 2))
    assert J_ls < 0.5  # the active optimum is well below passive (J = 1)
    # the least-squares optimum is the global one: the optimizer cannot go below it (a cost
    # inconsistent with the model could), and must come near it. Measured: J_opt 0.0256 against
    # J_ls 0.0217 (18 % above, L-BFGS-B stalls there on this ill-conditioned problem although its
    # gradient equals finite differences, test above): a known gap of the optimizer, not hidden.
    assert J_ls * (1 - 1e-9) <= J_opt <= 1.25 * J_ls


def test_mr_band_lies_between_passive_and_active(plant):
    """The MR envelope: the bound is below the passive car (theta = 1 / 0 are feasible dampers,
    the optimizer starts at 0.5) and its limits hold (within the penalty's tolerance)."""
    road = _road(4.0, 7)
    mr = load_params(root() / "params" / "quarter_car_mr.yaml").devices["mr_damper"]
    env = B.envelope(mr, 2.25)
    assert (env.c_lo, env.c_hi) == pytest.approx((630.0, 866.25))
    assert env.f_y == pytest.approx(329.0, abs=2.0)  # the ~330 N yield force of the parameter file
    r = B.bound(plant, road, DT, env, 1000.0, settle_s=1.0, maxiter=60)
    assert r["body_acc_wk_rms_ratio"] < 0.9
    assert r["susp_travel_rms_ratio"] <= 1.1 * 1.01
    assert r["tyre_load_rms_ratio_ratio"] <= 1.1 * 1.01
