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
    if (model->nX > VMM_MAX_TERMS || model->nYN > VMM_MAX_TERMS) return VMM_ERANGE;
    if (thrust_source != VMM_THRUST_GIVEN && thrust_source != VMM_THRUST_FROM_REV) return VMM_EINVAL;
    st = vmm_ship_check(ship);
    if (st != VMM_OK) return st;
    if (thrust_source == VMM_THRUST_FROM_REV && !ship->has_propeller) return VMM_EINVAL;
    memset(sys, 0, sizeof *sys);
    sys->ship = *ship;
    sys->model = *model;
    sys->thrust_source = thrust_source;
    (void)vmm_model_set_flow(&sys->model, ship); /* the rudder terms' inflow from this ship */
    st = vmm_model_apply_ties(&sys->model);
    if (st != VMM_OK) return st;

    sys->uses_thrust = vmm_model_uses_thrust(model);
    for (k = 0; k < model->nX; k++) {
        const vmm_monomial *e = &model->tX[k].e;
        if (vmm_monomial_is_rudder(e)) sys->has_rudder = 1;
        else if (e->u > MAX_EXP || e->v > MAX_EXP || e->r > MAX_EXP || e->delta > MAX_EXP ||
                 e->thrust > MAX_EXP)
            return VMM_ERANGE;
        if (!VMM_ISFINITE(model->X[k])) return VMM_ENONFINITE;
    }
    for (k = 0; k < model->nYN; k++) {
        const vmm_monomial *e = &model->tYN[k].e;
        if (vmm_monomial_is_rudder(e)) sys->has_rudder = 1;
        else if (e->u > MAX_EXP || e->v > MAX_EXP || e->r > MAX_EXP || e->delta > MAX_EXP ||
                 e->thrust > MAX_EXP)
            return VMM_ERANGE;
        if (!VMM_ISFINITE(sys->model.Y[k]) || !VMM_ISFINITE(model->N[k])) return VMM_ENONFINITE;
    }
    if (sys->has_rudder && vmm_ship_rudder_check(ship, NULL) != VMM_OK) return VMM_EINVAL;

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

/* The primed sample of a state: u', v', r', T' with V, 1/V, V^2, the dynamic pressure
 * q = 1/2 rho L^2 V^2 and the thrust T [N] with its gradient dT/d(u, v, r). */
typedef struct prime_sample {
    vmm_real V2, V, iV, up, vp, rp, q, iq, T, Tp, dT[3];
} prime_sample;

/* Primes the velocities of x; dT is computed only when jac != 0 and the thrust is predicted. */
static vmm_status prime_velocities(prime_sample *p, const vmm_system *sys, const vmm_real *x,
                                   const vmm_controls *c, int jac)
{
    const vmm_real u = x[VMM_U], v = x[VMM_V], r = x[VMM_R];
    vmm_status st;
    p->V2 = u * u + v * v;
    p->V = VMM_SQRT(p->V2);
    if (!(p->V >= VMM_MIN_SPEED)) return VMM_ESPEED;
    p->iV = VMM_R(1.0) / p->V;
    p->up = u * p->iV;
    p->vp = v * p->iV;
    p->rp = r * sys->ship.L * p->iV;
    p->q = sys->half_rho_L2 * p->V2;
    p->iq = VMM_R(1.0) / p->q;
    p->T = VMM_R(0.0);
    p->dT[0] = p->dT[1] = p->dT[2] = VMM_R(0.0);
    if (sys->uses_thrust) {
        if (sys->thrust_source == VMM_THRUST_GIVEN) {
            if (!VMM_ISFINITE(c->thrust)) return VMM_ENONFINITE;
            p->T = c->thrust;
        } else {
            st = vmm_propeller_thrust(&p->T, jac ? p->dT : NULL, &sys->ship, u, v, r, c->delta, c->rev);
            if (st != VMM_OK) return st;
        }
    }
    p->Tp = p->T * p->iq;
    return VMM_OK;
}

/* Powers of the primed quantities and their derivatives, one table per factor; the rudder
 * features phi_YN, phi_X and their gradients (vmm_rudder_features) when the model has a rudder
 * term. */
