/* Scenario reader (lib/io/scenario.c) against docs/scenario.md.
 *
 * The 14 ERA-tool reference cases (tests/data/etcs, a copy of
 * tests/data/etcs, every .json) must parse;
 * two of them are checked field by field. The error tests start from a
 * reference case and edit it with "PATH=JSON" (set, the --set syntax of
 * json_util) or "-PATH" (delete an object key), then assert the code and that
 * the message begins with "case.json: PATH: ". Expected numbers are the file's
 * values, converted by hand (km/h / 3.6); conversions are exact divisions, so
 * the tolerance is 1e-12. Minimal scenarios are C string literals written
 * with ' instead of " (parse_text turns every ' into "). */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include "bc_assert.h"

#include <errno.h>
#include <glob.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <jansson.h>

#include "io/json_util.h"
#include "io/scenario.h"
#include "physics/units.h"

#define REF_DIR BC_ETCS_REF_DIR "/"
#define LAMBDA_CASE "lambda-pasinp-100.json"
#define GAMMA_CASE "gamma-frinp.json"
#define TOL 1e-12 /* exact conversions */

/* ---- helpers -------------------------------------------------------------- */

static char err[512];

/* A scenario from a literal with ' for ". */
static int parse_text(const char *text, bc_scenario *s)
{
    char *buf = strdup(text);
    assert_non_null(buf);
    for (char *p = buf; *p; p++)
        if (*p == '\'')
            *p = '"';
    int rc = bc_scenario_parse(buf, strlen(buf), "mini.json", s, err, sizeof err);
    free(buf);
    return rc;
}

/* Delete the object key at a path of object keys "a.b.c". */
static void delete_key(json_t *doc, const char *path)
{
    char buf[256];
    size_t n = strlen(path);
    assert_true(n < sizeof buf);
    memcpy(buf, path, n + 1);
    json_t *o = doc;
    char *key = buf, *dot;
    while ((dot = strchr(key, '.')) != NULL) {
        *dot = '\0';
        o = json_object_get(o, key);
        assert_non_null(o);
        key = dot + 1;
    }
    assert_int_equal(json_object_del(o, key), 0);
}

/* The reference case `base` with the edits applied, parsed as "case.json". */
static int parse_edited(const char *base, const char *const *edits, size_t n, bc_scenario *s)
{
    json_error_t je;
    bc__jctx c;
    char msg[256], path[512];
    snprintf(path, sizeof path, "%s%s", REF_DIR, base);
    json_t *doc = json_load_file(path, 0, &je);
    assert_non_null(doc);
    bc__jctx_init(&c, "edit", NULL, 0, msg, sizeof msg);
    for (size_t i = 0; i < n; i++) {
        if (edits[i][0] == '-') {
            delete_key(doc, edits[i] + 1);
        } else if (bc__jset_apply(&c, doc, edits[i]) != 0) {
            print_error("edit %s: %s\n", edits[i], msg);
            fail();
        }
    }
    char *text = json_dumps(doc, 0);
    json_decref(doc);
    assert_non_null(text);
    int rc = bc_scenario_parse(text, strlen(text), "case.json", s, err, sizeof err);
    free(text);
    return rc;
}

#define EDITS(...) (const char *const[]){__VA_ARGS__}, N_ARGS(__VA_ARGS__)
#define N_ARGS(...) (sizeof((const char *const[]){__VA_ARGS__}) / sizeof(const char *))
#define EDITED(s, base, ...) parse_edited(base, EDITS(__VA_ARGS__), s)

/* rc is code and err is one line "case.json: <path>: ..." containing what. */
static void expect_error(int rc, int code, const char *path, const char *what)
{
    char prefix[300];
    snprintf(prefix, sizeof prefix, "case.json: %s: ", path);
    if (rc != code || strncmp(err, prefix, strlen(prefix)) != 0 || !strstr(err, what) ||
        strchr(err, '\n')) {
        print_error("rc %d (expected %d), err \"%s\"\n  expected prefix \"%s\" and \"%s\"\n", rc,
                    code, err, prefix, what);
        fail();
    }
}

static void parse_ok(int rc)
{
    if (rc != 0) {
        print_error("rc %d: %s\n", rc, err);
        fail();
    }
}

static bc_scenario parsed(const char *base)
{
    bc_scenario s;
    memset(&s, 0, sizeof s);
    parse_ok(parse_edited(base, NULL, 0, &s));
    return s;
}

/* The smallest lambda scenario: every optional key absent. */
#define MINIMAL                                                                                    \
    "{'format': 'brakecurve-scenario/1',"                                                          \
    " 'train': {'lambda': {'brake_percentage': 100, 'brake_position': 'freight_P'},"               \
    "           'length_m': 500, 'max_speed_kmh': 120},"                                           \
    " 'track': {'mrsp': [{'from_m': 0, 'speed_kmh': 100}],"                                        \
    "           'target': {'kind': 'eoa_svl', 'eoa_m': 3000}},"                                    \
    " 'options': {'baseline': '4.0.0'}}"

/* ---- the reference cases -------------------------------------------------- */

static void all_reference_scenarios_parse(void **state)
{
    (void)state;
    glob_t g;
    assert_int_equal(glob(REF_DIR "*.json", 0, NULL, &g), 0);
    assert_int_equal(g.gl_pathc, 14); /* README.md: 14 verification frames */
    for (size_t i = 0; i < g.gl_pathc; i++) {
        bc_scenario s;
        memset(&s, 0, sizeof s);
        int rc = bc_scenario_read(g.gl_pathv[i], &s, err, sizeof err);
        if (rc != 0) {
            print_error("%s: rc %d: %s\n", g.gl_pathv[i], rc, err);
            fail();
        }
        assert_true(s.name[0] != '\0');
        assert_int_equal(s.options.baseline, BC_BASELINE_3_3_0);
        assert_int_equal(s.track.target.kind, BC_TARGET_EOA_SVL);
    }
    globfree(&g);
}

