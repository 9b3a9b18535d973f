/* Service brake feedback (SUBSET-026 A.3.10, docs/etcs.md 10). */
#include "etcs/sbfeedback.h"

#include <errno.h>
#include <math.h>

#include "etcs/margins.h"

void bc_sbfb_init(bc_sbfb_state *ret)
{
    bc_sbfb_state s = {
        .p0_known = false,
        .p0_kpa = 0.0,
        .window = false,
        .window_t0_s = 0.0,
        .window_ref_kpa = 0.0,
        .t_adapt_s = 0.0,
        .has_t = false,
        .t_prev_s = 0.0,
        .mon_prev = BC_SUP_CSM,
        .active = false,
        .locked = false,
        .f1_prev = 1.0,
        .lock_pending = false,
        .disp_locked = {false, false, false},
        .disp_lock = {0.0, 0.0, 0.0},
        .has_disp_prev = false,
        .disp_prev = {0.0, 0.0, 0.0},
        .disp_has_mrdt = false,
        .disp_mrdt_id = 0u,
    };
    *ret = s;
}

/* A.3.10 p0 start-up: the first pressure in [400, 550] kPa that stays
 * within +-20 kPa of the window's first sample for 3 s; p0 is the sample
 * that completes the window. Then once per elapsed second, with p limited
 * to 550 kPa: p > p0 raises p0 by 1.5, p0 - 30 < p < p0 lowers it by 0.5,
 * p = p0 or p <= p0 - 30 (braking) leaves it. */
static void p0_update(bc_sbfb_state *s, double t, double p)
{
    if (!s->p0_known) {
        if (p < BC_SBFB_P0_MIN_KPA || p > BC_SBFB_P0_MAX_KPA) {
            s->window = false;
        } else if (!s->window || fabs(p - s->window_ref_kpa) > BC_SBFB_STABLE_BAND_KPA) {
            s->window = true;
            s->window_t0_s = t;
            s->window_ref_kpa = p;
        } else if (t - s->window_t0_s >= BC_SBFB_STABLE_TIME_S) {
            s->p0_known = true;
            s->p0_kpa = p;
            s->t_adapt_s = t;
        }
        return;
    }
    if (t - s->t_adapt_s < BC_SBFB_ADAPT_PERIOD_S)
        return;
    double q = p < BC_SBFB_P0_MAX_KPA ? p : BC_SBFB_P0_MAX_KPA;
    if (q > s->p0_kpa)
        s->p0_kpa += BC_SBFB_ADAPT_UP_KPA;
    else if (q < s->p0_kpa && q > s->p0_kpa - BC_SBFB_DP1_KPA)
        s->p0_kpa -= BC_SBFB_ADAPT_DOWN_KPA;
    s->t_adapt_s += BC_SBFB_ADAPT_PERIOD_S;
    if (t - s->t_adapt_s >= BC_SBFB_ADAPT_PERIOD_S)
        s->t_adapt_s = t; /* a gap in the calls: one step, not a burst */
}

static bool supervising(bc_sup_monitoring m)
{
    return m == BC_SUP_TSM || m == BC_SUP_RSM;
}

/* SUBSET-026 A.3.10, the per-cycle algorithm of docs/etcs.md 10, with T_bs1 of
 * a cycle kept as the ratio f1 = T_bs1 / T_bs (the lock test "T_bs1 <
 * Tbs1_prev" does not depend on the target's T_bs). */
int bc_sbfb_cycle(bc_sbfb_state *st, double t_s, double p_bp_kpa, bc_sup_monitoring mon,
                  bc_sbfb_output *ret)
{
    if (!isfinite(t_s) || !isfinite(p_bp_kpa) || (st->has_t && t_s < st->t_prev_s))
        return -EINVAL;
    if (mon != BC_SUP_CSM && mon != BC_SUP_TSM && mon != BC_SUP_RSM)
        return -EINVAL;
    bc_sbfb_state s = *st;
    s.has_t = true;
    s.t_prev_s = t_s;
    p0_update(&s, t_s, p_bp_kpa);

    bool entering =
        mon != s.mon_prev && (mon == BC_SUP_TSM || (mon == BC_SUP_RSM && s.mon_prev != BC_SUP_TSM));
    if (entering || !supervising(mon)) {
        s.f1_prev = 1.0;
        s.active = false;
        s.locked = false;
    }
    if (entering) {
        for (int k = 0; k < 3; k++)
            s.disp_locked[k] = false;
        s.lock_pending = false;
    }
    s.mon_prev = mon;

    bc_sbfb_mode mode = BC_SBFB_FULL;
    double factor = 1.0;
    if (supervising(mon) && s.p0_known) {
        double p = p_bp_kpa;
        double p1 = s.p0_kpa - BC_SBFB_DP1_KPA;
        double p2 = s.p0_kpa - BC_SBFB_DP2_KPA;
        double p3 = s.p0_kpa - BC_SBFB_DP3_KPA;
        if (s.locked) {
            mode = BC_SBFB_LOCKED;
        } else if (p > p2) {
            if (s.active || p <= p1) {
                s.active = true;
                mode = BC_SBFB_SCALED;
                factor = (p - p3) / (s.p0_kpa - p3);
            }
        } else {
            mode = BC_SBFB_LOCKED;
            s.active = true;
            s.locked = true;
        }
    }
    if (mode == BC_SBFB_LOCKED)
        factor = 0.0;
    double f1 =
        mode == BC_SBFB_SCALED && factor < 1.0 ? factor : (mode == BC_SBFB_LOCKED ? 0.0 : 1.0);
    bool lock = s.active && f1 < s.f1_prev;
    s.f1_prev = f1;
    s.lock_pending = s.lock_pending || lock;

    bc_sbfb_output out = {
        .p0_known = s.p0_known,
        .p0_kpa = s.p0_kpa,
        .mode = mode,
        .factor = factor,
        .feedback_active = s.active,
        .locked = s.locked,
        .lock_display = lock,
    };
    *st = s;
    *ret = out;
    return 0;
}

