/* bcurve montecarlo: the distribution of one train's stopping distance
 * from one speed over its friction statistics (lib/montecarlo/montecarlo.h,
 * docs/montecarlo.md): summary as text or one JSON object, optionally an
 * SVG histogram. */
#include <errno.h>
#include <jansson.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "args.h"
#include "gamma/gamma_physics.h"
#include "io/train_file.h"
#include "montecarlo/montecarlo.h"
#include "physics/units.h"

#define CMD "montecarlo"
#define MAX_SETS 64
/* --check-curve: the curve was not shown to hold at --confidence */
#define EXIT_NOT_SHOWN 3

static const char help[] =
    "usage: bcurve montecarlo --train FILE --v0-kmh V --brake emergency|service\n"
    "                         --runs N --seed S [OPTIONS]\n"
    "\n"
    "Simulate N stops of the train described by FILE from V km/h (EN 14531\n"
    "fixed-step scheme, the train's running resistance and adhesion limit, flat\n"
    "straight track), each with every braked vehicle's shoe friction drawn from\n"
    "its friction law's prediction distribution (Student-t with the law's dof),\n"
    "and its cylinder dead time, build-up time and pressure, its adhesion limit\n"
    "and the brake pipe's propagation time drawn around the train file's values\n"
    "(lognormal factors of mean 1; docs/montecarlo.md), and report the\n"
    "distribution of the stopping distance:\n"
    "mean, standard deviation (with the mean's standard error), minimum, maximum,\n"
    "and the quantiles 0.01, 0.05, 0.5, 0.95, 0.99, 0.999 that have at least 5\n"
    "runs beyond them, each with its distribution-free 95 % interval (order\n"
    "statistics of ranks N p -/+ 1.96 sqrt(N p (1-p))) and standard error.\n"
    "Stop i draws from a generator seeded by (S, i) only: the output is the same\n"
    "for any --threads. Not sampled: mass, load, running resistance, gradient.\n"
    "\n"
    "required:\n"
    "  --train FILE          train file (brakecurve-train/1)\n"
    "  --v0-kmh V            speed at the brake command, 0 < V <= 500 km/h\n"
    "  --brake MODE          emergency or service (full service)\n"
    "  --runs N              number of simulated stops, 2..10000000\n"
    "  --seed S              generator seed, 0..2^63-1 (decimal)\n"
    "options:\n"
    "  --threads N           worker threads, 1..256 (default: the online CPUs);\n"
    "                        does not change the result\n"
    "  --correlation R       share 0..1 of a vehicle's friction residual common to\n"
    "                        all vehicles of one stop (default 1: they deviate\n"
    "                        together, which matches the spread of the KORAIL\n"
    "                        campaign; docs/montecarlo.md)\n"
    "  --sources LIST        quantities to sample, comma-separated from friction,\n"
    "                        delay, buildup, pressure, adhesion, pipe; 'all'\n"
    "                        (default) or 'none'\n"
    "  --SRC-cv X            relative spread 0..1 of source SRC (delay, buildup,\n"
    "                        pressure, adhesion, pipe; defaults 0.2, 0.125, 0.03,\n"
    "                        0.1, 0.04); 0 switches it off\n"
    "  --SRC-correlation R   share 0..1 of its variance common to all vehicles of\n"
    "                        one stop (delay, buildup, pressure, adhesion;\n"
    "                        defaults 0.5, 0.5, 0.25, 1)\n"
    "  --check-curve         check the train's physics-derived braking model at\n"
    "                        --confidence: estimate the probability that a stop\n"
    "                        (emergency, no running resistance, as the model\n"
    "                        states it) is longer than the model's distance from\n"
    "                        V, with an upper confidence bound; the curve holds\n"
    "                        when the bound is at most 1 - C\n"
    "  --confidence C        one of the M_NVEBCL levels 0.5, 0.9, 0.99, ...,\n"
    "                        0.999999999 (default 0.999999999)\n"
    "  --method M            auto (default: plain when (1 - C) N >= 50, else\n"
    "                        importance), plain or importance\n"
    "  --importance          the same as --method importance\n"
    "  --pilot-runs N        stops per cross-entropy stage, 100..1000000\n"
    "                        (default 1000)\n"
    "  --curve-v-max-kmh V   derive the model on [0, V] (default: --v0-kmh)\n"
    "  --set KEY=VALUE       override a train-file field by its path, repeatable\n"
    "  --dt-s DT             integration step, 0.0001..0.1 s (default 0.01)\n"
    "  --json                print one JSON object (runs, seed, mean_m, sd_m,\n"
    "                        mean_se_m, min_m, max_m, quantiles_m: probability ->\n"
    "                        metres, quantile_ci95_m, quantile_se_m, parameters,\n"
    "                        sources, and check with --check-curve)\n"
    "  --svg FILE            write a histogram of the distances with the mean and\n"
    "                        the quantiles marked\n"
    "  --help                this text\n"
    "\n"
    "Exit codes: 0 done (with --check-curve: and the curve holds), 1 train file\n"
    "unreadable, a friction law that cannot be sampled, no stop, no model or the\n"
    "SVG not written, 2 wrong arguments, 3 --check-curve could not show that the\n"
    "curve holds (bound above 1 - C, or importance sampling degenerate).\n";

