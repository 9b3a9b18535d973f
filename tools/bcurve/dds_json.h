/* The DDS samples of brakecurve as JSON objects (docs/dds.md): "topic" and
 * the sample's fields under their IDL names, SI units, enumerations by
 * name, null for NaN. Shared by `bcurve watch --json` and `bcurve display`
 * (its /events stream). */
#ifndef BC_TOOLS_DDS_JSON_H
#define BC_TOOLS_DDS_JSON_H

#include <jansson.h>

#include "ddsio/dds.h"

/* A new JSON object for sample (of topic t), or NULL (out of memory, a
 * topic without a converter). info (may be NULL) adds the writer's DDS
 * timestamp: "source_time_ns" on the outputs (SupervisionLimits, Health,
 * BrakingCurves, TrackProfile), "dds_source_time_ns" on SpeedPosition and
 * MovementAuthority (their own source_time_ns is the measurement's). */
json_t *bc_dds_json(bc_dds_topic t, const void *sample, const bc_dds_sample_info *info);

/* "SupervisionLimits", ... : the topic name without "brakecurve/". */
const char *bc_dds_json_topic(bc_dds_topic t);

#endif
