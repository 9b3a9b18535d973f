/* Monotonic and simulated clocks and wake-up jitter statistics (see
 * clock.h). */
#define _GNU_SOURCE
#include "platform/clock.h"

#include <errno.h>
#include <stddef.h>
#include <time.h>

static int64_t timespec_to_ns(const struct timespec *ts)
{
    return (int64_t)ts->tv_sec * BC_NS_PER_S + (int64_t)ts->tv_nsec;
}

static int64_t read_clock_ns(clockid_t id)
{
    struct timespec ts;
    /* Cannot fail for CLOCK_MONOTONIC / CLOCK_REALTIME with a valid
     * pointer (POSIX: EINVAL only for an unsupported clock id). */
    (void)clock_gettime(id, &ts);
    return timespec_to_ns(&ts);
}

static int64_t mono_now_ns(struct bc_clock *clk)
{
    (void)clk;
    return read_clock_ns(CLOCK_MONOTONIC);
}

static int64_t mono_wall_ns(struct bc_clock *clk)
{
    (void)clk;
    return read_clock_ns(CLOCK_REALTIME);
}

/* Absolute sleep (no drift accumulates across cycles); clock_nanosleep
 * returns the error number rather than setting errno, and after a signal
 * the same absolute deadline is simply slept on again. */
static int mono_sleep_until_ns(struct bc_clock *clk, int64_t deadline_ns)
{
    (void)clk;
    struct timespec ts = {
        .tv_sec = (time_t)(deadline_ns / BC_NS_PER_S),
        .tv_nsec = (long)(deadline_ns % BC_NS_PER_S),
    };
    int rc;
    do {
        rc = clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, NULL);
    } while (rc == EINTR);
    return rc == 0 ? 0 : -rc;
}

static const struct bc_clock_ops mono_ops = {
    .now_ns = mono_now_ns,
    .sleep_until_ns = mono_sleep_until_ns,
    .wall_ns = mono_wall_ns,
};

static int64_t sim_now_ns(struct bc_clock *clk)
{
    return clk->sim_now_ns;
}

static int64_t sim_wall_ns(struct bc_clock *clk)
{
    return clk->sim_wall_base_ns + clk->sim_now_ns;
}

static int sim_sleep_until_ns(struct bc_clock *clk, int64_t deadline_ns)
{
    if (deadline_ns > clk->sim_now_ns)
        clk->sim_now_ns = deadline_ns;
    return 0;
}

static const struct bc_clock_ops sim_ops = {
    .now_ns = sim_now_ns,
    .sleep_until_ns = sim_sleep_until_ns,
    .wall_ns = sim_wall_ns,
};

void bc_clock_init_monotonic(struct bc_clock *clk)
{
    clk->ops = &mono_ops;
    clk->sim_now_ns = 0;
    clk->sim_wall_base_ns = 0;
}

void bc_clock_init_simulated(struct bc_clock *clk, int64_t start_ns, int64_t wall_base_ns)
{
    clk->ops = &sim_ops;
    clk->sim_now_ns = start_ns;
    clk->sim_wall_base_ns = wall_base_ns;
}

int64_t bc_clock_now_ns(struct bc_clock *clk)
{
    return clk->ops->now_ns(clk);
}

int64_t bc_clock_wall_ns(struct bc_clock *clk)
{
    return clk->ops->wall_ns(clk);
}

int bc_clock_sleep_until_ns(struct bc_clock *clk, int64_t deadline_ns)
{
    if (deadline_ns < 0)
        return -EINVAL;
    return clk->ops->sleep_until_ns(clk, deadline_ns);
}

int bc_clock_is_simulated(const struct bc_clock *clk)
{
    return clk->ops == &sim_ops;
}

int bc_clock_sim_advance_ns(struct bc_clock *clk, int64_t dt_ns)
{
    if (!bc_clock_is_simulated(clk))
        return -ENOTSUP;
    if (dt_ns < 0 || clk->sim_now_ns > INT64_MAX - dt_ns)
        return -EINVAL;
    clk->sim_now_ns += dt_ns;
    return 0;
}

int bc_clock_sim_set_ns(struct bc_clock *clk, int64_t t_ns)
{
    if (!bc_clock_is_simulated(clk))
        return -ENOTSUP;
    if (t_ns < clk->sim_now_ns)
        return -EINVAL;
    clk->sim_now_ns = t_ns;
    return 0;
}

/* ---- Jitter ----------------------------------------------------------- */

void bc_jitter_init(struct bc_jitter *j)
{
    *j = (struct bc_jitter){.min_late_ns = INT64_MAX, .max_late_ns = INT64_MIN};
}

static size_t jitter_bucket(int64_t late_ns)
{
    if (late_ns < BC_NS_PER_US)
        return 0;
    uint64_t us = (uint64_t)(late_ns / BC_NS_PER_US); /* >= 1 */
    size_t k = 1;
    while (k < BC_JITTER_BUCKETS - 1 && us >= (UINT64_C(1) << k))
        k++;
    return k;
}

void bc_jitter_record(struct bc_jitter *j, int64_t deadline_ns, int64_t woke_ns)
{
    int64_t late = woke_ns - deadline_ns;
    j->n++;
    if (late < 0)
        j->early++;
    if (late < j->min_late_ns)
        j->min_late_ns = late;
    if (late > j->max_late_ns)
        j->max_late_ns = late;
    if (late > 0 && j->sum_late_ns > INT64_MAX - late)
        j->sum_late_ns = INT64_MAX;
    else if (late < 0 && j->sum_late_ns < INT64_MIN - late)
        j->sum_late_ns = INT64_MIN;
    else
        j->sum_late_ns += late;
    j->hist[jitter_bucket(late)]++;
}

int64_t bc_jitter_mean_ns(const struct bc_jitter *j)
{
    if (j->n == 0)
        return 0;
    return j->sum_late_ns / (int64_t)j->n;
}

int bc_clock_sleep_until_measured(struct bc_clock *clk, int64_t deadline_ns, struct bc_jitter *j,
                                  int64_t *ret_late_ns)
{
    int rc = bc_clock_sleep_until_ns(clk, deadline_ns);
    if (rc != 0)
        return rc;
    int64_t woke = bc_clock_now_ns(clk);
    bc_jitter_record(j, deadline_ns, woke);
    if (ret_late_ns)
        *ret_late_ns = woke - deadline_ns;
    return 0;
}
