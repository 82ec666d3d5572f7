"""The realization the firmware runs (codegen/realize.py): same input-output map as the synthesized
controller, structured A, anti-windup dynamics stable, and what the generated header holds."""

import re
from pathlib import Path

import numpy as np
import pytest

from damperctl.codegen.gains import firmware_controller, firmware_variants
from damperctl.codegen.realize import freq_response, realize
from damperctl.synthesis.design import run_design

pytestmark = pytest.mark.slow  # every design synthesized and realized (not in make test-fast)

DESIGNS = [
    "quarter_hinf",
    "quarter_passenger_hinf",
    "half_hinf",
    "half_passenger_hinf",
    # designed for the realistic actuator (lag and Pade states in the synthesis)
    "quarter_hinf_act",
    "quarter_passenger_hinf_act",
    "half_hinf_act",
    "half_passenger_hinf_act",
    "full_car_hinf",
    "full_car_hinf_act",
    "building_lqg",
    "building_bracing_lqg",
]
F_HZ = np.logspace(-3, np.log10(499.0), 400)  # [Hz] up to just below Nyquist at 1 kHz


def _rel_err(G1, G0):
    return float(np.max(np.abs(G1 - G0)) / np.max(np.abs(G0)))


ROOT = Path(__file__).resolve().parents[2]


def _stored_float32(real):
    """(A, B, C, D) of the unsaturated map with the coefficients the firmware stores, rounded to
    float32: A from the packed entries (A - I in the delta groups, codegen/realize.py item 4, the 1
    added back exactly as the firmware's x + s does)."""
    f32 = [np.asarray(m, np.float32).astype(float) for m in real.original_form()]
    packed = real.packed_A().astype(np.float32).astype(float)
    A = np.zeros_like(real.A)
    r = k = 0
    for (rows, col0, ncol), dl in zip(real.groups, real.delta):
        A[r : r + rows, col0 : col0 + ncol] = packed[k : k + rows * ncol].reshape(rows, ncol)
        A[r : r + rows, r : r + rows] += np.eye(rows) if dl else 0.0
        r, k = r + rows, k + rows * ncol
    return A, f32[1], f32[2], f32[3]


@pytest.fixture(scope="module")
def designs():
    return {n: run_design(ROOT / "designs" / f"{n}.yaml") for n in DESIGNS}


@pytest.mark.parametrize("name", DESIGNS)
def test_realized_frequency_response_equals_synthesized(designs, name):
    """Every firmware variant: realized (A, first ny columns of B, C, D) against the synthesized
    (Ak, Bk, Ck, Dk), 1 mHz .. 499 Hz; the anti-windup loop's own dynamics F = A - L C stable; and
    the realization with its coefficients rounded to float32 (what the firmware stores) still
    within 1e-4 of the synthesized response (the float32 budget: a realization whose rounded
    coefficients cancel, e.g. F and L C stored apart, fails it)."""
    d = designs[name]
    for variant, kind in firmware_variants(d.name, d.clipped):
        Kd, _, _, _, real = firmware_controller(d, kind)
        if real is None:
            continue
        G0 = freq_response(Kd.A, Kd.B, Kd.C, Kd.D, d.dt, F_HZ)
        G1 = freq_response(*real.original_form(), d.dt, F_HZ)
        # float64 similarity transforms of the large H-infinity controllers (order 29-33, modal
        # condition up to 1e3) keep ~1e-6; the float32 firmware's own error is ~1e-5 (<= 1e-4 is
        # the target_cost acceptance). A wrong realization is off by O(1).
        assert _rel_err(G1, G0) < 1e-5, variant
        F = real.observer_form()[0]
        assert np.max(np.abs(np.linalg.eigvals(F))) < 1.0, f"{variant}: F = A - L C not stable"
        G32 = freq_response(*_stored_float32(real), d.dt, F_HZ)
        assert _rel_err(G32, G0) < 1e-4, variant
        # non-minimal states (Hankel singular values below HSV_ZERO across a clean gap: e.g. a washout
        # copy the synthesis carries twice) are dropped; nothing else is
        assert real.order <= real.order_synthesized == Kd.nstates


