/* Fixed-value margins of SUBSET-026 A.3.1 (ceiling speed margins), the
 * SUBSET-041 speed accuracy and the gradient acceleration of SUBSET-026
 * 3.13.4 (docs/etcs.md sections 3, 6, 7.1). Speeds in m/s; the km/h
 * fixed values are converted once by bc_kmh_to_mps. */
#include "etcs/margins.h"

#include <math.h>

#include "physics/units.h"

/* One ceiling margin of SUBSET-026 A.3.1 (docs/etcs.md 6 and 11.1), km/h. */
typedef struct margin_kmh {
    double dv_min, dv_max, v_min, v_max;
} margin_kmh;

static const margin_kmh margin_ebi = {7.5, 15.0, 110.0, 210.0};
static const margin_kmh margin_sbi = {5.5, 10.0, 110.0, 210.0};
static const margin_kmh margin_warning = {4.0, 5.0, 110.0, 140.0};

/* SUBSET-026 3.13.9.2 (docs/etcs.md 6): dV = dV_min for V <= V_min, else
 * min(dV_min + C (V - V_min), dV_max), C = (dV_max - dV_min)/(V_max - V_min).
 * C is a ratio of speeds, so it is the same in m/s as in km/h. */
static double margin_mps(const margin_kmh *m, double v_mps)
{
    double dv_min = bc_kmh_to_mps(m->dv_min);
    double dv_max = bc_kmh_to_mps(m->dv_max);
    double v_min = bc_kmh_to_mps(m->v_min);
    if (!(v_mps > v_min))
        return dv_min;
    double c = (m->dv_max - m->dv_min) / (m->v_max - m->v_min);
    double dv = dv_min + c * (v_mps - v_min);
    return dv < dv_max ? dv : dv_max;
}

/* SUBSET-026 3.13.9.2 with the A.3.1 values dV_ebi_min/max 7.5/15 km/h,
 * V_ebi_min/max 110/210 km/h. */
double bc_dv_ebi_mps(double v_mps)
{
    return margin_mps(&margin_ebi, v_mps);
}

/* SUBSET-026 3.13.9.2 with the A.3.1 values dV_sbi_min/max 5.5/10 km/h,
 * V_sbi_min/max 110/210 km/h. */
double bc_dv_sbi_mps(double v_mps)
{
    return margin_mps(&margin_sbi, v_mps);
}

/* SUBSET-026 3.13.9.2 with the A.3.1 values dV_warning_min/max 4/5 km/h,
 * V_warning_min/max 110/140 km/h. */
double bc_dv_warning_mps(double v_mps)
{
    return margin_mps(&margin_warning, v_mps);
}

/* SUBSET-041 5.3.1.2 (docs/etcs.md 7.1): 2 km/h up to 30 km/h, then rising by
 * 10 km/h over 470 km/h, 12 km/h from 500 km/h. */
double bc_f41_mps(double v_mps)
{
    double v_lo = bc_kmh_to_mps(30.0);
    double v_hi = bc_kmh_to_mps(500.0);
    if (!(v_mps > v_lo))
        return bc_kmh_to_mps(2.0);
    if (v_mps >= v_hi)
        return bc_kmh_to_mps(12.0);
    return bc_kmh_to_mps(2.0) + (10.0 / 470.0) * (v_mps - v_lo);
}

/* SUBSET-026 3.13.4 (docs/etcs.md 3): A_gradient = g grad / (1000 + 10 M_rot)
 * with g = 9.81 m/s^2 (A.3.1); M_rot = M_rotating_nom when known, else
 * M_rotating_max (15 %) uphill and M_rotating_min (2 %) downhill, the choice
 * that is less favourable in each direction. */
double bc_gradient_accel_mps2(double grad_permille, double rotating_mass_nominal_pct)
{
    double m_rot = rotating_mass_nominal_pct;
    if (isnan(m_rot))
        m_rot = grad_permille > 0.0 ? BC_M_ROTATING_MAX_PCT : BC_M_ROTATING_MIN_PCT;
    return BC_ETCS_G_MPS2 * grad_permille / (1000.0 + 10.0 * m_rot);
}
