/* Controller table: selection, checks, passive output, clipped-optimal law. */
#include <string.h>
#include <math.h>

#include "test_common.h"
#include "controller.h"
#include "fixture_gains.h"

static const float V_MAX = 2.25f;

typedef struct {
    float f_c, f;   /* [N] desired, measured */
    float v;        /* [V] expected */
} clipped_case_t;

/* v = v_max * H((f_c - f) f), H(0) = 0: every sign combination and the zeros. */
static void test_clipped_optimal_truth_table(void **state)
{
    static const clipped_case_t cases[] = {
        {100.0f, 50.0f, 2.25f},    /* (+)(+): |f| must grow toward f_c -> full voltage */
        {50.0f, 100.0f, 0.0f},     /* (-)(+): damper force too large -> 0 V */
        {-100.0f, -50.0f, 2.25f},  /* (-)(-) > 0 */
        {-50.0f, -100.0f, 0.0f},   /* (+)(-) < 0 */
        {100.0f, -50.0f, 0.0f},    /* opposite signs: (+)(-) < 0 */
        {-100.0f, 50.0f, 0.0f},    /* (-)(+) < 0 */
        {100.0f, 0.0f, 0.0f},      /* f = 0: product 0, H(0) = 0 */
        {-100.0f, 0.0f, 0.0f},
        {0.0f, 0.0f, 0.0f},
        {80.0f, 80.0f, 0.0f},      /* f_c = f: product 0 */
        {-80.0f, -80.0f, 0.0f},
        {0.0f, 30.0f, 0.0f},       /* f_c = 0: (-f) f < 0 */
        {0.0f, -30.0f, 0.0f},
        {1e-3f, 1e-4f, 2.25f},     /* tiny but positive */
    };
    unsigned i;
    (void)state;
    for (i = 0; i < sizeof(cases) / sizeof(cases[0]); i++) {
        const float v = clipped_optimal_voltage(cases[i].f_c, cases[i].f, V_MAX);
        if (v != cases[i].v) {
            fail_msg("case %u: f_c=%g f=%g -> %g V, expected %g V", i, (double)cases[i].f_c,
                     (double)cases[i].f, (double)v, (double)cases[i].v);
        }
    }
    assert_true(clipped_optimal_voltage(NAN, 10.0f, V_MAX) == 0.0f);
    assert_true(clipped_optimal_voltage(10.0f, NAN, V_MAX) == 0.0f);
}

/* FW_OUTPUT_OUT_OF_TREE selects the out-of-tree entry; a firmware built without FW_OUT_OF_TREE (this
 * one) refuses it by name instead of calling functions it does not have. */
static void test_out_of_tree_needs_its_build(void **state)
{
    fw_gains_t g = fixture_force_gains;
    const char *why;
    (void)state;
    g.output_kind = FW_OUTPUT_OUT_OF_TREE;
    assert_int_equal(controller_type_for(&g), CONTROLLER_OUT_OF_TREE);
    assert_string_equal(controller_name(CONTROLLER_OUT_OF_TREE), "out_of_tree");
    why = controller_check(CONTROLLER_OUT_OF_TREE, &g);
    assert_non_null(why);
    assert_non_null(strstr(why, "without an out-of-tree controller"));
    g.nu = 0;
    assert_non_null(strstr(controller_check(CONTROLLER_OUT_OF_TREE, &g), "nu must be"));
}

static void test_type_for_output_kind(void **state)
{
    fw_gains_t g = fixture_force_gains;
    (void)state;
    assert_int_equal(controller_type_for(NULL), CONTROLLER_PASSIVE);
    assert_int_equal(controller_type_for(&fixture_force_gains), CONTROLLER_STATE_SPACE);
    assert_int_equal(controller_type_for(&fixture_clipped_gains), CONTROLLER_CLIPPED_OPTIMAL);
    g.output_kind = 7;
    assert_int_equal(controller_type_for(&g), CONTROLLER_COUNT);
    assert_non_null(controller_check(CONTROLLER_COUNT, &g));
    assert_string_equal(controller_name(CONTROLLER_CLIPPED_OPTIMAL), "clipped_optimal");
    assert_string_equal(controller_name(CONTROLLER_COUNT), "invalid");
}

