/* A scenario prepared for curve and limit evaluation (SUBSET-026 3.13.4 -
 * 3.13.6, docs/etcs.md sections 3 and 4): the deceleration step
 * functions of each special-brake combination with the integrated
 * correction factors folded in, the build-up times for the target, and every
 * location-dependent term (compensated gradient, reduced adhesion, special
 * brake inhibition) as a piecewise-constant function of the fictive front
 * location with one sorted break list.
 *
 * Everything lives in the caller's bc_etcs_context (no allocation, no global
 * state); bc_ctx_init copies the scenario, so the context does not refer to
 * the caller's data afterwards. Units: SI (m/s, m, s, m/s^2, per mille). */
#ifndef BC_ETCS_CONTEXT_H
#define BC_ETCS_CONTEXT_H

#include <stdbool.h>
#include <stddef.h>

#include "etcs/model.h"

/* Union of the speed steps of up to three factors of 7 steps each (gamma:
 * A_brake_emergency x Kdry_rst x Kwet_rst = 1 + 3*6 = 19 entries; lambda:
 * A_brake_emergency (6) x Kv_int (5) = 10). */
#define BC_CTX_MAX_SPEED_STEPS 24
/* Speed keys of one curve over all combinations (2 x 19 for A_safe;
 * 7 + 5 + 5 for A_normal_service). */
#define BC_CTX_MAX_KEYS 64
/* Location breaks: from_i and from_i + L of every gradient element, from and
 * to + L of every reduced adhesion zone, and the inhibition start. */
#define BC_CTX_MAX_BREAKS (4 * BC_ETCS_MAX_PROFILE + 1)

/* A step function of speed with more entries than bc_step_fn (a product of
 * factors): entry k applies for from_k < v <= from_k+1 (docs/etcs.md 0). */
typedef struct bc_ctx_step_fn {
    int n;
    double from_mps[BC_CTX_MAX_SPEED_STEPS];
    double value[BC_CTX_MAX_SPEED_STEPS];
} bc_ctx_step_fn;

/* The braking of one special-brake combination for the prepared target. */
typedef struct bc_ctx_brakes {
    bc_ctx_step_fn a_brake_safe;    /* A_brake_safe(V) [m/s^2] (4.1, before A_MAXREDADH) */
    bc_ctx_step_fn a_brake_service; /* A_brake_service(V) [m/s^2] */
    double t_be_s, t_bs_s;          /* T_be (Kt_int applied), T_bs: cm0 or cmt (4.6) */
    double t_be_react_s, t_bs_react_s;
} bc_ctx_brakes;

/* The location-dependent terms for one fictive front position. */
typedef struct bc_ctx_loc {
    double grad_permille;    /* lowest gradient under [d - L, d], uncovered = 0 */
    double a_gradient_mps2;  /* A_gradient (3), rotating mass rule */
    double a_maxredadh_mps2; /* A_MAXREDADH inside reduced adhesion, NaN = no limit */
    int comb;                /* 0 normal combination, 1 inhibited (4.5) */
} bc_ctx_loc;

/* Which deceleration a curve uses. */
typedef enum {
    BC_DECEL_SAFE = 0, /* A_safe: EBD */
    BC_DECEL_EXPECTED, /* A_expected: SBD */
    BC_DECEL_NORMAL,   /* A_normal_service: GUI */
    BC_DECEL_KINDS
} bc_decel_kind;

typedef struct bc_ctx_keys {
    int n;
    double v_mps[BC_CTX_MAX_KEYS]; /* sorted, unique, keys[0] == 0 */
} bc_ctx_keys;

/* A failure explained: the scenario's JSON path and a reason (for the
 * "FILE: PATH: reason" messages of bcurve). */
typedef struct bc_etcs_diag {
    char path[96];
    char reason[224];
} bc_etcs_diag;

typedef struct bc_etcs_context {
    bc_scenario sc;          /* copy of the prepared scenario */
    double length_m;         /* L_TRAIN */
    double d_ref_m;          /* R: EOA, LOA or MRSP target location */
    double d_target_m;       /* EBD target: SvL, LOA or MRSP location */
    double v_target_mps;     /* 0 for EOA/SvL */
    double a_ebmax_mps2;     /* A_ebmax (lambda: Kv_int a/b interpolation), else NaN */
    double a_maxredadh_mps2; /* the train's A_MAXREDADH, NaN = no limit */
    int n_comb;              /* 1, or 2 for a gamma train with an inhibition zone */
    bc_ctx_brakes comb[2];
    bool has_normal_service;
    bc_step_fn a_brake_normal_service, kn_plus, kn_minus;
    bc_ctx_keys keys[BC_DECEL_KINDS]; /* speed keys of every factor of each curve */
    int n_breaks;
    double breaks_m[BC_CTX_MAX_BREAKS];    /* sorted, unique */
    bc_ctx_loc seg[BC_CTX_MAX_BREAKS + 1]; /* seg[j]: breaks_m[j-1] < d < breaks_m[j] */
    bc_ctx_loc at[BC_CTX_MAX_BREAKS];      /* at[j]: d == breaks_m[j] */
} bc_etcs_context;

/* Prepare sc (validated by the reader, bc_scenario_read) into *ret: the
 * conversion model for lambda trains (Kv_int with the a/b interpolation on
 * A_ebmax, Kr_int(L_TRAIN), Kt_int on the emergency times), the gamma models
 * and Kdry_rst (Kwet_rst + M_NVAVADH (1 - Kwet_rst)), cm0 build-up times for
 * a target speed 0 and cmt otherwise, the break list.
 * Returns 0, -EDOM (conversion model not applicable), -EINVAL (inconsistent
 * scenario, e.g. Q_NVGUIPERM without a normal service model); on failure
 * *diag (if not NULL) names the JSON path and the reason, and *ret is
 * scratch (a large caller buffer: it is filled in place, not copied). */
int bc_ctx_init(bc_etcs_context *ret, const bc_scenario *sc, bc_etcs_diag *diag);

/* The terms for the fictive front at d_m (exact, also on a break). */
const bc_ctx_loc *bc_ctx_loc_at(const bc_etcs_context *c, double d_m);

/* The combination in force at d_m (4.5). */
const bc_ctx_brakes *bc_ctx_brakes_at(const bc_etcs_context *c, double d_m);

/* Compensated gradient [per mille] and A_gradient [m/s^2] at d_m (3). */
double bc_ctx_gradient_permille(const bc_etcs_context *c, double d_m);
double bc_ctx_a_gradient_mps2(const bc_etcs_context *c, double d_m);

/* A_safe (4.1), A_expected and A_normal_service (4.4) at speed v_mps for the
 * fictive front at d_m [m/s^2]; step values with the "v > v_from" rule.
 * A_normal_service is NaN without a normal service model. */
double bc_ctx_a_safe_mps2(const bc_etcs_context *c, double v_mps, double d_m);
double bc_ctx_a_expected_mps2(const bc_etcs_context *c, double v_mps, double d_m);
double bc_ctx_a_normal_service_mps2(const bc_etcs_context *c, double v_mps, double d_m);

/* The MRSP including the train's maximum speed at d_m [m/s] (before the
 * first element: the first element's speed), and its lowest value over
 * [from_m, to_m] (from_m <= to_m). */
double bc_ctx_mrsp_mps(const bc_etcs_context *c, double d_m);
double bc_ctx_mrsp_min_mps(const bc_etcs_context *c, double from_m, double to_m);
/* The highest MRSP value anywhere [m/s]. */
double bc_ctx_mrsp_max_mps(const bc_etcs_context *c);

#endif