@pytest.mark.parametrize("name", DESIGNS)
def test_realized_structure(designs, name):
    """A is block-diagonal (modal, or block: modal with real Schur blocks of repeated eigenvalues) or
    quasi-upper-triangular (Schur) as its row groups say: every entry outside the stored ones is
    exactly zero, and the groups tile the states."""
    real = firmware_controller(designs[name])[4]
    n = real.order
    stored = np.zeros((n, n), bool)
    r = 0
    for rows, col0, ncol in real.groups:
        assert rows in (1, 2) and col0 >= r and col0 + ncol <= n
        stored[r : r + rows, col0 : col0 + ncol] = True
        r += rows
    assert r == n
    assert np.all(real.A[~stored] == 0.0)
    if real.form == "modal":
        assert all(nc == rows for rows, _, nc in real.groups)  # block-diagonal
        assert real.packed_A().size <= 2 * n
    if real.form == "block":  # every group's columns end where its (cluster) block ends
        assert real.packed_A().size <= 4 * n
    assert real.form in ("modal", "block", "schur")
    assert real.form != "schur" or real.notes, f"{name}: Schur form without a note saying why"


def _two_copies(rng, eps):
    """A 10-state controller holding two copies of one 4-state subsystem (a weighting filter per
    channel: the same poles twice), the second's poles moved by eps (relative), and two more modes."""
    a1 = np.array([[0.995, 0.02], [-0.02, 0.995]])
    a2 = np.array([[0.9, 0.1], [-0.1, 0.9]])
    sub = np.block([[a1, np.zeros((2, 2))], [0.1 * np.eye(2), a2]])
    A = np.zeros((10, 10))
    A[:4, :4] = sub
    A[4:8, 4:8] = sub * (1 + eps)
    A[8:, 8:] = np.diag([0.97, 0.5])
    T = rng.normal(size=(10, 10))
    return T @ A @ np.linalg.inv(T), rng.normal(size=(10, 2)), rng.normal(size=(2, 10)), rng.normal(size=(2, 2))


def test_repeated_eigenvalues_get_schur_blocks_not_a_dense_schur_form():
    """Poles that are the same twice (numerically: 1e-9 apart) have no eigenvectors rounding does
    not choose: each repeated pair becomes one real Schur block of its own (form "block"), the rest
    stays modal, so A holds about 2 entries per state instead of n (n + 1) / 2; the structure is
    the same whatever the rounding (another similarity transform, another tiny split), and the map
    is the controller's."""
    rng = np.random.default_rng(3)
    structures = set()
    for eps in (1e-9, -3e-10, 0.0):
        A, B, C, D = _two_copies(rng, eps)
        r = realize(A, B, C, D, anti_windup=False)
        assert r.form == "block" and not r.notes
        assert r.packed_A().size <= 2 * 10 + 8  # two 4x4 clusters, upper block-triangular
        assert r.cond < 1e2
        G0 = freq_response(A, B, C, D, 1e-3, F_HZ)
        assert _rel_err(freq_response(*r.original_form(), 1e-3, F_HZ), G0) < 1e-8
        structures.add(tuple(r.groups))
    assert len(structures) == 1


