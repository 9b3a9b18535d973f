/* lib/platform/clock: simulated clock semantics, absolute monotonic sleeps
 * (including restart after a signal), jitter statistics, and the real-time
 * helpers' "report, never abort" contract.
 *
 * Two ctest entries run this executable: test_platform_clock (no argument)
 * and test_platform_clock_rt (argument "rt"), the latter exiting 77 (ctest
 * "Skipped") when memory locking cannot safely be tried (sanitizer builds:
 * mlockall(MCL_CURRENT) would try to fault in ASan's terabytes of shadow). */
#define _GNU_SOURCE
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>
#include "bc_assert.h"

#include <errno.h>
#include <signal.h>
#include <stdio.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/time.h>
#include <sys/wait.h>
#include <unistd.h>

#include "platform/clock.h"
#include "platform/rt.h"

#if defined(__SANITIZE_ADDRESS__)
#define BC_TEST_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define BC_TEST_ASAN 1
#endif
#endif

static int g_skipped; /* set before skip(): main() turns it into exit 77 */

static void sim_clock_starts_where_told_and_moves_only_forward(void **state)
{
    (void)state;
    struct bc_clock clk;
    bc_clock_init_simulated(&clk, 5 * BC_NS_PER_S, INT64_C(1700000000) * BC_NS_PER_S);
    assert_true(bc_clock_is_simulated(&clk));
    assert_int_equal(bc_clock_now_ns(&clk), 5 * BC_NS_PER_S);
    /* Reading does not move it. */
    assert_int_equal(bc_clock_now_ns(&clk), 5 * BC_NS_PER_S);

    assert_int_equal(bc_clock_sim_advance_ns(&clk, 250 * BC_NS_PER_MS), 0);
    assert_int_equal(bc_clock_now_ns(&clk), 5250 * BC_NS_PER_MS);
    assert_int_equal(bc_clock_sim_advance_ns(&clk, -1), -EINVAL);
    assert_int_equal(bc_clock_sim_set_ns(&clk, 5 * BC_NS_PER_S), -EINVAL);
    assert_int_equal(bc_clock_now_ns(&clk), 5250 * BC_NS_PER_MS);
    assert_int_equal(bc_clock_sim_set_ns(&clk, 6 * BC_NS_PER_S), 0);
    assert_int_equal(bc_clock_now_ns(&clk), 6 * BC_NS_PER_S);
    assert_int_equal(bc_clock_sim_advance_ns(&clk, INT64_MAX), -EINVAL);
}

static void sim_clock_sleep_jumps_to_deadline_instantly(void **state)
{
    (void)state;
    struct bc_clock clk, mono;
    bc_clock_init_simulated(&clk, 0, 0);
    bc_clock_init_monotonic(&mono);

    int64_t real_before = bc_clock_now_ns(&mono);
    /* One hour of simulated sleep, 100 ms steps. */
    for (int64_t t = 100 * BC_NS_PER_MS; t <= 3600 * BC_NS_PER_S; t += 100 * BC_NS_PER_MS) {
        assert_int_equal(bc_clock_sleep_until_ns(&clk, t), 0);
        assert_int_equal(bc_clock_now_ns(&clk), t);
    }
    /* Bound: 36000 instant "sleeps" take far less than a second of real
     * time (generous, for loaded CI machines and sanitizers). */
    assert_true(bc_clock_now_ns(&mono) - real_before < BC_NS_PER_S);

    /* A deadline in the past leaves now alone (never backwards). */
    assert_int_equal(bc_clock_sleep_until_ns(&clk, 10), 0);
    assert_int_equal(bc_clock_now_ns(&clk), 3600 * BC_NS_PER_S);
    assert_int_equal(bc_clock_sleep_until_ns(&clk, -1), -EINVAL);
}

