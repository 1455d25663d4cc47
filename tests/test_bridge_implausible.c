/* The LCM bridge under absurd but finite input (vmm/host/bridge.h): implausible field values
 * are masked exactly like a NaN, counted per field, noted on stderr at a bounded rate, and the
 * adaptation still runs on the good messages; the channels must differ; lcm-dump --models on a
 * log without models, and an empty log. References: the same messages with the implausible
 * fields set to NaN (bit-identical states), the clean voyage (adaptation), the bounds computed
 * here from the ship file and the run reader's table (README), counts of what was fed in. */
#include "testutil.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "vmm/host/bridge.h"
#include "vmm/host/io.h"
#include "vmm/host/lcmlog.h"
#include "vmm/host/run.h"
#include "vmm/rk4.h"

static vmm_ship ship;
static vmm_model model;
static vmm_system sys;

#define DT    0.1
#define T0_US 1000000000LL
#define DEG   (VMM_PI_D / 180.0)
#define NV    3001 /* the voyage: 300 s at 10 Hz */

static double rudder(double t)
{
    return DEG * (15.0 * sin(2 * VMM_PI_D * t / 47.0) + 8.0 * sin(2 * VMM_PI_D * t / 17.0));
}
static double thrust(double t)
{
    return 10.85 * (1.0 + 0.25 * sin(2 * VMM_PI_D * t / 400.0));
}

static uint64_t rng;
static double urand(void)
{
    rng = rng * 6364136223846793005ULL + 1442695040888963407ULL;
    return ((rng >> 11) + 0.5) / 9007199254740992.0;
}
static double gauss(void)
{
    return sqrt(-2 * log(urand())) * cos(2 * VMM_PI_D * urand());
}

static double truth[NV * VMM_NX];
static vmm_lcm_measurement meas[NV]; /* the clean voyage's messages */

static void voyage(void)
{
    vmm_real x[6] = {0, 0, 0.3, 0.96177, 0, 0};
    size_t k;
    int j;
    rng = 777;
    for (k = 0; k < NV; k++) {
        double t = (double)k * DT;
        vmm_controls c = {(vmm_real)rudder(t), (vmm_real)thrust(t), 0};
        vmm_lcm_measurement *m = &meas[k];
        for (j = 0; j < VMM_NX; j++) VMM_STATE_AT(truth, k)[j] = x[j];
        for (j = 0; j < 10; j++) vmm_rk4_step(x, vmm_system_f, &sys, x, &c, (vmm_real)(DT / 10));
        memset(m, 0, sizeof *m);
        m->utime = T0_US + (int64_t)k * 100000;
        m->x0 = VMM_STATE_AT(truth, k)[VMM_X0] + 0.0167 * gauss();
        m->y0 = VMM_STATE_AT(truth, k)[VMM_Y0] + 0.0167 * gauss();
        m->psi = VMM_STATE_AT(truth, k)[VMM_PSI] + 0.167 * DEG * gauss();
        m->delta = rudder(t);
        m->thrust = thrust(t);
        m->rev = NAN;
        m->valid = VMM_LCM_VALID_X0 | VMM_LCM_VALID_Y0 | VMM_LCM_VALID_PSI | VMM_LCM_VALID_DELTA |
                   VMM_LCM_VALID_THRUST;
    }
}

/* ---- capture of the published states ---- */
typedef struct capture {
    vmm_lcm_filtered_state *s;
    size_t ns, cap;
} capture;

static int cap_emit(void *user, const char *ch, const unsigned char *buf, size_t len)
{
    capture *c = user;
    if (strcmp(ch, VMM_BRIDGE_CH_STATE)) return 0;
    if (c->ns == c->cap) {
        c->cap = c->cap ? 2 * c->cap : 1024;
        c->s = realloc(c->s, c->cap * sizeof *c->s);
        assert_non_null(c->s);
    }
    assert_int_equal(vmm_lcm_filtered_state_decode(&c->s[c->ns], buf, len), VMM_OK);
    c->ns++;
    return 0;
}

static void options(vmm_bridge_options *opt, int adapt)
{
    vmm_bridge_options_default(opt);
    opt->verbose = 0;
    opt->pred_every = 0;
    opt->adapt = adapt;
}

