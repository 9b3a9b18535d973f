/* Student-t distribution for the friction regression intervals (docs/model.md
 * section 4). Everything here is a pure function of its arguments: the
 * log-gamma and log-beta functions are computed locally (no lgamma(), whose
 * glibc version writes the global signgam), so the module has no state and
 * gives the same bits on every libm that rounds log/exp/log1p the same way. */
#include "stats/student_t.h"

#include <errno.h>
#include <float.h>
#include <math.h>

/* 0.5 ln(2 pi). */
#define LN_SQRT_2PI 0.918938533204672741780329736406
/* sqrt(2). */
#define SQRT_2 1.41421356237309504880168872421
/* From this dof on the tail uses Hill's normal transformation. */
#define HILL_MIN_DOF 1e5
/* 1 - Euler's constant. */
#define ONE_MINUS_EULER_GAMMA 0.4227843350984671393934879
/* 1/sqrt(2 pi). */
#define INV_SQRT_2PI 0.398942280401432677939946059934

/* Lentz: tiny value replacing an exact zero denominator; relative stop. */
#define CF_TINY 1e-300
#define CF_EPS 1e-15
/* The continued fraction needs O(sqrt(max(a, b))) terms in the worst case
 * (Numerical Recipes 6.4): at most about 50 for the t tail below dof 1e5,
 * about 2500 for a = b = 1e8. The cap only bounds the loop. */
#define CF_MAX_ITER 100000

/* Stirling remainder lgamma(x) - ((x - 0.5) ln x - x + 0.5 ln 2 pi) for
 * x >= 10, from the asymptotic series sum B_2k / (2k (2k - 1) x^(2k-1))
 * (Abramowitz & Stegun 6.1.40). The first omitted term is below 4e-17 at
 * x = 10. */
static double lgamma_corr(double x)
{
    static const double c[] = {
        1.0 / 12.0,   -1.0 / 360.0,      1.0 / 1260.0, -1.0 / 1680.0,
        1.0 / 1188.0, -691.0 / 360360.0, 1.0 / 156.0,  -3617.0 / 122400.0,
    };
    const double r = 1.0 / x;
    const double r2 = r * r;
    double sum = 0.0;
    for (int k = (int)(sizeof c / sizeof c[0]) - 1; k >= 0; k--)
        sum = sum * r2 + c[k];
    return sum * r;
}

/* ln Gamma(1 + z) for -0.5 <= z <= 0.5 from
 *   ln Gamma(1 + z) = -ln(1 + z) + z (1 - gamma) + sum_k>=2 (-1)^k (zeta(k) - 1) z^k / k
 * (Abramowitz & Stegun 6.1.33 with the ln(1 + z) term split off, which makes
 * the series converge like 4^-k). Coefficients (-1)^k (zeta(k) - 1)/k for
 * k = 2..30 computed with mpmath at 40 digits; the first omitted term is
 * below 3e-20. */
static double lgamma1p_small(double z)
{
    static const double c[] = {
        3.22467033424113218236e-1,   -6.73523010531980951332e-2,  2.0580808427784547879e-2,
        -7.38555102867398526627e-3,  2.89051033074152328575e-3,   -1.19275391170326097711e-3,
        5.09669524743042422336e-4,   -2.23154758453579379761e-4,  9.94575127818085337146e-5,
        -4.49262367381331417002e-5,  2.05072127756706915532e-5,   -9.43948827526839590399e-6,
        4.37486678990748780418e-6,   -2.03921575380136623678e-6,  9.55141213040741983286e-7,
        -4.49246919876456604329e-7,  2.12071848055546658692e-7,   -1.00432248239680996087e-7,
        4.76981016936398056576e-8,   -2.27110946089431649103e-8,  1.08386592148969540911e-8,
        -5.18347504197004665512e-9,  2.48367454380247831719e-9,   -1.19214014058609120744e-9,
        5.73136724167886201333e-10,  -2.75952288512423314518e-10, 1.33047643742444894815e-10,
        -6.42296456383810002208e-11, 3.10442477473222727624e-11,
    };
    double sum = 0.0;
    for (int k = (int)(sizeof c / sizeof c[0]) - 1; k >= 0; k--)
        sum = sum * z + c[k];
    return -log1p(z) + z * (ONE_MINUS_EULER_GAMMA + z * sum);
}

