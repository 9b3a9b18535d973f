/* The DDS entities of one train (docs/dds.md): a participant on a domain,
 * the eight brakecurve topics (idl/brakecurve.idl), the readers and writers
 * a role needs, with the QoS of each topic fixed here and documented in
 * docs/dds.md.
 *
 * The daemon reads the inputs (SpeedPosition, BrakePipe, TrainData,
 * MovementAuthority) and writes the outputs (SupervisionLimits,
 * BrakingCurves, Health, TrackProfile); feeds and tests write inputs; monitors (`bcurve
 * watch`) read outputs. A handle serves one train id: writes must carry it,
 * takes return only its samples (a monitor may open with no train id and
 * see every train's).
 *
 * No allocation after bc_dds_open on the caller's side: samples are
 * fixed-size structs in caller memory, takes copy out of the reader's loan
 * (primed at open), writes serialize from the caller's struct. A handle is
 * used by one thread at a time (the daemon's loop); it takes no lock of its
 * own.
 *
 * The process must set CYCLONEDDS_URI (the network configuration) before
 * the first bc_dds_open of a domain; this module does not choose a network.
 * DDS Security (docs/security.md) is per handle: a configuration with
 * documents (lib/ddsio/dds_security.h) makes an authenticated participant
 * whose permissions the governance and its grant decide.
 *
 * Resource limits (docs/dds.md, "Resource limits"): a reader of a handle
 * with a train id drops other trains' samples in a content filter on the
 * train id as they arrive, before they take any room in the reader, and
 * holds at most BC_DDS_READER_MAX_INSTANCES instances of `reader_depth`
 * samples; a reader of any train (a monitor) at most
 * BC_DDS_MONITOR_MAX_INSTANCES. A flood of other trains' samples, or of
 * new train ids, neither grows the reader's memory nor pushes the
 * handle's train out.
 *
 * Errors: negative errno codes. -EINVAL bad argument, -EBADF the handle has
 * no reader/writer for that topic, -ETIMEDOUT a wait or a reliable write
 * timed out, -ENOMEM Cyclone ran out of resources, -EACCES DDS Security
 * refused (a document the plugins reject, an action the permissions do not
 * grant), -EIO any other Cyclone failure. */
#ifndef BC_DDSIO_DDS_H
#define BC_DDSIO_DDS_H

#include <stdatomic.h>
#include <stdbool.h>
#include <stdint.h>

#include <dds/dds.h>

#include "brakecurve.h"

/* Storage of a train id with its NUL (brakecurve::TrainId is string<31>). */
#define BC_DDS_TRAIN_ID_SIZE ((int)sizeof(brakecurve_TrainId))

/* Highest domain id (Cyclone's port mapping: 7400 + 250 * domain fits
 * under 65535 up to domain 232; two spare). */
#define BC_DDS_DOMAIN_MAX 230

typedef enum {
    BC_DDS_SPEED_POSITION = 0,
    BC_DDS_BRAKE_PIPE,
    BC_DDS_TRAIN_DATA,
    BC_DDS_MOVEMENT_AUTHORITY,
    BC_DDS_SUPERVISION_LIMITS,
    BC_DDS_BRAKING_CURVES,
    BC_DDS_HEALTH,
    BC_DDS_TRACK_PROFILE,
    BC_DDS_TOPICS
} bc_dds_topic;

#define BC_DDS_BIT(t) (1u << (unsigned)(t))
#define BC_DDS_INPUTS                                                                              \
    (BC_DDS_BIT(BC_DDS_SPEED_POSITION) | BC_DDS_BIT(BC_DDS_BRAKE_PIPE) |                           \
     BC_DDS_BIT(BC_DDS_TRAIN_DATA) | BC_DDS_BIT(BC_DDS_MOVEMENT_AUTHORITY))
