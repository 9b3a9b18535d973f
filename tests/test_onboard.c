/* One onboard cycle (lib/etcs/onboard.c): a train running at constant
 * speed towards the EOA of the ERA case "Lambda PasInP 100%" passes its
 * Indication, Permitted, Warning and intervention limits where the ERA tool
 * puts them; stale and invalid inputs give the safe reaction; the steady
 * cycle allocates nothing. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include "bc_alloc_count.h"
#include "bc_assert.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "etcs/onboard.h"
#include "io/scenario.h"
#include "physics/units.h"

static bc_onboard *load(void)
{
    char err[512];
    bc_scenario sc;
    if (bc_scenario_read(BC_ETCS_REF_DIR "/lambda-pasinp-100.json", &sc, err, sizeof err) < 0)
        fail_msg("%s", err);
    bc_onboard *ob = malloc(sizeof *ob);
    assert_non_null(ob);
    assert_int_equal(bc_onboard_init(ob, &sc, NULL), 0);
    return ob;
}

static bc_scenario read_case(const char *name)
{
    char path[1024], err[512];
    bc_scenario sc;
    snprintf(path, sizeof path, "%s/%s.json", BC_ETCS_REF_DIR, name);
    if (bc_scenario_read(path, &sc, err, sizeof err) < 0)
        fail_msg("%s", err);
    return sc;
}

static bc_onboard *start(const bc_scenario *sc)
{
    bc_onboard *ob = malloc(sizeof *ob);
    assert_non_null(ob);
    assert_int_equal(bc_onboard_init(ob, sc, NULL), 0);
    return ob;
}

static bc_onboard_inputs at(double t_s, double front_m, double v_mps)
{
    bc_onboard_inputs in = {
        .t_s = t_s, .have_odometry = true, .odometry_t_s = t_s, .v_mps = v_mps, .front_m = front_m};
    return in;
}

/* Constant 150 km/h from 4000 m: the status rises Normal -> Indication ->
 * Overspeed -> Warning -> Intervention at the fronts 7000 m - X_m(150 km/h)
 * of the ERA tool's table (tests/data/etcs/lambda-pasinp-100.expected.csv:
 * I 2398.09, P 1784.76, W 1701.43, FLOI = EBI 1618.09 m), each within one
 * cycle of travel (150 km/h x 0.1 s = 4.17 m) plus the 0.25 m tolerance of
 * the reference comparison. */
static void constant_speed_approach_passes_each_limit_where_the_era_tool_puts_it(void **state)
{
    (void)state;
    bc_onboard *ob = load();
    const double v = bc_kmh_to_mps(150.0), dt = 0.1;
    const double expect_front[] = {7000.0 - 2398.09, 7000.0 - 1784.76, 7000.0 - 1701.43,
                                   7000.0 - 1618.09};
    const bc_sup_status expect_status[] = {BC_SUP_INDICATION, BC_SUP_OVERSPEED, BC_SUP_WARNING,
                                           BC_SUP_INTERVENTION};
    int next = 0;
    bc_sup_status prev = BC_SUP_NORMAL;
    for (int k = 0; k < 2000 && next < 4; k++) {
        double t = dt * k, front = 4000.0 + v * t;
        bc_onboard_inputs in = at(t, front, v);
        bc_onboard_output o;
        assert_int_equal(bc_onboard_cycle(ob, &in, &o), 0);
        assert_int_equal(o.safe_reason, BC_SAFE_NONE);
        if (k == 0) {
            assert_int_equal(o.status, BC_SUP_NORMAL);
            assert_int_equal(o.monitoring, BC_SUP_CSM);
            assert_true(o.curves_changed);
        }
        if (o.status != prev) {
            print_message("%s at front %.2f m\n", bc_sup_status_name(o.status), front);
            assert_int_equal(o.status, expect_status[next]);
            assert_true(front >= expect_front[next] - 0.25);
            assert_true(front <= expect_front[next] + v * dt + 0.25);
            if (o.status == BC_SUP_INDICATION)
                assert_int_equal(o.monitoring, BC_SUP_TSM);
            if (o.status == BC_SUP_INTERVENTION)
                assert_true(o.eb); /* no SB interface in this case: SB becomes EB */
            next++;
            prev = o.status;
        }
    }
    assert_int_equal(next, 4);
    free(ob);
}

