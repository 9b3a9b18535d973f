/* Output of bcurve diagnose (dg_report.h). */
#include "dg_report.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "args.h"
#include "plot.h"

static json_t *num(double v)
{
    return isfinite(v) ? json_real(v) : json_null();
}

static const char *brake_name(const bc_dg_run *r)
{
    return r->mode == BC_BRAKE_EMERGENCY ? "emergency" : "service";
}

static json_t *gap_json(const bc_dg_gap *g, const bc_dg_run *runs, int n_runs)
{
    json_t *o = json_object(), *arr = json_array(), *all = json_object();
    for (int i = 0; i < n_runs; i++) {
        json_t *r = json_object();
        json_object_set_new(r, "name", json_string(runs[i].name));
        json_object_set_new(r, "rms_speed_mps", num(g->run[i].rms_speed_mps));
        json_object_set_new(r, "stop_distance_error_m", num(g->run[i].stop_distance_error_m));
        json_array_append_new(arr, r);
    }
    json_object_set_new(all, "rms_speed_mps", num(g->rms_speed_mps));
    json_object_set_new(all, "stop_distance_error_m", num(g->stop_distance_error_m));
    json_object_set_new(o, "runs", arr);
    json_object_set_new(o, "overall", all);
    return o;
}

static json_t *noise_json(const bc_dg_noise_est *e)
{
    if (!e->used)
        return json_null();
    json_t *o = json_object();
    json_object_set_new(o, "sigma_innovation", num(e->sigma));
    json_object_set_new(o, "phi", num(e->phi));
    json_object_set_new(o, "n", json_integer((json_int_t)e->n));
    return o;
}

static json_t *candidate_json(const bc_dg_candidate *c)
{
    const bc_dg_effect_def *d = &bc_dg_effect_defs()[c->effect];
    json_t *o = json_object(), *p = json_object();
    json_object_set_new(o, "round", json_integer(c->round));
    json_object_set_new(o, "name", json_string(d->name));
    json_object_set_new(o, "bic", num(c->bic));
    json_object_set_new(o, "aic", num(c->aic));
    json_object_set_new(o, "delta_bic", num(c->delta_bic));
    for (int k = 0; k < d->n_params; k++) {
        json_t *q = json_object(), *ci = json_array();
        json_object_set_new(q, "value", num(c->value[k]));
        json_array_append_new(ci, num(c->ci_lo[k]));
        json_array_append_new(ci, num(c->ci_hi[k]));
        json_object_set_new(q, "ci95", ci);
        json_object_set_new(q, "at_bound", json_boolean(c->at_bound[k]));
        json_object_set_new(p, d->params[k].key, q);
    }
    json_object_set_new(o, "parameters", p);
    if (c->loo_done) {
        json_t *l = json_object();
        json_object_set_new(l, "rms_speed_mps", num(c->loo_rms_mps));
        json_object_set_new(l, "base_rms_speed_mps", num(c->loo_base_rms_mps));
        json_object_set_new(o, "leave_one_out", l);
    } else {
        json_object_set_new(o, "leave_one_out", json_null());
    }
    json_object_set_new(o, "named", json_boolean(c->named));
    return o;
}

static const bc_dg_candidate *named_candidate(const bc_dg_result *r, int effect)
{
    for (int i = 0; i < r->n_candidates; i++) {
        if (r->candidates[i].effect == effect && r->candidates[i].named)
            return &r->candidates[i];
    }
    return NULL;
}

