/*
 * src/host/plot.c -- the entry points of vmm/host/plot.h: input checks, the script's layout
 * and the dispatch to the kinds (plot_track.c, plot_timeseries.c, plot_compare.c,
 * plot_filter.c, plot_montecarlo.c); script writing in plot_script.c, the gnuplot process in
 * plot_gnuplot.c.
 */
#include "vmm/host/plot.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <unistd.h>

#include "vmm/dynamics.h"
#include "plot_internal.h"

void vmm_plot_opts_init(vmm_plot_opts *opts)
{
    memset(opts, 0, sizeof *opts);
}

static const char *const kind_names[] = {"track", "timeseries", "compare", "filter", "montecarlo"};

int vmm_plot_kind_parse(vmm_plot_kind *kind, const char *name)
{
    size_t i;
    for (i = 0; i < sizeof kind_names / sizeof kind_names[0]; i++)
        if (name && !strcmp(name, kind_names[i])) {
            *kind = (vmm_plot_kind)i;
            return 0;
        }
    return -1;
}

const char *vmm_plot_kind_name(vmm_plot_kind kind)
{
    return (unsigned)kind < sizeof kind_names / sizeof kind_names[0] ? kind_names[kind] : "?";
}

/* ------------------------------------------------------------------ paths and programs */

static int out_ext(const char *out)
{
    const char *dot = strrchr(out, '.');
    if (!dot || strchr(dot, '/')) return 0;
    if (!strcasecmp(dot, ".svg")) return 1;
    if (!strcasecmp(dot, ".png")) return 2;
    return 0;
}

int vmm_plot_script_path(char *dst, size_t size, const char *out, vmm_err *err)
{
    const char *dot;
    size_t stem;
    if (!out || !*out) return vmm_err_set(err, "plot: no output file (--out FILE.svg|FILE.png)");
    if (!out_ext(out)) return vmm_err_set(err, "%s: the picture must end in .svg or .png", out);
    dot = strrchr(out, '.');
    stem = (size_t)(dot - out);
    if (stem + 4 > size) return vmm_err_set(err, "%s: path too long", out);
    memcpy(dst, out, stem);
    memcpy(dst + stem, ".gp", 4);
    return 0;
}

int vmm_plot_find_gnuplot(char *dst, size_t size, const char *prog, vmm_err *err)
{
    const char *path, *p;
    if (!prog || !*prog) prog = getenv("VMM_GNUPLOT");
    if (!prog || !*prog) prog = "gnuplot";
    if (strchr(prog, '/')) {
        if (access(prog, X_OK) == 0 && strlen(prog) < size) {
            strcpy(dst, prog);
            return 0;
        }
        return vmm_err_set(err,
                           "gnuplot program '%s' not found or not executable: install the "
                           "Debian package gnuplot-nox (apt-get install gnuplot-nox)",
                           prog);
    }
    path = getenv("PATH");
    if (!path) path = "/usr/bin:/bin";
    for (p = path;;) {
        const char *e = strchr(p, ':');
        size_t n = e ? (size_t)(e - p) : strlen(p);
        char cand[4096];
        struct stat st;
        if (n == 0) snprintf(cand, sizeof cand, "./%s", prog);
        else snprintf(cand, sizeof cand, "%.*s/%s", (int)n, p, prog);
        if (stat(cand, &st) == 0 && S_ISREG(st.st_mode) && access(cand, X_OK) == 0 && strlen(cand) < size) {
            strcpy(dst, cand);
            return 0;
        }
        if (!e) break;
        p = e + 1;
    }
    return vmm_err_set(err,
                       "'%s' not found on PATH: vmm plot needs gnuplot; install the Debian "
                       "package gnuplot-nox (apt-get install gnuplot-nox)",
                       prog);
}

static int check_rows_time(const vmm_run *run, const char *path, vmm_err *err)
{
    int t;
    size_t i;
    if (!run || run->n < 2)
        return vmm_err_set(err, "%s: %zu row%s; a picture needs at least 2 samples", path, run ? run->n : 0,
                           run && run->n == 1 ? "" : "s");
    t = vmm_run_col(run, "time");
    if (t < 0) return vmm_err_set(err, "%s: column 'time' missing (every plot needs it)", path);
    for (i = 0; i < run->n; i++) {
        double ti = VMM_RUN_AT(run, i, t);
        if (!isfinite(ti))
            return vmm_err_set(err, "%s:%zu: column 'time': not finite", path, vmm_run_line(run, i));
        if (i > 0 && !(ti > VMM_RUN_AT(run, i - 1, t)))
            return vmm_err_set(err,
                               "%s:%zu: column 'time': %.17g does not increase (previous "
                               "row %.17g); time must increase strictly",
                               path, vmm_run_line(run, i), ti, VMM_RUN_AT(run, i - 1, t));
    }
    return 0;
}

