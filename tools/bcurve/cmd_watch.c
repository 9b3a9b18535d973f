/* bcurve watch: subscribe to the daemon's SupervisionLimits and Health
 * topics (docs/dds.md) and print one line per sample, human-readable or one
 * JSON object per line. A monitor: its readers keep up to 64 samples per
 * train so that every published cycle is printed, in order. */
#include <errno.h>
#include <jansson.h>
#include <math.h>
#include <stddef.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <dds/ddsrt/time.h>

#include "args.h"
#include "ddsio/dds.h"
#include "dds_json.h"
#include "etcs/onboard.h"
#include "etcs/supervise.h"
#include "physics/units.h"

#define CMD "watch"
#define WATCH_DEPTH 64
#define WAIT_SLICE_NS DDS_MSECS(200)

typedef struct watch_args {
    const char *train_id;
    int domain;
    int json;
    int curves;           /* --curves: BrakingCurves too */
    long count;           /* 0: unlimited */
    double timeout_s;     /* 0: none */
    const char *security; /* identity bundle, NULL: none */
} watch_args;

#define F(field) offsetof(watch_args, field)
static const bc_opt opts[] = {
    BC_OPT_ROW_TRAIN_ID(watch_args, train_id, BC_OPT_ONCE,
                        "only this train (1-31 characters; default: every train)"),
    BC_OPT_ROW_DOMAIN(watch_args, domain, BC_OPT_ONCE, "DDS domain id, 0..230 (default 0)"),
    {"--json", NULL, BC_OPT_FLAG, F(json), 0, 0, 0, 0, NULL, NULL,
     "one JSON object per line: \"topic\" and the sample's fields\nunder their IDL names, SI "
     "units, null for NaN, \"source_time_ns\"\n(the writer's DDS timestamp)"},
    {"--curves", NULL, BC_OPT_FLAG, F(curves), 0, 0, 0, 0, NULL, NULL,
     "also print the BrakingCurves samples (brakecurve/BrakingCurves):\nper target its kind, "
     "location, target speed and, per sampled\nspeed, the EBD EBI SBD SBI W P I locations [m]"},
    {"--count", NULL, BC_OPT_WHOLE, F(count), 0, 1, 1e9, BC_OPT_ONCE, NULL, "N",
     "exit after N samples (every topic together), N >= 1"},
    {"--timeout-s", NULL, BC_OPT_NUM, F(timeout_s), 0, 0, 86400, BC_OPT_ONCE | BC_OPT_LO_OPEN, NULL,
     "T", "exit after T seconds, 0 < T <= 86400"},
    BC_OPT_ROW_SECURITY(watch_args, security,
                        "DDS Security with the identity bundle DIR (identity_ca.pem,\ncert.pem, "
                        "key.pem, permissions_ca.pem, governance.p7s,\npermissions.p7s: "
                        "docs/security.md), e.g. the display's"),
};
#undef F

static const bc_cmd_spec spec = {
    CMD,
    "usage: bcurve watch [--train-id ID] [--domain N] [--json] [--curves] [--count N]\n"
    "                    [--timeout-s T] [--security DIR]\n",
    "Subscribe to the DDS topics brakecurve/SupervisionLimits and brakecurve/Health\n"
    "(docs/dds.md) and print one line per sample as it arrives: for the limits the\n"
    "train, cycle, status, monitoring type, estimated, permitted and EBI speeds\n"
    "[km/h], target distance [m] and the commands; for the health the cycle-time\n"
    "statistics, overruns, input ages and rejections. The network comes from\n"
    "CYCLONEDDS_URI.\n",
    opts,
    sizeof opts / sizeof opts[0],
    NULL,
    NULL,
    "Without --count and --timeout-s it runs until interrupted (SIGINT, SIGTERM).\n"
    "Exit codes: 0 done (N samples, the timeout without --count, or interrupted),\n"
    "1 DDS could not be set up, --timeout-s passed before --count samples, or\n"
    "standard output could not be written, 2 wrong arguments.\n",
};

static volatile sig_atomic_t interrupted;

static void on_signal(int sig)
{
    (void)sig;
    interrupted = 1;
}

/* ------------------------------------------------------------ human form */

/* A speed in km/h with one decimal, "-" for NaN. */
static const char *kmh(char *buf, size_t n, double v_mps)
{
    if (isnan(v_mps))
        snprintf(buf, n, "-");
    else
        snprintf(buf, n, "%.1f", bc_mps_to_kmh(v_mps));
    return buf;
}

