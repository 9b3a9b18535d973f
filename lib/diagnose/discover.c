/* Discovery of an effect outside the library (diagnose.h, step 7): when
 * the final model leaves structure, the deceleration residual is regressed
 * on each candidate driver with a penalised piecewise-linear function of
 * one driver at a time, scored by the same criterion (BIC), and the best
 * shape is named; with the speed as driver it becomes the generic term
 * friction_speed_shape of the model and the gap after it is reported.
 *
 * The residual is taken over bins of BIN_S of the braked phase of each run
 * (from the command to 1 m/s): the measured and simulated decelerations
 * are the least-squares slopes of the speed in the bin (the bins are then
 * nearly independent under the speed noise). The model is
 *   r_b = B_b d(x_b) + eps,  d(x) = sum_k c_k h_k(x),
 * B_b the final model's brake deceleration in the bin (its deceleration
 * less the coasting one), h_k the hat functions of K knots equally spaced
 * over the driver's range, so that d is the relative deviation of the
 * brake force from the model, as a function of the driver. The
 * coefficients are the ridge solution with a penalty LAMBDA on the second
 * differences (which only steadies a shape the bins barely determine);
 * -2 ln L = n ln(RSS / n) and k = K. */
#include "diagnose/dg_internal.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define BIN_S 1.0
#define MIN_BIN_SAMPLES 4
#define V_MIN_MPS 1.0
#define B_MIN_MPS2 0.05
#define LAMBDA 1e-3
#define MAX_BINS 4096

typedef struct bin {
    double r, b, x[BC_DG_N_DRIVERS];
} bin;

const char *bc_dg_driver_name(int driver)
{
    static const char *const n[] = {"speed", "cylinder_pressure", "dissipated_energy",
                                    "time_since_command"};
    return driver >= 0 && driver < BC_DG_N_DRIVERS ? n[driver] : "?";
}

const char *bc_dg_driver_unit(int driver)
{
    static const char *const u[] = {"km/h", "bar", "J/kg", "s"};
    return driver >= 0 && driver < BC_DG_N_DRIVERS ? u[driver] : "";
}

/* Least-squares slope of y over t[a..b) (NaN samples left out). */
static double slope(const double *t, const double *y, size_t a, size_t b, int *ret_n)
{
    double st = 0, sy = 0, stt = 0, sty = 0;
    int n = 0;
    for (size_t k = a; k < b; k++) {
        if (isnan(y[k]))
            continue;
        st += t[k];
        sy += y[k];
        stt += t[k] * t[k];
        sty += t[k] * y[k];
        n++;
    }
    *ret_n = n;
    double den = n * stt - st * st;
    return n >= 2 && den > 0 ? (n * sty - st * sy) / den : NAN;
}

/* The bins of every run (sim: the final model's simulation of each run). */
static int make_bins(const bc_train *t, const bc_dg_run *runs, int n_runs, const bc_dg_sim *sim,
                     bin *out, int *ret_n)
{
    int n = 0;
    for (int i = 0; i < n_runs; i++) {
        const bc_dg_run *r = &runs[i];
        size_t k = r->n_coast;
        while (k < r->n) {
            size_t e = k;
            while (e < r->n && r->t_s[e] < r->t_s[k] + BIN_S)
                e++;
            if (e >= r->n)
                break;
            int nm, ns;
            double am = -slope(r->t_s, r->v_mps, k, e, &nm);
            double as = -slope(r->t_s, sim[i].v_mps, k, e, &ns);
            double vm = 0, pm = 0, tm = 0, vs = 0;
            int cnt = 0, cp = 0;
            for (size_t j = k; j < e; j++) {
                if (isnan(r->v_mps[j]))
                    continue;
                vm += r->v_mps[j];
                vs += sim[i].v_mps[j];
                tm += r->t_s[j];
                double p = r->has_p_bc ? r->p_bc_bar[j] : sim[i].p_bc_bar[j];
                if (!isnan(p)) {
                    pm += p;
                    cp++;
                }
                cnt++;
            }
            k = e;
            if (nm < MIN_BIN_SAMPLES || cnt == 0 || !isfinite(am) || !isfinite(as))
                continue;
            vm /= cnt;
            vs /= cnt;
            if (vm < V_MIN_MPS || vs < V_MIN_MPS)
                continue;
            double b = as + bc_dg_coast_accel_mps2(t, vs); /* brake part (coast accel < 0) */
            if (b < B_MIN_MPS2 || n >= MAX_BINS)
                continue;
            bin *o = &out[n++];
            o->r = am - as;
            o->b = b;
            o->x[BC_DG_DRIVER_SPEED] = vm * 3.6;
            o->x[BC_DG_DRIVER_PRESSURE] = cp ? pm / cp : 0.0;
            o->x[BC_DG_DRIVER_ENERGY] = fmax(0.5 * (r->v0_mps * r->v0_mps - vm * vm), 0.0);
            o->x[BC_DG_DRIVER_TIME] = tm / cnt;
        }
    }
    *ret_n = n;
    return 0;
}

