/* DDS publication of brakecurved (docs/dds.md): SupervisionLimits every
 * cycle, BrakingCurves and TrackProfile when they change, Health about
 * once per second.
 *
 * The loop thread builds the samples in a ring of static slots; a writer
 * thread of its own (normal scheduling) takes them in order and calls
 * dds_write, which allocates inside Cyclone DDS (serialisation). So the
 * fixed-step loop itself allocates nothing and never waits for the
 * network (docs/daemon.md, "Publication thread"). A full ring (the writer
 * more than BC_PUBLISH_RING samples behind) drops the newest sample and
 * counts it in a real-time run; in an as-fast-as-possible replay the loop
 * waits for a free slot instead, so that no sample is lost. */
#include <errno.h>
#include <math.h>
#include <pthread.h>
#include <semaphore.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "daemon.h"
#include "ddsio/dds.h"
#include "ddsio/dds_security.h"
#include "stats/sort.h"

#define BC_PUBLISH_RING 16

/* Health copies the latch's counters by index: its enums are the IDL's
 * value for value (checked in lib/ddsio/dds.c). */

typedef struct slot {
    bc_dds_topic topic; /* BC_DDS_TOPICS: stop the writer */
    union {
        brakecurve_SupervisionLimits limits;
        brakecurve_BrakingCurves curves;
        brakecurve_Health health;
        brakecurve_TrackProfile track;
    } u;
} slot;

/* One daemon per process: the ring is the process's static storage. */
static slot ring[BC_PUBLISH_RING];
static unsigned ring_head, ring_tail; /* producer's and writer's own */
static sem_t ring_items, ring_space;
static pthread_t writer_thread;
static bool writer_running;
static atomic_ulong publish_dropped, publish_failed;

static void *writer_main(void *arg)
{
    bc_dds *dds = arg;
    for (;;) {
        while (sem_wait(&ring_items) < 0 && errno == EINTR)
            ;
        slot *sl = &ring[ring_tail % BC_PUBLISH_RING];
        if (sl->topic == BC_DDS_TOPICS)
            return NULL;
        if (bc_dds_write(dds, sl->topic, &sl->u) < 0)
            atomic_fetch_add(&publish_failed, 1);
        ring_tail++;
        sem_post(&ring_space);
    }
}

/* A free slot for the loop thread, or NULL (ring full in a real-time run:
 * the sample is dropped and counted). */
static slot *slot_acquire(const bc_daemon *d)
{
    if (d->as_fast_as_possible) {
        while (sem_wait(&ring_space) < 0 && errno == EINTR)
            ;
    } else if (sem_trywait(&ring_space) < 0) {
        atomic_fetch_add(&publish_dropped, 1);
        return NULL;
    }
    return &ring[ring_head % BC_PUBLISH_RING];
}

static void slot_commit(slot *sl, bc_dds_topic topic)
{
    sl->topic = topic;
    ring_head++;
    sem_post(&ring_items); /* a release: the writer sees the filled slot */
}

unsigned long bc_publish_dropped(void)
{
    return atomic_load(&publish_dropped);
}

unsigned long bc_publish_failed(void)
{
    return atomic_load(&publish_failed);
}

/* dds.security of the configuration as the DDS module's documents, checked
 * with a message naming the key and the file. Returns 0 or -1. */
