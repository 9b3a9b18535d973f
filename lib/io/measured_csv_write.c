/* Writing measured-run CSV v1 (measured_csv.h): a run's columns, and the
 * trace of a simulated stop. */
#include "io/measured_csv.h"

#include <errno.h>
#include <math.h>

#define VERSION_LINE "# measured run v1\n"

int bc_measured_run_write(FILE *out, const bc_measured_run *run, const char *meta)
{
    fputs(VERSION_LINE, out);
    if (meta)
        fprintf(out, "# %s\n", meta);
    int first = 1;
    for (int c = 0; c < BC_MEASURED_COLS; c++) {
        if (!bc_measured_has(run, (bc_measured_col)c))
            continue;
        fprintf(out, "%s%s", first ? "" : ",", bc_measured_col_name((bc_measured_col)c));
        first = 0;
    }
    fputc('\n', out);
    for (size_t i = 0; i < run->n_rows; i++) {
        first = 1;
        for (int c = 0; c < BC_MEASURED_COLS; c++) {
            if (!bc_measured_has(run, (bc_measured_col)c))
                continue;
            double v = bc_measured_get(&run->rows[i], (bc_measured_col)c);
            if (!first)
                fputc(',', out);
            if (!isnan(v))
                fprintf(out, "%.6g", v);
            first = 0;
        }
        fputc('\n', out);
    }
    return ferror(out) ? -EIO : 0;
}

int bc_measured_trace_begin(FILE *out, const char *meta)
{
    fputs(VERSION_LINE, out);
    if (meta)
        fprintf(out, "# %s\n", meta);
    fputs("t_s,v_mps,s_m,a_mps2,p_bc_bar,p_bp_bar,brake_demand,emergency,p_bc_tail_bar,"
          "brake_force_n\n",
          out);
    return ferror(out) ? -EIO : 0;
}

int bc_measured_trace_row(FILE *out, const bc_trace_sample *s)
{
    int n = fprintf(out, "%.6f,%.9g,%.9g,%.9g,%.6g,%.6g,%.6g,%d,%.6g,%.9g\n", s->t_s, s->v_mps,
                    s->s_m, s->a_mps2, s->p_bc_bar, s->p_bp_bar, s->demand, s->emergency,
                    s->p_bc_tail_bar, s->brake_force_n);
    return n < 0 ? -EIO : 0;
}
