/* bcurve feed: turn a measured run (docs/formats.md section 1, e.g. the --trace of
 * `bcurve stop`) into a candump -l log (docs/formats.md section 2) of the
 * project's CAN feeds, encoded through a DBC by lib/io/bcframes.h, so that
 * the daemon can be driven by a recorded or simulated stop (canplayer, or
 * brakecurved's candump-log CAN port), and/or publish the same values in
 * real time as the daemon's DDS input topics (SpeedPosition, BrakePipe;
 * lib/ddsio/dds.h).
 *
 * The time line is lib/io/timeline.h (the help text is the user's
 * documentation of it): frame k is at tau_k = k * period after
 * --start-epoch-s. Everything is computed from integer microseconds so that
 * the log does not depend on accumulated rounding. */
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
#include "feed_replay.h"
#include "io/bcframes.h"
#include "io/candump.h"
#include "io/dbc.h"
#include "io/measured_csv.h"
#include "io/timeline.h"

#define CMD "feed"
#define DIRECTION_FORWARD 1

typedef struct feed_args {
    const char *run_path, *dbc_path, *out_path, *iface, *train_id, *security;
    double start_epoch_s, period_ms, start_m, cruise_s, over_m, under_m, speed;
    int have_over, have_under, domain, dds;
} feed_args;

static int opt_iface(const char *cmd, const char *option, const char *val, void *args)
{
    size_t n = strlen(val);
    int bad = n == 0 || n >= BC_CAN_IFNAME_MAX;
    for (size_t i = 0; i < n && !bad; i++)
        bad = (unsigned char)val[i] <= ' ' || (unsigned char)val[i] == 0x7F;
    if (bad) {
        bc_args_error(cmd, "%s: '%s' is not 1..15 characters without white space", option, val);
        return -1;
    }
    ((feed_args *)args)->iface = val;
    return 0;
}

static int opt_run(const char *cmd, const char *arg, void *args)
{
    feed_args *a = args;
    if (a->run_path) {
        bc_args_error(cmd, "one run only: '%s' after '%s'", arg, a->run_path);
        return -1;
    }
    a->run_path = arg;
    return 0;
}

#define F(field) offsetof(feed_args, field)
static const bc_opt opts[] = {
    {"RUN.csv", NULL, BC_OPT_DOC, 0, 0, 0, 0, BC_OPT_LISTED_REQUIRED, NULL, NULL,
     "the measured run"},
    {"--dbc", NULL, BC_OPT_IN, F(dbc_path), 0, 0, 0, BC_OPT_LISTED_REQUIRED, NULL, "FILE",
     "the CAN database: messages BC_Odometry, BC_Position,\nBC_Brake with counter and crc\n"
     "(sim-feeds/can/README.md)"},
    {"--out", NULL, BC_OPT_OUT, F(out_path), 0, 0, 0, BC_OPT_LISTED_REQUIRED, NULL, "FILE",
     "the candump log to write ('-': standard output)"},
    {"--dds", NULL, BC_OPT_FLAG, F(dds), 0, 0, 0, BC_OPT_LISTED_REQUIRED, NULL, NULL,
     "or: publish over DDS instead (or as well, with --out)"},
    {"--interface", NULL, BC_OPT_FN, 0, 0, 0, 0, 0, opt_iface, "NAME",
     "interface name in the log, 1..15 characters without\nwhite space (default can0)"},
    {"--start-epoch-s", NULL, BC_OPT_NUM, F(start_epoch_s), 0, 0.0, 9999999999.0, 0, NULL, "T",
     "time of the first frame, s since the Unix epoch,\n0..9999999999, microseconds kept (default "
     "1700000000)"},
    {"--period-ms", NULL, BC_OPT_NUM, F(period_ms), 0, 1.0, 1000.0, 0, NULL, "P",
     "frame period, 1..1000 ms, whole microseconds\n(default 20)"},
    {"--start-m", NULL, BC_OPT_NUM, F(start_m), 0, -1e9, 1e9, 0, NULL, "X",
     "front position of the first frame, m (default 0)"},
    {"--cruise-s", NULL, BC_OPT_NUM, F(cruise_s), 0, 0.0, 3600.0, 0, NULL, "S",
     "seconds at constant speed v0 before the run, 0..3600\n(default 0)"},
    {"--over-m", NULL, BC_OPT_NUM, F(over_m), 0, 0.0, 10000.0, 0, NULL, "O",
     "constant confidence_over_m, 0..10000 m"},
    {"--under-m", NULL, BC_OPT_NUM, F(under_m), 0, 0.0, 10000.0, 0, NULL, "U",
     "constant confidence_under_m, 0..10000 m"},
    BC_OPT_ROW_TRAIN_ID(
        feed_args, train_id, 0,
        "with --dds: the train id of the samples, 1..31\ncharacters (default demo)"),
    BC_OPT_ROW_DOMAIN(feed_args, domain, 0, "with --dds: DDS domain id 0..230 (default 0)"),
    BC_OPT_ROW_RATE(feed_args, speed,
                    "with --dds: publish X times faster than real time,\n0.01..1000 (default 1)"),
    BC_OPT_ROW_SECURITY(feed_args, security,
                        "with --dds: DDS Security with the identity bundle DIR\n(a sensor "
                        "gateway's: docs/security.md)"),
};
#undef F

