/* The Monte Carlo sources of issue 12 item 4 (lib/montecarlo/montecarlo.h,
 * docs/montecarlo.md "Sources besides friction"): per-demand brake
 * failures (Bernoulli per brake unit, importance sampling with exact
 * likelihood ratios, a vehicle's brake_units sharing its force), the
 * correlation of the friction laws' line errors, the mass and gain sources
 * switched on and off, the isolated vehicle of the train file
 * (brake_isolated) in the nominal stop and the derived curve, and the
 * failures in the derivation (stratified per failure class as the check,
 * docs/margins.md "Brake failures in the derivation"; the train file's
 * brake_failure_p in the deployed model). Trains: sim-feeds/trains/korail-7600-{2,20}flat.json. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include "bc_assert.h"

#include <errno.h>
#include <math.h>
#include <string.h>

#include "gamma/gamma_physics.h"
#include "montecarlo/mc_internal.h" /* the failure classes and strata (library-internal) */
#include "montecarlo/montecarlo.h"
#include "mc_check_util.h"
#include "ref_util.h"

#define KORAIL20 "sim-feeds/trains/korail-7600-20flat.json"
#define KORAIL2 "sim-feeds/trains/korail-7600-2flat.json"
#define N_DRAWS 4000L
#define N_KEEP 20L

static void params(bc_mc_params *p, uint64_t seed)
{
    bc_mc_params_default(p);
    p->v0_mps = bc_kmh_to_mps(120.0);
    p->seed = seed;
}

/* ---- brake failures: the stated Bernoulli draw --------------------------- */

typedef struct fail_count {
    const bc_train *t;
    long failed, braked;
    int exact; /* failed brakes have gain 0, the others the original's bit for bit */
} fail_count;

static int count_fn(void *user, long i, const bc_train *d)
{
    (void)i;
    fail_count *c = user;
    for (int k = 0; k < c->t->n_vehicles; k++) {
        const double g = d->vehicles[k].gain_n_per_bar, g0 = c->t->vehicles[k].gain_n_per_bar;
        c->braked++;
        c->failed += g == 0.0;
        c->exact &= g == 0.0 || g == g0;
    }
    return 0;
}

/* p = 0.1 per braked vehicle (friction and gain off, so a gain is either
 * the original's or 0): over 4000 trains of 21 braked vehicles the share
 * of failed brakes is 0.1 within 5 standard errors sqrt(p (1 - p) / n). */
static void failures_have_the_stated_probability(void **state)
{
    (void)state;
    bc_train *t = ref_load_train(KORAIL20, NULL, 0);
    bc_mc_params p;
    params(&p, 11);
    p.friction = 0;
    for (int s = 0; s < BC_MC_SOURCES; s++)
        p.source[s].cv = 0.0;
    p.brake_failure_p = 0.1;
    fail_count c = {t, 0, 0, 1};
    assert_int_equal(bc_mc_draw_trains(t, &p, N_DRAWS, count_fn, &c), 0);
    const double share = (double)c.failed / (double)c.braked;
    print_message("failed brakes: %ld of %ld (%.4f, p 0.1)\n", c.failed, c.braked, share);
    assert_true(c.exact);
    assert_near(share, 0.1, 5.0 * sqrt(0.1 * 0.9 / (double)c.braked));
    /* out of range */
    p.brake_failure_p = 0.6;
    assert_int_equal(bc_mc_draw_trains(t, &p, 10, count_fn, &c), -EINVAL);
    p.brake_failure_p = -1e-3;
    assert_int_equal(bc_mc_draw_trains(t, &p, 10, count_fn, &c), -EINVAL);
    p.brake_failure_p = 0.0;
    p.line_correlation = 1.5;
    assert_int_equal(bc_mc_draw_trains(t, &p, 10, count_fn, &c), -EINVAL);
    free(t);
}

/* ---- switching a new source off changes nothing else ------------------- */

typedef struct keep {
    long n;
    bc_train *tr; /* N_KEEP trains */
} keep;

static int keep_fn(void *user, long i, const bc_train *d)
{
    keep *k = user;
    k->tr[i] = *d;
    k->n = i + 1;
    return 0;
}

