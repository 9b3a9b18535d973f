/* Gamma models whose Kdry_rst is fitted to full simulated stops with every
 * sampled source (montecarlo.h "gamma models from full stops",
 * docs/margins.md). */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gamma/gamma_physics.h"
#include "montecarlo/mc_internal.h"
#include "physics/units.h"
#include "stats/rng.h"

void bc_mc_derive_params_default(bc_mc_derive_params *ret)
{
    memset(ret, 0, sizeof *ret);
    ret->n_plain = 2000;
    ret->n_importance = 2000;
    ret->pilot_runs = 1000;
    ret->target_fraction = 0.5;
    ret->bound_confidence = 0.95;
    ret->seed = 1;
}

static int params_ok(const bc_mc_derive_params *dp)
{
    return dp->v_max_mps > 0.0 && dp->v_max_mps <= bc_kmh_to_mps(BC_GAMMA_V_MAX_KMH) &&
           dp->levels < (1u << BC_GAMMA_LEVELS) && dp->n_plain >= 1000 &&
           dp->n_plain <= BC_MC_MAX_RUNS && dp->n_importance >= 500 &&
           dp->n_importance <= BC_MC_MAX_RUNS && dp->pilot_runs >= 100 &&
           dp->pilot_runs <= 1000000 && dp->target_fraction >= 0.01 && dp->target_fraction <= 1.0 &&
           dp->bound_confidence >= 0.5 && dp->bound_confidence <= 0.9999;
}

/* Seed of the derivation's sample `what` of level `level`: distinct from
 * the streams of a run or check with the same seed. */
static uint64_t derive_seed(uint64_t seed, int level, int what)
{
    uint64_t s = seed ^ 0x3c6ef372fe94f82bull ^
                 (0xbb67ae8584caa73bull * (uint64_t)(unsigned)(level * 1024 + what + 1));
    return bc_splitmix64(&s);
}

/* The streams of a band's attempt: attempt 0 those of derive_seed, each
 * later attempt (a band cut at a failing speed, or a larger cross-entropy
 * pilot) its own. */
static uint64_t attempt_seed(uint64_t seed, int level, int what, int attempt)
{
    const uint64_t k = UINT64_C(0x9e3779b97f4a7c15);
    const uint64_t a = (uint64_t)(unsigned)attempt;
    return derive_seed(attempt ? seed ^ (k * a) : seed, level, what);
}

typedef struct pair {
    double d, w;
} pair;

static int cmp_pair_desc(const void *a, const void *b)
{
    const double x = ((const pair *)a)->d, y = ((const pair *)b)->d;
    return (x < y) - (x > y);
}

/* scratch -> pairs of (d, w) sorted by decreasing d */
static pair *sorted_pairs(const double *d, size_t stride, const double *lw, long n, double *scratch)
{
    pair *s = (pair *)scratch;
    for (long i = 0; i < n; i++) {
        s[i].d = d[(size_t)i * stride];
        s[i].w = lw ? exp(lw[i]) : 1.0;
    }
    qsort(s, (size_t)n, sizeof *s, cmp_pair_desc);
    return s;
}

double bc__mc_tail_quantile(const double *d, size_t stride, const double *lw, long n, double p,
                            double *scratch)
{
    const pair *s = sorted_pairs(d, stride, lw, n, scratch);
    double sw = 0.0;
    for (long i = 0; i < n; i++) {
        sw += s[i].w;
        if (sw / (double)n >= p)
            return s[i].d;
    }
    return s[n - 1].d;
}

/* The smallest distance x of the sample whose one-sided upper bound on
 * P(stop > x) is at most pt: plain, Clopper-Pearson at conf; weighted,
 * estimate + zq se. *ret_hits and *ret_ess: the stops beyond x and their
 * effective number (sum w)^2 / sum w^2. */
static double upper_bound_quantile(const double *d, size_t stride, const double *lw, long n,
                                   double pt, double zq, double conf, double *scratch,
                                   long *ret_hits, double *ret_ess)
{
    const pair *s = sorted_pairs(d, stride, lw, n, scratch);
    const double nn = (double)n;
    double sh = 0.0, sh2 = 0.0;
    long k = 0; /* stops in the exceedance set: s[0..k-1] */
    for (; k < n; k++) {
        const double sh_n = sh + s[k].w, sh2_n = sh2 + s[k].w * s[k].w;
        double bound;
        if (!lw) {
            bound = bc_mc_clopper_pearson_upper(k + 1, n, conf);
        } else {
            const double pe = sh_n / nn;
            bound = pe + zq * sqrt(fmax(sh2_n - nn * pe * pe, 0.0) / (nn - 1.0) / nn);
        }
        if (bound > pt)
            break;
        sh = sh_n;
        sh2 = sh2_n;
    }
    *ret_hits = k;
    *ret_ess = sh2 > 0.0 ? sh * sh / sh2 : 0.0;
    return k < n ? s[k].d : s[n - 1].d;
}

