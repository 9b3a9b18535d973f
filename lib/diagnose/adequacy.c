/* Adequacy of the final model (diagnose.h, step 6): are the whitened
 * innovations of the final fit white, as its AR(1) noise model says? The
 * Ljung-Box portmanteau statistic over the first BC_DG_LB_LAGS lags of each
 * run's innovations,
 *   Q = n (n + 2) sum_k rho_k^2 / (n - k),
 * is chi-square with (lags - 1) degrees of freedom when they are (one AR
 * coefficient estimated); the runs' statistics and degrees of freedom add
 * up to the overall test. */
#include "diagnose/dg_internal.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>

/* Regularised upper incomplete gamma Q(a, x) (series below a + 1, Lentz
 * continued fraction above; relative accuracy about 1e-12). */
double bc__dg_gamma_q(double a, double x)
{
    if (!(a > 0.0) || !(x >= 0.0))
        return NAN;
    if (x == 0.0)
        return 1.0;
    double lg = lgamma(a);
    if (x < a + 1.0) {
        double ap = a, sum = 1.0 / a, del = sum;
        for (int n = 0; n < 1000; n++) {
            ap += 1.0;
            del *= x / ap;
            sum += del;
            if (fabs(del) < fabs(sum) * 1e-15)
                break;
        }
        return 1.0 - sum * exp(-x + a * log(x) - lg);
    }
    const double tiny = 1e-300;
    double b = x + 1.0 - a, c = 1.0 / tiny, d = 1.0 / b, h = d;
    for (int i = 1; i < 1000; i++) {
        double an = -i * (i - a);
        b += 2.0;
        d = an * d + b;
        if (fabs(d) < tiny)
            d = tiny;
        c = b + an / c;
        if (fabs(c) < tiny)
            c = tiny;
        d = 1.0 / d;
        double del = d * c;
        h *= del;
        if (fabs(del - 1.0) < 1e-15)
            break;
    }
    return exp(-x + a * log(x) - lg) * h;
}

/* Ljung-Box over e[0..n) with skip[k] set for samples not measured (their
 * lag products are left out). Returns the statistic, *ret_dof and the
 * number of samples used, or NAN with fewer than 5 samples per lag. */
static double ljung_box(const double *e, const unsigned char *skip, size_t n, int *ret_dof,
                        size_t *ret_n)
{
    size_t used = 0;
    double s0 = 0.0;
    for (size_t k = 0; k < n; k++) {
        if (!skip[k]) {
            s0 += e[k] * e[k];
            used++;
        }
    }
    *ret_n = used;
    int lags = BC_DG_LB_LAGS;
    if (used < 5u * (size_t)lags || !(s0 > 0.0))
        return NAN;
    double q = 0.0;
    for (int lag = 1; lag <= lags; lag++) {
        double s = 0.0;
        for (size_t k = (size_t)lag; k < n; k++)
            if (!skip[k] && !skip[k - (size_t)lag])
                s += e[k] * e[k - (size_t)lag];
        double rho = s / s0;
        q += rho * rho / (double)(used - (size_t)lag);
    }
    *ret_dof = lags - 1;
    return (double)used * ((double)used + 2.0) * q;
}

int bc__dg_adequacy(bc__dg_ctx *c, const double *theta, const bc_dg_fit *fit, bc_dg_result *res)
{
    double *r = malloc((c->m ? c->m : 1) * sizeof *r);
    size_t maxn = 1;
    for (int i = 0; i < c->n_runs; i++)
        maxn = c->runs[i].n > maxn ? c->runs[i].n : maxn;
    unsigned char *skip = malloc(maxn);
    if (!r || !skip) {
        free(r);
        free(skip);
        return -ENOMEM;
    }
    int rc = bc__dg_whitened(c, theta, r);
    double q_all = 0.0;
    int dof_all = 0;
    for (int i = 0; i < c->n_runs && rc == 0; i++) {
        const bc_dg_run *run = &c->runs[i];
        bc_dg_adequacy *a = &res->adequacy_run[i];
        a->statistic = a->p_value = NAN;
        if (run->n == 0)
            continue;
        double q = 0.0;
        int dof = 0;
        for (int slot = 0; slot < (run->has_p_bc ? 2 : 1); slot++) {
            const double *meas = slot ? run->p_bc_bar : run->v_mps;
            int qn = slot ? BC_DG_Q_PRESSURE : BC_DG_Q_SPEED;
            for (size_t k = 0; k < run->n; k++)
                skip[k] = (unsigned char)(isnan(meas[k]) != 0);
            int d = 0;
            size_t used = 0;
            double qs = ljung_box(r + c->off[i] + (slot ? run->n : 0), skip, run->n, &d, &used);
            /* innovations at the floor of the noise model: the residuals are
             * below what the sensor resolves, nothing is left to test */
            if (isnan(qs) || fit->noise[qn].sigma <= bc__dg_sigma_floor(qn) * (1.0 + 1e-9))
                continue;
            q += qs;
            dof += d;
        }
        if (dof == 0)
            continue;
        a->tested = 1;
        a->statistic = q;
        a->dof = dof;
        a->p_value = bc__dg_gamma_q(0.5 * dof, 0.5 * q);
        q_all += q;
        dof_all += dof;
    }
    bc_dg_adequacy *o = &res->adequacy;
    o->statistic = o->p_value = NAN;
    if (rc == 0 && dof_all > 0) {
        o->tested = 1;
        o->statistic = q_all;
        o->dof = dof_all;
        o->p_value = bc__dg_gamma_q(0.5 * dof_all, 0.5 * q_all);
    }
    free(r);
    free(skip);
    return rc;
}
