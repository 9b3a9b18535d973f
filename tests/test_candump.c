/* candump log lines (lib/io/candump.c) against docs/formats.md section 2 and
 * can-utils: the lines below are what candump -l writes (candump.c:
 * "(%010lu.%06lu) %*s %s", lib.c sprint_canframe: upper-case hex, "R" or
 * "R<dlc>" for remote frames, "##<flags>" for CAN FD, 8 digits for error
 * frames) and what canplayer reads (lib.c parse_canframe). */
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

#include "io/candump.h"

static bc_can_frame parse_ok(const char *line)
{
    bc_can_frame f;
    const char *why = NULL;
    int rc = bc_candump_parse_line(line, strlen(line), &f, &why);
    if (rc != 0)
        print_error("'%s': %s\n", line, why ? why : "?");
    assert_int_equal(rc, 0);
    return f;
}

static void classic_11bit_line_gives_id_data_and_exact_microseconds(void **state)
{
    (void)state;
    bc_can_frame f = parse_ok("(1436509052.249713) can0 123#DEADBEEF");
    /* exact integer: 1436509052 s * 10^6 + 249713 us, no double involved */
    assert_true(f.t_us == INT64_C(1436509052249713));
    assert_string_equal(f.iface, "can0");
    assert_int_equal(f.can_id, 0x123);
    assert_int_equal(f.is_fd, 0);
    assert_int_equal(f.len, 4);
    static const uint8_t want[] = {0xDE, 0xAD, 0xBE, 0xEF};
    assert_memory_equal(f.data, want, 4);
    for (size_t i = 4; i < sizeof f.data; i++)
        assert_int_equal(f.data[i], 0);
}

static void extended_29bit_line_sets_eff_flag(void **state)
{
    (void)state;
    bc_can_frame f = parse_ok("(1436509052.250021) can0 1F334455#1122334455667788");
    assert_int_equal(f.can_id, BC_CAN_EFF_FLAG | 0x1F334455u);
    assert_int_equal(f.len, 8);
    assert_int_equal(f.data[7], 0x88);
    /* 8 digits with a small id are still 29-bit */
    f = parse_ok("(0000000001.000000) vcan1 00000123#");
    assert_int_equal(f.can_id, BC_CAN_EFF_FLAG | 0x123u);
    assert_int_equal(f.len, 0);
}

static void fd_line_reads_flags_nibble_then_data(void **state)
{
    (void)state;
    bc_can_frame f = parse_ok("(1436509052.250500) can0 123##1DEADBEEF");
    assert_int_equal(f.is_fd, 1);
    assert_int_equal(f.fd_flags, BC_CANFD_BRS);
    assert_int_equal(f.len, 4);
    assert_int_equal(f.data[0], 0xDE);
    char line[256];
    int n = snprintf(line, sizeof line, "(1.000001) can1 1FFFFFFF##5");
    for (int i = 0; i < 64; i++)
        n += snprintf(line + n, sizeof line - (size_t)n, "%02X", i);
    f = parse_ok(line);
    assert_int_equal(f.can_id, BC_CAN_EFF_FLAG | BC_CAN_EFF_MASK);
    assert_int_equal(f.fd_flags, BC_CANFD_BRS | BC_CANFD_FDF);
    assert_int_equal(f.len, 64);
    assert_int_equal(f.data[63], 63);
    f = parse_ok("(1.000001) can1 123##0");
    assert_int_equal(f.is_fd, 1);
    assert_int_equal(f.len, 0);
}

static void fd_accepts_only_can_fd_lengths(void **state)
{
    (void)state;
    static const size_t ok[] = {0, 1, 7, 8, 12, 16, 20, 24, 32, 48, 64};
    char line[256];
    for (size_t k = 0; k <= 64; k++) {
        int n = snprintf(line, sizeof line, "(1.000000) can0 123##0");
        for (size_t i = 0; i < k; i++)
            n += snprintf(line + n, sizeof line - (size_t)n, "A5");
        bc_can_frame f;
        const char *why = NULL;
        int valid = 0;
        for (size_t i = 0; i < sizeof ok / sizeof ok[0]; i++)
            valid |= k == ok[i] || k <= 8;
        assert_int_equal(bc_candump_parse_line(line, strlen(line), &f, &why), valid ? 0 : -EINVAL);
        assert_int_equal(bc_canfd_len_valid(k), valid);
        if (!valid)
            assert_non_null(strstr(why, "CAN FD data length"));
    }
}

