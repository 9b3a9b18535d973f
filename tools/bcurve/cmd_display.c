/* bcurve display: the live braking-curve display (docs/display.md). A DDS
 * subscriber of one train's SupervisionLimits, BrakingCurves, TrackProfile,
 * Health, SpeedPosition and MovementAuthority (or a daemon record file
 * played at a rate) and an HTTP server (libmicrohttpd) on one address
 * serving the page of web/ at "/" and the samples as Server-Sent Events at
 * "/events": one event per sample, named by its topic, its data one JSON
 * line (dds_json.h; a record's lines as they are).
 *
 * It only subscribes: the DDS handle has readers and no writer, so the
 * subscribe-only `display` identity of DDS Security is enough (--security,
 * docs/security.md).
 *
 * Threads: the main thread takes the samples (or reads the record) and
 * puts each event into a ring of the last DISPLAY_RING events; every SSE
 * connection has a thread of libmicrohttpd's that waits on the ring and
 * sends what is new. A client that falls more than the ring behind skips to
 * the oldest event kept; a new client first gets the newest event of each
 * topic (the state: curves, track, limits). */
#include <arpa/inet.h>
#include <errno.h>
#include <jansson.h>
#include <limits.h>
#include <math.h>
#include <microhttpd.h>
#include <netinet/in.h>
#include <pthread.h>
#include <signal.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include <dds/ddsrt/time.h>

#include "args.h"
#include "ddsio/dds.h"
#include "dds_json.h"

#define CMD "display"
#define DISPLAY_RING 256
#define DISPLAY_DEPTH 32                /* reader history: every cycle is forwarded */
#define HEARTBEAT_NS INT64_C(250000000) /* a "display" event every 250 ms */
#define WAIT_SLICE_NS INT64_C(50000000) /* DDS wait slice */
#define MAX_WEB_FILE (4 * 1024 * 1024)  /* a page file larger than this is refused */

typedef struct display_args {
    const char *train_id;
    int domain;
    const char *listen;
    const char *record;
    double rate;
    const char *web_dir;
    double timeout_s;
    const char *security; /* identity bundle, NULL: none */
} display_args;

static volatile sig_atomic_t interrupted;

static void on_signal(int sig)
{
    (void)sig;
    interrupted = 1;
}

/* ------------------------------------------------------------- arguments */

static int check_args(const bc_cmd_spec *spec, void *args, unsigned long long given)
{
    const display_args *a = args;
    if (!a->record && !a->train_id) {
        bc_args_error(CMD, "--train-id is required (or --record FILE)");
        return -1;
    }
    if (a->record && bc_args_given(spec, given, "--domain")) {
        bc_args_error(CMD, "--domain: not with --record (no DDS)");
        return -1;
    }
    if (a->record && a->security) {
        bc_args_error(CMD, "--security: not with --record (no DDS)");
        return -1;
    }
    if (!a->record && bc_args_given(spec, given, "--rate")) {
        bc_args_error(CMD, "--rate: only with --record");
        return -1;
    }
    return 0;
}

