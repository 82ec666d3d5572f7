#include "bxcan.h"

#include <stddef.h>

#include "cm4.h"
#include "stm32f407.h"
#include "systick.h"

#define RX_RING 32u /* frames; a power of two */
#define TX_RING 16u
#define INIT_TIMEOUT 1000000u

static volatile fw_can_frame_t rx_ring[RX_RING];
static volatile uint32_t rx_head, rx_tail;
static fw_can_frame_t tx_ring[TX_RING];
static volatile uint32_t tx_head, tx_tail;
static bxcan_stats_t stats;

static bool wait_msr(uint32_t mask, uint32_t value)
{
    uint32_t n = INIT_TIMEOUT;
    while ((CAN_MSR & mask) != value) {
        if (--n == 0u) {
            return false;
        }
    }
    return true;
}

bool bxcan_init(void)
{
    unsigned i;
    uint32_t fr[2];
    RCC_APB1ENR |= RCC_APB1_CAN1;
    RCC_APB1RSTR |= RCC_APB1_CAN1;
    RCC_APB1RSTR &= ~RCC_APB1_CAN1;

    /* leave sleep, enter initialisation */
    CAN_MCR = (CAN_MCR & ~CAN_MCR_SLEEP) | CAN_MCR_INRQ;
    if (!wait_msr(CAN_MSR_INAK | CAN_MSR_SLAK, CAN_MSR_INAK)) {
        return false;
    }
    /* bus-off recovery by hardware, transmit in request order, frozen while debugging; automatic
     * retransmission on; receive FIFO not locked (a full FIFO keeps the newest frame) */
    CAN_MCR = CAN_MCR_INRQ | CAN_MCR_ABOM | CAN_MCR_TXFP | CAN_MCR_DBF;
    CAN_BTR = ((BXCAN_SJW - 1u) << 24) | ((BXCAN_TS2 - 1u) << 20) | ((BXCAN_TS1 - 1u) << 16) | (BXCAN_BRP - 1u);

    /* filter bank 0: two 16-bit id/mask pairs (standard data frames only: RTR and IDE must be 0) */
    CAN_FMR |= CAN_FMR_FINIT;
    CAN_FA1R &= ~1u;
    CAN_FM1R &= ~1u;  /* mask mode */
    CAN_FS1R &= ~1u;  /* 16-bit scale */
    CAN_FFA1R &= ~1u; /* FIFO 0 */
    for (i = 0; i < 2u; i++) {
        fr[i] = (BXCAN_FILTER16(fw_can_rx_filter_mask[i], 1u, 1u) << 16) | BXCAN_FILTER16(fw_can_rx_filter_id[i], 0u, 0u);
    }
    CAN_FR1(0) = fr[0];
    CAN_FR2(0) = fr[1];
    CAN_FA1R |= 1u;
    CAN_FMR &= ~CAN_FMR_FINIT;

    rx_head = rx_tail = 0u;
    tx_head = tx_tail = 0u;
    CAN_IER = CAN_IER_FMPIE0 | CAN_IER_FOVIE0 | CAN_IER_TMEIE;
    cm4_nvic_enable(STM32_IRQ_CAN1_RX0, 0x20u);
    cm4_nvic_enable(STM32_IRQ_CAN1_TX, 0x30u);

    /* normal mode: the controller joins after 11 recessive bits on the bus */
    CAN_MCR &= ~CAN_MCR_INRQ;
    return wait_msr(CAN_MSR_INAK, 0u);
}

void CAN1_RX0_IRQHandler(void)
{
    while ((CAN_RF0R & CAN_RF0R_FMP0_MASK) != 0u) {
        const uint32_t rir = CAN_RI0R, rdtr = CAN_RDT0R, lo = CAN_RDL0R, hi = CAN_RDH0R;
        CAN_RF0R = CAN_RF0R_RFOM0; /* release the mailbox */
        if ((rir & (CAN_RIR_IDE | CAN_RIR_RTR)) != 0u) {
            stats.rx_dropped++;
            continue;
        }
        if (((rx_head + 1u) & (RX_RING - 1u)) == rx_tail) {
            stats.rx_overflows++;
            continue;
        }
        {
            volatile fw_can_frame_t *f = &rx_ring[rx_head];
            unsigned i;
            f->id = rir >> 21;
            f->dlc = (uint8_t)(rdtr & 0xFu);
            for (i = 0; i < 4u; i++) {
                f->data[i] = (uint8_t)(lo >> (8u * i));
                f->data[4u + i] = (uint8_t)(hi >> (8u * i));
            }
        }
        rx_head = (rx_head + 1u) & (RX_RING - 1u);
        stats.rx_frames++;
    }
    if ((CAN_RF0R & CAN_RF0R_FOVR0) != 0u) {
        stats.rx_fifo_overruns++;
        CAN_RF0R = CAN_RF0R_FOVR0; /* rc_w1 */
    }
}