static void lambda_pasinp_100_is_read_in_si_units(void **state)
{
    (void)state;
    bc_scenario s = parsed(LAMBDA_CASE);
    const bc_etcs_train *t = &s.train;
    assert_string_equal(s.name, "Lambda PasInP 100%");
    assert_non_null(strstr(s.source, "ERA Braking Curves Simulation Tool v3.0"));
    assert_int_equal(t->kind, BC_TRAIN_LAMBDA);
    assert_near(t->lambda.lambda_pct, 100.0, TOL);
    assert_int_equal(t->lambda.position, BC_BRAKE_POSITION_PASSENGER_P);
    assert_true(t->lambda.kv_int.is_ab);
    assert_int_equal(t->lambda.kv_int.a.n, 1);
    assert_int_equal(t->lambda.kv_int.b.n, 1);
    assert_near(t->lambda.kv_int.a.value[0], 1.0, TOL);
    assert_near(t->lambda.kv_int.b.value[0], 1.0, TOL);
    assert_near(t->lambda.kv_int.a_nvp12_mps2, 1.0, TOL);
    assert_near(t->lambda.kv_int.a_nvp23_mps2, 1.3, TOL);
    assert_int_equal(t->lambda.kr_int.n, 1);
    assert_near(t->lambda.kr_int.value[0], 1.0, TOL);
    assert_near(t->lambda.kt_int, 1.0, TOL);
    assert_near(t->length_m, 700.0, TOL);
    assert_near(t->max_speed_mps, 50.0, TOL); /* 180 / 3.6 */
    assert_true(isnan(t->rotating_mass_nominal_pct));
    assert_near(t->traction_cut_off_s, 0.0, TOL);
    assert_false(t->sb_command);
    assert_false(t->sb_feedback);
    assert_false(t->tco_interface);
    assert_false(t->normal_service.present);
    assert_near(t->antenna_offset_m, 5.0, TOL);

    assert_true(s.nv.q_nvsbtsmperm);
    assert_true(s.nv.q_nvinhsmicperm);
    assert_false(s.nv.q_nvguiperm);
    assert_near(s.nv.m_nvavadh, 0.0, TOL);
    assert_near(s.nv.m_nvebcl_pct, 99.9999999, TOL);
    assert_near(s.nv.a_nvmaxredadh_mps2[0], 1.0, TOL);
    assert_near(s.nv.a_nvmaxredadh_mps2[1], 0.7, TOL);
    assert_near(s.nv.a_nvmaxredadh_mps2[2], 0.7, TOL);
    assert_near(s.nv.v_nvrel_mps, 40.0 / 3.6, TOL); /* A.3.2 default */
    assert_near(s.nv.q_nvlocacc_m, 12.0, TOL);      /* A.3.2 default */

    assert_int_equal(s.track.level, 1);
    assert_int_equal(s.track.n_gradients, 1);
    assert_near(s.track.gradients[0].permille, 0.0, TOL);
    assert_int_equal(s.track.n_mrsp, 1);
    assert_near(s.track.mrsp[0].from_m, 0.0, TOL);
    assert_near(s.track.mrsp[0].speed_mps, 160.0 / 3.6, TOL);
    assert_int_equal(s.track.target.kind, BC_TARGET_EOA_SVL);
    assert_near(s.track.target.eoa_m, 7000.0, TOL);
    assert_near(s.track.target.svl_m, 7000.0, TOL);
    assert_near(s.track.target.speed_mps, 0.0, TOL);
    assert_int_equal(s.track.release.kind, BC_RELEASE_FIXED);
    assert_near(s.track.release.v_mps, 30.0 / 3.6, TOL);
    assert_near(s.track.lrbg_location_m, 0.0, TOL); /* default front_m */
    assert_near(s.track.lrbg_q_locacc_m, 12.0, TOL);
    assert_int_equal(s.track.n_reduced_adhesion, 0);
    assert_false(s.track.has_inhibition);

    assert_near(s.state.front_m, 0.0, TOL);
    assert_near(s.state.v_mps, 160.0 / 3.6, TOL);
    assert_near(s.state.a_mps2, 0.0, TOL);
    assert_int_equal(s.options.baseline, BC_BASELINE_3_3_0);
    assert_int_equal(s.options.speed_inaccuracy, BC_SPEED_INACCURACY_SUBSET041);
    assert_near(s.options.over_m, 0.0, TOL);
    assert_near(s.options.under_m, 0.0, TOL);
}

static void gamma_frinp_is_read_in_si_units(void **state)
{
    (void)state;
    bc_scenario s = parsed(GAMMA_CASE);
    const bc_gamma_train *g = &s.train.gamma;
    assert_string_equal(s.name, "Gamma FrInP");
    assert_int_equal(s.train.kind, BC_TRAIN_GAMMA);
    assert_int_equal(g->position, BC_BRAKE_POSITION_FREIGHT_P);
    const bc_brake_model *m[] = {&g->normal.emergency, &g->normal.service};
    for (int i = 0; i < 2; i++) {
        assert_int_equal(m[i]->a_mps2.n, 1);
        assert_near(m[i]->a_mps2.from[0], 0.0, TOL);
        assert_near(m[i]->a_mps2.value[0], 1.0, TOL);
        assert_near(m[i]->t_build_up_s, 2.5, TOL);
        assert_near(m[i]->t_react_s, 2.5, TOL); /* default t_build_up_s */
    }
    assert_int_equal(g->normal.kdry_rst.n, 1);
    assert_near(g->normal.kdry_rst.value[0], 1.0, TOL);
    assert_int_equal(g->normal.kwet_rst.n, 1);
    assert_near(g->normal.kwet_rst.value[0], 1.0, TOL);
    assert_false(g->has_inhibited);
    assert_near(s.train.length_m, 600.0, TOL);
    assert_near(s.train.max_speed_mps, 50.0, TOL);
    assert_true(s.train.special_brake_adhesion_independent);
    assert_near(s.nv.m_nvebcl_pct, 99.999999, TOL);

    static const double from[] = {0, 4000, 6000, 6500}, grad[] = {0, 2, -1, -2};
    assert_int_equal(s.track.n_gradients, 4);
    for (int i = 0; i < 4; i++) {
        assert_near(s.track.gradients[i].from_m, from[i], TOL);
        assert_near(s.track.gradients[i].permille, grad[i], TOL);
    }
    assert_near(s.track.mrsp[0].speed_mps, 160.0 / 3.6, TOL);
    assert_near(s.track.release.v_mps, 30.0 / 3.6, TOL);
}