#define BC_DDS_OUTPUTS                                                                             \
    (BC_DDS_BIT(BC_DDS_SUPERVISION_LIMITS) | BC_DDS_BIT(BC_DDS_BRAKING_CURVES) |                   \
     BC_DDS_BIT(BC_DDS_HEALTH) | BC_DDS_BIT(BC_DDS_TRACK_PROFILE))
#define BC_DDS_ALL (BC_DDS_INPUTS | BC_DDS_OUTPUTS)

/* Defaults of bc_dds_config (docs/dds.md, QoS table). */
#define BC_DDS_SPEED_POSITION_DEADLINE_NS INT64_C(200000000) /* 200 ms */
#define BC_DDS_BRAKE_PIPE_DEADLINE_NS INT64_C(500000000)     /* 500 ms */
#define BC_DDS_INPUT_LEASE_NS INT64_C(1000000000)            /* 1 s */
#define BC_DDS_LIMITS_DEADLINE_NS INT64_C(500000000)         /* 500 ms */
#define BC_DDS_OUTPUT_LEASE_NS INT64_C(2000000000)           /* 2 s */

/* Instances a reader holds: with a train id (the filter lets only that
 * train's in; the slack covers nothing but robustness) and without one (a
 * monitor of every train: more trains than this are dropped). */
#define BC_DDS_READER_MAX_INSTANCES 4
#define BC_DDS_MONITOR_MAX_INSTANCES 64

struct bc_dds_security;

typedef struct bc_dds_config {
    const char *train_id;  /* 1..31 characters; NULL or "": any train (readers only) */
    int domain_id;         /* 0 .. BC_DDS_DOMAIN_MAX */
    unsigned readers;      /* BC_DDS_BIT set of topics to read */
    unsigned writers;      /* BC_DDS_BIT set of topics to write (needs a train id) */
    uint32_t reader_depth; /* KEEP_LAST depth of every reader, 1 .. 1024: 1 for the
                              daemon (latest wins); a monitor that prints every
                              sample asks for more */
    /* Deadline periods and liveliness leases [ns], > 0. A writer offers
     * them and a reader requests them, so that two processes with the same
     * configuration match; a feed may offer a shorter deadline. */
    int64_t speed_position_deadline_ns;
    int64_t brake_pipe_deadline_ns;
    int64_t input_lease_ns;     /* SpeedPosition and BrakePipe, AUTOMATIC */
    int64_t limits_deadline_ns; /* offered by the SupervisionLimits writer */
    int64_t output_lease_ns;    /* SupervisionLimits and Health writers, AUTOMATIC */
    /* DDS Security documents (lib/ddsio/dds_security.h), NULL: none. Checked
     * by bc_dds_open (bc_dds_security_check: call it first for a message). */
    const struct bc_dds_security *security;
} bc_dds_config;

/* The daemon's configuration: no train id (set one), domain 0, reads the
 * inputs, writes the outputs, depth 1, the BC_DDS_*_NS defaults. */
void bc_dds_config_default(bc_dds_config *ret);

/* The content filter of one reader: its train id and what it dropped. */
typedef struct bc_dds_filter {
    const char *train_id; /* the handle's */
    atomic_ulong dropped; /* samples of other trains (Cyclone's receive thread counts) */
} bc_dds_filter;

/* A handle must stay where bc_dds_open put it until bc_dds_close: the
 * readers' filters point into it. */
typedef struct bc_dds {
    dds_entity_t participant; /* 0 when closed */
    dds_entity_t topic[BC_DDS_TOPICS];
    dds_entity_t reader[BC_DDS_TOPICS]; /* 0: none */
    dds_entity_t writer[BC_DDS_TOPICS];
    dds_entity_t readcond[BC_DDS_TOPICS];
    dds_entity_t waitset;
    char train_id[BC_DDS_TRAIN_ID_SIZE]; /* "" = any train */
    bool gone[BC_DDS_TOPICS];            /* publisher_gone at the last status query */
    bool secured;                        /* opened with DDS Security */
    bc_dds_filter filter[BC_DDS_TOPICS];
} bc_dds;

