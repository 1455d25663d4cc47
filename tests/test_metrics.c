/* test_metrics: manoeuvre metrics on analytic tracks (straight approach then an exact circle;
 * a piecewise sinusoidal heading), the IMO limit formulas at the L/V regime boundaries, and the
 * position RMSE of known tracks. */
#include <math.h>
#include <string.h>

#include "testutil.h"
#include "vmm/host/metrics.h"

#define DEG (VMM_PI_D / 180.0)

static void add_cols(vmm_run *r, const char *const *names)
{
    for (; *names; names++) assert_true(vmm_run_add_col(r, *names) >= 0);
}

/* straight at speed U on heading psi0 through p0 at t = 0, then a circle of radius R to port
 * (turn = +1) or starboard (turn = -1); samples every dt from -5 s to t_end */
static void circle_track(vmm_run *r, double psi0, double x0, double y0, double U, double R, int turn,
                         double dt, double t_end)
{
    static const char *const cols[] = {"time", "x0", "y0", "psi", NULL};
    long k, k0 = (long)floor(-5.0 / dt + 0.5), k1 = (long)floor(t_end / dt + 0.5);
    vmm_run_init(r);
    add_cols(r, cols);
    for (k = k0; k <= k1; k++) {
        double t = (double)k * dt, row[4];
        row[0] = t;
        if (t <= 0) {
            row[1] = x0 + U * t * cos(psi0);
            row[2] = y0 + U * t * sin(psi0);
            row[3] = psi0;
        } else {
            /* port side unit vector (sin psi, -cos psi); the centre lies R to that side */
            double s = (double)turn, psi = psi0 - s * U * t / R;
            double cx = x0 + s * R * sin(psi0), cy = y0 - s * R * cos(psi0);
            row[1] = cx - s * R * sin(psi);
            row[2] = cy + s * R * cos(psi);
            row[3] = psi;
        }
        assert_int_equal(vmm_run_append(r, row), 0);
    }
}

static void test_turning_circle_track(void **st)
{
    vmm_run r;
    vmm_metrics m;
    vmm_err err;
    int turn;
    double psi0s[3] = {0.0, 0.3, -2.0};
    int i;
    (void)st;
    for (turn = -1; turn <= 1; turn += 2)
        for (i = 0; i < 3; i++) {
            double R = 10, U = 1;
            circle_track(&r, psi0s[i], 3.0, -4.0, U, R, turn, 0.01, 80);
            vmm_metrics_clear(&m);
            assert_int_equal(vmm_turning_metrics_track(&m, &r, 0.0, &err), 0);
            /* closed form: advance = transfer = R, tactical diameter = 2R; chord error
               <= U^2 dt^2 / (8 R) */
            assert_close(m.advance, R, 0, 1e-5);
            assert_close(m.transfer, R, 0, 1e-5);
            assert_close(m.tactical_diameter, 2 * R, 0, 1e-5);
            assert_close(m.t90, R * VMM_PI_D / 2 / U, 0, 1e-6);
            assert_close(m.t180, R * VMM_PI_D / U, 0, 1e-6);
            vmm_run_free(&r);
        }
    /* execute time inside the straight part: advance grows by the extra straight run */
    circle_track(&r, 0.5, 0, 0, 1, 10, 1, 0.01, 80);
    assert_int_equal(vmm_turning_metrics_track(&m, &r, -2.0, &err), 0);
    assert_close(m.advance, 12, 0, 1e-5);
    assert_close(m.transfer, 10, 0, 1e-5);
    /* too short for 180 deg: tactical diameter NaN, advance still there */
    vmm_run_free(&r);
    circle_track(&r, 0.5, 0, 0, 1, 10, 1, 0.01, 20);
    assert_int_equal(vmm_turning_metrics_track(&m, &r, 0.0, &err), 0);
    assert_close(m.advance, 10, 0, 1e-5);
    assert_true(isnan(m.tactical_diameter));
    /* execute time outside the track */
    assert_int_equal(vmm_turning_metrics_track(&m, &r, 100.0, &err), -1);
    assert_non_null(strstr(err.msg, "outside"));
    vmm_run_free(&r);
}

static void test_turning_points(void **st)
{
    vmm_metrics m;
    double p0[2] = {1, 1}, p90[2], p180[2], psi0 = 30 * DEG, a = 7, tr = 3, td = 9;
    (void)st;
    /* build p90, p180 from chosen advance/transfer/diameter in the course frame */
    p90[0] = p0[0] + a * cos(psi0) - tr * sin(psi0);
    p90[1] = p0[1] + a * sin(psi0) + tr * cos(psi0);
    p180[0] = p0[0] + 2 * cos(psi0) + td * sin(psi0); /* other side: |.| */
    p180[1] = p0[1] + 2 * sin(psi0) - td * cos(psi0);
    vmm_metrics_clear(&m);
    vmm_turning_metrics(&m, p0, psi0, p90, p180);
    assert_close(m.advance, a, 1e-12, 0);
    assert_close(m.transfer, tr, 1e-12, 0);
    assert_close(m.tactical_diameter, td, 1e-12, 0);
    vmm_turning_metrics(&m, p0, psi0, NULL, p180);
    assert_true(isnan(m.advance) && isnan(m.transfer));
}

