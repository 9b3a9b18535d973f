/* Student-t distribution: CDF and quantiles, for the confidence and
 * prediction intervals of friction regressions (docs/model.md section 4).
 * Pure functions, no allocation, deterministic. */
#ifndef BC_STATS_STUDENT_T_H
#define BC_STATS_STUDENT_T_H

/* Regularised incomplete beta function I_x(a, b) for a, b > 0 and
 * 0 <= x <= 1. Returns NaN outside that domain. */
double bc_beta_inc_reg(double a, double b, double x);

/* Cumulative distribution P(T <= t) of Student's t with dof > 0 degrees of
 * freedom (dof need not be an integer). NaN for dof <= 0 or NaN t. */
double bc_student_t_cdf(double t, double dof);

/* Quantile: the t with P(T <= t) = p, for 0 < p < 1 and dof > 0.
 * Absolute accuracy better than 1e-9 for dof >= 1 and 1e-6 < p < 1 - 1e-6.
 * Returns 0 on success, -EDOM for p outside (0, 1) or dof <= 0, -ERANGE if
 * |t| exceeds DBL_MAX (only for dof < 1 with tiny p, or a denormal p)
 * (ret_t untouched on failure). */
int bc_student_t_quantile(double p, double dof, double *ret_t);

#endif
