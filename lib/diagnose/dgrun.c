/* Runs for the discrepancy workflow: reduction of a measured run and its
 * simulation at the sample times (dgrun.h). */
#include "diagnose/dgrun.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "physics/resistance.h"

/* A sample counts as standstill at or below this speed (0.18 km/h: what a
 * speed sensor resolves near zero). */
#define STANDSTILL_MPS 0.05
/* Samples kept after the measured standstill. */
#define KEEP_AFTER_STOP_S 2.0

static int fail(char *err, size_t errlen, const char *name, const char *fmt, ...)
{
    if (err && errlen > 0) {
        int k = snprintf(err, errlen, "%s: ", name);
        if (k >= 0 && (size_t)k < errlen) {
            va_list ap;
            va_start(ap, fmt);
            vsnprintf(err + k, errlen - (size_t)k, fmt, ap);
            va_end(ap);
        }
    }
    return -EINVAL;
}

static int alloc_columns(bc_dg_run *r, size_t n)
{
    double **cols[] = {&r->t_s, &r->v_mps, &r->s_m, &r->a_mps2, &r->p_bc_bar};
    for (size_t i = 0; i < sizeof cols / sizeof cols[0]; i++) {
        *cols[i] = malloc((n ? n : 1) * sizeof(double));
        if (!*cols[i])
            return -ENOMEM;
    }
    return 0;
}

void bc_dg_run_free(bc_dg_run *r)
{
    if (!r)
        return;
    free(r->t_s);
    free(r->v_mps);
    free(r->s_m);
    free(r->a_mps2);
    free(r->p_bc_bar);
    memset(r, 0, sizeof *r);
}

/* A command-free run's onset: the first sample at or above this fraction
 * of the run's peak (held for ONSET_HOLD further samples), the crossing
 * interpolated from the sample before. */
#define ONSET_FRACTION 0.3
#define ONSET_HOLD 2
#define ONSET_MIN_P_BAR 0.3      /* a cylinder pressure peak below this is no braking */
#define ONSET_MIN_DECEL_MPS2 0.2 /* nor a deceleration peak below this */
#define DECEL_HALF_WINDOW_S 0.25 /* deceleration from the speed: central difference */
/* A command found before the first sample by at most this much is
 * accepted (a recording that starts with the pressure rise): the speed at
 * the command is then the first sample's. */
#define COMMAND_BEFORE_FIRST_MAX_S 5.0

/* First rise of column c (emergency: to 1, brake_demand: above 0): the
 * first row with the value whose previous measured value is not (or that
 * is the column's first measured value). Its time into *ret_t, or 0. */
static int first_rise(const bc_measured_run *m, bc_measured_col c, double *ret_t)
{
    for (size_t i = 0; i < m->n_rows; i++) {
        double x = bc_measured_get(&m->rows[i], c);
        if (isnan(x))
            continue;
        if (c == BC_MEASURED_EMERGENCY ? x == 1.0 : x > 0.0) {
            *ret_t = m->rows[i].t_s;
            return 1;
        }
    }
    return 0;
}

static double max_after(const bc_measured_run *m, bc_measured_col c, double t0)
{
    double mx = NAN;
    for (size_t i = 0; i < m->n_rows; i++) {
        double x = bc_measured_get(&m->rows[i], c);
        if (m->rows[i].t_s >= t0 && !isnan(x) && (isnan(mx) || x > mx))
            mx = x;
    }
    return mx;
}

/* Onset of series x (n samples at times t; NaN: not measured) as defined
 * above; 0 and *ret_t, or -1 when its peak is below min_peak. */
static int onset(const double *t, const double *x, size_t n, double min_peak, double *ret_t)
{
    double peak = -INFINITY;
    for (size_t i = 0; i < n; i++)
        if (!isnan(x[i]) && x[i] > peak)
            peak = x[i];
    if (!(peak >= min_peak))
        return -1;
    double thr = ONSET_FRACTION * peak;
    size_t prev = n; /* last measured sample below the threshold */
    for (size_t i = 0; i < n; i++) {
        if (isnan(x[i]))
            continue;
        if (x[i] < thr) {
            prev = i;
            continue;
        }
        int held = 0, seen = 0;
        for (size_t k = i + 1; k < n && seen < ONSET_HOLD; k++) {
            if (isnan(x[k]))
                continue;
            seen++;
            held += x[k] >= thr;
        }
        if (held < seen)
            continue;
        double tc = t[i];
        if (prev < n && x[i] > x[prev])
            tc = t[prev] + (thr - x[prev]) / (x[i] - x[prev]) * (t[i] - t[prev]);
        *ret_t = tc;
        return 0;
    }
    return -1;
}

