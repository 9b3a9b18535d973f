/* CAN signal databases in the DBC format (docs/formats.md section 3), the subset
 * that Vector CANdb++ and cantools write:
 *
 *   VERSION "..."            kept
 *   NS_ : <indented names>   skipped
 *   BS_: [baudrate]          skipped
 *   BU_: <nodes>             skipped
 *   BO_ <id> <name>: <length> <sender>          kept (bit 31 of id: 29-bit)
 *    SG_ <name> [M|m<k>] : <start>|<length>@<0|1><+|-> (<factor>,<offset>)
 *        [<min>|<max>] "<unit>" <receivers>    kept
 *   SIG_VALTYPE_ <id> <signal> : <1|2>;        kept (float32 / float64)
 *   CM_, BA_DEF_, BA_DEF_DEF_, BA_, VAL_, VAL_TABLE_, BO_TX_BU_, EV_,
 *   SIG_GROUP_, ... up to their ';'          skipped (strings may span lines)
 *
 * Simple multiplexing (one multiplexor M, signals m<k>) is decoded.
 * Extended multiplexing (m<k>M, several M, SG_MUL_VAL_) is parsed; such a
 * message gets `unsupported` (the reason) and decoding it returns
 * -EOPNOTSUPP; the rest of the file is usable. The pseudo
 * message VECTOR__INDEPENDENT_SIG_MSG (CANdb++'s home for signals not in any
 * message) is read and dropped.
 *
 * Everything lives in the caller-owned bc_dbc after parsing: decoding and
 * encoding allocate nothing and take a few microseconds per frame. */
#ifndef BC_IO_DBC_H
#define BC_IO_DBC_H

#include <stddef.h>
#include <stdint.h>

#define BC_DBC_MAX_MESSAGES 64
#define BC_DBC_MAX_SIGNALS 64         /* per message */
#define BC_DBC_MAX_SIGNALS_TOTAL 1024 /* in one database */
#define BC_DBC_NAME_MAX 64            /* names, with the NUL: 63 characters */
#define BC_DBC_UNIT_MAX 32            /* units, with the NUL */
#define BC_DBC_MAX_BYTES 64           /* CAN FD */

typedef enum bc_dbc_value_type {
    BC_DBC_INTEGER = 0, /* two's complement or unsigned, per is_signed */
    BC_DBC_FLOAT32 = 1, /* SIG_VALTYPE_ 1: IEEE 754 single, length 32 */
    BC_DBC_FLOAT64 = 2, /* SIG_VALTYPE_ 2: IEEE 754 double, length 64 */
} bc_dbc_value_type;

typedef enum bc_dbc_mux {
    BC_DBC_PLAIN = 0,       /* always present */
    BC_DBC_MULTIPLEXOR = 1, /* "M" */
    BC_DBC_MULTIPLEXED = 2, /* "m<k>": present when the multiplexor's raw value is k */
} bc_dbc_mux;

typedef struct bc_dbc_signal {
    char name[BC_DBC_NAME_MAX];
    char unit[BC_DBC_UNIT_MAX];
    uint16_t start_bit;    /* DBC convention: Intel the LSB, Motorola the MSB */
    uint8_t length_bits;   /* 1..64 */
    uint8_t little_endian; /* 1: Intel "@1", 0: Motorola "@0" */
    uint8_t is_signed;     /* "-" */
    uint8_t value_type;    /* bc_dbc_value_type */
    uint8_t mux;           /* bc_dbc_mux */
    uint32_t mux_value;    /* k of "m<k>" */
    double factor, offset; /* physical = raw * factor + offset */
    double min, max;       /* "[min|max]" as written (0|0: not given) */
} bc_dbc_signal;

typedef struct bc_dbc_message {
    char name[BC_DBC_NAME_MAX];
    char sender[BC_DBC_NAME_MAX];
    uint32_t can_id;         /* Linux convention: 29-bit ids have BC_CAN_EFF_FLAG (bit 31) */
    uint8_t length;          /* bytes, 0..64 */
    uint8_t n_signals;       /* 0..BC_DBC_MAX_SIGNALS */
    int8_t mux_signal;       /* index of the multiplexor among the signals, -1 if none */
    const char *unsupported; /* NULL, or why decoding gives -EOPNOTSUPP (extended mux) */
    uint16_t first_signal;   /* index of signal 0 in bc_dbc.signals */
    uint32_t line;           /* line of the BO_ in the file */
} bc_dbc_message;

