/* A train as the physics sees it: vehicles in order from the front, their
 * brakes, friction laws and resistance (docs/model.md sections 1-5). Fixed-size so
 * that a train can live in caller memory without allocation. Filled by the
 * train-file reader (lib/io/train_file.h) or by code. */
#ifndef BC_PHYSICS_TRAIN_H
#define BC_PHYSICS_TRAIN_H

#include "physics/adhesion.h"
#include "physics/cylinder.h"
#include "physics/effects.h"
#include "physics/friction.h"
#include "physics/pipe.h"
#include "physics/resistance.h"

#define BC_TRAIN_MAX_VEHICLES 256
#define BC_TRAIN_MAX_FRICTION_LAWS 16
#define BC_NAME_MAX 64
#define BC_VEHICLE_MAX_BRAKE_UNITS 16

typedef struct bc_vehicle {
    char name[BC_NAME_MAX];
    double mass_kg;
    double length_m;
    double rot_mass_factor;        /* beta: M_e = M (1 + beta) */
    double wheel_diameter_m;       /* informative; 0 if unknown */
    double braked_weight_fraction; /* share of the weight on braked axles, for adhesion */
    int has_davis;
    bc_davis davis;        /* per-vehicle resistance (used when has_davis) */
    int braked;            /* 0: no brake (gain ignored) */
    int brake_isolated;    /* 1: the vehicle has a brake, isolated (cut out): the train
                              file reader sets braked 0, so it gives no brake force;
                              its brake data are kept */
    int brake_units;       /* independent brake units (bogies, distributors) sharing the
                              vehicle's brake force equally, for brake failures; 0 or 1:
                              one (bc_vehicle_brake_units) */
    double gain_n_per_bar; /* shoe normal force per bar above approach:
                              n_cyl S_cyl 1e5 rigging eta, or the lumped k_p */
    double approach_bar;   /* p0: pressure that only moves the shoes */
    int friction_law;      /* index into bc_train.friction */
    bc_cylinder cylinder[BC_BRAKE_MODES];
    double position_m; /* distance of its front end from the train front, where
                          the driver's brake valve is: the brake-pipe length
                          the command travels; set by bc_train_finish */
} bc_vehicle;

typedef struct bc_train {
    char name[BC_NAME_MAX];
    int n_vehicles;
    bc_vehicle vehicles[BC_TRAIN_MAX_VEHICLES];
    int n_friction_laws;
    bc_friction_law friction[BC_TRAIN_MAX_FRICTION_LAWS];
    int has_davis;
    bc_davis davis; /* lumped resistance of the whole train */
    bc_pipe pipe;
    bc_adhesion_model adhesion_model;
    double adhesion_mu0;    /* <= 0: the model's own */
    bc_effects effects;     /* model terms of diagnosed effects; all 0: none */
    double max_speed_mps;   /* the train's maximum speed (train file); 0: not given */
    double brake_failure_p; /* per-demand probability that a brake unit is inoperative
                               (train file); 0: none assumed */
    /* derived by bc_train_finish */
    double mass_kg;
    double equivalent_mass_kg;
    double length_m;
} bc_train;

/* The vehicle's brake units, 1 to BC_VEHICLE_MAX_BRAKE_UNITS (brake_units
 * 0 counts as 1). */
static inline int bc_vehicle_brake_units(const bc_vehicle *v)
{
    return v->brake_units > 1 ? v->brake_units : 1;
}

/* Compute the derived fields (positions, masses, length). Returns 0 or
 * -EINVAL if the train has no vehicle or a non-positive mass. */
int bc_train_finish(bc_train *t);

/* Total running resistance of the train at speed v (lumped law plus every
 * vehicle's own). */
double bc_train_resistance_n(const bc_train *t, double v_mps);

/* Davis coefficients summed over the train (lumped plus per vehicle). */
bc_davis bc_train_davis(const bc_train *t);

#endif
