/* model_catalogue.c -- the catalogue of monomials every model draws its terms from
 * (vmm/model.h): the AVMM's tables, the LVMM's extra X terms, the cross-flow term X_vvvv and the
 * even-degree Y/N monomials (port/starboard asymmetry). */
#include "vmm/model.h"
#include "model_internal.h"

#include <string.h>

/* the rudder term's pseudo-exponent of delta (vmm/model.h) */
#define RUD VMM_EXP_RUDDER
/*                                   suffix    u  v  r  d  T */
static const vmm_term_def catalogue_X[] = {
    {"u", {1, 0, 0, 0, 0}},          {"uu", {2, 0, 0, 0, 0}},          {"uuu", {3, 0, 0, 0, 0}},
    {"vv", {0, 2, 0, 0, 0}},         {"rr", {0, 0, 2, 0, 0}},          {"vr", {0, 1, 1, 0, 0}},
    {"deltadelta", {0, 0, 0, 2, 0}}, {"udeltadelta", {1, 0, 0, 2, 0}}, {"vdelta", {0, 1, 0, 1, 0}},
    {"uvdelta", {1, 1, 0, 1, 0}},    {"uvv", {1, 2, 0, 0, 0}},         {"urr", {1, 0, 2, 0, 0}},
    {"uvr", {1, 1, 1, 0, 0}},        {"rdelta", {0, 0, 1, 1, 0}},      {"urdelta", {1, 0, 1, 1, 0}},
    {"thrust", {0, 0, 0, 0, 1}},     {"v", {0, 1, 0, 0, 0}},           {"r", {0, 0, 1, 0, 0}},
    {"delta", {0, 0, 0, 1, 0}},      {"vvvv", {0, 4, 0, 0, 0}},        {"rudder", {0, 0, 0, RUD, 0}}};
/* Y and N: the AVMM's 24, then the even-degree monomials of (v, r, delta) vv rr vr deltadelta
 * vdelta rdelta: zero for a port/starboard symmetric ship (N(-v,-r,-delta) = -N(v,r,delta)), a
 * single-screw ship's asymmetry growing with the motion (the propeller's swirl at the rudder);
 * then the thrust-loaded thrustv thrustr (T'v', T'r': the slipstream's drift and yaw damping,
 * growing as the ship slows at constant rev); in no kind. */
static const vmm_term_def catalogue_YN[] = {
    {"v", {0, 1, 0, 0, 0}},          {"r", {0, 0, 1, 0, 0}},           {"vvv", {0, 3, 0, 0, 0}},
    {"vvr", {0, 2, 1, 0, 0}},        {"rrr", {0, 0, 3, 0, 0}},         {"vrr", {0, 1, 2, 0, 0}},
    {"uuv", {2, 1, 0, 0, 0}},        {"uur", {2, 0, 1, 0, 0}},         {"uv", {1, 1, 0, 0, 0}},
    {"ur", {1, 0, 1, 0, 0}},         {"delta", {0, 0, 0, 1, 0}},       {"deltadeltadelta", {0, 0, 0, 3, 0}},
    {"udelta", {1, 0, 0, 1, 0}},     {"uudelta", {2, 0, 0, 1, 0}},     {"vdeltadelta", {0, 1, 0, 2, 0}},
    {"vvdelta", {0, 2, 0, 1, 0}},    {"rdeltadelta", {0, 0, 1, 2, 0}}, {"rrdelta", {0, 0, 2, 1, 0}},
    {"vrdelta", {0, 1, 1, 1, 0}},    {"thrustdelta", {0, 0, 0, 1, 1}}, {"thrust", {0, 0, 0, 0, 1}},
    {"0", {0, 0, 0, 0, 0}},          {"u", {1, 0, 0, 0, 0}},           {"uu", {2, 0, 0, 0, 0}},
    {"vv", {0, 2, 0, 0, 0}},         {"rr", {0, 0, 2, 0, 0}},          {"vr", {0, 1, 1, 0, 0}},
    {"deltadelta", {0, 0, 0, 2, 0}}, {"vdelta", {0, 1, 0, 1, 0}},      {"rdelta", {0, 0, 1, 1, 0}},
    {"thrustv", {0, 1, 0, 0, 1}},    {"thrustr", {0, 0, 1, 0, 1}},     {"rudder", {0, 0, 0, RUD, 0}}};

/* The X catalogue fits a model (compile-time check: a negative array size otherwise). The Y/N
 * catalogue is larger than one model's maximum: a model holds at most VMM_MAX_TERMS of its
 * monomials (vmm_model_add_term: VMM_ERANGE past it); the AVMM's own 24 fit. */
