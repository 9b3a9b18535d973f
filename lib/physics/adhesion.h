/* Wheel-rail adhesion limit versus speed (docs/model.md section 5).
 *
 * mu_adh(v), the largest usable adhesion, for eight published models. A rail
 * condition is set by the standstill value mu0: models with an explicit mu0
 * (bochet, italian, renfe) take it directly; the others are scaled by
 * mu0 / mu(0) so that the curve keeps its shape. Every model decreases with
 * speed. */
#ifndef BC_PHYSICS_ADHESION_H
#define BC_PHYSICS_ADHESION_H

typedef enum {
    BC_ADHESION_NONE = 0, /* no adhesion limit */
    BC_ADHESION_BOCHET,
    BC_ADHESION_ITALIAN,
    BC_ADHESION_ZHANG,
    BC_ADHESION_CHINESE_DIESEL,
    BC_ADHESION_CHINESE_ELECTRIC,
    BC_ADHESION_GERMAN,
    BC_ADHESION_JAPANESE,
    BC_ADHESION_RENFE,
    BC_ADHESION_MODELS
} bc_adhesion_model;

typedef struct bc_adhesion {
    bc_adhesion_model model;
    double mu0;   /* standstill adhesion actually used */
    double scale; /* mu0 / mu_model(0) for the models without explicit mu0, else 1 */
    /* The model in one form, set by bc_adhesion_init: for v >= 0 in m/s
     * mu(v) = r_a + r_b / (r_c + r_d v) (every model of section 5 has it). */
    double r_a, r_b, r_c, r_d_s_per_m;
} bc_adhesion;

/* Names: "none", "bochet", "italian", "zhang", "chinese-diesel",
 * "chinese-electric", "german", "japanese", "renfe". 0 or -EINVAL. */
int bc_adhesion_model_from_name(const char *name, bc_adhesion_model *ret);
const char *bc_adhesion_model_name(bc_adhesion_model m);

/* The typical dry-rail mu0 of docs/model.md's table (bochet 0.31, italian 0.33,
 * zhang 0.31, chinese-diesel 0.33, chinese-electric 0.36, german 0.33,
 * japanese 0.32, renfe 0.29); 0 for NONE. */
double bc_adhesion_typical_mu0(bc_adhesion_model m);

/* Set up a model at a rail condition. mu0 <= 0 or NaN picks the model's own
 * standstill value (the formula's mu(0) for the models without explicit mu0,
 * the typical value for the others). Returns 0 or -EINVAL (mu0 > 1, unknown
 * model). */
int bc_adhesion_init(bc_adhesion *ret, bc_adhesion_model model, double mu0);

/* Adhesion limit at speed v >= 0 [m/s]. Returns +INFINITY for NONE. */
double bc_adhesion_mu(const bc_adhesion *a, double v_mps);

/* The same for hot loops: no checks; the model must not be NONE and
 * v_mps must be >= 0. */
static inline double bc_adhesion_mu_unchecked(const bc_adhesion *a, double v_mps)
{
    return a->r_a + a->r_b / (a->r_c + a->r_d_s_per_m * v_mps);
}

#endif
