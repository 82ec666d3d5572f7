/* LCM HAL without a network: raw bytes -> hal_lcm_handle_sensor_bytes -> receive. */
#include <math.h>
#include <string.h>

#include "test_common.h"
#include "fixture_gains.h"
#include "hal_lcm.h"
#include "damperctl_msgs_actuator_command_t.h"
#include "damperctl_msgs_controller_status_t.h"
#include "damperctl_msgs_sensor_sample_t.h"

static fw_app_t app;
static hal_lcm_t hal_lcm;
static hal_t hal;
static uint8_t bytes[256];

static int setup(void **state)
{
    (void)state;
    assert_true(fw_app_init(&app, &fixture_force_gains));
    hal_lcm_init(&hal_lcm, &app);
    hal = hal_lcm_hal(&hal_lcm);
    return 0;
}

/* A valid encoding of seq with n_y measurements (y[i] = i + 0.5). */
static int encode_sample(int64_t seq, int8_t n_y)
{
    damperctl_msgs_sensor_sample_t msg;
    int i, len;
    memset(&msg, 0, sizeof(msg));
    msg.utime = 1000 * seq;
    msg.seq = seq;
    msg.n_y = n_y;
    for (i = 0; i < 8; i++) {
        msg.y[i] = (float)i + 0.5f;
    }
    len = damperctl_msgs_sensor_sample_t_encode(bytes, 0, (int)sizeof(bytes), &msg);
    assert_true(len > 0);
    return len;
}

static void assert_nothing_delivered(void)
{
    fw_sample_t s;
    assert_int_equal(hal.receive(hal.ctx, &s, 0), HAL_RX_TIMEOUT);
}

static fw_status_t status_now(void)
{
    fw_status_t st;
    fw_app_status(&app, 0, &st);
    return st;
}

static void test_good_bytes_delivered(void **state)
{
    fw_sample_t s;
    const int len = encode_sample(7, 2);
    (void)state;
    assert_int_equal(len, hal_lcm.sensor_max_bytes);
    assert_int_equal(hal_lcm_handle_sensor_bytes(&hal_lcm, bytes, (size_t)len), HAL_LCM_RX_DELIVERED);
    assert_int_equal(hal.receive(hal.ctx, &s, 0), HAL_RX_SAMPLE);
    assert_int_equal(s.seq, 7);
    assert_int_equal(s.utime, 7000);
    assert_int_equal(s.n_y, 2);
    assert_true(s.y[0] == 0.5f && s.y[1] == 1.5f);
    assert_true(s.y[2] == 0.0f && s.y[7] == 0.0f); /* entries >= n_y are zeroed */
    assert_nothing_delivered();                    /* consumed */
    assert_int_equal(status_now().rx_malformed, 0);
    assert_int_equal(status_now().rx_oversized, 0);
}

static void test_bad_fingerprint(void **state)
{
    const int len = encode_sample(1, 2);
    (void)state;
    bytes[3] ^= 0x10; /* inside the 8-byte type hash */
    assert_int_equal(hal_lcm_handle_sensor_bytes(&hal_lcm, bytes, (size_t)len), HAL_LCM_RX_MALFORMED);
    assert_nothing_delivered();
    assert_int_equal(status_now().rx_malformed, 1);
}

static void test_truncated(void **state)
{
    const int len = encode_sample(1, 2);
    const size_t cuts[] = {0, 1, 7, 8, 16, 24, (size_t)len - 4, (size_t)len - 1};
    unsigned i;
    (void)state;
    for (i = 0; i < sizeof(cuts) / sizeof(cuts[0]); i++) {
        assert_int_equal(hal_lcm_handle_sensor_bytes(&hal_lcm, bytes, cuts[i]), HAL_LCM_RX_MALFORMED);
        assert_nothing_delivered();
    }
    assert_int_equal(status_now().rx_malformed, (int)(sizeof(cuts) / sizeof(cuts[0])));
}

