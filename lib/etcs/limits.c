/* Supervision limits, release speed and RSM start (SUBSET-026 3.13.9.3,
 * 3.13.9.4; docs/etcs.md 7, 8; docs/scenario.md 8). See limits.h. */
#include "etcs/limits.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "etcs/margins.h"
#include "physics/units.h"

/* docs/scenario.md 8.2: speed comparisons with 1e-9 km/h, "SBI* >= d_RSM" with
 * 1 mm. */
#define V_TOL_MPS (1e-9 / 3.6)
#define RSM_TOL_M 1e-3
/* docs/etcs.md 7.2: A_est2 is limited to 0.4 m/s^2. */
#define A_EST2_MAX_MPS2 0.4
/* docs/etcs.md 7.7: T_indication = max(0.8 T_bs, 5 s) (+ T_driver in 4.0.0). */
#define T_INDICATION_FACTOR 0.8
#define T_INDICATION_MIN_S 5.0
/* Bisection steps for the on-board release speed (docs/etcs.md 8): 2^-64 of the
 * initial bracket, far below the 1 km/h the SRS asks for. */
#define RELEASE_BISECTIONS 64
/* Head room of the curves above the highest V_bec [m/s]. */
#define V_TOP_MARGIN_MPS 1.0

/* docs/etcs.md 7.4 with A.3.10 (docs/etcs.md 10): T_bs1 / T_bs2 for the service
 * build-up time t_bs. 0 without SB command; t_bs without SB feedback; with
 * it t_bs scaled by the feedback's factor f (1: no effect, 0: locked,
 * bc_sbfb_t_bs_factor), T_bs2 never below T_bs2_locked = 2 s. f = 1 gives
 * t_bs exactly. */
static double t_bs1_of(const bc_limits_prep *p, double t_bs, double f)
{
    return !p->sb_available ? 0.0 : p->fb_available ? t_bs * f : t_bs;
}

static double t_bs2_of(const bc_limits_prep *p, double t_bs, double f)
{
    return !p->sb_available ? 0.0 : p->fb_available ? fmax(t_bs * f, BC_T_BS2_LOCKED_S) : t_bs;
}

/* The starred (unclipped) terms of one speed, docs/etcs.md 7.1 - 7.7, with the
 * A.3.10 factor f on T_bs1 / T_bs2. */
static int row_terms(const bc_limits_prep *p, double v, double a_est, double vd0, double f,
                     bc_limits_row *r)
{
    const bc_etcs_context *c = &p->ctx;
    const bc_scenario *sc = &c->sc;
    const bc_etcs_train *t = &sc->train;
    double vt = c->v_target_mps, R = c->d_ref_m;
    double d_pt, d;
    int rc;

    r->v_delta0_mps = vd0;
    /* the combination in force at the EBD point for V + V_delta0 (docs/etcs.md 4.5) */
    rc = bc_curve_distance(&p->ebd, fmax(v + vd0, p->ebd.v_foot_mps), &d_pt);
    if (rc < 0)
        return rc;
    const bc_ctx_brakes *be = bc_ctx_brakes_at(c, d_pt);
    r->t_be_s = be->t_be_s;
    r->t_bs_s = be->t_bs_s;
    /* 7.4, A.3.10 */
    r->t_bs2_s = t_bs2_of(p, be->t_bs_s, f);
    /* 7.2 */
    r->t_traction_s = t->tco_interface
                          ? fmax(t->traction_cut_off_s - (BC_T_WARNING_S + r->t_bs2_s), 0.0)
                          : t->traction_cut_off_s;
    r->t_berem_s = fmax(be->t_be_s - r->t_traction_s, 0.0);
    double a1 = fmax(a_est, 0.0), a2 = fmin(a1, A_EST2_MAX_MPS2);
    r->v_delta1_mps = a1 * r->t_traction_s;
    r->v_delta2_mps = be->t_be_s > r->t_traction_s ? a2 * r->t_berem_s : 0.0;
    /* 7.3 */
    double v1 = fmax(v + vd0 + r->v_delta1_mps, vt);
    r->v_bec_mps = v1 + r->v_delta2_mps;
    r->d_bec_m = fmax(v + vd0 + 0.5 * r->v_delta1_mps, vt) * r->t_traction_s +
                 (v1 + 0.5 * r->v_delta2_mps) * r->t_berem_s;
    rc = bc_curve_distance(&p->ebd, r->v_bec_mps, &d);
    if (rc < 0)
        return rc;
    r->ebi_star_m = (R - d) + r->d_bec_m + p->over_m;
    r->sbi2_star_m = r->ebi_star_m + v * r->t_bs2_s;
    /* SBI1 from the SBD (EOA only), T_bs of the combination at the SBD point */
    double t_bs_ind = be->t_bs_s;
    r->sbi1_star_m = NAN;
    r->t_bs1_s = 0.0;
    if (p->is_eoa) {
        rc = bc_curve_distance(&p->sbd, v, &d);
        if (rc < 0)
            return rc;
        const bc_ctx_brakes *bs = bc_ctx_brakes_at(c, d);
        r->t_bs1_s = t_bs1_of(p, bs->t_bs_s, f);
        r->sbi1_star_m = (R - d) + v * r->t_bs1_s;
        if (r->sbi1_star_m >= r->sbi2_star_m)
            t_bs_ind = bs->t_bs_s;
    }
    /* 7.7 FLOI, 7.5 W, 7.6 P (GUI), 7.7 I */
    r->floi_star_m = p->is_eoa ? fmax(r->sbi1_star_m, r->sbi2_star_m) : r->sbi2_star_m;
    r->w_star_m = r->floi_star_m + v * BC_T_WARNING_S;
    r->p_star_m = r->floi_star_m + v * BC_T_DRIVER_S;
    r->gui_m = NAN;
    if (p->has_gui && bc_curve_distance(&p->gui, v, &d) == 0) {
        r->gui_m = (R - d) + (p->is_eoa ? 0.0 : p->over_m);
        r->p_star_m = fmax(r->p_star_m, r->gui_m);
    }
    if (!p->is_eoa)
        r->p_star_m = fmax(r->p_star_m, 0.0);
    double t_ind = fmax(T_INDICATION_FACTOR * t_bs_ind, T_INDICATION_MIN_S);
    if (sc->options.baseline == BC_BASELINE_4_0_0)
        t_ind = (p->fb_available ? T_INDICATION_MIN_S : t_ind) + BC_T_DRIVER_S;
    r->t_indication_s = t_ind;
    r->i_star_m = r->p_star_m + v * t_ind;
    return 0;
}

