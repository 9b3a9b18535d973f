/* Reader of brakecurve-daemon/1 configuration files (docs/daemon.md). */
#include "io/daemon_config.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "io/json_util.h"

static const char *const top_keys[] = {"format", "train_id", "cycle_ms", "scenario", "train",
                                       "inputs", "dds",      "realtime", "restart"};
static const char *const train_keys[] = {"file", "confidence_level_pct"};
static const char *const input_keys[] = {"max_age_ms",
                                         "max_clock_diff_ms",
                                         "sequence_window",
                                         "dds_sequence_window",
                                         "resync_frames",
                                         "odometry",
                                         "can",
                                         "dds"};
static const char *const odometry_keys[] = {"tolerance_m", "max_accel_mps2"};
static const char *const can_keys[] = {"port", "interface", "log", "dbc"};
static const char *const dds_keys[] = {"enabled", "domain", "security"};
/* dds.security: a bundle folder and/or the six documents, then the plugins */
static const char *const sec_keys[] = {
    "identity_ca", "identity_certificate", "private_key", "permissions_ca",
    "governance",  "permissions",          "dir",         "plugin_dir"};
/* the documents' names in a bundle folder (scripts/make-test-pki) */
static const char *const sec_files[] = {"identity_ca.pem",    "cert.pem",       "key.pem",
                                        "permissions_ca.pem", "governance.p7s", "permissions.p7s"};
static const char *const rt_keys[] = {"mlock", "priority"};
static const char *const restart_keys[] = {"state_file", "standstill_required"};
static const char *const port_names[] = {"none", "socketcan", "candump"};

#define N(a) (sizeof(a) / sizeof((a)[0]))

/* dir + "/" + rel unless rel is absolute; error if it does not fit. */
static int resolve(bc__jctx *c, const char *dir, const char *rel, char *out, size_t n)
{
    int w = (rel[0] == '/' || dir[0] == '\0') ? snprintf(out, n, "%s", rel)
                                              : snprintf(out, n, "%s/%s", dir, rel);
    if (w < 0 || (size_t)w >= n)
        return bc__jerr(c, -ERANGE, "a shorter path", "path too long");
    return 0;
}

static int get_path(bc__jctx *c, const json_t *obj, const char *key, const char *dir, int required,
                    char *out, size_t n)
{
    const char *s = NULL;
    int rc = bc__jget_string(c, obj, key, 1, 0, required, &s);
    if (rc <= 0)
        return rc;
    size_t mark = bc__jpath_key(c, key);
    rc = resolve(c, dir, s, out, n);
    bc__jpath_pop(c, mark);
    return rc < 0 ? rc : 1;
}

static int read_can(bc__jctx *c, json_t *can, const char *dir, bc_daemon_config *d)
{
    int rc = bc__jcheck_keys(c, can, can_keys, N(can_keys), NULL);
    int port = BC_CAN_NONE;
    const char *ifname = NULL;
    if (rc == 0)
        rc = bc__jget_enum(c, can, "port", port_names, N(port_names), 1, &port);
    if (rc >= 0)
        rc = bc__jget_string(c, can, "interface", 1, sizeof d->can_interface - 1, 0, &ifname);
    if (rc < 0)
        return rc;
    d->can_port = (bc_can_port_kind)port;
    if (ifname)
        snprintf(d->can_interface, sizeof d->can_interface, "%s", ifname);
    rc = get_path(c, can, "log", dir, port == BC_CAN_CANDUMP, d->can_log_path,
                  sizeof d->can_log_path);
    if (rc >= 0)
        rc = get_path(c, can, "dbc", dir, port != BC_CAN_NONE, d->dbc_path, sizeof d->dbc_path);
    return rc < 0 ? rc : 0;
}

