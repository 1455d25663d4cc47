/* tests/float_driver.h -- the synthetic filter run of test_float, compiled twice (float and
 * double core; see mk/float.mk). Each copy is partially linked with its own core and all its
 * symbols but these entry points are made local, so both live in one test binary.
 * The interface is plain double whatever the real type inside. */
#ifndef VMM_FLOAT_DRIVER_H
#define VMM_FLOAT_DRIVER_H

#include <stddef.h>

#define FDRV_NMAX 3000 /* samples: 30 s at 100 Hz */

/* Simulates the firmware stub (examples/firmware/wpcc.c: wPCC MAVMM truth, 20/20 zigzag,
 * 100 Hz, noise 0.0167 m / 0.167 deg) for n <= FDRV_NMAX samples: z[n*3] measurements,
 * delta[n], thrust[n] the controls held over each sample (sample k's interval ends at z_k),
 * truth[n*6] the true states. Returns 0, or the failing vmm_status. */
int vmm_fdrv_float_simulate(double *z, double *delta, double *thrust, double *truth, size_t n);
int vmm_fdrv_double_simulate(double *z, double *delta, double *thrust, double *truth, size_t n);

/* EKF (Euler, method sec. 7 wPCC later-pass covariances, gate off) then RTS over the
 * samples: xf[n*6] filtered, xs[n*6] smoothed. Returns 0, or the failing vmm_status. */
int vmm_fdrv_float_filter(double *xf, double *xs, const double *z, const double *delta, const double *thrust,
                          size_t n);
int vmm_fdrv_double_filter(double *xf, double *xs, const double *z, const double *delta, const double *thrust,
                           size_t n);

#endif
