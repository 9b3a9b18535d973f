/* lib/sweep: the ride numerics of the data-generation study (docs/model.md
 * section 8, docs/sweep.md), its grid, shards and profile reader. */
#include <errno.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "bc_assert.h"

#include "physics/units.h"
#include "sweep/grid.h"
#include "sweep/profile.h"
#include "sweep/sweep.h"

static bc_sweep_profile *profile_of(const char *text)
{
    bc_sweep_profile *p = malloc(sizeof *p);
    assert_non_null(p);
    char err[BC_SWEEP_PROFILE_ERR_MAX];
    int rc = bc_sweep_profile_parse(text, strlen(text), "test", p, err, sizeof err);
    if (rc != 0)
        fail_msg("%s", err);
    return p;
}

/* A ride with the given profile text and inputs; the caller frees it. */
static bc_sweep_ride *ride_of(const bc_sweep_config *cfg, const bc_sweep_profile *prof,
                              const bc_sweep_pool *pool, int n, double mu, double f_n)
{
    bc_sweep_ride *r = malloc(sizeof *r);
    assert_non_null(r);
    bc_sweep_ride_input in = {.n_wagons = n, .mu = mu, .f_trac_max_n = f_n};
    assert_int_equal(bc_sweep_ride_init(r, cfg, prof, pool, &in, 7), 0);
    return r;
}

static void step1(bc_sweep_ride *r)
{
    bc_sweep_event ev;
    bc_sweep_ride_advance(r, 1, &ev);
}

static void pool_reproducible_and_in_range(void **state)
{
    (void)state;
    bc_sweep_pool *a = malloc(sizeof *a), *b = malloc(sizeof *b), *c = malloc(sizeof *c);
    bc_sweep_pool_init(a, 42);
    bc_sweep_pool_init(b, 42);
    bc_sweep_pool_init(c, 43);
    assert_memory_equal(a, b, sizeof *a);
    assert_memory_not_equal(a, c, sizeof *a);
    double mean = 0.0, emean = 0.0;
    for (int i = 0; i < BC_SWEEP_POOL_SIZE; i++) {
        double m = a->wagon[i].mass_kg, e = a->wagon[i].efficiency;
        assert_true(m >= 12000.0 && m <= 90000.0);
        assert_true(fmod(m, 100.0) == 0.0);
        assert_true(e >= 0.75 && e < 0.95);
        mean += m / BC_SWEEP_POOL_SIZE;
        emean += e / BC_SWEEP_POOL_SIZE;
    }
    /* uniform 12..90 t: mean 51 t, sd 78 / sqrt(12) = 22.5 t, standard error
     * of a 500-wagon mean 1.0 t: 4 standard errors */
    assert_near(mean, 51000.0, 4000.0);
    /* uniform 0.75..0.95: sd 0.2 / sqrt(12) = 0.0577, se 0.0026: 4 se */
    assert_near(emean, 0.85, 0.0104);
    free(a);
    free(b);
    free(c);
}

/* The configuration, profile and pool a test rides with. */
typedef struct world {
    bc_sweep_config cfg;
    bc_sweep_profile *prof;
    bc_sweep_pool *pool;
} world;

static void world_init(world *w, double duration_s, const char *profile_text, uint64_t pool_seed)
{
    bc_sweep_config_default(&w->cfg);
    w->cfg.duration_s = duration_s;
    w->prof = profile_of(profile_text);
    w->pool = malloc(sizeof *w->pool);
    assert_non_null(w->pool);
    bc_sweep_pool_init(w->pool, pool_seed);
}

static void world_free(world *w)
{
    free(w->prof);
    free(w->pool);
}

/* Speeds up to 36 km/h, a slowing, a stop, a restart. */
static const char *const short_profile = "t_s,v_max_kmh\n0,36\n60,18\n120,0\n200,30\n";

