/* Brake pipe of an indirect air brake (docs/model.md section 3).
 *
 * The driver's brake valve sits at the front of the train. A brake command
 * given at t = 0 reaches the valve's output after valve_delay_s and travels
 * along the pipe at propagation_mps; a vehicle whose brake equipment is at
 * distance L from the front starts at t_r = valve_delay_s + L / c.
 * Service braking lowers the pipe from running_bar towards
 *   p_bp = running - demand * (running - full_service),
 * emergency vents it towards 0. The cylinder target is the fraction
 *   x = clamp((running - p_bp) / (running - full_service), 0, 1)
 * of the vehicle's maximum cylinder pressure for the mode. */
#ifndef BC_PHYSICS_PIPE_H
#define BC_PHYSICS_PIPE_H

typedef enum { BC_BRAKE_SERVICE = 0, BC_BRAKE_EMERGENCY = 1, BC_BRAKE_MODES } bc_brake_mode;

/* "service" / "emergency"; 0 or -EINVAL. */
int bc_brake_mode_from_name(const char *name, bc_brake_mode *ret);
const char *bc_brake_mode_name(bc_brake_mode m);

typedef struct bc_pipe {
    double propagation_mps;  /* default 250 (range 250-290 in the literature) */
    double running_bar;      /* default 5.0 */
    double full_service_bar; /* default 3.5 */
    double valve_delay_s;    /* default 0 */
    double vent_tau_s;       /* time constant of the pipe pressure fall, for traces; default 0.5 */
} bc_pipe;

bc_pipe bc_pipe_default(void);

/* Time the command reaches a vehicle at distance_m from the front [s]. */
double bc_pipe_arrival_s(const bc_pipe *p, double distance_m);

/* Pipe pressure the valve aims for [bar]; demand in [0, 1] (ignored for
 * emergency). */
double bc_pipe_target_bar(const bc_pipe *p, bc_brake_mode mode, double demand);

/* Cylinder fraction x for a pipe pressure (the clamp above). */
double bc_pipe_cylinder_fraction(const bc_pipe *p, double p_bp_bar);

/* Pipe pressure at a vehicle dt_s after the command reached it: an
 * exponential fall from running_bar to the target with vent_tau_s. */
double bc_pipe_pressure_bar(const bc_pipe *p, bc_brake_mode mode, double demand, double dt_s);

#endif
