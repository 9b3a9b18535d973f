/* The KORAIL freight train model (sim-feeds/trains/korail-7600-20flat.json)
 * against its published emergency tests, tests/data/reference/korail-freight.md. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include "bc_assert.h"

#include <math.h>

#include "ref_util.h"

#define KORAIL "sim-feeds/trains/korail-7600-20flat.json"

static double emergency_m(const bc_train *t, bc_friction_bound b, double dt_s)
{
    bc_stop_config c;
    assert_int_equal(bc_stop_config_default(t, &c), 0);
    c.friction = b;
    c.dt_s = dt_s;
    return ref_stop_m(t, &c, 120.0);
}

/* Mean friction, emergency from 120 km/h: within 5 % of the measured mean
 * of ten runs, 754.9 m (reference, "Measured result"). */
static void mean_friction_stop_matches_measured_mean(void **state)
{
    (void)state;
    bc_train *t = ref_load_train(KORAIL, NULL, 0);
    double d = emergency_m(t, BC_FRICTION_MEAN, 0.01);
    print_message("emergency from 120 km/h, mean friction: %.1f m (measured 754.9 m)\n", d);
    assert_near(d, 754.9, 0.05 * 754.9);
    free(t);
}

/* Pessimistic (95 % PI low) to optimistic (PI high) friction spans between
 * 140 and 210 m (the band around the published ~175 m); the CI
 * bounds lie inside, in order. */
static void prediction_interval_span_matches_publication(void **state)
{
    (void)state;
    bc_train *t = ref_load_train(KORAIL, NULL, 0);
    double d[BC_FRICTION_BOUNDS];
    for (int b = 0; b < BC_FRICTION_BOUNDS; b++)
        d[b] = emergency_m(t, (bc_friction_bound)b, 0.01);
    double span = d[BC_FRICTION_PI_LOW] - d[BC_FRICTION_PI_HIGH];
    print_message("PI span %.1f m (%.1f .. %.1f), CI %.1f .. %.1f\n", span, d[BC_FRICTION_PI_HIGH],
                  d[BC_FRICTION_PI_LOW], d[BC_FRICTION_CI_HIGH], d[BC_FRICTION_CI_LOW]);
    assert_true(span >= 140.0 && span <= 210.0);
    assert_true(d[BC_FRICTION_PI_HIGH] < d[BC_FRICTION_CI_HIGH]);
    assert_true(d[BC_FRICTION_CI_HIGH] < d[BC_FRICTION_MEAN]);
    assert_true(d[BC_FRICTION_MEAN] < d[BC_FRICTION_CI_LOW]);
    assert_true(d[BC_FRICTION_CI_LOW] < d[BC_FRICTION_PI_LOW]);
    free(t);
}

/* In a 50-wagon train the 50th wagon engages (reaches 95 % of its cylinder
 * pressure) about 5 s after the first (reference, "Pressures"): the shipped
 * cylinder parameters give 5.0 s; tolerance 0.25 s. The 50-wagon train is
 * the shipped file with the wagon count overridden. */
static void fiftieth_wagon_engages_five_seconds_after_the_first(void **state)
{
    (void)state;
    const char *sets[] = {"vehicles[1].count=50"};
    bc_train *t = ref_load_train(KORAIL, sets, 1);
    assert_int_equal(t->n_vehicles, 51);
    double t95[2];
    const int idx[2] = {1, 50};
    for (int i = 0; i < 2; i++) {
        const bc_vehicle *v = &t->vehicles[idx[i]];
        const bc_cylinder *c = &v->cylinder[BC_BRAKE_EMERGENCY];
        t95[i] = bc_pipe_arrival_s(&t->pipe, v->position_m) +
                 bc_cylinder_delay_at_s(c, v->position_m) +
                 log(20.0) / bc_cylinder_delta_at_per_s(c, v->position_m);
        /* and the cylinder law agrees: 95 % at that time */
        double p = bc_cylinder_pressure_bar(c, 1.0, v->position_m,
                                            t95[i] - bc_pipe_arrival_s(&t->pipe, v->position_m));
        assert_near(p, 0.95 * c->p_max_bar, 1e-9);
    }
    print_message("wagon 1 at 95 %% after %.2f s, wagon 50 after %.2f s\n", t95[0], t95[1]);
    assert_near(t95[1] - t95[0], 5.0, 0.25);
    free(t);
}

/* docs/model.md section 1: 1 ms vs 10 ms within 0.1 % for the long train. */
static void freight_stop_converges_in_dt(void **state)
{
    (void)state;
    bc_train *t = ref_load_train(KORAIL, NULL, 0);
    double d10 = emergency_m(t, BC_FRICTION_MEAN, 0.01);
    double d1 = emergency_m(t, BC_FRICTION_MEAN, 0.001);
    assert_true(fabs(d10 - d1) / d1 < 1e-3);
    free(t);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(mean_friction_stop_matches_measured_mean),
        cmocka_unit_test(prediction_interval_span_matches_publication),
        cmocka_unit_test(fiftieth_wagon_engages_five_seconds_after_the_first),
        cmocka_unit_test(freight_stop_converges_in_dt),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
