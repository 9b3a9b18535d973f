/* One Monte Carlo stop with every sampled source, and the threaded loop
 * over stops (mc_internal.h, docs/montecarlo.md "Sources" and
 * "Reproducibility and threads"). */
#include <errno.h>
#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "montecarlo/mc_internal.h"
#include "stats/rng.h"

static int sources_on(const bc_mc_params *p)
{
    for (int s = 0; s < BC_MC_SOURCES; s++) {
        if (p->source[s].cv > 0.0)
            return 1;
    }
    return 0;
}

/* Does source s draw one normal per braked vehicle (per vehicle: mass)? */
static int per_vehicle(const bc_mc_params *p, int s)
{
    return s != BC_MC_PIPE && p->source[s].correlation < 1.0;
}

/* Does source k act on (and, per vehicle, draw a normal for) vehicle v?
 * The mass on every vehicle, the others on braked vehicles. */
static int acts_on(const bc_train *t, int k, int v)
{
    return k == BC_MC_MASS || t->vehicles[v].braked;
}

int bc__mc_n_units(const bc_train *t)
{
    int n = 0;
    for (int v = 0; v < t->n_vehicles; v++)
        n += t->vehicles[v].braked ? bc_vehicle_brake_units(&t->vehicles[v]) : 0;
    return n;
}

void bc__mc_classes_of(const bc_train *t, bc__mc_classes *ret)
{
    memset(ret, 0, sizeof *ret);
    int rep[BC__MC_MAX_CLASSES]; /* a vehicle of each class */
    for (int v = 0; v < t->n_vehicles; v++) {
        const bc_vehicle *a = &t->vehicles[v];
        if (!a->braked)
            continue;
        int c = 0;
        for (; c < ret->n; c++) {
            const bc_vehicle *b = &t->vehicles[rep[c]];
            if (a->friction_law == b->friction_law && a->gain_n_per_bar == b->gain_n_per_bar &&
                a->mass_kg == b->mass_kg && bc_vehicle_brake_units(a) == bc_vehicle_brake_units(b))
                break;
        }
        if (c == ret->n && ret->n < BC__MC_MAX_CLASSES)
            rep[ret->n++] = v;
        else if (c == ret->n)
            c = BC__MC_MAX_CLASSES - 1; /* a further kind: with the last */
        ret->of[v] = (unsigned char)c;
        ret->units[c] += bc_vehicle_brake_units(a);
    }
}

double bc__mc_binomial_pmf(int n, int k, double p)
{
    return exp(lgamma(n + 1.0) - lgamma(k + 1.0) - lgamma(n - k + 1.0) + k * log(p) +
               (n - k) * log1p(-p));
}

typedef struct strata_walk {
    const bc__mc_classes *c;
    double pf, min_p, rest;
    bc__mc_stratum *out, cur;
    int n;
} strata_walk;

/* Classes c.. of the current partial stratum of probability pp: a
 * completion below min_p adds its whole share (every completion of it) to
 * rest. */
static int strata_from(strata_walk *w, int c, double pp)
{
    if (c == w->c->n) {
        if (w->n == BC__MC_MAX_STRATA)
            return -E2BIG;
        w->cur.p = pp;
        w->out[w->n++] = w->cur;
        return 0;
    }
    for (int k = 0; k <= w->c->units[c]; k++) {
        const double pk = pp * bc__mc_binomial_pmf(w->c->units[c], k, w->pf);
        if (!(pk >= w->min_p)) {
            w->rest += pk;
            continue;
        }
        w->cur.k[c] = k;
        w->cur.failed += k;
        const int rc = strata_from(w, c + 1, pk);
        w->cur.failed -= k;
        w->cur.k[c] = 0;
        if (rc < 0)
            return rc;
    }
    return 0;
}

