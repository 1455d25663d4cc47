/* Captive force tests (vmm/host/captive.h) against independent references: the reader on an
 * in-memory table written like the SIMMAN file (quoted and padded fields, a text column) and its
 * file:line:column errors; the force prediction against the MAVMM sum written out by hand for
 * the wPCC truth model (data/wpcc_mavmm.params) on synthetic captive rows (it must equal it to
 * rounding); the captive rows of a hybrid identification recover that truth model exactly and
 * are invariant to a common weight; the real SIMMAN table (when present) reads as its README
 * describes; `vmm captive` prints the three rms lines and exits 1 / 2 on bad input / usage. */
#include "testutil.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "vmm/config.h"
#include "vmm/host/captive.h"
#include "vmm/host/io.h"
#include "vmm/host/hsva.h"
#include "vmm/host/identify.h"

/* the one place that says where the SIMMAN captive data are */
#define CAPTIVE_DIR "data/kvlcc2/captive"

static const char table[] =
    "Run No.,beta(deg),delta(deg),r,Speed(m/s),rps,X',Y',N',RX',RY',TX',test type\n"
    "319, 0 ,25,0,1.1702,9.9,-3.8656E-04,1.4718E-03,-8.2670E-04,-4.7754E-05,1.1082E-03,1.2349E-03,rudder "
    "angle\n"
    "  356 ,  30 ,0 ,0,1.1702,9.9, 7.8068E-04 ,1.6637E-02,3.3354E-03,0,0,1.1E-03,drift angle\n"
    "\n"
    "375,-30,25,0,1.1702,9.9,6.7504E-04,-1.4786E-02,-4.2442E-03,0,0,1.2E-03,drift + rudder angle\n";

static void test_parse_table(void **state)
{
    vmm_captive *c = malloc(sizeof *c);
    vmm_err err;
    (void)state;
    assert_non_null(c);
    assert_int_equal(vmm_captive_parse(c, table, strlen(table), "t.csv", &err), 0);
    assert_int_equal(c->n, 3);
    assert_int_equal(c->row[0].run_no, 319);
    assert_close(c->row[0].delta, 25 * VMM_PI_D / 180, 1e-15, 0);
    assert_close(c->row[1].beta, 30 * VMM_PI_D / 180, 1e-15, 0);
    assert_close(c->row[1].X, 7.8068e-4, 1e-15, 0);
    assert_close(c->row[2].N, -4.2442e-3, 1e-15, 0);
    assert_close(c->row[2].TX, 1.2e-3, 1e-15, 0);
    assert_close(c->row[2].rev, 9.9, 1e-15, 0);
    assert_int_equal(c->row[2].line, 5);
    /* quoted header names as a spreadsheet writes them */
    {
        static const char q[] =
            "\"beta(deg)\", \"delta(deg)\" ,\"Speed(m/s)\",\"X'\",\"Y'\",\"N'\"\n10,0,1,0.1,0.2,0.3\n";
        assert_int_equal(vmm_captive_parse(c, q, strlen(q), "q.csv", &err), 0);
        assert_int_equal(c->n, 1);
        assert_close(c->row[0].Y, 0.2, 0, 0);
        assert_true(isnan(c->row[0].rev));
        assert_int_equal(c->row[0].run_no, 1);
    }
    free(c);
}

static void expect_error(const char *text, const char *msg)
{
    vmm_captive *c = malloc(sizeof *c);
    vmm_err err = VMM_ERR_INIT;
    assert_non_null(c);
    assert_int_equal(vmm_captive_parse(c, text, strlen(text), "bad.csv", &err), -1);
    if (strcmp(err.msg, msg)) {
        print_error("got      '%s'\nexpected '%s'\n", err.msg, msg);
        fail();
    }
    free(c);
}