static void remote_frames_with_and_without_dlc(void **state)
{
    (void)state;
    bc_can_frame f = parse_ok("(1436509052.251000) can0 123#R");
    assert_int_equal(f.can_id, 0x123u | BC_CAN_RTR_FLAG);
    assert_int_equal(f.len, 0);
    f = parse_ok("(1436509052.251000) can0 123#R5");
    assert_int_equal(f.len, 5);
    f = parse_ok("(1436509052.251000) can0 1F334455#r0");
    assert_int_equal(f.can_id, 0x1F334455u | BC_CAN_EFF_FLAG | BC_CAN_RTR_FLAG);
    assert_int_equal(f.len, 0);
    /* can-utils 2021+: raw DLC 9..F behind a DLC of 8 */
    f = parse_ok("(1436509052.251000) can0 123#R8_C");
    assert_int_equal(f.len, 8);
    assert_int_equal(f.len8_dlc, 12);
}

static void error_frame_keeps_err_flag_and_no_eff(void **state)
{
    (void)state;
    /* a bus-off error frame as candump -l writes it (CAN_ERR_BUSOFF 0x40) */
    bc_can_frame f = parse_ok("(1436509052.252000) can0 20000040#0000000000000000");
    assert_int_equal(f.can_id, BC_CAN_ERR_FLAG | 0x40u);
    assert_int_equal(f.len, 8);
}

static void classic_raw_dlc_separators_lower_case_and_padding(void **state)
{
    (void)state;
    bc_can_frame f = parse_ok("(1.000000) can0 123#0011223344556677_F");
    assert_int_equal(f.len8_dlc, 15);
    f = parse_ok("(1.000000) can0 123#de.ad.be.ef"); /* canplayer's '.' separator, lower case */
    assert_int_equal(f.len, 4);
    assert_int_equal(f.data[3], 0xEF);
    /* candump right-aligns interface names to the longest one given */
    f = parse_ok("(1.000000)   can0 7FF#");
    assert_string_equal(f.iface, "can0");
    assert_int_equal(f.can_id, 0x7FF);
    /* candump -x appends R (received) or T (transmitted); CR LF is fine */
    f = parse_ok("(1.000000) can0 123#11 T\r\n");
    assert_int_equal(f.dir, 'T');
    f = parse_ok("(1.000000) can0 123#11 R\n");
    assert_int_equal(f.dir, 'R');
}

typedef struct bad_line {
    const char *line;
    const char *reason; /* substring of the reason */
} bad_line;

