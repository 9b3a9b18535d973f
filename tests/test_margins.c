/* Ceiling margins, SUBSET-041 speed accuracy and gradient acceleration
 * (lib/etcs/margins.c; SUBSET-026 3.13.9.2, 3.13.4, A.3.1; SUBSET-041
 * 5.3.1.2; docs/etcs.md sections 3, 6, 7.1, 11.1). */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include "bc_assert.h"

#include <math.h>

#include "etcs/margins.h"
#include "physics/units.h"

/* The margin values are exact decimals (hand calculation from the A.3.1
 * values); 1e-9 km/h only covers the double rounding of km/h <-> m/s. */
#define TOL_KMH 1e-9

static double ebi_kmh(double v_kmh)
{
    return bc_mps_to_kmh(bc_dv_ebi_mps(bc_kmh_to_mps(v_kmh)));
}

static double sbi_kmh(double v_kmh)
{
    return bc_mps_to_kmh(bc_dv_sbi_mps(bc_kmh_to_mps(v_kmh)));
}

static double warning_kmh(double v_kmh)
{
    return bc_mps_to_kmh(bc_dv_warning_mps(bc_kmh_to_mps(v_kmh)));
}

static void margins_match_the_check_values_at_160_and_125_kmh(void **state)
{
    (void)state;
    /* docs/etcs.md 6 check values */
    assert_near(ebi_kmh(160.0), 11.25, TOL_KMH);
    assert_near(sbi_kmh(160.0), 7.75, TOL_KMH);
    assert_near(warning_kmh(160.0), 5.0, TOL_KMH);
    assert_near(ebi_kmh(125.0), 8.625, TOL_KMH);
    assert_near(sbi_kmh(125.0), 6.175, TOL_KMH);
    assert_near(warning_kmh(125.0), 4.5, TOL_KMH);
}

static void margins_are_minimal_at_or_below_110_kmh(void **state)
{
    (void)state;
    /* docs/etcs.md 6: at or below V_x_min = 110 km/h, dV_x_min */
    static const double speeds_kmh[] = {-5.0, 0.0, 30.0, 109.9, 110.0};
    for (size_t i = 0; i < sizeof speeds_kmh / sizeof speeds_kmh[0]; i++) {
        assert_near(ebi_kmh(speeds_kmh[i]), 7.5, TOL_KMH);
        assert_near(sbi_kmh(speeds_kmh[i]), 5.5, TOL_KMH);
        assert_near(warning_kmh(speeds_kmh[i]), 4.0, TOL_KMH);
    }
}

static void margins_rise_with_their_slope_above_110_kmh(void **state)
{
    (void)state;
    /* docs/etcs.md 6, hand values at 111 km/h: C_ebi = 7.5/100, C_sbi = 4.5/100,
     * C_warning = 1/30: 7.575, 5.545, 4.0333333333 (exact to 10 decimals) */
    assert_near(ebi_kmh(111.0), 7.575, TOL_KMH);
    assert_near(sbi_kmh(111.0), 5.545, TOL_KMH);
    assert_near(warning_kmh(111.0), 4.0 + 1.0 / 30.0, TOL_KMH);
}

static void margins_are_capped_at_their_maximum(void **state)
{
    (void)state;
    /* docs/etcs.md 6: dV_x_max reached at V_x_max (210 / 210 / 140 km/h) and kept */
    assert_near(ebi_kmh(210.0), 15.0, TOL_KMH);
    assert_near(sbi_kmh(210.0), 10.0, TOL_KMH);
    assert_near(warning_kmh(140.0), 5.0, TOL_KMH);
    assert_near(ebi_kmh(209.0), 14.925, TOL_KMH); /* 7.5 + 0.075*99 */
    assert_near(sbi_kmh(209.0), 9.955, TOL_KMH);  /* 5.5 + 0.045*99 */
    assert_near(warning_kmh(139.0), 4.0 + 29.0 / 30.0, TOL_KMH);
    assert_near(ebi_kmh(400.0), 15.0, TOL_KMH);
    assert_near(sbi_kmh(400.0), 10.0, TOL_KMH);
    assert_near(warning_kmh(400.0), 5.0, TOL_KMH);
}

static double f41_kmh(double v_kmh)
{
    return bc_mps_to_kmh(bc_f41_mps(bc_kmh_to_mps(v_kmh)));
}

static void f41_matches_the_check_values(void **state)
{
    (void)state;
    /* docs/etcs.md 7.1, printed with 3 decimals */
    assert_near(f41_kmh(100.0), 3.489, 5e-4);
    assert_near(f41_kmh(160.0), 4.766, 5e-4);
    /* hand: 2 + 700/470 = 3.4893617, 2 + 1300/470 = 4.7659574 (7 decimals) */
    assert_near(f41_kmh(100.0), 3.4893617, 5e-8);
    assert_near(f41_kmh(160.0), 4.7659574, 5e-8);
}

