/* bridge.c -- the LCM bridge: measurements in, filtered states and predictions out
 * (vmm/host/bridge.h). */
#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>
#ifdef __linux__
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>
#endif

#include "vmm/host/bridge.h"
#include "vmm/host/num.h"
#include "vmm/host/run.h"
#include "vmm/rk4.h"

typedef struct sample {
    int64_t utime;
    vmm_real z[VMM_EKF_NZ]; /* x0 y0 psi r */
    unsigned mask;          /* valid components, VMM_EKF_MEAS_* */
    vmm_controls c;         /* controls after masking (held values filled in) */
    int masked;             /* some field was masked */
} sample;

/* What a prediction needs: the state, its utime, the controls held. */
typedef struct pred_req {
    int64_t utime;
    vmm_real x[VMM_NX];
    vmm_controls c;
} pred_req;

/* The online adaptation (opt.adapt; allocated only then). */
typedef struct adapt_state {
    vmm_adapt ad;    /* the recursive estimate (vmm/adapt.h) */
    vmm_kinfilt kf;  /* the kinematic estimator of the samples (adapt_source 1) */
    vmm_kinsplit ks; /* its half-rate pair (kin_split) */
    int kin_gyro;    /* it runs with kin_opt_gyro (a message carried a yaw rate) */
    int64_t t0;      /* utime of time 0 of the pushed states */
    int have_t0;
    int testing;                /* a candidate is being tested */
    vmm_model cand;             /* the candidate (the estimate when the test started) */
    vmm_system csys;            /* its system */
    vmm_ekf cekf;               /* the shadow filter running with it */
    int tn, tpairs;             /* messages of the test so far; of which with both NIS */
    double sum_model, sum_cand; /* clipped NIS sums over the pairs */
    unsigned long used_at_cand; /* n_used when the last candidate was formed */
    int have_cand;              /* a candidate was formed */
    double nis_model, nis_cand; /* means of the last completed test */
    /* the test's open-loop predictions: both models from the filter's state, reset every
       adapt_horizon seconds; squared position errors against the measurements */
    vmm_real olx[2][VMM_NX]; /* the model in use's, the candidate's */
    double ol_t;             /* time since the last reset [s] */
    double ol_sum[2];
    unsigned long ol_n;
    double pos_model, pos_cand; /* RMS of the last completed test [m] */
    int refused;                /* the last completed test refused its candidate */
    int prior_in_use;           /* no switch yet */
    unsigned long since_model;  /* states published since the last vmm.model_t */
    double nis_ref;             /* running mean of the clipped NIS (the outlier test) */
    int nis_ref_n;              /* updates in it, up to 50 */
    int hold;                   /* states still held back after an outlier */
    vmm_system req_sys;         /* the model in use for the pending prediction request (under mu) */
    vmm_system wsys;            /* the worker's copy */
    unsigned char mbuf[VMM_LCM_MODEL_SIZE];
} adapt_state;

struct vmm_bridge {
    vmm_system sys;
    vmm_bridge_options opt;
    vmm_bridge_emit_fn emit;
    void *user;
    vmm_bridge_counts n;
    vmm_ekf ekf;
    int running;        /* 1 once initialised */
    int reinit_pending; /* the next published state carries STATUS_INIT */
    sample buf[VMM_BRIDGE_INIT_MAX];
    int nbuf, nfull; /* buffered samples, of which with all positions */
    int have_last;
    int64_t last_utime;        /* last processed (not dropped) message */
    int64_t last_update_utime; /* last accepted update */
    int64_t max_jump_us;       /* opt.max_jump [us] */
    int64_t jump_utime;        /* utime of the last rejected jump */
    int njump;                 /* consecutive rejected jumps agreeing on a new time base */
    vmm_controls c_last;       /* controls of the last processed message */
    vmm_controls c_hold;       /* last valid value of each control */
    double h;                  /* nominal filter step [s] */
    unsigned long since_pred;  /* states published since the last prediction */
    vmm_lcm_prediction pred;   /* prediction scratch (3 KB) */
    unsigned char pbuf[VMM_LCM_PREDICTION_SIZE];
    /* the prediction worker (opt.pred_async): a one-slot hand-off each way, under mu */
    int worker_on;
    pthread_t worker;
    pthread_mutex_t mu;
    pthread_cond_t cv_req, cv_idle;
    int req_pending, busy, quit; /* a request waits; the worker computes; it is to stop */
    pred_req req;                /* the newest request not yet taken by the worker */
    int res_ready, res_ok;       /* a finished prediction waits to be published */
    size_t res_len;
    unsigned char rbuf[VMM_LCM_PREDICTION_SIZE];
    unsigned long res_superseded; /* finished predictions replaced before publication */
    vmm_lcm_prediction wpred;     /* the worker's scratch */
    unsigned char wbuf[VMM_LCM_PREDICTION_SIZE];
    adapt_state *as; /* online adaptation, NULL when off */
    /* the plausibility bounds of the fields [their units] and their rate-limited notes */
    double limit[VMM_BRIDGE_NFIELD];
    int noted[VMM_BRIDGE_NFIELD];                /* a note was printed */
    int64_t note_utime[VMM_BRIDGE_NFIELD];       /* the utime of the last one */
    unsigned long note_quiet[VMM_BRIDGE_NFIELD]; /* implausible values since, without a note */
};

static const char *const field_name[VMM_BRIDGE_NFIELD] = {"x0", "y0", "psi", "r", "delta", "thrust", "rev"};
static const char *const field_unit[VMM_BRIDGE_NFIELD] = {"m", "m", "rad", "rad/s", "rad", "N", "1/s"};
#define NOTE_EVERY_US INT64_C(10000000) /* at most one note per field per 10 s of message time */
#define GRAVITY       9.80665           /* [m/s^2], the thrust bound m g */

static void *worker_main(void *arg);

/* ---- options ---- */
void vmm_bridge_options_default(vmm_bridge_options *o)
{
    memset(o, 0, sizeof *o);
    o->ch_meas = VMM_BRIDGE_CH_MEAS;
    o->ch_state = VMM_BRIDGE_CH_STATE;
    o->ch_pred = VMM_BRIDGE_CH_PRED;
    o->pred_every = 10;
    o->horizon = 60.0;
    o->pred_step = 0.5;
    o->pred_h = 0.05;
    o->max_gap = 5.0;
    o->gap_factor = 1.5;
    o->max_jump = 60.0;
    o->jump_confirm = 3;
    o->verbose = 1;
    vmm_filter_settings_default(&o->filter);
    o->ch_model = VMM_BRIDGE_CH_MODEL;
    vmm_adapt_default_opts(&o->adapt_opt);
    o->adapt_opt.block = 51; /* 5 s at 10 Hz: the block integrals average the kinematic
                                estimator's correlated yaw-rate error (docs/adaptation.md) */
    o->adapt_source = VMM_BRIDGE_ADAPT_KINEMATIC;
    vmm_kinfilt_default_opts(&o->kin_opt);
    o->sigma_r = 0.02 * VMM_PI_D / 180.0;
    o->kin_opt.sigma_r = (vmm_real)o->sigma_r;
    o->kin_opt_gyro = o->kin_opt;
    o->kin_opt_gyro.q_pos = VMM_R(3e-5); /* with r measured, u and v limit the yaw damping */
    o->kin_opt_gyro.lag = 50;
    o->kin_split = 0;
    o->adapt_window = 300;
    o->adapt_margin = 0.0;
    o->nis_clip = 100.0;
    o->outlier_ratio = 20.0;
    o->outlier_hold = 20;
    o->adapt_horizon = 30.0;
    o->model_every = 10;
}