/* A.3.10: T_bs1 = T_bs * factor capped at T_bs; 0 when locked. */
double bc_sbfb_t_bs1_s(const bc_sbfb_output *o, double t_bs_s)
{
    switch (o->mode) {
    case BC_SBFB_FULL:
        return t_bs_s;
    case BC_SBFB_SCALED: {
        double t = t_bs_s * o->factor;
        return t > t_bs_s ? t_bs_s : t;
    }
    case BC_SBFB_LOCKED:
        return BC_T_BS1_LOCKED_S;
    }
    return t_bs_s;
}

double bc_sbfb_t_bs_factor(const bc_sbfb_output *o)
{
    switch (o->mode) {
    case BC_SBFB_FULL:
        return 1.0;
    case BC_SBFB_SCALED:
        return o->factor < 1.0 ? o->factor : 1.0;
    case BC_SBFB_LOCKED:
        return 0.0;
    }
    return 1.0;
}

bool bc_sbfb_display_locked(const bc_sbfb_state *st)
{
    return st->disp_locked[0] || st->disp_locked[1] || st->disp_locked[2];
}

/* A.3.10 with docs/etcs.md 7.4: T_bs2 as T_bs1, 2 s when locked or when the
 * scaled value is below 2 s, and never below T_bs2_locked = 2 s. */
double bc_sbfb_t_bs2_s(const bc_sbfb_output *o, double t_bs_s)
{
    double t = o->mode == BC_SBFB_LOCKED ? BC_T_BS2_LOCKED_S : bc_sbfb_t_bs1_s(o, t_bs_s);
    return t < BC_T_BS2_LOCKED_S ? BC_T_BS2_LOCKED_S : t;
}

/* A.3.10 display locks (docs/etcs.md 10): lock at the previously displayed
 * values, unlock a value when its computed value drops below the locked
 * one, unlock all when the MRDT changes. */
int bc_sbfb_display_update(bc_sbfb_state *st, const bc_sbfb_display *computed, bool has_mrdt,
                           uint32_t mrdt_id, bc_sbfb_display *ret)
{
    double c[3] = {computed->v_permitted_mps, computed->v_sbi_mps, computed->target_distance_m};
    for (int k = 0; k < 3; k++)
        if (isnan(c[k]))
            return -EINVAL;
    bc_sbfb_state s = *st;
    bool mrdt_changed = has_mrdt != s.disp_has_mrdt || (has_mrdt && mrdt_id != s.disp_mrdt_id);
    if (mrdt_changed) {
        for (int k = 0; k < 3; k++)
            s.disp_locked[k] = false;
    } else if (s.lock_pending && s.has_disp_prev) {
        for (int k = 0; k < 3; k++) {
            if (!s.disp_locked[k]) {
                s.disp_locked[k] = true;
                s.disp_lock[k] = s.disp_prev[k];
            }
        }
    }
    s.lock_pending = false;
    s.disp_has_mrdt = has_mrdt;
    s.disp_mrdt_id = mrdt_id;

    double d[3];
    for (int k = 0; k < 3; k++) {
        if (s.disp_locked[k] && c[k] < s.disp_lock[k])
            s.disp_locked[k] = false;
        d[k] = s.disp_locked[k] ? s.disp_lock[k] : c[k];
        s.disp_prev[k] = d[k];
    }
    s.has_disp_prev = true;
    *st = s;
    ret->v_permitted_mps = d[0];
    ret->v_sbi_mps = d[1];
    ret->target_distance_m = d[2];
    return 0;
}

/* A.3.10: p = 500 - p_cylinder / k1 [kPa]. */
double bc_sbfb_fictive_pipe_kpa(double p_cylinder_kpa, double k1)
{
    return 500.0 - p_cylinder_kpa / k1;
}
