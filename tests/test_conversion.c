/* The lambda conversion model (lib/etcs/conversion.c, SUBSET-026 3.13.3,
 * A.3.7-A.3.9, docs/etcs.md section 2). */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include "bc_assert.h"

#include <errno.h>
#include <math.h>
#include <string.h>

#include "etcs/conversion.h"
#include "physics/units.h"

/* docs/etcs.md 2.2 prints V_lim with 6 decimals and every deceleration rounded to
 * 6 decimals with trailing zeros dropped (0.826 = 0.826000, 0.58173 =
 * 0.581730: the exact decimal values of the A.3.7 polynomials, checked by
 * hand), so half a unit of the 6th decimal is the tolerance of both. */
#define TOL_TABLE 5e-7

#define MAX_ROW_STEPS 6

typedef struct decel_row {
    double lambda0_pct;
    double v_lim_kmh;
    int n;
    double from_kmh[MAX_ROW_STEPS]; /* from_kmh[1] is V_lim */
    double a_mps2[MAX_ROW_STEPS];
} decel_row;

/* docs/etcs.md 2.2 worked table (A.3.7), every row. */
static const decel_row rows[] = {
    {100.0, 120.948338, 4, {0.0, 120.948338, 150.0, 180.0}, {0.826, 0.6171, 0.5915, 0.58173}},
    {135.0, 137.525350, 4, {0.0, 137.525350, 150.0, 180.0}, {1.0885, 0.846338, 0.796845, 0.777201}},
    {150.0, 143.868914, 4, {0.0, 143.868914, 150.0, 180.0}, {1.201, 0.955625, 0.890625, 0.863151}},
    {200.0, 162.719928, 3, {0.0, 162.719928, 180.0}, {1.576, 1.238, 1.16014}},
    {250.0, 179.026874, 3, {0.0, 179.026874, 180.0}, {1.951, 1.656125, 1.475119}},
    {30.0,
     72.245001,
     6,
     {0.0, 72.245001, 100.0, 120.0, 150.0, 180.0},
     {0.301, 0.24579, 0.287485, 0.217623, 0.210945, 0.209281}},
};

#define N_ROWS (sizeof rows / sizeof rows[0])

static void check_row(const bc_step_fn *f, const decel_row *r)
{
    assert_int_equal(f->n, r->n);
    for (int k = 0; k < r->n; k++) {
        if (k == 1) {
            /* V_lim, docs/etcs.md 2.2 (6 decimals) */
            assert_near(bc_mps_to_kmh(f->from[k]), r->from_kmh[k], TOL_TABLE);
        } else {
            /* 0 and the fixed steps: the key is bc_kmh_to_mps(km/h) exactly
             * (conversion.h), so no tolerance */
            assert_true(f->from[k] == bc_kmh_to_mps(r->from_kmh[k]));
        }
        /* docs/etcs.md 2.2, 6 decimals */
        assert_near(f->value[k], r->a_mps2[k], TOL_TABLE);
    }
}

static void basic_decel_matches_every_worked_row(void **state)
{
    (void)state;
    for (size_t i = 0; i < N_ROWS; i++) {
        bc_step_fn f;
        bc_conversion_basic_decel(rows[i].lambda0_pct, &f);
        check_row(&f, &rows[i]);
    }
}

static void v_lim_matches_every_worked_row(void **state)
{
    (void)state;
    for (size_t i = 0; i < N_ROWS; i++) {
        double v_lim_mps = bc_conversion_v_lim_mps(rows[i].lambda0_pct);
        /* docs/etcs.md 2.2, 6 decimals */
        assert_near(bc_mps_to_kmh(v_lim_mps), rows[i].v_lim_kmh, TOL_TABLE);
    }
}

static void emergency_decel_uses_lambda_itself(void **state)
{
    (void)state;
    for (size_t i = 0; i < N_ROWS; i++) {
        bc_step_fn f;
        bc_conversion_emergency_decel(rows[i].lambda0_pct, &f);
        check_row(&f, &rows[i]);
    }
}

