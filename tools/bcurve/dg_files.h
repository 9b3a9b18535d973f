/* The effect specifications of the command line of bcurve synth and
 * bcurve diagnose (the files they write are lib/io's: measured_csv.h,
 * train_file.h). */
#ifndef BC_TOOLS_DG_FILES_H
#define BC_TOOLS_DG_FILES_H

#include "physics/effects.h"

/* "NAME.KEY=VALUE" of the effect library (bcurve diagnose's names) into fx.
 * Returns 0 or -1 after printing a one-line error for `cmd`. */
int bc__dg_parse_effect(const char *cmd, const char *text, bc_effects *fx);

#endif
