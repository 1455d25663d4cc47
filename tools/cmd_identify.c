/* tools/cmd_identify.c -- `vmm identify`: the whole identification procedure (method.md sec. 9). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cmds.h"
#include "oem_opts.h"
#include "opts.h"
#include "term_opts.h"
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
    "                              The catalogue also holds the MMG rudder term Xrudder Yrudder\n"
    "                              Nrudder (the ship file's rudder_* inflow fields; README).\n"
    "                              Otherwise only these terms of --model are free, the others\n"
    "                              fixed at 0 (e.g. --model avmm --terms \"<the MAVMM's> Yvvv Nvvv\")\n"
    "      --add-terms A,B,...     catalogue terms added to the --model's (e.g. Yvvv,Nvvv); its\n"
    "                              fixed and tied rules stay; the result is a custom model.\n"
    "                              Both lists may be repeated, their values joining (--add-terms\n"
    "                              Yvvv --add-terms Nvvv is --add-terms Yvvv,Nvvv). Bad usage\n"
    "                              (exit 2, before any run is read): a name unknown or given\n"
    "                              twice, no name, an equation left without a free term, an\n"
    "                              added term the model has already (it would change nothing:\n"
    "                              a fixed term stays fixed) or that --terms leaves out\n"
    "      --initial P             parameter file of the pass-1 filter model (default: vmm brix)\n"
    "      --passes N              identification passes (default 2, 1..20)\n"
    "      --filter-model K        model identified to filter passes >= 2 (default avmm; custom, with\n"
    "                              --model custom: the custom model itself)\n"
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
    "                              Each --oem-* option needs it (without it: bad usage)\n"
    "      --oem-iterations N      its iteration limit (default 40)\n"
    "      --oem-prior-weight W    the regression's estimate and covariance as its MAP prior\n"
    "                              (information W C^-1) and the initial states held to the\n"
    "                              smoother's; default 0: no priors; 1 for real data (docs/oem.md)\n"
    "      --oem-segment T         split every run into segments of T >= 1 s, each from its own\n"
    "                              smoothed initial state (multiple shooting); default 0: whole runs\n"
    "      --oem-step T            its largest simulation step: every K-th sample, K the largest\n"
    "                              odd number with K dt <= T (dt the log's interval; at least 1),\n"
    "                              the residuals there against the mean of the K samples around;\n"
    "                              default 0.05 s (10 Hz logs: every sample; 100 Hz: every 5th);\n"
    "                              0: every sample\n"
    "      --oem-captive yes|no    with --captive: the captive rows are also residuals of the\n"
    "                              output error (hybrid output error; a test weighs as in the\n"
    "                              regression, W free-running samples; default yes)\n"
    "      --oem-captive-weight W  with --captive: the hybrid output error's captive weight, a\n"
    "                              test as W free-running samples (default: the regression's)\n"
    "      --oem-psi-weight F      the output error's heading residuals weigh F times their\n"
    "                              (psi / sigma_psi)^2 against the positions' (default 1)\n"
    "      --oem-r-weight F        a fourth output-error residual per sample, the smoothed yaw\n"
    "                              rate against the simulated one, F ((r - r_sim) / sigma_r)^2,\n"
    "                              sigma_r = 0.02 U / L (a number 0..1e6; default 0: none)\n"
    "      --oem-run-weight samples|equal  how the runs weigh in the output error: every\n"
    "                              sample alike, a run by its length (default), or every run\n"
    "                              alike (run j's residuals weighted N / (R N_j); the total and\n"
    "                              so the captive rows' share unchanged)\n"
    "      --oem-free-masses LIST  the output error also estimates these added masses (Xudot\n"
    "                              Yvdot Yrdot Nvdot Nrdot, comma separated, or all; Yrdot=Nvdot:\n"
    "                              the two as one parameter, the added-mass matrix symmetric), the\n"
    "                              mass matrix kept positive definite (default: held at the initial's)\n"
    "      --oem-stability-min C   the output error keeps the linear course-stability criterion\n"
    "                              C' = Y_v (N_r - m' x_G') - N_v (Y_r - m') (prime, u' = 1;\n"
    "                              > 0: course-stable) at or above C (-1 < C < 1): one more residual\n"
    "                              min(0, C' - C) / S (docs/oem.md; default: none)\n"
    "      --oem-stability-sigma S  its S (default 1e-8: practically a hard constraint)\n"
    "      --threads N             threads of the refinement's sensitivities, over the runs\n"
    "                              (default: the online processors; the result is the same for any N)\n"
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
    "      --captive-weight W      (with --captive) weight of a captive row relative to one\n"
    "                              free-running sample\n"
    "                              (default: per dof sigma2_free / sigma2_captive, the residual\n"
    "                              variances of the two sources in the previous pass)\n"
    "      --captive-open-water CSV  (with --captive) the captive tests' own open-water curve (J, Kt)\n"
    "      --run-weight samples|equal  how the runs weigh in the regressions (target and filter\n"
    "                              model, every pass): every sample alike, a run by its length\n"
    "                              (default), or every run alike (run j's samples weighted\n"
    "                              N / (R N_j), N_j after the trim; the total, so the captive\n"
    "                              weights' unit, unchanged); the output error's: --oem-run-weight\n"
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

/* The command's state from the options to the parameter file. */
typedef struct identify_cli {
    const char *ship_path, *out, *initial, *first, *later, *preset, *design, *captive, *cap_ow;
    vmm_captive *cap;
    int report;
    size_t nruns;
    vmm_identify_opts o;
    vmm_ship ship;
    vmm_model init;
    vmm_err err;
    vmm_run *runs;
    const vmm_run **rp;
    const char **names; /* the run files (term_lists' allocation, with the term options' values:
                           freed at the end) */
    vmm_identify_result *res;
} identify_cli;

