/* One onboard supervision cycle: targets of the track, their limits for the
 * current speed, the decision, and the safe reaction (etcs/onboard.h). */
#include "etcs/onboard.h"

#include <errno.h>
#include <math.h>
#include <string.h>

#include "etcs/latch.h"
#include "etcs/margins.h"
#include "physics/units.h"

static const char *const safe_names[BC_SAFE_REASONS] = {
    "none",         "speed_unknown",        "input_invalid", "curves_failed",
    "no_authority", "odometry_implausible", "start_up",
};

const char *bc_safe_reason_name(bc_safe_reason r)
{
    return (r >= 0 && r < BC_SAFE_REASONS) ? safe_names[r] : "?";
}

void bc_onboard_config_default(bc_onboard_config *ret)
{
    ret->max_input_age_s = 0.5;
    ret->standstill_mps = bc_kmh_to_mps(0.05);
}

/* The MRSP including the train's maximum speed, element i. */
static double mrsp_capped_mps(const bc_scenario *sc, int i)
{
    return fmin(sc->track.mrsp[i].speed_mps, sc->train.max_speed_mps);
}

/* Identity of a target within one movement authority (docs/etcs.md 9: the MRDT
 * stays until it is removed, so a target keeps its id while the targets in
 * front of it are passed): 2 i for the MRSP decrease at element i, KEY_END
 * for the EOA/SvL or LOA; the supervision's ids add the MA generation and
 * 1 for the SvL. */
#define KEY_END (2u * BC_ETCS_MAX_PROFILE)

static uint32_t sup_id(const bc_onboard *ob, int i, uint32_t k)
{
    return ((ob->ma_generation & 0xFFFFFFu) << 8) | (ob->target_key[i] + k);
}

/* The targets ahead of the front: every MRSP decrease (nearest first, at
 * most BC_ONBOARD_MAX_MRSP_TARGETS) and the track's EOA/SvL or LOA, with
 * their keys. Returns the count; 0 means no authority ahead. */
static int targets_ahead(const bc_scenario *sc, double front_m, bc_target *ret, uint32_t *ret_key)
{
    int n = 0;
    const bc_track *tr = &sc->track;
    double end_m = tr->target.kind == BC_TARGET_EOA_SVL ? tr->target.eoa_m : tr->target.location_m;
    for (int i = 1; i < tr->n_mrsp && n < BC_ONBOARD_MAX_MRSP_TARGETS; i++) {
        double v = mrsp_capped_mps(sc, i);
        if (tr->mrsp[i].from_m <= front_m || tr->mrsp[i].from_m >= end_m ||
            !(v < mrsp_capped_mps(sc, i - 1)))
            continue;
        ret_key[n] = 2u * (uint32_t)i;
        ret[n++] =
            (bc_target){.kind = BC_TARGET_MRSP, .location_m = tr->mrsp[i].from_m, .speed_mps = v};
    }
    if (end_m > front_m) {
        ret_key[n] = KEY_END;
        ret[n++] = tr->target;
    }
    return n;
}

/* Field by field: padding bytes of copied structs need not agree. */
static bool same_targets(const bc_target *a, int na, const bc_target *b, int nb)
{
    if (na != nb)
        return false;
    for (int i = 0; i < na; i++) {
        if (a[i].kind != b[i].kind || a[i].eoa_m != b[i].eoa_m || a[i].svl_m != b[i].svl_m ||
            a[i].location_m != b[i].location_m || a[i].speed_mps != b[i].speed_mps)
            return false;
    }
    return true;
}

/* docs/etcs.md 7.4 / 10: the SB feedback acts when the SB command is available
 * (sb_command, Q_NVSBTSMPERM) and the feedback too (sb_feedback,
 * Q_NVSBFBPERM), as for the limits (bc_limits_prep.fb_available). */
static bool feedback_available(const bc_scenario *sc)
{
    return sc->train.sb_command && sc->nv.q_nvsbtsmperm && sc->train.sb_feedback &&
           sc->nv.q_nvsbfbperm;
}

