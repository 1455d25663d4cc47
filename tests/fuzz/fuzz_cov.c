/* libFuzzer target: the coefficient-covariance reader (vmm_model_cov_parse, the "P.cov" beside
 * a parameter file, from memory) on arbitrary bytes, with a MAVMM model of the KVLCC2 ship. It
 * must return 0 with finite entries and a non-negative diagonal, or -1 with a NUL-terminated,
 * escaped message naming the input; the text is not changed. Seeds: tests/fuzz/corpus_cov/. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "vmm/host/io.h"
#include "vmm/host/montecarlo.h"

static const char ship_text[] =
    "L 7\nB 1.2688\nT 0.455\nCB 0.81\nvolume 3.27\nm 3272\nI_z 9908.58464288\nx_G 0.2436\nrho 1000\n"
    "n_prop 1\nD 0.204\nx_p -3.386\nx_r -3.5\nw_p0 0.4\ntdf 0.245\nlambda 45.7\nspeed 1.18\nrudder_rate "
    "15.68\n";
static const char params_text[] =
    "model mavmm\nXudot 0.00179\nYvdot -0.006109\nYrdot -0.00033\nNvdot -0.00033\nNrdot -0.000299\n"
    "Xu -0.00048\nXvr 0.0036\nYv -0.02\nYr 0.0064\nNv -0.00005\nNr -0.0037\nNdelta -0.0015\n";

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static vmm_ship ship;
    static vmm_model model;
    static vmm_model_cov mc;
    static int ready = 0;
    vmm_err err;
    uint64_t digest;
    size_t i, dline;
    int rc;
    if (!ready) {
        if (vmm_ship_parse(&ship, ship_text, sizeof ship_text - 1, "ship", &err)) abort();
        if (vmm_params_parse(&model, &ship, params_text, sizeof params_text - 1, "params", &err)) abort();
        ready = 1;
    }
    rc = vmm_model_cov_parse(&mc, &model, (const char *)data, size, "in.cov", &digest, &dline, &err);
    if (rc == 0) {
        if (mc.n > VMM_COV_MAX) abort();
        for (i = 0; i < mc.n * mc.n; i++)
            if (!isfinite(mc.cov[i])) abort();
        for (i = 0; i < mc.n; i++)
            if (mc.cov[i * mc.n + i] < 0) abort();
    } else if (rc == -1) {
        if (!memchr(err.msg, '\0', sizeof err.msg) || strncmp(err.msg, "in.cov", 6) != 0) abort();
        for (i = 0; err.msg[i]; i++)
            if ((unsigned char)err.msg[i] < 0x20 || err.msg[i] == 0x7f) abort();
    } else {
        abort();
    }
    return 0;
}
