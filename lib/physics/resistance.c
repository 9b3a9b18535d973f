/* Running, gradient and curve resistance (docs/model.md section 1). */
#include "physics/resistance.h"

#include "physics/units.h"

#include <math.h>

/* Davis form R(v) = A + B v + C v^2. A standing train has no running
 * resistance (breakaway resistance is not modelled), so the law starts at
 * v > 0; a NaN speed propagates. */
double bc_davis_force_n(const bc_davis *d, double v_mps)
{
    if (isnan(v_mps))
        return NAN;
    if (v_mps <= 0.0)
        return 0.0;
    return d->a_n + (d->b_n_per_mps + d->c_n_per_mps2 * v_mps) * v_mps;
}

bc_davis bc_davis_add(bc_davis x, bc_davis y)
{
    bc_davis s = {
        .a_n = x.a_n + y.a_n,
        .b_n_per_mps = x.b_n_per_mps + y.b_n_per_mps,
        .c_n_per_mps2 = x.c_n_per_mps2 + y.c_n_per_mps2,
    };
    return s;
}

/* M g i / 1000 with i in per mille, uphill positive. */
double bc_gradient_force_n(double mass_kg, double grad_permille)
{
    return mass_kg * BC_G_MPS2 * grad_permille / 1000.0;
}

/* Per-mille curve resistance 600 / R (docs/model.md section 1). */
double bc_curve_force_n(double mass_kg, double radius_m)
{
    if (isnan(radius_m))
        return NAN;
    if (radius_m <= 0.0 || isinf(radius_m))
        return 0.0;
    return mass_kg * BC_G_MPS2 * (600.0 / radius_m) / 1000.0;
}