static int check_args(const bc_cmd_spec *spec, void *args, unsigned long long given)
{
    const char *cmd = spec->name;
    feed_args *a = args;
    a->have_over = bc_args_given(spec, given, "--over-m");
    a->have_under = bc_args_given(spec, given, "--under-m");
    if (!a->run_path || (!a->out_path && !a->dds) || (a->out_path && !a->dbc_path)) {
        bc_args_error(cmd, "RUN.csv and --dbc with --out, or --dds, are required (try 'bcurve "
                           "feed --help')");
        return -1;
    }
    if (a->out_path && a->dds && strcmp(a->out_path, "-") == 0) {
        bc_args_error(cmd, "--dds with --out '-': write the log to a file");
        return -1;
    }
    return 0;
}

static const bc_cmd_spec spec = {
    CMD,
    "usage: bcurve feed RUN.csv --dbc FILE.dbc --out OUT.candump [OPTIONS]\n"
    "       bcurve feed RUN.csv --dds [--train-id ID] [--domain N] [--rate X]\n"
    "                         [--security DIR] [OPTIONS]\n"
    "       bcurve feed --replay LOG ... (see 'bcurve feed --replay LOG --help')\n",
    "Turn a measured run (measured-run CSV v1, docs/formats.md section 1;\n"
    "e.g. the --trace of 'bcurve stop') into a candump -l log (docs/formats.md\n"
    "section 2) of the project's CAN feeds, encoded through the DBC\n"
    "(sim-feeds/can/brakecurve.dbc, or a DBC with the same message and signal\n"
    "names): every period one BC_Odometry, one BC_Position and one BC_Brake frame,\n"
    "in that order and with the same timestamp, each with its rolling counter (+1\n"
    "per frame, modulo 16) and its CRC, status valid. Every message is sent every\n"
    "period (the DBC's GenMsgCycleTime attributes are not followed).\n"
    "\n"
    "Signals at each period time, interpolated linearly between the rows that\n"
    "measured them (empty cells are skipped; before the first and after the last\n"
    "measured row the value is held):\n"
    "  speed_mps           v_mps\n"
    "  acceleration_mps2   a_mps2, else the slope of v_mps between its rows\n"
    "  front_position_m    start_m + v0 * cruise_s + (s_m(t) - s_m(t0)); without\n"
    "                      s_m, the integral of the interpolated v_mps\n"
    "  confidence_over_m   --over-m, else 1 m + 1 % of the distance travelled since\n"
    "                      the first frame; confidence_under_m likewise (--under-m)\n"
    "  brake_pipe_kpa      100 * p_bp_bar, else 500 (5 bar, brake released)\n"
    "  brake_cylinder_kpa  100 * p_bc_bar, else 0\n"
    "  emergency           emergency of the last row at or before t (not\n"
    "                      interpolated), else 0\n"
    "  direction 1 (forward), slip_slide 0. t0 is the run's first row, v0 its\n"
    "  speed; brake_demand and unknown columns have no signal and are ignored.\n"
    "\n"
    "Time line: the first frame is at --start-epoch-s. With --cruise-s S the log\n"
    "begins with S seconds at constant speed v0 (acceleration 0, brake pipe 500\n"
    "kPa, cylinder 0, no emergency) starting at start_m, so that the run's first\n"
    "row is at start_m + v0 * S and at start-epoch + S: a row at run time t is at\n"
    "start-epoch + S + (t - t0). After the last row its state is repeated for 2 s\n"
    "with acceleration 0, so that a stopped train stays visible. Timestamps have\n"
    "microseconds. Values outside a signal's range in the DBC are saturated to it\n"
    "and counted (one warning on stderr).\n",
    opts,
    sizeof opts / sizeof opts[0],
    opt_run,
    check_args,
    "DDS (--dds; docs/dds.md, docs/daemon.md \"Inputs\"): every period one\n"
    "SpeedPosition sample (v_mps = speed_mps, a_mps2 = acceleration_mps2,\n"
    "d_est_front_m = front_position_m, d_max/d_min_safe_front_m = front +\n"
    "confidence_over_m / front - confidence_under_m, quality valid, flag\n"
    "simulated, counter +1 per sample) and one BrakePipe sample (p_kpa =\n"
    "brake_pipe_kpa), the same values as the log's frames, at the period times\n"
    "divided by --rate after the first daemon (a reader of SpeedPosition) has\n"
    "matched, waiting at most 30 s for it. The network comes from CYCLONEDDS_URI.\n"
    "\n"
    "Prints one JSON object (format brakecurve-feed/1: frames, periods,\n"
    "first_frame_us, run_start_us, last_frame_us, saturated_frames, dds, ...),\n"
    "unless --out is '-'. Columns the format does not define are named once on\n"
    "stderr.\n"
    "\n"
    "Exit codes: 0 log written / samples published, 1 the run or the DBC\n"
    "unreadable or malformed (the message names file:line), the run empty or too\n"
    "long, the log not writable, or DDS failed (no reader within 30 s, a write\n"
    "error), 2 wrong arguments.\n"
    "\n"
    "An existing candump log is paced onto DDS or SocketCAN by 'bcurve feed --replay\n"
    "LOG' (see 'bcurve feed --replay LOG --help').\n",
};

