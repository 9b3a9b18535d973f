/* Context and arc chains (lib/etcs/context.c, curve.c): the arcs against
 * closed forms (flat track, constant or step decelerations; piecewise
 * constant gradients), the gradient compensation by train length, step
 * boundaries, MRSP/LOA curves through (R, V_target + dV_ebi) and the
 * non-positive deceleration error. Scenarios are built in code so that these
 * tests depend only on the model. Tolerances: 1e-9 m / 1e-9 m/s for closed
 * forms (rounding only); ERA values where quoted, with the README's bounds. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include "bc_assert.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "etcs/context.h"
#include "etcs/conversion.h"
#include "etcs/curve.h"
#include "etcs/margins.h"
#include "physics/units.h"

#define KMH(v) bc_kmh_to_mps(v)
#define EXACT_M 1e-9
#define EXACT_MPS 1e-9

static void step_const(bc_step_fn *f, double value)
{
    memset(f, 0, sizeof *f);
    f->n = 1;
    f->value[0] = value;
}

/* A gamma train braking a_mps2 (emergency and service), T 2.5 s, Kdry =
 * Kwet = 1, length l_m, flat track, EOA = SvL at 7000 m, MRSP 160 km/h. */
static bc_scenario *gamma_scenario(double a_mps2, double l_m)
{
    bc_scenario *sc = calloc(1, sizeof *sc);
    assert_non_null(sc);
    bc_etcs_train *t = &sc->train;
    t->kind = BC_TRAIN_GAMMA;
    t->gamma.position = BC_BRAKE_POSITION_FREIGHT_P;
    bc_gamma_set *g = &t->gamma.normal;
    step_const(&g->emergency.a_mps2, a_mps2);
    step_const(&g->service.a_mps2, a_mps2);
    g->emergency.t_build_up_s = g->emergency.t_react_s = 2.5;
    g->service.t_build_up_s = g->service.t_react_s = 2.5;
    step_const(&g->kdry_rst, 1.0);
    step_const(&g->kwet_rst, 1.0);
    t->length_m = l_m;
    t->max_speed_mps = KMH(180);
    t->rotating_mass_nominal_pct = NAN;
    bc_national_values_default(&sc->nv);
    sc->nv.q_nvinhsmicperm = true;
    bc_track *tr = &sc->track;
    tr->n_mrsp = 1;
    tr->mrsp[0].from_m = 0.0;
    tr->mrsp[0].speed_mps = KMH(160);
    tr->target.kind = BC_TARGET_EOA_SVL;
    tr->target.eoa_m = tr->target.svl_m = 7000.0;
    tr->level = 2;
    tr->lrbg_q_locacc_m = 12.0;
    sc->options.baseline = BC_BASELINE_3_3_0;
    return sc;
}

/* Lambda 100 % passenger P, 700 m, Kv = Kr = Kt = 1 (ERA "Lambda PasInP"). */
static bc_scenario *lambda_scenario(void)
{
    bc_scenario *sc = gamma_scenario(1.0, 700.0);
    bc_etcs_train *t = &sc->train;
    t->kind = BC_TRAIN_LAMBDA;
    t->lambda.lambda_pct = 100.0;
    t->lambda.position = BC_BRAKE_POSITION_PASSENGER_P;
    step_const(&t->lambda.kv_int.k, 1.0);
    step_const(&t->lambda.kr_int, 1.0);
    t->lambda.kt_int = 1.0;
    return sc;
}

static void add_gradient(bc_scenario *sc, double from_m, double permille)
{
    bc_track *tr = &sc->track;
    tr->gradients[tr->n_gradients].from_m = from_m;
    tr->gradients[tr->n_gradients].permille = permille;
    tr->n_gradients++;
}

/* The ERA "Gamma FrInP" profile: 0 from 0, +2 from 4000, -1 from 6000,
 * -2 from 6500 m. */
