/* Brake pipe (lib/physics/pipe.c): propagation and the pipe-to-cylinder
 * mapping of docs/model.md section 3. Hand-computed expectations. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include "bc_assert.h"

#include <errno.h>
#include <math.h>

#include "physics/pipe.h"

static void defaults_are_the_uic_pressures(void **state)
{
    (void)state;
    bc_pipe p = bc_pipe_default();
    assert_near(p.propagation_mps, 250.0, 0.0);
    assert_near(p.running_bar, 5.0, 0.0);
    assert_near(p.full_service_bar, 3.5, 0.0);
}

/* t_r,k = t_valve + L_k / c: 500 m at 250 m/s plus a 0.3 s valve = 2.3 s. */
static void command_travels_at_propagation_speed(void **state)
{
    (void)state;
    bc_pipe p = bc_pipe_default();
    p.valve_delay_s = 0.3;
    assert_near(bc_pipe_arrival_s(&p, 500.0), 2.3, 1e-12);
    assert_near(bc_pipe_arrival_s(&p, 0.0), 0.3, 1e-12);
}

/* x = clamp((5 - p_bp)/(5 - 3.5), 0, 1); service demand d aims at
 * 5 - 1.5 d, so x = d; emergency vents to 0, x = 1. */
static void pipe_drop_maps_to_cylinder_fraction(void **state)
{
    (void)state;
    bc_pipe p = bc_pipe_default();
    assert_near(bc_pipe_target_bar(&p, BC_BRAKE_SERVICE, 1.0), 3.5, 1e-12);
    assert_near(bc_pipe_target_bar(&p, BC_BRAKE_SERVICE, 0.4), 4.4, 1e-12);
    assert_near(bc_pipe_target_bar(&p, BC_BRAKE_EMERGENCY, 0.4), 0.0, 0.0);
    assert_near(bc_pipe_cylinder_fraction(&p, 4.4), 0.4, 1e-12);
    assert_near(bc_pipe_cylinder_fraction(&p, 0.0), 1.0, 0.0);
    assert_near(bc_pipe_cylinder_fraction(&p, 5.2), 0.0, 0.0);
}

/* Exponential vent: after one time constant 5 - (5 - 3.5)(1 - 1/e). */
static void pipe_pressure_falls_towards_target(void **state)
{
    (void)state;
    bc_pipe p = bc_pipe_default();
    assert_near(bc_pipe_pressure_bar(&p, BC_BRAKE_SERVICE, 1.0, 0.0), 5.0, 0.0);
    assert_near(bc_pipe_pressure_bar(&p, BC_BRAKE_SERVICE, 1.0, p.vent_tau_s),
                3.5 + 1.5 * exp(-1.0), 1e-12);
    assert_near(bc_pipe_pressure_bar(&p, BC_BRAKE_EMERGENCY, 1.0, 100.0), 0.0, 1e-12);
}

static void brake_mode_names_round_trip(void **state)
{
    (void)state;
    bc_brake_mode m;
    assert_int_equal(bc_brake_mode_from_name("service", &m), 0);
    assert_int_equal(m, BC_BRAKE_SERVICE);
    assert_int_equal(bc_brake_mode_from_name("emergency", &m), 0);
    assert_string_equal(bc_brake_mode_name(m), "emergency");
    assert_int_equal(bc_brake_mode_from_name("Emergency", &m), -EINVAL);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(defaults_are_the_uic_pressures),
        cmocka_unit_test(command_travels_at_propagation_speed),
        cmocka_unit_test(pipe_drop_maps_to_cylinder_fraction),
        cmocka_unit_test(pipe_pressure_falls_towards_target),
        cmocka_unit_test(brake_mode_names_round_trip),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
