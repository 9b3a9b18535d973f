/* lib/platform/canport: the socketpair port's round trip (classic, FD,
 * remote, error frames), the candump-log port's pacing on the simulated and
 * the real clock, its counting of rejected lines and filtered frames, and
 * the SocketCAN port where the kernel has CAN.
 *
 * Two ctest entries run this executable: test_canport (no argument) and
 * test_canport_socketcan (argument "socketcan"), which exits 77 (ctest
 * "Skipped") when the kernel has no CAN (socket(PF_CAN) -> EAFNOSUPPORT) or
 * the interface $BC_TEST_CAN_IF (default vcan0) does not exist. The test
 * creates no interface itself. */
#define _GNU_SOURCE
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>
#include "bc_assert.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "platform/canport.h"

static int g_skipped; /* set before skip(): main() turns it into exit 77 */

static bc_can_frame classic(uint32_t id, uint8_t len, const char *bytes)
{
    bc_can_frame f;
    memset(&f, 0, sizeof f);
    f.can_id = id;
    f.len = len;
    memcpy(f.data, bytes, len);
    return f;
}

static bc_can_frame error_frame(uint32_t cls, uint8_t d1, uint8_t d6, uint8_t d7)
{
    bc_can_frame f;
    memset(&f, 0, sizeof f);
    f.can_id = BC_CAN_ERR_FLAG | cls;
    f.len = 8;
    f.data[1] = d1;
    f.data[6] = d6;
    f.data[7] = d7;
    return f;
}

/* ---- socketpair port ------------------------------------------------------ */

static void pair_round_trip_classic_and_fd_with_writer_stamps(void **state)
{
    (void)state;
    struct bc_clock clk;
    const int64_t wall0 = INT64_C(1436509052000000000);
    bc_clock_init_simulated(&clk, 7 * BC_NS_PER_S, wall0);
    struct bc_canport a, b;
    assert_int_equal(bc_canport_open_pair(&a, &b, "vpair", &clk), 0);
    assert_int_equal(bc_canport_status(&b), BC_CANPORT_ERROR_ACTIVE);

    bc_can_frame c = classic(0x123, 4, "\xDE\xAD\xBE\xEF");
    assert_int_equal(bc_canport_write(&a, &c), 0);

    assert_int_equal(bc_clock_sim_advance_ns(&clk, 1500 * BC_NS_PER_US), 0);
    bc_can_frame fd;
    memset(&fd, 0, sizeof fd);
    fd.can_id = 0x1F334455u | BC_CAN_EFF_FLAG;
    fd.is_fd = 1;
    fd.fd_flags = BC_CANFD_BRS;
    fd.len = 64;
    for (int i = 0; i < 64; i++)
        fd.data[i] = (uint8_t)(i * 3 + 1);
    assert_int_equal(bc_canport_write(&a, &fd), 0);
    assert_int_equal(bc_canport_counters(&a)->tx_frames, 2);

    /* Read later: the stamps are the writer's, not the reader's. */
    assert_int_equal(bc_clock_sim_advance_ns(&clk, BC_NS_PER_S), 0);
    bc_can_frame got;
    int64_t rx = -1;
    assert_int_equal(bc_canport_read(&b, 0, &got, &rx), 1);
    assert_int_equal(rx, 7 * BC_NS_PER_S);
    assert_int_equal(got.t_us, (wall0 + 7 * BC_NS_PER_S) / 1000);
    assert_string_equal(got.iface, "vpair");
    assert_int_equal(got.can_id, 0x123);
    assert_int_equal(got.is_fd, 0);
    assert_int_equal(got.len, 4);
    assert_memory_equal(got.data, c.data, sizeof got.data);

    assert_int_equal(bc_canport_read(&b, 0, &got, &rx), 1);
    assert_int_equal(rx, 7 * BC_NS_PER_S + 1500 * BC_NS_PER_US);
    assert_int_equal(got.t_us, (wall0 + 7 * BC_NS_PER_S) / 1000 + 1500);
    assert_int_equal(got.can_id, 0x1F334455u | BC_CAN_EFF_FLAG);
    assert_int_equal(got.is_fd, 1);
    assert_int_equal(got.fd_flags, BC_CANFD_BRS);
    assert_int_equal(got.len, 64);
    assert_memory_equal(got.data, fd.data, 64);

    /* Nothing more; *ret untouched. */
    got.can_id = 0xABC;
    assert_int_equal(bc_canport_read(&b, 0, &got, NULL), 0);
    assert_int_equal(got.can_id, 0xABC);
    assert_int_equal(bc_canport_counters(&b)->rx_frames, 2);

    /* The other direction. */
    bc_can_frame r;
    memset(&r, 0, sizeof r);
    r.can_id = 0x7FF | BC_CAN_RTR_FLAG;
    r.len = 5; /* remote frame: the DLC, no data */
    assert_int_equal(bc_canport_write(&b, &r), 0);
    bc_can_frame l8 = classic(0x100, 8, "\1\2\3\4\5\6\7\x8");
    l8.len8_dlc = 0xF;
    assert_int_equal(bc_canport_write(&b, &l8), 0);
    assert_int_equal(bc_canport_read(&a, 0, &got, NULL), 1);
    assert_int_equal(got.can_id, 0x7FF | BC_CAN_RTR_FLAG);
    assert_int_equal(got.len, 5);
    assert_int_equal(bc_canport_read(&a, 0, &got, NULL), 1);
    assert_int_equal(got.len8_dlc, 0xF);
    assert_memory_equal(got.data, l8.data, 8);

    bc_canport_close(&a);
    bc_canport_close(&b);
    assert_int_equal(bc_canport_status(&a), BC_CANPORT_CLOSED);
}

