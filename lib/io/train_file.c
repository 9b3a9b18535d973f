/* Train-file reader, format "brakecurve-train/1" (docs/train-file.md, which
 * is authoritative: every key, range and default below comes from it).
 *
 * The document is loaded with jansson, the `--set` overrides are applied to
 * it, then it is validated and converted in one pass: km/h become m/s here
 * and only here, the brake gain and the rotating-mass factor are computed,
 * vehicles are expanded by `count`. The train is built in a scratch copy so
 * that the caller's train is left untouched on failure. */
#include "io/train_file.h"

#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <jansson.h>

#include "io/json_util.h"
#include "physics/units.h"

#define FORMAT_NAME "brakecurve-train/1"
#define NAME_BYTES (BC_NAME_MAX - 1)
#define N(a) (sizeof(a) / sizeof((a)[0]))
#define RANGE(lo, hi) (&(const bc__jrange){(lo), (hi), 0, 0})
#define RANGE_OPEN(lo, hi, lo_open, hi_open) (&(const bc__jrange){(lo), (hi), (lo_open), (hi_open)})
#define TRY(expr)                                                                                  \
    do {                                                                                           \
        int rc_ = (expr);                                                                          \
        if (rc_ < 0)                                                                               \
            return rc_;                                                                            \
    } while (0)

typedef struct parser {
    bc__jctx *c;
    bc_train *t;
    /* name of each entry of t->friction that came from friction_laws, NULL
     * for inline laws; points into the document */
    const char *law_name[BC_TRAIN_MAX_FRICTION_LAWS];
} parser;

/* Enter obj[key] if it is an object: 1 and the path extended (restore with
 * bc__jpath_pop(p->c, *mark)), 0 if absent and optional, or an error. */
static int enter(parser *p, json_t *obj, const char *key, int required, const char *expected,
                 json_t **sub, size_t *mark)
{
    *sub = NULL;
    *mark = p->c->path_len;
    int rc = bc__jget_object(p->c, obj, key, required, expected, sub);
    if (rc == 1)
        *mark = bc__jpath_key(p->c, key);
    return rc;
}

static int num(parser *p, json_t *o, const char *key, const bc__jrange *r, int required,
               double *ret)
{
    return bc__jget_number(p->c, o, key, r, required, ret);
}

static int read_davis(parser *p, json_t *o, bc_davis *d)
{
    static const char *const keys[] = {"a_n", "b_n_per_mps", "c_n_per_mps2"};
    TRY(bc__jcheck_keys(p->c, o, keys, N(keys), NULL));
    TRY(num(p, o, "a_n", RANGE(0, INFINITY), 1, &d->a_n));
    TRY(num(p, o, "b_n_per_mps", RANGE(0, INFINITY), 1, &d->b_n_per_mps));
    TRY(num(p, o, "c_n_per_mps2", RANGE(0, INFINITY), 1, &d->c_n_per_mps2));
    return 0;
}

#define DAVIS_EXPECTED "an object {\"a_n\", \"b_n_per_mps\", \"c_n_per_mps2\"}"

/* Optional object holding a Davis law at obj[key]; 1 if read. */
static int read_davis_at(parser *p, json_t *obj, const char *key, int required, bc_davis *d)
{
    json_t *o;
    size_t mark;
    int rc = enter(p, obj, key, required, DAVIS_EXPECTED, &o, &mark);
    if (rc != 1)
        return rc;
    rc = read_davis(p, o, d);
    bc__jpath_pop(p->c, mark);
    return rc < 0 ? rc : 1;
}

static int read_pipe(parser *p, json_t *o, bc_pipe *pipe)
{
    static const char *const keys[] = {"propagation_mps", "running_bar", "full_service_bar",
                                       "valve_delay_s", "vent_tau_s"};
    char fs[32], run[32];
    TRY(bc__jcheck_keys(p->c, o, keys, N(keys), NULL));
    TRY(num(p, o, "propagation_mps", RANGE(50, 350), 0, &pipe->propagation_mps));
    TRY(num(p, o, "running_bar", RANGE(3, 7), 0, &pipe->running_bar));
    int given = num(p, o, "full_service_bar", RANGE_OPEN(0.5, 7, 1, 1), 0, &pipe->full_service_bar);
    TRY(given);
    TRY(num(p, o, "valve_delay_s", RANGE(0, 5), 0, &pipe->valve_delay_s));
    TRY(num(p, o, "vent_tau_s", RANGE(0.01, 30), 0, &pipe->vent_tau_s));
    if (pipe->full_service_bar >= pipe->running_bar) {
        bc__jfmt_double(pipe->full_service_bar, fs, sizeof fs);
        bc__jfmt_double(pipe->running_bar, run, sizeof run);
        return bc__jerr_at(
            p->c, "full_service_bar", -EINVAL, "0.5 < full_service_bar < running_bar",
            "%s%s is not less than running_bar (%s)", fs, given ? "" : " (the default)", run);
    }
    return 0;
}

static int read_adhesion(parser *p, json_t *o)
{
    static const char *const keys[] = {"model", "mu0"};
    const char *name = NULL;
    TRY(bc__jcheck_keys(p->c, o, keys, N(keys), NULL));
    TRY(bc__jget_string(p->c, o, "model", 0, 0, 1, &name));
    if (bc_adhesion_model_from_name(name, &p->t->adhesion_model) < 0)
        return bc__jerr_at(p->c, "model", -EINVAL,
                           "one of: none, bochet, italian, zhang, chinese-diesel, "
                           "chinese-electric, german, japanese, renfe",
                           "unknown adhesion model \"%.40s\"", name);
    p->t->adhesion_mu0 = 0;
    TRY(num(p, o, "mu0", RANGE_OPEN(0, 1, 1, 0), 0, &p->t->adhesion_mu0));
    return 0;
}

/* "effects" (docs/train-file.md, "Effects"): the model terms of
 * physics/effects.h, one object per effect of the diagnose library, every
 * field optional (0: no effect). */
typedef struct effect_field {
    const char *effect, *key;
    size_t offset;
    double lo, hi;
} effect_field;

