/* Supervision limits, release speed and existence rules
 * (lib/etcs/limits.c; docs/etcs.md 7, 8; docs/scenario.md 8). Expected values: the
 * worked example of docs/etcs.md 7.7 and the check values of docs/etcs.md 13 (ERA
 * tool v3.0, rounded to 0.01 m: tolerance 0.006 m for the lambda case whose
 * integration the example states exactly, 0.03 m for the gamma case per the
 * reference README), the reference CSVs, and hand calculations given in the
 * comments. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include "bc_assert.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "etcs/limits.h"
#include "etcs/margins.h"
#include "io/scenario.h"
#include "physics/units.h"

#define KMH(v) bc_kmh_to_mps(v)
#define ERA_LAMBDA_M 0.006 /* docs/etcs.md 7.7 figures, 0.01 m rounding */
#define ERA_GAMMA_M 0.03   /* reference README: exact arcs within 0.03 m */

static bc_scenario *load_case(const char *name)
{
    char path[1024], err[512];
    snprintf(path, sizeof path, "%s/%s.json", BC_ETCS_REF_DIR, name);
    bc_scenario *sc = malloc(sizeof *sc);
    assert_non_null(sc);
    if (bc_scenario_read(path, sc, err, sizeof err) < 0)
        fail_msg("%s", err);
    return sc;
}

static bc_limits_prep *prepare(const bc_scenario *sc, double v_max_kmh, double a_max)
{
    bc_limits_prep *p = malloc(sizeof *p);
    assert_non_null(p);
    bc_etcs_diag diag = {{0}, {0}};
    int rc = bc_limits_prepare(p, sc, KMH(v_max_kmh), a_max, &diag);
    if (rc < 0)
        fail_msg("bc_limits_prepare: %d %s: %s", rc, diag.path, diag.reason);
    return p;
}

static bc_limits_row row_at(const bc_limits_prep *p, double v_kmh, double a)
{
    bc_limits_row r;
    assert_int_equal(bc_limits_eval(p, KMH(v_kmh), a, &r), 0);
    return r;
}

/* docs/etcs.md 7.7 worked example, Lambda PasInP 100 % at 100 km/h (3.3.0):
 * EBD 467.07; T_be 10.63 s, no SB command: T_bs1 = T_bs2 = 0;
 * EBI = SBI2 = FLOI = 762.35; W 817.91; P 873.46; T_indication = 14.72 s;
 * I 1282.35. */
static void worked_example_lambda_pasinp_100(void **state)
{
    (void)state;
    bc_scenario *sc = load_case("lambda-pasinp-100");
    bc_limits_prep *p = prepare(sc, 200, 0);
    bc_limits_row r = row_at(p, 100, 0);
    assert_near(r.ebd_m, 467.07, ERA_LAMBDA_M);
    assert_near(r.t_be_s, 10.63, 1e-12);
    assert_near(r.t_bs_s, 18.4, 1e-12);
    assert_near(r.t_bs1_s, 0.0, 0.0);
    assert_near(r.t_bs2_s, 0.0, 0.0);
    assert_near(r.v_delta0_mps, 0.0, 0.0); /* Q_NVINHSMICPERM */
    assert_near(r.ebi_m, 762.35, ERA_LAMBDA_M);
    assert_near(r.sbi2_m, 762.35, ERA_LAMBDA_M);
    assert_near(r.floi_m, 762.35, ERA_LAMBDA_M);
    assert_near(r.sbi1_m, 467.07, ERA_LAMBDA_M);
    assert_near(r.w_m, 817.91, ERA_LAMBDA_M);
    assert_near(r.p_m, 873.46, ERA_LAMBDA_M);
    assert_near(r.t_indication_s, 14.72, 1e-12);
    assert_near(r.i_m, 1282.35, ERA_LAMBDA_M);
    assert_near(r.a_safe_mps2, 0.826, 1e-12);
    /* RSM start = FLOI(30 km/h) = EBI(30) = 130.62 (docs/etcs.md 13) */
    assert_true(p->has_release);
    assert_near(bc_mps_to_kmh(p->v_release_mps), 30.0, 1e-9);
    assert_near(p->d_rsm_m, 130.62, ERA_LAMBDA_M);
    free(p);
    free(sc);
}

