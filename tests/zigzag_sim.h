/* tests/zigzag_sim.h -- a small 20/20 zigzag simulator for the filter tests and the benchmark:
 * the truth model integrated with the core's RK4 (vmm_rk4_step, 4 substeps per sample), the
 * rudder moved at the ship's rudder rate and held over each sample interval (zero-order hold,
 * as the filter sees it), Gaussian noise on x0, y0, psi. Independent of the EKF code. */
#ifndef ZIGZAG_SIM_H
#define ZIGZAG_SIM_H

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "vmm/model.h"
#include "vmm/system.h"
#include "vmm/rk4.h"
#include "ekf_testmodels.h"

typedef struct zz_run {
    size_t n;
    double *t;       /* [n] */
    double *z;       /* [n*3] noisy x0, y0, psi (NaN = dropped) */
    double *xt;      /* [n*6] truth */
    double *acct;    /* [n*3] truth u_dot, v_dot, r_dot = f(x_true, c) */
    vmm_controls *c; /* [n] */
} zz_run;

typedef struct zz_opts {
    double duration, h;     /* [s] */
    double approach;        /* straight approach before the first rudder order [s] */
    double rudder, trigger; /* [deg] */
    double thrust;          /* [N] */
    double sig_pos, sig_psi_deg;
    double drop;      /* probability that a sample is missing entirely */
    double drop_elem; /* probability that one element is NaN */
    double jitter;    /* dt = h (1 + jitter (2U - 1)) */
    unsigned long long seed;
} zz_opts;

static inline void zz_default(zz_opts *o)
{
    o->duration = 50;
    o->h = 0.01;
    o->approach = 2;
    o->rudder = 20;
    o->trigger = 20;
    o->thrust = 10.85;
    o->sig_pos = 0.0167;
    o->sig_psi_deg = 0.167;
    o->drop = 0;
    o->drop_elem = 0;
    o->jitter = 0;
    o->seed = 12345;
}

static inline void zz_free(zz_run *r)
{
    free(r->t);
    free(r->z);
    free(r->xt);
    free(r->acct);
    free(r->c);
    memset(r, 0, sizeof *r);
}

/* Returns 0 on success. */
static inline int zz_sim(zz_run *r, const vmm_system *sys, const zz_opts *o)
{
    size_t cap = (size_t)(o->duration / (o->h * (1 - o->jitter))) + 2, k;
    trng g = {o->seed * 2654435761ULL + 88172645463325252ULL, 0, 0};
    vmm_real x[6] = {0, 0, 0, 0, 0, 0};
    double delta = 0, target = 0, t = 0;
    const double rate = (double)sys->ship.rudder_rate * VMM_PI_D / 180.0;
    const double dmax = o->rudder * VMM_PI_D / 180.0, trig = o->trigger * VMM_PI_D / 180.0;
    x[3] = sys->ship.speed;
    memset(r, 0, sizeof *r);
    r->t = malloc(cap * sizeof *r->t);
    r->z = malloc(cap * 3 * sizeof *r->z);
    r->xt = malloc(cap * VMM_NX * sizeof *r->xt);
    r->acct = malloc(cap * 3 * sizeof *r->acct);
    r->c = malloc(cap * sizeof *r->c);
    if (!r->t || !r->z || !r->xt || !r->acct || !r->c) return -1;
    for (k = 0; k < cap && t <= o->duration; k++) {
        vmm_real xd[6];
        double dt;
        int i;
        /* the rudder order: + (to port) first, reversed at the heading triggers */
        if (t >= o->approach) {
            if (target == 0) target = dmax;
            if (target > 0 && x[2] <= -trig) target = -dmax;
            if (target < 0 && x[2] >= trig) target = dmax;
        }
        r->t[k] = t;
        r->c[k].delta = (vmm_real)delta;
        r->c[k].thrust = (vmm_real)o->thrust;
        r->c[k].rev = 0;
        for (i = 0; i < 6; i++) VMM_STATE_AT(r->xt, k)[i] = x[i];
        if (vmm_system_f(sys, xd, NULL, x, &r->c[k]) != VMM_OK) return -1;
        for (i = 0; i < 3; i++) r->acct[3 * k + i] = xd[3 + i];
        r->z[3 * k + 0] = x[0] + o->sig_pos * trng_normal(&g);
        r->z[3 * k + 1] = x[1] + o->sig_pos * trng_normal(&g);
        r->z[3 * k + 2] = x[2] + o->sig_psi_deg * VMM_PI_D / 180.0 * trng_normal(&g);
        if (o->drop > 0 && trng_uniform(&g) < o->drop) r->z[3 * k] = r->z[3 * k + 1] = r->z[3 * k + 2] = NAN;
        if (o->drop_elem > 0)
            for (i = 0; i < 3; i++)
                if (trng_uniform(&g) < o->drop_elem) r->z[3 * k + i] = NAN;
        dt = o->h * (1 + o->jitter * (2 * trng_uniform(&g) - 1));
        for (i = 0; i < 4; i++)
            if (vmm_rk4_step(x, vmm_system_f, sys, x, &r->c[k], (vmm_real)(dt / 4)) != VMM_OK) return -1;
        /* the rudder moves towards its order at the rudder rate over the interval */
        if (target > delta) delta = fmin(target, delta + rate * dt);
        if (target < delta) delta = fmax(target, delta - rate * dt);
        t += dt;
    }
    r->n = k;
    return 0;
}

#endif