int bc__mc_speeds(double v_max, double *v0)
{
    int n = 0;
    for (int k = (int)(BC_MC_DERIVE_V_MIN_KMH / 5.0); n < BC_MC_DERIVE_MAX_SPEEDS - 1; k++) {
        const double v = bc_kmh_to_mps(5.0 * k);
        if (v > v_max * (1.0 + 1e-12))
            break;
        v0[n++] = fmin(v, v_max);
    }
    if (n == 0 || v0[n - 1] < v_max)
        v0[n++] = v_max;
    return n;
}

/* Trains lo..hi-1 of one sample, each from the speeds q_lo..q_hi-1. */
typedef struct mjob {
    const bc__mc_sampler *s; /* draws variates (at the band's highest speed) */
    bc_gamma_draw *const *draws;
    const double *v0;
    int q_lo, q_hi;
    const bc__mc_tilt *tilt;
    uint64_t seed;
    double *d; /* [train][q - q_lo] */
    double *lw;
} mjob;

static int mrange(void *arg, long lo, long hi)
{
    const mjob *j = arg;
    const bc__mc_sampler *s = j->s;
    const int nq = j->q_hi - j->q_lo;
    bc_train *work;
    bc_stop_plan *plan;
    int rc = bc__mc_worker_init(s, &work, &plan);
    for (long i = lo; i < hi && rc == 0; i++) {
        double lw, x[BC__MC_NVAR];
        bc__mc_stopvars sv;
        bc__mc_draw_stop(s, j->tilt, j->seed, i, work, &lw, x, &sv);
        const int per_speed_plan = s->draw && !bc_gamma_draw_shares_plan(s->draw);
        if (!s->shared_plan && !per_speed_plan)
            rc = bc_stop_plan_update(plan, work);
        for (int q = j->q_lo; q < j->q_hi && rc == 0; q++) {
            if (s->draw) {
                bc__mc_apply_friction(s, j->draws[q], &sv, work);
                if (per_speed_plan)
                    rc = bc_stop_plan_update(plan, work);
            }
            bc_stop_result res;
            if (rc == 0)
                rc = bc_stop_plan_run(plan, j->v0[q], NULL, NULL, &res);
            if (rc == -ETIME) {
                rc = 0;
                res.stop_distance_m = INFINITY;
            }
            if (rc == 0)
                j->d[(size_t)i * (size_t)nq + (size_t)(q - j->q_lo)] = res.stop_distance_m;
        }
        if (j->lw)
            j->lw[i] = lw;
    }
    bc_stop_plan_destroy(plan);
    free(work);
    return rc;
}

/* Kdry on the emergency keys such that v0 T + D_step,K(v0) >= U(v0) at
 * every speed (montecarlo.h): each step from the lowest, the largest K <=
 * 1 that covers the speeds of its range (from_k, from_k+1] given the
 * steps below it. */
static void fit_kdry(const bc_brake_model *m, const double *v0, const double *u_m, int nq,
                     bc_step_fn *k)
{
    const bc_step_fn *a = &m->a_mps2;
    *k = *a;
    double below = 0.0; /* D_step,K up to the step's start */
    for (int j = 0; j < a->n; j++) {
        const double lo = a->from[j], hi = j + 1 < a->n ? a->from[j + 1] : INFINITY;
        double kk = 1.0;
        for (int q = 0; q < nq; q++) {
            if (!(v0[q] > lo && v0[q] <= hi))
                continue;
            const double need = u_m[q] - v0[q] * m->t_build_up_s - below;
            const double du = 0.5 * (v0[q] * v0[q] - lo * lo);
            if (need > 0.0)
                kk = fmin(kk, du / (a->value[j] * need));
        }
        k->value[j] = kk;
        if (j + 1 < a->n)
            below += 0.5 * (hi * hi - lo * lo) / (a->value[j] * kk);
    }
}

typedef struct ctx {
    const bc_train *t;
    bc_mc_params p;
    const bc_mc_derive_params *dp;
    const bc__mc_stratum *fixed; /* NULL: failures (if any) Bernoulli; else the stratum */
    double target_p;             /* the exceedance the bounds are taken at */
    uint64_t salt;               /* of the stratum's streams (0: stratum 0, or no failures) */
    int nq;
    double v0[BC_MC_DERIVE_MAX_SPEEDS];
    bc_gamma_draw *draws[BC_MC_DERIVE_MAX_SPEEDS];
    double *d, *lw, *scratch;
    long cap;
    /* with brake failures: the sorted sample of stratum keep_j (>= 0) at
     * speed q is kept in keep[keep_j * nq + q] (keep_n points) */
    pair **keep;
    long *keep_n;
    int keep_j;
} ctx;

