/*
 * src/host/plot_filter.c -- the plot kind filter: measured and smoothed track; x0, y0, psi
 * against time with the +-2 sigma band; the innovations (or the residuals measured - smoothed)
 * and the NIS when the filter output has them (see vmm/host/plot.h).
 */
#include "plot_internal.h"

#include <math.h>
#include <string.h>

#define NS 3 /* the measured states x0 y0 psi */
static const char *const st[NS] = {"x0", "y0", "psi"};

/* variance spellings first, then standard deviations (index >= NVAR) */
static const char *const var_cands[] = {"P_%s", "var_%s", "P_%s_%s", "sigma_%s", "std_%s", NULL};
#define NVAR 3
static const char *const innov_cands[] = {"innov_%s", "nu_%s", "inn_%s", NULL};
static const char *const meas_cands[] = {"%s_meas", "meas_%s", "%s_measured", NULL};

/* The columns found: in the filter output fr (cs state, cv variance or sigma of spelling vk,
 * ci innovation, ct time, cnis NIS) and of the measurement (cm, in min or in fr; cmt time). */
typedef struct {
    const vmm_plot_input *fin, *min;
    const vmm_run *fr;
    const char *fpath;
    int cs[NS], cv[NS], vk[NS], ci[NS], cm[NS], cmt, ct, cnis, ninnov, nresid;
} filt_cols;

/* The first column of cands (each a pattern of s) present in r; -1 if none. */
static int find_any(const vmm_run *r, const char *const *cands, const char *s)
{
    size_t i;
    char name[64];
    for (i = 0; cands[i]; i++) {
        int c;
        snprintf(name, sizeof name, cands[i], s);
        c = vmm_run_col(r, name);
        if (c >= 0) return c;
    }
    return -1;
}

static int find_cols(filt_cols *c, const vmm_plot_input *in, size_t nin, vmm_err *err)
{
    const vmm_run *fr;
    char tmp[64];
    int s;
    c->fin = &in[nin - 1];
    c->min = nin > 1 ? &in[0] : NULL;
    c->fr = fr = c->fin->run;
    c->fpath = c->fin->path ? c->fin->path : "filtered run";
    c->ct = vmm_run_col(fr, "time");
    c->cnis = vmm_run_col(fr, "nis");
    c->cmt = c->min ? vmm_run_col(c->min->run, "time") : -1;
    c->ninnov = c->nresid = 0;
    for (s = 0; s < NS; s++) {
        c->cs[s] = vmm_run_col(fr, st[s]);
        if (c->cs[s] < 0)
            return vmm_err_set(err,
                               "%s: column '%s' missing (plot kind 'filter' needs the smoothed "
                               "x0 y0 psi of `vmm filter`)",
                               c->fpath, st[s]);
    }
    for (s = 0; s < NS; s++) {
        char vname[64];
        size_t i;
        c->cv[s] = -1;
        for (i = 0; var_cands[i] && c->cv[s] < 0; i++) {
            snprintf(vname, sizeof vname, var_cands[i], st[s], st[s]);
            c->cv[s] = vmm_run_col(fr, vname);
            c->vk[s] = (int)i;
        }
        if (c->cv[s] < 0)
            return vmm_err_set(err,
                               "%s: column 'P_%s' missing (plot kind 'filter' needs the "
                               "variance of %s written by `vmm filter`; also accepted: var_%s, "
                               "sigma_%s)",
                               c->fpath, st[s], st[s], st[s], st[s]);
        c->ci[s] = find_any(fr, innov_cands, st[s]);
        if (c->ci[s] >= 0) c->ninnov++;
        if (c->min) {
            c->cm[s] = vmm_run_col(c->min->run, st[s]);
            if (c->cm[s] < 0)
                return vmm_err_set(err,
                                   "%s: column '%s' missing (the measured run of plot kind "
                                   "'filter')",
                                   vmm_plot_in_path(in, 0, tmp, sizeof tmp), st[s]);
        } else {
            c->cm[s] = find_any(fr, meas_cands, st[s]);
        }
    }
    return 0;
}

