/* src/host/select.c -- model development by holdout (method.md sec. 10): split runs by the size
 * of their rudder angles, yaw rates and drift angles; train LVMM, AVMM, MAVMM; score on the
 * validation runs by simulation RMSE and force-prediction R^2; retrain the best on training +
 * validation; report the test-set metrics. */
#include "vmm/host/select.h"
#include "vmm/host/manoeuvre.h"
#include "vmm/host/metrics.h"
#include "vmm/host/replay.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* Size of a run: max |delta|, max |r| and max |beta| from position/heading differences over
 * about one second, each normalised by its maximum over all runs, summed. */
typedef struct run_size {
    size_t idx;
    double delta, r, beta, score;
} run_size;

static void measure(run_size *s, const vmm_run *run)
{
    int jt = vmm_run_col(run, "time"), jx = vmm_run_col(run, "x0"), jy = vmm_run_col(run, "y0");
    int jp = vmm_run_col(run, "psi"), jd = vmm_run_col(run, "delta");
    size_t i, k = 1;
    s->delta = s->r = s->beta = 0;
    if (jt < 0 || jx < 0 || jy < 0 || jp < 0 || jd < 0 || run->n < 3) return;
    {
        double dt = (VMM_RUN_AT(run, run->n - 1, jt) - VMM_RUN_AT(run, 0, jt)) / (double)(run->n - 1);
        if (dt > 0) k = (size_t)(0.5 / dt) + 1;
    }
    for (i = 0; i < run->n; i++) {
        double d = fabs(VMM_RUN_AT(run, i, jd));
        if (d > s->delta) s->delta = d;
        if (i >= k && i + k < run->n) {
            double t0 = VMM_RUN_AT(run, i - k, jt), t1 = VMM_RUN_AT(run, i + k, jt);
            double dx = VMM_RUN_AT(run, i + k, jx) - VMM_RUN_AT(run, i - k, jx);
            double dy = VMM_RUN_AT(run, i + k, jy) - VMM_RUN_AT(run, i - k, jy);
            double dp = VMM_RUN_AT(run, i + k, jp) - VMM_RUN_AT(run, i - k, jp);
            double psi = VMM_RUN_AT(run, i, jp), r, beta;
            if (!(t1 > t0) || !isfinite(dx + dy + dp)) continue;
            while (dp > VMM_PI_D) dp -= 2 * VMM_PI_D;
            while (dp < -VMM_PI_D) dp += 2 * VMM_PI_D;
            r = fabs(dp / (t1 - t0));
            beta = atan2(dy, dx) - psi;
            beta = fabs(atan2(sin(beta), cos(beta)));
            if (r > s->r) s->r = r;
            if (beta > s->beta && beta < VMM_PI_D / 2) s->beta = beta;
        }
    }
}

static int cmp_score(const void *a, const void *b)
{
    double x = ((const run_size *)a)->score, y = ((const run_size *)b)->score;
    return x < y ? -1 : x > y ? 1 : 0;
}

/* Simulation RMSE of one run replayed with a model from its first smoothed state. */
static int replay_rmse(double *rmse, const vmm_system *sys, const vmm_run *run, const char *name,
                       const vmm_smoothed_run *data, vmm_err *err)
{
    vmm_run copy;
    int rc = -1, ju, jv, jr, j;
    size_t i;
    static const char *const st[6] = {"x0", "y0", "psi", "u", "v", "r"};
    vmm_run_init(&copy);
    /* a copy of the run with the first row's state replaced by the smoothed one */
    for (j = 0; j < (int)run->ncol; j++)
        if (vmm_run_add_col(&copy, run->names[j]) < 0) goto done;
    ju = vmm_run_add_col(&copy, "u");
    jv = vmm_run_add_col(&copy, "v");
    jr = vmm_run_add_col(&copy, "r");
    if (ju < 0 || jv < 0 || jr < 0) goto done;
    {
        int jt = vmm_run_col(run, "time");
        size_t k = 0;
        for (i = 0; i < run->n; i++) {
            if (jt >= 0 && VMM_RUN_AT(run, i, jt) < data->t[0] - 1e-9) continue; /* trimmed start */
            if (vmm_run_append(&copy, NULL) < 0) goto done;
            for (j = 0; j < (int)run->ncol; j++) VMM_RUN_AT(&copy, k, j) = VMM_RUN_AT(run, i, j);
            k++;
        }
        if (k < 2) {
            vmm_err_set(err, "%s: too few samples to replay", name);
            goto done;
        }
    }
    for (j = 0; j < 6; j++) VMM_RUN_AT(&copy, 0, vmm_run_col(&copy, st[j])) = (double)data->x[j];
    {
        /* a candidate may be unstable outside its training data, and CVODE then crawls through
           every one of the replay's breakpoints: fixed-step RK4 at h = 0.01 s bounds the cost
           (a diverging replay fails at the speed limit or a non-finite state) */
        vmm_sim_opts so;
        vmm_sim_opts_default(&so);
        so.integrator = VMM_SIM_RK4;
        so.h = 0.01;
        if (vmm_replay_rmse(rmse, NULL, sys, &copy, name, run, &so, err)) {
            vmm_err_prefix(err, "replay of %s", name);
            goto done;
        }
    }
    rc = 0;
done:
    if (rc && err && !err->msg[0]) vmm_err_set(err, "%s: out of memory", name);
    vmm_run_free(&copy);
    return rc;
}

