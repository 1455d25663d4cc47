/* tools/cmd_captive.c -- `vmm captive`: a model's forces at the conditions of static captive
 * tests against the measured ones (vmm/host/captive.h). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cmds.h"
#include "vmm/host/captive.h"
#include "vmm/host/io.h"

const char vmm_help_captive[] =
    "vmm captive --ship S --params P CAPTIVE.csv [--open-water CSV] [--thrust auto|model|measured]\n"
    "            [--no-table]\n"
    "    predicts the model's total prime forces X' Y' N' at every static captive test of\n"
    "    CAPTIVE.csv (u = U cos beta, v = -U sin beta, r = 0, the test's rudder angle and thrust)\n"
    "    and prints a table (measured and predicted) and the lines rms_error_X_rel,\n"
    "    rms_error_Y_rel, rms_error_N_rel: the RMS error over the RMS measured force per dof.\n"
    "      --open-water CSV   the open-water curve of the propeller used in the captive tests\n"
    "                         (J, Kt columns): its quadratic K_T fit replaces the ship's kt0 kt1\n"
    "                         kt2 (the wake model of the ship is kept)\n"
    "      --thrust SRC       auto (default): the ship's propeller model at the test's rps when\n"
    "                         the ship has one, else the measured TX'; model; measured (TX')\n"
    "      --no-table         only the three rms_error lines";

static int usage_err(const char *msg, const char *arg)
{
    fprintf(stderr, "vmm captive: %s%s%s\n(see vmm help captive)\n", msg, arg ? " " : "", arg ? arg : "");
    return 2;
}

int vmm_cmd_captive(int argc, char **argv)
{
    const char *ship_path = NULL, *params = NULL, *table = NULL, *ow_path = NULL;
    int i, show = 1, rc = 1;
    vmm_captive_thrust src = VMM_CAPTIVE_THRUST_AUTO;
    vmm_ship ship;
    vmm_model model;
    vmm_captive *c = NULL;
    double *pred = NULL, rel[3];
    vmm_err err = {{0}};
    for (i = 1; i < argc; i++) {
        const char *a = argv[i];
        int has = i + 1 < argc;
        if (!strcmp(a, "--ship") && has) ship_path = argv[++i];
        else if (!strcmp(a, "--params") && has) params = argv[++i];
        else if (!strcmp(a, "--open-water") && has) ow_path = argv[++i];
        else if (!strcmp(a, "--no-table")) show = 0;
        else if (!strcmp(a, "--thrust") && has) {
            const char *v = argv[++i];
            if (!strcmp(v, "auto")) src = VMM_CAPTIVE_THRUST_AUTO;
            else if (!strcmp(v, "model")) src = VMM_CAPTIVE_THRUST_MODEL;
            else if (!strcmp(v, "measured")) src = VMM_CAPTIVE_THRUST_MEASURED;
            else return usage_err("--thrust: expected auto, model or measured, got", v);
        } else if (a[0] == '-' && a[1] == '-') return usage_err("unknown option or missing value:", a);
        else if (!table) table = a;
        else return usage_err("one captive table only; extra argument", a);
    }
    if (!ship_path) return usage_err("--ship is required", NULL);
    if (!params) return usage_err("--params is required", NULL);
    if (!table) return usage_err("no captive table given", NULL);
    c = malloc(sizeof *c);
    if (!c) {
        fprintf(stderr, "vmm captive: out of memory\n");
        return 1;
    }
    if (vmm_ship_read(&ship, ship_path, &err) || vmm_params_read(&model, &ship, params, &err)) goto done;
    if (vmm_captive_read(c, table, &err)) goto done;
    if (ow_path && vmm_captive_open_water(c, ow_path, &err)) goto done;
    pred = malloc(3 * c->n * sizeof *pred);
    if (!pred) {
        vmm_err_set(&err, "out of memory");
        goto done;
    }
    if (vmm_captive_predict(pred, rel, c, &ship, &model, src, &err)) goto done;
    vmm_captive_fprint(stdout, c, pred, rel, show);
    rc = 0;
done:
    if (rc) fprintf(stderr, "vmm captive: %s\n", err.msg);
    free(pred);
    free(c);
    return rc;
}
