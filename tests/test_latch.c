/* The input latch (lib/etcs/latch.c, docs/daemon.md "Inputs"): every rule
 * on samples handed in as the CAN and DDS decoders hand them, and that
 * the latch allocates nothing. Times are integers (ns); the expected
 * counts follow from the rules as documented, exactly. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "bc_alloc_count.h"
#include "bc_assert.h"
#include "etcs/latch.h"
#include "physics/units.h"

#define MS INT64_C(1000000)
#define EPOCH INT64_C(1700000000000000000) /* the train's wall clock at rx_ns 0 */

static bc_latch L;

static void fresh(void)
{
    bc_latch_init(&L, NULL);
}

/* CAN-like metadata: a 4-bit counter, a good CRC, no source time. */
static bc_input_meta can_meta(bc_input_source src, int64_t t_ns, uint32_t counter)
{
    return (bc_input_meta){
        .source = src, .rx_ns = t_ns, .counter = counter, .counter_bits = 4, .crc = BC_CRC_OK};
}

/* DDS-like metadata: 32-bit counter, source time age_ns before reception. */
static bc_input_meta dds_meta(bc_input_source src, int64_t t_ns, uint32_t counter, int64_t age_ns)
{
    return (bc_input_meta){.source = src,
                           .rx_ns = t_ns,
                           .has_source_time = true,
                           .source_time_ns = EPOCH + t_ns - age_ns,
                           .rx_wall_ns = EPOCH + t_ns,
                           .counter = counter,
                           .counter_bits = 32};
}

static int speed(int64_t t, uint32_t c, double v)
{
    bc_input_meta m = can_meta(BC_SOURCE_CAN_ODOMETRY, t, c);
    bc_input_speed s = {v, 0.0, BC_INPUT_VALID};
    return bc_latch_speed(&L, &m, &s, NULL);
}

static int position(int64_t t, uint32_t c, double x)
{
    bc_input_meta m = can_meta(BC_SOURCE_CAN_POSITION, t, c);
    bc_input_position p = {x, 1.0, 1.0, BC_INPUT_VALID};
    return bc_latch_position(&L, &m, &p, NULL);
}

static const bc_input_stats *sp(void)
{
    return &L.stats[BC_INPUT_SPEED_POSITION];
}

/* A consistent feed: v m/s from x0 at 20 ms, counters from c0, n frames of
 * each kind from t0. */
static void feed(int64_t t0, uint32_t c0, double x0, double v, int n)
{
    for (int i = 0; i < n; i++) {
        int64_t t = t0 + i * 20 * MS;
        assert_int_equal(speed(t, c0 + (uint32_t)i, v), 0);
        assert_int_equal(position(t, c0 + (uint32_t)i, x0 + v * (double)(i * 20) * 1e-3), 0);
    }
}

static void test_speed_bound_is_the_onboards(void **state)
{
    (void)state;
    fresh();
    /* the daemon used to accept exactly 600 km/h, which the onboard rejected */
    assert_false(bc_input_speed_ok(bc_kmh_to_mps(600.0)));
    assert_true(bc_input_speed_ok(bc_kmh_to_mps(599.99)));
    assert_int_equal(speed(0, 0, bc_kmh_to_mps(600.0)), 1);
    assert_int_equal(sp()->rejected[BC_REJECT_OUT_OF_RANGE], 1);
    assert_int_equal(speed(20 * MS, 1, -0.001), 1);
    assert_int_equal(sp()->rejected[BC_REJECT_OUT_OF_RANGE], 2);
    assert_int_equal(speed(40 * MS, 2, 10.0), 0);
    bc_onboard_inputs in;
    bc_latch_cycle_inputs(&L, 50 * MS, &in);
    assert_near(in.v_mps, 10.0, 0.0); /* exact copy */
}