/* inputs.odometry: the latch's plausibility thresholds (docs/daemon.md). */
static int read_odometry(bc__jctx *c, json_t *in, bc_daemon_config *d)
{
    json_t *o = NULL;
    int rc = bc__jget_object(c, in, "odometry", 0,
                             "an object {\"tolerance_m\", \"max_accel_mps2\"}", &o);
    if (rc <= 0)
        return rc;
    size_t mark = bc__jpath_key(c, "odometry");
    const bc__jrange tol_r = {0.0, 100.0, 0, 0};
    const bc__jrange acc_r = {0.5, 20.0, 0, 0};
    rc = bc__jcheck_keys(c, o, odometry_keys, N(odometry_keys), NULL);
    if (rc == 0)
        rc = bc__jget_number(c, o, "tolerance_m", &tol_r, 0, &d->odometry_tolerance_m);
    if (rc >= 0)
        rc = bc__jget_number(c, o, "max_accel_mps2", &acc_r, 0, &d->odometry_max_accel_mps2);
    bc__jpath_pop(c, mark);
    return rc;
}

static int read_inputs(bc__jctx *c, json_t *in, const char *dir, bc_daemon_config *d)
{
    int rc = bc__jcheck_keys(c, in, input_keys, N(input_keys), NULL);
    double age_ms = d->max_input_age_s * 1000.0;
    double diff_ms = d->max_clock_diff_s * 1000.0;
    int window = (int)d->sequence_window, resync = (int)d->resync_frames;
    int dds_window = (int)d->dds_sequence_window;
    /* older than a second is no current odometry: the safe reaction would
     * come later than the cycle can bound it */
    const bc__jrange age_r = {20.0, 1000.0, 0, 0};
    const bc__jrange diff_r = {0.0, 1000.0, 0, 0};
    json_t *can = NULL;
    if (rc == 0)
        rc = bc__jget_number(c, in, "max_age_ms", &age_r, 0, &age_ms);
    if (rc >= 0)
        rc = bc__jget_number(c, in, "max_clock_diff_ms", &diff_r, 0, &diff_ms);
    /* the 4-bit CAN counter: a step back must stay distinguishable (k < 8) */
    if (rc >= 0)
        rc = bc__jget_int(c, in, "sequence_window", 1, 7, 0, &window);
    if (rc >= 0)
        rc = bc__jget_int(c, in, "dds_sequence_window", 1, 1000, 0, &dds_window);
    if (rc >= 0)
        rc = bc__jget_int(c, in, "resync_frames", 2, 15, 0, &resync);
    if (rc >= 0)
        rc = read_odometry(c, in, d);
    if (rc >= 0)
        rc = bc__jget_bool(c, in, "dds", 0, &d->dds_inputs);
    if (rc >= 0)
        rc = bc__jget_object(c, in, "can", 0, "an object {\"port\", \"dbc\", ...}", &can);
    if (rc < 0)
        return rc;
    d->max_input_age_s = age_ms / 1000.0;
    d->max_clock_diff_s = diff_ms / 1000.0;
    d->sequence_window = (unsigned)window;
    d->resync_frames = (unsigned)resync;
    d->dds_sequence_window = (unsigned)dds_window;
    if (can) {
        size_t mark = bc__jpath_key(c, "can");
        rc = read_can(c, can, dir, d);
        bc__jpath_pop(c, mark);
    }
    return rc < 0 ? rc : 0;
}

/* dds.security (docs/security.md): every document from "dir" unless named
 * on its own; without "dir" all six are required. */
static int read_security(bc__jctx *c, json_t *dds, const char *dir, bc_daemon_config *d)
{
    json_t *o = NULL;
    int rc = bc__jget_object(c, dds, "security", 0, "an object {\"dir\", \"governance\", ...}", &o);
    if (rc <= 0)
        return rc;
    size_t mark = bc__jpath_key(c, "security");
    bc_daemon_dds_security *s = &d->dds_security;
    char *const doc[] = {s->identity_ca,    s->identity_certificate, s->private_key,
                         s->permissions_ca, s->governance,           s->permissions};
    char bundle[BC_DAEMON_PATH_MAX] = "";
    rc = bc__jcheck_keys(c, o, sec_keys, N(sec_keys), NULL);
    if (rc == 0)
        rc = get_path(c, o, "dir", dir, 0, bundle, sizeof bundle);
    for (size_t i = 0; rc >= 0 && i < N(sec_files); i++) {
        rc = get_path(c, o, sec_keys[i], dir, 0, doc[i], BC_DAEMON_PATH_MAX);
        if (rc == 0 && bundle[0])
            rc = resolve(c, bundle, sec_files[i], doc[i], BC_DAEMON_PATH_MAX);
        else if (rc == 0)
            rc = bc__jerr_at(c, sec_keys[i], -EINVAL, "a path (or \"dir\", a bundle folder)",
                             "missing");
    }
    if (rc >= 0)
        rc = get_path(c, o, "plugin_dir", dir, 0, s->plugin_dir, sizeof s->plugin_dir);
    if (rc >= 0)
        s->enabled = true;
    bc__jpath_pop(c, mark);
    return rc < 0 ? rc : 0;
}