/* ln Gamma(x) for x > 0. Below 10 the argument is reduced to [0.5, 1.5)
 * with exact subtractions (Gamma(x) = (x - 1) Gamma(x - 1)) and the series
 * above is used, so that no two large logarithms cancel; from 10 on,
 * Stirling with its remainder. */
static double log_gamma(double x)
{
    if (x >= 10.0)
        return (x - 0.5) * log(x) - x + LN_SQRT_2PI + lgamma_corr(x);
    if (x < 0.5)
        return lgamma1p_small(x) - log(x);
    double prod = 1.0;
    while (x >= 1.5) {
        x -= 1.0;
        prod *= x;
    }
    return lgamma1p_small(x - 1.0) + log(prod);
}

/* ln B(a, b) for a, b > 0, arranged so that large arguments do not cancel
 * (the same split as R's lbeta): with p <= q, the terms of order q ln q are
 * combined analytically and only the Stirling remainders are subtracted. */
static double log_beta(double a, double b)
{
    const double p = a < b ? a : b;
    const double q = a < b ? b : a;
    if (p >= 10.0) {
        const double corr = lgamma_corr(p) + lgamma_corr(q) - lgamma_corr(p + q);
        return -0.5 * log(q) + LN_SQRT_2PI + corr + (p - 0.5) * log(p / (p + q)) +
               q * log1p(-p / (p + q));
    }
    if (q >= 10.0) {
        const double corr = lgamma_corr(q) - lgamma_corr(p + q);
        return log_gamma(p) + corr + p - p * log(p + q) + (q - 0.5) * log1p(-p / (p + q));
    }
    return log_gamma(p) + log_gamma(q) - log_gamma(p + q);
}

/* Continued fraction of I_x(a, b) (Numerical Recipes 6.4, modified Lentz),
 * converging fast for x < (a + 1)/(a + b + 2). */
static double beta_cf(double a, double b, double x)
{
    const double qab = a + b;
    const double qap = a + 1.0;
    const double qam = a - 1.0;
    double c = 1.0;
    double d = 1.0 - qab * x / qap;
    if (fabs(d) < CF_TINY)
        d = CF_TINY;
    d = 1.0 / d;
    double h = d;
    for (int m = 1; m <= CF_MAX_ITER; m++) {
        const double dm = (double)m;
        const double m2 = 2.0 * dm;
        double aa = dm * (b - dm) * x / ((qam + m2) * (a + m2));
        d = 1.0 + aa * d;
        if (fabs(d) < CF_TINY)
            d = CF_TINY;
        c = 1.0 + aa / c;
        if (fabs(c) < CF_TINY)
            c = CF_TINY;
        d = 1.0 / d;
        h *= d * c;
        aa = -(a + dm) * (qab + dm) * x / ((a + m2) * (qap + m2));
        d = 1.0 + aa * d;
        if (fabs(d) < CF_TINY)
            d = CF_TINY;
        c = 1.0 + aa / c;
        if (fabs(c) < CF_TINY)
            c = CF_TINY;
        d = 1.0 / d;
        const double del = d * c;
        h *= del;
        if (fabs(del - 1.0) < CF_EPS)
            break;
    }
    return h;
}

/* x^a with ln x given. Both forms carry a * (relative error of x); on top
 * of it exp(a ln x) loses about |a ln x| ulps while pow() stays within an
 * ulp, so pow() is used for x < 1/2. Nearer 1 the caller's ln x (from
 * log1p) is more accurate than x itself, and exp(a ln x) is used. */
static double power_term(double x, double ln_x, double a)
{
    return (x >= DBL_MIN && x < 0.5) ? pow(x, a) : exp(a * ln_x);
}

