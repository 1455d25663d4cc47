/* Plots (vmm/host/plot.h, `vmm plot`): every kind draws a non-empty SVG and PNG from synthetic
 * runs; the SVG has one group (one path) per plotted series named by the legend; the data blocks
 * of the script equal the run values bit for bit; the hull outline and the Monte Carlo band are
 * checked against values computed here independently; bad input gives clear errors. */
#include "testutil.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include "vmm/host/plot.h"
#include "vmm/host/plot_ecdf.h"
#include "vmm/host/plot_captive.h"
#include "vmm/host/plot_cv.h"
#include "vmm/host/run.h"
#include "vmm/host/io.h"

static char dir[128];

/* ------------------------------------------------------------------ helpers */

static char *slurp(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    char *s;
    long n;
    if (!f) return NULL;
    fseek(f, 0, SEEK_END);
    n = ftell(f);
    fseek(f, 0, SEEK_SET);
    s = malloc((size_t)n + 1);
    if (!s) {
        fclose(f);
        return NULL;
    }
    if (fread(s, 1, (size_t)n, f) != (size_t)n) {
        free(s);
        fclose(f);
        return NULL;
    }
    s[n] = '\0';
    fclose(f);
    if (len) *len = (size_t)n;
    return s;
}

/* A turning-circle-like run: straight, then a circle of radius R turning to starboard.
 * Values are deliberately not round so that the %.17g round trip is exercised. */
static void make_run(vmm_run *run, size_t n, double R, double y_off, int with_uvr)
{
    static const char *const all[] = {"time", "x0", "y0", "psi", "u", "v", "r", "delta"};
    size_t ncol = with_uvr ? 8 : 5, i;
    const char *cols5[] = {"time", "x0", "y0", "psi", "delta"};
    vmm_run_init(run);
    for (i = 0; i < ncol; i++) assert_true(vmm_run_add_col(run, with_uvr ? all[i] : cols5[i]) >= 0);
    for (i = 0; i < n; i++) {
        double t = 0.1 * (double)i + 1.0 / 3.0, U = 0.96177, x, y, psi, r = 0, delta = 0, v = 0;
        double row[8];
        double t0 = 0.1 * (double)n / 8;
        if (t <= t0) {
            x = U * t;
            y = 0;
            psi = 0;
        } else {
            double a = (t - t0) * U / R;
            x = U * t0 + R * sin(a);
            y = R * (1 - cos(a));
            psi = a;
            r = U / R;
            delta = -35 * VMM_PI_D / 180;
            v = -0.0123456789;
        }
        row[0] = t;
        row[1] = x;
        row[2] = y + y_off;
        row[3] = psi;
        if (with_uvr) {
            row[4] = U;
            row[5] = v;
            row[6] = r;
            row[7] = delta;
        } else row[4] = delta;
        assert_int_equal(vmm_run_append(run, row), 0);
    }
}

static void write_run(const vmm_run *run, const char *name, char *path, size_t size)
{
    vmm_err err;
    snprintf(path, size, "%s/%s", dir, name);
    if (vmm_run_write(run, path, &err)) {
        print_error("%s\n", err.msg);
        fail();
    }
}

/* Rough SVG check: XML prolog, <svg ... </svg>, balanced <g> groups. */
static void check_svg(const char *path)
{
    size_t len, opens = 0, closes = 0;
    char *s = slurp(path, &len), *p;
    assert_non_null(s);
    assert_true(len > 1000);
    assert_non_null(strstr(s, "<?xml"));
    assert_non_null(strstr(s, "<svg"));
    assert_non_null(strstr(s, "</svg>"));
    for (p = s; (p = strstr(p, "<g")) != NULL; p += 2)
        if (p[2] == ' ' || p[2] == '>') {
            char *e = strchr(p, '>');
            if (!(e && e[-1] == '/')) opens++;
        }
    for (p = s; (p = strstr(p, "</g>")) != NULL; p += 4) closes++;
    assert_int_equal(opens, closes);
    free(s);
}

static void check_png(const char *path)
{
    static const unsigned char sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    size_t len;
    char *s = slurp(path, &len);
    assert_non_null(s);
    assert_true(len > 2000);
    assert_memory_equal(s, sig, 8);
    free(s);
}

/* Series groups of a gnuplot SVG: titles[k] (the legend name, or gnuplot_plot_N for notitle) and
 * the number of <path and <polygon elements inside each group (a series drawn with points only:
 * minus the number of markers). Returns the number of groups. Groups that are
 * key-only redraws (no path) are not counted. */
static size_t svg_series(const char *svg, char titles[][128], int *paths, size_t max)
{
    size_t n = 0;
    const char *p = svg;
    while ((p = strstr(p, "<g id=\"gnuplot_plot_")) != NULL && n < max) {
        const char *q = p, *t = strstr(p, "<title>"), *te;
        int depth = 0, np = 0, nu = 0;
        /* walk to the end of this group */
        for (;;) {
            const char *go = strstr(q, "<g"), *gc = strstr(q, "</g>"), *pp = strstr(q, "<path"),
                       *pg = strstr(q, "<polygon"), *pu = strstr(q, "<use");
            if (pg && (!pp || pg < pp)) pp = pg;
            if (pu && (!pp || pu < pp)) pp = pu;
            const char *next = gc;
            if (go && go < next) next = go;
            if (pp && pp < next) next = pp;
            if (!next) break;
            if (next == pp) {
                if (pp[1] == 'u') nu++;
                else np++;
                q = pp + 4;
                continue;
            }
            if (next == go) {
                depth++;
                q = go + 2;
                continue;
            }
            depth--;
            q = gc + 4;
            if (depth == 0) break;
        }
        if (t && t < q) {
            te = strstr(t, "</title>");
            snprintf(titles[n], 128, "%.*s", (int)(te - t - 7), t + 7);
        } else titles[n][0] = '\0';
        paths[n] = np ? np : -nu; /* point series: minus the number of markers */
        p = q;
        n++;
    }
    return n;
}

/* The data block $name of a script: rows x cols values into v (malloc'd). */
static double *read_block(const char *script, const char *name, size_t *rows, size_t *cols)
{
    char head[64];
    const char *p, *end;
    double *v = NULL;
    size_t n = 0, cap = 0, c = 0;
    snprintf(head, sizeof head, "$%s << EOD\n", name);
    p = strstr(script, head);
    if (!p) return NULL;
    p += strlen(head);
    end = strstr(p, "\nEOD\n");
    *rows = 0;
    while (p < end) {
        const char *eol = strchr(p, '\n');
        size_t k = 0;
        if (!eol || eol > end) eol = end;
        if (*p != '#' && eol > p) {
            const char *q = p;
            while (q < eol) {
                char *e;
                double x = strtod(q, &e);
                if (e == q) break;
                if (n == cap) {
                    cap = cap ? 2 * cap : 1024;
                    v = realloc(v, cap * sizeof *v);
                }
                v[n++] = x;
                k++;
                q = e;
            }
            if (c == 0) c = k;
            assert_int_equal(k, c);
            (*rows)++;
        }
        p = eol + 1;
    }
    *cols = c;
    return v;
}

static int same(double a, double b)
{
    return (isnan(a) && isnan(b)) || a == b;
}

/* ------------------------------------------------------------------ PNG pixels */

static unsigned be32(const unsigned char *p)
{
    return (unsigned)p[0] << 24 | (unsigned)p[1] << 16 | (unsigned)p[2] << 8 | p[3];
}

static int paeth(int a, int b, int c)
{
    int p = a + b - c, pa = abs(p - a), pb = abs(p - b), pc = abs(p - c);
    return pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
}

/* Decodes an 8-bit RGB or RGBA, non-interlaced PNG (what pngcairo and libgd write) into rgb
 * (malloc'd, w * h * 3 bytes). Independent of gnuplot: zlib's inflate and the PNG filters. */
static unsigned char *png_rgb(const char *path, unsigned *w, unsigned *h)
{
    size_t len, pos = 8, nz = 0;
    unsigned char *s = (unsigned char *)slurp(path, &len), *z, *raw, *rgb;
    unsigned bpp = 0, x, y, c;
    uLongf rawlen;
    assert_non_null(s);
    z = malloc(len);
    assert_non_null(z);
    *w = *h = 0;
    while (pos + 12 <= len) {
        unsigned n = be32(s + pos);
        const unsigned char *type = s + pos + 4, *data = s + pos + 8;
        if (!memcmp(type, "IHDR", 4)) {
            *w = be32(data);
            *h = be32(data + 4);
            assert_int_equal(data[8], 8);  /* bit depth */
            assert_int_equal(data[12], 0); /* not interlaced */
            bpp = data[9] == 2 ? 3 : data[9] == 6 ? 4 : 0;
            assert_true(bpp > 0);
        } else if (!memcmp(type, "IDAT", 4)) {
            memcpy(z + nz, data, n);
            nz += n;
        }
        pos += 12 + n;
    }
    rawlen = (uLongf)(*h) * (1 + *w * bpp);
    raw = malloc(rawlen);
    rgb = malloc((size_t)*w * *h * 3);
    assert_true(raw && rgb);
    assert_int_equal(uncompress(raw, &rawlen, z, nz), Z_OK);
    for (y = 0; y < *h; y++) {
        unsigned char *row = raw + (size_t)y * (1 + *w * bpp), *cur = row + 1;
        const unsigned char *prev = y ? raw + (size_t)(y - 1) * (1 + *w * bpp) + 1 : NULL;
        for (x = 0; x < *w * bpp; x++) {
            int a = x >= bpp ? cur[x - bpp] : 0, b = prev ? prev[x] : 0,
                cc = prev && x >= bpp ? prev[x - bpp] : 0, v = cur[x];
            switch (row[0]) {
            case 1: v += a; break;
            case 2: v += b; break;
            case 3: v += (a + b) / 2; break;
            case 4: v += paeth(a, b, cc); break;
            default: break;
            }
            cur[x] = (unsigned char)v;
        }
        for (x = 0; x < *w; x++)
            for (c = 0; c < 3; c++) rgb[((size_t)y * *w + x) * 3 + c] = cur[x * bpp + c];
    }
    free(raw);
    free(z);
    free(s);
    return rgb;
}

/* Nothing clipped: every pixel of the picture's outer frame (3 px) is background (white), so
 * no label, key or tic text runs off the picture. Returns the number of inked frame pixels. */
static size_t png_inked_border(const char *path)
{
    unsigned w, h, x, y;
    unsigned char *rgb = png_rgb(path, &w, &h);
    size_t ink = 0;
    assert_true(w > 100 && h > 100);
    for (y = 0; y < h; y++)
        for (x = 0; x < w; x++) {
            const unsigned char *p = rgb + ((size_t)y * w + x) * 3;
            if (x >= 3 && x + 3 < w && y >= 3 && y + 3 < h) continue;
            if (p[0] < 200 || p[1] < 200 || p[2] < 200) ink++;
        }
    free(rgb);
    return ink;
}

static void check_svg_small(const char *pic);

/* ------------------------------------------------------------------ kinds, both formats */

static void draw_both(vmm_plot_kind kind, const vmm_plot_input *in, size_t nin, const vmm_plot_opts *o,
                      const char *stem)
{
    char out[256];
    vmm_err err;
    err.msg[0] = '\0';
    snprintf(out, sizeof out, "%s/%s.svg", dir, stem);
    if (vmm_plot_runs(kind, in, nin, out, o, &err)) {
        print_error("%s\n", err.msg);
        fail();
    }
    check_svg(out);
    snprintf(out, sizeof out, "%s/%s.png", dir, stem);
    if (vmm_plot_runs(kind, in, nin, out, o, &err)) {
        print_error("%s\n", err.msg);
        fail();
    }
    check_png(out);
}

static void expect_titles(const char *svgpath, const char *const *want, size_t nwant, size_t ngroups)
{
    char *s = slurp(svgpath, NULL), titles[64][128];
    int paths[64];
    size_t n, k, j;
    assert_non_null(s);
    n = svg_series(s, titles, paths, 64);
    if (n != ngroups) {
        print_error("%s: %zu series groups, expected %zu\n", svgpath, n, ngroups);
        fail();
    }
    /* one path per plotted line series; filled bands may be split into several polygons, the
     * Monte Carlo realisations (one series) into one path per realisation;
     * measured samples drawn as points: one marker each (and one in the key) */
    for (k = 0; k < n; k++) {
        size_t tl = strlen(titles[k]);
        int fill = !strcmp(titles[k], "Monte Carlo range") || !strcmp(titles[k], "±2σ") ||
                   (tl > 13 && !strcmp(titles[k] + tl - 13, " realisations")); /* one line per realisation */
        if (fill ? paths[k] < 1 : paths[k] != 1 && paths[k] > -2) {
            print_error("%s: series '%s' drawn with %d elements\n", svgpath, titles[k], paths[k]);
            fail();
        }
    }
    for (j = 0; j < nwant; j++) {
        int found = 0;
        for (k = 0; k < n; k++) found |= !strcmp(titles[k], want[j]);
        if (!found) {
            print_error("%s: no series titled '%s'\n", svgpath, want[j]);
            fail();
        }
    }
    free(s);
}

static void test_track(void **state)
{
    vmm_run a, b;
    vmm_plot_input in[2] = {{&a, "runs/a_1.csv", NULL}, {&b, "runs/b.csv", "sim 2"}};
    vmm_plot_opts o;
    char svg[256], gp[256];
    (void)state;
    make_run(&a, 300, 12.5, 0, 1);
    make_run(&b, 250, 14.0, 0.75, 0);
    vmm_plot_opts_init(&o);
    o.outline_every = 5;
    draw_both(VMM_PLOT_TRACK, in, 2, &o, "track");
    snprintf(svg, sizeof svg, "%s/track.svg", dir);
    {
        /* two tracks and two outline series (the second untitled) */
        const char *want[] = {"a_1.csv", "sim 2", "ship every 5 s"};
        expect_titles(svg, want, 3, 4);
    }
    /* equal scale is requested, y0 across, x0 up */
    snprintf(gp, sizeof gp, "%s/track.gp", dir);
    {
        char *s = slurp(gp, NULL);
        assert_non_null(s);
        assert_non_null(strstr(s, "set size ratio -1"));
        assert_non_null(strstr(s, "set xlabel 'y0 [m]"));
        free(s);
    }
    vmm_run_free(&a);
    vmm_run_free(&b);
}

static void test_timeseries_compare(void **state)
{
    vmm_run a, b, c;
    vmm_plot_input in[3] = {{&a, "meas.csv", NULL}, {&b, "sim_lvmm.csv", NULL}, {&c, "x.csv", "MAVMM"}};
    char svg[256];
    (void)state;
    make_run(&a, 200, 10, 0, 1);
    make_run(&b, 200, 11, 0.3, 1);
    make_run(&c, 180, 9, -0.2, 0); /* no u v r: absent from those panels */
    draw_both(VMM_PLOT_TIMESERIES, in, 2, NULL, "ts");
    snprintf(svg, sizeof svg, "%s/ts.svg", dir);
    {
        const char *want[] = {"meas.csv", "sim_lvmm.csv"};
        expect_titles(svg, want, 2, 10); /* 5 panels x 2 runs */
    }
    draw_both(VMM_PLOT_COMPARE, in, 3, NULL, "cmp");
    snprintf(svg, sizeof svg, "%s/cmp.svg", dir);
    {
        /* track: 3 runs + 3 outlines; psi, delta: 3 each; r u v: 2 each */
        const char *want[] = {"meas.csv", "sim_lvmm.csv", "MAVMM"};
        expect_titles(svg, want, 3, 6 + 3 + 3 + 3 * 2);
    }
    vmm_run_free(&a);
    vmm_run_free(&b);
    vmm_run_free(&c);
}