static void test_checks(void **state)
{
    static const int8_t index_too_big[] = {2};
    static const int8_t index_negative[] = {-1};
    fw_gains_t g;
    (void)state;
    assert_null(controller_check(CONTROLLER_PASSIVE, NULL));
    assert_null(controller_check(CONTROLLER_STATE_SPACE, &fixture_force_gains));
    assert_null(controller_check(CONTROLLER_CLIPPED_OPTIMAL, &fixture_clipped_gains));
    /* the force design lacks force_y_index and v_max */
    assert_non_null(controller_check(CONTROLLER_CLIPPED_OPTIMAL, &fixture_force_gains));

    g = fixture_force_gains; g.dt = 0.002f; /* gains for 500 Hz on a 1 kHz loop */
    assert_non_null(controller_check(CONTROLLER_STATE_SPACE, &g));
    g = fixture_clipped_gains; g.dt = 0.0011f;
    assert_non_null(controller_check(CONTROLLER_CLIPPED_OPTIMAL, &g));
    g = fixture_clipped_gains; g.force_y_index = NULL;
    assert_non_null(controller_check(CONTROLLER_CLIPPED_OPTIMAL, &g));
    g = fixture_clipped_gains; g.force_y_index = index_too_big;
    assert_non_null(controller_check(CONTROLLER_CLIPPED_OPTIMAL, &g));
    g = fixture_clipped_gains; g.force_y_index = index_negative;
    assert_non_null(controller_check(CONTROLLER_CLIPPED_OPTIMAL, &g));
    g = fixture_clipped_gains; g.v_max = 0.0f;
    assert_non_null(controller_check(CONTROLLER_CLIPPED_OPTIMAL, &g));
    g = fixture_clipped_gains; g.v_max = NAN;
    assert_non_null(controller_check(CONTROLLER_CLIPPED_OPTIMAL, &g));
}

static void test_passive_outputs_zero(void **state)
{
    controller_t c;
    controller_output_t out;
    const float y[2] = {40.0f, 0.1f};
    unsigned i;
    (void)state;
    controller_init(&c, CONTROLLER_PASSIVE, NULL);
    assert_true(controller_test(&c));
    out.n_u = 9;
    for (i = 0; i < FW_MAX_NU; i++) {
        out.force[i] = out.voltage[i] = 123.0f;
    }
    assert_true(controller_update(&c, y, &out));
    assert_int_equal(out.n_u, 0);
    for (i = 0; i < FW_MAX_NU; i++) {
        assert_true(out.force[i] == 0.0f && out.voltage[i] == 0.0f);
    }
}

static void test_state_space_has_zero_voltage(void **state)
{
    controller_t c;
    controller_output_t out;
    const float y[2] = {3.0f, 0.0f};
    (void)state;
    controller_init(&c, CONTROLLER_STATE_SPACE, &fixture_force_gains);
    assert_true(controller_test(&c));
    assert_true(controller_update(&c, y, &out));
    assert_int_equal(out.n_u, 1);
    assert_true(out.force[0] == -30.0f);
    assert_true(out.voltage[0] == 0.0f);
    assert_true(out.force[1] == 0.0f); /* unused entries are zero */
}