/* Deceleration [m/s^2, positive when braking] of the rows: -a where
 * measured, else the central difference of the speed over
 * +-DECEL_HALF_WINDOW_S. */
static void deceleration(const bc_measured_run *m, int use_a, double *out)
{
    size_t lo = 0, hi = 0;
    for (size_t i = 0; i < m->n_rows; i++) {
        const bc_measured_row *r = m->rows;
        if (use_a) {
            out[i] = -r[i].a_mps2;
            continue;
        }
        while (lo < i && r[lo].t_s < r[i].t_s - DECEL_HALF_WINDOW_S)
            lo++;
        if (hi < i)
            hi = i;
        while (hi + 1 < m->n_rows && r[hi + 1].t_s <= r[i].t_s + DECEL_HALF_WINDOW_S)
            hi++;
        size_t a = lo, b = hi;
        while (a < b && isnan(r[a].v_mps))
            a++;
        while (b > a && isnan(r[b].v_mps))
            b--;
        out[i] = b > a ? -(r[b].v_mps - r[a].v_mps) / (r[b].t_s - r[a].t_s) : NAN;
    }
}

/* The time from the command to the same onset in the model's own stop of
 * this command (0 without a model). */
static int model_lead(const bc_train *t, bc_brake_mode mode, double demand, double v0_mps,
                      int pressure, double dt_s, double *ret)
{
    *ret = 0.0;
    if (!t)
        return 0;
    bc_stop_config cfg;
    int rc = bc_stop_config_default(t, &cfg);
    if (rc < 0)
        return rc;
    cfg.mode = mode;
    cfg.demand = demand;
    cfg.dt_s = dt_s;
    bc_dg_work w = {NULL, 0, 0};
    bc_stop_result res;
    rc = bc_stop_simulate(t, &cfg, v0_mps, bc_dg_work_record, &w, &res);
    double *tt = rc == 0 ? malloc((w.n_tr ? w.n_tr : 1) * 2 * sizeof *tt) : NULL;
    if (rc == 0 && !tt)
        rc = -ENOMEM;
    if (rc == 0) {
        double *x = tt + w.n_tr;
        for (size_t k = 0; k < w.n_tr; k++) {
            tt[k] = w.tr[5 * k];
            x[k] = pressure ? w.tr[5 * k + 4] : -w.tr[5 * k + 3];
        }
        if (onset(tt, x, w.n_tr, 0.0, ret) < 0)
            *ret = 0.0;
    }
    free(tt);
    bc_dg_work_free(&w);
    return rc;
}

/* The rows around time tc with column col measured: *a the last at or
 * before it, *b the first at or after it (n_rows: none). */
static void bracket(const bc_measured_run *m, bc_measured_col col, double tc, size_t *a, size_t *b)
{
    *a = *b = m->n_rows;
    for (size_t i = 0; i < m->n_rows; i++) {
        if (isnan(bc_measured_get(&m->rows[i], col)))
            continue;
        if (m->rows[i].t_s <= tc)
            *a = i;
        if (m->rows[i].t_s >= tc) {
            *b = i;
            break;
        }
    }
}

/* Speed of the rows at time tc (interpolated between measured speeds). */
static double speed_at(const bc_measured_run *m, double tc)
{
    size_t a, b;
    bracket(m, BC_MEASURED_V_MPS, tc, &a, &b);
    if (a < m->n_rows && b < m->n_rows && m->rows[b].t_s > m->rows[a].t_s) {
        double u = (tc - m->rows[a].t_s) / (m->rows[b].t_s - m->rows[a].t_s);
        return m->rows[a].v_mps + u * (m->rows[b].v_mps - m->rows[a].v_mps);
    }
    return b < m->n_rows ? m->rows[b].v_mps : a < m->n_rows ? m->rows[a].v_mps : NAN;
}