int bc__mc_strata(const bc__mc_classes *c, double pf, double min_p, bc__mc_stratum **ret,
                  double *ret_rest)
{
    strata_walk w;
    memset(&w, 0, sizeof w);
    w.c = c;
    w.pf = pf;
    w.min_p = min_p;
    w.out = malloc(BC__MC_MAX_STRATA * sizeof *w.out);
    if (!w.out)
        return -ENOMEM;
    const int rc = strata_from(&w, 0, 1.0);
    if (rc < 0) {
        free(w.out);
        return rc;
    }
    *ret = w.out;
    *ret_rest = w.rest;
    return w.n;
}

int bc__mc_sampler_init(bc__mc_sampler *s, const bc_train *t, const bc_mc_params *p,
                        int no_resistance)
{
    memset(s, 0, sizeof *s);
    s->t = t;
    s->p = *p;
    s->no_resistance = no_resistance;
    s->dof = INFINITY;
    for (int k = 0; k < t->n_vehicles; k++) {
        s->n_braked += t->vehicles[k].braked != 0;
    }
    s->n_units = bc__mc_n_units(t);
    int rc = 0;
    if (p->friction) {
        bc_gamma_physics_params gp;
        bc_gamma_physics_params_default(&gp);
        gp.correlation = p->correlation;
        gp.dt_s = p->dt_s;
        rc = bc_gamma_draw_create(t, &gp, p->v0_mps, &s->draw);
        if (rc < 0)
            return rc;
        s->dof = bc_gamma_draw_dof(s->draw);
    }
    s->any_source = sources_on(p) || p->brake_failure_p > 0.0;
    s->vehicle_gains = p->source[BC_MC_GAIN].cv > 0.0 || p->brake_failure_p > 0.0;
    s->fixed = NULL;
    bc__mc_classes_of(t, &s->classes);
    s->line_common = s->draw && bc_gamma_draw_n_laws(s->draw) >= 2 && p->line_correlation > 0.0;
    s->shared_plan = !s->any_source && (!s->draw || bc_gamma_draw_shares_plan(s->draw));
    rc = bc_stop_config_default(t, &s->cfg);
    s->cfg.mode = p->mode;
    s->cfg.demand = 1.0;
    s->cfg.dt_s = p->dt_s;
    if (rc < 0)
        bc__mc_sampler_free(s);
    return rc;
}

void bc__mc_sampler_free(bc__mc_sampler *s)
{
    bc_gamma_draw_destroy(s->draw);
    s->draw = NULL;
}

void bc__mc_tilt_init(const bc__mc_sampler *s, bc__mc_tilt *ret)
{
    memset(ret, 0, sizeof *ret);
    ret->m[BC__MC_CHI2] = 1.0;
    const bc_mc_params *p = &s->p;
    if (s->draw) {
        int any_res = 0;
        for (int l = 0; l < bc_gamma_draw_n_laws(s->draw); l++) {
            double mean, ci, res;
            bc_gamma_draw_law_stats(s->draw, l, &mean, &ci, &res);
            ret->active[BC__MC_GL + l] =
                ci > 0.0 && !(s->line_common && p->line_correlation >= 1.0);
            ret->active[BC__MC_G0] |= ci > 0.0 && s->line_common;
            any_res |= res > 0.0;
            ret->active[BC__MC_CHI2] |= isfinite(s->dof) && (ci > 0.0 || res > 0.0);
        }
        ret->active[BC__MC_Z0] = any_res && p->correlation > 0.0;
        ret->active[BC__MC_ZK] = any_res && p->correlation < 1.0;
    }
    for (int k = 0; k < BC_MC_SOURCES; k++) {
        const int on = p->source[k].cv > 0.0;
        ret->active[BC__MC_SC + k] = on && (k == BC_MC_PIPE || p->source[k].correlation > 0.0);
        ret->active[BC__MC_SV + k] = on && per_vehicle(p, k);
    }
    ret->m[BC__MC_FAIL] = p->brake_failure_p;
    ret->active[BC__MC_FAIL] = p->brake_failure_p > 0.0 && s->n_units > 0 && !s->fixed;
}

/* z + m, the log likelihood ratio of the shift added to *lw:
 * phi(z') / phi(z' - m) = exp(-m z' + m^2 / 2). Unchanged for m = 0. */