#define F(field) offsetof(display_args, field)
static const bc_opt opts[] = {
    BC_OPT_ROW_TRAIN_ID(display_args, train_id, BC_OPT_ONCE,
                        "the train (1-31 characters); required with DDS"),
    BC_OPT_ROW_DOMAIN(display_args, domain, BC_OPT_ONCE, "DDS domain id, 0..230 (default 0)"),
    {"--listen", NULL, BC_OPT_STR, F(listen), 0, 0, 0, BC_OPT_ONCE, NULL, "ADDR:PORT",
     "the HTTP address (default 127.0.0.1:8080; an IPv6\naddress in brackets, [::1]:8080; port "
     "0: any free port).\n0.0.0.0 serves every interface: only when asked"},
    {"--record", NULL, BC_OPT_IN, F(record), 0, 0, 0, BC_OPT_ONCE, NULL, "FILE",
     "play a daemon record (brakecurved --record) instead of DDS,\npaced by its time_ns"},
    {"--rate", NULL, BC_OPT_NUM, F(rate), 0, 0, 1000, BC_OPT_ONCE | BC_OPT_LO_OPEN, NULL, "X",
     "with --record: X times real time, 0 < X <= 1000 (default 1)"},
    {"--web-dir", NULL, BC_OPT_STR, F(web_dir), 0, 0, 0, BC_OPT_ONCE, NULL, "DIR",
     "the page's files (default: the installed share/brakecurve/web,\nelse the source tree's "
     "web/)"},
    {"--timeout-s", NULL, BC_OPT_NUM, F(timeout_s), 0, 0, 86400, BC_OPT_ONCE | BC_OPT_LO_OPEN, NULL,
     "T", "exit after T seconds, 0 < T <= 86400 (default: until SIGINT\nor SIGTERM)"},
    BC_OPT_ROW_SECURITY(display_args, security,
                        "DDS Security with the identity bundle DIR (docs/security.md):\nthe "
                        "subscribe-only display identity is enough"),
};
#undef F

static const bc_cmd_spec spec = {
    CMD,
    "usage: bcurve display [--train-id ID] [--domain N] [--listen ADDR:PORT]\n"
    "                      [--record FILE [--rate X]] [--web-dir DIR] [--timeout-s T]\n"
    "                      [--security DIR]\n",
    "The live braking-curve display (docs/display.md): subscribe to one train's\n"
    "SupervisionLimits, BrakingCurves, TrackProfile, Health, SpeedPosition and\n"
    "MovementAuthority (DDS, CYCLONEDDS_URI) and serve a page with the DMI view\n"
    "(ERA_ERTMS_015560) and the engineering view (speed against distance, every\n"
    "target's curves, the front with its confidence interval) at http://ADDR:PORT/,\n"
    "the samples as Server-Sent Events at /events (event name: the topic; data:\n"
    "one JSON line). It never publishes.\n",
    opts,
    sizeof opts / sizeof opts[0],
    NULL,
    check_args,
    "Once listening it prints \"bcurve display: http://ADDR:PORT/\" on stdout.\n"
    "Exit codes: 0 done, 1 DDS, the address, the record or the web folder could not\n"
    "be used, 2 wrong arguments.\n",
};

/* ADDR:PORT or [ADDR6]:PORT into *ret (sockaddr_in or sockaddr_in6).
 * Returns 0 or -1 after a one-line error naming the value. */
static int parse_listen(const char *text, struct sockaddr_storage *ret, socklen_t *ret_len)
{
    char host[INET6_ADDRSTRLEN + 2];
    const char *colon = strrchr(text, ':');
    const char *h = text;
    size_t hn = colon ? (size_t)(colon - text) : 0;
    if (hn >= 2 && text[0] == '[' && text[hn - 1] == ']') {
        h = text + 1;
        hn -= 2;
    }
    char *end = NULL;
    long port = colon ? strtol(colon + 1, &end, 10) : -1;
    if (!colon || hn == 0 || hn >= sizeof host || colon[1] == '\0' || *end != '\0' || port < 0 ||
        port > 65535) {
        bc_args_error(CMD, "--listen: '%s' is not ADDR:PORT (e.g. 127.0.0.1:8080, [::1]:8080)",
                      text);
        return -1;
    }
    memcpy(host, h, hn);
    host[hn] = '\0';
    memset(ret, 0, sizeof *ret);
    struct sockaddr_in *v4 = (struct sockaddr_in *)ret;
    struct sockaddr_in6 *v6 = (struct sockaddr_in6 *)ret;
    if (inet_pton(AF_INET, host, &v4->sin_addr) == 1) {
        v4->sin_family = AF_INET;
        v4->sin_port = htons((uint16_t)port);
        *ret_len = sizeof *v4;
    } else if (inet_pton(AF_INET6, host, &v6->sin6_addr) == 1) {
        v6->sin6_family = AF_INET6;
        v6->sin6_port = htons((uint16_t)port);
        *ret_len = sizeof *v6;
    } else {
        bc_args_error(CMD, "--listen: '%s' is not a numeric IPv4 or IPv6 address", host);
        return -1;
    }
    return 0;
}

