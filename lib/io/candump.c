/* can-utils candump log lines (docs/formats.md section 2). The grammar is the one
 * of can-utils lib.c parse_canframe() and of candump.c's log output, made
 * strict where can-utils is lax (it ignores what follows 8 data bytes, takes
 * 3 hex digits up to FFF and lets an 8-digit id set the RTR bit): a replay
 * must never turn a damaged line into a different frame. The timestamp is
 * read digit by digit into integer microseconds, never through a double, so
 * a log replays to the exact microsecond. */
#include "io/candump.h"

#include <errno.h>
#include <inttypes.h>
#include <stdio.h>
#include <string.h>

#define US_PER_S INT64_C(1000000)

static int hexval(char c)
{
    if (c >= '0' && c <= '9')
        return c - '0';
    if (c >= 'A' && c <= 'F')
        return c - 'A' + 10;
    if (c >= 'a' && c <= 'f')
        return c - 'a' + 10;
    return -1;
}

static int is_space(char c)
{
    return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f';
}

int bc_canfd_len_valid(size_t len)
{
    return len <= 8 || len == 12 || len == 16 || len == 20 || len == 24 || len == 32 || len == 48 ||
           len == 64;
}

/* "(S.UUUUUU)" at s[0..n); *pos is left after ')'. */
static const char *parse_timestamp(const char *s, size_t n, size_t *pos, int64_t *t_us)
{
    size_t i = 1, nd = 0;
    int64_t sec = 0, usec = 0;
    if (n == 0 || s[0] != '(')
        return "expected '(' and a timestamp (seconds.microseconds) at the start of the line";
    for (; i < n && s[i] >= '0' && s[i] <= '9'; i++, nd++) {
        sec = sec * 10 + (s[i] - '0'); /* sec stays below 2^63 / 10 */
        if (sec > INT64_MAX / US_PER_S - 1)
            return "bad timestamp: seconds out of range (more than 9223372036853)";
    }
    if (nd == 0)
        return "bad timestamp: expected decimal seconds after '('";
    if (i >= n || s[i] != '.')
        return "bad timestamp: expected '.' and 6 decimals after the seconds";
    i++;
    for (nd = 0; i < n && s[i] >= '0' && s[i] <= '9'; i++, nd++) {
        if (nd < 6)
            usec = usec * 10 + (s[i] - '0');
    }
    if (nd != 6)
        return "bad timestamp: expected exactly 6 decimals (microseconds)";
    if (i >= n || s[i] != ')')
        return "bad timestamp: expected ')' after the microseconds";
    *pos = i + 1;
    *t_us = sec * US_PER_S + usec;
    return NULL;
}

/* The id before '#': 3 or 8 hex digits. */
static const char *parse_id(const char *s, size_t nd, uint32_t *can_id)
{
    uint32_t v = 0;
    if (nd != 3 && nd != 8)
        return "bad CAN id: expected 3 hex digits (11-bit) or 8 (29-bit) before '#'";
    for (size_t i = 0; i < nd; i++) {
        int h = hexval(s[i]);
        if (h < 0)
            return "bad hex digit in CAN id";
        v = (v << 4) | (uint32_t)h;
    }
    if (nd == 3) {
        if (v > BC_CAN_SFF_MASK)
            return "11-bit CAN id above 7FF";
        *can_id = v;
    } else if (v & BC_CAN_ERR_FLAG) {
        if (v & (BC_CAN_EFF_FLAG | BC_CAN_RTR_FLAG))
            return "bad error frame id: bits 31 and 30 must be 0 (error class in bits 0..28)";
        *can_id = v;
    } else {
        if (v > BC_CAN_EFF_MASK)
            return "29-bit CAN id above 1FFFFFFF";
        *can_id = v | BC_CAN_EFF_FLAG;
    }
    return NULL;
}

/* Optional "_X" raw DLC 9..F after 8 bytes. */
static const char *parse_raw_dlc(const char *s, size_t n, size_t *i, bc_can_frame *f)
{
    if (*i >= n || s[*i] != '_')
        return NULL;
    if (f->len != 8)
        return "raw DLC '_X' is only allowed after a length of 8";
    int h = *i + 1 < n ? hexval(s[*i + 1]) : -1;
    if (h < 9)
        return "bad raw DLC after '_': expected one hex digit 9..F";
    f->len8_dlc = (uint8_t)h;
    *i += 2;
    return NULL;
}