/* names: NULL-terminated list, all required. */
static int check_cols(const vmm_run *run, const char *path, const char *kind, const char *const *names,
                      vmm_err *err)
{
    size_t j;
    for (j = 0; names[j]; j++)
        if (vmm_run_col(run, names[j]) < 0) {
            char need[256] = "";
            size_t q;
            for (q = 0; names[q]; q++) {
                if (q) strncat(need, " ", sizeof need - strlen(need) - 1);
                strncat(need, names[q], sizeof need - strlen(need) - 1);
            }
            return vmm_err_set(err, "%s: column '%s' missing (plot kind '%s' needs %s)", path, names[j], kind,
                               need);
        }
    return 0;
}

/* ------------------------------------------------------------------ vmm_plot_runs in steps */

/* Every run: rows and time; then the columns the kind needs. */
static int check_inputs(vmm_plot_kind kind, const vmm_plot_input *in, size_t nin, const vmm_plot_opts *o,
                        vmm_err *err)
{
    static const char *const need_track[] = {"time", "x0", "y0", "psi", NULL};
    static const char *const need_ts[] = {"time", "psi", "delta", NULL};
    static const char *const need_cmp[] = {"time", "x0", "y0", "psi", "delta", NULL};
    static const char *const need_mc[] = {"time", "x0", "y0", "psi", NULL};
    const char *kname = vmm_plot_kind_name(kind);
    const char *mpath = o->measured && o->measured->path ? o->measured->path : "measured run";
    char tmp[64];
    size_t k;
    if (nin == 0 || !in) return vmm_err_set(err, "plot %s: no run files given", kname);
    if (kind == VMM_PLOT_FILTER && nin > 2)
        return vmm_err_set(err,
                           "plot filter: give FILTERED.csv or MEASURED.csv FILTERED.csv "
                           "(%zu files given)",
                           nin);
    for (k = 0; k < nin; k++)
        if (check_rows_time(in[k].run, vmm_plot_in_path(in, k, tmp, sizeof tmp), err)) return -1;
    if (o->measured && check_rows_time(o->measured->run, mpath, err)) return -1;
    for (k = 0; k < nin; k++) {
        const char *const *need = NULL;
        switch (kind) {
        case VMM_PLOT_TRACK: need = need_track; break;
        case VMM_PLOT_TIMESERIES: need = need_ts; break;
        case VMM_PLOT_COMPARE: need = need_cmp; break;
        case VMM_PLOT_MONTECARLO: need = k == 0 ? need_mc : NULL; break;
        case VMM_PLOT_FILTER: need = NULL; break;
        default: return vmm_err_set(err, "plot: unknown kind %d", (int)kind);
        }
        if (need && check_cols(in[k].run, vmm_plot_in_path(in, k, tmp, sizeof tmp), kname, need, err))
            return -1;
    }
    if (o->measured && kind == VMM_PLOT_MONTECARLO &&
        check_cols(o->measured->run, mpath, kname, need_mc, err))
        return -1;
    return 0;
}

/* The picture size: the options', else the kind's default; a track alone gets a canvas of about
 * the track's aspect (the plot area about 680 px high). */
