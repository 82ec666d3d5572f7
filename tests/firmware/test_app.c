/* fw_app sample-level input handling: sequence numbers, echoes, counters. */
#include <math.h>
#include <string.h>

#include "test_common.h"
#include "fixture_gains.h"

static fw_app_t app;

static int setup_app(void **state)
{
    (void)state;
    assert_true(fw_app_init(&app, &fixture_force_gains));
    return 0;
}

static fw_status_t status_now(void)
{
    fw_status_t st;
    fw_app_status(&app, 42, &st);
    return st;
}

static void test_initial_status(void **state)
{
    const fw_status_t st = status_now();
    (void)state;
    assert_int_equal(st.utime, 42);
    assert_int_equal(st.state, FW_STATE_INIT);
    assert_int_equal(st.last_sample_seq, -1);
    assert_int_equal(st.steps, 0);
    assert_int_equal(st.fault_reason, 0);
    assert_string_equal(st.controller, "fixture_force");
}

static void test_first_sample_any_seq_and_echo(void **state)
{
    fw_command_t cmd;
    fw_sample_t s = make_sample(1000, 2, 1.0f, 0.0f);
    (void)state;
    s.utime = 123456789;
    assert_true(fw_app_on_sample(&app, &s, &cmd));
    assert_int_equal(cmd.sample_seq, 1000);
    assert_int_equal(cmd.utime, 123456789);
    assert_int_equal(cmd.seq, 0);
    assert_int_equal(cmd.n_u, 1);
    assert_int_equal(status_now().last_sample_seq, 1000);
    assert_int_equal(status_now().state, FW_STATE_RUN);
}

static void test_negative_first_seq(void **state)
{
    fw_command_t cmd;
    fw_sample_t s = make_sample(-5, 2, 1.0f, 0.0f);
    (void)state;
    assert_true(fw_app_on_sample(&app, &s, &cmd));
    s.seq = -4;
    assert_true(fw_app_on_sample(&app, &s, &cmd));
    assert_int_equal(cmd.sample_seq, -4);
}

static void test_duplicate_out_of_order_gap(void **state)
{
    fw_command_t cmd, untouched;
    fw_sample_t s;
    (void)state;
    s = make_sample(10, 2, 1.0f, 0.0f);
    assert_true(fw_app_on_sample(&app, &s, &cmd));

    memset(&untouched, 0x5A, sizeof(untouched));
    cmd = untouched;
    s = make_sample(10, 2, 1.0f, 0.0f); /* duplicate */
    assert_false(fw_app_on_sample(&app, &s, &cmd));
    assert_memory_equal(&cmd, &untouched, sizeof(cmd));
    s = make_sample(9, 2, 1.0f, 0.0f);  /* out of order */
    assert_false(fw_app_on_sample(&app, &s, &cmd));
    s = make_sample(3, 2, NAN, 0.0f);   /* old and bad: ignored before any check */
    assert_false(fw_app_on_sample(&app, &s, &cmd));
    assert_memory_equal(&cmd, &untouched, sizeof(cmd));
    assert_int_equal(status_now().rx_duplicate, 1);
    assert_int_equal(status_now().rx_out_of_order, 2);
    assert_int_equal(status_now().steps, 1);
    assert_int_equal(status_now().last_sample_seq, 10);
    assert_int_equal(status_now().faults, 0);

    s = make_sample(15, 2, 1.0f, 0.0f); /* gap of 4: accepted */
    assert_true(fw_app_on_sample(&app, &s, &cmd));
    assert_int_equal(cmd.sample_seq, 15);
    assert_int_equal(cmd.seq, 1);
    assert_int_equal(cmd.mode, FW_MODE_CONTROL);
    s = make_sample(14, 2, 1.0f, 0.0f); /* now older than the gap's end */
    assert_false(fw_app_on_sample(&app, &s, &cmd));
    s = make_sample(16, 2, 1.0f, 0.0f); /* and the loop goes on */
    assert_true(fw_app_on_sample(&app, &s, &cmd));
    assert_int_equal(cmd.seq, 2);
    assert_int_equal(status_now().rx_out_of_order, 3);
    assert_int_equal(status_now().steps, 3);
}

/* A long messy stream: exactly one command per accepted sample, consecutive command
 * seqs, echoed sample seqs increasing, counters equal to what was injected. */
