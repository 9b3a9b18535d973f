/* Writing train files (train_file.h): a read train file scaled and given
 * effects, as `bcurve diagnose` writes the diagnosed train. */
#include "io/train_file.h"

#include <errno.h>
#include <stdio.h>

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

int bc_train_file_write_scaled(const char *in_path, double mass_factor, double davis_factor,
                               const bc_effects *fx, const char *source, const char *out_path,
                               json_t **ret_doc, char *err, size_t errlen)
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
    json_t *effects = bc_train_file_effects_json(fx);
    if (!effects) {
        json_decref(doc);
        snprintf(err, errlen, "%s: out of memory", in_path);
        return -ENOMEM;
    }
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