/* Hat function k of K knots x0 + k h at x. */
static double hat(int k, int K, double x0, double h, double x)
{
    if (K == 1)
        return 1.0;
    double u = (x - x0) / h;
    if (u < 0.0)
        u = 0.0;
    if (u > K - 1)
        u = K - 1;
    double d = fabs(u - k);
    return d < 1.0 ? 1.0 - d : 0.0;
}

/* Fit K knots of driver q: coefficients c, their covariance diagonal, RSS. */
static int fit_shape(const bin *bins, int n, int q, int K, double x0, double h, double *c,
                     double *var, double *ret_rss)
{
    double a[BC_DG_DISC_MAX_KNOTS * BC_DG_DISC_MAX_KNOTS], rhs[BC_DG_DISC_MAX_KNOTS];
    memset(a, 0, sizeof a);
    memset(rhs, 0, sizeof rhs);
    double scale = 0.0;
    for (int i = 0; i < n; i++) {
        double z[BC_DG_DISC_MAX_KNOTS];
        for (int k = 0; k < K; k++)
            z[k] = bins[i].b * hat(k, K, x0, h, bins[i].x[q]);
        for (int k = 0; k < K; k++) {
            rhs[k] += z[k] * bins[i].r;
            for (int l = 0; l < K; l++)
                a[k * K + l] += z[k] * z[l];
        }
        scale += bins[i].b * bins[i].b;
    }
    /* second-difference penalty, relative to the data's weight */
    for (int k = 1; k + 1 < K; k++) {
        const int idx[3] = {k - 1, k, k + 1};
        const double w[3] = {1.0, -2.0, 1.0};
        for (int u = 0; u < 3; u++)
            for (int v = 0; v < 3; v++)
                a[idx[u] * K + idx[v]] += LAMBDA * scale * w[u] * w[v];
    }
    double inv[BC_DG_DISC_MAX_KNOTS * BC_DG_DISC_MAX_KNOTS];
    for (int k = 0; k < K; k++) {
        double col[BC_DG_DISC_MAX_KNOTS * BC_DG_DISC_MAX_KNOTS], e[BC_DG_DISC_MAX_KNOTS];
        memcpy(col, a, sizeof(double) * (size_t)(K * K));
        for (int l = 0; l < K; l++)
            e[l] = l == k ? 1.0 : 0.0;
        if (bc_lm_cholesky_solve(col, e, K) < 0)
            return -EDOM;
        for (int l = 0; l < K; l++)
            inv[l * K + k] = e[l];
    }
    for (int k = 0; k < K; k++) {
        c[k] = 0.0;
        for (int l = 0; l < K; l++)
            c[k] += inv[k * K + l] * rhs[l];
    }
    double rss = 0.0;
    for (int i = 0; i < n; i++) {
        double f = 0.0;
        for (int k = 0; k < K; k++)
            f += c[k] * hat(k, K, x0, h, bins[i].x[q]);
        double e = bins[i].r - bins[i].b * f;
        rss += e * e;
    }
    double s2 = rss / (n > K ? n - K : 1);
    for (int k = 0; k < K; k++)
        var[k] = s2 * inv[k * K + k];
    *ret_rss = rss;
    return 0;
}

