/* The braking-curve check of lib/montecarlo/montecarlo.h (docs/montecarlo.md
 * "Checking a braking curve"): the Clopper-Pearson bound against the
 * binomial distribution it inverts, importance sampling against plain
 * sampling at 0.99 where both work, importance sampling at 0.999999999,
 * thread-count independence, argument checks. Trains:
 * sim-feeds/trains/korail-7600-20flat.json, whole (friction only: one
 * shared stop plan, fast) and cut to the locomotive and two wagons
 * (every source: a plan per stop, kept cheap by the three vehicles). */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include "bc_assert.h"

#include <errno.h>
#include <math.h>
#include <string.h>

#include "montecarlo/montecarlo.h"
#include "ref_util.h"

#define KORAIL "sim-feeds/trains/korail-7600-20flat.json"
static const char *const three_vehicles[] = {"vehicles[1].count=2"};

static bc_mc_params params(long n, uint64_t seed, int threads, int all_sources)
{
    bc_mc_params p;
    bc_mc_params_default(&p);
    p.v0_mps = bc_kmh_to_mps(120.0);
    p.n_runs = n;
    p.seed = seed;
    p.n_threads = threads;
    if (!all_sources)
        bc_mc_params_friction_only(&p);
    return p;
}

static void print_check(const char *what, const bc_mc_check *c)
{
    print_message("%s: c %.9g curve %.1f m, p %.4g se %.3g upper %.4g (%s, %ld runs, %ld "
                  "longer, ess %.1f, stages %d, z0 %.2f, chi2 x %.3f) holds %d\n",
                  what, c->confidence, c->curve_m, c->exceed_p, c->exceed_se, c->exceed_upper,
                  bc_mc_check_method_name(c->method), c->n_runs, c->n_exceed, c->ess, c->ce_stages,
                  c->shift_z0, c->chi2_scale, c->holds);
}

/* P(Binomial(n, u) <= k) by direct summation of the probabilities (log
 * gamma), independent of the incomplete beta the bound is computed with. */
static double binomial_cdf(long k, long n, double u)
{
    double s = 0.0;
    for (long j = 0; j <= k; j++)
        s += exp(lgamma((double)n + 1.0) - lgamma((double)j + 1.0) - lgamma((double)(n - j) + 1.0) +
                 (double)j * log(u) + (double)(n - j) * log1p(-u));
    return s;
}

/* The bound u solves P(Bin(n, u) <= k) = 1 - conf: checked by summation
 * to 1e-9 (absolute, on probabilities of order 0.05); k = 0 is the closed
 * form 1 - (1 - conf)^(1/n) ("rule of three": about 3 / n at 95 %). */
static void clopper_pearson_inverts_the_binomial(void **state)
{
    (void)state;
    const long cases[][2] = {{0, 100}, {1, 100}, {5, 100}, {40, 4000}, {3, 10000}, {99, 100}};
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        const long k = cases[i][0], n = cases[i][1];
        const double u = bc_mc_clopper_pearson_upper(k, n, 0.95);
        assert_true(u > (double)k / (double)n && u < 1.0);
        assert_near(binomial_cdf(k, n, u), 0.05, 1e-9);
    }
    assert_near(bc_mc_clopper_pearson_upper(0, 1000, 0.95), 1.0 - pow(0.05, 1e-3), 1e-15);
    assert_near(bc_mc_clopper_pearson_upper(0, 1000, 0.95), 3.0 / 1000.0, 0.0001);
    assert_true(bc_mc_clopper_pearson_upper(10, 10, 0.95) == 1.0);
    assert_true(isnan(bc_mc_clopper_pearson_upper(11, 10, 0.95)));
    assert_true(isnan(bc_mc_clopper_pearson_upper(1, 10, 1.0)));
}