static bc_train *draw_keep(const bc_train *t, const bc_mc_params *p)
{
    keep k = {0, calloc(N_KEEP, sizeof(bc_train))};
    assert_non_null(k.tr);
    assert_int_equal(bc_mc_draw_trains(t, p, N_KEEP, keep_fn, &k), 0);
    assert_int_equal(k.n, N_KEEP);
    return k.tr;
}

enum { NEW_MASS, NEW_GAIN, NEW_FAILURE, NEW_LINE, NEW_SOURCES };

/* The fields source `which` and the new sources drawn after it write (the
 * draw order: mass, gain, failures, line), copied from `from` to `to`. */
static void copy_fields(int which, const bc_train *from, bc_train *to)
{
    for (int k = 0; k < from->n_vehicles; k++) {
        if (which == NEW_MASS) {
            to->vehicles[k].mass_kg = from->vehicles[k].mass_kg;
            to->vehicles[k].rot_mass_factor = from->vehicles[k].rot_mass_factor;
        }
        if (which == NEW_MASS || which == NEW_GAIN || which == NEW_FAILURE) {
            to->vehicles[k].gain_n_per_bar = from->vehicles[k].gain_n_per_bar;
        }
    }
    if (which == NEW_MASS) {
        to->mass_kg = from->mass_kg;
        to->equivalent_mass_kg = from->equivalent_mass_kg;
    }
    { /* the line normal is drawn last: after every new source */
        for (int l = 0; l < from->n_friction_laws; l++)
            to->friction[l].scale = from->friction[l].scale;
    }
}

/* Each new source on (every other source at its default) against off: the
 * drawn trains differ only in the fields that source and the new sources
 * drawn after it write; the rest, friction and every existing source's
 * draw included, bit for bit (the new sources draw after them, and nothing
 * when off); with it off its fields are the original's. */
static void switching_a_source_off_leaves_every_field(void **state)
{
    (void)state;
    bc_train *t = ref_load_train(KORAIL20, NULL, 0);
    for (int which = 0; which < NEW_SOURCES; which++) {
        bc_mc_params on, off;
        params(&on, 5);
        on.brake_failure_p = 0.2;
        on.line_correlation = 1.0;
        off = on;
        if (which == NEW_MASS)
            off.source[BC_MC_MASS].cv = 0.0;
        else if (which == NEW_GAIN)
            off.source[BC_MC_GAIN].cv = 0.0;
        else if (which == NEW_FAILURE)
            off.brake_failure_p = 0.0;
        else
            off.line_correlation = 0.0;
        bc_train *a = draw_keep(t, &on), *b = draw_keep(t, &off);
        long differ = 0;
        for (long i = 0; i < N_KEEP; i++) {
            differ += memcmp(&a[i], &b[i], sizeof a[i]) != 0;
            copy_fields(which, &b[i], &a[i]);
            assert_memory_equal(&a[i], &b[i], sizeof a[i]);
            for (int k = 0; k < t->n_vehicles; k++) {
                if (which == NEW_MASS)
                    assert_true(b[i].vehicles[k].mass_kg == t->vehicles[k].mass_kg);
                if (which == NEW_MASS)
                    assert_true(b[i].mass_kg == t->mass_kg);
            }
        }
        assert_true(differ > 0); /* the source does act when on */
        free(a);
        free(b);
    }
    /* gain and failures off, friction on the law scales: the gains are the
     * original's */
    bc_mc_params p;
    params(&p, 6);
    p.source[BC_MC_GAIN].cv = 0.0;
    bc_train *c = draw_keep(t, &p);
    for (long i = 0; i < N_KEEP; i++)
        for (int k = 0; k < t->n_vehicles; k++)
            assert_true(c[i].vehicles[k].gain_n_per_bar == t->vehicles[k].gain_n_per_bar);
    free(c);
    free(t);
}

/* ---- the line errors' correlation between the laws ---------------------- */

typedef struct scales {
    const bc_train *t;
    double s[2][N_DRAWS];
} scales;

static int scale_fn(void *user, long i, const bc_train *d)
{
    scales *c = user;
    for (int l = 0; l < 2; l++)
        c->s[l][i] = d->friction[l].scale / c->t->friction[l].scale;
    return 0;
}