static void test_bad_input(void **state)
{
    (void)state;
    expect_error("beta(deg),delta(deg),Speed(m/s),X',N'\n0,0,1,0,0\n",
                 "bad.csv:1:1: field 'Y'': missing column (a captive table needs beta(deg), delta(deg), "
                 "Speed(m/s), X', Y', N')");
    expect_error("beta(deg),delta(deg),Speed(m/s),X',Y',N'\n0,0,1,0,0.1x,0\n",
                 "bad.csv:2:9: field 'Y'': not a number: '0.1x'");
    expect_error("beta(deg),delta(deg),Speed(m/s),X',Y',N'\n0,0,1,0,0.1,0\n 95 ,0,1,0,0,0\n",
                 "bad.csv:3:1: field 'beta(deg)': drift angle 95 deg outside -90..90");
    expect_error("beta(deg),delta(deg),Speed(m/s),X',Y',N'\n0,0,0,0,0,0\n",
                 "bad.csv:2:5: field 'Speed(m/s)': speed 0 m/s; must be > 0");
    expect_error("beta(deg),delta(deg),Speed(m/s),X',Y',N'\n0,0,-1.2,0,0,0\n",
                 "bad.csv:2:5: field 'Speed(m/s)': speed -1.2 m/s; must be > 0");
    expect_error("beta(deg),delta(deg),Speed(m/s),X',Y',N'\n0,0,1,0,,0\n",
                 "bad.csv:2:9: field 'Y'': empty value: ''");
    expect_error("beta(deg),delta(deg),Speed(m/s),X',Y',N',r\n0,0,1,0,0,0,0.2\n",
                 "bad.csv:2:13: field 'r': yaw rate 0.2; only static tests (r = 0) are supported");
    expect_error("beta(deg),delta(deg),Speed(m/s),X',Y',N'\n0,0,1,0,0\n",
                 "bad.csv:2:10: 5 fields, the header has 6: field 'N'' (column 6) missing");
    expect_error("beta(deg),delta(deg),Speed(m/s),X',Y',N'\n", "bad.csv: no tests after the header");
    /* the plausibility bounds: each names its field (a huge rudder angle used to fail later, in
     * the propeller thrust); the bounds themselves pass */
    expect_error("beta(deg),delta(deg),Speed(m/s),X',Y',N'\n0,1e300,1,0,0,0\n",
                 "bad.csv:2:3: field 'delta(deg)': implausible rudder angle 1e+300 deg; |delta| <= 90 deg is "
                 "required");
    expect_error("beta(deg),delta(deg),Speed(m/s),X',Y',N'\n0,-90.5,1,0,0,0\n",
                 "bad.csv:2:3: field 'delta(deg)': implausible rudder angle -90.5 deg; |delta| <= 90 deg is "
                 "required");
    expect_error("beta(deg),delta(deg),Speed(m/s),X',Y',N'\n0,0,51,0,0,0\n",
                 "bad.csv:2:5: field 'Speed(m/s)': implausible speed 51 m/s; <= 50 m/s is required");
    expect_error("beta(deg),delta(deg),Speed(m/s),X',Y',N',rps\n0,0,1,0,0,0,101\n",
                 "bad.csv:2:13: field 'rps': implausible propeller rate 101 1/s; <= 100 1/s is required");
    expect_error("beta(deg),delta(deg),Speed(m/s),X',Y',N'\n0,0,1,1.5,0,0\n",
                 "bad.csv:2:7: field 'X'': implausible prime force 1.5; |X'| <= 1 is required");
    expect_error("beta(deg),delta(deg),Speed(m/s),X',Y',N'\n0,0,1,0,-1e300,0\n",
                 "bad.csv:2:9: field 'Y'': implausible prime force -1e+300; |Y'| <= 1 is required");
    expect_error("beta(deg),delta(deg),Speed(m/s),X',Y',N'\n0,0,1,0,0,2\n",
                 "bad.csv:2:11: field 'N'': implausible prime force 2; |N'| <= 1 is required");
    expect_error("beta(deg),delta(deg),Speed(m/s),X',Y',N',TX'\n0,0,1,0,0,0,1e10\n",
                 "bad.csv:2:13: field 'TX'': implausible prime force 1e+10; |TX'| <= 1 is required");
    {
        static const char edge[] = "beta(deg),delta(deg),Speed(m/s),X',Y',N',TX',rps\n"
                                   "-90,90,50,-1,1,-1,1,100\n90,-90,0.01,1,-1,1,-1,0\n";
        vmm_captive *c = malloc(sizeof *c);
        vmm_err err = VMM_ERR_INIT;
        assert_non_null(c);
        assert_int_equal(vmm_captive_parse(c, edge, strlen(edge), "edge.csv", &err), 0);
        assert_int_equal(c->n, 2);
        assert_true(fabs(c->row[0].delta - 90 * VMM_DEG_D) < 1e-15);
        assert_true(c->row[0].U == 50 && c->row[0].rev == 100 && c->row[1].TX == -1);
        free(c);
    }
}

