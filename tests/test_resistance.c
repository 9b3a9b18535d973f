/* Running, gradient and curve resistance (lib/physics/resistance.c,
 * docs/model.md section 1). */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include "bc_assert.h"

#include <math.h>

#include "physics/resistance.h"

/* ADE 19 railcar (reference/ade19-railcar.md). */
static const bc_davis ade19 = {.a_n = 1095.0, .b_n_per_mps = 1.8, .c_n_per_mps2 = 2.44};
static const double ade19_mass_kg = 31.9e3;

/* Hand: v = 10 m/s: 1095 + 1.8*10 + 2.44*100 = 1095 + 18 + 244 = 1357 N.
 * Exact in binary up to rounding of 1.8 and 2.44: tolerance 1e-9 N. */
static void davis_force_is_a_plus_bv_plus_cv2(void **state)
{
    (void)state;
    assert_near(bc_davis_force_n(&ade19, 10.0), 1357.0, 1e-9);
    /* v = 30 m/s: 1095 + 54 + 2196 = 3345 N */
    assert_near(bc_davis_force_n(&ade19, 30.0), 3345.0, 1e-9);
}

static void davis_force_is_zero_at_standstill(void **state)
{
    (void)state;
    assert_near(bc_davis_force_n(&ade19, 0.0), 0.0, 0.0);
    /* just above standstill the constant term A acts (no breakaway model) */
    assert_near(bc_davis_force_n(&ade19, 1e-9), 1095.0, 1e-6);
}

/* Sum of (1, 2, 3) and (10, 20, 30) is (11, 22, 33); at 2 m/s that is
 * 11 + 44 + 132 = 187 N, equal to 6 + 181 from the two laws (1e-12 N). */
static void davis_laws_add_up(void **state)
{
    (void)state;
    bc_davis x = {1.0, 2.0, 3.0}, y = {10.0, 20.0, 30.0};
    bc_davis s = bc_davis_add(x, y);
    assert_near(s.a_n, 11.0, 0.0);
    assert_near(s.b_n_per_mps, 22.0, 0.0);
    assert_near(s.c_n_per_mps2, 33.0, 0.0);
    assert_near(bc_davis_force_n(&s, 2.0), 187.0, 1e-12);
    assert_near(bc_davis_force_n(&s, 2.0), bc_davis_force_n(&x, 2.0) + bc_davis_force_n(&y, 2.0),
                1e-12);
}

/* Hand: 31.9 t on 10 per mille uphill: 31900 * 9.80665 * 10/1000
 * = 3128.32135 N (standard gravity, units.h); tolerance 1e-6 N. Downhill the
 * sign flips (the force then drives the train). */
static void gradient_force_is_m_g_i_over_1000(void **state)
{
    (void)state;
    assert_near(bc_gradient_force_n(ade19_mass_kg, 10.0), 3128.32135, 1e-6);
    assert_near(bc_gradient_force_n(ade19_mass_kg, -10.0), -3128.32135, 1e-6);
    assert_near(bc_gradient_force_n(ade19_mass_kg, 0.0), 0.0, 0.0);
}

/* Hand: 31.9 t in a 300 m curve: 600/300 = 2 per mille,
 * 31900 * 9.80665 * 2/1000 = 625.66427 N; tolerance 1e-6 N. */
static void curve_force_is_600_over_r_per_mille(void **state)
{
    (void)state;
    assert_near(bc_curve_force_n(ade19_mass_kg, 300.0), 625.66427, 1e-6);
}

static void curve_force_is_zero_on_straight_track(void **state)
{
    (void)state;
    assert_near(bc_curve_force_n(ade19_mass_kg, 0.0), 0.0, 0.0);
    assert_near(bc_curve_force_n(ade19_mass_kg, -500.0), 0.0, 0.0);
    assert_near(bc_curve_force_n(ade19_mass_kg, INFINITY), 0.0, 0.0);
}

/* ADE 19 coasting check (docs/model.md section 1, reference/ade19-railcar.md).
 * Hand at 50 km/h = 13.8889 m/s:
 *   R = 1095 + 1.8*13.8889 + 2.44*13.8889^2 = 1095 + 25.000 + 470.679
 *     = 1590.679 N,  a = R / 31900 kg = 0.0498645 m/s^2
 * (static mass; the eight wheels' inertia, 8 * 1 / 0.375^2 = 57 kg, changes
 * this by 0.2 % and is left out). Tolerance 1e-6 m/s^2 against the hand value.
 * The published mean of the coasting runs is 0.054 m/s^2; the Davis law
 * identified from the same runs must agree with it within 0.005 m/s^2
 * (10 %: the three runs themselves spread 0.049-0.060 m/s^2). */
static void ade19_davis_reproduces_coasting_deceleration(void **state)
{
    (void)state;
    double v = 50.0 / 3.6;
    double a = bc_davis_force_n(&ade19, v) / ade19_mass_kg;
    assert_near(a, 0.0498645, 1e-6);
    assert_near(a, 0.054, 0.005);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(davis_force_is_a_plus_bv_plus_cv2),
        cmocka_unit_test(davis_force_is_zero_at_standstill),
        cmocka_unit_test(davis_laws_add_up),
        cmocka_unit_test(gradient_force_is_m_g_i_over_1000),
        cmocka_unit_test(curve_force_is_600_over_r_per_mille),
        cmocka_unit_test(curve_force_is_zero_on_straight_track),
        cmocka_unit_test(ade19_davis_reproduces_coasting_deceleration),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
