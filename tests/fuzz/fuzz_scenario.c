/* libFuzzer target for the scenario reader (lib/io/scenario.c).
 *
 * Input: the document. Seed corpus: the ERA reference cases in
 * tests/data/etcs. The reader must never crash, leak or read out of
 * bounds, must leave a one-line message on failure, and a scenario it accepts
 * must satisfy the invariants of lib/etcs/model.h (step lists of 1 to 7 or 5
 * entries from exactly 0, strictly increasing; profiles within
 * BC_ETCS_MAX_PROFILE and strictly increasing; the target ahead of the
 * front). */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "io/scenario.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static void check_steps(const bc_step_fn *f, int max)
{
    if (f->n < 1 || f->n > max || f->from[0] != 0)
        abort();
    for (int i = 1; i < f->n; i++)
        if (!(f->from[i] > f->from[i - 1]))
            abort();
}

static void check_gamma_set(const bc_gamma_set *g)
{
    check_steps(&g->emergency.a_mps2, BC_ETCS_MAX_STEPS);
    check_steps(&g->service.a_mps2, BC_ETCS_MAX_STEPS);
    check_steps(&g->kdry_rst, BC_ETCS_MAX_STEPS);
    check_steps(&g->kwet_rst, BC_ETCS_MAX_STEPS);
}

static void check(const bc_scenario *s)
{
    const bc_etcs_train *t = &s->train;
    const bc_track *tr = &s->track;
    if (t->kind == BC_TRAIN_GAMMA) {
        check_gamma_set(&t->gamma.normal);
        if (t->gamma.has_inhibited)
            check_gamma_set(&t->gamma.inhibited);
    } else {
        const bc_kv_int *kv = &t->lambda.kv_int;
        if (kv->is_ab) {
            check_steps(&kv->a, BC_ETCS_MAX_K_STEPS);
            check_steps(&kv->b, BC_ETCS_MAX_K_STEPS);
            if (kv->a.n != kv->b.n || !(kv->a_nvp12_mps2 < kv->a_nvp23_mps2))
                abort();
        } else {
            check_steps(&kv->k, BC_ETCS_MAX_K_STEPS);
        }
        check_steps(&t->lambda.kr_int, BC_ETCS_MAX_K_STEPS);
    }
    if (t->normal_service.present) {
        check_steps(&t->normal_service.a_mps2, BC_ETCS_MAX_STEPS);
        check_steps(&t->normal_service.kn_plus, BC_ETCS_MAX_K_STEPS);
        check_steps(&t->normal_service.kn_minus, BC_ETCS_MAX_K_STEPS);
    }
    if (tr->n_gradients < 0 || tr->n_gradients > BC_ETCS_MAX_PROFILE || tr->n_mrsp < 1 ||
        tr->n_mrsp > BC_ETCS_MAX_PROFILE || tr->n_reduced_adhesion < 0 ||
        tr->n_reduced_adhesion > BC_ETCS_MAX_PROFILE)
        abort();
    for (int i = 1; i < tr->n_gradients; i++)
        if (!(tr->gradients[i].from_m > tr->gradients[i - 1].from_m))
            abort();
    for (int i = 1; i < tr->n_mrsp; i++)
        if (!(tr->mrsp[i].from_m > tr->mrsp[i - 1].from_m))
            abort();
    double r = tr->target.kind == BC_TARGET_EOA_SVL ? tr->target.eoa_m : tr->target.location_m;
    if (!(r > s->state.front_m) || tr->target.svl_m < tr->target.eoa_m ||
        !isfinite(t->max_speed_mps) || memchr(s->name, '\0', sizeof s->name) == NULL)
        abort();
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    bc_scenario *s = malloc(sizeof *s);
    char err[256];
    if (!s)
        return 0;
    err[0] = '\0';
    int rc = bc_scenario_parse((const char *)data, size, "fuzz.json", s, err, sizeof err);
    if (rc < 0 && (err[0] == '\0' || strchr(err, '\n')))
        abort();
    if (rc == 0)
        check(s);
    free(s);
    return 0;
}
