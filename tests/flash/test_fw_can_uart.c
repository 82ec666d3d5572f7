/* SLIP framing and the UART frame port (firmware/hal/uart/) that carries the PIL image's CAN frames. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "slip.h"
#include "uart_can_port.h"

static uint8_t rxbuf[4096];
static unsigned rx_len, rx_pos;
static uint8_t txbuf[4096];
static unsigned tx_len;
static int64_t now_ns;

static int f_getc(void *ctx)
{
    (void)ctx;
    return rx_pos < rx_len ? rxbuf[rx_pos++] : -1;
}

static void f_write(void *ctx, const uint8_t *p, unsigned n)
{
    (void)ctx;
    memcpy(&txbuf[tx_len], p, n);
    tx_len += n;
}

static int64_t f_now(void *ctx)
{
    (void)ctx;
    return now_ns;
}

static void f_wait(void *ctx, int64_t deadline)
{
    (void)ctx;
    now_ns = deadline > now_ns ? deadline : now_ns + 1000;
}

static void feed(const uint8_t *p, unsigned n)
{
    memcpy(&rxbuf[rx_len], p, n);
    rx_len += n;
}

static int setup(void **state)
{
    (void)state;
    rx_len = rx_pos = tx_len = 0;
    now_ns = 0;
    return 0;
}

static void test_slip_round_trip_with_escapes(void **state)
{
    uint8_t in[16], enc[SLIP_MAX_ENCODED];
    slip_rx_t rx;
    unsigned n, i, frames = 0;
    (void)state;
    for (i = 0; i < 16; i++) {
        in[i] = (uint8_t)(i % 2 ? SLIP_END : SLIP_ESC);
    }
    n = slip_encode(in, enc);
    assert_int_equal(n, SLIP_MAX_ENCODED); /* every byte escaped */
    slip_rx_init(&rx);
    for (i = 0; i < n; i++) {
        if (slip_rx_byte(&rx, enc[i])) {
            frames++;
            assert_memory_equal(rx.buf, in, 16);
        }
    }
    assert_int_equal(frames, 1);
    assert_int_equal(rx.bad_frames, 0);
}

static void test_slip_resync_after_garbage(void **state)
{
    uint8_t in[16], enc[SLIP_MAX_ENCODED];
    const uint8_t garbage[] = {1, 2, 3, SLIP_END, SLIP_ESC, 0x00, SLIP_END, 9, 9};
    slip_rx_t rx;
    unsigned n, i, frames = 0;
    (void)state;
    for (i = 0; i < 16; i++) {
        in[i] = (uint8_t)(0x30 + i);
    }
    slip_rx_init(&rx);
    for (i = 0; i < sizeof(garbage); i++) {
        assert_false(slip_rx_byte(&rx, garbage[i]));
    }
    n = slip_encode(in, enc);
    for (i = 0; i < n; i++) {
        frames += slip_rx_byte(&rx, enc[i]);
    }
    assert_int_equal(frames, 1);
    assert_memory_equal(rx.buf, in, 16);
    assert_int_equal(rx.bad_frames, 3); /* short frame, bad escape, tail "9 9" before the END */
}

static void test_uart_port_frames_both_ways(void **state)
{
    uart_can_port_t up;
    uart_byte_io_t io = {NULL, f_getc, f_write, f_now, f_wait, f_wait};
    fw_can_port_t p;
    fw_can_frame_t f[3], g;
    const float y[3] = {1.0f, -2.0f, 3.0f};
    uint8_t wire[16], enc[SLIP_MAX_ENCODED];
    unsigned i, n;
    (void)state;
    uart_can_port_init(&up, io);
    p = uart_can_port(&up);
    /* frames in: SLIP-framed wire images, one of them an extended frame (dropped) */
    fw_can_encode_sample(1, 3, y, f);
    for (i = 0; i < 3; i++) {
        fw_can_frame_to_wire(&f[i], wire);
        if (i == 1) {
            wire[3] = 0x80;
        }
        n = slip_encode(wire, enc);
        feed(enc, n);
    }
    assert_int_equal(p.recv(p.ctx, &g, 0), 1);
    assert_memory_equal(g.data, f[0].data, 8);
    assert_int_equal(p.recv(p.ctx, &g, 0), 1);
    assert_int_equal(g.id, f[2].id);
    assert_int_equal(up.bad_frames, 1);
    /* nothing more: timeout after waiting */
    assert_int_equal(p.recv(p.ctx, &g, 5000), 0);
    assert_true(now_ns >= 5000);
    /* frames out */
    assert_int_equal(p.send(p.ctx, &f[0]), 0);
    assert_true(tx_len >= 18);
    {
        slip_rx_t rx;
        int got = 0;
        slip_rx_init(&rx);
        for (i = 0; i < tx_len; i++) {
            if (slip_rx_byte(&rx, txbuf[i])) {
                got++;
                assert_true(fw_can_frame_from_wire(rx.buf, &g));
                assert_int_equal(g.id, f[0].id);
                assert_memory_equal(g.data, f[0].data, 8);
            }
        }
        assert_int_equal(got, 1);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup(test_slip_round_trip_with_escapes, setup),
        cmocka_unit_test_setup(test_slip_resync_after_garbage, setup),
        cmocka_unit_test_setup(test_uart_port_frames_both_ways, setup),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
