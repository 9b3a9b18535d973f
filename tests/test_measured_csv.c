/* Measured-run CSV v1 reader (lib/io/measured_csv.c) against docs/formats.md
 * section 1: metadata, free column order, unknown columns, empty cells, and
 * every rejection the format demands, with file and line. Expected numbers
 * are the text of the inputs (strtod of a short decimal is exact to the
 * double nearest it: tolerance 0). */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include "bc_assert.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "io/measured_csv.h"

static char err[BC_MEASURED_ERR_MAX];

static int parse(const char *text, bc_measured_run *run)
{
    err[0] = '\0';
    return bc_measured_run_parse(text, strlen(text), "run.csv", run, err, sizeof err);
}

static void parse_ok(const char *text, bc_measured_run *run)
{
    int rc = parse(text, run);
    if (rc != 0)
        print_error("%s\n", err);
    assert_int_equal(rc, 0);
}

/* The text must be rejected with rc and a message starting with "run.csv:LINE: "
 * and containing `what`. */
static void parse_fails(const char *text, int rc_want, int line, const char *what)
{
    bc_measured_run run;
    memset(&run, 0xA5, sizeof run);
    bc_measured_run copy = run;
    int rc = parse(text, &run);
    char prefix[64];
    snprintf(prefix, sizeof prefix, "run.csv:%d: ", line);
    if (rc != rc_want || strncmp(err, prefix, strlen(prefix)) != 0 || !strstr(err, what))
        print_error("rc %d, message '%s'; expected rc %d, '%s...%s'\n", rc, err, rc_want, prefix,
                    what);
    assert_int_equal(rc, rc_want);
    assert_true(strncmp(err, prefix, strlen(prefix)) == 0);
    assert_non_null(strstr(err, what));
    assert_null(strchr(err, '\n'));               /* one line */
    assert_memory_equal(&run, &copy, sizeof run); /* untouched */
}

static void valid_file_keeps_metadata_and_rows(void **state)
{
    (void)state;
    bc_measured_run run;
    parse_ok("# measured run v1\n"
             "# vehicle=ade19 braking=emergency\n"
             "# a plain comment, with = later on\n"
             "#=not=metadata (no key before the first '=')\n"
             "#site=Dortmund  operator=DB Netz AG empty=\n"
             "t_s,v_mps,s_m,a_mps2,p_bc_bar,p_bp_bar,brake_demand,emergency\n"
             "-0.5,20,-10,0,0,5,0,0\n"
             "0,20,0,-0.25,0.5,4.5,1,1\n"
             "# a comment between rows\n"
             "0.75,19.5,14.90625,-1.5,3.8,0,1,1\n",
             &run);
    assert_int_equal(run.n_meta, 5);
    assert_string_equal(run.meta[0].key, "vehicle");
    assert_string_equal(run.meta[0].value, "ade19");
    assert_string_equal(run.meta[1].key, "braking");
    assert_string_equal(run.meta[1].value, "emergency");
    assert_string_equal(run.meta[2].key, "site");
    assert_string_equal(run.meta[3].key, "operator");
    assert_string_equal(run.meta[3].value, "DB Netz AG");
    assert_string_equal(run.meta[4].key, "empty");
    assert_string_equal(run.meta[4].value, "");
    assert_string_equal(bc_measured_meta_get(&run, "operator"), "DB Netz AG");
    assert_null(bc_measured_meta_get(&run, "missing"));
    assert_int_equal(run.header_line, 6);
    assert_int_equal(run.n_unknown, 0);
    assert_int_equal(run.n_rows, 3);
    for (int c = 0; c < BC_MEASURED_COLS; c++)
        assert_true(bc_measured_has(&run, (bc_measured_col)c));
    const bc_measured_row *r = &run.rows[2];
    assert_near(run.rows[0].t_s, -0.5, 0.0);
    assert_near(r->t_s, 0.75, 0.0);
    assert_near(r->v_mps, 19.5, 0.0);
    assert_near(r->s_m, 14.90625, 0.0);
    assert_near(r->a_mps2, -1.5, 0.0);
    assert_near(r->p_bc_bar, 3.8, 0.0);
    assert_near(r->p_bp_bar, 0.0, 0.0);
    assert_near(r->brake_demand, 1.0, 0.0);
    assert_near(r->emergency, 1.0, 0.0);
    assert_near(bc_measured_get(r, BC_MEASURED_P_BC_BAR), 3.8, 0.0);
    bc_measured_run_free(&run);
    assert_null(run.rows);
    assert_int_equal(run.n_rows, 0);
    bc_measured_run_free(&run); /* twice is harmless */
}

