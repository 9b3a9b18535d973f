/* bcurve sweep: the data-generation study of docs/model.md section 8 (design
 * note docs/sweep.md): every ride of a wagons x friction x traction grid
 * along one speed profile, or one shard of it, written as compressed CSV
 * tables with a JSON manifest (docs/formats.md section 5). */
#include <errno.h>
#include <jansson.h>
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "args.h"
#include "sweep/grid.h"
#include "sweep/profile.h"
#include "sweep/run.h"
#include "sweep/sweep.h"
#include "sweep_manifest.h"

#define CMD "sweep"
#define PROFILE_MAX_BYTES (16u << 20)

typedef struct sweep_args {
    const char *profile_path, *out_dir;
    long long ax_lo[3], ax_hi[3], ax_step[3];
    const char *ax_text[3]; /* as given, for messages */
    double duration_s, dt_s, sample_s;
    unsigned long long seed;
    long shard_i, shard_n;
    int threads, zstd_level, quiet;
    bc_adhesion_model adhesion;
} sweep_args;

/* Axis units per value: wagons 1, friction 1e-6, traction 1e-6 kN. */
static const double axis_scale[3] = {1.0, 1e6, 1e6};
static const char *const axis_option[3] = {"--wagons", "--friction", "--traction-kn"};

/* One number of an axis in integer units; -1 when not on the unit grid. */
static int axis_units(const char *text, double scale, long long *ret)
{
    char *end;
    errno = 0;
    double v = strtod(text, &end);
    if (end == text || *end != '\0' || errno || !isfinite(v) || fabs(v) * scale > 1e15)
        return -1;
    double u = v * scale;
    if (fabs(u - nearbyint(u)) > 1e-6 * (fabs(u) > 1.0 ? fabs(u) : 1.0))
        return -1;
    *ret = llround(u);
    return 0;
}

/* LO:HI[:STEP] for axis a (step defaults to one unit of the study). */
static int parse_axis(sweep_args *s, int a, const char *val)
{
    static const char *const default_step[3] = {"1", "0.01", "1"};
    char buf[3][64];
    int n = 0;
    const char *p = val;
    for (;;) {
        const char *c = strchr(p, ':');
        size_t len = c ? (size_t)(c - p) : strlen(p);
        if (n == 3 || len == 0 || len >= sizeof buf[0]) {
            n = -1;
            break;
        }
        memcpy(buf[n], p, len);
        buf[n++][len] = '\0';
        if (!c)
            break;
        p = c + 1;
    }
    if (n < 2) {
        bc_args_error(CMD, "%s: '%s' is not LO:HI or LO:HI:STEP", axis_option[a], val);
        return -1;
    }
    if (n == 2)
        snprintf(buf[2], sizeof buf[2], "%s", default_step[a]);
    long long u[3];
    for (int i = 0; i < 3; i++) {
        if (axis_units(buf[i], axis_scale[a], &u[i]) < 0) {
            bc_args_error(CMD, "%s: '%s' in '%s' is not a number on the %s grid", axis_option[a],
                          buf[i], val, a == 0 ? "whole-number" : (a == 1 ? "1e-6" : "1e-6 kN"));
            return -1;
        }
    }
    if (u[1] < u[0] || u[2] <= 0) {
        bc_args_error(CMD, "%s: '%s' needs LO <= HI and STEP > 0", axis_option[a], val);
        return -1;
    }
    s->ax_text[a] = val;
    s->ax_lo[a] = u[0];
    s->ax_hi[a] = u[1];
    s->ax_step[a] = u[2];
    return 0;
}

static int parse_shard(const char *val, long *ret_i, long *ret_n)
{
    char *end;
    errno = 0;
    long i = strtol(val, &end, 10);
    if (end == val || *end != '/' || errno)
        goto bad;
    const char *q = end + 1;
    long n = strtol(q, &end, 10);
    if (end == q || *end != '\0' || errno)
        goto bad;
    if (n < 1 || n > BC_SWEEP_MAX_SHARDS || i < 1 || i > n) {
        bc_args_error(CMD, "--shard: '%s' needs 1 <= I <= N <= %ld", val, BC_SWEEP_MAX_SHARDS);
        return -1;
    }
    *ret_i = i;
    *ret_n = n;
    return 0;
bad:
    bc_args_error(CMD, "--shard: '%s' is not I/N (for example 3/10)", val);
    return -1;
}

/* A multiple of dt: the number of steps, or -1. */
static long steps_of(double t_s, double dt_s)
{
    double k = t_s / dt_s;
    if (fabs(k - nearbyint(k)) > 1e-6 * (k > 1.0 ? k : 1.0))
        return -1;
    return lround(k);
}

static int opt_axis(const char *cmd, const char *option, const char *val, void *args)
{
    (void)cmd;
    int k = 0;
    while (k < 2 && strcmp(option, axis_option[k]) != 0)
        k++;
    return parse_axis(args, k, val);
}

