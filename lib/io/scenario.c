/* Scenario reader, format "brakecurve-scenario/1" (docs/scenario.md,
 * which is authoritative: every key, default and rule below comes from it;
 * the ranges it leaves open are listed in scenario.h).
 *
 * One pass over the jansson document validates and converts: km/h become m/s
 * here and only here (bc_kmh_to_mps, step keys included), defaults are filled
 * in, and every violated rule is reported by the bc__j* helpers of json_util
 * as "FILE: JSON.PATH: reason". The sections are read in dependency order,
 * not file order: national values (the train needs Q_NVGUIPERM), train, train
 * state, track (needs the train, front_m and Q_NVLOCACC), options. On an error
 * the read ends where it failed, so the path is only popped on success. The
 * scenario is built in a scratch copy: the caller's is untouched on failure.
 * The train section and its step lists are scenario_train.c. */
#include "io/scenario.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include <jansson.h>

#include "io/json_util.h"
#include "io/scenario_internal.h"
#include "physics/units.h"

#define FORMAT_NAME "brakecurve-scenario/1"

int bc__scen_enter(bc__jctx *c, json_t *obj, const char *key, int required, const char *expected,
                   json_t **ret)
{
    int rc = bc__jget_object(c, obj, key, required, expected, ret);
    if (rc == 1)
        bc__jpath_key(c, key);
    return rc;
}

/* --- national values, train state, options (docs/scenario.md 4, 6, 7) ---------- */

static int read_national_values(bc__jctx *c, json_t *o, bc_national_values *nv)
{
    static const char *const keys[] = {"Q_NVSBTSMPERM",  "Q_NVEMRRLS",      "Q_NVGUIPERM",
                                       "Q_NVSBFBPERM",   "Q_NVINHSMICPERM", "V_NVREL",
                                       "M_NVAVADH",      "M_NVEBCL",        "A_NVMAXREDADH1",
                                       "A_NVMAXREDADH2", "A_NVMAXREDADH3",  "Q_NVLOCACC"};
    double kmh = 0;
    char d[80];
    TRY(bc__jcheck_keys(c, o, keys, N(keys), NULL));
    TRY(bc__jget_bool(c, o, "Q_NVSBTSMPERM", 0, &nv->q_nvsbtsmperm));
    TRY(bc__jget_bool(c, o, "Q_NVEMRRLS", 0, &nv->q_nvemrrls));
    TRY(bc__jget_bool(c, o, "Q_NVGUIPERM", 0, &nv->q_nvguiperm));
    TRY(bc__jget_bool(c, o, "Q_NVSBFBPERM", 0, &nv->q_nvsbfbperm));
    TRY(bc__jget_bool(c, o, "Q_NVINHSMICPERM", 0, &nv->q_nvinhsmicperm));
    int rc = bc__jget_number(c, o, "V_NVREL", SPEED, 0, &kmh);
    TRY(rc);
    if (rc == 1)
        nv->v_nvrel_mps = bc_kmh_to_mps(kmh);
    TRY(bc__jget_number(c, o, "M_NVAVADH", RANGE(0, 1), 0, &nv->m_nvavadh));
    TRY(bc__jget_number(c, o, "M_NVEBCL", RANGE_OPEN(0, 100, 1, 1), 0, &nv->m_nvebcl_pct));
    for (int i = 0; i < 3; i++) {
        const char *key = keys[8 + i];
        json_t *v = json_object_get(o, key);
        if (json_is_null(v)) {
            nv->a_nvmaxredadh_mps2[i] = NAN; /* requests DMI information, does not limit */
        } else if (v && !json_is_number(v)) {
            bc__jdescribe(v, d, sizeof d);
            return bc__jerr_at(c, key, -EINVAL, "a number > 0 or null", "got %s", d);
        } else {
            TRY(bc__jget_number(c, o, key, RANGE_OPEN(0, 10, 1, 0), 0, &nv->a_nvmaxredadh_mps2[i]));
        }
    }
    TRY(bc__jget_number(c, o, "Q_NVLOCACC", LOCACC, 0, &nv->q_nvlocacc_m));
    return 0;
}