/* docs/etcs.md 7.7: in 4.0.0 T_indication gains T_driver: I = 873.46 +
 * 27.778 * 18.72 = 1393.46 m; everything else unchanged. */
static void baseline_4_0_0_indication_adds_t_driver(void **state)
{
    (void)state;
    bc_scenario *sc = load_case("lambda-pasinp-100");
    sc->options.baseline = BC_BASELINE_4_0_0;
    bc_limits_prep *p = prepare(sc, 200, 0);
    bc_limits_row r = row_at(p, 100, 0);
    assert_near(r.t_indication_s, 14.72 + 4.0, 1e-12);
    assert_near(r.i_m, 1393.46, ERA_LAMBDA_M);
    assert_near(r.p_m, 873.46, ERA_LAMBDA_M);
    /* with SB feedback available: 5 s + T_driver */
    sc->train.sb_feedback = true;
    sc->nv.q_nvsbfbperm = true;
    free(p);
    p = prepare(sc, 200, 0);
    r = row_at(p, 100, 0);
    assert_near(r.t_indication_s, 9.0, 1e-12);
    free(p);
    free(sc);
}

/* docs/etcs.md 13, Gamma FrInP (ERA tool v3.0). */
static void gamma_frinp_check_values(void **state)
{
    (void)state;
    bc_scenario *sc = load_case("gamma-frinp");
    bc_limits_prep *p = prepare(sc, 200, 0);
    bc_limits_row r = row_at(p, 30, 0);
    assert_near(r.ebd_m, 35.40, ERA_GAMMA_M);
    assert_near(r.ebi_m, 56.24, ERA_GAMMA_M);
    assert_near(p->d_rsm_m, 56.24, ERA_GAMMA_M);
    assert_near(r.a_safe_mps2, 0.9808, 5e-5);
    r = row_at(p, 100, 0);
    assert_near(r.ebd_m, 393.37, ERA_GAMMA_M);
    assert_near(r.ebi_m, 462.81, ERA_GAMMA_M);
    assert_near(r.i_m, 712.81, ERA_GAMMA_M);
    r = row_at(p, 115, 0);
    assert_near(r.a_safe_mps2, 0.9904, 5e-5);
    r = row_at(p, 160, 0);
    assert_near(r.a_safe_mps2, 1.0171, 5e-5);
    assert_near(r.ebd_m, 1002.07, ERA_GAMMA_M);
    assert_near(r.ebi_m, 1113.18, ERA_GAMMA_M);
    assert_near(r.i_m, 1513.18, ERA_GAMMA_M);
    free(p);
    free(sc);
}

/* docs/scenario.md 8.2 and docs/etcs.md 12 items 9-10: nothing below the release
 * speed, SBI1 inside the RSM area does not exist, ceilings at 171.25 (EBI),
 * 167.75 (SBI, FLOI), 165 (W), 160 (P, I) for V_MRSP = 160 km/h. */