static int opt_seed(const char *cmd, const char *option, const char *val, void *args)
{
    return bc_args_seed(cmd, option, val, &((sweep_args *)args)->seed);
}

static int opt_shard(const char *cmd, const char *option, const char *val, void *args)
{
    (void)cmd;
    (void)option;
    sweep_args *a = args;
    return parse_shard(val, &a->shard_i, &a->shard_n);
}

static int opt_compress(const char *cmd, const char *option, const char *val, void *args)
{
    sweep_args *a = args;
    if (strcmp(val, "none") == 0) {
        a->zstd_level = 0;
    } else if (strcmp(val, "zstd") != 0) {
        bc_args_error(cmd, "%s: '%s' is not zstd or none", option, val);
        return -1;
    } else if (a->zstd_level == 0) {
        a->zstd_level = 3;
    }
    return 0;
}

static int opt_adhesion(const char *cmd, const char *option, const char *val, void *args)
{
    sweep_args *a = args;
    bc_adhesion_model md;
    if (strcmp(val, "constant") == 0) {
        a->adhesion = BC_ADHESION_NONE;
    } else if (bc_adhesion_model_from_name(val, &md) < 0 || md == BC_ADHESION_NONE) {
        bc_args_error(cmd,
                      "%s: '%s' is not constant or an adhesion model (bochet, italian, zhang, "
                      "chinese-diesel, chinese-electric, german, japanese, renfe)",
                      option, val);
        return -1;
    } else {
        a->adhesion = md;
    }
    return 0;
}

#define F(field) offsetof(sweep_args, field)
static const bc_opt opts[] = {
    {"--profile", NULL, BC_OPT_IN, F(profile_path), 0, 0, 0, BC_OPT_REQUIRED, NULL, "FILE",
     "speed profile, CSV t_s,v_max_kmh (docs/sweep.md;\nsim-feeds/profiles/freight-1h.csv)"},
    {"--out", "--out-dir", BC_OPT_OUTDIR, F(out_dir), 0, 0, 0, BC_OPT_REQUIRED, NULL, "DIR",
     "output directory (created if missing)"},
    {"--wagons", NULL, BC_OPT_FN, 0, 0, 0, 0, 0, opt_axis, "LO:HI[:STEP]",
     "wagon counts, 1..40 (default 1:40)"},
    {"--friction", NULL, BC_OPT_FN, 0, 0, 0, 0, 0, opt_axis, "LO:HI[:STEP]",
     "friction coefficients, 0 < mu <= 1\n(default 0.05:0.78:0.01)"},
    {"--traction-kn", NULL, BC_OPT_FN, 0, 0, 0, 0, 0, opt_axis, "LO:HI[:STEP]",
     "maximum traction force in kN (default\n200:399:1, the study's 200 values)"},
    {"--duration-s", NULL, BC_OPT_NUM, F(duration_s), 0, 1e-3, 1e6, 0, NULL, "T",
     "ride duration, a multiple of dt (default 3600)"},
    {"--dt-s", NULL, BC_OPT_NUM, F(dt_s), 0, 1e-3, 1.0, 0, NULL, "DT",
     "time step, 0.001..1 s (default 0.1)"},
    {"--sample-s", NULL, BC_OPT_NUM, F(sample_s), 0, 0.0, 1e6, 0, NULL, "S",
     "write the time-series table every S seconds (a\nmultiple of dt); default 0: no time series "
     "(40 to\n100 kB per ride at 1 s: the full sweep would be\nabout 40 GB compressed)"},
    {"--seed", NULL, BC_OPT_FN, 0, 0, 0, 0, 0, opt_seed, "S",
     "seed of the wagon pool and the consists,\n0..2^63-1 (default 1)"},
    {"--shard", NULL, BC_OPT_FN, 0, 0, 0, 0, 0, opt_shard, "I/N",
     "run only shard I of N (1 <= I <= N <= 1000000):\ncontiguous ride ranges, disjoint, covering "
     "the grid\n(default 1/1)"},
    {"--threads", NULL, BC_OPT_INT, F(threads), 0, 1, BC_SWEEP_MAX_THREADS, 0, NULL, "N",
     "worker threads, 1..256 (default: the online CPUs);\nthe output is byte-identical for any N"},
    {"--adhesion", NULL, BC_OPT_FN, 0, 0, 0, 0, 0, opt_adhesion, "MODEL",
     "shape of the adhesion limit over speed: constant\n(default: the swept coefficient at every "
     "speed) or\nan adhesion model (bochet, german, ...) whose\nstandstill value is the swept "
     "coefficient"},
    {"--compress", NULL, BC_OPT_FN, 0, 0, 0, 0, 0, opt_compress, "zstd|none",
     "table compression (default zstd)"},
    {"--zstd-level", NULL, BC_OPT_INT, F(zstd_level), 0, 1, 19, 0, NULL, "N", "1..19 (default 3)"},
    {"--quiet", NULL, BC_OPT_FLAG, F(quiet), 0, 0, 0, 0, NULL, NULL,
     "no progress on stderr (shown only when it is a\nterminal) and no closing summary line"},
};
#undef F

