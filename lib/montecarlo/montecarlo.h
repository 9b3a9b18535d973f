/* Monte Carlo of stopping distances (design note docs/montecarlo.md): N
 * stops of one train from one speed, each with every vehicle's shoe
 * friction drawn from its law's statistics (bc_gamma_draw_train: the
 * regression's prediction distribution, Student-t, with a between-vehicle
 * correlation) and its cylinder delays, pressures, adhesion limit, mass
 * and brake gain, its brake failing on demand (if given) and the pipe's
 * propagation drawn around the train file's values, simulated with the EN 14531
 * integrator of lib/physics (the train's running resistance and adhesion limit, flat straight
 * track).
 *
 * Reproducible: stop i draws from its own generator seeded from (seed, i)
 * only, results are stored per index and reduced in index order, so the
 * output is bit-identical for any thread count. Threads (POSIX) only split
 * the index range; there is no global state. Allocates (a preparation
 * step, never part of the daemon's cycle). */
#ifndef BC_MONTECARLO_MONTECARLO_H
#define BC_MONTECARLO_MONTECARLO_H

#include <stdint.h>

#include "gamma/gamma_physics.h"
#include "physics/train.h"

#define BC_MC_MAX_RUNS 10000000L
#define BC_MC_MAX_THREADS 256
#define BC_MC_MAX_QUANTILES 8
/* Default share of the friction residual common to one train's vehicles:
 * that of bc_gamma_physics_params_default (1), see docs/montecarlo.md. */
#define BC_MC_DEFAULT_CORRELATION 1.0

/* The sampled quantities besides friction (docs/montecarlo.md, "Sources").
 * Each multiplies existing train fields of a private per-stop copy of the
 * train by a lognormal factor f = exp(s e - s^2 / 2), s^2 = ln(1 + cv^2)
 * (mean 1, relative standard deviation cv), e = sqrt(rho) c + sqrt(1 - rho)
 * e_k standard normal with c one normal per stop (common to the train) and
 * e_k one per braked vehicle:
 *   DELAY:    the cylinder's dead time of the braking mode (delay_s and
 *             delay_s_per_m; smoothstep t_start_s, its duration kept);
 *   BUILDUP:  the build-up time (exponential: delta_per_s and
 *             delta_per_s_per_m divided by f; two-stage: stage1_s times f,
 *             ramp divided by f; smoothstep: t_end_s - t_start_s times f);
 *   PRESSURE: the cylinder pressure curve p(t) (p_max_bar, and stage1_bar
 *             and ramp_bar_per_s of the two-stage model);
 *   ADHESION: the vehicle's adhesion limit at every speed (through its
 *             braked_weight_fraction, which only the limit uses);
 *   PIPE:     the brake-pipe propagation time (propagation_mps divided by
 *             f); one pipe per train, so always common (rho ignored);
 *   MASS:     every vehicle's mass (braked or not: e_k one per vehicle),
 *             mass_kg times f, its rotating mass kept (rot_mass_factor
 *             divided by f); the brake force does not follow the load (no
 *             load-weighing device modelled), the adhesion limit does (it
 *             is the vehicle's weight times the adhesion);
 *   GAIN:     the brake gain of the vehicle (shoe force per cylinder
 *             pressure: rigging efficiency and ratio), gain_n_per_bar
 *             times f.
 * Sources are drawn in this order after the friction's draws; a source
 * switched off draws nothing, so the others draw as without it. Besides
 * these, bc_mc_params has the per-demand brake failure (a Bernoulli draw
 * per braked vehicle, after the sources) and the correlation of the
 * friction laws' line errors (one more normal, drawn last). */
typedef enum {
    BC_MC_DELAY = 0,
    BC_MC_BUILDUP,
    BC_MC_PRESSURE,
    BC_MC_ADHESION,
    BC_MC_PIPE,
    BC_MC_MASS,
    BC_MC_GAIN,
    BC_MC_SOURCES
} bc_mc_source_kind;

