/* The fit of one model (nuisances plus a set of effects) to the runs, with
 * its noise model (diagnose.h, steps 2 and 3).
 *
 * Residuals are whitened per quantity with the AR(1) model
 *   r_k = phi r_(k-1) + sigma eps_k:
 *   e_0 = r_0 sqrt(1 - phi^2) / sigma, e_k = (r_k - phi r_(k-1)) / sigma,
 * so that sum e^2 is the exact Gaussian AR(1) quadratic form and
 *   -2 ln L = sum_q [ N_q ln(2 pi sigma_q^2) + sum e^2 - R_q ln(1 - phi_q^2) ]
 * (R_q: runs that measured q). Samples need not be equally spaced: the
 * AR(1) process is the sampled Ornstein-Uhlenbeck process, phi given for
 * the reference step h (the median step of all runs); a step of d h has
 * the coefficient phi_k = phi^d and the innovation variance
 * sigma^2 g_k, g_k = (1 - phi_k^2) / (1 - phi^2), so that
 *   e_k = (r_k - phi_k r_(k-1)) / (sigma sqrt(g_k)),
 *   -2 ln L = sum_q [ N_q ln(2 pi sigma_q^2) + sum e^2 + sum ln g_k ],
 * which is the formula above when every step is h. phi and sigma are
 * re-estimated from the raw residuals after each LM solve (their
 * maximum-likelihood values given the residuals: closed form with equal
 * steps, a golden-section search over phi otherwise), and the parameters
 * refitted. */
#include "diagnose/dg_internal.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#define PHI_MAX 0.99
#define LM_ITERATIONS 60
/* the alternation stops when -2 ln L changes less than this */
#define OUTER_TOL 0.05
#define COLOURED_START_PHI 0.9
#define PRIOR_ROWS 2
/* a step within this relative tolerance of the reference is the reference */
#define STEP_REL_TOL 1e-6
#define GOLDEN_EVALS 24
/* innovation deviations below these are below what the sensors resolve
 * (0.0036 km/h, 1 mbar, 5 cm): a run of the model itself must not make any
 * effect look decisive by its rounding alone */
static const double sigma_floor[BC_DG_NQ] = {1e-3, 1e-3, 0.05};

