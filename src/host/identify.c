/* src/host/identify.c -- the identification procedure of method.md sec. 9 (vmm/host/identify.h). */
#include "vmm/host/identify.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "vmm/host/clock.h"
#include "vmm/host/io.h"
#include "vmm/host/captive.h"
#include "vmm/host/montecarlo.h"

static void set_pass(vmm_filter_settings *s, double qu, double qv, double qr, double ep, double eps)
{
    s->q_u = qu;
    s->q_v = qv;
    s->q_r = qr;
    s->e_pos = ep;
    s->e_psi = eps;
}

void vmm_identify_opts_default(vmm_identify_opts *o)
{
    memset(o, 0, sizeof *o);
    o->kind = VMM_MAVMM;
    o->filter_kind = VMM_AVMM;
    o->passes = 2;
    o->initial = NULL;
    o->xudot_sign = VMM_XUDOT_PUBLISHED;
    o->thrust_source = VMM_THRUST_GIVEN;
    vmm_filter_settings_default(&o->first);
    vmm_filter_settings_default(&o->later);
    /* "wide" (see vmm_identify_opts_ship_preset) */
    set_pass(&o->first, 0.3, 0.3, 1.9, 0.05, 0.5);
    set_pass(&o->later, 0.3, 0.3, 1.9, 0.05, 0.5);
    /* The method's P0 takes the velocity variances from Q (~1e-5), far below the error of the
       five-sample finite-difference initial velocity on noisy positions (~0.1 m/s): the filter
       then trusts a wrong start for many seconds. P0 consistent with that error instead. */
    o->first.p0 = VMM_P0_DATA;
    o->later.p0 = VMM_P0_DATA;
    /* and the initial velocity from 0.5 s of samples (method: 5 samples) at 100 Hz */
    o->first.n_init = 50;
    o->later.n_init = 50;
    o->rank_tol = 0;
    o->trim = 1.0;
    o->acc_span = 0.1;
    o->rudder_delay = 0;
    o->progress = 0;
    o->output_error = 0;
    o->oem_max_iter = 40;
    o->oem_prior_weight = 0; /* 1 biases the synthetic wPCC refinement towards the regression (docs/oem.md) */
    o->oem_segment = 0;
    o->oem_captive = 1;
    o->oem_free_masses = 0;
    o->oem_threads = 0;
    o->oem_stability_min = NAN;
    o->oem_stability_sigma = 1e-8;
    o->oem_step = 0.05;
    o->oem_psi_weight = 1;
    o->oem_r_weight = 0;
    o->oem_run_weight = VMM_OEM_RUN_WEIGHT_SAMPLES;
    o->oem_captive_weight = NAN;
    o->run_weight = VMM_OEM_RUN_WEIGHT_SAMPLES;
    o->run_weights = NULL;
}

/* field in lo..hi (NaN and the infinities outside); -1 with err naming it. */
static int check_real(const char *field, double v, double lo, double hi, const char *unit, vmm_err *err)
{
    char b[32];
    if (v >= lo && v <= hi) return 0;
    return vmm_err_set(err, "field '%s': %s: must be a number %g..%g%s", field, vmm_shortest_g(b, v), lo, hi,
                       unit);
}

/* field one of lo..hi (an enumeration, a flag, a count; what NULL: "lo..hi"). */
static int check_int(const char *field, long v, long lo, long hi, const char *what, vmm_err *err)
{
    if (v >= lo && v <= hi) return 0;
    if (!what) return vmm_err_set(err, "field '%s': %ld: must be a whole number %ld..%ld", field, v, lo, hi);
    return vmm_err_set(err, "field '%s': %ld: must be %s", field, v, what);
}

/* One pass's filter settings (vmm_filter_settings_check and p0), the field named pass.name. */
static int check_pass(const char *pass, const vmm_filter_settings *s, vmm_err *err)
{
    vmm_err e = VMM_ERR_INIT;
    if (vmm_filter_settings_check(s, &e)) {
        if (!strncmp(e.msg, "field '", 7)) return vmm_err_set(err, "field '%s.%s", pass, e.msg + 7);
        return vmm_err_set(err, "%s filter settings: %s", pass, e.msg);
    }
    if (s->p0 != VMM_P0_METHOD && s->p0 != VMM_P0_DATA)
        return vmm_err_set(err, "field '%s.p0': %d: must be 0 (method) or 1 (data)", pass, (int)s->p0);
    return 0;
}

int vmm_identify_opts_check(const vmm_identify_opts *o, vmm_err *err)
{
    char b[32];
    if (!o) return vmm_err_set(err, "identify options: NULL");
    if (check_int("kind", (long)o->kind, VMM_LVMM, VMM_CUSTOM, "0..3 (lvmm, avmm, mavmm, custom)", err) ||
        check_int("filter_kind", (long)o->filter_kind, VMM_LVMM, VMM_CUSTOM,
                  "0..3 (lvmm, avmm, mavmm, custom)", err))
        return -1;
    if (o->kind == VMM_CUSTOM && !o->free_terms)
        return vmm_err_set(err, "field 'free_terms': kind custom needs the custom model's terms");
    if (o->filter_kind == VMM_CUSTOM && o->kind != VMM_CUSTOM)
        return vmm_err_set(err, "field 'filter_kind': custom needs kind custom (its terms are the filter's)");
    if (check_int("passes", o->passes, 1, VMM_IDENTIFY_PASSES_MAX, NULL, err) ||
        check_int("xudot_sign", (long)o->xudot_sign, 0, 1, "0 (published) or 1 (physical)", err) ||
        check_int("thrust_source", (long)o->thrust_source, 0, 1, "0 (given) or 1 (from rev)", err) ||
        check_pass("first", &o->first, err) || check_pass("later", &o->later, err))
        return -1;
    if (!isfinite(o->rank_tol))
        return vmm_err_set(err, "field 'rank_tol': %s: must be finite (<= 0: the default)",
                           vmm_shortest_g(b, o->rank_tol));
    if (check_real("trim", o->trim, 0, VMM_IDENTIFY_TRIM_MAX, " [s]", err) ||
        check_real("acc_span", o->acc_span, 0, VMM_IDENTIFY_ACC_SPAN_MAX, " [s] (0: adjacent samples)",
                   err) ||
        check_real("rudder_delay", o->rudder_delay, 0, VMM_IDENTIFY_RUDDER_DELAY_MAX, " [s]", err) ||
        check_int("progress", o->progress, 0, 1, "0 or 1", err) ||
        check_int("drop_collinear", o->drop_collinear, 0, 1, "0 or 1", err) ||
        check_int("output_error", o->output_error, 0, 1, "0 or 1", err) ||
        check_int("oem_max_iter", o->oem_max_iter, 1, VMM_IDENTIFY_OEM_ITER_MAX, NULL, err))
        return -1;
    if (!isfinite(o->captive_weight) || o->captive_weight > 0)
        if (check_real("captive_weight", o->captive_weight, VMM_IDENTIFY_CAPTIVE_WEIGHT_MIN,
                       VMM_IDENTIFY_CAPTIVE_WEIGHT_MAX, " (<= 0: from the residual variances)", err))
            return -1;
    if (check_int("captive_thrust", o->captive_thrust, VMM_CAPTIVE_THRUST_AUTO, VMM_CAPTIVE_THRUST_MEASURED,
                  "0 (auto), 1 (model) or 2 (measured)", err) ||
        check_real("oem_prior_weight", o->oem_prior_weight, 0, VMM_IDENTIFY_OEM_PRIOR_WEIGHT_MAX, "", err) ||
        check_real("oem_segment", o->oem_segment, 0, VMM_IDENTIFY_OEM_SEGMENT_MAX, " [s]", err))
        return -1;
    if (o->oem_segment > 0 && o->oem_segment < VMM_IDENTIFY_OEM_SEGMENT_MIN)
        return vmm_err_set(err,
                           "field 'oem_segment': output-error refinement: segment %g s: 0 (whole runs) or "
                           "at least %g s",
                           o->oem_segment, VMM_IDENTIFY_OEM_SEGMENT_MIN);
    if (check_int("oem_captive", o->oem_captive, 0, 1, "0 or 1", err)) return -1;
    if (o->oem_free_masses >> (VMM_N_ADDED_MASS + 1))
        return vmm_err_set(err,
                           "field 'oem_free_masses': 0x%x: bits of the %d added masses and "
                           "VMM_OEM_TIE_YRDOT_NVDOT only",
                           o->oem_free_masses, VMM_N_ADDED_MASS);
    if ((o->oem_free_masses & VMM_OEM_TIE_YRDOT_NVDOT) && (~o->oem_free_masses & VMM_OEM_MASSES_YRDOT_NVDOT))
        return vmm_err_set(err, "field 'oem_free_masses': 0x%x: the tie Yrdot=Nvdot without both masses",
                           o->oem_free_masses);
    if (o->oem_threads > VMM_IDENTIFY_THREADS_MAX)
        return vmm_err_set(err, "field 'oem_threads': %d: at most %d (<= 0: the online processors)",
                           o->oem_threads, VMM_IDENTIFY_THREADS_MAX);
    if (!isnan(o->oem_stability_min) && !(fabs(o->oem_stability_min) < VMM_IDENTIFY_OEM_STABILITY_ABS))
        return vmm_err_set(err, "field 'oem_stability_min': %s: must be a number -%g < C < %g (NaN: none)",
                           vmm_shortest_g(b, o->oem_stability_min), VMM_IDENTIFY_OEM_STABILITY_ABS,
                           VMM_IDENTIFY_OEM_STABILITY_ABS);
    if (check_real("oem_stability_sigma", o->oem_stability_sigma, VMM_IDENTIFY_OEM_STABILITY_SIGMA_MIN,
                   VMM_IDENTIFY_OEM_STABILITY_SIGMA_MAX, "", err) ||
        check_real("oem_step", o->oem_step, 0, VMM_IDENTIFY_OEM_STEP_MAX, " [s] (0: every sample)", err) ||
        check_real("oem_psi_weight", o->oem_psi_weight, VMM_IDENTIFY_OEM_PSI_WEIGHT_MIN,
                   VMM_IDENTIFY_OEM_PSI_WEIGHT_MAX, "", err) ||
        check_real("oem_r_weight", o->oem_r_weight, 0, VMM_IDENTIFY_OEM_R_WEIGHT_MAX, "", err) ||
        check_int("oem_run_weight", o->oem_run_weight, VMM_OEM_RUN_WEIGHT_SAMPLES, VMM_OEM_RUN_WEIGHT_EQUAL,
                  "0 (samples) or 1 (equal)", err))
        return -1;
    if (!isnan(o->oem_captive_weight) &&
        check_real("oem_captive_weight", o->oem_captive_weight, VMM_IDENTIFY_OEM_CAPTIVE_WEIGHT_MIN,
                   VMM_IDENTIFY_OEM_CAPTIVE_WEIGHT_MAX, " (NaN: the regression's)", err))
        return -1;
    return check_int("run_weight", o->run_weight, VMM_OEM_RUN_WEIGHT_SAMPLES, VMM_OEM_RUN_WEIGHT_EQUAL,
                     "0 (samples) or 1 (equal)", err);
}

