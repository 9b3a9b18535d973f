/* The DDS wiring (lib/ddsio/dds.c, docs/dds.md) over Cyclone DDS on the
 * loopback interface: every input and output type comes back as published,
 * the newest sample of the own train wins, a late joiner gets the last
 * SupervisionLimits, a deleted writer participant shows as publisher gone, a
 * silent feed misses its deadline, taking allocates nothing, other trains'
 * samples are filtered out on arrival, and DDS Security documents are
 * checked by kind before a participant is made with them.
 *
 * Each test runs on its own DDS domain (BC_TEST_DDS_DOMAIN + k, distinct
 * from every other ctest entry's) with the loopback-only CYCLONEDDS_URI set
 * in main; its discovery tag is unique to the process, so that neither
 * parallel ctest entries nor concurrent runs in other build trees see each
 * other. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include "bc_assert.h"

#include <errno.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "ddsio/dds.h"
#include "ddsio/dds_security.h"

#ifndef BC_TEST_DDS_DOMAIN
#define BC_TEST_DDS_DOMAIN 100
#endif

/* Loopback only: no multicast, the one peer is this host. The discovery
 * tag (this process's pid) keeps out the participants of a concurrent run
 * of this test from another build tree on the same domain ids. */
#define LOOPBACK_URI                                                                               \
    "<CycloneDDS><Domain><General><Interfaces><NetworkInterface name=\"lo\"/></Interfaces>"        \
    "<AllowMulticast>false</AllowMulticast></General><Discovery><Tag>bc-test_dds-%ld</Tag>"        \
    "<Peers><Peer address=\"127.0.0.1\"/></Peers><ParticipantIndex>auto</ParticipantIndex>"        \
    "<MaxAutoParticipantIndex>20</MaxAutoParticipantIndex></Discovery></Domain></CycloneDDS>"

#define WAIT_NS DDS_SECS(10)

/* ------------------------------------------------- allocation counting */

/* Allocations on the counting thread only. Calls from this executable's
 * own code (dds.c, the generated types) go through --wrap
 * (tests/CMakeLists.txt); under AddressSanitizer its allocator hooks also
 * see the calls inside libddsc, so the whole take path is counted. */
static _Thread_local bool counting;
static atomic_long allocations;

void *__real_malloc(size_t n);
void *__real_calloc(size_t n, size_t m);
void *__real_realloc(void *p, size_t n);
void *__wrap_malloc(size_t n);
void *__wrap_calloc(size_t n, size_t m);
void *__wrap_realloc(void *p, size_t n);
void *__wrap_malloc(size_t n)
{
    if (counting)
        allocations++;
    return __real_malloc(n);
}
void *__wrap_calloc(size_t n, size_t m)
{
    if (counting)
        allocations++;
    return __real_calloc(n, m);
}
void *__wrap_realloc(void *p, size_t n)
{
    if (counting)
        allocations++;
    return __real_realloc(p, n);
}

#if defined(__SANITIZE_ADDRESS__)
#define BC_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define BC_ASAN 1
#endif
#endif

#ifdef BC_ASAN
int __sanitizer_install_malloc_and_free_hooks(void (*malloc_hook)(const volatile void *, size_t),
                                              void (*free_hook)(const volatile void *));
static void on_malloc(const volatile void *p, size_t n)
{
    (void)p;
    (void)n;
    if (counting)
        allocations++;
}
static void on_free(const volatile void *p)
{
    (void)p;
}
#endif

/* ------------------------------------------------------------- helpers */

static void open_handle(bc_dds *d, int domain_k, const char *train, unsigned readers,
                        unsigned writers, uint32_t depth)
{
    bc_dds_config cfg;
    bc_dds_config_default(&cfg);
    cfg.train_id = train;
    cfg.domain_id = BC_TEST_DDS_DOMAIN + domain_k;
    cfg.readers = readers;
    cfg.writers = writers;
    cfg.reader_depth = depth;
    int rc = bc_dds_open(d, &cfg);
    if (rc != 0)
        fail_msg("bc_dds_open(domain %d): %s", cfg.domain_id, strerror(-rc));
}

/* Wait until the reader of t holds the own train's newest sample, take it. */
static void take_within(bc_dds *d, bc_dds_topic t, void *ret, bc_dds_sample_info *info)
{
    for (int i = 0; i < 100; i++) {
        int rc = bc_dds_take_latest(d, t, ret, info);
        assert_true(rc >= 0);
        if (rc == 1)
            return;
        assert_true(bc_dds_wait(d, DDS_MSECS(100)) >= 0);
    }
    fail_msg("no %s sample within 10 s", bc_dds_topic_name(t));
}