/* A filter output as `vmm filter` writes it (smoothed states, variances, innovations). */
static void make_filtered(vmm_run *f, const vmm_run *m)
{
    static const char *const cols[] = {"time", "x0",   "y0",    "psi",      "u",        "v",        "r",
                                       "P_x0", "P_y0", "P_psi", "innov_x0", "innov_y0", "innov_psi"};
    size_t i, j;
    vmm_run_init(f);
    for (j = 0; j < 13; j++) assert_true(vmm_run_add_col(f, cols[j]) >= 0);
    for (i = 0; i < m->n; i++) {
        double row[13];
        for (j = 0; j < 7; j++) row[j] = VMM_RUN_AT(m, i, j) + (j ? 0.01 * sin((double)i) : 0);
        row[7] = row[8] = 0.0004 + 1e-5 * (double)i;
        row[9] = 3e-5;
        row[10] = 0.01 * cos((double)i);
        row[11] = -0.01 * sin((double)i);
        row[12] = 0.001 * sin(0.3 * (double)i);
        assert_int_equal(vmm_run_append(f, row), 0);
    }
}

static void test_filter(void **state)
{
    vmm_run m, f;
    vmm_plot_input in[2] = {{&m, "meas.csv", NULL}, {&f, "filtered.csv", NULL}};
    char svg[256];
    (void)state;
    make_run(&m, 200, 10, 0, 1);
    make_filtered(&f, &m);
    draw_both(VMM_PLOT_FILTER, in, 2, NULL, "filter");
    snprintf(svg, sizeof svg, "%s/filter.svg", dir);
    {
        /* track: measured + smoothed; 3 panels x (band, measured, smoothed); innovations: 3 */
        const char *want[] = {"meas.csv", "filtered.csv", "±2σ", "smoothed",
                              "measured", "x0",           "y0",  "psi [deg]"};
        expect_titles(svg, want, 8, 2 + 9 + 3);
    }
    {
        /* the innovations: x0, y0 on the left axis [m], psi on the right one [deg] */
        char gp[256], *s;
        snprintf(gp, sizeof gp, "%s/filter.gp", dir);
        s = slurp(gp, NULL);
        assert_non_null(s);
        assert_non_null(strstr(s, "set ylabel 'innovation x0, y0 [m]'"));
        assert_non_null(strstr(s, "set y2label 'innovation psi [deg]'"));
        assert_non_null(strstr(s, "$filt using 1:($10*180/pi) axes x1y2 with lines"));
        free(s);
    }
    /* the filtered file alone (no measurement) also draws */
    draw_both(VMM_PLOT_FILTER, &in[1], 1, NULL, "filter1");
    vmm_run_free(&m);
    vmm_run_free(&f);
}

/* The layout `vmm filter` writes (no innovation columns, nis): the innovation panel shows the
 * residuals measured - smoothed (heading wrapped), and a NIS panel is added. */
static void test_filter_ekf_layout(void **state)
{
    static const char *const cols[] = {"time",  "x0",    "y0",    "psi",   "u",    "v",
                                       "r",     "u_dot", "v_dot", "r_dot", "P_x0", "P_y0",
                                       "P_psi", "P_u",   "P_v",   "P_r",   "nis",  "delta"};
    vmm_run m, f;
    vmm_plot_input in[2] = {{&m, "meas.csv", NULL}, {&f, "out.csv", "EKF + RTS"}};
    char svg[256], gp[256], *s;
    double *v;
    size_t i, j, rows, nc;
    (void)state;
    make_run(&m, 150, 10, 0, 1);
    /* measured heading near +pi, smoothed near -pi: the residual must wrap */
    for (i = 0; i < m.n; i++) VMM_RUN_AT(&m, i, 3) += 3.1;
    vmm_run_init(&f);
    for (j = 0; j < 18; j++) assert_true(vmm_run_add_col(&f, cols[j]) >= 0);
    for (i = 0; i < m.n; i++) {
        double row[18];
        for (j = 0; j < 18; j++) row[j] = 0.5;
        row[0] = VMM_RUN_AT(&m, i, 0);
        row[1] = VMM_RUN_AT(&m, i, 1) - 0.01 * cos((double)i);
        row[2] = VMM_RUN_AT(&m, i, 2) + 0.02 * sin((double)i);
        row[3] = VMM_RUN_AT(&m, i, 3) - 2 * VMM_PI_D + 0.003;
        row[10] = row[11] = 1e-4;
        row[12] = 1e-6;
        row[16] = 3 + sin((double)i);
        assert_int_equal(vmm_run_append(&f, row), 0);
    }
    draw_both(VMM_PLOT_FILTER, in, 2, NULL, "filterekf");
    snprintf(svg, sizeof svg, "%s/filterekf.svg", dir);
    {
        /* track 2; 3 x (band, measured - smoothed, the smoothed zero line); NIS + chi2 line 2 */
        const char *want[] = {"meas.csv", "EKF + RTS", "normalised innovation squared", "±2σ"};
        expect_titles(svg, want, 4, 2 + 9 + 2);
    }
    snprintf(gp, sizeof gp, "%s/filterekf.gp", dir);
    s = slurp(gp, NULL);
    assert_non_null(s);
    assert_non_null(strstr(s, "measured - smoothed"));
    /* the states as deviations from the smoothed track, each in its unit, the +-2 sigma band
     * around zero (not on the track's scale); the legends in the right margin, off the data */
    assert_non_null(strstr(s, "set ylabel 'Δx0 [m]'"));
    assert_non_null(strstr(s, "set ylabel 'Δpsi [deg]'"));
    assert_non_null(strstr(s, "$filt using 1:(-2*sqrt($5)):(2*sqrt($5)) with filledcurves"));
    assert_non_null(strstr(s, "$filt using 1:(-2*sqrt($7)*180/pi):(2*sqrt($7)*180/pi) with filledcurves"));
    assert_non_null(strstr(s, "$resid every 2 using 1:($4*180/pi) with points")); /* 150 markers: decimated */
    assert_non_null(strstr(s, "set key outside right"));
    assert_null(strstr(s, "[m], [deg]"));
    v = read_block(s, "resid", &rows, &nc);
    assert_non_null(v);
    assert_int_equal(rows, m.n);
    assert_int_equal(nc, 4);
    for (i = 0; i < rows; i++) {
        assert_close(v[i * 4 + 1], 0.01 * cos((double)i), 0, 1e-12);
        assert_close(v[i * 4 + 2], -0.02 * sin((double)i), 0, 1e-12);
        assert_close(v[i * 4 + 3], -0.003, 0, 1e-9);
    }
    free(v);
    free(s);
    vmm_run_free(&m);
    vmm_run_free(&f);
}

/* Monte Carlo, wide layout: nominal + K realisations; the band must be their min and max. */
static void make_mc(vmm_run *w, size_t n, size_t K)
{
    size_t i, k, j;
    char name[32];
    static const char *const q[] = {"x0", "y0", "psi", "u", "v", "r"};
    make_run(w, n, 10, 0, 1);
    for (k = 1; k <= K; k++)
        for (j = 0; j < 6; j++) {
            snprintf(name, sizeof name, "%s_mc%zu", q[j], k);
            assert_true(vmm_run_add_col(w, name) >= 0);
        }
    for (i = 0; i < n; i++)
        for (k = 1; k <= K; k++)
            for (j = 0; j < 6; j++) {
                int src = vmm_run_col(w, q[j]);
                snprintf(name, sizeof name, "%s_mc%zu", q[j], k);
                VMM_RUN_AT(w, i, vmm_run_col(w, name)) =
                    (k == 2 && i > n / 2) ? NAN /* a realisation that stopped */
                                          : VMM_RUN_AT(w, i, src) * (1 + 0.02 * ((double)k - 2.5)) +
                                                0.001 * sin((double)(i * k));
            }
}

static void test_montecarlo(void **state)
{
    vmm_run w, meas;
    vmm_plot_input in[1] = {{&w, "mc.csv", "nominal"}};
    vmm_plot_input mi = {&meas, "measured.csv", NULL};
    vmm_plot_opts o;
    char svg[256], gp[256], *s;
    double *band;
    size_t rows, cols, i, k;
    (void)state;
    make_mc(&w, 150, 4);
    make_run(&meas, 150, 10.3, 0.1, 1);
    vmm_plot_opts_init(&o);
    o.measured = &mi;
    draw_both(VMM_PLOT_MONTECARLO, in, 1, &o, "mc");
    snprintf(svg, sizeof svg, "%s/mc.svg", dir);
    {
        /* track: realisations, nominal, outline, measured; 4 panels x (band, nominal, measured) */
        const char *want[] = {"4 realisations", "nominal", "measured.csv", "Monte Carlo range"};
        expect_titles(svg, want, 4, 4 + 12);
    }
    snprintf(gp, sizeof gp, "%s/mc.gp", dir);
    s = slurp(gp, NULL);
    assert_non_null(s);
    band = read_block(s, "band", &rows, &cols);
    assert_non_null(band);
    assert_int_equal(rows, 150);
    assert_int_equal(cols, 9);
    {
        static const char *const bq[4] = {"psi", "r", "u", "v"};
        for (i = 0; i < rows; i++)
            for (k = 0; k < 4; k++) {
                double lo = INFINITY, hi = -INFINITY;
                size_t r;
                char name[32];
                for (r = 1; r <= 4; r++) {
                    double v;
                    snprintf(name, sizeof name, "%s_mc%zu", bq[k], r);
                    v = VMM_RUN_AT(&w, i, vmm_run_col(&w, name));
                    if (isnan(v)) continue;
                    lo = fmin(lo, v);
                    hi = fmax(hi, v);
                }
                assert_true(band[i * 9 + 1 + 2 * k] == lo);
                assert_true(band[i * 9 + 2 + 2 * k] == hi);
            }
    }
    free(band);
    free(s);
    vmm_run_free(&w);
    vmm_run_free(&meas);
}

/* Monte Carlo, several files: the nominal and one run per realisation on the same grid. */
static void test_montecarlo_files(void **state)
{
    vmm_run r[3];
    vmm_plot_input in[3] = {{&r[0], "nominal.csv", NULL}, {&r[1], "mc1.csv", NULL}, {&r[2], "mc2.csv", NULL}};
    char svg[256];
    vmm_err err;
    (void)state;
    make_run(&r[0], 120, 10, 0, 1);
    make_run(&r[1], 120, 10.5, 0.1, 1);
    make_run(&r[2], 120, 9.5, -0.1, 1);
    draw_both(VMM_PLOT_MONTECARLO, in, 3, NULL, "mcf");
    snprintf(svg, sizeof svg, "%s/mcf.svg", dir);
    {
        const char *want[] = {"2 realisations", "nominal.csv"};
        expect_titles(svg, want, 2, 3 + 8);
    }
    /* a realisation on another grid is refused */
    vmm_run_free(&r[2]);
    make_run(&r[2], 119, 9.5, -0.1, 1);
    snprintf(svg, sizeof svg, "%s/mcbad.svg", dir);
    assert_int_equal(vmm_plot_runs(VMM_PLOT_MONTECARLO, in, 3, svg, NULL, &err), -1);
    assert_non_null(strstr(err.msg, "mc2.csv"));
    assert_non_null(strstr(err.msg, "time grid"));
    for (int k = 0; k < 3; k++) vmm_run_free(&r[k]);
}

/* The wide layout built with vmm_plot_mc_append equals the realisations; vmm_plot_prediction
 * picks montecarlo for it and the one-run compare otherwise. */
static void test_mc_append_prediction(void **state)
{
    vmm_run nom, r1, r2, shortr;
    vmm_err err;
    char out[256];
    size_t i;
    (void)state;
    make_run(&nom, 100, 10, 0, 1);
    make_run(&r1, 100, 10.5, 0.2, 1);
    make_run(&r2, 100, 9.5, -0.2, 0); /* no u v r */
    make_run(&shortr, 60, 9.8, 0, 1); /* stopped early */
    assert_int_equal(vmm_plot_mc_append(&nom, &r1, 1, "r1", &err), 0);
    assert_int_equal(vmm_plot_mc_append(&nom, &r2, 2, "r2", &err), 0);
    assert_int_equal(vmm_plot_mc_append(&nom, &shortr, 3, "r3", &err), 0);
    assert_true(vmm_run_col(&nom, "u_mc2") < 0);
    for (i = 0; i < nom.n; i++) {
        assert_true(VMM_RUN_AT(&nom, i, vmm_run_col(&nom, "y0_mc1")) == VMM_RUN_AT(&r1, i, 2));
        assert_true(VMM_RUN_AT(&nom, i, vmm_run_col(&nom, "psi_mc2")) == VMM_RUN_AT(&r2, i, 3));
        if (i < 60) assert_true(VMM_RUN_AT(&nom, i, vmm_run_col(&nom, "r_mc3")) == VMM_RUN_AT(&shortr, i, 6));
        else assert_true(isnan(VMM_RUN_AT(&nom, i, vmm_run_col(&nom, "r_mc3"))));
    }
    snprintf(out, sizeof out, "%s/pred_mc.svg", dir);
    assert_int_equal(vmm_plot_prediction(&nom, "turning:35", out, NULL, &err), 0);
    {
        const char *want[] = {"3 realisations", "turning:35", "Monte Carlo range"};
        expect_titles(out, want, 3, 3 + 8);
    }
    snprintf(out, sizeof out, "%s/pred.png", dir);
    assert_int_equal(vmm_plot_prediction(&r1, NULL, out, NULL, &err), 0);
    check_png(out);
    /* a realisation longer than the nominal is refused */
    assert_int_equal(vmm_plot_mc_append(&shortr, &r1, 1, "long.csv", &err), -1);
    assert_non_null(strstr(err.msg, "long.csv"));
    /* ... and one on another time grid, leaving the wide run unchanged */
    {
        size_t ncol = nom.ncol;
        VMM_RUN_AT(&shortr, 30, 0) += 0.01;
        assert_int_equal(vmm_plot_mc_append(&nom, &shortr, 4, "grid.csv", &err), -1);
        assert_non_null(strstr(err.msg, "grid.csv:32"));
        assert_int_equal(nom.ncol, ncol);
    }
    vmm_run_free(&nom);
    vmm_run_free(&r1);
    vmm_run_free(&r2);
    vmm_run_free(&shortr);
}

/* ------------------------------------------------------------------ data and geometry */

static void test_data_blocks_equal_run(void **state)
{
    vmm_run a, back;
    char csv[256], out[256], gp[256], *s;
    double *v;
    size_t rows, cols, i, j;
    vmm_err err;
    const char *argv_labels = "--label 'first run'";
    (void)state;
    make_run(&a, 321, 7.25, 0.125, 1);
    VMM_RUN_AT(&a, 17, 5) = NAN; /* a missing sample stays missing */
    write_run(&a, "data.csv", csv, sizeof csv);
    snprintf(out, sizeof out, "%s/data.svg", dir);
    assert_int_equal(vmm_test_run(NULL, 0, "%s plot compare %s %s %s --out %s", vmm_test_prog(), csv, csv,
                                  argv_labels, out),
                     0);
    snprintf(gp, sizeof gp, "%s/data.gp", dir);
    s = slurp(gp, NULL);
    assert_non_null(s);
    /* the script reads what the file holds: compare with the file read back */
    vmm_run_init(&back);
    assert_int_equal(vmm_run_read(&back, csv, &err), 0);
    v = read_block(s, "run1", &rows, &cols);
    assert_non_null(v);
    assert_int_equal(rows, back.n);
    assert_int_equal(cols, 8); /* time x0 y0 psi r delta u v */
    {
        static const char *const order[] = {"time", "x0", "y0", "psi", "r", "delta", "u", "v"};
        for (j = 0; j < 8; j++) {
            int c = vmm_run_col(&back, order[j]);
            assert_true(c >= 0);
            for (i = 0; i < rows; i++)
                if (!same(v[i * cols + j], VMM_RUN_AT(&back, i, c))) {
                    print_error("row %zu column %s: script %.17g, file %.17g\n", i, order[j], v[i * cols + j],
                                VMM_RUN_AT(&back, i, c));
                    fail();
                }
        }
    }
    assert_true(isnan(v[17 * cols + 7]));
    assert_non_null(strstr(s, "title 'first run'"));
    assert_non_null(strstr(s, "title 'data.csv'"));
    free(v);
    free(s);
    vmm_run_free(&a);
    vmm_run_free(&back);
}

/* The hull outline: its bow vertex is L/2 ahead of the position along the heading, its
 * shoulders B/2 to either side; the outline times are every 'outline_every' seconds. */
