/* bcurve curves --format svg: speed over distance before R (R at the
 * right), one polyline per curve / limit, the MRSP as a step line, the
 * release speed and the RSM start, a legend, axes with units and the
 * scenario name as title (docs/scenario.md 8.3; the layout is not part of the
 * format). */
#include <errno.h>
#include <math.h>
#include <stdbool.h>
#include <stdio.h>
#include <string.h>

#include "args.h"
#include "curves_table.h"
#include "physics/units.h"
#include "plot.h"

#define WIDTH 1000.0
#define HEIGHT 640.0
#define LEFT 80.0
#define RIGHT 200.0 /* room for the legend */
#define TOP 50.0
#define BOTTOM 60.0

/* x: distance before R [m] (R at the right), y: speed [km/h] */
#define px_x(p, x) bc_plot_px((p), (x))
#define px_y(p, v) bc_plot_py((p), (v))

typedef struct series {
    int col;
    const char *name;
    const char *color;
    bool dashed; /* the SBD often coincides with the EBD */
} series;

static const series all_series[] = {
    {COL_EBD, "EBD", "#d62728", false},   {COL_SBD, "SBD", "#ff7f0e", true},
    {COL_EBI, "EBI", "#8c1a1a", false},   {COL_SBI1, "SBI1", "#9467bd", false},
    {COL_SBI2, "SBI2", "#e377c2", false}, {COL_FLOI, "FLOI", "#8c564b", false},
    {COL_W, "W", "#bcbd22", false},       {COL_P, "P", "#2ca02c", false},
    {COL_I, "I", "#1f77b4", false},
};
#define N_SERIES (sizeof all_series / sizeof all_series[0])

/* A column with data; FLOI only where it differs from both SBI1 and SBI2. */
static bool series_shown(const curves_table *t, int col)
{
    for (size_t i = 0; i < t->n_rows; i++) {
        const double *r = t->rows[i];
        if (isnan(r[col]))
            continue;
        if (col != COL_FLOI || (r[COL_FLOI] != r[COL_SBI1] && r[COL_FLOI] != r[COL_SBI2]))
            return true;
    }
    return false;
}

static void polyline_series(FILE *out, const bc_plot *p, const curves_table *t, const series *s)
{
    bool open = false;
    for (size_t i = 0; i < t->n_rows; i++) {
        double x = t->rows[i][s->col], v = t->rows[i][COL_V];
        if (isnan(x)) {
            if (open)
                fputs("\"/>\n", out);
            open = false;
            continue;
        }
        if (!open)
            fprintf(out, "<polyline fill=\"none\" stroke=\"%s\" stroke-width=\"1.5\"%s points=\"",
                    s->color, s->dashed ? " stroke-dasharray=\"8,5\"" : "");
        fprintf(out, "%s%.2f,%.2f", open ? " " : "", px_x(p, x), px_y(p, v));
        open = true;
    }
    if (open)
        fputs("\"/>\n", out);
}

/* The MRSP (with the train's maximum speed) as a step line over the plot. */
static void mrsp_line(FILE *out, const bc_plot *p, const bc_limits_prep *prep)
{
    const bc_track *tr = &prep->ctx.sc.track;
    double R = prep->ctx.d_ref_m;
    double xs[BC_ETCS_MAX_PROFILE + 2];
    int n = 0;
    xs[n++] = p->x_max;
    for (int i = tr->n_mrsp - 1; i >= 1; i--) {
        double x = R - tr->mrsp[i].from_m;
        if (x < p->x_max && x > p->x_min)
            xs[n++] = x;
    }
    xs[n++] = p->x_min;
    /* xs decreasing (in rear first): from the left edge to the right */
    fputs("<polyline fill=\"none\" stroke=\"#000000\" stroke-width=\"2\" points=\"", out);
    for (int k = 0; k + 1 < n; k++) {
        double v = bc_mps_to_kmh(bc_limits_mrsp_at_mps(prep, 0.5 * (xs[k] + xs[k + 1])));
        v = fmin(v, p->y_max);
        fprintf(out, "%s%.2f,%.2f %.2f,%.2f", k ? " " : "", px_x(p, xs[k]), px_y(p, v),
                px_x(p, xs[k + 1]), px_y(p, v));
    }
    fputs("\"/>\n", out);
}

