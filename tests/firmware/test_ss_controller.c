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
    assert_true(ss_controller_state(&c)[0] == 0.001f * 2.0f);        /* x[1] = B y[0] */
    assert_true(ss_controller_state(&c)[1] == 0.5f * 0.1f);
    assert_true(ss_controller_update(&c, y, u)); /* now C x[1] contributes */
    assert_true(fabsf(u[0] - (-20.0f - 200.0f * 0.002f - 100.0f * 0.05f)) < 1e-4f);
    ss_controller_reset(&c);
    assert_true(ss_controller_state(&c)[0] == 0.0f && ss_controller_state(&c)[1] == 0.0f);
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
    assert_true(ss_controller_state(&c)[0] == 0.001f * 10.0f);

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

/* ---- structured A (row groups) and anti-windup ------------------------------------------------ */

/* Block sizes of a quasi-upper-triangular test A (a real Schur form's shape): 2,1,2,2,1,2 -> nx 10. */
static const uint8_t test_blocks[] = {2, 1, 2, 2, 1, 2};
#define TEST_NB (sizeof(test_blocks) / sizeof(test_blocks[0]))
#define TEST_NX 10u
#define TEST_NY 3u
#define TEST_NU 2u

typedef struct {
    float A[TEST_NX * TEST_NX];        /* dense row-major */
    float Ap[TEST_NX * TEST_NX];       /* by row groups */
    fw_row_group_t groups[TEST_NB];
    float B[TEST_NX * TEST_NY], C[TEST_NU * TEST_NX], D[TEST_NU * TEST_NY];
    float u_min[TEST_NU], u_max[TEST_NU], y_min[TEST_NY], y_max[TEST_NY];
    fw_gains_t dense, grouped;
} structured_t;

/* A random quasi-upper-triangular (upper = true) or block-diagonal A, diagonal blocks with
 * spectral radius <= 0.95, coupling small enough that ||A||_inf < 1. */
static void make_structured(structured_t *d, bool upper, test_rng_t *rng)
{
    unsigned k, i, j, r0 = 0, n = 0;
    memset(d, 0, sizeof(*d));
    for (k = 0; k < TEST_NB; k++) {
        const unsigned b = test_blocks[k];
        if (b == 1u) {
            d->A[r0 * TEST_NX + r0] = (float)(0.9 * test_rng_symmetric(rng, 1.0));
        } else { /* rotation-scaling block: eigenvalues rho exp(+-i theta) */
            const double rho = 0.8 + 0.15 * test_rng_uniform(rng), th = 0.05 + test_rng_uniform(rng);
            d->A[r0 * TEST_NX + r0] = (float)(rho * cos(th));
            d->A[r0 * TEST_NX + r0 + 1] = (float)(rho * sin(th) * 2.0);
            d->A[(r0 + 1) * TEST_NX + r0] = (float)(-rho * sin(th) * 0.5);
            d->A[(r0 + 1) * TEST_NX + r0 + 1] = (float)(rho * cos(th));
        }
        for (i = r0; upper && i < r0 + b; i++) {
            for (j = r0 + b; j < TEST_NX; j++) {
                d->A[i * TEST_NX + j] = (float)test_rng_symmetric(rng, 0.01);
            }
        }
        d->groups[k].rows = (uint8_t)b;
        d->groups[k].col0 = (uint8_t)r0;
        d->groups[k].ncol = (uint8_t)(upper ? TEST_NX - r0 : b);
        for (i = r0; i < r0 + b; i++) {
            for (j = r0; j < r0 + d->groups[k].ncol; j++) {
                d->Ap[n++] = d->A[i * TEST_NX + j];
            }
        }
        r0 += b;
    }
    for (i = 0; i < TEST_NX * TEST_NY; i++) {
        d->B[i] = (float)test_rng_symmetric(rng, 1.0);
    }
    for (i = 0; i < TEST_NU * TEST_NX; i++) {
        d->C[i] = (float)test_rng_symmetric(rng, 100.0);
    }
    for (i = 0; i < TEST_NU * TEST_NY; i++) {
        d->D[i] = (float)test_rng_symmetric(rng, 10.0);
    }
    for (i = 0; i < TEST_NU; i++) {
        d->u_min[i] = -1e9f;
        d->u_max[i] = 1e9f;
    }
    for (i = 0; i < TEST_NY; i++) {
        d->y_min[i] = -1e6f;
        d->y_max[i] = 1e6f;
    }
    d->dense.name = "structured";
    d->dense.input_hash = "test";
    d->dense.nx = TEST_NX;
    d->dense.ny = TEST_NY;
    d->dense.nu = TEST_NU;
    d->dense.dt = FW_DT_S;
    d->dense.A = d->A;
    d->dense.B = d->B;
    d->dense.C = d->C;
    d->dense.D = d->D;
    d->dense.u_min = d->u_min;
    d->dense.u_max = d->u_max;
    d->dense.y_min = d->y_min;
    d->dense.y_max = d->y_max;
    d->dense.output_kind = FW_OUTPUT_FORCE;
    d->grouped = d->dense;
    d->grouped.A = d->Ap;
    d->grouped.n_groups = (uint8_t)TEST_NB;
    d->grouped.groups = d->groups;
}

