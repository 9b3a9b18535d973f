/* bcurve curves: the ETCS braking curves and supervision limits of one
 * scenario over a speed grid (docs/scenario.md 8; the model is
 * lib/etcs/limits.h, docs/etcs.md). Everything is computed before the
 * first byte is written, so that an error leaves stdout empty. */
#include <errno.h>
#include <jansson.h>
#include <math.h>
#include <stddef.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "args.h"
#include "curves_table.h"
#include "curves_train.h"
#include "etcs/limits.h"
#include "io/scenario.h"
#include "physics/units.h"

#define CMD "curves"
/* Bounds of the grid (not of the format): enough for 0.001 km/h over 200
 * km/h, and far above any train speed. */
#define MAX_ROWS 200001
#define MAX_SPEED_KMH 1000.0
/* docs/scenario.md 8: i = 0 .. floor((TO - FROM)/STEP + 1e-9), V rounded to
 * 1e-9 km/h. */
#define GRID_EPS 1e-9
#define GRID_ROUND 1e9

const char *const bc__curves_columns[N_COLS] = {
    "V_kmh",  "A_safe_mps2", "A_expected_mps2", "EBD_m", "SBD_m", "EBI_m",
    "SBI1_m", "SBI2_m",      "FLOI_m",          "W_m",   "P_m",   "I_m",
};

typedef enum { FORMAT_CSV, FORMAT_JSON, FORMAT_SVG } out_format;

typedef struct grid {
    double from, to, step; /* km/h */
    size_t n;
} grid;

static double round_grid(double v_kmh)
{
    return round(v_kmh * GRID_ROUND) / GRID_ROUND;
}

static double grid_speed(const grid *g, size_t i)
{
    return round_grid(g->from + (double)i * g->step);
}

/* n = floor((TO - FROM)/STEP + 1e-9) + 1; -1 (after a message) if too many. */
static int grid_count(grid *g)
{
    double k = floor((g->to - g->from) / g->step + GRID_EPS);
    if (!(k >= 0.0) || k + 1.0 > (double)MAX_ROWS) {
        bc_args_error(CMD, "--speeds: %g:%g:%g gives more than %d rows", g->from, g->to, g->step,
                      MAX_ROWS);
        return -1;
    }
    g->n = (size_t)k + 1;
    return 0;
}

static int parse_speeds(const char *text, grid *ret)
{
    char buf[256];
    char *parts[3];
    if (strlen(text) >= sizeof buf) {
        bc_args_error(CMD, "--speeds: '%s' is too long (expected FROM:TO:STEP)", text);
        return -1;
    }
    strcpy(buf, text);
    char *s = buf;
    for (int k = 0; k < 3; k++) {
        parts[k] = s;
        char *colon = strchr(s, ':');
        if ((k < 2) != (colon != NULL)) {
            bc_args_error(CMD, "--speeds: '%s' is not FROM:TO:STEP", text);
            return -1;
        }
        if (colon) {
            *colon = '\0';
            s = colon + 1;
        }
    }
    grid g;
    if (bc_args_number_in(CMD, "--speeds FROM", parts[0], 0.0, MAX_SPEED_KMH, &g.from) < 0 ||
        bc_args_number_in(CMD, "--speeds TO", parts[1], 0.0, MAX_SPEED_KMH, &g.to) < 0 ||
        bc_args_number(CMD, "--speeds STEP", parts[2], &g.step) < 0)
        return -1;
    if (g.to < g.from) {
        bc_args_error(CMD, "--speeds: TO %s is below FROM %s", parts[1], parts[0]);
        return -1;
    }
    if (!(g.step > 0.0)) {
        bc_args_error(CMD, "--speeds: STEP %s must be greater than 0", parts[2]);
        return -1;
    }
    if (grid_count(&g) < 0)
        return -1;
    *ret = g;
    return 0;
}

/* --- number formats (docs/scenario.md 8) -------------------------------------- */

