/* Train-file reader (lib/io/train_file.c) against docs/train-file.md.
 *
 * The test trains are C string literals written with ' instead of " so that
 * they stay readable; parse() turns every ' into " before reading. Vehicle
 * data come from tests/data/reference (ade19-railcar.md, korail-freight.md);
 * where a reference gives no value (the ADE 19's length, the cylinders of the
 * KORAIL train) a plausible one is made up and marked as such. */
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
#include <unistd.h>

#include "io/train_file.h"

#define FILE_NAME "t.json"

/* ---- test trains -------------------------------------------------------- */

/* ADE 19 railcar (ade19-railcar.md); length_m 20.5 is made up. */
#define ADE19                                                                                      \
    "{'format': 'brakecurve-train/1', 'name': 'ADE 19', 'source': 'Circumetnea tests',"            \
    " '_comment': 'keys starting with _ are ignored',"                                             \
    " 'adhesion': {'model': 'italian', 'mu0': 0.33},"                                              \
    " 'vehicles': [{'name': 'ADE19', 'mass_kg': 31900, 'length_m': 20.5,"                          \
    "   'wheel_diameter_m': 0.75, 'rotating_mass': {'wheel_inertia_kgm2': 1, 'wheels': 8},"        \
    "   'davis': {'a_n': 1095, 'b_n_per_mps': 1.8, 'c_n_per_mps2': 2.44, '_unit': 'N'},"           \
    "   'brake': {'gain': {'lumped_n_per_bar': 35940, 'approach_bar': 0.2},"                       \
    "     'friction': {'law': 'cast-iron', 'scale': 1.0},"                                         \
    "     'service': {'cylinder': {'model': 'smoothstep', 'p_max_bar': 3.2,"                       \
    "                              't_start_s': 0.3, 't_end_s': 1.5}},"                            \
    "     'emergency': {'cylinder': {'model': 'smoothstep', 'p_max_bar': 3.8,"                     \
    "                                't_start_s': 0.6, 't_end_s': 1.5}}}}]}"

/* KORAIL locomotive + 20 empty flat wagons (korail-freight.md); the friction
 * tables are the published ones, dof 22 = 6 speeds x 4 runs - 2; the pipe,
 * the lumped resistance and the cylinder parameters are made up. */
#define KORAIL_TABLE(R1, R2, R3, R4)                                                               \
    "{'law': 'table', 'basis': 'mean-by-initial-speed', 'confidence': 0.95, 'dof': 22, 'rows': ["  \
    "{'v_kmh': 60, " R1 "}, {'v_kmh': 80, " R2 "}, {'v_kmh': 100, " R3 "}, {'v_kmh': 120, " R4     \
    "}]}"
#define ROW(a, b, c, d, e)                                                                         \
    "'pi_low': " #a ", 'ci_low': " #b ", 'mean': " #c ", 'ci_high': " #d ", 'pi_high': " #e
#define KORAIL                                                                                     \
    "{'format': 'brakecurve-train/1', 'name': 'KORAIL freight',"                                   \
    " 'brake_pipe': {'propagation_mps': 260, 'running_bar': 5.0, 'full_service_bar': 3.5,"         \
    "                'valve_delay_s': 0.2, 'vent_tau_s': 0.8},"                                    \
    " 'resistance': {'davis': {'a_n': 3000, 'b_n_per_mps': 20, 'c_n_per_mps2': 6}},"               \
    " 'friction_laws': {"                                                                          \
    "   'loco': " KORAIL_TABLE(                                                                    \
        ROW(0.325, 0.357, 0.372, 0.387, 0.419), ROW(0.299, 0.333, 0.345, 0.356, 0.391),            \
        ROW(0.273, 0.308, 0.318, 0.327, 0.363),                                                    \
        ROW(0.245, 0.281, 0.291, 0.300,                                                            \
            0.336)) ","                                                                            \
                    "   'wagon': " KORAIL_TABLE(                                                   \
                        ROW(0.303, 0.322, 0.331, 0.339, 0.358),                                    \
                        ROW(0.270, 0.291, 0.297, 0.303, 0.324),                                    \
                        ROW(0.236, 0.256, 0.264, 0.271, 0.291),                                    \
                        ROW(0.201, 0.218, 0.230, 0.242,                                            \
                            0.259)) "},"                                                           \
                                    " 'vehicles': ["                                               \
                                    "  {'name': 'loco 7600', 'mass_kg': 132000, 'length_m': 22, "  \
                                    "'wheel_diameter_m': 1.067,"                                   \
                                    "   'brake': {'gain': {'cylinders': 10, 'area_m2': 0.0506, "   \
                                    "'rigging_ratio': 2,"                                          \
                                    "                      'efficiency': 0.97},"                   \
                                    "     'friction': 'loco',"                                     \
                                    "     'service': {'cylinder': {'model': 'two-stage', "         \
                                    "'p_max_bar': 3.0, 'delay_s': 0.3,"                            \
                                    "        'stage1_bar': 1.0, 'stage1_s': 0.5, "                 \
                                    "'ramp_bar_per_s': 0.8}},"                                     \
                                    "     'emergency': {'cylinder': {'model': 'two-stage', "       \
                                    "'p_max_bar': 4.5, 'delay_s': 0.3,"                            \
                                    "        'stage1_bar': 1.0, 'stage1_s': 0.5, "                 \
                                    "'ramp_bar_per_s': 1.0}}}},"                                   \
                                    "  {'name': 'flat', 'count': 20, 'mass_kg': 22000, "           \
                                    "'length_m': 13.7,"                                            \
                                    "   'wheel_diameter_m': 0.86, 'rotating_mass': {'factor': "    \
                                    "0.05},"                                                       \
                                    "   'brake': {'gain': {'cylinders': 2, 'area_m2': 0.073, "     \
                                    "'rigging_ratio': 5.25,"                                       \
                                    "                      'efficiency': 0.97, 'approach_bar': "   \
                                    "0.1},"                                                        \
                                    "     'friction': 'wagon',"                                    \
                                    "     'service': {'cylinder': {'model': 'exponential', "       \
                                    "'p_max_bar': 0.7, 'delay_s': 0.5,"                            \
                                    "        'delta_per_s': 0.4}},"                                \
                                    "     'emergency': {'cylinder': {'model': 'exponential', "     \
                                    "'p_max_bar': 1.0, 'delay_s': 0.5,"                            \
                                    "        'delta_per_s': 0.5, 'delay_s_per_m': 0.004, "         \
                                    "'delta_per_s_per_m': -0.001}}}}]}"

/* Building blocks for small trains and their defects. */
#define CYL_EXP                                                                                    \
    "{'cylinder': {'model': 'exponential', 'p_max_bar': 3.8, 'delay_s': 0.5, 'delta_per_s': 0.6}}"
