"""ISO 2631-1 W_k weighting: check values of ISO 8041 Annex B, and the time-domain filter."""
import numpy as np
import pytest

from damperctl.models.comfort import wk_magnitude, wk_rms


@pytest.mark.parametrize("f, expected", [(1.0, 0.4825), (6.31, 1.054), (100.0, 0.0887)])
def test_wk_check_values(f, expected):
    assert wk_magnitude([f])[0] == pytest.approx(expected, rel=2e-3)


@pytest.mark.parametrize("f", [0.5, 1.0, 4.0, 8.0, 12.5, 40.0])
def test_time_domain_filter_matches_magnitude(f):
    fs = 1000.0
    t = np.arange(0, 40.0, 1 / fs)
    a = np.sin(2 * np.pi * f * t)
    # RMS of a unit sine is 1/sqrt(2); the weighted one scales with |W_k(f)|
    assert wk_rms(a, fs, settle_s=10.0) == pytest.approx(wk_magnitude([f])[0] / np.sqrt(2), rel=0.01)
