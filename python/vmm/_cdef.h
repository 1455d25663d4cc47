/* The C API the Python package binds (cffi API mode: compiled against the real headers, so the
 * "...;" parts of a struct and the "..." values of a constant are taken from them; only the
 * fields named here are reachable from Python). Keep in step with include/vmm. */
typedef double vmm_real;
#define VMM_MAX_TERMS ...
#define VMM_NX ...
#define VMM_NV ...
#define VMM_NAME_MAX ...
typedef enum { VMM_OK = 0, VMM_EINVAL, VMM_ERANGE, ... } vmm_status;
const char *vmm_status_str(vmm_status st);
const char *vmm_version(void);

typedef struct { char msg[1024]; long sample; ...; } vmm_err;

typedef struct {
    vmm_real L, B, T, CB, volume, m, I_z, x_G, rho;
    int n_prop;
    vmm_real D, x_p, x_r, w_p0, tdf, lambda, speed, rudder_rate;
    int has_propeller;
    vmm_real kt[3], wake_pos[4], wake_neg[4];
    vmm_real rudder_eps, rudder_kappa, rudder_eta, rudder_gamma_p, rudder_gamma_m, rudder_l_R, rudder_a_H,
        rudder_x_H;
    ...;
} vmm_ship;
vmm_status vmm_ship_check(const vmm_ship *ship);
typedef struct { const char *field; const char *ratio; vmm_real value, lo, hi; ...; } vmm_ship_issue;
vmm_status vmm_ship_plausible(const vmm_ship *ship, vmm_ship_issue *issue);

typedef enum { VMM_LVMM, VMM_AVMM, VMM_MAVMM, ... } vmm_model_kind;
typedef enum { VMM_DOF_X, VMM_DOF_Y, VMM_DOF_N, ... } vmm_dof;
typedef struct {
    vmm_model_kind kind;
    int linear_eom, tie_rudder;
    vmm_real x_r_prime, Xudot, Yvdot, Yrdot, Nvdot, Nrdot;
    size_t nX, nYN;
    vmm_real X[...], Y[...], N[...], seX[...], seY[...], seN[...];
    unsigned char flagX[...], flagY[...], flagN[...];
    ...;
} vmm_model;
vmm_status vmm_model_init(vmm_model *model, vmm_model_kind kind, const vmm_ship *ship);
const char *vmm_model_kind_name(vmm_model_kind kind);
vmm_status vmm_model_term_name(char *buf, size_t size, const vmm_model *model, vmm_dof dof, size_t k);
vmm_status vmm_model_apply_ties(vmm_model *model);
typedef enum { VMM_XUDOT_PUBLISHED, ... } vmm_xudot_sign;
vmm_status vmm_brix(vmm_model *model, const vmm_ship *ship, vmm_xudot_sign sign);

typedef enum { VMM_THRUST_GIVEN, VMM_THRUST_FROM_REV, ... } vmm_thrust_source;
typedef struct { ...; } vmm_system;
vmm_status vmm_system_init(vmm_system *sys, const vmm_ship *ship, const vmm_model *model,
                           vmm_thrust_source thrust_source);
typedef struct { vmm_real delta, thrust, rev; ...; } vmm_controls;

/* files */
int vmm_ship_rudder_defaults(vmm_ship *ship);
int vmm_ship_rudder_problem(char *buf, size_t size, const vmm_ship *ship, const char **field);
int vmm_ship_read(vmm_ship *ship, const char *path, vmm_err *err);
int vmm_ship_write(const vmm_ship *ship, const char *path, vmm_err *err);
int vmm_params_read(vmm_model *model, const vmm_ship *ship, const char *path, vmm_err *err);
int vmm_params_write(const vmm_model *model, const char *path, vmm_err *err);
typedef struct { size_t n, ncol, cap; char **names; double *data; size_t *lines; ...; } vmm_run;
void vmm_run_init(vmm_run *run);
void vmm_run_free(vmm_run *run);
int vmm_run_read(vmm_run *run, const char *path, vmm_err *err);
int vmm_run_write(const vmm_run *run, const char *path, vmm_err *err);
int vmm_run_add_col(vmm_run *run, const char *name);
int vmm_run_append(vmm_run *run, const double *row);

/* filter */
typedef enum { VMM_P0_METHOD, VMM_P0_DATA, ... } vmm_p0_mode;
typedef struct {
    double q_u, q_v, q_r, e_pos, e_psi, h, gate;
    int rk4, forward_only, n_init;
    vmm_p0_mode p0;
    int keep_cov;
    ...;
} vmm_filter_settings;
void vmm_filter_settings_default(vmm_filter_settings *s);
int vmm_filter_settings_check(const vmm_filter_settings *s, vmm_err *err);
typedef struct {
    size_t n; double *t; vmm_real *x; vmm_real *Pdiag; vmm_real *Pup; double *acc;
    double *nis; unsigned char *status;
    unsigned long n_accepted, n_rejected, n_predict_only;
    double nis_mean, rows_mean, h;
    ...;
} vmm_filter_result;
void vmm_filter_result_init(vmm_filter_result *res);
void vmm_filter_result_free(vmm_filter_result *res);
int vmm_filter_cov(vmm_real *P, const vmm_filter_result *res, size_t k);
int vmm_filter_accelerations(vmm_filter_result *res, double span);
vmm_status vmm_system_f(const void *ctx, vmm_real *xdot, vmm_real *dfdx, const vmm_real *x,
                        const vmm_controls *c);