static void pair_refuses_frames_no_controller_can_send(void **state)
{
    (void)state;
    struct bc_canport a, b;
    assert_int_equal(bc_canport_open_pair(&a, &b, NULL, NULL), 0);
    bc_can_frame f = classic(0x800, 1, "\0"); /* 11-bit id above 7FF */
    assert_int_equal(bc_canport_write(&a, &f), -EINVAL);
    f = classic(0x12, 8, "abcdefgh");
    f.len = 9; /* classic above 8 */
    assert_int_equal(bc_canport_write(&a, &f), -EINVAL);
    f = error_frame(0x40, 0, 0, 0);
    f.is_fd = 1; /* error frames are classic frames */
    assert_int_equal(bc_canport_write(&a, &f), -EINVAL);
    f = classic(0x12, 8, "abcdefgh");
    f.is_fd = 1;
    f.len = 13; /* not a CAN FD length */
    assert_int_equal(bc_canport_write(&a, &f), -EINVAL);
    f.len = 12;
    f.can_id |= BC_CAN_RTR_FLAG; /* no remote frames in CAN FD */
    assert_int_equal(bc_canport_write(&a, &f), -EINVAL);
    f = classic(0x12, 7, "abcdefg");
    f.len8_dlc = 9; /* raw DLC only with len 8 */
    assert_int_equal(bc_canport_write(&a, &f), -EINVAL);
    assert_int_equal(bc_canport_counters(&a)->tx_frames, 0);
    bc_can_frame got;
    assert_int_equal(bc_canport_read(&b, 0, &got, NULL), 0);
    bc_canport_close(&a);
    bc_canport_close(&b);
}

static void pair_read_waits_for_its_timeout(void **state)
{
    (void)state;
    struct bc_clock mono;
    bc_clock_init_monotonic(&mono);
    struct bc_canport a, b;
    assert_int_equal(bc_canport_open_pair(&a, &b, NULL, &mono), 0);
    bc_can_frame got;
    int64_t t0 = bc_clock_now_ns(&mono);
    assert_int_equal(bc_canport_read(&b, 30 * BC_NS_PER_MS, &got, NULL), 0);
    int64_t waited = bc_clock_now_ns(&mono) - t0;
    assert_true(waited >= 30 * BC_NS_PER_MS);
    assert_true(waited < 2 * BC_NS_PER_S); /* only against a hang */
    bc_canport_close(&a);
    bc_canport_close(&b);
}

static void pair_reports_the_end_when_the_other_side_closes(void **state)
{
    (void)state;
    struct bc_canport a, b;
    assert_int_equal(bc_canport_open_pair(&a, &b, NULL, NULL), 0);
    bc_can_frame f = classic(0x42, 1, "\x01"), got;
    assert_int_equal(bc_canport_write(&a, &f), 0);
    bc_canport_close(&a);
    /* What was sent before the close is still delivered. */
    assert_int_equal(bc_canport_read(&b, -1, &got, NULL), 1);
    assert_int_equal(got.can_id, 0x42);
    assert_int_equal(bc_canport_read(&b, -1, &got, NULL), -ENODATA);
    assert_int_equal(bc_canport_status(&b), BC_CANPORT_END);
    assert_int_equal(bc_canport_write(&b, &f), -EPIPE);
    assert_int_equal(bc_canport_counters(&b)->tx_failed, 1);
    bc_canport_close(&b);
}

