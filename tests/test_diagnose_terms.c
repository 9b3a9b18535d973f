/* The generic correction terms a diagnosis can add to a train file
 * (physics/effects.h, docs/train-file.md "effects"): the Davis correction
 * of running_resistance, friction_speed_shape and adhesion_speed_shape, as
 * terms of the simulator and keys of the train file. Checked against terms
 * they must equal exactly (same arithmetic: tolerance 1e-9 m of rounding)
 * on the ADE 19 railcar (sim-feeds/trains/ade19.json). */
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <setjmp.h>
#include <cmocka.h>

#include "bc_assert.h"
#include "diagnose/dgrun.h"
#include <jansson.h>

#include "io/train_file.h"
#include "physics/integrate.h"

#define ADE19 BC_SOURCE_DIR "/sim-feeds/trains/ade19.json"

static double stop_m(const bc_train *t, bc_brake_mode mode, double v0_kmh, int *ret_adh)
{
    bc_stop_config cfg;
    assert_int_equal(bc_stop_config_default(t, &cfg), 0);
    cfg.mode = mode;
    cfg.demand = 1.0;
    bc_stop_result r;
    assert_int_equal(bc_stop_simulate(t, &cfg, v0_kmh / 3.6, NULL, NULL, &r), 0);
    if (ret_adh)
        *ret_adh = r.adhesion_limited;
    return r.stop_distance_m;
}

static void read_train(const char **set, size_t n, bc_train *t)
{
    char err[512];
    int rc = bc_train_file_read(ADE19, set, n, t, err, sizeof err);
    if (rc < 0)
        print_error("%s\n", err);
    assert_int_equal(rc, 0);
}

/* A shape of -0.1 at every knot is the constant friction loss 0.1:
 * friction_fade's stops from 30 to 120 km/h, within 1e-9 m. */
static void expect_flat_shape_is_a_fade(const bc_train *flat)
{
    static bc_train faded;
    const char *f[] = {"effects.friction_fade.loss=0.1"};
    read_train(f, 1, &faded);
    for (double v0 = 30; v0 <= 120; v0 += 30)
        assert_near(stop_m(flat, BC_BRAKE_EMERGENCY, v0, NULL),
                    stop_m(&faded, BC_BRAKE_EMERGENCY, v0, NULL), 1e-9);
}

static void davis_correction_is_running_resistance(void **state)
{
    (void)state;
    static bc_train base, fx;
    read_train(NULL, 0, &base);
    const char *set[] = {"effects.running_resistance.delta_a_n=800",
                         "effects.running_resistance.delta_b_n_per_mps=20",
                         "effects.running_resistance.delta_c_n_per_mps2=3"};
    read_train(set, 3, &fx);
    bc_davis d0 = bc_train_davis(&base), d1 = bc_train_davis(&fx);
    assert_near(d1.a_n - d0.a_n, 800.0, 1e-9);
    assert_near(d1.b_n_per_mps - d0.b_n_per_mps, 20.0, 1e-9);
    assert_near(d1.c_n_per_mps2 - d0.c_n_per_mps2, 3.0, 1e-9);
    /* more resistance: a shorter stop, and the coasting slows more */
    assert_true(stop_m(&fx, BC_BRAKE_EMERGENCY, 100, NULL) <
                stop_m(&base, BC_BRAKE_EMERGENCY, 100, NULL) - 0.5);
    double v = 25.0, extra = 800.0 + 20.0 * v + 3.0 * v * v;
    assert_near(bc_dg_coast_accel_mps2(&fx, v) - bc_dg_coast_accel_mps2(&base, v),
                -extra / base.equivalent_mass_kg, 1e-12);
}

static void a_flat_friction_shape_is_a_constant_friction_loss(void **state)
{
    (void)state;
    static bc_train shaped, faded;
    const char *s[9];
    char buf[9][64];
    for (int k = 0; k < 9; k++) {
        snprintf(buf[k], sizeof buf[k], "effects.friction_speed_shape.d_%d_kmh=-0.1", 20 * k);
        s[k] = buf[k];
    }
    read_train(s, 9, &shaped);
    const char *f[] = {"effects.friction_fade.loss=0.1"};
    read_train(f, 1, &faded);
    for (double v0 = 30; v0 <= 120; v0 += 30) {
        double a = stop_m(&shaped, BC_BRAKE_EMERGENCY, v0, NULL);
        double b = stop_m(&faded, BC_BRAKE_EMERGENCY, v0, NULL);
        assert_near(a, b, 1e-9);
    }
}