const char *vmm_bridge_options_help(void)
{
    return VMM_BRIDGE_OPTIONS_HELP;
}

/* The kinematic estimator's settings that `vmm bridge` sets, by their options; then the rest. */
static int kin_check(const vmm_kinfilt_opts *k, vmm_err *err)
{
    vmm_kinfilt_opts t = *k;
    vmm_kinfilt *kf;
    vmm_status st;
    if (!(k->q_pos > 0) || !isfinite((double)k->q_pos))
        return vmm_err_set(err, "option --kin-q-pos: must be > 0 m^2/s^5");
    if (!(k->q_psi > 0) || !isfinite((double)k->q_psi))
        return vmm_err_set(err, "option --kin-q-psi: must be > 0 rad^2/s^5");
    if (k->lag > VMM_KINFILT_MAX_LAG)
        return vmm_err_set(err, "option --kin-lag: %lu outside 0..%d", (unsigned long)k->lag,
                           VMM_KINFILT_MAX_LAG);
    if (!(k->q_bias >= 0) || !isfinite((double)k->q_bias))
        return vmm_err_set(err, "option --kin-q-bias: must be >= 0 rad^2/s^3 (0: no bias estimated)");
    /* the others (not options of the command) through the estimator's own check */
    if (!(t.sigma_r > 0)) t.sigma_r = VMM_R(1.0); /* the bridge's sigma_r replaces it */
    kf = malloc(sizeof *kf);
    if (!kf) return vmm_err_set(err, "bridge: out of memory");
    st = vmm_kinfilt_init(kf, &t);
    free(kf);
    if (st != VMM_OK) return vmm_err_set(err, "bridge: the kinematic estimator's settings are out of range");
    return 0;
}

int vmm_bridge_options_check(const vmm_bridge_options *o, vmm_err *err)
{
    double np;
    if (!o->ch_meas || !o->ch_state || !o->ch_pred || !*o->ch_meas || !*o->ch_state || !*o->ch_pred)
        return vmm_err_set(err, "bridge: empty channel name");
    if (vmm_filter_settings_check(&o->filter, err)) return -1;
    if (o->filter.n_init < 2 || o->filter.n_init > VMM_BRIDGE_INIT_MAX / 2)
        return vmm_err_set(err, "option --n-init: %d outside 2..%d", o->filter.n_init,
                           VMM_BRIDGE_INIT_MAX / 2);
    if (!strcmp(o->ch_state, o->ch_meas))
        return vmm_err_set(err, "option --state-channel: '%s' is the measurement channel", o->ch_state);
    if (o->pred_every && (!strcmp(o->ch_pred, o->ch_meas) || !strcmp(o->ch_pred, o->ch_state)))
        return vmm_err_set(err, "option --pred-channel: '%s' is the %s channel", o->ch_pred,
                           strcmp(o->ch_pred, o->ch_meas) ? "state" : "measurement");
    if (o->adapt && o->ch_model &&
        (!strcmp(o->ch_model, o->ch_meas) || !strcmp(o->ch_model, o->ch_state) ||
         (o->pred_every && !strcmp(o->ch_model, o->ch_pred))))
        return vmm_err_set(err, "option --model-channel: '%s' is the %s channel", o->ch_model,
                           !strcmp(o->ch_model, o->ch_meas)    ? "measurement"
                           : !strcmp(o->ch_model, o->ch_state) ? "state"
                                                               : "prediction");
    if (!(o->sigma_r >= 0) || !(o->sigma_r < 1e3))
        return vmm_err_set(err, "option --sigma-r: must be >= 0 deg/s (0: the yaw rate ignored)");
    if (!(o->max_gap > 0)) return vmm_err_set(err, "option --max-gap: must be > 0");
    if (!(o->gap_factor >= 1)) return vmm_err_set(err, "option --gap-factor: must be >= 1");
    if (!(o->max_jump > 0 && o->max_jump <= 1e9))
        return vmm_err_set(err, "option --max-jump: must be in (0, 1e9] s");
    if (o->jump_confirm < 2 || o->jump_confirm > 1000000)
        return vmm_err_set(err,
                           "option --jump-confirm: %d outside 2..1000000 (one message "
                           "never sets a new time base)",
                           o->jump_confirm);
    if (o->pred_every) {
        if (!(o->horizon > 0)) return vmm_err_set(err, "option --horizon: must be > 0");
        if (!(o->pred_step > 0)) return vmm_err_set(err, "option --pred-step: must be > 0");
        if (!(o->pred_h > 0) || o->pred_h > o->pred_step)
            return vmm_err_set(err, "option --pred-h: must be > 0 and <= --pred-step");
        np = floor(o->horizon / o->pred_step + 0.5) + 1;
        if (np > VMM_LCM_PRED_MAX)
            return vmm_err_set(err, "options --horizon/--pred-step: %.0f points, at most %d", np,
                               VMM_LCM_PRED_MAX);
    }
    if (o->adapt) {
        if (!o->ch_model || !*o->ch_model) return vmm_err_set(err, "bridge: empty model channel name");
        if (!(o->adapt_opt.T_forget > 0) || !isfinite((double)o->adapt_opt.T_forget))
            return vmm_err_set(err, "option --forgetting: must be > 0 s");
        if (o->adapt_window < 10 || o->adapt_window > 10000000)
            return vmm_err_set(err, "option --adapt-window: %d outside 10..10000000", o->adapt_window);
        if (!(o->adapt_margin >= 0) || !isfinite(o->adapt_margin))
            return vmm_err_set(err, "option --adapt-margin: must be >= 0");
        if (!(o->nis_clip > 0) || !isfinite(o->nis_clip))
            return vmm_err_set(err, "option --nis-clip: must be > 0");
        if (!(o->outlier_ratio >= 1) || !isfinite(o->outlier_ratio))
            return vmm_err_set(err, "option --outlier-ratio: must be >= 1");
        if (!(o->adapt_horizon >= 0) || !isfinite(o->adapt_horizon))
            return vmm_err_set(err, "option --adapt-horizon: must be >= 0 s");
        if (o->adapt_source != VMM_BRIDGE_ADAPT_EKF && o->adapt_source != VMM_BRIDGE_ADAPT_KINEMATIC)
            return vmm_err_set(err, "option --adapt-source: ekf or kinematic");
        if (kin_check(&o->kin_opt, err) || kin_check(&o->kin_opt_gyro, err)) return -1;
        if (o->kin_split && o->adapt_source != VMM_BRIDGE_ADAPT_KINEMATIC)
            return vmm_err_set(err, "option --kin-split: needs --adapt-source kinematic");
        if (o->adapt_opt.block < 2 || o->adapt_opt.block > VMM_ADAPT_MAX_BLOCK)
            return vmm_err_set(err, "option --adapt-block: %lu outside 2..%d",
                               (unsigned long)o->adapt_opt.block, VMM_ADAPT_MAX_BLOCK);
        if (o->outlier_hold < 0 || o->outlier_hold > 1000000)
            return vmm_err_set(err, "option --outlier-hold: %d outside 0..1000000", o->outlier_hold);
        if (o->model_every < 1) return vmm_err_set(err, "option --model-every: must be >= 1");
    }
    return 0;
}

/* 1 when two models have the same terms in the same order with the same flags. */
/* 1 when the model has a rudder term: vmm.model_t's term layout (exponents) cannot carry it. */
static int model_has_rudder(const vmm_model *m)
{
    size_t k;
    for (k = 0; k < m->nX && k < VMM_MAX_TERMS; k++)
        if (vmm_monomial_is_rudder(&m->tX[k].e)) return 1;
    for (k = 0; k < m->nYN && k < VMM_MAX_TERMS; k++)
        if (vmm_monomial_is_rudder(&m->tYN[k].e)) return 1;
    return 0;
}

