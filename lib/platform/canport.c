/* The CAN port interface (canport.h): option handling, error-frame
 * decoding shared by every port, the read loop, the candump-log replay
 * port and the in-process pair. The SocketCAN specifics are in
 * canport_socketcan.c. */
#define _GNU_SOURCE
#include "platform/canport_internal.h"

#include <errno.h>
#include <poll.h>
#include <string.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <linux/can/error.h>

#ifndef CAN_ERR_CNT
#define CAN_ERR_CNT 0x00000200U /* Linux >= 6.2: TX/RX error counters in data[6]/[7] */
#endif

const char *bc_canport_status_name(enum bc_canport_status s)
{
    switch (s) {
    case BC_CANPORT_ERROR_ACTIVE:
        return "error-active";
    case BC_CANPORT_ERROR_WARNING:
        return "error-warning";
    case BC_CANPORT_ERROR_PASSIVE:
        return "error-passive";
    case BC_CANPORT_BUS_OFF:
        return "bus-off";
    case BC_CANPORT_DOWN:
        return "down";
    case BC_CANPORT_END:
        return "end";
    case BC_CANPORT_CLOSED:
        return "closed";
    }
    return "unknown";
}

static struct bc_clock *port_clock(struct bc_canport *p)
{
    return p->clock ? p->clock : &p->own_clock;
}

static int64_t mono_now_ns(void)
{
    struct timespec ts;
    (void)clock_gettime(CLOCK_MONOTONIC, &ts);
    return (int64_t)ts.tv_sec * BC_NS_PER_S + (int64_t)ts.tv_nsec;
}

/* Reset p and take the options common to every port. */
static int port_init(struct bc_canport *p, const struct bc_canport_opts *opts, struct bc_clock *clk)
{
    memset(p, 0, sizeof *p);
    p->kind = BC__CANPORT_NONE;
    p->status = BC_CANPORT_CLOSED;
    p->fd = -1;
    p->last_error = "";
    bc_clock_init_monotonic(&p->own_clock);
    p->clock = clk;
    if (!opts)
        return 0;
    if (opts->n_filters > BC_CANPORT_FILTERS_MAX || (opts->n_filters > 0 && !opts->filters)) {
        p->last_error = "more CAN filters than BC_CANPORT_FILTERS_MAX";
        return -EINVAL;
    }
    if (opts->n_filters > 0)
        memcpy(p->filters, opts->filters, opts->n_filters * sizeof p->filters[0]);
    p->n_filters = opts->n_filters;
    return 0;
}

static int filters_pass(const struct bc_canport *p, uint32_t can_id)
{
    if (p->n_filters == 0)
        return 1;
    for (size_t i = 0; i < p->n_filters; i++) {
        const struct bc_can_filter *flt = &p->filters[i];
        int match = (can_id & flt->mask) == (flt->id & ~BC_CAN_INV_FILTER & flt->mask);
        if (flt->id & BC_CAN_INV_FILTER)
            match = !match;
        if (match)
            return 1;
    }
    return 0;
}

/* Linux error frames (<linux/can/error.h>): the class is in the id, the
 * details in data[0..7]. The kernel reports fault-confinement state
 * changes both ways (can_change_state()), so a CRTL frame sets the state it
 * names; bus-off holds until the controller is restarted. */
