/* Braking curves EBD, SBD and GUI as exact chains of parabolic arcs
 * (SUBSET-026 3.13.8, docs/etcs.md section 5, "Implementation
 * outline"). On an arc the deceleration A is constant and
 * v^2 = v0^2 + 2 A (d0 - d): the speed grows as one moves in rear of the
 * foot. An arc ends where the speed crosses a step of any speed-dependent
 * factor of the curve (bc_etcs_context keys) or the location crosses a
 * location break (gradient element start from_i or from_i + L, reduced
 * adhesion start / end + L, inhibition start); A is evaluated inside the arc,
 * so that no boundary convention can pick a neighbouring step.
 *
 * A curve lives in caller memory (fixed maximum of BC_CURVE_MAX_ARCS arcs,
 * no allocation). Building is O(arcs * log(keys + breaks)); a query is a
 * binary search over the arcs. */
#ifndef BC_ETCS_CURVE_H
#define BC_ETCS_CURVE_H

#include "etcs/context.h"

/* Each arc ends at a speed key or a location break, each of which is crossed
 * at most once (speed and location are monotone along a curve): keys +
 * breaks + the two partial end arcs, for the forward and the rear part.
 * With BC_ETCS_MAX_PROFILE = 64: 64 + 257 + 6 = 327 arcs, 13 kB a curve. */
#define BC_CURVE_MAX_ARCS (BC_CTX_MAX_KEYS + BC_CTX_MAX_BREAKS + 6)

/* One arc, stored from its low-speed end (v0, d0) to its high-speed end
 * (v1, d1): v0 <= v1, d1 <= d0, constant deceleration a > 0. */
typedef struct bc_arc {
    double v0_mps, v1_mps;
    double d0_m, d1_m;
    double a_mps2;
} bc_arc;

typedef struct bc_curve {
    bc_decel_kind kind;
    int n;             /* arcs, in increasing speed (arcs[i].v1 == arcs[i+1].v0) */
    double v_foot_mps; /* lowest speed of the curve (the foot) */
    double d_foot_m;   /* its location */
    double v_top_mps;  /* highest speed built */
    bc_arc arcs[BC_CURVE_MAX_ARCS];
} bc_curve;

/* Build the curve of deceleration kind `kind` through the reference point
 * (d_ref_m, v_ref_mps): forward beyond d_ref_m down to v_foot_mps (only if
 * v_ref_mps > v_foot_mps: the EBD of an MRSP decrease or LOA, through
 * (R, V_target + dV_ebi(V_target)) down to V_target) and in rear of it up to
 * v_top_mps (> v_ref_mps). For an EOA/SvL curve v_ref_mps = v_foot_mps = 0.
 * Returns 0; -EDOM if the deceleration is <= 0 (or NaN) somewhere on the
 * curve (docs/etcs.md 5 and 12 item 13), -ENOSPC if more than BC_CURVE_MAX_ARCS
 * arcs would be needed (cannot happen for contexts from bc_ctx_init),
 * -EINVAL for inconsistent speeds. *diag, if given, says where. */
int bc_curve_build(bc_curve *ret, const bc_etcs_context *c, bc_decel_kind kind, double d_ref_m,
                   double v_ref_mps, double v_foot_mps, double v_top_mps, bc_etcs_diag *diag);

/* d(V): the location where the curve reaches v_mps. Returns 0, -ERANGE if
 * v_mps is below the foot or above v_top_mps. */
int bc_curve_distance(const bc_curve *c, double v_mps, double *ret_d_m);

/* V(d): the curve speed at location d_m; the foot speed at and beyond the
 * foot. Returns 0, -ERANGE in rear of the highest speed built. */
int bc_curve_speed(const bc_curve *c, double d_m, double *ret_v_mps);

#endif
