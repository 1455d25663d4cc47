/* Bad input: every file in tests/bad/ is malformed in one way. Each must give an error naming the
 * file, the line (where there is one) and the field, through the library readers; the ones a
 * command can read must make the `vmm` program exit non-zero without crashing (status < 128)
 * and print the same file name (`vmm convert` for run and HSVA files, `vmm brix` for ship files,
 * `vmm predict` for parameter files; the last two are skipped, saying so, until they run). Every fixture in tests/bad/ must be listed here (checked). */
#include "testutil.h"

#include <dirent.h>
#include <stdio.h>
#include <string.h>

#include "vmm/host/captive.h"
#include "vmm/host/filter.h"
#include "vmm/host/hsva.h"
#include "vmm/host/io.h"
#include "vmm/host/run.h"

enum kind { SHIP, PARAMS, RUN, RUN_REQ, HSVA, SETTINGS, CAPTIVE };

typedef struct {
    const char *file; /* in tests/bad/ */
    enum kind kind;
    const char *frag[4]; /* message fragments, after "tests/bad/FILE" */
} bad_case;

/* The columns a consumer of a run (filter, identify) requires, interfaces.md. */
static const char *const required[] = {"time", "x0", "y0", "psi", "delta", NULL};

static const bad_case cases[] = {
    /* ship files */
    {"ship_missing_field.ship", SHIP, {"field 'm'", "missing"}},
    {"ship_unknown_name.ship", SHIP, {":1:1:", "field 'Lpp'", "unknown name"}},
    {"ship_nan.ship", SHIP, {":2:", "field 'B'", "NaN"}},
    {"ship_text_number.ship", SHIP, {":3:", "field 'T'", "not a number", "'deep'"}},
    {"ship_empty.ship", SHIP, {":1:", "empty ship file"}},
    {"ship_zero_L.ship", SHIP, {":1:", "field 'L'", "positive", "zero"}},
    {"ship_negative_m.ship", SHIP, {":6:", "field 'm'", "negative"}},
    {"ship_zero_speed.ship", SHIP, {":17:", "field 'speed'", "positive"}},
    {"ship_duplicate.ship", SHIP, {":19:", "field 'L'", "duplicate", "line 1"}},
    {"ship_partial_propeller.ship", SHIP, {"field 'kt2'", "missing", "all or none", "line 19"}},
    {"ship_trailing_text.ship", SHIP, {":11:", "field 'D'", "unexpected text", "'m'"}},
    {"ship_overflow.ship", SHIP, {":13:", "field 'x_r'", "out of range"}},
    {"ship_binary.ship", SHIP, {":2:", "NUL"}},
    {"ship_long_line.ship", SHIP, {":19:1:", "unknown name", "'rudder_rate_xxxxx", "..."}},
    /* plausibility bounds (README, "Bad input") */
    {"ship_huge_mass.ship", SHIP, {":8:", "field 'm'", "implausible: m / (rho volume) = 2.26", "[0.5, 2]"}},
    {"ship_implausible_inertia.ship", SHIP, {":9:", "field 'I_z'", "I_z / (m L^2) = 90171", "[0.001, 1]"}},
    {"ship_beam_over_length.ship", SHIP, {":4:", "field 'B'", "B / L = 1.59", "[0, 1]"}},
    /* ESC and BEL from the file are escaped in the message */
    {"ship_control_bytes.ship", SHIP, {":2:1:", "field 'B\\x1b[2J\\x07'", "unknown name"}},
    /* parameter files (with data/wpcc.ship) */
    {"params_unknown_model.params", PARAMS, {":1:", "field 'model'", "unknown model 'mmg'"}},
    {"params_unknown_name.params", PARAMS, {":3:1:", "field 'Xuuu'", "unknown coefficient"}},
    {"params_bad_se.params", PARAMS, {":2:", "field 'Xu'", "standard error", "'big'"}},
    {"params_negative_se.params", PARAMS, {":2:", "field 'Xu'", "standard error", "negative"}},
    {"params_fixed_conflict.params", PARAMS, {":3:", "field 'Xthrust'", "fixed", "0.883"}},
    {"params_tied_conflict.params", PARAMS, {":3:", "field 'Ydelta'", "tied", "Ndelta"}},
    {"params_no_model.params", PARAMS, {":2:", "field 'model'", "first line", "'Xu'"}},
    {"params_inf.params", PARAMS, {":3:", "field 'Xuu'", "infinite"}},
    {"params_duplicate.params", PARAMS, {":3:", "field 'Xu'", "duplicate", "line 2"}},
    {"params_empty.params", PARAMS, {":1:", "field 'model'", "missing"}},
    /* custom models' term lists */
    {"params_unknown_term.params", PARAMS, {":4:19:", "field 'Yvvq'", "unknown term"}},
    {"params_duplicate_term.params", PARAMS, {":4:13:", "field 'Yvvv'", "duplicate term", "line 3"}},
    {"params_term_not_in_catalogue.params",
     PARAMS,
     {":2:22:", "field 'Xvvv'", "not in the catalogue", "Xvvvv"}},
    {"params_term_not_listed.params", PARAMS, {":4:1:", "field 'Yvvv'", "not among", "'terms' line"}},
    /* the AVMM's 24 Y/N monomials and an even-degree 25th (Nv, Nr are the pairs of Yv, Yr) */
    {"params_too_many_terms.params", PARAMS, {":6:13:", "field 'Nrr'", "too many terms", "at most 24"}},
    {"params_huge_added_mass.params", PARAMS, {":2:7:", "field 'Yvdot'", "implausible", "below 1000"}},
    {"params_negative_effective_mass.params",
     PARAMS,
     {":3:", "field 'Yvdot'", "m' - Yvdot' must be positive", "m' - Yvdot' = -0.49"}},
    {"params_huge_coefficient.params", PARAMS, {":2:4:", "field 'Xu'", "|-5000| must be below 1000"}},
    /* run files */
    {"run_header_only.csv", RUN, {":1:", "header only"}},
    {"run_nonmonotonic.csv", RUN, {":4:", "column 'time'", "increase strictly", "line 3"}},
    {"run_duplicate_time.csv", RUN, {":4:", "column 'time'", "repeats"}},
    {"run_wrong_field_count.csv", RUN, {":3:", "wrong number of fields: 5", "6 columns"}},
    {"run_duplicate_column.csv", RUN, {":1:", "duplicate column 'x0'"}},
    {"run_text_number.csv", RUN, {":3:9:", "column 'y0'", "not a number", "'north'"}},
    {"run_empty.csv", RUN, {":1:", "empty run file"}},
    {"run_inf.csv", RUN, {":3:", "column 'psi'", "infinite"}},
    {"run_nan_time.csv", RUN, {":3:", "column 'time'", "finite"}},
    {"run_binary.csv", RUN, {":1:1:", "header", "non-ASCII"}},
    {"run_long_line.csv", RUN, {":3:5:", "column 'x0'", "too long", "..."}},
    {"run_no_header.csv", RUN, {":1:", "expected a row of column names"}},
    {"run_big_rudder.csv", RUN, {":3:", "column 'delta'", "implausible rudder angle 3.49", "(200 deg)"}},
    {"run_huge_position.csv", RUN, {":2:", "column 'x0'", "implausible position 1e+308 m", "1e+07"}},
    {"run_control_bytes.csv", RUN, {":1:", "column name 'del\\x1b[31mta\\x07'"}},
    /* no run file: psi in degrees, another separator, a ship file */
    {"run_psi_degrees.csv", RUN_REQ, {":3:", "column 'psi'", "jumps by 2.5 rad", "(degrees given?)"}},
    {"run_semicolon.csv",
     RUN,
     {":1:", "header 'time;x0;y0;psi;delta'", "separated by ';'", "--delimiter ';'"}},
    {"run_tabs.csv", RUN, {":1:", "separated by tabs, not ','", "--delimiter tab"}},
    {"run_ship_file.csv", RUN, {":3:", "not a run file", "'L            5.0145", "ship or parameter file"}},
    {"run_missing_psi.csv", RUN_REQ, {":1:", "column 'psi'", "missing"}},
    {"run_nan_psi.csv", RUN_REQ, {":3:", "column 'psi'", "missing (NaN)"}},
    /* HSVA model-test files */
    {"hsva_short_row.dat", HSVA, {":6:", "wrong number of fields: 11"}},
    {"hsva_no_header.dat", HSVA, {":1:", "header"}},
    {"hsva_text.dat", HSVA, {":6:", "column 'delta'", "not a number", "'-.O12207000'"}},
    {"hsva_header_only.dat", HSVA, {":4:", "header only"}},
    {"hsva_big_rudder.dat", HSVA, {":6:", "column 'delta'", "implausible rudder angle 200 deg"}},
    /* filter settings */
    {"settings_duplicate.txt", SETTINGS, {":3:9:", "field 'q_u'", "duplicate", "line 1"}},
    {"settings_missing_value.txt", SETTINGS, {":1:9:", "field 'q_v'", "value missing"}},
    {"settings_control_bytes.txt", SETTINGS, {":1:1:", "field 'q_u\\x1b]0;pwned\\x07'", "unknown setting"}},
    {"settings_negative.txt", SETTINGS, {":2:", "field 'e_pos'", "> 0"}},
    /* captive tables (found by fuzz_captive: a test number beyond long was converted) */
    {"captive_huge_run_number.csv", CAPTIVE, {":3:1:", "field 'Run No.'", "whole number"}},
    {"captive_empty.csv", CAPTIVE, {":1:", "no header row", "empty"}},
    {"captive_truncated.csv",
     CAPTIVE,
     {":4:", "8 fields, the header has 13", "field 'N'' (column 9) missing"}},
};
#define NCASES (sizeof cases / sizeof cases[0])