static void pair_error_frames_drive_the_bus_state(void **state)
{
    (void)state;
    struct bc_canport a, b;
    assert_int_equal(bc_canport_open_pair(&a, &b, NULL, NULL), 0);
    bc_can_frame got, data = classic(0x10, 2, "\xAA\xBB");

    /* Linux <linux/can/error.h>: CRTL = 0x4, data[1] TX_WARNING = 0x08,
     * BUSOFF = 0x40, RESTARTED = 0x100. */
    bc_can_frame e = error_frame(0x004, 0x08, 0, 0);
    assert_int_equal(bc_canport_write(&a, &e), 0);
    assert_int_equal(bc_canport_write(&a, &data), 0);
    assert_int_equal(bc_canport_read(&b, 0, &got, NULL), 1); /* the error is absorbed */
    assert_int_equal(got.can_id, 0x10);
    assert_int_equal(bc_canport_status(&b), BC_CANPORT_ERROR_WARNING);

    e = error_frame(0x040, 0, 0, 0);
    assert_int_equal(bc_canport_write(&a, &e), 0);
    assert_int_equal(bc_canport_read(&b, 0, &got, NULL), 0);
    assert_int_equal(bc_canport_status(&b), BC_CANPORT_BUS_OFF);
    /* A warning while bus-off does not lift bus-off. */
    e = error_frame(0x004, 0x08, 0, 0);
    assert_int_equal(bc_canport_write(&a, &e), 0);
    assert_int_equal(bc_canport_read(&b, 0, &got, NULL), 0);
    assert_int_equal(bc_canport_status(&b), BC_CANPORT_BUS_OFF);
    e = error_frame(0x100, 0, 0, 0);
    assert_int_equal(bc_canport_write(&a, &e), 0);
    assert_int_equal(bc_canport_read(&b, 0, &got, NULL), 0);
    assert_int_equal(bc_canport_status(&b), BC_CANPORT_ERROR_ACTIVE);

    const struct bc_canport_counters *c = bc_canport_counters(&b);
    assert_int_equal(c->err_frames, 4);
    assert_int_equal(c->err_controller, 2);
    assert_int_equal(c->err_bus_off, 1);
    assert_int_equal(c->err_restarted, 1);
    assert_int_equal(c->rx_frames, 1);
    bc_canport_close(&a);
    bc_canport_close(&b);
}

/* ---- candump-log port ---------------------------------------------------- */

/* docs/formats.md section 2's examples, with a damaged line in the middle. */
static const char example_log[] = "(1436509052.249713) can0 123#DEADBEEF\n"
                                  "(1436509052.250021) can0 1F334455#1122334455667788\n"
                                  "(1436509052.2500xx) can0 123#00\n"
                                  "(1436509052.250500) can0 123##1DEADBEEF\n"
                                  "# a comment\n"
                                  "(1436509052.251000) can0 123#R\n";

static void log_delivers_frames_in_order_at_their_offsets_on_the_sim_clock(void **state)
{
    (void)state;
    struct bc_clock clk, mono;
    bc_clock_init_simulated(&clk, 5 * BC_NS_PER_S, 0);
    bc_clock_init_monotonic(&mono);
    struct bc_canport p;
    assert_int_equal(
        bc_canport_open_log_mem(&p, example_log, sizeof example_log - 1, "ex.log", NULL, &clk), 0);
    int64_t real0 = bc_clock_now_ns(&mono);

    bc_can_frame f;
    int64_t rx;
    /* Expected offsets (us) from the first stamp: 0, 308, 787, 1287. */
    assert_int_equal(bc_canport_read(&p, -1, &f, &rx), 1);
    assert_int_equal(f.t_us, INT64_C(1436509052249713));
    assert_int_equal(f.can_id, 0x123);
    assert_string_equal(f.iface, "can0");
    assert_int_equal(rx, 5 * BC_NS_PER_S);
    assert_int_equal(bc_clock_now_ns(&clk), 5 * BC_NS_PER_S);

    assert_int_equal(bc_canport_read(&p, -1, &f, &rx), 1);
    assert_int_equal(f.t_us, INT64_C(1436509052250021));
    assert_int_equal(f.can_id, 0x1F334455u | BC_CAN_EFF_FLAG);
    assert_int_equal(rx, 5 * BC_NS_PER_S + 308 * BC_NS_PER_US);
    assert_int_equal(bc_clock_now_ns(&clk), rx);
    assert_int_equal(bc_canport_counters(&p)->rx_log_rejected, 0);

    assert_int_equal(bc_canport_read(&p, -1, &f, &rx), 1);
    assert_int_equal(f.t_us, INT64_C(1436509052250500));
    assert_int_equal(f.is_fd, 1);
    assert_int_equal(f.fd_flags, 1);
    assert_int_equal(f.len, 4);
    assert_int_equal(rx, 5 * BC_NS_PER_S + 787 * BC_NS_PER_US);
    /* The damaged line 3 was counted, with file and line in the message. */
    assert_int_equal(bc_canport_counters(&p)->rx_log_rejected, 1);
    assert_non_null(strstr(bc_canport_last_error(&p), "ex.log:3:"));

    assert_int_equal(bc_canport_read(&p, -1, &f, &rx), 1);
    assert_int_equal(f.can_id, 0x123 | BC_CAN_RTR_FLAG);
    assert_int_equal(rx, 5 * BC_NS_PER_S + 1287 * BC_NS_PER_US);

    assert_int_equal(bc_canport_read(&p, -1, &f, &rx), -ENODATA);
    assert_int_equal(bc_canport_status(&p), BC_CANPORT_END);
    assert_int_equal(bc_canport_read(&p, 0, &f, &rx), -ENODATA);
    assert_int_equal(bc_canport_counters(&p)->rx_frames, 4);
    /* As fast as possible: no real waiting (bound generous for CI). */
    assert_true(bc_clock_now_ns(&mono) - real0 < BC_NS_PER_S);
    bc_canport_close(&p);
}