static void columns_are_found_by_name_in_any_order(void **state)
{
    (void)state;
    bc_measured_run run;
    parse_ok("# measured run v1\n"
             " p_bp_bar , v_mps,t_s\n"
             "4.9, 12.5 ,0\n"
             "3.0,12.25,0.1\n",
             &run);
    assert_int_equal(run.n_rows, 2);
    assert_near(run.rows[1].t_s, 0.1, 0.0);
    assert_near(run.rows[1].v_mps, 12.25, 0.0);
    assert_near(run.rows[1].p_bp_bar, 3.0, 0.0);
    assert_true(bc_measured_has(&run, BC_MEASURED_P_BP_BAR));
    assert_false(bc_measured_has(&run, BC_MEASURED_S_M));
    assert_true(isnan(run.rows[0].s_m)); /* absent column: not measured */
    assert_true(isnan(run.rows[0].emergency));
    bc_measured_run_free(&run);
}

static void unknown_columns_are_listed_once_and_not_read(void **state)
{
    (void)state;
    bc_measured_run run;
    parse_ok("# measured run v1\n"
             "t_s,wheel_rpm,v_mps,note\n"
             "0,1200,20,start\n"
             "1,n/a,19,\n"
             "2,1100,18,done here\n",
             &run);
    assert_int_equal(run.n_unknown, 2);
    assert_string_equal(run.unknown[0], "wheel_rpm");
    assert_string_equal(run.unknown[1], "note");
    assert_int_equal(run.n_rows, 3);
    assert_near(run.rows[2].v_mps, 18.0, 0.0);
    bc_measured_run_free(&run);
}

static void empty_cells_are_not_measured(void **state)
{
    (void)state;
    bc_measured_run run;
    parse_ok("# measured run v1\n"
             "t_s,v_mps,a_mps2,p_bc_bar\n"
             "0,,-0.5,\n"
             "0.5,10, ,1.5\n"
             "1,9.5,,\n",
             &run);
    assert_int_equal(run.n_rows, 3); /* no row dropped */
    assert_true(isnan(run.rows[0].v_mps));
    assert_near(run.rows[0].a_mps2, -0.5, 0.0);
    assert_true(isnan(run.rows[0].p_bc_bar));
    assert_true(isnan(run.rows[1].a_mps2));
    assert_near(run.rows[1].p_bc_bar, 1.5, 0.0);
    assert_true(isnan(run.rows[2].a_mps2));
    assert_true(isnan(run.rows[2].p_bc_bar));
    bc_measured_run_free(&run);
}

static void bom_crlf_blank_lines_and_no_final_newline_are_accepted(void **state)
{
    (void)state;
    bc_measured_run run;
    parse_ok("\xEF\xBB\xBF# measured run v1  \r\n"
             "\r\n"
             "t_s,v_mps\r\n"
             "0,1e1\r\n"
             "\r\n"
             "+0.5,-.5E-1",
             &run);
    assert_int_equal(run.n_rows, 2);
    assert_near(run.rows[0].v_mps, 10.0, 0.0);
    assert_near(run.rows[1].t_s, 0.5, 0.0);
    assert_near(run.rows[1].v_mps, -0.05, 0.0);
    bc_measured_run_free(&run);
}

