/* Shared helpers of the firmware tests. */
#ifndef DAMPERCTL_TEST_COMMON_H
#define DAMPERCTL_TEST_COMMON_H

#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include "fw_app.h"

/* Deterministic PRNG (xorshift64*) so failures reproduce. */
typedef struct { uint64_t s; } test_rng_t;

static inline double test_rng_uniform(test_rng_t *r) /* [0, 1) */
{
    r->s ^= r->s >> 12;
    r->s ^= r->s << 25;
    r->s ^= r->s >> 27;
    return (double)((r->s * 2685821657736338717ULL) >> 11) * (1.0 / 9007199254740992.0);
}

static inline double test_rng_symmetric(test_rng_t *r, double half_width) /* [-w, w) */
{
    return (2.0 * test_rng_uniform(r) - 1.0) * half_width;
}

static inline fw_sample_t make_sample(int64_t seq, int8_t n_y, float y0, float y1)
{
    fw_sample_t s;
    int i;
    s.utime = 1000 * seq + 7;
    s.seq = seq;
    s.n_y = n_y;
    for (i = 0; i < FW_MAX_NY; i++) {
        s.y[i] = 0.0f;
    }
    s.y[0] = y0;
    s.y[1] = y1;
    return s;
}

#endif