/* ---------------------------------------------------------------- broker */

/* The topics a display shows, indexing latest[]: the state a new client
 * gets first, in this order (the curves and the track before the limits
 * that refer to them). */
enum {
    EV_CURVES,
    EV_TRACK,
    EV_AUTHORITY,
    EV_HEALTH,
    EV_SPEED_POSITION,
    EV_LIMITS,
    EV_DISPLAY,
    EV_KINDS
};

typedef struct event {
    char *text; /* "event: T\ndata: JSON\n\n" */
    size_t len;
} event;

typedef struct broker {
    pthread_mutex_t lock;
    pthread_cond_t cond;
    event ring[DISPLAY_RING];
    uint64_t
        next_seq; /* ring[(seq) % DISPLAY_RING] for seq in [next_seq - DISPLAY_RING, next_seq) */
    event latest[EV_KINDS];
    bool stopping;
    unsigned long clients, dropped; /* connections open; events a slow client skipped */
} broker;

static broker B = {.lock = PTHREAD_MUTEX_INITIALIZER, .cond = PTHREAD_COND_INITIALIZER};

static const char *const event_names[EV_KINDS] = {
    "BrakingCurves",     "TrackProfile", "MovementAuthority", "Health", "SpeedPosition",
    "SupervisionLimits", "display"};

static int event_kind(const char *topic)
{
    for (int k = 0; k < EV_KINDS; k++)
        if (strcmp(topic, event_names[k]) == 0)
            return k;
    return -1;
}

/* Put one event (kind k, data one JSON line without newline) into the ring
 * and wake the clients. Returns 0 or -ENOMEM. */
static int broker_publish(int k, const char *json, size_t n)
{
    size_t len = strlen("event: ") + strlen(event_names[k]) + strlen("\ndata: ") + n + 2;
    char *a = malloc(len + 1), *b = malloc(len + 1);
    if (!a || !b) {
        free(a);
        free(b);
        return -ENOMEM;
    }
    int w = snprintf(a, len + 1, "event: %s\ndata: %.*s\n\n", event_names[k], (int)n, json);
    if (w < 0 || (size_t)w != len) { /* a NUL inside the data: refuse the line */
        free(a);
        free(b);
        return -EINVAL;
    }
    memcpy(b, a, len + 1);
    pthread_mutex_lock(&B.lock);
    event *slot = &B.ring[B.next_seq % DISPLAY_RING];
    free(slot->text);
    *slot = (event){a, len};
    B.next_seq++;
    free(B.latest[k].text);
    B.latest[k] = (event){b, len};
    pthread_cond_broadcast(&B.cond);
    pthread_mutex_unlock(&B.lock);
    return 0;
}

static int broker_publish_json(int k, json_t *o)
{
    if (!o)
        return -ENOMEM;
    char *s = json_dumps(o, JSON_COMPACT | JSON_PRESERVE_ORDER);
    json_decref(o);
    if (!s)
        return -ENOMEM;
    int rc = broker_publish(k, s, strlen(s));
    free(s);
    return rc;
}

static void broker_stop(void)
{
    pthread_mutex_lock(&B.lock);
    B.stopping = true;
    pthread_cond_broadcast(&B.cond);
    pthread_mutex_unlock(&B.lock);
}

static void broker_free(void)
{
    for (int i = 0; i < DISPLAY_RING; i++)
        free(B.ring[i].text);
    for (int k = 0; k < EV_KINDS; k++)
        free(B.latest[k].text);
}

/* ------------------------------------------------------------ SSE client */

