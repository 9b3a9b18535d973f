/* The signal time line of a measured run (lib/io/timeline.h): what `bcurve
 * feed` sends every period. Expected values are worked by hand from the
 * rules in timeline.h on runs small enough to check; tolerances 1e-9 (a
 * few roundings of numbers of order 100) unless stated. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include "bc_assert.h"

#include <errno.h>
#include <math.h>
#include <string.h>

#include "io/timeline.h"

#define TOL 1e-9

static void parse_run(const char *text, bc_measured_run *run)
{
    char err[BC_MEASURED_ERR_MAX];
    int rc = bc_measured_run_parse(text, strlen(text), "run.csv", run, err, sizeof err);
    if (rc != 0)
        print_error("%s\n", err);
    assert_int_equal(rc, 0);
}

static void init_ok(bc_timeline *tl, const bc_measured_run *run, const bc_timeline_config *c)
{
    assert_int_equal(bc_timeline_init(tl, run, c), 0);
}

/* v 10 -> 8 -> 6 m/s over 2 s, s_m measured, no acceleration column: the
 * speed and distance interpolate between rows, the acceleration is the
 * speed's slope (-2 m/s^2), the front position starts at start_m. */
static void signals_interpolate_between_rows(void **state)
{
    (void)state;
    bc_measured_run run;
    parse_run("# measured run v1\n"
              "t_s,v_mps,s_m,p_bp_bar,p_bc_bar\n"
              "0,10,0,5,0\n"
              "1,8,9,3.5,2\n"
              "2,6,16,3,3.8\n",
              &run);
    bc_timeline tl;
    init_ok(&tl, &run, &(bc_timeline_config){.start_m = 100.0});
    bc_timeline_signals s = bc_timeline_at(&tl, 0.5);
    assert_near(s.v_mps, 9.0, TOL);
    assert_near(s.a_mps2, -2.0, TOL);
    assert_near(s.front_m, 104.5, TOL); /* 100 + (4.5 - 0) */
    assert_near(s.bp_kpa, 425.0, TOL);  /* 100 * (5 + 3.5) / 2 */
    assert_near(s.bc_kpa, 100.0, TOL);
    assert_int_equal(s.emergency, 0);
    /* default confidence: 1 m + 1 % of the 4.5 m travelled */
    assert_near(s.over_m, 1.045, TOL);
    assert_near(s.under_m, 1.045, TOL);
    s = bc_timeline_at(&tl, 2.0);
    assert_near(s.v_mps, 6.0, TOL);
    assert_near(s.front_m, 116.0, TOL);
    assert_near(s.bc_kpa, 380.0, TOL);
    bc_timeline_free(&tl);
    bc_measured_run_free(&run);
}

/* Without s_m the front position is the exact integral of the piecewise
 * linear speed: 10 t - t^2 on the first segment (4.75 m at 0.5 s, 9 m at
 * 1 s). Without p_bp_bar / p_bc_bar: 500 and 0 kPa. */
static void without_distance_the_speed_is_integrated(void **state)
{
    (void)state;
    bc_measured_run run;
    parse_run("# measured run v1\n"
              "t_s,v_mps\n"
              "0,10\n"
              "1,8\n"
              "2,6\n",
              &run);
    bc_timeline tl;
    init_ok(&tl, &run, &(bc_timeline_config){0});
    assert_near(bc_timeline_at(&tl, 0.5).front_m, 4.75, TOL);
    bc_timeline_signals s = bc_timeline_at(&tl, 1.0);
    assert_near(s.front_m, 9.0, TOL);
    assert_near(s.bp_kpa, BC_TIMELINE_RELEASED_BP_KPA, 0.0);
    assert_near(s.bc_kpa, 0.0, 0.0);
    assert_near(bc_timeline_at(&tl, 2.0).front_m, 16.0, TOL); /* 9 + 7 */
    bc_timeline_free(&tl);
    bc_measured_run_free(&run);
}

/* cruise_s 2: two seconds at v0 from start_m with the brakes released,
 * then the run from start_m + 2 v0; after the last row its state is held
 * with acceleration 0. */
