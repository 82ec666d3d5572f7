/* Road preview feedforward (firmware/core/preview.h): perfect preview of a known sine through the
 * buffer (a tap i tap_step samples ahead gives the road that much later), the sensor's latency,
 * the frame fusion's noise reduction, and the fallback: invalid frames fade the feedforward out
 * and back in without a step. The wheelbase preview: a known estimator's output written a
 * wheelbase ahead, read back by the taps (the rear axle's feedforward), its checks. A frame with
 * a NaN height is refused and stops what was left of the previous one (no NaN reaches the
 * feedforward). */
#include <math.h>
#include <string.h>

#include "test_common.h"
#include "preview.h"
#include "fixture_gains.h"

#define PI_F 3.14159265358979f

static const float V = 20.0f;    /* [m/s] */
static const float A = 0.01f;    /* [m] sine amplitude */
static const float F = 2.0f;     /* [Hz] at V: wavelength 10 m */

/* The road under the front wheel at time t [s]: r = A sin(2 pi F t). */
static float road_at(double t)
{
    return A * (float)sin(2.0 * 3.14159265358979 * F * t);
}

/* A frame published at sample k: 61 points 5 cm apart from the wheel, measured latency_us earlier. */
static void make_frame(fw_preview_frame_t *f, int64_t k, int64_t latency_us, int8_t valid, double noise,
                       test_rng_t *rng)
{
    int j;
    memset(f, 0, sizeof(*f));
    f->utime = k * FW_PERIOD_US;
    f->measured_utime = f->utime - latency_us;
    f->valid = valid;
    f->speed_mps = V;
    f->start_m = 0.0f;
    f->spacing_m = 0.05f;
    f->n_tracks = 1;
    f->n_points = 61;
    for (j = 0; j < 61; j++) {
        const double t = (double)f->measured_utime * 1e-6 + 0.05 * j / (double)V;
        f->height[0][j] = valid ? road_at(t) + (float)(noise > 0 ? test_rng_symmetric(rng, noise * sqrt(3.0)) : 0.0)
                                : 0.0f;
    }
}

static float g_one[21];

static fw_preview_gains_t one_tap(unsigned i)
{
    fw_preview_gains_t g;
    memset(&g, 0, sizeof(g)); /* the sensor's preview: no wheelbase estimator */
    memset(g_one, 0, sizeof(g_one));
    g_one[i] = 1.0f;
    g.design = "fixture";
    g.input_hash = "";
    g.nu = 1;
    g.n_taps = 21;
    g.tap_step = 5;
    g.g = g_one;
    g.track = 0;
    g.blend = 1.0f;
    g.fade_s = 0.05f;
    return g;
}

/* Runs frames every 10 samples and steps; checks ff = r(t_k + tap * 5 ms) once faded in. */
static void check_tap(unsigned tap, int64_t latency_us)
{
    fw_preview_gains_t g = one_tap(tap);
    fw_preview_t p;
    fw_preview_frame_t fr;
    int64_t k;
    double worst = 0.0;
    fw_preview_init(&p, &g);
    for (k = 0; k < 2000; k++) {
        float ff[FW_MAX_NU];
        if (k % 10 == 0) {
            make_frame(&fr, k, latency_us, 1, 0.0, NULL);
            assert_true(fw_preview_on_frame(&p, &fr));
        }
        fw_preview_step(&p, k * FW_PERIOD_US, ff);
        if (k > 200) {
            const double want = road_at((double)k * 1e-3 + tap * 0.005);
            assert_true(p.alpha == 1.0f);
            worst = fmax(worst, fabs(ff[0] - want));
        }
    }
    /* linear interpolation between points 5 cm apart on a 10 m wave: error <= A (2 pi dx / L)^2 / 8 */
    if (!(worst < 2e-6 + A * 0.0394 * 0.0394 / 8.0 * 1.2)) {
        fail_msg("tap %u, latency %lld us: |ff - r(t + %g s)| up to %g m", tap, (long long)latency_us, tap * 0.005,
                 worst);
    }
}

static void test_perfect_preview_of_a_sine(void **state)
{
    (void)state;
    check_tap(0, 0);   /* the road under the wheel now */
    check_tap(4, 0);   /* 20 ms ahead */
    check_tap(20, 0);  /* the end of the horizon: 100 ms ahead */
    check_tap(20, 30000); /* measured 30 ms before publication: still 100 ms ahead of now */
}