int vmm_identify_opts_ship_preset(vmm_identify_opts *o, const char *name, vmm_err *err)
{
    if (!strcmp(name, "wide")) {
        /* The tables' small process noise makes the smoother follow the poor pass-1 model and
           biases the later passes; 100x the wPCC first-pass q_u, q_v, q_r let the positions
           decide (measurements: docs/research-notes.md, "wide"). */
        set_pass(&o->first, 0.3, 0.3, 1.9, 0.05, 0.5);
        set_pass(&o->later, 0.3, 0.3, 1.9, 0.05, 0.5);
    } else if (!strcmp(name, "refine")) {
        /* Pass 1 as "wide" (the semi-empirical LVMM is poor, the positions must decide); later
           passes the wPCC table's q_u = q_v = 0.003 and its first-pass q_r = 0.019, so that the
           identified model, not the noise, shapes the smoothed accelerations. For many passes
           with the target model as the filter model (--filter-model mavmm --passes 8).
           Measurements: docs/research-notes.md, "refine". */
        set_pass(&o->first, 0.3, 0.3, 1.9, 0.05, 0.5);
        set_pass(&o->later, 0.003, 0.003, 0.019, 0.05, 0.5);
    } else if (!strcmp(name, "wpcc")) {
        set_pass(&o->first, 0.003, 0.003, 0.019, 0.05, 0.5);
        set_pass(&o->later, 0.003, 0.003, 0.0019, 0.05, 0.5);
    } else if (!strcmp(name, "kvlcc2")) {
        set_pass(&o->first, 0.03, 0.03, 0.19, 0.1, 1.0);
        set_pass(&o->later, 0.003, 0.003, 0.0019, 0.1, 1.0);
    } else {
        return vmm_err_set(err, "covariance preset '%s': expected wide, refine, wpcc or kvlcc2", name);
    }
    return 0;
}

void vmm_identify_result_init(vmm_identify_result *r)
{
    memset(r, 0, sizeof *r);
}

void vmm_smoothed_run_free(vmm_smoothed_run *d)
{
    if (!d) return;
    free(d->t);
    free(d->x);
    free(d->acc);
    free(d->c);
    memset(d, 0, sizeof *d);
}

void vmm_identify_result_free(vmm_identify_result *r)
{
    size_t i;
    if (!r) return;
    vmm_oem_result_free(&r->oem);
    free(r->oem_rmse_start);
    free(r->oem_rmse);
    r->oem_rmse_start = r->oem_rmse = NULL;
    free(r->run_w);
    r->run_w = NULL;
    if (r->data)
        for (i = 0; i < r->nruns; i++) vmm_smoothed_run_free(&r->data[i]);
    free(r->data);
    r->data = NULL;
    r->nruns = 0;
}

/* The longest run whose predictions the filter keeps for the smoother (keep_pred: 504 B per
 * sample, 128 MiB at most); a longer run's are recomputed, with the same bits. */
#define KEEP_PRED_MAX ((size_t)128 * 1024 * 1024 / 504)

/* vmm_smoothed_run_filter with the run's median sample interval given (h_median > 0: as the
 * filter would find it, used when the settings leave h to the median) and returned (*h_out, the
 * interval the filter used; may be NULL): a later pass over the same run does not sort its
 * intervals again. */
static int smoothed_run_filter_h(vmm_smoothed_run *data, const vmm_run *run, const char *name,
                                 const vmm_system *sys, const vmm_filter_settings *s, double trim,
                                 double acc_span, int need_thrust, double h_median, double *h_out,
                                 vmm_err *err);

int vmm_smoothed_run_filter(vmm_smoothed_run *data, const vmm_run *run, const char *name,
                            const vmm_system *sys, const vmm_filter_settings *s, double trim, double acc_span,
                            int need_thrust, vmm_err *err)
{
    return smoothed_run_filter_h(data, run, name, sys, s, trim, acc_span, need_thrust, 0, NULL, err);
}

static int smoothed_run_filter_h(vmm_smoothed_run *data, const vmm_run *run, const char *name,
                                 const vmm_system *sys, const vmm_filter_settings *s, double trim,
                                 double acc_span, int need_thrust, double h_median, double *h_out,
                                 vmm_err *err)
{
    size_t i0, i1;
    static const char *const req[] = {"time", "x0", "y0", "psi", "delta", NULL};
    int jt, jx, jy, jp;
    size_t n, i;
    double *z = NULL;
    vmm_filter_result fr;
    vmm_filter_settings fs;
    int need = need_thrust || vmm_model_uses_thrust(&sys->model);
    memset(data, 0, sizeof *data);
    data->name = name;
    if (vmm_run_require(run, name, req, err)) return -1;
    n = run->n;
    if (n < 3) return vmm_err_set(err, "%s: %zu samples; at least 3 needed", name, n);
    jt = vmm_run_col(run, "time");
    jx = vmm_run_col(run, "x0");
    jy = vmm_run_col(run, "y0");
    jp = vmm_run_col(run, "psi");
    data->n = n;
    data->t = malloc(n * sizeof *data->t);
    data->x = NULL; /* the filter's (below) */
    data->acc = malloc(n * VMM_NV * sizeof *data->acc);
    data->c = malloc(n * sizeof *data->c);
    z = malloc(n * 3 * sizeof *z);
    if (!data->t || !data->acc || !data->c || !z) {
        free(z);
        vmm_smoothed_run_free(data);
        return vmm_err_set(err, "%s: out of memory", name);
    }
    for (i = 0; i < n; i++) {
        data->t[i] = VMM_RUN_AT(run, i, jt);
        z[i * 3 + 0] = VMM_RUN_AT(run, i, jx);
        z[i * 3 + 1] = VMM_RUN_AT(run, i, jy);
        z[i * 3 + 2] = VMM_RUN_AT(run, i, jp);
    }
    if (vmm_run_controls(data->c, run, name, need, sys->thrust_source, err) ||
        vmm_run_delay_rudder(data->c, run, name, (double)sys->model.rudder_delay, err)) {
        free(z);
        vmm_smoothed_run_free(data);
        return -1;
    }
    /* the predictions kept for the smoother (not recomputed: the same bits, 504 B per sample of
       this run while it is smoothed; recomputed for a run too long for that), the accelerations
       over acc_span at once */
    fs = *s;
    fs.keep_pred = n <= KEEP_PRED_MAX;
    fs.acc_span = acc_span > 0 ? acc_span : 0;
    if (!(fs.h > 0) && h_median > 0) fs.h = h_median; /* the same value vmm_filter_run would find */
    vmm_filter_result_init(&fr);
    if (vmm_filter_run(&fr, data->t, z, data->c, n, vmm_system_f, sys, &fs, err)) {
        free(z);
        vmm_filter_result_free(&fr);
        vmm_smoothed_run_free(data);
        return vmm_err_prefix_run(err, name, run);
    }
    if (h_out) *h_out = fr.h;
    free(z);
    data->name = name;
    /* the samples more than trim seconds from both ends */
    for (i0 = 0; i0 < n && data->t[i0] < data->t[0] + trim; i0++) {}
    for (i1 = n; i1 > i0 && data->t[i1 - 1] > data->t[n - 1] - trim; i1--) {}
    if (i1 < i0 + 3) {
        vmm_filter_result_free(&fr);
        vmm_smoothed_run_free(data);
        return vmm_err_set(err, "%s: fewer than 3 samples left after trimming %g s at both ends", name, trim);
    }
    /* the trimmed samples; the smoothed states are the filter's array, moved to its front */
    for (i = i0; i < i1; i++) {
        size_t j, k = i - i0;
        data->t[k] = data->t[i];
        data->c[k] = data->c[i];
        for (j = 0; j < VMM_NV; j++) VMM_ACC_AT(data->acc, k)[j] = (vmm_real)VMM_ACC_AT(fr.acc, i)[j];
    }
    memmove(fr.x, VMM_STATE_AT(fr.x, i0), (i1 - i0) * VMM_NX * sizeof *fr.x);
    free(data->x);
    data->x = fr.x;
    fr.x = NULL;
    data->n = i1 - i0;
    vmm_filter_result_free(&fr);
    return 0;
}

void vmm_singular_message(char *buf, size_t size, const vmm_model *model, vmm_dof d,
                          const vmm_lsq_result *reg, const size_t *free_idx)
{
    char name[VMM_NAME_MAX];
    size_t len, i;
    static const char letters[3] = {'X', 'Y', 'N'};
    if (vmm_model_term_name(name, sizeof name, model, d, free_idx[reg->bad]) != VMM_OK) strcpy(name, "?");
    if (reg->ndep == 0) {
        snprintf(buf, size, "%c: feature '%s' is identically zero in the data (rank deficient)", letters[d],
                 name);
        return;
    }
    snprintf(buf, size, "%c: feature '%s' is collinear with", letters[d], name);
    for (i = 0; i < reg->ndep; i++) {
        char other[VMM_NAME_MAX];
        if (vmm_model_term_name(other, sizeof other, model, d, free_idx[reg->dep[i]]) != VMM_OK)
            strcpy(other, "?");
        len = strlen(buf);
        snprintf(buf + len, size > len ? size - len : 0, "%s '%s'", i ? "," : "", other);
    }
    len = strlen(buf);
    if (reg->pivot <= 0) /* the Cholesky pivot lost to rounding: collinear to machine precision */
        snprintf(buf + len, size > len ? size - len : 0,
                 " (1 - R^2 below the rounding error: exactly collinear in these runs; remove one of them "
                 "or add runs that separate them)");
    else
        snprintf(buf + len, size > len ? size - len : 0,
                 " (1 - R^2 = %.3g; remove one of them or add runs that separate them)", (double)reg->pivot);
}

/* Terms whose monomials are linear combinations of other free terms' monomials for EVERY
 * sample, because u'^2 + v'^2 = 1 in the prime system (e.g. AVMM: u'^2 v' = v' - v'^3), can
 * never be separated by any data. They are found on synthetic primed samples and fixed at 0
 * (flag VMM_TERM_FIXED) before the regression; names go to note. Data-dependent collinearity
 * is left to the regression, which reports it as an error. */
