/* bcurve synth: measured-run CSVs from the model plus hidden effects, a
 * nuisance mismatch and white or coloured noise (docs/diagnose.md, "Proof
 * on hidden effects"). */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "args.h"
#include "dg_files.h"
#include "diagnose/dgrun.h"
#include "diagnose/synth.h"
#include "io/measured_csv.h"
#include "io/train_file.h"

#include <jansson.h>

#define CMD "synth"
#define MAX_RUNS 32

static const char help[] =
    "usage: bcurve synth --train FILE --out-dir DIR --run SPEC [--run SPEC ...] [OPTIONS]\n"
    "\n"
    "Write measured-run CSVs (FORMATS.md section 1) of simulated stops of a train\n"
    "with hidden effects, a nuisance mismatch and measurement noise: the data on\n"
    "which bcurve diagnose is proved. DIR/run-NN.csv per run and DIR/truth.json\n"
    "(what was hidden; bcurve diagnose never reads it).\n"
    "\n"
    "  --train FILE          the model's train file\n"
    "  --out-dir DIR         output directory (created)\n"
    "  --run SPEC            emergency:V0_KMH or service:DEMAND:V0_KMH, repeatable\n"
    "  --effect N.K=V        a hidden effect parameter, e.g. friction_fade.loss=0.1,\n"
    "                        brake_delay.extra_s=0.5 (names of docs/diagnose.md),\n"
    "                        repeatable\n"
    "  --mass-factor F       true mass / modelled mass (default 1), 0.5..2\n"
    "  --davis-factor F      true / modelled Davis coefficients (default 1), 0.1..5\n"
    "  --noise KIND          coloured (default: AR(1), phi 0.9 speed, 0.8 pressure)\n"
    "                        or white\n"
    "  --sigma-v S           speed noise, stationary sd in m/s (default 0.05)\n"
    "  --phi-v P             speed noise AR(1) coefficient (overrides --noise)\n"
    "  --sigma-p S           cylinder-pressure noise in bar (default 0.03)\n"
    "  --no-pressure         leave out the p_bc_bar column\n"
    "  --sample-s S          sample interval, 0.001..1 s (default 0.1)\n"
    "  --seed N              noise seed (default 1); run k uses seed N * 1000 + k\n"
    "  --help                this text\n"
    "\n"
    "Exit codes: 0 written, 1 train unreadable, no stop or a file not written,\n"
    "2 wrong arguments.\n";

typedef struct run_spec {
    bc_brake_mode mode;
    double demand, v0_kmh;
} run_spec;

typedef struct synth_args {
    const char *train_path, *out_dir;
    int n_runs;
    run_spec runs[MAX_RUNS];
    bc_effects fx;
    double mass_factor, davis_factor;
    bc_dg_synth synth;
    int white, have_phi_v;
    double phi_v;
    long seed;
} synth_args;

static int parse_run(const char *val, run_spec *ret)
{
    run_spec r = {BC_BRAKE_EMERGENCY, 1.0, 0.0};
    char *end;
    const char *p;
    if (strncmp(val, "emergency:", 10) == 0) {
        p = val + 10;
    } else if (strncmp(val, "service:", 8) == 0) {
        r.mode = BC_BRAKE_SERVICE;
        r.demand = strtod(val + 8, &end);
        if (end == val + 8 || *end != ':' || !(r.demand > 0.0 && r.demand <= 1.0))
            goto bad;
        p = end + 1;
    } else {
        goto bad;
    }
    r.v0_kmh = strtod(p, &end);
    if (end == p || *end != '\0' || !(r.v0_kmh > 0.0 && r.v0_kmh <= 400.0))
        goto bad;
    *ret = r;
    return 0;
bad:
    bc_args_error(CMD,
                  "--run: '%s' is not emergency:V0_KMH or service:DEMAND:V0_KMH "
                  "(0 < DEMAND <= 1, 0 < V0_KMH <= 400)",
                  val);
    return -1;
}