/* The turning circle dimensioned on a track: a straight run at speed U, then from t0 = 15 s a
 * circle of radius R to starboard; the rudder execute is the last sample before delta moves
 * (t_exec < t0). Reference: the geometry, with x1 = U t0 where the circle starts: the 90 deg
 * point at (x1 + R, R), the 180 deg point at (x1, 2 R), so advance = x1 + R - x_exec,
 * transfer = R, tactical diameter = 2 R; IMO limits 4.5 L and 5 L. */
static void test_turning_marks(void **state)
{
    vmm_run a;
    vmm_plot_input in[1] = {{&a, "tc.csv", NULL}};
    vmm_plot_opts o;
    char gp[256], out[256], want[128], *s;
    const double R = 12.5, U = 0.96177;
    double t_exec, x_exec, x1 = U * 15.0, adv;
    (void)state;
    make_run(&a, 1200, R, 0, 1);     /* 120 s: a full circle takes 2 pi R / U = 82 s */
    t_exec = VMM_RUN_AT(&a, 146, 0); /* rows 0..146 have t <= t0 = 15 s */
    x_exec = U * t_exec;
    adv = x1 + R - x_exec;
    vmm_plot_opts_init(&o);
    o.L = 2.0; /* IMO: advance <= 9 m, tactical diameter <= 10 m: the circle fails */
    draw_both(VMM_PLOT_TRACK, in, 1, &o, "tcmarks");
    snprintf(gp, sizeof gp, "%s/tcmarks.gp", dir);
    s = slurp(gp, NULL);
    assert_non_null(s);
    /* the metric labels with the values of the geometry (%.4g; the 90 and 180 deg points
     * interpolated between 0.1 s samples: well inside the last digit) */
    snprintf(want, sizeof want, "set label 'advance %.4g m (%.2f L)'", adv, adv / o.L);
    assert_non_null(strstr(s, want));
    snprintf(want, sizeof want, "set label 'transfer %.4g m (%.2f L)'", R, R / o.L);
    assert_non_null(strstr(s, want));
    snprintf(want, sizeof want, "set label 'tactical diameter %.4g m (%.2f L)'", 2 * R, 2 * R / o.L);
    assert_non_null(strstr(s, want));
    /* the execute, 90 and 180 deg points, marked with the times of the geometry */
    snprintf(want, sizeof want, "set label 'execute (t = %.4g s)'", t_exec);
    assert_non_null(strstr(s, want));
    snprintf(want, sizeof want, "set label '90° (t = %.4g s)'", 15.0 + 0.5 * VMM_PI_D * R / U);
    assert_non_null(strstr(s, want));
    snprintf(want, sizeof want, "set label '180° (t = %.4g s)'", 15.0 + VMM_PI_D * R / U);
    assert_non_null(strstr(s, want));
    /* the dimension arrows: advance from the execute point north to (x_exec + R, 0), transfer
     * from there east to the 90 deg point (gnuplot x = east, y = north) */
    {
        const char *p = strstr(s, "set arrow from ");
        double ax, ay, bx, by;
        int found = 0;
        for (; p; p = strstr(p + 1, "set arrow from "))
            if (sscanf(p, "set arrow from %lf,%lf to %lf,%lf", &ax, &ay, &bx, &by) == 4 &&
                strstr(p, " heads ") && strstr(p, " heads ") < strchr(p, '\n')) {
                if (found == 0) {
                    assert_close(ax, 0, 0, 1e-9);
                    assert_close(ay, x_exec, 0, 1e-6);
                    assert_close(bx, 0, 0, 1e-9);
                    assert_close(by, x1 + R, 0, 1e-3);
                } else if (found == 1) {
                    assert_close(bx, R, 0, 1e-3);
                    assert_close(by, x1 + R, 0, 1e-3);
                } else if (found == 2) {
                    assert_close(ax, 0, 0, 1e-9);
                    assert_close(ay, x1, 0, 1e-3);
                    assert_close(bx, 2 * R, 0, 1e-3);
                    assert_close(by, x1, 0, 1e-3);
                }
                found++;
            }
        assert_int_equal(found, 3);
    }
    /* the IMO limit lines and the verdict */
    assert_non_null(strstr(s, "set label 'IMO advance limit 4.5 L = 9 m'"));
    assert_non_null(strstr(s, "set label 'IMO tactical diameter limit 5 L = 10 m'"));
    assert_non_null(strstr(s, "advance <= 9 m, tactical diameter <= 10 m: fail"));
    assert_non_null(strstr(s, "set xlabel 'y0 [m]"));
    free(s);
    snprintf(out, sizeof out, "%s/tcmarks.png", dir);
    assert_int_equal(png_inked_border(out), 0);
    /* without the ship length: the marks, no limit lines, and the note why */
    vmm_plot_opts_init(&o);
    draw_both(VMM_PLOT_TRACK, in, 1, &o, "tcmarks0");
    snprintf(gp, sizeof gp, "%s/tcmarks0.gp", dir);
    s = slurp(gp, NULL);
    assert_non_null(s);
    snprintf(want, sizeof want, "set label 'advance %.4g m'", adv);
    assert_non_null(strstr(s, want));
    assert_null(strstr(s, "IMO advance limit"));
    assert_non_null(strstr(s, "IMO limits need the ship length"));
    free(s);
    /* a large turn (a passing limit) and a run that never turns 90 deg: no marks */
    vmm_plot_opts_init(&o);
    o.L = 10.0;
    draw_both(VMM_PLOT_TRACK, in, 1, &o, "tcmarks10");
    snprintf(gp, sizeof gp, "%s/tcmarks10.gp", dir);
    s = slurp(gp, NULL);
    assert_non_null(strstr(s, "advance <= 45 m, tactical diameter <= 50 m: pass"));
    free(s);
    vmm_run_free(&a);
    make_run(&a, 200, R, 0, 1); /* 20 s: 24 deg of turn */
    draw_both(VMM_PLOT_TRACK, in, 1, &o, "tcmarks_none");
    snprintf(gp, sizeof gp, "%s/tcmarks_none.gp", dir);
    s = slurp(gp, NULL);
    assert_null(strstr(s, "set label 'advance"));
    assert_null(strstr(s, "set arrow"));
    free(s);
    vmm_run_free(&a);
}

/* A 10/10 zigzag: psi = -A sin(w t) [deg], the rudder +10 deg from the second sample until the
 * heading passes -10 deg, then -10 deg until it passes +10 deg, and so on. Reference: both
 * overshoots A - 10 deg on the sides of the sine's extremes (the first below, a port rudder
 * turning the heading down); L/V = 2 s < 10 s, so the IMO limits are 10 and 25 deg. */
static void test_zigzag_overlay(void **state)
{
    static const char *const cols[] = {"time", "x0", "y0", "psi", "u", "v", "r", "delta"};
    const double A = 17.0, w = 0.2;
    vmm_run z;
    vmm_plot_input in[1] = {{&z, "zz.csv", NULL}};
    vmm_plot_opts o;
    char gp[256], out[256], *s;
    double rud = 0;
    size_t i, j;
    (void)state;
    vmm_run_init(&z);
    for (j = 0; j < 8; j++) assert_true(vmm_run_add_col(&z, cols[j]) >= 0);
    for (i = 0; i < 800; i++) {
        double t = 0.1 * (double)i, psi = -A * sin(w * t), row[8];
        if (i == 1) rud = 10;
        else if (rud > 0 && psi <= -10) rud = -10;
        else if (rud < 0 && psi >= 10) rud = 10;
        row[0] = t;
        row[1] = t;
        row[2] = 0;
        row[3] = psi * VMM_PI_D / 180;
        row[4] = 1;
        row[5] = 0;
        row[6] = -A * w * cos(w * t) * VMM_PI_D / 180;
        row[7] = rud * VMM_PI_D / 180;
        assert_int_equal(vmm_run_append(&z, row), 0);
    }
    vmm_plot_opts_init(&o);
    o.L = 2.0;
    draw_both(VMM_PLOT_COMPARE, in, 1, &o, "zz");
    snprintf(gp, sizeof gp, "%s/zz.gp", dir);
    s = slurp(gp, NULL);
    assert_non_null(s);
    /* one panel: psi - psi0 and delta overlaid (no separate delta panel), in degrees */
    assert_non_null(strstr(s, "set ylabel 'ψ - ψ0, δ [deg]'"));
    assert_null(strstr(s, "set ylabel 'delta [deg]'"));
    assert_non_null(strstr(s, "title 'ψ - ψ0'"));
    assert_non_null(strstr(s, "title 'δ'"));
    /* the trigger lines, the overshoots at their levels, the limits */
    assert_non_null(strstr(s, "set arrow from graph 0, first 10 to graph 1, first 10 nohead"));
    assert_non_null(strstr(s, "set arrow from graph 0, first -10 to graph 1, first -10 nohead"));
    assert_non_null(strstr(s, "set label '+trigger 10°'"));
    assert_non_null(strstr(s, "set label '1st overshoot 7°'"));
    assert_non_null(strstr(s, "set label '2nd overshoot 7°'"));
    {
        const char *p = strstr(s, "set label '1st overshoot");
        double y;
        assert_non_null(p);
        assert_int_equal(sscanf(strstr(p, "first "), "first %lf", &y), 1);
        assert_close(y, -A, 0, 2e-3); /* below: the first turn goes to port */
        p = strstr(s, "set label '2nd overshoot");
        assert_int_equal(sscanf(strstr(p, "first "), "first %lf", &y), 1);
        assert_close(y, A, 0, 2e-3);
    }
    assert_non_null(strstr(s, "set label 'IMO 1st overshoot limit 10°'"));
    assert_non_null(strstr(s, "set label 'IMO 2nd overshoot limit 25°'"));
    /* the narrow track's slot: narrower than half the picture, the time series from its edge
     * across the rest */
    {
        const char *p = strstr(s, "set size ratio -1 ");
        double tw, sw, sh, ox, oy;
        assert_non_null(p);
        assert_int_equal(sscanf(p, "set size ratio -1 %lf,1", &tw), 1);
        assert_true(tw >= 0.28 && tw < 0.45);
        p = strstr(s, "set size noratio ");
        assert_non_null(p);
        assert_int_equal(sscanf(p, "set size noratio %lf,%lf\nset origin %lf,%lf", &sw, &sh, &ox, &oy), 4);
        assert_close(ox, tw, 0, 1e-4);
        assert_close(sw, 1 - tw, 0, 1e-4);
    }
    /* the r panel's tics from its range (+-A w deg/s): 3 to 8 intervals, never crowded */
    {
        const char *p = strstr(s, "set ylabel 'r [deg/s]'");
        double step, span = 2 * A * w;
        assert_non_null(p);
        p = strstr(p, "set ytics ");
        assert_non_null(p);
        assert_int_equal(sscanf(p, "set ytics %lf", &step), 1);
        assert_true(span / step >= 3 && span / step <= 8);
    }
    free(s);
    snprintf(out, sizeof out, "%s/zz.png", dir);
    assert_int_equal(png_inked_border(out), 0);
    /* the same at a scale of 100: full-scale L/V 20 s, limits 15 and 32.5 deg */
    o.lambda = 100;
    draw_both(VMM_PLOT_COMPARE, in, 1, &o, "zz100");
    snprintf(gp, sizeof gp, "%s/zz100.gp", dir);
    s = slurp(gp, NULL);
    assert_non_null(strstr(s, "set label 'IMO 1st overshoot limit 15°'"));
    assert_non_null(strstr(s, "set label 'IMO 2nd overshoot limit 32.5°'"));
    free(s);
    vmm_run_free(&z);
}

/* The picture at path, drawn with status rc (err its message): no error, and no inked pixel
 * on its border (no clipped text). */
static void assert_unclipped(const char *path, int rc, const vmm_err *err)
{
    size_t ink;
    if (rc) {
        print_error("%s\n", err->msg);
        fail();
    }
    ink = png_inked_border(path);
    if (ink) {
        print_error("%s: %zu inked pixels on the picture's border (clipped text)\n", path, ink);
        fail();
    }
}

/* Under the sanitizers the PNG renders are skipped: the pixels are gnuplot's rendering of the
 * same scripts, whose writers run under the sanitizers in the annotation tests; the plain suite
 * renders them. 1: skipped (the caller returns after skip()). */
static int renders_skipped(void)
{
    if (!VMM_TEST_SAN) return 0;
    printf("skipped under the sanitizers: the plain suite renders the pictures\n");
    return 1;
}

/* Every kind rendered to PNG: no text runs off the picture (the outer frame of pixels is
 * background), at the default size and at an extreme aspect. */
static void test_png_not_clipped_body(void **state);
static void test_png_not_clipped(void **state)
{
    if (renders_skipped()) {
        skip();
        return;
    }
    test_png_not_clipped_body(state);
}
static void test_png_not_clipped_body(void **state)
{
    static const struct {
        int w, h;
    } sizes[] = {{0, 0}, {1400, 500}, {600, 900}};
    vmm_run a, b, fl, w;
    vmm_plot_input in2[2] = {{&a, "measured_run_with_a_long_name.csv", NULL}, {&b, "simulated.csv", NULL}};
    vmm_plot_input fin[2] = {{&a, "meas.csv", NULL}, {&fl, "filtered.csv", NULL}};
    vmm_plot_input mcin[1] = {{&w, "mc.csv", "nominal"}};
    vmm_plot_opts o;
    char out[256];
    size_t z;
    (void)state;
    make_run(&a, 900, 10, 0, 1);
    make_run(&b, 900, 11, 0.3, 1);
    make_filtered(&fl, &a);
    make_mc(&w, 300, 3);
    for (z = 0; z < sizeof sizes / sizeof sizes[0]; z++) {
        struct {
            vmm_plot_kind kind;
            const vmm_plot_input *in;
            size_t n;
            const char *name;
        } k[] = {{VMM_PLOT_TRACK, in2, 2, "track"},
                 {VMM_PLOT_TIMESERIES, in2, 2, "timeseries"},
                 {VMM_PLOT_COMPARE, in2, 2, "compare"},
                 {VMM_PLOT_FILTER, fin, 2, "filter"},
                 {VMM_PLOT_MONTECARLO, mcin, 1, "montecarlo"}};
        size_t i;
        for (i = 0; i < sizeof k / sizeof k[0]; i++) {
            vmm_err err;
            vmm_plot_opts_init(&o);
            o.L = 3.0;
            o.width = sizes[z].w;
            o.height = sizes[z].h;
            if (k[i].kind == VMM_PLOT_MONTECARLO) /* the title of vmm predict --monte-carlo --plot */
                o.title = "zigzag:20/20: 14 of 40 Monte Carlo draws completed, 26 failed (left out)";
            snprintf(out, sizeof out, "%s/clip_%s_%zu.png", dir, k[i].name, z);
            assert_unclipped(out, vmm_plot_runs(k[i].kind, k[i].in, k[i].n, out, &o, &err), &err);
        }
    }
    vmm_run_free(&a);
    vmm_run_free(&b);
    vmm_run_free(&fl);
    vmm_run_free(&w);
}

static void test_outline_geometry(void **state)
{
    vmm_run a;
    vmm_plot_input in = {&a, "a.csv", NULL};
    vmm_plot_opts o;
    vmm_err err;
    char out[256], gp[256], *s;
    double *v;
    size_t rows, cols, k;
    const double L = 2.5, B = 0.4, every = 3.0;
    (void)state;
    make_run(&a, 400, 8, 0, 1);
    vmm_plot_opts_init(&o);
    o.L = L;
    o.B = B;
    o.outline_every = every;
    o.script_only = 1;
    snprintf(out, sizeof out, "%s/geom.svg", dir);
    assert_int_equal(vmm_plot_runs(VMM_PLOT_TRACK, &in, 1, out, &o, &err), 0);
    snprintf(gp, sizeof gp, "%s/geom.gp", dir);
    s = slurp(gp, NULL);
    assert_non_null(s);
    v = read_block(s, "outline1", &rows, &cols);
    assert_non_null(v);
    assert_int_equal(cols, 2);
    /* 10 vertices per outline; time span 39.9 s -> outlines at t0 + 0, 3, ..., 39 : 14 */
    assert_int_equal(rows % 10, 0);
    assert_int_equal(rows / 10, 14);
    for (k = 0; k < rows / 10; k++) {
        size_t i = (size_t)llround((double)k * every / 0.1); /* sample index of the outline */
        double x = VMM_RUN_AT(&a, i, 1), y = VMM_RUN_AT(&a, i, 2), p = VMM_RUN_AT(&a, i, 3);
        const double *bow = &v[(k * 10 + 4) * 2], *stbd = &v[(k * 10 + 6) * 2];
        assert_close(bow[0], x + L / 2 * cos(p), 0, 1e-12);
        assert_close(bow[1], y + L / 2 * sin(p), 0, 1e-12);
        /* starboard shoulder (0.2 L forward, B/2 to starboard) */
        assert_close(stbd[0], x + 0.2 * L * cos(p) - B / 2 * sin(p), 0, 1e-12);
        assert_close(stbd[1], y + 0.2 * L * sin(p) + B / 2 * cos(p), 0, 1e-12);
    }
    free(v);
    free(s);
    vmm_run_free(&a);
}

