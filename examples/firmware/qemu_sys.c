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
    for (;;) (void)qsys_call3(1, code, 0, 0); /* exit */
}

void qsys_puts(const char *s)
{
    long n = 0;
    while (s[n]) n++;
    (void)qsys_call3(4, 1, (long)s, n); /* write(1, s, n) */
}

void qsys_putlong(long v)
{
    char buf[24];
    int i = 23;
    unsigned long u = v < 0 ? 0ul - (unsigned long)v : (unsigned long)v;
    buf[i] = 0;
    do {
        buf[--i] = (char)('0' + (int)(u % 10u));
        u /= 10u;
    } while (u && i > 1);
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
    if (q < 0) {
        qsys_puts("-");
        q = -q;
    }
    qsys_putlong(q / scale);
    if (decimals > 0) {
        long f = q % scale;
        frac[decimals] = 0;
        for (i = decimals - 1; i >= 0; i--) {
            frac[i] = (char)('0' + (int)(f % 10));
            f /= 10;
        }
        qsys_puts(".");
        qsys_puts(frac);
    }
}

/* Stack high-water mark: the QSYS_PAINT bytes below the entry frame are filled with a
 * pattern before qemu_main and scanned afterwards; the deepest word changed is the most stack
 * the program used (its whole call tree, indirect calls included), printed when
 * QSYS_STACK_REPORT is set. */
#define QSYS_PAINT 32768u
#define QSYS_MAGIC 0x5afec0deul

static unsigned long qsys_stack_used;

static void __attribute__((noinline)) qsys_paint(unsigned long top_addr)
{
    volatile unsigned long *top = (volatile unsigned long *)top_addr;
    unsigned long i;
    for (i = 1; i <= QSYS_PAINT / sizeof *top; i++) top[-(long)i] = QSYS_MAGIC;
}

static unsigned long __attribute__((noinline)) qsys_scan(unsigned long top_addr)
{
    volatile unsigned long *top = (volatile unsigned long *)top_addr;
    unsigned long i, n = QSYS_PAINT / sizeof *top;
    for (i = n; i >= 1; i--)
        if (top[-(long)i] != QSYS_MAGIC) return i * sizeof *top;
    return 0;
}

void qemu_entry(long *sp)
{
    volatile unsigned long mark = 0;
    /* 256 bytes below this frame: room for qsys_paint's own frame */
    const unsigned long top = (unsigned long)&mark - 256u;
    int r;
    qsys_paint(top);
    r = qemu_main((int)sp[0], (char **)(sp + 1));
    qsys_stack_used = qsys_scan(top) + 256u + (unsigned long)mark;
#ifdef QSYS_STACK_REPORT
    qsys_puts("stack high-water mark ");
    qsys_putlong((long)qsys_stack_used);
    qsys_puts(" bytes (qemu_main and everything it called)\n");
#endif
    qsys_exit(r);
}

/* The kernel (qemu) leaves argc at [sp]; hand sp to C. */
__attribute__((naked)) void _start(void)
{
    __asm__ volatile("mov r0, sp\n\tbl qemu_entry\n\tb .");
}