#define BRAKE_GF(GAIN, FRICTION)                                                                   \
    "{'gain': " GAIN ", 'friction': " FRICTION ", 'service': " CYL_EXP ", 'emergency': " CYL_EXP "}"
#define BRAKE(FRICTION) BRAKE_GF("{'lumped_n_per_bar': 50000}", FRICTION)
#define CONST_LAW "{'law': 'constant', 'mu': 0.3}"
#define WAGON(EXTRA) "{'name': 'w', 'mass_kg': 20000, 'length_m': 14" EXTRA "}"
#define TRAIN(TOP, VEHICLES)                                                                       \
    "{'format': 'brakecurve-train/1', 'name': 'T'" TOP ", 'vehicles': [" VEHICLES "]}"
/* A table law with two rows R1, R2 (the part after v_kmh). */
#define TABLE2(V1, R1, V2, R2)                                                                     \
    "{'law': 'table', 'basis': 'instantaneous', 'confidence': 0.95, 'rows': [{'v_kmh': " #V1       \
    ", " R1 "}, {'v_kmh': " #V2 ", " R2 "}]}"

/* ---- helpers ------------------------------------------------------------ */

static int parse(const char *squoted, const char *const *sets, size_t n_sets, bc_train *t,
                 char *err, size_t errlen)
{
    size_t len = strlen(squoted);
    char *text = malloc(len + 1);
    assert_non_null(text);
    for (size_t i = 0; i <= len; i++)
        text[i] = squoted[i] == '\'' ? '"' : squoted[i];
    int rc = bc_train_file_parse(text, len, FILE_NAME, sets, n_sets, t, err, errlen);
    free(text);
    return rc;
}

static bc_train *parse_ok(const char *squoted, const char *const *sets, size_t n_sets)
{
    char err[512] = "";
    bc_train *t = calloc(1, sizeof *t);
    assert_non_null(t);
    int rc = parse(squoted, sets, n_sets, t, err, sizeof err);
    if (rc != 0)
        print_message("unexpected error %d: %s\n", rc, err);
    assert_int_equal(rc, 0);
    return t;
}

/* The read fails with code, and the one-line message starts with
 * "t.json: <path>: " and contains `also` (if not NULL). */
static void check_error(const char *squoted, const char *const *sets, size_t n_sets, int code,
                        const char *path, const char *also)
{
    char err[512] = "";
    char head[256];
    bc_train *t = calloc(1, sizeof *t);
    assert_non_null(t);
    int rc = parse(squoted, sets, n_sets, t, err, sizeof err);
    free(t);
    snprintf(head, sizeof head, "%s: %s: ", FILE_NAME, path);
    int ok = rc == code && strncmp(err, head, strlen(head)) == 0 && strchr(err, '\n') == NULL &&
             (!also || strstr(err, also));
    if (!ok)
        print_message("rc %d (want %d), message: %s\n  want prefix \"%s\" and \"%s\"\n", rc, code,
                      err, head, also ? also : "");
    assert_true(ok);
}

static void expect_error(const char *squoted, int code, const char *path, const char *also)
{
    check_error(squoted, NULL, 0, code, path, also);
}

static void expect_set_error(const char *squoted, const char *set, int code, const char *path,
                             const char *also)
{
    const char *sets[] = {set};
    check_error(squoted, sets, 1, code, path, also);
}

/* ---- valid trains ------------------------------------------------------- */

static void ade19_parses_with_si_values(void **state)
{
    (void)state;
    bc_train *t = parse_ok(ADE19, NULL, 0);
    const bc_vehicle *v = &t->vehicles[0];
    assert_string_equal(t->name, "ADE 19");
    assert_int_equal(t->n_vehicles, 1);
    assert_string_equal(v->name, "ADE19");
    assert_true(v->mass_kg == 31900 && v->length_m == 20.5 && v->wheel_diameter_m == 0.75);
    /* beta = n J / (r^2 M), by hand: 8 x 1 / (0.375^2 x 31900) = 8 / 4485.9375 = 1.783351e-3 */
    assert_near(v->rot_mass_factor, 8.0 / (0.375 * 0.375 * 31900.0), 1e-15);
    assert_near(v->rot_mass_factor, 1.783351e-3, 1e-9);
    assert_true(v->braked);
    assert_true(v->gain_n_per_bar == 35940 && v->approach_bar == 0.2);
    assert_true(v->braked_weight_fraction == 1); /* default */
    assert_true(v->has_davis && v->davis.a_n == 1095 && v->davis.b_n_per_mps == 1.8 &&
                v->davis.c_n_per_mps2 == 2.44);
    const bc_cylinder *s = &v->cylinder[BC_BRAKE_SERVICE], *e = &v->cylinder[BC_BRAKE_EMERGENCY];
    assert_int_equal(s->model, BC_CYLINDER_SMOOTHSTEP);
    assert_true(s->p_max_bar == 3.2 && s->t_start_s == 0.3 && s->t_end_s == 1.5);
    assert_true(e->p_max_bar == 3.8 && e->t_start_s == 0.6 && e->t_end_s == 1.5);
    /* one inline cast-iron law with the ADE 19 defaults of friction.h */
    assert_int_equal(t->n_friction_laws, 1);
    assert_int_equal(v->friction_law, 0);
    const bc_friction_law *law = &t->friction[0];
    assert_int_equal(law->kind, BC_FRICTION_CAST_IRON);
    assert_int_equal(law->basis, BC_MU_INSTANTANEOUS);
    assert_true(law->scale == 1.0);
    assert_true(law->u.cast_iron.k1 == 0.6 && law->u.cast_iron.k2_s_per_m == 0.01 &&
                law->u.cast_iron.k3_s_per_m == 0.05 && law->u.cast_iron.k4_per_bar == 0.048 &&
                law->u.cast_iron.k5_per_bar == 0.156);
    /* pipe defaults (docs/train-file.md, brake_pipe table) */
    assert_true(t->pipe.propagation_mps == 250 && t->pipe.running_bar == 5.0 &&
                t->pipe.full_service_bar == 3.5 && t->pipe.valve_delay_s == 0 &&
                t->pipe.vent_tau_s == 0.5);
    assert_int_equal(t->adhesion_model, BC_ADHESION_ITALIAN);
    assert_true(t->adhesion_mu0 == 0.33);
    assert_false(t->has_davis);
    assert_near(t->mass_kg, 31900, 1e-9); /* bc_train_finish ran */
    free(t);
}