/* Create the participant, the topics, the readers and writers of cfg.
 * Returns 0, -EINVAL (train id empty with writers, too long, a domain or a
 * depth out of range, a deadline or lease <= 0, an unknown topic bit),
 * -ENOMEM or -EIO (Cyclone: e.g. a CYCLONEDDS_URI it cannot use). On
 * failure nothing stays created and *ret is closed (bc_dds_close is a
 * no-op on it). */
int bc_dds_open(bc_dds *ret, const bc_dds_config *cfg);

/* Samples of other trains the filter of topic t's reader dropped since
 * open (0: no such reader or no filter). */
unsigned long bc_dds_foreign_dropped(const bc_dds *dds, bc_dds_topic t);

/* Delete every entity (the participant and its children): writers
 * unregister their instances, readers see the publisher gone. Safe on a
 * closed or zeroed handle. */
void bc_dds_close(bc_dds *dds);

/* "brakecurve/SpeedPosition" ... "brakecurve/Health"; "?" out of range. */
const char *bc_dds_topic_name(bc_dds_topic t);

/* The names of the Health enums (idl/brakecurve.idl), as the daemon's
 * record, `bcurve watch` and docs/dds.md spell them: InputKind
 * "speed_position", "brake_pipe", "train_data", "movement_authority",
 * "can"; RejectReason "stale", "out_of_range", "nan", "crc", "counter",
 * "can_error", "bus_off", "publisher_gone", "parse". "?" out of range. */
const char *bc_dds_input_kind_name(int k);
const char *bc_dds_reject_reason_name(int r);

/* Size of the sample struct of topic t (0 out of range). */
size_t bc_dds_sample_size(bc_dds_topic t);

/* Zero the sample of topic t at ret and set its train_id to the handle's
 * (every type starts with train_id). */
void bc_dds_sample_init(const bc_dds *dds, bc_dds_topic t, void *ret);

/* The structural check of a sample of topic t that array indexing relies
 * on: train_id NUL-terminated, every n_X count within its array. Writes
 * apply it; a reader of remote samples applies it before indexing (the
 * daemon counts a failure as out_of_range). Returns 0, -EINVAL (NULL, bad
 * topic, unterminated train_id), -ERANGE (a count beyond its array). Value
 * ranges (speeds, NaN) are the daemon's validation, not this. */
int bc_dds_sample_check(bc_dds_topic t, const void *sample);

/* ------------------------------------------------------------------ write */

/* Publish one sample. Its train_id must equal the handle's. Returns 0,
 * -EINVAL (NULL, another train id, a count field beyond its array),
 * -EBADF (no writer for the topic), -ETIMEDOUT (a reliable writer blocked
 * longer than 100 ms), -ENOMEM, -EIO. */
int bc_dds_write(bc_dds *dds, bc_dds_topic t, const void *sample);

int bc_dds_write_speed_position(bc_dds *dds, const brakecurve_SpeedPosition *s);
int bc_dds_write_brake_pipe(bc_dds *dds, const brakecurve_BrakePipe *s);
int bc_dds_write_train_data(bc_dds *dds, const brakecurve_TrainData *s);
int bc_dds_write_movement_authority(bc_dds *dds, const brakecurve_MovementAuthority *s);
int bc_dds_write_supervision_limits(bc_dds *dds, const brakecurve_SupervisionLimits *s);
int bc_dds_write_braking_curves(bc_dds *dds, const brakecurve_BrakingCurves *s);
int bc_dds_write_health(bc_dds *dds, const brakecurve_Health *s);
int bc_dds_write_track_profile(bc_dds *dds, const brakecurve_TrackProfile *s);

/* ------------------------------------------------------------------- take */