static int read_train_state(bc__jctx *c, json_t *o, bc_train_state *st)
{
    static const char *const keys[] = {"front_m", "speed_kmh", "a_est_mps2"};
    double kmh = 0;
    TRY(bc__jcheck_keys(c, o, keys, N(keys), NULL));
    TRY(bc__jget_number(c, o, "front_m", LOCATION, 0, &st->front_m));
    TRY(bc__jget_number(c, o, "speed_kmh", SPEED, 0, &kmh));
    st->v_mps = bc_kmh_to_mps(kmh);
    TRY(bc__jget_number(c, o, "a_est_mps2", RANGE(-10, 10), 0, &st->a_mps2));
    return 0;
}

static int read_options(bc__jctx *c, json_t *o, bc_etcs_options *opt)
{
    static const char *const keys[] = {"baseline", "speed_inaccuracy", "position_inaccuracy"};
    static const char *const baselines[] = {"3.3.0", "4.0.0"};
    static const char *const inaccuracies[] = {"subset041", "none"};
    static const char *const pos_keys[] = {"over_m", "under_m"};
    int baseline = 0, inaccuracy = 0;
    json_t *sub;
    TRY(bc__jcheck_keys(c, o, keys, N(keys), NULL));
    TRY(bc__jget_enum(c, o, "baseline", baselines, N(baselines), 1, &baseline));
    opt->baseline = (bc_baseline)baseline;
    TRY(bc__jget_enum(c, o, "speed_inaccuracy", inaccuracies, N(inaccuracies), 0, &inaccuracy));
    opt->speed_inaccuracy = (bc_speed_inaccuracy)inaccuracy;
    size_t mark = c->path_len;
    int rc =
        bc__scen_enter(c, o, "position_inaccuracy", 0, "an object {\"over_m\", \"under_m\"}", &sub);
    TRY(rc);
    if (rc == 1) {
        TRY(bc__jcheck_keys(c, sub, pos_keys, N(pos_keys), NULL));
        TRY(bc__jget_number(c, sub, "over_m", RANGE(0, LOC_MAX_M), 0, &opt->over_m));
        TRY(bc__jget_number(c, sub, "under_m", RANGE(0, LOC_MAX_M), 0, &opt->under_m));
        bc__jpath_pop(c, mark);
    }
    return 0;
}

/* --- track (docs/scenario.md 5) ------------------------------------------------- */

/* A location list (strictly increasing from_m) obj[key] into from[] and
 * value[] (km/h values converted to m/s); *ret_n entries. */
static int read_locations(bc__jctx *c, json_t *obj, const char *key, const char *value_key,
                          const bc__jrange *range, int min, double *from, double *value, int *ret_n)
{
    const char *const keys[] = {"from_m", value_key};
    char expected[96], a[32], b[32];
    json_t *arr;
    snprintf(expected, sizeof expected, "an array of %d to %d entries {\"from_m\", \"%s\"}", min,
             BC_ETCS_MAX_PROFILE, value_key);
    int rc = bc__jget_array(c, obj, key, min > 0, expected, &arr);
    if (rc <= 0)
        return rc;
    size_t n = json_array_size(arr);
    if (n < (size_t)min)
        return bc__jerr_at(c, key, -EINVAL, expected, "an empty array");
    if (n > BC_ETCS_MAX_PROFILE)
        return bc__jerr_at(c, key, -ERANGE, expected, "%zu entries", n);
    size_t mark = bc__jpath_key(c, key);
    for (size_t i = 0; i < n; i++) {
        json_t *e = json_array_get(arr, i);
        size_t m = bc__jpath_index(c, i);
        snprintf(expected, sizeof expected, "an object {\"from_m\", \"%s\"}", value_key);
        TRY(bc__jexpect_object(c, e, expected));
        TRY(bc__jcheck_keys(c, e, keys, N(keys), NULL));
        TRY(bc__jget_number(c, e, "from_m", LOCATION, 1, &from[i]));
        if (i > 0 && !(from[i] > from[i - 1])) {
            bc__jfmt_double(from[i], a, sizeof a);
            bc__jfmt_double(from[i - 1], b, sizeof b);
            return bc__jerr_at(c, "from_m", -EINVAL, "strictly increasing from_m",
                               "not increasing (%s after %s)", a, b);
        }
        TRY(bc__jget_number(c, e, value_key, range, 1, &value[i]));
        bc__jpath_pop(c, m);
    }
    bc__jpath_pop(c, mark);
    *ret_n = (int)n;
    return 1;
}

