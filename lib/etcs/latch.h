/* The input latch of the onboard supervision (docs/daemon.md, "Inputs"):
 * the one place that validates, ages and counts every input of the cycle,
 * whatever the transport. The CAN reader and the DDS reader of the daemon
 * are decoders only: they hand each decoded sample with its transport
 * metadata (counter, CRC result, source time, receive time, source) to the
 * functions below, which apply the same rules to every path and latch what
 * passes:
 *
 *  - ranges, NaN and enumerations (one set of bounds, BC_INPUT_*, also used
 *    by the onboard cycle);
 *  - EN 50159 (repetition, deletion, insertion, resequencing, corruption,
 *    delay, masquerade): a CRC verdict, a sequence window per source with
 *    a confirmed re-synchronisation, freshness from the source time against
 *    the train's clock, a receive time that must not step back;
 *  - odometry plausibility: the position against the integrated speed
 *    within the confidence interval and a tolerance, the speed change
 *    within a physical acceleration, absurd locations; a violation latches
 *    the safe reaction odometry_implausible until standstill;
 *  - movement authority consistency (an increasing ma_id, increasing
 *    profiles, an end of authority not under the train) and train data
 *    field plausibility.
 *
 * Every sample handed in is counted exactly once, as accepted or by one
 * reject reason; frames lost to a counter gap and samples the transport
 * superseded are counted beside them, so that the counters add up to what
 * was sent. Pure: no allocation, no I/O, no clock (times come in). */
#ifndef BC_ETCS_LATCH_H
#define BC_ETCS_LATCH_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "etcs/onboard.h"

/* ---------------------------------------------------------------- bounds */

/* Speeds at or above this are out of range (input and train maximum). */
#define BC_INPUT_MAX_SPEED_KMH 600.0
/* |reported acceleration| at or above this is out of range [m/s^2]. */
#define BC_INPUT_MAX_ABS_ACCEL_MPS2 20.0
/* |location| at or above this is out of range (1000 km) [m]. */
#define BC_INPUT_MAX_ABS_LOCATION_M 1.0e6
/* A confidence interval side above this is out of range [m]. */
#define BC_INPUT_MAX_CONFIDENCE_M 1000.0
/* Brake pipe and brake cylinder pressures outside [0, this] are out of
 * range (gauge) [kPa]. */
#define BC_INPUT_MAX_PRESSURE_KPA 1000.0

/* The speed bound, the acceleration bound and a location's bound (finite
 * values within them). */
bool bc_input_speed_ok(double v_mps);
bool bc_input_accel_ok(double a_mps2);
bool bc_input_location_ok(double x_m);

/* ----------------------------------------------------- counting (Health) */

/* The input kinds Health reports (the IDL's InputKind). */
typedef enum {
    BC_INPUT_SPEED_POSITION = 0,
    BC_INPUT_BRAKE_PIPE,
    BC_INPUT_TRAIN_DATA,
    BC_INPUT_MOVEMENT_AUTHORITY,
    BC_INPUT_CAN,
    BC_INPUT_KINDS
} bc_input_kind;

/* Why an input frame or sample was not applied (the IDL's RejectReason).
 * stale and publisher_gone count events, the others frames or samples. */
typedef enum {
    BC_REJECT_STALE = 0,      /* the latched sample aged past max_age (event) */
    BC_REJECT_OUT_OF_RANGE,   /* a value outside its bound, a status the sender calls invalid */
    BC_REJECT_NAN,            /* a NaN or infinite value */
    BC_REJECT_CRC,            /* the CRC did not match: corruption or masquerade */
    BC_REJECT_COUNTER,        /* outside the sequence window: repetition, resequencing,
                                 insertion; an ma_id or version not increasing */
    BC_REJECT_CAN_ERROR,      /* a CAN error frame */
    BC_REJECT_BUS_OFF,        /* a cycle in bus-off (event) */
    BC_REJECT_PUBLISHER_GONE, /* the last writer went away (event) */
    BC_REJECT_PARSE,          /* an undecodable frame or log line */
    BC_REJECT_DELAYED,        /* source time older than max_age at reception: delay */
    BC_REJECT_CLOCK,          /* source time ahead of the train's clock by more than
                                 max_clock_diff, or a receive time stepping back */
    BC_REJECT_IMPLAUSIBLE,    /* odometry inconsistent (position vs integrated speed,
                                 acceleration), an MA whose end is under the train */
    BC_REJECT_ENUM,           /* an enumeration value outside its type */
    BC_REJECT_REASONS
} bc_reject_reason;