int vmm_identify_structural_reduce(vmm_model *tmpl, char *note, size_t nsize)
{
    vmm_lsq *acc = malloc(sizeof *acc);
    vmm_lsq_result *lr = malloc(sizeof *lr);
    unsigned long long s = 0x9E3779B97F4A7C15ULL;
    int d, guard;
    vmm_real *rows = malloc(400 * (VMM_MAX_TERMS + 1) * sizeof *rows);
    if (!acc || !lr || !rows) {
        free(acc);
        free(lr);
        free(rows);
        return -1;
    }
    if (note && nsize) note[0] = '\0';
    for (d = 0; d < 3; d++)
        for (guard = 0; guard < VMM_MAX_TERMS; guard++) {
            vmm_real feat[VMM_MAX_TERMS], prime[VMM_NPRIME], lab = 0;
            size_t idx[VMM_MAX_TERMS], nf = 0, i, k, nr = 0;
            int j;
            unsigned char *fl = vmm_model_flags(tmpl, (vmm_dof)d);
            (void)vmm_model_features(feat, &nf, idx, tmpl, (vmm_dof)d,
                                     (vmm_real[VMM_NPRIME]){1, 0, 0, 0, 0, 1});
            if (nf == 0 || vmm_lsq_init(acc, nf, 1) != VMM_OK) break;
            for (i = 0; i < 400; i++) {
                double rnd[4], beta;
                for (j = 0; j < 4; j++) {
                    s = s * 6364136223846793005ULL + 1442695040888963407ULL;
                    rnd[j] = (double)(s >> 11) / 9007199254740992.0 * 2 - 1;
                }
                beta = 0.6 * rnd[0];
                prime[VMM_PU] = (vmm_real)cos(beta);
                prime[VMM_PV] = (vmm_real)sin(beta);
                prime[VMM_PR] = (vmm_real)(0.8 * rnd[1]);
                prime[VMM_PDELTA] = (vmm_real)(0.6 * rnd[2]);
                prime[VMM_PT] = (vmm_real)(0.002 * (1.5 + rnd[3]));
                prime[VMM_PVSPEED] = 1;
                if (vmm_model_features(rows + nr * (nf + 1), &nf, idx, tmpl, (vmm_dof)d, prime) != VMM_OK)
                    break;
                rows[nr * (nf + 1) + nf] = lab;
                nr++;
            }
            (void)vmm_lsq_add_rows(acc, rows, nr); /* the rows at once: as one vmm_lsq_add each */
            if (vmm_lsq_solve(lr, acc, NULL, (vmm_real)1e-9) != VMM_ESINGULAR) break;
            k = idx[lr->bad];
            fl[k] = VMM_TERM_FIXED;
            vmm_model_coef(tmpl, (vmm_dof)d)[k] = 0;
            if (note && nsize) {
                char name[VMM_NAME_MAX];
                size_t len = strlen(note);
                vmm_model_term_name(name, sizeof name, tmpl, (vmm_dof)d, k);
                snprintf(note + len, nsize - len, "%s%s", len ? " " : "", name);
            }
        }
    free(acc);
    free(lr);
    free(rows);
    return 0;
}

int vmm_identify_target(vmm_model *target, const vmm_ship *ship, const vmm_identify_opts *o, vmm_err *err)
{
    vmm_status st = vmm_model_init(target, o->kind, ship);
    if (st != VMM_OK) return vmm_err_set(err, "model init: %s", vmm_status_str(st));
    if (o->kind == VMM_CUSTOM && !o->free_terms)
        return vmm_err_set(err, "model custom: its terms are needed (--terms NAME,NAME,...)");
    if (o->kind == VMM_CUSTOM && vmm_model_add_term_list(target, ship, o->free_terms, "option --terms", err))
        return -1;
    if (o->add_terms && vmm_model_add_term_list(target, ship, o->add_terms, "option --add-terms", err))
        return -1;
    {
        int d;
        for (d = 0; d < 3; d++) {
            const unsigned char *fl = vmm_model_flags_c(target, (vmm_dof)d);
            size_t k, nfree = 0;
            for (k = 0; k < vmm_model_nterms(target, (vmm_dof)d); k++) nfree += fl[k] == VMM_TERM_FREE;
            if (nfree == 0)
                return vmm_err_set(err, "%s model: the %c equation has no free term to identify",
                                   vmm_model_kind_name(target->kind), "XYN"[d]);
        }
    }
    return 0;
}

int vmm_identify_regress(vmm_model *model, vmm_lsq_result *reg, double *r2, size_t *nsamples, size_t *nslow,
                         const vmm_ship *ship, vmm_model_kind kind, const vmm_model *am_model,
                         vmm_thrust_source src, const vmm_smoothed_run *data, size_t nruns, double rank_tol,
                         int drop_collinear, char *note, size_t note_size, vmm_err *err)
{
    return vmm_identify_regress_x(model, reg, r2, nsamples, nslow, ship, kind, am_model, src, data, nruns,
                                  rank_tol, drop_collinear, note, note_size, NULL, err);
}

int vmm_identify_term_selection(unsigned char keep[3][VMM_MAX_TERMS], const vmm_model *model, const char *list,
                                const char *what, const char *of, vmm_err *err)
{
    const char *p = list ? list : "";
    size_t item = 0, k;
    int d;
    if (!of) of = vmm_model_kind_name(model->kind);
    memset(keep, 0, 3 * VMM_MAX_TERMS);
    for (;;) {
        char name[VMM_NAME_MAX];
        const char *b;
        const size_t n = vmm_list_next_name(name, sizeof name, &p, &b);
        vmm_dof dof;
        if (!n) break;
        item++;
        if (n >= sizeof name) {
            char qb[64];
            vmm_quote(qb, sizeof qb, b, n); /* the item alone, cut at 40 characters */
            return vmm_err_set(err, "%s: item %zu: field '%s': not a term of the %s (too long)", what, item,
                               qb, of);
        }
        if (vmm_model_find_term(model, name, &dof, &k) != VMM_OK)
            return vmm_err_set(err,
                               "%s: item %zu: field '%s': not a term of the %s (--add-terms adds catalogue "
                               "terms; --model custom names its own)",
                               what, item, name, of);
        if (keep[dof][k]) return vmm_err_set(err, "%s: item %zu: field '%s': duplicate term", what, item, name);
        keep[dof][k] = 1;
    }
    if (item == 0) return vmm_err_set(err, "%s: no term named", what);
    for (d = 0; d < 3; d++) {
        const unsigned char *fl = vmm_model_flags_c(model, (vmm_dof)d);
        size_t nfree = 0;
        for (k = 0; k < vmm_model_nterms(model, (vmm_dof)d); k++) nfree += fl[k] == VMM_TERM_FREE && keep[d][k];
        if (nfree == 0)
            return vmm_err_set(err, "%s: no free %c term of the %s named (every equation needs one)", what,
                               "XYN"[d], of);
    }
    return 0;
}

/* Fixes at 0 every free term of tmpl that the selection list does not name
 * (vmm_identify_term_selection). */
static int select_terms(vmm_model *tmpl, const char *list, vmm_err *err)
{
    unsigned char keep[3][VMM_MAX_TERMS];
    size_t k;
    int d;
    if (vmm_identify_term_selection(keep, tmpl, list, "free_terms", NULL, err)) return -1;
    for (d = 0; d < 3; d++) {
        unsigned char *fl = vmm_model_flags(tmpl, (vmm_dof)d);
        for (k = 0; k < vmm_model_nterms(tmpl, (vmm_dof)d); k++)
            if (fl[k] == VMM_TERM_FREE && !keep[d][k]) {
                fl[k] = VMM_TERM_FIXED;
                vmm_model_coef(tmpl, (vmm_dof)d)[k] = 0;
            }
    }
    return 0;
}

/* 1 when v and its square (the normal equations accumulate products) are finite */
static int row_finite(double v)
{
    return isfinite(v) && isfinite(v * v);
}

/* The first sample whose regression row is not finite (its features, label or inputs, or their
 * squares): an error about it naming the run, the sample (err->sample: its index in data[r]),
 * its time, the input field and the term; 0 when every row is finite. */
static int nonfinite_row(const vmm_invdyn_reg *id, const vmm_model *tmpl, const vmm_smoothed_run *data,
                         size_t nruns, vmm_err *err)
{
    static const char *const xs[VMM_NX] = {"x0", "y0", "psi", "u", "v", "r"};
    static const char *const as[VMM_NV] = {"u_dot", "v_dot", "r_dot"};
    size_t r, i, j;
    for (r = 0; r < nruns; r++)
        for (i = 0; i < data[r].n; i++) {
            vmm_real feat[3][VMM_MAX_TERMS], lab[3][VMM_LSQ_MAX_LABELS];
            const vmm_real *x = VMM_STATE_AT(data[r].x, i), *a = VMM_ACC_AT(data[r].acc, i);
            const vmm_controls *c = &data[r].c[i];
            const char *field = NULL;
            double fv = 0;
            char term[VMM_NAME_MAX] = "";
            int d;
            vmm_status st = vmm_invdyn_rows(feat, lab, &id->sys, id->nfree, id->free_idx, id->ntied,
                                            id->tied_idx, x, a, c);
            if (st == VMM_ESPEED) continue;
            if (st == VMM_OK) {
                for (d = 0; d < 3 && !term[0]; d++) {
                    for (j = 0; j < id->nfree[d] && !term[0]; j++)
                        if (!row_finite((double)feat[d][j]) &&
                            vmm_model_term_name(term, sizeof term, tmpl, (vmm_dof)d, id->free_idx[d][j]) !=
                                VMM_OK)
                            snprintf(term, sizeof term, "?");
                    if (!term[0] && !row_finite((double)lab[d][0]))
                        snprintf(term, sizeof term, "the %c force", "XYN"[d]);
                }
                if (!term[0]) continue;
            }
            /* the input that makes it so: a non-finite or huge value */
            if (!row_finite((double)c->thrust) || fabs((double)c->thrust) > 1e100)
                field = "thrust", fv = (double)c->thrust;
            else if (!row_finite((double)c->rev) || fabs((double)c->rev) > 1e100)
                field = "rev", fv = (double)c->rev;
            else if (!row_finite((double)c->delta) || fabs((double)c->delta) > 1e100)
                field = "delta", fv = (double)c->delta;
            for (j = 0; !field && j < VMM_NX; j++)
                if (!row_finite((double)x[j]) || fabs((double)x[j]) > 1e100) field = xs[j], fv = (double)x[j];
            for (j = 0; !field && j < VMM_NV; j++)
                if (!row_finite((double)a[j]) || fabs((double)a[j]) > 1e100) field = as[j], fv = (double)a[j];
            vmm_err_set_sample(err, i, "%s (t = %.17g s): the regression row%s%s is not finite%s%s%s%.6g%s",
                               data[r].name, data[r].t[i], term[0] ? " of " : "", term,
                               field ? " (field '" : "", field ? field : "", field ? "' = " : "",
                               field ? fv : 0.0, field ? ")" : "");
            if (!field) {
                /* without a field: drop the empty number */
                char *q = strstr(err->msg, "is not finite");
                if (q) q[strlen("is not finite")] = 0;
            }
            err->sample = (long)i;
            return (int)r + 1;
        }
    return 0;
}

/* A regression error about sample K of a smoothed run (err->sample = K, "NAME (t = T s)" in the
 * message, nonfinite_row): "NAME (t = T s)" becomes "NAME:LINE: sample J (t = T s)", J the run
 * file's row at that time and LINE its line. Other errors unchanged; err->sample cleared. */