int vmm_py_filter_run(vmm_filter_result *res, const double *t, const double *z,
                      const vmm_controls *c, size_t n, const vmm_system *sys,
                      const vmm_filter_settings *s, vmm_err *err);

/* identify */
typedef struct {
    size_t p, n; vmm_real b[...], se[...], cov[...]; vmm_real sigma2, ssr, yty, cond; ...;
} vmm_lsq_result;
typedef struct {
    vmm_model_kind kind, filter_kind; int passes; const vmm_model *initial;
    vmm_xudot_sign xudot_sign; vmm_thrust_source thrust_source;
    vmm_filter_settings first, later;
    double rank_tol, trim, acc_span;
    int progress, drop_collinear, output_error, oem_max_iter;
    double oem_step;
    ...;
} vmm_identify_opts;
void vmm_identify_opts_default(vmm_identify_opts *o);
int vmm_identify_opts_check(const vmm_identify_opts *o, vmm_err *err);
int vmm_identify_opts_ship_preset(vmm_identify_opts *o, const char *name, vmm_err *err);
typedef struct {
    size_t n; double *t; vmm_real *x; vmm_real *acc; vmm_controls *c; const char *name; ...;
} vmm_smoothed_run;
typedef struct {
    vmm_model model; size_t nfree[3]; size_t ncoef; double cov[...];
    double cost_start, cost, sigma2; size_t nobs, nparam; int iterations, converged;
    double grad_rel, step_rel; size_t ndropped; char dropped[256]; size_t nsign; char sign_changes[512];
    size_t nruns; double *rmse_start, *rmse, *x_init; size_t *npos; ...;
} vmm_oem_result;
void vmm_oem_result_init(vmm_oem_result *r);
void vmm_oem_result_free(vmm_oem_result *r);
typedef struct {
    vmm_model model, filter_model; vmm_lsq_result reg[3]; size_t nfree[3];
    double r2[3]; size_t nsamples, nslow, nruns; vmm_smoothed_run *data;
    double t_filter, t_regress; char warning[256], dropped[256], filter_dropped[256];
    int refined; vmm_model regressed; vmm_oem_result oem; ...;
} vmm_identify_result;
void vmm_identify_result_init(vmm_identify_result *r);
void vmm_identify_result_free(vmm_identify_result *r);
int vmm_identify(vmm_identify_result *res, const vmm_ship *ship, const vmm_run *const *runs,
                 const char *const *names, size_t nruns, const vmm_identify_opts *o, vmm_err *err);
int vmm_smoothed_run_filter(vmm_smoothed_run *data, const vmm_run *run, const char *name,
                            const vmm_system *sys, const vmm_filter_settings *s, double trim,
                            double acc_span, int need_thrust, vmm_err *err);
void vmm_smoothed_run_free(vmm_smoothed_run *d);
int vmm_model_uses_thrust(const vmm_model *model);

/* map and reduce (vmm/host/partial.h) */
typedef struct { vmm_model tmpl; char dropped[256]; ...; } vmm_partial_setup;
typedef struct { size_t nused, nslow, nruns; ...; } vmm_partial;
typedef struct { double ssr[3], sl[3], sll[3]; size_t n; ...; } vmm_partial_resid;
int vmm_partial_setup_init(vmm_partial_setup *s, const vmm_ship *ship, vmm_model_kind kind,
                           const vmm_model *am_model, vmm_thrust_source src, vmm_err *err);
void vmm_partial_init(vmm_partial *p, const vmm_partial_setup *s);
int vmm_partial_add_run(vmm_partial *p, const vmm_partial_setup *s, const vmm_smoothed_run *d, vmm_err *err);
int vmm_partial_merge(vmm_partial *p, const vmm_partial *q, vmm_err *err);
int vmm_partial_solve(vmm_model *model, vmm_lsq_result *reg, vmm_partial_setup *s, vmm_partial *p,
                      double rank_tol, int drop_collinear, vmm_err *err);
void vmm_partial_resid_init(vmm_partial_resid *r);
int vmm_partial_add_residuals(vmm_partial_resid *r, const vmm_partial_setup *s, const vmm_model *model,
                              const vmm_smoothed_run *d, vmm_err *err);
void vmm_partial_resid_merge(vmm_partial_resid *r, const vmm_partial_resid *q);
int vmm_partial_finish(vmm_model *model, vmm_lsq_result *reg, double *r2, const vmm_partial_setup *s,
                       const vmm_partial *p, const vmm_partial_resid *r, vmm_err *err);

