/* SMSC LAN9118 / LAN9220 Ethernet controller of the MPS2 board (QEMU -M mps2-an386 models it at
 * 0x40200000, interrupt 13): just enough for the PIL link, polled FIFOs and one receive
 * interrupt to wake the core (SMSC LAN9220 datasheet, "System Control and Status Registers"). */
#ifndef DAMPERCTL_LAN9118_H
#define DAMPERCTL_LAN9118_H

#include <stdint.h>

#define LAN9118_BASE 0x40200000u
#define MPS2_IRQ_ETHERNET 13u

/* 1: the controller answered its byte-order test and is set up (promiscuous, TX and RX on); 0: no
 * controller at LAN9118_BASE. */
int lan9118_init(const uint8_t mac[6]);
/* Packets waiting in the receive status FIFO. */
unsigned lan9118_rx_pending(void);
/* The next packet into p (at most cap bytes, without its FCS): its length, 0 if none, -1 if it was
 * longer than cap or had a receive error (dropped). */
int lan9118_recv(uint8_t *p, unsigned cap);
/* Queues one packet of n bytes (<= 1514): 0, or -1 if the TX FIFO has no room for it. */
int lan9118_send(const uint8_t *p, unsigned n);
/* The interrupt handler's part: acknowledges the receive status interrupt. */
void lan9118_ack_irq(void);

#endif
