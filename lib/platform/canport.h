/* The CAN port interface of lib/platform: where CAN frames enter and leave
 * the process. Code above lib/platform reads frames through a
 * `struct bc_canport` and never opens a CAN socket itself, so the daemon's
 * input path is the same for a live bus, a replayed candump log and a test.
 *
 * Three implementations behind one tagged struct:
 *  - SocketCAN raw socket (PF_CAN, SOCK_RAW, CAN_RAW) bound to one
 *    interface (or all), with kernel id/mask filters, error frames, kernel
 *    receive timestamps (SO_TIMESTAMPNS) and optional CAN FD;
 *  - candump log (docs/formats.md section 2) read through lib/io/candump.h and
 *    delivered frame by frame at its timestamp relative to the first,
 *    paced by a struct bc_clock (simulated clock: as fast as possible; real
 *    clock: real time, or `speed` times faster);
 *  - an in-process pair (socketpair) for tests.
 *
 * Frames are lib/io/candump.h's bc_can_frame (one frame type in the
 * project). Error frames (can_id & BC_CAN_ERR_FLAG) are never returned by
 * bc_canport_read: every port decodes them into the status and counters
 * below (Linux <linux/can/error.h> classes), so that bus-off in a replayed
 * log looks exactly like bus-off on the bus. Nothing is dropped silently:
 * every frame read is returned, decoded into the counters, or counted as
 * filtered or rejected.
 *
 * No allocation after open (the log port's fopen buffer is allocated by
 * open), no global state, no printing. */
#ifndef BC_PLATFORM_CANPORT_H
#define BC_PLATFORM_CANPORT_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "io/candump.h"
#include "platform/clock.h"

/* A receive filter, as Linux's struct can_filter: a frame passes when
 * (frame.can_id & mask) == (id & mask); with BC_CAN_INV_FILTER set in id
 * the test is inverted. Include BC_CAN_EFF_FLAG / BC_CAN_RTR_FLAG in mask to
 * tell 11- from 29-bit ids and data from remote frames. A port with no
 * filters passes every frame. Error frames are never filtered. */
#define BC_CAN_INV_FILTER 0x20000000u
#define BC_CANPORT_FILTERS_MAX 32
/* a log whose first this many lines are all rejected is not a candump log */
#define BC_CANPORT_LOG_PROBE_LINES 32
struct bc_can_filter {
    uint32_t id;
    uint32_t mask;
};

/* The state of the bus as the port sees it (ISO 11898-1 fault
 * confinement, as reported by Linux error frames), or of the port. */
enum bc_canport_status {
    BC_CANPORT_ERROR_ACTIVE = 0, /* normal */
    BC_CANPORT_ERROR_WARNING,    /* a TX or RX error counter reached 96 */
    BC_CANPORT_ERROR_PASSIVE,    /* a counter reached 128 */
    BC_CANPORT_BUS_OFF,          /* TX counter reached 256: controller off the bus */
    BC_CANPORT_DOWN,             /* SocketCAN: interface down or gone (ENETDOWN, ENODEV) */
    BC_CANPORT_END,              /* log: all frames delivered; pair: the other end closed */
    BC_CANPORT_CLOSED,           /* never opened, or closed */
};

/* "error-active", "error-warning", "error-passive", "bus-off", "down",
 * "end", "closed". */
const char *bc_canport_status_name(enum bc_canport_status s);