/* "%.Nf" without a negative zero. */
static void fmt_fixed(char *buf, size_t len, double x, int decimals)
{
    snprintf(buf, len, "%.*f", decimals, x);
    if (buf[0] == '-') {
        const char *q = buf + 1;
        while (*q == '0' || *q == '.')
            q++;
        if (*q == '\0')
            memmove(buf, buf + 1, strlen(buf));
    }
}

/* At most 3 decimals, trailing zeros removed: 0, 5, 12.5. */
static void fmt_speed(char *buf, size_t len, double v_kmh)
{
    fmt_fixed(buf, len, v_kmh, 3);
    char *dot = strchr(buf, '.');
    if (!dot)
        return;
    char *end = buf + strlen(buf);
    while (end > dot + 1 && end[-1] == '0')
        *--end = '\0';
    if (end == dot + 1)
        *dot = '\0';
}

/* The shortest %.Ng that reads back as the same double (JSON). */
static void fmt_full(char *buf, size_t len, double x)
{
    for (int prec = 15; prec <= 17; prec++) {
        snprintf(buf, len, "%.*g", prec, x);
        if (strtod(buf, NULL) == x)
            break;
    }
    if (strcmp(buf, "-0") == 0)
        snprintf(buf, len, "0");
}

static void write_csv(FILE *out, const curves_table *t)
{
    char buf[64];
    for (int k = 0; k < N_COLS; k++)
        fprintf(out, "%s%s", k ? "," : "", bc__curves_columns[k]);
    fputc('\n', out);
    for (size_t i = 0; i < t->n_rows; i++) {
        const double *row = t->rows[i];
        for (int k = 0; k < N_COLS; k++) {
            if (k)
                fputc(',', out);
            if (isnan(row[k]))
                continue;
            if (k == COL_V)
                fmt_speed(buf, sizeof buf, row[k]);
            else
                fmt_fixed(buf, sizeof buf, row[k], k == COL_A_SAFE || k == COL_A_EXPECTED ? 6 : 3);
            fputs(buf, out);
        }
        fputc('\n', out);
    }
}

/* --- JSON ---------------------------------------------------------------- */

void bc__curves_json_number(FILE *out, double x)
{
    char buf[64];
    if (!isfinite(x)) {
        fputs("null", out);
        return;
    }
    fmt_full(buf, sizeof buf, x);
    fputs(buf, out);
}

void bc__curves_json_string(FILE *out, const char *s)
{
    fputc('"', out);
    for (const unsigned char *p = (const unsigned char *)s; *p; p++) {
        if (*p == '"' || *p == '\\')
            fprintf(out, "\\%c", *p);
        else if (*p < 0x20)
            fprintf(out, "\\u%04x", *p);
        else
            fputc(*p, out);
    }
    fputc('"', out);
}

/* track.target as the file has it (re-read with jansson: the reader keeps
 * only the converted values); NULL if that fails. */
static char *target_as_read(const char *path)
{
    json_error_t e;
    json_t *root = json_load_file(path, 0, &e);
    json_t *target = json_object_get(json_object_get(root, "track"), "target");
    char *text =
        target ? json_dumps(target, JSON_COMPACT | JSON_PRESERVE_ORDER | JSON_REAL_PRECISION(17))
               : NULL;
    json_decref(root);
    return text;
}

/* The target rebuilt from the model (fallback of target_as_read). */
static void target_rebuilt(FILE *out, const bc_target *tg)
{
    if (tg->kind == BC_TARGET_EOA_SVL) {
        fputs("{\"kind\":\"eoa_svl\",\"eoa_m\":", out);
        bc__curves_json_number(out, tg->eoa_m);
        fputs(",\"svl_m\":", out);
        bc__curves_json_number(out, tg->svl_m);
    } else {
        fprintf(out,
                "{\"kind\":\"%s\",\"location_m\":", tg->kind == BC_TARGET_LOA ? "loa" : "mrsp");
        bc__curves_json_number(out, tg->location_m);
        fputs(",\"speed_kmh\":", out);
        bc__curves_json_number(out, bc_mps_to_kmh(tg->speed_mps));
    }
    fputc('}', out);
}