/* docs/daemon.md: no valid odometry, or older than max_input_age_s, or
 * not a number: Intervention with the emergency brake commanded. */
static void stale_or_invalid_odometry_commands_the_emergency_brake(void **state)
{
    (void)state;
    bc_onboard *ob = load();
    bc_onboard_output o;
    bc_onboard_inputs in = at(1.0, 1000.0, 20.0);
    in.have_odometry = false;
    assert_int_equal(bc_onboard_cycle(ob, &in, &o), 0);
    assert_int_equal(o.safe_reason, BC_SAFE_SPEED_UNKNOWN);
    assert_true(o.eb);
    assert_int_equal(o.status, BC_SUP_INTERVENTION);
    in = at(2.0, 1000.0, 20.0);
    in.odometry_t_s = 1.4; /* 0.6 s old, limit 0.5 s */
    assert_int_equal(bc_onboard_cycle(ob, &in, &o), 0);
    assert_int_equal(o.safe_reason, BC_SAFE_SPEED_UNKNOWN);
    in = at(3.0, 1000.0, NAN);
    assert_int_equal(bc_onboard_cycle(ob, &in, &o), 0);
    assert_int_equal(o.safe_reason, BC_SAFE_INPUT_INVALID);
    assert_true(o.eb);
    /* good inputs again: normal supervision resumes */
    in = at(4.0, 1000.0, 20.0);
    assert_int_equal(bc_onboard_cycle(ob, &in, &o), 0);
    assert_int_equal(o.safe_reason, BC_SAFE_NONE);
    assert_int_equal(o.status, BC_SUP_NORMAL);
    assert_false(o.eb);
    free(ob);
}

static void steady_cycle_allocates_nothing(void **state)
{
    (void)state;
    bc_onboard *ob = load();
    bc_onboard_output o;
    bc_onboard_inputs in = at(0.0, 0.0, 30.0);
    assert_int_equal(bc_onboard_cycle(ob, &in, &o), 0);
    long before = allocations;
    for (int k = 1; k <= 1000; k++) {
        in = at(0.1 * k, 3.0 * k, 30.0);
        assert_int_equal(bc_onboard_cycle(ob, &in, &o), 0);
    }
    assert_int_equal(allocations - before, 0);
    free(ob);
}

/* New train data between cycles (bc_onboard_set_train, the daemon's
 * TrainData): the next cycle reports curves_changed and gives, bit for bit,
 * the limits an onboard started with that train gives; switching back restores
 * the first train's outputs. Exact equality: both run the same code on the
 * same inputs (docs/architecture.md determinism). */
static void new_train_data_apply_at_the_next_cycle_as_if_started_with_them(void **state)
{
    (void)state;
    bc_onboard *ob = load(), *ref100 = load(), *ref50 = load();
    bc_etcs_train t100 = ob->sc.train, t50 = ob->sc.train;
    t50.lambda.lambda_pct = 50.0;
    t50.length_m = 0.5 * t100.length_m;
    assert_int_equal(bc_onboard_set_train(ref50, &t50), 0);
    bc_onboard_output o, r;
    for (int k = 0; k < 60; k++) {
        bc_onboard_inputs in = at(0.1 * k, 4500.0 + 4.0 * k, 40.0);
        if (k == 20)
            assert_int_equal(bc_onboard_set_train(ob, &t50), 0);
        if (k == 40)
            assert_int_equal(bc_onboard_set_train(ob, &t100), 0);
        assert_int_equal(bc_onboard_cycle(ob, &in, &o), 0);
        bc_onboard *ref = k >= 20 && k < 40 ? ref50 : ref100;
        assert_int_equal(bc_onboard_cycle(ref100, &in, &r), 0);
        if (ref == ref50)
            assert_int_equal(bc_onboard_cycle(ref50, &in, &r), 0);
        else
            assert_int_equal(bc_onboard_cycle(ref50, &in, &(bc_onboard_output){0}), 0);
        assert_int_equal(o.safe_reason, BC_SAFE_NONE);
        if (k == 20 || k == 40)
            assert_true(o.curves_changed);
        assert_true(o.v_ebi_mps == r.v_ebi_mps);
        assert_true(o.v_permitted_mps == r.v_permitted_mps);
        assert_true(o.v_warning_mps == r.v_warning_mps);
        assert_true(o.v_sbi_mps == r.v_sbi_mps);
        /* the status is not compared: the supervision's state (its history)
         * is kept through a change of train, by design */
    }
    /* half the brake percentage brakes less: a lower permitted speed at the
     * same place (checked once, at the cycle both references share) */
    bc_onboard_inputs in = at(6.0, 4800.0, 40.0);
    assert_int_equal(bc_onboard_cycle(ref100, &in, &o), 0);
    assert_int_equal(bc_onboard_cycle(ref50, &in, &r), 0);
    assert_true(r.v_permitted_mps < o.v_permitted_mps);
    free(ob);
    free(ref100);
    free(ref50);
}