static void reading_a_file_equals_parsing_its_text(void **state)
{
    (void)state;
    bc_scenario a, b;
    memset(&a, 0, sizeof a);
    memset(&b, 0, sizeof b);
    parse_ok(bc_scenario_read(REF_DIR GAMMA_CASE, &a, err, sizeof err));
    FILE *f = fopen(REF_DIR GAMMA_CASE, "rb");
    assert_non_null(f);
    char text[8192];
    size_t n = fread(text, 1, sizeof text, f);
    fclose(f);
    parse_ok(bc_scenario_parse(text, n, "x.json", &b, err, sizeof err));
    assert_memory_equal(&a, &b, sizeof a);
}

/* ---- defaults and forms --------------------------------------------------- */

static void absent_fields_take_their_defaults(void **state)
{
    (void)state;
    bc_scenario s;
    bc_national_values nv;
    parse_ok(parse_text(MINIMAL, &s));
    bc_national_values_default(&nv);
    assert_string_equal(s.name, "");
    assert_string_equal(s.source, "");
    /* every national value its A.3.2 default (field by field: padding) */
    assert_true(s.nv.q_nvsbtsmperm == nv.q_nvsbtsmperm && s.nv.q_nvemrrls == nv.q_nvemrrls &&
                s.nv.q_nvguiperm == nv.q_nvguiperm && s.nv.q_nvsbfbperm == nv.q_nvsbfbperm &&
                s.nv.q_nvinhsmicperm == nv.q_nvinhsmicperm);
    assert_near(s.nv.v_nvrel_mps, 40.0 / 3.6, TOL);
    assert_near(s.nv.m_nvavadh, 0.0, TOL);
    assert_near(s.nv.m_nvebcl_pct, 99.9999999, TOL);
    for (int i = 0; i < 3; i++)
        assert_near(s.nv.a_nvmaxredadh_mps2[i], nv.a_nvmaxredadh_mps2[i], TOL);
    assert_near(s.nv.q_nvlocacc_m, 12.0, TOL);
    /* A.3.2 national defaults of the integrated correction factors */
    const bc_lambda_train *l = &s.train.lambda;
    assert_false(l->kv_int.is_ab);
    assert_int_equal(l->kv_int.k.n, 1);
    assert_near(l->kv_int.k.value[0], 0.7, TOL);
    assert_int_equal(l->kr_int.n, 1);
    assert_near(l->kr_int.value[0], 0.9, TOL);
    assert_near(l->kt_int, 1.1, TOL);
    assert_true(isnan(s.train.rotating_mass_nominal_pct));
    assert_near(s.train.traction_cut_off_s, 0.0, TOL);
    assert_near(s.train.antenna_offset_m, 0.0, TOL);
    assert_false(s.train.sb_command || s.train.sb_feedback || s.train.tco_interface ||
                 s.train.special_brake_adhesion_independent || s.train.normal_service.present);
    assert_int_equal(s.track.n_gradients, 0); /* flat */
    assert_int_equal(s.track.level, 2);
    assert_near(s.track.target.svl_m, 3000.0, TOL); /* = eoa_m */
    assert_int_equal(s.track.release.kind, BC_RELEASE_NONE);
    assert_near(s.track.lrbg_location_m, 0.0, TOL);
    assert_near(s.track.lrbg_q_locacc_m, 12.0, TOL);
    assert_near(s.state.front_m, 0.0, TOL);
    assert_near(s.state.v_mps, 0.0, TOL);
    assert_near(s.state.a_mps2, 0.0, TOL);
    assert_int_equal(s.options.baseline, BC_BASELINE_4_0_0);
    assert_int_equal(s.options.speed_inaccuracy, BC_SPEED_INACCURACY_SUBSET041);
    assert_near(s.options.over_m + s.options.under_m, 0.0, TOL);
}

static void lrbg_defaults_follow_front_and_q_nvlocacc(void **state)
{
    (void)state;
    bc_scenario s;
    parse_ok(EDITED(&s, LAMBDA_CASE, "train_state.front_m=250", "national_values.Q_NVLOCACC=20"));
    assert_near(s.track.lrbg_location_m, 250.0, TOL);
    assert_near(s.track.lrbg_q_locacc_m, 20.0, TOL);
    parse_ok(EDITED(&s, LAMBDA_CASE, "track.lrbg={\"location_m\": -30}"));
    assert_near(s.track.lrbg_location_m, -30.0, TOL);
    assert_near(s.track.lrbg_q_locacc_m, 12.0, TOL);
}

static void null_a_nvmaxredadh_is_nan_and_other_values_are_read(void **state)
{
    (void)state;
    bc_scenario s;
    parse_ok(EDITED(&s, LAMBDA_CASE, "national_values.A_NVMAXREDADH2=null",
                    "national_values.V_NVREL=60", "national_values.Q_NVGUIPERM=false",
                    "train.rotating_mass_nominal_pct=40", "options.speed_inaccuracy=\"none\"",
                    "options.position_inaccuracy={\"over_m\": 7.5}"));
    assert_near(s.nv.a_nvmaxredadh_mps2[0], 1.0, TOL);
    assert_true(isnan(s.nv.a_nvmaxredadh_mps2[1]));
    assert_near(s.nv.v_nvrel_mps, 60.0 / 3.6, TOL);
    assert_near(s.train.rotating_mass_nominal_pct, 40.0, TOL);
    assert_int_equal(s.options.speed_inaccuracy, BC_SPEED_INACCURACY_NONE);
    assert_near(s.options.over_m, 7.5, TOL);
    assert_near(s.options.under_m, 0.0, TOL);
}

