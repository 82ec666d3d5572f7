#include "ss_controller.h"

#include <math.h>
#include <stddef.h>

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
    self->gains = gains;
    ss_controller_reset(self);
}

void ss_controller_reset(ss_controller_t *self)
{
    unsigned i;
    for (i = 0; i < FW_MAX_NX; i++) {
        self->x[0][i] = 0.0f;
        self->x[1][i] = 0.0f;
    }
    self->cur = 0u;
}

const float *ss_controller_state(const ss_controller_t *self)
{
    return self->x[self->cur & 1u];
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
    for (; n >= 4u; n -= 4u) {
        const float v0 = v[0], v1 = v[1], v2 = v[2], v3 = v[3];
        t0 += a0[0] * v0;
        t1 += a1[0] * v0;
        t0 += a0[1] * v1;
        t1 += a1[1] * v1;
        t0 += a0[2] * v2;
        t1 += a1[2] * v2;
        t0 += a0[3] * v3;
        t1 += a1[3] * v3;
        a0 += 4;
        a1 += 4;
        v += 4;
    }
    for (; n > 0u; n--) {
        const float v0 = *v++;
        t0 += *a0++ * v0;
        t1 += *a1++ * v0;
    }
    *s0 = t0;
    *s1 = t1;
}

/* One row: s + a . v over n entries, unrolled by four. */
SS_KERNEL float dot1(const float *a, const float *v, unsigned n, float s)
{
    for (; n >= 4u; n -= 4u) {
        s += a[0] * v[0];
        s += a[1] * v[1];
        s += a[2] * v[2];
        s += a[3] * v[3];
        a += 4;
        v += 4;
    }
    for (; n > 0u; n--) {
        s += *a++ * *v++;
    }
    return s;
}

bool ss_controller_update(ss_controller_t *self, const float *y, float *u)
{
    const fw_gains_t *g = self->gains;
    const unsigned nx = g->nx, ny = g->ny, nu = g->nu;
    const unsigned nw = ss_controller_nw(g);
    const unsigned cur = self->cur & 1u;
    const float *x = self->x[cur];
    float *xn = self->x[cur ^ 1u];
    float w[FW_MAX_NY + FW_MAX_NU];
    float fin = 0.0f; /* sum of every output and new state: not finite iff one is not (or overflow) */
    const float *a = g->A;
    const float *b = g->B;
    const fw_row_group_t *grp = g->groups;
    unsigned i, r;

    /* u = sat(C x + D y), two outputs at a time (C may be NULL when nx == 0: n = 0 reads none) */
    for (i = 0; i < ny; i++) {
        w[i] = y[i];
    }
    for (i = 0; i < nu; i += 2u) {
        const float *c0 = (nx > 0u) ? &g->C[i * nx] : g->D, *d0 = &g->D[i * ny];
        if (i + 1u < nu) {
            float s0 = 0.0f, s1 = 0.0f;
            dot2(c0, c0 + nx, x, nx, &s0, &s1);
            dot2(d0, d0 + ny, y, ny, &s0, &s1);
            s0 = ss_saturate(s0, g->u_min[i], g->u_max[i]);
            s1 = ss_saturate(s1, g->u_min[i + 1u], g->u_max[i + 1u]);
            u[i] = s0;
            u[i + 1u] = s1;
            w[ny + i] = s0; /* the applied (saturated) output: anti-windup input */
            w[ny + i + 1u] = s1;
            fin += s0 + s1;
        } else {
            const float s0 = ss_saturate(dot1(d0, y, ny, dot1(c0, x, nx, 0.0f)), g->u_min[i],
                                         g->u_max[i]);
            u[i] = s0;
            w[ny + i] = s0;
            fin += s0;
        }
    }

    /* x = A x + B w by row groups; without groups (dense A) row pairs over all columns */
    for (r = 0; r < nx;) {
        unsigned rows = 2u, col0 = 0u, ncol = nx;
        if (grp != NULL) {
            rows = grp->rows;
            col0 = grp->col0;
            ncol = grp->ncol;
            grp++;
        } else if (r + 1u == nx) {
            rows = 1u;
        }
        if (rows == 2u) {
            float s0 = 0.0f, s1 = 0.0f;
            if (ncol == 2u) { /* a 2x2 block of a modal form */
                const float x0 = x[col0], x1 = x[col0 + 1u];
                s0 = a[0] * x0 + a[1] * x1;
                s1 = a[2] * x0 + a[3] * x1;
            } else {
                dot2(a, a + ncol, &x[col0], ncol, &s0, &s1);
            }
            dot2(b, b + nw, w, nw, &s0, &s1);
            xn[r] = s0;
            xn[r + 1u] = s1;
            fin += s0 + s1;
            a += 2u * ncol;
            b += 2u * nw;
            r += 2u;
        } else {
            const float s0 = dot1(b, w, nw, dot1(a, &x[col0], ncol, 0.0f));
            xn[r] = s0;
            fin += s0;
            a += ncol;
            b += nw;
            r += 1u;
        }
    }
    self->cur = cur ^ 1u;
    return isfinite(fin) != 0;
}