/* RUN.csv and (--out with --dbc, or --dds). */

static void args_default(feed_args *a)
{
    memset(a, 0, sizeof *a);
    a->iface = "can0";
    a->start_epoch_s = 1700000000.0;
    a->period_ms = 20.0;
    a->train_id = "demo";
    a->speed = 1.0;
}

typedef struct writer {
    FILE *out;
    const char *iface;
    uint64_t frames, saturated;
    double first_saturated_tau, first_nan_tau;
} writer;

/* Encode-result rc of a frame at tau, then write it. */
static int emit(writer *w, bc_can_frame *fr, int rc, int64_t t_us, double tau)
{
    char line[BC_CANDUMP_LINE_MAX + 1];
    if (rc == -ERANGE) {
        if (w->saturated++ == 0)
            w->first_saturated_tau = tau;
    } else if (rc < 0) {
        w->first_nan_tau = tau;
        return -EDOM; /* NaN: only from overflowing values in the run */
    }
    fr->t_us = t_us;
    snprintf(fr->iface, sizeof fr->iface, "%s", w->iface);
    fr->dir = 0;
    int n = bc_candump_format_line(fr, line, sizeof line);
    if (n < 0)
        return n;
    line[n] = '\n';
    if (fwrite(line, 1, (size_t)n + 1, w->out) != (size_t)n + 1)
        return -EIO;
    w->frames++;
    return 0;
}