/* The voyage through a bridge, with bad(k, m) altering message k; the counts into *n. */
static void run(capture *cap, vmm_bridge_counts *n, const vmm_bridge_options *opt,
                void (*bad)(size_t, vmm_lcm_measurement *))
{
    vmm_err err;
    vmm_bridge *b;
    size_t k;
    memset(cap, 0, sizeof *cap);
    b = vmm_bridge_new(&sys, opt, cap_emit, cap, &err);
    if (!b) fprintf(stderr, "%s\n", err.msg);
    assert_non_null(b);
    for (k = 0; k < NV; k++) {
        vmm_lcm_measurement m = meas[k];
        if (bad) bad(k, &m);
        vmm_bridge_feed_msg(b, &m);
    }
    *n = *vmm_bridge_counts_get(b);
    vmm_bridge_free(b);
}

/* 25 of the 3001 messages (k = 100, 220, ... 2980) with x0, delta or thrust (in turn) 1e300, or
 * NaN in the reference */
static double bad_value;
static void bad25(size_t k, vmm_lcm_measurement *m)
{
    if (k < 100 || (k - 100) % 120 || k > 2980) return;
    switch (((k - 100) / 120) % 3) {
    case 0: m->x0 = bad_value; break;
    case 1: m->delta = -bad_value; break;
    default: m->thrust = bad_value; break;
    }
}
static void bad_thrust_all(size_t k, vmm_lcm_measurement *m)
{
    (void)k;
    m->thrust = bad_value;
}

static void assert_same_states(const capture *a, const capture *b)
{
    size_t k;
    assert_int_equal(a->ns, b->ns);
    for (k = 0; k < a->ns; k++) {
        assert_int_equal(a->s[k].utime, b->s[k].utime);
        assert_int_equal(a->s[k].status, b->s[k].status);
        assert_memory_equal(a->s[k].x, b->s[k].x, sizeof a->s[k].x);
        assert_memory_equal(a->s[k].P, b->s[k].P, sizeof a->s[k].P);
    }
}

/* 1e300 in 25 messages: masked like NaN (the same states, bit for bit), counted per field, no
 * failed step; with --adapt the estimate takes as many samples and runs as many tests as on the
 * clean voyage. */
static void test_absurd_fields_masked(void **state)
{
    vmm_bridge_options opt;
    capture c_bad, c_nan, c_clean;
    vmm_bridge_counts n_bad, n_nan, n_clean;
    int adapt;
    (void)state;
    for (adapt = 0; adapt < 2; adapt++) {
        options(&opt, adapt);
        bad_value = 1e300;
        run(&c_bad, &n_bad, &opt, bad25);
        bad_value = NAN;
        run(&c_nan, &n_nan, &opt, bad25);
        run(&c_clean, &n_clean, &opt, NULL);
        assert_same_states(&c_bad, &c_nan);
        assert_int_equal(n_bad.implausible[VMM_BRIDGE_FIELD_X0], 9);
        assert_int_equal(n_bad.implausible[VMM_BRIDGE_FIELD_DELTA], 8);
        assert_int_equal(n_bad.implausible[VMM_BRIDGE_FIELD_THRUST], 8);
        assert_int_equal(n_bad.implausible[VMM_BRIDGE_FIELD_Y0] + n_bad.implausible[VMM_BRIDGE_FIELD_PSI] +
                             n_bad.implausible[VMM_BRIDGE_FIELD_REV],
                         0);
        assert_int_equal(n_nan.implausible[VMM_BRIDGE_FIELD_X0], 0); /* NaN is missing, not implausible */
        assert_int_equal(n_bad.masked, 25);
        assert_int_equal(n_bad.errors, 0);
        assert_int_equal(n_bad.states, NV);
        assert_int_equal(n_clean.masked, 0);
        if (adapt) {
            fprintf(stderr, "adaptation: clean adapt_used %lu tests %lu; 25 absurd: %lu, %lu\n",
                    n_clean.adapt_used, n_clean.tests, n_bad.adapt_used, n_bad.tests);
            assert_true(n_clean.adapt_used > 0 && n_clean.tests > 0);
            assert_true(n_bad.adapt_used + 1 >= n_clean.adapt_used);
            assert_int_equal(n_bad.tests, n_clean.tests);
            assert_int_equal(n_bad.adapt_used, n_nan.adapt_used);
        }
        free(c_bad.s);
        free(c_nan.s);
        free(c_clean.s);
    }
}