static void speed_step_keys_are_stored_in_mps_and_length_keys_in_m(void **state)
{
    (void)state;
    bc_scenario s;
    parse_ok(
        EDITED(&s, GAMMA_CASE,
               "train.gamma.emergency.steps=[{\"v_from_kmh\": 0, \"a_mps2\": 1.2}, "
               "{\"v_from_kmh\": 100, \"a_mps2\": 1.0}, {\"v_from_kmh\": 150, \"a_mps2\": 0.8}]",
               "train.gamma.emergency.t_react_s=1.5"));
    const bc_brake_model *m = &s.train.gamma.normal.emergency;
    assert_int_equal(m->a_mps2.n, 3);
    /* the keys the model compares: exactly bc_kmh_to_mps of the file's km/h */
    assert_true(m->a_mps2.from[1] == bc_kmh_to_mps(100.0));
    assert_true(m->a_mps2.from[2] == bc_kmh_to_mps(150.0));
    assert_near(m->a_mps2.from[2], 150.0 / 3.6, TOL);
    assert_near(m->a_mps2.value[2], 0.8, TOL);
    assert_near(m->t_react_s, 1.5, TOL);
    assert_near(bc_step_fn_eval(&m->a_mps2, bc_kmh_to_mps(100.0)), 1.2, TOL); /* V <= 100 */

    parse_ok(
        EDITED(&s, LAMBDA_CASE,
               "train.kr_int=[{\"l_from_m\": 0, \"k\": 1.0}, {\"l_from_m\": 400, \"k\": 0.95}]",
               "train.kv_int=[{\"v_from_kmh\": 0, \"k\": 0.9}, {\"v_from_kmh\": 90, \"k\": 1}]"));
    assert_int_equal(s.train.lambda.kr_int.n, 2);
    assert_near(s.train.lambda.kr_int.from[1], 400.0, TOL); /* metres, not converted */
    assert_false(s.train.lambda.kv_int.is_ab);
    assert_near(s.train.lambda.kv_int.k.from[1], 25.0, TOL); /* 90 / 3.6 */
    assert_near(s.train.lambda.kv_int.k.value[1], 1.0, TOL);

    parse_ok(EDITED(&s, LAMBDA_CASE, "train.kv_int=0.97", "train.kr_int=0.95"));
    assert_int_equal(s.train.lambda.kv_int.k.n, 1);
    assert_near(s.train.lambda.kv_int.k.value[0], 0.97, TOL);
    assert_near(s.train.lambda.kr_int.value[0], 0.95, TOL);
}

static void gamma_inhibited_set_and_inhibition_zone_are_read(void **state)
{
    (void)state;
    bc_scenario s;
    parse_ok(EDITED(&s, GAMMA_CASE,
                    "train.gamma.inhibited={\"emergency\": {\"steps\": [{\"v_from_kmh\": 0, "
                    "\"a_mps2\": 0.8}], \"t_build_up_s\": 3}, \"service\": {\"steps\": "
                    "[{\"v_from_kmh\": 0, \"a_mps2\": 0.7}], \"t_build_up_s\": 3.5, "
                    "\"t_react_s\": 1}, \"kdry_rst\": [{\"v_from_kmh\": 0, \"k\": 0.9}], "
                    "\"kwet_rst\": [{\"v_from_kmh\": 0, \"k\": 0.8}]}",
                    "track.special_brake_inhibition={\"from_m\": 5000}",
                    "track.reduced_adhesion=[{\"from_m\": 1000, \"to_m\": 2000}]"));
    const bc_gamma_train *g = &s.train.gamma;
    assert_true(g->has_inhibited);
    assert_near(g->inhibited.emergency.a_mps2.value[0], 0.8, TOL);
    assert_near(g->inhibited.emergency.t_react_s, 3.0, TOL);
    assert_near(g->inhibited.service.t_react_s, 1.0, TOL);
    assert_near(g->inhibited.kwet_rst.value[0], 0.8, TOL);
    assert_true(s.track.has_inhibition);
    assert_near(s.track.inhibition_from_m, 5000.0, TOL);
    assert_int_equal(s.track.n_reduced_adhesion, 1);
    assert_near(s.track.reduced_adhesion[0].to_m, 2000.0, TOL);
}

static void normal_service_is_read_with_kn_defaults(void **state)
{
    (void)state;
    bc_scenario s;
    parse_ok(EDITED(&s, LAMBDA_CASE, "national_values.Q_NVGUIPERM=true",
                    "train.normal_service={\"steps\": [{\"v_from_kmh\": 0, \"a_mps2\": 0.6}, "
                    "{\"v_from_kmh\": 72, \"a_mps2\": 0.5}], \"kn_plus\": [{\"v_from_kmh\": 0, "
                    "\"k\": 2}]}"));
    const bc_normal_service *ns = &s.train.normal_service;
    assert_true(s.nv.q_nvguiperm);
    assert_true(ns->present);
    assert_int_equal(ns->a_mps2.n, 2);
    assert_near(ns->a_mps2.from[1], 20.0, TOL); /* 72 / 3.6 */
    assert_near(ns->kn_plus.value[0], 2.0, TOL);
    assert_int_equal(ns->kn_minus.n, 1); /* default 0 */
    assert_near(ns->kn_minus.value[0], 0.0, TOL);
}

static void release_speed_kinds_are_read(void **state)
{
    (void)state;
    bc_scenario s;
    parse_ok(EDITED(&s, LAMBDA_CASE, "track.release_speed={\"kind\": \"national\"}"));
    assert_int_equal(s.track.release.kind, BC_RELEASE_NATIONAL);
    parse_ok(EDITED(&s, LAMBDA_CASE, "track.release_speed={\"kind\": \"onboard\", \"t41_s\": 2}"));
    assert_int_equal(s.track.release.kind, BC_RELEASE_ONBOARD);
    assert_near(s.track.release.t41_s, 2.0, TOL);
    parse_ok(
        EDITED(&s, LAMBDA_CASE, "track.level=2", "track.release_speed={\"kind\": \"onboard\"}"));
    assert_true(isnan(s.track.release.t41_s)); /* not needed in level 2 */
    parse_ok(EDITED(&s, LAMBDA_CASE, "-track.release_speed"));
    assert_int_equal(s.track.release.kind, BC_RELEASE_NONE);
}