static double shifted(double z, double m, double *lw)
{
    if (m == 0.0)
        return z;
    z += m;
    *lw += -m * z + 0.5 * m * m;
    return z;
}

/* Mean 1, relative standard deviation cv, for a standard normal e. */
static double lognormal_factor(double cv, double e)
{
    const double s2 = log1p(cv * cv);
    return exp(sqrt(s2) * e - 0.5 * s2);
}

/* The cylinder of the stop's mode of vehicle k from the original's, with
 * dead-time, build-up and pressure factors fd, fb, fp (montecarlo.h). */
static void apply_cylinder(const bc_cylinder *c0, double fd, double fb, double fp, bc_cylinder *c)
{
    *c = *c0;
    c->p_max_bar = c0->p_max_bar * fp;
    switch (c0->model) {
    case BC_CYLINDER_SMOOTHSTEP:
        c->t_start_s = c0->t_start_s * fd;
        c->t_end_s = c->t_start_s + (c0->t_end_s - c0->t_start_s) * fb;
        break;
    case BC_CYLINDER_EXPONENTIAL:
        c->delay_s = c0->delay_s * fd;
        c->delay_s_per_m = c0->delay_s_per_m * fd;
        c->delta_per_s = c0->delta_per_s / fb;
        c->delta_per_s_per_m = c0->delta_per_s_per_m / fb;
        break;
    case BC_CYLINDER_TWO_STAGE:
        c->delay_s = c0->delay_s * fd;
        c->stage1_s = c0->stage1_s * fb;
        c->stage1_bar = c0->stage1_bar * fp;
        c->ramp_bar_per_s = c0->ramp_bar_per_s * fp / fb;
        break;
    }
}

/* One failed brake unit of vehicle v: its gain multiplier loses the
 * unit's share of the force (1 / brake_units of the multiplier drawn). */
static void fail_unit(const bc_train *t, int v, bc__mc_stopvars *sv)
{
    const int u = bc_vehicle_brake_units(&t->vehicles[v]);
    sv->gain[v] = u > 1 ? sv->gain[v] - sv->gain0[v] / u : 0.0;
    if (sv->gain[v] < 1e-12 * sv->gain0[v])
        sv->gain[v] = 0.0;
}

/* Draw the non-friction sources from r (after the friction's draws), each
 * source's common normal then, if per vehicle, one normal per vehicle it
 * acts on, then the brake failures (one uniform per braked vehicle), and
 * set work's fields from the original's; sv->gain receives the vehicles'
 * gain multipliers (applied with the friction, bc__mc_apply_friction). */
