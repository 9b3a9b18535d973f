/* Empirical stopping-distance formulas (lib/physics/formula.c, docs/model.md
 * section 6, readings in docs/formulas.md). */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include "bc_assert.h"

#include <errno.h>
#include <math.h>

#include "physics/formula.h"

/* Hand values below are written to 4 decimals: tolerance 1e-3 m. */
#define HAND_TOL_M 1e-3

static double eval_ok(bc_formula_id id, const bc_formula_input *in, int *in_range)
{
    double d = NAN;
    int rc = bc_formula_eval(id, in, &d, in_range);
    if (rc != 0)
        fail_msg("%s: bc_formula_eval returned %d", bc_formula_name(id), rc);
    return d;
}

/* Maison, level track (f = 0.10 by the gradient rule), v = 60, lambda = 100:
 *   4.24*3600 / (1000*0.10*1.00 + 0.0006*3600 + 3 + 0)
 *   = 15264 / (100 + 2.16 + 3) = 15264 / 105.16 = 145.1502 m */
static void maison_matches_hand_value_on_level_track(void **state)
{
    (void)state;
    assert_near(bc_formula_maison_m(60.0, 100.0, 0.0), 145.1502, HAND_TOL_M);
    bc_formula_input in = bc_formula_input_init();
    in.v_kmh = 60.0;
    in.lambda_pct = 100.0;
    assert_near(eval_ok(BC_FORMULA_MAISON, &in, NULL), 145.1502, HAND_TOL_M);
}

/* Maison's friction rule beyond 15 per mille: i = -20 (downhill),
 *   f = 0.10 + 0.00133*(20 - 15) = 0.10665,
 *   4.24*2500 / (1000*0.10665*0.80 + 0.0006*2500 + 3 - 20)
 *   = 10600 / (85.32 + 1.5 + 3 - 20) = 10600 / 69.82 = 151.8190 m.
 * At |i| = 14.9 the rule still gives 0.10:
 *   10600 / (80 + 1.5 + 3 + 14.9) = 10600 / 99.4 = 106.6398 m. */
static void maison_friction_grows_beyond_15_permille(void **state)
{
    (void)state;
    assert_near(bc_formula_maison_m(50.0, 80.0, -20.0), 151.8190, HAND_TOL_M);
    assert_near(bc_formula_maison_m(50.0, 80.0, 14.9), 106.6398, HAND_TOL_M);
}

/* An explicit f replaces the rule: v = 60, lambda = 100, f = 0.12:
 *   15264 / (120 + 2.16 + 3) = 15264 / 125.16 = 121.9559 m */
static void maison_explicit_f_overrides_the_rule(void **state)
{
    (void)state;
    bc_formula_input in = bc_formula_input_init();
    in.v_kmh = 60.0;
    in.lambda_pct = 100.0;
    in.f = 0.12;
    assert_near(eval_ok(BC_FORMULA_MAISON, &in, NULL), 121.9559, HAND_TOL_M);
}

/* Pedeluck, v = 100, lambda = 150, f = 0.1:
 *   level: 0.1*10000 / (1.09375*1.5 + 0.127)          = 1000 / 1.767625 = 565.7309 m
 *   i=+10: 0.1*10000 / (1.640625 + 0.127 + 0.235*0.1*10) = 1000 / 2.002625 = 499.3446 m */
static void pedeluck_matches_hand_values(void **state)
{
    (void)state;
    assert_near(bc_formula_pedeluck_m(100.0, 150.0, 0.0, 0.1), 565.7309, HAND_TOL_M);
    assert_near(bc_formula_pedeluck_m(100.0, 150.0, 10.0, 0.1), 499.3446, HAND_TOL_M);
    bc_formula_input in = bc_formula_input_init();
    in.v_kmh = 100.0;
    in.lambda_pct = 150.0;
    /* f defaults to 0.1 (formula.h) */
    assert_near(eval_ok(BC_FORMULA_PEDELUCK, &in, NULL), 565.7309, HAND_TOL_M);
}

/* Pedeluck diesel-electric, v = 80, gamma = 0.8 m/s^2:
 *   level: 0.0386*6400 / 0.8          = 247.04 / 0.8  = 308.8000 m
 *   i=-5:  0.0386*6400 / (0.8 - 0.05) = 247.04 / 0.75 = 329.3867 m */
