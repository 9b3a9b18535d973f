/* Files of bcurve synth and bcurve diagnose (dg_files.h). */
#include "dg_files.h"

#include <errno.h>
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <jansson.h>

#include "args.h"
#include "diagnose/diagnose.h"

int bc__dg_write_run(FILE *out, const bc_measured_run *run, const char *meta)
{
    fputs("# measured run v1\n", out);
    if (meta)
        fprintf(out, "# %s\n", meta);
    int first = 1;
    for (int c = 0; c < BC_MEASURED_COLS; c++) {
        if (!bc_measured_has(run, (bc_measured_col)c))
            continue;
        fprintf(out, "%s%s", first ? "" : ",", bc_measured_col_name((bc_measured_col)c));
        first = 0;
    }
    fputc('\n', out);
    for (size_t i = 0; i < run->n_rows; i++) {
        first = 1;
        for (int c = 0; c < BC_MEASURED_COLS; c++) {
            if (!bc_measured_has(run, (bc_measured_col)c))
                continue;
            double v = bc_measured_get(&run->rows[i], (bc_measured_col)c);
            if (!first)
                fputc(',', out);
            if (!isnan(v))
                fprintf(out, "%.6g", v);
            first = 0;
        }
        fputc('\n', out);
    }
    return ferror(out) ? -EIO : 0;
}

int bc__dg_parse_effect(const char *cmd, const char *text, bc_effects *fx)
{
    const char *dot = strchr(text, '.'), *eq = strchr(text, '=');
    if (!dot || !eq || eq < dot) {
        bc_args_error(cmd, "--effect: '%s' is not NAME.KEY=VALUE (e.g. friction_fade.loss=0.1)",
                      text);
        return -1;
    }
    char name[64], key[64];
    size_t nn = (size_t)(dot - text), nk = (size_t)(eq - dot - 1);
    if (nn >= sizeof name || nk >= sizeof key) {
        bc_args_error(cmd, "--effect: '%s': name too long", text);
        return -1;
    }
    memcpy(name, text, nn);
    name[nn] = '\0';
    memcpy(key, dot + 1, nk);
    key[nk] = '\0';
    int e = bc_dg_effect_find(name);
    if (e < 0) {
        bc_args_error(cmd,
                      "--effect: unknown effect '%s' (friction_fade, low_adhesion, brake_delay, "
                      "pressure_shortfall, gradient, running_resistance)",
                      name);
        return -1;
    }
    const bc_dg_effect_def *d = &bc_dg_effect_defs()[e];
    for (int k = 0; k < d->n_params; k++) {
        if (strcmp(d->params[k].key, key) != 0)
            continue;
        double v;
        if (bc_args_number(cmd, "--effect", eq + 1, &v) < 0)
            return -1;
        bc_effects trial = *fx;
        *(double *)(void *)((char *)&trial + d->params[k].offset) = v;
        if (bc_effects_check(&trial) < 0) {
            bc_args_error(cmd, "--effect: %s.%s = %s is out of range (see docs/train-file.md)",
                          name, key, eq + 1);
            return -1;
        }
        *fx = trial;
        return 0;
    }
    bc_args_error(cmd, "--effect: %s has no parameter '%s'", name, key);
    return -1;
}

/* The generic terms of fx (Davis correction, speed shapes; train-file
 * keys of docs/train-file.md) into the "effects" object o. */
