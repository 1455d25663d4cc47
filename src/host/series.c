/* src/host/series.c -- helpers over sampled series t[n] (vmm/host/series.h): the time check,
 * the median sample interval, and the one differentiator of the filter and the identification. */
#include "vmm/host/series.h"

#include <math.h>
#include <stdlib.h>

#include "vmm/host/num.h"

int vmm_check_times(const double *t, size_t n, vmm_err *err)
{
    size_t i;
    for (i = 0; i < n; i++) {
        if (!isfinite(t[i])) return vmm_err_set_sample(err, i, "sample %zu: time is not finite", i);
        if (i && !(t[i] > t[i - 1]))
            return vmm_err_set_sample(err, i, "sample %zu: time %.17g is not after the previous %.17g (%s)",
                                      i, t[i], t[i - 1], t[i] == t[i - 1] ? "duplicate" : "non-monotonic");
    }
    return 0;
}

double vmm_median_dt(const double *t, size_t n)
{
    double *d, m;
    size_t i;
    if (n < 2) return NAN;
    d = malloc((n - 1) * sizeof *d);
    if (!d) return NAN;
    for (i = 0; i + 1 < n; i++) d[i] = t[i + 1] - t[i];
    qsort(d, n - 1, sizeof *d, vmm_cmp_double);
    m = (n - 1) % 2 ? d[(n - 1) / 2] : 0.5 * (d[(n - 1) / 2 - 1] + d[(n - 1) / 2]);
    free(d);
    return m;
}

void vmm_diff_span(double *dy, size_t ds, const double *y, size_t ys, const double *t, size_t n, double span)
{
    vmm_diff_span_m(dy, ds, y, ys, 1, t, n, span);
}

void vmm_diff_span_m(double *dy, size_t ds, const double *y, size_t ys, size_t m, const double *t, size_t n,
                     double span)
{
    size_t i, j;
    if (span > 0 && n >= 2) {
        /* central differences over +-span/2, at least one sample on each side (one-sided at
           the ends) */
        size_t a = 0, b = 0;
        for (i = 0; i < n; i++) {
            size_t lo, hi;
            double dt;
            while (a < i && t[i] - t[a] > 0.5 * span) a++;
            if (b < i) b = i;
            while (b + 1 < n && t[b + 1] - t[i] <= 0.5 * span + 1e-12) b++;
            lo = a < i ? a : (i > 0 ? i - 1 : 0);
            hi = b > i ? b : (i + 1 < n ? i + 1 : n - 1);
            dt = t[hi] - t[lo];
            for (j = 0; j < m; j++) dy[i * ds + j] = (y[hi * ys + j] - y[lo * ys + j]) / dt;
        }
        return;
    }
    for (j = 0; j < m; j++, dy++, y++) {
        if (n < 2) {
            if (n == 1) dy[0] = 0;
            continue;
        }
        if (n == 2) {
            double d = (y[ys] - y[0]) / (t[1] - t[0]);
            dy[0] = dy[ds] = d;
            continue;
        }
        for (i = 1; i + 1 < n; i++) {
            double h1 = t[i] - t[i - 1], h2 = t[i + 1] - t[i];
            double ym = y[(i - 1) * ys], y0 = y[i * ys], yp = y[(i + 1) * ys];
            dy[i * ds] = (h1 * h1 * yp - h2 * h2 * ym + (h2 * h2 - h1 * h1) * y0) / (h1 * h2 * (h1 + h2));
        }
        {
            /* one-sided second order: the derivative of the parabola through the end 3 points */
            double h1 = t[1] - t[0], h2 = t[2] - t[1];
            double y0 = y[0], y1 = y[ys], y2 = y[2 * ys];
            dy[0] = -(2 * h1 + h2) / (h1 * (h1 + h2)) * y0 + (h1 + h2) / (h1 * h2) * y1 -
                    h1 / (h2 * (h1 + h2)) * y2;
            h1 = t[n - 2] - t[n - 3];
            h2 = t[n - 1] - t[n - 2];
            y0 = y[(n - 3) * ys];
            y1 = y[(n - 2) * ys];
            y2 = y[(n - 1) * ys];
            dy[(n - 1) * ds] = h2 / (h1 * (h1 + h2)) * y0 - (h1 + h2) / (h1 * h2) * y1 +
                               (2 * h2 + h1) / (h2 * (h1 + h2)) * y2;
        }
    }
}
