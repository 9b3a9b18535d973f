/* bcurve formula: evaluate one empirical stopping-distance formula
 * (lib/physics/formula.h, docs/formulas.md) and print one JSON object with
 * the distance, the range flag and every input used, defaults resolved. */
#include <errno.h>
#include <jansson.h>
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "args.h"
#include "physics/formula.h"

#define CMD "formula"

/* The inputs, in the order they are printed. */
enum { IN_V0, IN_LAMBDA, IN_GRAD, IN_F, IN_PSI, IN_U, IN_BETA, IN_R, IN_GAMMA, IN_COUNT };

#define BIT(k) (1u << (k))

typedef struct formula_args {
    const char *name;
    int list;
    bc_formula_input in;
    unsigned given; /* BIT(IN_*) */
} formula_args;

/* The JSON key of each input (the option without "--", '-' as '_'). */
static const char *const json_keys[IN_COUNT] = {
    "v0_kmh", "lambda_pct", "gradient_permille", "f", "psi", "u", "beta", "r", "gamma_mps2",
};

#define F(field) offsetof(formula_args, in.field)
/* Rows 0 .. IN_COUNT-1 are the inputs in IN_* order. */
static const bc_opt opts[] = {
    [IN_V0] = {"--v0-kmh", NULL, BC_OPT_NUM, F(v_kmh), 0, 0.0, 500.0, BC_OPT_ONCE, NULL, "V",
               "speed at the brake command, 0..500 km/h"},
    [IN_LAMBDA] = {"--lambda-pct", NULL, BC_OPT_NUM, F(lambda_pct), 0, 0.0, 1000.0,
                   BC_OPT_ONCE | BC_OPT_LO_OPEN, NULL, "L", "braking percentage, 0 < L <= 1000 %"},
    [IN_GRAD] = {"--gradient-permille", NULL, BC_OPT_NUM, F(grad_permille), 0, -100.0, 100.0,
                 BC_OPT_ONCE, NULL, "G", "gradient, uphill positive, -100..100 (default 0)"},
    [IN_F] = {"--f", NULL, BC_OPT_NUM, F(f), 0, 0.0, 1.0, BC_OPT_ONCE | BC_OPT_LO_OPEN, NULL, "F",
              "0 < F <= 1: maison friction (default 0.10 for\n|G| < 15, else 0.10 + 0.00133 (|G| - "
              "15)),\npedeluck coefficient (default 0.1), italian-cm26\n(default 0.157), general "
              "(required, 0 <= F <= 1)"},
    [IN_PSI] = {"--psi", NULL, BC_OPT_NUM, F(psi), 0, 0.0, 5.0, BC_OPT_ONCE | BC_OPT_LO_OPEN, NULL,
                "P",
                "minden brake-system factor, 0 < P <= 5 (default 1;\npublished range 0.5-1.25)"},
    [IN_U] =
        {"--u", NULL, BC_OPT_NUM, F(u), 0, 0.0, 5.0, BC_OPT_ONCE | BC_OPT_LO_OPEN, NULL, "U",
         "italian-extended rail factor, 0 < U <= 5 (default 1:\ndry; 1.2 intermediate, 1.6 wet)"},
    [IN_BETA] = {"--beta", NULL, BC_OPT_NUM, F(beta), 0, 0.0, 1.0, BC_OPT_ONCE, NULL, "B",
                 "general: rotating-mass factor, 0..1 (default 0)"},
    [IN_R] = {"--r", NULL, BC_OPT_NUM, F(r), 0, -1.0, 1.0, BC_OPT_ONCE, NULL, "R",
              "general: specific running resistance, -1..1 (default 0)"},
    [IN_GAMMA] = {"--gamma-mps2", NULL, BC_OPT_NUM, F(gamma_mps2), 0, -10.0, 10.0, BC_OPT_ONCE,
                  NULL, "G", "pedeluck-de: deceleration, -10..10 m/s^2 (required)"},
    [IN_COUNT] = {"--list", NULL, BC_OPT_FLAG, offsetof(formula_args, list), 0, 0, 0, 0, NULL, NULL,
                  "print the formula names, one per line, and exit"},
};
#undef F

/* Which inputs each formula reads and which it cannot default, and the
 * range it was made for (docs/formulas.md "Ranges"). The values printed,
 * defaults included, are the library's (bc_formula_resolve). */
