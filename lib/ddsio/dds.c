/* DDS entities and QoS of one train (docs/dds.md). */
#include "ddsio/dds.h"

#include <errno.h>
#include <stddef.h>
#include <string.h>

#include <dds/ddsrt/time.h>

#include "ddsio/dds_security.h"
#include "etcs/latch.h"
#include "etcs/model.h"
#include "etcs/onboard.h"
#include "etcs/supervise.h"

/* The IDL mirrors the library value for value (idl/brakecurve.idl): a
 * daemon converts by a cast, and this is where a drift fails the build. */
#define BC_SAME(a, b) _Static_assert((int)(a) == (int)(b), #a " == " #b)
BC_SAME(brakecurve_MONITORING_CSM, BC_SUP_CSM);
BC_SAME(brakecurve_MONITORING_TSM, BC_SUP_TSM);
BC_SAME(brakecurve_MONITORING_RSM, BC_SUP_RSM);
BC_SAME(brakecurve_STATUS_NORMAL, BC_SUP_NORMAL);
BC_SAME(brakecurve_STATUS_INDICATION, BC_SUP_INDICATION);
BC_SAME(brakecurve_STATUS_OVERSPEED, BC_SUP_OVERSPEED);
BC_SAME(brakecurve_STATUS_WARNING, BC_SUP_WARNING);
BC_SAME(brakecurve_STATUS_INTERVENTION, BC_SUP_INTERVENTION);
BC_SAME(brakecurve_SAFE_NONE, BC_SAFE_NONE);
BC_SAME(brakecurve_SAFE_SPEED_UNKNOWN, BC_SAFE_SPEED_UNKNOWN);
BC_SAME(brakecurve_SAFE_INPUT_INVALID, BC_SAFE_INPUT_INVALID);
BC_SAME(brakecurve_SAFE_CURVES_FAILED, BC_SAFE_CURVES_FAILED);
BC_SAME(brakecurve_SAFE_NO_AUTHORITY, BC_SAFE_NO_AUTHORITY);
BC_SAME(brakecurve_SAFE_ODOMETRY_IMPLAUSIBLE, BC_SAFE_ODOMETRY_IMPLAUSIBLE);
BC_SAME(brakecurve_SAFE_START_UP, BC_SAFE_START_UP);
BC_SAME(brakecurve_SAFE_START_UP + 1, BC_SAFE_REASONS);
BC_SAME(brakecurve_TARGET_EOA_SVL, BC_TARGET_EOA_SVL);
BC_SAME(brakecurve_TARGET_LOA, BC_TARGET_LOA);
BC_SAME(brakecurve_TARGET_MRSP, BC_TARGET_MRSP);
BC_SAME(brakecurve_RELEASE_NONE, BC_RELEASE_NONE);
BC_SAME(brakecurve_RELEASE_FIXED, BC_RELEASE_FIXED);
BC_SAME(brakecurve_RELEASE_NATIONAL, BC_RELEASE_NATIONAL);
BC_SAME(brakecurve_RELEASE_ONBOARD, BC_RELEASE_ONBOARD);
BC_SAME(brakecurve_BRAKE_POSITION_PASSENGER_P, BC_BRAKE_POSITION_PASSENGER_P);
BC_SAME(brakecurve_BRAKE_POSITION_FREIGHT_P, BC_BRAKE_POSITION_FREIGHT_P);
BC_SAME(brakecurve_BRAKE_POSITION_FREIGHT_G, BC_BRAKE_POSITION_FREIGHT_G);
BC_SAME(brakecurve_PROFILE_MAX, BC_ETCS_MAX_PROFILE);
BC_SAME(brakecurve_CURVES_MAX_TARGETS, BC_SUP_MAX_TARGETS);
BC_SAME(brakecurve_INPUT_CAN + 1, brakecurve_INPUT_KIND_COUNT);
BC_SAME(brakecurve_REJECT_ENUM + 1, brakecurve_REJECT_REASON_COUNT);
/* Health indexes by the input latch's kinds and reasons (etcs/latch.h). */
BC_SAME(brakecurve_INPUT_SPEED_POSITION, BC_INPUT_SPEED_POSITION);
BC_SAME(brakecurve_INPUT_BRAKE_PIPE, BC_INPUT_BRAKE_PIPE);
BC_SAME(brakecurve_INPUT_TRAIN_DATA, BC_INPUT_TRAIN_DATA);
BC_SAME(brakecurve_INPUT_MOVEMENT_AUTHORITY, BC_INPUT_MOVEMENT_AUTHORITY);
BC_SAME(brakecurve_INPUT_CAN, BC_INPUT_CAN);
BC_SAME(brakecurve_INPUT_KIND_COUNT, BC_INPUT_KINDS);
BC_SAME(brakecurve_REJECT_STALE, BC_REJECT_STALE);
BC_SAME(brakecurve_REJECT_OUT_OF_RANGE, BC_REJECT_OUT_OF_RANGE);
BC_SAME(brakecurve_REJECT_NAN, BC_REJECT_NAN);
BC_SAME(brakecurve_REJECT_CRC, BC_REJECT_CRC);
BC_SAME(brakecurve_REJECT_COUNTER, BC_REJECT_COUNTER);
BC_SAME(brakecurve_REJECT_CAN_ERROR, BC_REJECT_CAN_ERROR);
BC_SAME(brakecurve_REJECT_BUS_OFF, BC_REJECT_BUS_OFF);
BC_SAME(brakecurve_REJECT_PUBLISHER_GONE, BC_REJECT_PUBLISHER_GONE);
BC_SAME(brakecurve_REJECT_PARSE, BC_REJECT_PARSE);
BC_SAME(brakecurve_REJECT_DELAYED, BC_REJECT_DELAYED);
BC_SAME(brakecurve_REJECT_CLOCK, BC_REJECT_CLOCK);
BC_SAME(brakecurve_REJECT_IMPLAUSIBLE, BC_REJECT_IMPLAUSIBLE);
BC_SAME(brakecurve_REJECT_ENUM, BC_REJECT_ENUM);
BC_SAME(brakecurve_REJECT_REASON_COUNT, BC_REJECT_REASONS);
BC_SAME(brakecurve_MA_MAX_TARGETS, BC_INPUT_MA_MAX_TARGETS);
/* 31 characters and the NUL: BC_TRAIN_ID_MAX of the daemon configuration. */
BC_SAME(sizeof(brakecurve_TrainId), 32);
_Static_assert(BC_ONBOARD_MAX_MRSP_TARGETS + 1 <= brakecurve_CURVES_MAX_TARGETS,
               "every onboard target has room in BrakingCurves");