int bc_canport_apply_error_frame(struct bc_canport *p, const bc_can_frame *f)
{
    if (!(f->can_id & BC_CAN_ERR_FLAG))
        return -EINVAL;
    uint32_t cls = f->can_id & BC_CAN_ERR_MASK;
    const uint8_t *d = f->data;
    struct bc_canport_counters *c = &p->counters;
    c->err_frames++;
    if (cls & CAN_ERR_TX_TIMEOUT)
        c->err_tx_timeout++;
    if (cls & CAN_ERR_LOSTARB)
        c->err_lost_arb++;
    if (cls & CAN_ERR_CRTL) {
        c->err_controller++;
        if (d[1] & CAN_ERR_CRTL_RX_OVERFLOW)
            c->err_rx_overflow++;
        if (d[1] & CAN_ERR_CRTL_TX_OVERFLOW)
            c->err_tx_overflow++;
        if (p->status != BC_CANPORT_BUS_OFF) {
            if (d[1] & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE))
                p->status = BC_CANPORT_ERROR_PASSIVE;
            else if (d[1] & (CAN_ERR_CRTL_RX_WARNING | CAN_ERR_CRTL_TX_WARNING))
                p->status = BC_CANPORT_ERROR_WARNING;
            else if (d[1] & CAN_ERR_CRTL_ACTIVE)
                p->status = BC_CANPORT_ERROR_ACTIVE;
        }
    }
    if (cls & CAN_ERR_PROT)
        c->err_protocol++;
    if (cls & CAN_ERR_TRX)
        c->err_transceiver++;
    if (cls & CAN_ERR_ACK)
        c->err_no_ack++;
    if (cls & CAN_ERR_BUSERROR)
        c->err_bus_error++;
    if (cls & CAN_ERR_BUSOFF) {
        c->err_bus_off++;
        p->status = BC_CANPORT_BUS_OFF;
    }
    if (cls & CAN_ERR_RESTARTED) {
        c->err_restarted++;
        if (!(cls & CAN_ERR_BUSOFF))
            p->status = BC_CANPORT_ERROR_ACTIVE;
    }
    if (cls & CAN_ERR_CNT) {
        c->tx_error_count = d[6];
        c->rx_error_count = d[7];
    }
    return 0;
}

/* ---- opening ------------------------------------------------------------ */

int bc_canport_open_socketcan(struct bc_canport *p, const char *ifname,
                              const struct bc_canport_opts *opts, struct bc_clock *clk)
{
    static const struct bc_canport_opts defaults;
    int rc = port_init(p, opts, clk);
    if (rc < 0)
        return rc;
    rc = bc__canport_socketcan_open(p, ifname, opts ? opts : &defaults);
    if (rc < 0)
        return rc;
    p->kind = BC__CANPORT_SOCKETCAN;
    p->status = BC_CANPORT_ERROR_ACTIVE;
    return 0;
}