/* The row-group step equals the dense step on the same A (the stored zeros add exact zeros). */
static void check_grouped_equals_dense(bool upper)
{
    static structured_t d;
    ss_controller_t dense, grouped;
    test_rng_t rng = {upper ? 0x1234567ULL : 0x7654321ULL};
    double max_err = 0.0, max_u = 0.0;
    unsigned k, i;
    make_structured(&d, upper, &rng);
    assert_null(ss_controller_check_gains(&d.grouped));
    assert_int_equal(ss_controller_a_len(&d.grouped), upper ? 59u : 18u);
    ss_controller_init(&dense, &d.dense);
    ss_controller_init(&grouped, &d.grouped);
    for (k = 0; k < 2000u; k++) {
        float y[TEST_NY], u_d[TEST_NU], u_g[TEST_NU];
        for (i = 0; i < TEST_NY; i++) {
            y[i] = (float)test_rng_symmetric(&rng, 1.0);
        }
        assert_true(ss_controller_update(&dense, y, u_d));
        assert_true(ss_controller_update(&grouped, y, u_g));
        for (i = 0; i < TEST_NU; i++) {
            const double e = fabs((double)u_d[i] - (double)u_g[i]);
            max_err = (e > max_err) ? e : max_err;
            max_u = (fabs((double)u_d[i]) > max_u) ? fabs((double)u_d[i]) : max_u;
        }
    }
    assert_true(max_u > 1.0);
    assert_true(max_err <= 1e-6 * max_u);
}

static void test_grouped_schur_equals_dense(void **state)
{
    (void)state;
    check_grouped_equals_dense(true);
}

static void test_grouped_block_diagonal_equals_dense(void **state)
{
    (void)state;
    check_grouped_equals_dense(false);
}

/* Anti-windup in observer form, as the firmware runs it: A, B_aw = [B, L], inputs [y; u - v]
 * (v the unclamped output). Unsaturated it is the original controller bit for bit (u - v = 0);
 * saturated, its state follows the textbook observer form x+ = F x + (B - L D) y + L sat(v),
 * F = A - L C (double reference, F and [B - L D, L] in double), and differs from the original's. */
typedef struct {
    float Baw[TEST_NX * (TEST_NY + TEST_NU)];
    double F[TEST_NX * TEST_NX], Bobs[TEST_NX * (TEST_NY + TEST_NU)];
    float u_min[TEST_NU], u_max[TEST_NU];
    double L[TEST_NX * TEST_NU];
    fw_gains_t aw;
} aw_design_t;

static void make_aw(const structured_t *d, aw_design_t *a, test_rng_t *rng, float u_lim)
{
    const unsigned nw = TEST_NY + TEST_NU;
    unsigned i, j, k;
    for (i = 0; i < TEST_NX * TEST_NU; i++) {
        a->L[i] = (float)test_rng_symmetric(rng, 1e-3); /* float: the firmware's L exactly */
    }
    for (i = 0; i < TEST_NX; i++) {
        for (j = 0; j < TEST_NX; j++) {
            double v = d->A[i * TEST_NX + j];
            for (k = 0; k < TEST_NU; k++) {
                v -= a->L[i * TEST_NU + k] * d->C[k * TEST_NX + j];
            }
            a->F[i * TEST_NX + j] = v;
        }
        for (j = 0; j < TEST_NY; j++) {
            double v = d->B[i * TEST_NY + j];
            for (k = 0; k < TEST_NU; k++) {
                v -= a->L[i * TEST_NU + k] * d->D[k * TEST_NY + j];
            }
            a->Bobs[i * nw + j] = v;
            a->Baw[i * nw + j] = d->B[i * TEST_NY + j];
        }
        for (k = 0; k < TEST_NU; k++) {
            a->Bobs[i * nw + TEST_NY + k] = a->L[i * TEST_NU + k];
            a->Baw[i * nw + TEST_NY + k] = (float)a->L[i * TEST_NU + k];
        }
    }
    for (k = 0; k < TEST_NU; k++) {
        a->u_min[k] = -u_lim;
        a->u_max[k] = u_lim;
    }
    a->aw = d->dense;
    a->aw.B = a->Baw;
    a->aw.u_min = a->u_min;
    a->aw.u_max = a->u_max;
    a->aw.anti_windup = 1u;
}

