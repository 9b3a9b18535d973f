/* The SVG charts of bcurve (curves --format svg, montecarlo --svg, the
 * diagnosis report): one frame with round 1-2-5 ticks, a grid, tick labels
 * and axis titles with their units, and markers (vertical lines with a
 * label, points). Each chart keeps its own content; the axes are drawn here
 * so that they look and read the same everywhere. */
#ifndef BC_TOOLS_PLOT_H
#define BC_TOOLS_PLOT_H

#include <stdbool.h>
#include <stdio.h>

typedef struct bc_plot {
    FILE *out;
    double left, top, width, height; /* the frame [px] */
    double x_min, x_max;             /* data range along x */
    double y_min, y_max;             /* and y */
    bool x_reversed;                 /* x_max at the left (distance before a target) */
} bc_plot;

/* 1, 2 or 5 times a power of ten, giving about n steps over span (> 0). */
double bc_plot_step(double span, int n);

/* Widen [*lo, *hi] to multiples of its bc_plot_step(hi - lo, n). */
void bc_plot_round_range(double *lo, double *hi, int n);

/* Pixel of a data value. */
double bc_plot_px(const bc_plot *p, double x);
double bc_plot_py(const bc_plot *p, double y);

/* "<svg ...>" of width x height with a white background and the title
 * (escaped) as <title> and heading; bc_plot_end closes it. */
void bc_plot_begin(FILE *out, double width, double height, const char *title);
void bc_plot_end(FILE *out);

/* The frame, the grid and the labels of round ticks (about nx and ny of
 * them) and the axis titles (x below, y rotated at the left), e.g.
 * "stopping distance [m]". */
void bc_plot_axes(const bc_plot *p, int nx, int ny, const char *x_title, const char *y_title);

/* A vertical line at x over the frame in color (dash: "" or a
 * stroke-dasharray) and its label (escaped, may be NULL) at text row
 * row (0: top) beside it. Nothing if x is outside the range. */
void bc_plot_vline(const bc_plot *p, double x, const char *color, const char *dash,
                   const char *label, int row);

/* A point (circle) at (x, y) with a label to its right; nothing outside. */
void bc_plot_point(const bc_plot *p, double x, double y, const char *color, const char *label);

#endif