typedef struct bc_mc_source {
    double cv;          /* 0 (not sampled) .. 1 */
    double correlation; /* 0 .. 1: share of e's variance common to the stop */
} bc_mc_source;

/* Defaults (docs/montecarlo.md gives the reasoning and sources):
 * delay cv 0.20 rho 0.5, build-up cv 0.125 rho 0.5, pressure cv 0.03
 * rho 0.25, adhesion cv 0.10 rho 1, pipe cv 0.04. */
#define BC_MC_DEFAULT_DELAY_CV 0.20
#define BC_MC_DEFAULT_DELAY_CORRELATION 0.5
#define BC_MC_DEFAULT_BUILDUP_CV 0.125
#define BC_MC_DEFAULT_BUILDUP_CORRELATION 0.5
#define BC_MC_DEFAULT_PRESSURE_CV 0.03
#define BC_MC_DEFAULT_PRESSURE_CORRELATION 0.25
#define BC_MC_DEFAULT_ADHESION_CV 0.10
#define BC_MC_DEFAULT_ADHESION_CORRELATION 1.0
#define BC_MC_DEFAULT_PIPE_CV 0.04
/* mass cv 0.03 rho 0.25, gain cv 0.05 rho 0.25 (assumptions, docs/montecarlo.md) */
#define BC_MC_DEFAULT_MASS_CV 0.03
#define BC_MC_DEFAULT_MASS_CORRELATION 0.25
#define BC_MC_DEFAULT_GAIN_CV 0.05
#define BC_MC_DEFAULT_GAIN_CORRELATION 0.25
/* Per-demand probability that a braked vehicle's brake gives no force
 * (default 0: not sampled, docs/montecarlo.md) and its range. */
#define BC_MC_DEFAULT_BRAKE_FAILURE_P 0.0
#define BC_MC_MAX_BRAKE_FAILURE_P 0.5
/* Correlation of the line errors of different friction laws (the
 * locomotive's and the wagons'): default 0, independent regressions. */
#define BC_MC_DEFAULT_LINE_CORRELATION 0.0

/* "delay", "buildup", "pressure", "adhesion", "pipe", "mass", "gain"; NULL
 * outside. */
const char *bc_mc_source_name(bc_mc_source_kind s);

/* Progress of a long run: done of total stops (the stops of one sample:
 * each cross-entropy stage and the final sample of a check are one each).
 * Called from the calling thread only, about every 0.1 s, never
 * concurrently; NULL: none. */
typedef void (*bc_mc_progress_fn)(void *ctx, long long done, long long total);

typedef struct bc_mc_params {
    bc_brake_mode mode; /* emergency or full service (demand 1) */
    double v0_mps;      /* 0 < v0 <= 500 km/h */
    long n_runs;        /* 2 .. BC_MC_MAX_RUNS */
    uint64_t seed;
    int n_threads;      /* 1 .. BC_MC_MAX_THREADS (more than n_runs: n_runs) */
    double correlation; /* friction: 0 .. 1 */
    double dt_s;        /* 1e-4 .. 0.1 */
    int friction;       /* 1: draw the shoe friction (default), 0: mean friction */
    bc_mc_source source[BC_MC_SOURCES];
    /* Each brake unit of a braked vehicle (one, or the vehicle's
     * brake_units, each 1 / brake_units of its force) is inoperative on
     * this demand with probability brake_failure_p, independently (0 ..
     * BC_MC_MAX_BRAKE_FAILURE_P; 0: not drawn). Under importance
     * sampling the failure probability is tilted to a proposal q with the
     * exact likelihood ratios p / q and (1 - p) / (1 - q). */
    double brake_failure_p;
    /* 0 .. 1: correlation of the line errors G_L of different friction
     * laws (e.g. the locomotive's and the wagons'): G_L = sqrt(r) G +
     * sqrt(1 - r) G_L' with one G per stop; 0: independent (no G drawn). */
    double line_correlation;
    bc_mc_progress_fn progress; /* NULL (default): no reports */
    void *progress_ctx;
} bc_mc_params;