static void canvas_size(int *w, int *h, vmm_plot_kind kind, const vmm_plot_input *in, size_t nin,
                        const vmm_plot_opts *o)
{
    int track = kind == VMM_PLOT_TRACK, ts = kind == VMM_PLOT_TIMESERIES;
    *w = o->width > 0 ? o->width : (track ? 800 : ts ? 800 : 1200);
    *h = o->height > 0 ? o->height : (track ? 800 : ts ? 1000 : 800);
    if (kind == VMM_PLOT_TRACK && o->width <= 0 && o->height <= 0) {
        const vmm_run *tr[VMM_PLOT_MAXIN];
        double lo[2], hi[2], step;
        size_t k;
        vmm_plot_tc tc;
        int marks;
        for (k = 0; k < nin && k < VMM_PLOT_MAXIN; k++) tr[k] = in[k].run;
        marks = vmm_plot_turning_find(&tc, nin ? in[0].run : NULL, o->L) == 0;
        if (vmm_plot_track_ranges_tc(lo, hi, &step, tr, k, 0, &tc) == 0 && hi[0] > lo[0]) {
            double aw = 680 * (hi[1] - lo[1]) / (hi[0] - lo[0]) + 170;
            double wmin = marks ? 800 : 480; /* room for the dimension labels and the summary */
            *w = aw < wmin ? (int)wmin : aw > 1400 ? 1400 : (int)aw;
            if (marks) *h = 880;
        }
    }
}

/* The directory of out into dir (size bytes); it must exist. */
static int out_dir(char *dir, size_t size, const char *out, vmm_err *err)
{
    const char *outbase = vmm_plot_base_name(out);
    struct stat st;
    if (outbase == out) strcpy(dir, ".");
    else {
        size_t n = (size_t)(outbase - out - 1);
        if (n == 0) n = 1; /* "/x.svg" */
        if (n >= size) return vmm_err_set(err, "%s: path too long", out);
        memcpy(dir, out, n);
        dir[n] = '\0';
    }
    if (stat(dir, &st) != 0 || !S_ISDIR(st.st_mode))
        return vmm_err_set(err, "%s: directory '%s' does not exist", out, dir);
    return 0;
}

/* The runs drawn as $runK with their legend names and colours: the inputs, or for montecarlo
 * the nominal and the measured run. */
static void set_runblocks(vmm_plot_runblk *rb, size_t nrb, vmm_plot_kind kind, const vmm_plot_input *in,
                          const vmm_plot_opts *o)
{
    char tmp[64];
    size_t k;
    int measured_first = kind == VMM_PLOT_COMPARE;
    for (k = 0; k < nrb; k++) {
        const vmm_plot_input *ip = (kind == VMM_PLOT_MONTECARLO && k == 1) ? o->measured : &in[k];
        rb[k].run = ip->run;
        rb[k].path = ip->path ? ip->path : vmm_plot_in_path(in, k, tmp, sizeof tmp);
        rb[k].label = ip->label ? ip->label : vmm_plot_base_name(ip->path ? ip->path : "run");
        rb[k].color = (measured_first && k == 0)
                          ? "#000000"
                          : vmm_plot_palette[(k - (size_t)(measured_first != 0)) % VMM_PLOT_NPAL];
    }
    if (kind == VMM_PLOT_MONTECARLO) {
        rb[0].color = vmm_plot_palette[0];
        if (nrb > 1) rb[1].color = "#000000";
    }
}

/* The script's header comment: how to redraw, and the inputs (as escaped literals, so that no
 * name can end the comment line). */
static void put_header(FILE *f, vmm_plot_kind kind, const vmm_plot_input *in, size_t nin, const char *dir,
                       const char *scriptbase)
{
    char tmp[64];
    size_t k;
    fprintf(f, "# written by vmm plot %s; redraw with: cd ", vmm_plot_kind_name(kind));
    vmm_gp_string(f, dir);
    fputs(" && gnuplot ", f);
    vmm_gp_string(f, scriptbase);
    fputs("\n# inputs:", f);
    for (k = 0; k < nin; k++) {
        fputc(' ', f);
        vmm_gp_string(f, vmm_plot_in_path(in, k, tmp, sizeof tmp));
    }
    fputs("\n# data blocks hold the run files' values (%.17g, NaN = missing); angles are drawn in "
          "degrees\n",
          f);
}

