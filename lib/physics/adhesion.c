/* Wheel-rail adhesion limit versus speed: the eight models of docs/model.md
 * section 5. The formulas take v in km/h (as published); the API takes m/s
 * and converts once at the entry of bc_adhesion_mu. */
#include "physics/adhesion.h"

#include <errno.h>
#include <math.h>
#include <stddef.h>
#include <string.h>

static const char *const model_names[BC_ADHESION_MODELS] = {
    [BC_ADHESION_NONE] = "none",
    [BC_ADHESION_BOCHET] = "bochet",
    [BC_ADHESION_ITALIAN] = "italian",
    [BC_ADHESION_ZHANG] = "zhang",
    [BC_ADHESION_CHINESE_DIESEL] = "chinese-diesel",
    [BC_ADHESION_CHINESE_ELECTRIC] = "chinese-electric",
    [BC_ADHESION_GERMAN] = "german",
    [BC_ADHESION_JAPANESE] = "japanese",
    [BC_ADHESION_RENFE] = "renfe",
};

/* Typical dry-rail standstill values, docs/model.md section 5 table (RENFE's
 * published span 0.26-0.31 is represented by 0.29, as adhesion.h states). */
static const double typical_mu0[BC_ADHESION_MODELS] = {
    [BC_ADHESION_NONE] = 0.0,
    [BC_ADHESION_BOCHET] = 0.31,
    [BC_ADHESION_ITALIAN] = 0.33,
    [BC_ADHESION_ZHANG] = 0.31,
    [BC_ADHESION_CHINESE_DIESEL] = 0.33,
    [BC_ADHESION_CHINESE_ELECTRIC] = 0.36,
    [BC_ADHESION_GERMAN] = 0.33,
    [BC_ADHESION_JAPANESE] = 0.32,
    [BC_ADHESION_RENFE] = 0.29,
};

static int model_valid(bc_adhesion_model m)
{
    return (int)m >= 0 && m < BC_ADHESION_MODELS;
}

/* Models whose published form carries mu0 as a factor. */
static int has_explicit_mu0(bc_adhesion_model m)
{
    return m == BC_ADHESION_BOCHET || m == BC_ADHESION_ITALIAN || m == BC_ADHESION_RENFE;
}

/* Every model of docs/model.md section 5 has the form
 *   mu(v) = f (a + b / (c + d v)),  v in km/h,
 * with f = mu0 for the models that carry mu0 as a factor, else 1:
 *   bochet            mu0 / (1 + 0.03 v/3.6)      a 0       b 1    c 1    d 0.03/3.6
 *   italian           mu0 / (1 + 0.011 v)         a 0       b 1    c 1    d 0.011
 *   zhang             0.005 + 13 / (42 + 0.31 v)  a 0.005   b 13   c 42   d 0.31
 *   chinese-diesel    0.248 + 5.9 / (75 + 20 v)   a 0.248   b 5.9  c 75   d 20
 *   chinese-electric  0.24 + 12 / (100 + 8 v)     a 0.24    b 12   c 100  d 8
 *   german            0.116 + 9 / (42 + v)        a 0.116   b 9    c 42   d 1
 *   japanese          27.2 / (85 + v)             a 0       b 27.2 c 85   d 1
 *   renfe             mu0 (0.2115 + 33/(42 + v))  a 0.2115  b 33   c 42   d 1
 * so one evaluation serves all of them, without a switch in the hot loop. */
typedef struct rational {
    double a, b, c, d_per_kmh;
} rational;

static const rational model_form[BC_ADHESION_MODELS] = {
    [BC_ADHESION_NONE] = {0.0, 0.0, 1.0, 0.0},
    [BC_ADHESION_BOCHET] = {0.0, 1.0, 1.0, 0.03 / 3.6},
    [BC_ADHESION_ITALIAN] = {0.0, 1.0, 1.0, 0.011},
    [BC_ADHESION_ZHANG] = {0.005, 13.0, 42.0, 0.31},
    [BC_ADHESION_CHINESE_DIESEL] = {0.248, 5.9, 75.0, 20.0},
    [BC_ADHESION_CHINESE_ELECTRIC] = {0.24, 12.0, 100.0, 8.0},
    [BC_ADHESION_GERMAN] = {0.116, 9.0, 42.0, 1.0},
    [BC_ADHESION_JAPANESE] = {0.0, 27.2, 85.0, 1.0},
    [BC_ADHESION_RENFE] = {0.2115, 33.0, 42.0, 1.0},
};

/* The published formula at v_kmh with factor f (mu0 or 1). */
static double model_mu(bc_adhesion_model m, double f, double v_kmh)
{
    const rational *r = &model_form[m];
    return f * (r->a + r->b / (r->c + r->d_per_kmh * v_kmh));
}

int bc_adhesion_model_from_name(const char *name, bc_adhesion_model *ret)
{
    if (!name || !ret)
        return -EINVAL;
    for (int m = 0; m < BC_ADHESION_MODELS; m++) {
        if (strcmp(name, model_names[m]) == 0) {
            *ret = (bc_adhesion_model)m;
            return 0;
        }
    }
    return -EINVAL;
}

const char *bc_adhesion_model_name(bc_adhesion_model m)
{
    return model_valid(m) ? model_names[m] : NULL;
}

double bc_adhesion_typical_mu0(bc_adhesion_model m)
{
    return model_valid(m) ? typical_mu0[m] : 0.0;
}

/* docs/model.md section 5: a rail condition is its standstill value mu0. Models
 * with an explicit mu0 take it as their factor; the others are multiplied by
 * mu0 / mu_model(0) so the curve keeps its shape. */
int bc_adhesion_init(bc_adhesion *ret, bc_adhesion_model model, double mu0)
{
    if (!ret || !model_valid(model))
        return -EINVAL;
    if (mu0 > 1.0)
        return -EINVAL;
    int own = isnan(mu0) || mu0 <= 0.0;
    bc_adhesion a = {.model = model, .mu0 = 0.0, .scale = 1.0};
    double factor = 1.0;
    if (model == BC_ADHESION_NONE) {
        /* no limit: mu0 stays 0 (bc_adhesion_typical_mu0), mu is +inf */
    } else if (has_explicit_mu0(model)) {
        a.mu0 = own ? typical_mu0[model] : mu0;
        factor = a.mu0;
    } else {
        double mu_at_0 = model_mu(model, 1.0, 0.0);
        a.mu0 = own ? mu_at_0 : mu0;
        a.scale = a.mu0 / mu_at_0;
        factor = a.scale;
    }
    const rational *r = &model_form[model];
    a.r_a = factor * r->a;
    a.r_b = factor * r->b;
    a.r_c = r->c;
    a.r_d_s_per_m = r->d_per_kmh * 3.6;
    *ret = a;
    return 0;
}

double bc_adhesion_mu(const bc_adhesion *a, double v_mps)
{
    if (!a || !model_valid(a->model))
        return NAN;
    if (a->model == BC_ADHESION_NONE)
        return INFINITY;
    if (isnan(v_mps))
        return NAN;
    return bc_adhesion_mu_unchecked(a, v_mps > 0.0 ? v_mps : 0.0);
}
