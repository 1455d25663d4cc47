/*
 * vmm/host/plot_fit.h -- pictures of a model's fit and spread, drawn with gnuplot like the run
 * plots of vmm/host/plot.h (script FILE.gp kept beside FILE.svg / FILE.png, atomic writes, no
 * user string as gnuplot code; opts: title, size, gnuplot, script_only):
 *
 *   ecdf     the empirical distribution function (ECDF) of each Monte Carlo metric over the
 *            draws (`vmm predict --monte-carlo N --plot FILE` writes it as FILE.ecdf.EXT, its
 *            draws as FILE.draws.csv; `vmm plot ecdf DRAWS.csv`): one panel per metric, the
 *            95 % interval (2.5 and 97.5 percentiles, as vmm predict --monte-carlo prints them)
 *            shaded and its values written, the nominal prediction dashed and the IMO limit as
 *            a red line (off the scale: an arrow at the edge with the limit and its margin).
 *            An ECDF rather than a histogram: no bin width to choose with tens of draws, every
 *            draw visible, the percentiles read where the curve crosses 0.025 and 0.975, and the
 *            fraction of draws beyond the limit read at the limit line.
 *   captive  measured against predicted Y' and N' of static captive tests (`vmm captive --plot
 *            FILE`, `vmm plot captive TABLE.txt` on vmm captive's printed table): Y' and N'
 *            over the drift angle beta (tests at delta = 0; the drift + rudder tests apart) and
 *            over the rudder angle delta (tests at beta = 0; the other carriage speeds apart),
 *            measured as circles, the model as crosses joined by a line.
 *   cv       the held-out runs of `vmm cv` (`vmm plot cv CV.txt` on its printed table):
 *            predicted against measured 1st and 2nd overshoot [deg] of every zigzag run, the
 *            closed-loop prediction filled, the replay open, each point named, with the 1:1
 *            line and the band of +-VMM_PLOT_CV_BAND_DEG around it; turn runs (if any) in a
 *            third panel, advance and tactical diameter [m] against the 1:1 line.
 *
 * Table readers: errors name "FILE:LINE: field 'NAME': problem" (-1 with err).
 */
#ifndef VMM_HOST_PLOT_FIT_H
#define VMM_HOST_PLOT_FIT_H