static int same_terms(const vmm_model *a, const vmm_model *b)
{
    size_t k;
    if (a->kind != b->kind || a->nX != b->nX || a->nYN != b->nYN) return 0;
    for (k = 0; k < a->nX; k++)
        if (memcmp(&a->tX[k].e, &b->tX[k].e, sizeof a->tX[k].e) || a->flagX[k] != b->flagX[k]) return 0;
    for (k = 0; k < a->nYN; k++)
        if (memcmp(&a->tYN[k].e, &b->tYN[k].e, sizeof a->tYN[k].e) || a->flagY[k] != b->flagY[k] ||
            a->flagN[k] != b->flagN[k])
            return 0;
    return 1;
}

/* (Re)starts the kinematic estimator (and with kin_split its half-rate pair) with kin_opt, or
   kin_opt_gyro (gyro 1); sigma_r the bridge's when that is > 0 (the same gyro as the EKF's row). */
static vmm_status kin_start(adapt_state *a, const vmm_bridge_options *opt, int gyro)
{
    vmm_kinfilt_opts ko = gyro ? opt->kin_opt_gyro : opt->kin_opt;
    vmm_status st;
    if (opt->sigma_r > 0) ko.sigma_r = (vmm_real)opt->sigma_r;
    a->kin_gyro = gyro;
    st = vmm_kinfilt_init(&a->kf, &ko);
    if (st == VMM_OK && opt->kin_split) st = vmm_kinsplit_init(&a->ks, &ko);
    return st;
}
/* The adaptation's state from the prior (opt->prior or the system's model). 0, or -1 with err. */
static int adapt_new(vmm_bridge *b, const vmm_bridge_options *opt, vmm_err *err)
{
    const vmm_model *prior = opt->prior ? opt->prior : &b->sys.model;
    vmm_system *psys;
    vmm_status st;
    if (!same_terms(prior, &b->sys.model))
        return vmm_err_set(err, "option --prior: the prior model has other terms (kind, terms, fixed or "
                                "tied ones) than the filter's model (--params)");
    if (model_has_rudder(&b->sys.model))
        return vmm_err_set(err, "option --adapt: the model has a rudder term (Xrudder, Yrudder, Nrudder), "
                                "which vmm.model_t cannot carry (its term layout is monomial exponents)");
    b->as = calloc(1, sizeof *b->as);
    psys = malloc(sizeof *psys);
    if (!b->as || !psys) {
        free(psys);
        return vmm_err_set(err, "bridge: out of memory");
    }
    st = vmm_system_init(psys, &b->sys.ship, prior, b->sys.thrust_source);
    if (st == VMM_OK) st = vmm_adapt_init(&b->as->ad, psys, &opt->adapt_opt);
    if (st == VMM_OK && opt->adapt_source == VMM_BRIDGE_ADAPT_KINEMATIC) st = kin_start(b->as, opt, 0);
    free(psys);
    if (st != VMM_OK)
        return vmm_err_set(err, "option --adapt: the adaptation cannot start from the prior model (%s)",
                           vmm_status_str(st));
    b->as->prior_in_use = 1;
    b->opt.prior = NULL; /* copied into the estimate */
    return 0;
}

vmm_bridge *vmm_bridge_new(const vmm_system *sys, const vmm_bridge_options *opt, vmm_bridge_emit_fn emit,
                           void *user, vmm_err *err)
{
    vmm_bridge *b;
    if (!sys || !opt || !emit) {
        vmm_err_set(err, "bridge: missing system, options or output");
        return NULL;
    }
    if (vmm_bridge_options_check(opt, err)) return NULL;
    b = calloc(1, sizeof *b);
    if (!b) {
        vmm_err_set(err, "bridge: out of memory");
        return NULL;
    }
    b->sys = *sys;
    b->opt = *opt;
    b->emit = emit;
    b->user = user;
    b->max_jump_us = (int64_t)(opt->max_jump * 1e6);
    {
        int k;
        for (k = 0; k < VMM_BRIDGE_NFIELD; k++) b->limit[k] = vmm_run_limit(field_name[k]);
        b->limit[VMM_BRIDGE_FIELD_THRUST] = (double)sys->ship.m * GRAVITY;
        b->limit[VMM_BRIDGE_FIELD_R] = VMM_PI_D; /* half a turn a second: no ship */
    }
    if (opt->adapt && adapt_new(b, opt, err)) {
        free(b->as);
        free(b);
        return NULL;
    }
    if (opt->pred_async && opt->pred_every > 0) {
        if (pthread_mutex_init(&b->mu, NULL)) {
            free(b->as);
            free(b);
            vmm_err_set(err, "bridge: cannot create the prediction worker's mutex");
            return NULL;
        }
        if (pthread_cond_init(&b->cv_req, NULL) || pthread_cond_init(&b->cv_idle, NULL) ||
            pthread_create(&b->worker, NULL, worker_main, b)) {
            /* the conditions are plain memory until used: nothing else to undo */
            pthread_mutex_destroy(&b->mu);
            free(b->as);
            free(b);
            vmm_err_set(err, "bridge: cannot start the prediction worker thread");
            return NULL;
        }
        b->worker_on = 1;
    }
    return b;
}

void vmm_bridge_free(vmm_bridge *b)
{
    if (!b) return;
    if (b->worker_on) {
        pthread_mutex_lock(&b->mu);
        b->quit = 1;
        pthread_cond_signal(&b->cv_req);
        pthread_mutex_unlock(&b->mu);
        pthread_join(b->worker, NULL);
        pthread_cond_destroy(&b->cv_req);
        pthread_cond_destroy(&b->cv_idle);
        pthread_mutex_destroy(&b->mu);
    }
    free(b->as);
    free(b);
}

const vmm_bridge_counts *vmm_bridge_counts_get(const vmm_bridge *b)
{
    return &b->n;
}

void vmm_bridge_print_summary(FILE *f, const vmm_bridge *b)
{
    const vmm_bridge_counts *n = &b->n;
    fprintf(f,
            "received %lu\nundecodable %lu\ndropped %lu\nmasked %lu\naccepted %lu\n"
            "rejected %lu\npredict_only %lu\ngaps %lu\nreinit %lu\nerrors %lu\n"
            "states %lu\npredictions %lu\npublish_failed %lu\ntime_rejected %lu\nrebased %lu\n"
            "pred_dropped %lu\nyaw_rate %lu\n",
            n->received, n->undecodable, n->dropped, n->masked, n->accepted, n->rejected, n->predict_only,
            n->gaps, n->reinit, n->errors, n->states, n->predictions, n->publish_failed, n->time_rejected,
            n->rebased, n->pred_dropped, n->yaw_rate);
    {
        int k, any = 0;
        for (k = 0; k < VMM_BRIDGE_NFIELD; k++)
            fprintf(f, "implausible_%s %lu\n", field_name[k], n->implausible[k]);
        for (k = 0; k < VMM_BRIDGE_NFIELD; k++) {
            if (!n->implausible[k]) continue;
            fprintf(stderr, "%s %s %lu", any ? "," : "bridge: implausible values masked:", field_name[k],
                    n->implausible[k]);
            any = 1;
        }
        if (any) fprintf(stderr, " (of %lu messages)\n", n->received);
    }
    if (!n->received) fprintf(stderr, "bridge: no message received on channel '%s'\n", b->opt.ch_meas);
    if (b->as)
        fprintf(f,
                "adapt_pushed %lu\nadapt_used %lu\nadapt_gated %lu\ntests %lu\nswitches %lu\n"
                "tests_void %lu\nmodels %lu\n",
                n->adapt_pushed, n->adapt_used, n->adapt_gated, n->tests, n->switches, n->tests_void,
                n->models);
}

