/* The files of one sweep shard (docs/formats.md section 5, docs/sweep.md):
 *   DIR/rides/PART.csv[.zst], DIR/events/PART.csv[.zst],
 *   DIR/series/PART.csv[.zst] (with a sample interval), and
 *   DIR/manifest/PART.json, PART = part-IIIIII-of-NNNNNN.
 * The tables are written under a ".tmp" name and renamed when complete;
 * the manifest is written last, so a shard is done exactly when its
 * manifest exists (what a re-run on a cluster can test). */
#ifndef BC_TOOLS_SWEEP_MANIFEST_H
#define BC_TOOLS_SWEEP_MANIFEST_H

#include <stdio.h>

#include "sweep/grid.h"
#include "sweep/profile.h"
#include "sweep/run.h"
#include "sweep/sweep.h"

#define BC_SWEEP_PATH_MAX 4096

typedef struct bc_sweep_outputs {
    FILE *f[BC_TABLES];
    char path[BC_TABLES][BC_SWEEP_PATH_MAX]; /* final names */
    char rel[BC_TABLES][128];                /* names relative to DIR, for the manifest */
    char manifest[BC_SWEEP_PATH_MAX];
    int compressed;
} bc_sweep_outputs;

/* What the manifest records besides the tables. */
typedef struct bc_sweep_manifest {
    const bc_sweep_config *cfg;
    const bc_sweep_grid *grid;
    const bc_sweep_profile *profile;
    const char *profile_path;
    unsigned long long seed;
    long shard_i, shard_n;
    long long first, n;
    double sample_s;
    int zstd_level;
    const bc_sweep_job *job; /* row counts and bytes */
} bc_sweep_manifest;

/* Create DIR and its table directories and open the shard's temporary
 * table files (series only when with_series). 0, or -1 after a one-line
 * message on stderr naming the path. */
int bc_sweep_outputs_open(bc_sweep_outputs *o, const char *dir, long shard_i, long shard_n,
                          int compressed, int with_series);

/* Close and delete the temporary files (after a failed run). */
void bc_sweep_outputs_abort(bc_sweep_outputs *o);

/* Close the tables, rename them to their final names and write the
 * manifest. 0, or -1 after a one-line message on stderr. */
int bc_sweep_outputs_finish(bc_sweep_outputs *o, const bc_sweep_manifest *m);

#endif
