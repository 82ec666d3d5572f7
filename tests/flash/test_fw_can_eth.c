/* The Ethernet frame port (firmware/hal/eth/) that carries the PIL image's CAN frames: one packet
 * per burst of frames, flushed before the port waits; malformed packets dropped whole and counted. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "eth_can_port.h"

#define MAXP 8u
static uint8_t rx_pk[MAXP][ETH_CAN_MAX_PACKET + 64u];
static int rx_len[MAXP];
static unsigned rx_n, rx_pos;
static uint8_t tx_pk[MAXP][ETH_CAN_MAX_PACKET];
static unsigned tx_len[MAXP], tx_n;
static int64_t now_ns;
static unsigned waits, sleeps;
static const uint8_t mac[6] = {2, 0, 0, 0, 0x0D, 1};

static int f_send(void *ctx, const uint8_t *p, unsigned n)
{
    (void)ctx;
    assert_true(tx_n < MAXP);
    assert_in_range(n, ETH_CAN_MIN_PACKET, ETH_CAN_MAX_PACKET);
    memcpy(tx_pk[tx_n], p, n);
    tx_len[tx_n++] = n;
    return 0;
}

static int f_recv(void *ctx, uint8_t *p, unsigned cap)
{
    (void)ctx;
    if (rx_pos == rx_n) {
        return 0;
    }
    if ((unsigned)rx_len[rx_pos] > cap) {
        rx_pos++;
        return -1;
    }
    memcpy(p, rx_pk[rx_pos], (size_t)rx_len[rx_pos]);
    return rx_len[rx_pos++];
}

static int64_t f_now(void *ctx)
{
    (void)ctx;
    return now_ns;
}

static void f_wait(void *ctx, int64_t deadline)
{
    (void)ctx;
    waits++;
    now_ns = deadline > now_ns ? deadline : now_ns + 1000;
}

static void f_sleep(void *ctx, int64_t deadline)
{
    (void)ctx;
    sleeps++;
    now_ns = deadline;
}

static eth_can_port_t port;
static fw_can_port_t p;

static int setup(void **state)
{
    eth_packet_io_t io;
    (void)state;
    rx_n = rx_pos = tx_n = waits = sleeps = 0;
    now_ns = 0;
    io.ctx = NULL;
    io.send = f_send;
    io.recv = f_recv;
    io.now_ns = f_now;
    io.wait = f_wait;
    io.sleep_until = f_sleep;
    eth_can_port_init(&port, io, mac);
    p = eth_can_port(&port);
    return 0;
}

static fw_can_frame_t frame(uint32_t id, uint8_t seed)
{
    fw_can_frame_t f;
    unsigned i;
    f.id = id;
    f.dlc = 8;
    for (i = 0; i < 8; i++) {
        f.data[i] = (uint8_t)(seed + i);
    }
    return f;
}

/* A received packet of n frames (ids 0x100 + k), built independently of the port's encoder. */
static void queue_packet(unsigned n, uint16_t ethertype, uint8_t magic, uint8_t count, int len)
{
    uint8_t *b = rx_pk[rx_n];
    unsigned k;
    memset(b, 0, sizeof rx_pk[0]);
    memset(b, 0xFF, 6);
    b[12] = (uint8_t)(ethertype >> 8);
    b[13] = (uint8_t)ethertype;
    b[14] = magic;
    b[15] = count;
    for (k = 0; k < n; k++) {
        uint8_t *w = b + 16 + 16 * k;
        const uint32_t id = 0x100u + k;
        w[0] = (uint8_t)id;
        w[1] = (uint8_t)(id >> 8);
        w[4] = 8;
        memset(w + 8, (int)(0x40 + k), 8);
    }
    rx_len[rx_n++] = len > 0 ? len : (int)(16 + 16 * n < 60 ? 60 : 16 + 16 * n);
}

static void test_frames_leave_as_one_packet_before_the_port_waits(void **state)
{
    fw_can_frame_t f[3], got;
    unsigned k;
    (void)state;
    for (k = 0; k < 3; k++) {
        f[k] = frame(0x200u + k, (uint8_t)(10 * k));
        assert_int_equal(p.send(p.ctx, &f[k]), 0);
    }
    assert_int_equal(tx_n, 0); /* queued, not yet sent */
    assert_int_equal(p.recv(p.ctx, &got, 1000000), 0);
    assert_int_equal(tx_n, 1);
    assert_int_equal(tx_len[0], 16 + 3 * 16); /* 64 bytes: above the 60-byte minimum, unpadded */
    assert_memory_equal(tx_pk[0] + 6, mac, 6);
    assert_int_equal(tx_pk[0][12], 0x88);
    assert_int_equal(tx_pk[0][13], 0xB5);
    assert_int_equal(tx_pk[0][14], ETH_CAN_MAGIC);
    assert_int_equal(tx_pk[0][15], 3);
    for (k = 0; k < 3; k++) {
        fw_can_frame_t back;
        assert_true(fw_can_frame_from_wire(tx_pk[0] + 16 + 16 * k, &back));
        assert_int_equal(back.id, f[k].id);
        assert_memory_equal(back.data, f[k].data, 8);
    }
    assert_true(waits >= 1);
    /* nothing queued: no empty packet */
    assert_int_equal(p.recv(p.ctx, &got, 0), 0);
    assert_int_equal(tx_n, 1);
}