static const effect_field effect_fields[] = {
    {"friction_fade", "loss", offsetof(bc_effects, fade_loss), 0, 0.8},
    {"friction_fade", "per_j_per_kg", offsetof(bc_effects, fade_per_j_per_kg), 0, 0.05},
    {"low_adhesion", "mu_max", offsetof(bc_effects, adhesion_mu_max), 0.01, 1},
    {"brake_delay", "extra_s", offsetof(bc_effects, delay_extra_s), 0, 10},
    {"brake_delay", "stretch", offsetof(bc_effects, delay_stretch), 0, 5},
    {"pressure_shortfall", "loss", offsetof(bc_effects, pressure_loss), 0, 0.9},
    {"gradient", "grad_permille", offsetof(bc_effects, grad_permille), -50, 50},
    {"running_resistance", "head_wind_mps", offsetof(bc_effects, head_wind_mps), -40, 40},
    {"running_resistance", "delta_a_n", offsetof(bc_effects, davis_delta_a_n), -1e5, 1e5},
    {"running_resistance", "delta_b_n_per_mps", offsetof(bc_effects, davis_delta_b_n_per_mps), -1e4,
     1e4},
    {"running_resistance", "delta_c_n_per_mps2", offsetof(bc_effects, davis_delta_c_n_per_mps2),
     -1e3, 1e3},
#define SHAPE(e, f)                                                                                \
    {e, "d_0_kmh", offsetof(bc_effects, f[0]), -0.8, 2},                                           \
        {e, "d_20_kmh", offsetof(bc_effects, f[1]), -0.8, 2},                                      \
        {e, "d_40_kmh", offsetof(bc_effects, f[2]), -0.8, 2},                                      \
        {e, "d_60_kmh", offsetof(bc_effects, f[3]), -0.8, 2},                                      \
        {e, "d_80_kmh", offsetof(bc_effects, f[4]), -0.8, 2},                                      \
        {e, "d_100_kmh", offsetof(bc_effects, f[5]), -0.8, 2},                                     \
        {e, "d_120_kmh", offsetof(bc_effects, f[6]), -0.8, 2},                                     \
        {e, "d_140_kmh", offsetof(bc_effects, f[7]), -0.8, 2},                                     \
    {                                                                                              \
        e, "d_160_kmh", offsetof(bc_effects, f[8]), -0.8, 2                                        \
    }
    SHAPE("friction_speed_shape", friction_shape),
    SHAPE("adhesion_speed_shape", adhesion_shape),
#undef SHAPE
#define PSHAPE(e, f)                                                                               \
    {e, "d_0_bar", offsetof(bc_effects, f[0]), -0.8, 2},                                           \
        {e, "d_0_5_bar", offsetof(bc_effects, f[1]), -0.8, 2},                                     \
        {e, "d_1_bar", offsetof(bc_effects, f[2]), -0.8, 2},                                       \
        {e, "d_1_5_bar", offsetof(bc_effects, f[3]), -0.8, 2},                                     \
        {e, "d_2_bar", offsetof(bc_effects, f[4]), -0.8, 2},                                       \
        {e, "d_2_5_bar", offsetof(bc_effects, f[5]), -0.8, 2},                                     \
        {e, "d_3_bar", offsetof(bc_effects, f[6]), -0.8, 2},                                       \
        {e, "d_3_5_bar", offsetof(bc_effects, f[7]), -0.8, 2},                                     \
    {                                                                                              \
        e, "d_4_bar", offsetof(bc_effects, f[8]), -0.8, 2                                          \
    }
    PSHAPE("friction_pressure_shape", friction_pressure_shape),
#undef PSHAPE
#define ESHAPE(e, f)                                                                               \
    {e, "d_0_j_per_kg", offsetof(bc_effects, f[0]), -0.8, 2},                                      \
        {e, "d_100_j_per_kg", offsetof(bc_effects, f[1]), -0.8, 2},                                \
        {e, "d_200_j_per_kg", offsetof(bc_effects, f[2]), -0.8, 2},                                \
        {e, "d_300_j_per_kg", offsetof(bc_effects, f[3]), -0.8, 2},                                \
        {e, "d_400_j_per_kg", offsetof(bc_effects, f[4]), -0.8, 2},                                \
        {e, "d_500_j_per_kg", offsetof(bc_effects, f[5]), -0.8, 2},                                \
        {e, "d_600_j_per_kg", offsetof(bc_effects, f[6]), -0.8, 2},                                \
        {e, "d_700_j_per_kg", offsetof(bc_effects, f[7]), -0.8, 2},                                \
    {                                                                                              \
        e, "d_800_j_per_kg", offsetof(bc_effects, f[8]), -0.8, 2                                   \
    }
    ESHAPE("friction_energy_shape", friction_energy_shape),
#undef ESHAPE
};

json_t *bc_train_file_effects_json(const bc_effects *fx)
{
    json_t *o = json_object();
    json_t *e = NULL;
    for (size_t i = 0; o && i < N(effect_fields); i++) {
        const effect_field *f = &effect_fields[i];
        if (i == 0 || strcmp(f->effect, effect_fields[i - 1].effect) != 0)
            e = NULL; /* a new effect: its object once a term is set */
        double v = *(const double *)(const void *)((const char *)fx + f->offset);
        if (v == 0.0)
            continue;
        if (!e) {
            e = json_object();
            json_object_set_new(o, f->effect, e);
        }
        json_object_set_new(e, f->key, json_real(v));
    }
    return o;
}

static int read_effect(parser *p, json_t *o, const char *effect)
{
    const char *keys[BC_EFFECTS_SHAPE_KNOTS];
    size_t n = 0;
    for (size_t i = 0; i < N(effect_fields); i++) {
        if (strcmp(effect_fields[i].effect, effect) == 0)
            keys[n++] = effect_fields[i].key;
    }
    TRY(bc__jcheck_keys(p->c, o, keys, n, NULL));
    for (size_t i = 0; i < N(effect_fields); i++) {
        const effect_field *f = &effect_fields[i];
        if (strcmp(f->effect, effect) != 0)
            continue;
        double *dst = (double *)(void *)((char *)&p->t->effects + f->offset);
        TRY(num(p, o, f->key, RANGE(f->lo, f->hi), 0, dst));
    }
    return 0;
}