static void test_brake_pipe_range_on_every_path(void **state)
{
    (void)state;
    fresh();
    bc_input_meta c = can_meta(BC_SOURCE_CAN_BRAKE, 0, 0);
    bc_input_brake b = {1000.1, 0.0, BC_INPUT_VALID};
    bc_reject_reason r;
    assert_int_equal(bc_latch_brake(&L, &c, &b, &r), 1);
    assert_int_equal(r, BC_REJECT_OUT_OF_RANGE);
    c = can_meta(BC_SOURCE_CAN_BRAKE, 20 * MS, 1);
    b = (bc_input_brake){500.0, 1100.0, BC_INPUT_VALID}; /* cylinder beyond 1000 kPa */
    assert_int_equal(bc_latch_brake(&L, &c, &b, &r), 1);
    bc_input_meta d = dds_meta(BC_SOURCE_DDS_BRAKE_PIPE, 40 * MS, 7, 0);
    b = (bc_input_brake){-0.1, NAN, BC_INPUT_VALID}; /* DDS: no cylinder pressure */
    assert_int_equal(bc_latch_brake(&L, &d, &b, &r), 1);
    assert_int_equal(r, BC_REJECT_OUT_OF_RANGE);
    d = dds_meta(BC_SOURCE_DDS_BRAKE_PIPE, 60 * MS, 8, 0);
    b = (bc_input_brake){INFINITY, NAN, BC_INPUT_VALID};
    assert_int_equal(bc_latch_brake(&L, &d, &b, &r), 1);
    assert_int_equal(r, BC_REJECT_NAN);
    d = dds_meta(BC_SOURCE_DDS_BRAKE_PIPE, 80 * MS, 9, 0);
    b = (bc_input_brake){1000.0, NAN, BC_INPUT_VALID};
    assert_int_equal(bc_latch_brake(&L, &d, &b, &r), 0);
    const bc_input_stats *s = &L.stats[BC_INPUT_BRAKE_PIPE];
    assert_int_equal(s->accepted, 1);
    assert_int_equal(s->rejected[BC_REJECT_OUT_OF_RANGE], 3);
    assert_int_equal(s->rejected[BC_REJECT_NAN], 1);
}

static void test_crc_failure_is_corruption(void **state)
{
    (void)state;
    fresh();
    bc_input_meta m = can_meta(BC_SOURCE_CAN_ODOMETRY, 0, 0);
    m.crc = BC_CRC_BAD;
    bc_input_speed s = {10.0, 0.0, BC_INPUT_VALID};
    assert_int_equal(bc_latch_speed(&L, &m, &s, NULL), 1);
    assert_int_equal(sp()->rejected[BC_REJECT_CRC], 1);
    assert_false(L.have_speed);
}

static void test_counter_window_and_lost_frames(void **state)
{
    (void)state;
    fresh();
    assert_int_equal(speed(0, 5, 1.0), 0);
    assert_int_equal(speed(20 * MS, 5, 1.0), 1); /* repetition */
    assert_int_equal(speed(40 * MS, 4, 1.0), 1); /* a step back: resequenced */
    assert_int_equal(speed(60 * MS, 7, 1.0), 0); /* step 2: one frame lost */
    assert_int_equal(sp()->lost, 1);
    assert_int_equal(speed(80 * MS, 11, 1.0), 1);  /* step 4 > k = 3 */
    assert_int_equal(speed(100 * MS, 8, 1.0), 0);  /* the real sender goes on */
    assert_int_equal(speed(120 * MS, 11, 1.0), 0); /* step 3: two lost */
    assert_int_equal(sp()->lost, 3);
    assert_int_equal(speed(140 * MS, 12, 1.0), 0);
    assert_int_equal(speed(160 * MS, 15, 1.0), 0);
    assert_int_equal(speed(180 * MS, 0, 1.0), 0); /* 15 -> 0 wraps in sequence */
    assert_int_equal(sp()->rejected[BC_REJECT_COUNTER], 3);
    assert_int_equal(sp()->accepted, 7);
}

static void test_one_forged_counter_cannot_lock_out_the_sender(void **state)
{
    (void)state;
    fresh();
    bc_input_meta m = dds_meta(BC_SOURCE_DDS_BRAKE_PIPE, 0, 100, 0);
    bc_input_brake b = {500.0, NAN, BC_INPUT_VALID};
    assert_int_equal(bc_latch_brake(&L, &m, &b, NULL), 0);
    m = dds_meta(BC_SOURCE_DDS_BRAKE_PIPE, 10 * MS, 100 + 1000000, 0); /* foreign, far ahead */
    assert_int_equal(bc_latch_brake(&L, &m, &b, NULL), 1);
    for (uint32_t i = 1; i <= 10; i++) {
        m = dds_meta(BC_SOURCE_DDS_BRAKE_PIPE, (int64_t)i * 100 * MS, 100 + i, 0);
        assert_int_equal(bc_latch_brake(&L, &m, &b, NULL), 0);
    }
    const bc_input_stats *s = &L.stats[BC_INPUT_BRAKE_PIPE];
    assert_int_equal(s->rejected[BC_REJECT_COUNTER], 1);
    assert_int_equal(s->accepted, 11);
}

