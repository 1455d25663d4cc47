/*
 * vmm/host/captive.h -- static captive (PMM / towing-carriage) force tests: the table reader,
 * the force prediction of a model at every test condition, and the captive rows of a hybrid
 * identification (one more row of the per-dof normal equations per test).
 *
 * A captive table is a CSV file (data/kvlcc2/captive/captive.csv, the SIMMAN KVLCC2 tests): a
 * header row of column names, then one test per row, comma separated, fields may be padded with
 * blanks, names may be quoted ("X'"). Columns by name, any order, others ignored (text columns
 * such as `test type` too):
 *   required  beta(deg)   drift angle beta [deg], |beta| <= 90; v = -U sin beta, u = U cos beta
 *             delta(deg)  rudder angle [deg] (positive: Y > 0, N < 0, as in the runs)
 *             Speed(m/s)  carriage speed U [m/s], > 0
 *             X' Y' N'    total prime forces on the model (hull + rudder + propeller):
 *                         X/(1/2 rho U^2 L^2), Y likewise, N/(1/2 rho U^2 L^3)
 *   optional  Run No.     test number (for messages and the table; default the row number)
 *             rps         propeller rate [1/s] (needed for thrust from the propeller model)
 *             r           prime yaw rate; must be 0 (static tests only: a rotating-arm row would
 *                         need the centripetal terms, which this reader does not model)
 *             TX'         measured propeller thrust, prime like X' (thrust source "measured")
 * Errors: "FILE:LINE:COLUMN: field 'NAME': problem" (a missing required column names the
 * header line; a non-number, beta outside +-90 deg, U <= 0, r != 0, a row with too few fields).
 */
#ifndef VMM_HOST_CAPTIVE_H
#define VMM_HOST_CAPTIVE_H

#include <stddef.h>
#include <stdio.h>
#include "vmm/model.h"
#include "vmm/invdyn.h"
#include "vmm/host/err.h"

#ifdef __cplusplus
extern "C" {
#endif

#define VMM_CAPTIVE_MAX 512 /* tests per table */

typedef struct vmm_captive_row {
    long run_no;        /* test number (Run No., else the data row number) */
    double beta, delta; /* [rad] */
    double U;           /* [m/s] */
    double rev;         /* [1/s], NaN without an rps column */
    double X, Y, N;     /* measured prime forces */
    double TX;          /* measured prime thrust, NaN without a TX' column */
    size_t line;        /* line in the file */
} vmm_captive_row;

typedef struct vmm_captive {
    size_t n;
    vmm_captive_row row[VMM_CAPTIVE_MAX];
    char name[256]; /* file name for messages */
    int has_kt;     /* 1: kt below replaces the ship's K_T (vmm_captive_open_water) */
    double kt[3];
} vmm_captive;

/* Reads / parses (text[len], name for messages) a captive table into c. -1 with err. */
int vmm_captive_read(vmm_captive *c, const char *path, vmm_err *err);
int vmm_captive_parse(vmm_captive *c, const char *text, size_t len, const char *name, vmm_err *err);

/* Where the thrust of a captive test comes from. */
typedef enum vmm_captive_thrust {
    VMM_CAPTIVE_THRUST_AUTO = 0,    /* the ship's propeller model at the test's rps when the ship
                                       has one (and the table rps), else the measured TX' */
    VMM_CAPTIVE_THRUST_MODEL = 1,   /* the ship's propeller model (error without one or rps) */
    VMM_CAPTIVE_THRUST_MEASURED = 2 /* the table's TX' column */
} vmm_captive_thrust;

/* The primed sample of test i: prime[VMM_NPRIME] = u' = cos beta, v' = -sin beta, r' = 0,
 * delta [rad], T' (thrust / (1/2 rho U^2 L^2)), V = U [m/s]. The thrust is computed only when
 * the model in sys uses it (else T' = 0). sys: ship, model and its propeller (sys->ship).
 * -1 with err naming the file and line. */
int vmm_captive_prime(double *prime, const vmm_captive *c, size_t i, const vmm_system *sys,
                      vmm_captive_thrust src, vmm_err *err);

/* The open-water curve of the propeller used in the captive tests (J and Kt columns,
 * vmm_open_water_read): its quadratic K_T fit is kept in c and replaces the ship's kt0 kt1 kt2
 * whenever the thrust of a test comes from the propeller model (the ship's wake model is kept).
 * -1 with err. */
int vmm_captive_open_water(vmm_captive *c, const char *path, vmm_err *err);

/* Model forces pred[n][3] (X' Y' N') at every test of c (pred[3 * c->n]), and the RMS errors
 * over RMS measured, rel[3] (may be NULL). The model's ties are applied (copy). -1 with err. */
int vmm_captive_predict(double *pred, double *rel, const vmm_captive *c, const vmm_ship *ship,
                        const vmm_model *model, vmm_captive_thrust src, vmm_err *err);

/* Prints the table (run, beta, delta, U, T', measured and predicted X' Y' N') and the lines
 * rms_error_X_rel, rms_error_Y_rel, rms_error_N_rel. pred as from vmm_captive_predict. */
void vmm_captive_fprint(FILE *f, const vmm_captive *c, const double *pred, const double *rel, int table);

/* ---- hybrid identification ---- */
/* Adds test i as one row of each dof's normal equations of id (the model template, flags and
 * fixed terms of id->sys.model): the label is the measured force minus the fixed terms (a static
 * test: the added-mass and rigid-body terms of the inverse dynamics vanish), the Y accumulator
 * carries the tied monomials as extra label columns as vmm_invdyn_reg_add does; the row of dof d is
 * scaled by sqrt(w[d]) (w[3] > 0: the weight relative to one free-running sample). -1 with err. */
int vmm_captive_ident_add(vmm_invdyn_reg *id, const vmm_captive *c, size_t i, const double *w,
                          vmm_captive_thrust src, vmm_err *err);
/* Residuals of test i under a model (measured minus model force, unweighted) into res[3], and
 * the regression labels (force minus fixed and tied terms) into lab[3] (may be NULL). */
int vmm_captive_residual(double *res, double *lab, const vmm_captive *c, size_t i, const vmm_system *sys,
                         vmm_captive_thrust src, vmm_err *err);

#ifdef __cplusplus
}
#endif

#endif