/* A bc_curve_point copies into a CurvePoint field by field in the same
 * order: check the layout so that a memcpy is also right. */
_Static_assert(sizeof(brakecurve_CurvePoint) == sizeof(bc_curve_point), "CurvePoint layout");
_Static_assert(offsetof(brakecurve_CurvePoint, i_m) == offsetof(bc_curve_point, i_m),
               "CurvePoint layout");

/* Takes work in batches out of the reader's loan, primed at open. */
#define TAKE_BATCH 8
#define TAKE_MAX_SAMPLES 256

/* Reliable writes never block the cycle for long (keep-last writers only
 * block when the writer history cache is over its high-water mark). */
#define WRITE_MAX_BLOCKING_NS DDS_MSECS(10)

typedef struct topic_def {
    const char *name;
    const dds_topic_descriptor_t *desc;
    size_t size;
} topic_def;

static const topic_def topics[BC_DDS_TOPICS] = {
    [BC_DDS_SPEED_POSITION] = {"brakecurve/SpeedPosition", &brakecurve_SpeedPosition_desc,
                               sizeof(brakecurve_SpeedPosition)},
    [BC_DDS_BRAKE_PIPE] = {"brakecurve/BrakePipe", &brakecurve_BrakePipe_desc,
                           sizeof(brakecurve_BrakePipe)},
    [BC_DDS_TRAIN_DATA] = {"brakecurve/TrainData", &brakecurve_TrainData_desc,
                           sizeof(brakecurve_TrainData)},
    [BC_DDS_MOVEMENT_AUTHORITY] = {"brakecurve/MovementAuthority",
                                   &brakecurve_MovementAuthority_desc,
                                   sizeof(brakecurve_MovementAuthority)},
    [BC_DDS_SUPERVISION_LIMITS] = {"brakecurve/SupervisionLimits",
                                   &brakecurve_SupervisionLimits_desc,
                                   sizeof(brakecurve_SupervisionLimits)},
    [BC_DDS_BRAKING_CURVES] = {"brakecurve/BrakingCurves", &brakecurve_BrakingCurves_desc,
                               sizeof(brakecurve_BrakingCurves)},
    [BC_DDS_HEALTH] = {"brakecurve/Health", &brakecurve_Health_desc, sizeof(brakecurve_Health)},
    [BC_DDS_TRACK_PROFILE] = {"brakecurve/TrackProfile", &brakecurve_TrackProfile_desc,
                              sizeof(brakecurve_TrackProfile)},
};

