/* Restart on the safe side (docs/daemon.md, "Restart on the safe side").
 *
 * After a start the daemon commands the emergency brake (safe reason
 * start_up) until the train is confirmed at standstill and a fresh valid
 * movement authority is there; a latched train trip and a commanded EB
 * survive a restart through a small state file, written atomically (a
 * temporary file, fsync, rename, fsync of the folder) by a thread of its
 * own whenever the state changes, so that the fixed-step loop neither
 * allocates nor waits for the disk. A missing or corrupt state file is
 * named and taken as the worst case. */
#include <errno.h>
#include <fcntl.h>
#include <inttypes.h>
#include <jansson.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "daemon.h"

#define STATE_FORMAT "brakecurve-daemon-state/1"
/* standstill must hold this long, on valid fresh odometry, to count */
#define STANDSTILL_CONFIRM_NS INT64_C(1000000000)
#define STATE_MAX 4096

static const char *const origin_names[] = {"none", "restored", "missing", "corrupt"};

const char *bc_state_origin_name(bc_state_origin o)
{
    return (unsigned)o < sizeof origin_names / sizeof *origin_names ? origin_names[o] : "?";
}

/* The writer thread's hand-over (one daemon per process). */
static pthread_mutex_t wr_mu = PTHREAD_MUTEX_INITIALIZER;
static pthread_cond_t wr_cv = PTHREAD_COND_INITIALIZER;
static bc_persist wr_pending;
static int64_t wr_pending_time;
static bool wr_have, wr_stop, wr_running;
static int wr_errno; /* last write failure, 0 if none */
static pthread_t wr_thread;
static const bc_daemon *wr_daemon;

/* write(2) all of buf */
static int write_all(int fd, const char *buf, size_t n)
{
    while (n) {
        ssize_t w = write(fd, buf, n);
        if (w < 0) {
            if (errno == EINTR)
                continue;
            return -errno;
        }
        buf += w;
        n -= (size_t)w;
    }
    return 0;
}

/* The state as one JSON line, written to path atomically: PATH.tmp, fsync,
 * rename over PATH, fsync of the folder. Static buffers, raw system calls:
 * nothing allocates. Returns 0 or a negative errno. */
