"""The realization the firmware runs (issue 14) with anti-windup (issue 9, item 2).

From the synthesized discrete controller (Ak, Bk, Ck, Dk), x+ = Ak x + Bk y, u = Ck x + Dk y:

1. Anti-windup, observer form fed with the applied (saturated) output u_a:
       x+ = F x + G y + L u_a,   F = Ak - L Ck,  G = Bk - L Dk,   v = Ck x + Dk y,  u_a = sat(v),
   run in the firmware as the same equation written with the windup error u_a - v:
       x+ = Ak x + Bk y + L (u_a - v)
   (B = [Bk L], w = [y; u_a - v]). Unsaturated, u_a - v is exactly 0 in float32 too, so the
   firmware runs the controller (Ak, Bk, Ck, Dk) itself: the coefficients rounded to float32 are
   those of Ak, not of F = Ak - L Ck and L Ck separately (whose sum cancels: the rounding of L and
   Ck moved half_hinf's output by 1e-3, DESIGN_NOTES.md "Realization"). L is a steady-state
   Kalman predictor gain for (Ak, Ck) from the DARE with Q = I, R = I in the balanced coordinates
   of the controller (of (F0, ., Ck) with a first DARE F0 in the given coordinates when Ak is not
   stable): F is stable for any detectable (Ak, Ck), also for an unstable Ak.
2. Order: the minimal part of the controller first, decided on its Hankel singular values (HSVs,
   of (Ak, Bk, Ck); of the stable loop Ak - L0 Ck when Ak is unstable), computed from Cholesky
   factors of the Gramians (SLICOT SB03OD, Hammarling's method: a structurally zero HSV comes out
   at ~1e-16 of the largest, where eigen-decomposed Gramians gave 1e-17..4e-9 depending on the
   BLAS kernels and thread count, and the order flipped). States are dropped only across a clean
   gap: every HSV either above HSV_KEEP or below HSV_ZERO x the largest (3 decades apart, the
   noise floor 4 decades below HSV_ZERO). An HSV inside the band is a decision rounding could
   take either way: then only the states below HSV_ZERO are dropped (keeping a weak state costs
   multiply-adds, never accuracy; keeping one at the noise floor made a realization unstable) and
   ``Realization.notes`` says so. A stable controller whose realization comes out unstable is refused. L is then computed for the minimal controller in
   its balanced coordinates (no second rank decision), and the realization balanced on
   (Ak, [Bk L], Ck) without truncation.
3. Block-diagonal real modal form of Ak in those coordinates (2x2 rotation-scaling blocks for
   complex pairs, 1x1 for real eigenvalues) when the real eigenvector matrix has condition number
   <= COND_MAX, else real Schur form (orthogonal, quasi-upper-triangular). Real 1x1 blocks are
   stored in pairs (one 2-row group) so the firmware loads each input once for two rows. Repeated
   eigenvalues (a weighting filter per channel gives the same poles twice; rounding splits them by
   ~1e-8) have no eigenvectors that rounding does not choose: eigenvalues closer than a cluster
   threshold form one cluster, realized as the real Schur form of its invariant subspace (an
   ordered Schur decomposition with the cluster first), a block of its own among the modal ones
   (form "block"). Whether two eigenvalues are one cluster, and whether a pair is real or
   complex, is a structural decision: a threshold qualifies (CLUSTER_GRID, 1e-6 .. 1e-4 relative)
   when no separation lies within a factor CLUSTER_MARGIN of it; the finest qualifying clustering
   whose basis has cond <= COND_MAX is taken; with none, the whole controller gets the Schur form
   and a note. A condition number within 10x of COND_MAX is noted.

4. Delta rows (``delta_groups``, the one rule): a row group whose own diagonal block (its rows'
   square of the block-diagonal or quasi-triangular A: the eigenvalues of its modes) has an
   eigenvalue within DELTA_MAX of 1 stores A - I and its rows run x+ = x + ((A - I) x + B w).
   Why: a diagonal entry a ~ 1 rounded to float32 is off by up to 6e-8, which moves the mode's
   distance from 1 (its time constant, its gain at low frequency) by 6e-8 / |1 - lambda|, and each
   step rounds a x to the precision of x rather than of the change; A - I keeps 1 - lambda to
   float32 precision and rounds only the increment. The full car (slow blocks at 6e-4 .. 3e-3)
   went from 1.65e-4 to 2.0e-5 relative error in a float32 emulation (DESIGN_NOTES.md, "Delta
   rows"), the same as with every row in delta form; fast rows keep A (x + s cancels for them).

The result is what firmware/core/fw_gains.h describes: A by row groups, B = [Bk L], C, D.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.linalg as sla

from ..config.errors import DamperctlError

COND_MAX = 1.0e3  # modal form only when cond(V) <= this (DESIGN_NOTES.md, "Realization")
HSV_ZERO = 1.0e-12  # Hankel singular values below this x the largest: non-minimal states
HSV_KEEP = 1.0e-9  # above this x the largest: states kept; in between: no clean gap, keep all
# cluster thresholds (relative eigenvalue separation) tried in order (_clusterings), 1e-6 .. 1e-4 in
# 1/20 decade steps; a threshold needs no separation within CLUSTER_MARGIN of it either way
CLUSTER_GRID = tuple(1.0e-6 * 10 ** (k / 20) for k in range(41))
CLUSTER_MARGIN = 2.0
# a row group stores A - I when an eigenvalue of its diagonal block is within this of 1 (item 4):
# below it a float32 diagonal entry holds 1 - lambda to worse than 6e-8 / 3e-3 = 2e-5 relative
DELTA_MAX = 3.0e-3


@dataclass
class Realization:
    form: str  # "modal", "schur" or "static" (no state)
    A: np.ndarray  # realized Ak (dense, nx x nx), block-diagonal or quasi-upper-triangular
    B: np.ndarray  # nx x nw: [Bk L] with anti-windup (w = [y; u_a - v]), else Bk
    C: np.ndarray
    D: np.ndarray
    groups: list  # [(rows, col0, ncol)] row groups of A (fw_row_group_t)
    anti_windup: bool
    order_synthesized: int
    cond: float  # condition number of the modal eigenvector matrix (balanced coordinates)
    hsv: np.ndarray = field(default_factory=lambda: np.zeros(0))  # of the synthesized controller
    L: np.ndarray | None = None  # in the realized coordinates (= the last nu columns of B)
    L_synth: np.ndarray | None = None  # the same gain in the synthesized controller's coordinates
    notes: list = field(default_factory=list)  # structural decisions taken without their margin
    delta: list = field(default_factory=list)  # per row group: True stores A - I (item 4, delta_groups)

    @property
    def order(self) -> int:
        return self.A.shape[0]

    def packed_A(self) -> np.ndarray:
        """A's stored entries, group after group, row-major inside a group (fw_gains.h): A - I in
        the rows of a delta group (``delta``; the 1 taken off in float64, before any rounding)."""
        out, r = [], 0
        delta = self.delta or [False] * len(self.groups)
        for (rows, col0, ncol), d in zip(self.groups, delta):
            blk = self.A[r : r + rows, col0 : col0 + ncol].copy()
            if d:
                for i in range(rows):
                    blk[i, r + i - col0] -= 1.0
            out.append(blk.ravel())
            r += rows
        return np.concatenate(out) if out else np.zeros(0)

    def original_form(self):
        """(A, B, C, D) of the realized controller without anti-windup (the unsaturated map)."""
        ny = self.D.shape[1]
        return self.A, self.B[:, :ny], self.C, self.D

    def observer_form(self):
        """(F, [G L], C, D): the anti-windup loop fed with the applied output, F = A - L C,
        G = B - L D (realized coordinates); F is stable."""
        ny = self.D.shape[1]
        if not self.anti_windup:
            return self.A, self.B, self.C, self.D
        L = self.B[:, ny:]
        return self.A - L @ self.C, np.hstack([self.B[:, :ny] - L @ self.D, L]), self.C, self.D


def _is_stable(A) -> bool:
    return A.shape[0] == 0 or np.max(np.abs(np.linalg.eigvals(A))) < 1.0 - 1e-12


def _chol_gramians(A, B, C):
    """(Rc, Ro) with Wc = Rc Rc^T, Wo = Ro Ro^T the Gramians of a stable discrete (A, B, C), from
    SLICOT SB03OD (Hammarling): the factors directly, so a zero Hankel singular value stays at
    the rounding level instead of its square root."""
    import slycot

    n = A.shape[0]
    # more inputs (outputs) than states: the Gramians depend on B B' (C' C) only, so pass the
    # n x n triangular factor of B' (C) instead (SB03OD's wrapper sizes B by n)
    if B.shape[1] > n:
        B = np.linalg.qr(B.T, mode="r").T
    if C.shape[0] > n:
        C = np.linalg.qr(C, mode="r")
    m, p = B.shape[1], C.shape[0]
    Bt = np.zeros((n, max(n, m)))
    Bt[:, :m] = B
    Uc, sc, _ = slycot.sb03od(n, m, A.copy(), np.zeros((n, n)), Bt, "D", trans="T")  # A X A' - X = -B B'
    Cp = np.zeros((max(n, p), n))
    Cp[:p] = C
    Uo, so, _ = slycot.sb03od(n, p, A.copy(), np.zeros((n, n)), Cp, "D", trans="N")  # A' X A - X = -C' C
    return np.triu(Uc[:n, :n]) / sc, np.triu(Uo[:n, :n]).T / so


@dataclass
class OrderDecision:
    order: int  # states kept
    hsv: np.ndarray  # Hankel singular values, largest first
    clean: bool  # the cut lies in a clean gap (or nothing to cut)
    note: str = ""


def numerical_order(hsv) -> OrderDecision:
    """How many states carry the input-output map: those with an HSV above HSV_KEEP x the largest,
    when every other one is below HSV_ZERO x the largest (a clean gap of 3 decades); otherwise
    all but those below HSV_ZERO, with a note naming the HSV inside the band."""
    s = np.asarray(hsv, dtype=float)
    if s.size == 0 or not s[0] > 0:
        return OrderDecision(0, s, True)
    rel = s / s[0]
    band = np.flatnonzero((rel >= HSV_ZERO) & (rel <= HSV_KEEP))
    if band.size:
        # the band's states stay; those below HSV_ZERO go even so: balancing a state at the noise
        # floor (~1e-16) scales it by 1e8 and made the realized controller unstable (full car, W_u 7 Hz)
        i, kept = int(band[0]), int(np.count_nonzero(rel >= HSV_ZERO))
        return OrderDecision(
            kept,
            s,
            False,
            f"no clean gap in the Hankel singular values (hsv[{i}] = {rel[i]:.2e} x the largest, "
            f"inside [{HSV_ZERO:.0e}, {HSV_KEEP:.0e}]): {kept} of {s.size} states kept",
        )
    return OrderDecision(int(np.count_nonzero(rel > HSV_KEEP)), s, True)


def balance(A, B, C, truncate=True):
    """Square-root balancing of a stable discrete (A, B, C): (T, Ti, decision), x = T z, z = Ti x.
    With ``truncate``, the states of numerically zero Hankel singular values are left out (T is
    n x r, r = decision.order, see ``numerical_order``)."""
    Rc, Ro = _chol_gramians(A, B, C)
    U, s, Vt = np.linalg.svd(Ro.T @ Rc)
    dec = numerical_order(s) if truncate else OrderDecision(int(np.count_nonzero(s > 0)), s, True)
    r = dec.order
    U, s, Vt = U[:, :r], s[:r], Vt[:r]
    S = np.diag(s**-0.5)
    return Rc @ Vt.T @ S, S @ U.T @ Ro.T, dec


def _dare_gain(A, C, Q, R):
    P = sla.solve_discrete_are(A.T, C.T, Q, R)
    return A @ P @ C.T @ np.linalg.inv(C @ P @ C.T + R)


def anti_windup_gain(A, C):
    """L such that A - L C is stable: the Kalman predictor gain (DARE, Q = I, R = I) of (A, C), in
    the coordinates given (``realize`` passes the balanced ones of the minimal controller)."""
    return _dare_gain(A, C, np.eye(A.shape[0]), np.eye(C.shape[0]))


def _clusterings(w, scale):
    """Every way to cluster the eigenvalues with margin, smallest threshold first: a list of
    (clusters: index lists closed under conjugation, threshold). A threshold t of CLUSTER_GRID
    qualifies when no separation lies within a factor CLUSTER_MARGIN of it either way:
    eigenvalues closer than t are one cluster (transitively; a conjugate pair that close to the
    real axis too), all others are apart by > CLUSTER_MARGIN t, so no rounding of the eigenvalues
    (~1e-8, CLUSTER_GRID starts 100x above) moves a separation across it."""
    near = np.abs(w[:, None] - w[None, :]) / scale
    np.fill_diagonal(near, np.inf)
    out, seen = [], set()
    for t in CLUSTER_GRID:
        if np.any((near >= t / CLUSTER_MARGIN) & (near < t * CLUSTER_MARGIN)):
            continue
        c = _clusters_at(w, near, t)
        key = tuple(tuple(sorted(g)) for g in sorted(c))
        if key not in seen:
            seen.add(key)
            out.append((c, t))
    return out


def _clusters_at(w, near, sep):
    n = len(w)
    parent = list(range(n))

    def find(i):
        while parent[i] != i:
            i = parent[i]
        return i

    for i in range(n):
        for j in range(i + 1, n):
            if near[i, j] < sep:
                parent[find(j)] = find(i)
    conj = [int(np.argmin(np.abs(w - np.conj(w[i])))) for i in range(n)]
    for i in range(n):  # the cluster of an eigenvalue and that of its conjugate: one real block
        parent[find(conj[i])] = find(i)
    groups: dict[int, list[int]] = {}
    for i in range(n):
        groups.setdefault(find(i), []).append(i)
    return list(groups.values())


def _real_modal(F, cond_max=COND_MAX):
    """(V, blocks, cond): F V = V Blk with Blk block-diagonal, blocks [(size, block matrix, kind)]
    in a fixed order: complex pairs (by increasing frequency), real eigenvalues (decreasing), then
    the clusters of (numerically) repeated eigenvalues (kind "cluster": the real Schur form of
    their invariant subspace, quasi-upper-triangular; whose eigenvectors rounding decides), then an
    odd real eigenvalue's 1x1 block when there are clusters."""
    w, X = np.linalg.eig(F)
    scale = max(1.0, float(np.max(np.abs(w))))
    best = (None, None, np.inf)
    for clusters, sep in _clusterings(w, scale):  # the finest clustering whose basis is conditioned
        V, blocks, cond = _modal_basis(F, w, X, scale, clusters, sep)
        if V is not None and cond <= cond_max:
            return V, blocks, cond
        if V is not None and cond < best[2]:
            best = (V, blocks, cond)
    return best