static double correlation(const double *a, const double *b, long n)
{
    double ma = 0.0, mb = 0.0, saa = 0.0, sbb = 0.0, sab = 0.0;
    for (long i = 0; i < n; i++) {
        ma += a[i];
        mb += b[i];
    }
    ma /= (double)n;
    mb /= (double)n;
    for (long i = 0; i < n; i++) {
        saa += (a[i] - ma) * (a[i] - ma);
        sbb += (b[i] - mb) * (b[i] - mb);
        sab += (a[i] - ma) * (b[i] - mb);
    }
    return sab / sqrt(saa * sbb);
}

/* KORAIL, friction only, residual correlation 1 (the law scales carry the
 * friction): mu_L / mean_L - 1 = w (ci_L G_L + res_L Z0) / mean_L, so the
 * two laws' scales have the correlation (ci_0 ci_1 r + res_0 res_1) /
 * sqrt((ci_0^2 + res_0^2)(ci_1^2 + res_1^2)) (the common w cancels) for
 * line correlation r: measured within 0.05 (its standard error is below
 * 0.016 at n = 4000) for r = 0, 0.5, 1; r = 1 raises it. */
static void line_errors_have_the_stated_correlation(void **state)
{
    (void)state;
    bc_train *t = ref_load_train(KORAIL20, NULL, 0);
    bc_gamma_physics_params gp;
    bc_gamma_physics_params_default(&gp);
    bc_gamma_draw *d;
    assert_int_equal(bc_gamma_draw_create(t, &gp, bc_kmh_to_mps(120.0), &d), 0);
    assert_int_equal(bc_gamma_draw_n_laws(d), 2);
    double mean[2], ci[2], res[2];
    for (int l = 0; l < 2; l++)
        assert_int_equal(bc_gamma_draw_law_stats(d, l, &mean[l], &ci[l], &res[l]), 0);
    bc_gamma_draw_destroy(d);
    const double r[3] = {0.0, 0.5, 1.0};
    double measured[3];
    for (int j = 0; j < 3; j++) {
        bc_mc_params p;
        params(&p, 21);
        bc_mc_params_friction_only(&p);
        p.line_correlation = r[j];
        scales *c = calloc(1, sizeof *c);
        assert_non_null(c);
        c->t = t;
        assert_int_equal(bc_mc_draw_trains(t, &p, N_DRAWS, scale_fn, c), 0);
        measured[j] = correlation(c->s[0], c->s[1], N_DRAWS);
        const double want =
            (ci[0] * ci[1] * r[j] + res[0] * res[1]) /
            sqrt((ci[0] * ci[0] + res[0] * res[0]) * (ci[1] * ci[1] + res[1] * res[1]));
        print_message("line correlation %.1f: scales' correlation %.4f (stated %.4f)\n", r[j],
                      measured[j], want);
        assert_near(measured[j], want, 0.05);
        free(c);
    }
    assert_true(measured[2] > measured[0]);
    free(t);
}

/* ---- the stratified check against plain sampling ------------------------ */

/* KORAIL + 2 (3 braked vehicles), friction and failures p = 0.02, no
 * running resistance (as the check): the curve at the 99 % quantile of a
 * plain run (most of its tail is a failed brake). Plain Bernoulli sampling
 * (bc_mc_run, 20000 stops: every brake fails or not on its own) against
 * the check stratified on the numbers of failed brakes per failure class
 * (the locomotive; the two wagons) with importance sampling in each
 * stratum (4000 stops per stratum): they agree within 4 combined standard
 * errors; strata of probability >= 1e-3 (1 - c) sampled (here (0, 0),
 * (0, 1), (0, 2), (1, 0), (1, 1); (1, 2), P = 0.02 x 0.02^2 = 8e-6, is
 * counted as exceeded). */