static void draw_sources(const bc__mc_sampler *s, const bc__mc_tilt *tl, bc_rng *r, bc_train *work,
                         double *lw, double *x, bc__mc_stopvars *sv)
{
    const bc_train *t = s->t;
    const bc_mc_params *p = &s->p;
    static const double zero[BC__MC_NVAR];
    const double *m = tl ? tl->m : zero;
    double f[BC_MC_SOURCES][BC_TRAIN_MAX_VEHICLES];
    double f_common[BC_MC_SOURCES];
    for (int k = 0; k < BC_MC_SOURCES; k++) {
        f_common[k] = 1.0;
        const double cv = p->source[k].cv;
        if (!(cv > 0.0))
            continue;
        const double c = shifted(bc_rng_normal(r), m[BC__MC_SC + k], lw);
        x[BC__MC_SC + k] = c;
        if (!per_vehicle(p, k)) {
            f_common[k] = lognormal_factor(cv, c);
            continue;
        }
        const double rho = p->source[k].correlation;
        const double sc = sqrt(rho), si = sqrt(1.0 - rho);
        double sum = 0.0;
        int nv = 0;
        for (int v = 0; v < t->n_vehicles; v++) {
            if (!acts_on(t, k, v))
                continue;
            const double e = shifted(bc_rng_normal(r), m[BC__MC_SV + k], lw);
            sum += e;
            nv++;
            f[k][v] = lognormal_factor(cv, sc * c + si * e);
        }
        x[BC__MC_SV + k] = nv > 0 ? sum / nv : 0.0;
    }
#define FAC(k, v) (p->source[k].cv > 0.0 && per_vehicle(p, k) ? f[k][v] : f_common[k])
    const int mode = (int)p->mode;
    for (int v = 0; v < t->n_vehicles; v++) {
        const bc_vehicle *v0 = &t->vehicles[v];
        if (!v0->braked)
            continue;
        bc_vehicle *w = &work->vehicles[v];
        apply_cylinder(&v0->cylinder[mode], FAC(BC_MC_DELAY, v), FAC(BC_MC_BUILDUP, v),
                       FAC(BC_MC_PRESSURE, v), &w->cylinder[mode]);
        w->braked_weight_fraction = v0->braked_weight_fraction * FAC(BC_MC_ADHESION, v);
        sv->gain[v] = sv->gain0[v] = FAC(BC_MC_GAIN, v);
    }
    if (p->source[BC_MC_MASS].cv > 0.0) {
        /* the load changes, the rotating masses do not: M (1 + beta) ->
         * M f + M beta */
        double mass = 0.0, eq_mass = 0.0;
        for (int v = 0; v < t->n_vehicles; v++) {
            const bc_vehicle *v0 = &t->vehicles[v];
            bc_vehicle *w = &work->vehicles[v];
            const double fm = FAC(BC_MC_MASS, v);
            w->mass_kg = v0->mass_kg * fm;
            w->rot_mass_factor = v0->rot_mass_factor / fm;
            mass += w->mass_kg;
            eq_mass += w->mass_kg * (1.0 + w->rot_mass_factor);
        }
        work->mass_kg = mass;
        work->equivalent_mass_kg = eq_mass;
    }
#undef FAC
    work->pipe.propagation_mps = t->pipe.propagation_mps / f_common[BC_MC_PIPE];
    sv->failed = 0;
    const double pf = p->brake_failure_p;
    if (pf > 0.0 && s->fixed) {
        /* exactly k_c failed brake units in each class c: a uniform subset
         * of the class's units (partial Fisher-Yates, one uniform per
         * failed unit) */
        const bc__mc_classes *cl = &s->classes;
        short idx[BC_TRAIN_MAX_VEHICLES * BC_VEHICLE_MAX_BRAKE_UNITS];
        for (int c = 0; c < cl->n; c++) {
            int nu = 0;
            for (int v = 0; v < t->n_vehicles; v++) {
                if (!t->vehicles[v].braked || cl->of[v] != c)
                    continue;
                for (int u = 0; u < bc_vehicle_brake_units(&t->vehicles[v]); u++)
                    idx[nu++] = (short)v;
            }
            const int k = s->fixed->k[c] < nu ? s->fixed->k[c] : nu;
            for (int j = 0; j < k; j++) {
                int r_j = j + (int)(bc_rng_uniform(r) * (double)(nu - j));
                r_j = r_j < nu ? r_j : nu - 1;
                const short tmp = idx[j];
                idx[j] = idx[r_j];
                idx[r_j] = tmp;
                fail_unit(t, idx[j], sv);
            }
            sv->failed += k;
        }
        x[BC__MC_FAIL] = s->n_units > 0 ? (double)sv->failed / s->n_units : 0.0;
    } else if (pf > 0.0) {
        /* Bernoulli(pf) per braked unit, drawn as Bernoulli(q) under the
         * proposal: p / q at a failure, (1 - p) / (1 - q) otherwise */
        const double q = tl && tl->active[BC__MC_FAIL] ? tl->m[BC__MC_FAIL] : pf;
        const double lw_fail = q != pf ? log(pf / q) : 0.0;
        const double lw_ok = q != pf ? log1p(-pf) - log1p(-q) : 0.0;
        for (int v = 0; v < t->n_vehicles; v++) {
            for (int u = 0; t->vehicles[v].braked && u < bc_vehicle_brake_units(&t->vehicles[v]);
                 u++) {
                const int failed = bc_rng_uniform(r) < q;
                *lw += failed ? lw_fail : lw_ok;
                if (failed) {
                    fail_unit(t, v, sv);
                    sv->failed++;
                }
            }
        }
        x[BC__MC_FAIL] = s->n_units > 0 ? (double)sv->failed / s->n_units : 0.0;
    }
}