static void log_timeout_advances_the_sim_clock_to_the_deadline(void **state)
{
    (void)state;
    static const char log[] = "(100.000000) can0 001#01\n"
                              "(100.100000) can0 002#02\n";
    struct bc_clock clk;
    bc_clock_init_simulated(&clk, 0, 0);
    struct bc_canport p;
    assert_int_equal(bc_canport_open_log_mem(&p, log, sizeof log - 1, "t.log", NULL, &clk), 0);
    bc_can_frame f;
    int64_t rx;
    /* The first frame is due at once (the anchor is the first read). */
    assert_int_equal(bc_clock_sim_advance_ns(&clk, 2 * BC_NS_PER_S), 0);
    assert_int_equal(bc_canport_read(&p, 0, &f, &rx), 1);
    assert_int_equal(rx, 2 * BC_NS_PER_S);
    /* The second is due 100 ms later: a 30 ms cycle times out, twice. */
    assert_int_equal(bc_canport_read(&p, 30 * BC_NS_PER_MS, &f, &rx), 0);
    assert_int_equal(bc_clock_now_ns(&clk), 2030 * BC_NS_PER_MS);
    assert_int_equal(bc_canport_read(&p, 30 * BC_NS_PER_MS, &f, &rx), 0);
    assert_int_equal(bc_clock_now_ns(&clk), 2060 * BC_NS_PER_MS);
    assert_int_equal(bc_canport_read(&p, 0, &f, &rx), 0);
    assert_int_equal(bc_clock_now_ns(&clk), 2060 * BC_NS_PER_MS);
    /* A deadline just at the due time delivers it, at that time. */
    assert_int_equal(bc_canport_read(&p, 40 * BC_NS_PER_MS, &f, &rx), 1);
    assert_int_equal(f.can_id, 2);
    assert_int_equal(rx, 2100 * BC_NS_PER_MS);
    assert_int_equal(bc_clock_now_ns(&clk), 2100 * BC_NS_PER_MS);
    bc_canport_close(&p);
}

static void log_speed_factor_divides_the_offsets(void **state)
{
    (void)state;
    static const char log[] = "(10.000000) can0 001#\n"
                              "(10.400000) can0 002#\n"
                              "(11.000000) can0 003#\n";
    struct bc_clock clk;
    bc_clock_init_simulated(&clk, 0, 0);
    struct bc_canport p;
    struct bc_canport_opts o = {.speed = 4.0};
    assert_int_equal(bc_canport_open_log_mem(&p, log, sizeof log - 1, "s.log", &o, &clk), 0);
    bc_can_frame f;
    int64_t rx[3];
    for (int i = 0; i < 3; i++)
        assert_int_equal(bc_canport_read(&p, -1, &f, &rx[i]), 1);
    /* 400 ms / 4 = 100 ms, 1000 ms / 4 = 250 ms (exact in binary). */
    assert_int_equal(rx[0], 0);
    assert_int_equal(rx[1], 100 * BC_NS_PER_MS);
    assert_int_equal(rx[2], 250 * BC_NS_PER_MS);
    bc_canport_close(&p);

    o.speed = -1.0;
    assert_int_equal(bc_canport_open_log_mem(&p, log, sizeof log - 1, "s.log", &o, &clk), -EINVAL);
}

