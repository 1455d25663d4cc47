/* tools/cmd_filter.c -- `vmm filter`: EKF + RTS (or the low-pass baseline) over a run file. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cmds.h"
#include "opts.h"
#include "vmm/host/filter.h"
#include "vmm/host/identify.h"
#include "vmm/host/lowpass.h"
#include "vmm/host/ofile.h"
#include "vmm/host/io.h"
#include "vmm/host/run.h"
#include "vmm/host/plot.h"
#include "vmm/model.h"
#include "vmm/system.h"

const char vmm_help_filter[] =
    "vmm filter --ship S --params P RUN.csv --out OUT.csv [options]\n"
    "    RUN.csv '-': standard input; --out '-': standard output\n"
    "    EKF + RTS smoother (method sec. 7) over a run with the model P; writes time, the\n"
    "    smoothed x0 y0 psi u v r, u_dot v_dot r_dot (central differences of the smoothed\n"
    "    velocities), the covariance diagonal P_x0 P_y0 P_psi P_u P_v P_r, nis, and the run's\n"
    "    delta thrust rev. Summary (accepted/rejected updates, mean NIS) on stderr, with a hint\n"
    "    when the mean NIS is far from its expected value (the covariances do not fit the data).\n"
    "    --forward-only      write the EKF estimates (no smoothing)\n"
    "    --lag T             streaming fixed-lag smoother for logs of any length: each sample\n"
    "                        is written once T seconds of later samples have been read, smoothed\n"
    "                        over them (RTS over a window of the last T s; the last T s of the\n"
    "                        log as the full smoother); memory independent of the log's length.\n"
    "                        T longer than the run gives the whole-run smoother's output; h is\n"
    "                        the median interval of the first 128 samples unless --h is given.\n"
    "                        Not with --lowpass, --plot or a rudder delay\n"
    "    --lowpass HZ        the low-pass baseline (sec. 12) with cut-off HZ instead of the EKF\n"
    "                        (--ship/--params not needed; P_* columns are NaN)\n"
    "    --covariances wide|refine|wpcc|kvlcc2|FILE  the covariances of a vmm identify preset\n"
    "                        (its later passes: q_u q_v q_r e_pos e_psi), or a --settings FILE\n"
    "    --settings FILE     'name value' lines: q_u q_v q_r e_pos e_psi h gate rk4\n"
    "                        forward_only n_init p0; they override --covariances, and\n"
    "                        command-line options override them\n"
    "    --q-u Q --q-v Q --q-r Q   process variances (default 0.003 0.003 0.0019, wPCC later\n"
    "                        passes); Q = diag(q_u, q_v, q_r pi/180) h\n"
    "    --e-pos M --e-psi DEG     maximum measurement errors (default 0.05 m, 0.5 deg); sigma = e/3\n"
    "    --h S               the h in Q (default: the median sample interval)\n"
    "    --gate CHI2         reject updates whose NIS exceeds CHI2 (e.g. 11.34 = chi2(3) 99 %)\n"
    "    --rk4               RK4 propagation with its exact transition (default: forward Euler)\n"
    "    --n-init N          samples for the initial state (default 5, the method)\n"
    "    --p0 data|method    P0: the initial estimate's own covariance plus Q on the velocities\n"
    "                        (data, default), or the method's diag(s_pos^2, s_pos^2, s_psi^2, Q)\n"
    "    --thrust-from-rev   thrust from the run's rev column through the ship's propeller model\n"
    "                        (default: the run's thrust column)\n"
    "    --plot FILE         also draw measured and smoothed x0 y0 psi with the +-2 sigma band,\n"
    "                        the residuals and NIS (vmm plot filter; FILE .svg or .png)\n"
    "    Options take their value as '--name VALUE' or '--name=VALUE'; -h, --help: this text";

static int model_uses_thrust(const vmm_model *m)
{
    int d;
    for (d = 0; d < 3; d++) {
        size_t k, nt = vmm_model_nterms(m, (vmm_dof)d);
        const vmm_term *t = vmm_model_terms(m, (vmm_dof)d);
        const vmm_real *c = vmm_model_coef_c(m, (vmm_dof)d);
        for (k = 0; k < nt; k++)
            if ((t[k].e.thrust || vmm_monomial_is_rudder(&t[k].e)) && c[k] != 0) return 1; /* slipstream */
    }
    return 0;
}