static int log_init(struct bc_canport *p, const struct bc_canport_opts *opts, const char *name,
                    struct bc_clock *clk)
{
    int rc = port_init(p, opts, clk);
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

/* What travels through the pair's socket: the frame and the writer's
 * stamps. Same process, so the same ABI on both ends. */
struct pair_msg {
    int64_t now_ns;
    int64_t wall_ns;
    bc_can_frame frame;
};

int bc_canport_open_pair(struct bc_canport *a, struct bc_canport *b, const char *iface,
                         struct bc_clock *clk)
{
    const char *name = iface ? iface : "pair0";
    size_t n = strlen(name);
    int rc = port_init(a, NULL, clk);
    if (rc == 0)
        rc = port_init(b, NULL, clk);
    if (rc < 0)
        return rc;
    if (n == 0 || n >= BC_CAN_IFNAME_MAX)
        return -EINVAL;
    int sv[2];
    /* SEQPACKET keeps one frame per message and reports the other end's
     * close as end of file. */
    if (socketpair(AF_UNIX, SOCK_SEQPACKET | SOCK_NONBLOCK | SOCK_CLOEXEC, 0, sv) != 0)
        return -errno;
    struct bc_canport *ends[2] = {a, b};
    for (int i = 0; i < 2; i++) {
        ends[i]->kind = BC__CANPORT_PAIR;
        ends[i]->status = BC_CANPORT_ERROR_ACTIVE;
        ends[i]->fd = sv[i];
        ends[i]->fd_frames = 1;
        memcpy(ends[i]->iface, name, n + 1);
    }
    return 0;
}

/* ---- reading -------------------------------------------------------------- */

static int pair_recv(struct bc_canport *p, bc_can_frame *f, int64_t *rx_ns)
{
    union {
        struct pair_msg msg;
        char raw[sizeof(struct pair_msg) + 1];
    } buf;
    ssize_t n = recv(p->fd, buf.raw, sizeof buf.raw, MSG_DONTWAIT);
    if (n < 0) {
        int e = errno;
        return (e == EAGAIN || e == EWOULDBLOCK || e == EINTR) ? -EAGAIN : -e;
    }
    if (n == 0) {
        p->status = BC_CANPORT_END;
        p->last_error = "the other end of the pair is closed";
        return -ENODATA;
    }
    if ((size_t)n != sizeof buf.msg) {
        p->counters.rx_malformed++;
        p->last_error = "pair message of unexpected size";
        return 0;
    }
    *f = buf.msg.frame;
    f->t_us = buf.msg.wall_ns / BC_NS_PER_US;
    memcpy(f->iface, p->iface, sizeof f->iface);
    f->dir = 0;
    *rx_ns = buf.msg.now_ns;
    return 1;
}

/* Wait until fd is readable or the monotonic deadline passes (< 0: no
 * deadline). 0 on readiness, timeout or signal (the caller re-checks),
 * negative errno otherwise. */
static int wait_readable(int fd, int64_t deadline_ns)
{
    struct pollfd pfd = {.fd = fd, .events = POLLIN};
    struct timespec ts, *tsp = NULL;
    if (deadline_ns >= 0) {
        int64_t left = deadline_ns - mono_now_ns();
        if (left < 0)
            left = 0;
        ts.tv_sec = (time_t)(left / BC_NS_PER_S);
        ts.tv_nsec = (long)(left % BC_NS_PER_S);
        tsp = &ts;
    }
    int rc = ppoll(&pfd, 1, tsp, NULL);
    if (rc < 0 && errno != EINTR)
        return -errno;
    return 0;
}

static int socket_read(struct bc_canport *p, int64_t timeout_ns, bc_can_frame *ret_frame,
                       int64_t *ret_rx_ns)
{
    int64_t deadline = timeout_ns < 0 ? -1 : mono_now_ns() + timeout_ns;
    for (;;) {
        bc_can_frame f;
        int64_t rx = 0;
        int rc = p->kind == BC__CANPORT_PAIR ? pair_recv(p, &f, &rx)
                                             : bc__canport_socketcan_recv(p, &f, &rx);
        if (rc == 1) {
            if (f.can_id & BC_CAN_ERR_FLAG) {
                bc_canport_apply_error_frame(p, &f);
                continue;
            }
            if (!filters_pass(p, f.can_id)) {
                p->counters.rx_filtered++;
                continue;
            }
            p->counters.rx_frames++;
            *ret_frame = f;
            if (ret_rx_ns)
                *ret_rx_ns = rx;
            return 1;
        }
        if (rc == 0)
            continue; /* consumed something that is not a frame (counted) */
        if (rc != -EAGAIN)
            return rc;
        if (deadline >= 0 && mono_now_ns() >= deadline)
            return 0;
        rc = wait_readable(p->fd, deadline);
        if (rc < 0)
            return rc;
    }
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
            p->log_anchor_ns = bc_clock_now_ns(port_clock(p));
        }
        if (f.t_us < p->log_prev_us)
            p->counters.rx_out_of_order++;
        p->log_prev_us = f.t_us;
        if (p->log_iface[0] && strcmp(f.iface, p->log_iface) != 0) {
            p->counters.rx_filtered++;
            continue;
        }
        if (!(f.can_id & BC_CAN_ERR_FLAG) && !filters_pass(p, f.can_id)) {
            p->counters.rx_filtered++;
            continue;
        }
        p->log_next = f;
        p->log_have_next = 1;
    }
    return 1;
}

