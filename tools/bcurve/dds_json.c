/* DDS samples as JSON (dds_json.h). */
#include "dds_json.h"

#include <math.h>
#include <string.h>

#include "etcs/onboard.h"
#include "etcs/supervise.h"

static const char *const target_kinds[] = {"eoa_svl", "loa", "mrsp"};
static const char *const release_kinds[] = {"none", "fixed", "national", "onboard"};
static const char *const model_sources[] = {"lambda", "gamma", "physics"};
static const char *const qualities[] = {"valid", "degraded", "invalid"};

/* The name of enum value v of a table of n, "?" out of range. */
static const char *name_of(const char *const *names, size_t n, unsigned v)
{
    return v < n ? names[v] : "?";
}
#define NAME(tab, v) name_of((tab), sizeof(tab) / sizeof(tab)[0], (unsigned)(v))

const char *bc_dds_json_topic(bc_dds_topic t)
{
    const char *n = bc_dds_topic_name(t);
    const char *slash = strchr(n, '/');
    return slash ? slash + 1 : n;
}

static void set_real(json_t *o, const char *key, double v)
{
    json_object_set_new(o, key, isfinite(v) ? json_real(v) : json_null());
}

static void set_int(json_t *o, const char *key, json_int_t v)
{
    json_object_set_new(o, key, json_integer(v));
}

static void set_str(json_t *o, const char *key, const char *s)
{
    json_object_set_new(o, key, json_string(s));
}

static void limits(json_t *o, const brakecurve_SupervisionLimits *s)
{
    set_int(o, "cycle", (json_int_t)s->cycle);
    set_int(o, "input_time_ns", s->input_time_ns);
    set_int(o, "output_time_ns", s->output_time_ns);
    set_int(o, "curves_version", s->curves_version);
    set_str(o, "monitoring", bc_sup_monitoring_name((bc_sup_monitoring)s->monitoring));
    set_str(o, "status", bc_sup_status_name((bc_sup_status)s->status));
    set_str(o, "safe_reason", bc_safe_reason_name((bc_safe_reason)s->safe_reason));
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
    set_int(o, "mrdt_index", s->mrdt_index);
    set_real(o, "d_est_front_m", s->d_est_front_m);
    set_real(o, "d_min_safe_front_m", s->d_min_safe_front_m);
    set_real(o, "d_max_safe_front_m", s->d_max_safe_front_m);
    set_real(o, "target_location_m", s->target_location_m);
}

static void health(json_t *o, const brakecurve_Health *h)
{
    set_int(o, "output_time_ns", h->output_time_ns);
    set_int(o, "last_cycle", (json_int_t)h->last_cycle);
    set_int(o, "cycle_overruns", (json_int_t)h->cycle_overruns);
    set_int(o, "stats_cycles", h->stats_cycles);
    set_int(o, "cycle_time_min_us", h->cycle_time_min_us);
    set_int(o, "cycle_time_median_us", h->cycle_time_median_us);
    set_int(o, "cycle_time_p99_us", h->cycle_time_p99_us);
    set_int(o, "cycle_time_max_us", h->cycle_time_max_us);
    json_t *inputs = json_object();
    for (int k = 0; k < brakecurve_INPUT_KIND_COUNT; k++) {
        const brakecurve_InputHealth *in = &h->inputs[k];
        json_t *j = json_object();
        set_int(j, "age_ns", in->age_ns);
        set_int(j, "accepted", (json_int_t)in->accepted);
        json_t *rej = json_object();
        for (int r = 0; r < brakecurve_REJECT_REASON_COUNT; r++)
            set_int(rej, bc_dds_reject_reason_name(r), (json_int_t)in->rejected[r]);
        json_object_set_new(j, "rejected", rej);
        set_int(j, "lost", (json_int_t)in->lost);
        set_int(j, "superseded", (json_int_t)in->superseded);
        json_object_set_new(inputs, bc_dds_input_kind_name(k), j);
    }
    json_object_set_new(o, "inputs", inputs);
}

static void curves(json_t *o, const brakecurve_BrakingCurves *c)
{
    set_int(o, "curves_version", c->curves_version);
    set_int(o, "cycle", (json_int_t)c->cycle);
    set_int(o, "output_time_ns", c->output_time_ns);
    set_str(o, "model_source", NAME(model_sources, c->model_source));
    set_real(o, "confidence_level_pct", c->confidence_level_pct);
    json_t *targets = json_array();
    for (uint32_t i = 0; i < c->n_targets && i < brakecurve_CURVES_MAX_TARGETS; i++) {
        const brakecurve_TargetCurves *t = &c->targets[i];
        json_t *j = json_object();
        set_str(j, "kind", NAME(target_kinds, t->kind));
        set_real(j, "location_m", t->location_m);
        set_real(j, "v_target_mps", t->v_target_mps);
        json_t *pts = json_array();
        for (uint32_t k = 0; k < t->n_points && k < brakecurve_CURVE_MAX_POINTS; k++) {
            const brakecurve_CurvePoint *p = &t->points[k];
            json_t *q = json_object();
            set_real(q, "v_mps", p->v_mps);
            set_real(q, "ebd_m", p->ebd_m);
            set_real(q, "ebi_m", p->ebi_m);
            set_real(q, "sbd_m", p->sbd_m);
            set_real(q, "sbi_m", p->sbi_m);
            set_real(q, "w_m", p->w_m);
            set_real(q, "p_m", p->p_m);
            set_real(q, "i_m", p->i_m);
            json_array_append_new(pts, q);
        }
        json_object_set_new(j, "points", pts);
        json_array_append_new(targets, j);
    }
    json_object_set_new(o, "targets", targets);
}

