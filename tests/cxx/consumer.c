/* tests/cxx/consumer.c -- a C99 program using the installed vmm core alone (pkg-config vmm or
 * CMake's vmm::vmm): the wPCC of data/wpcc.ship typed in, the semi-empirical Yv and Nv
 * (method.md sec. 6) checked against the paper's table (x1000: Yv -9.713, Nv -3.184). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "vmm/brix.h"
#include "vmm/model.h"

int main(void)
{
    vmm_ship s;
    vmm_model m;
    vmm_dof dof;
    size_t k;
    double yv, nv;
    memset(&s, 0, sizeof s);
    s.L = 5.014563106796117;
    s.B = 0.9466019417475728;
    s.T = 0.2063106796116504;
    s.CB = 0.45034232;
    s.volume = 0.4410267843660858;
    s.m = 441.0267843660858;
    s.I_z = 693.124396594905;
    s.rho = 1000;
    s.n_prop = 2;
    s.D = 0.12;
    s.x_p = -2.42;
    s.x_r = -2.42;
    s.w_p0 = 0.15;
    s.tdf = 0.117;
    s.lambda = 41.2;
    s.speed = 0.96177;
    s.rudder_rate = 14.9;
    if (vmm_brix(&m, &s, VMM_XUDOT_PUBLISHED) != VMM_OK) return 1;
    if (vmm_model_find_term(&m, "Yv", &dof, &k) != VMM_OK) return 1;
    yv = (double)vmm_model_coef(&m, dof)[k];
    if (vmm_model_find_term(&m, "Nv", &dof, &k) != VMM_OK) return 1;
    nv = (double)vmm_model_coef(&m, dof)[k];
    printf("Yv x1000 %.4f (paper -9.713), Nv x1000 %.4f (paper -3.184)\n", 1000 * yv, 1000 * nv);
    if (fabs(1000 * yv + 9.713) > 5e-4 || fabs(1000 * nv + 3.184) > 5e-4) {
        printf("C consumer FAILED\n");
        return 1;
    }
    printf("C consumer ok\n");
    return 0;
}