/* Through the table: force[] carries f_c, voltage[] the clipped law on y[force_y_index]. */
static void test_clipped_through_table(void **state)
{
    controller_t c;
    controller_output_t out;
    float y[2];
    (void)state;
    controller_init(&c, CONTROLLER_CLIPPED_OPTIMAL, &fixture_clipped_gains);
    assert_true(controller_test(&c));

    y[0] = 2.0f; y[1] = 50.0f;       /* f_c = 200 N, f = 50 N: (150)(50) > 0 */
    assert_true(controller_update(&c, y, &out));
    assert_true(out.force[0] == 200.0f);
    assert_true(out.voltage[0] == V_MAX);

    y[0] = 2.0f; y[1] = 300.0f;      /* f too large: 0 V */
    assert_true(controller_update(&c, y, &out));
    assert_true(out.force[0] == 200.0f);
    assert_true(out.voltage[0] == 0.0f);

    y[0] = 2.0f; y[1] = 0.0f;        /* H(0) = 0 */
    assert_true(controller_update(&c, y, &out));
    assert_true(out.voltage[0] == 0.0f);

    y[0] = -20.0f; y[1] = -100.0f;   /* f_c = -2000 -> saturated to -1000 N; (-900)(-100) > 0 */
    assert_true(controller_update(&c, y, &out));
    assert_true(out.force[0] == -1000.0f);
    assert_true(out.voltage[0] == V_MAX);

    y[0] = -20.0f; y[1] = -1500.0f;  /* saturated f_c is what the law uses: (500)(-1500) < 0 */
    assert_true(controller_update(&c, y, &out));
    assert_true(out.voltage[0] == 0.0f);
}

/* Two MR dampers through the table (the law's loop; one damper has a step of its own): a static
 * gain f_c = [100 y0, -100 y1] (no state), each output's law on its own force_y_index (y3, y2). */
static void test_clipped_two_outputs(void **state)
{
    static const float D[8] = {100.0f, 0.0f, 0.0f, 0.0f, 0.0f, -100.0f, 0.0f, 0.0f};
    static const float u_min[2] = {-1000.0f, -1000.0f}, u_max[2] = {1000.0f, 1000.0f};
    static const float y_min[4] = {-1e4f, -1e4f, -1e4f, -1e4f}, y_max[4] = {1e4f, 1e4f, 1e4f, 1e4f};
    static const int8_t idx[2] = {3, 2};
    fw_gains_t g;
    controller_t c;
    controller_output_t out;
    float y[4] = {2.0f, 1.0f, 0.0f, 0.0f};
    (void)state;
    memset(&g, 0, sizeof(g));
    g.name = "clipped2";
    g.input_hash = "test";
    g.ny = 4;
    g.nu = 2;
    g.dt = FW_DT_S;
    g.D = D;
    g.u_min = u_min;
    g.u_max = u_max;
    g.y_min = y_min;
    g.y_max = y_max;
    g.output_kind = FW_OUTPUT_CLIPPED_VOLTAGE;
    g.v_max = V_MAX;
    g.force_y_index = idx;
    assert_null(controller_check(CONTROLLER_CLIPPED_OPTIMAL, &g));
    controller_init(&c, CONTROLLER_CLIPPED_OPTIMAL, &g);
    y[3] = 50.0f;  /* damper 0: f_c 200, f 50: (150)(50) > 0 -> V_MAX */
    y[2] = -50.0f; /* damper 1: f_c -100, f -50: (-50)(-50) > 0 -> V_MAX */
    assert_true(controller_update(&c, y, &out));
    assert_int_equal(out.n_u, 2);
    assert_true(out.force[0] == 200.0f && out.force[1] == -100.0f);
    assert_true(out.voltage[0] == V_MAX && out.voltage[1] == V_MAX);
    y[2] = -150.0f; /* damper 1: f beyond f_c: (50)(-150) < 0 -> 0 V; damper 0 unchanged */
    assert_true(controller_update(&c, y, &out));
    assert_true(out.voltage[0] == V_MAX && out.voltage[1] == 0.0f);
    assert_true(out.force[2] == 0.0f && out.voltage[2] == 0.0f && out.voltage[3] == 0.0f);
}

/* Modified clipped-optimal law (Yoshida and Dyke 2004): the clipped law's switching, the voltage
 * in proportion to |f_c| / f_full up to v_max. */
