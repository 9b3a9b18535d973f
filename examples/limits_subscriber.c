/* A minimal subscriber of brakecurved's supervision limits, on Cyclone
 * DDS's own C API and the generated types of idl/brakecurve.idl: what a
 * third-party DMI or logger needs (docs/dds.md). It prints one line per
 * SupervisionLimits sample of one train (or of every train):
 *
 *   demo cycle 1123: indication TSM V 80.0 km/h P 78.4 EBI 86.1 target 504 m
 *     at 3000 m front 2493.1 m [2490.6 .. 2495.4] EB no SB no TCO no
 *
 * usage: limits_subscriber [DOMAIN [TRAIN_ID [COUNT]]]   (defaults 0, any,
 * until interrupted). The network comes from CYCLONEDDS_URI. Exit 0, 1 DDS
 * failed, 2 wrong arguments.
 *
 * The reader's QoS must be compatible with the daemon's writer (docs/dds.md,
 * QoS): reliable and transient local, so that it also gets the last sample
 * published before it joined. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <dds/dds.h>

#include "brakecurve.h"

static const char *const statuses[] = {"normal", "indication", "overspeed", "warning",
                                       "intervention"};
static const char *const monitorings[] = {"CSM", "TSM", "RSM"};

static double kmh(double v_mps)
{
    return v_mps * 3.6;
}

static void print_limits(const brakecurve_SupervisionLimits *s)
{
    printf("%s cycle %llu: %s %s V %.1f km/h P %.1f EBI %.1f", s->train_id,
           (unsigned long long)s->cycle, (unsigned)s->status < 5 ? statuses[s->status] : "?",
           (unsigned)s->monitoring < 3 ? monitorings[s->monitoring] : "?", kmh(s->v_est_mps),
           kmh(s->v_permitted_mps), kmh(s->v_ebi_mps));
    if (!isnan(s->target_distance_m))
        printf(" target %.0f m at %.0f m", s->target_distance_m, s->target_location_m);
    if (!isnan(s->d_est_front_m))
        printf(" front %.1f m [%.1f .. %.1f]", s->d_est_front_m, s->d_min_safe_front_m,
               s->d_max_safe_front_m);
    printf(" EB %s SB %s TCO %s\n", s->eb ? "yes" : "no", s->sb ? "yes" : "no",
           s->tco ? "yes" : "no");
    fflush(stdout);
}

int main(int argc, char **argv)
{
    char *end;
    long domain = argc > 1 ? strtol(argv[1], &end, 10) : 0;
    const char *train = argc > 2 ? argv[2] : "";
    long count = argc > 3 ? strtol(argv[3], NULL, 10) : 0;
    if (argc > 4 || domain < 0 || domain > 230 || (argc > 1 && *end != '\0') || count < 0) {
        fprintf(stderr, "usage: limits_subscriber [DOMAIN [TRAIN_ID [COUNT]]]\n");
        return 2;
    }
    dds_entity_t pp = dds_create_participant((dds_domainid_t)domain, NULL, NULL);
    if (pp < 0) {
        fprintf(stderr, "limits_subscriber: domain %ld: %s\n", domain, dds_strretcode(pp));
        return 1;
    }
    dds_entity_t topic = dds_create_topic(pp, &brakecurve_SupervisionLimits_desc,
                                          "brakecurve/SupervisionLimits", NULL, NULL);
    dds_qos_t *qos = dds_create_qos();
    dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
    dds_qset_durability(qos, DDS_DURABILITY_TRANSIENT_LOCAL);
    dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 16);
    dds_entity_t reader = topic < 0 ? topic : dds_create_reader(pp, topic, qos, NULL);
    dds_delete_qos(qos);
    if (reader < 0) {
        fprintf(stderr, "limits_subscriber: reader: %s\n", dds_strretcode(reader));
        dds_delete(pp);
        return 1;
    }
    dds_entity_t ws = dds_create_waitset(pp);
    dds_entity_t rc = dds_create_readcondition(reader, DDS_ANY_STATE);
    dds_waitset_attach(ws, rc, 0);
    long printed = 0;
    while (count == 0 || printed < count) {
        if (dds_waitset_wait(ws, NULL, 0, DDS_INFINITY) < 0)
            break;
        brakecurve_SupervisionLimits sample;
        void *samples[1] = {&sample};
        dds_sample_info_t info;
        while ((count == 0 || printed < count) && dds_take(reader, samples, &info, 1, 1) == 1) {
            if (!info.valid_data)
                continue; /* an instance notification: the daemon went away */
            if (train[0] && strcmp(sample.train_id, train) != 0)
                continue;
            print_limits(&sample);
            printed++;
        }
    }
    dds_delete(pp);
    return 0;
}
