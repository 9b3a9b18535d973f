/* Unit tests of lib/physics/friction.c: bound names, the cast-iron law, the
 * regression fit with its confidence and prediction intervals, the
 * published interval table (KORAIL, tests/data/reference/korail-freight.md)
 * and the law-level speed / pressure factors. Every tolerance is stated
 * with the source of the expected value. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include "bc_assert.h"

#include <errno.h>
#include <math.h>
#include <string.h>

#include "physics/friction.h"
#include "stats/student_t.h"

static double kmh(double v_kmh)
{
    return v_kmh / 3.6;
}

/* ---------------------------------------------------------------- names */

static void bound_names_round_trip(void **state)
{
    (void)state;
    static const char *const names[] = {"mean", "ci-low", "ci-high", "pi-low", "pi-high"};
    for (int b = 0; b < BC_FRICTION_BOUNDS; b++) {
        bc_friction_bound got = BC_FRICTION_BOUNDS;
        assert_int_equal(bc_friction_bound_from_name(names[b], &got), 0);
        assert_int_equal(got, b);
        assert_string_equal(bc_friction_bound_name((bc_friction_bound)b), names[b]);
    }
}

static void bound_from_unknown_name_is_einval_and_leaves_output(void **state)
{
    (void)state;
    static const char *const bad[] = {"", "Mean", "ci_low", "pi-high ", "median"};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        bc_friction_bound got = BC_FRICTION_PI_LOW;
        assert_int_equal(bc_friction_bound_from_name(bad[i], &got), -EINVAL);
        assert_int_equal(got, BC_FRICTION_PI_LOW);
    }
    bc_friction_bound got = BC_FRICTION_PI_LOW;
    assert_int_equal(bc_friction_bound_from_name(NULL, &got), -EINVAL);
    assert_null(bc_friction_bound_name(BC_FRICTION_BOUNDS));
}

/* ------------------------------------------------------------ cast iron */

static void cast_iron_default_is_ade19_identification(void **state)
{
    (void)state;
    /* docs/model.md section 4; exact decimal constants, tolerance 0. */
    const bc_cast_iron c = bc_cast_iron_default();
    assert_true(c.k1 == 0.6);
    assert_true(c.k2_s_per_m == 0.01);
    assert_true(c.k3_s_per_m == 0.05);
    assert_true(c.k4_per_bar == 0.048);
    assert_true(c.k5_per_bar == 0.156);
}

/* Hand calculation at v = 13.97 m/s (50.3 km/h), p = 3.2 bar:
 *   speed factor    (1 + 0.01 * 13.97)/(1 + 0.05 * 13.97) = 1.1397/1.6985 = 0.6710038269
 *   pressure factor (1 + 0.048 * 3.2)/(1 + 0.156 * 3.2)   = 1.1536/1.4992 = 0.7694770544
 *   mu = 0.6 * 0.6710038269 * 0.7694770544 = 0.3097932289
 * (mpmath, 30 digits: 0.671003826906093612, 0.769477054429028815,
 * 0.309793228942984095). Tolerance 1e-15 on the factors, 1e-15 on mu. */
static void cast_iron_matches_hand_calculation(void **state)
{
    (void)state;
    const bc_cast_iron c = bc_cast_iron_default();
    assert_near(bc_cast_iron_speed_factor(&c, 13.97), 0.671003826906093612, 1e-15);
    assert_near(bc_cast_iron_pressure_factor(&c, 3.2), 0.769477054429028815, 1e-15);

    const bc_friction_law law = {.kind = BC_FRICTION_CAST_IRON,
                                 .basis = BC_MU_INSTANTANEOUS,
                                 .scale = 1.0,
                                 .u.cast_iron = c};
    double mu = 0.0;
    assert_int_equal(bc_friction_law_mu(&law, 13.97, 3.2, BC_FRICTION_MEAN, 0.95, &mu), 0);
    assert_near(mu, 0.309793228942984095, 1e-15);
    /* Law-level split: speed factor includes k1 (and the scale), pressure
     * factor is the p part alone. */
    double sf = 0.0;
    assert_int_equal(bc_friction_law_speed_factor(&law, 13.97, BC_FRICTION_MEAN, 0.95, &sf), 0);
    assert_near(sf, 0.6 * 0.671003826906093612, 1e-15);
    assert_near(bc_friction_law_pressure_factor(&law, 3.2), 0.769477054429028815, 1e-15);
}

