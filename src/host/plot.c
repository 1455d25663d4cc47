/*
 * src/host/plot.c -- gnuplot scripts for run files (see vmm/host/plot.h).
 */
#include "vmm/host/plot.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#define PI 3.14159265358979323846
#define VMM_PLOT_MAXIN 64 /* runs considered for the track axes */

static const char *const palette[] = {"#d62728", "#1f77b4", "#2ca02c", "#ff7f0e",
                                      "#9467bd", "#8c564b", "#e377c2", "#17becf"};
#define NPAL (sizeof palette / sizeof palette[0])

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

static const char *base_name(const char *path)
{
    const char *s = strrchr(path, '/');
    return s ? s + 1 : path;
}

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
    if (!out_ext(out))
        return vmm_err_set(err, "%s: the picture must end in .svg or .png", out);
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
        return vmm_err_set(err, "gnuplot program '%s' not found or not executable: install the "
                                "Debian package gnuplot-nox (apt-get install gnuplot-nox)", prog);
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
        if (stat(cand, &st) == 0 && S_ISREG(st.st_mode) && access(cand, X_OK) == 0 &&
            strlen(cand) < size) {
            strcpy(dst, cand);
            return 0;
        }
        if (!e) break;
        p = e + 1;
    }
    return vmm_err_set(err, "'%s' not found on PATH: vmm plot needs gnuplot; install the Debian "
                            "package gnuplot-nox (apt-get install gnuplot-nox)", prog);
}

/* Runs gnuplot on script (its base name) in dir; its output is collected and quoted on failure,
 * printed on stderr (warnings) on success. */
static int run_gnuplot(const char *gp, const char *dir, const char *script, vmm_err *err)
{
    int fd[2], st;
    pid_t pid;
    char msg[2048];
    size_t len = 0;
    ssize_t k;
    char buf[512];
    if (pipe(fd) != 0) return vmm_err_set(err, "plot: pipe: %s", strerror(errno));
    pid = fork();
    if (pid < 0) {
        close(fd[0]);
        close(fd[1]);
        return vmm_err_set(err, "plot: fork: %s", strerror(errno));
    }
    if (pid == 0) {
        dup2(fd[1], 1);
        dup2(fd[1], 2);
        close(fd[0]);
        close(fd[1]);
        if (chdir(dir) != 0) _exit(126);
        execl(gp, gp, script, (char *)NULL);
        _exit(127);
    }
    close(fd[1]);
    while ((k = read(fd[0], buf, sizeof buf)) > 0) {
        size_t take = (size_t)k;
        if (len + take >= sizeof msg) take = sizeof msg - 1 - len;
        memcpy(msg + len, buf, take);
        len += take;
    }
    msg[len] = '\0';
    close(fd[0]);
    if (waitpid(pid, &st, 0) < 0) return vmm_err_set(err, "plot: waitpid: %s", strerror(errno));
    while (len && (msg[len - 1] == '\n' || msg[len - 1] == ' ')) msg[--len] = '\0';
    if (!WIFEXITED(st) || WEXITSTATUS(st) != 0) {
        if (WIFEXITED(st) && WEXITSTATUS(st) == 126)
            return vmm_err_set(err, "plot: cannot enter directory '%s'", dir);
        if (WIFEXITED(st) && WEXITSTATUS(st) == 127)
            return vmm_err_set(err, "plot: cannot run '%s': install the Debian package gnuplot-nox", gp);
        return vmm_err_set(err, "gnuplot failed (%s %d) on %s/%s: %s",
                           WIFEXITED(st) ? "exit status" : "signal",
                           WIFEXITED(st) ? WEXITSTATUS(st) : WTERMSIG(st), dir, script,
                           len ? msg : "(no message)");
    }
    /* on success, pass on gnuplot's warnings except the harmless "empty range" of a constant series */
    {
        char *line = msg, *nl;
        for (; line && *line; line = nl ? nl + 1 : NULL) {
            nl = strchr(line, '\n');
            if (nl) *nl = '\0';
            if (*line && !strstr(line, "empty y range") && !strstr(line, "empty x range") &&
                !strstr(line, "empty x2 range") && !strstr(line, "empty y2 range"))
                fprintf(stderr, "vmm plot: gnuplot: %s\n", line);
        }
    }
    return 0;
}

/* ------------------------------------------------------------------ checks */

static const char *in_path(const vmm_plot_input *in, size_t k, char *tmp, size_t size)
{
    if (in[k].path) return in[k].path;
    snprintf(tmp, size, "run %zu", k + 1);
    return tmp;
}

static int check_rows_time(const vmm_run *run, const char *path, vmm_err *err)
{
    int t;
    size_t i;
    if (!run || run->n < 2)
        return vmm_err_set(err, "%s: %zu row%s; a picture needs at least 2 samples", path,
                           run ? run->n : 0, run && run->n == 1 ? "" : "s");
    t = vmm_run_col(run, "time");
    if (t < 0) return vmm_err_set(err, "%s: column 'time' missing (every plot needs it)", path);
    for (i = 0; i < run->n; i++) {
        double ti = VMM_RUN_AT(run, i, t);
        if (!isfinite(ti))
            return vmm_err_set(err, "%s:%zu: column 'time': not finite", path, vmm_run_line(run, i));
        if (i > 0 && !(ti > VMM_RUN_AT(run, i - 1, t)))
            return vmm_err_set(err, "%s:%zu: column 'time': %.17g does not increase (previous "
                                    "row %.17g); time must increase strictly",
                               path, vmm_run_line(run, i), ti, VMM_RUN_AT(run, i - 1, t));
    }
    return 0;
}

/* names: NULL-terminated list, all required. */
static int check_cols(const vmm_run *run, const char *path, const char *kind,
                      const char *const *names, vmm_err *err)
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
            return vmm_err_set(err, "%s: column '%s' missing (plot kind '%s' needs %s)", path,
                               names[j], kind, need);
        }
    return 0;
}

/* ------------------------------------------------------------------ script writing */

static void put_num(FILE *f, double v)
{
    if (isnan(v)) fputs("NaN", f);
    else fprintf(f, "%.17g", v);
}

