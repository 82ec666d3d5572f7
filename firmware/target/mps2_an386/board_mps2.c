/* QEMU mps2-an386 board for processor-in-the-loop. The CAN frames travel one of two links, chosen
 * by the semihosting command line (`--link eth|uart`, default uart):
 *   eth:  all frames of a sample in one Ethernet packet over the LAN9118 (QEMU -nic socket): two
 *         emulator events per sample, the link `make pil` uses;
 *   uart: SLIP-framed over UART0 (QEMU -serial), received by interrupt into a ring, sent by
 *         polling: one emulator event per byte (~300 per sample), kept as the byte-stream link.
 * Time is SysTick on the 25 MHz system clock; with -icount shift=0 QEMU's virtual clock is
 * deterministic. */
#include <stddef.h>

#include "board.h"
#include "cm4.h"
#include "eth_can_port.h"
#include "lan9118.h"
#include "mps2_an386.h"
#include "semihost.h"
#include "systick.h"
#include "uart_can_port.h"

#define RX_RING 1024u /* bytes: > one sample of 8 frames at worst-case escaping (8 * 34) */

static volatile uint8_t rx_ring[RX_RING];
static volatile uint32_t rx_head, rx_tail; /* head: ISR writes, tail: main reads */
static volatile uint32_t rx_overflows, rx_overruns;
static uart_can_port_t uart_port;
static eth_can_port_t eth_port;
static int use_eth;
static char cmdline[512]; /* the semihosting command line, split into tokens at board_init */
static unsigned cmdline_len;

void UART0_RX_IRQHandler(void)
{
    cmsdk_uart_t *u = CMSDK_UART0;
    while ((u->STATE & CMSDK_UART_STATE_RXFULL) != 0u) {
        uint32_t next;
        uint8_t c;
        u->INTSTATUS = CMSDK_UART_INT_RX; /* clear before reading: a byte right after re-raises it */
        c = (uint8_t)u->DATA;
        next = (rx_head + 1u) % RX_RING;
        if (next != rx_tail) {
            rx_ring[rx_head] = c;
            rx_head = next;
        } else {
            rx_overflows++;
        }
    }
    if ((u->STATE & CMSDK_UART_STATE_RXOVR) != 0u) {
        rx_overruns++;
        u->STATE = CMSDK_UART_STATE_RXOVR; /* write 1 to clear */
        u->INTSTATUS = CMSDK_UART_INT_RXOVR;
    }
}

static int rx_ready(void)
{
    return rx_head != rx_tail;
}

static int io_getc(void *ctx)
{
    uint8_t c;
    (void)ctx;
    if (rx_head == rx_tail) {
        return -1;
    }
    c = rx_ring[rx_tail];
    rx_tail = (rx_tail + 1u) % RX_RING;
    return c;
}

static void io_write(void *ctx, const uint8_t *p, unsigned n)
{
    cmsdk_uart_t *u = CMSDK_UART0;
    unsigned i;
    (void)ctx;
    for (i = 0; i < n; i++) {
        while ((u->STATE & CMSDK_UART_STATE_TXFULL) != 0u) {
        }
        u->DATA = p[i];
    }
}

static int64_t io_now_ns(void *ctx)
{
    (void)ctx;
    return systick_now_ns();
}

static void io_wait(void *ctx, int64_t deadline_ns)
{
    (void)ctx;
    systick_wait(deadline_ns, rx_ready);
}

static void io_sleep_until(void *ctx, int64_t deadline_ns)
{
    (void)ctx;
    systick_sleep_until_ns(deadline_ns);
}

void ETHERNET_IRQHandler(void)
{
    lan9118_ack_irq(); /* the core only needs waking: the main loop reads the FIFOs */
}

static int eth_send(void *ctx, const uint8_t *p, unsigned n)
{
    (void)ctx;
    return lan9118_send(p, n);
}

static int eth_recv(void *ctx, uint8_t *p, unsigned cap)
{
    (void)ctx;
    return lan9118_recv(p, cap);
}

static int eth_ready(void)
{
    return lan9118_rx_pending() != 0u;
}

