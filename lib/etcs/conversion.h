/* The conversion model for lambda (brake percentage) trains, SUBSET-026
 * 3.13.3 and A.3.7-A.3.9 (docs/etcs.md section 2). */
#ifndef BC_ETCS_CONVERSION_H
#define BC_ETCS_CONVERSION_H

#include "etcs/model.h"

/* The conversion model's limits (docs/etcs.md 2.1): 0 <= V_max <= 200 km/h,
 * 30 <= lambda <= 250 %, 0 <= L <= 900 m (passenger P) / 1500 m (freight).
 * Returns 0 if applicable, -EDOM otherwise. */
int bc_conversion_applicable(double lambda_pct, bc_brake_position pos, double length_m,
                             double max_speed_mps);

/* V_lim = 16.85 lambda0^0.428 km/h, returned in m/s. */
double bc_conversion_v_lim_mps(double lambda0_pct);

/* A.3.7 basic deceleration for lambda0 as a step function of speed (m/s
 * keys): steps 0, V_lim, then those of 100, 120, 150, 180 km/h that exceed
 * V_lim (the key of a fixed step is bc_kmh_to_mps(100) etc., computed once
 * here, so that a grid speed given in km/h and converted the same way hits
 * it exactly). */
void bc_conversion_basic_decel(double lambda0_pct, bc_step_fn *ret);

/* A_brake_emergency (lambda0 = lambda) and A_brake_service
 * (lambda0 = min(lambda, 135)). */
void bc_conversion_emergency_decel(double lambda_pct, bc_step_fn *ret);
void bc_conversion_service_decel(double lambda_pct, bc_step_fn *ret);

/* A.3.8 / A.3.9 build-up times and (4.0.0) reaction times. */
typedef struct bc_conversion_times {
    double t_be_cm0_s, t_be_cmt_s; /* emergency, target speed 0 / > 0 */
    double t_bs_cm0_s, t_bs_cmt_s; /* full service */
    double t_be_react_s, t_bs_react_s;
    double kto;
} bc_conversion_times;

/* Returns 0, -EDOM when the train length is outside the model (docs/etcs.md 2.3
 * table: above 900 m for passenger P, above 1500 m otherwise, or negative). */
int bc_conversion_times_compute(bc_brake_position pos, double length_m, bc_conversion_times *ret);

#endif