static int library_error(const bad_case *c, const char *path, vmm_err *err)
{
    vmm_ship ship;
    vmm_model model;
    vmm_run run;
    int rc;
    err->msg[0] = '\0';
    switch (c->kind) {
    case SHIP: return vmm_ship_read(&ship, path, err);
    case PARAMS:
        if (vmm_ship_read(&ship, "data/wpcc.ship", err)) fail_msg("data/wpcc.ship: %s", err->msg);
        return vmm_params_read(&model, &ship, path, err);
    case RUN: return vmm_run_read(&run, path, err);
    case RUN_REQ:
        if (vmm_run_read(&run, path, err)) return -1;
        rc = vmm_run_require(&run, path, required, err);
        if (!rc) rc = vmm_run_require_finite(&run, path, "psi", err);
        vmm_run_free(&run);
        return rc;
    case HSVA: return vmm_hsva_read(&run, path, err);
    case CAPTIVE: {
        static vmm_captive cap;
        return vmm_captive_read(&cap, path, err);
    }
    case SETTINGS: {
        vmm_filter_settings s, s0;
        vmm_filter_settings_default(&s);
        s0 = s;
        rc = vmm_filter_settings_read(&s, path, err);
        if (rc && memcmp(&s, &s0, sizeof s)) fail_msg("%s: settings changed by a failed read", path);
        return rc;
    }
    }
    return 0;
}

