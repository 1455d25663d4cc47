/*
 * src/host/plot_montecarlo.c -- the plot kind montecarlo: every realisation's track around the
 * nominal (and a measured run), and psi, r, u, v against time with the band from the smallest to
 * the largest realisation (see vmm/host/plot.h for the two input layouts).
 */
#include "plot_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "vmm/dynamics.h"

const char *const vmm_plot_mcq[VMM_NX] = {"x0", "y0", "psi", "u", "v", "r"};

/* Realisations of the wide layout or of extra files: val holds K * n states, sample i of
 * realisation k at VMM_STATE_AT(val, k * n + i) (NaN: missing). */
typedef struct {
    size_t K, n;
    double *val;
} mcset;

/* The time-series panels: quantity, and the state index of its band. */
#define NMCP 4
static const int mc_q[NMCP] = {VMM_PQ_PSI, VMM_PQ_R, VMM_PQ_U, VMM_PQ_V};
static const int mc_state[NMCP] = {VMM_PSI, VMM_R, VMM_U, VMM_V};

/* Number of realisations: the x0_mcK columns of the wide layout, or the files after the nominal. */
static int mc_count(size_t *K, const vmm_plot_input *in, size_t nin, vmm_err *err)
{
    char name[64], tmp[64];
    *K = 0;
    if (nin > 1) {
        *K = nin - 1;
        return 0;
    }
    for (;;) {
        snprintf(name, sizeof name, "x0_mc%zu", *K + 1);
        if (vmm_run_col(in[0].run, name) < 0) break;
        (*K)++;
    }
    if (*K == 0)
        return vmm_err_set(err,
                           "%s: no Monte Carlo realisations: expected columns x0_mc1 "
                           "y0_mc1 psi_mc1 ... (or give the realisations as further run "
                           "files after the nominal)",
                           vmm_plot_in_path(in, 0, tmp, sizeof tmp));
    return 0;
}

/* A realisation file r (named rp) must have the nominal's rows and times. */
static int mc_check_grid(const vmm_run *r, const char *rp, const vmm_plot_input *in, vmm_err *err)
{
    const vmm_run *nom = in[0].run;
    int tr = vmm_run_col(r, "time"), tn = vmm_run_col(nom, "time");
    char tmp[64];
    size_t i;
    if (r->n != nom->n)
        return vmm_err_set(err,
                           "%s: %zu rows, the nominal run %s has %zu; Monte Carlo "
                           "realisations must share the nominal's time grid",
                           rp, r->n, vmm_plot_in_path(in, 0, tmp, sizeof tmp), nom->n);
    for (i = 0; i < r->n; i++) {
        double a = VMM_RUN_AT(r, i, tr), b = VMM_RUN_AT(nom, i, tn);
        if (fabs(a - b) > 1e-9 * fmax(1, fabs(b)))
            return vmm_err_set(err,
                               "%s:%zu: column 'time': %.17g differs from the "
                               "nominal's %.17g; realisations must share its time grid",
                               rp, vmm_run_line(r, i), a, b);
    }
    return 0;
}

/* Copies realisation k (0-based) into mc. */
static int mc_copy(mcset *mc, size_t k, const vmm_plot_input *in, size_t nin, vmm_err *err)
{
    const vmm_run *r = nin == 1 ? in[0].run : in[k + 1].run;
    int cols[VMM_NX];
    char tmp[64];
    const char *rp = vmm_plot_in_path(in, nin == 1 ? 0 : k + 1, tmp, sizeof tmp);
    size_t i, q;
    if (nin > 1 && mc_check_grid(r, rp, in, err)) return -1;
    for (q = 0; q < VMM_NX; q++) {
        char name[64];
        if (nin == 1) snprintf(name, sizeof name, "%s_mc%zu", vmm_plot_mcq[q], k + 1);
        else snprintf(name, sizeof name, "%s", vmm_plot_mcq[q]);
        cols[q] = vmm_run_col(r, name);
        if (cols[q] < 0 && q <= VMM_PSI)
            return vmm_err_set(err,
                               "%s: column '%s' missing (plot kind 'montecarlo' needs "
                               "x0 y0 psi of every realisation)",
                               rp, name);
    }
    for (i = 0; i < mc->n; i++) {
        double *x = VMM_STATE_AT(mc->val, k * mc->n + i);
        for (q = 0; q < VMM_NX; q++) x[q] = cols[q] >= 0 ? VMM_RUN_AT(r, i, cols[q]) : NAN;
    }
    return 0;
}

