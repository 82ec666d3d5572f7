/* Real-time support of the Linux loops (damperctl-fw --mode realtime, damperctl-sim --mode
 * realtime): SCHED_FIFO and locked memory when the system allows them, and a bounded histogram
 * of the loop's own wake-up latency (how late each absolute deadline was met). POSIX, not for
 * the target; no heap. */
#ifndef DAMPERCTL_RT_POSIX_H
#define DAMPERCTL_RT_POSIX_H

#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>

#ifdef __cplusplus
extern "C" {
#endif

#define RT_DEFAULT_PRIORITY 80 /* SCHED_FIFO priority, as cyclictest -p 80 */
#define RT_HIST_BINS 20000      /* 1 us bins: 0 .. 20 ms, later wake-ups counted in `over` */

typedef struct {
    bool fifo;        /* SCHED_FIFO granted */
    bool locked;      /* mlockall(MCL_CURRENT | MCL_FUTURE) granted */
    int priority;     /* the FIFO priority asked for */
    char note[160];   /* what was refused and why (empty when both were granted) */
} rt_setup_t;

/* Asks for SCHED_FIFO at `priority` (1..99) for the calling thread (threads created later, such
 * as LCM's, inherit it) and locks current and future memory, then touches `stack_bytes` of stack
 * so the loop takes no page fault. Never fails: what was refused (not root, RLIMIT_RTPRIO or
 * RLIMIT_MEMLOCK, a container) is in out->note, and the loop runs as a normal process. */
void rt_setup(int priority, unsigned stack_bytes, rt_setup_t *out);

/* One line for stderr: "real time: SCHED_FIFO 80, memory locked" or the fallback and why. */
void rt_describe(const char *program, const rt_setup_t *rt, FILE *out);

typedef struct {
    uint32_t bins[RT_HIST_BINS];
    uint64_t n;      /* samples */
    uint64_t over;   /* samples >= RT_HIST_BINS us */
    int64_t max_ns;
    double sum_ns;
} rt_latency_t;

void rt_latency_reset(rt_latency_t *h);
/* late_ns: wake-up time minus the deadline (a negative value, an early return, counts as 0). */
void rt_latency_add(rt_latency_t *h, int64_t late_ns);
/* [us] the p-quantile (0 < p < 1) in whole microseconds (its 1 us bin, as cyclictest's histogram
 * counts); the exact max for p == 1; 0 when empty. */
double rt_latency_quantile_us(const rt_latency_t *h, double p);

/* {"p50": .., "p99": .., "p999": .., "max": .., "mean": .., "samples": n} without a newline. */
void rt_latency_write_json(FILE *out, const rt_latency_t *h);

#ifdef __cplusplus
}
#endif

#endif
