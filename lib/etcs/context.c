/* Preparation of a scenario into an evaluation context: decelerations,
 * build-up times and the location-dependent terms of SUBSET-026 3.13.4 -
 * 3.13.6 (docs/etcs.md sections 2 - 4). See context.h. */
#include "etcs/context.h"
#include "etcs/context_internal.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "etcs/conversion.h"
#include "etcs/margins.h"
#include "physics/units.h"
#include "stats/sort.h"

static int fail(bc_etcs_diag *diag, int rc, const char *path, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));

static int fail(bc_etcs_diag *diag, int rc, const char *path, const char *fmt, ...)
{
    if (diag) {
        va_list ap;
        snprintf(diag->path, sizeof diag->path, "%s", path);
        va_start(ap, fmt);
        vsnprintf(diag->reason, sizeof diag->reason, fmt, ap);
        va_end(ap);
    }
    return rc;
}

/* --- step functions ------------------------------------------------------ */

/* docs/etcs.md 0: entry k for from_k < v <= from_k+1, the first also at 0. */
static double ctx_step_eval(const bc_ctx_step_fn *f, double v)
{
    int lo = 0, hi = f->n - 1;
    /* the last entry with from < v (entry 0 if none) */
    while (lo < hi) {
        int mid = (lo + hi + 1) / 2;
        if (f->from_mps[mid] < v)
            lo = mid;
        else
            hi = mid - 1;
    }
    return f->value[lo];
}

static double step_eval0(const bc_step_fn *f, double x, double dflt)
{
    return f->n > 0 ? bc_step_fn_eval(f, x) : dflt;
}

/* Append the keys of f to keys[*n] (capacity cap); returns -ENOSPC if full. */
static int keys_add(double *keys, int *n, int cap, const bc_step_fn *f)
{
    for (int k = 0; k < f->n; k++) {
        if (*n >= cap)
            return -ENOSPC;
        keys[(*n)++] = f->from[k];
    }
    return 0;
}

/* Sort and remove duplicates (speed keys, location breaks); returns the
 * new count. */
static int keys_unique(double *keys, int n)
{
    /* no allocation: a context is prepared in the loop (glibc's qsort mallocs
     * for 128 doubles and more, e.g. 64 gradients' breaks) */
    bc_sort_doubles(keys, (size_t)n);
    int m = 0;
    for (int k = 0; k < n; k++) {
        if (m == 0 || keys[k] != keys[m - 1])
            keys[m++] = keys[k];
    }
    return m;
}

/* A point strictly inside the speed interval that starts at keys[k]. */
static double interior(const double *keys, int n, int k)
{
    return k + 1 < n ? 0.5 * (keys[k] + keys[k + 1]) : keys[k] + 1.0;
}

/* The product of up to three factors (NULL = 1) times scale, as one step
 * function on the union of their keys; for gamma the second factor is
 * Kwet_rst weighted by M_NVAVADH (docs/etcs.md 4.1). */
typedef struct factors {
    const bc_step_fn *f[3];
    double scale;
    double avadh; /* >= 0: f[2] is Kwet_rst, use Kwet + M_NVAVADH (1 - Kwet) */
} factors;

static double factors_eval(const factors *fs, double v)
{
    double x = fs->scale;
    for (int i = 0; i < 3; i++) {
        if (!fs->f[i])
            continue;
        double y = bc_step_fn_eval(fs->f[i], v);
        if (i == 2 && fs->avadh >= 0.0)
            y = y + fs->avadh * (1.0 - y);
        x *= y;
    }
    return x;
}

static int product_fn(bc_ctx_step_fn *ret, const factors *fs)
{
    double keys[3 * BC_ETCS_MAX_STEPS];
    int n = 0;
    for (int i = 0; i < 3; i++) {
        if (fs->f[i] && keys_add(keys, &n, (int)(sizeof keys / sizeof keys[0]), fs->f[i]) < 0)
            return -ENOSPC;
    }
    n = keys_unique(keys, n);
    if (n > BC_CTX_MAX_SPEED_STEPS)
        return -ENOSPC;
    ret->n = n;
    for (int k = 0; k < n; k++) {
        ret->from_mps[k] = keys[k];
        ret->value[k] = factors_eval(fs, interior(keys, n, k));
    }
    return 0;
}