/* train_id is the first member of every topic type: a sample's train id is
 * at its start whatever the topic. */
_Static_assert(offsetof(brakecurve_SpeedPosition, train_id) == 0, "train_id first");
_Static_assert(offsetof(brakecurve_BrakePipe, train_id) == 0, "train_id first");
_Static_assert(offsetof(brakecurve_TrainData, train_id) == 0, "train_id first");
_Static_assert(offsetof(brakecurve_MovementAuthority, train_id) == 0, "train_id first");
_Static_assert(offsetof(brakecurve_SupervisionLimits, train_id) == 0, "train_id first");
_Static_assert(offsetof(brakecurve_BrakingCurves, train_id) == 0, "train_id first");
_Static_assert(offsetof(brakecurve_Health, train_id) == 0, "train_id first");
_Static_assert(offsetof(brakecurve_TrackProfile, train_id) == 0, "train_id first");
/* TrackProfile's profile elements copy from the library's. */
_Static_assert(sizeof(brakecurve_GradientElem) == sizeof(bc_gradient_elem), "GradientElem layout");
_Static_assert(sizeof(brakecurve_MrspElem) == sizeof(bc_mrsp_elem), "MrspElem layout");

static int errno_of(dds_return_t rc)
{
    switch (rc) {
    case DDS_RETCODE_BAD_PARAMETER:
    case DDS_RETCODE_INCONSISTENT_POLICY:
        return -EINVAL;
    case DDS_RETCODE_OUT_OF_RESOURCES:
        return -ENOMEM;
    case DDS_RETCODE_TIMEOUT:
        return -ETIMEDOUT;
    case DDS_RETCODE_ALREADY_DELETED:
        return -EBADF;
    case DDS_RETCODE_NOT_ALLOWED_BY_SECURITY:
        return -EACCES;
    default:
        return -EIO;
    }
}

static bool topic_ok(bc_dds_topic t)
{
    return (int)t >= 0 && t < BC_DDS_TOPICS;
}

void bc_dds_config_default(bc_dds_config *ret)
{
    *ret = (bc_dds_config){
        .train_id = NULL,
        .domain_id = 0,
        .readers = BC_DDS_INPUTS,
        .writers = BC_DDS_OUTPUTS,
        .reader_depth = 1,
        .speed_position_deadline_ns = BC_DDS_SPEED_POSITION_DEADLINE_NS,
        .brake_pipe_deadline_ns = BC_DDS_BRAKE_PIPE_DEADLINE_NS,
        .input_lease_ns = BC_DDS_INPUT_LEASE_NS,
        .limits_deadline_ns = BC_DDS_LIMITS_DEADLINE_NS,
        .output_lease_ns = BC_DDS_OUTPUT_LEASE_NS,
    };
}

const char *bc_dds_topic_name(bc_dds_topic t)
{
    return topic_ok(t) ? topics[t].name : "?";
}

/* The names are the input latch's (etcs/latch.h), whose enums are the
 * IDL's value for value (the asserts above). */
const char *bc_dds_input_kind_name(int k)
{
    return bc_input_kind_name((bc_input_kind)k);
}