/* The self-check of the importance sampler: at c = 0.99, where plain
 * sampling sees about 40 stops beyond the curve, both estimate the same
 * probability: |p_IS - p_plain| <= 4 sqrt(se_IS^2 + se_plain^2) (4
 * combined standard errors: a false alarm has probability 6e-5). Both
 * configurations: the whole KORAIL train with friction only (6000 plain
 * stops) and the three-vehicle train with every source (3000; its curve,
 * derived from friction alone, is exceeded about 1.2 % of the time); 1000
 * importance-sampled stops after cross-entropy stages of 500. */
static void importance_agrees_with_plain_at_0_99(void **state)
{
    (void)state;
    for (int cfg = 0; cfg < 2; cfg++) {
        bc_train *t =
            cfg == 0 ? ref_load_train(KORAIL, NULL, 0) : ref_load_train(KORAIL, three_vehicles, 1);
        bc_mc_check_params cp;
        bc_mc_check_params_default(&cp);
        cp.level = 2;
        cp.method = BC_MC_CHECK_PLAIN;
        bc_mc_params p = params(cfg == 0 ? 6000 : 3000, 5, 2, cfg == 1);
        bc_mc_check plain, is;
        assert_int_equal(bc_mc_check_curve(t, &p, &cp, &plain), 0);
        cp.method = BC_MC_CHECK_IMPORTANCE;
        cp.pilot_runs = 500;
        cp.curve_m = plain.curve_m; /* the same curve, not derived again */
        p.n_runs = 1000;
        assert_int_equal(bc_mc_check_curve(t, &p, &cp, &is), 0);
        print_check(cfg == 0 ? "plain, friction" : "plain, all sources, 3 vehicles", &plain);
        print_check(cfg == 0 ? "IS, friction" : "IS, all sources, 3 vehicles", &is);
        assert_int_equal(plain.method, BC_MC_CHECK_PLAIN);
        assert_int_equal(is.method, BC_MC_CHECK_IMPORTANCE);
        assert_true(plain.n_exceed >= 10); /* the plain estimate is informative */
        assert_true(is.ce_converged && !is.degenerate);
        assert_near(is.exceed_p, plain.exceed_p,
                    4.0 * sqrt(is.exceed_se * is.exceed_se + plain.exceed_se * plain.exceed_se));
        /* the bounds are above their estimates */
        assert_true(plain.exceed_upper > plain.exceed_p && is.exceed_upper > is.exceed_p);
        free(t);
    }
}

/* c = 0.999999999 (M_NVEBCL's default), the whole KORAIL train, friction
 * only: 2000 importance-sampled stops (stages of 500) give a finite, positive estimate
 * whose standard error is below 10 % of it (measured about 2-3 %), with
 * enough exceeding stops not to be flagged degenerate. Plain sampling of
 * the same 2000 stops cannot show the level: its bound is about 3 / 2000. */
static void importance_reaches_1e_minus_9(void **state)
{
    (void)state;
    bc_train *t = ref_load_train(KORAIL, NULL, 0);
    bc_mc_check_params cp;
    bc_mc_check_params_default(&cp);
    cp.level = 9;
    cp.pilot_runs = 500;
    bc_mc_params p = params(2000, 11, 2, 0);
    bc_mc_check c;
    assert_int_equal(bc_mc_check_curve(t, &p, &cp, &c), 0);
    print_check("auto at 1e-9", &c);
    assert_int_equal(c.method, BC_MC_CHECK_IMPORTANCE); /* (1 - c) n = 2e-6 < 50 */
    assert_near(c.confidence, 0.999999999, 1e-15);
    assert_true(isfinite(c.exceed_p) && c.exceed_p > 0.0);
    assert_true(c.exceed_se < 0.1 * c.exceed_p);
    assert_true(!c.degenerate && c.ess >= BC_MC_IS_MIN_ESS);
    assert_true(c.holds == (c.exceed_upper <= 1e-9));
    cp.method = BC_MC_CHECK_PLAIN;
    cp.curve_m = c.curve_m;
    bc_mc_check pl;
    assert_int_equal(bc_mc_check_curve(t, &p, &cp, &pl), 0);
    assert_false(pl.holds);
    assert_near(pl.exceed_upper, 3.0 / 2000.0, 0.0001);
    free(t);
}