/* ---- output ---- */
static void emit(vmm_bridge *b, const char *ch, const unsigned char *buf, size_t len)
{
    if (b->emit(b->user, ch, buf, len)) b->n.publish_failed++;
}

static void request_prediction(vmm_bridge *b);

static int32_t clamp32(unsigned long v)
{
    return v > 2147483647UL ? 2147483647 : (int32_t)v;
}

static void publish_state(vmm_bridge *b, const sample *s, int32_t status, int updated)
{
    vmm_lcm_filtered_state m;
    unsigned char buf[VMM_LCM_FILTERED_STATE_SIZE];
    size_t len;
    int i;
    memset(&m, 0, sizeof m);
    m.utime = s->utime;
    for (i = 0; i < 6; i++) m.x[i] = b->ekf.x[i];
    for (i = 0; i < 36; i++) m.P[i] = b->ekf.P[i];
    if (updated) {
        for (i = 0; i < 3; i++) m.innovation[i] = b->ekf.innov[i];
        m.nis = b->ekf.nis;
    }
    m.delta = s->c.delta;
    m.thrust = s->c.thrust;
    m.rev = s->c.rev;
    if (b->reinit_pending) {
        status |= VMM_LCM_STATUS_INIT;
        b->reinit_pending = 0;
    }
    if (s->masked) status |= VMM_LCM_STATUS_MASKED;
    m.status = status;
    m.n_accepted = clamp32(b->n.accepted);
    m.n_rejected = clamp32(b->n.rejected + b->n.errors + b->n.predict_only);
    m.n_dropped = clamp32(b->n.dropped);
    m.n_reinit = clamp32(b->n.reinit);
    if (vmm_lcm_filtered_state_encode(buf, sizeof buf, &len, &m) != VMM_OK) {
        b->n.publish_failed++;
        return;
    }
    emit(b, b->opt.ch_state, buf, len);
    b->n.states++;
    if (b->opt.pred_every > 0 && ++b->since_pred >= (unsigned long)b->opt.pred_every) {
        b->since_pred = 0;
        request_prediction(b);
    }
    if (b->worker_on) vmm_bridge_poll(b);
}

/* ---- prediction ---- */
/* The prediction of r (o's horizon, points and RK4 step) into *p. */
static void predict_from(const vmm_system *sys, const vmm_bridge_options *o, const pred_req *r,
                         vmm_lcm_prediction *p)
{
    vmm_real x[VMM_NX];
    int npts, nsub, i, j;
    vmm_real hh;
    memset(p, 0, sizeof *p);
    npts = (int)floor(o->horizon / o->pred_step + 0.5) + 1;
    if (npts > VMM_LCM_PRED_MAX) npts = VMM_LCM_PRED_MAX;
    nsub = (int)floor(o->pred_step / o->pred_h + 0.5);
    if (nsub < 1) nsub = 1;
    hh = (vmm_real)(o->pred_step / nsub);
    p->utime = r->utime;
    p->horizon = o->horizon;
    p->step = o->pred_step;
    for (i = 0; i < VMM_NX; i++) x[i] = r->x[i];
    for (i = 0; i < npts; i++) {
        if (i > 0) {
            for (j = 0; j < nsub; j++)
                if (vmm_rk4_step(x, vmm_system_f, sys, x, &r->c, hh) != VMM_OK) break;
            if (j < nsub) {
                p->status = 1;
                break;
            }
        }
        p->x0[i] = x[VMM_X0];
        p->y0[i] = x[VMM_Y0];
        p->psi[i] = x[VMM_PSI];
        p->n = i + 1;
    }
}

static void current_req(const vmm_bridge *b, pred_req *r)
{
    int i;
    r->utime = b->last_utime;
    for (i = 0; i < VMM_NX; i++) r->x[i] = b->ekf.x[i];
    r->c = b->c_last;
}

int vmm_bridge_predict(vmm_bridge *b, vmm_lcm_prediction *p)
{
    pred_req r;
    if (!b->running) return -1;
    current_req(b, &r);
    predict_from(&b->sys, &b->opt, &r, p);
    return 0;
}

/* The worker: takes the newest request, computes and encodes its prediction outside the lock,
 * leaves it in the result slot (replacing one not yet published: counted). */
static void *worker_main(void *arg)
{
    vmm_bridge *b = arg;
#ifdef __linux__
    /* a lower priority for this thread only (Linux: nice is per thread, +10 here): the
       measurement path comes first when the two want the same core; a starved worker only
       drops more requests */
    (void)setpriority(PRIO_PROCESS, (id_t)syscall(SYS_gettid), 10);
#endif
    pthread_mutex_lock(&b->mu);
    for (;;) {
        pred_req r;
        size_t len = 0;
        int ok;
        while (!b->req_pending && !b->quit) pthread_cond_wait(&b->cv_req, &b->mu);
        if (b->quit) break;
        r = b->req;
        if (b->as) b->as->wsys = b->as->req_sys; /* the filter's model may switch meanwhile */
        b->req_pending = 0;
        b->busy = 1;
        pthread_mutex_unlock(&b->mu);
        predict_from(b->as ? &b->as->wsys : &b->sys, &b->opt, &r, &b->wpred);
        ok = vmm_lcm_prediction_encode(b->wbuf, sizeof b->wbuf, &len, &b->wpred) == VMM_OK;
        pthread_mutex_lock(&b->mu);
        if (b->res_ready) b->res_superseded++;
        memcpy(b->rbuf, b->wbuf, len);
        b->res_len = len;
        b->res_ok = ok;
        b->res_ready = 1;
        b->busy = 0;
        pthread_cond_broadcast(&b->cv_idle);
    }
    pthread_mutex_unlock(&b->mu);
    return NULL;
}

/* A prediction of the current state is due: computed here (inline), or handed to the worker,
 * replacing a request it has not taken yet (counted in pred_dropped). */
static void request_prediction(vmm_bridge *b)
{
    size_t len;
    if (!b->worker_on) {
        if (vmm_bridge_predict(b, &b->pred) == 0 &&
            vmm_lcm_prediction_encode(b->pbuf, sizeof b->pbuf, &len, &b->pred) == VMM_OK) {
            emit(b, b->opt.ch_pred, b->pbuf, len);
            b->n.predictions++;
        } else {
            b->n.publish_failed++;
        }
        return;
    }
    pthread_mutex_lock(&b->mu);
    if (b->req_pending) b->n.pred_dropped++;
    current_req(b, &b->req);
    if (b->as) b->as->req_sys = b->sys;
    b->req_pending = 1;
    pthread_cond_signal(&b->cv_req);
    pthread_mutex_unlock(&b->mu);
}

void vmm_bridge_poll(vmm_bridge *b)
{
    int got = 0, ok = 0;
    size_t len = 0;
    if (!b->worker_on) return;
    pthread_mutex_lock(&b->mu);
    if (b->res_ready) {
        memcpy(b->pbuf, b->rbuf, b->res_len);
        len = b->res_len;
        ok = b->res_ok;
        b->res_ready = 0;
        got = 1;
    }
    b->n.pred_dropped += b->res_superseded;
    b->res_superseded = 0;
    pthread_mutex_unlock(&b->mu);
    if (!got) return;
    if (ok) {
        emit(b, b->opt.ch_pred, b->pbuf, len);
        b->n.predictions++;
    } else {
        b->n.publish_failed++;
    }
}

