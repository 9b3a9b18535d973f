/* bcurve diagnose: where simulation and measured runs disagree, which
 * physical effect is missing, and the model with it (docs/diagnose.md; the
 * numerics are lib/diagnose). */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include <jansson.h>

#include "args.h"
#include "dg_files.h"
#include "dg_report.h"
#include "diagnose/diagnose.h"
#include "io/measured_csv.h"
#include "io/summary_csv.h"
#include "io/train_file.h"

#define CMD "diagnose"

static const char help[] =
    "usage: bcurve diagnose --train FILE RUN.csv [RUN.csv ...] [OPTIONS]\n"
    "       bcurve diagnose --train FILE --summary TABLE.csv [OPTIONS]\n"
    "\n"
    "Simulate every measured run (FORMATS.md section 1) from its speed at the brake\n"
    "command, find where the model and the runs disagree, fit each effect of the\n"
    "library (friction_fade, low_adhesion, brake_delay, pressure_shortfall,\n"
    "gradient, running_resistance) on top of the calibrated nuisances (mass\n"
    "within 3 %, Davis within 20 %, each run's initial speed within 1 m/s), and\n"
    "name an effect only when the evidence is decisive (docs/diagnose.md).\n"
    "\n"
    "  --train FILE          the model's train file\n"
    "  --summary TABLE.csv   runs given only as speed at the command and stopping\n"
    "                        distance: a CSV with the header\n"
    "                        name,brake,v0_kmh,stop_distance_m (brake: emergency,\n"
    "                        service or service:DEMAND)\n"
    "  --out DIR             write DIR/diagnosis.json, DIR/report.html (SVG\n"
    "                        plots), DIR/model.json (the updated train file) and\n"
    "                        DIR/residuals.csv\n"
    "  --model-out FILE      write the updated train file here (default with --out:\n"
    "                        DIR/model.json)\n"
    "  --json                print the diagnosis as one JSON object\n"
    "  --dt-s DT             simulation step, 0.001..0.05 s (default 0.01)\n"
    "  --max-effects N       effects named at most, 0..3 (default 3)\n"
    "  --no-loo              skip the leave-one-run-out confirmation\n"
    "  --help                this text\n"
    "\n"
    "Exit codes: 0 diagnosis done (whatever the verdict), 1 a file unreadable or\n"
    "a run the model cannot simulate, 2 wrong arguments.\n";

#define MAX_FILES BC_DG_MAX_RUNS

typedef struct dg_args {
    const char *train_path, *summary_path, *out_dir, *model_out;
    const char *runs[MAX_FILES];
    int n_runs;
    int json;
    bc_dg_options opt;
} dg_args;

static int parse_args(int argc, char **argv, dg_args *a)
{
    memset(a, 0, sizeof *a);
    bc_dg_options_default(&a->opt);
    for (int i = 1; i < argc; i++) {
        const char *val = NULL;
        int m;
        if (bc_args_is_help(argv[i])) {
            fputs(help, stdout);
            return 1;
        }
        if ((m = BC_ARGS_OPT("--train")) != 0) {
            if (m < 0)
                return -1;
            a->train_path = val;
        } else if ((m = BC_ARGS_OPT("--summary")) != 0) {
            if (m < 0)
                return -1;
            a->summary_path = val;
        } else if ((m = BC_ARGS_OPT("--out")) != 0) {
            if (m < 0)
                return -1;
            a->out_dir = val;
        } else if ((m = BC_ARGS_OPT("--model-out")) != 0) {
            if (m < 0)
                return -1;
            a->model_out = val;
        } else if (strcmp(argv[i], "--json") == 0) {
            a->json = 1;
        } else if (strcmp(argv[i], "--no-loo") == 0) {
            a->opt.leave_one_out = 0;
        } else if ((m = BC_ARGS_OPT("--dt-s")) != 0) {
            if (m < 0 || bc_args_number_in(CMD, "--dt-s", val, 0.001, 0.05, &a->opt.dt_s) < 0)
                return -1;
        } else if ((m = BC_ARGS_OPT("--max-effects")) != 0) {
            long n;
            if (m < 0 || bc_args_whole_in(CMD, "--max-effects", val, 0, BC_DG_MAX_NAMED, &n) < 0)
                return -1;
            a->opt.max_named = (int)n;
        } else if (argv[i][0] == '-' && argv[i][1] != '\0') {
            bc_args_error(CMD, "unknown argument '%s' (try 'bcurve diagnose --help')", argv[i]);
            return -1;
        } else {
            if (a->n_runs == MAX_FILES) {
                bc_args_error(CMD, "at most %d runs", MAX_FILES);
                return -1;
            }
            a->runs[a->n_runs++] = argv[i];
        }
    }
    if (!a->train_path) {
        bc_args_error(CMD, "--train is required");
        return -1;
    }
    if ((a->n_runs == 0) == (a->summary_path == NULL)) {
        bc_args_error(CMD, "give either measured runs (RUN.csv ...) or --summary TABLE.csv");
        return -1;
    }
    return 0;
}

