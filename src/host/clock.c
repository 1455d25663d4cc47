/* clock.c -- vmm/host/clock.h. */
#include "vmm/host/clock.h"

#include <time.h>

double vmm_wall_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}
