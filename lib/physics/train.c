/* Derived quantities of a train: positions along the brake pipe, masses,
 * resistance (docs/model.md section 1). */
#include "physics/train.h"

#include <errno.h>

int bc_train_finish(bc_train *t)
{
    if (t->n_vehicles < 1 || t->n_vehicles > BC_TRAIN_MAX_VEHICLES)
        return -EINVAL;
    double front_m = 0.0, mass = 0.0, eq_mass = 0.0;
    for (int k = 0; k < t->n_vehicles; k++) {
        bc_vehicle *v = &t->vehicles[k];
        if (!(v->mass_kg > 0.0) || !(v->length_m > 0.0))
            return -EINVAL;
        v->position_m = front_m;
        front_m += v->length_m;
        mass += v->mass_kg;
        eq_mass += v->mass_kg * (1.0 + v->rot_mass_factor);
    }
    t->mass_kg = mass;
    t->equivalent_mass_kg = eq_mass;
    t->length_m = front_m;
    return bc_effects_check(&t->effects);
}

bc_davis bc_train_davis(const bc_train *t)
{
    bc_davis d = {0.0, 0.0, 0.0};
    if (t->has_davis)
        d = t->davis;
    for (int k = 0; k < t->n_vehicles; k++) {
        if (t->vehicles[k].has_davis)
            d = bc_davis_add(d, t->vehicles[k].davis);
    }
    /* the Davis correction of the running_resistance effect */
    d.a_n += t->effects.davis_delta_a_n;
    d.b_n_per_mps += t->effects.davis_delta_b_n_per_mps;
    d.c_n_per_mps2 += t->effects.davis_delta_c_n_per_mps2;
    return d;
}

double bc_train_resistance_n(const bc_train *t, double v_mps)
{
    bc_davis d = bc_train_davis(t);
    return bc_davis_force_n(&d, v_mps);
}
