/* The SocketCAN raw-socket port (Linux Documentation/networking/can.rst):
 * PF_CAN / SOCK_RAW / CAN_RAW bound to one interface, kernel filters,
 * error frames, SO_TIMESTAMPNS receive stamps and SO_RXQ_OVFL drop counts
 * through recvmsg control messages, CAN FD with CAN_RAW_FD_FRAMES. */
#define _GNU_SOURCE
#include "platform/canport_internal.h"

#include <errno.h>
#include <net/if.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/uio.h>
#include <time.h>
#include <unistd.h>

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>

#ifndef SO_RXQ_OVFL
#define SO_RXQ_OVFL 40
#endif

_Static_assert(BC_CAN_IFNAME_MAX == IFNAMSIZ, "bc_can_frame.iface must hold an interface name");
_Static_assert(BC_CAN_EFF_FLAG == CAN_EFF_FLAG && BC_CAN_RTR_FLAG == CAN_RTR_FLAG &&
                   BC_CAN_ERR_FLAG == CAN_ERR_FLAG && BC_CAN_INV_FILTER == CAN_INV_FILTER,
               "lib/io/candump.h restates the Linux CAN id flags");

static int set_opt(int fd, int level, int name, const void *val, size_t len)
{
    return setsockopt(fd, level, name, val, (socklen_t)len) == 0 ? 0 : -errno;
}

int bc__canport_socketcan_open(struct bc_canport *p, const char *ifname,
                               const struct bc_canport_opts *opts)
{
    const int on = 1;
    int rc;
    int fd = socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
    if (fd < 0) {
        p->last_error = "socket(PF_CAN, SOCK_RAW, CAN_RAW) failed";
        return -errno;
    }

    int ifindex = 0;
    if (ifname && ifname[0] && strcmp(ifname, "any") != 0) {
        if (strlen(ifname) >= IFNAMSIZ) {
            p->last_error = "interface name longer than 15 characters";
            rc = -EINVAL;
            goto fail;
        }
        ifindex = (int)if_nametoindex(ifname);
        if (ifindex == 0) {
            p->last_error = "no such network interface";
            rc = -ENODEV;
            goto fail;
        }
        memcpy(p->iface, ifname, strlen(ifname) + 1);
    }
    p->ifindex = ifindex;

    if (p->n_filters > 0) {
        struct can_filter kf[BC_CANPORT_FILTERS_MAX];
        for (size_t i = 0; i < p->n_filters; i++) {
            kf[i].can_id = p->filters[i].id;
            kf[i].can_mask = p->filters[i].mask;
        }
        rc = set_opt(fd, SOL_CAN_RAW, CAN_RAW_FILTER, kf, p->n_filters * sizeof kf[0]);
        if (rc < 0) {
            p->last_error = "setsockopt(CAN_RAW_FILTER) failed";
            goto fail;
        }
    }
    can_err_mask_t err_mask = opts->no_err_frames ? 0 : CAN_ERR_MASK;
    rc = set_opt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof err_mask);
    if (rc < 0) {
        p->last_error = "setsockopt(CAN_RAW_ERR_FILTER) failed";
        goto fail;
    }
    if (opts->fd_frames) {
        rc = set_opt(fd, SOL_CAN_RAW, CAN_RAW_FD_FRAMES, &on, sizeof on);
        if (rc < 0) {
            p->last_error = "setsockopt(CAN_RAW_FD_FRAMES) failed: kernel without CAN FD";
            rc = rc == -ENOPROTOOPT ? -EOPNOTSUPP : rc;
            goto fail;
        }
        p->fd_frames = 1;
    }
    rc = set_opt(fd, SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof on);
    if (rc < 0) {
        p->last_error = "setsockopt(SO_TIMESTAMPNS) failed";
        goto fail;
    }
    rc = set_opt(fd, SOL_SOCKET, SO_RXQ_OVFL, &on, sizeof on);
    if (rc < 0) {
        p->last_error = "setsockopt(SO_RXQ_OVFL) failed";
        goto fail;
    }

    struct sockaddr_can addr;
    memset(&addr, 0, sizeof addr);
    addr.can_family = AF_CAN;
    addr.can_ifindex = ifindex;
    if (bind(fd, (struct sockaddr *)&addr, sizeof addr) != 0) {
        rc = -errno;
        p->last_error = "bind(AF_CAN) failed";
        goto fail;
    }
    p->fd = fd;
    return 0;

fail:
    close(fd);
    p->fd = -1;
    return rc;
}

int bc_canport_open_socketcan(struct bc_canport *p, const char *ifname,
                              const struct bc_canport_opts *opts, struct bc_clock *clk)
{
    static const struct bc_canport_opts defaults;
    int rc = bc__canport_init(p, opts, clk);
    if (rc < 0)
        return rc;
    rc = bc__canport_socketcan_open(p, ifname, opts ? opts : &defaults);
    if (rc < 0)
        return rc;
    p->kind = BC__CANPORT_SOCKETCAN;
    p->status = BC_CANPORT_ERROR_ACTIVE;
    return 0;
}

static int64_t ts_ns(const struct timespec *ts)
{
    return (int64_t)ts->tv_sec * BC_NS_PER_S + (int64_t)ts->tv_nsec;
}