static void fill_speed_position(brakecurve_SpeedPosition *s, uint32_t counter)
{
    s->source_time_ns = INT64_C(1700000000000000000) + counter;
    s->counter = counter;
    s->d_est_front_m = 1234.5 + counter;
    s->d_min_safe_front_m = 1230.25;
    s->d_max_safe_front_m = 1240.75;
    s->v_mps = 27.5;
    s->a_mps2 = -0.4;
    s->quality = brakecurve_QUALITY_DEGRADED;
    s->flags = brakecurve_SP_FLAG_SLIP | brakecurve_SP_FLAG_SIMULATED;
}

static void fill_movement_authority(brakecurve_MovementAuthority *ma)
{
    ma->source_time_ns = 42;
    ma->ma_id = 7;
    ma->level = 2;
    ma->eoa_m = 8000.0;
    ma->svl_m = 8050.0;
    ma->release_kind = brakecurve_RELEASE_FIXED;
    ma->v_release_mps = 40.0 / 3.6;
    ma->n_targets = brakecurve_MA_MAX_TARGETS;
    for (int i = 0; i < brakecurve_MA_MAX_TARGETS; i++)
        ma->targets[i] = (brakecurve_MaTarget){brakecurve_TARGET_MRSP, 100.0 * i, 10.0 + i};
    ma->n_gradients = brakecurve_PROFILE_MAX;
    ma->n_mrsp = brakecurve_PROFILE_MAX;
    for (int i = 0; i < brakecurve_PROFILE_MAX; i++) {
        ma->gradients[i] = (brakecurve_GradientElem){50.0 * i, (double)(i % 9) - 4.0};
        ma->mrsp[i] = (brakecurve_MrspElem){75.0 * i, 20.0 + 0.5 * i};
    }
}

static void fill_braking_curves(brakecurve_BrakingCurves *c)
{
    c->curves_version = 3;
    c->cycle = 99;
    c->output_time_ns = 123456789;
    c->model_source = brakecurve_MODEL_PHYSICS;
    c->confidence_level_pct = 99.9999999;
    c->n_targets = brakecurve_CURVES_MAX_TARGETS;
    for (int t = 0; t < brakecurve_CURVES_MAX_TARGETS; t++) {
        brakecurve_TargetCurves *tc = &c->targets[t];
        tc->kind = t == 0 ? brakecurve_TARGET_EOA_SVL : brakecurve_TARGET_MRSP;
        tc->location_m = 1000.0 * (t + 1);
        tc->v_target_mps = 5.0 * t;
        tc->n_points = brakecurve_CURVE_MAX_POINTS;
        for (int k = 0; k < brakecurve_CURVE_MAX_POINTS; k++) {
            double v = 1.25 * k;
            tc->points[k] = (brakecurve_CurvePoint){v,       v * v,   v * v * 0.9, v * 1.5,
                                                    v * 1.4, v * 1.3, v * 1.2,     NAN};
        }
    }
}

/* --------------------------------------------------------------- tests */

static void bad_configurations_and_calls_are_refused(void **state)
{
    (void)state;
    bc_dds d;
    bc_dds_config cfg;
    bc_dds_config_default(&cfg);
    cfg.domain_id = BC_TEST_DDS_DOMAIN;
    assert_int_equal(bc_dds_open(&d, &cfg), -EINVAL);    /* writers need a train id */
    cfg.train_id = "0123456789012345678901234567890123"; /* 34 > 31 characters */
    assert_int_equal(bc_dds_open(&d, &cfg), -EINVAL);
    cfg.train_id = "t1";
    cfg.domain_id = BC_DDS_DOMAIN_MAX + 1;
    assert_int_equal(bc_dds_open(&d, &cfg), -EINVAL);
    cfg.domain_id = BC_TEST_DDS_DOMAIN;
    cfg.reader_depth = 0;
    assert_int_equal(bc_dds_open(&d, &cfg), -EINVAL);
    cfg.reader_depth = 1;
    cfg.readers |= 1u << 12;
    assert_int_equal(bc_dds_open(&d, &cfg), -EINVAL);
    cfg.readers = BC_DDS_INPUTS;
    cfg.input_lease_ns = 0;
    assert_int_equal(bc_dds_open(&d, &cfg), -EINVAL);
    bc_dds_close(&d); /* closed by the failed open: a no-op */

    open_handle(&d, 0, "t1", BC_DDS_BIT(BC_DDS_SPEED_POSITION),
                BC_DDS_BIT(BC_DDS_SUPERVISION_LIMITS), 1);
    brakecurve_SupervisionLimits lim;
    bc_dds_sample_init(&d, BC_DDS_SUPERVISION_LIMITS, &lim);
    assert_string_equal(lim.train_id, "t1");
    assert_int_equal(bc_dds_write_supervision_limits(&d, &lim), 0);
    strcpy(lim.train_id, "t2");
    assert_int_equal(bc_dds_write_supervision_limits(&d, &lim), -EINVAL);
    brakecurve_Health h;
    bc_dds_sample_init(&d, BC_DDS_HEALTH, &h);
    assert_int_equal(bc_dds_write_health(&d, &h), -EBADF);
    brakecurve_BrakePipe bp;
    assert_int_equal(bc_dds_take_brake_pipe(&d, &bp, NULL), -EBADF);
    brakecurve_SpeedPosition sp;
    assert_int_equal(bc_dds_take_speed_position(&d, &sp, NULL), 0);
    bc_dds_input_status st;
    assert_int_equal(bc_dds_input_status_get(&d, BC_DDS_BRAKE_PIPE, &st), -EBADF);
    bc_dds_close(&d);
    bc_dds_close(&d);

    brakecurve_MovementAuthority ma;
    memset(&ma, 0, sizeof ma);
    ma.n_mrsp = brakecurve_PROFILE_MAX + 1;
    assert_int_equal(bc_dds_sample_check(BC_DDS_MOVEMENT_AUTHORITY, &ma), -ERANGE);
    assert_string_equal(bc_dds_topic_name(BC_DDS_HEALTH), "brakecurve/Health");
}