/* What came with a taken sample. */
typedef struct bc_dds_sample_info {
    int64_t source_time_ns; /* the writer's DDS source timestamp [ns since the UNIX epoch] */
    uint32_t superseded;    /* older samples of this train taken and dropped by the call */
    uint32_t other_trains;  /* samples of other trains taken and dropped by the call: a
                               second line behind the train-id filter, which drops them
                               on arrival (bc_dds_foreign_dropped), so 0 in practice */
    uint32_t invalid;       /* instance-state notifications (no data) taken by the call */
    bool instance_alive;    /* the train's instance still has a live writer */
} bc_dds_sample_info;

/* Take every sample the reader of topic t holds and copy the newest valid
 * one of the handle's train into *ret (memcpy from the loan: no allocation).
 * Returns 1 (copied; *ret_info filled if not NULL), 0 (nothing new: *ret
 * untouched), -EINVAL, -EBADF, -EIO. Bounded: at most 256 samples per call;
 * more stay for the next call. */
int bc_dds_take_latest(bc_dds *dds, bc_dds_topic t, void *ret, bc_dds_sample_info *ret_info);

/* Take the oldest valid sample of the handle's train (any train if the
 * handle has none), dropping other trains' samples on the way: for a
 * monitor that prints every sample in order. Same returns. */
int bc_dds_take_next(bc_dds *dds, bc_dds_topic t, void *ret, bc_dds_sample_info *ret_info);

/* bc_dds_take_latest per input (the daemon's latch). */
int bc_dds_take_speed_position(bc_dds *dds, brakecurve_SpeedPosition *ret,
                               bc_dds_sample_info *ret_info);
int bc_dds_take_brake_pipe(bc_dds *dds, brakecurve_BrakePipe *ret, bc_dds_sample_info *ret_info);
int bc_dds_take_train_data(bc_dds *dds, brakecurve_TrainData *ret, bc_dds_sample_info *ret_info);
int bc_dds_take_movement_authority(bc_dds *dds, brakecurve_MovementAuthority *ret,
                                   bc_dds_sample_info *ret_info);

/* --------------------------------------------------------- input status */

/* The reader-side statuses of topic t that make an input stale or gone. */
typedef struct bc_dds_input_status {
    uint32_t deadline_missed;       /* requested-deadline-missed events since the last query */
    uint32_t deadline_missed_total; /* since open */
    uint32_t samples_lost;          /* samples known lost (best-effort gaps) since the last query */
    int32_t matched_writers;        /* writers matched now */
    int32_t alive_writers;          /* of those, alive (liveliness changed: alive_count) */
    int32_t not_alive_writers;      /* matched but lost liveliness (lease expired) */
    bool publisher_gone;            /* a writer has matched since open and none is alive now */
    bool publisher_gone_new;        /* publisher_gone, and it was not at the last query */
} bc_dds_input_status;

/* Read (and reset the "since the last query" counts of) the statuses of the
 * reader of topic t. The daemon counts deadline_missed as stale events and
 * publisher_gone_new as publisher_gone events (Health). Returns 0, -EINVAL,
 * -EBADF, -EIO. */
int bc_dds_input_status_get(bc_dds *dds, bc_dds_topic t, bc_dds_input_status *ret);

/* ------------------------------------------------- waiting (tools, tests) */

/* Block until a reader of the handle holds a sample (any topic, any
 * train), at most timeout_ns (< 0: forever). Returns 1 (data), 0 (timeout),
 * -EBADF (no reader), -EIO. Not for the daemon's fixed-step loop. */
int bc_dds_wait(bc_dds *dds, int64_t timeout_ns);

/* Poll until the writer of topic t (if the handle has one) matches at least
 * min_matched readers and the reader (if any) at least min_matched
 * writers. Returns 0, -ETIMEDOUT, -EBADF (neither), -EINVAL, -EIO. */
int bc_dds_wait_matched(bc_dds *dds, bc_dds_topic t, int32_t min_matched, int64_t timeout_ns);

/* Wait until every matched reliable reader acknowledged what the writer of
 * topic t wrote. Returns 0, -ETIMEDOUT, -EBADF, -EIO. */
int bc_dds_flush(bc_dds *dds, bc_dds_topic t, int64_t timeout_ns);

#endif