int bc_onboard_init(bc_onboard *ob, const bc_scenario *sc, const bc_onboard_config *cfg)
{
    if (!ob || !sc || sc->track.target.kind == BC_TARGET_MRSP)
        return -EINVAL;
    memset(ob, 0, sizeof *ob);
    if (cfg)
        ob->cfg = *cfg;
    else
        bc_onboard_config_default(&ob->cfg);
    ob->sc = *sc;
    bc_sup_config_from_model(&sc->train, &sc->nv, &ob->sup_cfg);
    bc_sup_init(&ob->sup);
    ob->fb_available = feedback_available(sc);
    bc_sbfb_init(&ob->sbfb);
    ob->curves_dirty = true;
    return 0;
}

/* Whether two tracks define the same targets (the end of authority and the
 * MRSP profile, whose element indexes are the MRSP targets' keys): a
 * movement authority repeated unchanged keeps the target ids, so that it
 * does not remove the MRDT (docs/etcs.md 9, Table 16 [3]). Field by field, as
 * same_targets. */
static bool same_target_identities(const bc_track *a, const bc_track *b)
{
    if (!same_targets(&a->target, 1, &b->target, 1) || a->n_mrsp != b->n_mrsp)
        return false;
    for (int i = 0; i < a->n_mrsp; i++)
        if (a->mrsp[i].from_m != b->mrsp[i].from_m || a->mrsp[i].speed_mps != b->mrsp[i].speed_mps)
            return false;
    return true;
}

int bc_onboard_set_track(bc_onboard *ob, const bc_track *track)
{
    if (!ob || !track || track->target.kind == BC_TARGET_MRSP)
        return -EINVAL;
    if (!same_target_identities(&ob->sc.track, track))
        ob->ma_generation++;
    ob->sc.track = *track;
    ob->curves_dirty = true;
    return 0;
}

int bc_onboard_can_stop_before(bc_onboard *ob, const bc_track *t, double front_m, double over_m,
                               double under_m, double v_mps, double a_mps2)
{
    if (!ob || !t || t->target.kind == BC_TARGET_MRSP)
        return -EINVAL;
    bc_track saved = ob->sc.track;
    ob->sc.track = *t;
    ob->sc.state.front_m = front_m;
    ob->sc.state.v_mps = v_mps;
    ob->sc.state.a_mps2 = a_mps2;
    ob->sc.options.over_m = over_m;
    ob->sc.options.under_m = under_m;
    double v_top =
        fmax(v_mps, ob->sc.train.max_speed_mps + bc_dv_ebi_mps(ob->sc.train.max_speed_mps));
    int rc = bc_target_limits_rebuild(&ob->work, &ob->sc, &t->target, 1, v_top, fmax(a_mps2, 0.0));
    double ebi_star = ob->work.row[0].ebi_star_m;
    ob->sc.track = saved;
    ob->curves_dirty = true; /* the work area holds the trial: the next cycle rebuilds */
    if (rc < 0)
        return 0;
    /* the SvL/LOA EBI is supervised against the max safe front; the rows
     * carry the over of the estimated front (limit_locations) */
    double r = t->target.kind == BC_TARGET_EOA_SVL ? t->target.eoa_m : t->target.location_m;
    return !isfinite(ebi_star) || front_m < r - ebi_star ? 1 : 0;
}

int bc_onboard_set_train(bc_onboard *ob, const bc_etcs_train *train)
{
    if (!ob || !train)
        return -EINVAL;
    ob->sc.train = *train;
    bc_sup_config_from_model(&ob->sc.train, &ob->sc.nv, &ob->sup_cfg);
    ob->fb_available = feedback_available(&ob->sc);
    ob->curves_dirty = true;
    return 0;
}

static double target_location(const bc_target *t)
{
    return t->kind == BC_TARGET_EOA_SVL ? t->eoa_m : t->location_m;
}

double bc_onboard_target_location_m(const bc_onboard *ob, int i)
{
    if (i < 0 || i >= ob->n_targets)
        return NAN;
    return target_location(&ob->targets[i]);
}

