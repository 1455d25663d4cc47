/* tests/ekf_testmodels.h -- small dynamics used by the EKF/RTS/filter tests (header-only).
 *
 * lin_f: a linear (affine) ship model at constant speed U = 1 m/s, i.e. an LVMM-type sway/yaw
 * model with the kinematics linearised about a straight course psi = 0:
 *   x0' = u,  y0' = v + U psi,  psi' = r,
 *   u'  = -0.1 (u - U) + 0.01 thrust,
 *   v'  = -0.5 v - 0.2 r + 0.3 delta,
 *   r'  = -0.1 v - 0.8 r - 0.4 delta.
 * The Euler transition A = I + dt F is then exact for the filter, so EKF = KF and RTS = the
 * linear-Gaussian smoother; the tests compare it with a batch least-squares solution.
 *
 * kin_f: nonlinear kinematics with constant-velocity body speeds (x0' = u cos psi - v sin psi,
 * y0' = u sin psi + v cos psi, psi' = r, u' = v' = r' = 0), with its analytic Jacobian. */
#ifndef EKF_TESTMODELS_H
#define EKF_TESTMODELS_H

#include <math.h>
#include <string.h>
#include "vmm/dynamics.h"

static const vmm_real LIN_U = 1.0;

static inline void lin_F(vmm_real *F)
{
    memset(F, 0, 36 * sizeof *F);
    F[VMM_IJ(0, 3)] = 1.0;
    F[VMM_IJ(1, 4)] = 1.0;
    F[VMM_IJ(1, 2)] = LIN_U;
    F[VMM_IJ(2, 5)] = 1.0;
    F[VMM_IJ(3, 3)] = -0.1;
    F[VMM_IJ(4, 4)] = -0.5;
    F[VMM_IJ(4, 5)] = -0.2;
    F[VMM_IJ(5, 4)] = -0.1;
    F[VMM_IJ(5, 5)] = -0.8;
}

static inline void lin_b(vmm_real *b, const vmm_controls *c)
{
    b[0] = b[1] = b[2] = 0.0;
    b[3] = 0.1 * LIN_U + 0.01 * c->thrust;
    b[4] = 0.3 * c->delta;
    b[5] = -0.4 * c->delta;
}

static inline vmm_status lin_f(const void *ctx, vmm_real *xdot, vmm_real *dfdx, const vmm_real *x,
                               const vmm_controls *c)
{
    vmm_real F[36], b[6];
    int i, j;
    (void)ctx;
    lin_F(F);
    lin_b(b, c);
    for (i = 0; i < 6; i++) {
        vmm_real s = b[i];
        for (j = 0; j < 6; j++) s += F[VMM_IJ(i, j)] * x[j];
        xdot[i] = s;
    }
    if (dfdx) memcpy(dfdx, F, sizeof F);
    return VMM_OK;
}

static inline vmm_status kin_f(const void *ctx, vmm_real *xdot, vmm_real *dfdx, const vmm_real *x,
                               const vmm_controls *c)
{
    vmm_real cp = (vmm_real)cos(x[2]), sp = (vmm_real)sin(x[2]);
    (void)ctx;
    (void)c;
    xdot[0] = x[3] * cp - x[4] * sp;
    xdot[1] = x[3] * sp + x[4] * cp;
    xdot[2] = x[5];
    xdot[3] = xdot[4] = xdot[5] = 0.0;
    if (dfdx) {
        memset(dfdx, 0, 36 * sizeof *dfdx);
        dfdx[VMM_IJ(0, 2)] = -x[3] * sp - x[4] * cp;
        dfdx[VMM_IJ(0, 3)] = cp;
        dfdx[VMM_IJ(0, 4)] = -sp;
        dfdx[VMM_IJ(1, 2)] = x[3] * cp - x[4] * sp;
        dfdx[VMM_IJ(1, 3)] = sp;
        dfdx[VMM_IJ(1, 4)] = cp;
        dfdx[VMM_IJ(2, 5)] = 1.0;
    }
    return VMM_OK;
}

/* A nonlinear f with coupled velocity dynamics (for the RK4-transition check). */
static inline vmm_status nl_f(const void *ctx, vmm_real *xdot, vmm_real *dfdx, const vmm_real *x,
                              const vmm_controls *c)
{
    vmm_real J[36];
    kin_f(ctx, xdot, J, x, c);
    xdot[3] = -0.2 * x[3] * x[3] + 0.1 * x[5] * x[4];
    xdot[4] = -0.7 * x[4] - 0.3 * x[3] * x[5] + 0.2 * c->delta;
    xdot[5] = -0.5 * x[5] * fabs(x[5]) - 0.2 * x[4] - 0.3 * c->delta;
    if (dfdx) {
        memcpy(dfdx, J, sizeof J);
        dfdx[VMM_IJ(3, 3)] = -0.4 * x[3];
        dfdx[VMM_IJ(3, 4)] = 0.1 * x[5];
        dfdx[VMM_IJ(3, 5)] = 0.1 * x[4];
        dfdx[VMM_IJ(4, 3)] = -0.3 * x[5];
        dfdx[VMM_IJ(4, 4)] = -0.7;
        dfdx[VMM_IJ(4, 5)] = -0.3 * x[3];
        dfdx[VMM_IJ(5, 4)] = -0.2;
        dfdx[VMM_IJ(5, 5)] = -1.0 * fabs(x[5]);
    }
    return VMM_OK;
}

/* Deterministic Gaussian random numbers (xorshift64* + Box-Muller). */
typedef struct trng {
    unsigned long long s;
    int have;
    double spare;
} trng;

static inline double trng_uniform(trng *g)
{
    g->s ^= g->s >> 12;
    g->s ^= g->s << 25;
    g->s ^= g->s >> 27;
    return ((double)((g->s * 2685821657736338717ULL) >> 11) + 0.5) / 9007199254740992.0;
}

static inline double trng_normal(trng *g)
{
    double u1, u2, rr;
    if (g->have) {
        g->have = 0;
        return g->spare;
    }
    u1 = trng_uniform(g);
    u2 = trng_uniform(g);
    rr = sqrt(-2.0 * log(u1));
    g->spare = rr * sin(2.0 * VMM_PI_D * u2);
    g->have = 1;
    return rr * cos(2.0 * VMM_PI_D * u2);
}

#endif
