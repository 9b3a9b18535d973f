/* Effect specifications of bcurve synth and bcurve diagnose (dg_files.h). */
#include "dg_files.h"

#include <errno.h>
#include <string.h>

#include "args.h"
#include "diagnose/diagnose.h"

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
    int e = bc_dg_effect_find_key(name, key);
    if (e < 0)
        e = bc_dg_effect_find(name);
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
