/*
 * vmm/host/bridge.h -- the LCM bridge (`vmm bridge`): measurements in, filtered states and
 * predictions out (types in lcm_types/, wire format in vmm/lcm_codec.h).
 *
 * Per measurement message, in arrival order, on the thread that feeds the bridge:
 *   - undecodable bytes (wrong size or fingerprint): counted, ignored;
 *   - time: all utime arithmetic is overflow-checked (vmm_utime_diff). A utime more than
 *     max_jump [s] (default 60) after or before the last processed one is an implausible jump:
 *     rejected and counted (time_rejected), never adopted as the new time base; only when
 *     jump_confirm (default 3) consecutive messages agree on a new time base (each within
 *     max_jump after the previous rejected one) does the bridge re-initialise on it (rebased,
 *     one line on stderr) with the last of them;
 *   - otherwise utime <= the last processed utime (duplicate or backwards): dropped, counted;
 *   - a field is masked when its valid bit is clear, its value is not finite, or it is
 *     implausible: |x0|, |y0| > VMM_RUN_POS_MAX, |delta| > VMM_RUN_DELTA_MAX (the run reader's
 *     bounds, vmm_run_limit in vmm/host/run.h) or |thrust| > the ship's weight m g (9.80665
 *     m/s^2); an implausible value is a fault, counted per field (implausible[]), with a line
 *     on stderr naming the field, the utime and the bound (verbose; at most one per field per
 *     10 s of message time, the lines left out counted in the next one); a masked
 *     control holds its last valid value (0 before any), masked positions are left out of the
 *     update (vmm_ekf_update's mask);
 *   - the yaw rate r (VALID_R, a rate gyro) is a fourth measured component when sigma_r > 0:
 *     the EKF's C gains the row e_r (noise sigma_r^2), the kinematic estimator of --adapt a rate
 *     update; |r| > pi rad/s is implausible (masked, counted as the others); a message without
 *     VALID_R is not "masked" (most sensors have no gyro); sigma_r 0 ignores the field;
 *   - until the filter is initialised the messages are buffered (n_init of them with all of
 *     x0, y0, psi valid); then the initial state is computed exactly as `vmm filter` does and the
 *     buffered messages are filtered and published at once (status STATUS_INIT on the first);
 *   - afterwards one EKF step per message: predict over dt = utime difference with the previous
 *     message's controls, update with the valid positions, publish the filtered state;
 *   - a gap dt > gap_factor * h (h the filter's nominal step) is predicted in equal sub-steps of
 *     at most h (STATUS_GAP); when dt, or the time since the last accepted update, exceeds
 *     max_gap the filter re-initialises (STATUS_INIT on the next published state, counted,
 *     one line on stderr);
 *   - every pred_every published states, a prediction: the current state simulated horizon
 *     seconds ahead with the current controls held (RK4, step pred_h), sampled every pred_step.
 *     pred_async 0: computed and published in the call, after the state (reproducible);
 *     pred_async 1: handed to a worker thread (one-slot hand-off: the measurement path only
 *     copies the state). When predictions cannot keep up, a request the worker has not yet
 *     taken is replaced by the newer one, and a finished prediction not yet published by a
 *     newer finished one: only the newest state's prediction is ever waiting; every such loss
 *     is counted (pred_dropped), so predictions + pred_dropped = the requests. A finished
 *     prediction is published by the thread that feeds the bridge (emit is never called from
 *     the worker): after the state of a later message, or by vmm_bridge_poll /
 *     vmm_bridge_flush. Its utime says which state it starts from.
 * A failed filter step (VMM_ESPEED, non-finite ...) leaves the state as it was
 * (STATUS_ERROR, counted); nothing here aborts on bad input.
 *
 * Online adaptation (adapt = 1; vmm/adapt.h does the estimation, docs/adaptation.md):
 *   - the estimate starts from the prior (opt.prior, or the system's model). With adapt_source
 *     VMM_BRIDGE_ADAPT_KINEMATIC (the default) it takes every processed message's measured
 *     positions and heading (masked ones NaN) with its controls through vmm_kinfilt_adapt_push
 *     (vmm/kinfilt.h: a kinematic fixed-lag smoother, no hydrodynamic model, its own gate;
 *     settings kin_opt, and from the first message with a yaw rate on kin_opt_gyro, the
 *     estimator restarted with them; the gyro's bias estimated unless q_bias is 0);
 *     with VMM_BRIDGE_ADAPT_EKF, through vmm_adapt_push, every filtered state that followed an
 *     accepted measurement update whose NIS is not an outlier (above outlier_ratio times the
 *     running mean of the clipped NIS:
 *     an outlier the filter took, and the outlier_hold states after it (its recovery), are
 *     not pushed; nor is a state predicted through a dropout, a failed step or a message
 *     without positions), at time (utime - the first utime) / 1e6 [s];
 *   - the filter and the predictions use the model "in use": at first the system's model, then
 *     the last candidate that passed the consistency test. A test starts once adapt_window
 *     states have been pushed, and again after each test as soon as the estimate has taken a
 *     new sample (vmm/adapt.h forms one per block of states): the candidate is the estimate at
 *     that moment (vmm_adapt_model), and a shadow EKF copied from the filter runs with it over
 *     the next adapt_window messages, fed exactly as the filter. Over the messages where both
 *     computed an innovation, each NIS is clipped at nis_clip and averaged: nis_model (the
 *     filter's), nis_candidate (the shadow's). The candidate passes when at least half of the
 *     window's messages were paired, nis_candidate <= (1 + adapt_margin) nis_model and (with
 *     adapt_horizon > 0) the same holds for open-loop predictions: both models, restarted from
 *     the filter's state every adapt_horizon seconds and run (RK4, the messages' controls)
 *     through the window, give RMS position errors pos_model, pos_candidate against the
 *     measured positions. Then the filter switches to the candidate (its model, and the
 *     shadow's state and covariance). Otherwise it
 *     is refused and the filter keeps its model. A re-initialisation abandons a running test;
 *   - a vmm.model_t on ch_model every model_every published states, at every switch, and by
 *     vmm_bridge_model_final at the end (STATUS_FINAL);
 *   - vmm_bridge_write_params writes the model in use as a parameter file (vmm_ofile: never
 *     half-written).
 * With adapt = 0 nothing of this runs and the message path is the one above.
 */