static void test_a_jump_resynchronises_after_a_confirmed_run(void **state)
{
    (void)state;
    fresh();
    assert_int_equal(speed(0, 0, 1.0), 0);
    /* the sender restarts at 9: 9, 10 rejected, 11 confirms (resync_frames 3) */
    assert_int_equal(speed(20 * MS, 9, 1.0), 1);
    assert_int_equal(speed(40 * MS, 10, 1.0), 1);
    assert_int_equal(speed(60 * MS, 11, 1.0), 0);
    assert_int_equal(speed(80 * MS, 12, 1.0), 0);
    assert_int_equal(sp()->rejected[BC_REJECT_COUNTER], 2);
}

static void test_interleaved_replays_never_resynchronise(void **state)
{
    (void)state;
    fresh();
    /* the real sender c, a replay with c - 1 after each: every replay is
     * rejected, every real frame accepted (the 1846 replays) */
    for (uint32_t i = 0; i < 40; i++) {
        int64_t t = (int64_t)i * 20 * MS;
        assert_int_equal(speed(t, i, 1.0), 0);
        if (i > 0)
            assert_int_equal(speed(t, i - 1, 1.0), 1);
    }
    assert_int_equal(sp()->accepted, 40);
    assert_int_equal(sp()->rejected[BC_REJECT_COUNTER], 39);
}

static void test_dds_window_allows_superseded_samples(void **state)
{
    (void)state;
    fresh();
    bc_input_meta m = dds_meta(BC_SOURCE_DDS_BRAKE_PIPE, 0, 0, 0);
    bc_input_brake b = {500.0, NAN, BC_INPUT_VALID};
    assert_int_equal(bc_latch_brake(&L, &m, &b, NULL), 0);
    m = dds_meta(BC_SOURCE_DDS_BRAKE_PIPE, 100 * MS, 16, 0); /* k = 16 */
    assert_int_equal(bc_latch_brake(&L, &m, &b, NULL), 0);
    m = dds_meta(BC_SOURCE_DDS_BRAKE_PIPE, 200 * MS, 36, 0); /* 20 > 16 */
    assert_int_equal(bc_latch_brake(&L, &m, &b, NULL), 1);
    m = dds_meta(BC_SOURCE_DDS_BRAKE_PIPE, 300 * MS, 36, 0);
    m.superseded = 4; /* 20 <= 16 + 4: the reader dropped four */
    assert_int_equal(bc_latch_brake(&L, &m, &b, NULL), 0);
    const bc_input_stats *s = &L.stats[BC_INPUT_BRAKE_PIPE];
    assert_int_equal(s->lost, 15 + 15); /* 15 not seen, then 19 - 4 superseded */
    assert_int_equal(s->superseded, 4);
}

static void test_source_time_freshness(void **state)
{
    (void)state;
    fresh();
    bc_input_brake b = {500.0, NAN, BC_INPUT_VALID};
    bc_reject_reason r;
    bc_input_meta m = dds_meta(BC_SOURCE_DDS_BRAKE_PIPE, 0, 0, 500 * MS); /* = max age */
    assert_int_equal(bc_latch_brake(&L, &m, &b, &r), 0);
    assert_int_equal(L.bp_ns, -500 * MS);                            /* dated by its source time */
    m = dds_meta(BC_SOURCE_DDS_BRAKE_PIPE, 100 * MS, 1, 10000 * MS); /* 10 s old */
    assert_int_equal(bc_latch_brake(&L, &m, &b, &r), 1);
    assert_int_equal(r, BC_REJECT_DELAYED);
    m = dds_meta(BC_SOURCE_DDS_BRAKE_PIPE, 200 * MS, 2, 0);
    m.source_time_ns = 1; /* 1970 */
    assert_int_equal(bc_latch_brake(&L, &m, &b, &r), 1);
    assert_int_equal(r, BC_REJECT_DELAYED);
    m = dds_meta(BC_SOURCE_DDS_BRAKE_PIPE, 300 * MS, 3, -201 * MS); /* ahead > 200 ms */
    assert_int_equal(bc_latch_brake(&L, &m, &b, &r), 1);
    assert_int_equal(r, BC_REJECT_CLOCK);
    m = dds_meta(BC_SOURCE_DDS_BRAKE_PIPE, 400 * MS, 4, -199 * MS);
    assert_int_equal(bc_latch_brake(&L, &m, &b, &r), 0);
    /* the late samples took their counters: none counted lost */
    assert_int_equal(L.stats[BC_INPUT_BRAKE_PIPE].lost, 0);
}