static void controller_never_brakes_and_tractions(void **state)
{
    (void)state;
    world w;
    world_init(&w, 300.0, short_profile, 1);
    bc_sweep_ride *r = ride_of(&w.cfg, w.prof, w.pool, 40, 0.2, 300e3);
    int braked = 0, tracted = 0;
    while (bc_sweep_ride_step(r) < bc_sweep_ride_steps(r)) {
        int brake_cmd = r->p_cmd_bar < w.cfg.phys.p_running_bar;
        int trac_cmd = r->f_trac_n > 0.0;
        assert_false(brake_cmd && trac_cmd);
        braked |= brake_cmd;
        tracted |= trac_cmd;
        step1(r);
    }
    assert_true(braked && tracted); /* both were needed on this profile */
    free(r);
    world_free(&w);
}

/* Run a 40-wagon ride at dt = 1 ms: at t = 60 s the limit drops to 0 from
 * 36 km/h, the controller vents the pipe to full service at once. */
typedef struct crossing {
    double t_cross_s[BC_SWEEP_MAX_WAGONS];
    double p_bc_at_2s[BC_SWEEP_MAX_WAGONS];
    double max_rise_bar, max_fall_bar;
} crossing;

static void full_service_at_60s(double mu, bc_sweep_ride **ret_r, crossing *c,
                                bc_sweep_profile **ret_prof, bc_sweep_pool **ret_pool)
{
    bc_sweep_config cfg;
    bc_sweep_config_default(&cfg);
    cfg.dt_s = 1e-3;
    cfg.duration_s = 70.0;
    bc_sweep_profile *prof = profile_of("t_s,v_max_kmh\n0,36\n60,0\n");
    bc_sweep_pool *pool = malloc(sizeof *pool);
    bc_sweep_pool_init(pool, 3);
    bc_sweep_ride *r = ride_of(&cfg, prof, pool, 40, mu, 400e3);
    const double mid = 0.5 * (cfg.phys.p_running_bar + cfg.phys.p_full_service_bar);
    double prev_bp[BC_SWEEP_MAX_WAGONS], prev_bc[BC_SWEEP_MAX_WAGONS];
    for (int k = 0; k < 40; k++) {
        c->t_cross_s[k] = -1.0;
        prev_bp[k] = r->p_bp_bar[k];
        prev_bc[k] = 0.0;
    }
    c->max_rise_bar = c->max_fall_bar = 0.0;
    while (r->t_s < 67.0 - 1e-9) { /* the tail wagon is full at 66.81 s */
        step1(r);
        for (int k = 0; k < 40; k++) {
            double p = r->p_bp_bar[k];
            if (c->t_cross_s[k] < 0.0 && p < mid) /* linear between the two samples */
                c->t_cross_s[k] = r->t_s - cfg.dt_s * (mid - p) / (prev_bp[k] - p);
            prev_bp[k] = p;
            double d = r->p_bc_bar[k] - prev_bc[k];
            if (d > c->max_rise_bar)
                c->max_rise_bar = d;
            if (-d > c->max_fall_bar)
                c->max_fall_bar = -d;
            prev_bc[k] = r->p_bc_bar[k];
            if (fabs(r->t_s - 62.0) < 0.5e-3)
                c->p_bc_at_2s[k] = r->p_bc_bar[k];
        }
    }
    *ret_r = r;
    *ret_prof = prof;
    *ret_pool = pool;
}

static void pipe_delay_is_position_over_250_mps(void **state)
{
    (void)state;
    bc_sweep_ride *r;
    bc_sweep_profile *prof;
    bc_sweep_pool *pool;
    crossing c;
    full_service_at_60s(0.3, &r, &c, &prof, &pool);
    for (int k = 0; k < 40; k++) {
        assert_true(c.t_cross_s[k] > 0.0);
        /* 18 k m / 250 m/s after the front; the wagon samples the front's
         * piecewise-linear history, so within one step (1 ms) */
        assert_near(c.t_cross_s[k] - c.t_cross_s[0], 18.0 * k / 250.0, 1e-3);
    }
    /* the front crosses the mid-pressure half a step before the command
     * step at 60 s (the history is linear between steps) */
    assert_near(c.t_cross_s[0], 60.0 - 0.5e-3, 1e-9);
    free(r);
    free(prof);
    free(pool);
}