static void pedeluck_de_matches_hand_values(void **state)
{
    (void)state;
    assert_near(bc_formula_pedeluck_de_m(80.0, 0.8, 0.0), 308.8000, HAND_TOL_M);
    assert_near(bc_formula_pedeluck_de_m(80.0, 0.8, -5.0), 329.3867, HAND_TOL_M);
    bc_formula_input in = bc_formula_input_init();
    in.v_kmh = 80.0;
    in.gamma_mps2 = 0.8;
    in.grad_permille = -5.0;
    assert_near(eval_ok(BC_FORMULA_PEDELUCK_DE, &in, NULL), 329.3867, HAND_TOL_M);
}

/* Minden, v = 100, lambda = 100:
 *   psi=1,   level: 3.85*10000 / (6.1*1*(1 + 10))        = 38500 / 67.1  = 573.7705 m
 *   psi=0.5, i=+5:  3.85*10000 / (6.1*0.5*(1 + 10) + 5)  = 38500 / 38.55 = 998.7030 m */
static void minden_matches_hand_values(void **state)
{
    (void)state;
    assert_near(bc_formula_minden_m(100.0, 100.0, 0.0, 1.0), 573.7705, HAND_TOL_M);
    assert_near(bc_formula_minden_m(100.0, 100.0, 5.0, 0.5), 998.7030, HAND_TOL_M);
    bc_formula_input in = bc_formula_input_init();
    in.v_kmh = 100.0;
    in.lambda_pct = 100.0;
    /* psi defaults to 1 */
    assert_near(eval_ok(BC_FORMULA_MINDEN, &in, NULL), 573.7705, HAND_TOL_M);
}

/* Italian C.M. 26, v = 100, lambda = 100:
 *   f = 0.157: 10000 / (254*0.157*1.0) = 10000 / 39.878 = 250.7648 m
 *   f = 0.2:   10000 / (254*0.2*1.0)   = 10000 / 50.8   = 196.8504 m */
static void italian_cm26_matches_hand_values(void **state)
{
    (void)state;
    assert_near(bc_formula_italian_cm26_m(100.0, 100.0, 0.157), 250.7648, HAND_TOL_M);
    assert_near(bc_formula_italian_cm26_m(100.0, 100.0, 0.2), 196.8504, HAND_TOL_M);
    bc_formula_input in = bc_formula_input_init();
    in.v_kmh = 100.0;
    in.lambda_pct = 100.0;
    /* f defaults to 0.157 */
    assert_near(eval_ok(BC_FORMULA_ITALIAN_CM26, &in, NULL), 250.7648, HAND_TOL_M);
}

/* Italian extended, v = 100, lambda = 100:
 *   u = 1,   level: 10000 / 40                    = 250.0000 m
 *   u = 1.6, i=+10: 16000 / (40 + 254*10/1000)   = 16000 / 42.54 = 376.1166 m */
static void italian_extended_matches_hand_values(void **state)
{
    (void)state;
    assert_near(bc_formula_italian_extended_m(100.0, 100.0, 0.0, 1.0), 250.0000, HAND_TOL_M);
    assert_near(bc_formula_italian_extended_m(100.0, 100.0, 10.0, 1.6), 376.1166, HAND_TOL_M);
    bc_formula_input in = bc_formula_input_init();
    in.v_kmh = 100.0;
    in.lambda_pct = 100.0;
    /* u defaults to 1 (dry) */
    assert_near(eval_ok(BC_FORMULA_ITALIAN_EXTENDED, &in, NULL), 250.0000, HAND_TOL_M);
}

/* On level track the extended form at u = 1 is C.M. 26 with f = 40/254:
 * with f = 0.157 the two differ by the factor 40 / (254*0.157) = 40/39.878
 * = 1.0030593 (tolerance 1e-7, the factor is exact to that many digits). */
static void italian_cm26_is_the_extended_form_at_u1_on_level_track(void **state)
{
    (void)state;
    for (double v = 20.0; v <= 160.0; v += 20.0) {
        double cm26 = bc_formula_italian_cm26_m(v, 68.0, 0.157);
        double ext = bc_formula_italian_extended_m(v, 68.0, 0.0, 1.0);
        assert_near(cm26 / ext, 1.0030593, 1e-7);
        assert_near(bc_formula_italian_cm26_m(v, 68.0, 40.0 / 254.0), ext, 1e-9 * ext);
    }
}

