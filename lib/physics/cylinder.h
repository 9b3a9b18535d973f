/* Brake-cylinder pressure build-up (docs/model.md section 3). Times are measured
 * from the instant the command reaches the vehicle (bc_pipe_arrival_s). */
#ifndef BC_PHYSICS_CYLINDER_H
#define BC_PHYSICS_CYLINDER_H

typedef enum {
    /* p = p_max x Y(t), Y the fifth-order smooth step from t_start_s to t_end_s */
    BC_CYLINDER_SMOOTHSTEP = 0,
    /* p = p_max x (1 - exp(-delta (t - delay))), delay and delta linear in the
     * vehicle's distance from the front (position-dependent start and rate) */
    BC_CYLINDER_EXPONENTIAL,
    /* locomotive direct brake: a fast first stage to stage1_bar reached
     * stage1_s after the delay (linear), then a linear ramp at ramp_bar_per_s
     * to p_max */
    BC_CYLINDER_TWO_STAGE,
} bc_cylinder_model;

typedef struct bc_cylinder {
    bc_cylinder_model model;
    double p_max_bar;         /* pressure at full command (x = 1) */
    double t_start_s;         /* smoothstep */
    double t_end_s;           /* smoothstep */
    double delay_s;           /* exponential, two-stage: dead time at the front */
    double delay_s_per_m;     /* exponential: extra dead time per m from the front */
    double delta_per_s;       /* exponential: rate at the front */
    double delta_per_s_per_m; /* exponential: change of rate per m from the front */
    double stage1_bar;        /* two-stage */
    double stage1_s;          /* two-stage */
    double ramp_bar_per_s;    /* two-stage */
} bc_cylinder;

/* Y(x) = 10x^3 - 15x^4 + 6x^5 on [0, 1], 0 below, 1 above. */
double bc_smoothstep5(double x);

/* Cylinder pressure [bar] t_s after the command reached the vehicle, for
 * a command fraction x in [0, 1] (the stage-1 and ramp of the two-stage
 * model scale with x too), at distance_m from the front. 0 for t_s <= 0. */
double bc_cylinder_pressure_bar(const bc_cylinder *c, double x, double distance_m, double t_s);

/* Exponential model's effective delay and rate at a distance (rate clamped to
 * at least 1 % of the front rate so a long train cannot get a zero rate). */
double bc_cylinder_delay_at_s(const bc_cylinder *c, double distance_m);
double bc_cylinder_delta_at_per_s(const bc_cylinder *c, double distance_m);

/* EN 14531-1 response times from a sampled brake-force (or pressure) build-up
 * f[0..n-1] at step dt_s from the command: t_a to 10 % of the final value,
 * t_ae from 10 % to 95 %, equivalent response time t_e = t_a + t_ae / 2.
 * Returns 0 or -EINVAL (n < 2, final value not positive, 95 % never reached). */
int bc_response_times(const double *f, int n, double dt_s, double *ret_t_a_s, double *ret_t_ae_s,
                      double *ret_t_e_s);

#endif