static void sim_clock_wall_is_base_plus_now(void **state)
{
    (void)state;
    struct bc_clock clk;
    const int64_t base = INT64_C(1436509052249713000); /* docs/formats.md example stamp */
    bc_clock_init_simulated(&clk, 0, base);
    assert_int_equal(bc_clock_wall_ns(&clk), base);
    assert_int_equal(bc_clock_sleep_until_ns(&clk, 42 * BC_NS_PER_MS), 0);
    assert_int_equal(bc_clock_wall_ns(&clk), base + 42 * BC_NS_PER_MS);
}

static void sim_only_operations_refuse_the_real_clock(void **state)
{
    (void)state;
    struct bc_clock clk;
    bc_clock_init_monotonic(&clk);
    assert_false(bc_clock_is_simulated(&clk));
    assert_int_equal(bc_clock_sim_advance_ns(&clk, 1), -ENOTSUP);
    assert_int_equal(bc_clock_sim_set_ns(&clk, 1), -ENOTSUP);
}

static void monotonic_clock_is_monotonic_and_wall_is_epoch(void **state)
{
    (void)state;
    struct bc_clock clk;
    bc_clock_init_monotonic(&clk);
    int64_t prev = bc_clock_now_ns(&clk);
    for (int i = 0; i < 1000; i++) {
        int64_t t = bc_clock_now_ns(&clk);
        assert_true(t >= prev);
        prev = t;
    }
    /* Wall clock after 2020-01-01 (1577836800 s): a plausibility bound. */
    assert_true(bc_clock_wall_ns(&clk) > INT64_C(1577836800) * BC_NS_PER_S);
}

static void monotonic_sleep_until_returns_after_the_deadline(void **state)
{
    (void)state;
    struct bc_clock clk;
    bc_clock_init_monotonic(&clk);
    for (int i = 0; i < 5; i++) {
        int64_t deadline = bc_clock_now_ns(&clk) + 20 * BC_NS_PER_MS;
        assert_int_equal(bc_clock_sleep_until_ns(&clk, deadline), 0);
        int64_t woke = bc_clock_now_ns(&clk);
        assert_true(woke >= deadline);
        /* Upper bound only against a hung sleep: 2 s on a loaded machine. */
        assert_true(woke - deadline < 2 * BC_NS_PER_S);
    }
    /* A deadline already past returns at once. */
    int64_t t0 = bc_clock_now_ns(&clk);
    assert_int_equal(bc_clock_sleep_until_ns(&clk, t0 - BC_NS_PER_S), 0);
    assert_true(bc_clock_now_ns(&clk) - t0 < BC_NS_PER_S);
    assert_int_equal(bc_clock_sleep_until_ns(&clk, -5), -EINVAL);
}

static volatile sig_atomic_t g_alarms;

static void on_alarm(int sig)
{
    (void)sig;
    g_alarms++;
}

static void monotonic_sleep_restarts_after_a_signal(void **state)
{
    (void)state;
    struct sigaction sa, old_sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_alarm;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = 0; /* no SA_RESTART: clock_nanosleep sees EINTR */
    assert_int_equal(sigaction(SIGALRM, &sa, &old_sa), 0);
    /* SIGALRM every 10 ms while sleeping 100 ms. */
    struct itimerval it = {.it_interval = {0, 10000}, .it_value = {0, 10000}};
    g_alarms = 0;
    assert_int_equal(setitimer(ITIMER_REAL, &it, NULL), 0);

    struct bc_clock clk;
    bc_clock_init_monotonic(&clk);
    int64_t deadline = bc_clock_now_ns(&clk) + 100 * BC_NS_PER_MS;
    int rc = bc_clock_sleep_until_ns(&clk, deadline);
    int64_t woke = bc_clock_now_ns(&clk);

    struct itimerval off = {{0, 0}, {0, 0}};
    setitimer(ITIMER_REAL, &off, NULL);
    sigaction(SIGALRM, &old_sa, NULL);

    assert_int_equal(rc, 0);
    assert_true(g_alarms >= 1);
    assert_true(woke >= deadline);
}