static void existence_rules_follow_release_and_ceilings(void **state)
{
    (void)state;
    bc_scenario *sc = load_case("lambda-pasinp-100");
    bc_limits_prep *p = prepare(sc, 200, 0);
    bc_limits_row r = row_at(p, 29.9, 0);
    assert_true(isnan(r.ebi_m) && isnan(r.floi_m) && isnan(r.p_m) && isnan(r.i_m));
    assert_true(!(isnan(r.ebd_m) || isnan(r.sbd_m)));
    r = row_at(p, 30, 0);
    assert_true(isnan(r.sbi1_m)); /* 42.04 < RSM start 130.62 */
    assert_true(!(isnan(r.sbi2_m) || isnan(r.ebi_m) || isnan(r.i_m)));
    r = row_at(p, 50, 0); /* SBI1* = 116.77 < 130.62 */
    assert_true(isnan(r.sbi1_m));
    r = row_at(p, 55, 0);
    assert_near(r.sbi1_m, 141.29, ERA_LAMBDA_M);
    r = row_at(p, 160, 0);
    assert_true(!(isnan(r.p_m) || isnan(r.i_m)));
    r = row_at(p, 160.001, 0);
    assert_true(isnan(r.p_m) && isnan(r.i_m));
    assert_true(!(isnan(r.w_m)));
    r = row_at(p, 165, 0);
    assert_true(!(isnan(r.w_m)));
    r = row_at(p, 165.01, 0);
    assert_true(isnan(r.w_m));
    assert_true(!(isnan(r.floi_m)));
    r = row_at(p, 167.75, 0);
    assert_true(!(isnan(r.floi_m) || isnan(r.sbi2_m)));
    r = row_at(p, 167.76, 0);
    assert_true(isnan(r.floi_m) && isnan(r.sbi2_m) && isnan(r.sbi1_m));
    r = row_at(p, 171.25, 0);
    assert_true(!(isnan(r.ebi_m)));
    r = row_at(p, 171.26, 0);
    assert_true(isnan(r.ebi_m));
    free(p);
    free(sc);
}

/* docs/etcs.md 7.4 with SB command (Passenger P 600 m: T_bs = 15.6 s): SBI2 =
 * EBI + v T_bs; the EBI is clipped to the RSM start 243.21 (reference CSV
 * lambda-pasinp-sbinterface, 35 km/h). */
static void sb_command_splits_sbi_and_clips_ebi(void **state)
{
    (void)state;
    bc_scenario *sc = load_case("lambda-pasinp-sbinterface");
    bc_limits_prep *p = prepare(sc, 200, 0);
    bc_limits_row r = row_at(p, 35, 0);
    assert_near(r.t_bs1_s, 15.6, 1e-12);
    assert_near(r.t_bs2_s, 15.6, 1e-12);
    assert_near(r.sbi2_star_m - r.ebi_star_m, KMH(35) * 15.6, 1e-9);
    assert_near(r.ebi_m, 243.21, ERA_GAMMA_M);
    assert_near(r.ebi_star_m, 58.58 + KMH(35) * 8.42, ERA_GAMMA_M);
    assert_near(r.t_indication_s, 0.8 * 15.6, 1e-12);
    free(p);
    free(sc);
}

/* docs/etcs.md 7.2: T_traction = T_traction_cut_off without TCO interface,
 * max(T_tco - (T_warning + T_bs2), 0) with it; T_berem = T_be - T_traction;
 * A_est: V_delta1 = A_est1 T_traction, V_delta2 = min(A, 0.4) T_berem. */
static void traction_cut_off_and_a_est_terms(void **state)
{
    (void)state;
    bc_scenario *sc = load_case("lambda-pasinp-tractcutoff-2");
    bc_limits_prep *p = prepare(sc, 200, 1.0);
    bc_limits_row r = row_at(p, 80, 0);
    assert_near(r.t_traction_s, 2.0, 1e-12);
    assert_near(r.t_berem_s, 8.42 - 2.0, 1e-12);
    r = row_at(p, 80, 0.5);
    assert_near(r.v_delta1_mps, 1.0, 1e-12);
    assert_near(r.v_delta2_mps, 0.4 * 6.42, 1e-12);
    double v = KMH(80);
    assert_near(r.v_bec_mps, v + 1.0 + 0.4 * 6.42, 1e-12);
    assert_near(r.d_bec_m, (v + 0.5) * 2.0 + (v + 1.0 + 0.2 * 6.42) * 6.42, 1e-9);
    free(p);
    sc->train.tco_interface = true;
    p = prepare(sc, 200, 0);
    r = row_at(p, 80, 0);
    assert_near(r.t_traction_s, 0.0, 0.0); /* 2 - (2 + 0) */
    assert_near(r.t_berem_s, 8.42, 1e-12);
    free(p);
    free(sc);
}