const char *bc_dds_reject_reason_name(int r)
{
    return bc_reject_reason_name((bc_reject_reason)r);
}

size_t bc_dds_sample_size(bc_dds_topic t)
{
    return topic_ok(t) ? topics[t].size : 0;
}

void bc_dds_sample_init(const bc_dds *dds, bc_dds_topic t, void *ret)
{
    if (!topic_ok(t))
        return;
    memset(ret, 0, topics[t].size);
    memcpy(ret, dds->train_id, sizeof dds->train_id);
}

int bc_dds_sample_check(bc_dds_topic t, const void *sample)
{
    if (!topic_ok(t) || sample == NULL)
        return -EINVAL;
    if (memchr(sample, '\0', sizeof(brakecurve_TrainId)) == NULL)
        return -EINVAL;
    if (t == BC_DDS_MOVEMENT_AUTHORITY) {
        const brakecurve_MovementAuthority *ma = sample;
        if (ma->n_targets > brakecurve_MA_MAX_TARGETS || ma->n_gradients > brakecurve_PROFILE_MAX ||
            ma->n_mrsp > brakecurve_PROFILE_MAX)
            return -ERANGE;
    } else if (t == BC_DDS_TRACK_PROFILE) {
        const brakecurve_TrackProfile *tp = sample;
        if (tp->n_gradients > brakecurve_PROFILE_MAX || tp->n_mrsp > brakecurve_PROFILE_MAX)
            return -ERANGE;
    } else if (t == BC_DDS_BRAKING_CURVES) {
        const brakecurve_BrakingCurves *bc = sample;
        if (bc->n_targets > brakecurve_CURVES_MAX_TARGETS)
            return -ERANGE;
        for (uint32_t i = 0; i < bc->n_targets; i++) {
            if (bc->targets[i].n_points > brakecurve_CURVE_MAX_POINTS)
                return -ERANGE;
        }
    }
    return 0;
}

/* The QoS of topic t for a reader or a writer: the table of docs/dds.md.
 * Returns NULL if Cyclone cannot allocate one. */
static dds_qos_t *topic_qos(const bc_dds_config *cfg, bc_dds_topic t, bool writer)
{
    dds_qos_t *q = dds_create_qos();
    if (q == NULL)
        return NULL;
    int32_t depth = writer ? 1 : (int32_t)cfg->reader_depth;
    dds_qset_history(q, DDS_HISTORY_KEEP_LAST, depth);
    if (!writer) {
        /* bounded whatever arrives (dds.h, "Resource limits") */
        int32_t inst = cfg->train_id && cfg->train_id[0] ? BC_DDS_READER_MAX_INSTANCES
                                                         : BC_DDS_MONITOR_MAX_INSTANCES;
        dds_qset_resource_limits(q, inst * depth, inst, depth);
    }
    switch (t) {
    case BC_DDS_SPEED_POSITION:
    case BC_DDS_BRAKE_PIPE:
        /* Periodic measurements: the newest sample is the only one worth
         * having, a repaired old one is stale by the time it arrives. */
        dds_qset_reliability(q, DDS_RELIABILITY_BEST_EFFORT, 0);
        dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
        dds_qset_deadline(q, t == BC_DDS_SPEED_POSITION ? cfg->speed_position_deadline_ns
                                                        : cfg->brake_pipe_deadline_ns);
        dds_qset_liveliness(q, DDS_LIVELINESS_AUTOMATIC, cfg->input_lease_ns);
        break;
    case BC_DDS_TRAIN_DATA:
    case BC_DDS_MOVEMENT_AUTHORITY:
    case BC_DDS_BRAKING_CURVES:
    case BC_DDS_TRACK_PROFILE:
        /* State: sporadic, each one replaces the last; a late joiner (a
         * restarted daemon, a DMI) needs the current one at once. */
        dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, WRITE_MAX_BLOCKING_NS);
        dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
        break;
    case BC_DDS_SUPERVISION_LIMITS:
        dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, WRITE_MAX_BLOCKING_NS);
        dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
        /* Offered by the daemon so that a consumer may request it; the
         * reader requests none (infinite), which any offer satisfies. */
        if (writer) {
            dds_qset_deadline(q, cfg->limits_deadline_ns);
            dds_qset_liveliness(q, DDS_LIVELINESS_AUTOMATIC, cfg->output_lease_ns);
        }
        break;
    case BC_DDS_HEALTH:
        dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, WRITE_MAX_BLOCKING_NS);
        dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
        if (writer)
            dds_qset_liveliness(q, DDS_LIVELINESS_AUTOMATIC, cfg->output_lease_ns);
        break;
    default:
        break;
    }
    return q;
}