static int security_of(const bc_daemon_dds_security *cs, bc_dds_security *ret, char *err,
                       size_t errlen)
{
    const char *const docs[BC_DDS_SEC_DOCUMENTS] = {
        [BC_DDS_SEC_IDENTITY_CA] = cs->identity_ca,
        [BC_DDS_SEC_IDENTITY_CERT] = cs->identity_certificate,
        [BC_DDS_SEC_PRIVATE_KEY] = cs->private_key,
        [BC_DDS_SEC_PERMISSIONS_CA] = cs->permissions_ca,
        [BC_DDS_SEC_GOVERNANCE] = cs->governance,
        [BC_DDS_SEC_PERMISSIONS] = cs->permissions,
    };
    _Static_assert(BC_DDS_SECURITY_PATH_MAX == BC_DAEMON_PATH_MAX, "same path sizes");
    memset(ret, 0, sizeof *ret);
    for (int i = 0; i < BC_DDS_SEC_DOCUMENTS; i++)
        memcpy(ret->path[i], docs[i], BC_DAEMON_PATH_MAX);
    memcpy(ret->plugin_dir, cs->plugin_dir, BC_DAEMON_PATH_MAX);
    char why[BC_DAEMON_PATH_MAX + 200];
    if (bc_dds_security_check(ret, why, sizeof why) == 0)
        return 0;
    snprintf(err, errlen, "%s; DDS Security is configured: not starting", why);
    return -1;
}

int bc_publish_open(bc_daemon *d, char *err, size_t errlen)
{
    static bc_dds_security sec;
    if (d->cfg.dds_security.enabled && security_of(&d->cfg.dds_security, &sec, err, errlen) < 0)
        return -1;
    bc_dds *dds = calloc(1, sizeof *dds);
    if (!dds) {
        snprintf(err, errlen, "out of memory");
        return -1;
    }
    bc_dds_config c;
    bc_dds_config_default(&c);
    c.train_id = d->cfg.train_id;
    c.domain_id = d->cfg.dds_domain;
    /* inputs.dds: the odometry, brake pipe, train data and MA of this train
     * (docs/daemon.md) */
    c.readers = d->cfg.dds_inputs ? BC_DDS_INPUTS : 0;
    c.security = d->cfg.dds_security.enabled ? &sec : NULL;
    int rc = bc_dds_open(dds, &c);
    if (rc == -EACCES) {
        snprintf(err, errlen,
                 "DDS Security: Cyclone DDS refused the participant of domain %d (its message "
                 "above names the document: a signature not by the permissions CA, a "
                 "certificate not by the identity CA, a subject without a grant, a validity, "
                 "a domain or a topic the documents do not allow); not starting",
                 d->cfg.dds_domain);
        free(dds);
        return -1;
    }
    if (rc < 0) {
        snprintf(err, errlen,
                 "DDS domain %d: cannot create the participant (%d); check "
                 "CYCLONEDDS_URI",
                 d->cfg.dds_domain, rc);
        free(dds);
        return -1;
    }
    d->dds = dds;
    ring_head = ring_tail = 0;
    sem_init(&ring_items, 0, 0);
    sem_init(&ring_space, 0, BC_PUBLISH_RING);
    /* normal scheduling, whatever the loop thread's (SCHED_FIFO) */
    pthread_attr_t attr;
    pthread_attr_init(&attr);
    pthread_attr_setinheritsched(&attr, PTHREAD_EXPLICIT_SCHED);
    pthread_attr_setschedpolicy(&attr, SCHED_OTHER);
    struct sched_param sp = {0};
    pthread_attr_setschedparam(&attr, &sp);
    rc = pthread_create(&writer_thread, &attr, writer_main, dds);
    pthread_attr_destroy(&attr);
    if (rc != 0) {
        snprintf(err, errlen, "cannot start the DDS writer thread: %s", strerror(rc));
        bc_dds_close(dds);
        free(dds);
        d->dds = NULL;
        return -1;
    }
    writer_running = true;
    return 0;
}

void bc_publish_close(bc_daemon *d)
{
    if (!d->dds)
        return;
    if (writer_running) { /* the samples queued before are written first */
        while (sem_wait(&ring_space) < 0 && errno == EINTR)
            ;
        slot_commit(&ring[ring_head % BC_PUBLISH_RING], BC_DDS_TOPICS);
        pthread_join(writer_thread, NULL);
        writer_running = false;
        sem_destroy(&ring_items);
        sem_destroy(&ring_space);
    }
    unsigned long foreign = 0;
    for (int t = 0; t < BC_DDS_TOPICS; t++)
        foreign += bc_dds_foreign_dropped(d->dds, (bc_dds_topic)t);
    if (foreign > 0)
        fprintf(stderr,
                "brakecurved: DDS: %lu samples of other trains dropped by the train-id filter\n",
                foreign);
    bc_dds_close(d->dds);
    free(d->dds);
    d->dds = NULL;
}