typedef struct mc_args {
    const char *train_path, *svg_path;
    double v0_kmh;
    int have_v0, have_mode, have_runs, have_seed, json;
    bc_brake_mode mode;
    long runs;
    unsigned long long seed;
    int threads;
    double correlation, dt_s;
    const char *sets[MAX_SETS];
    size_t n_sets;
    int friction;
    bc_mc_source source[BC_MC_SOURCES];
    int check, have_confidence, level;
    double confidence, curve_v_max_kmh;
    bc_mc_check_method method;
    long pilot_runs;
} mc_args;

/* --sources LIST: 0, or -1 after a one-line error. Sources not listed are
 * off (cv 0); listed ones keep their spread (default or --SRC-cv). */
static int parse_sources(const char *val, unsigned *ret_mask)
{
    unsigned mask = 0;
    if (strcmp(val, "all") == 0) {
        mask = (1u << (BC_MC_SOURCES + 1)) - 1u;
    } else if (strcmp(val, "none") != 0) {
        const char *p = val;
        while (*p) {
            const char *e = strchr(p, ',');
            size_t len = e ? (size_t)(e - p) : strlen(p);
            int found = -1;
            if (len == 8 && strncmp(p, "friction", 8) == 0)
                found = BC_MC_SOURCES;
            for (int k = 0; k < BC_MC_SOURCES && found < 0; k++) {
                const char *nm = bc_mc_source_name((bc_mc_source_kind)k);
                if (strlen(nm) == len && strncmp(p, nm, len) == 0)
                    found = k;
            }
            if (found < 0) {
                bc_args_error(CMD,
                              "--sources: '%.*s' in '%s' is not one of friction, delay, buildup, "
                              "pressure, adhesion, pipe, all, none",
                              (int)len, p, val);
                return -1;
            }
            mask |= 1u << found;
            p += len + (e ? 1 : 0);
        }
    }
    *ret_mask = mask;
    return 0;
}

/* --SRC-cv / --SRC-correlation: 1 when argv[*i] was one (value stored), 0
 * if not, -1 after an error. */
static int parse_source_option(int argc, char **argv, int *i, mc_args *a)
{
    for (int k = 0; k < BC_MC_SOURCES; k++) {
        char opt[48];
        const char *val = NULL;
        const char *nm = bc_mc_source_name((bc_mc_source_kind)k);
        snprintf(opt, sizeof opt, "--%s-cv", nm);
        int m = bc_args_match(CMD, argc, argv, i, opt, &val);
        if (m != 0)
            return m < 0 || bc_args_number_in(CMD, opt, val, 0.0, 1.0, &a->source[k].cv) < 0 ? -1
                                                                                             : 1;
        if (k == BC_MC_PIPE)
            continue;
        snprintf(opt, sizeof opt, "--%s-correlation", nm);
        m = bc_args_match(CMD, argc, argv, i, opt, &val);
        if (m != 0)
            return m < 0 ||
                           bc_args_number_in(CMD, opt, val, 0.0, 1.0, &a->source[k].correlation) < 0
                       ? -1
                       : 1;
    }
    return 0;
}

static int parse_seed(const char *val, unsigned long long *ret)
{
    char *end;
    if (!val[0] || val[0] == '-' || val[0] == '+')
        return -1;
    errno = 0;
    unsigned long long s = strtoull(val, &end, 10);
    if (errno || *end || s > 9223372036854775807ull)
        return -1;
    *ret = s;
    return 0;
}