static void test_messy_stream(void **state)
{
    test_rng_t rng = {12345};
    int64_t seq = 0, last_accepted = -1, expect_cmd_seq = 0;
    int32_t dups = 0, old = 0;
    int64_t accepted = 0;
    unsigned k;
    (void)state;
    for (k = 0; k < 20000; k++) {
        const double r = test_rng_uniform(&rng);
        fw_command_t cmd;
        fw_sample_t s;
        bool expect_accept;
        int64_t this_seq;
        if (last_accepted >= 0 && r < 0.1) {
            this_seq = last_accepted;                               /* duplicate */
            expect_accept = false;
            dups++;
        } else if (last_accepted > 0 && r < 0.2) {
            this_seq = last_accepted - 1 - (int64_t)(test_rng_uniform(&rng) * 3.0); /* old */
            expect_accept = false;
            old++;
        } else {
            seq += (r < 0.3) ? 1 + (int64_t)(test_rng_uniform(&rng) * 5.0) : 1; /* gaps */
            this_seq = seq;
            expect_accept = true;
        }
        s = make_sample(this_seq, 2, (float)test_rng_symmetric(&rng, 10.0), 0.0f);
        cmd.seq = -99;
        if (fw_app_on_sample(&app, &s, &cmd) != expect_accept) {
            fail_msg("sample %u (seq %lld): acceptance differs", k, (long long)this_seq);
        }
        if (expect_accept) {
            accepted++;
            last_accepted = this_seq;
            assert_int_equal(cmd.seq, expect_cmd_seq);
            assert_int_equal(cmd.sample_seq, this_seq);
            assert_int_equal(cmd.utime, s.utime);
            assert_int_equal(cmd.mode, FW_MODE_CONTROL);
            expect_cmd_seq++;
        } else {
            assert_int_equal(cmd.seq, -99);
        }
    }
    assert_int_equal(status_now().steps, accepted);
    assert_int_equal(status_now().rx_duplicate, dups);
    assert_int_equal(status_now().rx_out_of_order, old);
    assert_int_equal(status_now().last_sample_seq, last_accepted);
    assert_true(dups > 1000 && old > 1000);
}

static void test_counters(void **state)
{
    (void)state;
    fw_app_note_rx_error(&app, FW_RX_MALFORMED);
    fw_app_note_rx_error(&app, FW_RX_MALFORMED);
    fw_app_note_rx_error(&app, FW_RX_OVERSIZED);
    fw_app_note_overrun(&app);
    fw_app_note_step_time(&app, 800);
    fw_app_note_step_time(&app, 1200);
    fw_app_note_step_time(&app, 900);
    assert_int_equal(status_now().rx_malformed, 2);
    assert_int_equal(status_now().rx_oversized, 1);
    assert_int_equal(status_now().deadline_overruns, 1);
    assert_int_equal(status_now().step_time_max_ns, 1200);
}

/* Rejected gains: init says so and leaves a safe passive app. */
static void test_init_rejects_bad_gains(void **state)
{
    fw_gains_t g = fixture_force_gains;
    fw_command_t cmd;
    fw_sample_t s = make_sample(0, 2, 1.0f, 0.0f);
    (void)state;
    g.dt = 0.01f; /* 100 Hz gains on the 1 kHz loop */
    assert_non_null(fw_app_check_gains(&g));
    assert_false(fw_app_init(&app, &g));
    assert_true(fw_app_on_sample(&app, &s, &cmd));
    assert_int_equal(cmd.mode, FW_MODE_PASSIVE);
    assert_int_equal(fw_app_state(&app), FW_STATE_PASSIVE);
    assert_null(fw_app_check_gains(NULL));
    assert_null(fw_app_check_gains(&fixture_clipped_gains));
}

static void test_clipped_command(void **state)
{
    fw_command_t cmd;
    fw_sample_t s = make_sample(0, 2, 2.0f, 50.0f); /* f_c = 200 N, measured 50 N */
    (void)state;
    assert_true(fw_app_init(&app, &fixture_clipped_gains));
    assert_true(fw_app_on_sample(&app, &s, &cmd));
    assert_int_equal(cmd.mode, FW_MODE_CONTROL);
    assert_true(cmd.force[0] == 200.0f);
    assert_true(cmd.voltage[0] == 2.25f);
    s = make_sample(1, 2, 2.0f, 0.0f);
    assert_true(fw_app_on_sample(&app, &s, &cmd));
    assert_true(cmd.voltage[0] == 0.0f);
}