static void copy_fn(bc_ctx_step_fn *ret, const bc_step_fn *f)
{
    ret->n = f->n;
    for (int k = 0; k < f->n; k++) {
        ret->from_mps[k] = f->from[k];
        ret->value[k] = f->value[k];
    }
}

/* --- braking of the train ------------------------------------------------ */

/* A_ebmax: the maximum of A_brake_emergency between 0 and V_max train (a
 * step k is used somewhere in [0, V_max] if it starts below V_max). */
static double a_ebmax(const bc_step_fn *a, double v_max_mps)
{
    double m = a->value[0];
    for (int k = 1; k < a->n; k++) {
        if (a->from[k] < v_max_mps && a->value[k] > m)
            m = a->value[k];
    }
    return m;
}

/* docs/etcs.md 4.2: the conventional-passenger Kv_int interpolated on A_ebmax
 * between A_NVP12 and A_NVP23 (a and b have the same speed steps). */
static void kv_int_resolve(const bc_kv_int *kv, double a_ebmax_mps2, bc_step_fn *ret)
{
    if (!kv->is_ab) {
        *ret = kv->k;
        return;
    }
    *ret = kv->a;
    if (a_ebmax_mps2 <= kv->a_nvp12_mps2)
        return;
    if (a_ebmax_mps2 >= kv->a_nvp23_mps2) {
        *ret = kv->b;
        return;
    }
    double w = (a_ebmax_mps2 - kv->a_nvp12_mps2) / (kv->a_nvp23_mps2 - kv->a_nvp12_mps2);
    for (int k = 0; k < ret->n; k++)
        ret->value[k] = kv->a.value[k] + w * (kv->b.value[k] - kv->a.value[k]);
}

/* Lambda train: conversion model (A.3.7 - A.3.9), A_brake_safe =
 * Kv_int(V) Kr_int(L) A_brake_emergency(V), T_be = Kt_int T_be_cm0|cmt. */
static int init_lambda(bc_etcs_context *c, bc_etcs_diag *diag)
{
    const bc_etcs_train *t = &c->sc.train;
    const bc_lambda_train *l = &t->lambda;
    bc_step_fn a_em, a_sb, kv;
    bc_conversion_times tm;

    if (bc_conversion_applicable(l->lambda_pct, l->position, t->length_m, t->max_speed_mps) < 0)
        return fail(diag, -EDOM, "train.lambda",
                    "conversion model not applicable (brake percentage %g %%, length %g m, "
                    "maximum speed %g km/h; expected 30-250 %%, <= 900 m passenger / 1500 m "
                    "freight, <= 200 km/h)",
                    l->lambda_pct, t->length_m, bc_mps_to_kmh(t->max_speed_mps));
    if (bc_conversion_times_compute(l->position, t->length_m, &tm) < 0)
        return fail(diag, -EDOM, "train.length_m",
                    "%g m is outside the conversion model's build-up time tables", t->length_m);
    bc_conversion_emergency_decel(l->lambda_pct, &a_em);
    bc_conversion_service_decel(l->lambda_pct, &a_sb);
    c->a_ebmax_mps2 = a_ebmax(&a_em, t->max_speed_mps);
    kv_int_resolve(&l->kv_int, c->a_ebmax_mps2, &kv);

    bc_ctx_brakes *b = &c->comb[0];
    factors fs = {{&a_em, &kv, NULL}, step_eval0(&l->kr_int, t->length_m, 1.0), -1.0};
    if (product_fn(&b->a_brake_safe, &fs) < 0)
        return fail(diag, -ENOSPC, "train.kv_int", "too many speed steps");
    copy_fn(&b->a_brake_service, &a_sb);
    bool cm0 = c->v_target_mps == 0.0;
    b->t_be_s = l->kt_int * (cm0 ? tm.t_be_cm0_s : tm.t_be_cmt_s);
    b->t_bs_s = cm0 ? tm.t_bs_cm0_s : tm.t_bs_cmt_s;
    b->t_be_react_s = l->kt_int * tm.t_be_react_s;
    b->t_bs_react_s = tm.t_bs_react_s;
    c->n_comb = 1;
    return 0;
}