/* Simulate n trains (stream seed of `level` and `what`) from speeds
 * q_lo..q_hi-1 under tilt (NULL: plain) into c->d (and c->lw). */
static int simulate(ctx *c, const bc__mc_sampler *smp, const bc__mc_tilt *tilt, int level, int what,
                    int attempt, long n, int q_lo, int q_hi)
{
    mjob j = {.s = smp,
              .draws = c->draws,
              .v0 = c->v0,
              .q_lo = q_lo,
              .q_hi = q_hi,
              .tilt = tilt,
              .seed = attempt_seed(c->dp->seed ^ c->salt, level, what, attempt),
              .d = c->d,
              .lw = tilt ? c->lw : NULL};
    return bc__mc_for_ranges(c->p.n_threads, n, mrange, &j);
}

/* bound_m[level][q] for q_lo..q_hi-1 from the sample in c->d (weighted by
 * c->lw when weighted) of n trains. */
static int bounds(ctx *c, int level, long n, int q_lo, int q_hi, int weighted,
                  bc_mc_derivation *info)
{
    bc_mc_derive_level *lv = &info->level[level];
    const double zq = bc__mc_normal_upper_quantile(c->dp->bound_confidence);
    const int nq = q_hi - q_lo;
    for (int q = q_lo; q < q_hi; q++) {
        long hits;
        double ess;
        const double u =
            upper_bound_quantile(c->d + (q - q_lo), (size_t)nq, weighted ? c->lw : NULL, n,
                                 c->target_p, zq, c->dp->bound_confidence, c->scratch, &hits, &ess);
        info->failed_level = level;
        info->failed_speed = q;
        info->failed_hits = hits;
        info->failed_ess = ess;
        if (!isfinite(u))
            return -EDOM;
        if (c->keep && c->keep_j >= 0) {
            const size_t at = (size_t)c->keep_j * (size_t)c->nq + (size_t)q;
            pair *kp = realloc(c->keep[at], (size_t)n * sizeof *kp);
            if (!kp)
                return -ENOMEM;
            memcpy(kp, c->scratch, (size_t)n * sizeof *kp);
            c->keep[at] = kp;
            c->keep_n[at] = n;
        }
        if (!weighted)
            ess = (double)hits;
        else if (hits < BC_MC_IS_MIN_HITS || ess < BC_MC_IS_MIN_ESS)
            return -ERANGE;
        info->bound_m[level][q] = u;
        lv->min_hits = lv->min_hits < 0 || hits < lv->min_hits ? hits : lv->min_hits;
        lv->min_ess = lv->min_ess < 0.0 || ess < lv->min_ess ? ess : lv->min_ess;
    }
    return 0;
}

/* A sampler of p from speed v0, without running resistance, stops without
 * end counted as infinitely long. */
static int sampler_at(ctx *c, double v0, bc__mc_sampler *smp)
{
    bc_mc_params pp = c->p;
    pp.v0_mps = v0;
    int rc = bc__mc_sampler_init(smp, c->t, &pp, 1);
    smp->etime_infinite = 1;
    smp->fixed = c->fixed;
    return rc;
}

/* The importance-sampled bounds of level `level`: per band of speeds, the
 * cross-entropy proposal at its highest speed toward the target quantile,
 * then n_importance trains from the band's speeds. A band whose bound
 * fails (too few effective stops even with the retries) at a slower speed
 * is cut there and derived again with that speed's proposal; one that
 * fails at the proposal's own speed is derived again with a cross-entropy
 * pilot BC_MC_DERIVE_PILOT_BOOST times larger, up to
 * BC_MC_DERIVE_PILOT_BOOSTS times, before the derivation fails. Each
 * attempt has streams of its own. */
