/*
 * vmm/host/clock.h -- wall-clock time for the host layer's timing figures (identification
 * phases, the KVLCC2 job, the collinearity report's CHOLMOD time).
 */
#ifndef VMM_HOST_CLOCK_H
#define VMM_HOST_CLOCK_H

#ifdef __cplusplus
extern "C" {
#endif

/* Seconds of CLOCK_MONOTONIC (an arbitrary origin: use differences). */
double vmm_wall_seconds(void);

#ifdef __cplusplus
}
#endif

#endif