/* Thrust 1e6 N on every message: above the ship's weight, masked on each (held at 0, as a NaN
 * thrust is), no failed step and no re-initialisation beyond the NaN reference's. */
static void test_absurd_thrust_every_message(void **state)
{
    vmm_bridge_options opt;
    capture c_bad, c_nan;
    vmm_bridge_counts n_bad, n_nan;
    (void)state;
    options(&opt, 0);
    bad_value = 1e6;
    run(&c_bad, &n_bad, &opt, bad_thrust_all);
    bad_value = NAN;
    run(&c_nan, &n_nan, &opt, bad_thrust_all);
    assert_same_states(&c_bad, &c_nan);
    assert_int_equal(n_bad.implausible[VMM_BRIDGE_FIELD_THRUST], NV);
    assert_int_equal(n_bad.masked, NV);
    assert_int_equal(n_bad.errors, n_nan.errors);
    assert_int_equal(n_bad.reinit, n_nan.reinit);
    free(c_bad.s);
    free(c_nan.s);
}

/* The bounds, at and just beyond: |x0|, |y0| <= 1e7 m and |delta| <= 90 deg (the run reader's,
 * README "Bad input"), |thrust| <= m g with m from the ship file and g = 9.80665 m/s^2. */
static void test_bounds(void **state)
{
    vmm_bridge_options opt;
    vmm_bridge *b;
    capture cap;
    vmm_err err;
    vmm_lcm_measurement m;
    const vmm_bridge_counts *n;
    double w = (double)ship.m * 9.80665;
    (void)state;
    assert_true(vmm_run_limit("x0") == 1e7 && vmm_run_limit("y0") == 1e7);
    assert_true(vmm_run_limit("delta") == VMM_PI_D / 2);
    assert_true(isinf(vmm_run_limit("psi")) && isinf(vmm_run_limit("time")));
    options(&opt, 0);
    memset(&cap, 0, sizeof cap);
    b = vmm_bridge_new(&sys, &opt, cap_emit, &cap, &err);
    assert_non_null(b);
    m = meas[0];
    m.x0 = -1e7;
    m.y0 = 1e7;
    m.delta = -VMM_PI_D / 2;
    m.thrust = -w;
    vmm_bridge_feed_msg(b, &m);
    n = vmm_bridge_counts_get(b);
    assert_int_equal(n->masked, 0);
    m = meas[1];
    m.x0 = nextafter(-1e7, -HUGE_VAL);
    vmm_bridge_feed_msg(b, &m);
    m = meas[2];
    m.y0 = nextafter(1e7, HUGE_VAL);
    m.delta = nextafter(VMM_PI_D / 2, HUGE_VAL);
    m.thrust = nextafter(w, HUGE_VAL);
    vmm_bridge_feed_msg(b, &m);
    m = meas[3];
    m.psi = 1e300; /* no bound for the (unwrapped) heading: only non-finite is masked */
    m.rev = 1e300;
    vmm_bridge_feed_msg(b, &m);
    assert_int_equal(n->masked, 2);
    assert_int_equal(n->implausible[VMM_BRIDGE_FIELD_X0], 1);
    assert_int_equal(n->implausible[VMM_BRIDGE_FIELD_Y0], 1);
    assert_int_equal(n->implausible[VMM_BRIDGE_FIELD_DELTA], 1);
    assert_int_equal(n->implausible[VMM_BRIDGE_FIELD_THRUST], 1);
    assert_int_equal(n->implausible[VMM_BRIDGE_FIELD_PSI] + n->implausible[VMM_BRIDGE_FIELD_REV], 0);
    vmm_bridge_free(b);
    free(cap.s);
}

