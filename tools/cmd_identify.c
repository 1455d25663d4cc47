/* tools/cmd_identify.c -- `vmm identify`: the whole identification procedure (method.md sec. 9). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cmds.h"
#include "vmm/host/identify.h"
#include "vmm/host/io.h"
#include "vmm/host/run.h"
#include "vmm/host/captive.h"

const char vmm_help_identify[] =
    "vmm identify --ship S [--model lvmm|avmm|mavmm] [--initial P] [--passes N] RUN.csv... --out P\n"
    "    the identification procedure (method sec. 9): pass 1 filters and smooths every run\n"
    "    (EKF + RTS) with the semi-empirical LVMM (or --initial P) and the first-pass covariances;\n"
    "    inverse dynamics of all samples of all runs join one regression per dof; later passes\n"
    "    filter with the identified --filter-model (default avmm) and the later-pass covariances.\n"
    "    Prints the coefficient table (name, value, se, value*1000) and writes the parameter file\n"
    "    P with standard errors and the coefficient covariance beside it as P.cov.\n"
    "      --model K               the model to identify: lvmm, avmm or mavmm (default mavmm)\n"
    "      --initial P             parameter file of the pass-1 filter model (default: vmm brix)\n"
    "      --passes N              identification passes (default 2, 1..20)\n"
    "      --filter-model K        model identified to filter passes >= 2 (default avmm)\n"
    "      --covariances wide|refine|wpcc|kvlcc2  filter covariances: wpcc, kvlcc2 the method's\n"
    "                              sec. 7 tables; wide (default) q_u 0.3, q_v 0.3, q_r 1.9, e_pos\n"
    "                              0.05, e_psi 0.5 in both passes (the tables' small process noise\n"
    "                              makes the smoother follow the poor pass-1 model); refine: pass 1\n"
    "                              wide, later passes q_u 0.003, q_v 0.003, q_r 0.019\n"
    "      --output-error          then refine the model by the output-error method: the free\n"
    "                              coefficients and each run's initial state that best fit the\n"
    "                              measured x0, y0, psi when simulated with the measured controls\n"
    "                              (maximum likelihood; se from its Gauss-Newton covariance).\n"
    "                              Resolves the weakly determined terms (X_vr, N_v on zigzags)\n"
    "                              that the regression alone biases (README, Identification)\n"
    "      --oem-iterations N      its iteration limit (default 40)\n"
    "      --first FILE, --later FILE  filter settings files (vmm filter syntax) per pass\n"
    "      --thrust-from-rev       thrust predicted by the ship's propeller model from `rev`\n"
    "      --xudot physical|published  sign of the semi-empirical X_udot (default published)\n"
    "      --drop-collinear        fix features the runs cannot separate at 0 (named) instead\n"
    "                              of failing; terms that u'^2 + v'^2 = 1 makes collinear (AVMM:\n"
    "                              Xuvv Yuuv Yuur Nuuv Nuur ...) are always fixed at 0\n"
    "      --design-out PREFIX     write the final design matrices to PREFIX_{X,Y,N}.csv\n"
    "      --report                multicollinearity report (correlations, VIF, condition\n"
    "                              number, CHOLMOD cross-check) on stdout\n"
    "      --captive CSV           hybrid identification: every static captive test of CSV\n"
    "                              (vmm captive) is one more row of the target model's normal\n"
    "                              equations, label = measured force minus the fixed terms\n"
    "      --captive-weight W      weight of a captive row relative to one free-running sample\n"
    "                              (default: per dof sigma2_free / sigma2_captive, the residual\n"
    "                              variances of the two sources in the previous pass)\n"
    "      --captive-open-water CSV  the captive tests' own open-water curve (J, Kt)\n"
    "      --trim T                leave out the samples within T s of a run's ends (default 1)\n"
    "      --acc-span T            accelerations: central differences over +-T/2 s (default 0.1)\n"
    "      --terms \"T1 T2 ...\"     only these terms of --model are free, the others fixed at 0\n"
    "                              (e.g. --model avmm --terms \"<the MAVMM's> Yvvv Nvvv\")\n"
    "      progress goes to standard error when it is a terminal";

static int usage_err(const char *msg, const char *arg)
{
    fprintf(stderr, "vmm identify: %s%s%s\n(see vmm help identify)\n", msg, arg ? " " : "", arg ? arg : "");
    return 2;
}

int vmm_cmd_identify(int argc, char **argv)
{
    const char *ship_path = NULL, *out = NULL, *initial = NULL, *first = NULL, *later = NULL;
    const char *preset = "wide", *design = NULL, *captive = NULL, *cap_ow = NULL;
    vmm_captive *cap = NULL;
    int report = 0, i, rc = 1;
    size_t nruns = 0, r;
    vmm_identify_opts o;
    vmm_ship ship;
    vmm_model init;
    vmm_err err = {{0}};
    vmm_run *runs = NULL;
    const vmm_run **rp = NULL;
    const char **names = NULL;
    vmm_identify_result *res = NULL;

    vmm_identify_opts_default(&o);
    names = calloc((size_t)argc, sizeof *names);
    if (!names) return 1;
    for (i = 1; i < argc; i++) {
        const char *a = argv[i];
        int has = i + 1 < argc;
        if (!strcmp(a, "--ship") && has) ship_path = argv[++i];
        else if (!strcmp(a, "--out") && has) out = argv[++i];
        else if (!strcmp(a, "--initial") && has) initial = argv[++i];
        else if (!strcmp(a, "--first") && has) first = argv[++i];
        else if (!strcmp(a, "--later") && has) later = argv[++i];
        else if (!strcmp(a, "--covariances") && has) preset = argv[++i];
        else if (!strcmp(a, "--design-out") && has) design = argv[++i];
        else if (!strcmp(a, "--captive") && has) captive = argv[++i];
        else if (!strcmp(a, "--captive-open-water") && has) cap_ow = argv[++i];
        else if (!strcmp(a, "--terms") && has) o.free_terms = argv[++i];
        else if ((!strcmp(a, "--trim") || !strcmp(a, "--acc-span")) && has) {
            char *end;
            double v = strtod(argv[++i], &end);
            if (*end || !(v >= 0) || v > 1e6) {
                free(names);
                return usage_err("expected a number of seconds >= 0, got", argv[i]);
            }
            if (a[2] == 't') o.trim = v;
            else o.acc_span = v;
        } else if (!strcmp(a, "--captive-weight") && has) {
            char *end;
            double w = strtod(argv[++i], &end);
            if (*end || !(w > 0) || w > 1e12) {
                free(names);
                return usage_err("--captive-weight: expected a positive number, got", argv[i]);
            }
            o.captive_weight = w;
        }
        else if (!strcmp(a, "--model") && has) {
            if (vmm_model_kind_parse(&o.kind, argv[++i]) != VMM_OK) {
                free(names);
                return usage_err("--model: expected lvmm, avmm or mavmm, got", argv[i]);
            }
        } else if (!strcmp(a, "--filter-model") && has) {
            if (vmm_model_kind_parse(&o.filter_kind, argv[++i]) != VMM_OK) {
                free(names);
                return usage_err("--filter-model: expected lvmm, avmm or mavmm, got", argv[i]);
            }
        } else if (!strcmp(a, "--passes") && has) {
            char *end;
            long p = strtol(argv[++i], &end, 10);
            if (*end || p < 1 || p > 20) {
                free(names);
                return usage_err("--passes: expected a whole number 1..20, got", argv[i]);
            }
            o.passes = (int)p;
        } else if (!strcmp(a, "--xudot") && has) {
            const char *v = argv[++i];
            if (!strcmp(v, "physical")) o.xudot_sign = VMM_XUDOT_PHYSICAL;
            else if (!strcmp(v, "published")) o.xudot_sign = VMM_XUDOT_PUBLISHED;
            else {
                free(names);
                return usage_err("--xudot: expected physical or published, got", v);
            }
        } else if (!strcmp(a, "--thrust-from-rev")) o.thrust_source = VMM_THRUST_FROM_REV;
        else if (!strcmp(a, "--report")) report = 1;
        else if (!strcmp(a, "--drop-collinear")) o.drop_collinear = 1;
        else if (!strcmp(a, "--output-error")) o.output_error = 1;
        else if (!strcmp(a, "--oem-iterations") && has) {
            char *end;
            long p = strtol(argv[++i], &end, 10);
            if (*end || p < 1 || p > 1000) {
                free(names);
                return usage_err("--oem-iterations: expected a whole number 1..1000, got", argv[i]);
            }
            o.oem_max_iter = (int)p;
        }
        else if (a[0] == '-' && a[1] == '-') {
            free(names);
            return usage_err("unknown option or missing value:", a);
        } else names[nruns++] = a;
    }
    if (!ship_path) { free(names); return usage_err("--ship is required", NULL); }
    if (!out) { free(names); return usage_err("--out is required", NULL); }
    if (nruns == 0) { free(names); return usage_err("no run files given", NULL); }
    o.progress = isatty(2);

    if (vmm_ship_read(&ship, ship_path, &err)) goto fail;
    if (vmm_identify_opts_ship_preset(&o, preset, &err)) goto fail;
    if (first && vmm_filter_settings_read(&o.first, first, &err)) goto fail;
    if (later && vmm_filter_settings_read(&o.later, later, &err)) goto fail;
    if (vmm_filter_settings_check(&o.first, &err) || vmm_filter_settings_check(&o.later, &err)) goto fail;
    if (initial) {
        if (vmm_params_read(&init, &ship, initial, &err)) goto fail;
        o.initial = &init;
    }
    if (captive) {
        cap = malloc(sizeof *cap);
        if (!cap) { vmm_err_set(&err, "out of memory"); goto fail; }
        if (vmm_captive_read(cap, captive, &err)) goto fail;
        if (cap_ow && vmm_captive_open_water(cap, cap_ow, &err)) goto fail;
        o.captive = cap;
    }
    runs = calloc(nruns, sizeof *runs);
    rp = calloc(nruns, sizeof *rp);
    res = malloc(sizeof *res);
    if (!runs || !rp || !res) { vmm_err_set(&err, "out of memory"); goto fail; }
    vmm_identify_result_init(res);
    for (r = 0; r < nruns; r++) vmm_run_init(&runs[r]);
    for (r = 0; r < nruns; r++) {
        if (vmm_run_read(&runs[r], names[r], &err)) goto fail;
        rp[r] = &runs[r];
    }
    if (vmm_identify(res, &ship, rp, names, nruns, &o, &err)) goto fail;
    if (res->warning[0]) fprintf(stderr, "vmm identify: warning: %s\n", res->warning);
    if (res->dropped[0])
        printf("# fixed at 0 as collinear (u'^2 + v'^2 = 1%s): %s\n",
               o.drop_collinear ? ", or inseparable in these runs" : "", res->dropped);
    if (res->filter_dropped[0] && o.passes > 1)
        printf("# the %s used for filtering has these terms fixed at 0 (collinear): %s\n",
               vmm_model_kind_name(res->filter_model.kind), res->filter_dropped);
    vmm_identify_fprint_table(stdout, &res->model);
    if (res->ncaptive)
        printf("# hybrid: %zu captive rows, weights X %.6g Y %.6g N %.6g (relative to one free-running sample)\n",
               res->ncaptive, res->captive_w[0], res->captive_w[1], res->captive_w[2]);
    printf("# %zu samples from %zu runs (%zu below the minimum speed), %d passes, regression force R^2 X %.6f Y %.6f N %.6f\n",
           res->nsamples, nruns, res->nslow, o.passes, res->r2[0], res->r2[1], res->r2[2]);
    if (res->refined) {
        const vmm_oem_result *q = &res->oem;
        printf("# output-error refinement: %d iterations%s, %zu observations, %zu parameters, J/n %.6f -> %.6f "
               "(sigma2 %.6f), %.2f s\n", q->iterations, q->converged ? "" : " (iteration limit, not converged)",
               q->nobs, q->nparam, q->cost_start / (double)q->nobs, q->cost / (double)q->nobs, q->sigma2, q->seconds);
        for (r = 0; r < nruns; r++)
            printf("#   %s: simulated position RMSE %.4f m with the regression's model, %.4f m refined\n", names[r],
                   q->rmse_start[r], q->rmse[r]);
        if (!q->converged)
            fprintf(stderr, "vmm identify: warning: the output-error refinement stopped at its iteration limit (%d)\n",
                    q->iterations);
    }
    if (report && vmm_collinearity_report(stdout, res, &ship, o.thrust_source, o.rank_tol, &err)) goto fail;
    if (design && vmm_identify_dump_design(design, res, &ship, o.thrust_source, &err)) goto fail;
    if (vmm_params_write(&res->model, out, &err)) goto fail;
    {
        char cpath[4096];
        vmm_model_cov mc;
        snprintf(cpath, sizeof cpath, "%s.cov", out);
        vmm_model_cov_from_result(&mc, res);
        if (vmm_model_cov_write(&mc, &res->model, cpath, &err)) goto fail;
    }
    rc = 0;
    goto cleanup;
fail:
    fprintf(stderr, "vmm identify: %s\n", err.msg);
    rc = 1;
cleanup:
    if (runs)
        for (r = 0; r < nruns; r++) vmm_run_free(&runs[r]);
    if (res) vmm_identify_result_free(res);
    free(res);
    free(runs);
    free(rp);
    free(names);
    free(cap);
    return rc;
}
