/* tools/cmd_plot.c -- `vmm plot KIND RUN.csv... --out FILE.svg|.png [options]`. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cmds.h"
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
    "    --ship S.ship       hull outline length L and beam B from the ship file\n"
    "    --length L --beam B hull outline size [m] (default: --ship, else a tenth of the track\n"
    "                        extent and B = 0.18 L)\n"
    "    --outline-every S   seconds between ship outlines (default: about ten; 0 none)\n"
    "    --title TEXT        picture title\n"
    "    --size WxH          picture size in pixels\n"
    "    --script-only       write FILE.gp without running gnuplot";

static int num_arg(double *v, const char *opt, const char *s)
{
    char *end;
    *v = strtod(s, &end);
    if (end == s || *end) {
        fprintf(stderr, "vmm plot: %s: '%s' is not a number\n", opt, s);
        return -1;
    }
    return 0;
}

int vmm_cmd_plot(int argc, char **argv)
{
    vmm_plot_kind kind;
    vmm_plot_opts o;
    vmm_err err = VMM_ERR_INIT;
    const char *out = NULL, *measured = NULL, *ship = NULL;
    const char **paths, **labels;
    size_t np = 0, nl = 0;
    int i, rc = 1;
    vmm_run mrun;
    vmm_plot_input min;
    double v;

    if (argc < 2 || !strcmp(argv[1], "--help") || !strcmp(argv[1], "-h")) {
        fprintf(argc < 2 ? stderr : stdout, "usage: %s\n", vmm_help_plot);
        return argc < 2 ? 2 : 0;
    }
    if (vmm_plot_kind_parse(&kind, argv[1])) {
        fprintf(stderr, "vmm plot: unknown kind '%s' (track, timeseries, compare, filter, montecarlo)\n", argv[1]);
        return 2;
    }
    vmm_plot_opts_init(&o);
    vmm_run_init(&mrun);
    paths = calloc((size_t)argc, sizeof *paths);
    labels = calloc((size_t)argc, sizeof *labels);
    if (!paths || !labels) {
        free(paths);
        free(labels);
        fprintf(stderr, "vmm plot: out of memory\n");
        return 1;
    }
    for (i = 2; i < argc; i++) {
        const char *a = argv[i];
        int has = i + 1 < argc;
        if (a[0] != '-' || a[1] == '\0') {
            paths[np++] = a;
            continue;
        }
        if (!strcmp(a, "--script-only")) {
            o.script_only = 1;
            continue;
        }
        if (!has) {
            fprintf(stderr, "vmm plot: %s needs a value\n", a);
            goto done_usage;
        }
        if (!strcmp(a, "--out")) out = argv[++i];
        else if (!strcmp(a, "--label")) labels[nl++] = argv[++i];
        else if (!strcmp(a, "--measured")) measured = argv[++i];
        else if (!strcmp(a, "--title")) o.title = argv[++i];
        else if (!strcmp(a, "--ship")) ship = argv[++i];
        else if (!strcmp(a, "--length")) {
            if (num_arg(&v, a, argv[++i]) || !(v > 0)) goto bad_value;
            o.L = v;
        } else if (!strcmp(a, "--beam")) {
            if (num_arg(&v, a, argv[++i]) || !(v > 0)) goto bad_value;
            o.B = v;
        } else if (!strcmp(a, "--outline-every")) {
            if (num_arg(&v, a, argv[++i]) || v < 0) goto bad_value;
            o.outline_every = v == 0 ? -1 : v;
        } else if (!strcmp(a, "--size")) {
            int w, h;
            char c;
            if (sscanf(argv[++i], "%dx%d%c", &w, &h, &c) != 2 || w < 50 || h < 50 || w > 20000 || h > 20000) {
                fprintf(stderr, "vmm plot: --size: '%s' is not WIDTHxHEIGHT in pixels\n", argv[i]);
                goto done_usage;
            }
            o.width = w;
            o.height = h;
        } else {
            fprintf(stderr, "vmm plot: unknown option '%s' (try 'vmm help plot')\n", a);
            goto done_usage;
        }
    }
    if (!out) {
        fprintf(stderr, "vmm plot: --out FILE.svg|FILE.png is required\n");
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
            printf("%s %s\nscript %s\n", o.script_only ? "(not drawn)" : "picture", out, script);
        rc = 0;
    }
    goto done;
bad_value:
    fprintf(stderr, "vmm plot: %s: bad value '%s' (must be positive)\n", argv[i - 1], argv[i]);
done_usage:
    rc = 2;
done:
    vmm_run_free(&mrun);
    free(paths);
    free(labels);
    return rc;
}
