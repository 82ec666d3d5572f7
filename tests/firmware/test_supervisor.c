/* Supervisor transitions, through fw_app (what the loop sees) and directly. */
#include <math.h>
#include <string.h>

#include "test_common.h"
#include "fixture_gains.h"
#include "supervisor.h"

static fw_app_t app;

static int setup_force_app(void **state)
{
    (void)state;
    assert_true(fw_app_init(&app, &fixture_force_gains));
    return 0;
}

static int64_t next_seq;

/* Feeds one sample; every sample here has a new seq, so it must be accepted. */
static fw_command_t feed(float y0, float y1, int8_t n_y)
{
    fw_command_t cmd;
    fw_sample_t s = make_sample(next_seq++, n_y, y0, y1);
    memset(&cmd, 0xA5, sizeof(cmd));
    assert_true(fw_app_on_sample(&app, &s, &cmd));
    return cmd;
}

static fw_command_t feed_good(void)
{
    return feed(1.0f, 0.01f, 2);
}

static fw_status_t status_now(void)
{
    fw_status_t st;
    fw_app_status(&app, 0, &st);
    return st;
}

static void assert_failsafe_command(const fw_command_t *cmd)
{
    unsigned i;
    assert_int_equal(cmd->mode, FW_MODE_FAILSAFE);
    assert_int_equal(cmd->n_u, 1);
    for (i = 0; i < FW_MAX_NU; i++) {
        assert_true(cmd->force[i] == 0.0f);
        assert_true(cmd->voltage[i] == 0.0f);
    }
}

static void start_running(void)
{
    fw_command_t cmd;
    next_seq = 0;
    assert_int_equal(fw_app_state(&app), FW_STATE_INIT);
    cmd = feed_good();
    assert_int_equal(cmd.mode, FW_MODE_CONTROL);
    assert_int_equal(fw_app_state(&app), FW_STATE_RUN);
    assert_true(fw_app_take_transition(&app)); /* INIT -> RUN */
    assert_false(fw_app_take_transition(&app));
}

static void expect_trip(float y0, float y1, int8_t n_y, int32_t reason)
{
    fw_command_t cmd;
    fw_status_t st;
    start_running();
    cmd = feed(y0, y1, n_y);
    assert_failsafe_command(&cmd);
    st = status_now();
    assert_int_equal(st.state, FW_STATE_FAILSAFE);
    assert_int_equal(st.fault_reason, reason);
    assert_int_equal(st.faults, 1);
    assert_true(fw_app_take_transition(&app));
    /* the loop goes on: the next (good) sample still gets a passive command */
    cmd = feed_good();
    assert_failsafe_command(&cmd);
    assert_int_equal(status_now().steps, 3);
}

static void test_trip_on_nan(void **state)       { (void)state; expect_trip(NAN, 0.0f, 2, FW_FAULT_NONFINITE); }
static void test_trip_on_inf(void **state)       { (void)state; expect_trip(1.0f, INFINITY, 2, FW_FAULT_NONFINITE); }
static void test_trip_on_minus_inf(void **state) { (void)state; expect_trip(-INFINITY, 0.0f, 2, FW_FAULT_NONFINITE); }
static void test_trip_on_range_high(void **state){ (void)state; expect_trip(1.0f, 0.21f, 2, FW_FAULT_RANGE); }
static void test_trip_on_range_low(void **state) { (void)state; expect_trip(-50.5f, 0.0f, 2, FW_FAULT_RANGE); }
static void test_trip_on_count_low(void **state) { (void)state; expect_trip(1.0f, 0.0f, 1, FW_FAULT_COUNT); }
static void test_trip_on_count_zero(void **state){ (void)state; expect_trip(1.0f, 0.0f, 0, FW_FAULT_COUNT); }
static void test_trip_on_count_high(void **state){ (void)state; expect_trip(1.0f, 0.0f, 3, FW_FAULT_COUNT); }
static void test_trip_on_nan_and_range(void **state)
{
    (void)state;
    expect_trip(NAN, 0.5f, 2, FW_FAULT_NONFINITE | FW_FAULT_RANGE);
}

static void test_range_limits_are_inclusive(void **state)
{
    fw_command_t cmd;
    (void)state;
    start_running();
    cmd = feed(50.0f, -0.2f, 2);
    assert_int_equal(cmd.mode, FW_MODE_CONTROL);
    cmd = feed(-50.0f, 0.2f, 2);
    assert_int_equal(cmd.mode, FW_MODE_CONTROL);
    assert_int_equal(status_now().faults, 0);
    assert_int_equal(status_now().fault_reason, 0);
}