static int mc_collect(mcset *mc, const vmm_plot_input *in, size_t nin, vmm_err *err)
{
    size_t K, k;
    mc->K = 0;
    mc->val = NULL;
    mc->n = in[0].run->n;
    if (mc_count(&K, in, nin, err)) return -1;
    mc->val = malloc(K * mc->n * VMM_NX * sizeof *mc->val);
    if (!mc->val) return vmm_err_set(err, "plot: out of memory");
    mc->K = K;
    for (k = 0; k < K; k++)
        if (mc_copy(mc, k, in, nin, err)) return -1;
    return 0;
}

/* The realisations' tracks drawn: at most VMM_PLOT_MC_MAXPATHS of them (the first), sharing about
 * VMM_PLOT_MC_TRACKPTS points (at least VMM_PLOT_MC_MINPTS each), so the script and the picture stay
 * small whatever the number of draws; the band uses every realisation. */
#define VMM_PLOT_MC_MAXPATHS 40
#define VMM_PLOT_MC_TRACKPTS 1000
#define VMM_PLOT_MC_MINPTS   25

static size_t mc_paths(const mcset *mc)
{
    return mc->K < VMM_PLOT_MC_MAXPATHS ? mc->K : VMM_PLOT_MC_MAXPATHS;
}

/* $mcreal: the drawn realisations (time x0 y0), blank-line separated, decimated to the
 * picture's resolution (vmm_gp_stride): every k-th sample and the last with a position. */
static void put_realisations(FILE *f, const mcset *mc, const vmm_run *nom)
{
    int ct = vmm_run_col(nom, "time");
    size_t k, i, np = mc_paths(mc), per = np ? VMM_PLOT_MC_TRACKPTS / np : 1;
    size_t st = vmm_gp_stride(mc->n, per > VMM_PLOT_MC_MINPTS ? per : VMM_PLOT_MC_MINPTS);
    fprintf(f,
            "$mcreal << EOD\n# %zu of %zu realisations, separated by blank lines, every %zu-th sample: "
            "time x0 y0\n",
            np, mc->K, st);
    for (k = 0; k < np; k++) {
        size_t last = 0;
        for (i = 0; i < mc->n; i++)
            if (isfinite(VMM_STATE_AT(mc->val, k * mc->n + i)[VMM_X0])) last = i;
        for (i = 0; i <= last; i++) {
            const double *x = VMM_STATE_AT(mc->val, k * mc->n + i);
            if (i % st != 0 && i != last) continue;
            vmm_gp_num(f, VMM_RUN_AT(nom, i, ct));
            fputc(' ', f);
            vmm_gp_num(f, x[VMM_X0]);
            fputc(' ', f);
            vmm_gp_num(f, x[VMM_Y0]);
            fputc('\n', f);
        }
        if (k + 1 < np) fputs("\n", f);
    }
    fputs("EOD\n\n", f);
}

/* $band: time, then lo hi for psi r u v (NaN where no realisation has a value), decimated to
 * VMM_PLOT_MAXPTS rows (vmm_gp_stride) as an envelope: the row of sample i holds the smallest and
 * largest value over the samples from i to the next row written, so no excursion is lost. */