/* A gnuplot single-quoted string (a quote doubles). */
static void put_str(FILE *f, const char *s)
{
    fputc('\'', f);
    for (; *s; s++) {
        if (*s == '\'') fputc('\'', f);
        if (*s == '\n' || *s == '\r') continue;
        fputc(*s, f);
    }
    fputc('\'', f);
}

/* Data block: $name holding the given columns of run (indexes into run, -1: NaN column). */
static void put_block(FILE *f, const char *name, const vmm_run *run, const int *cols,
                      const char *const *colnames, size_t nc)
{
    size_t i, j;
    fprintf(f, "$%s << EOD\n#", name);
    for (j = 0; j < nc; j++) fprintf(f, " %s", colnames[j]);
    fputc('\n', f);
    for (i = 0; i < run->n; i++) {
        for (j = 0; j < nc; j++) {
            if (j) fputc(' ', f);
            put_num(f, cols[j] >= 0 ? VMM_RUN_AT(run, i, cols[j]) : NAN);
        }
        fputc('\n', f);
    }
    fputs("EOD\n\n", f);
}

/* The quantities a run may carry, in block-column order after time. */
enum { Q_X0, Q_Y0, Q_PSI, Q_R, Q_DELTA, Q_U, Q_V, NQ };
static const char *const qname[NQ] = {"x0", "y0", "psi", "r", "delta", "u", "v"};
static const char *const qlabel[NQ] = {"x0 [m]", "y0 [m]", "psi [deg]", "r [deg/s]",
                                       "delta [deg]", "u [m/s]", "v [m/s]"};
static const int qdeg[NQ] = {0, 0, 1, 1, 1, 0, 0};

/* A run written as $runK: time then the quantities present; bcol[q] its 1-based column, 0 if absent. */
typedef struct {
    const vmm_run *run;
    const char *path, *label;
    int bcol[NQ];
    const char *color;
} runblk;

static void put_runblock(FILE *f, int k, runblk *rb)
{
    int cols[NQ + 1], q, nc = 0;
    const char *names[NQ + 1];
    char bname[32];
    cols[nc] = vmm_run_col(rb->run, "time");
    names[nc++] = "time";
    for (q = 0; q < NQ; q++) {
        int c = vmm_run_col(rb->run, qname[q]);
        rb->bcol[q] = 0;
        if (c < 0) continue;
        cols[nc] = c;
        names[nc] = qname[q];
        rb->bcol[q] = ++nc;
    }
    snprintf(bname, sizeof bname, "run%d", k);
    put_block(f, bname, rb->run, cols, names, (size_t)nc);
}

/* y expression of quantity q in block columns c: "(column(c)*180/pi)" or "c". */
static void ycol(char *dst, size_t n, int c, int deg)
{
    if (deg) snprintf(dst, n, "($%d*180/pi)", c);
    else snprintf(dst, n, "%d", c);
}

/* Hull outline in body axes (x forward, y starboard), scaled by L, B; closed polygon. */
static const double hull_x[] = {-0.50, -0.45, 0.20, 0.40, 0.50, 0.40, 0.20, -0.45, -0.50, -0.50};
static const double hull_y[] = {-0.45, -0.50, -0.50, -0.30, 0.00, 0.30, 0.50, 0.50, 0.45, -0.45};
#define NHULL (sizeof hull_x / sizeof hull_x[0])

static double nice_step(double raw)
{
    double e, m;
    if (!(raw > 0)) return 1;
    e = pow(10, floor(log10(raw)));
    m = raw / e;
    return (m < 1.5 ? 1 : m < 3.5 ? 2 : m < 7.5 ? 5 : 10) * e;
}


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
static int track_ranges(double *lo, double *hi, double *step, const vmm_run *const *runs, size_t nr,
                        double pad)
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
    *step = nice_step(big * 1.06 / 8);
    return 0;
}

static void put_track_axes(FILE *f, const vmm_run *const *runs, size_t nr, double pad)
{
    double lo[2], hi[2], step;
    if (track_ranges(lo, hi, &step, runs, nr, pad)) return;
    fprintf(f, "set xrange [%.10g:%.10g]\nset yrange [%.10g:%.10g]\nset xtics %.10g\nset ytics %.10g\n",
            lo[1], hi[1], lo[0], hi[0], step, step);
}

static void put_track_axes_reset(FILE *f)
{
    fputs("set autoscale xy\nset xtics autofreq\nset ytics autofreq\n", f);
}

typedef struct {
    double L, B, every;
} outline_cfg;

/* Extent of the tracks for the default outline size. */
static outline_cfg outline_setup(const runblk *rb, size_t nr, const vmm_plot_opts *o)
{
    outline_cfg c;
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
    if (c.every == 0) c.every = nice_step(dur / 10);
    return c;
}

/* $outlineK: one closed polygon per outline time, blank-line separated: columns x0 y0. */
static int put_outline(FILE *f, int k, const vmm_run *r, outline_cfg c)
{
    int cx = vmm_run_col(r, "x0"), cy = vmm_run_col(r, "y0"), cp = vmm_run_col(r, "psi"),
        ct = vmm_run_col(r, "time");
    size_t i, j;
    int count = 0;
    double next;
    if (c.every < 0 || cx < 0 || cy < 0 || cp < 0) return 0;
    fprintf(f, "$outline%d << EOD\n# x0 y0 (hull of L %.6g m, B %.6g m every %.6g s)\n", k, c.L,
            c.B, c.every);
    next = VMM_RUN_AT(r, 0, ct);
    for (i = 0; i < r->n; i++) {
        double t = VMM_RUN_AT(r, i, ct), x = VMM_RUN_AT(r, i, cx), y = VMM_RUN_AT(r, i, cy),
               p = VMM_RUN_AT(r, i, cp);
        if (t + 1e-9 * fabs(c.every) < next) continue;
        if (!isfinite(x) || !isfinite(y) || !isfinite(p)) continue;
        while (next <= t + 1e-9 * fabs(c.every)) next += c.every;
        for (j = 0; j < NHULL; j++) {
            double bx = hull_x[j] * c.L, by = hull_y[j] * c.B;
            put_num(f, x + bx * cos(p) - by * sin(p));
            fputc(' ', f);
            put_num(f, y + bx * sin(p) + by * cos(p));
            fputc('\n', f);
        }
        fputc('\n', f);
        count++;
    }
    fputs("EOD\n\n", f);
    return count;
}