static void test_anti_windup_unsaturated_is_the_original(void **state)
{
    static structured_t d;
    static aw_design_t a;
    ss_controller_t orig, aw;
    test_rng_t rng = {0xABCDEF12345ULL};
    double max_err = 0.0, max_u = 0.0;
    unsigned k, i;
    (void)state;
    make_structured(&d, false, &rng);
    make_aw(&d, &a, &rng, 1e9f);
    assert_null(ss_controller_check_gains(&a.aw));
    assert_int_equal(ss_controller_nw(&a.aw), TEST_NY + TEST_NU);
    ss_controller_init(&orig, &d.dense);
    ss_controller_init(&aw, &a.aw);
    for (k = 0; k < 3000u; k++) {
        float y[TEST_NY], u_o[TEST_NU], u_a[TEST_NU];
        for (i = 0; i < TEST_NY; i++) {
            y[i] = (float)test_rng_symmetric(&rng, 1.0);
        }
        assert_true(ss_controller_update(&orig, y, u_o));
        assert_true(ss_controller_update(&aw, y, u_a));
        for (i = 0; i < TEST_NU; i++) {
            const double e = fabs((double)u_o[i] - (double)u_a[i]);
            max_err = (e > max_err) ? e : max_err;
            max_u = (fabs((double)u_o[i]) > max_u) ? fabs((double)u_o[i]) : max_u;
        }
    }
    print_message("anti-windup form, unsaturated: max |u_aw - u| / max |u| = %.3g\n", max_err / max_u);
    assert_true(max_u > 1.0);
    assert_true(max_err == 0.0); /* u - v is exactly 0: L adds exact zeros */
}

static void test_anti_windup_feeds_the_applied_output(void **state)
{
    static structured_t d;
    static aw_design_t a;
    ss_controller_t orig, aw;
    test_rng_t rng = {0x5555AAAA1234ULL};
    double x[TEST_NX] = {0.0}, max_err = 0.0, max_x = 0.0, max_diff = 0.0;
    unsigned k, i, j, saturated = 0;
    (void)state;
    make_structured(&d, true, &rng);
    make_aw(&d, &a, &rng, 20.0f); /* |u| reaches ~100: saturated most of the time */
    memcpy(d.u_min, a.u_min, sizeof(d.u_min));
    memcpy(d.u_max, a.u_max, sizeof(d.u_max));
    ss_controller_init(&orig, &d.dense);
    ss_controller_init(&aw, &a.aw);
    for (k = 0; k < 2000u; k++) {
        float y[TEST_NY], u_o[TEST_NU], u_a[TEST_NU];
        double ua[TEST_NU], xn[TEST_NX];
        for (i = 0; i < TEST_NY; i++) {
            y[i] = (float)test_rng_symmetric(&rng, 1.0);
        }
        assert_true(ss_controller_update(&orig, y, u_o));
        assert_true(ss_controller_update(&aw, y, u_a));
        for (i = 0; i < TEST_NU; i++) { /* reference output, clamped */
            double v = 0.0;
            for (j = 0; j < TEST_NX; j++) {
                v += (double)d.C[i * TEST_NX + j] * x[j];
            }
            for (j = 0; j < TEST_NY; j++) {
                v += (double)d.D[i * TEST_NY + j] * (double)y[j];
            }
            saturated += (fabs(v) > 20.0);
            ua[i] = (v > 20.0) ? 20.0 : ((v < -20.0) ? -20.0 : v);
        }
        for (i = 0; i < TEST_NX; i++) {
            double v = 0.0;
            for (j = 0; j < TEST_NX; j++) {
                v += a.F[i * TEST_NX + j] * x[j];
            }
            for (j = 0; j < TEST_NY; j++) {
                v += a.Bobs[i * (TEST_NY + TEST_NU) + j] * (double)y[j];
            }
            for (j = 0; j < TEST_NU; j++) {
                v += a.Bobs[i * (TEST_NY + TEST_NU) + TEST_NY + j] * ua[j];
            }
            xn[i] = v;
        }
        memcpy(x, xn, sizeof(x));
        for (i = 0; i < TEST_NX; i++) {
            const double e = fabs((double)ss_controller_state(&aw)[i] - x[i]);
            const double diff = fabs((double)ss_controller_state(&orig)[i] - x[i]);
            max_err = (e > max_err) ? e : max_err;
            max_diff = (diff > max_diff) ? diff : max_diff;
            max_x = (fabs(x[i]) > max_x) ? fabs(x[i]) : max_x;
        }
    }
    print_message("anti-windup, saturated %u of %u outputs: state error %.3g, original differs by %.3g "
                  "(of max |x| %.3g)\n", saturated, 2000u * TEST_NU, max_err, max_diff, max_x);
    assert_true(saturated > 500u);
    assert_true(max_err <= 1e-4 * max_x);
    assert_true(max_diff >= 1e-2 * max_x); /* the test can tell anti-windup from none */
}