/* docs/etcs.md 7.1: without inhibition V_delta0 = f41(V) (3.489 km/h at 100). */
static void speed_inaccuracy_moves_ebi(void **state)
{
    (void)state;
    bc_scenario *sc = load_case("lambda-pasinp-100");
    sc->nv.q_nvinhsmicperm = false;
    bc_limits_prep *p = prepare(sc, 200, 0);
    bc_limits_row r = row_at(p, 100, 0);
    assert_near(bc_mps_to_kmh(r.v_delta0_mps), 3.4893617, 1e-6);
    assert_near(r.v_bec_mps, KMH(100) + r.v_delta0_mps, 1e-12);
    /* flat, below V_lim: EBI = (v + Vd0)^2 / (2 * 0.826) + (v + Vd0) T_be */
    double vb = KMH(100) + r.v_delta0_mps;
    assert_near(r.ebi_m, vb * vb / (2 * 0.826) + vb * 10.63, 1e-9);
    /* the RSM start uses V_delta0 = f41(30) = 2 km/h */
    bc_limits_row rs = row_at(p, 30, 0);
    assert_true(p->d_rsm_m > 130.62);
    assert_near(rs.ebi_m, p->d_rsm_m, 1e-9);
    free(p);
    free(sc);
}

/* docs/etcs.md 8 / docs/scenario.md 8.1: a release speed above the lowest MRSP
 * between the RSM start (minus over) and the EOA is lowered to it; the
 * national value V_NVREL. */
static void release_speed_lowered_and_national(void **state)
{
    (void)state;
    bc_scenario *sc = load_case("lambda-pasinp-100");
    sc->track.n_mrsp = 2;
    sc->track.mrsp[1].from_m = 6950.0;
    sc->track.mrsp[1].speed_mps = KMH(25);
    bc_limits_prep *p = prepare(sc, 200, 0);
    assert_near(bc_mps_to_kmh(p->v_release_unlowered_mps), 30.0, 1e-9);
    assert_near(bc_mps_to_kmh(p->v_release_mps), 25.0, 1e-9);
    /* d_RSM = EBD(25) + v T_be = 29.19 + 6.944 * 10.63 (reference CSV) */
    assert_near(p->d_rsm_m, 29.19 + KMH(25) * 10.63, ERA_LAMBDA_M);
    free(p);
    sc->track.n_mrsp = 1;
    sc->track.release.kind = BC_RELEASE_NATIONAL;
    p = prepare(sc, 200, 0);
    assert_near(bc_mps_to_kmh(p->v_release_mps), 40.0, 1e-9);
    assert_near(p->d_rsm_m, 192.84, ERA_LAMBDA_M); /* EBI(40), reference CSV */
    free(p);
    free(sc);
}

/* docs/etcs.md 8: the on-board release speed satisfies V = V_EBD(x) - V_delta0
 * within 1 km/h with x = d_tripEOA + alpha T41 (V + V_delta0) + D_bec <= SvL.
 * Level 1, antenna 5 m, LRBG at 0 with Q_LOCACC 12 m, EOA 7000, SvL 7200,
 * inhibited V_delta0: d_tripEOA = 7000 + 5 + (24 + 10 + 700) = 7739 > SvL:
 * no release speed; with the LRBG at 6900 (d_trip = 7005 + 44 = 7049) one
 * exists. */
