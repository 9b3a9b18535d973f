/* Test helper for tests/daemon/run-dds-input-tests.sh: publish the named
 * MovementAuthority and TrainData samples to a daemon of train ID, in
 * order, as a trackside / train-data entry would (lib/ddsio/dds.h): each is
 * acknowledged by the daemon's reader, then the helper waits --gap-s so
 * that the daemon takes it in a cycle of its own (its readers keep only the
 * newest sample). CYCLONEDDS_URI comes from the caller.
 *
 * usage: dds_pub_inputs --domain N --train-id ID [--gap-s S] [--linger-s S]
 *                       [--security DIR] [--flood-train-data N] [--flood-odometry N]
 *                       [--flood-trains K] [--match-timeout-s S] [CASE...]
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
 *   ma-64x64                ma-eoa-2000 with 64 gradient (0, +-1 permille alternating)
 *                           and 64 MRSP elements (100 km/h, 90 km/h every 40 m from
 *                           0 m): valid, the largest MA the IDL holds
 *   ma-eoa-1e6              ma-eoa-2000 with EoA 1e6 m, SvL 1e6 + 50 m (an intruder's)
 * --security DIR: DDS Security with the identity bundle DIR (docs/security.md);
 * --match-timeout-s: how long to wait for the daemon's readers (default 30).
 * Floods (docs/dds.md, "Resource limits"), before the cases: --flood-train-data N
 * publishes N valid TrainData samples (td-lambda-150) of N other trains
 * ("flood-0" ...), each acknowledged, --flood-odometry N publishes N
 * SpeedPosition samples of other trains round-robin over --flood-trains K
 * (default N: every sample a new train) as fast as the writer goes; the
 * handle's own train is never among them. Prints "flooded N TOPIC".
 * Prints "published CASE" per sample. Exit: 0, 1 DDS failed or no reader in
 * time, 2 wrong arguments. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ddsio/dds.h"
#include "ddsio/dds_security.h"

#define ACK_TIMEOUT_NS DDS_SECS(5)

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

/* The largest valid MA: 64 gradients and 64 MRSP elements. */
static void ma_64x64(brakecurve_MovementAuthority *m)
{
    m->n_gradients = brakecurve_PROFILE_MAX;
    m->n_mrsp = brakecurve_PROFILE_MAX;
    for (uint32_t i = 0; i < brakecurve_PROFILE_MAX; i++) {
        m->gradients[i] = (brakecurve_GradientElem){40.0 * i, (i % 2) ? -1.0 : 1.0};
        m->mrsp[i] = (brakecurve_MrspElem){40.0 * i, ((i % 2) ? 90.0 : 100.0) * kmh};
    }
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
        if (strcmp(name, "ma-64x64") == 0) {
            ma_64x64(m);
            return BC_DDS_MOVEMENT_AUTHORITY;
        }
        if (strcmp(name, "ma-eoa-1e6") == 0) {
            m->eoa_m = 1e6;
            m->svl_m = 1e6 + 50.0;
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

/* n samples of topic t, each of another train than the handle's
 * (round-robin over k ids), written past bc_dds_write (which only writes
 * the handle's train) on the handle's writer. Returns 0 or a negative
 * errno. */
static int flood(bc_dds *dds, bc_dds_topic t, long n, long k)
{
    static brakecurve_TrainData td;
    static brakecurve_SpeedPosition sp;
    void *sample = t == BC_DDS_TRAIN_DATA ? (void *)&td : (void *)&sp;
    for (long i = 0; i < n; i++) {
        bc_dds_sample_init(dds, t, sample);
        if (t == BC_DDS_TRAIN_DATA) {
            td_valid(&td);
            td.version = 1;
        } else {
            sp.source_time_ns = dds_time();
            sp.counter = (uint32_t)(i / k);
            sp.v_mps = 50.0 * kmh;
            sp.d_est_front_m = 100.0;
            sp.d_min_safe_front_m = 90.0;
            sp.d_max_safe_front_m = 110.0;
            sp.quality = brakecurve_QUALITY_VALID;
        }
        /* never the handle's own train id: a prefix it cannot have */
        snprintf(sample, sizeof(brakecurve_TrainId), "flood-%ld", i % k);
        if (strcmp(sample, dds->train_id) == 0)
            snprintf(sample, sizeof(brakecurve_TrainId), "flood+%ld", i % k);
        dds_return_t r = dds_write(dds->writer[t], sample);
        if (r == DDS_RETCODE_TIMEOUT) { /* reliable and the reader behind: again */
            i--;
            continue;
        }
        if (r < 0)
            return -EIO;
    }
    if (t == BC_DDS_TRAIN_DATA)
        return bc_dds_flush(dds, t, DDS_SECS(60));
    return 0;
}

int main(int argc, char **argv)
{
    const char *train = NULL;
    long domain = -1;
    double gap_s = 0.5, linger_s = 0.0, match_s = 30.0;
    const char *security = NULL;
    long flood_td = 0, flood_sp = 0, flood_trains = 0;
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
        } else if (strcmp(argv[i], "--security") == 0 && i + 1 < argc) {
            security = argv[++i];
        } else if (strcmp(argv[i], "--match-timeout-s") == 0 && i + 1 < argc) {
            match_s = strtod(argv[++i], NULL);
        } else if (strcmp(argv[i], "--flood-train-data") == 0 && i + 1 < argc) {
            flood_td = strtol(argv[++i], NULL, 10);
        } else if (strcmp(argv[i], "--flood-odometry") == 0 && i + 1 < argc) {
            flood_sp = strtol(argv[++i], NULL, 10);
        } else if (strcmp(argv[i], "--flood-trains") == 0 && i + 1 < argc) {
            flood_trains = strtol(argv[++i], NULL, 10);
        } else {
            first_case = i;
            break;
        }
    }
    if (train == NULL || domain < 0 || gap_s < 0 || linger_s < 0 || !(match_s > 0) ||
        flood_td < 0 || flood_sp < 0 || flood_trains < 0 ||
        (first_case == argc && flood_td == 0 && flood_sp == 0)) {
        fprintf(stderr, "dds_pub_inputs: needs --domain N --train-id ID and a CASE or a flood\n");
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
    if (flood_sp > 0)
        cfg.writers |= BC_DDS_BIT(BC_DDS_SPEED_POSITION);
    static bc_dds_security sec;
    char err[BC_DDS_SECURITY_PATH_MAX + 200];
    if (security && bc_dds_config_secure(&cfg, security, &sec, err, sizeof err) < 0) {
        fprintf(stderr, "dds_pub_inputs: --security %s: %s\n", security, err);
        return 1;
    }
    static bc_dds dds;
    int rc = bc_dds_open(&dds, &cfg);
    if (rc < 0) {
        fprintf(stderr, "dds_pub_inputs: open: %s\n", strerror(-rc));
        return 1;
    }
    int status = 1;
    const int64_t match_ns = (int64_t)(match_s * 1e9);
    if (bc_dds_wait_matched(&dds, BC_DDS_MOVEMENT_AUTHORITY, 1, match_ns) < 0 ||
        bc_dds_wait_matched(&dds, BC_DDS_TRAIN_DATA, 1, match_ns) < 0 ||
        (flood_sp > 0 && bc_dds_wait_matched(&dds, BC_DDS_SPEED_POSITION, 1, match_ns) < 0)) {
        fprintf(stderr, "dds_pub_inputs: no reader matched within %g s\n", match_s);
        goto out;
    }
    if (flood_td > 0) {
        if ((rc = flood(&dds, BC_DDS_TRAIN_DATA, flood_td, flood_td)) < 0) {
            fprintf(stderr, "dds_pub_inputs: flood TrainData: %s\n", strerror(-rc));
            goto out;
        }
        printf("flooded %ld TrainData\n", flood_td);
        fflush(stdout);
    }
    if (flood_sp > 0) {
        if ((rc = flood(&dds, BC_DDS_SPEED_POSITION, flood_sp,
                        flood_trains > 0 ? flood_trains : flood_sp)) < 0) {
            fprintf(stderr, "dds_pub_inputs: flood SpeedPosition: %s\n", strerror(-rc));
            goto out;
        }
        printf("flooded %ld SpeedPosition\n", flood_sp);
        fflush(stdout);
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