static vmm_ship wpcc_ship(void)
{
    vmm_ship s;
    vmm_err err;
    if (vmm_ship_read(&s, "data/wpcc.ship", &err)) {
        print_error("%s\n", err.msg);
        fail();
    }
    return s;
}

static vmm_model wpcc_truth(const vmm_ship *s)
{
    vmm_model m;
    vmm_err err;
    if (vmm_params_read(&m, s, "data/wpcc_mavmm.params", &err)) {
        print_error("%s\n", err.msg);
        fail();
    }
    return m;
}

/* synthetic captive rows: a grid of drift, rudder, speed and measured thrust, forces from the
 * MAVMM written out term by term (r = 0: every r term vanishes) */
static void hand_forces(double *F, const vmm_model *m, double beta, double delta, double T)
{
#define C(name) vmm_test_coef(m, name)
    double u = cos(beta), v = -sin(beta);
    F[0] = C("Xu") * u + C("Xuu") * u * u + C("Xdeltadelta") * delta * delta + C("Xthrust") * T;
    F[1] = C("Yv") * v + C("Yu") * u + C("Ydelta") * delta + C("Ythrustdelta") * T * delta +
           C("Ythrust") * T + C("Yvvdelta") * v * v * delta;
    F[2] = C("Nv") * v + C("Nu") * u + C("Ndelta") * delta + C("Nthrustdelta") * T * delta +
           C("Nthrust") * T + C("Nvvdelta") * v * v * delta;
#undef C
}

static void make_rows(vmm_captive *c, const vmm_model *m)
{
    int ib, id, iu;
    memset(c, 0, sizeof *c);
    for (ib = -3; ib <= 3; ib++)
        for (id = -2; id <= 2; id++)
            for (iu = 0; iu < 3; iu++) {
                vmm_captive_row *r = &c->row[c->n];
                double F[3];
                r->run_no = (long)c->n + 1;
                r->beta = ib * 10.0 * VMM_PI_D / 180;
                r->delta = id * 12.0 * VMM_PI_D / 180;
                r->U = 0.5 + 0.4 * iu;
                r->rev = NAN;
                r->TX = 0.004 / (r->U * r->U) + 0.0003 * id * id; /* thrust rises as the speed falls */
                hand_forces(F, m, r->beta, r->delta, r->TX);
                r->X = F[0];
                r->Y = F[1];
                r->N = F[2];
                r->line = c->n + 2;
                c->n++;
            }
    snprintf(c->name, sizeof c->name, "synthetic");
}

static void test_predict_truth_model(void **state)
{
    vmm_ship s = wpcc_ship();
    vmm_model m = wpcc_truth(&s);
    vmm_captive *c = malloc(sizeof *c);
    double *pred, rel[3];
    vmm_err err;
    size_t i;
    int d;
    (void)state;
    assert_non_null(c);
    make_rows(c, &m);
    pred = malloc(3 * c->n * sizeof *pred);
    assert_non_null(pred);
    /* wPCC has no propeller model: auto takes the measured TX' */
    assert_int_equal(vmm_captive_predict(pred, rel, c, &s, &m, VMM_CAPTIVE_THRUST_AUTO, &err), 0);
    for (i = 0; i < c->n; i++) {
        double meas[3] = {c->row[i].X, c->row[i].Y, c->row[i].N};
        for (d = 0; d < 3; d++)
            assert_close(pred[3 * i + d], meas[d], VMM_TOL(1e-12, 1e-5), VMM_TOL(1e-16, 1e-8));
    }
    for (d = 0; d < 3; d++) assert_true(rel[d] < VMM_TOL(1e-12, 1e-5));
    /* the rms errors are RMS error over RMS measured: a model with Yv doubled gives exactly that */
    {
        vmm_model m2 = m;
        double num = 0, den = 0;
        vmm_dof dof;
        size_t k;
        assert_int_equal(vmm_model_find_term(&m2, "Yv", &dof, &k), VMM_OK);
        m2.Y[k] *= 2;
        assert_int_equal(vmm_captive_predict(pred, rel, c, &s, &m2, VMM_CAPTIVE_THRUST_MEASURED, &err), 0);
        for (i = 0; i < c->n; i++) {
            double e = vmm_test_coef(&m, "Yv") * -sin(c->row[i].beta);
            num += e * e;
            den += c->row[i].Y * c->row[i].Y;
        }
        assert_close(rel[1], sqrt(num / den), VMM_TOL(1e-10, 1e-4), 0);
        assert_true(rel[0] < VMM_TOL(1e-12, 1e-5));
    }
    /* thrust from a propeller model is refused without one */
    assert_int_equal(vmm_captive_predict(pred, rel, c, &s, &m, VMM_CAPTIVE_THRUST_MODEL, &err), -1);
    assert_non_null(strstr(err.msg, "propeller model"));
    free(pred);
    free(c);
}

