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
        self->x[i] = 0.0f;
    }
}

const char *ss_controller_check_gains(const fw_gains_t *g)
{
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
    if (g->nx > 0 && (!all_finite(g->A, (unsigned)g->nx * g->nx) ||
                      !all_finite(g->B, (unsigned)g->nx * g->ny) ||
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

bool ss_controller_update(ss_controller_t *self, const float *y, float *u)
{
    const fw_gains_t *g = self->gains;
    const unsigned nx = g->nx, ny = g->ny, nu = g->nu;
    float x_next[FW_MAX_NX];
    unsigned i, j;
    bool finite = true;

    /* Indexing (not row pointers) because A, B, C may be NULL when nx == 0. */
    for (i = 0; i < nu; i++) {
        float acc = 0.0f;
        for (j = 0; j < nx; j++) {
            acc += g->C[i * nx + j] * self->x[j];
        }
        for (j = 0; j < ny; j++) {
            acc += g->D[i * ny + j] * y[j];
        }
        u[i] = ss_saturate(acc, g->u_min[i], g->u_max[i]);
        finite = finite && isfinite(u[i]);
    }
    for (i = 0; i < nx; i++) {
        float acc = 0.0f;
        for (j = 0; j < nx; j++) {
            acc += g->A[i * nx + j] * self->x[j];
        }
        for (j = 0; j < ny; j++) {
            acc += g->B[i * ny + j] * y[j];
        }
        x_next[i] = acc;
        finite = finite && isfinite(acc);
    }
    for (i = 0; i < nx; i++) {
        self->x[i] = x_next[i];
    }
    return finite;
}
