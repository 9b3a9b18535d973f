/* CAN inputs of brakecurved (docs/daemon.md, "Inputs"): a decoder only.
 * Frames are decoded by the DBC through lib/io/bcframes (which checks the
 * id, the length and the CRC) and handed to the input latch
 * (lib/etcs/latch.c) with their rolling counter and receive time; the latch
 * judges and counts them. Bus problems are counted as they are met.
 * Nothing here allocates. */
#include <errno.h>
#include <math.h>
#include <stdint.h>

#include "daemon.h"
#include "io/bcframes.h"

static const bc_input_source sources[BC_FRAME_KINDS] = {
    [BC_FRAME_ODOMETRY] = BC_SOURCE_CAN_ODOMETRY,
    [BC_FRAME_POSITION] = BC_SOURCE_CAN_POSITION,
    [BC_FRAME_BRAKE] = BC_SOURCE_CAN_BRAKE,
};

static void apply_frame(bc_daemon *d, const bc_bcframes *bf, const bc_can_frame *f, int64_t rx_ns)
{
    int kind = bc_bcframes_kind(bf, f->can_id);
    if (kind < 0)
        return; /* another sender's frame: not ours to judge */
    bc_input_kind ik = kind == BC_FRAME_BRAKE ? BC_INPUT_BRAKE_PIPE : BC_INPUT_SPEED_POSITION;
    bc_input_meta m = {
        .source = sources[kind], .rx_ns = rx_ns, .counter_bits = 4, .crc = BC_CRC_OK};
    int rc;
    if (kind == BC_FRAME_ODOMETRY) {
        bc_odometry_frame o;
        rc = bc_bcframes_decode_odometry(bf, f, &o);
        if (rc == 0) {
            m.counter = o.counter;
            bc_input_speed s = {o.speed_mps, o.acceleration_mps2, o.status};
            bc_latch_speed(&d->latch, &m, &s, NULL);
        }
    } else if (kind == BC_FRAME_POSITION) {
        bc_position_frame p;
        rc = bc_bcframes_decode_position(bf, f, &p);
        if (rc == 0) {
            m.counter = p.counter;
            bc_input_position x = {p.front_position_m, p.confidence_over_m, p.confidence_under_m,
                                   p.status};
            bc_latch_position(&d->latch, &m, &x, NULL);
        }
    } else {
        bc_brake_frame b;
        rc = bc_bcframes_decode_brake(bf, f, &b);
        if (rc == 0) {
            m.counter = b.counter;
            bc_input_brake x = {b.brake_pipe_kpa, b.brake_cylinder_kpa, b.status};
            bc_latch_brake(&d->latch, &m, &x, NULL);
        }
    }
    if (rc == -EBADMSG)
        bc_latch_reject(&d->latch, ik, BC_REJECT_CRC);
    else if (rc < 0)
        bc_latch_reject(&d->latch, ik, BC_REJECT_PARSE);
}

void bc_daemon_poll_can(bc_daemon *d)
{
    if (!d->can_open)
        return;
    const bc_bcframes *bf = &d->frames;
    bc_input_stats *can = &d->latch.stats[BC_INPUT_CAN];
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
        bc_latch_accept(&d->latch, BC_INPUT_CAN, rx_ns);
        apply_frame(d, bf, &f, rx_ns);
    }
    /* bus problems are counted as they are met, and bus-off every cycle it lasts */
    can->rejected[BC_REJECT_CAN_ERROR] += d->can.counters.err_frames - err_before;
    can->rejected[BC_REJECT_PARSE] +=
        d->can.counters.rx_log_rejected + d->can.counters.rx_malformed - rej_before;
    if (bc_canport_status(&d->can) == BC_CANPORT_BUS_OFF)
        bc_latch_reject(&d->latch, BC_INPUT_CAN, BC_REJECT_BUS_OFF);
}

void bc_daemon_front(const bc_daemon *d, double *ret_est_m, double *ret_min_m, double *ret_max_m)
{
    const bc_latch *in = &d->latch;
    bool have = in->have_position;
    *ret_est_m = have ? in->front_m : NAN;
    *ret_min_m = have ? in->front_m - in->under_m : NAN;
    *ret_max_m = have ? in->front_m + in->over_m : NAN;
}
