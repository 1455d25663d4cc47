/* bench_model.c -- microseconds per evaluation of f and of f + df/dx for each model, with the
 * thrust given and with the thrust from the propeller model. Prints `name value unit` lines. */
#include <stdio.h>
#include <time.h>
#include "vmm/model.h"
#include "vmm/system.h"
#include "../tests/core_fixtures.h"

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static volatile double sink;

/* Evaluates at a ring of 64 states (so nothing is loop-invariant) until 0.2 s have passed. */
static double bench(const vmm_system *sys, int jac)
{
    vmm_real xs[64][6], f[6], J[36];
    vmm_controls c[64];
    double t0, t, acc = 0;
    long n = 0, k;
    int i;
    fx_rng g = {4242};
    for (i = 0; i < 64; i++) {
        double V = fx_range(&g, 0.6, 1.3), b = fx_range(&g, -0.2, 0.2);
        xs[i][0] = 1;
        xs[i][1] = 2;
        xs[i][2] = (vmm_real)fx_range(&g, -3, 3);
        xs[i][3] = (vmm_real)(V * cos(b));
        xs[i][4] = (vmm_real)(V * sin(b));
        xs[i][5] = (vmm_real)(fx_range(&g, -0.5, 0.5) * V / sys->ship.L);
        c[i].delta = (vmm_real)fx_range(&g, -0.6, 0.6);
        c[i].thrust = (vmm_real)fx_range(&g, 5, 30);
        c[i].rev = (vmm_real)fx_range(&g, 8, 12);
    }
    t0 = now();
    do {
        for (k = 0; k < 100000; k++) {
            const int j = (int)(k & 63);
            if (vmm_system_f(sys, f, jac ? J : NULL, xs[j], &c[j]) != VMM_OK) return -1;
            acc += (double)f[3] + (jac ? (double)J[22] : 0.0);
        }
        n += 100000;
        t = now() - t0;
    } while (t < 0.2);
    sink = acc;
    return 1e6 * t / (double)n;
}

static void run(const char *name, const vmm_ship *s, const vmm_model *m, vmm_thrust_source ts)
{
    vmm_system sys;
    if (vmm_system_init(&sys, s, m, ts) != VMM_OK) {
        fprintf(stderr, "bench_model: init failed for %s\n", name);
        return;
    }
    printf("f_%s_us %.4f us\n", name, bench(&sys, 0));
    printf("fjac_%s_us %.4f us\n", name, bench(&sys, 1));
}

int main(void)
{
    vmm_ship w, k;
    vmm_model m;
    size_t i;
    fx_ship_wpcc(&w);
    fx_ship_kvlcc2(&k);
    if (vmm_brix(&m, &w, VMM_XUDOT_PUBLISHED) != VMM_OK) return 1;
    run("lvmm", &w, &m, VMM_THRUST_GIVEN);
    if (vmm_model_init(&m, VMM_AVMM, &k) != VMM_OK || fx_added_masses(&m, &k)) return 1;
    for (i = 0; i < m.nX; i++)
        if (!m.flagX[i]) m.X[i] = (vmm_real)(0.001 * (double)i - 0.01);
    for (i = 0; i < m.nYN; i++) {
        m.N[i] = (vmm_real)(0.002 * (double)(i % 5) - 0.004);
        m.Y[i] = (vmm_real)(0.003 - 0.0005 * (double)i);
    }
    run("avmm", &k, &m, VMM_THRUST_GIVEN);
    run("avmm_rev", &k, &m, VMM_THRUST_FROM_REV);
    if (fx_mavmm_wpcc(&m, &w)) return 1;
    run("mavmm", &w, &m, VMM_THRUST_GIVEN);
    if (fx_mavmm_kvlcc2(&m, &k)) return 1;
    run("mavmm_rev", &k, &m, VMM_THRUST_FROM_REV);
    return 0;
}