static void cruise_before_and_hold_after_the_run(void **state)
{
    (void)state;
    bc_measured_run run;
    parse_run("# measured run v1\n"
              "t_s,v_mps,s_m,a_mps2,p_bp_bar,emergency\n"
              "10,10,50,-1,3,1\n"
              "11,9,59.5,-1,2,1\n",
              &run);
    bc_timeline tl;
    init_ok(&tl, &run, &(bc_timeline_config){.start_m = 100.0, .cruise_s = 2.0});
    bc_timeline_signals s = bc_timeline_at(&tl, 1.0);
    assert_near(s.v_mps, 10.0, 0.0);
    assert_near(s.a_mps2, 0.0, 0.0);
    assert_near(s.front_m, 110.0, TOL);
    assert_near(s.bp_kpa, BC_TIMELINE_RELEASED_BP_KPA, 0.0);
    assert_int_equal(s.emergency, 0);
    s = bc_timeline_at(&tl, 2.0); /* the run's first row */
    assert_near(s.front_m, 120.0, TOL);
    assert_near(s.a_mps2, -1.0, TOL);
    assert_near(s.bp_kpa, 300.0, TOL);
    assert_int_equal(s.emergency, 1);
    s = bc_timeline_at(&tl, 4.5); /* 1.5 s after the last row */
    assert_near(s.v_mps, 9.0, TOL);
    assert_near(s.a_mps2, 0.0, 0.0);
    assert_near(s.front_m, 129.5, TOL);
    assert_near(s.bp_kpa, 200.0, TOL);
    /* the time line starts over after a rewind */
    bc_timeline_rewind(&tl);
    assert_near(bc_timeline_at(&tl, 0.0).front_m, 100.0, TOL);
    assert_near(bc_timeline_duration_s(&run, 2.0), 2.0 + 1.0 + BC_TIMELINE_HOLD_S, 0.0);
    bc_timeline_free(&tl);
    bc_measured_run_free(&run);
}

/* Empty cells are skipped (the speed interpolates across the gap), the
 * emergency flag is held from the last row at or before t, never
 * interpolated, and a constant confidence replaces the default rule. */
static void gaps_are_skipped_and_emergency_is_held(void **state)
{
    (void)state;
    bc_measured_run run;
    parse_run("# measured run v1\n"
              "t_s,v_mps,emergency\n"
              "0,10,0\n"
              "1,,0\n"
              "2,6,1\n"
              "3,4,\n",
              &run);
    bc_timeline tl;
    init_ok(&tl, &run,
            &(bc_timeline_config){.have_over = 1, .over_m = 7.0, .have_under = 1, .under_m = 3.0});
    bc_timeline_signals s = bc_timeline_at(&tl, 1.0);
    assert_near(s.v_mps, 8.0, TOL); /* 10 -> 6 over 2 s */
    assert_near(s.a_mps2, -2.0, TOL);
    assert_int_equal(s.emergency, 0);
    assert_near(s.over_m, 7.0, 0.0);
    assert_near(s.under_m, 3.0, 0.0);
    assert_int_equal(bc_timeline_at(&tl, 1.99).emergency, 0);
    assert_int_equal(bc_timeline_at(&tl, 2.0).emergency, 1);
    assert_int_equal(bc_timeline_at(&tl, 3.0).emergency, 1); /* empty: the last one held */
    bc_timeline_free(&tl);
    bc_measured_run_free(&run);
}

/* Periods from integer microseconds: 3.05 s at 20 ms is 152 whole periods
 * after the first (3.04 s), 153 in all; an exact multiple ends on one. */
static void periods_cover_the_duration(void **state)
{
    (void)state;
    assert_int_equal(bc_timeline_periods(3.05, 20000), 153);
    assert_int_equal(bc_timeline_periods(3.0, 20000), 151);
    assert_int_equal(bc_timeline_periods(0.0, 20000), 1);
}

/* Refusals: no speed in any row, no rows, a negative cruise, NULL. The
 * time line is left cleared (freeing it is safe). */
static void bad_runs_and_configurations_are_refused(void **state)
{
    (void)state;
    bc_measured_run run;
    bc_timeline tl;
    const bc_timeline_config c = {0};
    parse_run("# measured run v1\nt_s,v_mps,s_m\n0,,0\n1,,5\n", &run);
    assert_int_equal(bc_timeline_init(&tl, &run, &c), -ENODATA);
    assert_null(tl.v.t);
    bc_timeline_free(&tl);
    bc_measured_run_free(&run);
    parse_run("# measured run v1\nt_s,v_mps\n", &run);
    assert_int_equal(bc_timeline_init(&tl, &run, &c), -EINVAL);
    bc_measured_run_free(&run);
    parse_run("# measured run v1\nt_s,v_mps\n0,1\n", &run);
    assert_int_equal(bc_timeline_init(&tl, &run, &(bc_timeline_config){.cruise_s = -1.0}), -EINVAL);
    assert_int_equal(bc_timeline_init(&tl, &run, &(bc_timeline_config){.cruise_s = NAN}), -EINVAL);
    assert_int_equal(bc_timeline_init(&tl, NULL, &c), -EINVAL);
    assert_int_equal(bc_timeline_init(&tl, &run, NULL), -EINVAL);
    assert_int_equal(bc_timeline_init(NULL, &run, &c), -EINVAL);
    bc_measured_run_free(&run);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(signals_interpolate_between_rows),
        cmocka_unit_test(without_distance_the_speed_is_integrated),
        cmocka_unit_test(cruise_before_and_hold_after_the_run),
        cmocka_unit_test(gaps_are_skipped_and_emergency_is_held),
        cmocka_unit_test(periods_cover_the_duration),
        cmocka_unit_test(bad_runs_and_configurations_are_refused),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