static void korail_parses_named_laws_gains_and_counts(void **state)
{
    (void)state;
    bc_train *t = parse_ok(KORAIL, NULL, 0);
    assert_int_equal(t->n_vehicles, 21);
    assert_string_equal(t->vehicles[0].name, "loco 7600");
    assert_string_equal(t->vehicles[1].name, "flat#1");
    assert_string_equal(t->vehicles[20].name, "flat#20");
    /* rigging gain n S 1e5 r eta, by hand: loco 10 x 0.0506 x 1e5 x 2 x 0.97 = 98164,
     * wagon 2 x 0.073 x 1e5 x 5.25 x 0.97 = 74350.5 N/bar; tolerance: rounding */
    assert_near(t->vehicles[0].gain_n_per_bar, 98164.0, 1e-6);
    assert_near(t->vehicles[20].gain_n_per_bar, 74350.5, 1e-6);
    assert_true(t->vehicles[0].approach_bar == 0 && t->vehicles[5].approach_bar == 0.1);
    assert_true(t->vehicles[0].rot_mass_factor == 0 && t->vehicles[7].rot_mass_factor == 0.05);
    /* named laws: one entry each, shared by index */
    assert_int_equal(t->n_friction_laws, 2);
    assert_int_equal(t->vehicles[0].friction_law, 0);
    for (int i = 1; i < 21; i++)
        assert_int_equal(t->vehicles[i].friction_law, 1);
    const bc_friction_table *tb = &t->friction[1].u.table;
    assert_int_equal(t->friction[1].kind, BC_FRICTION_TABLE);
    assert_int_equal(t->friction[1].basis, BC_MU_MEAN_BY_INITIAL_SPEED);
    assert_true(t->friction[1].scale == 1);
    assert_int_equal(tb->n_rows, 4);
    assert_true(tb->confidence == 0.95);
    assert_int_equal(tb->dof, 22);
    /* km/h -> m/s once: 60 / 3.6 = 16.667, 120 / 3.6 = 33.333 m/s */
    assert_near(tb->v_mps[0], 60.0 / 3.6, 1e-12);
    assert_near(tb->v_mps[3], 33.3333333333333, 1e-12);
    assert_true(tb->mu[BC_FRICTION_PI_LOW][0] == 0.303 && tb->mu[BC_FRICTION_CI_LOW][0] == 0.322 &&
                tb->mu[BC_FRICTION_MEAN][0] == 0.331 && tb->mu[BC_FRICTION_CI_HIGH][0] == 0.339 &&
                tb->mu[BC_FRICTION_PI_HIGH][0] == 0.358);
    assert_true(tb->mu[BC_FRICTION_MEAN][3] == 0.230);
    assert_true(t->friction[0].u.table.mu[BC_FRICTION_PI_HIGH][3] == 0.336);
    /* cylinders */
    const bc_cylinder *lc = &t->vehicles[0].cylinder[BC_BRAKE_EMERGENCY];
    assert_int_equal(lc->model, BC_CYLINDER_TWO_STAGE);
    assert_true(lc->p_max_bar == 4.5 && lc->delay_s == 0.3 && lc->stage1_bar == 1.0 &&
                lc->stage1_s == 0.5 && lc->ramp_bar_per_s == 1.0);
    const bc_cylinder *wc = &t->vehicles[3].cylinder[BC_BRAKE_EMERGENCY];
    assert_int_equal(wc->model, BC_CYLINDER_EXPONENTIAL);
    assert_true(wc->delta_per_s == 0.5 && wc->delay_s_per_m == 0.004 &&
                wc->delta_per_s_per_m == -0.001);
    assert_true(t->vehicles[3].cylinder[BC_BRAKE_SERVICE].delay_s_per_m == 0); /* default */
    /* pipe, lumped resistance, no adhesion limit */
    assert_true(t->pipe.propagation_mps == 260 && t->pipe.valve_delay_s == 0.2 &&
                t->pipe.vent_tau_s == 0.8);
    assert_true(t->has_davis && t->davis.a_n == 3000 && t->davis.c_n_per_mps2 == 6);
    assert_false(t->vehicles[0].has_davis);
    assert_int_equal(t->adhesion_model, BC_ADHESION_NONE);
    assert_true(t->adhesion_mu0 == 0);
    assert_near(t->mass_kg, 132000 + 20 * 22000, 1e-6);
    free(t);
}

/* Regression points: v = 10, 20, 30, 40 m/s (36 ... 144 km/h), mu = 0.40,
 * 0.36, 0.30, 0.26. By hand: vbar 25, Sxx 500, Sxy -2.4, b1 = -0.0048 s/m,
 * b0 = 0.33 + 0.0048 x 25 = 0.45, residuals -0.002, 0.006, -0.006, 0.002,
 * s = sqrt(8e-5 / 2) = 6.3246e-3. Tolerance: km/h -> m/s rounding. */
#define REGRESSION                                                                                 \
    "{'law': 'regression', 'basis': 'mean-by-initial-speed', 'points': ["                          \
    "{'v_kmh': 36, 'mu': 0.40}, {'v_kmh': 72, 'mu': 0.36}, {'v_kmh': 108, 'mu': 0.30},"            \
    " {'v_kmh': 144, 'mu': 0.26}]}"

static void inline_law_is_shared_by_expanded_vehicles(void **state)
{
    (void)state;
    bc_train *t = parse_ok(
        TRAIN("", WAGON(", 'count': 3, 'brake': " BRAKE(CONST_LAW)) ", " WAGON(", 'brake': " BRAKE(
                      REGRESSION)) ", "
                                   "{'name': 'idler', 'mass_kg': 15000, 'length_m': 10}"),
        NULL, 0);
    assert_int_equal(t->n_vehicles, 5);
    assert_int_equal(t->n_friction_laws, 2);
    for (int i = 0; i < 3; i++) {
        assert_int_equal(t->vehicles[i].friction_law, 0);
        assert_true(t->vehicles[i].braked);
    }
    assert_string_equal(t->vehicles[2].name, "w#3");
    assert_string_equal(t->vehicles[3].name, "w");
    assert_int_equal(t->vehicles[3].friction_law, 1);
    assert_int_equal(t->friction[0].kind, BC_FRICTION_CONSTANT);
    assert_true(t->friction[0].u.constant_mu == 0.3);
    const bc_friction_fit *fit = &t->friction[1].u.fit;
    assert_int_equal(t->friction[1].kind, BC_FRICTION_REGRESSION);
    assert_int_equal(fit->n, 4);
    assert_near(fit->b0, 0.45, 1e-12);
    assert_near(fit->b1_s_per_m, -0.0048, 1e-12);
    assert_near(fit->v_mean_mps, 25.0, 1e-12);
    assert_near(fit->sxx_m2ps2, 500.0, 1e-9);
    assert_near(fit->s, sqrt(4e-5), 1e-12);
    /* unbraked vehicle: no "brake" key */
    assert_false(t->vehicles[4].braked);
    assert_string_equal(t->vehicles[4].name, "idler");
    free(t);
}