static double vd0_of(const bc_limits_prep *p, double v_ura_mps)
{
    return p->inhibit_vd0 ? 0.0 : bc_f41_mps(v_ura_mps);
}

double bc_limits_mrsp_at_mps(const bc_limits_prep *p, double x_m)
{
    return bc_ctx_mrsp_mps(&p->ctx, p->ctx.d_ref_m - x_m);
}

/* docs/scenario.md 8.2: V <= V_MRSP(x) + dV(V_MRSP(x)), x the limit's own
 * unclipped value. */
static bool below_ceiling(const bc_limits_prep *p, double v, double x_m, double (*dv)(double))
{
    double vm = bc_limits_mrsp_at_mps(p, x_m);
    return v <= vm + (dv ? dv(vm) : 0.0) + V_TOL_MPS;
}

/* LOA/MRSP lower bound: V > V_target + dV(V_target). */
static bool above_target(const bc_limits_prep *p, double v, double (*dv)(double))
{
    double vt = p->ctx.v_target_mps;
    return p->is_eoa || v > vt + (dv ? dv(vt) : 0.0) + V_TOL_MPS;
}

static void clear_columns(bc_limits_row *r)
{
    r->ebi_m = r->sbi1_m = r->sbi2_m = r->floi_m = r->w_m = r->p_m = r->i_m = NAN;
}

int bc_limits_eval(const bc_limits_prep *p, double v_mps, double a_est_mps2, bc_limits_row *ret)
{
    return bc_limits_eval_fb(p, v_mps, a_est_mps2, 1.0, ret);
}