#ifndef VMM_HOST_BRIDGE_H
#define VMM_HOST_BRIDGE_H

#ifdef __cplusplus
extern "C" {
#endif

#include <stdio.h>
#include <stddef.h>
#include <stdint.h>
#include <lcm/lcm.h>

#include "vmm/model.h"
#include "vmm/system.h"
#include "vmm/ekf.h"
#include "vmm/lcm_codec.h"
#include "vmm/adapt.h"
#include "vmm/kinfilt.h"
#include "vmm/kinsplit.h"
#include "vmm/host/err.h"
#include "vmm/host/filter.h"
#include "vmm/host/io.h"

#define VMM_BRIDGE_CH_MEAS  "VMM_MEASUREMENT"
#define VMM_BRIDGE_CH_STATE "VMM_STATE"
#define VMM_BRIDGE_CH_PRED  "VMM_PREDICTION"
#define VMM_BRIDGE_CH_MODEL "VMM_MODEL"
enum { VMM_BRIDGE_ADAPT_EKF = 0, VMM_BRIDGE_ADAPT_KINEMATIC = 1 };
#define VMM_BRIDGE_INIT_MAX 64
/* The measurement fields, in the order of vmm.measurement_t (the index of implausible[]). */
enum {
    VMM_BRIDGE_FIELD_X0,
    VMM_BRIDGE_FIELD_Y0,
    VMM_BRIDGE_FIELD_PSI,
    VMM_BRIDGE_FIELD_R,
    VMM_BRIDGE_FIELD_DELTA,
    VMM_BRIDGE_FIELD_THRUST,
    VMM_BRIDGE_FIELD_REV,
    VMM_BRIDGE_NFIELD
};

typedef struct vmm_bridge_options {
    const char *ch_meas, *ch_state, *ch_pred; /* channel names */
    int pred_every;    /* K: a prediction every K published states (0: none) [default 10] */
    double horizon;    /* T [s], default 60 */
    double pred_step;  /* spacing of the predicted points [s], default 0.5
                              (horizon / pred_step + 1 <= VMM_LCM_PRED_MAX) */
    double pred_h;     /* RK4 step of the prediction [s], default 0.05 (divides pred_step) */
    double max_gap;    /* [s], default 5 */
    double gap_factor; /* dt > gap_factor * h is a gap [default 1.5] */
    double max_jump;   /* [s], default 60: a larger jump of utime (either way) is rejected */
    int jump_confirm;  /* consecutive messages on a new time base that re-initialise [3] */
    int skip_corrupt;  /* `vmm bridge`: corrupt log events and rejected utimes are not an
                              error (exit 0); the library only stores it (default 0) */
    int verbose;       /* 1: a line per re-initialisation on stderr (default 1) */
    int pred_async;    /* 1: predictions on a worker thread (see above); default 0 */
    /* the filter settings of `vmm filter` (vmm/host/filter.h), used the same way: Q, R, P0 by
       vmm_filter_covariances, the initial state by vmm_filter_initial_state over the buffered
       samples; h <= 0 means the median step of the buffered samples (the whole run's median
       for `vmm filter`: equal for evenly sampled data). forward_only is ignored. */
    vmm_filter_settings filter;
    double sigma_r; /* [rad/s] standard deviation of a measured yaw rate (a rate gyro, the
                          message's r with VALID_R): the EKF's R_r = sigma_r^2 and the kinematic
                          estimator's sigma_r; 0: the field is ignored (default 0.02 deg/s) */
    /* online adaptation (see above) */
    int adapt;                /* 1: on (default 0) */
    const char *ch_model;     /* vmm.model_t channel (VMM_MODEL) */
    const vmm_model *prior;   /* the adaptation's prior (copied at vmm_bridge_new); NULL: the
                                 system's model */
    int adapt_source;         /* the samples: VMM_BRIDGE_ADAPT_KINEMATIC (default: every message's
                                 measurement through vmm_kinfilt_adapt_push, no model in the
                                 state estimation) or VMM_BRIDGE_ADAPT_EKF (the filter's states) */
    vmm_kinfilt_opts kin_opt; /* the kinematic estimator's settings (vmm_kinfilt_default_opts) */
    /* its settings from the first message that carries a yaw rate (VALID_R, sigma_r > 0) on, the
       estimator then restarted with them (default kin_opt with q_pos 3e-5 m^2/s^5 and lag 50:
       with r measured the positions limit the yaw damping, docs/adaptation.md); in both the
       bridge's sigma_r replaces sigma_r when it is > 0 */
    vmm_kinfilt_opts kin_opt_gyro;
    int kin_split; /* with the kinematic source: the split-sample noise compensation of the N
                      equation (vmm/kinsplit.h: two more estimators on the even and the odd
                      messages; --kin-split; default 0) */
    vmm_adapt_opts adapt_opt; /* the estimator's settings (vmm_adapt_default_opts, but block 51:
                                 5 s at 10 Hz; T_forget is --forgetting, block --adapt-block) */
    int adapt_window;         /* N: messages per consistency test, >= 10 (default 300) */
    double adapt_margin;      /* a candidate passes with nis_candidate <= (1 + margin) nis_model
                                 (and the same for pos_*), >= 0 (default 0: not worse) */
    double adapt_horizon;     /* [s] the test's open-loop predictions restart from the filter's
                                 state every this many seconds; 0: no prediction test, the NIS
                                 alone decides (default 30) */
    double nis_clip;          /* NIS clipped at this in the test's means and the running mean
                                 (default 100: an outlier weighs as 100, not 1e5) */
    double outlier_ratio;     /* a state whose NIS exceeds this times the running mean of the
                                 clipped NIS is an outlier, not pushed, >= 1 (default 20) */
    int outlier_hold;         /* nor are the next K states after an outlier (the filter's
                                 recovery from it), >= 0 (default 20) */
    int model_every;          /* a vmm.model_t every K published states, >= 1 (default 10) */
} vmm_bridge_options;

typedef struct vmm_bridge_counts {
    unsigned long received;       /* messages on the measurement channel */
    unsigned long undecodable;    /* wrong size or fingerprint */
    unsigned long dropped;        /* duplicate or backwards utime */
    unsigned long masked;         /* messages with at least one masked field */
    unsigned long accepted;       /* measurement updates applied */
    unsigned long rejected;       /* updates refused by the gate */
    unsigned long predict_only;   /* steps without any valid position */
    unsigned long yaw_rate;       /* messages whose yaw rate (VALID_R) was used */
    unsigned long gaps;           /* sub-stepped gaps */
    unsigned long reinit;         /* re-initialisations after a gap */
    unsigned long errors;         /* failed filter steps (state held) */
    unsigned long states;         /* filtered states published */
    unsigned long predictions;    /* predictions published */
    unsigned long publish_failed; /* lcm_publish (or emit) failures */
    unsigned long time_rejected;  /* implausible utime jumps rejected */
    unsigned long rebased;        /* re-initialisations on a new time base */
    unsigned long pred_dropped;   /* prediction requests or results replaced by newer ones */
    /* online adaptation (0 without it) */
    unsigned long adapt_pushed; /* states pushed to the estimate */
    unsigned long adapt_used;   /* samples that updated it (vmm_adapt n_used) */
    unsigned long adapt_gated;  /* samples its residual gate refused */
    unsigned long tests;        /* consistency tests completed */
    unsigned long switches;     /* of which passed: the filter switched model */
    unsigned long tests_void;   /* tests abandoned (re-initialisation, too few paired NIS,
                                     candidate not usable) */
    unsigned long models;       /* vmm.model_t published */
    /* implausible values masked, per field (VMM_BRIDGE_FIELD_*) */
    unsigned long implausible[VMM_BRIDGE_NFIELD];
} vmm_bridge_counts;

/* Where encoded output goes: (channel, bytes). Returns 0 on success. */
typedef int (*vmm_bridge_emit_fn)(void *user, const char *channel, const unsigned char *buf, size_t len);

typedef struct vmm_bridge vmm_bridge;

/* The defaults above (channels VMM_MEASUREMENT, VMM_STATE, VMM_PREDICTION). vmm_bridge_new
 * refuses two uses of one channel: the measurement, state, prediction (pred_every > 0) and
 * model (adapt) channels must differ. */
void vmm_bridge_options_default(vmm_bridge_options *opt);
/* The checks vmm_bridge_new makes on opt alone (channel names and their uses, the filter's
 * settings, gaps, jumps, the prediction's horizon and steps, the adaptation's options), so that
 * a command can refuse bad options as bad usage before it opens anything. 0, or -1 with err
 * naming the option. */
int vmm_bridge_options_check(const vmm_bridge_options *opt, vmm_err *err);
#define VMM_BRIDGE_OPTIONS_HELP                                                                              \
    "    --channel C        measurement channel (VMM_MEASUREMENT)\n"                                         \
    "    --state-channel C  filtered-state channel (VMM_STATE)\n"                                            \
    "    --pred-channel C   prediction channel (VMM_PREDICTION)\n"                                           \
    "    --pred-every K     a prediction every K filtered states, 0: none (10)\n"                            \
    "    --horizon T        prediction horizon [s] (60)\n"                                                   \
    "    --pred-step S      spacing of the predicted points [s] (0.5; at most 128 points)\n"                 \
    "    --pred-h H         RK4 step of the prediction [s] (0.05)\n"                                         \
    "    --max-gap S        re-initialise after a gap longer than S [s] (5)\n"                               \
    "    --gap-factor F     a step longer than F*h is sub-stepped as a gap (1.5)\n"                          \
    "    --max-jump S       a utime more than S [s] after or before the last is rejected (60)\n"             \
    "    --jump-confirm K   K consecutive messages on a new time base re-initialise on it (3)\n"             \
    "    --skip-corrupt     corrupt log events and rejected utimes are counted, not an error\n"              \
    "    --quiet            no line per re-initialisation or implausible field value\n"                      \
    "    --pred-inline      predictions computed on the measurement path, in order, every one\n"             \
    "                       published (reproducible; default: on a worker thread, the newest\n"              \
    "                       state's prediction, older requests dropped and counted)\n"                       \
    "    filter settings, as `vmm filter` (same defaults):\n"                                                \
    "    --settings FILE    filter settings file (name value lines); other options override it\n"            \
    "    --q-u Q --q-v Q --q-r Q   process variances (0.003 0.003 0.0019; q_r in deg)\n"                     \
    "    --e-pos M --e-psi DEG     maximum measurement errors (0.05 m, 0.5 deg)\n"                           \
    "    --sigma-r DEG_S    standard deviation of a measured yaw rate (the message's r, a\n"                 \
    "                       gyro) [deg/s] (0.02); 0: the field is ignored\n"                                 \
    "    --h H              step for Q [s] (default: median step of the first samples)\n"                    \
    "    --gate G           chi-square gate on the NIS, 0: off (0)\n"                                        \
    "    --rk4              RK4 propagation in the EKF (default: forward Euler)\n"                           \
    "    --n-init N         samples for the initial state (5)\n"                                             \
    "    --p0 method|data   velocity block of P0 (data)\n"                                                   \
    "    online adaptation (docs/adaptation.md):\n"                                                          \
    "    --adapt            re-identify the model while sailing; publish it (vmm.model_t)\n"                 \
    "    --forgetting T     memory of the estimate's forgetting [s] (300)\n"                                 \
    "    --prior P          the estimate's prior parameter file (default: --params)\n"                       \
    "    --adapt-source kinematic|ekf  its samples: a kinematic smoother of the measurements\n"              \
    "                       (no model; default) or the filter's states (which lean on its model)\n"          \
    "    --adapt-block N    states per integrated sample of the estimate (51: 5 s at 10 Hz)\n"               \
    "    the kinematic smoother of --adapt-source kinematic (each option sets it both without and\n"         \
    "    with a gyro; Q > 0 (--kin-q-bias: >= 0), each at most 1e6):\n"                                     \
    "    --kin-q-pos Q      jerk spectral density of x0, y0 [m^2/s^5] (1e-3; with a gyro 3e-5)\n"            \
    "    --kin-q-psi Q      jerk spectral density of the heading [rad^2/s^5] (1e-5)\n"                       \
    "    --kin-lag N        smoothing lag [samples], 0..50 (30; with a gyro 50)\n"                           \
    "    --kin-q-bias Q     spectral density of the gyro bias's random walk [rad^2/s^3]; 0: no\n"            \
    "                       bias estimated, the yaw rate taken as measured (1e-11)\n"                        \
    "                       (\"with a gyro\": from the first message with a yaw rate on)\n"                  \
    "    --kin-split        the N equation's noise compensation: two more smoothers on the even\n"          \
    "                       and the odd messages, their difference taken out (3 times the time)\n"         \
    "    --model-channel C  vmm.model_t channel (VMM_MODEL)\n"                                               \
    "    --model-every K    a vmm.model_t every K filtered states, and at each switch (10)\n"                \
    "    --adapt-window N   messages per consistency test of a candidate model (300)\n"                      \
    "    --adapt-margin M   the candidate passes when its mean NIS <= (1+M) * the model's (0)\n"             \
    "    --adapt-horizon S  and its open-loop predictions, restarted every S s, too; 0: NIS only (30)\n"     \
    "    --nis-clip C       each NIS clipped at C in the test's means (100)\n"                               \
    "    --outlier-ratio R  (--adapt-source ekf) a state whose NIS is over R * the running mean\n"           \
    "                       NIS is not adapted on (20)\n"                                                    \
    "    --outlier-hold K   nor are the K states after it (20)\n"                                            \
    "    --model-out FILE   the model in use as a parameter file at exit and on SIGUSR1\n"
/* Help text of these options (static). */
const char *vmm_bridge_options_help(void);

/* A bridge for a system (ship + model, copied). emit receives every encoded output message
 * (always on the feeding thread). NULL with err set on bad options or when the prediction
 * worker cannot be started. vmm_bridge_free stops and joins the worker (a pending prediction
 * is not published: vmm_bridge_flush first). */
vmm_bridge *vmm_bridge_new(const vmm_system *sys, const vmm_bridge_options *opt, vmm_bridge_emit_fn emit,
                           void *user, vmm_err *err);
void vmm_bridge_free(vmm_bridge *b);

/* Processes one encoded measurement message (the bytes of one LCM message). Never fails on
 * bad bytes (they are counted); returns the number of states published by this call. */
int vmm_bridge_feed(vmm_bridge *b, const unsigned char *data, size_t len);
/* Processes one decoded measurement (as vmm_bridge_feed after decoding). */
int vmm_bridge_feed_msg(vmm_bridge *b, const vmm_lcm_measurement *m);

/* pred_async: publishes a finished prediction, if one waits (no wait); vmm_bridge_flush waits
 * until the worker has nothing pending and publishes the result (the end of an input). Both do
 * nothing with pred_async 0. Called by the feeding thread only. */
void vmm_bridge_poll(vmm_bridge *b);
void vmm_bridge_flush(vmm_bridge *b);

/* Counts; with pred_async, predictions and pred_dropped are final after vmm_bridge_flush. */
const vmm_bridge_counts *vmm_bridge_counts_get(const vmm_bridge *b);
/* The summary lines "name value" of the counts (implausible_x0 ... implausible_rev: the
 * implausible values masked per field). On stderr besides: "no message received" when none
 * was, and a line with the fields that had implausible values. */
void vmm_bridge_print_summary(FILE *f, const vmm_bridge *b);

/* The prediction of the bridge's current filtered state (utime of that state); VMM_EINVAL
 * before initialisation. Usable without LCM (benchmarks). */
int vmm_bridge_predict(vmm_bridge *b, vmm_lcm_prediction *pred);

/* Adaptation (adapt = 1; VMM_EINVAL / NULL without it). The model in use (filter and
 * predictions) into *in_use, the current estimate into *estimate (either may be NULL). */
int vmm_bridge_models(const vmm_bridge *b, vmm_model *in_use, vmm_model *estimate);
/* The vmm.model_t of the moment (utime of the last processed message; status bits as
 * published, plus extra_status). */
int vmm_bridge_model_msg(const vmm_bridge *b, vmm_lcm_model *m, int32_t extra_status);
/* Publishes the last vmm.model_t (STATUS_FINAL) on ch_model (the end of an input). 0, -1. */
int vmm_bridge_model_final(vmm_bridge *b);
/* Writes the model in use as a parameter file (vmm_params_write_prov, prov may be NULL):
 * atomically, the old file untouched on any failure. 0, or -1 with err. */
int vmm_bridge_write_params(const vmm_bridge *b, const vmm_provenance *prov, const char *path, vmm_err *err);

/* LCM glue: an emit function publishing on an lcm_t (user = the lcm_t *). */
int vmm_bridge_emit_lcm(void *user, const char *channel, const unsigned char *buf, size_t len);
/* Subscribes the bridge to its measurement channel on lcm (raw bytes, decoded by the core
 * codec) and raises the subscription's queue capacity so a log replays without drops.
 * Returns 0, or -1 with err set. */
int vmm_bridge_subscribe(vmm_bridge *b, lcm_t *lcm, vmm_err *err);

/* *d = a - b [us] for utimes a, b: 0, or -1 when the difference does not fit an int64 (*d
 * then INT64_MAX or INT64_MIN, the side of the true value). */
int vmm_utime_diff(int64_t *d, int64_t a, int64_t b);

/* URL helper: a file:// URL for reading (no mode= or mode=r) without a speed= gets speed=0
 * (as fast as possible). Writes into out[size]; returns 0, -1 if too long. */
int vmm_bridge_input_url(char *out, size_t size, const char *url);

#ifdef __cplusplus
}
#endif

#endif