static void put_band(FILE *f, const mcset *mc, const vmm_run *nom)
{
    int ct = vmm_run_col(nom, "time"), p;
    size_t i, j, k, st = vmm_gp_stride(mc->n, VMM_PLOT_MAXPTS);
    fprintf(f,
            "$band << EOD\n# time psi_lo psi_hi r_lo r_hi u_lo u_hi v_lo v_hi (min and max over the "
            "realisations and over the %zu samples from each row to the next)\n",
            st);
    for (i = 0; i < mc->n; i++) {
        size_t end = i + st < mc->n ? i + st : mc->n;
        if (i % st != 0 && i != mc->n - 1) continue;
        if (i % st != 0) end = mc->n; /* the last sample */
        vmm_gp_num(f, VMM_RUN_AT(nom, i, ct));
        for (p = 0; p < NMCP; p++) {
            double lo = HUGE_VAL, hi = -HUGE_VAL;
            for (j = i; j < end; j++)
                for (k = 0; k < mc->K; k++) {
                    double v = VMM_STATE_AT(mc->val, k * mc->n + j)[mc_state[p]];
                    if (!isfinite(v)) continue;
                    if (v < lo) lo = v;
                    if (v > hi) hi = v;
                }
            fputc(' ', f);
            vmm_gp_num(f, lo <= hi ? lo : NAN);
            fputc(' ', f);
            vmm_gp_num(f, lo <= hi ? hi : NAN);
        }
        fputc('\n', f);
    }
    fputs("EOD\n\n", f);
}

/* Does any realisation have a finite value of state s? */
static int has_band(const mcset *mc, int s)
{
    size_t j;
    for (j = 0; j < mc->K * mc->n; j++)
        if (isfinite(VMM_STATE_AT(mc->val, j)[s])) return 1;
    return 0;
}

/* The track panel (left half): realisations, nominal with its outlines, measured run. */
static void put_mc_track(FILE *f, const mcset *mc, const vmm_plot_input *in, size_t nin,
                         const vmm_plot_runblk *rb, size_t nrb, const vmm_plot_opts *o, vmm_plot_outline oc,
                         int noutl)
{
    const vmm_run *tr[VMM_PLOT_MAXIN + 1];
    size_t nt = 0, k;
    char ev[32];
    fputs("set multiplot\n", f);
    if (o->title) { /* over the track's half: broken into lines to its width (about 8 px a character) */
        fputs("set title ", f);
        vmm_gp_text_wrap(f, o->title, (size_t)(o->width > 0 ? o->width : 1200) / 16);
        fputs(" noenhanced\n", f);
    }
    fputs("set size ratio -1 0.5,1\nset origin 0,0\n", f);
    for (k = 0; k < nin && nt < VMM_PLOT_MAXIN; k++) tr[nt++] = in[k].run;
    if (nrb > 1) tr[nt++] = rb[1].run;
    vmm_gp_track_axes(f, tr, nt, 0.5 * oc.L);
    fputs("set xlabel 'y0 [m]  (east)'\nset ylabel 'x0 [m]  (north)'\nplot ", f);
    if (mc->K > mc_paths(mc))
        fprintf(f,
                "$mcreal using 3:2 with lines lw 0.5 lc rgb '#a0a0a0' title '%zu of %zu realisations drawn'",
                mc_paths(mc), mc->K);
    else fprintf(f, "$mcreal using 3:2 with lines lw 0.5 lc rgb '#a0a0a0' title '%zu realisations'", mc->K);
    fprintf(f, ", \\\n     $run1 %susing %d:%d with lines lw 2 lc rgb '%s' title ",
            vmm_gp_every(ev, rb[0].run->n), rb[0].bcol[VMM_PQ_Y0], rb[0].bcol[VMM_PQ_X0], rb[0].color);
    vmm_gp_text(f, rb[0].label);
    fputs(" noenhanced", f);
    if (noutl > 0)
        fprintf(f, ", \\\n     $outline1 using 2:1 with lines lw 1 lc rgb '%s' title 'ship every %g s'",
                rb[0].color, oc.every);
    if (nrb > 1) {
        fprintf(f, ", \\\n     $run2 %susing %d:%d with lines lw 2 lc rgb '#000000' dt 2 title ",
                vmm_gp_every(ev, rb[1].run->n), rb[1].bcol[VMM_PQ_Y0], rb[1].bcol[VMM_PQ_X0]);
        vmm_gp_text(f, rb[1].label);
        fputs(" noenhanced", f);
    }
    fputs("\nunset title\n", f);
    vmm_gp_track_axes_reset(f);
}

