/* brakecurved: start-up and shutdown (docs/daemon.md). */
#include <errno.h>
#include <inttypes.h>
#include <inttypes.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "daemon.h"
#include "ddsio/dds.h"
#include "montecarlo/train_model.h"
#include "io/scenario.h"
#include "io/train_file.h"
#include "platform/notify.h"
#include "platform/rt.h"

#define EXIT_USAGE 2

static const char help[] =
    "usage: brakecurved --config FILE [OPTIONS]\n"
    "\n"
    "The brakecurve onboard supervision daemon: reads odometry and brake-pipe\n"
    "pressure from CAN (SocketCAN or a candump log, decoded by a DBC) or DDS\n"
    "(inputs.dds: SpeedPosition, BrakePipe, TrainData, MovementAuthority), computes\n"
    "the braking curves and supervision limits of the targets ahead every cycle\n"
    "(SUBSET-026 3.13) and publishes them over DDS (docs/daemon.md, docs/dds.md).\n"
    "\n"
    "options:\n"
    "  --config FILE            configuration (brakecurve-daemon/1, docs/daemon.md)\n"
    "  --replay LOG             take the CAN input from this candump log instead\n"
    "  --as-fast-as-possible    with --replay: run on a simulated clock, no waiting\n"
    "  --record OUT.jsonl       append every published sample as one JSON line\n"
    "  --cycles N               stop after N cycles (N >= 1)\n"
    "  --no-dds                 do not publish over DDS\n"
    "  --state FILE             the state kept across restarts (restart.state_file)\n"
    "  --acknowledge-trip       the driver acknowledges a train trip latched before\n"
    "                           this start (it ends at standstill)\n"
    "  --help, --version\n"
    "\n"
    "After a start the emergency brake is commanded until the train is at\n"
    "standstill and a fresh movement authority is there (docs/daemon.md,\n"
    "\"Restart on the safe side\").\n"
    "\n"
    "Exit codes: 0 stopped normally, 1 start-up failed or the input is not\n"
    "usable, 2 wrong arguments.\n";

typedef struct args {
    const char *config, *replay, *record, *state;
    bool fast, no_dds, acknowledge_trip;
    uint64_t cycles;
} args;

static int parse_args(int argc, char **argv, args *a)
{
    memset(a, 0, sizeof *a);
    for (int i = 1; i < argc; i++) {
        const char *o = argv[i];
        bool has_value = i + 1 < argc;
        if (strcmp(o, "--help") == 0) {
            fputs(help, stdout);
            return 1;
        } else if (strcmp(o, "--version") == 0) {
            printf("brakecurved %s\n", BC_VERSION);
            return 1;
        } else if (strcmp(o, "--as-fast-as-possible") == 0) {
            a->fast = true;
        } else if (strcmp(o, "--no-dds") == 0) {
            a->no_dds = true;
        } else if (strcmp(o, "--acknowledge-trip") == 0) {
            a->acknowledge_trip = true;
        } else if ((strcmp(o, "--config") == 0 || strcmp(o, "--replay") == 0 ||
                    strcmp(o, "--record") == 0 || strcmp(o, "--cycles") == 0 ||
                    strcmp(o, "--state") == 0) &&
                   !has_value) {
            fprintf(stderr, "brakecurved: %s needs a value\n", o);
            return -1;
        } else if (strcmp(o, "--config") == 0) {
            a->config = argv[++i];
        } else if (strcmp(o, "--replay") == 0) {
            a->replay = argv[++i];
        } else if (strcmp(o, "--record") == 0) {
            a->record = argv[++i];
        } else if (strcmp(o, "--state") == 0) {
            a->state = argv[++i];
        } else if (strcmp(o, "--cycles") == 0) {
            char *end = NULL;
            errno = 0;
            const char *v = argv[++i];
            /* strtoull takes "-5" as 2^64 - 5: digits only */
            unsigned long long n = (*v >= '0' && *v <= '9') ? strtoull(v, &end, 10) : 0;
            if (n == 0 || *end || errno) {
                fprintf(stderr, "brakecurved: --cycles: '%s' is not a positive integer\n", argv[i]);
                return -1;
            }
            a->cycles = n;
        } else {
            fprintf(stderr, "brakecurved: unknown argument '%s' (try --help)\n", o);
            return -1;
        }
    }
    if (!a->config) {
        fprintf(stderr, "brakecurved: --config is required (try --help)\n");
        return -1;
    }
    if (a->fast && !a->replay) {
        fprintf(stderr, "brakecurved: --as-fast-as-possible needs --replay\n");
        return -1;
    }
    return 0;
}

