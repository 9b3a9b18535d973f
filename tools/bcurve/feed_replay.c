/* bcurve feed --replay LOG: pace an existing candump log (docs/formats.md
 * section 2) onto DDS, as the daemon's SpeedPosition and BrakePipe inputs
 * decoded through the DBC, and/or onto a SocketCAN interface as raw
 * frames, with the log's own timing divided by --rate, or as fast as
 * possible. The pacing is lib/platform's candump log port (the daemon's own
 * replay path) on the monotonic clock, or on a simulated clock for
 * --as-fast-as-possible; SocketCAN goes through lib/platform/canport. */
#include "feed_replay.h"

#include <errno.h>
#include <jansson.h>
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "args.h"
#include "ddsio/dds.h"
#include "io/bcframes.h"
#include "io/dbc.h"
#include "platform/canport.h"
#include "platform/clock.h"

#define CMD "feed"
#define DDS_MATCH_TIMEOUT_NS INT64_C(30000000000)

typedef struct replay_args {
    const char *log_path, *dbc_path, *can_iface, *train_id, *security;
    double rate;
    int domain, dds, fast;
} replay_args;

int bc_feed_is_replay(int argc, char **argv)
{
    for (int i = 1; i < argc; i++)
        if (strcmp(argv[i], "--replay") == 0 || strncmp(argv[i], "--replay=", 9) == 0)
            return 1;
    return 0;
}

static int opt_can(const char *cmd, const char *option, const char *val, void *args)
{
    if (val[0] == '\0' || strlen(val) >= BC_CAN_IFNAME_MAX) {
        bc_args_error(cmd, "%s: '%s' is not an interface name of 1..15 characters", option, val);
        return -1;
    }
    ((replay_args *)args)->can_iface = val;
    return 0;
}

#define F(field) offsetof(replay_args, field)
static const bc_opt opts[] = {
    {"--replay", NULL, BC_OPT_IN, F(log_path), 0, 0, 0, BC_OPT_REQUIRED, NULL, "LOG",
     "the candump log"},
    {"--dds", NULL, BC_OPT_FLAG, F(dds), 0, 0, 0, BC_OPT_LISTED_REQUIRED, NULL, NULL,
     "decode the frames through the DBC (messages\nBC_Odometry, BC_Position, BC_Brake; "
     "sim-feeds/can/\nREADME.md) and publish the daemon's DDS inputs\n(docs/dds.md): one "
     "SpeedPosition sample per\nBC_Position frame, with the latest BC_Odometry\nframe's speed "
     "and acceleration (fronts: front -\nconfidence_under_m, front, front + "
     "confidence_over_m;\nquality from the frames' status: valid, degraded,\nelse invalid; flag "
     "simulated; counter +1 per sample;\nsource time the time of publication, as a sensor\n"
     "gateway stamps it), and one BrakePipe sample per\nBC_Brake frame. Frames with a bad CRC or "
     "of other ids\nare not published and are counted. Publishing starts\nwhen the first reader "
     "of SpeedPosition (a daemon) has\nmatched, waiting at most 30 s."},
    {"--can", NULL, BC_OPT_FN, 0, 0, 0, 0, BC_OPT_LISTED_REQUIRED, opt_can, "IFACE",
     "or: write every data and remote frame to the SocketCAN\ninterface IFACE (classic frames; CAN "
     "FD frames and error\nframes of the log are not sent and are counted). A kernel\nwithout CAN "
     "support is an error."},
    {"--dbc", NULL, BC_OPT_IN, F(dbc_path), 0, 0, 0, 0, NULL, "FILE",
     "the CAN database (required with --dds)"},
    BC_OPT_ROW_TRAIN_ID(replay_args, train_id, 0,
                        "with --dds: train id, 1..31 characters (default demo)"),
    BC_OPT_ROW_DOMAIN(replay_args, domain, 0, "with --dds: DDS domain id 0..230 (default 0)"),
    BC_OPT_ROW_RATE(replay_args, rate, "X times real time, 0.01..1000 (default 1)"),
    BC_OPT_ROW_SECURITY(replay_args, security,
                        "with --dds: DDS Security with the identity bundle DIR\n(a sensor "
                        "gateway's: docs/security.md)"),
    {"--as-fast-as-possible", NULL, BC_OPT_FLAG, F(fast), 0, 0, 0, 0, NULL, NULL,
     "no waiting between frames (a DDS reader that keeps\nonly the newest sample sees few of "
     "them)"},
};
#undef F

