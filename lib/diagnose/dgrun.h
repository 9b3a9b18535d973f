/* Runs as the discrepancy workflow sees them (docs/diagnose.md): a measured
 * braking run reduced to what is compared with the simulation, and the
 * simulation of such a run at the measured sample times.
 *
 * A run keeps its samples from BC_DG_COAST_KEEP_S before the brake command
 * (the coasting that test runs record before it: it shows the running
 * resistance and the gradient alone) to 2 s after the measured standstill
 * (or its last row). Before the command the simulation coasts: integrated
 * backwards in time from the speed at the command (Heun's method, the same
 * step), with the train's running resistance, its gradient and head-wind
 * terms, and the brakes released (cylinder pressure 0).
 *
 * The brake command (docs/diagnose.md, "Reading runs"): the file's time may
 * have any origin (recording start, epoch time); the run is shifted so that
 * t = 0 is the command, found
 * 1. at the first 1 of the `emergency` column: emergency;
 * 2. else at the first rise above 0 of the `brake_demand` column: service
 *    with its largest value after the command (the simulator holds one
 *    demand), or emergency when there is no emergency column and the
 *    metadata says braking=emergency; a demand reaching 1 with neither an
 *    emergency column nor braking= metadata is refused (emergency and full
 *    service cannot be told apart);
 * 3. else from the metadata braking=emergency|service (demand 1) and the
 *    onset of braking: the first sample at 30 % of the run's peak cylinder
 *    pressure (peak at least 0.3 bar), else of its peak deceleration (-a, or
 *    the central difference of the speed over +-0.25 s; peak at least
 *    0.2 m/s^2), held for two more samples, less the time the model takes
 *    from the command to the same onset (0 without a model);
 * 4. else the run is refused with a message naming the column or metadata
 *    to add.
 * The distance is shifted to 0 at the command. */
#ifndef BC_DIAGNOSE_DGRUN_H
#define BC_DIAGNOSE_DGRUN_H

#include <stddef.h>

#include "io/measured_csv.h"
#include "physics/integrate.h"

#define BC_DG_NAME_MAX 128
#define BC_DG_ERR_MAX 512
#define BC_DG_COAST_KEEP_S 60.0

typedef struct bc_dg_run {
    char name[BC_DG_NAME_MAX];
    bc_brake_mode mode;
    double demand;                                 /* 1 for emergency */
    size_t n;                                      /* samples kept; 0 for a summary run */
    size_t n_coast;                                /* of them before the command (t_s < 0), first */
    double *t_s, *v_mps, *s_m, *a_mps2, *p_bc_bar; /* n each; NaN: not measured */
    int has_s, has_a, has_p_bc;                    /* the column has a value */
    double v0_mps;                                 /* measured speed at the command */
    double stop_distance_m;                        /* measured, NaN if it did not stop */
    double stop_time_s;                            /* measured, NaN if it did not stop */
    double command_time_s;                         /* in the file's time */
    char command_source[160];                      /* where and how the command was found */
} bc_dg_run;

/* Reduce a measured run. Returns 0, or -EINVAL with a message naming the
 * run ("name: reason") when it has no sample at or after the command, no
 * speed at the command, or no readable brake command; -ENOMEM. *ret is
 * written only on success; release with bc_dg_run_free. */
int bc_dg_run_from_measured(const bc_measured_run *m, const char *name, bc_dg_run *ret, char *err,
                            size_t errlen);

/* The same with the model t (finished; NULL: none) whose time from the
 * command to the onset of braking places a command found from the onset
 * only (rule 3 above), simulated with step dt_s. */
int bc_dg_run_from_measured_model(const bc_measured_run *m, const char *name, const bc_train *t,
                                  double dt_s, bc_dg_run *ret, char *err, size_t errlen);

/* A summary run (a published table: speed at the command and stopping
 * distance, nothing else). */
int bc_dg_run_summary(const char *name, bc_brake_mode mode, double demand, double v0_mps,
                      double stop_distance_m, bc_dg_run *ret);

void bc_dg_run_free(bc_dg_run *r);

/* The base train with the nuisance calibration (every vehicle's mass
 * scaled, its rotating inertia kept; every Davis coefficient scaled) and
 * the effect terms fx replacing its own. ret may not alias base. Returns 0
 * or -EINVAL (factor not positive, effects out of range). */
int bc_dg_train_apply(const bc_train *base, double mass_factor, double davis_factor,
                      const bc_effects *fx, bc_train *ret);

/* Acceleration of train t coasting at v_mps (brakes released): running
 * resistance, the gradient and head wind of its effect terms [m/s^2,
 * negative when slowing]. */
double bc_dg_coast_accel_mps2(const bc_train *t, double v_mps);

/* Coast backwards from v0_mps at t = 0 to t_start_s < 0 with step dt_s:
 * calls fn(user, t_s, v_mps, s_m, a_mps2) at t = -dt, -2 dt, ... down to
 * the first step at or before t_start_s (s negative before the command).
 * A non-zero return of fn stops and is returned; else 0. */
typedef int (*bc_dg_coast_fn)(void *user, double t_s, double v_mps, double s_m, double a_mps2);
int bc_dg_coast_back(const bc_train *t, double v0_mps, double t_start_s, double dt_s,
                     bc_dg_coast_fn fn, void *user);

/* The simulation of a run at its sample times. */
typedef struct bc_dg_sim {
    double *v_mps, *s_m, *a_mps2, *p_bc_bar; /* n each (the run's n) */
    double stop_distance_m, stop_time_s;
} bc_dg_sim;

/* Scratch memory for simulations (the trace of one stop); grows as needed.
 * Zero-initialise; release with bc_dg_work_free. */
typedef struct bc_dg_work {
    double *tr; /* 5 doubles per step: t, v, s, a, p_bc */
    size_t n_tr, cap_tr;
} bc_dg_work;

void bc_dg_work_free(bc_dg_work *w);

/* Trace callback (physics/integrate.h) appending every sample to the
 * bc_dg_work passed as user; -ENOMEM when it cannot grow. */
int bc_dg_work_record(void *user, const bc_trace_sample *smp);

int bc_dg_sim_alloc(const bc_dg_run *r, bc_dg_sim *ret);
void bc_dg_sim_free(bc_dg_sim *s);

/* Simulate run r on train t (finished) from v0_mps with step dt_s, and
 * sample the result at the run's times (linear interpolation between
 * steps; before the command the coasting above; after the stop v = 0, s =
 * the stop distance, a = 0 and the cylinder pressure holds its last
 * value). Returns 0 or the simulator's
 * error (-EINVAL, -ETIME, -EDOM, -ENOMEM). */
int bc_dg_simulate(const bc_train *t, const bc_dg_run *r, double v0_mps, double dt_s, bc_dg_work *w,
                   bc_dg_sim *ret);

/* The stop configuration of run r on train t with step dt_s (its brake
 * mode and demand, the train's adhesion, mean friction). */
int bc_dg_run_config(const bc_train *t, const bc_dg_run *r, double dt_s, bc_stop_config *ret);

/* bc_dg_simulate with a stop plan made for (t, bc_dg_run_config(t, r,
 * dt_s)) and kept by the caller across simulations of the same train. */
int bc_dg_simulate_plan(const bc_stop_plan *plan, const bc_train *t, const bc_dg_run *r,
                        double v0_mps, double dt_s, bc_dg_work *w, bc_dg_sim *ret);

#endif