static void test_check_groups(void **state)
{
    static structured_t d;
    fw_row_group_t bad[TEST_NB];
    fw_gains_t g;
    test_rng_t rng = {42u};
    (void)state;
    make_structured(&d, true, &rng);
    memcpy(bad, d.groups, sizeof(bad));
    g = d.grouped; g.groups = bad;
    bad[0].rows = 3; expect_rejected(&g, "a group of 3 rows");
    bad[0].rows = 0; expect_rejected(&g, "a group of 0 rows");
    memcpy(bad, d.groups, sizeof(bad));
    bad[5].ncol = 3; expect_rejected(&g, "columns beyond nx");
    memcpy(bad, d.groups, sizeof(bad));
    bad[1].ncol = 0; expect_rejected(&g, "a group without columns");
    memcpy(bad, d.groups, sizeof(bad));
    bad[2].col0 = 0; bad[2].ncol = 3; expect_rejected(&g, "a group reading rows above it (in place)");
    g = d.grouped; g.n_groups = TEST_NB - 1; expect_rejected(&g, "groups not covering nx");
    g = d.grouped; g.groups = NULL; expect_rejected(&g, "n_groups without groups");
    g = d.grouped; g.anti_windup = 2; expect_rejected(&g, "anti_windup = 2");
    g = d.grouped; d.Ap[58] = NAN; expect_rejected(&g, "NaN in the last stored entry of A");
}

/* The fw_gains_t of a structured test controller: force output, anti-windup on (B = [Bk L]), the
 * row groups given, dt of the firmware's rate. */
static void structured_gains(fw_gains_t *g, const char *name, unsigned nx, unsigned ny, unsigned nu,
                             const float *A, const float *B, const float *C, const float *D,
                             const float *lim[4], const fw_row_group_t *groups, unsigned n_groups)
{
    memset(g, 0, sizeof(*g));
    g->name = name;
    g->input_hash = "test";
    g->nx = (uint8_t)nx;
    g->ny = (uint8_t)ny;
    g->nu = (uint8_t)nu;
    g->dt = FW_DT_S;
    g->A = A;
    g->B = B;
    g->C = C;
    g->D = D;
    g->u_min = lim[0];
    g->u_max = lim[1];
    g->y_min = lim[2];
    g->y_max = lim[3];
    g->output_kind = FW_OUTPUT_FORCE;
    g->n_groups = (uint8_t)n_groups;
    g->groups = groups;
    g->anti_windup = 1u;
}

/* The modal fast path at every length: 0..7 leading 2x2 blocks (the first four straight-line,
 * the rest in the loop), with and without a last 1x1 block, anti-windup on (the (3, 2) and (7, 4) steps
 * of their own), clamped often: state and output against a double evaluation of the same float
 * coefficients, x+ = A x + B y + L (sat(v) - v). A wrong offset, a skipped block or a windup
 * error fed wrongly is off by O(1). */