static int check_config(const bc_dds_config *cfg)
{
    if (cfg == NULL || cfg->domain_id < 0 || cfg->domain_id > BC_DDS_DOMAIN_MAX)
        return -EINVAL;
    if ((cfg->readers | cfg->writers) & ~(unsigned)BC_DDS_ALL)
        return -EINVAL;
    size_t n = cfg->train_id ? strlen(cfg->train_id) : 0;
    if (n >= (size_t)BC_DDS_TRAIN_ID_SIZE || (n == 0 && cfg->writers != 0))
        return -EINVAL;
    if (cfg->readers != 0 && (cfg->reader_depth < 1 || cfg->reader_depth > 1024))
        return -EINVAL;
    if (cfg->speed_position_deadline_ns <= 0 || cfg->brake_pipe_deadline_ns <= 0 ||
        cfg->input_lease_ns <= 0 || cfg->limits_deadline_ns <= 0 || cfg->output_lease_ns <= 0)
        return -EINVAL;
    return 0;
}

/* The content filter of a reader with a train id: Cyclone calls it for
 * every arriving sample (data or key only) before the sample takes room in
 * the reader; train_id is every type's first member. */
static bool train_filter(const void *sample, void *arg)
{
    bc_dds_filter *f = arg;
    if (strncmp(sample, f->train_id, BC_DDS_TRAIN_ID_SIZE) == 0)
        return true;
    atomic_fetch_add_explicit(&f->dropped, 1, memory_order_relaxed);
    return false;
}

unsigned long bc_dds_foreign_dropped(const bc_dds *dds, bc_dds_topic t)
{
    if (dds == NULL || !topic_ok(t))
        return 0;
    return atomic_load_explicit(&dds->filter[t].dropped, memory_order_relaxed);
}

static int create_reader(bc_dds *dds, const bc_dds_config *cfg, bc_dds_topic t)
{
    if (dds->train_id[0] != '\0') {
        /* set before the reader exists (Cyclone: filters are not thread-safe
         * against a running reader) */
        dds->filter[t].train_id = dds->train_id;
        dds_return_t fr =
            dds_set_topic_filter_and_arg(dds->topic[t], train_filter, &dds->filter[t]);
        if (fr < 0)
            return errno_of(fr);
    }
    dds_qos_t *q = topic_qos(cfg, t, false);
    if (q == NULL)
        return -ENOMEM;
    dds_entity_t rd = dds_create_reader(dds->participant, dds->topic[t], q, NULL);
    dds_delete_qos(q);
    if (rd < 0)
        return errno_of(rd);
    dds->reader[t] = rd;
    dds_entity_t rc = dds_create_readcondition(rd, DDS_ANY_STATE);
    if (rc < 0)
        return errno_of(rc);
    dds->readcond[t] = rc;
    dds_return_t r = dds_waitset_attach(dds->waitset, rc, (dds_attach_t)t);
    if (r < 0)
        return errno_of(r);
    /* Prime the reader's loan: a read that finds nothing keeps the buffer
     * it allocated, so that no later take allocates one. */
    void *buf[TAKE_BATCH] = {NULL};
    dds_sample_info_t si[TAKE_BATCH];
    r = dds_read(rd, buf, si, TAKE_BATCH, TAKE_BATCH);
    if (r > 0)
        r = dds_return_loan(rd, buf, r);
    return r < 0 ? errno_of(r) : 0;
}