json_t *bc__dg_report_json(const bc_dg_result *r, const bc_dg_run *runs, int n_runs,
                           const char *train_path, const char *model_path, json_t *model_doc)
{
    const bc_dg_effect_def *defs = bc_dg_effect_defs();
    json_t *o = json_object();
    json_object_set_new(o, "format", json_string("brakecurve-diagnosis/1"));
    json_object_set_new(o, "train", json_string(train_path));
    json_t *ra = json_array();
    for (int i = 0; i < n_runs; i++) {
        json_t *x = json_object();
        json_object_set_new(x, "name", json_string(runs[i].name));
        json_object_set_new(x, "brake", json_string(brake_name(&runs[i])));
        json_object_set_new(x, "demand", num(runs[i].demand));
        json_object_set_new(x, "v0_kmh", num(runs[i].v0_mps * 3.6));
        json_object_set_new(x, "samples", json_integer((json_int_t)runs[i].n));
        json_object_set_new(x, "cylinder_pressure_measured", json_boolean(runs[i].has_p_bc));
        json_object_set_new(x, "stop_distance_m", num(runs[i].stop_distance_m));
        json_array_append_new(ra, x);
    }
    json_object_set_new(o, "runs", ra);
    json_object_set_new(o, "verdict", json_string(bc_dg_verdict_name(r->verdict)));
    json_t *eff = json_array();
    for (int k = 0; k < r->n_named; k++) {
        const bc_dg_candidate *c = named_candidate(r, r->named[k]);
        const bc_dg_effect_def *d = &defs[r->named[k]];
        json_t *e = json_object(), *p = json_object(), *ci = json_object();
        json_object_set_new(e, "name", json_string(d->name));
        for (int j = 0; c && j < d->n_params; j++) {
            /* the final model's values (refitted with later effects) */
            double v = *(const double *)(const void *)((const char *)&r->final.effects +
                                                       d->params[j].offset);
            json_t *iv = json_array();
            json_array_append_new(iv, num(c->ci_lo[j]));
            json_array_append_new(iv, num(c->ci_hi[j]));
            json_object_set_new(p, d->params[j].key, num(v));
            json_object_set_new(ci, d->params[j].key, iv);
        }
        json_object_set_new(e, "parameters", p);
        json_object_set_new(e, "ci95_when_added", ci);
        json_object_set_new(e, "signature", json_string(d->signature));
        json_array_append_new(eff, e);
    }
    json_object_set_new(o, "effects", eff);
    if (r->ambiguous[0] >= 0) {
        json_t *am = json_object(), *names = json_array();
        json_array_append_new(names, json_string(defs[r->ambiguous[0]].name));
        json_array_append_new(names, json_string(defs[r->ambiguous[1]].name));
        json_object_set_new(am, "candidates", names);
        const bc_dg_discriminator *dz = &r->discriminator;
        if (dz->valid) {
            json_t *run = json_object(), *dd = json_object();
            json_object_set_new(
                run, "brake",
                json_string(dz->mode == BC_BRAKE_EMERGENCY ? "emergency" : "service"));
            json_object_set_new(run, "demand", num(dz->demand));
            json_object_set_new(run, "v0_kmh", num(dz->v0_mps * 3.6));
            json_object_set_new(dd, defs[r->ambiguous[0]].name, num(dz->stop_distance_m[0]));
            json_object_set_new(dd, defs[r->ambiguous[1]].name, num(dz->stop_distance_m[1]));
            json_object_set_new(run, "predicted_stop_distance_m", dd);
            json_object_set_new(run, "measure_cylinder_pressure",
                                json_boolean(dz->measure_pressure));
            json_object_set_new(am, "discriminating_run", run);
        }
        json_object_set_new(o, "ambiguous", am);
    } else {
        json_object_set_new(o, "ambiguous", json_null());
    }
    json_t *cands = json_array();
    for (int i = 0; i < r->n_candidates; i++)
        json_array_append_new(cands, candidate_json(&r->candidates[i]));
    json_object_set_new(o, "candidates", cands);
    json_t *crit = json_object();
    json_object_set_new(crit, "name", json_string("BIC"));
    json_object_set_new(crit, "decisive_delta", json_real(BC_DG_DECISIVE_BIC));
    json_object_set_new(crit, "ambiguous_within", json_real(BC_DG_AMBIGUOUS_BIC));
    json_object_set_new(crit, "base_bic", num(r->base.bic));
    json_object_set_new(crit, "final_bic", num(r->final.bic));
    json_object_set_new(o, "criterion", crit);
    json_t *nu = json_object(), *dv = json_array();
    json_object_set_new(nu, "mass_factor", num(r->final.mass_factor));
    json_object_set_new(nu, "davis_factor", num(r->final.davis_factor));
    for (int i = 0; i < n_runs; i++)
        json_array_append_new(dv, num(r->final.dv0_mps[i]));
    json_object_set_new(nu, "dv0_mps", dv);
    json_object_set_new(o, "nuisances", nu);
    json_t *nz = json_object();
    json_object_set_new(nz, "speed", noise_json(&r->final.noise[BC_DG_Q_SPEED]));
    json_object_set_new(nz, "cylinder_pressure", noise_json(&r->final.noise[BC_DG_Q_PRESSURE]));
    json_object_set_new(nz, "stop_distance", noise_json(&r->final.noise[BC_DG_Q_DISTANCE_SUMMARY]));
    json_object_set_new(o, "noise", nz);
    json_t *segs = json_array();
    for (int i = 0; i < r->n_segments; i++) {
        const bc_dg_segment *s = &r->segments[i];
        json_t *x = json_object();
        json_object_set_new(x, "run", json_string(runs[s->run].name));
        json_object_set_new(x, "quantity", json_string(bc_dg_quantity_name(s->quantity)));
        json_object_set_new(x, "t_start_s", num(s->t_start_s));
        json_object_set_new(x, "t_end_s", num(s->t_end_s));
        json_object_set_new(x, "v_start_mps", num(s->v_start_mps));
        json_object_set_new(x, "v_end_mps", num(s->v_end_mps));
        json_object_set_new(x, "e_start_j_per_kg", num(s->e_start_j_per_kg));
        json_object_set_new(x, "e_end_j_per_kg", num(s->e_end_j_per_kg));
        json_object_set_new(x, "mean_residual", num(s->mean_residual));
        json_object_set_new(x, "z", num(s->z));
        json_array_append_new(segs, x);
    }
    json_object_set_new(o, "segments", segs);
    json_object_set_new(o, "segments_truncated", json_boolean(r->segments_truncated));
    json_object_set_new(o, "gap_before", gap_json(&r->gap_before, runs, n_runs));
    json_object_set_new(o, "gap_after", gap_json(&r->gap_after, runs, n_runs));
    json_t *mo = json_object();
    json_object_set_new(mo, "path", model_path ? json_string(model_path) : json_null());
    json_object_set(mo, "train", model_doc);
    json_object_set_new(o, "model_out", mo);
    json_object_set_new(o, "simulations", json_integer(r->simulations));
    json_object_set_new(o, "failed_candidates", json_integer(r->n_failed_candidates));
    return o;
}