/* Applying new train data is a fixed-size copy: cycles that switch the
 * train every 10 cycles allocate nothing either. */
static void cycles_applying_train_data_allocate_nothing(void **state)
{
    (void)state;
    bc_onboard *ob = load();
    bc_etcs_train t[2] = {ob->sc.train, ob->sc.train};
    t[1].lambda.lambda_pct = 60.0;
    bc_onboard_output o;
    bc_onboard_inputs in = at(0.0, 0.0, 30.0);
    assert_int_equal(bc_onboard_cycle(ob, &in, &o), 0);
    long before = allocations;
    for (int k = 1; k <= 1000; k++) {
        if (k % 10 == 0)
            assert_int_equal(bc_onboard_set_train(ob, &t[(k / 10) % 2]), 0);
        in = at(0.1 * k, 3.0 * k, 30.0);
        assert_int_equal(bc_onboard_cycle(ob, &in, &o), 0);
        assert_int_equal(o.safe_reason, BC_SAFE_NONE);
    }
    assert_int_equal(allocations - before, 0);
    free(ob);
}

/* Same inputs, bit-identical outputs (docs/architecture.md invariants). */
static void cycles_are_deterministic(void **state)
{
    (void)state;
    bc_onboard *a = load(), *b = load();
    for (int k = 0; k < 300; k++) {
        bc_onboard_inputs in = at(0.1 * k, 4500.0 + 4.0 * k, 40.0 - 0.1 * k);
        bc_onboard_output oa, ob;
        assert_int_equal(bc_onboard_cycle(a, &in, &oa), 0);
        assert_int_equal(bc_onboard_cycle(b, &in, &ob), 0);
        assert_memory_equal(&oa, &ob, sizeof oa);
    }
    free(a);
    free(b);
}

/* docs/etcs.md 9, MRDT masking, on Lambda PasInP 100 % (3.3.0, V_delta0
 * inhibited, no SB, A_safe 0.826 m/s^2 flat) with the MRSP 160 km/h from 0
 * and 100 km/h from 5000 m and the EOA = SvL at X, at 105 km/h, over 0. By
 * hand (docs/etcs.md 6, 7, 2.3; cmt for the MRSP target: T_be 12.756 s, T_bs
 * 22.08 s, T_indication 0.8 x 22.08 = 17.664 s; cm0 for the EOA/SvL: T_be
 * 10.63 s, T_indication 14.72 s):
 *  - I of the 100 km/h target at 105 km/h: EBD -24.813 (it passes 5000 at
 *    107.5 km/h), + v (12.756 + 4 + 17.664): at 4020.897 m;
 *  - its P at its target speed (docs/etcs.md 7.8): 5000 + 72.704 - 27.778 x
 *    (12.756 + 4) = 4607.244 m;
 *  - the SvL's I at 100 km/h (docs/etcs.md 7.7 check value 1282.35 before X):
 *    X - 1282.351; at 105 km/h X - 1370.990.
 * X = 5800: the SvL's I at 100 km/h (4517.649) lies in rear of 4607.244,
 * so from 4020.897 on (its own I at 105 km/h is at 4429.010) the EOA/SvL
 * masks the MRSP target and is the MRDT; target distance min(X - destfront,
 * X - dmaxsafefront) (docs/etcs.md 9). X = 6500: not masked (5217.649 > 4607.244):
 * the MRSP target is the MRDT with target distance d_P(V_target) -
 * dmaxsafefront = 4607.244 - front (docs/etcs.md 9). Before 4020.897: CSM. */