static int parse_args(int argc, char **argv, synth_args *a)
{
    memset(a, 0, sizeof *a);
    a->mass_factor = a->davis_factor = 1.0;
    a->seed = 1;
    bc_dg_synth_default(&a->synth);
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
        } else if ((m = BC_ARGS_OPT("--out-dir")) != 0) {
            if (m < 0)
                return -1;
            a->out_dir = val;
        } else if ((m = BC_ARGS_OPT("--run")) != 0) {
            if (m < 0)
                return -1;
            if (a->n_runs == MAX_RUNS) {
                bc_args_error(CMD, "--run: at most %d runs", MAX_RUNS);
                return -1;
            }
            if (parse_run(val, &a->runs[a->n_runs++]) < 0)
                return -1;
        } else if ((m = BC_ARGS_OPT("--effect")) != 0) {
            if (m < 0 || bc__dg_parse_effect(CMD, val, &a->fx) < 0)
                return -1;
        } else if ((m = BC_ARGS_OPT("--mass-factor")) != 0) {
            if (m < 0 ||
                bc_args_number_in(CMD, "--mass-factor", val, 0.5, 2.0, &a->mass_factor) < 0)
                return -1;
        } else if ((m = BC_ARGS_OPT("--davis-factor")) != 0) {
            if (m < 0 ||
                bc_args_number_in(CMD, "--davis-factor", val, 0.1, 5.0, &a->davis_factor) < 0)
                return -1;
        } else if ((m = BC_ARGS_OPT("--noise")) != 0) {
            if (m < 0)
                return -1;
            if (strcmp(val, "white") == 0) {
                a->white = 1;
            } else if (strcmp(val, "coloured") != 0 && strcmp(val, "colored") != 0) {
                bc_args_error(CMD, "--noise: '%s' is not coloured or white", val);
                return -1;
            }
        } else if ((m = BC_ARGS_OPT("--sigma-v")) != 0) {
            if (m < 0 ||
                bc_args_number_in(CMD, "--sigma-v", val, 0.0, 5.0, &a->synth.noise.sigma_v_mps) < 0)
                return -1;
        } else if ((m = BC_ARGS_OPT("--phi-v")) != 0) {
            if (m < 0 || bc_args_number_in(CMD, "--phi-v", val, 0.0, 0.999, &a->phi_v) < 0)
                return -1;
            a->have_phi_v = 1;
        } else if ((m = BC_ARGS_OPT("--sigma-p")) != 0) {
            if (m < 0 ||
                bc_args_number_in(CMD, "--sigma-p", val, 0.0, 2.0, &a->synth.noise.sigma_p_bar) < 0)
                return -1;
        } else if (strcmp(argv[i], "--no-pressure") == 0) {
            a->synth.pressure = 0;
        } else if ((m = BC_ARGS_OPT("--sample-s")) != 0) {
            if (m < 0 ||
                bc_args_number_in(CMD, "--sample-s", val, 0.001, 1.0, &a->synth.sample_s) < 0)
                return -1;
        } else if ((m = BC_ARGS_OPT("--seed")) != 0) {
            if (m < 0 || bc_args_whole_in(CMD, "--seed", val, 0, 1e15, &a->seed) < 0)
                return -1;
        } else {
            bc_args_error(CMD, "unknown argument '%s' (try 'bcurve synth --help')", argv[i]);
            return -1;
        }
    }
    if (!a->train_path || !a->out_dir || a->n_runs == 0) {
        bc_args_error(CMD, "--train, --out-dir and at least one --run are required");
        return -1;
    }
    if (a->white)
        a->synth.noise.phi_v = a->synth.noise.phi_p = 0.0;
    if (a->have_phi_v)
        a->synth.noise.phi_v = a->phi_v;
    return 0;
}