/* The speed at which column col of the table is x, or the x of col at the
 * speed v_kmh by linear interpolation between rows; NaN outside. */
static double column_at(const curves_table *t, int col, double v_kmh)
{
    for (size_t i = 1; i < t->n_rows; i++) {
        const double *a = t->rows[i - 1], *b = t->rows[i];
        if (v_kmh < a[COL_V] || v_kmh > b[COL_V] || isnan(a[col]) || isnan(b[col]))
            continue;
        double f = b[COL_V] > a[COL_V] ? (v_kmh - a[COL_V]) / (b[COL_V] - a[COL_V]) : 0.0;
        return a[col] + f * (b[col] - a[col]);
    }
    return NAN;
}

/* The target's locations (EoA and SvL, or the LOA) and, for the
 * scenario's train state, the train's front and the indication point (the
 * I curve at the train's speed), with their distances in the labels. */
static void markers(const bc_plot *p, const curves_table *t)
{
    const bc_limits_prep *prep = t->prep;
    const bc_scenario *sc = &prep->ctx.sc;
    const bc_target *tg = &sc->track.target;
    double R = prep->ctx.d_ref_m;
    char label[96];
    if (tg->kind == BC_TARGET_EOA_SVL) {
        snprintf(label, sizeof label, "EoA %.0f m", tg->eoa_m);
        bc_plot_vline(p, R - tg->eoa_m, "#8b0000", "", label, 0);
        snprintf(label, sizeof label, "SvL %.0f m", tg->svl_m);
        bc_plot_vline(p, R - tg->svl_m, "#8b0000", "3,3", label, 1);
    } else {
        snprintf(label, sizeof label, "LOA %.0f m, %.0f km/h", tg->location_m,
                 bc_mps_to_kmh(tg->speed_mps));
        bc_plot_vline(p, R - tg->location_m, "#8b0000", "", label, 0);
    }
    double v = bc_mps_to_kmh(sc->state.v_mps);
    if (!(v > 0))
        return;
    snprintf(label, sizeof label, "train %.0f m before R, %.0f km/h", R - sc->state.front_m, v);
    bc_plot_point(p, R - sc->state.front_m, v, "#000000", label);
    double di = column_at(t, COL_I, v);
    if (!isnan(di)) {
        snprintf(label, sizeof label, "indication point %.0f m before R", di);
        bc_plot_point(p, di, v, "#1f77b4", label);
    }
}

static void legend_entry(FILE *out, int k, const char *name, const char *color, bool dashed)
{
    double x = WIDTH - RIGHT + 20, y = TOP + 10 + 20.0 * k;
    fprintf(out,
            "<line x1=\"%.2f\" y1=\"%.2f\" x2=\"%.2f\" y2=\"%.2f\" stroke=\"%s\" "
            "stroke-width=\"2\"%s/>\n<text x=\"%.2f\" y=\"%.2f\" font-size=\"12\">%s</text>\n",
            x, y, x + 28, y, color, dashed ? " stroke-dasharray=\"6,4\"" : "", x + 36, y + 4, name);
}

