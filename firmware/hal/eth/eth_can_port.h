/* A CAN frame port (hal_can.h) over an Ethernet-like packet link: the PIL image's fast link.
 *
 * Why: over a UART the emulator moves one byte per event loop pass, ~300 byte events per sample;
 * one packet carries every frame of a sample (the simulator's sample in, the firmware's commands
 * and tags out), so a sample costs two packet events. The packet I/O (a MAC driver) is given by
 * the board; this file is portable C99 and host-tested (tests/flash/test_fw_can_eth.c).
 *
 * Packet (an Ethernet II frame, EtherType 0x88B5 "local experimental"):
 *   [0..5] destination MAC, [6..11] source MAC, [12..13] EtherType 0x88B5 (big-endian),
 *   [14] ETH_CAN_MAGIC, [15] n (1..ETH_CAN_MAX_FRAMES), [16..16+16n) n frames, each the 16-byte
 *   wire frame of fw_can.h; padded with zeros to the 60-byte Ethernet minimum.
 * A packet that breaks any of this is counted (bad_packets) and dropped whole. */
#ifndef DAMPERCTL_ETH_CAN_PORT_H
#define DAMPERCTL_ETH_CAN_PORT_H

#include <stdint.h>

#include "fw_can.h"
#include "hal_can.h"

#ifdef __cplusplus
extern "C" {
#endif

#define ETH_CAN_ETHERTYPE 0x88B5u
#define ETH_CAN_MAGIC 0xD1u    /* damperctl frame link, version 1 */
#define ETH_CAN_MAX_FRAMES 64u /* frames per packet: > a full car sample (11) with tags */
#define ETH_CAN_HEADER 16u     /* MACs, EtherType, magic, count */
#define ETH_CAN_MIN_PACKET 60u /* Ethernet minimum without FCS */
#define ETH_CAN_MAX_PACKET (ETH_CAN_HEADER + ETH_CAN_MAX_FRAMES * FW_CAN_WIRE_SIZE)

typedef struct {
    void *ctx;
    /* Sends one packet of n bytes (ETH_CAN_MIN_PACKET <= n <= ETH_CAN_MAX_PACKET); 0 or < 0. */
    int (*send)(void *ctx, const uint8_t *p, unsigned n);
    /* Next received packet into p (at most cap bytes): its length, 0 if none, < 0 if it was
     * longer than cap (dropped by the driver). */
    int (*recv)(void *ctx, uint8_t *p, unsigned cap);
    int64_t (*now_ns)(void *ctx);
    /* Waits until a packet is available or deadline_ns (< 0: none) passed; may return early. */
    void (*wait)(void *ctx, int64_t deadline_ns);
    /* Sleeps until deadline_ns; received packets are kept by the driver meanwhile. */
    void (*sleep_until)(void *ctx, int64_t deadline_ns);
} eth_packet_io_t;

typedef struct {
    eth_packet_io_t io;
    uint8_t mac[6];                 /* our source address */
    uint8_t rx[ETH_CAN_MAX_PACKET]; /* the packet being handed out frame by frame */
    unsigned rx_n, rx_next;         /* frames in rx, next to hand out */
    uint8_t tx[ETH_CAN_MAX_PACKET]; /* frames queued for the next packet */
    unsigned tx_n;
    uint32_t bad_packets; /* wrong EtherType, magic, count or length */
    uint32_t bad_frames;  /* frames in a good packet that were not valid CAN frames */
    uint32_t send_errors; /* packets the driver refused */
} eth_can_port_t;

void eth_can_port_init(eth_can_port_t *self, eth_packet_io_t io, const uint8_t mac[6]);
/* Sends the queued frames as one packet now (the port also does so before it waits or sleeps,
 * and when the packet is full). */
void eth_can_port_flush(eth_can_port_t *self);
fw_can_port_t eth_can_port(eth_can_port_t *self);

#ifdef __cplusplus
}
#endif

#endif
