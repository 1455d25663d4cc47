/*
 * src/host/plot_timeseries.c -- time-series panels (one quantity against time, every run that
 * has it) and the plot kind timeseries (see vmm/host/plot.h).
 */
#include "plot_internal.h"

#include <math.h>

/* Time-series quantities to draw: those in the list present in at least one run. */
int vmm_plot_ts_quantities(int *qs, const vmm_plot_runblk *rb, size_t nr, const int *want, int nwant)
{
    int n = 0, i;
    size_t k;
    for (i = 0; i < nwant; i++)
        for (k = 0; k < nr; k++)
            if (rb[k].bcol[want[i]]) {
                qs[n++] = want[i];
                break;
            }
    return n;
}

/* One time-series panel of quantity q for the runs that have it; key only when key != 0. */
void vmm_gp_ts_panel(FILE *f, const vmm_plot_runblk *rb, size_t nr, int q, int key, int xlabel,
                     int measured_first)
{
    size_t k;
    int first = 1;
    char y[64], ev[32];
    fprintf(f, "set ylabel '%s'\n", vmm_plot_qlabel[q]);
    if (xlabel) fputs("set xlabel 'time [s]'\nset format x '%g'\n", f);
    else fputs("unset xlabel\nset format x ''\n", f);
    if (key) fputs("set key\n", f);
    else fputs("unset key\n", f);
    { /* the tic step from the range of the curves: about four intervals, never crowded */
        double lo = HUGE_VAL, hi = -HUGE_VAL, sc = vmm_plot_qdeg[q] ? 180 / VMM_PI_D : 1;
        size_t i;
        for (k = 0; k < nr; k++) {
            int c = vmm_run_col(rb[k].run, vmm_plot_qname[q]);
            if (!rb[k].bcol[q] || c < 0) continue;
            for (i = 0; i < rb[k].run->n; i++) {
                double v = VMM_RUN_AT(rb[k].run, i, c) * sc;
                if (!isfinite(v)) continue;
                lo = v < lo ? v : lo;
                hi = v > hi ? v : hi;
            }
        }
        vmm_gp_tics_for_range(f, "ytics", lo, hi, 4);
    }
    fputs("plot ", f);
    for (k = 0; k < nr; k++) {
        if (!rb[k].bcol[q]) continue;
        if (!first) fputs(", \\\n     ", f);
        first = 0;
        vmm_gp_ycol(y, sizeof y, rb[k].bcol[q], vmm_plot_qdeg[q]);
        fprintf(f, "$run%zu %susing 1:%s with lines lw %s lc rgb '%s'%s title ", k + 1,
                vmm_gp_every(ev, rb[k].run->n), y, (measured_first && k == 0) ? "2.5" : "1.5", rb[k].color,
                (!measured_first || k == 0) ? "" : " dt 2");
        vmm_gp_text(f, rb[k].label);
        fputs(" noenhanced", f);
    }
    fputs("\nset ytics autofreq\n", f);
}

/* The panels of the kind timeseries, in this order when present. */
static const int ts_want[5] = {VMM_PQ_PSI, VMM_PQ_R, VMM_PQ_DELTA, VMM_PQ_U, VMM_PQ_V};

int vmm_plot_kind_timeseries(FILE *f, const vmm_plot_runblk *rb, size_t nrb, const vmm_plot_opts *o,
                             vmm_err *err)
{
    int qs[5], nq = vmm_plot_ts_quantities(qs, rb, nrb, ts_want, 5), i;
    (void)err;
    /* the grid's margins in characters: equal panels, aligned left edges, room for the time
     * axis's tics and label under the last panel and for the top tic label above the first */
    fprintf(f, "set multiplot layout %d,1 margins char 12, char 3, char 4, char %s spacing 0, char 1", nq,
            o->title ? "3" : "1.5");
    if (o->title) {
        fputs(" title ", f);
        vmm_gp_text(f, o->title);
        fputs(" noenhanced", f);
    }
    fputs("\n", f);
    for (i = 0; i < nq; i++) vmm_gp_ts_panel(f, rb, nrb, qs[i], i == 0, i == nq - 1, 0);
    fputs("unset multiplot\n", f);
    return 0;
}
