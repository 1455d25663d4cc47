/* Bad input: every file in tests/bad/ is malformed in one way. Each must give an error naming the
 * file, the line (where there is one) and the field, through the library readers; the ones a
 * command can read must make the `vmm` program exit non-zero without crashing (status < 128)
 * and print the same file name (`vmm convert` for run and HSVA files, `vmm brix` for ship files,
 * `vmm predict` for parameter files; the last two are skipped, saying so, until they run). Every fixture in tests/bad/ must be listed here (checked). */
#include "testutil.h"

#include <dirent.h>
#include <stdio.h>
#include <string.h>

#include "vmm/host/hsva.h"
#include "vmm/host/io.h"
#include "vmm/host/run.h"

enum kind { SHIP, PARAMS, RUN, RUN_REQ, HSVA };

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
    {"params_term_not_in_catalogue.params", PARAMS, {":2:22:", "field 'Xvvv'", "not in the catalogue", "Xvvvv"}},
    {"params_term_not_listed.params", PARAMS, {":4:1:", "field 'Yvvv'", "not among", "'terms' line"}},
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
    {"run_missing_psi.csv", RUN_REQ, {":1:", "column 'psi'", "missing"}},
    {"run_nan_psi.csv", RUN_REQ, {":3:", "column 'psi'", "missing (NaN)"}},
    /* HSVA model-test files */
    {"hsva_short_row.dat", HSVA, {":6:", "wrong number of fields: 11"}},
    {"hsva_no_header.dat", HSVA, {":1:", "header"}},
    {"hsva_text.dat", HSVA, {":6:", "column 'delta'", "not a number", "'-.O12207000'"}},
    {"hsva_header_only.dat", HSVA, {":4:", "header only"}},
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
        if (strncmp(err.msg, want, strlen(want)) != 0) fail_msg("%s: message does not start with it: %s", path, err.msg);
        for (k = 0; k < 4 && cases[i].frag[k]; k++)
            if (!strstr(err.msg, cases[i].frag[k])) fail_msg("%s: message '%s' lacks '%s'", path, err.msg, cases[i].frag[k]);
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
        int st = vmm_test_run(out, sizeof out, "%s convert --from run tests/fuzz/corpus_run/basic.csv --out %s/ok.csv",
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
        print_message("test_cli_ship: SKIPPED: 'vmm brix --ship data/wpcc.ship' does not run yet (status %d)\n", st);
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
    st = vmm_test_run(out, sizeof out, "%s filter --ship data/wpcc.ship --params data/wpcc_mavmm.params "
                      "tests/fuzz/corpus_run/basic.csv --out %s/f.csv --settings tests/bad", vmm_test_prog(), dir);
    if (st != 1 || !strstr(out, "tests/bad: read error")) fail_msg("vmm filter --settings DIR: status %d: %s", st, out);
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
    };
    return cmocka_run_group_tests_name("bad_input", tests, NULL, NULL);
}