/* Returns 0 to go on, 1 after --help, -1 on a usage error (already printed). */
static int parse_args(int argc, char **argv, mc_args *a)
{
    memset(a, 0, sizeof *a);
    long ncpu = sysconf(_SC_NPROCESSORS_ONLN);
    a->threads = ncpu < 1 ? 1 : (ncpu > BC_MC_MAX_THREADS ? BC_MC_MAX_THREADS : (int)ncpu);
    a->correlation = BC_MC_DEFAULT_CORRELATION;
    a->dt_s = 0.01;
    bc_mc_params defaults;
    bc_mc_params_default(&defaults);
    a->friction = 1;
    memcpy(a->source, defaults.source, sizeof a->source);
    bc_mc_check_params cdef;
    bc_mc_check_params_default(&cdef);
    a->level = cdef.level;
    a->confidence = 0.999999999;
    a->method = cdef.method;
    a->pilot_runs = cdef.pilot_runs;
    unsigned mask = (1u << (BC_MC_SOURCES + 1)) - 1u;
    for (int i = 1; i < argc; i++) {
        const char *val = NULL;
        int m;
        if (bc_args_is_help(argv[i])) {
            fputs(help, stdout);
            return 1;
        }
        if (strcmp(argv[i], "--json") == 0) {
            a->json = 1;
        } else if (strcmp(argv[i], "--check-curve") == 0) {
            a->check = 1;
        } else if (strcmp(argv[i], "--importance") == 0) {
            a->method = BC_MC_CHECK_IMPORTANCE;
        } else if ((m = parse_source_option(argc, argv, &i, a)) != 0) {
            if (m < 0)
                return -1;
        } else if ((m = BC_ARGS_OPT("--sources")) != 0) {
            if (m < 0 || parse_sources(val, &mask) < 0)
                return -1;
        } else if ((m = BC_ARGS_OPT("--confidence")) != 0) {
            if (m < 0 || bc_args_number(CMD, "--confidence", val, &a->confidence) < 0)
                return -1;
            if (!(a->confidence > 0.0 && a->confidence < 1.0) ||
                bc_gamma_level_index(100.0 * a->confidence, &a->level) < 0) {
                bc_args_error(CMD,
                              "--confidence: '%s' is not one of the M_NVEBCL levels 0.5, 0.9, "
                              "0.99, ..., 0.999999999 (a fraction)",
                              val);
                return -1;
            }
            a->have_confidence = 1;
        } else if ((m = BC_ARGS_OPT("--method")) != 0) {
            if (m < 0)
                return -1;
            int found = 0;
            for (int k = BC_MC_CHECK_AUTO; k <= BC_MC_CHECK_IMPORTANCE && !found; k++) {
                if (strcmp(val, bc_mc_check_method_name((bc_mc_check_method)k)) == 0) {
                    a->method = (bc_mc_check_method)k;
                    found = 1;
                }
            }
            if (!found) {
                bc_args_error(CMD, "--method: '%s' is not auto, plain or importance", val);
                return -1;
            }
        } else if ((m = BC_ARGS_OPT("--pilot-runs")) != 0) {
            if (m < 0 || bc_args_whole_in(CMD, "--pilot-runs", val, 100.0, 1e6, &a->pilot_runs) < 0)
                return -1;
        } else if ((m = BC_ARGS_OPT("--curve-v-max-kmh")) != 0) {
            if (m < 0 || bc_args_number_in(CMD, "--curve-v-max-kmh", val, 1e-3, 500.0,
                                           &a->curve_v_max_kmh) < 0)
                return -1;
        } else if ((m = BC_ARGS_OPT("--train")) != 0) {
            if (m < 0)
                return -1;
            a->train_path = val;
        } else if ((m = BC_ARGS_OPT("--v0-kmh")) != 0) {
            if (m < 0 || bc_args_number_in(CMD, "--v0-kmh", val, 1e-3, 500.0, &a->v0_kmh) < 0)
                return -1;
            a->have_v0 = 1;
        } else if ((m = BC_ARGS_OPT("--brake")) != 0) {
            int mode;
            if (m < 0 || bc_args_brake_mode(CMD, "--brake", val, &mode) < 0)
                return -1;
            a->mode = (bc_brake_mode)mode;
            a->have_mode = 1;
        } else if ((m = BC_ARGS_OPT("--runs")) != 0) {
            if (m < 0 ||
                bc_args_whole_in(CMD, "--runs", val, 2.0, (double)BC_MC_MAX_RUNS, &a->runs) < 0)
                return -1;
            a->have_runs = 1;
        } else if ((m = BC_ARGS_OPT("--seed")) != 0) {
            if (m < 0)
                return -1;
            if (parse_seed(val, &a->seed) < 0) {
                bc_args_error(CMD, "--seed: '%s' is not a whole number 0..2^63-1", val);
                return -1;
            }
            a->have_seed = 1;
        } else if ((m = BC_ARGS_OPT("--threads")) != 0) {
            long th;
            if (m < 0 ||
                bc_args_whole_in(CMD, "--threads", val, 1.0, (double)BC_MC_MAX_THREADS, &th) < 0)
                return -1;
            a->threads = (int)th;
        } else if ((m = BC_ARGS_OPT("--correlation")) != 0) {
            if (m < 0 ||
                bc_args_number_in(CMD, "--correlation", val, 0.0, 1.0, &a->correlation) < 0)
                return -1;
        } else if ((m = BC_ARGS_OPT("--dt-s")) != 0) {
            if (m < 0 || bc_args_number_in(CMD, "--dt-s", val, 1e-4, 0.1, &a->dt_s) < 0)
                return -1;
        } else if ((m = BC_ARGS_OPT("--svg")) != 0) {
            if (m < 0)
                return -1;
            a->svg_path = val;
        } else if ((m = BC_ARGS_OPT("--set")) != 0) {
            if (m < 0 || bc_args_set(CMD, "--set", val, a->sets, &a->n_sets, MAX_SETS) < 0)
                return -1;
        } else {
            bc_args_error(CMD, "unknown argument '%s' (try 'bcurve montecarlo --help')", argv[i]);
            return -1;
        }
    }
    if (!a->train_path || !a->have_v0 || !a->have_mode || !a->have_runs || !a->have_seed) {
        bc_args_error(CMD, "--train, --v0-kmh, --brake, --runs and --seed are required");
        return -1;
    }
    a->friction = (mask >> BC_MC_SOURCES) & 1u;
    for (int k = 0; k < BC_MC_SOURCES; k++) {
        if (!((mask >> k) & 1u))
            a->source[k].cv = 0.0;
    }
    if (a->check && a->mode != BC_BRAKE_EMERGENCY) {
        bc_args_error(CMD, "--check-curve: the derived model bounds emergency stops; use "
                           "--brake emergency");
        return -1;
    }
    if (a->check && a->curve_v_max_kmh > 0.0 && a->curve_v_max_kmh < a->v0_kmh) {
        bc_args_error(CMD, "--curve-v-max-kmh: %g is below --v0-kmh %g", a->curve_v_max_kmh,
                      a->v0_kmh);
        return -1;
    }
    if (!a->check && (a->have_confidence || a->method != BC_MC_CHECK_AUTO)) {
        bc_args_error(CMD, "--confidence, --method and --importance need --check-curve");
        return -1;
    }
    return 0;
}

