/* bcurve curves --train (curves_train.h): a train without a brake
 * percentage, described by its physics, gets the gamma braking model the
 * on-board needs (lib/gamma/gamma_physics.h), and the curves are computed
 * with it in place of the scenario's train braking description. The
 * derivation uses the library's default parameters and a fixed seed, so
 * the same files give the same output. */
#include "curves_train.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "args.h"
#include "curves_table.h"
#include "io/train_file.h"
#include "physics/units.h"

#define CMD "curves"
/* Step keys are printed in km/h rounded to 1e-9 km/h, like the grid
 * (docs/scenario.md 8): they were computed once from km/h (multiples of 5). */
#define KMH_ROUND 1e9

/* The ten M_NVEBCL levels as spelled in files and messages. */
static const double level_pct[BC_GAMMA_LEVELS] = {
    50.0, 90.0, 99.0, 99.9, 99.99, 99.999, 99.9999, 99.99999, 99.999999, 99.9999999,
};

static const char *const position_names[] = {"passenger_P", "freight_P", "freight_G"};

void bc__curves_train_init(curves_train *ct)
{
    memset(ct, 0, sizeof *ct);
}

int bc__curves_train_confidence(const char *option, const char *val, int percent, curves_train *ct)
{
    double x;
    if (bc_args_number(CMD, option, val, &x) < 0)
        return -1;
    if (ct->have_level) {
        bc_args_error(CMD,
                      "%s: the confidence level is given twice (--confidence or "
                      "--confidence-level)",
                      option);
        return -1;
    }
    if ((!percent && !(x > 0.0 && x < 1.0)) ||
        bc_gamma_level_index(percent ? x : 100.0 * x, &ct->level) < 0) {
        if (percent)
            bc_args_error(
                CMD, "%s: %s is not one of the M_NVEBCL levels " BC_GAMMA_LEVELS_TEXT " (percent)",
                option, val);
        else
            bc_args_error(CMD,
                          "%s: %s is not one of the M_NVEBCL levels 0.5, 0.9, 0.99, ..., "
                          "0.999999999 (a fraction; --confidence-level takes percent)",
                          option, val);
        return -1;
    }
    ct->have_level = true;
    return 0;
}

int bc__curves_train_check(const curves_train *ct)
{
    if (!ct->path && (ct->n_sets > 0 || ct->have_level)) {
        bc_args_error(CMD, "%s needs --train",
                      ct->n_sets > 0 ? "--set (--train-set)" : "--confidence (--confidence-level)");
        return -1;
    }
    return 0;
}

/* --- derivation ---------------------------------------------------------- */

/* One line per property of the derived model that limits what it states. */
static void warn(const curves_train *ct, double v_max_kmh)
{
    const bc_gamma_physics *g = &ct->gt.model;
    if (g->flags & BC_GAMMA_NO_STATISTICS)
        fprintf(stderr,
                "bcurve: warning: %s: no friction law has statistics: Kdry_rst = 1 at every "
                "level, no confidence can be stated for this model\n",
                ct->path);
    if (g->kdry_extrapolated[ct->level]) {
        char tail[64];
        if (isfinite(g->tail_dof))
            snprintf(tail, sizeof tail, "the Student-t tail model (%g dof)", g->tail_dof);
        else
            snprintf(tail, sizeof tail, "the normal tail model");
        fprintf(stderr,
                "bcurve: warning: %s: Kdry_rst at %.10g %% is extrapolated beyond the %ld "
                "draws by %s fitted to all draws%s: a model statement, not a sample "
                "quantile\n",
                ct->path, level_pct[ct->level], g->n_draws, tail,
                (g->flags & BC_GAMMA_TAIL_LINEARISED) ? " (to first order: the ratio is not "
                                                        "linear in the friction)"
                                                      : "");
    }
    if (g->flags & BC_GAMMA_BEYOND_DATA)
        fprintf(stderr,
                "bcurve: warning: %s: max_speed_kmh %g is above the friction data (up to %g "
                "km/h): the highest tabulated friction is held above it, optimistic for a "
                "falling friction\n",
                ct->path, v_max_kmh, bc_mps_to_kmh(g->v_data_max_mps));
    if (g->flags & BC_GAMMA_NORMAL_ASSUMED)
        fprintf(stderr,
                "bcurve: warning: %s: a friction table has no dof: its intervals were read as "
                "normal, which understates the tails\n",
                ct->path);
}

int bc__curves_train_apply(const char *scenario_path, curves_train *ct, bc_scenario *sc)
{
    if (!ct->path)
        return BC_EXIT_OK;
    bc_etcs_train *tr = &sc->train;
    const double v_max_kmh = round(bc_mps_to_kmh(tr->max_speed_mps) * KMH_ROUND) / KMH_ROUND;
    char err[512], level_name[512];
    bc_train *t = malloc(sizeof *t);
    if (!t) {
        fprintf(stderr, "bcurve: %s: out of memory\n", ct->path);
        return BC_EXIT_FAILURE;
    }
    int rc = bc_train_file_read(ct->path, ct->sets, ct->n_sets, t, err, sizeof err);
    if (rc < 0) {
        fprintf(stderr, "bcurve: %s\n", err);
        free(t);
        return BC_EXIT_FAILURE;
    }
    /* The braking description: the derived models, friction brakes only.
     * Interfaces, timings, speed, antenna, rotating mass and the normal
     * service model stay the scenario's. */
    snprintf(level_name, sizeof level_name, "%s: national_values.M_NVEBCL", scenario_path);
    const bc_gamma_train_model_names names = {ct->path, scenario_path,
                                              ct->have_level ? "--confidence-level" : level_name};
    const double pct = ct->have_level ? level_pct[ct->level] : sc->nv.m_nvebcl_pct;
    rc = bc_gamma_train_model_replace(t, pct, &names, tr, &ct->gt, err, sizeof err);
    free(t);
    if (rc < 0) {
        fprintf(stderr, "bcurve: %s%s\n", err,
                rc == -EINVAL && !ct->have_level ? "; or give --confidence-level" : "");
        return BC_EXIT_FAILURE;
    }
    ct->level = ct->gt.level;
    warn(ct, v_max_kmh);
    return BC_EXIT_OK;
}

