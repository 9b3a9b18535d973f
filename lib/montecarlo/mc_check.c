/* The braking-curve check of montecarlo.h (docs/montecarlo.md "Checking a
 * braking curve"): plain Monte Carlo with the Clopper-Pearson bound, or
 * importance sampling whose proposal the cross-entropy method finds. */
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "gamma/gamma_physics.h"
#include "montecarlo/mc_internal.h"
#include "stats/rng.h"
#include "stats/student_t.h"

void bc_mc_check_params_default(bc_mc_check_params *ret)
{
    memset(ret, 0, sizeof *ret);
    ret->level = BC_GAMMA_LEVELS - 1;
    ret->method = BC_MC_CHECK_AUTO;
    ret->pilot_runs = 1000;
    ret->bound_confidence = 0.95;
}

const char *bc_mc_check_method_name(bc_mc_check_method m)
{
    switch (m) {
    case BC_MC_CHECK_AUTO:
        return "auto";
    case BC_MC_CHECK_PLAIN:
        return "plain";
    case BC_MC_CHECK_IMPORTANCE:
        return "importance";
    }
    return NULL;
}

double bc_mc_clopper_pearson_upper(long k, long n, double conf)
{
    if (n < 1 || k < 0 || k > n || !(conf > 0.0 && conf < 1.0))
        return NAN;
    if (k == n)
        return 1.0;
    if (k == 0) /* (1 - u)^n = 1 - conf */
        return -expm1(log1p(-conf) / (double)n);
    /* P(Bin(n, u) <= k) = 1 - I_u(k + 1, n - k), increasing in u: bisect
     * I_u = conf on log u (the bound may be tiny). */
    double lo = log(1e-300), hi = 0.0;
    for (int it = 0; it < 200; it++) {
        const double mid = 0.5 * (lo + hi);
        if (bc_beta_inc_reg((double)k + 1.0, (double)(n - k), exp(mid)) < conf)
            lo = mid;
        else
            hi = mid;
    }
    return exp(hi);
}

/* By bisection on erfc. */
double bc__mc_normal_upper_quantile(double p)
{
    double lo = 0.0, hi = 40.0;
    for (int it = 0; it < 200; it++) {
        const double mid = 0.5 * (lo + hi);
        if (0.5 * erfc(mid / sqrt(2.0)) > 1.0 - p)
            lo = mid;
        else
            hi = mid;
    }
    return hi;
}

