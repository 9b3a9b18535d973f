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
 *        dds_pub_inputs --domain N --train-id ID --feed-s S [--inject-at-s T] [CASE...]
 *
 * With --feed-s the helper is also the odometry and brake-pipe feed (the
 * fault suite, tests/daemon/faults.tsv): every 150 ms one SpeedPosition
 * (30 km/h from 1850 m, confidence 2 m, counter +1, source time now) and
 * one BrakePipe (500 kPa) sample for S seconds; from T s on (default 1)
 * the CASEs are published one after another, each 75 ms after a feed
 * sample with the feed then pausing 225 ms, so that a cycle of the daemon
 * (100 ms) takes it as the newest. A SpeedPosition or BrakePipe case is a
 * copy of the current feed sample with one fault. At exit it prints
 * sent_speed_position=N, sent_brake_pipe=N, sent_movement_authority=N,
 * sent_train_data=N.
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
 *   ma-repeat-id            ma-eoa-2000 with the ma_id of the last MA sent: "counter"
 *   ma-eoa-behind           EoA 1800 m, SvL 1850 m (behind a train at 1850 m): "implausible"
 *   ma-eoa-too-close        EoA 1870 m, SvL 1880 m: a shortening the train (30 km/h
 *                           from 1850 m) cannot stop before (SUBSET-026 3.8.6): "implausible"
 * with --feed-s only (faults of the feed's current sample):
 *   sp-old-10s              source time 10 s ago: "delayed"
 *   sp-1970                 source time 1 ns after the epoch: "delayed"
 *   sp-future-5s            source time 5 s ahead: "clock"
 *   sp-front-minus-1e6      fronts at -1e6 m: "out_of_range"
 *   sp-front-1e300          fronts at 1e300 m: "out_of_range"
 *   sp-speed-600kmh         exactly 600 km/h: "out_of_range"
 *   sp-counter-ahead        counter + 1000000 (a foreign sender): "counter"; the
 *                           feed continues in its own sequence
 *   sp-quality-7            quality 7, not a SpeedQuality: "enum"
 *   bp-1100kpa              brake pipe 1100 kPa: "out_of_range"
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
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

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

/* The feed faults: a copy of the current feed sample with one fault;
 * returns the topic, or -1 for a name that is not one. */
static int make_feed_case(const char *name, int64_t now, brakecurve_SpeedPosition *sp,
                          brakecurve_BrakePipe *bp)
{
    if (strcmp(name, "bp-1100kpa") == 0) {
        bp->p_kpa = 1100.0;
        return BC_DDS_BRAKE_PIPE;
    }
    if (strcmp(name, "sp-old-10s") == 0)
        sp->source_time_ns = now - DDS_SECS(10);
    else if (strcmp(name, "sp-1970") == 0)
        sp->source_time_ns = 1;
    else if (strcmp(name, "sp-future-5s") == 0)
        sp->source_time_ns = now + DDS_SECS(5);
    else if (strcmp(name, "sp-front-minus-1e6") == 0)
        sp->d_est_front_m = sp->d_min_safe_front_m = sp->d_max_safe_front_m = -1e6;
    else if (strcmp(name, "sp-front-1e300") == 0)
        sp->d_est_front_m = sp->d_min_safe_front_m = sp->d_max_safe_front_m = 1e300;
    else if (strcmp(name, "sp-speed-600kmh") == 0)
        sp->v_mps = 600.0 * kmh;
    else if (strcmp(name, "sp-counter-ahead") == 0)
        sp->counter += 1000000u;
    else if (strcmp(name, "sp-quality-7") == 0)
        sp->quality = (brakecurve_SpeedQuality)7;
    else
        return -1;
    return BC_DDS_SPEED_POSITION;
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
        if (strcmp(name, "ma-repeat-id") == 0)
            return BC_DDS_MOVEMENT_AUTHORITY;
        if (strcmp(name, "ma-eoa-too-close") == 0) {
            m->eoa_m = 1870.0;
            m->svl_m = 1880.0;
            return BC_DDS_MOVEMENT_AUTHORITY;
        }
        if (strcmp(name, "ma-eoa-behind") == 0) {
            m->eoa_m = 1800.0;
            m->svl_m = 1850.0;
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

static int64_t wall_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    return (int64_t)ts.tv_sec * 1000000000 + ts.tv_nsec;
}

static int64_t mono_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (int64_t)ts.tv_sec * 1000000000 + ts.tv_nsec;
}

typedef struct pub {
    bc_dds dds;
    brakecurve_MovementAuthority ma;
    brakecurve_TrainData td;
    brakecurve_SpeedPosition sp, fsp;
    brakecurve_BrakePipe bp, fbp;
    uint32_t serial, last_ma_id;
    unsigned long sent[BC_DDS_TOPICS];
} pub;

static int write_flush(pub *p, bc_dds_topic t, const void *sample, const char *name, bool flush)
{
    int rc = bc_dds_write(&p->dds, t, sample);
    if (rc == 0 && flush)
        rc = bc_dds_flush(&p->dds, t, ACK_TIMEOUT_NS);
    if (rc < 0) {
        fprintf(stderr, "dds_pub_inputs: %s: %s\n", name, strerror(-rc));
        return -1;
    }
    p->sent[t]++;
    return 0;
}

/* One MA or TrainData case, acknowledged by the daemon's reader. */
static int publish_case(pub *p, const char *name)
{
    bc_dds_sample_init(&p->dds, BC_DDS_MOVEMENT_AUTHORITY, &p->ma);
    bc_dds_sample_init(&p->dds, BC_DDS_TRAIN_DATA, &p->td);
    bc_dds_topic t = (bc_dds_topic)make_case(name, &p->ma, &p->td);
    if (t == BC_DDS_MOVEMENT_AUTHORITY) {
        p->ma.ma_id =
            strcmp(name, "ma-repeat-id") == 0 && p->last_ma_id ? p->last_ma_id : ++p->serial;
        p->last_ma_id = p->ma.ma_id;
    } else {
        p->td.version = ++p->serial;
    }
    if (write_flush(p, t, t == BC_DDS_MOVEMENT_AUTHORITY ? (void *)&p->ma : (void *)&p->td, name,
                    true) < 0)
        return -1;
    printf("published %s\n", name);
    fflush(stdout);
    return 0;
}

/* The feed sample k at time since the start: 30 km/h from 1850 m. */
static void feed_sample(pub *p, uint32_t k, double since_s)
{
    const double v = 30.0 * kmh, front = 1850.0 + v * since_s;
    int64_t now = wall_ns();
    bc_dds_sample_init(&p->dds, BC_DDS_SPEED_POSITION, &p->sp);
    p->sp.source_time_ns = now;
    p->sp.counter = k;
    p->sp.d_est_front_m = front;
    p->sp.d_min_safe_front_m = front - 2.0;
    p->sp.d_max_safe_front_m = front + 2.0;
    p->sp.v_mps = v;
    p->sp.a_mps2 = 0.0;
    p->sp.quality = brakecurve_QUALITY_VALID;
    p->sp.flags = brakecurve_SP_FLAG_SIMULATED;
    bc_dds_sample_init(&p->dds, BC_DDS_BRAKE_PIPE, &p->bp);
    p->bp.source_time_ns = now;
    p->bp.counter = k;
    p->bp.p_kpa = 500.0;
}

/* The feed with the cases injected from inject_at_s on. */
static int run_feed(pub *p, double feed_s, double inject_at_s, char **cases, int n_cases)
{
    const int64_t t0 = mono_ns();
    uint32_t k = 0, kb = 0;
    int next = 0;
    for (;;) {
        double since = (double)(mono_ns() - t0) * 1e-9;
        if (since >= feed_s)
            break;
        feed_sample(p, k++, since);
        p->bp.counter = kb++;
        if (write_flush(p, BC_DDS_SPEED_POSITION, &p->sp, "feed", false) < 0 ||
            write_flush(p, BC_DDS_BRAKE_PIPE, &p->bp, "feed", false) < 0)
            return -1;
        if (next < n_cases && since >= inject_at_s) {
            const char *name = cases[next++];
            dds_sleepfor(DDS_MSECS(75));
            p->fsp = p->sp;
            p->fbp = p->bp;
            int64_t now = wall_ns();
            p->fsp.source_time_ns = p->fbp.source_time_ns = now;
            /* the fault sample comes next in its sender's sequence */
            p->fsp.counter = k;
            p->fbp.counter = kb;
            int t = make_feed_case(name, now, &p->fsp, &p->fbp);
            int rc;
            if (t == BC_DDS_SPEED_POSITION) {
                if (strcmp(name, "sp-counter-ahead") != 0)
                    k++;
                rc = write_flush(p, BC_DDS_SPEED_POSITION, &p->fsp, name, false);
            } else if (t == BC_DDS_BRAKE_PIPE) {
                kb++;
                rc = write_flush(p, BC_DDS_BRAKE_PIPE, &p->fbp, name, false);
            } else {
                rc = publish_case(p, name); /* prints its own line */
            }
            if (rc < 0)
                return -1;
            if (t >= 0) {
                printf("published %s\n", name);
                fflush(stdout);
            }
            dds_sleepfor(DDS_MSECS(225));
            continue;
        }
        dds_sleepfor(DDS_MSECS(150));
    }
    return 0;
}

int main(int argc, char **argv)
{
    const char *train = NULL;
    long domain = -1;
    double gap_s = 0.5, linger_s = 0.0, match_s = 30.0, feed_s = 0.0, inject_at_s = 1.0;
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
        } else if (strcmp(argv[i], "--feed-s") == 0 && i + 1 < argc) {
            feed_s = strtod(argv[++i], NULL);
        } else if (strcmp(argv[i], "--inject-at-s") == 0 && i + 1 < argc) {
            inject_at_s = strtod(argv[++i], NULL);
        } else {
            first_case = i;
            break;
        }
    }
    if (train == NULL || domain < 0 || gap_s < 0 || linger_s < 0 || !(match_s > 0) ||
        flood_td < 0 || flood_sp < 0 || flood_trains < 0 || feed_s < 0 ||
        (first_case == argc && flood_td == 0 && flood_sp == 0 && feed_s == 0.0)) {
        fprintf(stderr, "dds_pub_inputs: needs --domain N --train-id ID and a CASE, a flood or "
                        "--feed-s\n");
        return 2;
    }
    static pub p;
    for (int i = first_case; i < argc; i++) {
        brakecurve_SpeedPosition sp = {0};
        brakecurve_BrakePipe bp = {0};
        if (make_case(argv[i], &p.ma, &p.td) < 0 &&
            (feed_s == 0.0 || make_feed_case(argv[i], 0, &sp, &bp) < 0)) {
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
    if (flood_sp > 0 || feed_s > 0.0)
        cfg.writers |= BC_DDS_BIT(BC_DDS_SPEED_POSITION);
    if (feed_s > 0.0)
        cfg.writers |= BC_DDS_BIT(BC_DDS_BRAKE_PIPE);
    static bc_dds_security sec;
    char err[BC_DDS_SECURITY_PATH_MAX + 200];
    if (security && bc_dds_config_secure(&cfg, security, &sec, err, sizeof err) < 0) {
        fprintf(stderr, "dds_pub_inputs: --security %s: %s\n", security, err);
        return 1;
    }
    int rc = bc_dds_open(&p.dds, &cfg);
    if (rc < 0) {
        fprintf(stderr, "dds_pub_inputs: open: %s\n", strerror(-rc));
        return 1;
    }
    int status = 1;
    const int64_t match_ns = (int64_t)(match_s * 1e9);
    if (bc_dds_wait_matched(&p.dds, BC_DDS_MOVEMENT_AUTHORITY, 1, match_ns) < 0 ||
        bc_dds_wait_matched(&p.dds, BC_DDS_TRAIN_DATA, 1, match_ns) < 0 ||
        ((flood_sp > 0 || feed_s > 0.0) &&
         bc_dds_wait_matched(&p.dds, BC_DDS_SPEED_POSITION, 1, match_ns) < 0)) {
        fprintf(stderr, "dds_pub_inputs: no reader matched within %g s\n", match_s);
        goto out;
    }
    if (flood_td > 0) {
        if ((rc = flood(&p.dds, BC_DDS_TRAIN_DATA, flood_td, flood_td)) < 0) {
            fprintf(stderr, "dds_pub_inputs: flood TrainData: %s\n", strerror(-rc));
            goto out;
        }
        printf("flooded %ld TrainData\n", flood_td);
        fflush(stdout);
    }
    if (flood_sp > 0) {
        if ((rc = flood(&p.dds, BC_DDS_SPEED_POSITION, flood_sp,
                        flood_trains > 0 ? flood_trains : flood_sp)) < 0) {
            fprintf(stderr, "dds_pub_inputs: flood SpeedPosition: %s\n", strerror(-rc));
            goto out;
        }
        printf("flooded %ld SpeedPosition\n", flood_sp);
        fflush(stdout);
    }
    if (feed_s > 0.0) {
        /* the writer sees the reader before the reader has the writer: let
         * discovery settle, so that the feed's first sample is not lost */
        dds_sleepfor(DDS_MSECS(500));
        if (run_feed(&p, feed_s, inject_at_s, argv + first_case, argc - first_case) < 0)
            goto out;
    } else {
        for (int i = first_case; i < argc; i++) {
            if (publish_case(&p, argv[i]) < 0)
                goto out;
            dds_sleepfor((dds_duration_t)(gap_s * 1e9));
        }
    }
    if (linger_s > 0)
        dds_sleepfor((dds_duration_t)(linger_s * 1e9));
    status = 0;
    if (feed_s > 0.0)
        printf("sent_speed_position=%lu\nsent_brake_pipe=%lu\nsent_movement_authority=%lu\n"
               "sent_train_data=%lu\n",
               p.sent[BC_DDS_SPEED_POSITION], p.sent[BC_DDS_BRAKE_PIPE],
               p.sent[BC_DDS_MOVEMENT_AUTHORITY], p.sent[BC_DDS_TRAIN_DATA]);
out:
    bc_dds_close(&p.dds);
    return status;
}