def test_separation_inside_every_cluster_band_falls_back_to_schur_with_a_note():
    """Eigenvalue pairs whose separations run from 1e-6 to 1e-4 (relative) in quarter-decade steps
    leave no cluster threshold with a factor CLUSTER_MARGIN of margin: the Schur form, and the
    header's note says why."""
    lam = []
    for k in range(9):
        base = 0.95 - 0.05 * k
        lam += [base, base + 1e-6 * 10 ** (k / 4)]
    rng = np.random.default_rng(5)
    n = len(lam)
    T = rng.normal(size=(n, n))
    A = T @ np.diag(lam) @ np.linalg.inv(T)
    # as many inputs and outputs as pairs: no mode of a close pair is (nearly) uncontrollable, so
    # the minimal part keeps every state
    B, C, D = rng.normal(size=(n, 9)), rng.normal(size=(9, n)), np.zeros((9, 9))
    r = realize(A, B, C, D, anti_windup=False)
    assert r.order == n
    assert r.form == "schur" and any("CLUSTER_GRID" in note for note in r.notes)
    G0 = freq_response(A, B, C, D, 1e-3, F_HZ)
    assert _rel_err(freq_response(*r.original_form(), 1e-3, F_HZ), G0) < 1e-6


def test_schur_fallback_and_unstable_controller():
    """A controller with a defective (Jordan) block has no well-conditioned eigenvector basis:
    real Schur form (here without anti-windup, whose L would move the poles apart), same map; the
    Schur form of an anti-windup design too (forced). An unstable controller gets a stabilizing L
    (F stable) and the same unsaturated map."""
    rng = np.random.default_rng(1)
    n = 6
    J = np.diag([0.9] * n) + np.diag([1.0] * (n - 1), 1)  # one Jordan block: cond(V) infinite
    T = rng.normal(size=(n, n))
    A = T @ J @ np.linalg.inv(T)
    B, C, D = rng.normal(size=(n, 2)), rng.normal(size=(1, n)), rng.normal(size=(1, 2))
    r = realize(A, B, C, D, anti_windup=False)
    G0 = freq_response(A, B, C, D, 1e-3, F_HZ)
    assert r.form == "schur"
    assert _rel_err(freq_response(*r.original_form(), 1e-3, F_HZ), G0) < 1e-6
    rs = realize(A, B, C, D, cond_max=0.0)
    assert rs.form == "schur" and rs.anti_windup
    assert _rel_err(freq_response(*rs.original_form(), 1e-3, F_HZ), G0) < 1e-6
    assert np.all(np.tril(rs.A, -2) == 0.0)
    # unstable: poles at 1.01 and 1.02
    Au = np.diag([1.01, 1.02, 0.5])
    Bu, Cu, Du = np.ones((3, 1)), np.array([[1.0, 2.0, 0.5]]), np.zeros((1, 1))
    ru = realize(Au, Bu, Cu, Du)
    assert np.max(np.abs(np.linalg.eigvals(ru.observer_form()[0]))) < 1.0
    assert (
        _rel_err(freq_response(*ru.original_form(), 1e-3, F_HZ[:300]), freq_response(Au, Bu, Cu, Du, 1e-3, F_HZ[:300]))
        < 1e-8
    )


def test_header_holds_the_realization(designs):
    """The generated quarter_hinf header stores exactly the realization's packed A, B = [Bk L], C
    (float32), its row groups and the anti-windup flag."""
    from damperctl.codegen.gains import gains_header

    d = designs["quarter_hinf"]
    text = gains_header(d, "0" * 64)
    real = firmware_controller(d)[4]

    def arr(name):
        body = re.search(rf"quarter_hinf_{name}\[\d+\] = \{{(.*?)\}};", text, re.S).group(1)
        return np.array([float(v.strip().rstrip("f")) for v in body.split(",")], dtype=np.float32)

    np.testing.assert_array_equal(arr("A"), real.packed_A().astype(np.float32))
    np.testing.assert_array_equal(arr("B"), real.B.ravel().astype(np.float32))
    np.testing.assert_array_equal(arr("C"), real.C.ravel().astype(np.float32))
    groups = re.search(r"quarter_hinf_groups\[(\d+)\] = \{\n    (.*)\n\};", text)
    assert int(groups.group(1)) == len(real.groups)
    assert re.search(rf"\n    {len(real.groups)}, quarter_hinf_groups, 1\n}};", text)
    assert f"realization: {real.form}" in text