int bc__canport_socketcan_recv(struct bc_canport *p, bc_can_frame *f, int64_t *rx_ns)
{
    union {
        struct can_frame cc;
        struct canfd_frame fd;
    } buf;
    union {
        char raw[CMSG_SPACE(sizeof(struct timespec)) + CMSG_SPACE(sizeof(uint32_t)) + 64];
        struct cmsghdr align;
    } ctrl;
    struct sockaddr_can addr;
    struct iovec iov = {.iov_base = &buf, .iov_len = sizeof buf};
    struct msghdr msg;
    memset(&msg, 0, sizeof msg);
    msg.msg_name = &addr;
    msg.msg_namelen = sizeof addr;
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = ctrl.raw;
    msg.msg_controllen = sizeof ctrl.raw;

    ssize_t n = recvmsg(p->fd, &msg, MSG_DONTWAIT);
    if (n < 0) {
        int e = errno;
        if (e == EAGAIN || e == EWOULDBLOCK || e == EINTR)
            return -EAGAIN;
        if (e == ENETDOWN || e == ENODEV || e == ENXIO) {
            p->status = BC_CANPORT_DOWN;
            p->last_error = "CAN interface down or removed";
        }
        return -e;
    }

    int have_ts = 0;
    struct timespec kts = {0, 0};
    for (struct cmsghdr *c = CMSG_FIRSTHDR(&msg); c; c = CMSG_NXTHDR(&msg, c)) {
        if (c->cmsg_level != SOL_SOCKET)
            continue;
        if (c->cmsg_type == SCM_TIMESTAMPNS && c->cmsg_len >= CMSG_LEN(sizeof kts)) {
            memcpy(&kts, CMSG_DATA(c), sizeof kts);
            have_ts = 1;
        } else if (c->cmsg_type == SO_RXQ_OVFL && c->cmsg_len >= CMSG_LEN(sizeof(uint32_t))) {
            uint32_t dropped;
            memcpy(&dropped, CMSG_DATA(c), sizeof dropped);
            p->counters.rx_dropped = dropped; /* the kernel's count for this socket */
        }
    }

    memset(f, 0, sizeof *f);
    if ((msg.msg_flags & MSG_TRUNC) || (n != (ssize_t)CAN_MTU && n != (ssize_t)CANFD_MTU)) {
        p->counters.rx_malformed++;
        p->last_error = "SocketCAN read of unexpected size";
        return 0;
    }
    if (n == (ssize_t)CAN_MTU) {
        if (buf.cc.len > CAN_MAX_DLEN) {
            p->counters.rx_malformed++;
            p->last_error = "SocketCAN classic frame with length above 8";
            return 0;
        }
        f->can_id = buf.cc.can_id;
        f->len = buf.cc.len;
        if (buf.cc.len == CAN_MAX_DLEN && buf.cc.len8_dlc > CAN_MAX_DLEN &&
            buf.cc.len8_dlc <= CAN_MAX_RAW_DLC)
            f->len8_dlc = buf.cc.len8_dlc;
        if (!(f->can_id & CAN_RTR_FLAG))
            memcpy(f->data, buf.cc.data, f->len);
    } else {
        if (!bc_canfd_len_valid(buf.fd.len)) {
            p->counters.rx_malformed++;
            p->last_error = "SocketCAN FD frame with an invalid length";
            return 0;
        }
        f->can_id = buf.fd.can_id;
        f->is_fd = 1;
        f->fd_flags = (uint8_t)(buf.fd.flags & 0x0F);
        f->len = buf.fd.len;
        memcpy(f->data, buf.fd.data, f->len);
    }

    if (p->ifindex != 0) {
        memcpy(f->iface, p->iface, sizeof f->iface);
    } else {
        char name[IF_NAMESIZE];
        if (addr.can_ifindex > 0 && if_indextoname((unsigned)addr.can_ifindex, name))
            memcpy(f->iface, name, sizeof f->iface);
        else
            memcpy(f->iface, "?", 2);
    }
    f->iface[BC_CAN_IFNAME_MAX - 1] = '\0';

    /* The kernel stamps with CLOCK_REALTIME; map it onto the clock's
     * monotonic base through its age now. */
    int64_t now = bc_clock_now_ns(p->clock);
    int64_t wall = bc_clock_wall_ns(p->clock);
    int64_t stamp = have_ts ? ts_ns(&kts) : wall;
    int64_t age = wall - stamp;
    if (age < 0)
        age = 0;
    f->t_us = stamp / BC_NS_PER_US;
    *rx_ns = now - age;
    return 1;
}

int bc__canport_socketcan_send(struct bc_canport *p, const bc_can_frame *f)
{
    union {
        struct can_frame cc;
        struct canfd_frame fd;
    } buf;
    size_t mtu;
    memset(&buf, 0, sizeof buf);
    if (f->is_fd) {
        buf.fd.can_id = f->can_id;
        buf.fd.len = f->len;
        buf.fd.flags = (uint8_t)(f->fd_flags & (CANFD_BRS | CANFD_ESI));
        memcpy(buf.fd.data, f->data, f->len);
        mtu = CANFD_MTU;
    } else {
        buf.cc.can_id = f->can_id;
        buf.cc.len = f->len;
        buf.cc.len8_dlc = f->len8_dlc;
        if (!(f->can_id & CAN_RTR_FLAG))
            memcpy(buf.cc.data, f->data, f->len);
        mtu = CAN_MTU;
    }
    ssize_t n = write(p->fd, &buf, mtu);
    if (n < 0) {
        int e = errno;
        if (e == ENETDOWN || e == ENODEV || e == ENXIO) {
            p->status = BC_CANPORT_DOWN;
            p->last_error = "CAN interface down or removed";
        }
        return -e;
    }
    return (size_t)n == mtu ? 0 : -EIO;
}
