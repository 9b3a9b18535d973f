/* The input latch (etcs/latch.h): validation, ageing and counting of every
 * input, once for every transport. */
#include "etcs/latch.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "physics/units.h"

static const char *const reject_names[BC_REJECT_REASONS] = {
    "stale",          "out_of_range", "nan",     "crc",   "counter",     "can_error", "bus_off",
    "publisher_gone", "parse",        "delayed", "clock", "implausible", "enum",
};

static const char *const kind_names[BC_INPUT_KINDS] = {
    "speed_position", "brake_pipe", "train_data", "movement_authority", "can",
};

const char *bc_reject_reason_name(bc_reject_reason r)
{
    return (r >= 0 && r < BC_REJECT_REASONS) ? reject_names[r] : "?";
}

const char *bc_input_kind_name(bc_input_kind k)
{
    return (k >= 0 && k < BC_INPUT_KINDS) ? kind_names[k] : "?";
}

bool bc_input_speed_ok(double v_mps)
{
    return isfinite(v_mps) && v_mps >= 0.0 && v_mps < bc_kmh_to_mps(BC_INPUT_MAX_SPEED_KMH);
}

bool bc_input_accel_ok(double a_mps2)
{
    return isfinite(a_mps2) && fabs(a_mps2) < BC_INPUT_MAX_ABS_ACCEL_MPS2;
}

bool bc_input_location_ok(double x_m)
{
    return isfinite(x_m) && fabs(x_m) < BC_INPUT_MAX_ABS_LOCATION_M;
}

static bool confidence_ok(double c_m)
{
    return c_m >= 0.0 && c_m <= BC_INPUT_MAX_CONFIDENCE_M;
}

static bool pressure_ok(double p_kpa)
{
    return p_kpa >= 0.0 && p_kpa <= BC_INPUT_MAX_PRESSURE_KPA;
}

void bc_latch_config_default(bc_latch_config *ret)
{
    ret->max_age_s = 0.5;
    ret->max_clock_diff_s = 0.2;
    ret->seq_window = 3;
    ret->dds_seq_window = 16;
    ret->resync_frames = 3;
    ret->tolerance_m = 5.0;
    ret->max_accel_mps2 = 5.0;
    ret->standstill_mps = bc_kmh_to_mps(0.05);
}

int bc_latch_init(bc_latch *l, const bc_latch_config *cfg)
{
    if (!l)
        return -EINVAL;
    memset(l, 0, sizeof *l);
    if (cfg)
        l->cfg = *cfg;
    else
        bc_latch_config_default(&l->cfg);
    if (l->cfg.seq_window < 1)
        l->cfg.seq_window = 1;
    if (l->cfg.dds_seq_window < 1)
        l->cfg.dds_seq_window = 1;
    if (l->cfg.resync_frames < 2)
        l->cfg.resync_frames = 2;
    for (int k = 0; k < BC_INPUT_KINDS; k++)
        l->stats[k].last_ns = INT64_MIN;
    return 0;
}

static bc_input_kind kind_of(bc_input_source s)
{
    switch (s) {
    case BC_SOURCE_CAN_BRAKE:
    case BC_SOURCE_DDS_BRAKE_PIPE:
        return BC_INPUT_BRAKE_PIPE;
    case BC_SOURCE_DDS_TRAIN_DATA:
        return BC_INPUT_TRAIN_DATA;
    case BC_SOURCE_DDS_MOVEMENT_AUTHORITY:
        return BC_INPUT_MOVEMENT_AUTHORITY;
    default:
        return BC_INPUT_SPEED_POSITION;
    }
}

static bool is_odometry(bc_input_source s)
{
    return kind_of(s) == BC_INPUT_SPEED_POSITION;
}

void bc_latch_reject(bc_latch *l, bc_input_kind kind, bc_reject_reason r)
{
    if (l && kind >= 0 && kind < BC_INPUT_KINDS && r >= 0 && r < BC_REJECT_REASONS)
        l->stats[kind].rejected[r]++;
}

void bc_latch_accept(bc_latch *l, bc_input_kind kind, int64_t now_ns)
{
    if (!l || kind < 0 || kind >= BC_INPUT_KINDS)
        return;
    l->stats[kind].accepted++;
    l->stats[kind].last_ns = now_ns;
}

