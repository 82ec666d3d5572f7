/* ss_controller: float32 step against a double reference, saturation, gain checks. */
#include <float.h>
#include <math.h>
#include <string.h>

#include "test_common.h"
#include "fixture_gains.h"
#include "ss_controller.h"

/* A random design of given size, in static storage (no heap in the tested code either). */
typedef struct {
    float A[FW_MAX_NX * FW_MAX_NX], B[FW_MAX_NX * FW_MAX_NY];
    float C[FW_MAX_NU * FW_MAX_NX], D[FW_MAX_NU * FW_MAX_NY];
    float u_min[FW_MAX_NU], u_max[FW_MAX_NU], y_min[FW_MAX_NY], y_max[FW_MAX_NY];
    fw_gains_t gains;
} random_design_t;

/* A = 0.97 I + off-diagonal coupling with row |sum| <= 0.02, so ||A||_inf <= 0.99:
 * stable with slow poles near 1, like a suspension controller discretized at 1 kHz. */
static void make_random_design(random_design_t *d, unsigned nx, unsigned ny, unsigned nu,
                               test_rng_t *rng)
{
    unsigned i, j;
    memset(d, 0, sizeof(*d));
    for (i = 0; i < nx; i++) {
        double row[FW_MAX_NX], off_sum = 0.0;
        for (j = 0; j < nx; j++) {
            row[j] = (i == j) ? 0.0 : test_rng_symmetric(rng, 1.0);
            off_sum += fabs(row[j]);
        }
        for (j = 0; j < nx; j++) {
            const double off = (off_sum > 0.0) ? 0.02 * row[j] / off_sum : 0.0;
            d->A[i * nx + j] = (float)((i == j) ? 0.97 : off);
        }
        for (j = 0; j < ny; j++) {
            d->B[i * ny + j] = (float)test_rng_symmetric(rng, 1.0);
        }
    }
    for (i = 0; i < nu; i++) {
        for (j = 0; j < nx; j++) {
            d->C[i * nx + j] = (float)test_rng_symmetric(rng, 100.0);
        }
        for (j = 0; j < ny; j++) {
            d->D[i * ny + j] = (float)test_rng_symmetric(rng, 10.0);
        }
        d->u_min[i] = -1e9f; /* wide: this test is about the linear step */
        d->u_max[i] = 1e9f;
    }
    for (j = 0; j < ny; j++) {
        d->y_min[j] = -1e6f;
        d->y_max[j] = 1e6f;
    }
    d->gains.name = "random";
    d->gains.input_hash = "random";
    d->gains.nx = (uint8_t)nx;
    d->gains.ny = (uint8_t)ny;
    d->gains.nu = (uint8_t)nu;
    d->gains.dt = FW_DT_S;
    d->gains.A = d->A;
    d->gains.B = d->B;
    d->gains.C = d->C;
    d->gains.D = d->D;
    d->gains.u_min = d->u_min;
    d->gains.u_max = d->u_max;
    d->gains.y_min = d->y_min;
    d->gains.y_max = d->y_max;
    d->gains.output_kind = FW_OUTPUT_FORCE;
}

static double row_abs_dot(const float *row, const double *v, unsigned n, double v_pad)
{
    double s = 0.0;
    unsigned j;
    for (j = 0; j < n; j++) {
        s += fabs((double)row[j]) * (fabs(v[j]) + v_pad);
    }
    return s;
}

static double inf_norm(const float *M, unsigned rows, unsigned cols)
{
    double best = 0.0;
    unsigned i, j;
    for (i = 0; i < rows; i++) {
        double s = 0.0;
        for (j = 0; j < cols; j++) {
            s += fabs((double)M[i * cols + j]);
        }
        best = (s > best) ? s : best;
    }
    return best;
}