static void cylinder_fill_is_rate_limited(void **state)
{
    (void)state;
    bc_sweep_ride *r;
    bc_sweep_profile *prof;
    bc_sweep_pool *pool;
    crossing c;
    full_service_at_60s(0.3, &r, &c, &prof, &pool);
    const bc_sweep_physics *p = &r->cfg.phys;
    const double rise = p->p_cyl_max_bar / p->cyl_fill_s * 1e-3;
    /* never faster than 3.8 bar / 4 s (1e-12: rounding of the clamp) */
    assert_true(c.max_rise_bar <= rise * (1.0 + 1e-12));
    assert_true(c.max_rise_bar >= rise * (1.0 - 1e-12)); /* and the limit is reached */
    /* the front wagon fills from its first step at 60 s: 2001 steps of
     * 0.95 mbar by 62 s = 1.90095 bar (hand calculation), to 1e-9 */
    assert_near(c.p_bc_at_2s[0], 2001 * rise, 1e-9);
    /* wagon k starts 0.072 k s later: 0.95 bar/s less per second of delay,
     * within one step */
    assert_near(c.p_bc_at_2s[20], c.p_bc_at_2s[0] - 0.95 * 20 * 0.072, 2 * rise);
    assert_true(c.p_bc_at_2s[39] == 0.0); /* 2.81 s: not reached yet at 2 s */
    free(r);
    free(prof);
    free(pool);
}

static void adhesion_limit_caps_brake_force(void **state)
{
    (void)state;
    bc_sweep_ride *r;
    bc_sweep_profile *prof;
    bc_sweep_pool *pool;
    crossing c;
    /* mu = 0.05: 0.05 g = 0.49 m/s^2 < efficiency x 1.0 m/s^2 of every
     * wagon at full cylinder: every wagon is at the limit mu m g */
    full_service_at_60s(0.05, &r, &c, &prof, &pool);
    for (int k = 0; k < 40; k++) {
        double cap = 0.05 * r->mass_kg_k[k] * BC_G_MPS2;
        assert_true(r->p_bc_bar[k] == r->cfg.phys.p_cyl_max_bar);
        assert_near(r->f_brake_n[k], cap, 1e-9 * cap);
    }
    free(r);
    free(prof);
    free(pool);
    /* mu = 0.3: no wagon reaches the limit: F = efficiency m 1.0 m/s^2 */
    full_service_at_60s(0.3, &r, &c, &prof, &pool);
    for (int k = 0; k < 40; k++) {
        double f = r->efficiency_k[k] * r->mass_kg_k[k] * 1.0;
        assert_near(r->f_brake_n[k], f, 1e-9 * f);
        assert_true(f < 0.3 * r->mass_kg_k[k] * BC_G_MPS2);
    }
    free(r);
    free(prof);
    free(pool);
}

static void adhesion_limit_caps_traction(void **state)
{
    (void)state;
    world w;
    world_init(&w, 30.0, "t_s,v_max_kmh\n0,100\n", 1);
    /* one wagon, mu 0.05: mu m g is far below 400 kN */
    bc_sweep_ride *r = ride_of(&w.cfg, w.prof, w.pool, 1, 0.05, 400e3);
    double cap = 0.05 * r->mass_kg * BC_G_MPS2;
    assert_near(r->f_trac_n, cap, 1e-9 * cap);
    assert_true(r->trac_limited);
    free(r);
    /* 40 wagons, mu 0.5: the traction is F_max */
    r = ride_of(&w.cfg, w.prof, w.pool, 40, 0.5, 250e3);
    assert_near(r->f_trac_n, 250e3, 1e-6);
    free(r);
    world_free(&w);
}