/* The brake command of a run and where it lies (dgrun.h). */
static int find_command(const bc_measured_run *m, const char *name, const bc_train *t, double dt_s,
                        bc_dg_run *r, char *err, size_t errlen)
{
    const char *braking = bc_measured_meta_get(m, "braking");
    int meta_em = braking && strcmp(braking, "emergency") == 0;
    int meta_sv = braking && strcmp(braking, "service") == 0;
    if (braking && !meta_em && !meta_sv)
        return fail(err, errlen, name, "metadata braking=%s is neither emergency nor service",
                    braking);
    int has_em = bc_measured_has(m, BC_MEASURED_EMERGENCY);
    int has_dem = bc_measured_has(m, BC_MEASURED_BRAKE_DEMAND);
    double tc;
    if (has_em && first_rise(m, BC_MEASURED_EMERGENCY, &tc)) {
        r->mode = BC_BRAKE_EMERGENCY;
        r->demand = 1.0;
        r->command_time_s = tc;
        snprintf(r->command_source, sizeof r->command_source, "emergency column (first 1)");
        return 0;
    }
    if (has_em && meta_em)
        return fail(err, errlen, name,
                    "metadata braking=emergency, but the emergency column is never 1");
    if (has_dem && first_rise(m, BC_MEASURED_BRAKE_DEMAND, &tc)) {
        double demand = max_after(m, BC_MEASURED_BRAKE_DEMAND, tc);
        if (!has_em && !meta_em && !meta_sv && demand >= 1.0)
            return fail(err, errlen, name,
                        "brake_demand reaches 1 and neither an emergency column nor braking= "
                        "metadata tells emergency from full service: add an emergency column "
                        "(0/1) or a line '# braking=emergency' or '# braking=service'");
        r->command_time_s = tc;
        snprintf(r->command_source, sizeof r->command_source, "brake_demand column (first rise)");
        if (meta_em && !has_em) {
            r->mode = BC_BRAKE_EMERGENCY;
            r->demand = 1.0;
        } else {
            r->mode = BC_BRAKE_SERVICE;
            r->demand = demand;
        }
        return 0;
    }
    if (!meta_em && !meta_sv)
        return fail(err, errlen, name,
                    "no brake command: add an emergency column (0/1, first 1 at the command) or "
                    "a brake_demand column (0..1, first rise at the command), or a line "
                    "'# braking=emergency' or '# braking=service' with a p_bc_bar or a_mps2 or "
                    "v_mps record of the onset");
    r->mode = meta_em ? BC_BRAKE_EMERGENCY : BC_BRAKE_SERVICE;
    r->demand = 1.0;
    /* no command column: the onset of the cylinder pressure, else of the
     * deceleration, less the model's time from the command to it */
    double *tt = malloc((m->n_rows ? m->n_rows : 1) * 2 * sizeof *tt);
    if (!tt)
        return -ENOMEM;
    double *x = tt + m->n_rows;
    for (size_t i = 0; i < m->n_rows; i++) {
        tt[i] = m->rows[i].t_s;
        x[i] = m->rows[i].p_bc_bar;
    }
    int pressure = 1, found = bc_measured_has(m, BC_MEASURED_P_BC_BAR) &&
                              onset(tt, x, m->n_rows, ONSET_MIN_P_BAR, &tc) == 0;
    if (!found) {
        pressure = 0;
        int use_a = 0;
        for (size_t i = 0; i < m->n_rows; i++)
            use_a |= !isnan(m->rows[i].a_mps2);
        deceleration(m, use_a, x);
        found = onset(tt, x, m->n_rows, ONSET_MIN_DECEL_MPS2, &tc) == 0;
    }
    free(tt);
    if (!found)
        return fail(err, errlen, name,
                    "metadata braking=%s, but no onset of braking in p_bc_bar or the "
                    "deceleration (peak below %.1f bar / %.1f m/s^2): add an emergency or "
                    "brake_demand column marking the command",
                    braking, ONSET_MIN_P_BAR, ONSET_MIN_DECEL_MPS2);
    double lead;
    int rc = model_lead(t, r->mode, r->demand, speed_at(m, tc), pressure, dt_s, &lead);
    if (rc < 0)
        return rc;
    r->command_time_s = tc - lead;
    snprintf(r->command_source, sizeof r->command_source,
             "braking=%s metadata and the %s onset at t_s = %.3f s less the model's %.3f s",
             braking, pressure ? "p_bc_bar" : "deceleration", tc, lead);
    return 0;
}