/* The rows' lambda0 = 135 entry. */
static const decel_row *row_135(void)
{
    for (size_t i = 0; i < N_ROWS; i++)
        if (rows[i].lambda0_pct == 135.0)
            return &rows[i];
    fail();
    return NULL;
}

static void service_decel_at_or_above_135_is_the_lambda0_135_row(void **state)
{
    (void)state;
    static const double lambdas[] = {135.0, 135.5, 150.0, 200.0, 250.0};
    bc_step_fn ref;
    bc_conversion_basic_decel(135.0, &ref);
    for (size_t i = 0; i < sizeof lambdas / sizeof lambdas[0]; i++) {
        bc_step_fn f;
        bc_conversion_service_decel(lambdas[i], &f);
        check_row(&f, row_135());
        /* min(lambda, 135) feeds the same computation: bit-identical */
        assert_int_equal(f.n, ref.n);
        for (int k = 0; k < f.n; k++) {
            assert_true(f.from[k] == ref.from[k]);
            assert_true(f.value[k] == ref.value[k]);
        }
    }
}

static void service_decel_below_135_uses_lambda(void **state)
{
    (void)state;
    bc_step_fn f;
    bc_conversion_service_decel(100.0, &f);
    check_row(&f, &rows[0]); /* lambda0 = 100 row */
    bc_conversion_service_decel(30.0, &f);
    check_row(&f, &rows[N_ROWS - 1]); /* lambda0 = 30 row */
}

static void service_decel_above_180_kmh_keeps_135_not_lambda(void **state)
{
    (void)state;
    /* docs/etcs.md 12 item 3: the ERA tool's 0.86315 (lambda 150) is wrong; the
     * SRS value is the lambda0 = 135 one, 0.777201 (docs/etcs.md 2.2, 6 decimals) */
    bc_step_fn f;
    bc_conversion_service_decel(150.0, &f);
    assert_near(bc_step_fn_eval(&f, bc_kmh_to_mps(190.0)), 0.777201, TOL_TABLE);
}

/* Value for a speed given in km/h, converted the way a grid speed is. */
static double eval_kmh(const bc_step_fn *f, double v_kmh)
{
    return bc_step_fn_eval(f, bc_kmh_to_mps(v_kmh));
}

static void lambda_100_boundaries_take_the_lower_step(void **state)
{
    (void)state;
    bc_step_fn f;
    bc_conversion_basic_decel(100.0, &f);
    double v_lim = bc_conversion_v_lim_mps(100.0);

    /* docs/etcs.md 0 and 12 items 1-2: V_k < V <= V_k+1; values docs/etcs.md 2.2 */
    assert_near(bc_step_fn_eval(&f, 0.0), 0.826, TOL_TABLE);
    assert_near(bc_step_fn_eval(&f, v_lim), 0.826, TOL_TABLE);
    assert_near(bc_step_fn_eval(&f, nextafter(v_lim, INFINITY)), 0.6171, TOL_TABLE);
    assert_near(eval_kmh(&f, 121.0), 0.6171, TOL_TABLE);

    assert_near(eval_kmh(&f, 150.0), 0.6171, TOL_TABLE);
    assert_near(bc_step_fn_eval(&f, nextafter(bc_kmh_to_mps(150.0), INFINITY)), 0.5915, TOL_TABLE);
    assert_near(eval_kmh(&f, 150.1), 0.5915, TOL_TABLE);

    assert_near(eval_kmh(&f, 180.0), 0.5915, TOL_TABLE);
    assert_near(bc_step_fn_eval(&f, nextafter(bc_kmh_to_mps(180.0), INFINITY)), 0.58173, TOL_TABLE);
    assert_near(eval_kmh(&f, 180.1), 0.58173, TOL_TABLE);
    assert_near(eval_kmh(&f, 200.0), 0.58173, TOL_TABLE); /* open ended */
}