/* --summary (lib/io/summary_csv.h). */
static int read_summary(const char *path, bc_dg_run *runs, int *ret_n)
{
    bc_summary_row rows[BC_SUMMARY_MAX_ROWS];
    char err[512];
    int n = bc_summary_read(path, rows, err, sizeof err);
    *ret_n = 0;
    if (n < 0) {
        bc_args_error(CMD, "%s", err);
        return -1;
    }
    for (int i = 0; i < n; i++) {
        if (bc_dg_run_summary(rows[i].name, rows[i].mode, rows[i].demand, rows[i].v0_mps,
                              rows[i].stop_distance_m, &runs[i]) < 0) {
            bc_args_error(CMD, "%s: run %s: out of memory", path, rows[i].name);
            return -1;
        }
        *ret_n = i + 1;
    }
    return 0;
}

static int read_runs(const dg_args *a, bc_dg_run *runs, int *ret_n)
{
    if (a->summary_path)
        return read_summary(a->summary_path, runs, ret_n);
    char err[BC_MEASURED_ERR_MAX];
    for (int i = 0; i < a->n_runs; i++) {
        bc_measured_run m;
        if (bc_measured_run_read(a->runs[i], &m, err, sizeof err) < 0) {
            bc_args_error(CMD, "%s", err);
            *ret_n = i;
            return -1;
        }
        int rc = bc_dg_run_from_measured(&m, a->runs[i], &runs[i], err, sizeof err);
        bc_measured_run_free(&m);
        if (rc < 0) {
            bc_args_error(CMD, "%s", err);
            *ret_n = i;
            return -1;
        }
        if (m.n_unknown > 0)
            fprintf(stderr, "bcurve diagnose: %s: %zu unknown column(s) ignored\n", a->runs[i],
                    m.n_unknown);
    }
    *ret_n = a->n_runs;
    return 0;
}

/* Every run must be simulable with the model as given, else the name of
 * the first that is not. */
static int check_runs(const bc_train *t, const bc_dg_run *runs, int n_runs, double dt_s)
{
    bc_dg_work w = {NULL, 0, 0};
    int rc = 0;
    for (int i = 0; i < n_runs && rc == 0; i++) {
        bc_dg_sim s;
        rc = bc_dg_sim_alloc(&runs[i], &s);
        if (rc == 0)
            rc = bc_dg_simulate(t, &runs[i], runs[i].v0_mps, dt_s, &w, &s);
        bc_dg_sim_free(&s);
        if (rc == -ETIME)
            bc_args_error(CMD,
                          "%s: the model as given does not stop from %.1f km/h within 600 s "
                          "(%s, demand %g: too weak a command for this train?)",
                          runs[i].name, runs[i].v0_mps * 3.6,
                          runs[i].mode == BC_BRAKE_EMERGENCY ? "emergency" : "service",
                          runs[i].demand);
        else if (rc < 0)
            bc_args_error(CMD, "%s: the model as given cannot simulate this run: %s", runs[i].name,
                          strerror(-rc));
    }
    bc_dg_work_free(&w);
    return rc;
}