int bc_limits_eval_fb(const bc_limits_prep *p, double v_mps, double a_est_mps2, double t_bs_factor,
                      bc_limits_row *ret)
{
    const bc_etcs_context *c = &p->ctx;
    bc_limits_row r;
    double d, R = c->d_ref_m, v = v_mps;

    if (!(t_bs_factor >= 0.0 && t_bs_factor <= 1.0))
        return -EINVAL;
    if (!(v >= 0.0 && v <= p->v_est_max_mps + V_TOL_MPS) ||
        !(a_est_mps2 <= p->a_est_max_mps2 || a_est_mps2 <= 0.0))
        return -ERANGE;
    memset(&r, 0, sizeof r);
    r.v_mps = v;
    r.a_safe_mps2 = r.a_expected_mps2 = r.ebd_m = r.sbd_m = NAN;
    /* the curves where they are (EBD from V_target on) */
    double v_ebd =
        v < p->ebd.v_foot_mps && v >= p->ebd.v_foot_mps - V_TOL_MPS ? p->ebd.v_foot_mps : v;
    if (bc_curve_distance(&p->ebd, v_ebd, &d) == 0) {
        r.ebd_m = R - d;
        r.a_safe_mps2 = bc_ctx_a_safe_mps2(c, v, d);
    }
    if (p->is_eoa && bc_curve_distance(&p->sbd, v, &d) == 0) {
        r.sbd_m = R - d;
        r.a_expected_mps2 = bc_ctx_a_expected_mps2(c, v, d);
    }

    clear_columns(&r);
    r.ebi_star_m = r.sbi1_star_m = r.sbi2_star_m = r.floi_star_m = NAN;
    r.w_star_m = r.p_star_m = r.i_star_m = r.gui_m = NAN;
    if (v > p->v_ceiling_max_mps + V_TOL_MPS) {
        *ret = r; /* above every ceiling: no limit exists */
        return 0;
    }
    int rc = row_terms(p, v, a_est_mps2, vd0_of(p, v), t_bs_factor, &r);
    if (rc < 0)
        return rc;
    if (p->fb_available && t_bs_factor != 1.0) {
        /* docs/etcs.md 7.7 / 10: the I limit ignores the feedback (T_bs) */
        bc_limits_row full;
        rc = row_terms(p, v, a_est_mps2, vd0_of(p, v), 1.0, &full);
        if (rc < 0)
            return rc;
        r.t_indication_s = full.t_indication_s;
        r.i_star_m = full.i_star_m;
    }

    /* docs/scenario.md 8.2 */
    bool rs_ok = !p->is_eoa || v >= p->v_release_mps - V_TOL_MPS;
    if (rs_ok && below_ceiling(p, v, r.ebi_star_m, bc_dv_ebi_mps) &&
        above_target(p, v, bc_dv_ebi_mps))
        r.ebi_m = p->has_release ? fmax(r.ebi_star_m, p->d_rsm_m) : r.ebi_star_m;
    if (rs_ok && below_ceiling(p, v, r.floi_star_m, bc_dv_sbi_mps) &&
        above_target(p, v, bc_dv_sbi_mps)) {
        r.floi_m = r.floi_star_m;
        if (!p->has_release || r.sbi2_star_m >= p->d_rsm_m - RSM_TOL_M)
            r.sbi2_m = r.sbi2_star_m;
        if (p->is_eoa && (!p->has_release || r.sbi1_star_m >= p->d_rsm_m - RSM_TOL_M))
            r.sbi1_m = r.sbi1_star_m;
    }
    if (rs_ok && below_ceiling(p, v, r.w_star_m, bc_dv_warning_mps) &&
        above_target(p, v, bc_dv_warning_mps))
        r.w_m = r.w_star_m;
    if (rs_ok && below_ceiling(p, v, r.p_star_m, NULL) && above_target(p, v, NULL)) {
        r.p_m = r.p_star_m;
        r.i_m = r.i_star_m;
    }
    *ret = r;
    return 0;
}

/* docs/etcs.md 7.8: d_P(V_target) with A_est = 0, V_delta0t = f41(V_target), the
 * build-up reduced to the reaction times (4.0.0; 3.3.0: T_be, T_bs), in the
 * max safe front frame (absolute location); f is the A.3.10 factor of
 * T_bs2 (docs/etcs.md 7.8: T_bs_foot = T_bs2 with SB feedback). */
static int p_of_target(const bc_limits_prep *p, double f, double *ret_d_m)
{
    const bc_etcs_context *c = &p->ctx;
    const bc_etcs_train *t = &c->sc.train;
    bool v4 = c->sc.options.baseline == BC_BASELINE_4_0_0;
    double vt = c->v_target_mps, vd0t = vd0_of(p, vt), d;
    int rc = bc_curve_distance(&p->ebd, vt + vd0t, &d);
    if (rc < 0)
        return rc;
    const bc_ctx_brakes *b = bc_ctx_brakes_at(c, d);
    double t_be = v4 ? b->t_be_react_s : b->t_be_s;
    double t_bs = v4 ? b->t_bs_react_s : b->t_bs_s;
    double t_bs2 = t_bs2_of(p, b->t_bs_s, f);
    double t_tr =
        t->tco_interface
            ? fmax(t->traction_cut_off_s - (BC_T_WARNING_S + (p->sb_available ? t_bs : 0.0)), 0.0)
            : t->traction_cut_off_s;
    double t_berem = fmax(t_be - t_tr, 0.0);
    double d_ebi = d - (vt + vd0t) * (t_berem + t_tr);
    double t_bs_foot = p->sb_available && !p->fb_available ? t_bs : t_bs2;
    *ret_d_m = fmin(d_ebi - vt * (BC_T_DRIVER_S + t_bs_foot), c->d_target_m);
    return 0;
}