/* --covariances: a vmm identify preset (its later-pass covariances) or a settings file. */
static int apply_covariances(vmm_filter_settings *s, const char *cov, vmm_err *err)
{
    static const char *const presets[] = {"wide", "refine", "wpcc", "kvlcc2"};
    size_t i;
    for (i = 0; i < sizeof presets / sizeof presets[0]; i++)
        if (!strcmp(cov, presets[i])) {
            vmm_identify_opts o;
            vmm_identify_opts_default(&o);
            if (vmm_identify_opts_ship_preset(&o, cov, err)) return -1;
            s->q_u = o.later.q_u;
            s->q_v = o.later.q_v;
            s->q_r = o.later.q_r;
            s->e_pos = o.later.e_pos;
            s->e_psi = o.later.e_psi;
            return 0;
        }
    return vmm_filter_settings_read(s, cov, err);
}

/* The command's state from the options to the summary. */
typedef struct filter_cli {
    const char *ship_path, *params_path, *run_path, *out_path, *settings_path, *plot_path, *cov;
    double lowpass, lag;
    int thrust_from_rev, forward_only, rk4, p0, have_lowpass, have_lag;
    vmm_filter_settings s;
    vmm_run run, out;
    vmm_err err;
    vmm_ship ship;
    vmm_model model;
    vmm_system sys;
    vmm_filter_result res;
    double *t, *z;
    vmm_controls *c;
} filter_cli;

/* Two passes over the same table: the first finds --settings and --covariances; they are read
 * and the second pass lets the other options override them. The positional arguments in *pos.
 * -1: go on; else the exit status. */
static int parse_table(filter_cli *c, opt_list *pos, int argc, char **argv)
{
    vmm_filter_settings *s = &c->s;
    int pass, rc;
    for (pass = 0; pass < 2; pass++) {
        const opt_spec spec[] = {
            {"--settings", OPT_STR, &c->settings_path, NULL, 0, 0, NULL},
            {"--covariances", OPT_STR, &c->cov, NULL, 0, 0, NULL},
            {"--ship", OPT_STR, &c->ship_path, NULL, 0, 0, NULL},
            {"--params", OPT_STR, &c->params_path, NULL, 0, 0, NULL},
            {"--out", OPT_STR, &c->out_path, NULL, 0, 0, NULL},
            {"--plot", OPT_PICTURE, &c->plot_path, NULL, 0, 0, NULL},
            {"--forward-only", OPT_FLAG, &c->forward_only, NULL, 0, 0, NULL},
            {"--rk4", OPT_FLAG, &c->rk4, NULL, 0, 0, NULL},
            {"--thrust-from-rev", OPT_FLAG, &c->thrust_from_rev, NULL, 0, 0, NULL},
            {"--lowpass", OPT_REAL, &c->lowpass, &c->have_lowpass, -HUGE_VAL, HUGE_VAL, NULL},
            {"--lag", OPT_REAL, &c->lag, &c->have_lag, -HUGE_VAL, HUGE_VAL, NULL},
            {"--q-u", OPT_REAL, &s->q_u, NULL, -HUGE_VAL, HUGE_VAL, NULL},
            {"--q-v", OPT_REAL, &s->q_v, NULL, -HUGE_VAL, HUGE_VAL, NULL},
            {"--q-r", OPT_REAL, &s->q_r, NULL, -HUGE_VAL, HUGE_VAL, NULL},
            {"--e-pos", OPT_REAL, &s->e_pos, NULL, -HUGE_VAL, HUGE_VAL, NULL},
            {"--e-psi", OPT_REAL, &s->e_psi, NULL, -HUGE_VAL, HUGE_VAL, NULL},
            {"--h", OPT_REAL, &s->h, NULL, -HUGE_VAL, HUGE_VAL, NULL},
            {"--gate", OPT_REAL, &s->gate, NULL, -HUGE_VAL, HUGE_VAL, NULL},
            {"--n-init", OPT_INT, &s->n_init, NULL, 1, 1000000, NULL},
            {"--p0", OPT_CHOICE, &c->p0, NULL, 0, 0, "data|method"},
            OPT_END};
        const opt_spec *const tables[] = {spec, NULL};
        if (pass == 1) {
            if (!c->settings_path && !c->cov) break;
            vmm_filter_settings_default(s);
            if (c->cov && apply_covariances(s, c->cov, &c->err)) {
                fprintf(stderr, "vmm filter: --covariances: %s\n", c->err.msg);
                return 1;
            }
            if (c->settings_path && vmm_filter_settings_read(s, c->settings_path, &c->err)) {
                fprintf(stderr, "vmm filter: %s\n", c->err.msg);
                return 1;
            }
        }
        opts_list_free(pos);
        if (opts_list_alloc(pos, "filter", argc)) return 1;
        rc = opts_parse("filter", vmm_help_filter, tables, argc, argv, 1, pos, 0);
        if (rc) return rc == OPTS_HELP ? 0 : 2;
    }
    return -1;
}