/* ------------------------------------------------------------------ errors */

static void expect_msg(const char *msg, const char *const *frags)
{
    size_t k;
    for (k = 0; frags[k]; k++)
        if (!strstr(msg, frags[k])) {
            print_error("message '%s' lacks '%s'\n", msg, frags[k]);
            fail();
        }
}

static void test_errors_api(void **state)
{
    vmm_run a, one;
    vmm_plot_input in = {&a, "nopsi.csv", NULL};
    vmm_err err;
    char out[256];
    (void)state;
    snprintf(out, sizeof out, "%s/err.svg", dir);
    /* missing column for the kind */
    vmm_run_init(&a);
    assert_true(vmm_run_add_col(&a, "time") >= 0);
    assert_true(vmm_run_add_col(&a, "x0") >= 0);
    assert_true(vmm_run_add_col(&a, "y0") >= 0);
    assert_true(vmm_run_add_col(&a, "delta") >= 0);
    {
        double r0[4] = {0, 0, 0, 0}, r1[4] = {1, 1, 0, 0}, r2[4] = {0.5, 2, 0, 0};
        assert_int_equal(vmm_run_append(&a, r0), 0);
        assert_int_equal(vmm_run_append(&a, r1), 0);
        assert_int_equal(vmm_plot_runs(VMM_PLOT_TRACK, &in, 1, out, NULL, &err), -1);
        {
            const char *f[] = {"nopsi.csv", "column 'psi' missing", "track", NULL};
            expect_msg(err.msg, f);
        }
        assert_int_equal(vmm_plot_runs(VMM_PLOT_TIMESERIES, &in, 1, out, NULL, &err), -1);
        {
            const char *f[] = {"nopsi.csv", "'psi'", "timeseries", NULL};
            expect_msg(err.msg, f);
        }
        assert_int_equal(vmm_plot_runs(VMM_PLOT_FILTER, &in, 1, out, NULL, &err), -1);
        {
            const char *f[] = {"nopsi.csv", "'psi'", "filter", NULL};
            expect_msg(err.msg, f);
        }
        /* non-monotonic time (a generated run: lines count from 2, the third row is line 4) */
        assert_true(vmm_run_add_col(&a, "psi") >= 0);
        assert_int_equal(vmm_run_append(&a, NULL), 0);
        VMM_RUN_AT(&a, 2, 0) = r2[0];
        assert_int_equal(vmm_plot_runs(VMM_PLOT_TRACK, &in, 1, out, NULL, &err), -1);
        {
            const char *f[] = {"nopsi.csv:4", "column 'time'", "increase", NULL};
            expect_msg(err.msg, f);
        }
    }
    /* one row */
    make_run(&one, 1, 10, 0, 1);
    in.run = &one;
    in.path = "one.csv";
    assert_int_equal(vmm_plot_runs(VMM_PLOT_TRACK, &in, 1, out, NULL, &err), -1);
    {
        const char *f[] = {"one.csv", "1 row", "at least 2", NULL};
        expect_msg(err.msg, f);
    }
    /* bad extension, missing gnuplot */
    vmm_run_free(&one);
    make_run(&one, 20, 10, 0, 1);
    assert_int_equal(vmm_plot_runs(VMM_PLOT_TRACK, &in, 1, "x.pdf", NULL, &err), -1);
    {
        const char *f[] = {"x.pdf", ".svg or .png", NULL};
        expect_msg(err.msg, f);
    }
    {
        vmm_plot_opts o;
        vmm_plot_opts_init(&o);
        o.gnuplot = "/nonexistent/gnuplot";
        assert_int_equal(vmm_plot_runs(VMM_PLOT_TRACK, &in, 1, out, &o, &err), -1);
        {
            const char *f[] = {"gnuplot", "gnuplot-nox", NULL};
            expect_msg(err.msg, f);
        }
    }
    vmm_run_free(&a);
    vmm_run_free(&one);
}

static void test_errors_cli(void **state)
{
    char out[4096], csv[256], bad[256], pic[256];
    vmm_run a;
    (void)state;
    make_run(&a, 50, 10, 0, 0);
    write_run(&a, "cli.csv", csv, sizeof csv);
    snprintf(pic, sizeof pic, "%s/cli.svg", dir);
    /* gnuplot missing from PATH */
    assert_int_not_equal(vmm_test_run(out, sizeof out,
                                      "env PATH=/nonexistent VMM_GNUPLOT= %s plot track %s --out %s",
                                      vmm_test_prog(), csv, pic),
                         0);
    {
        const char *f[] = {"gnuplot", "not found on PATH", "gnuplot-nox", NULL};
        expect_msg(out, f);
    }
    /* a column missing for the kind (no r u v is fine for timeseries; no x0 for track is not) */
    assert_int_equal(
        vmm_test_run(out, sizeof out, "%s plot timeseries %s --out %s", vmm_test_prog(), csv, pic), 0);
    snprintf(bad, sizeof bad, "%s/nox.csv", dir);
    vmm_test_write(bad, "time,y0,psi,delta\n0,0,0,0\n1,1,0,0\n");
    assert_int_not_equal(
        vmm_test_run(out, sizeof out, "%s plot track %s --out %s", vmm_test_prog(), bad, pic), 0);
    {
        const char *f[] = {"nox.csv", "column 'x0' missing", NULL};
        expect_msg(out, f);
    }
    /* non-monotonic time in a file: the line is named */
    vmm_test_write(bad, "time,x0,y0,psi,delta\n0,0,0,0,0\n1,1,0,0,0\n0.5,2,0,0,0\n");
    assert_int_not_equal(
        vmm_test_run(out, sizeof out, "%s plot track %s --out %s", vmm_test_prog(), bad, pic), 0);
    {
        const char *f[] = {"nox.csv:4", "time", NULL};
        expect_msg(out, f);
    }
    /* one row, and a header only */
    vmm_test_write(bad, "time,x0,y0,psi,delta\n0,0,0,0,0\n");
    assert_int_not_equal(
        vmm_test_run(out, sizeof out, "%s plot track %s --out %s", vmm_test_prog(), bad, pic), 0);
    {
        const char *f[] = {"nox.csv", "1 row", NULL};
        expect_msg(out, f);
    }
    vmm_test_write(bad, "time,x0,y0,psi,delta\n");
    assert_int_not_equal(
        vmm_test_run(out, sizeof out, "%s plot track %s --out %s", vmm_test_prog(), bad, pic), 0);
    {
        const char *f[] = {"nox.csv", NULL};
        expect_msg(out, f);
    }
    /* usage errors */
    assert_int_equal(vmm_test_run(out, sizeof out, "%s plot circles %s --out %s", vmm_test_prog(), csv, pic),
                     2);
    {
        const char *f[] = {"unknown kind 'circles'", NULL};
        expect_msg(out, f);
    }
    assert_int_equal(vmm_test_run(out, sizeof out, "%s plot track %s", vmm_test_prog(), csv), 2);
    {
        const char *f[] = {"--out", NULL};
        expect_msg(out, f);
    }
    /* a picture and the script next to it */
    assert_int_equal(vmm_test_run(out, sizeof out, "%s plot track %s --out %s/cli.png --size 400x300",
                                  vmm_test_prog(), csv, dir),
                     0);
    snprintf(pic, sizeof pic, "%s/cli.png", dir);
    check_png(pic);
    snprintf(pic, sizeof pic, "%s/cli.gp", dir);
    {
        struct stat st;
        assert_int_equal(stat(pic, &st), 0);
    }
    /* the kept script redraws the picture by itself */
    assert_int_equal(
        vmm_test_run(out, sizeof out, "cd %s && rm -f cli.png && gnuplot cli.gp && test -s cli.png", dir), 0);
    /* --ship: the outline has the ship's length and beam (the first outline sits at the start) */
    {
        vmm_ship ship;
        vmm_err err;
        char *s;
        double *v;
        size_t rows, cols;
        assert_int_equal(vmm_ship_read(&ship, "data/wpcc.ship", &err), 0);
        assert_int_equal(
            vmm_test_run(out, sizeof out,
                         "%s plot track %s --ship data/wpcc.ship --script-only --out %s/ship.svg",
                         vmm_test_prog(), csv, dir),
            0);
        snprintf(pic, sizeof pic, "%s/ship.gp", dir);
        s = slurp(pic, NULL);
        assert_non_null(s);
        v = read_block(s, "outline1", &rows, &cols);
        assert_non_null(v);
        /* psi = 0 at the start: bow at x0 + L/2; the starboard shoulder at y0 + B/2 */
        assert_close(v[4 * 2 + 0], VMM_RUN_AT(&a, 0, 1) + 0.5 * (double)ship.L, 0, 1e-12);
        assert_close(v[6 * 2 + 1], VMM_RUN_AT(&a, 0, 2) + 0.5 * (double)ship.B, 0, 1e-12);
        free(v);
        free(s);
    }
    vmm_run_free(&a);
}

/* vmm predict --plot: the predicted turning circle drawn with the ship's outline; replay draws
 * the run against the simulation; vmm filter --plot draws the filter picture. */
static void test_predict_plot(void **state)
{
    char out[4096], pic[256], csv[256], *s;
    vmm_ship ship;
    vmm_err err;
    double *v;
    size_t rows, cols;
    (void)state;
    snprintf(pic, sizeof pic, "%s/tc.svg", dir);
    assert_int_equal(vmm_test_run(out, sizeof out,
                                  "%s predict --ship data/wpcc.ship --params data/wpcc_mavmm.params "
                                  "--manoeuvre turning:35 --plot %s",
                                  vmm_test_prog(), pic),
                     0);
    assert_non_null(strstr(out, "tactical_diameter"));
    check_svg(pic);
    {
        const char *want[] = {"turning:35"};
        expect_titles(pic, want, 1, 2 + 5); /* track + outline, 5 panels */
    }
    /* the outline is the ship's: bow L/2 ahead of the start position (heading 0 at the origin) */
    assert_int_equal(vmm_ship_read(&ship, "data/wpcc.ship", &err), 0);
    snprintf(pic, sizeof pic, "%s/tc.gp", dir);
    s = slurp(pic, NULL);
    assert_non_null(s);
    v = read_block(s, "outline1", &rows, &cols);
    assert_non_null(v);
    assert_close(v[4 * 2], 0.5 * (double)ship.L, 0, 1e-9);
    assert_close(v[4 * 2 + 1], 0, 0, 1e-9);
    free(v);
    free(s);
    /* replay: the measured run and the simulation */
    snprintf(csv, sizeof csv, "%s/zz.csv", dir);
    assert_int_equal(
        vmm_test_run(out, sizeof out,
                     "%s simulate --ship data/wpcc.ship --params data/wpcc_mavmm.params "
                     "--manoeuvre zigzag:20/20 --noise-pos 0.05 --noise-psi 0.5 --dt 0.1 --out %s",
                     vmm_test_prog(), csv),
        0);
    snprintf(pic, sizeof pic, "%s/rep.png", dir);
    assert_int_equal(vmm_test_run(out, sizeof out,
                                  "%s predict --ship data/wpcc.ship --params data/wpcc_mavmm.params "
                                  "--manoeuvre replay:%s --plot %s",
                                  vmm_test_prog(), csv, pic),
                     0);
    assert_non_null(strstr(out, "rmse"));
    check_png(pic);
    /* vmm filter --plot: the filter picture of the run and the filter output */
    {
        char fout[256];
        snprintf(fout, sizeof fout, "%s/zzf.csv", dir);
        snprintf(pic, sizeof pic, "%s/zzf.svg", dir);
        assert_int_equal(vmm_test_run(out, sizeof out,
                                      "%s filter --ship data/wpcc.ship --params data/wpcc_mavmm.params "
                                      "%s --out %s --plot %s",
                                      vmm_test_prog(), csv, fout, pic),
                         0);
        check_svg(pic);
        {
            /* track 2; 3 x (measured - smoothed, band, zero line); NIS 2 */
            const char *want[] = {"zz.csv", "zzf.csv", "±2σ", "normalised innovation squared"};
            expect_titles(pic, want, 4, 2 + 9 + 2);
        }
    }
    /* --monte-carlo N --plot: N realisations around the nominal, whose data equal the plain
     * prediction's; needs an identified model with its covariance (vmm identify) */
    {
        char params[256], *s1, *s2;
        double *a, *b;
        size_t ra, ca, rb, cb, i;
        snprintf(params, sizeof params, "%s/id.params", dir);
        struct stat st;
        if (stat("data/wpcc_sim/zigzag_20_20.csv", &st) != 0) {
            print_message("data/wpcc_sim not made (make data): --monte-carlo --plot not tested\n");
        } else {
            assert_int_equal(
                vmm_test_run(out, sizeof out,
                             "%s identify --ship data/wpcc.ship --model mavmm "
                             "data/wpcc_sim/zigzag_20_20.csv data/wpcc_sim/zigzag_-10_10.csv --out %s",
                             vmm_test_prog(), params),
                0);
            snprintf(pic, sizeof pic, "%s/mcp.svg", dir);
            assert_int_equal(
                vmm_test_run(out, sizeof out,
                             "%s predict --ship data/wpcc.ship --params %s --manoeuvre turning:35 "
                             "--monte-carlo 6 --seed 3 --plot %s",
                             vmm_test_prog(), params, pic),
                0);
            assert_non_null(strstr(out, "advance_mean"));
            check_svg(pic);
            {
                const char *want[] = {"6 realisations", "turning:35", "Monte Carlo range"};
                expect_titles(pic, want, 3, 3 + 8);
            }
            snprintf(pic, sizeof pic, "%s/nom.svg", dir);
            assert_int_equal(
                vmm_test_run(out, sizeof out,
                             "%s predict --ship data/wpcc.ship --params %s --manoeuvre turning:35 "
                             "--plot %s",
                             vmm_test_prog(), params, pic),
                0);
            snprintf(pic, sizeof pic, "%s/mcp.gp", dir);
            s1 = slurp(pic, NULL);
            snprintf(pic, sizeof pic, "%s/nom.gp", dir);
            s2 = slurp(pic, NULL);
            assert_non_null(s1);
            assert_non_null(s2);
            a = read_block(s1, "run1", &ra, &ca);
            b = read_block(s2, "run1", &rb, &cb);
            assert_non_null(a);
            assert_non_null(b);
            assert_int_equal(ra, rb);
            assert_int_equal(ca, cb);
            for (i = 0; i < ra * ca; i++) assert_true(same(a[i], b[i]));
            free(a);
            free(b);
            free(s1);
            free(s2);
        }
    }
    /* a bad picture name is an error, after the metrics */
    assert_int_not_equal(vmm_test_run(out, sizeof out,
                                      "%s predict --ship data/wpcc.ship --params data/wpcc_mavmm.params "
                                      "--manoeuvre turning:35 --plot %s/tc.pdf",
                                      vmm_test_prog(), dir),
                         0);
    assert_non_null(strstr(out, ".svg or .png"));
}

/* scripts/report.sh (make report) on two small demo runs without the shared data: the index
 * lists every part with its status; a missing part says why; present parts have their content. */
