/* A train file's gamma model in place of an ETCS train's braking
 * description (lib/montecarlo/train_model.h): the one composition `bcurve curves
 * --train` and brakecurved's train.file use, and the checks of both. Train
 * sim-feeds/trains/korail-7600-20flat.json, ETCS train of
 * tests/data/etcs/gamma-frinp.json (freight_P, 180 km/h, M_NVEBCL
 * 99.999999). */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include "bc_assert.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>

#include "montecarlo/montecarlo.h"
#include "montecarlo/train_model.h"
#include "io/scenario.h"
#include "ref_util.h"

#define KORAIL "sim-feeds/trains/korail-7600-20flat.json"
#define SCENARIO BC_ETCS_REF_DIR "/gamma-frinp.json"

static const bc_gamma_train_model_names names = {"korail.json", "s.json",
                                                 "s.json: national_values.M_NVEBCL"};

typedef struct fixture {
    bc_train *t;
    bc_scenario sc;
    bc_gamma_train_model m;
    char err[512];
} fixture;

static int setup(void **state)
{
    fixture *f = calloc(1, sizeof *f);
    assert_non_null(f);
    f->t = ref_load_train(KORAIL, NULL, 0);
    char err[512];
    int rc = bc_scenario_read(SCENARIO, &f->sc, err, sizeof err);
    if (rc < 0)
        fail_msg("%s", err);
    *state = f;
    return 0;
}

static int teardown(void **state)
{
    fixture *f = *state;
    free(f->t);
    free(f);
    return 0;
}

/* The result is exactly the documented composition: the deployed model up
 * to the ETCS train's maximum speed, seed 1, the level's model applied with
 * the train file's length; the brake position stays (bit-identical, so
 * tolerance 0). */
static void the_model_is_the_derivation_at_the_level_applied(void **state)
{
    fixture *f = *state;
    bc_etcs_train tr = f->sc.train;
    int rc =
        bc_gamma_train_model_replace(f->t, 99.999999, &names, &tr, &f->m, f->err, sizeof f->err);
    if (rc != 0)
        print_error("%s\n", f->err);
    assert_int_equal(rc, 0);
    assert_int_equal(f->m.level, 8); /* 1 - 10^-8 */
    assert_int_equal(f->m.position, BC_BRAKE_POSITION_FREIGHT_P);
    assert_near(f->m.length_m, f->t->length_m, 0.0);
    assert_int_equal(f->m.params.seed, BC_GAMMA_TRAIN_SEED);
    assert_near(f->m.params.v_max_mps, f->sc.train.max_speed_mps, 0.0);
    assert_int_equal(tr.kind, BC_TRAIN_GAMMA);
    assert_near(tr.length_m, f->t->length_m, 0.0);

    /* the deployed model: Kdry_rst at the level refitted to full simulated
     * stops (docs/margins.md), the same bits for any thread count */
    bc_gamma_physics *g = malloc(sizeof *g);
    assert_non_null(g);
    assert_int_equal(bc_mc_deployed_model(f->t, f->sc.train.max_speed_mps, 8, 1, g, NULL), 0);
    assert_int_equal(f->m.derivation.method, BC_MC_CHECK_IMPORTANCE);
    assert_false(g->kdry_extrapolated[8]);
    bc_etcs_train want = f->sc.train;
    assert_int_equal(bc_gamma_physics_apply(g, 8, f->t->length_m, &want), 0);
    assert_memory_equal(&tr.gamma, &want.gamma, sizeof want.gamma);
    assert_memory_equal(&f->m.model.kdry_rst, &g->kdry_rst, sizeof g->kdry_rst);
    free(g);
}

/* A refusal names the file, the field and the value, and leaves the ETCS
 * train as it was. */
static void refused(fixture *f, const bc_train *t, double pct, bc_etcs_train *tr, int rc_want,
                    const char *const *parts)
{
    const bc_etcs_train before = *tr;
    f->err[0] = '\0';
    int rc = bc_gamma_train_model_replace(t, pct, &names, tr, &f->m, f->err, sizeof f->err);
    assert_int_equal(rc, rc_want);
    for (const char *const *p = parts; *p; p++) {
        if (!strstr(f->err, *p))
            fail_msg("'%s' lacks '%s'", f->err, *p);
    }
    assert_memory_equal(tr, &before, sizeof before);
}

static void a_level_that_is_not_one_of_the_ten_is_refused(void **state)
{
    fixture *f = *state;
    bc_etcs_train tr = f->sc.train;
    refused(f, f->t, 97.0, &tr, -EINVAL,
            (const char *const[]){"s.json: national_values.M_NVEBCL: 97 ", "99.9999999", NULL});
    refused(f, f->t, 99.95, &tr, -EINVAL, (const char *const[]){"99.95", NULL});
}

/* bcurve's checks, now the daemon's too: the ETCS train's maximum speed, the
 * train file's length, the antenna offset within it. */
static void speed_length_and_antenna_out_of_range_are_refused(void **state)
{
    fixture *f = *state;
    bc_etcs_train tr = f->sc.train;
    tr.max_speed_mps = bc_kmh_to_mps(510.0);
    refused(f, f->t, 99.999999, &tr, -ERANGE,
            (const char *const[]){"s.json: train.max_speed_kmh: 510 ", "500", NULL});
    tr = f->sc.train;
    tr.antenna_offset_m = f->t->length_m + 1.0;
    refused(f, f->t, 99.999999, &tr, -ERANGE,
            (const char *const[]){"s.json: train.antenna_offset_m: ", "korail.json", NULL});
    tr = f->sc.train;
    bc_train *longer = malloc(sizeof *longer);
    assert_non_null(longer);
    *longer = *f->t;
    longer->length_m = 4095.5;
    refused(f, longer, 99.999999, &tr, -ERANGE,
            (const char *const[]){"korail.json: train length 4095.5 m", "(0, 4095]", NULL});
    free(longer);
}

/* At adhesion mu0 0.1 the locomotive's force at mean friction reaches its
 * adhesion limit: the derivation refuses (as test_gamma_physics's
 * adhesion_limited_train_is_refused) and the message says why. */
static void a_train_the_derivation_refuses_is_named_with_the_reason(void **state)
{
    fixture *f = *state;
    const char *const sets[] = {"adhesion.mu0=0.1"};
    bc_train *t = ref_load_train(KORAIL, sets, 1);
    bc_etcs_train tr = f->sc.train;
    refused(f, t, 99.999999, &tr, -EDOM,
            (const char *const[]){"korail.json: no gamma braking model up to 180 km/h", "adhesion",
                                  NULL});
    free(t);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(the_model_is_the_derivation_at_the_level_applied),
        cmocka_unit_test(a_level_that_is_not_one_of_the_ten_is_refused),
        cmocka_unit_test(speed_length_and_antenna_out_of_range_are_refused),
        cmocka_unit_test(a_train_the_derivation_refuses_is_named_with_the_reason),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
