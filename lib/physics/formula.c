/* Empirical stopping-distance formulas (docs/model.md section 6). The readings
 * chosen where the published form is ambiguous, their sources and the ADE 19
 * consistency check are in docs/formulas.md; keep the two in step.
 *
 * Each formula is written once as numerator / denominator so that the
 * unchecked bc_formula_*_m functions and the checked bc_formula_eval share
 * the same arithmetic, and bc_formula_eval can refuse a denominator that is
 * not positive (no stop) instead of returning a negative distance. */
#include "physics/formula.h"

#include "physics/units.h"

#include <errno.h>
#include <math.h>
#include <stddef.h>
#include <string.h>

/* Published defaults (docs/model.md section 6, ade19-railcar.md). */
#define PEDELUCK_F_DEFAULT 0.10
#define CM26_F_DEFAULT 0.157
#define MINDEN_PSI_DEFAULT 1.0
#define ITALIAN_U_DEFAULT 1.0 /* dry rail */
#define GENERAL_BETA_DEFAULT 0.0
#define GENERAL_R_DEFAULT 0.0

/* Published ranges (docs/formulas.md "Ranges"). */
#define MAISON_V_MAX_KMH 70.0
#define PEDELUCK_V_MIN_KMH 70.0
#define PEDELUCK_V_MAX_KMH 140.0
#define MINDEN_PSI_MIN 0.5
#define MINDEN_PSI_MAX 1.25
#define ITALIAN_U_MIN 1.0 /* dry */
#define ITALIAN_U_MAX 1.6 /* wet */

static const char *const formula_names[BC_FORMULAS] = {
    [BC_FORMULA_MAISON] = "maison",
    [BC_FORMULA_PEDELUCK] = "pedeluck",
    [BC_FORMULA_PEDELUCK_DE] = "pedeluck-de",
    [BC_FORMULA_MINDEN] = "minden",
    [BC_FORMULA_ITALIAN_CM26] = "italian-cm26",
    [BC_FORMULA_ITALIAN_EXTENDED] = "italian-extended",
    [BC_FORMULA_GENERAL] = "general",
};

typedef struct ratio {
    double num;
    double den;
} ratio;

/* Maison's friction rule: f = 0.10 on |i| < 15 per mille, growing by
 * 0.00133 per mille beyond. */
static double maison_f(double grad_permille)
{
    double g = fabs(grad_permille);
    return g < 15.0 ? 0.10 : 0.10 + 0.00133 * (g - 15.0);
}

/* Lb = 4.24 v^2 / (1000 f lambda/100 + 0.0006 v^2 + 3 + i): every term of
 * the denominator is a specific force in per mille. */
static ratio maison(double v, double lambda, double i, double f)
{
    ratio r = {4.24 * v * v, 1000.0 * f * lambda / 100.0 + 0.0006 * v * v + 3.0 + i};
    return r;
}

/* Lb = f v^2 / (1.09375 lambda/100 + 0.127 + 0.235 f i). */
static ratio pedeluck(double v, double lambda, double i, double f)
{
    ratio r = {f * v * v, 1.09375 * lambda / 100.0 + 0.127 + 0.235 * f * i};
    return r;
}

/* Lb = 0.0386 v^2 / (gamma + i/100). */
static ratio pedeluck_de(double v, double gamma, double i)
{
    ratio r = {0.0386 * v * v, gamma + i / 100.0};
    return r;
}

/* Lb = 3.85 v^2 / (6.1 psi (1 + lambda/10) + i). */
static ratio minden(double v, double lambda, double i, double psi)
{
    ratio r = {3.85 * v * v, 6.1 * psi * (1.0 + lambda / 10.0) + i};
    return r;
}

/* Lb = v^2 / (254 f lambda/100). */
static ratio italian_cm26(double v, double lambda, double f)
{
    ratio r = {v * v, 254.0 * f * lambda / 100.0};
    return r;
}

/* Lb = u v^2 / (40 lambda/100 + 254 i/1000). */
static ratio italian_extended(double v, double lambda, double i, double u)
{
    ratio r = {u * v * v, 40.0 * lambda / 100.0 + 254.0 * i / 1000.0};
    return r;
}