static int state_write(const bc_daemon *d, const bc_persist *s, int64_t time_ns)
{
    static char tmp[sizeof d->rs.path + 8], dir[sizeof d->rs.path], line[STATE_MAX];
    const char *path = d->rs.path;
    int n = snprintf(line, sizeof line,
                     "{\"format\":\"" STATE_FORMAT "\",\"train_id\":\"%s\",\"time_ns\":%" PRId64
                     ",\"trip\":%s,\"eb\":%s,\"ma_source\":\"%s\"}\n",
                     d->train_id_json, time_ns, s->trip ? "true" : "false",
                     s->eb ? "true" : "false", s->ma_from_dds ? "dds" : "config");
    if (n < 0 || (size_t)n >= sizeof line)
        return -ERANGE;
    snprintf(tmp, sizeof tmp, "%s.tmp", path);
    const char *slash = strrchr(path, '/');
    if (slash == path)
        snprintf(dir, sizeof dir, "/");
    else if (slash)
        snprintf(dir, sizeof dir, "%.*s", (int)(slash - path), path);
    else
        snprintf(dir, sizeof dir, ".");
    int fd = open(tmp, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0)
        return -errno;
    int rc = write_all(fd, line, (size_t)n);
    if (rc == 0 && fsync(fd) < 0)
        rc = -errno;
    if (close(fd) < 0 && rc == 0)
        rc = -errno;
    if (rc == 0 && rename(tmp, path) < 0)
        rc = -errno;
    if (rc < 0) {
        unlink(tmp);
        return rc;
    }
    int dfd = open(dir, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (dfd < 0)
        return -errno;
    if (fsync(dfd) < 0)
        rc = -errno;
    close(dfd);
    return rc;
}

static void *writer_main(void *arg)
{
    (void)arg;
    pthread_mutex_lock(&wr_mu);
    for (;;) {
        while (!wr_have && !wr_stop)
            pthread_cond_wait(&wr_cv, &wr_mu);
        if (!wr_have && wr_stop)
            break;
        bc_persist s = wr_pending;
        int64_t t = wr_pending_time;
        wr_have = false;
        pthread_mutex_unlock(&wr_mu);
        int rc = state_write(wr_daemon, &s, t);
        pthread_mutex_lock(&wr_mu);
        if (rc < 0)
            wr_errno = -rc;
    }
    pthread_mutex_unlock(&wr_mu);
    return NULL;
}

/* Parse the state file's text into *ret; 0, or -1 with why filled. */
static int state_parse(const char *text, size_t len, const char *train_id, bc_persist *ret,
                       char *why, size_t n)
{
    json_error_t je;
    json_t *doc = json_loadb(text, len, JSON_REJECT_DUPLICATES, &je);
    if (!doc) {
        snprintf(why, n, "not JSON (line %d: %.100s)", je.line, je.text);
        return -1;
    }
    int rc = -1;
    const char *format = json_string_value(json_object_get(doc, "format"));
    const char *id = json_string_value(json_object_get(doc, "train_id"));
    json_t *trip = json_object_get(doc, "trip"), *eb = json_object_get(doc, "eb");
    const char *src = json_string_value(json_object_get(doc, "ma_source"));
    if (!format || strcmp(format, STATE_FORMAT) != 0)
        snprintf(why, n, "\"format\" is not \"" STATE_FORMAT "\"");
    else if (!id || strcmp(id, train_id) != 0)
        snprintf(why, n, "\"train_id\" is not \"%s\"", train_id);
    else if (!json_is_boolean(trip) || !json_is_boolean(eb))
        snprintf(why, n, "\"trip\" and \"eb\" must be true or false");
    else if (!src || (strcmp(src, "dds") != 0 && strcmp(src, "config") != 0))
        snprintf(why, n, "\"ma_source\" must be \"dds\" or \"config\"");
    else {
        ret->trip = json_is_true(trip);
        ret->eb = json_is_true(eb);
        ret->ma_from_dds = strcmp(src, "dds") == 0;
        rc = 0;
    }
    json_decref(doc);
    return rc;
}

static void state_read(bc_daemon *d)
{
    bc_restart *r = &d->rs;
    FILE *f = fopen(r->path, "r");
    if (!f) {
        if (errno == ENOENT)
            r->origin = BC_STATE_MISSING;
        else {
            r->origin = BC_STATE_CORRUPT;
            snprintf(r->why, sizeof r->why, "cannot be read: %s", strerror(errno));
        }
        return;
    }
    static char text[STATE_MAX + 1];
    size_t len = fread(text, 1, sizeof text, f);
    bool err = ferror(f) != 0;
    fclose(f);
    if (err)
        snprintf(r->why, sizeof r->why, "read error");
    else if (len > STATE_MAX)
        snprintf(r->why, sizeof r->why, "longer than %d bytes", STATE_MAX);
    else if (state_parse(text, len, d->cfg.train_id, &r->restored, r->why, sizeof r->why) == 0) {
        r->origin = BC_STATE_RESTORED;
        return;
    }
    r->origin = BC_STATE_CORRUPT;
    memset(&r->restored, 0, sizeof r->restored);
}

int bc_restart_init(bc_daemon *d, const char *state_path, bool standstill_required,
                    bool acknowledge_trip)
{
    bc_restart *r = &d->rs;
    const bool dds_ma = d->cfg.dds_inputs;
    memset(r, 0, sizeof *r);
    r->standstill_since_ns = INT64_MIN;
    r->acknowledge_trip = acknowledge_trip;
    if (state_path && state_path[0]) {
        if (strlen(state_path) >= sizeof r->path) {
            fprintf(stderr, "brakecurved: state file '%s': path too long\n", state_path);
            return -1;
        }
        snprintf(r->path, sizeof r->path, "%s", state_path);
        state_read(d);
    }
    switch (r->origin) {
    case BC_STATE_NONE:
        r->need_standstill = standstill_required;
        break;
    case BC_STATE_RESTORED:
        /* a run that ended (or died) with the EB commanded or a trip latched
         * starts at standstill whatever the configuration allows */
        r->need_standstill = standstill_required || r->restored.eb || r->restored.trip;
        r->need_dds_ma = dds_ma && r->restored.ma_from_dds;
        break;
    case BC_STATE_MISSING:
        r->need_standstill = true;
        r->need_dds_ma = dds_ma;
        fprintf(
            stderr,
            "brakecurved: state file %s missing: previous state unknown, EB until standstill%s\n",
            r->path, dds_ma ? " and a DDS movement authority" : "");
        break;
    case BC_STATE_CORRUPT:
        /* the worst case: a trip was latched (it needs --acknowledge-trip) */
        r->need_standstill = true;
        r->need_dds_ma = dds_ma;
        r->restored.trip = true;
        fprintf(stderr,
                "brakecurved: state file %s corrupt (%s): a train trip is assumed, EB until "
                "standstill%s and the trip acknowledged (--acknowledge-trip)\n",
                r->path, r->why, dds_ma ? ", a DDS movement authority" : "");
        break;
    }
    if (r->restored.trip) {
        /* latched again: the onboard keeps it until standstill and the
         * acknowledgement; the condition counts as already held */
        bc_onboard_restore_trip(d->ob);
    }
    r->active = r->need_standstill || r->need_dds_ma;
    r->last = (bc_persist){r->restored.trip, r->active || r->restored.eb, r->restored.ma_from_dds};
    if (!r->path[0])
        return 0;
    /* the state as the daemon starts, written now: a failing state file is
     * a start-up error, and a crash from here on keeps it */
    int rc = state_write(d, &r->last, 0);
    if (rc < 0) {
        fprintf(stderr, "brakecurved: state file %s: cannot write it: %s\n", r->path,
                strerror(-rc));
        return -1;
    }
    wr_daemon = d;
    wr_stop = wr_have = false;
    wr_errno = 0;
    rc = pthread_create(&wr_thread, NULL, writer_main, NULL);
    if (rc != 0) {
        fprintf(stderr, "brakecurved: cannot start the state writer thread: %s\n", strerror(rc));
        return -1;
    }
    wr_running = true;
    return 0;
}

void bc_restart_inputs(bc_daemon *d, bc_onboard_inputs *in)
{
    bc_restart *r = &d->rs;
    if (!r->acknowledge_trip)
        return;
    if (d->ob->tripped)
        in->trip_acknowledged = true; /* the onboard ends it at standstill only */
    else
        r->acknowledge_trip = false; /* the restored trip is over: never a later one */
}

static bool persist_equal(const bc_persist *a, const bc_persist *b)
{
    return a->trip == b->trip && a->eb == b->eb && a->ma_from_dds == b->ma_from_dds;
}

void bc_restart_cycle(bc_daemon *d, int64_t now_ns, const bc_onboard_inputs *in,
                      bc_onboard_output *out)
{
    bc_restart *r = &d->rs;
    const uint64_t ma_accepted = d->latch.stats[BC_INPUT_MOVEMENT_AUTHORITY].accepted;
    if (r->active) {
        bool odometry_ok = in->have_odometry && out->safe_reason != BC_SAFE_SPEED_UNKNOWN &&
                           out->safe_reason != BC_SAFE_INPUT_INVALID;
        if (odometry_ok && in->v_mps <= d->ob->cfg.standstill_mps) {
            if (r->standstill_since_ns == INT64_MIN)
                r->standstill_since_ns = now_ns;
        } else
            r->standstill_since_ns = INT64_MIN;
        bool standstill =
            !r->need_standstill || (r->standstill_since_ns != INT64_MIN &&
                                    now_ns - r->standstill_since_ns >= STANDSTILL_CONFIRM_NS);
        bool ma = !r->need_dds_ma || ma_accepted > r->ma_accepted_at_start;
        if (standstill && ma) {
            r->active = false;
            r->released = true;
            r->released_cycle = out->cycle;
        } else {
            out->status = BC_SUP_INTERVENTION;
            out->warning = false;
            out->tco = true;
            out->sb = false;
            out->eb = true;
            if (out->safe_reason == BC_SAFE_NONE)
                out->safe_reason = BC_SAFE_START_UP;
        }
    }
    if (!wr_running)
        return;
    bc_persist cur = {d->ob->tripped, out->eb, r->restored.ma_from_dds || ma_accepted > 0};
    if (persist_equal(&cur, &r->last))
        return;
    r->last = cur;
    pthread_mutex_lock(&wr_mu);
    wr_pending = cur;
    wr_pending_time = bc_daemon_epoch_ns(d, now_ns);
    wr_have = true;
    pthread_cond_signal(&wr_cv);
    pthread_mutex_unlock(&wr_mu);
}

int bc_restart_close(bc_daemon *d)
{
    if (!wr_running)
        return 0;
    pthread_mutex_lock(&wr_mu);
    wr_stop = true;
    pthread_cond_signal(&wr_cv);
    pthread_mutex_unlock(&wr_mu);
    pthread_join(wr_thread, NULL);
    wr_running = false;
    if (wr_errno) {
        fprintf(stderr, "brakecurved: state file %s: a write failed: %s\n", d->rs.path,
                strerror(wr_errno));
        return -1;
    }
    return 0;
}