/* --- JSON ---------------------------------------------------------------- */

static void json_kmh(FILE *out, double v_mps)
{
    bc__curves_json_number(out, round(bc_mps_to_kmh(v_mps) * KMH_ROUND) / KMH_ROUND);
}

/* A step list in scenario form: [{"v_from_kmh": V, "<value_key>": X}, ...]. */
static void json_steps(FILE *out, const bc_step_fn *f, const char *value_key)
{
    fputc('[', out);
    for (int k = 0; k < f->n; k++) {
        fputs(k ? ",{\"v_from_kmh\":" : "{\"v_from_kmh\":", out);
        json_kmh(out, f->from[k]);
        fprintf(out, ",\"%s\":", value_key);
        bc__curves_json_number(out, f->value[k]);
        fputc('}', out);
    }
    fputc(']', out);
}

static void json_model(FILE *out, const bc_brake_model *m)
{
    fputs("{\"steps\":", out);
    json_steps(out, &m->a_mps2, "a_mps2");
    fputs(",\"t_build_up_s\":", out);
    bc__curves_json_number(out, m->t_build_up_s);
    fputs(",\"t_react_s\":", out);
    bc__curves_json_number(out, m->t_react_s);
    fputc('}', out);
}

static void json_flags(FILE *out, unsigned flags)
{
    static const struct {
        unsigned bit;
        const char *name;
    } names[] = {
        {BC_GAMMA_NO_STATISTICS, "no_statistics"},
        {BC_GAMMA_NORMAL_ASSUMED, "normal_assumed"},
        {BC_GAMMA_BEYOND_DATA, "beyond_data"},
        {BC_GAMMA_TAIL_LINEARISED, "tail_linearised"},
    };
    int n = 0;
    fputc('[', out);
    for (size_t k = 0; k < sizeof names / sizeof names[0]; k++) {
        if (flags & names[k].bit)
            fprintf(out, "%s\"%s\"", n++ ? "," : "", names[k].name);
    }
    fputc(']', out);
}

void bc__curves_train_write_json(FILE *out, const curves_train *ct)
{
    if (!ct->path)
        return;
    const bc_gamma_physics *g = &ct->gt.model;
    bc_gamma_set set;
    bc_gamma_physics_set(g, ct->level, &set);
    fputs(",\"train_file\":", out);
    bc__curves_json_string(out, ct->path);
    fputs(",\"confidence_level_pct\":", out);
    bc__curves_json_number(out, level_pct[ct->level]);
    fprintf(out, ",\"kdry_extrapolated\":%s", g->kdry_extrapolated[ct->level] ? "true" : "false");
    fprintf(out, ",\"kdry_method\":\"%s\",\"kdry_tail\":\"%s\",\"kdry_target_exceed_p\":",
            bc_mc_check_method_name(ct->gt.derivation.method),
            bc_gamma_kdry_tail_name(g->kdry_tail[ct->level]));
    bc__curves_json_number(out, ct->gt.derivation.target_p);
    fputs(",\"brake_failure_p\":", out);
    bc__curves_json_number(out, ct->gt.brake_failure_p);
    fprintf(out, ",\"failure_strata\":%d", ct->gt.derivation.failure_strata);
    /* train.gamma of a scenario file, as used */
    fprintf(out, ",\n\"gamma\":{\"brake_position\":\"%s\",\"emergency\":",
            position_names[ct->gt.position]);
    json_model(out, &set.emergency);
    fputs(",\"service\":", out);
    json_model(out, &set.service);
    fputs(",\"kdry_rst\":", out);
    json_steps(out, &set.kdry_rst, "k");
    fputs(",\"kwet_rst\":", out);
    json_steps(out, &set.kwet_rst, "k");
    fputs("},\n\"gamma_physics\":{\"v_max_kmh\":", out);
    json_kmh(out, g->v_max_mps);
    fprintf(out, ",\"n_draws\":%ld,\"seed\":%d,\"correlation\":", g->n_draws, BC_GAMMA_TRAIN_SEED);
    bc__curves_json_number(out, g->correlation);
    fputs(",\"cv_no_intervals\":", out);
    bc__curves_json_number(out, g->cv_no_intervals);
    fputs(",\"flags\":", out);
    json_flags(out, g->flags);
    fputs(",\"tail_dof\":", out);
    bc__curves_json_number(out, g->tail_dof); /* null: normal */
    fputs(",\"adhesion_use_max\":", out);
    bc__curves_json_number(out, g->adhesion_use_max);
    fputs(",\"length_m\":", out);
    bc__curves_json_number(out, ct->gt.length_m);
    fputs(",\"kdry_rst_levels\":[", out);
    for (int l = 0; l < BC_GAMMA_LEVELS; l++) {
        fputs(l ? ",\n{\"level_pct\":" : "\n{\"level_pct\":", out);
        bc__curves_json_number(out, level_pct[l]);
        fprintf(out, ",\"extrapolated\":%s,\"tail\":\"%s\",\"steps\":",
                g->kdry_extrapolated[l] ? "true" : "false",
                bc_gamma_kdry_tail_name(g->kdry_tail[l]));
        json_steps(out, &g->kdry_rst[l], "k");
        fputc('}', out);
    }
    fputs("]}", out);
}