static void jitter_statistics_from_known_lateness(void **state)
{
    (void)state;
    struct bc_jitter j;
    bc_jitter_init(&j);
    assert_int_equal(bc_jitter_mean_ns(&j), 0);

    const int64_t d = 10 * BC_NS_PER_S;
    bc_jitter_record(&j, d, d + 500);              /* 0.5 us  -> bucket 0 */
    bc_jitter_record(&j, d, d + 1500);             /* 1.5 us  -> bucket 1 [1,2) */
    bc_jitter_record(&j, d, d + 3 * BC_NS_PER_MS); /* 3000 us -> bucket 12 [2048,4096) */
    bc_jitter_record(&j, d, d - 100);              /* early   -> bucket 0, counted */
    bc_jitter_record(&j, d, d + 10 * BC_NS_PER_S); /* 10 s    -> overflow bucket */
    assert_int_equal(j.n, 5);
    assert_int_equal(j.early, 1);
    assert_int_equal(j.min_late_ns, -100);
    assert_int_equal(j.max_late_ns, 10 * BC_NS_PER_S);
    assert_int_equal(j.hist[0], 2);
    assert_int_equal(j.hist[1], 1);
    assert_int_equal(j.hist[12], 1);
    assert_int_equal(j.hist[BC_JITTER_BUCKETS - 1], 1);
    /* Mean by hand: (500 + 1500 + 3e6 - 100 + 1e10) / 5 = 2000600380. */
    assert_int_equal(bc_jitter_mean_ns(&j), INT64_C(2000600380));
}

static void jitter_sum_saturates(void **state)
{
    (void)state;
    struct bc_jitter j;
    bc_jitter_init(&j);
    bc_jitter_record(&j, 0, INT64_MAX);
    bc_jitter_record(&j, 0, INT64_MAX);
    assert_int_equal(j.sum_late_ns, INT64_MAX);
}

static void measured_sleep_on_sim_clock_is_never_late(void **state)
{
    (void)state;
    struct bc_clock clk;
    struct bc_jitter j;
    bc_clock_init_simulated(&clk, 0, 0);
    bc_jitter_init(&j);
    int64_t late = -1;
    for (int i = 1; i <= 100; i++)
        assert_int_equal(bc_clock_sleep_until_measured(&clk, i * 50 * BC_NS_PER_MS, &j, &late), 0);
    assert_int_equal(late, 0);
    assert_int_equal(j.n, 100);
    assert_int_equal(j.max_late_ns, 0);
    assert_int_equal(j.min_late_ns, 0);
    assert_int_equal(j.hist[0], 100);
    /* Errors record nothing. */
    assert_int_equal(bc_clock_sleep_until_measured(&clk, -1, &j, NULL), -EINVAL);
    assert_int_equal(j.n, 100);
}

static void measured_sleep_on_real_clock_is_late_never_early(void **state)
{
    (void)state;
    struct bc_clock clk;
    struct bc_jitter j;
    bc_clock_init_monotonic(&clk);
    bc_jitter_init(&j);
    int64_t next = bc_clock_now_ns(&clk);
    for (int i = 0; i < 50; i++) {
        next += 2 * BC_NS_PER_MS; /* 500 Hz fixed step, absolute deadlines */
        assert_int_equal(bc_clock_sleep_until_measured(&clk, next, &j, NULL), 0);
    }
    assert_int_equal(j.n, 50);
    assert_int_equal(j.early, 0);
    assert_true(j.min_late_ns >= 0);
    assert_true(j.max_late_ns >= j.min_late_ns);
    assert_true(bc_jitter_mean_ns(&j) >= 0);
    uint64_t total = 0;
    for (size_t k = 0; k < BC_JITTER_BUCKETS; k++)
        total += j.hist[k];
    assert_int_equal(total, 50);
    print_message("real-clock wake-up lateness: min %lld ns, mean %lld ns, max %lld ns\n",
                  (long long)j.min_late_ns, (long long)bc_jitter_mean_ns(&j),
                  (long long)j.max_late_ns);
}

