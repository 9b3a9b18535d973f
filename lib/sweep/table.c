/* Schemas and CSV rows of the sweep's tables (table.h). Numbers are
 * written with %.9g (rides, events) or %.7g (series, to keep the largest
 * table small), integers in full; the text is the same on every platform
 * with a correctly rounding printf (glibc). */
#include "sweep/table.h"

#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void bc_sbuf_free(bc_sbuf *b)
{
    free(b->data);
    b->data = NULL;
    b->len = b->cap = 0;
}

int bc_sbuf_reserve(bc_sbuf *b, size_t n)
{
    if (b->failed)
        return -ENOMEM;
    if (b->len + n <= b->cap)
        return 0;
    size_t cap = b->cap ? b->cap : 4096;
    while (cap < b->len + n)
        cap *= 2;
    char *d = realloc(b->data, cap);
    if (!d) {
        b->failed = 1;
        return -ENOMEM;
    }
    b->data = d;
    b->cap = cap;
    return 0;
}

static void put(bc_sbuf *b, const char *s, size_t n)
{
    if (bc_sbuf_reserve(b, n) < 0)
        return;
    memcpy(b->data + b->len, s, n);
    b->len += n;
}

static void putf(bc_sbuf *b, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

static void putf(bc_sbuf *b, const char *fmt, ...)
{
    if (bc_sbuf_reserve(b, 40) < 0)
        return;
    va_list ap;
    va_start(ap, fmt);
    int n = vsnprintf(b->data + b->len, b->cap - b->len, fmt, ap);
    va_end(ap);
    if (n < 0)
        return;
    if ((size_t)n >= b->cap - b->len) { /* longer than the room: once more */
        if (bc_sbuf_reserve(b, (size_t)n + 1) < 0)
            return;
        va_start(ap, fmt);
        vsnprintf(b->data + b->len, b->cap - b->len, fmt, ap);
        va_end(ap);
    }
    b->len += (size_t)n;
}

static const bc_column rides_cols[] = {
    {"ride", "1", "int64"},
    {"n_wagons", "1", "int64"},
    {"mu", "1", "float64"},
    {"f_trac_max_n", "N", "float64"},
    {"mass_kg", "kg", "float64"},
    {"efficiency_mean", "1", "float64"},
    {"duration_s", "s", "float64"},
    {"distance_m", "m", "float64"},
    {"v_end_mps", "m/s", "float64"},
    {"v_peak_mps", "m/s", "float64"},
    {"overspeed_max_mps", "m/s", "float64"},
    {"decel_peak_mps2", "m/s^2", "float64"},
    {"n_events", "1", "int64"},
    {"t_braking_s", "s", "float64"},
    {"t_trac_adhesion_s", "s", "float64"},
    {"e_trac_j", "J", "float64"},
    {"e_brake_j", "J", "float64"},
    {"e_res_j", "J", "float64"},
};

static const bc_column events_cols[] = {
    {"ride", "1", "int64"},
    {"event", "1", "int64"},
    {"n_wagons", "1", "int64"},
    {"mu", "1", "float64"},
    {"f_trac_max_n", "N", "float64"},
    {"t_start_s", "s", "float64"},
    {"v_initial_mps", "m/s", "float64"},
    {"v_limit_mps", "m/s", "float64"},
    {"duration_s", "s", "float64"},
    {"distance_m", "m", "float64"},
    {"peak_decel_mps2", "m/s^2", "float64"},
    {"v_final_mps", "m/s", "float64"},
    {"stopped", "1", "int64"},
    {"complete", "1", "int64"},
};

static const bc_column series_cols[] = {
    {"ride", "1", "int64"},           {"t_s", "s", "float64"},
    {"n_wagons", "1", "int64"},       {"mu", "1", "float64"},
    {"f_trac_max_n", "N", "float64"}, {"v_limit_mps", "m/s", "float64"},
    {"p_cmd_bar", "bar", "float64"},  {"f_trac_n", "N", "float64"},
    {"f_brake_n", "N", "float64"},    {"v_mps", "m/s", "float64"},
    {"s_m", "m", "float64"},          {"a_mps2", "m/s^2", "float64"},
};

/* Per wagon, in this order: brake force, pipe pressure, cylinder pressure,
 * own acceleration. */
static const bc_column wagon_cols[] = {
    {"f_brake_n", "N", "float64"},
    {"p_bp_bar", "bar", "float64"},
    {"p_bc_bar", "bar", "float64"},
    {"a_mps2", "m/s^2", "float64"},
};

#define N_OF(a) ((int)(sizeof(a) / sizeof((a)[0])))

const char *bc_table_name(bc_table_id t)
{
    static const char *names[BC_TABLES] = {"rides", "events", "series"};
    return names[t];
}

int bc_table_columns(bc_table_id t)
{
    switch (t) {
    case BC_TABLE_RIDES:
        return N_OF(rides_cols);
    case BC_TABLE_EVENTS:
        return N_OF(events_cols);
    default:
        return N_OF(series_cols) + BC_SWEEP_MAX_WAGONS * N_OF(wagon_cols);
    }
}

bc_column bc_table_column(bc_table_id t, int i, char *buf, size_t buflen)
{
    if (t == BC_TABLE_RIDES)
        return rides_cols[i];
    if (t == BC_TABLE_EVENTS)
        return events_cols[i];
    if (i < N_OF(series_cols))
        return series_cols[i];
    i -= N_OF(series_cols);
    bc_column c = wagon_cols[i % N_OF(wagon_cols)];
    snprintf(buf, buflen, "w%02d_%s", i / N_OF(wagon_cols) + 1, c.name);
    c.name = buf;
    return c;
}

void bc_table_header(bc_table_id t, bc_sbuf *out)
{
    char buf[32];
    for (int i = 0; i < bc_table_columns(t); i++) {
        bc_column c = bc_table_column(t, i, buf, sizeof buf);
        if (i > 0)
            put(out, ",", 1);
        put(out, c.name, strlen(c.name));
    }
    put(out, "\n", 1);
}

static void inputs(bc_sbuf *out, const bc_sweep_ride_input *in)
{
    putf(out, "%d,%.9g,%.9g", in->n_wagons, in->mu, in->f_trac_max_n);
}

void bc_table_ride_row(bc_sbuf *out, long long ride, const bc_sweep_ride_input *in,
                       double duration_s, const bc_sweep_summary *s)
{
    putf(out, "%lld,", ride);
    inputs(out, in);
    putf(out, ",%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%ld,%.9g,%.9g,%.9g,%.9g,%.9g\n", s->mass_kg,
         s->efficiency_mean, duration_s, s->distance_m, s->v_end_mps, s->v_peak_mps,
         s->overspeed_max_mps, s->decel_peak_mps2, s->n_events, s->t_braking_s,
         s->t_trac_adhesion_s, s->e_trac_j, s->e_brake_j, s->e_res_j);
}

void bc_table_event_row(bc_sbuf *out, long long ride, long event, const bc_sweep_ride_input *in,
                        const bc_sweep_event *e)
{
    putf(out, "%lld,%ld,", ride, event);
    inputs(out, in);
    putf(out, ",%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%d,%d\n", e->t_start_s, e->v_initial_mps,
         e->v_limit_mps, e->duration_s, e->distance_m, e->peak_decel_mps2, e->v_final_mps,
         e->stopped, e->complete);
}

void bc_table_series_row(bc_sbuf *out, long long ride, const bc_sweep_ride_input *in,
                         const bc_sweep_sample *s)
{
    putf(out, "%lld,%.7g,", ride, s->t_s);
    inputs(out, in);
    putf(out, ",%.7g,%.7g,%.7g,%.7g,%.7g,%.7g,%.7g", s->v_limit_mps, s->p_cmd_bar, s->f_trac_n,
         s->f_brake_n, s->v_mps, s->s_m, s->a_mps2);
    for (int k = 0; k < BC_SWEEP_MAX_WAGONS; k++) {
        if (k < in->n_wagons)
            putf(out, ",%.7g,%.7g,%.7g,%.7g", s->f_brake_k_n[k], s->p_bp_k_bar[k], s->p_bc_k_bar[k],
                 s->a_own_k_mps2[k]);
        else
            put(out, ",,,,", 4);
    }
    put(out, "\n", 1);
}
