/* Test helper for tests/daemon/run-dds-input-tests.sh: publish the named
 * MovementAuthority and TrainData samples to a daemon of train ID, in
 * order, as a trackside / train-data entry would (lib/ddsio/dds.h): each is
 * acknowledged by the daemon's reader, then the helper waits --gap-s so
 * that the daemon takes it in a cycle of its own (its readers keep only the
 * newest sample). CYCLONEDDS_URI comes from the caller.
 *
 * usage: dds_pub_inputs --domain N --train-id ID [--gap-s S] [--linger-s S] CASE...
 * CASE (the values are the test's, docs/daemon.md "Inputs", "Train data"):
 *   ma-eoa-2000             level 2, EoA 2000 m, SvL 2050 m, fixed release 20 km/h,
 *                           flat, 100 km/h from 0 m: valid
 *   ma-nan-eoa              the same with EoA NaN: rejected "nan"
 *   ma-mrsp-not-increasing  MRSP elements from 0, 1000, 500 m: rejected "out_of_range"
 *   td-lambda-150           lambda 150 %, freight P, 296 m, 100 km/h, 21 vehicles,
 *                           700 t: valid
 *   td-nan-lambda           lambda NaN: rejected "nan"
 *   td-lambda-10            lambda 10 % (below the conversion model's 30 %):
 *                           rejected "out_of_range"
 *   td-physics-other-file   physics model of a train file "other.json": rejected
 *                           "out_of_range" (not the configured file)
 * Prints "published CASE" per sample. Exit: 0, 1 DDS failed or no reader in
 * 30 s, 2 wrong arguments. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ddsio/dds.h"

#define ACK_TIMEOUT_NS DDS_SECS(5)
#define MATCH_TIMEOUT_NS DDS_SECS(30)

static const double kmh = 1.0 / 3.6;

static void ma_valid(brakecurve_MovementAuthority *m)
{
    m->level = 2;
    m->eoa_m = 2000.0;
    m->svl_m = 2050.0;
    m->release_kind = brakecurve_RELEASE_FIXED;
    m->v_release_mps = 20.0 * kmh;
    m->n_gradients = 1;
    m->gradients[0] = (brakecurve_GradientElem){0.0, 0.0};
    m->n_mrsp = 1;
    m->mrsp[0] = (brakecurve_MrspElem){0.0, 100.0 * kmh};
}

static void td_valid(brakecurve_TrainData *t)
{
    t->model_source = brakecurve_MODEL_LAMBDA;
    t->brake_percentage_pct = 150.0;
    t->brake_position = brakecurve_BRAKE_POSITION_FREIGHT_P;
    t->length_m = 296.0;
    t->max_speed_mps = 100.0 * kmh;
    t->n_vehicles = 21;
    t->mass_kg = 700000.0;
}

/* Fill the sample of a case; returns its topic, or -1 for an unknown name. */
static int make_case(const char *name, brakecurve_MovementAuthority *m, brakecurve_TrainData *t)
{
    if (strncmp(name, "ma-", 3) == 0) {
        ma_valid(m);
        if (strcmp(name, "ma-eoa-2000") == 0)
            return BC_DDS_MOVEMENT_AUTHORITY;
        if (strcmp(name, "ma-nan-eoa") == 0) {
            m->eoa_m = NAN;
            return BC_DDS_MOVEMENT_AUTHORITY;
        }
        if (strcmp(name, "ma-mrsp-not-increasing") == 0) {
            m->n_mrsp = 3;
            m->mrsp[1] = (brakecurve_MrspElem){1000.0, 80.0 * kmh};
            m->mrsp[2] = (brakecurve_MrspElem){500.0, 60.0 * kmh};
            return BC_DDS_MOVEMENT_AUTHORITY;
        }
        return -1;
    }
    td_valid(t);
    if (strcmp(name, "td-lambda-150") == 0)
        return BC_DDS_TRAIN_DATA;
    if (strcmp(name, "td-nan-lambda") == 0) {
        t->brake_percentage_pct = NAN;
        return BC_DDS_TRAIN_DATA;
    }
    if (strcmp(name, "td-lambda-10") == 0) {
        t->brake_percentage_pct = 10.0;
        return BC_DDS_TRAIN_DATA;
    }
    if (strcmp(name, "td-physics-other-file") == 0) {
        t->model_source = brakecurve_MODEL_PHYSICS;
        t->brake_percentage_pct = NAN;
        snprintf(t->train_file, sizeof t->train_file, "other.json");
        return BC_DDS_TRAIN_DATA;
    }
    return -1;
}