typedef char vmm_catalogue_fits_X[(sizeof catalogue_X / sizeof catalogue_X[0] <= VMM_MAX_TERMS) ? 1 : -1];

const vmm_term_def *vmm_catalogue_table(vmm_dof dof, size_t *n)
{
    if (dof == VMM_DOF_X) {
        *n = sizeof catalogue_X / sizeof catalogue_X[0];
        return catalogue_X;
    }
    *n = sizeof catalogue_YN / sizeof catalogue_YN[0];
    return catalogue_YN;
}

size_t vmm_catalogue_nterms(vmm_dof dof)
{
    size_t n;
    if ((unsigned)dof > 2u) return 0;
    (void)vmm_catalogue_table(dof, &n);
    return n;
}

vmm_status vmm_catalogue_term_name(char *buf, size_t size, vmm_dof dof, size_t k)
{
    const vmm_term_def *t;
    size_t n, len;
    if (!buf || size == 0 || (unsigned)dof > 2u) return VMM_EINVAL;
    t = vmm_catalogue_table(dof, &n);
    if (k >= n) return VMM_ERANGE;
    len = strlen(t[k].suffix);
    if (len + 2 > size) {
        buf[0] = '\0';
        return VMM_EBUFFER;
    }
    buf[0] = dof == VMM_DOF_X ? 'X' : dof == VMM_DOF_Y ? 'Y' : 'N';
    memcpy(buf + 1, t[k].suffix, len + 1);
    return VMM_OK;
}

static int same_monomial(const vmm_monomial *a, const vmm_monomial *b)
{
    return a->u == b->u && a->v == b->v && a->r == b->r && a->delta == b->delta && a->thrust == b->thrust;
}

vmm_status vmm_model_set_lists(vmm_model *model, const char *const *x, size_t nx, const char *const *yn,
                               size_t nyn, int linear_eom)
{
    size_t i, k, n;
    int d;
    if (nx > VMM_MAX_TERMS || nyn > VMM_MAX_TERMS) return VMM_ERANGE;
    for (d = 0; d < 2; d++) {
        const vmm_dof dof = d == 0 ? VMM_DOF_X : VMM_DOF_Y;
        const vmm_term_def *cat = vmm_catalogue_table(dof, &n);
        const char *const *names = d == 0 ? x : yn;
        vmm_term *dst = d == 0 ? model->tX : model->tYN;
        const size_t m = d == 0 ? nx : nyn;
        for (i = 0; i < m; i++) {
            for (k = 0; k < n && strcmp(cat[k].suffix, names[i]) != 0; k++) {}
            if (k == n) return VMM_ERANGE;
            dst[i].e = cat[k].e;
        }
    }
    model->nX = nx;
    model->nYN = nyn;
    model->linear_eom = linear_eom;
    return VMM_OK;
}

/* Consumes `word` at *p when it follows; 1 if it did. */
static int eat(const char **p, const char *word)
{
    const size_t n = strlen(word);
    if (strncmp(*p, word, n) != 0) return 0;
    *p += n;
    return 1;
}

vmm_status vmm_term_parse(vmm_dof *dof, vmm_monomial *e, const char *name)
{
    const char *p;
    unsigned char c[5] = {0, 0, 0, 0, 0}; /* thrust u v r delta: the spelling order */
    static const char *const factor[5] = {"thrust", "u", "v", "r", "delta"};
    int f = 0;
    if (!dof || !e || !name) return VMM_EINVAL;
    switch (name[0]) {
    case 'X': *dof = VMM_DOF_X; break;
    case 'Y': *dof = VMM_DOF_Y; break;
    case 'N': *dof = VMM_DOF_N; break;
    default: return VMM_EFORMAT;
    }
    p = name + 1;
    if (p[0] == '0' && p[1] == '\0') {
        memset(e, 0, sizeof *e);
        return VMM_OK;
    }
    if (*p == '\0') return VMM_EFORMAT;
    if (strcmp(p, "rudder") == 0) { /* the MMG rudder term (a pseudo-exponent of delta) */
        memset(e, 0, sizeof *e);
        e->delta = VMM_EXP_RUDDER;
        return VMM_OK;
    }
    while (*p) {
        while (f < 5 && !eat(&p, factor[f])) f++;
        if (f == 5) return VMM_EFORMAT;    /* an unknown factor, or one out of order */
        if (c[f] == 9) return VMM_EFORMAT; /* absurd powers */
        c[f]++;
    }
    e->thrust = c[0];
    e->u = c[1];
    e->v = c[2];
    e->r = c[3];
    e->delta = c[4];
    return VMM_OK;
}

