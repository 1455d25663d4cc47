/*
 * src/host/plot_track.c -- track panels (equal-scale axes, the ship's hull outline along the
 * track) and the plot kind track (see vmm/host/plot.h).
 */
#include "plot_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* Hull outline in body axes (x forward, y starboard), scaled by L, B; closed polygon. */
static const double hull_x[] = {-0.50, -0.45, 0.20, 0.40, 0.50, 0.40, 0.20, -0.45, -0.50, -0.50};
static const double hull_y[] = {-0.45, -0.50, -0.50, -0.30, 0.00, 0.30, 0.50, 0.50, 0.45, -0.45};
#define NHULL (sizeof hull_x / sizeof hull_x[0])

/* Is column name a track coordinate c ("x0"/"y0"): c, c_meas or c_mcK? */
static int is_coord(const char *name, const char *c)
{
    size_t n = strlen(c);
    const char *t;
    if (strncmp(name, c, n)) return 0;
    t = name + n;
    if (!*t || !strcmp(t, "_meas")) return 1;
    if (strncmp(t, "_mc", 3) || !t[3]) return 0;
    for (t += 3; *t; t++)
        if (*t < '0' || *t > '9') return 0;
    return 1;
}

/* Equal-scale axes for a track panel: ranges over every run's x0/y0 columns (plus the outline
 * half-length), each at least 0.4 times the other so a long straight run stays readable, and the
 * same tic step on both axes. Resets with put_track_axes_reset. */
int vmm_plot_track_ranges(double *lo, double *hi, double *step, const vmm_run *const *runs, size_t nr,
                          double pad)
{
    return vmm_plot_track_ranges_tc(lo, hi, step, runs, nr, pad, NULL);
}

int vmm_plot_track_ranges_tc(double *lo, double *hi, double *step, const vmm_run *const *runs, size_t nr,
                             double pad, const vmm_plot_tc *tc)
{
    double span[2], c[2], big;
    size_t k, i, j;
    int a;
    lo[0] = lo[1] = HUGE_VAL;
    hi[0] = hi[1] = -HUGE_VAL;
    for (k = 0; k < nr; k++) {
        const vmm_run *r = runs[k];
        if (!r) continue;
        for (j = 0; j < r->ncol; j++) {
            a = is_coord(r->names[j], "x0") ? 0 : is_coord(r->names[j], "y0") ? 1 : -1;
            if (a < 0) continue;
            for (i = 0; i < r->n; i++) {
                double v = VMM_RUN_AT(r, i, j);
                if (!isfinite(v)) continue;
                if (v < lo[a]) lo[a] = v;
                if (v > hi[a]) hi[a] = v;
            }
        }
    }
    if (!(lo[0] <= hi[0]) || !(lo[1] <= hi[1])) return -1;
    if (tc) vmm_plot_turning_extent(lo, hi, tc);
    for (a = 0; a < 2; a++) {
        lo[a] -= pad;
        hi[a] += pad;
        span[a] = hi[a] - lo[a];
        c[a] = 0.5 * (lo[a] + hi[a]);
    }
    big = fmax(span[0], span[1]);
    if (!(big > 0)) big = 1;
    for (a = 0; a < 2; a++) {
        double s = fmax(span[a], 0.4 * big) * 1.06;
        lo[a] = c[a] - 0.5 * s;
        hi[a] = c[a] + 0.5 * s;
    }
    *step = vmm_plot_nice_step(big * 1.06 / 8);
    return 0;
}

void vmm_gp_track_axes(FILE *f, const vmm_run *const *runs, size_t nr, double pad)
{
    double lo[2], hi[2], step;
    if (vmm_plot_track_ranges(lo, hi, &step, runs, nr, pad)) return;
    fprintf(f, "set xrange [%.10g:%.10g]\nset yrange [%.10g:%.10g]\nset xtics %.10g\nset ytics %.10g\n",
            lo[1], hi[1], lo[0], hi[0], step, step);
}

void vmm_gp_track_axes_reset(FILE *f)
{
    fputs("set autoscale xy\nset xtics autofreq\nset ytics autofreq\n", f);
}

/* Extent of the tracks for the default outline size. */
vmm_plot_outline vmm_plot_outline_setup(const vmm_plot_runblk *rb, size_t nr, const vmm_plot_opts *o)
{
    vmm_plot_outline c;
    double xmin = HUGE_VAL, xmax = -HUGE_VAL, ymin = HUGE_VAL, ymax = -HUGE_VAL, dur = 0;
    size_t k, i;
    for (k = 0; k < nr; k++) {
        const vmm_run *r = rb[k].run;
        int cx = vmm_run_col(r, "x0"), cy = vmm_run_col(r, "y0"), ct = vmm_run_col(r, "time");
        if (cx < 0 || cy < 0) continue;
        for (i = 0; i < r->n; i++) {
            double x = VMM_RUN_AT(r, i, cx), y = VMM_RUN_AT(r, i, cy);
            if (isfinite(x)) {
                if (x < xmin) xmin = x;
                if (x > xmax) xmax = x;
            }
            if (isfinite(y)) {
                if (y < ymin) ymin = y;
                if (y > ymax) ymax = y;
            }
        }
        if (VMM_RUN_AT(r, r->n - 1, ct) - VMM_RUN_AT(r, 0, ct) > dur)
            dur = VMM_RUN_AT(r, r->n - 1, ct) - VMM_RUN_AT(r, 0, ct);
    }
    c.L = o->L;
    c.B = o->B;
    if (!(c.L > 0)) {
        double ext = fmax(xmax - xmin, ymax - ymin);
        c.L = isfinite(ext) && ext > 0 ? ext / 10 : 1;
    }
    if (!(c.B > 0)) c.B = 0.18 * c.L;
    c.every = o->outline_every;
    if (c.every == 0) c.every = vmm_plot_nice_step(dur / 10);
    return c;
}