/* Lb = (1 + beta)/(2 g) (v/3.6)^2 / (f lambda/100 + r + i/1000). */
static ratio general(double v, double lambda, double i, double f, double res, double beta)
{
    double v_mps = bc_kmh_to_mps(v);
    ratio r = {(1.0 + beta) / (2.0 * BC_G_MPS2) * v_mps * v_mps,
               f * lambda / 100.0 + res + i / 1000.0};
    return r;
}

static double quotient(ratio r)
{
    return r.num / r.den;
}

double bc_formula_maison_m(double v_kmh, double lambda_pct, double grad_permille)
{
    return quotient(maison(v_kmh, lambda_pct, grad_permille, maison_f(grad_permille)));
}

double bc_formula_pedeluck_m(double v_kmh, double lambda_pct, double grad_permille, double f)
{
    return quotient(pedeluck(v_kmh, lambda_pct, grad_permille, f));
}

double bc_formula_pedeluck_de_m(double v_kmh, double gamma_mps2, double grad_permille)
{
    return quotient(pedeluck_de(v_kmh, gamma_mps2, grad_permille));
}

double bc_formula_minden_m(double v_kmh, double lambda_pct, double grad_permille, double psi)
{
    return quotient(minden(v_kmh, lambda_pct, grad_permille, psi));
}

double bc_formula_italian_cm26_m(double v_kmh, double lambda_pct, double f)
{
    return quotient(italian_cm26(v_kmh, lambda_pct, f));
}

double bc_formula_italian_extended_m(double v_kmh, double lambda_pct, double grad_permille,
                                     double u)
{
    return quotient(italian_extended(v_kmh, lambda_pct, grad_permille, u));
}

double bc_formula_general_m(double v_kmh, double lambda_pct, double grad_permille, double f,
                            double r, double beta)
{
    return quotient(general(v_kmh, lambda_pct, grad_permille, f, r, beta));
}

bc_formula_input bc_formula_input_init(void)
{
    bc_formula_input in = {
        .v_kmh = NAN,
        .lambda_pct = NAN,
        .grad_permille = NAN,
        .f = NAN,
        .psi = NAN,
        .u = NAN,
        .beta = NAN,
        .r = NAN,
        .gamma_mps2 = NAN,
    };
    return in;
}

int bc_formula_from_name(const char *name, bc_formula_id *ret)
{
    if (!name || !ret)
        return -EINVAL;
    for (int id = 0; id < BC_FORMULAS; id++) {
        if (strcmp(name, formula_names[id]) == 0) {
            *ret = (bc_formula_id)id;
            return 0;
        }
    }
    return -EINVAL;
}

const char *bc_formula_name(bc_formula_id id)
{
    return (int)id >= 0 && id < BC_FORMULAS ? formula_names[id] : NULL;
}

/* Optional input: NaN takes the default; otherwise it must be finite and at
 * least lo (strictly above lo when strict). */
static int optional(double value, double dflt, double lo, int strict, double *ret)
{
    if (isnan(value)) {
        *ret = dflt;
        return 0;
    }
    if (!isfinite(value) || value < lo || (strict && value == lo))
        return -EINVAL;
    *ret = value;
    return 0;
}

/* Required input: finite and at least lo (strictly above lo when strict). */
static int required(double value, double lo, int strict, double *ret)
{
    if (!isfinite(value))
        return -EINVAL;
    return optional(value, NAN, lo, strict, ret);
}

/* The single validation path: bc_formula_eval evaluates only what this
 * returns, so the defaults a caller prints (bcurve formula) are by
 * construction the ones the formula used. The gradient is checked for every
 * formula, also for C.M. 26, which takes none. */
