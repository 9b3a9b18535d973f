/* Inputs of brakecurved (docs/daemon.md, "Inputs"): CAN frames decoded by
 * the DBC through lib/io/bcframes, checked (CRC, rolling counter, status,
 * ranges, NaN) and latched with their receive time; everything not applied
 * is counted by reason. Nothing here allocates. */
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "daemon.h"
#include "io/bcframes.h"

void bc_daemon_reject(bc_daemon *d, bc_input_kind k, bc_reject_reason r)
{
    d->stats[k].rejected[r]++;
}

void bc_daemon_accept(bc_daemon *d, bc_input_kind k, int64_t now_ns)
{
    d->stats[k].accepted++;
    d->stats[k].last_ns = now_ns;
}

/* The rolling counter of kind k must advance: a repeated value is a frozen
 * sender (rejected), a jump means lost frames (accepted, counted). */
static bool counter_ok(bc_daemon *d, bc_input_kind kind, int k, uint8_t c)
{
    bc_latched *in = &d->in;
    if (in->have_counter[k] && bc_bcframes_counter_step((uint8_t)in->counter[k], c) == 0) {
        bc_daemon_reject(d, kind, BC_REJECT_COUNTER);
        return false;
    }
    in->have_counter[k] = true;
    in->counter[k] = c;
    return true;
}

static bool status_ok(bc_daemon *d, bc_input_kind kind, uint8_t status)
{
    if (status == BC_FEED_VALID || status == BC_FEED_DEGRADED)
        return true;
    bc_daemon_reject(d, kind, BC_REJECT_OUT_OF_RANGE);
    return false;
}

static void apply_frame(bc_daemon *d, const bc_bcframes *bf, const bc_can_frame *f, int64_t rx_ns)
{
    bc_latched *in = &d->in;
    int kind = bc_bcframes_kind(bf, f->can_id);
    if (kind < 0)
        return; /* another sender's frame: not ours to judge */
    bc_input_kind ik = kind == BC_FRAME_BRAKE ? BC_INPUT_BRAKE_PIPE : BC_INPUT_SPEED_POSITION;
    int rc;
    if (kind == BC_FRAME_ODOMETRY) {
        bc_odometry_frame o;
        rc = bc_bcframes_decode_odometry(bf, f, &o);
        if (rc == 0 && counter_ok(d, ik, kind, o.counter) && status_ok(d, ik, o.status)) {
            if (!isfinite(o.speed_mps) || !isfinite(o.acceleration_mps2)) {
                bc_daemon_reject(d, ik, BC_REJECT_NAN);
            } else if (o.speed_mps < 0.0 || o.speed_mps > bc_kmh_to_mps(600.0)) {
                bc_daemon_reject(d, ik, BC_REJECT_OUT_OF_RANGE);
            } else {
                in->have_speed = true;
                in->speed_ns = rx_ns;
                in->v_mps = o.speed_mps;
                in->a_mps2 = o.acceleration_mps2;
                bc_daemon_accept(d, ik, rx_ns);
            }
        }
    } else if (kind == BC_FRAME_POSITION) {
        bc_position_frame p;
        rc = bc_bcframes_decode_position(bf, f, &p);
        if (rc == 0 && counter_ok(d, ik, kind, p.counter) && status_ok(d, ik, p.status)) {
            if (!isfinite(p.front_position_m) || !isfinite(p.confidence_over_m) ||
                !isfinite(p.confidence_under_m)) {
                bc_daemon_reject(d, ik, BC_REJECT_NAN);
            } else if (p.confidence_over_m < 0.0 || p.confidence_under_m < 0.0) {
                bc_daemon_reject(d, ik, BC_REJECT_OUT_OF_RANGE);
            } else {
                in->have_position = true;
                in->position_ns = rx_ns;
                in->front_m = p.front_position_m;
                in->over_m = p.confidence_over_m;
                in->under_m = p.confidence_under_m;
                bc_daemon_accept(d, ik, rx_ns);
            }
        }
    } else {
        bc_brake_frame b;
        rc = bc_bcframes_decode_brake(bf, f, &b);
        if (rc == 0 && counter_ok(d, ik, kind, b.counter) && status_ok(d, ik, b.status)) {
            if (!isfinite(b.brake_pipe_kpa) || !isfinite(b.brake_cylinder_kpa)) {
                bc_daemon_reject(d, ik, BC_REJECT_NAN);
            } else {
                in->have_bp = true;
                in->bp_ns = rx_ns;
                in->p_bp_kpa = b.brake_pipe_kpa;
                in->p_bc_kpa = b.brake_cylinder_kpa;
                bc_daemon_accept(d, ik, rx_ns);
            }
        }
    }
    if (rc == -EBADMSG)
        bc_daemon_reject(d, ik, BC_REJECT_CRC);
    else if (rc < 0)
        bc_daemon_reject(d, ik, BC_REJECT_PARSE);
}

void bc_daemon_poll_can(bc_daemon *d)
{
    if (!d->can_open)
        return;
    const bc_bcframes *bf = &d->frames;
    uint64_t err_before = d->can.counters.err_frames;
    uint64_t rej_before = d->can.counters.rx_log_rejected + d->can.counters.rx_malformed;
    for (;;) {
        bc_can_frame f;
        int64_t rx_ns = 0;
        int rc = bc_canport_read(&d->can, 0, &f, &rx_ns);
        if (rc != 1) {
            if (rc == -ENODATA)
                d->can_ended = true;
            break;
        }
        if (d->replay)
            rx_ns += d->log_offset_ns;
        bc_daemon_accept(d, BC_INPUT_CAN, rx_ns);
        apply_frame(d, bf, &f, rx_ns);
    }
    /* bus problems are counted as they are met, and bus-off every cycle it lasts */
    d->stats[BC_INPUT_CAN].rejected[BC_REJECT_CAN_ERROR] += d->can.counters.err_frames - err_before;
    d->stats[BC_INPUT_CAN].rejected[BC_REJECT_PARSE] +=
        d->can.counters.rx_log_rejected + d->can.counters.rx_malformed - rej_before;
    if (bc_canport_status(&d->can) == BC_CANPORT_BUS_OFF)
        bc_daemon_reject(d, BC_INPUT_CAN, BC_REJECT_BUS_OFF);
}

void bc_daemon_cycle_inputs(const bc_daemon *d, int64_t now_ns, bc_onboard_inputs *ret)
{
    const bc_latched *in = &d->in;
    memset(ret, 0, sizeof *ret);
    ret->t_s = (double)now_ns * 1e-9;
    ret->have_odometry = in->have_speed && in->have_position;
    /* the older of the two frames dates the odometry */
    int64_t t = in->speed_ns < in->position_ns ? in->speed_ns : in->position_ns;
    ret->odometry_t_s = (double)t * 1e-9;
    ret->v_mps = in->v_mps;
    ret->a_mps2 = in->a_mps2;
    ret->front_m = in->front_m;
    ret->over_m = in->over_m;
    ret->under_m = in->under_m;
    /* A.3.10 service-brake feedback: only a current brake-pipe pressure
     * counts (older than inputs.max_age_ms: the feedback has no effect,
     * the full T_bs is used, which is the safe side) */
    int64_t max_age_ns = (int64_t)(d->cfg.max_input_age_s * 1e9);
    if (in->have_bp && now_ns - in->bp_ns <= max_age_ns) {
        ret->have_brake_pipe = true;
        ret->p_bp_kpa = in->p_bp_kpa;
    }
}