/* the captive rows alone identify every term without r: the truth comes back */
static void test_hybrid_rows_recover_truth(void **state)
{
    vmm_ship s = wpcc_ship();
    vmm_model m = wpcc_truth(&s), tmpl, est[2];
    vmm_captive *c = malloc(sizeof *c);
    vmm_system *sys = malloc(sizeof *sys);
    vmm_invdyn_reg *id = malloc(sizeof *id);
    vmm_lsq_result res[3];
    vmm_err err;
    static const char *const rterms[] = {"Xrr", "Xvr", "Yr", "Yur", "Nr", "Nur", NULL};
    int pass, d;
    size_t i, k;
    (void)state;
    assert_non_null(c);
    assert_non_null(sys);
    assert_non_null(id);
    make_rows(c, &m);
    /* the r terms cannot be seen in static tests: fixed at the truth */
    tmpl = m;
    for (i = 0; rterms[i]; i++) {
        vmm_dof dof;
        assert_int_equal(vmm_model_find_term(&tmpl, rterms[i], &dof, &k), VMM_OK);
        vmm_model_flags(&tmpl, dof)[k] = VMM_TERM_FIXED;
    }
    for (pass = 0; pass < 2; pass++) {
        double w[3] = {1, 1, 1};
        if (pass) w[0] = w[1] = w[2] = 7.5;
        assert_int_equal(vmm_system_init(sys, &s, &tmpl, VMM_THRUST_GIVEN), VMM_OK);
        assert_int_equal(vmm_invdyn_reg_init(id, sys), VMM_OK);
        for (i = 0; i < c->n; i++)
            assert_int_equal(vmm_captive_ident_add(id, c, i, w, VMM_CAPTIVE_THRUST_MEASURED, &err), 0);
        assert_int_equal(vmm_invdyn_reg_solve(&est[pass], res, NULL, id, 0), VMM_OK);
    }
    for (d = 0; d < 3; d++) {
        const vmm_real *a = vmm_model_coef_c(&est[0], (vmm_dof)d), *b = vmm_model_coef_c(&m, (vmm_dof)d),
                       *e = vmm_model_coef_c(&est[1], (vmm_dof)d);
        for (k = 0; k < vmm_model_nterms(&m, (vmm_dof)d); k++) {
            assert_close(a[k], b[k], VMM_TOL(1e-8, 2e-2), VMM_TOL(1e-12, 1e-5));
            assert_close(e[k], a[k], VMM_TOL(1e-10, 1e-3), VMM_TOL(1e-14, 1e-6));
        }
    }
    /* residuals of the truth are zero and the labels are the force minus the fixed/tied terms */
    assert_int_equal(vmm_system_init(sys, &s, &m, VMM_THRUST_GIVEN), VMM_OK);
    for (i = 0; i < c->n; i++) {
        double r3[3], lab[3];
        assert_int_equal(vmm_captive_residual(r3, lab, c, i, sys, VMM_CAPTIVE_THRUST_MEASURED, &err), 0);
        for (d = 0; d < 3; d++) assert_true(fabs(r3[d]) < VMM_TOL(1e-15, 1e-8));
    }
    {
        double bad[3] = {1, 0, 1};
        assert_int_equal(vmm_captive_ident_add(id, c, 0, bad, VMM_CAPTIVE_THRUST_MEASURED, &err), -1);
    }
    free(id);
    free(sys);
    free(c);
}

