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
2. Balancing of the stable (F, [G L], Ck): Hankel singular values, states with a numerically zero
   one (non-minimal: below HSV_REL_TOL of the largest) are dropped (this does not change the
   input-output map beyond ~HSV_REL_TOL); no truncation beyond that (see DESIGN_NOTES.md).
3. Block-diagonal real modal form of Ak in those coordinates (2x2 rotation-scaling blocks for
   complex pairs, 1x1 for real eigenvalues) when the real eigenvector matrix has condition number
   <= COND_MAX, else real Schur form (orthogonal, quasi-upper-triangular). Real 1x1 blocks are
   stored in pairs (one 2-row group) so the firmware loads each input once for two rows.

The result is what firmware/core/fw_gains.h describes: A by row groups, B = [Bk L], C, D.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.linalg as sla

COND_MAX = 1.0e3      # modal form only when cond(V) <= this (DESIGN_NOTES.md, "Realization")
HSV_REL_TOL = 1.0e-10  # Hankel singular values below this x the largest: non-minimal states


@dataclass
class Realization:
    form: str                 # "modal", "schur" or "static" (no state)
    A: np.ndarray             # realized Ak (dense, nx x nx), block-diagonal or quasi-upper-triangular
    B: np.ndarray             # nx x nw: [Bk L] with anti-windup (w = [y; u_a - v]), else Bk
    C: np.ndarray
    D: np.ndarray
    groups: list              # [(rows, col0, ncol)] row groups of A (fw_row_group_t)
    anti_windup: bool
    order_synthesized: int
    cond: float               # condition number of the modal eigenvector matrix (balanced coordinates)
    hsv: np.ndarray = field(default_factory=lambda: np.zeros(0))
    L: np.ndarray | None = None  # in the realized coordinates (= the last nu columns of B)
    L_synth: np.ndarray | None = None  # the same gain in the synthesized controller's coordinates

    @property
    def order(self) -> int:
        return self.A.shape[0]

    def packed_A(self) -> np.ndarray:
        """A's stored entries, group after group, row-major inside a group (fw_gains.h)."""
        out, r = [], 0
        for rows, col0, ncol in self.groups:
            out.append(self.A[r:r + rows, col0:col0 + ncol].ravel())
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


def _psd_factor(W):
    """R with R R^T = W for a symmetric positive semidefinite W (eigen-decomposition: also when
    W is singular, where Cholesky fails)."""
    w, U = np.linalg.eigh((W + W.T) / 2)
    return U * np.sqrt(np.clip(w, 0.0, None))


def balance(A, B, C):
    """Square-root balancing of a stable discrete (A, B, C): (T, Ti, hsv), x = T z, z = Ti x, with
    the states of numerically zero Hankel singular values left out (T is n x r)."""
    Wc = sla.solve_discrete_lyapunov(A, B @ B.T)
    Wo = sla.solve_discrete_lyapunov(A.T, C.T @ C)
    Rc, Ro = _psd_factor(Wc), _psd_factor(Wo)
    U, s, Vt = np.linalg.svd(Ro.T @ Rc)
    keep = s > HSV_REL_TOL * s[0] if s.size and s[0] > 0 else np.zeros(s.shape, bool)
    U, s, Vt = U[:, keep], s[keep], Vt[keep]
    S = np.diag(s ** -0.5)
    return Rc @ Vt.T @ S, S @ U.T @ Ro.T, s


def _dare_gain(A, C, Q, R):
    P = sla.solve_discrete_are(A.T, C.T, Q, R)
    return A @ P @ C.T @ np.linalg.inv(C @ P @ C.T + R)


