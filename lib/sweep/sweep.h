/* One ride of the data-generation study (docs/model.md section 8, design note
 * docs/sweep.md): a freight train of 1..40 wagons drawn from a seeded pool
 * of 500, driven along a speed profile by a two-point controller, with
 * brake-pipe propagation, rate-limited cylinder fill, an adhesion limit on
 * brake and traction force, and running resistance.
 *
 * The ride is a structure of arrays with fixed capacity (no allocation), one
 * element per wagon. Everything is deterministic: a ride's result depends
 * only on its inputs, the configuration, the profile, the pool and the seed,
 * never on which thread, shard or sub-range runs it.
 *
 * Step scheme (EN 14531, docs/model.md section 1): the state at step j (time
 * j dt) holds v_j, s_j, the cylinder pressures and the forces computed from
 * them, and a_j = (F_trac - F_brake - R(v_j)) / M_e; the step to j + 1 is
 *   v_{j+1} = v_j + a_j dt,   s_{j+1} = s_j + v_j dt + a_j dt^2 / 2,
 * cut so that v reaches exactly 0 when braking would reverse the train; at
 * standstill the brake and resistance hold the train (a = 0) unless the
 * traction exceeds the brake force. */
#ifndef BC_SWEEP_SWEEP_H
#define BC_SWEEP_SWEEP_H

#include <stdint.h>

#include "physics/adhesion.h"
#include "physics/resistance.h"
#include "sweep/profile.h"

#define BC_SWEEP_POOL_SIZE 500
#define BC_SWEEP_MAX_WAGONS 40
/* Pool masses: uniform on 12..90 t in 100 kg steps (781 values). */
#define BC_SWEEP_MASS_MIN_KG 12000.0
#define BC_SWEEP_MASS_MAX_KG 90000.0
#define BC_SWEEP_MASS_STEP_KG 100.0
/* Pool braking efficiencies: uniform on [0.75, 0.95). */
#define BC_SWEEP_EFFICIENCY_MIN 0.75
#define BC_SWEEP_EFFICIENCY_MAX 0.95
/* Ring of past brake-pipe commands at the front: a power of two larger than
 * the longest delay in steps plus one (39 x 18 m / 250 m/s = 2.81 s: 29
 * steps at dt = 0.1 s, 2809 at the smallest dt, 1 ms). */
#define BC_SWEEP_HISTORY 4096

typedef struct bc_sweep_wagon {
    double mass_kg;    /* 12000 .. 90000, a multiple of 100 */
    double efficiency; /* 0.75 .. 0.95 */
} bc_sweep_wagon;

typedef struct bc_sweep_pool {
    bc_sweep_wagon wagon[BC_SWEEP_POOL_SIZE];
} bc_sweep_pool;

/* Draw the pool from seed (bc_rng, xoshiro256**): wagon i takes the 2i-th
 * and (2i+1)-th uniforms, mass 12 t + 100 kg floor(781 u), efficiency
 * 0.75 + 0.2 u. Same seed, same pool on every platform. */
void bc_sweep_pool_init(bc_sweep_pool *ret, uint64_t seed);

/* The study's constants (docs/sweep.md says where each comes from). */
typedef struct bc_sweep_physics {
    double wagon_length_m;        /* 18: wagon k's brake valve is 18 k m behind the front */
    double propagation_mps;       /* 250: brake-pipe signal speed */
    double p_running_bar;         /* 5.0: brake pipe released */
    double p_full_service_bar;    /* 3.5: brake pipe at full service */
    double p_cyl_max_bar;         /* 3.8: cylinder pressure at full service */
    double p_approach_bar;        /* 0.3: cylinder pressure that only applies the shoes */
    double cyl_fill_s;            /* 4: time of a full cylinder fill, 0 -> p_cyl_max (rate limit) */
    double cyl_release_s;         /* 17: time of a full release, p_cyl_max -> 0 (rate limit) */
    double a_brake_full_mps2;     /* 1.0: brake force at full cylinder = efficiency m a_full */
    double rotating_mass_frac;    /* 0.06: M_e = M (1 + beta) */
    double res_a_permille;        /* 1.5: running resistance R = m g (a + c v_kmh^2) / 1000 */
    double res_c_permille_h2_km2; /* 0.0003 (per (km/h)^2) */
    double k_brake_bar_per_mps;   /* 0.5: brake-pipe drop per m/s of overspeed */
    double k_trac_per_s;          /* 0.5: traction M_e k (v_limit - v) per m/s of underspeed */
} bc_sweep_physics;

