/* The daemon-facing entry of the ETCS curves: every curve and limit for a
 * target list (SUBSET-026 3.13.8, 3.13.9; docs/etcs.md sections 5-8)
 * rebuilt into caller-provided memory, and the limits of the current train
 * state for each target. Which target is most restrictive, and what the
 * train must do, is decided by the supervision (etcs/supervise.h).
 *
 * No allocation, no global state, bounded time: at most
 * BC_TARGETS_MAX x the bound of bc_limits_prepare (etcs/limits.h). The work
 * area is large (about 1.1 MB for BC_TARGETS_MAX targets): allocate it
 * once at start-up, statically or on the heap. */
#ifndef BC_ETCS_TARGETS_H
#define BC_ETCS_TARGETS_H

#include "etcs/limits.h"

#define BC_TARGETS_MAX 16

typedef struct bc_target_limits {
    int n;                               /* targets of the last rebuild */
    double t_bs_factor;                  /* A.3.10 factor of the last rebuild (1: none) */
    int rc[BC_TARGETS_MAX];              /* 0, or the error of that target's curves */
    bc_etcs_diag diag[BC_TARGETS_MAX];   /* why, when rc[i] < 0 */
    bc_limits_row row[BC_TARGETS_MAX];   /* limits at the train state, rc[i] == 0 */
    bc_limits_prep prep[BC_TARGETS_MAX]; /* curves of each target, for later queries */
    bc_scenario scratch;                 /* the scenario with one target at a time */
} bc_target_limits;

/* Rebuild the curves and limits of n targets (1 <= n <= BC_TARGETS_MAX) for
 * the train, national values, track profiles, train state and options of
 * sc: target i replaces sc->track.target; the release speed of sc applies
 * to EOA/SvL targets only. Curves are built for speeds up to
 * max(v_est_max_mps, state speed) and accelerations up to a_est_max_mps2,
 * so that bc_target_limits_query can evaluate other speeds afterwards.
 * Every target is computed even if another fails; returns 0 when all
 * succeeded, the first error otherwise (-EINVAL for n out of range), with
 * each target's code in work->rc and its reason in work->diag. */
int bc_target_limits_rebuild(bc_target_limits *work, const bc_scenario *sc,
                             const bc_target *targets, int n, double v_est_max_mps,
                             double a_est_max_mps2);

/* bc_target_limits_rebuild with the service brake feedback's factor on
 * T_bs1 / T_bs2 (bc_limits_eval_fb; 1 = bc_target_limits_rebuild): it
 * applies to the rows of the rebuild and to every later query. -EINVAL
 * also for a factor outside [0, 1]. */
int bc_target_limits_rebuild_fb(bc_target_limits *work, const bc_scenario *sc,
                                const bc_target *targets, int n, double v_est_max_mps,
                                double a_est_max_mps2, double t_bs_factor);

/* The limits of target i at speed v_mps and acceleration a_est_mps2 on the
 * curves of the last rebuild, with its feedback factor: 0, -EINVAL (i out
 * of range or the target failed), -ERANGE (beyond what was prepared). */
int bc_target_limits_query(const bc_target_limits *work, int i, double v_mps, double a_est_mps2,
                           bc_limits_row *ret);

#endif