/* A feed process and a daemon process, modelled by two participants. */
/* The Health names (docs/dds.md) that the daemon's record and `bcurve watch`
 * print, by IDL value; "?" out of range. */
static void health_enums_have_their_documented_names(void **state)
{
    (void)state;
    assert_string_equal(bc_dds_input_kind_name(brakecurve_INPUT_SPEED_POSITION), "speed_position");
    assert_string_equal(bc_dds_input_kind_name(brakecurve_INPUT_BRAKE_PIPE), "brake_pipe");
    assert_string_equal(bc_dds_input_kind_name(brakecurve_INPUT_TRAIN_DATA), "train_data");
    assert_string_equal(bc_dds_input_kind_name(brakecurve_INPUT_MOVEMENT_AUTHORITY),
                        "movement_authority");
    assert_string_equal(bc_dds_input_kind_name(brakecurve_INPUT_CAN), "can");
    assert_string_equal(bc_dds_input_kind_name(-1), "?");
    assert_string_equal(bc_dds_input_kind_name(brakecurve_INPUT_KIND_COUNT), "?");
    static const char *const reasons[] = {
        "stale",          "out_of_range", "nan",     "crc",   "counter",     "can_error", "bus_off",
        "publisher_gone", "parse",        "delayed", "clock", "implausible", "enum"};
    assert_int_equal(sizeof reasons / sizeof reasons[0], brakecurve_REJECT_REASON_COUNT);
    for (int r = 0; r < brakecurve_REJECT_REASON_COUNT; r++)
        assert_string_equal(bc_dds_reject_reason_name(r), reasons[r]);
    assert_string_equal(bc_dds_reject_reason_name(-1), "?");
    assert_string_equal(bc_dds_reject_reason_name(brakecurve_REJECT_REASON_COUNT), "?");
}