static void malformed_lines_are_rejected_with_their_reason(void **state)
{
    (void)state;
    static const bad_line bad[] = {
        {"(1436509052.249713) can0 123#DEADBEEG", "bad hex digit in data"},
        {"(1436509052.249713) can0 12G#00", "bad hex digit in CAN id"},
        {"(1436509052.249713) can0 123#DEADBEE", "odd number of hex digits"},
        {"(1436509052.249713) can0 123#001122334455667788", "more than 8 data bytes"},
        {"(1.000000) can0 123##0" /* + 65 bytes below */, NULL},
        {"(1436509052.24971) can0 123#00", "exactly 6 decimals"},
        {"(1436509052.2497130) can0 123#00", "exactly 6 decimals"},
        {"(1436509052) can0 123#00", "expected '.'"},
        {"(abc.249713) can0 123#00", "expected decimal seconds"},
        {"1436509052.249713 can0 123#00", "expected '('"},
        {"(1436509052.249713 can0 123#00", "expected ')'"},
        {"(-1.000000) can0 123#00", "expected decimal seconds"},
        {"(9223372036854.000000) can0 123#00", "seconds out of range"},
        {"(1436509052.249713) 123#DEADBEEF", "missing interface name"},
        {"(1436509052.249713)", "missing interface name and frame"},
        {"(1436509052.249713)can0 123#00", "expected a space"},
        {"(1436509052.249713) can0", "missing frame"},
        {"(1.000000) a_very_long_ifname0 123#00", "longer than 15"},
        {"(1.000000) can0 1234#00", "3 hex digits (11-bit) or 8"},
        {"(1.000000) can0 800#00", "11-bit CAN id above 7FF"},
        {"(1.000000) can0 5FFFFFFF#00", "29-bit CAN id above 1FFFFFFF"},
        {"(1.000000) can0 A0000001#00", "bad error frame id"},
        {"(1.000000) can0 123", "expected ID#DATA"},
        {"(1.000000) can0 123#00 extra", "unexpected text after the frame"},
        {"(1.000000) can0 123#R9", "remote frame DLC above 8"},
        {"(1.000000) can0 123#R5_C", "only allowed after a length of 8"},
        {"(1.000000) can0 123#RX", "expected R or R0..R8"},
        {"(1.000000) can0 123#R55", "unexpected characters after the remote"},
        {"(1.000000) can0 123#0011_9", "only allowed after a length of 8"},
        {"(1.000000) can0 123#0011223344556677_8", "expected one hex digit 9..F"},
        {"(1.000000) can0 20000001#R", "error frame cannot be a remote"},
        {"(1.000000) can0 20000001##0", "not CAN FD"},
        {"(1.000000) can0 123##", "flags hex digit"},
        {"(1.000000) can0 123###00", "CAN XL"},
        {"(1.000000) can0 123##1ABC", "odd number"},
        {"(1.000000) can0 123#00.", "'.' not followed"},
        {"", "empty line"},
        {"   \r\n", "empty line"},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        char line[256];
        const char *want = bad[i].reason;
        snprintf(line, sizeof line, "%s", bad[i].line);
        if (!want) { /* CAN FD with 65 bytes */
            for (int k = 0; k < 65; k++)
                strcat(line, "00");
            want = "more than 64 data bytes";
        }
        bc_can_frame f, before;
        memset(&f, 0x5A, sizeof f);
        before = f;
        const char *why = NULL;
        int rc = bc_candump_parse_line(line, strlen(line), &f, &why);
        if (rc != -EINVAL || !why || !strstr(why, want))
            print_error("'%s': rc %d, reason '%s', expected '%s'\n", line, rc, why ? why : "",
                        want);
        assert_int_equal(rc, -EINVAL);
        assert_non_null(strstr(why, want));
        assert_memory_equal(&f, &before, sizeof f); /* untouched on failure */
    }
    /* a NUL inside the line */
    static const char nul[] = "(1.000000) can0 123#00\0"
                              "11";
    bc_can_frame f;
    const char *why = NULL;
    assert_int_equal(bc_candump_parse_line(nul, sizeof nul - 1, &f, &why), -EINVAL);
    assert_string_equal(why, "NUL byte in line");
}

static void timestamp_limits_are_exact(void **state)
{
    (void)state;
    /* the largest accepted second count: INT64_MAX / 10^6 - 1 */
    bc_can_frame f = parse_ok("(9223372036853.999999) can0 123#");
    assert_true(f.t_us == INT64_C(9223372036853999999));
    f = parse_ok("(0.000001) can0 123#");
    assert_true(f.t_us == 1);
    /* 2^53 + 1 microseconds is not a double, but is an int64 */
    f = parse_ok("(9007199254.740993) can0 123#");
    assert_true(f.t_us == INT64_C(9007199254740993));
}

static void format_writes_what_candump_writes(void **state)
{
    (void)state;
    static const char *const lines[] = {
        "(1436509052.249713) can0 123#DEADBEEF",
        "(1436509052.250021) can0 1F334455#1122334455667788",
        "(1436509052.250500) can0 123##1DEADBEEF",
        "(1436509052.251000) can0 123#R",
        "(1436509052.251000) can0 123#R5",
        "(1436509052.251000) can0 123#R8_C",
        "(1436509052.252000) can0 20000040#0000000000000000",
        "(0000000000.000000) vcan0 000#",
        "(0000000001.000001) can1 0000007B#1122334455667788_9",
        "(1436509052.249713) can0 123#11 R",
        "(1436509052.249713) slcan0 7FF##0",
    };
    for (size_t i = 0; i < sizeof lines / sizeof lines[0]; i++) {
        bc_can_frame f = parse_ok(lines[i]);
        char buf[BC_CANDUMP_LINE_MAX + 1];
        int n = bc_candump_format_line(&f, buf, sizeof buf);
        assert_int_equal(n, (int)strlen(lines[i]));
        assert_string_equal(buf, lines[i]);
    }
}