typedef struct mask_case {
    const char *name;
    double x_m, front_m;
    int mrdt; /* index into the onboard's targets: 0 MRSP, 1 EOA/SvL */
    double v_target_kmh, target_distance_m;
} mask_case;

static void mrdt_masking_at_the_candidate_target_speed(void **state)
{
    (void)state;
    static const mask_case cases[] = {
        {"masked by the EOA/SvL", 5800.0, 4100.0, 1, 0.0, 1700.0},
        {"masked just beyond the MRSP target's I", 5800.0, 4021.0, 1, 0.0, 1779.0},
        {"not masked: EOA far", 6500.0, 4100.0, 0, 100.0, 4607.243823 - 4100.0},
        {"no I passed", 5800.0, 4020.0, -1, NAN, NAN},
    };
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        const mask_case *c = &cases[k];
        bc_scenario sc = read_case("lambda-pasinp-100");
        sc.track.n_mrsp = 2;
        sc.track.mrsp[1] = (bc_mrsp_elem){5000.0, bc_kmh_to_mps(100.0)};
        sc.track.target.eoa_m = sc.track.target.svl_m = c->x_m;
        bc_onboard *ob = start(&sc);
        bc_onboard_inputs in = at(0.0, c->front_m, bc_kmh_to_mps(105.0));
        bc_onboard_output o;
        assert_int_equal(bc_onboard_cycle(ob, &in, &o), 0);
        print_message("%s: monitoring %s, mrdt %d, target distance %.6f m\n", c->name,
                      bc_sup_monitoring_name(o.monitoring), o.mrdt, o.target_distance_m);
        assert_int_equal(o.safe_reason, BC_SAFE_NONE);
        assert_int_equal(o.n_targets, 2);
        assert_int_equal(o.mrdt, c->mrdt);
        if (c->mrdt < 0) {
            assert_int_equal(o.monitoring, BC_SUP_CSM);
            assert_true(isnan(o.target_distance_m));
        } else {
            assert_int_equal(o.monitoring, BC_SUP_TSM);
            assert_near(o.v_target_mps, bc_kmh_to_mps(c->v_target_kmh), 1e-12);
            assert_near(o.target_distance_m, c->target_distance_m, 1e-5);
        }
        free(ob);
    }
}

/* docs/etcs.md 9: the MRDT stays until it is removed. Passing the MRSP target
 * in front of it (160 -> 120 km/h at 3000 m) renumbers the onboard's
 * targets, but the EOA/SvL keeps its identity: same MRDT id, no Table 16
 * [3] (MRDT removed). At 110 km/h (Lambda PasInP 100 %, EOA 3800 m) the
 * SvL's I is 565.1 + 30.556 x (10.63 + 4 + 14.72) = 1461.9 m before the
 * EOA (hand, as above), passed at 2950 m. */
static void mrdt_keeps_its_identity_when_a_target_in_front_is_passed(void **state)
{
    (void)state;
    bc_scenario sc = read_case("lambda-pasinp-100");
    sc.track.n_mrsp = 2;
    sc.track.mrsp[1] = (bc_mrsp_elem){3000.0, bc_kmh_to_mps(120.0)};
    sc.track.target.eoa_m = sc.track.target.svl_m = 3800.0;
    bc_onboard *ob = start(&sc);
    bc_onboard_output o;
    bc_onboard_inputs in = at(0.0, 2950.0, bc_kmh_to_mps(110.0));
    assert_int_equal(bc_onboard_cycle(ob, &in, &o), 0);
    assert_int_equal(o.n_targets, 2);
    assert_int_equal(o.mrdt, 1);
    assert_true(ob->sup.has_mrdt);
    uint32_t id = ob->sup.mrdt_id;
    in = at(0.5, 3010.0, bc_kmh_to_mps(110.0));
    assert_int_equal(bc_onboard_cycle(ob, &in, &o), 0);
    assert_int_equal(o.n_targets, 1);
    assert_int_equal(o.mrdt, 0);
    assert_int_equal(o.monitoring, BC_SUP_TSM);
    assert_true(ob->sup.has_mrdt);
    assert_int_equal(ob->sup.mrdt_id, id);
    /* the same movement authority again keeps the ids; a new one (the EOA
     * and SvL 10 m further) brings new ids (docs/etcs.md 9, Table 16) */
    assert_int_equal(bc_onboard_set_track(ob, &sc.track), 0);
    in = at(1.0, 3020.0, bc_kmh_to_mps(110.0));
    assert_int_equal(bc_onboard_cycle(ob, &in, &o), 0);
    assert_true(ob->sup.has_mrdt);
    assert_int_equal(ob->sup.mrdt_id, id);
    bc_track tr = sc.track;
    tr.target.eoa_m = tr.target.svl_m = 3810.0;
    assert_int_equal(bc_onboard_set_track(ob, &tr), 0);
    in = at(1.5, 3030.0, bc_kmh_to_mps(110.0));
    assert_int_equal(bc_onboard_cycle(ob, &in, &o), 0);
    assert_true(ob->sup.has_mrdt);
    assert_true(ob->sup.mrdt_id != id);
    free(ob);
}

