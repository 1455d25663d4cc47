/* bench_sim: simulated seconds per wall-clock second for the wPCC 35 deg turning circle
 * (data/wpcc.ship + data/wpcc_mavmm.params, approach 0.96177 m/s, thrust 10.85 N, rudder rate
 * 14.9 deg/s, run to a 360 deg heading change, 0.01 s output into a track), by RK4 (h = 0.01 s)
 * and CVODE (Adams, rtol 1e-8, the default; also BDF and rtol 1e-10). *_metrics_only: the same without
 * the 0.01 s track (samples at start and end only: the cost of the integration alone).
 * Prints `name value unit`. */
#include <math.h>
#include <stdio.h>
#include <time.h>

#include "vmm/host/io.h"
#include "vmm/host/manoeuvre.h"

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int bench(const char *name, const vmm_system *sys, const vmm_sim_opts *o, int with_track)
{
    vmm_manoeuvre m;
    vmm_metrics met;
    vmm_run track;
    vmm_sim_stats st;
    vmm_err err;
    double t0, wall, simulated = 0;
    long reps = 0;
    vmm_run_init(&track);
    t0 = now();
    do {
        vmm_manoeuvre_default(&m, &sys->ship);
        m.rudder = 35 * VMM_PI_D / 180;
        m.speed = 0.96177;
        m.approach = VMM_APPROACH_THRUST;
        m.thrust = 10.85;
        m.rudder_rate = 14.9 * VMM_PI_D / 180;
        if (!with_track) m.dt_out = 1e6; /* samples at the start and the end only */
        if (vmm_manoeuvre_run(&met, &track, sys, &m, o, &st, &err) != 0) {
            fprintf(stderr, "bench_sim: %s\n", err.msg);
            return -1;
        }
        simulated += VMM_RUN_AT(&track, track.n - 1, 0);
        reps++;
        wall = now() - t0;
    } while (wall < 0.5 || reps < 3);
    printf("%s%s_sim_per_wall %.0f x\n", name, with_track ? "" : "_metrics_only", simulated / wall);
    if (with_track) {
        printf("%s_steps %ld steps\n", name, st.steps);
        printf("%s_fevals %ld evals\n", name, st.fevals);
        printf("%s_advance %.9f m\n", name, met.advance);
        printf("%s_tactical_diameter %.9f m\n", name, met.tactical_diameter);
    }
    vmm_run_free(&track);
    return 0;
}

int main(void)
{
    vmm_ship ship;
    vmm_model model;
    vmm_system sys;
    vmm_sim_opts o;
    vmm_err err;
    if (vmm_ship_read(&ship, "data/wpcc.ship", &err) != 0 ||
        vmm_params_read(&model, &ship, "data/wpcc_mavmm.params", &err) != 0) {
        fprintf(stderr, "bench_sim: %s\n", err.msg);
        return 1;
    }
    if (vmm_system_init(&sys, &ship, &model, VMM_THRUST_GIVEN) != VMM_OK) return 1;
    vmm_sim_opts_default(&o);
    o.integrator = VMM_SIM_RK4;
    if (bench("tc_rk4", &sys, &o, 1) || bench("tc_rk4", &sys, &o, 0)) return 1;
    vmm_sim_opts_default(&o);
    if (bench("tc_cvode", &sys, &o, 1) || bench("tc_cvode", &sys, &o, 0)) return 1;
    o.lmm = VMM_SIM_BDF;
    if (bench("tc_cvode_bdf", &sys, &o, 1) || bench("tc_cvode_bdf", &sys, &o, 0)) return 1;
    vmm_sim_opts_default(&o);
    o.rtol = 1e-10;
    o.atol = 1e-12;
    if (bench("tc_cvode_rtol1e-10", &sys, &o, 1) || bench("tc_cvode_rtol1e-10", &sys, &o, 0)) return 1;
    o.lmm = VMM_SIM_BDF;
    if (bench("tc_cvode_bdf_rtol1e-10", &sys, &o, 1) || bench("tc_cvode_bdf_rtol1e-10", &sys, &o, 0))
        return 1;
    return 0;
}