static int read_effects(parser *p, json_t *o)
{
    static const char *const keys[] = {"friction_fade",
                                       "low_adhesion",
                                       "brake_delay",
                                       "pressure_shortfall",
                                       "gradient",
                                       "running_resistance",
                                       "friction_speed_shape",
                                       "adhesion_speed_shape",
                                       "friction_pressure_shape",
                                       "friction_energy_shape",
                                       "source"};
    TRY(bc__jcheck_keys(p->c, o, keys, N(keys), NULL));
    const char *s = NULL;
    TRY(bc__jget_string(p->c, o, "source", 0, 0, 0, &s));
    for (size_t i = 0; i + 1 < N(keys); i++) {
        json_t *e;
        size_t mark;
        int rc = enter(p, o, keys[i], 0, "an object of the effect's parameters", &e, &mark);
        if (rc == 1) {
            rc = read_effect(p, e, keys[i]);
            bc__jpath_pop(p->c, mark);
        }
        TRY(rc);
    }
    return 0;
}

/* Brake cylinder (docs/train-file.md, "Cylinder"). */
static int read_cylinder(parser *p, json_t *o, bc_cylinder *cyl)
{
    static const char *const all[] = {"model",         "p_max_bar",         "t_start_s",
                                      "t_end_s",       "delay_s",           "delta_per_s",
                                      "delay_s_per_m", "delta_per_s_per_m", "stage1_bar",
                                      "stage1_s",      "ramp_bar_per_s"};
    static const char *const models[] = {"smoothstep", "exponential", "two-stage"};
    static const bc_cylinder_model kinds[] = {BC_CYLINDER_SMOOTHSTEP, BC_CYLINDER_EXPONENTIAL,
                                              BC_CYLINDER_TWO_STAGE};
    static const char *const smooth[] = {"model", "p_max_bar", "t_start_s", "t_end_s"};
    static const char *const expo[] = {"model",       "p_max_bar",     "delay_s",
                                       "delta_per_s", "delay_s_per_m", "delta_per_s_per_m"};
    static const char *const two[] = {"model",      "p_max_bar", "delay_s",
                                      "stage1_bar", "stage1_s",  "ramp_bar_per_s"};
    bc__jctx *c = p->c;
    char a[32], b[32];
    int m = 0;
    TRY(bc__jcheck_keys(c, o, all, N(all), NULL));
    TRY(bc__jget_enum(c, o, "model", models, N(models), 1, &m));
    memset(cyl, 0, sizeof *cyl);
    cyl->model = kinds[m];
    TRY(num(p, o, "p_max_bar", RANGE(0.1, 10), 1, &cyl->p_max_bar));
    switch (cyl->model) {
    case BC_CYLINDER_SMOOTHSTEP:
        TRY(bc__jcheck_keys(c, o, smooth, N(smooth), "the smoothstep model"));
        TRY(num(p, o, "t_start_s", RANGE(0, 30), 1, &cyl->t_start_s));
        TRY(num(p, o, "t_end_s", RANGE(0, 60), 1, &cyl->t_end_s));
        if (cyl->t_end_s <= cyl->t_start_s) {
            bc__jfmt_double(cyl->t_end_s, a, sizeof a);
            bc__jfmt_double(cyl->t_start_s, b, sizeof b);
            return bc__jerr_at(c, "t_end_s", -EINVAL, "t_start_s < t_end_s <= 60",
                               "%s must be greater than t_start_s (%s)", a, b);
        }
        break;
    case BC_CYLINDER_EXPONENTIAL:
        TRY(bc__jcheck_keys(c, o, expo, N(expo), "the exponential model"));
        TRY(num(p, o, "delay_s", RANGE(0, 30), 1, &cyl->delay_s));
        TRY(num(p, o, "delta_per_s", RANGE(0.01, 50), 1, &cyl->delta_per_s));
        TRY(num(p, o, "delay_s_per_m", RANGE(0, 0.1), 0, &cyl->delay_s_per_m));
        TRY(num(p, o, "delta_per_s_per_m", RANGE(-1, 1), 0, &cyl->delta_per_s_per_m));
        break;
    case BC_CYLINDER_TWO_STAGE:
        TRY(bc__jcheck_keys(c, o, two, N(two), "the two-stage model"));
        TRY(num(p, o, "delay_s", RANGE(0, 30), 1, &cyl->delay_s));
        TRY(num(p, o, "stage1_bar", RANGE(0, 10), 1, &cyl->stage1_bar));
        TRY(num(p, o, "stage1_s", RANGE(0.001, 10), 1, &cyl->stage1_s));
        TRY(num(p, o, "ramp_bar_per_s", RANGE(0.01, 50), 1, &cyl->ramp_bar_per_s));
        if (cyl->stage1_bar > cyl->p_max_bar) {
            bc__jfmt_double(cyl->stage1_bar, a, sizeof a);
            bc__jfmt_double(cyl->p_max_bar, b, sizeof b);
            return bc__jerr_at(c, "stage1_bar", -EINVAL, "0 <= stage1_bar <= p_max_bar",
                               "%s is greater than p_max_bar (%s)", a, b);
        }
        break;
    }
    return 0;
}

#define GAIN_FORMS                                                                                 \
    "exactly one form: rigging {cylinders, area_m2, rigging_ratio, efficiency} or lumped "         \
    "{lumped_n_per_bar}"