/* Runs the float32 controller and a double reference on the same float gains and the
 * same float inputs, so the only difference is float32 rounding.
 *
 * Tolerance, two checks:
 * 1. Every step, |u_f - u_d| <= a rigorous forward error bound carried along the run
 *    (Higham, inner products: |fl(a.b) - a.b| <= gamma_n |a|.|b|, gamma_n = n u/(1-n u),
 *    u = 2^-24, n = nx + ny terms):
 *      e_x[k+1] <= ||A||_inf e_x[k] + gamma_n max_i (|A_i|.(|x|+e_x) + |B_i|.|y|)
 *      |du[k]|  <= ||C||_inf e_x[k] + gamma_n max_i (|C_i|.(|x|+e_x) + |D_i|.|y|)
 *    The double reference's own error (~1e-16 relative) is covered by a 1e-12 slack.
 * 2. Normwise relative error max|u_f - u_d| / max|u_d| <= 1e-4. With ||A||_inf <= 0.99
 *    the state recursion amplifies per-step rounding (gamma_12 = 7.2e-7 relative) by at most
 *    1 / (1 - 0.99) = 100, so the worst case is ~7e-5 of the output's term magnitude; the
 *    actual error is a random walk, ~1e-6. A real bug (wrong index, a missing term, state
 *    updated before the output) gives errors of order 1. */
static void compare_with_reference(unsigned nx, unsigned ny, unsigned nu, unsigned steps,
                                   uint64_t seed)
{
    static random_design_t design;
    static ss_controller_t ctrl;
    test_rng_t rng = {seed};
    const double u_round = ldexp(1.0, -24);
    const unsigned n_terms = nx + ny;
    const double gamma_n = n_terms * u_round / (1.0 - n_terms * u_round);
    double x_ref[FW_MAX_NX] = {0.0}, e_x = 0.0, max_err = 0.0, max_u = 0.0;
    double normA, normC;
    unsigned k, i, j;

    make_random_design(&design, nx, ny, nu, &rng);
    ss_controller_init(&ctrl, &design.gains);
    assert_true(ss_controller_test(&ctrl));
    normA = inf_norm(design.A, nx, nx);
    normC = inf_norm(design.C, nu, nx);
    assert_true(normA <= 0.99 + 1e-6);

    for (k = 0; k < steps; k++) {
        float y[FW_MAX_NY], u[FW_MAX_NU];
        double y_d[FW_MAX_NY], x_next[FW_MAX_NX], bound_terms_u = 0.0, bound_terms_x = 0.0;
        /* realistic mixed scales: accelerations ~10 m/s^2, travels ~0.05 m */
        for (j = 0; j < ny; j++) {
            y[j] = (float)test_rng_symmetric(&rng, (j % 2 == 0) ? 10.0 : 0.05);
            y_d[j] = (double)y[j];
        }
        assert_true(ss_controller_update(&ctrl, y, u));

        for (i = 0; i < nu; i++) {
            double u_ref = 0.0, err, bound, terms;
            for (j = 0; j < nx; j++) {
                u_ref += (double)design.C[i * nx + j] * x_ref[j];
            }
            for (j = 0; j < ny; j++) {
                u_ref += (double)design.D[i * ny + j] * y_d[j];
            }
            terms = row_abs_dot(&design.C[i * nx], x_ref, nx, e_x) +
                    row_abs_dot(&design.D[i * ny], y_d, ny, 0.0);
            bound_terms_u = (terms > bound_terms_u) ? terms : bound_terms_u;
            err = fabs((double)u[i] - u_ref);
            bound = normC * e_x + gamma_n * bound_terms_u + 1e-12 * bound_terms_u;
            if (err > bound) {
                fail_msg("step %u output %u: |u_f - u_d| = %g > bound %g", k, i, err, bound);
            }
            max_err = (err > max_err) ? err : max_err;
            max_u = (fabs(u_ref) > max_u) ? fabs(u_ref) : max_u;
        }
        for (i = 0; i < nx; i++) {
            double acc = 0.0, terms;
            for (j = 0; j < nx; j++) {
                acc += (double)design.A[i * nx + j] * x_ref[j];
            }
            for (j = 0; j < ny; j++) {
                acc += (double)design.B[i * ny + j] * y_d[j];
            }
            x_next[i] = acc;
            terms = row_abs_dot(&design.A[i * nx], x_ref, nx, e_x) +
                    row_abs_dot(&design.B[i * ny], y_d, ny, 0.0);
            bound_terms_x = (terms > bound_terms_x) ? terms : bound_terms_x;
        }
        memcpy(x_ref, x_next, sizeof(x_ref[0]) * nx);
        e_x = normA * e_x + gamma_n * bound_terms_x;
    }
    print_message("nx=%u ny=%u nu=%u, %u steps: max |u_f - u_d| / max |u_d| = %.3g\n", nx, ny,
                  nu, steps, max_err / max_u);
    assert_true(max_u > 0.0);
    assert_true(max_err / max_u <= 1e-4);
}

