/*
 * lowpass.c -- the low-pass baseline of method.md sec. 12: first-order Butterworth, forward and
 * backward, on x0, y0, psi; finite-difference body velocities filtered again; finite-difference
 * accelerations.
 *
 * Filter: bilinear-transform first-order Butterworth, K = tan(pi fc / fs),
 *   y[i] = b (x[i] + x[i-1]) - a y[i-1],  b = K / (1 + K),  a = (K - 1) / (K + 1),
 * unity gain at DC. Forward-backward (zero phase, squared magnitude) as scipy's filtfilt: the
 * signal is extended at both ends by odd reflection about its end values over padlen samples,
 * and each pass starts in the steady state of its first value. padlen = min(n - 1,
 * max(6, 3 fs / fc)) (scipy's default is 6; a longer pad removes most of the start-up
 * transient for low cut-offs).
 */
#include "vmm/host/lowpass.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "vmm/host/series.h"

static void pass(double *y, size_t n, double b, double a)
{
    double xprev = y[0], yprev = y[0]; /* steady state for the first value */
    size_t i;
    for (i = 0; i < n; i++) {
        double xi = y[i];
        double yi = b * (xi + xprev) - a * yprev;
        xprev = xi;
        yprev = yi;
        y[i] = yi;
    }
}

int vmm_lowpass_filtfilt(double *y, size_t n, double fs, double fc)
{
    double K, b, a, *e;
    size_t pad, m, i;
    if (n == 0) return 0;
    if (!(fc > 0) || !(fs > 0) || !(fc < 0.5 * fs)) return -1;
    K = tan(VMM_PI_D * fc / fs);
    b = K / (1 + K);
    a = (K - 1) / (K + 1);
    pad = (size_t)(3.0 * fs / fc);
    if (pad < 6) pad = 6;
    if (pad > n - 1) pad = n - 1;
    m = n + 2 * pad;
    e = malloc(m * sizeof *e);
    if (!e) return -1;
    for (i = 0; i < pad; i++) e[i] = 2 * y[0] - y[pad - i];
    memcpy(e + pad, y, n * sizeof *y);
    for (i = 0; i < pad; i++) e[pad + n + i] = 2 * y[n - 1] - y[n - 2 - i];
    pass(e, m, b, a);
    for (i = 0; i < m / 2; i++) {
        double tmp = e[i];
        e[i] = e[m - 1 - i];
        e[m - 1 - i] = tmp;
    }
    pass(e, m, b, a);
    for (i = 0; i < n; i++) y[i] = e[m - 1 - pad - i];
    free(e);
    return 0;
}

/* Linear interpolation of NaN entries of y[n] (stride 1) over t; ends take the nearest value. */
static int fill_missing(double *y, const double *t, size_t n)
{
    size_t i, last = (size_t)-1;
    for (i = 0; i < n; i++) {
        if (!isfinite(y[i])) continue;
        if (last == (size_t)-1) {
            size_t j;
            for (j = 0; j < i; j++) y[j] = y[i];
        } else if (i > last + 1) {
            size_t j;
            for (j = last + 1; j < i; j++)
                y[j] = y[last] + (y[i] - y[last]) * (t[j] - t[last]) / (t[i] - t[last]);
        }
        last = i;
    }
    if (last == (size_t)-1) return -1;
    for (i = last + 1; i < n; i++) y[i] = y[last];
    return 0;
}

int vmm_lowpass_run(vmm_filter_result *res, const double *t, const double *z, size_t n, double fc,
                    vmm_err *err)
{
    double *w = NULL, *d = NULL, fs;
    size_t i, j;
    vmm_filter_result_init(res);
    if (n < 3) return vmm_err_set(err, "low-pass: need at least 3 samples, have %zu", n);
    if (vmm_check_times(t, n, err)) return -1;
    fs = 1.0 / vmm_median_dt(t, n);
    if (!isfinite(fs)) goto nomem;
    if (!(fc > 0) || !(fc < 0.5 * fs))
        return vmm_err_set(err, "low-pass: cut-off %g Hz must be > 0 and below the Nyquist frequency %g Hz",
                           fc, 0.5 * fs);
    res->n = n;
    res->t = malloc(n * sizeof *res->t);
    res->x = malloc(n * VMM_NX * sizeof *res->x);
    res->acc = malloc(n * VMM_NV * sizeof *res->acc);
    res->nis = malloc(n * sizeof *res->nis);
    res->status = calloc(n, 1);
    w = malloc(n * VMM_NX * sizeof *w);
    d = malloc(n * VMM_NX * sizeof *d);
    if (!res->t || !res->x || !res->acc || !res->nis || !res->status || !w || !d) goto nomem;
    memcpy(res->t, t, n * sizeof *t);
    /* w, d: n states each, positions (filtered) then velocities */
    for (j = 0; j < 3; j++) {
        double *col = d; /* scratch n */
        for (i = 0; i < n; i++) col[i] = z[3 * i + j];
        if (fill_missing(col, t, n)) {
            vmm_err_set(err, "low-pass: no finite %s measurement", j == 0 ? "x0" : j == 1 ? "y0" : "psi");
            goto fail;
        }
        if (j == 2) /* unwrap */
            for (i = 1; i < n; i++) {
                double dd = col[i] - col[i - 1];
                col[i] = col[i - 1] + (dd - 2 * VMM_PI_D * floor((dd + VMM_PI_D) / (2 * VMM_PI_D)));
            }
        if (vmm_lowpass_filtfilt(col, n, fs, fc)) goto nomem;
        for (i = 0; i < n; i++) VMM_STATE_AT(w, i)[j] = col[i];
    }
    for (j = 0; j < 3; j++) vmm_diff_span(d + j, VMM_NX, w + j, VMM_NX, t, n, 0);
    for (i = 0; i < n; i++) {
        double cp = cos(VMM_STATE_AT(w, i)[VMM_PSI]), sp = sin(VMM_STATE_AT(w, i)[VMM_PSI]);
        double xd = VMM_STATE_AT(d, i)[VMM_X0], yd = VMM_STATE_AT(d, i)[VMM_Y0];
        VMM_STATE_AT(w, i)[VMM_U] = xd * cp + yd * sp;
        VMM_STATE_AT(w, i)[VMM_V] = -xd * sp + yd * cp;
        VMM_STATE_AT(w, i)[VMM_R] = VMM_STATE_AT(d, i)[VMM_PSI];
    }
    for (j = VMM_U; j < VMM_NX; j++) {
        for (i = 0; i < n; i++) d[i] = VMM_STATE_AT(w, i)[j];
        if (vmm_lowpass_filtfilt(d, n, fs, fc)) goto nomem;
        for (i = 0; i < n; i++) VMM_STATE_AT(w, i)[j] = d[i];
    }
    for (j = 0; j < 3; j++) vmm_diff_span(res->acc + j, VMM_NV, w + VMM_U + j, VMM_NX, t, n, 0);
    for (i = 0; i < n * VMM_NX; i++) res->x[i] = (vmm_real)w[i];
    for (i = 0; i < n; i++) res->nis[i] = NAN;
    free(w);
    free(d);
    return 0;
nomem:
    vmm_err_set(err, "low-pass: out of memory for %zu samples", n);
fail:
    free(w);
    free(d);
    vmm_filter_result_free(res);
    return -1;
}