static void test_receive_time_stepping_back(void **state)
{
    (void)state;
    fresh();
    feed(0, 0, 100.0, 20.0, 10);
    /* a log clock stepping back 30 s: rejected as clock, the odometry
     * implausible at once */
    assert_int_equal(speed(200 * MS - 30000 * MS, 10, 20.0), 1);
    assert_int_equal(sp()->rejected[BC_REJECT_CLOCK], 1);
    bc_onboard_inputs in;
    bc_latch_cycle_inputs(&L, 200 * MS, &in);
    assert_true(in.odometry_implausible);
}

static void test_status_and_enumerations(void **state)
{
    (void)state;
    fresh();
    bc_input_meta m = can_meta(BC_SOURCE_CAN_ODOMETRY, 0, 0);
    bc_input_speed s = {10.0, 0.0, BC_INPUT_DEGRADED};
    assert_int_equal(bc_latch_speed(&L, &m, &s, NULL), 0);
    int statuses[] = {BC_INPUT_INVALID, BC_INPUT_INITIALISING, 4, -1};
    for (int i = 0; i < 4; i++) {
        m = can_meta(BC_SOURCE_CAN_ODOMETRY, (i + 1) * 20 * MS, (uint32_t)i + 1);
        s.status = statuses[i];
        assert_int_equal(bc_latch_speed(&L, &m, &s, NULL), 1);
    }
    assert_int_equal(sp()->rejected[BC_REJECT_OUT_OF_RANGE], 2);
    assert_int_equal(sp()->rejected[BC_REJECT_ENUM], 2);
}

static void test_absurd_locations(void **state)
{
    (void)state;
    fresh();
    const double xs[] = {-1e6, 1e300, NAN, INFINITY};
    const bc_reject_reason want[] = {BC_REJECT_OUT_OF_RANGE, BC_REJECT_OUT_OF_RANGE, BC_REJECT_NAN,
                                     BC_REJECT_NAN};
    for (int i = 0; i < 4; i++) {
        bc_input_meta m = dds_meta(BC_SOURCE_DDS_SPEED_POSITION, i * 100 * MS, (uint32_t)i, 0);
        bc_input_speed s = {10.0, 0.0, BC_INPUT_VALID};
        bc_input_position p = {xs[i], 1.0, 1.0, BC_INPUT_VALID};
        bc_reject_reason r;
        assert_int_equal(bc_latch_speed_position(&L, &m, &s, &p, &r), 1);
        assert_int_equal(r, want[i]);
    }
    bc_input_meta m = dds_meta(BC_SOURCE_DDS_SPEED_POSITION, 500 * MS, 4, 0);
    bc_input_speed s = {10.0, 0.0, BC_INPUT_VALID};
    bc_input_position p = {100.0, -0.1, 1.0, BC_INPUT_VALID}; /* fronts out of order */
    assert_int_equal(bc_latch_speed_position(&L, &m, &s, &p, NULL), 1);
    assert_false(L.have_speed); /* a sample is taken whole or not at all */
    assert_int_equal(sp()->rejected[BC_REJECT_OUT_OF_RANGE], 3);
}

static void test_consistent_odometry_is_plausible(void **state)
{
    (void)state;
    fresh();
    feed(0, 0, 0.0, 22.2, 500); /* 10 s at 80 km/h */
    assert_int_equal(sp()->accepted, 1000);
    assert_int_equal(L.implausible_events, 0);
    bc_onboard_inputs in;
    bc_latch_cycle_inputs(&L, 10000 * MS, &in);
    assert_false(in.odometry_implausible);
    assert_true(in.have_odometry);
}

