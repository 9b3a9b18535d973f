/* Shared by the scenario reader's files (scenario.c: the document, national
 * values, train state, track, options; scenario_train.c: the train and its
 * step lists). Not installed, not part of the API (scenario.h). */
#ifndef BC_IO_SCENARIO_INTERNAL_H
#define BC_IO_SCENARIO_INTERNAL_H

#include <math.h>

#include <jansson.h>

#include "io/json_util.h"
#include "io/scenario.h"

#define N(a) (sizeof(a) / sizeof((a)[0]))
#define RANGE(lo, hi) (&(const bc__jrange){(lo), (hi), 0, 0})
#define RANGE_OPEN(lo, hi, lo_open, hi_open) (&(const bc__jrange){(lo), (hi), (lo_open), (hi_open)})
#define TRY(expr)                                                                                  \
    do {                                                                                           \
        int rc_ = (expr);                                                                          \
        if (rc_ < 0)                                                                               \
            return rc_;                                                                            \
    } while (0)

#define LOC_MAX_M 1.0e7     /* locations on the track axis */
#define SPEED_MAX_KMH 600.0 /* A.3.11 maximum train speed */
#define LENGTH_MAX_M 4095.0 /* A.3.11 train length */
#define LOCATION RANGE(-LOC_MAX_M, LOC_MAX_M)
#define SPEED RANGE(0, SPEED_MAX_KMH)
#define SPEED_POSITIVE RANGE_OPEN(0, SPEED_MAX_KMH, 1, 0)
#define DURATION RANGE(0, INFINITY)
#define LOCACC RANGE(0, 63) /* Q_NVLOCACC / Q_LOCACC: 6 bits of metres */

/* Extend the path by key if obj[key] is an object: 1 (*ret set), 0 if absent
 * and optional, or an error. */
int bc__scen_enter(bc__jctx *c, json_t *obj, const char *key, int required, const char *expected,
                   json_t **ret);

/* The "train" object o (docs/scenario.md 3) into *t; nv (read before) gives
 * Q_NVGUIPERM. The path is at o. */
int bc__scen_read_train(bc__jctx *c, json_t *o, const bc_national_values *nv, bc_etcs_train *t);

#endif
