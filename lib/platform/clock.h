/* The clock interface of lib/platform: the one place above the kernel where
 * time is read and slept on (docs/style.md, "pure core, thin edges"). Code above
 * lib/platform takes a `struct bc_clock *` and never calls clock_gettime or
 * clock_nanosleep itself, so the daemon's fixed-step loop runs unchanged on
 * the real monotonic clock and on the simulated clock of an
 * --as-fast-as-possible replay.
 *
 * Two time bases cross this interface, both as int64 nanoseconds:
 *  - "now": CLOCK_MONOTONIC (real) or the simulated variable; used for
 *    deadlines, ages and pacing. Origin unspecified, never goes backwards.
 *  - "wall": CLOCK_REALTIME (real) or wall_base_ns + now (simulated); used
 *    only to stamp records, never for deadlines.
 *
 * Also here: wake-up jitter measurement. The real-time helpers of the
 * daemon's start-up (memory locking, SCHED_FIFO) are rt.h. */
#ifndef BC_PLATFORM_CLOCK_H
#define BC_PLATFORM_CLOCK_H

#include <stdint.h>

#define BC_NS_PER_S INT64_C(1000000000)
#define BC_NS_PER_MS INT64_C(1000000)
#define BC_NS_PER_US INT64_C(1000)

struct bc_clock;

/* The operations of one clock implementation. A caller may provide its own
 * (e.g. a test double); the two shipped ones are set by the *_init below. */
struct bc_clock_ops {
    int64_t (*now_ns)(struct bc_clock *clk);
    int (*sleep_until_ns)(struct bc_clock *clk, int64_t deadline_ns);
    int64_t (*wall_ns)(struct bc_clock *clk);
};

/* One clock: its operations plus the state of the simulated clock (unused by
 * the monotonic one). Caller-owned storage; no allocation, no global state. */
struct bc_clock {
    const struct bc_clock_ops *ops;
    int64_t sim_now_ns;       /* simulated: the current time */
    int64_t sim_wall_base_ns; /* simulated: wall time when sim_now_ns == 0 */
};

/* The real clock: now = CLOCK_MONOTONIC, wall = CLOCK_REALTIME, and
 * sleep_until = clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME), restarted
 * on EINTR. */
void bc_clock_init_monotonic(struct bc_clock *clk);

/* The simulated clock: now starts at start_ns and changes only when the
 * caller advances it or when sleep_until jumps it (instantly) to the
 * deadline. wall = wall_base_ns + now (so records of a replay are
 * byte-identical from run to run). */
void bc_clock_init_simulated(struct bc_clock *clk, int64_t start_ns, int64_t wall_base_ns);

/* Current time of the clock's "now" base, ns. Reading CLOCK_MONOTONIC
 * cannot fail on Linux with a valid clock id, so there is no error path. */
int64_t bc_clock_now_ns(struct bc_clock *clk);

/* Wall-clock stamp for records, ns since the Unix epoch (see above). */
int64_t bc_clock_wall_ns(struct bc_clock *clk);

/* Sleep until now >= deadline_ns (absolute, in the "now" base). A deadline
 * already past returns at once. The real clock restarts the sleep after a
 * signal (EINTR), so it never returns early. The simulated clock sets now to
 * the deadline (if later) and returns at once.
 * Returns 0, or -EINVAL for a negative deadline. */
int bc_clock_sleep_until_ns(struct bc_clock *clk, int64_t deadline_ns);

/* Simulated clock only: advance now by dt_ns >= 0 (-EINVAL if negative),
 * or set it to t_ns (-EINVAL if that would move it backwards). -ENOTSUP on
 * a clock that is not the simulated one. */
int bc_clock_sim_advance_ns(struct bc_clock *clk, int64_t dt_ns);
int bc_clock_sim_set_ns(struct bc_clock *clk, int64_t t_ns);

/* 1 if clk is the simulated clock, 0 otherwise. */
int bc_clock_is_simulated(const struct bc_clock *clk);

/* ---- Wake-up jitter -------------------------------------------------- */

/* Histogram of lateness: bucket 0 counts lateness < 1 us; bucket k in
 * 1..BC_JITTER_BUCKETS-2 counts [2^(k-1), 2^k) us; the last bucket counts
 * everything >= 2^(BC_JITTER_BUCKETS-2) us (about 262 ms). */
#define BC_JITTER_BUCKETS 20

/* Lateness statistics of wake-ups against their deadlines (lateness =
 * wake-up time - deadline, ns). An early wake-up (negative lateness, which
 * an absolute sleep must never produce) is counted in `early` and also
 * enters min/max/sum. */
struct bc_jitter {
    uint64_t n;
    uint64_t early;
    int64_t min_late_ns;
    int64_t max_late_ns;
    int64_t sum_late_ns; /* saturating */
    uint64_t hist[BC_JITTER_BUCKETS];
};

void bc_jitter_init(struct bc_jitter *j);

/* Record one wake-up at woke_ns for deadline_ns (same time base). */
void bc_jitter_record(struct bc_jitter *j, int64_t deadline_ns, int64_t woke_ns);

/* Mean lateness, ns (0 when nothing was recorded), truncated toward zero. */
int64_t bc_jitter_mean_ns(const struct bc_jitter *j);

/* Sleep until deadline_ns on clk, then record the lateness of the wake-up
 * in j. If ret_late_ns is not NULL it receives that lateness. Returns what
 * bc_clock_sleep_until_ns returns (nothing is recorded on error). */
int bc_clock_sleep_until_measured(struct bc_clock *clk, int64_t deadline_ns, struct bc_jitter *j,
                                  int64_t *ret_late_ns);

#endif