static const char *parse_remote(const char *s, size_t n, bc_can_frame *f)
{
    size_t i = 1; /* after 'R' */
    if (f->can_id & BC_CAN_ERR_FLAG)
        return "an error frame cannot be a remote frame";
    f->can_id |= BC_CAN_RTR_FLAG;
    if (i < n) {
        int h = hexval(s[i]);
        if (h < 0)
            return "bad remote frame: expected R or R0..R8 (the DLC)";
        if (h > 8)
            return "remote frame DLC above 8";
        f->len = (uint8_t)h;
        i++;
        const char *why = parse_raw_dlc(s, n, &i, f);
        if (why)
            return why;
    }
    if (i != n)
        return "unexpected characters after the remote frame DLC";
    return NULL;
}

/* Data bytes s[0..n), each an optional '.' then two hex digits. */
static const char *parse_data(const char *s, size_t n, bc_can_frame *f)
{
    size_t i = 0, max = f->is_fd ? BC_CANFD_MAX_DLEN : BC_CAN_MAX_DLEN;
    size_t len = 0;
    while (i < n) {
        if (s[i] == '_' && !f->is_fd)
            break;
        if (s[i] == '.' && ++i >= n)
            return "'.' not followed by a data byte";
        int hi = hexval(s[i]);
        if (hi < 0)
            return "bad hex digit in data";
        if (i + 1 >= n)
            return "odd number of hex digits in data";
        int lo = hexval(s[i + 1]);
        if (lo < 0)
            return "bad hex digit in data";
        if (len == max)
            return f->is_fd ? "more than 64 data bytes in a CAN FD frame"
                            : "more than 8 data bytes in a classic CAN frame";
        f->data[len++] = (uint8_t)(hi << 4 | lo);
        i += 2;
    }
    f->len = (uint8_t)len;
    if (f->is_fd && !bc_canfd_len_valid(len))
        return "CAN FD data length is not one of 0..8, 12, 16, 20, 24, 32, 48, 64 bytes";
    if (!f->is_fd) {
        const char *why = parse_raw_dlc(s, n, &i, f);
        if (why)
            return why;
        if (i != n)
            return "unexpected characters after the data";
    }
    return NULL;
}

/* The frame token "ID#DATA", "ID#R..", "ID##F...". */
static const char *parse_frame(const char *s, size_t n, bc_can_frame *f)
{
    const char *hash = memchr(s, '#', n);
    if (!hash)
        return "bad frame: expected ID#DATA";
    size_t nd = (size_t)(hash - s), i = nd + 1;
    const char *why = parse_id(s, nd, &f->can_id);
    if (why)
        return why;
    if (i < n && (s[i] == 'R' || s[i] == 'r'))
        return parse_remote(s + i, n - i, f);
    if (i < n && s[i] == '#') {
        if (i + 1 < n && s[i + 1] == '#')
            return "CAN XL frames are not supported";
        if (f->can_id & BC_CAN_ERR_FLAG)
            return "an error frame is a classic CAN frame, not CAN FD";
        int h = i + 1 < n ? hexval(s[i + 1]) : -1;
        if (h < 0)
            return "expected the CAN FD flags hex digit after '##'";
        f->is_fd = 1;
        f->fd_flags = (uint8_t)h;
        i += 2;
    }
    return parse_data(s + i, n - i, f);
}

/* After the frame: optional " R" / " T" (candump -x), white space. */
static const char *parse_tail(const char *s, size_t n, size_t i, bc_can_frame *f)
{
    while (i < n && is_space(s[i]))
        i++;
    if (i < n && (s[i] == 'R' || s[i] == 'T') && (i + 1 == n || is_space(s[i + 1]))) {
        f->dir = s[i];
        i++;
    }
    while (i < n && is_space(s[i]))
        i++;
    return i == n ? NULL : "unexpected text after the frame (only R or T may follow)";
}

