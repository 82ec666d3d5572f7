/* The CAN HAL (hal_can.c) and the CAN firmware loop (fw_can_loop.c) over a fake frame port with a
 * fake clock: start-up heartbeat, FW_CONFIG in INIT only, lockstep answers, a repeated sample
 * answered (lockstep) or stale (real time), rejected frames counted in the app, status request,
 * and the SysTick-style real-time mode with its stale trip. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "damperctl.h"
#include "fixture_gains.h"
#include "fw_can.h"
#include "fw_can_loop.h"

#define QMAX 256

typedef struct {
    fw_can_frame_t in[QMAX];
    unsigned in_head, in_tail;
    int64_t in_time[QMAX];     /* frame i becomes visible at this time */
    fw_can_frame_t out[QMAX];
    unsigned n_out;
    int64_t now;
} fake_port_t;

static fake_port_t port;
static fw_app_t app;
static hal_can_t can;
static fw_can_loop_t loop;
static const fw_gains_t *const designs[] = {&fixture_force_gains, &fixture_clipped_gains, NULL};

static int fake_send(void *ctx, const fw_can_frame_t *f)
{
    fake_port_t *p = (fake_port_t *)ctx;
    assert_true(p->n_out < QMAX);
    p->out[p->n_out++] = *f;
    return 0;
}

static int fake_recv(void *ctx, fw_can_frame_t *f, int64_t timeout_ns)
{
    fake_port_t *p = (fake_port_t *)ctx;
    if (p->in_tail != p->in_head) {
        if (p->in_time[p->in_tail] > p->now) {
            if (timeout_ns == 0 || (timeout_ns > 0 && p->now + timeout_ns < p->in_time[p->in_tail])) {
                p->now += timeout_ns > 0 ? timeout_ns : 0;
                return 0;
            }
            p->now = p->in_time[p->in_tail];
        }
        *f = p->in[p->in_tail++];
        return 1;
    }
    if (timeout_ns < 0) {
        return -1; /* nothing will ever come: end the test loop */
    }
    p->now += timeout_ns;
    return 0;
}

static int64_t fake_now(void *ctx)
{
    return ((fake_port_t *)ctx)->now;
}

static void fake_sleep(void *ctx, int64_t deadline)
{
    fake_port_t *p = (fake_port_t *)ctx;
    if (deadline > p->now) {
        p->now = deadline;
    }
}

static void push_at(const fw_can_frame_t *f, unsigned n, int64_t t)
{
    unsigned i;
    for (i = 0; i < n; i++) {
        port.in_time[port.in_head] = t;
        port.in[port.in_head++] = f[i];
    }
}

static void push_sample(uint8_t counter, float y0, float y1, int64_t t)
{
    fw_can_frame_t f[2];
    const float y[2] = {y0, y1};
    fw_can_encode_sample(counter, 2, y, f);
    push_at(f, 2, t);
}

static void push_config(uint8_t counter, uint8_t command, uint8_t mode, const char *name, uint16_t every)
{
    fw_can_frame_t f;
    fw_can_config_t c;
    c.command = command;
    c.mode = mode;
    c.status_every = every;
    c.controller_id = fw_can_name_id(name);
    fw_can_encode_config(counter, &c, &f);
    push_at(&f, 1, port.now);
}

static int setup(void **state)
{
    fw_can_port_t p;
    (void)state;
    memset(&port, 0, sizeof(port));
    p.ctx = &port;
    p.send = fake_send;
    p.recv = fake_recv;
    p.now_ns = fake_now;
    p.sleep_until_ns = fake_sleep;
    (void)fw_app_init(&app, NULL);
    hal_can_init(&can, &app, p);
    fw_can_loop_init(&loop, &app, &can, designs, 2, FW_CAN_MODE_LOCKSTEP, 0, NULL);
    return 0;
}

/* decoded FW_STATUS..FW_IDENT of the status starting at out[i] */
static void status_at(unsigned i, struct damperctl_fw_status_t *st, struct damperctl_fw_ident_t *id)
{
    assert_true(i + 4 <= port.n_out);
    assert_int_equal(port.out[i].id, FW_CAN_ID_STATUS);
    assert_int_equal(port.out[i + 2].id, FW_CAN_ID_IDENT);
    assert_true(fw_can_check(&port.out[i]));
    assert_int_equal(damperctl_fw_status_unpack(st, port.out[i].data, 8), 0);
    assert_int_equal(damperctl_fw_ident_unpack(id, port.out[i + 2].data, 8), 0);
}