static void write_json(FILE *out, const curves_table *t, const char *target_text,
                       const curves_train *ct)
{
    const bc_limits_prep *p = t->prep;
    const bc_scenario *sc = &p->ctx.sc;
    fputs("{\"format\":\"brakecurve-curves/1\",\"name\":", out);
    if (sc->name[0])
        bc__curves_json_string(out, sc->name);
    else
        fputs("null", out);
    fprintf(out, ",\"baseline\":\"%s\",\"target\":",
            sc->options.baseline == BC_BASELINE_4_0_0 ? "4.0.0" : "3.3.0");
    if (target_text)
        fputs(target_text, out);
    else
        target_rebuilt(out, &sc->track.target);
    fputs(",\"v_release_kmh\":", out);
    bc__curves_json_number(out, p->has_release ? bc_mps_to_kmh(p->v_release_mps) : NAN);
    fputs(",\"rsm_start_m\":", out);
    bc__curves_json_number(out, p->has_release ? p->d_rsm_m : NAN);
    bc__curves_train_write_json(out, ct);
    fputs(",\"columns\":[", out);
    for (int k = 0; k < N_COLS; k++)
        fprintf(out, "%s\"%s\"", k ? "," : "", bc__curves_columns[k]);
    fputs("],\"rows\":[", out);
    for (size_t i = 0; i < t->n_rows; i++) {
        fputs(i ? ",\n[" : "\n[", out);
        for (int k = 0; k < N_COLS; k++) {
            if (k)
                fputc(',', out);
            bc__curves_json_number(out, t->rows[i][k]);
        }
        fputc(']', out);
    }
    fputs("]}\n", out);
}

/* --- computation --------------------------------------------------------- */

static void row_columns(const bc_limits_row *r, double v_kmh, double *col)
{
    col[COL_V] = v_kmh;
    col[COL_A_SAFE] = r->a_safe_mps2;
    col[COL_A_EXPECTED] = r->a_expected_mps2;
    col[COL_EBD] = r->ebd_m;
    col[COL_SBD] = r->sbd_m;
    col[COL_EBI] = r->ebi_m;
    col[COL_SBI1] = r->sbi1_m;
    col[COL_SBI2] = r->sbi2_m;
    col[COL_FLOI] = r->floi_m;
    col[COL_W] = r->w_m;
    col[COL_P] = r->p_m;
    col[COL_I] = r->i_m;
}

static int data_error(const char *file, const bc_etcs_diag *d, int rc)
{
    if (d->path[0])
        fprintf(stderr, "bcurve: %s: %s: %s\n", file, d->path, d->reason);
    else
        fprintf(stderr, "bcurve: %s: %s\n", file, strerror(rc < 0 ? -rc : rc));
    return BC_EXIT_FAILURE;
}

/* Prepare the scenario and fill every row of t. */
static int compute(const char *file, const bc_scenario *sc, const grid *g, bc_limits_prep *prep,
                   curves_table *t)
{
    bc_etcs_diag diag = {{0}, {0}};
    double v_max_kmh = grid_speed(g, g->n - 1);
    int rc = bc_limits_prepare(prep, sc, bc_kmh_to_mps(v_max_kmh), sc->state.a_mps2, &diag);
    if (rc < 0)
        return data_error(file, &diag, rc);
    t->rows = malloc(g->n * sizeof *t->rows);
    if (!t->rows) {
        fprintf(stderr, "bcurve: %s: out of memory\n", file);
        return BC_EXIT_FAILURE;
    }
    t->n_rows = g->n;
    t->prep = prep;
    t->file = file;
    for (size_t i = 0; i < g->n; i++) {
        double v_kmh = grid_speed(g, i);
        bc_limits_row r;
        rc = bc_limits_eval(prep, bc_kmh_to_mps(v_kmh), sc->state.a_mps2, &r);
        if (rc < 0) {
            fprintf(stderr, "bcurve: %s: --speeds: %g km/h: %s\n", file, v_kmh, strerror(-rc));
            return BC_EXIT_FAILURE;
        }
        row_columns(&r, v_kmh, t->rows[i]);
    }
    return BC_EXIT_OK;
}