/* Brake gain: rigging n S 1e5 r eta [N/bar], or lumped k_p. */
static int read_gain(parser *p, json_t *o, bc_vehicle *v)
{
    static const char *const keys[] = {"cylinders",  "area_m2",      "rigging_ratio",
                                       "efficiency", "approach_bar", "lumped_n_per_bar"};
    bc__jctx *c = p->c;
    const char *rig_key = NULL;
    TRY(bc__jcheck_keys(c, o, keys, N(keys), NULL));
    for (size_t i = 0; i < 4 && !rig_key; i++)
        if (json_object_get(o, keys[i]))
            rig_key = keys[i];
    int lumped = json_object_get(o, "lumped_n_per_bar") != NULL;
    if (rig_key && lumped)
        return bc__jerr(c, -EINVAL, GAIN_FORMS, "has both the rigging key %s and lumped_n_per_bar",
                        rig_key);
    if (!rig_key && !lumped)
        return bc__jerr(c, -EINVAL, GAIN_FORMS, "has neither form");
    if (rig_key) {
        int n = 0;
        double area = 0, ratio = 0, eta = 0;
        TRY(bc__jget_int(c, o, "cylinders", 1, 64, 1, &n));
        TRY(num(p, o, "area_m2", RANGE(0.001, 0.5), 1, &area));
        TRY(num(p, o, "rigging_ratio", RANGE(0.1, 20), 1, &ratio));
        TRY(num(p, o, "efficiency", RANGE(0.1, 1), 1, &eta));
        v->gain_n_per_bar = (double)n * area * BC_PA_PER_BAR * ratio * eta;
    } else {
        TRY(num(p, o, "lumped_n_per_bar", RANGE(1, 1e7), 1, &v->gain_n_per_bar));
    }
    v->approach_bar = 0;
    TRY(num(p, o, "approach_bar", RANGE(0, 1), 0, &v->approach_bar));
    return 0;
}

#define POINTS_EXPECTED "an array of at least 3 objects {\"v_kmh\", \"mu\"}"

/* Regression law: fit the dynamometer points (speeds converted to m/s). */
static int read_points(parser *p, json_t *o, bc_friction_fit *fit)
{
    static const char *const keys[] = {"v_kmh", "mu"};
    bc__jctx *c = p->c;
    json_t *pts;
    TRY(bc__jget_array(c, o, "points", 1, POINTS_EXPECTED, &pts));
    size_t mark = bc__jpath_key(c, "points");
    size_t n = json_array_size(pts);
    double *v = NULL;
    int rc = 0;
    if (n < 3) {
        rc = bc__jerr(c, -EINVAL, POINTS_EXPECTED, "%zu points", n);
        goto out;
    }
    v = malloc(2 * n * sizeof *v);
    if (!v) {
        rc = bc__jerr(c, -ENOMEM, NULL, "out of memory");
        goto out;
    }
    double *mu = v + n;
    int same = 1;
    for (size_t i = 0; i < n && rc >= 0; i++) {
        json_t *pt = json_array_get(pts, i);
        size_t m = bc__jpath_index(c, i);
        rc = bc__jexpect_object(c, pt, "an object {\"v_kmh\", \"mu\"}");
        if (rc >= 0)
            rc = bc__jcheck_keys(c, pt, keys, N(keys), NULL);
        if (rc >= 0)
            rc = num(p, pt, "v_kmh", RANGE(0, 400), 1, &v[i]);
        if (rc >= 0)
            rc = num(p, pt, "mu", RANGE_OPEN(0, 1, 1, 1), 1, &mu[i]);
        bc__jpath_pop(c, m);
        if (rc >= 0 && v[i] != v[0])
            same = 0;
    }
    if (rc < 0)
        goto out;
    if (same) {
        char s[32];
        bc__jfmt_double(v[0], s, sizeof s);
        rc =
            bc__jerr(c, -EINVAL, "points at two or more speeds", "all %zu points at %s km/h", n, s);
        goto out;
    }
    for (size_t i = 0; i < n; i++)
        v[i] = bc_kmh_to_mps(v[i]);
    rc = bc_friction_fit_points(v, mu, n, fit);
    if (rc < 0)
        rc = bc__jerr(c, rc, "points a straight line can be fitted to",
                      "the regression cannot be fitted (error %d)", rc);
out:
    free(v);
    bc__jpath_pop(c, mark);
    return rc < 0 ? rc : 0;
}

#define ROWS_EXPECTED "an array of 1 to 16 rows {\"v_kmh\", \"pi_low\", ...}"
#define ORDER_EXPECTED "pi_low <= ci_low <= mean <= ci_high <= pi_high"

static int read_row(parser *p, json_t *row, size_t i, double prev_kmh, bc_friction_table *tb,
                    double *ret_kmh)
{
    static const char *const keys[] = {"v_kmh", "pi_low", "ci_low", "mean", "ci_high", "pi_high"};
    static const bc_friction_bound bound[] = {0,
                                              BC_FRICTION_PI_LOW,
                                              BC_FRICTION_CI_LOW,
                                              BC_FRICTION_MEAN,
                                              BC_FRICTION_CI_HIGH,
                                              BC_FRICTION_PI_HIGH};
    bc__jctx *c = p->c;
    char a[32], b[32];
    double prev = 0;
    TRY(bc__jexpect_object(c, row,
                           "an object {\"v_kmh\", \"pi_low\", \"ci_low\", \"mean\", "
                           "\"ci_high\", \"pi_high\"}"));
    TRY(bc__jcheck_keys(c, row, keys, N(keys), NULL));
    TRY(num(p, row, "v_kmh", RANGE(0, 400), 1, ret_kmh));
    if (i > 0 && *ret_kmh <= prev_kmh) {
        bc__jfmt_double(*ret_kmh, a, sizeof a);
        bc__jfmt_double(prev_kmh, b, sizeof b);
        return bc__jerr_at(c, "v_kmh", -EINVAL, "rows at strictly increasing speeds",
                           "%s is not greater than the previous row's v_kmh (%s)", a, b);
    }
    for (size_t k = 1; k < N(keys); k++) {
        double x = 0;
        TRY(num(p, row, keys[k], RANGE_OPEN(0, 1, 1, 1), 1, &x));
        if (k > 1 && x < prev) {
            bc__jfmt_double(x, a, sizeof a);
            bc__jfmt_double(prev, b, sizeof b);
            return bc__jerr_at(c, keys[k], -EINVAL, ORDER_EXPECTED, "%s is less than %s (%s)", a,
                               keys[k - 1], b);
        }
        tb->mu[bound[k]][i] = x;
        prev = x;
    }
    return 0;
}