/* ---- SVG plots ---- */

typedef struct series {
    const double *x, *y;
    size_t n;
    const char *color, *label;
    int dashed;
} series;

typedef struct band {
    double x0, x1;
} band;

static void chart(FILE *f, const char *title, const char *xl, const char *yl, const series *s,
                  int ns, const band *b, int nb)
{
    const double W = 640, H = 260, L = 60, R = 150, T = 28, B = 40;
    double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
    for (int k = 0; k < ns; k++) {
        for (size_t i = 0; i < s[k].n; i++) {
            if (!isfinite(s[k].x[i]) || !isfinite(s[k].y[i]))
                continue;
            x0 = fmin(x0, s[k].x[i]);
            x1 = fmax(x1, s[k].x[i]);
            y0 = fmin(y0, s[k].y[i]);
            y1 = fmax(y1, s[k].y[i]);
        }
    }
    if (!(x1 > x0)) {
        x0 = 0;
        x1 = 1;
    }
    if (!(y1 > y0)) {
        y0 -= 1;
        y1 += 1;
    }
    /* round 1-2-5 ends, a grid and the units (plot.h) */
    bc_plot p = {f, L, T, W - L - R, H - T - B, x0, x1, y0, y1, false};
    bc_plot_round_range(&p.x_min, &p.x_max, 6);
    bc_plot_round_range(&p.y_min, &p.y_max, 4);
    bc_plot_begin(f, W, H + 6, title);
    fprintf(f, "<text x=\"%.0f\" y=\"16\" font-size=\"13\">", L);
    bc_args_xml_text(f, title);
    fprintf(f, "</text>\n");
    for (int k = 0; k < nb; k++)
        fprintf(f, "<rect x=\"%.1f\" y=\"%.0f\" width=\"%.1f\" height=\"%.0f\" fill=\"#fdd\"/>\n",
                bc_plot_px(&p, b[k].x0), T,
                fmax(bc_plot_px(&p, b[k].x1) - bc_plot_px(&p, b[k].x0), 1.0), H - T - B);
    bc_plot_axes(&p, 6, 4, xl, yl);
    for (int k = 0; k < ns; k++) {
        fprintf(f, "<polyline fill=\"none\" stroke=\"%s\" stroke-width=\"1.4\"%s points=\"",
                s[k].color, s[k].dashed ? " stroke-dasharray=\"5 3\"" : "");
        for (size_t i = 0; i < s[k].n; i++) {
            if (isfinite(s[k].x[i]) && isfinite(s[k].y[i]))
                fprintf(f, "%.1f,%.1f ", bc_plot_px(&p, s[k].x[i]), bc_plot_py(&p, s[k].y[i]));
        }
        fprintf(f,
                "\"/>\n<line x1=\"%.0f\" y1=\"%.0f\" x2=\"%.0f\" y2=\"%.0f\" stroke=\"%s\"%s/>"
                "<text x=\"%.0f\" y=\"%.0f\">",
                W - R + 8, T + 14.0 * k + 6, W - R + 28, T + 14.0 * k + 6, s[k].color,
                s[k].dashed ? " stroke-dasharray=\"5 3\"" : "", W - R + 32, T + 14.0 * k + 10);
        bc_args_xml_text(f, s[k].label);
        fprintf(f, "</text>\n");
    }
    bc_plot_end(f);
}

