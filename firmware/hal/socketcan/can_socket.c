#define _GNU_SOURCE /* ppoll */
#include "can_socket.h"

#include <errno.h>
#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <netinet/in.h>
#include <arpa/inet.h>
#include <poll.h>
#include <stddef.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

/* The tunnel carries struct can_frame byte for byte: check our wire layout against the kernel's. */
typedef char can_frame_is_16_bytes[(sizeof(struct can_frame) == FW_CAN_WIRE_SIZE &&
                                     offsetof(struct can_frame, data) == 8u) ? 1 : -1];

static int64_t monotonic_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (int64_t)ts.tv_sec * 1000000000LL + ts.tv_nsec;
}

static void init_link(can_link_t *self, const sigset_t *wait_mask)
{
    self->fd = -1;
    self->rx_dropped = 0u;
    self->has_wait_mask = (wait_mask != NULL);
    if (wait_mask != NULL) {
        self->wait_mask = *wait_mask;
    } else {
        sigemptyset(&self->wait_mask);
    }
}

bool can_link_filter_pass(uint32_t id)
{
    unsigned i;
    for (i = 0; i < FW_CAN_RX_FILTERS; i++) {
        if ((id & fw_can_rx_filter_mask[i]) == (fw_can_rx_filter_id[i] & fw_can_rx_filter_mask[i])) {
            return true;
        }
    }
    return false;
}

int can_socket_open(can_link_t *self, const char *ifname, const sigset_t *wait_mask)
{
    struct ifreq ifr;
    struct sockaddr_can addr;
    struct can_filter filters[FW_CAN_RX_FILTERS];
    unsigned i;
    int fd;

    init_link(self, wait_mask);
    if (ifname == NULL || ifname[0] == '\0' || strlen(ifname) >= IFNAMSIZ) {
        return CAN_LINK_EARG;
    }
    fd = socket(PF_CAN, SOCK_RAW, CAN_RAW);
    if (fd < 0) {
        return CAN_LINK_ESOCKET;
    }
    memset(&ifr, 0, sizeof(ifr));
    memcpy(ifr.ifr_name, ifname, strlen(ifname) + 1u);
    if (ioctl(fd, SIOCGIFINDEX, &ifr) < 0) {
        close(fd);
        return CAN_LINK_EIFACE;
    }
    /* standard data frames on our IDs only: EFF and RTR flags are part of the mask (must be 0) */
    for (i = 0; i < FW_CAN_RX_FILTERS; i++) {
        filters[i].can_id = fw_can_rx_filter_id[i];
        filters[i].can_mask = fw_can_rx_filter_mask[i] | CAN_EFF_FLAG | CAN_RTR_FLAG;
    }
    if (setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FILTER, filters, sizeof(filters)) < 0) {
        close(fd);
        return CAN_LINK_EFILTER;
    }
    memset(&addr, 0, sizeof(addr));
    addr.can_family = AF_CAN;
    addr.can_ifindex = ifr.ifr_ifindex;
    if (bind(fd, (struct sockaddr *)&addr, sizeof(addr)) < 0) {
        close(fd);
        return CAN_LINK_EBIND;
    }
    self->fd = fd;
    return CAN_LINK_OK;
}

int can_udp_open(can_link_t *self, uint16_t local_port, uint16_t remote_port, const sigset_t *wait_mask)
{
    struct sockaddr_in local, remote;
    int fd;
    init_link(self, wait_mask);
    if (local_port == 0u || remote_port == 0u) {
        return CAN_LINK_EARG;
    }
    fd = socket(AF_INET, SOCK_DGRAM, 0);
    if (fd < 0) {
        return CAN_LINK_ESOCKET;
    }
    memset(&local, 0, sizeof(local));
    local.sin_family = AF_INET;
    local.sin_port = htons(local_port);
    local.sin_addr.s_addr = htonl(INADDR_LOOPBACK); /* loopback only: never off the machine */
    remote = local;
    remote.sin_port = htons(remote_port);
    if (bind(fd, (struct sockaddr *)&local, sizeof(local)) < 0 ||
        connect(fd, (struct sockaddr *)&remote, sizeof(remote)) < 0) {
        close(fd);
        return CAN_LINK_EBIND;
    }
    self->fd = fd;
    return CAN_LINK_OK;
}