/* Which limit of a row a speed is searched for. */
typedef enum { LIM_P, LIM_W, LIM_SBI, LIM_EBI } lim_kind;

static double row_limit(const bc_limits_row *r, lim_kind k)
{
    switch (k) {
    case LIM_P:
        return r->p_star_m;
    case LIM_W:
        return r->w_star_m;
    case LIM_SBI:
        return r->floi_star_m;
    case LIM_EBI:
        return r->ebi_star_m;
    }
    return NAN;
}

/* The highest speed at which the estimated front, dist_m before the target's
 * reference location, is not beyond limit k (its distance before R grows
 * with speed): bisection over [v_lo, v_hi] on the prepared curves
 * (SUBSET-026 3.13.9.3 limits as speed-dependent locations). */
static double speed_at(const bc_target_limits *w, int i, lim_kind k, double dist_m, double v_lo,
                       double v_hi, double a_mps2)
{
    bc_limits_row r;
    if (bc_target_limits_query(w, i, v_hi, a_mps2, &r) == 0 && row_limit(&r, k) <= dist_m)
        return v_hi;
    if (bc_target_limits_query(w, i, v_lo, a_mps2, &r) != 0 || !(row_limit(&r, k) <= dist_m))
        return v_lo;
    for (int it = 0; it < 40; it++) {
        double mid = 0.5 * (v_lo + v_hi);
        if (bc_target_limits_query(w, i, mid, a_mps2, &r) == 0 && row_limit(&r, k) <= dist_m)
            v_lo = mid;
        else
            v_hi = mid;
    }
    return v_lo;
}

static double loc_or_inf(double ref_m, double before_m)
{
    return isfinite(before_m) ? ref_m - before_m : INFINITY;
}

/* The limit locations of a supervision target of kind k from a row at
 * speed v (docs/etcs.md 7.3 - 7.7): the EOA from SBI1 for destfront, the SvL and
 * MRSP/LOA targets from the EBD chain for dmaxsafefront (the over the rows
 * carry for the estimated front comes off again). */
static void limit_locations(bc_sup_target_kind k, double R, const bc_limits_row *r, double v,
                            double over, bc_sup_target *s)
{
    double base = NAN;
    switch (k) {
    case BC_SUP_TARGET_MRSP:
    case BC_SUP_TARGET_LOA:
        base = fmax(r->p_star_m - over, 0.0); /* P not beyond the target (7.6) */
        s->d_p_m = loc_or_inf(R, base);
        s->d_i_m = loc_or_inf(R, base + v * r->t_indication_s);
        s->d_w_m = loc_or_inf(R, r->w_star_m - over);
        s->d_sbi_m = loc_or_inf(R, r->sbi2_star_m - over);
        s->d_ebi_m = loc_or_inf(R, r->ebi_star_m - over);
        return;
    case BC_SUP_TARGET_EOA:
        base = r->sbi1_star_m;
        s->d_ebi_m = INFINITY;
        break;
    case BC_SUP_TARGET_SVL:
        base = r->sbi2_star_m - over;
        s->d_ebi_m = loc_or_inf(R, r->ebi_star_m - over);
        break;
    }
    s->d_sbi_m = loc_or_inf(R, base);
    s->d_w_m = loc_or_inf(R, base + v * BC_T_WARNING_S);
    s->d_p_m = loc_or_inf(R, base + v * BC_T_DRIVER_S);
    s->d_i_m = loc_or_inf(R, base + v * (BC_T_DRIVER_S + r->t_indication_s));
}

/* The supervision's view of target i (one for MRSP/LOA, EOA and SvL for an
 * EOA/SvL pair) at the current speed v. d_P(V_target) of an MRSP/LOA
 * target is that of docs/etcs.md 7.8 (bc_limits_p_target_m), with the cycle's
 * A.3.10 factor f. */
