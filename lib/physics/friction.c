/* Shoe / pad friction laws (docs/model.md section 4; design note docs/friction.md).
 * Pure functions: no state, no allocation. */
#include "physics/friction.h"

#include <errno.h>
#include <limits.h>
#include <math.h>
#include <string.h>

#include "stats/student_t.h"

/* Two confidences closer than this are the same level (a table's own). */
#define CONFIDENCE_EQ_TOL 1e-12

static const char *const bound_names[BC_FRICTION_BOUNDS] = {
    [BC_FRICTION_MEAN] = "mean",       [BC_FRICTION_CI_LOW] = "ci-low",
    [BC_FRICTION_CI_HIGH] = "ci-high", [BC_FRICTION_PI_LOW] = "pi-low",
    [BC_FRICTION_PI_HIGH] = "pi-high",
};

static int bound_valid(bc_friction_bound b)
{
    return (unsigned)b < (unsigned)BC_FRICTION_BOUNDS;
}

static int bound_is_low(bc_friction_bound b)
{
    return b == BC_FRICTION_CI_LOW || b == BC_FRICTION_PI_LOW;
}

static int confidence_valid(double c)
{
    return c > 0.0 && c < 1.0;
}

/* Speeds below 0 are clamped to standstill; NaN stays NaN. */
static double clamp_speed(double v_mps)
{
    return v_mps < 0.0 ? 0.0 : v_mps;
}

int bc_friction_bound_from_name(const char *name, bc_friction_bound *ret)
{
    if (!name || !ret)
        return -EINVAL;
    for (int b = 0; b < BC_FRICTION_BOUNDS; b++) {
        if (strcmp(name, bound_names[b]) == 0) {
            *ret = (bc_friction_bound)b;
            return 0;
        }
    }
    return -EINVAL;
}

const char *bc_friction_bound_name(bc_friction_bound b)
{
    return bound_valid(b) ? bound_names[b] : NULL;
}

/* ADE 19 railcar identification (docs/model.md section 4). */
bc_cast_iron bc_cast_iron_default(void)
{
    return (bc_cast_iron){
        .k1 = 0.6,
        .k2_s_per_m = 0.01,
        .k3_s_per_m = 0.05,
        .k4_per_bar = 0.048,
        .k5_per_bar = 0.156,
    };
}

double bc_cast_iron_speed_factor(const bc_cast_iron *c, double v_mps)
{
    const double v = clamp_speed(v_mps);
    return (1.0 + c->k2_s_per_m * v) / (1.0 + c->k3_s_per_m * v);
}

double bc_cast_iron_pressure_factor(const bc_cast_iron *c, double p_bar)
{
    const double p = p_bar < 0.0 ? 0.0 : p_bar;
    return (1.0 + c->k4_per_bar * p) / (1.0 + c->k5_per_bar * p);
}

/* Ordinary least squares with centred sums (two passes), so that speeds far
 * from 0 do not cancel in Sxx; residuals are summed directly rather than as
 * Syy - b1 Sxy, which could go negative by rounding for a near-exact line. */
int bc_friction_fit_points(const double *v_mps, const double *mu, size_t n, bc_friction_fit *ret)
{
    if (!v_mps || !mu || !ret || n < 3 || n > (size_t)INT_MAX)
        return -EINVAL;
    int all_equal = 1;
    double sum_v = 0.0, sum_mu = 0.0;
    for (size_t i = 0; i < n; i++) {
        if (!isfinite(v_mps[i]) || !isfinite(mu[i]))
            return -EINVAL;
        if (v_mps[i] != v_mps[0])
            all_equal = 0;
        sum_v += v_mps[i];
        sum_mu += mu[i];
    }
    if (all_equal)
        return -EINVAL;
    const double dn = (double)n;
    const double v_mean = sum_v / dn;
    const double mu_mean = sum_mu / dn;
    double sxx = 0.0, sxy = 0.0;
    for (size_t i = 0; i < n; i++) {
        const double dv = v_mps[i] - v_mean;
        sxx += dv * dv;
        sxy += dv * (mu[i] - mu_mean);
    }
    if (!(sxx > 0.0) || !isfinite(sxx) || !isfinite(sxy))
        return -EINVAL;
    const double b1 = sxy / sxx;
    double sse = 0.0;
    for (size_t i = 0; i < n; i++) {
        const double r = (mu[i] - mu_mean) - b1 * (v_mps[i] - v_mean);
        sse += r * r;
    }
    *ret = (bc_friction_fit){
        .b0 = mu_mean - b1 * v_mean,
        .b1_s_per_m = b1,
        .s = sqrt(sse / (dn - 2.0)),
        .v_mean_mps = v_mean,
        .sxx_m2ps2 = sxx,
        .n = (int)n,
    };
    return 0;
}

/* Two-sided interval quantile t_{(1+c)/2, dof}; 0.5 + 0.5 c is exact for the
 * usual levels and avoids forming 1 + c. */
static int interval_quantile(double confidence, double dof, double *ret_t)
{
    return bc_student_t_quantile(0.5 + 0.5 * confidence, dof, ret_t);
}

/* docs/model.md section 4: confidence interval of the mean line and prediction
 * interval of one new observation, for an ordinary least-squares line. */