/* The option table into c (names: the run files). -1: go on; else the exit status. */
static int parse_table(identify_cli *c, int argc, char **argv)
{
    const char *model = NULL, *filter_model = NULL;
    static const char *const presets[] = {"wide", "refine", "wpcc", "kvlcc2"};
    int xudot = -1, thrust_from_rev = 0, drop = 0, preset_k = 0, rc;
    oem_cli q;
    opt_spec oem[OEM_OPTS_NSPEC];
    vmm_identify_opts *o = &c->o;
    term_lists tl;
    const opt_spec spec[] = {
        {"--ship", OPT_STR, &c->ship_path, NULL, 0, 0, NULL},
        {"--out", OPT_STR, &c->out, NULL, 0, 0, NULL},
        {"--initial", OPT_STR, &c->initial, NULL, 0, 0, NULL},
        {"--first", OPT_STR, &c->first, NULL, 0, 0, NULL},
        {"--later", OPT_STR, &c->later, NULL, 0, 0, NULL},
        {"--covariances", OPT_CHOICE, &preset_k, NULL, 0, 0, "wide|refine|wpcc|kvlcc2"},
        {"--design-out", OPT_STR, &c->design, NULL, 0, 0, NULL},
        {"--model", OPT_STR, &model, NULL, 0, 0, NULL},
        {"--add-terms", OPT_LIST, &tl.add, NULL, 0, 0, NULL},
        {"--filter-model", OPT_STR, &filter_model, NULL, 0, 0, NULL},
        {"--passes", OPT_INT, &o->passes, NULL, 1, VMM_IDENTIFY_PASSES_MAX, NULL},
        {"--xudot", OPT_CHOICE, &xudot, NULL, 0, 0, "physical|published"},
        {"--thrust-from-rev", OPT_FLAG, &thrust_from_rev, NULL, 0, 0, NULL},
        {"--report", OPT_FLAG, &c->report, NULL, 0, 0, NULL},
        {"--drop-collinear", OPT_FLAG, &drop, NULL, 0, 0, NULL},
        {"--trim", OPT_REAL, &o->trim, NULL, 0, VMM_IDENTIFY_TRIM_MAX, NULL},
        {"--acc-span", OPT_REAL, &o->acc_span, NULL, 0, VMM_IDENTIFY_ACC_SPAN_MAX, NULL},
        {"--rudder-delay", OPT_REAL, &o->rudder_delay, NULL, 0, VMM_IDENTIFY_RUDDER_DELAY_MAX, NULL},
        {"--captive", OPT_STR, &c->captive, NULL, 0, 0, NULL},
        {"--captive-open-water", OPT_STR, &c->cap_ow, NULL, 0, 0, NULL},
        {"--captive-weight", OPT_REAL, &o->captive_weight, NULL, VMM_IDENTIFY_CAPTIVE_WEIGHT_MIN,
         VMM_IDENTIFY_CAPTIVE_WEIGHT_MAX, NULL},
        {"--terms", OPT_LIST, &tl.terms, NULL, 0, 0, NULL},
        {"--run-weight", OPT_CHOICE, &o->run_weight, NULL, 0, 0, "samples|equal"},
        {"--threads", OPT_INT, &o->oem_threads, NULL, 1, VMM_IDENTIFY_THREADS_MAX, NULL},
        OPT_END};
    const opt_spec *const tables[] = {spec, oem, NULL};
    oem_opts_table(oem, &q, o);
    if (term_lists_alloc(&tl, "identify", argc, argv)) return 1;
    c->names = tl.pos.v;
    rc = opts_parse("identify", vmm_help_identify, tables, argc, argv, 1, &tl.pos, 0);
    c->nruns = (size_t)tl.pos.n;
    if (rc) return rc == OPTS_HELP ? 0 : 2;
    if ((rc = term_lists_apply(&tl, "identify", o)) >= 0) return rc;
    if (model && vmm_model_kind_parse(&o->kind, model) != VMM_OK)
        return opts_usage("identify", "option --model '%s': expected lvmm, avmm, mavmm or custom", model);
    if (filter_model && vmm_model_kind_parse(&o->filter_kind, filter_model) != VMM_OK)
        return opts_usage("identify", "option --filter-model '%s': expected lvmm, avmm, mavmm or custom",
                          filter_model);
    if (o->kind == VMM_CUSTOM && !o->free_terms)
        return opts_usage("identify", "--model custom needs --terms NAME,NAME,...");
    if (!c->captive && (o->captive_weight > 0 || c->cap_ow)) /* each would do nothing (the weight: > 0) */
        return opts_usage("identify", "%s needs --captive",
                          o->captive_weight > 0 ? "--captive-weight" : "--captive-open-water");
    if (o->filter_kind == VMM_CUSTOM && o->kind != VMM_CUSTOM)
        return opts_usage("identify",
                          "--filter-model custom needs --model custom (its --terms are the filter's)");
    c->preset = presets[preset_k];
    if (xudot >= 0) o->xudot_sign = xudot == 0 ? VMM_XUDOT_PHYSICAL : VMM_XUDOT_PUBLISHED;
    if (thrust_from_rev) o->thrust_source = VMM_THRUST_FROM_REV;
    if (drop) o->drop_collinear = 1;
    if ((rc = oem_opts_apply("identify", o, &q, c->captive != NULL, &c->err)) >= 0) return rc;
    /* the library's own check, before any file is read: the table's ranges are its (never hit) */
    if (vmm_identify_opts_check(o, &c->err)) return opts_usage("identify", "%s", c->err.msg);
    return -1;
}