static void load_mailbox(unsigned m, const fw_can_frame_t *f)
{
    uint32_t lo = 0u, hi = 0u;
    unsigned i;
    for (i = 0; i < 4u; i++) {
        lo |= (uint32_t)f->data[i] << (8u * i);
        hi |= (uint32_t)f->data[4u + i] << (8u * i);
    }
    CAN_TIR(m) = (f->id & 0x7FFu) << 21; /* standard identifier, data frame */
    CAN_TDTR(m) = f->dlc & 0xFu;
    CAN_TDLR(m) = lo;
    CAN_TDHR(m) = hi;
    CAN_TIR(m) |= CAN_TIR_TXRQ;
    stats.tx_frames++;
}

/* Moves queued frames into free mailboxes; called with interrupts masked or from the TX IRQ. */
static void tx_pump(void)
{
    while (tx_tail != tx_head && (CAN_TSR & CAN_TSR_TME_ALL) != 0u) {
        const unsigned m = (CAN_TSR >> CAN_TSR_CODE_SHIFT) & 3u; /* next empty mailbox */
        load_mailbox(m, &tx_ring[tx_tail]);
        tx_tail = (tx_tail + 1u) & (TX_RING - 1u);
    }
}

void CAN1_TX_IRQHandler(void)
{
    CAN_TSR = CAN_TSR_RQCP0 | CAN_TSR_RQCP1 | CAN_TSR_RQCP2; /* rc_w1: clears the request-complete flags */
    tx_pump();
}

static int port_send(void *ctx, const fw_can_frame_t *f)
{
    int rc = 0;
    (void)ctx;
    cm4_disable_irq();
    if (((tx_head + 1u) & (TX_RING - 1u)) == tx_tail) {
        stats.tx_queue_full++;
        rc = -1;
    } else {
        tx_ring[tx_head] = *f;
        tx_head = (tx_head + 1u) & (TX_RING - 1u);
        tx_pump();
    }
    cm4_enable_irq();
    return rc;
}

static int rx_ready(void)
{
    return rx_head != rx_tail;
}

static int port_recv(void *ctx, fw_can_frame_t *f, int64_t timeout_ns)
{
    const int64_t deadline = timeout_ns > 0 ? systick_now_ns() + timeout_ns : -1;
    (void)ctx;
    for (;;) {
        if (rx_head != rx_tail) {
            const volatile fw_can_frame_t *s = &rx_ring[rx_tail];
            unsigned i;
            f->id = s->id;
            f->dlc = s->dlc;
            for (i = 0; i < 8u; i++) {
                f->data[i] = s->data[i];
            }
            rx_tail = (rx_tail + 1u) & (RX_RING - 1u);
            return 1;
        }
        if (timeout_ns == 0 || (timeout_ns > 0 && systick_now_ns() >= deadline)) {
            return 0;
        }
        systick_wait(deadline, rx_ready);
    }
}

static int64_t port_now_ns(void *ctx)
{
    (void)ctx;
    return systick_now_ns();
}

static void port_sleep_until_ns(void *ctx, int64_t deadline_ns)
{
    (void)ctx;
    systick_sleep_until_ns(deadline_ns);
}

fw_can_port_t bxcan_port(void)
{
    fw_can_port_t p;
    p.ctx = NULL;
    p.send = port_send;
    p.recv = port_recv;
    p.now_ns = port_now_ns;
    p.sleep_until_ns = port_sleep_until_ns;
    return p;
}

const bxcan_stats_t *bxcan_stats(void)
{
    return &stats;
}