static void bc__dg_generic_terms_json(const bc_effects *fx, json_t *o)
{
    static const struct {
        const char *key;
        size_t off;
    } davis[] = {{"delta_a_n", offsetof(bc_effects, davis_delta_a_n)},
                 {"delta_b_n_per_mps", offsetof(bc_effects, davis_delta_b_n_per_mps)},
                 {"delta_c_n_per_mps2", offsetof(bc_effects, davis_delta_c_n_per_mps2)}};
    for (size_t k = 0; k < sizeof davis / sizeof davis[0]; k++) {
        double v = *(const double *)(const void *)((const char *)fx + davis[k].off);
        if (v == 0.0)
            continue;
        json_t *rr = json_object_get(o, "running_resistance");
        if (!rr) {
            rr = json_object();
            json_object_set_new(o, "running_resistance", rr);
        }
        json_object_set_new(rr, davis[k].key, json_real(v));
    }
    const struct {
        const char *name;
        const double *d;
    } shapes[] = {{"friction_speed_shape", fx->friction_shape},
                  {"adhesion_speed_shape", fx->adhesion_shape}};
    for (size_t s = 0; s < 2; s++) {
        if (!bc_effects_shape_any(shapes[s].d))
            continue;
        json_t *sh = json_object();
        for (int k = 0; k < BC_EFFECTS_SHAPE_KNOTS; k++) {
            char key[32];
            snprintf(key, sizeof key, "d_%.0f_kmh", k * BC_EFFECTS_SHAPE_STEP_KMH);
            json_object_set_new(sh, key, json_real(shapes[s].d[k]));
        }
        json_object_set_new(o, shapes[s].name, sh);
    }
}

void *bc__dg_effects_json(const bc_effects *fx)
{
    json_t *o = json_object();
    const bc_dg_effect_def *defs = bc_dg_effect_defs();
    for (int e = 0; e < BC_DG_N_EFFECTS; e++) {
        json_t *p = NULL;
        for (int k = 0; k < defs[e].n_params; k++) {
            double v = *(const double *)(const void *)((const char *)fx + defs[e].params[k].offset);
            if (v == 0.0)
                continue;
            if (!p)
                p = json_object();
            json_object_set_new(p, defs[e].params[k].key, json_real(v));
        }
        if (p)
            json_object_set_new(o, defs[e].name, p);
    }
    bc__dg_generic_terms_json(fx, o);
    return o;
}

static void scale_number(json_t *obj, const char *key, double f)
{
    json_t *v = json_object_get(obj, key);
    if (json_is_number(v))
        json_object_set_new(obj, key, json_real(json_number_value(v) * f));
}

static void scale_davis(json_t *davis, double f)
{
    if (!json_is_object(davis))
        return;
    scale_number(davis, "a_n", f);
    scale_number(davis, "b_n_per_mps", f);
    scale_number(davis, "c_n_per_mps2", f);
}

int bc__dg_write_train(const char *in_path, double mass_factor, double davis_factor,
                       const bc_effects *fx, const char *source, const char *out_path,
                       void **ret_doc, char *err, size_t errlen)
{
    json_error_t je;
    json_t *doc = json_load_file(in_path, JSON_REJECT_DUPLICATES, &je);
    if (!doc) {
        snprintf(err, errlen, "%s: %s", in_path, je.text);
        return -EINVAL;
    }
    if (mass_factor != 1.0 || davis_factor != 1.0) {
        json_t *res = json_object_get(doc, "resistance");
        if (json_is_object(res))
            scale_davis(json_object_get(res, "davis"), davis_factor);
        size_t i;
        json_t *v;
        json_array_foreach(json_object_get(doc, "vehicles"), i, v)
        {
            scale_number(v, "mass_kg", mass_factor);
            scale_davis(json_object_get(v, "davis"), davis_factor);
            /* the rotating masses do not change with the load: a factor of
             * the vehicle's mass is divided by the mass change */
            json_t *rot = json_object_get(v, "rotating_mass");
            if (json_is_object(rot))
                scale_number(rot, "factor", 1.0 / mass_factor);
        }
    }
    json_t *effects = bc__dg_effects_json(fx);
    if (source)
        json_object_set_new(effects, "source", json_string(source));
    json_object_set_new(doc, "effects", effects);
    int rc = 0;
    if (out_path && json_dump_file(doc, out_path, JSON_INDENT(2) | JSON_REAL_PRECISION(10)) < 0) {
        snprintf(err, errlen, "%s: cannot write the train file", out_path);
        rc = -EIO;
    }
    if (rc == 0 && ret_doc)
        *ret_doc = doc;
    else
        json_decref(doc);
    return rc;
}
