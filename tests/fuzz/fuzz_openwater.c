/* libFuzzer target: the open-water curve reader (vmm_open_water_parse) and the K_T fit on
 * arbitrary bytes. The reader must either fail with a NUL-terminated, escaped message naming
 * the input and an empty curve, or give at least 3 finite points; the fit must then either
 * fail with a message or give finite coefficients. Seeds: tests/fuzz/corpus_openwater/. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "vmm/host/propeller_id.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    vmm_open_water ow;
    vmm_err err;
    double kt[3], se[3], rms;
    size_t i;
    if (vmm_open_water_parse(&ow, (const char *)data, size, "in.csv", &err) == 0) {
        if (ow.n < 3 || !ow.J || !ow.KT) abort();
        for (i = 0; i < ow.n; i++)
            if (!isfinite(ow.J[i]) || !isfinite(ow.KT[i])) abort();
        if (vmm_kt_fit(kt, se, &rms, ow.J, ow.KT, ow.n, &err) == 0) {
            if (!isfinite(kt[0]) || !isfinite(kt[1]) || !isfinite(kt[2])) abort();
        } else if (!memchr(err.msg, '\0', sizeof err.msg)) {
            abort();
        }
        vmm_open_water_free(&ow);
    } else {
        if (ow.n || ow.J || ow.KT) abort();
        if (!memchr(err.msg, '\0', sizeof err.msg) || strncmp(err.msg, "in.csv", 6) != 0) abort();
        for (i = 0; err.msg[i]; i++)
            if ((unsigned char)err.msg[i] < 0x20 || err.msg[i] == 0x7f) abort();
    }
    return 0;
}
