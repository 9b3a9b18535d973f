/* Signal decoding and encoding for DBC databases (lib/io/dbc.h).
 *
 * Bit numbering is the DBC one: bit b of the message is bit (b % 8) of byte
 * b / 8, bit 0 the least significant. An Intel ("@1") signal occupies bits
 * start .. start + length - 1, LSB first. A Motorola ("@0") signal has its
 * MSB at `start` and continues towards less significant bits, wrapping from
 * bit 0 of a byte to bit 7 of the next byte (the "sawtooth" of CANdb++ and
 * cantools). Counting bits in big-endian order, L = 8 * byte + (7 - bit),
 * makes a Motorola signal a contiguous run L_msb .. L_msb + length - 1,
 * which is how positions are computed here. */
#include "io/dbc.h"
#include "io/dbc_internal.h"

#include <errno.h>
#include <float.h>
#include <math.h>
#include <string.h>

#include "io/candump.h"

#define MAX_BITS (8 * BC_DBC_MAX_BYTES)

/* Position (8 * byte + bit) of bit k of s, k = 0 the LSB; >= MAX_BITS if
 * the signal reaches past 64 bytes. */
static unsigned bit_pos(const bc_dbc_signal *s, unsigned k)
{
    if (s->little_endian)
        return (unsigned)s->start_bit + k;
    unsigned msb_l = (s->start_bit / 8u) * 8u + (7u - s->start_bit % 8u);
    unsigned l = msb_l + (s->length_bits - 1u - k);
    return (l / 8u) * 8u + (7u - l % 8u);
}

int bc__dbc_signal_end(const bc_dbc_signal *s)
{
    if (s->length_bits < 1 || s->length_bits > 64 || s->start_bit >= MAX_BITS)
        return -1;
    unsigned last = s->little_endian ? bit_pos(s, s->length_bits - 1u) : bit_pos(s, 0);
    if (last >= MAX_BITS)
        return -1;
    return (int)(last / 8u) + 1;
}

void bc__dbc_signal_mask(const bc_dbc_signal *s, uint64_t ret_mask[8])
{
    memset(ret_mask, 0, 8 * sizeof ret_mask[0]);
    for (unsigned k = 0; k < s->length_bits; k++) {
        unsigned p = bit_pos(s, k);
        if (p < MAX_BITS)
            ret_mask[p / 64u] |= UINT64_C(1) << (p % 64u);
    }
}

static int fits(const bc_dbc_signal *s, size_t len)
{
    int end = bc__dbc_signal_end(s);
    return end > 0 && (size_t)end <= len;
}

static uint64_t get_bits(const bc_dbc_signal *s, const uint8_t *data)
{
    uint64_t v = 0;
    for (unsigned k = 0; k < s->length_bits; k++) {
        unsigned p = bit_pos(s, k);
        v |= (((uint64_t)data[p / 8u] >> (p % 8u)) & 1u) << k;
    }
    return v;
}

static void set_bits(const bc_dbc_signal *s, uint64_t v, uint8_t *data)
{
    for (unsigned k = 0; k < s->length_bits; k++) {
        unsigned p = bit_pos(s, k);
        uint8_t m = (uint8_t)(1u << (p % 8u));
        if ((v >> k) & 1u)
            data[p / 8u] |= m;
        else
            data[p / 8u] &= (uint8_t)~m;
    }
}

int bc_dbc_signal_get_bits(const bc_dbc_signal *s, const uint8_t *data, size_t len,
                           uint64_t *ret_bits)
{
    if (!fits(s, len))
        return -EMSGSIZE;
    *ret_bits = get_bits(s, data);
    return 0;
}

/* Two's complement of the low n bits, without implementation-defined casts. */
static int64_t sign_extend(uint64_t v, unsigned n)
{
    if (n < 64) {
        uint64_t sign = UINT64_C(1) << (n - 1);
        if (!(v & sign))
            return (int64_t)v;
        v |= ~((sign << 1) - 1); /* now the 64-bit two's complement */
    } else if (!(v >> 63)) {
        return (int64_t)v;
    }
    return -(int64_t)(~v) - 1;
}

static double raw_value(const bc_dbc_signal *s, uint64_t v)
{
    if (s->value_type == BC_DBC_FLOAT32) {
        uint32_t u = (uint32_t)v;
        float f;
        memcpy(&f, &u, sizeof f);
        return (double)f;
    }
    if (s->value_type == BC_DBC_FLOAT64) {
        double d;
        memcpy(&d, &v, sizeof d);
        return d;
    }
    if (s->is_signed)
        return (double)sign_extend(v, s->length_bits);
    return (double)v;
}

int bc_dbc_signal_decode(const bc_dbc_signal *s, const uint8_t *data, size_t len, double *ret_phys)
{
    if (!fits(s, len))
        return -EMSGSIZE;
    *ret_phys = raw_value(s, get_bits(s, data)) * s->factor + s->offset;
    return 0;
}

