/* lib/platform/notify: the sd_notify datagrams arrive, byte for byte, at a
 * socket this test binds itself (path and abstract namespace); the no-op
 * without NOTIFY_SOCKET; WATCHDOG_USEC / WATCHDOG_PID parsing. */
#define _GNU_SOURCE
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>
#include "bc_assert.h"

#include <errno.h>
#include <poll.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include "platform/notify.h"

struct listener {
    int fd;
    char dir[64];
    char address[128]; /* what goes into NOTIFY_SOCKET */
};

static void listen_path(struct listener *l)
{
    strcpy(l->dir, "/tmp/bc-notify-XXXXXX");
    assert_non_null(mkdtemp(l->dir));
    snprintf(l->address, sizeof l->address, "%s/notify", l->dir);
    struct sockaddr_un sa = {.sun_family = AF_UNIX};
    strcpy(sa.sun_path, l->address);
    l->fd = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    assert_true(l->fd >= 0);
    assert_int_equal(bind(l->fd, (struct sockaddr *)&sa, sizeof sa), 0);
}

static void listen_abstract(struct listener *l)
{
    l->dir[0] = '\0';
    snprintf(l->address, sizeof l->address, "@bc-notify-test-%ld", (long)getpid());
    struct sockaddr_un sa = {.sun_family = AF_UNIX};
    size_t len = strlen(l->address);
    memcpy(sa.sun_path, l->address, len);
    sa.sun_path[0] = '\0';
    l->fd = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    assert_true(l->fd >= 0);
    assert_int_equal(bind(l->fd, (struct sockaddr *)&sa,
                          (socklen_t)(offsetof(struct sockaddr_un, sun_path) + len)),
                     0);
}

static void listener_close(struct listener *l)
{
    close(l->fd);
    if (l->dir[0]) {
        unlink(l->address);
        rmdir(l->dir);
    }
}

/* Receive one datagram (1 s timeout) and compare it exactly. */
static void expect_datagram(struct listener *l, const char *expected)
{
    struct pollfd pfd = {.fd = l->fd, .events = POLLIN};
    assert_int_equal(poll(&pfd, 1, 1000), 1);
    char buf[2048];
    ssize_t n = recv(l->fd, buf, sizeof buf - 1, 0);
    assert_true(n >= 0);
    buf[n] = '\0';
    assert_string_equal(buf, expected);
}

static void nothing_pending(struct listener *l)
{
    struct pollfd pfd = {.fd = l->fd, .events = POLLIN};
    assert_int_equal(poll(&pfd, 1, 0), 0);
}

static void messages_arrive_at_a_path_socket(void **state)
{
    (void)state;
    struct listener l;
    listen_path(&l);
    assert_int_equal(setenv("NOTIFY_SOCKET", l.address, 1), 0);

    assert_int_equal(bc_notify_ready(), 1);
    expect_datagram(&l, "READY=1");
    assert_int_equal(bc_notify_status("cycle 100 ms, 2 CAN ports"), 1);
    expect_datagram(&l, "STATUS=cycle 100 ms, 2 CAN ports");
    assert_int_equal(bc_notify_watchdog(), 1);
    expect_datagram(&l, "WATCHDOG=1");
    assert_int_equal(bc_notify_stopping(), 1);
    expect_datagram(&l, "STOPPING=1");
    assert_int_equal(bc_notify_extend_timeout(120000000u, "deriving"), 1);
    expect_datagram(&l, "EXTEND_TIMEOUT_USEC=120000000\nSTATUS=deriving");
    assert_int_equal(bc_notify_extend_timeout(5u, NULL), 1);
    expect_datagram(&l, "EXTEND_TIMEOUT_USEC=5");
    assert_int_equal(bc_notify_extend_timeout(0, NULL), -EINVAL);
    assert_int_equal(bc_notify_extend_timeout(1, "two\nlines"), -EINVAL);
    nothing_pending(&l);
    assert_int_equal(bc_notify_send("READY=1\nSTATUS=up"), 1);
    expect_datagram(&l, "READY=1\nSTATUS=up");

    unsetenv("NOTIFY_SOCKET");
    listener_close(&l);
}

static void messages_arrive_at_an_abstract_socket(void **state)
{
    (void)state;
    struct listener l;
    listen_abstract(&l);
    assert_int_equal(setenv("NOTIFY_SOCKET", l.address, 1), 0);

    assert_int_equal(bc_notify_ready(), 1);
    expect_datagram(&l, "READY=1");
    assert_int_equal(bc_notify_watchdog(), 1);
    expect_datagram(&l, "WATCHDOG=1");
    assert_int_equal(bc_notify_status("replaying"), 1);
    expect_datagram(&l, "STATUS=replaying");

    unsetenv("NOTIFY_SOCKET");
    listener_close(&l);
}

static void unset_or_empty_notify_socket_is_a_no_op(void **state)
{
    (void)state;
    unsetenv("NOTIFY_SOCKET");
    assert_int_equal(bc_notify_ready(), 0);
    assert_int_equal(bc_notify_watchdog(), 0);
    assert_int_equal(bc_notify_status("x"), 0);
    assert_int_equal(bc_notify_stopping(), 0);
    assert_int_equal(setenv("NOTIFY_SOCKET", "", 1), 0);
    assert_int_equal(bc_notify_ready(), 0);
    unsetenv("NOTIFY_SOCKET");
    assert_int_equal(bc_notify_send_to(NULL, "READY=1"), 0);
}

