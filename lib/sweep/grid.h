/* The sweep's grid and its shards (docs/model.md section 8, docs/sweep.md).
 *
 * Three axes: wagons, friction coefficient, maximum traction. An axis holds
 * integer units (wagons: 1; friction: 1e-6; traction: 1e-6 kN) so that a
 * value is the same double in any sub-range: value = (lo_u + i step_u) /
 * scale. Rides are numbered 0 .. n_rides - 1 with the wagon count varying
 * fastest, then the traction, then the friction:
 *   ride = (i_friction n_traction + i_traction) n_wagons + i_wagons.
 * Shard I of N (1-based) is the contiguous range
 *   [floor((I - 1) n / N), floor(I n / N)),
 * so the shards are disjoint, cover every ride once, and their
 * concatenation in shard order is the unsharded ride order. */
#ifndef BC_SWEEP_GRID_H
#define BC_SWEEP_GRID_H

#include "sweep/sweep.h"

#define BC_SWEEP_MAX_RIDES 1000000000000LL /* 1e12 */
#define BC_SWEEP_MAX_SHARDS 1000000L

typedef struct bc_sweep_axis {
    long long lo_u, step_u; /* integer units */
    long long n;            /* values: lo_u, lo_u + step_u, ... (n of them) */
    double scale;           /* units per value */
} bc_sweep_axis;

/* The values lo_u .. hi_u (inclusive) in steps of step_u: n = (hi - lo) /
 * step + 1 (rounded down, so hi itself is included when on the step).
 * Returns 0, or -EINVAL (hi < lo, step <= 0, scale <= 0). */
int bc_sweep_axis_init(bc_sweep_axis *ret, long long lo_u, long long hi_u, long long step_u,
                       double scale);

/* Value i (0 <= i < n) of the axis. */
double bc_sweep_axis_value(const bc_sweep_axis *a, long long i);

typedef struct bc_sweep_grid {
    bc_sweep_axis wagons;      /* scale 1; values 1 .. BC_SWEEP_MAX_WAGONS */
    bc_sweep_axis friction;    /* scale 1e6; values in (0, 1] */
    bc_sweep_axis traction_kn; /* scale 1e6 (kN); values > 0 */
    long long n_rides;
} bc_sweep_grid;

/* Check the axes' ranges and compute n_rides. 0 or -EINVAL (a value out of
 * range), -ERANGE (more than BC_SWEEP_MAX_RIDES rides). */
int bc_sweep_grid_init(bc_sweep_grid *ret, const bc_sweep_axis *wagons,
                       const bc_sweep_axis *friction, const bc_sweep_axis *traction_kn);

/* The inputs of ride 0 <= ride < n_rides (traction in newton). */
void bc_sweep_grid_ride(const bc_sweep_grid *g, long long ride, bc_sweep_ride_input *ret);

/* Shard index (1 .. count) of count (1 .. BC_SWEEP_MAX_SHARDS) over n_rides
 * (0 .. BC_SWEEP_MAX_RIDES): its first ride and number of rides. Returns 0
 * or -EINVAL. */
int bc_sweep_shard_range(long long n_rides, long index, long count, long long *ret_first,
                         long long *ret_n);

#endif