int bc_formula_resolve(bc_formula_id id, const bc_formula_input *in, bc_formula_input *ret)
{
    if (!in || !ret || !bc_formula_name(id))
        return -EINVAL;

    bc_formula_input r = bc_formula_input_init();
    double i;
    int rc = 0;
    if (required(in->v_kmh, 0.0, 0, &r.v_kmh) < 0)
        return -EINVAL;
    if (optional(in->grad_permille, 0.0, -INFINITY, 0, &i) < 0)
        return -EINVAL;
    if (id != BC_FORMULA_ITALIAN_CM26)
        r.grad_permille = i;
    if (id != BC_FORMULA_PEDELUCK_DE && required(in->lambda_pct, 0.0, 0, &r.lambda_pct) < 0)
        return -EINVAL;

    switch (id) {
    case BC_FORMULA_MAISON:
        rc = optional(in->f, maison_f(i), 0.0, 1, &r.f);
        break;
    case BC_FORMULA_PEDELUCK:
        rc = optional(in->f, PEDELUCK_F_DEFAULT, 0.0, 1, &r.f);
        break;
    case BC_FORMULA_PEDELUCK_DE:
        rc = required(in->gamma_mps2, -INFINITY, 0, &r.gamma_mps2);
        break;
    case BC_FORMULA_MINDEN:
        rc = optional(in->psi, MINDEN_PSI_DEFAULT, 0.0, 1, &r.psi);
        break;
    case BC_FORMULA_ITALIAN_CM26:
        rc = optional(in->f, CM26_F_DEFAULT, 0.0, 1, &r.f);
        break;
    case BC_FORMULA_ITALIAN_EXTENDED:
        rc = optional(in->u, ITALIAN_U_DEFAULT, 0.0, 1, &r.u);
        break;
    case BC_FORMULA_GENERAL:
        if (required(in->f, 0.0, 0, &r.f) < 0 ||
            optional(in->r, GENERAL_R_DEFAULT, -INFINITY, 0, &r.r) < 0 ||
            optional(in->beta, GENERAL_BETA_DEFAULT, 0.0, 0, &r.beta) < 0)
            rc = -EINVAL;
        break;
    case BC_FORMULAS:
    default:
        return -EINVAL;
    }
    if (rc < 0)
        return -EINVAL;
    *ret = r;
    return 0;
}

int bc_formula_eval(bc_formula_id id, const bc_formula_input *in, double *ret_distance_m,
                    int *ret_in_range)
{
    bc_formula_input x;
    if (!ret_distance_m || bc_formula_resolve(id, in, &x) < 0)
        return -EINVAL;

    ratio q;
    int in_range = 1;
    switch (id) {
    case BC_FORMULA_MAISON:
        q = maison(x.v_kmh, x.lambda_pct, x.grad_permille, x.f);
        in_range = x.v_kmh < MAISON_V_MAX_KMH;
        break;
    case BC_FORMULA_PEDELUCK:
        q = pedeluck(x.v_kmh, x.lambda_pct, x.grad_permille, x.f);
        in_range = x.v_kmh >= PEDELUCK_V_MIN_KMH && x.v_kmh <= PEDELUCK_V_MAX_KMH;
        break;
    case BC_FORMULA_PEDELUCK_DE:
        q = pedeluck_de(x.v_kmh, x.gamma_mps2, x.grad_permille);
        break;
    case BC_FORMULA_MINDEN:
        q = minden(x.v_kmh, x.lambda_pct, x.grad_permille, x.psi);
        in_range = x.psi >= MINDEN_PSI_MIN && x.psi <= MINDEN_PSI_MAX;
        break;
    case BC_FORMULA_ITALIAN_CM26:
        q = italian_cm26(x.v_kmh, x.lambda_pct, x.f);
        break;
    case BC_FORMULA_ITALIAN_EXTENDED:
        q = italian_extended(x.v_kmh, x.lambda_pct, x.grad_permille, x.u);
        in_range = x.u >= ITALIAN_U_MIN && x.u <= ITALIAN_U_MAX;
        break;
    case BC_FORMULA_GENERAL:
        q = general(x.v_kmh, x.lambda_pct, x.grad_permille, x.f, x.r, x.beta);
        break;
    case BC_FORMULAS:
    default:
        return -EINVAL;
    }

    if (!(q.den > 0.0))
        return -EDOM;
    double d = quotient(q);
    if (!isfinite(d))
        return -EDOM;
    *ret_distance_m = d;
    if (ret_in_range)
        *ret_in_range = in_range;
    return 0;
}