static int check_args(const bc_cmd_spec *spec, void *args, unsigned long long given)
{
    const char *cmd = spec->name;
    const replay_args *a = args;
    if (!a->dds && !a->can_iface) {
        bc_args_error(cmd, "--replay LOG needs --dds or --can IFACE");
        return -1;
    }
    if (a->dds && !a->dbc_path) {
        bc_args_error(cmd, "--replay with --dds needs --dbc FILE (to decode the frames)");
        return -1;
    }
    if (bc_args_given(spec, given, "--rate") && a->fast) {
        bc_args_error(cmd, "--rate and --as-fast-as-possible exclude each other");
        return -1;
    }
    return 0;
}

static const bc_cmd_spec spec = {
    CMD,
    "usage: bcurve feed --replay LOG --dds --dbc FILE.dbc [--train-id ID] [--domain N]\n"
    "                   [--rate X | --as-fast-as-possible] [--security DIR]\n"
    "       bcurve feed --replay LOG --can IFACE [--rate X | --as-fast-as-possible]\n",
    "Pace an existing candump -l log (docs/formats.md section 2; e.g. the\n"
    "--out of 'bcurve feed RUN.csv' or sim-feeds/demo/demo.candump) with its own\n"
    "timing: frame k is sent (t_k - t_0) / X seconds after the first, or without\n"
    "waiting with --as-fast-as-possible. --dds and --can may be given together.\n",
    opts,
    sizeof opts / sizeof opts[0],
    NULL,
    check_args,
    "Prints one JSON object (format brakecurve-replay/1: frames, rejected_lines,\n"
    "speed_position, brake_pipe, crc_errors, other_frames, can_sent, can_failed,\n"
    "duration_s, ...).\n"
    "\n"
    "Exit codes: 0 the log was replayed, 1 the log or the DBC unreadable, SocketCAN\n"
    "not available (kernel without CAN, no such interface), DDS failed (no reader\n"
    "within 30 s, a write error), the output not written, 2 wrong arguments.\n",
};

typedef struct replay {
    bc_dds dds;
    bc_bcframes bf;
    struct bc_canport log, can;
    int dds_open, can_open;
    int have_odometry;
    bc_odometry_frame odo;
    uint32_t sp_counter, bp_counter;
    brakecurve_SpeedPosition sp;
    brakecurve_BrakePipe bp;
    uint64_t frames, n_sp, n_bp, crc_errors, other_frames, can_sent, can_failed;
    int64_t first_us, last_us;
} replay;

static brakecurve_SpeedQuality quality_of(uint8_t a, uint8_t b)
{
    if (a == BC_FEED_VALID && b == BC_FEED_VALID)
        return brakecurve_QUALITY_VALID;
    if ((a == BC_FEED_VALID || a == BC_FEED_DEGRADED) &&
        (b == BC_FEED_VALID || b == BC_FEED_DEGRADED))
        return brakecurve_QUALITY_DEGRADED;
    return brakecurve_QUALITY_INVALID;
}

/* The time of publication (UNIX epoch): a replayed frame is measured now
 * for its reader, which judges freshness by it (docs/daemon.md). */
static int64_t wall_now_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    return (int64_t)ts.tv_sec * 1000000000 + ts.tv_nsec;
}

/* One frame onto DDS: 0, or a negative errno of a write. */
static int publish_frame(replay *r, const bc_can_frame *f)
{
    int kind = bc_bcframes_kind(&r->bf, f->can_id);
    if (kind < 0) {
        r->other_frames++;
        return 0;
    }
    int rc;
    if (kind == BC_FRAME_ODOMETRY) {
        rc = bc_bcframes_decode_odometry(&r->bf, f, &r->odo);
        r->have_odometry |= rc == 0;
    } else if (kind == BC_FRAME_POSITION) {
        bc_position_frame p;
        rc = bc_bcframes_decode_position(&r->bf, f, &p);
        if (rc == 0 && r->have_odometry) {
            brakecurve_SpeedPosition *s = &r->sp;
            bc_dds_sample_init(&r->dds, BC_DDS_SPEED_POSITION, s);
            s->source_time_ns = wall_now_ns();
            s->counter = r->sp_counter++;
            s->d_est_front_m = p.front_position_m;
            s->d_min_safe_front_m = p.front_position_m - p.confidence_under_m;
            s->d_max_safe_front_m = p.front_position_m + p.confidence_over_m;
            s->v_mps = r->odo.speed_mps;
            s->a_mps2 = r->odo.acceleration_mps2;
            s->quality = quality_of(r->odo.status, p.status);
            s->flags = brakecurve_SP_FLAG_SIMULATED |
                       (r->odo.speed_mps == 0.0 ? brakecurve_SP_FLAG_STANDSTILL : 0) |
                       (r->odo.slip_slide ? brakecurve_SP_FLAG_SLIP : 0);
            int w = bc_dds_write_speed_position(&r->dds, s);
            if (w < 0)
                return w;
            r->n_sp++;
        }
    } else {
        bc_brake_frame b;
        rc = bc_bcframes_decode_brake(&r->bf, f, &b);
        if (rc == 0) {
            bc_dds_sample_init(&r->dds, BC_DDS_BRAKE_PIPE, &r->bp);
            r->bp.source_time_ns = wall_now_ns();
            r->bp.counter = r->bp_counter++;
            r->bp.p_kpa = b.brake_pipe_kpa;
            int w = bc_dds_write_brake_pipe(&r->dds, &r->bp);
            if (w < 0)
                return w;
            r->n_bp++;
        }
    }
    if (rc < 0)
        r->crc_errors++; /* -EBADMSG (CRC) or a frame of the wrong length */
    return 0;
}

