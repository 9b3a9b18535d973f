/* Test helper for tests/cli/run-watch-tests.sh: publish one
 * SupervisionLimits sample per STATUS argument (cycle 1, 2, ...), in order,
 * each acknowledged by every matched reader before the next, as a daemon
 * of train ID would (lib/ddsio/dds.h). CYCLONEDDS_URI comes from the caller.
 *
 * usage: dds_pub_limits --domain N --train-id ID [--wait-readers K]
 *                       [--health] [--curves] [--linger-s S] [--security DIR] STATUS...
 * STATUS: normal, indication, overspeed, warning, intervention.
 * --wait-readers K (default 1): first wait (up to 10 s) until K readers
 * match; --health: publish one Health sample after the limits; --curves:
 * one BrakingCurves sample after them (an EOA at 2000 m, three speeds), once
 * one curves reader matched; --linger-s: stay S seconds after publishing (a
 * late joiner gets the last sample); --security DIR: DDS Security with the
 * identity bundle DIR (docs/security.md).
 * Prints "published N" on stdout when done. Exit: 0, 1 DDS failed or no
 * reader matched in time, 2 wrong arguments. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ddsio/dds.h"
#include "ddsio/dds_security.h"

#define MAX_SAMPLES 64
#define ACK_TIMEOUT_NS DDS_SECS(5)

static const char *const status_names[] = {"normal", "indication", "overspeed", "warning",
                                           "intervention"};

static int usage(const char *msg)
{
    fprintf(stderr, "dds_pub_limits: %s\n", msg);
    return 2;
}

/* A plausible cycle at 100 km/h approaching an EOA, with the commands the
 * status implies (docs/etcs.md 9: warning sound in Warning, SB/EB in
 * Intervention). */
static void fill(brakecurve_SupervisionLimits *s, uint64_t cycle, brakecurve_SupervisionStatus st)
{
    const double kmh = 1.0 / 3.6;
    s->cycle = cycle;
    s->input_time_ns = (int64_t)cycle * 100000000;
    s->output_time_ns = s->input_time_ns + 2000000;
    s->curves_version = 1;
    s->monitoring =
        st == brakecurve_STATUS_NORMAL ? brakecurve_MONITORING_CSM : brakecurve_MONITORING_TSM;
    s->status = st;
    s->safe_reason = brakecurve_SAFE_NONE;
    s->warning = st == brakecurve_STATUS_WARNING;
    s->tco = st == brakecurve_STATUS_INTERVENTION;
    s->sb = false;
    s->eb = st == brakecurve_STATUS_INTERVENTION;
    s->v_est_mps = 100.0 * kmh;
    s->v_mrsp_mps = 120.0 * kmh;
    s->v_permitted_mps = (120.0 - 5.0 * (double)cycle) * kmh;
    s->v_warning_mps = s->v_permitted_mps + 4.0 * kmh;
    s->v_sbi_mps = s->v_permitted_mps + 8.0 * kmh;
    s->v_ebi_mps = s->v_permitted_mps + 12.0 * kmh;
    s->v_release_mps = NAN;
    s->v_target_mps = 0.0;
    s->target_distance_m = 2000.0 - 100.0 * (double)cycle;
    s->indication_distance_m = NAN;
    s->mrdt_index = 0;
    s->d_est_front_m = 100.0 * (double)cycle;
    s->d_min_safe_front_m = s->d_est_front_m - 5.0;
    s->d_max_safe_front_m = s->d_est_front_m + 4.0;
    s->target_location_m = 2000.0;
}

/* An EOA target at 2000 m, points at 0, 10, 20 m/s: EBD at 10 v m before
 * it, the others 5 m further each, SBD and SBI NaN at 0 m/s. */
static void fill_curves(brakecurve_BrakingCurves *c)
{
    c->curves_version = 1;
    c->cycle = 1;
    c->output_time_ns = 100000000;
    c->model_source = brakecurve_MODEL_LAMBDA;
    c->confidence_level_pct = 99.9;
    c->n_targets = 1;
    brakecurve_TargetCurves *t = &c->targets[0];
    t->kind = brakecurve_TARGET_EOA_SVL;
    t->location_m = 2000.0;
    t->v_target_mps = 0.0;
    t->n_points = 3;
    for (int k = 0; k < 3; k++) {
        double v = 10.0 * k, d = 10.0 * v;
        t->points[k] = (brakecurve_CurvePoint){
            v, d, d + 5.0, k ? d + 10.0 : NAN, k ? d + 15.0 : NAN, d + 20.0, d + 25.0, d + 30.0};
    }
}

