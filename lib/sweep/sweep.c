/* One ride of the data-generation study (sweep.h, docs/sweep.md). The
 * per-wagon loop is written for the vectoriser: structure of arrays, no
 * branch that depends on a wagon (the clamps are min/max), no allocation,
 * and sums in four explicit lanes so that the order of the additions, and
 * so every bit of the result, is the same whether or not the compiler
 * vectorises it. */
#include "sweep/sweep.h"

#include <errno.h>
#include <math.h>
#include <stddef.h>
#include <string.h>

#include "physics/units.h"
#include "stats/rng.h"

void bc_sweep_pool_init(bc_sweep_pool *ret, uint64_t seed)
{
    bc_rng rng;
    bc_rng_seed(&rng, seed);
    const double n_masses =
        (BC_SWEEP_MASS_MAX_KG - BC_SWEEP_MASS_MIN_KG) / BC_SWEEP_MASS_STEP_KG + 1.0; /* 781 */
    for (int i = 0; i < BC_SWEEP_POOL_SIZE; i++) {
        double um = bc_rng_uniform(&rng);
        double ue = bc_rng_uniform(&rng);
        ret->wagon[i].mass_kg = BC_SWEEP_MASS_MIN_KG + BC_SWEEP_MASS_STEP_KG * floor(um * n_masses);
        ret->wagon[i].efficiency =
            BC_SWEEP_EFFICIENCY_MIN + (BC_SWEEP_EFFICIENCY_MAX - BC_SWEEP_EFFICIENCY_MIN) * ue;
    }
}

bc_sweep_physics bc_sweep_physics_default(void)
{
    bc_sweep_physics p = {
        .wagon_length_m = 18.0,
        .propagation_mps = 250.0,
        .p_running_bar = 5.0,
        .p_full_service_bar = 3.5,
        .p_cyl_max_bar = 3.8,
        .p_approach_bar = 0.3,
        .cyl_fill_s = 4.0,
        .cyl_release_s = 17.0,
        .a_brake_full_mps2 = 1.0,
        .rotating_mass_frac = 0.06,
        .res_a_permille = 1.5,
        .res_c_permille_h2_km2 = 0.0003,
        .k_brake_bar_per_mps = 0.5,
        .k_trac_per_s = 0.5,
    };
    return p;
}

void bc_sweep_config_default(bc_sweep_config *ret)
{
    if (!ret)
        return;
    ret->phys = bc_sweep_physics_default();
    ret->dt_s = 0.1;
    ret->duration_s = 3600.0;
    ret->adhesion = BC_ADHESION_NONE;
    ret->skip_released = 1;
}

/* Longest pipe delay of a 40-wagon train in steps. */
static double max_delay_steps(const bc_sweep_config *c)
{
    return (BC_SWEEP_MAX_WAGONS - 1) * c->phys.wagon_length_m / c->phys.propagation_mps / c->dt_s;
}

static int positive(double x)
{
    return isfinite(x) && x > 0.0;
}

int bc_sweep_config_check(const bc_sweep_config *c)
{
    if (!c)
        return -EINVAL;
    const bc_sweep_physics *p = &c->phys;
    if (!positive(p->wagon_length_m) || !positive(p->propagation_mps) ||
        !positive(p->p_running_bar) || !(p->p_full_service_bar >= 0.0) ||
        !(p->p_full_service_bar < p->p_running_bar) || !positive(p->p_cyl_max_bar) ||
        !(p->p_approach_bar >= 0.0 && p->p_approach_bar < p->p_cyl_max_bar) ||
        !positive(p->cyl_fill_s) || !positive(p->cyl_release_s) ||
        !positive(p->a_brake_full_mps2) || !(p->rotating_mass_frac >= 0.0) ||
        !(p->res_a_permille >= 0.0) || !(p->res_c_permille_h2_km2 >= 0.0) ||
        !positive(p->k_brake_bar_per_mps) || !positive(p->k_trac_per_s))
        return -EINVAL;
    if (!(c->dt_s >= 1e-3 && c->dt_s <= 1.0) || !(c->duration_s > 0.0 && c->duration_s <= 1e6))
        return -EINVAL;
    if (c->duration_s / c->dt_s > 1e9)
        return -EINVAL;
    if (!(max_delay_steps(c) + 2.0 < (double)BC_SWEEP_HISTORY))
        return -EINVAL;
    if (c->adhesion < BC_ADHESION_NONE || c->adhesion >= BC_ADHESION_MODELS)
        return -EINVAL;
    return 0;
}

