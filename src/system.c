/* system.c -- the equations of motion (method.md sec. 3) in prime units, the state derivative
 * f(x, c) and its analytic Jacobian df/dx (vmm/system.h). */
#include "vmm/system.h"
#include "vmm/propeller.h"

#include <string.h>

#define MAX_EXP 4

vmm_status vmm_system_init(vmm_system *sys, const vmm_ship *ship, const vmm_model *model,
                           vmm_thrust_source thrust_source)
{
    vmm_real half_rho, L, tol;
    size_t k;
    vmm_status st;
    if (!sys || !ship || !model) return VMM_EINVAL;
    if (!model->tX || !model->tYN) return VMM_EINVAL;
    if (model->nX > VMM_MAX_TERMS || model->nYN > VMM_MAX_TERMS) return VMM_ERANGE;
    if (thrust_source != VMM_THRUST_GIVEN && thrust_source != VMM_THRUST_FROM_REV) return VMM_EINVAL;
    st = vmm_ship_check(ship);
    if (st != VMM_OK) return st;
    if (thrust_source == VMM_THRUST_FROM_REV && !ship->has_propeller) return VMM_EINVAL;
    memset(sys, 0, sizeof *sys);
    sys->ship = *ship;
    sys->model = *model;
    sys->thrust_source = thrust_source;
    st = vmm_model_apply_ties(&sys->model);
    if (st != VMM_OK) return st;

    sys->uses_thrust = 0;
    for (k = 0; k < model->nX; k++) {
        const vmm_monomial *e = &model->tX[k].e;
        if (e->u > MAX_EXP || e->v > MAX_EXP || e->r > MAX_EXP || e->delta > MAX_EXP || e->thrust > MAX_EXP)
            return VMM_ERANGE;
        if (e->thrust) sys->uses_thrust = 1;
        if (!VMM_ISFINITE(model->X[k])) return VMM_ENONFINITE;
    }
    for (k = 0; k < model->nYN; k++) {
        const vmm_monomial *e = &model->tYN[k].e;
        if (e->u > MAX_EXP || e->v > MAX_EXP || e->r > MAX_EXP || e->delta > MAX_EXP || e->thrust > MAX_EXP)
            return VMM_ERANGE;
        if (e->thrust) sys->uses_thrust = 1;
        if (!VMM_ISFINITE(sys->model.Y[k]) || !VMM_ISFINITE(model->N[k])) return VMM_ENONFINITE;
    }

    L = ship->L;
    half_rho = VMM_R(0.5) * ship->rho;
    sys->m_p = ship->m / (half_rho * L * L * L);
    sys->Iz_p = ship->I_z / (half_rho * L * L * L * L * L);
    sys->xG_p = ship->x_G / L;
    sys->Mu = sys->m_p - model->Xudot;
    sys->Mvv = sys->m_p - model->Yvdot;
    sys->Mvr = sys->m_p * sys->xG_p - model->Yrdot;
    sys->Mrv = sys->m_p * sys->xG_p - model->Nvdot;
    sys->Mrr = sys->Iz_p - model->Nrdot;
    sys->S = sys->Mvv * sys->Mrr - sys->Mvr * sys->Mrv;
    if (!VMM_ISFINITE(sys->Mu) || !VMM_ISFINITE(sys->S)) return VMM_ENONFINITE;
    tol = VMM_R(1000.0) * VMM_EPS;
    if (VMM_FABS(sys->Mu) <= tol * sys->m_p) return VMM_ESINGULAR;
    if (VMM_FABS(sys->S) <= tol * (VMM_FABS(sys->Mvv * sys->Mrr) + VMM_FABS(sys->Mvr * sys->Mrv)))
        return VMM_ESINGULAR;
    sys->iMu = VMM_R(1.0) / sys->Mu;
    sys->Minv[0] = sys->Mrr / sys->S;
    sys->Minv[1] = -sys->Mvr / sys->S;
    sys->Minv[2] = -sys->Mrv / sys->S;
    sys->Minv[3] = sys->Mvv / sys->S;
    sys->half_rho_L2 = half_rho * L * L;
    sys->iL = VMM_R(1.0) / L;
    sys->iL2 = sys->iL * sys->iL;
    return VMM_OK;
}

