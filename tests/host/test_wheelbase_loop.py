"""half_preview's wheelbase loop off the nominal car (synthesis/wheelbase_loop.py): plant, feedback,
road estimator, buffer of estimates and taps as one sampled linear loop.

What it checks: the linear loop is stable (spectral radius < 1) on every corner of the parameter
box of the robustness figures (sprung mass incl. payload 0.9-1.4, tyre 0.8-1.2, spring 0.9-1.1,
damper 0.7-1.3: synthesis/robustness.BOX), with the design's taps and with the taps 10 times
larger (a gain margin of the estimate -> feedforward -> car -> estimate loop; measured 2026-12-22:
stable at x100, unstable at x300 on some corner). And that the loop is assembled with that path:
on the nominal car the estimator cancels the force it knows, so the radius does not depend on the
taps at all and equals the larger of the feedback loop's and the estimator's; at x300 a corner is
unstable. What it does not check: saturation, the feedforward's fade, float32, actuator dynamics,
other speeds (module doc of synthesis/wheelbase_loop.py)."""

import copy

import numpy as np
import pytest

from damperctl.config.root import root
from damperctl.models import build_model
from damperctl.synthesis import wheelbase_loop as wl
from damperctl.synthesis.design import run_design
from damperctl.synthesis.discrete import discrete_closed_loop
from damperctl.synthesis.discrete import spectral_radius as cl_radius
from damperctl.synthesis.robustness import box_points, scaled_params

pytestmark = pytest.mark.slow  # a synthesis of the 33-state half-car design (~20 s) and 50 loops of 216 states


@pytest.fixture(scope="module")
def design():
    d = run_design(root() / "designs" / "half_preview.yaml")
    assert d.preview is not None and d.preview.delay > 0 and d.preview.estimator is not None
    cars = [(pt, build_model(scaled_params(d.plant.params, pt, d.plant.parameters))) for pt in box_points(0)]
    return d, cars


def rho(d, car, scale=1.0):
    p = copy.copy(d.preview)
    p.taps = np.asarray(d.preview.taps) * scale
    return wl.spectral_radius(wl.loop_matrix(car, d.Kd, d.measurements, d.dt, p))


def test_nominal_loop_is_the_feedback_and_the_estimator(design):
    d, _ = design
    fb = cl_radius(discrete_closed_loop(d.plant, d.Kd, d.measurements, [], d.dt))
    est = wl.spectral_radius(d.preview.estimator.A)
    r = [rho(d, d.plant, k) for k in (0.0, 1.0, 300.0)]
    assert max(r) - min(r) < 1e-9  # the taps do not enter the nominal loop's eigenvalues
    assert r[1] == pytest.approx(max(fb, est), abs=1e-9)
    assert r[1] < 1.0


def test_wheelbase_loop_stable_on_every_box_corner(design):
    d, cars = design
    assert len(cars) == 16
    worst = {}
    for k in (1.0, 10.0):
        rs = [rho(d, car, k) for _, car in cars]
        worst[k] = max(rs)
        bad = [pt for (pt, _), r in zip(cars, rs) if not r < 1.0]
        assert not bad, f"taps x{k:g}: unstable at {bad}"
    # the corners' radius with the design's taps: the slow estimator mode, not the leak loop
    assert worst[1.0] < 1.0 - 1e-5


def test_the_check_sees_the_leak_loop(design):
    d, cars = design
    assert max(rho(d, car, 300.0) for _, car in cars) > 1.0  # taps x300: unstable off nominal