typedef struct prime_powers {
    vmm_real pu[MAX_EXP + 1], pv[MAX_EXP + 1], pr[MAX_EXP + 1], pd[MAX_EXP + 1], pT[MAX_EXP + 1];
    vmm_real dpu[MAX_EXP + 1], dpv[MAX_EXP + 1], dpr[MAX_EXP + 1], dpd[MAX_EXP + 1], dpT[MAX_EXP + 1];
    vmm_real phi[2], dphi[10];
} prime_powers;

/* Hydrodynamic prime forces F[X, Y, N] of every term. */
static void hydro_forces(vmm_real *F, const vmm_model *mo, const prime_powers *w)
{
    size_t k;
    F[0] = F[1] = F[2] = VMM_R(0.0);
    for (k = 0; k < mo->nX; k++) {
        const vmm_monomial *e = &mo->tX[k].e;
        if (VMM_MONOMIAL_IS_RUDDER(e)) {
            F[0] += mo->X[k] * w->phi[1];
            continue;
        }
        F[0] += mo->X[k] * w->pu[e->u] * w->pv[e->v] * w->pr[e->r] * w->pd[e->delta] * w->pT[e->thrust];
    }
    for (k = 0; k < mo->nYN; k++) {
        const vmm_monomial *e = &mo->tYN[k].e;
        vmm_real val;
        if (VMM_MONOMIAL_IS_RUDDER(e)) {
            F[1] += mo->Y[k] * w->phi[0];
            F[2] += mo->N[k] * w->phi[0];
            continue;
        }
        val = w->pu[e->u] * w->pv[e->v] * w->pr[e->r] * w->pd[e->delta] * w->pT[e->thrust];
        F[1] += mo->Y[k] * val;
        F[2] += mo->N[k] * val;
    }
}