static void test_init_heartbeat_and_config(void **state)
{
    struct damperctl_fw_status_t st;
    struct damperctl_fw_ident_t id;
    (void)state;
    /* no input: a status every 50 ms while INIT (each iteration waits for the next one) */
    assert_true(fw_can_loop_once(&loop));
    assert_int_equal(port.n_out, 4);
    assert_int_equal(port.now, FW_CAN_LOOP_INIT_STATUS_NS);
    status_at(0, &st, &id);
    assert_int_equal(st.state, FW_STATE_INIT);
    assert_int_equal(id.controller_id, 0);
    assert_true(fw_can_loop_once(&loop));
    assert_int_equal(port.n_out, 8);
    assert_int_equal(port.now, 2 * FW_CAN_LOOP_INIT_STATUS_NS);
    /* an unknown design is refused; the answer is a status with the old configuration */
    push_config(0, FW_CAN_CMD_CONFIGURE, FW_CAN_MODE_LOCKSTEP, "no_such_design", 0);
    assert_true(fw_can_loop_once(&loop)); /* frame -> pending config */
    assert_true(fw_can_loop_once(&loop)); /* applied (refused) -> status */
    assert_int_equal(loop.configs_rejected, 1);
    status_at(port.n_out - 4, &st, &id);
    assert_int_equal(id.controller_id, 0);
    /* a known one is taken */
    push_config(1, FW_CAN_CMD_CONFIGURE, FW_CAN_MODE_LOCKSTEP, "fixture_force", 7);
    assert_true(fw_can_loop_once(&loop));
    assert_true(fw_can_loop_once(&loop));
    assert_int_equal(loop.configs_applied, 1);
    status_at(port.n_out - 4, &st, &id);
    assert_int_equal(id.controller_id, fw_can_name_id("fixture_force"));
    assert_int_equal(st.state, FW_STATE_INIT);
    assert_ptr_equal(app.gains, &fixture_force_gains);
    assert_int_equal(loop.status_every, 7);
}

static void test_lockstep_answers_each_sample(void **state)
{
    unsigned k, n0;
    (void)state;
    push_config(0, FW_CAN_CMD_CONFIGURE, FW_CAN_MODE_LOCKSTEP, "fixture_force", 0);
    assert_true(fw_can_loop_once(&loop));
    assert_true(fw_can_loop_once(&loop));
    for (k = 0; k < 20; k++) {
        fw_can_act_t a;
        push_sample((uint8_t)(k & 15), 1.0f, 0.01f, port.now);
        n0 = port.n_out;
        assert_true(fw_can_loop_once(&loop)); /* both frames, one step, one command */
        while (n0 < port.n_out && port.out[n0].id != FW_CAN_ID_ACT_CMD0) {
            n0++; /* a status first (the INIT heartbeat was due) */
        }
        assert_true(n0 < port.n_out);
        assert_true(fw_can_check(&port.out[n0]));
        assert_true(fw_can_decode_act(&port.out[n0], &a));
        assert_int_equal(a.sample_counter, k & 15);
        assert_int_equal(a.num_u, 1);
        assert_int_equal(a.mode, FW_MODE_CONTROL);
        if (k == 0) {
            assert_float_equal(a.force, -10.0f, 1e-5); /* u = -10 y0 on a zero state */
        }
    }
    assert_int_equal(app.steps, 20);
    assert_int_equal(fw_app_state(&app), FW_STATE_RUN);
    /* configuration is refused once running; a status request is answered */
    /* (in RUN the loop blocks for input: the fake port then reports the end of its stream) */
    push_config(1, FW_CAN_CMD_CONFIGURE, FW_CAN_MODE_LOCKSTEP, "fixture_clipped", 0);
    assert_true(fw_can_loop_once(&loop));
    (void)fw_can_loop_once(&loop);
    assert_int_equal(loop.configs_rejected, 1);
    assert_ptr_equal(app.gains, &fixture_force_gains);
    n0 = port.n_out;
    push_config(2, FW_CAN_CMD_STATUS_REQUEST, 0, "passive", 0);
    assert_true(fw_can_loop_once(&loop));
    (void)fw_can_loop_once(&loop);
    assert_int_equal(port.n_out, n0 + 4);
    {
        struct damperctl_fw_status_t st;
        struct damperctl_fw_ident_t id;
        status_at(n0, &st, &id);
        assert_int_equal(st.state, FW_STATE_RUN);
        assert_int_equal(st.steps, 20);
    }
}

/* docs/INTERFACES.md "Lockstep protocol": the last sample again (the simulator asking again, e.g.
 * at the end of the run) is answered with the command already sent for it and a status, without
 * stepping; not a bus error. */