/* candump pads seconds to 10 digits and writes upper-case hex without
 * separators; a longer second count is written in full. */
static void format_pads_seconds_and_uppercases(void **state)
{
    (void)state;
    static const char want[] = "(0000000012.000500) can0 1AB#FF0A";
    bc_can_frame f = parse_ok("(12.000500)  can0 1ab#ff.0a");
    char buf[BC_CANDUMP_LINE_MAX + 1];
    assert_int_equal(bc_candump_format_line(&f, buf, sizeof buf), (int)strlen(want));
    assert_string_equal(buf, want);
    f = parse_ok("(99999999999.000000) can0 1AB#");
    assert_int_equal(bc_candump_format_line(&f, buf, sizeof buf), 30);
    assert_string_equal(buf, "(99999999999.000000) can0 1AB#");
}

static void format_rejects_frames_parse_cannot_produce(void **state)
{
    (void)state;
    bc_can_frame good = parse_ok("(1.000000) can0 123#00");
    bc_can_frame f;
    char buf[BC_CANDUMP_LINE_MAX + 1] = "untouched";
#define EXPECT_EINVAL(mutation)                                                                    \
    do {                                                                                           \
        f = good;                                                                                  \
        mutation;                                                                                  \
        assert_int_equal(bc_candump_format_line(&f, buf, sizeof buf), -EINVAL);                    \
        assert_string_equal(buf, "untouched");                                                     \
    } while (0)
    EXPECT_EINVAL(f.t_us = -1);
    EXPECT_EINVAL(f.iface[0] = '\0');
    EXPECT_EINVAL(memcpy(f.iface, "can 0", 6));
    EXPECT_EINVAL(memset(f.iface, 'x', sizeof f.iface));
    EXPECT_EINVAL(f.can_id = 0x800);
    EXPECT_EINVAL(f.can_id = BC_CAN_EFF_FLAG | 0x20000000u);
    EXPECT_EINVAL(f.can_id = BC_CAN_ERR_FLAG | BC_CAN_RTR_FLAG);
    EXPECT_EINVAL(f.len = 9);
    EXPECT_EINVAL((f.is_fd = 1, f.len = 13));
    EXPECT_EINVAL((f.is_fd = 1, f.can_id |= BC_CAN_RTR_FLAG));
    EXPECT_EINVAL(f.fd_flags = 1);
    EXPECT_EINVAL(f.len8_dlc = 9); /* len is 1 */
    EXPECT_EINVAL((f.len = 8, f.len8_dlc = 8));
    EXPECT_EINVAL(f.dir = 'X');
    EXPECT_EINVAL(f.is_fd = 2);
#undef EXPECT_EINVAL
    /* "(0000000001.000000) can0 123#00" is 31 characters and a NUL */
    assert_int_equal(bc_candump_format_line(&good, buf, 10), -ENOBUFS);
    assert_string_equal(buf, "untouched");
    assert_int_equal(bc_candump_format_line(&good, buf, 31), -ENOBUFS);
    assert_int_equal(bc_candump_format_line(&good, buf, 32), 31);
}

/* Deterministic frames of every kind (64-bit LCG, Knuth MMIX constants). */
static uint64_t lcg(uint64_t *s)
{
    *s = *s * 6364136223846793005u + 1442695040888963407u;
    return *s >> 33;
}

