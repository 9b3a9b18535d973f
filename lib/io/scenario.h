/* Scenario files (`"format": "brakecurve-scenario/1"`, JSON): one ETCS
 * braking-to-target situation, specified in docs/scenario.md (the
 * authoritative format; the model behind the fields is docs/etcs.md).
 *
 * Reading validates everything docs/scenario.md requires and fills in every
 * default: km/h are converted to m/s once, here (step keys included), absent
 * national values take their A.3.2 defaults, an absent nominal rotating mass
 * and a null A_NVMAXREDADHn become NaN. Besides the rules of docs/scenario.md the
 * reader checks the data ranges below (SUBSET-026 A.3.11 / 7.5 where they
 * give one):
 *   length_m (0, 4095], max_speed_kmh (0, 600], speeds in km/h [0, 600]
 *   (MRSP, target and fixed release speeds > 0), locations +-1e7 m,
 *   gradients +-255 permille, decelerations (0, 10] m/s^2, Kn+/Kn- [0, 10],
 *   Kwet_rst (0, 1], other factors > 0, times >= 0, t_react_s <= t_build_up_s,
 *   antenna_offset_m <= length_m, rotating_mass_nominal_pct [0, 100],
 *   M_NVAVADH [0, 1], Q_NVLOCACC / q_locacc_m [0, 63] m, a_est_mps2 [-10, 10];
 *   the a/b form of kv_int only for passenger_P, A_NVP12 < A_NVP23;
 *   reduced_adhesion to_m >= from_m; track.special_brake_inhibition only for a
 *   gamma train with gamma.inhibited; an "mrsp" target needs an MRSP entry
 *   starting at location_m where the MRSP (with max_speed_kmh) drops to
 *   speed_kmh; onboard release speed: t41_s required in level 1.
 *
 * Errors: one line "FILE: JSON.PATH: reason (expected ...)" in err, e.g.
 *   "s.json: train.gamma.emergency.steps[2].v_from_kmh: not increasing (50 after
 *   80) (expected ...)"
 * (the CLI prefixes "bcurve: "); syntax errors give "FILE: line L, column C:
 * invalid JSON: ...". */
#ifndef BC_IO_SCENARIO_H
#define BC_IO_SCENARIO_H

#include <stddef.h>

#include "etcs/model.h"

/* Read the scenario file at path. Returns 0, or a negative errno: -ENOENT
 * (and the other errors of fopen/read) for an unreadable file, -EINVAL for
 * invalid JSON, an unknown key, a missing field, a wrong type or a violated
 * rule, -ERANGE for a value outside its range (including the conversion
 * model limits of a lambda train), -ENOMEM. On failure ret is untouched and
 * err (if errlen > 0) holds the message. name/source longer than
 * BC_ETCS_NAME_MAX - 1 bytes are truncated silently (on a UTF-8 boundary). */
int bc_scenario_read(const char *path, bc_scenario *ret, char *err, size_t errlen);

/* Same from len bytes of text; name stands for the file in messages
 * ("<input>" if NULL). */
int bc_scenario_parse(const char *text, size_t len, const char *name, bc_scenario *ret, char *err,
                      size_t errlen);

#endif
