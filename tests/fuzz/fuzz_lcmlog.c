/* libFuzzer target: vmm's LCM log reader (vmm/host/lcmlog.h) on arbitrary file contents (read
 * through fmemopen). It must never fail on bad bytes, and account for every byte: each event
 * it returns lies inside the file at increasing offsets with a header that describes it (sync
 * word, lengths, channel and data equal to the file's bytes there), and the returned events
 * plus the skipped bytes cover the file exactly. Any violation aborts. */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "vmm/host/lcmlog.h"

static uint32_t be32(const uint8_t *p)
{
    return (uint32_t)p[0] << 24 | (uint32_t)p[1] << 16 | (uint32_t)p[2] << 8 | (uint32_t)p[3];
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    vmm_lcmlog l;
    vmm_lcmlog_event ev;
    vmm_err err;
    long long covered = 0, last_end = 0;
    FILE *f;
    int r;
    if (size == 0) return 0;
    f = fmemopen((void *)data, size, "rb");
    if (!f) return 0;
    if (vmm_lcmlog_open_stream(&l, f, (long long)size, "fuzz", &err)) abort();
    while ((r = vmm_lcmlog_next(&l, &ev, &err)) == 1) {
        const uint8_t *p;
        size_t cl = strlen(ev.channel);
        long long end = ev.offset + VMM_LCMLOG_HEADER + (long long)cl + (long long)ev.datalen;
        if (ev.offset < last_end || end > (long long)size || cl < 1) abort();
        p = data + ev.offset;
        if (be32(p) != VMM_LCMLOG_SYNC || be32(p + 20) != cl || be32(p + 24) != ev.datalen) abort();
        if (memcmp(p + VMM_LCMLOG_HEADER, ev.channel, cl) ||
            (ev.datalen && memcmp(p + VMM_LCMLOG_HEADER + cl, ev.data, ev.datalen)))
            abort();
        covered += end - ev.offset;
        last_end = end;
    }
    if (r != 0) abort(); /* a memory stream has no read errors */
    if (covered + l.skipped_bytes != (long long)size) abort();
    if ((l.skipped_bytes > 0) != (l.skipped_events > 0)) abort();
    vmm_lcmlog_close(&l, NULL);
    fclose(f);
    return 0;
}