/* $outlineK: one closed polygon per outline time, blank-line separated: columns x0 y0. */
int vmm_gp_outline(FILE *f, int k, const vmm_run *r, vmm_plot_outline c)
{
    int cx = vmm_run_col(r, "x0"), cy = vmm_run_col(r, "y0"), cp = vmm_run_col(r, "psi"),
        ct = vmm_run_col(r, "time");
    size_t i, j;
    int count = 0;
    double next;
    if (c.every < 0 || cx < 0 || cy < 0 || cp < 0) return 0;
    fprintf(f, "$outline%d << EOD\n# x0 y0 (hull of L %.6g m, B %.6g m every %.6g s)\n", k, c.L, c.B,
            c.every);
    next = VMM_RUN_AT(r, 0, ct);
    for (i = 0; i < r->n; i++) {
        double t = VMM_RUN_AT(r, i, ct), x = VMM_RUN_AT(r, i, cx), y = VMM_RUN_AT(r, i, cy),
               p = VMM_RUN_AT(r, i, cp);
        if (t + 1e-9 * fabs(c.every) < next) continue;
        if (!isfinite(x) || !isfinite(y) || !isfinite(p)) continue;
        while (next <= t + 1e-9 * fabs(c.every)) next += c.every;
        for (j = 0; j < NHULL; j++) {
            double bx = hull_x[j] * c.L, by = hull_y[j] * c.B;
            vmm_gp_num(f, x + bx * cos(p) - by * sin(p));
            fputc(' ', f);
            vmm_gp_num(f, y + bx * sin(p) + by * cos(p));
            fputc('\n', f);
        }
        fputc('\n', f);
        count++;
    }
    fputs("EOD\n\n", f);
    return count;
}

/* The track panel of nr runs (+ outlines). First run style: measured when measured_first. */
void vmm_gp_track_panel(FILE *f, const vmm_plot_runblk *rb, size_t nr, const int *noutl, double every,
                        int measured_first)
{
    size_t k;
    int first = 1, outline_titled = 0;
    char ev[32];
    fputs("set xlabel 'y0 [m]  (east)'\nset ylabel 'x0 [m]  (north)'\nplot ", f);
    for (k = 0; k < nr; k++) {
        if (!rb[k].bcol[VMM_PQ_X0] || !rb[k].bcol[VMM_PQ_Y0]) continue;
        if (!first) fputs(", \\\n     ", f);
        first = 0;
        fprintf(f, "$run%zu %susing %d:%d with lines lw %s lc rgb '%s'%s title ", k + 1,
                vmm_gp_every(ev, rb[k].run->n), rb[k].bcol[VMM_PQ_Y0], rb[k].bcol[VMM_PQ_X0],
                (measured_first && k == 0) ? "2.5" : "1.5", rb[k].color,
                (!measured_first || k == 0) ? "" : " dt 2");
        vmm_gp_text(f, rb[k].label);
        fputs(" noenhanced", f);
        if (noutl[k] > 0) {
            /* thin and translucent (alpha 0x80 of #aarrggbb), so that the track shows through */
            fprintf(f, ", \\\n     $outline%zu using 2:1 with lines lw 0.8 lc rgb '#80%s' ", k + 1,
                    rb[k].color + (rb[k].color[0] == '#'));
            if (!outline_titled) {
                fprintf(f, "title 'ship every %g s'", every);
                outline_titled = 1;
            } else {
                fputs("notitle", f);
            }
        }
    }
    fputs("\n", f);
}

int vmm_plot_kind_track(FILE *f, const vmm_plot_runblk *rb, size_t nrb, const vmm_plot_opts *o, vmm_err *err)
{
    const vmm_run *tr[VMM_PLOT_MAXIN];
    vmm_plot_outline oc = vmm_plot_outline_setup(rb, nrb, o);
    int *noutl = calloc(nrb, sizeof *noutl);
    vmm_plot_tc tc;
    double lo[2], hi[2], step;
    size_t k;
    if (!noutl) return vmm_err_set(err, "plot: out of memory");
    for (k = 0; k < nrb; k++) noutl[k] = vmm_gp_outline(f, (int)k + 1, rb[k].run, oc);
    vmm_gp_title(f, o, NULL);
    fputs("set size ratio -1\n", f);
    for (k = 0; k < nrb && k < VMM_PLOT_MAXIN; k++) tr[k] = rb[k].run;
    /* the first run's turning circle dimensioned (a zigzag or a short turn: none) */
    vmm_plot_turning_find(&tc, nrb ? rb[0].run : NULL, o->L);
    if (vmm_plot_track_ranges_tc(lo, hi, &step, tr, k, 0.5 * oc.L, &tc) == 0) {
        fprintf(f, "set xrange [%.10g:%.10g]\nset yrange [%.10g:%.10g]\nset xtics %.10g\nset ytics %.10g\n",
                lo[1], hi[1], lo[0], hi[0], step, step);
        vmm_gp_turning_marks(f, &tc, lo, hi, 0.5, 0);
    }
    vmm_gp_track_panel(f, rb, nrb, noutl, oc.every, 0);
    free(noutl);
    return 0;
}