#define MODAL_NB2 7u
#define MODAL_NX (2u * MODAL_NB2 + 1u)
static void check_modal_fast_path(unsigned nb2, bool tail1, unsigned NY, unsigned NU)
{
    enum { NYMAX = 7, NUMAX = 4, NWMAX = NYMAX + NUMAX };
    const unsigned NW = NY + NU;
    const float ulim = (NU == 1u) ? 2.0f : 8.0f; /* clamped often with one output too */
    static float Ap[4u * MODAL_NB2 + 1u], B[MODAL_NX * NWMAX], C[NUMAX * MODAL_NX], D[NUMAX * NYMAX];
    static float u_min[NUMAX], u_max[NUMAX], y_min[NYMAX], y_max[NYMAX];
    static fw_row_group_t groups[MODAL_NB2 + 1u];
    const unsigned nx = 2u * nb2 + (tail1 ? 1u : 0u);
    double x[MODAL_NX] = {0.0}, max_ex = 0.0, max_x = 0.0, max_eu = 0.0, max_u = 0.0;
    test_rng_t rng = {0x600D5EEDULL + nb2 * 2u + (tail1 ? 1u : 0u) + 16u * NY};
    fw_gains_t g;
    ss_controller_t c;
    unsigned k, i, j, saturated = 0;
    for (k = 0; k < nb2; k++) { /* rotation-scaling blocks, spectral radius 0.8 .. 0.95 */
        const double rho = 0.8 + 0.15 * test_rng_uniform(&rng), th = 0.05 + test_rng_uniform(&rng);
        Ap[4u * k] = (float)(rho * cos(th));
        Ap[4u * k + 1u] = (float)(rho * sin(th));
        Ap[4u * k + 2u] = (float)(-rho * sin(th));
        Ap[4u * k + 3u] = (float)(rho * cos(th));
        groups[k].rows = 2u;
        groups[k].col0 = (uint8_t)(2u * k);
        groups[k].ncol = 2u;
    }
    if (tail1) {
        Ap[4u * nb2] = 0.9f;
        groups[nb2].rows = 1u;
        groups[nb2].col0 = (uint8_t)(2u * nb2);
        groups[nb2].ncol = 1u;
    }
    for (i = 0; i < MODAL_NX * NW; i++) { /* [Bk L], L small: F = A - L C stays stable */
        B[i] = (float)test_rng_symmetric(&rng, (i % NW < NY) ? 1.0 : 1e-3);
    }
    for (i = 0; i < NU * MODAL_NX; i++) {
        C[i] = (float)test_rng_symmetric(&rng, 10.0);
    }
    for (i = 0; i < NU * NY; i++) {
        D[i] = (float)test_rng_symmetric(&rng, 1.0);
    }
    for (i = 0; i < NU; i++) {
        u_min[i] = -ulim;
        u_max[i] = ulim;
    }
    for (i = 0; i < NY; i++) {
        y_min[i] = -1e6f;
        y_max[i] = 1e6f;
    }
    {
        const float *lim[4] = {u_min, u_max, y_min, y_max};
        structured_gains(&g, "modal", nx, NY, NU, Ap, B, C, D, lim, groups,
                         nb2 + (tail1 ? 1u : 0u));
    }
    if (nx == 0u) {
        return;
    }
    assert_null(ss_controller_check_gains(&g));
    ss_controller_init(&c, &g);
    assert_int_equal(c.n_blocks2, nb2);
    assert_int_equal(c.rest, tail1 ? SS_REST_TAIL1 : SS_REST_NONE);
    assert_int_equal(c.n_tail1, tail1 ? 1u : 0u);
    for (k = 0; k < 1500u; k++) {
        float y[NYMAX], u[NUMAX];
        double v[NUMAX], w[NWMAX], xn[MODAL_NX];
        for (i = 0; i < NY; i++) {
            y[i] = (float)test_rng_symmetric(&rng, 1.0);
            w[i] = y[i];
        }
        assert_true(ss_controller_update(&c, y, u));
        for (i = 0; i < NU; i++) {
            v[i] = 0.0;
            for (j = 0; j < nx; j++) {
                v[i] += (double)C[i * nx + j] * x[j];
            }
            for (j = 0; j < NY; j++) {
                v[i] += (double)D[i * NY + j] * (double)y[j];
            }
            {
                const double ua = (v[i] > ulim) ? ulim : ((v[i] < -ulim) ? -ulim : v[i]);
                saturated += (ua != v[i]);
                w[NY + i] = ua - v[i];
                max_eu = fmax(max_eu, fabs((double)u[i] - ua));
                max_u = fmax(max_u, fabs(ua));
            }
        }
        for (i = 0; i < nx; i++) {
            const unsigned blk = i / 2u;
            double s = 0.0;
            if (blk < nb2) {
                const unsigned r0 = 2u * blk, o = i - r0;
                s = (double)Ap[4u * blk + 2u * o] * x[r0] + (double)Ap[4u * blk + 2u * o + 1u] * x[r0 + 1u];
            } else {
                s = (double)Ap[4u * nb2] * x[i];
            }
            for (j = 0; j < NW; j++) {
                s += (double)B[i * NW + j] * w[j];
            }
            xn[i] = s;
        }
        for (i = 0; i < nx; i++) {
            x[i] = xn[i];
            max_ex = fmax(max_ex, fabs((double)ss_controller_state(&c)[i] - x[i]));
            max_x = fmax(max_x, fabs(x[i]));
        }
    }
    assert_true(saturated > 100u && saturated < 1500u * NU); /* the windup error path runs */
    assert_true(max_x > 1.0);
    assert_true(max_ex <= 1e-4 * max_x);
    assert_true(max_eu <= 1e-4 * max_u);
}

static void test_modal_fast_path_every_length(void **state)
{
    unsigned nb2;
    (void)state;
    for (nb2 = 0; nb2 <= MODAL_NB2; nb2++) {
        check_modal_fast_path(nb2, false, 3u, 2u); /* (3, 2): step_any (no step of its own) */
        check_modal_fast_path(nb2, true, 3u, 2u);
        check_modal_fast_path(nb2, false, 7u, 4u); /* the full car's (7, 4) step */
        check_modal_fast_path(nb2, true, 7u, 4u);
        /* (2, 1) and (3, 1): the fixed-shape steps of the small quarter-car laws at 1 and 2
         * blocks (with and without a 1x1 block), the (ny, nu) steps at the other lengths */
        check_modal_fast_path(nb2, false, 2u, 1u);
        check_modal_fast_path(nb2, true, 2u, 1u);
        check_modal_fast_path(nb2, false, 3u, 1u);
        check_modal_fast_path(nb2, true, 3u, 1u);
    }
}

/* Cluster blocks (codegen/realize.py "block" form): nb2 modal 2x2 blocks, then the 4x4 real Schur
 * block of a repeated complex pair stored as two row pairs (rows r, r+1 reading 4 columns from r;
 * rows r+2, r+3 reading 2), then optionally a last 1x1 block: the row pairs take the fast path
 * (n_wide = 2) and the step equals a double evaluation of the dense A the groups describe; then
 * 0, 1 or 2 last 1x1 blocks (the full car's shape: a wide group, two real modes), the 1x1 tail
 * on its fast path too. A wrong pointer advance over a wide group or a 1x1 row, or a wide group
 * read after its rows were written, is off by O(1). */
