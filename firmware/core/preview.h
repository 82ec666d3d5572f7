/* Road preview feedforward (docs/DESIGN_NOTES.md "Preview control"): a bounded buffer of the
 * road height the front wheel will meet, filled from ROAD_PREVIEW frames, and an FIR feedforward
 * over it added to the robust feedback:
 *
 *     u_ff[a](k) = alpha(k) * sum_i g[a][i] r(k + i * tap_step)      [N]
 *
 * r(n) [m] the estimated road under the front wheel at sample n (the buffer), g the gains of the
 * host's H2 preview synthesis (synthesis/preview.py, generated into <design>_gains.h). alpha
 * fades between 0 and 1 at 1 / fade_s per second: to 1 while the buffer covers the whole preview
 * horizon, to 0 when it does not (a dropout, lost or invalid frames, start-up), so the force never
 * steps. While fading out, taps past the buffer's end use its last height (held).
 *
 * A frame (valid, speed > 0) is copied when it arrives and resampled by the following steps,
 * FW_PREVIEW_CHUNK samples each (bounded work per step), onto the sample grid: the wheel meets the frame's
 * point at distance d (start_m + j spacing_m) at measured_utime + d / speed; each sample time n
 * between the frame's nearest and farthest point gets the height linearly interpolated between
 * points, fused with the buffer's earlier estimate of the same sample: the mean of the frames
 * that saw it (r <- r + (h - r) / (c + 1), c frames so far), from 1 / blend frames on an
 * exponential average r <- r + blend (h - r) (independent noise of variance s^2 leaves s^2 / c,
 * then blend / (2 - blend) s^2; each new frame moves an entry by a shrinking share, so the
 * feedforward does not jump at every frame).
 *
 * Wheelbase preview (delay > 0, no sensor; docs/DESIGN_NOTES.md "Wheelbase preview"): the buffer
 * follows the rear axle's road, which is the front axle's a wheelbase (delay samples) later; each
 * step a linear estimator of the front road, x_k = A x_k-1 + B v_k, r_hat = c . x_k with
 * v = [y_k; u_k-1] (the measurements and the previous period's force commands), writes
 * r_hat into sample n + delay. ROAD_PREVIEW frames are then ignored.
 * Portable C99, no heap; FW_PREVIEW_BUF samples of road (a power of two). */
#ifndef DAMPERCTL_PREVIEW_H
#define DAMPERCTL_PREVIEW_H

#include <stdbool.h>
#include <stdint.h>

#include "fw_config.h"