typedef struct curves_args {
    const char *file;
    grid g;
    out_format fmt;
    curves_train ct;
} curves_args;

static int opt_format(const char *cmd, const char *option, const char *val, void *args)
{
    static const char *const names[] = {"csv", "json", "svg"};
    for (int k = 0; k < 3; k++) {
        if (strcmp(val, names[k]) == 0) {
            ((curves_args *)args)->fmt = (out_format)k;
            return 0;
        }
    }
    bc_args_error(cmd, "%s: '%s' is not csv, json or svg", option, val);
    return -1;
}

static int opt_speeds(const char *cmd, const char *option, const char *val, void *args)
{
    (void)cmd;
    (void)option;
    return parse_speeds(val, &((curves_args *)args)->g);
}

static int opt_confidence(const char *cmd, const char *option, const char *val, void *args)
{
    (void)cmd;
    return bc__curves_train_confidence(option, val, strcmp(option, "--confidence-level") == 0,
                                       &((curves_args *)args)->ct);
}

static int opt_file(const char *cmd, const char *arg, void *args)
{
    curves_args *a = args;
    if (a->file) {
        bc_args_error(cmd, "unexpected argument '%s' (one SCENARIO.json only)", arg);
        return -1;
    }
    a->file = arg;
    return 0;
}