static void test_library(void **state)
{
    size_t i, k;
    (void)state;
    assert_true(NCASES >= 15);
    for (i = 0; i < NCASES; i++) {
        char path[256], want[300];
        vmm_err err;
        snprintf(path, sizeof path, "tests/bad/%s", cases[i].file);
        if (library_error(&cases[i], path, &err) != -1) fail_msg("%s: accepted", path);
        print_message("  %s\n", err.msg);
        /* the message starts with the file name; then the fragments */
        snprintf(want, sizeof want, "%s", path);
        if (strncmp(err.msg, want, strlen(want)) != 0)
            fail_msg("%s: message does not start with it: %s", path, err.msg);
        for (k = 0; err.msg[k]; k++) /* no control byte reaches the terminal */
            if ((unsigned char)err.msg[k] < 0x20 || err.msg[k] == 0x7f)
                fail_msg("%s: raw control byte 0x%02x in the message: %s", path, (unsigned char)err.msg[k],
                         err.msg);
        for (k = 0; k < 4 && cases[i].frag[k]; k++)
            if (!strstr(err.msg, cases[i].frag[k]))
                fail_msg("%s: message '%s' lacks '%s'", path, err.msg, cases[i].frag[k]);
    }
}

/* `vmm convert` reads run and HSVA files: non-zero exit < 128, message naming the file. */
static void test_cli_convert(void **state)
{
    size_t i;
    const char *dir = vmm_test_tmpdir();
    (void)state;
    for (i = 0; i < NCASES; i++) {
        char out[4096], path[256];
        int st;
        if (cases[i].kind != RUN && cases[i].kind != HSVA) continue;
        snprintf(path, sizeof path, "tests/bad/%s", cases[i].file);
        st = vmm_test_run(out, sizeof out, "%s convert --from %s %s --out %s/out.csv", vmm_test_prog(),
                          cases[i].kind == HSVA ? "hsva" : "run", path, dir);
        if (st <= 0 || st >= 128) fail_msg("vmm convert %s: exit status %d: %s", path, st, out);
        if (!strstr(out, path) || !strstr(out, cases[i].frag[0]))
            fail_msg("vmm convert %s: output does not name file and line: %s", path, out);
    }
    /* and the well-formed files convert (exit 0) */
    {
        char out[4096];
        int st = vmm_test_run(out, sizeof out,
                              "%s convert --from run tests/fuzz/corpus_run/basic.csv --out %s/ok.csv",
                              vmm_test_prog(), dir);
        if (st != 0) fail_msg("vmm convert of a good run file: status %d: %s", st, out);
    }
}