/* Limits of the law (closed forms): both factors are 1 at v = 0, p = 0, so
 * mu(0, 0) = k1 = 0.6; for v -> infinity the speed factor tends to
 * k2/k3 = 0.2: the deviation is (1 - k2/k3)/(1 + k3 v) = 0.8/(1 + 5e7) = 1.6e-8
 * at v = 1e9 m/s, tolerance 1e-7. Negative speeds and pressures are clamped
 * to 0 (tolerance 0). */
static void cast_iron_limits_and_clamping(void **state)
{
    (void)state;
    const bc_cast_iron c = bc_cast_iron_default();
    assert_true(bc_cast_iron_speed_factor(&c, 0.0) == 1.0);
    assert_true(bc_cast_iron_pressure_factor(&c, 0.0) == 1.0);
    assert_near(bc_cast_iron_speed_factor(&c, 1e9), 0.2, 1e-7);
    assert_true(bc_cast_iron_speed_factor(&c, -3.0) == 1.0);
    assert_true(bc_cast_iron_pressure_factor(&c, -0.5) == 1.0);
    /* The speed factor falls with speed, the pressure factor with pressure. */
    assert_true(bc_cast_iron_speed_factor(&c, 10.0) > bc_cast_iron_speed_factor(&c, 20.0));
    assert_true(bc_cast_iron_pressure_factor(&c, 1.0) > bc_cast_iron_pressure_factor(&c, 4.0));
}

/* s_mu multiplies every value (docs/model.md section 4: ~0.9 for hot shoes):
 * mu(scale 0.9) = 0.9 * mu(scale 1) = 0.278813906048685685 at the hand
 * calculation point (mpmath); tolerance 1e-15. The pressure factor does not
 * depend on the scale (tolerance 0). */
static void cast_iron_scale_multiplies_mu(void **state)
{
    (void)state;
    bc_friction_law law = {
        .kind = BC_FRICTION_CAST_IRON, .scale = 0.9, .u.cast_iron = bc_cast_iron_default()};
    double mu = 0.0;
    assert_int_equal(bc_friction_law_mu(&law, 13.97, 3.2, BC_FRICTION_MEAN, 0.95, &mu), 0);
    assert_near(mu, 0.278813906048685685, 1e-15);
    const double pf_hot = bc_friction_law_pressure_factor(&law, 3.2);
    law.scale = 1.0;
    assert_true(bc_friction_law_pressure_factor(&law, 3.2) == pf_hot);
}

static void cast_iron_and_constant_laws_have_only_a_mean(void **state)
{
    (void)state;
    const bc_friction_law ci = {
        .kind = BC_FRICTION_CAST_IRON, .scale = 1.0, .u.cast_iron = bc_cast_iron_default()};
    const bc_friction_law k = {.kind = BC_FRICTION_CONSTANT, .scale = 0.8, .u.constant_mu = 0.25};
    assert_false(bc_friction_law_has_intervals(&ci));
    assert_false(bc_friction_law_has_intervals(&k));
    for (int b = BC_FRICTION_CI_LOW; b < BC_FRICTION_BOUNDS; b++) {
        double out = 42.0;
        assert_int_equal(bc_friction_law_speed_factor(&ci, 10.0, (bc_friction_bound)b, 0.95, &out),
                         -EDOM);
        assert_int_equal(bc_friction_law_mu(&k, 10.0, 2.0, (bc_friction_bound)b, 0.95, &out),
                         -EDOM);
        assert_true(out == 42.0); /* untouched */
    }
    /* Constant law: scale * mu at every speed and pressure, pressure factor
     * 1 (0.8 * 0.25 = 0.2, tolerance 1e-16). */
    double mu = 0.0;
    assert_int_equal(bc_friction_law_mu(&k, 33.0, 4.0, BC_FRICTION_MEAN, 0.95, &mu), 0);
    assert_near(mu, 0.2, 1e-16);
    assert_true(bc_friction_law_pressure_factor(&k, 4.0) == 1.0);
}

/* ----------------------------------------------------------- regression */

/* Hand-computable data set: v = 10, 20, 30, 40 m/s, mu = 0.41, 0.37, 0.36, 0.32.
 *   vbar = 25, mubar = 0.365, Sxx = 225 + 25 + 25 + 225 = 500,
 *   Sxy = -15*0.045 - 5*0.005 + 5*(-0.005) + 15*(-0.045) = -1.4,
 *   b1 = -1.4/500 = -0.0028, b0 = 0.365 + 0.0028*25 = 0.435,
 *   fitted 0.407, 0.379, 0.351, 0.323; residuals 0.003, -0.009, 0.009, -0.003,
 *   SSE = 1.8e-4, s = sqrt(1.8e-4/2) = sqrt(9e-5) = 0.00948683298050514.
 * n - 2 = 2 dof, where t has the closed form (2p - 1)/sqrt(2p(1 - p)):
 *   t_{0.975,2} = 0.95/sqrt(0.04875) = 4.30265272974946385,
 *   t_{0.95,2}  = 0.90/sqrt(0.095)   = 2.91998558035372569. */