static const char *parse(const char *s, size_t n, bc_can_frame *f)
{
    size_t i = 0, tok;
    if (memchr(s, '\0', n))
        return "NUL byte in line";
    while (n > 0 && (s[n - 1] == '\n' || s[n - 1] == '\r'))
        n--;
    size_t first = 0;
    while (first < n && is_space(s[first]))
        first++;
    if (first == n)
        return "empty line";
    const char *why = parse_timestamp(s, n, &i, &f->t_us);
    if (why)
        return why;
    if (i >= n)
        return "missing interface name and frame after the timestamp";
    if (!is_space(s[i]))
        return "expected a space and the interface name after the timestamp";
    while (i < n && is_space(s[i]))
        i++;
    for (tok = i; i < n && !is_space(s[i]); i++)
        ;
    if (tok == i)
        return "missing interface name and frame after the timestamp";
    if (memchr(s + tok, '#', i - tok)) {
        size_t j = i;
        while (j < n && is_space(s[j]))
            j++;
        if (j == n)
            return "missing interface name before the frame";
    }
    if (i - tok >= BC_CAN_IFNAME_MAX)
        return "interface name longer than 15 characters";
    memcpy(f->iface, s + tok, i - tok);
    while (i < n && is_space(s[i]))
        i++;
    for (tok = i; i < n && !is_space(s[i]); i++)
        ;
    if (tok == i)
        return "missing frame after the interface name";
    why = parse_frame(s + tok, i - tok, f);
    if (why)
        return why;
    return parse_tail(s, n, i, f);
}

int bc_candump_parse_line(const char *line, size_t len, bc_can_frame *ret, const char **ret_reason)
{
    bc_can_frame f;
    memset(&f, 0, sizeof f);
    const char *why = line ? parse(line, len, &f) : "no line";
    if (why) {
        if (ret_reason)
            *ret_reason = why;
        return -EINVAL;
    }
    memcpy(ret, &f, sizeof f);
    return 0;
}

static int iface_valid(const char *s)
{
    size_t n = 0;
    while (n < BC_CAN_IFNAME_MAX && s[n]) {
        if (is_space(s[n])) /* what the parser takes as the end of the name */
            return 0;
        n++;
    }
    return n > 0 && n < BC_CAN_IFNAME_MAX;
}

static int frame_valid(const bc_can_frame *f)
{
    uint32_t id = f->can_id;
    if (f->t_us < 0 || !iface_valid(f->iface) || f->is_fd > 1)
        return 0;
    if (f->dir != 0 && f->dir != 'R' && f->dir != 'T')
        return 0;
    if (id & BC_CAN_ERR_FLAG) {
        if (id & (BC_CAN_EFF_FLAG | BC_CAN_RTR_FLAG) || f->is_fd)
            return 0;
    } else if (id & BC_CAN_EFF_FLAG) {
        if ((id & ~(BC_CAN_EFF_FLAG | BC_CAN_RTR_FLAG)) > BC_CAN_EFF_MASK)
            return 0;
    } else if ((id & ~BC_CAN_RTR_FLAG) > BC_CAN_SFF_MASK) {
        return 0;
    }
    if (f->is_fd)
        return !(id & BC_CAN_RTR_FLAG) && f->fd_flags <= 0xF && f->len8_dlc == 0 &&
               f->len <= BC_CANFD_MAX_DLEN && bc_canfd_len_valid(f->len);
    if (f->fd_flags != 0 || f->len > BC_CAN_MAX_DLEN)
        return 0;
    return f->len8_dlc == 0 || (f->len == 8 && f->len8_dlc >= 9 && f->len8_dlc <= 15);
}

static size_t put_hex(char *p, uint32_t v, int digits)
{
    static const char hex[] = "0123456789ABCDEF";
    for (int k = digits - 1; k >= 0; k--)
        *p++ = hex[(v >> (4 * k)) & 0xF];
    return (size_t)digits;
}

int bc_candump_format_line(const bc_can_frame *f, char *buf, size_t n)
{
    char tmp[BC_CANDUMP_LINE_MAX + 1];
    if (!f || !frame_valid(f))
        return -EINVAL;
    int k = snprintf(tmp, sizeof tmp, "(%010" PRId64 ".%06" PRId64 ") %s ", f->t_us / US_PER_S,
                     f->t_us % US_PER_S, f->iface);
    if (k < 0 || (size_t)k >= sizeof tmp)
        return -EINVAL;
    size_t o = (size_t)k;
    uint32_t id = f->can_id;
    if (id & BC_CAN_ERR_FLAG)
        o += put_hex(tmp + o, id & (BC_CAN_ERR_MASK | BC_CAN_ERR_FLAG), 8);
    else if (id & BC_CAN_EFF_FLAG)
        o += put_hex(tmp + o, id & BC_CAN_EFF_MASK, 8);
    else
        o += put_hex(tmp + o, id & BC_CAN_SFF_MASK, 3);
    tmp[o++] = '#';
    if (id & BC_CAN_RTR_FLAG) {
        tmp[o++] = 'R';
        if (f->len)
            o += put_hex(tmp + o, f->len, 1);
    } else {
        if (f->is_fd) {
            tmp[o++] = '#';
            o += put_hex(tmp + o, f->fd_flags, 1);
        }
        for (size_t i = 0; i < f->len; i++)
            o += put_hex(tmp + o, f->data[i], 2);
    }
    if (f->len8_dlc) {
        tmp[o++] = '_';
        o += put_hex(tmp + o, f->len8_dlc, 1);
    }
    if (f->dir) {
        tmp[o++] = ' ';
        tmp[o++] = f->dir;
    }
    tmp[o] = '\0';
    if (o >= n)
        return -ENOBUFS;
    memcpy(buf, tmp, o + 1);
    return (int)o;
}

