/* bcurve stop: simulate one stop of one train (EN 14531 step integration)
 * and print one JSON object; optionally write the time history as a
 * measured-run CSV (FORMATS.md section 1). */
#include <errno.h>
#include <jansson.h>
#include <math.h>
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

static const char help[] =
    "usage: bcurve stop --train FILE --v0-kmh V --brake emergency|service [OPTIONS]\n"
    "\n"
    "Simulate one stop of the train described by FILE (docs/train-file.md) with\n"
    "the EN 14531 fixed-step scheme and print one JSON object: stop_distance_m,\n"
    "stop_time_s, mean_deceleration_mps2 (v0^2 / 2s), the EN 14531 response times\n"
    "t_a_s, t_ae_s, t_e_s of the brake-force build-up, adhesion_limited, and every\n"
    "parameter actually used.\n"
    "\n"
    "required:\n"
    "  --train FILE              train file (brakecurve-train/1)\n"
    "  --v0-kmh V                speed at the brake command, 0 < V <= 500 km/h\n"
    "  --brake MODE              emergency or service\n"
    "options:\n"
    "  --demand D                service brake demand, 0 < D <= 1 (default 1 = full\n"
    "                            service); not allowed with emergency\n"
    "  --gradient-permille G     track gradient, uphill positive, -100..100 (default 0)\n"
    "  --curve-radius-m R        curve radius for curve resistance, 0 = straight (default)\n"
    "  --adhesion-model NAME     none, bochet, italian, zhang, chinese-diesel,\n"
    "                            chinese-electric, german, japanese, renfe\n"
    "                            (default: the train file's)\n"
    "  --adhesion-mu0 M          standstill adhesion 0 < M <= 1 (default: the train\n"
    "                            file's, else the model's own)\n"
    "  --friction BOUND          mean, ci-low, ci-high, pi-low, pi-high (default mean);\n"
    "                            bounds need statistical friction laws\n"
    "  --confidence C            two-sided level of the CI/PI bounds, 0 < C < 1\n"
    "                            (default 0.95)\n"
    "  --scale-brake-gain F      multiply every vehicle's brake force gain (default 1)\n"
    "  --scale-friction F        multiply every shoe friction (default 1)\n"
    "  --set KEY=VALUE           override a train-file field by its path, repeatable\n"
    "                            (e.g. vehicles[0].mass_kg=32000; see docs/train-file.md)\n"
    "  --dt-s DT                 integration step, 0.0001..0.1 s (default 0.01)\n"
    "  --t-max-s T               give up when not stopped after T s (default 600)\n"
    "  --trace FILE.csv          write the time history as a measured-run CSV v1\n"
    "                            (p_bc_bar: first braked vehicle; extra columns\n"
    "                            p_bc_tail_bar and brake_force_n)\n"
    "  --help                    this text\n"
    "\n"
    "Exit codes: 0 stopped, 1 train file unreadable or no stop within --t-max-s,\n"
    "2 wrong arguments.\n";