/* Counters since open; monotonic except the two error-counter snapshots. */
struct bc_canport_counters {
    uint64_t rx_frames;    /* data and remote frames returned by bc_canport_read */
    uint64_t rx_filtered;  /* log / pair: frames refused by the filters (SocketCAN: the kernel) */
    uint64_t rx_dropped;   /* SocketCAN: frames lost in the kernel queue (SO_RXQ_OVFL) */
    uint64_t rx_malformed; /* SocketCAN / pair: a read of unexpected size or a bad frame */
    uint64_t rx_log_rejected; /* log: lines that are not a frame (lib/io/candump.h) */
    uint64_t rx_out_of_order; /* log: timestamp earlier than the previous frame's */
    uint64_t tx_frames;       /* frames accepted by bc_canport_write */
    uint64_t tx_failed;       /* writes refused (queue full, bus-off, down) */
    uint64_t err_frames;      /* error frames decoded, any class */
    uint64_t err_tx_timeout;  /* CAN_ERR_TX_TIMEOUT */
    uint64_t err_lost_arb;    /* CAN_ERR_LOSTARB */
    uint64_t err_controller;  /* CAN_ERR_CRTL (any controller problem) */
    uint64_t err_rx_overflow; /* CAN_ERR_CRTL_RX_OVERFLOW */
    uint64_t err_tx_overflow; /* CAN_ERR_CRTL_TX_OVERFLOW */
    uint64_t err_protocol;    /* CAN_ERR_PROT */
    uint64_t err_transceiver; /* CAN_ERR_TRX */
    uint64_t err_no_ack;      /* CAN_ERR_ACK */
    uint64_t err_bus_off;     /* CAN_ERR_BUSOFF */
    uint64_t err_bus_error;   /* CAN_ERR_BUSERROR */
    uint64_t err_restarted;   /* CAN_ERR_RESTARTED */
    uint8_t tx_error_count;   /* last TX/RX error counter reported (CAN_ERR_CNT) */
    uint8_t rx_error_count;
};

/* Options of bc_canport_open_*; a zeroed struct (or NULL) gives the
 * defaults noted. Every open also takes the clock the port reads time from
 * (kept by pointer; NULL: a monotonic clock of the port's own). */
struct bc_canport_opts {
    const struct bc_can_filter *filters; /* copied at open; NULL: pass all */
    size_t n_filters;                    /* 0..BC_CANPORT_FILTERS_MAX */
    int fd_frames;     /* SocketCAN: enable CAN FD (CAN_RAW_FD_FRAMES); 0: classic only */
    int no_err_frames; /* SocketCAN: 0 (default) subscribes to every error class */
    double speed;      /* log: replay speed factor > 0, 0 means 1 (real time) */
    const char *iface; /* log: deliver only this interface's frames (others are
                        * counted as filtered); NULL or "": all */
};

enum bc__canport_kind {
    BC__CANPORT_NONE = 0,
    BC__CANPORT_SOCKETCAN,
    BC__CANPORT_LOG,
    BC__CANPORT_PAIR
};

/* One port. Caller-owned storage (about 1.5 KiB, most of it the log
 * reader's line buffer); fields are private (read them through the
 * functions below). */
struct bc_canport {
    enum bc__canport_kind kind;
    enum bc_canport_status status;
    struct bc_canport_counters counters;
    struct bc_clock *clock;        /* the caller's, or NULL: own_clock */
    struct bc_clock own_clock;     /* monotonic, when open is given no clock */
    int fd;                        /* socket, or -1 */
    int fd_frames;                 /* CAN FD frames may be written */
    int ifindex;                   /* SocketCAN: bound interface, 0 = all */
    char iface[BC_CAN_IFNAME_MAX]; /* SocketCAN / pair: the name frames carry */
    size_t n_filters;
    struct bc_can_filter filters[BC_CANPORT_FILTERS_MAX];
    const char *last_error; /* static text; NULL: the log reader's err */
    /* log port */
    FILE *log_fp; /* opened by bc_canport_open_log, or NULL */
    char log_name[128];
    char log_iface[BC_CAN_IFNAME_MAX];
    double log_speed;
    int log_have_next;
    int log_started;
    int64_t log_t0_us;     /* timestamp of the first frame */
    int64_t log_prev_us;   /* timestamp of the previous frame */
    int64_t log_anchor_ns; /* clock time the first frame is delivered at */
    bc_can_frame log_next;
    bc_candump_reader log;
};

/* SocketCAN raw socket on interface `ifname` ("any" or "" for all
 * interfaces), non-blocking, with the options' filters (CAN_RAW_FILTER),
 * error frames of every class (CAN_RAW_ERR_FILTER) unless no_err_frames,
 * CAN_RAW_FD_FRAMES if fd_frames, SO_TIMESTAMPNS and SO_RXQ_OVFL. clk
 * gives the rx times of bc_canport_read (the real clock belongs here).
 * Returns 0, or -EAFNOSUPPORT (the kernel has no CAN), -ENODEV (no such
 * interface), -EINVAL (name too long, too many filters), -EOPNOTSUPP (CAN
 * FD asked, kernel without it), or the negative errno of socket/bind. */
