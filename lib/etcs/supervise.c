/* Supervision statuses, commands, monitoring types and the most relevant
 * displayed target (SUBSET-026 3.13.10, docs/etcs.md 9).
 *
 * Every triggering and revocation table of docs/etcs.md 9 is data below, one
 * row per table line, and one evaluator runs them. A table is evaluated per
 * "unit": the ceiling (CSM), each MRSP/LOA target below V_MRSP and the
 * EOA/SvL pair (TSM), the release speed (RSM). A command or status is
 * triggered when any unit triggers it and revoked only when every unit
 * allows it (SUBSET-026 3.13.10.2, docs/etcs.md 9 general rules). */
#include "etcs/supervise.h"

#include <errno.h>
#include <math.h>
#include <stddef.h>

#include "etcs/margins.h"

#define CMD_TCO 1u
#define CMD_SB 2u
#define CMD_EB 4u
#define ST(s) (1u << (s))
#define ST_O_W_I (ST(BC_SUP_OVERSPEED) | ST(BC_SUP_WARNING) | ST(BC_SUP_INTERVENTION))

/* Speed bounds of a table row. VT is the unit's own speed: V_target of an
 * MRSP/LOA target, V_release of the EOA/SvL pair (0 if none or >= V_MRSP) and
 * of RSM. VM is V_MRSP; _W/_SBI/_EBI add dV_warning/dV_sbi/dV_ebi of that
 * speed (docs/etcs.md 6). */
typedef enum {
    B_MINUS_INF,
    B_VT,
    B_VT_W,
    B_VT_SBI,
    B_VT_EBI,
    B_VM,
    B_VM_W,
    B_VM_SBI,
    B_VM_EBI,
    B_PLUS_INF,
} bound;

enum { P_I = 0, P_P, P_W, P_SBI, P_EBI, P_N };

/* "passed X" flags of a unit; a row's location condition is the set of
 * flags that must be set and the set that must be clear (0, 0: any). */
#define F_I (1u << P_I)
#define F_P (1u << P_P)
#define F_W (1u << P_W)
#define F_SBI (1u << P_SBI)
#define F_EBI (1u << P_EBI)

/* Triggering row: lo < V_est <= hi (lo <= V_est <= hi if lo_incl). */
typedef struct trig_row {
    const char *id;
    bound lo;
    bool lo_incl;
    bound hi;
    unsigned passed, not_passed;
    unsigned cmd;
    bc_sup_status status;
} trig_row;

typedef enum {
    EB_KEEP,               /* the row does not revoke EB */
    EB_REVOKE,             /* r0 */
    EB_IF_NVEMRRLS,        /* only if Q_NVEMRRLS allows */
    EB_IF_VT0_OR_NVEMRRLS, /* r1: always for VT = 0, else only if Q_NVEMRRLS */
} eb_rule;

/* Revocation row: standstill (r0), or a speed range and location. */
typedef struct rev_row {
    const char *id;
    bool standstill;
    bound lo;
    bool lo_incl;
    bound hi;
    unsigned passed, not_passed;
    unsigned cmd; /* TCO / SB revoked */
    eb_rule eb;
    unsigned statuses;
} rev_row;

typedef struct table {
    const trig_row *trig;
    size_t n_trig;
    const rev_row *rev;
    size_t n_rev;
} table;

#define N_OF(a) (sizeof(a) / sizeof((a)[0]))

/* SUBSET-026 3.13.10.3, CSM (docs/etcs.md 9): the ceiling limits of V_MRSP. */
static const trig_row csm_trig[] = {
    /* id  speed range: lo, lo inclusive, hi   passed, not passed  command  status */
    {"t1", B_MINUS_INF, true, B_VM, 0, 0, 0, BC_SUP_NORMAL},
    {"t2", B_VM, false, B_PLUS_INF, 0, 0, 0, BC_SUP_OVERSPEED},
    {"t3", B_VM_W, false, B_PLUS_INF, 0, 0, 0, BC_SUP_WARNING},
    {"t4", B_VM_SBI, false, B_PLUS_INF, 0, 0, CMD_SB, BC_SUP_INTERVENTION},
    {"t5", B_VM_EBI, false, B_PLUS_INF, 0, 0, CMD_EB, BC_SUP_INTERVENTION},
};
static const rev_row csm_rev[] = {
    {"r0", true, B_MINUS_INF, true, B_PLUS_INF, 0, 0, 0, EB_REVOKE, ST(BC_SUP_INTERVENTION)},
    {"r1", false, B_MINUS_INF, true, B_VM, 0, 0, CMD_SB, EB_IF_NVEMRRLS, ST_O_W_I},
};