static void each_input_is_taken_back_as_published(void **state)
{
    (void)state;
    bc_dds feed, daemon;
    open_handle(&feed, 1, "train-7", 0, BC_DDS_INPUTS, 1);
    open_handle(&daemon, 1, "train-7", BC_DDS_INPUTS, 0, 1);
    for (int t = 0; t <= BC_DDS_MOVEMENT_AUTHORITY; t++) {
        assert_int_equal(bc_dds_wait_matched(&feed, (bc_dds_topic)t, 1, WAIT_NS), 0);
        assert_int_equal(bc_dds_wait_matched(&daemon, (bc_dds_topic)t, 1, WAIT_NS), 0);
    }

    brakecurve_SpeedPosition sp, sp_back;
    bc_dds_sample_init(&feed, BC_DDS_SPEED_POSITION, &sp);
    fill_speed_position(&sp, 1);
    brakecurve_BrakePipe bp, bp_back;
    bc_dds_sample_init(&feed, BC_DDS_BRAKE_PIPE, &bp);
    bp.source_time_ns = 77;
    bp.counter = 3;
    bp.p_kpa = 487.5;
    brakecurve_TrainData td, td_back;
    bc_dds_sample_init(&feed, BC_DDS_TRAIN_DATA, &td);
    td.source_time_ns = 5;
    td.version = 2;
    td.model_source = brakecurve_MODEL_LAMBDA;
    td.brake_percentage_pct = 135.0;
    td.brake_position = brakecurve_BRAKE_POSITION_PASSENGER_P;
    strcpy(td.train_file, "ade19.json");
    for (int i = 0; i < 32; i++)
        td.train_file_sha256[i] = (uint8_t)(i * 7 + 1);
    td.length_m = 201.5;
    td.max_speed_mps = 160.0 / 3.6;
    td.n_vehicles = 8;
    td.mass_kg = 412000.0;
    brakecurve_MovementAuthority ma, ma_back;
    bc_dds_sample_init(&feed, BC_DDS_MOVEMENT_AUTHORITY, &ma);
    fill_movement_authority(&ma);

    /* Best-effort inputs: a sample sent before the reader's side of the
     * discovery settles may be lost, the next one is not. */
    bc_dds_sample_info info;
    int got = 0;
    for (int i = 0; i < 50 && got != 1; i++) {
        assert_int_equal(bc_dds_write_speed_position(&feed, &sp), 0);
        assert_int_equal(bc_dds_write_brake_pipe(&feed, &bp), 0);
        (void)bc_dds_wait(&daemon, DDS_MSECS(100));
        got = bc_dds_take_speed_position(&daemon, &sp_back, &info);
        assert_true(got >= 0);
    }
    assert_int_equal(got, 1);
    assert_memory_equal(&sp, &sp_back, sizeof sp);
    assert_true(info.instance_alive);
    assert_int_equal(info.other_trains, 0);
    take_within(&daemon, BC_DDS_BRAKE_PIPE, &bp_back, NULL);
    assert_memory_equal(&bp, &bp_back, sizeof bp);

    assert_int_equal(bc_dds_write_train_data(&feed, &td), 0);
    assert_int_equal(bc_dds_write_movement_authority(&feed, &ma), 0);
    take_within(&daemon, BC_DDS_TRAIN_DATA, &td_back, NULL);
    assert_memory_equal(&td, &td_back, sizeof td);
    take_within(&daemon, BC_DDS_MOVEMENT_AUTHORITY, &ma_back, NULL);
    assert_memory_equal(&ma, &ma_back, sizeof ma);
    assert_int_equal(bc_dds_sample_check(BC_DDS_MOVEMENT_AUTHORITY, &ma_back), 0);
    /* Nothing new: the caller's copy stays as it was. */
    assert_int_equal(bc_dds_take_movement_authority(&daemon, &ma_back, NULL), 0);
    assert_memory_equal(&ma, &ma_back, sizeof ma);

    bc_dds_close(&feed);
    bc_dds_close(&daemon);
}

/* The outputs, BrakingCurves (50 kB: fragmented on the wire) included. */
static void each_output_is_taken_back_as_published(void **state)
{
    (void)state;
    bc_dds daemon, monitor;
    open_handle(&daemon, 2, "train-8", 0, BC_DDS_OUTPUTS, 1);
    open_handle(&monitor, 2, "train-8", BC_DDS_OUTPUTS, 0, 1);
    for (int t = BC_DDS_SUPERVISION_LIMITS; t < BC_DDS_TOPICS; t++)
        assert_int_equal(bc_dds_wait_matched(&daemon, (bc_dds_topic)t, 1, WAIT_NS), 0);

    static brakecurve_BrakingCurves curves, curves_back;
    bc_dds_sample_init(&daemon, BC_DDS_BRAKING_CURVES, &curves);
    fill_braking_curves(&curves);
    brakecurve_SupervisionLimits lim, lim_back;
    bc_dds_sample_init(&daemon, BC_DDS_SUPERVISION_LIMITS, &lim);
    lim.cycle = 12;
    lim.monitoring = brakecurve_MONITORING_TSM;
    lim.status = brakecurve_STATUS_WARNING;
    lim.warning = true;
    lim.v_permitted_mps = 30.0;
    lim.v_release_mps = NAN;
    lim.mrdt_index = -1;
    brakecurve_Health h, h_back;
    bc_dds_sample_init(&daemon, BC_DDS_HEALTH, &h);
    h.last_cycle = 12;
    h.cycle_time_p99_us = 310;
    h.inputs[brakecurve_INPUT_CAN].rejected[brakecurve_REJECT_BUS_OFF] = 4;
    h.inputs[brakecurve_INPUT_BRAKE_PIPE].age_ns = -1;

    assert_int_equal(bc_dds_write_braking_curves(&daemon, &curves), 0);
    assert_int_equal(bc_dds_write_supervision_limits(&daemon, &lim), 0);
    assert_int_equal(bc_dds_write_health(&daemon, &h), 0);
    take_within(&monitor, BC_DDS_BRAKING_CURVES, &curves_back, NULL);
    assert_memory_equal(&curves, &curves_back, sizeof curves);
    take_within(&monitor, BC_DDS_SUPERVISION_LIMITS, &lim_back, NULL);
    assert_memory_equal(&lim, &lim_back, sizeof lim);
    take_within(&monitor, BC_DDS_HEALTH, &h_back, NULL);
    assert_memory_equal(&h, &h_back, sizeof h);
    bc_dds_close(&daemon);
    bc_dds_close(&monitor);
}