/* The SB interface case with SB feedback available (4.0.0, sb_command,
 * sb_feedback, Q_NVSBFBPERM). */
static bc_scenario feedback_case(void)
{
    bc_scenario sc = read_case("lambda-pasinp-sbinterface");
    sc.options.baseline = BC_BASELINE_4_0_0;
    sc.train.sb_feedback = true;
    sc.nv.q_nvsbfbperm = true;
    return sc;
}

static bc_onboard_inputs with_pipe(bc_onboard_inputs in, double p_kpa)
{
    in.have_brake_pipe = true;
    in.p_bp_kpa = p_kpa;
    return in;
}

/* A.3.10 in the cycle (docs/etcs.md 10), at a constant 100 km/h from 5000 m
 * towards the EOA at 7000 m, 0.1 s cycles. p0 = 500 kPa is found at t = 3 s
 * (stable for 3 s); p = 500 is FULL (factor 1: the cycle equals a twin
 * without pressure bit for bit). Once in TSM the pipe drops to 470 kPa:
 * factor (470 - 350)/(500 - 350) = 0.8 (hand), the limits move (the warning
 * speed, not locked, rises above the twin's), and the displayed permitted
 * speed and SBI speed are held at the previous cycle's (exactly) and never
 * rise while locked (the target distance to an EOA/SvL does not depend on
 * T_bs, so its lock is released at once: it is always below the held one).
 * Back at 500 kPa the factor is 1 again; the computed values, with the full
 * T_bs and 2 s of running since the lock, are below the held ones: every
 * value unlocks and the display equals the twin's again. */