static void test_report(void **state)
{
    char out[8192], demo[256], rep[256], path[300], *idx, *pg;
    (void)state;
    snprintf(demo, sizeof demo, "%s/demo", dir);
    snprintf(rep, sizeof rep, "%s/report", dir);
    assert_int_equal(
        vmm_test_run(
            out, sizeof out,
            "mkdir -p %s && %s simulate --ship data/wpcc.ship --params data/wpcc_mavmm.params "
            "--manoeuvre zigzag:20/20 --noise-pos 0.01 --noise-psi 0.1 --dt 0.1 --out %s/zz20.csv && "
            "%s simulate --ship data/wpcc.ship --params data/wpcc_mavmm.params --manoeuvre turning:-30 "
            "--noise-pos 0.01 --noise-psi 0.1 --dt 0.1 --duration 40 --out %s/tc30.csv",
            demo, vmm_test_prog(), demo, vmm_test_prog(), demo),
        0);
    assert_int_equal(
        vmm_test_run(out, sizeof out,
                     "VMM_REPORT_DEMO=%s VMM_SHARED=/nonexistent VMM_REPORT_MC=5 sh scripts/report.sh %s %s",
                     demo, vmm_test_prog(), rep),
        0);
    assert_non_null(strstr(out, "index.html"));
    snprintf(path, sizeof path, "%s/index.html", rep);
    idx = slurp(path, NULL);
    assert_non_null(idx);
    assert_non_null(strstr(idx, "</html>"));
    assert_non_null(strstr(idx, "href=\"wpcc_sim.html\""));
    assert_non_null(strstr(idx, "href=\"montecarlo.html\""));
    assert_non_null(strstr(idx, "/nonexistent/data/kvlcc2_hsva not present"));
    snprintf(path, sizeof path, "%s/wpcc_sim.html", rep);
    pg = slurp(path, NULL);
    assert_non_null(pg);
    assert_non_null(strstr(pg, "</html>"));
    if (strstr(idx, "identification</td><td class=\"l ok\">ok")) {
        /* identified: coefficients beside the truth, a fit per run with its picture, IMO tables */
        assert_non_null(strstr(pg, "truth &times; 1000"));
        assert_non_null(strstr(pg, ">Nr<"));
        snprintf(path, sizeof path, "%s/wpcc_sim/fit_zz20.svg", rep);
        if (strstr(idx, "fits</td><td class=\"l ok\">ok")) {
            check_svg(path);
            assert_non_null(strstr(pg, "wpcc_sim/fit_tc30.svg"));
        }
        if (strstr(idx, "IMO manoeuvres</td><td class=\"l ok\">ok")) {
            assert_non_null(strstr(pg, "tactical_diameter [m]"));
            assert_non_null(strstr(pg, "IMO (MSC.137(76))"));
        }
        /* the Monte Carlo page: the band and the ECDFs of both manoeuvres, drawn and linked */
        if (strstr(idx, "Monte Carlo</td><td class=\"l ok\">ok")) {
            char *mc;
            snprintf(path, sizeof path, "%s/montecarlo.html", rep);
            mc = slurp(path, NULL);
            assert_non_null(mc);
            assert_non_null(strstr(mc, "<img src=\"wpcc_sim/mc_turning_35.ecdf.svg\""));
            assert_non_null(strstr(mc, "<img src=\"wpcc_sim/mc_zigzag_10_10.ecdf.svg\""));
            assert_non_null(strstr(mc, "<img src=\"wpcc_sim/mc_turning_35.svg\""));
            assert_non_null(strstr(pg, "href=\"montecarlo.html#wpcc_sim\""));
            snprintf(path, sizeof path, "%s/wpcc_sim/mc_zigzag_10_10.ecdf.svg", rep);
            check_svg_small(path);
            free(mc);
        }
    } else {
        /* not identified: the page says so with the command's message, later parts depend on it */
        assert_non_null(strstr(pg, "Missing: vmm identify failed: "));
        assert_non_null(strstr(pg, "needs the identified model"));
    }
    free(idx);
    free(pg);
}

/* ------------------------------------------------------------------ hostile names */

/* File names, labels and titles that would be gnuplot code if written raw into the script: a
 * newline ending the line (then system()), either quote closing the string, a backslash
 * continuing a comment line, a backquote (command substitution), $(...), a macro. */
static const char *const hostile[] = {
    "a\nsystem(\"touch PWNED\")\n#",
    "b'\nsystem('touch PWNED')\n#'",
    "c\"\nsystem(\"touch PWNED\")\n#\"",
    "d`touch PWNED`",
    "e'`touch PWNED`'",
    "f\"`touch PWNED`\"",
    "g$(touch PWNED)",
    "h\\\nsystem(\"touch PWNED\")\n",
    "i\r@x\tsystem(\"touch PWNED\")",
    "j'; system('touch PWNED'); '",
    "k\\",
};
#define NHOSTILE (sizeof hostile / sizeof hostile[0])

/* No file whose name starts with PWNED in d. */
static void assert_no_pwned(const char *d)
{
    char out[4096];
    assert_int_equal(vmm_test_run(out, sizeof out, "cd '%s' && ls -a", d), 0);
    {
        /* ls also lists the hostile names (which contain PWNED): look for a line PWNED */
        const char *p = out;
        for (; (p = strstr(p, "PWNED")) != NULL; p += 5)
            if ((p == out || p[-1] == '\n') && (p[5] == '\n' || p[5] == '\0')) {
                print_error("%s: a hostile name was executed: file PWNED created\n", d);
                fail();
            }
    }
}

/* After every newline of name, the rest of that line must not start a line of the script
 * (fragments of fewer than 4 bytes, such as "#", start ordinary lines too and are skipped). */
static void assert_no_raw_line(const char *script, const char *name)
{
    const char *nl;
    for (nl = strchr(name, '\n'); nl; nl = strchr(nl + 1, '\n')) {
        char frag[128];
        size_t n = strcspn(nl + 1, "\n");
        if (n < 4) continue;
        snprintf(frag, sizeof frag, "\n%.*s", (int)n, nl + 1);
        if (strstr(script, frag)) {
            print_error("script holds a raw line from the name: '%s'\n", frag + 1);
            fail();
        }
    }
}

/* Hostile input names, labels, titles and output names: the picture is drawn, nothing is
 * executed, the script holds no raw line of a name, and the kept script redraws the picture
 * under its exact (hostile) name. */
static void test_plot_code_injection_hostile_names(void **state)
{
    char hd[256], out[4096];
    vmm_run a;
    size_t k;
    (void)state;
    snprintf(hd, sizeof hd, "%s/hostile", dir);
    assert_int_equal(vmm_test_run(out, sizeof out, "mkdir -p '%s'", hd), 0);
    make_run(&a, 60, 10, 0, 1);
    for (k = 0; k < NHOSTILE; k++) {
        char csv[512], pic[512], gp[512], redraw[512], *s;
        const char *paths[1], *labels[1];
        vmm_plot_opts o;
        vmm_err err;
        vmm_plot_kind kind = k % 2 ? VMM_PLOT_COMPARE : VMM_PLOT_TRACK;
        struct stat st;
        snprintf(csv, sizeof csv, "%s/%s.csv", hd, hostile[k]);
        snprintf(pic, sizeof pic, "%s/%s.svg", hd, hostile[k]);
        snprintf(gp, sizeof gp, "%s/%s.gp", hd, hostile[k]);
        if (vmm_run_write(&a, csv, &err)) {
            print_error("%s\n", err.msg);
            fail();
        }
        paths[0] = csv;
        labels[0] = k % 3 ? hostile[k] : NULL; /* else the legend is the (hostile) file name */
        vmm_plot_opts_init(&o);
        o.title = hostile[(k + 1) % NHOSTILE];
        if (vmm_plot_files(kind, paths, labels, 1, pic, &o, &err)) {
            print_error("hostile name %zu: %s\n", k, err.msg);
            fail();
        }
        check_svg(pic);
        assert_no_pwned(hd);
        assert_no_pwned(".");
        s = slurp(gp, NULL);
        assert_non_null(s);
        assert_no_raw_line(s, hostile[k]);
        assert_no_raw_line(s, o.title);
        assert_null(strstr(s, "\nsystem("));
        /* the kept script, run by plain gnuplot, writes the picture under its exact name */
        snprintf(redraw, sizeof redraw, "%s/redraw.gp", hd);
        assert_int_equal(vmm_test_write(redraw, s), 0);
        assert_int_equal(remove(pic), 0);
        assert_int_equal(vmm_test_run(out, sizeof out, "cd '%s' && gnuplot redraw.gp", hd), 0);
        assert_int_equal(stat(pic, &st), 0);
        assert_true(st.st_size > 1000);
        assert_no_pwned(hd);
        free(s);
    }
    /* a hostile directory: named in the script's header comment only */
    {
        char sub[512], pic[512], gp[512], *s;
        const char *paths[1];
        vmm_plot_opts o;
        vmm_err err;
        snprintf(sub, sizeof sub, "%s/%s", hd, hostile[0]);
        assert_int_equal(mkdir(sub, 0777), 0);
        snprintf(pic, sizeof pic, "%s/x.svg", sub);
        snprintf(gp, sizeof gp, "%s/x.gp", sub);
        snprintf(out, sizeof out, "%s/%s.csv", hd, hostile[1]);
        paths[0] = out;
        vmm_plot_opts_init(&o);
        assert_int_equal(vmm_plot_files(VMM_PLOT_TIMESERIES, paths, NULL, 1, pic, &o, &err), 0);
        check_svg(pic);
        assert_no_pwned(sub);
        s = slurp(gp, NULL);
        assert_non_null(s);
        assert_no_raw_line(s, sub);
        free(s);
    }
    vmm_run_free(&a);
}

/* The reproducer through the command line: a newline in the input name, the --out name and
 * the --title. */
static void test_plot_code_injection_cli(void **state)
{
    char out[4096], csv[256], cd[256], prog[4096], cwd[2048];
    vmm_run a;
    (void)state;
    /* the command runs in another directory: the program by its absolute path */
    assert_non_null(getcwd(cwd, sizeof cwd));
    if (vmm_test_prog()[0] == '/') snprintf(prog, sizeof prog, "%s", vmm_test_prog());
    else snprintf(prog, sizeof prog, "%s/%s", cwd, vmm_test_prog());
    snprintf(cd, sizeof cd, "%s/cli_hostile", dir);
    make_run(&a, 60, 10, 0, 1);
    assert_int_equal(vmm_test_run(out, sizeof out, "mkdir -p '%s'", cd), 0);
    write_run(&a, "cli_hostile/zz.csv", csv, sizeof csv);
    assert_int_equal(
        vmm_test_run(out, sizeof out,
                     "cd '%s' && f=\"$(printf 'a\\nsystem(\"touch PWNED\")\\n#.csv')\" && "
                     "cp zz.csv \"$f\" && %s plot track \"$f\" --out out.svg && "
                     "%s plot compare \"$f\" zz.csv --title \"$f\" --label \"$f\" --out \"$f.svg\" && "
                     "test -s out.svg && test -s \"$f.svg\" && test ! -e PWNED",
                     cd, prog, prog),
        0);
    assert_no_pwned(cd);
    vmm_run_free(&a);
}

/* The exact literal: a name with every troublesome byte comes back from gnuplot unchanged. */
static void test_plot_string_literal_exact(void **state)
{
    char hd[256], out[4096], pic[512], *s;
    const char *name = "q'\"\\`$(x)@y\t\001\n%z";
    vmm_run a;
    vmm_plot_input in;
    vmm_plot_opts o;
    vmm_err err;
    struct stat st;
    (void)state;
    snprintf(hd, sizeof hd, "%s/exact", dir);
    assert_int_equal(vmm_test_run(out, sizeof out, "mkdir -p '%s'", hd), 0);
    make_run(&a, 40, 10, 0, 1);
    in.run = &a;
    in.path = "a.csv";
    in.label = NULL;
    snprintf(pic, sizeof pic, "%s/%s.svg", hd, name);
    vmm_plot_opts_init(&o);
    o.script_only = 1;
    assert_int_equal(vmm_plot_runs(VMM_PLOT_TRACK, &in, 1, pic, &o, &err), 0);
    snprintf(pic, sizeof pic, "%s/%s.gp", hd, name);
    s = slurp(pic, NULL);
    assert_non_null(s);
    /* written double-quoted with octal escapes: no raw quote, backquote or control byte */
    assert_non_null(strstr(s, "set output (ARGC > 0 ? ARG1 : \"q\\047\\042\\134\\140\\044\\050x\\051\\100y"
                              "\\011\\001\\012\\045z.svg\")"));
    free(s);
    assert_int_equal(
        vmm_test_run(out, sizeof out, "cd '%s' && ls | grep -c . >/dev/null && gnuplot *.gp", hd), 0);
    snprintf(pic, sizeof pic, "%s/%s.svg", hd, name);
    assert_int_equal(stat(pic, &st), 0);
    check_svg(pic);
    vmm_run_free(&a);
}

/* ------------------------------------------------------------------ atomic picture */

/* The number of leftover temporary files (.vmm-plot-*) in d. */
static int count_temps(const char *d)
{
    char out[4096];
    vmm_test_run(out, sizeof out, "ls -a '%s' | grep -c '^\\.vmm-plot-' || true", d);
    return atoi(out);
}

/* gnuplot failing, or exiting 0 without a picture, leaves the previous picture as it was and no
 * temporary file; success replaces it. */
static void test_plot_picture_atomic(void **state)
{
    char ad[256], pic[512], out[4096], fake[512], *before, *after;
    size_t nb, na;
    vmm_run a, b;
    vmm_plot_input in;
    vmm_plot_opts o;
    vmm_err err;
    (void)state;
    snprintf(ad, sizeof ad, "%s/atomic", dir);
    assert_int_equal(vmm_test_run(out, sizeof out, "mkdir -p '%s'", ad), 0);
    make_run(&a, 60, 10, 0, 1);
    make_run(&b, 60, 20, 0, 1);
    in.run = &a;
    in.path = "a.csv";
    in.label = NULL;
    snprintf(pic, sizeof pic, "%s/p.svg", ad);
    assert_int_equal(vmm_plot_runs(VMM_PLOT_TRACK, &in, 1, pic, NULL, &err), 0);
    before = slurp(pic, &nb);
    assert_non_null(before);
    in.run = &b;
    vmm_plot_opts_init(&o);
    /* a gnuplot that writes half a picture and fails */
    snprintf(fake, sizeof fake, "%s/fail.sh", ad);
    assert_int_equal(vmm_test_write(fake, "#!/bin/sh\necho '<svg half' > \"$3\"; echo 'boom' >&2; exit 3\n"),
                     0);
    assert_int_equal(vmm_test_run(out, sizeof out, "chmod +x '%s'", fake), 0);
    o.gnuplot = fake;
    assert_int_equal(vmm_plot_runs(VMM_PLOT_TRACK, &in, 1, pic, &o, &err), -1);
    {
        const char *f[] = {"gnuplot failed", "exit status 3", "boom", NULL};
        expect_msg(err.msg, f);
    }
    after = slurp(pic, &na);
    assert_non_null(after);
    assert_int_equal(na, nb);
    assert_memory_equal(after, before, nb);
    free(after);
    assert_int_equal(count_temps(ad), 0);
    /* one that exits 0 without drawing */
    o.gnuplot = "/bin/true";
    assert_int_equal(vmm_plot_runs(VMM_PLOT_TRACK, &in, 1, pic, &o, &err), -1);
    {
        const char *f[] = {"wrote no picture", "p.svg", NULL};
        expect_msg(err.msg, f);
    }
    after = slurp(pic, &na);
    assert_non_null(after);
    assert_int_equal(na, nb);
    assert_memory_equal(after, before, nb);
    free(after);
    assert_int_equal(count_temps(ad), 0);
    /* the real gnuplot replaces it (another track: another picture) */
    assert_int_equal(vmm_plot_runs(VMM_PLOT_TRACK, &in, 1, pic, NULL, &err), 0);
    after = slurp(pic, &na);
    assert_non_null(after);
    assert_true(na != nb || memcmp(after, before, nb) != 0);
    check_svg(pic);
    assert_int_equal(count_temps(ad), 0);
    free(after);
    free(before);
    vmm_run_free(&a);
    vmm_run_free(&b);
}

static int setup(void **state)
{
    (void)state;
    snprintf(dir, sizeof dir, "%s", vmm_test_tmpdir());
    return 0;
}

