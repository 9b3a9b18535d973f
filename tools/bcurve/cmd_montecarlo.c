/* bcurve montecarlo: the distribution of one train's stopping distance
 * from one speed over its friction statistics (lib/montecarlo/montecarlo.h,
 * docs/montecarlo.md): summary as text or one JSON object, optionally an
 * SVG histogram. */
#include <errno.h>
#include <jansson.h>
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "args.h"
#include "plot.h"
#include "gamma/gamma_physics.h"
#include "io/train_file.h"
#include "montecarlo/montecarlo.h"
#include "physics/units.h"

#define CMD "montecarlo"
#define MAX_SETS 64
/* --check-curve: the curve was not shown to hold at --confidence */
#define EXIT_NOT_SHOWN 3

typedef struct mc_args {
    const char *train_path, *svg_path, *csv_path;
    double v0_kmh;
    int json, quiet;
    bc_brake_mode mode;
    long runs;
    unsigned long long seed;
    int threads;
    double correlation, dt_s;
    const char *sets[MAX_SETS];
    size_t n_sets;
    int friction;
    unsigned mask; /* --sources: bit k source k, bit BC_MC_SOURCES friction,
                      BC_MC_SOURCES + 1 brake failures */
    bc_mc_source source[BC_MC_SOURCES];
    double brake_failure_p, line_correlation;
    int check, level;
    double confidence, curve_v_max_kmh;
    int n_check_speeds;
    double check_speeds_kmh[BC_MC_DERIVE_MAX_SPEEDS];
    bc_mc_check_method method;
    long pilot_runs;
    int derive_as_checked;
} mc_args;

/* --sources LIST: 0, or -1 after a one-line error. Sources not listed are
 * off (cv 0); listed ones keep their spread (default or --SRC-cv). */
static int opt_sources(const char *cmd, const char *option, const char *val, void *args)
{
    unsigned mask = 0;
    if (strcmp(val, "all") == 0) {
        mask = (1u << (BC_MC_SOURCES + 2)) - 1u;
    } else if (strcmp(val, "none") != 0) {
        const char *p = val;
        while (*p) {
            const char *e = strchr(p, ',');
            size_t len = e ? (size_t)(e - p) : strlen(p);
            int found = -1;
            if (len == 8 && strncmp(p, "friction", 8) == 0)
                found = BC_MC_SOURCES;
            if (len == 7 && strncmp(p, "failure", 7) == 0)
                found = BC_MC_SOURCES + 1;
            for (int k = 0; k < BC_MC_SOURCES && found < 0; k++) {
                const char *nm = bc_mc_source_name((bc_mc_source_kind)k);
                if (strlen(nm) == len && strncmp(p, nm, len) == 0)
                    found = k;
            }
            if (found < 0) {
                bc_args_error(cmd,
                              "%s: '%.*s' in '%s' is not one of friction, delay, buildup, "
                              "pressure, adhesion, pipe, mass, gain, failure, all, none",
                              option, (int)len, p, val);
                return -1;
            }
            mask |= 1u << found;
            p += len + (e ? 1 : 0);
        }
    }
    ((mc_args *)args)->mask = mask;
    return 0;
}

static int opt_seed(const char *cmd, const char *option, const char *val, void *args)
{
    return bc_args_seed(cmd, option, val, &((mc_args *)args)->seed);
}

/* --confidence C (a fraction, canonical) or --confidence-pct P (percent):
 * one of the M_NVEBCL levels. */
static int set_level(const char *cmd, const char *option, const char *val, double fraction,
                     mc_args *a)
{
    if (!(fraction > 0.0 && fraction < 1.0) ||
        bc_gamma_level_index(100.0 * fraction, &a->level) < 0) {
        bc_args_error(cmd,
                      "%s: '%s' is not one of the M_NVEBCL levels 0.5, 0.9, 0.99, ..., "
                      "0.999999999 (a fraction) or 50, 90, ..., 99.9999999 with --confidence-pct",
                      option, val);
        return -1;
    }
    a->confidence = fraction;
    return 0;
}

static int opt_confidence(const char *cmd, const char *option, const char *val, void *args)
{
    double c;
    if (bc_args_number(cmd, option, val, &c) < 0)
        return -1;
    return set_level(cmd, option, val, strcmp(option, "--confidence-pct") == 0 ? c / 100.0 : c,
                     args);
}