static void era_gradients(bc_scenario *sc)
{
    add_gradient(sc, 0.0, 0.0);
    add_gradient(sc, 4000.0, 2.0);
    add_gradient(sc, 6000.0, -1.0);
    add_gradient(sc, 6500.0, -2.0);
}

typedef struct fixture {
    bc_scenario *sc;
    bc_etcs_context ctx;
    bc_curve curve;
} fixture;

static fixture *fixture_new(bc_scenario *sc)
{
    fixture *f = calloc(1, sizeof *f);
    assert_non_null(f);
    f->sc = sc;
    bc_etcs_diag diag = {{0}, {0}};
    int rc = bc_ctx_init(&f->ctx, sc, &diag);
    if (rc < 0)
        fail_msg("bc_ctx_init: %d %s: %s", rc, diag.path, diag.reason);
    return f;
}

static void fixture_free(fixture *f)
{
    free(f->sc);
    free(f);
}

static void build_ebd_eoa(fixture *f, double v_top_mps)
{
    assert_int_equal(bc_curve_build(&f->curve, &f->ctx, BC_DECEL_SAFE, f->ctx.d_target_m, 0.0, 0.0,
                                    v_top_mps, NULL),
                     0);
}

static double d_at(const bc_curve *c, double v_mps)
{
    double d = NAN;
    assert_int_equal(bc_curve_distance(c, v_mps, &d), 0);
    return d;
}

static double v_at(const bc_curve *c, double d_m)
{
    double v = NAN;
    assert_int_equal(bc_curve_speed(c, d_m, &v), 0);
    return v;
}

/* Constant deceleration on flat track: d = SvL - v^2 / (2 A), one arc. */
static void ebd_flat_constant_decel_is_one_parabola(void **state)
{
    (void)state;
    fixture *f = fixture_new(gamma_scenario(0.8, 600.0));
    build_ebd_eoa(f, KMH(200));
    assert_int_equal(f->curve.n, 1);
    for (double v_kmh = 0.0; v_kmh <= 200.0; v_kmh += 12.5) {
        double v = KMH(v_kmh);
        assert_near(d_at(&f->curve, v), 7000.0 - v * v / (2.0 * 0.8), EXACT_M);
        assert_near(v_at(&f->curve, 7000.0 - v * v / 1.6), v, EXACT_MPS);
    }
    /* beyond the foot: the foot speed; above the top: out of range */
    assert_near(v_at(&f->curve, 7100.0), 0.0, 0.0);
    double d;
    assert_int_equal(bc_curve_distance(&f->curve, KMH(201), &d), -ERANGE);
    fixture_free(f);
}

/* Lambda 100 %: A.3.7 steps 0.826 / 0.6171 (from V_lim) / 0.5915 (from 150)
 * / 0.58173 (from 180); the EBD at 160 km/h summed arc by arc in closed
 * form, and the arcs end exactly on the step speeds. */
static void ebd_lambda_steps_match_closed_form(void **state)
{
    (void)state;
    fixture *f = fixture_new(lambda_scenario());
    build_ebd_eoa(f, KMH(200));
    double vl = bc_conversion_v_lim_mps(100.0), v150 = KMH(150), v160 = KMH(160);
    double expected = vl * vl / (2 * 0.826) + (v150 * v150 - vl * vl) / (2 * 0.6171) +
                      (v160 * v160 - v150 * v150) / (2 * 0.5915);
    assert_near(7000.0 - d_at(&f->curve, v160), expected, 1e-6);
    /* docs/etcs.md 7.7 worked value: EBD(100 km/h) = 467.07 m (ERA tool, 0.01 m) */
    assert_near(7000.0 - d_at(&f->curve, KMH(100)), 467.07, 0.005);
    assert_int_equal(f->curve.n, 4);
    assert_true(f->curve.arcs[0].v1_mps == vl);
    assert_true(f->curve.arcs[1].v1_mps == v150);
    assert_true(f->curve.arcs[2].v1_mps == KMH(180));
    assert_near(f->curve.arcs[1].a_mps2, 0.6171, 1e-12);
    fixture_free(f);
}