static void test_oversized(void **state)
{
    const int len = encode_sample(1, 2);
    (void)state;
    bytes[len] = 0; /* valid message + trailing garbage still decodes: must be caught */
    assert_int_equal(hal_lcm_handle_sensor_bytes(&hal_lcm, bytes, (size_t)len + 1), HAL_LCM_RX_OVERSIZED);
    assert_int_equal(hal_lcm_handle_sensor_bytes(&hal_lcm, bytes, sizeof(bytes)), HAL_LCM_RX_OVERSIZED);
    assert_nothing_delivered();
    assert_int_equal(status_now().rx_oversized, 2);
    assert_int_equal(status_now().rx_malformed, 0);
}

static void test_n_y_out_of_range(void **state)
{
    int len;
    (void)state;
    len = encode_sample(1, 9);
    assert_int_equal(hal_lcm_handle_sensor_bytes(&hal_lcm, bytes, (size_t)len), HAL_LCM_RX_MALFORMED);
    len = encode_sample(1, -1);
    assert_int_equal(hal_lcm_handle_sensor_bytes(&hal_lcm, bytes, (size_t)len), HAL_LCM_RX_MALFORMED);
    assert_nothing_delivered();
    assert_int_equal(status_now().rx_malformed, 2);
    /* n_y = 0 and 8 are well-formed (the supervisor judges the count, not the HAL) */
    len = encode_sample(1, 0);
    assert_int_equal(hal_lcm_handle_sensor_bytes(&hal_lcm, bytes, (size_t)len), HAL_LCM_RX_DELIVERED);
    len = encode_sample(2, 8);
    assert_int_equal(hal_lcm_handle_sensor_bytes(&hal_lcm, bytes, (size_t)len), HAL_LCM_RX_DELIVERED);
}

/* Garbage in between does not stop the loop: every good message still gets a command. */
static void test_loop_goes_on(void **state)
{
    int64_t seq;
    int64_t commands = 0;
    (void)state;
    for (seq = 0; seq < 100; seq++) {
        fw_sample_t s;
        fw_command_t cmd;
        int len = encode_sample(seq, 2);
        bytes[0] ^= 0xFF;
        (void)hal_lcm_handle_sensor_bytes(&hal_lcm, bytes, (size_t)len); /* bad hash */
        bytes[0] ^= 0xFF;
        (void)hal_lcm_handle_sensor_bytes(&hal_lcm, bytes, (size_t)len - 3); /* truncated */
        (void)hal_lcm_handle_sensor_bytes(&hal_lcm, bytes, (size_t)len + 5); /* oversized */
        assert_int_equal(hal_lcm_handle_sensor_bytes(&hal_lcm, bytes, (size_t)len), HAL_LCM_RX_DELIVERED);
        assert_int_equal(hal.receive(hal.ctx, &s, 0), HAL_RX_SAMPLE);
        assert_true(fw_app_on_sample(&app, &s, &cmd));
        assert_int_equal(cmd.sample_seq, seq);
        commands++;
    }
    assert_int_equal(status_now().steps, commands);
    assert_int_equal(status_now().rx_malformed, 200);
    assert_int_equal(status_now().rx_oversized, 100);
}

static void test_command_encoding_round_trip(void **state)
{
    fw_command_t cmd;
    damperctl_msgs_actuator_command_t msg;
    int len;
    (void)state;
    memset(&cmd, 0, sizeof(cmd));
    cmd.utime = 99;
    cmd.seq = 5;
    cmd.sample_seq = 77;
    cmd.mode = FW_MODE_CONTROL;
    cmd.n_u = 2;
    cmd.force[0] = -123.5f;
    cmd.force[1] = 4.0f;
    cmd.voltage[1] = 2.25f;
    len = hal_lcm_encode_command(&hal_lcm, &cmd);
    assert_true(len > 0);
    assert_int_equal(damperctl_msgs_actuator_command_t_decode(hal_lcm.tx_buf, 0, len, &msg), len);
    assert_int_equal(msg.utime, 99);
    assert_int_equal(msg.seq, 5);
    assert_int_equal(msg.sample_seq, 77);
    assert_int_equal(msg.mode, DAMPERCTL_MSGS_ACTUATOR_COMMAND_T_MODE_CONTROL);
    assert_int_equal(msg.n_u, 2);
    assert_true(msg.force[0] == -123.5f && msg.force[1] == 4.0f && msg.voltage[1] == 2.25f);
}