/* Gamma train, one special-brake combination (docs/etcs.md 4.1):
 * A_brake_safe = Kdry_rst (Kwet_rst + M_NVAVADH (1 - Kwet_rst)) A_brake_emergency. */
static int init_gamma_set(bc_ctx_brakes *b, const bc_gamma_set *g, double m_nvavadh)
{
    factors fs = {{&g->emergency.a_mps2, &g->kdry_rst, &g->kwet_rst}, 1.0, m_nvavadh};
    if (product_fn(&b->a_brake_safe, &fs) < 0)
        return -ENOSPC;
    copy_fn(&b->a_brake_service, &g->service.a_mps2);
    b->t_be_s = g->emergency.t_build_up_s;
    b->t_bs_s = g->service.t_build_up_s;
    b->t_be_react_s = g->emergency.t_react_s;
    b->t_bs_react_s = g->service.t_react_s;
    return 0;
}

static int init_gamma(bc_etcs_context *c, bc_etcs_diag *diag)
{
    const bc_gamma_train *g = &c->sc.train.gamma;
    double avadh = c->sc.nv.m_nvavadh;
    c->a_ebmax_mps2 = NAN;
    if (init_gamma_set(&c->comb[0], &g->normal, avadh) < 0)
        return fail(diag, -ENOSPC, "train.gamma", "too many speed steps");
    c->n_comb = 1;
    if (g->has_inhibited && c->sc.track.has_inhibition) {
        if (init_gamma_set(&c->comb[1], &g->inhibited, avadh) < 0)
            return fail(diag, -ENOSPC, "train.gamma.inhibited", "too many speed steps");
        c->n_comb = 2;
    }
    return 0;
}

/* docs/etcs.md 4.3: A_NVMAXREDADH1 for passenger P with an adhesion-independent
 * special brake, 2 for passenger P otherwise, 3 for freight. */
static double a_maxredadh(const bc_scenario *sc)
{
    const bc_etcs_train *t = &sc->train;
    bc_brake_position pos = t->kind == BC_TRAIN_LAMBDA ? t->lambda.position : t->gamma.position;
    if (pos == BC_BRAKE_POSITION_PASSENGER_P)
        return sc->nv.a_nvmaxredadh_mps2[t->special_brake_adhesion_independent ? 0 : 1];
    return sc->nv.a_nvmaxredadh_mps2[2];
}

/* --- location terms ------------------------------------------------------ */

/* docs/etcs.md 3: the lowest gradient of the profile over the fictive train
 * [d - L, d]; element i covers from_i <= x < from_i+1 (the last open
 * ended), locations before the first element count as 0 per mille. Reduced
 * adhesion applies to fronts from .. to + L (4.3); the inhibited combination
 * from the inhibition start on (4.5). */
static void loc_eval(const bc_etcs_context *c, double d_m, bc_ctx_loc *ret)
{
    const bc_track *tr = &c->sc.track;
    double lo = d_m - c->length_m;
    double g = INFINITY;
    if (tr->n_gradients == 0 || lo < tr->gradients[0].from_m)
        g = 0.0; /* (part of) the train on uncovered track */
    for (int i = 0; i < tr->n_gradients; i++) {
        double from = tr->gradients[i].from_m;
        double to = i + 1 < tr->n_gradients ? tr->gradients[i + 1].from_m : INFINITY;
        if (from <= d_m && to > lo && tr->gradients[i].permille < g)
            g = tr->gradients[i].permille;
    }
    ret->grad_permille = g;
    ret->a_gradient_mps2 = bc_gradient_accel_mps2(g, c->sc.train.rotating_mass_nominal_pct);

    ret->a_maxredadh_mps2 = NAN;
    for (int i = 0; i < tr->n_reduced_adhesion; i++) {
        const bc_zone *z = &tr->reduced_adhesion[i];
        if (d_m >= z->from_m && d_m <= z->to_m + c->length_m)
            ret->a_maxredadh_mps2 = c->a_maxredadh_mps2;
    }
    ret->comb = c->n_comb > 1 && d_m >= tr->inhibition_from_m ? 1 : 0;
}