/* --check-speeds-kmh LIST: comma-separated speeds in (0, 500] km/h. */
static int opt_check_speeds(const char *cmd, const char *option, const char *val, void *args)
{
    mc_args *a = args;
    a->n_check_speeds = 0;
    const char *p = val;
    while (*p) {
        char *end;
        double v = strtod(p, &end);
        if (end == p || !(v > 0.0 && v <= 500.0) || (*end && *end != ',') ||
            a->n_check_speeds == BC_MC_DERIVE_MAX_SPEEDS) {
            bc_args_error(cmd, "%s: '%s' is not a list of at most %d speeds in (0, 500] km/h",
                          option, val, BC_MC_DERIVE_MAX_SPEEDS);
            return -1;
        }
        a->check_speeds_kmh[a->n_check_speeds++] = v;
        p = *end ? end + 1 : end;
    }
    if (a->n_check_speeds == 0) {
        bc_args_error(cmd, "%s: empty list", option);
        return -1;
    }
    return 0;
}

static int opt_method(const char *cmd, const char *option, const char *val, void *args)
{
    mc_args *a = args;
    if (!val) { /* --importance */
        a->method = BC_MC_CHECK_IMPORTANCE;
        return 0;
    }
    for (int k = BC_MC_CHECK_AUTO; k <= BC_MC_CHECK_IMPORTANCE; k++) {
        if (strcmp(val, bc_mc_check_method_name((bc_mc_check_method)k)) == 0) {
            a->method = (bc_mc_check_method)k;
            return 0;
        }
    }
    bc_args_error(cmd, "%s: '%s' is not auto, plain or importance", option, val);
    return -1;
}

#define F(field) offsetof(mc_args, field)
#define CV(k, nm)                                                                                  \
    {                                                                                              \
        "--" nm "-cv", NULL, BC_OPT_NUM, F(source[k].cv), 0, 0.0, 1.0, BC_OPT_HIDDEN, NULL, "X",   \
            NULL                                                                                   \
    }
#define COR(k, nm)                                                                                 \
    {                                                                                              \
        "--" nm "-correlation", NULL, BC_OPT_NUM, F(source[k].correlation), 0, 0.0, 1.0,           \
            BC_OPT_HIDDEN, NULL, "R", NULL                                                         \
    }