void bc__mc_apply_friction(const bc__mc_sampler *s, const bc_gamma_draw *d,
                           const bc__mc_stopvars *sv, bc_train *work)
{
    const bc_train *t = s->t;
    if (s->vehicle_gains) { /* from the original's: the law-scale path leaves gains alone */
        for (int v = 0; v < t->n_vehicles; v++)
            work->vehicles[v].gain_n_per_bar = t->vehicles[v].gain_n_per_bar;
    }
    if (d)
        bc_gamma_draw_apply(d, &sv->fv, work);
    if (s->vehicle_gains) {
        for (int v = 0; v < t->n_vehicles; v++) {
            if (t->vehicles[v].braked)
                work->vehicles[v].gain_n_per_bar *= sv->gain[v];
        }
    }
}

/* Friction variates under the proposal into *ret_v (applied later). */
static void draw_friction(const bc__mc_sampler *s, const bc__mc_tilt *tl, bc_rng *r, double *lw,
                          double *x, bc_gamma_variates *ret_v)
{
    bc_gamma_variates v;
    bc_gamma_draw_variates(s->draw, r, &v);
    const int nl = bc_gamma_draw_n_laws(s->draw);
    if (tl) {
        const double kappa = tl->m[BC__MC_CHI2];
        if (tl->active[BC__MC_CHI2] && kappa != 1.0) {
            /* Gamma(dof / 2, scale 2) -> scale 2 kappa: p / q at x' =
             * kappa^(dof / 2) exp(-x' / 2 + x' / (2 kappa)) */
            v.chi2 *= kappa;
            *lw += 0.5 * s->dof * log(kappa) - 0.5 * v.chi2 + 0.5 * v.chi2 / kappa;
        }
        v.z0 = shifted(v.z0, tl->m[BC__MC_Z0], lw);
        for (int l = 0; l < nl; l++)
            v.gl[l] = shifted(v.gl[l], tl->m[BC__MC_GL + l], lw);
        for (int k = 0; k < s->t->n_vehicles; k++) {
            if (s->t->vehicles[k].braked)
                v.zk[k] = shifted(v.zk[k], tl->m[BC__MC_ZK], lw);
        }
    }
    x[BC__MC_CHI2] = v.chi2;
    x[BC__MC_Z0] = v.z0;
    for (int l = 0; l < nl; l++)
        x[BC__MC_GL + l] = v.gl[l];
    double sum = 0.0;
    for (int k = 0; k < s->t->n_vehicles; k++)
        sum += v.zk[k];
    x[BC__MC_ZK] = s->n_braked > 0 ? sum / s->n_braked : 0.0;
    *ret_v = v;
}

/* The laws' common line normal G (drawn last) into the line normals:
 * G_L = sqrt(r) G + sqrt(1 - r) G_L'. */
static void draw_line_common(const bc__mc_sampler *s, const bc__mc_tilt *tl, bc_rng *r, double *lw,
                             double *x, bc_gamma_variates *v)
{
    const double g = shifted(bc_rng_normal(r), tl ? tl->m[BC__MC_G0] : 0.0, lw);
    x[BC__MC_G0] = g;
    const double rho = s->p.line_correlation;
    const double sc = sqrt(rho), si = sqrt(1.0 - rho);
    for (int l = 0; l < bc_gamma_draw_n_laws(s->draw); l++)
        v->gl[l] = sc * g + si * v->gl[l];
}

void bc__mc_draw_stop(const bc__mc_sampler *s, const bc__mc_tilt *tilt, uint64_t seed, long i,
                      bc_train *work, double *ret_lw, double *x, bc__mc_stopvars *ret_sv)
{
    bc_rng r;
    bc_rng_seed(&r, bc_rng_stream_seed(seed, i));
    double lw = 0.0;
    memset(x, 0, BC__MC_NVAR * sizeof *x);
    bc__mc_stopvars local;
    bc__mc_stopvars *sv = ret_sv ? ret_sv : &local;
    sv->failed = 0;
    if (s->draw)
        draw_friction(s, tilt, &r, &lw, x, &sv->fv);
    if (s->any_source)
        draw_sources(s, tilt, &r, work, &lw, x, sv);
    if (s->line_common)
        draw_line_common(s, tilt, &r, &lw, x, &sv->fv);
    if (s->draw || s->vehicle_gains)
        bc__mc_apply_friction(s, s->draw, sv, work);
    *ret_lw = lw;
}

