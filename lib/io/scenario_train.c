/* Scenario reader, the train (docs/scenario.md 3, docs/scenario.md): lambda or
 * gamma braking description, its step lists, the conversion model's limits,
 * the normal service model (scenario_internal.h). */
#include "io/scenario_internal.h"

#include <errno.h>
#include <stdio.h>
#include <string.h>

#include "physics/units.h"

/* Conversion model limits (SUBSET-026 3.13.3, docs/etcs.md 2.1). */
#define LAMBDA_MIN_PCT 30.0
#define LAMBDA_MAX_PCT 250.0
#define LAMBDA_VMAX_KMH 200.0
#define LAMBDA_LMAX_PASSENGER_M 900.0
#define LAMBDA_LMAX_FREIGHT_M 1500.0

/* A.3.2 national defaults of the integrated correction factors. */
#define KV_INT_DEFAULT 0.7
#define KR_INT_DEFAULT 0.9
#define KT_INT_DEFAULT 1.1

static const char *const position_names[] = {"passenger_P", "freight_P", "freight_G"};

/* --- step lists (docs/scenario.md 1) -------------------------------------------- */

typedef struct step_kind {
    const char *key;      /* "v_from_kmh" (km/h, stored in m/s) or "l_from_m" */
    const char *value;    /* "a_mps2" or "k" */
    bc__jrange range;     /* of the value */
    int max;              /* entries */
    const char *expected; /* the list, for messages */
} step_kind;

#define STEPS_OF(n, k, v) "an array of 1 to " #n " steps {\"" k "\", \"" v "\"}"

static const step_kind DECEL_STEPS = {
    "v_from_kmh", "a_mps2", {0, 10, 1, 0}, BC_ETCS_MAX_STEPS, STEPS_OF(7, "v_from_kmh", "a_mps2")};
static const step_kind KDRY_STEPS = {
    "v_from_kmh", "k", {0, INFINITY, 1, 0}, BC_ETCS_MAX_STEPS, STEPS_OF(7, "v_from_kmh", "k")};
static const step_kind KWET_STEPS = {
    "v_from_kmh", "k", {0, 1, 1, 0}, BC_ETCS_MAX_STEPS, STEPS_OF(7, "v_from_kmh", "k")};
static const step_kind KV_STEPS = {
    "v_from_kmh", "k", {0, INFINITY, 1, 0}, BC_ETCS_MAX_K_STEPS, STEPS_OF(5, "v_from_kmh", "k")};
static const step_kind KR_STEPS = {
    "l_from_m", "k", {0, INFINITY, 1, 0}, BC_ETCS_MAX_K_STEPS, STEPS_OF(5, "l_from_m", "k")};
static const step_kind KN_STEPS = {
    "v_from_kmh", "k", {0, 10, 0, 0}, BC_ETCS_MAX_K_STEPS, STEPS_OF(5, "v_from_kmh", "k")};

static void step_fn_constant(bc_step_fn *f, double value)
{
    memset(f, 0, sizeof *f);
    f->n = 1;
    f->value[0] = value;
}

/* Entry i (current path at it) into f; *key_in_file is its key as written,
 * prev_in_file the previous entry's. */
static int read_step(bc__jctx *c, json_t *e, const step_kind *k, size_t i, double prev_in_file,
                     bc_step_fn *f, double *key_in_file)
{
    const char *const keys[] = {k->key, k->value};
    int speed = k->key[0] == 'v';
    char a[32], b[32], entry[64];
    double x = 0;
    snprintf(entry, sizeof entry, "an object {\"%s\", \"%s\"}", k->key, k->value);
    TRY(bc__jexpect_object(c, e, entry));
    TRY(bc__jcheck_keys(c, e, keys, N(keys), NULL));
    TRY(bc__jget_number(c, e, k->key, speed ? SPEED : RANGE(0, LENGTH_MAX_M), 1, &x));
    bc__jfmt_double(x, a, sizeof a);
    if (i == 0 && x != 0)
        return bc__jerr_at(c, k->key, -EINVAL, "the first step at exactly 0", "%s is not 0", a);
    /* the key as the model compares it, converted once (0 stays +0) */
    double from = x == 0 ? 0.0 : speed ? bc_kmh_to_mps(x) : x;
    if (i > 0 && !(from > f->from[i - 1])) {
        bc__jfmt_double(prev_in_file, b, sizeof b);
        snprintf(entry, sizeof entry, "strictly increasing %s", k->key);
        return bc__jerr_at(c, k->key, -EINVAL, entry, "not increasing (%s after %s)", a, b);
    }
    TRY(bc__jget_number(c, e, k->value, &k->range, 1, &f->value[i]));
    f->from[i] = from;
    *key_in_file = x;
    return 0;
}