#ifdef __cplusplus
extern "C" {
#endif

#include <stddef.h>
#include "vmm/host/err.h"
#include "vmm/host/plot.h"
#include "vmm/host/run.h"

/* ------------------------------------------------------------------ Monte Carlo ECDF */

#define VMM_PLOT_ECDF_MAXM 3 /* metrics per manoeuvre: advance transfer tactical_diameter */

/* The metrics of n draws: metric k has name[k] (a metric name of vmm predict: advance,
 * first_overshoot, ...), unit[k] ("m" or "deg"), val[k * n + i] of draw i (NaN: the draw did not
 * reach it), the nominal prediction and the IMO limit (NaN: none). failed[i] nonzero: draw i
 * failed (its manoeuvre did not complete, as vmm predict --monte-carlo counts draws_failed) and
 * is left out of the ECDF and its percentiles (failed NULL: none failed). val and failed are
 * malloc'd (vmm_plot_ecdf_free). The picture's statistics are those vmm predict prints: over the
 * draws that did not fail, the percentiles by vmm_mc_percentile. */
typedef struct vmm_plot_ecdf {
    size_t n, nm;
    char name[VMM_PLOT_ECDF_MAXM][32];
    const char *unit[VMM_PLOT_ECDF_MAXM];
    double nominal[VMM_PLOT_ECDF_MAXM], limit[VMM_PLOT_ECDF_MAXM];
    double *val;
    unsigned char *failed;
} vmm_plot_ecdf;

void vmm_plot_ecdf_init(vmm_plot_ecdf *e);
void vmm_plot_ecdf_free(vmm_plot_ecdf *e);
/* The draws file (FILE.draws.csv): columns draw, then the metrics present among advance
 * transfer tactical_diameter first_overshoot second_overshoot, and NAME_limit (constant, may be
 * NaN), and failed (1: the draw failed, its metrics NaN; optional, absent: none failed); the row
 * of draw 0 is the nominal prediction, draws 1..N follow. The file run (read with
 * vmm_run_read, named path) into e. -1 with err (no metric column, no draw, a draw number that is
 * not an integer >= 0). */
int vmm_plot_ecdf_from_run(vmm_plot_ecdf *e, const vmm_run *run, const char *path, vmm_err *err);
/* e from metrics: the nominal prediction's (its is_zigzag chooses the metrics, its IMO limits
 * are the limits) and those of n draws (NaN: not reached); failed[n] (may be NULL: none) marks
 * the failed draws, whose metrics are taken as NaN. -1 with err (out of memory). */
struct vmm_metrics;
int vmm_plot_ecdf_set(vmm_plot_ecdf *e, const struct vmm_metrics *nominal, const struct vmm_metrics *draws,
                      const unsigned char *failed, size_t n, vmm_err *err);
/* e as the draws file at path (atomic). */
int vmm_plot_ecdf_write(const vmm_plot_ecdf *e, const char *path, vmm_err *err);
/* The ECDF picture of e into out (.svg or .png): the total, failed and per metric the draws that
 * did not reach it stated on the picture. -1 with err (a metric without a finite draw). */
int vmm_plot_ecdf_draw(const vmm_plot_ecdf *e, const char *out, const vmm_plot_opts *opts, vmm_err *err);

/* ------------------------------------------------------------------ captive fit */

/* One captive test: its number, drift and rudder angle [deg], carriage speed [m/s], measured
 * and predicted X' Y' N' (prime, as in vmm/host/captive.h), its line in the source. */
typedef struct vmm_plot_captive_row {
    long run_no;
    double beta_deg, delta_deg, U;
    double meas[3], pred[3];
    size_t line;
} vmm_plot_captive_row;

/* n tests (row malloc'd) and the RMS errors over RMS measured per dof (NaN: not known). */
typedef struct vmm_plot_captive {
    size_t n;
    vmm_plot_captive_row *row;
    double rel[3];
} vmm_plot_captive;

void vmm_plot_captive_init(vmm_plot_captive *c);
void vmm_plot_captive_free(vmm_plot_captive *c);
/* The printed table of `vmm captive` (vmm_captive_fprint: a '#' header line, rows "run beta
 * delta U X'_meas X'_model Y'_meas Y'_model N'_meas N'_model", the rms_error_D_rel lines) into c.
 * -1 with err "FILE:LINE: field 'NAME': ..." (a row of the wrong length, a non-number, no test). */
int vmm_plot_captive_read(vmm_plot_captive *c, const char *path, vmm_err *err);
int vmm_plot_captive_parse(vmm_plot_captive *c, const char *text, size_t len, const char *name, vmm_err *err);
/* The picture of `vmm captive --plot FILE`: the tests of cap with the model's forces pred[3 n]
 * and the RMS errors rel[3] (may be NULL) of vmm_captive_predict (vmm/host/captive.h). opts may
 * be NULL. */
struct vmm_captive;
int vmm_plot_captive_result(const char *out, const struct vmm_captive *cap, const double *pred,
                            const double *rel, const vmm_plot_opts *opts, vmm_err *err);
/* The picture of c into out. -1 with err (no test at delta = 0 nor at beta = 0). */
int vmm_plot_captive_draw(const vmm_plot_captive *c, const char *out, const vmm_plot_opts *opts,
                          vmm_err *err);

/* ------------------------------------------------------------------ cross-validation */

#define VMM_PLOT_CV_BAND_DEG 1.5 /* the accuracy target of a held-out overshoot [deg] */

/* One held-out run of `vmm cv`: name, zigzag (1) or turn (0), rudder and trigger [deg] (turn:
 * trigger NaN), measured, closed-loop predicted and replayed metrics: zigzag 1st, 2nd overshoot
 * [deg]; turn advance, tactical diameter [m] (NaN: not reached). */
typedef struct vmm_plot_cv_row {
    char name[256];
    int zigzag;
    double rudder_deg, trigger_deg;
    double meas[2], pred[2], replay[2];
    double rmse; /* position RMSE of the replay [m] */
    size_t line;
} vmm_plot_cv_row;

typedef struct vmm_plot_cv {
    size_t n;
    vmm_plot_cv_row *row; /* malloc'd */
} vmm_plot_cv;

void vmm_plot_cv_init(vmm_plot_cv *cv);
void vmm_plot_cv_free(vmm_plot_cv *cv);
/* vmm cv's printed table: '#' lines skipped, one line per held-out run ("NAME RMSE zigzag
 * R/T@RATE MEAS_1 PRED_1 MEAS_2 PRED_2 REPLAY_1 REPLAY_2 REACT" or "NAME RMSE turn R MEAS_ADV
 * PRED_ADV MEAS_TD PRED_TD REPLAY_ADV REPLAY_TD"), the cv_* summary lines skipped. -1 with err
 * "FILE:LINE: ..." (a line of neither form, a non-number, no run). */
int vmm_plot_cv_read(vmm_plot_cv *cv, const char *path, vmm_err *err);
int vmm_plot_cv_parse(vmm_plot_cv *cv, const char *text, size_t len, const char *name, vmm_err *err);
/* The picture of cv into out. -1 with err (no run with a finite measured and predicted metric). */
int vmm_plot_cv_draw(const vmm_plot_cv *cv, const char *out, const vmm_plot_opts *opts, vmm_err *err);

#ifdef __cplusplus
}
#endif

#endif
