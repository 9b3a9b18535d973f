/* The fixed-step loop of brakecurved (docs/daemon.md, "The loop"): wake on
 * absolute CLOCK_MONOTONIC deadlines (or the simulated clock in replay),
 * latch the inputs, run one onboard cycle, publish and record, feed the
 * watchdog. The same code runs in real time and in replay. */
#include <errno.h>
#include <inttypes.h>
#include <signal.h>
#include <stdio.h>
#include <string.h>

#include "daemon.h"
#include "platform/notify.h"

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
        bc_daemon_poll_dds(d, now);
        bc_onboard_inputs in;
        bc_latch_cycle_inputs(&d->latch, now, &in);
        bc_onboard_output out;
        bc_onboard_cycle(d->ob, &in, &out);
        if (out.curves_changed)
            d->curves_version++;
        bc_publish_cycle(d, now, &out);
        if (d->record) {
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
            int64_t used = bc_clock_now_ns(&d->clock) - start_real;
            stats_add(&d->cycle_stats, (uint32_t)(used / 1000));
            if (used > period_ns)
                d->cycle_stats.overruns++;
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
        if (d->max_cycles && cycles >= d->max_cycles)
            break;
        if (d->replay && d->can_ended)
            break;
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