/* The required options, and no output (P, P.cov, the design dumps) overwriting an input or
 * unwritable. -1: go on; else the exit status. */
static int parse_options(identify_cli *c, int argc, char **argv)
{
    const char **in;
    char outs[5][4096];
    size_t r;
    int k, bad = 0, rc = parse_table(c, argc, argv);
    if (rc >= 0) return rc;
    if (!c->ship_path) return opts_usage("identify", "--ship is required");
    if (!c->out) return opts_usage("identify", "--out is required");
    if (opts_is_stdio(c->out))
        return opts_usage("identify", "--out -: the parameter file has its coefficient covariance beside it "
                                      "(P.cov) and the table goes to standard output; give a file name");
    if (c->nruns == 0) return opts_usage("identify", "no run files given");
    in = calloc(c->nruns + 4, sizeof *in);
    if (!in) {
        fprintf(stderr, "vmm identify: out of memory\n");
        return 1;
    }
    in[0] = c->ship_path;
    in[1] = c->initial;
    in[2] = c->first;
    in[3] = c->later;
    for (r = 0; r < c->nruns; r++) in[4 + r] = c->names[r];
    snprintf(outs[0], sizeof outs[0], "%s", c->out);
    snprintf(outs[1], sizeof outs[1], "%s.cov", c->out);
    for (k = 0; k < 3; k++)
        snprintf(outs[2 + k], sizeof outs[2 + k], "%s_%c.csv", c->design ? c->design : "", "XYN"[k]);
    for (k = 0; k < (c->design ? 5 : 2) && !bad; k++)
        bad = vmm_check_output_not_input(outs[k], in, c->nruns + 4, &c->err) != 0;
    free(in);
    if (bad) {
        fprintf(stderr, "vmm identify: %s\n", c->err.msg);
        return 2;
    }
    for (k = 0; k < (c->design ? 5 : 2); k++) /* every output writable, before the identification */
        if (vmm_ofile_check(outs[k], &c->err)) {
            fprintf(stderr, "vmm identify: %s\n", c->err.msg);
            return 1;
        }
    return -1;
}