static int importance_bounds(ctx *c, int level, bc_mc_derivation *info)
{
    int q_lo = 0, b = 0, attempt = 0, boost = 0, q_split = -1;
    while (q_lo < c->nq) {
        int q_hi = q_lo + 1;
        double top = bc_kmh_to_mps(BC_MC_DERIVE_BAND0_KMH);
        while (top < c->v0[q_lo] * (1.0 - 1e-12))
            top *= 2.0;
        while (q_hi < c->nq && c->v0[q_hi] <= top * (1.0 + 1e-12))
            q_hi++;
        if (q_split >= q_lo && q_split < q_hi - 1)
            q_hi = q_split + 1; /* the band cut at the speed that failed */
        bc__mc_sampler smp;
        int rc = sampler_at(c, c->v0[q_hi - 1], &smp);
        if (rc < 0)
            return rc;
        smp.p.seed = attempt_seed(c->dp->seed ^ c->salt, level, 512 + b, attempt);
        bc__mc_tilt tilt;
        bc__mc_tilt_init(&smp, &tilt);
        int stages = 0, conv = 0;
        long pilot = c->dp->pilot_runs;
        for (int k = 0; k < boost; k++)
            pilot *= BC_MC_DERIVE_PILOT_BOOST;
        rc = bc__mc_cross_entropy(&smp, pilot, 0.0, c->target_p, &tilt, &stages, &conv);
        /* too few effective stops beyond a bound: the band again with twice
         * and four times the trains (new streams) */
        long n = c->dp->n_importance;
        for (int retry = 0; rc == 0; retry++, n *= 2) {
            rc = simulate(c, &smp, &tilt, level, 1 + b + 64 * retry, attempt, n, q_lo, q_hi);
            if (rc == 0)
                rc = bounds(c, level, n, q_lo, q_hi, 1, info);
            if (rc != -ERANGE || retry == BC_MC_DERIVE_RETRIES)
                break;
            rc = 0;
        }
        if (n > info->level[level].n_trains)
            info->level[level].n_trains = n;
        bc__mc_sampler_free(&smp);
        if (rc == -ERANGE && info->failed_speed < q_hi - 1) {
            /* the proposal of the band's highest speed does not reach a
             * slower speed of the band: the band again up to that speed,
             * with its own proposal */
            q_split = info->failed_speed;
            attempt++;
            continue;
        }
        if (rc == -ERANGE && boost < BC_MC_DERIVE_PILOT_BOOSTS) {
            boost++; /* a larger pilot for the proposal of this speed */
            attempt++;
            continue;
        }
        if (rc < 0)
            return rc;
        if (stages > info->level[level].ce_stages)
            info->level[level].ce_stages = stages;
        q_lo = q_hi;
        b++;
        boost = 0;
    }
    return 0;
}

/* A point of a stratum's kept sample, for the combined bound. */
typedef struct tagged {
    double d, w;
    int j;
} tagged;

static int cmp_tagged_desc(const void *a, const void *b)
{
    const double x = ((const tagged *)a)->d, y = ((const tagged *)b)->d;
    return (x < y) - (x > y);
}

/* One stratum's one-sided bound on P(stop > x | S_j) from its kept stops
 * beyond x (sums sh, sh2 of their weights, hits of them, n in all):
 * Clopper-Pearson for a plain sample, p + z se for a weighted one, which
 * on fewer than BC_MC_IS_MIN_HITS stops is taken at that many (u_min: the
 * bound there; a longer x cannot have more exceedance). */
static double stratum_bound(int weighted, double sh, double sh2, long hits, long n, double zq,
                            double conf, double u_min)
{
    if (!weighted)
        return bc_mc_clopper_pearson_upper(hits, n, conf);
    if (hits < BC_MC_IS_MIN_HITS)
        return u_min;
    const double nn = (double)n, pe = sh / nn;
    return pe + zq * sqrt(fmax(sh2 - nn * pe * pe, 0.0) / (nn - 1.0) / nn);
}

/* The smallest distance x at speed q whose combined bound sum_j P(S_j)
 * U_j(x) is at most budget, from the kept samples of the sampled strata
 * (weighted[j], probability pj[j]); *ret_x INFINITY when even beyond every
 * kept stop the sum exceeds the budget. */