static void scores_chart(FILE *f, const bc_dg_result *r)
{
    const bc_dg_effect_def *d = bc_dg_effect_defs();
    const double W = 640, row = 18;
    double H = 70 + row * r->n_candidates, lo = 0.0;
    for (int i = 0; i < r->n_candidates; i++)
        lo = fmin(lo, r->candidates[i].delta_bic);
    double hi = 20.0, L = 250, R = 70;
    lo = fmin(lo, -20.0);
#define SX(x) (L + ((x)-lo) / (hi - lo) * (W - L - R))
    fprintf(f,
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%.0f\" height=\"%.0f\" "
            "font-family=\"sans-serif\" font-size=\"11\">\n<text x=\"4\" y=\"14\" "
            "font-size=\"13\">Candidates: delta BIC against the model of their round "
            "(decisive below -%.0f)</text>\n",
            W, H, BC_DG_DECISIVE_BIC);
    for (int i = 0; i < r->n_candidates; i++) {
        const bc_dg_candidate *c = &r->candidates[i];
        double y = 26 + row * i, a = SX(fmin(c->delta_bic, 0.0)), b = SX(fmax(c->delta_bic, 0.0));
        fprintf(f, "<text x=\"4\" y=\"%.0f\">round %d %s%s</text>\n", y + 12, c->round,
                d[c->effect].name, c->named ? " (named)" : "");
        fprintf(f, "<rect x=\"%.1f\" y=\"%.0f\" width=\"%.1f\" height=\"%.0f\" fill=\"%s\"/>\n", a,
                y + 2, fmax(b - a, 1.0), row - 4, c->named ? "#2a7" : "#88a");
        fprintf(f, "<text x=\"%.1f\" y=\"%.0f\">%.1f</text>\n", fmax(b, SX(0.0)) + 4, y + 12,
                c->delta_bic);
    }
    fprintf(f,
            "<line x1=\"%.1f\" y1=\"20\" x2=\"%.1f\" y2=\"%.0f\" stroke=\"#000\"/>\n"
            "<line x1=\"%.1f\" y1=\"20\" x2=\"%.1f\" y2=\"%.0f\" stroke=\"#c00\" "
            "stroke-dasharray=\"4 3\"/>\n",
            SX(0.0), SX(0.0), H - 30, SX(-BC_DG_DECISIVE_BIC), SX(-BC_DG_DECISIVE_BIC), H - 30);
    /* the delta BIC scale: round 1-2-5 ticks (plot.h) */
    double st = bc_plot_step(hi - lo, 6);
    for (double v = ceil(lo / st - 1e-9) * st; v <= hi + st * 1e-9; v += st)
        fprintf(f,
                "<line x1=\"%.1f\" y1=\"%.0f\" x2=\"%.1f\" y2=\"%.0f\" stroke=\"#444\"/>"
                "<text x=\"%.1f\" y=\"%.0f\" text-anchor=\"middle\">%.0f</text>\n",
                SX(v), H - 30, SX(v), H - 26, SX(v), H - 16, fabs(v) < 1e-9 ? 0.0 : v);
    fprintf(f, "<text x=\"%.1f\" y=\"%.0f\" text-anchor=\"middle\">delta BIC [-]</text>\n</svg>\n",
            SX(0.5 * (lo + hi)), H - 3);
#undef SX
}