static void check_cluster_rows(unsigned nb2, unsigned ntail)
{
    enum { NY = 2, NU = 1, NW = NY + NU, NXMAX = 2 * 3 + 4 + 2 };
    static float Ap[4 * 3 + 8 + 4 + 2], B[NXMAX * NW], C[NU * NXMAX], D[NU * NY];
    static fw_row_group_t groups[3 + 2 + 2];
    const float u_min[NU] = {-8.0f}, u_max[NU] = {8.0f}, y_min[NY] = {-1e6f, -1e6f}, y_max[NY] = {1e6f, 1e6f};
    const unsigned nx = 2u * nb2 + 4u + ntail, r = 2u * nb2;
    double Ad[NXMAX][NXMAX], x[NXMAX] = {0.0}, max_ex = 0.0, max_x = 0.0;
    test_rng_t rng = {0xC1u + nb2 * 3u + ntail};
    fw_gains_t g;
    ss_controller_t c;
    unsigned k, i, j, ng = 0, na = 0;
    memset(Ad, 0, sizeof(Ad));
    for (k = 0; k < nb2; k++) {
        const double rho = 0.8 + 0.15 * test_rng_uniform(&rng), th = 0.05 + test_rng_uniform(&rng);
        const double blk[4] = {rho * cos(th), rho * sin(th), -rho * sin(th), rho * cos(th)};
        for (i = 0; i < 4u; i++) {
            Ap[na++] = (float)blk[i];
            Ad[2u * k + i / 2u][2u * k + i % 2u] = (double)(float)blk[i];
        }
        groups[ng].rows = 2u;
        groups[ng].col0 = (uint8_t)(2u * k);
        groups[ng++].ncol = 2u;
    }
    {   /* [[T11, T12], [0, T22]], T11 and T22 the same rotation-scaling block (a repeated pair) */
        const double blk[4] = {0.9 * cos(0.2), 0.9 * sin(0.2), -0.9 * sin(0.2), 0.9 * cos(0.2)};
        for (i = 0; i < 2u; i++) { /* rows r, r+1: 4 columns from r */
            for (j = 0; j < 4u; j++) {
                const double v = (j < 2u) ? blk[2u * i + j] : test_rng_symmetric(&rng, 0.5);
                Ap[na++] = (float)v;
                Ad[r + i][r + j] = (double)(float)v;
            }
        }
        for (i = 0; i < 2u; i++) { /* rows r+2, r+3: 2 columns from r+2 */
            for (j = 0; j < 2u; j++) {
                Ap[na++] = (float)blk[2u * i + j];
                Ad[r + 2u + i][r + 2u + j] = (double)(float)blk[2u * i + j];
            }
        }
        groups[ng].rows = 2u; groups[ng].col0 = (uint8_t)r; groups[ng++].ncol = 4u;
        groups[ng].rows = 2u; groups[ng].col0 = (uint8_t)(r + 2u); groups[ng++].ncol = 2u;
    }
    for (k = 0; k < ntail; k++) { /* real modes 0.7, 0.6 */
        const unsigned row = r + 4u + k;
        Ap[na++] = 0.7f - 0.1f * (float)k;
        Ad[row][row] = (double)(0.7f - 0.1f * (float)k);
        groups[ng].rows = 1u; groups[ng].col0 = (uint8_t)row; groups[ng++].ncol = 1u;
    }
    for (i = 0; i < NXMAX * NW; i++) {
        B[i] = (float)test_rng_symmetric(&rng, (i % NW < NY) ? 1.0 : 1e-3);
    }
    for (i = 0; i < NU * NXMAX; i++) {
        C[i] = (float)test_rng_symmetric(&rng, 10.0);
    }
    for (i = 0; i < NU * NY; i++) {
        D[i] = (float)test_rng_symmetric(&rng, 1.0);
    }
    {
        const float *lim[4] = {u_min, u_max, y_min, y_max};
        structured_gains(&g, "cluster", nx, NY, NU, Ap, B, C, D, lim, groups, ng);
    }
    assert_null(ss_controller_check_gains(&g));
    ss_controller_init(&c, &g);
    assert_int_equal(c.n_blocks2, nb2);
    assert_int_equal(c.n_wide, 2u);
    assert_int_equal(c.rest, ntail > 0u ? SS_REST_TAIL1 : SS_REST_WIDE);
    assert_int_equal(c.n_tail1, ntail);
    for (k = 0; k < 1000u; k++) {
        float y[NY], u[NU];
        double v = 0.0, w[NW], xn[NXMAX];
        for (i = 0; i < NY; i++) {
            y[i] = (float)test_rng_symmetric(&rng, 1.0);
            w[i] = y[i];
        }
        assert_true(ss_controller_update(&c, y, u));
        for (j = 0; j < nx; j++) {
            v += (double)C[j] * x[j];
        }
        for (j = 0; j < NY; j++) {
            v += (double)D[j] * (double)y[j];
        }
        w[NY] = ((v > 8.0) ? 8.0 : ((v < -8.0) ? -8.0 : v)) - v;
        for (i = 0; i < nx; i++) {
            double s = 0.0;
            for (j = 0; j < nx; j++) {
                s += Ad[i][j] * x[j];
            }
            for (j = 0; j < NW; j++) {
                s += (double)B[i * NW + j] * w[j];
            }
            xn[i] = s;
        }
        for (i = 0; i < nx; i++) {
            x[i] = xn[i];
            max_ex = fmax(max_ex, fabs((double)ss_controller_state(&c)[i] - x[i]));
            max_x = fmax(max_x, fabs(x[i]));
        }
    }
    assert_true(max_x > 1.0);
    assert_true(max_ex <= 1e-4 * max_x);
}