/* `vmm brix --ship S` reads ship files: exercised when that command is built (it lands with the
 * simulation issue; until then this test says so and checks nothing about it). */
static void test_cli_ship(void **state)
{
    char out[4096];
    size_t i;
    int st;
    (void)state;
    st = vmm_test_run(out, sizeof out, "%s brix --ship data/wpcc.ship", vmm_test_prog());
    if (st != 0) {
        print_message(
            "test_cli_ship: SKIPPED: 'vmm brix --ship data/wpcc.ship' does not run yet (status %d)\n", st);
        skip();
    }
    for (i = 0; i < NCASES; i++) {
        char path[256];
        if (cases[i].kind != SHIP) continue;
        snprintf(path, sizeof path, "tests/bad/%s", cases[i].file);
        st = vmm_test_run(out, sizeof out, "%s brix --ship %s", vmm_test_prog(), path);
        if (st <= 0 || st >= 128) fail_msg("vmm brix --ship %s: exit status %d: %s", path, st, out);
        if (!strstr(out, path)) fail_msg("vmm brix --ship %s: output does not name the file: %s", path, out);
    }
}

/* `vmm predict --ship S --params P` reads parameter files: exercised when that command runs. */
static void test_cli_params(void **state)
{
    char out[4096];
    size_t i;
    int st;
    const char *fmt = "%s predict --ship data/wpcc.ship --params %s --manoeuvre turning:35 --thrust 10.85";
    (void)state;
    st = vmm_test_run(out, sizeof out, fmt, vmm_test_prog(), "data/wpcc_mavmm.params");
    if (st != 0) {
        print_message("test_cli_params: SKIPPED: 'vmm predict' does not run yet (status %d)\n", st);
        skip();
    }
    for (i = 0; i < NCASES; i++) {
        char path[256];
        if (cases[i].kind != PARAMS) continue;
        snprintf(path, sizeof path, "tests/bad/%s", cases[i].file);
        st = vmm_test_run(out, sizeof out, fmt, vmm_test_prog(), path);
        if (st <= 0 || st >= 128) fail_msg("vmm predict --params %s: exit status %d: %s", path, st, out);
        if (!strstr(out, path) || !strstr(out, cases[i].frag[0]))
            fail_msg("vmm predict --params %s: output does not name file and line: %s", path, out);
    }
}

/* Every fixture file is in the table (a new bad file must come with its expected message). */
static void test_all_listed(void **state)
{
    DIR *d = opendir("tests/bad");
    struct dirent *e;
    size_t n = 0;
    (void)state;
    assert_non_null(d);
    while ((e = readdir(d)) != NULL) {
        size_t i;
        int found = 0;
        if (e->d_name[0] == '.') continue;
        for (i = 0; i < NCASES; i++) found |= !strcmp(e->d_name, cases[i].file);
        if (!found) fail_msg("tests/bad/%s is not listed in test_bad_input.c", e->d_name);
        n++;
    }
    closedir(d);
    assert_int_equal(n, NCASES);
}

/* Not-a-file and not-an-LCM-log inputs: `vmm lcm-dump` of a directory, a run file and /dev/null,
 * `vmm filter --settings` of a directory: exit 1, the message names the file. */