/* 100k rows, more than the first allocations: the array grows and keeps all. */
static void a_long_run_keeps_every_row(void **state)
{
    (void)state;
    const size_t n = 100000;
    size_t cap = 64 + n * 32, len = 0;
    char *text = malloc(cap);
    assert_non_null(text);
    len += (size_t)snprintf(text, cap, "# measured run v1\nt_s,v_mps,s_m\n");
    for (size_t i = 0; i < n; i++)
        len += (size_t)snprintf(text + len, cap - len, "%zu.001,%zu,\n", i, n - i);
    bc_measured_run run;
    int rc = bc_measured_run_parse(text, len, "long.csv", &run, err, sizeof err);
    free(text);
    assert_int_equal(rc, 0);
    assert_int_equal(run.n_rows, n);
    assert_true(run.cap_rows >= n);
    assert_near(run.rows[n - 1].t_s, 99999.001, 0.0);
    assert_near(run.rows[n - 1].v_mps, 1.0, 0.0);
    bc_measured_run_free(&run);
}

/* The CSV `bcurve stop --trace` writes (tools/bcurve/cmd_stop.c), first rows
 * and last rows of the KORAIL run at 80 km/h. */
static void bcurve_stop_trace_parses(void **state)
{
    (void)state;
    bc_measured_run run;
    parse_ok("# measured run v1\n"
             "# source=bcurve-stop train=KORAIL 7600 + 20 flat wagons (empty) brake=emergency "
             "v0_kmh=80 dt_s=0.01 friction=mean\n"
             "t_s,v_mps,s_m,a_mps2,p_bc_bar,p_bp_bar,brake_demand,emergency,p_bc_tail_bar,"
             "brake_force_n\n"
             "0.000000,22.2222222,0,-0,0,5,1,1,0,0\n"
             "0.010000,22.2222222,0.222222222,-0,0,4.90099,1,1,0,0\n"
             "23.930000,0.00939844783,284.249582,-0.998590607,4.5,8.19664e-21,1,1,1,594041.58\n"
             "23.939412,0,284.249627,-0.998590607,4.5,8.0438e-21,1,1,1,594041.58\n",
             &run);
    assert_string_equal(bc_measured_meta_get(&run, "source"), "bcurve-stop");
    assert_string_equal(bc_measured_meta_get(&run, "train"),
                        "KORAIL 7600 + 20 flat wagons (empty)");
    assert_string_equal(bc_measured_meta_get(&run, "brake"), "emergency");
    assert_string_equal(bc_measured_meta_get(&run, "friction"), "mean");
    assert_int_equal(run.n_meta, 6);
    assert_int_equal(run.n_unknown, 2);
    assert_string_equal(run.unknown[0], "p_bc_tail_bar");
    assert_string_equal(run.unknown[1], "brake_force_n");
    assert_int_equal(run.n_rows, 4);
    assert_near(run.rows[3].s_m, 284.249627, 0.0);
    assert_near(run.rows[2].p_bp_bar, 8.19664e-21, 0.0);
    assert_near(run.rows[0].a_mps2, 0.0, 0.0); /* "-0" */
    bc_measured_run_free(&run);
}

/* The text a writer put into a memory stream (caller frees). */
static char *written(int (*write)(FILE *, void *), void *arg, int *ret_rc)
{
    char *buf = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&buf, &len);
    assert_non_null(f);
    *ret_rc = write(f, arg);
    assert_int_equal(fclose(f), 0);
    return buf;
}

static int write_run(FILE *f, void *run)
{
    return bc_measured_run_write(f, run, "vehicle=ade19 braking=emergency");
}

/* bc_measured_run_write gives what the reader reads back: the metadata,
 * the columns present (in the format's order), empty cells for NaN. The
 * values have at most 6 significant digits, so %.6g keeps them exactly
 * (tolerance 0). */