/* docs/etcs.md 0 and 12 item 2: "V > v_from", the lower step at an exact
 * boundary. */
static void a_safe_at_step_boundary_takes_lower_step(void **state)
{
    (void)state;
    fixture *f = fixture_new(lambda_scenario());
    const bc_etcs_context *c = &f->ctx;
    double vl = bc_conversion_v_lim_mps(100.0);
    assert_near(bc_ctx_a_safe_mps2(c, vl, 5000.0), 0.826, 1e-12);
    assert_near(bc_ctx_a_safe_mps2(c, nextafter(vl, 1e9), 5000.0), 0.6171, 1e-12);
    assert_near(bc_ctx_a_safe_mps2(c, KMH(150), 5000.0), 0.6171, 1e-12);
    assert_near(bc_ctx_a_safe_mps2(c, KMH(150.001), 5000.0), 0.5915, 1e-12);
    assert_near(bc_ctx_a_safe_mps2(c, KMH(180), 5000.0), 0.5915, 1e-12);
    assert_near(bc_ctx_a_safe_mps2(c, KMH(180.001), 5000.0), 0.58173, 1e-12);
    assert_near(bc_ctx_a_safe_mps2(c, 0.0, 5000.0), 0.826, 1e-12);
    fixture_free(f);
}

/* Kv_int a/b interpolated on A_ebmax (docs/etcs.md 4.2), Kr_int(L) by length
 * step: A_brake_safe = Kv Kr A_brake_emergency. */
static void lambda_safe_decel_folds_kv_and_kr(void **state)
{
    (void)state;
    bc_scenario *sc = lambda_scenario();
    bc_kv_int *kv = &sc->train.lambda.kv_int;
    kv->is_ab = true;
    step_const(&kv->a, 0.8);
    step_const(&kv->b, 1.0);
    kv->a_nvp12_mps2 = 0.7; /* A_ebmax = 0.826: w = 0.126 / 0.2 = 0.63 */
    kv->a_nvp23_mps2 = 0.9;
    bc_step_fn *kr = &sc->train.lambda.kr_int;
    kr->n = 2;
    kr->from[0] = 0.0;
    kr->value[0] = 1.0;
    kr->from[1] = 600.0; /* L = 700 > 600 */
    kr->value[1] = 0.9;
    fixture *f = fixture_new(sc);
    assert_near(f->ctx.a_ebmax_mps2, 0.826, 1e-12);
    double kv_ab = 0.8 + 0.63 * 0.2;
    assert_near(bc_ctx_a_safe_mps2(&f->ctx, KMH(50), 5000.0), kv_ab * 0.9 * 0.826, 1e-12);
    assert_near(bc_ctx_a_safe_mps2(&f->ctx, KMH(160), 5000.0), kv_ab * 0.9 * 0.5915, 1e-12);
    /* the service deceleration has no correction factor */
    assert_near(bc_ctx_a_expected_mps2(&f->ctx, KMH(50), 5000.0), 0.826, 1e-12);
    fixture_free(f);
}

/* docs/etcs.md 3 and 12 item 7: the lowest gradient under [d - L, d]; breaks
 * at from_i and from_i + L; uncovered parts count as 0 per mille. */
