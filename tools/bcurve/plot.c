/* SVG chart frames (plot.h). */
#include "plot.h"

#include <math.h>

#include "args.h"

/* Marker labels stay legible over bars and curves: a white outline. */
#define HALO " stroke=\"#ffffff\" stroke-width=\"3\" paint-order=\"stroke\""

double bc_plot_step(double span, int n)
{
    if (!(span > 0) || n < 1)
        return 1.0;
    double raw = span / n, mag = pow(10.0, floor(log10(raw)));
    double f = raw / mag;
    return (f < 1.5 ? 1.0 : f < 3.5 ? 2.0 : f < 7.5 ? 5.0 : 10.0) * mag;
}

void bc_plot_round_range(double *lo, double *hi, int n)
{
    double s = bc_plot_step(*hi - *lo, n);
    *lo = floor(*lo / s + 1e-9) * s;
    *hi = ceil(*hi / s - 1e-9) * s;
}

double bc_plot_px(const bc_plot *p, double x)
{
    double f = (x - p->x_min) / (p->x_max - p->x_min);
    return p->left + (p->x_reversed ? 1.0 - f : f) * p->width;
}

double bc_plot_py(const bc_plot *p, double y)
{
    return p->top + p->height - (y - p->y_min) / (p->y_max - p->y_min) * p->height;
}

void bc_plot_begin(FILE *out, double width, double height, const char *title)
{
    fprintf(out,
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%.0f\" height=\"%.0f\" "
            "viewBox=\"0 0 %.0f %.0f\" font-family=\"sans-serif\" font-size=\"12\">\n"
            "<rect width=\"100%%\" height=\"100%%\" fill=\"#ffffff\"/>\n<title>",
            width, height, width, height);
    bc_args_xml_text(out, title);
    fputs("</title>\n", out);
}

void bc_plot_end(FILE *out)
{
    fputs("</svg>\n", out);
}

/* A tick value as text: -0 as 0, at most the step's decimals. */
static void tick_text(FILE *out, double v, double step)
{
    if (fabs(v) < step * 1e-9)
        v = 0.0;
    int dec = step >= 1.0 ? 0 : (int)ceil(-log10(step) - 1e-9);
    fprintf(out, "%.*f", dec, v);
}

void bc_plot_axes(const bc_plot *p, int nx, int ny, const char *x_title, const char *y_title)
{
    FILE *out = p->out;
    double x0 = p->left, x1 = p->left + p->width, y0 = p->top + p->height, y1 = p->top;
    double sx = bc_plot_step(p->x_max - p->x_min, nx);
    for (double x = ceil(p->x_min / sx - 1e-9) * sx; x <= p->x_max + sx * 1e-9; x += sx) {
        double X = bc_plot_px(p, x);
        fprintf(out,
                "<line x1=\"%.2f\" y1=\"%.2f\" x2=\"%.2f\" y2=\"%.2f\" stroke=\"#dddddd\"/>\n"
                "<line x1=\"%.2f\" y1=\"%.2f\" x2=\"%.2f\" y2=\"%.2f\" stroke=\"#444444\"/>\n"
                "<text x=\"%.2f\" y=\"%.2f\" font-size=\"11\" text-anchor=\"middle\">",
                X, y0, X, y1, X, y0, X, y0 + 4, X, y0 + 16);
        tick_text(out, x, sx);
        fputs("</text>\n", out);
    }
    double sy = bc_plot_step(p->y_max - p->y_min, ny);
    for (double y = ceil(p->y_min / sy - 1e-9) * sy; y <= p->y_max + sy * 1e-9; y += sy) {
        double Y = bc_plot_py(p, y);
        fprintf(out,
                "<line x1=\"%.2f\" y1=\"%.2f\" x2=\"%.2f\" y2=\"%.2f\" stroke=\"#dddddd\"/>\n"
                "<line x1=\"%.2f\" y1=\"%.2f\" x2=\"%.2f\" y2=\"%.2f\" stroke=\"#444444\"/>\n"
                "<text x=\"%.2f\" y=\"%.2f\" font-size=\"11\" text-anchor=\"end\">",
                x0, Y, x1, Y, x0 - 4, Y, x0, Y, x0 - 6, Y + 4);
        tick_text(out, y, sy);
        fputs("</text>\n", out);
    }
    fprintf(out,
            "<rect x=\"%.2f\" y=\"%.2f\" width=\"%.2f\" height=\"%.2f\" fill=\"none\" "
            "stroke=\"#444444\"/>\n<text x=\"%.2f\" y=\"%.2f\" font-size=\"13\" "
            "text-anchor=\"middle\">",
            x0, y1, p->width, p->height, 0.5 * (x0 + x1), y0 + 36);
    bc_args_xml_text(out, x_title);
    double ym = 0.5 * (y0 + y1), xt = x0 - 50 > 14 ? x0 - 50 : 14;
    fprintf(out,
            "</text>\n<text x=\"%.2f\" y=\"%.2f\" font-size=\"13\" text-anchor=\"middle\" "
            "transform=\"rotate(-90 %.2f %.2f)\">",
            xt, ym, xt, ym);
    bc_args_xml_text(out, y_title);
    fputs("</text>\n", out);
}

void bc_plot_vline(const bc_plot *p, double x, const char *color, const char *dash,
                   const char *label, int row)
{
    if (!(x >= p->x_min && x <= p->x_max))
        return;
    double X = bc_plot_px(p, x);
    fprintf(p->out,
            "<line x1=\"%.2f\" y1=\"%.2f\" x2=\"%.2f\" y2=\"%.2f\" stroke=\"%s\" "
            "stroke-width=\"1.5\"%s%s%s/>\n",
            X, p->top, X, p->top + p->height, color, dash && dash[0] ? " stroke-dasharray=\"" : "",
            dash && dash[0] ? dash : "", dash && dash[0] ? "\"" : "");
    if (label) { /* right of the line, or left of it near the right edge */
        bool left = X > p->left + 0.75 * p->width;
        fprintf(p->out,
                "<text x=\"%.2f\" y=\"%.2f\" font-size=\"11\" fill=\"%s\" "
                "text-anchor=\"%s\"" HALO ">",
                left ? X - 3 : X + 3, p->top + 12 + 13.0 * row, color, left ? "end" : "start");
        bc_args_xml_text(p->out, label);
        fputs("</text>\n", p->out);
    }
}

void bc_plot_point(const bc_plot *p, double x, double y, const char *color, const char *label)
{
    if (!(x >= p->x_min && x <= p->x_max && y >= p->y_min && y <= p->y_max))
        return;
    double X = bc_plot_px(p, x), Y = bc_plot_py(p, y);
    fprintf(p->out, "<circle cx=\"%.2f\" cy=\"%.2f\" r=\"4\" fill=\"%s\"/>\n", X, Y, color);
    if (label) {
        bool left = X > p->left + 0.75 * p->width;
        fprintf(p->out,
                "<text x=\"%.2f\" y=\"%.2f\" font-size=\"11\" fill=\"%s\" "
                "text-anchor=\"%s\"" HALO ">",
                left ? X - 6 : X + 6, Y - 6, color, left ? "end" : "start");
        bc_args_xml_text(p->out, label);
        fputs("</text>\n", p->out);
    }
}