static void put_terminal(FILE *f, int ext, const char *outbase, int w, int h)
{
    if (ext == 1) {
        fprintf(f, "set terminal svg size %d,%d dynamic enhanced font 'Arial,12' background '#ffffff'\n", w, h);
    } else {
        fprintf(f, "if (strstrt(GPVAL_TERMINALS, 'pngcairo') > 0) {\n"
                   "    set terminal pngcairo size %d,%d enhanced font 'Sans,10' background '#ffffff'\n"
                   "} else {\n"
                   "    set terminal png size %d,%d enhanced background '#ffffff'\n"
                   "}\n", w, h, w, h);
    }
    fputs("set output ", f);
    put_str(f, outbase);
    fputs("\nset encoding utf8\nset grid lc rgb '#dddddd'\nset key top right box samplen 2 spacing 1\n", f);
}

/* The track panel of nr runs (+ outlines). First run style: measured when measured_first. */
static void put_track_plot(FILE *f, const runblk *rb, size_t nr, const int *noutl, double every,
                           int measured_first)
{
    size_t k;
    int first = 1, outline_titled = 0;
    fputs("set xlabel 'y0 [m]  (east)'\nset ylabel 'x0 [m]  (north)'\nplot ", f);
    for (k = 0; k < nr; k++) {
        if (!rb[k].bcol[Q_X0] || !rb[k].bcol[Q_Y0]) continue;
        if (!first) fputs(", \\\n     ", f);
        first = 0;
        fprintf(f, "$run%zu using %d:%d with lines lw %s lc rgb '%s'%s title ", k + 1,
                rb[k].bcol[Q_Y0], rb[k].bcol[Q_X0], (measured_first && k == 0) ? "2.5" : "1.5",
                rb[k].color, (!measured_first || k == 0) ? "" : " dt 2");
        put_str(f, rb[k].label);
        fputs(" noenhanced", f);
        if (noutl[k] > 0) {
            fprintf(f, ", \\\n     $outline%zu using 2:1 with lines lw 1 lc rgb '%s' ", k + 1, rb[k].color);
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

/* One time-series panel of quantity q for the runs that have it; key only when key != 0. */
static void put_ts_panel(FILE *f, const runblk *rb, size_t nr, int q, int key, int xlabel,
                         int measured_first)
{
    size_t k;
    int first = 1;
    char y[64];
    fprintf(f, "set ylabel '%s'\n", qlabel[q]);
    if (xlabel) fputs("set xlabel 'time [s]'\nset format x '%g'\n", f);
    else fputs("unset xlabel\nset format x ''\n", f);
    if (key) fputs("set key\n", f);
    else fputs("unset key\n", f);
    fputs("plot ", f);
    for (k = 0; k < nr; k++) {
        if (!rb[k].bcol[q]) continue;
        if (!first) fputs(", \\\n     ", f);
        first = 0;
        ycol(y, sizeof y, rb[k].bcol[q], qdeg[q]);
        fprintf(f, "$run%zu using 1:%s with lines lw %s lc rgb '%s'%s title ", k + 1, y,
                (measured_first && k == 0) ? "2.5" : "1.5", rb[k].color,
                (!measured_first || k == 0) ? "" : " dt 2");
        put_str(f, rb[k].label);
        fputs(" noenhanced", f);
    }
    fputs("\n", f);
}

/* ------------------------------------------------------------------ kinds */

static void set_colors(runblk *rb, size_t nr, int measured_first)
{
    size_t k;
    for (k = 0; k < nr; k++)
        rb[k].color = (measured_first && k == 0) ? "#000000"
                                                  : palette[(k - (size_t)(measured_first != 0)) % NPAL];
}

/* Time-series quantities to draw: those in the list present in at least one run. */
static int ts_quantities(int *qs, const runblk *rb, size_t nr, const int *want, int nwant)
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

static void put_title(FILE *f, const vmm_plot_opts *o, const char *dflt)
{
    const char *t = o->title ? o->title : dflt;
    if (!t) return;
    fputs("set title ", f);
    put_str(f, t);
    fputs(" noenhanced\n", f);
}

/* Monte Carlo: realisations of the wide layout or of extra files. */
typedef struct {
    size_t K;          /* realisations */
    double *val;       /* K * n * 6 values: x0 y0 psi u v r */
    size_t n;
} mcset;

static const char *const mcq[6] = {"x0", "y0", "psi", "u", "v", "r"};

static int mc_collect(mcset *mc, const vmm_plot_input *in, size_t nin, vmm_err *err)
{
    const vmm_run *nom = in[0].run;
    size_t K = 0, k, i, q;
    char tmp[64];
    mc->K = 0;
    mc->val = NULL;
    mc->n = nom->n;
    if (nin == 1) {
        char name[64];
        for (;;) {
            snprintf(name, sizeof name, "x0_mc%zu", K + 1);
            if (vmm_run_col(nom, name) < 0) break;
            K++;
        }
        if (K == 0)
            return vmm_err_set(err, "%s: no Monte Carlo realisations: expected columns x0_mc1 "
                                    "y0_mc1 psi_mc1 ... (or give the realisations as further run "
                                    "files after the nominal)", in_path(in, 0, tmp, sizeof tmp));
    } else {
        K = nin - 1;
    }
    mc->val = malloc(K * nom->n * 6 * sizeof *mc->val);
    if (!mc->val) return vmm_err_set(err, "plot: out of memory");
    mc->K = K;
    for (k = 0; k < K; k++) {
        const vmm_run *r = nin == 1 ? nom : in[k + 1].run;
        int cols[6];
        const char *rp = in_path(in, nin == 1 ? 0 : k + 1, tmp, sizeof tmp);
        if (nin > 1) {
            int tr = vmm_run_col(r, "time"), tn = vmm_run_col(nom, "time");
            if (r->n != nom->n)
                return vmm_err_set(err, "%s: %zu rows, the nominal run %s has %zu; Monte Carlo "
                                        "realisations must share the nominal's time grid",
                                   rp, r->n, in_path(in, 0, tmp, sizeof tmp), nom->n);
            for (i = 0; i < r->n; i++) {
                double a = VMM_RUN_AT(r, i, tr), b = VMM_RUN_AT(nom, i, tn);
                if (fabs(a - b) > 1e-9 * fmax(1, fabs(b)))
                    return vmm_err_set(err, "%s:%zu: column 'time': %.17g differs from the "
                                            "nominal's %.17g; realisations must share its time grid",
                                       rp, vmm_run_line(r, i), a, b);
            }
        }
        for (q = 0; q < 6; q++) {
            char name[64];
            if (nin == 1) snprintf(name, sizeof name, "%s_mc%zu", mcq[q], k + 1);
            else snprintf(name, sizeof name, "%s", mcq[q]);
            cols[q] = vmm_run_col(r, name);
            if (cols[q] < 0 && q < 3)
                return vmm_err_set(err, "%s: column '%s' missing (plot kind 'montecarlo' needs "
                                        "x0 y0 psi of every realisation)", rp, name);
        }
        for (i = 0; i < nom->n; i++)
            for (q = 0; q < 6; q++)
                mc->val[(k * nom->n + i) * 6 + q] = cols[q] >= 0 ? VMM_RUN_AT(r, i, cols[q]) : NAN;
    }
    return 0;
}

static int plot_montecarlo(FILE *f, const vmm_plot_input *in, size_t nin, runblk *rb, size_t nrb,
                           const vmm_plot_opts *o, vmm_err *err)
{
    mcset mc;
    size_t i, k, q;
    int noutl[2] = {0, 0};
    outline_cfg oc;
    const int tsq[4] = {Q_PSI, Q_R, Q_U, Q_V};
    const int mcidx[4] = {2, 5, 3, 4}; /* index into mcq for psi r u v */
    int np = 0, p, nomcols[NQ];
    if (mc_collect(&mc, in, nin, err)) {
        free(mc.val);
        return -1;
    }
    /* realisations: one index per realisation: time x0 y0 psi u v r */
    fprintf(f, "$mcreal << EOD\n# %zu realisations, separated by blank lines: time x0 y0 psi u v r\n", mc.K);
    {
        int ct = vmm_run_col(in[0].run, "time");
        for (k = 0; k < mc.K; k++) {
            for (i = 0; i < mc.n; i++) {
                put_num(f, VMM_RUN_AT(in[0].run, i, ct));
                for (q = 0; q < 6; q++) {
                    fputc(' ', f);
                    put_num(f, mc.val[(k * mc.n + i) * 6 + q]);
                }
                fputc('\n', f);
            }
            if (k + 1 < mc.K) fputs("\n", f);
        }
    }
    fputs("EOD\n\n", f);
    /* band: time, then lo hi for psi r u v (NaN where no realisation has a value) */
    fputs("$band << EOD\n# time psi_lo psi_hi r_lo r_hi u_lo u_hi v_lo v_hi (min and max over the realisations)\n", f);
    {
        int ct = vmm_run_col(in[0].run, "time");
        for (i = 0; i < mc.n; i++) {
            put_num(f, VMM_RUN_AT(in[0].run, i, ct));
            for (p = 0; p < 4; p++) {
                double lo = HUGE_VAL, hi = -HUGE_VAL;
                for (k = 0; k < mc.K; k++) {
                    double v = mc.val[(k * mc.n + i) * 6 + (size_t)mcidx[p]];
                    if (!isfinite(v)) continue;
                    if (v < lo) lo = v;
                    if (v > hi) hi = v;
                }
                fputc(' ', f);
                put_num(f, lo <= hi ? lo : NAN);
                fputc(' ', f);
                put_num(f, lo <= hi ? hi : NAN);
            }
            fputc('\n', f);
        }
    }
    fputs("EOD\n\n", f);
    oc = outline_setup(rb, 1, o);
    noutl[0] = put_outline(f, 1, rb[0].run, oc);
    if (nrb > 1) noutl[1] = 0;
    memset(nomcols, 0, sizeof nomcols);
    /* layout: track left, 4 panels right */
    fputs("set multiplot\n", f);
    put_title(f, o, NULL);
    fputs("set size ratio -1 0.5,1\nset origin 0,0\n", f);
    {
        const vmm_run *tr[VMM_PLOT_MAXIN + 1];
        size_t nt = 0;
        for (k = 0; k < nin && nt < VMM_PLOT_MAXIN; k++) tr[nt++] = in[k].run;
        if (nrb > 1) tr[nt++] = rb[1].run;
        put_track_axes(f, tr, nt, 0.5 * oc.L);
    }
    fputs("set xlabel 'y0 [m]  (east)'\nset ylabel 'x0 [m]  (north)'\nplot ", f);
    fprintf(f, "$mcreal using 3:2 with lines lw 0.5 lc rgb '#a0a0a0' title '%zu realisations'", mc.K);
    fprintf(f, ", \\\n     $run1 using %d:%d with lines lw 2 lc rgb '%s' title ", rb[0].bcol[Q_Y0],
            rb[0].bcol[Q_X0], rb[0].color);
    put_str(f, rb[0].label);
    fputs(" noenhanced", f);
    if (noutl[0] > 0)
        fprintf(f, ", \\\n     $outline1 using 2:1 with lines lw 1 lc rgb '%s' title 'ship every %g s'",
                rb[0].color, oc.every);
    if (nrb > 1) {
        fprintf(f, ", \\\n     $run2 using %d:%d with lines lw 2 lc rgb '#000000' dt 2 title ",
                rb[1].bcol[Q_Y0], rb[1].bcol[Q_X0]);
        put_str(f, rb[1].label);
        fputs(" noenhanced", f);
    }
    fputs("\nunset title\n", f);
    put_track_axes_reset(f);
    for (p = 0; p < 4; p++)
        if (rb[0].bcol[tsq[p]] || p < 1) np++;
    {
        int row = 0;
        for (p = 0; p < 4; p++) {
            int qq = tsq[p];
            double h = 1.0 / np;
            char y[64];
            int hasband = 0;
            if (!rb[0].bcol[qq] && p >= 1) continue;
            /* band present? */
            for (i = 0; i < mc.n && !hasband; i++)
                for (k = 0; k < mc.K; k++)
                    if (isfinite(mc.val[(k * mc.n + i) * 6 + (size_t)mcidx[p]])) {
                        hasband = 1;
                        break;
                    }
            fprintf(f, "set size noratio 0.5,%.6f\nset origin 0.5,%.6f\n", h, 1 - (row + 1) * h);
            fprintf(f, "set ylabel '%s'\n", qlabel[qq]);
            if (row == np - 1) fputs("set xlabel 'time [s]'\n", f);
            else fputs("unset xlabel\n", f);
            fputs(row == 0 ? "set key\n" : "unset key\n", f);
            fputs("plot ", f);
            if (hasband)
                fprintf(f, "$band using 1:($%d%s):($%d%s) with filledcurves fc rgb '#c6dbef' "
                           "fs solid 1.0 noborder title 'Monte Carlo range', \\\n     ",
                        2 + 2 * p, qdeg[qq] ? "*180/pi" : "", 3 + 2 * p, qdeg[qq] ? "*180/pi" : "");
            ycol(y, sizeof y, rb[0].bcol[qq], qdeg[qq]);
            fprintf(f, "$run1 using 1:%s with lines lw 2 lc rgb '%s' title ", y, rb[0].color);
            put_str(f, rb[0].label);
            fputs(" noenhanced", f);
            if (nrb > 1 && rb[1].bcol[qq]) {
                ycol(y, sizeof y, rb[1].bcol[qq], qdeg[qq]);
                fprintf(f, ", \\\n     $run2 using 1:%s with lines lw 2 lc rgb '#000000' dt 2 title ", y);
                put_str(f, rb[1].label);
                fputs(" noenhanced", f);
            }
            fputs("\n", f);
            row++;
        }
    }
    fputs("unset multiplot\n", f);
    free(mc.val);
    return 0;
}

/* Filter output columns: for state s in x0 y0 psi, the variance (or sigma) and the innovation. */
static int find_any(const vmm_run *r, const char *const *cands, const char *s, int *which)
{
    size_t i;
    char name[64];
    for (i = 0; cands[i]; i++) {
        snprintf(name, sizeof name, cands[i], s);
        {
            int c = vmm_run_col(r, name);
            if (c >= 0) {
                if (which) *which = (int)i;
                return c;
            }
        }
    }
    return -1;
}

/* variance spellings first, then standard deviations (index >= NVAR) */
static const char *const var_cands[] = {"P_%s", "var_%s", "P_%s_%s", "sigma_%s", "std_%s", NULL};
#define NVAR 3
static const char *const innov_cands[] = {"innov_%s", "nu_%s", "inn_%s", NULL};
static const char *const meas_cands[] = {"%s_meas", "meas_%s", "%s_measured", NULL};

static int plot_filter(FILE *f, const vmm_plot_input *in, size_t nin, const vmm_plot_opts *o,
                       vmm_err *err)
{
    const vmm_plot_input *fin = &in[nin - 1], *min = nin > 1 ? &in[0] : NULL;
    const vmm_run *fr = fin->run;
    static const char *const st[3] = {"x0", "y0", "psi"};
    int cs[3], cv[3], vk[3], ci[3], cm[3], cmt = -1, ct = vmm_run_col(fr, "time");
    int cols[16], nc = 0, s, ninnov = 0, nresid = 0, cnis = vmm_run_col(fr, "nis");
    const char *names[16];
    char tmp[64];
    const char *fpath = fin->path ? fin->path : "filtered run";
    for (s = 0; s < 3; s++) {
        cs[s] = vmm_run_col(fr, st[s]);
        if (cs[s] < 0)
            return vmm_err_set(err, "%s: column '%s' missing (plot kind 'filter' needs the smoothed "
                                    "x0 y0 psi of `vmm filter`)", fpath, st[s]);
    }
    for (s = 0; s < 3; s++) {
        char vname[3][64];
        cv[s] = -1;
        {
            size_t i;
            for (i = 0; var_cands[i] && cv[s] < 0; i++) {
                snprintf(vname[0], sizeof vname[0], var_cands[i], st[s], st[s]);
                cv[s] = vmm_run_col(fr, vname[0]);
                vk[s] = (int)i;
            }
        }
        if (cv[s] < 0)
            return vmm_err_set(err, "%s: column 'P_%s' missing (plot kind 'filter' needs the "
                                    "variance of %s written by `vmm filter`; also accepted: var_%s, "
                                    "sigma_%s)", fpath, st[s], st[s], st[s], st[s]);
        ci[s] = find_any(fr, innov_cands, st[s], NULL);
        if (ci[s] >= 0) ninnov++;
        cm[s] = -1;
        if (min) {
            cm[s] = vmm_run_col(min->run, st[s]);
            if (cm[s] < 0)
                return vmm_err_set(err, "%s: column '%s' missing (the measured run of plot kind "
                                        "'filter')", in_path(in, 0, tmp, sizeof tmp), st[s]);
        } else {
            cm[s] = find_any(fr, meas_cands, st[s], NULL);
        }
    }
    if (min) cmt = vmm_run_col(min->run, "time");
    /* $filt: time x0 y0 psi sd_x0 sd_y0 sd_psi (variances turned into sigma in gnuplot) */
    cols[nc] = ct; names[nc++] = "time";
    for (s = 0; s < 3; s++) { cols[nc] = cs[s]; names[nc++] = st[s]; }
    for (s = 0; s < 3; s++) { cols[nc] = cv[s]; names[nc++] = fr->names[cv[s]]; }
    for (s = 0; s < 3; s++) { cols[nc] = ci[s]; names[nc++] = ci[s] >= 0 ? fr->names[ci[s]] : "none"; }
    if (!min) for (s = 0; s < 3; s++) { cols[nc] = cm[s]; names[nc++] = cm[s] >= 0 ? fr->names[cm[s]] : "none"; }
    put_block(f, "filt", fr, cols, names, (size_t)nc);
    if (min) {
        int mc[4];
        const char *mn[4] = {"time", "x0", "y0", "psi"};
        mc[0] = cmt;
        for (s = 0; s < 3; s++) mc[s + 1] = cm[s];
        put_block(f, "meas", min->run, mc, mn, 4);
    }
    if (cnis >= 0) {
        int nc2[2];
        const char *nn[2] = {"time", "nis"};
        nc2[0] = ct;
        nc2[1] = cnis;
        put_block(f, "nis", fr, nc2, nn, 2);
    }
    /* without innovation columns: the residuals measured - smoothed on a shared time grid */
    if (!ninnov && (min || cm[0] >= 0)) {
        const vmm_run *mr = min ? min->run : fr;
        int mt = min ? cmt : ct;
        size_t i;
        int grid = mr->n == fr->n;
        for (i = 0; grid && i < fr->n; i++)
            grid = fabs(VMM_RUN_AT(mr, i, mt) - VMM_RUN_AT(fr, i, ct)) <=
                   1e-9 * fmax(1, fabs(VMM_RUN_AT(fr, i, ct)));
        if (grid) {
            nresid = 3;
            fputs("$resid << EOD\n# time x0 y0 psi: measured - smoothed (psi wrapped to (-pi, pi])\n", f);
            for (i = 0; i < fr->n; i++) {
                put_num(f, VMM_RUN_AT(fr, i, ct));
                for (s = 0; s < 3; s++) {
                    double d = VMM_RUN_AT(mr, i, cm[s]) - VMM_RUN_AT(fr, i, cs[s]);
                    if (s == 2) d = atan2(sin(d), cos(d));
                    fputc(' ', f);
                    put_num(f, d);
                }
                fputc('\n', f);
            }
            fputs("EOD\n\n", f);
        } else {
            fputs("# no residual panel: the measured run and the filter output have different time grids\n", f);
        }
    }
    {
        /* gnuplot columns: 1 time, 2-4 states, 5-7 var/sigma, 8-10 innov, 11-13 meas (no min) */
        char sd[3][64], mref[3][32];
        const char *mblk = min ? "$meas" : "$filt";
        int havem = min || cm[0] >= 0;
        int innov_rows = (ninnov || nresid) ? 1 : 0;
        int rows = 3 + innov_rows + (cnis >= 0), row;
        double h;
        for (s = 0; s < 3; s++) {
            if (vk[s] < NVAR) snprintf(sd[s], sizeof sd[s], "sqrt($%d)", 5 + s);
            else snprintf(sd[s], sizeof sd[s], "($%d)", 5 + s);
            snprintf(mref[s], sizeof mref[s], "%d", min ? 2 + s : 11 + s);
        }
        fputs("set multiplot\n", f);
        put_title(f, o, NULL);
        fputs("set size ratio -1 0.45,1\nset origin 0,0\n", f);
        {
            const vmm_run *tr[2];
            tr[0] = fr;
            tr[1] = min ? min->run : NULL;
            put_track_axes(f, tr, 2, 0);
        }
        fputs("set xlabel 'y0 [m]  (east)'\nset ylabel 'x0 [m]  (north)'\nplot ", f);
        if (havem) {
            fprintf(f, "%s using %s:%s with points pt 7 ps 0.3 lc rgb '#808080' title ", mblk,
                    mref[1], mref[0]);
            put_str(f, min ? (min->label ? min->label : base_name(min->path ? min->path : "measured"))
                           : "measured");
            fputs(" noenhanced, \\\n     ", f);
        }
        fputs("$filt using 3:2 with lines lw 2 lc rgb '#d62728' title ", f);
        put_str(f, fin->label ? fin->label : base_name(fpath));
        fputs(" noenhanced\n", f);
        put_track_axes_reset(f);
        h = 1.0 / rows;
        for (row = 0; row < 3; row++) {
            const char *deg = row == 2 ? "*180/pi" : "";
            fprintf(f, "set size noratio 0.55,%.6f\nset origin 0.45,%.6f\n", h, 1 - (row + 1) * h);
            fprintf(f, "set ylabel '%s'\n", row == 0 ? "x0 [m]" : row == 1 ? "y0 [m]" : "psi [deg]");
            fputs(row == rows - 1 ? "set xlabel 'time [s]'\n" : "unset xlabel\n", f);
            fputs(row == 0 ? "set key\n" : "unset key\n", f);
            fprintf(f, "plot $filt using 1:(($%d-2*%s)%s):(($%d+2*%s)%s) with filledcurves "
                       "fc rgb '#fcbba1' fs solid 1.0 noborder title '±2σ', \\\n     ",
                    2 + row, sd[row], deg, 2 + row, sd[row], deg);
            if (havem)
                fprintf(f, "%s using 1:($%s%s) with points pt 7 ps 0.3 lc rgb '#808080' title 'measured', \\\n     ",
                        mblk, mref[row], deg);
            fprintf(f, "$filt using 1:($%d%s) with lines lw 1.5 lc rgb '#d62728' title 'smoothed'\n",
                    2 + row, deg);
        }
        row = 3;
        if (innov_rows) {
            int first = 1;
            fprintf(f, "set size noratio 0.55,%.6f\nset origin 0.45,%.6f\n", h, 1 - (row + 1) * h);
            fprintf(f, "set ylabel '%s [m], [deg]'\n", ninnov ? "innovation" : "measured - smoothed");
            fputs(row == rows - 1 ? "set xlabel 'time [s]'\n" : "unset xlabel\n", f);
            fputs("set key\nplot ", f);
            for (s = 0; s < 3; s++) {
                if (ninnov && ci[s] < 0) continue;
                if (!first) fputs(", \\\n     ", f);
                first = 0;
                if (ninnov)
                    fprintf(f, "$filt using 1:($%d%s) with lines lw 1 lc rgb '%s' title ", 8 + s,
                            s == 2 ? "*180/pi" : "", palette[(size_t)s + 1]);
                else
                    fprintf(f, "$resid using 1:($%d%s) with lines lw 1 lc rgb '%s' title ", 2 + s,
                            s == 2 ? "*180/pi" : "", palette[(size_t)s + 1]);
                put_str(f, s == 2 ? "psi [deg]" : st[s]);
                fputs(" noenhanced", f);
            }
            fputs("\n", f);
            row++;
        }
        if (cnis >= 0) {
            fprintf(f, "set size noratio 0.55,%.6f\nset origin 0.45,%.6f\n", h, 1 - (row + 1) * h);
            fputs("set ylabel 'NIS'\nset xlabel 'time [s]'\nset key\nplot "
                  "$nis using 1:2 with lines lw 1 lc rgb '#9467bd' title 'normalised innovation squared', "
                  "\\\n     7.81 with lines dt 2 lc rgb '#444444' title 'chi2(3) 95 %'\n", f);
        }
        fputs("unset multiplot\n", f);
    }
    return 0;
}

/* ------------------------------------------------------------------ entry points */

int vmm_plot_runs(vmm_plot_kind kind, const vmm_plot_input *in, size_t nin, const char *out,
                  const vmm_plot_opts *opts, vmm_err *err)
{
    vmm_plot_opts o;
    char script[4096], dir[4096], gp[4096], tmp[64];
    const char *kname = vmm_plot_kind_name(kind), *outbase, *scriptbase;
    int ext, w, h, rc = 0;
    size_t k, nrb;
    runblk *rb = NULL;
    FILE *f;
    struct stat st;
    if (opts) o = *opts;
    else vmm_plot_opts_init(&o);
    if (vmm_plot_script_path(script, sizeof script, out, err)) return -1;
    ext = out_ext(out);
    if (nin == 0 || !in) return vmm_err_set(err, "plot %s: no run files given", kname);
    if (kind == VMM_PLOT_FILTER && nin > 2)
        return vmm_err_set(err, "plot filter: give FILTERED.csv or MEASURED.csv FILTERED.csv (%zu files given)", nin);
    /* every run: rows, time */
    for (k = 0; k < nin; k++)
        if (check_rows_time(in[k].run, in_path(in, k, tmp, sizeof tmp), err)) return -1;
    if (o.measured && check_rows_time(o.measured->run, o.measured->path ? o.measured->path : "measured run", err))
        return -1;
    /* the columns of the kind */
    for (k = 0; k < nin; k++) {
        static const char *const need_track[] = {"time", "x0", "y0", "psi", NULL};
        static const char *const need_ts[] = {"time", "psi", "delta", NULL};
        static const char *const need_cmp[] = {"time", "x0", "y0", "psi", "delta", NULL};
        static const char *const need_mc[] = {"time", "x0", "y0", "psi", NULL};
        const char *const *need = NULL;
        const char *p = in_path(in, k, tmp, sizeof tmp);
        switch (kind) {
        case VMM_PLOT_TRACK: need = need_track; break;
        case VMM_PLOT_TIMESERIES: need = need_ts; break;
        case VMM_PLOT_COMPARE: need = need_cmp; break;
        case VMM_PLOT_MONTECARLO: need = k == 0 ? need_mc : NULL; break;
        case VMM_PLOT_FILTER: need = NULL; break;
        default: return vmm_err_set(err, "plot: unknown kind %d", (int)kind);
        }
        if (need && check_cols(in[k].run, p, kname, need, err)) return -1;
    }
    if (o.measured && kind == VMM_PLOT_MONTECARLO) {
        static const char *const need_meas[] = {"time", "x0", "y0", "psi", NULL};
        if (check_cols(o.measured->run, o.measured->path ? o.measured->path : "measured run",
                       kname, need_meas, err)) return -1;
    }
    if (!o.script_only && vmm_plot_find_gnuplot(gp, sizeof gp, o.gnuplot, err)) return -1;

    w = o.width > 0 ? o.width : (kind == VMM_PLOT_TRACK ? 800 : kind == VMM_PLOT_TIMESERIES ? 800 : 1200);
    h = o.height > 0 ? o.height : (kind == VMM_PLOT_TRACK ? 800 : kind == VMM_PLOT_TIMESERIES ? 1000 : 800);
    if (kind == VMM_PLOT_TRACK && o.width <= 0 && o.height <= 0) {
        /* a canvas of about the track's aspect: the plot area about 680 px high */
        const vmm_run *tr[VMM_PLOT_MAXIN];
        double lo[2], hi[2], step;
        for (k = 0; k < nin && k < VMM_PLOT_MAXIN; k++) tr[k] = in[k].run;
        if (track_ranges(lo, hi, &step, tr, k, 0) == 0 && hi[0] > lo[0]) {
            double aw = 680 * (hi[1] - lo[1]) / (hi[0] - lo[0]) + 170;
            w = aw < 480 ? 480 : aw > 1400 ? 1400 : (int)aw;
        }
    }

    /* directory and base names */
    outbase = base_name(out);
    scriptbase = base_name(script);
    if (outbase == out) strcpy(dir, ".");
    else {
        size_t n = (size_t)(outbase - out - 1);
        if (n == 0) n = 1; /* "/x.svg" */
        if (n >= sizeof dir) return vmm_err_set(err, "%s: path too long", out);
        memcpy(dir, out, n);
        dir[n] = '\0';
    }
    if (stat(dir, &st) != 0 || !S_ISDIR(st.st_mode))
        return vmm_err_set(err, "%s: directory '%s' does not exist", out, dir);

    f = fopen(script, "w");
    if (!f) return vmm_err_set(err, "%s: cannot write: %s", script, strerror(errno));
    fprintf(f, "# written by vmm plot %s; redraw with: cd '%s' && gnuplot '%s'\n# inputs:", kname,
            dir, scriptbase);
    for (k = 0; k < nin; k++) fprintf(f, " %s", in_path(in, k, tmp, sizeof tmp));
    fputs("\n# data blocks hold the run files' values (%.17g, NaN = missing); angles are drawn in degrees\n", f);
    put_terminal(f, ext, outbase, w, h);
    fputs("\n", f);

    nrb = kind == VMM_PLOT_FILTER ? 0 : (kind == VMM_PLOT_MONTECARLO ? 1 + (o.measured != NULL) : nin);
    if (nrb) {
        rb = calloc(nrb, sizeof *rb);
        if (!rb) {
            fclose(f);
            return vmm_err_set(err, "plot: out of memory");
        }
    }
    for (k = 0; k < nrb; k++) {
        const vmm_plot_input *ip = (kind == VMM_PLOT_MONTECARLO && k == 1) ? o.measured : &in[k];
        rb[k].run = ip->run;
        rb[k].path = ip->path ? ip->path : in_path(in, k, tmp, sizeof tmp);
        rb[k].label = ip->label ? ip->label : base_name(ip->path ? ip->path : "run");
        put_runblock(f, (int)k + 1, &rb[k]);
    }
    set_colors(rb, nrb, kind == VMM_PLOT_COMPARE);
    if (kind == VMM_PLOT_MONTECARLO) {
        rb[0].color = palette[0];
        if (nrb > 1) rb[1].color = "#000000";
    }

    switch (kind) {
    case VMM_PLOT_TRACK: {
        int *noutl = calloc(nrb, sizeof *noutl);
        outline_cfg oc = outline_setup(rb, nrb, &o);
        if (!noutl) { rc = vmm_err_set(err, "plot: out of memory"); break; }
        for (k = 0; k < nrb; k++) noutl[k] = put_outline(f, (int)k + 1, rb[k].run, oc);
        put_title(f, &o, NULL);
        fputs("set size ratio -1\n", f);
        {
            const vmm_run *tr[VMM_PLOT_MAXIN];
            for (k = 0; k < nrb && k < VMM_PLOT_MAXIN; k++) tr[k] = rb[k].run;
            put_track_axes(f, tr, k, 0.5 * oc.L);
        }
        put_track_plot(f, rb, nrb, noutl, oc.every, 0);
        free(noutl);
        break;
    }
    case VMM_PLOT_TIMESERIES: {
        static const int want[5] = {Q_PSI, Q_R, Q_DELTA, Q_U, Q_V};
        int qs[5], nq = ts_quantities(qs, rb, nrb, want, 5), i;
        fprintf(f, "set multiplot layout %d,1", nq);
        if (o.title) {
            fputs(" title ", f);
            put_str(f, o.title);
            fputs(" noenhanced", f);
        }
        fputs("\nset lmargin 12\nset tmargin 0.5\nset bmargin 1.5\n", f);
        for (i = 0; i < nq; i++) put_ts_panel(f, rb, nrb, qs[i], i == 0, i == nq - 1, 0);
        fputs("unset multiplot\n", f);
        break;
    }
    case VMM_PLOT_COMPARE: {
        static const int want[5] = {Q_PSI, Q_R, Q_DELTA, Q_U, Q_V};
        int qs[5], nq = ts_quantities(qs, rb, nrb, want, 5), i;
        int *noutl = calloc(nrb, sizeof *noutl);
        outline_cfg oc = outline_setup(rb, nrb, &o);
        if (!noutl) { rc = vmm_err_set(err, "plot: out of memory"); break; }
        for (k = 0; k < nrb; k++) noutl[k] = put_outline(f, (int)k + 1, rb[k].run, oc);
        fputs("set multiplot\n", f);
        put_title(f, &o, NULL);
        fputs("set size ratio -1 0.5,1\nset origin 0,0\n", f);
        {
            const vmm_run *tr[VMM_PLOT_MAXIN];
            for (k = 0; k < nrb && k < VMM_PLOT_MAXIN; k++) tr[k] = rb[k].run;
            put_track_axes(f, tr, k, 0.5 * oc.L);
        }
        put_track_plot(f, rb, nrb, noutl, oc.every, 1);
        put_track_axes_reset(f);
        fputs("unset title\nset lmargin 12\n", f);
        for (i = 0; i < nq; i++) {
            double hh = 1.0 / nq;
            fprintf(f, "set size noratio 0.5,%.6f\nset origin 0.5,%.6f\n", hh, 1 - (i + 1) * hh);
            put_ts_panel(f, rb, nrb, qs[i], i == 0, i == nq - 1, 1);
        }
        fputs("unset multiplot\n", f);
        free(noutl);
        break;
    }
    case VMM_PLOT_FILTER:
        rc = plot_filter(f, in, nin, &o, err);
        break;
    case VMM_PLOT_MONTECARLO:
        rc = plot_montecarlo(f, in, nin, rb, nrb, &o, err);
        break;
    }
    free(rb);
    if (fclose(f) != 0 && !rc) rc = vmm_err_set(err, "%s: write failed: %s", script, strerror(errno));
    if (rc) return -1;
    if (o.script_only) return 0;
    remove(out);
    if (run_gnuplot(gp, dir, scriptbase, err)) return -1;
    if (stat(out, &st) != 0 || st.st_size == 0)
        return vmm_err_set(err, "gnuplot wrote no picture %s (script %s)", out, script);
    return 0;
}

int vmm_plot_files(vmm_plot_kind kind, const char *const *paths, const char *const *labels,
                   size_t n, const char *out, const vmm_plot_opts *opts, vmm_err *err)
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
    for (q = 0; q < 3; q++)
        if (vmm_run_col(real, mcq[q]) < 0) return vmm_err_set(err, "%s: column '%s' missing", nm, mcq[q]);
    if (tw >= 0 && tr >= 0)
        for (i = 0; i < real->n; i++)
            if (fabs(VMM_RUN_AT(real, i, tr) - VMM_RUN_AT(wide, i, tw)) >
                1e-9 * fmax(1, fabs(VMM_RUN_AT(wide, i, tw))))
                return vmm_err_set(err, "%s:%zu: column 'time': %.17g differs from the nominal's "
                                        "%.17g", nm, vmm_run_line(real, i), VMM_RUN_AT(real, i, tr),
                                   VMM_RUN_AT(wide, i, tw));
    for (q = 0; q < 6; q++) {
        int src = vmm_run_col(real, mcq[q]), dst;
        char col[64];
        if (src < 0) continue;
        snprintf(col, sizeof col, "%s_mc%zu", mcq[q], k);
        dst = vmm_run_add_col(wide, col);
        if (dst < 0) return vmm_err_set(err, "%s: out of memory adding column %s", nm, col);
        for (i = 0; i < real->n; i++) VMM_RUN_AT(wide, i, dst) = VMM_RUN_AT(real, i, src);
    }
    return 0;
}

int vmm_plot_prediction(const vmm_run *sim, const char *label, const char *out,
                        const vmm_plot_opts *opts, vmm_err *err)
{
    vmm_plot_input in;
    in.run = sim;
    in.path = label ? label : "prediction";
    in.label = label ? label : "prediction";
    return vmm_plot_runs(vmm_run_col(sim, "x0_mc1") >= 0 ? VMM_PLOT_MONTECARLO : VMM_PLOT_COMPARE,
                         &in, 1, out, opts, err);
}

int vmm_plot_filter_result(const vmm_run *measured, const char *measured_path,
                           const vmm_run *filtered, const char *filtered_path, const char *out,
                           const vmm_plot_opts *opts, vmm_err *err)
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