static int read_small_objects(bc__jctx *c, json_t *doc, const char *dir, bc_daemon_config *d)
{
    json_t *o = NULL;
    int rc = bc__jget_object(c, doc, "dds", 0, "an object {\"enabled\", \"domain\"}", &o);
    if (rc > 0) {
        size_t mark = bc__jpath_key(c, "dds");
        rc = bc__jcheck_keys(c, o, dds_keys, N(dds_keys), NULL);
        if (rc == 0)
            rc = bc__jget_bool(c, o, "enabled", 0, &d->dds_enabled);
        if (rc >= 0)
            /* Cyclone DDS 0.10 refuses domains above 230 with the default
             * port mapping (7400 + 250 d + offsets must fit 16 bits for
             * every participant index; tried: 231 and 232 fail) */
            rc = bc__jget_int(c, o, "domain", 0, BC_DDS_DOMAIN_MAX, 0, &d->dds_domain);
        if (rc >= 0)
            rc = read_security(c, o, dir, d);
        bc__jpath_pop(c, mark);
    }
    if (rc < 0)
        return rc;
    o = NULL;
    rc = bc__jget_object(c, doc, "realtime", 0, "an object {\"mlock\", \"priority\"}", &o);
    if (rc > 0) {
        size_t mark = bc__jpath_key(c, "realtime");
        rc = bc__jcheck_keys(c, o, rt_keys, N(rt_keys), NULL);
        if (rc == 0)
            rc = bc__jget_bool(c, o, "mlock", 0, &d->mlock);
        if (rc >= 0)
            rc = bc__jget_int(c, o, "priority", 0, 99, 0, &d->rt_priority);
        bc__jpath_pop(c, mark);
    }
    return rc < 0 ? rc : 0;
}

static int read_restart(bc__jctx *c, json_t *doc, const char *dir, bc_daemon_config *d)
{
    json_t *o = NULL;
    int rc = bc__jget_object(c, doc, "restart", 0,
                             "an object {\"state_file\", \"standstill_required\"}", &o);
    if (rc <= 0)
        return rc;
    size_t mark = bc__jpath_key(c, "restart");
    rc = bc__jcheck_keys(c, o, restart_keys, N(restart_keys), NULL);
    if (rc == 0)
        rc = get_path(c, o, "state_file", dir, 0, d->state_path, sizeof d->state_path);
    if (rc >= 0)
        rc = bc__jget_bool(c, o, "standstill_required", 0, &d->standstill_required);
    bc__jpath_pop(c, mark);
    return rc < 0 ? rc : 0;
}