static int init_breaks(bc_etcs_context *c, bc_etcs_diag *diag)
{
    const bc_track *tr = &c->sc.track;
    double *x = c->breaks_m;
    int n = 0;
    if (tr->n_gradients > BC_ETCS_MAX_PROFILE || tr->n_reduced_adhesion > BC_ETCS_MAX_PROFILE)
        return fail(diag, -ENOSPC, "track", "more than %d profile elements", BC_ETCS_MAX_PROFILE);
    for (int i = 0; i < tr->n_gradients; i++) {
        x[n++] = tr->gradients[i].from_m;
        x[n++] = tr->gradients[i].from_m + c->length_m;
    }
    for (int i = 0; i < tr->n_reduced_adhesion; i++) {
        x[n++] = tr->reduced_adhesion[i].from_m;
        x[n++] = tr->reduced_adhesion[i].to_m + c->length_m;
    }
    if (c->n_comb > 1)
        x[n++] = tr->inhibition_from_m;
    n = keys_unique(x, n);
    c->n_breaks = n;
    for (int j = 0; j <= n; j++) {
        double d = n == 0   ? 0.0
                   : j == 0 ? x[0] - 1.0
                   : j == n ? x[n - 1] + 1.0
                            : 0.5 * (x[j - 1] + x[j]);
        loc_eval(c, d, &c->seg[j]);
        if (j < n)
            loc_eval(c, x[j], &c->at[j]);
    }
    return 0;
}

/* The speed keys a curve of kind k may cross (a superset is harmless: it
 * only splits arcs). */
static void init_keys(bc_etcs_context *c)
{
    for (int kind = 0; kind < BC_DECEL_KINDS; kind++) {
        double keys[4 * BC_CTX_MAX_SPEED_STEPS];
        int n = 0;
        for (int i = 0; kind != BC_DECEL_NORMAL && i < c->n_comb; i++) {
            const bc_ctx_step_fn *f =
                kind == BC_DECEL_SAFE ? &c->comb[i].a_brake_safe : &c->comb[i].a_brake_service;
            for (int k = 0; k < f->n; k++)
                keys[n++] = f->from_mps[k];
        }
        if (kind == BC_DECEL_NORMAL && c->has_normal_service) {
            const bc_step_fn *fs[3] = {&c->a_brake_normal_service, &c->kn_plus, &c->kn_minus};
            for (int i = 0; i < 3; i++) {
                for (int k = 0; k < fs[i]->n; k++)
                    keys[n++] = fs[i]->from[k];
            }
        }
        keys[n++] = 0.0;
        n = keys_unique(keys, n);
        c->keys[kind].n = n;
        memcpy(c->keys[kind].v_mps, keys, (size_t)n * sizeof keys[0]);
    }
}

