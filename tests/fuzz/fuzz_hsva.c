/* libFuzzer target: the HSVA .dat reader (vmm_hsva_parse) on arbitrary bytes. It must either
 * fail with a NUL-terminated, escaped message naming the input and a freed run, or give a run
 * with rows, finite strictly increasing time, increasing line numbers, rudder angles within
 * 90 deg and positions within the bounds. Seeds: tests/fuzz/corpus_hsva/. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "vmm/host/hsva.h"
#include "vmm/host/run.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    vmm_run run;
    vmm_err err;
    size_t i, j;
    if (vmm_hsva_parse(&run, (const char *)data, size, "in.dat", &err) == 0) {
        int t = vmm_run_col(&run, "time"), dl = vmm_run_col(&run, "delta"), x = vmm_run_col(&run, "x0");
        if (run.n == 0 || t < 0 || dl < 0 || x < 0) abort();
        for (i = 0; i < run.n; i++) {
            if (!isfinite(VMM_RUN_AT(&run, i, t))) abort();
            if (i > 0 && !(VMM_RUN_AT(&run, i, t) > VMM_RUN_AT(&run, i - 1, t))) abort();
            if (i > 0 && vmm_run_line(&run, i) <= vmm_run_line(&run, i - 1)) abort();
            if (!(fabs(VMM_RUN_AT(&run, i, dl)) <= VMM_RUN_DELTA_MAX * (1 + 1e-12))) abort();
            if (!(fabs(VMM_RUN_AT(&run, i, x)) <= VMM_RUN_POS_MAX)) abort();
            for (j = 0; j < run.ncol; j++)
                if (isinf(VMM_RUN_AT(&run, i, j))) abort();
        }
        vmm_run_free(&run);
    } else {
        if (run.data || run.names || run.n) abort();
        if (!memchr(err.msg, '\0', sizeof err.msg) || strncmp(err.msg, "in.dat", 6) != 0) abort();
        for (i = 0; err.msg[i]; i++)
            if ((unsigned char)err.msg[i] < 0x20 || err.msg[i] == 0x7f) abort();
    }
    return 0;
}