/* The consist's generator: seeded from (seed, n, mu, F_max) only, so that a
 * ride gives the same train in any shard, sub-range or thread. */
static uint64_t ride_seed(uint64_t seed, const bc_sweep_ride_input *in)
{
    uint64_t st = seed;
    uint64_t h = bc_splitmix64(&st) ^ (uint64_t)in->n_wagons;
    st = h;
    h = bc_splitmix64(&st) ^ (uint64_t)llround(in->mu * 1e6);
    st = h;
    h = bc_splitmix64(&st) ^ (uint64_t)llround(in->f_trac_max_n * 1e3);
    st = h;
    return bc_splitmix64(&st);
}

/* Controller, pipe, cylinders and forces at the current step (time and
 * speed already set): docs/model.md sections 3, 5 and 8. */
static void forces_now(bc_sweep_ride *r);

int bc_sweep_ride_init(bc_sweep_ride *ret, const bc_sweep_config *cfg,
                       const bc_sweep_profile *profile, const bc_sweep_pool *pool,
                       const bc_sweep_ride_input *in, uint64_t seed)
{
    if (!ret || !cfg || !profile || !pool || !in || bc_sweep_config_check(cfg) < 0)
        return -EINVAL;
    if (profile->n < 1 || profile->n > BC_SWEEP_PROFILE_MAX || profile->t_s[0] != 0.0)
        return -EINVAL;
    if (in->n_wagons < 1 || in->n_wagons > BC_SWEEP_MAX_WAGONS || !(in->mu > 0.0) ||
        !(in->mu <= 1.0) || !positive(in->f_trac_max_n))
        return -EINVAL;
    /* the constant limit needs no model; Bochet (explicit mu0) only checks
     * mu there */
    bc_adhesion adh;
    if (bc_adhesion_init(&adh,
                         cfg->adhesion == BC_ADHESION_NONE ? BC_ADHESION_BOCHET : cfg->adhesion,
                         in->mu) < 0)
        return -EINVAL;

    bc_sweep_ride *r = ret;
    memset(r, 0, sizeof *r);
    r->cfg = *cfg;
    r->profile = profile;
    r->in = *in;
    r->adh = adh;
    const bc_sweep_physics *p = &r->cfg.phys;
    r->n_pad = (in->n_wagons + 3) / 4 * 4;
    r->n_steps = lround(cfg->duration_s / cfg->dt_s);
    if (r->n_steps < 1)
        r->n_steps = 1;

    /* partial Fisher-Yates over the pool's indices */
    bc_rng rng;
    bc_rng_seed(&rng, ride_seed(seed, in));
    int idx[BC_SWEEP_POOL_SIZE];
    for (int i = 0; i < BC_SWEEP_POOL_SIZE; i++)
        idx[i] = i;
    double eff_sum = 0.0;
    for (int k = 0; k < in->n_wagons; k++) {
        int left = BC_SWEEP_POOL_SIZE - k;
        int j = k + (int)floor(bc_rng_uniform(&rng) * left);
        int t = idx[k];
        idx[k] = idx[j];
        idx[j] = t;
        const bc_sweep_wagon *w = &pool->wagon[idx[k]];
        r->mass_kg_k[k] = w->mass_kg;
        r->efficiency_k[k] = w->efficiency;
        r->weight_n[k] = w->mass_kg * BC_G_MPS2;
        r->gain_n_per_bar[k] = w->efficiency * w->mass_kg * p->a_brake_full_mps2 /
                               (p->p_cyl_max_bar - p->p_approach_bar);
        r->mass_kg += w->mass_kg;
        eff_sum += w->efficiency;
        double lag = k * p->wagon_length_m / p->propagation_mps / cfg->dt_s;
        r->lag_steps[k] = (int)floor(lag);
        r->lag_frac[k] = lag - floor(lag);
        if (r->lag_steps[k] > r->max_lag)
            r->max_lag = r->lag_steps[k];
    }
    /* padding behaves like the front wagon (same cylinder) with no force */
    for (int k = in->n_wagons; k < BC_SWEEP_MAX_WAGONS; k++) {
        r->lag_steps[k] = 0;
        r->lag_frac[k] = 0.0;
    }
    r->efficiency_mean = eff_sum / in->n_wagons;
    r->mass_e_kg = r->mass_kg * (1.0 + p->rotating_mass_frac);
    const double mg = r->mass_kg * BC_G_MPS2;
    r->davis.a_n = mg * p->res_a_permille / 1000.0;
    r->davis.b_n_per_mps = 0.0;
    r->davis.c_n_per_mps2 = mg * p->res_c_permille_h2_km2 * 3.6 * 3.6 / 1000.0;

    for (int i = 0; i < BC_SWEEP_HISTORY; i++)
        r->history_bar[i] = p->p_running_bar;
    for (int k = 0; k < BC_SWEEP_MAX_WAGONS; k++)
        r->p_bp_bar[k] = p->p_running_bar;

    r->sum.mass_kg = r->mass_kg;
    r->sum.efficiency_mean = r->efficiency_mean;
    forces_now(r);
    return 0;
}