static int teardown(void **state)
{
    (void)state;
    vmm_test_rmtmp(dir);
    return 0;
}

/* ------------------------------------------------------------------ ECDF, captive fit, cross-validation */

/* A cv table as vmm cv prints it (3 zigzags, one turn), and a captive table as vmm captive
 * prints it: values chosen here, so every count and error below is known. */
static const char cv_text[] =
    "# held-out run               rmse_m   kind           meas_1    pred_1    meas_2    pred_2  replay_1  "
    "replay_2   react_s\n"
    "  runs/HSVA_Z_10_10_P.csv    1.975 zigzag  10/10@13.3      9.69      7.67     17.82     14.80      7.35 "
    "    "
    "22.75      0.25\n"
    "  runs/HSVA_Z_05_01.csv      3.517 zigzag   5/1 @11.0      1.73      1.54      2.12      2.46      2.43 "
    "     "
    "0.53      0.43\n"
    "  runs/HSVA_Z_20_05.csv      4.569 zigzag  20/5 @14.3      8.05      8.26     13.85       nan      7.94 "
    "    "
    "11.32      0.26\n"
    "  runs/turn_35.csv           1.200 turn        35     100.00    110.00    200.00    190.00    101.00    "
    "201.00\n"
    "cv_position_rmse_median_m 3.5\n"
    "cv_overshoot_max_error_deg 3.02\n";

/* n captive rows: drift tests (delta 0) at U 1.17, rudder tests (beta 0) at 1.17 and 0.5, two
 * combined; Y' = 1e-3 (0.4 beta + 0.05 delta) measured, the model 10 % off. */
static void captive_text(char *buf, size_t size)
{
    static const double b[] = {-20, -10, -4, 0, 4, 10, 20, 0, 0, 0, 0, 0, 0, 12, -12};
    static const double d[] = {0, 0, 0, 0, 0, 0, 0, -20, -10, 10, 20, 10, -10, -16, 16};
    static const double U[] = {1.17, 1.17, 1.17, 1.17, 1.17, 1.17, 1.17, 1.17,
                               1.17, 1.17, 1.17, 0.5,  0.5,  1.17, 1.17};
    size_t i, off;
    off = (size_t)snprintf(buf, size, "# %6s %7s %7s %7s %12s %12s %12s %12s %12s %12s\n", "run", "beta",
                           "delta", "U", "X'_meas", "X'_model", "Y'_meas", "Y'_model", "N'_meas", "N'_model");
    for (i = 0; i < sizeof b / sizeof b[0]; i++) {
        double Y = 1e-3 * (0.4 * b[i] + 0.05 * d[i]), N = -1e-3 * (0.2 * b[i] + 0.025 * d[i]);
        off += (size_t)snprintf(buf + off, size - off,
                                "  %6zu %7.2f %7.2f %7.4f %12.5e %12.5e %12.5e %12.5e %12.5e %12.5e\n",
                                300 + i, b[i], d[i], U[i], -1e-4, -1.1e-4, Y, 1.1 * Y, N, 0.9 * N);
    }
    snprintf(buf + off, size - off, "rms_error_X_rel 0.1\nrms_error_Y_rel 0.123\nrms_error_N_rel 0.1\n");
}

/* 41 draws: advance 10, 10.5, ... 30 (shuffled), transfer NaN in one draw, tactical diameter
 * 2 * advance; the nominal 20 / 9 / 40, limits advance 32 (on the scale) and tactical diameter 400
 * (off it). Percentiles by definition (position p/100 (n - 1) = 1 and 39 of the sorted 10, 10.5,
 * ... 30): advance 2.5 % -> 10.5, 97.5 % -> 29.5. */
static void make_ecdf(vmm_plot_ecdf *e)
{
    size_t i;
    vmm_plot_ecdf_init(e);
    e->n = 41;
    e->nm = 3;
    e->val = malloc(e->n * e->nm * sizeof *e->val);
    assert_non_null(e->val);
    snprintf(e->name[0], sizeof e->name[0], "advance");
    snprintf(e->name[1], sizeof e->name[1], "transfer");
    snprintf(e->name[2], sizeof e->name[2], "tactical_diameter");
    e->unit[0] = e->unit[1] = e->unit[2] = "m";
    for (i = 0; i < e->n; i++) {
        double a = 10 + 0.5 * (double)((i * 17) % 41); /* a permutation of 0..40 */
        e->val[i] = a;
        e->val[e->n + i] = i == 7 ? NAN : 0.4 * a;
        e->val[2 * e->n + i] = 2 * a;
    }
    e->nominal[0] = 20;
    e->nominal[1] = 9;
    e->nominal[2] = 40;
    e->limit[0] = 32;
    e->limit[1] = NAN;
    e->limit[2] = 400;
}

/* The script of a picture (FILE.gp for FILE.svg|png), slurped. */
static char *script_of(const char *pic)
{
    char gp[512];
    size_t n = strlen(pic);
    snprintf(gp, sizeof gp, "%.*s.gp", (int)(n - 4), pic);
    return slurp(gp, NULL);
}

static void expect_in_script(const char *s, const char *const *frags, const char *what)
{
    size_t k;
    for (k = 0; frags[k]; k++)
        if (!strstr(s, frags[k])) {
            print_error("%s: the script lacks '%s'\n", what, frags[k]);
            fail();
        }
}

static void check_svg_small(const char *pic)
{
    struct stat st;
    check_svg(pic);
    assert_int_equal(stat(pic, &st), 0);
    if (st.st_size >= 200 * 1024) {
        print_error("%s: %lld bytes, not under 200 KB\n", pic, (long long)st.st_size);
        fail();
    }
}

/* Every new kind's script holds its annotations: the metric labels, the limit lines, the 1:1
 * line and the band, the units; both formats drawn, the SVG under 200 KB. */
static void test_fit_annotations(void **state)
{
    char pic[256], capbuf[8192], *s;
    vmm_plot_ecdf e;
    vmm_plot_captive cap;
    vmm_plot_cv cv;
    vmm_err err;
    int ext;
    (void)state;
    make_ecdf(&e);
    vmm_plot_captive_init(&cap);
    vmm_plot_cv_init(&cv);
    captive_text(capbuf, sizeof capbuf);
    assert_int_equal(vmm_plot_captive_parse(&cap, capbuf, strlen(capbuf), "cap.txt", &err), 0);
    assert_int_equal(cap.n, 15);
    assert_close(cap.rel[1], 0.123, 0, 1e-12);
    assert_close(cap.row[13].beta_deg, 12, 0, 1e-12);
    assert_close(cap.row[13].pred[1], 1.1e-3 * (0.4 * 12 - 0.05 * 16), 1e-5, 0);
    assert_int_equal(vmm_plot_cv_parse(&cv, cv_text, strlen(cv_text), "cv.txt", &err), 0);
    assert_int_equal(cv.n, 4);
    assert_true(cv.row[0].zigzag && !cv.row[3].zigzag);
    assert_close(cv.row[1].rudder_deg, 5, 0, 0);
    assert_close(cv.row[1].trigger_deg, 1, 0, 0);
    assert_close(cv.row[0].pred[1], 14.80, 0, 1e-12);
    assert_true(isnan(cv.row[2].pred[1]));
    assert_close(cv.row[3].replay[1], 201, 0, 1e-12);
    assert_string_equal(cv.row[2].name, "runs/HSVA_Z_20_05.csv");
    for (ext = 0; ext < 2; ext++) {
        const char *x = ext ? "png" : "svg";
        /* ECDF: the percentiles (10.5 and 29.5 by definition), the limit on the scale, the other off */
        snprintf(pic, sizeof pic, "%s/ecdf.%s", dir, x);
        if (vmm_plot_ecdf_draw(&e, pic, NULL, &err)) {
            print_error("%s\n", err.msg);
            fail();
        }
        if (ext) check_png(pic);
        else check_svg_small(pic);
        s = script_of(pic);
        assert_non_null(s);
        {
            const char *f[] = {"set xlabel 'advance [m]'", "set xlabel 'tactical diameter [m]'",
                               "set ylabel 'fraction of draws ≤ x'",
                               "advance: 41 draws\\n95 % in [10.5, 29.5] m\"",
                               /* the transfer's ECDF over the 40 draws that reached it, and says so */
                               "transfer: 40 draws (1 did not reach it)\\n95 % in [",
                               "set object 1 rect from first 10.5, graph 0 to first 29.5, graph 1",
                               "'2.5 %: 10.5'", "'97.5 %: 29.5'", "'IMO limit 32 m'",
                               "set arrow from first 32, graph 0 to first 32, graph 1 nohead", "'nominal 20'",
                               "IMO limit 400 m\\noff the scale,",
                               /* 400 - 97.5 % of the tactical diameter (59) */
                               "341 m beyond\\nthe 95 % interval",
                               "# transfer: 40 of the 41 draws that did not fail reached it (0 failed)",
                               "with steps", "'41 Monte Carlo draws'", NULL};
            expect_in_script(s, f, "ecdf");
        }
        free(s);
        /* captive: both dofs over both angles, the units, the RMS error, every test in a block */
        snprintf(pic, sizeof pic, "%s/captive.%s", dir, x);
        if (vmm_plot_captive_draw(&cap, pic, NULL, &err)) {
            print_error("%s\n", err.msg);
            fail();
        }
        if (ext) check_png(pic);
        else check_svg_small(pic);
        s = script_of(pic);
        assert_non_null(s);
        {
            const char *f[] = {"Y' over β (δ = 0)",
                               "N' over δ (β = 0)",
                               "set xlabel 'drift angle β [deg]'",
                               "set xlabel 'rudder angle δ [deg]'",
                               "1000 Y' [-]",
                               "1000 N' [-]",
                               "Y / ½ρU²L²",
                               "N / ½ρU²L³",
                               "RMS error 12.3 % of RMS measured",
                               "title 'measured'",
                               "title 'model'",
                               "title 'δ ≠ 0, measured'",
                               "title 'other speeds, model'",
                               NULL};
            expect_in_script(s, f, "captive");
        }
        {
            size_t r, c, nr = 0, set;
            double *v;
            /* 7 drift tests at the main speed, 2 combined, 4 rudder tests at it (the zero test
             * also), 2 at the other speed */
            static const size_t want[4] = {7, 2, 5, 2};
            for (set = 0; set < 4; set++) {
                char name[16];
                snprintf(name, sizeof name, "cap%zu", set);
                v = read_block(s, name, &r, &c);
                assert_non_null(v);
                if (r != want[set]) {
                    print_error("captive block %s: %zu rows, expected %zu\n", name, r, want[set]);
                    fail();
                }
                nr += r;
                free(v);
            }
            (void)nr;
            v = read_block(s, "cap0", &r, &c);
            assert_close(v[0], -20, 0, 0); /* sorted by beta */
            assert_close(v[1], 1e-3 * 0.4 * -20, 1e-5, 0);
            assert_close(v[2], 1.1e-3 * 0.4 * -20, 1e-5, 0);
            free(v);
        }
        free(s);
        /* cross-validation: the 1:1 line, the band, the counts and errors worked out by hand */
        snprintf(pic, sizeof pic, "%s/cv.%s", dir, x);
        if (vmm_plot_cv_draw(&cv, pic, NULL, &err)) {
            print_error("%s\n", err.msg);
            fail();
        }
        if (ext) check_png(pic);
        else check_svg_small(pic);
        s = script_of(pic);
        assert_non_null(s);
        {
            const char *f[] = {
                "x with lines lw 1.2 lc rgb '#555555' dt 2 title '1:1'",
                "'+' using 1:($1-1.5):($1+1.5) with filledcurves", "title '±1.5 deg'",
                "set xlabel 'measured 1st overshoot [deg]'", "set ylabel 'predicted 2nd overshoot [deg]'",
                "set xlabel 'measured advance [m]'", "set xlabel 'measured tactical diameter [m]'",
                /* 1st: |7.67-9.69| 2.02, |1.54-1.73|, |8.26-8.05|: 2 of 3 within */
                "closed loop: max |pred - meas| 2.02 deg", "2 of 3 within ±1.5 deg",
                /* 2nd: 3.02 and 0.34 (one NaN): 1 of 2; replay 4.93 */
                "closed loop: max |pred - meas| 3.02 deg", "1 of 2 within ±1.5 deg",
                "replay: max |replay - meas| 4.93 deg", "closed loop: max |pred - meas| 10 m",
                "title 'closed loop'", "title 'replay'",
                /* the names less the common prefix HSVA_Z_ and .csv */
                "\"10_10_P\"", "\"05_01\"", "\"turn_35\"", NULL};
            expect_in_script(s, f, "cv");
        }
        free(s);
    }
    /* 20000 draws: the steps decimated, the SVG under 200 KB, the block keeps every draw */
    {
        vmm_plot_ecdf big;
        size_t i, rows, cols;
        double *v;
        vmm_plot_ecdf_init(&big);
        big.n = 20000;
        big.nm = 1;
        big.val = malloc(big.n * sizeof *big.val);
        assert_non_null(big.val);
        snprintf(big.name[0], sizeof big.name[0], "advance");
        big.unit[0] = "m";
        big.nominal[0] = 20;
        big.limit[0] = 30;
        for (i = 0; i < big.n; i++) big.val[i] = 20 + sin(0.37 * (double)i);
        snprintf(pic, sizeof pic, "%s/ecdf_big.svg", dir);
        if (vmm_plot_ecdf_draw(&big, pic, NULL, &err)) {
            print_error("%s\n", err.msg);
            fail();
        }
        check_svg_small(pic);
        s = script_of(pic);
        assert_non_null(s);
        assert_non_null(strstr(s, "plot $ecdf1 every "));
        v = read_block(s, "ecdf1", &rows, &cols);
        assert_non_null(v);
        assert_int_equal(rows, big.n + 2);
        assert_close(v[2 * (rows - 2) + 1], 1, 0, 1e-12); /* the last draw at fraction 1 */
        free(v);
        free(s);
        vmm_plot_ecdf_free(&big);
    }
    vmm_plot_ecdf_free(&e);
    vmm_plot_captive_free(&cap);
    vmm_plot_cv_free(&cv);
}

/* Each new kind rendered to PNG at several aspects: no label on the picture's border. */
static void test_fit_png_not_clipped_body(void **state);
static void test_fit_png_not_clipped(void **state)
{
    if (renders_skipped()) {
        skip();
        return;
    }
    test_fit_png_not_clipped_body(state);
}
static void test_fit_png_not_clipped_body(void **state)
{
    static const struct {
        int w, h;
    } sizes[] = {{0, 0}, {1500, 450}, {600, 900}};
    char pic[256], capbuf[8192];
    vmm_plot_ecdf e;
    vmm_plot_captive cap;
    vmm_plot_cv cv;
    vmm_plot_opts o;
    vmm_err err;
    size_t z;
    (void)state;
    make_ecdf(&e);
    vmm_plot_captive_init(&cap);
    vmm_plot_cv_init(&cv);
    captive_text(capbuf, sizeof capbuf);
    assert_int_equal(vmm_plot_captive_parse(&cap, capbuf, strlen(capbuf), "cap.txt", &err), 0);
    assert_int_equal(vmm_plot_cv_parse(&cv, cv_text, strlen(cv_text), "cv.txt", &err), 0);
    for (z = 0; z < sizeof sizes / sizeof sizes[0]; z++) {
        int k;
        for (k = 0; k < 3; k++) {
            int rc;
            vmm_plot_opts_init(&o);
            o.width = sizes[z].w;
            o.height = sizes[z].h;
            o.title = "a title long enough to reach towards the picture's edges, with β and δ";
            snprintf(pic, sizeof pic, "%s/clipfit_%d_%zu.png", dir, k, z);
            rc = k == 0   ? vmm_plot_ecdf_draw(&e, pic, &o, &err)
                 : k == 1 ? vmm_plot_captive_draw(&cap, pic, &o, &err)
                          : vmm_plot_cv_draw(&cv, pic, &o, &err);
            assert_unclipped(pic, rc, &err);
        }
    }
    vmm_plot_ecdf_free(&e);
    vmm_plot_captive_free(&cap);
    vmm_plot_cv_free(&cv);
}

