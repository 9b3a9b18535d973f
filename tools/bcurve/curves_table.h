/* The table bcurve curves computes before writing anything (so that an
 * error leaves stdout empty), shared by its CSV / JSON writer
 * (cmd_curves.c) and its SVG writer (curves_svg.c). */
#ifndef BC_TOOLS_CURVES_TABLE_H
#define BC_TOOLS_CURVES_TABLE_H

#include <stddef.h>
#include <stdio.h>

#include "etcs/limits.h"

/* The columns of docs/scenario.md 8, in output order. */
enum {
    COL_V,
    COL_A_SAFE,
    COL_A_EXPECTED,
    COL_EBD,
    COL_SBD,
    COL_EBI,
    COL_SBI1,
    COL_SBI2,
    COL_FLOI,
    COL_W,
    COL_P,
    COL_I,
    N_COLS
};

extern const char *const bc__curves_columns[N_COLS];

typedef struct curves_table {
    const char *file; /* the scenario path */
    const bc_limits_prep *prep;
    size_t n_rows;
    double (*rows)[N_COLS]; /* V in km/h, then m/s^2 and m; NaN = empty cell */
} curves_table;

/* JSON values as the curves object writes them (cmd_curves.c): a number in
 * the shortest form that reads back as the same double, null if not
 * finite; a string with its quotes and escapes. */
void bc__curves_json_number(FILE *out, double x);
void bc__curves_json_string(FILE *out, const char *s);

/* Write the SVG drawing of t to out. Returns 0 (or -EIO on a write error). */
int bc__curves_write_svg(FILE *out, const curves_table *t);

#endif
