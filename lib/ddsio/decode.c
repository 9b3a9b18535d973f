/* DDS input samples as the latch's decoded samples (ddsio/decode.h). */
#include "ddsio/decode.h"

#include <errno.h>
#include <math.h>
#include <string.h>

#include "ddsio/dds.h"

void bc_dds_decode_meta(bc_input_source src, int64_t rx_ns, int64_t wall_ns, int64_t source_time_ns,
                        uint32_t counter, uint32_t superseded, bc_input_meta *ret)
{
    memset(ret, 0, sizeof *ret);
    ret->source = src;
    ret->rx_ns = rx_ns;
    ret->has_source_time = true;
    ret->source_time_ns = source_time_ns;
    ret->rx_wall_ns = wall_ns;
    ret->counter = counter;
    ret->counter_bits = 32;
    ret->superseded = superseded;
    ret->crc = BC_CRC_NONE;
}

/* SpeedQuality 0..2 are the latch's valid / degraded / invalid; any other
 * value is no quality (the latch counts it as an invalid enumeration). */
static int quality_status(uint32_t q)
{
    return q <= (uint32_t)brakecurve_QUALITY_INVALID ? (int)q : -1;
}

int bc_dds_decode_speed_position(const brakecurve_SpeedPosition *s, bc_input_speed *ret_speed,
                                 bc_input_position *ret_position)
{
    if (bc_dds_sample_check(BC_DDS_SPEED_POSITION, s) < 0)
        return -EINVAL;
    int status = quality_status((uint32_t)s->quality);
    *ret_speed = (bc_input_speed){s->v_mps, s->a_mps2, status};
    /* over = max - est, under = est - min: fronts out of order give a
     * negative side, which the latch rejects */
    *ret_position = (bc_input_position){s->d_est_front_m, s->d_max_safe_front_m - s->d_est_front_m,
                                        s->d_est_front_m - s->d_min_safe_front_m, status};
    return 0;
}

int bc_dds_decode_brake_pipe(const brakecurve_BrakePipe *s, bc_input_brake *ret)
{
    if (bc_dds_sample_check(BC_DDS_BRAKE_PIPE, s) < 0)
        return -EINVAL;
    *ret = (bc_input_brake){s->p_kpa, NAN, BC_INPUT_VALID};
    return 0;
}

int bc_dds_decode_movement_authority(const brakecurve_MovementAuthority *s, bc_input_ma *ret)
{
    if (bc_dds_sample_check(BC_DDS_MOVEMENT_AUTHORITY, s) < 0)
        return -EINVAL;
    ret->ma_id = s->ma_id;
    ret->level = s->level;
    ret->eoa_m = s->eoa_m;
    ret->svl_m = s->svl_m;
    ret->release_kind = (int)s->release_kind;
    ret->v_release_mps = s->v_release_mps;
    ret->n_targets = s->n_targets;
    for (uint32_t i = 0; i < s->n_targets; i++) {
        ret->targets[i].kind = (int)s->targets[i].kind;
        ret->targets[i].location_m = s->targets[i].location_m;
        ret->targets[i].v_target_mps = s->targets[i].v_target_mps;
    }
    ret->n_gradients = s->n_gradients;
    for (uint32_t i = 0; i < s->n_gradients; i++)
        ret->gradients[i] = (bc_gradient_elem){s->gradients[i].from_m, s->gradients[i].permille};
    ret->n_mrsp = s->n_mrsp;
    for (uint32_t i = 0; i < s->n_mrsp; i++)
        ret->mrsp[i] = (bc_mrsp_elem){s->mrsp[i].from_m, s->mrsp[i].speed_mps};
    return 0;
}

void bc_dds_decode_train_data(const brakecurve_TrainData *s, bc_input_train_data *ret)
{
    ret->version = s->version;
    ret->model_source = (int)s->model_source;
    ret->brake_position = (int)s->brake_position;
    ret->brake_percentage_pct = s->brake_percentage_pct;
    ret->length_m = s->length_m;
    ret->max_speed_mps = s->max_speed_mps;
    ret->mass_kg = s->mass_kg;
    ret->n_vehicles = s->n_vehicles;
    ret->strings_terminated = bc_dds_sample_check(BC_DDS_TRAIN_DATA, s) == 0 &&
                              memchr(s->train_file, '\0', sizeof s->train_file) != NULL;
}