static void test_cli_not_files(void **state)
{
    static const char *const logs[] = {"tests/bad", "tests/fuzz/corpus_run/basic.csv", "/dev/null"};
    const char *dir = vmm_test_tmpdir();
    char out[4096];
    size_t i;
    int st;
    (void)state;
    for (i = 0; i < sizeof logs / sizeof logs[0]; i++) {
        st = vmm_test_run(out, sizeof out, "%s lcm-dump %s --out %s/dump.csv", vmm_test_prog(), logs[i], dir);
        if (st != 1 || !strstr(out, logs[i])) fail_msg("vmm lcm-dump %s: status %d: %s", logs[i], st, out);
    }
    st = vmm_test_run(out, sizeof out,
                      "%s filter --ship data/wpcc.ship --params data/wpcc_mavmm.params "
                      "tests/fuzz/corpus_run/basic.csv --out %s/f.csv --settings tests/bad",
                      vmm_test_prog(), dir);
    if (st != 1 || !strstr(out, "tests/bad: read error"))
        fail_msg("vmm filter --settings DIR: status %d: %s", st, out);
}

/* The output of a command holds no raw control byte but the newline. */
static void no_control_bytes(const char *what, const char *out)
{
    size_t k;
    for (k = 0; out[k]; k++)
        if (((unsigned char)out[k] < 0x20 && out[k] != '\n') || out[k] == 0x7f)
            fail_msg("%s: raw control byte 0x%02x in the output: %s", what, (unsigned char)out[k], out);
}

/* `vmm filter --settings S` reads settings files: exit 1, the message names file, line and field,
 * and carries no raw control byte; the ship and run files with ESC and BEL likewise. */
static void test_cli_settings_and_escapes(void **state)
{
    char out[4096], what[300];
    const char *dir = vmm_test_tmpdir();
    size_t i;
    int st;
    (void)state;
    for (i = 0; i < NCASES; i++) {
        char path[256];
        if (cases[i].kind != SETTINGS) continue;
        snprintf(path, sizeof path, "tests/bad/%s", cases[i].file);
        st = vmm_test_run(out, sizeof out,
                          "%s filter --ship data/wpcc.ship --params data/wpcc_mavmm.params "
                          "tests/fuzz/corpus_run/basic.csv --out %s/f.csv --settings %s",
                          vmm_test_prog(), dir, path);
        snprintf(what, sizeof what, "vmm filter --settings %s", path);
        if (st != 1 || !strstr(out, path) || !strstr(out, cases[i].frag[0]) || !strstr(out, cases[i].frag[1]))
            fail_msg("%s: status %d: %s", what, st, out);
        no_control_bytes(what, out);
    }
    st = vmm_test_run(out, sizeof out, "%s brix --ship tests/bad/ship_control_bytes.ship", vmm_test_prog());
    if (st != 1 || !strstr(out, "\\x1b[2J\\x07"))
        fail_msg("vmm brix ship_control_bytes: status %d: %s", st, out);
    no_control_bytes("vmm brix --ship tests/bad/ship_control_bytes.ship", out);
    st = vmm_test_run(out, sizeof out, "%s convert --from run tests/bad/run_control_bytes.csv --out %s/o.csv",
                      vmm_test_prog(), dir);
    if (st != 1 || !strstr(out, "\\x1b[31mta\\x07"))
        fail_msg("vmm convert run_control_bytes: status %d: %s", st, out);
    no_control_bytes("vmm convert tests/bad/run_control_bytes.csv", out);
}

/* The reproducers of the plausibility bounds through the commands that met them: a 200 deg
 * rudder in a filtered run, a replay starting at x0 = 1e308, a ship of mass 1e308 and an added
 * mass of 1e308 in a prediction. Each: exit 1, file, line and field named. */
