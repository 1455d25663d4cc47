/* model.c -- the generic named-term machinery of the manoeuvring models (vmm/model.h):
 * kinds, names, lookup, fixed and tied terms, monomial evaluation, prime forces, and the
 * monomial values and feature rows of a primed sample. */
#include "vmm/model.h"
#include "model_internal.h"

#include <string.h>

static const char *const kind_names[4] = {"lvmm", "avmm", "mavmm", "custom"};
static const char *const added_mass_names[VMM_N_ADDED_MASS] = {"Xudot", "Yvdot", "Yrdot", "Nvdot", "Nrdot"};

static int is_thrust_only(const vmm_monomial *e)
{
    return e->thrust == 1 && e->u == 0 && e->v == 0 && e->r == 0 && e->delta == 0;
}

vmm_status vmm_model_init(vmm_model *model, vmm_model_kind kind, const vmm_ship *ship)
{
    size_t k;
    vmm_status st;
    if (!model || !ship) return VMM_EINVAL;
    if (!(ship->L > VMM_R(0.0)) || !VMM_ISFINITE(ship->L) || !VMM_ISFINITE(ship->x_r) ||
        !VMM_ISFINITE(ship->tdf))
        return VMM_EINVAL;
    memset(model, 0, sizeof *model);
    model->kind = kind;
    switch (kind) {
    case VMM_LVMM: st = vmm_model_tables_lvmm(model); break;
    case VMM_AVMM: st = vmm_model_tables_avmm(model); break;
    case VMM_MAVMM: st = vmm_model_tables_mavmm(model); break;
    case VMM_CUSTOM: st = vmm_model_set_lists(model, NULL, 0, NULL, 0, 0); break;
    default: return VMM_EINVAL;
    }
    if (st != VMM_OK) return st;
    if (model->nX > VMM_MAX_TERMS || model->nYN > VMM_MAX_TERMS) return VMM_ERANGE;
    model->tie_rudder = 1;
    model->x_r_prime = ship->x_r / ship->L;
    (void)vmm_model_set_flow(model, ship);
    for (k = 0; k < model->nX; k++) {
        if (is_thrust_only(&model->tX[k].e)) {
            model->X[k] = VMM_R(1.0) - ship->tdf;
            model->flagX[k] = VMM_TERM_FIXED;
        }
    }
    for (k = 0; k < model->nYN; k++) {
        const vmm_monomial *e = &model->tYN[k].e;
        if (ship->n_prop == 2 && is_thrust_only(e)) {
            model->flagY[k] = VMM_TERM_FIXED;
            model->flagN[k] = VMM_TERM_FIXED;
        }
        if (e->delta > 0) model->flagY[k] = VMM_TERM_TIED;
    }
    return VMM_OK;
}

const char *vmm_model_kind_name(vmm_model_kind kind)
{
    if ((unsigned)kind > 3u) return "unknown"; /* enums may be unsigned char (arm-none-eabi short enums) */
    return kind_names[kind];
}

vmm_status vmm_model_kind_parse(vmm_model_kind *kind, const char *name)
{
    int i;
    if (!kind || !name) return VMM_EINVAL;
    for (i = 0; i < 4; i++)
        if (strcmp(name, kind_names[i]) == 0) {
            *kind = (vmm_model_kind)i;
            return VMM_OK;
        }
    return VMM_ENOTFOUND;
}

static char dof_letter(vmm_dof dof)
{
    return dof == VMM_DOF_X ? 'X' : dof == VMM_DOF_Y ? 'Y' : 'N';
}

