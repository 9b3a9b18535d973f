/* The candump-log replay port (canport.h, bc_canport_open_log): frames of a
 * candump -l log, paced on the port's clock from the first frame's time. */
#include "platform/canport_internal.h"

#include <errno.h>
#include <stdio.h>
#include <string.h>

static int log_init(struct bc_canport *p, const struct bc_canport_opts *opts, const char *name,
                    struct bc_clock *clk)
{
    int rc = bc__canport_init(p, opts, clk);
    if (rc < 0)
        return rc;
    p->log_speed = 1.0;
    if (opts) {
        if (!(opts->speed >= 0.0) || opts->speed > 1e9) { /* also NaN */
            p->last_error = "replay speed must be > 0";
            return -EINVAL;
        }
        if (opts->speed > 0.0)
            p->log_speed = opts->speed;
        if (opts->iface && opts->iface[0]) {
            size_t n = strlen(opts->iface);
            if (n >= BC_CAN_IFNAME_MAX) {
                p->last_error = "interface name longer than 15 characters";
                return -EINVAL;
            }
            memcpy(p->log_iface, opts->iface, n + 1);
        }
    }
    const char *nm = name ? name : "(candump)";
    size_t n = strlen(nm);
    if (n >= sizeof p->log_name)
        n = sizeof p->log_name - 1;
    memcpy(p->log_name, nm, n);
    p->log_name[n] = '\0';
    return 0;
}

int bc_canport_open_log(struct bc_canport *p, const char *path, const struct bc_canport_opts *opts,
                        struct bc_clock *clk)
{
    if (!path)
        return -EINVAL;
    int rc = log_init(p, opts, path, clk);
    if (rc < 0)
        return rc;
    FILE *fp = fopen(path, "re");
    if (!fp) {
        p->last_error = "cannot open the candump log";
        return -errno;
    }
    p->log_fp = fp;
    bc_candump_reader_init_file(&p->log, fp, p->log_name);
    p->kind = BC__CANPORT_LOG;
    p->status = BC_CANPORT_ERROR_ACTIVE;
    return 0;
}

int bc_canport_open_log_mem(struct bc_canport *p, const char *data, size_t len, const char *name,
                            const struct bc_canport_opts *opts, struct bc_clock *clk)
{
    if (!data && len > 0)
        return -EINVAL;
    int rc = log_init(p, opts, name, clk);
    if (rc < 0)
        return rc;
    bc_candump_reader_init_mem(&p->log, data, len, p->log_name);
    p->kind = BC__CANPORT_LOG;
    p->status = BC_CANPORT_ERROR_ACTIVE;
    return 0;
}

/* Pacing time of a log frame: the anchor plus its offset from the first
 * frame, divided by the speed factor (integer arithmetic at speed 1 so a
 * real-time replay is exact to the nanosecond). */
static int64_t log_due_ns(const struct bc_canport *p, int64_t t_us)
{
    int64_t dt_ns = (t_us - p->log_t0_us) * BC_NS_PER_US;
    if (p->log_speed != 1.0)
        dt_ns = (int64_t)((double)dt_ns / p->log_speed);
    return p->log_anchor_ns + dt_ns;
}

/* Make p->log_next the next frame to pace: skip (and count) rejected lines
 * and frames this port does not deliver. 1 ready, 0 end, -EIO. */
static int log_fetch(struct bc_canport *p)
{
    while (!p->log_have_next) {
        bc_can_frame f;
        int rc = bc_candump_reader_next(&p->log, &f);
        if (rc == -EINVAL) {
            p->counters.rx_log_rejected++;
            p->last_error = NULL; /* the reader's "file:line: reason" */
            /* nothing but rejected lines from the start: not a candump log
             * (a binary file, /dev/zero), not an endless stream to skip */
            if (!p->log_started && p->counters.rx_log_rejected >= BC_CANPORT_LOG_PROBE_LINES)
                return -EBADMSG;
            continue;
        }
        if (rc < 0) {
            p->last_error = NULL;
            return rc;
        }
        if (rc == 0)
            return 0;
        if (!p->log_started) {
            p->log_started = 1;
            p->log_t0_us = f.t_us;
            p->log_prev_us = f.t_us;
            p->log_anchor_ns = bc_clock_now_ns(bc__canport_clock(p));
        }
        if (f.t_us < p->log_prev_us)
            p->counters.rx_out_of_order++;
        p->log_prev_us = f.t_us;
        if (p->log_iface[0] && strcmp(f.iface, p->log_iface) != 0) {
            p->counters.rx_filtered++;
            continue;
        }
        if (!(f.can_id & BC_CAN_ERR_FLAG) && !bc__canport_filters_pass(p, f.can_id)) {
            p->counters.rx_filtered++;
            continue;
        }
        p->log_next = f;
        p->log_have_next = 1;
    }
    return 1;
}

int bc__canport_log_read(struct bc_canport *p, int64_t timeout_ns, bc_can_frame *ret_frame,
                         int64_t *ret_rx_ns)
{
    struct bc_clock *clk = bc__canport_clock(p);
    if (p->status == BC_CANPORT_END)
        return -ENODATA;
    int64_t deadline = timeout_ns < 0 ? -1 : bc_clock_now_ns(clk) + timeout_ns;
    for (;;) {
        int rc = log_fetch(p);
        if (rc < 0) {
            p->status = BC_CANPORT_END; /* no frame will come: later reads say so */
            return rc;
        }
        if (rc == 0) {
            p->status = BC_CANPORT_END;
            return -ENODATA;
        }
        int64_t due = log_due_ns(p, p->log_next.t_us);
        if (deadline >= 0 && due > deadline) {
            rc = bc_clock_sleep_until_ns(clk, deadline);
            return rc < 0 ? rc : 0;
        }
        if (due > bc_clock_now_ns(clk)) {
            rc = bc_clock_sleep_until_ns(clk, due);
            if (rc < 0)
                return rc;
        }
        p->log_have_next = 0;
        if (p->log_next.can_id & BC_CAN_ERR_FLAG) {
            bc_canport_apply_error_frame(p, &p->log_next);
            continue;
        }
        p->counters.rx_frames++;
        *ret_frame = p->log_next;
        if (ret_rx_ns)
            *ret_rx_ns = due;
        return 1;
    }
}