static void regress_err_line(vmm_err *err, const vmm_smoothed_run *data, const vmm_run *const *runs,
                             const char *const *names, size_t nruns)
{
    size_t r, j;
    long k = err->sample;
    err->sample = -1;
    if (k < 0) return;
    for (r = 0; r < nruns; r++) {
        char key[1200], rest[sizeof err->msg], *p;
        double t;
        int jt = vmm_run_col(runs[r], "time");
        if ((size_t)k >= data[r].n || jt < 0) continue;
        t = data[r].t[k];
        snprintf(key, sizeof key, "%s (t = %.17g s)", names[r], t);
        p = strstr(err->msg, key);
        if (!p) continue;
        for (j = 0; j < runs[r]->n && VMM_RUN_AT(runs[r], j, jt) != t; j++) {}
        if (j == runs[r]->n) return;
        snprintf(rest, sizeof rest, "%s", p + strlen(key));
        snprintf(p, sizeof err->msg - (size_t)(p - err->msg), "%s:%zu: sample %zu (t = %.17g s)%s", names[r],
                 vmm_run_line(runs[r], j), j, t, rest);
        return;
    }
}

/* The regression rows accumulated at a time (vmm_lsq_add_rows): BLOCK rows of each dof. */
#define BLOCK 64
/* The largest sample table a regression keeps by default (vmm_regress_extra.table_max: 390 000
 * AVMM samples); with more samples each one's forces and monomials are computed again where
 * they are needed, with the same bits. */
#define TABLE_MAX ((size_t)128 * 1024 * 1024)

/* The Y and N equations of the ship models regress on the same monomials (tYN): Y on its free
 * terms with its tied terms' monomials as labels, N on its free terms, which are mostly the
 * same columns. Their normal equations then share most of their Gram matrix: the rows of the
 * union of their columns (each monomial once, Y's label, N's label) are accumulated once and
 * each dof's Gram matrix is taken from it (yn_split). */
typedef struct yn_share {
    vmm_lsq acc;                   /* the union's Gram matrix (p + nl = nc; never solved) */
    size_t nc, ncy, ncn;           /* columns of the union, of Y's rows, of N's rows */
    size_t off[VMM_LSQ_MAX_COLS];  /* union column c = the row scratch's value off[c] */
    size_t mapy[VMM_LSQ_MAX_COLS]; /* Y's column i = union column mapy[i] */
    size_t mapn[VMM_LSQ_MAX_COLS]; /* N's column i = union column mapn[i] */
} yn_share;

/* The union column of key (a monomial index, or VMM_MAX_TERMS + 0/1 for Y's/N's label), added
 * when new with its value at scratch offset o. */
static size_t yn_col(yn_share *u, size_t *keys, size_t key, size_t o)
{
    size_t c;
    for (c = 0; c < u->nc; c++)
        if (keys[c] == key) return c;
    keys[u->nc] = key;
    u->off[u->nc] = o;
    return u->nc++;
}

/* Sets u up for id (as vmm_invdyn_reg_init left it); 1 when the union is smaller than Y's and
 * N's rows apart (in Gram products), else 0 (each dof accumulated on its own). The row scratch
 * that yn_row gathers from holds, as vmm_invdyn_rows_sample writes them, Y's features (nfree[Y]),
 * Y's labels (1 + ntied), N's features (nfree[N]) and N's label. */
static int yn_init(yn_share *u, const vmm_invdyn_reg *id)
{
    size_t keys[VMM_LSQ_MAX_COLS], j, py = id->nfree[VMM_DOF_Y], pn = id->nfree[VMM_DOF_N];
    size_t oy = py + id->acc[VMM_DOF_Y].nl; /* N's features in the scratch */
    u->nc = 0;
    u->ncy = py + id->acc[VMM_DOF_Y].nl;
    u->ncn = pn + id->acc[VMM_DOF_N].nl;
    if (id->acc[VMM_DOF_Y].nl != 1 + id->ntied || id->acc[VMM_DOF_N].nl != 1) return 0;
    for (j = 0; j < pn; j++) u->mapn[j] = yn_col(u, keys, id->free_idx[VMM_DOF_N][j], oy + j);
    u->mapn[pn] = yn_col(u, keys, VMM_MAX_TERMS + 1, oy + pn);
    for (j = 0; j < py; j++) u->mapy[j] = yn_col(u, keys, id->free_idx[VMM_DOF_Y][j], j);
    u->mapy[py] = yn_col(u, keys, VMM_MAX_TERMS, py);
    for (j = 0; j < id->ntied; j++) u->mapy[py + 1 + j] = yn_col(u, keys, id->tied_idx[j], py + 1 + j);
    if (u->nc * (u->nc + 1) >= u->ncy * (u->ncy + 1) + u->ncn * (u->ncn + 1)) return 0;
    return vmm_lsq_init(&u->acc, u->nc > VMM_MAX_TERMS ? VMM_MAX_TERMS : u->nc - 1,
                        u->nc > VMM_MAX_TERMS ? u->nc - VMM_MAX_TERMS : 1) == VMM_OK;
}

/* The union row z[nc] from the row scratch sc (yn_init) */
static void yn_row(vmm_real *z, const yn_share *u, const vmm_real *sc)
{
    size_t c;
    for (c = 0; c < u->nc; c++) z[c] = sc[u->off[c]];
}

/* Y's and N's accumulators of id (as vmm_invdyn_reg_init left them, nothing added) from the
 * union's: each element of their upper triangles is the same sum of the same products (a b or
 * b a, the same bits), in the same order, as adding their rows to each of them. */
static void yn_split(vmm_invdyn_reg *id, const yn_share *u)
{
    int d;
    for (d = VMM_DOF_Y; d <= VMM_DOF_N; d++) {
        vmm_lsq *acc = &id->acc[d];
        const size_t *map = d == VMM_DOF_Y ? u->mapy : u->mapn, nc = acc->p + acc->nl;
        size_t i, j;
        for (i = 0; i < nc; i++)
            for (j = i; j < nc; j++) {
                size_t a = map[i], b = map[j];
                acc->G[i * nc + j] = a <= b ? u->acc.G[a * u->nc + b] : u->acc.G[b * u->nc + a];
            }
        acc->n = u->acc.n;
    }
}

/* The row width of dof d's block: its features and labels; with yn the Y block holds the
 * union's rows and the N block is unused. */
static size_t row_width(const vmm_invdyn_reg *id, const yn_share *yn, int d)
{
    if (yn && d == VMM_DOF_Y) return yn->nc;
    return id->acc[d].p + id->acc[d].nl;
}

/* Scales row k of each dof's block (zb as block_flush's: features and labels) by s: a sample of
 * weight s^2 in the normal equations */
static void row_scale(vmm_real *zb, size_t k, const vmm_invdyn_reg *id, const yn_share *yn, vmm_real s)
{
    size_t j;
    int d;
    for (d = 0; d < 3; d++) {
        size_t nc = row_width(id, yn, d);
        vmm_real *z = zb + d * BLOCK * VMM_LSQ_MAX_COLS + k * nc;
        if (yn && d == VMM_DOF_N) continue;
        for (j = 0; j < nc; j++) z[j] *= s;
    }
}

/* Adds the nb rows of each dof's block (zb + d BLOCK VMM_LSQ_MAX_COLS: rows of row_width values,
 * packed; row k of sample bidx[k] of data[brun[k]]) to its accumulator (the Y block to the
 * union's with yn). A block with a non-finite value: -1, err naming the sample of its first
 * such row. */
static int block_flush(vmm_invdyn_reg *id, yn_share *yn, const vmm_real *zb, size_t nb, const size_t *brun,
                       const size_t *bidx, const vmm_smoothed_run *data, vmm_err *err)
{
    size_t k, j;
    int d;
    for (d = 0; d < 3; d++) {
        vmm_lsq *acc = yn && d == VMM_DOF_Y ? &yn->acc : &id->acc[d];
        if (yn && d == VMM_DOF_N) continue;
        if (vmm_lsq_add_rows(acc, zb + d * BLOCK * VMM_LSQ_MAX_COLS, nb) != VMM_OK) break;
    }
    if (d == 3) return 0;
    /* (the dofs before d took the block; the regression stops here, so that does not matter) */
    for (k = 0; k < nb; k++) {
        int bad = 0;
        for (d = 0; d < 3 && !bad; d++) {
            size_t nc = row_width(id, yn, d);
            const vmm_real *z = zb + d * BLOCK * VMM_LSQ_MAX_COLS + k * nc;
            if (yn && d == VMM_DOF_N) continue;
            for (j = 0; j < nc; j++)
                if (!VMM_ISFINITE(z[j])) bad = 1;
        }
        if (bad) {
            const vmm_smoothed_run *dr = &data[brun[k]];
            return vmm_err_set(err, "%s: sample %zu (t = %g s): inverse dynamics: %s", dr->name, bidx[k],
                               dr->t[bidx[k]], vmm_status_str(VMM_ENONFINITE));
        }
    }
    return vmm_err_set(err, "regression: accumulation: %s", vmm_status_str(VMM_ENONFINITE));
}

/* The sample table of the regressions of one identification: allocated by the first (sized
 * for the largest, tab_want values, when it knows) and reused by the later ones, both passes,
 * instead of one fresh allocation each (whose first touches cost a page fault per 4 KiB). */
typedef struct reduce_memo reduce_memo;
typedef struct regress_ws {
    vmm_real *tab;
    size_t tab_cap;    /* values */
    size_t tab_want;   /* values to allocate at least (0: what the regression needs) */
    reduce_memo *memo; /* the structural reductions done so far (NULL: none kept) */
    /* The pass's shared samples (share_gather): share's samples (the filter model's, whose
       terms include the target's) in tab and their statuses in share_st, filled by the first
       regression of the pass that takes its own samples from them; the filter model's
       regression then reads them instead of computing them again */
    const vmm_system *share; /* NULL: nothing shared */
    vmm_status *share_st;    /* [share_cap] */
    size_t share_cap;
    int share_filled;
} regress_ws;

/* 1 when the inverse dynamics of sys and sh are the same arithmetic on the same constants (the
 * mass matrix, m', x_G', L, rho, the equations, the thrust): their forces are the same bits */
static int same_forces(const vmm_system *sys, const vmm_system *sh)
{
    return sys->ship.L == sh->ship.L && sys->ship.rho == sh->ship.rho && sys->m_p == sh->m_p &&
           sys->xG_p == sh->xG_p && sys->Mu == sh->Mu && sys->Mvv == sh->Mvv && sys->Mvr == sh->Mvr &&
           sys->Mrv == sh->Mrv && sys->Mrr == sh->Mrr && sys->model.linear_eom == sh->model.linear_eom &&
           sys->thrust_source == sh->thrust_source && (!sys->uses_thrust || sh->uses_thrust);
}

static int same_monomial(const vmm_monomial *a, const vmm_monomial *b)
{
    return a->u == b->u && a->v == b->v && a->r == b->r && a->delta == b->delta && a->thrust == b->thrust;
}

