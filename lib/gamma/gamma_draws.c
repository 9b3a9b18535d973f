/* The drawn trains of gamma_physics.h (design note docs/gamma-physics.md
 * sections 4-6): Monte Carlo over the friction statistics of the train's
 * laws. Kdry_rst draws one train per sample aggregated per law (exact: the
 * fully developed deceleration is linear in the vehicles' friction) and
 * takes a simultaneous lower band of the per-stop ratio D_nominal / D_drawn;
 * bc_gamma_physics_validate draws every vehicle and simulates its stops
 * with the EN 14531 integrator. Both draw with the same scale law
 * (Student-t through one common chi-square per train). */
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "gamma/gamma_internal.h"
#include "physics/integrate.h"
#include "stats/rng.h"
#include "stats/student_t.h"

/* ------------------------------------------------------------ friction draws */

/* The common scale of one drawn train: w = sqrt(dof / chi2_dof), so that a
 * normal deviation times w is Student-t (the residual standard error of the
 * regression is itself an estimate), 1 for normal statistics. */
static double draw_scale(bc_rng *r, double dof)
{
    if (!isfinite(dof))
        return 1.0;
    return sqrt(dof / fmax(bc_rng_chi2(r, dof), 1e-300));
}

/* One train, aggregated per law: mu_L = mean + al_L ci + be_L res with
 * al = w G_L (line uncertainty, common to the law's vehicles), be = w e_L,
 * e_L the H-weighted mean of the vehicles' residual deviations
 * sqrt(rho) Z0 + sqrt(1 - rho) Z_k, whose independent part sums to
 * sqrt(sum H_k^2) / H_L times one normal (exact: the deceleration is linear
 * in the vehicles' friction). */
static void draw_aggregate(bc_rng *r, const bc__gp *g, double *al, double *be)
{
    const double w = draw_scale(r, g->tail_dof);
    const double z0 = bc_rng_normal(r);
    const double sc = sqrt(g->p.correlation), si = sqrt(1.0 - g->p.correlation);
    for (int l = 0; l < g->n_laws; l++) {
        const double gl = bc_rng_normal(r), zeta = bc_rng_normal(r);
        const bc__gp_law *L = &g->laws[l];
        const double spread = L->h_n[BC_BRAKE_EMERGENCY] > 0.0
                                  ? sqrt(L->h2_n2[BC_BRAKE_EMERGENCY]) / L->h_n[BC_BRAKE_EMERGENCY]
                                  : 0.0;
        al[l] = w * gl;
        be[l] = w * (sc * z0 + si * spread * zeta);
    }
}