/* Time-series panel p (of NMCP) in row `row` of np (right half): band, nominal, measured. */
static void put_mc_panel(FILE *f, const mcset *mc, const vmm_plot_runblk *rb, size_t nrb, int p, int row,
                         int np)
{
    int qq = mc_q[p];
    double h = 1.0 / np;
    char y[64], ev[32];
    const char *deg = vmm_plot_qdeg[qq] ? "*180/pi" : "";
    fprintf(f, "set size noratio 0.5,%.6f\nset origin 0.5,%.6f\n", h, 1 - (row + 1) * h);
    fprintf(f, "set ylabel '%s'\n", vmm_plot_qlabel[qq]);
    if (row == np - 1) fputs("set xlabel 'time [s]'\n", f);
    else fputs("unset xlabel\n", f);
    fputs(row == 0 ? "set key\n" : "unset key\n", f);
    fputs("plot ", f);
    if (has_band(mc, mc_state[p]))
        fprintf(f,
                "$band using 1:($%d%s):($%d%s) with filledcurves fc rgb '#c6dbef' "
                "fs solid 1.0 noborder title 'Monte Carlo range', \\\n     ",
                2 + 2 * p, deg, 3 + 2 * p, deg);
    vmm_gp_ycol(y, sizeof y, rb[0].bcol[qq], vmm_plot_qdeg[qq]);
    fprintf(f, "$run1 %susing 1:%s with lines lw 2 lc rgb '%s' title ", vmm_gp_every(ev, rb[0].run->n), y,
            rb[0].color);
    vmm_gp_text(f, rb[0].label);
    fputs(" noenhanced", f);
    if (nrb > 1 && rb[1].bcol[qq]) {
        vmm_gp_ycol(y, sizeof y, rb[1].bcol[qq], vmm_plot_qdeg[qq]);
        fprintf(f, ", \\\n     $run2 %susing 1:%s with lines lw 2 lc rgb '#000000' dt 2 title ",
                vmm_gp_every(ev, rb[1].run->n), y);
        vmm_gp_text(f, rb[1].label);
        fputs(" noenhanced", f);
    }
    fputs("\n", f);
}

int vmm_plot_kind_montecarlo(FILE *f, const vmm_plot_input *in, size_t nin, const vmm_plot_runblk *rb,
                             size_t nrb, const vmm_plot_opts *o, vmm_err *err)
{
    mcset mc;
    vmm_plot_outline oc;
    int noutl, np = 0, p, row = 0;
    if (mc_collect(&mc, in, nin, err)) {
        free(mc.val);
        return -1;
    }
    put_realisations(f, &mc, in[0].run);
    put_band(f, &mc, in[0].run);
    oc = vmm_plot_outline_setup(rb, 1, o);
    noutl = vmm_gp_outline(f, 1, rb[0].run, oc);
    /* layout: track left, the panels right (psi always, r u v when the nominal has them) */
    put_mc_track(f, &mc, in, nin, rb, nrb, o, oc, noutl);
    for (p = 0; p < NMCP; p++)
        if (rb[0].bcol[mc_q[p]] || p < 1) np++;
    for (p = 0; p < NMCP; p++) {
        if (!rb[0].bcol[mc_q[p]] && p >= 1) continue;
        put_mc_panel(f, &mc, rb, nrb, p, row++, np);
    }
    fputs("unset multiplot\n", f);
    free(mc.val);
    return 0;
}