static const bc_opt opts[] = {
    BC_OPT_ROW_TRAIN(mc_args, train_path),
    BC_OPT_ROW_V0(mc_args, v0_kmh),
    BC_OPT_ROW_BRAKE(mc_args, mode, "emergency or service (full service)"),
    {"--runs", NULL, BC_OPT_WHOLE, F(runs), 0, 2.0, (double)BC_MC_MAX_RUNS, BC_OPT_REQUIRED, NULL,
     "N", "number of simulated stops, 2..10000000"},
    {"--seed", NULL, BC_OPT_FN, 0, 0, 0, 0, BC_OPT_REQUIRED, opt_seed, "S",
     "generator seed, 0..2^63-1 (decimal)"},
    {"--threads", NULL, BC_OPT_INT, F(threads), 0, 1.0, (double)BC_MC_MAX_THREADS, 0, NULL, "N",
     "worker threads, 1..256 (default: the online CPUs);\ndoes not change the result"},
    {"--correlation", NULL, BC_OPT_NUM, F(correlation), 0, 0.0, 1.0, 0, NULL, "R",
     "share 0..1 of a vehicle's friction residual common to\nall vehicles of one stop (default 1: "
     "they deviate\ntogether, which matches the spread of the KORAIL\ncampaign; "
     "docs/montecarlo.md)"},
    {"--line-correlation", NULL, BC_OPT_NUM, F(line_correlation), 0, 0.0, 1.0, 0, NULL, "R",
     "correlation 0..1 of the line errors of different\nfriction laws (the locomotive's and the "
     "wagons')\n(default 0: independent regressions)"},
    {"--brake-failure-p", NULL, BC_OPT_NUM, F(brake_failure_p), 0, 0.0, BC_MC_MAX_BRAKE_FAILURE_P,
     0, NULL, "P",
     "probability 0..0.5 that a brake unit is inoperative\non the demand (independent per unit; a "
     "vehicle's\nbrake_units share its force; default: the train\nfile's brake_failure_p, 0 "
     "if absent: not sampled)"},
    {"--sources", NULL, BC_OPT_FN, 0, 0, 0, 0, 0, opt_sources, "LIST",
     "quantities to sample, comma-separated from friction,\ndelay, buildup, pressure, adhesion, "
     "pipe, mass,\ngain, failure (with --brake-failure-p); 'all'\n(default) or 'none'"},
    {"--SRC-cv", NULL, BC_OPT_DOC, 0, 0, 0, 0, 0, NULL, "X",
     "relative spread 0..1 of source SRC (delay, buildup,\npressure, adhesion, pipe, mass, gain; "
     "defaults 0.2,\n0.125, 0.03, 0.1, 0.04, 0.03, 0.05); 0 switches it off"},
    {"--SRC-correlation", NULL, BC_OPT_DOC, 0, 0, 0, 0, 0, NULL, "R",
     "share 0..1 of its variance common to all vehicles of\none stop (delay, buildup, pressure, "
     "adhesion, mass,\ngain; defaults 0.5, 0.5, 0.25, 1, 0.25, 0.25)"},
    CV(BC_MC_DELAY, "delay"),
    CV(BC_MC_BUILDUP, "buildup"),
    CV(BC_MC_PRESSURE, "pressure"),
    CV(BC_MC_ADHESION, "adhesion"),
    CV(BC_MC_PIPE, "pipe"),
    CV(BC_MC_MASS, "mass"),
    CV(BC_MC_GAIN, "gain"),
    COR(BC_MC_DELAY, "delay"),
    COR(BC_MC_BUILDUP, "buildup"),
    COR(BC_MC_PRESSURE, "pressure"),
    COR(BC_MC_ADHESION, "adhesion"),
    COR(BC_MC_MASS, "mass"),
    COR(BC_MC_GAIN, "gain"),
    {"--check-curve", NULL, BC_OPT_FLAG, F(check), 0, 0, 0, 0, NULL, NULL,
     "check the braking model the onboard uses (derived\nfor the train file's max_speed_kmh from "
     "full\nsimulated stops with every source, docs/margins.md)\nat --confidence: from every 5 "
     "km/h from 10 km/h to\nthat speed, estimate the probability that a stop\n(emergency, no "
     "running resistance, as the model\nstates it) is longer than the model's distance, with\nan "
     "upper confidence bound; the curve holds when the\nbound is at most 1 - C at every speed; "
     "the worst\nspeed is reported. A train without friction\nstatistics is refused"},
    {"--check-speeds-kmh", NULL, BC_OPT_FN, 0, 0, 0, 0, 0, opt_check_speeds, "LIST",
     "check from these speeds instead (comma-separated,\neach at most the model's maximum speed)"},
    {"--confidence", NULL, BC_OPT_FN, 0, 0, 0, 0, 0, opt_confidence, "C",
     "a fraction, one of the M_NVEBCL levels 0.5, 0.9,\n0.99, ..., 0.999999999 (default "
     "0.999999999)"},
    {"--confidence-pct", NULL, BC_OPT_FN, 0, 0, 0, 0, 0, opt_confidence, "P",
     "the same level in percent: 50, 90, 99, ..., 99.9999999"},
    {"--method", NULL, BC_OPT_FN, 0, 0, 0, 0, 0, opt_method, "M",
     "auto (default: plain when (1 - C) N >= 50, else\nimportance), plain or importance"},
    {"--importance", NULL, BC_OPT_FN, 0, 0, 0, 0, BC_OPT_NOVALUE, opt_method, NULL,
     "the same as --method importance"},
    {"--pilot-runs", NULL, BC_OPT_WHOLE, F(pilot_runs), 0, 100.0, 1e6, 0, NULL, "N",
     "stops per cross-entropy stage, 100..1000000\n(default 1000)"},
    {"--derive-as-checked", NULL, BC_OPT_FLAG, F(derive_as_checked), 0, 0, 0, 0, NULL, NULL,
     "derive the checked model with the check's own\nsources (spreads, correlations, brake "
     "failures)\ninstead of the onboard's defaults: what a margin\nfor them would cost "
     "(docs/margins.md)"},
    {"--curve-v-max-kmh", NULL, BC_OPT_NUM, F(curve_v_max_kmh), 0, 1e-3, 500.0, 0, NULL, "V",
     "derive the model on [0, V] (default: the train\nfile's max_speed_kmh)"},
    {"--set", NULL, BC_OPT_SET, F(sets), F(n_sets), 0, MAX_SETS, 0, NULL, "KEY=VALUE",
     "override a train-file field by its path, repeatable"},
    {"--dt-s", NULL, BC_OPT_NUM, F(dt_s), 0, 1e-4, 0.1, 0, NULL, "DT",
     "integration step, 0.0001..0.1 s (default 0.01)"},
    {"--json", NULL, BC_OPT_FLAG, F(json), 0, 0, 0, 0, NULL, NULL,
     "print one JSON object (format brakecurve-montecarlo/1:\nruns, seed, mean_m, sd_m, "
     "mean_se_m, min_m, max_m,\nquantiles_m: probability -> metres, quantile_ci95_m,\n"
     "quantile_se_m, parameters, sources, and check with\n--check-curve)"},
    {"--svg", NULL, BC_OPT_OUT, F(svg_path), 0, 0, 0, 0, NULL, "FILE",
     "write a histogram of the distances with the mean and\nthe quantiles marked ('-': standard "
     "output)"},
    {"--csv", NULL, BC_OPT_OUT, F(csv_path), 0, 0, 0, 0, NULL, "FILE",
     "write the individual stops, one row per stop (run,\nstream, stop_distance_m, stop_time_s "
     "and the sampled\nfactors; docs/formats.md; '-': standard output)"},
    BC_OPT_ROW_QUIET(mc_args, quiet),
};
#undef CV
#undef COR
#undef F