static int sup_targets_of(const bc_onboard *ob, int i, const bc_limits_row *r, double v,
                          double over, double f, bc_sup_target *out)
{
    const bc_target *t = &ob->targets[i];
    const bc_limits_prep *p = &ob->work.prep[i];
    double R = target_location(t);
    if (t->kind != BC_TARGET_EOA_SVL) {
        bc_sup_target *s = &out[0];
        bc_sup_target_kind k = t->kind == BC_TARGET_LOA ? BC_SUP_TARGET_LOA : BC_SUP_TARGET_MRSP;
        bc_sup_target_init(s, sup_id(ob, i, 0u), k);
        s->v_target_mps = t->speed_mps;
        s->d_target_m = R;
        limit_locations(k, R, r, v, over, s);
        double d_p;
        s->d_p_vt_m = bc_limits_p_target_m(p, f, &d_p) == 0 && isfinite(d_p) ? d_p : R;
        return 1;
    }
    /* EOA: the SBD chain with destfront (7.4-7.7) */
    bc_sup_target *e = &out[0];
    bc_sup_target_init(e, sup_id(ob, i, 0u), BC_SUP_TARGET_EOA);
    e->d_target_m = t->eoa_m;
    e->v_release_mps = p->has_release ? p->v_release_mps : 0.0;
    limit_locations(BC_SUP_TARGET_EOA, R, r, v, over, e);
    e->d_p_vt_m = t->eoa_m;
    e->d_rsm_m = p->has_release ? loc_or_inf(R, p->d_rsm_m) : INFINITY;
    /* SvL: the EBD chain with dmaxsafefront */
    bc_sup_target *s = &out[1];
    bc_sup_target_init(s, sup_id(ob, i, 1u), BC_SUP_TARGET_SVL);
    s->d_target_m = t->svl_m;
    s->v_release_mps = e->v_release_mps;
    limit_locations(BC_SUP_TARGET_SVL, R, r, v, over, s);
    s->d_p_vt_m = t->svl_m;
    return 2;
}

/* docs/etcs.md 9, MRDT masking: for every candidate MRDT m, the I location of
 * each other target j at m's target speed (A_est = 0; d_I_at_vt[m]), which
 * the supervision compares with m's d_P(V_target) (docs/etcs.md 7.8). Only a
 * target with a lower target speed has an I at that speed (its limits exist
 * above its own target speed; an EOA/SvL I also needs the speed at or above
 * the release speed); the others stay +INFINITY (never masked). One query
 * per target and speed: at most (n - 1) n / 2 for n owners, each a few
 * binary searches. */
static void masking_locations(const bc_onboard *ob, bc_sup_target *st, const int *owner, int ns,
                              double over)
{
    for (int m = 0; m < ns; m++) {
        double vt = st[m].v_target_mps;
        int queried = -1;
        bool ok = false;
        bc_limits_row r;
        for (int j = 0; j < ns; j++) {
            if (owner[j] == owner[m] || !(st[j].v_target_mps < vt))
                continue;
            if (owner[j] != queried) {
                queried = owner[j];
                ok = bc_target_limits_query(&ob->work, owner[j], vt, 0.0, &r) == 0 && !isnan(r.p_m);
            }
            if (!ok)
                continue;
            bc_sup_target l = st[j];
            limit_locations(st[j].kind, target_location(&ob->targets[owner[j]]), &r, vt, over, &l);
            st[j].d_i_at_vt_m[m] = l.d_i_m;
        }
    }
}

/* The safe reaction (docs/daemon.md): Intervention with the emergency brake
 * commanded; the supervision's own state is kept for when inputs return. */
static void safe_reaction(const bc_onboard *ob, bc_safe_reason why, bc_onboard_output *o)
{
    o->monitoring = ob->sup.monitoring;
    o->status = BC_SUP_INTERVENTION;
    o->warning = false;
    o->tco = true;
    o->sb = false;
    o->eb = true;
    o->safe_reason = why;
    o->trip = ob->tripped;
}

static bool inputs_valid(const bc_onboard_inputs *in)
{
    /* the input latch's bounds (etcs/latch.h), so that what it accepts the
     * cycle accepts */
    return isfinite(in->t_s) && isfinite(in->odometry_t_s) && bc_input_speed_ok(in->v_mps) &&
           bc_input_accel_ok(in->a_mps2) && isfinite(in->front_m) && isfinite(in->over_m) &&
           in->over_m >= 0.0 && isfinite(in->under_m) && in->under_m >= 0.0;
}