/* SUBSET-026 3.13.10.4, TSM for an MRSP or LOA target (docs/etcs.md 9), limits
 * compared with dmaxsafefront. */
static const trig_row tsm_mrsp_trig[] = {
    {"t3", B_VT, false, B_VM, F_I, F_P, 0, BC_SUP_INDICATION},
    {"t4", B_VT, false, B_VM, F_P, 0, 0, BC_SUP_OVERSPEED},
    {"t6", B_VM, false, B_VM_W, 0, F_W, 0, BC_SUP_OVERSPEED},
    {"t7", B_VT_W, false, B_VM_W, F_W, 0, CMD_TCO, BC_SUP_WARNING},
    {"t9", B_VM_W, false, B_VM_SBI, 0, F_SBI, CMD_TCO, BC_SUP_WARNING},
    {"t10", B_VT_SBI, false, B_VM_SBI, F_SBI, 0, CMD_SB, BC_SUP_INTERVENTION},
    {"t12", B_VM_SBI, false, B_VM_EBI, 0, F_EBI, CMD_SB, BC_SUP_INTERVENTION},
    {"t13", B_VT_EBI, false, B_VM_EBI, F_EBI, 0, CMD_EB, BC_SUP_INTERVENTION},
    {"t15", B_VM_EBI, false, B_PLUS_INF, 0, 0, CMD_EB, BC_SUP_INTERVENTION},
};
static const rev_row tsm_mrsp_rev[] = {
    {"r0", true, B_MINUS_INF, true, B_PLUS_INF, 0, 0, 0, EB_REVOKE, ST(BC_SUP_INTERVENTION)},
    {"r1", false, B_MINUS_INF, true, B_VT, 0, 0, CMD_TCO | CMD_SB, EB_IF_VT0_OR_NVEMRRLS, ST_O_W_I},
    {"r3", false, B_VT, false, B_VM, 0, F_P, CMD_TCO | CMD_SB, EB_IF_NVEMRRLS, ST_O_W_I},
};

/* SUBSET-026 3.13.10.4, TSM for the EOA/SvL pair with release speed
 * (docs/etcs.md 9): "passed X" is dmaxsafefront > d_X of the SvL or destfront >
 * d_X of the EOA; the EBI is the SvL's, with dmaxsafefront. */
static const trig_row tsm_eoa_trig[] = {
    {"t0", B_VT, true, B_VT, F_I, 0, 0, BC_SUP_INDICATION},
    {"t1", B_VT, true, B_VT, F_P, 0, 0, BC_SUP_OVERSPEED},
    {"t2", B_VT, true, B_VT, F_W, 0, CMD_TCO, BC_SUP_WARNING},
    {"t3", B_VT, false, B_VM, F_I, F_P, 0, BC_SUP_INDICATION},
    {"t4", B_VT, false, B_VM, F_P, 0, 0, BC_SUP_OVERSPEED},
    {"t6", B_VM, false, B_VM_W, 0, F_W, 0, BC_SUP_OVERSPEED},
    {"t7", B_VT, false, B_VM_W, F_W, 0, CMD_TCO, BC_SUP_WARNING},
    {"t9", B_VM_W, false, B_VM_SBI, 0, F_SBI, CMD_TCO, BC_SUP_WARNING},
    {"t10", B_VT, false, B_VM_SBI, F_SBI, 0, CMD_SB, BC_SUP_INTERVENTION},
    {"t12", B_VM_SBI, false, B_VM_EBI, 0, F_EBI, CMD_SB, BC_SUP_INTERVENTION},
    {"t13", B_VT, false, B_VM_EBI, F_EBI, 0, CMD_EB, BC_SUP_INTERVENTION},
    {"t15", B_VM_EBI, false, B_PLUS_INF, 0, 0, CMD_EB, BC_SUP_INTERVENTION},
};
static const rev_row tsm_eoa_rev[] = {
    {"r0", true, B_MINUS_INF, true, B_PLUS_INF, 0, 0, 0, EB_REVOKE, ST(BC_SUP_INTERVENTION)},
    {"r1", false, B_MINUS_INF, true, B_VT, 0, 0, CMD_TCO | CMD_SB, EB_IF_VT0_OR_NVEMRRLS, ST_O_W_I},
    {"r3", false, B_VT, false, B_VM, 0, F_P, CMD_TCO | CMD_SB, EB_IF_NVEMRRLS, ST_O_W_I},
};