#define F(field) offsetof(curves_args, field)
static const bc_opt opts[] = {
    {"--speeds", NULL, BC_OPT_FN, 0, 0, 0, 0, BC_OPT_ONCE, opt_speeds, "FROM:TO:STEP",
     "the grid in km/h, rows V_i = FROM + i*STEP for\ni = 0 .. floor((TO - FROM)/STEP + 1e-9), "
     "rounded to\n1e-9 km/h; FROM >= 0, TO >= FROM, STEP > 0,\nTO <= 1000, at most 200001 rows\n"
     "(default 0:<train max_speed_kmh>:5)"},
    {"--format", NULL, BC_OPT_FN, 0, 0, 0, 0, BC_OPT_ONCE, opt_format, "csv|json|svg",
     "csv (default): header line\nV_kmh,A_safe_mps2,A_expected_mps2,EBD_m,SBD_m,EBI_m,\n"
     "SBI1_m,SBI2_m,FLOI_m,W_m,P_m,I_m and one row per speed\n(speeds with at most 3 decimals, "
     "distances %.3f,\ndecelerations %.6f, empty cells where nothing exists);\njson: one object "
     "{format \"brakecurve-curves/1\", name,\nbaseline, target, v_release_kmh, rsm_start_m, "
     "columns,\nrows} with full precision and null for empty cells;\nsvg: a speed-over-distance "
     "drawing (R at the right) of\nevery curve and limit, the MRSP, the release speed and\nthe "
     "start of release speed monitoring, with a legend"},
    {"--train", NULL, BC_OPT_IN, F(ct.path), 0, 0, 0, BC_OPT_ONCE, NULL, "TRAIN.json",
     "a train without brake percentage: replace the\nscenario's train braking description by the "
     "gamma\nbraking model derived from this train file\n(brakecurve-train/1, docs/train-file.md; "
     "derivation in\ndocs/gamma-physics.md): A_brake_emergency and\nA_brake_service steps, T_brake "
     "and Kdry_rst from the\ntrain's brakes and friction statistics, on flat track\nwithout "
     "running "
     "resistance, for speeds up to the\nscenario train's max_speed_kmh (at most 500; above it\nthe "
     "last step is held). Fixed parameters, so that the\nsame files give the same output: at most "
     "7 steps on\n5 km/h keys, 100000 Monte Carlo draws with seed 1,\nfriction scatter common to "
     "the whole train\n(correlation 1), no spread for laws without intervals\n(cast iron) unless "
     "the law gives a \"cv\", build-up\nsimulated with dt 0.01 s; then Kdry_rst at the level\n"
     "used is refitted to full simulated emergency stops\nwith every uncertainty source "
     "(friction, delays,\nbuild-up, pressure, adhesion, pipe) from every 5 km/h\nfrom 10 km/h to "
     "max_speed_kmh, to a one-sided 95 %\nbound at half the level's exceedance (plain samples\nor "
     "importance sampling, docs/margins.md: seconds).\nA train without friction statistics is "
     "refused.\nThe train becomes a gamma train: the scenario train's\nbrake "
     "position, Kdry_rst at the scenario's M_NVEBCL\n(or --confidence), Kwet_rst = 1 (a train "
     "file\nhas no wet-rail data), no inhibited set\nand no adhesion-independent special brake "
     "(friction\nbrakes only), length_m = the train file's length. Kept\nfrom the scenario: "
     "max_speed_kmh, sb_command,\nsb_feedback, tco_interface, traction_cut_off_s,\n"
     "antenna_offset_m, rotating_mass_nominal_pct and\nnormal_service; kv_int, kr_int and kt_int "
     "(lambda only)\nare ignored. CSV and SVG are unchanged in form; json\nadds train_file, "
     "confidence_level_pct,\nkdry_extrapolated, kdry_method (plain or importance),\n"
     "kdry_tail (how Kdry_rst at the level was obtained:\nfull-stops, order-statistic, "
     "student-t-tail,\nnormal-tail or unit),\n"
     "kdry_target_exceed_p, brake_failure_p and failure_strata\n(the train file's brake "
     "failures in the derivation),\ngamma (the train.gamma section of a\nscenario as "
     "used) and gamma_physics (v_max_kmh,\nn_draws, seed, correlation, cv_no_intervals, flags,\n"
     "tail_dof, adhesion_use_max, length_m and\nkdry_rst_levels: Kdry_rst at all ten levels, "
     "each\nwith its tail).\nOne "
     "warning line on stderr ('bcurve: warning: FILE:\n...') when max_speed_kmh is above the "
     "friction data,\nor "
     "when a friction table's intervals were read as\nnormal"},
    {"--set", "--train-set", BC_OPT_SET, F(ct.sets), F(ct.n_sets), 0, BC__CURVES_MAX_SETS, 0, NULL,
     "KEY=VALUE",
     "override a field of the train file by its path before\nthe derivation, repeatable, as "
     "'bcurve stop --set'\n(e.g. vehicles[0].mass_kg=32000); needs --train"},
    {"--confidence", NULL, BC_OPT_FN, 0, 0, 0, 0, 0, opt_confidence, "C",
     "Kdry_rst at this confidence level instead of the\nscenario's M_NVEBCL, a fraction: one of "
     "the ten\nM_NVEBCL levels 0.5, 0.9, 0.99, ..., 0.999999999;\nneeds --train"},
    {"--confidence-level", NULL, BC_OPT_FN, 0, 0, 0, 0, 0, opt_confidence, "PCT",
     "the same level in percent (the old spelling):\n50, 90, 99, 99.9, ..., 99.9999999"},
};
#undef F

static int check_args(const bc_cmd_spec *spec, void *args, unsigned long long given)
{
    const char *cmd = spec->name;
    (void)given;
    curves_args *a = args;
    if (!a->file) {
        bc_args_error(cmd, "missing SCENARIO.json (try 'bcurve curves --help')");
        return -1;
    }
    return bc__curves_train_check(&a->ct);
}

