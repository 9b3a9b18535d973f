/* Shared by dbc.c and dbc_codec.c (and test_dbc's layout checks): the
 * byte extent and bit mask of a signal. Not installed, not part of the API
 * (dbc.h). */
#ifndef BC_IO_DBC_INTERNAL_H
#define BC_IO_DBC_INTERNAL_H

#include <stdint.h>

#include "io/dbc.h"

/* One past the last byte that
 * holds a bit of s (1..64), or -1 if s reaches past 64 bytes; the 512-bit
 * mask of the bits of s (bit 8 * byte + bit-in-byte), s inside 64 bytes. */
int bc__dbc_signal_end(const bc_dbc_signal *s);
void bc__dbc_signal_mask(const bc_dbc_signal *s, uint64_t ret_mask[8]);

#endif