vmm_status vmm_system_thrust(vmm_real *thrust, const vmm_system *sys, const vmm_real *x,
                             const vmm_controls *c)
{
    if (!thrust || !sys || !x || !c) return VMM_EINVAL;
    if (sys->thrust_source == VMM_THRUST_GIVEN) {
        if (!VMM_ISFINITE(c->thrust)) return VMM_ENONFINITE;
        *thrust = c->thrust;
        return VMM_OK;
    }
    return vmm_propeller_thrust(thrust, NULL, &sys->ship, x[VMM_U], x[VMM_V], x[VMM_R], c->delta, c->rev);
}

/* Powers p[0..MAX_EXP] of x and their derivatives dp[k] = k x^(k-1). */
static void powers(vmm_real *p, vmm_real *dp, vmm_real x)
{
    p[0] = VMM_R(1.0);
    p[1] = x;
    p[2] = x * x;
    p[3] = p[2] * x;
    p[4] = p[2] * p[2];
    dp[0] = VMM_R(0.0);
    dp[1] = VMM_R(1.0);
    dp[2] = VMM_R(2.0) * x;
    dp[3] = VMM_R(3.0) * p[2];
    dp[4] = VMM_R(4.0) * p[3];
}

vmm_status vmm_system_f(const void *ctx, vmm_real *xdot, vmm_real *dfdx,
                        const vmm_real *x, const vmm_controls *c)
{
    const vmm_system *sys = (const vmm_system *)ctx;
    const vmm_model *mo;
    vmm_real psi, u, v, r, V2, V, iV, up, vp, rp, Tp, T, dT[3], q, iq;
    vmm_real pu[MAX_EXP + 1], pv[MAX_EXP + 1], pr[MAX_EXP + 1], pd[MAX_EXP + 1], pT[MAX_EXP + 1];
    vmm_real dpu[MAX_EXP + 1], dpv[MAX_EXP + 1], dpr[MAX_EXP + 1], dpd[MAX_EXP + 1], dpT[MAX_EXP + 1];
    vmm_real F[3], G[3][4], ap[3], cps, sps, kv, kr;
    const vmm_real m = sys ? sys->m_p : VMM_R(0.0);
    size_t k;
    int i;
    vmm_status st;

    if (!sys || !xdot || !x || !c) return VMM_EINVAL;
    mo = &sys->model;
    psi = x[VMM_PSI];
    u = x[VMM_U];
    v = x[VMM_V];
    r = x[VMM_R];
    if (!VMM_ISFINITE(psi) || !VMM_ISFINITE(u) || !VMM_ISFINITE(v) || !VMM_ISFINITE(r) ||
        !VMM_ISFINITE(c->delta))
        return VMM_ENONFINITE;
    V2 = u * u + v * v;
    V = VMM_SQRT(V2);
    if (!(V >= VMM_MIN_SPEED)) return VMM_ESPEED;
    iV = VMM_R(1.0) / V;
    up = u * iV;
    vp = v * iV;
    rp = r * sys->ship.L * iV;
    q = sys->half_rho_L2 * V2;
    iq = VMM_R(1.0) / q;
    T = VMM_R(0.0);
    dT[0] = dT[1] = dT[2] = VMM_R(0.0);
    if (sys->uses_thrust) {
        if (sys->thrust_source == VMM_THRUST_GIVEN) {
            if (!VMM_ISFINITE(c->thrust)) return VMM_ENONFINITE;
            T = c->thrust;
        } else {
            st = vmm_propeller_thrust(&T, dfdx ? dT : NULL, &sys->ship, u, v, r, c->delta, c->rev);
            if (st != VMM_OK) return st;
        }
    }
    Tp = T * iq;

    powers(pu, dpu, up);
    powers(pv, dpv, vp);
    powers(pr, dpr, rp);
    powers(pd, dpd, c->delta);
    powers(pT, dpT, Tp);

    /* hydrodynamic prime forces and, for the Jacobian, their gradients G[dof][u', v', r', T'] */
    F[0] = F[1] = F[2] = VMM_R(0.0);
    if (dfdx) {
        for (i = 0; i < 3; i++) G[i][0] = G[i][1] = G[i][2] = G[i][3] = VMM_R(0.0);
        for (k = 0; k < mo->nX; k++) {
            const vmm_monomial *e = &mo->tX[k].e;
            const vmm_real cf = mo->X[k];
            const vmm_real dT_ = pd[e->delta] * pT[e->thrust];
            const vmm_real rdT = pr[e->r] * dT_;
            const vmm_real vrdT = pv[e->v] * rdT;
            const vmm_real uv = pu[e->u] * pv[e->v];
            F[0] += cf * pu[e->u] * vrdT;
            G[0][0] += cf * dpu[e->u] * vrdT;
            G[0][1] += cf * pu[e->u] * dpv[e->v] * rdT;
            G[0][2] += cf * uv * dpr[e->r] * dT_;
            G[0][3] += cf * uv * pr[e->r] * pd[e->delta] * dpT[e->thrust];
        }
        for (k = 0; k < mo->nYN; k++) {
            const vmm_monomial *e = &mo->tYN[k].e;
            const vmm_real cy = mo->Y[k], cn = mo->N[k];
            const vmm_real dT_ = pd[e->delta] * pT[e->thrust];
            const vmm_real rdT = pr[e->r] * dT_;
            const vmm_real vrdT = pv[e->v] * rdT;
            const vmm_real uv = pu[e->u] * pv[e->v];
            const vmm_real val = pu[e->u] * vrdT;
            const vmm_real gu = dpu[e->u] * vrdT;
            const vmm_real gv = pu[e->u] * dpv[e->v] * rdT;
            const vmm_real gr = uv * dpr[e->r] * dT_;
            const vmm_real gT = uv * pr[e->r] * pd[e->delta] * dpT[e->thrust];
            F[1] += cy * val;
            F[2] += cn * val;
            G[1][0] += cy * gu;
            G[1][1] += cy * gv;
            G[1][2] += cy * gr;
            G[1][3] += cy * gT;
            G[2][0] += cn * gu;
            G[2][1] += cn * gv;
            G[2][2] += cn * gr;
            G[2][3] += cn * gT;
        }
    } else {
        for (k = 0; k < mo->nX; k++) {
            const vmm_monomial *e = &mo->tX[k].e;
            F[0] += mo->X[k] * pu[e->u] * pv[e->v] * pr[e->r] * pd[e->delta] * pT[e->thrust];
        }
        for (k = 0; k < mo->nYN; k++) {
            const vmm_monomial *e = &mo->tYN[k].e;
            const vmm_real val = pu[e->u] * pv[e->v] * pr[e->r] * pd[e->delta] * pT[e->thrust];
            F[1] += mo->Y[k] * val;
            F[2] += mo->N[k] * val;
        }
    }

    /* rigid-body terms (sec. 3 divided by 1/2 rho V^2 L^2 and 1/2 rho V^2 L^3) */
    if (mo->linear_eom) {
        F[1] -= m * rp;
        F[2] -= m * sys->xG_p * rp;
        if (dfdx) {
            G[1][2] -= m;
            G[2][2] -= m * sys->xG_p;
        }
    } else {
        F[0] += m * rp * vp + m * sys->xG_p * rp * rp;
        F[1] -= m * up * rp;
        F[2] -= m * sys->xG_p * up * rp;
        if (dfdx) {
            G[0][1] += m * rp;
            G[0][2] += m * vp + VMM_R(2.0) * m * sys->xG_p * rp;
            G[1][0] -= m * rp;
            G[1][2] -= m * up;
            G[2][0] -= m * sys->xG_p * rp;
            G[2][2] -= m * sys->xG_p * up;
        }
    }

    /* prime accelerations, then SI */
    ap[0] = sys->iMu * F[0];
    ap[1] = sys->Minv[0] * F[1] + sys->Minv[1] * F[2];
    ap[2] = sys->Minv[2] * F[1] + sys->Minv[3] * F[2];
    kv = V2 * sys->iL;
    kr = V2 * sys->iL2;
    cps = VMM_COS(psi);
    sps = VMM_SIN(psi);
    xdot[VMM_X0] = u * cps - v * sps;
    xdot[VMM_Y0] = u * sps + v * cps;
    xdot[VMM_PSI] = r;
    xdot[VMM_U] = ap[0] * kv;
    xdot[VMM_V] = ap[1] * kv;
    xdot[VMM_R] = ap[2] * kr;
    for (i = 3; i < 6; i++)
        if (!VMM_ISFINITE(xdot[i])) return VMM_ENONFINITE;

    if (dfdx) {
        /* P[p][j]: d(u', v', r', T')/d(u, v, r) */
        const vmm_real iV3 = iV * iV * iV;
        const vmm_real L = sys->ship.L;
        vmm_real P[4][3], H[3][3], D[3][3];
        int j;
        P[0][0] = v * v * iV3;
        P[0][1] = -u * v * iV3;
        P[0][2] = VMM_R(0.0);
        P[1][0] = -u * v * iV3;
        P[1][1] = u * u * iV3;
        P[1][2] = VMM_R(0.0);
        P[2][0] = -r * L * u * iV3;
        P[2][1] = -r * L * v * iV3;
        P[2][2] = L * iV;
        P[3][0] = -VMM_R(2.0) * Tp * u * iV * iV + dT[0] * iq;
        P[3][1] = -VMM_R(2.0) * Tp * v * iV * iV + dT[1] * iq;
        P[3][2] = dT[2] * iq;
        for (i = 0; i < 3; i++)
            for (j = 0; j < 3; j++)
                H[i][j] = G[i][0] * P[0][j] + G[i][1] * P[1][j] + G[i][2] * P[2][j] + G[i][3] * P[3][j];
        /* D = d a'/d(u, v, r) = M^-1 H */
        for (j = 0; j < 3; j++) {
            D[0][j] = sys->iMu * H[0][j];
            D[1][j] = sys->Minv[0] * H[1][j] + sys->Minv[1] * H[2][j];
            D[2][j] = sys->Minv[2] * H[1][j] + sys->Minv[3] * H[2][j];
        }
        for (i = 0; i < 36; i++) dfdx[i] = VMM_R(0.0);
        dfdx[VMM_X0 * 6 + VMM_PSI] = -u * sps - v * cps;
        dfdx[VMM_X0 * 6 + VMM_U] = cps;
        dfdx[VMM_X0 * 6 + VMM_V] = -sps;
        dfdx[VMM_Y0 * 6 + VMM_PSI] = u * cps - v * sps;
        dfdx[VMM_Y0 * 6 + VMM_U] = sps;
        dfdx[VMM_Y0 * 6 + VMM_V] = cps;
        dfdx[VMM_PSI * 6 + VMM_R] = VMM_R(1.0);
        for (j = 0; j < 3; j++) {
            dfdx[VMM_U * 6 + 3 + j] = kv * D[0][j];
            dfdx[VMM_V * 6 + 3 + j] = kv * D[1][j];
            dfdx[VMM_R * 6 + 3 + j] = kr * D[2][j];
        }
        /* d(V^2)/du = 2u, d(V^2)/dv = 2v in the SI scale factors */
        {
            const vmm_real twoL = VMM_R(2.0) * sys->iL, twoL2 = VMM_R(2.0) * sys->iL2;
            dfdx[VMM_U * 6 + VMM_U] += twoL * u * ap[0];
            dfdx[VMM_U * 6 + VMM_V] += twoL * v * ap[0];
            dfdx[VMM_V * 6 + VMM_U] += twoL * u * ap[1];
            dfdx[VMM_V * 6 + VMM_V] += twoL * v * ap[1];
            dfdx[VMM_R * 6 + VMM_U] += twoL2 * u * ap[2];
            dfdx[VMM_R * 6 + VMM_V] += twoL2 * v * ap[2];
        }
        for (i = 18; i < 36; i++)
            if (!VMM_ISFINITE(dfdx[i])) return VMM_ENONFINITE;
    }
    return VMM_OK;
}