/* Index of e in the catalogue of dof, or n (not there). */
static size_t catalogue_index(vmm_dof dof, const vmm_monomial *e)
{
    size_t n, k;
    const vmm_term_def *cat = vmm_catalogue_table(dof, &n);
    for (k = 0; k < n; k++)
        if (same_monomial(&cat[k].e, e)) return k;
    return n;
}

static int is_thrust_only(const vmm_monomial *e)
{
    return e->thrust == 1 && e->u == 0 && e->v == 0 && e->r == 0 && e->delta == 0;
}

/* Makes dof (Y or N) present at Y/N index k: flag by the kind's rules, value 0 (fixed 0). */
static void yn_present(vmm_model *model, const vmm_ship *ship, vmm_dof dof, size_t k)
{
    unsigned char *fl = dof == VMM_DOF_Y ? model->flagY : model->flagN;
    vmm_real *c = dof == VMM_DOF_Y ? model->Y : model->N;
    vmm_real *se = dof == VMM_DOF_Y ? model->seY : model->seN;
    if (fl[k] != VMM_TERM_ABSENT) return;
    fl[k] = (ship->n_prop == 2 && is_thrust_only(&model->tYN[k].e)) ? (unsigned char)VMM_TERM_FIXED
                                                                    : (unsigned char)VMM_TERM_FREE;
    c[k] = VMM_R(0.0);
    se[k] = VMM_R(0.0);
}

vmm_status vmm_model_add_term(vmm_model *model, const vmm_ship *ship, const char *name)
{
    vmm_dof dof;
    vmm_monomial e;
    size_t k, n;
    vmm_status st;
    if (!model || !ship || !name) return VMM_EINVAL;
    st = vmm_term_parse(&dof, &e, name);
    if (st != VMM_OK) return st;
    if (catalogue_index(dof, &e) == vmm_catalogue_nterms(dof)) return VMM_ENOTFOUND;
    if (model->linear_eom) return VMM_EINVAL;
    if (vmm_monomial_is_rudder(&e)) {
        /* the rudder term needs the ship's inflow parameters: taken now, checked */
        st = vmm_ship_rudder_check(ship, NULL);
        if (st != VMM_OK) return st;
        (void)vmm_model_set_flow(model, ship);
    }
    if (dof == VMM_DOF_X) {
        for (k = 0; k < model->nX; k++)
            if (same_monomial(&model->tX[k].e, &e)) return VMM_OK;
        if (model->nX >= VMM_MAX_TERMS) return VMM_ERANGE; /* cannot happen: the catalogue fits */
        model->tX[k].e = e;
        model->X[k] = VMM_R(0.0);
        model->seX[k] = VMM_R(0.0);
        model->flagX[k] = VMM_TERM_FREE;
        if (is_thrust_only(&e)) {
            model->X[k] = VMM_R(1.0) - ship->tdf;
            model->flagX[k] = VMM_TERM_FIXED;
        }
        model->nX++;
        model->kind = VMM_CUSTOM;
        return VMM_OK;
    }
    n = model->nYN;
    for (k = 0; k < n && !same_monomial(&model->tYN[k].e, &e); k++) {}
    if (k < n && (dof == VMM_DOF_Y ? model->flagY : model->flagN)[k] != VMM_TERM_ABSENT) return VMM_OK;
    if (k == n) {
        if (n >= VMM_MAX_TERMS) return VMM_ERANGE; /* the Y/N catalogue is larger than a model */
        model->tYN[k].e = e;
        model->flagY[k] = VMM_TERM_ABSENT;
        model->flagN[k] = VMM_TERM_ABSENT;
        model->Y[k] = model->N[k] = model->seY[k] = model->seN[k] = VMM_R(0.0);
        model->nYN++;
    }
    yn_present(model, ship, dof, k);
    if (e.delta > 0 && model->tie_rudder) {
        /* the rudder tie: a delta term is a pair, Y = N / x_r' */
        yn_present(model, ship, VMM_DOF_Y, k);
        yn_present(model, ship, VMM_DOF_N, k);
        if (model->flagY[k] == VMM_TERM_FREE) model->flagY[k] = VMM_TERM_TIED;
    }
    model->kind = VMM_CUSTOM;
    return VMM_OK;
}