static int cmp_double(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double t_of(int level, double dof)
{
    if (level == 0)
        return 0.0;
    double t;
    if (bc_student_t_quantile(bc__gp_tail_p(level), dof, &t) < 0)
        return INFINITY;
    return -t;
}

/* Per-stop ratios r = D_nominal(v0) / D_drawn(v0) of one draw at every
 * quantile speed (0 where the drawn train cannot stop). */
static void draw_ratios(bc_rng *r, bc__gp *g, const double *d_nom, double *dq, double *ratio)
{
    double al[BC_TRAIN_MAX_FRICTION_LAWS], be[BC_TRAIN_MAX_FRICTION_LAWS];
    draw_aggregate(r, g, al, be);
    bc__gp_fd_distances(g, BC_BRAKE_EMERGENCY, al, be, g->q_node, g->n_q, dq);
    for (int m = 0; m < g->n_q; m++)
        ratio[m] = isfinite(dq[m]) && dq[m] > 0.0 ? d_nom[g->q_node[m]] / dq[m] : 0.0;
}

/* q[l * n_q + m]: a lower band of the per-stop ratio at every quantile
 * speed, q = mean(v0) + kappa_l sd(v0), holding at all speeds at once with
 * probability c_l (hence at each speed with at least c_l). kappa_l is the
 * (1 - c_l) quantile over the draws of the smallest standardised ratio
 * min_v0 (r(v0) - mean(v0)) / sd(v0): an order statistic while at least
 * BC_GAMMA_TAIL_MIN_DRAWS draws lie beyond it, else extrapolated by a
 * location-scale Student-t (shape tail_dof) through the two most extreme
 * direct quantiles. The band is smooth in speed (mean and sd use every draw),
 * which the step-by-step Kdry needs: it follows the band's slope. Two passes
 * over the same draws (same seed) keep the memory at one double per draw. */
static int ratio_quantiles(bc__gp *g, const double *d_nom, double *q, bool *extrapolated)
{
    const long n = g->p.n_draws;
    const int nq = g->n_q;
    double *y = malloc((size_t)n * sizeof *y);
    double *buf = malloc(4 * (size_t)nq * sizeof *buf);
    if (!y || !buf) {
        free(y);
        free(buf);
        return -ENOMEM;
    }
    double *dq = buf, *ratio = buf + nq, *mean = buf + 2 * nq, *sd = buf + 3 * nq;
    bc_rng r;
    bc_rng_seed(&r, g->p.seed);
    for (int m = 0; m < nq; m++)
        mean[m] = sd[m] = 0.0;
    for (long i = 0; i < n; i++) { /* pass 1: mean and second moment */
        draw_ratios(&r, g, d_nom, dq, ratio);
        for (int m = 0; m < nq; m++) {
            mean[m] += ratio[m];
            sd[m] += ratio[m] * ratio[m];
        }
    }
    for (int m = 0; m < nq; m++) {
        mean[m] /= (double)n;
        sd[m] =
            sqrt(fmax(sd[m] / (double)n - mean[m] * mean[m], 0.0) * (double)n / (double)(n - 1));
    }
    bc_rng_seed(&r, g->p.seed);
    for (long i = 0; i < n; i++) { /* pass 2: the same draws, standardised */
        draw_ratios(&r, g, d_nom, dq, ratio);
        double ymin = 0.0;
        for (int m = 0; m < nq; m++) {
            if (sd[m] > 1e-12 * mean[m])
                ymin = fmin(ymin, (ratio[m] - mean[m]) / sd[m]);
        }
        y[i] = ymin;
    }
    qsort(y, (size_t)n, sizeof *y, cmp_double);
    int last_direct = 0;
    double tq[BC_GAMMA_LEVELS], kappa[BC_GAMMA_LEVELS];
    for (int l = 0; l < BC_GAMMA_LEVELS; l++) {
        extrapolated[l] = !(bc__gp_tail_p(l) * (double)n >= BC_GAMMA_TAIL_MIN_DRAWS - 1e-9);
        tq[l] = t_of(l, g->tail_dof);
        if (extrapolated[l])
            continue;
        last_direct = l;
        long k = (long)ceil(bc__gp_tail_p(l) * (double)n - 1e-9) - 1;
        k = k < 0 ? 0 : (k >= n ? n - 1 : k);
        kappa[l] = y[k];
    }
    const int la = last_direct - 1, lb = last_direct;
    double scale = (kappa[la] - kappa[lb]) / (tq[lb] - tq[la]);
    if (!(scale > 0.0))
        scale = 0.0;
    const double loc = kappa[lb] + tq[lb] * scale;
    for (int l = lb + 1; l < BC_GAMMA_LEVELS; l++)
        kappa[l] = fmin(kappa[l - 1], loc - tq[l] * scale);
    for (int l = 0; l < BC_GAMMA_LEVELS; l++) {
        for (int m = 0; m < nq; m++) {
            const double v = mean[m] + kappa[l] * sd[m];
            q[l * nq + m] = v > 0.0 ? v : 0.0;
        }
    }
    free(y);
    free(buf);
    return 0;
}

/* Kdry per step at one level from the band q(v0) of the per-stop ratio: chosen step
 * by step from 0 up so that for every node v0 of step k
 *   L_k + (u(v0) - u_k) / (K_k A_k) >= D_nominal(v0) / q(v0),
 * L_k the model's scaled distance to the step's start, and K_k at most the
 * smallest q of its step. A drawn train whose ratio at v0 is at least q(v0)
 * (probability >= c) then stops within the model: D_drawn = D_nominal / r. */
static void kdry_chain(const bc__gp *g, const double *d_nom, const int *keys, int n,
                       const double *a, const double *q, double *ret)
{
    const int end = g->n_nodes - 1;
    double l_dist = 0.0;
    int m = 0; /* quantile speed at or above the node */
    for (int k = 0; k < n; k++) {
        const int lo = keys[k], hi = k + 1 < n ? keys[k + 1] : end;
        double kk = INFINITY, cap = INFINITY;
        for (int i = lo + 1; i <= hi; i++) {
            while (m + 1 < g->n_q && g->q_node[m] < i)
                m++;
            double qi = q[m];
            if (m > 0 && g->q_node[m - 1] < i && i < g->q_node[m]) {
                const double v0 = g->node_v[g->q_node[m - 1]], v1 = g->node_v[g->q_node[m]];
                const double f = (g->node_v[i] - v0) / (v1 - v0);
                qi = q[m - 1] + f * (q[m] - q[m - 1]);
            }
            cap = fmin(cap, qi);
            const double need = (qi > 0.0 ? d_nom[i] / qi : INFINITY) - l_dist;
            if (need > 0.0)
                kk = fmin(kk, (bc__gp_u_of(g, i) - bc__gp_u_of(g, lo)) / a[k] / need);
        }
        kk = fmin(kk, cap);
        if (!(kk > 0.0))
            kk = 0.0;
        ret[k] = kk;
        l_dist += kk > 0.0 ? (bc__gp_u_of(g, hi) - bc__gp_u_of(g, lo)) / (kk * a[k]) : INFINITY;
    }
}

/* Kdry_rst at every level: the band of the per-stop ratio, then the step
 * chain per level, made non-increasing in the level (lowering a K only adds
 * distance). */
int bc__gp_kdry(bc__gp *g, const double *d_nom, const int *keys, int n, const double *a, double *q,
                bc_gamma_physics *out)
{
    int rc = ratio_quantiles(g, d_nom, q, out->kdry_extrapolated);
    if (rc < 0)
        return rc;
    for (int l = 0; l < BC_GAMMA_LEVELS; l++) {
        double *kv = out->kdry_rst[l].value;
        kdry_chain(g, d_nom, keys, n, a, q + l * g->n_q, kv);
        for (int k = 0; l > 0 && k < n; k++)
            kv[k] = fmin(kv[k], out->kdry_rst[l - 1].value[k]);
    }
    return 0;
}

/* -------------------------------------------------------------- validate */

/* One validation train: the common scale, the train factor, every law's
 * line deviation and every braked vehicle's own residual normal. */
typedef struct vdraw {
    double w, z0;
    double gl[BC_TRAIN_MAX_FRICTION_LAWS];
    double zk[BC_TRAIN_MAX_VEHICLES];
} vdraw;

static void draw_vehicles(bc_rng *r, const bc__gp *g, vdraw *d)
{
    d->w = draw_scale(r, g->tail_dof);
    d->z0 = bc_rng_normal(r);
    for (int l = 0; l < g->n_laws; l++)
        d->gl[l] = bc_rng_normal(r);
    for (int k = 0; k < g->t->n_vehicles; k++)
        d->zk[k] = g->t->vehicles[k].braked ? bc_rng_normal(r) : 0.0;
}

/* Friction of vehicle k of law l at v0 relative to the law's mean. */
static double vehicle_factor(const bc__gp *g, const vdraw *d, int l, int k, const double *st)
{
    const double sc = sqrt(g->p.correlation), si = sqrt(1.0 - g->p.correlation);
    const double mean = st[3 * l], e = sc * d->z0 + si * d->zk[k];
    const double mu = mean + d->w * (st[3 * l + 1] * d->gl[l] + st[3 * l + 2] * e);
    return mean > 0.0 ? fmax(mu, 0.0) / mean : 1.0;
}

/* The stop of one drawn train from v0. Fast path (all vehicles of a law
 * share their friction): one plan for all trains, the law's scale set per
 * stop; the plan tabulates only the pressure part of the friction and reads
 * the speed part, scale included, from the train at every run
 * (integrate.h). Otherwise a plan per stop with every vehicle's gain scaled
 * by its friction factor (exact: the force is proportional to both). */
static int validation_stop(const bc__gp *g, bc_train *work, const bc_stop_plan *plan,
                           const bc_stop_config *cfg, const vdraw *d, double v0, const double *st,
                           double *ret_m)
{
    const bc_train *t = g->t;
    bc_stop_result r;
    int rc;
    if (plan) {
        for (int l = 0; l < g->n_laws; l++) {
            int k = 0;
            while (!t->vehicles[k].braked || g->local[t->vehicles[k].friction_law] != l)
                k++;
            work->friction[g->laws[l].law].scale =
                t->friction[g->laws[l].law].scale * vehicle_factor(g, d, l, k, st);
        }
        rc = bc_stop_plan_run(plan, v0, NULL, NULL, &r);
    } else {
        for (int k = 0; k < t->n_vehicles; k++) {
            if (!t->vehicles[k].braked)
                continue;
            const int l = g->local[t->vehicles[k].friction_law];
            work->vehicles[k].gain_n_per_bar =
                t->vehicles[k].gain_n_per_bar * vehicle_factor(g, d, l, k, st);
        }
        rc = bc_stop_simulate(work, cfg, v0, NULL, NULL, &r);
    }
    if (rc == 0)
        *ret_m = r.stop_distance_m;
    return rc;
}

int bc_gamma_physics_validate(const bc_train *t, const bc_gamma_physics *g, int level,
                              const bc_gamma_physics_params *p, const double *v0_mps, int n_speeds,
                              bc_gamma_validation *ret)
{
    if (!t || !g || !p || !v0_mps || !ret || level < 0 || level >= BC_GAMMA_LEVELS ||
        n_speeds < 1 || n_speeds > BC_GAMMA_VALIDATE_MAX_SPEEDS)
        return -EINVAL;
    bc_gamma_physics_params pp = *p;
    pp.v_max_mps = g->v_max_mps;
    pp.n_fixed_steps = 0;
    pp.n_steps_max = BC_ETCS_MAX_STEPS;
    bc_gamma_validation out;
    memset(&out, 0, sizeof out);
    out.n_trains = p->n_draws;
    out.n_speeds = n_speeds;
    out.level = bc_gamma_level(level);
    for (int s = 0; s < n_speeds; s++) {
        if (!(v0_mps[s] > 0.0 && v0_mps[s] <= g->v_max_mps))
            return -EINVAL;
        out.v0_mps[s] = v0_mps[s];
        int rc = bc_gamma_step_distance_m(&g->emergency, &g->kdry_rst[level], v0_mps[s],
                                          &out.model_distance_m[s]);
        if (rc < 0)
            return rc;
    }
    bc__gp *c;
    int rc = bc__gp_create(t, &pp, &c);
    if (rc < 0)
        return rc;
    int fast = 1;
    for (int l = 0; l < c->n_laws; l++) {
        if (!c->laws[l].mean_basis && c->laws[l].intervals)
            rc = -ENOTSUP;
        if (c->laws[l].n_vehicles > 1 && c->p.correlation != 1.0)
            fast = 0;
    }
    double *st = malloc((size_t)n_speeds * 3 * (size_t)c->n_laws * sizeof *st);
    vdraw *d = malloc(sizeof *d);
    bc_train *work = bc__gp_train_without_resistance(t);
    bc_stop_plan *plan = NULL;
    bc_stop_config cfg;
    if (rc == 0 && (!st || !d || !work))
        rc = -ENOMEM;
    for (int s = 0; s < n_speeds && rc == 0; s++) {
        for (int l = 0; l < c->n_laws && rc == 0; l++) {
            double *x = st + ((size_t)s * (size_t)c->n_laws + (size_t)l) * 3;
            rc = bc__gp_law_eval(c, &c->laws[l], v0_mps[s], &x[0], &x[1], &x[2]);
        }
    }
    if (rc == 0)
        rc = bc__gp_stop_config(work, BC_BRAKE_EMERGENCY, c->p.dt_s, &cfg);
    if (rc == 0 && fast)
        rc = bc_stop_plan_create(work, &cfg, &plan);
    bc_rng r;
    bc_rng_seed(&r, c->p.seed);
    for (long i = 0; i < out.n_trains && rc == 0; i++) {
        draw_vehicles(&r, c, d);
        for (int s = 0; s < n_speeds && rc == 0; s++) {
            double dist;
            rc = validation_stop(c, work, plan, &cfg, d, v0_mps[s],
                                 st + (size_t)s * (size_t)c->n_laws * 3, &dist);
            if (rc == 0) {
                out.n_exceed[s] += dist > out.model_distance_m[s];
                out.sim_mean_m[s] += dist;
                out.sim_sd_m[s] += dist * dist;
                out.sim_max_m[s] = fmax(out.sim_max_m[s], dist);
            }
        }
    }
    bc_stop_plan_destroy(plan);
    free(work);
    free(d);
    free(st);
    bc__gp_free(c);
    if (rc < 0)
        return rc;
    const double pe = 1.0 - out.level;
    for (int s = 0; s < n_speeds; s++) {
        const double nt = (double)out.n_trains;
        out.fraction[s] = (double)out.n_exceed[s] / nt;
        out.sim_mean_m[s] /= nt;
        out.sim_sd_m[s] =
            sqrt(fmax(out.sim_sd_m[s] / nt - out.sim_mean_m[s] * out.sim_mean_m[s], 0.0) * nt /
                 (nt - 1.0));
        out.sigma[s] = sqrt(pe * (1.0 - pe) / (double)out.n_trains);
    }
    *ret = out;
    return 0;
}

/* ------------------------------------------------- draws for montecarlo */

struct bc_gamma_draw {
    bc__gp *g;
    int fast;
    double st[3 * BC_TRAIN_MAX_FRICTION_LAWS]; /* mean, ci, res per law at v0 */
    int first[BC_TRAIN_MAX_FRICTION_LAWS];     /* first braked vehicle of each law */
};

int bc_gamma_draw_create(const bc_train *t, const bc_gamma_physics_params *p, double v0_mps,
                         bc_gamma_draw **ret)
{
    if (!t || !p || !ret || !(v0_mps > 0.0 && v0_mps <= BC_GAMMA_V_MAX_KMH / 3.6))
        return -EINVAL;
    bc_gamma_physics_params pp = *p;
    pp.v_max_mps = v0_mps;
    pp.n_fixed_steps = 0;
    bc_gamma_draw *d = calloc(1, sizeof *d);
    if (!d)
        return -ENOMEM;
    int rc = bc__gp_create(t, &pp, &d->g);
    if (rc < 0) {
        free(d);
        return rc;
    }
    bc__gp *g = d->g;
    d->fast = 1;
    for (int l = 0; l < g->n_laws && rc == 0; l++) {
        if (!g->laws[l].mean_basis && g->laws[l].intervals)
            rc = -ENOTSUP;
        if (g->laws[l].n_vehicles > 1 && g->p.correlation != 1.0)
            d->fast = 0;
        if (rc == 0)
            rc = bc__gp_law_eval(g, &g->laws[l], v0_mps, &d->st[3 * l], &d->st[3 * l + 1],
                                 &d->st[3 * l + 2]);
        int k = 0;
        while (k < t->n_vehicles &&
               (!t->vehicles[k].braked || g->local[t->vehicles[k].friction_law] != l))
            k++;
        d->first[l] = k;
    }
    if (rc < 0) {
        bc_gamma_draw_destroy(d);
        return rc;
    }
    *ret = d;
    return 0;
}

void bc_gamma_draw_destroy(bc_gamma_draw *d)
{
    if (!d)
        return;
    bc__gp_free(d->g);
    free(d);
}

int bc_gamma_draw_shares_plan(const bc_gamma_draw *d)
{
    return d ? d->fast : 0;
}

double bc_gamma_draw_dof(const bc_gamma_draw *d)
{
    return d->g->tail_dof;
}

int bc_gamma_draw_n_laws(const bc_gamma_draw *d)
{
    return d->g->n_laws;
}

int bc_gamma_draw_law_stats(const bc_gamma_draw *d, int law, double *ret_mean, double *ret_ci,
                            double *ret_res)
{
    if (!d || law < 0 || law >= d->g->n_laws || !ret_mean || !ret_ci || !ret_res)
        return -EINVAL;
    *ret_mean = d->st[3 * law];
    *ret_ci = d->st[3 * law + 1];
    *ret_res = d->st[3 * law + 2];
    return 0;
}

/* The draws of draw_vehicles in the same order (chi-square first, only for
 * a finite dof), kept as the primary variates. */
void bc_gamma_draw_variates(const bc_gamma_draw *d, bc_rng *r, bc_gamma_variates *ret)
{
    const bc__gp *g = d->g;
    ret->chi2 = isfinite(g->tail_dof) ? bc_rng_chi2(r, g->tail_dof) : 0.0;
    ret->z0 = bc_rng_normal(r);
    for (int l = 0; l < g->n_laws; l++)
        ret->gl[l] = bc_rng_normal(r);
    for (int k = 0; k < g->t->n_vehicles; k++)
        ret->zk[k] = g->t->vehicles[k].braked ? bc_rng_normal(r) : 0.0;
}

void bc_gamma_draw_apply(const bc_gamma_draw *d, const bc_gamma_variates *x, bc_train *work)
{
    const bc__gp *g = d->g;
    const bc_train *t = g->t;
    vdraw v;
    /* w as draw_scale computes it from its chi-square */
    v.w = isfinite(g->tail_dof) ? sqrt(g->tail_dof / fmax(x->chi2, 1e-300)) : 1.0;
    v.z0 = x->z0;
    memcpy(v.gl, x->gl, (size_t)g->n_laws * sizeof v.gl[0]);
    memcpy(v.zk, x->zk, (size_t)t->n_vehicles * sizeof v.zk[0]);
    if (d->fast) {
        for (int l = 0; l < g->n_laws; l++)
            work->friction[g->laws[l].law].scale =
                t->friction[g->laws[l].law].scale * vehicle_factor(g, &v, l, d->first[l], d->st);
        return;
    }
    for (int k = 0; k < t->n_vehicles; k++) {
        if (!t->vehicles[k].braked)
            continue;
        const int l = g->local[t->vehicles[k].friction_law];
        work->vehicles[k].gain_n_per_bar =
            t->vehicles[k].gain_n_per_bar * vehicle_factor(g, &v, l, k, d->st);
    }
}

void bc_gamma_draw_train(const bc_gamma_draw *d, bc_rng *r, bc_train *work)
{
    bc_gamma_variates x;
    bc_gamma_draw_variates(d, r, &x);
    bc_gamma_draw_apply(d, &x, work);
}
