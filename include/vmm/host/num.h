/*
 * vmm/host/num.h -- small numeric helpers shared by the host layer (double precision).
 */
#ifndef VMM_HOST_NUM_H
#define VMM_HOST_NUM_H

/* a wrapped into [-pi, pi) [rad]. */
double vmm_wrap_pi(double a);
/* qsort comparator of doubles, ascending. */
int vmm_cmp_double(const void *a, const void *b);

#endif