int bc_friction_fit_eval(const bc_friction_fit *fit, double v_mps, bc_friction_bound bound,
                         double confidence, double *ret_mu)
{
    if (!fit || !ret_mu || !bound_valid(bound) || isnan(v_mps) || fit->n < 3 ||
        !(fit->sxx_m2ps2 > 0.0) || !(fit->s >= 0.0))
        return -EINVAL;
    if (!confidence_valid(confidence))
        return -EDOM;
    const double v = clamp_speed(v_mps);
    const double mean = fit->b0 + fit->b1_s_per_m * v;
    if (bound == BC_FRICTION_MEAN) {
        *ret_mu = mean;
        return 0;
    }
    double t;
    const int r = interval_quantile(confidence, (double)(fit->n - 2), &t);
    if (r < 0)
        return r;
    const double dv = v - fit->v_mean_mps;
    double lev = 1.0 / (double)fit->n + dv * dv / fit->sxx_m2ps2;
    if (bound == BC_FRICTION_PI_LOW || bound == BC_FRICTION_PI_HIGH)
        lev += 1.0;
    const double hw = t * fit->s * sqrt(lev);
    *ret_mu = bound_is_low(bound) ? mean - hw : mean + hw;
    return 0;
}

/* Value of one column at speed v: linear between rows, the end rows held
 * outside [v_0, v_last]. Rows must be at strictly increasing speeds. */
static double table_column(const bc_friction_table *t, bc_friction_bound b, double v)
{
    const int last = t->n_rows - 1;
    if (v <= t->v_mps[0])
        return t->mu[b][0];
    if (v >= t->v_mps[last])
        return t->mu[b][last];
    int i = 0;
    while (v >= t->v_mps[i + 1])
        i++;
    const double w = (v - t->v_mps[i]) / (t->v_mps[i + 1] - t->v_mps[i]);
    return t->mu[b][i] + w * (t->mu[b][i + 1] - t->mu[b][i]);
}

int bc_friction_table_eval(const bc_friction_table *t, double v_mps, bc_friction_bound bound,
                           double confidence, double *ret_mu)
{
    if (!t || !ret_mu || !bound_valid(bound) || isnan(v_mps) || t->n_rows < 1 ||
        t->n_rows > BC_FRICTION_TABLE_MAX_ROWS)
        return -EINVAL;
    for (int i = 0; i + 1 < t->n_rows; i++)
        if (!(t->v_mps[i + 1] > t->v_mps[i]))
            return -EINVAL;
    if (!confidence_valid(confidence))
        return -EDOM;
    const int same_level = fabs(confidence - t->confidence) <= CONFIDENCE_EQ_TOL;
    const int rescale = bound != BC_FRICTION_MEAN && !same_level;
    double ratio = 1.0;
    if (rescale) {
        if (t->dof <= 0)
            return -EDOM;
        if (!confidence_valid(t->confidence))
            return -EINVAL;
        /* The half-width is t_{(1+c)/2,dof} times a factor that does not
         * depend on the level, so the ratio of quantiles rescales it
         * exactly (docs/friction.md). */
        double t_new = 0.0, t_pub = 0.0;
        int r = interval_quantile(confidence, (double)t->dof, &t_new);
        if (r < 0)
            return r;
        r = interval_quantile(t->confidence, (double)t->dof, &t_pub);
        if (r < 0)
            return r;
        ratio = t_new / t_pub;
    }
    const double v = clamp_speed(v_mps);
    const double value = table_column(t, bound, v);
    if (!rescale) {
        *ret_mu = value;
        return 0;
    }
    const double mean = table_column(t, BC_FRICTION_MEAN, v);
    *ret_mu = mean + (value - mean) * ratio;
    return 0;
}

int bc_friction_law_has_intervals(const bc_friction_law *law)
{
    return law && (law->kind == BC_FRICTION_REGRESSION || law->kind == BC_FRICTION_TABLE);
}

int bc_friction_law_speed_factor(const bc_friction_law *law, double v_mps, bc_friction_bound bound,
                                 double confidence, double *ret)
{
    if (!law || !ret || !bound_valid(bound))
        return -EINVAL;
    double value;
    int r = 0;
    switch (law->kind) {
    case BC_FRICTION_CAST_IRON:
        if (bound != BC_FRICTION_MEAN)
            return -EDOM;
        value = law->u.cast_iron.k1 * bc_cast_iron_speed_factor(&law->u.cast_iron, v_mps);
        break;
    case BC_FRICTION_CONSTANT:
        if (bound != BC_FRICTION_MEAN)
            return -EDOM;
        value = law->u.constant_mu;
        break;
    case BC_FRICTION_REGRESSION:
        r = bc_friction_fit_eval(&law->u.fit, v_mps, bound, confidence, &value);
        break;
    case BC_FRICTION_TABLE:
        r = bc_friction_table_eval(&law->u.table, v_mps, bound, confidence, &value);
        break;
    default:
        return -EINVAL;
    }
    if (r < 0)
        return r;
    *ret = law->scale * value;
    return 0;
}

double bc_friction_law_pressure_factor(const bc_friction_law *law, double p_bar)
{
    if (!law)
        return NAN;
    if (law->kind == BC_FRICTION_CAST_IRON)
        return bc_cast_iron_pressure_factor(&law->u.cast_iron, p_bar);
    return 1.0;
}

int bc_friction_law_mu(const bc_friction_law *law, double v_mps, double p_bar,
                       bc_friction_bound bound, double confidence, double *ret_mu)
{
    if (!ret_mu)
        return -EINVAL;
    double speed;
    const int r = bc_friction_law_speed_factor(law, v_mps, bound, confidence, &speed);
    if (r < 0)
        return r;
    *ret_mu = speed * bc_friction_law_pressure_factor(law, p_bar);
    return 0;
}