/* The columns of sh's sample (vmm_invdyn_sample) that hold sys's: map[k] for k < 3 + nX + nYN
 * of sys; each monomial is the same product of the same powers (vmm_model_monomials), so the
 * same bits. 0 when some term of sys is not among sh's or the forces differ. */
static int share_map(size_t *map, const vmm_system *sys, const vmm_system *sh)
{
    const vmm_model *m = &sys->model, *ms = &sh->model;
    size_t k, j;
    if (!same_forces(sys, sh) || 3 + m->nX + m->nYN > VMM_INVDYN_SAMPLE_MAX) return 0;
    for (k = 0; k < 3; k++) map[k] = k;
    for (k = 0; k < m->nX; k++) {
        for (j = 0; j < ms->nX && !same_monomial(&m->tX[k].e, &ms->tX[j].e); j++) {}
        if (j == ms->nX) return 0;
        map[3 + k] = 3 + j;
    }
    for (k = 0; k < m->nYN; k++) {
        for (j = 0; j < ms->nYN && !same_monomial(&m->tYN[k].e, &ms->tYN[j].e); j++) {}
        if (j == ms->nYN) return 0;
        map[3 + m->nX + k] = 3 + ms->nX + j;
    }
    return 1;
}

/* 1 when sys's sample table is sh's, column for column */
static int share_same(const vmm_system *sys, const vmm_system *sh)
{
    size_t k;
    if (sys->model.nX != sh->model.nX || sys->model.nYN != sh->model.nYN || !same_forces(sys, sh) ||
        sys->uses_thrust != sh->uses_thrust)
        return 0;
    for (k = 0; k < sys->model.nX; k++)
        if (!same_monomial(&sys->model.tX[k].e, &sh->model.tX[k].e)) return 0;
    for (k = 0; k < sys->model.nYN; k++)
        if (!same_monomial(&sys->model.tYN[k].e, &sh->model.tYN[k].e)) return 0;
    return 1;
}

/* Sample q (state x, accelerations a, controls c) of sys into s[ns] through the shared table:
 * share's sample computed there first (unless filled), then sys's columns taken from it; where
 * share's failed other than by speed, sys's computed (its own status). */
static vmm_status share_gather(vmm_real *s, size_t ns, regress_ws *ws, const size_t *map,
                               const vmm_system *sys, size_t q, const vmm_real *x, const vmm_real *a,
                               const vmm_controls *c)
{
    size_t sns = vmm_invdyn_sample_size(&ws->share->model), k;
    vmm_real *src = ws->tab + q * sns;
    if (!ws->share_filled) ws->share_st[q] = vmm_invdyn_sample(src, ws->share, x, a, c);
    if (ws->share_st[q] == VMM_ESPEED) return VMM_ESPEED;
    if (ws->share_st[q] != VMM_OK) return vmm_invdyn_sample(s, sys, x, a, c);
    for (k = 0; k < ns; k++) s[k] = src[map[k]];
    return VMM_OK;
}

/* The structural reductions of the templates an identification regresses (the target's and the
 * filter model's, the same in every pass): vmm_identify_structural_reduce is deterministic, so
 * a template seen before gets the result it got then. */
#define MEMO_MAX 2
struct reduce_memo {
    int n;
    vmm_model in[MEMO_MAX], out[MEMO_MAX];
    char note[MEMO_MAX][256];
};

/* vmm_identify_structural_reduce(tmpl, note, nsize) through memo (may be NULL). */
static int structural_reduce_memo(vmm_model *tmpl, char *note, size_t nsize, reduce_memo *memo)
{
    int i;
    if (memo)
        for (i = 0; i < memo->n; i++)
            if (!memcmp(&memo->in[i], tmpl, sizeof *tmpl)) {
                *tmpl = memo->out[i];
                if (note && nsize) snprintf(note, nsize, "%s", memo->note[i]);
                return 0;
            }
    if (!memo || memo->n == MEMO_MAX) return vmm_identify_structural_reduce(tmpl, note, nsize);
    i = memo->n;
    memo->in[i] = *tmpl;
    if (vmm_identify_structural_reduce(tmpl, memo->note[i], sizeof memo->note[i])) return -1;
    memo->out[i] = *tmpl;
    memo->n++;
    if (note && nsize) snprintf(note, nsize, "%s", memo->note[i]);
    return 0;
}

static int regress_impl(vmm_model *model, vmm_lsq_result *reg, double *r2, size_t *nsamples, size_t *nslow,
                        const vmm_ship *ship, vmm_model_kind kind, const vmm_model *am_model,
                        vmm_thrust_source src, const vmm_smoothed_run *data, size_t nruns, double rank_tol,
                        int drop_collinear, char *note, size_t note_size, vmm_regress_extra *ex,
                        regress_ws *ws, vmm_err *err);

int vmm_identify_regress_x(vmm_model *model, vmm_lsq_result *reg, double *r2, size_t *nsamples, size_t *nslow,
                           const vmm_ship *ship, vmm_model_kind kind, const vmm_model *am_model,
                           vmm_thrust_source src, const vmm_smoothed_run *data, size_t nruns, double rank_tol,
                           int drop_collinear, char *note, size_t note_size, vmm_regress_extra *ex,
                           vmm_err *err)
{
    regress_ws ws = {NULL, 0, 0, NULL, NULL, NULL, 0, 0};
    int rc = regress_impl(model, reg, r2, nsamples, nslow, ship, kind, am_model, src, data, nruns, rank_tol,
                          drop_collinear, note, note_size, ex, &ws, err);
    free(ws.tab);
    return rc;
}