static int check_args(const bc_cmd_spec *spec, void *args, unsigned long long given)
{
    const char *cmd = spec->name;
    (void)given;
    const sweep_args *a = args;
    if (steps_of(a->duration_s, a->dt_s) < 1) {
        bc_args_error(cmd, "--duration-s: %g is not a positive multiple of --dt-s %g",
                      a->duration_s, a->dt_s);
        return -1;
    }
    if (a->sample_s > 0.0 && steps_of(a->sample_s, a->dt_s) < 1) {
        bc_args_error(cmd, "--sample-s: %g is not a positive multiple of --dt-s %g", a->sample_s,
                      a->dt_s);
        return -1;
    }
    return 0;
}

static const bc_cmd_spec spec = {
    CMD,
    "usage: bcurve sweep --profile FILE --out DIR [OPTIONS]\n",
    "Ride a freight train along a speed profile for every point of a grid of\n"
    "wagon counts, wheel-rail friction coefficients and maximum traction forces\n"
    "(docs/model.md section 8; docs/sweep.md): each ride's consist is drawn from a\n"
    "seeded pool of 500 wagons (12-90 t, braking efficiency 0.75-0.95), a\n"
    "two-point controller brakes in proportion to the overspeed (venting the\n"
    "brake pipe, 250 m/s along the train, cylinders rate-limited) or applies\n"
    "traction in proportion to the underspeed, never both; brake and traction\n"
    "forces are limited by the friction coefficient times the weight.\n"
    "Writes, per shard, DIR/rides/, DIR/events/ (and with --sample-s\n"
    "DIR/series/) PART.csv.zst and DIR/manifest/PART.json, PART being\n"
    "part-IIIIII-of-NNNNNN. Progress with rate and ETA on stderr when it is a\n"
    "terminal, and a summary line at the end.\n"
    "The defaults are the study's full sweep: 40 x 74 x 200 = 592,000 rides.\n",
    opts,
    sizeof opts / sizeof opts[0],
    NULL,
    check_args,
    "Exit codes: 0 done, 1 profile unreadable or malformed, output not written,\n"
    "2 wrong arguments.\n",
};

static void args_default(sweep_args *a)
{
    memset(a, 0, sizeof *a);
    const long long lo[3] = {1, 50000, 200000000}, hi[3] = {40, 780000, 399000000},
                    step[3] = {1, 10000, 1000000};
    static const char *const text[3] = {"1:40", "0.05:0.78:0.01", "200:399:1"};
    for (int k = 0; k < 3; k++) {
        a->ax_text[k] = text[k];
        a->ax_lo[k] = lo[k];
        a->ax_hi[k] = hi[k];
        a->ax_step[k] = step[k];
    }
    a->duration_s = 3600.0;
    a->dt_s = 0.1;
    a->seed = 1;
    a->shard_i = a->shard_n = 1;
    long ncpu = sysconf(_SC_NPROCESSORS_ONLN);
    a->threads = ncpu < 1 ? 1 : (ncpu > BC_SWEEP_MAX_THREADS ? BC_SWEEP_MAX_THREADS : (int)ncpu);
    a->zstd_level = 3;
    a->adhesion = BC_ADHESION_NONE;
}

/* Read the whole profile file; 0 or -1 after a message naming the file. */
static int read_profile(const char *path, bc_sweep_profile *ret)
{
    FILE *f = fopen(path, "rb");
    if (!f) {
        fprintf(stderr, "bcurve " CMD ": %s: cannot open: %s\n", path, strerror(errno));
        return -1;
    }
    char *buf = malloc(PROFILE_MAX_BYTES + 1);
    size_t n = buf ? fread(buf, 1, PROFILE_MAX_BYTES + 1, f) : 0;
    int bad_read = ferror(f);
    fclose(f);
    if (!buf || bad_read || n > PROFILE_MAX_BYTES) {
        fprintf(stderr, "bcurve " CMD ": %s: %s\n", path,
                !buf ? "out of memory" : (bad_read ? "read error" : "larger than 16 MiB"));
        free(buf);
        return -1;
    }
    char err[BC_SWEEP_PROFILE_ERR_MAX];
    int rc = bc_sweep_profile_parse(buf, n, path, ret, err, sizeof err);
    free(buf);
    if (rc < 0) {
        fprintf(stderr, "bcurve " CMD ": %s\n", err);
        return -1;
    }
    return 0;
}