/* ---- streaming reader --------------------------------------------------- */

static void reader_init(bc_candump_reader *r, const char *name)
{
    memset(r, 0, sizeof *r);
    r->name = name ? name : "(candump)";
}

void bc_candump_reader_init_file(bc_candump_reader *r, FILE *fp, const char *name)
{
    reader_init(r, name);
    r->fp = fp;
}

void bc_candump_reader_init_mem(bc_candump_reader *r, const char *data, size_t len,
                                const char *name)
{
    reader_init(r, name);
    r->mem = data;
    r->mem_len = data ? len : 0;
}

/* One line into r->buf (at most BC_CANDUMP_READ_MAX bytes kept, the rest
 * dropped and *too_long set). 1 line, 0 end, -EIO. */
static int read_line(bc_candump_reader *r, size_t *n, int *too_long)
{
    *n = 0;
    *too_long = 0;
    if (!r->fp) {
        if (r->mem_pos >= r->mem_len)
            return 0;
        const char *s = r->mem + r->mem_pos;
        size_t avail = r->mem_len - r->mem_pos;
        const char *nl = memchr(s, '\n', avail);
        size_t len = nl ? (size_t)(nl - s) : avail;
        r->mem_pos += nl ? len + 1 : len;
        if (len > BC_CANDUMP_READ_MAX) {
            *too_long = 1;
            len = BC_CANDUMP_READ_MAX;
        }
        memcpy(r->buf, s, len);
        r->buf[len] = '\0';
        *n = len;
        return 1;
    }
    int c, any = 0;
    size_t taken = 0;
    while ((c = getc(r->fp)) != EOF) {
        any = 1;
        if (c == '\n')
            break;
        if (*n < BC_CANDUMP_READ_MAX)
            r->buf[(*n)++] = (char)c;
        else
            *too_long = 1;
        /* a "line" without end (/dev/zero, a binary file) is cut into
         * pieces, each rejected: the caller sees the input advance */
        if (++taken >= BC_CANDUMP_LINE_CUT)
            break;
    }
    if (c == EOF && ferror(r->fp))
        return -EIO;
    r->buf[*n] = '\0';
    return any;
}

/* "file:line: reason: "excerpt"" with the line's bytes made printable. */
static void reject(bc_candump_reader *r, const char *why, size_t n)
{
    char ex[64];
    size_t m = n < 48 ? n : 48, i;
    for (i = 0; i < m; i++) {
        unsigned char c = (unsigned char)r->buf[i];
        ex[i] = (c < ' ' || c >= 0x7f) ? '?' : (char)c;
    }
    ex[i] = '\0';
    snprintf(r->err, sizeof r->err, "%s:%" PRIu64 ": %s: \"%s\"%s", r->name, r->line, why, ex,
             n > m ? "..." : "");
    r->n_rejected++;
}

int bc_candump_reader_next(bc_candump_reader *r, bc_can_frame *ret)
{
    for (;;) {
        size_t n, i = 0;
        int too_long;
        int rc = read_line(r, &n, &too_long);
        if (rc < 0) {
            snprintf(r->err, sizeof r->err, "%s:%" PRIu64 ": read error", r->name, r->line + 1);
            return rc;
        }
        if (rc == 0)
            return 0;
        r->line++;
        if (too_long) {
            reject(r, "line longer than 511 characters (a candump line has at most 192)", n);
            return -EINVAL;
        }
        while (i < n && is_space(r->buf[i]))
            i++;
        if (i == n || r->buf[i] == '#') {
            r->n_skipped++;
            continue;
        }
        const char *why = NULL;
        if (bc_candump_parse_line(r->buf, n, ret, &why) < 0) {
            reject(r, why, n);
            return -EINVAL;
        }
        r->n_frames++;
        return 1;
    }
}