static void clear_output(const bc_onboard *ob, bc_onboard_output *o)
{
    memset(o, 0, sizeof *o);
    o->cycle = ob->cycle;
    o->v_mrsp_mps = o->v_permitted_mps = o->v_warning_mps = o->v_sbi_mps = o->v_ebi_mps = NAN;
    o->v_release_mps = o->v_target_mps = o->target_distance_m = o->indication_distance_m = NAN;
    o->mrdt = -1;
    o->n_targets = ob->n_targets;
    o->t_bs_factor = 1.0;
}

/* The speeds at the front (docs/etcs.md 7.10 in spirit: the highest speed not
 * beyond each limit of every target, and the ceiling limits). */
static void front_speeds(const bc_onboard *ob, double v_mrsp, double a, double *vp_target,
                         bc_onboard_output *o)
{
    double vp = v_mrsp, vw = v_mrsp + bc_dv_warning_mps(v_mrsp);
    double vs = v_mrsp + bc_dv_sbi_mps(v_mrsp), ve = v_mrsp + bc_dv_ebi_mps(v_mrsp);
    const double front = ob->sc.state.front_m;
    for (int i = 0; i < ob->n_targets; i++) {
        vp_target[i] = v_mrsp;
        if (ob->work.rc[i] < 0)
            continue;
        const bc_target *t = &ob->targets[i];
        double dist = target_location(t) - front;
        double lo = t->kind == BC_TARGET_EOA_SVL ? 0.0 : t->speed_mps;
        double hi = ob->work.prep[i].v_est_max_mps;
        vp_target[i] = fmin(v_mrsp, speed_at(&ob->work, i, LIM_P, dist, lo, fmin(hi, v_mrsp), a));
        vp = fmin(vp, vp_target[i]);
        vw = fmin(vw, speed_at(&ob->work, i, LIM_W, dist, lo, fmin(hi, vw), a));
        vs = fmin(vs, speed_at(&ob->work, i, LIM_SBI, dist, lo, fmin(hi, vs), a));
        ve = fmin(ve, speed_at(&ob->work, i, LIM_EBI, dist, lo, fmin(hi, ve), a));
    }
    o->v_permitted_mps = vp;
    o->v_warning_mps = vw;
    o->v_sbi_mps = vs;
    o->v_ebi_mps = ve;
}

/* A.3.10 (docs/etcs.md 10): run the feedback with this cycle's brake pipe
 * pressure and the previous cycle's monitoring type (the limits need
 * T_bs1/T_bs2 before the supervision runs) and return its factor on T_bs.
 * Without the feedback, or without a valid pressure (a rejected sample:
 * NaN, time going back), the factor is 1: the full T_bs, on the safe
 * side. */
static double feedback_factor(bc_onboard *ob, const bc_onboard_inputs *in)
{
    bc_sbfb_output fo;
    if (!ob->fb_available || !in->have_brake_pipe ||
        bc_sbfb_cycle(&ob->sbfb, in->t_s, in->p_bp_kpa, ob->sup.monitoring, &fo) < 0)
        return 1.0;
    return bc_sbfb_t_bs_factor(&fo);
}

/* A.3.10 display locks (docs/etcs.md 10): the displayed permitted speed, SBI
 * speed and target distance of *o replaced by the displayed values. */
static void display_locks(bc_onboard *ob, uint32_t mrdt_id, bool has_mrdt, bc_onboard_output *o)
{
    bc_sbfb_display c = {o->v_permitted_mps, o->v_sbi_mps, has_mrdt ? o->target_distance_m : 0.0};
    bc_sbfb_display d;
    if (bc_sbfb_display_update(&ob->sbfb, &c, has_mrdt, mrdt_id, &d) < 0)
        return; /* a NaN computed value: displayed as computed */
    o->v_permitted_mps = d.v_permitted_mps;
    o->v_sbi_mps = d.v_sbi_mps;
    if (has_mrdt)
        o->target_distance_m = d.target_distance_m;
    o->display_locked = bc_sbfb_display_locked(&ob->sbfb);
}