static void onboard_release_speed_is_the_fixed_point(void **state)
{
    (void)state;
    bc_scenario *sc = load_case("lambda-pasinp-100");
    sc->track.target.svl_m = 7200.0;
    sc->track.release.kind = BC_RELEASE_ONBOARD;
    sc->track.release.t41_s = 1.0;
    sc->track.lrbg_location_m = 0.0;
    sc->track.lrbg_q_locacc_m = 12.0;
    bc_limits_prep *p = prepare(sc, 200, 0);
    assert_true(!(p->has_release));
    free(p);
    sc->track.lrbg_location_m = 6900.0;
    p = prepare(sc, 200, 0);
    assert_true(p->has_release);
    double v = p->v_release_mps;
    double x = 7049.0 + 1.0 * v + v * 10.63, v_ebd;
    assert_true(x <= 7200.0);
    assert_int_equal(bc_curve_speed(&p->ebd, x, &v_ebd), 0);
    assert_true(v <= v_ebd + 1e-9 && fabs(v - v_ebd) <= KMH(1.0));
    /* closed form on flat track: v^2 = 2 A (SvL - 7049 - v (1 + T_be)) */
    double a = 0.826, k = 1.0 + 10.63;
    double v_exact = -a * k + sqrt(a * a * k * k + 2.0 * a * (7200.0 - 7049.0));
    assert_near(v, v_exact, 1e-6);
    free(p);
    free(sc);
}

/* docs/scenario.md 8.2 for an LOA (40 km/h at 7000 m, cmt build-up times): EBI
 * only above 47.5, FLOI above 45.5, W above 44, P / I above 40 km/h; the
 * EBD passes R at 47.5 km/h. */
static void loa_limits_exist_above_target_margins(void **state)
{
    (void)state;
    bc_scenario *sc = load_case("lambda-pasinp-100");
    sc->track.target.kind = BC_TARGET_LOA;
    sc->track.target.location_m = 7000.0;
    sc->track.target.speed_mps = KMH(40);
    sc->track.release.kind = BC_RELEASE_NONE;
    bc_limits_prep *p = prepare(sc, 200, 0);
    assert_near(p->ctx.comb[0].t_be_s, 12.756, 1e-9); /* cmt, docs/etcs.md 2.3 */
    bc_limits_row r = row_at(p, 47.5, 0);
    assert_near(r.ebd_m, 0.0, 1e-9);
    assert_true(isnan(r.ebi_m));
    assert_true(!(isnan(r.floi_m) || isnan(r.w_m) || isnan(r.p_m)));
    assert_true(isnan(r.sbi1_m) && isnan(r.sbd_m));
    r = row_at(p, 45.5, 0);
    assert_true(isnan(r.floi_m));
    assert_true(!(isnan(r.w_m)));
    r = row_at(p, 44, 0);
    assert_true(isnan(r.w_m));
    assert_true(!(isnan(r.p_m)));
    r = row_at(p, 40, 0);
    assert_true(isnan(r.p_m) && isnan(r.i_m));
    assert_near(r.ebd_m, -(KMH(47.5) * KMH(47.5) - KMH(40) * KMH(40)) / (2 * 0.826), 1e-9);
    r = row_at(p, 39, 0);
    assert_true(isnan(r.ebd_m));
    r = row_at(p, 60, 0);
    assert_true(!(isnan(r.ebi_m)));
    assert_near(r.floi_m, r.sbi2_m, 0.0);
    free(p);
    free(sc);
}

/* docs/etcs.md 7.6: with Q_NVGUIPERM the GUI (foot at the EOA, A_normal_service
 * 0.3 m/s^2, flat) moves P in rear: P = max(FLOI + v T_driver, GUI). */