static int read_profiles(bc__jctx *c, json_t *o, bc_track *tr)
{
    double from[BC_ETCS_MAX_PROFILE], value[BC_ETCS_MAX_PROFILE];
    int n = 0;
    TRY(read_locations(c, o, "gradients", "permille", RANGE(-255, 255), 0, from, value, &n));
    tr->n_gradients = n;
    for (int i = 0; i < n; i++)
        tr->gradients[i] = (bc_gradient_elem){from[i], value[i]};
    TRY(read_locations(c, o, "mrsp", "speed_kmh", SPEED_POSITIVE, 1, from, value, &n));
    tr->n_mrsp = n;
    for (int i = 0; i < n; i++)
        tr->mrsp[i] = (bc_mrsp_elem){from[i], bc_kmh_to_mps(value[i])};
    return 0;
}

/* An "mrsp" target: the MRSP with the train's maximum speed must drop to the
 * target speed at the target location (docs/scenario.md 5). */
static int check_mrsp_drop(bc__jctx *c, const bc_track *tr, double vmax_mps, double kmh)
{
    char a[32], b[32];
    const bc_target *t = &tr->target;
    for (int i = 1; i < tr->n_mrsp; i++) {
        if (tr->mrsp[i].from_m != t->location_m)
            continue;
        double here = fmin(tr->mrsp[i].speed_mps, vmax_mps);
        double before = fmin(tr->mrsp[i - 1].speed_mps, vmax_mps);
        if (here == t->speed_mps && before > here)
            return 0;
        break;
    }
    bc__jfmt_double(kmh, a, sizeof a);
    bc__jfmt_double(t->location_m, b, sizeof b);
    return bc__jerr_at(c, "speed_kmh", -EINVAL,
                       "an entry of track.mrsp from location_m with this speed_kmh, lower than "
                       "the MRSP before it",
                       "the MRSP does not drop to %s km/h at %s m", a, b);
}

#define TARGET_EXPECTED "an object {\"kind\": \"eoa_svl\"|\"loa\"|\"mrsp\", ...}"

static int read_target(bc__jctx *c, json_t *o, const bc_scenario *s, bc_track *tr)
{
    static const char *const all[] = {"kind", "eoa_m", "svl_m", "location_m", "speed_kmh"};
    static const char *const kinds[] = {"eoa_svl", "loa", "mrsp"};
    static const char *const eoa_keys[] = {"kind", "eoa_m", "svl_m"};
    static const char *const loc_keys[] = {"kind", "location_m", "speed_kmh"};
    static const char *const what[] = {"an eoa_svl target", "a loa target", "an mrsp target"};
    bc_target *t = &tr->target;
    int kind = 0;
    double kmh = 0;
    char a[32], b[32];
    TRY(bc__jcheck_keys(c, o, all, N(all), NULL));
    TRY(bc__jget_enum(c, o, "kind", kinds, N(kinds), 1, &kind));
    t->kind = (bc_target_kind)kind;
    const char *at;
    if (t->kind == BC_TARGET_EOA_SVL) {
        TRY(bc__jcheck_keys(c, o, eoa_keys, N(eoa_keys), what[kind]));
        TRY(bc__jget_number(c, o, "eoa_m", LOCATION, 1, &t->eoa_m));
        t->svl_m = t->eoa_m;
        TRY(bc__jget_number(c, o, "svl_m", LOCATION, 0, &t->svl_m));
        if (t->svl_m < t->eoa_m) {
            bc__jfmt_double(t->svl_m, a, sizeof a);
            bc__jfmt_double(t->eoa_m, b, sizeof b);
            return bc__jerr_at(c, "svl_m", -EINVAL, "svl_m >= eoa_m", "%s is less than eoa_m (%s)",
                               a, b);
        }
        t->location_m = t->eoa_m;
        t->speed_mps = 0;
        at = "eoa_m";
    } else {
        TRY(bc__jcheck_keys(c, o, loc_keys, N(loc_keys), what[kind]));
        TRY(bc__jget_number(c, o, "location_m", LOCATION, 1, &t->location_m));
        TRY(bc__jget_number(c, o, "speed_kmh", SPEED_POSITIVE, 1, &kmh));
        t->speed_mps = bc_kmh_to_mps(kmh);
        t->eoa_m = t->svl_m = t->location_m;
        if (t->kind == BC_TARGET_MRSP)
            TRY(check_mrsp_drop(c, tr, s->train.max_speed_mps, kmh));
        at = "location_m";
    }
    if (!(t->location_m > s->state.front_m)) {
        bc__jfmt_double(t->location_m, a, sizeof a);
        bc__jfmt_double(s->state.front_m, b, sizeof b);
        return bc__jerr_at(c, at, -EINVAL, "a target ahead of the train front",
                           "%s is not ahead of train_state.front_m (%s)", a, b);
    }
    return 0;
}

