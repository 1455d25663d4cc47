/* tools/cmd_identify.c -- `vmm identify`: the whole identification procedure (method.md sec. 9). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cmds.h"
#include "opts.h"
#include "vmm/host/collinearity.h"
#include "vmm/host/identify.h"
#include "vmm/host/montecarlo.h"
#include "vmm/host/io.h"
#include "vmm/host/ofile.h"
#include "vmm/host/version.h"
#include "vmm/host/run.h"
#include "vmm/host/captive.h"

const char vmm_help_identify[] =
    "vmm identify --ship S [--model lvmm|avmm|mavmm|custom] [--initial P] [--passes N] RUN.csv... --out P\n"
    "    the identification procedure (method sec. 9): pass 1 filters and smooths every run\n"
    "    (EKF + RTS) with the semi-empirical LVMM (or --initial P) and the first-pass covariances;\n"
    "    inverse dynamics of all samples of all runs join one regression per dof; later passes\n"
    "    filter with the identified --filter-model (default avmm) and the later-pass covariances.\n"
    "    Prints the coefficient table (name, value, se, value*1000) and writes the parameter file\n"
    "    P with standard errors and the coefficient covariance beside it as P.cov.\n"
    "      --model K               the model to identify: lvmm, avmm, mavmm (default) or custom\n"
    "      --terms \"T1 T2 ...\"     blanks or commas between names. With --model custom: the\n"
    "                              custom model's catalogue terms, in evaluation order (e.g.\n"
    "                              Xu,Xuu,Xvvvv,Xthrust,Yv,Nv,Yvvv,Nvvv,...; README, parameter\n"
    "                              files); with the rudder ties a delta term brings its Y/N pair.\n"
    "                              Otherwise only these terms of --model are free, the others\n"
    "                              fixed at 0 (e.g. --model avmm --terms \"<the MAVMM's> Yvvv Nvvv\")\n"
    "      --add-terms A,B,...     catalogue terms added to the --model's (e.g. Yvvv,Nvvv); its\n"
    "                              fixed and tied rules stay; the result is a custom model\n"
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
    "      --oem-prior-weight W    the regression's estimate and covariance as its MAP prior\n"
    "                              (information W C^-1) and the initial states held to the\n"
    "                              smoother's; default 0: no priors; 1 for real data (docs/oem.md)\n"
    "      --oem-segment T         split every run into segments of T s, each from its own\n"
    "                              smoothed initial state (multiple shooting); default 0: whole runs\n"
    "      --first FILE, --later FILE  filter settings files (vmm filter syntax) per pass\n"
    "      --thrust-from-rev       thrust predicted by the ship's propeller model from `rev`\n"
    "      --xudot physical|published  sign of the semi-empirical X_udot (default published)\n"
    "      --drop-collinear        fix features the runs cannot separate at 0 (named) instead\n"
    "                              of failing; terms that u'^2 + v'^2 = 1 makes collinear (AVMM:\n"
    "                              Xuvv Yuuv Yuur Nuuv Nuur ...) are always fixed at 0\n"
    "      --design-out PREFIX     write the final design matrices to PREFIX_{X,Y,N}.csv\n"
    "      --report                multicollinearity report (correlations, VIF, condition\n"
    "                              number, CHOLMOD cross-check) on stdout, and per term whether\n"
    "                              the runs identify it (VIF <= 10 and |value/se| >= 3; collinear\n"
    "                              above VIF 10, weakly above 1000)\n"
    "      --trim T                leave out the samples within T s of a run's ends (default 1)\n"
    "      --acc-span T            accelerations: central differences over +-T/2 s (default 0.1)\n"
    "      --rudder-delay T        rudder-force delay [s], 0..5: sample k's controls use delta(t_k - T),\n"
    "                              interpolated in the run; written to the parameter file (default 0)\n"
    "      --captive CSV           hybrid identification: every static captive test of CSV\n"
    "                              (vmm captive) is one more row of the target model's normal\n"
    "                              equations, label = measured force minus the fixed terms\n"
    "      --captive-weight W      weight of a captive row relative to one free-running sample\n"
    "                              (default: per dof sigma2_free / sigma2_captive, the residual\n"
    "                              variances of the two sources in the previous pass)\n"
    "      --captive-open-water CSV  the captive tests' own open-water curve (J, Kt)\n"
    "      warnings on stderr (always): a free term with VIF above 1000, and Yv, Nr, Ydelta,\n"
    "      Ndelta with the sign opposite to the method's (Yv, Nr, Ndelta < 0; Ydelta > 0)\n"
    "      the parameter file starts with comments: vmm version, date, ship, runs, this command\n"
    "      line and the thrust mode (vmm predict warns when used with the other thrust source)\n"
    "      progress goes to standard error when it is a terminal\n"
    "    Options take their value as '--name VALUE' or '--name=VALUE'; -h, --help: this text";

/* "vmm CMD ARG ARG ..." of this invocation, for the parameter file's provenance (cut at size). */
static void command_line(char *buf, size_t size, const char *cmd, int argc, char **argv)
{
    size_t o = (size_t)snprintf(buf, size, "vmm %s", cmd);
    int i;
    for (i = 1; i < argc && o + 1 < size; i++) o += (size_t)snprintf(buf + o, size - o, " %s", argv[i]);
}