static const double fit_v[] = {10.0, 20.0, 30.0, 40.0};
static const double fit_mu[] = {0.41, 0.37, 0.36, 0.32};
#define T975_DOF2 4.30265272974946385
#define T95_DOF2 2.91998558035372569
#define FIT_S 0.00948683298050514

static bc_friction_fit hand_fit(void)
{
    bc_friction_fit fit;
    memset(&fit, 0, sizeof fit);
    assert_int_equal(bc_friction_fit_points(fit_v, fit_mu, 4, &fit), 0);
    return fit;
}

static double fit_at(const bc_friction_fit *fit, double v, bc_friction_bound b, double c)
{
    double mu = NAN;
    assert_int_equal(bc_friction_fit_eval(fit, v, b, c, &mu), 0);
    return mu;
}

/* Tolerances: 1e-15 on b0 and s, 1e-17 on b1, 1e-12 on Sxx (sums of
 * decimal inputs that are not exact in binary). */
static void fit_matches_hand_calculation(void **state)
{
    (void)state;
    const bc_friction_fit fit = hand_fit();
    assert_int_equal(fit.n, 4);
    assert_near(fit.v_mean_mps, 25.0, 1e-15);
    assert_near(fit.sxx_m2ps2, 500.0, 1e-12);
    assert_near(fit.b1_s_per_m, -0.0028, 1e-17);
    assert_near(fit.b0, 0.435, 1e-15);
    assert_near(fit.s, FIT_S, 1e-15);
}

/* At vbar the leverage is 1/n:
 *   CI half-width = t s sqrt(1/4) = 4.30265273 * 0.00948683 * 0.5     = 0.0204092739101238
 *   PI half-width = t s sqrt(5/4) = 4.30265273 * 0.00948683 * 1.11803 = 0.0456365238344498
 * at v = 40: (40 - 25)^2/500 = 0.45, mean 0.435 - 0.0028*40 = 0.323,
 *   CI half-width = t s sqrt(0.70) = 0.0341512473023709
 *   PI half-width = t s sqrt(1.70) = 0.0532208750253276
 * (mpmath, 30 digits). Tolerance 1e-14 (inputs rounded to double, t from
 * the quantile to ~1e-15). */
static void fit_intervals_match_hand_calculation(void **state)
{
    (void)state;
    const bc_friction_fit fit = hand_fit();
    const double m25 = 0.365, m40 = 0.323;
    assert_near(fit_at(&fit, 25, BC_FRICTION_MEAN, 0.95), m25, 1e-15);
    assert_near(fit_at(&fit, 25, BC_FRICTION_CI_LOW, 0.95), m25 - 0.0204092739101238, 1e-14);
    assert_near(fit_at(&fit, 25, BC_FRICTION_CI_HIGH, 0.95), m25 + 0.0204092739101238, 1e-14);
    assert_near(fit_at(&fit, 25, BC_FRICTION_PI_LOW, 0.95), m25 - 0.0456365238344498, 1e-14);
    assert_near(fit_at(&fit, 25, BC_FRICTION_PI_HIGH, 0.95), m25 + 0.0456365238344498, 1e-14);
    assert_near(fit_at(&fit, 40, BC_FRICTION_MEAN, 0.95), m40, 1e-15);
    assert_near(fit_at(&fit, 40, BC_FRICTION_CI_LOW, 0.95), m40 - 0.0341512473023709, 1e-14);
    assert_near(fit_at(&fit, 40, BC_FRICTION_CI_HIGH, 0.95), m40 + 0.0341512473023709, 1e-14);
    assert_near(fit_at(&fit, 40, BC_FRICTION_PI_LOW, 0.95), m40 - 0.0532208750253276, 1e-14);
    assert_near(fit_at(&fit, 40, BC_FRICTION_PI_HIGH, 0.95), m40 + 0.0532208750253276, 1e-14);
}

/* The CI half-width at vbar divided by s sqrt(1/n) is the t quantile used:
 * for confidence 0.95 it must be t_{0.975, n-2} (closed form for dof 2,
 * tolerance 1e-12), for 0.90 t_{0.95, n-2}. A 24-point fit (6 speeds x 4,
 * the KORAIL design) must use t_{0.975,22} = 2.074 (NIST table, tolerance
 * 0.0005), which excludes t_{0.975,24} = 2.064 and t_{0.975,23} = 2.069. */
