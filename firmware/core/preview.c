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
        self->seen_max =
            (uint8_t)((m < (float)FW_PREVIEW_MEAN_MAX) ? m : (float)FW_PREVIEW_MEAN_MAX);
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

/* 1 / (c + 1): the weight of the (c + 1)-th frame in a mean */
static const float RECIP[FW_PREVIEW_MEAN_MAX] = {1.0f, 0.5f,         0.333333333f, 0.25f,
                                                 0.2f, 0.166666667f, 0.142857143f, 0.125f};

/* Resamples up to FW_PREVIEW_CHUNK samples of the pending frame into the buffer (oldest first).
 * Works on locals (the buffer stores cannot alias them), written back at the end. */
static void take_pending(fw_preview_t *self)
{
    const float blend = self->gains->blend;
    const float last_u = (float)(self->pending_np - 1);
    const int jmax = self->pending_np - 2;
    const uint8_t smax = self->seen_max;
    const float *h = self->pending_h;
    const float du = self->pending_du;
    float *buf = self->buf;
    uint8_t *seen = self->seen;
    int64_t n = self->pending_n, first = self->first_n, end = self->end_n;
    float u = self->pending_u;
    int left = self->pending_left;
    int k = (left < FW_PREVIEW_CHUNK) ? left : FW_PREVIEW_CHUNK;
    for (; k > 0; k--) {
        if (u > last_u) {
            left = 0; /* past the farthest point */
            break;
        }
        if (u >= 0.0f) { /* else nearer than the sensor's nearest point */
            int j = (int)u;
            const unsigned i = (unsigned)(n & MASK);
            float w, v;
            j = (j > jmax) ? jmax : j;
            w = u - (float)j;
            v = h[j] + w * (h[j + 1] - h[j]);
            /* one contiguous stretch [first, end): fuse inside it, extend it, or start anew */
            if (n >= first && n < end) {
                /* the mean of the frames that saw this sample's road, then (from 1 / blend
                 * frames on) an exponential average with weight blend */
                const uint8_t c = seen[i];
                const bool mean = c < smax;
                buf[i] += (mean ? RECIP[c] : blend) * (v - buf[i]);
                seen[i] = mean ? (uint8_t)(c + 1u) : c;
            } else {
                buf[i] = v;
                seen[i] = 1u;
                if (!(n == end && end > first)) {
                    first = n;
                }
                end = n + 1;
            }
        }
        n++;
        u += du;
        left--;
    }
    if (end - first > FW_PREVIEW_BUF) {
        first = end - FW_PREVIEW_BUF;
    }
    self->pending_n = n;
    self->pending_u = u;
    self->pending_left = left;
    self->first_n = first;
    self->end_n = end;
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