int main(int argc, char **argv)
{
    const char *train = NULL;
    long domain = -1;
    double gap_s = 0.5, linger_s = 0.0;
    int first_case = argc;
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--domain") == 0 && i + 1 < argc) {
            domain = strtol(argv[++i], NULL, 10);
        } else if (strcmp(argv[i], "--train-id") == 0 && i + 1 < argc) {
            train = argv[++i];
        } else if (strcmp(argv[i], "--gap-s") == 0 && i + 1 < argc) {
            gap_s = strtod(argv[++i], NULL);
        } else if (strcmp(argv[i], "--linger-s") == 0 && i + 1 < argc) {
            linger_s = strtod(argv[++i], NULL);
        } else {
            first_case = i;
            break;
        }
    }
    if (train == NULL || domain < 0 || gap_s < 0 || linger_s < 0 || first_case == argc) {
        fprintf(stderr, "dds_pub_inputs: needs --domain N --train-id ID and a CASE\n");
        return 2;
    }
    static brakecurve_MovementAuthority ma;
    static brakecurve_TrainData td;
    for (int i = first_case; i < argc; i++) {
        if (make_case(argv[i], &ma, &td) < 0) {
            fprintf(stderr, "dds_pub_inputs: unknown case '%s'\n", argv[i]);
            return 2;
        }
    }
    bc_dds_config cfg;
    bc_dds_config_default(&cfg);
    cfg.train_id = train;
    cfg.domain_id = (int)domain;
    cfg.readers = 0;
    cfg.writers = BC_DDS_BIT(BC_DDS_MOVEMENT_AUTHORITY) | BC_DDS_BIT(BC_DDS_TRAIN_DATA);
    static bc_dds dds;
    int rc = bc_dds_open(&dds, &cfg);
    if (rc < 0) {
        fprintf(stderr, "dds_pub_inputs: open: %s\n", strerror(-rc));
        return 1;
    }
    int status = 1;
    if (bc_dds_wait_matched(&dds, BC_DDS_MOVEMENT_AUTHORITY, 1, MATCH_TIMEOUT_NS) < 0 ||
        bc_dds_wait_matched(&dds, BC_DDS_TRAIN_DATA, 1, MATCH_TIMEOUT_NS) < 0) {
        fprintf(stderr, "dds_pub_inputs: no reader matched within 30 s\n");
        goto out;
    }
    uint32_t serial = 0;
    for (int i = first_case; i < argc; i++) {
        bc_dds_sample_init(&dds, BC_DDS_MOVEMENT_AUTHORITY, &ma);
        bc_dds_sample_init(&dds, BC_DDS_TRAIN_DATA, &td);
        bc_dds_topic t = (bc_dds_topic)make_case(argv[i], &ma, &td);
        serial++;
        ma.ma_id = serial;
        td.version = serial;
        if ((rc = bc_dds_write(&dds, t,
                               t == BC_DDS_MOVEMENT_AUTHORITY ? (void *)&ma : (void *)&td)) < 0 ||
            (rc = bc_dds_flush(&dds, t, ACK_TIMEOUT_NS)) < 0) {
            fprintf(stderr, "dds_pub_inputs: %s: %s\n", argv[i], strerror(-rc));
            goto out;
        }
        printf("published %s\n", argv[i]);
        fflush(stdout);
        dds_sleepfor((dds_duration_t)(gap_s * 1e9));
    }
    if (linger_s > 0)
        dds_sleepfor((dds_duration_t)(linger_s * 1e9));
    status = 0;
out:
    bc_dds_close(&dds);
    return status;
}