/* I_x(a, b) and its complement I_y(b, a), y = 1 - x, each computed directly
 * where it is the small one. x, y, ln x and ln y are supplied by the caller
 * so that a y or ln x formed without cancellation (t^2/(dof + t^2),
 * -log1p(t^2/dof)) keeps its precision. Front factor x^a y^b / B(a, b) as in
 * Numerical Recipes 6.4, continued fraction on the side where it converges. */
static void beta_inc_pair(double a, double b, double x, double y, double ln_x, double ln_y,
                          double *ret_i, double *ret_ic)
{
    /* x or y may have underflowed while its logarithm is still finite. */
    if (ln_x == -INFINITY) {
        *ret_i = 0.0;
        *ret_ic = 1.0;
        return;
    }
    if (ln_y == -INFINITY) {
        *ret_i = 1.0;
        *ret_ic = 0.0;
        return;
    }
    const double ln_b = log_beta(a, b);
    const double ln_front = a * ln_x + b * ln_y - ln_b;
    double front;
    if (fabs(a * ln_x) < 700.0 && fabs(b * ln_y) < 700.0 && fabs(ln_b) < 700.0)
        front = power_term(x, ln_x, a) * power_term(y, ln_y, b) * exp(-ln_b);
    else
        front = exp(ln_front);
    if (x < (a + 1.0) / (a + b + 2.0)) {
        const double i = front * beta_cf(a, b, x) / a;
        *ret_i = i;
        *ret_ic = 1.0 - i;
    } else {
        const double ic = front * beta_cf(b, a, y) / b;
        *ret_i = 1.0 - ic;
        *ret_ic = ic;
    }
}

double bc_beta_inc_reg(double a, double b, double x)
{
    if (!(a > 0.0) || !(b > 0.0) || !(x >= 0.0) || !(x <= 1.0) || isinf(a) || isinf(b))
        return NAN;
    if (x == 0.0 || x == 1.0)
        return x;
    double i, ic;
    beta_inc_pair(a, b, x, 1.0 - x, log(x), log1p(-x), &i, &ic);
    return i;
}

/* Tail P(T <= -|t|) for large dof by Hill's normalising transformation
 * (G. W. Hill, Algorithm 395, Comm. ACM 13 (1970) 617): with
 * a = dof - 1/2 and y = a ln(1 + t^2/dof), T is mapped to a normal deviate
 * z = (1 + (y + 3 + (((-0.4 y - 3.3) y - 24) y - 85.5)/(0.8 y^2 + 100 + 48 a^2))/(48 a^2)) sqrt(y).
 * Checked against mpmath (40 digits): relative error below 3e-16 for
 * dof >= 1e5 wherever the tail exceeds 1e-300. Used there because the
 * continued fraction loses about dof * 1e-16 relative near |t| = 2. */
static double t_lower_tail_hill(double dof, double ln1p_t2_dof)
{
    const double a = dof - 0.5;
    const double b = 48.0 * a * a;
    const double y = a * ln1p_t2_dof;
    const double z =
        ((((-0.4 * y - 3.3) * y - 24.0) * y - 85.5) / (0.8 * y * y + 100.0 + b) + y + 3.0) / b +
        1.0;
    return 0.5 * erfc(z * sqrt(y) / SQRT_2);
}

/* P(T <= -|t|) = I_{dof/(dof+t^2)}(dof/2, 1/2) / 2 (Abramowitz & Stegun
 * 26.7.1 with 26.5.2), with x = dof/(dof+t^2), y = 1 - x and their logs
 * formed without subtraction and without overflowing t^2. Infinite dof is
 * the normal distribution. */
static double t_lower_tail(double t, double dof)
{
    const double at = fabs(t);
    if (at == 0.0)
        return 0.5;
    if (isinf(dof))
        return 0.5 * erfc(at / SQRT_2);
    const double sd = sqrt(dof);
    double x, y, ln_x, ln_y;
    if (at > sd) {
        /* r^2 may underflow for huge |t| (heavy tails of small dof); ln r
         * is taken from the logs so that ln x stays exact. */
        const double r = sd / at;
        const double r2 = r * r;
        const double l = log1p(r2);
        x = r2 / (1.0 + r2);
        y = 1.0 / (1.0 + r2);
        ln_x = 2.0 * (log(sd) - log(at)) - l;
        ln_y = -l;
    } else {
        const double u = at / sd;
        const double u2 = u * u;
        const double l = log1p(u2);
        x = 1.0 / (1.0 + u2);
        y = u2 / (1.0 + u2);
        ln_x = -l;
        ln_y = 2.0 * log(u) - l;
    }
    if (dof >= HILL_MIN_DOF)
        return t_lower_tail_hill(dof, -ln_x);
    double i, ic;
    beta_inc_pair(0.5 * dof, 0.5, x, y, ln_x, ln_y, &i, &ic);
    return 0.5 * i;
}