static void f41_is_2_kmh_up_to_30_and_12_kmh_from_500(void **state)
{
    (void)state;
    /* SUBSET-041 5.3.1.2 (docs/etcs.md 7.1), exact values; 1e-9 km/h for the
     * unit round trip */
    assert_near(f41_kmh(0.0), 2.0, TOL_KMH);
    assert_near(f41_kmh(30.0), 2.0, TOL_KMH);
    assert_near(f41_kmh(31.0), 2.0 + 10.0 / 470.0, TOL_KMH);
    assert_near(f41_kmh(499.0), 12.0 - 10.0 / 470.0, TOL_KMH);
    assert_near(f41_kmh(500.0), 12.0, TOL_KMH);
    assert_near(f41_kmh(600.0), 12.0, TOL_KMH);
    /* continuous at both corners (within 1e-9 km/h) */
    assert_near(bc_mps_to_kmh(bc_f41_mps(nextafter(bc_kmh_to_mps(30.0), INFINITY))), 2.0, TOL_KMH);
    assert_near(bc_mps_to_kmh(bc_f41_mps(nextafter(bc_kmh_to_mps(500.0), 0.0))), 12.0, TOL_KMH);
}

static void gradient_accel_matches_the_check_table(void **state)
{
    (void)state;
    /* docs/etcs.md 3 check table, printed with 7 decimals */
    assert_near(bc_gradient_accel_mps2(-2.0, NAN), -0.0192353, 5e-8);
    assert_near(bc_gradient_accel_mps2(-1.0, NAN), -0.0096176, 5e-8);
    assert_near(bc_gradient_accel_mps2(2.0, NAN), 0.0170609, 5e-8);
    assert_near(bc_gradient_accel_mps2(-2.0, 40.0), -0.0140143, 5e-8);
    assert_near(bc_gradient_accel_mps2(-1.0, 40.0), -0.0070071, 5e-8);
    assert_near(bc_gradient_accel_mps2(2.0, 40.0), 0.0140143, 5e-8);
}

static void gradient_accel_unknown_mass_takes_15_uphill_2_downhill(void **state)
{
    (void)state;
    /* docs/etcs.md 3, hand values with g = 9.81: +1 per mille 9.81/1150, -1 per
     * mille -9.81/1020 (double rounding only: 1e-15) */
    assert_near(bc_gradient_accel_mps2(1.0, NAN), 9.81 / 1150.0, 1e-15);
    assert_near(bc_gradient_accel_mps2(-1.0, NAN), -9.81 / 1020.0, 1e-15);
    assert_near(bc_gradient_accel_mps2(0.0, NAN), 0.0, 0.0);
    assert_near(bc_gradient_accel_mps2(0.0, 40.0), 0.0, 0.0);
    /* a known mass is used for both signs, 0 % included: 9.81*5/1000 */
    assert_near(bc_gradient_accel_mps2(5.0, 0.0), 0.04905, 1e-15);
    assert_near(bc_gradient_accel_mps2(-5.0, 0.0), -0.04905, 1e-15);
}

static void gradient_accel_changes_a_unit_brake_as_in_the_examples(void **state)
{
    (void)state;
    /* docs/etcs.md 3: 1.0 m/s^2 becomes 0.9808 / 0.9904 / 1.0171 (4 decimals) */
    assert_near(1.0 + bc_gradient_accel_mps2(-2.0, NAN), 0.9808, 5e-5);
    assert_near(1.0 + bc_gradient_accel_mps2(-1.0, NAN), 0.9904, 5e-5);
    assert_near(1.0 + bc_gradient_accel_mps2(2.0, NAN), 1.0171, 5e-5);
}

static void fixed_values_are_those_of_a_3_1(void **state)
{
    (void)state;
    /* docs/etcs.md 11.1 (exact) and 3 (g = 9.81) */
    assert_near(BC_T_WARNING_S, 2.0, 0.0);
    assert_near(BC_T_DRIVER_S, 4.0, 0.0);
    assert_near(BC_T_BS2_LOCKED_S, 2.0, 0.0);
    assert_near(BC_T_BS1_LOCKED_S, 0.0, 0.0);
    assert_near(BC_M_ROTATING_MAX_PCT, 15.0, 0.0);
    assert_near(BC_M_ROTATING_MIN_PCT, 2.0, 0.0);
    assert_near(BC_ETCS_G_MPS2, 9.81, 0.0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(margins_match_the_check_values_at_160_and_125_kmh),
        cmocka_unit_test(margins_are_minimal_at_or_below_110_kmh),
        cmocka_unit_test(margins_rise_with_their_slope_above_110_kmh),
        cmocka_unit_test(margins_are_capped_at_their_maximum),
        cmocka_unit_test(f41_matches_the_check_values),
        cmocka_unit_test(f41_is_2_kmh_up_to_30_and_12_kmh_from_500),
        cmocka_unit_test(gradient_accel_matches_the_check_table),
        cmocka_unit_test(gradient_accel_unknown_mass_takes_15_uphill_2_downhill),
        cmocka_unit_test(gradient_accel_changes_a_unit_brake_as_in_the_examples),
        cmocka_unit_test(fixed_values_are_those_of_a_3_1),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