/* docs/etcs.md 8: the on-board calculated release speed, the largest V with
 * V <= V_EBD(x(V)) - V_delta0rsob(V) and x(V) <= d_EBD(V_target) = SvL,
 * x(V) = d_tripEOA + alpha D41 + D_bec, found by bisection (both sides are
 * monotone in V). 0 if none (no release speed). Capped at the highest MRSP,
 * to which it would be lowered anyway. */
static double onboard_release(const bc_limits_prep *p)
{
    const bc_etcs_context *c = &p->ctx;
    const bc_scenario *sc = &c->sc;
    const bc_track *tr = &sc->track;
    double eoa = tr->target.eoa_m, svl = tr->target.svl_m;
    double alpha = tr->level == 1 ? 1.0 : 0.0;
    /* V_ura: the inaccuracy at the current V_est */
    double v_now = sc->state.v_mps;
    double d_trip = eoa + alpha * sc->train.antenna_offset_m +
                    fmax(2.0 * tr->lrbg_q_locacc_m + 10.0 + 0.1 * (eoa - tr->lrbg_location_m),
                         sc->options.over_m + sc->options.under_m);
    const bc_ctx_brakes *b = bc_ctx_brakes_at(c, fmin(d_trip, svl));
    /* TCO treated as not implemented, T_be not reduced */
    double t_react = fmax(b->t_be_s, sc->train.traction_cut_off_s);
    double lo = 0.0, hi = bc_ctx_mrsp_max_mps(c);

    for (int it = 0; it <= RELEASE_BISECTIONS; it++) {
        double v = it == 0 ? 0.0 : 0.5 * (lo + hi);
        double vd0 = p->inhibit_vd0 ? 0.0 : fmax(bc_f41_mps(v), bc_f41_mps(v_now));
        double x = d_trip + (alpha > 0.0 ? alpha * tr->release.t41_s * (v + vd0) : 0.0) +
                   (v + vd0) * t_react;
        double v_ebd;
        bool ok = x <= svl && bc_curve_speed(&p->ebd, x, &v_ebd) == 0 && v <= v_ebd - vd0;
        if (it == 0) {
            if (!ok)
                return 0.0;
            continue;
        }
        if (ok)
            lo = v;
        else
            hi = v;
    }
    return lo;
}

/* d_RSM = FLOI*(V_release) with A_est = 0, V_delta0 = f41(V_release). */
static int rsm_start(const bc_limits_prep *p, double v_rel, double *ret_m)
{
    bc_limits_row r;
    int rc = row_terms(p, v_rel, 0.0, vd0_of(p, v_rel), 1.0, &r);
    if (rc == 0)
        *ret_m = r.floi_star_m;
    return rc;
}

static int release_init(bc_limits_prep *p)
{
    const bc_scenario *sc = &p->ctx.sc;
    const bc_release_speed *rs = &sc->track.release;
    double v = 0.0;
    p->has_release = false;
    p->v_release_mps = p->v_release_unlowered_mps = 0.0;
    p->d_rsm_m = NAN;
    if (!p->is_eoa)
        return 0;
    switch (rs->kind) {
    case BC_RELEASE_FIXED:
        v = rs->v_mps;
        break;
    case BC_RELEASE_NATIONAL:
        v = sc->nv.v_nvrel_mps;
        break;
    case BC_RELEASE_ONBOARD:
        v = onboard_release(p);
        break;
    default:
        v = 0.0;
    }
    p->v_release_unlowered_mps = v;
    if (!(v > 0.0))
        return 0;
    double d_rsm;
    int rc = rsm_start(p, v, &d_rsm);
    if (rc < 0)
        return rc;
    /* lowered to the lowest MRSP between the RSM start (minus over) and the EOA */
    double R = p->ctx.d_ref_m;
    double vm = bc_ctx_mrsp_min_mps(&p->ctx, R - d_rsm - p->over_m, R);
    if (v > vm + V_TOL_MPS) {
        v = vm;
        rc = rsm_start(p, v, &d_rsm);
        if (rc < 0)
            return rc;
    }
    p->has_release = true;
    p->v_release_mps = v;
    p->d_rsm_m = d_rsm;
    return 0;
}