static void publish_curves(bc_daemon *d, bc_dds *dds, int64_t now_ns)
{
    slot *sl = slot_acquire(d);
    if (!sl)
        return;
    brakecurve_BrakingCurves *c = &sl->u.curves;
    bc_dds_sample_init(dds, BC_DDS_BRAKING_CURVES, c);
    const bc_onboard *ob = d->ob;
    c->curves_version = d->curves_version;
    c->cycle = ob->cycle;
    c->output_time_ns = bc_daemon_epoch_ns(d, now_ns);
    c->model_source = (brakecurve_ModelSource)d->model_source;
    c->confidence_level_pct = d->confidence_level_pct;
    int n = ob->n_targets < brakecurve_CURVES_MAX_TARGETS ? ob->n_targets
                                                          : brakecurve_CURVES_MAX_TARGETS;
    c->n_targets = (uint32_t)n;
    for (int i = 0; i < n; i++) {
        brakecurve_TargetCurves *t = &c->targets[i];
        const bc_target *bt = &ob->targets[i];
        t->kind = (brakecurve_TargetKind)bt->kind;
        t->location_m = bc_onboard_target_location_m(ob, i);
        t->v_target_mps = bt->speed_mps;
        bc_curve_point pts[brakecurve_CURVE_MAX_POINTS];
        int k =
            bc_onboard_sample_curves(ob, i, bc_kmh_to_mps(5.0), brakecurve_CURVE_MAX_POINTS, pts);
        t->n_points = k > 0 ? (uint32_t)k : 0;
        for (int j = 0; j < k; j++)
            t->points[j] =
                (brakecurve_CurvePoint){pts[j].v_mps, pts[j].ebd_m, pts[j].ebi_m, pts[j].sbd_m,
                                        pts[j].sbi_m, pts[j].w_m,   pts[j].p_m,   pts[j].i_m};
    }
    slot_commit(sl, BC_DDS_BRAKING_CURVES);
}

/* The track of the onboard cycle (its movement authority's profiles). */
static void publish_track(bc_daemon *d, bc_dds *dds, int64_t now_ns)
{
    slot *sl = slot_acquire(d);
    if (!sl)
        return;
    brakecurve_TrackProfile *t = &sl->u.track;
    bc_dds_sample_init(dds, BC_DDS_TRACK_PROFILE, t);
    const bc_track *tr = &d->ob->sc.track;
    t->curves_version = d->curves_version;
    t->cycle = d->ob->cycle;
    t->output_time_ns = bc_daemon_epoch_ns(d, now_ns);
    t->level = tr->level;
    t->target_kind = (brakecurve_TargetKind)tr->target.kind;
    bool eoa = tr->target.kind == BC_TARGET_EOA_SVL;
    t->eoa_m = eoa ? tr->target.eoa_m : tr->target.location_m;
    t->svl_m = eoa ? tr->target.svl_m : NAN;
    t->v_target_mps = eoa ? 0.0 : tr->target.speed_mps;
    t->release_kind = (brakecurve_ReleaseKind)tr->release.kind;
    int ng = tr->n_gradients < brakecurve_PROFILE_MAX ? tr->n_gradients : brakecurve_PROFILE_MAX;
    int nm = tr->n_mrsp < brakecurve_PROFILE_MAX ? tr->n_mrsp : brakecurve_PROFILE_MAX;
    t->n_gradients = ng > 0 ? (uint32_t)ng : 0;
    t->n_mrsp = nm > 0 ? (uint32_t)nm : 0;
    for (int i = 0; i < ng; i++)
        t->gradients[i] =
            (brakecurve_GradientElem){tr->gradients[i].from_m, tr->gradients[i].permille};
    for (int i = 0; i < nm; i++)
        t->mrsp[i] = (brakecurve_MrspElem){tr->mrsp[i].from_m, tr->mrsp[i].speed_mps};
    slot_commit(sl, BC_DDS_TRACK_PROFILE);
}

