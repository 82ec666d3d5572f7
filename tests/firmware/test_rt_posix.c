/* rt_posix: wake-up latency histogram quantiles (as cyclictest counts: whole microseconds). */
#include <math.h>

#include "test_common.h"
#include "rt_posix.h"

static rt_latency_t h;

static void test_quantiles(void **state)
{
    int i;
    (void)state;
    rt_latency_reset(&h);
    assert_true(rt_latency_quantile_us(&h, 0.5) == 0.0);
    for (i = 0; i < 980; i++) {
        rt_latency_add(&h, 20500); /* 20.5 us -> bin 20 */
    }
    for (i = 0; i < 19; i++) {
        rt_latency_add(&h, 150000); /* 150 us */
    }
    rt_latency_add(&h, 25000000); /* 25 ms: beyond the bins */
    rt_latency_add(&h, -5000);    /* early (a signal): counts as 0 */
    assert_int_equal(h.n, 1001);
    assert_int_equal(h.over, 1);
    assert_true(rt_latency_quantile_us(&h, 0.5) == 20.0);
    /* sorted: 1 early (0 us), 980 at 20 us, 19 at 150 us, 1 at 25 ms */
    assert_true(rt_latency_quantile_us(&h, 0.99) == 150.0);  /* the 991st of 1001 */
    assert_true(rt_latency_quantile_us(&h, 0.999) == 150.0); /* the 1000th */
    rt_latency_add(&h, 30000000);                             /* 1002: the 1001st is now in the overflow */
    assert_true(rt_latency_quantile_us(&h, 0.999) == 30000.0); /* beyond the bins: the max */
    assert_true(fabs(rt_latency_quantile_us(&h, 1.0) - 30000.0) < 1e-9);
}

int main(void)
{
    const struct CMUnitTest tests[] = {cmocka_unit_test(test_quantiles)};
    return cmocka_run_group_tests(tests, NULL, NULL);
}