static int read_release_speed(bc__jctx *c, json_t *o, bc_track *tr)
{
    static const char *const all[] = {"kind", "kmh", "t41_s"};
    static const char *const kinds[] = {"fixed", "national", "onboard"};
    static const char *const kind_keys[][2] = {{"kind", "kmh"}, {"kind", NULL}, {"kind", "t41_s"}};
    static const char *const what[] = {"a fixed release speed", "a national release speed",
                                       "an onboard release speed"};
    bc_release_speed *r = &tr->release;
    int kind = 0;
    double kmh = 0;
    TRY(bc__jcheck_keys(c, o, all, N(all), NULL));
    TRY(bc__jget_enum(c, o, "kind", kinds, N(kinds), 1, &kind));
    TRY(bc__jcheck_keys(c, o, kind_keys[kind], kind_keys[kind][1] ? 2 : 1, what[kind]));
    r->kind = (bc_release_kind)(BC_RELEASE_FIXED + kind);
    if (r->kind == BC_RELEASE_FIXED) {
        TRY(bc__jget_number(c, o, "kmh", SPEED_POSITIVE, 1, &kmh));
        r->v_mps = bc_kmh_to_mps(kmh);
    } else if (r->kind == BC_RELEASE_ONBOARD) {
        if (tr->level == 1 && !json_object_get(o, "t41_s"))
            return bc__jerr_at(c, "t41_s", -EINVAL, "a number >= 0 (SUBSET-041 T41)",
                               "missing, but track.level is 1");
        TRY(bc__jget_number(c, o, "t41_s", DURATION, 0, &r->t41_s));
    }
    return 0;
}

static int read_zones(bc__jctx *c, json_t *o, bc_track *tr)
{
    static const char *const keys[] = {"from_m", "to_m"};
    static const char *const expected = "an array of 0 to 64 zones {\"from_m\", \"to_m\"}";
    json_t *arr;
    char a[32], b[32];
    int rc = bc__jget_array(c, o, "reduced_adhesion", 0, expected, &arr);
    if (rc <= 0)
        return rc;
    size_t n = json_array_size(arr);
    if (n > BC_ETCS_MAX_PROFILE)
        return bc__jerr_at(c, "reduced_adhesion", -ERANGE, expected, "%zu zones", n);
    size_t mark = bc__jpath_key(c, "reduced_adhesion");
    for (size_t i = 0; i < n; i++) {
        json_t *e = json_array_get(arr, i);
        bc_zone *z = &tr->reduced_adhesion[i];
        size_t m = bc__jpath_index(c, i);
        TRY(bc__jexpect_object(c, e, "an object {\"from_m\", \"to_m\"}"));
        TRY(bc__jcheck_keys(c, e, keys, N(keys), NULL));
        TRY(bc__jget_number(c, e, "from_m", LOCATION, 1, &z->from_m));
        TRY(bc__jget_number(c, e, "to_m", LOCATION, 1, &z->to_m));
        if (z->to_m < z->from_m) {
            bc__jfmt_double(z->to_m, a, sizeof a);
            bc__jfmt_double(z->from_m, b, sizeof b);
            return bc__jerr_at(c, "to_m", -EINVAL, "to_m >= from_m", "%s is less than from_m (%s)",
                               a, b);
        }
        bc__jpath_pop(c, m);
    }
    bc__jpath_pop(c, mark);
    tr->n_reduced_adhesion = (int)n;
    return 0;
}