void vmm_bridge_flush(vmm_bridge *b)
{
    if (!b->worker_on) return;
    pthread_mutex_lock(&b->mu);
    while (b->req_pending || b->busy) pthread_cond_wait(&b->cv_idle, &b->mu);
    pthread_mutex_unlock(&b->mu);
    vmm_bridge_poll(b);
}

/* ---- filter ---- */
/* The median step of the buffered samples [s] (as vmm_filter_run's median over a run). */
static double median_step(const vmm_bridge *b)
{
    double d[VMM_BRIDGE_INIT_MAX];
    int i, m = b->nbuf - 1;
    for (i = 0; i < m; i++) d[i] = (double)(b->buf[i + 1].utime - b->buf[i].utime) / 1e6;
    qsort(d, (size_t)m, sizeof d[0], vmm_cmp_double);
    return m % 2 ? d[m / 2] : 0.5 * (d[m / 2 - 1] + d[m / 2]);
}

/* What one filter step did. */
enum { STEP_ERROR, STEP_PREDICT_ONLY, STEP_UPDATED, STEP_REJECTED };

/* One step of ekf (model sys) to sample s from the previous message (dt > 0 [s], its controls
 * c_prev, the nominal step h): the prediction, in sub-steps of at most h over a gap, then the
 * update. A failed prediction or update leaves *ekf as it was. *out: STEP_*; returns the
 * status bits. No counting (the bridge's filter and the adaptation's shadow filter share it). */
static int32_t filter_step(vmm_ekf *ekf, const vmm_system *sys, const vmm_controls *c_prev, const sample *s,
                           double dt, double h, double gap_factor, int *out)
{
    int32_t status = 0;
    int nsub = 1, k;
    vmm_status st;
    vmm_ekf save = *ekf;
    if (dt > gap_factor * h) {
        nsub = (int)ceil(dt / h);
        status |= VMM_LCM_STATUS_GAP;
    }
    for (k = 0; k < nsub; k++) {
        st = vmm_ekf_predict(ekf, vmm_system_f, sys, c_prev, (vmm_real)(dt / nsub), NULL);
        if (st != VMM_OK) {
            *ekf = save;
            *out = STEP_ERROR;
            return status | VMM_LCM_STATUS_ERROR;
        }
    }
    if (s->mask == 0) {
        *out = STEP_PREDICT_ONLY;
        return status | VMM_LCM_STATUS_PREDICT_ONLY;
    }
    st = vmm_ekf_update(ekf, s->z, s->mask);
    if (st == VMM_OK) {
        *out = STEP_UPDATED;
        return status | VMM_LCM_STATUS_UPDATED;
    }
    if (st == VMM_EREJECTED) {
        *out = STEP_REJECTED;
        return status | VMM_LCM_STATUS_PREDICT_ONLY;
    }
    *ekf = save;
    *out = STEP_ERROR;
    return status | VMM_LCM_STATUS_ERROR;
}

/* The bridge's filter step to sample s (dt > 0 [s]), counted; returns the status bits.
 * *updated: the innovation and NIS describe this message (applied or rejected by the gate). */
static int32_t step(vmm_bridge *b, const sample *s, double dt, int *updated)
{
    int out;
    int32_t status = filter_step(&b->ekf, &b->sys, &b->c_last, s, dt, b->h, b->opt.gap_factor, &out);
    *updated = out == STEP_UPDATED || out == STEP_REJECTED;
    if (status & VMM_LCM_STATUS_GAP) b->n.gaps++;
    switch (out) {
    case STEP_ERROR: b->n.errors++; break;
    case STEP_PREDICT_ONLY: b->n.predict_only++; break;
    case STEP_UPDATED:
        b->n.accepted++;
        b->last_update_utime = s->utime;
        break;
    default: b->n.rejected++; break;
    }
    return status;
}

/* ---- online adaptation ---- */
static double clip_nis(const vmm_bridge *b, vmm_real nis)
{
    double v = (double)nis;
    return v < b->opt.nis_clip ? v : b->opt.nis_clip; /* NaN: the clip */
}

static void fill_coefs(double *dst, const vmm_real *src, size_t n)
{
    size_t k;
    for (k = 0; k < VMM_LCM_MODEL_TERMS; k++) dst[k] = k < n ? (double)src[k] : 0.0;
}

int vmm_bridge_models(const vmm_bridge *b, vmm_model *in_use, vmm_model *estimate)
{
    if (!b || !b->as) return VMM_EINVAL;
    if (in_use) *in_use = b->sys.model;
    if (estimate && vmm_adapt_model(estimate, &b->as->ad) != VMM_OK) *estimate = b->sys.model;
    return 0;
}

int vmm_bridge_model_msg(const vmm_bridge *b, vmm_lcm_model *m, int32_t extra_status)
{
    const adapt_state *a;
    const vmm_model *u;
    vmm_model est;
    size_t k;
    if (!b || !m || !b->as) return VMM_EINVAL;
    u = &b->sys.model;
    if (model_has_rudder(u)) return VMM_EFORMAT; /* the rudder term cannot travel (refused at --adapt) */
    a = b->as;
    if (vmm_bridge_models(b, NULL, &est)) return VMM_EINVAL;
    memset(m, 0, sizeof *m);
    m->utime = b->last_utime;
    m->kind = (int32_t)u->kind;
    m->nX = (int32_t)u->nX;
    m->nYN = (int32_t)u->nYN;
    for (k = 0; k < u->nX; k++) {
        const vmm_monomial *e = &u->tX[k].e;
        m->eX[5 * k] = (int8_t)e->u;
        m->eX[5 * k + 1] = (int8_t)e->v;
        m->eX[5 * k + 2] = (int8_t)e->r;
        m->eX[5 * k + 3] = (int8_t)e->delta;
        m->eX[5 * k + 4] = (int8_t)e->thrust;
        m->flagX[k] = (int8_t)u->flagX[k];
    }
    for (k = 0; k < u->nYN; k++) {
        const vmm_monomial *e = &u->tYN[k].e;
        m->eYN[5 * k] = (int8_t)e->u;
        m->eYN[5 * k + 1] = (int8_t)e->v;
        m->eYN[5 * k + 2] = (int8_t)e->r;
        m->eYN[5 * k + 3] = (int8_t)e->delta;
        m->eYN[5 * k + 4] = (int8_t)e->thrust;
        m->flagY[k] = (int8_t)u->flagY[k];
        m->flagN[k] = (int8_t)u->flagN[k];
    }
    fill_coefs(m->X, u->X, u->nX);
    fill_coefs(m->Y, u->Y, u->nYN);
    fill_coefs(m->N, u->N, u->nYN);
    fill_coefs(m->seX, u->seX, u->nX);
    fill_coefs(m->seY, u->seY, u->nYN);
    fill_coefs(m->seN, u->seN, u->nYN);
    fill_coefs(m->estX, est.X, u->nX);
    fill_coefs(m->estY, est.Y, u->nYN);
    fill_coefs(m->estN, est.N, u->nYN);
    fill_coefs(m->se_estX, est.seX, u->nX);
    fill_coefs(m->se_estY, est.seY, u->nYN);
    fill_coefs(m->se_estN, est.seN, u->nYN);
    m->status = extra_status;
    if (a->refused) m->status |= VMM_LCM_MODEL_REFUSED;
    if (a->testing) m->status |= VMM_LCM_MODEL_TESTING;
    if (a->prior_in_use) m->status |= VMM_LCM_MODEL_PRIOR;
    m->n_updates = clamp32(a->ad.n_used);
    m->n_tests = clamp32(b->n.tests);
    m->n_switches = clamp32(b->n.switches);
    m->window = b->opt.adapt_window;
    m->nis_model = a->nis_model;
    m->nis_candidate = a->nis_cand;
    m->pos_model = a->pos_model;
    m->pos_candidate = a->pos_cand;
    m->forgetting = (double)b->opt.adapt_opt.T_forget;
    return 0;
}

