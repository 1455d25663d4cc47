/*
 * vmm/model.h -- the manoeuvring models LVMM, AVMM, MAVMM (method.md sec. 3-4) in the
 * prime system, as named-term tables, and the state derivative f(x, c) with its analytic
 * Jacobian.
 *
 * A model is, per degree of freedom (X surge, Y sway, N yaw), a list of terms; a term is a
 * monomial of primed quantities u', v', r', delta [rad], T' (thrust) with a coefficient:
 *   X_D' = sum_k X[k] * u'^a v'^b r'^c delta^d T'^e.
 * Y and N share one monomial list (the same index k names the same monomial in both).
 * Coefficient names spell the monomial, factors in the order thrust, u, v, r, delta:
 * "Xuu", "Xvr", "Xdeltadelta", "Xthrust", "Ythrustdelta", "Yvvdelta", "Y0" (constant) ...
 *
 * Fixed and tied terms (method sec. 4):
 *   - X_thrust is fixed at 1 - t_df;
 *   - on twin-screw ships (n_prop == 2) Y_thrust and N_thrust are fixed at 0;
 *   - with tie_rudder set, every Y term whose monomial contains delta is tied:
 *     Y[k] = N[k] / x_r', x_r' = x_r / L.  vmm_model_apply_ties() enforces this.
 *
 * The coefficient names of each model (parameter files use exactly these, prime units):
 *   LVMM  X: Xu Xv Xr Xdelta
 *         Y: Yu Yv Yr Ydelta                       N: Nu Nv Nr Ndelta
 *   AVMM  X: Xu Xuu Xuuu Xvv Xrr Xvr Xdeltadelta Xudeltadelta Xvdelta Xuvdelta Xuvv Xurr Xuvr
 *            Xrdelta Xurdelta Xthrust
 *         Y: Yv Yr Yvvv Yvvr Yrrr Yvrr Yuuv Yuur Yuv Yur Ydelta Ydeltadeltadelta Yudelta Yuudelta
 *            Yvdeltadelta Yvvdelta Yrdeltadelta Yrrdelta Yvrdelta Ythrustdelta Ythrust Y0 Yu Yuu
 *         N: the same suffixes with N (Nv Nr ... N0 Nu Nuu)
 *   MAVMM X: Xu Xuu Xrr Xvr Xdeltadelta Xthrust
 *         Y: Yv Yr Yu Yur Ydelta Ythrustdelta Ythrust Yvvdelta
 *         N: Nv Nr Nu Nur Ndelta Nthrustdelta Nthrust Nvvdelta
 *   added masses (all kinds): Xudot Yvdot Yrdot Nvdot Nrdot
 * LVMM has no thrust term (sec. 4). Fixed: Xthrust (AVMM, MAVMM); Ythrust, Nthrust when
 * n_prop == 2. Tied (tie_rudder): every Y name containing "delta".
 *
 * The catalogue and custom models (kind VMM_CUSTOM, name "custom"). The catalogue holds every
 * monomial a model may use: X the AVMM's X terms, the LVMM's Xv Xr Xdelta and the cross-flow
 * term Xvvvv (MMG: X_vv v^2 + X_vr v r + X_rr r^2 + X_vvvv v^4); Y and N the AVMM's 24 (the
 * cross-flow terms vvv vvr vrr rrr, the rudder-drift couplings vvdelta vdeltadelta rrdelta
 * rdeltadelta vrdelta, ...) and the even-degree monomials vv rr vr deltadelta vdelta rdelta
 * (zero for a port/starboard symmetric ship, N(-v,-r,-delta) = -N(v,r,delta): a single-screw
 * ship's asymmetry that grows with the motion; in no kind), the thrust-loaded thrustv thrustr
 * (T'v', T'r': drift and yaw damping growing with the propeller loading; no delta, so not tied;
 * in no kind), and in X and Y/N the MMG rudder term
 * "Xrudder" / "Yrudder" "Nrudder" (not a monomial: the rudder normal force's shape from the
 * slipstream and the drift at the rudder, below; in no kind). Every kind is a subset of it.
 * A custom model starts empty
 * (vmm_model_init) and takes catalogue terms one by one (vmm_model_add_term), in the order
 * given: that order is the evaluation order, so a custom model with exactly the terms of a kind,
 * in its order, gives bit-identical forces, f and Jacobian. X terms and Y/N monomials are each
 * listed once; a Y/N monomial chosen for only one of Y and N is VMM_TERM_ABSENT in the other:
 * coefficient and se exactly 0, no feature, not written, not found by name. The same fixed and
 * tied rules apply as to the kinds (Xthrust fixed at 1 - tdf, twin-screw Ythrust Nthrust at 0,
 * with tie_rudder a delta term is a Y/N pair with Y tied to N / x_r', Yrudder to Nrudder flow.tie).
 * Custom models use the
 * nonlinear equations of motion. All sizes are compile-time: at most VMM_MAX_TERMS X terms and
 * VMM_MAX_TERMS Y/N monomials (the X catalogue fits; the Y/N catalogue has more entries than
 * one model holds), no pointers: models copy by value.
 * A ship + model pair ready for evaluation (vmm_system, the state derivative): vmm/system.h.
 */