static void test_position_jump_is_implausible(void **state)
{
    (void)state;
    fresh();
    feed(0, 0, 2000.0, 22.2, 100);
    /* 1000 m back; allowed: 1 + 1 + 5 m + 2 % of the distance run */
    assert_int_equal(position(2000 * MS, 100, 2000.0 + 22.2 * 2.0 - 1000.0), 1);
    assert_int_equal(sp()->rejected[BC_REJECT_IMPLAUSIBLE], 1);
    bc_onboard_inputs in;
    bc_latch_cycle_inputs(&L, 2000 * MS, &in);
    assert_true(in.odometry_implausible);
    /* a jump within the tolerance is not: 5 m beyond the estimate after a
     * fresh start, within 1 + 1 + 5 m */
    fresh();
    feed(0, 0, 2000.0, 22.2, 100);
    assert_int_equal(position(2000 * MS, 100, 2000.0 + 22.2 * 2.0 + 5.0), 0);
}

static void test_speed_step_beyond_physical_acceleration(void **state)
{
    (void)state;
    fresh();
    feed(0, 0, 0.0, 22.2, 10);
    /* 80 -> 18 km/h in 20 ms; 5 m/s^2 allows 0.1 m/s + 0.01 */
    assert_int_equal(speed(200 * MS, 10, bc_kmh_to_mps(18.0)), 1);
    assert_int_equal(sp()->rejected[BC_REJECT_IMPLAUSIBLE], 1);
    assert_int_equal(speed(220 * MS, 11, 22.2 - 0.11), 0);
    bc_input_meta m = can_meta(BC_SOURCE_CAN_ODOMETRY, 240 * MS, 12);
    bc_input_speed s = {22.0, -6.0, BC_INPUT_VALID}; /* reported |a| > 5 m/s^2 */
    assert_int_equal(bc_latch_speed(&L, &m, &s, NULL), 1);
    assert_int_equal(sp()->rejected[BC_REJECT_IMPLAUSIBLE], 2);
}

/* The first time (ms after onset) a frozen position is found implausible
 * at 22.2 m/s with 1 m confidence intervals. */
static int frozen_position_detection_ms(int onset_frames)
{
    fresh();
    feed(0, 0, 0.0, 22.2, onset_frames);
    double x = 22.2 * (double)(onset_frames * 20) * 1e-3;
    for (int i = onset_frames; i < onset_frames + 500; i++) {
        int64_t t = (int64_t)i * 20 * MS;
        speed(t, (uint32_t)i, 22.2);
        if (position(t, (uint32_t)i, x) == 1)
            return (i - onset_frames) * 20;
    }
    return -1;
}

static void test_frozen_position_detected_within_bound(void **state)
{
    (void)state;
    /* the bound: (1 + 1 + 5 m + 2 % of the run since the newest reference,
     * at most 1 s + the detection time) / 22.2 m/s = 0.34 s, plus one 20 ms
     * frame, whenever the fault starts relative to the 1 s references
     * (measured: 340-360 ms) */
    for (int onset = 100; onset < 150; onset += 7) {
        int ms = frozen_position_detection_ms(onset);
        assert_true(ms >= 0);
        assert_true(ms <= 380);
    }
}

static void test_implausible_holds_until_standstill(void **state)
{
    (void)state;
    fresh();
    feed(0, 0, 0.0, 10.0, 50);
    assert_int_equal(position(1000 * MS, 50, 500.0), 1);
    /* plausible again, still moving: held */
    feed(1020 * MS, 51, 10.2, 10.0, 100);
    bc_onboard_inputs in;
    bc_latch_cycle_inputs(&L, 3500 * MS, &in);
    assert_true(in.odometry_implausible);
    /* braking to a stop at 5 m/s^2 within the bound, then 1 s at standstill */
    double v = 10.0;
    int64_t t = 3020 * MS;
    uint32_t c = 151;
    while (v > 0.0) {
        v = v - 0.09 > 0.0 ? v - 0.09 : 0.0;
        speed(t, c, v);
        t += 20 * MS;
        c++;
    }
    assert_int_equal(position(t, c, 42.0), 0); /* at standstill: the reference restarts */
    bc_latch_cycle_inputs(&L, t, &in);         /* the first cycle at standstill */
    assert_true(in.odometry_implausible);
    bc_latch_cycle_inputs(&L, t + 500 * MS, &in);
    assert_true(in.odometry_implausible); /* held: not yet 1 s at standstill */
    bc_latch_cycle_inputs(&L, t + 1000 * MS, &in);
    assert_false(in.odometry_implausible);
}