static void guidance_curve_moves_p(void **state)
{
    (void)state;
    bc_scenario *sc = load_case("lambda-pasinp-100");
    sc->nv.q_nvguiperm = true;
    bc_normal_service *ns = &sc->train.normal_service;
    memset(ns, 0, sizeof *ns);
    ns->present = true;
    ns->a_mps2.n = ns->kn_plus.n = ns->kn_minus.n = 1;
    ns->a_mps2.value[0] = 0.3;
    bc_limits_prep *p = prepare(sc, 200, 0);
    bc_limits_row r = row_at(p, 100, 0);
    double gui = KMH(100) * KMH(100) / 0.6;
    assert_near(r.gui_m, gui, 1e-9);
    assert_near(r.p_m, gui, 1e-9);
    assert_near(r.i_m, gui + KMH(100) * 14.72, 1e-9);
    assert_near(r.w_m, 817.91, ERA_LAMBDA_M); /* W is not moved */
    free(p);
    free(sc);
}

/* The daemon entry computes the row of the train state, and a query beyond
 * the prepared range is refused. */
static void current_state_row_matches_eval(void **state)
{
    (void)state;
    bc_scenario *sc = load_case("gamma-frinp");
    sc->state.v_mps = KMH(100);
    bc_limits_prep *p = malloc(sizeof *p);
    assert_non_null(p);
    bc_limits_row r;
    assert_int_equal(bc_limits_current(p, sc, &r, NULL), 0);
    assert_near(r.ebi_m, 462.81, ERA_GAMMA_M);
    assert_near(r.i_m, 712.81, ERA_GAMMA_M);
    assert_int_equal(bc_limits_eval(p, KMH(300), 0.0, &r), -ERANGE);
    assert_int_equal(bc_limits_eval(p, KMH(50), 2.0, &r), -ERANGE);
    free(p);
    free(sc);
}

/* A deceleration <= 0 is reported by the preparation (docs/etcs.md 12 item 13). */
static void non_positive_deceleration_fails_preparation(void **state)
{
    (void)state;
    bc_scenario *sc = load_case("gamma-frinp");
    sc->track.gradients[3].permille = -120.0; /* -1.16 m/s^2 from 6500 m */
    bc_limits_prep *p = malloc(sizeof *p);
    assert_non_null(p);
    bc_etcs_diag diag = {{0}, {0}};
    assert_int_equal(bc_limits_prepare(p, sc, KMH(200), 0.0, &diag), -EDOM);
    assert_string_equal(diag.path, "track.gradients");
    free(p);
    free(sc);
}

/* docs/etcs.md 7.8, d_P(V_target) of an LOA (40 km/h at 7000 m) on the flat
 * Lambda PasInP 100 % train (700 m, A_safe = 0.826 m/s^2 below V_lim =
 * 120.9 km/h, docs/etcs.md 2.2; cmt build-up T_be 12.756 s, T_bs 22.08 s,
 * docs/etcs.md 2.3; reaction times 1.42 / 1.06 s, docs/etcs.md 2.3; T_driver 4 s).
 * The EBD passes R at 47.5 km/h (dV_ebi(40) = 7.5, docs/etcs.md 6), so by hand
 * d_EBD(V) = 7000 + (v47.5^2 - v^2) / (2 x 0.826), d_EBD(40) = 7030.6517,
 * and d_P = d_EBD(Vt + Vd0t) - (Vt + Vd0t)(T_berem_min + T_traction_max)
 * - Vt (T_driver + T_bs_foot), Vt = 11.1111 m/s:
 *   A 3.3.0, no SB:              7030.6517 - Vt 12.756 - Vt 4          = 6844.4739
 *   B 4.0.0, SB, no feedback:    7030.6517 - Vt 1.42 - Vt (4 + 1.06)   = 6958.6517
 *   C as B, TCO, T_tco 5 s:      T_traction_max = 5 - (2 + 1.06) = 1.94,
 *                                T_berem_min = 0: - Vt 1.94 - Vt 5.06  = 6952.8739
 *   D 3.3.0, SB:                 - Vt 12.756 - Vt (4 + 22.08)          = 6599.1406
 *   E 4.0.0, SB + feedback, f 1: T_bs_foot = T_bs2 = 22.08: - Vt 1.42
 *                                - Vt 26.08                            = 6725.0961
 *   F as E, f 0.5:               T_bs2 = 11.04                         = 6847.7628
 *   G as E, f 0 (locked):        T_bs2 = 2 s                           = 6948.2072
 *   H as A, V_delta0 = f41(40) = 2.2128 km/h (docs/etcs.md 7.1):
 *     d_EBD(42.2128) - (Vt + Vd0) 12.756 - Vt 4                        = 6828.1364
 * Exact arcs: 1e-6 m. */