static int check_args(const bc_cmd_spec *spec, void *args, unsigned long long given)
{
    const char *cmd = spec->name;
    mc_args *a = args;
    a->friction = (a->mask >> BC_MC_SOURCES) & 1u;
    for (int k = 0; k < BC_MC_SOURCES; k++) {
        if (!((a->mask >> k) & 1u))
            a->source[k].cv = 0.0;
    }
    if (!((a->mask >> (BC_MC_SOURCES + 1)) & 1u))
        a->brake_failure_p = 0.0;
    if (a->check && a->mode != BC_BRAKE_EMERGENCY) {
        bc_args_error(cmd, "--check-curve: the derived model bounds emergency stops; use "
                           "--brake emergency");
        return -1;
    }
    int have_confidence = bc_args_given(spec, given, "--confidence") ||
                          bc_args_given(spec, given, "--confidence-pct");
    if (!a->check && (have_confidence || a->method != BC_MC_CHECK_AUTO || a->derive_as_checked)) {
        bc_args_error(cmd, "--confidence, --method, --importance and --derive-as-checked need "
                           "--check-curve");
        return -1;
    }
    int outs = (a->svg_path && strcmp(a->svg_path, "-") == 0) +
               (a->csv_path && strcmp(a->csv_path, "-") == 0);
    if (outs > 1 || (outs == 1 && a->json)) {
        bc_args_error(cmd, "one output only on standard output ('-' with --svg, --csv, --json)");
        return -1;
    }
    return 0;
}