int bc_dds_open(bc_dds *ret, const bc_dds_config *cfg)
{
    memset(ret, 0, sizeof *ret);
    int rc = check_config(cfg);
    if (rc < 0)
        return rc;
    if (cfg->train_id)
        memcpy(ret->train_id, cfg->train_id, strlen(cfg->train_id) + 1);

    dds_qos_t *pq = NULL;
    if (cfg->security) {
        rc = bc_dds_security_check(cfg->security, NULL, 0);
        if (rc < 0)
            return rc;
        pq = dds_create_qos();
        if (pq == NULL)
            return -ENOMEM;
        rc = bc_dds_security_qos(cfg->security, pq);
        if (rc < 0) {
            dds_delete_qos(pq);
            return rc;
        }
    }
    dds_entity_t pp = dds_create_participant((dds_domainid_t)cfg->domain_id, pq, NULL);
    if (pq)
        dds_delete_qos(pq);
    if (pp < 0) {
        /* the plugins refused a document (Cyclone logs which and why):
         * Cyclone 0.10 says only "error" */
        return cfg->security && pp == DDS_RETCODE_ERROR ? -EACCES : errno_of(pp);
    }
    ret->participant = pp;
    ret->secured = cfg->security != NULL;
    if (cfg->readers != 0) {
        ret->waitset = dds_create_waitset(pp);
        if (ret->waitset < 0) {
            rc = errno_of(ret->waitset);
            goto fail;
        }
    }
    for (int i = 0; i < BC_DDS_TOPICS; i++) {
        bc_dds_topic t = (bc_dds_topic)i;
        if (((cfg->readers | cfg->writers) & BC_DDS_BIT(t)) == 0)
            continue;
        ret->topic[t] = dds_create_topic(pp, topics[t].desc, topics[t].name, NULL, NULL);
        if (ret->topic[t] < 0) {
            rc = errno_of(ret->topic[t]);
            goto fail;
        }
        if (cfg->readers & BC_DDS_BIT(t)) {
            rc = create_reader(ret, cfg, t);
            if (rc < 0)
                goto fail;
        }
        if (cfg->writers & BC_DDS_BIT(t)) {
            dds_qos_t *q = topic_qos(cfg, t, true);
            if (q == NULL) {
                rc = -ENOMEM;
                goto fail;
            }
            ret->writer[t] = dds_create_writer(pp, ret->topic[t], q, NULL);
            dds_delete_qos(q);
            if (ret->writer[t] < 0) {
                rc = errno_of(ret->writer[t]);
                goto fail;
            }
        }
    }
    return 0;

fail:
    dds_delete(pp);
    memset(ret, 0, sizeof *ret);
    return rc;
}

void bc_dds_close(bc_dds *dds)
{
    if (dds->participant > 0)
        dds_delete(dds->participant);
    memset(dds, 0, sizeof *dds);
}

/* ------------------------------------------------------------------ write */

int bc_dds_write(bc_dds *dds, bc_dds_topic t, const void *sample)
{
    if (dds == NULL || !topic_ok(t) || bc_dds_sample_check(t, sample) < 0)
        return -EINVAL;
    if (dds->writer[t] <= 0)
        return -EBADF;
    if (strncmp(sample, dds->train_id, sizeof dds->train_id) != 0)
        return -EINVAL;
    dds_return_t r = dds_write(dds->writer[t], sample);
    return r < 0 ? errno_of(r) : 0;
}

int bc_dds_write_speed_position(bc_dds *dds, const brakecurve_SpeedPosition *s)
{
    return bc_dds_write(dds, BC_DDS_SPEED_POSITION, s);
}

int bc_dds_write_brake_pipe(bc_dds *dds, const brakecurve_BrakePipe *s)
{
    return bc_dds_write(dds, BC_DDS_BRAKE_PIPE, s);
}

int bc_dds_write_train_data(bc_dds *dds, const brakecurve_TrainData *s)
{
    return bc_dds_write(dds, BC_DDS_TRAIN_DATA, s);
}

int bc_dds_write_movement_authority(bc_dds *dds, const brakecurve_MovementAuthority *s)
{
    return bc_dds_write(dds, BC_DDS_MOVEMENT_AUTHORITY, s);
}

