/* DDS inputs of brakecurved (docs/daemon.md, "Inputs"): with inputs.dds the
 * newest SpeedPosition, BrakePipe, TrainData and MovementAuthority samples
 * of the train are taken every cycle, checked (structure, quality, NaN,
 * ranges, counter) and latched with the loop clock's time of the cycle;
 * valid train data switch the onboard train (train_data.c), a valid
 * movement authority replaces the onboard track. The reader statuses count
 * deadline misses as stale and a vanished publisher as publisher_gone.
 * Nothing here allocates: the samples and the track are static storage. */
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "daemon.h"
#include "ddsio/dds.h"

#define MAX_BRAKE_PIPE_KPA 1000.0

static brakecurve_SpeedPosition sp_sample;
static brakecurve_BrakePipe bp_sample;
static brakecurve_MovementAuthority ma_sample;
static brakecurve_TrainData td_sample;
static bc_track ma_track;

/* The counter must advance (wrapping): a repeat or a step back is a frozen
 * or confused sender; a jump forward is samples superseded by the newest. */
static bool counter_ok(bc_daemon *d, bc_input_kind k, int slot, uint32_t c)
{
    bc_latched *in = &d->in;
    if (in->dds_have_counter[slot]) {
        uint32_t step = c - in->dds_counter[slot];
        if (step == 0 || step >= UINT32_C(0x80000000)) {
            bc_daemon_reject(d, k, BC_REJECT_COUNTER);
            return false;
        }
    }
    in->dds_have_counter[slot] = true;
    in->dds_counter[slot] = c;
    return true;
}

static void apply_speed_position(bc_daemon *d, const brakecurve_SpeedPosition *s, int64_t now_ns)
{
    const bc_input_kind k = BC_INPUT_SPEED_POSITION;
    /* quality INVALID, or a value beyond the enumeration */
    if (bc_dds_sample_check(BC_DDS_SPEED_POSITION, s) < 0 ||
        s->quality >= brakecurve_QUALITY_INVALID) {
        bc_daemon_reject(d, k, BC_REJECT_OUT_OF_RANGE);
        return;
    }
    if (!isfinite(s->v_mps) || !isfinite(s->a_mps2) || !isfinite(s->d_est_front_m) ||
        !isfinite(s->d_min_safe_front_m) || !isfinite(s->d_max_safe_front_m)) {
        bc_daemon_reject(d, k, BC_REJECT_NAN);
        return;
    }
    if (!counter_ok(d, k, 0, s->counter))
        return;
    double over = s->d_max_safe_front_m - s->d_est_front_m;
    double under = s->d_est_front_m - s->d_min_safe_front_m;
    if (s->v_mps < 0.0 || s->v_mps > bc_kmh_to_mps(600.0) || over < 0.0 || under < 0.0) {
        bc_daemon_reject(d, k, BC_REJECT_OUT_OF_RANGE);
        return;
    }
    bc_latched *in = &d->in;
    in->have_speed = in->have_position = true;
    in->speed_ns = in->position_ns = now_ns;
    in->v_mps = s->v_mps;
    in->a_mps2 = s->a_mps2;
    in->front_m = s->d_est_front_m;
    in->over_m = over;
    in->under_m = under;
    bc_daemon_accept(d, k, now_ns);
}

static void apply_brake_pipe(bc_daemon *d, const brakecurve_BrakePipe *s, int64_t now_ns)
{
    const bc_input_kind k = BC_INPUT_BRAKE_PIPE;
    if (bc_dds_sample_check(BC_DDS_BRAKE_PIPE, s) < 0) {
        bc_daemon_reject(d, k, BC_REJECT_OUT_OF_RANGE);
        return;
    }
    if (!isfinite(s->p_kpa)) {
        bc_daemon_reject(d, k, BC_REJECT_NAN);
        return;
    }
    if (!counter_ok(d, k, 1, s->counter))
        return;
    if (s->p_kpa < 0.0 || s->p_kpa > MAX_BRAKE_PIPE_KPA) {
        bc_daemon_reject(d, k, BC_REJECT_OUT_OF_RANGE);
        return;
    }
    d->in.have_bp = true;
    d->in.bp_ns = now_ns;
    d->in.p_bp_kpa = s->p_kpa;
    bc_daemon_accept(d, k, now_ns);
}

/* A movement authority as the onboard track: the current track (the
 * scenario's) with the MA's gradients, MRSP, target (its LOA if it has one,
 * else the EoA/SvL), release speed and level. Returns 0, or -1 (NaN: *nan
 * set) or -2 (inconsistent) leaving *t partly written. */
