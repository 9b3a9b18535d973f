/* Speed profile of a sweep ride (docs/model.md section 8: "train ride driven by a
 * speed profile, max speed over time"; format in docs/sweep.md).
 *
 * The file is text, CSV:
 *
 *   # comments and blank lines are ignored
 *   t_s,v_max_kmh
 *   0,60
 *   300,80
 *
 * The header names the two columns; each row starts a piece: from t_s on
 * the maximum speed is v_max_kmh until the next row's t_s (a step, no
 * ramp); the last row holds to the end of the ride. The first row has
 * t_s = 0, times increase strictly, 0 <= v_max_kmh <= 400. Speeds are km/h
 * in the file (the edge) and m/s inside. */
#ifndef BC_SWEEP_PROFILE_H
#define BC_SWEEP_PROFILE_H

#include <stddef.h>

#define BC_SWEEP_PROFILE_MAX 4096
#define BC_SWEEP_PROFILE_MAX_KMH 400.0
/* Long enough for any message of bc_sweep_profile_parse (the name is cut). */
#define BC_SWEEP_PROFILE_ERR_MAX 512

typedef struct bc_sweep_profile {
    int n;
    double t_s[BC_SWEEP_PROFILE_MAX];
    double v_max_mps[BC_SWEEP_PROFILE_MAX];
} bc_sweep_profile;

/* Parse len bytes of text (need not be NUL-terminated). name is used in
 * messages only. Returns 0, or -EINVAL with "NAME:LINE: reason" in err
 * (naming the field, the bad value and what was expected), *ret partly
 * written. */
int bc_sweep_profile_parse(const char *text, size_t len, const char *name, bc_sweep_profile *ret,
                           char *err, size_t errlen);

/* The limit at time t_s >= 0 [m/s] (binary search; the ride keeps a cursor
 * instead). */
double bc_sweep_profile_limit_mps(const bc_sweep_profile *p, double t_s);

#endif