static int combined_bound(ctx *c, int q, int ns, const int *sampled, const int *weighted,
                          const double *pj, double budget, double *ret_x)
{
    const double zq = bc__mc_normal_upper_quantile(c->dp->bound_confidence);
    const double conf = c->dp->bound_confidence;
    long total = 0;
    for (int j = 0; j < ns; j++)
        total += sampled[j] ? c->keep_n[(size_t)j * (size_t)c->nq + (size_t)q] : 0;
    tagged *pt = malloc((size_t)total * sizeof *pt);
    double *sh = calloc((size_t)ns * 3, sizeof *sh);
    long *hits = calloc((size_t)ns, sizeof *hits);
    if (!pt || !sh || !hits) {
        free(pt);
        free(sh);
        free(hits);
        return -ENOMEM;
    }
    double *sh2 = sh + ns, *u_min = sh + 2 * ns, sum = 0.0;
    long m = 0;
    for (int j = 0; j < ns; j++) {
        if (!sampled[j])
            continue;
        const size_t at = (size_t)j * (size_t)c->nq + (size_t)q;
        const pair *kp = c->keep[at];
        const long n = c->keep_n[at];
        double a = 0.0, a2 = 0.0;
        for (long i = 0; i < n; i++) {
            pt[m++] = (tagged){kp[i].d, kp[i].w, j};
            if (i < BC_MC_IS_MIN_HITS) { /* kept sorted by decreasing distance */
                a += kp[i].w;
                a2 += kp[i].w * kp[i].w;
            }
        }
        u_min[j] = stratum_bound(1, a, a2, BC_MC_IS_MIN_HITS, n, zq, conf, 0.0);
        sum += pj[j] * stratum_bound(weighted[j], 0.0, 0.0, 0, n, zq, conf, u_min[j]);
    }
    qsort(pt, (size_t)m, sizeof *pt, cmp_tagged_desc);
    double x = INFINITY;
    for (long i = 0; i < m; i++) {
        if (isfinite(pt[i].d)) { /* stops without end are beyond every x */
            if (!(sum <= budget))
                break;
            x = pt[i].d; /* beyond it: pt[0..i-1] */
        }
        const int j = pt[i].j;
        const long n = c->keep_n[(size_t)j * (size_t)c->nq + (size_t)q];
        const double before =
            stratum_bound(weighted[j], sh[j], sh2[j], hits[j], n, zq, conf, u_min[j]);
        sh[j] += pt[i].w;
        sh2[j] += pt[i].w * pt[i].w;
        hits[j]++;
        sum += pj[j] *
               (stratum_bound(weighted[j], sh[j], sh2[j], hits[j], n, zq, conf, u_min[j]) - before);
    }
    *ret_x = x;
    free(hits);
    free(sh);
    free(pt);
    return 0;
}

/* The bounds of an importance level with brake failures, stratified
 * exactly on the numbers of failed brake units per failure class as the
 * check is (mc_check.c, bc__mc_strata): P(stop > x) = sum_j P(S_j) P(stop
 * > x | S_j). Strata with P(S_j) < BC_MC_FAILURE_STRATUM_MIN target_p
 * count as exceeded (`rest`); the remaining budget target_p - rest is
 * shared equally among the other strata, stratum j's share as the
 * conditional target t_j = share / P(S_j); a stratum with t_j >= 1 may
 * exceed wholly (counted as exceeded, its unused share given to the
 * others); each other stratum is sampled on its own (plain with the
 * Clopper-Pearson bound when t_j >= BC_MC_DERIVE_PLAIN_MIN_P, else by
 * importance sampling per band as importance_bounds; its own bound at t_j
 * must pass bounds()' criteria), and the level's bound at each speed is
 * the smallest distance x whose combined bound, the sum of P(S_j) times
 * each stratum's one-sided bound on P(stop > x | S_j) from its sample
 * (combined_bound), plus the exceeded share, is at most target_p (where
 * the samples cannot meet it, the largest of the strata's own bounds at
 * their t_j, whose shares sum to target_p). Streams: the failure-free stratum
 * those of the level without failures, stratum j > 0 its own. A stratum
 * whose bound is infinite (every unit failed, or stops without end) fails
 * with -EDOM (failed_stratum, failed_stratum_p). */