/* SUBSET-026 3.13.10.5, RSM (docs/etcs.md 9). r1 also revokes an SB command kept
 * from CSM, and with it the Intervention it backs (TCO and an SB from TSM
 * are revoked on entry): RSM has no SB row of its own, and without this an
 * SB kept from CSM would never be revoked (project rule,
 * docs/supervision.md). An EB still holds the Intervention (apply). */
static const trig_row rsm_trig[] = {
    {"t1", B_MINUS_INF, true, B_VT, 0, 0, 0, BC_SUP_INDICATION},
    {"t2", B_VT, false, B_PLUS_INF, 0, 0, CMD_EB, BC_SUP_INTERVENTION},
};
static const rev_row rsm_rev[] = {
    {"r0", true, B_MINUS_INF, true, B_PLUS_INF, 0, 0, 0, EB_REVOKE, ST(BC_SUP_INTERVENTION)},
    {"r1", false, B_MINUS_INF, true, B_VT, 0, 0, CMD_TCO | CMD_SB, EB_KEEP, ST_O_W_I},
};

static const table csm_table = {csm_trig, N_OF(csm_trig), csm_rev, N_OF(csm_rev)};
static const table tsm_mrsp_table = {tsm_mrsp_trig, N_OF(tsm_mrsp_trig), tsm_mrsp_rev,
                                     N_OF(tsm_mrsp_rev)};
static const table tsm_eoa_table = {tsm_eoa_trig, N_OF(tsm_eoa_trig), tsm_eoa_rev,
                                    N_OF(tsm_eoa_rev)};
static const table rsm_table = {rsm_trig, N_OF(rsm_trig), rsm_rev, N_OF(rsm_rev)};

/* One supervised unit of a cycle. */
typedef struct unit {
    double vt;
    unsigned passed; /* F_ flags */
} unit;

typedef struct cycle {
    double v, vm;
    bool standstill;
    bool q_nvemrrls;
} cycle;

/* What the units of one cycle ask for: triggers OR-ed, revocations
 * AND-ed. */
typedef struct verdict {
    unsigned trig_cmd, trig_st, rev_cmd, rev_st;
    int n_units;
} verdict;

/* The EOA and SvL of the target list (index or -1) and their release
 * speed. */
typedef struct pair {
    int eoa, svl;
    double v_release;
} pair;

static double bound_value(bound b, double vt, double vm)
{
    switch (b) {
    case B_MINUS_INF:
        return -INFINITY;
    case B_VT:
        return vt;
    case B_VT_W:
        return vt + bc_dv_warning_mps(vt);
    case B_VT_SBI:
        return vt + bc_dv_sbi_mps(vt);
    case B_VT_EBI:
        return vt + bc_dv_ebi_mps(vt);
    case B_VM:
        return vm;
    case B_VM_W:
        return vm + bc_dv_warning_mps(vm);
    case B_VM_SBI:
        return vm + bc_dv_sbi_mps(vm);
    case B_VM_EBI:
        return vm + bc_dv_ebi_mps(vm);
    case B_PLUS_INF:
        return INFINITY;
    }
    return NAN;
}

static bool speed_in(const cycle *c, double vt, bound lo, bool lo_incl, bound hi)
{
    double l = bound_value(lo, vt, c->vm);
    double h = bound_value(hi, vt, c->vm);
    return (lo_incl ? c->v >= l : c->v > l) && c->v <= h;
}

static bool where_holds(unsigned passed, unsigned not_passed, unsigned flags)
{
    return (flags & passed) == passed && (flags & not_passed) == 0u;
}

static bool eb_revocable(eb_rule r, const cycle *c, double vt)
{
    switch (r) {
    case EB_KEEP:
        return false;
    case EB_REVOKE:
        return true;
    case EB_IF_NVEMRRLS:
        return c->q_nvemrrls;
    case EB_IF_VT0_OR_NVEMRRLS:
        return vt == 0.0 || c->q_nvemrrls;
    }
    return false;
}

/* One unit against one table (SUBSET-026 3.13.10.3 - 3.13.10.5), folded
 * into *acc: any triggering row triggers, a revocation needs every unit
 * (SUBSET-026 3.13.10.2, docs/etcs.md 9 general rules). */
