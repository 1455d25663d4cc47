/* libFuzzer target: the host text readers on arbitrary bytes -- run files (vmm_run_parse), ship
 * files (vmm_ship_parse), parameter files (vmm_params_parse, with a fixed valid ship) and HSVA
 * files (vmm_hsva_parse). Each must either fail with a NUL-terminated message that names the
 * input, or succeed with a table that keeps its invariants (header, rows, finite strictly
 * increasing time, line numbers increasing). Seeds: tests/fuzz/corpus_run/. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "vmm/host/hsva.h"
#include "vmm/host/io.h"
#include "vmm/host/run.h"

static const char ship_text[] =
    "L 7\nB 1.2688\nT 0.455\nCB 0.81\nvolume 3.27\nm 3272\nI_z 9908.58464288\nx_G 0.2436\nrho 1000\n"
    "n_prop 1\nD 0.204\nx_p -3.386\nx_r -3.5\nw_p0 0.4\ntdf 0.245\nlambda 45.7\nspeed 1.18\nrudder_rate "
    "15.68\n";

static void check_err(const vmm_err *err)
{
    if (!memchr(err->msg, '\0', sizeof err->msg)) abort();
    if (strncmp(err->msg, "in", 2) != 0) abort(); /* every message starts with the input's name */
}

static void check_run(const vmm_run *run, int has_time)
{
    size_t i, j;
    int t = vmm_run_col(run, "time");
    if (run->n == 0 || run->ncol == 0 || !run->names || !run->data) abort();
    for (j = 0; j < run->ncol; j++)
        if (!run->names[j] || vmm_run_col(run, run->names[j]) != (int)j) abort(); /* unique names */
    if (has_time && t < 0) abort();
    for (i = 0; i < run->n; i++) {
        if (i > 0 && vmm_run_line(run, i) <= vmm_run_line(run, i - 1)) abort();
        for (j = 0; j < run->ncol; j++)
            if (isinf(VMM_RUN_AT(run, i, j))) abort();
        if (t >= 0) {
            if (!isfinite(VMM_RUN_AT(run, i, t))) abort();
            if (i > 0 && !(VMM_RUN_AT(run, i, t) > VMM_RUN_AT(run, i - 1, t))) abort();
        }
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static vmm_ship ship;
    static int ship_ok = 0;
    const char *text = (const char *)data;
    vmm_run run;
    vmm_ship s;
    vmm_model model;
    vmm_err err;
    if (!ship_ok) {
        if (vmm_ship_parse(&ship, ship_text, sizeof ship_text - 1, "ship", &err)) abort();
        ship_ok = 1;
    }
    if (vmm_run_parse(&run, text, size, "in.csv", &err) == 0) {
        check_run(&run, 0);
        vmm_run_free(&run);
    } else {
        check_err(&err);
        if (run.data || run.names || run.n) abort(); /* freed on error */
    }
    if (vmm_ship_parse(&s, text, size, "in.ship", &err) == 0) {
        if (!(s.L > 0) || !(s.m > 0) || !(s.speed > 0) || s.x_r == 0 || s.n_prop < 1) abort();
    } else {
        check_err(&err);
    }
    if (vmm_params_parse(&model, &ship, text, size, "in.params", &err) == 0) {
        if (model.X[model.nX - 1] != model.X[model.nX - 1]) abort(); /* NaN never passes */
    } else {
        check_err(&err);
    }
    if (vmm_hsva_parse(&run, text, size, "in.dat", &err) == 0) {
        check_run(&run, 1);
        vmm_run_free(&run);
    } else {
        check_err(&err);
    }
    return 0;
}