static bc_can_frame random_frame(uint64_t *s)
{
    static const uint8_t fd_len[] = {0, 1, 5, 8, 12, 16, 20, 24, 32, 48, 64};
    bc_can_frame f;
    memset(&f, 0, sizeof f);
    uint64_t hi = lcg(s), lo = lcg(s);
    f.t_us = (int64_t)((hi << 32 | lo) % UINT64_C(9223372036853999999));
    snprintf(f.iface, sizeof f.iface, "%s%u", lcg(s) & 1 ? "can" : "vcan_long_name",
             (unsigned)(lcg(s) % 10));
    unsigned kind = (unsigned)(lcg(s) % 5);
    f.can_id = (uint32_t)lcg(s);
    if (kind == 0) { /* classic SFF, maybe remote */
        f.can_id &= BC_CAN_SFF_MASK;
    } else if (kind == 1) {
        f.can_id = (f.can_id & BC_CAN_EFF_MASK) | BC_CAN_EFF_FLAG;
    } else if (kind == 2) {
        f.can_id = (f.can_id & BC_CAN_ERR_MASK) | BC_CAN_ERR_FLAG;
    } else {
        f.can_id = lcg(s) & 1 ? (f.can_id & BC_CAN_EFF_MASK) | BC_CAN_EFF_FLAG
                              : f.can_id & BC_CAN_SFF_MASK;
        f.is_fd = 1;
        f.fd_flags = (uint8_t)(lcg(s) & 0xF);
    }
    f.len = f.is_fd ? fd_len[lcg(s) % sizeof fd_len] : (uint8_t)(lcg(s) % 9);
    if (kind <= 1 && lcg(s) % 4 == 0) {
        f.can_id |= BC_CAN_RTR_FLAG;
    } else {
        for (size_t i = 0; i < f.len; i++)
            f.data[i] = (uint8_t)lcg(s);
    }
    if (!f.is_fd && f.len == 8 && lcg(s) % 3 == 0)
        f.len8_dlc = (uint8_t)(9 + lcg(s) % 7);
    f.dir = "\0RT"[lcg(s) % 3];
    return f;
}

static void parse_of_format_gives_the_frame_back(void **state)
{
    (void)state;
    uint64_t seed = 42;
    for (int i = 0; i < 5000; i++) {
        bc_can_frame f = random_frame(&seed), g;
        char buf[BC_CANDUMP_LINE_MAX + 1];
        int n = bc_candump_format_line(&f, buf, sizeof buf);
        if (n < 0)
            print_error("frame %d id %08X len %u fd %u\n", i, f.can_id, f.len, f.is_fd);
        assert_true(n > 0 && n <= BC_CANDUMP_LINE_MAX);
        const char *why = NULL;
        int rc = bc_candump_parse_line(buf, (size_t)n, &g, &why);
        if (rc)
            print_error("'%s': %s\n", buf, why);
        assert_int_equal(rc, 0);
        assert_memory_equal(&f, &g, sizeof f); /* both fully zeroed before filling */
    }
}

static void reader_counts_rejects_and_goes_on(void **state)
{
    (void)state;
    static const char log[] = "(1436509052.249713) can0 123#DEADBEEF\n"
                              "\n"
                              "# a comment\n"
                              "(1436509052.249714) can0 123#DEADBEE\n"
                              "(1436509052.249715) can0 124#00\r\n"
                              "garbage\x01\n"
                              "(1436509052.249716) can0 125#R"; /* no final newline */
    bc_candump_reader r;
    bc_can_frame f;
    bc_candump_reader_init_mem(&r, log, sizeof log - 1, "run.log");
    assert_int_equal(bc_candump_reader_next(&r, &f), 1);
    assert_int_equal(f.can_id, 0x123);
    assert_int_equal(bc_candump_reader_next(&r, &f), -EINVAL);
    assert_string_equal(r.err, "run.log:4: odd number of hex digits in data: "
                               "\"(1436509052.249714) can0 123#DEADBEE\"");
    assert_int_equal(bc_candump_reader_next(&r, &f), 1);
    assert_int_equal(f.can_id, 0x124);
    assert_int_equal(r.line, 5);
    assert_int_equal(bc_candump_reader_next(&r, &f), -EINVAL);
    assert_string_equal(r.err, "run.log:6: expected '(' and a timestamp (seconds.microseconds) at "
                               "the start of the line: \"garbage?\"");
    assert_int_equal(bc_candump_reader_next(&r, &f), 1);
    assert_int_equal(f.can_id, 0x125 | BC_CAN_RTR_FLAG);
    assert_int_equal(bc_candump_reader_next(&r, &f), 0);
    assert_int_equal(bc_candump_reader_next(&r, &f), 0);
    assert_int_equal(r.n_frames, 3);
    assert_int_equal(r.n_rejected, 2);
    assert_int_equal(r.n_skipped, 2);
    assert_int_equal(r.line, 7);
}