/* Measured deceleration: the column where measured, else from the speed. */
static void decel_measured(const bc_dg_run *r, double *out)
{
    for (size_t k = 0; k < r->n; k++) {
        if (r->has_a) {
            out[k] = -r->a_mps2[k];
        } else {
            size_t a = k ? k - 1 : k, b = k + 1 < r->n ? k + 1 : k;
            out[k] = b > a ? -(r->v_mps[b] - r->v_mps[a]) / (r->t_s[b] - r->t_s[a]) : NAN;
        }
    }
}

static int run_section(FILE *f, FILE *csv, const bc_dg_result *res, int i, const bc_dg_run *r,
                       const bc_train *before, const bc_train *after, double dt_s)
{
    bc_dg_sim sb, sa;
    bc_dg_work w = {NULL, 0, 0};
    double *buf = malloc(5 * (r->n ? r->n : 1) * sizeof *buf);
    if (!buf || bc_dg_sim_alloc(r, &sb) < 0 || bc_dg_sim_alloc(r, &sa) < 0) {
        free(buf);
        return -ENOMEM;
    }
    int rc = bc_dg_simulate(before, r, r->v0_mps, dt_s, &w, &sb);
    if (rc == 0)
        rc = bc_dg_simulate(after, r, r->v0_mps, dt_s, &w, &sa);
    if (rc == 0) {
        double *am = buf, *ab = buf + r->n, *aa = buf + 2 * r->n, *res_b = buf + 3 * r->n,
               *res_a = buf + 4 * r->n;
        decel_measured(r, am);
        for (size_t k = 0; k < r->n; k++) {
            ab[k] = -sb.a_mps2[k];
            aa[k] = -sa.a_mps2[k];
            res_b[k] = r->v_mps[k] - sb.v_mps[k];
            res_a[k] = r->v_mps[k] - sa.v_mps[k];
            /* kinetic energy dissipated since the command, per kg */
            double e = r->t_s[k] >= 0.0 && !isnan(r->v_mps[k])
                           ? 0.5 * (r->v0_mps * r->v0_mps - r->v_mps[k] * r->v_mps[k])
                           : 0.0;
            fprintf(csv, "%s,%.4f,%.5g,%.5g,%.5g,%.5g,%.5g,%.5g,%.5g,%.5g,%.5g,%.5g,%.5g\n",
                    r->name, r->t_s[k], r->v_mps[k], e, sb.v_mps[k], sa.v_mps[k], res_b[k],
                    res_a[k], am[k] - ab[k], am[k] - aa[k], r->p_bc_bar[k] - sb.p_bc_bar[k],
                    r->p_bc_bar[k] - sa.p_bc_bar[k], r->s_m[k] - sa.s_m[k]);
        }
        band bands[BC_DG_MAX_SEGMENTS];
        int nb = 0;
        for (int s = 0; s < res->n_segments; s++) {
            if (res->segments[s].run == i && res->segments[s].quantity == 0)
                bands[nb++] = (band){res->segments[s].t_start_s, res->segments[s].t_end_s};
        }
        fprintf(f, "<h3>");
        bc_args_xml_text(f, r->name);
        fprintf(f, " (%s, demand %.2f, %.1f km/h)</h3>\n", brake_name(r), r->demand,
                r->v0_mps * 3.6);
        series sp[3] = {{r->t_s, r->v_mps, r->n, "#000", "measured", 0},
                        {r->t_s, sb.v_mps, r->n, "#c33", "model before", 1},
                        {r->t_s, sa.v_mps, r->n, "#27c", "model after", 0}};
        chart(f, "Speed", "t [s]", "v [m/s]", sp, 3, NULL, 0);
        series sd[3] = {{r->t_s, am, r->n, "#000", "measured", 0},
                        {r->t_s, ab, r->n, "#c33", "model before", 1},
                        {r->t_s, aa, r->n, "#27c", "model after", 0}};
        chart(f, "Deceleration", "t [s]", "-a [m/s^2]", sd, 3, NULL, 0);
        series sr[2] = {{r->t_s, res_b, r->n, "#c33", "before", 0},
                        {r->t_s, res_a, r->n, "#27c", "after", 0}};
        chart(f, "Speed residual (measured - model); flagged segments shaded", "t [s]", "dv [m/s]",
              sr, 2, bands, nb);
    }
    bc_dg_work_free(&w);
    bc_dg_sim_free(&sb);
    bc_dg_sim_free(&sa);
    free(buf);
    return rc;
}

