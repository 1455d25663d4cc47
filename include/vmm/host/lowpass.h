/*
 * vmm/host/lowpass.h -- the low-pass baseline of method.md sec. 12 (src/host/lowpass.c): the
 * same whole-run result as the EKF + RTS pipeline (vmm/host/filter.h) from a Butterworth filter.
 */
#ifndef VMM_HOST_LOWPASS_H
#define VMM_HOST_LOWPASS_H

#ifdef __cplusplus
extern "C" {
#endif

#include <stddef.h>
#include "vmm/host/err.h"
#include "vmm/host/filter.h"

/* The low-pass baseline (method sec. 12): a first-order Butterworth filter with cut-off fc [Hz]
 * run forward and backward (odd-extended at both ends) on x0, y0 and the unwrapped psi at the
 * median sample rate; velocities by central differences, rotated to body axes; the same filter
 * on u, v, r; accelerations by central differences. res->P, Pf, xf are NULL, nis NaN.
 * Missing measurements are linearly interpolated first. -1 with err for fc <= 0 or
 * fc >= the Nyquist frequency, or fewer than 3 samples. */
int vmm_lowpass_run(vmm_filter_result *res, const double *t, const double *z, size_t n, double fc,
                    vmm_err *err);

/* First-order Butterworth forward-backward filter of y[n] in place, sample rate fs [Hz],
 * cut-off fc [Hz] (0 < fc < fs/2). */
int vmm_lowpass_filtfilt(double *y, size_t n, double fs, double fc);

#ifdef __cplusplus
}
#endif

#endif