static void controller(bc_sweep_ride *r)
{
    const bc_sweep_physics *p = &r->cfg.phys;
    const bc_sweep_profile *pr = r->profile;
    while (r->profile_i + 1 < pr->n && pr->t_s[r->profile_i + 1] <= r->t_s)
        r->profile_i++;
    r->v_limit_mps = pr->v_max_mps[r->profile_i];
    r->mu_now = r->cfg.adhesion == BC_ADHESION_NONE ? r->in.mu
                                                    : bc_adhesion_mu_unchecked(&r->adh, r->v_mps);
    const double e = r->v_mps - r->v_limit_mps;
    r->trac_limited = 0;
    if (e > 0.0) {
        /* overspeed: vent the pipe in proportion, no traction */
        double dp = p->k_brake_bar_per_mps * e;
        const double span = p->p_running_bar - p->p_full_service_bar;
        dp = dp > span ? span : dp;
        r->p_cmd_bar = p->p_running_bar - dp;
        r->f_trac_n = 0.0;
    } else {
        /* underspeed (or on the limit): pipe at running pressure, traction
         * in proportion, at most F_max and the adhesion limit mu M g */
        r->p_cmd_bar = p->p_running_bar;
        double f = r->mass_e_kg * p->k_trac_per_s * -e;
        f = f > r->in.f_trac_max_n ? r->in.f_trac_max_n : f;
        const double cap = r->mu_now * r->mass_kg * BC_G_MPS2;
        if (f > cap) {
            f = cap;
            r->trac_limited = 1;
        }
        r->f_trac_n = f;
    }
}

/* Pipe pressure at every wagon (the front command delayed by 18 k m /
 * 250 m/s, linear between steps), cylinder pressure towards its target
 * with the fill and release rate limits, brake force limited by adhesion.
 * h0 + f (h1 - h0) is exactly h0 when both samples are equal, which makes
 * the released steps exact zeros (what skip_released relies on). */