static bc_input_ma ma_valid(uint32_t id)
{
    bc_input_ma m;
    memset(&m, 0, sizeof m);
    m.ma_id = id;
    m.level = 2;
    m.eoa_m = 2000.0;
    m.svl_m = 2050.0;
    m.release_kind = BC_RELEASE_FIXED;
    m.v_release_mps = 5.0;
    m.n_gradients = 1;
    m.n_mrsp = 1;
    m.mrsp[0] = (bc_mrsp_elem){0.0, 27.0};
    return m;
}

static int ma(const bc_input_ma *m, bc_reject_reason *r)
{
    static bc_track cur, out;
    bc_input_meta meta = dds_meta(BC_SOURCE_DDS_MOVEMENT_AUTHORITY, 0, 0, 0);
    meta.counter_bits = 0;
    int rc = bc_latch_movement_authority(&L, &meta, m, &cur, &out, r);
    return rc ? rc : bc_latch_movement_authority_done(&L, &meta, m, true, r);
}

static void test_movement_authority_rules(void **state)
{
    (void)state;
    fresh();
    bc_reject_reason r;
    bc_input_ma m = ma_valid(5);
    assert_int_equal(ma(&m, &r), 0);
    assert_int_equal(ma(&m, &r), 1); /* the same id again */
    assert_int_equal(r, BC_REJECT_COUNTER);
    m.ma_id = 4; /* older */
    assert_int_equal(ma(&m, &r), 1);
    assert_int_equal(r, BC_REJECT_COUNTER);
    m = ma_valid(6);
    m.eoa_m = NAN;
    assert_int_equal(ma(&m, &r), 1);
    assert_int_equal(r, BC_REJECT_NAN);
    m = ma_valid(6);
    m.n_mrsp = 2;
    m.mrsp[1] = (bc_mrsp_elem){0.0, 20.0}; /* not increasing */
    assert_int_equal(ma(&m, &r), 1);
    assert_int_equal(r, BC_REJECT_OUT_OF_RANGE);
    m = ma_valid(6);
    m.level = 3;
    assert_int_equal(ma(&m, &r), 1);
    assert_int_equal(r, BC_REJECT_OUT_OF_RANGE);
    m = ma_valid(6);
    m.release_kind = 9;
    assert_int_equal(ma(&m, &r), 1);
    assert_int_equal(r, BC_REJECT_ENUM);
    m = ma_valid(6);
    m.n_targets = 1;
    m.targets[0].kind = 7;
    assert_int_equal(ma(&m, &r), 1);
    assert_int_equal(r, BC_REJECT_ENUM);
    m = ma_valid(6);
    m.eoa_m = 1e6; /* 1000 km: beyond any location */
    m.svl_m = 1e6;
    assert_int_equal(ma(&m, &r), 1);
    assert_int_equal(r, BC_REJECT_OUT_OF_RANGE);
    m = ma_valid(6);
    m.svl_m = 1990.0; /* SvL before EoA */
    assert_int_equal(ma(&m, &r), 1);
    assert_int_equal(r, BC_REJECT_OUT_OF_RANGE);
    /* an end of authority under the train (front 1990 m + 1 m over) */
    feed(0, 0, 1985.0, 10.0, 30);
    m = ma_valid(6);
    assert_int_equal(ma(&m, &r), 0); /* 2000 > 1990.8 + 1 */
    m = ma_valid(7);
    m.eoa_m = 1991.0;
    m.svl_m = 1995.0;
    assert_int_equal(ma(&m, &r), 1);
    assert_int_equal(r, BC_REJECT_IMPLAUSIBLE);
    const bc_input_stats *s = &L.stats[BC_INPUT_MOVEMENT_AUTHORITY];
    assert_int_equal(s->accepted, 2);
    assert_int_equal(s->rejected[BC_REJECT_COUNTER], 2);
    assert_int_equal(s->rejected[BC_REJECT_OUT_OF_RANGE], 4);
}