static void file_reader_skips_overlong_lines_and_keeps_line_numbers(void **state)
{
    (void)state;
    FILE *fp = tmpfile();
    assert_non_null(fp);
    fputs("(1.000000) can0 001#01\n(2.000000) can0 002#", fp);
    for (int i = 0; i < 300; i++)
        fputs("00", fp);
    fputs("\n(3.000000) can0 003#03\n", fp);
    rewind(fp);
    bc_candump_reader r;
    bc_can_frame f;
    bc_candump_reader_init_file(&r, fp, "long.log");
    assert_int_equal(bc_candump_reader_next(&r, &f), 1);
    assert_int_equal(bc_candump_reader_next(&r, &f), -EINVAL);
    assert_non_null(strstr(r.err, "long.log:2: line longer than 511 characters"));
    assert_int_equal(bc_candump_reader_next(&r, &f), 1);
    assert_int_equal(f.can_id, 3);
    assert_true(f.t_us == 3000000);
    assert_int_equal(r.line, 3);
    assert_int_equal(bc_candump_reader_next(&r, &f), 0);
    assert_int_equal(r.n_rejected, 1);
    fclose(fp);
}

/* A line without end (/dev/zero, a binary file) is read in pieces of
 * BC_CANDUMP_LINE_CUT bytes, each rejected, so the reader returns and the
 * input advances: 2.5 pieces of NUL bytes are 3 rejected "lines". */
static void endless_line_is_cut_into_rejected_pieces(void **state)
{
    (void)state;
    FILE *fp = tmpfile();
    assert_non_null(fp);
    for (size_t i = 0; i < BC_CANDUMP_LINE_CUT * 5 / 2; i++)
        fputc('\0', fp);
    rewind(fp);
    bc_candump_reader r;
    bc_can_frame f;
    bc_candump_reader_init_file(&r, fp, "zero");
    for (int i = 0; i < 3; i++)
        assert_int_equal(bc_candump_reader_next(&r, &f), -EINVAL);
    assert_int_equal(bc_candump_reader_next(&r, &f), 0);
    assert_int_equal(r.n_rejected, 3);
    fclose(fp);
}

static void shipped_seed_logs_parse_without_rejects(void **state)
{
    (void)state;
    static const char *const files[] = {"classic.log", "fd.log", "remote-error.log"};
    for (size_t i = 0; i < sizeof files / sizeof files[0]; i++) {
        char path[512];
        snprintf(path, sizeof path, "%s/tests/data/candump/%s", BC_SOURCE_DIR, files[i]);
        FILE *fp = fopen(path, "r");
        assert_non_null(fp);
        bc_candump_reader r;
        bc_can_frame f;
        int rc;
        bc_candump_reader_init_file(&r, fp, path);
        while ((rc = bc_candump_reader_next(&r, &f)) != 0) {
            if (rc < 0)
                print_error("%s\n", r.err);
            assert_int_equal(rc, 1);
            /* every line is canonical: formatting gives it back */
            char buf[BC_CANDUMP_LINE_MAX + 1];
            assert_true(bc_candump_format_line(&f, buf, sizeof buf) > 0);
            assert_string_equal(buf, r.buf);
        }
        assert_true(r.n_frames >= 4);
        fclose(fp);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(classic_11bit_line_gives_id_data_and_exact_microseconds),
        cmocka_unit_test(endless_line_is_cut_into_rejected_pieces),
        cmocka_unit_test(extended_29bit_line_sets_eff_flag),
        cmocka_unit_test(fd_line_reads_flags_nibble_then_data),
        cmocka_unit_test(fd_accepts_only_can_fd_lengths),
        cmocka_unit_test(remote_frames_with_and_without_dlc),
        cmocka_unit_test(error_frame_keeps_err_flag_and_no_eff),
        cmocka_unit_test(classic_raw_dlc_separators_lower_case_and_padding),
        cmocka_unit_test(malformed_lines_are_rejected_with_their_reason),
        cmocka_unit_test(timestamp_limits_are_exact),
        cmocka_unit_test(format_writes_what_candump_writes),
        cmocka_unit_test(format_pads_seconds_and_uppercases),
        cmocka_unit_test(format_rejects_frames_parse_cannot_produce),
        cmocka_unit_test(parse_of_format_gives_the_frame_back),
        cmocka_unit_test(reader_counts_rejects_and_goes_on),
        cmocka_unit_test(file_reader_skips_overlong_lines_and_keeps_line_numbers),
        cmocka_unit_test(shipped_seed_logs_parse_without_rejects),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
