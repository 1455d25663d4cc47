/* libFuzzer target: the filter-settings reader (vmm_filter_settings_parse) on arbitrary bytes.
 * It must either fail with a NUL-terminated, escaped message naming the input and leave the
 * settings unchanged, or give settings that vmm_filter_settings_check accepts. Seeds:
 * tests/fuzz/corpus_settings/. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "vmm/host/filter.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    vmm_filter_settings s, s0;
    vmm_err err;
    size_t i;
    vmm_filter_settings_default(&s);
    s0 = s;
    if (vmm_filter_settings_parse(&s, (const char *)data, size, "in.txt", &err) == 0) {
        if (vmm_filter_settings_check(&s, &err) != 0) abort();
    } else {
        if (memcmp(&s, &s0, sizeof s)) abort();
        if (!memchr(err.msg, '\0', sizeof err.msg) || strncmp(err.msg, "in.txt", 6) != 0) abort();
        for (i = 0; err.msg[i]; i++)
            if ((unsigned char)err.msg[i] < 0x20 || err.msg[i] == 0x7f) abort();
    }
    return 0;
}