static void test_movement_authority_builds_the_track(void **state)
{
    (void)state;
    fresh();
    static bc_track cur, out;
    memset(&cur, 0, sizeof cur);
    bc_input_ma m = ma_valid(1);
    m.n_targets = 1;
    m.targets[0].kind = BC_TARGET_LOA;
    m.targets[0].location_m = 1500.0;
    m.targets[0].v_target_mps = 10.0;
    bc_input_meta meta = dds_meta(BC_SOURCE_DDS_MOVEMENT_AUTHORITY, 0, 0, 0);
    meta.counter_bits = 0;
    assert_int_equal(bc_latch_movement_authority(&L, &meta, &m, &cur, &out, NULL), 0);
    assert_int_equal(L.stats[BC_INPUT_MOVEMENT_AUTHORITY].accepted, 0); /* not yet applied */
    assert_false(bc_latch_ma_shortens(&cur, &out)); /* LOA 1500 m beyond the old end 0 m */
    assert_true(bc_latch_ma_shortens(&out, &cur));
    /* the caller found that the train cannot stop before it: kept out */
    assert_int_equal(bc_latch_movement_authority_done(&L, &meta, &m, false, NULL), 1);
    assert_int_equal(L.stats[BC_INPUT_MOVEMENT_AUTHORITY].rejected[BC_REJECT_IMPLAUSIBLE], 1);
    assert_false(L.have_ma_id);
    assert_int_equal(out.target.kind, BC_TARGET_LOA);
    assert_near(out.target.location_m, 1500.0, 0.0);
    assert_int_equal(out.level, 2);
    assert_int_equal(out.n_mrsp, 1);
    assert_int_equal(out.release.kind, BC_RELEASE_FIXED);
}

static void test_train_data_rules(void **state)
{
    (void)state;
    fresh();
    bc_input_train_data t = {.version = 3,
                             .model_source = 0,
                             .brake_position = BC_BRAKE_POSITION_FREIGHT_P,
                             .brake_percentage_pct = 150.0,
                             .length_m = 296.0,
                             .max_speed_mps = bc_kmh_to_mps(100.0),
                             .mass_kg = 7e5,
                             .n_vehicles = 21,
                             .strings_terminated = true};
    bc_input_meta m = dds_meta(BC_SOURCE_DDS_TRAIN_DATA, 0, 0, 0);
    m.counter_bits = 0;
    bc_reject_reason r;
    char why[200];
    assert_int_equal(bc_latch_train_data_check(&L, &m, &t, &r, why, sizeof why), 0);
    bc_latch_train_data_applied(&L, &t, 0);
    assert_int_equal(bc_latch_train_data_check(&L, &m, &t, &r, why, sizeof why), 1);
    assert_int_equal(r, BC_REJECT_COUNTER);
    assert_string_equal(why, "version 3, expected more than the applied version");
    t.version = 4;
    t.max_speed_mps = bc_kmh_to_mps(600.0);
    assert_int_equal(bc_latch_train_data_check(&L, &m, &t, &r, why, sizeof why), 1);
    assert_int_equal(r, BC_REJECT_OUT_OF_RANGE);
    t.max_speed_mps = 20.0;
    t.model_source = 5;
    assert_int_equal(bc_latch_train_data_check(&L, &m, &t, &r, why, sizeof why), 1);
    assert_int_equal(r, BC_REJECT_ENUM);
    t.model_source = 0;
    t.length_m = NAN;
    assert_int_equal(bc_latch_train_data_check(&L, &m, &t, &r, why, sizeof why), 1);
    assert_int_equal(r, BC_REJECT_NAN);
    t.length_m = 296.0;
    t.strings_terminated = false;
    assert_int_equal(bc_latch_train_data_check(&L, &m, &t, &r, why, sizeof why), 1);
    assert_int_equal(r, BC_REJECT_OUT_OF_RANGE);
    const bc_input_stats *s = &L.stats[BC_INPUT_TRAIN_DATA];
    assert_int_equal(s->accepted, 1);
    assert_int_equal(s->rejected[BC_REJECT_COUNTER] + s->rejected[BC_REJECT_OUT_OF_RANGE] +
                         s->rejected[BC_REJECT_ENUM] + s->rejected[BC_REJECT_NAN],
                     5);
}