/* Count a rejection of the sample of meta m; returns 1. */
static int reject(bc_latch *l, const bc_input_meta *m, bc_reject_reason r, bc_reject_reason *ret)
{
    bc_latch_reject(l, kind_of(m->source), r);
    if (ret)
        *ret = r;
    return 1;
}

/* An odometry violation: the sample is rejected as implausible and the
 * safe reaction holds until standstill (bc_latch_cycle_inputs). */
static int violation(bc_latch *l, const bc_input_meta *m, int64_t t_ns, bc_reject_reason r,
                     bc_reject_reason *ret)
{
    l->implausible = true;
    l->plausible_since_ns = t_ns;
    l->implausible_events++;
    return reject(l, m, r, ret);
}

/* The sequence window of one source (EN 50159 repetition, deletion,
 * insertion, resequencing): the counter must advance by 1..k (k the window
 * plus the samples the transport superseded); the gap is counted as lost.
 * Anything else is rejected, and becomes the new sequence only after
 * resync_frames consecutive frames that advance from it with no accepted
 * frame between them, so that a single forged counter cannot lock the real
 * sender out. Returns true to accept. */
static bool sequence_ok(bc_latch *l, const bc_input_meta *m)
{
    bc_latch_seq *q = &l->seq[m->source];
    const uint32_t mask =
        m->counter_bits >= 32 ? UINT32_MAX : (UINT32_C(1) << m->counter_bits) - 1u;
    const uint32_t c = m->counter & mask;
    const uint32_t k =
        (m->counter_bits >= 32 ? l->cfg.dds_seq_window : l->cfg.seq_window) + m->superseded;
    if (!q->have) {
        q->have = true;
        q->last = c;
        return true;
    }
    uint32_t step = (c - q->last) & mask;
    /* a step must stay below half the counter's range to be "ahead" */
    if (step >= 1 && step <= k && step <= mask / 2u) {
        uint32_t gap = step - 1u;
        l->stats[kind_of(m->source)].lost += gap > m->superseded ? gap - m->superseded : 0u;
        q->last = c;
        q->have_candidate = false;
        return true;
    }
    uint32_t cstep = (c - q->candidate) & mask;
    if (q->have_candidate && cstep >= 1 && cstep <= k && cstep <= mask / 2u) {
        q->candidate = c;
        if (++q->run >= l->cfg.resync_frames) {
            q->last = c;
            q->have_candidate = false;
            return true;
        }
        return false;
    }
    q->have_candidate = true;
    q->candidate = c;
    q->run = 1;
    return false;
}

/* The transport's checks, common to every sample: CRC, a receive time that
 * does not step back, the sequence window, the source time's age and clock
 * difference. Returns 0 with the measurement time on the train's clock
 * in *t_ns, or 1 (counted). */
static int transport_ok(bc_latch *l, const bc_input_meta *m, int64_t *t_ns, bc_reject_reason *ret)
{
    if (m->crc == BC_CRC_BAD)
        return reject(l, m, BC_REJECT_CRC, ret);
    bc_latch_seq *q = &l->seq[m->source];
    if (q->have_rx && m->rx_ns < q->last_rx_ns) {
        if (is_odometry(m->source))
            return violation(l, m, q->last_rx_ns, BC_REJECT_CLOCK, ret);
        return reject(l, m, BC_REJECT_CLOCK, ret);
    }
    q->have_rx = true;
    q->last_rx_ns = m->rx_ns;
    /* the sequence before the source time: a late sample sent in sequence
     * takes its counter, so that the next one is not counted lost */
    if (m->counter_bits > 0 && !sequence_ok(l, m))
        return reject(l, m, BC_REJECT_COUNTER, ret);
    int64_t t = m->rx_ns;
    if (m->has_source_time) {
        /* in double: a sample dated 1970 must not overflow the difference */
        double age_s = ((double)m->rx_wall_ns - (double)m->source_time_ns) * 1e-9;
        if (age_s > l->cfg.max_age_s)
            return reject(l, m, BC_REJECT_DELAYED, ret);
        if (-age_s > l->cfg.max_clock_diff_s)
            return reject(l, m, BC_REJECT_CLOCK, ret);
        if (age_s > 0.0)
            t -= (int64_t)(age_s * 1e9);
    }
    *t_ns = t;
    return 0;
}

