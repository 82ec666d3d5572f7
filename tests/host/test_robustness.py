"""Robustness figures (synthesis/robustness.py): known answers first, then the vehicle designs
against the limits a car controller is held to (static stiffness, time constant, disk margins,
parameter box). The design checks fail if a design regresses."""

import functools
import control
import numpy as np
import pytest

from damperctl.config.params import load_params
from damperctl.config.root import root
from damperctl.models import build_model
from damperctl.models.assembly import GRAVITY
from damperctl.synthesis import robustness as R
from damperctl.synthesis.design import run_design

pytestmark = pytest.mark.slow  # a robustness box of every vehicle design (not in make test-fast)

DT = 1e-3


def static_controller(D):
    """A memoryless discrete controller f = D y (positive feedback, SI)."""
    return control.ss([], [], [], np.atleast_2d(D), DT)


@pytest.fixture(scope="module")
def quarter():
    return build_model(load_params(root() / "params" / "quarter_car.yaml"))


@pytest.fixture(scope="module")
def half():
    return build_model(load_params(root() / "params" / "half_car.yaml"))


def test_disk_interval_known_values():
    g, p = R.disk_interval(2 / 3)
    assert g == pytest.approx([0.5, 2.0]) and p == pytest.approx(2 * np.degrees(np.arctan(1 / 3)))
    assert R.disk_interval(2.0)[0][1] == float("inf") and R.disk_interval(2.0)[1] == pytest.approx(90.0)


def test_disk_margin_static_loops_known_answer():
    """L = diag(k1, k2): each loop's balanced disk margin is 2 (1 + k) / |1 - k|; all loops at once
    it is the smaller one (decoupled loops)."""
    k1, k2 = 4.0, 0.5
    L = control.ss([], [], [], np.diag([k1, k2]), DT)
    dm = R.disk_margins(L, DT, n_freq=50)
    a1, a2 = 2 * (1 + k1) / abs(1 - k1), 2 * (1 + k2) / abs(1 - k2)
    assert dm["per_loop"][0]["alpha"] == pytest.approx(a1)
    assert dm["per_loop"][1]["alpha"] == pytest.approx(a2)
    assert dm["alpha"] == pytest.approx(min(a1, a2), rel=1e-3)


def test_one_loop_response_closes_the_others():
    """Loop broken at input 0 with input 1 closed: l0 = L00 - L01 L10 / (1 + L11)."""
    M = np.array([[0.3, 0.8], [-0.5, 2.0]])
    H = np.repeat(M[:, :, None], 3, axis=2).astype(complex)
    l0 = R.one_loop_response(H, 0)
    assert l0 == pytest.approx(np.full(3, 0.3 - 0.8 * -0.5 / 3.0))


def test_passive_sag_is_mg_over_k(quarter, half):
    """Static equilibrium: +100 kg on the quarter car sags m g / k; +200 kg at the half car's
    centre of mass splits by the lever rule, each axle sagging its share / its spring."""
    f = R.static_figures(quarter, static_controller(np.zeros((1, 2))), ["body_acc", "susp_travel"], DT)
    assert f["payload"]["passive_sag_m"][0] == pytest.approx(100 * GRAVITY / 18615.0, rel=1e-9)
    assert f["payload"]["sag_m"] == pytest.approx(f["payload"]["passive_sag_m"])
    assert f["static_stiffness_ratio"] == pytest.approx([1.0])
    v = half.params.values
    meas = half.default_sensors
    h = R.static_figures(half, static_controller(np.zeros((2, len(meas)))), meas, DT)
    F = 200 * GRAVITY
    front = F * v["b2"] / (v["b1"] + v["b2"]) / v["k1"]
    rear = F * v["b1"] / (v["b1"] + v["b2"]) / v["k2"]
    assert h["payload"]["passive_sag_m"] == pytest.approx([front, rear], rel=1e-9)


def test_stroke_feedback_adds_stiffness(quarter):
    """f = -k_c * stroke is a parallel spring: the static stiffness ratio is (k + k_c) / k."""
    k_c = 5000.0
    f = R.static_figures(quarter, static_controller([[0.0, -k_c]]), ["body_acc", "susp_travel"], DT)
    assert f["static_stiffness_ratio"][0] == pytest.approx((18615.0 + k_c) / 18615.0, rel=1e-9)


def test_accelerometer_bias_through_a_static_gain(quarter):
    """f = K_a (a + b): at rest a = 0, so the steady force is K_a b and the stroke K_a b / k."""
    K_a = -400.0
    f = R.static_figures(quarter, static_controller([[K_a, 0.0]]), ["body_acc", "susp_travel"], DT)
    b = R.BIAS_MPS2
    assert f["accel_bias"]["force_n"][0] == pytest.approx(K_a * b, rel=1e-9)
    assert f["accel_bias"]["stroke_m"][0] == pytest.approx(K_a * b / 18615.0, rel=1e-9)