static void a_written_run_reads_back_with_its_columns_and_empty_cells(void **state)
{
    (void)state;
    bc_measured_run run, back;
    parse_ok("# measured run v1\n"
             "p_bc_bar,t_s,v_mps,extra\n"
             "0,0,22.5,7\n"
             ",0.25,22.375,7\n"
             "3.8,1.5,-0.125,7\n",
             &run);
    int rc;
    char *text = written(write_run, &run, &rc);
    assert_int_equal(rc, 0);
    assert_string_equal(text, "# measured run v1\n"
                              "# vehicle=ade19 braking=emergency\n"
                              "t_s,v_mps,p_bc_bar\n"
                              "0,22.5,0\n"
                              "0.25,22.375,\n"
                              "1.5,-0.125,3.8\n");
    parse_ok(text, &back);
    free(text);
    assert_int_equal(back.present, run.present);
    assert_int_equal(back.n_rows, 3);
    assert_string_equal(bc_measured_meta_get(&back, "braking"), "emergency");
    for (size_t i = 0; i < 3; i++) {
        assert_near(back.rows[i].t_s, run.rows[i].t_s, 0.0);
        assert_near(back.rows[i].v_mps, run.rows[i].v_mps, 0.0);
    }
    assert_true(isnan(back.rows[1].p_bc_bar));
    assert_near(back.rows[2].p_bc_bar, 3.8, 0.0);
    assert_true(isnan(back.rows[0].s_m)); /* not a column */
    bc_measured_run_free(&run);
    bc_measured_run_free(&back);
}

static int write_trace(FILE *f, void *samples)
{
    const bc_trace_sample *s = samples;
    int rc = bc_measured_trace_begin(f, "source=test brake=emergency");
    for (int i = 0; rc == 0 && i < 2; i++)
        rc = bc_measured_trace_row(f, &s[i]);
    return rc;
}

/* The trace of a simulated stop (bcurve stop --trace) is a measured run:
 * the eight format columns read back (t_s to the microsecond, speeds to 9
 * significant digits: tolerances from the row format), the two extra ones
 * are listed as unknown. */
static void a_stop_trace_reads_back_as_a_measured_run(void **state)
{
    (void)state;
    const bc_trace_sample s[2] = {
        {.t_s = 0.0, .v_mps = 22.2222222, .p_bp_bar = 5.0, .demand = 1.0, .emergency = 1},
        {.t_s = 0.0100004,
         .v_mps = 22.1234567891,
         .s_m = 0.222,
         .a_mps2 = -0.998590607,
         .p_bc_bar = 0.35,
         .p_bc_tail_bar = 0.1,
         .p_bp_bar = 4.90099,
         .brake_force_n = 594041.58,
         .demand = 1.0,
         .emergency = 1},
    };
    int rc;
    char *text = written(write_trace, (void *)s, &rc);
    assert_int_equal(rc, 0);
    bc_measured_run run;
    parse_ok(text, &run);
    free(text);
    assert_string_equal(bc_measured_meta_get(&run, "source"), "test");
    assert_int_equal(run.n_unknown, 2);
    assert_string_equal(run.unknown[0], "p_bc_tail_bar");
    assert_string_equal(run.unknown[1], "brake_force_n");
    assert_int_equal(run.n_rows, 2);
    assert_near(run.rows[1].t_s, 0.010000, 1e-12);        /* %.6f */
    assert_near(run.rows[1].v_mps, 22.1234568, 1e-12);    /* %.9g */
    assert_near(run.rows[1].a_mps2, -0.998590607, 1e-15); /* %.9g, exact */
    assert_near(run.rows[1].p_bp_bar, 4.90099, 1e-15);    /* %.6g, exact */
    assert_near(run.rows[1].p_bc_bar, 0.35, 1e-15);
    assert_near(run.rows[0].emergency, 1.0, 0.0);
    assert_near(run.rows[1].brake_demand, 1.0, 0.0);
    bc_measured_run_free(&run);
}