/* Delta rows (fw_gains.h, codegen/realize.py item 4): nb2 2x2 rotation-scaling blocks, the even
 * ones slow (eigenvalues 0.9995 exp(+-i 0.01), within DELTA_MAX of 1) and stored as A - I, the
 * odd ones fast and stored as A, then optionally a slow 1x1 block (0.9996) stored as A - I;
 * anti-windup on, clamped often. (1) The step chosen at init (a fixed-shape step, an (ny, nu)
 * step or step_any) equals step_any (rows_generic, the same gains) bit for bit, outputs and
 * states: the add of x is in the same place on every path. (2) The delta controller equals a
 * double evaluation of the double A to 1e-5 of its largest state, and the plain one (every group
 * storing A rounded to float32) to 1e-3; the plain one is further off (a slow pole rounded by up
 * to 6e-8 / 5e-4 of its distance from 1; clamped, the windup feedback bounds what that costs). */
static void check_delta_rows(unsigned nb2, bool tail1, unsigned NY, unsigned NU)
{
    enum { NYMAX = 7, NUMAX = 4, NWMAX = NYMAX + NUMAX, NB2MAX = 6, NXMAX = 2 * NB2MAX + 1 };
    const unsigned NW = NY + NU, nx = 2u * nb2 + (tail1 ? 1u : 0u), ng = nb2 + (tail1 ? 1u : 0u);
    const float ulim = 15.0f;
    static float Ad[4u * NB2MAX + 1u], Ap[4u * NB2MAX + 1u], B[NXMAX * NWMAX], C[NUMAX * NXMAX],
        D[NUMAX * NYMAX], u_min[NUMAX], u_max[NUMAX], y_min[NYMAX], y_max[NYMAX];
    static fw_row_group_t gd[NB2MAX + 1u], gp[NB2MAX + 1u];
    double A[4u * NB2MAX + 1u] = {0.0}, x[NXMAX] = {0.0}, max_x = 0.0, max_ed = 0.0, max_ep = 0.0;
    test_rng_t rng = {0xDE17A00ULL + nb2 * 2u + (tail1 ? 1u : 0u) + 16u * NY};
    fw_gains_t g_delta, g_plain, g_none;
    ss_controller_t cd, cp, ca, cn;
    unsigned k, i, j, saturated = 0;
    for (k = 0; k < nb2; k++) {
        const bool slow = (k % 2u) == 0u;
        const double rho = slow ? 0.9995 : 0.8 + 0.15 * test_rng_uniform(&rng);
        const double th = slow ? 0.01 : 0.05 + test_rng_uniform(&rng);
        A[4u * k] = rho * cos(th);
        A[4u * k + 1u] = rho * sin(th);
        A[4u * k + 2u] = -rho * sin(th);
        A[4u * k + 3u] = rho * cos(th);
        for (i = 0; i < 4u; i++) {
            const bool diag = (i == 0u || i == 3u);
            Ap[4u * k + i] = (float)A[4u * k + i];
            Ad[4u * k + i] = (float)((slow && diag) ? A[4u * k + i] - 1.0 : A[4u * k + i]);
        }
        gd[k].rows = gp[k].rows = 2u;
        gd[k].col0 = gp[k].col0 = (uint8_t)(2u * k);
        gd[k].ncol = gp[k].ncol = 2u;
        gd[k].delta = slow ? 1u : 0u;
        gp[k].delta = 0u;
    }
    if (tail1) {
        A[4u * nb2] = 0.9996;
        Ap[4u * nb2] = (float)A[4u * nb2];
        Ad[4u * nb2] = (float)(A[4u * nb2] - 1.0);
        gd[nb2].rows = gp[nb2].rows = 1u;
        gd[nb2].col0 = gp[nb2].col0 = (uint8_t)(2u * nb2);
        gd[nb2].ncol = gp[nb2].ncol = 1u;
        gd[nb2].delta = 1u;
        gp[nb2].delta = 0u;
    }
    for (i = 0; i < NXMAX * NW; i++) { /* [Bk L], L small */
        B[i] = (float)test_rng_symmetric(&rng, (i % NW < NY) ? 1.0 : 1e-4);
    }
    for (i = 0; i < NU * NXMAX; i++) {
        C[i] = (float)test_rng_symmetric(&rng, 1.0);
    }
    for (i = 0; i < NU * NY; i++) {
        D[i] = (float)test_rng_symmetric(&rng, 1.0);
    }
    for (i = 0; i < NU; i++) {
        u_min[i] = -ulim;
        u_max[i] = ulim;
    }
    for (i = 0; i < NY; i++) {
        y_min[i] = -1e6f;
        y_max[i] = 1e6f;
    }
    {
        const float *lim[4] = {u_min, u_max, y_min, y_max};
        structured_gains(&g_delta, "delta", nx, NY, NU, Ad, B, C, D, lim, gd, ng);
        structured_gains(&g_plain, "plain", nx, NY, NU, Ap, B, C, D, lim, gp, ng);
    }
    assert_null(ss_controller_check_gains(&g_delta));
    assert_null(ss_controller_check_gains(&g_plain));
    g_none = g_delta;
    g_none.anti_windup = 0u; /* gets step_any: its step is taken for the generic reference */
    ss_controller_init(&cn, &g_none);
    ss_controller_init(&cd, &g_delta);
    ss_controller_init(&cp, &g_plain);
    ss_controller_init(&ca, &g_delta);
    ca.step = cn.step;
    for (k = 0; k < 3000u; k++) {
        float y[NYMAX], ud[NUMAX], up[NUMAX], ua[NUMAX];
        double v[NUMAX], w[NWMAX], xn[NXMAX];
        for (i = 0; i < NY; i++) {
            y[i] = (float)test_rng_symmetric(&rng, 1.0);
            w[i] = y[i];
        }
        assert_true(ss_controller_update(&cd, y, ud));
        assert_true(ss_controller_update(&cp, y, up));
        assert_true(ss_controller_update(&ca, y, ua));
        assert_memory_equal(ud, ua, NU * sizeof(float));
        assert_memory_equal(ss_controller_state(&cd), ss_controller_state(&ca), nx * sizeof(float));
        for (i = 0; i < NU; i++) {
            v[i] = 0.0;
            for (j = 0; j < nx; j++) {
                v[i] += (double)C[i * nx + j] * x[j];
            }
            for (j = 0; j < NY; j++) {
                v[i] += (double)D[i * NY + j] * (double)y[j];
            }
            {
                const double sat = (v[i] > ulim) ? ulim : ((v[i] < -ulim) ? -ulim : v[i]);
                saturated += (sat != v[i]);
                w[NY + i] = sat - v[i];
            }
        }
        for (i = 0; i < nx; i++) {
            const unsigned blk = i / 2u;
            double s;
            if (blk < nb2) {
                const unsigned r0 = 2u * blk, o = i - r0;
                s = A[4u * blk + 2u * o] * x[r0] + A[4u * blk + 2u * o + 1u] * x[r0 + 1u];
            } else {
                s = A[4u * nb2] * x[i];
            }
            for (j = 0; j < NW; j++) {
                s += (double)B[i * NW + j] * w[j];
            }
            xn[i] = s;
        }
        for (i = 0; i < nx; i++) {
            x[i] = xn[i];
            max_ed = fmax(max_ed, fabs((double)ss_controller_state(&cd)[i] - x[i]));
            max_ep = fmax(max_ep, fabs((double)ss_controller_state(&cp)[i] - x[i]));
            max_x = fmax(max_x, fabs(x[i]));
        }
    }
    print_message("delta rows nb2 %u tail1 %d (%u, %u): saturated %u, state error %.3g delta, %.3g "
                  "plain (of max |x| %.3g)\n",
                  nb2, (int)tail1, NY, NU, saturated, max_ed, max_ep, max_x);
    assert_true(saturated > 10u); /* the windup error path runs */
    assert_true(max_x > 1.0);
    assert_true(max_ed <= 1e-5 * max_x);
    assert_true(max_ep <= 1e-3 * max_x);
    assert_true(max_ed < max_ep); /* 1.9 .. 9x on these seeds */
}