static void fit_confidence_095_uses_t_0975_with_n_minus_2_dof(void **state)
{
    (void)state;
    const bc_friction_fit fit = hand_fit();
    const double unit = fit.s * sqrt(1.0 / 4.0);
    assert_near((fit_at(&fit, 25, BC_FRICTION_CI_HIGH, 0.95) - 0.365) / unit, T975_DOF2, 1e-12);
    assert_near((fit_at(&fit, 25, BC_FRICTION_CI_HIGH, 0.90) - 0.365) / unit, T95_DOF2, 1e-12);

    static const double speeds_kmh[] = {50, 80, 100, 120, 150, 165};
    double v[24], mu[24];
    for (int i = 0; i < 24; i++) {
        v[i] = kmh(speeds_kmh[i % 6]);
        /* a line plus a deterministic spread (not correlated with speed) */
        mu[i] = 0.45 - 0.004 * v[i] + 0.01 * ((i * 7) % 5 - 2) / 2.0;
    }
    bc_friction_fit big;
    assert_int_equal(bc_friction_fit_points(v, mu, 24, &big), 0);
    assert_int_equal(big.n, 24);
    assert_true(big.s > 0.0);
    const double vq = kmh(120);
    const double dv = vq - big.v_mean_mps;
    const double lev = 1.0 / 24.0 + dv * dv / big.sxx_m2ps2;
    double mean = 0.0, hi = 0.0;
    assert_int_equal(bc_friction_fit_eval(&big, vq, BC_FRICTION_MEAN, 0.95, &mean), 0);
    assert_int_equal(bc_friction_fit_eval(&big, vq, BC_FRICTION_CI_HIGH, 0.95, &hi), 0);
    assert_near((hi - mean) / (big.s * sqrt(lev)), 2.074, 0.0005);
}

/* PI is wider than CI everywhere (ordering pi-low < ci-low < mean < ci-high
 * < pi-high), both widen monotonically away from vbar and are symmetric
 * about it (tolerance 1e-15), and PI^2 - CI^2 half-widths = (t s)^2 exactly
 * (the identity the KORAIL check below relies on; tolerance 1e-16). */
static void fit_prediction_interval_is_wider_and_both_widen_away_from_vbar(void **state)
{
    (void)state;
    const bc_friction_fit fit = hand_fit();
    double prev_ci = 0.0, prev_pi = 0.0;
    for (double d = 0.0; d <= 40.0; d += 2.5) {
        const double v = 25.0 + d;
        const double m = fit_at(&fit, v, BC_FRICTION_MEAN, 0.95);
        const double cl = fit_at(&fit, v, BC_FRICTION_CI_LOW, 0.95);
        const double ch = fit_at(&fit, v, BC_FRICTION_CI_HIGH, 0.95);
        const double pl = fit_at(&fit, v, BC_FRICTION_PI_LOW, 0.95);
        const double ph = fit_at(&fit, v, BC_FRICTION_PI_HIGH, 0.95);
        assert_true(pl < cl && cl < m && m < ch && ch < ph);
        const double ci = ch - m, pi = ph - m;
        assert_near(m - cl, ci, 1e-15);
        assert_near(m - pl, pi, 1e-15);
        assert_near(pi * pi - ci * ci, T975_DOF2 * T975_DOF2 * FIT_S * FIT_S, 1e-16);
        if (d > 0.0) {
            assert_true(ci > prev_ci);
            assert_true(pi > prev_pi);
            /* mirror speed below vbar (stays >= 0 for d <= 25) */
            if (d <= 25.0) {
                assert_near(fit_at(&fit, 25.0 - d, BC_FRICTION_CI_HIGH, 0.95) -
                                fit_at(&fit, 25.0 - d, BC_FRICTION_MEAN, 0.95),
                            ci, 1e-15);
            }
        }
        prev_ci = ci;
        prev_pi = pi;
    }
}

