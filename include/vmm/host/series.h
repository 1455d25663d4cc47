/*
 * vmm/host/series.h -- helpers over a sampled series t[n] (src/host/series.c): the time check,
 * the median sample interval, and the one differentiator used by the filter pipeline, the
 * low-pass baseline and the identification.
 */
#ifndef VMM_HOST_SERIES_H
#define VMM_HOST_SERIES_H

#ifdef __cplusplus
extern "C" {
#endif

#include <stddef.h>
#include "vmm/host/err.h"

/* Checks t[n] is finite and strictly increasing: -1 with err "sample k: time ..." otherwise
 * (err->sample = k). */
int vmm_check_times(const double *t, size_t n, vmm_err *err);

/* The median of t[i+1] - t[i] over t[n] [s]; NaN when n < 2 or out of memory. */
double vmm_median_dt(const double *t, size_t n);

/* Derivatives dy of y sampled at t[n] (strictly increasing). Element i of dy is dy[i*ds], of y
 * y[i*ys]; dy must not alias y.
 * span <= 0: second-order central differences for uneven spacing inside, second-order
 *   one-sided at the ends (first-order when n == 2; dy[0] = 0 when n == 1).
 * span > 0 [s] (n >= 2): (y[hi] - y[lo]) / (t[hi] - t[lo]) with lo, hi the outermost samples
 *   within +-span/2 of t[i], at least the neighbours (one-sided at the ends): the windowed
 *   difference that averages a smoother's sample-to-sample jitter. */
void vmm_diff_span(double *dy, size_t ds, const double *y, size_t ys, const double *t, size_t n, double span);
/* vmm_diff_span of m series at once: series j is y[i*ys + j], its derivative dy[i*ds + j]
 * (j < m); the same values as m calls (the window found once per sample). */
void vmm_diff_span_m(double *dy, size_t ds, const double *y, size_t ys, size_t m, const double *t, size_t n,
                     double span);

#ifdef __cplusplus
}
#endif

#endif
