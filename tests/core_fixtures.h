/* tests/core_fixtures.h -- ship data of method.md sec. 13 and the sec. 14 MAVMM truth models,
 * typed in for the core tests (independent of the data/ files), and a small fixed-seed PRNG. */
#ifndef VMM_CORE_FIXTURES_H
#define VMM_CORE_FIXTURES_H

#include <math.h>
#include <stdint.h>
#include <string.h>
#include "vmm/model.h"
#include "vmm/brix.h"
#include "vmm/host/io.h"

static inline void fx_ship_wpcc(vmm_ship *s)
{
    memset(s, 0, sizeof *s);
    s->lambda = 41.2;
    s->L = 5.014563106796117;
    s->B = 0.9466019417475728;
    s->T = 0.2063106796116504;
    s->CB = 0.45034232;
    s->volume = 0.4410267843660858;
    s->m = 441.0267843660858;
    s->I_z = 693.124396594905;
    s->x_G = 0.0;
    s->rho = 1000.0;
    s->n_prop = 2;
    s->D = 0.12;
    s->x_p = -2.42;
    s->x_r = -2.42;
    s->w_p0 = 0.15;
    s->tdf = 1.0 - 0.883;
    s->speed = 0.96177;
    s->rudder_rate = (vmm_real)(2.32 * sqrt(41.2));
    s->has_propeller = 0;
    (void)vmm_ship_rudder_defaults(s); /* as a ship file without rudder_* lines */
}

static inline void fx_ship_kvlcc2(vmm_ship *s)
{
    memset(s, 0, sizeof *s);
    s->lambda = 45.7;
    s->L = 7.0;
    s->B = 1.2688;
    s->T = 0.455;
    s->CB = 0.810;
    s->volume = 3.27;
    s->m = 3272.0;
    s->I_z = 9908.58464288;
    s->x_G = 0.2436;
    s->rho = 1000.0;
    s->n_prop = 1;
    s->D = 0.204;
    s->x_p = -3.386214442013129;
    s->x_r = -3.5;
    s->w_p0 = 0.40;
    s->tdf = 1.0 - 0.755;
    s->speed = 1.18;
    s->rudder_rate = (vmm_real)(2.32 * sqrt(45.7));
    s->has_propeller = 1;
    (void)vmm_ship_rudder_defaults(s); /* as a ship file without rudder_* lines */
    s->kt[0] = 0.32419;
    s->kt[1] = -0.22091;
    s->kt[2] = -0.14905;
    s->wake_pos[0] = -0.1735;
    s->wake_pos[1] = 0.4589;
    s->wake_pos[2] = -1.8865;
    s->wake_pos[3] = 0.0515;
    s->wake_neg[0] = -0.1066;
    s->wake_neg[1] = 0.0771;
    s->wake_neg[2] = 1.2958;
    s->wake_neg[3] = 0.0514;
}

/* Sets a coefficient by name; returns 0 on success. */
static inline int fx_set(vmm_model *m, const char *name, double value)
{
    vmm_dof d;
    size_t k;
    if (vmm_model_find_term(m, name, &d, &k) != VMM_OK) return -1;
    vmm_model_coef(m, d)[k] = (vmm_real)value;
    return 0;
}

/* The added masses of sec. 6 as published (positive Xudot). */
static inline int fx_added_masses(vmm_model *m, const vmm_ship *s)
{
    vmm_real am[5];
    if (vmm_brix_added_mass(am, s, VMM_XUDOT_PUBLISHED) != VMM_OK) return -1;
    m->Xudot = am[0];
    m->Yvdot = am[1];
    m->Yrdot = am[2];
    m->Nvdot = am[3];
    m->Nrdot = am[4];
    return 0;
}

/* sec. 14 wPCC MAVMM (x 1e-3), ties applied. Returns 0 on success. */
static inline int fx_mavmm_wpcc(vmm_model *m, const vmm_ship *s)
{
    int e = 0;
    if (vmm_model_init(m, VMM_MAVMM, s) != VMM_OK) return -1;
    e |= fx_set(m, "Xu", -20.948e-3);
    e |= fx_set(m, "Xuu", 20.124e-3);
    e |= fx_set(m, "Xrr", -1.413e-3);
    e |= fx_set(m, "Xvr", -7.737e-3);
    e |= fx_set(m, "Xdeltadelta", -2.927e-3);
    e |= fx_set(m, "Yv", -20.347e-3);
    e |= fx_set(m, "Yr", 64.14e-3);
    e |= fx_set(m, "Yu", -0.027e-3);
    e |= fx_set(m, "Yur", -65.507e-3);
    e |= fx_set(m, "Nv", -0.05e-3);
    e |= fx_set(m, "Nr", -37.341e-3);
    e |= fx_set(m, "Nu", -0.003e-3);
    e |= fx_set(m, "Nur", 35.525e-3);
    e |= fx_set(m, "Ndelta", -1.993e-3);
    e |= fx_set(m, "Nthrustdelta", -5.392e-3);
    e |= fx_set(m, "Nvvdelta", -19.051e-3);
    e |= fx_added_masses(m, s);
    if (vmm_model_apply_ties(m) != VMM_OK) return -1;
    return e;
}

/* sec. 14 KVLCC2 MAVMM (x 1e-3), rudder ties applied for the delta terms. */
static inline int fx_mavmm_kvlcc2(vmm_model *m, const vmm_ship *s)
{
    int e = 0;
    if (vmm_model_init(m, VMM_MAVMM, s) != VMM_OK) return -1;
    e |= fx_set(m, "Xu", -81.415e-3);
    e |= fx_set(m, "Xuu", 80.508e-3);
    e |= fx_set(m, "Xrr", -1.406e-3);
    e |= fx_set(m, "Xvr", -11.454e-3);
    e |= fx_set(m, "Xdeltadelta", -2.719e-3);
    e |= fx_set(m, "Yv", -24.467e-3);
    e |= fx_set(m, "Yr", 256.065e-3);
    e |= fx_set(m, "Yu", -0.119e-3);
    e |= fx_set(m, "Yur", -252.991e-3);
    e |= fx_set(m, "Ythrust", 77.34e-3);
    e |= fx_set(m, "Nv", -7.156e-3);
    e |= fx_set(m, "Nr", -105.618e-3);
    e |= fx_set(m, "Nu", 0.063e-3);
    e |= fx_set(m, "Nur", 102.252e-3);
    e |= fx_set(m, "Ndelta", -1.274e-3);
    e |= fx_set(m, "Nthrustdelta", -391.596e-3);
    e |= fx_set(m, "Nthrust", -32.523e-3);
    e |= fx_set(m, "Nvvdelta", -19.257e-3);
    e |= fx_added_masses(m, s);
    if (vmm_model_apply_ties(m) != VMM_OK) return -1;
    return e;
}

/* xorshift64* -- a local fixed-seed PRNG; uniform in [0, 1). */
typedef struct fx_rng {
    uint64_t s;
} fx_rng;
static inline double fx_uniform(fx_rng *g)
{
    uint64_t x = g->s;
    x ^= x >> 12;
    x ^= x << 25;
    x ^= x >> 27;
    g->s = x;
    return (double)((x * 2685821657736338717ULL) >> 11) * (1.0 / 9007199254740992.0);
}
static inline double fx_range(fx_rng *g, double a, double b)
{
    return a + (b - a) * fx_uniform(g);
}

#endif