static void describe(bc_dg_discovery *d)
{
    static const char *const shape[] = {
        "a friction-speed shape (friction_speed_shape; or the adhesion, where it binds)",
        "a friction that depends on the cylinder pressure",
        "a friction that changes with the brake energy dissipated (fading)",
        "a brake force that changes with the time since the command (build-up)"};
    int lo = 0, hi = 0;
    for (int k = 1; k < d->n_knots; k++) {
        if (d->value[k] < d->value[lo])
            lo = k;
        if (d->value[k] > d->value[hi])
            hi = k;
    }
    const char *u = bc_dg_driver_unit(d->driver);
    snprintf(d->description, sizeof d->description,
             "the brake force is %.0f %% %s at %.3g %s and %.0f %% %s at %.3g %s than the "
             "model: %s",
             fabs(d->value[lo]) * 100.0, d->value[lo] < 0 ? "lower" : "higher", d->knot_x[lo], u,
             fabs(d->value[hi]) * 100.0, d->value[hi] < 0 ? "lower" : "higher", d->knot_x[hi], u,
             shape[d->driver]);
}

int bc__dg_discover(const bc_train *final_train, const bc_dg_run *runs, int n_runs,
                    const bc_dg_sim *sim, bc_dg_discovery *ret)
{
    memset(ret, 0, sizeof *ret);
    ret->driver = -1;
    bin *bins = malloc(MAX_BINS * sizeof *bins);
    if (!bins)
        return -ENOMEM;
    int n = 0;
    int rc = make_bins(final_train, runs, n_runs, sim, bins, &n);
    ret->n_bins = n;
    if (rc < 0 || n < 3 * BC_DG_DISC_MAX_KNOTS) {
        free(bins);
        return rc;
    }
    double rss0 = 0.0;
    for (int i = 0; i < n; i++)
        rss0 += bins[i].r * bins[i].r;
    double bic0 = n * log(rss0 / n);
    double best = bic0;
    for (int q = 0; q < BC_DG_N_DRIVERS; q++) {
        ret->bic_by_driver[q] = NAN;
        double lo = INFINITY, hi = -INFINITY;
        for (int i = 0; i < n; i++) {
            lo = fmin(lo, bins[i].x[q]);
            hi = fmax(hi, bins[i].x[q]);
        }
        if (!(hi > lo))
            continue;
        for (int K = 2; K <= BC_DG_DISC_MAX_KNOTS; K++) {
            double c[BC_DG_DISC_MAX_KNOTS], var[BC_DG_DISC_MAX_KNOTS], rss;
            double h = (hi - lo) / (K - 1);
            if (fit_shape(bins, n, q, K, lo, h, c, var, &rss) < 0 || !(rss > 0.0))
                continue;
            double bic = n * log(rss / n) + K * log((double)n);
            if (isnan(ret->bic_by_driver[q]) || bic - bic0 < ret->bic_by_driver[q])
                ret->bic_by_driver[q] = bic - bic0;
            if (bic < best) {
                best = bic;
                ret->driver = q;
                ret->n_knots = K;
                for (int k = 0; k < K; k++) {
                    ret->knot_x[k] = lo + k * h;
                    ret->value[k] = c[k];
                    double half = 1.96 * sqrt(fmax(var[k], 0.0));
                    ret->ci_lo[k] = c[k] - half;
                    ret->ci_hi[k] = c[k] + half;
                }
            }
        }
    }
    free(bins);
    ret->delta_bic = best - bic0;
    ret->found = ret->driver >= 0 && ret->delta_bic <= -BC_DG_DECISIVE_BIC;
    if (ret->found)
        describe(ret);
    return 0;
}

double bc__dg_discovery_at(const bc_dg_discovery *d, double x)
{
    if (d->n_knots < 2)
        return 0.0;
    double h = (d->knot_x[d->n_knots - 1] - d->knot_x[0]) / (d->n_knots - 1);
    double f = 0.0;
    for (int k = 0; k < d->n_knots; k++)
        f += d->value[k] * hat(k, d->n_knots, d->knot_x[0], h, x);
    return f;
}