/* Scores a model on a set of runs: mean replay RMSE and force R^2 per dof (filtered with fsys). */
typedef struct score {
    double rmse; /* mean over runs; INFINITY when a replay failed */
    double r2[3];
    int failed;
    char note[300];
} score;

static int score_model(score *sc, const vmm_ship *ship, const vmm_model *model, const vmm_model *fmodel,
                       const vmm_identify_opts *io, const vmm_run *const *runs, const char *const *names,
                       const size_t *set, size_t nset, vmm_err *err)
{
    vmm_system *sys = malloc(sizeof *sys), *fsys = malloc(sizeof *fsys);
    double ssr[3] = {0, 0, 0}, sl[3] = {0, 0, 0}, sll[3] = {0, 0, 0}, sum_rmse = 0;
    size_t i, k, nused = 0;
    int d, rc = -1;
    memset(sc, 0, sizeof *sc);
    if (!sys || !fsys) {
        vmm_err_set(err, "out of memory");
        goto done;
    }
    if (vmm_system_init(sys, ship, model, io->thrust_source) != VMM_OK ||
        vmm_system_init(fsys, ship, fmodel, io->thrust_source) != VMM_OK) {
        vmm_err_set(err, "system init failed");
        goto done;
    }
    for (i = 0; i < nset; i++) {
        vmm_smoothed_run data;
        double rm;
        vmm_err e2 = VMM_ERR_INIT;
        const vmm_run *run = runs[set[i]];
        if (vmm_smoothed_run_filter(&data, run, names[set[i]], fsys, &io->later, io->trim, io->acc_span,
                                    vmm_model_uses_thrust(model), err))
            goto done;
        for (k = 0; k < data.n; k++) {
            vmm_real res3[3], lab[3];
            if (vmm_invdyn_residual(res3, lab, sys, model, VMM_STATE_AT(data.x, k), VMM_ACC_AT(data.acc, k),
                                    &data.c[k]) != VMM_OK)
                continue;
            for (d = 0; d < 3; d++) {
                ssr[d] += (double)res3[d] * (double)res3[d];
                sl[d] += (double)lab[d];
                sll[d] += (double)lab[d] * (double)lab[d];
            }
            nused++;
        }
        if (replay_rmse(&rm, sys, run, names[set[i]], &data, &e2)) {
            sc->failed = 1;
            snprintf(sc->note, sizeof sc->note, "%.290s", e2.msg);
            sum_rmse = INFINITY;
        } else {
            sum_rmse += rm;
        }
        vmm_smoothed_run_free(&data);
    }
    sc->rmse = sum_rmse / (double)nset;
    for (d = 0; d < 3; d++) {
        double sst = sll[d] - (nused ? sl[d] * sl[d] / (double)nused : 0);
        sc->r2[d] = sst > 0 ? 1 - ssr[d] / sst : NAN;
    }
    rc = 0;
done:
    free(sys);
    free(fsys);
    return rc;
}

