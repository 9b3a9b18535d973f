/* A train file's gamma braking model in place of an ETCS train's braking
 * description (docs/gamma-physics.md "Using it"): what `bcurve curves
 * --train` and brakecurved's train.file both do, with one set of checks.
 *
 * A thin composition: the level index of the confidence level, the model
 * the onboard uses (bc_mc_deployed_model, montecarlo.h: gamma_physics.h's
 * A_brake and T_brake, Kdry_rst at the level refitted to full simulated
 * stops with every source, docs/margins.md) up to the ETCS train's maximum
 * speed with a fixed seed (the same files give the same model), and
 * bc_gamma_physics_apply. In lib/montecarlo because the refit simulates
 * stops. The ETCS train must still meet the scenario's
 * ranges with the train file's length (docs/scenario.md 3, docs/scenario.md):
 * length in (0, 4095] m, antenna offset at most the length. */
#ifndef BC_MONTECARLO_TRAIN_MODEL_H
#define BC_MONTECARLO_TRAIN_MODEL_H

#include <stddef.h>

#include "etcs/model.h"
#include "gamma/gamma_physics.h"
#include "montecarlo/montecarlo.h"
#include "physics/train.h"

#define BC_GAMMA_TRAIN_SEED 1              /* the derivation's fixed seed */
#define BC_GAMMA_TRAIN_MAX_LENGTH_M 4095.0 /* the scenario's train length range */
/* The confidence levels of a derived Kdry_rst, as messages spell them. */
#define BC_GAMMA_LEVELS_TEXT                                                                       \
    "50, 90, 99, 99.9, 99.99, 99.999, 99.9999, 99.99999, 99.999999, 99.9999999"

/* What the messages name. */
typedef struct bc_gamma_train_model_names {
    const char *train;    /* the train file */
    const char *scenario; /* the file the ETCS train comes from */
    const char *level;    /* where the level came from, e.g.
                             "s.json: national_values.M_NVEBCL" */
} bc_gamma_train_model_names;

/* The derived model and what it was derived with. */
typedef struct bc_gamma_train_model {
    bc_gamma_physics_params params; /* defaults, v_max of the ETCS train, BC_GAMMA_TRAIN_SEED */
    bc_gamma_physics model;
    bc_mc_derive_level derivation; /* how Kdry_rst at the level was derived */
    int level;                     /* level index (bc_gamma_level_index) */
    bc_brake_position position;    /* the brake position the ETCS train had, kept */
    double length_m;               /* the train file's */
    double brake_failure_p;        /* the train file's, in the derivation */
} bc_gamma_train_model;

/* Derive the gamma models of the train file's train t (finished) up to
 * tr's maximum speed and replace tr's braking description by the model at
 * level_pct (per cent, one of BC_GAMMA_LEVELS_TEXT). Returns 0 and fills
 * *ret, or a negative errno code with one line "FILE: field: value, what
 * was expected" in err (*tr untouched, *ret unspecified):
 *   -EINVAL  level_pct is not a level (names->level), NULL arguments;
 *   -ERANGE  tr's max_speed_kmh above BC_GAMMA_V_MAX_KMH (names->scenario),
 *            the train file's length outside (0, 4095] m (names->train), tr's
 *            antenna offset beyond that length (names->scenario);
 *   the derivation's -EDOM, -EINVAL, -ENOMEM, -ENODATA (no friction
 *            statistics), -ERANGE (too few stops beyond a bound) ("TRAIN:
 *            no gamma braking model up to V km/h: reason"). */
int bc_gamma_train_model_replace(const bc_train *t, double level_pct,
                                 const bc_gamma_train_model_names *names, bc_etcs_train *tr,
                                 bc_gamma_train_model *ret, char *err, size_t errlen);

#endif