static json_t *profiles(const brakecurve_GradientElem *g, uint32_t ng, const brakecurve_MrspElem *m,
                        uint32_t nm, json_t *o)
{
    json_t *ga = json_array(), *ma = json_array();
    for (uint32_t i = 0; i < ng && i < brakecurve_PROFILE_MAX; i++) {
        json_t *j = json_object();
        set_real(j, "from_m", g[i].from_m);
        set_real(j, "permille", g[i].permille);
        json_array_append_new(ga, j);
    }
    for (uint32_t i = 0; i < nm && i < brakecurve_PROFILE_MAX; i++) {
        json_t *j = json_object();
        set_real(j, "from_m", m[i].from_m);
        set_real(j, "speed_mps", m[i].speed_mps);
        json_array_append_new(ma, j);
    }
    json_object_set_new(o, "gradients", ga);
    json_object_set_new(o, "mrsp", ma);
    return o;
}

static void track(json_t *o, const brakecurve_TrackProfile *t)
{
    set_int(o, "curves_version", t->curves_version);
    set_int(o, "cycle", (json_int_t)t->cycle);
    set_int(o, "output_time_ns", t->output_time_ns);
    set_int(o, "level", t->level);
    set_str(o, "target_kind", NAME(target_kinds, t->target_kind));
    set_real(o, "eoa_m", t->eoa_m);
    set_real(o, "svl_m", t->svl_m);
    set_real(o, "v_target_mps", t->v_target_mps);
    set_str(o, "release_kind", NAME(release_kinds, t->release_kind));
    profiles(t->gradients, t->n_gradients, t->mrsp, t->n_mrsp, o);
}

static void authority(json_t *o, const brakecurve_MovementAuthority *m)
{
    set_int(o, "source_time_ns", m->source_time_ns);
    set_int(o, "ma_id", m->ma_id);
    set_int(o, "level", m->level);
    set_real(o, "eoa_m", m->eoa_m);
    set_real(o, "svl_m", m->svl_m);
    set_str(o, "release_kind", NAME(release_kinds, m->release_kind));
    set_real(o, "v_release_mps", m->v_release_mps);
    json_t *ta = json_array();
    for (uint32_t i = 0; i < m->n_targets && i < brakecurve_MA_MAX_TARGETS; i++) {
        json_t *j = json_object();
        set_str(j, "kind", NAME(target_kinds, m->targets[i].kind));
        set_real(j, "location_m", m->targets[i].location_m);
        set_real(j, "v_target_mps", m->targets[i].v_target_mps);
        json_array_append_new(ta, j);
    }
    json_object_set_new(o, "targets", ta);
    profiles(m->gradients, m->n_gradients, m->mrsp, m->n_mrsp, o);
}

static void speed_position(json_t *o, const brakecurve_SpeedPosition *s)
{
    set_int(o, "source_time_ns", s->source_time_ns);
    set_int(o, "counter", s->counter);
    set_real(o, "d_est_front_m", s->d_est_front_m);
    set_real(o, "d_min_safe_front_m", s->d_min_safe_front_m);
    set_real(o, "d_max_safe_front_m", s->d_max_safe_front_m);
    set_real(o, "v_mps", s->v_mps);
    set_real(o, "a_mps2", s->a_mps2);
    set_str(o, "quality", NAME(qualities, s->quality));
    set_int(o, "flags", s->flags);
}

json_t *bc_dds_json(bc_dds_topic t, const void *sample, const bc_dds_sample_info *info)
{
    json_t *o = json_object();
    if (!o)
        return NULL;
    set_str(o, "topic", bc_dds_json_topic(t));
    set_str(o, "train_id", (const char *)sample); /* train_id first, NUL-terminated (take) */
    switch (t) {
    case BC_DDS_SUPERVISION_LIMITS:
        limits(o, sample);
        break;
    case BC_DDS_HEALTH:
        health(o, sample);
        break;
    case BC_DDS_BRAKING_CURVES:
        curves(o, sample);
        break;
    case BC_DDS_TRACK_PROFILE:
        track(o, sample);
        break;
    case BC_DDS_MOVEMENT_AUTHORITY:
        authority(o, sample);
        break;
    case BC_DDS_SPEED_POSITION:
        speed_position(o, sample);
        break;
    default:
        json_decref(o);
        return NULL;
    }
    /* the writer's DDS timestamp (wall clock; the display's latency figure):
     * "source_time_ns" on the outputs, which have no field of that name,
     * "dds_source_time_ns" on the inputs, whose source_time_ns is theirs */
    if (info)
        set_int(o,
                t == BC_DDS_SPEED_POSITION || t == BC_DDS_MOVEMENT_AUTHORITY ? "dds_source_time_ns"
                                                                             : "source_time_ns",
                info->source_time_ns);
    return o;
}
