/* tools/sim_cli.c -- shared by cmd_simulate.c and cmd_predict.c. */
#include "sim_cli.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "vmm/host/io.h"
#include "opts.h"

#define DEG VMM_DEG_D

static int bad(const sim_cli *c, const char *fmt, const char *a, const char *b)
{
    fprintf(stderr, "vmm %s: ", c->cmd);
    fprintf(stderr, fmt, a, b);
    fprintf(stderr, " (see 'vmm help %s')\n", c->cmd);
    return 2;
}

/* The manoeuvre's syntax is a usage matter: an unknown kind or a malformed angle exits 2
 * naming the accepted forms (a replay file that cannot be read is bad input, 1, later). */
static int check_manoeuvre(const sim_cli *c)
{
    vmm_manoeuvre m;
    vmm_err err;
    const char *s = c->manoeuvre;
    if (!strncmp(s, "replay:", 7)) {
        if (!s[7]) return bad(c, "--manoeuvre '%s': expected replay:RUN.csv%s", s, "");
        return 0;
    }
    memset(&m, 0, sizeof m);
    err.msg[0] = '\0';
    if (vmm_manoeuvre_parse(&m, NULL, s, &err) != 0) return bad(c, "--manoeuvre: %s%s", err.msg, "");
    return 0;
}