/* The step list v at the current path. */
static int read_steps(bc__jctx *c, json_t *v, const step_kind *k, bc_step_fn *ret)
{
    char d[80];
    bc_step_fn f;
    double prev = 0;
    memset(&f, 0, sizeof f);
    if (!json_is_array(v)) {
        bc__jdescribe(v, d, sizeof d);
        return bc__jerr(c, -EINVAL, k->expected, "got %s", d);
    }
    size_t n = json_array_size(v);
    if (n == 0)
        return bc__jerr(c, -EINVAL, k->expected, "an empty array");
    if (n > (size_t)k->max)
        return bc__jerr(c, -ERANGE, k->expected, "%zu steps", n);
    for (size_t i = 0; i < n; i++) {
        size_t mark = bc__jpath_index(c, i);
        TRY(read_step(c, json_array_get(v, i), k, i, prev, &f, &prev));
        bc__jpath_pop(c, mark);
    }
    f.n = (int)n;
    *ret = f;
    return 0;
}

/* The step list obj[key]: 1 if read, 0 if absent and optional. */
static int read_steps_at(bc__jctx *c, json_t *obj, const char *key, const step_kind *k,
                         int required, bc_step_fn *ret)
{
    json_t *v = json_object_get(obj, key);
    if (!v)
        return required ? bc__jerr_at(c, key, -EINVAL, k->expected, "missing") : 0;
    size_t mark = bc__jpath_key(c, key);
    TRY(read_steps(c, v, k, ret));
    bc__jpath_pop(c, mark);
    return 1;
}

/* --- train (docs/scenario.md 3) -------------------------------------------------- */

#define MODEL_EXPECTED "an object {\"steps\", \"t_build_up_s\", \"t_react_s\"?}"

/* A deceleration model with its build-up: obj[key], required. */
static int read_brake_model(bc__jctx *c, json_t *obj, const char *key, bc_brake_model *m)
{
    static const char *const keys[] = {"steps", "t_build_up_s", "t_react_s"};
    json_t *o;
    char a[32], b[32];
    size_t mark = c->path_len;
    TRY(bc__scen_enter(c, obj, key, 1, MODEL_EXPECTED, &o));
    TRY(bc__jcheck_keys(c, o, keys, N(keys), NULL));
    TRY(read_steps_at(c, o, "steps", &DECEL_STEPS, 1, &m->a_mps2));
    TRY(bc__jget_number(c, o, "t_build_up_s", DURATION, 1, &m->t_build_up_s));
    m->t_react_s = m->t_build_up_s; /* no 4.0.0 reduction */
    TRY(bc__jget_number(c, o, "t_react_s", DURATION, 0, &m->t_react_s));
    if (m->t_react_s > m->t_build_up_s) {
        /* T_brake_build_up = T_brake_react + 0.5 T_brake_increase (docs/etcs.md 1.2) */
        bc__jfmt_double(m->t_react_s, a, sizeof a);
        bc__jfmt_double(m->t_build_up_s, b, sizeof b);
        return bc__jerr_at(c, "t_react_s", -EINVAL, "t_react_s <= t_build_up_s",
                           "%s is greater than t_build_up_s (%s)", a, b);
    }
    bc__jpath_pop(c, mark);
    return 0;
}

/* emergency, service, kdry_rst, kwet_rst of one special-brake combination. */
static int read_gamma_set(bc__jctx *c, json_t *o, bc_gamma_set *set)
{
    TRY(read_brake_model(c, o, "emergency", &set->emergency));
    TRY(read_brake_model(c, o, "service", &set->service));
    TRY(read_steps_at(c, o, "kdry_rst", &KDRY_STEPS, 1, &set->kdry_rst));
    TRY(read_steps_at(c, o, "kwet_rst", &KWET_STEPS, 1, &set->kwet_rst));
    return 0;
}

