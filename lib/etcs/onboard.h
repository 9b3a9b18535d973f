/* One onboard supervision cycle, as the daemon runs it: the latched train
 * state and the movement authority in, the supervision limits, status and
 * commands out (SUBSET-026 3.13.9, 3.13.10; docs/etcs.md sections
 * 7-9). It composes the library: the target list of the track
 * (bc_target_limits_rebuild), the limit locations of every target for the
 * current speed, and the decision (bc_sup_cycle); and it defines the safe
 * reaction to inputs that cannot be trusted.
 *
 * Pure and deterministic: the caller owns bc_onboard (large: allocate it
 * once), no allocation after bc_onboard_init, no I/O, no clock: time comes
 * in with the inputs. Design note: docs/daemon.md. */
#ifndef BC_ETCS_ONBOARD_H
#define BC_ETCS_ONBOARD_H

#include <stdbool.h>
#include <stdint.h>

#include "etcs/sbfeedback.h"
#include "etcs/supervise.h"
#include "etcs/targets.h"

/* MRSP-decrease targets supervised at once, nearest first (the EOA and the
 * SvL take the other two of the supervision's BC_SUP_MAX_TARGETS). */
#define BC_ONBOARD_MAX_MRSP_TARGETS 9

/* Why the safe reaction is applied (Intervention with the emergency brake
 * commanded until the cause is gone). */
typedef enum {
    BC_SAFE_NONE = 0,
    BC_SAFE_SPEED_UNKNOWN,        /* no valid speed/position sample, or too old */
    BC_SAFE_INPUT_INVALID,        /* a sample out of range, NaN, fronts out of order */
    BC_SAFE_CURVES_FAILED,        /* a target's curves could not be built (deceleration <= 0) */
    BC_SAFE_NO_AUTHORITY,         /* the front is at or beyond the EOA */
    BC_SAFE_ODOMETRY_IMPLAUSIBLE, /* the odometry failed a plausibility check (etcs/latch.h):
                                     held until standstill */
    BC_SAFE_START_UP,             /* after a start, until standstill and a fresh MA (the
                                     daemon's, docs/daemon.md "Restart on the safe side") */
    BC_SAFE_REASONS
} bc_safe_reason;

const char *bc_safe_reason_name(bc_safe_reason r);

typedef struct bc_onboard_config {
    double max_input_age_s; /* older speed/position samples are stale (default 0.5 s) */
    double standstill_mps;  /* at or below: standstill (default 0.05 km/h) */
} bc_onboard_config;

void bc_onboard_config_default(bc_onboard_config *ret);

/* The inputs latched at the start of a cycle. */
typedef struct bc_onboard_inputs {
    double t_s;                /* cycle time (simulated or monotonic) */
    bool have_odometry;        /* a speed/position sample has been received */
    double odometry_t_s;       /* its time stamp, same clock as t_s */
    double v_mps;              /* V_est >= 0 */
    double a_mps2;             /* measured acceleration */
    double front_m;            /* destfront */
    double over_m, under_m;    /* confidence interval, >= 0 */
    bool have_brake_pipe;      /* p_bp_kpa holds a valid, current main brake pipe
                                  pressure (false: the SB feedback has no effect) */
    double p_bp_kpa;           /* main brake pipe pressure [kPa] (A.3.10 unit) */
    bool odometry_implausible; /* the input latch found the odometry implausible: the safe
                                  reaction odometry_implausible */
    bool trip_acknowledged;    /* the driver acknowledges the train trip (DMI); ends
                                  the trip status at standstill only */
} bc_onboard_inputs;

/* The published result of one cycle. Speeds in m/s, distances in m; a
 * speed or distance that does not exist is NaN. */
typedef struct bc_onboard_output {
    uint64_t cycle;
    bc_sup_monitoring monitoring;
    bc_sup_status status;
    bool warning, tco, sb, eb;
    bc_safe_reason safe_reason;
    double v_mrsp_mps;            /* ceiling at the front */
    double v_permitted_mps;       /* P speed at the front (most restrictive target, <= V_MRSP);
                                     displayed value: A.3.10 lock applied */
    double v_warning_mps;         /* W speed at the front */
    double v_sbi_mps;             /* SBI speed at the front; displayed value (A.3.10 lock) */
    double v_ebi_mps;             /* EBI speed at the front */
    double v_release_mps;         /* release speed of the EOA, NaN if none */
    double v_target_mps;          /* of the MRDT, NaN if none */
    double target_distance_m;     /* of the MRDT (docs/etcs.md 9: MRSP/LOA from d_P(V_target) of
                                     docs/etcs.md 7.8), NaN if none; displayed value (A.3.10 lock) */
    double indication_distance_m; /* from the front to the MRDT's I location, NaN if none */
    int mrdt;                     /* index into bc_onboard.targets, -1 if none */
    int n_targets;
    bool curves_changed; /* the target list or the train changed since the last cycle */
    double t_bs_factor;  /* A.3.10 factor on T_bs used by the limits (1: no feedback effect) */
    bool display_locked; /* an A.3.10 display lock holds P, SBI speed or target distance */
    bool trip;           /* train trip status (docs/etcs.md 9): emergency brake and
                            Intervention until standstill and acknowledgement */
} bc_onboard_output;