static void loa_and_mrsp_targets_are_read(void **state)
{
    (void)state;
    bc_scenario s;
    parse_ok(EDITED(&s, LAMBDA_CASE, "-track.release_speed",
                    "track.target={\"kind\": \"loa\", \"location_m\": 5000, \"speed_kmh\": 72}"));
    assert_int_equal(s.track.target.kind, BC_TARGET_LOA);
    assert_near(s.track.target.location_m, 5000.0, TOL);
    assert_near(s.track.target.speed_mps, 20.0, TOL);
    parse_ok(EDITED(&s, LAMBDA_CASE, "-track.release_speed",
                    "track.mrsp=[{\"from_m\": 0, \"speed_kmh\": 160}, {\"from_m\": 4000, "
                    "\"speed_kmh\": 90}]",
                    "track.target={\"kind\": \"mrsp\", \"location_m\": 4000, \"speed_kmh\": 90}"));
    assert_int_equal(s.track.target.kind, BC_TARGET_MRSP);
    assert_near(s.track.target.speed_mps, 25.0, TOL);
    assert_near(s.track.mrsp[1].speed_mps, 25.0, TOL);
}

static void long_name_and_source_are_truncated_silently(void **state)
{
    (void)state;
    bc_scenario s;
    char name[400], set_name[460], set_source[460];
    /* 2-byte UTF-8 characters, so that the cut falls inside one */
    name[0] = '\0';
    for (int i = 0; i < 150; i++)
        strcat(name, "\xc3\xa9");
    snprintf(set_name, sizeof set_name, "name=\"x%s\"", name);
    snprintf(set_source, sizeof set_source, "source=\"%s\"", name);
    parse_ok(EDITED(&s, LAMBDA_CASE, set_name, set_source));
    /* 127 bytes fit: 'x' + 63 characters; the source's 64th character would
     * need bytes 126 and 127, so it keeps 63 (126 bytes) */
    assert_int_equal(strlen(s.name), BC_ETCS_NAME_MAX - 1);
    assert_int_equal(strlen(s.source), BC_ETCS_NAME_MAX - 2);
    assert_int_equal(s.name[0], 'x');
    assert_memory_equal(s.source, name, BC_ETCS_NAME_MAX - 2);
}

static void comment_keys_are_ignored_everywhere(void **state)
{
    (void)state;
    bc_scenario s;
    parse_ok(EDITED(&s, GAMMA_CASE, "_top=1", "train._c=\"x\"", "train.gamma.emergency._c=[1]",
                    "train.gamma.emergency.steps[0]._c={}", "track.target._c=null",
                    "options._c=true", "national_values._c=0"));
}

/* ---- errors, one test per class ------------------------------------------- */

static void missing_file_is_enoent_naming_the_file(void **state)
{
    (void)state;
    bc_scenario s;
    int rc = bc_scenario_read("/nonexistent/sc.json", &s, err, sizeof err);
    assert_int_equal(rc, -ENOENT);
    assert_non_null(strstr(err, "/nonexistent/sc.json: cannot open:"));
}

static void invalid_json_reports_line_and_column(void **state)
{
    (void)state;
    bc_scenario s;
    const char *bad = "{\n  \"format\": ,}";
    int rc = bc_scenario_parse(bad, strlen(bad), "bad.json", &s, err, sizeof err);
    assert_int_equal(rc, -EINVAL);
    assert_non_null(strstr(err, "bad.json: line 2, column"));
    rc = bc_scenario_parse("[1]", 3, "arr.json", &s, err, sizeof err);
    assert_int_equal(rc, -EINVAL);
    assert_non_null(strstr(err, "arr.json: top level: got an array"));
}

static void failed_parse_leaves_the_scenario_untouched(void **state)
{
    (void)state;
    bc_scenario s, copy;
    memset(&s, 0x5a, sizeof s);
    memcpy(&copy, &s, sizeof s);
    assert_int_equal(EDITED(&s, LAMBDA_CASE, "options.baseline=\"3.4.0\""), -EINVAL);
    assert_memory_equal(&s, &copy, sizeof s);
}

static void wrong_format_is_rejected(void **state)
{
    (void)state;
    bc_scenario s;
    expect_error(EDITED(&s, LAMBDA_CASE, "format=\"brakecurve-train/1\""), -EINVAL, "format",
                 "unknown format \"brakecurve-train/1\"");
    expect_error(EDITED(&s, LAMBDA_CASE, "-format"), -EINVAL, "format", "missing");
}

static void unknown_keys_are_rejected_with_their_path(void **state)
{
    (void)state;
    bc_scenario s;
    expect_error(EDITED(&s, LAMBDA_CASE, "trian={}"), -EINVAL, "trian", "unknown key \"trian\"");
    expect_error(EDITED(&s, LAMBDA_CASE, "train.lenght_m=700"), -EINVAL, "train.lenght_m",
                 "unknown key");
    expect_error(EDITED(&s, GAMMA_CASE, "train.gamma.service.steps[0].a=1"), -EINVAL,
                 "train.gamma.service.steps[0].a", "unknown key");
    expect_error(EDITED(&s, LAMBDA_CASE, "national_values.Q_NVFOO=true"), -EINVAL,
                 "national_values.Q_NVFOO", "unknown key");
    /* a key of another target kind */
    expect_error(
        EDITED(
            &s, LAMBDA_CASE, "-track.release_speed",
            "track.target={\"kind\": \"loa\", \"location_m\": 5, \"speed_kmh\": 5, \"svl_m\": 9}"),
        -EINVAL, "track.target.svl_m", "does not belong to a loa target");
    expect_error(EDITED(&s, LAMBDA_CASE, "track.release_speed.t41_s=3"), -EINVAL,
                 "track.release_speed.t41_s", "does not belong to a fixed release speed");
}