/* The run reduced from rows already shifted to the command (t_s = 0). */
static int reduce(const bc_measured_row *rows, size_t n_rows, const char *name, bc_dg_run *r,
                  char *err, size_t errlen)
{
    size_t first = 0;
    while (first < n_rows && rows[first].t_s < 0.0)
        first++;
    size_t keep = first; /* first row kept: the coasting before the command */
    while (keep > 0 && rows[keep - 1].t_s >= -BC_DG_COAST_KEEP_S)
        keep--;
    if (first == n_rows)
        return fail(err, errlen, name, "no sample at or after the brake command (t_s = %.3f s)",
                    r->command_time_s);

    /* speed at the command: interpolated between the samples around t = 0 */
    const bc_measured_row *a = &rows[first];
    double v0 = a->v_mps;
    if (first > 0 && a->t_s > 0.0) {
        const bc_measured_row *b = &rows[first - 1];
        double w = -b->t_s / (a->t_s - b->t_s);
        v0 = b->v_mps + w * (a->v_mps - b->v_mps);
    }
    for (size_t i = first; isnan(v0) && i < n_rows; i++)
        v0 = rows[i].v_mps; /* speed not measured at the command: the next measured */
    if (!(v0 > 0.0) || !isfinite(v0))
        return fail(err, errlen, name,
                    "no positive speed at the brake command (v_mps at t_s = %.3f s)",
                    r->command_time_s);

    size_t stop = n_rows, last = n_rows;
    for (size_t i = first; i < n_rows; i++) {
        if (!isnan(rows[i].v_mps) && rows[i].v_mps <= STANDSTILL_MPS) {
            stop = i;
            break;
        }
    }
    if (stop < n_rows) {
        last = stop;
        while (last + 1 < n_rows && rows[last + 1].t_s <= rows[stop].t_s + KEEP_AFTER_STOP_S)
            last++;
        last++;
    }
    size_t n = last - keep;
    if (alloc_columns(r, n) < 0) {
        bc_dg_run_free(r);
        return -ENOMEM;
    }
    r->n = n;
    r->n_coast = first - keep;
    for (size_t i = 0; i < n; i++) {
        const bc_measured_row *row = &rows[keep + i];
        r->t_s[i] = row->t_s;
        r->v_mps[i] = row->v_mps;
        r->s_m[i] = row->s_m;
        r->a_mps2[i] = row->a_mps2;
        r->p_bc_bar[i] = row->p_bc_bar;
        r->has_s |= !isnan(row->s_m);
        r->has_a |= !isnan(row->a_mps2);
        r->has_p_bc |= !isnan(row->p_bc_bar);
    }
    r->v0_mps = v0;
    r->stop_distance_m = r->stop_time_s = NAN;
    if (stop < n_rows) {
        size_t k = stop - keep, c = r->n_coast;
        r->stop_time_s = r->t_s[k];
        if (r->has_s && !isnan(r->s_m[k])) {
            r->stop_distance_m = r->s_m[k];
        } else { /* trapezoid of the speed from v0 at t = 0 */
            double d = 0.5 * (v0 + (isnan(r->v_mps[c]) ? v0 : r->v_mps[c])) * r->t_s[c];
            for (size_t i = c + 1; i <= k; i++) {
                double v1 = isnan(r->v_mps[i - 1]) ? 0.0 : r->v_mps[i - 1];
                double v2 = isnan(r->v_mps[i]) ? 0.0 : r->v_mps[i];
                d += 0.5 * (v1 + v2) * (r->t_s[i] - r->t_s[i - 1]);
            }
            r->stop_distance_m = d;
        }
    }
    return 0;
}

/* Distance of the rows at time tc: interpolated between measured
 * distances, extrapolated with the speed v0 before the first. */