static void lambda_30_boundaries_at_100_and_120_take_the_lower_step(void **state)
{
    (void)state;
    bc_step_fn f;
    bc_conversion_basic_decel(30.0, &f);
    double v_lim = bc_conversion_v_lim_mps(30.0);

    /* docs/etcs.md 0 boundary rule; values docs/etcs.md 2.2 row lambda0 = 30 */
    assert_near(bc_step_fn_eval(&f, v_lim), 0.301, TOL_TABLE);
    assert_near(bc_step_fn_eval(&f, nextafter(v_lim, INFINITY)), 0.24579, TOL_TABLE);
    assert_near(eval_kmh(&f, 100.0), 0.24579, TOL_TABLE);
    assert_near(bc_step_fn_eval(&f, nextafter(bc_kmh_to_mps(100.0), INFINITY)), 0.287485,
                TOL_TABLE);
    assert_near(eval_kmh(&f, 120.0), 0.287485, TOL_TABLE);
    assert_near(bc_step_fn_eval(&f, nextafter(bc_kmh_to_mps(120.0), INFINITY)), 0.217623,
                TOL_TABLE);
}

static void fixed_step_dropped_when_v_lim_reaches_it(void **state)
{
    (void)state;
    /* Rows 100 and 200 of docs/etcs.md 2.2 already drop 100/120 and 150 km/h.
     * Inside 30..250 % V_lim stays below 180 km/h (179.03 at 250 %), so the
     * rule for 180 km/h is exercised with lambda0 = 254 % (outside the
     * applicable range, which basic_decel does not check):
     * V_lim = 16.85 * 254^0.428 = 180.247 km/h (hand calculation). */
    bc_step_fn f;
    bc_conversion_basic_decel(254.0, &f);
    assert_int_equal(f.n, 2);
    assert_true(f.from[1] > bc_kmh_to_mps(180.0));
    /* the V_lim step takes AD_5 (V > max(V_lim, 180)):
     * 3.23e-9*254^3 + 1.66e-6*254^2 + 5.06e-3*254 + 0.0559
     * = 0.05293022 + 0.10709656 + 1.28524 + 0.0559 = 1.50116678
     * (hand calculation, 8 decimals) */
    assert_near(f.value[1], 1.50116678, 5e-9);
}

typedef struct times_row {
    bc_brake_position pos;
    double length_m;
    double t_be_cm0, t_be_cmt, t_bs_cm0, t_bs_cmt, kto;
} times_row;

/* docs/etcs.md 2.3 worked table, every row. It prints 2 to 4 decimals; each value
 * is the exact decimal result of the A.3.8/A.3.9 formula (e.g. 2.30 + 0.17 *
 * 7^2 = 10.63, 1.16 * 22.39 = 25.9724), so 5e-4 s covers the printing. */
static const times_row times_rows[] = {
    {BC_BRAKE_POSITION_PASSENGER_P, 700.0, 10.63, 12.756, 18.40, 22.08, 1.20},
    {BC_BRAKE_POSITION_PASSENGER_P, 600.0, 8.42, 10.104, 15.60, 18.72, 1.20},
    {BC_BRAKE_POSITION_PASSENGER_P, 300.0, 5.02, 6.024, 8.40, 10.08, 1.20},
    {BC_BRAKE_POSITION_FREIGHT_P, 700.0, 10.63, 12.756, 22.39, 26.868, 1.20},
    {BC_BRAKE_POSITION_FREIGHT_P, 1000.0, 18.60, 22.32, 31.70, 38.04, 1.20},
    {BC_BRAKE_POSITION_FREIGHT_G, 700.0, 14.45, 16.762, 22.39, 25.9724, 1.16},
    {BC_BRAKE_POSITION_FREIGHT_G, 300.0, 12.45, 14.442, 14.08, 16.3328, 1.16},
};

#define TOL_TIMES 5e-4

static void check_times(bc_brake_position pos, double length_m, double be_cm0, double bs_cm0,
                        double kto, double tol)
{
    bc_conversion_times t;
    assert_int_equal(bc_conversion_times_compute(pos, length_m, &t), 0);
    assert_near(t.t_be_cm0_s, be_cm0, tol);
    assert_near(t.t_bs_cm0_s, bs_cm0, tol);
    assert_near(t.kto, kto, 1e-12);
    /* cmt = kto * cm0 (A.3.8 / A.3.9) */
    assert_near(t.t_be_cmt_s, kto * be_cm0, tol * kto);
    assert_near(t.t_bs_cmt_s, kto * bs_cm0, tol * kto);
}