static void assert_command_equal(const fw_command_t *a, const fw_command_t *b)
{
    unsigned i;
    assert_int_equal(a->utime, b->utime);
    assert_int_equal(a->seq, b->seq);
    assert_int_equal(a->sample_seq, b->sample_seq);
    assert_int_equal(a->mode, b->mode);
    assert_int_equal(a->n_u, b->n_u);
    for (i = 0; i < FW_MAX_NU; i++) {
        assert_memory_equal(&a->force[i], &b->force[i], sizeof(float));
        assert_memory_equal(&a->voltage[i], &b->voltage[i], sizeof(float));
    }
}

/* Lockstep recovery: a repeated sample gets the command already sent, byte for byte, and the
 * controller does not step again (its state, the step count and the command seq stay). */
static void test_resend_repeats_the_last_command(void **state)
{
    fw_command_t first, again, next, ref;
    fw_sample_t s0 = make_sample(0, 2, 1.0f, 0.0f);
    fw_sample_t s1 = make_sample(1, 2, 0.5f, 0.0f);
    fw_app_t twin;
    (void)state;
    assert_false(fw_app_resend(&app, &s0, &again)); /* nothing sent yet */
    assert_true(fw_app_on_sample(&app, &s0, &first));
    assert_false(fw_app_on_sample(&app, &s0, &again)); /* the core refuses the repeat ... */
    assert_true(fw_app_resend(&app, &s0, &again));     /* ... the lockstep loop answers it */
    assert_command_equal(&first, &again);
    assert_true(fw_app_resend(&app, &s0, &again));
    assert_command_equal(&first, &again);
    assert_int_equal(app.steps, 1);
    assert_int_equal(app.resent, 2);
    /* the next sample's command is what it would be without the repeats */
    assert_true(fw_app_on_sample(&app, &s1, &next));
    assert_true(fw_app_init(&twin, &fixture_force_gains));
    assert_true(fw_app_on_sample(&twin, &s0, &ref));
    assert_true(fw_app_on_sample(&twin, &s1, &ref));
    assert_command_equal(&next, &ref);
    assert_int_equal(next.seq, 1);
    /* an older sample is a late duplicate: no answer */
    assert_false(fw_app_resend(&app, &s0, &again));
}

/* Lockstep dead peer: FAULT_STALE at once, passive command, a transition to publish. */
static void test_peer_lost_goes_passive(void **state)
{
    fw_command_t cmd;
    fw_sample_t s = make_sample(0, 2, 1.0f, 0.0f);
    (void)state;
    assert_true(fw_app_on_sample(&app, &s, &cmd));
    (void)fw_app_take_transition(&app);
    fw_app_on_peer_lost(&app, 777, &cmd);
    assert_int_equal(cmd.mode, FW_MODE_FAILSAFE);
    assert_int_equal(cmd.utime, 777);
    assert_true(cmd.force[0] == 0.0f && cmd.voltage[0] == 0.0f);
    assert_int_equal(fw_app_state(&app), FW_STATE_FAILSAFE);
    assert_int_equal(status_now().fault_reason, FW_FAULT_STALE);
    assert_true(fw_app_take_transition(&app));
    /* configured passive: the passive command, state stays PASSIVE */
    assert_true(fw_app_init(&app, NULL));
    assert_true(fw_app_on_sample(&app, &s, &cmd));
    fw_app_on_peer_lost(&app, 5, &cmd);
    assert_int_equal(cmd.mode, FW_MODE_PASSIVE);
    assert_int_equal(fw_app_state(&app), FW_STATE_PASSIVE);
}

#define T(f) cmocka_unit_test_setup(f, setup_app)
int main(void)
{
    const struct CMUnitTest tests[] = {
        T(test_initial_status), T(test_first_sample_any_seq_and_echo), T(test_negative_first_seq),
        T(test_duplicate_out_of_order_gap), T(test_messy_stream), T(test_counters),
        T(test_init_rejects_bad_gains), T(test_clipped_command),
        T(test_resend_repeats_the_last_command), T(test_peer_lost_goes_passive),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