static void energy_and_distance_are_consistent(void **state)
{
    (void)state;
    world w;
    world_init(&w, 250.0, short_profile, 5);
    bc_sweep_ride *r = ride_of(&w.cfg, w.prof, w.pool, 25, 0.08, 350e3);
    double s_check = 0.0;
    while (bc_sweep_ride_step(r) < bc_sweep_ride_steps(r)) {
        double v0 = r->v_mps, a = r->a_mps2;
        step1(r);
        if (v0 > 0.0 && r->v_mps == 0.0 && v0 + a * w.cfg.dt_s < 0.0)
            s_check += v0 * v0 / (-2.0 * a); /* the cut step stops exactly */
        else
            s_check += 0.5 * (v0 + r->v_mps) * w.cfg.dt_s; /* the scheme is the trapezoid */
    }
    bc_sweep_summary s;
    bc_sweep_event ev;
    int open;
    bc_sweep_ride_summary(r, &s, &ev, &open);
    /* every step's work M_e a ds is exactly its kinetic-energy change, so the
     * works add up to 1/2 M_e v^2 (relative 1e-9: rounding over 2500 steps) */
    double ke = 0.5 * r->mass_e_kg * s.v_end_mps * s.v_end_mps;
    assert_true(s.v_end_mps > 5.0 && s.e_brake_j > 0.0 && s.e_res_j > 0.0);
    assert_near(s.e_trac_j - s.e_brake_j - s.e_res_j, ke, 1e-9 * s.e_trac_j);
    assert_near(s.distance_m, s_check, 1e-9 * s.distance_m);
    assert_true(s.n_events == 2); /* the slowing at 60 s and the stop at 120 s */
    free(r);
    world_free(&w);
}

static void braking_events_are_recorded(void **state)
{
    (void)state;
    world w;
    world_init(&w, 300.0, short_profile, 1);
    bc_sweep_ride *r = ride_of(&w.cfg, w.prof, w.pool, 10, 0.3, 300e3);
    bc_sweep_event ev[4];
    int n = 0;
    while (bc_sweep_ride_step(r) < bc_sweep_ride_steps(r) && n < 4)
        if (bc_sweep_ride_advance(r, bc_sweep_ride_steps(r), &ev[n]) == 1)
            n++;
    assert_int_equal(n, 2);
    /* the first opens when the limit drops to 18 km/h at 60 s, the second
     * at the stop order at 120 s and ends stopped */
    assert_near(ev[0].t_start_s, 60.0, 1e-9);
    assert_near(ev[0].v_limit_mps, 5.0, 1e-12);
    assert_true(ev[0].v_initial_mps > 9.0 && ev[0].complete && !ev[0].stopped);
    assert_near(ev[1].t_start_s, 120.0, 1e-9);
    assert_true(ev[1].stopped && ev[1].v_final_mps == 0.0 && ev[1].complete);
    assert_true(ev[1].peak_decel_mps2 > 0.3 && ev[1].distance_m > 0.0);
    free(r);
    world_free(&w);
}

static void skipping_released_steps_is_exact(void **state)
{
    (void)state;
    world w;
    world_init(&w, 300.0, short_profile, 9);
    bc_sweep_ride *a = ride_of(&w.cfg, w.prof, w.pool, 33, 0.07, 210e3);
    w.cfg.skip_released = 0;
    bc_sweep_ride *b = ride_of(&w.cfg, w.prof, w.pool, 33, 0.07, 210e3);
    bc_sweep_event ev;
    while (bc_sweep_ride_advance(a, 1000000, &ev) == 1)
        ;
    while (bc_sweep_ride_advance(b, 1000000, &ev) == 1)
        ;
    bc_sweep_summary sa, sb;
    int oa, ob;
    bc_sweep_ride_summary(a, &sa, &ev, &oa);
    bc_sweep_ride_summary(b, &sb, &ev, &ob);
    assert_memory_equal(&sa, &sb, sizeof sa); /* bit-identical */
    assert_memory_equal(a->p_bc_bar, b->p_bc_bar, sizeof a->p_bc_bar);
    assert_true(sa.t_braking_s > 0.0);
    free(a);
    free(b);
    world_free(&w);
}