int bc_cmd_sweep(int argc, char **argv)
{
    sweep_args a;
    args_default(&a);
    int pr = bc_args_parse(&spec, argc, argv, &a);
    if (pr != BC_ARGS_CONTINUE)
        return pr;

    bc_sweep_axis ax[3];
    bc_sweep_grid grid;
    static const char *const range[3] = {"1..40", "(0, 1]", "above 0"};
    for (int k = 0; k < 3; k++) {
        bc_sweep_axis_init(&ax[k], a.ax_lo[k], a.ax_hi[k], a.ax_step[k], axis_scale[k]);
        double first = bc_sweep_axis_value(&ax[k], 0);
        double last = bc_sweep_axis_value(&ax[k], ax[k].n - 1);
        int bad = k == 0 ? (first < 1.0 || last > BC_SWEEP_MAX_WAGONS)
                         : (!(first > 0.0) || (k == 1 && last > 1.0));
        if (bad) {
            bc_args_error(CMD, "%s: '%s' has values outside %s", axis_option[k], a.ax_text[k],
                          range[k]);
            return BC_EXIT_USAGE;
        }
    }
    if (bc_sweep_grid_init(&grid, &ax[0], &ax[1], &ax[2]) < 0) {
        bc_args_error(CMD,
                      "--wagons '%s' x --friction '%s' x --traction-kn '%s': more than 1e12 "
                      "rides",
                      a.ax_text[0], a.ax_text[1], a.ax_text[2]);
        return BC_EXIT_USAGE;
    }
    int rc;
    bc_sweep_config cfg;
    bc_sweep_config_default(&cfg);
    cfg.dt_s = a.dt_s;
    cfg.duration_s = a.duration_s;
    cfg.adhesion = a.adhesion;
    if (bc_sweep_config_check(&cfg) < 0) {
        bc_args_error(CMD, "--dt-s %g, --duration-s %g: more than 1e9 steps", a.dt_s, a.duration_s);
        return BC_EXIT_USAGE;
    }
    long long first, n;
    bc_sweep_shard_range(grid.n_rides, a.shard_i, a.shard_n, &first, &n);

    bc_sweep_profile *profile = malloc(sizeof *profile);
    bc_sweep_pool *pool = malloc(sizeof *pool);
    bc_sweep_outputs outs;
    int exit_code = BC_EXIT_FAILURE;
    if (!profile || !pool) {
        fprintf(stderr, "bcurve " CMD ": out of memory\n");
        goto done;
    }
    if (read_profile(a.profile_path, profile) < 0)
        goto done;
    bc_sweep_pool_init(pool, a.seed);

    bc_sweep_job job = {
        .cfg = &cfg,
        .profile = profile,
        .pool = pool,
        .grid = &grid,
        .seed = a.seed,
        .first = first,
        .n = n,
        .n_threads = a.threads,
        .sample_every_steps = a.sample_s > 0.0 ? steps_of(a.sample_s, a.dt_s) : 0,
        .zstd_level = a.zstd_level,
    };
    if (bc_sweep_outputs_open(&outs, a.out_dir, a.shard_i, a.shard_n, a.zstd_level > 0,
                              job.sample_every_steps > 0) < 0)
        goto done;
    for (int t = 0; t < BC_TABLES; t++)
        job.out[t] = outs.f[t];
    bc_progress p;
    bc_progress_init(&p, CMD, "rides", a.quiet, 1);
    job.progress = bc_progress_cb;
    job.progress_ctx = &p;
    char err[256];
    rc = bc_sweep_job_run(&job, err, sizeof err);
    bc_progress_end(&p);
    if (rc < 0) {
        fprintf(stderr, "bcurve " CMD ": %s: %s\n", a.out_dir, err);
        bc_sweep_outputs_abort(&outs);
        goto done;
    }
    struct timespec end;
    clock_gettime(CLOCK_MONOTONIC, &end);
    double el = (double)end.tv_sec + 1e-9 * (double)end.tv_nsec - p.start_s;
    if (!a.quiet)
        fprintf(stderr, "bcurve " CMD ": shard %ld/%ld: %lld rides in %.1f s (%.1f rides/s)\n",
                a.shard_i, a.shard_n, n, el, el > 0 ? (double)n / el : 0.0);
    bc_sweep_manifest man = {
        .cfg = &cfg,
        .grid = &grid,
        .profile = profile,
        .profile_path = a.profile_path,
        .seed = a.seed,
        .shard_i = a.shard_i,
        .shard_n = a.shard_n,
        .first = first,
        .n = n,
        .sample_s = a.sample_s,
        .zstd_level = a.zstd_level,
        .job = &job,
    };
    if (bc_sweep_outputs_finish(&outs, &man) < 0)
        goto done;
    exit_code = BC_EXIT_OK;
done:
    free(profile);
    free(pool);
    return exit_code;
}
