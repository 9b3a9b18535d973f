/* The target-list entry (lib/etcs/targets.c): the same limits as each
 * target prepared on its own, every target computed, bounds checked. The
 * track is the ERA case "Lambda PasInP 100%" (tests/data/etcs) with two
 * MRSP decreases added ahead of its EOA. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include "bc_assert.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>

#include "etcs/targets.h"
#include "io/scenario.h"
#include "physics/units.h"

static bc_scenario *scenario_with_three_targets(bc_target t[3])
{
    char err[512];
    bc_scenario *sc = malloc(sizeof *sc);
    assert_non_null(sc);
    if (bc_scenario_read(BC_ETCS_REF_DIR "/lambda-pasinp-100.json", sc, err, sizeof err) < 0)
        fail_msg("%s", err);
    bc_track *tr = &sc->track;
    tr->n_mrsp = 3;
    tr->mrsp[1] = (bc_mrsp_elem){3000.0, bc_kmh_to_mps(120.0)};
    tr->mrsp[2] = (bc_mrsp_elem){5000.0, bc_kmh_to_mps(80.0)};
    sc->state.v_mps = bc_kmh_to_mps(150.0);
    t[0] = (bc_target){
        .kind = BC_TARGET_MRSP, .location_m = 3000.0, .speed_mps = bc_kmh_to_mps(120.0)};
    t[1] =
        (bc_target){.kind = BC_TARGET_MRSP, .location_m = 5000.0, .speed_mps = bc_kmh_to_mps(80.0)};
    t[2] = sc->track.target; /* the EOA/SvL at 7000 m */
    return sc;
}

/* Bit-identical to bc_limits_current on the scenario with that one target:
 * the list entry adds no computation of its own. */
static void each_target_matches_its_own_preparation(void **state)
{
    (void)state;
    bc_target t[3];
    bc_scenario *sc = scenario_with_three_targets(t);
    bc_target_limits *w = malloc(sizeof *w);
    bc_limits_prep *p = malloc(sizeof *p);
    bc_scenario *one = malloc(sizeof *one);
    assert_non_null(w);
    assert_non_null(p);
    assert_non_null(one);
    assert_int_equal(bc_target_limits_rebuild(w, sc, t, 3, sc->state.v_mps, 0.0), 0);
    for (int i = 0; i < 3; i++) {
        *one = *sc;
        one->track.target = t[i];
        if (t[i].kind != BC_TARGET_EOA_SVL)
            one->track.release.kind = BC_RELEASE_NONE;
        bc_limits_row r;
        assert_int_equal(bc_limits_current(p, one, &r, NULL), 0);
        assert_int_equal(w->rc[i], 0);
        assert_memory_equal(&w->row[i], &r, sizeof r);
    }
    /* the MRSP targets have no release speed, the EOA keeps its 30 km/h */
    assert_false(w->prep[0].has_release);
    assert_true(w->prep[2].has_release);
    assert_near(w->prep[2].v_release_mps, bc_kmh_to_mps(30.0), 1e-12);
    free(one);
    free(p);
    free(w);
    free(sc);
}

/* Queries at other speeds use the prepared curves; beyond the prepared
 * speed they are refused, not extrapolated. */
static void query_answers_within_the_prepared_range_only(void **state)
{
    (void)state;
    bc_target t[3];
    bc_scenario *sc = scenario_with_three_targets(t);
    bc_target_limits *w = malloc(sizeof *w);
    assert_non_null(w);
    assert_int_equal(bc_target_limits_rebuild(w, sc, t, 3, bc_kmh_to_mps(160.0), 0.0), 0);
    bc_limits_row r, direct;
    assert_int_equal(bc_target_limits_query(w, 2, bc_kmh_to_mps(100.0), 0.0, &r), 0);
    assert_int_equal(bc_limits_eval(&w->prep[2], bc_kmh_to_mps(100.0), 0.0, &direct), 0);
    assert_memory_equal(&r, &direct, sizeof r);
    /* docs/etcs.md 7.7 worked example: EBD 467.07 m at 100 km/h (ERA tool) */
    assert_near(r.ebd_m, 467.07, 0.25);
    assert_int_equal(bc_target_limits_query(w, 2, bc_kmh_to_mps(400.0), 0.0, &r), -ERANGE);
    assert_int_equal(bc_target_limits_query(w, 3, bc_kmh_to_mps(100.0), 0.0, &r), -EINVAL);
    assert_int_equal(bc_target_limits_query(w, -1, bc_kmh_to_mps(100.0), 0.0, &r), -EINVAL);
    free(w);
    free(sc);
}

static void target_count_is_bounded(void **state)
{
    (void)state;
    bc_target t[3];
    bc_scenario *sc = scenario_with_three_targets(t);
    bc_target_limits *w = malloc(sizeof *w);
    assert_non_null(w);
    assert_int_equal(bc_target_limits_rebuild(w, sc, t, 0, 0.0, 0.0), -EINVAL);
    assert_int_equal(bc_target_limits_rebuild(w, sc, t, BC_TARGETS_MAX + 1, 0.0, 0.0), -EINVAL);
    free(w);
    free(sc);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(each_target_matches_its_own_preparation),
        cmocka_unit_test(query_answers_within_the_prepared_range_only),
        cmocka_unit_test(target_count_is_bounded),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