static const bc_cmd_spec spec = {
    CMD,
    "usage: bcurve montecarlo --train FILE --v0-kmh V --brake emergency|service\n"
    "                         --runs N --seed S [OPTIONS]\n",
    "Simulate N stops of the train described by FILE from V km/h (EN 14531\n"
    "fixed-step scheme, the train's running resistance and adhesion limit, flat\n"
    "straight track), each with every braked vehicle's shoe friction drawn from\n"
    "its friction law's prediction distribution (Student-t with the law's dof),\n"
    "and its cylinder dead time, build-up time and pressure, its adhesion limit,\n"
    "mass and brake gain and the brake pipe's propagation time drawn around the\n"
    "train file's values (lognormal factors of mean 1), and, with\n"
    "brake failures (--brake-failure-p or the train file's brake_failure_p),\n"
    "each brake unit inoperative with that probability\n"
    "(docs/montecarlo.md), and report the\n"
    "distribution of the stopping distance:\n"
    "mean, standard deviation (with the mean's standard error), minimum, maximum,\n"
    "and the quantiles 0.01, 0.05, 0.5, 0.95, 0.99, 0.999 that have at least 5\n"
    "runs beyond them, each with its distribution-free 95 % interval (order\n"
    "statistics of ranks N p -/+ 1.96 sqrt(N p (1-p))) and standard error.\n"
    "Stop i draws from a generator seeded by (S, i) only: the output is the same\n"
    "for any --threads. Not sampled: running resistance, gradient.\n",
    opts,
    sizeof opts / sizeof opts[0],
    NULL,
    check_args,
    "Exit codes: 0 done (with --check-curve: and the curve holds), 1 train file\n"
    "unreadable, a friction law that cannot be sampled, no stop, no model or an\n"
    "output not written, 2 wrong arguments, 3 --check-curve could not show that the\n"
    "curve holds (bound above 1 - C, or importance sampling degenerate).\n",
};

static void args_default(mc_args *a)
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
    a->mask = (1u << (BC_MC_SOURCES + 2)) - 1u;
    a->brake_failure_p = -1.0; /* the train file's (brake_failure_p, default 0) */
    a->line_correlation = defaults.line_correlation;
}

/* Histogram: about sqrt(N) bins (10..60) over [min, max] on round 1-2-5
 * axes (plot.h), the mean (solid) and every reported quantile (dashed)
 * marked and labelled with its value in metres, and with --check-curve the
 * checked curve distance. */
static void write_svg(FILE *f, const mc_args *a, const bc_train *t, const double *d,
                      const bc_mc_result *r, const bc_mc_check *c)
{
    enum { W = 800, H = 480, L = 70, R = 20, T = 60, B = 60, MAXB = 60 };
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
    bc_plot p = {f, L, T, W - L - R, H - T - B, lo, hi, 0.0, (double)cmax, false};
    if (c && isfinite(c->curve_m)) {
        p.x_min = fmin(p.x_min, c->curve_m);
        p.x_max = fmax(p.x_max, c->curve_m);
    }
    bc_plot_round_range(&p.x_min, &p.x_max, 8);
    bc_plot_round_range(&p.y_min, &p.y_max, 5);
    bc_plot_begin(f, W, H, t->name);
    fprintf(f, "<text x=\"%d\" y=\"20\" font-size=\"14\">", L);
    bc_args_xml_text(f, t->name);
    fprintf(f,
            ": %s from %g km/h, %ld runs, seed %llu, correlation %g</text>\n"
            "<text x=\"%d\" y=\"38\">mean %.1f m, sd %.1f m</text>\n",
            bc_brake_mode_name(a->mode), a->v0_kmh, r->n_runs, a->seed, a->correlation, L,
            r->mean_m, r->sd_m);
    char ytitle[64];
    snprintf(ytitle, sizeof ytitle, "stops per %.3g m bin", bw);
    bc_plot_axes(&p, 8, 5, "stopping distance [m]", ytitle);
    for (int b = 0; b < nb; b++) {
        double x0 = bc_plot_px(&p, lo + b * bw), x1 = bc_plot_px(&p, lo + (b + 1) * bw);
        double y = bc_plot_py(&p, (double)count[b]);
        fprintf(f,
                "<rect x=\"%.2f\" y=\"%.2f\" width=\"%.2f\" height=\"%.2f\" fill=\"#8fb3d9\" "
                "stroke=\"#3a6ea5\" stroke-width=\"0.5\"/>\n",
                x0, y, x1 - x0, bc_plot_py(&p, 0.0) - y);
    }
    char label[96];
    snprintf(label, sizeof label, "mean %.1f m", r->mean_m);
    bc_plot_vline(&p, r->mean_m, "#c0392b", "", label, 0);
    for (int k = 0; k < r->n_quantiles; k++) {
        snprintf(label, sizeof label, "q%g %.1f m", r->p[k], r->q_m[k]);
        bc_plot_vline(&p, r->q_m[k], "#27ae60", "4 3", label, 1 + k);
    }
    if (c && isfinite(c->curve_m)) {
        snprintf(label, sizeof label, "checked curve %.1f m (%.10g %%)", c->curve_m,
                 100.0 * c->confidence);
        bc_plot_vline(&p, c->curve_m, "#6a0dad", "8 3", label, 1 + r->n_quantiles);
    }
    bc_plot_end(f);
}