/* Histogram: about sqrt(N) bins (10..60) over [min, max], the mean (solid)
 * and every reported quantile (dashed) marked and labelled. */
static int write_svg(const char *path, const mc_args *a, const bc_train *t, const double *d,
                     const bc_mc_result *r)
{
    FILE *f = fopen(path, "w");
    if (!f)
        return -errno;
    enum { W = 800, H = 480, L = 70, R = 20, T = 50, B = 60, MAXB = 60 };
    int nb = (int)sqrt((double)r->n_runs);
    nb = nb < 10 ? 10 : (nb > MAXB ? MAXB : nb);
    long count[MAXB] = {0};
    double lo = r->min_m, hi = r->max_m;
    if (!(hi > lo)) {
        lo -= 1.0;
        hi += 1.0;
    }
    const double bw = (hi - lo) / nb;
    long cmax = 1;
    for (long i = 0; i < r->n_runs; i++) {
        int b = (int)((d[i] - lo) / bw);
        b = b < 0 ? 0 : (b >= nb ? nb - 1 : b);
        count[b]++;
        cmax = count[b] > cmax ? count[b] : cmax;
    }
    const double pw = W - L - R, ph = H - T - B;
#define XS(v) (L + ((v)-lo) / (hi - lo) * pw)
#define YS(c) (T + ph - (double)(c) / (double)cmax * ph)
    fprintf(f,
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%d\" height=\"%d\" "
            "font-family=\"sans-serif\" font-size=\"12\">\n"
            "<rect width=\"100%%\" height=\"100%%\" fill=\"white\"/>\n"
            "<text x=\"%d\" y=\"20\" font-size=\"14\">",
            W, H, L);
    bc_args_xml_text(f, t->name);
    fprintf(f,
            ": %s from %g km/h, %ld runs, seed %llu, correlation %g</text>\n"
            "<text x=\"%d\" y=\"38\">mean %.1f m, sd %.1f m</text>\n",
            bc_brake_mode_name(a->mode), a->v0_kmh, r->n_runs, a->seed, a->correlation, L,
            r->mean_m, r->sd_m);
    for (int b = 0; b < nb; b++)
        fprintf(f,
                "<rect x=\"%.2f\" y=\"%.2f\" width=\"%.2f\" height=\"%.2f\" fill=\"#8fb3d9\" "
                "stroke=\"#3a6ea5\" stroke-width=\"0.5\"/>\n",
                XS(lo + b * bw), YS(count[b]), pw / nb, (double)count[b] / (double)cmax * ph);
    /* axes, ticks */
    fprintf(f,
            "<line x1=\"%d\" y1=\"%g\" x2=\"%d\" y2=\"%g\" stroke=\"black\"/>\n"
            "<line x1=\"%d\" y1=\"%d\" x2=\"%d\" y2=\"%g\" stroke=\"black\"/>\n",
            L, T + ph, W - R, T + ph, L, T, L, T + ph);
    for (int k = 0; k <= 5; k++) {
        const double v = lo + (hi - lo) * k / 5.0;
        const long c = (long)llround((double)cmax * k / 5.0);
        fprintf(f,
                "<text x=\"%.2f\" y=\"%g\" text-anchor=\"middle\">%.0f</text>\n"
                "<text x=\"%d\" y=\"%.2f\" text-anchor=\"end\">%ld</text>\n",
                XS(v), T + ph + 18, v, L - 6, YS(c) + 4, c);
    }
    fprintf(f,
            "<text x=\"%g\" y=\"%d\" text-anchor=\"middle\">stopping distance (m)</text>\n"
            "<text x=\"18\" y=\"%g\" text-anchor=\"middle\" transform=\"rotate(-90 18 %g)\">"
            "stops per %.2f m bin</text>\n",
            L + pw / 2, H - 15, T + ph / 2, T + ph / 2, bw);
    fprintf(f,
            "<line x1=\"%.2f\" y1=\"%d\" x2=\"%.2f\" y2=\"%g\" stroke=\"#c0392b\" "
            "stroke-width=\"2\"/>\n<text x=\"%.2f\" y=\"%d\" fill=\"#c0392b\">mean</text>\n",
            XS(r->mean_m), T, XS(r->mean_m), T + ph, XS(r->mean_m) + 3, T + 12);
    for (int k = 0; k < r->n_quantiles; k++)
        fprintf(f,
                "<line x1=\"%.2f\" y1=\"%d\" x2=\"%.2f\" y2=\"%g\" stroke=\"#27ae60\" "
                "stroke-dasharray=\"4 3\"/>\n<text x=\"%.2f\" y=\"%d\" fill=\"#27ae60\">"
                "q%g</text>\n",
                XS(r->q_m[k]), T, XS(r->q_m[k]), T + ph, XS(r->q_m[k]) + 3, T + 26 + 12 * (k % 3),
                r->p[k]);
    fputs("</svg>\n", f);
#undef XS
#undef YS
    return fclose(f) == 0 ? 0 : -EIO;
}