int bc_dbc_signal_encode_raw(const bc_dbc_signal *s, int64_t raw, uint8_t *data, size_t len)
{
    unsigned n = s->length_bits;
    if (s->value_type != BC_DBC_INTEGER)
        return -EINVAL;
    if (!fits(s, len))
        return -EMSGSIZE;
    if (s->is_signed) {
        if (n < 64 && (raw < -(INT64_C(1) << (n - 1)) || raw > (INT64_C(1) << (n - 1)) - 1))
            return -ERANGE;
    } else if (raw < 0 || (n < 64 && (uint64_t)raw >> n)) {
        return -ERANGE;
    }
    uint64_t bits = (uint64_t)raw; /* modulo 2^64: the two's complement */
    if (n < 64)
        bits &= (UINT64_C(1) << n) - 1;
    set_bits(s, bits, data);
    return 0;
}

/* Integer raw value of x (already rounded) in s's range, saturated; 1 if
 * it had to be saturated. */
static int saturate_int(const bc_dbc_signal *s, double x, uint64_t *bits)
{
    unsigned n = s->length_bits;
    if (s->is_signed) {
        double lim = ldexp(1.0, (int)n - 1); /* exact: 2^(n-1) */
        int64_t r;
        int sat = 1;
        if (x < -lim)
            r = n == 64 ? INT64_MIN : -(INT64_C(1) << (n - 1));
        else if (x >= lim)
            r = n == 64 ? INT64_MAX : (INT64_C(1) << (n - 1)) - 1;
        else {
            r = (int64_t)x;
            sat = 0;
        }
        *bits = (uint64_t)r;
        if (n < 64)
            *bits &= (UINT64_C(1) << n) - 1;
        return sat;
    }
    double lim = ldexp(1.0, (int)n); /* exact: 2^n */
    if (x < 0) {
        *bits = 0;
        return 1;
    }
    if (x >= lim) {
        *bits = n == 64 ? UINT64_MAX : (UINT64_C(1) << n) - 1;
        return 1;
    }
    *bits = (uint64_t)x;
    return 0;
}

int bc_dbc_signal_encode(const bc_dbc_signal *s, double phys, uint8_t *data, size_t len)
{
    if (isnan(phys))
        return -EINVAL;
    if (!fits(s, len))
        return -EMSGSIZE;
    double x = (phys - s->offset) / s->factor;
    uint64_t bits;
    int sat = 0;
    if (s->value_type == BC_DBC_FLOAT32) {
        if (isfinite(x) && fabs(x) > FLT_MAX) {
            x = copysign(FLT_MAX, x);
            sat = 1;
        }
        float f = (float)x;
        uint32_t u;
        memcpy(&u, &f, sizeof u);
        bits = u;
    } else if (s->value_type == BC_DBC_FLOAT64) {
        memcpy(&bits, &x, sizeof bits);
    } else {
        sat = saturate_int(s, round(x), &bits); /* x is not NaN: factor is finite, not 0 */
    }
    set_bits(s, bits, data);
    return sat ? -ERANGE : 0;
}

int bc_dbc_signal_in_range(const bc_dbc_signal *s, double phys)
{
    if (s->min == 0 && s->max == 0)
        return 1;
    double tol = fabs(s->factor) * 1e-6; /* raw * factor rounds in the last digits */
    return phys >= s->min - tol && phys <= s->max + tol;
}

int bc_dbc_message_decode(const bc_dbc *db, const bc_dbc_message *m, const uint8_t *data,
                          size_t len, double *ret_phys, uint64_t *ret_active)
{
    double v[BC_DBC_MAX_SIGNALS];
    uint64_t active = 0, mux = 0;
    if (m->unsupported)
        return -EOPNOTSUPP;
    if (len < m->length)
        return -EMSGSIZE;
    if (m->mux_signal >= 0)
        mux = get_bits(bc_dbc_message_signal(db, m, (size_t)m->mux_signal), data);
    for (size_t i = 0; i < m->n_signals; i++) {
        const bc_dbc_signal *s = bc_dbc_message_signal(db, m, i);
        v[i] = 0;
        if (s->mux == BC_DBC_MULTIPLEXED && s->mux_value != mux)
            continue;
        if (bc_dbc_signal_decode(s, data, len, &v[i]) < 0)
            return -EMSGSIZE; /* not reached: the parser keeps signals inside length */
        active |= UINT64_C(1) << i;
    }
    memcpy(ret_phys, v, m->n_signals * sizeof v[0]);
    *ret_active = active;
    return 0;
}

int bc_dbc_message_find(const bc_dbc *db, uint32_t can_id, const bc_dbc_message **ret)
{
    if (can_id & BC_CAN_ERR_FLAG)
        return -ENOENT;
    can_id &= ~BC_CAN_RTR_FLAG;
    for (size_t i = 0; i < db->n_messages; i++) {
        if (db->messages[i].can_id == can_id) {
            *ret = &db->messages[i];
            return 0;
        }
    }
    return -ENOENT;
}

int bc_dbc_message_find_name(const bc_dbc *db, const char *name, const bc_dbc_message **ret)
{
    for (size_t i = 0; i < db->n_messages; i++) {
        if (strcmp(db->messages[i].name, name) == 0) {
            *ret = &db->messages[i];
            return 0;
        }
    }
    return -ENOENT;
}

int bc_dbc_signal_find(const bc_dbc *db, const bc_dbc_message *m, const char *name,
                       const bc_dbc_signal **ret)
{
    for (size_t i = 0; i < m->n_signals; i++) {
        const bc_dbc_signal *s = bc_dbc_message_signal(db, m, i);
        if (strcmp(s->name, name) == 0) {
            *ret = s;
            return 0;
        }
    }
    return -ENOENT;
}