/* General form, v = 72 km/h = 20 m/s, lambda = 100, f = 0.1:
 *   r = 0.002, beta = 0.06, level:
 *     1.06/(2*9.80665) * 400 / (0.1 + 0.002) = 21.61796 / 0.102 = 211.9410 m
 *   same, i = -10:  21.61796 / 0.092 = 234.9781 m
 *   r, beta defaulted (0): 400/(2*9.80665) / 0.1 = 20.39432 / 0.1 = 203.9432 m */
static void general_form_matches_hand_values(void **state)
{
    (void)state;
    assert_near(bc_formula_general_m(72.0, 100.0, 0.0, 0.1, 0.002, 0.06), 211.9410, HAND_TOL_M);
    assert_near(bc_formula_general_m(72.0, 100.0, -10.0, 0.1, 0.002, 0.06), 234.9781, HAND_TOL_M);
    bc_formula_input in = bc_formula_input_init();
    in.v_kmh = 72.0;
    in.lambda_pct = 100.0;
    in.f = 0.1;
    assert_near(eval_ok(BC_FORMULA_GENERAL, &in, NULL), 203.9432, HAND_TOL_M);
}

/* Uphill (positive i) shortens and downhill lengthens every formula that
 * takes a gradient (sign convention of formula.h). */
static void uphill_shortens_and_downhill_lengthens(void **state)
{
    (void)state;
    for (int id = 0; id < BC_FORMULAS; id++) {
        if (id == BC_FORMULA_ITALIAN_CM26)
            continue; /* takes no gradient */
        double d[3];
        for (int k = 0; k < 3; k++) {
            bc_formula_input in = bc_formula_input_init();
            in.v_kmh = 60.0;
            in.lambda_pct = 100.0;
            in.f = 0.1;
            in.gamma_mps2 = 0.8;
            in.grad_permille = 10.0 * (k - 1); /* -10, 0, +10 */
            d[k] = eval_ok((bc_formula_id)id, &in, NULL);
        }
        if (!(d[0] > d[1] && d[1] > d[2]))
            fail_msg("%s: %g, %g, %g m for -10, 0, +10 per mille",
                     bc_formula_name((bc_formula_id)id), d[0], d[1], d[2]);
    }
}

/* The ADE 19 check (reference/ade19-railcar.md): with the braking
 * percentages the study identified for each formula, the formula must
 * reproduce the measured service runs from about 50 km/h and the first
 * (cold-shoe) emergency run.
 *
 * Tolerances:
 *  - service, 3 m: the four runs themselves scatter by +-1.2 % in Lb/V0^2
 *    around their mean and one lambda per formula was fitted to all four; the
 *    worst case with the readings of docs/formulas.md is +2.72 m
 *    (italian-extended, run 1: 93.02 m vs 90.3 m).
 *  - emergency run 1, 1 m: lambda is published to the whole per cent
 *    (+-0.5 % of 76 % moves Lb by up to 0.66 %, 0.6 m) and V0 to 0.1 km/h
 *    (0.2 %, 0.2 m); the worst case found is +0.36 m (italian-extended).
 * The emergency runs 2-4 (hot shoes) are 6-10 m longer than every formula
 * predicts with these percentages and are not checked.
 * Italian C.M. 26 is not in the table: the published 68 % / 76 % are stated
 * for u = 1 of the extended form. Evaluated with f = 0.157 it would give
 * 93.30 m for service run 1 (+3.00 m), just outside 3 m, because
 * 254*0.157 = 39.878 < 40 (see the test above). Pedeluck is outside its
 * 70-140 km/h range at these speeds (in_range 0); the study used it anyway. */
typedef struct ade19_run {
    double v0_kmh, lb_m;
} ade19_run;

static const ade19_run service_runs[] = {{50.3, 90.3}, {54.6, 108.9}, {51.3, 96.1}, {52.9, 100.3}};
static const ade19_run emergency_run1 = {52.7, 91.0};

typedef struct ade19_formula {
    bc_formula_id id;
    double lambda_service_pct, lambda_emergency_pct;
    double f, psi, u; /* published parameters (NaN: not taken) */
    int in_range;     /* expected range flag at ~50 km/h */
} ade19_formula;