static void eval_unit(const table *tb, const cycle *c, const unit *u, verdict *acc)
{
    unsigned rev_cmd = 0, rev_st = 0;
    for (size_t k = 0; k < tb->n_trig; k++) {
        const trig_row *r = &tb->trig[k];
        if (speed_in(c, u->vt, r->lo, r->lo_incl, r->hi) &&
            where_holds(r->passed, r->not_passed, u->passed)) {
            acc->trig_cmd |= r->cmd;
            if (r->status != BC_SUP_NORMAL)
                acc->trig_st |= ST(r->status);
        }
    }
    for (size_t k = 0; k < tb->n_rev; k++) {
        const rev_row *r = &tb->rev[k];
        bool holds = r->standstill ? c->standstill
                                   : speed_in(c, u->vt, r->lo, r->lo_incl, r->hi) &&
                                         where_holds(r->passed, r->not_passed, u->passed);
        if (!holds)
            continue;
        rev_cmd |= r->cmd;
        if (eb_revocable(r->eb, c, u->vt))
            rev_cmd |= CMD_EB;
        rev_st |= r->statuses;
    }
    acc->rev_cmd &= rev_cmd;
    acc->rev_st &= rev_st;
    acc->n_units++;
}

/* The front a target's limits are compared with (docs/etcs.md 7.3, 7.4). */
static double front_for(const bc_sup_target *t, const bc_sup_input *in)
{
    return t->kind == BC_SUP_TARGET_EOA ? in->d_est_front_m : in->d_max_safe_front_m;
}

/* A location of target t expressed for dmaxsafefront: an EOA limit passed
 * by destfront lies "over" further for dmaxsafefront. */
static double in_max_safe_frame(const bc_sup_target *t, const bc_sup_input *in, double d_m)
{
    if (t->kind == BC_SUP_TARGET_EOA)
        return d_m + (in->d_max_safe_front_m - in->d_est_front_m);
    return d_m;
}

static bool passed_i(const bc_sup_target *t, const bc_sup_input *in)
{
    return front_for(t, in) > t->d_i_m;
}

static unsigned flag_if(bool c, unsigned f)
{
    return c ? f : 0u;
}

/* "passed X" of an MRSP/LOA target: dmaxsafefront > d_X (docs/etcs.md 9). */
static void target_unit(const bc_sup_target *t, const bc_sup_input *in, unit *ret)
{
    double f = in->d_max_safe_front_m;
    ret->vt = t->v_target_mps;
    ret->passed = flag_if(f > t->d_i_m, F_I) | flag_if(f > t->d_p_m, F_P) |
                  flag_if(f > t->d_w_m, F_W) | flag_if(f > t->d_sbi_m, F_SBI) |
                  flag_if(f > t->d_ebi_m, F_EBI);
}

/* "passed X" of the EOA/SvL pair exactly as docs/etcs.md 9 defines it:
 * dmaxsafefront > d_X of the SvL or destfront > d_X of the EOA; for the EBI
 * only the SvL's (the EOA has no EBD). */
static void pair_unit(const pair *pr, const bc_sup_input *in, double vr, unit *ret)
{
    unsigned p = 0u;
    if (pr->svl >= 0) {
        const bc_sup_target *s = &in->targets[pr->svl];
        target_unit(s, in, ret);
        p = ret->passed;
    }
    if (pr->eoa >= 0) {
        const bc_sup_target *e = &in->targets[pr->eoa];
        double f = in->d_est_front_m;
        p |= flag_if(f > e->d_i_m, F_I) | flag_if(f > e->d_p_m, F_P) | flag_if(f > e->d_w_m, F_W) |
             flag_if(f > e->d_sbi_m, F_SBI);
    }
    ret->vt = vr;
    ret->passed = p;
}

/* docs/etcs.md 9: with no release speed, or one >= V_MRSP, Vr = 0. The same
 * value decides "a release speed exists" in Table 16 [1] and [2]. */
static double release_effective(const pair *pr, double vm)
{
    return pr->v_release > 0.0 && pr->v_release < vm ? pr->v_release : 0.0;
}

/* SUBSET-026 3.13.10.2, Table 16 condition [1]. */
static bool cond_tsm(const bc_sup_input *in, double vr)
{
    double v = in->v_est_mps, vm = in->v_mrsp_mps;
    double dmax = in->d_max_safe_front_m;
    bool passed = false;
    for (int i = 0; i < in->n_targets; i++) {
        const bc_sup_target *t = &in->targets[i];
        if (t->kind == BC_SUP_TARGET_EOA)
            passed = passed || in->d_est_front_m > t->d_i_m;
        else if (t->v_target_mps < vm && t->v_target_mps < v && dmax > t->d_i_m)
            passed = true;
    }
    if (!in->standstill && passed && (vr == 0.0 || v >= vr))
        return true;
    if (vr > 0.0 && v < vr) {
        for (int i = 0; i < in->n_targets; i++) {
            const bc_sup_target *t = &in->targets[i];
            bool eligible = t->kind == BC_SUP_TARGET_MRSP || t->kind == BC_SUP_TARGET_LOA;
            if (eligible && !t->beyond_trip && t->v_target_mps < v && dmax > t->d_i_m)
                return true;
        }
    }
    return false;
}