/* The ship, the term options against it (a fault: 2 after its usage message), the covariances,
 * the initial model, the captive tests and the runs. -1 with err. */
static int read_inputs(identify_cli *c)
{
    vmm_identify_opts *o = &c->o;
    size_t r;
    if (vmm_ship_read(&c->ship, c->ship_path, &c->err)) return -1;
    if (term_opts_check("identify", &c->ship, o) >= 0) return 2;
    if (vmm_identify_opts_ship_preset(o, c->preset, &c->err)) return -1;
    if (c->first && vmm_filter_settings_read(&o->first, c->first, &c->err)) return -1;
    if (c->later && vmm_filter_settings_read(&o->later, c->later, &c->err)) return -1;
    if (vmm_filter_settings_check(&o->first, &c->err) || vmm_filter_settings_check(&o->later, &c->err))
        return -1;
    if (c->initial) {
        if (vmm_params_read(&c->init, &c->ship, c->initial, &c->err)) return -1;
        o->initial = &c->init;
    }
    if (c->captive) {
        c->cap = malloc(sizeof *c->cap);
        if (!c->cap) return vmm_err_set(&c->err, "out of memory");
        if (vmm_captive_read(c->cap, c->captive, &c->err)) return -1;
        if (c->cap_ow && vmm_captive_open_water(c->cap, c->cap_ow, &c->err)) return -1;
        o->captive = c->cap;
    }
    c->runs = calloc(c->nruns, sizeof *c->runs);
    c->rp = calloc(c->nruns, sizeof *c->rp);
    c->res = malloc(sizeof *c->res);
    if (!c->runs || !c->rp || !c->res) return vmm_err_set(&c->err, "out of memory");
    vmm_identify_result_init(c->res);
    for (r = 0; r < c->nruns; r++) vmm_run_init(&c->runs[r]);
    for (r = 0; r < c->nruns; r++) {
        if (vmm_run_read(&c->runs[r], c->names[r], &c->err)) return -1;
        c->rp[r] = &c->runs[r];
    }
    return 0;
}

