/* Brake-cylinder pressure build-up models and EN 14531-1 response times
 * (docs/model.md section 3). */
#include "physics/cylinder.h"

#include <errno.h>
#include <math.h>

double bc_smoothstep5(double x)
{
    if (x <= 0.0)
        return 0.0;
    if (x >= 1.0)
        return 1.0;
    return x * x * x * (10.0 + x * (-15.0 + 6.0 * x));
}

double bc_cylinder_delay_at_s(const bc_cylinder *c, double distance_m)
{
    return c->delay_s + c->delay_s_per_m * distance_m;
}

double bc_cylinder_delta_at_per_s(const bc_cylinder *c, double distance_m)
{
    double d = c->delta_per_s + c->delta_per_s_per_m * distance_m;
    return fmax(d, 0.01 * c->delta_per_s);
}

double bc_cylinder_pressure_bar(const bc_cylinder *c, double x, double distance_m, double t_s)
{
    if (t_s <= 0.0 || x <= 0.0)
        return 0.0;
    double p_max = c->p_max_bar * x;
    switch (c->model) {
    case BC_CYLINDER_SMOOTHSTEP:
        return p_max * bc_smoothstep5((t_s - c->t_start_s) / (c->t_end_s - c->t_start_s));
    case BC_CYLINDER_EXPONENTIAL: {
        double t = t_s - bc_cylinder_delay_at_s(c, distance_m);
        if (t <= 0.0)
            return 0.0;
        return p_max * -expm1(-bc_cylinder_delta_at_per_s(c, distance_m) * t);
    }
    case BC_CYLINDER_TWO_STAGE: {
        double t = t_s - c->delay_s;
        if (t <= 0.0)
            return 0.0;
        double p1 = fmin(c->stage1_bar * x, p_max);
        if (t < c->stage1_s)
            return p1 * t / c->stage1_s;
        return fmin(p1 + c->ramp_bar_per_s * x * (t - c->stage1_s), p_max);
    }
    }
    return 0.0;
}

/* First time the sampled curve reaches `level`, interpolated linearly
 * between samples; -1 if never. */
static double crossing_s(const double *f, int n, double dt_s, double level)
{
    if (f[0] >= level)
        return 0.0;
    for (int j = 1; j < n; j++) {
        if (f[j] >= level) {
            double frac = (level - f[j - 1]) / (f[j] - f[j - 1]);
            return ((double)(j - 1) + frac) * dt_s;
        }
    }
    return -1.0;
}

/* EN 14531-1: t_a from the command to 10 % of the final brake force, t_ae
 * from 10 % to 95 %, t_e = t_a + t_ae / 2. */
int bc_response_times(const double *f, int n, double dt_s, double *ret_t_a_s, double *ret_t_ae_s,
                      double *ret_t_e_s)
{
    if (n < 2 || !(dt_s > 0.0))
        return -EINVAL;
    double final = f[n - 1];
    if (!(final > 0.0))
        return -EINVAL;
    double t10 = crossing_s(f, n, dt_s, 0.10 * final);
    double t95 = crossing_s(f, n, dt_s, 0.95 * final);
    if (t10 < 0.0 || t95 < 0.0)
        return -EINVAL;
    *ret_t_a_s = t10;
    *ret_t_ae_s = t95 - t10;
    *ret_t_e_s = t10 + (t95 - t10) / 2.0;
    return 0;
}