/* Header, terminal, $runK blocks and the kind's part. */
static int write_script(FILE *f, vmm_plot_kind kind, const vmm_plot_input *in, size_t nin, const char *out,
                        const char *dir, const char *scriptbase, const vmm_plot_opts *o, vmm_err *err)
{
    vmm_plot_runblk *rb = NULL;
    size_t k, nrb;
    int w, h, rc = 0;
    vmm_plot_opts sized = *o; /* the kinds see the picture's size */
    canvas_size(&w, &h, kind, in, nin, o);
    sized.width = w;
    sized.height = h;
    o = &sized;
    put_header(f, kind, in, nin, dir, scriptbase);
    vmm_gp_terminal(f, out_ext(out), vmm_plot_base_name(out), w, h);
    fputs("\n", f);
    nrb = kind == VMM_PLOT_FILTER ? 0 : (kind == VMM_PLOT_MONTECARLO ? 1 + (o->measured != NULL) : nin);
    if (nrb) {
        rb = calloc(nrb, sizeof *rb);
        if (!rb) return vmm_err_set(err, "plot: out of memory");
    }
    set_runblocks(rb, nrb, kind, in, o);
    for (k = 0; k < nrb; k++) vmm_gp_runblock(f, (int)k + 1, &rb[k]);
    switch (kind) {
    case VMM_PLOT_TRACK: rc = vmm_plot_kind_track(f, rb, nrb, o, err); break;
    case VMM_PLOT_TIMESERIES: rc = vmm_plot_kind_timeseries(f, rb, nrb, o, err); break;
    case VMM_PLOT_COMPARE: rc = vmm_plot_kind_compare(f, rb, nrb, o, err); break;
    case VMM_PLOT_FILTER: rc = vmm_plot_kind_filter(f, in, nin, o, err); break;
    case VMM_PLOT_MONTECARLO: rc = vmm_plot_kind_montecarlo(f, in, nin, rb, nrb, o, err); break;
    }
    free(rb);
    return rc;
}

int vmm_plot_emit(const char *out, const vmm_plot_opts *o, vmm_plot_writer write, void *ctx, vmm_err *err)
{
    char script[4096], dir[4096], gp[4096], tmp[4096];
    FILE *f;
    int rc;
    if (vmm_plot_script_path(script, sizeof script, out, err)) return -1;
    if (!o->script_only && vmm_plot_find_gnuplot(gp, sizeof gp, o->gnuplot, err)) return -1;
    if (out_dir(dir, sizeof dir, out, err)) return -1;
    /* the script: written to a temporary file beside it, then renamed */
    if (vmm_plot_temp_file(tmp, sizeof tmp, dir, ".gp", err)) return -1;
    f = fopen(tmp, "w");
    if (!f) {
        unlink(tmp);
        return vmm_err_set(err, "%s: cannot write: %s", script, strerror(errno));
    }
    rc = write(f, out_ext(out), vmm_plot_base_name(out), dir, vmm_plot_base_name(script), ctx, err);
    if (fflush(f) != 0 && !rc) rc = vmm_err_set(err, "%s: write failed: %s", script, strerror(errno));
    if (fclose(f) != 0 && !rc) rc = vmm_err_set(err, "%s: write failed: %s", script, strerror(errno));
    if (rc) {
        unlink(tmp);
        return -1;
    }
    if (vmm_plot_commit(tmp, script, err)) return -1;
    if (o->script_only) return 0;
    return vmm_plot_gnuplot_draw(gp, dir, vmm_plot_base_name(script), out, err);
}

/* The context of write_runs_script. */
typedef struct runs_ctx {
    vmm_plot_kind kind;
    const vmm_plot_input *in;
    size_t nin;
    const char *out;
    const vmm_plot_opts *o;
} runs_ctx;

static int write_runs_script(FILE *f, int ext, const char *outbase, const char *dir, const char *scriptbase,
                             void *ctx, vmm_err *err)
{
    const runs_ctx *c = ctx;
    (void)ext;
    (void)outbase;
    return write_script(f, c->kind, c->in, c->nin, c->out, dir, scriptbase, c->o, err);
}

int vmm_plot_runs(vmm_plot_kind kind, const vmm_plot_input *in, size_t nin, const char *out,
                  const vmm_plot_opts *opts, vmm_err *err)
{
    vmm_plot_opts o;
    char script[4096];
    runs_ctx c;
    if (opts) o = *opts;
    else vmm_plot_opts_init(&o);
    if (vmm_plot_script_path(script, sizeof script, out, err)) return -1;
    if (check_inputs(kind, in, nin, &o, err)) return -1;
    c.kind = kind;
    c.in = in;
    c.nin = nin;
    c.out = out;
    c.o = &o;
    return vmm_plot_emit(out, &o, write_runs_script, &c, err);
}

/* ------------------------------------------------------------------ entry points */

