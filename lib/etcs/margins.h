/* Fixed values of A.3.1 used by the supervision limits: the ceiling speed
 * margins dV_ebi / dV_sbi / dV_warning (SUBSET-026 3.13.9.2, docs/etcs.md section
 * 6), the SUBSET-041 speed accuracy f41 (docs/etcs.md 7.1), the times T_warning,
 * T_driver, and the gradient acceleration (SUBSET-026 3.13.4, docs/etcs.md 3). */
#ifndef BC_ETCS_MARGINS_H
#define BC_ETCS_MARGINS_H

#define BC_T_WARNING_S 2.0
#define BC_T_DRIVER_S 4.0
#define BC_T_BS2_LOCKED_S 2.0
#define BC_T_BS1_LOCKED_S 0.0
#define BC_M_ROTATING_MAX_PCT 15.0
#define BC_M_ROTATING_MIN_PCT 2.0
/* g as SUBSET-026 A.3.1 uses it for the gradient acceleration */
#define BC_ETCS_G_MPS2 9.81

/* dV_x(V) for a ceiling speed V (m/s in, m/s out): dV_min below V_min, then
 * linear with slope C_x, capped at dV_max. */
double bc_dv_ebi_mps(double v_mps);
double bc_dv_sbi_mps(double v_mps);
double bc_dv_warning_mps(double v_mps);

/* SUBSET-041 5.3.1.2 speed accuracy: 2 km/h up to 30 km/h, then
 * 2 + 10 (V - 30)/470 km/h, 12 km/h from 500 km/h (m/s in, m/s out). */
double bc_f41_mps(double v_mps);

/* A_gradient = g grad / (1000 + 10 M_rot), M_rot = M_rotating_nom if known
 * (not NaN), else 15 % uphill / 2 % downhill. */
double bc_gradient_accel_mps2(double grad_permille, double rotating_mass_nominal_pct);

#endif