static void gradient_is_lowest_under_the_train(void **state)
{
    (void)state;
    bc_scenario *sc = gamma_scenario(1.0, 600.0);
    era_gradients(sc);
    fixture *f = fixture_new(sc);
    const bc_etcs_context *c = &f->ctx;
    assert_near(bc_ctx_gradient_permille(c, 4300.0), 0.0, 0.0); /* rear still on 0 */
    assert_near(bc_ctx_gradient_permille(c, 4599.9), 0.0, 0.0);
    assert_near(bc_ctx_gradient_permille(c, 4600.1), 2.0, 0.0); /* rear left 0 at 4000 + L */
    assert_near(bc_ctx_gradient_permille(c, 5999.9), 2.0, 0.0);
    assert_near(bc_ctx_gradient_permille(c, 6000.1), -1.0, 0.0); /* front reached -1 */
    assert_near(bc_ctx_gradient_permille(c, 6500.0), -2.0, 0.0); /* front on -2 */
    assert_near(bc_ctx_gradient_permille(c, 7000.0), -2.0, 0.0);
    assert_near(bc_ctx_gradient_permille(c, 7200.0), -2.0, 0.0);
    /* break list: 0, 600, 4000, 4600, 6000, 6500, 6600, 7100 */
    static const double breaks[] = {0, 600, 4000, 4600, 6000, 6500, 6600, 7100};
    assert_int_equal(c->n_breaks, 8);
    for (int i = 0; i < 8; i++)
        assert_near(c->breaks_m[i], breaks[i], 0.0);
    /* uncovered start of the profile: 0 until the rear is on it */
    bc_scenario *sc2 = gamma_scenario(1.0, 600.0);
    add_gradient(sc2, 1000.0, 5.0);
    fixture *f2 = fixture_new(sc2);
    assert_near(bc_ctx_gradient_permille(&f2->ctx, 1200.0), 0.0, 0.0);
    assert_near(bc_ctx_gradient_permille(&f2->ctx, 1700.0), 5.0, 0.0);
    assert_near(bc_ctx_gradient_permille(&f2->ctx, 500.0), 0.0, 0.0);
    fixture_free(f2);
    fixture_free(f);
}

/* docs/etcs.md 3 check values: A_gradient for unknown / 40 % rotating mass. */
static void a_gradient_follows_rotating_mass_rule(void **state)
{
    (void)state;
    bc_scenario *sc = gamma_scenario(1.0, 600.0);
    era_gradients(sc);
    fixture *f = fixture_new(sc);
    assert_near(bc_ctx_a_gradient_mps2(&f->ctx, 7000.0), -0.0192353, 5e-8);
    assert_near(bc_ctx_a_gradient_mps2(&f->ctx, 6400.0), -0.0096176, 5e-8);
    assert_near(bc_ctx_a_gradient_mps2(&f->ctx, 5000.0), +0.0170609, 5e-8);
    /* ERA Gamma FrInP A_safe: 0.9808 / 0.9904 / 1.0171 (tool, 4 decimals) */
    assert_near(bc_ctx_a_safe_mps2(&f->ctx, KMH(100), 7000.0), 0.9808, 5e-5);
    bc_scenario *sc2 = gamma_scenario(1.0, 600.0);
    era_gradients(sc2);
    sc2->train.rotating_mass_nominal_pct = 40.0;
    fixture *f2 = fixture_new(sc2);
    assert_near(bc_ctx_a_gradient_mps2(&f2->ctx, 7000.0), -0.0140143, 5e-8);
    assert_near(bc_ctx_a_gradient_mps2(&f2->ctx, 5000.0), +0.0140143, 5e-8);
    fixture_free(f2);
    fixture_free(f);
}

/* The arcs break at the compensated-gradient changes: v^2 at d summed over
 * the constant-deceleration segments 6600-7000 (-2), 6500-6600 (-2),
 * 6000-6500 (-1), 4600-6000 (+2), 4000-4600 (0 under the rear). */
