/* tools/sim_cli.c -- shared by cmd_simulate.c and cmd_predict.c. */
#include "sim_cli.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "vmm/host/io.h"

#define DEG VMM_DEG_D

static int bad(const sim_cli *c, const char *fmt, const char *a, const char *b)
{
    fprintf(stderr, "vmm %s: ", c->cmd);
    fprintf(stderr, fmt, a, b);
    fprintf(stderr, " (see 'vmm help %s')\n", c->cmd);
    return 2;
}

static int num(const sim_cli *c, double *v, const char *opt, const char *s)
{
    char *e;
    errno = 0;
    *v = strtod(s, &e);
    if (e == s || *e || errno || !isfinite(*v)) return bad(c, "option %s '%s': expected a finite number", opt, s);
    return 0;
}

int sim_cli_parse(sim_cli *c, int argc, char **argv, int allow_out, const char *help)
{
    int i;
    const char *cmd = c->cmd;
    memset(c, 0, sizeof *c);
    c->cmd = cmd;
    c->seed = 1;
    c->integrator = VMM_SIM_CVODE;
    vmm_run_init(&c->replay);
    for (i = 1; i < argc; i++) {
        const char *o = argv[i], *v;
        double *dst = NULL;
        int *flag = NULL;
        if (!strcmp(o, "--help") || !strcmp(o, "-h")) {
            printf("%s\n", help);
            return 1;
        }
        if (strncmp(o, "--", 2) != 0) return bad(c, "unexpected argument '%s'%s", o, "");
        if (i + 1 >= argc) return bad(c, "option %s needs a value%s", o, "");
        v = argv[++i];
        if (!strcmp(o, "--ship")) { c->ship = v; continue; }
        if (!strcmp(o, "--params")) { c->params = v; continue; }
        if (!strcmp(o, "--manoeuvre") || !strcmp(o, "--maneuver")) { c->manoeuvre = v; continue; }
        if (!strcmp(o, "--integrator")) {
            if (!strcmp(v, "cvode")) c->integrator = VMM_SIM_CVODE;
            else if (!strcmp(v, "rk4")) c->integrator = VMM_SIM_RK4;
            else return bad(c, "option --integrator '%s': expected cvode or rk4%s", v, "");
            continue;
        }
        if (allow_out && !strcmp(o, "--out")) { c->out = v; continue; }
        if (allow_out && !strcmp(o, "--seed")) {
            char *e;
            errno = 0;
            if (*v == '-' || !*v) return bad(c, "option --seed '%s': expected a whole number >= 0%s", v, "");
            c->seed = (uint64_t)strtoull(v, &e, 10);
            if (*e || errno) return bad(c, "option --seed '%s': expected a whole number >= 0%s", v, "");
            c->have_seed = 1;
            continue;
        }
        if (!strcmp(o, "--speed")) { dst = &c->speed; flag = &c->have_speed; }
        else if (!strcmp(o, "--thrust")) { dst = &c->thrust; flag = &c->have_thrust; }
        else if (!strcmp(o, "--rev")) { dst = &c->rev; flag = &c->have_rev; }
        else if (!strcmp(o, "--rudder-rate")) { dst = &c->rudder_rate; flag = &c->have_rudder_rate; }
        else if (!strcmp(o, "--dt")) { dst = &c->dt; flag = &c->have_dt; }
        else if (!strcmp(o, "--duration")) { dst = &c->duration; flag = &c->have_duration; }
        else if (!strcmp(o, "--rtol")) { dst = &c->rtol; flag = &c->have_rtol; }
        else if (!strcmp(o, "--step")) { dst = &c->step; flag = &c->have_step; }
        else if (allow_out && !strcmp(o, "--noise-pos")) { dst = &c->noise_pos; flag = &c->have_noise; }
        else if (allow_out && !strcmp(o, "--noise-psi")) { dst = &c->noise_psi; flag = &c->have_noise; }
        else return bad(c, "unknown option '%s'%s", o, "");
        if (num(c, dst, o, v) != 0) return 2;
        *flag = 1;
    }
    if (!c->ship) return bad(c, "--ship is required%s%s", "", "");
    if (!c->params) return bad(c, "--params is required%s%s", "", "");
    if (!c->manoeuvre) return bad(c, "--manoeuvre is required (turning:35, zigzag:20/20 or replay:RUN.csv)%s%s", "", "");
    if (allow_out && !c->out) return bad(c, "--out is required%s%s", "", "");
    if (c->have_thrust && c->have_rev) return bad(c, "--thrust and --rev exclude each other%s%s", "", "");
    if (c->have_speed && !(c->speed > (double)VMM_MIN_SPEED)) {
        char b[64];
        snprintf(b, sizeof b, "%g", c->speed);
        return bad(c, "option --speed %s: must be > %s m/s (the prime system is undefined at zero speed)", b, "0.01");
    }
    if (c->have_rev && !(c->rev > 0)) return bad(c, "option --rev: must be > 0 1/s%s%s", "", "");
    if (c->have_rudder_rate && !(c->rudder_rate > 0)) return bad(c, "option --rudder-rate: must be > 0 deg/s%s%s", "", "");
    if (c->have_dt && !(c->dt > 0)) return bad(c, "option --dt: must be > 0 s%s%s", "", "");
    if (c->have_duration && !(c->duration > 0)) return bad(c, "option --duration: must be > 0 s%s%s", "", "");
    if (c->have_rtol && !(c->rtol > 0 && c->rtol < 1)) return bad(c, "option --rtol: must be in (0, 1)%s%s", "", "");
    if (c->have_step && !(c->step > 0)) return bad(c, "option --step: must be > 0 s%s%s", "", "");
    if (c->noise_pos < 0 || c->noise_psi < 0) return bad(c, "options --noise-pos/--noise-psi: must be >= 0%s%s", "", "");
    return 0;
}