static int write_truth(const synth_args *a, const char *path)
{
    FILE *f = fopen(path, "w");
    if (!f)
        return -errno;
    json_t *o = json_object();
    json_object_set_new(o, "format", json_string("brakecurve-synth-truth/1"));
    json_object_set_new(o, "train", json_string(a->train_path));
    json_object_set_new(o, "effects", bc_train_file_effects_json(&a->fx));
    json_object_set_new(o, "mass_factor", json_real(a->mass_factor));
    json_object_set_new(o, "davis_factor", json_real(a->davis_factor));
    json_t *noise = json_object();
    json_object_set_new(noise, "sigma_v_mps", json_real(a->synth.noise.sigma_v_mps));
    json_object_set_new(noise, "phi_v", json_real(a->synth.noise.phi_v));
    json_object_set_new(noise, "sigma_p_bar", json_real(a->synth.noise.sigma_p_bar));
    json_object_set_new(noise, "phi_p", json_real(a->synth.noise.phi_p));
    json_object_set_new(o, "noise", noise);
    json_object_set_new(o, "seed", json_integer(a->seed));
    int rc = json_dumpf(o, f, JSON_INDENT(2) | JSON_REAL_PRECISION(10)) < 0 ? -EIO : 0;
    json_decref(o);
    if (fclose(f) != 0)
        rc = -EIO;
    return rc;
}

int bc_cmd_synth(int argc, char **argv)
{
    synth_args a;
    int rc = parse_args(argc, argv, &a);
    if (rc != 0)
        return rc > 0 ? BC_EXIT_OK : BC_EXIT_USAGE;
    char err[512], path[4096];
    bc_train *base = malloc(sizeof *base), *truth = malloc(sizeof *truth);
    int exit_code = BC_EXIT_FAILURE;
    if (!base || !truth) {
        bc_args_error(CMD, "out of memory");
        goto out;
    }
    if (bc_train_file_read(a.train_path, NULL, 0, base, err, sizeof err) < 0) {
        bc_args_error(CMD, "%s", err);
        goto out;
    }
    if (bc_dg_train_apply(base, a.mass_factor, a.davis_factor, &a.fx, truth) < 0) {
        bc_args_error(CMD, "the hidden effects or factors are out of range for this train");
        goto out;
    }
    if (mkdir(a.out_dir, 0777) < 0 && errno != EEXIST) {
        bc_args_error(CMD, "%s: cannot create: %s", a.out_dir, strerror(errno));
        goto out;
    }
    for (int k = 0; k < a.n_runs; k++) {
        bc_dg_synth p = a.synth;
        p.mode = a.runs[k].mode;
        p.demand = a.runs[k].demand;
        p.v0_mps = a.runs[k].v0_kmh / 3.6;
        p.seed = (uint64_t)a.seed * 1000u + (uint64_t)k;
        bc_measured_run run;
        rc = bc_dg_synth_run(truth, &p, &run);
        if (rc < 0) {
            bc_args_error(CMD, "run %d (%s from %g km/h): the simulation failed (error %d)", k + 1,
                          bc_brake_mode_name(p.mode), a.runs[k].v0_kmh, rc);
            goto out;
        }
        snprintf(path, sizeof path, "%s/run-%02d.csv", a.out_dir, k + 1);
        char meta[160];
        snprintf(meta, sizeof meta, "source=bcurve-synth braking=%s v0_kmh=%g seed=%llu",
                 bc_brake_mode_name(p.mode), a.runs[k].v0_kmh, (unsigned long long)p.seed);
        FILE *f = fopen(path, "w");
        rc = f ? bc_measured_run_write(f, &run, meta) : -errno;
        if (f && fclose(f) != 0)
            rc = -EIO;
        bc_measured_run_free(&run);
        if (rc < 0) {
            bc_args_error(CMD, "%s: cannot write: %s", path, strerror(-rc));
            goto out;
        }
        printf("%s\n", path);
    }
    snprintf(path, sizeof path, "%s/truth.json", a.out_dir);
    rc = write_truth(&a, path);
    if (rc < 0) {
        bc_args_error(CMD, "%s: cannot write: %s", path, strerror(-rc));
        goto out;
    }
    exit_code = BC_EXIT_OK;
out:
    free(base);
    free(truth);
    return exit_code;
}
