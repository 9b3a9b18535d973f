/* sd_notify without libsystemd (see notify.h). Protocol: systemd's
 * sd_notify(3) and "The NOTIFY_SOCKET protocol" in systemd's docs. */
#define _GNU_SOURCE
#include "platform/notify.h"

#include <errno.h>
#include <stddef.h>
#include <stdlib.h>
#include <stdio.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

int bc_notify_send_to(const char *address, const char *state)
{
    if (!address || address[0] == '\0')
        return 0;
    if (!state || state[0] == '\0')
        return -EINVAL;
    if (address[0] != '/' && address[0] != '@')
        return -EAFNOSUPPORT;

    struct sockaddr_un sa;
    memset(&sa, 0, sizeof sa);
    sa.sun_family = AF_UNIX;
    size_t len = strlen(address);
    if (len > sizeof sa.sun_path - (address[0] == '/' ? 1 : 0))
        return -EINVAL;
    memcpy(sa.sun_path, address, len);
    socklen_t sa_len;
    if (address[0] == '@') {
        /* Abstract namespace: leading NUL, length counts the name exactly
         * (no terminator), as systemd does. */
        sa.sun_path[0] = '\0';
        sa_len = (socklen_t)(offsetof(struct sockaddr_un, sun_path) + len);
    } else {
        sa_len = (socklen_t)(offsetof(struct sockaddr_un, sun_path) + len + 1);
    }

    int fd = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    if (fd < 0)
        return -errno;
    int rc = 1;
    ssize_t n =
        sendto(fd, state, strlen(state), MSG_NOSIGNAL, (const struct sockaddr *)&sa, sa_len);
    if (n < 0)
        rc = -errno;
    else if ((size_t)n != strlen(state))
        rc = -EMSGSIZE;
    close(fd);
    return rc;
}

int bc_notify_send(const char *state)
{
    return bc_notify_send_to(getenv("NOTIFY_SOCKET"), state);
}

int bc_notify_ready(void)
{
    return bc_notify_send("READY=1");
}

int bc_notify_watchdog(void)
{
    return bc_notify_send("WATCHDOG=1");
}

int bc_notify_stopping(void)
{
    return bc_notify_send("STOPPING=1");
}

int bc_notify_status(const char *text)
{
    char buf[sizeof "STATUS=" + BC_NOTIFY_STATUS_MAX];
    if (!text)
        return -EINVAL;
    size_t len = strlen(text);
    if (len > BC_NOTIFY_STATUS_MAX || memchr(text, '\n', len))
        return -EINVAL;
    memcpy(buf, "STATUS=", 7);
    memcpy(buf + 7, text, len + 1);
    return bc_notify_send(buf);
}

int bc_notify_extend_timeout(uint64_t usec, const char *status)
{
    char buf[64 + sizeof "\nSTATUS=" + BC_NOTIFY_STATUS_MAX];
    const size_t len = status ? strlen(status) : 0;
    if (usec == 0 || len > BC_NOTIFY_STATUS_MAX || (status && memchr(status, '\n', len)))
        return -EINVAL;
    int n = snprintf(buf, sizeof buf, "EXTEND_TIMEOUT_USEC=%llu", (unsigned long long)usec);
    if (status)
        snprintf(buf + n, sizeof buf - (size_t)n, "\nSTATUS=%s", status);
    return bc_notify_send(buf);
}

/* A positive decimal integer, digits only (no sign, no blanks), <= max. */
static int parse_positive(const char *s, uint64_t max, uint64_t *ret)
{
    uint64_t v = 0;
    if (!s || *s == '\0')
        return -EINVAL;
    for (; *s; s++) {
        if (*s < '0' || *s > '9')
            return -EINVAL;
        uint64_t d = (uint64_t)(*s - '0');
        if (v > (max - d) / 10)
            return -EINVAL;
        v = v * 10 + d;
    }
    if (v == 0)
        return -EINVAL;
    *ret = v;
    return 0;
}

int bc_notify_watchdog_parse(const char *usec_text, const char *pid_text, long self_pid,
                             uint64_t *ret_usec)
{
    uint64_t usec, pid;
    if (!usec_text || usec_text[0] == '\0')
        return 0;
    if (parse_positive(usec_text, UINT64_MAX - 1, &usec) != 0)
        return -EINVAL;
    if (pid_text && pid_text[0] != '\0') {
        if (parse_positive(pid_text, (uint64_t)INT32_MAX, &pid) != 0)
            return -EINVAL;
        if ((long)pid != self_pid)
            return 0;
    }
    *ret_usec = usec;
    return 1;
}

int bc_notify_watchdog_interval(uint64_t *ret_usec)
{
    return bc_notify_watchdog_parse(getenv("WATCHDOG_USEC"), getenv("WATCHDOG_PID"), (long)getpid(),
                                    ret_usec);
}
