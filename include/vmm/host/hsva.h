/*
 * vmm/host/hsva.h -- the HSVA KVLCC2 free-running model tests (SIMMAN 2008, *.dat) as run files.
 *
 * File format: four header lines of text (Windows-1252; the degree sign is the single byte 0xB0,
 * read as opaque bytes), then one row per sample of 12 numbers separated by runs of blanks,
 * labelled `time x0 y0 psi u v p r delta rev thrust torque`, numbers like `.050000000`.
 *
 * What the columns carry (checked against each other on all 13 files, see README
 * "KVLCC2 model tests"; the labels of columns 5-8 are misleading):
 *   time [s]; x0, y0 [m] earth-fixed position; psi [deg] heading;
 *   "u", "v" [m/s]: the EARTH-fixed velocities dx0/dt, dy0/dt (they agree with the central
 *       differences of x0, y0 to 0.0003-0.0008 m/s rms, and not with the ship-fixed velocities
 *       obtained by rotating with psi, 0.06-0.33 m/s rms off in v);
 *   "p" [deg/s]: the YAW rate (agrees with dpsi/dt to 0.03-0.05 deg/s rms, 1-7 % of its rms);
 *   "r" [deg]: the ROLL (heel) ANGLE phi, not a rate and not the yaw rate: a least-squares fit
 *       phi = k u*yaw_rate + k_d delta + c explains it with R^2 0.75-0.96 in every run, with the
 *       same coefficients in all 13 runs (k -3.9..-6.2 deg per m/s^2: heel outward in the turn;
 *       k_d -0.007..-0.011; a static heel c of +0.004..+0.020 deg), while as a roll RATE (the
 *       same fit to d/dt of those regressors) R^2 is only 0.29-0.82, and against the yaw
 *       acceleration 0.28-0.83;
 *   delta [deg] rudder angle (delta > 0 turns to port, as the method's convention);
 *   rev [1/s]; thrust [N]; torque [N m].
 *
 * The run this loader produces, SI and radians (method.md sec. 1):
 *   time [s], x0 y0 [m], psi [rad],
 *   u v [m/s] ship-fixed, rotated from the file's earth-fixed velocities with psi:
 *       u = x0_dot cos psi + y0_dot sin psi, v = -x0_dot sin psi + y0_dot cos psi,
 *   r [rad/s] yaw rate (from the column labelled p), delta [rad], thrust [N], rev [1/s],
 *   phi [rad] roll angle (from the column labelled r), torque [N m],
 *   x0_dot y0_dot [m/s] the file's "u" and "v" columns as they are.
 * Only x0 y0 psi, delta and thrust/rev are measurements in the method's sense; u v r are the tank's
 * estimates, kept for comparison.
 *
 * Errors ("file:line: ..."): fewer than four header lines, a header line that is a data row
 * (missing header), a row without exactly 12 fields, a field that is not a finite number,
 * time not strictly increasing, no data rows.
 */
#ifndef VMM_HOST_HSVA_H
#define VMM_HOST_HSVA_H

#ifdef __cplusplus
extern "C" {
#endif

#include <stddef.h>
#include "vmm/host/err.h"
#include "vmm/host/run.h"

/* Number of header lines and columns of an HSVA .dat file. */
#define VMM_HSVA_HEADER_LINES 4
#define VMM_HSVA_NCOL         12

/* Reads an HSVA .dat file into run (initialised here; free with vmm_run_free). -1 and err. */
int vmm_hsva_read(vmm_run *run, const char *path, vmm_err *err);
/* The same from text held in memory; name is used in messages. */
int vmm_hsva_parse(vmm_run *run, const char *text, size_t len, const char *name, vmm_err *err);

#ifdef __cplusplus
}
#endif

#endif