static void wagons_now(bc_sweep_ride *r)
{
    const bc_sweep_physics *p = &r->cfg.phys;
    const int n = r->n_pad;
    const unsigned mask = BC_SWEEP_HISTORY - 1;
    const unsigned j = (unsigned)((unsigned long)r->step & mask);
    const double *h = r->history_bar;
    double *restrict pbp = r->p_bp_bar;
    for (int k = 0; k < n; k++) {
        unsigned i0 = (j - (unsigned)r->lag_steps[k]) & mask;
        double h0 = h[i0], h1 = h[(i0 - 1u) & mask];
        pbp[k] = h0 + r->lag_frac[k] * (h1 - h0);
    }
    const double p_run = p->p_running_bar;
    const double inv_span = 1.0 / (p->p_running_bar - p->p_full_service_bar);
    const double pmax = p->p_cyl_max_bar, p0 = p->p_approach_bar;
    const double fill = pmax / p->cyl_fill_s * r->cfg.dt_s;
    const double rel = pmax / p->cyl_release_s * r->cfg.dt_s;
    const double mu = r->mu_now;
    double *restrict pc = r->p_bc_bar;
    double *restrict fk = r->f_brake_n;
    const double *restrict gain = r->gain_n_per_bar;
    const double *restrict weight = r->weight_n;
    for (int k = 0; k < n; k++) {
        double x = (p_run - pbp[k]) * inv_span;
        x = x < 0.0 ? 0.0 : x;
        x = x > 1.0 ? 1.0 : x;
        double d = x * pmax - pc[k];
        d = d > fill ? fill : d;
        d = d < -rel ? -rel : d;
        const double pk = pc[k] + d;
        pc[k] = pk;
        double f = gain[k] * (pk - p0);
        f = f < 0.0 ? 0.0 : f;
        const double cap = mu * weight[k];
        fk[k] = f > cap ? cap : f;
    }
    double fs[4] = {0, 0, 0, 0}, ps[4] = {0, 0, 0, 0};
    for (int k = 0; k < n; k += 4) {
        for (int l = 0; l < 4; l++) {
            fs[l] += fk[k + l];
            ps[l] += pc[k + l];
        }
    }
    r->f_brake_sum_n = (fs[0] + fs[1]) + (fs[2] + fs[3]);
    r->p_bc_sum_bar = (ps[0] + ps[1]) + (ps[2] + ps[3]);
}

static void forces_now(bc_sweep_ride *r)
{
    const bc_sweep_physics *p = &r->cfg.phys;
    controller(r);
    r->history_bar[(unsigned long)r->step & (BC_SWEEP_HISTORY - 1)] = r->p_cmd_bar;
    if (r->p_cmd_bar == p->p_running_bar)
        r->released_steps++;
    else
        r->released_steps = 0;
    if (r->cfg.skip_released && r->released_steps > r->max_lag + 1 && r->p_bc_sum_bar == 0.0) {
        /* every wagon sees running pressure and has an empty cylinder: the
         * loop would leave the cylinders at 0 and give zero forces */
        if (!r->skipping) {
            for (int k = 0; k < r->n_pad; k++) {
                r->p_bp_bar[k] = p->p_running_bar;
                r->f_brake_n[k] = 0.0;
            }
            r->skipping = 1;
        }
        r->f_brake_sum_n = 0.0;
    } else {
        r->skipping = 0;
        wagons_now(r);
    }
    r->f_res_n = bc_davis_force_n(&r->davis, r->v_mps);
    const double net = r->f_trac_n - r->f_brake_sum_n - r->f_res_n;
    r->a_mps2 = (r->v_mps <= 0.0 && net <= 0.0) ? 0.0 : net / r->mass_e_kg;
}

/* Summary figures and the braking event at the current step; 1 when the
 * event closed here. */
static int track(bc_sweep_ride *r, bc_sweep_event *ret_event)
{
    bc_sweep_summary *s = &r->sum;
    if (r->v_mps > s->v_peak_mps)
        s->v_peak_mps = r->v_mps;
    const double over = r->v_mps - r->v_limit_mps;
    if (over > s->overspeed_max_mps)
        s->overspeed_max_mps = over;
    if (-r->a_mps2 > s->decel_peak_mps2)
        s->decel_peak_mps2 = -r->a_mps2;
    const int commanding = r->p_cmd_bar < r->cfg.phys.p_running_bar;
    if (!r->ev_open) {
        if (!commanding)
            return 0;
        r->ev_open = 1;
        s->n_events++;
        r->ev.t_start_s = r->t_s;
        r->ev.v_initial_mps = r->v_mps;
        r->ev.v_limit_mps = r->v_limit_mps;
        r->ev.distance_m = r->s_m; /* the start, until the event closes */
        r->ev.peak_decel_mps2 = r->a_mps2 < 0.0 ? -r->a_mps2 : 0.0;
        r->ev.stopped = r->v_mps <= 0.0;
        r->ev.complete = 0;
        return 0;
    }
    if (-r->a_mps2 > r->ev.peak_decel_mps2)
        r->ev.peak_decel_mps2 = -r->a_mps2;
    if (r->v_mps <= 0.0)
        r->ev.stopped = 1;
    if (commanding || r->f_brake_sum_n > 0.0)
        return 0;
    r->ev_open = 0;
    *ret_event = r->ev;
    ret_event->duration_s = r->t_s - r->ev.t_start_s;
    ret_event->distance_m = r->s_m - r->ev.distance_m;
    ret_event->v_final_mps = r->v_mps;
    ret_event->complete = 1;
    return 1;
}