static void ebd_arcs_break_at_gradient_changes(void **state)
{
    (void)state;
    bc_scenario *sc = gamma_scenario(1.0, 600.0);
    era_gradients(sc);
    fixture *f = fixture_new(sc);
    build_ebd_eoa(f, KMH(300)); /* 4300 m is reached at about 265 km/h */
    double am2 = 1.0 + bc_gradient_accel_mps2(-2.0, NAN);
    double am1 = 1.0 + bc_gradient_accel_mps2(-1.0, NAN);
    double ap2 = 1.0 + bc_gradient_accel_mps2(2.0, NAN);
    double v2_6000 = 2.0 * (am2 * 500.0 + am1 * 500.0);
    assert_near(v_at(&f->curve, 6500.0), sqrt(2.0 * am2 * 500.0), EXACT_MPS);
    assert_near(v_at(&f->curve, 6000.0), sqrt(v2_6000), EXACT_MPS);
    assert_near(v_at(&f->curve, 5000.0), sqrt(v2_6000 + 2.0 * ap2 * 1000.0), EXACT_MPS);
    double v2_4600 = v2_6000 + 2.0 * ap2 * 1400.0;
    assert_near(v_at(&f->curve, 4300.0), sqrt(v2_4600 + 2.0 * 1.0 * 300.0), EXACT_MPS);
    /* every arc's deceleration is the context's inside it */
    for (int i = 0; i < f->curve.n; i++) {
        const bc_arc *a = &f->curve.arcs[i];
        double a_in =
            bc_ctx_a_safe_mps2(&f->ctx, 0.5 * (a->v0_mps + a->v1_mps), 0.5 * (a->d0_m + a->d1_m));
        assert_near(a->a_mps2, a_in, 1e-15);
    }
    /* ERA tool v3.0 Gamma FrInP: EBD(160) = 1002.07 m (README: within 0.03) */
    assert_near(7000.0 - d_at(&f->curve, KMH(160)), 1002.07, 0.03);
    fixture_free(f);
}

/* docs/etcs.md 5: the EBD of an LOA passes R at V_target + dV_ebi(V_target) and
 * continues beyond it down to V_target. */
static void loa_ebd_passes_target_at_dv_ebi(void **state)
{
    (void)state;
    bc_scenario *sc = gamma_scenario(0.5, 400.0);
    sc->track.target.kind = BC_TARGET_LOA;
    sc->track.target.location_m = 5000.0;
    sc->track.target.speed_mps = KMH(40);
    fixture *f = fixture_new(sc);
    double vt = KMH(40), vr = vt + bc_dv_ebi_mps(vt);
    assert_near(bc_mps_to_kmh(vr), 47.5, 1e-12);
    assert_int_equal(
        bc_curve_build(&f->curve, &f->ctx, BC_DECEL_SAFE, 5000.0, vr, vt, KMH(200), NULL), 0);
    assert_near(d_at(&f->curve, vr), 5000.0, EXACT_M);
    assert_near(f->curve.d_foot_m, 5000.0 + (vr * vr - vt * vt) / (2 * 0.5), EXACT_M);
    assert_near(d_at(&f->curve, vt), f->curve.d_foot_m, EXACT_M);
    assert_near(d_at(&f->curve, KMH(100)), 5000.0 - (KMH(100) * KMH(100) - vr * vr) / 1.0, EXACT_M);
    double d;
    assert_int_equal(bc_curve_distance(&f->curve, KMH(39), &d), -ERANGE);
    fixture_free(f);
}

/* docs/etcs.md 5 / 12 item 13: A_safe <= 0 on a steep downhill: -EDOM, and the
 * message says where. */
static void steep_downhill_is_edom(void **state)
{
    (void)state;
    bc_scenario *sc = gamma_scenario(0.15, 300.0);
    add_gradient(sc, 0.0, 0.0);
    add_gradient(sc, 6000.0, -20.0); /* A_gradient = -0.192 */
    fixture *f = fixture_new(sc);
    bc_etcs_diag diag = {{0}, {0}};
    assert_int_equal(
        bc_curve_build(&f->curve, &f->ctx, BC_DECEL_SAFE, 7000.0, 0.0, 0.0, KMH(100), &diag),
        -EDOM);
    assert_string_equal(diag.path, "track.gradients");
    assert_non_null(strstr(diag.reason, "not positive"));
    fixture_free(f);
}

/* docs/etcs.md 4.3 / 4.5: reduced adhesion caps A_brake_safe at A_MAXREDADH over
 * from .. to + L; the inhibited combination applies from its start on. */
