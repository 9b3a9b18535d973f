/* Arc chains for EBD / SBD / GUI (SUBSET-026 3.13.8, docs/etcs.md 5). */
#include "etcs/curve.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>

#include "etcs/context_internal.h"
#include "physics/units.h"

static const char *const curve_names[BC_DECEL_KINDS] = {"EBD (A_safe)", "SBD (A_expected)",
                                                        "GUI (A_normal_service)"};

static int no_decel(bc_etcs_diag *diag, bc_decel_kind kind, double a, double v_mps, double d_m)
{
    if (diag) {
        snprintf(diag->path, sizeof diag->path, "track.gradients");
        snprintf(diag->reason, sizeof diag->reason,
                 "the %s deceleration is %.6f m/s^2 (not positive) at %.3f m, %.3f km/h: the curve "
                 "cannot be built",
                 curve_names[kind], a, d_m, bc_mps_to_kmh(v_mps));
    }
    return -EDOM;
}

static int push(bc_curve *c, double v0, double v1, double d0, double d1, double a)
{
    if (c->n >= BC_CURVE_MAX_ARCS)
        return -ENOSPC;
    bc_arc *arc = &c->arcs[c->n++];
    arc->v0_mps = v0;
    arc->v1_mps = v1;
    arc->d0_m = d0;
    arc->d1_m = d1;
    arc->a_mps2 = a;
    return 0;
}

/* The constant deceleration of the arc that leaves (v, d) in direction dir
 * (-1: in rear, speed rising; +1: ahead, speed falling), evaluated inside
 * the location segment and the speed interval it starts in. */
static double arc_decel(const bc_etcs_context *ctx, bc_decel_kind kind, const bc_ctx_loc *loc,
                        double v, double v_next)
{
    double v_mid = isfinite(v_next) ? 0.5 * (v + v_next) : v + 1.0;
    return bc__ctx_decel(ctx, kind, v_mid, loc);
}

/* In rear from (v, d) up to v_top: each arc ends at the next key above v or
 * at the next break in rear of d, whichever comes first. */
static int build_rear(bc_curve *c, const bc_etcs_context *ctx, double v, double d, double v_top,
                      bc_etcs_diag *diag)
{
    while (v < v_top) {
        double d_end;
        const bc_ctx_loc *loc = bc__ctx_segment(ctx, d, -1, &d_end);
        double v_key = bc__ctx_key_above(ctx, c->kind, v);
        double a = arc_decel(ctx, c->kind, loc, v, v_key);
        if (!(a > 0.0))
            return no_decel(diag, c->kind, a, 0.5 * (v + fmin(v_key, v_top)), d);
        double v_end = fmin(v_key, v_top);
        double dd = (v_end - v) * (v_end + v) / (2.0 * a);
        double v1, d1;
        if (d - dd < d_end) {
            d1 = d_end;
            v1 = fmin(sqrt(v * v + 2.0 * a * (d - d_end)), v_end);
        } else {
            d1 = d - dd;
            v1 = v_end;
        }
        int rc = push(c, v, v1, d, d1, a);
        if (rc < 0)
            return rc;
        v = v1;
        d = d1;
    }
    return 0;
}

/* Ahead from (v, d) down to v_foot; the arcs are pushed from high to low
 * speed and reversed by the caller. */
static int build_forward(bc_curve *c, const bc_etcs_context *ctx, double v, double d, double v_foot,
                         double *ret_d_foot, bc_etcs_diag *diag)
{
    while (v > v_foot) {
        double d_end;
        const bc_ctx_loc *loc = bc__ctx_segment(ctx, d, +1, &d_end);
        double v_key = bc__ctx_key_below(ctx, c->kind, v);
        double v_end = fmax(v_key, v_foot);
        double a = bc__ctx_decel(ctx, c->kind, 0.5 * (v + v_end), loc);
        if (!(a > 0.0))
            return no_decel(diag, c->kind, a, 0.5 * (v + v_end), d);
        double dd = (v - v_end) * (v + v_end) / (2.0 * a);
        double v1, d1;
        if (d + dd > d_end) {
            d1 = d_end;
            v1 = fmax(sqrt(fmax(v * v - 2.0 * a * (d_end - d), 0.0)), v_end);
        } else {
            d1 = d + dd;
            v1 = v_end;
        }
        int rc = push(c, v1, v, d1, d, a);
        if (rc < 0)
            return rc;
        v = v1;
        d = d1;
    }
    *ret_d_foot = d;
    return 0;
}

int bc_curve_build(bc_curve *ret, const bc_etcs_context *ctx, bc_decel_kind kind, double d_ref_m,
                   double v_ref_mps, double v_foot_mps, double v_top_mps, bc_etcs_diag *diag)
{
    bc_curve *c = ret;
    if (!(v_foot_mps >= 0.0 && v_ref_mps >= v_foot_mps && v_top_mps > v_ref_mps) ||
        !isfinite(d_ref_m) || !isfinite(v_top_mps) || (int)kind < 0 || kind >= BC_DECEL_KINDS)
        return -EINVAL;
    c->kind = kind;
    c->n = 0;
    c->v_foot_mps = v_foot_mps;
    c->d_foot_m = d_ref_m;
    c->v_top_mps = v_top_mps;
    int rc = build_forward(c, ctx, v_ref_mps, d_ref_m, v_foot_mps, &c->d_foot_m, diag);
    if (rc < 0)
        return rc;
    for (int i = 0, j = c->n - 1; i < j; i++, j--) {
        bc_arc t = c->arcs[i];
        c->arcs[i] = c->arcs[j];
        c->arcs[j] = t;
    }
    return build_rear(c, ctx, v_ref_mps, d_ref_m, v_top_mps, diag);
}

int bc_curve_distance(const bc_curve *c, double v_mps, double *ret_d_m)
{
    if (!(v_mps >= c->v_foot_mps && v_mps <= c->v_top_mps) || c->n == 0) {
        if (v_mps == c->v_foot_mps) {
            *ret_d_m = c->d_foot_m;
            return 0;
        }
        return -ERANGE;
    }
    /* the first arc with v1 >= v */
    int lo = 0, hi = c->n - 1;
    while (lo < hi) {
        int mid = (lo + hi) / 2;
        if (c->arcs[mid].v1_mps < v_mps)
            lo = mid + 1;
        else
            hi = mid;
    }
    const bc_arc *a = &c->arcs[lo];
    *ret_d_m = a->d0_m - (v_mps - a->v0_mps) * (v_mps + a->v0_mps) / (2.0 * a->a_mps2);
    return 0;
}

int bc_curve_speed(const bc_curve *c, double d_m, double *ret_v_mps)
{
    if (d_m >= c->d_foot_m || c->n == 0) {
        if (d_m < c->d_foot_m)
            return -ERANGE;
        *ret_v_mps = c->v_foot_mps;
        return 0;
    }
    if (d_m < c->arcs[c->n - 1].d1_m)
        return -ERANGE;
    /* the first arc with d1 <= d (d decreases along the arcs) */
    int lo = 0, hi = c->n - 1;
    while (lo < hi) {
        int mid = (lo + hi) / 2;
        if (c->arcs[mid].d1_m > d_m)
            lo = mid + 1;
        else
            hi = mid;
    }
    const bc_arc *a = &c->arcs[lo];
    *ret_v_mps = sqrt(a->v0_mps * a->v0_mps + 2.0 * a->a_mps2 * (a->d0_m - d_m));
    return 0;
}