static void test_trip_on_stale(void **state)
{
    fw_command_t cmd;
    unsigned i;
    (void)state;
    start_running();
    for (i = 0; i + 1 < FW_STALE_PERIODS; i++) {
        memset(&cmd, 0, sizeof(cmd));
        assert_false(fw_app_on_missed_period(&app, 555, &cmd));
        assert_int_equal(fw_app_state(&app), FW_STATE_RUN);
    }
    assert_true(fw_app_on_missed_period(&app, 555, &cmd));
    assert_failsafe_command(&cmd);
    assert_int_equal(cmd.utime, 555);
    assert_int_equal(cmd.sample_seq, next_seq - 1);
    assert_int_equal(cmd.seq, 1); /* one command after the first sample's */
    assert_int_equal(status_now().state, FW_STATE_FAILSAFE);
    assert_int_equal(status_now().fault_reason, FW_FAULT_STALE);
    assert_int_equal(status_now().faults, 1);
    assert_true(fw_app_take_transition(&app));
    /* staying stale: nothing more to send, no second trip */
    assert_false(fw_app_on_missed_period(&app, 556, &cmd));
    assert_int_equal(status_now().faults, 1);
}

static void test_stale_needs_consecutive_periods(void **state)
{
    fw_command_t cmd;
    unsigned round, i;
    (void)state;
    start_running();
    for (round = 0; round < 3; round++) {
        for (i = 0; i + 1 < FW_STALE_PERIODS; i++) {
            assert_false(fw_app_on_missed_period(&app, 0, &cmd));
        }
        cmd = feed_good(); /* a new sample resets the count */
        assert_int_equal(cmd.mode, FW_MODE_CONTROL);
    }
    assert_int_equal(status_now().faults, 0);
}

static void test_no_stale_before_first_sample(void **state)
{
    fw_command_t cmd;
    unsigned i;
    (void)state;
    for (i = 0; i < 10 * FW_STALE_PERIODS; i++) {
        assert_false(fw_app_on_missed_period(&app, 0, &cmd));
    }
    assert_int_equal(fw_app_state(&app), FW_STATE_INIT);
    assert_int_equal(status_now().faults, 0);
}

/* Recovery: FW_RECOVER_SAMPLES - 1 good samples are not enough, the next one is;
 * the controller restarts from a zero state. */
static void test_recovery_after_good_samples(void **state)
{
    fw_command_t cmd;
    unsigned i;
    (void)state;
    expect_trip(NAN, 0.0f, 2, FW_FAULT_NONFINITE); /* leaves 1 good sample counted */
    for (i = 1; i + 1 < FW_RECOVER_SAMPLES; i++) {
        cmd = feed_good();
        assert_failsafe_command(&cmd);
    }
    assert_int_equal(fw_app_state(&app), FW_STATE_FAILSAFE);
    assert_false(fw_app_take_transition(&app));

    cmd = feed(3.0f, 0.0f, 2); /* good sample number FW_RECOVER_SAMPLES */
    assert_int_equal(fw_app_state(&app), FW_STATE_RUN);
    assert_int_equal(cmd.mode, FW_MODE_CONTROL);
    assert_true(fw_app_take_transition(&app));
    /* zero state: u = D y only = -10 * 3 */
    assert_true(cmd.force[0] == -30.0f);
    assert_true(cmd.voltage[0] == 0.0f);
    /* history is kept: latest reason and trip count */
    assert_int_equal(status_now().fault_reason, FW_FAULT_NONFINITE);
    assert_int_equal(status_now().faults, 1);
}

static void test_bad_sample_restarts_recovery(void **state)
{
    fw_command_t cmd;
    unsigned i;
    (void)state;
    expect_trip(NAN, 0.0f, 2, FW_FAULT_NONFINITE);
    for (i = 1; i < FW_RECOVER_SAMPLES / 2; i++) {
        (void)feed_good();
    }
    cmd = feed(1.0f, 0.0f, 1); /* count fault while already in FAILSAFE */
    assert_failsafe_command(&cmd);
    assert_int_equal(status_now().fault_reason, FW_FAULT_COUNT); /* latest fault */
    assert_int_equal(status_now().faults, 1);                   /* not a new trip */
    for (i = 0; i + 1 < FW_RECOVER_SAMPLES; i++) {
        cmd = feed_good();
        assert_failsafe_command(&cmd);
    }
    cmd = feed_good();
    assert_int_equal(cmd.mode, FW_MODE_CONTROL);
}

