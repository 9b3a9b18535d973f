/* Measured braking runs, CSV version 1 (docs/formats.md section 1):
 * what a data-acquisition system exports after a braking test, and what
 * `bcurve stop --trace` writes.
 *
 *   # measured run v1                               first comment line
 *   # vehicle=ade19 braking=emergency               metadata, kept
 *   t_s,v_mps,s_m,a_mps2,p_bc_bar,extra             header, free order
 *   0.00,22.22,0,,0.0,17                            rows
 *
 * What is accepted (and why, where the format leaves room):
 * - a UTF-8 BOM; "\n" or "\r\n" line ends; blank lines anywhere (they are
 *   not rows: nothing is dropped);
 * - lines starting with '#' are comments, anywhere in the file. The first
 *   non-blank line must be the comment "# measured run v1" (spaces after
 *   '#' free, trailing white space allowed); a first comment that says
 *   another version is rejected as such;
 * - a comment whose first word is key=... (a non-empty key before the
 *   first '=') carries metadata: words are separated by spaces, a word
 *   key=... starts a new pair, any other word continues the previous value
 *   (joined by one space), so `train=KORAIL 7600 + 20 flat wagons (empty)
 *   brake=emergency` is two pairs. Other comments are ignored. All pairs
 *   are kept, in file order, duplicates included (bc_measured_meta_get
 *   gives the last);
 * - the header is the first non-comment line: names separated by ',', ';'
 *   or a tab (the most frequent of the three in the header line, ',' on a
 *   tie), white space around them ignored, in any order; a name may be
 *   followed by its unit in brackets ("t_s [s]", "v_mps (m/s)"), which must
 *   then be that of the column (s; m/s or mps; m; m/s^2, m/s2 or mps2; bar;
 *   1 or - for brake_demand and emergency); a duplicate or empty name is an
 *   error; names the format does not define are ignored, listed once in the
 *   result (unknown[], with their unit text), and their cells are not
 *   looked at;
 * - t_s and v_mps are required columns (the error shows the header found);
 *   s_m, a_mps2, p_bc_bar, p_bp_bar, brake_demand and emergency are
 *   optional (absent column: every value NaN);
 * - a cell is empty (white space only) or NaN (any case): not measured, or a
 *   finite decimal number [+-]digits[.digits][e[+-]digits] (no "inf", hex
 *   or quotes; with ';' or tab as separator the decimal point may be ',');
 *   brake_demand lies in 0..1, emergency is 0 or 1;
 * - t_s is the logger's time (any origin: recording start, epoch): a row
 *   without it (empty or NaN) cannot be placed and is dropped, counted in
 *   n_untimed; t_s must not decrease; rows with the same t_s as the row
 *   before (loggers repeat a stamp) are merged into one sample, the later
 *   row's measured cells winning, counted in n_repeated;
 * - every row has exactly as many cells as the header.
 * Anything else is an error with "file:line: reason" naming the column, the
 * bad text and what was expected. */
#ifndef BC_IO_MEASURED_CSV_H
#define BC_IO_MEASURED_CSV_H

#include <stddef.h>
#include <stdio.h>

#include "physics/integrate.h"

#define BC_MEASURED_MAX_META 32                      /* metadata pairs kept */
#define BC_MEASURED_KEY_MAX 64                       /* metadata key, with the NUL */
#define BC_MEASURED_VALUE_MAX 256                    /* metadata value, with the NUL */
#define BC_MEASURED_MAX_COLUMNS 128                  /* columns in the header */
#define BC_MEASURED_NAME_MAX 64                      /* column name, with the NUL */
#define BC_MEASURED_ERR_MAX 512                      /* enough for every message */
#define BC_MEASURED_MAX_FILE_BYTES ((size_t)1 << 30) /* bc_measured_run_read */

/* The columns the format defines, in the order of docs/formats.md. */
typedef enum bc_measured_col {
    BC_MEASURED_T_S = 0,
    BC_MEASURED_V_MPS,
    BC_MEASURED_S_M,
    BC_MEASURED_A_MPS2,
    BC_MEASURED_P_BC_BAR,
    BC_MEASURED_P_BP_BAR,
    BC_MEASURED_BRAKE_DEMAND,
    BC_MEASURED_EMERGENCY,
    BC_MEASURED_COLS
} bc_measured_col;

