/* Empirical stopping-distance formulas (docs/model.md section 6): comparators that
 * need a braking percentage identified from tests. v in km/h, lambda in %,
 * gradient i in per mille (uphill positive), result in m. Each has a range it
 * was made for; bc_formula_eval reports whether the inputs are inside it, and
 * bc_formula_resolve states the inputs (defaults included) it evaluates.
 * The reading chosen where the published form is ambiguous is documented in
 * docs/formulas.md. */
#ifndef BC_PHYSICS_FORMULA_H
#define BC_PHYSICS_FORMULA_H

typedef enum {
    BC_FORMULA_MAISON = 0,       /* freight, v < 70 km/h */
    BC_FORMULA_PEDELUCK,         /* passenger, 70-140 km/h */
    BC_FORMULA_PEDELUCK_DE,      /* diesel-electric, gamma in m/s^2 */
    BC_FORMULA_MINDEN,           /* passenger */
    BC_FORMULA_ITALIAN_CM26,     /* C.M. 26 (1971) */
    BC_FORMULA_ITALIAN_EXTENDED, /* extended C.M. with rail factor u */
    BC_FORMULA_GENERAL,          /* (1 + beta)/(2 g) v^2 / (f lambda/100 + r + i/1000) */
    BC_FORMULAS
} bc_formula_id;

/* All inputs any formula takes; each formula reads only its own. NaN for an
 * optional parameter means "the formula's published default". */
typedef struct bc_formula_input {
    double v_kmh;
    double lambda_pct;
    double grad_permille;
    double f;    /* Maison (default from the gradient rule), Pedeluck (0.1), CM26 (0.157), general
                    (required) */
    double psi;  /* Minden brake-system factor (default 1) */
    double u;    /* Italian extended rail factor (default 1: dry) */
    double beta; /* general form rotating-mass factor (default 0) */
    double r;    /* general form specific resistance [-] (default 0) */
    double gamma_mps2; /* Pedeluck diesel-electric deceleration (required) */
} bc_formula_input;

/* A bc_formula_input with every field NaN. */
bc_formula_input bc_formula_input_init(void);

/* Names: "maison", "pedeluck", "pedeluck-de", "minden", "italian-cm26",
 * "italian-extended", "general". */
int bc_formula_from_name(const char *name, bc_formula_id *ret);
const char *bc_formula_name(bc_formula_id id);

/* The inputs formula id uses, validated and with every default it takes
 * filled in (Maison's f from the gradient rule, grad_permille 0, ...); every
 * field the formula does not use is NaN in *ret, whatever *in holds there.
 * Accepted: v_kmh >= 0 and, except for pedeluck-de, lambda_pct >= 0 (both
 * required); grad_permille finite or NaN (checked for every formula, although
 * italian-cm26 takes none); f > 0 (maison, pedeluck, italian-cm26; NaN for
 * the default), general: f >= 0 (required), r finite, beta >= 0; psi > 0;
 * u > 0; gamma_mps2 finite (pedeluck-de, required). Ranges the formula was
 * made for are not checked here (see bc_formula_eval's ret_in_range).
 * Returns 0, or -EINVAL when an input is missing, non-finite or outside the
 * above, id is unknown or a pointer is NULL; *ret is untouched on failure. */
int bc_formula_resolve(bc_formula_id id, const bc_formula_input *in, bc_formula_input *ret);

/* Distance in m, from the inputs bc_formula_resolve gives. Returns 0, -EINVAL
 * when bc_formula_resolve refuses the inputs (or ret_distance_m is NULL),
 * -EDOM when the denominator is not positive. ret_in_range is set to 1 when
 * the inputs are inside the formula's published range, else 0 (may be NULL).
 * Nothing is written on failure. */
int bc_formula_eval(bc_formula_id id, const bc_formula_input *in, double *ret_distance_m,
                    int *ret_in_range);

/* The individual formulas, same units; no range check. */
double bc_formula_maison_m(double v_kmh, double lambda_pct, double grad_permille);
double bc_formula_pedeluck_m(double v_kmh, double lambda_pct, double grad_permille, double f);
double bc_formula_pedeluck_de_m(double v_kmh, double gamma_mps2, double grad_permille);
double bc_formula_minden_m(double v_kmh, double lambda_pct, double grad_permille, double psi);
double bc_formula_italian_cm26_m(double v_kmh, double lambda_pct, double f);
double bc_formula_italian_extended_m(double v_kmh, double lambda_pct, double grad_permille,
                                     double u);
double bc_formula_general_m(double v_kmh, double lambda_pct, double grad_permille, double f,
                            double r, double beta);

#endif