/* The options and their checks. -1: go on; else the exit status. */
static int parse_options(filter_cli *c, int argc, char **argv)
{
    opt_list pos = {NULL, 0};
    const char *ins[4];
    int rc = parse_table(c, &pos, argc, argv);
    if (rc >= 0) {
        opts_list_free(&pos);
        return rc;
    }
    if (c->forward_only) c->s.forward_only = 1;
    if (c->rk4) c->s.rk4 = 1;
    if (c->p0 >= 0) c->s.p0 = c->p0 == 1 ? VMM_P0_METHOD : VMM_P0_DATA;
    c->run_path = pos.n > 0 ? pos.v[0] : NULL;
    if (pos.n > 1) {
        opts_usage("filter", "more than one run file: %s", pos.v[1]);
        opts_list_free(&pos);
        return 2;
    }
    opts_list_free(&pos);
    if (!c->run_path) return opts_usage("filter", "no run file given ('-': standard input)");
    if (!c->out_path) return opts_usage("filter", "--out is required");
    if (!c->have_lowpass && (!c->ship_path || !c->params_path))
        return opts_usage("filter", "--ship and --params are required (or --lowpass HZ)");
    if (c->have_lowpass && !(c->lowpass > 0)) return opts_usage("filter", "--lowpass must be > 0");
    if (c->have_lag && !(c->lag >= 0 && isfinite(c->lag)))
        return opts_usage("filter", "--lag must be a finite time >= 0 [s]");
    if (c->have_lag && c->have_lowpass) return opts_usage("filter", "--lag is for the EKF, not --lowpass");
    if (c->have_lag && c->plot_path)
        return opts_usage("filter", "--plot needs the whole run: not with --lag");
    if (vmm_filter_settings_check(&c->s, &c->err)) {
        fprintf(stderr, "vmm filter: %s\n", c->err.msg);
        return 2;
    }
    ins[0] = c->run_path;
    ins[1] = c->ship_path;
    ins[2] = c->params_path;
    ins[3] = c->settings_path;
    if (vmm_check_output_not_input(c->out_path, ins, 4, &c->err)) {
        fprintf(stderr, "vmm filter: %s\n", c->err.msg);
        return 2;
    }
    if (c->plot_path && vmm_ofile_check(c->plot_path, &c->err)) { /* before --out is written */
        fprintf(stderr, "vmm filter: --plot: %s\n", c->err.msg);
        return 1;
    }
    if (vmm_ofile_check(c->out_path, &c->err)) { /* before the run is filtered */
        fprintf(stderr, "vmm filter: %s\n", c->err.msg);
        return 1;
    }
    return -1;
}

/* The ship, the model and their system, with the run's thrust or rev column. -1 with err. */
static int read_model(filter_cli *c)
{
    vmm_status st;
    if (vmm_ship_read(&c->ship, c->ship_path, &c->err)) return -1;
    if (vmm_params_read(&c->model, &c->ship, c->params_path, &c->err)) return -1;
    if (c->thrust_from_rev && !c->ship.has_propeller)
        return vmm_err_set(&c->err,
                           "%s: --thrust-from-rev needs a ship with a propeller model (kt0 kt1 kt2, wake_*)",
                           c->ship_path);
    if (model_uses_thrust(&c->model)) {
        static const char *const rq[] = {"thrust", NULL}, *const rr[] = {"rev", NULL};
        if (vmm_run_require(&c->run, c->run_path, c->thrust_from_rev ? rr : rq, &c->err)) {
            vmm_err_prefix(&c->err, "the model has thrust terms%s",
                           c->thrust_from_rev ? " (--thrust-from-rev)" : "");
            return -1;
        }
        if (vmm_run_require_finite(&c->run, c->run_path, c->thrust_from_rev ? "rev" : "thrust", &c->err))
            return -1;
    }
    st = vmm_system_init(&c->sys, &c->ship, &c->model,
                         c->thrust_from_rev ? VMM_THRUST_FROM_REV : VMM_THRUST_GIVEN);
    if (st != VMM_OK)
        return vmm_err_set(&c->err, "%s with %s: %s", c->params_path, c->ship_path, vmm_status_str(st));
    return 0;
}