/* SUBSET-026 3.13.10.2, Table 16 condition [2]: the RSM start passed,
 * with dmaxsafefront if it comes from the EBD (SvL), destfront if from the
 * SBD (EOA). */
static bool cond_rsm(const pair *pr, const bc_sup_input *in, double vr)
{
    if (vr == 0.0)
        return false;
    bool by_svl = pr->svl >= 0 && in->d_max_safe_front_m > in->targets[pr->svl].d_rsm_m;
    bool by_eoa = pr->eoa >= 0 && in->d_est_front_m > in->targets[pr->eoa].d_rsm_m;
    return by_svl || by_eoa;
}

static int find_id(const bc_sup_input *in, uint32_t id)
{
    for (int i = 0; i < in->n_targets; i++)
        if (in->targets[i].id == id)
            return i;
    return -1;
}

/* SUBSET-026 3.13.10.2, Table 16: the transition of this cycle (0 none)
 * and the monitoring type it leads to. */
static int transition(const bc_sup_state *s, const bc_sup_input *in, const pair *pr,
                      bc_sup_monitoring *ret_to)
{
    double vr = release_effective(pr, in->v_mrsp_mps);
    bool c1 = cond_tsm(in, vr);
    bool c2 = cond_rsm(pr, in, vr);
    int mrdt = s->has_mrdt ? find_id(in, s->mrdt_id) : -1;
    bool removed = s->monitoring != BC_SUP_CSM && mrdt < 0;
    bool updated = in->targets_updated || removed;
    bool mrsp_updated =
        in->targets_updated || (s->has_v_mrsp && in->v_mrsp_mps != s->v_mrsp_prev_mps);

    switch (s->monitoring) {
    case BC_SUP_CSM:
        if (c2) {
            *ret_to = BC_SUP_RSM;
            return updated ? 5 : 2;
        }
        if (c1) {
            *ret_to = BC_SUP_TSM;
            return updated ? 4 : 1;
        }
        return 0;
    case BC_SUP_TSM:
        if (c2) {
            *ret_to = BC_SUP_RSM;
            return updated ? 5 : 2;
        }
        if (!c1 && removed) {
            *ret_to = BC_SUP_CSM;
            return 3;
        }
        if (!c1 && mrsp_updated && !(in->targets[mrdt].v_target_mps < in->v_mrsp_mps)) {
            *ret_to = BC_SUP_CSM;
            return 6;
        }
        return 0;
    case BC_SUP_RSM:
        if (updated && c1 && !c2) {
            *ret_to = BC_SUP_TSM;
            return 4;
        }
        if (removed && !c1 && !c2) {
            *ret_to = BC_SUP_CSM;
            return 3;
        }
        return 0;
    }
    return 0;
}

/* SUBSET-026 3.13.10.2 (docs/etcs.md 9, after Table 16): applied commands are
 * kept into the new monitoring type, except TCO on leaving TSM and SB on
 * going from TSM to RSM, which are revoked at once. The status is then
 * given by the new type's rules: only an Intervention backed by a kept
 * brake command survives. */
static void enter(bc_sup_state *s, bc_sup_monitoring to)
{
    if (s->monitoring == BC_SUP_TSM) {
        s->tco = false;
        if (to == BC_SUP_RSM) {
            s->sb = false;
            s->sb_as_eb = false;
        }
    }
    s->statuses &= (s->sb || s->eb) ? ST(BC_SUP_INTERVENTION) : 0u;
    if (to == BC_SUP_CSM)
        s->has_mrdt = false;
    s->monitoring = to;
}

/* The units of the current monitoring type against their tables
 * (SUBSET-026 3.13.10.3 - 3.13.10.5). In TSM an MRSP/LOA target is
 * supervised while its speed is below V_MRSP; should no unit remain, the
 * ceiling is supervised with the CSM table so that a command can still be
 * triggered and revoked. */
