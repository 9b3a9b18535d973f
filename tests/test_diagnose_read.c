/* bcurve diagnose reading runs as loggers write them (docs/diagnose.md,
 * "Reading runs"): the brake command found in a file of any time origin,
 * the emergency/service decision without an emergency column, and the AR(1)
 * noise over uneven sample steps. The runs are bc_dg_synth runs of the
 * ADE 19 model (sim-feeds/trains/ade19.json), so the true command time is
 * known exactly. */
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <setjmp.h>
#include <cmocka.h>

#include "bc_assert.h"
#include "diagnose/diagnose.h"
#include "diagnose/synth.h"
#include "io/train_file.h"
#include "stats/rng.h"

static bc_train ade19;
static char err[BC_DG_ERR_MAX];

static int setup(void **state)
{
    (void)state;
    char e[512];
    int rc = bc_train_file_read(BC_SOURCE_DIR "/sim-feeds/trains/ade19.json", NULL, 0, &ade19, e,
                                sizeof e);
    if (rc < 0)
        print_error("%s\n", e);
    return rc < 0 ? -1 : 0;
}

/* A synthetic run (t = 0 at the command) with sample step sample_s. */
static void synth(bc_brake_mode mode, double v0_kmh, int noisy, int pressure, double sample_s,
                  bc_measured_run *ret)
{
    bc_dg_synth p;
    bc_dg_synth_default(&p);
    p.mode = mode;
    p.demand = 1.0;
    p.v0_mps = v0_kmh / 3.6;
    p.pressure = pressure;
    p.sample_s = sample_s;
    if (!noisy)
        memset(&p.noise, 0, sizeof p.noise);
    assert_int_equal(bc_dg_synth_run(&ade19, &p, ret), 0);
}

static void meta(bc_measured_run *m, const char *key, const char *value)
{
    bc_measured_meta *x = &m->meta[m->n_meta++];
    snprintf(x->key, sizeof x->key, "%s", key);
    snprintf(x->value, sizeof x->value, "%s", value);
}

static int reduce(const bc_measured_run *m, bc_dg_run *r)
{
    err[0] = '\0';
    int rc = bc_dg_run_from_measured_model(m, "run.csv", &ade19, 0.005, r, err, sizeof err);
    if (rc < 0)
        print_message("%s\n", err);
    return rc;
}

static void shifted_origin_is_found_from_the_emergency_column(void **state)
{
    (void)state;
    bc_measured_run m;
    synth(BC_BRAKE_EMERGENCY, 80, 1, 1, 0.1, &m);
    bc_dg_run ref, r;
    assert_int_equal(reduce(&m, &ref), 0);
    assert_near(ref.command_time_s, 0.0, 0.0);
    /* the same run with the recording start as origin (10 s of coasting
     * first) and with epoch time */
    static const double shifts[] = {10.0, 1.7e9};
    for (size_t k = 0; k < 2; k++) {
        for (size_t i = 0; i < m.n_rows; i++)
            m.rows[i].t_s += shifts[k];
        assert_int_equal(reduce(&m, &r), 0);
        /* the first 1 of the emergency column is the row at t = 0 */
        assert_near(r.command_time_s, shifts[k], 1e-6 * shifts[k]);
        assert_non_null(strstr(r.command_source, "emergency column"));
        assert_int_equal(r.mode, BC_BRAKE_EMERGENCY);
        assert_int_equal(r.n, ref.n);
        assert_int_equal(r.n_coast, ref.n_coast);
        for (size_t i = 0; i < r.n; i++) /* epoch time keeps 2e-7 s of 1.7e9 s */
            assert_near(r.t_s[i], ref.t_s[i], 1e-6);
        assert_near(r.v0_mps, ref.v0_mps, 1e-12);
        assert_near(r.stop_distance_m, ref.stop_distance_m, 1e-6);
        bc_dg_run_free(&r);
        for (size_t i = 0; i < m.n_rows; i++)
            m.rows[i].t_s -= shifts[k];
    }
    bc_dg_run_free(&ref);
    bc_measured_run_free(&m);
}