static int ma_to_track(const brakecurve_MovementAuthority *m, bc_track *t, bool *nan)
{
    *nan = false;
    if (bc_dds_sample_check(BC_DDS_MOVEMENT_AUTHORITY, m) < 0 || m->n_mrsp < 1 ||
        m->n_mrsp > BC_ETCS_MAX_PROFILE || m->n_gradients > BC_ETCS_MAX_PROFILE ||
        (m->level != 1 && m->level != 2))
        return -2;
    t->n_gradients = (int)m->n_gradients;
    for (uint32_t i = 0; i < m->n_gradients; i++) {
        const brakecurve_GradientElem *g = &m->gradients[i];
        if (!isfinite(g->from_m) || !isfinite(g->permille)) {
            *nan = true;
            return -1;
        }
        if (i > 0 && !(g->from_m > m->gradients[i - 1].from_m))
            return -2;
        t->gradients[i] = (bc_gradient_elem){g->from_m, g->permille};
    }
    t->n_mrsp = (int)m->n_mrsp;
    for (uint32_t i = 0; i < m->n_mrsp; i++) {
        const brakecurve_MrspElem *e = &m->mrsp[i];
        if (!isfinite(e->from_m) || !isfinite(e->speed_mps)) {
            *nan = true;
            return -1;
        }
        if ((i > 0 && !(e->from_m > m->mrsp[i - 1].from_m)) || e->speed_mps <= 0.0)
            return -2;
        t->mrsp[i] = (bc_mrsp_elem){e->from_m, e->speed_mps};
    }
    const brakecurve_MaTarget *loa = NULL;
    for (uint32_t i = 0; i < m->n_targets; i++) {
        const brakecurve_MaTarget *x = &m->targets[i];
        if (!isfinite(x->location_m) || !isfinite(x->v_target_mps)) {
            *nan = true;
            return -1;
        }
        if (x->kind > brakecurve_TARGET_MRSP ||
            (i > 0 && x->location_m < m->targets[i - 1].location_m))
            return -2;
        if (x->kind == brakecurve_TARGET_LOA && !loa)
            loa = x;
    }
    if (loa) {
        if (!(loa->v_target_mps > 0.0))
            return -2;
        /* the unused fields as the scenario reader sets them, never NaN:
         * the onboard compares targets field by field to see a change */
        t->target = (bc_target){BC_TARGET_LOA, loa->location_m, loa->location_m, loa->location_m,
                                loa->v_target_mps};
    } else {
        if (!isfinite(m->eoa_m) || !isfinite(m->svl_m)) {
            *nan = true;
            return -1;
        }
        if (m->svl_m < m->eoa_m)
            return -2;
        t->target = (bc_target){BC_TARGET_EOA_SVL, m->eoa_m, m->svl_m, m->eoa_m, 0.0};
    }
    if (m->release_kind > brakecurve_RELEASE_ONBOARD)
        return -2;
    t->release.kind = (bc_release_kind)m->release_kind;
    if (m->release_kind == brakecurve_RELEASE_FIXED) {
        if (!isfinite(m->v_release_mps)) {
            *nan = true;
            return -1;
        }
        if (m->v_release_mps < 0.0)
            return -2;
        t->release.v_mps = m->v_release_mps;
    }
    t->level = (int)m->level;
    return 0;
}

static void apply_movement_authority(bc_daemon *d, const brakecurve_MovementAuthority *m,
                                     int64_t now_ns)
{
    const bc_input_kind k = BC_INPUT_MOVEMENT_AUTHORITY;
    bool nan;
    ma_track = d->ob->sc.track;
    int rc = ma_to_track(m, &ma_track, &nan);
    if (rc < 0) {
        bc_daemon_reject(d, k, nan ? BC_REJECT_NAN : BC_REJECT_OUT_OF_RANGE);
        return;
    }
    if (bc_onboard_set_track(d->ob, &ma_track) < 0) {
        bc_daemon_reject(d, k, BC_REJECT_OUT_OF_RANGE);
        return;
    }
    bc_daemon_accept(d, k, now_ns);
}

/* Deadline misses are stale events, a vanished publisher one
 * publisher_gone event; a new publisher starts its own counter. */
static void poll_status(bc_daemon *d, bc_dds *dds, bc_dds_topic t, bc_input_kind k, int slot)
{
    bc_dds_input_status st;
    if (bc_dds_input_status_get(dds, t, &st) < 0)
        return;
    d->stats[k].rejected[BC_REJECT_STALE] += st.deadline_missed;
    if (st.publisher_gone_new) {
        bc_daemon_reject(d, k, BC_REJECT_PUBLISHER_GONE);
        if (slot >= 0)
            d->in.dds_have_counter[slot] = false;
    }
}

void bc_daemon_poll_dds(bc_daemon *d, int64_t now_ns)
{
    bc_dds *dds = d->dds;
    if (!dds || !d->cfg.dds_inputs)
        return;
    if (bc_dds_take_speed_position(dds, &sp_sample, NULL) == 1)
        apply_speed_position(d, &sp_sample, now_ns);
    if (bc_dds_take_brake_pipe(dds, &bp_sample, NULL) == 1)
        apply_brake_pipe(d, &bp_sample, now_ns);
    if (bc_dds_take_train_data(dds, &td_sample, NULL) == 1)
        bc_daemon_apply_train_data(d, &td_sample, now_ns);
    if (bc_dds_take_movement_authority(dds, &ma_sample, NULL) == 1)
        apply_movement_authority(d, &ma_sample, now_ns);
    poll_status(d, dds, BC_DDS_SPEED_POSITION, BC_INPUT_SPEED_POSITION, 0);
    poll_status(d, dds, BC_DDS_BRAKE_PIPE, BC_INPUT_BRAKE_PIPE, 1);
    poll_status(d, dds, BC_DDS_TRAIN_DATA, BC_INPUT_TRAIN_DATA, -1);
    poll_status(d, dds, BC_DDS_MOVEMENT_AUTHORITY, BC_INPUT_MOVEMENT_AUTHORITY, -1);
}