static void count_fills_exactly_256_vehicles(void **state)
{
    (void)state;
    bc_train *t = parse_ok(TRAIN("", WAGON(", 'count': 256.0")), NULL, 0); /* 256.0 is integral */
    assert_int_equal(t->n_vehicles, 256);
    assert_string_equal(t->vehicles[255].name, "w#256");
    free(t);
}

static void long_expanded_name_keeps_its_suffix(void **state)
{
    (void)state;
    char text[512];
    char name[64];
    memset(name, 'x', 63);
    name[63] = '\0';
    snprintf(text, sizeof text,
             TRAIN("", "{'name': '%s', 'count': 12, 'mass_kg': 20000, 'length_m': 14}"), name);
    bc_train *t = parse_ok(text, NULL, 0);
    assert_int_equal(strlen(t->vehicles[11].name), 63);
    assert_string_equal(t->vehicles[11].name + 60, "#12");
    free(t);
}

/* ADE19 into a temporary file (path is the mkstemp template). */
static void write_ade19(char *path)
{
    int fd = mkstemp(path);
    assert_true(fd >= 0);
    FILE *f = fdopen(fd, "w");
    assert_non_null(f);
    for (const char *s = ADE19; *s; s++)
        fputc(*s == '\'' ? '"' : *s, f);
    assert_int_equal(fclose(f), 0);
}

static void file_is_read_from_disk(void **state)
{
    (void)state;
    char path[] = "/tmp/test_train_file_XXXXXX";
    char err[256];
    write_ade19(path);
    bc_train *t = calloc(1, sizeof *t);
    assert_non_null(t);
    int rc = bc_train_file_read(path, NULL, 0, t, err, sizeof err);
    unlink(path);
    assert_int_equal(rc, 0);
    assert_string_equal(t->name, "ADE 19");
    free(t);
}

/* bc_train_file_write_scaled (the diagnosed train of bcurve diagnose) gives
 * a valid train file: masses x1.5 with the rotating masses unchanged, Davis
 * x2, the effects and their source; everything else as read. Tolerances:
 * 10 significant digits written (relative 1e-9). */
static void a_scaled_train_file_reads_back_with_masses_davis_and_effects(void **state)
{
    (void)state;
    char in[] = "/tmp/test_train_file_in_XXXXXX", out[] = "/tmp/test_train_file_out_XXXXXX";
    char err[256] = "";
    write_ade19(in);
    int fd = mkstemp(out);
    assert_true(fd >= 0);
    close(fd);
    bc_effects fx;
    memset(&fx, 0, sizeof fx);
    fx.fade_loss = 0.1;
    fx.grad_permille = -5.0;
    json_t *doc = NULL;
    int rc = bc_train_file_write_scaled(in, 1.5, 2.0, &fx, "test", out, &doc, err, sizeof err);
    if (rc != 0)
        print_error("%s\n", err);
    assert_int_equal(rc, 0);
    assert_non_null(doc);
    assert_string_equal(
        json_string_value(json_object_get(json_object_get(doc, "effects"), "source")), "test");
    json_decref(doc);
    bc_train *a = calloc(1, sizeof *a), *b = calloc(1, sizeof *b);
    assert_non_null(a);
    assert_non_null(b);
    assert_int_equal(bc_train_file_read(in, NULL, 0, a, err, sizeof err), 0);
    rc = bc_train_file_read(out, NULL, 0, b, err, sizeof err);
    if (rc != 0)
        print_error("%s\n", err);
    assert_int_equal(rc, 0);
    unlink(in);
    unlink(out);
    assert_near(b->vehicles[0].mass_kg, 1.5 * a->vehicles[0].mass_kg,
                1e-9 * b->vehicles[0].mass_kg);
    assert_near(b->equivalent_mass_kg - b->mass_kg, a->equivalent_mass_kg - a->mass_kg,
                1e-9 * a->equivalent_mass_kg); /* the rotating masses stay */
    assert_near(b->vehicles[0].davis.a_n, 2.0 * a->vehicles[0].davis.a_n, 1e-9 * 2190);
    assert_near(b->vehicles[0].davis.c_n_per_mps2, 2.0 * a->vehicles[0].davis.c_n_per_mps2,
                1e-9 * 4.88);
    assert_near(b->effects.fade_loss, 0.1, 1e-12);
    assert_near(b->effects.grad_permille, -5.0, 1e-12);
    assert_near(b->effects.delay_extra_s, 0.0, 0.0);
    free(a);
    free(b);
}

/* Not JSON: -EINVAL naming the file; an unwritable output: -EIO naming it. */
static void a_scaled_train_file_reports_bad_input_and_output(void **state)
{
    (void)state;
    char in[] = "/tmp/test_train_file_in_XXXXXX";
    char err[256] = "";
    bc_effects fx;
    memset(&fx, 0, sizeof fx);
    int fd = mkstemp(in);
    assert_true(fd >= 0);
    assert_int_equal(write(fd, "{not json", 9), 9);
    close(fd);
    assert_int_equal(bc_train_file_write_scaled(in, 1, 1, &fx, NULL, NULL, NULL, err, sizeof err),
                     -EINVAL);
    assert_non_null(strstr(err, in));
    unlink(in);
    char ok[] = "/tmp/test_train_file_in_XXXXXX";
    write_ade19(ok);
    const char *bad = "/nonexistent-dir/model.json";
    assert_int_equal(bc_train_file_write_scaled(ok, 1, 1, &fx, NULL, bad, NULL, err, sizeof err),
                     -EIO);
    assert_non_null(strstr(err, bad));
    unlink(ok);
}

static void missing_file_is_enoent_with_path_and_reason(void **state)
{
    (void)state;
    char err[256] = "";
    char want[128];
    bc_train *t = calloc(1, sizeof *t);
    assert_non_null(t);
    int rc = bc_train_file_read("/nonexistent-dir/train.json", NULL, 0, t, err, sizeof err);
    free(t);
    assert_int_equal(rc, -ENOENT);
    snprintf(want, sizeof want, "/nonexistent-dir/train.json: cannot open: %s", strerror(ENOENT));
    assert_non_null(strstr(err, want));
}

static void failed_read_leaves_the_train_untouched(void **state)
{
    (void)state;
    char err[256];
    bc_train *t = malloc(sizeof *t), *copy = malloc(sizeof *t);
    assert_true(t && copy);
    memset(t, 0x5a, sizeof *t);
    memcpy(copy, t, sizeof *t);
    assert_int_equal(parse(TRAIN("", WAGON(", 'mass_kg': 50")), NULL, 0, t, err, sizeof err),
                     -EINVAL); /* duplicate key */
    assert_int_equal(parse(TRAIN("", WAGON(", 'count': 300")), NULL, 0, t, err, sizeof err),
                     -ERANGE);
    assert_memory_equal(t, copy, sizeof *t);
    free(t);
    free(copy);
}

