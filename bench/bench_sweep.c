/* bench-sweep: speed of `bcurve sweep` (docs/sweep.md) on this machine.
 *
 * One-hour rides along sim-feeds/profiles/freight-1h.csv at dt = 0.1 s,
 * through the command's own runner (bc_sweep_job_run: simulation, CSV rows
 * of the rides and events tables, zstd level 3, written to a temporary
 * file), 740 rides per figure (74 friction values x 10 traction values).
 *
 *   rides_per_s           40-wagon rides per second on one thread (one core)
 *   rides_per_s_1wagon    1-wagon rides per second on one thread
 *   rides_per_s_threads   40-wagon rides per second on all online CPUs
 *   parallel_efficiency   rides_per_s_threads / (CPUs x rides_per_s)
 *   rides_per_s_no_skip   40-wagon rides per second with the released-brake
 *                         skip off (every wagon computed at every step)
 *   full_sweep_h          the 592,000-ride sweep on all CPUs, extrapolated:
 *                         a ride's cost is taken linear in its wagon count
 *                         (the per-step part plus a per-wagon part), so the
 *                         mean over 1..40 wagons (20.5 on average) is the
 *                         mean of the 1-wagon and 40-wagon costs; divided by
 *                         CPUs x parallel efficiency (measured now: on a
 *                         shared, loaded machine it is below 1).
 *   full_sweep_min_ideal_scaling  the same with efficiency 1. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "sweep/grid.h"
#include "sweep/profile.h"
#include "sweep/run.h"
#include "sweep/sweep.h"

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int load_profile(const char *path, bc_sweep_profile *ret)
{
    FILE *f = fopen(path, "rb");
    if (!f) {
        perror(path);
        return -1;
    }
    static char buf[1 << 16];
    size_t n = fread(buf, 1, sizeof buf, f);
    fclose(f);
    char err[BC_SWEEP_PROFILE_ERR_MAX];
    if (bc_sweep_profile_parse(buf, n, path, ret, err, sizeof err) < 0) {
        fprintf(stderr, "%s\n", err);
        return -1;
    }
    return 0;
}

/* Rides per second of n_wagons-wagon rides on threads threads. */
static double rate(const bc_sweep_profile *prof, const bc_sweep_pool *pool, int n_wagons,
                   int threads, int skip, long long *ret_bytes)
{
    bc_sweep_config cfg;
    bc_sweep_config_default(&cfg);
    cfg.skip_released = skip;
    bc_sweep_axis w, f, t;
    bc_sweep_axis_init(&w, n_wagons, n_wagons, 1, 1.0);
    bc_sweep_axis_init(&f, 50000, 780000, 10000, 1e6);
    bc_sweep_axis_init(&t, 200000000, 209000000, 1000000, 1e6);
    bc_sweep_grid g;
    bc_sweep_grid_init(&g, &w, &f, &t);
    FILE *out[2] = {tmpfile(), tmpfile()};
    if (!out[0] || !out[1]) {
        perror("tmpfile");
        exit(1);
    }
    bc_sweep_job job = {
        .cfg = &cfg,
        .profile = prof,
        .pool = pool,
        .grid = &g,
        .seed = 1,
        .first = 0,
        .n = skip ? g.n_rides : 74,
        .n_threads = threads,
        .zstd_level = 3,
        .out = {out[0], out[1], NULL},
    };
    char err[256];
    double t0 = now_s();
    if (bc_sweep_job_run(&job, err, sizeof err) < 0 || fflush(out[0]) || fflush(out[1])) {
        fprintf(stderr, "bench-sweep: %s\n", err);
        exit(1);
    }
    double el = now_s() - t0;
    *ret_bytes = (long long)(job.bytes[0] + job.bytes[1]);
    fclose(out[0]);
    fclose(out[1]);
    return (double)job.n / el;
}

int main(void)
{
    bc_sweep_profile *prof = malloc(sizeof *prof);
    bc_sweep_pool *pool = malloc(sizeof *pool);
    if (!prof || !pool ||
        load_profile(BC_SOURCE_DIR "/sim-feeds/profiles/freight-1h.csv", prof) < 0)
        return 1;
    bc_sweep_pool_init(pool, 1);
    long ncpu = sysconf(_SC_NPROCESSORS_ONLN);
    int cpus = ncpu < 1 ? 1 : (ncpu > BC_SWEEP_MAX_THREADS ? BC_SWEEP_MAX_THREADS : (int)ncpu);
    long long bytes40, bytes1, b;
    double r40 = rate(prof, pool, 40, 1, 1, &bytes40);
    double r1 = rate(prof, pool, 1, 1, 1, &bytes1);
    double rt = rate(prof, pool, 40, cpus, 1, &b);
    double rns = rate(prof, pool, 40, 1, 0, &b);
    double eff = rt / (cpus * r40);
    double mean_cost_s = 0.5 * (1.0 / r1 + 1.0 / r40);
    double full_s = 592000.0 * mean_cost_s / (cpus * eff);
    printf("rides_per_s: %.1f\n", r40);
    printf("rides_per_s_1wagon: %.1f\n", r1);
    printf("rides_per_s_threads: %.1f\n", rt);
    printf("threads: %d\n", cpus);
    printf("parallel_efficiency: %.3f\n", eff);
    printf("rides_per_s_no_skip: %.1f\n", rns);
    printf("wagon_steps_per_s_no_skip: %.3g\n", rns * 40.0 * 36000.0);
    printf("summary_bytes_per_ride: %.0f\n", 0.5 * (double)(bytes40 + bytes1) / 740.0);
    printf("full_sweep_h: %.3f\n", full_s / 3600.0);
    printf("full_sweep_min: %.1f\n", full_s / 60.0);
    /* the same with the threads scaling perfectly (an idle machine) */
    printf("full_sweep_min_ideal_scaling: %.1f\n", 592000.0 * mean_cost_s / cpus / 60.0);
    free(prof);
    free(pool);
    return 0;
}
