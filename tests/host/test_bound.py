"""damperctl bound (synthesis/bound.py): the preview LQ machinery on a case with a known answer,
and the bound's own evaluation against the project's linear metrics."""

import numpy as np
import pytest

from damperctl.config.params import load_params
from damperctl.models import build_model
from damperctl.synthesis import bound as B
from damperctl.synthesis.analysis import linear_metrics


def _cost(ctrl, q, r, a):
    """E[q x^2 + r u^2] of x_dot = u + w, w white of unit intensity, from the frequency response."""
    w = np.geomspace(1e-4 * a, 1e4 * a, 20000)
    jw = 1j * w
    xi, u = B.response(np.zeros((1, 1)), np.ones((1, 1)), np.ones((1, 1)), ctrl, jw, np.ones_like(jw))
    integrand = q * np.abs(xi[:, 0]) ** 2 + r * np.abs(u[:, 0]) ** 2
    return 2 * np.trapezoid(integrand, w) / (2 * np.pi)  # two-sided


@pytest.mark.parametrize("T", [0.0, 0.05, 0.1, 0.3])
def test_preview_of_an_integrator_halves_the_cost_as_theory_says(T):
    """x_dot = u + w, cost q x^2 + r u^2: without preview J0 = sqrt(q r) (the Riccati solution);
    with w known T ahead J(T) = J0 (1 + exp(-2 a T)) / 2, a = sqrt(q / r) (the non-causal optimum,
    infinite preview, is J0 / 2)."""
    q, r = 1.0, 1e-2
    a = np.sqrt(q / r)
    ctrl = B.lq_gains(np.zeros((1, 1)), np.ones((1, 1)), np.ones((1, 1)), q * np.eye(1), r * np.eye(1), T)
    assert ctrl.P[0, 0] == pytest.approx(np.sqrt(q * r), rel=1e-9)
    J = _cost(ctrl, q, r, a)
    assert J / np.sqrt(q * r) == pytest.approx((1 + np.exp(-2 * a * T)) / 2, rel=2e-3)


def test_passive_figures_are_the_linear_metrics(root):
    """The bound's augmented model (road state, W_k states), left open, gives the passive car's
    figures of synthesis/analysis.py (another formulation of the same loop)."""
    plant = build_model(load_params(root / "params" / "quarter_car.yaml"))
    iso, _ = B.passive_figures(plant, 20.0, "C")
    lm = linear_metrics(plant, None, [], "C", 20.0)
    assert iso["wk"] == pytest.approx(lm["body_acc_wk_rms"], rel=1e-6)
    assert iso["travel"] == pytest.approx(lm["susp_travel_rms"], rel=1e-6)
    assert iso["tyre"] == pytest.approx(lm["tyre_load_rms_ratio"], rel=1e-6)


def test_car_lq_cost_is_the_riccati_trace_and_preview_lowers_it(root):
    """On the quarter car's augmented model: the stationary LQ cost from the frequency response
    equals tr(G' P G) (Riccati), and with 0.1 s of preview the cost is lower; the static stiffness
    of the passive car is 1 and that of the LQ loop positive (a body load compresses it)."""
    plant = build_model(load_params(root / "params" / "quarter_car.yaml"))
    car = B.build_car(plant, 2 * np.pi * 0.02)
    Cz = B._z_rows(car, 130.0, 1e-7)
    R = B.RHO * np.eye(1)

    def cost(ctrl):
        w = np.geomspace(1e-3, 3e5, 60000)
        xi, u = B.response(car.A, car.B, car.G, ctrl, 1j * w, np.ones(w.size, complex))
        z = xi @ Cz.T
        integrand = np.sum(np.abs(z) ** 2, axis=1) + B.RHO * np.abs(u[:, 0]) ** 2
        return 2 * np.trapezoid(integrand, w) / (2 * np.pi)

    c0 = B.lq_gains(car.A, car.B, car.G, Cz.T @ Cz, R)
    J0 = cost(c0)
    assert J0 == pytest.approx(float(car.G[:, 0] @ c0.P @ car.G[:, 0]), rel=1e-3)
    assert cost(B.lq_gains(car.A, car.B, car.G, Cz.T @ Cz, R, 0.1)) < 0.9 * J0
    zero = B.Controller(np.zeros((1, car.A.shape[0])), np.zeros((car.A.shape[0],) * 2))
    assert B.static_stiffness_ratio(car, zero) == pytest.approx(1.0, rel=1e-9)
    assert B.static_stiffness_ratio(car, c0) > 0


def test_summary_shows_the_way_from_passive_to_the_bound(tmp_path):
    """reports/summary.py: a case halfway between passive and the bound's W_k is at 50 %; a
    previewing case is measured against the bound of its preview time; a long-wave road, another
    speed or a preview time without a bound give no figure."""
    import json

    from damperctl.reports.summary import bound_pct

    (tmp_path / "bounds").mkdir()
    (tmp_path / "bounds" / "quarter_car.json").write_text(
        json.dumps(
            {
                "road": "ISO C",
                "speed_kmh": 72.0,
                "no_preview": {"wk_ratio": 0.6},
                "preview": [{"t_s": 0.1, "wk_ratio": 0.4}],
            }
        )
    )
    road = {"type": "iso", "class": "C", "speed_kmh": 72.0, "n_min": 0.01}
    assert bound_pct(tmp_path, "quarter_car", road, {}, 0.8, 1.0) == pytest.approx(50.0)
    assert bound_pct(tmp_path, "quarter_car", road, {"preview_s": 0.1}, 0.7, 1.0) == pytest.approx(50.0)
    assert bound_pct(tmp_path, "quarter_car", road, {"preview_s": 0.2}, 0.7, 1.0) is None
    assert bound_pct(tmp_path, "quarter_car", {**road, "n_min": 0.001}, {}, 0.8, 1.0) is None
    assert bound_pct(tmp_path, "quarter_car", {**road, "speed_kmh": 36.0}, {}, 0.8, 1.0) is None
    assert bound_pct(tmp_path, "half_car", road, {}, 0.8, 1.0) is None
