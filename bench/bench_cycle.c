/* bench-cycle: compute time of the onboard cycle (lib/etcs/onboard.c: the
 * targets' curves and limits and the supervision) over 100,000 replayed
 * cycles of the bundled demo (sim-feeds/demo), and the wake-up jitter of a
 * real-time 100 ms loop on absolute CLOCK_MONOTONIC deadlines.
 *
 * The demo's odometry is replayed from its candump log through the DBC, as
 * brakecurved does; the 1,477 cycles of the demo are repeated (the train's
 * position restarts) until 100,000 cycles have run. Each cycle's compute
 * time is measured with CLOCK_MONOTONIC around bc_onboard_cycle. A second
 * set runs the same cycles with 10 targets (the demo's track with 8 more
 * MRSP decreases). Output lines: `NAME: VALUE`; compare the jitter with
 * `cyclictest -m -p 0 -i 100000 -l 100` (rt-tests 2.x: clock_nanosleep is its
 * default; -n is gone) on the same machine. */
#define _GNU_SOURCE
#include <sched.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "etcs/onboard.h"
#include "gamma/gamma_physics.h"
#include "io/bcframes.h"
#include "io/candump.h"
#include "io/scenario.h"
#include "io/train_file.h"
#include "physics/units.h"
#include "platform/clock.h"

#define CYCLES 100000
#define MAX_DEMO 4096

static int64_t now_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (int64_t)ts.tv_sec * 1000000000 + ts.tv_nsec;
}

static void die(const char *what)
{
    fprintf(stderr, "bench-cycle: %s\n", what);
    exit(1);
}

/* The odometry of each 100 ms cycle of the demo: the last frames before it. */
typedef struct sample {
    double v, a, front;
} sample;

static int load_demo(sample *out)
{
    char err[512];
    static bc_dbc db;
    bc_bcframes bf;
    if (bc_dbc_read(BC_SOURCE_DIR "/sim-feeds/can/brakecurve.dbc", &db, err, sizeof err) < 0 ||
        bc_bcframes_init(&bf, &db, err, sizeof err) < 0)
        die(err);
    FILE *f = fopen(BC_SOURCE_DIR "/sim-feeds/demo/demo.candump", "r");
    if (!f)
        die("cannot open sim-feeds/demo/demo.candump");
    bc_candump_reader r;
    bc_candump_reader_init_file(&r, f, "demo.candump");
    bc_can_frame fr;
    int n = 0;
    int64_t t0 = -1;
    sample cur = {0, 0, 0};
    while (bc_candump_reader_next(&r, &fr) == 1) {
        if (t0 < 0)
            t0 = fr.t_us;
        int cycle = (int)((fr.t_us - t0) / 100000);
        while (n < cycle && n < MAX_DEMO)
            out[n++] = cur;
        bc_odometry_frame o;
        bc_position_frame p;
        if (bc_bcframes_decode_odometry(&bf, &fr, &o) == 0) {
            cur.v = o.speed_mps;
            cur.a = o.acceleration_mps2;
        } else if (bc_bcframes_decode_position(&bf, &fr, &p) == 0) {
            cur.front = p.front_position_m;
        }
    }
    fclose(f);
    return n;
}

