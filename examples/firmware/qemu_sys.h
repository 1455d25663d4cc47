/* examples/firmware/qemu_sys.h -- the few Linux system calls (ARM EABI, svc 0) a program needs
 * to run under qemu-arm user mode without any C library I/O: write, exit; and decimal output. */
#ifndef VMM_QEMU_SYS_H
#define VMM_QEMU_SYS_H

/* Writes the NUL-terminated s to standard output. */
void qsys_puts(const char *s);
/* Writes v / 10^decimals as a fixed-point decimal number ("-12.345"). */
void qsys_putfix(double v, int decimals);
void qsys_putlong(long v);
/* Terminates the process with status code. */
void qsys_exit(int code);

#endif