/* The same forces and their gradients G[dof][u', v', r', T']. */
static void hydro_forces_grad(vmm_real *F, vmm_real G[3][4], const vmm_model *mo, const prime_powers *w)
{
    size_t k;
    int i;
    F[0] = F[1] = F[2] = VMM_R(0.0);
    for (i = 0; i < 3; i++) G[i][0] = G[i][1] = G[i][2] = G[i][3] = VMM_R(0.0);
    for (k = 0; k < mo->nX; k++) {
        const vmm_monomial *e = &mo->tX[k].e;
        const vmm_real cf = mo->X[k];
        vmm_real dT_, rdT, vrdT, uv;
        if (VMM_MONOMIAL_IS_RUDDER(e)) { /* the rudder feature: d/d(u', v', r', T'), delta is a control */
            F[0] += cf * w->phi[1];
            G[0][0] += cf * w->dphi[5];
            G[0][1] += cf * w->dphi[6];
            G[0][2] += cf * w->dphi[7];
            G[0][3] += cf * w->dphi[9];
            continue;
        }
        dT_ = w->pd[e->delta] * w->pT[e->thrust];
        rdT = w->pr[e->r] * dT_;
        vrdT = w->pv[e->v] * rdT;
        uv = w->pu[e->u] * w->pv[e->v];
        F[0] += cf * w->pu[e->u] * vrdT;
        G[0][0] += cf * w->dpu[e->u] * vrdT;
        G[0][1] += cf * w->pu[e->u] * w->dpv[e->v] * rdT;
        G[0][2] += cf * uv * w->dpr[e->r] * dT_;
        G[0][3] += cf * uv * w->pr[e->r] * w->pd[e->delta] * w->dpT[e->thrust];
    }
    for (k = 0; k < mo->nYN; k++) {
        const vmm_monomial *e = &mo->tYN[k].e;
        const vmm_real cy = mo->Y[k], cn = mo->N[k];
        vmm_real dT_, rdT, vrdT, uv, val, gu, gv, gr, gT;
        if (VMM_MONOMIAL_IS_RUDDER(e)) {
            val = w->phi[0];
            gu = w->dphi[0];
            gv = w->dphi[1];
            gr = w->dphi[2];
            gT = w->dphi[4];
        } else {
            dT_ = w->pd[e->delta] * w->pT[e->thrust];
            rdT = w->pr[e->r] * dT_;
            vrdT = w->pv[e->v] * rdT;
            uv = w->pu[e->u] * w->pv[e->v];
            val = w->pu[e->u] * vrdT;
            gu = w->dpu[e->u] * vrdT;
            gv = w->pu[e->u] * w->dpv[e->v] * rdT;
            gr = uv * w->dpr[e->r] * dT_;
            gT = uv * w->pr[e->r] * w->pd[e->delta] * w->dpT[e->thrust];
        }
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
}

/* Adds the rigid-body terms (sec. 3 divided by 1/2 rho V^2 L^2 and 1/2 rho V^2 L^3) to F and,
 * when G != NULL, to its gradients. */
static void rigid_body_forces(vmm_real *F, vmm_real G[3][4], const vmm_system *sys, const prime_sample *p)
{
    const vmm_real m = sys->m_p, up = p->up, vp = p->vp, rp = p->rp;
    if (sys->model.linear_eom) {
        F[1] -= m * rp;
        F[2] -= m * sys->xG_p * rp;
        if (G) {
            G[1][2] -= m;
            G[2][2] -= m * sys->xG_p;
        }
    } else {
        F[0] += m * rp * vp + m * sys->xG_p * rp * rp;
        F[1] -= m * up * rp;
        F[2] -= m * sys->xG_p * up * rp;
        if (G) {
            G[0][1] += m * rp;
            G[0][2] += m * vp + VMM_R(2.0) * m * sys->xG_p * rp;
            G[1][0] -= m * rp;
            G[1][2] -= m * up;
            G[2][0] -= m * sys->xG_p * rp;
            G[2][2] -= m * sys->xG_p * up;
        }
    }
}

/* a = M^-1 F for the prime mass matrix (u decoupled, v-r block by its precomputed inverse);
 * a[3], F[3]; stride lets a and F be columns of row-major 3 x 3 matrices. */
static void mass_solve(vmm_real *a, const vmm_system *sys, const vmm_real *F, size_t stride)
{
    a[0] = sys->iMu * F[0];
    a[stride] = sys->Minv[0] * F[stride] + sys->Minv[1] * F[2 * stride];
    a[2 * stride] = sys->Minv[2] * F[stride] + sys->Minv[3] * F[2 * stride];
}

/* df/dx[VMM_NX * VMM_NX] by the chain rule: kinematics, then the prime accelerations ap through
 * u', v', r', T' (their gradients G) and the SI scale factors V^2/L, V^2/L^2. */
static vmm_status jacobian_chain(vmm_real *dfdx, const vmm_system *sys, const prime_sample *p,
                                 const vmm_real G[3][4], const vmm_real *ap, const vmm_real *x, vmm_real cps,
                                 vmm_real sps)
{
    const vmm_real u = x[VMM_U], v = x[VMM_V], r = x[VMM_R];
    const vmm_real iV = p->iV, iV3 = iV * iV * iV, L = sys->ship.L;
    const vmm_real kv = p->V2 * sys->iL, kr = p->V2 * sys->iL2;
    const vmm_real twoL = VMM_R(2.0) * sys->iL, twoL2 = VMM_R(2.0) * sys->iL2;
    vmm_real P[4][3], H[3][3], D[3][3];
    int i, j;
    /* P[p][j]: d(u', v', r', T')/d(u, v, r) */
    P[0][0] = v * v * iV3;
    P[0][1] = -u * v * iV3;
    P[0][2] = VMM_R(0.0);
    P[1][0] = -u * v * iV3;
    P[1][1] = u * u * iV3;
    P[1][2] = VMM_R(0.0);
    P[2][0] = -r * L * u * iV3;
    P[2][1] = -r * L * v * iV3;
    P[2][2] = L * iV;
    P[3][0] = -VMM_R(2.0) * p->Tp * u * iV * iV + p->dT[0] * p->iq;
    P[3][1] = -VMM_R(2.0) * p->Tp * v * iV * iV + p->dT[1] * p->iq;
    P[3][2] = p->dT[2] * p->iq;
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++)
            H[i][j] = G[i][0] * P[0][j] + G[i][1] * P[1][j] + G[i][2] * P[2][j] + G[i][3] * P[3][j];
    /* D = d a'/d(u, v, r) = M^-1 H, column by column */
    for (j = 0; j < 3; j++) mass_solve(&D[0][j], sys, &H[0][j], 3);
    for (i = 0; i < VMM_NX * VMM_NX; i++) dfdx[i] = VMM_R(0.0);
    dfdx[VMM_IJ(VMM_X0, VMM_PSI)] = -u * sps - v * cps;
    dfdx[VMM_IJ(VMM_X0, VMM_U)] = cps;
    dfdx[VMM_IJ(VMM_X0, VMM_V)] = -sps;
    dfdx[VMM_IJ(VMM_Y0, VMM_PSI)] = u * cps - v * sps;
    dfdx[VMM_IJ(VMM_Y0, VMM_U)] = sps;
    dfdx[VMM_IJ(VMM_Y0, VMM_V)] = cps;
    dfdx[VMM_IJ(VMM_PSI, VMM_R)] = VMM_R(1.0);
    for (j = 0; j < 3; j++) {
        dfdx[VMM_IJ(VMM_U, VMM_U + j)] = kv * D[0][j];
        dfdx[VMM_IJ(VMM_V, VMM_U + j)] = kv * D[1][j];
        dfdx[VMM_IJ(VMM_R, VMM_U + j)] = kr * D[2][j];
    }
    /* d(V^2)/du = 2u, d(V^2)/dv = 2v in the SI scale factors */
    dfdx[VMM_IJ(VMM_U, VMM_U)] += twoL * u * ap[0];
    dfdx[VMM_IJ(VMM_U, VMM_V)] += twoL * v * ap[0];
    dfdx[VMM_IJ(VMM_V, VMM_U)] += twoL * u * ap[1];
    dfdx[VMM_IJ(VMM_V, VMM_V)] += twoL * v * ap[1];
    dfdx[VMM_IJ(VMM_R, VMM_U)] += twoL2 * u * ap[2];
    dfdx[VMM_IJ(VMM_R, VMM_V)] += twoL2 * v * ap[2];
    for (i = (int)VMM_IJ(VMM_U, 0); i < VMM_NX * VMM_NX; i++)
        if (!VMM_ISFINITE(dfdx[i])) return VMM_ENONFINITE;
    return VMM_OK;
}