static void adhesion_and_inhibition_are_location_terms(void **state)
{
    (void)state;
    bc_scenario *sc = gamma_scenario(1.0, 200.0);
    sc->train.gamma.position = BC_BRAKE_POSITION_PASSENGER_P;
    sc->track.n_reduced_adhesion = 1;
    sc->track.reduced_adhesion[0].from_m = 3000.0;
    sc->track.reduced_adhesion[0].to_m = 3500.0;
    sc->train.gamma.has_inhibited = true;
    sc->train.gamma.inhibited = sc->train.gamma.normal;
    step_const(&sc->train.gamma.inhibited.emergency.a_mps2, 0.5);
    sc->train.gamma.inhibited.emergency.t_build_up_s = 4.0;
    sc->track.has_inhibition = true;
    sc->track.inhibition_from_m = 6000.0;
    fixture *f = fixture_new(sc);
    const bc_etcs_context *c = &f->ctx;
    assert_near(bc_ctx_a_safe_mps2(c, 10.0, 2999.0), 1.0, 1e-12);
    assert_near(bc_ctx_a_safe_mps2(c, 10.0, 3000.0), 0.7, 1e-12); /* A_NVMAXREDADH2 */
    assert_near(bc_ctx_a_safe_mps2(c, 10.0, 3700.0), 0.7, 1e-12); /* to + L */
    assert_near(bc_ctx_a_safe_mps2(c, 10.0, 3700.1), 1.0, 1e-12);
    assert_near(bc_ctx_a_safe_mps2(c, 10.0, 5999.9), 1.0, 1e-12);
    assert_near(bc_ctx_a_safe_mps2(c, 10.0, 6000.0), 0.5, 1e-12);
    assert_near(bc_ctx_brakes_at(c, 6500.0)->t_be_s, 4.0, 0.0);
    assert_near(bc_ctx_brakes_at(c, 5000.0)->t_be_s, 2.5, 0.0);
    /* the EBD: 0.5 m/s^2 over the last 1000 m before the SvL */
    build_ebd_eoa(f, KMH(200));
    assert_near(v_at(&f->curve, 6000.0), sqrt(2.0 * 0.5 * 1000.0), EXACT_MPS);
    assert_near(v_at(&f->curve, 5000.0), sqrt(1000.0 + 2.0 * 1000.0), EXACT_MPS);
    fixture_free(f);
}

/* V(d(V)) = V over the whole chain (lambda steps and gradients). */
static void speed_query_inverts_distance_query(void **state)
{
    (void)state;
    bc_scenario *sc = lambda_scenario();
    era_gradients(sc);
    fixture *f = fixture_new(sc);
    build_ebd_eoa(f, KMH(220));
    for (double v_kmh = 0.5; v_kmh < 220.0; v_kmh += 3.7)
        assert_near(v_at(&f->curve, d_at(&f->curve, KMH(v_kmh))), KMH(v_kmh), 1e-9);
    /* the chain is continuous */
    for (int i = 0; i + 1 < f->curve.n; i++) {
        assert_true(f->curve.arcs[i].v1_mps == f->curve.arcs[i + 1].v0_mps);
        assert_true(f->curve.arcs[i].d1_m == f->curve.arcs[i + 1].d0_m);
    }
    fixture_free(f);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(ebd_flat_constant_decel_is_one_parabola),
        cmocka_unit_test(ebd_lambda_steps_match_closed_form),
        cmocka_unit_test(a_safe_at_step_boundary_takes_lower_step),
        cmocka_unit_test(lambda_safe_decel_folds_kv_and_kr),
        cmocka_unit_test(gradient_is_lowest_under_the_train),
        cmocka_unit_test(a_gradient_follows_rotating_mass_rule),
        cmocka_unit_test(ebd_arcs_break_at_gradient_changes),
        cmocka_unit_test(loa_ebd_passes_target_at_dv_ebi),
        cmocka_unit_test(steep_downhill_is_edom),
        cmocka_unit_test(adhesion_and_inhibition_are_location_terms),
        cmocka_unit_test(speed_query_inverts_distance_query),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