typedef struct p_target_case {
    const char *name;
    bool v4, sb, tco, fb, vd0;
    double tco_s, factor, expect_m;
} p_target_case;

static void p_at_target_speed_follows_7_8(void **state)
{
    (void)state;
    static const p_target_case cases[] = {
        {"A 3.3.0 no SB", false, false, false, false, false, 0.0, 1.0, 6844.473901},
        {"B 4.0.0 SB", true, true, false, false, false, 0.0, 1.0, 6958.651679},
        {"C 4.0.0 SB TCO 5 s", true, true, true, false, false, 5.0, 1.0, 6952.873901},
        {"D 3.3.0 SB", false, true, false, false, false, 0.0, 1.0, 6599.140568},
        {"E 4.0.0 SB feedback f 1", true, true, false, true, false, 0.0, 1.0, 6725.096124},
        {"F 4.0.0 SB feedback f 0.5", true, true, false, true, false, 0.0, 0.5, 6847.762790},
        {"G 4.0.0 SB feedback locked", true, true, false, true, false, 0.0, 0.0, 6948.207235},
        {"H 3.3.0 no SB f41", false, false, false, false, true, 0.0, 1.0, 6828.136450},
    };
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        const p_target_case *c = &cases[k];
        bc_scenario *sc = load_case("lambda-pasinp-100");
        sc->track.target.kind = BC_TARGET_LOA;
        sc->track.target.location_m = 7000.0;
        sc->track.target.speed_mps = KMH(40);
        sc->track.release.kind = BC_RELEASE_NONE;
        sc->options.baseline = c->v4 ? BC_BASELINE_4_0_0 : BC_BASELINE_3_3_0;
        sc->train.sb_command = c->sb;
        sc->train.tco_interface = c->tco;
        sc->train.traction_cut_off_s = c->tco_s;
        sc->train.sb_feedback = c->fb;
        sc->nv.q_nvsbfbperm = c->fb;
        sc->nv.q_nvinhsmicperm = !c->vd0;
        bc_limits_prep *p = prepare(sc, 200, 0);
        double d;
        assert_int_equal(bc_limits_p_target_m(p, c->factor, &d), 0);
        print_message("%s: d_P(V_target) %.6f m\n", c->name, d);
        assert_near(d, c->expect_m, 1e-6);
        if (c->factor == 1.0)
            assert_near(p->d_p_target_m, c->expect_m, 1e-6);
        free(p);
        free(sc);
    }
    /* EOA/SvL targets have no 7.8 P location; a factor outside [0, 1] */
    bc_scenario *sc = load_case("lambda-pasinp-100");
    bc_limits_prep *p = prepare(sc, 200, 0);
    double d;
    assert_int_equal(bc_limits_p_target_m(p, 1.0, &d), -EINVAL);
    assert_true(isnan(p->d_p_target_m));
    free(p);
    sc->track.target.kind = BC_TARGET_LOA;
    sc->track.target.location_m = 7000.0;
    sc->track.target.speed_mps = KMH(40);
    sc->track.release.kind = BC_RELEASE_NONE;
    p = prepare(sc, 200, 0);
    assert_int_equal(bc_limits_p_target_m(p, 1.5, &d), -EINVAL);
    assert_int_equal(bc_limits_p_target_m(p, NAN, &d), -EINVAL);
    free(p);
    free(sc);
}