/* Defaults: emergency, v0 = 0 (caller sets it), 1000 runs, seed 1, one
 * thread, BC_MC_DEFAULT_CORRELATION, dt 0.01 s, friction and every source
 * sampled with the defaults above. */
void bc_mc_params_default(bc_mc_params *ret);

/* Switch every source off (friction only: the behaviour, and the draws, of
 * the friction-only Monte Carlo). */
void bc_mc_params_friction_only(bc_mc_params *p);

typedef struct bc_mc_result {
    long n_runs;
    uint64_t seed;
    double mean_m, sd_m; /* sd: n - 1 denominator */
    double mean_se_m;    /* sd / sqrt(n) */
    double min_m, max_m;
    int n_quantiles;
    /* Probabilities 0.01, 0.05, 0.5, 0.95, 0.99, 0.999 with at least 5
     * expected runs on each side (n min(p, 1 - p) >= 5). q_m: the order
     * statistic x_(ceil(n p)); q_lo_m, q_hi_m: its distribution-free 95 %
     * interval, the order statistics of ranks n p -/+ 1.96 sqrt(n p (1 - p))
     * (binomial normal approximation); q_se_m = (hi - lo) / (2 1.96). */
    double p[BC_MC_MAX_QUANTILES];
    double q_m[BC_MC_MAX_QUANTILES];
    double q_lo_m[BC_MC_MAX_QUANTILES], q_hi_m[BC_MC_MAX_QUANTILES];
    double q_se_m[BC_MC_MAX_QUANTILES];
} bc_mc_result;

/* Run p->n_runs stops of train t (finished). ret_d_m, if not NULL, receives
 * the n_runs distances in index order. Returns 0, -EINVAL (NULL, a
 * parameter out of range), -ENOTSUP (an instantaneous friction law with
 * intervals), -ENOMEM, -EAGAIN (no thread), or the error of the lowest
 * failing stop (e.g. -ETIME). ret and ret_d_m untouched on failure. */
int bc_mc_run(const bc_train *t, const bc_mc_params *p, double *ret_d_m, bc_mc_result *ret);

/* One stop of bc_mc_run_stops, as `bcurve montecarlo --csv` writes it
 * (docs/formats.md "Monte Carlo stops"). */
typedef struct bc_mc_stop {
    long run;             /* index i */
    uint64_t stream_seed; /* bc_rng_stream_seed(seed, i): the stop's generator */
    double distance_m, time_s;
    double friction_z0; /* the train's common friction normal (0: friction not sampled) */
    /* Each source's factor (montecarlo.h "Sources") for a vehicle whose own
     * normal is the mean over the braked vehicles: f = exp(s e - s^2 / 2),
     * e = sqrt(rho) c + sqrt(1 - rho) mean(e_k); 1 when not sampled. */
    double factor[BC_MC_SOURCES];
    int failed_brakes; /* brake units failed in the stop (one per braked vehicle
                          unless its brake_units says more) */
} bc_mc_stop;

/* bc_mc_run, and ret_stops (if not NULL, n_runs entries) receives every
 * stop in index order. */
int bc_mc_run_stops(const bc_train *t, const bc_mc_params *p, bc_mc_stop *ret_stops,
                    double *ret_d_m, bc_mc_result *ret);

/* The trains of stops 0..n-1 of bc_mc_run(t, p) (the same draws, n in
 * 1..BC_MC_MAX_RUNS), each passed to fn: a copy of t with the drawn fields
 * set (friction law scales or vehicles' gains, the cylinders of p->mode,
 * braked_weight_fraction, pipe.propagation_mps, the vehicles' and the
 * train's masses and rot_mass_factor, gains times the gain factor and 0 for
 * a failed brake), for inspection (tests).
 * fn returns non-zero to stop; that code is returned. Otherwise 0, -EINVAL,
 * -ENOTSUP or -ENOMEM. */