static void fit_rejects_degenerate_data_and_leaves_output(void **state)
{
    (void)state;
    bc_friction_fit sentinel, out;
    memset(&sentinel, 0x5a, sizeof sentinel);
    out = sentinel;
    const double same_v[] = {20.0, 20.0, 20.0};
    const double some_mu[] = {0.3, 0.31, 0.29};
    const double nan_mu[] = {0.3, NAN, 0.29};
    const double inf_v[] = {10.0, INFINITY, 30.0};
    assert_int_equal(bc_friction_fit_points(fit_v, fit_mu, 2, &out), -EINVAL);
    assert_int_equal(bc_friction_fit_points(same_v, some_mu, 3, &out), -EINVAL);
    assert_int_equal(bc_friction_fit_points(fit_v, nan_mu, 3, &out), -EINVAL);
    assert_int_equal(bc_friction_fit_points(inf_v, some_mu, 3, &out), -EINVAL);
    assert_int_equal(bc_friction_fit_points(NULL, some_mu, 3, &out), -EINVAL);
    assert_int_equal(bc_friction_fit_points(fit_v, fit_mu, 4, NULL), -EINVAL);
    assert_memory_equal(&out, &sentinel, sizeof out);
    /* n = 3 is the minimum (1 dof). */
    assert_int_equal(bc_friction_fit_points(fit_v, fit_mu, 3, &out), 0);
    assert_int_equal(out.n, 3);
}

static void fit_eval_rejects_confidence_outside_open_unit_interval(void **state)
{
    (void)state;
    const bc_friction_fit fit = hand_fit();
    static const double bad[] = {0.0, 1.0, -0.5, 1.5, NAN};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        for (int b = 0; b < BC_FRICTION_BOUNDS; b++) {
            double out = 42.0;
            assert_int_equal(bc_friction_fit_eval(&fit, 20.0, (bc_friction_bound)b, bad[i], &out),
                             -EDOM);
            assert_true(out == 42.0);
        }
    }
    double out = 42.0;
    assert_int_equal(bc_friction_fit_eval(&fit, 20.0, BC_FRICTION_BOUNDS, 0.95, &out), -EINVAL);
    assert_true(out == 42.0);
}

/* Negative speeds are standstill (tolerance 0). */
static void fit_clamps_negative_speed_to_zero(void **state)
{
    (void)state;
    const bc_friction_fit fit = hand_fit();
    for (int b = 0; b < BC_FRICTION_BOUNDS; b++)
        assert_true(fit_at(&fit, -4.0, (bc_friction_bound)b, 0.95) ==
                    fit_at(&fit, 0.0, (bc_friction_bound)b, 0.95));
}

/* Regression law: the speed factor is the bound value times the scale, the
 * pressure factor is 1 (tolerance 1e-16). */
static void regression_law_scales_bound_value_and_ignores_pressure(void **state)
{
    (void)state;
    const bc_friction_law law = {.kind = BC_FRICTION_REGRESSION,
                                 .basis = BC_MU_MEAN_BY_INITIAL_SPEED,
                                 .scale = 1.1,
                                 .u.fit = hand_fit()};
    assert_true(bc_friction_law_has_intervals(&law));
    for (int b = 0; b < BC_FRICTION_BOUNDS; b++) {
        double sf = 0.0, mu = 0.0;
        const double ref = 1.1 * fit_at(&law.u.fit, 33.0, (bc_friction_bound)b, 0.9);
        assert_int_equal(bc_friction_law_speed_factor(&law, 33.0, (bc_friction_bound)b, 0.9, &sf),
                         0);
        assert_int_equal(bc_friction_law_mu(&law, 33.0, 3.5, (bc_friction_bound)b, 0.9, &mu), 0);
        assert_near(sf, ref, 1e-16);
        assert_near(mu, ref, 1e-16);
    }
    assert_true(bc_friction_law_pressure_factor(&law, 3.5) == 1.0);
}

/* ------------------------------------------------------- KORAIL table */

/* korail-freight.md, "Friction" table, 95 % CI and PI of a linear regression
 * of mu_m on the initial speed, 6 speeds x 4 repetitions = 24 points. */
enum { PI_MIN, CI_MIN, MEAN, CI_MAX, PI_MAX };
static const double korail_kmh[4] = {60, 80, 100, 120};
static const double korail_loco[4][5] = {
    {0.325, 0.357, 0.372, 0.387, 0.419},
    {0.299, 0.333, 0.345, 0.356, 0.391},
    {0.273, 0.308, 0.318, 0.327, 0.363},
    {0.245, 0.281, 0.291, 0.300, 0.336},
};
static const double korail_wagon[4][5] = {
    {0.303, 0.322, 0.331, 0.339, 0.358},
    {0.270, 0.291, 0.297, 0.303, 0.324},
    {0.236, 0.256, 0.264, 0.271, 0.291},
    {0.201, 0.218, 0.230, 0.242, 0.259},
};