static int write_log(const bc_bcframes *bf, bc_timeline *f, writer *w, int64_t first_us,
                     int64_t period_us, uint64_t periods)
{
    bc_can_frame fr;
    memset(&fr, 0, sizeof fr);
    for (uint64_t k = 0; k < periods; k++) {
        int64_t tau_us = (int64_t)k * period_us;
        double tau = (double)tau_us * 1e-6;
        int64_t t_us = first_us + tau_us;
        uint8_t counter = (uint8_t)(k % BC_FRAMES_COUNTER_MOD);
        bc_timeline_signals s = bc_timeline_at(f, tau);
        bc_odometry_frame odo = {s.v_mps, s.a_mps2, BC_FEED_VALID, DIRECTION_FORWARD, 0, counter};
        bc_position_frame pos = {s.front_m, s.over_m, s.under_m, BC_FEED_VALID, counter};
        bc_brake_frame brk = {s.bp_kpa, s.bc_kpa, s.emergency, BC_FEED_VALID, counter};
        int rc = emit(w, &fr, bc_bcframes_encode_odometry(bf, &odo, &fr), t_us, tau);
        if (rc == 0)
            rc = emit(w, &fr, bc_bcframes_encode_position(bf, &pos, &fr), t_us, tau);
        if (rc == 0)
            rc = emit(w, &fr, bc_bcframes_encode_brake(bf, &brk, &fr), t_us, tau);
        if (rc < 0)
            return rc;
    }
    return 0;
}

static int64_t clock_ns(clockid_t id)
{
    struct timespec ts;
    clock_gettime(id, &ts);
    return (int64_t)ts.tv_sec * 1000000000 + ts.tv_nsec;
}

static void sleep_until_ns(int64_t t_ns)
{
    struct timespec ts = {(time_t)(t_ns / 1000000000), (long)(t_ns % 1000000000)};
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, NULL) == EINTR)
        ;
}

#define DDS_MATCH_TIMEOUT_NS INT64_C(30000000000)

/* Publish every period's values (bc_timeline_at, as in the log) as SpeedPosition
 * and BrakePipe samples at tau / speed after a reader has matched. Returns
 * 0 or -1 (error printed). */
static int publish_dds(const feed_args *a, bc_timeline *f, int64_t period_us, uint64_t periods,
                       uint64_t *ret_samples)
{
    static bc_dds dds;
    bc_dds_config c;
    bc_dds_config_default(&c);
    c.train_id = a->train_id;
    c.domain_id = (int)a->domain;
    c.readers = 0;
    c.writers = BC_DDS_BIT(BC_DDS_SPEED_POSITION) | BC_DDS_BIT(BC_DDS_BRAKE_PIPE);
    if (bc_args_dds_security(CMD, a->security, &c) < 0)
        return -1;
    int rc = bc_dds_open(&dds, &c);
    if (rc < 0) {
        bc_args_error(CMD,
                      "--dds: domain %d: cannot create the participant (%s); check "
                      "CYCLONEDDS_URI%s",
                      c.domain_id, strerror(-rc),
                      rc == -EACCES ? " and the --security documents (Cyclone's message above)"
                                    : "");
        return -1;
    }
    rc = bc_dds_wait_matched(&dds, BC_DDS_SPEED_POSITION, 1, DDS_MATCH_TIMEOUT_NS);
    if (rc < 0) {
        bc_args_error(CMD, "--dds: no reader of %s for train '%s' on domain %d within 30 s",
                      bc_dds_topic_name(BC_DDS_SPEED_POSITION), a->train_id, c.domain_id);
        bc_dds_close(&dds);
        return -1;
    }
    bc_timeline_rewind(f);
    brakecurve_SpeedPosition sp;
    brakecurve_BrakePipe bp;
    const int64_t start_ns = clock_ns(CLOCK_MONOTONIC);
    for (uint64_t k = 0; k < periods && rc == 0; k++) {
        int64_t tau_us = (int64_t)k * period_us;
        bc_timeline_signals s = bc_timeline_at(f, (double)tau_us * 1e-6);
        sleep_until_ns(start_ns + llround((double)tau_us * 1e3 / a->speed));
        int64_t now = clock_ns(CLOCK_REALTIME);
        bc_dds_sample_init(&dds, BC_DDS_SPEED_POSITION, &sp);
        sp.source_time_ns = now;
        sp.counter = (uint32_t)k;
        sp.d_est_front_m = s.front_m;
        sp.d_min_safe_front_m = s.front_m - s.under_m;
        sp.d_max_safe_front_m = s.front_m + s.over_m;
        sp.v_mps = s.v_mps;
        sp.a_mps2 = s.a_mps2;
        sp.quality = brakecurve_QUALITY_VALID;
        sp.flags =
            brakecurve_SP_FLAG_SIMULATED | (s.v_mps == 0.0 ? brakecurve_SP_FLAG_STANDSTILL : 0);
        bc_dds_sample_init(&dds, BC_DDS_BRAKE_PIPE, &bp);
        bp.source_time_ns = now;
        bp.counter = (uint32_t)k;
        bp.p_kpa = s.bp_kpa;
        rc = bc_dds_write_speed_position(&dds, &sp);
        if (rc == 0)
            rc = bc_dds_write_brake_pipe(&dds, &bp);
        if (rc == 0)
            *ret_samples += 2;
    }
    bc_dds_close(&dds);
    if (rc < 0) {
        bc_args_error(CMD, "--dds: write failed (%s)", strerror(-rc));
        return -1;
    }
    return 0;
}