typedef int (*bc_mc_train_fn)(void *user, long i, const bc_train *drawn);
int bc_mc_draw_trains(const bc_train *t, const bc_mc_params *p, long n, bc_mc_train_fn fn,
                      void *user);

/* ------------------------------------------------------ braking-curve check
 *
 * The statement of a physics-derived gamma model at confidence c
 * (lib/gamma/gamma_physics.h): a stop from v0 (emergency, flat, no running
 * resistance, the train's adhesion limit) is longer than the model's
 * distance v0 T_brake_emergency + D_step,K(c)(v0) with probability at most
 * 1 - c; "longer" as bc_gamma_physics_validate counts it. Here the stops
 * are drawn from every source of p (not only the friction the model was
 * derived from). Plain sampling gives the binomial estimate and its
 * Clopper-Pearson bound; importance sampling (for levels plain sampling
 * cannot reach) shifts the common normals and scales the Student-t
 * chi-square toward long stops, with exact likelihood-ratio weights, the
 * shifts found by the cross-entropy method (docs/montecarlo.md). */
typedef enum {
    BC_MC_CHECK_AUTO = 0,   /* plain if (1 - c) n_runs >= BC_MC_PLAIN_MIN_EXPECTED */
    BC_MC_CHECK_PLAIN,      /* plain Monte Carlo */
    BC_MC_CHECK_IMPORTANCE, /* cross-entropy importance sampling */
} bc_mc_check_method;

#define BC_MC_PLAIN_MIN_EXPECTED 50.0
/* Diagnostics below which an importance-sampling estimate is flagged
 * degenerate (and the curve not shown to hold): exceeding stops drawn and
 * their effective number. */
#define BC_MC_IS_MIN_HITS 30
#define BC_MC_IS_MIN_ESS 30.0
#define BC_MC_CE_MAX_STAGES 30
#define BC_MC_CE_ELITE 0.1 /* cross-entropy elite fraction */
/* A degenerate importance-sampling check is drawn again with a pilot this
 * many times larger, up to BC_MC_CHECK_PILOT_BOOSTS times (new streams). */
#define BC_MC_CHECK_PILOT_BOOST 4
#define BC_MC_CHECK_PILOT_BOOSTS 2
/* With brake failures the check is stratified on their number K; a stratum
 * with P(K = k) below this share of 1 - c is not sampled but counted as
 * exceeded (docs/montecarlo.md). */
#define BC_MC_FAILURE_STRATUM_MIN 1e-3

/* "plain", "importance" (and "auto" for BC_MC_CHECK_AUTO); NULL outside. */
const char *bc_mc_check_method_name(bc_mc_check_method m);

typedef struct bc_mc_check_params {
    int level;                 /* 0 .. 9, bc_gamma_level(level) is c */
    bc_mc_check_method method; /* default AUTO */
    double curve_v_max_mps;    /* derive the model on [0, v]; 0 (default): v0; else >= v0 */
    double curve_m;            /* > 0: check this distance instead of the derived model's */
    long pilot_runs;           /* per cross-entropy stage, 100 .. 1000000 (default 1000) */
    double bound_confidence;   /* one-sided confidence of exceed_upper, 0.5..0.9999 (0.95) */
    int derive_as_checked;     /* bc_mc_check_model: 1 derives the model with the check's
                                  own sources (p: spreads, correlations, failures) instead
                                  of the deployed model's (default 0) */
} bc_mc_check_params;

void bc_mc_check_params_default(bc_mc_check_params *ret);