def _modal_basis(F, w, X, scale, clusters, sep):
    single = {c[0] for c in clusters if len(c) == 1} | {
        i
        for c in clusters
        if len(c) == 2 and np.conj(w[c[0]]) == w[c[1]] and 2 * abs(w[c[0]].imag) >= sep * scale
        for i in c
    }  # a conjugate pair: its own cluster; one this close to the real axis is a cluster of two
    cplx = [i for i in single if w[i].imag > 0]
    real = [i for i in single if w[i].imag == 0]
    if sum(1 for i in single if w[i].imag < 0) != len(cplx):
        return None, None, np.inf
    cplx.sort(key=lambda i: (abs(np.angle(w[i])), w[i].real))
    real.sort(key=lambda i: -w[i].real)
    multi = [c for c in clusters if not set(c) <= single]
    multi.sort(key=lambda c: (float(np.min(np.abs(np.angle(w[c])))), -float(np.max(w[c].real))))
    cols, blocks = [], []
    for i in cplx:
        v = X[:, i]
        # phase making Re v and Im v orthogonal: the best-conditioned real basis of the pair
        a, b = v.real, v.imag
        th = 0.5 * np.arctan2(2 * a @ b, a @ a - b @ b)
        v = v * np.exp(-1j * th)
        vr, vi = v.real, v.imag
        sc = np.sqrt(vr @ vr + vi @ vi) / np.sqrt(2.0)
        cols += [vr / sc, vi / sc]
        lam = w[i]
        # F (vr + i vi) = (a + i b)(vr + i vi)  ->  F [vr vi] = [vr vi] [[a, b], [-b, a]]
        blocks.append((2, np.array([[lam.real, lam.imag], [-lam.imag, lam.real]]), "modal"))
    # an odd real mode goes after the clusters: the firmware's fast path then runs the modal
    # pairs, the clusters' row pairs and a single last 1x1 block (firmware/core/ss_controller.c)
    odd = real[-1:] if multi and len(real) % 2 else []
    for i in real[: len(real) - len(odd)]:
        v = X[:, i].real
        cols.append(v / np.linalg.norm(v))
        blocks.append((1, np.array([[w[i].real]]), "modal"))
    for c in multi:
        # the cluster's invariant subspace: an ordered real Schur form with the cluster first
        # (selected by distance, which the margin of _clusters' threshold makes unambiguous)
        centre = w[c]

        def pick(re, im, centre=centre):
            return bool(np.min(np.abs(centre - complex(re, im))) < np.sqrt(10.0) * sep * scale)

        T, Z, sdim = sla.schur(F, output="real", sort=pick)
        if sdim != len(c):
            return None, None, np.inf
        k = len(c)
        cols += list(Z[:, :k].T)
        blocks.append((k, np.triu(T[:k, :k], -1), "cluster"))
    for i in odd:
        v = X[:, i].real
        cols.append(v / np.linalg.norm(v))
        blocks.append((1, np.array([[w[i].real]]), "modal"))
    V = np.column_stack(cols)
    return V, blocks, np.linalg.cond(V)