static void build_up_times_match_every_worked_row(void **state)
{
    (void)state;
    for (size_t i = 0; i < sizeof times_rows / sizeof times_rows[0]; i++) {
        const times_row *r = &times_rows[i];
        bc_conversion_times t;
        assert_int_equal(bc_conversion_times_compute(r->pos, r->length_m, &t), 0);
        assert_near(t.t_be_cm0_s, r->t_be_cm0, TOL_TIMES);
        assert_near(t.t_be_cmt_s, r->t_be_cmt, TOL_TIMES);
        assert_near(t.t_bs_cm0_s, r->t_bs_cm0, TOL_TIMES);
        assert_near(t.t_bs_cmt_s, r->t_bs_cmt, TOL_TIMES);
        assert_near(t.kto, r->kto, TOL_TIMES);
    }
}

static void reaction_times_follow_the_position(void **state)
{
    (void)state;
    /* docs/etcs.md 2.3 reaction-time table (exact table values) */
    static const struct {
        bc_brake_position pos;
        double eb, sb;
    } cases[] = {
        {BC_BRAKE_POSITION_PASSENGER_P, 1.42, 1.06},
        {BC_BRAKE_POSITION_FREIGHT_P, 2.99, 2.07},
        {BC_BRAKE_POSITION_FREIGHT_G, 9.30, 5.70},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        bc_conversion_times t;
        assert_int_equal(bc_conversion_times_compute(cases[i].pos, 500.0, &t), 0);
        assert_near(t.t_be_react_s, cases[i].eb, 1e-12);
        assert_near(t.t_bs_react_s, cases[i].sb, 1e-12);
    }
}

static void length_used_is_at_least_400_only_where_the_table_says(void **state)
{
    (void)state;
    /* Hand values, docs/etcs.md 2.3 rows (exact decimals, 1e-9 s for double
     * rounding): EB P positions and SB Freight G use max(400, L); the others
     * the real length.
     *   Passenger P 0 m:   EB 2.30 + 0.17*16 = 5.02, SB 3.00
     *   Freight P 0 m:     EB 5.02,                   SB 3.00
     *   Freight G 0 m:     EB 12.00,                  SB 3.00 + 2.77*4 = 14.08
     *   Freight G 400 m:   EB 12.00 + 0.05*16 = 12.80, SB 14.08 */
    check_times(BC_BRAKE_POSITION_PASSENGER_P, 0.0, 5.02, 3.00, 1.20, 1e-9);
    check_times(BC_BRAKE_POSITION_FREIGHT_P, 0.0, 5.02, 3.00, 1.20, 1e-9);
    check_times(BC_BRAKE_POSITION_FREIGHT_G, 0.0, 12.00, 14.08, 1.16, 1e-9);
    check_times(BC_BRAKE_POSITION_FREIGHT_G, 400.0, 12.80, 14.08, 1.16, 1e-9);
}

static void coefficient_row_switches_above_900_m(void **state)
{
    (void)state;
    double above = nextafter(900.0, INFINITY);
    /* Hand values from the docs/etcs.md 2.3 rows, L/100 = 9 (exact decimals;
     * 1e-9 s at 900 m, 1e-6 s just above it for the length's last bit):
     *   <= 900 row: FP EB 2.30 + 0.17*81 = 16.07, SB 3.00 + 2.77*9 = 27.93
     *               FG EB 12.00 + 0.05*81 = 16.05, SB 27.93
     *   >  900 row: EB -0.40 + 1.60*9 + 0.03*81 = 16.43,
     *               SB 10.50 + 0.32*9 + 0.18*81 = 27.96 */
    check_times(BC_BRAKE_POSITION_FREIGHT_P, 900.0, 16.07, 27.93, 1.20, 1e-9);
    check_times(BC_BRAKE_POSITION_FREIGHT_P, above, 16.43, 27.96, 1.20, 1e-6);
    check_times(BC_BRAKE_POSITION_FREIGHT_G, 900.0, 16.05, 27.93, 1.16, 1e-9);
    check_times(BC_BRAKE_POSITION_FREIGHT_G, above, 16.43, 27.96, 1.16, 1e-6);
    /* 1500 m, L/100 = 15: EB -0.40 + 24.00 + 6.75 = 30.35,
     *                     SB 10.50 + 4.80 + 40.50 = 55.80 */
    check_times(BC_BRAKE_POSITION_FREIGHT_P, 1500.0, 30.35, 55.80, 1.20, 1e-9);
    /* Passenger P at its 900 m limit: EB 16.07, SB 3.00 + 1.50*9 + 0.10*81 = 24.60 */
    check_times(BC_BRAKE_POSITION_PASSENGER_P, 900.0, 16.07, 24.60, 1.20, 1e-9);
}