/* Valid and degraded data are usable; invalid and initialising are the
 * sender's own "do not use"; other values are no status at all. */
static int status_check(bc_latch *l, const bc_input_meta *m, int status, bc_reject_reason *ret)
{
    if (status < BC_INPUT_VALID || status > BC_INPUT_INITIALISING)
        return reject(l, m, BC_REJECT_ENUM, ret);
    if (status != BC_INPUT_VALID && status != BC_INPUT_DEGRADED)
        return reject(l, m, BC_REJECT_OUT_OF_RANGE, ret);
    return 0;
}

static int speed_values(bc_latch *l, const bc_input_meta *m, const bc_input_speed *s,
                        bc_reject_reason *ret)
{
    if (status_check(l, m, s->status, ret))
        return 1;
    if (!isfinite(s->v_mps) || !isfinite(s->a_mps2))
        return reject(l, m, BC_REJECT_NAN, ret);
    if (!bc_input_speed_ok(s->v_mps) || !bc_input_accel_ok(s->a_mps2))
        return reject(l, m, BC_REJECT_OUT_OF_RANGE, ret);
    return 0;
}

static int position_values(bc_latch *l, const bc_input_meta *m, const bc_input_position *p,
                           bc_reject_reason *ret)
{
    if (status_check(l, m, p->status, ret))
        return 1;
    if (!isfinite(p->front_m) || !isfinite(p->over_m) || !isfinite(p->under_m))
        return reject(l, m, BC_REJECT_NAN, ret);
    if (!bc_input_location_ok(p->front_m) || !confidence_ok(p->over_m) ||
        !confidence_ok(p->under_m))
        return reject(l, m, BC_REJECT_OUT_OF_RANGE, ret);
    return 0;
}

/* Physical plausibility of a speed at t: the change since the last
 * accepted speed within max_accel (plus the resolution), the reported
 * acceleration within max_accel. */
static bool speed_plausible(const bc_latch *l, const bc_input_speed *s, int64_t t_ns)
{
    if (fabs(s->a_mps2) > l->cfg.max_accel_mps2)
        return false;
    if (!l->have_speed)
        return true;
    double dt = (double)(t_ns - l->speed_ns) * 1e-9;
    if (dt < 0.0)
        return false;
    return fabs(s->v_mps - l->v_mps) <= l->cfg.max_accel_mps2 * dt + BC_LATCH_SPEED_STEP_MPS;
}

static void speed_latch(bc_latch *l, const bc_input_speed *s, int64_t t_ns)
{
    if (l->have_speed) {
        double dt = (double)(t_ns - l->speed_ns) * 1e-9;
        l->dist_m += 0.5 * (s->v_mps + l->v_mps) * dt;
    }
    l->have_speed = true;
    l->speed_ns = t_ns;
    l->v_mps = s->v_mps;
    l->a_mps2 = s->a_mps2;
}

/* The distance the integrated speed has run up to t (extrapolated from the
 * last speed). */
static double integrated_m(const bc_latch *l, int64_t t_ns)
{
    if (!l->have_speed)
        return 0.0;
    return l->dist_m + l->v_mps * (double)(t_ns - l->speed_ns) * 1e-9;
}

static void anchor_add(bc_latch *l, const bc_input_position *p, int64_t t_ns)
{
    int i = l->next_anchor;
    l->anchor[i].x_m = p->front_m;
    l->anchor[i].ci_m = fmax(p->over_m, p->under_m);
    l->anchor[i].dist_m = integrated_m(l, t_ns);
    l->next_anchor = (i + 1) % BC_LATCH_ANCHORS;
    if (l->n_anchors < BC_LATCH_ANCHORS)
        l->n_anchors++;
    l->anchor_ns = t_ns;
}

/* The position against the integrated speed since each reference: the
 * difference within both confidence intervals, the tolerance and the
 * speed sensor's relative accuracy of the distance run. Without a speed
 * yet (or at standstill after a violation) the references start again
 * from this position. */
