/*
 * vmm/host/collinearity.h -- the multicollinearity report of method.md sec. 10 on an
 * identification result, its CHOLMOD cross-check, and the design-matrix dump for the peers
 * (src/host/collinearity.c).
 */
#ifndef VMM_HOST_COLLINEARITY_H
#define VMM_HOST_COLLINEARITY_H

#ifdef __cplusplus
extern "C" {
#endif

#include <stddef.h>
#include <stdio.h>
#include "vmm/lsq.h"
#include "vmm/ship.h"
#include "vmm/system.h"
#include "vmm/host/err.h"
#include "vmm/host/identify.h"

/* Prints, per dof, the uncentred feature correlations above |0.9|, the variance inflation
 * factor of each coefficient (the diagonal of the inverse equilibrated normal matrix: the
 * regression has no intercept, so the uncentred VIF), the condition number of the equilibrated
 * normal matrix and of the design matrix, and the CHOLMOD cross-check: its factorisation of the
 * same equilibrated matrix (status and L->minor checked; CHOLMOD accepts indefinite matrices
 * without an error), the largest relative difference of its solution from the dense one, and
 * the numerical rank (eigenvalues above rank_tol * lambda_max). Needs the accumulators: pass
 * the same data. Returns 0, or -1 with err. */
int vmm_collinearity_report(FILE *f, const vmm_identify_result *res, const vmm_ship *ship,
                            vmm_thrust_source src, double rank_tol, vmm_err *err);
/* CHOLMOD solve of the equilibrated system of one solved regression: b_chol[p], the CHOLMOD
 * status and minor (minor == p: positive definite). Returns 0, -1 on a CHOLMOD failure. */
int vmm_cholmod_check(double *b_chol, int *status, size_t *minor, const vmm_lsq *acc,
                      const vmm_real *w, vmm_err *err);

/* Writes the final regressions' design matrices (free features and label per sample) to
 * PREFIX_X.csv, PREFIX_Y.csv, PREFIX_N.csv with, in '#' lines, the coefficients and standard
 * errors of vmm_lsq on exactly those rows and the time it took (for the statsmodels peer). */
int vmm_identify_dump_design(const char *prefix, const vmm_identify_result *res, const vmm_ship *ship,
                             vmm_thrust_source src, vmm_err *err);

#ifdef __cplusplus
}
#endif

#endif