static void collect(const bc_sup_state *s, const bc_sup_input *in, const pair *pr, const cycle *c,
                    verdict *ret)
{
    verdict v = {0u, 0u, ~0u, ~0u, 0};
    unit u = {0.0, 0u};
    switch (s->monitoring) {
    case BC_SUP_CSM:
        eval_unit(&csm_table, c, &u, &v);
        break;
    case BC_SUP_TSM:
        for (int i = 0; i < in->n_targets; i++) {
            const bc_sup_target *t = &in->targets[i];
            if ((t->kind == BC_SUP_TARGET_MRSP || t->kind == BC_SUP_TARGET_LOA) &&
                t->v_target_mps < c->vm) {
                target_unit(t, in, &u);
                eval_unit(&tsm_mrsp_table, c, &u, &v);
            }
        }
        if (pr->eoa >= 0 || pr->svl >= 0) {
            pair_unit(pr, in, release_effective(pr, c->vm), &u);
            eval_unit(&tsm_eoa_table, c, &u, &v);
        }
        if (v.n_units == 0) {
            u.vt = 0.0;
            eval_unit(&csm_table, c, &u, &v);
        }
        break;
    case BC_SUP_RSM:
        u.vt = pr->v_release;
        eval_unit(&rsm_table, c, &u, &v);
        break;
    }
    *ret = v;
}

/* Commands and statuses from the verdict: revoke, then trigger (a trigger
 * wins), SB -> EB conversion without an SB interface or, in TSM, with
 * Q_NVSBTSMPERM = No (the converted EB is revoked like the SB command), and
 * the Intervention status kept while any brake command is applied
 * (SUBSET-026 3.13.10.2, docs/etcs.md 9 general rules). */
static void apply(bc_sup_state *s, const bc_sup_config *cfg, const verdict *v)
{
    unsigned cmd = (s->tco ? CMD_TCO : 0u) | (s->sb ? CMD_SB : 0u) | (s->eb ? CMD_EB : 0u);
    cmd &= ~v->rev_cmd;
    cmd |= v->trig_cmd;
    s->tco = (cmd & CMD_TCO) != 0u;
    s->sb = (cmd & CMD_SB) != 0u;
    s->eb = (cmd & CMD_EB) != 0u;

    bool sb_usable = cfg->sb_interface && (s->monitoring != BC_SUP_TSM || cfg->q_nvsbtsmperm);
    if (!s->sb)
        s->sb_as_eb = false;
    else if (!sb_usable)
        s->sb_as_eb = true;

    bool brake = s->sb || s->eb;
    s->statuses &= ~(v->rev_st & ~ST(BC_SUP_INTERVENTION));
    s->statuses |= v->trig_st;
    if ((v->rev_st & ST(BC_SUP_INTERVENTION)) && !brake)
        s->statuses &= ~ST(BC_SUP_INTERVENTION);
    if (brake)
        s->statuses |= ST(BC_SUP_INTERVENTION);
    if (s->monitoring == BC_SUP_CSM)
        s->statuses &= ~ST(BC_SUP_INDICATION);
}

/* SUBSET-026 3.13.10.2: the highest active status; Normal is not used in
 * TSM and RSM, whose lowest status is Indication. */
static bc_sup_status displayed_status(const bc_sup_state *s)
{
    for (int k = BC_SUP_INTERVENTION; k > BC_SUP_NORMAL; k--)
        if (s->statuses & ST(k))
            return (bc_sup_status)k;
    return s->monitoring == BC_SUP_CSM ? BC_SUP_NORMAL : BC_SUP_INDICATION;
}

/* MRDT order: the lower permitted speed at the current front; on equal
 * permitted speeds the lower target speed. */
static bool mrdt_better(const bc_sup_target *a, const bc_sup_target *b)
{
    if (a->v_permitted_mps != b->v_permitted_mps)
        return a->v_permitted_mps < b->v_permitted_mps;
    return a->v_target_mps < b->v_target_mps;
}

/* SUBSET-026 3.13.10 MRDT (docs/etcs.md 9): among the targets whose I is
 * passed, the one with the lowest permitted speed; the incumbent stays
 * until removed or beaten (mrdt_better); then replaced by a target it
 * masks (that target's I at the MRDT's target speed in rear of the MRDT's
 * P at that speed, both for dmaxsafefront), repeatedly, lowest target speed
 * first. Returns the index or -1. */
