/* bcurve stop: simulate one stop of one train (EN 14531 step integration)
 * and print one JSON object; optionally write the time history as a
 * measured-run CSV (docs/formats.md section 1). */
#include <errno.h>
#include <jansson.h>
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "args.h"
#include "io/measured_csv.h"
#include "io/train_file.h"
#include "physics/integrate.h"
#include "physics/units.h"

#define CMD "stop"
#define MAX_SETS 64

typedef struct stop_args {
    const char *train_path;
    const char *trace_path;
    double v0_kmh;
    bc_brake_mode mode;
    double demand;
    double grad_permille, curve_radius_m;
    const char *adhesion_model;
    double adhesion_mu0; /* NAN: not given */
    bc_friction_bound friction;
    double confidence, scale_gain, scale_friction, dt_s, t_max_s;
    const char *sets[MAX_SETS];
    size_t n_sets;
} stop_args;

static int opt_adhesion_model(const char *cmd, const char *option, const char *val, void *args)
{
    bc_adhesion_model am;
    if (bc_adhesion_model_from_name(val, &am) < 0) {
        bc_args_error(cmd, "%s: unknown model '%s'", option, val);
        return -1;
    }
    ((stop_args *)args)->adhesion_model = val;
    return 0;
}

static int opt_friction(const char *cmd, const char *option, const char *val, void *args)
{
    if (bc_friction_bound_from_name(val, &((stop_args *)args)->friction) < 0) {
        bc_args_error(cmd, "%s: '%s' is not mean, ci-low, ci-high, pi-low or pi-high", option, val);
        return -1;
    }
    return 0;
}

#define F(field) offsetof(stop_args, field)
static const bc_opt opts[] = {
    BC_OPT_ROW_TRAIN(stop_args, train_path),
    BC_OPT_ROW_V0(stop_args, v0_kmh),
    BC_OPT_ROW_BRAKE(stop_args, mode, "emergency or service"),
    {"--demand", NULL, BC_OPT_NUM, F(demand), 0, 0.0, 1.0, BC_OPT_LO_OPEN, NULL, "D",
     "service brake demand, 0 < D <= 1 (default 1 = full\nservice); not allowed with emergency"},
    {"--gradient-permille", NULL, BC_OPT_NUM, F(grad_permille), 0, -100.0, 100.0, 0, NULL, "G",
     "track gradient, uphill positive, -100..100 (default 0)"},
    {"--curve-radius-m", NULL, BC_OPT_NUM, F(curve_radius_m), 0, 0.0, 1e6, 0, NULL, "R",
     "curve radius for curve resistance, 0 = straight (default)"},
    {"--adhesion-model", NULL, BC_OPT_FN, 0, 0, 0, 0, 0, opt_adhesion_model, "NAME",
     "none, bochet, italian, zhang, chinese-diesel,\nchinese-electric, german, japanese, renfe\n"
     "(default: the train file's)"},
    {"--adhesion-mu0", NULL, BC_OPT_NUM, F(adhesion_mu0), 0, 1e-6, 1.0, 0, NULL, "M",
     "standstill adhesion 0 < M <= 1 (default: the train\nfile's, else the model's own)"},
    {"--friction", NULL, BC_OPT_FN, 0, 0, 0, 0, 0, opt_friction, "BOUND",
     "mean, ci-low, ci-high, pi-low, pi-high (default mean);\n"
     "bounds need statistical friction laws"},
    {"--confidence", NULL, BC_OPT_NUM, F(confidence), 0, 1e-6, 1.0 - 1e-9, 0, NULL, "C",
     "two-sided level of the CI/PI bounds, a fraction\n0 < C < 1 (default 0.95)"},
    {"--scale-brake-gain", NULL, BC_OPT_NUM, F(scale_gain), 0, 0.0, 10.0, 0, NULL, "F",
     "multiply every vehicle's brake force gain (default 1)"},
    {"--scale-friction", NULL, BC_OPT_NUM, F(scale_friction), 0, 0.0, 10.0, 0, NULL, "F",
     "multiply every shoe friction (default 1)"},
    {"--set", NULL, BC_OPT_SET, F(sets), F(n_sets), 0, MAX_SETS, 0, NULL, "KEY=VALUE",
     "override a train-file field by its path, repeatable\n"
     "(e.g. vehicles[0].mass_kg=32000; see docs/train-file.md)"},
    {"--dt-s", NULL, BC_OPT_NUM, F(dt_s), 0, 1e-4, 0.1, 0, NULL, "DT",
     "integration step, 0.0001..0.1 s (default 0.01)"},
    {"--t-max-s", NULL, BC_OPT_NUM, F(t_max_s), 0, 1.0, 36000.0, 0, NULL, "T",
     "give up when not stopped after T s (default 600)"},
    {"--trace", NULL, BC_OPT_OUT, F(trace_path), 0, 0, 0, 0, NULL, "FILE.csv",
     "write the time history as a measured-run CSV v1\n(docs/formats.md; p_bc_bar: first braked "
     "vehicle;\nextra columns p_bc_tail_bar and brake_force_n;\n'-': standard output, instead of "
     "the JSON object)"},
};
#undef F