static const ade19_formula ade19_formulas[] = {
    {BC_FORMULA_MAISON, 112.0, 125.0, 0.1, NAN, NAN, 1},
    {BC_FORMULA_PEDELUCK, 239.0, 267.0, 0.1, NAN, NAN, 0},
    {BC_FORMULA_MINDEN, 163.0, 182.0, NAN, 1.0, NAN, 1},
    {BC_FORMULA_ITALIAN_EXTENDED, 68.0, 76.0, NAN, NAN, 1.0, 1},
};

static double ade19_distance(const ade19_formula *fm, double v0_kmh, double lambda_pct,
                             int *in_range)
{
    bc_formula_input in = bc_formula_input_init();
    in.v_kmh = v0_kmh;
    in.lambda_pct = lambda_pct;
    in.grad_permille = 0.0; /* flat straight track */
    in.f = fm->f;
    in.psi = fm->psi;
    in.u = fm->u;
    return eval_ok(fm->id, &in, in_range);
}

static void published_braking_percentages_reproduce_ade19_service_runs(void **state)
{
    (void)state;
    for (size_t k = 0; k < sizeof ade19_formulas / sizeof ade19_formulas[0]; k++) {
        const ade19_formula *fm = &ade19_formulas[k];
        for (size_t r = 0; r < sizeof service_runs / sizeof service_runs[0]; r++) {
            int in_range = -1;
            double d =
                ade19_distance(fm, service_runs[r].v0_kmh, fm->lambda_service_pct, &in_range);
            if (!(fabs(d - service_runs[r].lb_m) <= 3.0))
                fail_msg("%s service run %zu: %.2f m vs measured %.1f m", bc_formula_name(fm->id),
                         r + 1, d, service_runs[r].lb_m);
            assert_int_equal(in_range, fm->in_range);
        }
    }
}

static void published_braking_percentages_reproduce_ade19_emergency_run1(void **state)
{
    (void)state;
    for (size_t k = 0; k < sizeof ade19_formulas / sizeof ade19_formulas[0]; k++) {
        const ade19_formula *fm = &ade19_formulas[k];
        double d = ade19_distance(fm, emergency_run1.v0_kmh, fm->lambda_emergency_pct, NULL);
        if (!(fabs(d - emergency_run1.lb_m) <= 1.0))
            fail_msg("%s emergency run 1: %.2f m vs measured %.1f m", bc_formula_name(fm->id), d,
                     emergency_run1.lb_m);
    }
}

/* Maison's published f = 0.1 is also what its gradient rule gives on level
 * track, so the default route gives the same ADE 19 distance (exactly). */
static void maison_default_f_is_the_published_f_on_level_track(void **state)
{
    (void)state;
    bc_formula_input in = bc_formula_input_init();
    in.v_kmh = 50.3;
    in.lambda_pct = 112.0;
    double by_default = eval_ok(BC_FORMULA_MAISON, &in, NULL);
    in.f = 0.1;
    assert_near(eval_ok(BC_FORMULA_MAISON, &in, NULL), by_default, 0.0);
}

static void range_flags_follow_published_ranges(void **state)
{
    (void)state;
    struct {
        bc_formula_id id;
        double v, psi, u;
        int in_range;
    } cases[] = {
        {BC_FORMULA_MAISON, 69.9, NAN, NAN, 1},
        {BC_FORMULA_MAISON, 70.0, NAN, NAN, 0},
        {BC_FORMULA_PEDELUCK, 69.9, NAN, NAN, 0},
        {BC_FORMULA_PEDELUCK, 70.0, NAN, NAN, 1},
        {BC_FORMULA_PEDELUCK, 140.0, NAN, NAN, 1},
        {BC_FORMULA_PEDELUCK, 140.1, NAN, NAN, 0},
        {BC_FORMULA_MINDEN, 200.0, 0.5, NAN, 1},
        {BC_FORMULA_MINDEN, 100.0, 1.25, NAN, 1},
        {BC_FORMULA_MINDEN, 100.0, 0.4, NAN, 0},
        {BC_FORMULA_MINDEN, 100.0, 1.3, NAN, 0},
        {BC_FORMULA_ITALIAN_EXTENDED, 100.0, NAN, 1.6, 1},
        {BC_FORMULA_ITALIAN_EXTENDED, 100.0, NAN, 2.0, 0},
        {BC_FORMULA_ITALIAN_CM26, 250.0, NAN, NAN, 1},
        {BC_FORMULA_PEDELUCK_DE, 250.0, NAN, NAN, 1},
        {BC_FORMULA_GENERAL, 250.0, NAN, NAN, 1},
    };
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        bc_formula_input in = bc_formula_input_init();
        in.v_kmh = cases[k].v;
        in.lambda_pct = 100.0;
        in.psi = cases[k].psi;
        in.u = cases[k].u;
        in.f = cases[k].id == BC_FORMULA_GENERAL ? 0.1 : NAN;
        in.gamma_mps2 = 0.8;
        int in_range = -1;
        (void)eval_ok(cases[k].id, &in, &in_range);
        if (in_range != cases[k].in_range)
            fail_msg("%s at %g km/h: in_range %d, expected %d", bc_formula_name(cases[k].id),
                     cases[k].v, in_range, cases[k].in_range);
    }
}