static void log_on_the_real_clock_is_real_time(void **state)
{
    (void)state;
    static const char log[] = "(0.000000) can0 001#\n"
                              "(0.030000) can0 002#\n"
                              "(0.060000) can0 003#\n";
    struct bc_clock mono;
    bc_clock_init_monotonic(&mono);
    struct bc_canport p;
    assert_int_equal(bc_canport_open_log_mem(&p, log, sizeof log - 1, "r.log", NULL, &mono), 0);
    bc_can_frame f;
    int64_t rx0 = 0, rx;
    int64_t t0 = bc_clock_now_ns(&mono);
    for (int i = 0; i < 3; i++) {
        assert_int_equal(bc_canport_read(&p, -1, &f, &rx), 1);
        if (i == 0)
            rx0 = rx;
        /* Delivered no earlier than due: rx is the due time, 30 ms apart. */
        assert_int_equal(rx - rx0, i * 30 * BC_NS_PER_MS);
        assert_true(bc_clock_now_ns(&mono) >= rx);
    }
    int64_t elapsed = bc_clock_now_ns(&mono) - t0;
    assert_true(elapsed >= 60 * BC_NS_PER_MS);
    assert_true(elapsed < 2 * BC_NS_PER_S); /* only against a hang */
    bc_canport_close(&p);

    /* Ten times faster: 60 ms of log in about 6 ms. */
    struct bc_canport_opts o = {.speed = 10.0};
    assert_int_equal(bc_canport_open_log_mem(&p, log, sizeof log - 1, "r.log", &o, &mono), 0);
    t0 = bc_clock_now_ns(&mono);
    for (int i = 0; i < 3; i++)
        assert_int_equal(bc_canport_read(&p, -1, &f, NULL), 1);
    elapsed = bc_clock_now_ns(&mono) - t0;
    assert_true(elapsed >= 6 * BC_NS_PER_MS);
    assert_true(elapsed < 50 * BC_NS_PER_MS + BC_NS_PER_S / 2);
    bc_canport_close(&p);
}

static void log_error_frames_drive_the_bus_state_at_their_time(void **state)
{
    (void)state;
    /* <linux/can/error.h>: 0x4 CRTL (data[1]: 0x04 RX warning, 0x10 RX
     * passive), 0x40 BUSOFF, 0x100 RESTARTED, 0x200 CNT (data[6] TX, [7] RX
     * error counter), 0x20 ACK, 0x8 PROT. */
    static const char log[] = "(1.000000) can0 100#01\n"
                              "(1.010000) can0 20000004#0004000000000000\n"
                              "(1.020000) can0 100#02\n"
                              "(1.030000) can0 20000204#0010000000006080\n"
                              "(1.040000) can0 100#03\n"
                              "(1.050000) can0 20000068#0000000000000000\n"
                              "(1.060000) can0 100#04\n"
                              "(1.070000) can0 20000100#0000000000000000\n"
                              "(1.080000) can0 100#05\n";
    static const enum bc_canport_status expect[5] = {
        BC_CANPORT_ERROR_ACTIVE, BC_CANPORT_ERROR_WARNING, BC_CANPORT_ERROR_PASSIVE,
        BC_CANPORT_BUS_OFF, BC_CANPORT_ERROR_ACTIVE};
    struct bc_clock clk;
    bc_clock_init_simulated(&clk, 0, 0);
    struct bc_canport p;
    assert_int_equal(bc_canport_open_log_mem(&p, log, sizeof log - 1, "e.log", NULL, &clk), 0);
    bc_can_frame f;
    int64_t rx;
    for (int i = 0; i < 5; i++) {
        assert_int_equal(bc_canport_read(&p, -1, &f, &rx), 1);
        assert_int_equal(f.data[0], i + 1);
        assert_int_equal(rx, i * 20 * BC_NS_PER_MS);
        assert_int_equal(bc_canport_status(&p), expect[i]);
    }
    const struct bc_canport_counters *c = bc_canport_counters(&p);
    assert_int_equal(c->err_frames, 4);
    assert_int_equal(c->err_controller, 2);
    assert_int_equal(c->tx_error_count, 0x60);
    assert_int_equal(c->rx_error_count, 0x80);
    assert_int_equal(c->err_bus_off, 1);
    assert_int_equal(c->err_no_ack, 1);
    assert_int_equal(c->err_protocol, 1);
    assert_int_equal(c->err_restarted, 1);
    assert_int_equal(c->rx_frames, 5);
    bc_canport_close(&p);
}