vmm_status vmm_model_term_name(char *buf, size_t size, const vmm_model *model, vmm_dof dof, size_t k)
{
    /* the factors in the spelling order thrust u v r delta, each as often as its power */
    static const char *const factor[5] = {"thrust", "u", "v", "r", "delta"};
    const vmm_monomial *e;
    unsigned char pw[5];
    size_t len = 1, i;
    unsigned j;
    if (!buf || !model || size == 0) return VMM_EINVAL;
    if ((unsigned)dof > 2u) return VMM_EINVAL;
    if (k >= vmm_model_nterms(model, dof) || k >= VMM_MAX_TERMS) return VMM_ERANGE;
    e = &vmm_model_terms(model, dof)[k].e;
    pw[0] = e->thrust;
    pw[1] = e->u;
    pw[2] = e->v;
    pw[3] = e->r;
    pw[4] = e->delta;
    buf[0] = '\0';
    if (size < 3) return VMM_EBUFFER;
    buf[0] = dof_letter(dof);
    if (vmm_monomial_is_rudder(e)) {
        if (size < 8) {
            buf[0] = '\0';
            return VMM_EBUFFER;
        }
        memcpy(buf + 1, "rudder", 7);
        return VMM_OK;
    }
    if (!(pw[0] | pw[1] | pw[2] | pw[3] | pw[4])) {
        buf[1] = '0';
        buf[2] = '\0';
        return VMM_OK;
    }
    for (i = 0; i < 5; i++)
        for (j = 0; j < pw[i]; j++) {
            const size_t n = strlen(factor[i]);
            if (len + n + 1 > size) {
                buf[0] = '\0';
                return VMM_EBUFFER;
            }
            memcpy(buf + len, factor[i], n);
            len += n;
        }
    buf[len] = '\0';
    return VMM_OK;
}

vmm_status vmm_model_find_term(const vmm_model *model, const char *name, vmm_dof *dof, size_t *k)
{
    vmm_dof d;
    vmm_monomial e;
    const vmm_term *t;
    const unsigned char *fl;
    size_t i, n;
    if (!model || !name || !dof || !k) return VMM_EINVAL;
    if (vmm_term_parse(&d, &e, name) != VMM_OK) return VMM_ENOTFOUND;
    t = vmm_model_terms(model, d);
    n = vmm_model_nterms(model, d);
    fl = vmm_model_flags_c(model, d);
    for (i = 0; i < n && i < VMM_MAX_TERMS; i++)
        if (t[i].e.u == e.u && t[i].e.v == e.v && t[i].e.r == e.r && t[i].e.delta == e.delta &&
            t[i].e.thrust == e.thrust) {
            if (fl[i] == VMM_TERM_ABSENT) return VMM_ENOTFOUND;
            *dof = d;
            *k = i;
            return VMM_OK;
        }
    return VMM_ENOTFOUND;
}

vmm_real *vmm_model_coef(vmm_model *model, vmm_dof dof)
{
    if (!model) return NULL;
    return dof == VMM_DOF_X ? model->X : dof == VMM_DOF_Y ? model->Y : model->N;
}

const vmm_real *vmm_model_coef_c(const vmm_model *model, vmm_dof dof)
{
    if (!model) return NULL;
    return dof == VMM_DOF_X ? model->X : dof == VMM_DOF_Y ? model->Y : model->N;
}

vmm_real *vmm_model_se(vmm_model *model, vmm_dof dof)
{
    if (!model) return NULL;
    return dof == VMM_DOF_X ? model->seX : dof == VMM_DOF_Y ? model->seY : model->seN;
}

unsigned char *vmm_model_flags(vmm_model *model, vmm_dof dof)
{
    if (!model) return NULL;
    return dof == VMM_DOF_X ? model->flagX : dof == VMM_DOF_Y ? model->flagY : model->flagN;
}

const vmm_real *vmm_model_se_c(const vmm_model *model, vmm_dof dof)
{
    if (!model) return NULL;
    return dof == VMM_DOF_X ? model->seX : dof == VMM_DOF_Y ? model->seY : model->seN;
}

const unsigned char *vmm_model_flags_c(const vmm_model *model, vmm_dof dof)
{
    if (!model) return NULL;
    return dof == VMM_DOF_X ? model->flagX : dof == VMM_DOF_Y ? model->flagY : model->flagN;
}

size_t vmm_model_nterms(const vmm_model *model, vmm_dof dof)
{
    if (!model) return 0;
    return dof == VMM_DOF_X ? model->nX : model->nYN;
}

const vmm_term *vmm_model_terms(const vmm_model *model, vmm_dof dof)
{
    if (!model) return NULL;
    return dof == VMM_DOF_X ? model->tX : model->tYN;
}