/* systemd's start-up timeout granted to the train file's derivation */
#define DERIVE_TIMEOUT_US 300000000u

/* The train file's physics-derived gamma model replaces the scenario's
 * braking description (docs/gamma-physics.md, lib/montecarlo/train_model.h), at
 * the configured level or M_NVEBCL. The derivation's seed is fixed: the
 * daemon is deterministic. */
static int apply_train_file(const char *config_path, const bc_daemon_config *cfg, bc_scenario *sc,
                            bc_train_models *m)
{
    char err[512], level_name[BC_DAEMON_PATH_MAX + 64];
    bc_train *t = malloc(sizeof *t);
    bc_gamma_train_model *g = malloc(sizeof *g);
    int rc = -ENOMEM;
    if (!t || !g) {
        fprintf(stderr, "brakecurved: %s: out of memory\n", cfg->train_file_path);
        goto out;
    }
    rc = bc_train_file_read(cfg->train_file_path, NULL, 0, t, err, sizeof err);
    if (rc < 0) {
        fprintf(stderr, "brakecurved: %s\n", err);
        goto out;
    }
    const bool configured = !isnan(cfg->confidence_level_pct);
    if (configured)
        snprintf(level_name, sizeof level_name, "%s: train.confidence_level_pct", config_path);
    else
        snprintf(level_name, sizeof level_name, "%s: national_values.M_NVEBCL", cfg->scenario_path);
    const bc_gamma_train_model_names names = {cfg->train_file_path, cfg->scenario_path, level_name};
    /* seconds of simulated stops (more with brake failures to stratify,
     * docs/margins.md): systemd's start timeout is extended for them */
    char status[BC_NOTIFY_STATUS_MAX + 1];
    snprintf(status, sizeof status, "deriving the braking model of %.200s", cfg->train_file_path);
    if (bc_notify_extend_timeout(DERIVE_TIMEOUT_US, status) == -EINVAL)
        bc_notify_extend_timeout(DERIVE_TIMEOUT_US, NULL); /* a path with a newline */
    rc = bc_gamma_train_model_replace(t,
                                      configured ? cfg->confidence_level_pct : sc->nv.m_nvebcl_pct,
                                      &names, &sc->train, g, err, sizeof err);
    if (rc < 0) {
        fprintf(stderr, "brakecurved: %s\n", err);
        goto out;
    }
    /* the consist TrainData must agree with to select this model */
    const char *base = strrchr(cfg->train_file_path, '/');
    snprintf(m->file_name, sizeof m->file_name, "%.63s", base ? base + 1 : cfg->train_file_path);
    m->file_vehicles = t->n_vehicles;
    m->file_mass_kg = t->mass_kg;
    m->file_length_m = t->length_m;
out:
    free(t);
    free(g);
    return rc;
}

/* The state file: --state, else restart.state_file, else the folder systemd
 * gives (StateDirectory=), else none. */
static const char *state_path(const bc_daemon *d, const args *a, char *buf, size_t n)
{
    if (a->state)
        return a->state;
    if (d->cfg.state_path[0])
        return d->cfg.state_path;
    const char *dir = getenv("STATE_DIRECTORY");
    if (dir && dir[0] && !strchr(dir, ':')) {
        snprintf(buf, n, "%s/brakecurved.state", dir);
        return buf;
    }
    return NULL;
}

/* One line on stderr as the loop starts: what this run supervises with. */
static void print_start_line(const bc_daemon *d, const args *a)
{
    char inputs[1400] = "";
    size_t k = 0;
    if (d->can_open)
        k += (size_t)snprintf(inputs + k, sizeof inputs - k, "CAN %s%s (DBC %s)",
                              d->replay ? "log " : "SocketCAN ",
                              d->replay ? d->log_name : d->cfg.can_interface, d->cfg.dbc_path);
    if (d->cfg.dds_inputs && k < sizeof inputs)
        k += (size_t)snprintf(inputs + k, sizeof inputs - k, "%sDDS", k ? " + " : "");
    if (!k)
        snprintf(inputs, sizeof inputs, "none (the safe reaction until the end)");
    char dds[64];
    if (d->dds)
        snprintf(dds, sizeof dds, "domain %d", d->cfg.dds_domain);
    else
        snprintf(dds, sizeof dds, "off");
    const bc_restart *r = &d->rs;
    fprintf(stderr,
            "brakecurved %s: config %s, train %s, cycle %d ms, %s, inputs: %s, DDS: %s, "
            "state: %s%s%s, start: %s%s%s\n",
            BC_VERSION, a->config, d->train_id_json, d->cfg.cycle_ms,
            d->as_fast_as_possible ? "as fast as possible" : "real time", inputs, dds,
            bc_state_origin_name(r->origin), r->path[0] ? " " : "", r->path,
            r->active ? "EB until" : "supervising", r->need_standstill ? " standstill" : "",
            r->need_dds_ma ? (r->need_standstill ? " and a DDS MA" : " a DDS MA") : "");
}