static int failure_bounds(ctx *c, int level, bc_mc_derivation *info)
{
    bc_mc_derive_level *lv = &info->level[level];
    const double tp = lv->target_p;
    bc__mc_classes cl;
    bc__mc_classes_of(c->t, &cl);
    bc__mc_stratum *st = NULL;
    double rest = 0.0;
    const int ns =
        bc__mc_strata(&cl, c->p.brake_failure_p, BC_MC_FAILURE_STRATUM_MIN * tp, &st, &rest);
    if (ns < 0)
        return ns;
    signed char *state = malloc((size_t)ns + 1); /* 1 wholly exceeded, 2 sampled */
    int *sampled = calloc((size_t)ns + 1, 2 * sizeof *sampled), *weighted = sampled + ns + 1;
    double *pj = malloc(((size_t)ns + 1) * sizeof *pj);
    c->keep = calloc((size_t)ns * (size_t)c->nq, sizeof *c->keep);
    c->keep_n = calloc((size_t)ns * (size_t)c->nq, sizeof *c->keep_n);
    double acc[BC_MC_DERIVE_MAX_SPEEDS];
    int rc = state && sampled && pj && c->keep && c->keep_n ? 0 : -ENOMEM;
    double budget = tp - rest;
    int m = ns;
    for (int j = 0; j < ns && rc == 0; j++)
        state[j] = 2;
    for (int changed = 1; changed && rc == 0 && m > 0;) {
        changed = 0;
        for (int j = 0; j < ns; j++) {
            if (state[j] == 2 && budget / m >= st[j].p) {
                state[j] = 1;
                budget -= st[j].p;
                m--;
                changed = 1;
            }
        }
    }
    if (rc == 0 && (!(budget > 0.0) || m == 0))
        rc = -E2BIG; /* the strata too rare to sample fill the target */
    for (int q = 0; q < c->nq; q++)
        acc[q] = 0.0;
    lv->failure_strata = 0;
    /* the least probable strata first: the loosest targets (plain samples,
     * quick), where a stratum without finite stops refuses the level early;
     * each stratum's streams are its own, so the order changes nothing else */
    int *ord = malloc(((size_t)ns + 1) * sizeof *ord), no = 0;
    if (!ord && rc == 0)
        rc = -ENOMEM;
    for (int j = 0; j < ns && ord; j++)
        if (state[j] == 2)
            ord[no++] = j;
    for (int a = 1; a < no; a++) /* insertion sort by increasing probability */
        for (int b = a; b > 0 && st[ord[b]].p < st[ord[b - 1]].p; b--) {
            const int tmp = ord[b];
            ord[b] = ord[b - 1];
            ord[b - 1] = tmp;
        }
    for (int o = 0; o < no && rc == 0; o++) {
        const int j = ord[o];
        c->fixed = &st[j];
        c->target_p = budget / m / st[j].p;
        c->salt = j ? UINT64_C(0x94d049bb133111eb) * (uint64_t)(unsigned)j : 0;
        info->failed_stratum = st[j].failed;
        info->failed_stratum_p = st[j].p;
        c->keep_j = j;
        sampled[j] = 1;
        weighted[j] = c->target_p < BC_MC_DERIVE_PLAIN_MIN_P;
        pj[j] = st[j].p;
        if (!weighted[j]) {
            bc__mc_sampler smp;
            rc = sampler_at(c, c->v0[c->nq - 1], &smp);
            if (rc == 0)
                rc = simulate(c, &smp, NULL, level, 0, 0, c->dp->n_plain, 0, c->nq);
            bc__mc_sampler_free(&smp);
            if (rc == 0)
                rc = bounds(c, level, c->dp->n_plain, 0, c->nq, 0, info);
        } else {
            rc = importance_bounds(c, level, info);
        }
        for (int q = 0; q < c->nq && rc == 0; q++)
            acc[q] = fmax(acc[q], info->bound_m[level][q]);
        lv->failure_strata++;
    }
    free(ord);
    c->keep_j = -1;
    /* the combined bound from the strata's samples; where those cannot
     * meet the budget, the largest of the strata's own bounds */
    for (int q = 0; q < c->nq && rc == 0; q++) {
        double x;
        rc = combined_bound(c, q, ns, sampled, weighted, pj, budget, &x);
        info->bound_m[level][q] = rc == 0 && isfinite(x) ? x : acc[q];
    }
    if (rc == 0) {
        lv->failure_rest_p = tp - budget;
        info->failed_stratum = -1;
        info->failed_stratum_p = 0.0;
    }
    for (size_t i = 0; c->keep && i < (size_t)ns * (size_t)c->nq; i++)
        free(c->keep[i]);
    free(c->keep);
    free(c->keep_n);
    c->keep = NULL;
    c->keep_n = NULL;
    c->fixed = NULL;
    c->target_p = tp;
    c->salt = 0;
    free(pj);
    free(sampled);
    free(state);
    free(st);
    return rc;
}

static void free_ctx(ctx *c)
{
    for (int q = 0; q < c->nq; q++)
        bc_gamma_draw_destroy(c->draws[q]);
    free(c->d);
    free(c->lw);
    free(c->scratch);
}

static int init_ctx(ctx *c, const bc_train *t, const bc_mc_params *p, const bc_mc_derive_params *dp)
{
    memset(c, 0, sizeof *c);
    c->t = t;
    c->fixed = NULL;
    c->keep_j = -1;
    c->p = *p;
    c->dp = dp;
    c->nq = bc__mc_speeds(dp->v_max_mps, c->v0);
    const long n_is = dp->n_importance << BC_MC_DERIVE_RETRIES;
    const long n = dp->n_plain > n_is ? dp->n_plain : n_is;
    c->d = malloc((size_t)n * (size_t)c->nq * sizeof *c->d);
    c->lw = malloc((size_t)n * sizeof *c->lw);
    c->scratch = malloc((size_t)n * 2 * sizeof *c->scratch);
    if (!c->d || !c->lw || !c->scratch)
        return -ENOMEM;
    if (!p->friction)
        return 0;
    bc_gamma_physics_params gp;
    bc_gamma_physics_params_default(&gp);
    gp.correlation = p->correlation;
    gp.dt_s = p->dt_s;
    for (int q = 0; q < c->nq; q++) {
        int rc = bc_gamma_draw_create(t, &gp, c->v0[q], &c->draws[q]);
        if (rc < 0)
            return rc;
    }
    return 0;
}

