/* Train files (`"format": "brakecurve-train/1"`, JSON), documented in
 * docs/train-file.md. Reading validates everything: an unknown key, a missing
 * field, a wrong type, unit or range is an error whose message names the
 * file, the JSON path of the field, the bad value and what was expected. */
#ifndef BC_IO_TRAIN_FILE_H
#define BC_IO_TRAIN_FILE_H

#include <stddef.h>

#include <jansson.h>

#include "physics/effects.h"
#include "physics/train.h"

/* Read a train file. `sets` are n_sets overrides "KEY=VALUE" applied to the
 * document before validation: KEY is the documented path of a field
 * ("vehicles[0].mass_kg", "brake_pipe.propagation_mps",
 * "vehicles[*].brake.friction.scale" for every vehicle entry), VALUE a JSON
 * value (a bare word is taken as a string). Setting a key that the format
 * does not define is an error like an unknown key in the file.
 * On failure returns a negative errno code (-ENOENT, -EINVAL, -ERANGE,
 * -ENOMEM) and writes a one-line message into err (errlen > 0); ret is then
 * unspecified. */
int bc_train_file_read(const char *path, const char *const *sets, size_t n_sets, bc_train *ret,
                       char *err, size_t errlen);

/* Same from a string in memory; `name` stands for the file in messages. */
int bc_train_file_parse(const char *text, size_t len, const char *name, const char *const *sets,
                        size_t n_sets, bc_train *ret, char *err, size_t errlen);

/* ------------------------------------------------------------------ write */

/* The "effects" object of a train file (docs/train-file.md, "Effects") for
 * the terms set in fx: {"friction_fade": {"loss": 0.1}, ...}, in the
 * document's order, effects without a non-zero term left out. The caller
 * decrefs; NULL when out of memory. */
json_t *bc_train_file_effects_json(const bc_effects *fx);

/* The train file at in_path with every vehicle mass scaled by mass_factor
 * (a rotating-mass factor divided by it: the rotating masses do not change
 * with the load), every Davis coefficient (train and vehicles) by
 * davis_factor, and "effects" set to fx with "source" (NULL: none): what
 * `bcurve diagnose` writes as the diagnosed train. Written to out_path
 * (NULL: not written; 2-space indent, 10 significant digits). ret_doc, if
 * not NULL, receives the document (the caller decrefs). Returns 0, -EINVAL
 * (in_path is not JSON: "path: reason" in err), -ENOMEM or -EIO ("path:
 * cannot write the train file"). The document is not validated: in_path is
 * a train file the caller has read. */
int bc_train_file_write_scaled(const char *in_path, double mass_factor, double davis_factor,
                               const bc_effects *fx, const char *source, const char *out_path,
                               json_t **ret_doc, char *err, size_t errlen);

#endif