static void consist_depends_on_the_ride_only(void **state)
{
    (void)state;
    world w;
    world_init(&w, 3600.0, short_profile, 11);
    bc_sweep_ride *a = ride_of(&w.cfg, w.prof, w.pool, 40, 0.3, 300e3);
    bc_sweep_ride *b = ride_of(&w.cfg, w.prof, w.pool, 40, 0.3, 300e3);
    bc_sweep_ride *c = ride_of(&w.cfg, w.prof, w.pool, 40, 0.31, 300e3);
    assert_memory_equal(a->mass_kg_k, b->mass_kg_k, sizeof a->mass_kg_k);
    assert_memory_not_equal(a->mass_kg_k, c->mass_kg_k, sizeof a->mass_kg_k);
    /* 40 distinct pool wagons: no two with the same (mass, efficiency) */
    for (int i = 0; i < 40; i++)
        for (int j = i + 1; j < 40; j++)
            assert_false(a->mass_kg_k[i] == a->mass_kg_k[j] &&
                         a->efficiency_k[i] == a->efficiency_k[j]);
    free(a);
    free(b);
    free(c);
    world_free(&w);
}

static void grid_orders_rides_and_shards_cover_it(void **state)
{
    (void)state;
    bc_sweep_axis w, f, t;
    assert_int_equal(bc_sweep_axis_init(&w, 1, 40, 1, 1.0), 0);
    assert_int_equal(bc_sweep_axis_init(&f, 50000, 780000, 10000, 1e6), 0);
    assert_int_equal(bc_sweep_axis_init(&t, 200000000, 399000000, 1000000, 1e6), 0);
    bc_sweep_grid g;
    assert_int_equal(bc_sweep_grid_init(&g, &w, &f, &t), 0);
    assert_true(g.n_rides == 592000); /* 40 x 74 x 200, docs/model.md section 8 */
    bc_sweep_ride_input in;
    bc_sweep_grid_ride(&g, 0, &in);
    assert_int_equal(in.n_wagons, 1);
    assert_true(in.mu == 0.05 && in.f_trac_max_n == 200e3);
    bc_sweep_grid_ride(&g, 41, &in); /* wagons fastest, then traction */
    assert_int_equal(in.n_wagons, 2);
    assert_true(in.mu == 0.05 && in.f_trac_max_n == 201e3);
    bc_sweep_grid_ride(&g, g.n_rides - 1, &in);
    assert_int_equal(in.n_wagons, 40);
    assert_true(in.mu == 0.78 && in.f_trac_max_n == 399e3);
    /* a sub-range gives the same doubles for the same ride */
    bc_sweep_axis f2;
    assert_int_equal(bc_sweep_axis_init(&f2, 300000, 400000, 10000, 1e6), 0);
    assert_true(bc_sweep_axis_value(&f2, 0) == bc_sweep_axis_value(&f, 25));

    const long long totals[] = {0, 1, 7, 592000, 1000000000000LL};
    const long counts[] = {1, 2, 3, 10, 1000};
    for (size_t i = 0; i < sizeof totals / sizeof totals[0]; i++) {
        for (size_t j = 0; j < sizeof counts / sizeof counts[0]; j++) {
            long long next = 0, first, n;
            for (long s = 1; s <= counts[j]; s++) {
                assert_int_equal(bc_sweep_shard_range(totals[i], s, counts[j], &first, &n), 0);
                assert_true(first == next && n >= 0);
                next = first + n;
            }
            assert_true(next == totals[i]);
        }
    }
    long long first, n;
    assert_int_equal(bc_sweep_shard_range(10, 3, 2, &first, &n), -EINVAL);
    assert_int_equal(bc_sweep_shard_range(10, 0, 2, &first, &n), -EINVAL);
    assert_int_equal(bc_sweep_axis_init(&w, 5, 4, 1, 1.0), -EINVAL);
    assert_int_equal(bc_sweep_axis_init(&w, 0, 4, 1, 1.0), 0);
    assert_int_equal(bc_sweep_grid_init(&g, &w, &f, &t), -EINVAL); /* 0 wagons */
}