/* User strings in the new kinds' titles and point names are text in the script, never code. */
static void test_fit_code_injection(void **state)
{
    char hd[256], pic[512], capbuf[8192], cvbuf[4096], *s;
    vmm_plot_ecdf e;
    vmm_plot_captive cap;
    vmm_plot_cv cv;
    vmm_plot_opts o;
    vmm_err err;
    size_t k;
    (void)state;
    snprintf(hd, sizeof hd, "%s/fithostile", dir);
    assert_int_equal(vmm_test_run(cvbuf, sizeof cvbuf, "mkdir -p '%s'", hd), 0);
    make_ecdf(&e);
    vmm_plot_captive_init(&cap);
    vmm_plot_cv_init(&cv);
    captive_text(capbuf, sizeof capbuf);
    assert_int_equal(vmm_plot_captive_parse(&cap, capbuf, strlen(capbuf), "cap.txt", &err), 0);
    /* run names with quotes, backquotes, $(...), a macro, a backslash: one line each */
    snprintf(cvbuf, sizeof cvbuf,
             "  a\"`touch PWNED`\".csv  1 zigzag 10/10@1 9 8 17 15 7 20 0\n"
             "  b'$(touch PWNED)'@x.csv  1 zigzag 10/10@1 2 2 3 3 2 3 0\n"
             "  c\\\\\";system('touch PWNED')  1 zigzag 10/10@1 5 6 9 8 5 9 0\n");
    assert_int_equal(vmm_plot_cv_parse(&cv, cvbuf, strlen(cvbuf), "cv.txt", &err), 0);
    assert_int_equal(cv.n, 3);
    for (k = 0; k < NHOSTILE; k++) {
        int kind;
        for (kind = 0; kind < 3; kind++) {
            int rc;
            vmm_plot_opts_init(&o);
            o.title = hostile[k];
            snprintf(pic, sizeof pic, "%s/%s_%d.svg", hd, hostile[(k + (size_t)kind) % NHOSTILE], kind);
            rc = kind == 0   ? vmm_plot_ecdf_draw(&e, pic, &o, &err)
                 : kind == 1 ? vmm_plot_captive_draw(&cap, pic, &o, &err)
                             : vmm_plot_cv_draw(&cv, pic, &o, &err);
            if (rc) {
                print_error("hostile title %zu, kind %d: %s\n", k, kind, err.msg);
                fail();
            }
            check_svg(pic);
            s = script_of(pic);
            assert_non_null(s);
            assert_no_raw_line(s, hostile[k]);
            assert_null(strstr(s, "\nsystem("));
            if (kind == 2) { /* the run names as point labels: data, every unsafe byte replaced */
                assert_non_null(strstr(s, " \"a__touch_PWNED__\"\n"));
                assert_non_null(strstr(s, " \"b___touch_PWNED___x\"\n"));
            }
            free(s);
        }
        assert_no_pwned(hd);
        assert_no_pwned(".");
    }
    vmm_plot_ecdf_free(&e);
    vmm_plot_captive_free(&cap);
    vmm_plot_cv_free(&cv);
}

/* Bad input to the new plot commands: file:line errors, exit 1 (bad input) or 2 (bad usage). */
static void test_fit_errors(void **state)
{
    char out[4096], path[256], pic[256];
    vmm_plot_cv cv;
    vmm_plot_captive cap;
    vmm_err err;
    (void)state;
    vmm_plot_cv_init(&cv);
    vmm_plot_captive_init(&cap);
    {
        const char bad[] = "# header\n  a.csv 1 zigzag 10/10@1 9 x 17 15 7 20 0\n";
        const char *f[] = {"cv.txt:2:", "field 'pred_1'", "'x' is not a number", NULL};
        assert_int_equal(vmm_plot_cv_parse(&cv, bad, strlen(bad), "cv.txt", &err), -1);
        expect_msg(err.msg, f);
    }
    {
        const char bad[] = "\n\n  a.csv 1 sideways 10 9 8\n";
        const char *f[] = {"cv.txt:3:", "field 'kind'", NULL};
        assert_int_equal(vmm_plot_cv_parse(&cv, bad, strlen(bad), "cv.txt", &err), -1);
        expect_msg(err.msg, f);
    }
    {
        const char bad[] = "  a.csv 1 zigzag 10/10@1 9 8 17\n";
        const char *f[] = {"cv.txt:1:", "7 numbers", NULL};
        assert_int_equal(vmm_plot_cv_parse(&cv, bad, strlen(bad), "cv.txt", &err), -1);
        expect_msg(err.msg, f);
    }
    {
        /* vmm cv prints a metric the held-out manoeuvre did not reach as not_reached: a missing
           value (NaN), not a bad table. */
        const char ok[] =
            "  a.csv 1 zigzag 10/10@1 9 not_reached 17 15 7 20 0\n  b.csv 2 zigzag 10/10@1 5 6 9 8 5 9 0\n";
        assert_int_equal(vmm_plot_cv_parse(&cv, ok, strlen(ok), "cv.txt", &err), 0);
        assert_int_equal((int)cv.n, 2);
        assert_true(isnan(cv.row[0].pred[0]));
        assert_true(cv.row[0].meas[0] == 9.0);
        assert_true(cv.row[1].pred[0] == 6.0);
        vmm_plot_cv_free(&cv);
        vmm_plot_cv_init(&cv);
    }
    {
        const char *f[] = {"cv.txt", "no held-out run", NULL};
        assert_int_equal(vmm_plot_cv_parse(&cv, "# only\ncv_x 1\n", 14, "cv.txt", &err), -1);
        expect_msg(err.msg, f);
    }
    {
        const char bad[] = "# h\n  1 0 0 1.1 1 2 3 4 5\n";
        const char *f[] = {"cap.txt:2:", "9 fields", "10", NULL};
        assert_int_equal(vmm_plot_captive_parse(&cap, bad, strlen(bad), "cap.txt", &err), -1);
        expect_msg(err.msg, f);
    }
    {
        const char bad[] = "# h\n  1 0 0 1.1 0.1 0.2 0.3 0.4 0.5 0.6\n  2 95 0 1.1 0.1 0.2 0.3 0.4 0.5 0.6\n";
        const char *f[] = {"cap.txt:3:", "field 'beta'", "outside", NULL};
        assert_int_equal(vmm_plot_captive_parse(&cap, bad, strlen(bad), "cap.txt", &err), -1);
        expect_msg(err.msg, f);
    }
    {
        const char bad[] = "  1 0 0 nan 1 2 3 4 5 6\n";
        const char *f[] = {"cap.txt:1:", "field 'U'", NULL};
        assert_int_equal(vmm_plot_captive_parse(&cap, bad, strlen(bad), "cap.txt", &err), -1);
        expect_msg(err.msg, f);
    }
    /* the plausibility bounds: a finite but absurd number is refused naming its field (it used to
     * stretch an axis to it); the bounds themselves are read */
    {
        static const struct {
            const char *text, *where, *field, *what;
        } cap_bad[] = {
            {"  1 0 0 1.1 0.1 0.2 1e300 0.4 0.5 0.6\n", "cap.txt:1:", "field 'Y'_meas'",
             "implausible: 1e+300, the plausible range is [-1, 1]"},
            {"  1 0 0 1.1 -1.01 0.2 0.3 0.4 0.5 0.6\n", "cap.txt:1:", "field 'X'_meas'",
             "implausible: -1.01, the plausible range is [-1, 1]"},
            {"# h\n  1 0 0 1.1 0.1 0.2 0.3 0.4 1.5 0.6\n", "cap.txt:2:", "field 'N'_meas'",
             "implausible: 1.5,"},
            {"  1 0 0 1.1 0.1 0.2 0.3 -2000 0.5 0.6\n", "cap.txt:1:", "field 'Y'_model'",
             "implausible: -2000, the plausible range is [-1000, 1000]"},
            {"  1 0 0 1.1 0.1 0.2 0.3 0.4 0.5 1e308\n", "cap.txt:1:", "field 'N'_model'", "[-1000, 1000]"},
            {"  1 0 0 51 0.1 0.2 0.3 0.4 0.5 0.6\n", "cap.txt:1:", "field 'U'",
             "implausible: 51 m/s, the plausible range is [0, 50] m/s"},
            {"  1 0 0 -1 0.1 0.2 0.3 0.4 0.5 0.6\n", "cap.txt:1:", "field 'U'", "implausible: -1 m/s"},
            {"  1.5 0 0 1.1 0.1 0.2 0.3 0.4 0.5 0.6\n", "cap.txt:1:", "field 'run'", "not a test number"},
            {"  1 0 0 1.1 0.1 0.2 0.3 0.4 0.5 0.6\nrms_error_Y_rel 1e300\n", "cap.txt:2:",
             "field 'rms_error_Y_rel'", "implausible: 1e+300, the plausible range is [0, 1e+06]"},
            {"  1 0 0 1.1 0.1 0.2 0.3 0.4 0.5 0.6\nrms_error_X_rel -0.5\n",
             "cap.txt:2:", "field 'rms_error_X_rel'", "implausible: -0.5"},
            {"  1 0 91 1.1 0.1 0.2 0.3 0.4 0.5 0.6\n", "cap.txt:1:", "field 'delta'", "outside"},
        };
        static const struct {
            const char *text, *where, *field, *what;
        } cv_bad[] = {
            {"  a.csv 1 turn 35 100 1e300 200 190 101 199\n", "cv.txt:1:", "field 'pred_advance'",
             "implausible: 1e+300 m, the plausible range is [-1e+07, 1e+07] m"},
            {"  a.csv 1 turn 35 100 110 200 190 101 -2e7\n", "cv.txt:1:", "field 'replay_td'",
             "implausible: -2e+07 m"},
            {"  a.csv 1 turn 95 100 110 200 190 101 199\n", "cv.txt:1:", "field 'rudder'",
             "implausible: 95 deg, the plausible range is [-90, 90] deg"},
            {"  a.csv 1e300 turn 35 100 110 200 190 101 199\n", "cv.txt:1:", "field 'rmse_m'",
             "implausible: 1e+300 m, the plausible range is [0, 1e+07] m"},
            {"  a.csv -1 turn 35 100 110 200 190 101 199\n", "cv.txt:1:", "field 'rmse_m'",
             "implausible: -1 m"},
            {"# h\n  a.csv 1 zigzag 10/10@1 1e308 8 17 15 7 20 0\n", "cv.txt:2:", "field 'meas_1'",
             "implausible: 1e+308 deg, the plausible range is [-360, 360] deg"},
            {"  a.csv 1 zigzag 10/10@1 9 8 17 361 7 20 0\n", "cv.txt:1:", "field 'pred_2'",
             "implausible: 361 deg"},
            {"  a.csv 1 zigzag 10/10@1 9 8 17 15 7 -400 0\n", "cv.txt:1:", "field 'replay_2'",
             "implausible: -400 deg"},
            {"  a.csv 1 zigzag 10/10@1 9 8 17 15 7 20 -0.5\n", "cv.txt:1:", "field 'react_s'",
             "implausible: -0.5 s, the plausible range is [0, 3600] s"},
            {"  a.csv 1 zigzag 10/10@1 9 8 17 15 7 20 1e9\n", "cv.txt:1:", "field 'react_s'",
             "implausible: 1e+09 s"},
            {"  a.csv 1 zigzag 100/10@1 9 8 17 15 7 20 0\n", "cv.txt:1:", "field 'manoeuvre: rudder'",
             "implausible: 100 deg, the plausible range is [-90, 90] deg"},
            {"  a.csv 1 zigzag 10/1e300@1 9 8 17 15 7 20 0\n", "cv.txt:1:", "field 'manoeuvre: trigger'",
             "the plausible range is [-180, 180] deg"},
        };
        size_t i;
        for (i = 0; i < sizeof cap_bad / sizeof cap_bad[0]; i++) {
            const char *f[] = {cap_bad[i].where, cap_bad[i].field, cap_bad[i].what, NULL};
            assert_int_equal(
                vmm_plot_captive_parse(&cap, cap_bad[i].text, strlen(cap_bad[i].text), "cap.txt", &err), -1);
            expect_msg(err.msg, f);
        }
        for (i = 0; i < sizeof cv_bad / sizeof cv_bad[0]; i++) {
            const char *f[] = {cv_bad[i].where, cv_bad[i].field, cv_bad[i].what, NULL};
            assert_int_equal(vmm_plot_cv_parse(&cv, cv_bad[i].text, strlen(cv_bad[i].text), "cv.txt", &err),
                             -1);
            expect_msg(err.msg, f);
        }
    }
    {
        const char edge[] = "  1 0 0 50 -1 -1000 1 1000 -1 1000\n  2 0 0 0.01 1 1000 -1 -1000 1 -1000\n"
                            "rms_error_X_rel 1e6\nrms_error_Y_rel 0\nrms_error_N_rel nan\n";
        const char cvedge[] = "  a.csv 1e7 turn 90 -1e7 1e7 1e7 -1e7 0 1e7\n"
                              "  b.csv 0 zigzag -90/180@1 360 -360 0 360 -360 360 3600\n";
        assert_int_equal(vmm_plot_captive_parse(&cap, edge, strlen(edge), "cap.txt", &err), 0);
        assert_int_equal((int)cap.n, 2);
        assert_true(cap.row[0].U == 50 && cap.row[0].pred[0] == -1000 && cap.row[1].meas[0] == 1);
        assert_true(cap.rel[0] == 1e6 && cap.rel[1] == 0 && isnan(cap.rel[2]));
        assert_int_equal(vmm_plot_cv_parse(&cv, cvedge, strlen(cvedge), "cv.txt", &err), 0);
        assert_int_equal((int)cv.n, 2);
        assert_true(cv.row[0].rmse == 1e7 && cv.row[0].rudder_deg == 90 && cv.row[0].meas[0] == -1e7);
        assert_true(cv.row[1].rudder_deg == -90 && cv.row[1].trigger_deg == 180 && cv.row[1].pred[0] == -360);
        vmm_plot_cv_free(&cv);
        vmm_plot_cv_init(&cv);
    }
    /* the command line */
    snprintf(pic, sizeof pic, "%s/bad.svg", dir);
    /* the reviewer's three: exit 1 naming the field, no picture */
    snprintf(path, sizeof path, "%s/implcap.txt", dir);
    vmm_test_write(path, "  1 0 0 1.1 0.1 0.2 1e300 0.4 0.5 0.6\n");
    assert_int_equal(vmm_test_run(out, sizeof out, "%s plot captive %s --out %s", vmm_test_prog(), path, pic),
                     1);
    {
        const char *f[] = {
            "implcap.txt:1: field 'Y'_meas': implausible: 1e+300, the plausible range is [-1, 1]", NULL};
        expect_msg(out, f);
    }
    snprintf(path, sizeof path, "%s/impldraws.csv", dir);
    vmm_test_write(path, "draw,first_overshoot,second_overshoot,failed\n0,5,7,0\n1,1e308,7,0\n2,6,8,0\n");
    assert_int_equal(vmm_test_run(out, sizeof out, "%s plot ecdf %s --out %s", vmm_test_prog(), path, pic),
                     1);
    {
        const char *f[] = {"impldraws.csv:3: field 'first_overshoot': implausible: 1e+308 deg, the plausible "
                           "range is [-360, 360] deg",
                           NULL};
        expect_msg(out, f);
    }
    vmm_test_write(
        path, "draw,advance,tactical_diameter,tactical_diameter_limit\n0,300,500,1e300\n1,310,510,1e300\n");
    assert_int_equal(vmm_test_run(out, sizeof out, "%s plot ecdf %s --out %s", vmm_test_prog(), path, pic),
                     1);
    {
        const char *f[] = {"impldraws.csv:2: field 'tactical_diameter_limit': implausible: 1e+300 m, the "
                           "plausible range is [-1e+07, 1e+07] m",
                           NULL};
        expect_msg(out, f);
    }
    vmm_test_write(path, "draw,advance,transfer\n0,300,200\n1,-2e7,210\n");
    assert_int_equal(vmm_test_run(out, sizeof out, "%s plot ecdf %s --out %s", vmm_test_prog(), path, pic),
                     1);
    {
        const char *f[] = {"impldraws.csv:3: field 'advance': implausible: -2e+07 m", NULL};
        expect_msg(out, f);
    }
    vmm_test_write(path, "draw,second_overshoot,failed\n0,5,0\n1,nan,1\n2,-361,0\n");
    assert_int_equal(vmm_test_run(out, sizeof out, "%s plot ecdf %s --out %s", vmm_test_prog(), path, pic),
                     1);
    {
        const char *f[] = {"impldraws.csv:4: field 'second_overshoot': implausible: -361 deg", NULL};
        expect_msg(out, f);
    }
    vmm_test_write(
        path, "draw,first_overshoot,first_overshoot_limit\n0,360,360\n1,-360,360\n2,nan,360\n3,10,360\n");
    assert_int_equal(
        vmm_test_run(out, sizeof out, "%s plot ecdf %s --out %s/impledge.svg", vmm_test_prog(), path, dir),
        0);
    snprintf(path, sizeof path, "%s/implcv.txt", dir);
    vmm_test_write(path, "  a.csv 1 turn 35 100 1e300 200 190 101 199\n");
    assert_int_equal(vmm_test_run(out, sizeof out, "%s plot cv %s --out %s", vmm_test_prog(), path, pic), 1);
    {
        const char *f[] = {"implcv.txt:1: field 'pred_advance': implausible: 1e+300 m, the plausible range "
                           "is [-1e+07, 1e+07] m",
                           NULL};
        expect_msg(out, f);
    }
    assert_int_equal(access(pic, F_OK), -1);
    snprintf(path, sizeof path, "%s/badcv.txt", dir);
    vmm_test_write(
        path, "# h\n  a.csv 1 zigzag 10/10@1 9 8 17 15 7 20 0\n  b.csv 1 zigzag 10/10@1 9 8 17 15 7 20\n");
    assert_int_equal(vmm_test_run(out, sizeof out, "%s plot cv %s --out %s", vmm_test_prog(), path, pic), 1);
    {
        const char *f[] = {"badcv.txt:3:", NULL};
        expect_msg(out, f);
    }
    assert_int_equal(
        vmm_test_run(out, sizeof out, "%s plot cv %s/none.txt --out %s", vmm_test_prog(), dir, pic), 1);
    assert_int_equal(
        vmm_test_run(out, sizeof out, "%s plot cv %s %s --out %s", vmm_test_prog(), path, path, pic), 2);
    {
        const char *f[] = {"one input file", NULL};
        expect_msg(out, f);
    }
    assert_int_equal(
        vmm_test_run(out, sizeof out, "%s plot captive %s --label x --out %s", vmm_test_prog(), path, pic),
        2);
    {
        const char *f[] = {"--label", "not for kind captive", NULL};
        expect_msg(out, f);
    }
    assert_int_equal(
        vmm_test_run(out, sizeof out, "%s plot ecdf %s --out %s.txt", vmm_test_prog(), path, pic), 2);
    {
        const char *f[] = {"must end in .svg or .png", NULL};
        expect_msg(out, f);
    }
    snprintf(path, sizeof path, "%s/baddraws.csv", dir);
    vmm_test_write(path, "draw,advance\n0,10\n1,11\n2.5,12\n");
    assert_int_equal(vmm_test_run(out, sizeof out, "%s plot ecdf %s --out %s", vmm_test_prog(), path, pic),
                     1);
    {
        const char *f[] = {"baddraws.csv:4:", "column 'draw'", NULL};
        expect_msg(out, f);
    }
    vmm_test_write(path, "draw,speed\n0,10\n1,11\n");
    assert_int_equal(vmm_test_run(out, sizeof out, "%s plot ecdf %s --out %s", vmm_test_prog(), path, pic),
                     1);
    {
        const char *f[] = {"baddraws.csv", "no metric column", NULL};
        expect_msg(out, f);
    }
    assert_int_equal(vmm_test_run(out, sizeof out,
                                  "%s captive --ship data/kvlcc2.ship --params data/kvlcc2_mavmm.params "
                                  "data/kvlcc2/captive/captive.csv --no-table --plot %s/cap.pdf",
                                  vmm_test_prog(), dir),
                     2);
    {
        const char *f[] = {"cap.pdf", "must end in .svg or .png", NULL};
        expect_msg(out, f);
    }
    /* edge cases drawn, not refused: drift tests only (the delta panels empty, said so); a
     * run with a measured overshoot but no prediction (the replay only) */
    snprintf(path, sizeof path, "%s/driftonly.txt", dir);
    vmm_test_write(path, "  1 10 0 1.1 0.1 0.2 0.3 0.4 0.5 0.6\n  2 -10 0 1.1 0.1 0.2 0.3 0.4 0.5 0.6\n");
    snprintf(pic, sizeof pic, "%s/driftonly.svg", dir);
    assert_int_equal(vmm_test_run(out, sizeof out, "%s plot captive %s --out %s", vmm_test_prog(), path, pic),
                     0);
    {
        char *s = script_of(pic);
        assert_non_null(s);
        assert_non_null(strstr(s, "'no test at β = 0'"));
        free(s);
    }
    snprintf(path, sizeof path, "%s/nopred.txt", dir);
    vmm_test_write(path, "  a.csv 1 zigzag 10/10@1 9 nan 17 nan 7 nan 0\n");
    assert_int_equal(vmm_test_run(out, sizeof out, "%s plot cv %s --out %s", vmm_test_prog(), path, pic), 0);
    vmm_test_write(path, "  a.csv 1 zigzag 10/10@1 nan nan nan nan nan nan 0\n");
    assert_int_equal(vmm_test_run(out, sizeof out, "%s plot cv %s --out %s", vmm_test_prog(), path, pic), 1);
    {
        const char *f[] = {"no held-out run with a measured and a predicted metric", NULL};
        expect_msg(out, f);
    }
    vmm_plot_cv_free(&cv);
    vmm_plot_captive_free(&cap);
}