/* Published interval table (rows in km/h, stored in m/s). */
static int read_table(parser *p, json_t *o, bc_friction_table *tb)
{
    bc__jctx *c = p->c;
    json_t *rows;
    double kmh[BC_FRICTION_TABLE_MAX_ROWS];
    TRY(num(p, o, "confidence", RANGE(0.5, 0.9999), 1, &tb->confidence));
    tb->dof = 0;
    TRY(bc__jget_int(c, o, "dof", 1, INT_MAX, 0, &tb->dof));
    TRY(bc__jget_array(c, o, "rows", 1, ROWS_EXPECTED, &rows));
    size_t n = json_array_size(rows);
    if (n < 1 || n > BC_FRICTION_TABLE_MAX_ROWS)
        return bc__jerr_at(c, "rows", n ? -ERANGE : -EINVAL, ROWS_EXPECTED, "%zu rows", n);
    size_t mark = bc__jpath_key(c, "rows");
    for (size_t i = 0; i < n; i++) {
        size_t m = bc__jpath_index(c, i);
        int rc = read_row(p, json_array_get(rows, i), i, i ? kmh[i - 1] : 0, tb, &kmh[i]);
        bc__jpath_pop(c, m);
        if (rc < 0)
            return rc;
    }
    bc__jpath_pop(c, mark);
    tb->n_rows = (int)n;
    for (size_t i = 0; i < n; i++)
        tb->v_mps[i] = bc_kmh_to_mps(kmh[i]);
    return 0;
}

/* One friction law object (docs/train-file.md, "Friction laws"). */
static int read_law(parser *p, json_t *o, bc_friction_law *law)
{
    static const char *const all[] = {
        "law",        "basis",  "scale",      "k1",  "k2_s_per_m", "k3_s_per_m", "k4_per_bar",
        "k5_per_bar", "points", "confidence", "dof", "rows",       "mu",         "cv"};
    static const char *const names[] = {"cast-iron", "regression", "table", "constant"};
    static const bc_friction_kind kinds[] = {BC_FRICTION_CAST_IRON, BC_FRICTION_REGRESSION,
                                             BC_FRICTION_TABLE, BC_FRICTION_CONSTANT};
    static const char *const bases[] = {"instantaneous", "mean-by-initial-speed"};
    static const char *const cast[] = {"law",        "basis",      "scale",      "k1", "k2_s_per_m",
                                       "k3_s_per_m", "k4_per_bar", "k5_per_bar", "cv"};
    static const char *const regr[] = {"law", "basis", "scale", "points"};
    static const char *const table[] = {"law", "basis", "scale", "confidence", "dof", "rows"};
    static const char *const constant[] = {"law", "basis", "scale", "mu", "cv"};
    bc__jctx *c = p->c;
    int kind = 0, basis = 0;
    TRY(bc__jcheck_keys(c, o, all, N(all), NULL));
    TRY(bc__jget_enum(c, o, "law", names, N(names), 1, &kind));
    memset(law, 0, sizeof *law);
    law->kind = kinds[kind];
    int statistical = law->kind == BC_FRICTION_REGRESSION || law->kind == BC_FRICTION_TABLE;
    TRY(bc__jget_enum(c, o, "basis", bases, N(bases), statistical, &basis));
    if (!statistical && basis != 0)
        return bc__jerr_at(c, "basis", -EINVAL, "\"instantaneous\" or no basis",
                           "\"mean-by-initial-speed\" is not possible for a %s law", names[kind]);
    law->basis = basis ? BC_MU_MEAN_BY_INITIAL_SPEED : BC_MU_INSTANTANEOUS;
    law->scale = 1;
    TRY(num(p, o, "scale", RANGE(0.1, 3), 0, &law->scale));
    if (!statistical) /* laws without intervals: an optional relative spread */
        TRY(num(p, o, "cv", RANGE(0, 0.5), 0, &law->cv));
    switch (law->kind) {
    case BC_FRICTION_CAST_IRON: {
        bc_cast_iron *ci = &law->u.cast_iron;
        TRY(bc__jcheck_keys(c, o, cast, N(cast), "a cast-iron law"));
        *ci = bc_cast_iron_default();
        TRY(num(p, o, "k1", RANGE_OPEN(0, 1, 1, 0), 0, &ci->k1));
        TRY(num(p, o, "k2_s_per_m", RANGE(0, 10), 0, &ci->k2_s_per_m));
        TRY(num(p, o, "k3_s_per_m", RANGE(0, 10), 0, &ci->k3_s_per_m));
        TRY(num(p, o, "k4_per_bar", RANGE(0, 10), 0, &ci->k4_per_bar));
        TRY(num(p, o, "k5_per_bar", RANGE(0, 10), 0, &ci->k5_per_bar));
        break;
    }
    case BC_FRICTION_REGRESSION:
        TRY(bc__jcheck_keys(c, o, regr, N(regr), "a regression law"));
        TRY(read_points(p, o, &law->u.fit));
        break;
    case BC_FRICTION_TABLE:
        TRY(bc__jcheck_keys(c, o, table, N(table), "a table law"));
        TRY(read_table(p, o, &law->u.table));
        break;
    case BC_FRICTION_CONSTANT:
        TRY(bc__jcheck_keys(c, o, constant, N(constant), "a constant law"));
        TRY(num(p, o, "mu", RANGE(0, 1), 1, &law->u.constant_mu));
        break;
    }
    return 0;
}

/* Read a law object (at the current path) into a new entry of t->friction. */
static int add_law(parser *p, json_t *o, const char *name, int *ret_index)
{
    bc_train *t = p->t;
    if (t->n_friction_laws >= BC_TRAIN_MAX_FRICTION_LAWS)
        return bc__jerr(p->c, -ERANGE, "at most 16 distinct friction laws in a train",
                        "friction law number %d", t->n_friction_laws + 1);
    int i = t->n_friction_laws;
    TRY(read_law(p, o, &t->friction[i]));
    p->law_name[i] = name;
    t->n_friction_laws++;
    *ret_index = i;
    return 0;
}

#define LAW_EXPECTED "a friction law object {\"law\": ...}"