static void rt_strerror_names_not_permitted(void **state)
{
    (void)state;
    assert_string_equal(bc_rt_strerror(0), "ok");
    assert_string_equal(bc_rt_strerror(-EPERM), "not permitted");
    assert_string_equal(bc_rt_strerror(-EINVAL), "invalid priority");
    assert_string_equal(bc_rt_strerror(-EIO), "failed");
}

static void fifo_rejects_priority_out_of_range(void **state)
{
    (void)state;
    assert_int_equal(bc_rt_set_fifo(0), -EINVAL);
    assert_int_equal(bc_rt_set_fifo(100), -EINVAL);
    assert_int_equal(bc_rt_set_fifo(-3), -EINVAL);
}

/* Run fn in a child process (so a real-time policy or locked memory never
 * leaks into the test runner) and return its result code. */
static int in_child(int (*fn)(void))
{
    pid_t pid = fork();
    if (pid == 0)
        _exit(-fn() & 0xff); /* errno values < 256 */
    assert_true(pid > 0);
    int status = 0;
    assert_int_equal(waitpid(pid, &status, 0), pid);
    assert_true(WIFEXITED(status));
    return -WEXITSTATUS(status);
}

static int fifo_then_report(void)
{
    return bc_rt_set_fifo(1);
}

static void fifo_applies_or_reports_not_permitted(void **state)
{
    (void)state;
    int rc = in_child(fifo_then_report);
    print_message("SCHED_FIFO priority 1 here: %s\n", bc_rt_strerror(rc));
    assert_true(rc == 0 || rc == -EPERM);
}

#ifndef BC_TEST_ASAN
static int lock_then_report(void)
{
    int rc = bc_rt_lock_memory();
    if (rc == 0)
        munlockall();
    return rc;
}
#endif

static void lock_memory_applies_or_reports(void **state)
{
    (void)state;
#ifdef BC_TEST_ASAN
    g_skipped = 1;
    print_message("SKIP: mlockall(MCL_CURRENT) under AddressSanitizer would fault in its "
                  "shadow memory; run the non-sanitized build for this test\n");
    skip();
#else
    int rc = in_child(lock_then_report);
    print_message("mlockall(MCL_CURRENT|MCL_FUTURE) here: %s\n", bc_rt_strerror(rc));
    assert_true(rc == 0 || rc == -EPERM || rc == -ENOMEM || rc == -EAGAIN);
#endif
}

int main(int argc, char **argv)
{
    const struct CMUnitTest clock_tests[] = {
        cmocka_unit_test(sim_clock_starts_where_told_and_moves_only_forward),
        cmocka_unit_test(sim_clock_sleep_jumps_to_deadline_instantly),
        cmocka_unit_test(sim_clock_wall_is_base_plus_now),
        cmocka_unit_test(sim_only_operations_refuse_the_real_clock),
        cmocka_unit_test(monotonic_clock_is_monotonic_and_wall_is_epoch),
        cmocka_unit_test(monotonic_sleep_until_returns_after_the_deadline),
        cmocka_unit_test(monotonic_sleep_restarts_after_a_signal),
        cmocka_unit_test(jitter_statistics_from_known_lateness),
        cmocka_unit_test(jitter_sum_saturates),
        cmocka_unit_test(measured_sleep_on_sim_clock_is_never_late),
        cmocka_unit_test(measured_sleep_on_real_clock_is_late_never_early),
    };
    const struct CMUnitTest rt_tests[] = {
        cmocka_unit_test(rt_strerror_names_not_permitted),
        cmocka_unit_test(fifo_rejects_priority_out_of_range),
        cmocka_unit_test(fifo_applies_or_reports_not_permitted),
        cmocka_unit_test(lock_memory_applies_or_reports),
    };
    if (argc > 1 && strcmp(argv[1], "rt") == 0) {
        int failed = cmocka_run_group_tests_name("platform_rt", rt_tests, NULL, NULL);
        return failed ? failed : (g_skipped ? 77 : 0);
    }
    return cmocka_run_group_tests_name("platform_clock", clock_tests, NULL, NULL);
}
