#include "preview.h"

#include <math.h>
#include <stddef.h>
#include <string.h>

#define MASK (FW_PREVIEW_BUF - 1)

#if (FW_PREVIEW_BUF & (FW_PREVIEW_BUF - 1)) != 0
#error "FW_PREVIEW_BUF must be a power of two"
#endif

const char *fw_preview_check(const fw_preview_gains_t *g, uint8_t nu)
{
    unsigned i;
    if (g == NULL) {
        return NULL;
    }
    if (g->nu != nu || nu == 0 || nu > FW_MAX_NU) {
        return "preview: nu differs from the feedback design's";
    }
    if (g->n_taps == 0 || g->n_taps > FW_PREVIEW_MAX_TAPS || g->tap_step == 0 ||
        (unsigned)(g->n_taps - 1) * g->tap_step >= FW_PREVIEW_BUF) {
        return "preview: taps outside the buffer";
    }
    if (g->track >= FW_PREVIEW_MAX_TRACKS || !(g->blend > 0.0f && g->blend <= 1.0f) ||
        !(g->fade_s > 0.0f) || g->g == NULL) {
        return "preview: track, blend or fade_s out of range";
    }
    for (i = 0; i < (unsigned)nu * g->n_taps; i++) {
        if (!isfinite(g->g[i])) {
            return "preview: gains not finite";
        }
    }
    return NULL;
}

void fw_preview_reset(fw_preview_t *self)
{
    memset(self->buf, 0, sizeof(self->buf));
    self->first_n = 0;
    self->end_n = 0;
    self->alpha = 0.0f;
}

void fw_preview_init(fw_preview_t *self, const fw_preview_gains_t *gains)
{
    self->gains = gains;
    self->now_n = -1;
    self->frames = 0;
    self->frames_invalid = 0;
    fw_preview_reset(self);
}

static int64_t sample_of(int64_t utime)
{
    return (utime >= 0) ? utime / FW_PERIOD_US : -((-utime + FW_PERIOD_US - 1) / FW_PERIOD_US);
}

bool fw_preview_on_frame(fw_preview_t *self, const fw_preview_frame_t *f)
{
    const fw_preview_gains_t *g = self->gains;
    int64_t n, n0, na = -1, nb = -1;
    float t_meas, inv_step;
    const float *h;
    int np;
    if (g == NULL) {
        return false;
    }
    np = (int)(unsigned char)f->n_points; /* 0..127; a negative count fails the range check */
    if (f->n_points < 0) {
        np = 0;
    }
    if (!f->valid || g->track >= f->n_tracks || f->n_tracks > FW_PREVIEW_MAX_TRACKS || np < 2 ||
        np > FW_PREVIEW_MAX_POINTS || !(f->speed_mps > 0.1f) || !(f->spacing_m > 0.0f) ||
        !isfinite(f->start_m)) {
        self->frames_invalid++;
        return false;
    }
    h = f->height[g->track];
    /* sample n meets the point at distance speed (t_n - t_meas) ahead of the measuring position */
    n0 = sample_of(f->utime);
    if (self->now_n > n0) {
        n0 = self->now_n;
    }
    {
        const int64_t period_us = FW_PERIOD_US;
        const int64_t rel_us = f->measured_utime - n0 * period_us;
        t_meas = (float)rel_us * 1e-6f; /* [s], relative to sample n0 */
    }
    inv_step = 1.0f / f->spacing_m;
    for (n = n0; n < n0 + FW_PREVIEW_BUF; n++) {
        const float t = (float)(n - n0) * FW_DT_S - t_meas; /* [s] after the measurement */
        const float u = (f->speed_mps * t - f->start_m) * inv_step;
        int j;
        float w, v;
        if (u < 0.0f) {
            continue; /* nearer than the sensor's nearest point */
        }
        if (u > (float)(np - 1)) {
            break;
        }
        j = (int)u;
        if (j > np - 2) {
            j = np - 2;
        }
        w = u - (float)j;
        v = h[j] + w * (h[j + 1] - h[j]);
        if (!isfinite(v)) {
            self->frames_invalid++;
            return false; /* the rows taken so far are finite; leave the coverage as it was */
        }
        if (n >= self->first_n && n < self->end_n) {
            float *r = &self->buf[n & MASK];
            *r += g->blend * (v - *r);
        } else {
            self->buf[n & MASK] = v;
        }
        if (na < 0) {
            na = n;
        }
        nb = n + 1;
    }
    if (na < 0) {
        self->frames_invalid++;
        return false;
    }
    /* one contiguous stretch: the new rows join the old ones, or replace them */
    if (self->end_n <= self->first_n || na > self->end_n || nb < self->first_n) {
        self->first_n = na;
        self->end_n = nb;
    } else {
        if (na < self->first_n) {
            self->first_n = na;
        }
        if (nb > self->end_n) {
            self->end_n = nb;
        }
    }
    if (self->end_n - self->first_n > FW_PREVIEW_BUF) {
        self->first_n = self->end_n - FW_PREVIEW_BUF;
    }
    self->frames++;
    return true;
}

bool fw_preview_covers(const fw_preview_t *self, int64_t n)
{
    const fw_preview_gains_t *g = self->gains;
    return g != NULL && self->first_n <= n &&
           self->end_n > n + (int64_t)(g->n_taps - 1) * (int64_t)g->tap_step;
}

void fw_preview_step(fw_preview_t *self, int64_t utime, float *out)
{
    const fw_preview_gains_t *g = self->gains;
    const int64_t n = sample_of(utime);
    float step;
    unsigned a;
    if (g == NULL) {
        return;
    }
    for (a = 0; a < g->nu; a++) {
        out[a] = 0.0f;
    }
    self->now_n = n;
    if (self->first_n < n && self->end_n > n) {
        self->first_n = n; /* the road behind the wheel is done with */
    }
    step = FW_DT_S / g->fade_s;
    if (fw_preview_covers(self, n)) {
        self->alpha = (self->alpha + step < 1.0f) ? self->alpha + step : 1.0f;
    } else {
        self->alpha = (self->alpha - step > 0.0f) ? self->alpha - step : 0.0f;
    }
    if (self->alpha <= 0.0f || self->end_n <= n || self->first_n > n) {
        /* nothing ahead (alpha has faded out before the buffer ran dry: fade_s < horizon) */
        return;
    }
    {
        const int64_t last = self->end_n - 1;
        const float *gi = g->g;
        for (a = 0; a < g->nu; a++, gi += g->n_taps) {
            float acc = 0.0f;
            int64_t m = n;
            unsigned i;
            for (i = 0; i < g->n_taps; i++, m += g->tap_step) {
                acc += gi[i] * self->buf[(m <= last ? m : last) & MASK];
            }
            out[a] = self->alpha * acc;
        }
    }
}