/* $filt: time, x0 y0 psi, variance/sigma, innovations, and the measurement when it is in fr;
 * $meas: the measured run; $nis. */
static void put_blocks(FILE *f, const filt_cols *c)
{
    const vmm_run *fr = c->fr;
    int cols[16], nc = 0, s;
    const char *names[16];
    cols[nc] = c->ct;
    names[nc++] = "time";
    for (s = 0; s < NS; s++) {
        cols[nc] = c->cs[s];
        names[nc++] = st[s];
    }
    for (s = 0; s < NS; s++) {
        cols[nc] = c->cv[s];
        names[nc++] = fr->names[c->cv[s]];
    }
    for (s = 0; s < NS; s++) {
        cols[nc] = c->ci[s];
        names[nc++] = c->ci[s] >= 0 ? fr->names[c->ci[s]] : "none";
    }
    if (!c->min)
        for (s = 0; s < NS; s++) {
            cols[nc] = c->cm[s];
            names[nc++] = c->cm[s] >= 0 ? fr->names[c->cm[s]] : "none";
        }
    vmm_gp_block(f, "filt", fr, cols, names, (size_t)nc);
    if (c->min) {
        int mc[NS + 1];
        const char *mn[NS + 1] = {"time", "x0", "y0", "psi"};
        mc[0] = c->cmt;
        for (s = 0; s < NS; s++) mc[s + 1] = c->cm[s];
        vmm_gp_block(f, "meas", c->min->run, mc, mn, NS + 1);
    }
    if (c->cnis >= 0) {
        int nc2[2];
        const char *nn[2] = {"time", "nis"};
        nc2[0] = c->ct;
        nc2[1] = c->cnis;
        vmm_gp_block(f, "nis", fr, nc2, nn, 2);
    }
}

/* Without innovation columns: $resid, the residuals measured - smoothed (psi wrapped), when
 * the measurement shares the filter output's time grid; sets c->nresid. */
static void put_residuals(FILE *f, filt_cols *c)
{
    const vmm_run *fr = c->fr, *mr = c->min ? c->min->run : fr;
    int mt = c->min ? c->cmt : c->ct, ct = c->ct, s;
    size_t i;
    int grid = mr->n == fr->n;
    if (!(c->min || c->cm[0] >= 0)) return;
    for (i = 0; grid && i < fr->n; i++)
        grid = fabs(VMM_RUN_AT(mr, i, mt) - VMM_RUN_AT(fr, i, ct)) <=
               1e-9 * fmax(1, fabs(VMM_RUN_AT(fr, i, ct)));
    if (!grid) {
        fputs("# no residual panel: the measured run and the filter output have different time grids\n", f);
        return;
    }
    c->nresid = NS;
    fputs("$resid << EOD\n# time x0 y0 psi: measured - smoothed (psi wrapped to (-pi, pi])\n", f);
    for (i = 0; i < fr->n; i++) {
        vmm_gp_num(f, VMM_RUN_AT(fr, i, ct));
        for (s = 0; s < NS; s++) {
            double d = VMM_RUN_AT(mr, i, c->cm[s]) - VMM_RUN_AT(fr, i, c->cs[s]);
            if (s == 2) d = atan2(sin(d), cos(d));
            fputc(' ', f);
            vmm_gp_num(f, d);
        }
        fputc('\n', f);
    }
    fputs("EOD\n\n", f);
}

/* The panels refer to these gnuplot columns: 1 time, 2-4 states, 5-7 variance/sigma (sd: the
 * sigma expression), 8-10 innovations, 11-13 measurement (in $filt when there is no measured
 * run, else 2-4 of $meas: mref, in block mblk). */
typedef struct {
    char sd[NS][64], mref[NS][32];
    char evf[32], evm[32],
        evfm[32]; /* strides: the filter's grid (lines, markers), the measurement's block (markers) */
    const char *mblk;
    int havem;
} filt_refs;