static void log_filters_count_what_they_refuse(void **state)
{
    (void)state;
    static const char log[] = "(2.000000) can0 123#01\n"
                              "(2.001000) can1 123#02\n"
                              "(2.002000) can0 124#03\n"
                              "(2.003000) can0 00000123#04\n" /* 29-bit 0x123 */
                              "(2.004000) can0 120#05\n"
                              "(2.005000) can1 20000040#0000000000000000\n"
                              "(2.006000) can0 123#06\n";
    struct bc_clock clk;
    bc_clock_init_simulated(&clk, 0, 0);
    /* 11-bit ids 0x120..0x123 (mask 0x7FC), EFF flag in the mask. */
    const struct bc_can_filter flt[] = {{0x120, 0x7FC | BC_CAN_EFF_FLAG}};
    struct bc_canport_opts o = {.filters = flt, .n_filters = 1, .iface = "can0"};
    struct bc_canport p;
    assert_int_equal(bc_canport_open_log_mem(&p, log, sizeof log - 1, "f.log", &o, &clk), 0);
    bc_can_frame f;
    uint8_t seen[8];
    int n = 0, rc;
    while ((rc = bc_canport_read(&p, -1, &f, NULL)) == 1)
        seen[n++] = f.data[0];
    assert_int_equal(rc, -ENODATA);
    /* Delivered: 0x123, 0x120, 0x123 of can0 (bytes 1, 5, 6); can1's
     * frames and its bus-off are another interface's (filtered). */
    assert_int_equal(n, 3);
    assert_int_equal(seen[0], 1);
    assert_int_equal(seen[1], 5);
    assert_int_equal(seen[2], 6);
    const struct bc_canport_counters *c = bc_canport_counters(&p);
    assert_int_equal(c->rx_frames, 3);
    assert_int_equal(c->rx_filtered, 4); /* can1 x2, 0x124, 29-bit 0x123 */
    assert_int_equal(c->err_bus_off, 0);
    assert_int_equal(bc_canport_status(&p), BC_CANPORT_END);
    bc_canport_close(&p);

    /* An inverted filter: everything but 0x123. */
    const struct bc_can_filter inv[] = {{0x123 | BC_CAN_INV_FILTER, 0x7FF}};
    struct bc_canport_opts oi = {.filters = inv, .n_filters = 1};
    assert_int_equal(bc_canport_open_log_mem(&p, log, sizeof log - 1, "f.log", &oi, &clk), 0);
    n = 0;
    while (bc_canport_read(&p, -1, &f, NULL) == 1)
        n++;
    assert_int_equal(n, 2); /* 0x124 and 0x120; 29-bit 0x123 also matches the 11-bit mask */
    assert_int_equal(bc_canport_counters(&p)->err_bus_off, 1);
    bc_canport_close(&p);

    struct bc_canport_opts too_many = {.filters = flt, .n_filters = BC_CANPORT_FILTERS_MAX + 1};
    assert_int_equal(bc_canport_open_log_mem(&p, log, 1, "f.log", &too_many, &clk), -EINVAL);
}

static void log_counts_time_going_backwards(void **state)
{
    (void)state;
    static const char log[] = "(5.000000) can0 001#\n"
                              "(5.500000) can0 002#\n"
                              "(5.200000) can0 003#\n";
    struct bc_clock clk;
    bc_clock_init_simulated(&clk, 0, 0);
    struct bc_canport p;
    assert_int_equal(bc_canport_open_log_mem(&p, log, sizeof log - 1, "b.log", NULL, &clk), 0);
    bc_can_frame f;
    int64_t rx;
    for (int i = 0; i < 3; i++)
        assert_int_equal(bc_canport_read(&p, -1, &f, &rx), 1);
    /* Delivered at once, never moving the clock back. */
    assert_int_equal(f.can_id, 3);
    assert_int_equal(bc_clock_now_ns(&clk), 500 * BC_NS_PER_MS);
    assert_int_equal(bc_canport_counters(&p)->rx_out_of_order, 1);
    bc_canport_close(&p);
}

/* A log whose first BC_CANPORT_LOG_PROBE_LINES lines are all rejected is
 * not a candump log: -EBADMSG naming the line, then the end (-ENODATA);
 * one line fewer and a frame after it is delivered (rejects counted). */
