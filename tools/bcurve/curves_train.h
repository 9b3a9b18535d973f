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
#include "gamma/train_model.h"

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

/* If argv[*i] is --train, --train-set or --confidence-level, take it (and
 * its value) and return 1; 0 if it is another argument; -1 after a usage
 * message. */
int bc__curves_train_option(int argc, char **argv, int *i, curves_train *ct);

/* After all arguments: 0, or -1 after a usage message (--train-set or
 * --confidence-level without --train, --train twice). */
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