static int cmp_double(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* The model's distance at the level: gamma models derived from the
 * friction statistics on [0, v_max] (correlation and dt as p), the
 * emergency step model with Kdry_rst at the level, from v0. */
static int model_distance(const bc_train *t, const bc_mc_params *p, const bc_mc_check_params *cp,
                          double *ret_m)
{
    bc_gamma_physics_params gp;
    bc_gamma_physics_params_default(&gp);
    gp.v_max_mps = cp->curve_v_max_mps > 0.0 ? cp->curve_v_max_mps : p->v0_mps;
    gp.correlation = p->correlation;
    gp.dt_s = p->dt_s;
    bc_gamma_physics *g = malloc(sizeof *g);
    if (!g)
        return -ENOMEM;
    int rc = bc_gamma_physics_derive(t, &gp, g);
    if (rc == 0)
        rc = bc_gamma_step_distance_m(&g->emergency, &g->kdry_rst[cp->level], p->v0_mps, ret_m);
    free(g);
    return rc;
}

/* Seed of cross-entropy stage j (0, 1, ...): distinct from the final
 * sample's streams, which use the caller's seed. */
static uint64_t stage_seed(uint64_t seed, int j)
{
    uint64_t s = seed ^ (0x6a09e667f3bcc909ull * (uint64_t)(unsigned)(j + 1));
    return bc_splitmix64(&s);
}

/* Final-sample statistics of weights w_i = exp(lw_i) (lw NULL: plain) and
 * indicators d_i > curve. */
static void estimate(const double *d, const double *lw, long n, double curve, double zq,
                     double conf, bc_mc_check *out)
{
    double sw = 0.0, sw2 = 0.0, sh = 0.0, sh2 = 0.0;
    long hits = 0;
    for (long i = 0; i < n; i++) {
        const double w = lw ? exp(lw[i]) : 1.0;
        sw += w;
        sw2 += w * w;
        if (d[i] > curve) {
            hits++;
            sh += w;
            sh2 += w * w;
        }
    }
    const double nn = (double)n;
    out->n_runs = n;
    out->n_exceed = hits;
    out->exceed_p = sh / nn;
    out->exceed_se = sqrt(fmax(sh2 - nn * out->exceed_p * out->exceed_p, 0.0) / (nn - 1.0) / nn);
    out->ess = sh2 > 0.0 ? sh * sh / sh2 : 0.0;
    out->ess_all = sw2 > 0.0 ? sw * sw / sw2 : 0.0;
    out->weight_mean = sw / nn;
    out->weight_mean_se =
        sqrt(fmax(sw2 - nn * out->weight_mean * out->weight_mean, 0.0) / (nn - 1.0) / nn);
    if (!lw) {
        out->exceed_upper = bc_mc_clopper_pearson_upper(hits, n, conf);
        out->degenerate = 0;
    } else {
        out->exceed_upper = fmin(out->exceed_p + zq * out->exceed_se, 1.0);
        out->degenerate = hits < BC_MC_IS_MIN_HITS || out->ess < BC_MC_IS_MIN_ESS;
    }
}

/* Cross-entropy update of the proposal from one stage's elite (d >= gamma):
 * each shift the weighted mean of its slot over the elite, weights the
 * likelihood ratios (exp(lw - max) for range; the scale cancels); the
 * chi-square factor the weighted mean over dof (the gamma family's
 * maximum-likelihood scale at fixed shape). */
static void ce_update(const bc__mc_sampler *s, const double *d, const double *lw, const double *x,
                      long n, double gamma, bc__mc_tilt *tl)
{
    double lmax = -INFINITY;
    for (long i = 0; i < n; i++) {
        if (d[i] >= gamma)
            lmax = fmax(lmax, lw[i]);
    }
    double sw = 0.0, acc[BC__MC_NVAR] = {0};
    for (long i = 0; i < n; i++) {
        if (!(d[i] >= gamma))
            continue;
        const double w = exp(lw[i] - lmax);
        sw += w;
        for (int v = 0; v < BC__MC_NVAR; v++)
            acc[v] += w * x[(size_t)i * BC__MC_NVAR + (size_t)v];
    }
    if (!(sw > 0.0))
        return;
    for (int v = 0; v < BC__MC_NVAR; v++) {
        if (!tl->active[v])
            continue;
        if (v == BC__MC_CHI2)
            tl->m[v] = fmin(fmax(acc[v] / sw / s->dof, 1e-3), 10.0);
        else if (v == BC__MC_FAIL) /* the Bernoulli family's ML estimate, never below p */
            tl->m[v] = fmin(fmax(acc[v] / sw, s->p.brake_failure_p), 0.9);
        else
            tl->m[v] = acc[v] / sw;
    }
}

/* Multi-level cross-entropy (Rubinstein and Kroese, The Cross-Entropy
 * Method, 2004, ch. 3): per stage, pilot_runs stops under the current
 * proposal; the level is the (1 - BC_MC_CE_ELITE) quantile of their
 * distances, at most the curve; the proposal is refitted to the stops at or
 * above it. Ends when the level reaches the curve, or, for a probability
 * target (target_p > 0, curve ignored), when the stage's likelihood-weighted
 * estimate of the target_p tail quantile (bc__mc_tail_quantile) is at or
 * below the level: that quantile is the last level. */
int bc__mc_cross_entropy(const bc__mc_sampler *s, long pilot_runs, double curve, double target_p,
                         bc__mc_tilt *tl, int *ret_stages, int *ret_converged)
{
    const long n = pilot_runs;
    double *d = malloc((size_t)n * sizeof *d), *sorted = malloc((size_t)n * 2 * sizeof *sorted);
    double *lw = malloc((size_t)n * sizeof *lw);
    double *x = malloc((size_t)n * BC__MC_NVAR * sizeof *x);
    int rc = d && sorted && lw && x ? 0 : -ENOMEM;
    *ret_converged = 0;
    /* Defensive start for the brake failures: the first stage draws each
     * brake unit failed with probability at least 1 / (2 n_units) (half
     * a failed unit per stop), so that the pilot sees failures however
     * rare they are; where they do not make long stops, their weights
     * (p / q per failure) bring the update back to about p. */
    if (tl->active[BC__MC_FAIL] && s->n_units > 0)
        tl->m[BC__MC_FAIL] = fmax(tl->m[BC__MC_FAIL], 0.5 / (double)s->n_units);
    for (int j = 0; j < BC_MC_CE_MAX_STAGES && rc == 0 && !*ret_converged; j++) {
        rc = bc__mc_simulate(s, tl, stage_seed(s->p.seed, j), n, d, lw, x);
        if (rc < 0)
            break;
        memcpy(sorted, d, (size_t)n * sizeof *d);
        qsort(sorted, (size_t)n, sizeof *sorted, cmp_double);
        long k = (long)ceil((1.0 - BC_MC_CE_ELITE) * (double)n) - 1;
        k = k < 0 ? 0 : (k >= n ? n - 1 : k);
        double gamma = sorted[k];
        if (target_p > 0.0) {
            const double q = bc__mc_tail_quantile(d, 1, lw, n, target_p, sorted);
            if (q <= gamma) { /* the elite reaches the target tail */
                gamma = q;
                *ret_converged = 1;
            }
        } else if (gamma > curve) {
            gamma = nextafter(curve, INFINITY); /* d >= gamma: d > curve */
            *ret_converged = 1;
        }
        ce_update(s, d, lw, x, n, gamma, tl);
        *ret_stages = j + 1;
    }
    free(x);
    free(lw);
    free(sorted);
    free(d);
    return rc;
}

/* One sample of the check (plain, or importance sampling with its
 * cross-entropy proposal) of s from s->p.v0_mps against out->curve_m,
 * method out->method, final streams of `seed`: out's estimate fields. A
 * degenerate importance sample (the proposal found from the pilot stages
 * misses part of the tail) is drawn again with a pilot
 * BC_MC_CHECK_PILOT_BOOST times larger, up to BC_MC_CHECK_PILOT_BOOSTS
 * times, each attempt on streams of its own; the criteria stay. */
static int check_sample(bc__mc_sampler *s, uint64_t seed0, const bc_mc_check_params *cp, double *d,
                        double *lw, bc_mc_check *out)
{
    const int is = out->method == BC_MC_CHECK_IMPORTANCE;
    const long n = s->p.n_runs;
    long pilot = cp->pilot_runs;
    int rc = 0;
    for (int attempt = 0;; attempt++, pilot *= BC_MC_CHECK_PILOT_BOOST) {
        const uint64_t seed =
            attempt ? seed0 ^ (UINT64_C(0xbf58476d1ce4e5b9) * (uint64_t)(unsigned)attempt) : seed0;
        s->p.seed = seed;
        bc__mc_tilt tilt;
        bc__mc_tilt_init(s, &tilt);
        if (is)
            rc = bc__mc_cross_entropy(s, pilot, out->curve_m, 0.0, &tilt, &out->ce_stages,
                                      &out->ce_converged);
        if (rc == 0)
            rc = bc__mc_simulate(s, is ? &tilt : NULL, seed, n, d, lw, NULL);
        if (rc != 0)
            return rc;
        estimate(d, lw, n, out->curve_m, bc__mc_normal_upper_quantile(cp->bound_confidence),
                 cp->bound_confidence, out);
        out->shift_z0 = tilt.m[BC__MC_Z0];
        out->chi2_scale = tilt.m[BC__MC_CHI2];
        out->failure_q = tilt.m[BC__MC_FAIL];
        out->ce_attempts = attempt + 1;
        if (!is || !out->degenerate || attempt == BC_MC_CHECK_PILOT_BOOSTS)
            return 0;
    }
}

/* The check with brake failures, stratified exactly on the numbers of
 * failed brake units per failure class (bc__mc_classes: independent
 * Binomial(units_c, p) each): P(stop > curve) = sum_j P(S_j) P(stop >
 * curve | S_j). Each stratum with P(S_j) >= BC_MC_FAILURE_STRATUM_MIN
 * (1 - c) is sampled on its own (the failed units a uniform subset of each
 * class's, exact given the numbers; stream seeds of their own but the
 * failure-free stratum's, which are the caller's), as check_sample; the
 * others, and a sampled stratum with failures whose sample is degenerate,
 * count as exceeded (their probability is added to the estimate and the
 * bound: an exact upper bound of their share). The bound is sum_j P(S_j)
 * U_j plus that remainder, U_j each stratum's one-sided bound
 * (conservative: the sum of one-sided bounds at the same confidence).
 * Degenerate when the failure-free stratum is (or is not sampled). */
static int check_strata(bc__mc_sampler *s, const bc_mc_params *p, const bc_mc_check_params *cp,
                        double *d, double *lw, bc_mc_check *out)
{
    const double pf = p->brake_failure_p, tail = 1.0 - out->confidence;
    bc__mc_stratum *st = NULL;
    double rest = 0.0;
    const int ns = bc__mc_strata(&s->classes, pf, BC_MC_FAILURE_STRATUM_MIN * tail, &st, &rest);
    if (ns < 0)
        return ns;
    double est = 0.0, var = 0.0, upper = 0.0;
    long runs = 0, hits = 0;
    int strata = 0, stages = 0, converged = 1, attempts = 0;
    bc_mc_check st0;
    memset(&st0, 0, sizeof st0);
    for (int j = 0; j < ns; j++) {
        bc_mc_check sk = *out;
        s->fixed = &st[j];
        const uint64_t seed =
            j ? p->seed ^ (UINT64_C(0x94d049bb133111eb) * (uint64_t)(unsigned)j) : p->seed;
        int rc = check_sample(s, seed, cp, d, lw, &sk);
        if (rc < 0) {
            s->fixed = NULL;
            free(st);
            return rc;
        }
        if (st[j].failed == 0)
            st0 = sk;
        strata++;
        runs += sk.n_runs;
        hits += sk.n_exceed;
        stages = sk.ce_stages > stages ? sk.ce_stages : stages;
        converged &= sk.ce_converged;
        attempts = sk.ce_attempts > attempts ? sk.ce_attempts : attempts;
        if (st[j].failed > 0 && sk.degenerate) {
            rest += st[j].p;
            continue;
        }
        est += st[j].p * sk.exceed_p;
        var += st[j].p * st[j].p * sk.exceed_se * sk.exceed_se;
        upper += st[j].p * sk.exceed_upper;
    }
    s->fixed = NULL;
    free(st);
    const bc_mc_check keep = *out;
    *out = st0.n_runs ? st0 : keep;
    out->confidence = keep.confidence;
    out->curve_m = keep.curve_m;
    out->bound_confidence = keep.bound_confidence;
    out->method = keep.method;
    out->n_runs = runs;
    out->n_exceed = hits;
    out->exceed_p = est + rest;
    out->exceed_se = sqrt(var);
    out->exceed_upper = fmin(upper + rest, 1.0);
    out->ce_stages = stages;
    out->ce_converged = converged;
    out->ce_attempts = attempts;
    out->failure_q = pf;
    out->failure_strata = strata;
    out->failure_rest_p = rest;
    out->degenerate = st0.n_runs ? st0.degenerate : 1;
    return 0;
}

int bc_mc_check_curve(const bc_train *t, const bc_mc_params *p, const bc_mc_check_params *cp,
                      bc_mc_check *ret)
{
    if (!t || !cp || !ret || bc__mc_params_check(p) < 0 || p->mode != BC_BRAKE_EMERGENCY ||
        cp->level < 0 || cp->level >= BC_GAMMA_LEVELS || !(cp->curve_v_max_mps >= 0.0) ||
        (cp->curve_v_max_mps > 0.0 && cp->curve_v_max_mps < p->v0_mps) || !(cp->curve_m >= 0.0) ||
        cp->pilot_runs < 100 || cp->pilot_runs > 1000000 ||
        !(cp->bound_confidence >= 0.5 && cp->bound_confidence <= 0.9999) ||
        (cp->method != BC_MC_CHECK_AUTO && cp->method != BC_MC_CHECK_PLAIN &&
         cp->method != BC_MC_CHECK_IMPORTANCE))
        return -EINVAL;
    bc_mc_check out;
    memset(&out, 0, sizeof out);
    out.confidence = bc_gamma_level(cp->level);
    out.bound_confidence = cp->bound_confidence;
    out.chi2_scale = 1.0;
    int rc = 0;
    if (cp->curve_m > 0.0)
        out.curve_m = cp->curve_m;
    else
        rc = model_distance(t, p, cp, &out.curve_m);
    if (rc < 0)
        return rc;
    out.method = cp->method;
    if (out.method == BC_MC_CHECK_AUTO)
        out.method = (1.0 - out.confidence) * (double)p->n_runs >= BC_MC_PLAIN_MIN_EXPECTED
                         ? BC_MC_CHECK_PLAIN
                         : BC_MC_CHECK_IMPORTANCE;
    bc__mc_sampler smp;
    rc = bc__mc_sampler_init(&smp, t, p, 1);
    if (rc < 0)
        return rc;
    smp.etime_infinite = 1;
    const long n = p->n_runs;
    double *d = malloc((size_t)n * sizeof *d);
    double *lw = out.method == BC_MC_CHECK_IMPORTANCE ? malloc((size_t)n * sizeof *lw) : NULL;
    if (!d || (out.method == BC_MC_CHECK_IMPORTANCE && !lw))
        rc = -ENOMEM;
    if (rc == 0 && p->brake_failure_p > 0.0 && smp.n_units > 0)
        rc = check_strata(&smp, p, cp, d, lw, &out);
    else if (rc == 0)
        rc = check_sample(&smp, p->seed, cp, d, lw, &out);
    if (rc == 0) {
        out.holds = !out.degenerate && out.exceed_upper <= 1.0 - out.confidence;
        *ret = out;
    }
    free(lw);
    free(d);
    bc__mc_sampler_free(&smp);
    return rc;
}

int bc_mc_check_model(const bc_train *t, const bc_mc_params *p, const bc_mc_check_params *cp,
                      const double *v0_mps, int n, bc_mc_check_sweep *ret)
{
    if (!t || !p || !cp || !ret || n < 0 || n > BC_MC_DERIVE_MAX_SPEEDS || (n > 0 && !v0_mps) ||
        cp->level < 0 || cp->level >= BC_GAMMA_LEVELS)
        return -EINVAL;
    const double v_max = cp->curve_v_max_mps > 0.0 ? cp->curve_v_max_mps : t->max_speed_mps;
    if (!(v_max > 0.0))
        return -EINVAL;
    bc_mc_check_sweep *out = calloc(1, sizeof *out);
    bc_gamma_physics *g = malloc(sizeof *g);
    bc_mc_derivation *info = malloc(sizeof *info);
    int rc = out && g && info ? 0 : -ENOMEM;
    if (rc == 0) {
        out->v_max_mps = v_max;
        if (n == 0) {
            out->n_speeds = bc__mc_speeds(v_max, out->v0_mps);
        } else {
            out->n_speeds = n;
            for (int q = 0; q < n; q++) {
                if (!(v0_mps[q] > 0.0 && v0_mps[q] <= v_max * (1.0 + 1e-12)))
                    rc = -EINVAL;
                out->v0_mps[q] = v0_mps[q];
            }
        }
    }
    if (rc == 0) {
        info->failed_stratum = -1;
        if (cp->derive_as_checked) {
            bc_mc_derive_params dp;
            bc_mc_derive_params_default(&dp);
            dp.v_max_mps = v_max;
            dp.levels = 1u << cp->level;
            rc = bc_mc_derive_gamma(t, p, &dp, g, info);
        } else {
            rc = bc_mc_deployed_model(t, v_max, cp->level, p->n_threads, g, info);
        }
        ret->derive_failed_stratum = rc == -EDOM ? info->failed_stratum : -1;
        ret->derive_failed_stratum_p = rc == -EDOM ? info->failed_stratum_p : 0.0;
    }
    if (rc == 0)
        out->derivation = info->level[cp->level];
    if (out)
        out->holds = 1;
    double worst = -1.0;
    for (int q = 0; q < out->n_speeds && rc == 0; q++) {
        bc_mc_params pq = *p;
        pq.v0_mps = out->v0_mps[q];
        bc_mc_check_params cq = *cp;
        rc = bc_gamma_step_distance_m(&g->emergency, &g->kdry_rst[cp->level], pq.v0_mps,
                                      &cq.curve_m);
        if (rc == 0)
            rc = bc_mc_check_curve(t, &pq, &cq, &out->check[q]);
        if (rc < 0)
            break;
        const bc_mc_check *c = &out->check[q];
        const double share = c->degenerate ? INFINITY : c->exceed_upper / (1.0 - c->confidence);
        if (share > worst) {
            worst = share;
            out->worst = q;
        }
        out->holds &= c->holds;
    }
    if (rc == 0) {
        out->derive_failed_stratum = -1;
        out->derive_failed_stratum_p = 0.0;
        *ret = *out;
    }
    free(info);
    free(g);
    free(out);
    return rc;
}