static void bad_status_and_addresses_are_refused(void **state)
{
    (void)state;
    struct listener l;
    listen_path(&l);
    assert_int_equal(setenv("NOTIFY_SOCKET", l.address, 1), 0);

    /* A newline would inject a second assignment. */
    assert_int_equal(bc_notify_status("ok\nREADY=1"), -EINVAL);
    char big[BC_NOTIFY_STATUS_MAX + 2];
    memset(big, 'x', sizeof big - 1);
    big[sizeof big - 1] = '\0';
    assert_int_equal(bc_notify_status(big), -EINVAL);
    big[BC_NOTIFY_STATUS_MAX] = '\0'; /* exactly the maximum is fine */
    assert_int_equal(bc_notify_status(big), 1);
    char expected[sizeof "STATUS=" + BC_NOTIFY_STATUS_MAX];
    memcpy(expected, "STATUS=", 7);
    memcpy(expected + 7, big, BC_NOTIFY_STATUS_MAX + 1);
    expect_datagram(&l, expected);
    assert_int_equal(bc_notify_send(""), -EINVAL);
    nothing_pending(&l);
    unsetenv("NOTIFY_SOCKET");

    assert_int_equal(bc_notify_send_to("vsock:2:1234", "READY=1"), -EAFNOSUPPORT);
    assert_int_equal(bc_notify_send_to("relative/path", "READY=1"), -EAFNOSUPPORT);
    char longpath[200];
    memset(longpath, 'a', sizeof longpath - 1);
    longpath[0] = '/';
    longpath[sizeof longpath - 1] = '\0';
    assert_int_equal(bc_notify_send_to(longpath, "READY=1"), -EINVAL);
    listener_close(&l);
}

static void nobody_listening_is_an_error_not_a_crash(void **state)
{
    (void)state;
    int rc = bc_notify_send_to("/nonexistent-bc-dir/notify", "READY=1");
    assert_int_equal(rc, -ENOENT);

    /* Bound then closed: the path exists but nobody reads. */
    struct listener l;
    listen_path(&l);
    close(l.fd);
    assert_int_equal(bc_notify_send_to(l.address, "READY=1"), -ECONNREFUSED);
    unlink(l.address);
    rmdir(l.dir);
}

static void watchdog_usec_is_parsed_for_this_process(void **state)
{
    (void)state;
    uint64_t usec = 7;
    /* systemd's WatchdogSec=2s sets WATCHDOG_USEC=2000000. */
    assert_int_equal(bc_notify_watchdog_parse("2000000", NULL, 1234, &usec), 1);
    assert_int_equal(usec, 2000000);
    assert_int_equal(bc_notify_watchdog_parse("500000", "1234", 1234, &usec), 1);
    assert_int_equal(usec, 500000);

    /* Not for us: another pid, or not set at all; usec untouched. */
    usec = 7;
    assert_int_equal(bc_notify_watchdog_parse("500000", "999", 1234, &usec), 0);
    assert_int_equal(bc_notify_watchdog_parse(NULL, NULL, 1234, &usec), 0);
    assert_int_equal(bc_notify_watchdog_parse("", "1234", 1234, &usec), 0);
    assert_int_equal(usec, 7);

    /* Malformed. */
    assert_int_equal(bc_notify_watchdog_parse("0", NULL, 1, &usec), -EINVAL);
    assert_int_equal(bc_notify_watchdog_parse("-5", NULL, 1, &usec), -EINVAL);
    assert_int_equal(bc_notify_watchdog_parse("12x", NULL, 1, &usec), -EINVAL);
    assert_int_equal(bc_notify_watchdog_parse(" 12", NULL, 1, &usec), -EINVAL);
    assert_int_equal(bc_notify_watchdog_parse("99999999999999999999999", NULL, 1, &usec), -EINVAL);
    assert_int_equal(bc_notify_watchdog_parse("1000", "abc", 1, &usec), -EINVAL);
    assert_int_equal(usec, 7);
    /* Largest representable value below systemd's "infinity" (UINT64_MAX). */
    assert_int_equal(bc_notify_watchdog_parse("18446744073709551614", NULL, 1, &usec), 1);
    assert_true(usec == UINT64_MAX - 1);
}

static void watchdog_interval_reads_the_environment(void **state)
{
    (void)state;
    uint64_t usec = 0;
    char pid[32];
    snprintf(pid, sizeof pid, "%ld", (long)getpid());
    unsetenv("WATCHDOG_USEC");
    unsetenv("WATCHDOG_PID");
    assert_int_equal(bc_notify_watchdog_interval(&usec), 0);
    setenv("WATCHDOG_USEC", "3000000", 1);
    setenv("WATCHDOG_PID", pid, 1);
    assert_int_equal(bc_notify_watchdog_interval(&usec), 1);
    assert_int_equal(usec, 3000000);
    setenv("WATCHDOG_PID", "1", 1); /* PID 1 is never this test */
    assert_int_equal(bc_notify_watchdog_interval(&usec), 0);
    unsetenv("WATCHDOG_USEC");
    unsetenv("WATCHDOG_PID");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(messages_arrive_at_a_path_socket),
        cmocka_unit_test(messages_arrive_at_an_abstract_socket),
        cmocka_unit_test(unset_or_empty_notify_socket_is_a_no_op),
        cmocka_unit_test(bad_status_and_addresses_are_refused),
        cmocka_unit_test(nobody_listening_is_an_error_not_a_crash),
        cmocka_unit_test(watchdog_usec_is_parsed_for_this_process),
        cmocka_unit_test(watchdog_interval_reads_the_environment),
    };
    return cmocka_run_group_tests_name("platform_notify", tests, NULL, NULL);
}