/* The check, both methods, is bit-identical for 1 and 3 threads (every
 * stop's generator depends on (seed, stage, index) only). Three-vehicle
 * train, every source. */
static void check_does_not_depend_on_thread_count(void **state)
{
    (void)state;
    bc_train *t = ref_load_train(KORAIL, three_vehicles, 1);
    bc_mc_check_params cp;
    bc_mc_check_params_default(&cp);
    cp.level = 2;
    cp.pilot_runs = 100;
    bc_mc_params p0 = params(100, 9, 1, 1);
    bc_mc_check c0;
    assert_int_equal(bc_mc_check_curve(t, &p0, &cp, &c0), 0); /* derives the curve once */
    cp.curve_m = c0.curve_m;
    for (int m = BC_MC_CHECK_PLAIN; m <= BC_MC_CHECK_IMPORTANCE; m++) {
        cp.method = (bc_mc_check_method)m;
        bc_mc_check c[2];
        for (int k = 0; k < 2; k++) {
            bc_mc_params p = params(100, 9, 1 + 2 * k, 1);
            assert_int_equal(bc_mc_check_curve(t, &p, &cp, &c[k]), 0);
        }
        assert_memory_equal(&c[0], &c[1], sizeof c[0]);
    }
    free(t);
}

static void bad_check_arguments_are_rejected(void **state)
{
    (void)state;
    bc_train *t = ref_load_train(KORAIL, three_vehicles, 1);
    bc_mc_params p = params(100, 1, 1, 0);
    bc_mc_check_params ok, cp;
    bc_mc_check_params_default(&ok);
    bc_mc_check c;
    memset(&c, 0x5a, sizeof c);
    const bc_mc_check before = c;
    cp = ok, cp.level = 10;
    assert_int_equal(bc_mc_check_curve(t, &p, &cp, &c), -EINVAL);
    cp = ok, cp.level = -1;
    assert_int_equal(bc_mc_check_curve(t, &p, &cp, &c), -EINVAL);
    cp = ok, cp.pilot_runs = 10;
    assert_int_equal(bc_mc_check_curve(t, &p, &cp, &c), -EINVAL);
    cp = ok, cp.curve_v_max_mps = bc_kmh_to_mps(100.0); /* below v0 */
    assert_int_equal(bc_mc_check_curve(t, &p, &cp, &c), -EINVAL);
    cp = ok, cp.bound_confidence = 1.0;
    assert_int_equal(bc_mc_check_curve(t, &p, &cp, &c), -EINVAL);
    cp = ok, cp.method = (bc_mc_check_method)7;
    assert_int_equal(bc_mc_check_curve(t, &p, &cp, &c), -EINVAL);
    bc_mc_params q = p;
    q.mode = BC_BRAKE_SERVICE;
    assert_int_equal(bc_mc_check_curve(t, &q, &ok, &c), -EINVAL);
    assert_int_equal(bc_mc_check_curve(NULL, &p, &ok, &c), -EINVAL);
    assert_int_equal(bc_mc_check_curve(t, &p, NULL, &c), -EINVAL);
    assert_memory_equal(&c, &before, sizeof c);
    assert_string_equal(bc_mc_check_method_name(BC_MC_CHECK_IMPORTANCE), "importance");
    free(t);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(clopper_pearson_inverts_the_binomial),
        cmocka_unit_test(importance_agrees_with_plain_at_0_99),
        cmocka_unit_test(importance_reaches_1e_minus_9),
        cmocka_unit_test(check_does_not_depend_on_thread_count),
        cmocka_unit_test(bad_check_arguments_are_rejected),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
