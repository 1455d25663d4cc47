/* tools/sim_cli.h -- option parsing and setup shared by `vmm simulate` and `vmm predict`. */
#ifndef VMM_TOOLS_SIM_CLI_H
#define VMM_TOOLS_SIM_CLI_H

#include <stdint.h>
#include "vmm/host/manoeuvre.h"

typedef struct sim_cli {
    const char *cmd;                                    /* "simulate" / "predict" for messages */
    const char *ship, *params, *manoeuvre, *out, *plot; /* plot: predict's --plot */
    double speed, thrust, rev, rudder_rate, dt, duration, noise_pos, noise_psi, rtol, step;
    int have_speed, have_thrust, have_rev, have_rudder_rate, have_dt, have_duration;
    double rudder_delay, reaction; /* [s] --rudder-delay (overrides the parameter file's), --reaction */
    int have_rudder_delay, have_reaction;
    int have_noise, have_seed, have_rtol, have_step;
    long long seed;  /* --seed, 0..9.2e18 */
    int monte_carlo; /* predict's --monte-carlo N (0: none) */
    int from_rev;    /* the system takes its thrust from the propeller model */
    vmm_sim_integrator integrator;
    /* set up by sim_cli_setup */
    vmm_ship shipd;
    vmm_model model;
    vmm_system sys;
    vmm_manoeuvre man;
    vmm_run replay;
    vmm_sim_opts opts;
} sim_cli;

/* Parses argv (argv[0] = command name) with the shared parser (opts.h). Returns 0, 1 for --help
 * (printed), or 2 after printing a usage error. allow_out: simulate's --out and noise options;
 * else predict's --plot and --monte-carlo. */
int sim_cli_parse(sim_cli *c, int argc, char **argv, int allow_out, const char *help);
/* Reads ship, params, manoeuvre; builds the system, manoeuvre and options. 0, or 1 after
 * printing the error. Call sim_cli_free afterwards in any case. */
int sim_cli_setup(sim_cli *c);
void sim_cli_free(sim_cli *c);

#endif
