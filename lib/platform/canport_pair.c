/* The in-process pair (canport.h, bc_canport_open_pair): two connected
 * ports over a socketpair, for tests and feeds inside one process. */
#define _GNU_SOURCE
#include "platform/canport_internal.h"

#include <errno.h>
#include <string.h>
#include <sys/socket.h>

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
    int rc = bc__canport_init(a, NULL, clk);
    if (rc == 0)
        rc = bc__canport_init(b, NULL, clk);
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

int bc__canport_pair_recv(struct bc_canport *p, bc_can_frame *f, int64_t *rx_ns)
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

int bc__canport_pair_send(struct bc_canport *p, const bc_can_frame *f)
{
    struct bc_clock *clk = bc__canport_clock(p);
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