static int read_track(bc__jctx *c, json_t *o, const bc_scenario *s, bc_track *tr)
{
    static const char *const keys[] = {
        "gradients", "mrsp", "target",           "release_speed",
        "level",     "lrbg", "reduced_adhesion", "special_brake_inhibition"};
    static const char *const lrbg_keys[] = {"location_m", "q_locacc_m"};
    json_t *sub;
    size_t mark = c->path_len;
    TRY(bc__jcheck_keys(c, o, keys, N(keys), NULL));
    tr->level = 2;
    TRY(bc__jget_int(c, o, "level", 1, 2, 0, &tr->level));
    TRY(read_profiles(c, o, tr));
    TRY(bc__scen_enter(c, o, "target", 1, TARGET_EXPECTED, &sub));
    TRY(read_target(c, sub, s, tr));
    bc__jpath_pop(c, mark);

    tr->release = (bc_release_speed){BC_RELEASE_NONE, 0, NAN};
    int rc = bc__scen_enter(c, o, "release_speed", 0, "an object {\"kind\": ...}", &sub);
    TRY(rc);
    if (rc == 1) {
        if (tr->target.kind != BC_TARGET_EOA_SVL)
            return bc__jerr(c, -EINVAL, "a release speed only with an eoa_svl target",
                            "not allowed with a %s target",
                            tr->target.kind == BC_TARGET_LOA ? "loa" : "mrsp");
        TRY(read_release_speed(c, sub, tr));
        bc__jpath_pop(c, mark);
    }

    tr->lrbg_location_m = s->state.front_m;
    tr->lrbg_q_locacc_m = s->nv.q_nvlocacc_m;
    rc = bc__scen_enter(c, o, "lrbg", 0, "an object {\"location_m\", \"q_locacc_m\"}", &sub);
    TRY(rc);
    if (rc == 1) {
        TRY(bc__jcheck_keys(c, sub, lrbg_keys, N(lrbg_keys), NULL));
        TRY(bc__jget_number(c, sub, "location_m", LOCATION, 0, &tr->lrbg_location_m));
        TRY(bc__jget_number(c, sub, "q_locacc_m", LOCACC, 0, &tr->lrbg_q_locacc_m));
        bc__jpath_pop(c, mark);
    }

    TRY(read_zones(c, o, tr));

    rc = bc__scen_enter(c, o, "special_brake_inhibition", 0, "an object {\"from_m\"}", &sub);
    TRY(rc);
    if (rc == 1) {
        static const char *const inh_keys[] = {"from_m"};
        if (s->train.kind != BC_TRAIN_GAMMA || !s->train.gamma.has_inhibited)
            return bc__jerr(c, -EINVAL, "special_brake_inhibition only with train.gamma.inhibited",
                            "the train has no train.gamma.inhibited models");
        TRY(bc__jcheck_keys(c, sub, inh_keys, N(inh_keys), NULL));
        TRY(bc__jget_number(c, sub, "from_m", LOCATION, 1, &tr->inhibition_from_m));
        tr->has_inhibition = true;
        bc__jpath_pop(c, mark);
    }
    return 0;
}

/* --- document -------------------------------------------------------------- */

/* Informative text: cut to fit (on a UTF-8 boundary), never an error. */
static void copy_text(char *dst, size_t size, const char *src)
{
    size_t len = strlen(src);
    if (len >= size) {
        len = size - 1;
        while (len > 0 && ((unsigned char)src[len] & 0xc0) == 0x80)
            len--;
    }
    memcpy(dst, src, len);
    dst[len] = '\0';
}