static void test_delta_rows(void **state)
{
    (void)state;
    check_delta_rows(1u, false, 2u, 1u); /* fixed-shape steps of the small quarter-car laws */
    check_delta_rows(1u, true, 3u, 1u);
    check_delta_rows(2u, true, 2u, 1u);
    check_delta_rows(5u, false, 2u, 1u); /* the (ny, nu) steps: straight-line blocks and loop */
    check_delta_rows(6u, true, 3u, 1u);
    check_delta_rows(5u, true, 5u, 1u);
    check_delta_rows(6u, false, 4u, 2u);
    check_delta_rows(6u, true, 7u, 4u);
    check_delta_rows(3u, true, 1u, 1u); /* no step of its own: step_any itself */
}

static void test_cluster_rows_fast_path(void **state)
{
    unsigned nb2;
    (void)state;
    for (nb2 = 0; nb2 <= 3u; nb2++) {
        check_cluster_rows(nb2, 0u);
        check_cluster_rows(nb2, 1u);
        check_cluster_rows(nb2, 2u);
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
        cmocka_unit_test(test_grouped_schur_equals_dense),
        cmocka_unit_test(test_grouped_block_diagonal_equals_dense),
        cmocka_unit_test(test_anti_windup_unsaturated_is_the_original),
        cmocka_unit_test(test_anti_windup_feeds_the_applied_output),
        cmocka_unit_test(test_check_groups),
        cmocka_unit_test(test_modal_fast_path_every_length),
        cmocka_unit_test(test_cluster_rows_fast_path),
        cmocka_unit_test(test_delta_rows),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
