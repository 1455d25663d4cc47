// tests/cxx/consumer.cpp -- a C++ program using the installed vmm host library (through
// pkg-config vmm-host or CMake's vmm::host): reads data/wpcc.ship, builds the semi-empirical
// model (method.md sec. 6) and checks Yv, Nr and Xudot against the formulas evaluated here and
// against the paper's table (x1000: Yv -9.713, Nr -1.719, Xudot 0.179); calls into the captive
// and partial headers too (C linkage of every host header). Exit 0 when they agree.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>

#include "vmm/brix.h"
#include "vmm/host/captive.h"
#include "vmm/host/err.h"
#include "vmm/host/io.h"
#include "vmm/host/partial.h"
#include "vmm/model.h"
#include "vmm/version.h"

static double coef(vmm_model &m, const char *name)
{
    vmm_dof dof;
    size_t k;
    if (vmm_model_find_term(&m, name, &dof, &k) != VMM_OK) return NAN;
    return (double)vmm_model_coef(&m, dof)[k];
}

// tol: absolute; rel: also allowed, relative to |want| (the real type's rounding)
static bool near(const char *what, double got, double want, double tol)
{
    if (tol == 0) tol = 8 * (sizeof(vmm_real) == 4 ? 1.2e-7 : 2.3e-16) * std::fabs(want);
    bool ok = std::fabs(got - want) <= tol;
    std::printf("%-22s %.9g (expected %.9g) %s\n", what, got, want, ok ? "ok" : "WRONG");
    return ok;
}

int main(int argc, char **argv)
{
    std::string path = argc > 1 ? argv[1] : "data/wpcc.ship";
    vmm_ship ship;
    vmm_err err = VMM_ERR_INIT;
    vmm_model m;
    if (vmm_ship_read(&ship, path.c_str(), &err)) {
        std::fprintf(stderr, "consumer: %s\n", err.msg);
        return 1;
    }
    if (vmm_brix(&m, &ship, VMM_XUDOT_PUBLISHED) != VMM_OK) return 1;
    const double L = ship.L, B = ship.B, T = ship.T, CB = ship.CB;
    const double k = VMM_PI_D * (T / L) * (T / L);
    bool ok = true;
    ok &= near("Yv (formula)", coef(m, "Yv"), -k * (1 + 0.4 * CB * B / T), 0);
    ok &= near("Nr (formula)", coef(m, "Nr"), -k * (0.25 + 0.039 * B / T - 0.56 * B / L), 0);
    ok &= near("Yv x1000 (paper)", 1000 * coef(m, "Yv"), -9.713, 5e-4);
    ok &= near("Nr x1000 (paper)", 1000 * coef(m, "Nr"), -1.719, 5e-4);
    vmm_real *xudot = nullptr;
    ok &= vmm_model_added_mass(&xudot, &m, "Xudot") == VMM_OK && xudot;
    if (xudot) ok &= near("Xudot x1000 (paper)", 1000 * (double)*xudot, 0.179, 5e-4);
    // C linkage: a captive table without its header line names the table; two residual sums add up
    static vmm_captive cap;
    const char bad[] = "1,2,3\n";
    ok &=
        vmm_captive_parse(&cap, bad, sizeof bad - 1, "cap.csv", &err) != 0 && std::strstr(err.msg, "cap.csv");
    std::printf("%-22s %s\n", "captive parse error", err.msg);
    vmm_partial_resid r1 = {{1, 2, 3}, {0, 0, 0}, {0, 0, 0}, 4}, r2 = {{0.5, 0, 0}, {0, 0, 0}, {0, 0, 0}, 6};
    vmm_partial_resid_merge(&r1, &r2);
    ok &= near("partial resid ssr X", r1.ssr[0], 1.5, 0) && r1.n == 10;
    std::printf("vmm %s (%d): %s\n", VMM_VERSION_STRING, VMM_VERSION_NUMBER,
                ok ? "C++ consumer ok" : "FAILED");
    return ok ? 0 : 1;
}
