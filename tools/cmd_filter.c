/* tools/cmd_filter.c -- `vmm filter`: EKF + RTS (or the low-pass baseline) over a run file. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cmds.h"
#include "vmm/host/filter.h"
#include "vmm/host/lowpass.h"
#include "vmm/host/io.h"
#include "vmm/host/run.h"
#include "vmm/host/plot.h"
#include "vmm/model.h"
#include "vmm/system.h"

const char vmm_help_filter[] =
    "vmm filter --ship S --params P RUN.csv --out OUT.csv [options]\n"
    "    EKF + RTS smoother (method sec. 7) over a run with the model P; writes time, the\n"
    "    smoothed x0 y0 psi u v r, u_dot v_dot r_dot (central differences of the smoothed\n"
    "    velocities), the covariance diagonal P_x0 P_y0 P_psi P_u P_v P_r, nis, and the run's\n"
    "    delta thrust rev. Summary (accepted/rejected updates, mean NIS) on stderr.\n"
    "    --forward-only      write the EKF estimates (no smoothing)\n"
    "    --lowpass HZ        the low-pass baseline (sec. 12) with cut-off HZ instead of the EKF\n"
    "                        (--ship/--params not needed; P_* columns are NaN)\n"
    "    --settings FILE     'name value' lines: q_u q_v q_r e_pos e_psi h gate rk4\n"
    "                        forward_only n_init p0; command-line options override them\n"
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
    "                        the residuals and NIS (vmm plot filter; FILE .svg or .png)";

static int usage_err(const char *msg, const char *arg)
{
    fprintf(stderr, "vmm filter: %s%s%s\n(see vmm help filter)\n", msg, arg ? " " : "", arg ? arg : "");
    return 2;
}

static int num_arg(double *v, const char *opt, const char *s)
{
    char *end;
    double d;
    if (!s) return usage_err("missing value for", opt);
    d = strtod(s, &end);
    if (end == s || *end || !isfinite(d)) {
        fprintf(stderr, "vmm filter: %s: '%s' is not a finite number\n", opt, s);
        return 2;
    }
    *v = d;
    return 0;
}

static int model_uses_thrust(const vmm_model *m)
{
    int d;
    for (d = 0; d < 3; d++) {
        size_t k, nt = vmm_model_nterms(m, (vmm_dof)d);
        const vmm_term *t = vmm_model_terms(m, (vmm_dof)d);
        const vmm_real *c = vmm_model_coef_c(m, (vmm_dof)d);
        for (k = 0; k < nt; k++)
            if (t[k].e.thrust && c[k] != 0) return 1;
    }
    return 0;
}

int vmm_cmd_filter(int argc, char **argv)
{
    const char *ship_path = NULL, *params_path = NULL, *run_path = NULL, *out_path = NULL;
    const char *settings_path = NULL, *plot_path = NULL;
    double lowpass = 0, v;
    int thrust_from_rev = 0, i, rc = 1;
    vmm_filter_settings s;
    vmm_run run, out;
    vmm_err err;
    vmm_ship ship;
    vmm_model model;
    vmm_system sys;
    vmm_filter_result res;
    double *t = NULL, *z = NULL;
    vmm_controls *c = NULL;
    size_t n, k;

    vmm_filter_settings_default(&s);
    vmm_run_init(&run);
    vmm_run_init(&out);
    vmm_filter_result_init(&res);
    /* the settings file first, so the other options override it */
    for (i = 1; i < argc; i++)
        if (!strcmp(argv[i], "--settings")) {
            if (i + 1 >= argc) return usage_err("missing value for", "--settings");
            settings_path = argv[++i];
        }
    if (settings_path && vmm_filter_settings_read(&s, settings_path, &err)) {
        fprintf(stderr, "vmm filter: %s\n", err.msg);
        return 1;
    }
    for (i = 1; i < argc; i++) {
        const char *a = argv[i], *nx = i + 1 < argc ? argv[i + 1] : NULL;
        if (!strcmp(a, "--settings")) i++;
        else if (!strcmp(a, "--ship")) { if (!nx) return usage_err("missing value for", a); ship_path = nx; i++; }
        else if (!strcmp(a, "--params")) { if (!nx) return usage_err("missing value for", a); params_path = nx; i++; }
        else if (!strcmp(a, "--out")) { if (!nx) return usage_err("missing value for", a); out_path = nx; i++; }
        else if (!strcmp(a, "--plot")) { if (!nx) return usage_err("missing value for", a); plot_path = nx; i++; }
        else if (!strcmp(a, "--forward-only")) s.forward_only = 1;
        else if (!strcmp(a, "--rk4")) s.rk4 = 1;
        else if (!strcmp(a, "--thrust-from-rev")) thrust_from_rev = 1;
        else if (!strcmp(a, "--lowpass")) { if (num_arg(&lowpass, a, nx)) return 2; i++; }
        else if (!strcmp(a, "--q-u")) { if (num_arg(&s.q_u, a, nx)) return 2; i++; }
        else if (!strcmp(a, "--q-v")) { if (num_arg(&s.q_v, a, nx)) return 2; i++; }
        else if (!strcmp(a, "--q-r")) { if (num_arg(&s.q_r, a, nx)) return 2; i++; }
        else if (!strcmp(a, "--e-pos")) { if (num_arg(&s.e_pos, a, nx)) return 2; i++; }
        else if (!strcmp(a, "--e-psi")) { if (num_arg(&s.e_psi, a, nx)) return 2; i++; }
        else if (!strcmp(a, "--h")) { if (num_arg(&s.h, a, nx)) return 2; i++; }
        else if (!strcmp(a, "--gate")) { if (num_arg(&s.gate, a, nx)) return 2; i++; }
        else if (!strcmp(a, "--n-init")) {
            if (num_arg(&v, a, nx)) return 2;
            if (v != floor(v) || v < 1 || v > 1e6) return usage_err("--n-init must be a whole number >= 1, got", nx);
            s.n_init = (int)v;
            i++;
        } else if (!strcmp(a, "--p0")) {
            if (!nx) return usage_err("missing value for", a);
            if (!strcmp(nx, "method")) s.p0 = VMM_P0_METHOD;
            else if (!strcmp(nx, "data")) s.p0 = VMM_P0_DATA;
            else return usage_err("--p0 must be 'method' or 'data', got", nx);
            i++;
        } else if (a[0] == '-' && a[1]) return usage_err("unknown option", a);
        else if (!run_path) run_path = a;
        else return usage_err("more than one run file:", a);
    }
    if (!run_path) return usage_err("no run file given", NULL);
    if (!out_path) return usage_err("--out is required", NULL);
    if (lowpass == 0 && (!ship_path || !params_path)) return usage_err("--ship and --params are required (or --lowpass HZ)", NULL);
    if (lowpass < 0) return usage_err("--lowpass must be > 0", NULL);
    if (vmm_filter_settings_check(&s, &err)) {
        fprintf(stderr, "vmm filter: %s\n", err.msg);
        return 2;
    }

    if (vmm_run_read(&run, run_path, &err)) goto fail;
    {
        static const char *const req[] = {"time", "x0", "y0", "psi", "delta", NULL};
        if (vmm_run_require(&run, run_path, req, &err)) goto fail;
        if (vmm_run_require_finite(&run, run_path, "time", &err)) goto fail;
    }
    n = run.n;
    if (lowpass == 0) {
        if (vmm_ship_read(&ship, ship_path, &err)) goto fail;
        if (vmm_params_read(&model, &ship, params_path, &err)) goto fail;
        if (thrust_from_rev && !ship.has_propeller) {
            vmm_err_set(&err, "%s: --thrust-from-rev needs a ship with a propeller model (kt0 kt1 kt2, wake_*)", ship_path);
            goto fail;
        }
        if (model_uses_thrust(&model)) {
            static const char *const rq[] = {"thrust", NULL}, *const rr[] = {"rev", NULL};
            if (vmm_run_require(&run, run_path, thrust_from_rev ? rr : rq, &err)) {
                vmm_err_prefix(&err, "the model has thrust terms%s", thrust_from_rev ? " (--thrust-from-rev)" : "");
                goto fail;
            }
            if (vmm_run_require_finite(&run, run_path, thrust_from_rev ? "rev" : "thrust", &err)) goto fail;
        }
        {
            vmm_status st = vmm_system_init(&sys, &ship, &model, thrust_from_rev ? VMM_THRUST_FROM_REV : VMM_THRUST_GIVEN);
            if (st != VMM_OK) {
                vmm_err_set(&err, "%s with %s: %s", params_path, ship_path, vmm_status_str(st));
                goto fail;
            }
        }
    }
    if (vmm_run_require_finite(&run, run_path, "delta", &err)) goto fail;
    t = malloc(n * sizeof *t);
    z = malloc(n * 3 * sizeof *z);
    c = malloc(n * sizeof *c);
    if (!t || !z || !c) {
        vmm_err_set(&err, "out of memory");
        goto fail;
    }
    {
        int ct = vmm_run_col(&run, "time"), cx = vmm_run_col(&run, "x0"), cy = vmm_run_col(&run, "y0");
        int cp = vmm_run_col(&run, "psi"), cd = vmm_run_col(&run, "delta");
        int cT = vmm_run_col(&run, "thrust"), cr = vmm_run_col(&run, "rev");
        for (k = 0; k < n; k++) {
            t[k] = VMM_RUN_AT(&run, k, ct);
            z[3 * k] = VMM_RUN_AT(&run, k, cx);
            z[3 * k + 1] = VMM_RUN_AT(&run, k, cy);
            z[3 * k + 2] = VMM_RUN_AT(&run, k, cp);
            c[k].delta = (vmm_real)VMM_RUN_AT(&run, k, cd);
            c[k].thrust = cT >= 0 && isfinite(VMM_RUN_AT(&run, k, cT)) && !thrust_from_rev ? (vmm_real)VMM_RUN_AT(&run, k, cT) : 0;
            c[k].rev = cr >= 0 && isfinite(VMM_RUN_AT(&run, k, cr)) ? (vmm_real)VMM_RUN_AT(&run, k, cr) : 0;
            if (k && !(t[k] > t[k - 1])) {
                vmm_err_set(&err, "%s:%zu: column 'time': %.17g is %s the previous row's %.17g", run_path,
                            vmm_run_line(&run, k), t[k], t[k] == t[k - 1] ? "a duplicate of" : "before", t[k - 1]);
                goto fail;
            }
        }
    }
    if (lowpass > 0) {
        if (vmm_lowpass_run(&res, t, z, n, lowpass, &err)) goto fail_run;
    } else if (vmm_filter_run(&res, t, z, c, n, vmm_system_f, &sys, &s, &err)) {
        goto fail_run;
    }
    if (vmm_filter_output(&out, &res, &run, &err)) goto fail;
    if (vmm_run_write(&out, out_path, &err)) goto fail;
    if (plot_path && vmm_plot_filter_result(&run, run_path, &out, out_path, plot_path, NULL, &err)) goto fail;
    if (lowpass > 0)
        fprintf(stderr, "vmm filter: %zu samples, low-pass %g Hz forward-backward\n", n, lowpass);
    else
        fprintf(stderr,
                "vmm filter: %zu samples, %s%s, h %g s: accepted %lu, rejected %lu, predict-only %lu, "
                "mean NIS %.3f (expected %.2f)\n",
                n, s.forward_only ? "EKF" : "EKF + RTS", s.rk4 ? " (RK4)" : "", res.h, res.n_accepted,
                res.n_rejected, res.n_predict_only, res.nis_mean, res.rows_mean);
    rc = 0;
    goto done;
fail_run:
    /* map "sample k" of the pipeline to the file line */
    vmm_err_prefix_run(&err, run_path, &run);
fail:
    fprintf(stderr, "vmm filter: %s\n", err.msg);
    rc = 1;
done:
    free(t);
    free(z);
    free(c);
    vmm_filter_result_free(&res);
    vmm_run_free(&run);
    vmm_run_free(&out);
    return rc;
}