typedef struct bc_onboard {
    bc_onboard_config cfg;
    bc_scenario sc; /* train, national values, track (MA), options; state set per cycle */
    int n_targets;
    bc_target targets[BC_ONBOARD_MAX_MRSP_TARGETS + 1];
    uint32_t target_key[BC_ONBOARD_MAX_MRSP_TARGETS + 1]; /* identity of targets[i] within
                                                             the movement authority */
    uint32_t ma_generation; /* counts movement authorities (new MA: new target ids) */
    bc_sup_config sup_cfg;
    bc_sup_state sup;
    bool fb_available; /* SB command and SB feedback available (A.3.10 applies) */
    bc_sbfb_state sbfb;
    bool tripped;        /* train trip status */
    bool trip_cond_prev; /* the trip condition held in the previous cycle */
    bc_target_limits work;
    uint64_t cycle;
    bool curves_dirty;
} bc_onboard;

/* Start from a scenario (train, national values, track with its target,
 * options). Returns 0 or -EINVAL (the scenario's target is not an EOA/SvL
 * or LOA: an MRSP target comes from the MRSP profile by itself). */
int bc_onboard_init(bc_onboard *ob, const bc_scenario *sc, const bc_onboard_config *cfg);

/* A new movement authority: the track (gradients, MRSP, target, release
 * speed) of sc replaces the current one; the train is kept. Targets get new
 * ids (the MRDT is then "removed", docs/etcs.md 9 Table 16) unless the end of
 * authority and the MRSP profile are unchanged. */
int bc_onboard_set_track(bc_onboard *ob, const bc_track *track);

/* SUBSET-026 3.8.6, co-operative shortening of the MA: whether the train
 * (estimated front, confidence interval, speed, acceleration) can still
 * stop before the end of authority of track *t without the emergency
 * brake, i.e. its front is not at or beyond the new target's EBI location
 * at this speed (the SvL's EBI for an EoA/SvL, the LOA's otherwise). The
 * new target's curves are built in the cycle's work area, which the next
 * cycle rebuilds. Returns 1 (it can stop), 0 (it cannot, or the curves
 * cannot be built: keep the current MA) or -EINVAL. */
int bc_onboard_can_stop_before(bc_onboard *ob, const bc_track *t, double front_m, double over_m,
                               double under_m, double v_mps, double a_mps2);

/* New train data (docs/daemon.md, "Train data"): the braking description,
 * length and maximum speed of *train replace the current train from the
 * next cycle on; the national values, the track and the supervision's
 * state are kept, and the next cycle rebuilds every curve with the new
 * train and reports curves_changed. The caller validates the train first
 * (bc_ctx_init succeeds on it): an unusable one gives the safe reaction
 * curves_failed. Fixed-size copy, no allocation. Returns 0 or -EINVAL
 * (NULL). */
int bc_onboard_set_train(bc_onboard *ob, const bc_etcs_train *train);

/* One cycle. Always fills *ret (the safe reaction when the inputs or the
 * computation fail) and returns 0, or -EINVAL for NULL arguments.
 *
 * Train trip (docs/etcs.md 9): when the trip condition starts to hold (level 2:
 * dminsafefront beyond the EOA or LOA location; level 1: the min safe
 * antenna position, dminsafefront - antenna_offset_m, beyond it) the trip
 * status is set: the emergency brake and traction cut-off are commanded and
 * the status is Intervention, whatever the supervision decides, until the
 * train is at standstill and the driver acknowledges (trip_acknowledged).
 * It is an event: once acknowledged, the condition must first stop holding
 * (a new movement authority) before it can trip again. A cycle without a
 * valid position (safe reaction) keeps the status. */
int bc_onboard_cycle(bc_onboard *ob, const bc_onboard_inputs *in, bc_onboard_output *ret);

/* A train trip latched before a restart (the daemon's state file,
 * docs/daemon.md "Restart on the safe side"): the trip status is set as if
 * its condition had held in the previous cycle, so it lasts until
 * standstill and acknowledgement, and the same condition does not trip
 * again once acknowledged. Returns 0 or -EINVAL (NULL). */
int bc_onboard_restore_trip(bc_onboard *ob);

/* The curve of target i sampled at n speeds from 0 with step dv_mps: for
 * each speed the distance before the target's reference location of EBD,
 * EBI, SBD, SBI (SBI1 for an EOA, SBI2 otherwise), W, P, I (NaN where it
 * does not exist), for a display. Returns the number of points filled or
 * -EINVAL. Uses the curves of the last cycle. */
typedef struct bc_curve_point {
    double v_mps;
    double ebd_m, ebi_m, sbd_m, sbi_m, w_m, p_m, i_m;
} bc_curve_point;

int bc_onboard_sample_curves(const bc_onboard *ob, int i, double dv_mps, int n,
                             bc_curve_point *ret);

/* Reference location of target i (EOA, LOA or MRSP location) [m], NaN if i
 * is out of range. */
double bc_onboard_target_location_m(const bc_onboard *ob, int i);

#endif
