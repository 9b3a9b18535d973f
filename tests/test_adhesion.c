/* Adhesion limit models (lib/physics/adhesion.c, docs/model.md section 5). */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include "bc_assert.h"

#include <errno.h>
#include <math.h>

#include "physics/adhesion.h"

static const double kmh = 1.0 / 3.6; /* 1 km/h in m/s */

typedef struct model_case {
    bc_adhesion_model model;
    double mu_0;   /* mu at standstill with the model's own mu0 */
    double mu_100; /* mu at 100 km/h with the model's own mu0 */
} model_case;

/* Hand values, v in km/h, own mu0 (the typical value for bochet, italian and
 * renfe; the formula's mu(0) for the others). Each to 6 significant digits,
 * so the tolerance is 1e-6 absolute.
 *   bochet   0.31/(1 + 0.03*100/3.6) = 0.31/1.833333       = 0.169091
 *   italian  0.33/(1 + 0.011*100)    = 0.33/2.1            = 0.157143
 *   zhang    0.005 + 13/42 = 0.314524; 0.005 + 13/73       = 0.183082
 *   ch.-dies 0.248 + 5.9/75 = 0.326667; 0.248 + 5.9/2075   = 0.250843
 *   ch.-elec 0.24 + 12/100 = 0.36;      0.24 + 12/900      = 0.253333
 *   german   0.116 + 9/42 = 0.330286;   0.116 + 9/142      = 0.179380
 *   japanese 27.2/85 = 0.32;            27.2/185           = 0.147027
 *   renfe    0.29*(0.2115 + 33/42) = 0.289192; 0.29*(0.2115 + 33/142) = 0.128729 */
static const model_case own_cases[] = {
    {BC_ADHESION_BOCHET, 0.31, 0.169091},
    {BC_ADHESION_ITALIAN, 0.33, 0.157143},
    {BC_ADHESION_ZHANG, 0.314524, 0.183082},
    {BC_ADHESION_CHINESE_DIESEL, 0.326667, 0.250843},
    {BC_ADHESION_CHINESE_ELECTRIC, 0.36, 0.253333},
    {BC_ADHESION_GERMAN, 0.330286, 0.179380},
    {BC_ADHESION_JAPANESE, 0.32, 0.147027},
    {BC_ADHESION_RENFE, 0.289192, 0.128729},
};

#define N_CASES (sizeof own_cases / sizeof own_cases[0])

static void each_model_matches_hand_values_at_0_and_100_kmh(void **state)
{
    (void)state;
    for (size_t k = 0; k < N_CASES; k++) {
        bc_adhesion a;
        assert_int_equal(bc_adhesion_init(&a, own_cases[k].model, NAN), 0);
        assert_near(bc_adhesion_mu(&a, 0.0), own_cases[k].mu_0, 1e-6);
        assert_near(bc_adhesion_mu(&a, 100.0 * kmh), own_cases[k].mu_100, 1e-6);
    }
}

/* Scaled hand values at the table's typical dry mu0 (docs/model.md section 5):
 *   zhang   0.31:  0.183082 * 0.31/0.314524 = 0.180449
 *   ch.-dies 0.33: 0.250843 * 0.33/0.326667 = 0.253403
 *   german  0.33:  0.179380 * 0.33/0.330286 = 0.179225
 * Same 1e-6 tolerance (6 significant digits). */
static void scaled_models_match_hand_values_at_typical_mu0(void **state)
{
    (void)state;
    static const model_case scaled[] = {
        {BC_ADHESION_ZHANG, 0.31, 0.180449},
        {BC_ADHESION_CHINESE_DIESEL, 0.33, 0.253403},
        {BC_ADHESION_GERMAN, 0.33, 0.179225},
    };
    for (size_t k = 0; k < sizeof scaled / sizeof scaled[0]; k++) {
        bc_adhesion a;
        double mu0 = bc_adhesion_typical_mu0(scaled[k].model);
        assert_near(mu0, scaled[k].mu_0, 0.0);
        assert_int_equal(bc_adhesion_init(&a, scaled[k].model, mu0), 0);
        assert_near(a.mu0, mu0, 0.0);
        /* exactly mu0 at standstill up to rounding (scale * mu(0)) */
        assert_near(bc_adhesion_mu(&a, 0.0), mu0, 1e-15);
        assert_near(bc_adhesion_mu(&a, 100.0 * kmh), scaled[k].mu_100, 1e-6);
    }
}