static void failure_strata_agree_with_plain_sampling(void **state)
{
    (void)state;
    bc_train *t = ref_load_train(KORAIL2, NULL, 0);
    t->has_davis = 0;
    for (int k = 0; k < t->n_vehicles; k++)
        t->vehicles[k].has_davis = 0;
    bc_mc_params p;
    params(&p, 3);
    bc_mc_params_friction_only(&p);
    p.brake_failure_p = 0.02;
    p.n_threads = 2;
    p.n_runs = 20000;
    bc_mc_result r;
    double *d = malloc((size_t)p.n_runs * sizeof *d);
    assert_non_null(d);
    assert_int_equal(bc_mc_run(t, &p, d, &r), 0);
    double curve = 0.0;
    for (int k = 0; k < r.n_quantiles; k++)
        if (r.p[k] == 0.99)
            curve = r.q_m[k];
    assert_true(curve > 0.0);
    long hits = 0;
    for (long i = 0; i < p.n_runs; i++)
        hits += d[i] > curve;
    const double pp = (double)hits / (double)p.n_runs;
    const double pp_se = sqrt(pp * (1.0 - pp) / (double)p.n_runs);
    free(d);
    bc_mc_check_params cp;
    bc_mc_check_params_default(&cp);
    cp.level = 2;
    cp.curve_m = curve;
    cp.method = BC_MC_CHECK_IMPORTANCE;
    bc_mc_check is;
    bc_mc_params pi = p;
    pi.seed = 202;
    pi.n_runs = 4000;
    assert_int_equal(bc_mc_check_curve(t, &pi, &cp, &is), 0);
    const double se = sqrt(pp_se * pp_se + is.exceed_se * is.exceed_se);
    print_message("curve %.1f m: plain %.5f +- %.5f, strata %d: %.5f +- %.5f (rest %.2g)\n", curve,
                  pp, pp_se, is.failure_strata, is.exceed_p, is.exceed_se, is.failure_rest_p);
    assert_int_equal(is.failure_strata, 5);
    assert_near(is.failure_rest_p, 8e-6, 1e-9);
    assert_false(is.degenerate);
    assert_near(is.exceed_p, pp, 4.0 * se);
    free(t);
}

/* ADE 19, one braked vehicle, p = 1e-3: with probability p the railcar has
 * no brake and never stops, so no curve holds at 99.99 %: the stratified
 * check finds P(stop > curve) = p within 2 % (the failed stratum: every
 * stop beyond) and the curve not holding, though the stratum without failures
 * alone would hold. */
static void a_rare_failure_is_found_at_a_high_level(void **state)
{
    (void)state;
    bc_train *t = ref_load_train("sim-feeds/trains/ade19.json", NULL, 0);
    bc_mc_params p;
    params(&p, 9);
    p.v0_mps = bc_kmh_to_mps(80.0);
    p.n_threads = 2;
    p.n_runs = 2000;
    p.brake_failure_p = 1e-3;
    bc_mc_check_params cp;
    bc_mc_check_params_default(&cp);
    cp.level = 4;
    cp.curve_m = 400.0; /* beyond the deployed 99.9999999 % curve (398.5 m) */
    bc_mc_check c;
    assert_int_equal(bc_mc_check_curve(t, &p, &cp, &c), 0);
    print_message("ADE 19, p 1e-3, 400 m from 80 km/h: %.4g (bound %.4g), strata %d\n", c.exceed_p,
                  c.exceed_upper, c.failure_strata);
    assert_int_equal(c.failure_strata, 2);
    assert_near(c.exceed_p, 1e-3, 2e-5); /* the failed stratum: 1e-3 x (1 within its se) */
    assert_true(c.exceed_upper >= 1e-3);
    assert_false(c.holds);
    p.brake_failure_p = 0.0;
    assert_int_equal(bc_mc_check_curve(t, &p, &cp, &c), 0);
    assert_true(c.holds);
    free(t);
}

/* ---- the isolated vehicle of the train file ----------------------------- */

/* KORAIL + 2 with the locomotive's brake isolated: the nominal stop from
 * 120 km/h is longer, and so are the nominal gamma model and the curve
 * derived from full simulated stops (90 %, friction only, from 120 km/h). */