static int open_outputs(const replay_args *a, replay *r, bc_dbc *db)
{
    char err[512];
    if (a->can_iface) {
        int rc = bc_canport_open_socketcan(&r->can, a->can_iface, NULL, NULL);
        if (rc == -EAFNOSUPPORT) {
            bc_args_error(CMD,
                          "--can %s: SocketCAN is not available on this machine: the kernel "
                          "has no CAN support (socket(PF_CAN): %s)",
                          a->can_iface, strerror(-rc));
            return -1;
        } else if (rc < 0) {
            bc_args_error(CMD, "--can %s: cannot open the SocketCAN interface: %s", a->can_iface,
                          rc == -ENODEV ? "no such CAN interface" : strerror(-rc));
            return -1;
        }
        r->can_open = 1;
    }
    if (!a->dds)
        return 0;
    if (bc_dbc_read(a->dbc_path, db, err, sizeof err) < 0) {
        bc_args_error(CMD, "%s", err);
        return -1;
    }
    if (bc_bcframes_init(&r->bf, db, err, sizeof err) < 0) {
        bc_args_error(CMD, "%s: %s", a->dbc_path, err);
        return -1;
    }
    bc_dds_config c;
    bc_dds_config_default(&c);
    c.train_id = a->train_id;
    c.domain_id = (int)a->domain;
    c.readers = 0;
    c.writers = BC_DDS_BIT(BC_DDS_SPEED_POSITION) | BC_DDS_BIT(BC_DDS_BRAKE_PIPE);
    if (bc_args_dds_security(CMD, a->security, &c) < 0)
        return -1;
    int rc = bc_dds_open(&r->dds, &c);
    if (rc < 0) {
        bc_args_error(CMD,
                      "--dds: domain %d: cannot create the participant (%s); check "
                      "CYCLONEDDS_URI",
                      c.domain_id, strerror(-rc));
        return -1;
    }
    r->dds_open = 1;
    if (bc_dds_wait_matched(&r->dds, BC_DDS_SPEED_POSITION, 1, DDS_MATCH_TIMEOUT_NS) < 0) {
        bc_args_error(CMD, "--dds: no reader of %s for train '%s' on domain %d within 30 s",
                      bc_dds_topic_name(BC_DDS_SPEED_POSITION), a->train_id, c.domain_id);
        return -1;
    }
    return 0;
}

/* The log port, paced by clk at the rate. Returns 0 or -1 (error printed). */
static int open_log(const replay_args *a, replay *r, struct bc_clock *clk)
{
    struct bc_canport_opts o;
    memset(&o, 0, sizeof o);
    o.speed = a->fast ? 1.0 : a->rate;
    int rc = bc_canport_open_log(&r->log, a->log_path, &o, clk);
    if (rc < 0) {
        bc_args_error(CMD, "--replay: cannot read '%s': %s", a->log_path, strerror(-rc));
        return -1;
    }
    return 0;
}

/* Every frame of the log at its time. Returns 0 or -1 (error printed). */
static int run(const replay_args *a, replay *r)
{
    int rc;
    for (;;) {
        bc_can_frame f;
        rc = bc_canport_read(&r->log, -1, &f, NULL);
        if (rc == -ENODATA)
            return 0;
        if (rc < 0) {
            bc_args_error(CMD, "--replay: error reading '%s': %s", a->log_path, strerror(-rc));
            return -1;
        }
        if (r->frames++ == 0)
            r->first_us = f.t_us;
        r->last_us = f.t_us;
        if (r->can_open) {
            if (!f.is_fd && bc_canport_write(&r->can, &f) == 0)
                r->can_sent++;
            else
                r->can_failed++;
        }
        if (r->dds_open && (rc = publish_frame(r, &f)) < 0) {
            bc_args_error(CMD, "--dds: write failed (%s)", strerror(-rc));
            return -1;
        }
    }
}