int vmm_plot_files(vmm_plot_kind kind, const char *const *paths, const char *const *labels, size_t n,
                   const char *out, const vmm_plot_opts *opts, vmm_err *err)
{
    vmm_run *runs;
    vmm_plot_input *in;
    size_t k;
    int rc = 0;
    if (n == 0) return vmm_err_set(err, "plot %s: no run files given", vmm_plot_kind_name(kind));
    runs = calloc(n, sizeof *runs);
    in = calloc(n, sizeof *in);
    if (!runs || !in) {
        free(runs);
        free(in);
        return vmm_err_set(err, "plot: out of memory");
    }
    for (k = 0; k < n; k++) vmm_run_init(&runs[k]);
    for (k = 0; k < n && !rc; k++) {
        if (vmm_run_read(&runs[k], paths[k], err)) rc = -1;
        in[k].run = &runs[k];
        in[k].path = paths[k];
        in[k].label = labels ? labels[k] : NULL;
    }
    if (!rc) rc = vmm_plot_runs(kind, in, n, out, opts, err);
    for (k = 0; k < n; k++) vmm_run_free(&runs[k]);
    free(runs);
    free(in);
    return rc;
}

int vmm_plot_mc_append(vmm_run *wide, const vmm_run *real, size_t k, const char *name, vmm_err *err)
{
    size_t q, i;
    int tw = vmm_run_col(wide, "time"), tr = vmm_run_col(real, "time");
    const char *nm = name ? name : "realisation";
    /* everything is checked before the first column is added, so a refused realisation leaves
     * wide unchanged */
    if (real->n > wide->n)
        return vmm_err_set(err, "%s: %zu rows, more than the nominal's %zu", nm, real->n, wide->n);
    for (q = 0; q <= VMM_PSI; q++)
        if (vmm_run_col(real, vmm_plot_mcq[q]) < 0)
            return vmm_err_set(err, "%s: column '%s' missing", nm, vmm_plot_mcq[q]);
    if (tw >= 0 && tr >= 0)
        for (i = 0; i < real->n; i++)
            if (fabs(VMM_RUN_AT(real, i, tr) - VMM_RUN_AT(wide, i, tw)) >
                1e-9 * fmax(1, fabs(VMM_RUN_AT(wide, i, tw))))
                return vmm_err_set(err,
                                   "%s:%zu: column 'time': %.17g differs from the nominal's "
                                   "%.17g",
                                   nm, vmm_run_line(real, i), VMM_RUN_AT(real, i, tr),
                                   VMM_RUN_AT(wide, i, tw));
    for (q = 0; q < VMM_NX; q++) {
        int src = vmm_run_col(real, vmm_plot_mcq[q]), dst;
        char col[64];
        if (src < 0) continue;
        snprintf(col, sizeof col, "%s_mc%zu", vmm_plot_mcq[q], k);
        dst = vmm_run_add_col(wide, col);
        if (dst < 0) return vmm_err_set(err, "%s: out of memory adding column %s", nm, col);
        for (i = 0; i < real->n; i++) VMM_RUN_AT(wide, i, dst) = VMM_RUN_AT(real, i, src);
    }
    return 0;
}

int vmm_plot_prediction(const vmm_run *sim, const char *label, const char *out, const vmm_plot_opts *opts,
                        vmm_err *err)
{
    vmm_plot_input in;
    in.run = sim;
    in.path = label ? label : "prediction";
    in.label = label ? label : "prediction";
    return vmm_plot_runs(vmm_run_col(sim, "x0_mc1") >= 0 ? VMM_PLOT_MONTECARLO : VMM_PLOT_COMPARE, &in, 1,
                         out, opts, err);
}

int vmm_plot_filter_result(const vmm_run *measured, const char *measured_path, const vmm_run *filtered,
                           const char *filtered_path, const char *out, const vmm_plot_opts *opts,
                           vmm_err *err)
{
    vmm_plot_input in[2];
    size_t n = 0;
    if (measured) {
        in[n].run = measured;
        in[n].path = measured_path ? measured_path : "measured";
        in[n++].label = NULL;
    }
    in[n].run = filtered;
    in[n].path = filtered_path ? filtered_path : "filtered";
    in[n++].label = NULL;
    return vmm_plot_runs(VMM_PLOT_FILTER, in, n, out, opts, err);
}
