/* Shared between canport.c (the interface: options, error frames, the read
 * loop of the socket ports, dispatch) and the ports: canport_socketcan.c
 * (Linux SocketCAN), canport_log.c (candump-log replay), canport_pair.c
 * (in-process socketpair). Not a public header. */
#ifndef BC_PLATFORM_CANPORT_INTERNAL_H
#define BC_PLATFORM_CANPORT_INTERNAL_H

#include "platform/canport.h"

/* Reset p and take the options common to every port. 0 or -EINVAL (with
 * p->last_error). */
int bc__canport_init(struct bc_canport *p, const struct bc_canport_opts *opts,
                     struct bc_clock *clk);

/* The clock the port reads time from (its own monotonic one if none given). */
struct bc_clock *bc__canport_clock(struct bc_canport *p);

/* 1 if can_id passes the port's filters (every id without filters). */
int bc__canport_filters_pass(const struct bc_canport *p, uint32_t can_id);

/* The log port's bc_canport_read. */
int bc__canport_log_read(struct bc_canport *p, int64_t timeout_ns, bc_can_frame *ret_frame,
                         int64_t *ret_rx_ns);

/* The pair's receive and send, as bc__canport_socketcan_recv / _send. */
int bc__canport_pair_recv(struct bc_canport *p, bc_can_frame *f, int64_t *rx_ns);
int bc__canport_pair_send(struct bc_canport *p, const bc_can_frame *f);

/* Open p->fd as a SocketCAN raw socket (p is already reset, options
 * checked). 0 or negative errno; p->fd is -1 on failure. */
int bc__canport_socketcan_open(struct bc_canport *p, const char *ifname,
                               const struct bc_canport_opts *opts);

/* One non-blocking receive: 1 with *f and *rx_ns filled; 0 when what was
 * read is not a frame (counted in rx_malformed: call again); -EAGAIN when
 * nothing is pending; other negative errno. */
int bc__canport_socketcan_recv(struct bc_canport *p, bc_can_frame *f, int64_t *rx_ns);

/* One non-blocking send of a frame already validated. 0 or negative errno. */
int bc__canport_socketcan_send(struct bc_canport *p, const bc_can_frame *f);

#endif