static json_t *sources_json(const mc_args *a)
{
    json_t *o = json_object();
    json_object_set_new(o, "friction",
                        json_pack("{sbsf}", "sampled", a->friction, "correlation", a->correlation));
    for (int k = 0; k < BC_MC_SOURCES; k++) {
        json_t *s = json_pack("{sbsf}", "sampled", a->source[k].cv > 0.0, "cv", a->source[k].cv);
        if (k != BC_MC_PIPE)
            json_object_set_new(s, "correlation", json_real(a->source[k].correlation));
        json_object_set_new(o, bc_mc_source_name((bc_mc_source_kind)k), s);
    }
    return o;
}

static json_t *check_json(const bc_mc_check *c)
{
    json_t *o = json_object();
    json_object_set_new(o, "confidence", json_real(c->confidence));
    json_object_set_new(o, "curve_m", json_real(c->curve_m));
    json_object_set_new(o, "exceed_p", json_real(c->exceed_p));
    json_object_set_new(o, "exceed_se", json_real(c->exceed_se));
    json_object_set_new(o, "exceed_upper", json_real(c->exceed_upper));
    json_object_set_new(o, "bound_confidence", json_real(c->bound_confidence));
    json_object_set_new(o, "method", json_string(bc_mc_check_method_name(c->method)));
    json_object_set_new(o, "runs", json_integer(c->n_runs));
    json_object_set_new(o, "exceedances", json_integer(c->n_exceed));
    json_object_set_new(o, "ess", json_real(c->ess));
    json_object_set_new(o, "ess_all", json_real(c->ess_all));
    json_object_set_new(o, "weight_mean", json_real(c->weight_mean));
    json_object_set_new(o, "ce_stages", json_integer(c->ce_stages));
    json_object_set_new(o, "ce_converged", json_boolean(c->ce_converged));
    json_object_set_new(o, "shift_z0", json_real(c->shift_z0));
    json_object_set_new(o, "chi2_scale", json_real(c->chi2_scale));
    json_object_set_new(o, "running_resistance", json_false());
    json_object_set_new(o, "degenerate", json_boolean(c->degenerate));
    json_object_set_new(o, "holds", json_boolean(c->holds));
    return o;
}

