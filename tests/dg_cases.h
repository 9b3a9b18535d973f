/* Generated diagnosis cases shared by test_diagnose_suite and
 * bench-diagnose: the ADE 19 railcar (sim-feeds/trains/ade19.json) with
 * hidden effects, a nuisance mismatch and coloured noise, five training
 * runs and two held-out runs per case (docs/diagnose.md, "Proof"). */
#ifndef BC_TESTS_DG_CASES_H
#define BC_TESTS_DG_CASES_H

#include <stdint.h>

#include "diagnose/diagnose.h"

#define DG_CASE_RUNS 5
#define DG_CASE_HELD_OUT 2
#define DG_CASE_MAX_HIDDEN 2

/* How the training runs are written (dg_case.logger, bits): as loggers
 * do, each read back through the measured-run reader. */
enum {
    DG_LOG_SHIFT = 1,        /* epoch time origin (t + 1.7e9 s) */
    DG_LOG_REPEAT = 2,       /* the last stamp repeated, and one in the middle */
    DG_LOG_JITTER = 4,       /* uneven steps: 0.1 s +- 0.04 s, 10 % of the rows dropped */
    DG_LOG_NO_EMERGENCY = 8, /* no emergency column: braking= metadata instead */
    DG_LOG_CSV = 16,         /* written as text with ';', units and NaN cells, and parsed */
    DG_LOG_NO_PRESSURE = 32, /* no p_bc_bar column */
};

typedef struct dg_case {
    int n_hidden;
    int effect[DG_CASE_MAX_HIDDEN]; /* effect index */
    int param[DG_CASE_MAX_HIDDEN];  /* which parameter of it is set */
    double value[DG_CASE_MAX_HIDDEN];
    uint64_t seed;
    int logger;       /* DG_LOG_* bits: 0 the runs as synth writes them */
    int clean;        /* no noise and no nuisance mismatch: runs of the model itself */
    bc_effects extra; /* generic terms outside the library added to the truth */
    int vary;         /* hidden effect 0 takes value[0] + k vary_step in training run k */
    double vary_step;
} dg_case;

/* The runs of a case: training runs (noisy), held-out runs noisy and the
 * same held-out runs without noise (the truth). Returns 0 or a negative
 * code. Free with dg_case_runs_free. */
typedef struct dg_case_runs {
    bc_train *truth;
    bc_dg_run train[DG_CASE_RUNS];
    bc_dg_run held[DG_CASE_HELD_OUT];
    bc_dg_run held_truth[DG_CASE_HELD_OUT];
    double mass_factor, davis_factor;
} dg_case_runs;

/* One synthetic run of train `truth` (bc_dg_synth defaults otherwise),
 * reduced to a bc_dg_run; noisy 0: no noise; pressure 0: no p_bc_bar. */
int dg_case_run(const bc_train *truth, bc_brake_mode mode, double demand, double v0_kmh,
                uint64_t seed, int noisy, int pressure, bc_dg_run *ret);

/* The same written as a logger would (DG_LOG_* bits) and read back against
 * the model `base` (whose onset lead places a command found from the
 * onset); the reading errors are returned. */
int dg_case_run_logged(const bc_train *truth, const bc_train *base, bc_brake_mode mode,
                       double demand, double v0_kmh, uint64_t seed, int noisy, int logger,
                       bc_dg_run *ret);

int dg_case_make(const bc_train *base, const dg_case *c, dg_case_runs *ret);
void dg_case_runs_free(dg_case_runs *r);

#endif