static void test_lockstep_repeated_sample_answered(void **state)
{
    unsigned k, n0, i;
    fw_can_act_t first, again;
    bool got_first = false;
    struct damperctl_fw_status_t st;
    struct damperctl_fw_ident_t id;
    (void)state;
    push_config(0, FW_CAN_CMD_CONFIGURE, FW_CAN_MODE_LOCKSTEP, "fixture_force", 0);
    assert_true(fw_can_loop_once(&loop));
    assert_true(fw_can_loop_once(&loop));
    for (k = 0; k < 3; k++) {
        push_sample((uint8_t)k, 1.0f + (float)k, 0.01f, port.now);
        n0 = port.n_out;
        assert_true(fw_can_loop_once(&loop));
        for (i = n0; i < port.n_out; i++) {
            if (k == 2 && fw_can_decode_act(&port.out[i], &first)) {
                got_first = true;
            }
        }
    }
    assert_true(got_first);
    assert_int_equal(app.steps, 3);
    n0 = port.n_out;
    push_sample(2, 3.0f, 0.01f, port.now); /* sample 2 again */
    assert_true(fw_can_loop_once(&loop));
    assert_int_equal(port.n_out, n0 + 1 + 4); /* the command (1 actuator), then a status */
    assert_true(fw_can_check(&port.out[n0]));
    assert_true(fw_can_decode_act(&port.out[n0], &again));
    assert_int_equal(again.sample_counter, 2);
    assert_int_equal(again.mode, first.mode);
    assert_float_equal(again.force, first.force, 0.0f);
    assert_true(again.counter != first.counter); /* a new frame on the bus, not a stale one */
    status_at(n0 + 1, &st, &id);
    assert_int_equal(st.steps, 3);
    assert_int_equal(app.steps, 3);
    assert_int_equal(app.rx_duplicate, 0);
    assert_int_equal(app.rx_malformed, 0);
    assert_int_equal(can.rx.stats.counter_errors, 0);
    assert_int_equal(can.rx.stats.repeats, 1);
    /* and the run goes on with the next sample */
    push_sample(3, 1.0f, 0.01f, port.now);
    assert_true(fw_can_loop_once(&loop));
    assert_int_equal(app.steps, 4);
}

/* Real time: a whole sample repeated is a frozen sender: stale, rejected and counted. */
static void test_realtime_repeated_sample_is_stale(void **state)
{
    unsigned k;
    (void)state;
    push_config(0, FW_CAN_CMD_CONFIGURE, FW_CAN_MODE_REALTIME, "fixture_force", 0);
    assert_true(fw_can_loop_once(&loop));
    push_sample(4, 1.0f, 0.0f, port.now + FW_PERIOD_NS / 2);
    push_sample(4, 1.0f, 0.0f, port.now + FW_PERIOD_NS + FW_PERIOD_NS / 2);
    for (k = 0; k < 3; k++) {
        assert_true(fw_can_loop_once(&loop));
    }
    assert_int_equal(app.steps, 1);
    assert_int_equal(can.rx.stats.counter_errors, 2);
    assert_int_equal(can.rx.stats.repeats, 0);
    assert_int_equal(app.rx_malformed, 2);
}

static void test_rejected_frames_counted_in_app(void **state)
{
    fw_can_frame_t f[2];
    const float y[2] = {1.0f, 0.0f};
    (void)state;
    push_config(0, FW_CAN_CMD_CONFIGURE, FW_CAN_MODE_LOCKSTEP, "fixture_force", 0);
    assert_true(fw_can_loop_once(&loop));
    assert_true(fw_can_loop_once(&loop));
    fw_can_encode_sample(3, 2, y, f);
    f[1].data[5] ^= 0x10; /* corrupted checksum */
    push_at(f, 2, port.now);
    push_at(&f[0], 1, port.now); /* stale counter */
    {
        unsigned guard = 0;
        while (port.in_tail != port.in_head && guard++ < 10) {
            assert_true(fw_can_loop_once(&loop));
        }
    }
    assert_int_equal(can.rx.stats.checksum_errors, 1);
    assert_int_equal(can.rx.stats.counter_errors, 1);
    assert_int_equal(app.rx_malformed, 2);
    assert_int_equal(app.steps, 0);
}

static void test_realtime_fixed_rate_and_stale(void **state)
{
    unsigned k, commands = 0, failsafe = 0;
    (void)state;
    push_config(0, FW_CAN_CMD_CONFIGURE, FW_CAN_MODE_REALTIME, "fixture_force", 0);
    assert_true(fw_can_loop_once(&loop)); /* lockstep iteration receives the config */
    /* samples arrive mid-period for 10 periods, then stop */
    for (k = 0; k < 10; k++) {
        push_sample((uint8_t)k, 1.0f, 0.0f, port.now + (int64_t)k * FW_PERIOD_NS + FW_PERIOD_NS / 2);
    }
    for (k = 0; k < 20; k++) {
        const unsigned n0 = port.n_out;
        unsigned i;
        assert_true(fw_can_loop_once(&loop));
        for (i = n0; i < port.n_out; i++) {
            fw_can_act_t a;
            if (fw_can_decode_act(&port.out[i], &a)) {
                commands++;
                failsafe += a.mode == FW_MODE_FAILSAFE;
            }
        }
    }
    assert_int_equal(loop.mode, FW_CAN_MODE_REALTIME);
    assert_int_equal(app.steps, 10);
    /* one command per sampled period, plus the failsafe command when FAULT_STALE trips */
    assert_int_equal(commands, 11);
    assert_int_equal(failsafe, 1);
    assert_int_equal(fw_app_state(&app), FW_STATE_FAILSAFE);
    assert_int_equal(app.deadline_overruns, 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup(test_init_heartbeat_and_config, setup),
        cmocka_unit_test_setup(test_lockstep_answers_each_sample, setup),
        cmocka_unit_test_setup(test_lockstep_repeated_sample_answered, setup),
        cmocka_unit_test_setup(test_realtime_repeated_sample_is_stale, setup),
        cmocka_unit_test_setup(test_rejected_frames_counted_in_app, setup),
        cmocka_unit_test_setup(test_realtime_fixed_rate_and_stale, setup),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
