"""Road preview synthesis (synthesis/preview.py) on the quarter car with quarter_hinf's feedback:
more preview never hurts and helps less and less (the road's influence on the body decays over
the loop's time constants), noise on the previewed heights costs comfort and shrinks the taps, a
zero-length preview (one tap on the road under the wheel) is worth less than 0.1 s and never
worse than the feedback alone."""

from pathlib import Path

import numpy as np
import pytest

from damperctl.synthesis.design import run_design
from damperctl.synthesis.preview import synthesize


ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def design():
    return run_design(ROOT / "designs" / "quarter_preview.yaml")


def _run(d, **kw):
    spec = {**d.preview.spec, **kw}
    return synthesize(d.plant, d.Kd, d.measurements, d.dt, spec)


def test_more_preview_helps_less_and_less(design):
    r = {T: _run(design, time_s=T, noise_m=0.0).figures["wk_ratio"] for T in (0.0, 0.02, 0.05, 0.1)}
    fb = design.preview.figures["feedback_wk_ratio"]
    assert r[0.0] <= fb + 1e-9  # one tap can always be zero
    assert r[0.02] < r[0.0] and r[0.05] < r[0.02] and r[0.1] < r[0.05]
    assert (r[0.05] - r[0.1]) / 0.05 < (r[0.0] - r[0.05]) / 0.05  # diminishing returns per second


def test_noise_costs_comfort_and_shrinks_the_taps(design):
    exact = _run(design, noise_m=0.0)
    noisy = _run(design, noise_m=0.01)
    assert noisy.figures["wk_ratio_with_noise"] > exact.figures["wk_ratio_with_noise"]
    assert np.linalg.norm(noisy.taps) < np.linalg.norm(exact.taps)
    # the noise term's effect on the shipped design (3 mm) is small but positive
    f = design.preview.figures
    assert f["wk_ratio"] < f["wk_ratio_with_noise"] < f["wk_ratio"] + 0.02