/* psi = psi0 - s * A(t) sin(w t), A = A1 for the first half period, A2 after */
static void sine_track(vmm_run *r, double psi0, int s, double A1, double A2, double w, double dt,
                       double t_end)
{
    static const char *const cols[] = {"time", "psi", NULL};
    long k, n = (long)floor(t_end / dt + 0.5);
    vmm_run_init(r);
    add_cols(r, cols);
    for (k = 0; k <= n; k++) {
        double t = (double)k * dt, row[2];
        double Am = w * t < VMM_PI_D ? A1 : A2;
        row[0] = t;
        row[1] = psi0 - s * Am * sin(w * t);
        assert_int_equal(vmm_run_append(r, row), 0);
    }
}

static void test_zigzag_track(void **st)
{
    vmm_run r;
    vmm_metrics m;
    vmm_err err;
    (void)st;
    /* port first (rudder +20): psi decreases first */
    sine_track(&r, 0.2, 1, 27 * DEG, 24.5 * DEG, 0.1, 0.01, 100);
    vmm_metrics_clear(&m);
    assert_int_equal(vmm_zigzag_metrics_track(&m, &r, 0.0, 20, 20, &err), 0);
    assert_close(m.first_overshoot, 7.0, 0, 1e-5);
    assert_close(m.second_overshoot, 4.5, 0, 1e-5);
    vmm_run_free(&r);
    /* starboard first (rudder -10), coarse sampling: the parabola still finds the peak */
    sine_track(&r, -1.0, -1, 13 * DEG, 12 * DEG, 0.2, 0.1, 60);
    assert_int_equal(vmm_zigzag_metrics_track(&m, &r, 0.0, -10, 10, &err), 0);
    assert_close(m.first_overshoot, 3.0, 0, 1e-3);
    assert_close(m.second_overshoot, 2.0, 0, 1e-3);
    /* the wrong sign of the rudder finds no reversal to port: NaN */
    assert_int_equal(vmm_zigzag_metrics_track(&m, &r, 0.0, 10, 20, &err), 0);
    assert_true(isnan(m.first_overshoot));
    vmm_run_free(&r);
    /* ends before the second peak: second NaN */
    sine_track(&r, 0, 1, 27 * DEG, 24.5 * DEG, 0.1, 0.01, 40);
    assert_int_equal(vmm_zigzag_metrics_track(&m, &r, 0.0, 20, 20, &err), 0);
    assert_close(m.first_overshoot, 7.0, 0, 1e-5);
    assert_true(isnan(m.second_overshoot));
    vmm_run_free(&r);
}

