/* The signal time line of a measured run (docs/formats.md, measured-run
 * CSV): the values a feed sends every period, as CAN frames or DDS input
 * samples, so that a recorded or simulated stop drives the daemon (`bcurve
 * feed`; its help text is the user's documentation of the rules).
 *
 * Time tau runs from the first period (tau 0). Run time t is
 * t0 - cruise_s + tau, t0 the run's first row:
 *   - before t0 the train cruises at v0 (the speed at t0) from start_m:
 *     acceleration 0, brake pipe released (500 kPa), cylinder 0, no
 *     emergency;
 *   - from t0 to the last row every signal is interpolated linearly
 *     between the rows that measured it (empty cells are skipped; before
 *     its first and after its last measured row a signal is held):
 *     speed v_mps; acceleration a_mps2, else the slope of v_mps; front
 *     position start_m + v0 cruise_s + (s_m(t) - s_m(t0)), without s_m the
 *     exact integral of the interpolated speed; brake pipe 100 p_bp_bar
 *     kPa, else 500; cylinder 100 p_bc_bar kPa, else 0; emergency the last
 *     row's at or before t (not interpolated), else 0;
 *   - after the last row its state is held (acceleration 0) for
 *     BC_TIMELINE_HOLD_S.
 * The confidence interval of the front position is the configured
 * constant, else 1 m + 1 % of the distance travelled since tau 0.
 *
 * Queries must come at non-decreasing tau (a cursor per signal); rewind to
 * start again. The time line allocates at init (one copy of each measured
 * column), nothing per query. */
#ifndef BC_IO_TIMELINE_H
#define BC_IO_TIMELINE_H

#include <stddef.h>
#include <stdint.h>

#include "io/measured_csv.h"

#define BC_TIMELINE_HOLD_S 2.0            /* the last state is repeated this long */
#define BC_TIMELINE_MAX_DURATION_S 1.0e6  /* cruise + run + hold: microseconds fit int64 */
#define BC_TIMELINE_RELEASED_BP_KPA 500.0 /* brake pipe without p_bp_bar and while cruising */
#define BC_TIMELINE_CONF_BASE_M 1.0       /* default confidence: 1 m ... */
#define BC_TIMELINE_CONF_PER_M 0.01       /* ... + 1 % of the distance since tau 0 */

typedef struct bc_timeline_config {
    double start_m;  /* front position at tau 0 [m] */
    double cruise_s; /* seconds at constant speed before the run, >= 0 */
    int have_over, have_under;
    double over_m, under_m; /* constant confidence interval [m] when have_* */
} bc_timeline_config;

/* The signals at one time. */
typedef struct bc_timeline_signals {
    double v_mps, a_mps2, front_m;
    double over_m, under_m; /* confidence interval of front_m */
    double bp_kpa, bc_kpa;  /* brake pipe, brake cylinder */
    uint8_t emergency;      /* 0 or 1 */
} bc_timeline_signals;

/* The measured samples of one column, NaN rows left out, and a cursor. */
typedef struct bc_timeline_channel {
    double *t, *x;
    size_t n, i;
} bc_timeline_channel;

typedef struct bc_timeline {
    bc_timeline_config cfg;
    bc_timeline_channel v, s, a, bp, bc, em;
    double *v_int;     /* integral of v from its first sample to sample k (no s_m) */
    double t0, t_last; /* first and last row */
    double v0, s0;     /* speed and distance at t0 */
} bc_timeline;

/* Cruise + run + hold [s] of a run with at least one row. */
double bc_timeline_duration_s(const bc_measured_run *run, double cruise_s);

/* The number of periods of period_us > 0 that cover the duration, the
 * first at tau 0 and the last at or before its end: floor(duration in
 * whole microseconds / period_us) + 1. */
uint64_t bc_timeline_periods(double duration_s, int64_t period_us);

/* Build the time line of run under cfg. Returns 0 (release with
 * bc_timeline_free), -EINVAL (NULL, no rows, cruise_s < 0 or not finite),
 * -ENODATA (no row has a speed), -ENOMEM; *ret is then cleared (freeing it
 * is safe). */
int bc_timeline_init(bc_timeline *ret, const bc_measured_run *run, const bc_timeline_config *cfg);

/* The signals tau seconds after the first period; tau must not decrease
 * between calls (since init or the last rewind). */
bc_timeline_signals bc_timeline_at(bc_timeline *tl, double tau);

/* Back to tau 0. */
void bc_timeline_rewind(bc_timeline *tl);

/* Release the copies and clear *tl (safe on a cleared one). */
void bc_timeline_free(bc_timeline *tl);

#endif