static int read_friction_laws(parser *p, json_t *laws)
{
    const char *key;
    json_t *o;
    json_object_foreach(laws, key, o)
    {
        int index = 0;
        if (key[0] == '_')
            continue;
        size_t mark = bc__jpath_key(p->c, key);
        int rc = bc__jexpect_object(p->c, o, LAW_EXPECTED);
        if (rc >= 0)
            rc = add_law(p, o, key, &index);
        bc__jpath_pop(p->c, mark);
        if (rc < 0)
            return rc;
    }
    return 0;
}

/* brake.friction: a name of friction_laws, or an inline law (current path). */
static int read_brake_friction(parser *p, json_t *f, bc_vehicle *v)
{
    char d[80];
    if (json_is_object(f))
        return add_law(p, f, NULL, &v->friction_law);
    if (!json_is_string(f)) {
        bc__jdescribe(f, d, sizeof d);
        return bc__jerr(p->c, -EINVAL, "the name of an entry of friction_laws or " LAW_EXPECTED,
                        "got %s", d);
    }
    const char *name = json_string_value(f);
    char known[256] = "";
    for (int i = 0; i < p->t->n_friction_laws; i++) {
        if (!p->law_name[i])
            continue;
        if (strcmp(p->law_name[i], name) == 0) {
            v->friction_law = i;
            return 0;
        }
        size_t used = strlen(known);
        snprintf(known + used, sizeof known - used, "%s%s", used ? ", " : "", p->law_name[i]);
    }
    char expected[300];
    if (known[0])
        snprintf(expected, sizeof expected, "a name of friction_laws: %s", known);
    else
        snprintf(expected, sizeof expected, "%s; the file has no friction_laws", LAW_EXPECTED);
    return bc__jerr(p->c, -EINVAL, expected, "unknown friction law \"%.40s\"", name);
}

#define MODE_EXPECTED "an object {\"cylinder\": {\"model\": ...}}"

static int read_mode(parser *p, json_t *brake, const char *key, bc_cylinder *cyl)
{
    static const char *const keys[] = {"cylinder"};
    json_t *o, *co;
    size_t mark, cmark;
    TRY(enter(p, brake, key, 1, MODE_EXPECTED, &o, &mark));
    int rc = bc__jcheck_keys(p->c, o, keys, N(keys), NULL);
    if (rc >= 0)
        rc = enter(p, o, "cylinder", 1, "an object {\"model\": ...}", &co, &cmark);
    if (rc >= 0) {
        rc = read_cylinder(p, co, cyl);
        bc__jpath_pop(p->c, cmark);
    }
    bc__jpath_pop(p->c, mark);
    return rc;
}

static int read_brake(parser *p, json_t *o, bc_vehicle *v)
{
    static const char *const keys[] = {"gain", "friction", "service", "emergency"};
    json_t *g;
    size_t mark;
    TRY(bc__jcheck_keys(p->c, o, keys, N(keys), NULL));
    TRY(enter(p, o, "gain", 1, "an object: " GAIN_FORMS, &g, &mark));
    int rc = read_gain(p, g, v);
    bc__jpath_pop(p->c, mark);
    TRY(rc);

    json_t *f = json_object_get(o, "friction");
    if (!f)
        return bc__jerr_at(p->c, "friction", -EINVAL,
                           "the name of an entry of friction_laws or " LAW_EXPECTED, "missing");
    mark = bc__jpath_key(p->c, "friction");
    rc = read_brake_friction(p, f, v);
    bc__jpath_pop(p->c, mark);
    TRY(rc);

    TRY(read_mode(p, o, "service", &v->cylinder[BC_BRAKE_SERVICE]));
    TRY(read_mode(p, o, "emergency", &v->cylinder[BC_BRAKE_EMERGENCY]));
    v->braked = 1;
    return 0;
}

#define ROT_FORMS "either {\"factor\": beta} or {\"wheel_inertia_kgm2\": J, \"wheels\": n}"

/* beta as given, or n J / (r^2 M) with r = wheel_diameter_m / 2. Sets
 * *needs_diameter (and returns 0) if the wheel form comes without a diameter. */
static int read_rotating(parser *p, json_t *o, bc_vehicle *v, int *needs_diameter)
{
    static const char *const keys[] = {"factor", "wheel_inertia_kgm2", "wheels"};
    bc__jctx *c = p->c;
    int factor = json_object_get(o, "factor") != NULL;
    int wheel = json_object_get(o, "wheel_inertia_kgm2") || json_object_get(o, "wheels");
    TRY(bc__jcheck_keys(c, o, keys, N(keys), NULL));
    if (factor && wheel)
        return bc__jerr(c, -EINVAL, ROT_FORMS, "has both factor and the wheel-inertia form");
    if (!factor && !wheel)
        return bc__jerr(c, -EINVAL, ROT_FORMS, "has neither form");
    if (factor)
        return num(p, o, "factor", RANGE(0, 0.5), 1, &v->rot_mass_factor);
    double j = 0;
    int wheels = 0;
    TRY(num(p, o, "wheel_inertia_kgm2", RANGE_OPEN(0, 1e4, 1, 0), 1, &j));
    TRY(bc__jget_int(c, o, "wheels", 1, 64, 1, &wheels));
    if (v->wheel_diameter_m <= 0) {
        *needs_diameter = 1;
        return 0;
    }
    double r = v->wheel_diameter_m / 2;
    double beta = (double)wheels * j / (r * r * v->mass_kg);
    if (beta > 0.5) {
        char b[32];
        bc__jfmt_double(beta, b, sizeof b);
        return bc__jerr(c, -ERANGE, "a factor in [0, 0.5]",
                        "wheels x wheel_inertia_kgm2 / (r^2 mass_kg) gives the factor %s", b);
    }
    v->rot_mass_factor = beta;
    return 0;
}

/* "brake_isolated": true marks the vehicle's brake as isolated (cut out):
 * kept as described, but braked 0, so it gives no force. Needs a brake. */