int main(int argc, char **argv)
{
    const char *train = NULL;
    long domain = -1, wait_readers = 1;
    double linger_s = 0;
    bool health = false, curves = false;
    const char *security = NULL;
    brakecurve_SupervisionStatus st[MAX_SAMPLES];
    int n = 0;
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--domain") == 0 && i + 1 < argc) {
            domain = strtol(argv[++i], NULL, 10);
        } else if (strcmp(argv[i], "--train-id") == 0 && i + 1 < argc) {
            train = argv[++i];
        } else if (strcmp(argv[i], "--wait-readers") == 0 && i + 1 < argc) {
            wait_readers = strtol(argv[++i], NULL, 10);
        } else if (strcmp(argv[i], "--linger-s") == 0 && i + 1 < argc) {
            linger_s = strtod(argv[++i], NULL);
        } else if (strcmp(argv[i], "--security") == 0 && i + 1 < argc) {
            security = argv[++i];
        } else if (strcmp(argv[i], "--health") == 0) {
            health = true;
        } else if (strcmp(argv[i], "--curves") == 0) {
            curves = true;
        } else {
            int k = 0;
            while (k < 5 && strcmp(argv[i], status_names[k]) != 0)
                k++;
            if (k == 5 || n == MAX_SAMPLES)
                return usage("unknown argument or too many statuses");
            st[n++] = (brakecurve_SupervisionStatus)k;
        }
    }
    if (train == NULL || domain < 0 || wait_readers < 0 || linger_s < 0)
        return usage("needs --domain N --train-id ID");

    bc_dds_config cfg;
    bc_dds_config_default(&cfg);
    cfg.train_id = train;
    cfg.domain_id = (int)domain;
    cfg.readers = 0;
    cfg.writers = BC_DDS_BIT(BC_DDS_SUPERVISION_LIMITS) | BC_DDS_BIT(BC_DDS_HEALTH);
    if (curves) /* only then: an identity may lack the grant */
        cfg.writers |= BC_DDS_BIT(BC_DDS_BRAKING_CURVES);
    static bc_dds_security sec;
    char err[BC_DDS_SECURITY_PATH_MAX + 200];
    if (security && bc_dds_config_secure(&cfg, security, &sec, err, sizeof err) < 0) {
        fprintf(stderr, "dds_pub_limits: --security %s: %s\n", security, err);
        return 1;
    }
    static bc_dds dds;
    int rc = bc_dds_open(&dds, &cfg);
    if (rc < 0) {
        fprintf(stderr, "dds_pub_limits: open: %s\n", strerror(-rc));
        return 1;
    }
    int status = 1;
    if (bc_dds_wait_matched(&dds, BC_DDS_SUPERVISION_LIMITS, (int32_t)wait_readers, DDS_SECS(10)) <
            0 ||
        (health &&
         bc_dds_wait_matched(&dds, BC_DDS_HEALTH, (int32_t)wait_readers, DDS_SECS(10)) < 0) ||
        (curves && bc_dds_wait_matched(&dds, BC_DDS_BRAKING_CURVES, wait_readers > 0 ? 1 : 0,
                                       DDS_SECS(10)) < 0)) {
        fprintf(stderr, "dds_pub_limits: no reader matched within 10 s\n");
        goto out;
    }
    for (int i = 0; i < n; i++) {
        brakecurve_SupervisionLimits s;
        bc_dds_sample_init(&dds, BC_DDS_SUPERVISION_LIMITS, &s);
        fill(&s, (uint64_t)i + 1, st[i]);
        if ((rc = bc_dds_write_supervision_limits(&dds, &s)) < 0 ||
            (rc = bc_dds_flush(&dds, BC_DDS_SUPERVISION_LIMITS, ACK_TIMEOUT_NS)) < 0) {
            fprintf(stderr, "dds_pub_limits: write: %s\n", strerror(-rc));
            goto out;
        }
    }
    if (health) {
        brakecurve_Health h;
        bc_dds_sample_init(&dds, BC_DDS_HEALTH, &h);
        h.output_time_ns = (int64_t)n * 100000000;
        h.last_cycle = (uint64_t)n;
        h.stats_cycles = (uint32_t)n;
        h.cycle_time_min_us = 80;
        h.cycle_time_median_us = 120;
        h.cycle_time_p99_us = 300;
        h.cycle_time_max_us = 450;
        for (int k = 0; k < brakecurve_INPUT_KIND_COUNT; k++)
            h.inputs[k].age_ns = -1;
        h.inputs[brakecurve_INPUT_SPEED_POSITION].age_ns = 40000000;
        h.inputs[brakecurve_INPUT_SPEED_POSITION].accepted = (uint64_t)n;
        h.inputs[brakecurve_INPUT_SPEED_POSITION].rejected[brakecurve_REJECT_NAN] = 2;
        h.inputs[brakecurve_INPUT_BRAKE_PIPE].rejected[brakecurve_REJECT_STALE] = 1;
        if ((rc = bc_dds_write_health(&dds, &h)) < 0 ||
            (rc = bc_dds_flush(&dds, BC_DDS_HEALTH, ACK_TIMEOUT_NS)) < 0) {
            fprintf(stderr, "dds_pub_limits: write health: %s\n", strerror(-rc));
            goto out;
        }
    }
    if (curves) {
        static brakecurve_BrakingCurves c;
        bc_dds_sample_init(&dds, BC_DDS_BRAKING_CURVES, &c);
        fill_curves(&c);
        if ((rc = bc_dds_write_braking_curves(&dds, &c)) < 0 ||
            (rc = bc_dds_flush(&dds, BC_DDS_BRAKING_CURVES, ACK_TIMEOUT_NS)) < 0) {
            fprintf(stderr, "dds_pub_limits: write curves: %s\n", strerror(-rc));
            goto out;
        }
    }
    printf("published %d\n", n + (health ? 1 : 0) + (curves ? 1 : 0));
    fflush(stdout);
    if (linger_s > 0)
        dds_sleepfor((dds_duration_t)(linger_s * 1e9));
    status = 0;
out:
    bc_dds_close(&dds);
    return status;
}