static void eval_rejects_missing_or_nonfinite_inputs_untouched(void **state)
{
    (void)state;
    double d = 42.0;
    int in_range = 7;
    bc_formula_input in = bc_formula_input_init();

    in.lambda_pct = 100.0; /* v missing */
    assert_int_equal(bc_formula_eval(BC_FORMULA_MAISON, &in, &d, &in_range), -EINVAL);
    in.v_kmh = INFINITY;
    assert_int_equal(bc_formula_eval(BC_FORMULA_MAISON, &in, &d, &in_range), -EINVAL);
    in.v_kmh = -1.0;
    assert_int_equal(bc_formula_eval(BC_FORMULA_MAISON, &in, &d, &in_range), -EINVAL);
    in.v_kmh = 50.0;
    in.grad_permille = -INFINITY;
    assert_int_equal(bc_formula_eval(BC_FORMULA_MAISON, &in, &d, &in_range), -EINVAL);
    in.grad_permille = NAN;
    in.lambda_pct = NAN; /* lambda missing */
    assert_int_equal(bc_formula_eval(BC_FORMULA_MINDEN, &in, &d, &in_range), -EINVAL);
    in.lambda_pct = 100.0;
    /* gamma is required by pedeluck-de, f by the general form */
    assert_int_equal(bc_formula_eval(BC_FORMULA_PEDELUCK_DE, &in, &d, &in_range), -EINVAL);
    assert_int_equal(bc_formula_eval(BC_FORMULA_GENERAL, &in, &d, &in_range), -EINVAL);
    in.psi = 0.0; /* a factor must be positive */
    assert_int_equal(bc_formula_eval(BC_FORMULA_MINDEN, &in, &d, &in_range), -EINVAL);
    assert_int_equal(bc_formula_eval(BC_FORMULAS, &in, &d, &in_range), -EINVAL);
    assert_int_equal(bc_formula_eval(BC_FORMULA_MAISON, NULL, &d, &in_range), -EINVAL);
    assert_int_equal(bc_formula_eval(BC_FORMULA_MAISON, &in, NULL, &in_range), -EINVAL);

    assert_near(d, 42.0, 0.0);
    assert_int_equal(in_range, 7);
}

/* A denominator that is not positive means no stop (e.g. a steep downhill):
 *   maison, lambda 50, i = -200: f = 0.10 + 0.00133*185 = 0.34605,
 *     denominator 1000*0.34605*0.5 + 0.0006*2500 + 3 - 200 = -22.475 < 0
 *   pedeluck-de, gamma 0.5, i = -60: 0.5 - 0.6 < 0 */
static void eval_reports_no_stop_as_edom_untouched(void **state)
{
    (void)state;
    double d = 42.0;
    bc_formula_input in = bc_formula_input_init();
    in.v_kmh = 50.0;
    in.lambda_pct = 50.0;
    in.grad_permille = -200.0;
    assert_int_equal(bc_formula_eval(BC_FORMULA_MAISON, &in, &d, NULL), -EDOM);
    in.gamma_mps2 = 0.5;
    in.grad_permille = -60.0;
    assert_int_equal(bc_formula_eval(BC_FORMULA_PEDELUCK_DE, &in, &d, NULL), -EDOM);
    in.grad_permille = -50.0; /* exactly zero denominator */
    assert_int_equal(bc_formula_eval(BC_FORMULA_PEDELUCK_DE, &in, &d, NULL), -EDOM);
    assert_near(d, 42.0, 0.0);
}