static int log_read(struct bc_canport *p, int64_t timeout_ns, bc_can_frame *ret_frame,
                    int64_t *ret_rx_ns)
{
    struct bc_clock *clk = port_clock(p);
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

int bc_canport_read(struct bc_canport *p, int64_t timeout_ns, bc_can_frame *ret_frame,
                    int64_t *ret_rx_ns)
{
    switch (p->kind) {
    case BC__CANPORT_SOCKETCAN:
    case BC__CANPORT_PAIR:
        return socket_read(p, timeout_ns, ret_frame, ret_rx_ns);
    case BC__CANPORT_LOG:
        return log_read(p, timeout_ns, ret_frame, ret_rx_ns);
    case BC__CANPORT_NONE:
        break;
    }
    return -EBADF;
}

/* ---- writing -------------------------------------------------------------- */

/* A frame a CAN controller can send (ISO 11898-1, ISO 11898-1:2015 FD). */
static int frame_sendable(const bc_can_frame *f)
{
    uint32_t id = f->can_id;
    if (id & BC_CAN_ERR_FLAG)
        return 0;
    if (id & BC_CAN_EFF_FLAG) {
        if ((id & ~(BC_CAN_EFF_FLAG | BC_CAN_RTR_FLAG)) > BC_CAN_EFF_MASK)
            return 0;
    } else if ((id & ~BC_CAN_RTR_FLAG) > BC_CAN_SFF_MASK) {
        return 0;
    }
    if (f->is_fd)
        return f->is_fd == 1 && !(id & BC_CAN_RTR_FLAG) && f->len <= BC_CANFD_MAX_DLEN &&
               bc_canfd_len_valid(f->len) && f->len8_dlc == 0 && f->fd_flags <= 0xF;
    if (f->len > BC_CAN_MAX_DLEN || f->fd_flags != 0)
        return 0;
    return f->len8_dlc == 0 || (f->len == 8 && f->len8_dlc >= 9 && f->len8_dlc <= 15);
}

static int pair_send(struct bc_canport *p, const bc_can_frame *f)
{
    struct bc_clock *clk = port_clock(p);
    struct pair_msg msg;
    memset(&msg, 0, sizeof msg);
    msg.now_ns = bc_clock_now_ns(clk);
    msg.wall_ns = bc_clock_wall_ns(clk);
    msg.frame = *f;
    ssize_t n = send(p->fd, &msg, sizeof msg, MSG_DONTWAIT | MSG_NOSIGNAL);
    if (n < 0)
        return -errno;
    return (size_t)n == sizeof msg ? 0 : -EIO;
}

int bc_canport_write(struct bc_canport *p, const bc_can_frame *frame)
{
    int rc;
    switch (p->kind) {
    case BC__CANPORT_LOG:
        return -EOPNOTSUPP;
    case BC__CANPORT_NONE:
        return -EBADF;
    case BC__CANPORT_PAIR:
        /* The pair also carries error frames, so tests can inject bus
         * faults; they decode on the reading end as on a bus. */
        if ((frame->can_id & BC_CAN_ERR_FLAG) ? (frame->is_fd || frame->len > BC_CAN_MAX_DLEN)
                                              : !frame_sendable(frame))
            return -EINVAL;
        rc = pair_send(p, frame);
        break;
    case BC__CANPORT_SOCKETCAN:
        if (!frame_sendable(frame))
            return -EINVAL;
        if (frame->is_fd && !p->fd_frames)
            return -EOPNOTSUPP;
        rc = bc__canport_socketcan_send(p, frame);
        break;
    default:
        return -EBADF;
    }
    if (rc < 0) {
        p->counters.tx_failed++;
        return rc;
    }
    p->counters.tx_frames++;
    return 0;
}

void bc_canport_close(struct bc_canport *p)
{
    if (p->kind != BC__CANPORT_NONE && p->fd >= 0)
        close(p->fd);
    p->fd = -1;
    if (p->log_fp)
        fclose(p->log_fp);
    p->log_fp = NULL;
    p->kind = BC__CANPORT_NONE;
    p->status = BC_CANPORT_CLOSED;
}

enum bc_canport_status bc_canport_status(const struct bc_canport *p)
{
    return p->status;
}

const struct bc_canport_counters *bc_canport_counters(const struct bc_canport *p)
{
    return &p->counters;
}

const char *bc_canport_last_error(const struct bc_canport *p)
{
    if (!p->last_error)
        return p->kind == BC__CANPORT_LOG ? p->log.err : "";
    return p->last_error;
}

int bc_canport_fd(const struct bc_canport *p)
{
    return p->kind == BC__CANPORT_LOG ? -1 : p->fd;
}
