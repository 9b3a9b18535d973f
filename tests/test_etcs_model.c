/* Step functions and national-value defaults of the ETCS data model
 * (lib/etcs/model.c; docs/etcs.md sections 0 and 11.2, SUBSET-026
 * A.3.2). */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include "bc_assert.h"

#include <math.h>
#include <string.h>

#include "etcs/model.h"
#include "physics/units.h"

/* bc_step_fn_eval returns a stored entry, so every expected value below is
 * exact (tolerance 0). */
static const bc_step_fn three = {
    .n = 3,
    .from = {0.0, 10.0, 20.0},
    .value = {1.0, 2.0, 3.0},
};

static void step_first_entry_holds_at_zero_and_below(void **state)
{
    (void)state;
    /* docs/etcs.md 0: X_0 for 0 <= V <= V_1; negative x takes X_0 (model.h) */
    assert_near(bc_step_fn_eval(&three, 0.0), 1.0, 0.0);
    assert_near(bc_step_fn_eval(&three, -0.0), 1.0, 0.0);
    assert_near(bc_step_fn_eval(&three, -5.0), 1.0, 0.0);
    assert_near(bc_step_fn_eval(&three, -INFINITY), 1.0, 0.0);
    assert_near(bc_step_fn_eval(&three, 5.0), 1.0, 0.0);
}

static void step_boundary_belongs_to_the_lower_entry(void **state)
{
    (void)state;
    /* docs/etcs.md 0: X_k for V_k < V <= V_k+1 */
    assert_near(bc_step_fn_eval(&three, 10.0), 1.0, 0.0);
    assert_near(bc_step_fn_eval(&three, nextafter(10.0, INFINITY)), 2.0, 0.0);
    assert_near(bc_step_fn_eval(&three, 15.0), 2.0, 0.0);
    assert_near(bc_step_fn_eval(&three, 20.0), 2.0, 0.0);
    assert_near(bc_step_fn_eval(&three, nextafter(20.0, INFINITY)), 3.0, 0.0);
}

static void step_last_entry_is_open_ended(void **state)
{
    (void)state;
    /* docs/etcs.md 0: X_n for V > V_n */
    assert_near(bc_step_fn_eval(&three, 1e9), 3.0, 0.0);
    assert_near(bc_step_fn_eval(&three, INFINITY), 3.0, 0.0);
}

static void step_single_entry_holds_everywhere(void **state)
{
    (void)state;
    /* model.h: n >= 1; a default Kv_int of 0.7 for every speed (docs/etcs.md 11.2) */
    bc_step_fn one = {.n = 1, .from = {0.0}, .value = {0.7}};
    assert_near(bc_step_fn_eval(&one, -1.0), 0.7, 0.0);
    assert_near(bc_step_fn_eval(&one, 0.0), 0.7, 0.0);
    assert_near(bc_step_fn_eval(&one, 1e6), 0.7, 0.0);
}

static void step_full_table_reaches_every_entry(void **state)
{
    (void)state;
    /* docs/etcs.md 1.2: up to 7 steps; entry k at the midpoint of its interval,
     * the last beyond its start */
    bc_step_fn f = {.n = BC_ETCS_MAX_STEPS};
    for (int k = 0; k < BC_ETCS_MAX_STEPS; k++) {
        f.from[k] = 5.0 * k;
        f.value[k] = 0.1 * (k + 1);
    }
    for (int k = 0; k + 1 < BC_ETCS_MAX_STEPS; k++)
        assert_near(bc_step_fn_eval(&f, 5.0 * k + 2.5), f.value[k], 0.0);
    assert_near(bc_step_fn_eval(&f, 5.0 * BC_ETCS_MAX_STEPS), f.value[BC_ETCS_MAX_STEPS - 1], 0.0);
}

static void step_speed_keys_hit_by_the_same_conversion(void **state)
{
    (void)state;
    /* docs/etcs.md 12 item 1: a key stored as bc_kmh_to_mps(150) and a grid speed
     * of 150 km/h converted the same way meet exactly: the lower entry */
    bc_step_fn f = {.n = 2, .from = {0.0, bc_kmh_to_mps(150.0)}, .value = {0.6171, 0.5915}};
    assert_near(bc_step_fn_eval(&f, bc_kmh_to_mps(150.0)), 0.6171, 0.0);
    assert_near(bc_step_fn_eval(&f, bc_kmh_to_mps(150.1)), 0.5915, 0.0);
}

static void national_values_default_are_those_of_a_3_2(void **state)
{
    (void)state;
    bc_national_values nv;
    memset(&nv, 0xff, sizeof nv); /* every field overwritten */
    bc_national_values_default(&nv);
    /* docs/etcs.md 11.2 defaults (exact) */
    assert_true(nv.q_nvsbtsmperm);
    assert_false(nv.q_nvemrrls);
    assert_false(nv.q_nvguiperm);
    assert_false(nv.q_nvsbfbperm);
    assert_false(nv.q_nvinhsmicperm);
    /* 40 km/h, converted once with bc_kmh_to_mps: exact */
    assert_near(nv.v_nvrel_mps, bc_kmh_to_mps(40.0), 0.0);
    assert_near(bc_mps_to_kmh(nv.v_nvrel_mps), 40.0, 1e-12);
    assert_near(nv.m_nvavadh, 0.0, 0.0);
    assert_near(nv.m_nvebcl_pct, 99.9999999, 0.0);
    assert_near(nv.a_nvmaxredadh_mps2[0], 1.0, 0.0);
    assert_near(nv.a_nvmaxredadh_mps2[1], 0.7, 0.0);
    assert_near(nv.a_nvmaxredadh_mps2[2], 0.7, 0.0);
    assert_near(nv.q_nvlocacc_m, 12.0, 0.0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(step_first_entry_holds_at_zero_and_below),
        cmocka_unit_test(step_boundary_belongs_to_the_lower_entry),
        cmocka_unit_test(step_last_entry_is_open_ended),
        cmocka_unit_test(step_single_entry_holds_everywhere),
        cmocka_unit_test(step_full_table_reaches_every_entry),
        cmocka_unit_test(step_speed_keys_hit_by_the_same_conversion),
        cmocka_unit_test(national_values_default_are_those_of_a_3_2),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