bc_sweep_physics bc_sweep_physics_default(void);

typedef struct bc_sweep_config {
    bc_sweep_physics phys;
    double dt_s;       /* 1e-3 .. 1; default 0.1 */
    double duration_s; /* > 0, at most 1e6 s; default 3600 */
    /* Shape of the adhesion limit over speed: BC_ADHESION_NONE (default)
     * keeps the swept coefficient at every speed; another model takes the
     * swept coefficient as its standstill value mu0 (adhesion.h). */
    bc_adhesion_model adhesion;
    /* 1 (default): skip the per-wagon loop while every cylinder is empty
     * and the whole pipe is at running pressure. The skipped steps would
     * compute exact zeros: results are bit-identical either way (tested). */
    int skip_released;
} bc_sweep_config;

/* The defaults above (nothing for a NULL pointer). */
void bc_sweep_config_default(bc_sweep_config *ret);

/* 0 or -EINVAL when a constant is out of its physical range (non-positive
 * lengths, speeds, times, gains; p_full_service >= p_running; p_approach
 * outside [0, p_cyl_max); dt or duration out of range; more than 1e9
 * steps; longest pipe delay longer than the history ring). */
int bc_sweep_config_check(const bc_sweep_config *c);

typedef struct bc_sweep_ride_input {
    int n_wagons;        /* 1 .. BC_SWEEP_MAX_WAGONS */
    double mu;           /* wheel-rail friction coefficient, 0 < mu <= 1 */
    double f_trac_max_n; /* maximum traction force, > 0 */
} bc_sweep_ride_input;

/* A braking event: it opens at the step where the controller first lowers
 * the brake pipe below running pressure and closes at the first step where
 * the command is back at running pressure and no wagon brakes any more. */
typedef struct bc_sweep_event {
    double t_start_s;
    double v_initial_mps;   /* speed at the opening step */
    double v_limit_mps;     /* the profile's limit at the opening step */
    double duration_s;      /* closing time - opening time */
    double distance_m;      /* distance run between opening and closing */
    double peak_decel_mps2; /* largest -a_j over the event's steps (>= 0) */
    double v_final_mps;     /* speed at the closing step */
    int stopped;            /* 1 when the train came to a standstill within the event */
    int complete;           /* 0 for an event still open when the ride ended */
} bc_sweep_event;

typedef struct bc_sweep_summary {
    double mass_kg;           /* the consist's static mass */
    double efficiency_mean;   /* mass-unweighted mean of the wagons' efficiencies */
    double distance_m;        /* distance of the whole ride */
    double v_end_mps;         /* speed at the end */
    double v_peak_mps;        /* highest speed */
    double overspeed_max_mps; /* largest v - v_limit (0 if never above) */
    double decel_peak_mps2;   /* largest -a over the ride (0 if never negative) */
    double e_trac_j;          /* traction work, sum of F_trac ds */
    double e_brake_j;         /* brake work, sum of F_brake ds */
    double e_res_j;           /* running-resistance work, sum of R ds */
    double t_braking_s;       /* time with some brake force */
    double t_trac_adhesion_s; /* time with the traction cut by the adhesion limit */
    long n_events;            /* braking events, the open one at the end included */
} bc_sweep_summary;

/* The ride's state. Fields are internal except where stated; read them
 * through the functions below. Arrays hold BC_SWEEP_MAX_WAGONS entries; the
 * wagons beyond n_wagons, up to a multiple of 4, are padding with zero
 * force. */