static int publish_model(vmm_bridge *b, int32_t extra_status)
{
    vmm_lcm_model m;
    size_t len;
    if (vmm_bridge_model_msg(b, &m, extra_status) ||
        vmm_lcm_model_encode(b->as->mbuf, sizeof b->as->mbuf, &len, &m) != VMM_OK) {
        b->n.publish_failed++;
        return -1;
    }
    emit(b, b->opt.ch_model, b->as->mbuf, len);
    b->n.models++;
    b->as->since_model = 0;
    return 0;
}

int vmm_bridge_model_final(vmm_bridge *b)
{
    unsigned long failed;
    if (!b || !b->as) return -1;
    failed = b->n.publish_failed;
    if (publish_model(b, VMM_LCM_MODEL_FINAL)) return -1;
    return b->n.publish_failed == failed ? 0 : -1;
}

int vmm_bridge_write_params(const vmm_bridge *b, const vmm_provenance *prov, const char *path, vmm_err *err)
{
    if (!b || !path) return vmm_err_set(err, "bridge: no model to write");
    return vmm_params_write_prov(&b->sys.model, prov, path, err);
}

/* A running test is abandoned (re-initialisation). */
static void adapt_abandon(vmm_bridge *b)
{
    if (b->as && b->as->testing) {
        b->as->testing = 0;
        b->n.tests_void++;
    }
}

/* The shadow filter's step over the same message as the bridge's (before c_last moves on), and
 * the test's NIS pair. */
static void adapt_ol_reset(vmm_bridge *b)
{
    adapt_state *a = b->as;
    int i;
    for (i = 0; i < VMM_NX; i++) a->olx[0][i] = a->olx[1][i] = b->ekf.x[i];
    a->ol_t = 0.0;
}

/* The open-loop predictions of both models over the message (dt [s], the previous message's
 * controls, RK4 in steps of at most h), their position errors against its measurement, and a
 * reset to the filter's state every adapt_horizon seconds or after a failed step. */
static void adapt_ol_step(vmm_bridge *b, const sample *s, double dt)
{
    adapt_state *a = b->as;
    const vmm_system *sy[2];
    int m, k, nsub = (int)ceil(dt / b->h), ok = 1;
    vmm_real hh;
    if (nsub < 1) nsub = 1;
    hh = (vmm_real)(dt / nsub);
    sy[0] = &b->sys;
    sy[1] = &a->csys;
    for (m = 0; m < 2 && ok; m++)
        for (k = 0; k < nsub && ok; k++)
            if (vmm_rk4_step(a->olx[m], vmm_system_f, sy[m], a->olx[m], &b->c_last, hh) != VMM_OK) ok = 0;
    a->ol_t += dt;
    if (ok && (s->mask & VMM_EKF_MEAS_X0) && (s->mask & VMM_EKF_MEAS_Y0)) {
        for (m = 0; m < 2; m++) {
            double ex = (double)a->olx[m][VMM_X0] - (double)s->z[0],
                   ey = (double)a->olx[m][VMM_Y0] - (double)s->z[1];
            a->ol_sum[m] += ex * ex + ey * ey;
        }
        a->ol_n++;
    }
    if (!ok || a->ol_t >= b->opt.adapt_horizon) adapt_ol_reset(b);
}

static void adapt_shadow_step(vmm_bridge *b, const sample *s, double dt, int updated)
{
    adapt_state *a = b->as;
    int out;
    if (!a->testing) return;
    (void)filter_step(&a->cekf, &a->csys, &b->c_last, s, dt, b->h, b->opt.gap_factor, &out);
    a->tn++;
    if (updated && (out == STEP_UPDATED || out == STEP_REJECTED) && a->cekf.mask == b->ekf.mask) {
        a->sum_model += clip_nis(b, b->ekf.nis);
        a->sum_cand += clip_nis(b, a->cekf.nis);
        a->tpairs++;
    }
    if (b->opt.adapt_horizon > 0) adapt_ol_step(b, s, dt);
}

/* The end of a test window: the decision, and the switch when the candidate passes. 1 when the
 * filter switched. */
static int adapt_decide(vmm_bridge *b)
{
    adapt_state *a = b->as;
    int i;
    a->testing = 0;
    if (2 * a->tpairs < a->tn) {
        b->n.tests_void++;
        return 0;
    }
    b->n.tests++;
    a->nis_model = a->sum_model / a->tpairs;
    a->nis_cand = a->sum_cand / a->tpairs;
    a->pos_model = a->ol_n ? sqrt(a->ol_sum[0] / (double)a->ol_n) : 0.0;
    a->pos_cand = a->ol_n ? sqrt(a->ol_sum[1] / (double)a->ol_n) : 0.0;
    if (!(a->nis_cand <= (1.0 + b->opt.adapt_margin) * a->nis_model) ||
        !(a->pos_cand <= (1.0 + b->opt.adapt_margin) * a->pos_model)) {
        a->refused = 1;
        return 0;
    }
    a->refused = 0;
    a->prior_in_use = 0;
    b->sys = a->csys;
    for (i = 0; i < VMM_NX; i++) b->ekf.x[i] = a->cekf.x[i];
    memcpy(b->ekf.P, a->cekf.P, sizeof b->ekf.P);
    b->n.switches++;
    return 1;
}

/* A new test: the estimate of the moment as the candidate, the shadow filter from the filter. */
static void adapt_start_test(vmm_bridge *b)
{
    adapt_state *a = b->as;
    vmm_ship ship;
    a->used_at_cand = a->ad.n_used;
    a->have_cand = 1;
    ship = b->sys.ship;
    if (vmm_adapt_model(&a->cand, &a->ad) != VMM_OK ||
        vmm_system_init(&a->csys, &ship, &a->cand, b->sys.thrust_source) != VMM_OK) {
        b->n.tests_void++;
        return;
    }
    a->cekf = b->ekf;
    a->tn = a->tpairs = 0;
    a->sum_model = a->sum_cand = 0.0;
    a->ol_sum[0] = a->ol_sum[1] = 0.0;
    a->ol_n = 0;
    adapt_ol_reset(b);
    a->testing = 1;
}

/* 1 when an update's NIS marks an outlier (or the filter's recovery from one): above
 * outlier_ratio times the running mean of the clipped NIS (an exponential mean over about 50
 * updates; the outliers themselves do not enter it). Updates the mean. */
static int adapt_outlier(vmm_bridge *b, vmm_real nis)
{
    adapt_state *a = b->as;
    double v = clip_nis(b, nis);
    if (!(nis == nis)) return 1;
    if (a->nis_ref_n < 50) { /* the plain mean of the first 50, then exponential */
        a->nis_ref = (a->nis_ref * a->nis_ref_n + v) / (a->nis_ref_n + 1);
        a->nis_ref_n++;
        return 0;
    }
    if ((double)nis > b->opt.outlier_ratio * a->nis_ref) return 1;
    a->nis_ref += (v - a->nis_ref) / 50.0;
    return 0;
}

/* After the bridge's step to s and its published state: the state pushed to the estimate (see
 * vmm/host/bridge.h for which), the test advanced (allow_test), the model published when due. */