static bool position_plausible(bc_latch *l, const bc_input_position *p, int64_t t_ns)
{
    bool stopped = l->have_speed && l->v_mps <= l->cfg.standstill_mps;
    if (l->n_anchors == 0 || !l->have_speed || (l->implausible && stopped)) {
        l->n_anchors = l->next_anchor = 0;
        anchor_add(l, p, t_ns);
        return true;
    }
    const double now_m = integrated_m(l, t_ns);
    const double ci = fmax(p->over_m, p->under_m);
    for (int i = 0; i < l->n_anchors; i++) {
        /* speeds are magnitudes: the distance run is the integral itself */
        double moved = now_m - l->anchor[i].dist_m;
        double allowed =
            ci + l->anchor[i].ci_m + l->cfg.tolerance_m + BC_LATCH_SPEED_REL_TOL * fabs(moved);
        if (!(fabs(p->front_m - l->anchor[i].x_m - moved) <= allowed))
            return false;
    }
    if ((double)(t_ns - l->anchor_ns) * 1e-9 >= BC_LATCH_ANCHOR_S)
        anchor_add(l, p, t_ns);
    return true;
}

static void position_latch(bc_latch *l, const bc_input_position *p, int64_t t_ns)
{
    l->have_position = true;
    l->position_ns = t_ns;
    l->front_m = p->front_m;
    l->over_m = p->over_m;
    l->under_m = p->under_m;
}

static void accepted(bc_latch *l, const bc_input_meta *m, int64_t t_ns)
{
    bc_latch_accept(l, kind_of(m->source), t_ns);
    l->stats[kind_of(m->source)].superseded += m->superseded;
}

int bc_latch_speed(bc_latch *l, const bc_input_meta *m, const bc_input_speed *s,
                   bc_reject_reason *ret_reason)
{
    return bc_latch_speed_position(l, m, s, NULL, ret_reason);
}

int bc_latch_position(bc_latch *l, const bc_input_meta *m, const bc_input_position *p,
                      bc_reject_reason *ret_reason)
{
    return bc_latch_speed_position(l, m, NULL, p, ret_reason);
}

int bc_latch_speed_position(bc_latch *l, const bc_input_meta *m, const bc_input_speed *s,
                            const bc_input_position *p, bc_reject_reason *ret_reason)
{
    if (!l || !m || (!s && !p) || m->source < 0 || m->source >= BC_SOURCES)
        return -EINVAL;
    int64_t t;
    if (transport_ok(l, m, &t, ret_reason))
        return 1;
    if ((s && speed_values(l, m, s, ret_reason)) || (p && position_values(l, m, p, ret_reason)))
        return 1;
    if (s && !speed_plausible(l, s, t))
        return violation(l, m, t, BC_REJECT_IMPLAUSIBLE, ret_reason);
    if (s)
        speed_latch(l, s, t);
    if (p && !position_plausible(l, p, t))
        return violation(l, m, t, BC_REJECT_IMPLAUSIBLE, ret_reason);
    if (p)
        position_latch(l, p, t);
    accepted(l, m, t);
    return 0;
}

int bc_latch_brake(bc_latch *l, const bc_input_meta *m, const bc_input_brake *b,
                   bc_reject_reason *ret_reason)
{
    if (!l || !m || !b || m->source < 0 || m->source >= BC_SOURCES)
        return -EINVAL;
    int64_t t;
    if (transport_ok(l, m, &t, ret_reason) || status_check(l, m, b->status, ret_reason))
        return 1;
    bool has_bc = !isnan(b->cylinder_kpa);
    if (!isfinite(b->pipe_kpa) || (has_bc && !isfinite(b->cylinder_kpa)))
        return reject(l, m, BC_REJECT_NAN, ret_reason);
    if (!pressure_ok(b->pipe_kpa) || (has_bc && !pressure_ok(b->cylinder_kpa)))
        return reject(l, m, BC_REJECT_OUT_OF_RANGE, ret_reason);
    l->have_bp = true;
    l->bp_ns = t;
    l->p_bp_kpa = b->pipe_kpa;
    l->p_bc_kpa = b->cylinder_kpa;
    accepted(l, m, t);
    return 0;
}

/* An identifier that must increase (wrapping, as the counters): true if
 * id is ahead of last by 1 .. 2^31 - 1. */
static bool id_increases(uint32_t last, uint32_t id)
{
    return (uint32_t)(id - last) - 1u < 0x7FFFFFFFu;
}

/* The MA's content as a track (the current one with its profiles, target,
 * release and level): BC_REJECT_REASONS when usable, else the reason. */