static void feedback_locks_the_display_and_moves_the_limits(void **state)
{
    (void)state;
    bc_scenario sc = feedback_case();
    bc_onboard *ob = start(&sc), *twin = start(&sc);
    const double v = bc_kmh_to_mps(100.0);
    bc_onboard_output o, t, prev = {0};
    int k_tsm = -1, k_lock = -1, k_unlock = -1;
    for (int k = 0; k < 700 && k_unlock < 0; k++) {
        double time = 0.1 * k;
        bc_onboard_inputs in = at(time, 5000.0 + v * time, v);
        double p = k_tsm >= 0 && k >= k_tsm + 5 && k < k_tsm + 25 ? 470.0 : 500.0;
        bc_onboard_inputs in_p = with_pipe(in, p);
        assert_int_equal(bc_onboard_cycle(ob, &in_p, &o), 0);
        assert_int_equal(bc_onboard_cycle(twin, &in, &t), 0);
        assert_int_equal(o.safe_reason, BC_SAFE_NONE);
        if (k_tsm < 0 && o.monitoring == BC_SUP_TSM)
            k_tsm = k;
        if (p == 500.0 && k_lock < 0) {
            assert_near(o.t_bs_factor, 1.0, 0.0);
            assert_false(o.display_locked);
            assert_true(o.v_permitted_mps == t.v_permitted_mps);
            assert_true(o.v_sbi_mps == t.v_sbi_mps);
            assert_true(o.v_warning_mps == t.v_warning_mps);
        }
        if (p == 470.0) {
            assert_near(o.t_bs_factor, 0.8, 1e-12);
            assert_true(o.v_warning_mps > t.v_warning_mps);
            if (k_lock < 0) {
                k_lock = k;
                assert_true(o.display_locked);
                assert_true(o.v_permitted_mps == prev.v_permitted_mps);
                assert_true(o.v_sbi_mps == prev.v_sbi_mps);
                /* the EOA/SvL's target distance does not depend on T_bs
                 * (docs/etcs.md 9): it falls below the held value at once and
                 * unlocks in the same cycle */
                assert_true(o.target_distance_m == t.target_distance_m);
            }
        }
        if (k_lock >= 0 && o.display_locked) {
            assert_true(o.v_permitted_mps <= prev.v_permitted_mps);
            assert_true(o.v_sbi_mps <= prev.v_sbi_mps);
            assert_true(o.target_distance_m <= prev.target_distance_m);
        }
        if (k_lock >= 0 && p == 500.0 && !o.display_locked) {
            k_unlock = k;
            assert_true(o.v_permitted_mps == t.v_permitted_mps);
            assert_true(o.v_sbi_mps == t.v_sbi_mps);
            assert_true(o.target_distance_m == t.target_distance_m);
        }
        prev = o;
    }
    print_message("TSM at cycle %d, locked at %d, unlocked at %d\n", k_tsm, k_lock, k_unlock);
    assert_true(k_tsm > 30);
    assert_true(k_lock == k_tsm + 5);
    assert_true(k_unlock >= k_tsm + 25);
    free(ob);
    free(twin);
}

/* With the feedback acting (the pipe between 440 and 500 kPa, TSM) the
 * cycle still allocates nothing. */
static void feedback_cycles_allocate_nothing(void **state)
{
    (void)state;
    bc_scenario sc = feedback_case();
    bc_onboard *ob = start(&sc);
    const double v = bc_kmh_to_mps(100.0);
    bc_onboard_output o;
    bc_onboard_inputs in0 = with_pipe(at(0.0, 5000.0, v), 500.0);
    assert_int_equal(bc_onboard_cycle(ob, &in0, &o), 0);
    long before = allocations;
    for (int k = 1; k <= 600; k++) {
        double time = 0.1 * k;
        double p = k < 300 ? 500.0 : 450.0 + (double)(k % 50);
        bc_onboard_inputs in = with_pipe(at(time, 5000.0 + v * time, v), p);
        assert_int_equal(bc_onboard_cycle(ob, &in, &o), 0);
        assert_int_equal(o.safe_reason, BC_SAFE_NONE);
    }
    assert_int_equal(allocations - before, 0);
    assert_true(o.t_bs_factor < 1.0);
    free(ob);
}

/* docs/etcs.md 9, train trip condition on Lambda PasInP 100 % (EOA 7000 m,
 * antenna offset 5 m): level 1 when the min safe antenna position
 * front - under - 5 passes the EOA, level 2 when front - under does; an
 * LOA (40 km/h at 7000 m) likewise. Locations by hand from those sums
 * (0.1 m either side). */
typedef struct trip_case {
    const char *name;
    int level;
    bool loa;
    double under_m, front_m;
    bool trip;
} trip_case;

static void train_trip_condition_by_level(void **state)
{
    (void)state;
    static const trip_case cases[] = {
        {"level 1, antenna short of the EOA", 1, false, 0.0, 7004.9, false},
        {"level 1, antenna beyond the EOA", 1, false, 0.0, 7005.1, true},
        {"level 1, under 3 m", 1, false, 3.0, 7008.1, true},
        {"level 1, under 3 m, short", 1, false, 3.0, 7007.9, false},
        {"level 2, min safe front short", 2, false, 2.0, 7001.9, false},
        {"level 2, min safe front beyond", 2, false, 2.0, 7002.1, true},
        {"level 2, LOA", 2, true, 0.0, 7000.1, true},
        {"level 2, LOA, short", 2, true, 1.0, 7000.9, false},
    };
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        const trip_case *c = &cases[k];
        bc_scenario sc = read_case("lambda-pasinp-100");
        sc.track.level = c->level;
        if (c->loa) {
            sc.track.target.kind = BC_TARGET_LOA;
            sc.track.target.location_m = 7000.0;
            sc.track.target.speed_mps = bc_kmh_to_mps(40.0);
            sc.track.release.kind = BC_RELEASE_NONE;
        }
        bc_onboard *ob = start(&sc);
        bc_onboard_inputs in = at(0.0, c->front_m, bc_kmh_to_mps(20.0));
        in.under_m = c->under_m;
        bc_onboard_output o;
        assert_int_equal(bc_onboard_cycle(ob, &in, &o), 0);
        print_message("%s: trip %d\n", c->name, o.trip);
        assert_int_equal(o.trip, c->trip);
        if (c->trip) {
            assert_true(o.eb && o.tco && !o.sb);
            assert_int_equal(o.status, BC_SUP_INTERVENTION);
        }
        free(ob);
    }
}

