/* num.c -- vmm/host/num.h. */
#include "vmm/host/num.h"

#include <math.h>

double vmm_wrap_pi(double a)
{
    const double pi = 3.14159265358979323846;
    return a - 2.0 * pi * floor((a + pi) / (2.0 * pi));
}

int vmm_cmp_double(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}