int bc__dg_report_files(const char *dir, json_t *doc, const bc_dg_result *r, const bc_train *before,
                        const bc_train *after, const bc_dg_run *runs, int n_runs, double dt_s,
                        char *err, size_t errlen)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/diagnosis.json", dir);
    if (json_dump_file(doc, path, JSON_INDENT(2) | JSON_REAL_PRECISION(8)) < 0) {
        snprintf(err, errlen, "%s: cannot write", path);
        return -EIO;
    }
    snprintf(path, sizeof path, "%s/report.html", dir);
    FILE *f = fopen(path, "w");
    char cpath[4096];
    snprintf(cpath, sizeof cpath, "%s/residuals.csv", dir);
    FILE *csv = fopen(cpath, "w");
    if (!f || !csv) {
        if (f)
            fclose(f);
        if (csv)
            fclose(csv);
        snprintf(err, errlen, "%s: cannot write: %s", f ? cpath : path, strerror(errno));
        return -EIO;
    }
    fprintf(csv, "run,t_s,v_measured_mps,e_dissipated_j_per_kg,v_before_mps,v_after_mps,"
                 "dv_before_mps,dv_after_mps,ddecel_before_mps2,ddecel_after_mps2,"
                 "dp_bc_before_bar,dp_bc_after_bar,ds_after_m\n");
    const bc_dg_effect_def *d = bc_dg_effect_defs();
    fprintf(f,
            "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>bcurve diagnose"
            "</title></head>\n<body style=\"font-family:sans-serif;max-width:900px\">\n"
            "<h1>bcurve diagnose</h1>\n<p>Verdict: <b>%s</b>",
            bc_dg_verdict_name(r->verdict));
    for (int k = 0; k < r->n_named; k++)
        fprintf(f, "%s%s", k ? ", " : ": ", d[r->named[k]].name);
    if (r->ambiguous[0] >= 0)
        fprintf(f, " (could not tell %s from %s)", d[r->ambiguous[0]].name,
                d[r->ambiguous[1]].name);
    fprintf(f,
            ". Nuisances: mass x %.4f, Davis x %.3f. RMS speed gap %.4f m/s before, %.4f m/s "
            "after; stopping-distance error (RMS) %.2f m before, %.2f m after.</p>\n",
            r->final.mass_factor, r->final.davis_factor, r->gap_before.rms_speed_mps,
            r->gap_after.rms_speed_mps, r->gap_before.stop_distance_error_m,
            r->gap_after.stop_distance_error_m);
    scores_chart(f, r);
    int rc = 0;
    for (int i = 0; i < n_runs && rc == 0; i++) {
        if (runs[i].n > 0)
            rc = run_section(f, csv, r, i, &runs[i], before, after, dt_s);
    }
    fprintf(f, "</body></html>\n");
    if (fclose(f) != 0 || rc < 0)
        rc = rc < 0 ? rc : -EIO;
    if (fclose(csv) != 0 && rc == 0)
        rc = -EIO;
    if (rc < 0)
        snprintf(err, errlen, "%s: cannot write the report (error %d)", path, rc);
    return rc;
}
