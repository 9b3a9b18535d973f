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
     "units, null for NaN"},
    {"--count", NULL, BC_OPT_WHOLE, F(count), 0, 1, 1e9, BC_OPT_ONCE, NULL, "N",
     "exit after N samples (both topics together), N >= 1"},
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
    "usage: bcurve watch [--train-id ID] [--domain N] [--json] [--count N] [--timeout-s T]\n"
    "                    [--security DIR]\n",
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

static void set_real(json_t *o, const char *key, double v)
{
    json_object_set_new(o, key, isfinite(v) ? json_real(v) : json_null());
}

/* One line per sample; the format key last, after topic and train_id. */
static void emit(json_t *o)
{
    json_object_set_new(o, "format", json_string("brakecurve-watch/1"));
    char *s = json_dumps(o, JSON_COMPACT | JSON_PRESERVE_ORDER);
    if (s) {
        puts(s);
        free(s);
    }
    json_decref(o);
}

static void print_limits_json(const brakecurve_SupervisionLimits *s, const bc_dds_sample_info *info)
{
    json_t *o = json_object();
    json_object_set_new(o, "topic", json_string("SupervisionLimits"));
    json_object_set_new(o, "train_id", json_string(s->train_id));
    json_object_set_new(o, "cycle", json_integer((json_int_t)s->cycle));
    json_object_set_new(o, "input_time_ns", json_integer(s->input_time_ns));
    json_object_set_new(o, "output_time_ns", json_integer(s->output_time_ns));
    json_object_set_new(o, "source_time_ns", json_integer(info->source_time_ns));
    json_object_set_new(o, "curves_version", json_integer(s->curves_version));
    json_object_set_new(o, "monitoring",
                        json_string(bc_sup_monitoring_name((bc_sup_monitoring)s->monitoring)));
    json_object_set_new(o, "status", json_string(bc_sup_status_name((bc_sup_status)s->status)));
    json_object_set_new(o, "safe_reason",
                        json_string(bc_safe_reason_name((bc_safe_reason)s->safe_reason)));
    json_object_set_new(o, "warning", json_boolean(s->warning));
    json_object_set_new(o, "tco", json_boolean(s->tco));
    json_object_set_new(o, "sb", json_boolean(s->sb));
    json_object_set_new(o, "eb", json_boolean(s->eb));
    set_real(o, "v_est_mps", s->v_est_mps);
    set_real(o, "v_mrsp_mps", s->v_mrsp_mps);
    set_real(o, "v_permitted_mps", s->v_permitted_mps);
    set_real(o, "v_warning_mps", s->v_warning_mps);
    set_real(o, "v_sbi_mps", s->v_sbi_mps);
    set_real(o, "v_ebi_mps", s->v_ebi_mps);
    set_real(o, "v_release_mps", s->v_release_mps);
    set_real(o, "v_target_mps", s->v_target_mps);
    set_real(o, "target_distance_m", s->target_distance_m);
    set_real(o, "indication_distance_m", s->indication_distance_m);
    json_object_set_new(o, "mrdt_index", json_integer(s->mrdt_index));
    emit(o);
}

static void print_health_json(const brakecurve_Health *h, const bc_dds_sample_info *info)
{
    json_t *o = json_object();
    json_object_set_new(o, "topic", json_string("Health"));
    json_object_set_new(o, "train_id", json_string(h->train_id));
    json_object_set_new(o, "output_time_ns", json_integer(h->output_time_ns));
    json_object_set_new(o, "source_time_ns", json_integer(info->source_time_ns));
    json_object_set_new(o, "last_cycle", json_integer((json_int_t)h->last_cycle));
    json_object_set_new(o, "cycle_overruns", json_integer((json_int_t)h->cycle_overruns));
    json_object_set_new(o, "stats_cycles", json_integer(h->stats_cycles));
    json_object_set_new(o, "cycle_time_min_us", json_integer(h->cycle_time_min_us));
    json_object_set_new(o, "cycle_time_median_us", json_integer(h->cycle_time_median_us));
    json_object_set_new(o, "cycle_time_p99_us", json_integer(h->cycle_time_p99_us));
    json_object_set_new(o, "cycle_time_max_us", json_integer(h->cycle_time_max_us));
    json_t *inputs = json_object();
    for (int k = 0; k < brakecurve_INPUT_KIND_COUNT; k++) {
        const brakecurve_InputHealth *in = &h->inputs[k];
        json_t *j = json_object();
        json_object_set_new(j, "age_ns", json_integer(in->age_ns));
        json_object_set_new(j, "accepted", json_integer((json_int_t)in->accepted));
        json_t *rej = json_object();
        for (int r = 0; r < brakecurve_REJECT_REASON_COUNT; r++)
            json_object_set_new(rej, bc_dds_reject_reason_name(r),
                                json_integer((json_int_t)in->rejected[r]));
        json_object_set_new(j, "rejected", rej);
        json_object_set_new(j, "lost", json_integer((json_int_t)in->lost));
        json_object_set_new(j, "superseded", json_integer((json_int_t)in->superseded));
        json_object_set_new(inputs, bc_dds_input_kind_name(k), j);
    }
    json_object_set_new(o, "inputs", inputs);
    emit(o);
}

/* Print every sample the readers hold, limits first, up to `left` of them.
 * Returns the number printed or a negative errno. */
static long drain(bc_dds *dds, bool json, long left)
{
    long printed = 0;
    bc_dds_sample_info info;
    while (left == 0 || printed < left) {
        brakecurve_SupervisionLimits lim;
        int rc = bc_dds_take_next(dds, BC_DDS_SUPERVISION_LIMITS, &lim, &info);
        if (rc < 0)
            return rc;
        if (rc == 0)
            break;
        if (json)
            print_limits_json(&lim, &info);
        else
            print_limits_text(&lim);
        printed++;
    }
    while (left == 0 || printed < left) {
        brakecurve_Health h;
        int rc = bc_dds_take_next(dds, BC_DDS_HEALTH, &h, &info);
        if (rc < 0)
            return rc;
        if (rc == 0)
            break;
        if (json)
            print_health_json(&h, &info);
        else
            print_health_text(&h);
        printed++;
    }
    fflush(stdout);
    return printed;
}

int bc_cmd_watch(int argc, char **argv)
{
    watch_args a = {NULL, 0, 0, 0, 0.0, NULL};
    int rc = bc_args_parse(&spec, argc, argv, &a);
    if (rc != BC_ARGS_CONTINUE)
        return rc;

    bc_dds_config cfg;
    bc_dds_config_default(&cfg);
    cfg.train_id = a.train_id;
    cfg.domain_id = a.domain;
    cfg.readers = BC_DDS_BIT(BC_DDS_SUPERVISION_LIMITS) | BC_DDS_BIT(BC_DDS_HEALTH);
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

    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);

    const int64_t start_ns = ddsrt_time_monotonic().v;
    const int64_t timeout_ns = a.timeout_s > 0 ? (int64_t)(a.timeout_s * 1e9) : -1;
    long printed = 0;
    int status = BC_EXIT_OK;
    while (!interrupted) {
        long n = drain(&dds, a.json, a.count > 0 ? a.count - printed : 0);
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