int bc_sweep_ride_advance(bc_sweep_ride *r, long max_steps, bc_sweep_event *ret_event)
{
    const double dt = r->cfg.dt_s;
    bc_sweep_summary *s = &r->sum;
    for (long i = 0; i < max_steps && r->step < r->n_steps; i++) {
        /* EN 14531 step with the forces of step j */
        const double v = r->v_mps, a = r->a_mps2;
        double vn = v + a * dt, ds;
        if (vn < 0.0) {
            ds = v * v / (-2.0 * a); /* cut: stop exactly */
            vn = 0.0;
        } else {
            ds = v * dt + 0.5 * a * dt * dt;
        }
        s->e_trac_j += r->f_trac_n * ds;
        s->e_brake_j += r->f_brake_sum_n * ds;
        s->e_res_j += r->f_res_n * ds;
        if (r->f_brake_sum_n > 0.0)
            s->t_braking_s += dt;
        if (r->trac_limited)
            s->t_trac_adhesion_s += dt;
        r->v_mps = vn;
        r->s_m += ds;
        r->step++;
        r->t_s = (double)r->step * dt;
        forces_now(r);
        if (track(r, ret_event))
            return 1;
    }
    return 0;
}

void bc_sweep_ride_sample(const bc_sweep_ride *r, bc_sweep_sample *ret)
{
    ret->t_s = r->t_s;
    ret->v_limit_mps = r->v_limit_mps;
    ret->p_cmd_bar = r->p_cmd_bar;
    ret->f_trac_n = r->f_trac_n;
    ret->f_brake_n = r->f_brake_sum_n;
    ret->v_mps = r->v_mps;
    ret->s_m = r->s_m;
    ret->a_mps2 = r->a_mps2;
    const double beta = r->cfg.phys.rotating_mass_frac;
    for (int k = 0; k < r->in.n_wagons; k++) {
        const double share = r->mass_kg_k[k] / r->mass_kg;
        ret->f_brake_k_n[k] = r->f_brake_n[k];
        ret->p_bp_k_bar[k] = r->p_bp_bar[k];
        ret->p_bc_k_bar[k] = r->p_bc_bar[k];
        ret->a_own_k_mps2[k] = (share * (r->f_trac_n - r->f_res_n) - r->f_brake_n[k]) /
                               (r->mass_kg_k[k] * (1.0 + beta));
    }
}

void bc_sweep_ride_summary(const bc_sweep_ride *r, bc_sweep_summary *ret, bc_sweep_event *ret_open,
                           int *ret_has_open)
{
    *ret = r->sum;
    ret->distance_m = r->s_m;
    ret->v_end_mps = r->v_mps;
    *ret_has_open = r->ev_open;
    if (r->ev_open) {
        *ret_open = r->ev;
        ret_open->duration_s = r->t_s - r->ev.t_start_s;
        ret_open->distance_m = r->s_m - r->ev.distance_m;
        ret_open->v_final_mps = r->v_mps;
        ret_open->complete = 0;
    }
}

void bc_sweep_ride_wagon(const bc_sweep_ride *r, int k, bc_sweep_wagon *ret)
{
    ret->mass_kg = r->mass_kg_k[k];
    ret->efficiency = r->efficiency_k[k];
}