static void report_unknown(const feed_args *a, const bc_measured_run *run)
{
    if (run->n_unknown == 0)
        return;
    fprintf(stderr, "bcurve %s: %s: ignoring %zu column%s not in measured run v1:", CMD,
            a->run_path, run->n_unknown, run->n_unknown > 1 ? "s" : "");
    for (size_t i = 0; i < run->n_unknown; i++)
        fprintf(stderr, "%s %s", i ? "," : "", run->unknown[i]);
    fputc('\n', stderr);
}

static int print_summary(const feed_args *a, const bc_measured_run *run, const writer *w,
                         uint64_t periods, int64_t first_us, int64_t period_us,
                         uint64_t dds_samples)
{
    json_t *o = json_object();
    json_object_set_new(o, "format", json_string("brakecurve-feed/1"));
    json_object_set_new(o, "run", json_string(a->run_path));
    json_object_set_new(o, "dbc", a->dbc_path ? json_string(a->dbc_path) : json_null());
    json_object_set_new(o, "out", a->out_path ? json_string(a->out_path) : json_null());
    json_object_set_new(o, "interface", json_string(a->iface));
    json_object_set_new(o, "rows", json_integer((json_int_t)run->n_rows));
    json_object_set_new(o, "periods", json_integer((json_int_t)periods));
    json_object_set_new(o, "frames", json_integer((json_int_t)w->frames));
    json_object_set_new(o, "period_us", json_integer(period_us));
    json_object_set_new(o, "first_frame_us", json_integer(first_us));
    json_object_set_new(o, "run_start_us", json_integer(first_us + llround(a->cruise_s * 1e6)));
    json_object_set_new(o, "last_frame_us",
                        json_integer(first_us + (json_int_t)(periods - 1) * period_us));
    json_object_set_new(o, "start_m", json_real(a->start_m));
    json_object_set_new(o, "cruise_s", json_real(a->cruise_s));
    json_object_set_new(o, "saturated_frames", json_integer((json_int_t)w->saturated));
    if (a->dds) {
        json_t *d = json_object();
        json_object_set_new(d, "train_id", json_string(a->train_id));
        json_object_set_new(d, "domain", json_integer((json_int_t)a->domain));
        json_object_set_new(d, "speed", json_real(a->speed));
        json_object_set_new(d, "samples", json_integer((json_int_t)dds_samples));
        json_object_set_new(o, "dds", d);
    } else {
        json_object_set_new(o, "dds", json_null());
    }
    return bc_feed_print_json(o);
}

/* The candump log of --out ('-': standard output). Returns 0 or -1 (error
 * printed; a partial log is never left in place, and nothing is removed
 * that this command did not create: bc_out). */
static int write_candump(const feed_args *a, const bc_bcframes *bf, bc_timeline *f, writer *w,
                         int64_t first_us, int64_t period_us, uint64_t periods)
{
    bc_out out;
    if (bc_out_open(&out, CMD, "--out", a->out_path) < 0)
        return -1;
    w->out = out.f;
    int rc = write_log(bf, f, w, first_us, period_us, periods);
    if (rc == -EDOM) {
        bc_out_abort(&out);
        bc_args_error(CMD,
                      "%s: a signal is not a number in the period at %g s (values so "
                      "large that they overflow?)",
                      a->run_path, w->first_nan_tau);
        return -1;
    } else if (rc < 0 && !ferror(out.f)) {
        bc_out_abort(&out);
        bc_args_error(CMD, "--out: error writing '%s': %s", a->out_path, strerror(-rc));
        return -1;
    }
    if (bc_out_close(&out, CMD, "--out") < 0) /* a write error: names the stream's error */
        return -1;
    if (w->saturated > 0)
        fprintf(stderr,
                "bcurve %s: warning: %llu frames had values outside the DBC's signal ranges, "
                "saturated (the first %g s after the first frame)\n",
                CMD, (unsigned long long)w->saturated, w->first_saturated_tau);
    return 0;
}