/* The run, (EKF) the model, and the filter's arrays t, z, controls. -1 with err. */
static int read_inputs(filter_cli *c)
{
    static const char *const req[] = {"time", "x0", "y0", "psi", "delta", NULL};
    const vmm_run *run = &c->run;
    size_t k, n;
    int ct, cx, cy, cp, cd, cT, cr;
    if (vmm_run_read(&c->run, opts_in_path(c->run_path), &c->err)) return -1;
    if (vmm_run_require(&c->run, c->run_path, req, &c->err)) return -1;
    if (vmm_run_require_finite(&c->run, c->run_path, "time", &c->err)) return -1;
    if (c->lowpass == 0 && read_model(c)) return -1;
    if (vmm_run_require_finite(&c->run, c->run_path, "delta", &c->err)) return -1;
    n = run->n;
    c->t = malloc(n * sizeof *c->t);
    c->z = malloc(n * 3 * sizeof *c->z);
    c->c = malloc(n * sizeof *c->c);
    if (!c->t || !c->z || !c->c) return vmm_err_set(&c->err, "out of memory");
    ct = vmm_run_col(run, "time");
    cx = vmm_run_col(run, "x0");
    cy = vmm_run_col(run, "y0");
    cp = vmm_run_col(run, "psi");
    cd = vmm_run_col(run, "delta");
    cT = vmm_run_col(run, "thrust");
    cr = vmm_run_col(run, "rev");
    for (k = 0; k < n; k++) {
        double *t = c->t;
        t[k] = VMM_RUN_AT(run, k, ct);
        c->z[3 * k] = VMM_RUN_AT(run, k, cx);
        c->z[3 * k + 1] = VMM_RUN_AT(run, k, cy);
        c->z[3 * k + 2] = VMM_RUN_AT(run, k, cp);
        c->c[k].delta = (vmm_real)VMM_RUN_AT(run, k, cd);
        c->c[k].thrust = cT >= 0 && isfinite(VMM_RUN_AT(run, k, cT)) && !c->thrust_from_rev
                             ? (vmm_real)VMM_RUN_AT(run, k, cT)
                             : 0;
        c->c[k].rev = cr >= 0 && isfinite(VMM_RUN_AT(run, k, cr)) ? (vmm_real)VMM_RUN_AT(run, k, cr) : 0;
        if (k && !(t[k] > t[k - 1]))
            return vmm_err_set(&c->err, "%s:%zu: column 'time': %.17g is %s the previous row's %.17g",
                               c->run_path, vmm_run_line(run, k), t[k],
                               t[k] == t[k - 1] ? "a duplicate of" : "before", t[k - 1]);
    }
    return 0;
}

/* The EKF + RTS (or the low-pass), the output run written and plotted. -1 with err. */
static int run_and_write(filter_cli *c)
{
    int fail;
    /* the parameter file's rudder delay: the filter's controls use delta(t - T) */
    if (c->lowpass == 0 &&
        vmm_run_delay_rudder(c->c, &c->run, c->run_path, (double)c->sys.model.rudder_delay, &c->err))
        return -1;
    if (c->lowpass > 0) fail = vmm_lowpass_run(&c->res, c->t, c->z, c->run.n, c->lowpass, &c->err);
    else fail = vmm_filter_run(&c->res, c->t, c->z, c->c, c->run.n, vmm_system_f, &c->sys, &c->s, &c->err);
    if (fail) {
        /* map "sample k" of the pipeline to the file line */
        vmm_err_prefix_run(&c->err, c->run_path, &c->run);
        return -1;
    }
    if (vmm_filter_output(&c->out, &c->res, &c->run, &c->err)) return -1;
    if (vmm_run_write(&c->out, c->out_path, &c->err)) return -1;
    if (c->plot_path &&
        vmm_plot_filter_result(&c->run, c->run_path, &c->out, c->out_path, c->plot_path, NULL, &c->err))
        return -1;
    return 0;
}

/* ---- --lag: the log read, filtered and written in chunks ---- */

/* The run file read in chunks of whole lines: each chunk is parsed by the run reader
 * (vmm_run_parse, the same rules) with the header line put in front of it, and its rows get
 * their lines in the file; errors of the reader are mapped back to those lines. */
#define CHUNK_BYTES (1u << 20)

typedef struct chunk_reader {
    FILE *f;
    const char *path;
    char *buf;       /* the header line, then the chunk's lines */
    size_t hdr_len;  /* bytes of the header line in buf (0 before the first chunk) */
    size_t hdr_line; /* its line in the file */
    size_t len;      /* bytes in buf */
    size_t line0;    /* line in the file of the chunk's first line */
    char *carry;     /* a partial last line read ahead */
    size_t ncarry;
    int eof;
} chunk_reader;

