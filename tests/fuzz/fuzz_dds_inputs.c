/* libFuzzer target for the DDS input samples through the validation: the
 * daemon's decoders (lib/ddsio/decode.c) and the input latch
 * (lib/etcs/latch.c), as daemon/dds_inputs.c chains them.
 *
 * The input is a sequence of records: one byte picks the topic
 * (SpeedPosition, BrakePipe, MovementAuthority, TrainData), two bytes the
 * time step and the source-time offset, then the sample's bytes as they
 * would sit in the reader's fixed-size sample (any bit pattern: counts
 * beyond their arrays, unterminated strings, NaN, enumerations out of
 * range). Properties: no crash, overflow or undefined behaviour; every
 * sample handed in is counted exactly once (accepted or one reject
 * reason); what the latch holds is always within the documented bounds;
 * an accepted movement authority is a usable track; the cycle inputs are
 * defined. */
#include <math.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "ddsio/decode.h"
#include "ddsio/dds.h"
#include "etcs/latch.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static uint64_t counted(const bc_latch *l, bc_input_kind k)
{
    const bc_input_stats *s = &l->stats[k];
    uint64_t n = s->accepted;
    for (int r = 0; r < BC_REJECT_REASONS; r++)
        if (r != BC_REJECT_STALE && r != BC_REJECT_PUBLISHER_GONE && r != BC_REJECT_BUS_OFF)
            n += s->rejected[r];
    return n;
}

static void check_latched(const bc_latch *l)
{
    if (l->have_speed && (!bc_input_speed_ok(l->v_mps) || !bc_input_accel_ok(l->a_mps2)))
        abort();
    if (l->have_position &&
        (!bc_input_location_ok(l->front_m) || !(l->over_m >= 0.0 && l->over_m <= 1000.0) ||
         !(l->under_m >= 0.0 && l->under_m <= 1000.0)))
        abort();
    if (l->have_bp && !(l->p_bp_kpa >= 0.0 && l->p_bp_kpa <= BC_INPUT_MAX_PRESSURE_KPA))
        abort();
}

static void check_track(const bc_track *t)
{
    if (t->n_mrsp < 1 || t->n_mrsp > BC_ETCS_MAX_PROFILE || t->n_gradients < 0 ||
        t->n_gradients > BC_ETCS_MAX_PROFILE || (t->level != 1 && t->level != 2) ||
        t->target.kind == BC_TARGET_MRSP)
        abort();
    for (int i = 0; i < t->n_mrsp; i++)
        if (!(t->mrsp[i].speed_mps > 0.0) ||
            (i > 0 && !(t->mrsp[i].from_m > t->mrsp[i - 1].from_m)))
            abort();
    if (!isfinite(t->target.eoa_m) || !isfinite(t->target.svl_m) || !isfinite(t->target.location_m))
        abort();
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static bc_latch l;
    static union {
        brakecurve_SpeedPosition sp;
        brakecurve_BrakePipe bp;
        brakecurve_MovementAuthority ma;
        brakecurve_TrainData td;
    } u;
    static bc_input_ma ma;
    static bc_track cur, out;
    bc_latch_init(&l, NULL);
    memset(&cur, 0, sizeof cur);
    cur.n_mrsp = 1;
    cur.mrsp[0] = (bc_mrsp_elem){0.0, 20.0};
    const int64_t wall0 = INT64_C(1700000000000000000);
    int64_t t = 0;
    size_t at = 0;
    while (size - at >= 3) {
        int topic = data[at] % 4;
        t += (int64_t)data[at + 1] * 10000000; /* 0 .. 2.55 s */
        int64_t age = ((int64_t)data[at + 2] - 64) * 10000000;
        at += 3;
        size_t n = topic == 0   ? sizeof u.sp
                   : topic == 1 ? sizeof u.bp
                   : topic == 2 ? sizeof u.ma
                                : sizeof u.td;
        size_t take = size - at < n ? size - at : n;
        memset(&u, 0, sizeof u);
        memcpy(&u, data + at, take);
        at += take;
        bc_input_meta m;
        bc_input_kind kind;
        uint64_t before;
        if (topic == 0) {
            kind = BC_INPUT_SPEED_POSITION;
            before = counted(&l, kind);
            bc_dds_decode_meta(BC_SOURCE_DDS_SPEED_POSITION, t, wall0 + t, wall0 + t - age,
                               u.sp.counter, 0, &m);
            bc_input_speed s;
            bc_input_position p;
            if (bc_dds_decode_speed_position(&u.sp, &s, &p) < 0)
                bc_latch_reject(&l, kind, BC_REJECT_OUT_OF_RANGE);
            else
                bc_latch_speed_position(&l, &m, &s, &p, NULL);
        } else if (topic == 1) {
            kind = BC_INPUT_BRAKE_PIPE;
            before = counted(&l, kind);
            bc_dds_decode_meta(BC_SOURCE_DDS_BRAKE_PIPE, t, wall0 + t, wall0 + t - age,
                               u.bp.counter, 0, &m);
            bc_input_brake b;
            if (bc_dds_decode_brake_pipe(&u.bp, &b) < 0)
                bc_latch_reject(&l, kind, BC_REJECT_OUT_OF_RANGE);
            else
                bc_latch_brake(&l, &m, &b, NULL);
        } else if (topic == 2) {
            kind = BC_INPUT_MOVEMENT_AUTHORITY;
            before = counted(&l, kind);
            bc_dds_decode_meta(BC_SOURCE_DDS_MOVEMENT_AUTHORITY, t, wall0 + t, wall0 + t - age, 0,
                               0, &m);
            m.counter_bits = 0;
            if (bc_dds_decode_movement_authority(&u.ma, &ma) < 0) {
                bc_latch_reject(&l, kind, BC_REJECT_OUT_OF_RANGE);
            } else if (bc_latch_movement_authority(&l, &m, &ma, &cur, &out, NULL) == 0) {
                check_track(&out);
                bool can_stop = (data[at - 1] & 1) != 0; /* the caller's verdict */
                if (bc_latch_movement_authority_done(&l, &m, &ma, can_stop, NULL) == 0)
                    cur = out;
            }
        } else {
            kind = BC_INPUT_TRAIN_DATA;
            before = counted(&l, kind);
            bc_dds_decode_meta(BC_SOURCE_DDS_TRAIN_DATA, t, wall0 + t, wall0 + t - age, 0, 0, &m);
            m.counter_bits = 0;
            bc_input_train_data td;
            bc_dds_decode_train_data(&u.td, &td);
            char why[200];
            if (bc_latch_train_data_check(&l, &m, &td, NULL, why, sizeof why) == 0)
                bc_latch_train_data_applied(&l, &td, t);
        }
        if (counted(&l, kind) != before + 1)
            abort();
        check_latched(&l);
        bc_onboard_inputs in;
        bc_latch_cycle_inputs(&l, t, &in);
        if (in.have_odometry && (!isfinite(in.v_mps) || !isfinite(in.front_m)))
            abort();
    }
    return 0;
}