/* Another train's samples never reach a reader with a train id: the
 * train-id filter drops (and counts) them as they arrive (docs/dds.md,
 * "Resource limits"). */
static void take_keeps_the_newest_of_the_own_train(void **state)
{
    (void)state;
    bc_dds feed, other, daemon;
    open_handle(&feed, 3, "train-1", 0, BC_DDS_BIT(BC_DDS_TRAIN_DATA), 1);
    open_handle(&other, 3, "train-2", 0, BC_DDS_BIT(BC_DDS_TRAIN_DATA), 1);
    open_handle(&daemon, 3, "train-1", BC_DDS_BIT(BC_DDS_TRAIN_DATA), 0, 8);
    assert_int_equal(bc_dds_wait_matched(&daemon, BC_DDS_TRAIN_DATA, 2, WAIT_NS), 0);
    assert_int_equal(bc_dds_wait_matched(&feed, BC_DDS_TRAIN_DATA, 1, WAIT_NS), 0);
    assert_int_equal(bc_dds_wait_matched(&other, BC_DDS_TRAIN_DATA, 1, WAIT_NS), 0);

    brakecurve_TrainData td;
    bc_dds_sample_init(&other, BC_DDS_TRAIN_DATA, &td);
    td.version = 99;
    assert_int_equal(bc_dds_write_train_data(&other, &td), 0);
    assert_int_equal(bc_dds_flush(&other, BC_DDS_TRAIN_DATA, WAIT_NS), 0);
    for (uint32_t v = 1; v <= 3; v++) {
        bc_dds_sample_init(&feed, BC_DDS_TRAIN_DATA, &td);
        td.version = v;
        assert_int_equal(bc_dds_write_train_data(&feed, &td), 0);
    }
    assert_int_equal(bc_dds_flush(&feed, BC_DDS_TRAIN_DATA, WAIT_NS), 0);

    brakecurve_TrainData back;
    bc_dds_sample_info info;
    assert_int_equal(bc_dds_take_train_data(&daemon, &back, &info), 1);
    assert_string_equal(back.train_id, "train-1");
    assert_int_equal(back.version, 3);
    assert_int_equal(info.superseded, 2);
    assert_int_equal(info.other_trains, 0);
    assert_int_equal(bc_dds_foreign_dropped(&daemon, BC_DDS_TRAIN_DATA), 1);
    assert_int_equal(bc_dds_foreign_dropped(&daemon, BC_DDS_SPEED_POSITION), 0);
    assert_int_equal(bc_dds_take_train_data(&daemon, &back, &info), 0);
    bc_dds_close(&feed);
    bc_dds_close(&other);
    bc_dds_close(&daemon);
}

/* Transient-local, keep-last 1: a monitor started after the daemon wrote
 * cycles 1..3 gets cycle 3, and only it. */
static void late_joiner_gets_the_last_supervision_limits(void **state)
{
    (void)state;
    bc_dds daemon, monitor;
    open_handle(&daemon, 4, "train-3", 0, BC_DDS_BIT(BC_DDS_SUPERVISION_LIMITS), 1);
    for (uint64_t c = 1; c <= 3; c++) {
        brakecurve_SupervisionLimits lim;
        bc_dds_sample_init(&daemon, BC_DDS_SUPERVISION_LIMITS, &lim);
        lim.cycle = c;
        lim.status = brakecurve_STATUS_INDICATION;
        assert_int_equal(bc_dds_write_supervision_limits(&daemon, &lim), 0);
    }
    open_handle(&monitor, 4, "train-3", BC_DDS_BIT(BC_DDS_SUPERVISION_LIMITS), 0, 16);
    brakecurve_SupervisionLimits got;
    int rc = 0;
    for (int i = 0; i < 100 && rc == 0; i++) {
        (void)bc_dds_wait(&monitor, DDS_MSECS(100));
        rc = bc_dds_take_next(&monitor, BC_DDS_SUPERVISION_LIMITS, &got, NULL);
    }
    assert_int_equal(rc, 1);
    assert_int_equal(got.cycle, 3);
    assert_int_equal(got.status, brakecurve_STATUS_INDICATION);
    assert_int_equal(bc_dds_wait(&monitor, DDS_MSECS(300)), 0);
    assert_int_equal(bc_dds_take_next(&monitor, BC_DDS_SUPERVISION_LIMITS, &got, NULL), 0);
    bc_dds_close(&daemon);
    bc_dds_close(&monitor);
}