/* ---- error classes: file name and exact JSON path ---------------------- */

static void json_syntax_error_reports_line_and_column(void **state)
{
    (void)state;
    expect_error("{'format': 'brakecurve-train/1',\n 'name': }", -EINVAL, "line 2, column 10",
                 "invalid JSON");
    /* non-finite numbers cannot be written in JSON; an overflowing one is a syntax error */
    expect_error(TRAIN("", "{'name': 'w', 'mass_kg': 1e999, 'length_m': 14}"), -EINVAL,
                 "line 1, column 89", "real number overflow");
    expect_error(TRAIN("", WAGON(", 'mass_kg': 30000")), -EINVAL, "line 1, column 116",
                 "duplicate object key");
    expect_error("[1, 2]", -EINVAL, "top level", "got an array (expected a JSON object)");
}

static void unknown_keys_are_rejected_but_comments_ignored(void **state)
{
    (void)state;
    expect_error(TRAIN(", 'nmae': 'x'", WAGON("")), -EINVAL, "nmae", "unknown key \"nmae\"");
    expect_error(TRAIN("", WAGON(", 'mass_kgg': 1")), -EINVAL, "vehicles[0].mass_kgg",
                 "one of: name, count, mass_kg");
    expect_error(TRAIN("", WAGON(", 'brake': " BRAKE_GF("{'lumped_n_per_bar': 5e4, 'cylindres': 2}",
                                                        CONST_LAW))),
                 -EINVAL, "vehicles[0].brake.gain.cylindres", "unknown key");
    expect_error(TRAIN("", WAGON(", 'brake': " BRAKE("{'law': 'constant', 'mu': 0.3, 'k1': 0.6}"))),
                 -EINVAL, "vehicles[0].brake.friction.k1", "does not belong to a constant law");
    expect_error(
        TRAIN("", WAGON(", 'brake': {'gain': {'lumped_n_per_bar': 5e4}, 'friction': " CONST_LAW
                        ", 'service': {'cylinder': {'model': 'smoothstep', "
                        "'p_max_bar': 3, 't_start_s': 0, 't_end_s': 1, 'delay_s': 1}}}")),
        -EINVAL, "vehicles[0].brake.service.cylinder.delay_s",
        "does not belong to the smoothstep model");
    bc_train *t = parse_ok(TRAIN(", '_x': {'anything': [1]}", WAGON(", '_note': 1")), NULL, 0);
    free(t);
}

static void missing_required_fields_are_named(void **state)
{
    (void)state;
    expect_error("{'name': 'T', 'vehicles': [" WAGON("") "]}", -EINVAL, "format", "missing");
    expect_error("{'format': 'brakecurve-train/1', 'name': 'T'}", -EINVAL, "vehicles", "missing");
    expect_error(TRAIN("", "{'name': 'w', 'length_m': 14}"), -EINVAL, "vehicles[0].mass_kg",
                 "missing (expected a number in [100, 500000])");
    expect_error(
        TRAIN("", WAGON(", 'brake': {'gain': {'lumped_n_per_bar': 5e4}, 'friction': " CONST_LAW
                        ", 'emergency': " CYL_EXP "}")),
        -EINVAL, "vehicles[0].brake.service", "missing");
    expect_error(
        TRAIN("", WAGON(", 'brake': {'gain': {'lumped_n_per_bar': 5e4}, 'friction': " CONST_LAW
                        ", 'service': {'cylinder': {'p_max_bar': 3}}}")),
        -EINVAL, "vehicles[0].brake.service.cylinder.model", "missing");
    expect_error(TRAIN("", WAGON(", 'davis': {'a_n': 1, 'b_n_per_mps': 2}")), -EINVAL,
                 "vehicles[0].davis.c_n_per_mps2", "missing");
}

static void wrong_types_are_rejected(void **state)
{
    (void)state;
    expect_error(TRAIN("", "{'name': 'w', 'mass_kg': 'heavy', 'length_m': 14}"), -EINVAL,
                 "vehicles[0].mass_kg", "got a string \"heavy\"");
    expect_error(TRAIN("", "{'name': 'w', 'mass_kg': true, 'length_m': 14}"), -EINVAL,
                 "vehicles[0].mass_kg", "got true");
    expect_error("{'format': 'brakecurve-train/1', 'name': 12, 'vehicles': []}", -EINVAL, "name",
                 "got a number 12");
    expect_error("{'format': 'brakecurve-train/1', 'name': 'T', 'vehicles': {}}", -EINVAL,
                 "vehicles", "got an object");
    expect_error(TRAIN("", WAGON(", 'brake': " BRAKE("3"))), -EINVAL, "vehicles[0].brake.friction",
                 "got a number 3");
    expect_error(TRAIN("", WAGON(", 'brake': null")), -EINVAL, "vehicles[0].brake", "got null");
    expect_error(TRAIN("", "7"), -EINVAL, "vehicles[0]", "got a number 7");
}

static void out_of_range_values_are_rejected(void **state)
{
    (void)state;
    expect_error(TRAIN("", "{'name': 'w', 'mass_kg': 50, 'length_m': 14}"), -ERANGE,
                 "vehicles[0].mass_kg", "50 is out of range");
    expect_error(TRAIN(", 'brake_pipe': {'propagation_mps': 400}", WAGON("")), -ERANGE,
                 "brake_pipe.propagation_mps", "400");
    expect_error(TRAIN(", 'adhesion': {'model': 'bochet', 'mu0': 0}", WAGON("")), -ERANGE,
                 "adhesion.mu0", "expected a number in (0, 1]");
    expect_error(TRAIN("", WAGON(", 'brake': " BRAKE_GF("{'cylinders': 65, 'area_m2': 0.07, "
                                                        "'rigging_ratio': 5, 'efficiency': 0.9}",
                                                        CONST_LAW))),
                 -ERANGE, "vehicles[0].brake.gain.cylinders", "expected an integer in [1, 64]");
    expect_error(TRAIN("", WAGON(", 'davis': {'a_n': -1, 'b_n_per_mps': 0, 'c_n_per_mps2': 0}")),
                 -ERANGE, "vehicles[0].davis.a_n", "expected a number >= 0");
    expect_error("{'format': 'brakecurve-train/1', 'name': '', 'vehicles': []}", -ERANGE, "name",
                 "1 to 63 bytes");
    expect_error("{'format': 'brakecurve-train/1', 'name': 'T', 'vehicles': []}", -EINVAL,
                 "vehicles", "empty");
    expect_error(TRAIN("", WAGON(", 'brake': " BRAKE(TABLE2(60, ROW(0.3, 0.31, 0.32, 0.33, 1.2), 80,
                                                            ROW(0.3, 0.31, 0.32, 0.33, 0.34))))),
                 -ERANGE, "vehicles[0].brake.friction.rows[0].pi_high",
                 "expected a number in (0, 1)");
}