/* Drop the emergency (and demand) column of m. */
static void drop_command_columns(bc_measured_run *m, int demand_too)
{
    m->present &= ~(1u << BC_MEASURED_EMERGENCY);
    for (size_t i = 0; i < m->n_rows; i++)
        m->rows[i].emergency = NAN;
    if (!demand_too)
        return;
    m->present &= ~(1u << BC_MEASURED_BRAKE_DEMAND);
    for (size_t i = 0; i < m->n_rows; i++)
        m->rows[i].brake_demand = NAN;
}

static void without_command_columns_the_onset_places_the_command(void **state)
{
    (void)state;
    /* pressure onset: 30 % of the peak, less the model's own time to it;
     * the truth is the model itself, so only the 0.03 bar noise and the
     * 0.1 s sampling move it (tolerance 0.05 s: the pressure rises about
     * 1.3 bar in 0.1 s there) */
    bc_measured_run m;
    synth(BC_BRAKE_EMERGENCY, 80, 1, 1, 0.1, &m);
    drop_command_columns(&m, 1);
    for (size_t i = 0; i < m.n_rows; i++)
        m.rows[i].t_s += 12.5;
    meta(&m, "braking", "emergency");
    bc_dg_run r;
    assert_int_equal(reduce(&m, &r), 0);
    assert_int_equal(r.mode, BC_BRAKE_EMERGENCY);
    assert_near(r.command_time_s, 12.5, 0.05);
    assert_non_null(strstr(r.command_source, "p_bc_bar onset"));
    bc_dg_run_free(&r);
    bc_measured_run_free(&m);

    /* deceleration onset from the speed alone (no a_mps2, no p_bc_bar):
     * 0.05 m/s speed noise over a 0.5 s difference is 0.14 m/s^2 of noise
     * on a 1.2 m/s^2 peak: within 0.2 s */
    synth(BC_BRAKE_SERVICE, 60, 1, 0, 0.05, &m);
    drop_command_columns(&m, 1);
    m.present &= ~(1u << BC_MEASURED_A_MPS2);
    for (size_t i = 0; i < m.n_rows; i++) {
        m.rows[i].a_mps2 = NAN;
        m.rows[i].t_s += 30.0;
    }
    meta(&m, "braking", "service");
    assert_int_equal(reduce(&m, &r), 0);
    assert_int_equal(r.mode, BC_BRAKE_SERVICE);
    assert_near(r.demand, 1.0, 0.0);
    assert_near(r.command_time_s, 30.0, 0.2);
    assert_non_null(strstr(r.command_source, "deceleration onset"));
    bc_dg_run_free(&r);
    bc_measured_run_free(&m);
}

static void a_run_without_any_command_is_refused_naming_what_to_add(void **state)
{
    (void)state;
    bc_measured_run m;
    bc_dg_run r;
    synth(BC_BRAKE_EMERGENCY, 80, 1, 1, 0.1, &m);
    drop_command_columns(&m, 1);
    assert_int_equal(reduce(&m, &r), -EINVAL);
    assert_non_null(strstr(err, "run.csv: no brake command: add an emergency column"));
    assert_non_null(strstr(err, "'# braking=emergency'"));
    bc_measured_run_free(&m);

    /* braking= metadata, but nothing that shows the onset */
    synth(BC_BRAKE_EMERGENCY, 80, 0, 0, 0.1, &m);
    drop_command_columns(&m, 1);
    for (size_t i = 0; i < m.n_rows; i++) {
        m.rows[i].v_mps = 20.0;
        m.rows[i].a_mps2 = 0.0;
    }
    meta(&m, "braking", "emergency");
    assert_int_equal(reduce(&m, &r), -EINVAL);
    assert_non_null(strstr(err, "no onset of braking"));
    bc_measured_run_free(&m);
}