vmm_status vmm_model_apply_ties(vmm_model *model)
{
    size_t k;
    if (!model) return VMM_EINVAL;
    if (!model->tie_rudder) return VMM_OK;
    if (model->x_r_prime == VMM_R(0.0) || !VMM_ISFINITE(model->x_r_prime)) return VMM_EINVAL;
    for (k = 0; k < model->nYN; k++) {
        if (model->flagY[k] != VMM_TERM_TIED) continue;
        /* N / x_r' (the rudder term: N flow.tie); se likewise, |se_N / x_r'| = se_N / |x_r'| */
        model->Y[k] = vmm_model_tied_y(model, k, model->N[k]);
        model->seY[k] = VMM_FABS(vmm_model_tied_y(model, k, model->seN[k]));
    }
    return VMM_OK;
}

vmm_status vmm_model_set_ties(vmm_model *model, int on)
{
    size_t k;
    if (!model) return VMM_EINVAL;
    model->tie_rudder = on ? 1 : 0;
    for (k = 0; k < model->nYN && k < VMM_MAX_TERMS; k++) {
        if (model->tYN[k].e.delta == 0 || model->flagY[k] == VMM_TERM_FIXED ||
            model->flagY[k] == VMM_TERM_ABSENT)
            continue;
        model->flagY[k] = on && model->flagN[k] != VMM_TERM_ABSENT ? (unsigned char)VMM_TERM_TIED
                                                                   : (unsigned char)VMM_TERM_FREE;
    }
    return VMM_OK;
}

const char *vmm_added_mass_name(size_t i)
{
    return i < VMM_N_ADDED_MASS ? added_mass_names[i] : NULL;
}

vmm_status vmm_model_added_mass(vmm_real **p, vmm_model *model, const char *name)
{
    vmm_real *fields[VMM_N_ADDED_MASS];
    size_t i;
    if (!p || !model || !name) return VMM_EINVAL;
    fields[0] = &model->Xudot;
    fields[1] = &model->Yvdot;
    fields[2] = &model->Yrdot;
    fields[3] = &model->Nvdot;
    fields[4] = &model->Nrdot;
    for (i = 0; i < VMM_N_ADDED_MASS; i++)
        if (strcmp(name, added_mass_names[i]) == 0) {
            *p = fields[i];
            return VMM_OK;
        }
    return VMM_ENOTFOUND;
}

/* x^n and, in *dx, d(x^n)/dx for a small integer n, by multiplication. */
static vmm_real ipow_d(vmm_real x, unsigned n, vmm_real *dx)
{
    vmm_real p = VMM_R(1.0);
    unsigned i;
    if (n == 0) {
        *dx = VMM_R(0.0);
        return VMM_R(1.0);
    }
    for (i = 1; i < n; i++) p *= x; /* p = x^(n-1) */
    *dx = (vmm_real)n * p;
    return p * x;
}

vmm_real vmm_monomial_eval(const vmm_monomial *e, vmm_real u, vmm_real v, vmm_real r, vmm_real delta,
                           vmm_real T, vmm_real *d)
{
    vmm_real f[5], df[5], val;
    int i, j;
    if (!e) return VMM_R(0.0);
    if (vmm_monomial_is_rudder(e)) {
        if (d)
            for (i = 0; i < 5; i++) d[i] = VMM_R(0.0);
        return VMM_R(0.0);
    }
    f[0] = ipow_d(u, e->u, &df[0]);
    f[1] = ipow_d(v, e->v, &df[1]);
    f[2] = ipow_d(r, e->r, &df[2]);
    f[3] = ipow_d(delta, e->delta, &df[3]);
    f[4] = ipow_d(T, e->thrust, &df[4]);
    val = f[0] * f[1] * f[2] * f[3] * f[4];
    if (d) {
        for (i = 0; i < 5; i++) {
            vmm_real p = df[i];
            for (j = 0; j < 5; j++)
                if (j != i) p *= f[j];
            d[i] = p;
        }
    }
    return val;
}

