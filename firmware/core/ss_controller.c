#include "ss_controller.h"

#include <math.h>
#include <stddef.h>

static ss_step_fn step_for(const fw_gains_t *g);
static ss_step_fn step_fixed_for(const struct ss_controller *self);

static bool all_finite(const float *v, unsigned n)
{
    unsigned i;
    for (i = 0; i < n; i++) {
        if (!isfinite(v[i])) {
            return false;
        }
    }
    return true;
}

float ss_saturate(float v, float lo, float hi)
{
    if (v < lo) {
        return lo;
    }
    if (v > hi) {
        return hi;
    }
    return v;
}

void ss_controller_init(ss_controller_t *self, const fw_gains_t *gains)
{
    unsigned k, n_tail1, r = 0;
    self->gains = gains;
    self->n_tail1 = 0;
    self->step = step_for(gains);
    self->n_blocks2 = 0;
    /* read only what ss_controller_check_gains will also check: the groups inside nx */
    for (k = 0; gains != NULL && gains->groups != NULL && k < gains->n_groups; k++) {
        const fw_row_group_t *grp = &gains->groups[k];
        if (grp->rows != 2u || grp->col0 != r || grp->ncol != 2u || r + 2u > gains->nx) {
            break;
        }
        self->n_blocks2++;
        r += 2u;
    }
    self->n_wide = 0;
    for (; gains != NULL && gains->groups != NULL && k < gains->n_groups; k++) {
        const fw_row_group_t *grp = &gains->groups[k];
        if (grp->rows != 2u || grp->col0 != r || grp->ncol < 2u || r + grp->ncol > gains->nx) {
            break;
        }
        self->n_wide++;
        r += 2u;
    }
    /* then the last 1x1 diagonal blocks (real modes), if they end the groups and the states */
    n_tail1 = 0;
    for (; gains != NULL && gains->groups != NULL && k + n_tail1 < gains->n_groups; n_tail1++) {
        const fw_row_group_t *grp = &gains->groups[k + n_tail1];
        if (grp->rows != 1u || grp->col0 != r + n_tail1 || grp->ncol != 1u ||
            r + n_tail1 + 1u > gains->nx) {
            break;
        }
    }
    if (gains == NULL || r >= gains->nx) {
        self->rest = (self->n_wide > 0u) ? SS_REST_WIDE : SS_REST_NONE;
    } else if (n_tail1 > 0u && k + n_tail1 == gains->n_groups && r + n_tail1 == gains->nx) {
        self->rest = SS_REST_TAIL1;
        self->n_tail1 = n_tail1;
    } else {
        self->rest = SS_REST_GENERIC;
    }
    if (step_fixed_for(self) != NULL) {
        self->step = step_fixed_for(self);
    }
    ss_controller_reset(self);
}

void ss_controller_reset(ss_controller_t *self)
{
    unsigned i;
    for (i = 0; i < FW_MAX_NX; i++) {
        self->x[i] = 0.0f;
    }
    for (i = 0; i < FW_MAX_NU; i++) {
        self->cx[i] = 0.0f; /* C x of x = 0 */
    }
}

const float *ss_controller_state(const ss_controller_t *self)
{
    return self->x;
}

unsigned ss_controller_nw(const fw_gains_t *g)
{
    return (unsigned)g->ny + (g->anti_windup ? (unsigned)g->nu : 0u);
}

unsigned ss_controller_a_len(const fw_gains_t *g)
{
    unsigned k, n = 0;
    if (g->groups == NULL) {
        return (unsigned)g->nx * g->nx;
    }
    for (k = 0; k < g->n_groups; k++) {
        n += (unsigned)g->groups[k].rows * g->groups[k].ncol;
    }
    return n;
}