static void eth_wait(void *ctx, int64_t deadline_ns)
{
    (void)ctx;
    systick_wait(deadline_ns, eth_ready);
}

/* The value after option `opt` on the command line, NULL if absent. */
static const char *cmdline_value(const char *opt)
{
    unsigned i = 0u;
    while (i < cmdline_len) {
        const char *tok = cmdline + i;
        unsigned n = 0u;
        while (tok[n] != '\0') {
            n++;
        }
        i += n + 1u;
        {
            unsigned k = 0u;
            while (opt[k] != '\0' && tok[k] == opt[k]) {
                k++;
            }
            if (opt[k] == '\0' && tok[k] == '\0') {
                return i < cmdline_len ? cmdline + i : NULL;
            }
        }
    }
    return NULL;
}

static void read_cmdline(void)
{
    unsigned i;
    cmdline_len = 0u;
    if (semihost_get_cmdline(cmdline, (uint32_t)sizeof cmdline) != 0) {
        cmdline[0] = '\0';
        return;
    }
    for (i = 0u; i < sizeof cmdline && cmdline[i] != '\0'; i++) {
        if (cmdline[i] == ' ') {
            cmdline[i] = '\0';
        }
    }
    cmdline_len = i;
}

static int str_eq(const char *a, const char *b)
{
    while (*a != '\0' && *a == *b) {
        a++;
        b++;
    }
    return *a == *b;
}

void board_init(void)
{
    cmsdk_uart_t *u = CMSDK_UART0;
    uart_byte_io_t io;
    systick_init(MPS2_SYSCLK_HZ);
    u->CTRL = 0u;
    u->BAUDDIV = MPS2_SYSCLK_HZ / 115200u;
    u->INTSTATUS = 0xFu;
    u->CTRL = CMSDK_UART_CTRL_TXEN | CMSDK_UART_CTRL_RXEN | CMSDK_UART_CTRL_RXIRQ;
    cm4_nvic_enable(MPS2_IRQ_UART0_RX, 0x40u);
    io.ctx = NULL;
    io.getc = io_getc;
    io.write = io_write;
    io.now_ns = io_now_ns;
    io.wait = io_wait;
    io.sleep_until = io_sleep_until;
    uart_can_port_init(&uart_port, io);
    read_cmdline();
    {
        const char *link = cmdline_value("--link");
        static const uint8_t mac[6] = {0x02u, 0x00u, 0x00u, 0x00u, 0x0Du, 0x01u}; /* locally administered */
        if (link != NULL && str_eq(link, "eth") && lan9118_init(mac)) {
            eth_packet_io_t e;
            e.ctx = NULL;
            e.send = eth_send;
            e.recv = eth_recv;
            e.now_ns = io_now_ns;
            e.wait = eth_wait;
            e.sleep_until = io_sleep_until;
            eth_can_port_init(&eth_port, e, mac);
            cm4_nvic_enable(MPS2_IRQ_ETHERNET, 0x40u);
            use_eth = 1;
        } else if (link != NULL && !str_eq(link, "uart")) {
            board_console("damperctl firmware: --link: eth (with a LAN9118) or uart; using uart\n");
        }
    }
    cm4_enable_irq();
}

fw_can_port_t board_can_port(void)
{
    return use_eth ? eth_can_port(&eth_port) : uart_can_port(&uart_port);
}

const char *board_name(void)
{
    return use_eth ? "mps2-an386 (QEMU), CAN frames in Ethernet packets (LAN9118)"
                   : "mps2-an386 (QEMU), CAN frames over UART0";
}

void board_console(const char *s)
{
    semihost_write0(s);
}

/* "... --auth-key-file PATH ..." in the semihosting command line (the bridge's -semihosting-config
 * arg=...): the key file the runner wrote (checked by the bridge: this user's, mode 0600). */
int board_run_secret(uint8_t out[24])
{
    const char *path = cmdline_value("--auth-key-file");
    if (path == NULL) {
        return 0;
    }
    return (*path != '\0' && semihost_read_exact(path, out, 24u) == 0) ? 1 : -1;
}