void bc__mc_work_init(const bc__mc_sampler *s, bc_train *work)
{
    memcpy(work, s->t, sizeof *work);
    if (s->no_resistance) {
        work->has_davis = 0;
        for (int k = 0; k < work->n_vehicles; k++)
            work->vehicles[k].has_davis = 0;
    }
}

typedef struct job {
    const bc__mc_sampler *s;
    const bc__mc_tilt *tilt;
    uint64_t seed;
    long lo, hi;
    double *d, *lw, *x;
    bc_mc_stop *stops;
    atomic_long *done;    /* stops finished by all ranges */
    atomic_int *finished; /* ranges finished */
    int rc;
} job;

/* The record of stop i from its variates x (montecarlo.h bc_mc_stop). */
static void stop_record(const bc__mc_sampler *s, uint64_t seed, long i, const double *x,
                        const bc_stop_result *res, bc_mc_stop *out)
{
    const bc_mc_params *p = &s->p;
    out->run = i;
    out->stream_seed = bc_rng_stream_seed(seed, i);
    out->distance_m = res->stop_distance_m;
    out->time_s = res->stop_time_s;
    out->friction_z0 = x[BC__MC_Z0];
    for (int k = 0; k < BC_MC_SOURCES; k++) {
        const double cv = p->source[k].cv;
        double e = x[BC__MC_SC + k];
        if (per_vehicle(p, k)) {
            const double rho = p->source[k].correlation;
            e = sqrt(rho) * e + sqrt(1.0 - rho) * x[BC__MC_SV + k];
        }
        out->factor[k] = cv > 0.0 ? lognormal_factor(cv, e) : 1.0;
    }
    out->failed_brakes = (int)lround(x[BC__MC_FAIL] * s->n_units);
}

int bc__mc_worker_init(const bc__mc_sampler *s, bc_train **ret_work, bc_stop_plan **ret_plan)
{
    bc_train *work = malloc(sizeof *work);
    *ret_plan = NULL;
    *ret_work = work;
    if (!work)
        return -ENOMEM;
    bc__mc_work_init(s, work);
    return bc_stop_plan_create(work, &s->cfg, ret_plan);
}

/* Stops lo..hi-1 on a private copy of the train and a private plan (one
 * for all stops when the draws share it, else rebuilt in place for every
 * stop). The first error ends the range. */
static void *run_range(void *arg)
{
    job *j = arg;
    const bc__mc_sampler *s = j->s;
    bc_train *work;
    bc_stop_plan *plan;
    j->rc = bc__mc_worker_init(s, &work, &plan);
    for (long i = j->lo; i < j->hi && j->rc == 0; i++) {
        double lw, x[BC__MC_NVAR];
        bc__mc_draw_stop(s, j->tilt, j->seed, i, work, &lw, x, NULL);
        bc_stop_result res;
        j->rc = s->shared_plan ? 0 : bc_stop_plan_update(plan, work);
        if (j->rc == 0)
            j->rc = bc_stop_plan_run(plan, s->p.v0_mps, NULL, NULL, &res);
        if (j->rc == -ETIME && s->etime_infinite) {
            j->rc = 0;
            res.stop_distance_m = INFINITY;
        }
        if (j->rc != 0)
            break;
        j->d[i] = res.stop_distance_m;
        if (j->lw)
            j->lw[i] = lw;
        if (j->x)
            memcpy(j->x + (size_t)i * BC__MC_NVAR, x, sizeof x);
        if (j->stops)
            stop_record(s, j->seed, i, x, &res, &j->stops[i]);
        atomic_fetch_add_explicit(j->done, 1, memory_order_relaxed);
    }
    bc_stop_plan_destroy(plan);
    free(work);
    atomic_fetch_add_explicit(j->finished, 1, memory_order_release);
    return NULL;
}

