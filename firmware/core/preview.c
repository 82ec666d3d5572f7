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
    memset(self->seen, 0, sizeof(self->seen));
    self->first_n = 0;
    self->end_n = 0;
    self->alpha = 0.0f;
    self->pending_left = 0;
}

void fw_preview_init(fw_preview_t *self, const fw_preview_gains_t *gains)
{
    self->gains = gains;
    self->seen_max = 1u;
    if (gains != NULL && gains->blend > 0.0f) {
        const float m = 1.0f / gains->blend; /* frames averaged before the weight is blend */
        self->seen_max = (uint8_t)((m < 250.0f) ? m : 250.0f);
    }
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
    int64_t n0;
    float t_meas;
    int np, j;
    if (g == NULL) {
        return false;
    }
    np = (f->n_points < 0) ? 0 : (int)(unsigned char)f->n_points;
    if (!f->valid || g->track >= f->n_tracks || f->n_tracks > FW_PREVIEW_MAX_TRACKS || np < 2 ||
        np > FW_PREVIEW_MAX_POINTS || !(f->speed_mps > 0.1f) || !(f->spacing_m > 0.0f) ||
        !isfinite(f->start_m)) {
        self->frames_invalid++;
        return false;
    }
    for (j = 0; j < np; j++) {
        if (!isfinite(f->height[g->track][j])) {
            self->frames_invalid++;
            return false;
        }
        self->pending_h[j] = f->height[g->track][j];
    }
    /* sample n meets the point u = (speed (t_n - t_meas) - start) / spacing: u grows by du a sample */
    n0 = sample_of(f->utime);
    if (self->now_n + 1 > n0) {
        n0 = self->now_n + 1; /* the samples already stepped are done with */
    }
    {
        const int64_t period_us = FW_PERIOD_US;
        const int64_t rel_us = f->measured_utime - n0 * period_us;
        t_meas = (float)rel_us * 1e-6f; /* [s], relative to sample n0 */
    }
    self->pending_n = n0;
    self->pending_u = (f->speed_mps * -t_meas - f->start_m) / f->spacing_m;
    self->pending_du = f->speed_mps * FW_DT_S / f->spacing_m;
    self->pending_np = np;
    self->pending_left = FW_PREVIEW_BUF;
    self->frames++;
    return true;
}

/* Resamples up to FW_PREVIEW_CHUNK samples of the pending frame into the buffer (oldest first). */
static void take_pending(fw_preview_t *self)
{
    const float blend = self->gains->blend;
    const float last_u = (float)(self->pending_np - 1);
    int k;
    for (k = 0; k < FW_PREVIEW_CHUNK && self->pending_left > 0; k++) {
        const int64_t n = self->pending_n;
        const float u = self->pending_u;
        int j;
        float w, v;
        if (u > last_u) {
            self->pending_left = 0; /* past the farthest point */
            break;
        }
        self->pending_n++;
        self->pending_u += self->pending_du;
        self->pending_left--;
        if (u < 0.0f) {
            continue; /* nearer than the sensor's nearest point */
        }
        j = (int)u;
        if (j > self->pending_np - 2) {
            j = self->pending_np - 2;
        }
        w = u - (float)j;
        v = self->pending_h[j] + w * (self->pending_h[j + 1] - self->pending_h[j]);
        /* one contiguous stretch [first_n, end_n): extend it, fuse inside it, or start anew */
        if (n >= self->first_n && n < self->end_n) {
            /* the mean of the frames that saw this sample's road, then (from 1 / blend frames
             * on) an exponential average with weight blend */
            float *r = &self->buf[n & MASK];
            const uint8_t c = self->seen[n & MASK];
            const float wn = (c < self->seen_max) ? 1.0f / (float)(c + 1u) : blend;
            *r += wn * (v - *r);
            if (c < self->seen_max) {
                self->seen[n & MASK] = (uint8_t)(c + 1u);
            }
        } else {
            self->buf[n & MASK] = v;
            self->seen[n & MASK] = 1u;
            if (n == self->end_n && self->end_n > self->first_n) {
                self->end_n = n + 1;
            } else {
                self->first_n = n;
                self->end_n = n + 1;
            }
        }
        if (self->end_n - self->first_n > FW_PREVIEW_BUF) {
            self->first_n = self->end_n - FW_PREVIEW_BUF;
        }
    }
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
    if (self->pending_left > 0) {
        take_pending(self);
    }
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