/* One line on stderr at exit: what the run did. */
static void print_summary(const bc_daemon *d)
{
    char rej[1024];
    size_t k = 0;
    rej[0] = '\0';
    for (int i = 0; i < BC_INPUT_KINDS; i++)
        for (int r = 0; r < BC_REJECT_REASONS; r++)
            if (d->latch.stats[i].rejected[r] && k < sizeof rej)
                k += (size_t)snprintf(rej + k, sizeof rej - k, "%s%s %s %" PRIu64, k ? ", " : "",
                                      bc_dds_input_kind_name(i), bc_dds_reject_reason_name(r),
                                      d->latch.stats[i].rejected[r]);
    bc_cycle_summary cs;
    bc_cycle_stats_summarize(&d->cycle_stats, &cs);
    char times[128] = "cycle times not measured (as fast as possible)";
    if (!d->as_fast_as_possible)
        snprintf(times, sizeof times,
                 "cycle time median %" PRIu32 " us p99 %" PRIu32 " us (last %" PRIu32
                 " cycles) max %" PRIu32 " us",
                 cs.median_us, cs.p99_us, cs.n, d->cycle_stats.max_us_run);
    const bc_onboard_output *o = &d->last_out;
    char final[128] = "none (no cycle)";
    if (d->ob->cycle > 0)
        snprintf(final, sizeof final, "%s%s (safe reason %s)", bc_sup_status_name(o->status),
                 o->eb ? ", EB" : "", bc_safe_reason_name(o->safe_reason));
    fprintf(stderr,
            "brakecurved: stopped (%s) after %" PRIu64 " cycles, %" PRIu64 " overruns (%" PRIu64
            " deadlines missed), %s, rejected inputs: %s, final status: %s\n",
            d->stop_why[0] ? d->stop_why : "start-up", d->ob->cycle, d->cycle_stats.overruns,
            d->cycle_stats.missed_deadlines, times, k ? rej : "none", final);
}

static int open_can(bc_daemon *d, const args *a)
{
    char err[512];
    d->dbc = malloc(sizeof *d->dbc);
    if (!d->dbc)
        return -ENOMEM;
    if (!d->cfg.dbc_path[0]) {
        fprintf(stderr, "brakecurved: %s: inputs.can.dbc is required for CAN input\n", a->config);
        return -EINVAL;
    }
    int rc = bc_dbc_read(d->cfg.dbc_path, d->dbc, err, sizeof err);
    if (rc == 0)
        rc = bc_bcframes_init(&d->frames, d->dbc, err, sizeof err);
    if (rc < 0) {
        fprintf(stderr, "brakecurved: %s\n", err);
        return rc;
    }
    const char *log =
        a->replay ? a->replay : (d->cfg.can_port == BC_CAN_CANDUMP ? d->cfg.can_log_path : NULL);
    if (log) {
        bc_clock_init_simulated(&d->log_clock, 0, 0);
        rc = bc_canport_open_log(&d->can, log, NULL, &d->log_clock);
    } else
        rc = bc_canport_open_socketcan(&d->can, d->cfg.can_interface, NULL, &d->clock);
    if (rc < 0) {
        fprintf(stderr, "brakecurved: CAN %s: %s\n", log ? log : d->cfg.can_interface,
                strerror(-rc));
        return rc;
    }
    d->can_open = true;
    d->replay = log != NULL;
    d->log_name = log;
    return 0;
}