typedef struct client {
    uint64_t seq; /* next ring event to send */
    bool primed;  /* the state (latest of each topic) has been sent */
    char *buf;    /* what is being sent */
    size_t len, off;
} client;

/* Build the next chunk for the client under the lock: the state first,
 * then the ring from c->seq. Returns false if there is nothing. */
static bool client_fill(client *c)
{
    static const char retry[] = "retry: 500\n\n"; /* reconnect after 0.5 s */
    size_t total = 0;
    if (!c->primed) {
        total = sizeof retry - 1;
        for (int k = 0; k < EV_KINDS; k++)
            total += B.latest[k].len;
        c->seq = B.next_seq;
    } else {
        if (B.next_seq - c->seq > DISPLAY_RING) {
            B.dropped += (unsigned long)(B.next_seq - c->seq - DISPLAY_RING);
            c->seq = B.next_seq - DISPLAY_RING;
        }
        for (uint64_t s = c->seq; s < B.next_seq; s++)
            total += B.ring[s % DISPLAY_RING].len;
    }
    if (total == 0)
        return false;
    char *buf = malloc(total);
    if (!buf)
        return false;
    size_t off = 0;
    if (!c->primed) {
        memcpy(buf, retry, sizeof retry - 1);
        off = sizeof retry - 1;
        for (int k = 0; k < EV_KINDS; k++) {
            if (!B.latest[k].text)
                continue; /* no event of that topic yet */
            memcpy(buf + off, B.latest[k].text, B.latest[k].len);
            off += B.latest[k].len;
        }
        c->primed = true;
    } else {
        for (; c->seq < B.next_seq; c->seq++) {
            const event *e = &B.ring[c->seq % DISPLAY_RING];
            memcpy(buf + off, e->text, e->len);
            off += e->len;
        }
    }
    free(c->buf);
    c->buf = buf;
    c->len = total;
    c->off = 0;
    return true;
}

static ssize_t sse_read(void *cls, uint64_t pos, char *out, size_t max)
{
    (void)pos;
    client *c = cls;
    if (c->off >= c->len) {
        pthread_mutex_lock(&B.lock);
        bool have = false;
        while (!B.stopping && !(have = client_fill(c)))
            pthread_cond_wait(&B.cond, &B.lock);
        pthread_mutex_unlock(&B.lock);
        if (!have)
            return MHD_CONTENT_READER_END_OF_STREAM;
    }
    size_t n = c->len - c->off < max ? c->len - c->off : max;
    memcpy(out, c->buf + c->off, n);
    c->off += n;
    return (ssize_t)n;
}

static void sse_free(void *cls)
{
    client *c = cls;
    pthread_mutex_lock(&B.lock);
    B.clients--;
    pthread_mutex_unlock(&B.lock);
    free(c->buf);
    free(c);
}

/* ------------------------------------------------------------ HTTP files */

typedef struct web_file {
    const char *path; /* URL path */
    const char *file; /* in the web folder */
    const char *type;
} web_file;

/* The page is a fixed list of files: nothing else of the folder is served. */
static const web_file web_files[] = {
    {"/", "index.html", "text/html; charset=utf-8"},
    {"/index.html", "index.html", "text/html; charset=utf-8"},
    {"/display.css", "display.css", "text/css; charset=utf-8"},
    {"/display.js", "display.js", "text/javascript; charset=utf-8"},
    {"/svg.js", "svg.js", "text/javascript; charset=utf-8"},
    {"/dmi.js", "dmi.js", "text/javascript; charset=utf-8"},
    {"/engineering.js", "engineering.js", "text/javascript; charset=utf-8"},
};

static char web_dir[PATH_MAX + 64];