/* docs/etcs.md 9, train trip condition: level 2 dminsafefront, level 1 the min
 * safe antenna position (dminsafefront - antenna offset), beyond the EOA or
 * the LOA location. */
static bool trip_condition(const bc_scenario *sc, const bc_onboard_inputs *in)
{
    const bc_target *t = &sc->track.target;
    double end_m = t->kind == BC_TARGET_EOA_SVL ? t->eoa_m : t->location_m;
    double d_min = in->front_m - in->under_m;
    if (sc->track.level == 1)
        d_min -= sc->train.antenna_offset_m;
    return d_min > end_m;
}

/* The trip status of this cycle (bc_onboard_cycle, docs/etcs.md 9): set when the
 * condition starts to hold, ended by the acknowledgement at standstill. */
static void trip_update(bc_onboard *ob, const bc_onboard_inputs *in, bool standstill)
{
    bool cond = trip_condition(&ob->sc, in);
    if (cond && !ob->trip_cond_prev)
        ob->tripped = true;
    else if (ob->tripped && standstill && in->trip_acknowledged)
        ob->tripped = false;
    ob->trip_cond_prev = cond;
}

/* While tripped: emergency brake, traction cut-off, Intervention. */
static void trip_apply(const bc_onboard *ob, bc_onboard_output *o)
{
    o->trip = ob->tripped;
    if (!ob->tripped)
        return;
    o->status = BC_SUP_INTERVENTION;
    o->warning = false;
    o->tco = true;
    o->sb = false;
    o->eb = true;
}