typedef struct formula_def {
    unsigned uses, required;
    const char *range;
} formula_def;

#define COMMON (BIT(IN_V0) | BIT(IN_LAMBDA))

static const formula_def formulas[BC_FORMULAS] = {
    [BC_FORMULA_MAISON] = {COMMON | BIT(IN_GRAD) | BIT(IN_F), COMMON, "v0 < 70 km/h"},
    [BC_FORMULA_PEDELUCK] = {COMMON | BIT(IN_GRAD) | BIT(IN_F), COMMON, "70 <= v0 <= 140 km/h"},
    [BC_FORMULA_PEDELUCK_DE] = {BIT(IN_V0) | BIT(IN_GAMMA) | BIT(IN_GRAD),
                                BIT(IN_V0) | BIT(IN_GAMMA), "no published range known"},
    [BC_FORMULA_MINDEN] = {COMMON | BIT(IN_GRAD) | BIT(IN_PSI), COMMON,
                           "0.5 <= psi <= 1.25 (no published speed range known)"},
    [BC_FORMULA_ITALIAN_CM26] = {COMMON | BIT(IN_F), COMMON, "no published range known"},
    [BC_FORMULA_ITALIAN_EXTENDED] = {COMMON | BIT(IN_GRAD) | BIT(IN_U), COMMON,
                                     "1 <= u <= 1.6 (no published speed range known)"},
    [BC_FORMULA_GENERAL] = {COMMON | BIT(IN_GRAD) | BIT(IN_F) | BIT(IN_R) | BIT(IN_BETA),
                            COMMON | BIT(IN_F), "no published range known"},
};

static const char *const summaries[BC_FORMULAS] = {
    [BC_FORMULA_MAISON] = "freight, v0 < 70 km/h",
    [BC_FORMULA_PEDELUCK] = "passenger, 70-140 km/h",
    [BC_FORMULA_PEDELUCK_DE] = "diesel-electric, deceleration gamma",
    [BC_FORMULA_MINDEN] = "passenger, brake-system factor psi",
    [BC_FORMULA_ITALIAN_CM26] = "Italian C.M. 26 (1971), f = 0.157",
    [BC_FORMULA_ITALIAN_EXTENDED] = "Italian C.M. 26 extended, rail factor u",
    [BC_FORMULA_GENERAL] = "(1 + beta)/(2 g) v^2 / (f lambda/100 + r + i/1000)",
};

static double field_value(const bc_formula_input *in, int k)
{
    double v;
    memcpy(&v, (const char *)in + (opts[k].off - offsetof(formula_args, in)), sizeof v);
    return v;
}

static int list_formulas(void)
{
    for (int id = 0; id < BC_FORMULAS; id++)
        printf("%-18s%s\n", bc_formula_name((bc_formula_id)id), summaries[id]);
    return bc_stdout_finish(CMD) < 0 ? BC_EXIT_FAILURE : BC_EXIT_OK;
}

static int print_result(bc_formula_id id, const bc_formula_input *in, double distance_m,
                        int in_range)
{
    json_t *o = json_object();
    int bad = !o || json_object_set_new(o, "format", json_string("brakecurve-formula/1")) < 0 ||
              json_object_set_new(o, "formula", json_string(bc_formula_name(id))) < 0;
    for (int k = 0; k < IN_COUNT && !bad; k++) {
        if (formulas[id].uses & BIT(k))
            bad = json_object_set_new(o, json_keys[k], json_real(field_value(in, k))) < 0;
    }
    if (!bad)
        bad = json_object_set_new(o, "distance_m", json_real(distance_m)) < 0 ||
              json_object_set_new(o, "in_range", json_boolean(in_range)) < 0 ||
              json_object_set_new(o, "range", json_string(formulas[id].range)) < 0;
    char *text =
        bad ? NULL : json_dumps(o, JSON_INDENT(2) | JSON_PRESERVE_ORDER | JSON_REAL_PRECISION(12));
    json_decref(o);
    if (!text) {
        fprintf(stderr, "bcurve %s: out of memory\n", CMD);
        return BC_EXIT_FAILURE;
    }
    puts(text);
    free(text);
    return bc_stdout_finish(CMD) < 0 ? BC_EXIT_FAILURE : BC_EXIT_OK;
}

