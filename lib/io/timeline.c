/* The signal time line of a measured run (timeline.h). */
#include "io/timeline.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

static int channel_build(const bc_measured_run *run, bc_measured_col c, bc_timeline_channel *ch)
{
    memset(ch, 0, sizeof *ch);
    if (!bc_measured_has(run, c) || run->n_rows == 0)
        return 0;
    ch->t = malloc(run->n_rows * sizeof *ch->t);
    ch->x = malloc(run->n_rows * sizeof *ch->x);
    if (!ch->t || !ch->x)
        return -ENOMEM;
    for (size_t k = 0; k < run->n_rows; k++) {
        double x = bc_measured_get(&run->rows[k], c);
        if (isnan(x))
            continue;
        ch->t[ch->n] = run->rows[k].t_s;
        ch->x[ch->n] = x;
        ch->n++;
    }
    return 0;
}

static void channel_free(bc_timeline_channel *ch)
{
    free(ch->t);
    free(ch->x);
    memset(ch, 0, sizeof *ch);
}

/* Move the cursor to the last sample at or before t (0 if none). t must not
 * decrease between calls. */
static size_t channel_seek(bc_timeline_channel *ch, double t)
{
    while (ch->i + 1 < ch->n && ch->t[ch->i + 1] <= t)
        ch->i++;
    return ch->i;
}

/* Linear interpolation, held at both ends; n > 0. */
static double channel_at(bc_timeline_channel *ch, double t)
{
    size_t i = channel_seek(ch, t);
    if (t <= ch->t[0] || i + 1 >= ch->n)
        return t <= ch->t[0] ? ch->x[0] : ch->x[ch->n - 1];
    double w = (t - ch->t[i]) / (ch->t[i + 1] - ch->t[i]);
    return ch->x[i] + w * (ch->x[i + 1] - ch->x[i]);
}

/* The last sample at or before t (the first one before it); n > 0. */
static double channel_hold(bc_timeline_channel *ch, double t)
{
    return ch->x[channel_seek(ch, t)];
}

/* Slope of the interpolation at t: the segment t lies in, the last segment
 * at its end, 0 outside the samples or with fewer than two. */
static double channel_slope(bc_timeline_channel *ch, double t)
{
    size_t i = channel_seek(ch, t);
    if (ch->n < 2 || t < ch->t[0] || t > ch->t[ch->n - 1])
        return 0.0;
    if (i + 1 >= ch->n)
        i = ch->n - 2;
    return (ch->x[i + 1] - ch->x[i]) / (ch->t[i + 1] - ch->t[i]);
}

/* Distance from the integral of the piecewise linear speed: exact for it,
 * with the end speeds held outside the samples. */
static double distance_at(bc_timeline *f, double t)
{
    bc_timeline_channel *v = &f->v;
    size_t i = channel_seek(v, t);
    if (t <= v->t[0])
        return v->x[0] * (t - v->t[0]);
    if (i + 1 >= v->n)
        return f->v_int[v->n - 1] + v->x[v->n - 1] * (t - v->t[v->n - 1]);
    double dt = t - v->t[i];
    double slope = (v->x[i + 1] - v->x[i]) / (v->t[i + 1] - v->t[i]);
    return f->v_int[i] + v->x[i] * dt + 0.5 * slope * dt * dt;
}

double bc_timeline_duration_s(const bc_measured_run *run, double cruise_s)
{
    return cruise_s + (run->rows[run->n_rows - 1].t_s - run->rows[0].t_s) + BC_TIMELINE_HOLD_S;
}

uint64_t bc_timeline_periods(double duration_s, int64_t period_us)
{
    return (uint64_t)(llround(duration_s * 1e6) / period_us) + 1;
}