static void test_fusion_reduces_noise(void **state)
{
    fw_preview_gains_t g = one_tap(10);
    fw_preview_t p;
    fw_preview_frame_t fr;
    test_rng_t rng = {0x9E3779B97F4A7C15ULL};
    const double sigma = 0.003;
    double sum2 = 0.0;
    long n = 0;
    int64_t k;
    (void)state;
    g.blend = 0.3f;
    fw_preview_init(&p, &g);
    for (k = 0; k < 20000; k++) {
        float ff[FW_MAX_NU];
        if (k % 10 == 0) {
            make_frame(&fr, k, 0, 1, sigma, &rng);
            fw_preview_on_frame(&p, &fr);
        }
        fw_preview_step(&p, k * FW_PERIOD_US, ff);
        if (k > 500) {
            const double e = ff[0] - road_at((double)k * 1e-3 + 0.05);
            sum2 += e * e;
            n++;
        }
    }
    {
        /* a point 50 ms ahead has been fused from 10 frames (it entered the view 150 ms ahead;
         * weight 1, then 0.3 each: 0.1775 sigma^2 against the stationary 0.3 / 1.7 = 0.1765), and
         * the linear interpolation between two independent points at a uniform fraction w keeps
         * E[(1 - w)^2 + w^2] = 2/3 of that: rms sqrt(0.1775 * 2 / 3) sigma = 0.344 sigma (one frame
         * alone: 0.816 sigma) */
        const double rms = sqrt(sum2 / (double)n);
        if (!(rms < 0.38 * sigma && rms > 0.31 * sigma)) {
            fail_msg("fused height error rms %g m, sigma %g m", rms, sigma);
        }
    }
}

static void test_dropout_fades_without_a_step(void **state)
{
    fw_preview_gains_t g = one_tap(20);
    fw_preview_t p;
    fw_preview_frame_t fr;
    int64_t k;
    float prev = 0.0f, max_jump = 0.0f;
    int64_t zero_from = -1, full_again = -1;
    (void)state;
    fw_preview_init(&p, &g);
    for (k = 0; k < 3000; k++) {
        float ff[FW_MAX_NU];
        const int8_t valid = (k >= 1000 && k < 1500) ? 0 : 1; /* 0.5 s dropout */
        if (k % 10 == 0) {
            make_frame(&fr, k, 0, valid, 0.0, NULL);
            assert_true(fw_preview_on_frame(&p, &fr) == (valid != 0));
        }
        fw_preview_step(&p, k * FW_PERIOD_US, ff);
        if (k > 0 && fabsf(ff[0] - prev) > max_jump) {
            max_jump = fabsf(ff[0] - prev);
        }
        if (k >= 1000 && zero_from < 0 && p.alpha == 0.0f) {
            zero_from = k;
        }
        if (k >= 1500 && full_again < 0 && p.alpha == 1.0f) {
            full_again = k;
        }
        if (k >= 1000 && k < 1500 && zero_from >= 0) {
            assert_true(ff[0] == 0.0f);
        }
        prev = ff[0];
    }
    /* the buffer covered 150 ms at the last valid frame (k = 990): the horizon (100 ms) runs out at
     * k = 1050, then alpha falls in 50 ms: zero from k = 1100 */
    assert_true(zero_from >= 1040 && zero_from <= 1110);
    assert_true(full_again >= 1500 && full_again <= 1560);
    /* per step: the sine's own change (A 2 pi F dt = 1.3e-4 m) plus the fade (A dt / fade_s = 2e-4 m) */
    if (!(max_jump < 1.1f * (A * 2.0f * PI_F * F * 1e-3f + A * 1e-3f / 0.05f))) {
        fail_msg("largest step of the feedforward %g m", (double)max_jump);
    }
    assert_int_equal(p.frames_invalid, 50);
}

static void test_app_adds_the_feedforward_to_the_feedback(void **state)
{
    static float gains[1] = {1000.0f}; /* [N/m] on the road under the wheel */
    fw_preview_gains_t g = one_tap(0);
    fw_app_t with, without;
    fw_preview_frame_t fr;
    int64_t k;
    (void)state;
    g.n_taps = 1;
    g.g = gains;
    assert_true(fw_app_init(&with, &fixture_force_gains));
    assert_true(fw_app_init(&without, &fixture_force_gains));
    g.nu = (uint8_t)(fixture_force_gains.nu + 1);
    assert_non_null(fw_app_set_preview(&with, &g)); /* nu differs: refused, no preview */
    assert_null(with.preview.gains);
    g.nu = fixture_force_gains.nu;
    if (g.nu != 1) {
        skip();
    }
    assert_null(fw_app_set_preview(&with, &g));
    for (k = 0; k < 300; k++) {
        fw_sample_t s = make_sample(k, fixture_force_gains.ny, 0.1f, 0.001f);
        fw_command_t c1, c2;
        s.utime = k * FW_PERIOD_US;
        if (k % 10 == 0) {
            make_frame(&fr, k, 0, 1, 0.0, NULL);
            fw_app_on_preview(&with, &fr);
        }
        assert_true(fw_app_on_sample(&with, &s, &c1));
        assert_true(fw_app_on_sample(&without, &s, &c2));
        if (k > 100) {
            const float want = c2.force[0] + 1000.0f * road_at((double)k * 1e-3);
            assert_true(fabsf(c1.force[0] - want) < 1e-3f * (1.0f + fabsf(want)));
        }
    }
}