static int read_isolated(parser *p, json_t *o, bc_vehicle *v)
{
    json_t *b = json_object_get(o, "brake_isolated");
    if (!b)
        return 0;
    if (!json_is_boolean(b))
        return bc__jerr_at(p->c, "brake_isolated", -EINVAL, "true or false",
                           "vehicle \"%.40s\": brake_isolated is not a boolean", v->name);
    if (!json_is_true(b))
        return 0;
    if (!v->braked)
        return bc__jerr_at(
            p->c, "brake_isolated", -EINVAL, "false, or a vehicle with a \"brake\" object",
            "vehicle \"%.40s\": brake_isolated is true but the vehicle has no brake", v->name);
    v->braked = 0;
    v->brake_isolated = 1;
    return 0;
}

/* "brake_units": the brake's independent units (bogies, distributors),
 * for brake failures (docs/train-file.md). Needs a brake. */
static int read_units(parser *p, json_t *o, bc_vehicle *v)
{
    v->brake_units = 1;
    if (!json_object_get(o, "brake_units"))
        return 0;
    int n = 1;
    TRY(bc__jget_int(p->c, o, "brake_units", 1, BC_VEHICLE_MAX_BRAKE_UNITS, 0, &n));
    if (!v->braked && !v->brake_isolated)
        return bc__jerr_at(p->c, "brake_units", -EINVAL, "a vehicle with a \"brake\" object",
                           "vehicle \"%.40s\": brake_units given but the vehicle has no brake",
                           v->name);
    v->brake_units = n;
    return 0;
}

#define VEH_LIMIT_EXPECTED "at most 256 vehicles after count expansion"

/* One entry of `vehicles` (current path vehicles[i]); `before` vehicles
 * precede it, *ret_count is its count. */
static int read_vehicle(parser *p, json_t *o, int before, bc_vehicle *v, int *ret_count)
{
    static const char *const keys[] = {"name",
                                       "count",
                                       "mass_kg",
                                       "length_m",
                                       "rotating_mass",
                                       "wheel_diameter_m",
                                       "braked_weight_fraction",
                                       "davis",
                                       "brake",
                                       "brake_isolated",
                                       "brake_units"};
    bc__jctx *c = p->c;
    const char *name = NULL;
    int count = 1, needs_diameter = 0;
    json_t *sub;
    size_t mark;
    TRY(bc__jexpect_object(c, o, "a vehicle object {\"name\", \"mass_kg\", ...}"));
    TRY(bc__jcheck_keys(c, o, keys, N(keys), NULL));
    TRY(bc__jget_string(c, o, "name", 1, NAME_BYTES, 1, &name));
    memcpy(v->name, name, strlen(name) + 1);
    int given = bc__jget_int(c, o, "count", 1, BC_TRAIN_MAX_VEHICLES, 0, &count);
    TRY(given);
    if (count > BC_TRAIN_MAX_VEHICLES - before) {
        if (given)
            return bc__jerr_at(c, "count", -ERANGE, VEH_LIMIT_EXPECTED,
                               "%d makes the train %d vehicles long", count, before + count);
        return bc__jerr(c, -ERANGE, VEH_LIMIT_EXPECTED, "vehicle number %d", before + 1);
    }
    *ret_count = count;
    TRY(num(p, o, "mass_kg", RANGE(100, 5e5), 1, &v->mass_kg));
    TRY(num(p, o, "length_m", RANGE(1, 100), 1, &v->length_m));
    TRY(num(p, o, "wheel_diameter_m", RANGE(0.3, 1.5), 0, &v->wheel_diameter_m));
    int rc = enter(p, o, "rotating_mass", 0, "an object: " ROT_FORMS, &sub, &mark);
    if (rc == 1) {
        rc = read_rotating(p, sub, v, &needs_diameter);
        bc__jpath_pop(c, mark);
    }
    TRY(rc);
    if (needs_diameter)
        return bc__jerr_at(c, "wheel_diameter_m", -EINVAL, "a number in [0.3, 1.5]",
                           "missing, but rotating_mass.wheel_inertia_kgm2 needs it");
    v->braked_weight_fraction = 1;
    TRY(num(p, o, "braked_weight_fraction", RANGE(0, 1), 0, &v->braked_weight_fraction));
    rc = read_davis_at(p, o, "davis", 0, &v->davis);
    TRY(rc);
    v->has_davis = rc == 1;
    rc = enter(p, o, "brake", 0, "an object {\"gain\", \"friction\", \"service\", \"emergency\"}",
               &sub, &mark);
    if (rc == 1) {
        rc = read_brake(p, sub, v);
        bc__jpath_pop(c, mark);
    }
    TRY(rc);
    TRY(read_isolated(p, o, v));
    return read_units(p, o, v);
}

/* "name" for a single vehicle, "name#k" (k from 1) for the k-th of a count;
 * the name is shortened (on a UTF-8 boundary) so that the suffix fits. */
static void expanded_name(char *dst, const char *base, int k, int count)
{
    char suffix[16] = "";
    if (count > 1)
        snprintf(suffix, sizeof suffix, "#%d", k);
    size_t room = NAME_BYTES - strlen(suffix);
    size_t len = strlen(base);
    if (len > room) {
        len = room;
        while (len > 0 && ((unsigned char)base[len] & 0xc0) == 0x80)
            len--;
    }
    memcpy(dst, base, len);
    memcpy(dst + len, suffix, strlen(suffix) + 1);
}

static int read_vehicles(parser *p, json_t *arr)
{
    bc_train *t = p->t;
    size_t n = json_array_size(arr);
    if (n == 0)
        return bc__jerr(p->c, -EINVAL, "1 to 256 vehicles", "an empty array");
    for (size_t i = 0; i < n; i++) {
        bc_vehicle v;
        int count = 1;
        memset(&v, 0, sizeof v);
        size_t mark = bc__jpath_index(p->c, i);
        int rc = read_vehicle(p, json_array_get(arr, i), t->n_vehicles, &v, &count);
        bc__jpath_pop(p->c, mark);
        TRY(rc);
        for (int k = 1; k <= count; k++) {
            bc_vehicle *dst = &t->vehicles[t->n_vehicles++];
            *dst = v;
            expanded_name(dst->name, v.name, k, count);
        }
    }
    return 0;
}