static void print_limits_text(const brakecurve_SupervisionLimits *s)
{
    char ve[32], vp[32], vebi[32], d[32];
    if (isnan(s->target_distance_m))
        snprintf(d, sizeof d, "-");
    else
        snprintf(d, sizeof d, "%.1f m", s->target_distance_m);
    char cmds[40] = "";
    if (s->warning)
        strcat(cmds, " warning");
    if (s->tco)
        strcat(cmds, " TCO");
    if (s->sb)
        strcat(cmds, " SB");
    if (s->eb)
        strcat(cmds, " EB");
    printf("limits %s cycle %llu: %s %s, V %s km/h, permitted %s km/h, EBI %s km/h, "
           "target %s, commands:%s",
           s->train_id, (unsigned long long)s->cycle, bc_sup_status_name((bc_sup_status)s->status),
           bc_sup_monitoring_name((bc_sup_monitoring)s->monitoring),
           kmh(ve, sizeof ve, s->v_est_mps), kmh(vp, sizeof vp, s->v_permitted_mps),
           kmh(vebi, sizeof vebi, s->v_ebi_mps), d, cmds[0] ? cmds : " none");
    if (s->safe_reason != brakecurve_SAFE_NONE)
        printf(", safe reaction: %s", bc_safe_reason_name((bc_safe_reason)s->safe_reason));
    putchar('\n');
}

static void print_health_text(const brakecurve_Health *h)
{
    printf("health %s cycle %llu: cycle time %u/%u/%u/%u us (min/median/p99/max of %u), "
           "%llu overruns, ages",
           h->train_id, (unsigned long long)h->last_cycle, h->cycle_time_min_us,
           h->cycle_time_median_us, h->cycle_time_p99_us, h->cycle_time_max_us, h->stats_cycles,
           (unsigned long long)h->cycle_overruns);
    uint64_t rejected[brakecurve_REJECT_REASON_COUNT] = {0}, total = 0;
    for (int k = 0; k < brakecurve_INPUT_KIND_COUNT; k++) {
        const brakecurve_InputHealth *in = &h->inputs[k];
        if (in->age_ns < 0)
            printf(" %s -", bc_dds_input_kind_name(k));
        else
            printf(" %s %.0f ms", bc_dds_input_kind_name(k), (double)in->age_ns / 1e6);
        for (int r = 0; r < brakecurve_REJECT_REASON_COUNT; r++) {
            rejected[r] += in->rejected[r];
            total += in->rejected[r];
        }
    }
    printf(", rejected %llu", (unsigned long long)total);
    if (total > 0) {
        const char *sep = " (";
        for (int r = 0; r < brakecurve_REJECT_REASON_COUNT; r++) {
            if (rejected[r] == 0)
                continue;
            printf("%s%s %llu", sep, bc_dds_reject_reason_name(r), (unsigned long long)rejected[r]);
            sep = ", ";
        }
        putchar(')');
    }
    putchar('\n');
}

/* ------------------------------------------------------------- JSON form */

/* One line per sample (dds_json.h); the format key last, after topic and
 * train_id and the fields. */
static void emit(json_t *o)
{
    if (!o)
        return;
    json_object_set_new(o, "format", json_string("brakecurve-watch/1"));
    char *s = json_dumps(o, JSON_COMPACT | JSON_PRESERVE_ORDER);
    if (s) {
        puts(s);
        free(s);
    }
    json_decref(o);
}

/* ---------------------------------------------------------------- curves */

/* A distance in metres with one decimal, "-" for NaN. */
static const char *metres(char *buf, size_t n, double d)
{
    if (isnan(d))
        snprintf(buf, n, "-");
    else
        snprintf(buf, n, "%.1f", d);
    return buf;
}

static void print_curves_text(const brakecurve_BrakingCurves *c)
{
    printf("curves %s version %u cycle %llu: %u targets, confidence %.4g %%\n", c->train_id,
           c->curves_version, (unsigned long long)c->cycle, c->n_targets, c->confidence_level_pct);
    static const char *const kinds[] = {"eoa_svl", "loa", "mrsp"};
    for (uint32_t i = 0; i < c->n_targets && i < brakecurve_CURVES_MAX_TARGETS; i++) {
        const brakecurve_TargetCurves *t = &c->targets[i];
        char vt[32];
        printf("  target %u %s at %.1f m, V_target %s km/h, %u points (V km/h: EBD EBI SBD SBI W "
               "P I m)\n",
               i, (unsigned)t->kind < 3 ? kinds[t->kind] : "?", t->location_m,
               kmh(vt, sizeof vt, t->v_target_mps), t->n_points);
        for (uint32_t k = 0; k < t->n_points && k < brakecurve_CURVE_MAX_POINTS; k++) {
            const brakecurve_CurvePoint *p = &t->points[k];
            char b[7][32], v[32];
            printf("    %s: %s %s %s %s %s %s %s\n", kmh(v, sizeof v, p->v_mps),
                   metres(b[0], 32, p->ebd_m), metres(b[1], 32, p->ebi_m),
                   metres(b[2], 32, p->sbd_m), metres(b[3], 32, p->sbi_m), metres(b[4], 32, p->w_m),
                   metres(b[5], 32, p->p_m), metres(b[6], 32, p->i_m));
        }
    }
}