static void make_refs(filt_refs *r, const filt_cols *c)
{
    int s;
    r->mblk = c->min ? "$meas" : "$filt";
    r->havem = c->min || c->cm[0] >= 0;
    vmm_gp_every(r->evf, c->fr->n);
    vmm_gp_every_marks(r->evm, c->min ? c->min->run->n : c->fr->n);
    vmm_gp_every_marks(r->evfm, c->fr->n);
    for (s = 0; s < NS; s++) {
        if (c->vk[s] < NVAR) snprintf(r->sd[s], sizeof r->sd[s], "sqrt($%d)", 5 + s);
        else snprintf(r->sd[s], sizeof r->sd[s], "($%d)", 5 + s);
        snprintf(r->mref[s], sizeof r->mref[s], "%d", c->min ? 2 + s : 11 + s);
    }
}

/* The track panel (left): measured points and the smoothed track. */
static void put_track(FILE *f, const filt_cols *c, const filt_refs *r, const vmm_plot_opts *o)
{
    const vmm_run *tr[2];
    const vmm_plot_input *min = c->min;
    fputs("set multiplot\n", f);
    vmm_gp_title(f, o, NULL);
    fputs("set size ratio -1 0.45,1\nset origin 0,0\n", f);
    tr[0] = c->fr;
    tr[1] = min ? min->run : NULL;
    vmm_gp_track_axes(f, tr, 2, 0);
    fputs("set xlabel 'y0 [m]  (east)'\nset ylabel 'x0 [m]  (north)'\nplot ", f);
    if (r->havem) {
        fprintf(f, "%s %susing %s:%s with points pt 7 ps 0.3 lc rgb '#808080' title ", r->mblk, r->evm,
                r->mref[1], r->mref[0]);
        vmm_gp_text(f,
                    min ? (min->label ? min->label : vmm_plot_base_name(min->path ? min->path : "measured"))
                        : "measured");
        fputs(" noenhanced, \\\n     ", f);
    }
    fprintf(f, "$filt %susing 3:2 with lines lw 2 lc rgb '#d62728' title ", r->evf);
    vmm_gp_text(f, c->fin->label ? c->fin->label : vmm_plot_base_name(c->fpath));
    fputs(" noenhanced\n", f);
    vmm_gp_track_axes_reset(f);
}

/* The time panels: the same margins in characters (aligned plot areas), the legend in the
 * right margin, off the data. */
static void put_origin(FILE *f, double h, int row)
{
    fprintf(f, "set size noratio 0.55,%.6f\nset origin 0.45,%.6f\n", h, 1 - (row + 1) * h);
    fputs("set lmargin 11\nset rmargin 33\nset key outside right top vertical Left reverse box samplen 2 "
          "notitle\n",
          f);
}

/* The panel of state `row` (x0, y0, psi) against time: band, measurement, smoothed. With the
 * residuals (the measurement on the filter's grid): the deviation from the smoothed state, so
 * that the +-2 sigma band is visible at its own scale; else the states themselves. */
