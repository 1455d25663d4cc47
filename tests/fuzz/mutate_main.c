/* mutate_main.c -- a stand-in for libFuzzer where its runtime is not installed: links with a
 * fuzz target (LLVMFuzzerTestOneInput), runs every seed file given on the command line, then
 * N deterministic mutations of each (bit flips, byte overwrites, truncation, extension with
 * random bytes, random lengths). Built with gcc ASan+UBSan by mk/lcm.mk (make check). Usage:
 * mutate_main [-n N] SEED... */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static uint64_t s = 0x2545f4914f6cdd1dULL;
static uint64_t rnd(void)
{
    s ^= s << 13;
    s ^= s >> 7;
    s ^= s << 17;
    return s;
}

int main(int argc, char **argv)
{
    long n = 20000, i, runs = 0;
    int a = 1;
    static uint8_t seed[1 << 16], buf[1 << 16];
    if (argc > 2 && !strcmp(argv[1], "-n")) {
        n = atol(argv[2]);
        a = 3;
    }
    for (; a < argc; a++) {
        FILE *f = fopen(argv[a], "rb");
        size_t len;
        if (!f) {
            fprintf(stderr, "mutate_main: cannot open %s\n", argv[a]);
            return 1;
        }
        len = fread(seed, 1, sizeof seed / 2, f);
        fclose(f);
        LLVMFuzzerTestOneInput(seed, len);
        runs++;
        for (i = 0; i < n; i++) {
            size_t m = len, k, nm = 1 + rnd() % 8;
            memcpy(buf, seed, len);
            for (k = 0; k < nm; k++) {
                switch (rnd() % 6) {
                case 0:
                    if (m) buf[rnd() % m] ^= (uint8_t)(1u << (rnd() % 8));
                    break;
                case 1:
                    if (m) buf[rnd() % m] = (uint8_t)rnd();
                    break;
                case 2:
                    if (m) m = rnd() % m;
                    break;
                case 3: {
                    size_t e = rnd() % 64;
                    while (e-- && m < sizeof buf) buf[m++] = (uint8_t)rnd();
                    break;
                }
                case 4:
                    if (m > 1) buf[1 + rnd() % (m - 1)] = (rnd() & 1) ? 0xff : 0x00;
                    break;
                default:
                    m = rnd() % 4096;
                    for (size_t j = 0; j < m; j++) buf[j] = (uint8_t)rnd();
                    break;
                }
            }
            LLVMFuzzerTestOneInput(buf, m);
            runs++;
        }
    }
    printf("mutate_main: %ld inputs, no crash\n", runs);
    return 0;
}