static int regress_impl(vmm_model *model, vmm_lsq_result *reg, double *r2, size_t *nsamples, size_t *nslow,
                        const vmm_ship *ship, vmm_model_kind kind, const vmm_model *am_model,
                        vmm_thrust_source src, const vmm_smoothed_run *data, size_t nruns, double rank_tol,
                        int drop_collinear, char *note, size_t note_size, vmm_regress_extra *ex,
                        regress_ws *ws, vmm_err *err)
{
    const vmm_captive *cap = ex ? ex->captive : NULL;
    const double *run_w = ex ? ex->run_w : NULL; /* NULL: every sample 1 */
    double cw[3] = {1, 1, 1}, cssr[3] = {0, 0, 0}, wsum = 0;
    vmm_model tmpl;
    vmm_system *sys = NULL;
    vmm_invdyn_reg *id = NULL;
    yn_share *yn_acc = NULL, *yn;
    vmm_dof bad = VMM_DOF_X;
    vmm_status st;
    size_t r, i, nused = 0, ntot = 0, ns = 0;
    int d, rc = -1, attempt;
    double ssr[3] = {0, 0, 0}, sl[3] = {0, 0, 0}, sll[3] = {0, 0, 0};
    char dropped[256];
    vmm_real *tab = NULL, *zb = NULL, one[VMM_INVDYN_SAMPLE_MAX];
    vmm_real scr[2 * VMM_LSQ_MAX_COLS];
    /* where the samples come from: our table (or computed each time without one), the shared
       table filled by an earlier regression (ours), or ours taken from the shared ones */
    enum { OWN, SHARE_FILLED, SHARE_GATHER } mode = OWN;
    size_t smap[VMM_INVDYN_SAMPLE_MAX];
    unsigned char *used = NULL;
    size_t brun[BLOCK], bidx[BLOCK];
    if (ex && ex->target) {
        tmpl = *ex->target;
    } else {
        st = vmm_model_init(&tmpl, kind, ship);
        if (st != VMM_OK) return vmm_err_set(err, "model init: %s", vmm_status_str(st));
    }
    vmm_model_copy_added_masses(&tmpl, am_model);
    if (ex && ex->free_terms && select_terms(&tmpl, ex->free_terms, err))
        return -1; /* the selection first: the structural reduction sees only the chosen terms */
    if (structural_reduce_memo(&tmpl, dropped, sizeof dropped, ws->memo))
        return vmm_err_set(err, "out of memory");
    if (note && note_size) snprintf(note, note_size, "%s", dropped);
    if (cap) {
        /* the captive rows' weights: given, the previous pass's, or a preliminary solve's */
        if (ex->weight > 0) {
            cw[0] = cw[1] = cw[2] = ex->weight;
        } else if (ex->w_prev[0] > 0 && ex->w_prev[1] > 0 && ex->w_prev[2] > 0) {
            memcpy(cw, ex->w_prev, sizeof cw);
        } else {
            vmm_regress_extra pre = *ex;
            pre.weight = 1;
            if (regress_impl(model, reg, NULL, NULL, NULL, ship, kind, am_model, src, data, nruns, rank_tol,
                             drop_collinear, NULL, 0, &pre, ws, err))
                return vmm_err_prefix(err, "preliminary solve for the captive weights");
            memcpy(cw, pre.w_next, sizeof cw);
        }
        memcpy(ex->w_used, cw, sizeof cw);
    }
    sys = malloc(sizeof *sys);
    id = malloc(sizeof *id);
    yn_acc = malloc(sizeof *yn_acc);
    for (r = 0; r < nruns; r++) ntot += data[r].n;
    if (sys && vmm_system_init(sys, ship, &tmpl, src) == VMM_OK) ns = vmm_invdyn_sample_size(&tmpl);
    if (sys && ns && ws->share && ntot <= ws->share_cap &&
        ntot <= TABLE_MAX / (vmm_invdyn_sample_size(&ws->share->model) * sizeof *tab) &&
        !(ex && ex->table_max)) {
        /* the shared samples: ours are the shared ones (filled), or taken from them */
        if (ws->share_filled && share_same(sys, ws->share)) mode = SHARE_FILLED;
        else if (!ws->share_filled && share_same(sys, ws->share)) mode = OWN; /* fills it as usual */
        else if (share_map(smap, sys, ws->share)) mode = SHARE_GATHER;
    }
    if (mode == SHARE_GATHER) {
        ns = vmm_invdyn_sample_size(&ws->share->model); /* the table's */
    }
    if (ntot && ns && ntot <= (ex && ex->table_max ? ex->table_max : TABLE_MAX) / (ns * sizeof *tab)) {
        if (ws->tab_cap < ntot * ns) {
            size_t want = ws->tab_want > ntot * ns ? ws->tab_want : ntot * ns;
            free(ws->tab);
            ws->tab_cap = 0;
            if (!(ws->tab = malloc(want * sizeof *ws->tab))) {
                vmm_err_set(err, "out of memory");
                goto done;
            }
            ws->tab_cap = want;
        }
        tab = ws->tab;
    }
    if (mode == SHARE_GATHER) {
        /* the shared table is not ours: our samples go through one */
        ns = vmm_invdyn_sample_size(&tmpl);
        tab = NULL;
    }
    used = malloc(ntot ? ntot : 1);
    zb = malloc(3 * BLOCK * VMM_LSQ_MAX_COLS * sizeof *zb);
    if (!sys || !id || !yn_acc || !used || !zb) {
        vmm_err_set(err, "out of memory");
        goto done;
    }
    for (attempt = 0;; attempt++) {
        size_t q = 0, nb = 0;
        st = vmm_system_init(sys, ship, &tmpl, src);
        if (st == VMM_OK) st = vmm_invdyn_reg_init(id, sys);
        if (st != VMM_OK) {
            vmm_err_set(err, "identification init: %s", vmm_status_str(st));
            goto done;
        }
        /* Y and N on (mostly) the same columns: their union's rows accumulated once */
        yn = yn_init(yn_acc, id) ? yn_acc : NULL;
        /* one pass over the samples: the inverse dynamics and monomials into the sample table
           (the first attempt; the terms, so the table, stay the same), the rows as
           vmm_invdyn_reg_add builds them, written into blocks of BLOCK rows and accumulated a
           block at a time (a block with a non-finite value is refused whole and named by its
           first such row: the sample vmm_invdyn_reg_add would have refused) */
        nused = 0;
        for (r = 0; r < nruns; r++)
            for (i = 0; i < data[r].n; i++, q++) {
                vmm_real *feat[3], *lab[3], *sq = tab ? tab + q * ns : one;
                if (mode == SHARE_GATHER) {
                    st = share_gather(one, ns, ws, smap, sys, q, VMM_STATE_AT(data[r].x, i),
                                      VMM_ACC_AT(data[r].acc, i), &data[r].c[i]);
                    if (attempt == 0) used[q] = st == VMM_OK;
                    if (st == VMM_ESPEED) continue;
                } else if (mode == SHARE_FILLED && attempt == 0) {
                    st = ws->share_st[q];
                    used[q] = st == VMM_OK;
                    if (st == VMM_ESPEED) continue;
                } else if (attempt == 0 || !tab) {
                    st = vmm_invdyn_sample(sq, sys, VMM_STATE_AT(data[r].x, i), VMM_ACC_AT(data[r].acc, i),
                                           &data[r].c[i]);
                    if (attempt == 0) used[q] = st == VMM_OK;
                    if (st == VMM_ESPEED) continue;
                } else {
                    st = used[q] ? VMM_OK : VMM_ESPEED;
                    if (st == VMM_ESPEED) continue;
                }
                for (d = 0; d < 3; d++) {
                    feat[d] = zb + d * BLOCK * VMM_LSQ_MAX_COLS + nb * row_width(id, yn, d);
                    lab[d] = feat[d] + id->nfree[d];
                }
                if (yn) {
                    /* Y's and N's rows into the scratch, gathered into the union's row below */
                    feat[VMM_DOF_Y] = scr;
                    lab[VMM_DOF_Y] = scr + id->nfree[VMM_DOF_Y];
                    feat[VMM_DOF_N] = lab[VMM_DOF_Y] + id->acc[VMM_DOF_Y].nl;
                    lab[VMM_DOF_N] = feat[VMM_DOF_N] + id->nfree[VMM_DOF_N];
                }
                if (st == VMM_OK)
                    st = vmm_invdyn_rows_sample(feat, lab, &sys->model, id->nfree,
                                                (const size_t(*)[VMM_MAX_TERMS])id->free_idx, id->ntied,
                                                id->tied_idx, sq);
                if (st != VMM_OK) {
                    /* the block's earlier samples first */
                    if (nb && block_flush(id, yn, zb, nb, brun, bidx, data, err)) goto done;
                    vmm_err_set(err, "%s: sample %zu (t = %g s): inverse dynamics: %s", data[r].name, i,
                                data[r].t[i], vmm_status_str(st));
                    goto done;
                }
                if (yn) yn_row(zb + VMM_DOF_Y * BLOCK * VMM_LSQ_MAX_COLS + nb * yn->nc, yn, scr);
                if (run_w && run_w[r] != 1.0) row_scale(zb, nb, id, yn, (vmm_real)sqrt(run_w[r]));
                brun[nb] = r;
                bidx[nb] = i;
                nused++;
                if (++nb == BLOCK) {
                    if (block_flush(id, yn, zb, nb, brun, bidx, data, err)) goto done;
                    nb = 0;
                }
            }
        if (nb && block_flush(id, yn, zb, nb, brun, bidx, data, err)) goto done;
        if (mode == SHARE_GATHER) ws->share_filled = 1; /* every sample's, from the first attempt on */
        if (yn) yn_split(id, yn);
        id->nslow = ntot - nused;
        if (nused == 0) {
            vmm_err_set(err, "no sample above the minimum speed");
            goto done;
        }
        if (cap)
            for (i = 0; i < cap->n; i++)
                if (vmm_captive_ident_add(id, cap, i, cw, (vmm_captive_thrust)ex->captive_thrust, err))
                    goto done;
        st = vmm_invdyn_reg_solve(model, reg, &bad, id, rank_tol);
        if (st == VMM_ESINGULAR && drop_collinear && attempt < 3 * VMM_MAX_TERMS && id->nfree[bad] > 1) {
            /* fix the failing feature at 0 and solve again (rank-revealing by elimination) */
            size_t k = id->free_idx[bad][reg[bad].bad];
            char name[VMM_NAME_MAX];
            size_t len = strlen(dropped);
            vmm_model_flags(&tmpl, bad)[k] = VMM_TERM_FIXED;
            vmm_model_coef(&tmpl, bad)[k] = 0;
            vmm_model_term_name(name, sizeof name, &tmpl, bad, k);
            snprintf(dropped + len, sizeof dropped - len, "%s%s", len ? " " : "", name);
            if (note && note_size) snprintf(note, note_size, "%s", dropped);
            continue;
        }
        break;
    }
    if (st == VMM_ESINGULAR) {
        char msg[900];
        vmm_singular_message(msg, sizeof msg, &tmpl, bad, &reg[bad], id->free_idx[bad]);
        vmm_err_set(err, "%s regression: %s", vmm_model_kind_name(tmpl.kind), msg);
        goto done;
    }
    if (st != VMM_OK) {
        if (st == VMM_ENONFINITE && nonfinite_row(id, &tmpl, data, nruns, err))
            vmm_err_prefix(err, "%s regression: %s", vmm_model_kind_name(tmpl.kind), vmm_status_str(st));
        else vmm_err_set(err, "%s regression: %s", vmm_model_kind_name(tmpl.kind), vmm_status_str(st));
        goto done;
    }
    /* exact residuals: SSR, standard errors and R^2 without the normal equations' cancellation,
       from the sample table (the same bits as vmm_invdyn_residual) */
    {
        size_t q = 0;
        for (r = 0; r < nruns; r++)
            for (i = 0; i < data[r].n; i++, q++) {
                vmm_real res3[3], lab[3];
                if (!used[q]) continue;
                if (mode == SHARE_GATHER) {
                    st = share_gather(one, ns, ws, smap, sys, q, VMM_STATE_AT(data[r].x, i),
                                      VMM_ACC_AT(data[r].acc, i), &data[r].c[i]);
                    if (st == VMM_OK) st = vmm_invdyn_residual_sample(res3, lab, model, one);
                } else if (tab) st = vmm_invdyn_residual_sample(res3, lab, model, tab + q * ns);
                else
                    st = vmm_invdyn_residual(res3, lab, sys, model, VMM_STATE_AT(data[r].x, i),
                                             VMM_ACC_AT(data[r].acc, i), &data[r].c[i]);
                if (st != VMM_OK) {
                    vmm_err_set(err, "%s: sample %zu: residual: %s", data[r].name, i, vmm_status_str(st));
                    goto done;
                }
                if (run_w && run_w[r] != 1.0) {
                    double w = run_w[r];
                    for (d = 0; d < 3; d++) {
                        ssr[d] += w * (double)res3[d] * (double)res3[d];
                        sl[d] += w * (double)lab[d];
                        sll[d] += w * (double)lab[d] * (double)lab[d];
                    }
                    wsum += w;
                    continue;
                }
                for (d = 0; d < 3; d++) {
                    ssr[d] += (double)res3[d] * (double)res3[d];
                    sl[d] += (double)lab[d];
                    sll[d] += (double)lab[d] * (double)lab[d];
                }
                wsum += 1.0;
            }
    }
    if (cap) {
        vmm_system *csys = malloc(sizeof *csys);
        if (!csys || vmm_system_init(csys, ship, model, src) != VMM_OK) {
            free(csys);
            vmm_err_set(err, "captive residuals: system init failed");
            goto done;
        }
        for (i = 0; i < cap->n; i++) {
            double cres[3];
            if (vmm_captive_residual(cres, NULL, cap, i, csys, (vmm_captive_thrust)ex->captive_thrust, err)) {
                free(csys);
                goto done;
            }
            for (d = 0; d < 3; d++) cssr[d] += cres[d] * cres[d];
        }
        free(csys);
        for (d = 0; d < 3; d++) {
            double s2f = ssr[d] / wsum, s2c = cssr[d] / (double)cap->n;
            ex->w_next[d] = s2c > 0 ? s2f / s2c : 1.0;
            ex->s2_free[d] = s2f;
        }
    }
    for (d = 0; d < 3; d++) {
        double sst = sll[d] - sl[d] * sl[d] / wsum;
        vmm_real *se = vmm_model_se(model, (vmm_dof)d);
        if (vmm_lsq_set_ssr(&reg[d], (vmm_real)(ssr[d] + cw[d] * cssr[d])) != VMM_OK) {
            vmm_err_set(err, "regression %c: covariance not finite", "XYN"[d]);
            goto done;
        }
        for (i = 0; i < id->nfree[d]; i++) se[id->free_idx[d][i]] = reg[d].se[i];
        if (r2) r2[d] = sst > 0 ? 1.0 - ssr[d] / sst : 1.0;
    }
    vmm_model_apply_ties(model);
    if (nsamples) *nsamples = nused;
    if (nslow) *nslow = id->nslow;
    rc = 0;
done:
    free(sys);
    free(id);
    free(yn_acc);
    free(used);
    free(zb);
    return rc;
}

static void free_data(vmm_smoothed_run *data, size_t n)
{
    size_t i;
    if (!data) return;
    for (i = 0; i < n; i++) vmm_smoothed_run_free(&data[i]);
}

/* The output-error refinement of res->model (the regression) on the runs' smoothed spans,
 * split into segments of o->oem_segment seconds, with the priors of o->oem_prior_weight. */
