/* Private to lib/montecarlo/montecarlo.c, mc_sample.c and mc_check.c: the
 * sampler of one Monte Carlo stop (every source of bc_mc_params, optionally
 * under an importance-sampling proposal) and the threaded loop over stops.
 * Not installed, not part of the API (montecarlo.h). */
#ifndef BC_MONTECARLO_MC_INTERNAL_H
#define BC_MONTECARLO_MC_INTERNAL_H

#include <stdint.h>

#include "gamma/gamma_physics.h"
#include "montecarlo/montecarlo.h"
#include "physics/integrate.h"

/* The variables an importance-sampling proposal may move, one slot each:
 * the friction chi-square (scaled by a factor), the train friction normal
 * z0, one mean shift for all vehicles' friction normals, one per law's line
 * normal, each source's common normal and one mean shift for all vehicles'
 * normals of each source. */
enum {
    BC__MC_CHI2 = 0,
    BC__MC_Z0,
    BC__MC_ZK,
    BC__MC_GL,
    BC__MC_SC = BC__MC_GL + BC_TRAIN_MAX_FRICTION_LAWS,
    BC__MC_SV = BC__MC_SC + BC_MC_SOURCES,
    BC__MC_G0 = BC__MC_SV + BC_MC_SOURCES, /* the laws' common line normal */
    BC__MC_FAIL,                           /* brake failures: proposal probability q */
    BC__MC_NVAR
};

/* A proposal: m[BC__MC_CHI2] multiplies the chi-square (a gamma variate of
 * shape dof / 2 and scale 2 becomes one of scale 2 m), m[BC__MC_FAIL] is
 * the failure probability of every brake unit of the braked vehicles
 * (nominal: brake_failure_p; its slot value x is the share of failed
 * units), the
 * other m[] are mean shifts of unit normals. Only active slots are moved. */
typedef struct bc__mc_tilt {
    unsigned char active[BC__MC_NVAR];
    double m[BC__MC_NVAR];
} bc__mc_tilt;

/* Failure classes of a train's braked vehicles: vehicles of the same
 * friction law, gain, mass and brake units share a class (at most
 * BC__MC_MAX_CLASSES; the vehicles of any further kind join the last). The
 * strata of the brake failures are the numbers of failed units per class:
 * for independent failures of equal p the failed units are, given those
 * numbers, a uniform subset of each class's units, whatever the classes, so
 * the stratification is exact; classes of like vehicles keep each stratum
 * free of a mixture of very different stops (a failed locomotive among
 * failed wagons). */
#define BC__MC_MAX_CLASSES 8
#define BC__MC_MAX_STRATA 512

typedef struct bc__mc_classes {
    int n;                                   /* classes (0: no braked vehicle) */
    int units[BC__MC_MAX_CLASSES];           /* brake units of each */
    unsigned char of[BC_TRAIN_MAX_VEHICLES]; /* class of braked vehicle v */
} bc__mc_classes;

typedef struct bc__mc_stratum {
    int k[BC__MC_MAX_CLASSES]; /* failed units per class */
    int failed;                /* their sum */
    double p;                  /* P(this stratum) */
} bc__mc_stratum;

void bc__mc_classes_of(const bc_train *t, bc__mc_classes *ret);

/* The strata of failure probability pf (0 < pf < 1) of probability at
 * least min_p, the one without failures first (if it is one of them),
 * into *ret (malloc'd, to free; at most BC__MC_MAX_STRATA), *ret_rest the total probability of the
 * others (exact: the strata's probabilities and rest sum to 1). Returns their number, -ENOMEM, or
 * -ERANGE (more than BC__MC_MAX_STRATA). */
int bc__mc_strata(const bc__mc_classes *c, double pf, double min_p, bc__mc_stratum **ret,
                  double *ret_rest);

typedef struct bc__mc_sampler {
    const bc_train *t;
    bc_mc_params p;
    bc_gamma_draw *draw; /* NULL: friction at its mean */
    bc_stop_config cfg;
    int any_source;     /* a source besides friction is sampled */
    int shared_plan;    /* friction only and the draw shares one plan */
    int no_resistance;  /* simulate without running resistance */
    int etime_infinite; /* a stop without end within t_max: distance INFINITY */
    double dof;         /* of the friction chi-square; INFINITY: none */
    int n_braked;
    int n_units;       /* brake units of the braked vehicles (bc_vehicle_brake_units) */
    int line_common;   /* draw the laws' common line normal (friction, >= 2 laws, r > 0) */
    int vehicle_gains; /* gains set per stop (gain source or failures) */
    bc__mc_classes classes;
    const bc__mc_stratum *fixed; /* NULL: failures Bernoulli(brake_failure_p) per brake unit;
                                    else exactly fixed->k[c] failed units of each class c, a
                                    uniform subset (a stratum of the check or derivation) */
} bc__mc_sampler;

/* What a stop drew besides the train written to work, to apply friction
 * at another speed (bc__mc_apply_friction): the friction variates (line
 * normals with their common part) and each vehicle's gain multiplier
 * (gain factor, less 1 / brake_units of it per failed unit; 0 when every
 * unit failed). */
typedef struct bc__mc_stopvars {
    bc_gamma_variates fv;
    double gain[BC_TRAIN_MAX_VEHICLES];
    double gain0[BC_TRAIN_MAX_VEHICLES]; /* the gain factor before failures */
    int failed;
} bc__mc_stopvars;