static void test_cli_plausibility(void **state)
{
    char out[4096];
    const char *dir = vmm_test_tmpdir();
    int st;
    (void)state;
    st = vmm_test_run(out, sizeof out,
                      "%s filter --ship data/wpcc.ship --params data/wpcc_mavmm.params "
                      "tests/bad/run_big_rudder.csv --out %s/f.csv",
                      vmm_test_prog(), dir);
    if (st != 1 || !strstr(out, "tests/bad/run_big_rudder.csv:3: column 'delta': implausible"))
        fail_msg("vmm filter run_big_rudder: status %d: %s", st, out);
    st = vmm_test_run(out, sizeof out,
                      "%s predict --ship data/wpcc.ship --params data/wpcc_mavmm.params "
                      "--manoeuvre replay:tests/bad/run_huge_position.csv",
                      vmm_test_prog());
    if (st != 1 || !strstr(out, "tests/bad/run_huge_position.csv:2: column 'x0': implausible"))
        fail_msg("vmm predict replay run_huge_position: status %d: %s", st, out);
    st = vmm_test_run(out, sizeof out,
                      "%s predict --ship tests/bad/ship_huge_mass.ship --params "
                      "data/wpcc_mavmm.params --manoeuvre zigzag:10/10",
                      vmm_test_prog());
    if (st != 1 || !strstr(out, "tests/bad/ship_huge_mass.ship:8: field 'm': implausible"))
        fail_msg("vmm predict ship_huge_mass: status %d: %s", st, out);
    st = vmm_test_run(out, sizeof out,
                      "%s predict --ship data/wpcc.ship --params "
                      "tests/bad/params_huge_added_mass.params --manoeuvre zigzag:10/10",
                      vmm_test_prog());
    if (st != 1 || !strstr(out, "tests/bad/params_huge_added_mass.params:2:7: field 'Yvdot': implausible"))
        fail_msg("vmm predict params_huge_added_mass: status %d: %s", st, out);
}

/* A diverging filter model: `vmm filter` names the sample, the state it failed on and the
 * model as the cause (not only "matrix not positive definite"). The model: wPCC with Yv and Nr
 * set to +5 (destabilising), on the synthetic 20/20 zigzag. */
static void test_cli_filter_diverges(void **state)
{
    static const char run[] = "data/wpcc_sim/zigzag_20_20.csv";
    char out[4096], params[300], text[8192];
    const char *dir = vmm_test_tmpdir();
    FILE *f;
    size_t n;
    char *p;
    int st;
    (void)state;
    f = fopen(run, "r");
    if (!f) {
        print_message("test_cli_filter_diverges: SKIPPED: %s missing (make data)\n", run);
        skip();
    }
    fclose(f);
    f = fopen("data/wpcc_mavmm.params", "r");
    assert_non_null(f);
    n = fread(text, 1, sizeof text - 1, f);
    fclose(f);
    text[n] = '\0';
    /* "Yv " and "Nr " lines: replace their values by 5 */
    for (p = text; (p = strstr(p, "\nYv ")) != NULL; p++) memcpy(p + 1, "#v", 2);
    for (p = text; (p = strstr(p, "\nNr ")) != NULL; p++) memcpy(p + 1, "#r", 2);
    snprintf(params, sizeof params, "%s/div.params", dir);
    f = fopen(params, "w");
    assert_non_null(f);
    fprintf(f, "%sYv 5\nNr 5\n", text);
    fclose(f);
    st = vmm_test_run(out, sizeof out, "%s filter --ship data/wpcc.ship --params %s %s --out %s/f.csv",
                      vmm_test_prog(), params, run, dir);
    print_message("  %s", out);
    if (st != 1 || !strstr(out, "sample ") || !strstr(out, "state x0") ||
        !strstr(out, "filter model diverged") || !strstr(out, "q_u q_v q_r"))
        fail_msg("vmm filter with a diverging model: status %d: %s", st, out);
}

/* A heading in degrees: `vmm filter` and `vmm identify` say so at the line (not "filter prediction
 * failed: diverged" a few samples on); a ';'-separated run and a ship file given as a run too;
 * `vmm convert --from csv` names the --delimiter of a ';' or tab-separated file (not "no 'time'
 * column"); `vmm captive` gives an empty table's line and a short row's first missing column. */