static void plot_range(FILE *out, const curves_table *t, const bool *shown, bc_plot *ret)
{
    const bc_limits_prep *prep = t->prep;
    bc_plot p = {out, LEFT, TOP, WIDTH - LEFT - RIGHT, HEIGHT - TOP - BOTTOM, 0.0, 0.0,
                 0.0, 0.0,  true};
    for (size_t i = 0; i < t->n_rows; i++) {
        for (size_t s = 0; s < N_SERIES; s++) {
            double x = t->rows[i][all_series[s].col];
            if (!shown[s] || isnan(x))
                continue;
            p.x_min = fmin(p.x_min, x);
            p.x_max = fmax(p.x_max, x);
        }
        p.y_max = fmax(p.y_max, t->rows[i][COL_V]);
    }
    if (prep->has_release)
        p.x_max = fmax(p.x_max, prep->d_rsm_m);
    /* the target's SvL in view (the train's front only if the curves reach it) */
    const bc_scenario *sc = &prep->ctx.sc;
    if (sc->track.target.kind == BC_TARGET_EOA_SVL)
        p.x_min = fmin(p.x_min, prep->ctx.d_ref_m - sc->track.target.svl_m);
    double vm = bc_mps_to_kmh(bc_ctx_mrsp_max_mps(&prep->ctx));
    p.y_max = fmax(p.y_max, fmin(vm, p.y_max > 0 ? p.y_max : vm)) * 1.05;
    if (!(p.y_max > 0))
        p.y_max = 10.0;
    double span = p.x_max - p.x_min;
    if (!(span > 1.0))
        p.x_max = p.x_min + 100.0;
    /* round 1-2-5 ends: the frame starts and ends on a tick */
    bc_plot_round_range(&p.x_min, &p.x_max, 8);
    bc_plot_round_range(&p.y_min, &p.y_max, 8);
    *ret = p;
}

int bc__curves_write_svg(FILE *out, const curves_table *t)
{
    const bc_limits_prep *prep = t->prep;
    const bc_scenario *sc = &prep->ctx.sc;
    bool shown[N_SERIES];
    bc_plot p;
    for (size_t s = 0; s < N_SERIES; s++)
        shown[s] = series_shown(t, all_series[s].col);
    plot_range(out, t, shown, &p);

    fputs("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n", out);
    bc_plot_begin(out, WIDTH, HEIGHT, sc->name[0] ? sc->name : t->file);
    fprintf(out, "<text x=\"%.2f\" y=\"28\" font-size=\"16\" text-anchor=\"middle\">", 0.5 * WIDTH);
    bc_args_xml_text(out, sc->name[0] ? sc->name : t->file);
    fputs("</text>\n", out);
    bc_plot_axes(&p, 8, 8, "distance before the target reference location R [m] (R at the right)",
                 "speed [km/h]");

    int k = 0;
    mrsp_line(out, &p, prep);
    legend_entry(out, k++, "MRSP", "#000000", false);
    for (size_t s = 0; s < N_SERIES; s++) {
        if (!shown[s])
            continue;
        polyline_series(out, &p, t, &all_series[s]);
        legend_entry(out, k++, all_series[s].name, all_series[s].color, all_series[s].dashed);
    }
    if (prep->has_release) {
        double vr = bc_mps_to_kmh(prep->v_release_mps);
        fprintf(out,
                "<line x1=\"%.2f\" y1=\"%.2f\" x2=\"%.2f\" y2=\"%.2f\" stroke=\"#7f7f7f\" "
                "stroke-width=\"2\"/>\n",
                px_x(&p, prep->d_rsm_m), px_y(&p, vr), px_x(&p, 0.0), px_y(&p, vr));
        legend_entry(out, k++, "release speed", "#7f7f7f", false);
        fprintf(out,
                "<line x1=\"%.2f\" y1=\"%.2f\" x2=\"%.2f\" y2=\"%.2f\" stroke=\"#17becf\" "
                "stroke-width=\"1.5\" stroke-dasharray=\"6,4\"/>\n",
                px_x(&p, prep->d_rsm_m), px_y(&p, 0.0), px_x(&p, prep->d_rsm_m), px_y(&p, p.y_max));
        legend_entry(out, k++, "RSM start", "#17becf", true);
    }
    markers(&p, t);
    bc_plot_end(out);
    return ferror(out) ? -EIO : 0;
}