static bc_scenario *demo_scenario(int extra_targets)
{
    char err[512];
    static bc_scenario sc;
    if (bc_scenario_read(BC_SOURCE_DIR "/sim-feeds/demo/demo-scenario.json", &sc, err, sizeof err) <
        0)
        die(err);
    bc_train *t = malloc(sizeof *t);
    bc_gamma_physics *g = malloc(sizeof *g);
    if (!t || !g ||
        bc_train_file_read(BC_SOURCE_DIR "/sim-feeds/trains/korail-7600-20flat.json", NULL, 0, t,
                           err, sizeof err) < 0)
        die(err);
    bc_gamma_physics_params p;
    bc_gamma_physics_params_default(&p);
    p.v_max_mps = sc.train.max_speed_mps;
    p.seed = 1;
    int level;
    if (bc_gamma_physics_derive(t, &p, g) < 0 || bc_gamma_level_index(99.9, &level) < 0 ||
        bc_gamma_physics_apply(g, level, t->length_m, &sc.train) < 0)
        die("cannot derive the demo train's braking model");
    free(t);
    free(g);
    if (extra_targets) {
        /* 100 km/h falling by 5 km/h every 200 m from 1000 m (8 decreases),
         * then 40 km/h at 3000 m: with the EoA, 10 targets ahead at start */
        bc_track *tr = &sc.track;
        tr->n_mrsp = 0;
        tr->mrsp[tr->n_mrsp++] = (bc_mrsp_elem){0.0, bc_kmh_to_mps(100.0)};
        for (int i = 1; i <= 8; i++)
            tr->mrsp[tr->n_mrsp++] =
                (bc_mrsp_elem){800.0 + 200.0 * i, bc_kmh_to_mps(100.0 - 5.0 * i)};
        tr->mrsp[tr->n_mrsp++] = (bc_mrsp_elem){3000.0, bc_kmh_to_mps(40.0)};
    }
    return &sc;
}

static int cmp_i64(const void *a, const void *b)
{
    int64_t x = *(const int64_t *)a, y = *(const int64_t *)b;
    return (x > y) - (x < y);
}

static void run(const char *label, const bc_scenario *sc, const sample *demo, int n_demo)
{
    bc_onboard *ob = malloc(sizeof *ob);
    int64_t *us = malloc(CYCLES * sizeof *us);
    if (!ob || !us || bc_onboard_init(ob, sc, NULL) < 0)
        die("onboard init");
    int max_targets = 0;
    for (int k = 0; k < CYCLES; k++) {
        const sample *s = &demo[k % n_demo];
        if (k % n_demo == 0 && bc_onboard_init(ob, sc, NULL) < 0)
            die("onboard init");
        bc_onboard_inputs in = {.t_s = 0.1 * k,
                                .have_odometry = true,
                                .odometry_t_s = 0.1 * k,
                                .v_mps = s->v,
                                .a_mps2 = s->a,
                                .front_m = s->front,
                                .over_m = 1.0,
                                .under_m = 1.0};
        bc_onboard_output o;
        int64_t t0 = now_ns();
        bc_onboard_cycle(ob, &in, &o);
        us[k] = now_ns() - t0;
        if (o.n_targets > max_targets)
            max_targets = o.n_targets;
    }
    qsort(us, CYCLES, sizeof *us, cmp_i64);
    printf("%scycle_us_median: %.1f\n", label, (double)us[CYCLES / 2] / 1e3);
    printf("%scycle_us_p99: %.1f\n", label, (double)us[CYCLES * 99 / 100] / 1e3);
    printf("%scycle_us_max: %.1f\n", label, (double)us[CYCLES - 1] / 1e3);
    printf("%smax_targets: %d\n", label, max_targets);
    free(us);
    free(ob);
}

static void jitter(void)
{
    struct bc_clock clk;
    bc_clock_init_monotonic(&clk);
    struct bc_jitter j;
    bc_jitter_init(&j);
    int64_t next = bc_clock_now_ns(&clk);
    for (int i = 0; i < 50; i++) {
        next += 100000000;
        int64_t late;
        bc_clock_sleep_until_measured(&clk, next, &j, &late);
    }
    printf("wakeup_jitter_us_mean: %.1f\n", (double)bc_jitter_mean_ns(&j) / 1e3);
    printf("wakeup_jitter_us_max: %.1f\n", (double)j.max_late_ns / 1e3);
}

int main(void)
{
    cpu_set_t one;
    CPU_ZERO(&one);
    CPU_SET(0, &one);
    if (sched_setaffinity(0, sizeof one, &one) < 0)
        fprintf(stderr, "bench-cycle: could not pin to core 0\n");
    static sample demo[MAX_DEMO];
    int n = load_demo(demo);
    if (n < 10)
        die("demo log too short");
    printf("demo_cycles: %d\n", n);
    run("", demo_scenario(0), demo, n);
    run("ten_targets_", demo_scenario(1), demo, n);
    jitter();
    return 0;
}