static void adapt_after(vmm_bridge *b, const sample *s, int32_t status, int allow_test)
{
    adapt_state *a = b->as;
    int switched = 0;
    int64_t d;
    if (b->opt.adapt_source == VMM_BRIDGE_ADAPT_KINEMATIC) {
        /* every processed message's measurement: the estimator gates, predicts over missing
           components and restarts over gaps itself */
        vmm_real z[VMM_KINFILT_NZ];
        int i;
        if (!a->have_t0 || vmm_utime_diff(&d, s->utime, a->t0) || d < 0) {
            a->t0 = s->utime;
            a->have_t0 = 1;
            d = 0;
        }
        for (i = 0; i < 3; i++) z[i] = (s->mask >> i) & 1u ? s->z[i] : (vmm_real)NAN;
        z[VMM_KINFILT_Z_R] = (s->mask & VMM_EKF_MEAS_R) ? s->z[VMM_EKF_Z_R] : (vmm_real)NAN;
        /* the first yaw rate: the estimator restarts with the settings for a gyro (checked) */
        if (!a->kin_gyro && (s->mask & VMM_EKF_MEAS_R)) (void)kin_start(a, &b->opt, 1);
        if (b->opt.kin_split)
            (void)vmm_kinsplit_adapt_push(&a->ad, &a->kf, &a->ks, (vmm_real)((double)d / 1e6), z, &s->c);
        else (void)vmm_kinfilt_adapt_push(&a->ad, &a->kf, (vmm_real)((double)d / 1e6), z, &s->c);
        b->n.adapt_pushed++;
    } else if ((status & VMM_LCM_STATUS_UPDATED) && adapt_outlier(b, b->ekf.nis)) {
        a->hold = b->opt.outlier_hold;
    } else if (a->hold > 0) {
        a->hold--;
    } else if (status & VMM_LCM_STATUS_UPDATED) {
        if (!a->have_t0 || vmm_utime_diff(&d, s->utime, a->t0) || d < 0) {
            a->t0 = s->utime;
            a->have_t0 = 1;
            d = 0;
        }
        (void)vmm_adapt_push(&a->ad, (vmm_real)((double)d / 1e6), b->ekf.x, &s->c);
        b->n.adapt_pushed++;
    }
    b->n.adapt_used = a->ad.n_used;
    b->n.adapt_gated = a->ad.n_gated;
    if (allow_test) {
        if (a->testing && a->tn >= b->opt.adapt_window) switched = adapt_decide(b);
        if (!a->testing && b->n.adapt_pushed >= (unsigned long)b->opt.adapt_window && a->ad.n_used > 0 &&
            (!a->have_cand || a->ad.n_used > a->used_at_cand))
            adapt_start_test(b);
    }
    if (switched || ++a->since_model >= (unsigned long)b->opt.model_every)
        (void)publish_model(b, switched ? VMM_LCM_MODEL_SWITCHED : 0);
}

/* Initialises from the buffer exactly as vmm_filter_run does at sample 0 (the same functions,
 * the same settings), then filters and publishes the buffered samples. */
static int start(vmm_bridge *b)
{
    const vmm_filter_settings *fs = &b->opt.filter;
    double t[VMM_BRIDGE_INIT_MAX], z[3 * VMM_BRIDGE_INIT_MAX];
    vmm_err err;
    int k, i, published = 0, updated;
    for (k = 0; k < b->nbuf; k++) {
        t[k] = (double)b->buf[k].utime / 1e6;
        for (i = 0; i < 3; i++) z[3 * k + i] = (b->buf[k].mask >> i) & 1u ? (double)b->buf[k].z[i] : NAN;
    }
    b->h = fs->h > 0 ? fs->h : median_step(b);
    if (vmm_filter_start(&b->ekf, t, z, (size_t)b->nbuf, fs, b->h, &err)) {
        b->n.errors++;
        b->nbuf = b->nfull = 0;
        return 0;
    }
    b->ekf.R_r = (vmm_real)(b->opt.sigma_r * b->opt.sigma_r); /* the gyro's row (mask bit R) */
    b->running = 1;
    b->reinit_pending = 1;
    for (k = 0; k < b->nbuf; k++) {
        const sample *s = &b->buf[k];
        int32_t status;
        if (k == 0) {
            vmm_status st;
            updated = 0;
            status = 0;
            if (s->mask) {
                st = vmm_ekf_update(&b->ekf, s->z, s->mask);
                if (st == VMM_OK) {
                    b->n.accepted++;
                    b->last_update_utime = s->utime;
                    updated = 1;
                    status = VMM_LCM_STATUS_UPDATED;
                } else if (st == VMM_EREJECTED) {
                    b->n.rejected++;
                    updated = 1;
                    status = VMM_LCM_STATUS_PREDICT_ONLY;
                } else {
                    b->n.errors++;
                    status = VMM_LCM_STATUS_ERROR;
                }
            } else {
                b->n.predict_only++;
                status = VMM_LCM_STATUS_PREDICT_ONLY;
            }
            b->last_update_utime = s->utime;
        } else {
            status = step(b, s, (double)(s->utime - b->buf[k - 1].utime) / 1e6, &updated);
        }
        b->c_last = s->c;
        b->last_utime = s->utime;
        publish_state(b, s, status, updated);
        if (b->as) adapt_after(b, s, status, 0);
        published++;
    }
    b->nbuf = b->nfull = 0;
    return published;
}

static void restart(vmm_bridge *b, const sample *s, const char *why, double gap)
{
    b->n.reinit++;
    if (b->opt.verbose)
        fprintf(stderr, "bridge: %s of %.6g s before utime %lld (max gap %g s): re-initialising\n", why, gap,
                (long long)s->utime, b->opt.max_gap);
    b->running = 0;
    b->nbuf = b->nfull = 0;
    adapt_abandon(b);
}

int vmm_utime_diff(int64_t *d, int64_t a, int64_t b)
{
    if (b > 0 && a < INT64_MIN + b) {
        *d = INT64_MIN;
        return -1;
    }
    if (b < 0 && a > INT64_MAX + b) {
        *d = INT64_MAX;
        return -1;
    }
    *d = a - b;
    return 0;
}

/* s is an implausible jump from the last utime: rejected, unless it is the jump_confirm-th
 * consecutive one on the same new time base. 1: re-initialised on s's time base (s is then
 * processed as a first message), 0: rejected. */
static int time_jump(vmm_bridge *b, const sample *s, int64_t d)
{
    int64_t e;
    if (b->njump > 0 && !vmm_utime_diff(&e, s->utime, b->jump_utime) && e > 0 && e <= b->max_jump_us)
        b->njump++;
    else b->njump = 1;
    b->jump_utime = s->utime;
    if (b->njump < b->opt.jump_confirm) {
        b->n.time_rejected++;
        return 0;
    }
    b->n.rebased++;
    if (b->opt.verbose)
        fprintf(stderr,
                "bridge: utime %lld: %d consecutive messages %s %.6g s from the last "
                "utime %lld (max jump %g s): re-initialising on the new time base\n",
                (long long)s->utime, b->njump, d > 0 ? "jumped" : "went back", fabs((double)d / 1e6),
                (long long)b->last_utime, b->opt.max_jump);
    b->running = 0;
    b->nbuf = b->nfull = 0;
    b->have_last = 0;
    b->njump = 0;
    adapt_abandon(b);
    if (b->as) b->as->have_t0 = 0; /* the pushed states' times on the new base */
    return 1;
}