static int fail(const sim_cli *c, const vmm_err *err)
{
    fprintf(stderr, "vmm %s: %s\n", c->cmd, err->msg);
    return 1;
}

int sim_cli_setup(sim_cli *c)
{
    vmm_err err;
    vmm_status st;
    err.msg[0] = '\0';
    if (vmm_ship_read(&c->shipd, c->ship, &err) != 0) return fail(c, &err);
    if (vmm_params_read(&c->model, &c->shipd, c->params, &err) != 0) return fail(c, &err);
    if (c->have_rev && !c->shipd.has_propeller) {
        fprintf(stderr, "vmm %s: --rev needs a propeller model in the ship file %s "
                "(kt0 kt1 kt2, wake_c1_pos .. wake_c4_neg)\n", c->cmd, c->ship);
        return 1;
    }
    vmm_manoeuvre_default(&c->man, &c->shipd);
    if (vmm_manoeuvre_parse(&c->man, &c->replay, c->manoeuvre, &err) != 0) return fail(c, &err);
    /* replay: the run's own controls; the propeller model predicts the thrust from the run's rev
       when the ship has one and the run has a rev column (method.md sec. 5), unless --thrust */
    if (c->man.kind == VMM_MAN_REPLAY) {
        c->from_rev = c->have_rev || (!c->have_thrust && c->shipd.has_propeller && vmm_run_col(&c->replay, "rev") >= 0);
        if (c->from_rev && vmm_run_col(&c->replay, "rev") < 0) {
            fprintf(stderr, "vmm %s: %s has no column 'rev' (needed with --rev)\n", c->cmd, c->man.replay_name);
            return 1;
        }
    } else {
        c->from_rev = c->have_rev;
    }
    st = vmm_system_init(&c->sys, &c->shipd, &c->model, c->from_rev ? VMM_THRUST_FROM_REV : VMM_THRUST_GIVEN);
    if (st != VMM_OK) {
        fprintf(stderr, "vmm %s: %s with %s: the model cannot be used (%s: mass matrix singular?)\n",
                c->cmd, c->params, c->ship, vmm_status_str(st));
        return 1;
    }
    if (c->have_speed) c->man.speed = c->speed;
    if (c->have_rudder_rate) c->man.rudder_rate = c->rudder_rate * DEG;
    if (c->have_dt) c->man.dt_out = c->dt;
    if (c->have_duration) c->man.duration = c->duration;
    if (c->have_thrust) { c->man.approach = VMM_APPROACH_THRUST; c->man.thrust = c->thrust; }
    if (c->have_rev) { c->man.approach = VMM_APPROACH_REV; c->man.rev = c->rev; }
    if (c->man.kind == VMM_MAN_REPLAY) c->man.approach = VMM_APPROACH_SOLVE; /* unused: the run's controls */
    vmm_sim_opts_default(&c->opts);
    c->opts.integrator = c->integrator;
    if (c->have_rtol) { c->opts.rtol = c->rtol; c->opts.atol = c->rtol * 1e-2; }
    if (c->have_step) c->opts.h = c->step;
    return 0;
}

void sim_cli_free(sim_cli *c)
{
    vmm_run_free(&c->replay);
}
