/* DDS inputs of brakecurved (docs/daemon.md, "Inputs"): a decoder only.
 * With inputs.dds the newest SpeedPosition, BrakePipe, TrainData and
 * MovementAuthority samples of the train are taken every cycle, checked
 * structurally (bc_dds_sample_check: the counts that indexing relies on)
 * and handed to the input latch (lib/etcs/latch.c) with their source time,
 * the train's clock at reception, their counter and the samples the reader
 * superseded; the latch judges and counts them. A valid movement authority
 * replaces the onboard track, valid train data switch the onboard train
 * (train_data.c). The reader statuses count deadline misses as stale and a
 * vanished publisher as publisher_gone. Nothing here allocates: the samples
 * and the track are static storage. */
#include <stdint.h>
#include <string.h>

#include "daemon.h"
#include "ddsio/dds.h"
#include "ddsio/decode.h"

static brakecurve_SpeedPosition sp_sample;
static brakecurve_BrakePipe bp_sample;
static brakecurve_MovementAuthority ma_sample;
static brakecurve_TrainData td_sample;
static bc_input_ma ma_input;
static bc_track ma_track;

/* An MA the latch accepts; one that shortens the end of authority only if
 * the train can still stop before it (SUBSET-026 3.8.6). */
static void apply_movement_authority(bc_daemon *d, const bc_input_meta *m)
{
    bc_latch *l = &d->latch;
    if (bc_latch_movement_authority(l, m, &ma_input, &d->ob->sc.track, &ma_track, NULL))
        return;
    bool can_stop = !bc_latch_ma_shortens(&d->ob->sc.track, &ma_track) || !l->have_speed ||
                    !l->have_position ||
                    bc_onboard_can_stop_before(d->ob, &ma_track, l->front_m, l->over_m, l->under_m,
                                               l->v_mps, l->a_mps2) == 1;
    if (bc_latch_movement_authority_done(l, m, &ma_input, can_stop, NULL))
        return;
    /* not reached for a track the latch accepted (an EOA/SvL or LOA target) */
    if (bc_onboard_set_track(d->ob, &ma_track) < 0)
        bc_latch_reject(&d->latch, BC_INPUT_MOVEMENT_AUTHORITY, BC_REJECT_OUT_OF_RANGE);
}

/* Deadline misses are stale events, a vanished publisher one
 * publisher_gone event; a new publisher starts its own counter. */
static void poll_status(bc_daemon *d, bc_dds *dds, bc_dds_topic t, bc_input_kind k,
                        bc_input_source src)
{
    bc_dds_input_status st;
    if (bc_dds_input_status_get(dds, t, &st) < 0)
        return;
    d->latch.stats[k].rejected[BC_REJECT_STALE] += st.deadline_missed;
    if (st.publisher_gone_new) {
        bc_latch_reject(&d->latch, k, BC_REJECT_PUBLISHER_GONE);
        d->latch.seq[src].have = false;
        d->latch.seq[src].have_candidate = false;
    }
}

void bc_daemon_poll_dds(bc_daemon *d, int64_t now_ns)
{
    bc_dds *dds = d->dds;
    if (!dds || !d->cfg.dds_inputs)
        return;
    const int64_t wall_ns = bc_clock_wall_ns(&d->clock);
    bc_dds_sample_info info;
    bc_input_meta m;
    if (bc_dds_take_speed_position(dds, &sp_sample, &info) == 1) {
        bc_input_speed s;
        bc_input_position p;
        bc_dds_decode_meta(BC_SOURCE_DDS_SPEED_POSITION, now_ns, wall_ns, sp_sample.source_time_ns,
                           sp_sample.counter, info.superseded, &m);
        if (bc_dds_decode_speed_position(&sp_sample, &s, &p) < 0)
            bc_latch_reject(&d->latch, BC_INPUT_SPEED_POSITION, BC_REJECT_OUT_OF_RANGE);
        else
            bc_latch_speed_position(&d->latch, &m, &s, &p, NULL);
    }
    if (bc_dds_take_brake_pipe(dds, &bp_sample, &info) == 1) {
        bc_input_brake b;
        bc_dds_decode_meta(BC_SOURCE_DDS_BRAKE_PIPE, now_ns, wall_ns, bp_sample.source_time_ns,
                           bp_sample.counter, info.superseded, &m);
        if (bc_dds_decode_brake_pipe(&bp_sample, &b) < 0)
            bc_latch_reject(&d->latch, BC_INPUT_BRAKE_PIPE, BC_REJECT_OUT_OF_RANGE);
        else
            bc_latch_brake(&d->latch, &m, &b, NULL);
    }
    if (bc_dds_take_train_data(dds, &td_sample, &info) == 1) {
        bc_input_train_data t;
        bc_dds_decode_meta(BC_SOURCE_DDS_TRAIN_DATA, now_ns, wall_ns, td_sample.source_time_ns, 0,
                           info.superseded, &m);
        m.counter_bits = 0; /* the version is checked as an increasing id */
        bc_dds_decode_train_data(&td_sample, &t);
        bc_daemon_apply_train_data(d, &m, &t, &td_sample);
    }
    if (bc_dds_take_movement_authority(dds, &ma_sample, &info) == 1) {
        bc_dds_decode_meta(BC_SOURCE_DDS_MOVEMENT_AUTHORITY, now_ns, wall_ns,
                           ma_sample.source_time_ns, 0, info.superseded, &m);
        m.counter_bits = 0; /* ma_id is checked as an increasing id */
        if (bc_dds_decode_movement_authority(&ma_sample, &ma_input) < 0)
            bc_latch_reject(&d->latch, BC_INPUT_MOVEMENT_AUTHORITY, BC_REJECT_OUT_OF_RANGE);
        else
            apply_movement_authority(d, &m);
    }
    poll_status(d, dds, BC_DDS_SPEED_POSITION, BC_INPUT_SPEED_POSITION,
                BC_SOURCE_DDS_SPEED_POSITION);
    poll_status(d, dds, BC_DDS_BRAKE_PIPE, BC_INPUT_BRAKE_PIPE, BC_SOURCE_DDS_BRAKE_PIPE);
    poll_status(d, dds, BC_DDS_TRAIN_DATA, BC_INPUT_TRAIN_DATA, BC_SOURCE_DDS_TRAIN_DATA);
    poll_status(d, dds, BC_DDS_MOVEMENT_AUTHORITY, BC_INPUT_MOVEMENT_AUTHORITY,
                BC_SOURCE_DDS_MOVEMENT_AUTHORITY);
}