int sim_cli_parse(sim_cli *c, int argc, char **argv, int allow_out, const char *help)
{
    const char *cmd = c->cmd;
    int integrator = 0, rc;
    const opt_spec common[] = {
        {"--ship", OPT_STR, &c->ship, NULL, 0, 0, NULL},
        {"--params", OPT_STR, &c->params, NULL, 0, 0, NULL},
        {"--manoeuvre", OPT_STR, &c->manoeuvre, NULL, 0, 0, NULL},
        {"--maneuver", OPT_STR, &c->manoeuvre, NULL, 0, 0, NULL},
        {"--integrator", OPT_CHOICE, &integrator, NULL, 0, 0, "cvode|rk4"},
        {"--speed", OPT_REAL, &c->speed, &c->have_speed, -HUGE_VAL, HUGE_VAL, NULL},
        {"--thrust", OPT_REAL, &c->thrust, &c->have_thrust, -HUGE_VAL, HUGE_VAL, NULL},
        {"--rev", OPT_REAL, &c->rev, &c->have_rev, -HUGE_VAL, HUGE_VAL, NULL},
        {"--rudder-rate", OPT_REAL, &c->rudder_rate, &c->have_rudder_rate, -HUGE_VAL, HUGE_VAL, NULL},
        {"--rudder-delay", OPT_REAL, &c->rudder_delay, &c->have_rudder_delay, 0, 5, NULL},
        {"--reaction", OPT_REAL, &c->reaction, &c->have_reaction, 0, 60, NULL},
        {"--dt", OPT_REAL, &c->dt, &c->have_dt, -HUGE_VAL, HUGE_VAL, NULL},
        {"--duration", OPT_REAL, &c->duration, &c->have_duration, -HUGE_VAL, HUGE_VAL, NULL},
        {"--rtol", OPT_REAL, &c->rtol, &c->have_rtol, -HUGE_VAL, HUGE_VAL, NULL},
        {"--step", OPT_REAL, &c->step, &c->have_step, -HUGE_VAL, HUGE_VAL, NULL},
        {"--seed", OPT_I64, &c->seed, &c->have_seed, 0, 9.2e18, NULL},
        OPT_END};
    const opt_spec sim_only[] = {{"--out", OPT_STR, &c->out, NULL, 0, 0, NULL},
                                 {"--noise-pos", OPT_REAL, &c->noise_pos, &c->have_noise, 0, HUGE_VAL, NULL},
                                 {"--noise-psi", OPT_REAL, &c->noise_psi, &c->have_noise, 0, HUGE_VAL, NULL},
                                 OPT_END};
    const opt_spec predict_only[] = {{"--plot", OPT_PICTURE, &c->plot, NULL, 0, 0, NULL},
                                     {"--monte-carlo", OPT_INT, &c->monte_carlo, NULL, 1, 1000000, NULL},
                                     OPT_END};
    const opt_spec *const tables[] = {common, allow_out ? sim_only : predict_only, NULL};
    memset(c, 0, sizeof *c);
    c->cmd = cmd;
    c->seed = 1;
    vmm_run_init(&c->replay);
    rc = opts_parse(cmd, help, tables, argc, argv, 1, NULL, 0);
    if (rc != OPTS_OK) return rc;
    c->integrator = integrator == 1 ? VMM_SIM_RK4 : VMM_SIM_CVODE;
    if (!c->ship) return bad(c, "--ship is required%s%s", "", "");
    if (!c->params) return bad(c, "--params is required%s%s", "", "");
    if (!c->manoeuvre)
        return bad(c, "--manoeuvre is required (turning:35, zigzag:20/20 or replay:RUN.csv)%s%s", "", "");
    if (check_manoeuvre(c)) return 2;
    if (allow_out && !c->out) return bad(c, "--out is required%s%s", "", "");
    if (c->have_thrust && c->have_rev) return bad(c, "--thrust and --rev exclude each other%s%s", "", "");
    if (c->have_speed && !(c->speed > (double)VMM_MIN_SPEED)) {
        char b[64];
        snprintf(b, sizeof b, "%g", c->speed);
        return bad(c, "option --speed %s: must be > %s m/s (the prime system is undefined at zero speed)", b,
                   "0.01");
    }
    if (c->have_rev && !(c->rev > 0)) return bad(c, "option --rev: must be > 0 1/s%s%s", "", "");
    if (c->have_rudder_rate && !(c->rudder_rate > 0))
        return bad(c, "option --rudder-rate: must be > 0 deg/s%s%s", "", "");
    if (c->have_dt && !(c->dt > 0)) return bad(c, "option --dt: must be > 0 s%s%s", "", "");
    if (c->have_duration && !(c->duration > 0)) return bad(c, "option --duration: must be > 0 s%s%s", "", "");
    if (c->have_rtol && !(c->rtol > 0 && c->rtol < 1))
        return bad(c, "option --rtol: must be in (0, 1)%s%s", "", "");
    if (c->have_step && !(c->step > 0)) return bad(c, "option --step: must be > 0 s%s%s", "", "");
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
        fprintf(stderr,
                "vmm %s: --rev needs a propeller model in the ship file %s "
                "(kt0 kt1 kt2, wake_c1_pos .. wake_c4_neg)\n",
                c->cmd, c->ship);
        return 1;
    }
    vmm_manoeuvre_default(&c->man, &c->shipd);
    if (vmm_manoeuvre_parse(&c->man, &c->replay, c->manoeuvre, &err) != 0) return fail(c, &err);
    /* replay: the run's own controls; the propeller model predicts the thrust from the run's rev
       when the ship has one and the run has a rev column (method.md sec. 5), unless --thrust */
    if (c->man.kind == VMM_MAN_REPLAY) {
        c->from_rev =
            c->have_rev || (!c->have_thrust && c->shipd.has_propeller && vmm_run_col(&c->replay, "rev") >= 0);
        if (c->from_rev && vmm_run_col(&c->replay, "rev") < 0) {
            fprintf(stderr, "vmm %s: %s has no column 'rev' (needed with --rev)\n", c->cmd,
                    c->man.replay_name);
            return 1;
        }
    } else {
        c->from_rev = c->have_rev;
    }
    if (c->have_rudder_delay) c->model.rudder_delay = (vmm_real)c->rudder_delay;
    st = vmm_system_init(&c->sys, &c->shipd, &c->model, c->from_rev ? VMM_THRUST_FROM_REV : VMM_THRUST_GIVEN);
    if (st != VMM_OK) {
        fprintf(stderr, "vmm %s: %s with %s: the model cannot be used (%s: mass matrix singular?)\n", c->cmd,
                c->params, c->ship, vmm_status_str(st));
        return 1;
    }
    if (c->have_speed) c->man.speed = c->speed;
    if (c->have_rudder_rate) c->man.rudder_rate = c->rudder_rate * DEG;
    if (c->have_dt) c->man.dt_out = c->dt;
    if (c->have_reaction) c->man.reaction = c->reaction;
    if (c->have_duration) c->man.duration = c->duration;
    if (c->have_thrust) {
        c->man.approach = VMM_APPROACH_THRUST;
        c->man.thrust = c->thrust;
    }
    if (c->have_rev) {
        c->man.approach = VMM_APPROACH_REV;
        c->man.rev = c->rev;
    }
    if (c->man.kind == VMM_MAN_REPLAY) c->man.approach = VMM_APPROACH_SOLVE; /* unused: the run's controls */
    vmm_sim_opts_default(&c->opts);
    c->opts.integrator = c->integrator;
    if (c->have_rtol) {
        c->opts.rtol = c->rtol;
        c->opts.atol = c->rtol * 1e-2;
    }
    if (c->have_step) c->opts.h = c->step;
    return 0;
}

void sim_cli_free(sim_cli *c)
{
    vmm_run_free(&c->replay);
}