/* The brake units of t's braked vehicles (bc_vehicle_brake_units). */
int bc__mc_n_units(const bc_train *t);

/* P(K = k) for K ~ Binomial(n, p), 0 < p < 1. */
double bc__mc_binomial_pmf(int n, int k, double p);

/* 0 when p's fields are in range (montecarlo.h), else -EINVAL. */
int bc__mc_params_check(const bc_mc_params *p);

/* Prepare the sampler of p (checked by the caller) for train t. 0,
 * -ENOTSUP, -ENOMEM or a friction law's / configuration's error. */
int bc__mc_sampler_init(bc__mc_sampler *s, const bc_train *t, const bc_mc_params *p,
                        int no_resistance);
void bc__mc_sampler_free(bc__mc_sampler *s);

/* The nominal proposal (nothing moved) with the slots that influence the
 * stops marked active. */
void bc__mc_tilt_init(const bc__mc_sampler *s, bc__mc_tilt *ret);

/* work: a copy of s->t (without running resistance when s->no_resistance). */
void bc__mc_work_init(const bc__mc_sampler *s, bc_train *work);

/* Draw stop i's variates from the generator seeded by
 * bc_rng_stream_seed(seed, i) under tilt (NULL: nominal) into work (from
 * bc__mc_work_init): *ret_lw the log likelihood ratio, x the slots,
 * *ret_sv (if not NULL) what it drew, to apply friction at other speeds
 * with bc__mc_apply_friction. */
void bc__mc_draw_stop(const bc__mc_sampler *s, const bc__mc_tilt *tilt, uint64_t seed, long i,
                      bc_train *work, double *ret_lw, double *x, bc__mc_stopvars *ret_sv);

/* Friction of draw d (a bc_gamma_draw of s's train at another speed) with
 * the stop's variates sv applied to work, the vehicles' gain multipliers
 * of sv kept. */
void bc__mc_apply_friction(const bc__mc_sampler *s, const bc_gamma_draw *d,
                           const bc__mc_stopvars *sv, bc_train *work);

/* A thread's private copy of s's train (bc__mc_work_init) and a stop plan
 * for it: 0, -ENOMEM or the plan's error (*ret_work, *ret_plan to free /
 * bc_stop_plan_destroy in any case; NULL when not made). */
int bc__mc_worker_init(const bc__mc_sampler *s, bc_train **ret_work, bc_stop_plan **ret_plan);

/* fn(ctx, lo, hi) over a split of 0..n-1 into min(n_threads, n) ranges,
 * one thread each (the caller's thread takes the last). Returns the error
 * of the lowest failing range, -ENOMEM or -EAGAIN, else 0. */
int bc__mc_for_ranges(int n_threads, long n, int (*fn)(void *ctx, long lo, long hi), void *ctx);

/* Stops 0..n-1, stop i drawing from the generator seeded by
 * bc_rng_stream_seed(seed, i), under proposal tilt (NULL: the nominal
 * distribution): d[i] its distance; lw[i] (if not NULL) the log likelihood
 * ratio nominal / proposal of its variates (0 without tilt); x (if not
 * NULL) the n x BC__MC_NVAR values of the slots (per-vehicle slots: the
 * mean over the braked vehicles). Runs on s->p.n_threads threads; the
 * result depends on (seed, i) only. 0, -ENOMEM, -EAGAIN or the error of the
 * lowest failing stop. */
int bc__mc_simulate(const bc__mc_sampler *s, const bc__mc_tilt *tilt, uint64_t seed, long n,
                    double *d, double *lw, double *x);

/* The cross-entropy search of a proposal toward stops longer than curve,
 * or (target_p > 0) toward the target_p tail quantile of the distance
 * (mc_check.c): stages of pilot_runs stops of s from s->p.v0_mps, seeds
 * derived from s->p.seed; tl from bc__mc_tilt_init is refitted in place;
 * *ret_stages and *ret_converged as bc_mc_check's ce_*. */
int bc__mc_cross_entropy(const bc__mc_sampler *s, long pilot_runs, double curve, double target_p,
                         bc__mc_tilt *tl, int *ret_stages, int *ret_converged);

/* Likelihood-weighted tail of n distances d[i * stride] with weights
 * exp(lw[i]) (lw NULL: 1): the largest x among them with
 * sum_{d > x} w / n >= p (the estimate of the p tail quantile; the
 * smallest distance if none). scratch: 2 n doubles. */
double bc__mc_tail_quantile(const double *d, size_t stride, const double *lw, long n, double p,
                            double *scratch);

/* The speeds of a derivation or check on [0, v_max] into v0 (room for
 * BC_MC_DERIVE_MAX_SPEEDS): every 5 km/h from BC_MC_DERIVE_V_MIN_KMH to
 * v_max, and v_max; v_max alone below BC_MC_DERIVE_V_MIN_KMH. Returns
 * their number. */
int bc__mc_speeds(double v_max, double *v0);

/* The standard normal quantile of p in (0.5, 1). */
double bc__mc_normal_upper_quantile(double p);

/* bc__mc_simulate, and stops (if not NULL) each stop's record
 * (montecarlo.h bc_mc_stop). Reports progress through s->p.progress. */
int bc__mc_simulate_stops(const bc__mc_sampler *s, const bc__mc_tilt *tilt, uint64_t seed, long n,
                          double *d, double *lw, double *x, bc_mc_stop *stops);

#endif