#ifndef VMM_MODEL_H
#define VMM_MODEL_H

#ifdef __cplusplus
extern "C" {
#endif

#include "vmm/config.h"
#include "vmm/status.h"
#include "vmm/ship.h"
#include "vmm/dynamics.h"

typedef enum vmm_model_kind { VMM_LVMM = 0, VMM_AVMM = 1, VMM_MAVMM = 2, VMM_CUSTOM = 3 } vmm_model_kind;
typedef enum vmm_dof { VMM_DOF_X = 0, VMM_DOF_Y = 1, VMM_DOF_N = 2 } vmm_dof;

/* Exponents of one monomial. The rudder term is a flagged pseudo-exponent: delta =
 * VMM_EXP_RUDDER, the other exponents 0 (vmm_monomial_is_rudder); it counts as a delta term
 * (delta > 0) for the ties. */
typedef struct vmm_monomial {
    unsigned char u, v, r, delta, thrust;
} vmm_monomial;
#define VMM_EXP_RUDDER 128u
/* The same test as vmm_monomial_is_rudder on a non-NULL e, as an expression (no call: the
 * evaluation loops of vmm/system.h test every term). */
#define VMM_MONOMIAL_IS_RUDDER(e) ((e)->delta == VMM_EXP_RUDDER)

/* The rudder terms "Xrudder", "Yrudder", "Nrudder" (MMG rudder, Yasukawa & Yoshimura 2015), in
 * vmm's signs (delta > 0 turns to port, the MMG's delta_MMG = -delta; v, r, beta as the MMG's):
 *   u_R' = eps (1 - w_P) sqrt(eta g^2 + (1 - eta) u'^2),  g = (1 - kappa) u' + kappa sqrt(u'^2 + K T'),
 *          K = (4/pi) (L/D)^2 / (1 - w_P)^2   (= u' sqrt(1 + C_Th), C_Th = T / (1/2 rho u_P^2 pi D^2/4);
 *          the root's argument is clamped at 0 for a thrust below -u'^2 / K)
 *   beta_R = atan2(-v', |u'|) - l_R' r',  v_R' = gamma_R beta_R (gamma_p for beta_R > 0, gamma_m < 0)
 *          (|u'|: astern the drift from the reversed course, continuous at v' = 0, where
 *          atan2(-v', u') jumps by 2 pi; ahead the MMG's atan2(-v', u'))
 *   alpha_R = delta + atan2(v_R', u_R')  (= -alpha_R of the MMG),   U_R'^2 = u_R'^2 + v_R'^2
 *   Y/N feature  phi_YN = U_R'^2 sin(alpha_R) cos(delta),   X feature  phi_X = U_R'^2 sin(alpha_R) sin(delta)
 * so that Y = Yrudder phi_YN, N = Nrudder phi_YN, X = Xrudder phi_X, linear in the coefficients
 * (Yrudder > 0, Nrudder < 0 as Ydelta, Ndelta; the MMG's Xrudder = -(1 - t_R) F_N' < 0). The flow
 * parameters come from the ship (vmm_ship rudder_* fields, w_P = w_p0, D/L) and stay fixed. At the
 * kink beta_R = 0 the value is continuous (v_R' = 0) and its slope takes the mean
 * (gamma_p + gamma_m)/2 (the straight run, v = r = 0, is exactly there). */
typedef struct vmm_rudder_flow {
    vmm_real eps, kappa, eta, gamma_p, gamma_m, l_R, w_P;
    vmm_real K;   /* (4/pi) (L/D)^2 / (1 - w_P)^2 (0 for D <= 0, which vmm_ship_rudder_check refuses) */
    vmm_real tie; /* Yrudder = Nrudder * tie, tie = (1 + a_H) / (x_r' + a_H x_H') */
} vmm_rudder_flow;

/* One term of a model: its monomial (held by value; the name is spelled from it, see
 * vmm_model_term_name). */
typedef struct vmm_term {
    vmm_monomial e;
} vmm_term;

/* Term status flags. VMM_TERM_ABSENT: a custom model's Y/N monomial not chosen for this dof. */
enum { VMM_TERM_FREE = 0, VMM_TERM_FIXED = 1, VMM_TERM_TIED = 2, VMM_TERM_ABSENT = 3 };

typedef struct vmm_model {
    vmm_model_kind kind;
    int linear_eom;     /* 1: linearised equations of motion (LVMM, sec. 4) */
    int tie_rudder;     /* 1: Y delta-terms tied to N (sec. 4) */
    vmm_real x_r_prime; /* x_r / L used by the ties */
    /* added masses, prime (sec. 2): Xudot/(1/2 rho L^3), Yvdot likewise, Yrdot and Nvdot over
       1/2 rho L^4, Nrdot over 1/2 rho L^5 */
    vmm_real Xudot, Yvdot, Yrdot, Nvdot, Nrdot;
    size_t nX, nYN;              /* number of X terms; of Y (= N) terms */
    vmm_term tX[VMM_MAX_TERMS];  /* the X monomials, nX used, in evaluation order */
    vmm_term tYN[VMM_MAX_TERMS]; /* the Y/N monomials, nYN used */
    vmm_real X[VMM_MAX_TERMS], Y[VMM_MAX_TERMS], N[VMM_MAX_TERMS];       /* coefficients */
    vmm_real seX[VMM_MAX_TERMS], seY[VMM_MAX_TERMS], seN[VMM_MAX_TERMS]; /* std errors, 0 if unknown */
    unsigned char flagX[VMM_MAX_TERMS], flagY[VMM_MAX_TERMS], flagN[VMM_MAX_TERMS]; /* VMM_TERM_* */
    vmm_rudder_flow flow;  /* the rudder terms' inflow, from the ship (vmm_model_init) */
    vmm_real rudder_delay; /* [s] the rudder force acts on delta(t - rudder_delay), 0 <= T <= 5
                                  (default 0). Not used by the core (vmm_system_f takes the
                                  controls as given): the host delays the rudder it hands over
                                  (vmm_run_delay_rudder, the manoeuvres) */
} vmm_model;

/* Initialises an empty model of a kind for a ship: term tables set, all coefficients 0, the
 * fixed terms (X_thrust = 1 - tdf, twin-screw Y/N_thrust = 0) and ties flagged,
 * x_r_prime = ship->x_r / ship->L, tie_rudder = 1, linear_eom = (kind == VMM_LVMM).
 * VMM_CUSTOM: no terms yet (vmm_model_add_term). */
vmm_status vmm_model_init(vmm_model *model, vmm_model_kind kind, const vmm_ship *ship);
/* Adds the catalogue term `name` ("Yvvv", "Xvvvv", "Nvvdelta") to a model of any nonlinear kind
 * (the model becomes VMM_CUSTOM; its terms, values and flags stay). New monomials go to the end
 * of the X or Y/N list; a Y/N monomial already listed for the other dof becomes present for this
 * one. The ship's fixed rules apply (an added Xthrust is fixed at 1 - tdf, and so on); with
 * tie_rudder a delta term brings its Y/N partner, Y tied. Naming a term already present is
 * VMM_OK and changes nothing. VMM_EFORMAT: name does not spell a monomial (X/Y/N, then factors
 * thrust u v r delta in this order, or "0", or "rudder"); VMM_ENOTFOUND: a monomial not in the catalogue;
 * VMM_EINVAL: NULL argument, or the model uses the linearised equations (LVMM), or a rudder term
 * on a ship whose rudder inflow fails vmm_ship_rudder_check (VMM_OK: the model's flow is set from
 * this ship); VMM_ERANGE: the
 * model already holds VMM_MAX_TERMS Y/N monomials (the model is left unchanged). */
vmm_status vmm_model_add_term(vmm_model *model, const vmm_ship *ship, const char *name);
/* Parses a coefficient name into its dof and exponents (VMM_EFORMAT when it spells none). */
vmm_status vmm_term_parse(vmm_dof *dof, vmm_monomial *e, const char *name);
/* The catalogue: number of entries of a dof (Y and N share one list), and the name of entry k
 * into buf[size] (VMM_ERANGE beyond, VMM_EBUFFER if too small). */
size_t vmm_catalogue_nterms(vmm_dof dof);
vmm_status vmm_catalogue_term_name(char *buf, size_t size, vmm_dof dof, size_t k);
/* "lvmm" / "avmm" / "mavmm" / "custom". */
const char *vmm_model_kind_name(vmm_model_kind kind);
/* Parses a kind name (case-sensitive as above). VMM_ENOTFOUND otherwise. */
vmm_status vmm_model_kind_parse(vmm_model_kind *kind, const char *name);

/* Writes the full coefficient name, e.g. "Yvvdelta", into buf[size]; VMM_EBUFFER if too small. */
vmm_status vmm_model_term_name(char *buf, size_t size, const vmm_model *model, vmm_dof dof, size_t k);
/* Finds a coefficient by full name (case-sensitive). VMM_ENOTFOUND when the model has no such
 * term (or it is VMM_TERM_ABSENT). Added masses are not terms (see vmm_model_added_mass). */
vmm_status vmm_model_find_term(const vmm_model *model, const char *name, vmm_dof *dof, size_t *k);
/* Pointer to the coefficient (or standard error, or flag) array of a dof. */
vmm_real *vmm_model_coef(vmm_model *model, vmm_dof dof);
const vmm_real *vmm_model_coef_c(const vmm_model *model, vmm_dof dof);
vmm_real *vmm_model_se(vmm_model *model, vmm_dof dof);
unsigned char *vmm_model_flags(vmm_model *model, vmm_dof dof);
const vmm_real *vmm_model_se_c(const vmm_model *model, vmm_dof dof);
const unsigned char *vmm_model_flags_c(const vmm_model *model, vmm_dof dof);
size_t vmm_model_nterms(const vmm_model *model, vmm_dof dof);
/* The model's own term list of a dof (points into *model: valid while it lives). */
const vmm_term *vmm_model_terms(const vmm_model *model, vmm_dof dof);
/* Set Y[k] = N[k] / x_r' (and se = se_N / |x_r'|) for every Y term flagged VMM_TERM_TIED
 * (the rudder term: Y = N * flow.tie, se = se_N |flow.tie|),
 * when tie_rudder is set (no-op otherwise). VMM_EINVAL when x_r' is 0. */
vmm_status vmm_model_apply_ties(vmm_model *model);
/* Switches the rudder ties on (on != 0: every Y term containing delta flagged VMM_TERM_TIED,
 * values enforced by vmm_model_apply_ties) or off (those terms become free). Fixed and absent
 * terms are left alone; a present Y delta term whose N partner is absent stays free. */
vmm_status vmm_model_set_ties(vmm_model *model, int on);

/* The five prime added masses, in this order, by name: "Xudot" "Yvdot" "Yrdot" "Nvdot" "Nrdot". */
#define VMM_N_ADDED_MASS 5
/* Name of added mass i (0..4), NULL beyond. */
const char *vmm_added_mass_name(size_t i);
/* *p = address of the added mass named name in model (VMM_ENOTFOUND if no such name). */
vmm_status vmm_model_added_mass(vmm_real **p, vmm_model *model, const char *name);
/* Copies the five added masses of src onto dst (a regression or filter template built by
 * vmm_model_init, which sets none); nothing else. dst and src may be the same model. Inline:
 * the core itself does not use it and pays no size for it. */
static inline void vmm_model_copy_added_masses(vmm_model *dst, const vmm_model *src)
{
    dst->Xudot = src->Xudot;
    dst->Yvdot = src->Yvdot;
    dst->Yrdot = src->Yrdot;
    dst->Nvdot = src->Nvdot;
    dst->Nrdot = src->Nrdot;
}

/* Value of a monomial at primed (u, v, r, delta, T) and its partial derivatives
 * d[0..4] with respect to u', v', r', delta, T'. d may be NULL. The rudder pseudo-monomial has
 * no value without the ship's flow: 0 (and d 0); use vmm_model_term_eval. */
vmm_real vmm_monomial_eval(const vmm_monomial *e, vmm_real u, vmm_real v, vmm_real r, vmm_real delta,
                           vmm_real T, vmm_real *d);

/* Primed sample quantities: u', v', r', delta [rad], T' and V [m/s]. */
enum { VMM_PU = 0, VMM_PV = 1, VMM_PR = 2, VMM_PDELTA = 3, VMM_PT = 4, VMM_PVSPEED = 5, VMM_NPRIME = 6 };

/* Whether a model has any term with a thrust factor (then the thrust is needed). */
int vmm_model_uses_thrust(const vmm_model *model);

/* Values of all the monomials of a dof at a primed sample (prime[VMM_NPRIME]):
 * vals[vmm_model_nterms(model, dof)]. */
vmm_status vmm_model_monomials(vmm_real *vals, const vmm_model *model, vmm_dof dof, const vmm_real *prime);
/* The feature row of a dof: the monomials of its FREE terms, in term order, into feat[*nfeat]
 * (room for VMM_MAX_TERMS); idx (may be NULL) receives their term indices. */
vmm_status vmm_model_features(vmm_real *feat, size_t *nfeat, size_t *idx, const vmm_model *model, vmm_dof dof,
                              const vmm_real *prime);

/* 1 when e is the rudder pseudo-monomial (delta == VMM_EXP_RUDDER). */
int vmm_monomial_is_rudder(const vmm_monomial *e);
/* Sets model->flow from a ship (vmm_model_init does it; vmm_system_init does it again from its
 * ship). VMM_EINVAL: NULL argument. */
vmm_status vmm_model_set_flow(vmm_model *model, const vmm_ship *ship);
/* The rudder features at primed u', v', r', delta [rad], T': phi[0] = phi_YN, phi[1] = phi_X
 * (formulas above), and (dphi may be NULL) dphi[0..4] = d phi_YN / d(u', v', r', delta, T'),
 * dphi[5..9] the same of phi_X. VMM_ENONFINITE when phi is not finite (the derivatives are not
 * checked: vmm_system_f checks the Jacobian); phi and dphi are written then too. phi[2], dphi[10]
 * and flow must not overlap. */
vmm_status vmm_rudder_features(vmm_real *phi, vmm_real *dphi, const vmm_rudder_flow *flow, vmm_real u,
                               vmm_real v, vmm_real r, vmm_real delta, vmm_real T);
/* The value of term e of a dof of the model (a monomial, or the rudder feature of that dof) at
 * primed (u, v, r, delta, T) and its partial derivatives d[0..4] (may be NULL), as
 * vmm_monomial_eval. */
vmm_real vmm_model_term_eval(const vmm_model *model, vmm_dof dof, const vmm_monomial *e, vmm_real u,
                             vmm_real v, vmm_real r, vmm_real delta, vmm_real T, vmm_real *d);
/* The tied Y coefficient of Y/N term k for an N coefficient n: n / x_r', or n * flow.tie for the
 * rudder term (0 for a NULL model or k out of range). */
vmm_real vmm_model_tied_y(const vmm_model *model, size_t k, vmm_real n);

/* Hydrodynamic prime forces X_D', Y_D', N_D' (out[3]) at primed states u', v', r', delta [rad]
 * and T'. Sums every term of the model as stored (tied Y terms as they are: call
 * vmm_model_apply_ties first). VMM_ENONFINITE when a force is not finite. */
vmm_status vmm_model_forces(vmm_real *out, const vmm_model *model, vmm_real u, vmm_real v, vmm_real r,
                            vmm_real delta, vmm_real T);

#ifdef __cplusplus
}
#endif

#endif