static enum MHD_Result reply_text(struct MHD_Connection *conn, unsigned status, const char *text)
{
    struct MHD_Response *r =
        MHD_create_response_from_buffer(strlen(text), (void *)text, MHD_RESPMEM_MUST_COPY);
    if (!r)
        return MHD_NO;
    MHD_add_response_header(r, "Content-Type", "text/plain; charset=utf-8");
    enum MHD_Result ret = MHD_queue_response(conn, status, r);
    MHD_destroy_response(r);
    return ret;
}

static enum MHD_Result serve_file(struct MHD_Connection *conn, const web_file *wf)
{
    char path[sizeof web_dir + 64];
    snprintf(path, sizeof path, "%.*s/%s", PATH_MAX, web_dir, wf->file);
    FILE *f = fopen(path, "rb");
    if (!f)
        return reply_text(conn, MHD_HTTP_NOT_FOUND, "not found\n");
    char *buf = malloc(MAX_WEB_FILE);
    size_t n = buf ? fread(buf, 1, MAX_WEB_FILE, f) : 0;
    bool too_big = buf && n == MAX_WEB_FILE;
    fclose(f);
    if (!buf || too_big) {
        free(buf);
        return reply_text(conn, MHD_HTTP_INTERNAL_SERVER_ERROR, "page file unusable\n");
    }
    struct MHD_Response *r = MHD_create_response_from_buffer(n, buf, MHD_RESPMEM_MUST_FREE);
    if (!r) {
        free(buf);
        return MHD_NO;
    }
    MHD_add_response_header(r, "Content-Type", wf->type);
    MHD_add_response_header(r, "Cache-Control", "no-cache");
    enum MHD_Result ret = MHD_queue_response(conn, MHD_HTTP_OK, r);
    MHD_destroy_response(r);
    return ret;
}

static enum MHD_Result serve_events(struct MHD_Connection *conn)
{
    client *c = calloc(1, sizeof *c);
    if (!c)
        return MHD_NO;
    struct MHD_Response *r =
        MHD_create_response_from_callback(MHD_SIZE_UNKNOWN, 64 * 1024, sse_read, c, sse_free);
    if (!r) {
        free(c);
        return MHD_NO;
    }
    pthread_mutex_lock(&B.lock);
    B.clients++;
    pthread_mutex_unlock(&B.lock);
    MHD_add_response_header(r, "Content-Type", "text/event-stream");
    MHD_add_response_header(r, "Cache-Control", "no-cache");
    enum MHD_Result ret = MHD_queue_response(conn, MHD_HTTP_OK, r);
    MHD_destroy_response(r);
    return ret;
}

static enum MHD_Result on_request(void *cls, struct MHD_Connection *conn, const char *url,
                                  const char *method, const char *version, const char *upload,
                                  size_t *upload_size, void **req_cls)
{
    (void)cls;
    (void)version;
    (void)upload;
    (void)upload_size;
    if (*req_cls == NULL) { /* first call: headers only */
        *req_cls = (void *)1;
        return MHD_YES;
    }
    if (strcmp(method, "GET") != 0 && strcmp(method, "HEAD") != 0)
        return reply_text(conn, MHD_HTTP_METHOD_NOT_ALLOWED, "only GET\n");
    if (strcmp(url, "/events") == 0)
        return serve_events(conn);
    for (size_t i = 0; i < sizeof web_files / sizeof web_files[0]; i++)
        if (strcmp(url, web_files[i].path) == 0)
            return serve_file(conn, &web_files[i]);
    return reply_text(conn, MHD_HTTP_NOT_FOUND, "not found\n");
}

/* The web folder: --web-dir, else EXE/../share/brakecurve/web (installed),
 * else the source tree's (BC_WEB_SOURCE_DIR). Returns 0 or -1 after an
 * error naming the folder. */