/* NULL when the row groups tile the nx state rows and stay inside the nx columns. */
static const char *check_groups(const fw_gains_t *g)
{
    unsigned k, rows = 0;
    if (g->groups == NULL) {
        return (g->n_groups == 0) ? NULL : "n_groups > 0 without groups";
    }
    for (k = 0; k < g->n_groups; k++) {
        const fw_row_group_t *r = &g->groups[k];
        if (r->rows < 1 || r->rows > 2) {
            return "row group with rows not 1 or 2";
        }
        if (r->ncol < 1 || (unsigned)r->col0 + r->ncol > g->nx) {
            return "row group columns outside 0..nx-1";
        }
        if (r->col0 < rows) {
            return "row group reads a state row above its own (the update is in place)";
        }
        if (r->delta > 1u) {
            return "row group delta not 0 or 1";
        }
        rows += r->rows;
    }
    return (rows == g->nx) ? NULL : "row groups do not cover the nx states";
}

const char *ss_controller_check_gains(const fw_gains_t *g)
{
    const char *why;
    unsigned i;
    if (g == NULL) {
        return "no gains";
    }
    if (g->name == NULL || g->name[0] == '\0') {
        return "no name";
    }
    if (g->nx > FW_MAX_NX) {
        return "nx > FW_MAX_NX";
    }
    if (g->ny < 1 || g->ny > FW_MAX_NY) {
        return "ny not in 1..FW_MAX_NY";
    }
    if (g->nu < 1 || g->nu > FW_MAX_NU) {
        return "nu not in 1..FW_MAX_NU";
    }
    if (!isfinite(g->dt) || !(g->dt > 0.0f)) {
        return "dt not finite and > 0";
    }
    if (g->nx > 0 && (g->A == NULL || g->B == NULL || g->C == NULL)) {
        return "A, B or C missing";
    }
    if (g->D == NULL || g->u_min == NULL || g->u_max == NULL || g->y_min == NULL ||
        g->y_max == NULL) {
        return "D, u_min, u_max, y_min or y_max missing";
    }
    if (g->anti_windup > 1u) {
        return "anti_windup not 0 or 1";
    }
    why = check_groups(g);
    if (why != NULL) {
        return why;
    }
    if (g->nx > 0 && (!all_finite(g->A, ss_controller_a_len(g)) ||
                      !all_finite(g->B, (unsigned)g->nx * ss_controller_nw(g)) ||
                      !all_finite(g->C, (unsigned)g->nu * g->nx))) {
        return "A, B or C has a non-finite entry";
    }
    if (!all_finite(g->D, (unsigned)g->nu * g->ny)) {
        return "D has a non-finite entry";
    }
    for (i = 0; i < g->nu; i++) {
        /* !(a < b) also rejects NaN limits */
        if (!isfinite(g->u_min[i]) || !isfinite(g->u_max[i]) || !(g->u_min[i] < g->u_max[i])) {
            return "u_min < u_max violated or not finite";
        }
    }
    for (i = 0; i < g->ny; i++) {
        if (!isfinite(g->y_min[i]) || !isfinite(g->y_max[i]) || !(g->y_min[i] < g->y_max[i])) {
            return "y_min < y_max violated or not finite";
        }
    }
    return NULL;
}

bool ss_controller_test(const ss_controller_t *self)
{
    return ss_controller_check_gains(self->gains) == NULL;
}

/* The step's kernels are inlined into it (one call per group would cost more than a 2x2 block). */
#if defined(__GNUC__)
#define SS_KERNEL static inline __attribute__((always_inline))
#else
#define SS_KERNEL static inline
#endif

/* Two rows at once: *s0 += a0 . v, *s1 += a1 . v over n entries; each v[j] is loaded once for
 * both rows. Unrolled by four, sums in index order. */
SS_KERNEL void dot2(const float *a0, const float *a1, const float *v, unsigned n, float *s0,
                    float *s1)
{
    float t0 = *s0, t1 = *s1;
    unsigned j;
    for (j = 0; j + 2u <= n; j += 2u) {
        const float v0 = v[j], v1 = v[j + 1u];
        t0 += a0[j] * v0;
        t1 += a1[j] * v0;
        t0 += a0[j + 1u] * v1;
        t1 += a1[j + 1u] * v1;
    }
    if (j < n) {
        t0 += a0[j] * v[j];
        t1 += a1[j] * v[j];
    }
    *s0 = t0;
    *s1 = t1;
}