static int read_gamma(bc__jctx *c, json_t *o, bc_gamma_train *g)
{
    static const char *const keys[] = {"brake_position", "emergency", "service",
                                       "kdry_rst",       "kwet_rst",  "inhibited"};
    static const char *const set_keys[] = {"emergency", "service", "kdry_rst", "kwet_rst"};
    int pos = 0;
    json_t *inh;
    TRY(bc__jcheck_keys(c, o, keys, N(keys), NULL));
    TRY(bc__jget_enum(c, o, "brake_position", position_names, N(position_names), 1, &pos));
    g->position = (bc_brake_position)pos;
    TRY(read_gamma_set(c, o, &g->normal));
    size_t mark = c->path_len;
    int rc =
        bc__scen_enter(c, o, "inhibited", 0, "an object {\"emergency\", \"service\", ...}", &inh);
    TRY(rc);
    g->has_inhibited = rc == 1;
    if (g->has_inhibited) {
        TRY(bc__jcheck_keys(c, inh, set_keys, N(set_keys), NULL));
        TRY(read_gamma_set(c, inh, &g->inhibited));
        bc__jpath_pop(c, mark);
    }
    return 0;
}

/* The conversion model must apply (docs/etcs.md 2.1); obj is train.lambda. */
static int read_lambda(bc__jctx *c, json_t *o, bc_lambda_train *l)
{
    static const char *const keys[] = {"brake_percentage", "brake_position"};
    int pos = 0;
    char a[32];
    TRY(bc__jcheck_keys(c, o, keys, N(keys), NULL));
    TRY(bc__jget_number(c, o, "brake_percentage", RANGE_OPEN(0, INFINITY, 1, 0), 1,
                        &l->lambda_pct));
    if (l->lambda_pct < LAMBDA_MIN_PCT || l->lambda_pct > LAMBDA_MAX_PCT) {
        bc__jfmt_double(l->lambda_pct, a, sizeof a);
        return bc__jerr_at(c, "brake_percentage", -ERANGE,
                           "30 to 250 % for the conversion model of a lambda train",
                           "%s %% is outside the conversion model", a);
    }
    TRY(bc__jget_enum(c, o, "brake_position", position_names, N(position_names), 1, &pos));
    l->position = (bc_brake_position)pos;
    return 0;
}

#define KV_EXPECTED                                                                                \
    "a number, " STEPS_OF(5, "v_from_kmh", "k") " or {\"a\", \"b\", \"a_nvp12_mps2\", "            \
                                                "\"a_nvp23_mps2\"}"

/* The a/b form of Kv_int (docs/etcs.md 4.2), current path train.kv_int. */
static int read_kv_ab(bc__jctx *c, json_t *o, bc_kv_int *kv)
{
    static const char *const keys[] = {"a", "b", "a_nvp12_mps2", "a_nvp23_mps2"};
    char x[32], y[32];
    TRY(bc__jcheck_keys(c, o, keys, N(keys), NULL));
    TRY(read_steps_at(c, o, "a", &KV_STEPS, 1, &kv->a));
    TRY(read_steps_at(c, o, "b", &KV_STEPS, 1, &kv->b));
    if (kv->b.n != kv->a.n)
        return bc__jerr_at(c, "b", -EINVAL, "the same speed steps as a", "%d steps, a has %d",
                           kv->b.n, kv->a.n);
    for (int k = 0; k < kv->a.n; k++) {
        if (kv->b.from[k] == kv->a.from[k])
            continue;
        json_t *ea = json_array_get(json_object_get(o, "a"), (size_t)k);
        bc__jfmt_double(json_number_value(json_object_get(ea, "v_from_kmh")), x, sizeof x);
        bc__jpath_key(c, "b");
        bc__jpath_index(c, (size_t)k);
        return bc__jerr_at(c, "v_from_kmh", -EINVAL, "the same speed steps as a",
                           "differs from a[%d].v_from_kmh (%s)", k, x);
    }
    TRY(bc__jget_number(c, o, "a_nvp12_mps2", RANGE(0, 10), 1, &kv->a_nvp12_mps2));
    TRY(bc__jget_number(c, o, "a_nvp23_mps2", RANGE(0, 10), 1, &kv->a_nvp23_mps2));
    if (!(kv->a_nvp23_mps2 > kv->a_nvp12_mps2)) {
        bc__jfmt_double(kv->a_nvp23_mps2, x, sizeof x);
        bc__jfmt_double(kv->a_nvp12_mps2, y, sizeof y);
        return bc__jerr_at(c, "a_nvp23_mps2", -EINVAL, "A_NVP12 < A_NVP23",
                           "%s is not greater than a_nvp12_mps2 (%s)", x, y);
    }
    kv->is_ab = true;
    return 0;
}