static void deleting_the_writer_participant_shows_the_publisher_gone(void **state)
{
    (void)state;
    bc_dds feed, daemon;
    open_handle(&daemon, 5, "train-4", BC_DDS_INPUTS, 0, 1);
    open_handle(&feed, 5, "train-4", 0, BC_DDS_BIT(BC_DDS_SPEED_POSITION), 1);
    assert_int_equal(bc_dds_wait_matched(&daemon, BC_DDS_SPEED_POSITION, 1, WAIT_NS), 0);
    assert_int_equal(bc_dds_wait_matched(&feed, BC_DDS_SPEED_POSITION, 1, WAIT_NS), 0);
    brakecurve_SpeedPosition sp;
    bc_dds_sample_init(&feed, BC_DDS_SPEED_POSITION, &sp);
    fill_speed_position(&sp, 1);
    assert_int_equal(bc_dds_write_speed_position(&feed, &sp), 0);

    bc_dds_input_status st;
    assert_int_equal(bc_dds_input_status_get(&daemon, BC_DDS_SPEED_POSITION, &st), 0);
    assert_int_equal(st.matched_writers, 1);
    assert_int_equal(st.alive_writers, 1);
    assert_false(st.publisher_gone);
    /* No writer ever matched BrakePipe: not gone, just absent. */
    assert_int_equal(bc_dds_input_status_get(&daemon, BC_DDS_BRAKE_PIPE, &st), 0);
    assert_false(st.publisher_gone);

    bc_dds_close(&feed);
    bool gone = false;
    for (int i = 0; i < 200 && !gone; i++) {
        assert_int_equal(bc_dds_input_status_get(&daemon, BC_DDS_SPEED_POSITION, &st), 0);
        gone = st.publisher_gone;
        if (!gone)
            dds_sleepfor(DDS_MSECS(25));
    }
    assert_true(gone);
    assert_true(st.publisher_gone_new);
    assert_int_equal(st.alive_writers, 0);
    assert_int_equal(st.matched_writers, 0);
    assert_int_equal(bc_dds_input_status_get(&daemon, BC_DDS_SPEED_POSITION, &st), 0);
    assert_true(st.publisher_gone);
    assert_false(st.publisher_gone_new); /* one event per disappearance */

    /* The sample written before it left is still there, its instance not
     * alive any more. */
    brakecurve_SpeedPosition back;
    bc_dds_sample_info info;
    assert_int_equal(bc_dds_take_speed_position(&daemon, &back, &info), 1);
    assert_int_equal(back.counter, 1);
    assert_false(info.instance_alive);
    bc_dds_close(&daemon);
}

/* A 50 ms deadline and one sample, then silence for 400 ms: about 7
 * periods without a sample; at least 2 missed-deadline events are counted
 * (lower bound only: a loaded machine delays the events, it does not
 * invent them), and none before the silence. */
static void a_silent_speed_feed_misses_its_deadline(void **state)
{
    (void)state;
    bc_dds_config cfg;
    bc_dds_config_default(&cfg);
    cfg.train_id = "train-5";
    cfg.domain_id = BC_TEST_DDS_DOMAIN + 6;
    cfg.speed_position_deadline_ns = DDS_MSECS(50);
    cfg.readers = BC_DDS_BIT(BC_DDS_SPEED_POSITION);
    cfg.writers = 0;
    bc_dds daemon, feed;
    assert_int_equal(bc_dds_open(&daemon, &cfg), 0);
    cfg.readers = 0;
    cfg.writers = BC_DDS_BIT(BC_DDS_SPEED_POSITION);
    assert_int_equal(bc_dds_open(&feed, &cfg), 0);
    assert_int_equal(bc_dds_wait_matched(&daemon, BC_DDS_SPEED_POSITION, 1, WAIT_NS), 0);
    assert_int_equal(bc_dds_wait_matched(&feed, BC_DDS_SPEED_POSITION, 1, WAIT_NS), 0);
    bc_dds_input_status st;
    brakecurve_SpeedPosition sp, back;
    bc_dds_sample_init(&feed, BC_DDS_SPEED_POSITION, &sp);
    int got = 0;
    for (uint32_t i = 1; i <= 50 && got != 1; i++) {
        fill_speed_position(&sp, i);
        assert_int_equal(bc_dds_write_speed_position(&feed, &sp), 0);
        (void)bc_dds_wait(&daemon, DDS_MSECS(20));
        got = bc_dds_take_speed_position(&daemon, &back, NULL);
    }
    assert_int_equal(got, 1);
    assert_int_equal(bc_dds_input_status_get(&daemon, BC_DDS_SPEED_POSITION, &st), 0);
    assert_int_equal(st.deadline_missed, 0);
    dds_sleepfor(DDS_MSECS(400));
    assert_int_equal(bc_dds_input_status_get(&daemon, BC_DDS_SPEED_POSITION, &st), 0);
    assert_true(st.deadline_missed >= 2);
    assert_int_equal(st.deadline_missed_total, st.deadline_missed);
    assert_false(st.publisher_gone); /* late, not gone: liveliness holds */
    assert_int_equal(st.alive_writers, 1);
    bc_dds_close(&feed);
    bc_dds_close(&daemon);
}