/* "stale", "out_of_range", ... as in Health and the record; "?" otherwise. */
const char *bc_reject_reason_name(bc_reject_reason r);
/* "speed_position", ... "can"; "?" otherwise. */
const char *bc_input_kind_name(bc_input_kind k);

typedef struct bc_input_stats {
    uint64_t accepted;
    uint64_t rejected[BC_REJECT_REASONS];
    uint64_t lost;       /* frames never received: counter gaps of accepted frames */
    uint64_t superseded; /* samples the transport replaced by a newer one before the latch */
    int64_t last_ns;     /* train-clock time of the last accepted sample, INT64_MIN if none */
} bc_input_stats;

/* ------------------------------------------------------------ transport */

/* The senders the latch keeps a sequence window for. */
typedef enum {
    BC_SOURCE_CAN_ODOMETRY = 0, /* BC_Odometry frames */
    BC_SOURCE_CAN_POSITION,     /* BC_Position frames */
    BC_SOURCE_CAN_BRAKE,        /* BC_Brake frames */
    BC_SOURCE_DDS_SPEED_POSITION,
    BC_SOURCE_DDS_BRAKE_PIPE,
    BC_SOURCE_DDS_TRAIN_DATA,
    BC_SOURCE_DDS_MOVEMENT_AUTHORITY,
    BC_SOURCES
} bc_input_source;

typedef enum {
    BC_CRC_NONE = 0, /* the transport has no CRC of its own (DDS: RTPS checks it) */
    BC_CRC_OK,
    BC_CRC_BAD
} bc_crc_result;

/* What the transport says about one sample. */
typedef struct bc_input_meta {
    bc_input_source source;
    int64_t rx_ns;          /* receive time on the train's (loop) clock */
    bool has_source_time;   /* source_time_ns and rx_wall_ns are set (DDS) */
    int64_t source_time_ns; /* when the sender measured it, UNIX epoch [ns] */
    int64_t rx_wall_ns;     /* the train's clock at reception, UNIX epoch [ns] */
    uint32_t counter;       /* the rolling counter as sent */
    unsigned counter_bits;  /* its width: 4 (CAN), 32 (DDS) */
    uint32_t superseded;    /* samples of this source the transport dropped for this one */
    bc_crc_result crc;
} bc_input_meta;

/* Sender status of a frame or quality of a sample (CAN status; DDS quality
 * 0..2 maps to the same values). Anything else is an invalid enumeration. */
typedef enum {
    BC_INPUT_VALID = 0,
    BC_INPUT_DEGRADED = 1,
    BC_INPUT_INVALID = 2,
    BC_INPUT_INITIALISING = 3
} bc_input_status;

/* ----------------------------------------------------- decoded samples */

typedef struct bc_input_speed {
    double v_mps, a_mps2;
    int status; /* bc_input_status */
} bc_input_speed;

typedef struct bc_input_position {
    double front_m;         /* estimated front */
    double over_m, under_m; /* confidence interval (>= 0) */
    int status;
} bc_input_position;

typedef struct bc_input_brake {
    double pipe_kpa;
    double cylinder_kpa; /* NaN: not carried by this transport */
    int status;
} bc_input_brake;

/* A movement authority as sent (raw enumerations, unchecked counts). */
#define BC_INPUT_MA_MAX_TARGETS 16
typedef struct bc_input_ma {
    uint32_t ma_id;
    int32_t level;
    double eoa_m, svl_m;
    int release_kind; /* bc_release_kind */
    double v_release_mps;
    uint32_t n_targets;
    struct {
        int kind; /* bc_target_kind */
        double location_m, v_target_mps;
    } targets[BC_INPUT_MA_MAX_TARGETS];
    uint32_t n_gradients;
    bc_gradient_elem gradients[BC_ETCS_MAX_PROFILE];
    uint32_t n_mrsp;
    bc_mrsp_elem mrsp[BC_ETCS_MAX_PROFILE];
} bc_input_ma;

