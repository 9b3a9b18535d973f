/* bench-diagnose: wall time of one `bcurve diagnose` of 5 runs on one core
 * (the goal: at most 10 s), over generated ADE 19 cases
 * (tests/dg_cases.c): no effect, and each effect of the library at a
 * medium magnitude, every case with coloured noise and a nuisance
 * mismatch. Output lines `NAME: VALUE`: diagnose_5runs_s_median,
 * diagnose_5runs_s_max, simulations_per_diagnosis_median, and per case
 * diagnose_s_<effect>, diagnose_5runs_cpu_s_median / _max (CPU time of the
 * process: what a shared machine does not inflate); then
 * diagnose_korail_4runs_s and _cpu_s: the KORAIL 7600 + 20
 * flat wagons (sim-feeds/trains/korail-7600-20flat.json), four runs
 * (emergency 60 and 90 km/h, full service 70, service 0.7 from 100) with
 * the default coloured noise and no effect (the goal: 5 s). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "dg_cases.h"
#include "io/train_file.h"

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

/* CPU time of this process: the figure that does not depend on what
 * else runs on a shared machine. */
static double cpu_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

static int cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static int korail(void)
{
    static bc_train k;
    char err[512];
    if (bc_train_file_read(BC_SOURCE_DIR "/sim-feeds/trains/korail-7600-20flat.json", NULL, 0, &k,
                           err, sizeof err) < 0) {
        fprintf(stderr, "bench-diagnose: %s\n", err);
        return 1;
    }
    static const struct {
        bc_brake_mode mode;
        double demand, v0_kmh;
    } runs[] = {{BC_BRAKE_EMERGENCY, 1.0, 60},
                {BC_BRAKE_EMERGENCY, 1.0, 90},
                {BC_BRAKE_SERVICE, 1.0, 70},
                {BC_BRAKE_SERVICE, 0.7, 100}};
    bc_dg_run r[4];
    for (int i = 0; i < 4; i++) {
        if (dg_case_run(&k, runs[i].mode, runs[i].demand, runs[i].v0_kmh, 91 + (uint64_t)i, 1, 1,
                        &r[i]) < 0) {
            fprintf(stderr, "bench-diagnose: KORAIL run %d could not be generated\n", i);
            return 1;
        }
    }
    bc_dg_result *res = calloc(1, sizeof *res);
    if (!res)
        return 1;
    bc_dg_options opt;
    bc_dg_options_default(&opt);
    double t0 = now_s(), c0 = cpu_s();
    int rc = bc_dg_diagnose(&k, r, 4, &opt, res);
    double dt = now_s() - t0, dc = cpu_s() - c0;
    if (rc == 0) {
        printf("diagnose_korail_4runs_s: %.3f\n", dt);
        printf("diagnose_korail_4runs_cpu_s: %.3f\n", dc);
        printf("diagnose_korail_4runs_verdict: %s\n", bc_dg_verdict_name(res->verdict));
    } else {
        fprintf(stderr, "bench-diagnose: the KORAIL diagnosis failed (%d)\n", rc);
    }
    free(res);
    for (int i = 0; i < 4; i++)
        bc_dg_run_free(&r[i]);
    return rc < 0 ? 1 : 0;
}

int main(void)
{
    static bc_train base;
    char err[512];
    if (bc_train_file_read(BC_SOURCE_DIR "/sim-feeds/trains/ade19.json", NULL, 0, &base, err,
                           sizeof err) < 0) {
        fprintf(stderr, "bench-diagnose: %s\n", err);
        return 1;
    }
    static const struct {
        const char *name;
        double value;
    } cases[] = {{NULL, 0.0},
                 {"friction_fade", 0.2},
                 {"low_adhesion", 0.08},
                 {"brake_delay", 0.6},
                 {"pressure_shortfall", 0.15},
                 {"gradient", -8.0},
                 {"running_resistance", 20.0}};
    enum { N = sizeof cases / sizeof cases[0] };
    double secs[N], sims[N], cpus[N];
    bc_dg_result *res = calloc(1, sizeof *res);
    if (!res)
        return 1;
    for (int i = 0; i < N; i++) {
        dg_case c;
        memset(&c, 0, sizeof c);
        c.seed = 777 + (uint64_t)i;
        if (cases[i].name) {
            c.n_hidden = 1;
            c.effect[0] = bc_dg_effect_find(cases[i].name);
            c.value[0] = cases[i].value;
        }
        dg_case_runs r;
        if (dg_case_make(&base, &c, &r) < 0) {
            fprintf(stderr, "bench-diagnose: case %d could not be generated\n", i);
            return 1;
        }
        bc_dg_options opt;
        bc_dg_options_default(&opt);
        double t0 = now_s(), c0 = cpu_s();
        int rc = bc_dg_diagnose(&base, r.train, DG_CASE_RUNS, &opt, res);
        secs[i] = now_s() - t0;
        cpus[i] = cpu_s() - c0;
        sims[i] = res->simulations;
        dg_case_runs_free(&r);
        if (rc < 0) {
            fprintf(stderr, "bench-diagnose: case %d failed (%d)\n", i, rc);
            return 1;
        }
        printf("diagnose_s_%s: %.3f\n", cases[i].name ? cases[i].name : "none", secs[i]);
    }
    free(res);
    double max = 0.0;
    for (int i = 0; i < N; i++)
        max = secs[i] > max ? secs[i] : max;
    qsort(secs, N, sizeof secs[0], cmp);
    qsort(sims, N, sizeof sims[0], cmp);
    qsort(cpus, N, sizeof cpus[0], cmp);
    printf("diagnose_5runs_cpu_s_median: %.3f\n", cpus[N / 2]);
    printf("diagnose_5runs_cpu_s_max: %.3f\n", cpus[N - 1]);
    printf("diagnose_5runs_s_median: %.3f\n", secs[N / 2]);
    printf("diagnose_5runs_s_max: %.3f\n", max);
    printf("simulations_per_diagnosis_median: %.0f\n", sims[N / 2]);
    return korail();
}