/* The daemon's latch: 20 rounds of four fresh inputs, each taken and the
 * statuses read, with not one allocation on the taking thread. */
static void takes_and_status_queries_allocate_nothing(void **state)
{
    (void)state;
#ifdef BC_ASAN
    static bool hooked;
    if (!hooked)
        assert_int_equal(__sanitizer_install_malloc_and_free_hooks(on_malloc, on_free), 1);
    hooked = true;
#else
    print_message("not an AddressSanitizer build: allocations inside libddsc are not counted\n");
#endif
    bc_dds d;
    open_handle(&d, 7, "train-6", BC_DDS_INPUTS, BC_DDS_INPUTS, 1);
    for (int t = 0; t <= BC_DDS_MOVEMENT_AUTHORITY; t++)
        assert_int_equal(bc_dds_wait_matched(&d, (bc_dds_topic)t, 1, WAIT_NS), 0);
    brakecurve_SpeedPosition sp, sp_back;
    brakecurve_BrakePipe bp, bp_back;
    brakecurve_TrainData td, td_back;
    static brakecurve_MovementAuthority ma, ma_back;
    bc_dds_sample_init(&d, BC_DDS_SPEED_POSITION, &sp);
    bc_dds_sample_init(&d, BC_DDS_BRAKE_PIPE, &bp);
    bc_dds_sample_init(&d, BC_DDS_TRAIN_DATA, &td);
    bc_dds_sample_init(&d, BC_DDS_MOVEMENT_AUTHORITY, &ma);
    fill_movement_authority(&ma);
    long write_allocations = 0;
    for (uint32_t round = 1; round <= 20; round++) {
        fill_speed_position(&sp, round);
        bp.counter = round;
        td.version = round;
        ma.ma_id = round;
        /* Writes serialize on this thread (Cyclone allocates there):
         * counted apart, for docs/dds.md. Local readers get the samples
         * within the write. */
        allocations = 0;
        counting = true;
        assert_int_equal(bc_dds_write_speed_position(&d, &sp), 0);
        counting = false;
        write_allocations += allocations;
        assert_int_equal(bc_dds_write_brake_pipe(&d, &bp), 0);
        assert_int_equal(bc_dds_write_train_data(&d, &td), 0);
        assert_int_equal(bc_dds_write_movement_authority(&d, &ma), 0);

        bc_dds_input_status st;
        int got[4];
        allocations = 0;
        counting = true;
        got[0] = bc_dds_take_speed_position(&d, &sp_back, NULL);
        got[1] = bc_dds_take_brake_pipe(&d, &bp_back, NULL);
        got[2] = bc_dds_take_train_data(&d, &td_back, NULL);
        got[3] = bc_dds_take_movement_authority(&d, &ma_back, NULL);
        for (int t = 0; t <= BC_DDS_MOVEMENT_AUTHORITY; t++)
            assert_int_equal(bc_dds_input_status_get(&d, (bc_dds_topic)t, &st), 0);
        int again = bc_dds_take_speed_position(&d, &sp_back, NULL);
        counting = false;
        if (allocations != 0)
            fail_msg("round %u: %ld allocations while taking", round, (long)allocations);
        for (int k = 0; k < 4; k++)
            assert_int_equal(got[k], 1);
        assert_int_equal(again, 0);
        assert_int_equal(sp_back.counter, round);
        assert_int_equal(bp_back.counter, round);
        assert_int_equal(td_back.version, round);
        assert_int_equal(ma_back.ma_id, round);
    }
#ifdef BC_ASAN
    print_message("one SpeedPosition write: %.1f allocations inside Cyclone on the writing "
                  "thread\n",
                  (double)write_allocations / 20.0);
#else
    (void)write_allocations;
#endif
    bc_dds_close(&d);
}

/* write text to dir/name */
static void put(const char *dir, const char *name, const char *text)
{
    char path[512];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs(text, f);
    assert_int_equal(fclose(f), 0);
}

/* bc_dds_security_load_dir names the document and the file of the first
 * problem: missing, empty, of the wrong kind, the plugins absent. */