int bc_limits_prepare(bc_limits_prep *ret, const bc_scenario *sc, double v_est_max_mps,
                      double a_est_max_mps2, bc_etcs_diag *diag)
{
    bc_limits_prep *p = ret;
    int rc;
    if (!(v_est_max_mps >= 0.0) || !isfinite(v_est_max_mps) || !isfinite(a_est_max_mps2))
        return -EINVAL;
    rc = bc_ctx_init(&p->ctx, sc, diag);
    if (rc < 0)
        return rc;
    const bc_etcs_context *c = &p->ctx;
    const bc_national_values *nv = &sc->nv;
    p->is_eoa = sc->track.target.kind == BC_TARGET_EOA_SVL;
    p->has_gui = nv->q_nvguiperm && c->has_normal_service;
    p->inhibit_vd0 =
        nv->q_nvinhsmicperm || sc->options.speed_inaccuracy == BC_SPEED_INACCURACY_NONE;
    p->sb_available = sc->train.sb_command && nv->q_nvsbtsmperm;
    p->fb_available = sc->train.sb_feedback && nv->q_nvsbfbperm;
    p->over_m = sc->options.over_m;
    p->v_est_max_mps = v_est_max_mps;
    p->a_est_max_mps2 = fmax(a_est_max_mps2, 0.0);
    p->d_p_target_m = NAN;

    /* the highest speed a row may need (docs/etcs.md 7.3: V_bec) */
    double vm = bc_ctx_mrsp_max_mps(c), vt = c->v_target_mps;
    p->v_ceiling_max_mps = vm + bc_dv_ebi_mps(vm);
    double v_need = fmax(fmax(v_est_max_mps, p->v_ceiling_max_mps), vt + bc_dv_ebi_mps(vt));
    if (p->is_eoa && sc->track.release.kind == BC_RELEASE_FIXED)
        v_need = fmax(v_need, sc->track.release.v_mps);
    if (p->is_eoa && sc->track.release.kind == BC_RELEASE_NATIONAL)
        v_need = fmax(v_need, nv->v_nvrel_mps);
    double t_be_max = fmax(c->comb[0].t_be_s, c->n_comb > 1 ? c->comb[1].t_be_s : 0.0);
    double a1 = p->a_est_max_mps2, a2 = fmin(a1, A_EST2_MAX_MPS2);
    double v_top = v_need + (p->inhibit_vd0 ? 0.0 : bc_f41_mps(v_need)) +
                   a1 * sc->train.traction_cut_off_s + a2 * t_be_max + V_TOP_MARGIN_MPS;

    if (p->is_eoa) {
        rc = bc_curve_build(&p->ebd, c, BC_DECEL_SAFE, c->d_target_m, 0.0, 0.0, v_top, diag);
        if (rc == 0)
            rc = bc_curve_build(&p->sbd, c, BC_DECEL_EXPECTED, c->d_ref_m, 0.0, 0.0, v_top, diag);
    } else {
        rc = bc_curve_build(&p->ebd, c, BC_DECEL_SAFE, c->d_ref_m, vt + bc_dv_ebi_mps(vt), vt,
                            v_top, diag);
    }
    if (rc < 0)
        return rc;
    if (!p->is_eoa) {
        rc = p_of_target(p, 1.0, &p->d_p_target_m);
        if (rc < 0)
            return rc;
    }
    if (p->has_gui) {
        double d_foot = p->is_eoa ? c->d_ref_m : p->d_p_target_m;
        rc = bc_curve_build(&p->gui, c, BC_DECEL_NORMAL, d_foot, vt, vt, v_top, diag);
        if (rc < 0)
            return rc;
    }
    return release_init(p);
}

int bc_limits_p_target_m(const bc_limits_prep *p, double t_bs_factor, double *ret_d_m)
{
    if (p->is_eoa || !(t_bs_factor >= 0.0 && t_bs_factor <= 1.0))
        return -EINVAL;
    if (!p->fb_available || t_bs_factor == 1.0) {
        *ret_d_m = p->d_p_target_m;
        return 0;
    }
    return p_of_target(p, t_bs_factor, ret_d_m);
}

int bc_limits_current(bc_limits_prep *work, const bc_scenario *sc, bc_limits_row *ret,
                      bc_etcs_diag *diag)
{
    int rc = bc_limits_prepare(work, sc, sc->state.v_mps, sc->state.a_mps2, diag);
    if (rc < 0)
        return rc;
    return bc_limits_eval(work, sc->state.v_mps, sc->state.a_mps2, ret);
}