static void times_reject_lengths_outside_the_model_untouched(void **state)
{
    (void)state;
    bc_conversion_times t, before;
    memset(&t, 0x5a, sizeof t);
    before = t;
    /* docs/etcs.md 2.3 / conversion.h: above 900 m passenger P, above 1500 m
     * freight, negative or NaN */
    assert_int_equal(
        bc_conversion_times_compute(BC_BRAKE_POSITION_PASSENGER_P, nextafter(900.0, INFINITY), &t),
        -EDOM);
    assert_int_equal(
        bc_conversion_times_compute(BC_BRAKE_POSITION_FREIGHT_P, nextafter(1500.0, INFINITY), &t),
        -EDOM);
    assert_int_equal(
        bc_conversion_times_compute(BC_BRAKE_POSITION_FREIGHT_G, nextafter(1500.0, INFINITY), &t),
        -EDOM);
    assert_int_equal(bc_conversion_times_compute(BC_BRAKE_POSITION_FREIGHT_G, -1e-9, &t), -EDOM);
    assert_int_equal(bc_conversion_times_compute(BC_BRAKE_POSITION_FREIGHT_P, NAN, &t), -EDOM);
    assert_int_equal(bc_conversion_times_compute((bc_brake_position)7, 500.0, &t), -EDOM);
    assert_memory_equal(&t, &before, sizeof t);
}

static const double kmh200_mps = 200.0 / 3.6;

static void applicable_inside_the_limits(void **state)
{
    (void)state;
    /* docs/etcs.md 2.1: at the limits and just inside them */
    double v = bc_kmh_to_mps(160.0);
    assert_int_equal(bc_conversion_applicable(30.0, BC_BRAKE_POSITION_PASSENGER_P, 700.0, v), 0);
    assert_int_equal(
        bc_conversion_applicable(nextafter(30.0, INFINITY), BC_BRAKE_POSITION_PASSENGER_P, 700, v),
        0);
    assert_int_equal(bc_conversion_applicable(250.0, BC_BRAKE_POSITION_FREIGHT_P, 700.0, v), 0);
    assert_int_equal(
        bc_conversion_applicable(nextafter(250.0, 0.0), BC_BRAKE_POSITION_FREIGHT_P, 700.0, v), 0);
    assert_int_equal(
        bc_conversion_applicable(100.0, BC_BRAKE_POSITION_PASSENGER_P, 700.0, bc_kmh_to_mps(200.0)),
        0);
    assert_int_equal(bc_conversion_applicable(100.0, BC_BRAKE_POSITION_PASSENGER_P, 700.0,
                                              nextafter(kmh200_mps, 0.0)),
                     0);
    assert_int_equal(bc_conversion_applicable(100.0, BC_BRAKE_POSITION_PASSENGER_P, 0.0, 0.0), 0);
    assert_int_equal(bc_conversion_applicable(100.0, BC_BRAKE_POSITION_PASSENGER_P, 900.0, v), 0);
    assert_int_equal(
        bc_conversion_applicable(100.0, BC_BRAKE_POSITION_PASSENGER_P, nextafter(900.0, 0.0), v),
        0);
    assert_int_equal(bc_conversion_applicable(100.0, BC_BRAKE_POSITION_FREIGHT_P, 1500.0, v), 0);
    assert_int_equal(bc_conversion_applicable(100.0, BC_BRAKE_POSITION_FREIGHT_G, 1500.0, v), 0);
    assert_int_equal(
        bc_conversion_applicable(100.0, BC_BRAKE_POSITION_FREIGHT_G, nextafter(1500.0, 0.0), v), 0);
}

