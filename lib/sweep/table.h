/* The tables `bcurve sweep` writes (docs/formats.md section 5, docs/sweep.md):
 * their schemas (column name, unit, type) and the rendering of one row as
 * CSV text into a growing buffer. Column names carry their unit (v_mps,
 * f_trac_max_n); the manifest repeats the units. */
#ifndef BC_SWEEP_TABLE_H
#define BC_SWEEP_TABLE_H

#include <stddef.h>

#include "sweep/sweep.h"

typedef enum { BC_TABLE_RIDES = 0, BC_TABLE_EVENTS, BC_TABLE_SERIES, BC_TABLES } bc_table_id;

/* Growing text buffer; len bytes used. Out of memory sets failed (the
 * buffer then stops growing) instead of returning an error on every
 * append. */
typedef struct bc_sbuf {
    char *data;
    size_t len, cap;
    int failed;
} bc_sbuf;

void bc_sbuf_free(bc_sbuf *b);
/* Make room for n more bytes; 0 or -ENOMEM (and failed set). */
int bc_sbuf_reserve(bc_sbuf *b, size_t n);

typedef struct bc_column {
    const char *name;
    const char *unit; /* "1" for a count or a ratio */
    const char *type; /* "int64" or "float64" */
} bc_column;

/* The table's directory name under the output directory ("rides",
 * "events", "series"). */
const char *bc_table_name(bc_table_id t);

/* Number of columns and column i (0 .. n - 1). The series names its
 * per-wagon columns wKK_<quantity> for KK = 01 .. 40 (always 40 wagons, so
 * every shard and sub-range has one schema; absent wagons are empty). The
 * name is written into buf (at least 32 bytes) when it is generated. */
int bc_table_columns(bc_table_id t);
bc_column bc_table_column(bc_table_id t, int i, char *buf, size_t buflen);

/* Append the header line (column names, comma separated, newline). */
void bc_table_header(bc_table_id t, bc_sbuf *out);

/* Append one row of each table. */
void bc_table_ride_row(bc_sbuf *out, long long ride, const bc_sweep_ride_input *in,
                       double duration_s, const bc_sweep_summary *s);
void bc_table_event_row(bc_sbuf *out, long long ride, long event, const bc_sweep_ride_input *in,
                        const bc_sweep_event *e);
void bc_table_series_row(bc_sbuf *out, long long ride, const bc_sweep_ride_input *in,
                         const bc_sweep_sample *s);

#endif