/* ADE 19 railcar (reference/ade19-railcar.md): Italian model, mu0 = 0.33 dry.
 * At 50 km/h: 0.33/(1 + 0.011*50) = 0.33/1.55 = 0.2129032; tolerance 1e-7. */
static void italian_dry_rail_of_ade19_at_50_kmh(void **state)
{
    (void)state;
    bc_adhesion a;
    assert_int_equal(bc_adhesion_init(&a, BC_ADHESION_ITALIAN, 0.33), 0);
    assert_near(a.scale, 1.0, 0.0);
    assert_near(bc_adhesion_mu(&a, 50.0 * kmh), 0.2129032, 1e-7);
}

/* Explicit-mu0 models take mu0 as their factor: bochet at mu0 = 0.14 (moist)
 * and 100 km/h: 0.14/1.833333 = 0.0763636 (1e-7). */
static void explicit_mu0_models_take_mu0_directly(void **state)
{
    (void)state;
    bc_adhesion a;
    assert_int_equal(bc_adhesion_init(&a, BC_ADHESION_BOCHET, 0.14), 0);
    assert_near(a.mu0, 0.14, 0.0);
    assert_near(a.scale, 1.0, 0.0);
    assert_near(bc_adhesion_mu(&a, 0.0), 0.14, 0.0);
    assert_near(bc_adhesion_mu(&a, 100.0 * kmh), 0.0763636, 1e-7);
}

/* docs/model.md section 5: changing mu0 multiplies the whole curve, so
 * mu(v; mu0) / mu(v; own) is the same at every speed. Checked 0-300 km/h in
 * 10 km/h steps; relative tolerance 1e-12 (a few ulps of the two products). */
static void mu0_scaling_keeps_the_curve_shape(void **state)
{
    (void)state;
    for (size_t k = 0; k < N_CASES; k++) {
        bc_adhesion own, wet;
        assert_int_equal(bc_adhesion_init(&own, own_cases[k].model, 0.0), 0);
        assert_int_equal(bc_adhesion_init(&wet, own_cases[k].model, 0.15), 0);
        double ratio0 = bc_adhesion_mu(&wet, 0.0) / bc_adhesion_mu(&own, 0.0);
        for (int v = 0; v <= 300; v += 10) {
            double ratio = bc_adhesion_mu(&wet, v * kmh) / bc_adhesion_mu(&own, v * kmh);
            assert_near(ratio, ratio0, 1e-12 * ratio0);
        }
    }
}

/* Every model decreases strictly with speed (adhesion.h), checked 0-400 km/h
 * in 1 km/h steps at the typical dry mu0. */
static void every_model_decreases_with_speed(void **state)
{
    (void)state;
    for (size_t k = 0; k < N_CASES; k++) {
        bc_adhesion a;
        bc_adhesion_model m = own_cases[k].model;
        assert_int_equal(bc_adhesion_init(&a, m, bc_adhesion_typical_mu0(m)), 0);
        double prev = bc_adhesion_mu(&a, 0.0);
        for (int v = 1; v <= 400; v++) {
            double mu = bc_adhesion_mu(&a, v * kmh);
            if (!(mu < prev))
                fail_msg("%s: mu(%d km/h) = %g not below mu(%d km/h) = %g",
                         bc_adhesion_model_name(m), v, mu, v - 1, prev);
            assert_true(mu > 0.0);
            prev = mu;
        }
    }
}