static json_t *result_json(const mc_args *a, const bc_train *t, const bc_mc_result *r,
                           const bc_mc_check *c)
{
    json_t *q = json_object(), *ci = json_object(), *se = json_object();
    for (int k = 0; k < r->n_quantiles; k++) {
        char key[32];
        snprintf(key, sizeof key, "%g", r->p[k]);
        json_object_set_new(q, key, json_real(r->q_m[k]));
        json_object_set_new(ci, key, json_pack("[ff]", r->q_lo_m[k], r->q_hi_m[k]));
        json_object_set_new(se, key, json_real(r->q_se_m[k]));
    }
    json_t *o = json_object();
    json_object_set_new(o, "format", json_string("brakecurve-montecarlo/1"));
    json_object_set_new(o, "runs", json_integer(r->n_runs));
    json_object_set_new(o, "seed", json_integer((json_int_t)a->seed));
    json_object_set_new(o, "mean_m", json_real(r->mean_m));
    json_object_set_new(o, "sd_m", json_real(r->sd_m));
    json_object_set_new(o, "mean_se_m", json_real(r->mean_se_m));
    json_object_set_new(o, "min_m", json_real(r->min_m));
    json_object_set_new(o, "max_m", json_real(r->max_m));
    json_object_set_new(o, "quantiles_m", q);
    json_object_set_new(o, "quantile_ci95_m", ci);
    json_object_set_new(o, "quantile_se_m", se);
    json_object_set_new(o, "train", json_string(t->name));
    json_object_set_new(o, "train_file", json_string(a->train_path));
    json_object_set_new(o, "v0_kmh", json_real(a->v0_kmh));
    json_object_set_new(o, "brake", json_string(bc_brake_mode_name(a->mode)));
    json_object_set_new(o, "correlation", json_real(a->correlation));
    json_object_set_new(o, "dt_s", json_real(a->dt_s));
    json_object_set_new(o, "sources", sources_json(a));
    if (c)
        json_object_set_new(o, "check", check_json(c));
    return o;
}

static void print_text(const mc_args *a, const bc_train *t, const bc_mc_result *r)
{
    printf("train %s, %s from %g km/h, %ld runs, seed %llu, correlation %g\n", t->name,
           bc_brake_mode_name(a->mode), a->v0_kmh, r->n_runs, a->seed, a->correlation);
    printf("mean %.2f m (standard error %.2f m), sd %.2f m, min %.2f m, max %.2f m\n", r->mean_m,
           r->mean_se_m, r->sd_m, r->min_m, r->max_m);
    for (int k = 0; k < r->n_quantiles; k++)
        printf("q(%g) = %.2f m, 95 %% interval [%.2f, %.2f] m, standard error %.2f m\n", r->p[k],
               r->q_m[k], r->q_lo_m[k], r->q_hi_m[k], r->q_se_m[k]);
    printf("sampled: friction %s", a->friction ? "yes" : "no");
    for (int k = 0; k < BC_MC_SOURCES; k++)
        printf(", %s %s", bc_mc_source_name((bc_mc_source_kind)k),
               a->source[k].cv > 0.0 ? "yes" : "no");
    printf("\n");
}