static int check_args(const bc_cmd_spec *spec, void *args, unsigned long long given)
{
    const char *cmd = spec->name;
    const stop_args *a = args;
    if (bc_args_given(spec, given, "--demand") && a->mode == BC_BRAKE_EMERGENCY) {
        bc_args_error(cmd, "--demand applies to service braking only");
        return -1;
    }
    return 0;
}

static const bc_cmd_spec spec = {
    CMD,
    "usage: bcurve stop --train FILE --v0-kmh V --brake emergency|service [OPTIONS]\n",
    "Simulate one stop of the train described by FILE (docs/train-file.md) with\n"
    "the EN 14531 fixed-step scheme and print one JSON object (format\n"
    "brakecurve-stop/1): stop_distance_m, stop_time_s, mean_deceleration_mps2\n"
    "(v0^2 / 2s), the EN 14531 response times t_a_s, t_ae_s, t_e_s of the\n"
    "brake-force build-up, adhesion_limited, and every parameter actually used.\n",
    opts,
    sizeof opts / sizeof opts[0],
    NULL,
    check_args,
    "Exit codes: 0 stopped, 1 train file unreadable, no stop within --t-max-s or\n"
    "an output not written, 2 wrong arguments.\n",
};

static void args_default(stop_args *a)
{
    memset(a, 0, sizeof *a);
    a->demand = 1.0;
    a->adhesion_mu0 = NAN;
    a->friction = BC_FRICTION_MEAN;
    a->confidence = 0.95;
    a->scale_gain = 1.0;
    a->scale_friction = 1.0;
    a->dt_s = 0.01;
    a->t_max_s = 600.0;
}

static int write_sample(void *user, const bc_trace_sample *s)
{
    return bc_measured_trace_row(user, s);
}

/* Name the first vehicle whose friction law cannot give the requested bound. */
static int check_friction(const bc_train *t, const stop_args *a, double v0_mps)
{
    for (int k = 0; k < t->n_vehicles; k++) {
        const bc_vehicle *v = &t->vehicles[k];
        if (!v->braked)
            continue;
        double sf;
        if (bc_friction_law_speed_factor(&t->friction[v->friction_law], v0_mps, a->friction,
                                         a->confidence, &sf) < 0) {
            bc_args_error(CMD,
                          "--friction %s --confidence %g: the friction law of vehicle '%s' has "
                          "no such bound (cast-iron and constant laws have only 'mean'; a "
                          "table without 'dof' only its own confidence)",
                          bc_friction_bound_name(a->friction), a->confidence, v->name);
            return -1;
        }
    }
    return 0;
}

static json_t *result_json(const stop_args *a, const bc_train *t, const bc_stop_config *cfg,
                           const bc_stop_result *r)
{
    json_t *sets = json_array();
    for (size_t i = 0; i < a->n_sets; i++)
        json_array_append_new(sets, json_string(a->sets[i]));
    json_t *o = json_object();
    json_object_set_new(o, "format", json_string("brakecurve-stop/1"));
    json_object_set_new(o, "stop_distance_m", json_real(r->stop_distance_m));
    json_object_set_new(o, "stop_time_s", json_real(r->stop_time_s));
    json_object_set_new(o, "mean_deceleration_mps2", json_real(r->mean_deceleration_mps2));
    json_object_set_new(o, "t_a_s", json_real(r->t_a_s));
    json_object_set_new(o, "t_ae_s", json_real(r->t_ae_s));
    json_object_set_new(o, "t_e_s", json_real(r->t_e_s));
    json_object_set_new(o, "adhesion_limited", json_boolean(r->adhesion_limited));
    json_object_set_new(o, "steps", json_integer(r->steps));
    json_object_set_new(o, "train", json_string(t->name));
    json_object_set_new(o, "train_file", json_string(a->train_path));
    json_object_set_new(o, "vehicles", json_integer(t->n_vehicles));
    json_object_set_new(o, "mass_kg", json_real(t->mass_kg));
    json_object_set_new(o, "equivalent_mass_kg", json_real(t->equivalent_mass_kg));
    json_object_set_new(o, "length_m", json_real(t->length_m));
    json_object_set_new(o, "v0_kmh", json_real(a->v0_kmh));
    json_object_set_new(o, "brake", json_string(bc_brake_mode_name(cfg->mode)));
    json_object_set_new(o, "demand",
                        json_real(cfg->mode == BC_BRAKE_EMERGENCY ? 1.0 : cfg->demand));
    json_object_set_new(o, "gradient_permille", json_real(cfg->grad_permille));
    json_object_set_new(o, "curve_radius_m", json_real(cfg->curve_radius_m));
    json_object_set_new(o, "adhesion_model",
                        json_string(bc_adhesion_model_name(cfg->adhesion.model)));
    json_object_set_new(o, "adhesion_mu0",
                        cfg->adhesion.model == BC_ADHESION_NONE ? json_null()
                                                                : json_real(cfg->adhesion.mu0));
    json_object_set_new(o, "friction", json_string(bc_friction_bound_name(cfg->friction)));
    json_object_set_new(o, "confidence", json_real(cfg->confidence));
    json_object_set_new(o, "scale_brake_gain", json_real(cfg->scale_brake_gain));
    json_object_set_new(o, "scale_friction", json_real(cfg->scale_friction));
    json_object_set_new(o, "dt_s", json_real(cfg->dt_s));
    json_object_set_new(o, "brake_pipe_propagation_mps", json_real(t->pipe.propagation_mps));
    json_object_set_new(o, "sets", sets);
    return o;
}

