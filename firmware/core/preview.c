#include "preview.h"

#include <math.h>
#include <stddef.h>
#include <string.h>

#define MASK (FW_PREVIEW_BUF - 1)

#if (FW_PREVIEW_BUF & (FW_PREVIEW_BUF - 1)) != 0
#error "FW_PREVIEW_BUF must be a power of two"
#endif

const char *fw_preview_check(const fw_preview_gains_t *g, uint8_t nu, uint8_t ny)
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
    if (g->delay > 0) {
        if (g->n_est == 0 || g->n_est > FW_PREVIEW_MAX_EST || g->n_est_in != ny + nu ||
            g->est_A == NULL || g->est_B == NULL || g->est_c == NULL) {
            return "preview: wheelbase estimator size or inputs differ from the design's";
        }
        if (g->delay >= FW_PREVIEW_BUF || (unsigned)(g->n_taps - 1) * g->tap_step > g->delay) {
            return "preview: wheelbase taps reach past the front axle's estimate";
        }
        for (i = 0; i < (unsigned)g->n_est * (g->n_est + g->n_est_in + 1u); i++) {
            const float v = (i < (unsigned)g->n_est * g->n_est) ? g->est_A[i]
                            : (i < (unsigned)g->n_est * (g->n_est + g->n_est_in))
                                ? g->est_B[i - (unsigned)g->n_est * g->n_est]
                                : g->est_c[i - (unsigned)g->n_est * (g->n_est + g->n_est_in)];
            if (!isfinite(v)) {
                return "preview: estimator not finite";
            }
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
    memset(self->est_x, 0, sizeof(self->est_x));
}

/* 1 / (c + 1): the weight of the (c + 1)-th frame in a mean */
static const float RECIP[FW_PREVIEW_MEAN_MAX] = {1.0f, 0.5f,         0.333333333f, 0.25f,
                                                 0.2f, 0.166666667f, 0.142857143f, 0.125f};

void fw_preview_init(fw_preview_t *self, const fw_preview_gains_t *gains)
{
    self->gains = gains;
    self->seen_max = 1u;
    if (gains != NULL && gains->blend > 0.0f) {
        const float m = 1.0f / gains->blend; /* frames averaged before the weight is blend */
        self->seen_max =
            (uint8_t)((m < (float)FW_PREVIEW_MEAN_MAX) ? m : (float)FW_PREVIEW_MEAN_MAX);
    }
    {
        unsigned c;
        for (c = 0; c <= FW_PREVIEW_MEAN_MAX; c++) {
            self->weight[c] =
                (c < self->seen_max) ? RECIP[c] : (gains != NULL ? gains->blend : 1.0f);
        }
    }
    self->now_n = -1;
    self->now_us = -(int64_t)FW_PERIOD_US;
    self->frames = 0;
    self->frames_invalid = 0;
    memset(self->u_prev, 0, sizeof(self->u_prev));
    fw_preview_reset(self);
}

static int64_t sample_of(int64_t utime)
{
    return (utime >= 0) ? utime / FW_PERIOD_US : -((-utime + FW_PERIOD_US - 1) / FW_PERIOD_US);
}

/* sample_of(utime) for a time at or after the latest step's (the common case: the next step, a
 * frame that has just arrived): floor(utime / P) = now_n + floor((utime - now_n P) / P), one 32-bit
 * division instead of a 64-bit one (a library call on a 32-bit core); any other time: sample_of. */
static int64_t sample_near(const fw_preview_t *self, int64_t utime)
{
    const int64_t d = utime - self->now_us;
    if (d >= 0 && d <= (int64_t)INT32_MAX) {
        return self->now_n + (int64_t)((int32_t)d / (int32_t)FW_PERIOD_US);
    }
    return sample_of(utime);
}

bool fw_preview_on_frame(fw_preview_t *self, const fw_preview_frame_t *f)
{
    const fw_preview_gains_t *g = self->gains;
    int64_t n0;
    float t_meas;
    int np, j;
    if (g == NULL || g->delay > 0) {
        return false; /* no preview, or the wheelbase's (no sensor) */
    }
    np = (f->n_points < 0) ? 0 : (int)(unsigned char)f->n_points;
    if (!f->valid || g->track >= f->n_tracks || f->n_tracks > FW_PREVIEW_MAX_TRACKS || np < 2 ||
        np > FW_PREVIEW_MAX_POINTS || !(f->speed_mps > 0.1f) || !(f->spacing_m > 0.0f) ||
        !isfinite(f->start_m)) {
        self->frames_invalid++;
        return false;
    }
    {
        /* copied, and checked finite by one sum: h * 0 is (+-)0 for a finite height and NaN
         * for an infinite or NaN one, and a NaN stays NaN through the sum (no branch per point;
         * one fused multiply-add a point where the core contracts, firmware/target) */
        const float *src = f->height[g->track];
        float *dst = self->pending_h;
        float bad = 0.0f;
        for (j = 0; j + 8 <= np; j += 8) { /* by eight: the loop's own work amortised */
            const float a0 = src[j], a1 = src[j + 1], a2 = src[j + 2], a3 = src[j + 3];
            const float a4 = src[j + 4], a5 = src[j + 5], a6 = src[j + 6], a7 = src[j + 7];
            dst[j] = a0;
            dst[j + 1] = a1;
            dst[j + 2] = a2;
            dst[j + 3] = a3;
            dst[j + 4] = a4;
            dst[j + 5] = a5;
            dst[j + 6] = a6;
            dst[j + 7] = a7;
            bad += a0 * 0.0f;
            bad += a1 * 0.0f;
            bad += a2 * 0.0f;
            bad += a3 * 0.0f;
            bad += a4 * 0.0f;
            bad += a5 * 0.0f;
            bad += a6 * 0.0f;
            bad += a7 * 0.0f;
        }
        for (; j < np; j++) {
            const float a = src[j];
            dst[j] = a;
            bad += a * 0.0f;
        }
        if (!(bad == 0.0f)) {
            /* the copy has overwritten what was left of the previous frame: that stops too */
            self->pending_left = 0;
            self->frames_invalid++;
            return false;
        }
    }
    /* sample n meets the point u = (speed (t_n - t_meas) - start) / spacing: u grows by du a sample */
    n0 = sample_near(self, f->utime);
    if (self->now_n + 1 > n0) {
        n0 = self->now_n + 1; /* the samples already stepped are done with */
    }
    {
        const int64_t period_us = FW_PERIOD_US;
        const int64_t rel_us = f->measured_utime - n0 * period_us;
        /* [s], relative to sample n0 (a 32-bit conversion when it fits, as it does) */
        t_meas = (rel_us >= INT32_MIN && rel_us <= INT32_MAX) ? (float)(int32_t)rel_us * 1e-6f
                                                              : (float)rel_us * 1e-6f;
    }
    self->pending_n = n0;
    self->pending_u = (f->speed_mps * -t_meas - f->start_m) / f->spacing_m;
    self->pending_du = f->speed_mps * FW_DT_S / f->spacing_m;
    if (!isfinite(self->pending_u) || !isfinite(self->pending_du)) {
        self->pending_left = 0; /* absurd speed or spacing: an unusable frame */
        self->frames_invalid++;
        return false;
    }
    self->pending_np = np;
    self->pending_left = FW_PREVIEW_BUF;
    self->frames++;
    return true;
}

/* Resamples up to FW_PREVIEW_CHUNK samples of the pending frame into the buffer (oldest first).
 * Works on locals (the buffer stores cannot alias them), written back at the end; the stretch
 * [first, end) is followed in 32 bits relative to first (it spans at most FW_PREVIEW_BUF
 * samples), so no 64-bit compare runs per sample. */
static void take_pending(fw_preview_t *self)
{
    const float last_u = (float)(self->pending_np - 1);
    const int jmax = self->pending_np - 2;
    const unsigned smax = self->seen_max;
    const float *h = self->pending_h;
    const float *wt = self->weight;
    const float du = self->pending_du;
    float *buf = self->buf;
    uint8_t *seen = self->seen;
    const int64_t n0 = self->pending_n;
    /* rel: sample n - first, len: end - first (0: empty). A chunk is FW_PREVIEW_CHUNK samples:
     * from more than FW_PREVIEW_BUF samples away n cannot reach the stretch (at most that long)
     * within it, so such a distance is clamped to one (the same decisions, in 32 bits). */
    const int64_t rel0 = n0 - self->first_n, len0 = self->end_n - self->first_n;
    const int32_t far = FW_PREVIEW_BUF + FW_PREVIEW_CHUNK + 1;
    int32_t len = (len0 > 0) ? (int32_t)len0 : 0;
    int32_t rel = (rel0 > far) ? far : (rel0 < -far) ? -far - FW_PREVIEW_CHUNK : (int32_t)rel0;
    int32_t restart = -1; /* the chunk's sample that started a new stretch (-1: none) */
    unsigned idx = (unsigned)(n0 & MASK);
    float u = self->pending_u;
    int left = self->pending_left;
    const int k = (left < FW_PREVIEW_CHUNK) ? left : FW_PREVIEW_CHUNK;
    int done = 0;
    /* samples nearer than the sensor's nearest point (u < 0: only at a frame's start, u grows) */
    for (; done < k && u < 0.0f; done++) {
        rel++;
        idx = (idx + 1u) & MASK;
        u += du;
    }
    for (; done < k; done++) {
        if (u > last_u) {
            left = 0; /* past the farthest point */
            break;
        }
        {
            int j = (int)u;
            float w, v;
            j = (j > jmax) ? jmax : j;
            w = u - (float)j;
            v = h[j] + w * (h[j + 1] - h[j]);
            /* one contiguous stretch [first, end): fuse inside it, extend it, or start anew */
            if ((uint32_t)rel < (uint32_t)len) { /* 0 <= rel < len */
                /* the mean of the frames that saw this sample's road, then (from 1 / blend
                 * frames on) an exponential average with weight blend (weight[seen_max]) */
                const unsigned c = seen[idx];
                buf[idx] += wt[c] * (v - buf[idx]);
                seen[idx] = (uint8_t)(c + (c < smax ? 1u : 0u));
            } else {
                buf[idx] = v;
                seen[idx] = 1u;
                if (!(rel == len && len > 0)) {
                    restart = done; /* a new stretch at this sample */
                    rel = 0;
                }
                len = rel + 1;
            }
        }
        rel++;
        idx = (idx + 1u) & MASK;
        u += du;
    }
    left -= done;
    {
        int64_t first = (restart >= 0) ? n0 + restart : self->first_n;
        if (len > FW_PREVIEW_BUF) {
            first += len - FW_PREVIEW_BUF;
            len = FW_PREVIEW_BUF;
        }
        self->first_n = first;
        self->end_n = first + len;
    }
    self->pending_n = n0 + done;
    self->pending_u = u;
    self->pending_left = (left > 0) ? left : 0;
}

void fw_preview_applied(fw_preview_t *self, const float *force)
{
    unsigned a;
    if (self->gains == NULL) {
        return;
    }
    for (a = 0; a < self->gains->nu; a++) {
        self->u_prev[a] = force[a];
    }
}

void fw_preview_measure(fw_preview_t *self, int64_t utime, const float *y)
{
    const fw_preview_gains_t *g = self->gains;
    float x[FW_PREVIEW_MAX_EST];
    float r = 0.0f;
    unsigned i, j, ny;
    int64_t at;
    if (g == NULL || g->delay == 0) {
        return;
    }
    ny = (unsigned)g->n_est_in - g->nu; /* the design's ny (fw_preview_check) */
    {
        /* x_k = A x_k-1 + B [y_k; u_k-1], r_hat = c . x_k */
        const float *A = g->est_A, *B = g->est_B;
        for (i = 0; i < g->n_est; i++, A += g->n_est, B += g->n_est_in) {
            float s = 0.0f;
            for (j = 0; j < g->n_est; j++) {
                s += A[j] * self->est_x[j];
            }
            for (j = 0; j < ny; j++) {
                s += B[j] * y[j];
            }
            for (j = 0; j < g->nu; j++) {
                s += B[ny + j] * self->u_prev[j];
            }
            x[i] = s;
            r += g->est_c[i] * s;
        }
    }
    if (!isfinite(r)) {
        fw_preview_reset(self); /* alpha 0: the feedforward is already off (NaN never steps it) */
        return;
    }
    memcpy(self->est_x, x, (size_t)g->n_est * sizeof(float));
    at = sample_near(self, utime) + (int64_t)g->delay;
    self->buf[at & MASK] = r;
    if (!(at == self->end_n && self->end_n > self->first_n)) {
        self->first_n = at; /* a new stretch (start-up, or after a gap) */
    }
    self->end_n = at + 1;
    if (self->end_n - self->first_n > FW_PREVIEW_BUF) {
        self->first_n = self->end_n - FW_PREVIEW_BUF;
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
    int64_t n;
    float step;
    unsigned a;
    if (g == NULL) {
        return;
    }
    n = sample_near(self, utime);
    for (a = 0; a < g->nu; a++) {
        out[a] = 0.0f;
    }
    self->now_n = n;
    self->now_us = n * (int64_t)FW_PERIOD_US;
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
        /* the taps inside the buffer (n .. end - 1, at most FW_PREVIEW_BUF samples ahead), then
         * the held last height for the rest: the same sum, in the same order, in 32 bits */
        const int32_t ahead = (int32_t)(self->end_n - 1 - n);
        const unsigned n_in_max = (unsigned)(ahead / (int32_t)g->tap_step) + 1u;
        const unsigned n_in = (n_in_max < g->n_taps) ? n_in_max : g->n_taps;
        const float held = self->buf[(unsigned)((self->end_n - 1) & MASK)];
        const unsigned i0 = (unsigned)(n & MASK), stride = g->tap_step;
        const float *gi = g->g;
        for (a = 0; a < g->nu; a++, gi += g->n_taps) {
            float acc = 0.0f;
            unsigned i, idx = i0;
            for (i = 0; i < n_in; i++, idx = (idx + stride) & MASK) {
                acc += gi[i] * self->buf[idx];
            }
            for (; i < g->n_taps; i++) {
                acc += gi[i] * held;
            }
            out[a] = self->alpha * acc;
        }
    }
}