static bc_reject_reason ma_to_track(const bc_input_ma *m, bc_track *t)
{
    if (m->n_mrsp < 1 || m->n_mrsp > BC_ETCS_MAX_PROFILE || m->n_gradients > BC_ETCS_MAX_PROFILE ||
        m->n_targets > BC_INPUT_MA_MAX_TARGETS)
        return BC_REJECT_OUT_OF_RANGE;
    if (m->release_kind < BC_RELEASE_NONE || m->release_kind > BC_RELEASE_ONBOARD)
        return BC_REJECT_ENUM;
    for (uint32_t i = 0; i < m->n_targets; i++)
        if (m->targets[i].kind < BC_TARGET_EOA_SVL || m->targets[i].kind > BC_TARGET_MRSP)
            return BC_REJECT_ENUM;
    if (m->level != 1 && m->level != 2)
        return BC_REJECT_OUT_OF_RANGE;
    t->n_gradients = (int)m->n_gradients;
    for (uint32_t i = 0; i < m->n_gradients; i++) {
        const bc_gradient_elem *g = &m->gradients[i];
        if (!isfinite(g->from_m) || !isfinite(g->permille))
            return BC_REJECT_NAN;
        if (!bc_input_location_ok(g->from_m) || fabs(g->permille) > 100.0 ||
            (i > 0 && !(g->from_m > m->gradients[i - 1].from_m)))
            return BC_REJECT_OUT_OF_RANGE;
        t->gradients[i] = *g;
    }
    t->n_mrsp = (int)m->n_mrsp;
    for (uint32_t i = 0; i < m->n_mrsp; i++) {
        const bc_mrsp_elem *e = &m->mrsp[i];
        if (!isfinite(e->from_m) || !isfinite(e->speed_mps))
            return BC_REJECT_NAN;
        if (!bc_input_location_ok(e->from_m) || !(e->speed_mps > 0.0) ||
            !bc_input_speed_ok(e->speed_mps) || (i > 0 && !(e->from_m > m->mrsp[i - 1].from_m)))
            return BC_REJECT_OUT_OF_RANGE;
        t->mrsp[i] = *e;
    }
    int loa = -1;
    for (uint32_t i = 0; i < m->n_targets; i++) {
        if (!isfinite(m->targets[i].location_m) || !isfinite(m->targets[i].v_target_mps))
            return BC_REJECT_NAN;
        if (!bc_input_location_ok(m->targets[i].location_m) ||
            (i > 0 && m->targets[i].location_m < m->targets[i - 1].location_m))
            return BC_REJECT_OUT_OF_RANGE;
        if (m->targets[i].kind == BC_TARGET_LOA && loa < 0)
            loa = (int)i;
    }
    if (loa >= 0) {
        double x = m->targets[loa].location_m, v = m->targets[loa].v_target_mps;
        if (!(v > 0.0) || !bc_input_speed_ok(v))
            return BC_REJECT_OUT_OF_RANGE;
        /* the unused fields as the scenario reader sets them, never NaN:
         * the onboard compares targets field by field to see a change */
        t->target = (bc_target){BC_TARGET_LOA, x, x, x, v};
    } else {
        if (!isfinite(m->eoa_m) || !isfinite(m->svl_m))
            return BC_REJECT_NAN;
        if (!bc_input_location_ok(m->eoa_m) || !bc_input_location_ok(m->svl_m) ||
            m->svl_m < m->eoa_m)
            return BC_REJECT_OUT_OF_RANGE;
        t->target = (bc_target){BC_TARGET_EOA_SVL, m->eoa_m, m->svl_m, m->eoa_m, 0.0};
    }
    t->release.kind = (bc_release_kind)m->release_kind;
    if (m->release_kind == BC_RELEASE_FIXED) {
        if (!isfinite(m->v_release_mps))
            return BC_REJECT_NAN;
        if (m->v_release_mps < 0.0 || !bc_input_speed_ok(m->v_release_mps))
            return BC_REJECT_OUT_OF_RANGE;
        t->release.v_mps = m->v_release_mps;
    }
    t->level = (int)m->level;
    return BC_REJECT_REASONS;
}

/* State inputs (MA, train data) carry no measurement: their source time
 * need not be fresh, but it must not be ahead of the train's clock. */