static int refine(vmm_identify_result *res, const vmm_ship *ship, const vmm_run *const *runs,
                  const char *const *names, size_t nruns, const vmm_identify_opts *o, vmm_err *err)
{
    enum { NAME = 160 };
    vmm_oem_span *spans = NULL;
    size_t *run_of = NULL, nspans = 0, cap = 0, r, q;
    char *snames = NULL;
    vmm_model_cov *mc = NULL;
    vmm_oem_opts oo;
    double U = (double)ship->speed, L = (double)ship->L, *acc = NULL, *rsm = NULL;
    int rc = -1, pass;
    vmm_oem_opts_default(&oo);
    oo.max_iter = o->oem_max_iter;
    oo.sigma_pos = o->later.e_pos / 3;
    oo.sigma_psi = o->later.e_psi / 3 * VMM_PI_D / 180;
    oo.progress = o->progress;
    oo.free_masses = o->oem_free_masses;
    oo.stability_min = o->oem_stability_min;
    oo.stability_sigma = o->oem_stability_sigma;
    oo.psi_weight = o->oem_psi_weight;
    oo.run_weight = o->oem_run_weight;
    oo.r_weight = o->oem_r_weight;
    oo.sigma_r = 0.02 * U / L; /* the smoother keeps no variance: the initial-state prior's r sigma */
    if (o->captive && o->oem_captive && res->ncaptive) {
        int d;
        oo.captive = o->captive;
        oo.captive_thrust = o->captive_thrust;
        for (d = 0; d < 3; d++) {
            if (!(res->captive_s2free[d] > 0))
                return vmm_err_set(err, "hybrid output error: the free-running residual variance of %c is %g",
                                   "XYN"[d], res -> captive_s2free[d]);
            oo.captive_info[d] = (isnan(o->oem_captive_weight) ? res->captive_w[d] : o->oem_captive_weight) /
                                 res->captive_s2free[d];
        }
    }
    oo.threads = o->oem_threads;
    oo.max_step = o->oem_step;
    if (!(o->oem_prior_weight >= 0) || !(o->oem_segment >= 0))
        return vmm_err_set(err, "output-error refinement: prior weight %g, segment %g s: must be >= 0",
                           o->oem_prior_weight, o->oem_segment);
    if (o->oem_segment > 0 && o->oem_segment < 1)
        return vmm_err_set(err, "output-error refinement: segment %g s: 0 (whole runs) or at least 1 s",
                           o->oem_segment);
    if (o->oem_r_weight > 0) { /* the smoothed yaw rate, passed down with the spans */
        size_t ns = 0, i, k = 0;
        for (r = 0; r < nruns; r++) ns += res->data[r].n;
        if (!(rsm = malloc((ns ? ns : 1) * sizeof *rsm))) return vmm_err_set(err, "out of memory");
        for (r = 0; r < nruns; r++)
            for (i = 0; i < res->data[r].n; i++) rsm[k++] = (double)VMM_STATE_AT(res->data[r].x, i)[VMM_R];
    }
    /* the spans: pass 0 counts, pass 1 fills */
    for (pass = 0; pass < 2; pass++) {
        nspans = 0;
        for (r = 0; r < nruns; r++) {
            const vmm_smoothed_run *dd = &res->data[r];
            size_t i0 = 0;
            while (i0 < dd->n) {
                size_t i1 = dd->n;
                if (o->oem_segment > 0) {
                    for (i1 = i0; i1 < dd->n && dd->t[i1] < dd->t[i0] + o->oem_segment; i1++) {}
                    /* a rest shorter than half a segment joins this one */
                    if (i1 < dd->n && dd->t[dd->n - 1] - dd->t[i1] < 0.5 * o->oem_segment) i1 = dd->n;
                }
                if (pass) {
                    vmm_oem_span *sp = &spans[nspans];
                    int j;
                    memset(sp, 0, sizeof *sp);
                    sp->run = runs[r];
                    if (o->oem_segment > 0) {
                        snprintf(snames + NAME * nspans, NAME, "%.100s [%.1f s]", names[r], dd->t[i0]);
                        sp->name = snames + NAME * nspans;
                    } else {
                        sp->name = names[r];
                    }
                    sp->t0 = dd->t[i0];
                    sp->t1 = dd->t[i1 - 1];
                    for (j = 0; j < VMM_NX; j++) sp->x_init[j] = (double)VMM_STATE_AT(dd->x, i0)[j];
                    if (o->oem_prior_weight > 0) {
                        sp->x_sigma[VMM_X0] = sp->x_sigma[VMM_Y0] = o->later.e_pos;
                        sp->x_sigma[VMM_PSI] = o->later.e_psi * VMM_PI_D / 180;
                        sp->x_sigma[VMM_U] = sp->x_sigma[VMM_V] = 0.02 * U;
                        sp->x_sigma[VMM_R] = 0.02 * U / L;
                    }
                    if (rsm) {
                        size_t off = 0, q2;
                        for (q2 = 0; q2 < r; q2++) off += res->data[q2].n;
                        sp->r_t = dd->t + i0;
                        sp->r_meas = rsm + off + i0;
                        sp->r_n = i1 - i0;
                    }
                    run_of[nspans] = r;
                }
                nspans++;
                i0 = i1;
            }
        }
        if (!pass) {
            cap = nspans;
            spans = calloc(cap, sizeof *spans);
            run_of = calloc(cap, sizeof *run_of);
            snames = calloc(cap, NAME);
            if (!spans || !run_of || !snames) {
                vmm_err_set(err, "out of memory");
                goto done;
            }
        }
    }
    if (o->oem_prior_weight > 0) {
        if (!(mc = malloc(sizeof *mc))) {
            vmm_err_set(err, "out of memory");
            goto done;
        }
        vmm_model_cov_from_result(mc, res); /* not yet refined: the regressions' covariance */
        oo.prior_cov = mc->cov;
        oo.prior_weight = o->oem_prior_weight;
        /* vmm_model_cov keeps the n x n matrix with stride n: as the refinement reads it */
    }
    if (o->progress)
        fprintf(stderr, "output-error refinement of the %s on %zu runs (%zu spans), prior weight %g\n",
                vmm_model_kind_name(o->kind), nruns, nspans, o->oem_prior_weight);
    if (vmm_oem_refine(&res->oem, ship, &res->model, o->thrust_source, spans, nspans, &oo, err)) goto done;
    res->model = res->oem.model;
    res->refined = 1;
    /* per run: the RMSE over its spans */
    res->oem_rmse_start = calloc(nruns, sizeof(double));
    res->oem_rmse = calloc(nruns, sizeof(double));
    acc = calloc(3 * nruns, sizeof(double));
    if (!res->oem_rmse_start || !res->oem_rmse || !acc) {
        vmm_err_set(err, "out of memory");
        goto done;
    }
    for (q = 0; q < nspans; q++) {
        double n = (double)res->oem.npos[q];
        if (isnan(res->oem.rmse[q])) continue; /* dropped */
        acc[3 * run_of[q]] += n * res->oem.rmse_start[q] * res->oem.rmse_start[q];
        acc[3 * run_of[q] + 1] += n * res->oem.rmse[q] * res->oem.rmse[q];
        acc[3 * run_of[q] + 2] += n;
    }
    for (r = 0; r < nruns; r++) {
        res->oem_rmse_start[r] = acc[3 * r + 2] > 0 ? sqrt(acc[3 * r] / acc[3 * r + 2]) : NAN;
        res->oem_rmse[r] = acc[3 * r + 2] > 0 ? sqrt(acc[3 * r + 1] / acc[3 * r + 2]) : NAN;
    }
    {
        size_t len = strlen(res->warning);
        if (!res->oem.converged && len + 1 < sizeof res->warning)
            len += (size_t)snprintf(
                res->warning + len, sizeof res->warning - len,
                "%sthe output-error refinement stopped at its iteration limit (%d), not converged",
                len ? "; " : "", res->oem.iterations);
        if (res->oem.nsign && len + 1 < sizeof res->warning)
            len += (size_t)snprintf(res->warning + len, sizeof res->warning - len,
                                    "%sthe output-error refinement changed the sign of %.160s",
                                    len ? "; " : "", res->oem.sign_changes);
        if (res->oem.ndropped && len + 1 < sizeof res->warning)
            snprintf(res->warning + len, sizeof res->warning - len,
                     "%soutput-error refinement: %zu segments dropped (their simulation fails): %.120s",
                     len ? "; " : "", res->oem.ndropped, res->oem.dropped);
    }
    rc = 0;
done:
    free(rsm);
    free(acc);
    free(mc);
    free(spans);
    free(run_of);
    free(snames);
    return rc;
}

/* The first coefficient of m with |c| >= VMM_PARAMS_COEF_MAX (the parameter files' plausibility
   bound) or not finite, as "NAME = VALUE" into buf: 1; else 0. */
/* The regressions' run weights of o into res->run_w (NULL: every sample 1, the default), from
 * the smoothed runs' sample counts (after the trim). -1 with err. */
static int run_weights(vmm_identify_result *res, const vmm_identify_opts *o, const char *const *names,
                       vmm_err *err)
{
    size_t r, n = res->nruns, ntot = 0;
    if (!o->run_weights && o->run_weight == VMM_OEM_RUN_WEIGHT_SAMPLES) return 0;
    if (o->run_weight != VMM_OEM_RUN_WEIGHT_SAMPLES && o->run_weight != VMM_OEM_RUN_WEIGHT_EQUAL)
        return vmm_err_set(err, "run weight %d: samples (0) or equal (1)", o->run_weight);
    if (!(res->run_w = malloc(n * sizeof *res->run_w))) return vmm_err_set(err, "out of memory");
    for (r = 0; r < n; r++) ntot += res->data[r].n;
    for (r = 0; r < n; r++) {
        double w = o->run_weights ? o->run_weights[r] : (double)ntot / ((double)n * (double)res->data[r].n);
        if (!(w > 0) || !isfinite(w))
            return vmm_err_set(err, "%s: run weight %g: must be a positive number", names[r], w);
        res->run_w[r] = w;
    }
    return 0;
}

static int implausible_coef(char *buf, size_t size, const vmm_model *m)
{
    int d;
    size_t k;
    for (d = 0; d < 3; d++) {
        const vmm_real *c = vmm_model_coef_c(m, (vmm_dof)d);
        for (k = 0; k < vmm_model_nterms(m, (vmm_dof)d); k++)
            if (!(fabs((double)c[k]) < VMM_PARAMS_COEF_MAX)) {
                char nm[64] = "?";
                vmm_model_term_name(nm, sizeof nm, m, (vmm_dof)d, k);
                snprintf(buf, size, "%s = %.6g", nm, (double)c[k]);
                return 1;
            }
    }
    return 0;
}