void can_link_close(can_link_t *self)
{
    if (self->fd >= 0) {
        close(self->fd);
    }
    self->fd = -1;
}

/* 1 readable, 0 timeout or signal, -1 error */
static int wait_readable(can_link_t *self, int64_t timeout_ns)
{
    struct pollfd pfd;
    struct timespec ts;
    int ready;
    pfd.fd = self->fd;
    pfd.events = POLLIN;
    pfd.revents = 0;
    if (timeout_ns >= 0) {
        ts.tv_sec = (time_t)(timeout_ns / 1000000000LL);
        ts.tv_nsec = (long)(timeout_ns % 1000000000LL);
    }
    ready = ppoll(&pfd, 1, timeout_ns >= 0 ? &ts : NULL, self->has_wait_mask ? &self->wait_mask : NULL);
    if (ready < 0) {
        return errno == EINTR ? 0 : -1;
    }
    if (ready > 0 && (pfd.revents & (POLLERR | POLLNVAL)) != 0 && (pfd.revents & POLLIN) == 0) {
        return -1;
    }
    return ready > 0 ? 1 : 0;
}

/* Reads one 16-byte frame: 1 frame, 0 nothing (timeout, signal, dropped datagram), -1 error. */
static int link_recv(can_link_t *self, fw_can_frame_t *f, int64_t timeout_ns, bool software_filter)
{
    const int64_t deadline = timeout_ns > 0 ? monotonic_ns() + timeout_ns : 0;
    for (;;) {
        uint8_t wire[FW_CAN_WIRE_SIZE + 1u]; /* one more: a longer datagram is detected, not cut */
        int64_t wait = timeout_ns;
        ssize_t n;
        int r;
        if (timeout_ns > 0) {
            wait = deadline - monotonic_ns();
            if (wait < 0) {
                wait = 0;
            }
        }
        r = wait_readable(self, wait);
        if (r <= 0) {
            return r;
        }
        n = read(self->fd, wire, sizeof(wire));
        if (n < 0) {
            if (errno == EINTR || errno == EAGAIN) {
                return 0;
            }
            return -1;
        }
        if (n == (ssize_t)FW_CAN_WIRE_SIZE && fw_can_frame_from_wire(wire, f) &&
            (!software_filter || can_link_filter_pass(f->id))) {
            return 1;
        }
        self->rx_dropped++; /* CAN FD (72 bytes), extended/remote frames, other IDs, short reads */
        if (timeout_ns == 0) {
            continue; /* drain without waiting */
        }
    }
}

static int link_send(can_link_t *self, const fw_can_frame_t *f)
{
    uint8_t wire[FW_CAN_WIRE_SIZE];
    ssize_t n;
    fw_can_frame_to_wire(f, wire);
    do {
        n = write(self->fd, wire, sizeof(wire));
    } while (n < 0 && errno == EINTR);
    return n == (ssize_t)sizeof(wire) ? 0 : -1;
}

static int socket_recv(void *ctx, fw_can_frame_t *f, int64_t timeout_ns)
{
    return link_recv((can_link_t *)ctx, f, timeout_ns, false); /* the kernel filters */
}

static int udp_recv(void *ctx, fw_can_frame_t *f, int64_t timeout_ns)
{
    return link_recv((can_link_t *)ctx, f, timeout_ns, true);
}

static int any_send(void *ctx, const fw_can_frame_t *f)
{
    return link_send((can_link_t *)ctx, f);
}

static int64_t any_now_ns(void *ctx)
{
    (void)ctx;
    return monotonic_ns();
}

static void any_sleep_until_ns(void *ctx, int64_t deadline_ns)
{
    struct timespec ts;
    (void)ctx;
    ts.tv_sec = (time_t)(deadline_ns / 1000000000LL);
    ts.tv_nsec = (long)(deadline_ns % 1000000000LL);
    (void)clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, NULL); /* EINTR: early return */
}

fw_can_port_t can_socket_port(can_link_t *self)
{
    fw_can_port_t p;
    p.ctx = self;
    p.send = any_send;
    p.recv = socket_recv;
    p.now_ns = any_now_ns;
    p.sleep_until_ns = any_sleep_until_ns;
    return p;
}

fw_can_port_t can_udp_port(can_link_t *self)
{
    fw_can_port_t p = can_socket_port(self);
    p.recv = udp_recv;
    return p;
}