static void missing_required_fields_are_named(void **state)
{
    (void)state;
    bc_scenario s;
    expect_error(EDITED(&s, LAMBDA_CASE, "-train"), -EINVAL, "train", "missing");
    expect_error(EDITED(&s, LAMBDA_CASE, "-train.length_m"), -EINVAL, "train.length_m", "missing");
    expect_error(EDITED(&s, LAMBDA_CASE, "-train.lambda.brake_position"), -EINVAL,
                 "train.lambda.brake_position", "missing");
    expect_error(EDITED(&s, GAMMA_CASE, "-train.gamma.kwet_rst"), -EINVAL, "train.gamma.kwet_rst",
                 "missing");
    expect_error(EDITED(&s, GAMMA_CASE, "-train.gamma.service.t_build_up_s"), -EINVAL,
                 "train.gamma.service.t_build_up_s", "missing");
    expect_error(EDITED(&s, LAMBDA_CASE, "-track.mrsp"), -EINVAL, "track.mrsp", "missing");
    expect_error(EDITED(&s, LAMBDA_CASE, "track.mrsp=[]"), -EINVAL, "track.mrsp", "empty");
    expect_error(EDITED(&s, LAMBDA_CASE, "-track.target.eoa_m"), -EINVAL, "track.target.eoa_m",
                 "missing");
    expect_error(EDITED(&s, LAMBDA_CASE, "-options"), -EINVAL, "options", "missing");
}

static void wrong_types_are_rejected(void **state)
{
    (void)state;
    bc_scenario s;
    expect_error(EDITED(&s, LAMBDA_CASE, "train.sb_command=1"), -EINVAL, "train.sb_command",
                 "got a number 1 (expected true or false)");
    expect_error(EDITED(&s, LAMBDA_CASE, "national_values.Q_NVGUIPERM=\"yes\""), -EINVAL,
                 "national_values.Q_NVGUIPERM", "got a string \"yes\"");
    expect_error(EDITED(&s, LAMBDA_CASE, "national_values.A_NVMAXREDADH3=\"dmi\""), -EINVAL,
                 "national_values.A_NVMAXREDADH3", "or null");
    expect_error(EDITED(&s, LAMBDA_CASE, "track.level=1.5"), -EINVAL, "track.level",
                 "not an integer");
    expect_error(EDITED(&s, LAMBDA_CASE, "train.kr_int={}"), -EINVAL, "train.kr_int",
                 "got an object");
    expect_error(EDITED(&s, GAMMA_CASE, "train.gamma.kdry_rst=1"), -EINVAL, "train.gamma.kdry_rst",
                 "got a number 1");
    expect_error(EDITED(&s, LAMBDA_CASE, "track.gradients[0]=0"), -EINVAL, "track.gradients[0]",
                 "got a number 0");
}

static void out_of_range_values_are_erange(void **state)
{
    (void)state;
    bc_scenario s;
    expect_error(EDITED(&s, LAMBDA_CASE, "national_values.M_NVAVADH=1.5"), -ERANGE,
                 "national_values.M_NVAVADH", "1.5 is out of range");
    expect_error(EDITED(&s, LAMBDA_CASE, "train.length_m=0"), -ERANGE, "train.length_m",
                 "out of range");
    expect_error(EDITED(&s, LAMBDA_CASE, "track.level=3"), -ERANGE, "track.level", "out of range");
    expect_error(EDITED(&s, GAMMA_CASE, "train.gamma.emergency.steps[0].a_mps2=0"), -ERANGE,
                 "train.gamma.emergency.steps[0].a_mps2", "out of range");
    expect_error(EDITED(&s, LAMBDA_CASE, "track.mrsp[0].speed_kmh=0"), -ERANGE,
                 "track.mrsp[0].speed_kmh", "out of range");
}

/* The example of docs/scenario.md section 1. */
static void step_list_keys_must_increase(void **state)
{
    (void)state;
    bc_scenario s;
    expect_error(
        EDITED(&s, GAMMA_CASE,
               "train.gamma.emergency.steps=[{\"v_from_kmh\": 0, \"a_mps2\": 1}, "
               "{\"v_from_kmh\": 80, \"a_mps2\": 1}, {\"v_from_kmh\": 50, \"a_mps2\": 1}]"),
        -EINVAL, "train.gamma.emergency.steps[2].v_from_kmh", "not increasing (50 after 80)");
    expect_error(EDITED(&s, LAMBDA_CASE,
                        "train.kr_int=[{\"l_from_m\": 0, \"k\": 1}, {\"l_from_m\": 0, \"k\": 1}]"),
                 -EINVAL, "train.kr_int[1].l_from_m", "not increasing");
}

static void step_list_must_start_at_exactly_zero(void **state)
{
    (void)state;
    bc_scenario s;
    expect_error(EDITED(&s, GAMMA_CASE, "train.gamma.kwet_rst[0].v_from_kmh=0.5"), -EINVAL,
                 "train.gamma.kwet_rst[0].v_from_kmh", "0.5 is not 0");
    expect_error(EDITED(&s, GAMMA_CASE, "train.gamma.kdry_rst=[]"), -EINVAL, "train.gamma.kdry_rst",
                 "an empty array");
}

static void step_lists_hold_at_most_7_or_5_entries(void **state)
{
    (void)state;
    bc_scenario s;
    char steps[600], set[700];
    strcpy(steps, "[");
    for (int i = 0; i < 8; i++)
        snprintf(steps + strlen(steps), sizeof steps - strlen(steps),
                 "%s{\"v_from_kmh\": %d, \"k\": 1}", i ? ", " : "", 10 * i);
    strcat(steps, "]");
    snprintf(set, sizeof set, "train.gamma.kdry_rst=%s", steps);
    expect_error(EDITED(&s, GAMMA_CASE, set), -ERANGE, "train.gamma.kdry_rst", "8 steps");
    /* 6 entries: one too many for Kv_int */
    strcpy(strstr(steps, ", {\"v_from_kmh\": 60"), "]");
    snprintf(set, sizeof set, "train.kv_int=%s", steps);
    expect_error(EDITED(&s, LAMBDA_CASE, set), -ERANGE, "train.kv_int", "6 steps");
    /* and 7 are fine for a deceleration model */
    snprintf(set, sizeof set, "train.gamma.kwet_rst=%s", steps);
    parse_ok(EDITED(&s, GAMMA_CASE, set));
    assert_int_equal(s.train.gamma.normal.kwet_rst.n, 6);
}

