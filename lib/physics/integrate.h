/* One stop of one train: EN 14531 fixed-step integration (docs/model.md section 1).
 *
 *   M_e dv/dt = -(F_b(t, v) + R(v) + M g i/1000 + F_curve)
 *   v[j+1] = v[j] - a[j] dt,  s[j+1] = s[j] + v[j] dt - a[j] dt^2 / 2,
 *   a[j+1] from the state at step j+1; the last step is cut so that v = 0.
 *
 * A stop plan precomputes what does not depend on the speed (every vehicle's
 * cylinder pressure and the pressure part of its friction, per step) for one
 * train, brake mode, demand and dt, so that many stops from different speeds
 * cost only the speed-dependent work. Stops whose adhesion limit can bind run
 * the per-vehicle kernel; the others a grouped kernel with a handful of
 * operations per step. Both give the same result (tested). */
#ifndef BC_PHYSICS_INTEGRATE_H
#define BC_PHYSICS_INTEGRATE_H

#include "physics/train.h"

typedef struct bc_stop_config {
    bc_brake_mode mode;
    double demand;              /* service: 0 < demand <= 1; emergency: ignored (1) */
    double grad_permille;       /* positive uphill */
    double curve_radius_m;      /* 0: straight */
    bc_adhesion adhesion;       /* limit used; model NONE disables it */
    bc_friction_bound friction; /* which value of statistical friction laws */
    double confidence;          /* for CI/PI bounds, 0 < c < 1 */
    double scale_brake_gain;    /* multiplies every vehicle's gain */
    double scale_friction;      /* multiplies every shoe friction */
    double dt_s;                /* integration step, 1e-4 .. 0.1 */
    double t_max_s;             /* give up after this time (no stop): -ETIME */
} bc_stop_config;

/* Defaults: emergency, demand 1, flat, straight, the train's adhesion model,
 * mean friction, confidence 0.95, scales 1, dt 0.01 s, t_max 600 s. */
int bc_stop_config_default(const bc_train *t, bc_stop_config *ret);

typedef struct bc_stop_result {
    double v0_mps;
    double stop_distance_m;
    double stop_time_s;
    double mean_deceleration_mps2; /* v0^2 / (2 s): the distance-equivalent deceleration */
    double t_a_s, t_ae_s, t_e_s;   /* EN 14531 response times of the train's brake force */
    int adhesion_limited;          /* some vehicle was at its adhesion limit in some step */
    int steps;
} bc_stop_result;

/* One sample of the time history, at every step and at the stop. */
typedef struct bc_trace_sample {
    double t_s, v_mps, s_m, a_mps2; /* a: acceleration, negative when braking */
    double p_bc_bar;                /* first braked vehicle */
    double p_bc_tail_bar;           /* last braked vehicle */
    double p_bp_bar;                /* pipe at the front */
    double brake_force_n;
    double demand;
    int emergency;
} bc_trace_sample;

/* Return non-zero to abort the stop (the code is passed back). */
typedef int (*bc_trace_fn)(void *user, const bc_trace_sample *s);

typedef struct bc_stop_plan bc_stop_plan;

/* Build a plan (allocates; the only allocation of a stop). Returns 0,
 * -EINVAL for a configuration out of range (named in the header above),
 * -EDOM when a friction law cannot give the requested bound/confidence,
 * -ENOMEM. */
int bc_stop_plan_create(const bc_train *t, const bc_stop_config *cfg, bc_stop_plan **ret);
void bc_stop_plan_destroy(bc_stop_plan *p);

/* Point plan p at train t, which differs from the plan's train only in
 * vehicle masses, Davis coefficients and the effect terms outside the
 * cylinders (friction_fade, low_adhesion, gradient, running_resistance):
 * the pressure tables are kept, what depends on the masses and the
 * resistance is recomputed. Stops then give bit-identical results to a
 * new plan for t (tested). The caller keeps t alive while p is used.
 * Returns 0, or -EINVAL when t differs where it may not (vehicle count,
 * brake_delay, pressure_shortfall; the rest of the brakes is the caller's
 * promise) or is out of range. */
int bc_stop_plan_rebind(bc_stop_plan *p, const bc_train *t);

/* Rebuild plan p for train t with the plan's configuration, as a new plan
 * for t would be (any brake data may differ), reusing p's tables when they
 * are large enough: the Monte Carlo's plan per drawn stop without an
 * allocation per stop. The caller keeps t alive while p is used. Returns
 * 0, -EINVAL (NULL, t out of range for the configuration; p unchanged)
 * or -ENOMEM (p can then only be destroyed). */
int bc_stop_plan_update(bc_stop_plan *p, const bc_train *t);

/* Stop from v0 > 0. trace may be NULL. Returns 0, -EINVAL (v0), -ETIME (no
 * stop within t_max_s), -EDOM (friction bound not available at v0), or the
 * trace callback's non-zero code. No allocation. */
int bc_stop_plan_run(const bc_stop_plan *p, double v0_mps, bc_trace_fn trace, void *user,
                     bc_stop_result *ret);

/* Same as plan_run but always through the per-vehicle kernel (the reference
 * the grouped kernel is tested against). */
int bc_stop_plan_run_reference(const bc_stop_plan *p, double v0_mps, bc_trace_fn trace, void *user,
                               bc_stop_result *ret);

/* Convenience: create, run, destroy. */
int bc_stop_simulate(const bc_train *t, const bc_stop_config *cfg, double v0_mps, bc_trace_fn trace,
                     void *user, bc_stop_result *ret);

#endif