static void a_friction_shape_acts_at_its_speeds_only(void **state)
{
    (void)state;
    static bc_train base, hi;
    read_train(NULL, 0, &base);
    /* 20 % less friction at and above 100 km/h, none below 80 km/h */
    const char *s[] = {"effects.friction_speed_shape.d_100_kmh=-0.2",
                       "effects.friction_speed_shape.d_120_kmh=-0.2",
                       "effects.friction_speed_shape.d_140_kmh=-0.2",
                       "effects.friction_speed_shape.d_160_kmh=-0.2"};
    read_train(s, 4, &hi);
    assert_near(stop_m(&hi, BC_BRAKE_EMERGENCY, 70, NULL),
                stop_m(&base, BC_BRAKE_EMERGENCY, 70, NULL), 1e-9);
    assert_true(stop_m(&hi, BC_BRAKE_EMERGENCY, 120, NULL) >
                stop_m(&base, BC_BRAKE_EMERGENCY, 120, NULL) + 5.0);
    bc_effects e;
    memset(&e, 0, sizeof e);
    e.friction_shape[3] = -0.1; /* 60 km/h */
    e.friction_shape[4] = 0.1;  /* 80 km/h */
    assert_near(bc_effects_shape_factor(e.friction_shape, 70 / 3.6), 1.0, 1e-12);
    assert_near(bc_effects_shape_factor(e.friction_shape, 65 / 3.6), 0.95, 1e-12);
    assert_near(bc_effects_shape_factor(e.friction_shape, 300 / 3.6), 1.0, 1e-12);
}

static void an_adhesion_shape_lowers_the_adhesion_limit(void **state)
{
    (void)state;
    static bc_train base, low;
    read_train(NULL, 0, &base);
    const char *s[9];
    char buf[9][64];
    for (int k = 0; k < 9; k++) {
        snprintf(buf[k], sizeof buf[k], "effects.adhesion_speed_shape.d_%d_kmh=-0.75", 20 * k);
        s[k] = buf[k];
    }
    read_train(s, 9, &low);
    int adh0, adh1;
    double d0 = stop_m(&base, BC_BRAKE_EMERGENCY, 80, &adh0);
    double d1 = stop_m(&low, BC_BRAKE_EMERGENCY, 80, &adh1);
    assert_false(adh0);
    assert_true(adh1);
    assert_true(d1 > d0 + 10.0);
}

/* friction_pressure_shape: flat, it is a constant friction loss; held
 * at zero up to 2 bar and negative above, it acts on an emergency stop
 * (3.8 bar) and not on a service stop held below 2 bar. */
static void a_pressure_shape_acts_at_its_pressures_only(void **state)
{
    (void)state;
    static bc_train base, flat, hi;
    read_train(NULL, 0, &base);
    static const char *const pk[9] = {"0", "0_5", "1", "1_5", "2", "2_5", "3", "3_5", "4"};
    const char *s[9];
    char buf[9][80];
    for (int k = 0; k < 9; k++) {
        snprintf(buf[k], sizeof buf[k], "effects.friction_pressure_shape.d_%s_bar=-0.1", pk[k]);
        s[k] = buf[k];
    }
    read_train(s, 9, &flat);
    expect_flat_shape_is_a_fade(&flat);
    const char *h[] = {"effects.friction_pressure_shape.d_2_5_bar=-0.1",
                       "effects.friction_pressure_shape.d_3_bar=-0.2",
                       "effects.friction_pressure_shape.d_3_5_bar=-0.2",
                       "effects.friction_pressure_shape.d_4_bar=-0.2"};
    read_train(h, 4, &hi);
    assert_true(stop_m(&hi, BC_BRAKE_EMERGENCY, 80, NULL) >
                stop_m(&base, BC_BRAKE_EMERGENCY, 80, NULL) + 5.0);
    /* a service stop of demand 0.4 stays below 2 bar: untouched */
    bc_stop_config cfg;
    assert_int_equal(bc_stop_config_default(&base, &cfg), 0);
    cfg.mode = BC_BRAKE_SERVICE;
    cfg.demand = 0.4;
    bc_stop_result a, b;
    assert_int_equal(bc_stop_simulate(&base, &cfg, 60 / 3.6, NULL, NULL, &a), 0);
    assert_int_equal(bc_stop_simulate(&hi, &cfg, 60 / 3.6, NULL, NULL, &b), 0);
    assert_near(a.stop_distance_m, b.stop_distance_m, 1e-9);
    /* the train file writes what it read */
    json_t *o = bc_train_file_effects_json(&hi.effects);
    json_t *e = json_object_get(o, "friction_pressure_shape");
    assert_non_null(e);
    assert_near(json_real_value(json_object_get(e, "d_3_bar")), -0.2, 1e-12);
    json_decref(o);
}

