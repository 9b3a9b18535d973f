/* DDS input samples as the input latch's decoded samples (etcs/latch.h):
 * field copies with the quality and the enumerations passed on raw, so
 * that the latch judges every value and counts an invalid one. Pure, no
 * allocation; used by daemon/dds_inputs.c and tests/fuzz/fuzz_dds_inputs.c. */
#ifndef BC_DDSIO_DECODE_H
#define BC_DDSIO_DECODE_H

#include <stdint.h>

#include "brakecurve.h"
#include "etcs/latch.h"

/* The transport metadata of a DDS sample of source src taken at rx_ns
 * (loop clock), wall_ns (the train's UNIX-epoch clock at reception), with
 * its source time, counter (32 bits) and the samples the reader superseded
 * for it. */
void bc_dds_decode_meta(bc_input_source src, int64_t rx_ns, int64_t wall_ns, int64_t source_time_ns,
                        uint32_t counter, uint32_t superseded, bc_input_meta *ret);

/* Each returns 0, or -EINVAL when bc_dds_sample_check fails (an
 * unterminated train id or a count beyond its array: the caller counts it
 * out_of_range without looking further). */
int bc_dds_decode_speed_position(const brakecurve_SpeedPosition *s, bc_input_speed *ret_speed,
                                 bc_input_position *ret_position);
int bc_dds_decode_brake_pipe(const brakecurve_BrakePipe *s, bc_input_brake *ret);
int bc_dds_decode_movement_authority(const brakecurve_MovementAuthority *s, bc_input_ma *ret);
/* Always decodes; strings_terminated tells the structural check. */
void bc_dds_decode_train_data(const brakecurve_TrainData *s, bc_input_train_data *ret);

#endif