/* Field by field: equal, or both NaN. */
static void assert_input_equal(const char *what, const bc_formula_input *got,
                               const bc_formula_input *want)
{
    const double g[] = {got->v_kmh, got->lambda_pct, got->grad_permille, got->f, got->psi, got->u,
                        got->beta,  got->r,          got->gamma_mps2};
    const double w[] = {want->v_kmh, want->lambda_pct, want->grad_permille,
                        want->f,     want->psi,        want->u,
                        want->beta,  want->r,          want->gamma_mps2};
    static const char *const names[] = {"v_kmh", "lambda_pct", "grad_permille", "f", "psi", "u",
                                        "beta",  "r",          "gamma_mps2"};
    for (size_t k = 0; k < sizeof g / sizeof g[0]; k++) {
        if (!(g[k] == w[k] || (isnan(g[k]) && isnan(w[k]))))
            fail_msg("%s: %s = %.17g, expected %.17g", what, names[k], g[k], w[k]);
    }
}

/* The published defaults of formula.h (docs/formulas.md), copied exactly
 * (tolerance 0): given v = 60, lambda = 100 (and gamma for pedeluck-de, f for
 * the general form, which cannot default them), every other input the
 * formula takes comes back filled in, every input it does not take NaN. */
static void resolve_fills_each_formulas_defaults(void **state)
{
    (void)state;
    struct {
        bc_formula_id id;
        bc_formula_input want; /* v, lambda, i, f, psi, u, beta, r, gamma */
    } cases[] = {
        {BC_FORMULA_MAISON, {60.0, 100.0, 0.0, 0.10, NAN, NAN, NAN, NAN, NAN}},
        {BC_FORMULA_PEDELUCK, {60.0, 100.0, 0.0, 0.1, NAN, NAN, NAN, NAN, NAN}},
        {BC_FORMULA_PEDELUCK_DE, {60.0, NAN, 0.0, NAN, NAN, NAN, NAN, NAN, 0.8}},
        {BC_FORMULA_MINDEN, {60.0, 100.0, 0.0, NAN, 1.0, NAN, NAN, NAN, NAN}},
        {BC_FORMULA_ITALIAN_CM26, {60.0, 100.0, NAN, 0.157, NAN, NAN, NAN, NAN, NAN}},
        {BC_FORMULA_ITALIAN_EXTENDED, {60.0, 100.0, 0.0, NAN, NAN, 1.0, NAN, NAN, NAN}},
        {BC_FORMULA_GENERAL, {60.0, 100.0, 0.0, 0.1, NAN, NAN, 0.0, 0.0, NAN}},
    };
    assert_int_equal(sizeof cases / sizeof cases[0], BC_FORMULAS);
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        bc_formula_input in = bc_formula_input_init();
        in.v_kmh = 60.0;
        in.lambda_pct = cases[k].id == BC_FORMULA_PEDELUCK_DE ? NAN : 100.0;
        in.gamma_mps2 = cases[k].id == BC_FORMULA_PEDELUCK_DE ? 0.8 : NAN;
        in.f = cases[k].id == BC_FORMULA_GENERAL ? 0.1 : NAN;
        bc_formula_input got = bc_formula_input_init();
        assert_int_equal(bc_formula_resolve(cases[k].id, &in, &got), 0);
        assert_input_equal(bc_formula_name(cases[k].id), &got, &cases[k].want);
    }
}

/* Maison's f by the gradient rule (formula.h): 0.10 on level track;
 * at +-20 per mille 0.10 + 0.00133 x (20 - 15) = 0.10665 (hand calculation,
 * tolerance 1e-15 for the rounding of the two operations). The gradient
 * itself comes back as given, and an explicit f is kept. */
static void resolve_takes_maison_f_from_the_gradient_rule(void **state)
{
    (void)state;
    bc_formula_input in = bc_formula_input_init();
    in.v_kmh = 50.0;
    in.lambda_pct = 80.0;
    bc_formula_input got;
    in.grad_permille = 0.0;
    assert_int_equal(bc_formula_resolve(BC_FORMULA_MAISON, &in, &got), 0);
    assert_near(got.f, 0.10, 0.0);
    in.grad_permille = 20.0;
    assert_int_equal(bc_formula_resolve(BC_FORMULA_MAISON, &in, &got), 0);
    assert_near(got.f, 0.10665, 1e-15);
    assert_near(got.grad_permille, 20.0, 0.0);
    in.grad_permille = -20.0;
    assert_int_equal(bc_formula_resolve(BC_FORMULA_MAISON, &in, &got), 0);
    assert_near(got.f, 0.10665, 1e-15);
    in.f = 0.12;
    assert_int_equal(bc_formula_resolve(BC_FORMULA_MAISON, &in, &got), 0);
    assert_near(got.f, 0.12, 0.0);
}