/* Two uses of one channel are refused, naming the option and the other use. */
static void test_channel_conflicts(void **state)
{
    vmm_bridge_options opt;
    vmm_bridge *b;
    capture cap;
    vmm_err err;
    (void)state;
    memset(&cap, 0, sizeof cap);
    options(&opt, 1);
    opt.ch_model = VMM_BRIDGE_CH_STATE;
    assert_null(vmm_bridge_new(&sys, &opt, cap_emit, &cap, &err));
    assert_non_null(strstr(err.msg, "--model-channel"));
    assert_non_null(strstr(err.msg, "state channel"));
    opt.ch_model = VMM_BRIDGE_CH_MEAS;
    assert_null(vmm_bridge_new(&sys, &opt, cap_emit, &cap, &err));
    assert_non_null(strstr(err.msg, "measurement channel"));
    opt.pred_every = 10;
    opt.ch_model = VMM_BRIDGE_CH_PRED;
    assert_null(vmm_bridge_new(&sys, &opt, cap_emit, &cap, &err));
    assert_non_null(strstr(err.msg, "prediction channel"));
    opt.pred_every = 0; /* no predictions: the channel is free */
    b = vmm_bridge_new(&sys, &opt, cap_emit, &cap, &err);
    assert_non_null(b);
    vmm_bridge_free(b);
    options(&opt, 0);
    opt.ch_model = VMM_BRIDGE_CH_STATE; /* no --adapt: no models published */
    b = vmm_bridge_new(&sys, &opt, cap_emit, &cap, &err);
    assert_non_null(b);
    vmm_bridge_free(b);
    opt.ch_state = VMM_BRIDGE_CH_MEAS;
    assert_null(vmm_bridge_new(&sys, &opt, cap_emit, &cap, &err));
    assert_non_null(strstr(err.msg, "--state-channel"));
    options(&opt, 0);
    opt.pred_every = 10;
    opt.ch_pred = VMM_BRIDGE_CH_STATE;
    assert_null(vmm_bridge_new(&sys, &opt, cap_emit, &cap, &err));
    assert_non_null(strstr(err.msg, "--pred-channel"));
}

/* ---- the commands, over file:// logs ---- */
#define BRIDGE_CMD "%s bridge --ship data/wpcc.ship --params data/wpcc_mavmm.params --pred-every 0 "

static void write_log(const char *path, void (*bad)(size_t, vmm_lcm_measurement *))
{
    vmm_lcmlog l;
    vmm_err err;
    size_t k, len;
    assert_int_equal(vmm_lcmlog_create(&l, path, "w", &err), 0);
    for (k = 0; k < NV; k++) {
        vmm_lcm_measurement m = meas[k];
        unsigned char buf[VMM_LCM_MEASUREMENT_SIZE];
        if (bad) bad(k, &m);
        assert_int_equal(vmm_lcm_measurement_encode(buf, sizeof buf, &len, &m), VMM_OK);
        assert_int_equal(vmm_lcmlog_write(&l, m.utime, VMM_BRIDGE_CH_MEAS, buf, len), 0);
    }
    assert_int_equal(vmm_lcmlog_close(&l, &err), 0);
}

static size_t count_str(const char *s, const char *what)
{
    size_t n = 0;
    while ((s = strstr(s, what)) != NULL) {
        n++;
        s += strlen(what);
    }
    return n;
}

static unsigned long count_after(const char *out, const char *name)
{
    const char *p = strstr(out, name);
    assert_non_null(p);
    return strtoul(p + strlen(name), NULL, 10);
}

/* Thrust 1e6 N on all 3001 messages (300 s): a note naming the field, the utime and the bound
 * every 10 s of message time (k = 0, 100, ..., 3000: 31), the later ones counting the 99 left
 * out; the summary's implausible_thrust 3001; --quiet: no note, the same counts. */
static void test_cli_notes(void **state)
{
    static char out[65536];
    const char *dir = vmm_test_tmpdir(), *vmm = vmm_test_prog();
    char in[256], note[256];
    (void)state;
    snprintf(in, sizeof in, "%s/in.log", dir);
    bad_value = 1e6;
    write_log(in, bad_thrust_all);
    assert_int_equal(vmm_test_run(out, sizeof out,
                                  BRIDGE_CMD
                                  "--lcm-url 'file://%s?mode=r' --out-url 'file://%s/o.log?mode=w' 2>&1",
                                  vmm, in, dir),
                     0);
    assert_int_equal(count_str(out, "field 'thrust' = 1e+06 N is implausible"), 31);
    snprintf(note, sizeof note,
             "bridge: utime %lld: field 'thrust' = 1e+06 N is implausible (|thrust| <= %.6g N",
             T0_US + 100 * 100000LL, (double)ship.m * 9.80665);
    assert_non_null(strstr(out, note));
    assert_int_equal(count_str(out, "; 99 more since the last note"), 30);
    assert_int_equal(count_after(out, "implausible_thrust "), NV);
    assert_int_equal(count_after(out, "implausible_x0 "), 0);
    assert_non_null(strstr(out, "bridge: implausible values masked: thrust 3001 (of 3001 messages)"));
    assert_int_equal(
        vmm_test_run(out, sizeof out,
                     BRIDGE_CMD
                     "--quiet --lcm-url 'file://%s?mode=r' --out-url 'file://%s/o.log?mode=w' 2>&1",
                     vmm, in, dir),
        0);
    assert_int_equal(count_str(out, "is implausible"), 0);
    assert_int_equal(count_after(out, "implausible_thrust "), NV);
}