int bc_cmd_stop(int argc, char **argv)
{
    stop_args a;
    args_default(&a);
    int rc = bc_args_parse(&spec, argc, argv, &a);
    if (rc != BC_ARGS_CONTINUE)
        return rc;

    char err[512];
    bc_train *t = malloc(sizeof *t);
    if (!t) {
        bc_args_error(CMD, "out of memory");
        return BC_EXIT_FAILURE;
    }
    int exit_code = BC_EXIT_FAILURE;
    bc_out trace = {NULL, NULL, "", 0};
    rc = bc_train_file_read(a.train_path, a.sets, a.n_sets, t, err, sizeof err);
    if (rc < 0) {
        bc_args_error(CMD, "%s", err);
        goto out;
    }
    bc_stop_config cfg;
    if (bc_stop_config_default(t, &cfg) < 0) {
        bc_args_error(CMD, "%s: invalid adhesion settings", a.train_path);
        goto out;
    }
    cfg.mode = a.mode;
    cfg.demand = a.mode == BC_BRAKE_EMERGENCY ? 1.0 : a.demand;
    cfg.grad_permille = a.grad_permille;
    cfg.curve_radius_m = a.curve_radius_m;
    cfg.friction = a.friction;
    cfg.confidence = a.confidence;
    cfg.scale_brake_gain = a.scale_gain;
    cfg.scale_friction = a.scale_friction;
    cfg.dt_s = a.dt_s;
    cfg.t_max_s = a.t_max_s;
    if (a.adhesion_model || !isnan(a.adhesion_mu0)) {
        bc_adhesion_model model = cfg.adhesion.model;
        double mu0 =
            isnan(a.adhesion_mu0) ? (a.adhesion_model ? 0.0 : t->adhesion_mu0) : a.adhesion_mu0;
        if (a.adhesion_model)
            bc_adhesion_model_from_name(a.adhesion_model, &model);
        if (bc_adhesion_init(&cfg.adhesion, model, mu0) < 0) {
            bc_args_error(CMD, "--adhesion-mu0: %g is not usable with model %s", mu0,
                          bc_adhesion_model_name(model));
            exit_code = BC_EXIT_USAGE;
            goto out;
        }
    }
    double v0_mps = bc_kmh_to_mps(a.v0_kmh);
    if (check_friction(t, &a, v0_mps) < 0) {
        exit_code = BC_EXIT_USAGE;
        goto out;
    }
    if (a.trace_path) {
        if (bc_out_open(&trace, CMD, "--trace", a.trace_path) < 0)
            goto out;
        char meta[BC_NAME_MAX + 160];
        snprintf(meta, sizeof meta,
                 "source=bcurve-stop train=%s brake=%s v0_kmh=%g dt_s=%g friction=%s", t->name,
                 bc_brake_mode_name(cfg.mode), a.v0_kmh, cfg.dt_s,
                 bc_friction_bound_name(cfg.friction));
        bc_measured_trace_begin(trace.f, meta);
    }
    bc_stop_result r;
    rc = bc_stop_simulate(t, &cfg, v0_mps, trace.f ? write_sample : NULL, trace.f, &r);
    if (rc == -ETIME) {
        bc_args_error(CMD,
                      "the train did not stop within %g s (brake force below the "
                      "downhill force?)",
                      cfg.t_max_s);
        goto out;
    } else if (rc == -EIO && trace.f) {
        bc_args_error(CMD, "--trace: error writing '%s'", a.trace_path);
        goto out;
    } else if (rc < 0) {
        bc_args_error(CMD, "simulation failed: %s", strerror(-rc));
        goto out;
    }
    if (bc_out_close(&trace, CMD, "--trace") < 0)
        goto out;
    if (trace.to_stdout) { /* the time history is the output */
        exit_code = BC_EXIT_OK;
        goto out;
    }
    json_t *o = result_json(&a, t, &cfg, &r);
    char *text = json_dumps(o, JSON_INDENT(2) | JSON_PRESERVE_ORDER | JSON_REAL_PRECISION(10));
    json_decref(o);
    if (!text) {
        bc_args_error(CMD, "out of memory");
        goto out;
    }
    puts(text);
    free(text);
    exit_code = bc_stdout_finish(CMD) < 0 ? BC_EXIT_FAILURE : BC_EXIT_OK;
out:
    bc_out_abort(&trace);
    free(t);
    return exit_code;
}