static void print_text(const bc_dg_result *r, const bc_dg_run *runs, int n_runs)
{
    const bc_dg_effect_def *d = bc_dg_effect_defs();
    printf("verdict: %s", bc_dg_verdict_name(r->verdict));
    for (int k = 0; k < r->n_named; k++)
        printf("%s%s", k ? ", " : " (", d[r->named[k]].name);
    printf("%s\n", r->n_named ? ")" : "");
    if (r->ambiguous[0] >= 0)
        printf("could not tell apart: %s and %s\n", d[r->ambiguous[0]].name,
               d[r->ambiguous[1]].name);
    printf("nuisances: mass x %.4f, Davis x %.3f\n", r->final.mass_factor, r->final.davis_factor);
    printf("%-5s %-20s %10s  %s\n", "round", "candidate", "delta_BIC", "parameters (95 %)");
    for (int i = 0; i < r->n_candidates; i++) {
        const bc_dg_candidate *c = &r->candidates[i];
        printf("%-5d %-20s %10.1f ", c->round, d[c->effect].name, c->delta_bic);
        for (int k = 0; k < d[c->effect].n_params; k++)
            printf(" %s=%.4g [%.4g, %.4g]", d[c->effect].params[k].key, c->value[k], c->ci_lo[k],
                   c->ci_hi[k]);
        printf("%s\n", c->named ? "  <- named" : "");
    }
    if (r->n_failed_candidates)
        printf("left out: %d candidate fit(s) with which a run could not be simulated (no stop)\n",
               r->n_failed_candidates);
    printf("%-32s %14s %14s %14s %14s\n", "run", "rms_before", "rms_after", "stop_err_before",
           "stop_err_after");
    for (int i = 0; i < n_runs; i++)
        printf("%-32.32s %12.4f %s %12.4f %s %12.2f m %12.2f m\n", runs[i].name,
               r->gap_before.run[i].rms_speed_mps, "m/s", r->gap_after.run[i].rms_speed_mps, "m/s",
               r->gap_before.run[i].stop_distance_error_m,
               r->gap_after.run[i].stop_distance_error_m);
    printf("%-32s %12.4f m/s %12.4f m/s %12.2f m %12.2f m\n", "overall",
           r->gap_before.rms_speed_mps, r->gap_after.rms_speed_mps,
           r->gap_before.stop_distance_error_m, r->gap_after.stop_distance_error_m);
}

int bc_cmd_diagnose(int argc, char **argv)
{
    dg_args a;
    int rc = parse_args(argc, argv, &a);
    if (rc != 0)
        return rc > 0 ? BC_EXIT_OK : BC_EXIT_USAGE;
    char err[512], path[4096];
    int exit_code = BC_EXIT_FAILURE, n_runs = 0;
    bc_dg_run runs[BC_DG_MAX_RUNS];
    memset(runs, 0, sizeof runs);
    bc_train *t = malloc(sizeof *t), *after = malloc(sizeof *after);
    bc_dg_result *res = calloc(1, sizeof *res);
    json_t *model_doc = NULL, *out = NULL;
    if (!t || !after || !res) {
        bc_args_error(CMD, "out of memory");
        goto done;
    }
    if (bc_train_file_read(a.train_path, NULL, 0, t, err, sizeof err) < 0) {
        bc_args_error(CMD, "%s", err);
        goto done;
    }
    if (read_runs(&a, runs, &n_runs) < 0)
        goto done;
    if (check_runs(t, runs, n_runs, a.opt.dt_s) < 0)
        goto done;
    rc = bc_dg_diagnose(t, runs, n_runs, &a.opt, res);
    if (rc < 0) {
        bc_args_error(CMD, "the diagnosis failed: %s", strerror(-rc));
        goto done;
    }
    if (a.out_dir && mkdir(a.out_dir, 0777) < 0 && errno != EEXIST) {
        bc_args_error(CMD, "%s: cannot create: %s", a.out_dir, strerror(errno));
        goto done;
    }
    const char *model_path = a.model_out;
    if (!model_path && a.out_dir) {
        snprintf(path, sizeof path, "%s/model.json", a.out_dir);
        model_path = path;
    }
    char source[256];
    snprintf(source, sizeof source, "bcurve diagnose on %d run(s): verdict %s", n_runs,
             bc_dg_verdict_name(res->verdict));
    json_t *doc = NULL;
    if (bc_train_file_write_scaled(a.train_path, res->final.mass_factor, res->final.davis_factor,
                                   &res->final.effects, source, model_path, &doc, err,
                                   sizeof err) < 0) {
        bc_args_error(CMD, "%s", err);
        goto done;
    }
    model_doc = doc;
    if (bc_dg_result_train(t, res, after) < 0) {
        bc_args_error(CMD, "the diagnosed model is out of range");
        goto done;
    }
    out = bc__dg_report_json(res, runs, n_runs, a.train_path, model_path, model_doc);
    if (a.out_dir) {
        if (bc__dg_report_files(a.out_dir, out, res, t, after, runs, n_runs, a.opt.dt_s, err,
                                sizeof err) < 0) {
            bc_args_error(CMD, "%s", err);
            goto done;
        }
    }
    if (a.json) {
        char *s = json_dumps(out, JSON_INDENT(2) | JSON_REAL_PRECISION(8));
        if (s)
            puts(s);
        free(s);
    } else {
        print_text(res, runs, n_runs);
        if (model_path)
            printf("model: %s\n", model_path);
    }
    exit_code = BC_EXIT_OK;
done:
    json_decref(out);
    json_decref(model_doc);
    for (int i = 0; i < n_runs; i++)
        bc_dg_run_free(&runs[i]);
    free(t);
    free(after);
    free(res);
    return exit_code;
}