/* The trip status (docs/etcs.md 9) holds the emergency brake until standstill
 * and acknowledgement: an acknowledgement while moving, or standstill
 * without one, does not end it; stale odometry keeps it; once ended it is
 * not set again while the condition still holds (an event), but a new
 * movement authority that moves the EOA ahead and is passed again trips
 * again. Level 2, under 0, EOA 7000 m. */
static void train_trip_lasts_until_standstill_and_acknowledgement(void **state)
{
    (void)state;
    bc_scenario sc = read_case("lambda-pasinp-100");
    sc.track.level = 2;
    bc_onboard *ob = start(&sc);
    bc_onboard_output o;
    bc_onboard_inputs in = at(0.0, 6990.0, 5.0); /* 18 km/h: below the 30 km/h release speed */
    assert_int_equal(bc_onboard_cycle(ob, &in, &o), 0);
    assert_false(o.trip);
    assert_false(o.eb);
    in = at(0.1, 7000.5, 5.0);
    assert_int_equal(bc_onboard_cycle(ob, &in, &o), 0);
    assert_true(o.trip && o.eb);
    in = at(0.2, 7001.0, 5.0);
    in.trip_acknowledged = true; /* moving: ignored */
    assert_int_equal(bc_onboard_cycle(ob, &in, &o), 0);
    assert_true(o.trip);
    in = at(0.3, 7001.5, 0.0); /* standstill, no acknowledgement */
    assert_int_equal(bc_onboard_cycle(ob, &in, &o), 0);
    assert_true(o.trip);
    in = at(0.4, 7001.5, 0.0);
    in.have_odometry = false; /* safe reaction: the status is kept */
    assert_int_equal(bc_onboard_cycle(ob, &in, &o), 0);
    assert_true(o.trip && o.eb);
    in = at(0.5, 7001.5, 0.0);
    in.trip_acknowledged = true;
    assert_int_equal(bc_onboard_cycle(ob, &in, &o), 0);
    assert_false(o.trip);
    in = at(0.6, 7001.5, 0.0);
    assert_int_equal(bc_onboard_cycle(ob, &in, &o), 0);
    assert_false(o.trip);
    assert_int_equal(o.safe_reason, BC_SAFE_NO_AUTHORITY); /* still beyond the EOA */
    /* a new MA to 9000 m: supervised normally, then passed: trip again */
    bc_track tr = sc.track;
    tr.target.eoa_m = tr.target.svl_m = 9000.0;
    assert_int_equal(bc_onboard_set_track(ob, &tr), 0);
    in = at(0.7, 7002.0, 5.0);
    assert_int_equal(bc_onboard_cycle(ob, &in, &o), 0);
    assert_false(o.trip);
    assert_false(o.eb);
    assert_int_equal(o.safe_reason, BC_SAFE_NONE);
    in = at(0.8, 9000.1, 5.0);
    assert_int_equal(bc_onboard_cycle(ob, &in, &o), 0);
    assert_true(o.trip && o.eb);
    free(ob);
}

/* A trip restored after a restart (bc_onboard_restore_trip) holds the EB
 * with a movement authority whose trip condition does not hold (EOA 7000 m,
 * the front at 6000 m), also at standstill, until standstill with the
 * acknowledgement; then the cycle supervises normally. */