static void none_has_no_limit(void **state)
{
    (void)state;
    bc_adhesion a;
    assert_int_equal(bc_adhesion_init(&a, BC_ADHESION_NONE, 0.3), 0);
    assert_true(isinf(bc_adhesion_mu(&a, 0.0)) && bc_adhesion_mu(&a, 0.0) > 0.0);
    assert_true(isinf(bc_adhesion_mu(&a, 50.0)));
    assert_near(bc_adhesion_typical_mu0(BC_ADHESION_NONE), 0.0, 0.0);
}

static void own_mu0_is_picked_for_nonpositive_or_nan(void **state)
{
    (void)state;
    bc_adhesion a;
    /* explicit-mu0 model: the typical value (renfe 0.29, adhesion.h) */
    assert_int_equal(bc_adhesion_init(&a, BC_ADHESION_RENFE, -1.0), 0);
    assert_near(a.mu0, 0.29, 0.0);
    /* formula model: its own mu(0) = 27.2/85 = 0.32, scale 1 */
    assert_int_equal(bc_adhesion_init(&a, BC_ADHESION_JAPANESE, NAN), 0);
    assert_near(a.mu0, 0.32, 1e-15);
    assert_near(a.scale, 1.0, 1e-15);
}

static void init_rejects_bad_mu0_and_unknown_model_untouched(void **state)
{
    (void)state;
    bc_adhesion a = {.model = BC_ADHESION_GERMAN, .mu0 = 0.5, .scale = 2.0};
    assert_int_equal(bc_adhesion_init(&a, BC_ADHESION_ITALIAN, 1.01), -EINVAL);
    assert_int_equal(bc_adhesion_init(&a, BC_ADHESION_ITALIAN, INFINITY), -EINVAL);
    assert_int_equal(bc_adhesion_init(&a, BC_ADHESION_MODELS, 0.3), -EINVAL);
    assert_int_equal(bc_adhesion_init(&a, (bc_adhesion_model)-1, 0.3), -EINVAL);
    assert_int_equal(bc_adhesion_init(NULL, BC_ADHESION_ITALIAN, 0.3), -EINVAL);
    assert_int_equal(a.model, BC_ADHESION_GERMAN);
    assert_near(a.mu0, 0.5, 0.0);
    assert_near(a.scale, 2.0, 0.0);
}

static void model_names_round_trip(void **state)
{
    (void)state;
    static const char *const names[] = {"none",   "bochet",         "italian",
                                        "zhang",  "chinese-diesel", "chinese-electric",
                                        "german", "japanese",       "renfe"};
    for (int m = 0; m < BC_ADHESION_MODELS; m++) {
        const char *name = bc_adhesion_model_name((bc_adhesion_model)m);
        assert_non_null(name);
        assert_string_equal(name, names[m]);
        bc_adhesion_model back = BC_ADHESION_MODELS;
        assert_int_equal(bc_adhesion_model_from_name(name, &back), 0);
        assert_int_equal(back, m);
    }
    bc_adhesion_model untouched = BC_ADHESION_GERMAN;
    assert_int_equal(bc_adhesion_model_from_name("Italian", &untouched), -EINVAL);
    assert_int_equal(bc_adhesion_model_from_name("", &untouched), -EINVAL);
    assert_int_equal(bc_adhesion_model_from_name(NULL, &untouched), -EINVAL);
    assert_int_equal(untouched, BC_ADHESION_GERMAN);
    assert_null(bc_adhesion_model_name(BC_ADHESION_MODELS));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(each_model_matches_hand_values_at_0_and_100_kmh),
        cmocka_unit_test(scaled_models_match_hand_values_at_typical_mu0),
        cmocka_unit_test(italian_dry_rail_of_ade19_at_50_kmh),
        cmocka_unit_test(explicit_mu0_models_take_mu0_directly),
        cmocka_unit_test(mu0_scaling_keeps_the_curve_shape),
        cmocka_unit_test(every_model_decreases_with_speed),
        cmocka_unit_test(none_has_no_limit),
        cmocka_unit_test(own_mu0_is_picked_for_nonpositive_or_nan),
        cmocka_unit_test(init_rejects_bad_mu0_and_unknown_model_untouched),
        cmocka_unit_test(model_names_round_trip),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