/* --csv: one row per stop (docs/formats.md "Monte Carlo stops"). */
static void write_csv(FILE *f, const mc_args *a, const bc_train *t, const bc_mc_stop *st, long n)
{
    fprintf(f,
            "# brakecurve montecarlo stops v1\n# train=%s brake=%s v0_kmh=%g runs=%ld seed=%llu\n",
            t->name, bc_brake_mode_name(a->mode), a->v0_kmh, n, a->seed);
    fputs("run,stream_seed,stop_distance_m,stop_time_s,friction_z0", f);
    for (int k = 0; k < BC_MC_SOURCES; k++)
        fprintf(f, ",%s_factor", bc_mc_source_name((bc_mc_source_kind)k));
    fputs(",failed_brakes\n", f);
    for (long i = 0; i < n; i++) {
        fprintf(f, "%ld,%llu,%.9g,%.9g,%.9g", st[i].run, (unsigned long long)st[i].stream_seed,
                st[i].distance_m, st[i].time_s, st[i].friction_z0);
        for (int k = 0; k < BC_MC_SOURCES; k++)
            fprintf(f, ",%.9g", st[i].factor[k]);
        fprintf(f, ",%d\n", st[i].failed_brakes);
    }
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
    json_object_set_new(o, "friction_line",
                        json_pack("{sbsf}", "sampled", a->friction && a->line_correlation > 0.0,
                                  "correlation", a->line_correlation));
    json_object_set_new(
        o, "brake_failure",
        json_pack("{sbsf}", "sampled", a->brake_failure_p > 0.0, "p", a->brake_failure_p));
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
    json_object_set_new(o, "ce_attempts", json_integer(c->ce_attempts));
    json_object_set_new(o, "shift_z0", json_real(c->shift_z0));
    json_object_set_new(o, "chi2_scale", json_real(c->chi2_scale));
    json_object_set_new(o, "failure_q", json_real(c->failure_q));
    json_object_set_new(o, "failure_strata", json_integer(c->failure_strata));
    json_object_set_new(o, "failure_rest_p", json_real(c->failure_rest_p));
    json_object_set_new(o, "running_resistance", json_false());
    json_object_set_new(o, "degenerate", json_boolean(c->degenerate));
    json_object_set_new(o, "holds", json_boolean(c->holds));
    return o;
}

static json_t *sweep_json(const mc_args *a, const bc_train *t, const bc_mc_check_sweep *w)
{
    json_t *o = check_json(&w->check[w->worst]);
    json_object_set_new(o, "v_max_kmh", json_real(bc_mps_to_kmh(w->v_max_mps)));
    json_object_set_new(o, "worst_v0_kmh", json_real(bc_mps_to_kmh(w->v0_mps[w->worst])));
    json_object_set_new(o, "holds_at_every_speed", json_boolean(w->holds));
    const bc_mc_derive_level *dl = &w->derivation;
    json_object_set_new(
        o, "derivation",
        json_pack("{s:s, s:f, s:I, s:I, s:f, s:s}", "method", bc_mc_check_method_name(dl->method),
                  "target_exceed_p", dl->target_p, "trains", (json_int_t)dl->n_trains,
                  "min_stops_beyond", (json_int_t)dl->min_hits, "min_ess", dl->min_ess, "sources",
                  a->derive_as_checked ? "as checked" : "all (defaults)"));
    json_t *dj = json_object_get(o, "derivation");
    json_object_set_new(dj, "brake_failure_p",
                        json_real(a->derive_as_checked ? a->brake_failure_p : t->brake_failure_p));
    json_object_set_new(dj, "failure_strata", json_integer(dl->failure_strata));
    json_object_set_new(dj, "failure_rest_p", json_real(dl->failure_rest_p));
    json_t *sp = json_array();
    for (int q = 0; q < w->n_speeds; q++) {
        const bc_mc_check *c = &w->check[q];
        json_array_append_new(sp, json_pack("{s:f, s:f, s:f, s:f, s:f, s:s, s:b, s:b}", "v0_kmh",
                                            bc_mps_to_kmh(w->v0_mps[q]), "curve_m", c->curve_m,
                                            "exceed_p", c->exceed_p, "exceed_se", c->exceed_se,
                                            "exceed_upper", c->exceed_upper, "method",
                                            bc_mc_check_method_name(c->method), "degenerate",
                                            c->degenerate, "holds", c->holds));
    }
    json_object_set_new(o, "speeds", sp);
    return o;
}