static int find_web_dir(const char *given)
{
    struct stat st;
    char cand[sizeof web_dir];
    if (given) {
        if (strlen(given) >= PATH_MAX) {
            fprintf(stderr, "bcurve display: --web-dir: the path is too long\n");
            return -1;
        }
        snprintf(web_dir, sizeof web_dir, "%s", given);
    } else {
        char exe[PATH_MAX - 64];
        ssize_t n = readlink("/proc/self/exe", exe, sizeof exe - 1);
        web_dir[0] = '\0';
        if (n > 0) {
            exe[n] = '\0';
            char *slash = strrchr(exe, '/');
            if (slash) {
                *slash = '\0';
                snprintf(cand, sizeof cand, "%s/../share/brakecurve/web/index.html", exe);
                if (stat(cand, &st) == 0) {
                    cand[strlen(cand) - strlen("/index.html")] = '\0';
                    memcpy(web_dir, cand, strlen(cand) + 1); /* same size */
                }
            }
        }
        if (!web_dir[0])
            snprintf(web_dir, sizeof web_dir, "%s", BC_WEB_SOURCE_DIR);
    }
    snprintf(cand, sizeof cand, "%.*s/index.html", PATH_MAX, web_dir);
    if (stat(cand, &st) != 0 || !S_ISREG(st.st_mode)) {
        fprintf(stderr, "bcurve display: %s: no page there (index.html missing); give --web-dir\n",
                web_dir);
        return -1;
    }
    return 0;
}

/* --------------------------------------------------------------- sources */

static int64_t wall_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    return (int64_t)ts.tv_sec * 1000000000 + ts.tv_nsec;
}

static int64_t mono_ns(void)
{
    return ddsrt_time_monotonic().v;
}

/* A "display" event: the server is alive, where its samples come from,
 * whether a record has ended. The page's stale state compares the arrival
 * of samples with these. */
static void heartbeat(const char *source, bool ended, unsigned long forwarded)
{
    json_t *o = json_object();
    json_object_set_new(o, "topic", json_string("display"));
    json_object_set_new(o, "source", json_string(source));
    json_object_set_new(o, "ended", json_boolean(ended));
    json_object_set_new(o, "forwarded", json_integer((json_int_t)forwarded));
    json_object_set_new(o, "wall_time_ns", json_integer(wall_ns()));
    broker_publish_json(EV_DISPLAY, o);
}

static bool time_up(int64_t deadline_ns)
{
    return interrupted || (deadline_ns > 0 && mono_ns() >= deadline_ns);
}

static const bc_dds_topic dds_topics[] = {BC_DDS_BRAKING_CURVES,     BC_DDS_TRACK_PROFILE,
                                          BC_DDS_MOVEMENT_AUTHORITY, BC_DDS_HEALTH,
                                          BC_DDS_SPEED_POSITION,     BC_DDS_SUPERVISION_LIMITS};