static void reading_a_file_and_a_missing_file(void **state)
{
    (void)state;
    char path[] = "/tmp/test_measured_csv_XXXXXX";
    int fd = mkstemp(path);
    assert_true(fd >= 0);
    FILE *fp = fdopen(fd, "w");
    assert_non_null(fp);
    fputs("# measured run v1\nt_s,v_mps\n0,1\n1,x\n", fp);
    fclose(fp);
    bc_measured_run run;
    int rc = bc_measured_run_read(path, &run, err, sizeof err);
    assert_int_equal(rc, -EINVAL);
    char want[128];
    snprintf(want, sizeof want, "%s:4: column 2 (v_mps): 'x' is not a number", path);
    assert_true(strncmp(err, want, strlen(want)) == 0);
    remove(path);
    rc = bc_measured_run_read(path, &run, err, sizeof err);
    assert_int_equal(rc, -ENOENT);
    snprintf(want, sizeof want, "%s: cannot open: ", path);
    assert_true(strncmp(err, want, strlen(want)) == 0);
}

static void a_missing_or_wrong_version_line_is_rejected(void **state)
{
    (void)state;
    parse_fails("t_s,v_mps\n0,1\n", -EINVAL, 1, "expected '# measured run v1'");
    parse_fails("\n# vehicle=x\nt_s,v_mps\n", -EINVAL, 2, "first comment must be");
    parse_fails("# measured run v2\nt_s,v_mps\n", -EINVAL, 1, "unsupported format version 'v2'");
    parse_fails("", -EINVAL, 1, "no '# measured run v1' line");
    parse_fails("# measured run v1\n# only comments\n", -EINVAL, 2, "no header line");
}

static void a_non_numeric_cell_is_rejected_with_its_line(void **state)
{
    (void)state;
    const char *head = "# measured run v1\nt_s,v_mps,a_mps2\n0,10,0\n";
    static const char *const bad[] = {"abc",   "nanx", "inf", "0x10", "1,5", "1.2.3",
                                      "\"1\"", "1e",   "-",   ".",    "1 2", "e5"};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        char text[256];
        snprintf(text, sizeof text, "%s1,9,%s\n", head, bad[i]);
        /* "1,5" adds a cell: the cell-count check speaks instead */
        parse_fails(text, -EINVAL, 4,
                    strcmp(bad[i], "1,5") == 0 ? "more than 3 cells" : "(a_mps2): '");
    }
    parse_fails("# measured run v1\nt_s,v_mps\n0,10\n1,1e999\n", -EINVAL, 4, "out of range");
    /* a NUL byte is a character like any other, not the end of the text */
    static const char nul[] = "# measured run v1\nt_s,v_mps\n0,10\n1,9\0\n";
    bc_measured_run run;
    assert_int_equal(bc_measured_run_parse(nul, sizeof nul - 1, "run.csv", &run, err, sizeof err),
                     -EINVAL);
    assert_true(strncmp(err, "run.csv:4: column 2 (v_mps): ", 29) == 0);
}

static void decreasing_time_is_rejected_with_both_lines(void **state)
{
    (void)state;
    parse_fails("# measured run v1\nt_s,v_mps\n0,10\n1,9\n0.9,8\n", -EINVAL, 5,
                "t_s 0.9 is less than 1 on line 4 (t_s must not decrease)");
    parse_fails("# measured run v1\nt_s,v_mps\n0,10\n# c\n0.5,9\n0.5,8\n0.4,7\n", -EINVAL, 7,
                "t_s 0.4 is less than 0.5 on line 6");
}

static void repeated_stamps_are_merged_the_later_row_winning(void **state)
{
    (void)state;
    bc_measured_run run;
    parse_ok("# measured run v1\n"
             "t_s,v_mps,a_mps2\n"
             "0,10,-0.1\n"
             "0.5,9,-0.9\n"
             "0.5,8.9,\n" /* line 5: the later speed wins, the empty cell keeps -0.9 */
             "1,8,-1\n"
             "1,7.9,-1.1\n" /* line 7 */
             "1,7.8,-1.2\n",
             &run);
    assert_int_equal(run.n_rows, 3);
    assert_int_equal(run.n_repeated, 3);
    assert_int_equal(run.first_repeated_line, 5);
    assert_near(run.rows[1].v_mps, 8.9, 0.0);
    assert_near(run.rows[1].a_mps2, -0.9, 0.0);
    assert_near(run.rows[2].v_mps, 7.8, 0.0);
    assert_near(run.rows[2].a_mps2, -1.2, 0.0);
    bc_measured_run_free(&run);
}