/* The coefficient table and its comments on stdout, the warnings on stderr. */
static void print_results(const identify_cli *c)
{
    const vmm_identify_result *res = c->res;
    size_t r;
    if (res->warning[0]) fprintf(stderr, "vmm identify: warning: %s\n", res->warning);
    if (res->dropped[0])
        printf("# fixed at 0 as collinear (u'^2 + v'^2 = 1%s): %s\n",
               c->o.drop_collinear ? ", or inseparable in these runs" : "", res->dropped);
    if (res->filter_dropped[0] && c->o.passes > 1)
        printf("# the %s used for filtering has these terms fixed at 0 (collinear): %s\n",
               vmm_model_kind_name(res->filter_model.kind), res->filter_dropped);
    vmm_identify_fprint_table(stdout, &res->model);
    if (res->ncaptive)
        printf("# hybrid: %zu captive rows, weights X %.6g Y %.6g N %.6g (relative to one free-running "
               "sample)\n",
               res->ncaptive, res->captive_w[0], res->captive_w[1], res->captive_w[2]);
    if (res->run_w)
        printf("# regression: run weights equal (--run-weight equal): run j's samples weigh N / (R N_j)\n");
    printf("# %zu samples from %zu runs (%zu below the minimum speed), %d passes, regression force R^2 X "
           "%.6f Y %.6f N %.6f\n",
           res->nsamples, c->nruns, res->nslow, c->o.passes, res->r2[0], res->r2[1], res->r2[2]);
    if (res->refined) {
        const vmm_oem_result *q = &res->oem;
        printf(
            "# output-error refinement: %d iterations%s, %zu observations, %zu parameters, J/n %.6f -> %.6f "
            "(sigma2 %.6f), %.2f s\n",
            q->iterations, q->converged ? "" : " (iteration limit, not converged)", q->nobs, q->nparam,
            q->cost_start / (double)q->nobs, q->cost / (double)q->nobs, q->sigma2, q->seconds);
        vmm_oem_opts od;
        vmm_oem_opts_default(&od);
        if (q->step_max > 1) {
            if (q->step_min == q->step_max)
                printf("# output error: a simulation step of %zu log samples, the residuals there against "
                       "the means of the %zu around (--oem-step %g s; 0: every sample)\n",
                       q->step_max, q->step_max, c->o.oem_step);
            else
                printf(
                    "# output error: a simulation step of %zu to %zu log samples by run, the residuals there "
                    "against the means of as many around (--oem-step %g s; 0: every sample)\n",
                    q->step_min, q->step_max, c->o.oem_step);
        }
        printf("# output-error converged %d: relative gradient %.2e (tolerance %.0e), relative step %.2e "
               "(%.0e); "
               "prior weight %g, %zu spans, %zu dropped; sign changes %zu%s%s\n",
               q->converged, q->grad_rel, od.gtol, q->step_rel, od.xtol, c->o.oem_prior_weight, q->nruns,
               q->ndropped, q->nsign, q->nsign ? ": " : "", q->sign_changes);
        if (c->o.oem_run_weight == VMM_OEM_RUN_WEIGHT_EQUAL)
            printf("# output error: run weights equal (--oem-run-weight equal): run j's residuals weigh "
                   "N / (R N_j)\n");
        if (c->o.oem_psi_weight != 1 || !isnan(c->o.oem_captive_weight) || c->o.oem_r_weight > 0) {
            printf(
                "# output error: residual weights: sigma_pos %.4g m, sigma_psi %.4g deg, heading weight %g "
                "(--oem-psi-weight)",
                c->o.later.e_pos / 3, c->o.later.e_psi / 3, c->o.oem_psi_weight);
            if (!isnan(c->o.oem_captive_weight))
                printf(", captive weight %g (--oem-captive-weight; the regression's %g)",
                       c->o.oem_captive_weight, res->captive_w[1]);
            if (c->o.oem_r_weight > 0)
                printf(", yaw-rate weight %g (--oem-r-weight; sigma_r %.4g deg/s = 0.02 U / L)",
                       c->o.oem_r_weight, 0.02 * (double)c->ship.speed / (double)c->ship.L * 180 / VMM_PI_D);
            printf("\n");
        }
        if (q->cost_captive > 0)
            printf(
                "# hybrid output error: %zu captive rows in its objective (J part %.6g), captive rms error "
                "over rms measured X %.4f Y %.4f N %.4f\n",
                res->ncaptive, q->cost_captive, q->captive_rel[0], q->captive_rel[1], q->captive_rel[2]);
        printf("# output error: course-stability criterion C' %.4e (the regression's %.4e)", q->stability,
               q->stability_start);
        if (!isnan(c->o.oem_stability_min))
            printf(", constrained to >= %.4e (sigma %.1e, J part %.6g)", c->o.oem_stability_min,
                   c->o.oem_stability_sigma, q->cost_stability);
        printf("\n");
        if (q->free_masses) {
            size_t i;
            printf("# output error: added masses estimated (x1000, se):");
            for (i = 0; i < VMM_N_ADDED_MASS; i++)
                if (q->free_masses & (1u << i)) {
                    const int tied = (q->free_masses & VMM_OEM_TIE_YRDOT_NVDOT) != 0;
                    vmm_real *mp = NULL;
                    vmm_model mm = res->model;
                    if (tied && !strcmp(vmm_added_mass_name(i), "Nvdot")) continue; /* with Yrdot */
                    (void)vmm_model_added_mass(&mp, &mm, vmm_added_mass_name(i));
                    printf(" %s%s %.4f (%.4f)", vmm_added_mass_name(i),
                           tied && !strcmp(vmm_added_mass_name(i), "Yrdot") ? "=Nvdot" : "",
                           1000.0 * (double)*mp, 1000.0 * q->mass_se[i]);
                }
            printf("\n");
        }
        for (r = 0; r < c->nruns; r++)
            printf("#   %s: simulated position RMSE %.4f m with the regression's model, %.4f m refined\n",
                   c->names[r], res->oem_rmse_start[r], res->oem_rmse[r]);
    }
    vmm_identify_warnings(stderr, "vmm identify: ", res, 1000.0);
}