/* Print every sample the readers hold, limits first, then health, then
 * curves (with --curves), up to `left` of them. Returns the number printed
 * or a negative errno. */
static long drain(bc_dds *dds, bool json, bool with_curves, long left)
{
    static const bc_dds_topic order[] = {BC_DDS_SUPERVISION_LIMITS, BC_DDS_HEALTH,
                                         BC_DDS_BRAKING_CURVES};
    /* the largest sample (50 kB): static, one watch per process */
    static union {
        brakecurve_SupervisionLimits lim;
        brakecurve_Health h;
        brakecurve_BrakingCurves c;
    } u;
    long printed = 0;
    bc_dds_sample_info info;
    for (size_t k = 0; k < sizeof order / sizeof order[0]; k++) {
        bc_dds_topic t = order[k];
        if (t == BC_DDS_BRAKING_CURVES && !with_curves)
            continue;
        while (left == 0 || printed < left) {
            int rc = bc_dds_take_next(dds, t, &u, &info);
            if (rc < 0)
                return rc;
            if (rc == 0)
                break;
            if (json)
                emit(bc_dds_json(t, &u, &info));
            else if (t == BC_DDS_SUPERVISION_LIMITS)
                print_limits_text(&u.lim);
            else if (t == BC_DDS_HEALTH)
                print_health_text(&u.h);
            else
                print_curves_text(&u.c);
            printed++;
        }
    }
    fflush(stdout);
    return printed;
}

int bc_cmd_watch(int argc, char **argv)
{
    watch_args a = {NULL, 0, 0, 0, 0, 0.0, NULL};
    int rc = bc_args_parse(&spec, argc, argv, &a);
    if (rc != BC_ARGS_CONTINUE)
        return rc;

    bc_dds_config cfg;
    bc_dds_config_default(&cfg);
    cfg.train_id = a.train_id;
    cfg.domain_id = a.domain;
    cfg.readers = BC_DDS_BIT(BC_DDS_SUPERVISION_LIMITS) | BC_DDS_BIT(BC_DDS_HEALTH);
    if (a.curves)
        cfg.readers |= BC_DDS_BIT(BC_DDS_BRAKING_CURVES);
    cfg.writers = 0;
    cfg.reader_depth = WATCH_DEPTH;
    if (bc_args_dds_security(CMD, a.security, &cfg) < 0)
        return BC_EXIT_FAILURE;
    static bc_dds dds;
    rc = bc_dds_open(&dds, &cfg);
    if (rc < 0) {
        fprintf(stderr, "bcurve: DDS domain %d: cannot subscribe: %s\n", a.domain, strerror(-rc));
        return BC_EXIT_FAILURE;
    }

    bc_args_on_stop_signals(on_signal);

    const int64_t start_ns = ddsrt_time_monotonic().v;
    const int64_t timeout_ns = a.timeout_s > 0 ? (int64_t)(a.timeout_s * 1e9) : -1;
    long printed = 0;
    int status = BC_EXIT_OK;
    while (!interrupted) {
        long n = drain(&dds, a.json, a.curves, a.count > 0 ? a.count - printed : 0);
        if (n < 0) {
            fprintf(stderr, "bcurve: DDS domain %d: take failed: %s\n", a.domain,
                    strerror((int)-n));
            status = BC_EXIT_FAILURE;
            break;
        }
        printed += n;
        if (ferror(stdout)) /* reported below */
            break;
        if (a.count > 0 && printed >= a.count)
            break;
        int64_t slice = WAIT_SLICE_NS;
        if (timeout_ns >= 0) {
            int64_t left = start_ns + timeout_ns - ddsrt_time_monotonic().v;
            if (left <= 0) {
                if (a.count > 0) {
                    fprintf(stderr, "bcurve watch: timed out after %g s with %ld of %ld samples\n",
                            a.timeout_s, printed, a.count);
                    status = BC_EXIT_FAILURE;
                }
                break;
            }
            if (left < slice)
                slice = left;
        }
        rc = bc_dds_wait(&dds, slice);
        if (rc < 0) {
            fprintf(stderr, "bcurve: DDS domain %d: wait failed: %s\n", a.domain, strerror(-rc));
            status = BC_EXIT_FAILURE;
            break;
        }
    }
    bc_dds_close(&dds);
    if (bc_stdout_finish(CMD) < 0)
        status = BC_EXIT_FAILURE;
    return status;
}