/* One row: s + a . v over n entries, unrolled by two. */
SS_KERNEL float dot1(const float *a, const float *v, unsigned n, float s)
{
    unsigned j;
    for (j = 0; j + 2u <= n; j += 2u) {
        s += a[j] * v[j];
        s += a[j + 1u] * v[j + 1u];
    }
    if (j < n) {
        s += a[j] * v[j];
    }
    return s;
}

/* cx[i] += C[i][r] * v for the nu outputs (nu a constant where inlined from step_nw) */
SS_KERNEL void add_cx(float *cx, const float *c, unsigned nx, unsigned nu, float v)
{
    unsigned i;
#pragma GCC unroll 4
    for (i = 0; i < nu; i++) {
        cx[i] += c[i * nx] * v;
    }
}

/* The tail every state row shares: s += B[r] . w (in index order), then for a delta group
 * (fw_gains.h: A - I stored) s = x[r] + s (x0, x1: the old states of the rows), x[r] = s, and
 * C x[k+1] accumulated; two rows (b at row r, nw entries a row; c, xr at row r) or one. Every
 * path ends its rows here: the same operations in the same order on every path. */
SS_KERNEL void finish2(float s0, float s1, float x0, float x1, bool d, const float *b,
                       const float *wr, unsigned nw, float *xr, const float *c, unsigned nx,
                       unsigned nu, float *cx)
{
    unsigned j;
#pragma GCC unroll 12
    for (j = 0; j < nw; j++) {
        s0 += b[j] * wr[j];
        s1 += b[nw + j] * wr[j];
    }
    if (d) {
        s0 = x0 + s0;
        s1 = x1 + s1;
    }
    xr[0] = s0;
    xr[1] = s1;
    add_cx(cx, &c[0], nx, nu, s0);
    add_cx(cx, &c[1], nx, nu, s1);
}

SS_KERNEL void finish1(float s0, float x0, bool d, const float *b, const float *wr, unsigned nw,
                       float *xr, const float *c, unsigned nx, unsigned nu, float *cx)
{
    unsigned j;
#pragma GCC unroll 12
    for (j = 0; j < nw; j++) {
        s0 += b[j] * wr[j];
    }
    if (d) {
        s0 = x0 + s0;
    }
    xr[0] = s0;
    add_cx(cx, c, nx, nu, s0);
}

/* One 2x2 diagonal block (rows r, r + 1 of a modal form; a, b, c, x already at row r):
 * x[r..r+1] = blk x[r..r+1] + B w, and C x[k+1] accumulated on the way. */
SS_KERNEL void block2(const float *a, const float *b, const float *c, float *x, const float *wr,
                      unsigned nx, unsigned nu, unsigned nw, float *cx, bool d)
{
    const float x0 = x[0], x1 = x[1];
    float s0 = a[0] * x0, s1 = a[2] * x0;
    s0 += a[1] * x1;
    s1 += a[3] * x1;
    finish2(s0, s1, x0, x1, d, b, wr, nw, x, c, nx, nu, cx);
}

/* Two rows of a cluster's real Schur block (rows r, r + 1 reading the ncol states from r on; a,
 * b, c, x already at row r): x[r..r+1] = A_g x[r..r+ncol) + B w, C x[k+1] accumulated on the way.
 * The sums in the order of rows_generic's. In place: every state read before the two written. */
SS_KERNEL void block2w(const float *a, unsigned ncol, const float *b, const float *c, float *x,
                       const float *wr, unsigned nx, unsigned nu, unsigned nw, float *cx, bool d)
{
    const float x0 = x[0], x1 = x[1];
    float s0 = 0.0f, s1 = 0.0f;
    dot2(a, a + ncol, x, ncol, &s0, &s1);
    finish2(s0, s1, x0, x1, d, b, wr, nw, x, c, nx, nu, cx);
}

/* The row groups after the fast ones (Schur, dense, or a modal form's single 1x1 row), with
 * run-time loop counts: not inlined, so that each specialized step stays small. */