static int cmp_dbl(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

/* vmm predict --monte-carlo --plot: the draws file holds the draws whose percentiles vmm predict
 * printed (recomputed here from the file by the definition), and the ECDF picture shows them;
 * vmm captive --plot and vmm plot captive on its table draw the same tests. */
static void test_fit_commands(void **state)
{
    char out[8192], pic[256], csv[256], *s;
    vmm_run r;
    vmm_err err;
    (void)state;
    snprintf(pic, sizeof pic, "%s/kmc.svg", dir);
    assert_int_equal(
        vmm_test_run(out, sizeof out,
                     "%s predict --ship data/kvlcc2.ship --params data/kvlcc2_mavmm.params "
                     "--manoeuvre zigzag:10/10 --speed 1.18 --rev 10.3 --dt 0.2 --monte-carlo 12 "
                     "--plot %s",
                     vmm_test_prog(), pic),
        0);
    snprintf(csv, sizeof csv, "%s/kmc.draws.csv", dir);
    vmm_run_init(&r);
    if (vmm_run_read(&r, csv, &err)) {
        print_error("%s\n", err.msg);
        fail();
    }
    {
        static const char *const m[2] = {"first_overshoot", "second_overshoot"};
        int k;
        assert_int_equal(r.n, 13); /* the nominal and 12 draws */
        for (k = 0; k < 2; k++) {
            int c = vmm_run_col(&r, m[k]);
            double v[12], pos, lo, hi, printed;
            size_t i, n = 0;
            char key[64];
            const char *p;
            assert_true(c >= 0);
            assert_close(VMM_RUN_AT(&r, 0, vmm_run_col(&r, "draw")), 0, 0, 0);
            for (i = 1; i < r.n; i++) v[n++] = VMM_RUN_AT(&r, i, c);
            qsort(v, n, sizeof v[0], cmp_dbl);
            pos = 0.025 * (double)(n - 1);
            lo = v[(size_t)pos] + (pos - floor(pos)) * (v[(size_t)pos + 1] - v[(size_t)pos]);
            pos = 0.975 * (double)(n - 1);
            hi = v[(size_t)pos] + (pos - floor(pos)) * (v[(size_t)pos + 1] - v[(size_t)pos]);
            snprintf(key, sizeof key, "%s_p2.5 ", m[k]);
            p = strstr(out, key);
            assert_non_null(p);
            printed = strtod(p + strlen(key), NULL);
            assert_close(lo, printed, 1e-5, 0);
            snprintf(key, sizeof key, "%s_p97.5 ", m[k]);
            p = strstr(out, key);
            assert_non_null(p);
            printed = strtod(p + strlen(key), NULL);
            assert_close(hi, printed, 1e-5, 0);
            assert_true(hi > lo); /* a spread: the draws differ */
        }
    }
    vmm_run_free(&r);
    snprintf(pic, sizeof pic, "%s/kmc.ecdf.svg", dir);
    check_svg_small(pic);
    s = script_of(pic);
    assert_non_null(s);
    {
        const char *f[] = {"'zigzag:10/10'",
                           "12 Monte Carlo draws",
                           "1st overshoot: 12 draws\\n95 % in [",
                           "IMO limit",
                           "set xlabel '2nd overshoot [deg]'",
                           NULL};
        expect_in_script(s, f, "predict --monte-carlo ecdf");
    }
    free(s);
    /* the draws file redrawn by vmm plot ecdf */
    snprintf(pic, sizeof pic, "%s/kmc2.png", dir);
    assert_int_equal(vmm_test_run(out, sizeof out, "%s plot ecdf %s --out %s", vmm_test_prog(), csv, pic), 0);
    check_png(pic);
    /* the captive fit of the real tests, from the command and from its printed table */
    snprintf(pic, sizeof pic, "%s/kcap.svg", dir);
    snprintf(csv, sizeof csv, "%s/kcap.txt", dir);
    assert_int_equal(vmm_test_run(out, sizeof out,
                                  "%s captive --ship data/kvlcc2.ship --params data/kvlcc2_mavmm.params "
                                  "data/kvlcc2/captive/captive.csv --plot %s > %s",
                                  vmm_test_prog(), pic, csv),
                     0);
    check_svg_small(pic);
    s = script_of(pic);
    assert_non_null(s);
    {
        size_t rows, cols;
        double *v = read_block(s, "cap0", &rows, &cols);
        assert_non_null(v);
        assert_true(rows >= 20); /* the drift tests of data/kvlcc2/captive */
        free(v);
    }
    free(s);
    snprintf(pic, sizeof pic, "%s/kcap2.svg", dir);
    assert_int_equal(vmm_test_run(out, sizeof out, "%s plot captive %s --out %s", vmm_test_prog(), csv, pic),
                     0);
    {
        char *a, *b, gp[256];
        const char *pa, *pb;
        snprintf(gp, sizeof gp, "%s/kcap.gp", dir);
        a = slurp(gp, NULL);
        snprintf(gp, sizeof gp, "%s/kcap2.gp", dir);
        b = slurp(gp, NULL);
        assert_true(a && b);
        /* the same data blocks (the table prints 5 digits: compare the abscissae and the run numbers) */
        pa = strstr(a, "$cap2 << EOD");
        pb = strstr(b, "$cap2 << EOD");
        assert_true(pa && pb);
        {
            size_t ra, rb, ca, cb, i;
            double *va = read_block(a, "cap2", &ra, &ca), *vb = read_block(b, "cap2", &rb, &cb);
            assert_int_equal(ra, rb);
            for (i = 0; i < ra; i++) {
                assert_close(va[i * ca], vb[i * cb], 0, 1e-9);         /* delta */
                assert_close(va[i * ca + 5], vb[i * cb + 5], 0, 0);    /* run */
                assert_close(va[i * ca + 2], vb[i * cb + 2], 1e-5, 0); /* Y' model */
            }
            free(va);
            free(vb);
        }
        free(a);
        free(b);
    }
}

/* The KVLCC2 page on three of the HSVA runs: its captive fit and cross-validation sections with
 * their pictures, and their parts ok in the index. */
static void test_report_kvlcc2(void **state)
{
    char out[8192], kd[256], rep[256], path[300], *idx, *pg;
    (void)state;
    snprintf(kd, sizeof kd, "%s/hsva3", dir);
    snprintf(rep, sizeof rep, "%s/report_kv", dir);
    assert_int_equal(vmm_test_run(out, sizeof out,
                                  "mkdir -p %s && for r in Z_10_10_P Z_20_05 Z_35_05; do "
                                  "cp data/kvlcc2/hsva/HSVA_CPMC_KVLCC2_$r.dat %s/; done",
                                  kd, kd),
                     0);
    assert_int_equal(vmm_test_run(out, sizeof out,
                                  "VMM_REPORT_DEMO=/nonexistent VMM_KVLCC2_DATA=%s VMM_REPORT_MC=5 sh "
                                  "scripts/report.sh %s %s",
                                  kd, vmm_test_prog(), rep),
                     0);
    snprintf(path, sizeof path, "%s/index.html", rep);
    idx = slurp(path, NULL);
    snprintf(path, sizeof path, "%s/kvlcc2.html", rep);
    pg = slurp(path, NULL);
    assert_true(idx && pg);
    {
        /* on a failure, the report's own reason (its index row and the step's log) on stderr */
        static const char *const row[2] = {"captive fit</td><td class=\"l ok\">ok",
                                           "cross-validation</td><td class=\"l ok\">ok"};
        static const char *const log[2] = {"kvlcc2/captive.log", "kvlcc2/cv.log"};
        int k;
        for (k = 0; k < 2; k++)
            if (!strstr(idx, row[k])) {
                const char *at = strstr(idx, k ? "cross-validation</td>" : "captive fit</td>");
                char *lg;
                snprintf(path, sizeof path, "%s/%s", rep, log[k]);
                lg = slurp(path, NULL);
                fprintf(stderr, "report index row: %.400s\n%s: %.2000s\n", at ? at : "(no row)", path,
                        lg ? lg : "(no log)");
                free(lg);
            }
    }
    assert_non_null(strstr(idx, "captive fit</td><td class=\"l ok\">ok"));
    assert_non_null(strstr(idx, "cross-validation</td><td class=\"l ok\">ok"));
    assert_non_null(strstr(pg, "<h2>6. Captive fit</h2>"));
    assert_non_null(strstr(pg, "<img src=\"kvlcc2/captive.svg\""));
    assert_non_null(strstr(pg, "RMS error over RMS measured force: X&prime;"));
    assert_non_null(strstr(pg, "<h2>7. Cross-validation</h2>"));
    assert_non_null(strstr(pg, "<img src=\"kvlcc2/cv.svg\""));
    assert_non_null(strstr(pg, "HSVA_CPMC_KVLCC2_Z_35_05.csv"));
    snprintf(path, sizeof path, "%s/kvlcc2/captive.svg", rep);
    check_svg_small(path);
    snprintf(path, sizeof path, "%s/kvlcc2/cv.svg", rep);
    check_svg_small(path);
    free(idx);
    free(pg);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_track),
        cmocka_unit_test(test_timeseries_compare),
        cmocka_unit_test(test_filter),
        cmocka_unit_test(test_filter_ekf_layout),
        cmocka_unit_test(test_montecarlo),
        cmocka_unit_test(test_montecarlo_files),
        cmocka_unit_test(test_mc_append_prediction),
        cmocka_unit_test(test_data_blocks_equal_run),
        cmocka_unit_test(test_outline_geometry),
        cmocka_unit_test(test_turning_marks),
        cmocka_unit_test(test_zigzag_overlay),
        cmocka_unit_test(test_png_not_clipped),
        cmocka_unit_test(test_errors_api),
        cmocka_unit_test(test_errors_cli),
        cmocka_unit_test(test_predict_plot),
        cmocka_unit_test(test_report),
        cmocka_unit_test(test_plot_code_injection_hostile_names),
        cmocka_unit_test(test_plot_code_injection_cli),
        cmocka_unit_test(test_plot_string_literal_exact),
        cmocka_unit_test(test_plot_picture_atomic),
        cmocka_unit_test(test_fit_annotations),
        cmocka_unit_test(test_fit_png_not_clipped),
        cmocka_unit_test(test_fit_code_injection),
        cmocka_unit_test(test_fit_errors),
        cmocka_unit_test(test_fit_commands),
        cmocka_unit_test(test_report_kvlcc2),
    };
    return cmocka_run_group_tests_name("plot", tests, setup, teardown);
}
