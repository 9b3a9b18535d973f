/* CAN logs in the can-utils format written by `candump -l` and read by
 * `canplayer` (docs/formats.md section 2), one frame per line:
 *
 *   (1436509052.249713) can0 123#DEADBEEF          classic, 11-bit id
 *   (1436509052.250021) can0 1F334455#1122334455667788   classic, 29-bit id
 *   (1436509052.250500) can0 123##1DEADBEEF        CAN FD, flags nibble first
 *   (1436509052.251000) can0 123#R                 remote frame, DLC 0
 *   (1436509052.251000) can0 123#R5                remote frame, DLC 5
 *   (1436509052.252000) can0 20000080#0000000000000000   error frame
 *
 * What is accepted (docs/can.md has the reasoning):
 * - timestamp "(S.UUUUUU)": decimal seconds (any number of digits, candump
 *   pads to 10) and exactly 6 decimals; kept as integer microseconds;
 * - interface: 1..15 characters without white space (IFNAMSIZ - 1), after
 *   one or more spaces (candump right-aligns names to the longest one);
 * - id: 3 hex digits (<= 7FF) or 8 hex digits (<= 1FFFFFFF, or an error
 *   frame: 0x20000000 set, error class in the low 29 bits);
 * - classic data: 0..8 bytes as pairs of hex digits (either case), an
 *   optional '.' between bytes (canplayer's separator); after exactly 8
 *   bytes an optional "_X" raw DLC 9..F (can-utils 2021+, len8_dlc);
 * - remote frames: "R", "R0".."R8" (the DLC; can-utils writes "R" for DLC
 *   0), "R8_X" raw DLC; 'r' too;
 * - CAN FD: "##F" flags nibble then 0..64 bytes whose count is a CAN FD
 *   length (0..8, 12, 16, 20, 24, 32, 48, 64);
 * - after the frame: optional " R" or " T" (candump -x: received or
 *   transmitted), then only white space. CAN XL frames are rejected.
 */
#ifndef BC_IO_CANDUMP_H
#define BC_IO_CANDUMP_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

/* The Linux <linux/can.h> conventions, restated so that lib/ does not need
 * kernel headers. */
#define BC_CAN_EFF_FLAG 0x80000000u /* 29-bit (extended) id */
#define BC_CAN_RTR_FLAG 0x40000000u /* remote transmission request */
#define BC_CAN_ERR_FLAG 0x20000000u /* error frame */
#define BC_CAN_SFF_MASK 0x000007FFu
#define BC_CAN_EFF_MASK 0x1FFFFFFFu
#define BC_CAN_ERR_MASK 0x1FFFFFFFu
#define BC_CANFD_BRS 0x01u /* bit rate switch */
#define BC_CANFD_ESI 0x02u /* error state indicator */
#define BC_CANFD_FDF 0x04u /* FD frame (set by Linux >= 6.1) */
#define BC_CAN_MAX_DLEN 8
#define BC_CANFD_MAX_DLEN 64
#define BC_CAN_IFNAME_MAX 16 /* IFNAMSIZ, with the terminating NUL */

/* Longest line bc_candump_format_line writes is 180 bytes without the NUL:
 * "(" 13 digits "." 6 digits ") " 15 " " 8 "##" 1 128 " T". */
#define BC_CANDUMP_LINE_MAX 192
/* Longest line the reader accepts (longer ones are rejected). */
#define BC_CANDUMP_READ_MAX 511
/* a longer line without '\n' is read (and rejected) in pieces of this size */
#define BC_CANDUMP_LINE_CUT 65536
#define BC_CANDUMP_ERR_MAX 256

typedef struct bc_can_frame {
    int64_t t_us;                    /* timestamp, microseconds (candump: since the Unix epoch) */
    char iface[BC_CAN_IFNAME_MAX];   /* NUL-terminated, 1..15 chars, no white space */
    uint32_t can_id;                 /* id | BC_CAN_EFF/RTR/ERR_FLAG */
    uint8_t is_fd;                   /* 1: CAN FD frame ("##") */
    uint8_t fd_flags;                /* CAN FD flags nibble (BRS, ESI, FDF), 0 for classic */
    uint8_t len;                     /* data bytes: 0..8 classic (the DLC for remote), 0..64 FD */
    uint8_t len8_dlc;                /* classic, len 8 only: raw DLC 9..15, else 0 */
    char dir;                        /* 'R' or 'T' from candump -x, else 0 */
    uint8_t data[BC_CANFD_MAX_DLEN]; /* bytes past len are 0 */
} bc_can_frame;

/* Parse one log line (len bytes, a trailing "\n" or "\r\n" allowed, no NUL
 * needed). Returns 0 and fills *ret (every byte: unused data and iface bytes
 * are 0, so frames compare with memcmp), or -EINVAL and sets *ret_reason to
 * a static string saying what is wrong and what was expected (ret_reason
 * may be NULL); *ret is then untouched. Blank and '#' comment lines are
 * -EINVAL here; the reader skips them. */
int bc_candump_parse_line(const char *line, size_t len, bc_can_frame *ret, const char **ret_reason);

/* Write f as candump -l writes it, without the newline: "(SSSSSSSSSS.UUUUUU)
 * IFACE FRAME[ DIR]", upper-case hex, no separators. Returns the length
 * written (< n, NUL-terminated), -EINVAL if f is not a frame parse could
 * have produced (negative time, empty interface name or one with white
 * space, id/flag/length combination), or -ENOBUFS if n is too small
 * (BC_CANDUMP_LINE_MAX + 1 always suffices); buf is untouched on failure.
 * For every frame it accepts, parse(format(f)) gives f back field for field
 * (the data bytes of a data frame up to len; a remote frame has none); for
 * a frame that came from parse, byte for byte. */
int bc_candump_format_line(const bc_can_frame *f, char *buf, size_t n);

/* Streaming reader over a FILE* or a memory buffer. It never stops at a bad
 * line: each one is reported once, counted, and the next call goes on. */
typedef struct bc_candump_reader {
    FILE *fp;        /* source, or NULL for memory */
    const char *mem; /* memory source */
    size_t mem_len, mem_pos;
    const char *name;                  /* the file in messages */
    uint64_t line;                     /* number of the last line read, 1-based */
    uint64_t n_frames;                 /* lines returned as frames */
    uint64_t n_rejected;               /* lines that could not be parsed */
    uint64_t n_skipped;                /* blank and '#' comment lines */
    char err[BC_CANDUMP_ERR_MAX];      /* last "file:line: reason" */
    char buf[BC_CANDUMP_READ_MAX + 2]; /* the last line read, without its '\n', NUL-ended */
} bc_candump_reader;

/* Read from an open stream (not closed by the reader); name is kept by
 * pointer and must outlive the reader. */
void bc_candump_reader_init_file(bc_candump_reader *r, FILE *fp, const char *name);
/* Read from len bytes of memory, which must outlive the reader. */
void bc_candump_reader_init_mem(bc_candump_reader *r, const char *data, size_t len,
                                const char *name);

/* Next frame. Returns 1 and fills *ret; 0 at the end of the input; -EINVAL
 * for a line that is not a frame (r->err holds "file:line: reason",
 * r->n_rejected is counted, *ret untouched; call again to go on); -EIO on a
 * read error of the stream. */
int bc_candump_reader_next(bc_candump_reader *r, bc_can_frame *ret);

/* 1 if len is a valid CAN FD data length (0..8, 12, 16, 20, 24, 32, 48, 64). */
int bc_canfd_len_valid(size_t len);

#endif