static double distance_at(const bc_measured_run *m, double tc, double v0)
{
    size_t a, b;
    bracket(m, BC_MEASURED_S_M, tc, &a, &b);
    if (a < m->n_rows && b < m->n_rows)
        return m->rows[b].t_s > m->rows[a].t_s
                   ? m->rows[a].s_m + (tc - m->rows[a].t_s) / (m->rows[b].t_s - m->rows[a].t_s) *
                                          (m->rows[b].s_m - m->rows[a].s_m)
                   : m->rows[a].s_m;
    if (b < m->n_rows)
        return m->rows[b].s_m - v0 * (m->rows[b].t_s - tc);
    return 0.0;
}

int bc_dg_run_from_measured_model(const bc_measured_run *m, const char *name, const bc_train *t,
                                  double dt_s, bc_dg_run *ret, char *err, size_t errlen)
{
    if (m->n_rows == 0)
        return fail(err, errlen, name, "no rows");
    bc_dg_run r;
    memset(&r, 0, sizeof r);
    snprintf(r.name, sizeof r.name, "%s", name);
    int rc = find_command(m, name, t, dt_s > 0.0 ? dt_s : 0.01, &r, err, errlen);
    if (rc < 0)
        return rc;
    double tc = r.command_time_s;
    if (tc < m->rows[0].t_s - COMMAND_BEFORE_FIRST_MAX_S)
        return fail(err, errlen, name,
                    "the brake command (t_s = %.3f s, %s) lies %.1f s before the first sample", tc,
                    r.command_source, m->rows[0].t_s - tc);
    bc_measured_row *rows = malloc(m->n_rows * sizeof *rows);
    if (!rows)
        return -ENOMEM;
    double v_cmd = speed_at(m, tc);
    double s_cmd = distance_at(m, tc, v_cmd);
    for (size_t i = 0; i < m->n_rows; i++) {
        rows[i] = m->rows[i];
        rows[i].t_s -= tc;
        rows[i].s_m -= s_cmd;
    }
    rc = reduce(rows, m->n_rows, name, &r, err, errlen);
    free(rows);
    if (rc < 0)
        return rc;
    *ret = r;
    return 0;
}

int bc_dg_run_from_measured(const bc_measured_run *m, const char *name, bc_dg_run *ret, char *err,
                            size_t errlen)
{
    return bc_dg_run_from_measured_model(m, name, NULL, 0.01, ret, err, errlen);
}

int bc_dg_run_summary(const char *name, bc_brake_mode mode, double demand, double v0_mps,
                      double stop_distance_m, bc_dg_run *ret)
{
    if (!(v0_mps > 0.0) || !isfinite(v0_mps) || !(stop_distance_m > 0.0) ||
        !isfinite(stop_distance_m) || !(demand > 0.0 && demand <= 1.0))
        return -EINVAL;
    bc_dg_run r;
    memset(&r, 0, sizeof r);
    snprintf(r.name, sizeof r.name, "%s", name);
    if (alloc_columns(&r, 0) < 0) {
        bc_dg_run_free(&r);
        return -ENOMEM;
    }
    r.mode = mode;
    r.demand = mode == BC_BRAKE_EMERGENCY ? 1.0 : demand;
    snprintf(r.command_source, sizeof r.command_source, "summary table");
    r.v0_mps = v0_mps;
    r.stop_distance_m = stop_distance_m;
    r.stop_time_s = NAN;
    *ret = r;
    return 0;
}

static bc_davis davis_scaled(bc_davis d, double f)
{
    d.a_n *= f;
    d.b_n_per_mps *= f;
    d.c_n_per_mps2 *= f;
    return d;
}

int bc_dg_train_apply(const bc_train *base, double mass_factor, double davis_factor,
                      const bc_effects *fx, bc_train *ret)
{
    if (!(mass_factor > 0.0) || !(davis_factor > 0.0) || bc_effects_check(fx) < 0)
        return -EINVAL;
    memcpy(ret, base, sizeof *ret);
    ret->effects = *fx;
    ret->davis = davis_scaled(ret->davis, davis_factor);
    for (int k = 0; k < ret->n_vehicles; k++) {
        /* the load changes, the rotating masses do not */
        ret->vehicles[k].mass_kg *= mass_factor;
        ret->vehicles[k].rot_mass_factor /= mass_factor;
        ret->vehicles[k].davis = davis_scaled(ret->vehicles[k].davis, davis_factor);
    }
    return bc_train_finish(ret);
}