int vmm_cmd_identify(int argc, char **argv)
{
    const char *ship_path = NULL, *out = NULL, *initial = NULL, *first = NULL, *later = NULL;
    const char *preset = "wide", *design = NULL, *captive = NULL, *cap_ow = NULL;
    vmm_captive *cap = NULL;
    int report = 0, rc = 1;
    size_t nruns = 0, r;
    vmm_identify_opts o;
    vmm_ship ship;
    vmm_model init;
    vmm_err err = VMM_ERR_INIT;
    vmm_run *runs = NULL;
    const vmm_run **rp = NULL;
    const char **names = NULL;
    vmm_identify_result *res = NULL;

    vmm_identify_opts_default(&o);
    {
        const char *model = NULL, *filter_model = NULL;
        static const char *const presets[] = {"wide", "refine", "wpcc", "kvlcc2"};
        int xudot = -1, thrust_from_rev = 0, drop = 0, oe = 0, preset_k = 0;
        opt_list pos;
        const opt_spec spec[] = {
            {"--ship", OPT_STR, &ship_path, NULL, 0, 0, NULL},
            {"--out", OPT_STR, &out, NULL, 0, 0, NULL},
            {"--initial", OPT_STR, &initial, NULL, 0, 0, NULL},
            {"--first", OPT_STR, &first, NULL, 0, 0, NULL},
            {"--later", OPT_STR, &later, NULL, 0, 0, NULL},
            {"--covariances", OPT_CHOICE, &preset_k, NULL, 0, 0, "wide|refine|wpcc|kvlcc2"},
            {"--design-out", OPT_STR, &design, NULL, 0, 0, NULL},
            {"--model", OPT_STR, &model, NULL, 0, 0, NULL},
            {"--add-terms", OPT_STR, &o.add_terms, NULL, 0, 0, NULL},
            {"--filter-model", OPT_STR, &filter_model, NULL, 0, 0, NULL},
            {"--passes", OPT_INT, &o.passes, NULL, 1, 20, NULL},
            {"--xudot", OPT_CHOICE, &xudot, NULL, 0, 0, "physical|published"},
            {"--thrust-from-rev", OPT_FLAG, &thrust_from_rev, NULL, 0, 0, NULL},
            {"--report", OPT_FLAG, &report, NULL, 0, 0, NULL},
            {"--drop-collinear", OPT_FLAG, &drop, NULL, 0, 0, NULL},
            {"--output-error", OPT_FLAG, &oe, NULL, 0, 0, NULL},
            {"--oem-iterations", OPT_INT, &o.oem_max_iter, NULL, 1, 1000, NULL},
            {"--trim", OPT_REAL, &o.trim, NULL, 0, 1e6, NULL},
            {"--acc-span", OPT_REAL, &o.acc_span, NULL, 0, 1e6, NULL},
            {"--rudder-delay", OPT_REAL, &o.rudder_delay, NULL, 0, 5, NULL},
            {"--captive", OPT_STR, &captive, NULL, 0, 0, NULL},
            {"--captive-open-water", OPT_STR, &cap_ow, NULL, 0, 0, NULL},
            {"--captive-weight", OPT_REAL, &o.captive_weight, NULL, 1e-12, 1e12, NULL},
            {"--terms", OPT_STR, &o.free_terms, NULL, 0, 0, NULL},
            {"--oem-prior-weight", OPT_REAL, &o.oem_prior_weight, NULL, 0, 1e12, NULL},
            {"--oem-segment", OPT_REAL, &o.oem_segment, NULL, 0, 1e6, NULL},
            OPT_END};
        const opt_spec *const tables[] = {spec, NULL};
        if (opts_list_alloc(&pos, "identify", argc)) return 1;
        names = pos.v;
        rc = opts_parse("identify", vmm_help_identify, tables, argc, argv, 1, &pos, 0);
        nruns = (size_t)pos.n;
        if (rc) {
            free(names);
            return rc == OPTS_HELP ? 0 : 2;
        }
        rc = 1;
        if (model && vmm_model_kind_parse(&o.kind, model) != VMM_OK) {
            free(names);
            return opts_usage("identify", "option --model '%s': expected lvmm, avmm, mavmm or custom", model);
        }
        if (filter_model && vmm_model_kind_parse(&o.filter_kind, filter_model) != VMM_OK) {
            free(names);
            return opts_usage("identify", "option --filter-model '%s': expected lvmm, avmm or mavmm", filter_model);
        }
        if (o.kind == VMM_CUSTOM && !o.free_terms) {
            free(names);
            return opts_usage("identify", "--model custom needs --terms NAME,NAME,...");
        }
        preset = presets[preset_k];
        if (xudot >= 0) o.xudot_sign = xudot == 0 ? VMM_XUDOT_PHYSICAL : VMM_XUDOT_PUBLISHED;
        if (thrust_from_rev) o.thrust_source = VMM_THRUST_FROM_REV;
        if (drop) o.drop_collinear = 1;
        if (oe) o.output_error = 1;
    }
    if (!ship_path) { free(names); return opts_usage("identify", "--ship is required"); }
    if (!out) { free(names); return opts_usage("identify", "--out is required"); }
    if (opts_is_stdio(out)) {
        free(names);
        return opts_usage("identify", "--out -: the parameter file has its coefficient covariance beside it "
                                      "(P.cov) and the table goes to standard output; give a file name");
    }
    if (nruns == 0) { free(names); return opts_usage("identify", "no run files given"); }
    { /* no output may overwrite an input: P, P.cov and the design dumps against every input */
        const char **in = calloc(nruns + 4, sizeof *in);
        char outs[5][4096];
        int k, bad = 0;
        if (!in) { free(names); fprintf(stderr, "vmm identify: out of memory\n"); return 1; }
        in[0] = ship_path; in[1] = initial; in[2] = first; in[3] = later;
        for (r = 0; r < nruns; r++) in[4 + r] = names[r];
        snprintf(outs[0], sizeof outs[0], "%s", out);
        snprintf(outs[1], sizeof outs[1], "%s.cov", out);
        for (k = 0; k < 3; k++) snprintf(outs[2 + k], sizeof outs[2 + k], "%s_%c.csv", design ? design : "", "XYN"[k]);
        for (k = 0; k < (design ? 5 : 2) && !bad; k++)
            bad = vmm_check_output_not_input(outs[k], in, nruns + 4, &err) != 0;
        free(in);
        if (bad) {
            fprintf(stderr, "vmm identify: %s\n", err.msg);
            free(names);
            return 2;
        }
    }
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
        vmm_oem_opts od;
        vmm_oem_opts_default(&od);
        printf("# output-error converged %d: relative gradient %.2e (tolerance %.0e), relative step %.2e (%.0e); "
               "prior weight %g, %zu spans, %zu dropped; sign changes %zu%s%s\n", q->converged, q->grad_rel, od.gtol,
               q->step_rel, od.xtol, o.oem_prior_weight, q->nruns, q->ndropped, q->nsign, q->nsign ? ": " : "",
               q->sign_changes);
        for (r = 0; r < nruns; r++)
            printf("#   %s: simulated position RMSE %.4f m with the regression's model, %.4f m refined\n", names[r],
                   res->oem_rmse_start[r], res->oem_rmse[r]);
    }
    vmm_identify_warnings(stderr, "vmm identify: ", res, 1000.0);
    if (report && vmm_collinearity_report(stdout, res, &ship, o.thrust_source, o.rank_tol, &err)) goto fail;
    if (design && vmm_identify_dump_design(design, res, &ship, o.thrust_source, &err)) goto fail;
    {
        char proc[2048];
        vmm_provenance prov;
        vmm_model_cov mc;
        command_line(proc, sizeof proc, "identify", argc, argv);
        prov.ship = ship_path;
        prov.runs = names;
        prov.nruns = nruns;
        prov.procedure = proc;
        prov.thrust = o.thrust_source;
        prov.version = vmm_version();
        vmm_model_cov_from_result(&mc, res);
        /* the table is lost (a full disk, a closed pipe): fail before replacing anything */
        if (vmm_stdout_check(&err)) goto fail;
        /* P and P.cov together, or neither (the .cov names P by its digest) */
        if (vmm_params_cov_write(&res->model, &prov, &mc, out, &err)) goto fail;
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