int bc_mc_derive_gamma(const bc_train *t, const bc_mc_params *p, const bc_mc_derive_params *dp,
                       bc_gamma_physics *ret_model, bc_mc_derivation *ret_info)
{
    if (!t || !p || !dp || !ret_model || !params_ok(dp))
        return -EINVAL;
    bc_mc_params pp = *p; /* v0, runs and seed are the derivation's */
    pp.v0_mps = dp->v_max_mps;
    pp.n_runs = dp->n_plain;
    pp.seed = dp->seed;
    pp.progress = NULL; /* the derivation reports none */
    if (bc__mc_params_check(&pp) < 0 || pp.mode != BC_BRAKE_EMERGENCY)
        return -EINVAL;
    p = &pp;
    bc_mc_derivation *info = calloc(1, sizeof *info);
    bc_gamma_physics *g = malloc(sizeof *g);
    if (info) {
        info->failed_stratum = -1;
        info->failed_stratum_p = 0.0;
    }
    ctx c;
    int rc = info && g ? init_ctx(&c, t, p, dp) : -ENOMEM;
    const unsigned mask = dp->levels ? dp->levels : (1u << BC_GAMMA_LEVELS) - 1u;
    if (rc == 0) {
        bc_gamma_physics_params gp;
        bc_gamma_physics_params_default(&gp);
        gp.v_max_mps = dp->v_max_mps;
        gp.correlation = p->correlation;
        gp.dt_s = p->dt_s;
        rc = bc_gamma_physics_derive(t, &gp, g);
    }
    if (rc == 0 && p->friction && (g->flags & BC_GAMMA_NO_STATISTICS))
        rc = -ENODATA;
    if (rc == 0) {
        info->failed_stratum = -1;
        info->n_speeds = c.nq;
        memcpy(info->v0_mps, c.v0, sizeof c.v0);
        for (int l = 0; l < BC_GAMMA_LEVELS; l++) {
            bc_mc_derive_level *lv = &info->level[l];
            lv->derived = (mask >> l) & 1u;
            lv->target_p = dp->target_fraction * (l == 0 ? 0.5 : pow(10.0, -(double)l));
            lv->method = lv->target_p >= BC_MC_DERIVE_PLAIN_MIN_P ? BC_MC_CHECK_PLAIN
                                                                  : BC_MC_CHECK_IMPORTANCE;
            lv->n_trains = lv->method == BC_MC_CHECK_PLAIN ? dp->n_plain : dp->n_importance;
            lv->min_hits = -1;
            lv->min_ess = -1.0;
        }
    }
    /* the plain levels share one sample (stream of level 0) */
    int plain = 0;
    for (int l = 0; l < BC_GAMMA_LEVELS && rc == 0; l++)
        plain |= info->level[l].derived && info->level[l].method == BC_MC_CHECK_PLAIN;
    if (plain && rc == 0) {
        bc__mc_sampler smp;
        rc = sampler_at(&c, c.v0[c.nq - 1], &smp);
        if (rc == 0)
            rc = simulate(&c, &smp, NULL, 0, 0, 0, dp->n_plain, 0, c.nq);
        bc__mc_sampler_free(&smp);
    }
    for (int l = 0; l < BC_GAMMA_LEVELS && rc == 0; l++) {
        const bc_mc_derive_level *lv = &info->level[l];
        c.target_p = lv->target_p;
        if (lv->derived && lv->method == BC_MC_CHECK_PLAIN)
            rc = bounds(&c, l, dp->n_plain, 0, c.nq, 0, info);
    }
    /* the importance levels; with brake failures stratified on their number
     * (the plain levels sample them as they come) */
    const int strata = p->brake_failure_p > 0.0 && bc__mc_n_units(t) > 0;
    for (int l = 0; l < BC_GAMMA_LEVELS && rc == 0; l++) {
        const bc_mc_derive_level *lv = &info->level[l];
        c.target_p = lv->target_p;
        if (lv->derived && lv->method == BC_MC_CHECK_IMPORTANCE)
            rc = strata ? failure_bounds(&c, l, info) : importance_bounds(&c, l, info);
    }
    /* the steps, non-increasing in the level; distances */
    for (int l = 0; l < BC_GAMMA_LEVELS && rc == 0; l++) {
        bc_mc_derive_level *lv = &info->level[l];
        for (int q = 0; q < c.nq && rc == 0; q++)
            rc = bc_gamma_step_distance_m(&g->emergency, &g->kdry_rst[l], c.v0[q],
                                          &info->friction_m[l][q]);
        if (lv->derived) {
            fit_kdry(&g->emergency, c.v0, info->bound_m[l], c.nq, &g->kdry_rst[l]);
            g->kdry_extrapolated[l] = false;
            g->kdry_tail[l] = BC_GAMMA_KDRY_FULL_STOPS;
        }
        for (int j = 0; l > 0 && j < g->kdry_rst[l].n; j++)
            g->kdry_rst[l].value[j] = fmin(g->kdry_rst[l].value[j], g->kdry_rst[l - 1].value[j]);
    }
    for (int l = 0; l < BC_GAMMA_LEVELS && rc == 0; l++) {
        bc_mc_derive_level *lv = &info->level[l];
        double least = INFINITY;
        for (int q = 0; q < c.nq && rc == 0; q++) {
            rc = bc_gamma_step_distance_m(&g->emergency, &g->kdry_rst[l], c.v0[q],
                                          &info->model_m[l][q]);
            if (lv->derived && info->model_m[l][q] - info->bound_m[l][q] < least) {
                least = info->model_m[l][q] - info->bound_m[l][q];
                lv->binding_speed = q;
            }
        }
    }
    if (rc == 0) {
        *ret_model = *g;
        info->failed_level = -1;
    }
    if (ret_info && info && (rc == 0 || rc == -ERANGE || rc == -EDOM))
        *ret_info = *info;
    if (info && g)
        free_ctx(&c);
    free(g);
    free(info);
    return rc;
}