static void non_integers_are_rejected_where_integers_are_required(void **state)
{
    (void)state;
    expect_error(TRAIN("", WAGON(", 'count': 2.5")), -EINVAL, "vehicles[0].count",
                 "2.5 is not an integer");
    expect_error(TRAIN("", WAGON(", 'rotating_mass': {'wheel_inertia_kgm2': 1, 'wheels': 7.5}, "
                                 "'wheel_diameter_m': 0.9")),
                 -EINVAL, "vehicles[0].rotating_mass.wheels", "not an integer");
    expect_error(TRAIN(", 'friction_laws': {'f': {'law': 'table', 'basis': 'instantaneous', "
                       "'confidence': 0.95, 'dof': 2.5, 'rows': []}}",
                       WAGON("")),
                 -EINVAL, "friction_laws.f.dof", "not an integer");
}

static void count_expansion_beyond_256_vehicles_is_rejected(void **state)
{
    (void)state;
    expect_error(TRAIN("", WAGON(", 'count': 200") "," WAGON(", 'count': 57")), -ERANGE,
                 "vehicles[1].count", "257");
    expect_error(TRAIN("", WAGON(", 'count': 256") "," WAGON("")), -ERANGE, "vehicles[1]",
                 "at most 256 vehicles");
}

static void unknown_friction_law_name_is_rejected(void **state)
{
    (void)state;
    expect_error(TRAIN(", 'friction_laws': {'wagon': " CONST_LAW ", 'loco': " CONST_LAW "}",
                       WAGON(", 'brake': " BRAKE("'wgaon'"))),
                 -EINVAL, "vehicles[0].brake.friction",
                 "unknown friction law \"wgaon\" (expected a name of friction_laws: wagon, loco)");
    expect_error(TRAIN("", WAGON(", 'brake': " BRAKE("'wagon'"))), -EINVAL,
                 "vehicles[0].brake.friction", "no friction_laws");
}

static void more_than_16_friction_laws_are_rejected(void **state)
{
    (void)state;
    char text[8192] = TRAIN("", WAGON(", 'brake': " BRAKE(CONST_LAW)));
    /* 17 vehicle entries, each with its own inline law */
    char *end = strrchr(text, ']');
    for (int i = 1; i < 17; i++) {
        size_t used = (size_t)(end - text);
        end = text + used +
              (size_t)snprintf(end, sizeof text - used, ", %s",
                               WAGON(", 'brake': " BRAKE(CONST_LAW)));
    }
    snprintf(end, sizeof text - (size_t)(end - text), "]}");
    expect_error(text, -ERANGE, "vehicles[16].brake.friction", "at most 16");
}

static void inconsistent_fields_are_rejected(void **state)
{
    (void)state;
    expect_error(
        TRAIN("", WAGON(", 'brake': {'gain': {'lumped_n_per_bar': 5e4}, 'friction': " CONST_LAW
                        ", 'emergency': " CYL_EXP ", 'service': {'cylinder': "
                        "{'model': 'smoothstep', 'p_max_bar': 3, 't_start_s': 0.3, "
                        "'t_end_s': 0.2}}}")),
        -EINVAL, "vehicles[0].brake.service.cylinder.t_end_s",
        "0.2 must be greater than t_start_s (0.3)");
    expect_error(TRAIN(", 'brake_pipe': {'running_bar': 5, 'full_service_bar': 5}", WAGON("")),
                 -EINVAL, "brake_pipe.full_service_bar", "not less than running_bar (5)");
    expect_error(TRAIN(", 'brake_pipe': {'running_bar': 3}", WAGON("")), -EINVAL,
                 "brake_pipe.full_service_bar", "3.5 (the default)");
    expect_error(
        TRAIN(", 'friction_laws': {'wagon': " TABLE2(60, ROW(0.3, 0.31, 0.32, 0.33, 0.34), 80,
                                                     ROW(0.3, 0.31, 0.29, 0.33, 0.34)) "}",
              WAGON("")),
        -EINVAL, "friction_laws.wagon.rows[1].mean", "0.29 is less than ci_low (0.31)");
    expect_error(
        TRAIN(", 'friction_laws': {'wagon': " TABLE2(60, ROW(0.3, 0.31, 0.32, 0.33, 0.34), 60,
                                                     ROW(0.3, 0.31, 0.32, 0.33, 0.34)) "}",
              WAGON("")),
        -EINVAL, "friction_laws.wagon.rows[1].v_kmh", "not greater than the previous");
    expect_error(TRAIN("", WAGON(", 'brake': " BRAKE_GF("{'lumped_n_per_bar': 5e4, 'cylinders': 2, "
                                                        "'area_m2': 0.07, 'rigging_ratio': 5, "
                                                        "'efficiency': 0.9}",
                                                        CONST_LAW))),
                 -EINVAL, "vehicles[0].brake.gain", "both");
    expect_error(TRAIN("", WAGON(", 'brake': " BRAKE_GF("{'approach_bar': 0.1}", CONST_LAW))),
                 -EINVAL, "vehicles[0].brake.gain", "neither");
    expect_error(TRAIN("", WAGON(", 'wheel_diameter_m': 0.9, 'rotating_mass': {'factor': 0.05, "
                                 "'wheels': 8, 'wheel_inertia_kgm2': 1}")),
                 -EINVAL, "vehicles[0].rotating_mass", "both");
    expect_error(TRAIN("", WAGON(", 'rotating_mass': {'wheels': 8, 'wheel_inertia_kgm2': 1}")),
                 -EINVAL, "vehicles[0].wheel_diameter_m", "missing");
    expect_error(TRAIN("", WAGON(", 'brake': " BRAKE("{'law': 'regression', 'basis': "
                                                     "'instantaneous', 'points': [{'v_kmh': 50, "
                                                     "'mu': 0.3}, {'v_kmh': 50, 'mu': 0.31}, "
                                                     "{'v_kmh': 50, 'mu': 0.32}]}"))),
                 -EINVAL, "vehicles[0].brake.friction.points", "all 3 points at 50 km/h");
    expect_error(TRAIN("", WAGON(", 'brake': " BRAKE("{'law': 'cast-iron', 'basis': "
                                                     "'mean-by-initial-speed'}"))),
                 -EINVAL, "vehicles[0].brake.friction.basis", "instantaneous");
    expect_error(TRAIN(", 'friction_laws': {'t': {'law': 'table', 'confidence': 0.9, 'rows': []}}",
                       WAGON("")),
                 -EINVAL, "friction_laws.t.basis", "missing");
}