static void not_applicable_just_outside_the_limits(void **state)
{
    (void)state;
    /* docs/etcs.md 2.1: just outside each limit, and NaN */
    double v = bc_kmh_to_mps(160.0);
    assert_int_equal(
        bc_conversion_applicable(nextafter(30.0, 0.0), BC_BRAKE_POSITION_PASSENGER_P, 700.0, v),
        -EDOM);
    assert_int_equal(
        bc_conversion_applicable(nextafter(250.0, INFINITY), BC_BRAKE_POSITION_FREIGHT_P, 700.0, v),
        -EDOM);
    assert_int_equal(bc_conversion_applicable(100.0, BC_BRAKE_POSITION_PASSENGER_P, 700.0,
                                              nextafter(kmh200_mps, INFINITY)),
                     -EDOM);
    assert_int_equal(bc_conversion_applicable(100.0, BC_BRAKE_POSITION_PASSENGER_P, 700.0,
                                              nextafter(0.0, -INFINITY)),
                     -EDOM);
    assert_int_equal(bc_conversion_applicable(100.0, BC_BRAKE_POSITION_PASSENGER_P,
                                              nextafter(900.0, INFINITY), v),
                     -EDOM);
    assert_int_equal(bc_conversion_applicable(100.0, BC_BRAKE_POSITION_PASSENGER_P, 1000.0, v),
                     -EDOM);
    assert_int_equal(bc_conversion_applicable(100.0, BC_BRAKE_POSITION_FREIGHT_P,
                                              nextafter(1500.0, INFINITY), v),
                     -EDOM);
    assert_int_equal(bc_conversion_applicable(100.0, BC_BRAKE_POSITION_FREIGHT_G,
                                              nextafter(1500.0, INFINITY), v),
                     -EDOM);
    assert_int_equal(
        bc_conversion_applicable(100.0, BC_BRAKE_POSITION_FREIGHT_G, nextafter(0.0, -INFINITY), v),
        -EDOM);
    assert_int_equal(bc_conversion_applicable(NAN, BC_BRAKE_POSITION_FREIGHT_G, 700.0, v), -EDOM);
    assert_int_equal(bc_conversion_applicable(100.0, BC_BRAKE_POSITION_FREIGHT_G, NAN, v), -EDOM);
    assert_int_equal(bc_conversion_applicable(100.0, BC_BRAKE_POSITION_FREIGHT_G, 700.0, NAN),
                     -EDOM);
    assert_int_equal(bc_conversion_applicable(100.0, (bc_brake_position)3, 700.0, v), -EDOM);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(basic_decel_matches_every_worked_row),
        cmocka_unit_test(v_lim_matches_every_worked_row),
        cmocka_unit_test(emergency_decel_uses_lambda_itself),
        cmocka_unit_test(service_decel_at_or_above_135_is_the_lambda0_135_row),
        cmocka_unit_test(service_decel_below_135_uses_lambda),
        cmocka_unit_test(service_decel_above_180_kmh_keeps_135_not_lambda),
        cmocka_unit_test(lambda_100_boundaries_take_the_lower_step),
        cmocka_unit_test(lambda_30_boundaries_at_100_and_120_take_the_lower_step),
        cmocka_unit_test(fixed_step_dropped_when_v_lim_reaches_it),
        cmocka_unit_test(build_up_times_match_every_worked_row),
        cmocka_unit_test(reaction_times_follow_the_position),
        cmocka_unit_test(length_used_is_at_least_400_only_where_the_table_says),
        cmocka_unit_test(coefficient_row_switches_above_900_m),
        cmocka_unit_test(times_reject_lengths_outside_the_model_untouched),
        cmocka_unit_test(applicable_inside_the_limits),
        cmocka_unit_test(not_applicable_just_outside_the_limits),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