/* Wheelbase preview with a one-state estimator r_hat_k = y_k + 0.5 u_k-1 (A = 0, B = [1, 0.5],
 * c = 1), delay 20 samples, taps at 0, 10 and 20 samples: once faded in, the feedforward is
 * r_hat(k - 20) + 10 r_hat(k - 10) + 100 r_hat(k); frames are ignored; a non-finite estimate
 * forgets the road (the output stays finite and fades in again). */
static void test_wheelbase_preview_reads_the_estimate_a_wheelbase_later(void **state)
{
    static const float taps[3] = {1.0f, 10.0f, 100.0f};
    static const float eA[1] = {0.0f}, eB[2] = {1.0f, 0.5f}, ec[1] = {1.0f};
    static float rhat[400];
    fw_preview_gains_t g = one_tap(0);
    fw_preview_t p;
    fw_preview_frame_t fr;
    float out[1], u = 0.0f;
    int64_t k;
    (void)state;
    g.n_taps = 3;
    g.tap_step = 10;
    g.g = taps;
    g.delay = 20;
    g.n_est = 1;
    g.n_est_in = 2;
    g.est_A = eA;
    g.est_B = eB;
    g.est_c = ec;
    assert_null(fw_preview_check(&g, 1, 1));
    assert_non_null(fw_preview_check(&g, 1, 2)); /* inputs: ny + nu */
    g.delay = 19;
    assert_non_null(fw_preview_check(&g, 1, 1)); /* the last tap would need the future */
    g.delay = 20;
    fw_preview_init(&p, &g);
    make_frame(&fr, 0, 0, 1, 0.0, NULL);
    assert_false(fw_preview_on_frame(&p, &fr)); /* no sensor: frames ignored */
    for (k = 0; k < 400; k++) {
        const float y = 0.01f * sinf(0.05f * (float)k);
        rhat[k] = y + 0.5f * u;
        fw_preview_measure(&p, k * FW_PERIOD_US, &y);
        fw_preview_step(&p, k * FW_PERIOD_US, out);
        if (k < 20) {
            assert_true(out[0] == 0.0f); /* the rear axle's road is not known yet */
        }
        if (k >= 20 + 60 && k < 300) { /* covered from k = 20, faded in 50 ms later */
            const float want = rhat[k - 20] + 10.0f * rhat[k - 10] + 100.0f * rhat[k];
            assert_true(p.alpha == 1.0f);
            assert_true(fabsf(out[0] - want) < 1e-5f);
        }
        u = 0.001f * (float)(k % 7); /* [N] the command "sent" this period */
        fw_preview_applied(&p, &u);
        if (k == 300) {
            const float bad = NAN;
            fw_preview_measure(&p, (k + 1) * FW_PERIOD_US, &bad);
            assert_true(p.alpha == 0.0f);
            k++; /* that sample's measurement is done */
            rhat[k] = 0.0f;
            fw_preview_step(&p, k * FW_PERIOD_US, out);
            assert_true(out[0] == 0.0f);
        }
        if (k > 301 && k < 301 + 20) {
            assert_true(out[0] == 0.0f); /* a wheelbase of road to estimate again */
        }
    }
    assert_true(p.alpha > 0.0f); /* back after the gap */
}

/* Frames every 10 samples, every third with a NaN height: refused (counted), and the buffer and
 * the feedforward stay finite (the refused frame's copy stops the previous frame's resampling). */
static void test_a_nan_frame_never_reaches_the_feedforward(void **state)
{
    fw_preview_gains_t g = one_tap(10);
    fw_preview_t p;
    fw_preview_frame_t fr;
    float out[1];
    int64_t k;
    (void)state;
    fw_preview_init(&p, &g);
    for (k = 0; k < 3000; k++) {
        if (k % 10 == 0) {
            make_frame(&fr, k, 0, 1, 0.0, NULL);
            if ((k / 10) % 3 == 2) {
                fr.height[0][40] = NAN;
                assert_false(fw_preview_on_frame(&p, &fr));
            } else {
                assert_true(fw_preview_on_frame(&p, &fr));
            }
        }
        fw_preview_step(&p, k * FW_PERIOD_US, out);
        assert_true(isfinite(out[0]));
    }
    assert_int_equal(p.frames_invalid, 100);
    assert_true(p.alpha > 0.0f); /* the valid frames keep the horizon covered */
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_perfect_preview_of_a_sine),
        cmocka_unit_test(test_fusion_reduces_noise),
        cmocka_unit_test(test_dropout_fades_without_a_step),
        cmocka_unit_test(test_app_adds_the_feedforward_to_the_feedback),
        cmocka_unit_test(test_wheelbase_preview_reads_the_estimate_a_wheelbase_later),
        cmocka_unit_test(test_a_nan_frame_never_reaches_the_feedforward),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