/* A factor given as a number or a step list (kv_int also as a/b), or its
 * default; obj is the train. */
static int read_factor(bc__jctx *c, json_t *obj, const char *key, const step_kind *k, bc_step_fn *f,
                       bc_kv_int *kv, bc_brake_position pos)
{
    char d[80];
    double x = 0;
    json_t *v = json_object_get(obj, key);
    if (!v)
        return 0;
    if (json_is_number(v)) {
        TRY(bc__jget_number(c, obj, key, &k->range, 1, &x));
        step_fn_constant(f, x);
        return 0;
    }
    size_t mark = bc__jpath_key(c, key);
    if (json_is_array(v)) {
        TRY(read_steps(c, v, k, f));
    } else if (kv && json_is_object(v)) {
        if (pos != BC_BRAKE_POSITION_PASSENGER_P)
            return bc__jerr(c, -EINVAL, "a number or a step list for a freight position",
                            "the a/b form is the conventional-passenger set, the train is %s",
                            position_names[pos]);
        TRY(read_kv_ab(c, v, kv));
    } else {
        bc__jdescribe(v, d, sizeof d);
        return bc__jerr(c, -EINVAL, kv ? KV_EXPECTED : "a number or " STEPS_OF(5, "l_from_m", "k"),
                        "got %s", d);
    }
    bc__jpath_pop(c, mark);
    return 0;
}

static int read_lambda_factors(bc__jctx *c, json_t *o, bc_lambda_train *l)
{
    step_fn_constant(&l->kv_int.k, KV_INT_DEFAULT);
    step_fn_constant(&l->kr_int, KR_INT_DEFAULT);
    l->kt_int = KT_INT_DEFAULT;
    TRY(read_factor(c, o, "kv_int", &KV_STEPS, &l->kv_int.k, &l->kv_int, l->position));
    TRY(read_factor(c, o, "kr_int", &KR_STEPS, &l->kr_int, NULL, l->position));
    TRY(bc__jget_number(c, o, "kt_int", &KV_STEPS.range, 0, &l->kt_int));
    return 0;
}

/* Speed and length limits of the conversion model (docs/etcs.md 2.1), at train. */
static int check_conversion_limits(bc__jctx *c, const bc_lambda_train *l, double length_m,
                                   double vmax_kmh)
{
    char a[32];
    if (vmax_kmh > LAMBDA_VMAX_KMH) {
        bc__jfmt_double(vmax_kmh, a, sizeof a);
        return bc__jerr_at(c, "max_speed_kmh", -ERANGE,
                           "at most 200 km/h for the conversion model of a lambda train",
                           "%s km/h is outside the conversion model", a);
    }
    int passenger = l->position == BC_BRAKE_POSITION_PASSENGER_P;
    if (length_m > (passenger ? LAMBDA_LMAX_PASSENGER_M : LAMBDA_LMAX_FREIGHT_M)) {
        bc__jfmt_double(length_m, a, sizeof a);
        return bc__jerr_at(c, "length_m", -ERANGE,
                           passenger ? "at most 900 m for the conversion model in passenger_P"
                                     : "at most 1500 m for the conversion model in freight_P/G",
                           "%s m is outside the conversion model", a);
    }
    return 0;
}

static int read_normal_service(bc__jctx *c, json_t *o, bc_normal_service *ns)
{
    static const char *const keys[] = {"steps", "kn_plus", "kn_minus"};
    TRY(bc__jcheck_keys(c, o, keys, N(keys), NULL));
    TRY(read_steps_at(c, o, "steps", &DECEL_STEPS, 1, &ns->a_mps2));
    step_fn_constant(&ns->kn_plus, 0);
    step_fn_constant(&ns->kn_minus, 0);
    TRY(read_steps_at(c, o, "kn_plus", &KN_STEPS, 0, &ns->kn_plus));
    TRY(read_steps_at(c, o, "kn_minus", &KN_STEPS, 0, &ns->kn_minus));
    ns->present = true;
    return 0;
}

#define LAMBDA_EXPECTED "an object {\"brake_percentage\", \"brake_position\"}"
#define GAMMA_EXPECTED "an object {\"brake_position\", \"emergency\", \"service\", ...}"
#define NS_EXPECTED "an object {\"steps\", \"kn_plus\"?, \"kn_minus\"?}"