static void put_state_panel(FILE *f, const filt_cols *c, const filt_refs *r, int row, int rows)
{
    const char *deg = row == 2 ? "*180/pi" : "";
    put_origin(f, 1.0 / rows, row);
    fputs(row == rows - 1 ? "set xlabel 'time [s]'\n" : "unset xlabel\n", f);
    if (c->nresid) {
        fprintf(f, "set ylabel '%s'\nset key title 'measured - smoothed'\n",
                row == 0   ? "Δx0 [m]"
                : row == 1 ? "Δy0 [m]"
                           : "Δpsi [deg]");
        /* the points under the band (translucent), so that a narrow band stays visible */
        fprintf(f,
                "plot $resid %susing 1:($%d%s) with points pt 7 ps 0.3 lc rgb '#909090' title 'measured', "
                "\\\n     $filt %susing 1:(-2*%s%s):(2*%s%s) with filledcurves "
                "fc rgb '#e6550d' fs transparent solid 0.45 noborder title '±2σ', \\\n     "
                "$filt %susing 1:(0) with lines lw 1.5 lc rgb '#d62728' title 'smoothed'\n",
                r->evfm, 2 + row, deg, r->evf, r->sd[row], deg, r->sd[row], deg, r->evf);
        return;
    }
    fprintf(f, "set ylabel '%s'\n", row == 0 ? "x0 [m]" : row == 1 ? "y0 [m]" : "psi [deg]");
    fprintf(f,
            "plot $filt %susing 1:(($%d-2*%s)%s):(($%d+2*%s)%s) with filledcurves "
            "fc rgb '#fcbba1' fs solid 1.0 noborder title '±2σ', \\\n     ",
            r->evf, 2 + row, r->sd[row], deg, 2 + row, r->sd[row], deg);
    if (r->havem)
        fprintf(f,
                "%s %susing 1:($%s%s) with points pt 7 ps 0.3 lc rgb '#808080' title 'measured', \\\n     ",
                r->mblk, r->evm, r->mref[row], deg);
    fprintf(f, "$filt %susing 1:($%d%s) with lines lw 1.5 lc rgb '#d62728' title 'smoothed'\n", r->evf,
            2 + row, deg);
}

/* The innovations of x0 y0 psi in one panel, each in its own unit: x0, y0 on the left axis [m],
 * psi on the right one [deg]. */
static void put_innov_panel(FILE *f, const filt_cols *c, const filt_refs *r, int row, int rows)
{
    int first = 1, s;
    put_origin(f, 1.0 / rows, row);
    fputs("set ylabel 'innovation x0, y0 [m]'\nset y2label 'innovation psi [deg]'\n"
          "set y2tics\nset ytics nomirror\nset rmargin 26\n",
          f);
    fputs(row == rows - 1 ? "set xlabel 'time [s]'\n" : "unset xlabel\n", f);
    fputs("plot ", f);
    for (s = 0; s < NS; s++) {
        if (c->ninnov && c->ci[s] < 0) continue;
        if (!first) fputs(", \\\n     ", f);
        first = 0;
        fprintf(f, "$filt %susing 1:($%d%s) %swith lines lw 1 lc rgb '%s' title ", r->evf, 8 + s,
                s == 2 ? "*180/pi" : "", s == 2 ? "axes x1y2 " : "", vmm_plot_palette[(size_t)s + 1]);
        vmm_gp_text(f, s == 2 ? "psi [deg]" : st[s]);
        fputs(" noenhanced", f);
    }
    fputs("\nunset y2label\nunset y2tics\nset ytics mirror\n", f);
}

static void put_nis_panel(FILE *f, const filt_refs *r, int row, int rows)
{
    put_origin(f, 1.0 / rows, row);
    fprintf(f,
            "set ylabel 'NIS'\nset xlabel 'time [s]'\nset key\nplot "
            "$nis %susing 1:2 with lines lw 1 lc rgb '#9467bd' title 'normalised innovation squared', "
            "\\\n     7.81 with lines dt 2 lc rgb '#444444' title 'chi2(3) 95 %%'\n",
            r->evf);
}

int vmm_plot_kind_filter(FILE *f, const vmm_plot_input *in, size_t nin, const vmm_plot_opts *o, vmm_err *err)
{
    filt_cols c;
    filt_refs r;
    int innov_rows, rows, row;
    if (find_cols(&c, in, nin, err)) return -1;
    put_blocks(f, &c);
    put_residuals(f, &c);
    make_refs(&r, &c);
    innov_rows = c.ninnov ? 1 : 0;
    rows = NS + innov_rows + (c.cnis >= 0);
    put_track(f, &c, &r, o);
    for (row = 0; row < NS; row++) put_state_panel(f, &c, &r, row, rows);
    if (innov_rows) put_innov_panel(f, &c, &r, row++, rows);
    if (c.cnis >= 0) put_nis_panel(f, &r, row, rows);
    fputs("unset multiplot\n", f);
    return 0;
}
