/* Braking-to-target supervision limits of one target (SUBSET-026 3.13.9.3,
 * 3.13.9.4; docs/etcs.md sections 7 and 8; output conventions and
 * existence rules of docs/scenario.md 8): for a speed V taken as
 * V_est, the terms V_delta0/1/2, T_traction, T_berem, V_bec, D_bec, T_bs1,
 * T_bs2, T_indication, and the limits EBI, SBI1, SBI2, FLOI, W, P (with the
 * GUI when Q_NVGUIPERM), I; the release speed (fixed, national or on-board
 * calculated) and the start of release speed monitoring.
 *
 * Distances are "before the reference location R" (R - d, positive in rear
 * of R, docs/etcs.md 0) and locate the train's estimated front end: limits
 * derived from the EBD (compared with the max safe front in the SRS) are
 * moved over_m in rear. A.3.12 (reduced build-up times) is not applied:
 * T_be_reduced = T_be, T_bs_reduced = T_bs, on the safe side.
 *
 * Use: bc_limits_prepare once per target / scenario change (builds the
 * context and the EBD, SBD and GUI arc chains in the caller's
 * bc_limits_prep, no allocation), then bc_limits_eval per speed (a few
 * binary searches over at most BC_CURVE_MAX_ARCS arcs and the break list:
 * about 0.1 us). bc_limits_current does both for the scenario's train state. */
#ifndef BC_ETCS_LIMITS_H
#define BC_ETCS_LIMITS_H

#include <stdbool.h>

#include "etcs/context.h"
#include "etcs/curve.h"

typedef struct bc_limits_prep {
    bc_etcs_context ctx;
    bc_curve ebd; /* EOA/SvL: foot (SvL, 0); LOA/MRSP: (R, Vt + dV_ebi(Vt)) to Vt */
    bc_curve sbd; /* EOA/SvL only: foot (EOA, 0) */
    bc_curve gui; /* Q_NVGUIPERM only: foot (EOA, 0) or (P(Vt), Vt) */
    bool is_eoa;  /* target kind EOA/SvL */
    bool has_gui;
    bool inhibit_vd0;         /* V_delta0 = 0 (Q_NVINHSMICPERM or speed_inaccuracy "none") */
    bool sb_available;        /* sb_command and Q_NVSBTSMPERM */
    bool fb_available;        /* sb_feedback and Q_NVSBFBPERM */
    double over_m;            /* position confidence interval, ahead */
    double v_est_max_mps;     /* highest V_est the curves were built for */
    double a_est_max_mps2;    /* highest A_est they were built for */
    double v_ceiling_max_mps; /* above this speed no limit exists */
    double d_p_target_m;      /* LOA/MRSP: d_P(V_target) of docs/etcs.md 7.8 without SB feedback
                                 effect, absolute location for the max safe front
                                 (<= the target location); the GUI foot. NaN for EOA/SvL */
    /* release speed (EOA/SvL only; docs/etcs.md 8) */
    bool has_release;               /* a release speed > 0 applies */
    double v_release_mps;           /* in force (after lowering to the MRSP); 0 if none */
    double v_release_unlowered_mps; /* given, national or calculated value */
    double d_rsm_m;                 /* RSM start = FLOI*(V_release), before R; NaN if none */
} bc_limits_prep;

/* One speed's terms and limits. Distances before R [m], NaN where the
 * quantity does not exist (docs/scenario.md 8.2). The starred values are the
 * limits before the existence rules and the RSM clipping (NaN only if they
 * were not computed: speeds above every ceiling). */
typedef struct bc_limits_row {
    double v_mps;
    /* docs/etcs.md 7.1 - 7.4, 7.7 */
    double v_delta0_mps, v_delta1_mps, v_delta2_mps;
    double t_be_s, t_bs_s; /* of the combination at the EBD point for V + V_delta0 */
    double t_traction_s, t_berem_s, t_bs1_s, t_bs2_s, t_indication_s;
    double v_bec_mps, d_bec_m;
    double ebi_star_m, sbi1_star_m, sbi2_star_m, floi_star_m, w_star_m, p_star_m, i_star_m;
    double gui_m; /* GUI_m(V), NaN without GUI */
    /* the columns of bcurve curves */
    double a_safe_mps2, a_expected_mps2;
    double ebd_m, sbd_m;
    double ebi_m, sbi1_m, sbi2_m, floi_m, w_m, p_m, i_m;
} bc_limits_row;

