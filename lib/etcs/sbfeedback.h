/* Service brake feedback from the main brake pipe pressure (SUBSET-026
 * A.3.10, docs/etcs.md 10): when the driver is already braking, the
 * service brake build-up time T_bs used for SBI1/SBI2 (docs/etcs.md 7.4) is
 * scaled down, and locked at T_bs1 = 0 s / T_bs2 = 2 s once the pipe is
 * below p2; the displayed permitted speed, SBI speed and target distance
 * are then kept from rising. Includes the reference pressure p0: start-up
 * detection and the once-per-second adaptation.
 *
 * Use it only when the SB feedback is available (implemented and
 * Q_NVSBFBPERM) and the SB command is available; otherwise T_bs1/T_bs2 come
 * from docs/etcs.md 7.4 directly. Pressures in kPa (the unit of A.3.10, whose
 * thresholds and steps are exact in it: p_kpa = 100 p_bar), times in s on
 * the caller's monotonic clock. State is the caller's; no allocation, no
 * global state, deterministic.
 *
 * Daemon order in one cycle: bc_sbfb_cycle (with the monitoring type of the
 * previous bc_sup_cycle, as the limits of this cycle need T_bs1/T_bs2
 * before the supervision runs), limits with bc_sbfb_t_bs1_s/_t_bs2_s,
 * bc_sup_cycle, bc_sbfb_display_update with the MRDT. */
#ifndef BC_ETCS_SBFEEDBACK_H
#define BC_ETCS_SBFEEDBACK_H

#include <stdbool.h>
#include <stdint.h>

#include "etcs/supervise.h"

#define BC_SBFB_DP1_KPA 30.0  /* p1 = p0 - 30: braking starts */
#define BC_SBFB_DP2_KPA 60.0  /* p2 = p0 - 60: T_bs locked */
#define BC_SBFB_DP3_KPA 150.0 /* p3 = p0 - 150: full service */
#define BC_SBFB_P0_MIN_KPA 400.0
#define BC_SBFB_P0_MAX_KPA 550.0     /* also the limit of p in the adaptation */
#define BC_SBFB_STABLE_BAND_KPA 20.0 /* start-up: within +-20 kPa ... */
#define BC_SBFB_STABLE_TIME_S 3.0    /* ... over 3 s */
#define BC_SBFB_ADAPT_PERIOD_S 1.0
#define BC_SBFB_ADAPT_UP_KPA 1.5
#define BC_SBFB_ADAPT_DOWN_KPA 0.5

/* How T_bs is used this cycle. */
typedef enum {
    BC_SBFB_FULL = 0, /* T_bs1 = T_bs2 = T_bs (no feedback effect) */
    BC_SBFB_SCALED,   /* T_bs * factor, capped at T_bs; T_bs2 >= 2 s */
    BC_SBFB_LOCKED,   /* T_bs1 = 0 s, T_bs2 = 2 s */
} bc_sbfb_mode;

typedef struct bc_sbfb_output {
    bool p0_known; /* false until a stable start-up pressure was seen */
    double p0_kpa; /* reference pressure; 0 while !p0_known */
    bc_sbfb_mode mode;
    double factor;        /* SCALED: (p - p3) / (p0 - p3), > 0.4; else 1 (FULL), 0 (LOCKED) */
    bool feedback_active; /* A.3.10 feedback_active */
    bool locked;          /* A.3.10 Tbs_locked */
    bool lock_display;    /* T_bs1 decreased while the feedback is active: the
                             displayed values are locked (bc_sbfb_display_update) */
} bc_sbfb_output;

/* The three displayed values A.3.10 locks. */
typedef struct bc_sbfb_display {
    double v_permitted_mps;
    double v_sbi_mps;
    double target_distance_m;
} bc_sbfb_display;

/* Caller-owned state; fields are internal, set them through bc_sbfb_init. */
typedef struct bc_sbfb_state {
    bool p0_known;
    double p0_kpa;
    bool window; /* start-up stability window open */
    double window_t0_s, window_ref_kpa;
    double t_adapt_s; /* time of the last adaptation step */
    bool has_t;
    double t_prev_s;
    bc_sup_monitoring mon_prev;
    bool active, locked;
    double f1_prev; /* T_bs1 / T_bs of the previous cycle */
    bool lock_pending;
    bool disp_locked[3];
    double disp_lock[3];
    bool has_disp_prev;
    double disp_prev[3];
    bool disp_has_mrdt;
    uint32_t disp_mrdt_id;
} bc_sbfb_state;

/* Start state: p0 unknown, CSM, feedback inactive, nothing locked. */
void bc_sbfb_init(bc_sbfb_state *ret);

/* One cycle at time t_s with the pipe pressure p_bp_kpa and the monitoring
 * type mon. Updates p0 (start-up detection, then one adaptation step per
 * elapsed second), then runs A.3.10: on entering TSM, or RSM not from TSM,
 * the feedback and the locks are reset; in TSM/RSM it activates at
 * p <= p1, scales T_bs by (p - p3)/(p0 - p3) while p > p2 and locks below
 * (for good, until the next reset); in CSM it is FULL. While p0 is unknown
 * the mode is FULL. Returns 0, or -EINVAL (t_s or p_bp_kpa not finite, t_s
 * earlier than the previous call, mon out of range), *st and *ret then
 * untouched. */
int bc_sbfb_cycle(bc_sbfb_state *st, double t_s, double p_bp_kpa, bc_sup_monitoring mon,
                  bc_sbfb_output *ret);

/* T_bs1 [s] for a target whose service build-up time is t_bs_s (>= 0). */
double bc_sbfb_t_bs1_s(const bc_sbfb_output *o, double t_bs_s);

/* T_bs2 [s] for t_bs_s: as T_bs1 but 2 s when locked, and never below
 * T_bs2_locked = 2 s (docs/etcs.md 7.4, SB command and feedback available). */
double bc_sbfb_t_bs2_s(const bc_sbfb_output *o, double t_bs_s);

/* The factor on T_bs this cycle, for bc_limits_eval_fb: 1 (FULL), the
 * scaled factor capped at 1 (SCALED), 0 (LOCKED); so that T_bs1 = T_bs x
 * factor and T_bs2 = max(T_bs x factor, 2 s) are bc_sbfb_t_bs1_s and
 * bc_sbfb_t_bs2_s. */
double bc_sbfb_t_bs_factor(const bc_sbfb_output *o);

/* Whether any displayed value is held by a lock after the last
 * bc_sbfb_display_update. */
bool bc_sbfb_display_locked(const bc_sbfb_state *st);

/* The displayed values from the newly computed ones (A.3.10): a lock
 * requested by bc_sbfb_cycle holds each value at the one displayed in the
 * previous call; a locked value is displayed until its computed value drops
 * below it (then it unlocks); all unlock when the MRDT changes (has_mrdt,
 * mrdt_id as bc_sup_output gives them) or on a feedback reset. Returns 0,
 * or -EINVAL for a NaN value (state untouched). */
int bc_sbfb_display_update(bc_sbfb_state *st, const bc_sbfb_display *computed, bool has_mrdt,
                           uint32_t mrdt_id, bc_sbfb_display *ret);

/* Fictive pipe pressure from a brake cylinder pressure (A.3.10):
 * 500 - p_cylinder_kpa / k1, k1 > 0 the vehicle constant (usually 2.0 -
 * 2.7). */
double bc_sbfb_fictive_pipe_kpa(double p_cylinder_kpa, double k1);

#endif