static void expect_profile_error(const char *text, const char *message)
{
    bc_sweep_profile *p = malloc(sizeof *p);
    char err[BC_SWEEP_PROFILE_ERR_MAX] = "";
    assert_int_equal(bc_sweep_profile_parse(text, strlen(text), "prof.csv", p, err, sizeof err),
                     -EINVAL);
    if (!strstr(err, message))
        fail_msg("error '%s' lacks '%s'", err, message);
    free(p);
}

static void profile_reader(void **state)
{
    (void)state;
    bc_sweep_profile *p = profile_of("# c\n\nt_s,v_max_kmh\r\n0, 72\n10,0 \n");
    assert_int_equal(p->n, 2);
    assert_near(p->v_max_mps[0], 20.0, 1e-12);
    assert_near(bc_sweep_profile_limit_mps(p, 9.99), 20.0, 1e-12);
    assert_near(bc_sweep_profile_limit_mps(p, 10.0), 0.0, 0.0);
    free(p);
    expect_profile_error("t,v\n0,1\n", "prof.csv:1: header 't,v', expected 't_s,v_max_kmh'");
    expect_profile_error("t_s,v_max_kmh\n5,10\n", "prof.csv:2: t_s 5, expected 0");
    expect_profile_error("t_s,v_max_kmh\n0,10\n# x\n20,1\n20,5\n",
                         "prof.csv:5: t_s 20, expected more than the previous 20");
    expect_profile_error("t_s,v_max_kmh\n0,abc\n", "prof.csv:2: v_max_kmh 'abc' is not a number");
    expect_profile_error("t_s,v_max_kmh\n0,500\n", "prof.csv:2: v_max_kmh 500, expected 0..400");
    expect_profile_error("t_s,v_max_kmh\n0\n", "prof.csv:2: row '0', expected two fields");
    expect_profile_error("t_s,v_max_kmh\n0,1,2\n", "prof.csv:2: row '0,1,2' has more than two");
    expect_profile_error("t_s,v_max_kmh\n", "no rows");
    expect_profile_error("", "no header");
}

static void config_check_rejects_bad_values(void **state)
{
    (void)state;
    bc_sweep_config c;
    bc_sweep_config_default(&c);
    assert_int_equal(bc_sweep_config_check(&c), 0);
    c.dt_s = 1e-4; /* the history ring holds 4096 steps: 2.81 s needs dt >= 0.7 ms */
    assert_int_equal(bc_sweep_config_check(&c), -EINVAL);
    bc_sweep_config_default(&c);
    c.phys.p_full_service_bar = 5.0;
    assert_int_equal(bc_sweep_config_check(&c), -EINVAL);
    bc_sweep_config_default(&c);
    c.phys.cyl_fill_s = 0.0;
    assert_int_equal(bc_sweep_config_check(&c), -EINVAL);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(pool_reproducible_and_in_range),
        cmocka_unit_test(controller_never_brakes_and_tractions),
        cmocka_unit_test(pipe_delay_is_position_over_250_mps),
        cmocka_unit_test(cylinder_fill_is_rate_limited),
        cmocka_unit_test(adhesion_limit_caps_brake_force),
        cmocka_unit_test(adhesion_limit_caps_traction),
        cmocka_unit_test(energy_and_distance_are_consistent),
        cmocka_unit_test(braking_events_are_recorded),
        cmocka_unit_test(skipping_released_steps_is_exact),
        cmocka_unit_test(consist_depends_on_the_ride_only),
        cmocka_unit_test(grid_orders_rides_and_shards_cover_it),
        cmocka_unit_test(profile_reader),
        cmocka_unit_test(config_check_rejects_bad_values),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