int vmm_identify(vmm_identify_result *res, const vmm_ship *ship, const vmm_run *const *runs,
                 const char *const *names, size_t nruns, const vmm_identify_opts *o, vmm_err *err)
{
    vmm_model init, fmodel, tmp, target;
    vmm_regress_extra ex, fex; /* the target's regressions; the filter model's (its run weights only) */
    char fdropped[256] = "", bad[96] = "";
    int need_thrust;
    vmm_lsq_result *treg = NULL;
    vmm_system *sys = NULL;
    vmm_status st;
    size_t r;
    double *h_median = NULL; /* [nruns] each run's median sample interval once found, else 0 */
    regress_ws ws = {NULL, 0, 0, NULL, NULL, NULL, 0, 0};
    vmm_system *share_sys = NULL;
    int pass, rc = -1;
    double t0;
    if (vmm_identify_opts_check(o, err)) return -1;
    if (nruns == 0) return vmm_err_set(err, "no runs given");
    vmm_identify_result_free(res);
    vmm_identify_result_init(res);
    if (o->initial) {
        init = *o->initial;
    } else {
        st = vmm_brix(&init, ship, o->xudot_sign);
        if (st != VMM_OK) return vmm_err_set(err, "semi-empirical model: %s", vmm_status_str(st));
    }
    fmodel = init;
    if (vmm_identify_target(&target, ship, o, err)) return -1;
    /* the controls the regressions will need (the pass-1 filter model may need less) */
    {
        vmm_model fk;
        need_thrust = vmm_model_uses_thrust(&target) ||
                      (vmm_model_init(&fk, o->filter_kind, ship) == VMM_OK && vmm_model_uses_thrust(&fk));
    }
    res->data = calloc(nruns, sizeof *res->data);
    h_median = calloc(nruns, sizeof *h_median); /* NULL: each pass finds it again */
    ws.memo = malloc(sizeof *ws.memo);          /* NULL: each regression reduces again */
    if (ws.memo) ws.memo->n = 0;
    {
        size_t ntot = 0;
        for (r = 0; r < nruns; r++) ntot += runs[r]->n; /* at least the smoothed samples */
        share_sys = malloc(sizeof *share_sys);          /* NULL: nothing shared */
        ws.share_st = malloc((ntot ? ntot : 1) * sizeof *ws.share_st);
        ws.share_cap = ws.share_st ? ntot : 0;
    }
    treg = malloc(3 * sizeof *treg);
    sys = malloc(sizeof *sys);
    if (!res->data || !treg || !sys) {
        vmm_err_set(err, "out of memory");
        goto done;
    }
    res->nruns = nruns;
    memset(&ex, 0, sizeof ex);
    ex.captive = o->captive;
    ex.captive_thrust = o->captive_thrust;
    ex.weight = o->captive_weight;
    /* a custom model is its term list already (vmm_identify_target: the named terms and the
       partners their ties bring, e.g. Ndelta for a tied Ydelta): selecting from it again would
       fix those partners at 0 */
    ex.free_terms = o->kind == VMM_CUSTOM ? NULL : o->free_terms;
    ex.target = &target;
    memset(&fex, 0, sizeof fex);
    for (pass = 1; pass <= o->passes; pass++) {
        const vmm_filter_settings *s = pass == 1 ? &o->first : &o->later;
        fmodel.rudder_delay =
            (vmm_real)o->rudder_delay; /* filter and regression see the same delayed rudder */
        st = vmm_system_init(sys, ship, &fmodel, o->thrust_source);
        if (st != VMM_OK) {
            vmm_err_set(err, "pass %d: filter model (%s): %s", pass, vmm_model_kind_name(fmodel.kind),
                        vmm_status_str(st));
            goto done;
        }
        t0 = vmm_wall_seconds();
        free_data(res->data, nruns);
        for (r = 0; r < nruns; r++) {
            if (o->progress)
                fprintf(stderr, "pass %d/%d: filtering %s (%zu/%zu) with the %s\n", pass, o->passes, names[r],
                        r + 1, nruns, vmm_model_kind_name(fmodel.kind));
            double hr = 0;
            if (smoothed_run_filter_h(&res->data[r], runs[r], names[r], sys, s, o->trim, o->acc_span,
                                      need_thrust, h_median ? h_median[r] : 0, &hr, err)) {
                vmm_err_prefix(err, "pass %d", pass);
                goto done;
            }
            /* the median interval of the run, for the later passes (the same times) */
            if (h_median && !(s->h > 0)) h_median[r] = hr;
        }
        res->t_filter += vmm_wall_seconds() - t0;
        res->filter_model = fmodel;
        if (pass == 1 && run_weights(res, o, names, err)) goto done;
        ex.run_w = fex.run_w = res->run_w;
        t0 = vmm_wall_seconds();
        if (o->progress)
            fprintf(stderr, "pass %d/%d: regression (%s)\n", pass, o->passes,
                    vmm_model_kind_name(target.kind));
        if (pass < o->passes && o->filter_kind != o->kind && share_sys && ws.share_st) {
            /* the target's samples taken from the filter model's (computed once for both, when
               its terms include the target's), the same added masses as the regressions' */
            vmm_model fk;
            ws.share = NULL;
            if (vmm_model_init(&fk, o->filter_kind, ship) == VMM_OK) {
                vmm_model_copy_added_masses(&fk, &init);
                if (vmm_system_init(share_sys, ship, &fk, o->thrust_source) == VMM_OK) ws.share = share_sys;
            }
            ws.share_filled = 0;
        }
        if (!ws.tab_want) {
            /* the table for the largest of the regressions to come, allocated once */
            vmm_model fk;
            size_t ntot = 0, ns = vmm_invdyn_sample_size(&target);
            for (r = 0; r < nruns; r++) ntot += res->data[r].n;
            if (o->passes > 1 && o->filter_kind != o->kind &&
                vmm_model_init(&fk, o->filter_kind, ship) == VMM_OK && vmm_invdyn_sample_size(&fk) > ns)
                ns = vmm_invdyn_sample_size(&fk);
            ws.tab_want = ntot * ns;
        }
        if (regress_impl(&res->model, res->reg, res->r2, &res->nsamples, &res->nslow, ship, o->kind, &init,
                         o->thrust_source, res->data, nruns, o->rank_tol, o->drop_collinear, res->dropped,
                         sizeof res->dropped, &ex, &ws, err)) {
            regress_err_line(err, res->data, runs, names, nruns);
            vmm_err_prefix(err, "pass %d", pass);
            goto done;
        }
        res->model.rudder_delay = (vmm_real)o->rudder_delay;
        if (o->captive) {
            res->ncaptive = o->captive->n;
            memcpy(res->captive_w, ex.w_used, sizeof res->captive_w);
            memcpy(res->captive_s2free, ex.s2_free, sizeof res->captive_s2free);
            memcpy(ex.w_prev, ex.w_next, sizeof ex.w_prev); /* the next pass's weights */
        }
        if (pass < o->passes) {
            if (o->filter_kind == o->kind) {
                fmodel = res->model;
            } else if (regress_impl(&tmp, treg, NULL, NULL, NULL, ship, o->filter_kind, &init,
                                    o->thrust_source, res->data, nruns, o->rank_tol, 1, fdropped,
                                    sizeof fdropped, res->run_w ? &fex : NULL, &ws, err)) {
                snprintf(res->warning, sizeof res->warning,
                         "pass %d: the %s could not be identified for filtering (%.120s); filtering with the "
                         "%s instead",
                         pass, vmm_model_kind_name(o->filter_kind), err ? err->msg : "",
                         vmm_model_kind_name(o->kind));
                if (o->progress) fprintf(stderr, "warning: %s\n", res->warning);
                fmodel = res->model;
            } else if (implausible_coef(bad, sizeof bad, &tmp)) {
                /* The regression of the filter model can sit at a collinearity limit where the
                   features it drops flip with the last bits of the states, and leave a model no
                   parameter file would be accepted with (|c| >= VMM_PARAMS_COEF_MAX): never filter
                   with it. */
                snprintf(res->warning, sizeof res->warning,
                         "pass %d: the %s identified for filtering is implausible (%s, |c| must be below %g "
                         "in prime units); filtering with the %s instead",
                         pass, vmm_model_kind_name(o->filter_kind), bad, VMM_PARAMS_COEF_MAX,
                         vmm_model_kind_name(o->kind));
                if (o->progress) fprintf(stderr, "warning: %s\n", res->warning);
                fmodel = res->model;
            } else {
                fmodel = tmp;
                snprintf(res->filter_dropped, sizeof res->filter_dropped, "%s", fdropped);
            }
        }
        /* (the table is not kept through the next pass's filtering) */
        free(ws.tab);
        ws.tab = NULL;
        ws.tab_cap = ws.tab_want = 0;
        ws.share = NULL;
        ws.share_filled = 0;
        res->t_regress += vmm_wall_seconds() - t0;
    }
    {
        vmm_invdyn_reg *id = malloc(sizeof *id);
        if (!id) {
            vmm_err_set(err, "out of memory");
            goto done;
        }
        if (vmm_system_init(sys, ship, &res->model, o->thrust_source) == VMM_OK &&
            vmm_invdyn_reg_init(id, sys) == VMM_OK) {
            int d;
            for (d = 0; d < 3; d++) {
                res->nfree[d] = id->nfree[d];
                memcpy(res->free_idx[d], id->free_idx[d], sizeof res->free_idx[d]);
            }
        }
        free(id);
    }
    res->regressed = res->model;
    if (o->output_error && refine(res, ship, runs, names, nruns, o, err)) goto done;
    rc = 0;
done:
    free(ws.tab);
    free(ws.memo);
    free(ws.share_st);
    free(share_sys);
    free(h_median);
    free(treg);
    free(sys);
    if (rc) vmm_identify_result_free(res);
    return rc;
}

void vmm_identify_fprint_table(FILE *f, const vmm_model *model)
{
    int d;
    size_t k;
    fprintf(f, "# %s coefficients (prime units)\n", vmm_model_kind_name(model->kind));
    fprintf(f, "%-18s %14s %12s %12s\n", "name", "value", "se", "value*1000");
    for (d = 0; d < 3; d++) {
        const vmm_real *c = vmm_model_coef_c(model, (vmm_dof)d);
        const vmm_real *se = vmm_model_se_c(model, (vmm_dof)d);
        const unsigned char *fl = vmm_model_flags_c(model, (vmm_dof)d);
        size_t n = vmm_model_nterms(model, (vmm_dof)d);
        for (k = 0; k < n; k++) {
            char name[VMM_NAME_MAX];
            if (vmm_model_term_name(name, sizeof name, model, (vmm_dof)d, k) != VMM_OK) continue;
            fprintf(f, "%-18s %14.6e %12.4e %12.4f%s\n", name, (double)c[k], (double)se[k],
                    1000.0 * (double)c[k],
                    fl[k] == VMM_TERM_FIXED  ? "  fixed"
                    : fl[k] == VMM_TERM_TIED ? "  tied"
                                             : "");
        }
    }
}

/* The free terms and their order from vmm_model_cov_from_se, the matrix from the result. */
void vmm_model_cov_from_result(vmm_model_cov *mc, const vmm_identify_result *res)
{
    int d;
    size_t i, j, n;
    vmm_model_cov_from_se(mc, &res->model);
    n = mc->n;
    memset(mc->cov, 0, n * n * sizeof *mc->cov);
    if (res->refined) {
        if (res->oem.ncoef != n) return; /* cannot happen: the same free terms */
        memcpy(mc->cov, res->oem.cov, n * n * sizeof *mc->cov);
        return;
    }
    for (d = 0; d < 3; d++) {
        size_t p = res->reg[d].p, off = vmm_model_cov_pos(mc, (vmm_dof)d, 0);
        if (p != mc->nfree[d]) continue; /* cannot happen for a solved result */
        for (i = 0; i < p; i++)
            for (j = 0; j < p; j++) mc->cov[(off + i) * n + off + j] = (double)res->reg[d].cov[i * p + j];
    }
}