static void rows_without_time_are_dropped_and_counted(void **state)
{
    (void)state;
    bc_measured_run run;
    parse_ok("# measured run v1\nt_s,v_mps\n0,10\n,9\nNaN,8.5\n1,8\n", &run);
    assert_int_equal(run.n_rows, 2);
    assert_int_equal(run.n_untimed, 2);
    assert_int_equal(run.first_untimed_line, 4);
    assert_near(run.rows[1].v_mps, 8.0, 0.0);
    bc_measured_run_free(&run);
}

static void nan_cells_are_not_measured(void **state)
{
    (void)state;
    bc_measured_run run;
    parse_ok("# measured run v1\nt_s,v_mps,p_bc_bar\n0,NaN,nan\n1,9,NAN\n2,8,1.5\n", &run);
    assert_int_equal(run.n_rows, 3);
    assert_true(isnan(run.rows[0].v_mps));
    assert_true(isnan(run.rows[0].p_bc_bar));
    assert_true(isnan(run.rows[1].p_bc_bar));
    assert_near(run.rows[2].p_bc_bar, 1.5, 0.0);
    bc_measured_run_free(&run);
}

static void header_units_semicolons_and_tabs_are_accepted(void **state)
{
    (void)state;
    bc_measured_run run;
    parse_ok("# measured run v1\n"
             "t_s [s]; v_mps (m/s) ;a_mps2 [m/s^2];p_bc_bar [bar];wheel [rpm]\n"
             "0;22,5;-0,25;0;100\n"
             "0,1;22,4;-1e-1;NaN;99\n",
             &run);
    assert_int_equal(run.separator, ';');
    assert_int_equal(run.n_rows, 2);
    assert_near(run.rows[0].v_mps, 22.5, 0.0); /* ',' is the decimal point with ';' */
    assert_near(run.rows[0].a_mps2, -0.25, 0.0);
    assert_near(run.rows[1].t_s, 0.1, 0.0);
    assert_true(isnan(run.rows[1].p_bc_bar));
    assert_int_equal(run.n_unknown, 1);
    assert_string_equal(run.unknown[0], "wheel [rpm]");
    bc_measured_run_free(&run);

    parse_ok("# measured run v1\nt_s\tv_mps\ts_m (m)\n0\t10\t0\n0.5\t9.5\t4.9\n", &run);
    assert_int_equal(run.separator, '\t');
    assert_int_equal(run.n_rows, 2);
    assert_near(run.rows[1].s_m, 4.9, 0.0);
    assert_true(bc_measured_has(&run, BC_MEASURED_S_M));
    bc_measured_run_free(&run);
}

static void a_unit_that_is_not_the_columns_is_rejected(void **state)
{
    (void)state;
    parse_fails("# measured run v1\nt_s [s],v_mps [km/h]\n", -EINVAL, 2,
                "header column 2 'v_mps [km/h]': unit 'km/h' is not that of v_mps (m/s)");
    parse_fails("# measured run v1\nt_s [ms],v_mps\n", -EINVAL, 2, "unit 'ms' is not that of t_s");
}

static void a_missing_required_column_is_rejected(void **state)
{
    (void)state;
    parse_fails("# measured run v1\n# x=1\nv_mps,s_m\n10,0\n", -EINVAL, 3,
                "lacks the required column t_s");
    parse_fails("# measured run v1\nt_s,speed\n0,10\n", -EINVAL, 2,
                "lacks the required column v_mps");
    parse_fails("# measured run v1\ntime [s];speed [km/h]\n0;10\n", -EINVAL, 2,
                "the header found: 'time [s];speed [km/h]'");
}