static int mrdt_select(const bc_sup_state *s, const bc_sup_input *in)
{
    const bc_sup_target *t = in->targets;
    int best = s->has_mrdt ? find_id(in, s->mrdt_id) : -1;
    for (int i = 0; i < in->n_targets; i++)
        if (i != best && passed_i(&t[i], in) && (best < 0 || mrdt_better(&t[i], &t[best])))
            best = i;
    if (best < 0)
        return -1;
    unsigned visited = 1u << best;
    for (int round = 0; round < in->n_targets; round++) {
        double p_m = in_max_safe_frame(&t[best], in, t[best].d_p_vt_m);
        int next = -1;
        for (int j = 0; j < in->n_targets; j++) {
            if (visited & (1u << j))
                continue;
            double i_m = in_max_safe_frame(&t[j], in, t[j].d_i_at_vt_m[best]);
            if (i_m < p_m && (next < 0 || t[j].v_target_mps < t[next].v_target_mps))
                next = j;
        }
        if (next < 0)
            break;
        best = next;
        visited |= 1u << next;
    }
    return best;
}

/* docs/etcs.md 9: max(d_P(V_target) - dmaxsafefront, 0) for MRSP/LOA;
 * max(min(d_EOA - destfront, d_SvL - dmaxsafefront), 0) for EOA/SvL. */
static double target_distance(const bc_sup_input *in, const pair *pr, int mrdt)
{
    const bc_sup_target *t = &in->targets[mrdt];
    double d;
    if (t->kind == BC_SUP_TARGET_MRSP || t->kind == BC_SUP_TARGET_LOA) {
        d = t->d_p_vt_m - in->d_max_safe_front_m;
    } else {
        d = INFINITY;
        if (pr->eoa >= 0)
            d = fmin(d, in->targets[pr->eoa].d_target_m - in->d_est_front_m);
        if (pr->svl >= 0)
            d = fmin(d, in->targets[pr->svl].d_target_m - in->d_max_safe_front_m);
    }
    return d > 0.0 ? d : 0.0;
}

/* SUBSET-026 3.13.10.2 (docs/etcs.md 9), level 2: dminsafefront beyond the EOA
 * or an LOA. */
static bool trip_condition(const bc_sup_input *in)
{
    for (int i = 0; i < in->n_targets; i++) {
        const bc_sup_target *t = &in->targets[i];
        if ((t->kind == BC_SUP_TARGET_EOA || t->kind == BC_SUP_TARGET_LOA) &&
            in->d_min_safe_front_m > t->d_target_m)
            return true;
    }
    return false;
}

static bool is_speed(double v)
{
    return v >= 0.0; /* false for NaN */
}

static bool target_ok(const bc_sup_target *t, int n)
{
    switch (t->kind) {
    case BC_SUP_TARGET_MRSP:
    case BC_SUP_TARGET_LOA:
        break;
    case BC_SUP_TARGET_EOA:
    case BC_SUP_TARGET_SVL:
        if (t->v_target_mps != 0.0 || isinf(t->v_release_mps))
            return false;
        break;
    default:
        return false;
    }
    if (!is_speed(t->v_target_mps) || !is_speed(t->v_release_mps) ||
        !is_speed(t->v_permitted_mps) || isinf(t->v_target_mps))
        return false;
    double d[] = {t->d_target_m, t->d_i_m,   t->d_p_m,    t->d_w_m,
                  t->d_sbi_m,    t->d_ebi_m, t->d_p_vt_m, t->d_rsm_m};
    for (size_t k = 0; k < sizeof(d) / sizeof(d[0]); k++)
        if (isnan(d[k]))
            return false;
    for (int j = 0; j < n; j++)
        if (isnan(t->d_i_at_vt_m[j]))
            return false;
    return true;
}

/* Input checks of bc_sup_cycle; fills the EOA/SvL pair. */
static int validate(const bc_sup_input *in, pair *ret)
{
    pair pr = {-1, -1, 0.0};
    if (in->n_targets < 0 || in->n_targets > BC_SUP_MAX_TARGETS ||
        (in->n_targets > 0 && !in->targets))
        return -EINVAL;
    if (!is_speed(in->v_est_mps) || isinf(in->v_est_mps) || !(in->v_mrsp_mps > 0.0) ||
        isinf(in->v_mrsp_mps))
        return -EINVAL;
    if (!isfinite(in->d_est_front_m) || !isfinite(in->d_max_safe_front_m) ||
        !isfinite(in->d_min_safe_front_m) || in->d_max_safe_front_m < in->d_est_front_m ||
        in->d_min_safe_front_m > in->d_est_front_m)
        return -EINVAL;
    for (int i = 0; i < in->n_targets; i++) {
        const bc_sup_target *t = &in->targets[i];
        if (!target_ok(t, in->n_targets))
            return -EINVAL;
        for (int j = 0; j < i; j++)
            if (in->targets[j].id == t->id)
                return -EINVAL;
        int *slot = t->kind == BC_SUP_TARGET_EOA   ? &pr.eoa
                    : t->kind == BC_SUP_TARGET_SVL ? &pr.svl
                                                   : NULL;
        if (!slot)
            continue;
        if (*slot >= 0)
            return -EINVAL;
        *slot = i;
    }
    if (pr.eoa >= 0 && pr.svl >= 0 &&
        in->targets[pr.eoa].v_release_mps != in->targets[pr.svl].v_release_mps)
        return -EINVAL;
    if (pr.svl >= 0)
        pr.v_release = in->targets[pr.svl].v_release_mps;
    else if (pr.eoa >= 0)
        pr.v_release = in->targets[pr.eoa].v_release_mps;
    *ret = pr;
    return 0;
}