/* Train data as sent; the fields the latch checks. */
typedef struct bc_input_train_data {
    uint32_t version;
    int model_source;   /* 0 lambda, 1 gamma, 2 physics */
    int brake_position; /* bc_brake_position */
    double brake_percentage_pct, length_m, max_speed_mps, mass_kg;
    uint32_t n_vehicles;
    bool strings_terminated; /* the decoder found every string NUL-terminated */
} bc_input_train_data;

/* --------------------------------------------------------------- config */

typedef struct bc_latch_config {
    double max_age_s;        /* inputs.max_age_ms: latched odometry older is stale, and a
                                sample whose source time is older on reception is delayed */
    double max_clock_diff_s; /* inputs.max_clock_diff_ms: source time ahead of the train's
                                clock by more is rejected (clock) */
    uint32_t seq_window;     /* inputs.sequence_window k: a 4-bit CAN counter must advance
                                1..k */
    uint32_t dds_seq_window; /* inputs.dds_sequence_window: a 32-bit DDS counter must advance
                                1..k (plus the samples the reader superseded): a reader that
                                keeps the newest sample only sees every k-th of a feed k
                                times faster than the cycle */
    uint32_t resync_frames;  /* inputs.resync_frames: consecutive in-sequence frames that
                                confirm a counter jump */
    double tolerance_m;      /* inputs.odometry.tolerance_m: position vs integrated speed,
                                beyond both confidence intervals */
    double max_accel_mps2;   /* inputs.odometry.max_accel_mps2: physical bound of the
                                speed change and of the reported acceleration */
    double standstill_mps;   /* at or below: standstill (the onboard's) */
} bc_latch_config;

/* 500 ms, 200 ms, 3, 16, 3, 5 m, 5 m/s^2, 0.05 km/h. */
void bc_latch_config_default(bc_latch_config *ret);

/* Fixed rules (docs/daemon.md): the position is checked against the
 * integrated speed from each of BC_LATCH_ANCHORS reference positions, one
 * taken every BC_LATCH_ANCHOR_S of plausible odometry (so the check spans
 * up to 8 s, whatever moment a fault starts); the integrated distance may
 * be off by BC_LATCH_SPEED_REL_TOL of itself (speed sensor accuracy); a
 * speed step may exceed max_accel by the speed resolution
 * BC_LATCH_SPEED_STEP_MPS; the odometry-implausible state ends after
 * BC_LATCH_CLEAR_S at standstill without a violation. */
#define BC_LATCH_ANCHORS 8
#define BC_LATCH_ANCHOR_S 1.0
#define BC_LATCH_SPEED_REL_TOL 0.02
#define BC_LATCH_SPEED_STEP_MPS 0.01
#define BC_LATCH_CLEAR_S 1.0

/* ---------------------------------------------------------------- state */

typedef struct bc_latch_seq {
    bool have;           /* a counter has been accepted */
    uint32_t last;       /* the last accepted counter */
    bool have_candidate; /* a rejected jump that may start a new sequence */
    uint32_t candidate;  /* its latest counter */
    uint32_t run;        /* in-sequence frames since the jump */
    int64_t last_rx_ns;  /* receive time of the last frame handed in */
    bool have_rx;
} bc_latch_seq;

typedef struct bc_latch {
    bc_latch_config cfg;
    bc_input_stats stats[BC_INPUT_KINDS];
    bc_latch_seq seq[BC_SOURCES];
    bool have_ma_id;
    uint32_t ma_id;
    bool have_td_version;
    uint32_t td_version;
    /* the latched values */
    bool have_speed, have_position, have_bp;
    int64_t speed_ns, position_ns, bp_ns;
    double v_mps, a_mps2;
    double front_m, over_m, under_m;
    double p_bp_kpa, p_bc_kpa;
    /* odometry plausibility: reference positions, the newest at anchor_ns */
    int n_anchors, next_anchor;
    int64_t anchor_ns;
    struct {
        double x_m, ci_m, dist_m; /* front, confidence, integrated distance there */
    } anchor[BC_LATCH_ANCHORS];
    double dist_m;    /* integrated distance up to speed_ns (speeds are >= 0) */
    bool implausible; /* the safe reaction odometry_implausible holds */
    int64_t plausible_since_ns;
    uint64_t implausible_events; /* violations (each also a rejected sample) */
    bool stopped;                /* the latched speed is at standstill ... */
    int64_t stopped_since_ns;    /* ... since this cycle */
    bool stale_prev;             /* the last cycle found the odometry stale */
} bc_latch;