int bc__mc_simulate(const bc__mc_sampler *s, const bc__mc_tilt *tilt, uint64_t seed, long n,
                    double *d, double *lw, double *x)
{
    return bc__mc_simulate_stops(s, tilt, seed, n, d, lw, x, NULL);
}

/* With a progress callback the calling thread reports while the ranges run
 * on threads of their own; without, it takes the last range itself. */
int bc__mc_simulate_stops(const bc__mc_sampler *s, const bc__mc_tilt *tilt, uint64_t seed, long n,
                          double *d, double *lw, double *x, bc_mc_stop *stops)
{
    atomic_long done;
    atomic_int finished;
    atomic_init(&done, 0);
    atomic_init(&finished, 0);
    const bc_mc_progress_fn progress = s->p.progress;
    const int nt = s->p.n_threads < n ? s->p.n_threads : (int)n;
    job *jobs = calloc((size_t)nt, sizeof *jobs);
    pthread_t *tid = calloc((size_t)nt, sizeof *tid);
    int rc = jobs && tid ? 0 : -ENOMEM;
    int started = 0;
    for (int k = 0; k < nt && rc == 0; k++) {
        job *j = &jobs[k];
        j->s = s;
        j->tilt = tilt;
        j->seed = seed;
        j->lo = n * k / nt;
        j->hi = n * (k + 1) / nt;
        j->d = d;
        j->lw = lw;
        j->x = x;
        j->stops = stops;
        j->done = &done;
        j->finished = &finished;
        if (k == nt - 1 && !progress) {
            run_range(j); /* the calling thread takes the last range */
        } else if (pthread_create(&tid[k], NULL, run_range, j) != 0) {
            rc = -EAGAIN;
        } else {
            started++;
        }
    }
    if (progress) {
        const struct timespec tick = {0, 100000000L};
        while (atomic_load_explicit(&finished, memory_order_acquire) < started) {
            nanosleep(&tick, NULL);
            progress(s->p.progress_ctx, atomic_load_explicit(&done, memory_order_relaxed), n);
        }
        progress(s->p.progress_ctx, atomic_load_explicit(&done, memory_order_relaxed), n);
    }
    for (int k = 0; k < started; k++)
        pthread_join(tid[k], NULL);
    for (int k = 0; k < nt && rc == 0; k++) /* lowest range's error first */
        rc = jobs[k].rc;
    free(tid);
    free(jobs);
    return rc;
}

typedef struct range {
    int (*fn)(void *ctx, long lo, long hi);
    void *ctx;
    long lo, hi;
    int rc;
} range;

static void *range_thread(void *arg)
{
    range *r = arg;
    r->rc = r->fn(r->ctx, r->lo, r->hi);
    return NULL;
}

int bc__mc_for_ranges(int n_threads, long n, int (*fn)(void *ctx, long lo, long hi), void *ctx)
{
    const int nt = n_threads < n ? n_threads : (int)n;
    range *rs = calloc((size_t)nt, sizeof *rs);
    pthread_t *tid = calloc((size_t)nt, sizeof *tid);
    int rc = rs && tid ? 0 : -ENOMEM;
    int started = 0;
    for (int k = 0; k < nt && rc == 0; k++) {
        range *r = &rs[k];
        r->fn = fn;
        r->ctx = ctx;
        r->lo = n * k / nt;
        r->hi = n * (k + 1) / nt;
        if (k == nt - 1) {
            range_thread(r); /* the calling thread takes the last range */
        } else if (pthread_create(&tid[k], NULL, range_thread, r) != 0) {
            rc = -EAGAIN;
        } else {
            started++;
        }
    }
    for (int k = 0; k < started; k++)
        pthread_join(tid[k], NULL);
    for (int k = 0; k < nt && rc == 0; k++) /* lowest range's error first */
        rc = rs[k].rc;
    free(tid);
    free(rs);
    return rc;
}