static void test_output_fault_resets_controller(void **state)
{
    fw_command_t cmd;
    fw_sample_t s;
    (void)state;
    assert_true(fw_app_init(&app, &fixture_diverging_gains));
    s = make_sample(0, 1, 1.0f, 0.0f);
    assert_true(fw_app_on_sample(&app, &s, &cmd)); /* x = 1e30 */
    assert_int_equal(cmd.mode, FW_MODE_CONTROL);
    s = make_sample(1, 1, 1.0f, 0.0f);
    assert_true(fw_app_on_sample(&app, &s, &cmd)); /* x overflows */
    assert_int_equal(cmd.mode, FW_MODE_FAILSAFE);
    assert_true(cmd.force[0] == 0.0f);
    assert_int_equal(status_now().state, FW_STATE_FAILSAFE);
    assert_int_equal(status_now().fault_reason, FW_FAULT_OUTPUT);
    assert_int_equal(status_now().faults, 1);
    assert_true(ss_controller_state(&app.controller.ss)[0] == 0.0f); /* reset, no NaN kept */
}

static void test_passive_config_is_not_supervised(void **state)
{
    fw_command_t cmd;
    fw_sample_t s;
    (void)state;
    assert_true(fw_app_init(&app, NULL));
    s = make_sample(0, 2, NAN, 1e9f);
    assert_true(fw_app_on_sample(&app, &s, &cmd));
    assert_int_equal(cmd.mode, FW_MODE_PASSIVE);
    assert_true(cmd.force[0] == 0.0f && cmd.voltage[0] == 0.0f);
    assert_int_equal(fw_app_state(&app), FW_STATE_PASSIVE);
    assert_true(fw_app_take_transition(&app)); /* INIT -> PASSIVE */
    assert_false(fw_app_on_missed_period(&app, 0, &cmd));
    assert_int_equal(status_now().faults, 0);
    assert_string_equal(status_now().controller, "passive");
}

/* The state machine on its own. */
static void test_supervisor_direct(void **state)
{
    supervisor_t sup;
    const float good[2] = {0.0f, 0.0f}, nan[2] = {NAN, 0.0f};
    unsigned i;
    (void)state;
    supervisor_init(&sup);
    assert_int_equal(supervisor_check_sample(&fixture_force_gains, 2, good), 0);
    assert_int_equal(supervisor_check_sample(&fixture_force_gains, 2, nan), FW_FAULT_NONFINITE);
    assert_int_equal(supervisor_check_sample(&fixture_force_gains, -1, good), FW_FAULT_COUNT);
    assert_int_equal(supervisor_on_sample(&sup, 0), SUPERVISOR_CONTROL);
    assert_int_equal(supervisor_on_sample(&sup, FW_FAULT_RANGE), SUPERVISOR_FAILSAFE);
    for (i = 0; i + 1 < FW_RECOVER_SAMPLES; i++) {
        assert_int_equal(supervisor_on_sample(&sup, 0), SUPERVISOR_FAILSAFE);
    }
    assert_int_equal(supervisor_on_sample(&sup, 0), SUPERVISOR_RESET_AND_CONTROL);
    assert_int_equal(sup.state, FW_STATE_RUN);
    supervisor_on_output_fault(&sup);
    assert_int_equal(sup.state, FW_STATE_FAILSAFE);
    assert_int_equal(sup.faults, 2);
}

#define T(f) cmocka_unit_test_setup(f, setup_force_app)
int main(void)
{
    const struct CMUnitTest tests[] = {
        T(test_trip_on_nan), T(test_trip_on_inf), T(test_trip_on_minus_inf),
        T(test_trip_on_range_high), T(test_trip_on_range_low),
        T(test_trip_on_count_low), T(test_trip_on_count_zero), T(test_trip_on_count_high),
        T(test_trip_on_nan_and_range), T(test_range_limits_are_inclusive),
        T(test_trip_on_stale), T(test_stale_needs_consecutive_periods),
        T(test_no_stale_before_first_sample),
        T(test_recovery_after_good_samples), T(test_bad_sample_restarts_recovery),
        T(test_output_fault_resets_controller), T(test_passive_config_is_not_supervised),
        cmocka_unit_test(test_supervisor_direct),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