static void test_status_encoding_round_trip(void **state)
{
    fw_status_t st;
    damperctl_msgs_controller_status_t msg;
    fw_sample_t s = make_sample(3, 2, NAN, 0.0f);
    fw_command_t cmd;
    int len;
    (void)state;
    assert_true(fw_app_on_sample(&app, &s, &cmd)); /* trip: FAILSAFE, NONFINITE */
    fw_app_note_rx_error(&app, FW_RX_OVERSIZED);
    fw_app_status(&app, 1234, &st);
    st.seq = 8;
    len = hal_lcm_encode_status(&hal_lcm, &st);
    assert_true(len > 0);
    memset(&msg, 0, sizeof(msg));
    assert_int_equal(damperctl_msgs_controller_status_t_decode(hal_lcm.tx_buf, 0, len, &msg), len);
    assert_int_equal(msg.utime, 1234);
    assert_int_equal(msg.seq, 8);
    assert_int_equal(msg.state, DAMPERCTL_MSGS_CONTROLLER_STATUS_T_STATE_FAILSAFE);
    assert_int_equal(msg.fault_reason, DAMPERCTL_MSGS_CONTROLLER_STATUS_T_FAULT_NONFINITE);
    assert_string_equal(msg.controller, "fixture_force");
    assert_int_equal(msg.steps, 1);
    assert_int_equal(msg.last_sample_seq, 3);
    assert_int_equal(msg.rx_oversized, 1);
    assert_int_equal(msg.faults, 1);
    damperctl_msgs_controller_status_t_decode_cleanup(&msg);
}

/* The firmware's FW_* constants must equal the message constants. */
static void test_constants_match_messages(void **state)
{
    (void)state;
    assert_int_equal(FW_MODE_CONTROL, DAMPERCTL_MSGS_ACTUATOR_COMMAND_T_MODE_CONTROL);
    assert_int_equal(FW_MODE_PASSIVE, DAMPERCTL_MSGS_ACTUATOR_COMMAND_T_MODE_PASSIVE);
    assert_int_equal(FW_MODE_FAILSAFE, DAMPERCTL_MSGS_ACTUATOR_COMMAND_T_MODE_FAILSAFE);
    assert_int_equal(FW_STATE_INIT, DAMPERCTL_MSGS_CONTROLLER_STATUS_T_STATE_INIT);
    assert_int_equal(FW_STATE_RUN, DAMPERCTL_MSGS_CONTROLLER_STATUS_T_STATE_RUN);
    assert_int_equal(FW_STATE_FAILSAFE, DAMPERCTL_MSGS_CONTROLLER_STATUS_T_STATE_FAILSAFE);
    assert_int_equal(FW_STATE_PASSIVE, DAMPERCTL_MSGS_CONTROLLER_STATUS_T_STATE_PASSIVE);
    assert_int_equal(FW_FAULT_NONFINITE, DAMPERCTL_MSGS_CONTROLLER_STATUS_T_FAULT_NONFINITE);
    assert_int_equal(FW_FAULT_RANGE, DAMPERCTL_MSGS_CONTROLLER_STATUS_T_FAULT_RANGE);
    assert_int_equal(FW_FAULT_STALE, DAMPERCTL_MSGS_CONTROLLER_STATUS_T_FAULT_STALE);
    assert_int_equal(FW_FAULT_COUNT, DAMPERCTL_MSGS_CONTROLLER_STATUS_T_FAULT_COUNT);
    assert_int_equal(FW_FAULT_OUTPUT, DAMPERCTL_MSGS_CONTROLLER_STATUS_T_FAULT_OUTPUT);
    assert_int_equal(FW_MAX_NY, (int)(sizeof(((damperctl_msgs_sensor_sample_t *)0)->y) / sizeof(float)));
    assert_int_equal(FW_MAX_NU, (int)(sizeof(((damperctl_msgs_actuator_command_t *)0)->force) / sizeof(float)));
}

#define T(f) cmocka_unit_test_setup(f, setup)
int main(void)
{
    const struct CMUnitTest tests[] = {
        T(test_good_bytes_delivered), T(test_bad_fingerprint), T(test_truncated),
        T(test_oversized), T(test_n_y_out_of_range), T(test_loop_goes_on),
        T(test_command_encoding_round_trip), T(test_status_encoding_round_trip),
        T(test_constants_match_messages),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
