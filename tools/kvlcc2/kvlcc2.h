/*
 * tools/kvlcc2/kvlcc2.h -- the KVLCC2 model development of method.md sec. 10 on the 13 HSVA runs
 * (the job behind `make kvlcc2`), with the propeller model of sec. 5.
 *
 * The MAVMM is identified with the thrust PREDICTED by the propeller model from u, v, r, delta
 * and the measured rev (thrust_source VMM_THRUST_FROM_REV) in filtering, in the regression and in
 * simulation; X_T is fixed at 1 - tdf (0.755 with data/kvlcc2.ship), the rudder ties hold
 * (Y_delta-terms = N/x_r'), the filter uses the KVLCC2 covariances of sec. 7 (first pass
 * q 0.03 0.03 0.19, later passes 0.003 0.003 0.0019, e_pos 0.1 m, e_psi 1 deg, h 0.05 s) through
 * the identification pipeline (vmm/host/identify.h, preset "kvlcc2").
 *
 * Split (sec. 10): training = the 12 runs other than Z_35_05, validation = Z_35_05, final model =
 * all 13. The propeller wake is identified on the same sets (training ship: the 12 training
 * runs; final ship: all 13), each from runs smoothed with the sec. 6 LVMM (vmm_propeller_smooth_run).
 * Validation: the training model replays Z_35_05 (its delta and rev, linearly interpolated) from
 * its first row as recorded (x0 y0 psi u v r, as vmm cv does: docs/kvlcc2-study.md, "Which
 * initial state"); RMSE of the positions against the measured ones (vmm_run_rmse).
 * The published MAVMM (a parameter file, e.g. data/kvlcc2_mavmm.params with the published
 * propeller model of data/kvlcc2.ship) replays the same run as the reference.
 * Predictions with the final model and ship: 35 deg turning circles to port and starboard and
 * the 10/10 and 20/20 zigzags (both first-rudder sides), approach speed 1.18 m/s at constant
 * rev 10.3 1/s (the thrust follows the speed), rudder rate 16 deg/s (model scale).
 */
#ifndef VMM_TOOLS_KVLCC2_H
#define VMM_TOOLS_KVLCC2_H

#include <stdio.h>
#include "vmm/model.h"
#include "vmm/host/err.h"
#include "vmm/host/metrics.h"
#include "vmm/host/propeller_id.h"
#include "vmm/host/run.h"
#include "vmm/host/sim.h"

#define VMM_KVLCC2_NRUNS 13
/* The run names (file HSVA_CPMC_KVLCC2_<name>.dat), validation run last. */
extern const char *const vmm_kvlcc2_runs[VMM_KVLCC2_NRUNS];
#define VMM_KVLCC2_VALIDATION "Z_35_05"

typedef struct vmm_kvlcc2_opts {
    const char *run_dir;    /* directory of the converted runs <name>.csv (vmm convert); NULL:
                                 read the .dat files of data_dir directly */
    const char *data_dir;   /* the HSVA data (open_water_characteristics.csv, *.dat) */
    const char *ship_path;  /* main particulars (data/kvlcc2.ship); its propeller is replaced */
    const char *ref_params; /* published MAVMM (data/kvlcc2_mavmm.params), NULL: no reference */
    const char *ref_ship;   /* ship of ref_params (data/kvlcc2.ship: published propeller) */
    const char *out_dir;    /* NULL: nothing written; else mavmm.params, kvlcc2.ship,
                                 train_mavmm.params, train.ship, validation_sim.csv */
    int passes;             /* identification passes (default 2) */
    int ntrain;             /* training runs to use (first ntrain of the 12; default 12):
                                 a reduced set for quick tests */
    int final_model;        /* 1: identify the final model on all 13 and predict (default 1) */
    /* the prediction conditions (make kvlcc2 and make report share them, mk/kvlcc2.mk) */
    double approach_speed, rev, rudder_rate_deg; /* 1.18 m/s, 10.3 1/s, 16 deg/s */
    vmm_sim_integrator integrator;               /* VMM_SIM_CVODE, its default tolerances */
} vmm_kvlcc2_opts;

typedef struct vmm_kvlcc2_result {
    double kt[3], kt_se[3];
    vmm_wake_result wake_train, wake_final;
    vmm_ship ship_train, ship_final;
    vmm_model train, final, published;
    int have_published;
    double rmse_val;       /* training model on Z_35_05 [m] */
    double rmse_val_ref;   /* published model on Z_35_05 [m] (NaN without reference) */
    double rmse_val_final; /* final model (Z_35_05 in its training data) [m] */
    /* predictions: [0] final model, [1] published model */
    vmm_metrics turn_port[2], turn_stbd[2], zz10_port[2], zz10_stbd[2], zz20_port[2], zz20_stbd[2];
    double r2_train[3], r2_final[3];
    size_t nsamples_train, nsamples_final;
    double t_load, t_propeller, t_identify, t_validate, t_predict, t_total; /* wall-clock [s] */
} vmm_kvlcc2_result;

void vmm_kvlcc2_opts_default(vmm_kvlcc2_opts *o);
/* The prediction conditions of o on one line without newline: "approach speed 1.18 m/s, constant
 * rev 10.3 1/s (thrust from the propeller model), rudder rate 16 deg/s, integrator cvode (rtol
 * 1e-08)" (scripts/report.sh prints the same words for its KVLCC2 page). */
void vmm_kvlcc2_conditions_fprint(FILE *f, const vmm_kvlcc2_opts *o);

/* Runs the job; prints the report on f (NULL: silent). -1 with err (a missing data directory is
 * "…: KVLCC2 data not found"). */
int vmm_kvlcc2_run(vmm_kvlcc2_result *res, const vmm_kvlcc2_opts *o, FILE *f, vmm_err *err);

/* The replay of a run by a model (thrust from rev): RMSE [m] of the positions against meas,
 * the simulation starting at the first row of smoothed (x0 y0 psi u v r, controls delta rev).
 * track (may be NULL, initialised) receives the simulation. */
int vmm_kvlcc2_replay_rmse(double *rmse, vmm_run *track, const vmm_ship *ship, const vmm_model *model,
                           const vmm_run *smoothed, const vmm_run *meas, const char *name, vmm_err *err);

#endif