int bc_dds_write_supervision_limits(bc_dds *dds, const brakecurve_SupervisionLimits *s)
{
    return bc_dds_write(dds, BC_DDS_SUPERVISION_LIMITS, s);
}

int bc_dds_write_braking_curves(bc_dds *dds, const brakecurve_BrakingCurves *s)
{
    return bc_dds_write(dds, BC_DDS_BRAKING_CURVES, s);
}

int bc_dds_write_health(bc_dds *dds, const brakecurve_Health *s)
{
    return bc_dds_write(dds, BC_DDS_HEALTH, s);
}

int bc_dds_write_track_profile(bc_dds *dds, const brakecurve_TrackProfile *s)
{
    return bc_dds_write(dds, BC_DDS_TRACK_PROFILE, s);
}

/* ------------------------------------------------------------------- take */

static bool for_us(const bc_dds *dds, const void *sample)
{
    return dds->train_id[0] == '\0' || strncmp(sample, dds->train_id, sizeof dds->train_id) == 0;
}

/* Take out of the reader's loan, at most `max` samples per dds_take, and
 * copy the last valid one of our train (latest) or stop at the first one
 * (!latest). The loan is primed at open and returned before leaving. */
static int take_impl(bc_dds *dds, bc_dds_topic t, void *ret, bc_dds_sample_info *ret_info,
                     bool latest)
{
    if (dds == NULL || !topic_ok(t) || ret == NULL)
        return -EINVAL;
    dds_entity_t rd = dds->reader[t];
    if (rd <= 0)
        return -EBADF;
    const uint32_t max = latest ? TAKE_BATCH : 1;
    bc_dds_sample_info acc = {0};
    bool found = false;
    for (uint32_t taken = 0; taken < TAKE_MAX_SAMPLES && !(found && !latest);) {
        void *buf[TAKE_BATCH] = {NULL};
        dds_sample_info_t si[TAKE_BATCH];
        dds_return_t n = dds_take(rd, buf, si, max, max);
        if (n < 0)
            return errno_of(n);
        if (n == 0)
            break;
        for (int32_t i = 0; i < n; i++) {
            if (!for_us(dds, buf[i])) {
                acc.other_trains++;
                continue;
            }
            if (!si[i].valid_data) {
                acc.invalid++;
                continue;
            }
            if (found)
                acc.superseded++;
            memcpy(ret, buf[i], topics[t].size);
            acc.source_time_ns = si[i].source_timestamp;
            acc.instance_alive = si[i].instance_state == DDS_IST_ALIVE;
            found = true;
        }
        dds_return_t r = dds_return_loan(rd, buf, n);
        if (r < 0)
            return errno_of(r);
        taken += (uint32_t)n;
        if ((uint32_t)n < max)
            break;
    }
    if (!found)
        return 0;
    if (ret_info)
        *ret_info = acc;
    return 1;
}

int bc_dds_take_latest(bc_dds *dds, bc_dds_topic t, void *ret, bc_dds_sample_info *ret_info)
{
    return take_impl(dds, t, ret, ret_info, true);
}

int bc_dds_take_next(bc_dds *dds, bc_dds_topic t, void *ret, bc_dds_sample_info *ret_info)
{
    return take_impl(dds, t, ret, ret_info, false);
}

int bc_dds_take_speed_position(bc_dds *dds, brakecurve_SpeedPosition *ret,
                               bc_dds_sample_info *ret_info)
{
    return take_impl(dds, BC_DDS_SPEED_POSITION, ret, ret_info, true);
}

int bc_dds_take_brake_pipe(bc_dds *dds, brakecurve_BrakePipe *ret, bc_dds_sample_info *ret_info)
{
    return take_impl(dds, BC_DDS_BRAKE_PIPE, ret, ret_info, true);
}

int bc_dds_take_train_data(bc_dds *dds, brakecurve_TrainData *ret, bc_dds_sample_info *ret_info)
{
    return take_impl(dds, BC_DDS_TRAIN_DATA, ret, ret_info, true);
}

int bc_dds_take_movement_authority(bc_dds *dds, brakecurve_MovementAuthority *ret,
                                   bc_dds_sample_info *ret_info)
{
    return take_impl(dds, BC_DDS_MOVEMENT_AUTHORITY, ret, ret_info, true);
}