/* 1 when text[0..n) has a line that is neither blank nor a comment. */
static int has_data_line(const char *p, size_t n)
{
    const char *end = p + n;
    int in_comment = 0;
    for (; p < end; p++) {
        if (*p == '\n') in_comment = 0;
        else if (*p == '#') in_comment = 1;
        else if (!in_comment && *p != ' ' && *p != '\t' && *p != '\r' && *p != '\v' && *p != '\f') return 1;
    }
    return 0;
}

/* Rewrites "PATH:L" and "(line L)" of a reader message on chunk text (the header at local line
 * 1, the chunk's lines from local line 2) to the lines of the file. */
static void map_lines(vmm_err *err, const chunk_reader *r)
{
    char out[sizeof err->msg];
    const char *p = err->msg;
    size_t o = 0, pl = strlen(r->path);
    while (*p && o + 32 < sizeof out) {
        size_t skip = 0;
        if (p == err->msg && !strncmp(p, r->path, pl) && p[pl] == ':') skip = pl + 1;
        else if (!strncmp(p, "(line ", 6)) skip = 6;
        if (skip && p[skip] >= '0' && p[skip] <= '9') {
            char *e;
            unsigned long long L = strtoull(p + skip, &e, 10);
            size_t real = L <= 1 ? r->hdr_line : r->line0 + (size_t)L - 2;
            memcpy(out + o, p, skip);
            o += skip;
            o += (size_t)snprintf(out + o, sizeof out - o, "%zu", real);
            p = e;
            continue;
        }
        out[o++] = *p++;
    }
    out[o] = 0;
    snprintf(err->msg, sizeof err->msg, "%s", out);
}

/* The next chunk parsed into *run (rows with their file lines): 1 when a chunk was read, 0 at
 * the end of the file, -1 with err. The first chunk is the file's beginning as it is (header,
 * byte order mark); the header line is kept for the later ones. */
static int chunk_next(chunk_reader *r, vmm_run *run, vmm_err *err)
{
    for (;;) {
        size_t start = r->hdr_len, i, nl = 0, cut;
        char *last;
        vmm_run_free(run);
        if (r->eof && !r->ncarry) return 0;
        r->len = start;
        memcpy(r->buf + start, r->carry, r->ncarry);
        r->len += r->ncarry;
        r->ncarry = 0;
        if (!r->eof) {
            size_t got = fread(r->buf + r->len, 1, CHUNK_BYTES, r->f);
            if (ferror(r->f)) return vmm_err_set(err, "%s: read error", r->path);
            r->len += got;
            if (got < CHUNK_BYTES) r->eof = 1;
        }
        if (r->len == start) return 0;
        /* the chunk ends after its last newline; the rest waits for the next read */
        last = NULL;
        if (!r->eof)
            for (i = r->len; i-- > start;)
                if (r->buf[i] == '\n') {
                    last = r->buf + i;
                    break;
                }
        cut = last ? (size_t)(last - r->buf) + 1 : r->len;
        if (!r->eof && !last && r->len - start >= CHUNK_BYTES)
            return vmm_err_set(err, "%s:%zu: line longer than %u bytes", r->path, r->line0, CHUNK_BYTES);
        r->ncarry = r->len - cut;
        memcpy(r->carry, r->buf + cut, r->ncarry);
        for (i = start; i < cut; i++) nl += r->buf[i] == '\n';
        if (r->hdr_len == 0) {
            /* the first chunk, as the file begins: parsed as it is, then its header line (the
               first that is not blank or a comment, without its comment) kept for the others */
            const char *bb = r->buf;
            size_t p = 0, line = 1;
            if (vmm_run_parse(run, bb, cut, r->path, err)) return -1;
            if (cut >= 3 && !memcmp(bb, "\xEF\xBB\xBF", 3)) p = 3;
            for (;;) {
                const char *le = memchr(bb + p, '\n', cut - p), *ce;
                size_t e = le ? (size_t)(le - bb) : cut, hl;
                ce = memchr(bb + p, '#', e - p);
                hl = (ce ? (size_t)(ce - bb) : e) - p;
                if (has_data_line(bb + p, hl)) {
                    memmove(r->buf, bb + p, hl);
                    r->buf[hl] = '\n';
                    r->hdr_len = hl + 1;
                    r->hdr_line = line;
                    break;
                }
                p = e + 1;
                line++;
            }
            r->line0 = 1 + nl;
            return 1;
        }
        if (!has_data_line(r->buf + start, cut - start)) {
            r->line0 += nl;
            continue;
        }
        if (vmm_run_parse(run, r->buf, cut, r->path, err)) {
            map_lines(err, r);
            return -1;
        }
        for (i = 0; i < run->n; i++) run->lines[i] = r->line0 + run->lines[i] - 2;
        r->line0 += nl;
        return 1;
    }
}