/* Inputs a formula does not take come back NaN even when the caller set
 * them: *ret states exactly what the formula evaluates. */
static void resolve_leaves_unused_fields_nan(void **state)
{
    (void)state;
    bc_formula_input in = {60.0, 100.0, 5.0, 0.12, 1.1, 1.2, 0.06, 0.002, 0.8};
    bc_formula_input got;
    assert_int_equal(bc_formula_resolve(BC_FORMULA_MAISON, &in, &got), 0);
    bc_formula_input maison = {60.0, 100.0, 5.0, 0.12, NAN, NAN, NAN, NAN, NAN};
    assert_input_equal("maison", &got, &maison);
    assert_int_equal(bc_formula_resolve(BC_FORMULA_PEDELUCK_DE, &in, &got), 0);
    bc_formula_input de = {60.0, NAN, 5.0, NAN, NAN, NAN, NAN, NAN, 0.8};
    assert_input_equal("pedeluck-de", &got, &de);
    assert_int_equal(bc_formula_resolve(BC_FORMULA_ITALIAN_CM26, &in, &got), 0);
    bc_formula_input cm26 = {60.0, 100.0, NAN, 0.12, NAN, NAN, NAN, NAN, NAN};
    assert_input_equal("italian-cm26", &got, &cm26);
}

static void resolve_rejects_missing_or_bad_inputs_untouched(void **state)
{
    (void)state;
    const bc_formula_input sentinel = {42.0, 42.0, 42.0, 42.0, 42.0, 42.0, 42.0, 42.0, 42.0};
    bc_formula_input got = sentinel;
    bc_formula_input in = bc_formula_input_init();

    in.lambda_pct = 100.0; /* v missing */
    assert_int_equal(bc_formula_resolve(BC_FORMULA_MAISON, &in, &got), -EINVAL);
    in.v_kmh = -1.0;
    assert_int_equal(bc_formula_resolve(BC_FORMULA_MAISON, &in, &got), -EINVAL);
    in.v_kmh = 50.0;
    in.lambda_pct = NAN; /* lambda missing */
    assert_int_equal(bc_formula_resolve(BC_FORMULA_MINDEN, &in, &got), -EINVAL);
    in.lambda_pct = 100.0;
    /* gamma is required by pedeluck-de, f by the general form */
    assert_int_equal(bc_formula_resolve(BC_FORMULA_PEDELUCK_DE, &in, &got), -EINVAL);
    assert_int_equal(bc_formula_resolve(BC_FORMULA_GENERAL, &in, &got), -EINVAL);
    in.grad_permille = -INFINITY; /* checked even where unused, as bc_formula_eval */
    assert_int_equal(bc_formula_resolve(BC_FORMULA_ITALIAN_CM26, &in, &got), -EINVAL);
    in.grad_permille = NAN;
    in.psi = 0.0; /* a factor must be positive */
    assert_int_equal(bc_formula_resolve(BC_FORMULA_MINDEN, &in, &got), -EINVAL);
    assert_int_equal(bc_formula_resolve(BC_FORMULAS, &in, &got), -EINVAL);
    assert_int_equal(bc_formula_resolve(BC_FORMULA_MAISON, NULL, &got), -EINVAL);
    assert_int_equal(bc_formula_resolve(BC_FORMULA_MAISON, &in, NULL), -EINVAL);

    assert_input_equal("after failures", &got, &sentinel);
}

/* bc_formula_eval evaluates what bc_formula_resolve returns: the resolved
 * inputs give the bit-identical distance and range flag (tolerance 0). */