void bc_sup_init(bc_sup_state *ret)
{
    bc_sup_state s = {.monitoring = BC_SUP_CSM, .statuses = 0u, .has_mrdt = false};
    *ret = s;
}

void bc_sup_config_from_model(const bc_etcs_train *train, const bc_national_values *nv,
                              bc_sup_config *ret)
{
    bc_sup_config c = {
        .sb_interface = train->sb_command,
        .q_nvsbtsmperm = nv->q_nvsbtsmperm,
        .q_nvemrrls = nv->q_nvemrrls,
    };
    *ret = c;
}

void bc_sup_target_init(bc_sup_target *ret, uint32_t id, bc_sup_target_kind kind)
{
    bc_sup_target t = {
        .id = id,
        .kind = kind,
        .v_target_mps = 0.0,
        .v_release_mps = 0.0,
        .v_permitted_mps = 0.0,
        .d_target_m = INFINITY,
        .d_i_m = INFINITY,
        .d_p_m = INFINITY,
        .d_w_m = INFINITY,
        .d_sbi_m = INFINITY,
        .d_ebi_m = INFINITY,
        .d_p_vt_m = INFINITY,
        .d_rsm_m = INFINITY,
        .beyond_trip = false,
    };
    for (int j = 0; j < BC_SUP_MAX_TARGETS; j++)
        t.d_i_at_vt_m[j] = INFINITY;
    *ret = t;
}

/* SUBSET-026 3.13.10: Table 16 transition, command keeping, the tables of
 * the monitoring type, SB -> EB conversion, statuses, MRDT and target
 * distance, in that order, on a copy of the state that is stored only on
 * success. */
int bc_sup_cycle(bc_sup_state *st, const bc_sup_config *cfg, const bc_sup_input *in,
                 bc_sup_output *ret)
{
    pair pr;
    int rc = validate(in, &pr);
    if (rc < 0)
        return rc;

    bc_sup_state s = *st;
    bc_sup_monitoring to = s.monitoring;
    int tr = transition(&s, in, &pr, &to);
    if (tr != 0)
        enter(&s, to);

    cycle c = {in->v_est_mps, in->v_mrsp_mps, in->standstill, cfg->q_nvemrrls};
    verdict v;
    collect(&s, in, &pr, &c, &v);
    apply(&s, cfg, &v);

    int mrdt = -1;
    if (s.monitoring != BC_SUP_CSM)
        mrdt = mrdt_select(&s, in);
    s.has_mrdt = mrdt >= 0;
    s.mrdt_id = mrdt >= 0 ? in->targets[mrdt].id : 0u;
    s.has_v_mrsp = true;
    s.v_mrsp_prev_mps = in->v_mrsp_mps;

    bc_sup_output out = {
        .monitoring = s.monitoring,
        .transition = tr,
        .status = displayed_status(&s),
        .tco = s.tco,
        .sb = s.sb && !s.sb_as_eb,
        .eb = s.eb || s.sb_as_eb,
        .mrdt_index = mrdt,
        .target_distance_m = mrdt >= 0 ? target_distance(in, &pr, mrdt) : 0.0,
        .trip = trip_condition(in),
    };
    out.warning = out.status == BC_SUP_WARNING;
    *st = s;
    *ret = out;
    return 0;
}

const char *bc_sup_monitoring_name(bc_sup_monitoring m)
{
    static const char *const names[] = {"CSM", "TSM", "RSM"};
    return (unsigned)m < N_OF(names) ? names[m] : "?";
}

const char *bc_sup_status_name(bc_sup_status s)
{
    static const char *const names[] = {"normal", "indication", "overspeed", "warning",
                                        "intervention"};
    return (unsigned)s < N_OF(names) ? names[s] : "?";
}