int bc_timeline_init(bc_timeline *ret, const bc_measured_run *run, const bc_timeline_config *cfg)
{
    if (!ret)
        return -EINVAL;
    memset(ret, 0, sizeof *ret);
    if (!run || !cfg || run->n_rows == 0 || !(cfg->cruise_s >= 0.0 && isfinite(cfg->cruise_s)))
        return -EINVAL;
    bc_timeline *f = ret;
    f->cfg = *cfg;
    int rc = 0;
    if (channel_build(run, BC_MEASURED_V_MPS, &f->v) < 0 ||
        channel_build(run, BC_MEASURED_S_M, &f->s) < 0 ||
        channel_build(run, BC_MEASURED_A_MPS2, &f->a) < 0 ||
        channel_build(run, BC_MEASURED_P_BP_BAR, &f->bp) < 0 ||
        channel_build(run, BC_MEASURED_P_BC_BAR, &f->bc) < 0 ||
        channel_build(run, BC_MEASURED_EMERGENCY, &f->em) < 0)
        rc = -ENOMEM;
    else if (f->v.n == 0)
        rc = -ENODATA;
    if (rc == 0 && f->s.n == 0) {
        f->v_int = malloc(f->v.n * sizeof *f->v_int);
        if (!f->v_int) {
            rc = -ENOMEM;
        } else {
            f->v_int[0] = 0.0;
            for (size_t k = 1; k < f->v.n; k++)
                f->v_int[k] = f->v_int[k - 1] +
                              0.5 * (f->v.x[k - 1] + f->v.x[k]) * (f->v.t[k] - f->v.t[k - 1]);
        }
    }
    if (rc < 0) {
        bc_timeline_free(f);
        return rc;
    }
    f->t0 = run->rows[0].t_s;
    f->t_last = run->rows[run->n_rows - 1].t_s;
    f->v0 = channel_at(&f->v, f->t0);
    f->s0 = f->s.n ? channel_at(&f->s, f->t0) : distance_at(f, f->t0);
    bc_timeline_rewind(f); /* the periods start at t0 or before */
    return 0;
}

void bc_timeline_rewind(bc_timeline *tl)
{
    tl->v.i = tl->s.i = tl->a.i = tl->bp.i = tl->bc.i = tl->em.i = 0;
}

void bc_timeline_free(bc_timeline *tl)
{
    channel_free(&tl->v);
    channel_free(&tl->s);
    channel_free(&tl->a);
    channel_free(&tl->bp);
    channel_free(&tl->bc);
    channel_free(&tl->em);
    free(tl->v_int);
    memset(tl, 0, sizeof *tl);
}

/* Confidence: the configured constant, else the default rule. */
static double confidence(int have, double value, double travelled_m)
{
    return have ? value : BC_TIMELINE_CONF_BASE_M + BC_TIMELINE_CONF_PER_M * fabs(travelled_m);
}

static void set_confidence(const bc_timeline_config *c, bc_timeline_signals *s)
{
    double travelled = s->front_m - c->start_m;
    s->over_m = confidence(c->have_over, c->over_m, travelled);
    s->under_m = confidence(c->have_under, c->under_m, travelled);
}

bc_timeline_signals bc_timeline_at(bc_timeline *f, double tau)
{
    const bc_timeline_config *c = &f->cfg;
    bc_timeline_signals s;
    double t = f->t0 - c->cruise_s + tau;
    if (t < f->t0) {
        s.v_mps = f->v0;
        s.a_mps2 = 0.0;
        s.front_m = c->start_m + f->v0 * tau;
        s.bp_kpa = BC_TIMELINE_RELEASED_BP_KPA;
        s.bc_kpa = 0.0;
        s.emergency = 0;
        set_confidence(c, &s);
        return s;
    }
    int holding = t > f->t_last;
    if (holding)
        t = f->t_last;
    s.v_mps = channel_at(&f->v, t);
    if (holding)
        s.a_mps2 = 0.0;
    else
        s.a_mps2 = f->a.n ? channel_at(&f->a, t) : channel_slope(&f->v, t);
    double d = f->s.n ? channel_at(&f->s, t) : distance_at(f, t);
    s.front_m = c->start_m + f->v0 * c->cruise_s + (d - f->s0);
    s.bp_kpa = f->bp.n ? 100.0 * channel_at(&f->bp, t) : BC_TIMELINE_RELEASED_BP_KPA;
    s.bc_kpa = f->bc.n ? 100.0 * channel_at(&f->bc, t) : 0.0;
    s.emergency = f->em.n && channel_hold(&f->em, t) == 1.0;
    set_confidence(c, &s);
    return s;
}