typedef struct bc_mc_check {
    double confidence;         /* c */
    double curve_m;            /* the distance checked */
    bc_mc_check_method method; /* as used (never AUTO) */
    long n_runs;               /* final sample (pilot stages not counted) */
    long n_exceed;             /* stops of the final sample longer than curve_m */
    double exceed_p;           /* estimate of P(stop > curve) */
    double exceed_se;          /* its standard error */
    double exceed_upper;       /* upper bound at bound_confidence: plain
                                  Clopper-Pearson (exact), IS p + z se */
    double bound_confidence;
    double ess;     /* effective number of exceeding stops (sum w)^2 / sum w^2 */
    double ess_all; /* the same over the whole sample */
    double weight_mean, weight_mean_se; /* mean likelihood ratio (1 expected), its se */
    int ce_stages;                      /* cross-entropy stages run (0: plain), last attempt */
    int ce_attempts;    /* importance samples drawn: 1, more when one was degenerate */
    int ce_converged;   /* the last stage's elite reached curve_m */
    double shift_z0;    /* importance shift of the train friction normal */
    double chi2_scale;  /* importance scale of the chi-square (1: none) */
    double failure_q;   /* proposal failure probability (brake_failure_p: none, and stratified) */
    int failure_strata; /* with brake failures: strata of K failed brakes sampled (0: none) */
    double failure_rest_p; /* P(K) of the strata not sampled (or degenerate): counted exceeded */
    int degenerate;        /* IS diagnostics failed: n_exceed < BC_MC_IS_MIN_HITS or
                              ess < BC_MC_IS_MIN_ESS (the mean weight is reported,
                              not tested: far in the tail its sample mean is
                              dominated by rare large weights of short stops) */
    int holds;             /* !degenerate and exceed_upper <= 1 - c */
} bc_mc_check;

/* Check the curve of train t at level cp->level from p->v0_mps, with p's
 * sources, seed, threads and dt (p->mode must be emergency; p->n_runs
 * stops in the final sample). Deterministic for any thread count. A stop
 * that does not end within 600 s counts as longer than the curve. Returns
 * 0, -EINVAL (NULL, a parameter out of range, service mode), -ENOTSUP,
 * -ENOMEM, -EAGAIN, the model derivation's error (e.g. -EDOM) or a stop's. */
int bc_mc_check_curve(const bc_train *t, const bc_mc_params *p, const bc_mc_check_params *cp,
                      bc_mc_check *ret);

/* One-sided upper confidence bound of a binomial proportion (Clopper and
 * Pearson 1934): the u with P(Binomial(n, u) <= k) = 1 - conf; 1 for k = n.
 * NaN for n < 1, k outside 0..n or conf outside (0, 1). */
double bc_mc_clopper_pearson_upper(long k, long n, double conf);

/* ------------------------------------------- gamma models from full stops
 *
 * Kdry_rst of a physics-derived gamma model (lib/gamma/gamma_physics.h)
 * fitted to simulated emergency stops with every sampled source of p
 * (friction, delays, build-up, pressure, adhesion, pipe, ...), flat, no
 * running resistance, the train's adhesion limit, from every 5 km/h speed
 * from BC_MC_DERIVE_V_MIN_KMH up to v_max (and v_max itself; v_max below
 * it: v_max alone): docs/margins.md. A_brake, T_brake and the
 * service model are those of bc_gamma_physics_derive (nominal physics); at
 * every derived level c, Kdry_rst(c) is the largest step function on the
 * A_brake keys (at most 1, non-increasing in c) whose model distance
 * v0 T_brake + D_step,K(v0) is at least U_c(v0) at every such speed, U_c
 * the upper confidence bound (bound_confidence, one-sided) of the
 * (1 - target_fraction (1 - c)) quantile of the simulated stop distance:
 * the smallest x whose bound on P(stop > x) is at most target_fraction
 * (1 - c). Levels with a target of at least BC_MC_DERIVE_PLAIN_MIN_P are
 * estimated from plain samples (Clopper-Pearson bound), the others by
 * importance sampling (the cross-entropy proposal of the check, found per
 * speed band at the band's highest speed toward the target quantile;
 * normal bound p + z se). The bands double: up to BC_MC_DERIVE_BAND0_KMH,
 * to twice that, four times, ... (the failure directions of slow stops,
 * where the build-up weighs more, differ from those of fast ones). No tail
 * extrapolation: a level whose bound rests on fewer than
 * BC_MC_IS_MIN_HITS stops or an effective number below BC_MC_IS_MIN_ESS
 * even with the retries below fails (-ERANGE). */