/* One sample. NaN: not measured (empty cell, or the column is absent). */
typedef struct bc_measured_row {
    double t_s;          /* s, the logger's time, strictly increasing, never NaN */
    double v_mps;        /* m/s */
    double s_m;          /* m */
    double a_mps2;       /* m/s^2, negative when braking */
    double p_bc_bar;     /* bar gauge, brake cylinder */
    double p_bp_bar;     /* bar gauge, brake pipe */
    double brake_demand; /* 0..1 */
    double emergency;    /* 0 or 1 */
} bc_measured_row;

typedef struct bc_measured_meta {
    char key[BC_MEASURED_KEY_MAX];
    char value[BC_MEASURED_VALUE_MAX];
} bc_measured_meta;

typedef struct bc_measured_run {
    bc_measured_row *rows; /* n_rows rows, allocated by the reader */
    size_t n_rows;
    size_t cap_rows;
    unsigned present; /* bit c set: column c (bc_measured_col) is in the header */
    size_t n_meta;
    bc_measured_meta meta[BC_MEASURED_MAX_META];
    size_t n_unknown; /* header columns the format does not define */
    char unknown[BC_MEASURED_MAX_COLUMNS][BC_MEASURED_NAME_MAX];
    size_t header_line; /* line of the header in the file, 1-based */
    char separator;     /* ',', ';' or '\t' */
    size_t n_repeated;  /* rows merged into the previous one (same t_s) */
    size_t first_repeated_line;
    size_t n_untimed; /* rows dropped: t_s empty or NaN */
    size_t first_untimed_line;
} bc_measured_run;

/* Parse len bytes of text (no NUL needed); `name` stands for the file in
 * messages. Returns 0 and fills *ret (release it with bc_measured_run_free),
 * or a negative errno code and a one-line message "name:line: reason" in
 * err (errlen > 0; BC_MEASURED_ERR_MAX always suffices), *ret untouched:
 * -EINVAL the text breaks a rule above, -ENOSPC a capacity above exceeded
 * (metadata pairs, key or value length, columns, name length), -ENOMEM no
 * memory for the rows. */
int bc_measured_run_parse(const char *text, size_t len, const char *name, bc_measured_run *ret,
                          char *err, size_t errlen);

/* Same from a file: -ENOENT, -EACCES, ... ("path: cannot open: reason")
 * when it cannot be read, -EFBIG above BC_MEASURED_MAX_FILE_BYTES. */
int bc_measured_run_read(const char *path, bc_measured_run *ret, char *err, size_t errlen);

/* Release the rows and clear *run (safe on a cleared or freed run). */
void bc_measured_run_free(bc_measured_run *run);

/* The format's name of column c ("t_s", ...), NULL outside the enum. */
const char *bc_measured_col_name(bc_measured_col c);

/* 1 if column c is in the header. */
int bc_measured_has(const bc_measured_run *run, bc_measured_col c);

/* Value of column c in row r (NaN when not measured). */
double bc_measured_get(const bc_measured_row *r, bc_measured_col c);

/* Value of the last metadata pair with this key, or NULL. */
const char *bc_measured_meta_get(const bc_measured_run *run, const char *key);

/* ------------------------------------------------------------------ write */

/* Write run as a measured-run CSV v1: the version line, one metadata
 * comment line "# meta" (meta may be NULL), the header of the columns the
 * run has (bc_measured_has, in the format's order), one line per row with
 * %.6g numbers and empty cells for NaN. What bc_measured_run_parse reads
 * back (to 6 significant digits). Returns 0 or -EIO (the stream's error
 * flag is set). */
int bc_measured_run_write(FILE *out, const bc_measured_run *run, const char *meta);

/* The measured run of a simulated stop (`bcurve stop --trace`): the
 * version line, "# meta" (may be NULL), the header t_s, v_mps, s_m, a_mps2,
 * p_bc_bar, p_bp_bar, brake_demand, emergency and two columns the format
 * does not define (readers ignore them): p_bc_tail_bar (the last braked
 * vehicle's cylinder) and brake_force_n. Returns 0 or -EIO. */
int bc_measured_trace_begin(FILE *out, const char *meta);

/* One row of the trace (t_s with microseconds, speeds and distances to 9,
 * pressures and the demand to 6 significant digits). Returns 0 or -EIO. */
int bc_measured_trace_row(FILE *out, const bc_trace_sample *s);

#endif
