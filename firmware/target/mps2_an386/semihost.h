/* Arm semihosting (BKPT 0xAB on M-profile) for QEMU: console text and the exit code. Diagnostics
 * and the bench image only; never on the STM32 and never in the control loop. */
#ifndef DAMPERCTL_SEMIHOST_H
#define DAMPERCTL_SEMIHOST_H

#include <stdint.h>

void semihost_write0(const char *s);
__attribute__((noreturn)) void semihost_exit(int code);
/* decimal / hex text helpers for the console (no printf) */
void semihost_write_u32(uint32_t v);

#endif