int bc_ctx_init(bc_etcs_context *ret, const bc_scenario *sc, bc_etcs_diag *diag)
{
    bc_etcs_context *c = ret;
    int rc;
    memset(c, 0, sizeof *c);
    c->sc = *sc;
    c->length_m = sc->train.length_m;
    const bc_target *tg = &sc->track.target;
    switch (tg->kind) {
    case BC_TARGET_EOA_SVL:
        c->d_ref_m = tg->eoa_m;
        c->d_target_m = tg->svl_m;
        c->v_target_mps = 0.0;
        break;
    case BC_TARGET_LOA:
    case BC_TARGET_MRSP:
        c->d_ref_m = tg->location_m;
        c->d_target_m = tg->location_m;
        c->v_target_mps = tg->speed_mps;
        break;
    default:
        return fail(diag, -EINVAL, "track.target.kind", "unknown target kind");
    }
    c->a_maxredadh_mps2 = a_maxredadh(sc);
    rc = sc->train.kind == BC_TRAIN_LAMBDA ? init_lambda(c, diag) : init_gamma(c, diag);
    if (rc < 0)
        return rc;
    const bc_normal_service *ns = &sc->train.normal_service;
    c->has_normal_service = ns->present && ns->a_mps2.n > 0;
    if (c->has_normal_service) {
        c->a_brake_normal_service = ns->a_mps2;
        c->kn_plus = ns->kn_plus;
        c->kn_minus = ns->kn_minus;
    } else if (sc->nv.q_nvguiperm) {
        return fail(diag, -EINVAL, "train.normal_service",
                    "missing (required when Q_NVGUIPERM is true)");
    }
    rc = init_breaks(c, diag);
    if (rc < 0)
        return rc;
    init_keys(c);
    return 0;
}

/* --- queries ------------------------------------------------------------- */

/* Index of the first break >= d (n if none). */
static int lower_bound(const double *x, int n, double d)
{
    int lo = 0, hi = n;
    while (lo < hi) {
        int mid = (lo + hi) / 2;
        if (x[mid] < d)
            lo = mid + 1;
        else
            hi = mid;
    }
    return lo;
}

/* Index of the first break > d (n if none). */
static int upper_bound(const double *x, int n, double d)
{
    int lo = 0, hi = n;
    while (lo < hi) {
        int mid = (lo + hi) / 2;
        if (x[mid] <= d)
            lo = mid + 1;
        else
            hi = mid;
    }
    return lo;
}

const bc_ctx_loc *bc_ctx_loc_at(const bc_etcs_context *c, double d_m)
{
    int j = lower_bound(c->breaks_m, c->n_breaks, d_m);
    if (j < c->n_breaks && c->breaks_m[j] == d_m)
        return &c->at[j];
    return &c->seg[j];
}

const bc_ctx_brakes *bc_ctx_brakes_at(const bc_etcs_context *c, double d_m)
{
    return &c->comb[bc_ctx_loc_at(c, d_m)->comb];
}

double bc_ctx_gradient_permille(const bc_etcs_context *c, double d_m)
{
    return bc_ctx_loc_at(c, d_m)->grad_permille;
}

double bc_ctx_a_gradient_mps2(const bc_etcs_context *c, double d_m)
{
    return bc_ctx_loc_at(c, d_m)->a_gradient_mps2;
}

/* docs/etcs.md 4.1 (A_safe with A_MAXREDADH), 4.4 (A_expected, A_normal_service
 * with Kn+ uphill / Kn- downhill). */
double bc__ctx_decel(const bc_etcs_context *c, bc_decel_kind k, double v_mps, const bc_ctx_loc *loc)
{
    const bc_ctx_brakes *b = &c->comb[loc->comb];
    double a;
    switch (k) {
    case BC_DECEL_SAFE:
        a = ctx_step_eval(&b->a_brake_safe, v_mps);
        if (!isnan(loc->a_maxredadh_mps2) && loc->a_maxredadh_mps2 < a)
            a = loc->a_maxredadh_mps2;
        return a + loc->a_gradient_mps2;
    case BC_DECEL_EXPECTED:
        return ctx_step_eval(&b->a_brake_service, v_mps) + loc->a_gradient_mps2;
    case BC_DECEL_NORMAL: {
        if (!c->has_normal_service)
            return NAN;
        double g = loc->grad_permille;
        double kn = g > 0.0   ? step_eval0(&c->kn_plus, v_mps, 0.0)
                    : g < 0.0 ? step_eval0(&c->kn_minus, v_mps, 0.0)
                              : 0.0;
        return bc_step_fn_eval(&c->a_brake_normal_service, v_mps) + loc->a_gradient_mps2 -
               kn * g / 1000.0;
    }
    default:
        return NAN;
    }
}