static int read_scenario(bc__jctx *c, json_t *doc, bc_scenario *s)
{
    static const char *const keys[] = {"format",          "name",  "source",      "train",
                                       "national_values", "track", "train_state", "options"};
    const char *text = NULL;
    json_t *o;
    char d[80];
    if (!json_is_object(doc)) {
        bc__jdescribe(doc, d, sizeof d);
        return bc__jerr(c, -EINVAL, "a JSON object", "top level: got %s", d);
    }
    TRY(bc__jcheck_keys(c, doc, keys, N(keys), NULL));
    TRY(bc__jget_string(c, doc, "format", 0, 0, 1, &text));
    if (strcmp(text, FORMAT_NAME) != 0)
        return bc__jerr_at(c, "format", -EINVAL, "\"" FORMAT_NAME "\"", "unknown format \"%.40s\"",
                           text);
    int rc = bc__jget_string(c, doc, "name", 0, 0, 0, &text);
    TRY(rc);
    if (rc == 1)
        copy_text(s->name, sizeof s->name, text);
    rc = bc__jget_string(c, doc, "source", 0, 0, 0, &text);
    TRY(rc);
    if (rc == 1)
        copy_text(s->source, sizeof s->source, text);

    bc_national_values_default(&s->nv);
    rc = bc__scen_enter(c, doc, "national_values", 0, "an object {\"Q_NVSBTSMPERM\", ...}", &o);
    TRY(rc);
    if (rc == 1) {
        TRY(read_national_values(c, o, &s->nv));
        bc__jpath_pop(c, 0);
    }
    TRY(bc__scen_enter(c, doc, "train", 1, "an object {\"lambda\"|\"gamma\", \"length_m\", ...}",
                       &o));
    TRY(bc__scen_read_train(c, o, &s->nv, &s->train));
    bc__jpath_pop(c, 0);
    rc = bc__scen_enter(c, doc, "train_state", 0,
                        "an object {\"front_m\", \"speed_kmh\", \"a_est_mps2\"}", &o);
    TRY(rc);
    if (rc == 1) {
        TRY(read_train_state(c, o, &s->state));
        bc__jpath_pop(c, 0);
    }
    TRY(bc__scen_enter(c, doc, "track", 1, "an object {\"mrsp\", \"target\", ...}", &o));
    TRY(read_track(c, o, s, &s->track));
    bc__jpath_pop(c, 0);
    TRY(bc__scen_enter(c, doc, "options", 1, "an object {\"baseline\", ...}", &o));
    TRY(read_options(c, o, &s->options));
    bc__jpath_pop(c, 0);
    return 0;
}

static int build(bc__jctx *c, json_t *doc, bc_scenario *ret)
{
    bc_scenario s;
    memset(&s, 0, sizeof s);
    int rc = read_scenario(c, doc, &s);
    if (rc == 0)
        memcpy(ret, &s, sizeof s);
    return rc;
}

int bc_scenario_parse(const char *text, size_t len, const char *name, bc_scenario *ret, char *err,
                      size_t errlen)
{
    bc__jctx c;
    json_error_t je;
    bc__jctx_init(&c, name ? name : "<input>", NULL, 0, err, errlen);
    if ((!text && len > 0) || !ret)
        return bc__jerr(&c, -EINVAL, NULL, "invalid arguments");
    json_t *doc = json_loadb(text ? text : "", len, JSON_REJECT_DUPLICATES, &je);
    if (!doc)
        return bc__jerr_syntax(&c, &je);
    int rc = build(&c, doc, ret);
    json_decref(doc);
    return rc;
}

int bc_scenario_read(const char *path, bc_scenario *ret, char *err, size_t errlen)
{
    bc__jctx c;
    bc__jctx_init(&c, path ? path : "<null>", NULL, 0, err, errlen);
    if (!path || !ret)
        return bc__jerr(&c, -EINVAL, NULL, "invalid arguments");
    json_t *doc = NULL;
    int rc = bc__jload_file(&c, path, "a readable scenario file", &doc);
    if (rc < 0)
        return rc;
    rc = build(&c, doc, ret);
    json_decref(doc);
    return rc;
}