static int state_transport_ok(bc_latch *l, const bc_input_meta *m, bc_reject_reason *ret)
{
    if (m->crc == BC_CRC_BAD)
        return reject(l, m, BC_REJECT_CRC, ret);
    if (m->has_source_time &&
        ((double)m->source_time_ns - (double)m->rx_wall_ns) * 1e-9 > l->cfg.max_clock_diff_s)
        return reject(l, m, BC_REJECT_CLOCK, ret);
    return 0;
}

int bc_latch_movement_authority(bc_latch *l, const bc_input_meta *m, const bc_input_ma *ma,
                                const bc_track *current, bc_track *ret_track,
                                bc_reject_reason *ret_reason)
{
    if (!l || !m || !ma || !current || !ret_track || m->source < 0 || m->source >= BC_SOURCES)
        return -EINVAL;
    if (state_transport_ok(l, m, ret_reason))
        return 1;
    *ret_track = *current;
    bc_reject_reason r = ma_to_track(ma, ret_track);
    if (r != BC_REJECT_REASONS)
        return reject(l, m, r, ret_reason);
    if (l->have_ma_id && !id_increases(l->ma_id, ma->ma_id))
        return reject(l, m, BC_REJECT_COUNTER, ret_reason);
    const bc_target *tg = &ret_track->target;
    double end_m = tg->kind == BC_TARGET_EOA_SVL ? tg->eoa_m : tg->location_m;
    if (l->have_position && !(end_m > l->front_m + l->over_m))
        return reject(l, m, BC_REJECT_IMPLAUSIBLE, ret_reason);
    return 0;
}

static double end_of_authority(const bc_target *t)
{
    return t->kind == BC_TARGET_EOA_SVL ? t->eoa_m : t->location_m;
}

bool bc_latch_ma_shortens(const bc_track *current, const bc_track *next)
{
    return end_of_authority(&next->target) < end_of_authority(&current->target);
}

int bc_latch_movement_authority_done(bc_latch *l, const bc_input_meta *m, const bc_input_ma *ma,
                                     bool can_stop, bc_reject_reason *ret_reason)
{
    if (!l || !m || !ma)
        return -EINVAL;
    if (!can_stop)
        return reject(l, m, BC_REJECT_IMPLAUSIBLE, ret_reason);
    l->have_ma_id = true;
    l->ma_id = ma->ma_id;
    bc_latch_accept(l, BC_INPUT_MOVEMENT_AUTHORITY, m->rx_ns);
    return 0;
}

/* Plausibility bounds of the consist summary. */
#define MAX_LENGTH_M 3000.0
#define MAX_VEHICLES 1000u
#define MAX_MASS_KG 1.0e8

static int refuse(bc_latch *l, const bc_input_meta *m, bc_reject_reason r, bc_reject_reason *ret,
                  char *why, size_t whylen, const char *field, double value, const char *expected)
{
    if (why && whylen > 0)
        snprintf(why, whylen, "%s %.10g, expected %s", field, value, expected);
    return reject(l, m, r, ret);
}