static bc_friction_table korail_table(const double rows[4][5], int dof)
{
    bc_friction_table t;
    memset(&t, 0, sizeof t);
    t.n_rows = 4;
    t.confidence = 0.95;
    t.dof = dof;
    for (int i = 0; i < 4; i++) {
        t.v_mps[i] = kmh(korail_kmh[i]);
        t.mu[BC_FRICTION_MEAN][i] = rows[i][MEAN];
        t.mu[BC_FRICTION_CI_LOW][i] = rows[i][CI_MIN];
        t.mu[BC_FRICTION_CI_HIGH][i] = rows[i][CI_MAX];
        t.mu[BC_FRICTION_PI_LOW][i] = rows[i][PI_MIN];
        t.mu[BC_FRICTION_PI_HIGH][i] = rows[i][PI_MAX];
    }
    return t;
}

/* For one regression, PI_hw^2 - CI_hw^2 = t^2 s^2 (1 + lev - lev) at every
 * speed, so s = sqrt(PI_hw^2 - CI_hw^2)/t_{0.975,22} must not depend on the
 * row. Half-widths are (max - min)/2 of the published values; each value is
 * rounded to 3 decimals (+-0.0005), so each half-width is within +-0.0005,
 * and to first order |ds| <= (PI_hw + CI_hw) * 0.0005 / (t sqrt(PI_hw^2 - CI_hw^2)).
 * The tolerance between two rows is the sum of their two bounds (about
 * 6.3e-4 for the locomotive at 60/120 km/h, 7.1e-4 for the wagon); the
 * observed differences are 2e-5 and 1.2e-4. All four rows are checked
 * against the 60 km/h row the same way. Returns s at 60 km/h. */
static double check_korail_consistency(const double rows[4][5])
{
    double t975;
    assert_int_equal(bc_student_t_quantile(0.975, 22, &t975), 0);
    double s[4], ds[4];
    for (int i = 0; i < 4; i++) {
        const double ci = (rows[i][CI_MAX] - rows[i][CI_MIN]) / 2.0;
        const double pi = (rows[i][PI_MAX] - rows[i][PI_MIN]) / 2.0;
        const double root = sqrt(pi * pi - ci * ci);
        s[i] = root / t975;
        ds[i] = (pi + ci) * 0.0005 / (t975 * root);
    }
    /* the two speeds the check is specified at: 60 and 120 km/h */
    assert_near(s[3], s[0], ds[0] + ds[3]);
    for (int i = 1; i < 3; i++)
        assert_near(s[i], s[0], ds[0] + ds[i]);
    return s[0];
}

static void korail_locomotive_table_is_one_regression_on_24_points(void **state)
{
    (void)state;
    /* s ~ 0.0215: sqrt(0.047^2 - 0.015^2)/2.0739 = 0.02148 (hand). */
    assert_near(check_korail_consistency(korail_loco), 0.02148, 5e-5);
}

static void korail_wagon_table_is_one_regression_on_24_points(void **state)
{
    (void)state;
    /* s ~ 0.0126: sqrt(0.0275^2 - 0.0085^2)/2.0739 = 0.01261 (hand). */
    assert_near(check_korail_consistency(korail_wagon), 0.01261, 5e-5);
}

static double table_at(const bc_friction_table *t, double v_mps, bc_friction_bound b, double c)
{
    double mu = NAN;
    assert_int_equal(bc_friction_table_eval(t, v_mps, b, c, &mu), 0);
    return mu;
}

/* At its own confidence the table returns the published values at the rows
 * (tolerance 0) and the midpoint between two rows at 90 km/h (halfway between
 * 80 and 100; mean (0.345 + 0.318)/2 = 0.3315, pi-low (0.299 + 0.273)/2 =
 * 0.286, ci-high (0.356 + 0.327)/2 = 0.3415; tolerance 1e-15). */
static void table_interpolates_linearly_at_90_kmh(void **state)
{
    (void)state;
    const bc_friction_table t = korail_table(korail_loco, 0);
    assert_true(table_at(&t, kmh(80), BC_FRICTION_MEAN, 0.95) == 0.345);
    assert_true(table_at(&t, kmh(100), BC_FRICTION_PI_HIGH, 0.95) == 0.363);
    assert_near(table_at(&t, kmh(90), BC_FRICTION_MEAN, 0.95), 0.3315, 1e-15);
    assert_near(table_at(&t, kmh(90), BC_FRICTION_PI_LOW, 0.95), 0.286, 1e-15);
    assert_near(table_at(&t, kmh(90), BC_FRICTION_CI_HIGH, 0.95), 0.3415, 1e-15);
    /* 1e-13 away from the table's level is the same level (1e-12 rule). */
    assert_near(table_at(&t, kmh(90), BC_FRICTION_PI_LOW, 0.95 + 1e-13), 0.286, 1e-15);
}