void bc_dg_work_free(bc_dg_work *w)
{
    if (!w)
        return;
    free(w->tr);
    memset(w, 0, sizeof *w);
}

int bc_dg_sim_alloc(const bc_dg_run *r, bc_dg_sim *ret)
{
    bc_dg_sim s;
    memset(&s, 0, sizeof s);
    size_t n = r->n ? r->n : 1;
    s.v_mps = malloc(n * sizeof(double));
    s.s_m = malloc(n * sizeof(double));
    s.a_mps2 = malloc(n * sizeof(double));
    s.p_bc_bar = malloc(n * sizeof(double));
    if (!s.v_mps || !s.s_m || !s.a_mps2 || !s.p_bc_bar) {
        bc_dg_sim_free(&s);
        return -ENOMEM;
    }
    *ret = s;
    return 0;
}

void bc_dg_sim_free(bc_dg_sim *s)
{
    if (!s)
        return;
    free(s->v_mps);
    free(s->s_m);
    free(s->a_mps2);
    free(s->p_bc_bar);
    memset(s, 0, sizeof *s);
}

int bc_dg_work_record(void *user, const bc_trace_sample *smp)
{
    bc_dg_work *w = user;
    if (w->n_tr == w->cap_tr) {
        size_t cap = w->cap_tr ? 2 * w->cap_tr : 4096;
        double *tr = realloc(w->tr, cap * 5 * sizeof(double));
        if (!tr)
            return -ENOMEM;
        w->tr = tr;
        w->cap_tr = cap;
    }
    double *o = w->tr + 5 * w->n_tr++;
    o[0] = smp->t_s;
    o[1] = smp->v_mps;
    o[2] = smp->s_m;
    o[3] = smp->a_mps2;
    o[4] = smp->p_bc_bar;
    return 0;
}

/* The coasting acceleration with the train's summed Davis law d (the sum
 * is taken once per coast, not per step). */
static double coast_accel(const bc_train *t, const bc_davis *d, double v_mps)
{
    double f = d->a_n + v_mps * (d->b_n_per_mps + d->c_n_per_mps2 * v_mps) +
               bc_gradient_force_n(t->mass_kg, t->effects.grad_permille) +
               bc_effects_wind_force_n(&t->effects, d->c_n_per_mps2, v_mps);
    return -f / t->equivalent_mass_kg;
}

double bc_dg_coast_accel_mps2(const bc_train *t, double v_mps)
{
    bc_davis d = bc_train_davis(t);
    return coast_accel(t, &d, v_mps);
}

int bc_dg_coast_back(const bc_train *t, double v0_mps, double t_start_s, double dt_s,
                     bc_dg_coast_fn fn, void *user)
{
    const bc_davis d = bc_train_davis(t);
    double v = v0_mps, s = 0.0;
    for (long k = 1;; k++) {
        double k1 = coast_accel(t, &d, v);
        double vp = v - dt_s * k1;
        double k2 = coast_accel(t, &d, vp);
        double vn = v - 0.5 * dt_s * (k1 + k2);
        s -= 0.5 * dt_s * (v + vn);
        v = vn;
        double tk = -(double)k * dt_s;
        int rc = fn(user, tk, v, s, coast_accel(t, &d, v));
        if (rc)
            return rc;
        if (tk <= t_start_s)
            return 0;
    }
}

/* Coasting samples land in the work buffer, latest (t = -dt) first. */
static int coast_record(void *user, double t_s, double v_mps, double s_m, double a_mps2)
{
    bc_trace_sample smp;
    memset(&smp, 0, sizeof smp);
    smp.t_s = t_s;
    smp.v_mps = v_mps;
    smp.s_m = s_m;
    smp.a_mps2 = a_mps2;
    return bc_dg_work_record(user, &smp);
}

/* Interpolate the coasting rows (t < 0) from the backward trace in w:
 * trace sample k is at t = -(k + 1) dt, the command itself at t = 0. */