int bc__scen_read_train(bc__jctx *c, json_t *o, const bc_national_values *nv, bc_etcs_train *t)
{
    static const char *const keys[] = {"lambda",
                                       "gamma",
                                       "length_m",
                                       "max_speed_kmh",
                                       "rotating_mass_nominal_pct",
                                       "traction_cut_off_s",
                                       "sb_command",
                                       "sb_feedback",
                                       "tco_interface",
                                       "special_brake_adhesion_independent",
                                       "kv_int",
                                       "kr_int",
                                       "kt_int",
                                       "normal_service",
                                       "antenna_offset_m"};
    static const char *const lambda_only[] = {"kv_int", "kr_int", "kt_int"};
    json_t *sub;
    double vmax_kmh = 0;
    char a[32], b[32];
    TRY(bc__jcheck_keys(c, o, keys, N(keys), NULL));
    int has_lambda = json_object_get(o, "lambda") != NULL;
    int has_gamma = json_object_get(o, "gamma") != NULL;
    if (has_lambda == has_gamma)
        return bc__jerr(c, -EINVAL, "exactly one of lambda or gamma", "has %s",
                        has_lambda ? "both lambda and gamma" : "neither lambda nor gamma");
    size_t mark = c->path_len;
    if (has_lambda) {
        t->kind = BC_TRAIN_LAMBDA;
        TRY(bc__scen_enter(c, o, "lambda", 1, LAMBDA_EXPECTED, &sub));
        TRY(read_lambda(c, sub, &t->lambda));
        bc__jpath_pop(c, mark);
        TRY(read_lambda_factors(c, o, &t->lambda));
    } else {
        t->kind = BC_TRAIN_GAMMA;
        for (size_t i = 0; i < N(lambda_only); i++)
            if (json_object_get(o, lambda_only[i]))
                return bc__jerr_at(c, lambda_only[i], -EINVAL,
                                   "kv_int, kr_int and kt_int only with train.lambda",
                                   "not allowed for a gamma train");
        TRY(bc__scen_enter(c, o, "gamma", 1, GAMMA_EXPECTED, &sub));
        TRY(read_gamma(c, sub, &t->gamma));
        bc__jpath_pop(c, mark);
    }
    TRY(bc__jget_number(c, o, "length_m", RANGE_OPEN(0, LENGTH_MAX_M, 1, 0), 1, &t->length_m));
    TRY(bc__jget_number(c, o, "max_speed_kmh", SPEED_POSITIVE, 1, &vmax_kmh));
    t->max_speed_mps = bc_kmh_to_mps(vmax_kmh);
    if (has_lambda)
        TRY(check_conversion_limits(c, &t->lambda, t->length_m, vmax_kmh));
    t->rotating_mass_nominal_pct = NAN; /* unknown: 15 % uphill, 2 % downhill */
    TRY(bc__jget_number(c, o, "rotating_mass_nominal_pct", RANGE(0, 100), 0,
                        &t->rotating_mass_nominal_pct));
    TRY(bc__jget_number(c, o, "traction_cut_off_s", DURATION, 0, &t->traction_cut_off_s));
    TRY(bc__jget_bool(c, o, "sb_command", 0, &t->sb_command));
    TRY(bc__jget_bool(c, o, "sb_feedback", 0, &t->sb_feedback));
    TRY(bc__jget_bool(c, o, "tco_interface", 0, &t->tco_interface));
    TRY(bc__jget_bool(c, o, "special_brake_adhesion_independent", 0,
                      &t->special_brake_adhesion_independent));
    int rc = bc__scen_enter(c, o, "normal_service", 0, NS_EXPECTED, &sub);
    TRY(rc);
    if (rc == 1) {
        TRY(read_normal_service(c, sub, &t->normal_service));
        bc__jpath_pop(c, mark);
    } else if (nv->q_nvguiperm) {
        return bc__jerr_at(c, "normal_service", -EINVAL, NS_EXPECTED,
                           "missing, but national_values.Q_NVGUIPERM is true");
    }
    TRY(bc__jget_number(c, o, "antenna_offset_m", RANGE(0, LENGTH_MAX_M), 0, &t->antenna_offset_m));
    if (t->antenna_offset_m > t->length_m) {
        bc__jfmt_double(t->antenna_offset_m, a, sizeof a);
        bc__jfmt_double(t->length_m, b, sizeof b);
        return bc__jerr_at(c, "antenna_offset_m", -EINVAL, "an antenna on the train",
                           "%s is greater than length_m (%s)", a, b);
    }
    return 0;
}
