/* Shared by context.c and curve.c: the deceleration and segment lookups a
 * curve walk needs. Not installed, not part of the API (context.h). */
#ifndef BC_ETCS_CONTEXT_INTERNAL_H
#define BC_ETCS_CONTEXT_INTERNAL_H

#include "etcs/context.h"

/* The deceleration of kind k at speed v_mps with the
 * location terms *loc; the segment a curve crosses next when it leaves d_m
 * in rear (dir = -1) or ahead (dir = +1), with the location where that
 * segment ends (-/+INFINITY if open); the first key strictly above v_mps
 * (INFINITY if none) and the last key strictly below (-INFINITY if none). */
double bc__ctx_decel(const bc_etcs_context *c, bc_decel_kind k, double v_mps,
                     const bc_ctx_loc *loc);
const bc_ctx_loc *bc__ctx_segment(const bc_etcs_context *c, double d_m, int dir, double *ret_end_m);
double bc__ctx_key_above(const bc_etcs_context *c, bc_decel_kind k, double v_mps);
double bc__ctx_key_below(const bc_etcs_context *c, bc_decel_kind k, double v_mps);

#endif