static int process(vmm_bridge *b, const sample *s)
{
    double dt = 0.0;
    int64_t d = 0, since_us;
    int updated;
    int32_t status;
    if (b->have_last) {
        if (vmm_utime_diff(&d, s->utime, b->last_utime) || d > b->max_jump_us || d < -b->max_jump_us) {
            if (!time_jump(b, s, d)) return 0;
            d = 0;
        } else {
            b->njump = 0;
        }
    }
    if (b->have_last && d <= 0) {
        b->n.dropped++;
        return 0;
    }
    if (b->have_last) dt = (double)d / 1e6;
    b->have_last = 1;
    if (b->running) {
        int ovf = vmm_utime_diff(&since_us, s->utime, b->last_update_utime);
        double since = (double)since_us / 1e6;
        if (dt > b->opt.max_gap) restart(b, s, "gap", dt);
        else if (ovf || since > b->opt.max_gap) restart(b, s, "no update for a time", since);
    }
    if (!b->running) {
        /* buffering: a gap inside the buffer restarts it */
        if (b->nbuf > 0 && dt > b->opt.max_gap) b->nbuf = b->nfull = 0;
        if (b->nbuf == VMM_BRIDGE_INIT_MAX) b->nbuf = b->nfull = 0; /* too few valid samples */
        b->buf[b->nbuf++] = *s;
        if ((s->mask & VMM_EKF_MEAS_ALL) == VMM_EKF_MEAS_ALL) b->nfull++;
        b->last_utime = s->utime;
        b->c_last = s->c;
        if (b->nfull >= b->opt.filter.n_init) return start(b);
        return 0;
    }
    status = step(b, s, dt, &updated);
    if (b->as) adapt_shadow_step(b, s, dt, updated);
    b->c_last = s->c;
    b->last_utime = s->utime;
    publish_state(b, s, status, updated);
    if (b->as) adapt_after(b, s, status, 1);
    return 1;
}

/* 1 when field k (valid bit set: bit) is usable: valid, finite and within its bound. An
 * implausible value is counted, with a note (rate-limited per field in message time). */
static int field_ok(vmm_bridge *b, int k, int bit, double v, int64_t utime)
{
    int64_t d;
    if (!bit || !isfinite(v)) return 0;
    if (fabs(v) <= b->limit[k]) return 1;
    b->n.implausible[k]++;
    if (!b->opt.verbose) return 0;
    if (b->noted[k] && !vmm_utime_diff(&d, utime, b->note_utime[k]) && d >= 0 && d < NOTE_EVERY_US) {
        b->note_quiet[k]++;
        return 0;
    }
    fprintf(stderr, "bridge: utime %lld: field '%s' = %.6g %s is implausible (|%s| <= %.6g %s%s): masked",
            (long long)utime, field_name[k], v, field_unit[k], field_name[k], b->limit[k], field_unit[k],
            k == VMM_BRIDGE_FIELD_THRUST ? ", the ship's weight m g" : "");
    if (b->note_quiet[k]) fprintf(stderr, "; %lu more since the last note", b->note_quiet[k]);
    fputc('\n', stderr);
    b->noted[k] = 1;
    b->note_utime[k] = utime;
    b->note_quiet[k] = 0;
    return 0;
}

int vmm_bridge_feed_msg(vmm_bridge *b, const vmm_lcm_measurement *m)
{
    sample s;
    int v = m->valid, masked = 0;
    memset(&s, 0, sizeof s);
    b->n.received++;
    s.utime = m->utime;
    s.z[0] = (vmm_real)m->x0;
    s.z[1] = (vmm_real)m->y0;
    s.z[2] = (vmm_real)m->psi;
    if (field_ok(b, VMM_BRIDGE_FIELD_X0, v & VMM_LCM_VALID_X0, m->x0, m->utime)) s.mask |= VMM_EKF_MEAS_X0;
    else masked = 1;
    if (field_ok(b, VMM_BRIDGE_FIELD_Y0, v & VMM_LCM_VALID_Y0, m->y0, m->utime)) s.mask |= VMM_EKF_MEAS_Y0;
    else masked = 1;
    if (field_ok(b, VMM_BRIDGE_FIELD_PSI, v & VMM_LCM_VALID_PSI, m->psi, m->utime))
        s.mask |= VMM_EKF_MEAS_PSI;
    else masked = 1;
    s.z[VMM_EKF_Z_R] = (vmm_real)m->r;
    if (b->opt.sigma_r > 0 && (v & VMM_LCM_VALID_R)) {
        if (field_ok(b, VMM_BRIDGE_FIELD_R, 1, m->r, m->utime)) {
            s.mask |= VMM_EKF_MEAS_R;
            b->n.yaw_rate++;
        } else {
            masked = 1;
        }
    }
    if (field_ok(b, VMM_BRIDGE_FIELD_DELTA, v & VMM_LCM_VALID_DELTA, m->delta, m->utime))
        b->c_hold.delta = (vmm_real)m->delta;
    else masked = 1;
    if (field_ok(b, VMM_BRIDGE_FIELD_THRUST, v & VMM_LCM_VALID_THRUST, m->thrust, m->utime))
        b->c_hold.thrust = (vmm_real)m->thrust;
    else if (b->sys.thrust_source == VMM_THRUST_GIVEN) masked = 1;
    if (field_ok(b, VMM_BRIDGE_FIELD_REV, v & VMM_LCM_VALID_REV, m->rev, m->utime))
        b->c_hold.rev = (vmm_real)m->rev;
    else if (b->sys.thrust_source == VMM_THRUST_FROM_REV) masked = 1;
    s.c = b->c_hold;
    s.masked = masked;
    if (masked) b->n.masked++;
    return process(b, &s);
}

int vmm_bridge_feed(vmm_bridge *b, const unsigned char *data, size_t len)
{
    vmm_lcm_measurement m;
    if (!data || vmm_lcm_measurement_decode(&m, data, len) != VMM_OK) {
        b->n.received++;
        b->n.undecodable++;
        return 0;
    }
    return vmm_bridge_feed_msg(b, &m);
}

/* ---- LCM glue ---- */
int vmm_bridge_emit_lcm(void *user, const char *channel, const unsigned char *buf, size_t len)
{
    return lcm_publish((lcm_t *)user, channel, buf, (unsigned int)len) < 0 ? -1 : 0;
}

static void on_raw(const lcm_recv_buf_t *rbuf, const char *channel, void *user)
{
    (void)channel;
    vmm_bridge_feed((vmm_bridge *)user, (const unsigned char *)rbuf->data, rbuf->data_size);
}

int vmm_bridge_subscribe(vmm_bridge *b, lcm_t *lcm, vmm_err *err)
{
    lcm_subscription_t *sub = lcm_subscribe(lcm, b->opt.ch_meas, on_raw, b);
    if (!sub) return vmm_err_set(err, "bridge: cannot subscribe to channel '%s'", b->opt.ch_meas);
    /* LCM's default queue of 30 messages drops under a fast log replay */
    if (lcm_subscription_set_queue_capacity(sub, 1 << 20) < 0)
        return vmm_err_set(err, "bridge: cannot raise the queue capacity of '%s'", b->opt.ch_meas);
    return 0;
}

int vmm_bridge_input_url(char *out, size_t size, const char *url)
{
    const char *q;
    int n;
    if (!url) url = "";
    q = strchr(url, '?');
    if (strncmp(url, "file://", 7) != 0 || (q && strstr(q, "speed=")) ||
        (q && strstr(q, "mode=") && !strstr(q, "mode=r")))
        n = snprintf(out, size, "%s", url);
    else n = snprintf(out, size, "%s%cspeed=0", url, q ? '&' : '?');
    return n < 0 || (size_t)n >= size ? -1 : 0;
}