static void test_a_short_packet_is_padded_and_sleep_flushes(void **state)
{
    fw_can_frame_t f = frame(0x123, 1);
    (void)state;
    p.send(p.ctx, &f);
    p.sleep_until_ns(p.ctx, 5000);
    assert_int_equal(tx_n, 1);
    assert_int_equal(tx_len[0], ETH_CAN_MIN_PACKET);
    assert_int_equal(tx_pk[0][15], 1);
    assert_int_equal(tx_pk[0][59], 0);
    assert_int_equal(sleeps, 1);
}

static void test_more_frames_than_a_packet_holds_are_split_in_order(void **state)
{
    unsigned k;
    fw_can_frame_t got;
    (void)state;
    for (k = 0; k < ETH_CAN_MAX_FRAMES + 5u; k++) {
        fw_can_frame_t f = frame(0x300u + (k % 0x100u), (uint8_t)k);
        p.send(p.ctx, &f);
    }
    assert_int_equal(tx_n, 1); /* the full packet left at once */
    assert_int_equal(tx_pk[0][15], ETH_CAN_MAX_FRAMES);
    assert_int_equal(tx_len[0], ETH_CAN_MAX_PACKET);
    p.recv(p.ctx, &got, 0);
    assert_int_equal(tx_n, 2);
    assert_int_equal(tx_pk[1][15], 5);
    assert_int_equal(tx_pk[1][16 + 8], (uint8_t)ETH_CAN_MAX_FRAMES); /* data[0] of frame 64 */
}

static void test_received_frames_come_out_in_order(void **state)
{
    fw_can_frame_t f;
    unsigned k;
    (void)state;
    queue_packet(3, 0x88B5, ETH_CAN_MAGIC, 3, 0);
    queue_packet(2, 0x88B5, ETH_CAN_MAGIC, 2, 0);
    for (k = 0; k < 5; k++) {
        assert_int_equal(p.recv(p.ctx, &f, 0), 1);
        assert_int_equal(f.id, 0x100u + (k < 3 ? k : k - 3));
        assert_int_equal(f.data[7], 0x40 + (k < 3 ? k : k - 3));
    }
    assert_int_equal(p.recv(p.ctx, &f, 0), 0);
    assert_int_equal(port.bad_packets, 0);
}

static void test_malformed_packets_are_dropped_whole_and_counted(void **state)
{
    fw_can_frame_t f;
    (void)state;
    queue_packet(2, 0x0800, ETH_CAN_MAGIC, 2, 0);                 /* IPv4, not ours */
    queue_packet(2, 0x88B5, 0xD2, 2, 0);                          /* another version */
    queue_packet(0, 0x88B5, ETH_CAN_MAGIC, 0, 60);                /* no frames */
    queue_packet(2, 0x88B5, ETH_CAN_MAGIC, 4, 16 + 2 * 16);       /* count beyond its length */
    queue_packet(2, 0x88B5, ETH_CAN_MAGIC, ETH_CAN_MAX_FRAMES + 1, ETH_CAN_MAX_PACKET + 16); /* too many */
    queue_packet(1, 0x88B5, ETH_CAN_MAGIC, 1, 10);                /* shorter than a header */
    queue_packet(1, 0x88B5, ETH_CAN_MAGIC, 1, 0);                 /* a good one after them */
    assert_int_equal(p.recv(p.ctx, &f, 0), 1);
    assert_int_equal(f.id, 0x100);
    assert_int_equal(port.bad_packets, 6);
}

static void test_an_invalid_frame_in_a_good_packet_is_skipped(void **state)
{
    fw_can_frame_t f;
    (void)state;
    queue_packet(3, 0x88B5, ETH_CAN_MAGIC, 3, 0);
    rx_pk[0][16 + 16 + 3] = 0x80; /* frame 1: CAN_EFF_FLAG */
    assert_int_equal(p.recv(p.ctx, &f, 0), 1);
    assert_int_equal(f.id, 0x100);
    assert_int_equal(p.recv(p.ctx, &f, 0), 1);
    assert_int_equal(f.id, 0x102);
    assert_int_equal(port.bad_frames, 1);
}

static void test_recv_times_out(void **state)
{
    fw_can_frame_t f;
    (void)state;
    now_ns = 1000;
    assert_int_equal(p.recv(p.ctx, &f, 2000000), 0);
    assert_true(now_ns >= 2001000);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup(test_frames_leave_as_one_packet_before_the_port_waits, setup),
        cmocka_unit_test_setup(test_a_short_packet_is_padded_and_sleep_flushes, setup),
        cmocka_unit_test_setup(test_more_frames_than_a_packet_holds_are_split_in_order, setup),
        cmocka_unit_test_setup(test_received_frames_come_out_in_order, setup),
        cmocka_unit_test_setup(test_malformed_packets_are_dropped_whole_and_counted, setup),
        cmocka_unit_test_setup(test_an_invalid_frame_in_a_good_packet_is_skipped, setup),
        cmocka_unit_test_setup(test_recv_times_out, setup),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
