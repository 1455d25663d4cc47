/*
 * src/host/plot_compare.c -- the plot kind compare: the measured run (black, first) and the
 * simulated ones, the tracks on the left and the time series on the right (see vmm/host/plot.h).
 */
#include "plot_internal.h"

#include <stdlib.h>
#include <string.h>

/* The time-series panels, in this order when present. */
static const int cmp_want[5] = {VMM_PQ_PSI, VMM_PQ_R, VMM_PQ_DELTA, VMM_PQ_U, VMM_PQ_V};

int vmm_plot_kind_compare(FILE *f, const vmm_plot_runblk *rb, size_t nrb, const vmm_plot_opts *o,
                          vmm_err *err)
{
    const vmm_run *tr[VMM_PLOT_MAXIN];
    int qs[5], nq = vmm_plot_ts_quantities(qs, rb, nrb, cmp_want, 5), i;
    double top;
    int *noutl = calloc(nrb, sizeof *noutl);
    vmm_plot_outline oc = vmm_plot_outline_setup(rb, nrb, o);
    vmm_plot_zz zz;
    vmm_plot_tc tc;
    double lo[2], hi[2], step, tw = 0.5;
    size_t k;
    int ranged;
    memset(&zz, 0, sizeof zz);
    if (!noutl) return vmm_err_set(err, "plot: out of memory");
    for (k = 0; k < nrb; k++) noutl[k] = vmm_gp_outline(f, (int)k + 1, rb[k].run, oc);
    fputs("set multiplot\n", f);
    vmm_gp_title(f, o, NULL);
    for (k = 0; k < nrb && k < VMM_PLOT_MAXIN; k++) tr[k] = rb[k].run;
    /* the first run's turning circle dimensioned, its summary above the track */
    vmm_plot_turning_find(&tc, nrb ? rb[0].run : NULL, o->L);
    ranged = vmm_plot_track_ranges_tc(lo, hi, &step, tr, k, 0.5 * oc.L, &tc) == 0;
    /* the track's slot as wide as the equal-scale track needs (a narrow zigzag track leaves the
     * rest to the time series), at most half the picture */
    if (ranged && !tc.ok && hi[0] > lo[0] && o->width > 0 && o->height > 0) {
        double plot_h = o->height - 170.0; /* less the title, the key and the x axis */
        double need = (hi[1] - lo[1]) / (hi[0] - lo[0]) * plot_h + 150.0; /* plus the y axis and label */
        tw = need / o->width;
        tw = tw < 0.28 ? 0.28 : tw > 0.5 ? 0.5 : tw;
    }
    fprintf(f, "set size ratio -1 %.4f,1\nset origin 0,0\n", tw);
    if (ranged) {
        fprintf(f, "set xrange [%.10g:%.10g]\nset yrange [%.10g:%.10g]\nset xtics %.10g\nset ytics %.10g\n",
                lo[1], hi[1], lo[0], hi[0], step, step);
        vmm_gp_turning_marks(f, &tc, lo, hi, 0.5 * tw, 1);
    }
    /* the legend under the track, off every curve; it names the runs of the time series too */
    fputs("set key below center horizontal box samplen 3\nset bmargin 7\n", f);
    vmm_gp_track_panel(f, rb, nrb, noutl, oc.every, 1);
    fputs("unset bmargin\nunset tmargin\nunset arrow\nunset label\n", f);
    vmm_gp_track_axes_reset(f);
    fputs("unset title\nset lmargin 12\nset rmargin 4\n", f);
    /* a zigzag (the first run's rudder reversed): psi and delta overlaid in one panel */
    if (nrb && vmm_plot_zigzag_find(&zz, rb[0].run, o->L, o->lambda) == 0) {
        int j = 0;
        for (i = 0; i < nq; i++)
            if (qs[i] != VMM_PQ_DELTA) qs[j++] = qs[i];
        nq = j;
    }
    for (i = 0, top = 1; i < nq; i++) {
        /* the zigzag panel twice the height of the others */
        double hh = (zz.ok && qs[i] == VMM_PQ_PSI ? 2.0 : 1.0) / (nq + zz.ok);
        top -= hh;
        fprintf(f, "set size noratio %.4f,%.6f\nset origin %.4f,%.6f\n", 1 - tw, hh, tw, top);
        if (zz.ok && qs[i] == VMM_PQ_PSI) vmm_gp_zigzag_panel(f, rb, nrb, &zz, i == nq - 1, 1);
        else vmm_gp_ts_panel(f, rb, nrb, qs[i], 0, i == nq - 1, 1);
    }
    fputs("unset multiplot\n", f);
    free(noutl);
    return 0;
}
