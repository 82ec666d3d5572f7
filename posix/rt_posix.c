#define _GNU_SOURCE /* sched_setscheduler, mlockall under -std=c99 */
#include "rt_posix.h"

#include <errno.h>
#include <sched.h>
#include <string.h>
#include <sys/mman.h>

static void append(char *dst, size_t n, const char *what, int err)
{
    size_t len = strlen(dst);
    if (len + 1 < n) {
        (void)snprintf(dst + len, n - len, "%s%s: %s", len ? "; " : "", what, strerror(err));
    }
}

/* noinline, volatile: the compiler may not drop the writes */
static void touch_stack(unsigned bytes)
{
    volatile unsigned char buf[256 * 1024];
    unsigned i, n = bytes < sizeof(buf) ? bytes : (unsigned)sizeof(buf);
    for (i = 0; i < n; i += 4096u) {
        buf[i] = 0;
    }
}

void rt_setup(int priority, unsigned stack_bytes, rt_setup_t *out)
{
    struct sched_param sp;
    memset(out, 0, sizeof(*out));
    out->priority = priority;
    memset(&sp, 0, sizeof(sp));
    sp.sched_priority = priority;
    if (sched_setscheduler(0, SCHED_FIFO, &sp) == 0) {
        out->fifo = true;
    } else {
        append(out->note, sizeof(out->note), "SCHED_FIFO refused", errno);
    }
    if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
        out->locked = true;
        touch_stack(stack_bytes);
    } else {
        append(out->note, sizeof(out->note), "mlockall refused", errno);
    }
}

void rt_describe(const char *program, const rt_setup_t *rt, FILE *out)
{
    if (rt->fifo && rt->locked) {
        fprintf(out, "%s: real time: SCHED_FIFO priority %d, memory locked\n", program, rt->priority);
    } else {
        fprintf(out, "%s: real time: %s; running on %s, memory %s\n", program, rt->note,
                rt->fifo ? "with SCHED_FIFO" : "with the normal scheduler",
                rt->locked ? "locked" : "not locked");
    }
}

void rt_latency_reset(rt_latency_t *h)
{
    memset(h, 0, sizeof(*h));
}

void rt_latency_add(rt_latency_t *h, int64_t late_ns)
{
    const int64_t ns = late_ns < 0 ? 0 : late_ns;
    const int64_t us = ns / 1000;
    if (us >= RT_HIST_BINS) {
        h->over++;
    } else {
        h->bins[us]++;
    }
    if (ns > h->max_ns) {
        h->max_ns = ns;
    }
    h->sum_ns += (double)ns;
    h->n++;
}

double rt_latency_quantile_us(const rt_latency_t *h, double p)
{
    uint64_t need, seen = 0;
    unsigned i;
    if (h->n == 0) {
        return 0.0;
    }
    if (p >= 1.0) {
        return (double)h->max_ns / 1000.0;
    }
    need = (uint64_t)(p * (double)h->n);
    if ((double)need < p * (double)h->n) {
        need++; /* ceil: the smallest bin holding at least p of the samples */
    }
    for (i = 0; i < RT_HIST_BINS; i++) {
        seen += h->bins[i];
        if (seen >= need) {
            return (double)i; /* whole microseconds, as cyclictest's histogram */
        }
    }
    return (double)h->max_ns / 1000.0; /* in the overflow: at most the max */
}

void rt_latency_write_json(FILE *out, const rt_latency_t *h)
{
    fprintf(out, "{\"p50\": %.1f, \"p99\": %.1f, \"p999\": %.1f, \"max\": %.1f, \"mean\": %.2f, \"samples\": %llu}",
            rt_latency_quantile_us(h, 0.5), rt_latency_quantile_us(h, 0.99), rt_latency_quantile_us(h, 0.999),
            rt_latency_quantile_us(h, 1.0), h->n ? h->sum_ns / (double)h->n / 1000.0 : 0.0,
            (unsigned long long)h->n);
}