static void rows_generic(const fw_gains_t *g, unsigned n2, unsigned r, const float *x, float *xn,
                         const float *y, const float *e, unsigned nw, unsigned nu, const float *a,
                         const float *b, float *cx)
{
    const unsigned nx = g->nx, ny = g->ny;
    const fw_row_group_t *grp = g->groups;
    const float *c = g->C;
    float wr[FW_MAX_NY + FW_MAX_NU], xo[FW_MAX_NX];
    unsigned j;
    for (j = 0; j < nw; j++) {
        wr[j] = (j < ny) ? y[j] : e[j - ny];
    }
    if (grp == NULL) { /* dense A: every row reads every state, so from a copy of the old ones */
        for (j = 0; j < nx; j++) {
            xo[j] = x[j];
        }
        x = xo;
    }
    if (grp != NULL) {
        grp += n2;
    }
    while (r < nx) {
        unsigned rows = 2u, col0 = 0u, ncol = nx;
        bool d = false; /* a dense A stores A itself */
        if (grp != NULL) {
            rows = grp->rows;
            col0 = grp->col0;
            ncol = grp->ncol;
            d = grp->delta != 0u;
            grp++;
        } else if (r + 1u == nx) {
            rows = 1u;
        }
        if (rows == 2u) {
            float s0 = 0.0f, s1 = 0.0f;
            dot2(a, a + ncol, &x[col0], ncol, &s0, &s1);
            finish2(s0, s1, x[r], x[r + 1u], d, b, wr, nw, &xn[r], &c[r], nx, nu, cx);
            a += 2u * ncol;
            b += 2u * nw;
            r += 2u;
        } else {
            finish1(dot1(a, &x[col0], ncol, 0.0f), x[r], d, b, wr, nw, &xn[r], &c[r], nx, nu, cx);
            a += ncol;
            b += nw;
            r += 1u;
        }
    }
}

/* One step, inlined per (ny, nu, nw) below: with both constants the w and output loops unroll fully
 * and w and C x[k+1] stay in registers across all the row groups.
 *   u = sat(cx + D y); w = [y; u] (anti-windup) or y;
 *   x[k+1] = A x + B w by row groups (fast path: the leading 2x2 diagonal blocks), and on the way
 *   cx = C x[k+1] for the next step. */
/* The output part of a step: u = sat(cx + D y), wr = [y; u - v] (anti-windup) or y, cx zeroed
 * for C x[k+1]; returns the sum of the outputs (for the finiteness check of step_done). */
SS_KERNEL float step_outputs(const ss_controller_t *self, const float *restrict y,
                             float *restrict u, const unsigned ny, const unsigned nu,
                             const unsigned nw, float *wr, float *cx)
{
    const fw_gains_t *g = self->gains;
    float fin = 0.0f;
    unsigned i, j;
#pragma GCC unroll 12
    for (j = 0; j < FW_MAX_NY + FW_MAX_NU; j++) {
        wr[j] = (j < ny) ? y[j] : 0.0f;
    }
#pragma GCC unroll 4
    for (i = 0; i < nu; i++) {
        const float v = dot1(&g->D[i * ny], y, ny, self->cx[i]);
        const float s0 = ss_saturate(v, g->u_min[i], g->u_max[i]);
        u[i] = s0;
        if (ny + i < nw) {
            wr[ny + i] = s0 - v; /* windup error: exactly 0 while v is inside [u_min, u_max] */
        }
        fin += s0;
        cx[i] = 0.0f;
    }
    return fin;
}

/* The end of a step: C x[k+1] kept for the next output; true when fin (the outputs' sum) plus
 * C x[k+1] is finite: not finite iff one of them or a new state is not (0 * Inf and 0 * NaN are
 * NaN, so a state under a zero column of C is seen as well), or if the sum overflows, where the
 * next output would be out of float range anyway. */
SS_KERNEL bool step_done(ss_controller_t *self, const float *cx, const unsigned nu, float fin)
{
    unsigned i;
#pragma GCC unroll 4
    for (i = 0; i < nu; i++) {
        self->cx[i] = cx[i];
        fin += cx[i];
    }
    return (fin - fin) == 0.0f; /* isfinite(fin): Inf - Inf and NaN - NaN are NaN */
}