static void publish_health(bc_daemon *d, bc_dds *dds, int64_t now_ns)
{
    slot *sl = slot_acquire(d);
    if (!sl)
        return;
    brakecurve_Health *h = &sl->u.health;
    bc_dds_sample_init(dds, BC_DDS_HEALTH, h);
    h->output_time_ns = bc_daemon_epoch_ns(d, now_ns);
    h->last_cycle = d->ob->cycle;
    h->cycle_overruns = d->cycle_stats.overruns;
    bc_cycle_summary cs;
    bc_cycle_stats_summarize(&d->cycle_stats, &cs);
    h->stats_cycles = cs.n;
    h->cycle_time_min_us = cs.min_us;
    h->cycle_time_median_us = cs.median_us;
    h->cycle_time_p99_us = cs.p99_us;
    h->cycle_time_max_us = cs.max_us;
    for (int k = 0; k < BC_INPUT_KINDS && k < brakecurve_INPUT_KIND_COUNT; k++) {
        const bc_input_stats *s = &d->latch.stats[k];
        h->inputs[k].age_ns = s->accepted ? now_ns - s->last_ns : -1;
        h->inputs[k].accepted = s->accepted;
        for (int r = 0; r < BC_REJECT_REASONS && r < brakecurve_REJECT_REASON_COUNT; r++)
            h->inputs[k].rejected[r] = s->rejected[r];
        h->inputs[k].lost = s->lost;
        h->inputs[k].superseded = s->superseded;
    }
    slot_commit(sl, BC_DDS_HEALTH);
}

void bc_publish_cycle(bc_daemon *d, int64_t now_ns, const bc_onboard_output *o)
{
    bc_dds *dds = d->dds;
    if (!dds)
        return;
    if (o->curves_changed) {
        publish_curves(d, dds, now_ns);
        publish_track(d, dds, now_ns);
    }
    slot *sl = slot_acquire(d);
    if (sl) {
        brakecurve_SupervisionLimits *l = &sl->u.limits;
        bc_dds_sample_init(dds, BC_DDS_SUPERVISION_LIMITS, l);
        l->cycle = o->cycle;
        l->input_time_ns = d->latch.have_speed ? bc_daemon_epoch_ns(d, d->latch.speed_ns) : 0;
        l->output_time_ns = bc_daemon_epoch_ns(d, now_ns);
        l->curves_version = d->curves_version;
        l->monitoring = (brakecurve_Monitoring)o->monitoring;
        l->status = (brakecurve_SupervisionStatus)o->status;
        l->safe_reason = (brakecurve_SafeReason)o->safe_reason;
        l->warning = o->warning;
        l->tco = o->tco;
        l->sb = o->sb;
        l->eb = o->eb;
        l->v_est_mps = d->latch.have_speed ? d->latch.v_mps : NAN;
        l->v_mrsp_mps = o->v_mrsp_mps;
        l->v_permitted_mps = o->v_permitted_mps;
        l->v_warning_mps = o->v_warning_mps;
        l->v_sbi_mps = o->v_sbi_mps;
        l->v_ebi_mps = o->v_ebi_mps;
        l->v_release_mps = o->v_release_mps;
        l->v_target_mps = o->v_target_mps;
        l->target_distance_m = o->target_distance_m;
        l->indication_distance_m = o->indication_distance_m;
        l->mrdt_index = o->mrdt;
        bc_daemon_front(d, &l->d_est_front_m, &l->d_min_safe_front_m, &l->d_max_safe_front_m);
        l->target_location_m = o->mrdt >= 0 ? bc_onboard_target_location_m(d->ob, o->mrdt) : NAN;
        slot_commit(sl, BC_DDS_SUPERVISION_LIMITS);
    }
    if (o->cycle % (uint64_t)(1000 / d->cfg.cycle_ms) == 1)
        publish_health(d, dds, now_ns);
}