int bc_latch_train_data_check(bc_latch *l, const bc_input_meta *m, const bc_input_train_data *s,
                              bc_reject_reason *ret, char *why, size_t whylen)
{
    if (!l || !m || !s || m->source < 0 || m->source >= BC_SOURCES)
        return -EINVAL;
    if (why && whylen > 0)
        why[0] = '\0';
    if (state_transport_ok(l, m, ret))
        return 1;
    if (!s->strings_terminated)
        return refuse(l, m, BC_REJECT_OUT_OF_RANGE, ret, why, whylen, "train_id/train_file", 0.0,
                      "NUL-terminated strings");
    if (s->model_source < 0 || s->model_source > 2)
        return refuse(l, m, BC_REJECT_ENUM, ret, why, whylen, "model_source",
                      (double)s->model_source, "MODEL_LAMBDA, MODEL_GAMMA or MODEL_PHYSICS");
    if (s->brake_position < BC_BRAKE_POSITION_PASSENGER_P ||
        s->brake_position > BC_BRAKE_POSITION_FREIGHT_G)
        return refuse(l, m, BC_REJECT_ENUM, ret, why, whylen, "brake_position",
                      (double)s->brake_position, "a BrakePosition");
    const double x[] = {s->length_m, s->max_speed_mps, s->mass_kg, s->brake_percentage_pct};
    const char *const names[] = {"length_m", "max_speed_mps", "mass_kg", "brake_percentage_pct"};
    /* the brake percentage is NaN for a train that is not a lambda train */
    int n_finite = s->model_source == 0 ? 4 : 3;
    for (int i = 0; i < n_finite; i++)
        if (!isfinite(x[i]))
            return refuse(l, m, BC_REJECT_NAN, ret, why, whylen, names[i], x[i], "a number");
    if (l->have_td_version && !id_increases(l->td_version, s->version))
        return refuse(l, m, BC_REJECT_COUNTER, ret, why, whylen, "version", (double)s->version,
                      "more than the applied version");
    if (!(s->length_m > 0.0 && s->length_m <= MAX_LENGTH_M))
        return refuse(l, m, BC_REJECT_OUT_OF_RANGE, ret, why, whylen, "length_m", s->length_m,
                      "0 < length <= 3000 m");
    if (!(s->max_speed_mps > 0.0 && bc_input_speed_ok(s->max_speed_mps)))
        return refuse(l, m, BC_REJECT_OUT_OF_RANGE, ret, why, whylen, "max_speed_mps",
                      s->max_speed_mps, "0 < speed < 600 km/h");
    if (s->n_vehicles < 1 || s->n_vehicles > MAX_VEHICLES)
        return refuse(l, m, BC_REJECT_OUT_OF_RANGE, ret, why, whylen, "n_vehicles",
                      (double)s->n_vehicles, "1..1000");
    if (!(s->mass_kg > 0.0 && s->mass_kg <= MAX_MASS_KG))
        return refuse(l, m, BC_REJECT_OUT_OF_RANGE, ret, why, whylen, "mass_kg", s->mass_kg,
                      "0 < mass <= 1e8 kg");
    return 0;
}

void bc_latch_train_data_applied(bc_latch *l, const bc_input_train_data *t, int64_t now_ns)
{
    if (!l || !t)
        return;
    l->have_td_version = true;
    l->td_version = t->version;
    bc_latch_accept(l, BC_INPUT_TRAIN_DATA, now_ns);
}

void bc_latch_cycle_inputs(bc_latch *l, int64_t now_ns, bc_onboard_inputs *ret)
{
    memset(ret, 0, sizeof *ret);
    ret->t_s = (double)now_ns * 1e-9;
    ret->have_odometry = l->have_speed && l->have_position;
    /* the older of the two dates the odometry */
    int64_t t = l->speed_ns < l->position_ns ? l->speed_ns : l->position_ns;
    ret->odometry_t_s = (double)t * 1e-9;
    ret->v_mps = l->v_mps;
    ret->a_mps2 = l->a_mps2;
    ret->front_m = l->front_m;
    ret->over_m = l->over_m;
    ret->under_m = l->under_m;
    int64_t max_age_ns = (int64_t)(l->cfg.max_age_s * 1e9);
    bool stale = !ret->have_odometry || now_ns - t > max_age_ns;
    if (stale && !l->stale_prev && ret->have_odometry)
        l->stats[BC_INPUT_SPEED_POSITION].rejected[BC_REJECT_STALE]++;
    l->stale_prev = stale;
    /* the odometry-implausible state ends after BC_LATCH_CLEAR_S at
     * standstill without a violation */
    bool stopped = l->have_speed && l->v_mps <= l->cfg.standstill_mps;
    if (stopped && !l->stopped)
        l->stopped_since_ns = now_ns;
    l->stopped = stopped;
    if (l->implausible && stopped &&
        (double)(now_ns - l->stopped_since_ns) * 1e-9 >= BC_LATCH_CLEAR_S &&
        (double)(now_ns - l->plausible_since_ns) * 1e-9 >= BC_LATCH_CLEAR_S)
        l->implausible = false;
    ret->odometry_implausible = l->implausible;
    /* A.3.10 service-brake feedback: only a current brake-pipe pressure
     * counts (older than max_age: the feedback has no effect, the full
     * T_bs is used, which is the safe side) */
    if (l->have_bp && now_ns - l->bp_ns <= max_age_ns) {
        ret->have_brake_pipe = true;
        ret->p_bp_kpa = l->p_bp_kpa;
    }
}