int bc_cmd_feed(int argc, char **argv)
{
    if (bc_feed_is_replay(argc, argv))
        return bc_feed_replay(argc, argv); /* an existing log (feed_replay.c) */
    feed_args a;
    args_default(&a);
    int rc = bc_args_parse(&spec, argc, argv, &a);
    if (rc != BC_ARGS_CONTINUE)
        return rc;

    int exit_code = BC_EXIT_FAILURE;
    char err[BC_MEASURED_ERR_MAX];
    bc_measured_run run;
    bc_timeline f;
    memset(&run, 0, sizeof run);
    memset(&f, 0, sizeof f);
    int to_stdout = a.out_path && strcmp(a.out_path, "-") == 0;
    uint64_t dds_samples = 0;
    bc_dbc *db = malloc(sizeof *db);
    if (!db) {
        bc_args_error(CMD, "out of memory");
        return BC_EXIT_FAILURE;
    }
    bc_bcframes bf;
    memset(&bf, 0, sizeof bf);
    if (a.dbc_path && bc_dbc_read(a.dbc_path, db, err, sizeof err) < 0) {
        bc_args_error(CMD, "%s", err); /* "FILE:LINE: reason" */
        goto out;
    }
    if (a.dbc_path && bc_bcframes_init(&bf, db, err, sizeof err) < 0) {
        bc_args_error(CMD, "%s: %s", a.dbc_path, err);
        goto out;
    }
    if (bc_measured_run_read(a.run_path, &run, err, sizeof err) < 0) {
        bc_args_error(CMD, "%s", err);
        goto out;
    }
    report_unknown(&a, &run);
    if (run.n_rows == 0) {
        bc_args_error(CMD, "%s: no data rows after the header on line %zu", a.run_path,
                      run.header_line);
        goto out;
    }
    double duration_s = bc_timeline_duration_s(&run, a.cruise_s);
    if (!(duration_s <= BC_TIMELINE_MAX_DURATION_S)) {
        bc_args_error(CMD, "%s: the feed would last %g s (cruise + run + %g s), more than %g s",
                      a.run_path, duration_s, BC_TIMELINE_HOLD_S, BC_TIMELINE_MAX_DURATION_S);
        goto out;
    }
    const bc_timeline_config tc = {a.start_m,    a.cruise_s, a.have_over,
                                   a.have_under, a.over_m,   a.under_m};
    rc = bc_timeline_init(&f, &run, &tc);
    if (rc == -ENODATA) {
        bc_args_error(CMD, "%s: no row has a speed (v_mps is empty in all %zu rows)", a.run_path,
                      run.n_rows);
        goto out;
    } else if (rc < 0) {
        bc_args_error(CMD, "out of memory");
        goto out;
    }
    int64_t first_us = llround(a.start_epoch_s * 1e6);
    int64_t period_us = llround(a.period_ms * 1e3);
    uint64_t periods = bc_timeline_periods(duration_s, period_us);
    writer w = {NULL, a.iface, 0, 0, 0.0, 0.0};
    if (a.out_path && write_candump(&a, &bf, &f, &w, first_us, period_us, periods) < 0)
        goto out;
    if (a.dds && publish_dds(&a, &f, period_us, periods, &dds_samples) < 0)
        goto out;
    if (!to_stdout && print_summary(&a, &run, &w, periods, first_us, period_us, dds_samples) < 0) {
        bc_args_error(CMD, "out of memory");
        goto out;
    }
    if (!to_stdout && bc_stdout_finish(CMD) < 0)
        goto out;
    exit_code = BC_EXIT_OK;
out:
    bc_timeline_free(&f);
    bc_measured_run_free(&run);
    free(db);
    return exit_code;
}