/* The output file of the stream: the columns of vmm_filter_output, written as vmm_run_write
 * writes them. */
typedef struct stream_writer {
    vmm_ofile o;
    const char *path;
    int pass[3]; /* delta thrust rev present in the input */
} stream_writer;

static int write_row(void *user, const vmm_filter_out *s, vmm_err *err)
{
    stream_writer *w = user;
    double row[17 + 3];
    size_t j, n = 0;
    row[n++] = s->t;
    for (j = 0; j < VMM_NX; j++) row[n++] = (double)s->x[j];
    for (j = 0; j < VMM_NV; j++) row[n++] = s->acc[j];
    for (j = 0; j < VMM_NX; j++) row[n++] = (double)s->Pdiag[j];
    row[n++] = s->nis;
    for (j = 0; j < 3; j++)
        if (w->pass[j]) row[n++] = s->extra[j];
    for (j = 0; j < n; j++) {
        if (isinf(row[j]))
            return vmm_err_set(err, "%s: sample %zu: infinite value cannot be written", w->path, s->k);
        if (j) fputc(',', w->o.f);
        if (isnan(row[j])) fputs("nan", w->o.f);
        else fprintf(w->o.f, "%.17g", row[j]);
    }
    fputc('\n', w->o.f);
    if (ferror(w->o.f)) return vmm_err_set(err, "%s: write error", w->path);
    return 0;
}

/* The checks vmm filter makes of the whole run, on one chunk (its rows carry their file
 * lines). */
static int check_chunk(filter_cli *c, int uses_thrust)
{
    static const char *const req[] = {"time", "x0", "y0", "psi", "delta", NULL};
    if (vmm_run_require(&c->run, c->run_path, req, &c->err)) return -1;
    if (vmm_run_require_finite(&c->run, c->run_path, "time", &c->err)) return -1;
    if (vmm_run_require_finite(&c->run, c->run_path, "delta", &c->err)) return -1;
    if (uses_thrust &&
        vmm_run_require_finite(&c->run, c->run_path, c->thrust_from_rev ? "rev" : "thrust", &c->err))
        return -1;
    return 0;
}

/* The file lines of the recent samples (sample number -> line), for the errors of the stream
 * about an older sample than the one pushed (the start's buffered samples, the smoother's window):
 * every sample within the last 2 lag + 1 s and at least the last VMM_FILTER_STREAM_START + 1. */
typedef struct line_log {
    size_t *line;
    double *t;
    size_t k0, n, cap; /* line[i] is sample k0 + i */
} line_log;

static int line_log_add(line_log *l, size_t k, double t, size_t line, double keep_s)
{
    if (l->n == l->cap) {
        size_t drop = 0;
        while (drop < l->n && l->n - drop > VMM_FILTER_STREAM_START + 1 && t - l->t[drop] > keep_s) drop++;
        if (drop) {
            memmove(l->line, l->line + drop, (l->n - drop) * sizeof *l->line);
            memmove(l->t, l->t + drop, (l->n - drop) * sizeof *l->t);
            l->k0 += drop;
            l->n -= drop;
        }
        if (l->n == l->cap) {
            size_t cap = l->cap ? 2 * l->cap : 1024;
            size_t *nl = realloc(l->line, cap * sizeof *nl);
            double *nt;
            if (!nl) return -1;
            l->line = nl;
            nt = realloc(l->t, cap * sizeof *nt);
            if (!nt) return -1;
            l->t = nt;
            l->cap = cap;
        }
    }
    if (l->n == 0) l->k0 = k;
    l->line[l->n] = line;
    l->t[l->n++] = t;
    return 0;
}

/* The line of sample k, 0 when it is no longer (or not) logged. */
static size_t line_log_find(const line_log *l, long k)
{
    if (k < 0 || (size_t)k < l->k0 || (size_t)k - l->k0 >= l->n) return 0;
    return l->line[(size_t)k - l->k0];
}

/* An error of the stream: prefixed with the file and the line of its sample, as the whole-run
 * filter names them (vmm_err_prefix_run), or the file only when the sample is unknown. */