static json_t *result_json(const mc_args *a, const bc_train *t, const bc_mc_result *r,
                           const bc_mc_check_sweep *c)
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
        json_object_set_new(o, "check", sweep_json(a, t, c));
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
    if (a->brake_failure_p > 0.0)
        printf(", brake failure p %g", a->brake_failure_p);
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

static void print_sweep(const mc_args *a, const bc_train *t, const bc_mc_check_sweep *w)
{
    const bc_mc_derive_level *dl = &w->derivation;
    const double pf = a->derive_as_checked ? a->brake_failure_p : t->brake_failure_p;
    printf("model derived for v_max %g km/h from full simulated stops (%s, %s "
           "sampling, %ld trains, target exceedance %.3g at a one-sided 95 %% bound)\n",
           bc_mps_to_kmh(w->v_max_mps),
           a->derive_as_checked ? "the sources as checked" : "every source at its default",
           bc_mc_check_method_name(dl->method), dl->n_trains, dl->target_p);
    if (pf > 0.0)
        printf("brake failures p %g per unit in the derivation: %d strata sampled, %.3g counted as "
               "exceeded\n",
               pf, dl->failure_strata, dl->failure_rest_p);
    for (int q = 0; q < w->n_speeds; q++) {
        const bc_mc_check *c = &w->check[q];
        printf("  from %6.1f km/h: model %8.2f m, P(stop > curve) %.4g, bound %.4g%s\n",
               bc_mps_to_kmh(w->v0_mps[q]), c->curve_m, c->exceed_p, c->exceed_upper,
               c->holds ? "" : (c->degenerate ? "  DEGENERATE" : "  EXCEEDS"));
    }
    printf("worst speed %g km/h:\n", bc_mps_to_kmh(w->v0_mps[w->worst]));
    print_check(&w->check[w->worst]);
    printf("the curve %s at every speed checked\n", w->holds ? "holds" : "is not shown to hold");
}