static void bad_headers_and_cell_counts_are_rejected(void **state)
{
    (void)state;
    parse_fails("# measured run v1\nt_s,v_mps,t_s\n", -EINVAL, 2,
                "'t_s' appears twice (columns 1 and 3)");
    parse_fails("# measured run v1\nt_s,x,v_mps,x\n", -EINVAL, 2, "'x' appears twice");
    parse_fails("# measured run v1\nt_s,,v_mps\n", -EINVAL, 2, "column 2 has an empty name");
    parse_fails("# measured run v1\nt_s,v_mps\n0,1,2\n", -EINVAL, 3,
                "more than 2 cells (the header on line 2 has 2 columns)");
    parse_fails("# measured run v1\nt_s,v_mps,s_m\n0,1\n", -EINVAL, 3,
                "2 cells, the header on line 2 has 3 columns");
}

static void out_of_range_enumerations_are_rejected(void **state)
{
    (void)state;
    parse_fails("# measured run v1\nt_s,v_mps,emergency\n0,1,0.5\n", -EINVAL, 3,
                "(emergency): 0.5 is not 0 or 1");
    parse_fails("# measured run v1\nt_s,v_mps,brake_demand\n0,1,1.5\n", -EINVAL, 3,
                "(brake_demand): 1.5 is outside 0..1");
}

static void capacities_are_reported(void **state)
{
    (void)state;
    char text[4096];
    size_t n = (size_t)snprintf(text, sizeof text, "# measured run v1\n#");
    for (int i = 0; i <= BC_MEASURED_MAX_META; i++)
        n += (size_t)snprintf(text + n, sizeof text - n, " k%d=v", i);
    snprintf(text + n, sizeof text - n, "\nt_s,v_mps\n");
    parse_fails(text, -ENOSPC, 2, "more than 32 metadata pairs");

    n = (size_t)snprintf(text, sizeof text, "# measured run v1\n# k=");
    for (int i = 0; i < BC_MEASURED_VALUE_MAX; i++)
        text[n++] = 'v';
    text[n] = '\0';
    parse_fails(text, -ENOSPC, 2, "metadata value of 'k' longer than 255 characters");

    n = (size_t)snprintf(text, sizeof text, "# measured run v1\nt_s,v_mps");
    for (int i = 2; i <= BC_MEASURED_MAX_COLUMNS; i++)
        n += (size_t)snprintf(text + n, sizeof text - n, ",c%d", i);
    snprintf(text + n, sizeof text - n, "\n");
    parse_fails(text, -ENOSPC, 2, "more than 128 columns");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(valid_file_keeps_metadata_and_rows),
        cmocka_unit_test(columns_are_found_by_name_in_any_order),
        cmocka_unit_test(unknown_columns_are_listed_once_and_not_read),
        cmocka_unit_test(empty_cells_are_not_measured),
        cmocka_unit_test(bom_crlf_blank_lines_and_no_final_newline_are_accepted),
        cmocka_unit_test(a_long_run_keeps_every_row),
        cmocka_unit_test(bcurve_stop_trace_parses),
        cmocka_unit_test(a_written_run_reads_back_with_its_columns_and_empty_cells),
        cmocka_unit_test(a_stop_trace_reads_back_as_a_measured_run),
        cmocka_unit_test(reading_a_file_and_a_missing_file),
        cmocka_unit_test(a_missing_or_wrong_version_line_is_rejected),
        cmocka_unit_test(a_non_numeric_cell_is_rejected_with_its_line),
        cmocka_unit_test(decreasing_time_is_rejected_with_both_lines),
        cmocka_unit_test(repeated_stamps_are_merged_the_later_row_winning),
        cmocka_unit_test(rows_without_time_are_dropped_and_counted),
        cmocka_unit_test(nan_cells_are_not_measured),
        cmocka_unit_test(header_units_semicolons_and_tabs_are_accepted),
        cmocka_unit_test(a_unit_that_is_not_the_columns_is_rejected),
        cmocka_unit_test(a_missing_required_column_is_rejected),
        cmocka_unit_test(bad_headers_and_cell_counts_are_rejected),
        cmocka_unit_test(out_of_range_enumerations_are_rejected),
        cmocka_unit_test(capacities_are_reported),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