static void test_step_matches_double_reference(void **state)
{
    (void)state;
    compare_with_reference(10, 2, 1, 10000, 0x9E3779B97F4A7C15ULL);
}

static void test_step_matches_double_reference_max_dims(void **state)
{
    (void)state;
    compare_with_reference(FW_MAX_NX, FW_MAX_NY, FW_MAX_NU, 3000, 0xD1B54A32D192ED03ULL);
}

/* Output uses x[k] before the state update: u[0] = D y[0] exactly (x[0] = 0). */
static void test_output_before_state_update(void **state)
{
    ss_controller_t c;
    const float y[2] = {2.0f, 0.1f};
    float u[1];
    (void)state;
    ss_controller_init(&c, &fixture_force_gains);
    assert_true(ss_controller_update(&c, y, u));
    assert_true(u[0] == -20.0f);                 /* -10 * y0, C x[0] = 0 */
    assert_true(c.x[0] == 0.001f * 2.0f);        /* x[1] = B y[0] */
    assert_true(c.x[1] == 0.5f * 0.1f);
    assert_true(ss_controller_update(&c, y, u)); /* now C x[1] contributes */
    assert_true(fabsf(u[0] - (-20.0f - 200.0f * 0.002f - 100.0f * 0.05f)) < 1e-4f);
    ss_controller_reset(&c);
    assert_true(c.x[0] == 0.0f && c.x[1] == 0.0f);
}

static void test_saturation(void **state)
{
    static const float D[] = {-100.0f, 0.0f};
    fw_gains_t g = fixture_force_gains;
    ss_controller_t c;
    float u[1], y[2] = {0.0f, 0.0f};
    (void)state;
    g.D = D;
    ss_controller_init(&c, &g);

    y[0] = 10.0f; /* -1000 N -> clamped to u_min */
    assert_true(ss_controller_update(&c, y, u));
    assert_true(u[0] == -500.0f);
    /* saturation limits the output only, the state still integrates B y */
    assert_true(c.x[0] == 0.001f * 10.0f);

    ss_controller_reset(&c);
    y[0] = -10.0f; /* +1000 N -> u_max */
    assert_true(ss_controller_update(&c, y, u));
    assert_true(u[0] == 500.0f);

    ss_controller_reset(&c);
    y[0] = 4.99f; /* -499 N: inside, unchanged */
    assert_true(ss_controller_update(&c, y, u));
    assert_true(u[0] == -100.0f * 4.99f);

    ss_controller_reset(&c);
    y[0] = 5.0f; /* exactly at the limit */
    assert_true(ss_controller_update(&c, y, u));
    assert_true(u[0] == -500.0f);

    assert_true(ss_saturate(3.0f, -1.0f, 1.0f) == 1.0f);
    assert_true(ss_saturate(-3.0f, -1.0f, 1.0f) == -1.0f);
    assert_true(ss_saturate(0.25f, -1.0f, 1.0f) == 0.25f);
    assert_true(ss_saturate(INFINITY, -1.0f, 1.0f) == 1.0f);
    assert_true(isnan(ss_saturate(NAN, -1.0f, 1.0f))); /* NaN is not hidden by the clamp */
}

