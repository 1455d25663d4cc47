/* tools/cmd_filter.c -- `vmm filter`: EKF + RTS (or the low-pass baseline) over a run file. */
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
            if (t[k].e.thrust && c[k] != 0) return 1;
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

int vmm_cmd_filter(int argc, char **argv)
{
    const char *ship_path = NULL, *params_path = NULL, *run_path = NULL, *out_path = NULL;
    const char *settings_path = NULL, *plot_path = NULL, *cov = NULL;
    double lowpass = 0;
    int thrust_from_rev = 0, forward_only = 0, rk4 = 0, p0 = -1, have_lowpass = 0, pass, rc = 1;
    opt_list pos = {NULL, 0};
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
    /* Two passes over the same table: the first finds --settings; the settings file is read
       and the second pass lets the other options override it. */
    for (pass = 0; pass < 2; pass++) {
        const opt_spec spec[] = {{"--settings", OPT_STR, &settings_path, NULL, 0, 0, NULL},
                                 {"--covariances", OPT_STR, &cov, NULL, 0, 0, NULL},
                                 {"--ship", OPT_STR, &ship_path, NULL, 0, 0, NULL},
                                 {"--params", OPT_STR, &params_path, NULL, 0, 0, NULL},
                                 {"--out", OPT_STR, &out_path, NULL, 0, 0, NULL},
                                 {"--plot", OPT_STR, &plot_path, NULL, 0, 0, NULL},
                                 {"--forward-only", OPT_FLAG, &forward_only, NULL, 0, 0, NULL},
                                 {"--rk4", OPT_FLAG, &rk4, NULL, 0, 0, NULL},
                                 {"--thrust-from-rev", OPT_FLAG, &thrust_from_rev, NULL, 0, 0, NULL},
                                 {"--lowpass", OPT_REAL, &lowpass, &have_lowpass, -HUGE_VAL, HUGE_VAL, NULL},
                                 {"--q-u", OPT_REAL, &s.q_u, NULL, -HUGE_VAL, HUGE_VAL, NULL},
                                 {"--q-v", OPT_REAL, &s.q_v, NULL, -HUGE_VAL, HUGE_VAL, NULL},
                                 {"--q-r", OPT_REAL, &s.q_r, NULL, -HUGE_VAL, HUGE_VAL, NULL},
                                 {"--e-pos", OPT_REAL, &s.e_pos, NULL, -HUGE_VAL, HUGE_VAL, NULL},
                                 {"--e-psi", OPT_REAL, &s.e_psi, NULL, -HUGE_VAL, HUGE_VAL, NULL},
                                 {"--h", OPT_REAL, &s.h, NULL, -HUGE_VAL, HUGE_VAL, NULL},
                                 {"--gate", OPT_REAL, &s.gate, NULL, -HUGE_VAL, HUGE_VAL, NULL},
                                 {"--n-init", OPT_INT, &s.n_init, NULL, 1, 1000000, NULL},
                                 {"--p0", OPT_CHOICE, &p0, NULL, 0, 0, "data|method"},
                                 OPT_END};
        const opt_spec *const tables[] = {spec, NULL};
        if (pass == 1) {
            if (!settings_path && !cov) break;
            vmm_filter_settings_default(&s);
            if (cov && apply_covariances(&s, cov, &err)) {
                fprintf(stderr, "vmm filter: --covariances: %s\n", err.msg);
                opts_list_free(&pos);
                return 1;
            }
            if (settings_path && vmm_filter_settings_read(&s, settings_path, &err)) {
                fprintf(stderr, "vmm filter: %s\n", err.msg);
                opts_list_free(&pos);
                return 1;
            }
        }
        opts_list_free(&pos);
        if (opts_list_alloc(&pos, "filter", argc)) return 1;
        rc = opts_parse("filter", vmm_help_filter, tables, argc, argv, 1, &pos, 0);
        if (rc) {
            opts_list_free(&pos);
            return rc == OPTS_HELP ? 0 : 2;
        }
    }
    rc = 1;
    if (forward_only) s.forward_only = 1;
    if (rk4) s.rk4 = 1;
    if (p0 >= 0) s.p0 = p0 == 1 ? VMM_P0_METHOD : VMM_P0_DATA;
    run_path = pos.n > 0 ? pos.v[0] : NULL;
    if (pos.n > 1) {
        opts_usage("filter", "more than one run file: %s", pos.v[1]);
        opts_list_free(&pos);
        return 2;
    }
    opts_list_free(&pos);
    if (!run_path) return opts_usage("filter", "no run file given ('-': standard input)");
    if (!out_path) return opts_usage("filter", "--out is required");
    if (!have_lowpass && (!ship_path || !params_path))
        return opts_usage("filter", "--ship and --params are required (or --lowpass HZ)");
    if (have_lowpass && !(lowpass > 0)) return opts_usage("filter", "--lowpass must be > 0");
    if (vmm_filter_settings_check(&s, &err)) {
        fprintf(stderr, "vmm filter: %s\n", err.msg);
        return 2;
    }

    {
        const char *ins[4];
        ins[0] = run_path; ins[1] = ship_path; ins[2] = params_path; ins[3] = settings_path;
        if (vmm_check_output_not_input(out_path, ins, 4, &err)) {
            fprintf(stderr, "vmm filter: %s\n", err.msg);
            return 2;
        }
    }
    if (vmm_run_read(&run, opts_in_path(run_path), &err)) goto fail;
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
    /* the parameter file's rudder delay: the filter's controls use delta(t - T) */
    if (lowpass == 0 && vmm_run_delay_rudder(c, &run, run_path, (double)sys.model.rudder_delay, &err)) goto fail;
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
    /* the NIS of a filter whose covariances fit the data averages the measurement count */
    if (lowpass == 0 && res.rows_mean > 0 &&
        (res.nis_mean > 2 * res.rows_mean || res.nis_mean < 0.5 * res.rows_mean))
        fprintf(stderr,
                "vmm filter: hint: the mean NIS %.3g is far from its expected %.2f: the covariances do "
                "not fit this run (%s); try --covariances wide, kvlcc2 or a settings file, or --e-pos, "
                "--e-psi, --q-u, "
                "--q-v, --q-r\n",
                res.nis_mean, res.rows_mean,
                res.nis_mean > res.rows_mean
                    ? "the errors are larger than assumed: raise e_pos, e_psi or q"
                    : "the errors are smaller than assumed: lower e_pos, e_psi or q");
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