#define BC_MC_DERIVE_MAX_SPEEDS 101
#define BC_MC_DERIVE_PLAIN_MIN_P 0.01
#define BC_MC_DERIVE_BAND0_KMH 10.0
#define BC_MC_DERIVE_V_MIN_KMH 10.0
/* A band whose bound fails the BC_MC_IS_MIN_* criteria is sampled again
 * with twice the trains, up to this many times. */
#define BC_MC_DERIVE_RETRIES 2
/* A band that still fails is cut at a slower failing speed, or, failing at
 * the speed of its proposal, derived again with a cross-entropy pilot this
 * many times larger, up to BC_MC_DERIVE_PILOT_BOOSTS times (new streams
 * each; docs/margins.md). */
#define BC_MC_DERIVE_PILOT_BOOST 4
#define BC_MC_DERIVE_PILOT_BOOSTS 2

typedef struct bc_mc_derive_params {
    double v_max_mps;        /* 0 < v <= 500 km/h: the model's speed range */
    unsigned levels;         /* bit i: derive level i; 0 (default): all ten */
    long n_plain;            /* trains of the plain levels, 1000..10^7 (default 2000) */
    long n_importance;       /* final trains per band and level, 500..10^7 (default 2000) */
    long pilot_runs;         /* per cross-entropy stage, 100..10^6 (default 1000) */
    double target_fraction;  /* design exceedance / (1 - c), 0.01..1 (default 0.5) */
    double bound_confidence; /* 0.5..0.9999 (default 0.95) */
    uint64_t seed;           /* derivation streams (default 1), distinct from
                                those of a check or run with the same seed */
} bc_mc_derive_params;

void bc_mc_derive_params_default(bc_mc_derive_params *ret);

typedef struct bc_mc_derive_level {
    int derived;               /* 1: fitted here; 0: not requested (friction-only Kdry kept,
                                  made non-increasing in the level) */
    bc_mc_check_method method; /* plain or importance */
    double target_p;           /* target_fraction (1 - c) */
    long n_trains;             /* simulated trains (most of a band for importance) */
    long min_hits;             /* over the speeds: stops beyond U_c */
    double min_ess;            /* over the speeds: their effective number */
    int ce_stages;             /* most cross-entropy stages of a band */
    int binding_speed;         /* index of the speed with the least margin model - U */
    int failure_strata;        /* importance level with brake failures: strata (failed
                                  units per failure class) sampled (0: not stratified) */
    double failure_rest_p;     /* their share counted as exceeded: strata below
                                  BC_MC_FAILURE_STRATUM_MIN target_p, and those allowed
                                  to exceed wholly */
} bc_mc_derive_level;

typedef struct bc_mc_derivation {
    int n_speeds;
    double v0_mps[BC_MC_DERIVE_MAX_SPEEDS];
    double bound_m[BC_GAMMA_LEVELS][BC_MC_DERIVE_MAX_SPEEDS];    /* U_c(v0) (derived levels) */
    double model_m[BC_GAMMA_LEVELS][BC_MC_DERIVE_MAX_SPEEDS];    /* the final model's distance */
    double friction_m[BC_GAMMA_LEVELS][BC_MC_DERIVE_MAX_SPEEDS]; /* bc_gamma_physics_derive's */
    bc_mc_derive_level level[BC_GAMMA_LEVELS];
    /* -ERANGE / -EDOM: the level and speed index whose bound failed, its
     * stops beyond and their effective number (-1 on success) */
    int failed_level, failed_speed;
    int failed_stratum;      /* with brake failures: the failed units of the failing
                                stratum (-1: none) */
    double failed_stratum_p; /* that stratum's probability */
    long failed_hits;
    double failed_ess;
} bc_mc_derivation;

