/* Brake pipe: command propagation and the pipe-to-cylinder mapping
 * (docs/model.md section 3). */
#include "physics/pipe.h"

#include <errno.h>
#include <math.h>
#include <string.h>

static const char *const mode_names[BC_BRAKE_MODES] = {"service", "emergency"};

int bc_brake_mode_from_name(const char *name, bc_brake_mode *ret)
{
    for (int m = 0; m < BC_BRAKE_MODES; m++) {
        if (strcmp(name, mode_names[m]) == 0) {
            *ret = (bc_brake_mode)m;
            return 0;
        }
    }
    return -EINVAL;
}

const char *bc_brake_mode_name(bc_brake_mode m)
{
    return (m >= 0 && m < BC_BRAKE_MODES) ? mode_names[m] : "?";
}

bc_pipe bc_pipe_default(void)
{
    bc_pipe p = {
        .propagation_mps = 250.0,
        .running_bar = 5.0,
        .full_service_bar = 3.5,
        .valve_delay_s = 0.0,
        .vent_tau_s = 0.5,
    };
    return p;
}

double bc_pipe_arrival_s(const bc_pipe *p, double distance_m)
{
    return p->valve_delay_s + distance_m / p->propagation_mps;
}

double bc_pipe_target_bar(const bc_pipe *p, bc_brake_mode mode, double demand)
{
    if (mode == BC_BRAKE_EMERGENCY)
        return 0.0;
    double d = fmin(fmax(demand, 0.0), 1.0);
    return p->running_bar - d * (p->running_bar - p->full_service_bar);
}

double bc_pipe_cylinder_fraction(const bc_pipe *p, double p_bp_bar)
{
    double x = (p->running_bar - p_bp_bar) / (p->running_bar - p->full_service_bar);
    return fmin(fmax(x, 0.0), 1.0);
}

double bc_pipe_pressure_bar(const bc_pipe *p, bc_brake_mode mode, double demand, double dt_s)
{
    if (dt_s <= 0.0)
        return p->running_bar;
    double target = bc_pipe_target_bar(p, mode, demand);
    return target + (p->running_bar - target) * exp(-dt_s / p->vent_tau_s);
}
