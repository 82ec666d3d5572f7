/* Linux CAN frame ports for hal_can.h:
 *  - can_socket: a SocketCAN raw socket (PF_CAN, SOCK_RAW, CAN_RAW) bound to one interface, with
 *    kernel receive filters on the firmware's IDs (fw_can_rx_filter_id/mask; standard data frames
 *    only). The socket calls are unit-tested with link-time wrapping (tests/flash/test_fw_socketcan.c).
 *  - can_udp: the same 16-byte struct can_frame datagrams over a UDP socket pair on 127.0.0.1
 *    (the end-to-end tunnel where the kernel has no CAN), with the same filters in software.
 * Waiting is ppoll() with an optional signal mask, so SIGTERM can interrupt a blocked receive. */
#ifndef DAMPERCTL_CAN_SOCKET_H
#define DAMPERCTL_CAN_SOCKET_H

#include <signal.h>
#include <stdbool.h>
#include <stdint.h>

#include "hal_can.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
    int fd;
    bool has_wait_mask;
    sigset_t wait_mask;
    uint32_t rx_dropped;   /* reads that were not a whole classic frame, or filtered out (UDP) */
} can_link_t;

enum {
    CAN_LINK_OK = 0,
    CAN_LINK_ESOCKET = -1,   /* socket() failed (no PF_CAN support in the kernel, ...) */
    CAN_LINK_EIFACE = -2,    /* no such interface */
    CAN_LINK_EFILTER = -3,   /* setsockopt(CAN_RAW_FILTER) failed */
    CAN_LINK_EBIND = -4,     /* bind()/connect() failed */
    CAN_LINK_EARG = -5       /* bad argument (interface name too long, ...) */
};

/* wait_mask may be NULL (then ppoll keeps the caller's mask). */
int can_socket_open(can_link_t *self, const char *ifname, const sigset_t *wait_mask);
fw_can_port_t can_socket_port(can_link_t *self);

/* Binds 127.0.0.1:local_port, sends to 127.0.0.1:remote_port. */
int can_udp_open(can_link_t *self, uint16_t local_port, uint16_t remote_port, const sigset_t *wait_mask);
fw_can_port_t can_udp_port(can_link_t *self);

void can_link_close(can_link_t *self);

/* true when a frame with this id passes the firmware's receive filters */
bool can_link_filter_pass(uint32_t id);

#ifdef __cplusplus
}
#endif

#endif