static void test_stale_event_and_brake_pipe_age(void **state)
{
    (void)state;
    fresh();
    feed(0, 0, 0.0, 10.0, 5);
    bc_input_meta c = can_meta(BC_SOURCE_CAN_BRAKE, 80 * MS, 0);
    bc_input_brake b = {480.0, 0.0, BC_INPUT_VALID};
    assert_int_equal(bc_latch_brake(&L, &c, &b, NULL), 0);
    bc_onboard_inputs in;
    bc_latch_cycle_inputs(&L, 500 * MS, &in);
    assert_true(in.have_brake_pipe);
    assert_near(in.p_bp_kpa, 480.0, 0.0);
    bc_latch_cycle_inputs(&L, 600 * MS, &in); /* 520 ms after the last: stale */
    assert_false(in.have_brake_pipe);
    bc_latch_cycle_inputs(&L, 700 * MS, &in);
    assert_int_equal(sp()->rejected[BC_REJECT_STALE], 1); /* one event, not per cycle */
}

static void test_every_sample_counted_once_without_allocation(void **state)
{
    (void)state;
    fresh();
    long before = allocations;
    uint64_t handed = 0;
    for (uint32_t i = 0; i < 2000; i++) {
        int64_t t = (int64_t)i * 20 * MS;
        /* every 7th repeated, every 11th corrupt, every 13th NaN */
        uint32_t c = i % 7 == 3 ? i - 1 : i;
        bc_input_meta m = can_meta(BC_SOURCE_CAN_ODOMETRY, t, c);
        m.crc = i % 11 == 5 ? BC_CRC_BAD : BC_CRC_OK;
        bc_input_speed s = {i % 13 == 6 ? NAN : 10.0, 0.0, BC_INPUT_VALID};
        bc_latch_speed(&L, &m, &s, NULL);
        handed++;
        bc_onboard_inputs in;
        bc_latch_cycle_inputs(&L, t, &in);
    }
    assert_int_equal(allocations - before, 0);
    uint64_t sum = sp()->accepted;
    for (int r = 0; r < BC_REJECT_REASONS; r++)
        if (r != BC_REJECT_STALE)
            sum += sp()->rejected[r];
    assert_int_equal(sum, handed);
    assert_true(sp()->rejected[BC_REJECT_COUNTER] > 0);
    assert_true(sp()->rejected[BC_REJECT_CRC] > 0);
    assert_true(sp()->rejected[BC_REJECT_NAN] > 0);
}

static void test_names(void **state)
{
    (void)state;
    assert_string_equal(bc_reject_reason_name(BC_REJECT_IMPLAUSIBLE), "implausible");
    assert_string_equal(bc_reject_reason_name(BC_REJECT_ENUM), "enum");
    assert_string_equal(bc_reject_reason_name(BC_REJECT_REASONS), "?");
    assert_string_equal(bc_input_kind_name(BC_INPUT_CAN), "can");
    assert_string_equal(bc_safe_reason_name(BC_SAFE_ODOMETRY_IMPLAUSIBLE), "odometry_implausible");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_speed_bound_is_the_onboards),
        cmocka_unit_test(test_brake_pipe_range_on_every_path),
        cmocka_unit_test(test_crc_failure_is_corruption),
        cmocka_unit_test(test_counter_window_and_lost_frames),
        cmocka_unit_test(test_one_forged_counter_cannot_lock_out_the_sender),
        cmocka_unit_test(test_a_jump_resynchronises_after_a_confirmed_run),
        cmocka_unit_test(test_interleaved_replays_never_resynchronise),
        cmocka_unit_test(test_dds_window_allows_superseded_samples),
        cmocka_unit_test(test_source_time_freshness),
        cmocka_unit_test(test_receive_time_stepping_back),
        cmocka_unit_test(test_status_and_enumerations),
        cmocka_unit_test(test_absurd_locations),
        cmocka_unit_test(test_consistent_odometry_is_plausible),
        cmocka_unit_test(test_position_jump_is_implausible),
        cmocka_unit_test(test_speed_step_beyond_physical_acceleration),
        cmocka_unit_test(test_frozen_position_detected_within_bound),
        cmocka_unit_test(test_implausible_holds_until_standstill),
        cmocka_unit_test(test_movement_authority_rules),
        cmocka_unit_test(test_movement_authority_builds_the_track),
        cmocka_unit_test(test_train_data_rules),
        cmocka_unit_test(test_stale_event_and_brake_pipe_age),
        cmocka_unit_test(test_every_sample_counted_once_without_allocation),
        cmocka_unit_test(test_names),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
