/* model_rudder.c -- the MMG rudder terms Xrudder Yrudder Nrudder (vmm/model.h): the rudder's
 * inflow from the ship (vmm_model_set_flow), the features phi_YN, phi_X with their analytic
 * derivatives, and the term value and tie factor the rest of the core uses for every term. */
#include "vmm/model.h"

int vmm_monomial_is_rudder(const vmm_monomial *e)
{
    return e && VMM_MONOMIAL_IS_RUDDER(e);
}

vmm_status vmm_model_set_flow(vmm_model *model, const vmm_ship *ship)
{
    vmm_rudder_flow *f;
    vmm_real den;
    if (!model || !ship) return VMM_EINVAL;
    f = &model->flow;
    f->eps = ship->rudder_eps;
    f->kappa = ship->rudder_kappa;
    f->eta = ship->rudder_eta;
    f->gamma_p = ship->rudder_gamma_p;
    f->gamma_m = ship->rudder_gamma_m;
    f->l_R = ship->rudder_l_R;
    f->w_P = ship->w_p0;
    f->K = VMM_R(0.0);
    if (ship->D > VMM_R(0.0) && ship->w_p0 < VMM_R(1.0)) {
        const vmm_real LD = ship->L / ship->D, a = VMM_R(1.0) - ship->w_p0;
        f->K = VMM_R(4.0) / VMM_PI * LD * LD / (a * a);
    }
    /* Y_R = -(1 + a_H) F_N cos(delta), N_R = -(x_R + a_H x_H) F_N cos(delta): Y = N (1 + a_H) /
       (x_r' + a_H x_H'); 1 / x_r' when a_H = 0 */
    den = ship->x_r / ship->L + ship->rudder_a_H * ship->rudder_x_H;
    f->tie = den != VMM_R(0.0) ? (VMM_R(1.0) + ship->rudder_a_H) / den : VMM_R(0.0);
    return VMM_OK;
}

vmm_status vmm_rudder_features(vmm_real *phi, vmm_real *dphi, const vmm_rudder_flow *f, vmm_real u,
                               vmm_real v, vmm_real r, vmm_real delta, vmm_real T)
{
    /* derivatives with respect to q = (u', v', r', delta, T') carried as arrays of 5 */
    vmm_real s2, sq, g, B, sB, uR, vR, beta, betaR, gam, gslope, V2, UR2, alpha, sa, ca, sd, cd, a;
    vmm_real dg[5], duR[5], dvR[5];
    int i;
    if (!phi || !f) return VMM_EINVAL;
    a = VMM_R(1.0) - f->w_P;
    for (i = 0; i < 5; i++) dg[i] = duR[i] = dvR[i] = VMM_R(0.0);
    /* the slipstream: g = (1 - kappa) u' + kappa sqrt(u'^2 + K T') */
    s2 = u * u + f->K * T;
    if (s2 < VMM_R(0.0)) s2 = VMM_R(0.0);
    sq = VMM_SQRT(s2);
    g = (VMM_R(1.0) - f->kappa) * u + f->kappa * sq;
    dg[0] = VMM_R(1.0) - f->kappa;
    if (sq > VMM_R(0.0)) {
        dg[0] += f->kappa * u / sq;
        dg[4] = f->kappa * VMM_R(0.5) * f->K / sq;
    }
    B = f->eta * g * g + (VMM_R(1.0) - f->eta) * u * u;
    sB = VMM_SQRT(B);
    uR = f->eps * a * sB;
    if (sB > VMM_R(0.0)) {
        const vmm_real c = f->eps * a / sB; /* d u_R' = c (eta g dg + (1 - eta) u du) */
        duR[0] = c * (f->eta * g * dg[0] + (VMM_R(1.0) - f->eta) * u);
        duR[4] = c * f->eta * g * dg[4];
    }
    /* the drift at the rudder: beta_R = atan2(-v', |u'|) - l_R' r', v_R' = gamma_R beta_R (astern,
       u' < 0, the drift from the reversed course: atan2(-v', u') would jump by 2 pi at v' = 0) */
    V2 = u * u + v * v;
    beta = VMM_ATAN2(-v, VMM_FABS(u));
    betaR = beta - f->l_R * r;
    gam = betaR > VMM_R(0.0) ? f->gamma_p : f->gamma_m;
    gslope = betaR > VMM_R(0.0)   ? f->gamma_p
             : betaR < VMM_R(0.0) ? f->gamma_m
                                  : VMM_R(0.5) * (f->gamma_p + f->gamma_m);
    vR = gam * betaR;
    if (V2 > VMM_R(0.0)) {
        /* d beta / du' = sgn(u') v' / V'^2, d beta / dv' = -|u'| / V'^2 (u' = 0: the ahead side's) */
        dvR[0] = gslope * (u < VMM_R(0.0) ? -v : v) / V2;
        dvR[1] = -gslope * VMM_FABS(u) / V2;
    }
    dvR[2] = -gslope * f->l_R;
    /* alpha_R = delta + atan2(v_R', u_R'); U_R'^2 d theta = u_R' dv_R' - v_R' du_R' */
    UR2 = uR * uR + vR * vR;
    alpha = delta + VMM_ATAN2(vR, uR);
    sa = VMM_SIN(alpha);
    ca = VMM_COS(alpha);
    sd = VMM_SIN(delta);
    cd = VMM_COS(delta);
    phi[0] = UR2 * sa * cd;
    phi[1] = UR2 * sa * sd;
    if (dphi) {
        for (i = 0; i < 5; i++) {
            const vmm_real dUR2 = VMM_R(2.0) * (uR * duR[i] + vR * dvR[i]);
            const vmm_real URdth = uR * dvR[i] - vR * duR[i]; /* U_R'^2 d atan2(v_R', u_R') */
            const vmm_real dsa = dUR2 * sa + URdth * ca;      /* d (U_R'^2 sin alpha) through the flow */
            dphi[i] = dsa * cd;
            dphi[5 + i] = dsa * sd;
        }
        /* delta itself: d(sin(alpha) cos(delta)) = cos(alpha + delta), d(sin(alpha) sin(delta)) =
           sin(alpha + delta) (alpha = delta + ...) */
        dphi[3] += UR2 * VMM_COS(alpha + delta);
        dphi[8] += UR2 * VMM_SIN(alpha + delta);
    }
    if (!VMM_ISFINITE(phi[0]) || !VMM_ISFINITE(phi[1])) return VMM_ENONFINITE;
    return VMM_OK;
}

vmm_real vmm_model_term_eval(const vmm_model *model, vmm_dof dof, const vmm_monomial *e, vmm_real u,
                             vmm_real v, vmm_real r, vmm_real delta, vmm_real T, vmm_real *d)
{
    vmm_real phi[2], dphi[10];
    const int x = dof == VMM_DOF_X;
    int i;
    if (!vmm_monomial_is_rudder(e) || !model) return vmm_monomial_eval(e, u, v, r, delta, T, d);
    /* a non-finite value shows in the result (the callers check it) */
    (void)vmm_rudder_features(phi, d ? dphi : NULL, &model->flow, u, v, r, delta, T);
    if (d)
        for (i = 0; i < 5; i++) d[i] = dphi[x ? 5 + i : i];
    return phi[x ? 1 : 0];
}

vmm_real vmm_model_tied_y(const vmm_model *model, size_t k, vmm_real n)
{
    if (!model || k >= VMM_MAX_TERMS) return VMM_R(0.0);
    if (vmm_monomial_is_rudder(&model->tYN[k].e)) return n * model->flow.tie;
    return n / model->x_r_prime;
}