int bc_onboard_cycle(bc_onboard *ob, const bc_onboard_inputs *in, bc_onboard_output *ret)
{
    if (!ob || !in || !ret)
        return -EINVAL;
    ob->cycle++;
    clear_output(ob, ret);
    if (in->have_odometry && in->odometry_implausible) {
        safe_reaction(ob, BC_SAFE_ODOMETRY_IMPLAUSIBLE, ret);
        return 0;
    }
    if (!in->have_odometry || !(in->t_s - in->odometry_t_s <= ob->cfg.max_input_age_s)) {
        safe_reaction(ob, BC_SAFE_SPEED_UNKNOWN, ret);
        return 0;
    }
    if (!inputs_valid(in)) {
        safe_reaction(ob, BC_SAFE_INPUT_INVALID, ret);
        return 0;
    }
    const bool standstill = in->v_mps <= ob->cfg.standstill_mps;
    trip_update(ob, in, standstill);
    bc_scenario *sc = &ob->sc;
    sc->state.front_m = in->front_m;
    sc->state.v_mps = in->v_mps;
    sc->state.a_mps2 = in->a_mps2;
    sc->options.over_m = in->over_m;
    sc->options.under_m = in->under_m;

    bc_target ahead[BC_ONBOARD_MAX_MRSP_TARGETS + 1];
    uint32_t keys[BC_ONBOARD_MAX_MRSP_TARGETS + 1];
    int n = targets_ahead(sc, in->front_m, ahead, keys);
    bool updated = !same_targets(ahead, n, ob->targets, ob->n_targets) || ob->curves_dirty;
    memcpy(ob->targets, ahead, (size_t)n * sizeof *ahead);
    memcpy(ob->target_key, keys, (size_t)n * sizeof *keys);
    ob->n_targets = n;
    ret->n_targets = n;
    ret->curves_changed = updated;
    ob->curves_dirty = false;
    if (n == 0) {
        safe_reaction(ob, BC_SAFE_NO_AUTHORITY, ret);
        return 0;
    }
    double v_top =
        fmax(in->v_mps, sc->train.max_speed_mps + bc_dv_ebi_mps(sc->train.max_speed_mps));
    double f = feedback_factor(ob, in);
    ret->t_bs_factor = f;
    if (bc_target_limits_rebuild_fb(&ob->work, sc, ob->targets, n, v_top, fmax(in->a_mps2, 0.0),
                                    f) < 0) {
        safe_reaction(ob, BC_SAFE_CURVES_FAILED, ret);
        return 0;
    }

    bc_sup_target st[BC_SUP_MAX_TARGETS];
    int owner[BC_SUP_MAX_TARGETS];
    int ns = 0;
    for (int i = 0; i < n; i++) {
        int k = sup_targets_of(ob, i, &ob->work.row[i], in->v_mps, in->over_m, f, &st[ns]);
        for (int j = 0; j < k; j++)
            owner[ns + j] = i;
        ns += k;
    }
    masking_locations(ob, st, owner, ns, in->over_m);
    const double v_mrsp = bc_ctx_mrsp_mps(&ob->work.prep[0].ctx, in->front_m);
    bc_sup_input si = {
        .v_est_mps = in->v_mps,
        .d_est_front_m = in->front_m,
        .d_max_safe_front_m = in->front_m + in->over_m,
        .d_min_safe_front_m = in->front_m - in->under_m,
        .standstill = standstill,
        .v_mrsp_mps = v_mrsp,
        .targets_updated = updated,
        .n_targets = ns,
        .targets = st,
    };
    double vp_target[BC_ONBOARD_MAX_MRSP_TARGETS + 1];
    front_speeds(ob, v_mrsp, fmax(in->a_mps2, 0.0), vp_target, ret);
    for (int j = 0; j < ns; j++)
        st[j].v_permitted_mps = vp_target[owner[j]];
    bc_sup_output so;
    if (bc_sup_cycle(&ob->sup, &ob->sup_cfg, &si, &so) < 0) {
        safe_reaction(ob, BC_SAFE_INPUT_INVALID, ret);
        return 0;
    }
    ret->monitoring = so.monitoring;
    ret->status = so.status;
    ret->warning = so.warning;
    ret->tco = so.tco;
    ret->sb = so.sb;
    ret->eb = so.eb;
    ret->v_mrsp_mps = v_mrsp;
    const bc_target *last = &ob->targets[n - 1];
    if (last->kind == BC_TARGET_EOA_SVL && ob->work.prep[n - 1].has_release)
        ret->v_release_mps = ob->work.prep[n - 1].v_release_mps;
    if (so.mrdt_index >= 0) {
        const bc_sup_target *m = &st[so.mrdt_index];
        ret->mrdt = owner[so.mrdt_index];
        ret->v_target_mps = m->v_target_mps;
        ret->target_distance_m = so.target_distance_m;
        double front = m->kind == BC_SUP_TARGET_EOA ? in->front_m : in->front_m + in->over_m;
        ret->indication_distance_m = fmax(m->d_i_m - front, 0.0);
    }
    if (ob->fb_available)
        display_locks(ob, so.mrdt_index >= 0 ? st[so.mrdt_index].id : 0u, so.mrdt_index >= 0, ret);
    trip_apply(ob, ret);
    return 0;
}

int bc_onboard_sample_curves(const bc_onboard *ob, int i, double dv_mps, int n, bc_curve_point *ret)
{
    if (!ob || !ret || i < 0 || i >= ob->n_targets || n < 1 || !(dv_mps > 0.0) ||
        ob->work.rc[i] < 0)
        return -EINVAL;
    int k = 0;
    for (; k < n; k++) {
        bc_limits_row r;
        double v = dv_mps * (double)k;
        if (bc_target_limits_query(&ob->work, i, v, 0.0, &r) < 0)
            break;
        bool eoa = ob->targets[i].kind == BC_TARGET_EOA_SVL;
        ret[k] = (bc_curve_point){v,     r.ebd_m, r.ebi_m, r.sbd_m, eoa ? r.sbi1_m : r.sbi2_m,
                                  r.w_m, r.p_m,   r.i_m};
    }
    return k;
}

int bc_onboard_restore_trip(bc_onboard *ob)
{
    if (!ob)
        return -EINVAL;
    ob->tripped = true;
    ob->trip_cond_prev = true;
    return 0;
}