static void log_of_nothing_but_rejected_lines_is_not_a_candump_log(void **state)
{
    (void)state;
    static char log[64 * BC_CANPORT_LOG_PROBE_LINES];
    size_t n = 0;
    for (int i = 0; i < BC_CANPORT_LOG_PROBE_LINES; i++)
        n += (size_t)snprintf(log + n, sizeof log - n, "not a frame %d\n", i);
    struct bc_clock clk;
    bc_clock_init_simulated(&clk, 0, 0);
    struct bc_canport p;
    assert_int_equal(bc_canport_open_log_mem(&p, log, n, "g.log", NULL, &clk), 0);
    bc_can_frame f;
    int64_t rx;
    assert_int_equal(bc_canport_read(&p, 0, &f, &rx), -EBADMSG);
    assert_non_null(strstr(bc_canport_last_error(&p), "g.log:32:"));
    assert_int_equal(bc_canport_status(&p), BC_CANPORT_END);
    assert_int_equal(bc_canport_read(&p, 0, &f, &rx), -ENODATA);
    bc_canport_close(&p);
    /* 31 rejected lines, then a frame */
    size_t cut = 0;
    for (int i = 0; i < BC_CANPORT_LOG_PROBE_LINES - 1; i++)
        cut = (size_t)(strchr(log + cut, '\n') - log) + 1;
    n = cut + (size_t)snprintf(log + cut, sizeof log - cut, "(1.000000) can0 001#\n");
    assert_int_equal(bc_canport_open_log_mem(&p, log, n, "g.log", NULL, &clk), 0);
    assert_int_equal(bc_canport_read(&p, -1, &f, &rx), 1);
    assert_int_equal(f.can_id, 1);
    assert_int_equal(bc_canport_counters(&p)->rx_log_rejected, BC_CANPORT_LOG_PROBE_LINES - 1);
    bc_canport_close(&p);
}

static void log_port_reads_a_file_and_cannot_write(void **state)
{
    (void)state;
    char path[] = "/tmp/bc-canport-XXXXXX";
    int fd = mkstemp(path);
    assert_true(fd >= 0);
    FILE *fp = fdopen(fd, "w");
    assert_non_null(fp);
    fputs(example_log, fp);
    fclose(fp);

    struct bc_clock clk;
    bc_clock_init_simulated(&clk, 0, 0);
    struct bc_canport p;
    assert_int_equal(bc_canport_open_log(&p, path, NULL, &clk), 0);
    assert_int_equal(bc_canport_fd(&p), -1);
    bc_can_frame f;
    int n = 0;
    while (bc_canport_read(&p, -1, &f, NULL) == 1)
        n++;
    assert_int_equal(n, 4);
    assert_int_equal(bc_canport_counters(&p)->rx_log_rejected, 1);
    assert_non_null(strstr(bc_canport_last_error(&p), ":3:"));
    assert_int_equal(bc_canport_write(&p, &f), -EOPNOTSUPP);
    bc_canport_close(&p);
    bc_canport_close(&p); /* twice is harmless */
    unlink(path);

    assert_int_equal(bc_canport_open_log(&p, "/nonexistent/bc.log", NULL, &clk), -ENOENT);
}

static void error_frame_decoder_refuses_data_frames(void **state)
{
    (void)state;
    struct bc_canport p;
    memset(&p, 0, sizeof p);
    bc_can_frame f = classic(0x10, 0, "");
    assert_int_equal(bc_canport_apply_error_frame(&p, &f), -EINVAL);
    /* A zeroed port is closed; close and read are safe on it. */
    bc_canport_close(&p);
    assert_int_equal(bc_canport_read(&p, 0, &f, NULL), -EBADF);
    assert_string_equal(bc_canport_status_name(BC_CANPORT_BUS_OFF), "bus-off");
    assert_string_equal(bc_canport_status_name(BC_CANPORT_ERROR_PASSIVE), "error-passive");
}

static void socketcan_refuses_too_many_filters_before_touching_the_kernel(void **state)
{
    (void)state;
    struct bc_can_filter flt[BC_CANPORT_FILTERS_MAX + 1];
    memset(flt, 0, sizeof flt);
    struct bc_canport_opts o = {.filters = flt, .n_filters = BC_CANPORT_FILTERS_MAX + 1};
    struct bc_canport p;
    assert_int_equal(bc_canport_open_socketcan(&p, "vcan0", &o, NULL), -EINVAL);
}

/* ---- SocketCAN (needs a CAN-enabled kernel and an existing interface) ---- */