static int print_summary(const replay_args *a, const replay *r, double elapsed_s)
{
    const struct bc_canport_counters *c = bc_canport_counters(&r->log);
    json_t *o = json_object();
    json_object_set_new(o, "format", json_string("brakecurve-replay/1"));
    json_object_set_new(o, "log", json_string(a->log_path));
    json_object_set_new(o, "rate", a->fast ? json_null() : json_real(a->rate));
    json_object_set_new(o, "as_fast_as_possible", json_boolean(a->fast));
    json_object_set_new(o, "frames", json_integer((json_int_t)r->frames));
    json_object_set_new(o, "rejected_lines", json_integer((json_int_t)c->rx_log_rejected));
    json_object_set_new(o, "error_frames", json_integer((json_int_t)c->err_frames));
    json_object_set_new(o, "log_duration_s",
                        json_real(r->frames ? (double)(r->last_us - r->first_us) * 1e-6 : 0.0));
    json_object_set_new(o, "duration_s", json_real(elapsed_s));
    if (a->dds) {
        json_t *d = json_object();
        json_object_set_new(d, "train_id", json_string(a->train_id));
        json_object_set_new(d, "domain", json_integer((json_int_t)a->domain));
        json_object_set_new(d, "speed_position", json_integer((json_int_t)r->n_sp));
        json_object_set_new(d, "brake_pipe", json_integer((json_int_t)r->n_bp));
        json_object_set_new(d, "crc_errors", json_integer((json_int_t)r->crc_errors));
        json_object_set_new(d, "other_frames", json_integer((json_int_t)r->other_frames));
        json_object_set_new(o, "dds", d);
    } else {
        json_object_set_new(o, "dds", json_null());
    }
    if (a->can_iface) {
        json_t *k = json_object();
        json_object_set_new(k, "interface", json_string(a->can_iface));
        json_object_set_new(k, "sent", json_integer((json_int_t)r->can_sent));
        json_object_set_new(k, "failed", json_integer((json_int_t)r->can_failed));
        json_object_set_new(o, "can", k);
    } else {
        json_object_set_new(o, "can", json_null());
    }
    return bc_feed_print_json(o);
}

int bc_feed_print_json(json_t *o)
{
    char *text = json_dumps(o, JSON_INDENT(2) | JSON_PRESERVE_ORDER | JSON_REAL_PRECISION(10));
    json_decref(o);
    if (!text)
        return -ENOMEM;
    puts(text);
    free(text);
    return 0;
}

int bc_feed_replay(int argc, char **argv)
{
    replay_args a = {NULL, NULL, NULL, "demo", NULL, 1.0, 0, 0, 0};
    int rc = bc_args_parse(&spec, argc, argv, &a);
    if (rc != BC_ARGS_CONTINUE)
        return rc;
    int exit_code = BC_EXIT_FAILURE;
    replay *r = calloc(1, sizeof *r);
    bc_dbc *db = malloc(sizeof *db);
    if (!r || !db) {
        bc_args_error(CMD, "out of memory");
        goto out;
    }
    struct bc_clock clk, real;
    bc_clock_init_monotonic(&real);
    if (a.fast)
        bc_clock_init_simulated(&clk, 0, 0);
    else
        bc_clock_init_monotonic(&clk);
    if (open_log(&a, r, &clk) < 0 || open_outputs(&a, r, db) < 0)
        goto out;
    int64_t t0 = bc_clock_now_ns(&real);
    if (run(&a, r) < 0)
        goto out;
    if (r->dds_open) {
        /* best effort: nothing to acknowledge; leave the last sample a
         * moment for a reader that is one cycle behind */
        struct timespec ts = {0, 200000000};
        nanosleep(&ts, NULL);
    }
    if (print_summary(&a, r, (double)(bc_clock_now_ns(&real) - t0) * 1e-9) < 0) {
        bc_args_error(CMD, "out of memory");
        goto out;
    }
    if (bc_stdout_finish(CMD) < 0)
        goto out;
    exit_code = BC_EXIT_OK;
out:
    if (r) {
        bc_canport_close(&r->log);
        bc_canport_close(&r->can);
        if (r->dds_open)
            bc_dds_close(&r->dds);
    }
    free(r);
    free(db);
    return exit_code;
}