/* the SIMMAN table as its README describes it, and the command on it */
static void test_simman_table(void **state)
{
    vmm_captive *c = malloc(sizeof *c);
    vmm_err err;
    char out[8192];
    size_t i, n30 = 0;
    (void)state;
    assert_non_null(c);
    if (vmm_captive_read(c, CAPTIVE_DIR "/captive.csv", &err)) {
        printf("skipped: %s (%s)\n", CAPTIVE_DIR, err.msg);
        free(c);
        skip();
    }
    assert_int_equal(c->n, 81);
    for (i = 0; i < c->n; i++) {
        assert_close(c->row[i].rev, 9.9, 0, 0);
        assert_true(c->row[i].U >= 0.33 && c->row[i].U <= 1.18);
        if (c->row[i].run_no == 356) {
            /* README: at beta = +30 deg, Y' = +0.0166 and N' = +0.0033 */
            assert_close(c->row[i].Y, 0.0166, 0.01, 0);
            assert_close(c->row[i].N, 0.0033, 0.02, 0);
            n30++;
        }
    }
    assert_int_equal(n30, 2); /* 356 is listed in both groups */
    assert_int_equal(
        vmm_test_run(out, sizeof out,
                     "%s captive --ship data/kvlcc2.ship --params data/kvlcc2_mavmm.params --no-table "
                     "%s/captive.csv",
                     vmm_test_prog(), CAPTIVE_DIR),
        0);
    assert_non_null(strstr(out, "rms_error_X_rel "));
    assert_non_null(strstr(out, "rms_error_Y_rel "));
    assert_non_null(strstr(out, "rms_error_N_rel "));
    free(c);
}

static void test_cli_errors(void **state)
{
    char out[4096];
    const char *dir = vmm_test_tmpdir();
    char p[512];
    (void)state;
    snprintf(p, sizeof p, "%s/c.csv", dir);
    assert_int_equal(vmm_test_write(p, "beta(deg),delta(deg),Speed(m/s),X',Y',N'\n100,0,1,0,0,0\n"), 0);
    assert_int_equal(vmm_test_run(out, sizeof out,
                                  "%s captive --ship data/wpcc.ship --params data/wpcc_mavmm.params %s",
                                  vmm_test_prog(), p),
                     1);
    assert_non_null(strstr(out, "c.csv:2:1: field 'beta(deg)': drift angle 100 deg outside -90..90"));
    assert_int_equal(vmm_test_run(out, sizeof out, "%s captive --ship data/wpcc.ship %s", vmm_test_prog(), p),
                     2);
    assert_int_equal(vmm_test_run(out, sizeof out,
                                  "%s captive --ship data/wpcc.ship --params data/wpcc_mavmm.params "
                                  "--thrust what %s",
                                  vmm_test_prog(), p),
                     2);
}

/* term lists: unknown and duplicate names are usage errors (exit 2) naming the option, the item
 * and the term; a chosen subset is honoured */
static void test_term_list(void **state)
{
    char out[8192], p[512], q[512];
    const char *dir = vmm_test_tmpdir();
    vmm_ship s = wpcc_ship();
    vmm_model m;
    vmm_err err;
    (void)state;
    snprintf(p, sizeof p, "%s/z.csv", dir);
    snprintf(q, sizeof q, "%s/z.params", dir);
    assert_int_equal(
        vmm_test_run(out, sizeof out,
                     "%s simulate --ship data/wpcc.ship --params data/wpcc_mavmm.params --manoeuvre "
                     "zigzag:20/20 --duration 40 --dt 0.05 --out %s",
                     vmm_test_prog(), p),
        0);
    assert_int_equal(vmm_test_run(out, sizeof out,
                                  "%s identify --ship data/wpcc.ship --model avmm --terms 'Xu Yv Nq' "
                                  "%s --out %s",
                                  vmm_test_prog(), p, q),
                     2);
    assert_non_null(strstr(out, "option --terms: item 3: field 'Nq': not a term of the avmm"));
    assert_int_equal(vmm_test_run(out, sizeof out,
                                  "%s identify --ship data/wpcc.ship --model avmm --terms 'Xu Yv,Nv Yv' "
                                  "%s --out %s",
                                  vmm_test_prog(), p, q),
                     2);
    assert_non_null(strstr(out, "option --terms: item 4: field 'Yv': duplicate term"));
    assert_int_equal(vmm_test_run(out, sizeof out,
                                  "%s identify --ship data/wpcc.ship --model avmm --terms "
                                  "'Xu Xuu Xdeltadelta Yv Yr Nv Nr Ndelta Nvvv' %s --out %s",
                                  vmm_test_prog(), p, q),
                     0);
    assert_int_equal(vmm_params_read(&m, &s, q, &err), 0);
    /* a term left out is 0, the chosen ones are identified */
    assert_close(vmm_test_coef(&m, "Yvvv"), 0, 0, 0);
    assert_close(vmm_test_coef(&m, "Nuv"), 0, 0, 0);
    assert_true(vmm_test_coef(&m, "Nvvv") != 0);
    assert_true(vmm_test_coef(&m, "Nr") < 0);
}

