/* examples/firmware/wpcc.c -- the synthetic wPCC truth system and the measurement stub. */
#include "firmware.h"
#include "vmm/brix.h"
#include "vmm/rk4.h"

typedef struct fw_coef {
    const char *name;
    vmm_real value;
} fw_coef;

/* The model's structure: a custom term set from the core's catalogue, built at start-up in
 * fixed-size storage (no table of the core's kinds is needed). Here the MAVMM's terms in its
 * order, plus the cross-flow terms Yvvv Nvvv (zero for the wPCC truth of sec. 14: put a ship's
 * values in wpcc_mavmm[] to use them). Delta terms bring their tied Y partner. */
static const char *const fw_terms[] = {
    "Xu", "Xuu", "Xrr", "Xvr",    "Xdeltadelta",  "Xthrust", "Yv",      "Nv",       "Yr",   "Nr",  "Yu",
    "Nu", "Yur", "Nur", "Ndelta", "Nthrustdelta", "Ythrust", "Nthrust", "Nvvdelta", "Yvvv", "Nvvv"};

/* method.md sec. 14, wPCC, prime (the table is x 1000). Tied Y terms follow from N. */
static const fw_coef wpcc_mavmm[] = {
    {"Xu", VMM_R(-0.020948)},      {"Xuu", VMM_R(0.020124)},          {"Xrr", VMM_R(-0.001413)},
    {"Xvr", VMM_R(-0.007737)},     {"Xdeltadelta", VMM_R(-0.002927)}, {"Yv", VMM_R(-0.020347)},
    {"Yr", VMM_R(0.06414)},        {"Yu", VMM_R(-0.000027)},          {"Yur", VMM_R(-0.065507)},
    {"Nv", VMM_R(-0.00005)},       {"Nr", VMM_R(-0.037341)},          {"Nu", VMM_R(-0.000003)},
    {"Nur", VMM_R(0.035525)},      {"Ndelta", VMM_R(-0.001993)},      {"Nthrustdelta", VMM_R(-0.005392)},
    {"Nvvdelta", VMM_R(-0.019051)}};

vmm_status fw_wpcc_system(vmm_system *sys)
{
    static const vmm_ship zero_ship;
    vmm_ship ship = zero_ship;
    vmm_model model;
    vmm_real am[5];
    vmm_status st;
    size_t i;

    ship.L = VMM_R(5.014563106796117);
    ship.B = VMM_R(0.9466019417475728);
    ship.T = VMM_R(0.2063106796116504);
    ship.CB = VMM_R(0.45034232);
    ship.volume = VMM_R(0.4410267843660858);
    ship.m = VMM_R(441.0267843660858);
    ship.I_z = VMM_R(693.124396594905);
    ship.x_G = VMM_R(0.0);
    ship.rho = VMM_R(1000.0);
    ship.n_prop = 2;
    ship.D = VMM_R(0.12);
    ship.x_p = VMM_R(-2.42);
    ship.x_r = VMM_R(-2.42);
    ship.w_p0 = VMM_R(0.15);
    ship.tdf = VMM_R(1.0) - VMM_R(0.883);
    ship.lambda = VMM_R(41.2);
    ship.speed = VMM_R(0.96177);
    ship.rudder_rate = VMM_R(14.9);
    ship.has_propeller = 0;

    st = vmm_model_init(&model, VMM_CUSTOM, &ship);
    for (i = 0; st == VMM_OK && i < sizeof fw_terms / sizeof fw_terms[0]; i++)
        st = vmm_model_add_term(&model, &ship, fw_terms[i]);
    if (st != VMM_OK) return st;
    st = vmm_brix_added_mass(am, &ship, VMM_XUDOT_PUBLISHED);
    if (st != VMM_OK) return st;
    model.Xudot = am[0];
    model.Yvdot = am[1];
    model.Yrdot = am[2];
    model.Nvdot = am[3];
    model.Nrdot = am[4];
    for (i = 0; i < sizeof wpcc_mavmm / sizeof wpcc_mavmm[0]; i++) {
        vmm_dof dof;
        size_t k;
        st = vmm_model_find_term(&model, wpcc_mavmm[i].name, &dof, &k);
        if (st != VMM_OK) return st;
        vmm_model_coef(&model, dof)[k] = wpcc_mavmm[i].value;
    }
    st = vmm_model_apply_ties(&model);
    if (st != VMM_OK) return st;
    return vmm_system_init(sys, &ship, &model, VMM_THRUST_GIVEN);
}

/* xorshift32 uniform in (0, 1); a sum of 12 gives an approximately standard normal. */
static vmm_real fw_uniform(unsigned long *state)
{
    unsigned long x = *state & 0xffffffffUL;
    x ^= (x << 13) & 0xffffffffUL;
    x ^= x >> 17;
    x ^= (x << 5) & 0xffffffffUL;
    *state = x;
    return ((vmm_real)(x >> 8) + VMM_R(0.5)) / VMM_R(16777216.0);
}

static vmm_real fw_normal(unsigned long *state)
{
    vmm_real s = VMM_R(0.0);
    int i;
    for (i = 0; i < 12; i++) s += fw_uniform(state);
    return s - VMM_R(6.0);
}

vmm_status fw_stub_init(fw_stub *s)
{
    vmm_status st = fw_wpcc_system(&s->truth);
    int i;
    if (st != VMM_OK) return st;
    for (i = 0; i < VMM_NX; i++) s->x[i] = VMM_R(0.0);
    s->x[VMM_U] = VMM_R(0.96177);
    s->c.delta = VMM_R(0.0);
    s->c.thrust = VMM_R(10.85);
    s->c.rev = VMM_R(0.0);
    s->zig_sign = 1;
    s->rng = 2463534242UL;
    s->k = 0;
    return VMM_OK;
}

vmm_status fw_stub_measure(fw_stub *s, vmm_real *y, vmm_controls *c)
{
    const vmm_real h = VMM_R(1.0) / (vmm_real)FW_RATE_HZ;
    const vmm_real a = VMM_DEG2RAD(VMM_R(20.0)), rate = VMM_DEG2RAD(VMM_R(14.9)) * h;
    const vmm_real target = (vmm_real)s->zig_sign * a;
    vmm_status st;

    /* 20/20 zigzag after a 2 s straight approach; delta > 0 turns to port (psi decreases). */
    if (s->k >= 2u * FW_RATE_HZ) {
        if (s->c.delta < target) s->c.delta = (s->c.delta + rate < target) ? s->c.delta + rate : target;
        else if (s->c.delta > target) s->c.delta = (s->c.delta - rate > target) ? s->c.delta - rate : target;
        if (s->zig_sign > 0 && s->x[VMM_PSI] < -a) s->zig_sign = -1;
        else if (s->zig_sign < 0 && s->x[VMM_PSI] > a) s->zig_sign = 1;
    }
    st = vmm_rk4_step(s->x, vmm_system_f, &s->truth, s->x, &s->c, h);
    if (st != VMM_OK) return st;
    s->k++;
    y[0] = s->x[VMM_X0] + VMM_R(0.0167) * fw_normal(&s->rng);
    y[1] = s->x[VMM_Y0] + VMM_R(0.0167) * fw_normal(&s->rng);
    y[2] = s->x[VMM_PSI] + VMM_DEG2RAD(VMM_R(0.167)) * fw_normal(&s->rng);
    *c = s->c;
    return VMM_OK;
}
