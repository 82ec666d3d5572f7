"""Delta rows (codegen/realize.py item 4, firmware/core/fw_gains.h): the row groups whose modes lie
within DELTA_MAX of 1 store A - I, the others A; the header's A read back is the controller's A."""

from pathlib import Path

import numpy as np

from damperctl.codegen.generate import read_header
from damperctl.codegen.realize import DELTA_MAX, delta_groups, freq_response, realize

ROOT = Path(__file__).resolve().parents[2]
F_HZ = np.logspace(-3, np.log10(499.0), 200)  # [Hz]


def _controller(lams, seed=7):
    """A controller with the given eigenvalues (complex ones with their conjugates), in random
    coordinates, 2 inputs, 1 output."""
    blocks = []
    for lam in lams:
        if np.iscomplex(lam):
            blocks.append(np.array([[lam.real, lam.imag], [-lam.imag, lam.real]]))
        else:
            blocks.append(np.array([[float(np.real(lam))]]))
    n = sum(b.shape[0] for b in blocks)
    A = np.zeros((n, n))
    r = 0
    for b in blocks:
        A[r : r + b.shape[0], r : r + b.shape[0]] = b
        r += b.shape[0]
    rng = np.random.default_rng(seed)
    T = rng.normal(size=(n, n))
    return T @ A @ np.linalg.inv(T), rng.normal(size=(n, 2)), rng.normal(size=(1, n)), rng.normal(size=(1, 2))


def _group_eigs(real):
    out, r = [], 0
    for rows, _, _ in real.groups:
        out.append(np.linalg.eigvals(real.A[r : r + rows, r : r + rows]))
        r += rows
    return out


def test_slow_groups_and_only_they_store_a_minus_i():
    """Modes at 1 - 0.5 DELTA_MAX (real), 1 - 0.7 DELTA_MAX +- 0.5 DELTA_MAX j (complex, 0.86 DELTA_MAX
    from 1) are delta rows; modes at 1 - 1.5 DELTA_MAX, 0.9, 0.5 +- 0.3j are not; the packed A holds
    A - I exactly on the delta groups' diagonal (the 1 taken off before rounding), A elsewhere; the map
    is the controller's."""
    d = DELTA_MAX
    slow = [1 - 0.5 * d, complex(1 - 0.7 * d, 0.5 * d)]
    fast = [1 - 1.5 * d, 0.9, complex(0.5, 0.3)]
    A, B, C, D = _controller(slow + fast)
    real = realize(A, B, C, D, anti_windup=True)
    assert real.form in ("modal", "block")
    assert len(real.delta) == len(real.groups)
    assert real.delta == delta_groups(real.A, real.groups)
    for eig, dl in zip(_group_eigs(real), real.delta):
        assert dl == bool(np.min(np.abs(1 - eig)) < d)
    # the slow modes (one real, one pair) are in delta groups, the fast ones not
    slow_rows = sum(rows for (rows, _, _), dl in zip(real.groups, real.delta) if dl)
    assert slow_rows >= 3
    assert any(dl for dl in real.delta) and not all(real.delta)
    packed, r, k = real.packed_A(), 0, 0
    for (rows, col0, ncol), dl in zip(real.groups, real.delta):
        want = real.A[r : r + rows, col0 : col0 + ncol] - (np.eye(rows, ncol, r - col0) if dl else 0.0)
        np.testing.assert_array_equal(packed[k : k + rows * ncol], want.ravel())
        r, k = r + rows, k + rows * ncol
    G0 = freq_response(A, B, C, D, 1e-3, F_HZ)
    G1 = freq_response(*real.original_form(), 1e-3, F_HZ)
    assert np.max(np.abs(G1 - G0)) / np.max(np.abs(G0)) < 1e-8


def test_no_slow_mode_no_delta_rows():
    A, B, C, D = _controller([0.9, complex(0.5, 0.3), 1 - 2 * DELTA_MAX])
    real = realize(A, B, C, D, anti_windup=True)
    assert real.delta == [False] * len(real.groups)
    r, out = 0, []
    for rows, col0, ncol in real.groups:
        out.append(real.A[r : r + rows, col0 : col0 + ncol].ravel())
        r += rows
    np.testing.assert_array_equal(real.packed_A(), np.concatenate(out))


def test_header_read_back_has_the_identity_back():
    """quarter_skyhook's one 2x2 group has its pole 3.1e-4 from 1: the header stores A - I (entries
    near -3e-4) with delta 1, and read_header gives the controller's A (eigenvalues near 1) again."""
    text = (ROOT / "firmware" / "gen" / "quarter_skyhook_gains.h").read_text()
    assert "{2, 0, 2, 1}" in text
    h = read_header(text, "quarter_skyhook")
    lam = np.linalg.eigvals(h.A)
    assert np.all(np.abs(1 - lam) < DELTA_MAX) and np.all(np.abs(lam) < 1)
    stored = np.array(text.split("quarter_skyhook_A[4] = {")[1].split("}")[0].replace("f", "").split(","), float)
    np.testing.assert_allclose(stored[[0, 3]], np.diag(h.A) - 1.0, rtol=0, atol=1e-12)
