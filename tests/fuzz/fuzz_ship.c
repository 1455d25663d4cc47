/* libFuzzer target: the ship-file reader (vmm_ship_parse) on arbitrary bytes. It must either
 * fail with a NUL-terminated, escaped message that names the input, or give a ship that passes
 * vmm_ship_check (finite, positive, plausible). Seeds: tests/fuzz/corpus_ship/. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "vmm/host/io.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    vmm_ship s;
    vmm_err err;
    size_t i;
    if (vmm_ship_parse(&s, (const char *)data, size, "in.ship", &err) == 0) {
        if (vmm_ship_check(&s) != VMM_OK) abort();
        if (!(s.L > s.B) || !(s.L > s.T) || s.n_prop < 1 || s.n_prop > 64) abort();
    } else {
        if (!memchr(err.msg, '\0', sizeof err.msg) || strncmp(err.msg, "in.ship", 7) != 0) abort();
        for (i = 0; err.msg[i]; i++) /* escaped: no control byte reaches a terminal */
            if ((unsigned char)err.msg[i] < 0x20 || err.msg[i] == 0x7f) abort();
    }
    return 0;
}