typedef struct bc_dbc {
    char version[BC_DBC_NAME_MAX];
    size_t n_messages;
    size_t n_signals;
    bc_dbc_message messages[BC_DBC_MAX_MESSAGES];
    bc_dbc_signal signals[BC_DBC_MAX_SIGNALS_TOTAL];
} bc_dbc;

/* Parse a DBC text of len bytes (no NUL needed; a UTF-8 BOM is skipped);
 * `name` stands for the file in messages. Returns 0 and fills *ret, or a
 * negative errno code and a one-line message "name:line: what was found,
 * what was expected" in err (errlen > 0), *ret untouched:
 * -EINVAL syntax or semantic error (signal outside its message, overlapping
 * signals, duplicate names or ids, factor 0, ...), -ENOSPC a capacity above
 * exceeded, -ENOMEM no memory for the scratch copy (the only allocation). */
int bc_dbc_parse(const char *text, size_t len, const char *name, bc_dbc *ret, char *err,
                 size_t errlen);

/* Same from a file; -ENOENT/-EACCES/-EIO if it cannot be read, -EFBIG above 16 MiB. */
int bc_dbc_read(const char *path, bc_dbc *ret, char *err, size_t errlen);

/* Lookups. 0 and *ret set, or -ENOENT (*ret untouched). can_id is in the
 * Linux convention; the RTR flag is ignored, error frames never match. */
int bc_dbc_message_find(const bc_dbc *db, uint32_t can_id, const bc_dbc_message **ret);
int bc_dbc_message_find_name(const bc_dbc *db, const char *name, const bc_dbc_message **ret);
int bc_dbc_signal_find(const bc_dbc *db, const bc_dbc_message *m, const char *name,
                       const bc_dbc_signal **ret);

/* Signal i (0..m->n_signals-1) of message m. */
static inline const bc_dbc_signal *bc_dbc_message_signal(const bc_dbc *db, const bc_dbc_message *m,
                                                         size_t i)
{
    return &db->signals[m->first_signal + i];
}

/* The raw bits of s in data (len bytes), right-aligned, not sign-extended.
 * -EMSGSIZE if the signal reaches past len. */
int bc_dbc_signal_get_bits(const bc_dbc_signal *s, const uint8_t *data, size_t len,
                           uint64_t *ret_bits);

/* Physical value of s: sign extension for "-", float32/64 reinterpretation,
 * then raw * factor + offset. -EMSGSIZE if the signal reaches past len. */
int bc_dbc_signal_decode(const bc_dbc_signal *s, const uint8_t *data, size_t len, double *ret_phys);

/* Write the raw integer value `raw` (signed or unsigned per s) into data.
 * -ERANGE if raw does not fit the signal's raw range (nothing written),
 * -EMSGSIZE if the signal reaches past len, -EINVAL for float signals. */
int bc_dbc_signal_encode_raw(const bc_dbc_signal *s, int64_t raw, uint8_t *data, size_t len);

/* Write the physical value phys: raw = round((phys - offset) / factor).
 * A value outside the raw range is saturated to its nearest end and written,
 * and -ERANGE is returned: the one error that writes, so that a feed keeps
 * sending a defined value while it reports the problem. -EINVAL for NaN
 * (nothing written), -EMSGSIZE if the signal reaches past len. [min|max] is
 * not enforced (bc_dbc_signal_in_range tells). */
int bc_dbc_signal_encode(const bc_dbc_signal *s, double phys, uint8_t *data, size_t len);

/* 1 if phys lies in the signal's [min|max] (always 1 when both are 0). */
int bc_dbc_signal_in_range(const bc_dbc_signal *s, double phys);

/* Decode every signal of m from data: ret_phys[i] for signal i (an array of
 * m->n_signals doubles), *ret_active bit i set when signal i is present
 * (plain signals, the multiplexor, and the multiplexed signals of the
 * multiplexor's current value; absent ones get 0). -EMSGSIZE if len is less
 * than m->length, -EOPNOTSUPP for extended multiplexing; outputs untouched
 * on failure. */
int bc_dbc_message_decode(const bc_dbc *db, const bc_dbc_message *m, const uint8_t *data,
                          size_t len, double *ret_phys, uint64_t *ret_active);

#endif