double bc__dg_sigma_floor(int q)
{
    return q >= 0 && q < BC_DG_NQ ? sigma_floor[q] : 0.0;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* The reference step and each run's steps in its units (dg_internal.h). */
static int steps_init(bc__dg_ctx *c)
{
    size_t total = 0;
    for (int i = 0; i < c->n_runs; i++)
        total += c->runs[i].n > 1 ? c->runs[i].n - 1 : 0;
    c->step_s = 1.0;
    if (total == 0)
        return 0;
    double *all = malloc(total * sizeof *all);
    if (!all)
        return -ENOMEM;
    size_t m = 0;
    for (int i = 0; i < c->n_runs; i++)
        for (size_t k = 1; k < c->runs[i].n; k++)
            all[m++] = c->runs[i].t_s[k] - c->runs[i].t_s[k - 1];
    qsort(all, m, sizeof *all, cmp_double);
    c->step_s = all[m / 2] > 0.0 ? all[m / 2] : 1.0;
    free(all);
    for (int i = 0; i < c->n_runs; i++) {
        const bc_dg_run *r = &c->runs[i];
        int uneven = 0;
        for (size_t k = 1; k < r->n && !uneven; k++)
            uneven = fabs((r->t_s[k] - r->t_s[k - 1]) / c->step_s - 1.0) > STEP_REL_TOL;
        if (!uneven)
            continue;
        c->dtr[i] = malloc(r->n * sizeof(double));
        for (int q = 0; q < 2; q++) {
            c->wphi[i][q] = malloc(r->n * sizeof(double));
            c->winv[i][q] = malloc(r->n * sizeof(double));
            c->wkey[i][q][0] = c->wkey[i][q][1] = NAN;
            if (!c->wphi[i][q] || !c->winv[i][q])
                return -ENOMEM;
        }
        if (!c->dtr[i])
            return -ENOMEM;
        c->dtr[i][0] = 1.0;
        for (size_t k = 1; k < r->n; k++)
            c->dtr[i][k] = (r->t_s[k] - r->t_s[k - 1]) / c->step_s;
    }
    return 0;
}

/* phi over a step of d reference steps, and the ratio g of its innovation
 * variance to sigma^2. */
static double step_phi(double phi, double d, double *ret_g)
{
    double pk = phi > 0.0 ? exp(d * log(phi)) : 0.0;
    *ret_g = phi > 0.0 ? (1.0 - pk * pk) / (1.0 - phi * phi) : 1.0;
    return pk;
}

int bc__dg_ctx_init(bc__dg_ctx *c, const bc_train *base, const bc_dg_run *runs, int n_runs,
                    double dt_s)
{
    memset(c, 0, sizeof *c);
    c->base = base;
    c->runs = runs;
    c->n_runs = n_runs;
    c->dt_s = dt_s;
    c->train = malloc(sizeof *c->train);
    if (!c->train)
        return -ENOMEM;
    for (int i = 0; i < n_runs; i++) {
        if (bc_dg_sim_alloc(&runs[i], &c->sim[i]) < 0) {
            bc__dg_ctx_free(c);
            return -ENOMEM;
        }
    }
    for (int q = 0; q < BC_DG_NQ; q++)
        c->sigma[q] = 1.0;
    if (steps_init(c) < 0) {
        bc__dg_ctx_free(c);
        return -ENOMEM;
    }
    return 0;
}

void bc__dg_ctx_free(bc__dg_ctx *c)
{
    for (int i = 0; i < c->n_runs; i++)
        bc_stop_plan_destroy(c->plan[i]);
    free(c->train);
    bc_dg_work_free(&c->work);
    for (int i = 0; i < c->n_runs; i++) {
        bc_dg_sim_free(&c->sim[i]);
        free(c->dtr[i]);
        for (int q = 0; q < 2; q++) {
            free(c->wphi[i][q]);
            free(c->winv[i][q]);
        }
    }
    memset(c, 0, sizeof *c);
}

static int is_summary(const bc_dg_run *r)
{
    return r->n == 0;
}

void bc__dg_ctx_setup(bc__dg_ctx *c, const bc__dg_model *model, const int *active)
{
    const bc_dg_effect_def *defs = bc_dg_effect_defs();
    c->model = *model;
    memcpy(c->active, active, (size_t)c->n_runs * sizeof *active);
    int j = 0;
    c->lo[BC__DG_P_MASS] = 1.0 - BC__DG_MASS_REL;
    c->hi[BC__DG_P_MASS] = 1.0 + BC__DG_MASS_REL;
    c->lo[BC__DG_P_DAVIS] = 1.0 - BC__DG_DAVIS_REL;
    c->hi[BC__DG_P_DAVIS] = 1.0 + BC__DG_DAVIS_REL;
    c->block[0] = c->block[1] = -1;
    j = BC__DG_P_DV0;
    for (int i = 0; i < c->n_runs; i++, j++) {
        /* a summary run's speed at the command cannot be told from its
         * stopping distance: held at the measured one */
        int free_ = active[i] && !is_summary(&c->runs[i]);
        c->lo[j] = free_ ? -BC__DG_DV0_MPS : 0.0;
        c->hi[j] = free_ ? BC__DG_DV0_MPS : 0.0;
        c->block[j] = i;
    }
    for (int e = 0; e < model->n_effects; e++) {
        const bc_dg_effect_def *d = &defs[model->effect[e]];
        for (int k = 0; k < d->n_params; k++, j++) {
            c->lo[j] = d->params[k].lo;
            c->hi[j] = d->params[k].hi;
            c->block[j] = -1;
        }
    }
    c->n_params = j;
    size_t m = 0;
    for (int i = 0; i < c->n_runs; i++) {
        const bc_dg_run *r = &c->runs[i];
        c->off[i] = m;
        c->len[i] = !active[i] ? 0 : is_summary(r) ? 1 : r->n * (r->has_p_bc ? 2u : 1u);
        m += c->len[i];
    }
    c->m = m + PRIOR_ROWS;
    c->built_valid = 0;
}

void bc__dg_use_noise(bc__dg_ctx *c, const bc_dg_fit *fit)
{
    for (int q = 0; q < BC_DG_NQ; q++) {
        c->phi[q] = fit->noise[q].phi;
        c->sigma[q] = fit->noise[q].used ? fit->noise[q].sigma : 1.0;
    }
    c->noise_set = 1;
}

void bc__dg_effects_at(const bc__dg_ctx *c, const double *theta, bc_effects *ret)
{
    const bc_dg_effect_def *defs = bc_dg_effect_defs();
    *ret = c->base->effects;
    int j = BC__DG_P_DV0 + c->n_runs;
    for (int e = 0; e < c->model.n_effects; e++) {
        const bc_dg_effect_def *d = &defs[c->model.effect[e]];
        for (int k = 0; k < d->n_params; k++, j++)
            *(double *)(void *)((char *)ret + d->params[k].offset) = theta[j];
    }
}

void bc__dg_theta_from_fit(const bc__dg_ctx *c, const bc_dg_fit *fit, double *theta)
{
    const bc_dg_effect_def *defs = bc_dg_effect_defs();
    theta[BC__DG_P_MASS] = fit->mass_factor;
    theta[BC__DG_P_DAVIS] = fit->davis_factor;
    for (int i = 0; i < c->n_runs; i++)
        theta[BC__DG_P_DV0 + i] = fit->dv0_mps[i];
    int j = BC__DG_P_DV0 + c->n_runs;
    for (int e = 0; e < c->model.n_effects; e++) {
        const bc_dg_effect_def *d = &defs[c->model.effect[e]];
        for (int k = 0; k < d->n_params; k++, j++)
            theta[j] =
                *(const double *)(const void *)((const char *)&fit->effects + d->params[k].offset);
    }
}

/* The train at theta; rebuilt only when a global parameter changed. */
static int build_train(bc__dg_ctx *c, const double *theta)
{
    int same = c->built_valid;
    for (int j = 0; j < c->n_params && same; j++) {
        if (c->block[j] < 0 && c->built[j] != theta[j])
            same = 0;
    }
    if (same)
        return 0;
    bc_effects fx;
    bc__dg_effects_at(c, theta, &fx);
    int rc = bc_dg_train_apply(c->base, theta[BC__DG_P_MASS], theta[BC__DG_P_DAVIS], &fx, c->train);
    if (rc < 0)
        return rc;
    memcpy(c->built, theta, (size_t)c->n_params * sizeof *theta);
    c->built_valid = 1;
    c->train_gen++;
    return 0;
}

/* Run i at theta (the train built for it): its stop plan is kept while
 * the train stays the same, so that a run's own parameter (its initial
 * speed) costs only the speed-dependent part of a stop, and rebound when
 * only the masses, the resistance or terms outside the cylinders changed
 * (bc_stop_plan_rebind): the pressure tables are the expensive part. */
static int simulate_run(bc__dg_ctx *c, const double *theta, int i)
{
    const bc_dg_run *r = &c->runs[i];
    if (c->plan[i] && c->plan_gen[i] != c->train_gen &&
        bc_stop_plan_rebind(c->plan[i], c->train) == 0)
        c->plan_gen[i] = c->train_gen; /* only masses, resistance or non-cylinder terms changed */
    if (!c->plan[i] || c->plan_gen[i] != c->train_gen) {
        bc_stop_plan_destroy(c->plan[i]);
        c->plan[i] = NULL;
        bc_stop_config cfg;
        int rc = bc_dg_run_config(c->train, r, c->dt_s, &cfg);
        if (rc == 0)
            rc = bc_stop_plan_create(c->train, &cfg, &c->plan[i]);
        if (rc < 0)
            return rc;
        c->plan_gen[i] = c->train_gen;
    }
    c->simulations++;
    return bc_dg_simulate_plan(c->plan[i], c->train, r, r->v0_mps + theta[BC__DG_P_DV0 + i],
                               c->dt_s, &c->work, &c->sim[i]);
}

int bc__dg_simulate_all(bc__dg_ctx *c, const double *theta)
{
    int rc = build_train(c, theta);
    for (int i = 0; i < c->n_runs && rc >= 0; i++) {
        if (c->active[i])
            rc = simulate_run(c, theta, i);
    }
    return rc;
}

/* Whitened residuals of one quantity of one run into out (n rows); a
 * sample not measured gives 0 and restarts the recursion. pk/inv: the
 * per-step coefficient and 1 / (sigma sqrt(g)) of an uneven run, or NULL. */
static void whiten(const double *meas, const double *sim, size_t n, double phi, double sigma,
                   const double *pk, const double *inv, double *out)
{
    double prev = NAN;
    const double s0 = sqrt(1.0 - phi * phi);
    for (size_t k = 0; k < n; k++) {
        double r = meas[k] - sim[k];
        if (isnan(meas[k])) {
            out[k] = 0.0;
            prev = NAN;
            continue;
        }
        if (pk)
            out[k] = isnan(prev) ? r * s0 / sigma : (r - pk[k] * prev) * inv[k];
        else
            out[k] = (isnan(prev) ? r * s0 : r - phi * prev) / sigma;
        prev = r;
    }
}

/* The whitening weights of uneven run i, quantity slot q (0 speed, 1
 * pressure), for (phi, sigma): recomputed only when these change. */
static void weights(bc__dg_ctx *c, int i, int q, double phi, double sigma)
{
    if (c->wkey[i][q][0] == phi && c->wkey[i][q][1] == sigma)
        return;
    const bc_dg_run *r = &c->runs[i];
    for (size_t k = 0; k < r->n; k++) {
        double g;
        c->wphi[i][q][k] = step_phi(phi, c->dtr[i][k], &g);
        c->winv[i][q][k] = 1.0 / (sigma * sqrt(g));
    }
    c->wkey[i][q][0] = phi;
    c->wkey[i][q][1] = sigma;
}

static void run_residuals(bc__dg_ctx *c, int i, double *r)
{
    const bc_dg_run *run = &c->runs[i];
    const bc_dg_sim *s = &c->sim[i];
    double *o = r + c->off[i];
    if (is_summary(run)) {
        o[0] = (run->stop_distance_m - s->stop_distance_m) / c->sigma[BC_DG_Q_DISTANCE_SUMMARY];
        return;
    }
    static const int qs[2] = {BC_DG_Q_SPEED, BC_DG_Q_PRESSURE};
    for (int slot = 0; slot < 2; slot++) {
        if (slot == 1 && !run->has_p_bc)
            break;
        int q = qs[slot];
        if (c->dtr[i])
            weights(c, i, slot, c->phi[q], c->sigma[q]);
        whiten(slot ? run->p_bc_bar : run->v_mps, slot ? s->p_bc_bar : s->v_mps, run->n, c->phi[q],
               c->sigma[q], c->dtr[i] ? c->wphi[i][slot] : NULL,
               c->dtr[i] ? c->winv[i][slot] : NULL, o + (slot ? run->n : 0));
    }
}

/* The nuisance priors as two residual rows at the end (diagnose.h). */
static void prior_rows(const double *theta, double *r2)
{
    r2[0] = (theta[BC__DG_P_MASS] - 1.0) / BC__DG_MASS_PRIOR_SD;
    r2[1] = (theta[BC__DG_P_DAVIS] - 1.0) / BC__DG_DAVIS_PRIOR_SD;
}

static int residual_fn(void *user, const double *theta, int block, double *ret_r)
{
    bc__dg_ctx *c = user;
    int rc = build_train(c, theta);
    if (rc < 0)
        return rc;
    if (block < 0)
        prior_rows(theta, ret_r + c->m - PRIOR_ROWS);
    for (int i = 0; i < c->n_runs; i++) {
        if (!c->active[i] || (block >= 0 && block != i))
            continue;
        rc = simulate_run(c, theta, i);
        if (rc < 0)
            return rc;
        run_residuals(c, i, ret_r);
    }
    return 0;
}

int bc__dg_whitened(bc__dg_ctx *c, const double *theta, double *ret_r)
{
    return residual_fn(c, theta, -1, ret_r);
}

int bc__dg_cost(bc__dg_ctx *c, const double *theta, double *ret)
{
    double *r = malloc((c->m ? c->m : 1) * sizeof *r);
    if (!r)
        return -ENOMEM;
    int rc = residual_fn(c, theta, -1, r);
    if (rc == 0) {
        double s = 0.0;
        for (size_t k = 0; k < c->m; k++)
            s += r[k] * r[k];
        *ret = s;
    }
    free(r);
    return rc;
}

/* Sufficient statistics of the raw residuals of one quantity, and the
 * series themselves for uneven runs. */
typedef struct ar_stats {
    double s01, s00, s11; /* sum r_k r_(k-1), sum r_(k-1)^2, sum r_k^2 (k >= 1) */
    double first2;        /* sum of the first residual's square per chain */
    size_t n, chains;
    int n_uneven;
    const double *meas[BC_DG_MAX_RUNS], *sim[BC_DG_MAX_RUNS], *dtr[BC_DG_MAX_RUNS];
    size_t len[BC_DG_MAX_RUNS];
} ar_stats;

static void ar_add(ar_stats *a, const double *meas, const double *sim, size_t n, const double *dtr)
{
    double prev = NAN;
    if (dtr && a->n_uneven < BC_DG_MAX_RUNS) {
        a->meas[a->n_uneven] = meas;
        a->sim[a->n_uneven] = sim;
        a->dtr[a->n_uneven] = dtr;
        a->len[a->n_uneven++] = n;
    }
    for (size_t k = 0; k < n; k++) {
        if (isnan(meas[k])) {
            prev = NAN;
            continue;
        }
        double r = meas[k] - sim[k];
        if (isnan(prev)) {
            a->first2 += r * r;
            a->chains++;
        } else {
            a->s01 += r * prev;
            a->s00 += prev * prev;
            a->s11 += r * r;
        }
        a->n++;
        prev = r;
    }
}

/* Sum of squared innovations (scaled by 1 / g) and of ln g at phi, over
 * every series of a (uneven ones by their steps, the others by the sums). */
static double ar_uneven_ss(const ar_stats *a, const ar_stats *even, double phi, double *ret_lg)
{
    double ss = even->first2 * (1.0 - phi * phi) + even->s11 - 2.0 * phi * even->s01 +
                phi * phi * even->s00;
    double lg = -(double)even->chains * log(1.0 - phi * phi);
    for (int j = 0; j < a->n_uneven; j++) {
        double prev = NAN;
        for (size_t k = 0; k < a->len[j]; k++) {
            if (isnan(a->meas[j][k])) {
                prev = NAN;
                continue;
            }
            double r = a->meas[j][k] - a->sim[j][k];
            if (isnan(prev)) {
                ss += r * r * (1.0 - phi * phi);
                lg -= log(1.0 - phi * phi);
            } else {
                double g, pk = step_phi(phi, a->dtr[j][k], &g);
                double u = r - pk * prev;
                ss += u * u / g;
                lg += log(g);
            }
            prev = r;
        }
    }
    *ret_lg = lg;
    return ss;
}

/* Maximum-likelihood-style estimates: phi from the lag-one regression,
 * sigma^2 the mean squared innovation (the first sample of a chain with its
 * stationary weight); with uneven runs (even: the sums of the even ones
 * only) the profile likelihood over phi is minimised instead. */
static void ar_estimate(const ar_stats *a, const ar_stats *even, int coloured, double phi_fixed,
                        bc_dg_noise_est *ret)
{
    double phi = 0.0;
    ret->used = a->n > 0;
    ret->n = a->n;
    if (a->n_uneven > 0 && a->n > 0) {
        double lg;
        if (coloured && phi_fixed >= 0.0) {
            phi = phi_fixed;
        } else if (coloured) { /* golden section on [0, PHI_MAX] */
            const double gr = 0.6180339887498949;
            double lo = 0.0, hi = PHI_MAX;
            double x1 = hi - gr * (hi - lo), x2 = lo + gr * (hi - lo);
            double n = (double)a->n, l1, l2;
            double f1 = n * log(ar_uneven_ss(a, even, x1, &l1) / n) + l1;
            double f2 = n * log(ar_uneven_ss(a, even, x2, &l2) / n) + l2;
            for (int it = 0; it < GOLDEN_EVALS; it++) {
                if (f1 < f2) {
                    hi = x2;
                    x2 = x1;
                    f2 = f1;
                    x1 = hi - gr * (hi - lo);
                    f1 = n * log(ar_uneven_ss(a, even, x1, &l1) / n) + l1;
                } else {
                    lo = x1;
                    x1 = x2;
                    f1 = f2;
                    x2 = lo + gr * (hi - lo);
                    f2 = n * log(ar_uneven_ss(a, even, x2, &l2) / n) + l2;
                }
            }
            phi = 0.5 * (lo + hi);
        }
        double ss = ar_uneven_ss(a, even, phi, &lg);
        ret->phi = phi;
        ret->log_g_sum = lg;
        ret->sigma = sqrt(fmax(ss / (double)a->n, 1e-30));
        return;
    }
    if (coloured && phi_fixed >= 0.0)
        phi = phi_fixed;
    else if (coloured && a->s00 > 0.0)
        phi = fmin(fmax(a->s01 / a->s00, 0.0), PHI_MAX);
    double ss = a->first2 * (1.0 - phi * phi) + a->s11 - 2.0 * phi * a->s01 + phi * phi * a->s00;
    ret->phi = phi;
    ret->log_g_sum = -(double)a->chains * log(1.0 - phi * phi);
    ret->sigma = a->n > 0 ? sqrt(fmax(ss / (double)a->n, 1e-30)) : 1.0;
}

/* Noise estimates (phi_fixed >= 0: that AR coefficient) and -2 ln L at
 * the context's last simulation. */
static void score(bc__dg_ctx *c, double phi_fixed, bc_dg_fit *ret)
{
    ar_stats st[BC_DG_NQ], even[BC_DG_NQ];
    memset(st, 0, sizeof st);
    memset(even, 0, sizeof even);
    for (int i = 0; i < c->n_runs; i++) {
        if (!c->active[i])
            continue;
        const bc_dg_run *r = &c->runs[i];
        const bc_dg_sim *s = &c->sim[i];
        if (is_summary(r)) {
            double meas = r->stop_distance_m, sim = s->stop_distance_m;
            ar_add(&st[BC_DG_Q_DISTANCE_SUMMARY], &meas, &sim, 1, NULL);
            continue;
        }
        ar_add(&st[BC_DG_Q_SPEED], r->v_mps, s->v_mps, r->n, c->dtr[i]);
        if (!c->dtr[i])
            ar_add(&even[BC_DG_Q_SPEED], r->v_mps, s->v_mps, r->n, NULL);
        if (r->has_p_bc) {
            ar_add(&st[BC_DG_Q_PRESSURE], r->p_bc_bar, s->p_bc_bar, r->n, c->dtr[i]);
            if (!c->dtr[i])
                ar_add(&even[BC_DG_Q_PRESSURE], r->p_bc_bar, s->p_bc_bar, r->n, NULL);
        }
    }
    double m2ll = 0.0;
    size_t n_obs = 0;
    int k_noise = 0;
    for (int q = 0; q < BC_DG_NQ; q++) {
        bc_dg_noise_est *e = &ret->noise[q];
        ar_estimate(&st[q], &even[q], q != BC_DG_Q_DISTANCE_SUMMARY, phi_fixed, e);
        e->step_s = c->step_s;
        if (!e->used)
            continue;
        double nq = (double)e->n, s2_ml = e->sigma * e->sigma;
        if (e->sigma < sigma_floor[q])
            e->sigma = sigma_floor[q];
        double s2 = e->sigma * e->sigma;
        m2ll += nq * (log(2.0 * 3.14159265358979323846 * s2) + s2_ml / s2) + e->log_g_sum;
        n_obs += e->n;
        k_noise += q == BC_DG_Q_DISTANCE_SUMMARY ? 1 : 2;
    }
    int k = k_noise;
    for (int j = 0; j < c->n_params; j++)
        k += c->hi[j] > c->lo[j];
    double pr[PRIOR_ROWS];
    prior_rows(c->built, pr);
    m2ll += pr[0] * pr[0] + pr[1] * pr[1];
    ret->m2loglik = m2ll;
    ret->k = k;
    ret->n_obs = n_obs;
    ret->bic = m2ll + (double)k * log((double)(n_obs > 0 ? n_obs : 1));
    ret->aic = m2ll + 2.0 * k;
}

static void fill_fit(const bc__dg_ctx *c, const double *theta, bc_dg_fit *ret)
{
    ret->mass_factor = theta[BC__DG_P_MASS];
    ret->davis_factor = theta[BC__DG_P_DAVIS];
    for (int i = 0; i < BC_DG_MAX_RUNS; i++)
        ret->dv0_mps[i] = i < c->n_runs ? theta[BC__DG_P_DV0 + i] : 0.0;
    bc__dg_effects_at(c, theta, &ret->effects);
}

/* One alternation from theta. phi0 < 0: the first solve whitens with the
 * context's noise; else with AR coefficient phi0 and the variance of the
 * start residuals. */
static int fit_from(bc__dg_ctx *c, double *theta, int outer, double phi0, bc_dg_fit *ret,
                    bc_lm_result *lm)
{
    bc_lm_problem p;
    memset(&p, 0, sizeof p);
    p.n_params = c->n_params;
    p.m = c->m;
    p.lo = c->lo;
    p.hi = c->hi;
    p.param_block = c->block;
    p.n_blocks = c->n_runs;
    p.block_off = c->off;
    p.block_len = c->len;
    p.f = residual_fn;
    p.user = c;
    p.max_iterations = LM_ITERATIONS;
    bc_dg_fit fit;
    memset(&fit, 0, sizeof fit);
    int rc = bc__dg_simulate_all(c, theta);
    if (rc < 0)
        return rc;
    score(c, phi0, &fit);
    for (int it = 0; it < outer; it++) {
        double prev_m2ll = fit.m2loglik;
        for (int q = 0; q < BC_DG_NQ && (it > 0 || phi0 >= 0.0); q++) {
            if (fit.noise[q].used) {
                c->phi[q] = fit.noise[q].phi;
                c->sigma[q] = fit.noise[q].sigma;
            }
        }
        rc = bc_lm_fit(&p, theta, lm);
        if (rc < 0)
            return rc;
        rc = bc__dg_simulate_all(c, theta);
        if (rc < 0)
            return rc;
        score(c, -1.0, &fit);
        if (it > 0 && fabs(prev_m2ll - fit.m2loglik) < OUTER_TOL)
            break;
    }
    fill_fit(c, theta, &fit);
    *ret = fit;
    return 0;
}

int bc__dg_fit(bc__dg_ctx *c, double *theta, int outer, bc_dg_fit *ret, bc_lm_result *lm)
{
    /* Two starts of the noise: the context's (or, for a first fit, white)
     * and strongly coloured. The alternation can stall where a strongly
     * coloured whitening makes a smooth misfit look like noise; the better
     * of the two is kept. */
    double th2[BC_LM_MAX_PARAMS];
    memcpy(th2, theta, (size_t)c->n_params * sizeof *th2);
    double phi_keep[BC_DG_NQ], sigma_keep[BC_DG_NQ];
    memcpy(phi_keep, c->phi, sizeof phi_keep);
    memcpy(sigma_keep, c->sigma, sizeof sigma_keep);
    bc_dg_fit f1, f2;
    bc_lm_result lm1, lm2;
    int rc = fit_from(c, theta, outer, c->noise_set ? -1.0 : 0.0, &f1, &lm1);
    if (rc < 0)
        return rc;
    double phi1[BC_DG_NQ], sigma1[BC_DG_NQ];
    memcpy(phi1, c->phi, sizeof phi1);
    memcpy(sigma1, c->sigma, sizeof sigma1);
    memcpy(c->phi, phi_keep, sizeof phi_keep);
    memcpy(c->sigma, sigma_keep, sizeof sigma_keep);
    rc = fit_from(c, th2, outer, COLOURED_START_PHI, &f2, &lm2);
    if (rc < 0)
        return rc;
    if (f2.m2loglik < f1.m2loglik) {
        memcpy(theta, th2, (size_t)c->n_params * sizeof *theta);
        *ret = f2;
        *lm = lm2;
    } else {
        memcpy(c->phi, phi1, sizeof phi1);
        memcpy(c->sigma, sigma1, sizeof sigma1);
        *ret = f1;
        *lm = lm1;
    }
    c->built_valid = 0;
    return 0;
}