/* dl (a constant): the gains have delta groups (fw_gains.h), read per group; 0: none, nothing read */
SS_KERNEL bool step(ss_controller_t *self, const float *restrict y, float *restrict u,
                    const unsigned ny, const unsigned nu, const unsigned nw, const bool dl)
{
    const fw_gains_t *g = self->gains;
    const unsigned nx = g->nx;
    float *x = self->x, *xn = self->x; /* in place */
    const unsigned n2 = self->n_blocks2;
    const float *a = g->A, *b = g->B, *c = g->C;
    const fw_row_group_t *grp = g->groups;
    float wr[FW_MAX_NY + FW_MAX_NU], cx[FW_MAX_NU] = {0.0f};
    const float fin = step_outputs(self, y, u, ny, nu, nw, wr, cx);
    unsigned i, k;

    /* the first four blocks straight-line (constant offsets from a, b, c, x: no loop
     * counter, no pointer updates), then the loop */
    if (n2 > 0u) {
        block2(a, b, c, x, wr, nx, nu, nw, cx, dl && grp[0u].delta != 0u);
    }
    if (n2 > 1u) {
        block2(a + 4u, b + 2u * nw, c + 2u, x + 2u, wr, nx, nu, nw, cx, dl && grp[1u].delta != 0u);
    }
    if (n2 > 2u) {
        block2(a + 8u, b + 4u * nw, c + 4u, x + 4u, wr, nx, nu, nw, cx, dl && grp[2u].delta != 0u);
    }
    if (n2 > 3u) {
        block2(a + 12u, b + 6u * nw, c + 6u, x + 6u, wr, nx, nu, nw, cx, dl && grp[3u].delta != 0u);
    }
#pragma GCC unroll 1
    for (k = 4u; k < n2; k++) {
        block2(a + 4u * k, b + 2u * k * nw, c + 2u * k, x + 2u * k, wr, nx, nu, nw, cx,
               dl && grp[k].delta != 0u);
    }
    if (self->rest != SS_REST_NONE) { /* rows after the 2x2 blocks: one check when there are none */
        unsigned r = 2u * n2;         /* the row after the 2x2 blocks; a, b past them (A, B are NULL
                               * without states: no offset on them then, not even a zero one) */
        if (r > 0u) {
            a += 2u * r;
            b += r * nw;
        }
#pragma GCC unroll 1
        for (k = 0; k < self->n_wide; k++) {
            const unsigned ncol = g->groups[n2 + k].ncol;
            block2w(a, ncol, b, c + r, x + r, wr, nx, nu, nw, cx, dl && grp[n2 + k].delta != 0u);
            a += 2u * ncol;
            b += 2u * nw;
            r += 2u;
        }
        if (self->rest == SS_REST_TAIL1) { /* the last 1x1 blocks (real modes) of a modal form */
            const fw_row_group_t *gt = grp + n2 + self->n_wide;
            finish1(a[0] * x[r], x[r], dl && gt[0].delta != 0u, b, wr, nw, &xn[r], &c[r], nx, nu,
                    cx); /* the first straight */
#pragma GCC unroll 1
            for (k = 1u; k < self->n_tail1; k++) {
                finish1(a[k] * x[r + k], x[r + k], dl && gt[k].delta != 0u, b + k * nw, wr, nw,
                        &xn[r + k], &c[r + k], nx, nu, cx);
            }
        } else if (self->rest == SS_REST_GENERIC) {
            float cxg[FW_MAX_NU], eg[FW_MAX_NU] = {0.0f}; /* copies: cx and wr stay in registers */
#pragma GCC unroll 4
            for (i = 0; i < nu; i++) {
                cxg[i] = cx[i];
                eg[i] = (ny + i < nw) ? wr[ny + i] : 0.0f;
            }
            rows_generic(g, n2 + self->n_wide, r, x, xn, y, eg, nw, nu, a, b, cxg);
#pragma GCC unroll 4
            for (i = 0; i < nu; i++) {
                cx[i] = cxg[i];
            }
        }
    }
    return step_done(self, cx, nu, fin);
}

/* A small modal form of a fixed shape, every count a constant: NB2 2x2 blocks, then NT1 1x1
 * blocks, nothing else (ss_controller_init checks the groups): no group counts read, no loop, no
 * check per step of what follows the blocks. The operations of step()'s, in its order. */