static void location_lists_must_increase(void **state)
{
    (void)state;
    bc_scenario s;
    expect_error(EDITED(&s, GAMMA_CASE, "track.gradients[2].from_m=4000"), -EINVAL,
                 "track.gradients[2].from_m", "not increasing (4000 after 4000)");
}

static void profiles_beyond_the_maximum_are_rejected(void **state)
{
    (void)state;
    bc_scenario s;
    char set[4096] = "track.mrsp=[";
    for (int i = 0; i <= BC_ETCS_MAX_PROFILE; i++)
        snprintf(set + strlen(set), sizeof set - strlen(set),
                 "%s{\"from_m\": %d, \"speed_kmh\": 100}", i ? ", " : "", 10 * i);
    strcat(set, "]");
    expect_error(EDITED(&s, LAMBDA_CASE, set), -ERANGE, "track.mrsp", "65 entries");
    strcpy(strrchr(set, '{') - 2, "]"); /* drop ", {...}": 64 entries, the maximum */
    parse_ok(EDITED(&s, LAMBDA_CASE, set));
    assert_int_equal(s.track.n_mrsp, BC_ETCS_MAX_PROFILE);
}

static void exactly_one_of_lambda_or_gamma(void **state)
{
    (void)state;
    bc_scenario s;
    expect_error(EDITED(&s, LAMBDA_CASE, "train.gamma={}"), -EINVAL, "train",
                 "has both lambda and gamma");
    expect_error(EDITED(&s, LAMBDA_CASE, "-train.lambda"), -EINVAL, "train",
                 "has neither lambda nor gamma");
}

static void correction_factors_of_a_gamma_train_are_rejected(void **state)
{
    (void)state;
    bc_scenario s;
    expect_error(EDITED(&s, GAMMA_CASE, "train.kv_int=1"), -EINVAL, "train.kv_int",
                 "not allowed for a gamma train");
    expect_error(EDITED(&s, GAMMA_CASE, "train.kt_int=1"), -EINVAL, "train.kt_int",
                 "not allowed for a gamma train");
}

/* docs/etcs.md 2.1: 30 <= lambda <= 250 %, V_max <= 200 km/h, L <= 900 / 1500 m. */
static void lambda_outside_the_conversion_model_is_rejected(void **state)
{
    (void)state;
    bc_scenario s;
    expect_error(EDITED(&s, LAMBDA_CASE, "train.lambda.brake_percentage=251"), -ERANGE,
                 "train.lambda.brake_percentage", "outside the conversion model");
    expect_error(EDITED(&s, LAMBDA_CASE, "train.lambda.brake_percentage=29"), -ERANGE,
                 "train.lambda.brake_percentage", "outside the conversion model");
    expect_error(EDITED(&s, LAMBDA_CASE, "train.max_speed_kmh=205"), -ERANGE, "train.max_speed_kmh",
                 "outside the conversion model");
    expect_error(EDITED(&s, LAMBDA_CASE, "train.length_m=901"), -ERANGE, "train.length_m",
                 "outside the conversion model");
    /* the limits themselves are inside; freight trains may be 1500 m long */
    parse_ok(EDITED(&s, LAMBDA_CASE, "train.lambda.brake_percentage=250", "train.max_speed_kmh=200",
                    "train.length_m=900"));
    parse_ok(EDITED(&s, "lambda-frinp-100.json", "train.length_m=1500"));
    expect_error(EDITED(&s, "lambda-frinp-100.json", "train.length_m=1501"), -ERANGE,
                 "train.length_m", "at most 1500 m");
    /* a gamma train has no such limit */
    parse_ok(EDITED(&s, GAMMA_CASE, "train.max_speed_kmh=300", "train.length_m=2000"));
}

static void kv_int_a_and_b_need_the_same_speed_steps(void **state)
{
    (void)state;
    bc_scenario s;
    expect_error(EDITED(&s, LAMBDA_CASE,
                        "train.kv_int.b=[{\"v_from_kmh\": 0, \"k\": 1}, {\"v_from_kmh\": 100, "
                        "\"k\": 0.9}]"),
                 -EINVAL, "train.kv_int.b", "2 steps, a has 1");
    expect_error(EDITED(&s, LAMBDA_CASE,
                        "train.kv_int.a=[{\"v_from_kmh\": 0, \"k\": 1}, {\"v_from_kmh\": 100, "
                        "\"k\": 0.9}]",
                        "train.kv_int.b=[{\"v_from_kmh\": 0, \"k\": 1}, {\"v_from_kmh\": 110, "
                        "\"k\": 0.9}]"),
                 -EINVAL, "train.kv_int.b[1].v_from_kmh", "differs from a[1].v_from_kmh (100)");
    expect_error(EDITED(&s, LAMBDA_CASE, "train.kv_int.a_nvp23_mps2=1"), -EINVAL,
                 "train.kv_int.a_nvp23_mps2", "not greater than a_nvp12_mps2");
    expect_error(EDITED(&s, LAMBDA_CASE, "train.lambda.brake_position=\"freight_G\""), -EINVAL,
                 "train.kv_int", "conventional-passenger set");
}

static void target_must_lie_ahead_of_the_front(void **state)
{
    (void)state;
    bc_scenario s;
    expect_error(EDITED(&s, LAMBDA_CASE, "train_state.front_m=7000"), -EINVAL, "track.target.eoa_m",
                 "7000 is not ahead of train_state.front_m (7000)");
    expect_error(EDITED(&s, LAMBDA_CASE, "-track.release_speed",
                        "track.target={\"kind\": \"loa\", \"location_m\": -5, \"speed_kmh\": 40}"),
                 -EINVAL, "track.target.location_m", "not ahead");
}

static void svl_in_rear_of_the_eoa_is_rejected(void **state)
{
    (void)state;
    bc_scenario s;
    expect_error(EDITED(&s, LAMBDA_CASE, "track.target.svl_m=6999.5"), -EINVAL,
                 "track.target.svl_m", "6999.5 is less than eoa_m (7000)");
}