/* Prepare sc for V_est in [0, v_est_max_mps] and A_est up to
 * a_est_max_mps2: context, curves up to the highest speed any of these rows
 * needs (V_bec of v_est_max_mps or of the highest ceiling, the release
 * speed), release speed and RSM start. Bounded time: the context's
 * break list (<= 257 breaks x 64 gradient elements), three curves of
 * <= BC_CURVE_MAX_ARCS arcs, 64 bisection steps for an on-board release
 * speed; no allocation, no loop depends on data beyond these bounds.
 * Returns 0 or the errors of bc_ctx_init / bc_curve_build (-EDOM: a
 * deceleration <= 0 or the conversion model not applicable; -EINVAL);
 * *diag (optional) explains. On failure *ret is scratch (unspecified). */
int bc_limits_prepare(bc_limits_prep *ret, const bc_scenario *sc, double v_est_max_mps,
                      double a_est_max_mps2, bc_etcs_diag *diag);

/* The row for V_est = v_mps with measured acceleration a_est_mps2 (A_est1 =
 * max(a, 0), A_est2 = min(A_est1, 0.4)). Cheap: no curve is built.
 * Returns 0, -ERANGE if v_mps or a_est_mps2 exceed what p was prepared for
 * (or v_mps < 0). */
int bc_limits_eval(const bc_limits_prep *p, double v_mps, double a_est_mps2, bc_limits_row *ret);

/* bc_limits_eval with the service brake feedback of A.3.10 (docs/etcs.md 10):
 * t_bs_factor in [0, 1] scales T_bs for T_bs1 and T_bs2 (1: no effect, 0:
 * locked: T_bs1 = 0 s; T_bs2 never below 2 s), as bc_sbfb_t_bs_factor
 * gives it. It applies only when the feedback is available (sb_feedback
 * and Q_NVSBFBPERM, with the SB command available); otherwise it is
 * ignored. The I limit and T_indication ignore it (docs/etcs.md 7.7: computed
 * with T_bs). The RSM start is that of the preparation (factor 1).
 * t_bs_factor = 1 gives bc_limits_eval bit for bit. Returns 0, -EINVAL
 * (factor outside [0, 1] or NaN), -ERANGE as bc_limits_eval. */
int bc_limits_eval_fb(const bc_limits_prep *p, double v_mps, double a_est_mps2, double t_bs_factor,
                      bc_limits_row *ret);

/* d_P(V_target) of an LOA/MRSP target (docs/etcs.md 7.8: A_est = 0, V_delta0t =
 * f41(V_target) unless inhibited, T_berem_min, T_traction_max, T_bs_foot;
 * 3.3.0 with T_be and T_bs) as an absolute location for the max safe
 * front, not beyond the target; t_bs_factor as in bc_limits_eval_fb
 * (it changes T_bs_foot = T_bs2 when the feedback is available). The
 * displayed target distance, the masking of the MRDT and the GUI foot use
 * it. Returns 0, or -EINVAL (an EOA/SvL target, factor outside [0, 1]). */
int bc_limits_p_target_m(const bc_limits_prep *p, double t_bs_factor, double *ret_d_m);

/* The daemon's entry: prepare for the scenario's train state (V_est =
 * sc->state.v_mps, A_est = sc->state.a_mps2) into *work and evaluate that
 * state's row into *ret. Same bounds and errors as bc_limits_prepare. */
int bc_limits_current(bc_limits_prep *work, const bc_scenario *sc, bc_limits_row *ret,
                      bc_etcs_diag *diag);

/* V_MRSP (docs/etcs.md 6) at the location of a limit given as distance before R
 * [m/s]. */
double bc_limits_mrsp_at_mps(const bc_limits_prep *p, double x_m);

#endif