static void isolated_vehicle_gives_longer_stops_and_curves(void **state)
{
    (void)state;
    const char *sets[] = {"vehicles[0].brake_isolated=true"};
    bc_train *t = ref_load_train(KORAIL2, NULL, 0);
    bc_train *ti = ref_load_train(KORAIL2, sets, 1);
    assert_int_equal(ti->vehicles[0].braked, 0);
    bc_stop_config c;
    assert_int_equal(bc_stop_config_default(t, &c), 0);
    const double d = ref_stop_m(t, &c, 120.0);
    assert_int_equal(bc_stop_config_default(ti, &c), 0);
    const double di = ref_stop_m(ti, &c, 120.0);
    bc_mc_params p;
    params(&p, 1);
    bc_mc_params_friction_only(&p);
    p.n_threads = 2;
    bc_mc_derive_params dp;
    bc_mc_derive_params_default(&dp);
    dp.v_max_mps = bc_kmh_to_mps(120.0);
    dp.levels = 1u << 1;
    dp.n_plain = 1000;
    bc_gamma_physics *g = malloc(sizeof *g), *gi = malloc(sizeof *gi);
    bc_mc_derivation *info = malloc(sizeof *info), *infoi = malloc(sizeof *infoi);
    assert_true(g && gi && info && infoi);
    assert_int_equal(bc_mc_derive_gamma(t, &p, &dp, g, info), 0);
    assert_int_equal(bc_mc_derive_gamma(ti, &p, &dp, gi, infoi), 0);
    const int q = info->n_speeds - 1;
    double nom, nomi;
    assert_int_equal(bc_gamma_step_distance_m(&g->emergency, &g->kdry_rst[0], dp.v_max_mps, &nom),
                     0);
    assert_int_equal(
        bc_gamma_step_distance_m(&gi->emergency, &gi->kdry_rst[0], dp.v_max_mps, &nomi), 0);
    print_message("120 km/h: nominal stop %.1f -> %.1f m, nominal model %.1f -> %.1f m, "
                  "derived 90 %% curve %.1f -> %.1f m\n",
                  d, di, nom, nomi, info->model_m[1][q], infoi->model_m[1][q]);
    assert_true(di > 1.2 * d);
    assert_true(nomi > 1.2 * nom);
    assert_true(infoi->model_m[1][q] > 1.2 * info->model_m[1][q]);
    for (int k = 0; k < info->n_speeds; k++)
        assert_true(infoi->model_m[1][k] > info->model_m[1][k]);
    free(infoi);
    free(info);
    free(gi);
    free(g);
    free(ti);
    free(t);
}

/* ---- brake units: a failure takes its share of the vehicle's force ------ */

typedef struct unit_count {
    const bc_train *t;
    long whole, half, none, other;
} unit_count;

static int unit_fn(void *user, long i, const bc_train *d)
{
    (void)i;
    unit_count *c = user;
    for (int k = 0; k < c->t->n_vehicles; k++) {
        const double g = d->vehicles[k].gain_n_per_bar, g0 = c->t->vehicles[k].gain_n_per_bar;
        if (g == g0)
            c->whole++;
        else if (fabs(g - 0.5 * g0) <= 1e-12 * g0)
            c->half++;
        else if (g == 0.0)
            c->none++;
        else
            c->other++;
    }
    return 0;
}

/* KORAIL + 2 with two brake units per vehicle, p = 0.3 per unit (friction
 * and the gain source off): a vehicle keeps its whole gain with
 * probability 0.49, half of it with 0.42, none with 0.09 (within 5
 * standard errors over 4000 trains of 3 vehicles), never another value. */
static void brake_units_share_the_vehicle_force(void **state)
{
    (void)state;
    const char *sets[] = {"vehicles[*].brake_units=2"};
    bc_train *t = ref_load_train(KORAIL2, sets, 1);
    assert_int_equal(bc_vehicle_brake_units(&t->vehicles[2]), 2);
    bc_mc_params p;
    params(&p, 21);
    p.friction = 0;
    for (int s = 0; s < BC_MC_SOURCES; s++)
        p.source[s].cv = 0.0;
    p.brake_failure_p = 0.3;
    unit_count c = {t, 0, 0, 0, 0};
    assert_int_equal(bc_mc_draw_trains(t, &p, N_DRAWS, unit_fn, &c), 0);
    const double n = (double)(c.whole + c.half + c.none);
    print_message("vehicles: whole %ld, half %ld, none %ld, other %ld\n", c.whole, c.half, c.none,
                  c.other);
    assert_int_equal(c.other, 0);
    assert_near((double)c.whole / n, 0.49, 5.0 * sqrt(0.49 * 0.51 / n));
    assert_near((double)c.half / n, 0.42, 5.0 * sqrt(0.42 * 0.58 / n));
    assert_near((double)c.none / n, 0.09, 5.0 * sqrt(0.09 * 0.91 / n));
    free(t);
}

