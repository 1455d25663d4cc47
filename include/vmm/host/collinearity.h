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

/* Thresholds of the per-term verdict of the report: a free term is identified by the data when
 * its VIF <= VMM_IDENT_VIF_OK (1 - R^2 of it on the other features >= 0.1, the usual rule) and
 * |value/se| >= VMM_IDENT_T_MIN; "identified, collinear" when 10 < VIF <= 1000; "weakly
 * identified" when VIF > VMM_IDENT_VIF_WEAK; "not identified by these data" when
 * |value/se| < 3 whatever its VIF. An equation whose equilibrated X^T X has a condition number
 * above VMM_IDENT_COND_MAX is called ill-conditioned. Fixed, tied and dropped (inseparable)
 * terms are named as such. */
#define VMM_IDENT_VIF_OK   10.0
#define VMM_IDENT_VIF_WEAK 1000.0
#define VMM_IDENT_T_MIN    3.0
#define VMM_IDENT_COND_MAX 1e8

/* Prints, per dof, the uncentred feature correlations above |0.9|, the variance inflation
 * factor of each coefficient (the diagonal of the inverse equilibrated normal matrix: the
 * regression has no intercept, so the uncentred VIF), the condition number of the equilibrated
 * normal matrix and of the design matrix, and the CHOLMOD cross-check: its factorisation of the
 * same equilibrated matrix (status and L->minor checked; CHOLMOD accepts indefinite matrices
 * without an error), the largest relative difference of its solution from the dense one, and
 * the numerical rank (eigenvalues above rank_tol * lambda_max), and per term whether these data
 * identify it (the thresholds above). Needs the accumulators: pass the same data. Returns 0, or
 * -1 with err. */
int vmm_collinearity_report(FILE *f, const vmm_identify_result *res, const vmm_ship *ship,
                            vmm_thrust_source src, double rank_tol, vmm_err *err);
/* The variance inflation factor of coefficient i of a solved regression: the diagonal of the
 * inverse equilibrated normal matrix, (A_s^-1)_ii = cov_ii D_i^2 / sigma2 (uncentred: the
 * regression has no intercept). NaN when sigma2 is 0 or i >= lr->p. */
double vmm_collinearity_vif(const vmm_lsq_result *lr, size_t i);
/* Warnings on an identified model (identify prints them on stderr, not only with --report),
 * one line each into f with the prefix: a free term with VIF above vif_max, and a free Yv, Nr,
 * Ydelta or Ndelta whose sign contradicts the method's expectation (sec. 6: the damping terms
 * Yv, Nr < 0; the rudder aft: Ydelta > 0, Ndelta < 0). Returns the number of warnings. */
int vmm_identify_warnings(FILE *f, const char *prefix, const vmm_identify_result *res, double vif_max);
/* CHOLMOD solve of the equilibrated system of one solved regression: b_chol[p], the CHOLMOD
 * status and minor (minor == p: positive definite). Returns 0, -1 on a CHOLMOD failure. */
int vmm_cholmod_check(double *b_chol, int *status, size_t *minor, const vmm_lsq *acc, const vmm_real *w,
                      vmm_err *err);

/* Writes the final regressions' design matrices (free features and label per sample) to
 * PREFIX_X.csv, PREFIX_Y.csv, PREFIX_N.csv with, in '#' lines, the coefficients and standard
 * errors of vmm_lsq on exactly those rows and the time it took (for the statsmodels peer). */
int vmm_identify_dump_design(const char *prefix, const vmm_identify_result *res, const vmm_ship *ship,
                             vmm_thrust_source src, vmm_err *err);

#ifdef __cplusplus
}
#endif

#endif