static int run_dds(const display_args *a, int64_t deadline_ns)
{
    bc_dds_config cfg;
    bc_dds_config_default(&cfg);
    cfg.train_id = a->train_id;
    cfg.domain_id = a->domain;
    cfg.readers = 0;
    for (size_t i = 0; i < sizeof dds_topics / sizeof dds_topics[0]; i++)
        cfg.readers |= BC_DDS_BIT(dds_topics[i]);
    cfg.writers = 0; /* subscribe only */
    cfg.reader_depth = DISPLAY_DEPTH;
    if (bc_args_dds_security(CMD, a->security, &cfg) < 0)
        return BC_EXIT_FAILURE;
    static bc_dds dds;
    int rc = bc_dds_open(&dds, &cfg);
    if (rc < 0) {
        fprintf(stderr, "bcurve display: DDS domain %d: cannot subscribe: %s\n", a->domain,
                strerror(-rc));
        return BC_EXIT_FAILURE;
    }
    static union {
        brakecurve_SupervisionLimits lim;
        brakecurve_BrakingCurves curves;
        brakecurve_TrackProfile track;
        brakecurve_MovementAuthority ma;
        brakecurve_Health h;
        brakecurve_SpeedPosition sp;
    } u;
    int status = BC_EXIT_OK;
    unsigned long forwarded = 0;
    int64_t next_beat = mono_ns();
    while (!time_up(deadline_ns)) {
        for (size_t i = 0; i < sizeof dds_topics / sizeof dds_topics[0]; i++) {
            bc_dds_topic t = dds_topics[i];
            bc_dds_sample_info info;
            while ((rc = bc_dds_take_next(&dds, t, &u, &info)) == 1) {
                if (bc_dds_sample_check(t, &u) < 0)
                    continue; /* counts beyond the arrays: not drawn */
                int k = event_kind(bc_dds_json_topic(t));
                if (broker_publish_json(k, bc_dds_json(t, &u, &info)) == 0)
                    forwarded++;
            }
            if (rc < 0) {
                fprintf(stderr, "bcurve display: DDS domain %d: take failed: %s\n", a->domain,
                        strerror(-rc));
                status = BC_EXIT_FAILURE;
                goto out;
            }
        }
        if (mono_ns() >= next_beat) {
            heartbeat("dds", false, forwarded);
            next_beat += HEARTBEAT_NS;
        }
        rc = bc_dds_wait(&dds, WAIT_SLICE_NS);
        if (rc < 0) {
            fprintf(stderr, "bcurve display: DDS domain %d: wait failed: %s\n", a->domain,
                    strerror(-rc));
            status = BC_EXIT_FAILURE;
            break;
        }
    }
out:
    bc_dds_close(&dds);
    return status;
}

static void sleep_ns(int64_t ns)
{
    if (ns <= 0)
        return;
    struct timespec ts = {(time_t)(ns / 1000000000), (long)(ns % 1000000000)};
    nanosleep(&ts, NULL);
}

/* Play a daemon record: each line's time_ns paces it (divided by the
 * rate); lines forwarded as they are. A line that is not a JSON object
 * with a known "topic" and an integer "time_ns" stops the play with an
 * error naming the file and the line. After the end, heartbeats continue
 * (the page shows the feed stopped) until the timeout or a signal. */
static int run_record(const display_args *a, int64_t deadline_ns)
{
    FILE *f = fopen(a->record, "r");
    if (!f) {
        fprintf(stderr, "bcurve display: %s: %s\n", a->record, strerror(errno));
        return BC_EXIT_FAILURE;
    }
    char *line = NULL;
    size_t cap = 0;
    ssize_t n;
    long lineno = 0;
    int64_t t0 = 0, w0 = mono_ns(), next_beat = w0;
    bool first = true;
    unsigned long forwarded = 0;
    int status = BC_EXIT_OK;
    while (!time_up(deadline_ns) && (n = getline(&line, &cap, f)) >= 0) {
        lineno++;
        while (n > 0 && (line[n - 1] == '\n' || line[n - 1] == '\r'))
            line[--n] = '\0';
        if (n == 0)
            continue;
        json_error_t jerr;
        json_t *o = json_loadb(line, (size_t)n, 0, &jerr);
        json_t *topic = o ? json_object_get(o, "topic") : NULL;
        json_t *tns = o ? json_object_get(o, "time_ns") : NULL;
        if (json_is_string(topic) && strcmp(json_string_value(topic), "Start") == 0) {
            /* a daemon start (records are appended, docs/daemon.md): the run
             * after it has its own time base, so play it from now on */
            json_decref(o);
            first = true;
            w0 = mono_ns();
            continue;
        }
        int k = json_is_string(topic) ? event_kind(json_string_value(topic)) : -1;
        if (!o || k < 0 || k == EV_DISPLAY || !json_is_integer(tns)) {
            fprintf(stderr,
                    "bcurve display: %s:%ld: not a record line (a JSON object with \"topic\" "
                    "of the daemon's and an integer \"time_ns\")%s%s\n",
                    a->record, lineno, o ? "" : ": ", o ? "" : jerr.text);
            json_decref(o);
            status = BC_EXIT_FAILURE;
            break;
        }
        int64_t t = (int64_t)json_integer_value(tns);
        json_decref(o);
        if (first) {
            t0 = t;
            first = false;
        }
        int64_t due = w0 + (int64_t)((double)(t - t0) / a->rate);
        while (!time_up(deadline_ns)) {
            int64_t now = mono_ns();
            if (now >= next_beat) {
                heartbeat("record", false, forwarded);
                next_beat += HEARTBEAT_NS;
            }
            int64_t wait = (due < next_beat ? due : next_beat) - now;
            if (due <= now)
                break;
            sleep_ns(wait);
        }
        if (broker_publish(k, line, (size_t)n) == 0)
            forwarded++;
    }
    free(line);
    fclose(f);
    if (status == BC_EXIT_OK && !interrupted)
        fprintf(stderr, "bcurve display: %s: played (%lu samples)\n", a->record, forwarded);
    while (status == BC_EXIT_OK && !time_up(deadline_ns)) {
        heartbeat("record", true, forwarded);
        sleep_ns(HEARTBEAT_NS);
    }
    return status;
}

