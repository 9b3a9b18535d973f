/* Running a range of sweep rides on threads and writing their tables in
 * ride order (docs/sweep.md). The rides are cut into blocks of a fixed
 * number of rides counted from the range's first ride; each worker thread
 * takes the next block, simulates it, renders its rows and compresses them
 * into one zstd frame per table; the calling thread writes the frames in
 * block order. A zstd file of concatenated frames is one valid zstd stream,
 * so the bytes written depend on the rides and the block size only, never
 * on the number of threads. */
#ifndef BC_SWEEP_RUN_H
#define BC_SWEEP_RUN_H

#include <stdint.h>
#include <stdio.h>

#include "sweep/grid.h"
#include "sweep/sweep.h"
#include "sweep/table.h"

#define BC_SWEEP_MAX_THREADS 256

typedef struct bc_sweep_job {
    /* inputs */
    const bc_sweep_config *cfg;
    const bc_sweep_profile *profile;
    const bc_sweep_pool *pool;
    const bc_sweep_grid *grid;
    uint64_t seed;
    long long first, n;      /* rides first .. first + n - 1 of the grid */
    int n_threads;           /* 1 .. BC_SWEEP_MAX_THREADS */
    long sample_every_steps; /* series every this many steps; 0: no series */
    int zstd_level;          /* 1 .. 19; 0: no compression (plain CSV) */
    FILE *out[BC_TABLES];    /* where each table goes; out[BC_TABLE_SERIES] may be NULL */
    /* called by the writing thread after each block (may be NULL) */
    void (*progress)(void *ctx, long long done, long long total);
    void *progress_ctx;
    /* results */
    long long rows[BC_TABLES];
    unsigned long long bytes[BC_TABLES]; /* bytes written, header included */
} bc_sweep_job;

/* Rides per block: 16, or 1 when the series is written (its rows are
 * large). */
long bc_sweep_job_block(const bc_sweep_job *job);

/* Run the job: write each table's header line and the rows of every ride.
 * Returns 0, or -ENOMEM, -EIO (a write failed; errno-style code from the
 * stream), -EINVAL (bad job, a ride that could not be set up) with a
 * one-line reason in err. */
int bc_sweep_job_run(bc_sweep_job *job, char *err, size_t errlen);

#endif