static int sample_coast(const bc_train *t, const bc_dg_run *r, double v0_mps, double dt_s,
                        bc_dg_work *w, bc_dg_sim *ret)
{
    w->n_tr = 0;
    int rc = bc_dg_coast_back(t, v0_mps, r->t_s[0], dt_s, coast_record, w);
    if (rc < 0)
        return rc;
    const double a0 = bc_dg_coast_accel_mps2(t, v0_mps);
    for (size_t i = 0; i < r->n_coast; i++) {
        double pos = -r->t_s[i] / dt_s - 1.0; /* fractional trace index */
        long ka = (long)floor(pos);
        double u = pos - (double)ka;
        size_t kb = (size_t)(ka + 1) < w->n_tr ? (size_t)(ka + 1) : w->n_tr - 1;
        const double *b = w->tr + 5 * kb;
        double va = v0_mps, sa = 0.0, aa = a0;
        if (ka >= 0) {
            const double *x = w->tr + 5 * (size_t)ka;
            va = x[1];
            sa = x[2];
            aa = x[3];
        }
        ret->v_mps[i] = va + u * (b[1] - va);
        ret->s_m[i] = sa + u * (b[2] - sa);
        ret->a_mps2[i] = aa + u * (b[3] - aa);
        ret->p_bc_bar[i] = 0.0;
    }
    return 0;
}

int bc_dg_run_config(const bc_train *t, const bc_dg_run *r, double dt_s, bc_stop_config *ret)
{
    int rc = bc_stop_config_default(t, ret);
    if (rc < 0)
        return rc;
    ret->mode = r->mode;
    ret->demand = r->demand;
    ret->dt_s = dt_s;
    return 0;
}

int bc_dg_simulate(const bc_train *t, const bc_dg_run *r, double v0_mps, double dt_s, bc_dg_work *w,
                   bc_dg_sim *ret)
{
    bc_stop_config cfg;
    bc_stop_plan *plan;
    int rc = bc_dg_run_config(t, r, dt_s, &cfg);
    if (rc == 0)
        rc = bc_stop_plan_create(t, &cfg, &plan);
    if (rc < 0)
        return rc;
    rc = bc_dg_simulate_plan(plan, t, r, v0_mps, dt_s, w, ret);
    bc_stop_plan_destroy(plan);
    return rc;
}

int bc_dg_simulate_plan(const bc_stop_plan *plan, const bc_train *t, const bc_dg_run *r,
                        double v0_mps, double dt_s, bc_dg_work *w, bc_dg_sim *ret)
{
    if (r->n_coast > 0) {
        int e = sample_coast(t, r, v0_mps, dt_s, w, ret);
        if (e < 0)
            return e;
    }
    w->n_tr = 0;
    bc_stop_result res;
    int rc = bc_stop_plan_run(plan, v0_mps, r->n ? bc_dg_work_record : NULL, w, &res);
    if (rc < 0)
        return rc;
    ret->stop_distance_m = res.stop_distance_m;
    ret->stop_time_s = res.stop_time_s;
    size_t j = 0;
    for (size_t i = r->n_coast; i < r->n; i++) {
        double ti = r->t_s[i];
        while (j + 1 < w->n_tr && w->tr[5 * (j + 1)] <= ti)
            j++;
        const double *a = w->tr + 5 * j;
        if (j + 1 >= w->n_tr || ti >= res.stop_time_s) {
            ret->v_mps[i] = 0.0;
            ret->s_m[i] = res.stop_distance_m;
            ret->a_mps2[i] = 0.0;
            ret->p_bc_bar[i] = w->tr[5 * (w->n_tr - 1) + 4];
            continue;
        }
        const double *b = a + 5;
        double u = b[0] > a[0] ? (ti - a[0]) / (b[0] - a[0]) : 0.0;
        ret->v_mps[i] = a[1] + u * (b[1] - a[1]);
        ret->s_m[i] = a[2] + u * (b[2] - a[2]);
        ret->a_mps2[i] = a[3] + u * (b[3] - a[3]);
        ret->p_bc_bar[i] = a[4] + u * (b[4] - a[4]);
    }
    return 0;
}