double bc_ctx_a_safe_mps2(const bc_etcs_context *c, double v_mps, double d_m)
{
    return bc__ctx_decel(c, BC_DECEL_SAFE, v_mps, bc_ctx_loc_at(c, d_m));
}

double bc_ctx_a_expected_mps2(const bc_etcs_context *c, double v_mps, double d_m)
{
    return bc__ctx_decel(c, BC_DECEL_EXPECTED, v_mps, bc_ctx_loc_at(c, d_m));
}

double bc_ctx_a_normal_service_mps2(const bc_etcs_context *c, double v_mps, double d_m)
{
    return bc__ctx_decel(c, BC_DECEL_NORMAL, v_mps, bc_ctx_loc_at(c, d_m));
}

const bc_ctx_loc *bc__ctx_segment(const bc_etcs_context *c, double d_m, int dir, double *ret_end_m)
{
    int n = c->n_breaks;
    if (dir < 0) {
        int j = lower_bound(c->breaks_m, n, d_m); /* breaks_m[j-1] < d_m <= breaks_m[j] */
        *ret_end_m = j > 0 ? c->breaks_m[j - 1] : -INFINITY;
        return &c->seg[j];
    }
    int j = upper_bound(c->breaks_m, n, d_m); /* breaks_m[j-1] <= d_m < breaks_m[j] */
    *ret_end_m = j < n ? c->breaks_m[j] : INFINITY;
    return &c->seg[j];
}

double bc__ctx_key_above(const bc_etcs_context *c, bc_decel_kind k, double v_mps)
{
    const bc_ctx_keys *ks = &c->keys[k];
    int j = upper_bound(ks->v_mps, ks->n, v_mps);
    return j < ks->n ? ks->v_mps[j] : INFINITY;
}

double bc__ctx_key_below(const bc_etcs_context *c, bc_decel_kind k, double v_mps)
{
    const bc_ctx_keys *ks = &c->keys[k];
    int j = lower_bound(ks->v_mps, ks->n, v_mps);
    return j > 0 ? ks->v_mps[j - 1] : -INFINITY;
}

/* --- MRSP ---------------------------------------------------------------- */

static double mrsp_elem(const bc_track *tr, int i, double v_max_mps)
{
    return fmin(tr->mrsp[i].speed_mps, v_max_mps);
}

double bc_ctx_mrsp_mps(const bc_etcs_context *c, double d_m)
{
    const bc_track *tr = &c->sc.track;
    double vmax = c->sc.train.max_speed_mps;
    if (tr->n_mrsp == 0)
        return vmax;
    /* the last element with from_m <= d_m (the first one before it) */
    int lo = 0, hi = tr->n_mrsp - 1;
    while (lo < hi) {
        int mid = (lo + hi + 1) / 2;
        if (tr->mrsp[mid].from_m <= d_m)
            lo = mid;
        else
            hi = mid - 1;
    }
    return mrsp_elem(tr, lo, vmax);
}

double bc_ctx_mrsp_min_mps(const bc_etcs_context *c, double from_m, double to_m)
{
    const bc_track *tr = &c->sc.track;
    double vmax = c->sc.train.max_speed_mps;
    if (tr->n_mrsp == 0)
        return vmax;
    double v = INFINITY;
    for (int i = 0; i < tr->n_mrsp; i++) {
        double a = i == 0 ? -INFINITY : tr->mrsp[i].from_m;
        double b = i + 1 < tr->n_mrsp ? tr->mrsp[i + 1].from_m : INFINITY;
        if (a <= to_m && b > from_m)
            v = fmin(v, mrsp_elem(tr, i, vmax));
    }
    return v;
}

double bc_ctx_mrsp_max_mps(const bc_etcs_context *c)
{
    const bc_track *tr = &c->sc.track;
    double vmax = c->sc.train.max_speed_mps;
    if (tr->n_mrsp == 0)
        return vmax;
    double v = 0.0;
    for (int i = 0; i < tr->n_mrsp; i++)
        v = fmax(v, mrsp_elem(tr, i, vmax));
    return v;
}