static int build(bc__jctx *c, json_t *doc, const char *dir, bc_daemon_config *ret)
{
    bc_daemon_config d;
    memset(&d, 0, sizeof d);
    d.cycle_ms = 100;
    d.confidence_level_pct = NAN;
    d.max_input_age_s = 0.5;
    d.max_clock_diff_s = 0.2;
    d.sequence_window = 3;
    d.resync_frames = 3;
    d.dds_sequence_window = 16;
    d.odometry_tolerance_m = 5.0;
    d.odometry_max_accel_mps2 = 5.0;
    snprintf(d.can_interface, sizeof d.can_interface, "can0");
    d.dds_enabled = true;
    d.mlock = true;
    d.standstill_required = true;
    const char *format = NULL, *id = NULL;
    json_t *train = NULL, *in = NULL;
    int rc = bc__jexpect_object(c, doc, "an object");
    if (rc == 0)
        rc = bc__jcheck_keys(c, doc, top_keys, N(top_keys), NULL);
    if (rc == 0)
        rc = bc__jget_string(c, doc, "format", 1, 0, 1, &format);
    if (rc > 0 && strcmp(format, "brakecurve-daemon/1") != 0)
        rc = bc__jerr_at(c, "format", -EINVAL, "\"brakecurve-daemon/1\"", "unknown format \"%s\"",
                         format);
    if (rc >= 0)
        rc = bc__jget_string(c, doc, "train_id", 1, sizeof d.train_id - 1, 1, &id);
    if (rc >= 0)
        rc = bc__jget_int(c, doc, "cycle_ms", 10, 200, 0, &d.cycle_ms);
    if (rc >= 0)
        rc = get_path(c, doc, "scenario", dir, 1, d.scenario_path, sizeof d.scenario_path);
    if (rc >= 0)
        rc = bc__jget_object(c, doc, "train", 0, "an object {\"file\", ...}", &train);
    if (rc > 0) {
        size_t mark = bc__jpath_key(c, "train");
        const bc__jrange pct = {50.0, 100.0, 0, 1};
        rc = bc__jcheck_keys(c, train, train_keys, N(train_keys), NULL);
        if (rc == 0)
            rc = get_path(c, train, "file", dir, 1, d.train_file_path, sizeof d.train_file_path);
        if (rc >= 0)
            rc =
                bc__jget_number(c, train, "confidence_level_pct", &pct, 0, &d.confidence_level_pct);
        bc__jpath_pop(c, mark);
    }
    if (rc >= 0)
        rc = bc__jget_object(c, doc, "inputs", 0, "an object {\"max_age_ms\", \"can\", ...}", &in);
    if (rc > 0) {
        size_t mark = bc__jpath_key(c, "inputs");
        rc = read_inputs(c, in, dir, &d);
        bc__jpath_pop(c, mark);
    }
    if (rc >= 0)
        rc = read_small_objects(c, doc, dir, &d);
    if (rc >= 0)
        rc = read_restart(c, doc, dir, &d);
    if (rc < 0)
        return rc;
    snprintf(d.train_id, sizeof d.train_id, "%s", id);
    *ret = d;
    return 0;
}

int bc_daemon_config_parse(const char *text, size_t len, const char *name, const char *dir,
                           bc_daemon_config *ret, char *err, size_t errlen)
{
    bc__jctx c;
    json_error_t je;
    bc__jctx_init(&c, name ? name : "<config>", NULL, 0, err, errlen);
    if (!text || !ret || !dir)
        return bc__jerr(&c, -EINVAL, NULL, "invalid arguments");
    json_t *doc = json_loadb(text, len, JSON_REJECT_DUPLICATES, &je);
    if (!doc)
        return bc__jerr_syntax(&c, &je);
    int rc = build(&c, doc, dir, ret);
    json_decref(doc);
    return rc;
}

int bc_daemon_config_read(const char *path, bc_daemon_config *ret, char *err, size_t errlen)
{
    bc__jctx c;
    bc__jctx_init(&c, path ? path : "<null>", NULL, 0, err, errlen);
    if (!path || !ret)
        return bc__jerr(&c, -EINVAL, NULL, "invalid arguments");
    char dir[BC_DAEMON_PATH_MAX];
    const char *slash = strrchr(path, '/');
    size_t n = slash ? (size_t)(slash - path) : 0;
    if (n >= sizeof dir)
        return bc__jerr(&c, -ERANGE, "a shorter path", "path too long");
    memcpy(dir, path, n);
    dir[n] = '\0';
    if (slash && n == 0)
        snprintf(dir, sizeof dir, "/");
    json_t *doc = NULL;
    int rc = bc__jload_file(&c, path, "a readable configuration file", &doc);
    if (rc < 0)
        return rc;
    rc = build(&c, doc, dir, ret);
    json_decref(doc);
    return rc;
}