static int read_train(parser *p, json_t *doc)
{
    static const char *const keys[] = {
        "format",        "name",     "source",  "brake_pipe",    "resistance",     "adhesion",
        "friction_laws", "vehicles", "effects", "max_speed_kmh", "brake_failure_p"};
    static const char *const res_keys[] = {"davis"};
    bc__jctx *c = p->c;
    bc_train *t = p->t;
    const char *s = NULL;
    json_t *o;
    size_t mark;
    int rc;

    TRY(bc__jcheck_keys(c, doc, keys, N(keys), NULL));
    TRY(bc__jget_string(c, doc, "format", 0, 0, 1, &s));
    if (strcmp(s, FORMAT_NAME) != 0)
        return bc__jerr_at(c, "format", -EINVAL, "\"" FORMAT_NAME "\"", "unknown format \"%.40s\"",
                           s);
    TRY(bc__jget_string(c, doc, "name", 1, NAME_BYTES, 1, &s));
    memcpy(t->name, s, strlen(s) + 1);
    TRY(bc__jget_string(c, doc, "source", 0, 0, 0, &s));
    double vmax_kmh = 0.0;
    TRY(num(p, doc, "max_speed_kmh", RANGE_OPEN(0, 500, 1, 0), 0, &vmax_kmh));
    t->max_speed_mps = vmax_kmh / 3.6;
    t->brake_failure_p = 0.0;
    TRY(num(p, doc, "brake_failure_p", RANGE(0, 0.5), 0, &t->brake_failure_p));

    t->pipe = bc_pipe_default();
    rc = enter(p, doc, "brake_pipe", 0, "an object {\"propagation_mps\", ...}", &o, &mark);
    if (rc == 1) {
        rc = read_pipe(p, o, &t->pipe);
        bc__jpath_pop(c, mark);
    }
    TRY(rc);

    rc = enter(p, doc, "resistance", 0, "an object {\"davis\": " DAVIS_EXPECTED "}", &o, &mark);
    if (rc == 1) {
        rc = bc__jcheck_keys(c, o, res_keys, N(res_keys), NULL);
        if (rc >= 0)
            rc = read_davis_at(p, o, "davis", 1, &t->davis);
        t->has_davis = rc == 1;
        bc__jpath_pop(c, mark);
    }
    TRY(rc);

    t->adhesion_model = BC_ADHESION_NONE;
    t->adhesion_mu0 = 0;
    rc = enter(p, doc, "adhesion", 0, "an object {\"model\": NAME, \"mu0\": M}", &o, &mark);
    if (rc == 1) {
        rc = read_adhesion(p, o);
        bc__jpath_pop(c, mark);
    }
    TRY(rc);

    rc = enter(p, doc, "friction_laws", 0, "an object {\"NAME\": law, ...}", &o, &mark);
    if (rc == 1) {
        rc = read_friction_laws(p, o);
        bc__jpath_pop(c, mark);
    }
    TRY(rc);

    rc = enter(p, doc, "effects", 0, "an object {\"friction_fade\": {...}, ...}", &o, &mark);
    if (rc == 1) {
        rc = read_effects(p, o);
        bc__jpath_pop(c, mark);
    }
    TRY(rc);

    TRY(bc__jget_array(c, doc, "vehicles", 1, "an array of 1 to 256 vehicles", &o));
    mark = bc__jpath_key(c, "vehicles");
    rc = read_vehicles(p, o);
    bc__jpath_pop(c, mark);
    return rc;
}

/* Overrides, validation, conversion and bc_train_finish on a loaded
 * document; ret is written only on success. */
static int build(bc__jctx *c, json_t *doc, const char *const *sets, size_t n_sets, bc_train *ret)
{
    char d[80];
    if (!json_is_object(doc)) {
        bc__jdescribe(doc, d, sizeof d);
        return bc__jerr(c, -EINVAL, "a JSON object", "top level: got %s", d);
    }
    for (size_t i = 0; i < n_sets; i++)
        TRY(bc__jset_apply(c, doc, sets[i]));
    parser p;
    memset(&p, 0, sizeof p);
    p.c = c;
    p.t = calloc(1, sizeof *p.t);
    if (!p.t)
        return bc__jerr(c, -ENOMEM, NULL, "out of memory");
    int rc = read_train(&p, doc);
    if (rc >= 0) {
        rc = bc_train_finish(p.t);
        if (rc < 0)
            rc = bc__jerr(c, rc, NULL, "the train cannot be completed (error %d)", rc);
    }
    if (rc >= 0)
        memcpy(ret, p.t, sizeof *ret);
    free(p.t);
    return rc < 0 ? rc : 0;
}

int bc_train_file_parse(const char *text, size_t len, const char *name, const char *const *sets,
                        size_t n_sets, bc_train *ret, char *err, size_t errlen)
{
    bc__jctx c;
    json_error_t je;
    bc__jctx_init(&c, name ? name : "<input>", sets, n_sets, err, errlen);
    if ((!text && len > 0) || !ret || (!sets && n_sets > 0))
        return bc__jerr(&c, -EINVAL, NULL, "invalid arguments");
    json_t *doc = json_loadb(text ? text : "", len, JSON_REJECT_DUPLICATES, &je);
    if (!doc)
        return bc__jerr_syntax(&c, &je);
    int rc = build(&c, doc, sets, n_sets, ret);
    json_decref(doc);
    return rc;
}

int bc_train_file_read(const char *path, const char *const *sets, size_t n_sets, bc_train *ret,
                       char *err, size_t errlen)
{
    bc__jctx c;
    bc__jctx_init(&c, path ? path : "<null>", sets, n_sets, err, errlen);
    if (!path || !ret || (!sets && n_sets > 0))
        return bc__jerr(&c, -EINVAL, NULL, "invalid arguments");
    json_t *doc = NULL;
    int rc = bc__jload_file(&c, path, "a readable train file", &doc);
    if (rc < 0)
        return rc;
    rc = build(&c, doc, sets, n_sets, ret);
    json_decref(doc);
    return rc;
}