/* A.3.10 factor on T_bs (docs/etcs.md 7.4, 10), Lambda PasInP SB interface
 * (600 m: T_bs 15.6 s, docs/etcs.md 2.3) with SB feedback, at 35 km/h:
 * T_bs1 = 15.6 f, T_bs2 = max(15.6 f, 2 s), SBI2* = EBI* + v T_bs2,
 * SBI1* = SBD + v T_bs1 (hand, 1e-9); the EBI (no TCO interface: it does
 * not depend on T_bs2, docs/etcs.md 7.2) and the I limit with T_indication
 * (docs/etcs.md 7.7: the feedback is ignored for I) are those of f = 1 exactly;
 * f = 1 is bc_limits_eval bit for bit. Without feedback the factor is
 * ignored. */
static void feedback_factor_scales_t_bs_but_not_i(void **state)
{
    (void)state;
    static const double factors[] = {1.0, 0.8, 0.5, 0.1, 0.0};
    bc_scenario *sc = load_case("lambda-pasinp-sbinterface");
    sc->train.sb_feedback = true;
    sc->nv.q_nvsbfbperm = true;
    bc_limits_prep *p = prepare(sc, 200, 0);
    const double v = KMH(35);
    bc_limits_row full, r;
    assert_int_equal(bc_limits_eval(p, v, 0.0, &full), 0);
    for (size_t k = 0; k < sizeof factors / sizeof factors[0]; k++) {
        double f = factors[k];
        assert_int_equal(bc_limits_eval_fb(p, v, 0.0, f, &r), 0);
        assert_near(r.t_bs1_s, 15.6 * f, 1e-12);
        assert_near(r.t_bs2_s, fmax(15.6 * f, 2.0), 1e-12);
        assert_near(r.sbi2_star_m - r.ebi_star_m, v * r.t_bs2_s, 1e-9);
        assert_near(r.sbi1_star_m, r.sbd_m + v * r.t_bs1_s, 1e-9);
        assert_true(r.ebi_star_m == full.ebi_star_m);
        assert_true(r.i_star_m == full.i_star_m);
        assert_true(r.t_indication_s == full.t_indication_s);
        if (f == 1.0)
            assert_memory_equal(&r, &full, sizeof r);
    }
    assert_int_equal(bc_limits_eval_fb(p, v, 0.0, 1.01, &r), -EINVAL);
    assert_int_equal(bc_limits_eval_fb(p, v, 0.0, NAN, &r), -EINVAL);
    free(p);
    sc->train.sb_feedback = false;
    p = prepare(sc, 200, 0);
    assert_int_equal(bc_limits_eval_fb(p, v, 0.0, 0.5, &r), 0);
    assert_near(r.t_bs1_s, 15.6, 1e-12);
    assert_near(r.t_bs2_s, 15.6, 1e-12);
    free(p);
    free(sc);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(worked_example_lambda_pasinp_100),
        cmocka_unit_test(baseline_4_0_0_indication_adds_t_driver),
        cmocka_unit_test(gamma_frinp_check_values),
        cmocka_unit_test(existence_rules_follow_release_and_ceilings),
        cmocka_unit_test(sb_command_splits_sbi_and_clips_ebi),
        cmocka_unit_test(traction_cut_off_and_a_est_terms),
        cmocka_unit_test(speed_inaccuracy_moves_ebi),
        cmocka_unit_test(release_speed_lowered_and_national),
        cmocka_unit_test(onboard_release_speed_is_the_fixed_point),
        cmocka_unit_test(loa_limits_exist_above_target_margins),
        cmocka_unit_test(guidance_curve_moves_p),
        cmocka_unit_test(current_state_row_matches_eval),
        cmocka_unit_test(non_positive_deceleration_fails_preparation),
        cmocka_unit_test(p_at_target_speed_follows_7_8),
        cmocka_unit_test(feedback_factor_scales_t_bs_but_not_i),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