static void test_cli_not_a_run(void **state)
{
    static const struct {
        const char *cmd, *want;
    } c[] = {
        {"filter --ship data/wpcc.ship --params data/wpcc_mavmm.params tests/bad/run_psi_degrees.csv --out @",
         "vmm filter: tests/bad/run_psi_degrees.csv:3: column 'psi': jumps by 2.5 rad"},
        {"identify --ship data/wpcc.ship tests/bad/run_psi_degrees.csv --out @P",
         "tests/bad/run_psi_degrees.csv:3: column 'psi': jumps by 2.5 rad"},
        {"filter --ship data/wpcc.ship --params data/wpcc_mavmm.params tests/bad/run_semicolon.csv --out @",
         "tests/bad/run_semicolon.csv:1: header 'time;x0;y0;psi;delta': the column names are separated by "
         "';'"},
        {"filter --ship data/wpcc.ship --params data/wpcc_mavmm.params tests/bad/run_ship_file.csv --out @",
         "tests/bad/run_ship_file.csv:3: not a run file"},
        {"convert --from csv tests/bad/run_semicolon.csv --out @",
         "tests/bad/run_semicolon.csv:1: header 'time;x0;y0;psi;delta': the column names are separated by "
         "';', "
         "not ','; give --delimiter ';'"},
        {"convert --from csv tests/bad/run_tabs.csv --out @",
         "separated by tabs, not ','; give --delimiter tab"},
        {"convert --from csv --delimiter ';' tests/bad/run_tabs.csv --out @",
         "separated by tabs, not ';'; give --delimiter tab"},
        {"captive --ship data/kvlcc2.ship --params data/kvlcc2_mavmm.params tests/bad/captive_empty.csv",
         "vmm captive: tests/bad/captive_empty.csv:1: no header row"},
        {"captive --ship data/kvlcc2.ship --params data/kvlcc2_mavmm.params tests/bad/captive_truncated.csv",
         "tests/bad/captive_truncated.csv:4:45: 8 fields, the header has 13: field 'N'' (column 9) missing"},
    };
    const char *dir = vmm_test_tmpdir();
    size_t i;
    (void)state;
    for (i = 0; i < sizeof c / sizeof c[0]; i++) {
        char out[4096], cmd[512];
        const char *at = strchr(c[i].cmd, '@');
        int st;
        if (at) snprintf(cmd, sizeof cmd, "%.*s%s/o%s", (int)(at - c[i].cmd), c[i].cmd, dir, at + 1);
        else snprintf(cmd, sizeof cmd, "%s", c[i].cmd);
        st = vmm_test_run(out, sizeof out, "%s %s", vmm_test_prog(), cmd);
        if (st != 1 || !strstr(out, c[i].want))
            fail_msg("vmm %s: status %d, expected 1 and '%s': %s", cmd, st, c[i].want, out);
    }
    /* and the options named read them */
    {
        char out[4096];
        int st = vmm_test_run(
            out, sizeof out,
            "%s convert --from csv --delimiter ';' tests/bad/run_semicolon.csv --out %s/s.csv && "
            "%s convert --from csv --delimiter tab tests/bad/run_tabs.csv --out %s/t.csv && cmp "
            "%s/s.csv %s/t.csv",
            vmm_test_prog(), dir, vmm_test_prog(), dir, dir, dir);
        if (st != 0) fail_msg("convert --delimiter: status %d: %s", st, out);
    }
}

/* The settings reader on text that used to lose settings: several pairs on a line, CR-only and
 * CRLF line ends, a 600-character comment, a 600-character line that is one unknown name. */
