/* examples/firmware/qemu_sys.c -- entry point and system calls for qemu-arm user mode.
 * _start receives the Linux initial stack (argc, argv ...), calls qemu_main(argc, argv) and
 * exits with its result. No newlib start-up code (-nostartfiles), no stdio. */
#include "qemu_sys.h"

int qemu_main(int argc, char **argv);
void qemu_entry(long *sp);
void _start(void);

static long qsys_call3(long n, long a, long b, long c)
{
    register long r0 __asm__("r0") = a;
    register long r1 __asm__("r1") = b;
    register long r2 __asm__("r2") = c;
    register long r7 __asm__("r7") = n;
    __asm__ volatile("svc 0" : "+r"(r0) : "r"(r1), "r"(r2), "r"(r7) : "memory");
    return r0;
}

void qsys_exit(int code)
{
    for (;;) (void)qsys_call3(1, code, 0, 0);     /* exit */
}

void qsys_puts(const char *s)
{
    long n = 0;
    while (s[n]) n++;
    (void)qsys_call3(4, 1, (long)s, n);            /* write(1, s, n) */
}

void qsys_putlong(long v)
{
    char buf[24];
    int i = 23;
    unsigned long u = v < 0 ? 0ul - (unsigned long)v : (unsigned long)v;
    buf[i] = 0;
    do { buf[--i] = (char)('0' + (int)(u % 10u)); u /= 10u; } while (u && i > 1);
    if (v < 0) buf[--i] = '-';
    qsys_puts(buf + i);
}

void qsys_putfix(double v, int decimals)
{
    long scale = 1, q;
    int i;
    char frac[16];
    for (i = 0; i < decimals && i < 9; i++) scale *= 10;
    q = (long)(v * (double)scale + (v < 0 ? -0.5 : 0.5));
    if (q < 0) { qsys_puts("-"); q = -q; }
    qsys_putlong(q / scale);
    if (decimals > 0) {
        long f = q % scale;
        frac[decimals] = 0;
        for (i = decimals - 1; i >= 0; i--) { frac[i] = (char)('0' + (int)(f % 10)); f /= 10; }
        qsys_puts(".");
        qsys_puts(frac);
    }
}

void qemu_entry(long *sp)
{
    qsys_exit(qemu_main((int)sp[0], (char **)(sp + 1)));
}

/* The kernel (qemu) leaves argc at [sp]; hand sp to C. */
__attribute__((naked)) void _start(void)
{
    __asm__ volatile("mov r0, sp\n\tbl qemu_entry\n\tb .");
}