def _block_rows(T):
    """Row sizes (1 or 2) of a quasi-upper-triangular block: 2 for its 2x2 diagonal blocks."""
    sizes, i, n = [], 0, T.shape[0]
    while i < n:
        b = 2 if i + 1 < n and T[i + 1, i] != 0.0 else 1
        sizes.append(b)
        i += b
    return sizes


def _pair_rows(sizes):
    """Row groups of 1 or 2 rows: 2x2 blocks as they are, consecutive 1x1 blocks in pairs."""
    out, i = [], 0
    while i < len(sizes):
        if sizes[i] == 1 and i + 1 < len(sizes) and sizes[i + 1] == 1:
            out.append((2, 2))  # (rows, blocks merged)
            i += 2
        else:
            out.append((sizes[i], 1))
            i += 1
    return out


def realize(Ak, Bk, Ck, Dk, anti_windup=True, cond_max=COND_MAX) -> Realization:
    Ak, Bk, Ck, Dk = (np.atleast_2d(np.asarray(m, dtype=float)) for m in (Ak, Bk, Ck, Dk))
    n, nu = Ak.shape[0] if Ak.size else 0, Dk.shape[0]
    if n == 0:
        return Realization(
            "static",
            np.zeros((0, 0)),
            np.zeros((0, Dk.shape[1] + (nu if anti_windup else 0))),
            np.zeros((nu, 0)),
            Dk,
            [],
            anti_windup,
            0,
            1.0,
        )
    notes = []
    ny = Dk.shape[1]
    # 1. the minimal controller (Ar, Br, Cr), in its balanced coordinates: the order decision
    L0 = None
    if _is_stable(Ak):
        Fg, Hg = Ak, Bk
    elif anti_windup:  # no Gramians of Ak: those of the stable loop Ak - L0 Ck (observability kept)
        L0 = _dare_gain(Ak, Ck, np.eye(n), np.eye(nu))
        Fg, Hg = Ak - L0 @ Ck, np.hstack([Bk - L0 @ Dk, L0])
    else:
        Fg = None
    hsv = np.zeros(0)
    if Fg is not None:
        T, Ti, dec = balance(Fg, Hg, Ck)
        hsv = dec.hsv
        if dec.note:
            notes.append(dec.note)
        Ar, Br, Cr = Ti @ Ak @ T, Ti @ Bk, Ck @ T
    else:  # no anti-windup and an unstable controller: no Gramians; modal/Schur of Ak as it is
        T, Ar, Br, Cr = np.eye(n), Ak, Bk, Ck
    if Ar.shape[0] == 0:
        return Realization(
            "static",
            np.zeros((0, 0)),
            np.zeros((0, ny + (nu if anti_windup else 0))),
            np.zeros((nu, 0)),
            Dk.copy(),
            [],
            anti_windup,
            n,
            1.0,
            hsv,
            np.zeros((0, nu)) if anti_windup else None,
            np.zeros((n, nu)) if anti_windup else None,
            notes,
        )
    # 2. anti-windup gain of the minimal controller; realized in the balanced coordinates of
    # (Ar, [Br L], Cr) (of its stable loop when Ar is unstable), no second truncation
    L = anti_windup_gain(Ar, Cr) if anti_windup else None
    H = np.hstack([Br, L]) if anti_windup else Br
    if _is_stable(Ar):
        T2, Ti2, _ = balance(Ar, H, Cr, truncate=False)
    elif anti_windup:
        T2, Ti2, _ = balance(Ar - L @ Cr, np.hstack([Br - L @ Dk, L]), Cr, truncate=False)
    else:
        T2 = Ti2 = np.eye(Ar.shape[0])
    if T2.shape[1] < Ar.shape[0]:  # a Gramian of exact rank deficiency after the cut: keep the coordinates
        T2 = Ti2 = np.eye(Ar.shape[0])
    F, H, C = Ti2 @ Ar @ T2, Ti2 @ H, Cr @ T2
    L_synth = (T @ T2 @ Ti2 @ L) if anti_windup else None  # in the synthesized coordinates (x = T z)
    V, blocks, cond = _real_modal(F, cond_max)
    if V is None:
        notes.append(
            "no eigenvalue clustering with margin (CLUSTER_GRID, CLUSTER_MARGIN) gives a modal basis: real Schur form"
        )
    elif cond_max / 10 < cond <= cond_max:
        notes.append(f"modal eigenvector condition number {cond:.3g} within 10x of COND_MAX ({cond_max:.0e})")
    if V is not None and cond <= cond_max:
        Vi = np.linalg.inv(V)
        Fz = sla.block_diag(*[b for _, b, _ in blocks])
        Hz, Cz = Vi @ H, C @ V
        groups, r, i = [], 0, 0
        while i < len(blocks):  # consecutive modal blocks: 1x1 ones in pairs; a cluster: its row pairs
            j = i
            while j < len(blocks) and blocks[j][2] == "modal":
                j += 1
            if j > i:
                for rows, merged in _pair_rows([sz for sz, _, _ in blocks[i:j]]):
                    groups.append((rows, r, rows))
                    r += rows
                i = j
                continue
            sz, Tc, _ = blocks[i]  # its rows read its columns from their own on
            end = r + sz
            for rows, merged in _pair_rows(_block_rows(Tc)):
                groups.append((rows, r, end - r))
                r += rows
            i += 1
        n_modal = sum(1 for _, _, kind in blocks if kind == "modal")
        form = "modal" if n_modal == len(blocks) else "block"  # block: modal with Schur blocks of clusters
    else:
        Ts, Z = sla.schur(F, output="real")
        Hz, Cz = Z.T @ H, C @ Z
        nr = Ts.shape[0]
        sizes, i = [], 0
        while i < nr:
            b = 2 if i + 1 < nr and Ts[i + 1, i] != 0.0 else 1
            sizes.append(b)
            i += b
        Fz = np.triu(Ts)  # exact zeros below the diagonal, but for the 2x2 blocks' entries
        for s0, b in zip(np.cumsum([0] + sizes)[:-1], sizes):
            if b == 2:
                Fz[s0 + 1, s0] = Ts[s0 + 1, s0]
        groups, r = [], 0
        for rows, merged in _pair_rows(sizes):
            groups.append((rows, r, nr - r))
            r += rows
        form = "schur"
    # the realization must keep the synthesized controller's poles: a stable controller realized
    # unstable (a lost basis) is refused here, never written into a header
    rho_k, rho_z = max(abs(np.linalg.eigvals(Ak))), max(abs(np.linalg.eigvals(Fz)))
    if rho_k < 1.0 and rho_z >= 1.0:
        raise DamperctlError(
            f"realization failed: the synthesized controller is stable (spectral radius {rho_k:.6f}) but "
            f"its {form} realization of order {Fz.shape[0]} is not ({rho_z:.6f}); notes: {'; '.join(notes) or 'none'}"
        )
    return Realization(
        form,
        Fz,
        Hz,
        Cz,
        Dk.copy(),
        groups,
        anti_windup,
        n,
        float(cond),
        hsv,
        Hz[:, ny:] if anti_windup else None,
        L_synth,
        notes,
        delta_groups(Fz, groups),
    )


def delta_groups(A, groups, delta_max=DELTA_MAX) -> list:
    """Per row group (rows, col0, ncol) of A: True when the group stores A - I (module docstring,
    item 4): an eigenvalue of its rows' diagonal block A[r:r+rows, r:r+rows] (1x1 or 2x2; the
    modes of those rows, A being block-diagonal or quasi-upper-triangular) within delta_max of 1."""
    out, r = [], 0
    for rows, _, _ in groups:
        lam = np.linalg.eigvals(A[r : r + rows, r : r + rows])
        out.append(bool(np.min(np.abs(1.0 - lam)) < delta_max))
        r += rows
    return out


def freq_response(A, B, C, D, dt, f_hz):
    """G(e^{j w dt}) for each frequency: array (len(f), ny_out, nu_in)."""
    n = A.shape[0]
    out = []
    for f in np.atleast_1d(f_hz):
        z = np.exp(1j * 2 * np.pi * f * dt)
        out.append(D + (C @ np.linalg.solve(z * np.eye(n) - A, B) if n else 0))
    return np.array(out)