def anti_windup_gain(A, B, C):
    """L such that A - L C is stable: Kalman predictor gain (DARE, Q = I, R = I) in balanced
    coordinates. A stable: those of (A, B, C); else of (A - L0 C, [B, L0], C), L0 from the DARE in
    the given coordinates (Q = I, R = I)."""
    n = A.shape[0]
    if _is_stable(A):
        Fs, Hs = A, B
    else:
        L0 = _dare_gain(A, C, np.eye(n), np.eye(C.shape[0]))
        Fs, Hs = A - L0 @ C, np.hstack([B, L0])
    T, Ti, _ = balance(Fs, Hs, C)
    if T.shape[1] < n:  # not minimal: balance fully on a regularized Gramian instead
        T, Ti = np.eye(n), np.eye(n)
    Lb = _dare_gain(Ti @ A @ T, C @ T, np.eye(n), np.eye(C.shape[0]))
    return T @ Lb


def _real_modal(F):
    """(V, blocks, cond): F V = V Blk with Blk block-diagonal, blocks [(size, block matrix)] in a
    fixed order: complex pairs (by increasing frequency), then real eigenvalues (decreasing)."""
    w, X = np.linalg.eig(F)
    cplx = [i for i in range(len(w)) if w[i].imag > 0]
    real = [i for i in range(len(w)) if w[i].imag == 0]
    n_pairs = sum(1 for v in w if v.imag < 0)
    if n_pairs != len(cplx):
        return None, None, np.inf
    cplx.sort(key=lambda i: (abs(np.angle(w[i])), w[i].real))
    real.sort(key=lambda i: -w[i].real)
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
        blocks.append((2, np.array([[lam.real, lam.imag], [-lam.imag, lam.real]])))
    for i in real:
        v = X[:, i].real
        cols.append(v / np.linalg.norm(v))
        blocks.append((1, np.array([[w[i].real]])))
    V = np.column_stack(cols)
    return V, blocks, np.linalg.cond(V)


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
        return Realization("static", np.zeros((0, 0)), np.zeros((0, Dk.shape[1] + (nu if anti_windup else 0))),
                           np.zeros((nu, 0)), Dk, [], anti_windup, 0, 1.0)
    if anti_windup:
        L = anti_windup_gain(Ak, Bk, Ck)
        Fb, Hb, H = Ak - L @ Ck, np.hstack([Bk - L @ Dk, L]), np.hstack([Bk, L])
    else:
        Fb, Hb, H = Ak, Bk, Bk
    hsv = np.zeros(0)
    F = Ak
    if _is_stable(Ak) or _is_stable(Fb):
        # coordinates: balanced ones of the controller (Ak, [Bk L], Ck) itself, whose modal form
        # the firmware runs (cond(V) 8-64 today); of the anti-windup loop (Fb, [G L], Ck) when Ak
        # is unstable (no Gramians). The loop's own balanced coordinates keep Ak's eigenvectors
        # far from orthogonal (cond(V) 2e3-8e3: Schur, 2-4 x the multiply-adds).
        Fg, Hg = (Ak, H) if _is_stable(Ak) else (Fb, Hb)
        T, Ti, hsv = balance(Fg, Hg, Ck)
        F, H, C = Ti @ Ak @ T, Ti @ H, Ck @ T
    else:  # no anti-windup and an unstable controller: no Gramians; modal/Schur of Ak as it is
        C = Ck
    V, blocks, cond = _real_modal(F)
    if V is not None and cond <= cond_max:
        Vi = np.linalg.inv(V)
        Fz = sla.block_diag(*[b for _, b in blocks])
        Hz, Cz = Vi @ H, C @ V
        groups, r = [], 0
        for rows, merged in _pair_rows([s for s, _ in blocks]):
            groups.append((rows, r, rows))
            r += rows
        form = "modal"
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
    ny = Dk.shape[1]
    return Realization(form, Fz, Hz, Cz, Dk.copy(), groups, anti_windup, n, float(cond), hsv,
                       Hz[:, ny:] if anti_windup else None, L if anti_windup else None)


def freq_response(A, B, C, D, dt, f_hz):
    """G(e^{j w dt}) for each frequency: array (len(f), ny_out, nu_in)."""
    n = A.shape[0]
    out = []
    for f in np.atleast_1d(f_hz):
        z = np.exp(1j * 2 * np.pi * f * dt)
        out.append(D + (C @ np.linalg.solve(z * np.eye(n) - A, B) if n else 0))
    return np.array(out)
