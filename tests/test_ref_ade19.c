/* The ADE 19 railcar model (sim-feeds/trains/ade19.json) against its
 * published braking tests, tests/data/reference/ade19-railcar.md. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include "bc_assert.h"

#include <math.h>

#include "ref_util.h"

#define ADE19 "sim-feeds/trains/ade19.json"

static double stop_m(bc_brake_mode mode, double v0_kmh)
{
    bc_train *t = ref_load_train(ADE19, NULL, 0);
    bc_stop_config c;
    assert_int_equal(bc_stop_config_default(t, &c), 0);
    c.mode = mode;
    double d = ref_stop_m(t, &c, v0_kmh);
    free(t);
    return d;
}

typedef struct run {
    double v0_kmh, measured_m, tolerance_m;
} run;

/* Service runs 1, 3, 4 from about 50 km/h within 3 m, service run 1 from
 * 60 km/h within 4 m (the acceptance; measured distances from the
 * reference's tables). Runs 2 of both series are disturbed (speed rose at
 * the start) and run 3 from 60 km/h had an irregular event: not used. */
static void service_runs_match_measured_distances(void **state)
{
    (void)state;
    const run runs[] = {
        {50.3, 90.3, 3.0},  /* 50 km/h series, test 1 */
        {51.3, 96.1, 3.0},  /* test 3 */
        {52.9, 100.3, 3.0}, /* test 4 */
        {62.2, 141.1, 4.0}, /* 60 km/h series, test 1 */
    };
    for (size_t i = 0; i < sizeof runs / sizeof runs[0]; i++) {
        double d = stop_m(BC_BRAKE_SERVICE, runs[i].v0_kmh);
        print_message("service from %.1f km/h: simulated %.2f m, measured %.1f m\n", runs[i].v0_kmh,
                      d, runs[i].measured_m);
        assert_near(d, runs[i].measured_m, runs[i].tolerance_m);
    }
}

/* Emergency run 1 (cold shoes) within 2 m. */
static void emergency_run_1_matches_measured_distance(void **state)
{
    (void)state;
    double d = stop_m(BC_BRAKE_EMERGENCY, 52.7);
    print_message("emergency from 52.7 km/h: simulated %.2f m, measured 91.0 m\n", d);
    assert_near(d, 91.0, 2.0);
}

/* Emergency runs 2-4 were made right after run 1, with hotter shoes: the
 * nominal model (s_mu = 1) must fall short of them, each by more than 4 m
 * (the simulated-minus-measured gap is 4.7, 6.9 and 8.5 m). This is the
 * friction gap that `bcurve diagnose` is meant to find. */
static void hot_shoe_emergency_runs_are_under_predicted(void **state)
{
    (void)state;
    const run runs[] = {{53.5, 100.0, 0}, {53.8, 103.3, 0}, {52.7, 101.0, 0}};
    for (size_t i = 0; i < 3; i++) {
        double d = stop_m(BC_BRAKE_EMERGENCY, runs[i].v0_kmh);
        print_message("hot emergency from %.1f km/h: simulated %.2f m, measured %.1f m\n",
                      runs[i].v0_kmh, d, runs[i].measured_m);
        assert_true(runs[i].measured_m - d > 4.0);
    }
}

typedef struct first_accel {
    double a_mps2;
    int seen;
} first_accel;

static int keep_first(void *user, const bc_trace_sample *s)
{
    first_accel *f = user;
    if (!f->seen) {
        f->a_mps2 = s->a_mps2;
        f->seen = 1;
    }
    return 0;
}

/* Coasting from 50 km/h: the simulated deceleration (brakes off: gain
 * scaled to 0) within 0.005 m/s^2 of the measured -0.054 (reference,
 * coasting runs). Hand value: (1095 + 1.8 x 13.89 + 2.44 x 13.89^2) N /
 * (31900 kg x 1.00178) = 0.0498 m/s^2. */
static void coasting_deceleration_matches_measurement(void **state)
{
    (void)state;
    bc_train *t = ref_load_train(ADE19, NULL, 0);
    bc_stop_config c;
    assert_int_equal(bc_stop_config_default(t, &c), 0);
    c.scale_brake_gain = 0.0;
    c.t_max_s = 2000.0;
    first_accel f = {0, 0};
    bc_stop_result r;
    assert_int_equal(bc_stop_simulate(t, &c, bc_kmh_to_mps(50.0), keep_first, &f, &r), 0);
    assert_true(f.seen);
    assert_near(f.a_mps2, -0.0498, 0.0001);
    assert_near(f.a_mps2, -0.054, 0.005);
    free(t);
}

/* docs/model.md section 1 on the shipped file: 1 ms vs 10 ms within 0.1 %. */
static void shipped_railcar_converges_in_dt(void **state)
{
    (void)state;
    bc_train *t = ref_load_train(ADE19, NULL, 0);
    for (int m = 0; m < BC_BRAKE_MODES; m++) {
        bc_stop_config c;
        assert_int_equal(bc_stop_config_default(t, &c), 0);
        c.mode = (bc_brake_mode)m;
        double d10 = ref_stop_m(t, &c, 52.7);
        c.dt_s = 0.001;
        double d1 = ref_stop_m(t, &c, 52.7);
        assert_true(fabs(d10 - d1) / d1 < 1e-3);
    }
    free(t);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(service_runs_match_measured_distances),
        cmocka_unit_test(emergency_run_1_matches_measured_distance),
        cmocka_unit_test(hot_shoe_emergency_runs_are_under_predicted),
        cmocka_unit_test(coasting_deceleration_matches_measurement),
        cmocka_unit_test(shipped_railcar_converges_in_dt),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
