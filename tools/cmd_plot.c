/* tools/cmd_plot.c -- `vmm plot KIND RUN.csv... --out FILE.svg|.png [options]`. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cmds.h"
#include "opts.h"
#include "vmm/host/plot.h"
#include "vmm/host/run.h"
#include "vmm/host/io.h"

const char vmm_help_plot[] =
    "vmm plot KIND RUN.csv... --out FILE.svg|FILE.png [options]\n"
    "    draws run files with gnuplot (Debian package gnuplot-nox); the gnuplot script with the\n"
    "    data is kept next to the picture (FILE.gp) for restyling. KIND:\n"
    "      track       y0 (east) across, x0 (north) up, equal scale, ship outline every N s\n"
    "      timeseries  psi, r, delta, u, v against time, one panel each (angles in degrees)\n"
    "      compare     MEASURED.csv SIM.csv...: tracks and time series overlaid\n"
    "      filter      [MEASURED.csv] FILTERED.csv: measured and smoothed x0 y0 psi with the\n"
    "                  +-2 sigma band, and the innovations (output of vmm filter)\n"
    "      montecarlo  MC.csv (columns x0 y0 psi... nominal, x0_mcK y0_mcK psi_mcK... realisation K)\n"
    "                  or NOMINAL.csv REAL1.csv...: realisations' band around the nominal\n"
    "    --out FILE          picture, .svg or .png (required)\n"
    "    --label NAME        legend name of the next run, in order (repeatable; default file name)\n"
    "    --measured RUN.csv  montecarlo: a measured run to overlay\n"
    "    --ship S.ship       hull outline length L and beam B from the ship file (and L and\n"
    "                        the scale for the IMO limits on turning circles and zigzags)\n"
    "    --length L --beam B hull outline size [m] (default: --ship, else a tenth of the track\n"
    "                        extent and B = 0.18 L)\n"
    "    --outline-every S   seconds between ship outlines (default: about ten; 0 none)\n"
    "    --title TEXT        picture title\n"
    "    --size WxH          picture size in pixels\n"
    "    --script-only       write FILE.gp without running gnuplot\n"
    "    The picture and script names go to standard error.\n"
    "    Options take their value as '--name VALUE' or '--name=VALUE'; -h, --help: this text";

int vmm_cmd_plot(int argc, char **argv)
{
    vmm_plot_kind kind;
    vmm_plot_opts o;
    vmm_err err = VMM_ERR_INIT;
    const char *out = NULL, *measured = NULL, *ship = NULL;
    const char **paths, **labels;
    size_t np = 0, nl = 0;
    int rc = 1, script_only = 0, have_length = 0, have_beam = 0, have_every = 0;
    vmm_run mrun;
    vmm_plot_input min;
    double length = 0, beam = 0, every = 0;
    const char *size = NULL, *title = NULL;
    opt_list pos = {NULL, 0}, lab = {NULL, 0};
    const opt_spec spec[] = {
        {"--out", OPT_STR, &out, NULL, 0, 0, NULL},
        {"--label", OPT_LIST, &lab, NULL, 0, 0, NULL},
        {"--measured", OPT_STR, &measured, NULL, 0, 0, NULL},
        {"--title", OPT_STR, &title, NULL, 0, 0, NULL},
        {"--ship", OPT_STR, &ship, NULL, 0, 0, NULL},
        {"--length", OPT_REAL, &length, &have_length, 0, HUGE_VAL, NULL},
        {"--beam", OPT_REAL, &beam, &have_beam, 0, HUGE_VAL, NULL},
        {"--outline-every", OPT_REAL, &every, &have_every, 0, HUGE_VAL, NULL},
        {"--size", OPT_STR, &size, NULL, 0, 0, NULL},
        {"--script-only", OPT_FLAG, &script_only, NULL, 0, 0, NULL},
        OPT_END};
    const opt_spec *const tables[] = {spec, NULL};

    if (argc < 2) return opts_usage("plot", "KIND is required (track, timeseries, compare, filter, montecarlo)");
    if (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h")) {
        printf("%s\n", vmm_help_plot);
        return 0;
    }
    if (vmm_plot_kind_parse(&kind, argv[1])) {
        if (argv[1][0] == '-' && argv[1][1]) {
            int i;
            for (i = 1; i < argc && strcmp(argv[i], "--"); i++)
                if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
                    printf("%s\n", vmm_help_plot);
                    return 0;
                }
            return opts_usage("plot", "KIND comes first: vmm plot KIND RUN.csv... (track, timeseries, compare, "
                                      "filter, montecarlo)");
        }
        return opts_usage("plot", "unknown kind '%s' (track, timeseries, compare, filter, montecarlo)", argv[1]);
    }
    vmm_plot_opts_init(&o);
    vmm_run_init(&mrun);
    if (opts_list_alloc(&pos, "plot", argc) || opts_list_alloc(&lab, "plot", argc)) {
        opts_list_free(&pos);
        return 1;
    }
    paths = pos.v;
    labels = lab.v;
    rc = opts_parse("plot", vmm_help_plot, tables, argc, argv, 2, &pos, 0);
    np = (size_t)pos.n;
    nl = (size_t)lab.n;
    if (rc) {
        rc = rc == OPTS_HELP ? 0 : 2;
        goto done;
    }
    rc = 1;
    if (script_only) o.script_only = 1;
    if (title) o.title = title;
    if (have_length) {
        if (!(length > 0)) {
            opts_usage("plot", "option --length '%g': must be positive", length);
            goto done_usage;
        }
        o.L = length;
    }
    if (have_beam) {
        if (!(beam > 0)) {
            opts_usage("plot", "option --beam '%g': must be positive", beam);
            goto done_usage;
        }
        o.B = beam;
    }
    if (have_every) o.outline_every = every == 0 ? -1 : every;
    if (size) {
        int w, h;
        char c;
        if (sscanf(size, "%dx%d%c", &w, &h, &c) != 2 || w < 50 || h < 50 || w > 20000 || h > 20000) {
            opts_usage("plot", "option --size '%s': expected WIDTHxHEIGHT in pixels (50..20000)", size);
            goto done_usage;
        }
        o.width = w;
        o.height = h;
    }
    if (!out) {
        fprintf(stderr, "vmm plot: --out FILE.svg|FILE.png is required\n");
        goto done_usage;
    }
    if (opts_is_stdio(out)) {
        opts_usage("plot", "--out -: the picture needs a file name (FILE.svg or FILE.png, the script beside it)");
        goto done_usage;
    }
    if (np == 0) {
        fprintf(stderr, "vmm plot: no run files given\n");
        goto done_usage;
    }
    if (nl > np) {
        fprintf(stderr, "vmm plot: %zu labels for %zu run files\n", nl, np);
        goto done_usage;
    }
    if (ship) {
        vmm_ship sh;
        if (vmm_ship_read(&sh, ship, &err)) {
            fprintf(stderr, "vmm plot: %s\n", err.msg);
            goto done;
        }
        if (!(o.L > 0)) o.L = (double)sh.L;
        if (!(o.B > 0)) o.B = (double)sh.B;
        o.lambda = (double)sh.lambda; /* the IMO L/V of zigzags at full scale */
    }
    if (measured) {
        if (kind != VMM_PLOT_MONTECARLO) {
            fprintf(stderr, "vmm plot: --measured is for kind montecarlo (compare and filter take the measured run first)\n");
            goto done_usage;
        }
        if (vmm_run_read(&mrun, measured, &err)) {
            fprintf(stderr, "vmm plot: %s\n", err.msg);
            goto done;
        }
        min.run = &mrun;
        min.path = measured;
        min.label = NULL;
        o.measured = &min;
    }
    if (vmm_plot_files(kind, paths, labels, np, out, &o, &err)) {
        fprintf(stderr, "vmm plot: %s\n", err.msg);
    } else {
        char script[4096];
        if (vmm_plot_script_path(script, sizeof script, out, &err) == 0)
            fprintf(stderr, "%s %s\nscript %s\n", o.script_only ? "(not drawn)" : "picture", out, script);
        rc = 0;
    }
    goto done;
done_usage:
    rc = 2;
done:
    vmm_run_free(&mrun);
    opts_list_free(&pos);
    opts_list_free(&lab);
    return rc;
}
