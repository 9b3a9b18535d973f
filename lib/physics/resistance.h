/* Running, gradient and curve resistance (docs/model.md section 1). Forces are
 * positive when they oppose motion. */
#ifndef BC_PHYSICS_RESISTANCE_H
#define BC_PHYSICS_RESISTANCE_H

/* Davis form R(v) = A + B v + C v^2. */
typedef struct bc_davis {
    double a_n;
    double b_n_per_mps;
    double c_n_per_mps2;
} bc_davis;

/* R(v) for v >= 0; 0 at standstill (no breakaway resistance is modelled). */
double bc_davis_force_n(const bc_davis *d, double v_mps);

/* Sum of two Davis laws (per-vehicle laws add up to the train's). */
bc_davis bc_davis_add(bc_davis x, bc_davis y);

/* Gradient force M g i / 1000, i in per mille, positive uphill (it then
 * helps braking). Uses the static mass, not the rotating-mass equivalent. */
double bc_gradient_force_n(double mass_kg, double grad_permille);

/* Curve resistance M g (600 / R) / 1000 (docs/model.md section 1, per-mille form,
 * R in m). radius_m <= 0 or infinite means straight track: 0. */
double bc_curve_force_n(double mass_kg, double radius_m);

#endif