int bc_canport_open_socketcan(struct bc_canport *p, const char *ifname,
                              const struct bc_canport_opts *opts, struct bc_clock *clk);

/* Replay the candump log at `path` (opened here, closed by
 * bc_canport_close). The first frame is delivered at the clock time of the
 * first bc_canport_read; frame k at that time + (t_k - t_0) / speed. A
 * frame earlier than its predecessor is delivered at once and counted
 * (rx_out_of_order). Returns 0, -EINVAL (bad options), or the negative
 * errno of fopen. */
int bc_canport_open_log(struct bc_canport *p, const char *path, const struct bc_canport_opts *opts,
                        struct bc_clock *clk);

/* The same over len bytes of memory (kept by pointer; must outlive the
 * port); name is used in messages. */
int bc_canport_open_log_mem(struct bc_canport *p, const char *data, size_t len, const char *name,
                            const struct bc_canport_opts *opts, struct bc_clock *clk);

/* Two connected ports in one process: a frame written on one is read on
 * the other, stamped by the writer (t_us = its clock's wall time, rx time =
 * its clock's now, at the write). Both ends accept CAN FD. iface (1..15
 * chars; NULL: "pair0") is the interface name the frames carry.
 * Returns 0, -EINVAL, or the negative errno of socketpair. */
int bc_canport_open_pair(struct bc_canport *a, struct bc_canport *b, const char *iface,
                         struct bc_clock *clk);

/* Read the next data or remote frame, waiting at most timeout_ns (0: do not
 * wait; < 0: wait without limit). SocketCAN and pair ports wait in ppoll;
 * the log port sleeps on its clock (so on the simulated clock a timeout
 * advances simulated time to the deadline). Error frames met on the way are
 * decoded into status/counters and the wait goes on.
 * Returns 1 and fills *ret_frame (t_us: kernel receive time, log time, or
 * the pair writer's wall time, microseconds since the epoch; iface set) and,
 * if ret_rx_ns is not NULL, *ret_rx_ns = the frame's receive time in the
 * clock's "now" base (kernel time mapped onto it / the pacing deadline / the
 * writer's now); 0 when no frame came within the timeout; -ENODATA when no
 * frame will ever come (end of log, other end of the pair closed; status
 * END); -EIO on a log read error (status END); -ENETDOWN / -ENODEV when the interface
 * went away (status DOWN); -EBADMSG when the log's first
 * BC_CANPORT_LOG_PROBE_LINES lines are all rejected (not a candump log;
 * status END, the last error names the line); other negative errno of
 * recvmsg/ppoll. On every
 * non-1 return *ret_frame is untouched. */
int bc_canport_read(struct bc_canport *p, int64_t timeout_ns, bc_can_frame *ret_frame,
                    int64_t *ret_rx_ns);

/* Send one frame (its t_us, iface and dir are ignored). Returns 0; -EINVAL
 * for a frame that is not valid CAN (id out of range, classic len > 8, FD
 * length not a CAN FD length, error frame); -EOPNOTSUPP for a log port or
 * an FD frame on a SocketCAN port opened without fd_frames; -EAGAIN /
 * -ENOBUFS when the transmit queue is full (counted in tx_failed); other
 * negative errno of the socket. Never blocks. */
int bc_canport_write(struct bc_canport *p, const bc_can_frame *frame);

/* Close the socket / log file; status CLOSED; counters stay readable.
 * Safe on a closed or zeroed port. */
void bc_canport_close(struct bc_canport *p);

enum bc_canport_status bc_canport_status(const struct bc_canport *p);
const struct bc_canport_counters *bc_canport_counters(const struct bc_canport *p);

/* The last problem met, as text ("" if none): for the log port the
 * reader's "file:line: reason" of the last rejected line. Valid until the
 * next call on the port. */
const char *bc_canport_last_error(const struct bc_canport *p);

/* The pollable descriptor of a socket port (-1 for a log port). */
int bc_canport_fd(const struct bc_canport *p);

/* Decode one error frame (can_id & BC_CAN_ERR_FLAG, Linux error-frame
 * layout of <linux/can/error.h>) into p's status and counters. Used by
 * every port; exposed for the daemon's tests. -EINVAL if f is not an error
 * frame. */
int bc_canport_apply_error_frame(struct bc_canport *p, const bc_can_frame *f);

#endif