vmm_status vmm_system_f(const void *ctx, vmm_real *xdot, vmm_real *dfdx, const vmm_real *x,
                        const vmm_controls *c)
{
    const vmm_system *sys = (const vmm_system *)ctx;
    prime_sample p;
    prime_powers w;
    vmm_real F[3], G[3][4], ap[3], cps, sps, kv, kr;
    int i;
    vmm_status st;

    if (!sys || !xdot || !x || !c) return VMM_EINVAL;
    for (i = VMM_PSI; i < VMM_NX; i++)
        if (!VMM_ISFINITE(x[i])) return VMM_ENONFINITE;
    if (!VMM_ISFINITE(c->delta)) return VMM_ENONFINITE;
    st = prime_velocities(&p, sys, x, c, dfdx != NULL);
    if (st != VMM_OK) return st;
    powers(w.pu, w.dpu, p.up);
    powers(w.pv, w.dpv, p.vp);
    powers(w.pr, w.dpr, p.rp);
    powers(w.pd, w.dpd, c->delta);
    powers(w.pT, w.dpT, p.Tp);
    if (sys->has_rudder) {
        st = vmm_rudder_features(w.phi, dfdx ? w.dphi : NULL, &sys->model.flow, p.up, p.vp, p.rp, c->delta,
                                 p.Tp);
        if (st != VMM_OK) return st;
    }
    if (dfdx) hydro_forces_grad(F, G, &sys->model, &w);
    else hydro_forces(F, &sys->model, &w);
    rigid_body_forces(F, dfdx ? G : NULL, sys, &p);

    /* prime accelerations, then SI */
    mass_solve(ap, sys, F, 1);
    kv = p.V2 * sys->iL;
    kr = p.V2 * sys->iL2;
    cps = VMM_COS(x[VMM_PSI]);
    sps = VMM_SIN(x[VMM_PSI]);
    xdot[VMM_X0] = x[VMM_U] * cps - x[VMM_V] * sps;
    xdot[VMM_Y0] = x[VMM_U] * sps + x[VMM_V] * cps;
    xdot[VMM_PSI] = x[VMM_R];
    xdot[VMM_U] = ap[0] * kv;
    xdot[VMM_V] = ap[1] * kv;
    xdot[VMM_R] = ap[2] * kr;
    for (i = VMM_U; i < VMM_NX; i++)
        if (!VMM_ISFINITE(xdot[i])) return VMM_ENONFINITE;
    return dfdx ? jacobian_chain(dfdx, sys, &p, (const vmm_real(*)[4])G, ap, x, cps, sps) : VMM_OK;
}
