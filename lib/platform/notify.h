/* The systemd notification protocol (sd_notify(3), "NOTIFY_SOCKET"),
 * implemented directly so the daemon needs no libsystemd: one datagram of
 * newline-separated KEY=VALUE assignments to the AF_UNIX socket named by
 * $NOTIFY_SOCKET (a path, or "@name" for the abstract namespace).
 *
 * Return convention, as sd_notify: > 0 sent, 0 nothing to do
 * ($NOTIFY_SOCKET unset or empty: not run by systemd), < 0 negative errno.
 * Nothing here prints or keeps state; the environment is only read. */
#ifndef BC_PLATFORM_NOTIFY_H
#define BC_PLATFORM_NOTIFY_H

#include <stdint.h>

/* Largest STATUS= text accepted by bc_notify_status (bytes, without NUL). */
#define BC_NOTIFY_STATUS_MAX 1024

/* Send `state` (e.g. "READY=1\nSTATUS=running") to the socket `address`
 * ("/path" or "@abstract"). address NULL or "" is a no-op returning 0.
 * Returns 1 when sent; -EINVAL for an empty state or an address that is too
 * long for sockaddr_un; -EAFNOSUPPORT for an address that is neither a path
 * nor "@..." (e.g. systemd's "vsock:"); or the negative errno of
 * socket/sendto (-ECONNREFUSED, -ENOENT when nobody listens). */
int bc_notify_send_to(const char *address, const char *state);

/* bc_notify_send_to(getenv("NOTIFY_SOCKET"), state). */
int bc_notify_send(const char *state);

/* The four messages the daemon sends: start-up complete, a one-line status
 * text (-EINVAL if it contains a newline or exceeds BC_NOTIFY_STATUS_MAX),
 * watchdog keep-alive, and shutdown begun. Same returns as bc_notify_send. */
int bc_notify_ready(void);
int bc_notify_status(const char *text);
int bc_notify_watchdog(void);
int bc_notify_stopping(void);
/* "EXTEND_TIMEOUT_USEC=usec" (systemd >= 236: the start-up, or stop,
 * timeout is extended to usec from now), with "STATUS=status" when status
 * is not NULL: a long preparation step. -EINVAL for usec 0 or a status as
 * bc_notify_status refuses. */
int bc_notify_extend_timeout(uint64_t usec, const char *status);

/* Parse the watchdog request (sd_watchdog_enabled(3)): usec_text is
 * $WATCHDOG_USEC, pid_text $WATCHDOG_PID (may be NULL), self_pid the
 * caller's pid. Returns 1 and *ret_usec = the interval when the watchdog is
 * enabled for self_pid; 0 (ret_usec untouched) when usec_text is NULL/empty
 * or WATCHDOG_PID names another process; -EINVAL when either value is not
 * a positive decimal integer (or the interval overflows). The daemon sends
 * WATCHDOG=1 at half the interval. */
int bc_notify_watchdog_parse(const char *usec_text, const char *pid_text, long self_pid,
                             uint64_t *ret_usec);

/* bc_notify_watchdog_parse on $WATCHDOG_USEC, $WATCHDOG_PID, getpid(). */
int bc_notify_watchdog_interval(uint64_t *ret_usec);

#endif