vmm_status vmm_model_forces(vmm_real *out, const vmm_model *model, vmm_real u, vmm_real v, vmm_real r,
                            vmm_real delta, vmm_real T)
{
    size_t k;
    vmm_real X = VMM_R(0.0), Y = VMM_R(0.0), N = VMM_R(0.0);
    if (!out || !model) return VMM_EINVAL;
    if (model->nX > VMM_MAX_TERMS || model->nYN > VMM_MAX_TERMS) return VMM_ERANGE;
    for (k = 0; k < model->nX; k++)
        X += model->X[k] * vmm_model_term_eval(model, VMM_DOF_X, &model->tX[k].e, u, v, r, delta, T, NULL);
    for (k = 0; k < model->nYN; k++) {
        const vmm_real m = vmm_model_term_eval(model, VMM_DOF_Y, &model->tYN[k].e, u, v, r, delta, T, NULL);
        Y += model->Y[k] * m;
        N += model->N[k] * m;
    }
    out[0] = X;
    out[1] = Y;
    out[2] = N;
    if (!VMM_ISFINITE(X) || !VMM_ISFINITE(Y) || !VMM_ISFINITE(N)) return VMM_ENONFINITE;
    return VMM_OK;
}

static int term_uses_thrust(const vmm_term *t, size_t n)
{
    size_t k;
    for (k = 0; k < n; k++)
        if (t[k].e.thrust || vmm_monomial_is_rudder(&t[k].e)) return 1; /* the slipstream */
    return 0;
}

int vmm_model_uses_thrust(const vmm_model *model)
{
    if (!model || model->nX > VMM_MAX_TERMS || model->nYN > VMM_MAX_TERMS) return 0;
    return term_uses_thrust(model->tX, model->nX) || term_uses_thrust(model->tYN, model->nYN);
}

vmm_status vmm_model_monomials(vmm_real *vals, const vmm_model *model, vmm_dof dof, const vmm_real *prime)
{
    const vmm_term *t;
    vmm_real pw[5][5];
    size_t n, k;
    int f, j;
    if (!vals || !model || !prime) return VMM_EINVAL;
    t = vmm_model_terms(model, dof);
    n = vmm_model_nterms(model, dof);
    if (n > VMM_MAX_TERMS) return VMM_EINVAL;
    /* the powers 0..4 of u', v', r', delta, T' once, by repeated multiplication as
       vmm_monomial_eval forms them (x^n = x^(n-1) x), so the values are the same bit for bit */
    for (f = 0; f < 5; f++) {
        const vmm_real x = prime[f == 0   ? VMM_PU
                                 : f == 1 ? VMM_PV
                                 : f == 2 ? VMM_PR
                                 : f == 3 ? VMM_PDELTA
                                          : VMM_PT];
        pw[f][0] = VMM_R(1.0);
        pw[f][1] = x;
        for (j = 2; j < 5; j++) pw[f][j] = pw[f][j - 1] * x;
    }
    for (k = 0; k < n; k++) {
        const vmm_monomial *e = &t[k].e;
        if (e->u > 4 || e->v > 4 || e->r > 4 || e->delta > 4 || e->thrust > 4) {
            vals[k] = vmm_model_term_eval(model, dof, e, prime[VMM_PU], prime[VMM_PV], prime[VMM_PR],
                                          prime[VMM_PDELTA], prime[VMM_PT], NULL);
        } else {
            vals[k] = pw[0][e->u] * pw[1][e->v] * pw[2][e->r] * pw[3][e->delta] * pw[4][e->thrust];
        }
        if (!VMM_ISFINITE(vals[k])) return VMM_ENONFINITE;
    }
    return VMM_OK;
}

vmm_status vmm_model_features(vmm_real *feat, size_t *nfeat, size_t *idx, const vmm_model *model, vmm_dof dof,
                              const vmm_real *prime)
{
    vmm_real vals[VMM_MAX_TERMS];
    const unsigned char *fl;
    size_t n, k, j = 0;
    vmm_status st;
    if (!feat || !nfeat || !model) return VMM_EINVAL;
    st = vmm_model_monomials(vals, model, dof, prime);
    if (st != VMM_OK) return st;
    n = vmm_model_nterms(model, dof);
    fl = vmm_model_flags_c(model, dof);
    for (k = 0; k < n; k++)
        if (fl[k] == VMM_TERM_FREE) {
            if (idx) idx[j] = k;
            feat[j++] = vals[k];
        }
    *nfeat = j;
    return VMM_OK;
}
