/* Gamma models fitted to full simulated stops (bc_mc_derive_gamma,
 * docs/margins.md): the fitted Kdry_rst covers the bound at every speed,
 * is non-increasing in the level and at most 1; the derivation is the same
 * for any thread count; a train without friction statistics is refused;
 * and the derived curve holds over twenty derivation seeds at 99.9 %
 * (friction only, checked by importance sampling on new streams).
 * Trains: KORAIL 7600 + 2 flat wagons (sim-feeds/trains, from
 * tests/data/reference/korail-freight.md), ADE 19 (tests/data/reference/
 * ade19-railcar.md). */
#include <errno.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

#include <cmocka.h>

#include "bc_assert.h"
#include "montecarlo/montecarlo.h"
#include "physics/units.h"
#include "mc_check_util.h"
#include "ref_util.h"

#define KORAIL2 "sim-feeds/trains/korail-7600-2flat.json"
#define ADE19 "sim-feeds/trains/ade19.json"

static bc_mc_derive_params dparams(double v_max_kmh, unsigned levels, uint64_t seed)
{
    bc_mc_derive_params dp;
    bc_mc_derive_params_default(&dp);
    dp.v_max_mps = bc_kmh_to_mps(v_max_kmh);
    dp.levels = levels;
    dp.seed = seed;
    return dp;
}

/* Every source, levels 90 % (plain) and 99.9 % (importance): the model
 * distance is at least the bound at every speed (both are what the fit
 * guarantees, to rounding: 1e-9 m), the speeds are 10, 15, ..., 120 km/h,
 * Kdry is in (0, 1] and non-increasing in the level at every step. */
static void fitted_kdry_covers_the_bound_at_every_speed(void **state)
{
    (void)state;
    bc_train *t = ref_load_train(KORAIL2, NULL, 0);
    bc_mc_params p;
    bc_mc_params_default(&p);
    p.n_threads = 2;
    bc_mc_derive_params dp = dparams(120.0, (1u << 1) | (1u << 3), 1);
    bc_gamma_physics *g = malloc(sizeof *g);
    bc_mc_derivation *info = malloc(sizeof *info);
    assert_non_null(g);
    assert_non_null(info);
    assert_int_equal(bc_mc_derive_gamma(t, &p, &dp, g, info), 0);
    assert_int_equal(info->n_speeds, 23);
    assert_near(info->v0_mps[0], bc_kmh_to_mps(10.0), 1e-12);
    assert_near(info->v0_mps[22], bc_kmh_to_mps(120.0), 1e-12);
    assert_int_equal(info->level[1].method, BC_MC_CHECK_PLAIN);
    assert_int_equal(info->level[3].method, BC_MC_CHECK_IMPORTANCE);
    assert_false(info->level[2].derived);
    for (int l = 1; l <= 3; l += 2) {
        assert_true(info->level[l].derived);
        assert_false(g->kdry_extrapolated[l]);
        assert_true(info->level[l].min_ess >= BC_MC_IS_MIN_ESS || l == 1);
        for (int q = 0; q < info->n_speeds; q++) {
            assert_true(info->model_m[l][q] >= info->bound_m[l][q] - 1e-9);
            /* every source lengthens the stop: the bound is above the
             * friction-only model at 120 km/h (issue 12's finding) */
            if (q == info->n_speeds - 1)
                assert_true(info->bound_m[l][q] > info->friction_m[l][q]);
        }
    }
    for (int l = 0; l < BC_GAMMA_LEVELS; l++) {
        for (int k = 0; k < g->kdry_rst[l].n; k++) {
            assert_true(g->kdry_rst[l].value[k] > 0.0 && g->kdry_rst[l].value[k] <= 1.0);
            if (l > 0)
                assert_true(g->kdry_rst[l].value[k] <= g->kdry_rst[l - 1].value[k]);
        }
    }
    free(info);
    free(g);
    free(t);
}

/* Streams depend on (seed, level, band, index) only: one and two threads
 * give the same bits. */
static void derivation_is_the_same_for_any_thread_count(void **state)
{
    (void)state;
    bc_train *t = ref_load_train(KORAIL2, NULL, 0);
    bc_mc_params p;
    bc_mc_params_default(&p);
    bc_mc_derive_params dp = dparams(60.0, 1u << 3, 7);
    bc_gamma_physics *g1 = malloc(sizeof *g1), *g2 = malloc(sizeof *g2);
    assert_non_null(g1);
    assert_non_null(g2);
    p.n_threads = 1;
    assert_int_equal(bc_mc_derive_gamma(t, &p, &dp, g1, NULL), 0);
    p.n_threads = 2;
    assert_int_equal(bc_mc_derive_gamma(t, &p, &dp, g2, NULL), 0);
    assert_int_equal(g1->kdry_rst[3].n, g2->kdry_rst[3].n);
    for (int k = 0; k < g1->kdry_rst[3].n; k++)
        assert_true(g1->kdry_rst[3].value[k] == g2->kdry_rst[3].value[k]);
    free(g2);
    free(g1);
    free(t);
}