SS_KERNEL bool step_fixed(ss_controller_t *self, const float *restrict y, float *restrict u,
                          const unsigned ny, const unsigned nu, const unsigned nw,
                          const unsigned nb2, const unsigned nt1, const bool dl)
{
    const fw_gains_t *g = self->gains;
    const unsigned nx = 2u * nb2 + nt1;
    float *x = self->x;
    const float *a = g->A, *b = g->B, *c = g->C;
    float wr[FW_MAX_NY + FW_MAX_NU], cx[FW_MAX_NU] = {0.0f};
    const float fin = step_outputs(self, y, u, ny, nu, nw, wr, cx);
    unsigned k;
#pragma GCC unroll 4
    for (k = 0; k < nb2; k++) {
        block2(a + 4u * k, b + 2u * k * nw, c + 2u * k, x + 2u * k, wr, nx, nu, nw, cx,
               dl && g->groups[k].delta != 0u);
    }
#pragma GCC unroll 4
    for (k = 0; k < nt1; k++) {
        const unsigned r = 2u * nb2 + k;
        finish1(a[4u * nb2 + k] * x[r], x[r], dl && g->groups[nb2 + k].delta != 0u, b + r * nw, wr,
                nw, &x[r], &c[r], nx, nu, cx);
    }
    return step_done(self, cx, nu, fin);
}

/* anti-windup designs with 1 or 2 outputs and 1..6 measurements, and the full car's shape (7, 4),
 * get a step of their own, chosen once in ss_controller_init (no dispatch per step); it reads no
 * delta flag. Gains with delta groups (fw_gains.h) get the _d step of their shape where there is
 * one (the shapes of the shipped designs with slow modes: flash), else step_any. */
#define SS_STEP(NY, NU)                                                                            \
    static bool step_##NY##_##NU(ss_controller_t *self, const float *y, float *u)                  \
    {                                                                                              \
        return step(self, y, u, NY, NU, (NY) + (NU), false);                                       \
    }
#define SS_STEP_D(NY, NU)                                                                          \
    static bool step_##NY##_##NU##_d(ss_controller_t *self, const float *y, float *u)              \
    {                                                                                              \
        return step(self, y, u, NY, NU, (NY) + (NU), true);                                        \
    }
/* the shapes of the shipped designs only (flash: the 64 KiB image had 272 bytes left; every
 * other shape runs step_any): the quarter cars (2, 1) and (3, 1), the buildings (5, 1), the half
 * cars (4, 2), the full car (7, 4) */
SS_STEP(2, 1)
SS_STEP(3, 1)
SS_STEP(5, 1)
SS_STEP(4, 2)
SS_STEP(7, 4) /* the full car: 7 measurements, 4 actuators */
SS_STEP_D(2, 1)
SS_STEP_D(3, 1)
SS_STEP_D(5, 1)
SS_STEP_D(4, 2)
SS_STEP_D(7, 4)

/* the small modal forms of the shipped quarter-car laws (skyhook, groundhook, the MR laws, the
 * LQG): (ny, nu, 2x2 blocks, 1x1 blocks), anti-windup */
#define SS_STEP_FIXED(NY, NU, NB2, NT1)                                                            \
    static bool step_##NY##_##NU##_m##NB2##_##NT1(ss_controller_t *self, const float *y, float *u) \
    {                                                                                              \
        return step_fixed(self, y, u, NY, NU, (NY) + (NU), NB2, NT1, false);                       \
    }                                                                                              \
    static bool step_##NY##_##NU##_m##NB2##_##NT1##_d(ss_controller_t *self, const float *y,       \
                                                      float *u)                                    \
    {                                                                                              \
        return step_fixed(self, y, u, NY, NU, (NY) + (NU), NB2, NT1, true);                        \
    }
SS_STEP_FIXED(2, 1, 1, 0)
SS_STEP_FIXED(3, 1, 1, 0)
SS_STEP_FIXED(2, 1, 1, 1)
SS_STEP_FIXED(3, 1, 1, 1)
SS_STEP_FIXED(2, 1, 2, 1)