typedef struct bc_sweep_ride {
    /* inputs */
    bc_sweep_config cfg;
    const bc_sweep_profile *profile;
    bc_sweep_ride_input in;
    bc_adhesion adh;
    bc_davis davis; /* the train's running resistance */
    int n_pad;      /* n_wagons rounded up to a multiple of 4 */
    long n_steps;   /* steps of the ride: round(duration / dt) */
    double mass_kg, mass_e_kg, efficiency_mean;
    /* per wagon (structure of arrays) */
    double mass_kg_k[BC_SWEEP_MAX_WAGONS];
    double efficiency_k[BC_SWEEP_MAX_WAGONS];
    double gain_n_per_bar[BC_SWEEP_MAX_WAGONS]; /* brake force per bar above p_approach */
    double weight_n[BC_SWEEP_MAX_WAGONS];       /* m g (0 for padding) */
    int lag_steps[BC_SWEEP_MAX_WAGONS];         /* pipe delay = (lag + frac) dt */
    double lag_frac[BC_SWEEP_MAX_WAGONS];
    double p_bp_bar[BC_SWEEP_MAX_WAGONS]; /* pipe pressure at the wagon, step j */
    double p_bc_bar[BC_SWEEP_MAX_WAGONS]; /* cylinder pressure, step j */
    double f_brake_n[BC_SWEEP_MAX_WAGONS];
    double history_bar[BC_SWEEP_HISTORY]; /* pipe command at the front, step j at j % size */
    int max_lag;
    /* state at step j */
    long step;
    int profile_i;
    double t_s, v_mps, s_m, a_mps2;
    double v_limit_mps, p_cmd_bar, f_trac_n, f_brake_sum_n, f_res_n, mu_now;
    double p_bc_sum_bar;
    long released_steps; /* consecutive steps with the command at running pressure */
    int skipping;        /* the wagon loop is being skipped (skip_released) */
    int trac_limited;
    /* accumulators */
    bc_sweep_summary sum;
    bc_sweep_event ev;
    int ev_open;
} bc_sweep_ride;

/* Set up ride `in` with the consist drawn from the pool: n_wagons distinct
 * pool wagons, in drawn order from the front, by a generator seeded from
 * (seed, n_wagons, mu, f_trac_max_n) only. Computes the state at step 0
 * (v = 0, s = 0, released brakes). cfg and profile must outlive the ride.
 * Returns 0, or -EINVAL (NULL, a bad input or configuration, empty
 * profile). */
int bc_sweep_ride_init(bc_sweep_ride *ret, const bc_sweep_config *cfg,
                       const bc_sweep_profile *profile, const bc_sweep_pool *pool,
                       const bc_sweep_ride_input *in, uint64_t seed);

/* Advance by up to max_steps steps, never past the ride's end. Returns 1
 * right after a step that closed a braking event (the event in *ret_event),
 * 0 when max_steps were done or the ride has ended. */
int bc_sweep_ride_advance(bc_sweep_ride *r, long max_steps, bc_sweep_event *ret_event);

/* Steps done so far (0 .. n_steps) and of the whole ride. */
static inline long bc_sweep_ride_step(const bc_sweep_ride *r)
{
    return r->step;
}
static inline long bc_sweep_ride_steps(const bc_sweep_ride *r)
{
    return r->n_steps;
}

/* The state at the current step, for the time-series table. Per wagon
 * (k < n_wagons): brake force, pipe pressure, cylinder pressure, and the
 * acceleration the wagon's own forces would give it (its mass-share of the
 * traction, minus its brake force and running resistance, over its
 * equivalent mass); m_k (a_own_k - a) is the net coupler force on it. */
typedef struct bc_sweep_sample {
    double t_s, v_limit_mps, p_cmd_bar, f_trac_n, f_brake_n, v_mps, s_m, a_mps2;
    double f_brake_k_n[BC_SWEEP_MAX_WAGONS];
    double p_bp_k_bar[BC_SWEEP_MAX_WAGONS];
    double p_bc_k_bar[BC_SWEEP_MAX_WAGONS];
    double a_own_k_mps2[BC_SWEEP_MAX_WAGONS];
} bc_sweep_sample;

void bc_sweep_ride_sample(const bc_sweep_ride *r, bc_sweep_sample *ret);

/* The ride's summary (call at the end, or at any step for the figures so
 * far). If an event is still open, *ret_open receives it with complete = 0
 * and *ret_has_open = 1 (else 0). */
void bc_sweep_ride_summary(const bc_sweep_ride *r, bc_sweep_summary *ret, bc_sweep_event *ret_open,
                           int *ret_has_open);

/* The wagons of the ride's consist, front first (n_wagons of them). */
void bc_sweep_ride_wagon(const bc_sweep_ride *r, int k, bc_sweep_wagon *ret);

#endif