/* ---- the derivation stratified on the failures -------------------------- */

static void derive_params(bc_mc_derive_params *dp, double v_max_kmh, int level)
{
    bc_mc_derive_params_default(dp);
    dp->v_max_mps = bc_kmh_to_mps(v_max_kmh);
    dp->levels = 1u << level;
    dp->n_importance = 1000;
}

/* KORAIL + 2, friction and failures p = 1e-3 (P(K >= 1) = 3e-3, above
 * 1 - c = 1e-3): the 99.9 % curve derived with the failures, stratified,
 * holds under the stratified check from 60 and 30 km/h; the curve derived
 * without them does not hold under the same check, and the stratified one
 * is longer. */
static void a_curve_derived_with_failures_holds_them(void **state)
{
    (void)state;
    bc_train *t = ref_load_train(KORAIL2, NULL, 0);
    bc_mc_params p;
    params(&p, 5);
    bc_mc_params_friction_only(&p);
    p.n_threads = 2;
    p.brake_failure_p = 1e-3;
    bc_mc_derive_params dp;
    derive_params(&dp, 60.0, 3);
    bc_gamma_physics *g = malloc(sizeof *g), *g0 = malloc(sizeof *g0);
    bc_mc_derivation *info = malloc(sizeof *info), *info0 = malloc(sizeof *info0);
    assert_true(g && g0 && info && info0);
    assert_int_equal(bc_mc_derive_gamma(t, &p, &dp, g, info), 0);
    assert_true(info->level[3].failure_strata >= 2);
    bc_mc_params p0 = p;
    p0.brake_failure_p = 0.0;
    assert_int_equal(bc_mc_derive_gamma(t, &p0, &dp, g0, info0), 0);
    assert_int_equal(info0->level[3].failure_strata, 0);
    const double speeds[] = {60.0, 30.0};
    for (int i = 0; i < 2; i++) {
        bc_mc_params pc = p;
        pc.v0_mps = bc_kmh_to_mps(speeds[i]);
        pc.n_runs = 2000;
        pc.seed = 77;
        bc_mc_check_params cp;
        bc_mc_check_params_default(&cp);
        cp.level = 3;
        bc_mc_check c, c0;
        assert_int_equal(
            bc_gamma_step_distance_m(&g->emergency, &g->kdry_rst[3], pc.v0_mps, &cp.curve_m), 0);
        const double with = cp.curve_m;
        assert_int_equal(bc_mc_check_curve(t, &pc, &cp, &c), 0);
        assert_int_equal(
            bc_gamma_step_distance_m(&g0->emergency, &g0->kdry_rst[3], pc.v0_mps, &cp.curve_m), 0);
        assert_int_equal(bc_mc_check_curve(t, &pc, &cp, &c0), 0);
        print_message("%g km/h: derived with failures %.1f m, bound %.3g; without %.1f m, bound "
                      "%.3g\n",
                      speeds[i], with, c.exceed_upper, cp.curve_m, c0.exceed_upper);
        assert_true(with > cp.curve_m);
        assert_true(c.holds);
        assert_false(c0.holds);
    }
    free(info0);
    free(info);
    free(g0);
    free(g);
    free(t);
}

/* ADE 19, p = 1e-4 per unit, 99.9999 %: with its one brake unit the
 * stratum of one failure (P = 1e-4, no brake at all) leaves no finite
 * curve: -EDOM naming that stratum; with two units (a failure halves the
 * force, both failing has P = 1e-8 < 1 - c) the curve is derived, longer
 * than without failures. */