/* manoeuvres and metrics */
typedef enum { VMM_SIM_CVODE, VMM_SIM_RK4, ... } vmm_sim_integrator;
typedef struct {
    vmm_sim_integrator integrator; double rtol, atol, h, dt_out; long max_steps; ...;
} vmm_sim_opts;
void vmm_sim_opts_default(vmm_sim_opts *o);
typedef enum { VMM_MAN_TURNING, VMM_MAN_ZIGZAG, VMM_MAN_REPLAY, ... } vmm_manoeuvre_kind;
typedef enum { VMM_APPROACH_SOLVE, VMM_APPROACH_THRUST, VMM_APPROACH_REV, ... } vmm_approach_mode;
typedef struct {
    vmm_manoeuvre_kind kind; double rudder, trigger, rudder_rate, speed;
    vmm_approach_mode approach; double thrust, rev, duration, max_duration, dt_out;
    const vmm_run *replay; const char *replay_name; ...;
} vmm_manoeuvre;
void vmm_manoeuvre_default(vmm_manoeuvre *m, const vmm_ship *ship);
int vmm_manoeuvre_parse(vmm_manoeuvre *m, vmm_run *replay_run, const char *spec, vmm_err *err);
typedef enum { VMM_IMO_NONE, VMM_IMO_PASS, VMM_IMO_FAIL, ... } vmm_imo_verdict;
typedef struct {
    int is_zigzag; double rudder_deg, trigger_deg, advance, transfer, tactical_diameter, t90, t180,
    first_overshoot, second_overshoot, L_over_V, advance_limit, tactical_diameter_limit,
    first_overshoot_limit, second_overshoot_limit; vmm_imo_verdict imo; double speed, thrust, rev;
    ...;
} vmm_metrics;
typedef struct { long steps, fevals, jevals, restarts, events; ...; } vmm_sim_stats;
int vmm_manoeuvre_run(vmm_metrics *out, vmm_run *track, const vmm_system *sys, vmm_manoeuvre *m,
                      const vmm_sim_opts *opts, vmm_sim_stats *stats, vmm_err *err);
int vmm_predict_manoeuvre(vmm_metrics *out, const vmm_system *sys, vmm_manoeuvre *m,
                          const vmm_sim_opts *opts, vmm_run *track, vmm_err *err);
int vmm_run_rmse(double *rmse, const vmm_run *meas, const vmm_run *sim, vmm_err *err);

/* Monte Carlo: the CLI's `predict --monte-carlo` text into a file */
FILE *fopen(const char *path, const char *mode);
int fclose(FILE *f);
int vmm_predict_monte_carlo(FILE *f, const vmm_system *sys, const vmm_manoeuvre *man,
                            const vmm_sim_opts *opts, const char *params_path, int n,
                            uint64_t seed, vmm_err *err);

/* the output-error refinement as map and reduce (vmm/host/partial.h) */
typedef struct {
    int max_iter; double rtol, gtol, xtol, sigma_pos, sigma_psi; const double *prior_cov;
    double prior_weight; int progress; double max_step; ...;
} vmm_oem_opts;
void vmm_oem_opts_default(vmm_oem_opts *o);
typedef struct {
    const vmm_run *run; const char *name; double t0, t1; double x_init[6], x_sigma[6]; ...;
} vmm_oem_span;
#define VMM_OEM_PARTIAL_NP ...
typedef struct {
    size_t np; int normal, failed, status; double t_fail, cost, rmse; size_t nmeas, npos, nsens_fail;
    double g[...]; double A[...]; ...;
} vmm_oem_partial;
typedef enum { VMM_OEM_NEED_COST, VMM_OEM_NEED_NORMAL, VMM_OEM_NEED_DONE, ... } vmm_oem_need;
typedef struct {
    size_t nruns, nc, np; vmm_oem_need need; int iterations, converged; double J, lambda;
    size_t nobs, ndropped; char line[256]; ...;
} vmm_oem_fit;
int vmm_oem_partial_run(vmm_oem_partial *out, const vmm_ship *ship, const vmm_model *start, vmm_thrust_source src,
                        const vmm_oem_span *span, const double *p, int normal, const vmm_oem_opts *o,
                        vmm_err *err);
int vmm_oem_fit_init(vmm_oem_fit *f, const vmm_model *start, size_t nruns, const char *const *names,
                     const double *x_init, const vmm_oem_opts *o, vmm_err *err);
void vmm_oem_fit_free(vmm_oem_fit *f);
int vmm_oem_fit_active(const vmm_oem_fit *f, size_t r);
void vmm_oem_fit_params(double *p, const vmm_oem_fit *f, size_t r);
int vmm_oem_fit_add(vmm_oem_fit *f, size_t r, const vmm_oem_partial *q, vmm_err *err);
int vmm_oem_fit_next(vmm_oem_fit *f, vmm_err *err);
int vmm_oem_fit_result(vmm_oem_result *res, const vmm_oem_fit *f, vmm_err *err);
