/* The CAN port interface (canport.h): option handling, error-frame
 * decoding shared by every port, the read loop of the socket ports, the
 * dispatch to each kind and the accessors. The ports are in their own
 * files: canport_socketcan.c (SocketCAN), canport_log.c (candump-log
 * replay), canport_pair.c (the in-process socketpair). */
#define _GNU_SOURCE
#include "platform/canport_internal.h"

#include <errno.h>
#include <poll.h>
#include <string.h>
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

struct bc_clock *bc__canport_clock(struct bc_canport *p)
{
    return p->clock ? p->clock : &p->own_clock;
}

static int64_t mono_now_ns(void)
{
    struct timespec ts;
    (void)clock_gettime(CLOCK_MONOTONIC, &ts);
    return (int64_t)ts.tv_sec * BC_NS_PER_S + (int64_t)ts.tv_nsec;
}

int bc__canport_init(struct bc_canport *p, const struct bc_canport_opts *opts, struct bc_clock *clk)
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

int bc__canport_filters_pass(const struct bc_canport *p, uint32_t can_id)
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

/* ---- reading -------------------------------------------------------------- */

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
        int rc = p->kind == BC__CANPORT_PAIR ? bc__canport_pair_recv(p, &f, &rx)
                                             : bc__canport_socketcan_recv(p, &f, &rx);
        if (rc == 1) {
            if (f.can_id & BC_CAN_ERR_FLAG) {
                bc_canport_apply_error_frame(p, &f);
                continue;
            }
            if (!bc__canport_filters_pass(p, f.can_id)) {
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

int bc_canport_read(struct bc_canport *p, int64_t timeout_ns, bc_can_frame *ret_frame,
                    int64_t *ret_rx_ns)
{
    switch (p->kind) {
    case BC__CANPORT_SOCKETCAN:
    case BC__CANPORT_PAIR:
        return socket_read(p, timeout_ns, ret_frame, ret_rx_ns);
    case BC__CANPORT_LOG:
        return bc__canport_log_read(p, timeout_ns, ret_frame, ret_rx_ns);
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
        rc = bc__canport_pair_send(p, frame);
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