/* Outside the tested speeds the end rows are held, not extrapolated
 * (tolerance 0): below 60 km/h (40 km/h, standstill, a negative speed
 * clamped to 0) the 60 km/h row, above 120 km/h the 120 km/h row. */
static void table_holds_end_rows_outside_speed_range(void **state)
{
    (void)state;
    const bc_friction_table t = korail_table(korail_loco, 22);
    static const double below[] = {40.0 / 3.6, 0.0, -2.0};
    for (size_t i = 0; i < sizeof below / sizeof below[0]; i++) {
        assert_true(table_at(&t, below[i], BC_FRICTION_MEAN, 0.95) == 0.372);
        assert_true(table_at(&t, below[i], BC_FRICTION_PI_LOW, 0.95) == 0.325);
        assert_true(table_at(&t, below[i], BC_FRICTION_CI_HIGH, 0.95) == 0.387);
    }
    assert_true(table_at(&t, kmh(150), BC_FRICTION_MEAN, 0.95) == 0.291);
    assert_true(table_at(&t, kmh(150), BC_FRICTION_PI_HIGH, 0.95) == 0.336);
}

/* Without dof the intervals cannot be moved to another level: -EDOM, output
 * untouched. The mean does not depend on the level and is still served. */
static void table_without_dof_refuses_other_confidence(void **state)
{
    (void)state;
    const bc_friction_table t = korail_table(korail_loco, 0);
    for (int b = BC_FRICTION_CI_LOW; b < BC_FRICTION_BOUNDS; b++) {
        double out = 42.0;
        assert_int_equal(bc_friction_table_eval(&t, kmh(90), (bc_friction_bound)b, 0.9, &out),
                         -EDOM);
        assert_true(out == 42.0);
    }
    assert_near(table_at(&t, kmh(90), BC_FRICTION_MEAN, 0.9), 0.3315, 1e-15);
    double out = 42.0;
    assert_int_equal(bc_friction_table_eval(&t, kmh(90), BC_FRICTION_MEAN, 1.0, &out), -EDOM);
    assert_true(out == 42.0);
}

/* With dof = 22 the half-widths around the mean scale by
 * t_{0.95,22}/t_{0.975,22}: NIST table 1.717/2.074 = 0.82787; the table
 * values carry +-0.0005 each, so the ratio is within
 * 0.0005/2.074 + 1.717*0.0005/2.074^2 = 4.4e-4 of it; mpmath gives
 * 1.71714437438024280/2.07387306790402617 = 0.827989138272424, tolerance
 * 1e-13. The mean is not moved (tolerance 0), and asking the table's own
 * level gives the published values (tolerance 0). */
static void table_rescales_half_widths_by_t_ratio_with_dof_22(void **state)
{
    (void)state;
    const bc_friction_table t = korail_table(korail_loco, 22);
    const double v = kmh(120);
    const double mean = 0.291;
    assert_true(table_at(&t, v, BC_FRICTION_MEAN, 0.90) == mean);
    assert_true(table_at(&t, v, BC_FRICTION_PI_LOW, 0.95) == 0.245);
    const double pl = table_at(&t, v, BC_FRICTION_PI_LOW, 0.90);
    const double ch = table_at(&t, v, BC_FRICTION_CI_HIGH, 0.90);
    const double ratio_pi = (mean - pl) / (mean - 0.245);
    const double ratio_ci = (ch - mean) / (0.300 - mean);
    assert_near(ratio_pi, 1.717 / 2.074, 4.4e-4);
    assert_near(ratio_pi, 0.827989138272424, 1e-13);
    assert_near(ratio_ci, 0.827989138272424, 1e-13);
    /* and wider at 99 %: ratio t_{0.995,22}/t_{0.975,22} = 2.819/2.074
     * (NIST table; tolerance 0.0005/2.074 + 2.819*0.0005/2.074^2 = 5.7e-4) */
    const double ph99 = table_at(&t, v, BC_FRICTION_PI_HIGH, 0.99);
    assert_near((ph99 - mean) / (0.336 - mean), 2.819 / 2.074, 5.7e-4);
}