static void mrsp_target_needs_the_mrsp_to_drop_there(void **state)
{
    (void)state;
    bc_scenario s;
    expect_error(
        EDITED(&s, LAMBDA_CASE, "-track.release_speed",
               "track.target={\"kind\": \"mrsp\", \"location_m\": 4000, \"speed_kmh\": 90}"),
        -EINVAL, "track.target.speed_kmh", "the MRSP does not drop to 90 km/h at 4000 m");
}

static void release_speed_only_with_an_eoa_svl_target(void **state)
{
    (void)state;
    bc_scenario s;
    expect_error(EDITED(&s, LAMBDA_CASE,
                        "track.target={\"kind\": \"loa\", \"location_m\": 50, \"speed_kmh\": 40}"),
                 -EINVAL, "track.release_speed", "not allowed with a loa target");
    expect_error(EDITED(&s, LAMBDA_CASE, "track.release_speed={\"kind\": \"onboard\"}"), -EINVAL,
                 "track.release_speed.t41_s", "missing, but track.level is 1");
}

static void baseline_is_required_and_known(void **state)
{
    (void)state;
    bc_scenario s;
    expect_error(EDITED(&s, LAMBDA_CASE, "-options.baseline"), -EINVAL, "options.baseline",
                 "missing");
    expect_error(EDITED(&s, LAMBDA_CASE, "options.baseline=\"3.4.0\""), -EINVAL, "options.baseline",
                 "unknown name \"3.4.0\" (expected one of: 3.3.0, 4.0.0)");
}

static void guidance_needs_the_normal_service_model(void **state)
{
    (void)state;
    bc_scenario s;
    expect_error(EDITED(&s, LAMBDA_CASE, "national_values.Q_NVGUIPERM=true"), -EINVAL,
                 "train.normal_service", "missing, but national_values.Q_NVGUIPERM is true");
}

static void inconsistent_train_data_are_rejected(void **state)
{
    (void)state;
    bc_scenario s;
    expect_error(EDITED(&s, GAMMA_CASE, "train.gamma.service.t_react_s=3"), -EINVAL,
                 "train.gamma.service.t_react_s", "3 is greater than t_build_up_s (2.5)");
    expect_error(EDITED(&s, LAMBDA_CASE, "train.antenna_offset_m=701"), -EINVAL,
                 "train.antenna_offset_m", "greater than length_m (700)");
    expect_error(EDITED(&s, LAMBDA_CASE, "track.reduced_adhesion=[{\"from_m\": 9, \"to_m\": 8}]"),
                 -EINVAL, "track.reduced_adhesion[0].to_m", "8 is less than from_m (9)");
    expect_error(EDITED(&s, GAMMA_CASE, "track.special_brake_inhibition={\"from_m\": 10}"), -EINVAL,
                 "track.special_brake_inhibition", "no train.gamma.inhibited");
}

static void messages_stay_on_one_line(void **state)
{
    (void)state;
    bc_scenario s;
    int rc = EDITED(&s, LAMBDA_CASE, "train.a\nb=1");
    assert_int_equal(rc, -EINVAL);
    assert_null(strchr(err, '\n'));
    assert_non_null(strstr(err, "case.json: train.a?b: unknown key"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(all_reference_scenarios_parse),
        cmocka_unit_test(lambda_pasinp_100_is_read_in_si_units),
        cmocka_unit_test(gamma_frinp_is_read_in_si_units),
        cmocka_unit_test(reading_a_file_equals_parsing_its_text),
        cmocka_unit_test(absent_fields_take_their_defaults),
        cmocka_unit_test(lrbg_defaults_follow_front_and_q_nvlocacc),
        cmocka_unit_test(null_a_nvmaxredadh_is_nan_and_other_values_are_read),
        cmocka_unit_test(speed_step_keys_are_stored_in_mps_and_length_keys_in_m),
        cmocka_unit_test(gamma_inhibited_set_and_inhibition_zone_are_read),
        cmocka_unit_test(normal_service_is_read_with_kn_defaults),
        cmocka_unit_test(release_speed_kinds_are_read),
        cmocka_unit_test(loa_and_mrsp_targets_are_read),
        cmocka_unit_test(long_name_and_source_are_truncated_silently),
        cmocka_unit_test(comment_keys_are_ignored_everywhere),
        cmocka_unit_test(missing_file_is_enoent_naming_the_file),
        cmocka_unit_test(invalid_json_reports_line_and_column),
        cmocka_unit_test(failed_parse_leaves_the_scenario_untouched),
        cmocka_unit_test(wrong_format_is_rejected),
        cmocka_unit_test(unknown_keys_are_rejected_with_their_path),
        cmocka_unit_test(missing_required_fields_are_named),
        cmocka_unit_test(wrong_types_are_rejected),
        cmocka_unit_test(out_of_range_values_are_erange),
        cmocka_unit_test(step_list_keys_must_increase),
        cmocka_unit_test(step_list_must_start_at_exactly_zero),
        cmocka_unit_test(step_lists_hold_at_most_7_or_5_entries),
        cmocka_unit_test(location_lists_must_increase),
        cmocka_unit_test(profiles_beyond_the_maximum_are_rejected),
        cmocka_unit_test(exactly_one_of_lambda_or_gamma),
        cmocka_unit_test(correction_factors_of_a_gamma_train_are_rejected),
        cmocka_unit_test(lambda_outside_the_conversion_model_is_rejected),
        cmocka_unit_test(kv_int_a_and_b_need_the_same_speed_steps),
        cmocka_unit_test(target_must_lie_ahead_of_the_front),
        cmocka_unit_test(svl_in_rear_of_the_eoa_is_rejected),
        cmocka_unit_test(mrsp_target_needs_the_mrsp_to_drop_there),
        cmocka_unit_test(release_speed_only_with_an_eoa_svl_target),
        cmocka_unit_test(baseline_is_required_and_known),
        cmocka_unit_test(guidance_needs_the_normal_service_model),
        cmocka_unit_test(inconsistent_train_data_are_rejected),
        cmocka_unit_test(messages_stay_on_one_line),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
