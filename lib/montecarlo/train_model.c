/* A train file's gamma model in place of an ETCS train's braking
 * description (train_model.h). */
#include "montecarlo/train_model.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "physics/units.h"

/* Speeds in messages are km/h rounded to 1e-9 km/h, like the scenario's
 * grid (docs/scenario.md 8): they were computed once from km/h. */
#define KMH_ROUND 1e9

int bc_gamma_train_model_replace(const bc_train *t, double level_pct,
                                 const bc_gamma_train_model_names *names, bc_etcs_train *tr,
                                 bc_gamma_train_model *ret, char *err, size_t errlen)
{
    if (!t || !names || !names->train || !names->scenario || !names->level || !tr || !ret || !err ||
        errlen == 0)
        return -EINVAL;
    int level;
    if (bc_gamma_level_index(level_pct, &level) < 0) {
        snprintf(err, errlen,
                 "%s: %.10g is not one of the levels of a derived Kdry_rst (expected one of "
                 "" BC_GAMMA_LEVELS_TEXT ")",
                 names->level, level_pct);
        return -EINVAL;
    }
    const double v_max_kmh = round(bc_mps_to_kmh(tr->max_speed_mps) * KMH_ROUND) / KMH_ROUND;
    if (v_max_kmh > BC_GAMMA_V_MAX_KMH) {
        snprintf(err, errlen,
                 "%s: train.max_speed_kmh: %g is above %g km/h, the highest speed of a derived "
                 "gamma model",
                 names->scenario, v_max_kmh, BC_GAMMA_V_MAX_KMH);
        return -ERANGE;
    }
    if (!(t->length_m > 0.0 && t->length_m <= BC_GAMMA_TRAIN_MAX_LENGTH_M)) {
        snprintf(err, errlen, "%s: train length %g m is outside (0, %g] m", names->train,
                 t->length_m, BC_GAMMA_TRAIN_MAX_LENGTH_M);
        return -ERANGE;
    }
    if (tr->antenna_offset_m > t->length_m) {
        snprintf(err, errlen,
                 "%s: train.antenna_offset_m: %g m is beyond the length %g m of the train in %s "
                 "(expected at most the train length)",
                 names->scenario, tr->antenna_offset_m, t->length_m, names->train);
        return -ERANGE;
    }
    bc_gamma_train_model *g = ret;
    bc_gamma_physics_params p;
    bc_gamma_physics_params_default(&p);
    p.v_max_mps = tr->max_speed_mps;
    p.seed = BC_GAMMA_TRAIN_SEED;
    /* Kdry_rst at the level from full simulated stops with every source
     * (docs/margins.md): seconds, a preparation step */
    bc_mc_derivation *info = malloc(sizeof *info);
    const long ncpu = sysconf(_SC_NPROCESSORS_ONLN);
    int rc =
        info ? bc_mc_deployed_model(t, tr->max_speed_mps, level,
                                    ncpu < 1 ? 1 : (ncpu > 16 ? 16 : (int)ncpu), &g->model, info)
             : -ENOMEM;
    if (rc == 0)
        g->derivation = info->level[level];
    char why[400] = "";
    if (rc < 0)
        bc_mc_derive_strerror(rc, t, t->brake_failure_p, info ? info->failed_stratum : -1,
                              info ? info->failed_stratum_p : 0.0, why, sizeof why);
    free(info);
    if (rc == 0) {
        g->params = p;
        g->level = level;
        g->position = tr->kind == BC_TRAIN_LAMBDA ? tr->lambda.position : tr->gamma.position;
        g->length_m = t->length_m;
        g->brake_failure_p = t->brake_failure_p;
        rc = bc_gamma_physics_apply(&g->model, level, t->length_m, tr);
        if (rc < 0)
            bc_mc_derive_strerror(rc, t, t->brake_failure_p, -1, 0.0, why, sizeof why);
    }
    if (rc < 0) {
        snprintf(err, errlen, "%s: no gamma braking model up to %g km/h: %s", names->train,
                 v_max_kmh, why);
        return rc;
    }
    return 0;
}