int vmm_select(const vmm_ship *ship, const vmm_run *const *runs, const char *const *names, size_t nruns,
               const vmm_select_opts *o, vmm_err *err)
{
    static const vmm_model_kind kinds[3] = {VMM_LVMM, VMM_AVMM, VMM_MAVMM};
    FILE *f = o->out ? o->out : stdout;
    run_size *sz = NULL;
    size_t *train = NULL, *val = NULL, *test = NULL, *tv = NULL, ntr, nva, nte, i;
    const vmm_run **sub = NULL;
    const char **subn = NULL;
    double mx[3] = {0, 0, 0};
    vmm_identify_result *res = NULL;
    vmm_model best_model, best_fmodel;
    score sc[3];
    int c, best = -1, rc = -1;
    {
        vmm_identify_opts io = o->ident; /* as every candidate's identification sees them */
        io.kind = kinds[0];
        if (vmm_identify_opts_check(&io, err)) return -1;
    }
    if (nruns < 3) return vmm_err_set(err, "select: %zu runs; at least 3 (train, validation, test)", nruns);
    sz = calloc(nruns, sizeof *sz);
    train = calloc(nruns, sizeof *train);
    val = calloc(nruns, sizeof *val);
    test = calloc(nruns, sizeof *test);
    tv = calloc(nruns, sizeof *tv);
    sub = calloc(nruns, sizeof *sub);
    subn = calloc(nruns, sizeof *subn);
    res = malloc(sizeof *res);
    if (!sz || !train || !val || !test || !tv || !sub || !subn || !res) {
        vmm_err_set(err, "out of memory");
        goto done;
    }
    vmm_identify_result_init(res);
    for (i = 0; i < nruns; i++) {
        sz[i].idx = i;
        measure(&sz[i], runs[i]);
        if (sz[i].delta > mx[0]) mx[0] = sz[i].delta;
        if (sz[i].r > mx[1]) mx[1] = sz[i].r;
        if (sz[i].beta > mx[2]) mx[2] = sz[i].beta;
    }
    for (i = 0; i < nruns; i++)
        sz[i].score = (mx[0] > 0 ? sz[i].delta / mx[0] : 0) + (mx[1] > 0 ? sz[i].r / mx[1] : 0) +
                      (mx[2] > 0 ? sz[i].beta / mx[2] : 0);
    qsort(sz, nruns, sizeof *sz, cmp_score);
    nva = o->nval > 0 ? (size_t)o->nval : nruns / 3;
    ntr = o->ntrain > 0 ? (size_t)o->ntrain : nruns - 2 * (nruns / 3);
    if (nva < 1) nva = 1;
    if (ntr < 1 || ntr + nva >= nruns) {
        vmm_err_set(err, "select: split %zu training + %zu validation leaves no test run of %zu", ntr, nva,
                    nruns);
        goto done;
    }
    nte = nruns - ntr - nva;
    for (i = 0; i < ntr; i++) train[i] = sz[i].idx;
    for (i = 0; i < nva; i++) val[i] = sz[ntr + i].idx;
    for (i = 0; i < nte; i++) test[i] = sz[ntr + nva + i].idx;
    fprintf(f, "# runs by size (max |delta| deg, max |r| deg/s, max |beta| deg, score)\n");
    for (i = 0; i < nruns; i++)
        fprintf(f, "%-10s %-40s %7.2f %7.3f %7.2f %6.3f\n",
                i < ntr         ? "train"
                : i < ntr + nva ? "validation"
                                : "test",
                names[sz[i].idx], sz[i].delta * 180 / VMM_PI_D, sz[i].r * 180 / VMM_PI_D,
                sz[i].beta * 180 / VMM_PI_D, sz[i].score);
    for (i = 0; i < ntr; i++) {
        sub[i] = runs[train[i]];
        subn[i] = names[train[i]];
    }
    fprintf(f, "# candidates trained on %zu runs, scored on %zu validation runs\n", ntr, nva);
    fprintf(f, "%-6s %14s %10s %10s %10s  %s\n", "model", "val_rmse_m", "R2_X", "R2_Y", "R2_N", "note");
    for (c = 0; c < 3; c++) {
        vmm_identify_opts io = o->ident;
        vmm_err e2 = VMM_ERR_INIT;
        io.kind = kinds[c];
        if (vmm_identify(res, ship, sub, subn, ntr, &io, &e2)) {
            sc[c].failed = 1;
            sc[c].rmse = INFINITY;
            sc[c].r2[0] = sc[c].r2[1] = sc[c].r2[2] = NAN;
            snprintf(sc[c].note, sizeof sc[c].note, "training failed: %.250s", e2.msg);
        } else {
            if (score_model(&sc[c], ship, &res->model, &res->filter_model, &io, runs, names, val, nva, err))
                goto done;
            if (best < 0 || sc[c].rmse < sc[best].rmse) best = c;
        }
        if (sc[c].failed) /* no numbers to show: say so instead of printing inf/nan */
            fprintf(f, "%-6s %14s %10s %10s %10s  %s\n", vmm_model_kind_name(kinds[c]), "-", "-", "-", "-",
                    sc[c].note);
        else
            fprintf(f, "%-6s %14.5g %10.6f %10.6f %10.6f  %s\n", vmm_model_kind_name(kinds[c]), sc[c].rmse,
                    sc[c].r2[0], sc[c].r2[1], sc[c].r2[2], sc[c].note);
        vmm_identify_result_free(res);
    }
    if (best < 0 || !isfinite(sc[best].rmse)) {
        vmm_err_set(err, "select: no candidate could be trained and simulated");
        goto done;
    }
    for (i = 0; i < ntr + nva; i++) {
        size_t k = i < ntr ? train[i] : val[i - ntr];
        sub[i] = runs[k];
        subn[i] = names[k];
    }
    {
        vmm_identify_opts io = o->ident;
        score ts;
        io.kind = kinds[best];
        if (vmm_identify(res, ship, sub, subn, ntr + nva, &io, err)) goto done;
        best_model = res->model;
        best_fmodel = res->filter_model;
        if (o->best) *o->best = best_model;
        fprintf(f, "# best on validation: %s; retrained on training + validation (%zu runs)\n",
                vmm_model_kind_name(kinds[best]), ntr + nva);
        if (score_model(&ts, ship, &best_model, &best_fmodel, &io, runs, names, test, nte, err)) goto done;
        fprintf(f, "%-6s %14s %10s %10s %10s\n", "set", "rmse_m", "R2_X", "R2_Y", "R2_N");
        fprintf(f, "%-6s %14.5g %10.6f %10.6f %10.6f  %s\n", "test", ts.rmse, ts.r2[0], ts.r2[1], ts.r2[2],
                ts.note);
        vmm_identify_fprint_table(f, &best_model);
        vmm_identify_result_free(res);
    }
    rc = 0;
done:
    if (res) vmm_identify_result_free(res);
    free(res);
    free(sz);
    free(train);
    free(val);
    free(test);
    free(tv);
    free(sub);
    free(subn);
    return rc;
}
