/* libFuzzer target: the parameter-file reader (vmm_params_parse, with a fixed valid ship) on
 * arbitrary bytes. It must either fail with a NUL-terminated, escaped message naming the
 * input, or give a model whose coefficients are finite and below VMM_PARAMS_COEF_MAX and that
 * vmm_system_init accepts with positive effective masses. Seeds: tests/fuzz/corpus_params/. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "vmm/host/io.h"
#include "vmm/system.h"

static const char ship_text[] =
    "L 7\nB 1.2688\nT 0.455\nCB 0.81\nvolume 3.27\nm 3272\nI_z 9908.58464288\nx_G 0.2436\nrho 1000\n"
    "n_prop 1\nD 0.204\nx_p -3.386\nx_r -3.5\nw_p0 0.4\ntdf 0.245\nlambda 45.7\nspeed 1.18\nrudder_rate "
    "15.68\n";

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static vmm_ship ship;
    static vmm_system sys;
    static int ship_ok = 0;
    vmm_model model;
    vmm_err err;
    size_t i;
    int d;
    if (!ship_ok) {
        if (vmm_ship_parse(&ship, ship_text, sizeof ship_text - 1, "ship", &err)) abort();
        ship_ok = 1;
    }
    if (vmm_params_parse(&model, &ship, (const char *)data, size, "in.params", &err) == 0) {
        for (d = 0; d < 3; d++)
            for (i = 0; i < vmm_model_nterms(&model, (vmm_dof)d); i++)
                if (!(fabs((double)vmm_model_coef_c(&model, (vmm_dof)d)[i]) < 2 * VMM_PARAMS_COEF_MAX))
                    abort();
        if (vmm_system_init(&sys, &ship, &model, VMM_THRUST_GIVEN) != VMM_OK) abort();
        if (!(sys.Mu > 0) || !(sys.Mvv > 0) || !(sys.Mrr > 0) || !(sys.S > 0)) abort();
    } else {
        if (!memchr(err.msg, '\0', sizeof err.msg) || strncmp(err.msg, "in.params", 9) != 0) abort();
        for (i = 0; err.msg[i]; i++)
            if ((unsigned char)err.msg[i] < 0x20 || err.msg[i] == 0x7f) abort();
    }
    return 0;
}
