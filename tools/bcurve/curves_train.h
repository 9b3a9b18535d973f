/* bcurve curves --train: the scenario's train braking description replaced
 * by a gamma braking model derived from a train file (lib/etcs/
 * gamma_physics.h, docs/gamma-physics.md "Using it"). The options, the
 * derivation with fixed parameters, the warnings about what the derived
 * model cannot state, and its part of the JSON object. */
#ifndef BC_TOOLS_CURVES_TRAIN_H
#define BC_TOOLS_CURVES_TRAIN_H

#include <stdbool.h>
#include <stddef.h>
#include <stdio.h>

#include "etcs/model.h"
#include "montecarlo/train_model.h"

#define BC__CURVES_MAX_SETS 64

typedef struct curves_train {
    const char *path; /* --train; NULL: the scenario's own train */
    const char *sets[BC__CURVES_MAX_SETS];
    size_t n_sets;
    bool have_level;         /* --confidence-level given */
    int level;               /* level index (bc_gamma_level); from M_NVEBCL if not given */
    bc_gamma_train_model gt; /* set by bc__curves_train_apply */
} curves_train;

/* Initialise ct: no --train. */
void bc__curves_train_init(curves_train *ct);

/* --confidence C (percent 0: a fraction, the canonical form) or
 * --confidence-level PCT (percent 1, the old spelling): the level of
 * Kdry_rst, one of the ten M_NVEBCL levels. 0, or -1 after a usage message
 * (not a level, given twice). */
int bc__curves_train_confidence(const char *option, const char *val, int percent, curves_train *ct);

/* After all arguments: 0, or -1 after a usage message (--set or
 * --confidence without --train). */
int bc__curves_train_check(const curves_train *ct);

/* With --train: read the train file, derive its gamma models for speeds up
 * to the scenario train's max_speed_kmh, print the warnings (NO_STATISTICS,
 * an extrapolated Kdry_rst at the level used, BEYOND_DATA, NORMAL_ASSUMED)
 * and replace sc's train braking description. Without --train: nothing.
 * Returns BC_EXIT_OK, or BC_EXIT_FAILURE after one error line
 * "bcurve: FILE: reason" (FILE the scenario or the train file). */
int bc__curves_train_apply(const char *scenario_path, curves_train *ct, bc_scenario *sc);

/* The --train part of the JSON object: ',"train_file":...' up to the
 * derived model, nothing without --train. */
void bc__curves_train_write_json(FILE *out, const curves_train *ct);

#endif
