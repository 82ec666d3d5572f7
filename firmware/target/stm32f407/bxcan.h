/* Register-level bxCAN1 driver for the STM32F407 (RM0090 chapter 32): 1 Mbit/s from the 42 MHz
 * APB1 clock, hardware filters on the damperctl receive IDs (fw_can_rx_filter_*), FIFO 0 receive
 * interrupt into a frame ring, transmit through the three mailboxes in request order (TXFP) with a
 * software queue refilled from the mailbox-empty interrupt. Exposed as a CAN frame port. */
#ifndef DAMPERCTL_BXCAN_H
#define DAMPERCTL_BXCAN_H

#include <stdbool.h>
#include <stdint.h>

#include "hal_can.h"

typedef struct {
    uint32_t rx_frames, rx_overflows, rx_fifo_overruns, rx_dropped; /* dropped: extended / remote */
    uint32_t tx_frames, tx_queue_full;
} bxcan_stats_t;

/* false when the controller did not enter or leave initialisation mode (no clock, no bus). */
bool bxcan_init(void);
fw_can_port_t bxcan_port(void);
const bxcan_stats_t *bxcan_stats(void);

/* Bit timing: tq = (BRP + 1) / APB1; bit = 1 + (TS1 + 1) + (TS2 + 1) tq = 14 tq at BRP + 1 = 3:
 * 42 MHz / 3 / 14 = 1 Mbit/s, sample point 12/14 = 85.7 %. */
#define BXCAN_BRP 3u
#define BXCAN_TS1 11u
#define BXCAN_TS2 2u
#define BXCAN_SJW 1u

/* 16-bit filter entry: STID[10:0] in [15:5], RTR [4], IDE [3] (RM0090 figure 342). */
#define BXCAN_FILTER16(stid, rtr, ide) ((((uint32_t)(stid) & 0x7FFu) << 5) | ((uint32_t)(rtr) << 4) | ((uint32_t)(ide) << 3))

#endif
