/* Tests of derived gamma models (test_montecarlo_derive.c,
 * test_montecarlo_failures.c): a derived model checked from one speed. */
#ifndef BC_TESTS_MC_CHECK_UTIL_H
#define BC_TESTS_MC_CHECK_UTIL_H

#include "gamma/gamma_physics.h"
#include "montecarlo/montecarlo.h"
#include "physics/units.h"

/* Check model g at level from v0_kmh with p's sources (2000 stops on
 * streams of `seed`, cross-entropy stages of 500): *ret_curve_m the
 * model's distance; fails the test, naming the derivation seed, when the
 * check's bound is above 1 - c. Returns the bound. */
static inline double mc_check_derived(const bc_train *t, const bc_mc_params *p,
                                      const bc_gamma_physics *g, int level, double v0_kmh,
                                      uint64_t derive_seed, uint64_t seed, double *ret_curve_m)
{
    bc_mc_params pc = *p;
    pc.v0_mps = bc_kmh_to_mps(v0_kmh);
    pc.n_runs = 2000;
    pc.seed = seed;
    bc_mc_check_params cp;
    bc_mc_check_params_default(&cp);
    cp.level = level;
    cp.pilot_runs = 500;
    assert_int_equal(
        bc_gamma_step_distance_m(&g->emergency, &g->kdry_rst[level], pc.v0_mps, &cp.curve_m), 0);
    *ret_curve_m = cp.curve_m;
    bc_mc_check c;
    assert_int_equal(bc_mc_check_curve(t, &pc, &cp, &c), 0);
    if (!c.holds)
        fail_msg("derivation seed %llu from %g km/h: model %.2f m, P %.3g, bound %.3g%s",
                 (unsigned long long)derive_seed, v0_kmh, cp.curve_m, c.exceed_p, c.exceed_upper,
                 c.degenerate ? " (degenerate)" : "");
    return c.exceed_upper;
}

#endif