double bc_student_t_cdf(double t, double dof)
{
    if (!(dof > 0.0) || isnan(t))
        return NAN;
    const double tail = t_lower_tail(t, dof);
    return t < 0.0 ? tail : 1.0 - tail;
}

/* Density, with the normalisation 1/(sqrt(dof) B(dof/2, 1/2)) taken from the
 * cancellation-free log-beta so that large dof stay accurate. */
static double t_pdf(double t, double dof)
{
    if (isinf(dof))
        return INV_SQRT_2PI * exp(-0.5 * t * t);
    const double ln_norm = -0.5 * log(dof) - log_beta(0.5 * dof, 0.5);
    const double at = fabs(t);
    const double sd = sqrt(dof);
    double ln_kernel;
    if (at > sd) {
        /* ln(1 + t^2/dof) = 2 ln(|t|/sqrt(dof)) + ln(1 + dof/t^2) */
        const double r = sd / at;
        ln_kernel = -0.5 * (dof + 1.0) * (-2.0 * log(r) + log1p(r * r));
    } else {
        const double u = at / sd;
        ln_kernel = -0.5 * (dof + 1.0) * log1p(u * u);
    }
    return exp(ln_norm + ln_kernel);
}

/* Lower quantile for 0 < p < 0.5 (so t < 0). The CDF is increasing and
 * convex on t < 0, so Newton from either side converges; it is safeguarded
 * by a bracket [lo, hi] with cdf(lo) < p <= cdf(hi), found by doubling from
 * -1, and a bisection step replaces any Newton step that leaves the bracket.
 * Stops when the step or the bracket is within a few ulps of t. */
static int t_quantile_lower(double p, double dof, double *ret_t)
{
    double hi = 0.0; /* cdf(0) = 0.5 > p */
    double lo = -1.0;
    double f_lo = t_lower_tail(lo, dof) - p;
    while (f_lo >= 0.0) {
        hi = lo;
        lo *= 2.0;
        if (isinf(lo))
            return -ERANGE; /* |t| beyond DBL_MAX: dof < 1 with tiny p, or p denormal */
        f_lo = t_lower_tail(lo, dof) - p;
    }

    double t = 0.5 * (lo + hi);
    for (int iter = 0; iter < 400; iter++) {
        const double f = t_lower_tail(t, dof) - p;
        if (f == 0.0)
            break;
        if (f < 0.0)
            lo = t;
        else
            hi = t;
        const double pdf = t_pdf(t, dof);
        double next = pdf > 0.0 ? t - f / pdf : NAN;
        if (!(next > lo && next < hi))
            next = 0.5 * (lo + hi);
        const double step = fabs(next - t);
        t = next;
        if (step <= 4.0 * DBL_EPSILON * fabs(t) || hi - lo <= 4.0 * DBL_EPSILON * fabs(lo))
            break;
    }
    *ret_t = t;
    return 0;
}

int bc_student_t_quantile(double p, double dof, double *ret_t)
{
    if (!(p > 0.0 && p < 1.0) || !(dof > 0.0))
        return -EDOM;
    if (p == 0.5) {
        *ret_t = 0.0;
        return 0;
    }
    double t;
    /* For p > 0.5, 1 - p is exact (Sterbenz), and t_p = -t_{1-p}. */
    const int r = t_quantile_lower(p < 0.5 ? p : 1.0 - p, dof, &t);
    if (r < 0)
        return r;
    *ret_t = p < 0.5 ? t : -t;
    return 0;
}