static void test_imo_limits(void **st)
{
    vmm_metrics m;
    (void)st;
    /* 10/10 first overshoot: 10 below 10 s, 5 + LV/2 between, 20 from 30 s */
    assert_close(vmm_imo_first_overshoot_10(9.99), 10, 0, 0);
    assert_close(vmm_imo_first_overshoot_10(10.0), 10, 0, 1e-12);
    assert_close(vmm_imo_first_overshoot_10(20.0), 15, 0, 1e-12);
    assert_close(vmm_imo_first_overshoot_10(29.99), 19.995, 0, 1e-12);
    assert_close(vmm_imo_first_overshoot_10(30.0), 20, 0, 0);
    assert_close(vmm_imo_first_overshoot_10(100.0), 20, 0, 0);
    /* second: 25, 17.5 + 0.75 LV, 40 */
    assert_close(vmm_imo_second_overshoot_10(5.0), 25, 0, 0);
    assert_close(vmm_imo_second_overshoot_10(10.0), 25, 0, 1e-12);
    assert_close(vmm_imo_second_overshoot_10(20.0), 32.5, 0, 1e-12);
    assert_close(vmm_imo_second_overshoot_10(29.99), 39.9925, 0, 1e-12);
    assert_close(vmm_imo_second_overshoot_10(30.0), 40, 0, 0);
    /* assess at model scale: L/V full = (L/V) sqrt(lambda); L = 5, V = 1, lambda 16 -> 20 s */
    vmm_metrics_clear(&m);
    m.is_zigzag = 1;
    m.rudder_deg = -10;
    m.trigger_deg = 10;
    m.first_overshoot = 15.0;
    m.second_overshoot = 32.5;
    vmm_imo_assess(&m, 5, 1, 16);
    assert_close(m.L_over_V, 20, 1e-12, 0);
    assert_close(m.first_overshoot_limit, 15, 1e-12, 0);
    assert_close(m.second_overshoot_limit, 32.5, 1e-12, 0);
    assert_int_equal(m.imo, VMM_IMO_PASS);
    m.second_overshoot = 32.6;
    vmm_imo_assess(&m, 5, 1, 16);
    assert_int_equal(m.imo, VMM_IMO_FAIL);
    /* 20/20: first <= 25, no second limit */
    m.rudder_deg = 20;
    m.trigger_deg = 20;
    m.first_overshoot = 25;
    m.second_overshoot = 99;
    vmm_imo_assess(&m, 5, 1, 16);
    assert_close(m.first_overshoot_limit, 25, 0, 0);
    assert_true(isnan(m.second_overshoot_limit));
    assert_int_equal(m.imo, VMM_IMO_PASS);
    m.first_overshoot = 25.01;
    vmm_imo_assess(&m, 5, 1, 16);
    assert_int_equal(m.imo, VMM_IMO_FAIL);
    /* other zigzags: no criterion */
    m.rudder_deg = 15;
    m.trigger_deg = 15;
    vmm_imo_assess(&m, 5, 1, 16);
    assert_int_equal(m.imo, VMM_IMO_NONE);
    /* a NaN overshoot (not reached) fails */
    m.rudder_deg = 20;
    m.trigger_deg = 20;
    m.first_overshoot = NAN;
    vmm_imo_assess(&m, 5, 1, 16);
    assert_int_equal(m.imo, VMM_IMO_FAIL);
    /* turning: advance <= 4.5 L, tactical diameter <= 5 L, boundaries inclusive */
    vmm_metrics_clear(&m);
    m.is_zigzag = 0;
    m.advance = 4.5 * 7;
    m.tactical_diameter = 5 * 7;
    vmm_imo_assess(&m, 7, 1.18, 45.7);
    assert_close(m.advance_limit, 31.5, 1e-12, 0);
    assert_close(m.tactical_diameter_limit, 35, 1e-12, 0);
    assert_int_equal(m.imo, VMM_IMO_PASS);
    m.tactical_diameter = 35.001;
    vmm_imo_assess(&m, 7, 1.18, 45.7);
    assert_int_equal(m.imo, VMM_IMO_FAIL);
}

static void line_run(vmm_run *r, double t0, double dt, size_t n, double ox, double oy, double vx, double vy)
{
    static const char *const cols[] = {"time", "x0", "y0", NULL};
    size_t k;
    vmm_run_init(r);
    add_cols(r, cols);
    for (k = 0; k < n; k++) {
        double t = t0 + dt * (double)k, row[3] = {t, ox + vx * t, oy + vy * t};
        assert_int_equal(vmm_run_append(r, row), 0);
    }
}

static void test_rmse(void **st)
{
    vmm_run a, b;
    vmm_err err;
    double rmse;
    (void)st;
    /* constant offset (3, 4): RMSE 5, even with sim sampled differently (linear tracks) */
    line_run(&a, 0, 0.1, 101, 0, 0, 1, 0.5);
    line_run(&b, -1, 0.037, 400, 3, 4, 1, 0.5);
    assert_int_equal(vmm_run_rmse(&rmse, &a, &b, &err), 0);
    assert_close(rmse, 5, 1e-12, 0);
    vmm_run_free(&b);
    /* d_n = t_n (sim drifts by 1 m/s in y): RMSE = sqrt(mean t^2), t = 0, 0.1, ..., 10 */
    line_run(&b, 0, 0.1, 101, 0, 0, 1, 1.5);
    assert_int_equal(vmm_run_rmse(&rmse, &a, &b, &err), 0);
    {
        double s = 0;
        int k;
        for (k = 0; k <= 100; k++) s += (0.1 * k) * (0.1 * k);
        assert_close(rmse, sqrt(s / 101), 1e-12, 0);
    }
    /* a NaN measurement is skipped */
    VMM_RUN_AT(&a, 100, 1) = NAN;
    assert_int_equal(vmm_run_rmse(&rmse, &a, &b, &err), 0);
    {
        double s = 0;
        int k;
        for (k = 0; k < 100; k++) s += (0.1 * k) * (0.1 * k);
        assert_close(rmse, sqrt(s / 100), 1e-12, 0);
    }
    vmm_run_free(&b);
    /* no overlap in time: error */
    line_run(&b, 50, 0.1, 10, 0, 0, 1, 1);
    assert_int_equal(vmm_run_rmse(&rmse, &a, &b, &err), -1);
    assert_non_null(strstr(err.msg, "time span"));
    vmm_run_free(&a);
    vmm_run_free(&b);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_turning_circle_track),
        cmocka_unit_test(test_turning_points),
        cmocka_unit_test(test_zigzag_track),
        cmocka_unit_test(test_imo_limits),
        cmocka_unit_test(test_rmse),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