static void table_rejects_malformed_tables(void **state)
{
    (void)state;
    bc_friction_table t = korail_table(korail_loco, 22);
    double out = 42.0;
    t.n_rows = 0;
    assert_int_equal(bc_friction_table_eval(&t, 20.0, BC_FRICTION_MEAN, 0.95, &out), -EINVAL);
    t.n_rows = BC_FRICTION_TABLE_MAX_ROWS + 1;
    assert_int_equal(bc_friction_table_eval(&t, 20.0, BC_FRICTION_MEAN, 0.95, &out), -EINVAL);
    t = korail_table(korail_loco, 22);
    t.v_mps[2] = t.v_mps[1]; /* not strictly increasing */
    assert_int_equal(bc_friction_table_eval(&t, 20.0, BC_FRICTION_MEAN, 0.95, &out), -EINVAL);
    t = korail_table(korail_loco, 22);
    assert_int_equal(bc_friction_table_eval(&t, NAN, BC_FRICTION_MEAN, 0.95, &out), -EINVAL);
    assert_int_equal(bc_friction_table_eval(&t, 20.0, BC_FRICTION_BOUNDS, 0.95, &out), -EINVAL);
    assert_true(out == 42.0);
    /* A single row is a constant law in speed. */
    t.n_rows = 1;
    assert_true(table_at(&t, 40.0, BC_FRICTION_CI_LOW, 0.95) == 0.357);
}

/* Table law: speed factor = scale * table value, pressure factor 1
 * (0.9 * 0.3315 = 0.29835 at 90 km/h; tolerance 1e-15). */
static void table_law_scales_table_value_and_ignores_pressure(void **state)
{
    (void)state;
    const bc_friction_law law = {.kind = BC_FRICTION_TABLE,
                                 .basis = BC_MU_MEAN_BY_INITIAL_SPEED,
                                 .scale = 0.9,
                                 .u.table = korail_table(korail_wagon, 22)};
    assert_true(bc_friction_law_has_intervals(&law));
    double sf = 0.0, mu = 0.0;
    assert_int_equal(bc_friction_law_speed_factor(&law, kmh(90), BC_FRICTION_MEAN, 0.95, &sf), 0);
    assert_near(sf, 0.9 * (0.297 + 0.264) / 2.0, 1e-15);
    assert_int_equal(bc_friction_law_mu(&law, kmh(90), 1.0, BC_FRICTION_PI_LOW, 0.95, &mu), 0);
    assert_near(mu, 0.9 * (0.270 + 0.236) / 2.0, 1e-15);
    assert_true(bc_friction_law_pressure_factor(&law, 1.0) == 1.0);
    double out = 42.0;
    bc_friction_law no_dof = law;
    no_dof.u.table.dof = 0;
    assert_int_equal(bc_friction_law_mu(&no_dof, kmh(90), 1.0, BC_FRICTION_PI_LOW, 0.9, &out),
                     -EDOM);
    assert_true(out == 42.0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(bound_names_round_trip),
        cmocka_unit_test(bound_from_unknown_name_is_einval_and_leaves_output),
        cmocka_unit_test(cast_iron_default_is_ade19_identification),
        cmocka_unit_test(cast_iron_matches_hand_calculation),
        cmocka_unit_test(cast_iron_limits_and_clamping),
        cmocka_unit_test(cast_iron_scale_multiplies_mu),
        cmocka_unit_test(cast_iron_and_constant_laws_have_only_a_mean),
        cmocka_unit_test(fit_matches_hand_calculation),
        cmocka_unit_test(fit_intervals_match_hand_calculation),
        cmocka_unit_test(fit_confidence_095_uses_t_0975_with_n_minus_2_dof),
        cmocka_unit_test(fit_prediction_interval_is_wider_and_both_widen_away_from_vbar),
        cmocka_unit_test(fit_rejects_degenerate_data_and_leaves_output),
        cmocka_unit_test(fit_eval_rejects_confidence_outside_open_unit_interval),
        cmocka_unit_test(fit_clamps_negative_speed_to_zero),
        cmocka_unit_test(regression_law_scales_bound_value_and_ignores_pressure),
        cmocka_unit_test(korail_locomotive_table_is_one_regression_on_24_points),
        cmocka_unit_test(korail_wagon_table_is_one_regression_on_24_points),
        cmocka_unit_test(table_interpolates_linearly_at_90_kmh),
        cmocka_unit_test(table_holds_end_rows_outside_speed_range),
        cmocka_unit_test(table_without_dof_refuses_other_confidence),
        cmocka_unit_test(table_rescales_half_widths_by_t_ratio_with_dof_22),
        cmocka_unit_test(table_rejects_malformed_tables),
        cmocka_unit_test(table_law_scales_table_value_and_ignores_pressure),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