/* friction_energy_shape: over the kinetic energy dissipated per kg,
 * (v0^2 - v^2) / 2, knots every 100 J/kg: a stop from 40 km/h (62 J/kg)
 * does not reach a shape that starts at 100 J/kg, one from 100 km/h
 * (386 J/kg) does; flat, it is a constant friction loss. */
static void an_energy_shape_fades_with_the_dissipated_energy(void **state)
{
    (void)state;
    static bc_train base, flat, late;
    read_train(NULL, 0, &base);
    const char *s[9];
    char buf[9][80];
    for (int k = 0; k < 9; k++) {
        snprintf(buf[k], sizeof buf[k], "effects.friction_energy_shape.d_%d_j_per_kg=-0.1",
                 100 * k);
        s[k] = buf[k];
    }
    read_train(s, 9, &flat);
    expect_flat_shape_is_a_fade(&flat);
    const char *l[] = {"effects.friction_energy_shape.d_200_j_per_kg=-0.2",
                       "effects.friction_energy_shape.d_300_j_per_kg=-0.3",
                       "effects.friction_energy_shape.d_400_j_per_kg=-0.3",
                       "effects.friction_energy_shape.d_500_j_per_kg=-0.3",
                       "effects.friction_energy_shape.d_600_j_per_kg=-0.3",
                       "effects.friction_energy_shape.d_700_j_per_kg=-0.3",
                       "effects.friction_energy_shape.d_800_j_per_kg=-0.3"};
    read_train(l, 7, &late);
    assert_near(stop_m(&late, BC_BRAKE_EMERGENCY, 40, NULL),
                stop_m(&base, BC_BRAKE_EMERGENCY, 40, NULL), 1e-9);
    assert_true(stop_m(&late, BC_BRAKE_EMERGENCY, 100, NULL) >
                stop_m(&base, BC_BRAKE_EMERGENCY, 100, NULL) + 5.0);
    bc_effects e;
    memset(&e, 0, sizeof e);
    e.friction_energy_shape[1] = -0.2;
    assert_near(bc_effects_knot_factor(e.friction_energy_shape, 150.0 / 100.0), 0.9, 1e-12);
    assert_near(bc_effects_knot_factor(e.friction_energy_shape, 5000.0 / 100.0), 1.0, 1e-12);
}

static void train_file_rejects_a_shape_out_of_range(void **state)
{
    (void)state;
    static bc_train t;
    char err[512];
    const char *bad[] = {"effects.friction_speed_shape.d_40_kmh=-0.9"};
    assert_true(bc_train_file_read(ADE19, bad, 1, &t, err, sizeof err) < 0);
    assert_non_null(strstr(err, "effects.friction_speed_shape.d_40_kmh"));
    const char *bad_p[] = {"effects.friction_pressure_shape.d_2_bar=2.5"};
    assert_true(bc_train_file_read(ADE19, bad_p, 1, &t, err, sizeof err) < 0);
    assert_non_null(strstr(err, "effects.friction_pressure_shape.d_2_bar"));
    const char *unknown[] = {"effects.adhesion_speed_shape.d_50_kmh=0.1"};
    assert_true(bc_train_file_read(ADE19, unknown, 1, &t, err, sizeof err) < 0);
    assert_non_null(strstr(err, "d_50_kmh"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(davis_correction_is_running_resistance),
        cmocka_unit_test(a_flat_friction_shape_is_a_constant_friction_loss),
        cmocka_unit_test(a_friction_shape_acts_at_its_speeds_only),
        cmocka_unit_test(an_adhesion_shape_lowers_the_adhesion_limit),
        cmocka_unit_test(a_pressure_shape_acts_at_its_pressures_only),
        cmocka_unit_test(an_energy_shape_fades_with_the_dissipated_energy),
        cmocka_unit_test(train_file_rejects_a_shape_out_of_range),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