/* Derive the gamma models of train t as above, with p's sources,
 * correlation, dt and threads (p->mode emergency; v0_mps, n_runs and seed
 * are not used). *ret_model: bc_gamma_physics_derive's model with the
 * derived Kdry_rst (kdry_extrapolated false there); *ret_info (may be
 * NULL) the speeds, bounds and diagnostics (also written on -ERANGE and
 * -EDOM: failed_*). Deterministic for any thread
 * count. Returns 0, -EINVAL, -ENOTSUP, -ENOMEM, -EAGAIN,
 * bc_gamma_physics_derive's or a stop's error, -EDOM (a bound is
 * infinite: stops without end within 600 s beyond the level, e.g. a
 * stratum of brake failures that leaves no brake force, failed_stratum),
 * -E2BIG (brake failures too probable to stratify: more than 512 strata,
 * or the strata too rare to sample fill the level's target), -ERANGE (too few
 * stops beyond a bound; more trains needed). Cost: for each level about
 * log2(v_max / 10 km/h) + 1 bands of n_importance + stages pilot_runs
 * trains, each simulated from the band's speeds. */
int bc_mc_derive_gamma(const bc_train *t, const bc_mc_params *p, const bc_mc_derive_params *dp,
                       bc_gamma_physics *ret_model, bc_mc_derivation *ret_info);

/* The model a train's onboard uses (bcurve curves --train, brakecurved):
 * bc_mc_derive_gamma with the default sources (bc_mc_params_default), on
 * [0, v_max], at level index `level` only (the others keep the friction
 * derivation, docs/margins.md), n_threads threads. Returns as
 * bc_mc_derive_gamma, and -ENODATA for a train without friction
 * statistics (no law with intervals or a "cv"): its curve would state no
 * friction margin at all. */
int bc_mc_deployed_model(const bc_train *t, double v_max_mps, int level, int n_threads,
                         bc_gamma_physics *ret_model, bc_mc_derivation *ret_info);

/* A sentence naming why bc_mc_derive_gamma (or bc_mc_deployed_model) of
 * train t with brake failure probability pf failed with rc; for -EDOM
 * with brake failures, failed_stratum (>= 0) and failed_stratum_p are the
 * failed units and the probability of the stratum behind it
 * (bc_mc_derivation's fields; -1: another cause). Written into buf (n
 * bytes), returned. */
const char *bc_mc_derive_strerror(int rc, const bc_train *t, double pf, int failed_stratum,
                                  double failed_stratum_p, char *buf, size_t n);

/* The check of the deployed model over the train's speed range: the model
 * of bc_mc_deployed_model for v_max = cp->curve_v_max_mps (0: the train's
 * max_speed_mps) at cp->level (with cp->derive_as_checked: of
 * bc_mc_derive_gamma with p's sources, the level alone, default derivation
 * parameters), checked by bc_mc_check_curve (p's sources,
 * seed, runs, threads; the model's distance as curve_m) from each speed:
 * v0[0..n-1] (each in (0, v_max]), or with n = 0 every 5 km/h from
 * BC_MC_DERIVE_V_MIN_KMH to v_max and v_max. */
typedef struct bc_mc_check_sweep {
    double v_max_mps;
    int n_speeds;
    double v0_mps[BC_MC_DERIVE_MAX_SPEEDS];
    bc_mc_check check[BC_MC_DERIVE_MAX_SPEEDS];
    int worst;                      /* the speed whose bound is the largest share of 1 - c */
    int holds;                      /* the check holds at every speed */
    bc_mc_derive_level derivation;  /* of the level checked */
    int derive_failed_stratum;      /* -EDOM of the derivation with brake failures: the
                                       number of failed units whose stops have no bound
                                       (-1: another cause); written on -EDOM too */
    double derive_failed_stratum_p; /* that stratum's probability */
} bc_mc_check_sweep;

/* Returns 0, -EINVAL (no v_max, a speed outside (0, v_max], more than
 * BC_MC_DERIVE_MAX_SPEEDS), bc_mc_deployed_model's or a check's error. */
int bc_mc_check_model(const bc_train *t, const bc_mc_params *p, const bc_mc_check_params *cp,
                      const double *v0_mps, int n, bc_mc_check_sweep *ret);

#endif
