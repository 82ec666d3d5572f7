#include "lan9118.h"

#define REG(off) (*(volatile uint32_t *)(LAN9118_BASE + (off)))
#define RX_DATA_FIFO REG(0x00u)
#define TX_DATA_FIFO REG(0x20u)
#define RX_STATUS_FIFO REG(0x40u)
#define TX_STATUS_FIFO REG(0x48u)
#define IRQ_CFG REG(0x54u)
#define INT_STS REG(0x58u)
#define INT_EN REG(0x5Cu)
#define BYTE_TEST REG(0x64u)
#define FIFO_INT REG(0x68u)
#define RX_CFG REG(0x6Cu)
#define TX_CFG REG(0x70u)
#define HW_CFG REG(0x74u)
#define RX_DP_CTRL REG(0x78u)
#define RX_FIFO_INF REG(0x7Cu)
#define TX_FIFO_INF REG(0x80u)
#define MAC_CSR_CMD REG(0xA4u)
#define MAC_CSR_DATA REG(0xA8u)

#define HW_CFG_SRST (1u << 0)
#define IRQ_CFG_IRQ_EN (1u << 8)
#define IRQ_CFG_IRQ_POL (1u << 4)  /* active high */
#define IRQ_CFG_IRQ_TYPE (1u << 0) /* push-pull */
#define INT_RSFL (1u << 3)         /* RX status FIFO above its level (0: any packet) */
#define TX_CFG_TX_ON (1u << 1)
#define TX_CFG_TXSAO (1u << 2) /* TX status FIFO may overrun: statuses are not read */
#define MAC_CSR_BUSY (1u << 31)
#define MAC_CR 1u
#define MAC_ADDRH 2u
#define MAC_ADDRL 3u
#define MAC_CR_PRMS (1u << 18)
#define MAC_CR_TXEN (1u << 3)
#define MAC_CR_RXEN (1u << 2)
#define RX_STS_ES (1u << 15) /* error summary */
#define RX_DP_FFWD (1u << 31)
#define TXA_FIRST (1u << 13)
#define TXA_LAST (1u << 12)

static void mac_write(uint32_t reg, uint32_t v)
{
    unsigned spins = 0u;
    MAC_CSR_DATA = v;
    MAC_CSR_CMD = MAC_CSR_BUSY | reg;
    while ((MAC_CSR_CMD & MAC_CSR_BUSY) != 0u && ++spins < 100000u) {
    }
}

int lan9118_init(const uint8_t mac[6])
{
    unsigned spins = 0u;
    if (BYTE_TEST != 0x87654321u) {
        return 0;
    }
    HW_CFG = HW_CFG_SRST;
    while ((HW_CFG & HW_CFG_SRST) != 0u && ++spins < 100000u) {
    }
    if ((HW_CFG & HW_CFG_SRST) != 0u) {
        return 0;
    }
    mac_write(MAC_ADDRL, (uint32_t)mac[0] | ((uint32_t)mac[1] << 8) | ((uint32_t)mac[2] << 16) |
                             ((uint32_t)mac[3] << 24));
    mac_write(MAC_ADDRH, (uint32_t)mac[4] | ((uint32_t)mac[5] << 8));
    mac_write(MAC_CR, MAC_CR_PRMS | MAC_CR_TXEN | MAC_CR_RXEN);
    TX_CFG = TX_CFG_TX_ON | TX_CFG_TXSAO;
    RX_CFG = 0u;                    /* no offset, no end padding */
    FIFO_INT = (FIFO_INT & ~0xFFu); /* RX status level 0: every packet interrupts */
    INT_STS = 0xFFFFFFFFu;
    INT_EN = INT_RSFL;
    IRQ_CFG = IRQ_CFG_IRQ_EN | IRQ_CFG_IRQ_POL | IRQ_CFG_IRQ_TYPE;
    return 1;
}

unsigned lan9118_rx_pending(void)
{
    return (RX_FIFO_INF >> 16) & 0xFFu;
}

int lan9118_recv(uint8_t *p, unsigned cap)
{
    uint32_t status;
    unsigned len, words, i, n;
    if (lan9118_rx_pending() == 0u) {
        return 0;
    }
    status = RX_STATUS_FIFO;
    len = (status >> 16) & 0x3FFFu; /* with the 4-byte FCS */
    words = (len + 3u) / 4u;
    n = len >= 4u ? len - 4u : 0u;
    if ((status & RX_STS_ES) != 0u || n > cap) {
        for (i = 0; i < words; i++) {
            (void)RX_DATA_FIFO; /* drain it word by word: the same as a fast-forward, portable */
        }
        return -1;
    }
    for (i = 0; i < words; i++) {
        const uint32_t w = RX_DATA_FIFO;
        unsigned b;
        for (b = 0; b < 4u; b++) {
            const unsigned k = 4u * i + b;
            if (k < n) {
                p[k] = (uint8_t)(w >> (8u * b));
            }
        }
    }
    return (int)n;
}

int lan9118_send(const uint8_t *p, unsigned n)
{
    unsigned i;
    if (n == 0u || n > 1514u || (TX_FIFO_INF & 0xFFFFu) < n + 8u) {
        return -1;
    }
    TX_DATA_FIFO = TXA_FIRST | TXA_LAST | n; /* command A: one segment of n bytes */
    TX_DATA_FIFO = ((uint32_t)n << 16) | n;  /* command B: tag = length, packet length */
    for (i = 0; i < n; i += 4u) {
        uint32_t w = 0u;
        unsigned b;
        for (b = 0; b < 4u && i + b < n; b++) {
            w |= (uint32_t)p[i + b] << (8u * b);
        }
        TX_DATA_FIFO = w;
    }
    return 0;
}

void lan9118_ack_irq(void)
{
    INT_STS = INT_RSFL;
}