int main(int argc, char **argv)
{
    args a;
    int rc = parse_args(argc, argv, &a);
    if (rc != 0)
        return rc > 0 ? 0 : EXIT_USAGE;
    char err[512];
    static bc_daemon d;
    static bc_scenario sc;
    int code = 1;
    if (bc_daemon_config_read(a.config, &d.cfg, err, sizeof err) < 0) {
        fprintf(stderr, "brakecurved: %s\n", err);
        return 1;
    }
    bc_json_escape(d.cfg.train_id, d.train_id_json, sizeof d.train_id_json);
    if (bc_scenario_read(d.cfg.scenario_path, &sc, err, sizeof err) < 0) {
        fprintf(stderr, "brakecurved: %s\n", err);
        return 1;
    }
    static bc_etcs_train scenario_train;
    scenario_train = sc.train;
    if (d.cfg.train_file_path[0] && apply_train_file(a.config, &d.cfg, &sc, &d.models) < 0)
        return 1;
    bc_daemon_models_init(&d, &scenario_train, &sc.train);
    d.confidence_level_pct = d.cfg.train_file_path[0] && !isnan(d.cfg.confidence_level_pct)
                                 ? d.cfg.confidence_level_pct
                                 : sc.nv.m_nvebcl_pct;
    d.as_fast_as_possible = a.fast;
    d.max_cycles = a.cycles;
    bc_latch_config lc;
    bc_latch_config_default(&lc);
    lc.max_age_s = d.cfg.max_input_age_s;
    lc.max_clock_diff_s = d.cfg.max_clock_diff_s;
    lc.seq_window = d.cfg.sequence_window;
    lc.dds_seq_window = d.cfg.dds_sequence_window;
    lc.resync_frames = d.cfg.resync_frames;
    lc.tolerance_m = d.cfg.odometry_tolerance_m;
    lc.max_accel_mps2 = d.cfg.odometry_max_accel_mps2;
    bc_latch_init(&d.latch, &lc);
    if (a.fast)
        bc_clock_init_simulated(&d.clock, 0, 0);
    else
        bc_clock_init_monotonic(&d.clock);
    d.ob = malloc(sizeof *d.ob);
    if (!d.ob || bc_onboard_init(d.ob, &sc, NULL) < 0) {
        fprintf(stderr, "brakecurved: %s: the scenario's target must be an EOA/SvL or an LOA\n",
                d.cfg.scenario_path);
        goto out;
    }
    d.ob->cfg.max_input_age_s = d.cfg.max_input_age_s;
    if ((a.replay || d.cfg.can_port != BC_CAN_NONE) && open_can(&d, &a) < 0)
        goto out;
    if (a.record) {
        /* appended, never truncated: a record is evidence (the next run adds
         * its own lines after a Start line) */
        d.record = fopen(a.record, "a");
        if (!d.record) {
            fprintf(stderr, "brakecurved: --record %s: %s\n", a.record, strerror(errno));
            goto out;
        }
        /* one line per sample reaches the file as it is published: a reader
         * can follow it live, and a crash loses at most the line in progress */
        setvbuf(d.record, NULL, _IOLBF, 0);
    }
    if (d.cfg.dds_inputs && (!d.cfg.dds_enabled || a.no_dds)) {
        fprintf(stderr, "brakecurved: %s: inputs.dds needs DDS (dds.enabled true, no --no-dds)\n",
                a.config);
        goto out;
    }
    if (d.cfg.dds_enabled && !a.no_dds && bc_publish_open(&d, err, sizeof err) < 0) {
        fprintf(stderr, "brakecurved: %s\n", err);
        goto out;
    }
    if (!a.fast) {
        if (d.cfg.mlock && bc_rt_lock_memory() < 0)
            fprintf(stderr, "brakecurved: mlockall not permitted, memory is not locked\n");
        if (d.cfg.rt_priority > 0 && bc_rt_set_fifo(d.cfg.rt_priority) < 0)
            fprintf(stderr, "brakecurved: SCHED_FIFO %d not permitted, running unprioritised\n",
                    d.cfg.rt_priority);
        uint64_t usec = 0;
        if (bc_notify_watchdog_interval(&usec) > 0)
            d.watchdog_usec = usec;
    }
    char state_buf[BC_DAEMON_PATH_MAX + 32];
    if (bc_restart_init(&d, state_path(&d, &a, state_buf, sizeof state_buf),
                        d.cfg.standstill_required, a.acknowledge_trip) < 0)
        goto out;
    print_start_line(&d, &a);
    char status[96];
    snprintf(status, sizeof status, "supervising train %s every %d ms", d.cfg.train_id,
             d.cfg.cycle_ms);
    bc_notify_status(status);
    code = bc_daemon_run(&d);
    if (bc_restart_close(&d) < 0)
        code = 1;
    print_summary(&d);
out:
    bc_publish_close(&d);
    if (bc_publish_dropped() || bc_publish_failed())
        fprintf(stderr,
                "brakecurved: DDS: %lu samples dropped (writer behind), %lu writes failed\n",
                bc_publish_dropped(), bc_publish_failed());
    if (d.record && fclose(d.record) != 0) {
        fprintf(stderr, "brakecurved: --record: write error\n");
        code = 1;
    }
    bc_canport_close(&d.can);
    free(d.dbc);
    free(d.ob);
    return code;
}