static void unknown_names_are_rejected(void **state)
{
    (void)state;
    expect_error("{'format': 'brakecurve-train/2', 'name': 'T', 'vehicles': []}", -EINVAL, "format",
                 "(expected \"brakecurve-train/1\")");
    expect_error(TRAIN(", 'adhesion': {'model': 'swiss'}", WAGON("")), -EINVAL, "adhesion.model",
                 "swiss");
    expect_error(TRAIN("", WAGON(", 'brake': " BRAKE("{'law': 'ceramic'}"))), -EINVAL,
                 "vehicles[0].brake.friction.law",
                 "one of: cast-iron, regression, table, constant");
}

/* ---- overrides ---------------------------------------------------------- */

static void set_changes_a_scalar_before_conversion(void **state)
{
    (void)state;
    const char *sets[] = {"vehicles[0].mass_kg=32500", "vehicles[0].brake.friction.scale=0.9"};
    bc_train *t = parse_ok(ADE19, sets, 2);
    assert_true(t->vehicles[0].mass_kg == 32500);
    assert_true(t->friction[0].scale == 0.9);
    /* beta is computed from the overridden mass: 8 / (0.375^2 x 32500) */
    assert_near(t->vehicles[0].rot_mass_factor, 8.0 / (0.375 * 0.375 * 32500.0), 1e-15);
    free(t);
}

static void set_wildcard_changes_every_entry(void **state)
{
    (void)state;
    const char *sets[] = {"vehicles[*].brake.emergency.cylinder.delay_s=0.8",
                          "friction_laws.wagon.scale=0.9"};
    bc_train *t = parse_ok(KORAIL, sets, 2);
    for (int i = 0; i < t->n_vehicles; i++)
        assert_true(t->vehicles[i].cylinder[BC_BRAKE_EMERGENCY].delay_s == 0.8);
    assert_true(t->vehicles[0].cylinder[BC_BRAKE_SERVICE].delay_s == 0.3);
    assert_true(t->friction[1].scale == 0.9 && t->friction[0].scale == 1);
    free(t);
}

static void set_wildcard_values_are_independent_copies(void **state)
{
    (void)state;
    const char *sets[] = {"vehicles[*].rotating_mass={\"factor\": 0.1}",
                          "vehicles[0].rotating_mass.factor=0.2"};
    bc_train *t = parse_ok(KORAIL, sets, 2);
    assert_true(t->vehicles[0].rot_mass_factor == 0.2);
    assert_true(t->vehicles[1].rot_mass_factor == 0.1);
    free(t);
}

static void set_creates_an_optional_object(void **state)
{
    (void)state;
    const char *sets[] = {"brake_pipe.propagation_mps=280", "adhesion.model=german",
                          "vehicles[0].braked_weight_fraction=0.5"};
    bc_train *t = parse_ok(TRAIN("", WAGON("")), sets, 3);
    assert_true(t->pipe.propagation_mps == 280 && t->pipe.running_bar == 5.0 &&
                t->pipe.full_service_bar == 3.5);
    assert_int_equal(t->adhesion_model, BC_ADHESION_GERMAN); /* bare word: a string */
    assert_true(t->adhesion_mu0 == 0);
    assert_true(t->vehicles[0].braked_weight_fraction == 0.5);
    free(t);
}

static void set_applies_before_count_expansion(void **state)
{
    (void)state;
    const char *sets[] = {"vehicles[1].count=3", "name=\"123\""};
    bc_train *t = parse_ok(TRAIN("", WAGON("") "," WAGON("")), sets, 2);
    assert_int_equal(t->n_vehicles, 4);
    assert_string_equal(t->vehicles[3].name, "w#3");
    assert_string_equal(t->name, "123");
    free(t);
}

static void set_of_unknown_key_is_rejected(void **state)
{
    (void)state;
    expect_set_error(ADE19, "vehicles[0].mas_kg=1", -EINVAL, "vehicles[0].mas_kg",
                     "unknown key \"mas_kg\", from --set 'vehicles[0].mas_kg=1'");
    expect_set_error(ADE19, "vehicles[*].brake.extra.x=1", -EINVAL, "vehicles[0].brake.extra",
                     "from --set 'vehicles[*].brake.extra.x=1'");
    expect_set_error(ADE19, "vehicles[0].mass_kg=50", -ERANGE, "vehicles[0].mass_kg",
                     "50 is out of range, from --set");
    expect_set_error(ADE19, "name=123", -EINVAL, "name", "got a number 123");
}

static void malformed_set_is_rejected(void **state)
{
    (void)state;
    expect_set_error(ADE19, "vehicles[0].mass_kg", -EINVAL, "--set 'vehicles[0].mass_kg'",
                     "no '='");
    expect_set_error(ADE19, "=5", -EINVAL, "--set '=5'", "empty key");
    expect_set_error(ADE19, "a..b=1", -EINVAL, "--set 'a..b=1'", "empty key");
    expect_set_error(ADE19, "vehicles[x].mass_kg=1", -EINVAL, "--set 'vehicles[x].mass_kg=1'",
                     "bad index");
    expect_set_error(ADE19, "vehicles[0.mass_kg=1", -EINVAL, "--set 'vehicles[0.mass_kg=1'",
                     "bad index");
    expect_set_error(ADE19, "vehicles[0]x=1", -EINVAL, "--set 'vehicles[0]x=1'", "after an index");
}

static void set_index_out_of_range_is_rejected(void **state)
{
    (void)state;
    expect_set_error(ADE19, "vehicles[5].mass_kg=1", -EINVAL, "vehicles[5]",
                     "index 5 out of range (1 elements) in --set 'vehicles[5].mass_kg=1' "
                     "(expected an index below 1)");
    expect_set_error(ADE19, "vehicles[0].mass_kg.x=1", -EINVAL, "vehicles[0].mass_kg",
                     "got a number 31900");
    expect_set_error(ADE19, "name[0]=1", -EINVAL, "name", "got a string");
    expect_set_error(ADE19, "friction_laws[0]=1", -EINVAL, "friction_laws", "cannot index");
}

/* brake_isolated: true keeps the vehicle's brake data but takes it out of
 * the physics (braked 0: no brake force); false or absent changes nothing;
 * a non-boolean value, or true on a vehicle without a brake, is rejected
 * with the field's path and the vehicle's name. */