static void stream_err_prefix(vmm_err *err, const char *path, const line_log *l)
{
    size_t line = line_log_find(l, err->sample);
    if (line) vmm_err_prefix(err, "%s:%zu", path, line);
    else vmm_err_prefix(err, "%s", path);
}

/* --lag: the run read in chunks, each row pushed into the streaming filter, its output
 * written as it comes. -1 with err. */
static int run_streaming(filter_cli *c)
{
    static const char *const names[] = {"time",  "x0",    "y0",    "psi",   "u",    "v",
                                        "r",     "u_dot", "v_dot", "r_dot", "P_x0", "P_y0",
                                        "P_psi", "P_u",   "P_v",   "P_r",   "nis"};
    static const char *const pass[] = {"delta", "thrust", "rev"};
    chunk_reader r;
    stream_writer w;
    line_log ll;
    vmm_filter_stream *fs = NULL;
    int rc = -1, got, uses_thrust = 0, open = 0, col[3], cx, cy, cp, cd, cT, cr;
    double tprev = 0;
    size_t nrows = 0, j, k, prev_line = 0;

    memset(&r, 0, sizeof r);
    memset(&w, 0, sizeof w);
    memset(&ll, 0, sizeof ll);
    r.path = c->run_path;
    r.buf = malloc(3 * (size_t)CHUNK_BYTES + 16);
    r.carry = malloc((size_t)CHUNK_BYTES + 16);
    if (!r.buf || !r.carry) {
        vmm_err_set(&c->err, "out of memory");
        goto out;
    }
    r.f = fopen(opts_in_path(c->run_path), "rb");
    if (!r.f) {
        vmm_err_set(&c->err, "%s: cannot open: %s", c->run_path, strerror(errno));
        goto out;
    }
    got = chunk_next(&r, &c->run, &c->err);
    if (got <= 0) {
        if (got == 0)
            vmm_err_set(&c->err, "%s:1: empty run file (no header row of column names)", c->run_path);
        goto out;
    }
    if (vmm_run_require(&c->run, c->run_path, (const char *const[]){"time", "x0", "y0", "psi", "delta", NULL},
                        &c->err) ||
        read_model(c))
        goto out;
    uses_thrust = model_uses_thrust(&c->model);
    if (c->sys.model.rudder_delay != 0) {
        vmm_err_set(&c->err, "%s: the model's rudder_delay %g s: --lag does not delay the rudder yet",
                    c->params_path, (double)c->sys.model.rudder_delay);
        goto out;
    }
    fs = vmm_filter_stream_new(&c->s, c->lag, vmm_system_f, &c->sys, write_row, &w, &c->err);
    if (!fs) goto out;
    w.path = c->out_path;
    if (vmm_ofile_open(&w.o, c->out_path, &c->err)) goto out;
    open = 1;
    for (j = 0; j < sizeof names / sizeof names[0]; j++) fprintf(w.o.f, "%s%s", j ? "," : "", names[j]);
    for (j = 0; j < 3; j++) {
        col[j] = vmm_run_col(&c->run, pass[j]);
        w.pass[j] = col[j] >= 0;
        if (w.pass[j]) fprintf(w.o.f, ",%s", pass[j]);
    }
    fputc('\n', w.o.f);
    cx = vmm_run_col(&c->run, "x0");
    cy = vmm_run_col(&c->run, "y0");
    cp = vmm_run_col(&c->run, "psi");
    cd = vmm_run_col(&c->run, "delta");
    cT = vmm_run_col(&c->run, "thrust");
    cr = vmm_run_col(&c->run, "rev");
    do {
        const vmm_run *run = &c->run;
        const int ct = vmm_run_col(run, "time");
        if (check_chunk(c, uses_thrust)) goto out;
        for (k = 0; k < run->n; k++, nrows++) {
            double z[3], x[3], t = VMM_RUN_AT(run, k, ct);
            vmm_controls u;
            if (nrows && !(t > tprev)) {
                vmm_err_set(&c->err, "%s:%zu: column 'time': %.17g is %s the previous row's %.17g (line %zu)",
                            c->run_path, vmm_run_line(run, k), t, t == tprev ? "a duplicate of" : "before",
                            tprev, prev_line);
                goto out;
            }
            z[0] = VMM_RUN_AT(run, k, cx);
            z[1] = VMM_RUN_AT(run, k, cy);
            z[2] = VMM_RUN_AT(run, k, cp);
            u.delta = (vmm_real)VMM_RUN_AT(run, k, cd);
            u.thrust = cT >= 0 && isfinite(VMM_RUN_AT(run, k, cT)) && !c->thrust_from_rev
                           ? (vmm_real)VMM_RUN_AT(run, k, cT)
                           : 0;
            u.rev = cr >= 0 && isfinite(VMM_RUN_AT(run, k, cr)) ? (vmm_real)VMM_RUN_AT(run, k, cr) : 0;
            for (j = 0; j < 3; j++) x[j] = col[j] >= 0 ? VMM_RUN_AT(run, k, col[j]) : NAN;
            if (line_log_add(&ll, nrows, t, vmm_run_line(run, k), 2 * c->lag + 1)) {
                vmm_err_set(&c->err, "out of memory");
                goto out;
            }
            if (vmm_filter_stream_push(fs, t, z, &u, x, &c->err)) {
                /* the failing sample is this row (a forward step) or an older one (a buffered
                   sample of the start, the smoother's window): its line from the log */
                stream_err_prefix(&c->err, c->run_path, &ll);
                goto out;
            }
            tprev = t;
            prev_line = vmm_run_line(run, k);
        }
        got = chunk_next(&r, &c->run, &c->err);
        if (got < 0) goto out;
    } while (got > 0);
    if (vmm_filter_stream_end(fs, &c->err)) {
        stream_err_prefix(&c->err, c->run_path, &ll);
        goto out;
    }
    vmm_filter_stream_summary(&c->res, fs);
    open = 0;
    if (vmm_ofile_commit(&w.o, &c->err)) goto out;
    rc = 0;
out:
    if (open) vmm_ofile_discard(&w.o);
    if (r.f) fclose(r.f);
    free(r.buf);
    free(r.carry);
    free(ll.line);
    free(ll.t);
    vmm_filter_stream_free(fs);
    return rc;
}

