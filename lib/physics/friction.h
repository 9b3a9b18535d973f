/* Shoe / pad friction (docs/model.md section 4).
 *
 * Three kinds of law:
 *  - cast iron, Karwatzki type: mu = s * k1 (1 + k2 v)/(1 + k3 v) * (1 + k4 p)/(1 + k5 p),
 *    v in m/s, p the cylinder pressure in bar; instantaneous (evaluated at the
 *    current speed and pressure);
 *  - linear regression mu = b0 + b1 v fitted on dynamometer points, with
 *    confidence (CI) and prediction (PI) intervals at any confidence level;
 *  - piecewise-linear interval table in speed (published PI/CI/mean rows).
 * Regression and table laws are either instantaneous or "mean by initial
 * speed" (UIC 541-4 mean friction mu_m(v0), constant through one stop).
 *
 * Every friction value is a speed factor times a pressure factor, so that the
 * integrator can precompute the pressure part once per stop plan: only the
 * cast-iron law has a pressure factor different from 1. */
#ifndef BC_PHYSICS_FRICTION_H
#define BC_PHYSICS_FRICTION_H

#include <stddef.h>

typedef enum {
    BC_FRICTION_CAST_IRON = 0,
    BC_FRICTION_REGRESSION,
    BC_FRICTION_TABLE,
    BC_FRICTION_CONSTANT,
} bc_friction_kind;

/* Which speed a law is indexed by. */
typedef enum {
    BC_MU_INSTANTANEOUS = 0,     /* the current speed */
    BC_MU_MEAN_BY_INITIAL_SPEED, /* the speed at the brake command, UIC 541-4 mu_m */
} bc_mu_basis;

/* Which value of a statistical law to use. */
typedef enum {
    BC_FRICTION_MEAN = 0,
    BC_FRICTION_CI_LOW,
    BC_FRICTION_CI_HIGH,
    BC_FRICTION_PI_LOW,
    BC_FRICTION_PI_HIGH,
    BC_FRICTION_BOUNDS
} bc_friction_bound;

/* Names used in files and on the command line: "mean", "ci-low", "ci-high",
 * "pi-low", "pi-high". Returns 0 or -EINVAL. */
int bc_friction_bound_from_name(const char *name, bc_friction_bound *ret);
const char *bc_friction_bound_name(bc_friction_bound b);

/* Cast-iron law coefficients; bc_cast_iron_default() gives the ADE 19
 * identification (k1 0.6, k2 0.01, k3 0.05, k4 0.048, k5 0.156). */
typedef struct bc_cast_iron {
    double k1, k2_s_per_m, k3_s_per_m, k4_per_bar, k5_per_bar;
} bc_cast_iron;

bc_cast_iron bc_cast_iron_default(void);
/* (1 + k2 v)/(1 + k3 v) with v >= 0 in m/s. */
double bc_cast_iron_speed_factor(const bc_cast_iron *c, double v_mps);
/* (1 + k4 p)/(1 + k5 p) with p >= 0 in bar. */
double bc_cast_iron_pressure_factor(const bc_cast_iron *c, double p_bar);

/* Least-squares line mu = b0 + b1 v through n >= 3 dynamometer points,
 * with what the intervals need. */
typedef struct bc_friction_fit {
    double b0;         /* intercept [-] */
    double b1_s_per_m; /* slope per m/s */
    double s;          /* residual standard error, sqrt(SSE/(n-2)) */
    double v_mean_mps; /* mean of the fitted speeds */
    double sxx_m2ps2;  /* sum (v_i - v_mean)^2 */
    int n;             /* number of points */
} bc_friction_fit;

/* Fit the regression. Returns 0, -EINVAL for n < 3, a non-finite value or all
 * speeds equal (Sxx = 0). ret untouched on failure. */
int bc_friction_fit_points(const double *v_mps, const double *mu, size_t n, bc_friction_fit *ret);

/* Mean, CI or PI bound of the fit at speed v, two-sided at the given
 * confidence (0 < c < 1, for instance 0.95 gives t_{0.975, n-2}):
 *   CI = mu_hat +- t s sqrt(1/n + (v - vbar)^2/Sxx)
 *   PI = mu_hat +- t s sqrt(1 + 1/n + (v - vbar)^2/Sxx)
 * Returns 0 or -EDOM for a confidence outside (0, 1). */
int bc_friction_fit_eval(const bc_friction_fit *fit, double v_mps, bc_friction_bound bound,
                         double confidence, double *ret_mu);

#define BC_FRICTION_TABLE_MAX_ROWS 16

/* Published interval table: rows at increasing speeds, for each row the five
 * values pi-low, ci-low, mean, ci-high, pi-high (index = bc_friction_bound
 * order: mean, ci-low, ci-high, pi-low, pi-high). Linear interpolation in
 * speed; outside the tabulated range the value of the nearest end row is
 * held (no extrapolation beyond the tested speeds).
 * `confidence` is the level the table's intervals were published at.
 * If `dof` > 0 (the regression's n - 2), the intervals are rescaled exactly
 * to another confidence c: half-width * t_{(1+c)/2,dof} / t_{(1+c0)/2,dof}.
 * With dof = 0 only the table's own confidence can be asked for. */
typedef struct bc_friction_table {
    int n_rows;
    double v_mps[BC_FRICTION_TABLE_MAX_ROWS];
    double mu[BC_FRICTION_BOUNDS][BC_FRICTION_TABLE_MAX_ROWS];
    double confidence;
    int dof;
} bc_friction_table;

/* Returns 0, -EDOM for a confidence that cannot be served (see above),
 * -EINVAL for an empty table. */
int bc_friction_table_eval(const bc_friction_table *t, double v_mps, bc_friction_bound bound,
                           double confidence, double *ret_mu);

/* One friction law as a train file describes it. */
typedef struct bc_friction_law {
    bc_friction_kind kind;
    bc_mu_basis basis; /* cast iron is always instantaneous */
    double scale;      /* multiplies every value (s_mu of docs/model.md) */
    double cv;         /* laws without intervals: relative standard deviation of
                          one vehicle's friction (train file "cv"); 0: none */
    union {
        bc_cast_iron cast_iron;
        bc_friction_fit fit;
        bc_friction_table table;
        double constant_mu;
    } u;
} bc_friction_law;

/* True if the law has statistical bounds (regression, table). */
int bc_friction_law_has_intervals(const bc_friction_law *law);

/* Speed part of the friction: mu(v) / pressure_factor(p), including the
 * scale. For MEAN_BY_INITIAL_SPEED laws v is the initial speed of the stop.
 * Returns 0, -EDOM (bound or confidence not available for this law). */
int bc_friction_law_speed_factor(const bc_friction_law *law, double v_mps, bc_friction_bound bound,
                                 double confidence, double *ret);

/* Pressure part: (1 + k4 p)/(1 + k5 p) for cast iron, 1 otherwise. */
double bc_friction_law_pressure_factor(const bc_friction_law *law, double p_bar);

/* Full value mu(v, p) = speed factor * pressure factor. */
int bc_friction_law_mu(const bc_friction_law *law, double v_mps, double p_bar,
                       bc_friction_bound bound, double confidence, double *ret_mu);

#endif