static void print_check(const bc_mc_check *c)
{
    printf("curve check at confidence %.9g: model %.2f m from the derived gamma model\n",
           c->confidence, c->curve_m);
    printf("P(stop > curve) = %.4g (standard error %.3g), %g %% upper bound %.4g, limit %.4g "
           "(%s, %ld stops, %ld longer, effective %.1f)\n",
           c->exceed_p, c->exceed_se, 100.0 * c->bound_confidence, c->exceed_upper,
           1.0 - c->confidence, bc_mc_check_method_name(c->method), c->n_runs, c->n_exceed, c->ess);
    if (c->method == BC_MC_CHECK_IMPORTANCE)
        printf("importance sampling: %d cross-entropy stages%s, z0 shift %.3f, chi-square "
               "scale %.3f, mean weight %.3g%s\n",
               c->ce_stages, c->ce_converged ? "" : " (not converged)", c->shift_z0, c->chi2_scale,
               c->weight_mean, c->degenerate ? ", DEGENERATE" : "");
    printf("curve %s\n", c->holds ? "holds" : "not shown to hold");
}

int bc_cmd_montecarlo(int argc, char **argv)
{
    mc_args a;
    int rc = parse_args(argc, argv, &a);
    if (rc != 0)
        return rc > 0 ? BC_EXIT_OK : BC_EXIT_USAGE;
    char err[512];
    int exit_code = BC_EXIT_FAILURE;
    bc_train *t = malloc(sizeof *t);
    double *d = malloc((size_t)a.runs * sizeof *d);
    if (!t || !d) {
        bc_args_error(CMD, "out of memory");
        goto out;
    }
    rc = bc_train_file_read(a.train_path, a.sets, a.n_sets, t, err, sizeof err);
    if (rc < 0) {
        bc_args_error(CMD, "%s", err);
        goto out;
    }
    bc_mc_params p;
    bc_mc_params_default(&p);
    p.mode = a.mode;
    p.v0_mps = bc_kmh_to_mps(a.v0_kmh);
    p.n_runs = a.runs;
    p.seed = (uint64_t)a.seed;
    p.n_threads = a.threads;
    p.correlation = a.correlation;
    p.dt_s = a.dt_s;
    p.friction = a.friction;
    memcpy(p.source, a.source, sizeof p.source);
    bc_mc_result r;
    bc_mc_check c;
    rc = bc_mc_run(t, &p, d, &r);
    if (rc == 0 && a.check) {
        bc_mc_check_params cp;
        bc_mc_check_params_default(&cp);
        cp.level = a.level;
        cp.method = a.method;
        cp.pilot_runs = a.pilot_runs;
        cp.curve_v_max_mps = bc_kmh_to_mps(a.curve_v_max_kmh);
        rc = bc_mc_check_curve(t, &p, &cp, &c);
        if (rc == -EDOM) {
            bc_args_error(CMD,
                          "%s: no gamma model can be derived from the friction (-EDOM: "
                          "adhesion reached at mean friction or no deceleration)",
                          a.train_path);
            goto out;
        }
    }
    if (rc == -ENOTSUP) {
        bc_args_error(CMD,
                      "%s: a friction law with intervals by instantaneous speed cannot be "
                      "sampled",
                      a.train_path);
        goto out;
    } else if (rc == -ETIME) {
        bc_args_error(CMD, "a drawn train did not stop within 600 s");
        goto out;
    } else if (rc < 0) {
        bc_args_error(CMD, "simulation failed: %s", strerror(-rc));
        goto out;
    }
    if (a.svg_path && (rc = write_svg(a.svg_path, &a, t, d, &r)) < 0) {
        bc_args_error(CMD, "--svg: cannot write '%s': %s", a.svg_path, strerror(-rc));
        goto out;
    }
    if (a.json) {
        json_t *o = result_json(&a, t, &r, a.check ? &c : NULL);
        char *text = json_dumps(o, JSON_INDENT(2) | JSON_PRESERVE_ORDER | JSON_REAL_PRECISION(10));
        json_decref(o);
        if (!text) {
            bc_args_error(CMD, "out of memory");
            goto out;
        }
        puts(text);
        free(text);
    } else {
        print_text(&a, t, &r);
        if (a.check)
            print_check(&c);
    }
    exit_code = a.check && !c.holds ? EXIT_NOT_SHOWN : BC_EXIT_OK;
out:
    free(d);
    free(t);
    return exit_code;
}