static void test_state_overflow_is_reported(void **state)
{
    ss_controller_t c;
    const float y[1] = {1.0f};
    float u[1];
    (void)state;
    ss_controller_init(&c, &fixture_diverging_gains);
    assert_true(ss_controller_update(&c, y, u));  /* x = 1e30 */
    assert_false(ss_controller_update(&c, y, u)); /* x = Inf, u saturated but state gone */
    assert_true(isfinite(u[0]));
}

static void expect_rejected(const fw_gains_t *g, const char *what)
{
    const char *why = ss_controller_check_gains(g);
    if (why == NULL) {
        fail_msg("gains with %s were accepted", what);
    }
}

static void test_check_gains(void **state)
{
    static const float nan_A[] = {0.9f, NAN, 0.0f, 0.8f};
    static const float inf_D[] = {INFINITY, 0.0f};
    static const float equal_u_max[] = {-500.0f};
    static const float low_u_max[] = {-600.0f};
    static const float nan_u_max[] = {NAN};
    static const float low_y_max[] = {-60.0f, 0.2f};
    fw_gains_t g;
    ss_controller_t c;
    (void)state;

    assert_null(ss_controller_check_gains(&fixture_force_gains));
    assert_null(ss_controller_check_gains(&fixture_clipped_gains));
    ss_controller_init(&c, &fixture_force_gains);
    assert_true(ss_controller_test(&c));
    ss_controller_init(&c, NULL);
    assert_false(ss_controller_test(&c));

    expect_rejected(NULL, "NULL");
    g = fixture_force_gains; g.nx = FW_MAX_NX + 1; expect_rejected(&g, "nx > FW_MAX_NX");
    g = fixture_force_gains; g.ny = 0; expect_rejected(&g, "ny = 0");
    g = fixture_force_gains; g.ny = FW_MAX_NY + 1; expect_rejected(&g, "ny > FW_MAX_NY");
    g = fixture_force_gains; g.nu = 0; expect_rejected(&g, "nu = 0");
    g = fixture_force_gains; g.nu = FW_MAX_NU + 1; expect_rejected(&g, "nu > FW_MAX_NU");
    g = fixture_force_gains; g.dt = 0.0f; expect_rejected(&g, "dt = 0");
    g = fixture_force_gains; g.dt = -0.001f; expect_rejected(&g, "dt < 0");
    g = fixture_force_gains; g.dt = NAN; expect_rejected(&g, "dt NaN");
    g = fixture_force_gains; g.A = nan_A; expect_rejected(&g, "NaN in A");
    g = fixture_force_gains; g.D = inf_D; expect_rejected(&g, "Inf in D");
    g = fixture_force_gains; g.A = NULL; expect_rejected(&g, "A missing");
    g = fixture_force_gains; g.D = NULL; expect_rejected(&g, "D missing");
    g = fixture_force_gains; g.y_max = NULL; expect_rejected(&g, "y_max missing");
    g = fixture_force_gains; g.u_max = equal_u_max; expect_rejected(&g, "u_min == u_max");
    g = fixture_force_gains; g.u_max = low_u_max; expect_rejected(&g, "u_min > u_max");
    g = fixture_force_gains; g.u_max = nan_u_max; expect_rejected(&g, "u_max NaN");
    g = fixture_force_gains; g.y_max = low_y_max; expect_rejected(&g, "y_min > y_max");
    g = fixture_force_gains; g.name = NULL; expect_rejected(&g, "no name");

    /* nx = 0 (static output feedback) is allowed and needs no A, B, C */
    g = fixture_force_gains; g.nx = 0; g.A = g.B = g.C = NULL;
    assert_null(ss_controller_check_gains(&g));
    {
        const float y[2] = {1.0f, 0.0f};
        float u[1];
        ss_controller_init(&c, &g);
        assert_true(ss_controller_update(&c, y, u));
        assert_true(u[0] == -10.0f);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_step_matches_double_reference),
        cmocka_unit_test(test_step_matches_double_reference_max_dims),
        cmocka_unit_test(test_output_before_state_update),
        cmocka_unit_test(test_saturation),
        cmocka_unit_test(test_state_overflow_is_reported),
        cmocka_unit_test(test_check_gains),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