int bc_cmd_montecarlo(int argc, char **argv)
{
    mc_args a;
    args_default(&a);
    int rc = bc_args_parse(&spec, argc, argv, &a);
    if (rc != BC_ARGS_CONTINUE)
        return rc;
    char err[512];
    int exit_code = BC_EXIT_FAILURE;
    bc_out svg = {NULL, NULL, "", 0}, csv = {NULL, NULL, "", 0};
    bc_mc_check_sweep *c = NULL;
    bc_train *t = malloc(sizeof *t);
    double *d = malloc((size_t)a.runs * sizeof *d);
    bc_mc_stop *stops = a.csv_path ? malloc((size_t)a.runs * sizeof *stops) : NULL;
    if (!t || !d || (a.csv_path && !stops)) {
        bc_args_error(CMD, "out of memory");
        goto out;
    }
    rc = bc_train_file_read(a.train_path, a.sets, a.n_sets, t, err, sizeof err);
    if (rc < 0) {
        bc_args_error(CMD, "%s", err);
        goto out;
    }
    if (a.brake_failure_p < 0.0) /* not given: the train data's */
        a.brake_failure_p = (a.mask >> (BC_MC_SOURCES + 1)) & 1u ? t->brake_failure_p : 0.0;
    bc_progress prog;
    bc_progress_init(&prog, CMD, "stops", a.quiet, 0);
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
    p.brake_failure_p = a.brake_failure_p;
    p.line_correlation = a.line_correlation;
    if (prog.enabled) { /* else the calling thread simulates a share of the stops */
        p.progress = bc_progress_cb;
        p.progress_ctx = &prog;
    }
    bc_mc_result r;
    c = a.check ? malloc(sizeof *c) : NULL;
    if (a.check && !c) {
        bc_args_error(CMD, "out of memory");
        goto out;
    }
    if (a.check && !(a.curve_v_max_kmh > 0.0) && !(t->max_speed_mps > 0.0)) {
        bc_args_error(CMD,
                      "--check-curve: %s has no max_speed_kmh; give the speed the model must "
                      "cover with --curve-v-max-kmh",
                      a.train_path);
        goto out;
    }
    rc = bc_mc_run_stops(t, &p, stops, d, &r);
    if (rc == 0 && a.check) {
        bc_mc_check_params cp;
        bc_mc_check_params_default(&cp);
        cp.level = a.level;
        cp.method = a.method;
        cp.pilot_runs = a.pilot_runs;
        cp.curve_v_max_mps = bc_kmh_to_mps(a.curve_v_max_kmh);
        cp.derive_as_checked = a.derive_as_checked;
        double v0[BC_MC_DERIVE_MAX_SPEEDS];
        for (int q = 0; q < a.n_check_speeds; q++)
            v0[q] = bc_kmh_to_mps(a.check_speeds_kmh[q]);
        bc_mc_params pc = p; /* the check reports no progress */
        pc.progress = NULL;
        rc = bc_mc_check_model(t, &pc, &cp, v0, a.n_check_speeds, c);
        if (rc == -EDOM || rc == -ENODATA || rc == -ERANGE || rc == -E2BIG) {
            char why[400];
            if (rc == -ENODATA)
                snprintf(why, sizeof why,
                         "no friction statistics (no law with intervals or a \"cv\"): the "
                         "derived curve would state no friction margin; give the law a spread "
                         "(docs/train-file.md)");
            else
                bc_mc_derive_strerror(rc, t, t->brake_failure_p, c->derive_failed_stratum,
                                      c->derive_failed_stratum_p, why, sizeof why);
            bc_progress_end(&prog);
            bc_args_error(CMD, "%s: %s", a.train_path, why);
            goto out;
        }
        if (rc == -EINVAL) {
            bc_progress_end(&prog);
            bc_args_error(CMD, "--check-speeds-kmh: a speed above the model's v_max %g km/h",
                          a.curve_v_max_kmh > 0.0 ? a.curve_v_max_kmh
                                                  : bc_mps_to_kmh(t->max_speed_mps));
            goto out;
        }
    }
    bc_progress_end(&prog);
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
    if (a.svg_path) {
        if (bc_out_open(&svg, CMD, "--svg", a.svg_path) < 0)
            goto out;
        /* the histogram is of the stops from v0: mark the curve checked from v0 */
        const bc_mc_check *cv0 = NULL;
        for (int q = 0; c && q < c->n_speeds; q++)
            if (fabs(c->v0_mps[q] - p.v0_mps) < 1e-9)
                cv0 = &c->check[q];
        write_svg(svg.f, &a, t, d, &r, cv0);
        if (bc_out_close(&svg, CMD, "--svg") < 0)
            goto out;
    }
    if (a.csv_path) {
        if (bc_out_open(&csv, CMD, "--csv", a.csv_path) < 0)
            goto out;
        write_csv(csv.f, &a, t, stops, r.n_runs);
        if (bc_out_close(&csv, CMD, "--csv") < 0)
            goto out;
    }
    exit_code = a.check && !c->holds ? EXIT_NOT_SHOWN : BC_EXIT_OK;
    if (svg.to_stdout || csv.to_stdout)
        goto out; /* that file is the output */
    if (a.json) {
        json_t *o = result_json(&a, t, &r, c);
        char *text = json_dumps(o, JSON_INDENT(2) | JSON_PRESERVE_ORDER | JSON_REAL_PRECISION(10));
        json_decref(o);
        if (!text) {
            bc_args_error(CMD, "out of memory");
            exit_code = BC_EXIT_FAILURE;
            goto out;
        }
        puts(text);
        free(text);
    } else {
        print_text(&a, t, &r);
        if (a.check)
            print_sweep(&a, t, c);
    }
    if (bc_stdout_finish(CMD) < 0)
        exit_code = BC_EXIT_FAILURE;
out:
    bc_out_abort(&svg);
    bc_out_abort(&csv);
    free(c);
    free(stops);
    free(d);
    free(t);
    return exit_code;
}