typedef struct stop_args {
    const char *train_path;
    const char *trace_path;
    double v0_kmh;
    int have_v0, have_mode, have_demand;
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

/* Returns 0 to go on, 1 after --help, -1 on a usage error (already printed). */
static int parse_args(int argc, char **argv, stop_args *a)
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
    for (int i = 1; i < argc; i++) {
        const char *val = NULL;
        int m;
        if (bc_args_is_help(argv[i])) {
            fputs(help, stdout);
            return 1;
        }
        if ((m = BC_ARGS_OPT("--train")) != 0) {
            if (m < 0)
                return -1;
            a->train_path = val;
        } else if ((m = BC_ARGS_OPT("--v0-kmh")) != 0) {
            if (m < 0 || bc_args_number_in(CMD, "--v0-kmh", val, 1e-3, 500.0, &a->v0_kmh) < 0)
                return -1;
            a->have_v0 = 1;
        } else if ((m = BC_ARGS_OPT("--brake")) != 0) {
            int mode;
            if (m < 0 || bc_args_brake_mode(CMD, "--brake", val, &mode) < 0)
                return -1;
            a->mode = (bc_brake_mode)mode;
            a->have_mode = 1;
        } else if ((m = BC_ARGS_OPT("--demand")) != 0) {
            if (m < 0 || bc_args_number_in(CMD, "--demand", val, 0.0, 1.0, &a->demand) < 0)
                return -1;
            if (a->demand <= 0.0) {
                bc_args_error(CMD, "--demand: %s must be greater than 0", val);
                return -1;
            }
            a->have_demand = 1;
        } else if ((m = BC_ARGS_OPT("--gradient-permille")) != 0) {
            if (m < 0 || bc_args_number_in(CMD, "--gradient-permille", val, -100.0, 100.0,
                                           &a->grad_permille) < 0)
                return -1;
        } else if ((m = BC_ARGS_OPT("--curve-radius-m")) != 0) {
            if (m < 0 ||
                bc_args_number_in(CMD, "--curve-radius-m", val, 0.0, 1e6, &a->curve_radius_m) < 0)
                return -1;
        } else if ((m = BC_ARGS_OPT("--adhesion-model")) != 0) {
            bc_adhesion_model am;
            if (m < 0)
                return -1;
            if (bc_adhesion_model_from_name(val, &am) < 0) {
                bc_args_error(CMD, "--adhesion-model: unknown model '%s'", val);
                return -1;
            }
            a->adhesion_model = val;
        } else if ((m = BC_ARGS_OPT("--adhesion-mu0")) != 0) {
            if (m < 0 ||
                bc_args_number_in(CMD, "--adhesion-mu0", val, 1e-6, 1.0, &a->adhesion_mu0) < 0)
                return -1;
        } else if ((m = BC_ARGS_OPT("--friction")) != 0) {
            if (m < 0)
                return -1;
            if (bc_friction_bound_from_name(val, &a->friction) < 0) {
                bc_args_error(CMD,
                              "--friction: '%s' is not mean, ci-low, ci-high, pi-low or "
                              "pi-high",
                              val);
                return -1;
            }
        } else if ((m = BC_ARGS_OPT("--confidence")) != 0) {
            if (m < 0 ||
                bc_args_number_in(CMD, "--confidence", val, 1e-6, 1.0 - 1e-9, &a->confidence) < 0)
                return -1;
        } else if ((m = BC_ARGS_OPT("--scale-brake-gain")) != 0) {
            if (m < 0 ||
                bc_args_number_in(CMD, "--scale-brake-gain", val, 0.0, 10.0, &a->scale_gain) < 0)
                return -1;
        } else if ((m = BC_ARGS_OPT("--scale-friction")) != 0) {
            if (m < 0 ||
                bc_args_number_in(CMD, "--scale-friction", val, 0.0, 10.0, &a->scale_friction) < 0)
                return -1;
        } else if ((m = BC_ARGS_OPT("--set")) != 0) {
            if (m < 0 || bc_args_set(CMD, "--set", val, a->sets, &a->n_sets, MAX_SETS) < 0)
                return -1;
        } else if ((m = BC_ARGS_OPT("--dt-s")) != 0) {
            if (m < 0 || bc_args_number_in(CMD, "--dt-s", val, 1e-4, 0.1, &a->dt_s) < 0)
                return -1;
        } else if ((m = BC_ARGS_OPT("--t-max-s")) != 0) {
            if (m < 0 || bc_args_number_in(CMD, "--t-max-s", val, 1.0, 36000.0, &a->t_max_s) < 0)
                return -1;
        } else if ((m = BC_ARGS_OPT("--trace")) != 0) {
            if (m < 0)
                return -1;
            a->trace_path = val;
        } else {
            bc_args_error(CMD, "unknown argument '%s' (try 'bcurve stop --help')", argv[i]);
            return -1;
        }
    }
    if (!a->train_path || !a->have_v0 || !a->have_mode) {
        bc_args_error(CMD, "--train, --v0-kmh and --brake are required");
        return -1;
    }
    if (a->have_demand && a->mode == BC_BRAKE_EMERGENCY) {
        bc_args_error(CMD, "--demand applies to service braking only");
        return -1;
    }
    return 0;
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
    int rc = parse_args(argc, argv, &a);
    if (rc != 0)
        return rc > 0 ? BC_EXIT_OK : BC_EXIT_USAGE;

    char err[512];
    bc_train *t = malloc(sizeof *t);
    if (!t) {
        bc_args_error(CMD, "out of memory");
        return BC_EXIT_FAILURE;
    }
    int exit_code = BC_EXIT_FAILURE;
    FILE *trace = NULL;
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
        trace = fopen(a.trace_path, "w");
        if (!trace) {
            bc_args_error(CMD, "--trace: cannot write '%s': %s", a.trace_path, strerror(errno));
            goto out;
        }
        char meta[BC_NAME_MAX + 160];
        snprintf(meta, sizeof meta,
                 "source=bcurve-stop train=%s brake=%s v0_kmh=%g dt_s=%g friction=%s", t->name,
                 bc_brake_mode_name(cfg.mode), a.v0_kmh, cfg.dt_s,
                 bc_friction_bound_name(cfg.friction));
        bc_measured_trace_begin(trace, meta);
    }
    bc_stop_result r;
    rc = bc_stop_simulate(t, &cfg, v0_mps, trace ? write_sample : NULL, trace, &r);
    if (rc == -ETIME) {
        bc_args_error(CMD,
                      "the train did not stop within %g s (brake force below the "
                      "downhill force?)",
                      cfg.t_max_s);
        goto out;
    } else if (rc < 0) {
        bc_args_error(CMD, "simulation failed: %s", strerror(-rc));
        goto out;
    }
    if (trace && fclose(trace) != 0) {
        trace = NULL;
        bc_args_error(CMD, "--trace: error writing '%s'", a.trace_path);
        goto out;
    }
    trace = NULL;
    json_t *o = result_json(&a, t, &cfg, &r);
    char *text = json_dumps(o, JSON_INDENT(2) | JSON_PRESERVE_ORDER | JSON_REAL_PRECISION(10));
    json_decref(o);
    if (!text) {
        bc_args_error(CMD, "out of memory");
        goto out;
    }
    puts(text);
    free(text);
    exit_code = BC_EXIT_OK;
out:
    if (trace)
        fclose(trace);
    free(t);
    return exit_code;
}