static void eval_of_resolved_inputs_is_identical(void **state)
{
    (void)state;
    for (int id = 0; id < BC_FORMULAS; id++) {
        bc_formula_input in = bc_formula_input_init();
        in.v_kmh = 80.0;
        in.lambda_pct = 120.0;
        in.grad_permille = id == BC_FORMULA_ITALIAN_CM26 ? NAN : -18.0;
        in.f = id == BC_FORMULA_GENERAL ? 0.1 : NAN;
        in.gamma_mps2 = 0.8;
        bc_formula_input resolved;
        assert_int_equal(bc_formula_resolve((bc_formula_id)id, &in, &resolved), 0);
        int r1 = -1, r2 = -1;
        double d1 = eval_ok((bc_formula_id)id, &in, &r1);
        double d2 = eval_ok((bc_formula_id)id, &resolved, &r2);
        assert_near(d2, d1, 0.0);
        assert_int_equal(r2, r1);
    }
}

static void zero_speed_stops_in_zero_distance(void **state)
{
    (void)state;
    for (int id = 0; id < BC_FORMULAS; id++) {
        bc_formula_input in = bc_formula_input_init();
        in.v_kmh = 0.0;
        in.lambda_pct = 100.0;
        in.f = 0.1;
        in.gamma_mps2 = 0.8;
        assert_near(eval_ok((bc_formula_id)id, &in, NULL), 0.0, 0.0);
    }
}

static void formula_names_round_trip(void **state)
{
    (void)state;
    static const char *const names[] = {"maison",       "pedeluck",         "pedeluck-de", "minden",
                                        "italian-cm26", "italian-extended", "general"};
    for (int id = 0; id < BC_FORMULAS; id++) {
        const char *name = bc_formula_name((bc_formula_id)id);
        assert_non_null(name);
        assert_string_equal(name, names[id]);
        bc_formula_id back = BC_FORMULAS;
        assert_int_equal(bc_formula_from_name(name, &back), 0);
        assert_int_equal(back, id);
    }
    bc_formula_id untouched = BC_FORMULA_MINDEN;
    assert_int_equal(bc_formula_from_name("minden-freight", &untouched), -EINVAL);
    assert_int_equal(bc_formula_from_name(NULL, &untouched), -EINVAL);
    assert_int_equal(untouched, BC_FORMULA_MINDEN);
    assert_null(bc_formula_name(BC_FORMULAS));
}

static void input_init_sets_every_field_nan(void **state)
{
    (void)state;
    bc_formula_input in = bc_formula_input_init();
    assert_true(isnan(in.v_kmh) && isnan(in.lambda_pct) && isnan(in.grad_permille));
    assert_true(isnan(in.f) && isnan(in.psi) && isnan(in.u));
    assert_true(isnan(in.beta) && isnan(in.r) && isnan(in.gamma_mps2));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(maison_matches_hand_value_on_level_track),
        cmocka_unit_test(maison_friction_grows_beyond_15_permille),
        cmocka_unit_test(maison_explicit_f_overrides_the_rule),
        cmocka_unit_test(pedeluck_matches_hand_values),
        cmocka_unit_test(pedeluck_de_matches_hand_values),
        cmocka_unit_test(minden_matches_hand_values),
        cmocka_unit_test(italian_cm26_matches_hand_values),
        cmocka_unit_test(italian_extended_matches_hand_values),
        cmocka_unit_test(italian_cm26_is_the_extended_form_at_u1_on_level_track),
        cmocka_unit_test(general_form_matches_hand_values),
        cmocka_unit_test(uphill_shortens_and_downhill_lengthens),
        cmocka_unit_test(published_braking_percentages_reproduce_ade19_service_runs),
        cmocka_unit_test(published_braking_percentages_reproduce_ade19_emergency_run1),
        cmocka_unit_test(maison_default_f_is_the_published_f_on_level_track),
        cmocka_unit_test(range_flags_follow_published_ranges),
        cmocka_unit_test(eval_rejects_missing_or_nonfinite_inputs_untouched),
        cmocka_unit_test(eval_reports_no_stop_as_edom_untouched),
        cmocka_unit_test(resolve_fills_each_formulas_defaults),
        cmocka_unit_test(resolve_takes_maison_f_from_the_gradient_rule),
        cmocka_unit_test(resolve_leaves_unused_fields_nan),
        cmocka_unit_test(resolve_rejects_missing_or_bad_inputs_untouched),
        cmocka_unit_test(eval_of_resolved_inputs_is_identical),
        cmocka_unit_test(zero_speed_stops_in_zero_distance),
        cmocka_unit_test(formula_names_round_trip),
        cmocka_unit_test(input_init_sets_every_field_nan),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