def test_passive_time_constant_matches_continuous_poles(quarter):
    """The sampled passive car's slowest time constant is -1 / max Re(lambda) of the continuous car."""
    from damperctl.models.statespace import first_order
    from damperctl.synthesis.discrete import discrete_closed_loop

    A, _ = first_order(quarter.model)
    tau = -1.0 / np.max(np.real(np.linalg.eigvals(A)))
    cl = discrete_closed_loop(quarter, static_controller(np.zeros((1, 2))), ["body_acc", "susp_travel"], [], DT)
    assert R.slowest_time_constant(cl) == pytest.approx(tau, rel=1e-6)


def test_box_points_are_seeded_and_inside():
    a, b = R.box_points(30, seed=7), R.box_points(30, seed=7)
    assert a == b and len(a) == 16 + 30
    for pt in a:
        for k, (lo, hi) in R.BOX.items():
            assert lo <= pt[k] <= hi


def test_scaled_params_scale_the_right_values(half):
    p = R.scaled_params(half.params, {"sprung_mass": 1.4, "tyre_stiffness": 0.8, "spring": 1.1, "damping": 0.7})
    v0, v = half.params.values, p.values
    assert v["m"] == pytest.approx(1.4 * v0["m"]) and v["I_p"] == pytest.approx(1.4 * v0["I_p"])
    assert v["k_t1"] == pytest.approx(0.8 * v0["k_t1"]) and v["k2"] == pytest.approx(1.1 * v0["k2"])
    assert v["c1"] == pytest.approx(0.7 * v0["c1"]) and v["m_t1"] == v0["m_t1"]


@functools.cache
def _design_robustness(name):
    """R.robustness of a shipped design (corners + 24 random points), computed once per session."""
    return R.robustness(run_design(root() / "designs" / f"{name}.yaml"), n_random=24, seed=1)


# designs whose comfort on the parameter box is known to miss its limit (DESIGN_NOTES.md): every other
# robustness limit is still asserted for them
COMFORT_NOT_MET = {"full_car_hinf", "full_car_hinf_act"}


@pytest.mark.parametrize("name", R.VEHICLE_DESIGNS)
def test_vehicle_design_meets_the_robustness_limits(name):
    """The shipped designs: static stiffness >= 0.9 x passive per corner, slowest closed-loop time
    constant <= 2 s, disk margin (all actuators at once) >= [0.5, 2] / 30 deg, no steady force or
    stroke from a 5 mg accelerometer bias, and stable with W_k <= 0.85 x passive over the
    parameter box (corners + 24 random points here; make run checks 200)."""
    r, rows = _design_robustness(name)
    L = R.LIMITS
    assert min(r["static_stiffness_ratio"]) >= L["static_stiffness_ratio_min"]
    assert r["slowest_time_constant_s"] <= L["slowest_time_constant_s_max"]
    g, p = r["disk_margin"]["gain"], r["disk_margin"]["phase_deg"]
    assert g[0] <= 0.5 and g[1] >= 2.0 and p >= 30.0
    assert max(abs(x) for x in r["accel_bias"]["force_n"]) <= 100.0
    assert max(abs(x) for x in r["accel_bias"]["stroke_m"]) <= 0.005
    sag, psag = r["payload"]["sag_m"], r["payload"]["passive_sag_m"]
    assert all(abs(s) <= 1.1 * abs(q) for s, q in zip(sag, psag))
    box = r["parameter_box"]
    assert box["all_stable"], [row for row in rows if not row["stable"]][:3]
    if name in COMFORT_NOT_MET:
        # known: the nominal W_k ratio itself is above the box limit (DESIGN_NOTES.md, full_car_hinf);
        # test_box_comfort_limit_not_met_yet keeps it visible and fails once it is met
        assert box["worst_wk_ratio"] > L["box_worst_wk_ratio_max"]
    else:
        assert box["worst_wk_ratio"] <= L["box_worst_wk_ratio_max"]


@pytest.mark.parametrize("name", sorted(COMFORT_NOT_MET))
@pytest.mark.xfail(
    strict=True,
    reason="full car: nominal heave W_k 0.94 x passive (tuned to travel <= passive, tyre load <= 1.1 x passive), box worst 0.98 against the limit 0.85 (the corner comfort bound at those limits is 0.785-0.803; DESIGN_NOTES.md, full_car_hinf)",
)
def test_box_comfort_limit_not_met_yet(name):
    """The box's worst W_k limit for the designs listed in COMFORT_NOT_MET: expected to fail (strict:
    an XPASS means the design now meets it, and COMFORT_NOT_MET must lose the entry)."""
    r, _ = _design_robustness(name)
    assert r["parameter_box"]["worst_wk_ratio"] <= R.LIMITS["box_worst_wk_ratio_max"]