static void security_documents_are_checked_by_kind(void **state)
{
    (void)state;
    char dir[] = "/tmp/bc-test-dds-sec-XXXXXX";
    assert_non_null(mkdtemp(dir));
    static const char cert[] = "-----BEGIN CERTIFICATE-----\nMIIB\n-----END CERTIFICATE-----\n";
    static const char key[] = "-----BEGIN PRIVATE KEY-----\nMIGH\n-----END PRIVATE KEY-----\n";
    static const char gov[] = "MIME-Version: 1.0\nContent-Type: multipart/signed; "
                              "protocol=\"application/x-pkcs7-signature\"\n\n<dds>"
                              "<domain_access_rules/></dds>\n";
    static const char perm[] = "MIME-Version: 1.0\nContent-Type: multipart/signed; "
                               "protocol=\"application/x-pkcs7-signature\"\n\n<dds>"
                               "<permissions/></dds>\n";
    bc_dds_security s;
    char err[BC_DDS_SECURITY_PATH_MAX + 200];
    assert_int_equal(bc_dds_security_load_dir(dir, &s, err, sizeof err), -ENOENT);
    assert_non_null(strstr(err, "dds.security.identity_ca: "));
    assert_non_null(strstr(err, "/identity_ca.pem"));
    put(dir, "identity_ca.pem", cert);
    put(dir, "cert.pem", "");
    assert_int_equal(bc_dds_security_load_dir(dir, &s, err, sizeof err), -EINVAL);
    assert_non_null(strstr(err, "dds.security.identity_certificate: "));
    assert_non_null(strstr(err, "0 bytes"));
    put(dir, "cert.pem", key);
    assert_int_equal(bc_dds_security_load_dir(dir, &s, err, sizeof err), -EINVAL);
    assert_non_null(strstr(err, "not a PEM certificate"));
    put(dir, "cert.pem", cert);
    put(dir, "key.pem",
        "-----BEGIN ENCRYPTED PRIVATE KEY-----\nx\n-----END ENCRYPTED PRIVATE KEY-----\n");
    assert_int_equal(bc_dds_security_load_dir(dir, &s, err, sizeof err), -EINVAL);
    assert_non_null(strstr(err, "dds.security.private_key: "));
    put(dir, "key.pem", key);
    put(dir, "permissions_ca.pem", cert);
    put(dir, "governance.p7s", perm); /* a grant where the governance belongs */
    assert_int_equal(bc_dds_security_load_dir(dir, &s, err, sizeof err), -EINVAL);
    assert_non_null(strstr(err, "not a governance document"));
    put(dir, "governance.p7s", gov);
    put(dir, "permissions.p7s", "<dds><permissions/></dds>\n"); /* unsigned */
    assert_int_equal(bc_dds_security_load_dir(dir, &s, err, sizeof err), -EINVAL);
    assert_non_null(strstr(err, "not an S/MIME signed document"));
    put(dir, "permissions.p7s", perm);
    /* every document of its kind, the build's plugins (or none found: the
     * loader's path, not checked) */
    assert_int_equal(bc_dds_security_load_dir(dir, &s, err, sizeof err), 0);
    assert_string_equal(s.path[BC_DDS_SEC_GOVERNANCE] + strlen(dir), "/governance.p7s");
    assert_string_equal(s.path[BC_DDS_SEC_PRIVATE_KEY] + strlen(dir), "/key.pem");
    snprintf(s.plugin_dir, sizeof s.plugin_dir, "%s", dir);
    assert_int_equal(bc_dds_security_check(&s, err, sizeof err), -ENOENT);
    assert_non_null(strstr(err, "libdds_security_auth.so"));
    /* a handle refuses such documents before Cyclone sees them */
    bc_dds_config cfg;
    bc_dds_config_default(&cfg);
    cfg.train_id = "t";
    cfg.security = &s;
    bc_dds d;
    assert_int_equal(bc_dds_open(&d, &cfg), -ENOENT);
    const char *const names[] = {"identity_ca.pem",    "cert.pem",       "key.pem",
                                 "permissions_ca.pem", "governance.p7s", "permissions.p7s"};
    char path[512];
    for (size_t i = 0; i < sizeof names / sizeof names[0]; i++) {
        snprintf(path, sizeof path, "%s/%s", dir, names[i]);
        unlink(path);
    }
    rmdir(dir);
}

int main(void)
{
    /* Before the first participant: Cyclone reads it when a domain starts. */
    char uri[sizeof LOOPBACK_URI + 32];
    snprintf(uri, sizeof uri, LOOPBACK_URI, (long)getpid());
    setenv("CYCLONEDDS_URI", uri, 1);
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(bad_configurations_and_calls_are_refused),
        cmocka_unit_test(health_enums_have_their_documented_names),
        cmocka_unit_test(each_input_is_taken_back_as_published),
        cmocka_unit_test(each_output_is_taken_back_as_published),
        cmocka_unit_test(take_keeps_the_newest_of_the_own_train),
        cmocka_unit_test(late_joiner_gets_the_last_supervision_limits),
        cmocka_unit_test(deleting_the_writer_participant_shows_the_publisher_gone),
        cmocka_unit_test(a_silent_speed_feed_misses_its_deadline),
        cmocka_unit_test(takes_and_status_queries_allocate_nothing),
        cmocka_unit_test(security_documents_are_checked_by_kind),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
