/* Step functions and national-value defaults of the ETCS data model. */
#include "etcs/model.h"

#include <string.h>

#include "physics/units.h"

/* docs/etcs.md section 0: entry k applies for from_k < x <= from_k+1, the first
 * also at 0 (and, defensively, below). */
double bc_step_fn_eval(const bc_step_fn *f, double x)
{
    int k = 0;
    while (k + 1 < f->n && x > f->from[k + 1])
        k++;
    return f->value[k];
}

/* SUBSET-026 A.3.2 default national values. */
void bc_national_values_default(bc_national_values *ret)
{
    memset(ret, 0, sizeof *ret); /* padding too: national values compare bytewise */
    bc_national_values nv = {
        .q_nvsbtsmperm = true,
        .q_nvemrrls = false,
        .q_nvguiperm = false,
        .q_nvsbfbperm = false,
        .q_nvinhsmicperm = false,
        .v_nvrel_mps = bc_kmh_to_mps(40.0),
        .m_nvavadh = 0.0,
        .m_nvebcl_pct = 99.9999999,
        .a_nvmaxredadh_mps2 = {1.0, 0.7, 0.7},
        .q_nvlocacc_m = 12.0,
    };
    ret->q_nvsbtsmperm = nv.q_nvsbtsmperm;
    ret->q_nvemrrls = nv.q_nvemrrls;
    ret->q_nvguiperm = nv.q_nvguiperm;
    ret->q_nvsbfbperm = nv.q_nvsbfbperm;
    ret->q_nvinhsmicperm = nv.q_nvinhsmicperm;
    ret->v_nvrel_mps = nv.v_nvrel_mps;
    ret->m_nvavadh = nv.m_nvavadh;
    ret->m_nvebcl_pct = nv.m_nvebcl_pct;
    for (int i = 0; i < 3; i++)
        ret->a_nvmaxredadh_mps2[i] = nv.a_nvmaxredadh_mps2[i];
    ret->q_nvlocacc_m = nv.q_nvlocacc_m;
}