typedef struct {
    uint8_t ny, nu, nb2, nt1;
    ss_step_fn fn, fn_d; /* without, with delta groups */
} ss_fixed_shape_t;

static const ss_fixed_shape_t fixed_shapes[] = {
    {2, 1, 1, 0, step_2_1_m1_0, step_2_1_m1_0_d}, {3, 1, 1, 0, step_3_1_m1_0, step_3_1_m1_0_d},
    {2, 1, 1, 1, step_2_1_m1_1, step_2_1_m1_1_d}, {3, 1, 1, 1, step_3_1_m1_1, step_3_1_m1_1_d},
    {2, 1, 2, 1, step_2_1_m2_1, step_2_1_m2_1_d},
};

/* true when a row group of g stores A - I (fw_gains.h); reads the groups inside n_groups only */
static bool has_delta(const fw_gains_t *g)
{
    unsigned k;
    for (k = 0; g != NULL && g->groups != NULL && k < g->n_groups; k++) {
        if (g->groups[k].delta != 0u) {
            return true;
        }
    }
    return false;
}

/* the fixed-shape step of self's gains (after ss_controller_init's group analysis), or NULL */
static ss_step_fn step_fixed_for(const ss_controller_t *self)
{
    const fw_gains_t *g = self->gains;
    const unsigned nt1 = (self->rest == SS_REST_TAIL1) ? self->n_tail1 : 0u;
    unsigned k;
    if (g == NULL || g->anti_windup != 1u || self->n_wide != 0u ||
        (self->rest != SS_REST_NONE && self->rest != SS_REST_TAIL1) ||
        g->nx != 2u * self->n_blocks2 + nt1) {
        return NULL;
    }
    for (k = 0; k < sizeof(fixed_shapes) / sizeof(fixed_shapes[0]); k++) {
        const ss_fixed_shape_t *f = &fixed_shapes[k];
        if (f->ny == g->ny && f->nu == g->nu && f->nb2 == self->n_blocks2 && f->nt1 == nt1) {
            return has_delta(g) ? f->fn_d : f->fn;
        }
    }
    return NULL;
}

/* any other design (no specialized step: no anti-windup, or another (ny, nu)): every row group by
 * rows_generic, run-time loop counts, small code */
static bool step_any(ss_controller_t *self, const float *y, float *u)
{
    const fw_gains_t *g = self->gains;
    const unsigned ny = g->ny, nu = g->nu, nw = ss_controller_nw(g);
    float wr[FW_MAX_NY + FW_MAX_NU], cx[FW_MAX_NU] = {0.0f}, eg[FW_MAX_NU] = {0.0f};
    const float fin = step_outputs(self, y, u, ny, nu, nw, wr, cx);
    unsigned i;
    for (i = 0; ny + i < nw; i++) {
        eg[i] = wr[ny + i];
    }
    if (g->nx > 0u) {
        rows_generic(g, 0u, 0u, self->x, self->x, y, eg, nw, nu, g->A, g->B, cx);
    }
    return step_done(self, cx, nu, fin);
}

static bool step_any(ss_controller_t *self, const float *y, float *u);

static ss_step_fn step_for(const fw_gains_t *g)
{
    static const ss_step_fn by_ny_nu[2][2][6] = {
        {
            {step_any, step_2_1, step_3_1, step_any, step_5_1, step_any},
            {step_any, step_any, step_any, step_4_2, step_any, step_any},
        },
        {
            {step_any, step_2_1_d, step_3_1_d, step_any, step_5_1_d, step_any},
            {step_any, step_any, step_any, step_4_2_d, step_any, step_any},
        },
    };
    const unsigned d = has_delta(g) ? 1u : 0u;
    if (g == NULL || g->anti_windup != 1u) {
        return step_any;
    }
    if (g->ny == 7u && g->nu == 4u) {
        return d ? step_7_4_d : step_7_4;
    }
    if (g->ny < 1u || g->ny > 6u || g->nu < 1u || g->nu > 2u) {
        return step_any;
    }
    return by_ny_nu[d][g->nu - 1u][g->ny - 1u];
}

bool ss_controller_update(ss_controller_t *self, const float *y, float *u)
{
    return self->step(self, y, u);
}