static void a_missing_emergency_column_does_not_make_full_service(void **state)
{
    (void)state;
    bc_measured_run m;
    bc_dg_run r;
    synth(BC_BRAKE_EMERGENCY, 80, 1, 1, 0.1, &m);
    drop_command_columns(&m, 0); /* brake_demand 0 -> 1 at the command stays */
    assert_int_equal(reduce(&m, &r), -EINVAL);
    assert_non_null(strstr(err, "neither an emergency column nor braking= metadata"));
    meta(&m, "braking", "emergency");
    assert_int_equal(reduce(&m, &r), 0);
    assert_int_equal(r.mode, BC_BRAKE_EMERGENCY);
    assert_near(r.command_time_s, 0.0, 0.0);
    assert_non_null(strstr(r.command_source, "brake_demand column"));
    bc_dg_run_free(&r);
    snprintf(m.meta[m.n_meta - 1].value, sizeof m.meta[0].value, "service");
    assert_int_equal(reduce(&m, &r), 0);
    assert_int_equal(r.mode, BC_BRAKE_SERVICE);
    bc_dg_run_free(&r);
    bc_measured_run_free(&m);
}

/* Coloured speed noise (per 0.05 s step phi 0.9, 0.05 m/s stationary) on
 * noise-free runs whose rows are dropped at random (each with probability
 * 0.4: steps of 1, 2, 3, ... reference steps, the median step 0.05 s). The
 * AR(1) coefficient estimated over the actual steps must be the true one;
 * treating the samples as equally spaced would give
 * E[0.9^d] = 0.54 / 0.64 = 0.84. */
static void uneven_steps_give_the_true_noise_coefficient(void **state)
{
    (void)state;
    static const double v0_kmh[] = {40, 60, 80, 100};
    enum { NR = 4 };
    bc_dg_run runs[NR];
    bc_rng rng;
    bc_rng_seed(&rng, 7);
    const double phi = 0.9, sd = 0.05, h = 0.05;
    for (int k = 0; k < NR; k++) {
        bc_measured_run m;
        synth(BC_BRAKE_EMERGENCY, v0_kmh[k], 0, 0, h, &m);
        size_t out = 0;
        double e = sd * bc_rng_normal(&rng), t_prev = m.rows[0].t_s;
        for (size_t i = 0; i < m.n_rows; i++) {
            int keep = i == 0 || m.rows[i].t_s == 0.0 || bc_rng_uniform(&rng) < 0.6;
            if (!keep)
                continue;
            double d = (m.rows[i].t_s - t_prev) / h, pk = pow(phi, d);
            e = pk * e + sd * sqrt(1.0 - pk * pk) * bc_rng_normal(&rng);
            t_prev = m.rows[i].t_s;
            m.rows[out] = m.rows[i];
            if (m.rows[out].v_mps > 0.0)
                m.rows[out].v_mps += e;
            out++;
        }
        m.n_rows = out;
        assert_int_equal(reduce(&m, &runs[k]), 0);
        bc_measured_run_free(&m);
    }
    bc_dg_options opt;
    bc_dg_options_default(&opt);
    opt.max_named = 0;
    opt.leave_one_out = 0;
    bc_dg_result *res = calloc(1, sizeof *res);
    assert_non_null(res);
    assert_int_equal(bc_dg_diagnose(&ade19, runs, NR, &opt, res), 0);
    const bc_dg_noise_est *ne = &res->base.noise[BC_DG_Q_SPEED];
    print_message("phi %.4f sigma %.4f step %.3f n %zu\n", ne->phi, ne->sigma, ne->step_s, ne->n);
    assert_near(ne->step_s, h, 1e-9);
    /* about 1400 samples: the standard error of phi is about
     * sqrt((1 - phi^2) / n) = 0.012; 0.03 is 2.5 of them and keeps 0.84
     * out */
    assert_near(ne->phi, phi, 0.03);
    /* innovation over one reference step: sd sqrt(1 - phi^2) = 0.0218 */
    assert_near(ne->sigma, sd * sqrt(1.0 - phi * phi), 0.004);
    free(res);
    for (int k = 0; k < NR; k++)
        bc_dg_run_free(&runs[k]);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(shifted_origin_is_found_from_the_emergency_column),
        cmocka_unit_test(without_command_columns_the_onset_places_the_command),
        cmocka_unit_test(a_run_without_any_command_is_refused_naming_what_to_add),
        cmocka_unit_test(a_missing_emergency_column_does_not_make_full_service),
        cmocka_unit_test(uneven_steps_give_the_true_noise_coefficient),
    };
    return cmocka_run_group_tests(tests, setup, NULL);
}