/* ------------------------------------------------------------------ main */

int bc_cmd_display(int argc, char **argv)
{
    display_args a = {.train_id = NULL,
                      .domain = 0,
                      .listen = "127.0.0.1:8080",
                      .record = NULL,
                      .rate = 1.0,
                      .web_dir = NULL,
                      .timeout_s = 0,
                      .security = NULL};
    int prc = bc_args_parse(&spec, argc, argv, &a);
    if (prc != BC_ARGS_CONTINUE)
        return prc;
    struct sockaddr_storage addr;
    socklen_t addr_len;
    if (parse_listen(a.listen, &addr, &addr_len) < 0)
        return BC_EXIT_USAGE;
    if (find_web_dir(a.web_dir) < 0)
        return BC_EXIT_FAILURE;

    bc_args_on_stop_signals(on_signal);
    signal(SIGPIPE, SIG_IGN);

    /* no MHD_USE_ERROR_LOG: a client closing its event stream is normal,
     * and a failure to listen is reported below */
    unsigned flags = MHD_USE_INTERNAL_POLLING_THREAD | MHD_USE_THREAD_PER_CONNECTION;
    if (addr.ss_family == AF_INET6)
        flags |= MHD_USE_IPv6;
    struct MHD_Daemon *httpd = MHD_start_daemon(flags, 0, NULL, NULL, on_request, NULL,
                                                MHD_OPTION_SOCK_ADDR, (struct sockaddr *)&addr,
                                                MHD_OPTION_CONNECTION_TIMEOUT, 0u, MHD_OPTION_END);
    if (!httpd) {
        fprintf(stderr,
                "bcurve display: cannot listen on %s (in use, or not an address of this "
                "machine)\n",
                a.listen);
        return BC_EXIT_FAILURE;
    }
    const union MHD_DaemonInfo *info = MHD_get_daemon_info(httpd, MHD_DAEMON_INFO_BIND_PORT);
    unsigned port = info ? info->port : 0;
    char host[INET6_ADDRSTRLEN];
    if (addr.ss_family == AF_INET6) {
        inet_ntop(AF_INET6, &((struct sockaddr_in6 *)&addr)->sin6_addr, host, sizeof host);
        printf("bcurve display: http://[%s]:%u/\n", host, port);
    } else {
        inet_ntop(AF_INET, &((struct sockaddr_in *)&addr)->sin_addr, host, sizeof host);
        printf("bcurve display: http://%s:%u/\n", host, port);
    }
    fflush(stdout);

    int64_t deadline_ns = a.timeout_s > 0 ? mono_ns() + (int64_t)(a.timeout_s * 1e9) : 0;
    int status = a.record ? run_record(&a, deadline_ns) : run_dds(&a, deadline_ns);
    broker_stop();
    MHD_stop_daemon(httpd);
    broker_free();
    return status;
}