static void test_modified_clipped_law(void **state)
{
    (void)state;
    /* (f_c - f) f > 0: v = v_max |f_c| / f_full */
    assert_true(fabsf(modified_clipped_voltage(250.0f, 50.0f, V_MAX, 1000.0f) - 0.5625f) < 1e-6f);
    assert_true(fabsf(modified_clipped_voltage(-500.0f, -100.0f, V_MAX, 1000.0f) - 1.125f) < 1e-6f);
    /* |f_c| >= f_full: v_max */
    assert_true(modified_clipped_voltage(1500.0f, 50.0f, V_MAX, 1000.0f) == V_MAX);
    /* the clipped law's 0 V cases stay 0 V */
    assert_true(modified_clipped_voltage(50.0f, 100.0f, V_MAX, 1000.0f) == 0.0f);
    assert_true(modified_clipped_voltage(100.0f, -50.0f, V_MAX, 1000.0f) == 0.0f);
    assert_true(modified_clipped_voltage(100.0f, 0.0f, V_MAX, 1000.0f) == 0.0f);
    assert_true(modified_clipped_voltage(NAN, 10.0f, V_MAX, 1000.0f) == 0.0f);
    assert_true(modified_clipped_voltage(10.0f, NAN, V_MAX, 1000.0f) == 0.0f);
}

/* Through the table: FW_OUTPUT_MODIFIED_CLIPPED_VOLTAGE selects it, u_max is f_full. */
static void test_modified_clipped_through_table(void **state)
{
    controller_t c;
    controller_output_t out;
    fw_gains_t g = fixture_clipped_gains;
    float y[2];
    (void)state;
    g.output_kind = FW_OUTPUT_MODIFIED_CLIPPED_VOLTAGE;
    assert_int_equal(controller_type_for(&g), CONTROLLER_MODIFIED_CLIPPED);
    assert_string_equal(controller_name(CONTROLLER_MODIFIED_CLIPPED), "modified_clipped");
    assert_null(controller_check(CONTROLLER_MODIFIED_CLIPPED, &g));
    controller_init(&c, CONTROLLER_MODIFIED_CLIPPED, &g);
    assert_true(controller_test(&c));
    y[0] = 2.0f; y[1] = 50.0f;       /* f_c = 200 N of u_max 1000 N: 0.2 v_max */
    assert_true(controller_update(&c, y, &out));
    assert_true(out.force[0] == 200.0f);
    assert_true(fabsf(out.voltage[0] - 0.2f * V_MAX) < 1e-6f);
    y[0] = -20.0f; y[1] = -100.0f;   /* saturated at -1000 N: v_max */
    assert_true(controller_update(&c, y, &out));
    assert_true(out.voltage[0] == V_MAX);
    y[0] = 2.0f; y[1] = 300.0f;      /* damper force too large: 0 V */
    assert_true(controller_update(&c, y, &out));
    assert_true(out.voltage[0] == 0.0f);
}

/* Passive-on: v_max on every output whatever the measurements, no force demand. */
static void test_constant_voltage(void **state)
{
    controller_t c;
    controller_output_t out;
    fw_gains_t g = fixture_clipped_gains;
    const float y[2] = {7.0f, -300.0f};
    (void)state;
    g.output_kind = FW_OUTPUT_CONSTANT_VOLTAGE;
    assert_int_equal(controller_type_for(&g), CONTROLLER_CONSTANT_VOLTAGE);
    assert_null(controller_check(CONTROLLER_CONSTANT_VOLTAGE, &g));
    controller_init(&c, CONTROLLER_CONSTANT_VOLTAGE, &g);
    assert_true(controller_update(&c, y, &out));
    assert_int_equal(out.n_u, g.nu);
    assert_true(out.voltage[0] == V_MAX && out.force[0] == 0.0f);
    assert_true(out.voltage[1] == 0.0f);
    g.v_max = 0.0f;
    assert_non_null(controller_check(CONTROLLER_CONSTANT_VOLTAGE, &g));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_clipped_optimal_truth_table),
        cmocka_unit_test(test_type_for_output_kind),
        cmocka_unit_test(test_out_of_tree_needs_its_build),
        cmocka_unit_test(test_checks),
        cmocka_unit_test(test_passive_outputs_zero),
        cmocka_unit_test(test_state_space_has_zero_voltage),
        cmocka_unit_test(test_clipped_through_table),
        cmocka_unit_test(test_clipped_two_outputs),
        cmocka_unit_test(test_constant_voltage),
        cmocka_unit_test(test_modified_clipped_law),
        cmocka_unit_test(test_modified_clipped_through_table),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