static void test_settings_reader(void **state)
{
    vmm_filter_settings s;
    vmm_err err;
    char text[2048];
    size_t n;
    (void)state;
    vmm_filter_settings_default(&s);
    assert_int_equal(vmm_filter_settings_parse(&s, "q_u 0.3 q_v 0.31  q_r 0.2 # three\n", 33, "a", &err), 0);
    assert_true(s.q_u == 0.3 && s.q_v == 0.31 && s.q_r == 0.2);
    vmm_filter_settings_default(&s);
    snprintf(text, sizeof text, "q_u 0.4\rq_v 0.41\r\re_pos 0.2\rp0 method");
    assert_int_equal(vmm_filter_settings_parse(&s, text, strlen(text), "cr", &err), 0);
    assert_true(s.q_u == 0.4 && s.q_v == 0.41 && s.e_pos == 0.2 && s.p0 == VMM_P0_METHOD);
    vmm_filter_settings_default(&s);
    snprintf(text, sizeof text, "q_u 0.5\r\nq_v 0.51\r\n");
    assert_int_equal(vmm_filter_settings_parse(&s, text, strlen(text), "crlf", &err), 0);
    assert_true(s.q_u == 0.5 && s.q_v == 0.51);
    /* a CR-only file: the line numbers count CRs (an error on the third line says :3:) */
    snprintf(text, sizeof text, "q_u 0.4\rq_v 0.41\rq_w 1\r");
    assert_int_equal(vmm_filter_settings_parse(&s, text, strlen(text), "cr", &err), -1);
    assert_non_null(strstr(err.msg, "cr:3:1: field 'q_w': unknown setting"));
    /* a 600-character comment is a comment */
    vmm_filter_settings_default(&s);
    n = (size_t)snprintf(text, sizeof text, "# ");
    memset(text + n, 'c', 600);
    n += 600;
    n += (size_t)snprintf(text + n, sizeof text - n, "\nq_u 0.6\n");
    assert_int_equal(vmm_filter_settings_parse(&s, text, n, "long", &err), 0);
    assert_true(s.q_u == 0.6);
    /* a 600-character name: the error quotes its start, on line 1, column 1 */
    memset(text, 'q', 600);
    n = 600 + (size_t)snprintf(text + 600, sizeof text - 600, " 1\n");
    assert_int_equal(vmm_filter_settings_parse(&s, text, n, "name", &err), -1);
    assert_non_null(
        strstr(err.msg, "name:1:1: field 'qqqqqqqqqqqqqqqqqqqqqqqqqqqqqqqqqqqqqqqq...': unknown setting"));
    /* a failed read changes nothing */
    vmm_filter_settings_default(&s);
    assert_int_equal(vmm_filter_settings_parse(&s, "q_u 0.9 q_v", 11, "half", &err), -1);
    assert_true(s.q_u == 0.003);
    assert_non_null(strstr(err.msg, "half:1:9: field 'q_v': value missing"));
}

/* vmm_escape, the one escaping of every message: ESC, BEL, newline, DEL, C1 controls and bytes
 * that are not UTF-8 are escaped; printable ASCII and well-formed UTF-8 are kept; truncation
 * never cuts an escape; escaping twice changes nothing. */
static void test_escape(void **state)
{
    char out[64], again[64];
    vmm_err err = VMM_ERR_INIT;
    (void)state;
    vmm_escape(out, sizeof out,
               "a\x1b[2Jb\x07"
               "c\nd\te\x7f");
    assert_string_equal(out, "a\\x1b[2Jb\\x07c\\nd\\te\\x7f");
    vmm_escape(out, sizeof out,
               "Gr\xc3\xb6\xc3\x9f"
               "e \xe2\x82\xac"); /* "Groesse EUR" in UTF-8: kept */
    assert_string_equal(out, "Gr\xc3\xb6\xc3\x9f"
                             "e \xe2\x82\xac");
    vmm_escape(out, sizeof out,
               "\xc2\x9b"
               "31m|\xb0|\xc3|\xe2\x82|\xc0\xaf"); /* C1 CSI, Latin-1, cut, overlong */
    assert_string_equal(out, "\\xc2\\x9b31m|\\xb0|\\xc3|\\xe2\\x82|\\xc0\\xaf");
    vmm_escape(again, sizeof again, out);
    assert_string_equal(again, out);
    assert_int_equal(vmm_escape(out, 6, "ab\x1b"), 2); /* "ab\x1b" needs 7 bytes with the NUL */
    assert_string_equal(out, "ab");
    assert_int_equal(vmm_escape(out, 7, "ab\x1b"), 6);
    vmm_err_set(&err, "file '%s'", "x\x1by");
    assert_string_equal(err.msg, "file 'x\\x1by'");
    vmm_err_prefix(&err, "in\a");
    assert_string_equal(err.msg, "in\\x07: file 'x\\x1by'");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_library),
        cmocka_unit_test(test_cli_convert),
        cmocka_unit_test(test_cli_ship),
        cmocka_unit_test(test_cli_params),
        cmocka_unit_test(test_all_listed),
        cmocka_unit_test(test_cli_not_files),
        cmocka_unit_test(test_cli_settings_and_escapes),
        cmocka_unit_test(test_cli_plausibility),
        cmocka_unit_test(test_cli_filter_diverges),
        cmocka_unit_test(test_cli_not_a_run),
        cmocka_unit_test(test_settings_reader),
        cmocka_unit_test(test_escape),
    };
    return cmocka_run_group_tests_name("bad_input", tests, NULL, NULL);
}