static void no_finite_curve_names_the_failed_stratum(void **state)
{
    (void)state;
    bc_train *t = ref_load_train("sim-feeds/trains/ade19.json", NULL, 0);
    bc_mc_params p;
    params(&p, 5);
    p.n_threads = 2;
    p.brake_failure_p = 1e-4;
    bc_mc_derive_params dp;
    derive_params(&dp, 80.0, 6);
    bc_gamma_physics *g = malloc(sizeof *g);
    bc_mc_derivation *info = malloc(sizeof *info);
    assert_true(g && info);
    assert_int_equal(bc_mc_derive_gamma(t, &p, &dp, g, info), -EDOM);
    assert_int_equal(info->failed_stratum, 1);
    char why[400];
    bc_mc_derive_strerror(-EDOM, t, p.brake_failure_p, info->failed_stratum, info->failed_stratum_p,
                          why, sizeof why);
    print_message("%s\n", why);
    assert_non_null(strstr(why, "with 1 of the train's 1 brake units failed"));
    assert_non_null(strstr(why, "no brake force is left"));
    t->vehicles[0].brake_units = 2;
    assert_int_equal(bc_mc_derive_gamma(t, &p, &dp, g, info), 0);
    assert_int_equal(info->failed_stratum, -1);
    const double with = info->model_m[6][info->n_speeds - 1];
    p.brake_failure_p = 0.0;
    assert_int_equal(bc_mc_derive_gamma(t, &p, &dp, g, info), 0);
    print_message("80 km/h, 99.9999 %%: two units %.1f m, no failures %.1f m\n", with,
                  info->model_m[6][info->n_speeds - 1]);
    assert_true(with > info->model_m[6][info->n_speeds - 1]);
    free(info);
    free(g);
    free(t);
}

/* The deployed model takes the train file's brake_failure_p. */
static void the_deployed_model_uses_the_train_failure_p(void **state)
{
    (void)state;
    const char *sets[] = {"brake_failure_p=1e-3"};
    bc_train *t = ref_load_train(KORAIL2, NULL, 0), *tf = ref_load_train(KORAIL2, sets, 1);
    assert_true(tf->brake_failure_p == 1e-3);
    bc_gamma_physics *g = malloc(sizeof *g), *gf = malloc(sizeof *gf);
    assert_true(g && gf);
    const double v = bc_kmh_to_mps(40.0);
    assert_int_equal(bc_mc_deployed_model(t, v, 3, 2, g, NULL), 0);
    assert_int_equal(bc_mc_deployed_model(tf, v, 3, 2, gf, NULL), 0);
    double d, df;
    assert_int_equal(bc_gamma_step_distance_m(&g->emergency, &g->kdry_rst[3], v, &d), 0);
    assert_int_equal(bc_gamma_step_distance_m(&gf->emergency, &gf->kdry_rst[3], v, &df), 0);
    print_message("40 km/h, 99.9 %%: %.1f m, with brake_failure_p 1e-3 %.1f m\n", d, df);
    assert_true(df > 1.2 * d);
    free(gf);
    free(g);
    free(tf);
    free(t);
}

/* ---- failure classes and strata ------------------------------------------ */

/* KORAIL + 20: two failure classes (the locomotive, 1 unit; the 20 wagons);
 * with two units per wagon 41 units. The strata of p = 1e-4 above 1e-12
 * start with the failure-free one, each is at least 1e-12, their
 * probabilities and the pruned rest sum to 1 (1e-12), and the stratum of
 * one failed wagon unit has 40 x 1e-4 x (1 - 1e-4)^40. Nine kinds of
 * vehicle: the ninth joins the eighth class. */
