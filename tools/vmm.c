/* tools/vmm.c -- `vmm COMMAND [options]`: dispatch to the subcommands. */
#include <signal.h>
#include <stdio.h>
#include <string.h>

#include "cmds.h"
#include "vmm/version.h"
#include "vmm/host/err.h"
#include "vmm/host/ofile.h"
#include "vmm/host/version.h"

typedef struct {
    const char *name;
    int (*fn)(int, char **);
    const char *help;
} cmd_entry;

static const cmd_entry cmds[] = {
    {"simulate", vmm_cmd_simulate, vmm_help_simulate},
    {"predict", vmm_cmd_predict, vmm_help_predict},
    {"brix", vmm_cmd_brix, vmm_help_brix},
    {"filter", vmm_cmd_filter, vmm_help_filter},
    {"identify", vmm_cmd_identify, vmm_help_identify},
    {"select", vmm_cmd_select, vmm_help_select},
    {"convert", vmm_cmd_convert, vmm_help_convert},
    {"propeller", vmm_cmd_propeller, vmm_help_propeller},
    {"bridge", vmm_cmd_bridge, vmm_help_bridge},
    {"lcm-replay", vmm_cmd_lcm_replay, vmm_help_lcm_replay},
    {"lcm-dump", vmm_cmd_lcm_dump, vmm_help_lcm_dump},
    {"plot", vmm_cmd_plot, vmm_help_plot},
    {"captive", vmm_cmd_captive, vmm_help_captive},
    {"cv", vmm_cmd_cv, vmm_help_cv},
};
#define NCMDS (sizeof cmds / sizeof cmds[0])

static void usage(FILE *f)
{
    size_t i;
    fprintf(f, "usage: vmm COMMAND [options]\n\n"
               "Identifies ship manoeuvring models (LVMM, AVMM, MAVMM) from trajectories and\n"
               "predicts manoeuvres. Commands:\n\n");
    for (i = 0; i < NCMDS; i++) fprintf(f, "%s\n", cmds[i].help);
    fprintf(f,
            "vmm help [COMMAND]\n    this text, or one command's (also: vmm COMMAND --help)\n"
            "vmm version, vmm --version\n    prints \"vmm %s\"\n\n"
            "Options take their value as '--name VALUE' or '--name=VALUE'; '--' ends the options;\n"
            "'-' as a run or parameter file name is standard input or output. Exit status: 0 done,\n"
            "1 bad input or failure, 2 usage error.\n",
            vmm_version());
}

/* Every command's result on standard output must have reached it: a write error there (a full
 * disk, /dev/full, a closed pipe) turns a success into exit 1 with a message, never exit 0. */
static int finish(const char *cmd, int rc)
{
    vmm_err err;
    if (vmm_stdout_check(&err) != 0 && rc == 0) { /* a failed command has said why already */
        fprintf(stderr, "vmm %s: %s\n", cmd, err.msg);
        return 1;
    }
    return rc;
}

/* An unknown command's name as a message shows it (control characters escaped, cut at size) */
static const char *shown(char *buf, size_t size, const char *name)
{
    (void)vmm_escape(buf, size, name);
    return buf;
}

static int dispatch(int argc, char **argv)
{
    char name[256];
    size_t i;
    if (argc < 2) {
        usage(stderr);
        return 2;
    }
    if (!strcmp(argv[1], "version") || !strcmp(argv[1], "--version")) {
        printf("vmm %s\n", vmm_version());
        return 0;
    }
    if (!strcmp(argv[1], "help") || !strcmp(argv[1], "--help") || !strcmp(argv[1], "-h")) {
        if (argc > 2) {
            for (i = 0; i < NCMDS; i++)
                if (!strcmp(argv[2], cmds[i].name)) {
                    printf("%s\n", cmds[i].help);
                    return 0;
                }
            fprintf(stderr, "vmm: unknown command '%s'\n", shown(name, sizeof name, argv[2]));
            return 2;
        }
        usage(stdout);
        return 0;
    }
    for (i = 0; i < NCMDS; i++)
        if (!strcmp(argv[1], cmds[i].name)) return cmds[i].fn(argc - 1, argv + 1);
    fprintf(stderr, "vmm: unknown command '%s' (try 'vmm help')\n", shown(name, sizeof name, argv[1]));
    return 2;
}

/* A reader that closes standard output early (vmm ... --out - | head) makes the writes fail
 * with EPIPE, which finish() reports as exit 1, instead of SIGPIPE killing vmm (status 141). A
 * handler, not SIG_IGN: a program vmm starts (gnuplot) gets the default action back at exec. */
static void on_sigpipe(int sig)
{
    (void)sig;
}

int main(int argc, char **argv)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_sigpipe;
    sa.sa_flags = SA_RESTART;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGPIPE, &sa, NULL);
    return finish(argc > 1 ? argv[1] : "", dispatch(argc, argv));
}