static int opt_name(const char *cmd, const char *arg, void *args)
{
    formula_args *a = args;
    if (a->name) {
        bc_args_error(cmd, "unexpected argument '%s' (one formula NAME only)", arg);
        return -1;
    }
    a->name = arg;
    return 0;
}

/* NAME known, every input given an input of NAME, the required ones given. */
static int check_args(const bc_cmd_spec *spec, void *args, unsigned long long given)
{
    const char *cmd = spec->name;
    formula_args *a = args;
    a->given = (unsigned)(given & (BIT(IN_COUNT) - 1u));
    if (a->list) {
        if (a->name || a->given) {
            bc_args_error(cmd, "--list takes no other arguments");
            return -1;
        }
        return 0;
    }
    if (!a->name) {
        bc_args_error(cmd, "missing formula NAME (try 'bcurve formula --list')");
        return -1;
    }
    bc_formula_id id;
    if (bc_formula_from_name(a->name, &id) < 0) {
        bc_args_error(cmd, "unknown formula '%s' (try 'bcurve formula --list')", a->name);
        return -1;
    }
    const formula_def *fd = &formulas[id];
    for (int k = 0; k < IN_COUNT; k++) {
        if ((a->given & BIT(k)) && !(fd->uses & BIT(k))) {
            bc_args_error(cmd, "%s is not an input of %s", opts[k].name, a->name);
            return -1;
        }
        if ((fd->required & BIT(k)) && !(a->given & BIT(k))) {
            bc_args_error(cmd, "%s needs %s", a->name, opts[k].name);
            return -1;
        }
    }
    return 0;
}

static const bc_cmd_spec spec = {
    CMD,
    "usage: bcurve formula NAME --v0-kmh V [OPTIONS]\n"
    "       bcurve formula --list\n",
    "Evaluate the empirical stopping-distance formula NAME (docs/formulas.md) and\n"
    "print one JSON object (format brakecurve-formula/1): formula, every input the\n"
    "formula used (defaults resolved), distance_m, in_range (whether the inputs are\n"
    "inside the range the formula was made for) and range (that range in words).\n"
    "\n"
    "formulas (NAME: inputs; * required):\n"
    "  maison            v0*, lambda*, gradient, f   freight, v0 < 70 km/h\n"
    "  pedeluck          v0*, lambda*, gradient, f   passenger, 70-140 km/h\n"
    "  pedeluck-de       v0*, gamma*, gradient       diesel-electric\n"
    "  minden            v0*, lambda*, gradient, psi passenger\n"
    "  italian-cm26      v0*, lambda*, f             Italian C.M. 26 (1971)\n"
    "  italian-extended  v0*, lambda*, gradient, u   C.M. 26 with rail factor u\n"
    "  general           v0*, lambda*, f*, gradient, r, beta\n"
    "\n"
    "An option the formula does not use is an error.\n",
    opts,
    sizeof opts / sizeof opts[0],
    opt_name,
    check_args,
    "Exit codes: 0 evaluated (also outside the formula's range: see in_range),\n"
    "1 no stop (the formula's denominator is not positive, e.g. a downhill\n"
    "gradient steeper than the braking) or the output not written, 2 wrong\n"
    "arguments.\n",
};

int bc_cmd_formula(int argc, char **argv)
{
    formula_args a;
    memset(&a, 0, sizeof a);
    a.in = bc_formula_input_init();
    int rc = bc_args_parse(&spec, argc, argv, &a);
    if (rc != BC_ARGS_CONTINUE)
        return rc;
    if (a.list)
        return list_formulas();
    const char *name = a.name;
    bc_formula_id id;
    bc_formula_from_name(name, &id);
    bc_formula_input in = a.in;
    bc_formula_input used;
    double d = NAN;
    int in_range = 0;
    rc = bc_formula_resolve(id, &in, &used);
    if (rc == 0)
        rc = bc_formula_eval(id, &in, &d, &in_range);
    if (rc == -EDOM) {
        bc_args_error(CMD,
                      "%s: no stop, the formula's denominator is not positive (gradient "
                      "steeper than the braking?)",
                      name);
        return BC_EXIT_FAILURE;
    }
    if (rc < 0) {
        bc_args_error(CMD, "%s: the inputs are outside what the formula accepts", name);
        return BC_EXIT_USAGE;
    }
    return print_result(id, &used, d, in_range);
}