static void failure_strata_are_exact(void **state)
{
    (void)state;
    const char *sets[] = {"vehicles[1].brake_units=2"};
    bc_train *t = ref_load_train(KORAIL20, sets, 1);
    bc__mc_classes cl;
    bc__mc_classes_of(t, &cl);
    assert_int_equal(cl.n, 2);
    assert_int_equal(cl.units[0], 1);
    assert_int_equal(cl.units[1], 40);
    assert_int_equal(bc__mc_n_units(t), 41);
    bc__mc_stratum *st = NULL;
    double rest = -1.0;
    const int n = bc__mc_strata(&cl, 1e-4, 1e-12, &st, &rest);
    assert_true(n >= 4 && st);
    assert_int_equal(st[0].failed, 0);
    double sum = rest, one_wagon = 0.0;
    for (int j = 0; j < n; j++) {
        assert_true(st[j].p >= 1e-12);
        assert_int_equal(st[j].failed, st[j].k[0] + st[j].k[1]);
        sum += st[j].p;
        if (st[j].k[0] == 0 && st[j].k[1] == 1)
            one_wagon = st[j].p;
    }
    print_message("%d strata, rest %.3g, sum %.15f\n", n, rest, sum);
    assert_near(sum, 1.0, 1e-12);
    assert_near(one_wagon, 40.0 * 1e-4 * pow(1.0 - 1e-4, 40.0), 1e-15);
    free(st);
    for (int v = 0; v < 9; v++)
        t->vehicles[v].mass_kg = 30000.0 + 1000.0 * v; /* none the wagons' 22 t */
    bc__mc_classes_of(t, &cl);
    assert_int_equal(cl.n, BC__MC_MAX_CLASSES);
    assert_int_equal(cl.of[8], BC__MC_MAX_CLASSES - 1);
    assert_int_equal(cl.units[BC__MC_MAX_CLASSES - 1], 2 + 2 + 2 * 12); /* vehicles 7, 8, 9-20 */
    free(t);
}

/* The stratified derivation's statement where it can fail: KORAIL + 2,
 * friction and failures p = 1e-3 (the failures more probable than 1 - c),
 * the 99.9 % model derived for 40 km/h with eight derivation seeds (one
 * under the sanitizers, 10-20 times slower), each checked (stratified)
 * from 20 and 40 km/h on streams of another seed: every bound at most
 * 1e-3, and the 40 km/h distance within 5 % over the seeds. */
static void derived_with_failures_holds_over_derivation_seeds(void **state)
{
    (void)state;
    bc_train *t = ref_load_train(KORAIL2, NULL, 0);
    bc_mc_params p;
    params(&p, 1);
    bc_mc_params_friction_only(&p);
    p.n_threads = 2;
    p.brake_failure_p = 1e-3;
    bc_gamma_physics *g = malloc(sizeof *g);
    assert_non_null(g);
#ifdef BC_SANITIZED_BUILD
    const uint64_t n_seeds = 1;
#else
    const uint64_t n_seeds = 8;
#endif
    double dmin = INFINITY, dmax = 0.0, worst = 0.0;
    for (uint64_t seed = 1; seed <= n_seeds; seed++) {
        bc_mc_derive_params dp;
        derive_params(&dp, 40.0, 3);
        dp.seed = seed;
        assert_int_equal(bc_mc_derive_gamma(t, &p, &dp, g, NULL), 0);
        for (int q = 0; q < 2; q++) {
            double d;
            worst =
                fmax(worst, mc_check_derived(t, &p, g, 3, q ? 40.0 : 20.0, seed, 1000 + seed, &d));
            if (q == 1) {
                dmin = fmin(dmin, d);
                dmax = fmax(dmax, d);
            }
        }
    }
    print_message("99.9 %%, p 1e-3, %d derivation seeds: model from 40 km/h %.1f .. %.1f m, "
                  "largest check bound %.3g (limit 1e-3)\n",
                  (int)n_seeds, dmin, dmax, worst);
    assert_true(dmax - dmin < 0.05 * dmin);
    free(g);
    free(t);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(failures_have_the_stated_probability),
        cmocka_unit_test(switching_a_source_off_leaves_every_field),
        cmocka_unit_test(line_errors_have_the_stated_correlation),
        cmocka_unit_test(failure_strata_agree_with_plain_sampling),
        cmocka_unit_test(a_rare_failure_is_found_at_a_high_level),
        cmocka_unit_test(isolated_vehicle_gives_longer_stops_and_curves),
        cmocka_unit_test(brake_units_share_the_vehicle_force),
        cmocka_unit_test(a_curve_derived_with_failures_holds_them),
        cmocka_unit_test(no_finite_curve_names_the_failed_stratum),
        cmocka_unit_test(the_deployed_model_uses_the_train_failure_p),
        cmocka_unit_test(failure_strata_are_exact),
        cmocka_unit_test(derived_with_failures_holds_over_derivation_seeds),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