static void brake_isolated_is_read_and_validated(void **state)
{
    (void)state;
    bc_train *t = parse_ok(
        TRAIN(
            "",
            WAGON(", 'brake': " BRAKE(CONST_LAW)) ", " WAGON(", 'brake': " BRAKE(
                CONST_LAW) ", 'brake_isolated': true") ", " WAGON(", 'brake': " BRAKE(CONST_LAW) ","
                                                                                                 " "
                                                                                                 "'"
                                                                                                 "b"
                                                                                                 "r"
                                                                                                 "a"
                                                                                                 "k"
                                                                                                 "e"
                                                                                                 "_"
                                                                                                 "i"
                                                                                                 "s"
                                                                                                 "o"
                                                                                                 "l"
                                                                                                 "a"
                                                                                                 "t"
                                                                                                 "e"
                                                                                                 "d"
                                                                                                 "'"
                                                                                                 ":"
                                                                                                 " "
                                                                                                 "f"
                                                                                                 "a"
                                                                                                 "l"
                                                                                                 "s"
                                                                                                 "e")),
        NULL, 0);
    assert_int_equal(t->vehicles[0].braked, 1);
    assert_int_equal(t->vehicles[0].brake_isolated, 0);
    assert_int_equal(t->vehicles[1].braked, 0);
    assert_int_equal(t->vehicles[1].brake_isolated, 1);
    assert_true(t->vehicles[1].gain_n_per_bar == 50000.0); /* kept, unused */
    assert_int_equal(t->vehicles[2].braked, 1);
    assert_int_equal(t->vehicles[2].brake_isolated, 0);
    free(t);
    expect_error(TRAIN("", WAGON(", 'brake': " BRAKE(CONST_LAW) ", 'brake_isolated': 'yes'")),
                 -EINVAL, "vehicles[0].brake_isolated",
                 "vehicle \"w\": brake_isolated is not a boolean");
    expect_error(TRAIN("", WAGON(", 'brake': " BRAKE(CONST_LAW) ", 'brake_isolated': 1")), -EINVAL,
                 "vehicles[0].brake_isolated", "expected true or false");
    expect_error(
        TRAIN("", WAGON(", 'brake': " BRAKE(CONST_LAW)) ", " WAGON(", 'brake_isolated': true")),
        -EINVAL, "vehicles[1].brake_isolated",
        "vehicle \"w\": brake_isolated is true but the vehicle has no brake");
    /* through --set, on every vehicle entry */
    expect_set_error(TRAIN("", WAGON(", 'brake': " BRAKE(CONST_LAW))),
                     "vehicles[0].brake_isolated=2", -EINVAL, "vehicles[0].brake_isolated",
                     "not a boolean");
    const char *sets[] = {"vehicles[*].brake_isolated=true"};
    t = parse_ok(TRAIN("", WAGON(", 'brake': " BRAKE(CONST_LAW))), sets, 1);
    assert_int_equal(t->vehicles[0].braked, 0);
    free(t);
}

/* brake_units (1..16, default 1, only on a vehicle with a brake) and the
 * train's brake_failure_p ([0, 0.5], default 0) are read as given, and a
 * value outside, or brake units on an unbraked vehicle, is rejected with
 * the field's path. */
#define UNITS(N) ", 'brake': " BRAKE(CONST_LAW) ", 'brake_units': " N
static void brake_units_and_failure_p_are_read_and_validated(void **state)
{
    (void)state;
    bc_train *t =
        parse_ok(TRAIN(", 'brake_failure_p': 1e-4",
                       WAGON(UNITS("4")) ", " WAGON(", 'brake': " BRAKE(CONST_LAW)) ", " WAGON("")),
                 NULL, 0);
    assert_int_equal(t->vehicles[0].brake_units, 4);
    assert_int_equal(t->vehicles[1].brake_units, 1);
    assert_int_equal(bc_vehicle_brake_units(&t->vehicles[2]), 1);
    assert_true(t->brake_failure_p == 1e-4);
    free(t);
    t = parse_ok(TRAIN("", WAGON(UNITS("16"))), NULL, 0);
    assert_true(t->brake_failure_p == 0.0);
    assert_int_equal(t->vehicles[0].brake_units, 16);
    free(t);
    expect_error(TRAIN("", WAGON(UNITS("0"))), -ERANGE, "vehicles[0].brake_units", "1");
    expect_error(TRAIN("", WAGON(UNITS("17"))), -ERANGE, "vehicles[0].brake_units", "16");
    expect_error(TRAIN("", WAGON(UNITS("1.5"))), -EINVAL, "vehicles[0].brake_units", "integer");
    expect_error(TRAIN("", WAGON(", 'brake_units': 2")), -EINVAL, "vehicles[0].brake_units",
                 "vehicle \"w\": brake_units given but the vehicle has no brake");
    expect_error(TRAIN(", 'brake_failure_p': 0.7", WAGON(UNITS("2"))), -ERANGE, "brake_failure_p",
                 "0.5");
    expect_error(TRAIN(", 'brake_failure_p': -1e-9", WAGON(UNITS("2"))), -ERANGE, "brake_failure_p",
                 "0.5");
    expect_set_error(TRAIN("", WAGON(UNITS("2"))), "brake_failure_p=nan", -EINVAL,
                     "brake_failure_p", "");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(brake_units_and_failure_p_are_read_and_validated),
        cmocka_unit_test(ade19_parses_with_si_values),
        cmocka_unit_test(korail_parses_named_laws_gains_and_counts),
        cmocka_unit_test(inline_law_is_shared_by_expanded_vehicles),
        cmocka_unit_test(count_fills_exactly_256_vehicles),
        cmocka_unit_test(long_expanded_name_keeps_its_suffix),
        cmocka_unit_test(file_is_read_from_disk),
        cmocka_unit_test(a_scaled_train_file_reads_back_with_masses_davis_and_effects),
        cmocka_unit_test(a_scaled_train_file_reports_bad_input_and_output),
        cmocka_unit_test(missing_file_is_enoent_with_path_and_reason),
        cmocka_unit_test(failed_read_leaves_the_train_untouched),
        cmocka_unit_test(json_syntax_error_reports_line_and_column),
        cmocka_unit_test(unknown_keys_are_rejected_but_comments_ignored),
        cmocka_unit_test(missing_required_fields_are_named),
        cmocka_unit_test(wrong_types_are_rejected),
        cmocka_unit_test(out_of_range_values_are_rejected),
        cmocka_unit_test(non_integers_are_rejected_where_integers_are_required),
        cmocka_unit_test(count_expansion_beyond_256_vehicles_is_rejected),
        cmocka_unit_test(unknown_friction_law_name_is_rejected),
        cmocka_unit_test(more_than_16_friction_laws_are_rejected),
        cmocka_unit_test(inconsistent_fields_are_rejected),
        cmocka_unit_test(unknown_names_are_rejected),
        cmocka_unit_test(set_changes_a_scalar_before_conversion),
        cmocka_unit_test(set_wildcard_changes_every_entry),
        cmocka_unit_test(set_wildcard_values_are_independent_copies),
        cmocka_unit_test(set_creates_an_optional_object),
        cmocka_unit_test(set_applies_before_count_expansion),
        cmocka_unit_test(set_of_unknown_key_is_rejected),
        cmocka_unit_test(malformed_set_is_rejected),
        cmocka_unit_test(set_index_out_of_range_is_rejected),
        cmocka_unit_test(brake_isolated_is_read_and_validated),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