/* The collinearity report, the design dumps, then P and P.cov with the provenance. -1 with err. */
static int write_outputs(identify_cli *c, int argc, char **argv)
{
    char proc[2048];
    vmm_provenance prov;
    vmm_model_cov mc;
    if (c->report &&
        vmm_collinearity_report(stdout, c->res, &c->ship, c->o.thrust_source, c->o.rank_tol, &c->err))
        return -1;
    if (c->design && vmm_identify_dump_design(c->design, c->res, &c->ship, c->o.thrust_source, &c->err))
        return -1;
    command_line(proc, sizeof proc, "identify", argc, argv);
    prov.ship = c->ship_path;
    prov.runs = c->names;
    prov.nruns = c->nruns;
    prov.procedure = proc;
    prov.thrust = c->o.thrust_source;
    prov.version = vmm_version();
    vmm_model_cov_from_result(&mc, c->res);
    /* the table is lost (a full disk, a closed pipe): fail before replacing anything */
    if (vmm_stdout_check(&c->err)) return -1;
    /* P and P.cov together, or neither (the .cov names P by its digest) */
    return vmm_params_cov_write(&c->res->model, &prov, &mc, c->out, &c->err);
}

int vmm_cmd_identify(int argc, char **argv)
{
    identify_cli *c = calloc(1, sizeof *c);
    vmm_err err0 = VMM_ERR_INIT;
    size_t r;
    int rc;
    if (!c) {
        fprintf(stderr, "vmm identify: out of memory\n");
        return 1;
    }
    c->preset = "wide";
    c->err = err0;
    vmm_identify_opts_default(&c->o);
    rc = parse_options(c, argc, argv);
    if (rc < 0) {
        c->o.progress = isatty(2);
        rc = read_inputs(c);
        if (rc == 2) {
            /* a term option's usage message printed */
        } else if (rc || vmm_identify(c->res, &c->ship, c->rp, c->names, c->nruns, &c->o, &c->err)) {
            rc = 1;
        } else {
            print_results(c);
            if (write_outputs(c, argc, argv)) rc = 1;
        }
        if (rc == 1) fprintf(stderr, "vmm identify: %s\n", c->err.msg);
    }
    if (c->runs)
        for (r = 0; r < c->nruns; r++) vmm_run_free(&c->runs[r]);
    if (c->res) vmm_identify_result_free(c->res);
    free(c->res);
    free(c->runs);
    free(c->rp);
    free(c->names);
    free(c->cap);
    free(c);
    return rc;
}
