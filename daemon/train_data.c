/* TrainData over DDS (docs/daemon.md, "Train data"): the input latch checks
 * a sample field by field (NaN, enumerations, ranges, an increasing
 * version); here the model it asks for is checked against what the daemon
 * can supply and, if usable, switches the onboard train from the next
 * cycle on. The models it may select are prepared at
 * start-up (bc_daemon_models_init), so that applying one is a fixed-size
 * copy: no allocation. A rejected sample is counted in Health by reason,
 * named on stderr once, and the train in use is kept. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "daemon.h"
#include "ddsio/dds.h"
#include "etcs/context.h"
#include "etcs/conversion.h"

_Static_assert((int)brakecurve_MODEL_LAMBDA == (int)BC_MODEL_LAMBDA, "ModelSource");
_Static_assert((int)brakecurve_MODEL_GAMMA == (int)BC_MODEL_GAMMA, "ModelSource");
_Static_assert((int)brakecurve_MODEL_PHYSICS == (int)BC_MODEL_PHYSICS, "ModelSource");

/* Agreement of the summary with the configured train file: its length
 * within 1 cm, its mass within 0.1 %. */
#define FILE_LENGTH_TOL_M 0.01
#define FILE_MASS_TOL 1e-3

/* A trial preparation of the new train on the current track, so that a
 * train the curves cannot use is rejected before it is applied (static:
 * the context is large). */
static bc_scenario trial_sc;
static bc_etcs_context trial_ctx;
static bc_etcs_train next_train;

void bc_daemon_models_init(bc_daemon *d, const bc_etcs_train *scenario_train,
                           const bc_etcs_train *configured)
{
    bc_train_models *m = &d->models;
    m->configured = *configured;
    m->configured_source = d->cfg.train_file_path[0]             ? BC_MODEL_PHYSICS
                           : configured->kind == BC_TRAIN_LAMBDA ? BC_MODEL_LAMBDA
                                                                 : BC_MODEL_GAMMA;
    m->model_v_max_mps = configured->max_speed_mps;
    if (scenario_train->kind == BC_TRAIN_LAMBDA) {
        m->lambda_base = scenario_train->lambda;
    } else {
        /* the scenario reader's defaults (docs/scenario.md): Kv_int 0.7, Kr_int
         * 0.9 for every speed and length, Kt_int 1.1 */
        memset(&m->lambda_base, 0, sizeof m->lambda_base);
        m->lambda_base.kv_int.k = (bc_step_fn){1, {0.0}, {0.7}};
        m->lambda_base.kr_int = (bc_step_fn){1, {0.0}, {0.9}};
        m->lambda_base.kt_int = 1.1;
    }
    d->model_source = m->configured_source;
}

/* Why a sample is refused: the reason counted and the text printed. */
typedef struct refusal {
    bc_reject_reason reason;
    char text[200];
} refusal;

static int refuse(refusal *r, bc_reject_reason why, const char *field, double value,
                  const char *expected)
{
    r->reason = why;
    snprintf(r->text, sizeof r->text, "%s %.10g, expected %s", field, value, expected);
    return -1;
}

/* The physics model is the configured train file's: the sample must name
 * that file and agree with its consist. */
static int check_physics(const bc_train_models *m, const brakecurve_TrainData *s, refusal *r)
{
    if (!m->file_name[0])
        return refuse(r, BC_REJECT_OUT_OF_RANGE, "model_source", (double)s->model_source,
                      "MODEL_LAMBDA or MODEL_GAMMA (no train file configured)");
    if (strcmp(s->train_file, m->file_name) != 0) {
        r->reason = BC_REJECT_OUT_OF_RANGE;
        snprintf(r->text, sizeof r->text,
                 "train_file \"%.63s\", expected \"%s\" (the configured one)", s->train_file,
                 m->file_name);
        return -1;
    }
    if (fabs(s->length_m - m->file_length_m) > FILE_LENGTH_TOL_M)
        return refuse(r, BC_REJECT_OUT_OF_RANGE, "length_m", s->length_m,
                      "the train file's length +- 0.01 m");
    if (s->n_vehicles != (uint32_t)m->file_vehicles)
        return refuse(r, BC_REJECT_OUT_OF_RANGE, "n_vehicles", (double)s->n_vehicles,
                      "the train file's vehicle count");
    if (fabs(s->mass_kg - m->file_mass_kg) > FILE_MASS_TOL * m->file_mass_kg)
        return refuse(r, BC_REJECT_OUT_OF_RANGE, "mass_kg", s->mass_kg,
                      "the train file's mass +- 0.1 %");
    return 0;
}

