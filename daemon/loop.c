/* The fixed-step loop of brakecurved (docs/daemon.md, "The loop"): wake on
 * absolute CLOCK_MONOTONIC deadlines (or the simulated clock in replay),
 * latch the inputs, run one onboard cycle, publish and record, feed the
 * watchdog. The same code runs in real time and in replay. */
#include <errno.h>
#include <inttypes.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "daemon.h"
#include "platform/notify.h"
#include "stats/sort.h"

static volatile sig_atomic_t stop_requested;

static void on_signal(int sig)
{
    (void)sig;
    stop_requested = 1;
}

static void install_signals(void)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
}

/* Insertion into a sorted window would cost; the window is sorted only when
 * Health is published (once per second). */
static void stats_add(bc_cycle_stats *s, uint32_t us)
{
    s->us[s->n % BC_STATS_WINDOW] = us;
    s->n++;
    if (us > s->max_us_run)
        s->max_us_run = us;
}

static int cmp_u32(const void *a, const void *b)
{
    uint32_t x = *(const uint32_t *)a, y = *(const uint32_t *)b;
    return (x > y) - (x < y);
}

void bc_cycle_stats_summarize(const bc_cycle_stats *s, bc_cycle_summary *ret)
{
    static uint32_t sorted[BC_STATS_WINDOW];
    uint32_t n = s->n < BC_STATS_WINDOW ? s->n : BC_STATS_WINDOW;
    memset(ret, 0, sizeof *ret);
    memcpy(sorted, s->us, n * sizeof *sorted);
    bc_sort(sorted, n, sizeof *sorted, cmp_u32); /* qsort mallocs for 256 and more */
    ret->n = n;
    if (n) {
        ret->min_us = sorted[0];
        ret->median_us = sorted[n / 2];
        ret->p99_us = sorted[(n * 99) / 100];
        ret->max_us = sorted[n - 1];
    }
}

/* The time base of the record and the samples (docs/daemon.md, "Time"):
 * in replay the log's own timestamps: cycle k runs k cycles after the log's
 * first frame (the loop's start), as a live daemon started with the log
 * would; live the UNIX epoch (CLOCK_REALTIME - loop clock, once at start:
 * the loop clock stays monotonic, a later step of the wall clock is not
 * followed). */
static void epoch_init(bc_daemon *d, int64_t t0)
{
    if (d->epoch_known)
        return;
    if (d->replay) {
        if (!d->can.log_started)
            return; /* no frame yet */
        d->epoch_offset_ns = d->can.log_t0_us * 1000 - t0;
    } else {
        struct timespec ts;
        clock_gettime(CLOCK_REALTIME, &ts);
        d->epoch_offset_ns =
            (int64_t)ts.tv_sec * 1000000000 + ts.tv_nsec - bc_clock_now_ns(&d->clock);
    }
    d->epoch_known = true;
}

int bc_daemon_run(bc_daemon *d)
{
    install_signals();
    const int64_t period_ns = (int64_t)d->cfg.cycle_ms * 1000000;
    const int64_t t0 = bc_clock_now_ns(&d->clock);
    int64_t next = t0 + period_ns;
    d->log_offset_ns = t0;
    int64_t last_watchdog = t0, last_health = t0;
    const int64_t watchdog_ns = (int64_t)d->watchdog_usec * 1000 / 2;
    bool ready_sent = false;
    uint64_t cycles = 0;
    snprintf(d->stop_why, sizeof d->stop_why, "SIGINT/SIGTERM");
    int64_t last_now = t0;
    for (;;) {
        if (stop_requested)
            break;
        if (bc_clock_sleep_until_ns(&d->clock, next) < 0)
            return 1;
        int64_t now = bc_clock_now_ns(&d->clock);
        int64_t start_real = now;
        last_now = now;
        if (d->replay)
            bc_clock_sim_set_ns(&d->log_clock, next - t0);
        bc_daemon_poll_can(d);
        if (d->replay && d->can_ended && d->can.counters.rx_frames == 0) {
            /* an empty file, or one that is not a candump log: exiting 0
             * after supervising nothing would look like a good run */
            const char *why = bc_canport_last_error(&d->can);
            fprintf(stderr, "brakecurved: --replay %s: not a CAN log: no frame in it (%s)\n",
                    d->log_name, why && why[0] ? why : "the file is empty");
            d->fatal = true;
            snprintf(d->stop_why, sizeof d->stop_why, "not a CAN log");
            return 1;
        }
        epoch_init(d, t0);
        bc_daemon_poll_dds(d, now);
        bc_onboard_inputs in;
        bc_latch_cycle_inputs(&d->latch, now, &in);
        bc_restart_inputs(d, &in);
        bc_onboard_output out;
        bc_onboard_cycle(d->ob, &in, &out);
        bc_restart_cycle(d, now, &in, &out);
        d->last_out = out;
        if (out.curves_changed)
            d->curves_version++;
        bc_publish_cycle(d, now, &out);
        if (d->record) {
            if (cycles == 0)
                bc_record_start(d->record, d, now);
            if (out.curves_changed) {
                bc_record_curves(d->record, d, now);
                bc_record_track(d->record, d, now);
            }
            bc_record_limits(d->record, d, now, &out);
        }
        if (now - last_health >= 1000000000) {
            if (d->record)
                bc_record_health(d->record, d, now);
            last_health = now;
        }
        if (!d->as_fast_as_possible) {
            /* A cycle overruns when it ends after the next cycle's deadline,
             * whatever delayed it: its own computation, or the process not
             * running at all (preempted, stopped: then the wake-up is late
             * and the computation short) */
            int64_t end = bc_clock_now_ns(&d->clock);
            int64_t used = end - start_real;
            stats_add(&d->cycle_stats, (uint32_t)(used / 1000));
            if (end > next + period_ns) {
                d->cycle_stats.overruns++;
                d->cycle_stats.missed_deadlines += (uint64_t)((end - next) / period_ns);
            }
        }
        /* The watchdog is fed only here: if the loop stops advancing, systemd
         * sees it (WatchdogSec). */
        if (!ready_sent) {
            bc_notify_ready();
            ready_sent = true;
        }
        if (watchdog_ns > 0 && now - last_watchdog >= watchdog_ns) {
            bc_notify_watchdog();
            last_watchdog = now;
        }
        cycles++;
        if (d->max_cycles && cycles >= d->max_cycles) {
            snprintf(d->stop_why, sizeof d->stop_why, "--cycles %" PRIu64, d->max_cycles);
            break;
        }
        if (d->replay && d->can_ended) {
            snprintf(d->stop_why, sizeof d->stop_why, "end of the log");
            break;
        }
        next += period_ns;
        if (!d->as_fast_as_possible && bc_clock_now_ns(&d->clock) > next) {
            /* overrun: skip the missed deadlines, keep the phase */
            int64_t late = bc_clock_now_ns(&d->clock) - next;
            next += (late / period_ns + 1) * period_ns;
        }
    }
    /* the record closes with the counts of every input handed in (the
     * periodic Health may be up to a second older) */
    if (d->record && cycles > 0 && last_health != last_now)
        bc_record_health(d->record, d, last_now);
    bc_notify_stopping();
    return 0;
}