/* --------------------------------------------------------- input status */

int bc_dds_input_status_get(bc_dds *dds, bc_dds_topic t, bc_dds_input_status *ret)
{
    if (dds == NULL || !topic_ok(t) || ret == NULL)
        return -EINVAL;
    dds_entity_t rd = dds->reader[t];
    if (rd <= 0)
        return -EBADF;
    dds_requested_deadline_missed_status_t dm;
    dds_liveliness_changed_status_t lc;
    dds_subscription_matched_status_t sm;
    dds_sample_lost_status_t sl;
    dds_return_t r = dds_get_requested_deadline_missed_status(rd, &dm);
    if (r >= 0)
        r = dds_get_liveliness_changed_status(rd, &lc);
    if (r >= 0)
        r = dds_get_subscription_matched_status(rd, &sm);
    if (r >= 0)
        r = dds_get_sample_lost_status(rd, &sl);
    if (r < 0)
        return errno_of(r);
    bool gone = sm.total_count > 0 && lc.alive_count == 0;
    *ret = (bc_dds_input_status){
        .deadline_missed = dm.total_count_change > 0 ? (uint32_t)dm.total_count_change : 0,
        .deadline_missed_total = dm.total_count,
        .samples_lost = sl.total_count_change > 0 ? (uint32_t)sl.total_count_change : 0,
        .matched_writers = sm.current_count > INT32_MAX ? INT32_MAX : (int32_t)sm.current_count,
        .alive_writers = (int32_t)lc.alive_count,
        .not_alive_writers = (int32_t)lc.not_alive_count,
        .publisher_gone = gone,
        .publisher_gone_new = gone && !dds->gone[t],
    };
    dds->gone[t] = gone;
    return 0;
}

/* ------------------------------------------------- waiting (tools, tests) */

int bc_dds_wait(bc_dds *dds, int64_t timeout_ns)
{
    if (dds == NULL || dds->waitset <= 0)
        return -EBADF;
    dds_return_t n =
        dds_waitset_wait(dds->waitset, NULL, 0, timeout_ns < 0 ? DDS_INFINITY : timeout_ns);
    if (n < 0)
        return errno_of(n);
    return n > 0 ? 1 : 0;
}

int bc_dds_wait_matched(bc_dds *dds, bc_dds_topic t, int32_t min_matched, int64_t timeout_ns)
{
    if (dds == NULL || !topic_ok(t) || min_matched < 0)
        return -EINVAL;
    dds_entity_t wr = dds->writer[t], rd = dds->reader[t];
    if (wr <= 0 && rd <= 0)
        return -EBADF;
    const ddsrt_mtime_t end = ddsrt_mtime_add_duration(ddsrt_time_monotonic(),
                                                       timeout_ns < 0 ? DDS_INFINITY : timeout_ns);
    for (;;) {
        bool ok = true;
        if (wr > 0) {
            dds_publication_matched_status_t pm;
            dds_return_t r = dds_get_publication_matched_status(wr, &pm);
            if (r < 0)
                return errno_of(r);
            ok = ok && pm.current_count >= (uint32_t)min_matched;
        }
        if (rd > 0) {
            dds_subscription_matched_status_t sm;
            dds_return_t r = dds_get_subscription_matched_status(rd, &sm);
            if (r < 0)
                return errno_of(r);
            ok = ok && sm.current_count >= (uint32_t)min_matched;
        }
        if (ok)
            return 0;
        if (ddsrt_time_monotonic().v >= end.v)
            return -ETIMEDOUT;
        dds_sleepfor(DDS_MSECS(5));
    }
}

int bc_dds_flush(bc_dds *dds, bc_dds_topic t, int64_t timeout_ns)
{
    if (dds == NULL || !topic_ok(t))
        return -EINVAL;
    if (dds->writer[t] <= 0)
        return -EBADF;
    dds_return_t r = dds_wait_for_acks(dds->writer[t], timeout_ns < 0 ? DDS_INFINITY : timeout_ns);
    return r < 0 ? errno_of(r) : 0;
}