/* The train the sample describes, from the prepared models, into *t. */
static int make_train(const bc_train_models *m, const brakecurve_TrainData *s, bc_etcs_train *t,
                      refusal *r)
{
    *t = m->configured;
    switch (s->model_source) {
    case brakecurve_MODEL_LAMBDA:
        if (bc_conversion_applicable(s->brake_percentage_pct, (bc_brake_position)s->brake_position,
                                     s->length_m, s->max_speed_mps) < 0)
            return refuse(r, BC_REJECT_OUT_OF_RANGE, "brake_percentage_pct",
                          s->brake_percentage_pct,
                          "30-250 % with length <= 900 m (passenger) / 1500 m (freight) and "
                          "max speed <= 200 km/h (conversion model)");
        t->kind = BC_TRAIN_LAMBDA;
        t->lambda = m->lambda_base;
        t->lambda.lambda_pct = s->brake_percentage_pct;
        t->lambda.position = (bc_brake_position)s->brake_position;
        break;
    case brakecurve_MODEL_GAMMA:
        if (m->configured_source != BC_MODEL_GAMMA)
            return refuse(r, BC_REJECT_OUT_OF_RANGE, "model_source", (double)s->model_source,
                          "a model the configuration supplies (MODEL_GAMMA needs a scenario "
                          "with gamma models)");
        break;
    default: /* MODEL_PHYSICS */
        if (check_physics(m, s, r) < 0)
            return -1;
        break;
    }
    if (s->model_source != brakecurve_MODEL_LAMBDA && s->max_speed_mps > m->model_v_max_mps)
        return refuse(r, BC_REJECT_OUT_OF_RANGE, "max_speed_mps", s->max_speed_mps,
                      "at most the configured model's maximum speed");
    t->length_m = s->length_m;
    t->max_speed_mps = s->max_speed_mps;
    return 0;
}

void bc_daemon_apply_train_data(bc_daemon *d, const bc_input_meta *m, const bc_input_train_data *t,
                                const void *sample)
{
    const brakecurve_TrainData *s = sample;
    refusal r;
    int rc = bc_latch_train_data_check(&d->latch, m, t, &r.reason, r.text, sizeof r.text);
    if (rc != 0) {
        fprintf(stderr, "brakecurved: TrainData version %u rejected (%s): %s; train data kept\n",
                (unsigned)t->version, bc_reject_reason_name(r.reason), r.text);
        return;
    }
    rc = make_train(&d->models, s, &next_train, &r);
    if (rc == 0) {
        /* the curves must be buildable with it: the trial on the current track */
        trial_sc = d->ob->sc;
        trial_sc.train = next_train;
        bc_etcs_diag diag;
        if (bc_ctx_init(&trial_ctx, &trial_sc, &diag) < 0) {
            r.reason = BC_REJECT_OUT_OF_RANGE;
            snprintf(r.text, sizeof r.text, "%.80s: %.100s", diag.path, diag.reason);
            rc = -1;
        }
    }
    if (rc < 0) {
        bc_latch_reject(&d->latch, BC_INPUT_TRAIN_DATA, r.reason);
        fprintf(stderr, "brakecurved: TrainData version %u rejected (%s): %s; train data kept\n",
                (unsigned)s->version, bc_dds_reject_reason_name((int)r.reason), r.text);
        return;
    }
    bc_onboard_set_train(d->ob, &next_train);
    d->models.have_version = true;
    d->models.version = s->version;
    d->model_source = (bc_model_source)s->model_source;
    bc_latch_train_data_applied(&d->latch, t, m->rx_ns);
}