static const bc_cmd_spec spec = {
    CMD,
    "usage: bcurve curves SCENARIO.json [--speeds FROM:TO:STEP] [--format csv|json|svg]\n"
    "                     [--train TRAIN.json [--set KEY=VALUE ...] [--confidence C]]\n",
    "Compute the ETCS braking curves (EBD, SBD) and the supervision limits (EBI,\n"
    "SBI1, SBI2, FLOI, W, P, I) of the scenario's target for every speed of a grid\n"
    "taken as the estimated speed V_est (docs/scenario.md section 8, model in\n"
    "docs/etcs.md). Distances are metres before the target's reference\n"
    "location R (EOA, LOA or MRSP target location), positive in rear of it; the\n"
    "limits locate the estimated front end (EBD-derived ones moved over_m in rear).\n"
    "A cell is empty where the quantity does not exist at that speed.\n",
    opts,
    sizeof opts / sizeof opts[0],
    opt_file,
    check_args,
    "Exit codes: 0 success; 1 the scenario or the train file is unreadable or\n"
    "invalid, a curve cannot be built (a deceleration <= 0, conversion model not\n"
    "applicable), no gamma model can be derived from the train file (e.g. braking\n"
    "limited by adhesion at mean friction), M_NVEBCL is not one of the ten levels\n"
    "and --confidence is not given, or the output cannot be written: nothing on\n"
    "stdout, one line 'bcurve: FILE: PATH: reason' or 'bcurve: FILE: reason' on\n"
    "stderr; 2 wrong arguments.\n",
};

int bc_cmd_curves(int argc, char **argv)
{
    curves_args args;
    memset(&args, 0, sizeof args);
    args.fmt = FORMAT_CSV;
    bc__curves_train_init(&args.ct);
    int prc = bc_args_parse(&spec, argc, argv, &args);
    if (prc != BC_ARGS_CONTINUE)
        return prc;
    const char *file = args.file;
    grid g = args.g;
    const bool have_grid = g.n > 0;
    const out_format fmt = args.fmt;
    char err[512];
    bc_scenario *sc = malloc(sizeof *sc);
    bc_limits_prep *prep = malloc(sizeof *prep);
    curves_table t = {file, NULL, 0, NULL};
    char *target_text = NULL;
    int status = BC_EXIT_FAILURE;
    if (!sc || !prep) {
        fprintf(stderr, "bcurve: %s: out of memory\n", file);
        goto out;
    }
    int rc = bc_scenario_read(file, sc, err, sizeof err);
    if (rc < 0) {
        fprintf(stderr, "bcurve: %s\n", err);
        goto out;
    }
    status = bc__curves_train_apply(file, &args.ct, sc);
    if (status != BC_EXIT_OK)
        goto out;
    if (!have_grid) {
        g.from = 0.0;
        g.to = round_grid(bc_mps_to_kmh(sc->train.max_speed_mps));
        g.step = 5.0;
        if (grid_count(&g) < 0) {
            status = BC_EXIT_USAGE;
            goto out;
        }
    }
    status = compute(file, sc, &g, prep, &t);
    if (status != BC_EXIT_OK)
        goto out;
    switch (fmt) {
    case FORMAT_CSV:
        write_csv(stdout, &t);
        break;
    case FORMAT_JSON:
        target_text = target_as_read(file);
        write_json(stdout, &t, target_text, &args.ct);
        break;
    case FORMAT_SVG:
        bc__curves_write_svg(stdout, &t);
        break;
    }
    if (fflush(stdout) != 0 || ferror(stdout)) {
        fprintf(stderr, "bcurve: %s: writing the output failed\n", file);
        status = BC_EXIT_FAILURE;
    }
out:
    free(target_text);
    free(t.rows);
    free(prep);
    free(sc);
    return status;
}