#ifdef __cplusplus
extern "C" {
#endif

#define FW_PREVIEW_BUF 256       /* [samples] road held ahead (0.256 s at 1 kHz) */
#define FW_PREVIEW_MAX_TAPS 64   /* feedforward taps per actuator */
#define FW_PREVIEW_MAX_TRACKS 2  /* = road_preview_t.height */
#define FW_PREVIEW_MAX_POINTS 64 /* = road_preview_t.height */
/* samples of a taken frame resampled per step: 160 between 100 Hz frames at 1 kHz (a 3 m view at
 * 20 m/s is 150), and no step does a whole frame */
#define FW_PREVIEW_CHUNK 16
#define FW_PREVIEW_MEAN_MAX 8 /* frames averaged at most before the exponential fusion */
#define FW_PREVIEW_MAX_EST 24 /* states of the wheelbase preview's road estimator */

typedef struct {
    const char *design; /* the fw_gains_t (design name) whose feedback this adds to */
    const char *input_hash;
    uint8_t nu;        /* actuators (= the design's nu) */
    uint8_t n_taps;    /* 1..FW_PREVIEW_MAX_TAPS */
    uint16_t tap_step; /* [samples] between taps; (n_taps - 1) tap_step < FW_PREVIEW_BUF */
    const float *g;    /* [N/m] nu x n_taps, row-major */
    uint8_t track;     /* road_preview_t track the buffer follows (0: one track, or left) */
    float blend;       /* (0, 1] weight of a new frame's height */
    float fade_s;      /* [s] > 0, fade time of alpha */
    /* wheelbase preview: [samples] from the front axle to the rear (0: the ROAD_PREVIEW sensor) */
    uint16_t delay;
    uint8_t n_est;      /* estimator states, 1..FW_PREVIEW_MAX_EST (0 with the sensor) */
    uint8_t n_est_in;   /* its inputs: the design's ny + nu */
    const float *est_A; /* n_est x n_est, row-major */
    const float *est_B; /* n_est x n_est_in, row-major */
    const float *est_c; /* n_est: r_hat [m] */
} fw_preview_gains_t;

/* One decoded ROAD_PREVIEW frame (lcmtypes/road_preview_t.lcm). */
typedef struct {
    int64_t utime;          /* [us] */
    int64_t measured_utime; /* [us] */
    int8_t valid;
    float speed_mps; /* [m/s] */
    float start_m;   /* [m] */
    float spacing_m; /* [m] */
    int8_t n_tracks;
    int8_t n_points;
    float height[FW_PREVIEW_MAX_TRACKS][FW_PREVIEW_MAX_POINTS]; /* [m] */
} fw_preview_frame_t;

typedef struct {
    const fw_preview_gains_t *gains; /* NULL: no preview (the feedforward is 0) */
    float buf[FW_PREVIEW_BUF];       /* [m] r(n) at index n & (FW_PREVIEW_BUF - 1) */
    uint8_t seen[FW_PREVIEW_BUF];    /* frames fused into each entry (up to seen_max) */
    uint8_t
        seen_max; /* min(1 / blend, FW_PREVIEW_MEAN_MAX): frames averaged before the weight is blend */
    /* a new frame's weight after c frames: 1 / (c + 1), then blend (from seen_max) */
    float weight[FW_PREVIEW_MEAN_MAX + 1];
    int64_t first_n, end_n; /* samples [first_n, end_n) hold estimates (empty: end <= first) */
    int64_t now_n;          /* the latest sample stepped (-1 before the first) */
    int64_t now_us;         /* [us] now_n * FW_PERIOD_US (no 64-bit division near it) */
    float alpha;            /* [-] feedforward weight, 0..1 */
    int32_t frames, frames_invalid;         /* frames taken; frames that were invalid or unusable */
    float pending_h[FW_PREVIEW_MAX_POINTS]; /* [m] the taken frame's track, being resampled */
    int64_t pending_n;                      /* the next sample to resample */
    float pending_u, pending_du;     /* its point index (fractional) and the increment a sample */
    int pending_np;                  /* points of the taken frame */
    int pending_left;                /* samples left to resample (0: none pending) */
    float est_x[FW_PREVIEW_MAX_EST]; /* wheelbase: the road estimator's state */
    float u_prev[FW_MAX_NU];         /* [N] wheelbase: the force commands of the last period */
} fw_preview_t;

/* Generated table of every design's preview gains (firmware/gen/fw_designs.c). */
extern const fw_preview_gains_t *const fw_previews[];
extern const unsigned fw_n_previews;

/* Why these gains cannot run (NULL when they can); nu, ny: the feedback design's. */
const char *fw_preview_check(const fw_preview_gains_t *g, uint8_t nu, uint8_t ny);
void fw_preview_init(fw_preview_t *self, const fw_preview_gains_t *gains);
/* Forget the road (alpha 0): the feedforward fades in again once the buffer is full. */
void fw_preview_reset(fw_preview_t *self);
/* Takes one frame (copies its track; the steps resample it into the buffer, a newer frame
 * replaces what is left of it); false (counted) when invalid or unusable. */
bool fw_preview_on_frame(fw_preview_t *self, const fw_preview_frame_t *frame);
/* The feedforward at sample time utime [us]: out[0..nu) [N] (0 without gains). Advances alpha. */
void fw_preview_step(fw_preview_t *self, int64_t utime, float *out);
/* Wheelbase preview (delay > 0): one estimator step with the sample's measurements y[0..ny) at
 * utime [us] and the commands of fw_preview_applied, into the buffer at sample n + delay. A
 * non-finite estimate forgets the road (fw_preview_reset). No effect with the sensor. */
void fw_preview_measure(fw_preview_t *self, int64_t utime, const float *y);
/* The force commands [N] sent this period (the estimator's known input of the next step). */
void fw_preview_applied(fw_preview_t *self, const float *force);
/* True while the buffer covers the preview horizon of sample n. */
bool fw_preview_covers(const fw_preview_t *self, int64_t n);

#ifdef __cplusplus
}
#endif

#endif