static void restored_trip_lasts_until_standstill_and_acknowledgement(void **state)
{
    (void)state;
    bc_scenario sc = read_case("lambda-pasinp-100");
    sc.track.level = 2;
    bc_onboard *ob = start(&sc);
    assert_int_equal(bc_onboard_restore_trip(ob), 0);
    assert_int_equal(bc_onboard_restore_trip(NULL), -EINVAL);
    bc_onboard_output o;
    bc_onboard_inputs in = at(0.0, 6000.0, 5.0);
    in.trip_acknowledged = true; /* moving: ignored */
    assert_int_equal(bc_onboard_cycle(ob, &in, &o), 0);
    assert_true(o.trip && o.eb);
    assert_int_equal(o.status, BC_SUP_INTERVENTION);
    in = at(0.1, 6000.0, 0.0); /* standstill, no acknowledgement */
    assert_int_equal(bc_onboard_cycle(ob, &in, &o), 0);
    assert_true(o.trip && o.eb);
    in = at(0.2, 6000.0, 0.0);
    in.trip_acknowledged = true;
    assert_int_equal(bc_onboard_cycle(ob, &in, &o), 0);
    assert_false(o.trip);
    assert_false(o.eb);
    assert_int_equal(o.safe_reason, BC_SAFE_NONE);
    free(ob);
}

/* SUBSET-026 3.8.6 co-operative shortening: a shortened end of authority is
 * acceptable while the front is short of its EBI at the current speed. The
 * boundary is the library's own EBI (bc_target_limits of the new target):
 * found by bisection to 1 m, then checked on both sides, and it must lie
 * between the EoA itself and the distance the train runs in 60 s. */
static void shortened_ma_is_acceptable_only_before_its_ebi(void **state)
{
    (void)state;
    bc_onboard *ob = load();
    const double v = bc_kmh_to_mps(80.0);
    bc_track t = ob->sc.track;
    t.target = (bc_target){BC_TARGET_EOA_SVL, 3000.0, 3050.0, 3000.0, 0.0};
    assert_int_equal(bc_onboard_can_stop_before(ob, &t, 0.0, 1.0, 1.0, v, 0.0), 1);
    assert_int_equal(bc_onboard_can_stop_before(ob, &t, 2999.0, 1.0, 1.0, v, 0.0), 0);
    double lo = 0.0, hi = 2999.0;
    while (hi - lo > 1.0) {
        double mid = 0.5 * (lo + hi);
        if (bc_onboard_can_stop_before(ob, &t, mid, 1.0, 1.0, v, 0.0) == 1)
            lo = mid;
        else
            hi = mid;
    }
    assert_true(3000.0 - hi > 0.0 && 3000.0 - hi < 60.0 * v);
    assert_int_equal(bc_onboard_can_stop_before(ob, &t, lo, 1.0, 1.0, v, 0.0), 1);
    assert_int_equal(bc_onboard_can_stop_before(ob, &t, hi + 1.0, 1.0, 1.0, v, 0.0), 0);
    /* slower, the same front can stop */
    assert_int_equal(bc_onboard_can_stop_before(ob, &t, hi + 1.0, 1.0, 1.0, v / 2.0, 0.0), 1);
    free(ob);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(constant_speed_approach_passes_each_limit_where_the_era_tool_puts_it),
        cmocka_unit_test(stale_or_invalid_odometry_commands_the_emergency_brake),
        cmocka_unit_test(steady_cycle_allocates_nothing),
        cmocka_unit_test(shortened_ma_is_acceptable_only_before_its_ebi),
        cmocka_unit_test(cycles_are_deterministic),
        cmocka_unit_test(new_train_data_apply_at_the_next_cycle_as_if_started_with_them),
        cmocka_unit_test(cycles_applying_train_data_allocate_nothing),
        cmocka_unit_test(mrdt_masking_at_the_candidate_target_speed),
        cmocka_unit_test(mrdt_keeps_its_identity_when_a_target_in_front_is_passed),
        cmocka_unit_test(feedback_locks_the_display_and_moves_the_limits),
        cmocka_unit_test(feedback_cycles_allocate_nothing),
        cmocka_unit_test(train_trip_condition_by_level),
        cmocka_unit_test(train_trip_lasts_until_standstill_and_acknowledgement),
        cmocka_unit_test(restored_trip_lasts_until_standstill_and_acknowledgement),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