static void socketcan_round_trip_on_an_existing_interface(void **state)
{
    (void)state;
    const char *ifname = getenv("BC_TEST_CAN_IF");
    if (!ifname || !ifname[0])
        ifname = "vcan0";
    struct bc_canport_opts o = {.fd_frames = 1};
    struct bc_canport tx, rx;
    int rc = bc_canport_open_socketcan(&rx, ifname, &o, NULL);
    if (rc == -EAFNOSUPPORT) {
        g_skipped = 1;
        print_message("SKIP: this kernel has no CAN support (socket(PF_CAN) -> EAFNOSUPPORT)\n");
        skip();
    }
    if (rc == -ENODEV) {
        g_skipped = 1;
        print_message("SKIP: CAN interface %s does not exist (set BC_TEST_CAN_IF; this test "
                      "creates none)\n",
                      ifname);
        skip();
    }
    int fd_ok = 1;
    if (rc == -EOPNOTSUPP) {
        fd_ok = 0;
        o.fd_frames = 0;
        rc = bc_canport_open_socketcan(&rx, ifname, &o, NULL);
    }
    assert_int_equal(rc, 0);
    assert_int_equal(bc_canport_open_socketcan(&tx, ifname, &o, NULL), 0);
    assert_true(bc_canport_fd(&rx) >= 0);

    struct bc_clock mono;
    bc_clock_init_monotonic(&mono);
    bc_can_frame c = classic(0x321, 3, "\x01\x02\x03"), got;
    assert_int_equal(bc_canport_write(&tx, &c), 0);
    int64_t rx_ns = 0;
    assert_int_equal(bc_canport_read(&rx, BC_NS_PER_S, &got, &rx_ns), 1);
    assert_int_equal(got.can_id, 0x321);
    assert_int_equal(got.len, 3);
    assert_memory_equal(got.data, c.data, 3);
    assert_string_equal(got.iface, ifname);
    /* Kernel stamp within 10 s of now (plausibility); rx time not ahead. */
    int64_t wall_us = bc_clock_wall_ns(&mono) / 1000;
    assert_true(got.t_us <= wall_us && wall_us - got.t_us < 10 * 1000000);
    assert_true(rx_ns <= bc_clock_now_ns(&mono));

    if (fd_ok) {
        bc_can_frame fd = classic(0x12345 | BC_CAN_EFF_FLAG, 8, "ABCDEFGH");
        fd.is_fd = 1;
        fd.len = 12;
        rc = bc_canport_write(&tx, &fd);
        if (rc == -EINVAL) {
            print_message("note: %s has a classic MTU; CAN FD part not run\n", ifname);
        } else {
            assert_int_equal(rc, 0);
            assert_int_equal(bc_canport_read(&rx, BC_NS_PER_S, &got, NULL), 1);
            assert_int_equal(got.is_fd, 1);
            assert_int_equal(got.len, 12);
            assert_memory_equal(got.data, fd.data, 12);
        }
    }
    bc_canport_close(&tx);
    bc_canport_close(&rx);
}

int main(int argc, char **argv)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(pair_round_trip_classic_and_fd_with_writer_stamps),
        cmocka_unit_test(log_of_nothing_but_rejected_lines_is_not_a_candump_log),
        cmocka_unit_test(pair_refuses_frames_no_controller_can_send),
        cmocka_unit_test(pair_read_waits_for_its_timeout),
        cmocka_unit_test(pair_reports_the_end_when_the_other_side_closes),
        cmocka_unit_test(pair_error_frames_drive_the_bus_state),
        cmocka_unit_test(log_delivers_frames_in_order_at_their_offsets_on_the_sim_clock),
        cmocka_unit_test(log_timeout_advances_the_sim_clock_to_the_deadline),
        cmocka_unit_test(log_speed_factor_divides_the_offsets),
        cmocka_unit_test(log_on_the_real_clock_is_real_time),
        cmocka_unit_test(log_error_frames_drive_the_bus_state_at_their_time),
        cmocka_unit_test(log_filters_count_what_they_refuse),
        cmocka_unit_test(log_counts_time_going_backwards),
        cmocka_unit_test(log_port_reads_a_file_and_cannot_write),
        cmocka_unit_test(error_frame_decoder_refuses_data_frames),
        cmocka_unit_test(socketcan_refuses_too_many_filters_before_touching_the_kernel),
    };
    const struct CMUnitTest socketcan_tests[] = {
        cmocka_unit_test(socketcan_round_trip_on_an_existing_interface),
    };
    if (argc > 1 && strcmp(argv[1], "socketcan") == 0) {
        int failed = cmocka_run_group_tests_name("canport_socketcan", socketcan_tests, NULL, NULL);
        return failed ? failed : (g_skipped ? 77 : 0);
    }
    return cmocka_run_group_tests_name("canport", tests, NULL, NULL);
}