/* Hybrid identification on the real data (skipped without them): three HSVA zigzags, the
 * cross-flow MAVMM; without the captive rows its captive errors are far above 0.10 (measured
 * Y' 0.50, N' 1.83: the zigzags' |beta| <= 13 deg cannot fix Yvvv, Nvvv), with them at weight 30
 * both are within 0.10 (measured 0.046, 0.063). */
static void test_hybrid_real_data(void **state)
{
    static const char *const names[] = {"Z_10_10_P", "Z_20_10_S", "Z_35_05"};
    const char *dir = vmm_test_kvlcc2_dir();
    vmm_run runs[3];
    const vmm_run *rp[3];
    const char *np[3];
    vmm_captive *c = malloc(sizeof *c);
    vmm_identify_result *res = malloc(sizeof *res);
    vmm_identify_opts o;
    vmm_ship s;
    vmm_err err;
    double *pred, rel[2][3];
    char p[512];
    int k, pass;
    (void)state;
    assert_non_null(c);
    assert_non_null(res);
    if (VMM_TEST_FLOAT) {
        /* the regressions' normal equations lose their rank in single precision on these runs
           (1 - R^2 of Xdeltadelta, Nur below float resolution): identification is a double job */
        printf("skipped in the float build: identification needs the double core\n");
        free(c);
        free(res);
        skip();
        return;
    }
    if (!dir || vmm_captive_read(c, CAPTIVE_DIR "/captive.csv", &err)) {
        printf("skipped: the HSVA runs or %s are absent\n", CAPTIVE_DIR);
        free(c);
        free(res);
        skip();
    }
    assert_int_equal(vmm_captive_open_water(c, CAPTIVE_DIR "/open_water_characteristics_captive.csv", &err),
                     0);
    assert_int_equal(vmm_ship_read(&s, "data/kvlcc2.ship", &err), 0);
    for (k = 0; k < 3; k++) {
        vmm_run_init(&runs[k]);
        snprintf(p, sizeof p, "%s/HSVA_CPMC_KVLCC2_%s.dat", dir, names[k]);
        assert_int_equal(vmm_hsva_read(&runs[k], p, &err), 0);
        rp[k] = &runs[k];
        np[k] = names[k];
    }
    pred = malloc(3 * c->n * sizeof *pred);
    assert_non_null(pred);
    for (pass = 0; pass < 2; pass++) {
        vmm_identify_opts_default(&o);
        assert_int_equal(vmm_identify_opts_ship_preset(&o, "kvlcc2", &err), 0);
        o.kind = VMM_AVMM;
        o.thrust_source = VMM_THRUST_FROM_REV;
        o.free_terms =
            "Xu Xuu Xrr Xvr Xdeltadelta Yv Yr Yu Yur Ythrust Nv Nr Nu Nur Ndelta Nthrustdelta Nthrust "
            "Nvvdelta Yvvv Nvvv Xvv";
        if (pass) {
            o.captive = c;
            o.captive_weight = 30;
        }
        vmm_identify_result_init(res);
        if (vmm_identify(res, &s, rp, np, 3, &o, &err)) {
            print_error("%s\n", err.msg);
            fail();
        }
        assert_int_equal(res->ncaptive, pass ? c->n : 0);
        assert_int_equal(
            vmm_captive_predict(pred, rel[pass], c, &s, &res->model, VMM_CAPTIVE_THRUST_AUTO, &err), 0);
        vmm_identify_result_free(res);
    }
    assert_true(rel[0][2] > 0.10);
    assert_true(rel[1][1] <= 0.10);
    assert_true(rel[1][2] <= 0.10);
    assert_true(rel[1][1] < rel[0][1] && rel[1][2] < rel[0][2]);
    for (k = 0; k < 3; k++) vmm_run_free(&runs[k]);
    free(pred);
    free(res);
    free(c);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_parse_table),         cmocka_unit_test(test_bad_input),
        cmocka_unit_test(test_predict_truth_model), cmocka_unit_test(test_hybrid_rows_recover_truth),
        cmocka_unit_test(test_simman_table),        cmocka_unit_test(test_cli_errors),
        cmocka_unit_test(test_term_list),           cmocka_unit_test(test_hybrid_real_data),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