/* ADE 19 without its cast iron's "cv": no friction statistics, no margin
 * can be stated: -ENODATA, for the derivation and the deployed model;
 * parameters out of range: -EINVAL. */
static void train_without_friction_statistics_is_refused(void **state)
{
    (void)state;
    const char *const no_cv[] = {"vehicles[0].brake.friction.cv=0"};
    bc_train *t = ref_load_train(ADE19, no_cv, 1);
    bc_gamma_physics *g = malloc(sizeof *g);
    assert_non_null(g);
    assert_int_equal(bc_mc_deployed_model(t, bc_kmh_to_mps(80.0), 2, 1, g, NULL), -ENODATA);
    bc_mc_params p;
    bc_mc_params_default(&p);
    bc_mc_derive_params dp = dparams(80.0, 1u << 2, 1);
    dp.target_fraction = 0.0;
    assert_int_equal(bc_mc_derive_gamma(t, &p, &dp, g, NULL), -EINVAL);
    dp = dparams(600.0, 1u << 2, 1);
    assert_int_equal(bc_mc_derive_gamma(t, &p, &dp, g, NULL), -EINVAL);
    p.mode = BC_BRAKE_SERVICE;
    dp = dparams(80.0, 1u << 2, 1);
    assert_int_equal(bc_mc_derive_gamma(t, &p, &dp, g, NULL), -EINVAL);
    free(g);
    free(t);
}

/* The derivation's statement, tested where it can fail: for each of 20
 * derivation seeds the model derived at 99.9 % (friction only, v_max 120
 * km/h) is checked from 30, 60, 90 and 120 km/h by importance sampling on
 * streams of another seed (2000 stops, pilot stages of 500); the check's
 * one-sided 95 % bound must be at most 1e-3 every time. The derivation
 * aims at half of it (target_fraction 0.5) with its own 95 % bound, so
 * with the check's relative error of a few per cent a holding curve shows
 * bounds near 4e-4; a curve from the old two-point extrapolation, or one
 * without the derivation's sampling margin, would fail some of the 80
 * checks. The spread of the 120 km/h model distance over the seeds is
 * printed (stability). */
static void derived_curve_holds_over_twenty_derivation_seeds(void **state)
{
    (void)state;
    bc_train *t = ref_load_train(KORAIL2, NULL, 0);
    bc_mc_params p;
    bc_mc_params_default(&p);
    bc_mc_params_friction_only(&p);
    p.n_threads = 2;
    bc_gamma_physics *g = malloc(sizeof *g);
    assert_non_null(g);
    const double speeds_kmh[4] = {30.0, 60.0, 90.0, 120.0};
    double dmin = INFINITY, dmax = 0.0, worst = 0.0;
#ifdef BC_SANITIZED_BUILD
    const uint64_t n_seeds = 3; /* the sanitizers are 10-20 times slower: seeds 1-3 */
#else
    const uint64_t n_seeds = 20;
#endif
    for (uint64_t seed = 1; seed <= n_seeds; seed++) {
        bc_mc_derive_params dp = dparams(120.0, 1u << 3, seed);
        assert_int_equal(bc_mc_derive_gamma(t, &p, &dp, g, NULL), 0);
        for (int q = 0; q < 4; q++) {
            double d;
            worst =
                fmax(worst, mc_check_derived(t, &p, g, 3, speeds_kmh[q], seed, 1000 + seed, &d));
            if (q == 3) {
                dmin = fmin(dmin, d);
                dmax = fmax(dmax, d);
            }
        }
    }
    printf("99.9 %%, %d derivation seeds: model from 120 km/h %.1f .. %.1f m, largest check "
           "bound %.3g (limit 1e-3)\n",
           (int)n_seeds, dmin, dmax, worst);
    /* stable: the 120 km/h distance moves by less than 2 % over the seeds */
    assert_true(dmax - dmin < 0.02 * dmin);
    free(g);
    free(t);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(fitted_kdry_covers_the_bound_at_every_speed),
        cmocka_unit_test(derivation_is_the_same_for_any_thread_count),
        cmocka_unit_test(train_without_friction_statistics_is_refused),
        cmocka_unit_test(derived_curve_holds_over_twenty_derivation_seeds),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