/* --model-channel on the state channel: bad usage (exit 2), refused before anything is read, both
 * options and the channel named. */
static void test_cli_model_channel(void **state)
{
    static char out[8192];
    const char *vmm = vmm_test_prog();
    int rc;
    (void)state;
    rc = vmm_test_run(out, sizeof out, BRIDGE_CMD "--adapt --model-channel VMM_STATE --lcm-url memq://", vmm);
    assert_int_equal(rc, 2);
    assert_non_null(strstr(out, "option --model-channel: 'VMM_STATE' is the state channel"));
    assert_null(strstr(out, "subscribed"));
}

/* An empty file:// log: the bridge says "no message received" and exits 0 (received 0);
 * lcm-dump exits 1. lcm-dump --models on a log of states only: exit 1, nothing written. */
static void test_cli_empty_and_no_models(void **state)
{
    static char out[16384];
    const char *dir = vmm_test_tmpdir(), *vmm = vmm_test_prog();
    char in[256], olog[256], path[512];
    FILE *f;
    (void)state;
    snprintf(in, sizeof in, "%s/empty.log", dir);
    snprintf(olog, sizeof olog, "%s/o.log", dir);
    assert_int_equal(vmm_test_write(in, ""), 0);
    assert_int_equal(vmm_test_run(out, sizeof out,
                                  BRIDGE_CMD "--lcm-url 'file://%s?mode=r' --out-url 'file://%s?mode=w' 2>&1",
                                  vmm, in, olog),
                     0);
    assert_non_null(strstr(out, "bridge: no message received on channel 'VMM_MEASUREMENT'"));
    assert_int_equal(count_after(out, "received "), 0);
    assert_int_equal(vmm_test_run(out, sizeof out, "%s lcm-dump %s --out %s/s.csv 2>&1", vmm, in, dir), 1);
    assert_non_null(strstr(out, "no LCM events found"));
    /* a log with states only */
    write_log(in, NULL);
    assert_int_equal(vmm_test_run(out, sizeof out,
                                  BRIDGE_CMD "--lcm-url 'file://%s?mode=r' --out-url 'file://%s?mode=w' 2>&1",
                                  vmm, in, olog),
                     0);
    assert_null(strstr(out, "no message received"));
    assert_int_equal(vmm_test_run(out, sizeof out, "%s lcm-dump %s --out %s/s.csv --models %s/m.csv 2>&1",
                                  vmm, olog, dir, dir),
                     1);
    assert_non_null(strstr(out, "--models: no model message (vmm.model_t) on channel 'VMM_MODEL'"));
    snprintf(path, sizeof path, "%s/m.csv", dir);
    f = fopen(path, "r");
    assert_null(f);
    snprintf(path, sizeof path, "%s/s.csv", dir);
    f = fopen(path, "r");
    assert_null(f);
    /* without --models the same log dumps */
    assert_int_equal(vmm_test_run(out, sizeof out, "%s lcm-dump %s --out %s/s.csv 2>&1", vmm, olog, dir), 0);
    assert_int_equal(count_after(out, "states "), NV);
}

static int setup(void **state)
{
    vmm_err err;
    (void)state;
    if (vmm_ship_read(&ship, "data/wpcc.ship", &err) ||
        vmm_params_read(&model, &ship, "data/wpcc_mavmm.params", &err)) {
        fprintf(stderr, "%s\n", err.msg);
        return -1;
    }
    if (vmm_system_init(&sys, &ship, &model, VMM_THRUST_GIVEN) != VMM_OK) return -1;
    voyage();
    return 0;
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_absurd_fields_masked),
        cmocka_unit_test(test_absurd_thrust_every_message),
        cmocka_unit_test(test_bounds),
        cmocka_unit_test(test_channel_conflicts),
        cmocka_unit_test(test_cli_notes),
        cmocka_unit_test(test_cli_model_channel),
        cmocka_unit_test(test_cli_empty_and_no_models),
    };
    return cmocka_run_group_tests(tests, setup, NULL);
}