int bc_mc_deployed_model(const bc_train *t, double v_max_mps, int level, int n_threads,
                         bc_gamma_physics *ret_model, bc_mc_derivation *ret_info)
{
    if (level < 0 || level >= BC_GAMMA_LEVELS || n_threads < 1 || n_threads > BC_MC_MAX_THREADS)
        return -EINVAL;
    bc_mc_params p;
    bc_mc_params_default(&p);
    p.n_threads = n_threads;
    p.brake_failure_p = t ? t->brake_failure_p : 0.0; /* the train data's */
    bc_mc_derive_params dp;
    bc_mc_derive_params_default(&dp);
    dp.v_max_mps = v_max_mps;
    dp.levels = 1u << level;
    return bc_mc_derive_gamma(t, &p, &dp, ret_model, ret_info);
}

const char *bc_mc_derive_strerror(int rc, const bc_train *t, double pf, int failed_stratum,
                                  double failed_stratum_p, char *buf, size_t n)
{
    const int k = rc == -EDOM ? failed_stratum : -1;
    if (k >= 0 && t) {
        const int nu = bc__mc_n_units(t);
        snprintf(buf, n,
                 "with %d of the train's %d brake units failed (each with probability %g per "
                 "demand: %.3g for this stratum) the stops have no finite bound at the level "
                 "(%s): no finite curve can hold it; give the vehicles their independent "
                 "brake_units (docs/train-file.md), a lower brake_failure_p or a lower level",
                 k, nu, pf, failed_stratum_p,
                 k == nu ? "no brake force is left" : "stops without end within 600 s");
        return buf;
    }
    const char *why;
    switch (rc) {
    case -EDOM:
        why = "at mean friction the brake force of a vehicle reaches its dry-rail adhesion "
              "limit, or a deceleration is not positive (the model needs friction-limited "
              "braking)";
        break;
    case -EINVAL:
        why = "no braked vehicle, or a vehicle without a usable friction law";
        break;
    case -ENOMEM:
        why = "out of memory";
        break;
    case -ENODATA:
        why = "no friction law has statistics (intervals or a \"cv\"): no friction margin "
              "could be stated (docs/train-file.md)";
        break;
    case -ERANGE:
        why = "too few simulated stops beyond the level to bound it";
        break;
    case -E2BIG:
        why = "the brake failure probability is too large for the level: more than 512 strata "
              "of failed brake units to sample, or the strata too rare to sample fill the "
              "level's exceedance";
        break;
    default:
        why = strerror(rc < 0 ? -rc : rc);
        break;
    }
    snprintf(buf, n, "%s", why);
    return buf;
}