/* The summary on stderr, with a hint when the mean NIS is far from its expected value. */
static void print_summary(const filter_cli *c)
{
    const vmm_filter_result *res = &c->res;
    if (c->lowpass > 0)
        fprintf(stderr, "vmm filter: %zu samples, low-pass %g Hz forward-backward\n", c->run.n, c->lowpass);
    else
        fprintf(stderr,
                "vmm filter: %zu samples, %s%s, h %g s: accepted %lu, rejected %lu, predict-only %lu, "
                "mean NIS %.3f (expected %.2f)\n",
                res->n,
                c->s.forward_only ? "EKF"
                : c->have_lag     ? "EKF + fixed-lag RTS"
                                  : "EKF + RTS",
                c->s.rk4 ? " (RK4)" : "", res->h, res->n_accepted, res->n_rejected, res->n_predict_only,
                res->nis_mean, res->rows_mean);
    /* the NIS of a filter whose covariances fit the data averages the measurement count */
    if (c->lowpass == 0 && res->rows_mean > 0 &&
        (res->nis_mean > 2 * res->rows_mean || res->nis_mean < 0.5 * res->rows_mean))
        fprintf(stderr,
                "vmm filter: hint: the mean NIS %.3g is far from its expected %.2f: the covariances do "
                "not fit this run (%s); try --covariances wide, kvlcc2 or a settings file, or --e-pos, "
                "--e-psi, --q-u, "
                "--q-v, --q-r\n",
                res->nis_mean, res->rows_mean,
                res->nis_mean > res->rows_mean
                    ? "the errors are larger than assumed: raise e_pos, e_psi or q"
                    : "the errors are smaller than assumed: lower e_pos, e_psi or q");
}

int vmm_cmd_filter(int argc, char **argv)
{
    filter_cli *c = calloc(1, sizeof *c);
    int rc;
    if (!c) {
        fprintf(stderr, "vmm filter: out of memory\n");
        return 1;
    }
    c->p0 = -1;
    vmm_filter_settings_default(&c->s);
    vmm_run_init(&c->run);
    vmm_run_init(&c->out);
    vmm_filter_result_init(&c->res);
    rc = parse_options(c, argc, argv);
    if (rc < 0) {
        if (c->have_lag ? run_streaming(c) : (read_inputs(c) || run_and_write(c))) {
            fprintf(stderr, "vmm filter: %s\n", c->err.msg);
            rc = 1;
        } else {
            print_summary(c);
            rc = 0;
        }
    }
    free(c->t);
    free(c->z);
    free(c->c);
    vmm_filter_result_free(&c->res);
    vmm_run_free(&c->run);
    vmm_run_free(&c->out);
    free(c);
    return rc;
}