int bc_latch_init(bc_latch *l, const bc_latch_config *cfg);

/* Each returns 0 (accepted and latched), 1 (rejected and counted; the
 * reason in *ret_reason if not NULL) or -EINVAL (NULL). */
int bc_latch_speed(bc_latch *l, const bc_input_meta *m, const bc_input_speed *s,
                   bc_reject_reason *ret_reason);
int bc_latch_position(bc_latch *l, const bc_input_meta *m, const bc_input_position *p,
                      bc_reject_reason *ret_reason);
/* Speed and position measured together (DDS SpeedPosition): one sample. */
int bc_latch_speed_position(bc_latch *l, const bc_input_meta *m, const bc_input_speed *s,
                            const bc_input_position *p, bc_reject_reason *ret_reason);
int bc_latch_brake(bc_latch *l, const bc_input_meta *m, const bc_input_brake *b,
                   bc_reject_reason *ret_reason);
/* A frame the decoder could not judge (its CRC or length failed): counted
 * under kind by reason; the sequence window does not see it. */
void bc_latch_reject(bc_latch *l, bc_input_kind kind, bc_reject_reason r);
/* A frame or sample of a kind handed in and taken whole (CAN frames). */
void bc_latch_accept(bc_latch *l, bc_input_kind kind, int64_t now_ns);

/* A movement authority, in two steps. bc_latch_movement_authority checks
 * it (counts, NaN, enumerations, locations, increasing profiles and
 * targets, level, SvL not before EoA, release), then its ma_id must exceed
 * the last accepted one (wrapping), then its end of authority must lie
 * beyond the max safe front of the latched odometry (an end under or
 * behind the train is rejected: implausible); a rejection is counted and
 * 1 returned. On 0 *ret_track is the current track with the MA's
 * profiles, target, release and level, and the caller answers the
 * co-operative shortening rule (SUBSET-026 3.8.6): an MA that shortens
 * the end of authority (bc_latch_ma_shortens) may be applied only if the
 * train can still stop before it without the emergency brake
 * (bc_onboard_can_stop_before); bc_latch_movement_authority_done counts
 * the MA accepted (and takes its ma_id) when can_stop, else rejected
 * implausible: the current MA is kept. */
int bc_latch_movement_authority(bc_latch *l, const bc_input_meta *m, const bc_input_ma *ma,
                                const bc_track *current, bc_track *ret_track,
                                bc_reject_reason *ret_reason);
bool bc_latch_ma_shortens(const bc_track *current, const bc_track *next);
int bc_latch_movement_authority_done(bc_latch *l, const bc_input_meta *m, const bc_input_ma *ma,
                                     bool can_stop, bc_reject_reason *ret_reason);

/* Train data field plausibility (NaN, enumerations, ranges, an increasing
 * version). Returns 0 when the sample may be applied: the caller then
 * checks the model it asks for and reports the outcome with
 * bc_latch_train_data_applied, which counts it. On 1 it is counted. The
 * refusal text (field, value, expected) goes to why if not NULL. */
int bc_latch_train_data_check(bc_latch *l, const bc_input_meta *m, const bc_input_train_data *t,
                              bc_reject_reason *ret_reason, char *why, size_t whylen);
void bc_latch_train_data_applied(bc_latch *l, const bc_input_train_data *t, int64_t now_ns);

/* The onboard inputs of a cycle at now_ns from the latched values; counts
 * a stale event when the odometry first ages past max_age. */
void bc_latch_cycle_inputs(bc_latch *l, int64_t now_ns, bc_onboard_inputs *ret);

#endif
