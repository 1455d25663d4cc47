#!/bin/sh
# scripts/kvlcc2_cv.sh -- the KVLCC2 study of docs/kvlcc2-study.md: for every candidate
# procedure, leave-one-run-out cross-validation over the 13 HSVA zigzags (vmm cv), the model
# identified on all 13 against the 81 captive tests (vmm captive), and its +-35 deg turning
# circles at the HSVA approach (1.18 m/s, rev 10.3 1/s, rudder rate 16 deg/s).
# Needs `make kvlcc2` first (the converted runs and the identified ship in build/kvlcc2).
#   scripts/kvlcc2_cv.sh [NAME...]    only the named candidates (default: all)
# Prints one table row per candidate; the cv details go to build/kvlcc2/study/NAME.cv.
#   scripts/kvlcc2_cv.sh --drift NAME RUN...   the held-out replays of candidate NAME: for each
#   RUN (e.g. Z_15_01) the model identified without it (vmm identify, NAME's options) replays it
#   (vmm simulate --manoeuvre replay:) and one line gives the position RMSE [m] (the cv's), the
#   simulated minus measured heading at the end [deg], their mean yaw-rate difference [deg/s]
#   and the model's course-stability criterion C' (docs/kvlcc2-study.md, "The median RMSE's
#   price"); files in build/kvlcc2/study/drift/.
# vmm cv's closed-loop zigzags start each rudder reversal with the held-out run's own measured
# reaction time after the heading trigger (0.25-0.43 s on these runs; --reaction none: at the
# trigger, as the first table of docs/kvlcc2-study.md was measured).
set -eu
VMM=${VMM:-build/vmm}
K=${KVLCC2_OUT:-build/kvlcc2}
CAPTIVE_DIR=${KVLCC2_CAPTIVE:-data/kvlcc2/captive}   # the one place naming the captive data
CAP=$CAPTIVE_DIR/captive.csv
OW=$CAPTIVE_DIR/open_water_characteristics_captive.csv
SHIP=$K/kvlcc2.ship
OUT=$K/study
mkdir -p "$OUT"
[ -f "$SHIP" ] || { echo "kvlcc2_cv.sh: $SHIP missing: run make kvlcc2 first" >&2; exit 1; }
RUNS=$(ls $K/Z_*.csv | tr '\n' ' ')
MAVMM="Xu Xuu Xrr Xvr Xdeltadelta Yv Yr Yu Yur Ythrust Nv Nr Nu Nur Ndelta Nthrustdelta Nthrust Nvvdelta"
XF="$MAVMM Yvvv Nvvv Xvv"
XF2="$XF Yvvr Yvrr Nvvr Nvrr"
XF3="$XF2 Yrrr Nrrr"
XFRD="$XF Nvdeltadelta Nrdeltadelta Nrrdelta Nvrdelta Ndeltadeltadelta"
NOUR="Xu Xuu Xrr Xvr Xdeltadelta Yv Yr Yu Ythrust Nv Nr Nu Ndelta Nthrustdelta Nthrust Nvvdelta"
HYB="--captive $CAP --captive-open-water $OW"
BASE="--covariances kvlcc2 --thrust-from-rev"
# the output error as docs/oem.md recommends it (MAP prior weight 1, 20 s segments); with
# --captive it is the hybrid output error unless --oem-captive no
OEM="--output-error --oem-prior-weight 1 --oem-segment 20"
XH30="$BASE --model avmm --terms \"$XF\" $HYB --captive-weight 30"
# the output error of best.params: hybrid, no prior, 20 s segments, N_rdot estimated
HOEM0="--output-error --oem-prior-weight 0 --oem-segment 20 --oem-free-masses Nrdot"
# the even-degree (asymmetric) terms: the AVMM holds 24 Y/N monomials, a model at most 24, so
# they go into a custom model: rdr_w10_hoem's terms in the AVMM's order, filtered with itself
# (ev_base is rdr_w10_hoem bit for bit), then the even terms at the end
EVB="Xu Xuu Xvv Xrr Xvr Xdeltadelta Xthrust Yv Nv Yr Nr Yvvv Nvvv Yur Nur Ndelta Nvvdelta Nrdeltadelta Nthrustdelta Ythrust Nthrust Yu Nu"
EVR="$BASE --model custom --filter-model custom $HYB --captive-weight 10"
EV="$EVR $HOEM0"
# the MMG rudder term (docs/kvlcc2-study.md, "The MMG rudder term"): best's terms with the rudder
# monomials Ndelta Nvvdelta Nrdeltadelta Nthrustdelta (Y tied) replaced by Nrudder (Yrudder tied),
# and the ship's rudder-inflow variants a candidate names with its own --ship (vmm takes the
# last --ship; the captive errors and the circles below use it too)
MMGB="Xu Xuu Xvv Xrr Xvr Xdeltadelta Xthrust Yv Nv Yr Nr Yvvv Nvvv Yur Nur Nrudder Ythrust Nthrust Yu Nu"
RS=$OUT/ships
mkdir -p "$RS"
rship() { # NAME LINE...: the identified ship with rudder-inflow lines appended
    n=$1; shift
    { cat "$SHIP"; for l in "$@"; do echo "$l"; done; } > "$RS/$n.ship"
}
rship gsym "rudder_gamma_p 0.5175" "rudder_gamma_m 0.5175"
rship gp8 "rudder_gamma_p 0.8"
rship gm2 "rudder_gamma_m 0.2"
rship gp8m2 "rudder_gamma_p 0.8" "rudder_gamma_m 0.2"
rship gp5m5 "rudder_gamma_p 0.5" "rudder_gamma_m 0.5"
rship lr5 "rudder_l_R -0.5"
rship lr9 "rudder_l_R -0.9"
rship eta59 "rudder_eta 0.591"
rship gsym_lr5 "rudder_gamma_p 0.5175" "rudder_gamma_m 0.5175" "rudder_l_R -0.5"
rship ghalf "rudder_gamma_p 0.579" "rudder_gamma_m 0.456"
rship grev "rudder_gamma_p 0.395" "rudder_gamma_m 0.640"
rship ghalf_lr5 "rudder_gamma_p 0.579" "rudder_gamma_m 0.456" "rudder_l_R -0.5"

candidates() {
cat <<LIST
baseline|$BASE
wide|--covariances wide --thrust-from-rev
refine4|--covariances refine --thrust-from-rev --filter-model mavmm --passes 4
filter_mavmm|$BASE --filter-model mavmm
passes3|$BASE --passes 3
trim3|$BASE --trim 3
acc05|$BASE --acc-span 0.5
no_ur|$BASE --model avmm --terms "$NOUR"
oem10|$BASE --output-error --oem-iterations 10
oem40|$BASE --output-error
thrust_given|--covariances kvlcc2
hybrid_auto|$BASE $HYB
hybrid_w100|$BASE $HYB --captive-weight 100
xflow|$BASE --model avmm --terms "$XF"
xflow_hyb_w10|$BASE --model avmm --terms "$XF" $HYB --captive-weight 10
xflow_hyb_w30|$BASE --model avmm --terms "$XF" $HYB --captive-weight 30
xflow_hyb_w30_react_none|$BASE --model avmm --terms "$XF" $HYB --captive-weight 30 --reaction none
xflow_hyb_w30_delay04|$BASE --model avmm --terms "$XF" $HYB --captive-weight 30 --rudder-delay 0.4
baseline_react_none|$BASE --reaction none
baseline_delay06|$BASE --rudder-delay 0.6
xflow_hyb_w100|$BASE --model avmm --terms "$XF" $HYB --captive-weight 100
xflow_hyb_w1000|$BASE --model avmm --terms "$XF" $HYB --captive-weight 1000
xflow2_hyb_w100|$BASE --model avmm --terms "$XF2" $HYB --captive-weight 100
xflow_rd_hyb_w100|$BASE --model avmm --terms "$XFRD" $HYB --captive-weight 100
xflow_hyb_w100_oem10|$BASE --model avmm --terms "$XF" $HYB --captive-weight 100 --output-error --oem-iterations 10
no_ur_xflow_hyb_w100|$BASE --model avmm --terms "$NOUR Yvvv Nvvv Xvv" $HYB --captive-weight 100
baseline_first_row|$BASE --replay-start first-row
oem_w1_s20|$BASE $OEM
xflow_hyb_w30_oem|$XH30 $OEM --oem-captive no
xflow_hyb_w30_hoem|$XH30 $OEM
xflow_hyb_w30_hoem_nr|$XH30 $OEM --oem-free-masses Nrdot
xflow_hyb_w30_hoem_m|$XH30 $OEM --oem-free-masses Yvdot,Yrdot,Nvdot,Nrdot
xflow_hyb_w30_hoem_p01|$XH30 --output-error --oem-prior-weight 0.1 --oem-segment 20
xflow_hyb_w30_hoem_p10|$XH30 --output-error --oem-prior-weight 10 --oem-segment 20
xflow_hyb_w30_hoem_p0|$XH30 --output-error --oem-prior-weight 0 --oem-segment 20
xflow_hyb_w30_hoem_p0_nr|$XH30 --output-error --oem-prior-weight 0 --oem-segment 20 --oem-free-masses Nrdot
xflow_hyb_w100_hoem_p0|$BASE --model avmm --terms "$XF" $HYB --captive-weight 100 --output-error --oem-prior-weight 0 --oem-segment 20
xflow_hyb_w100_hoem|$BASE --model avmm --terms "$XF" $HYB --captive-weight 100 $OEM
asym_y0n0|$BASE --model avmm --terms "$XF Y0 N0" $HYB --captive-weight 30 $HOEM0
rd_hoem|$BASE --model avmm --terms "$XFRD" $HYB --captive-weight 30 $HOEM0
rd2_hoem|$BASE --model avmm --terms "$XF Nvdeltadelta Nrdeltadelta" $HYB --captive-weight 30 $HOEM0
rdv_hoem|$BASE --model avmm --terms "$XF Nvdeltadelta" $HYB --captive-weight 30 $HOEM0
rdr_hoem|$BASE --model avmm --terms "$XF Nrdeltadelta" $HYB --captive-weight 30 $HOEM0
rd2_hyb_w30|$BASE --model avmm --terms "$XF Nvdeltadelta Nrdeltadelta" $HYB --captive-weight 30
rdr_hyb_w30|$BASE --model avmm --terms "$XF Nrdeltadelta" $HYB --captive-weight 30
rdr_d3_hoem|$BASE --model avmm --terms "$XF Nrdeltadelta Ndeltadeltadelta" $HYB --captive-weight 30 $HOEM0
rdr_w10_hoem|$BASE --model avmm --terms "$XF Nrdeltadelta" $HYB --captive-weight 10 $HOEM0
rdr_hyb_w10|$BASE --model avmm --terms "$XF Nrdeltadelta" $HYB --captive-weight 10
rdr_ud_hoem|$BASE --model avmm --terms "$XF Nrdeltadelta Nudelta" $HYB --captive-weight 30 $HOEM0
rdr_vr_hoem|$BASE --model avmm --terms "$XF Nrdeltadelta Nvrdelta" $HYB --captive-weight 30 $HOEM0
rdr_s40_hoem|$BASE --model avmm --terms "$XF Nrdeltadelta" $HYB --captive-weight 30 --output-error --oem-prior-weight 0 --oem-segment 40 --oem-free-masses Nrdot
rdr_s10_hoem|$BASE --model avmm --terms "$XF Nrdeltadelta" $HYB --captive-weight 30 --output-error --oem-prior-weight 0 --oem-segment 10 --oem-free-masses Nrdot
best_wake|$XH30 $HOEM0 --refit-wake
rdr_hoem_wake|$BASE --model avmm --terms "$XF Nrdeltadelta" $HYB --captive-weight 30 $HOEM0 --refit-wake
rdr_w100_hoem|$BASE --model avmm --terms "$XF Nrdeltadelta" $HYB --captive-weight 100 $HOEM0
rdr_rrd_hoem|$BASE --model avmm --terms "$XF Nrdeltadelta Nrrdelta" $HYB --captive-weight 30 $HOEM0
rdr_rrd_hyb_w30|$BASE --model avmm --terms "$XF Nrdeltadelta Nrrdelta" $HYB --captive-weight 30
rdr_hoem_stab0|$BASE --model avmm --terms "$XF Nrdeltadelta" $HYB --captive-weight 30 $HOEM0 --oem-stability-min 0
best_stab0|$XH30 $HOEM0 --oem-stability-min 0
rd2_hoem_stab0|$BASE --model avmm --terms "$XF Nvdeltadelta Nrdeltadelta" $HYB --captive-weight 30 $HOEM0 --oem-stability-min 0
ev_base|$EV --terms "$EVB"
ev_nrr|$EV --terms "$EVB Nrr"
ev_nvv|$EV --terms "$EVB Nvv"
ev_nvr|$EV --terms "$EVB Nvr"
ev_ndd|$EV --terms "$EVB Ndeltadelta"
ev_nvd|$EV --terms "$EVB Nvdelta"
ev_nrd|$EV --terms "$EVB Nrdelta"
ev_nrr_nvv|$EV --terms "$EVB Nrr Nvv"
ev_nrr_ndd|$EV --terms "$EVB Nrr Ndeltadelta"
ev_ynrr|$EV --terms "$EVB Yrr Nrr"
ev_ynvv|$EV --terms "$EVB Yvv Nvv"
ev_ynvr|$EV --terms "$EVB Yvr Nvr"
ev_ynrr_ynvv|$EV --terms "$EVB Yrr Nrr Yvv Nvv"
ev_ynrr_ndd|$EV --terms "$EVB Yrr Nrr Ndeltadelta"
ev_n4|$EV --terms "$EVB Nvv Nrr Nvr Ndeltadelta"
ev_ynrr_ynvr|$EV --terms "$EVB Yrr Nrr Yvr Nvr"
ev_nrr_nvr|$EV --terms "$EVB Nrr Nvr"
ev_ynvr_w30|$BASE --model custom --filter-model custom $HYB --captive-weight 30 $HOEM0 --terms "$EVB Yvr Nvr"
ev_ynrr_w30|$BASE --model custom --filter-model custom $HYB --captive-weight 30 $HOEM0 --terms "$EVB Yrr Nrr"
ev_base_reg|$EVR --terms "$EVB"
ev_nrr_reg|$EVR --terms "$EVB Nrr"
ev_nrr_nvv_reg|$EVR --terms "$EVB Nrr Nvv"
ev_ynrr_reg|$EVR --terms "$EVB Yrr Nrr"
ev_ynvr_reg|$EVR --terms "$EVB Yvr Nvr"
ev_ynrr_ynvv_reg|$EVR --terms "$EVB Yrr Nrr Yvv Nvv"
ev_ynrr_ynvr_reg|$EVR --terms "$EVB Yrr Nrr Yvr Nvr"
ev_ndd_reg|$EVR --terms "$EVB Ndeltadelta"
ev_ynrr_w30_reg|$BASE --model custom --filter-model custom $HYB --captive-weight 30 --terms "$EVB Yrr Nrr"
ev_ynrr_ynvv_w30|$BASE --model custom --filter-model custom $HYB --captive-weight 30 $HOEM0 --terms "$EVB Yrr Nrr Yvv Nvv"
ev_ynrr_ynvv_w30_reg|$BASE --model custom --filter-model custom $HYB --captive-weight 30 --terms "$EVB Yrr Nrr Yvv Nvv"
ev_ynrr_nvv|$EV --terms "$EVB Yrr Nrr Nvv"
ev_ynrr_nvv_reg|$EVR --terms "$EVB Yrr Nrr Nvv"
ev_nrr_ynvv|$EV --terms "$EVB Nrr Yvv Nvv"
ev_nrr_ynvv_reg|$EVR --terms "$EVB Nrr Yvv Nvv"
ev_ynrr_ynvv_s15|$EVR --output-error --oem-prior-weight 0 --oem-segment 15 --oem-free-masses Nrdot --terms "$EVB Yrr Nrr Yvv Nvv"
ev_ynrr_ynvv_s25|$EVR --output-error --oem-prior-weight 0 --oem-segment 25 --oem-free-masses Nrdot --terms "$EVB Yrr Nrr Yvv Nvv"
ev_ynrr_ynvv_s30|$EVR --output-error --oem-prior-weight 0 --oem-segment 30 --oem-free-masses Nrdot --terms "$EVB Yrr Nrr Yvv Nvv"
ev_ynrr_ynvv_p01|$EVR --output-error --oem-prior-weight 0.1 --oem-segment 20 --oem-free-masses Nrdot --terms "$EVB Yrr Nrr Yvv Nvv"
ev_ynrr_ynvv_p03|$EVR --output-error --oem-prior-weight 0.3 --oem-segment 20 --oem-free-masses Nrdot --terms "$EVB Yrr Nrr Yvv Nvv"
ev_ynrr_ynvv_ynvr|$EV --terms "$EVB Yrr Nrr Yvv Nvv Yvr Nvr"
ev_ynrr_ynvv_ynvr_w30|$BASE --model custom --filter-model custom $HYB --captive-weight 30 $HOEM0 --terms "$EVB Yrr Nrr Yvv Nvv Yvr Nvr"
ev_ynrr_ynvv_psi3|$EV --oem-psi-weight 3 --terms "$EVB Yrr Nrr Yvv Nvv"
ev_ynrr_ynvv_psi10|$EV --oem-psi-weight 10 --terms "$EVB Yrr Nrr Yvv Nvv"
ev_ynrr_ynvv_psi03|$EV --oem-psi-weight 0.3 --terms "$EVB Yrr Nrr Yvv Nvv"
ev_ynrr_ynvv_oc3|$EV --oem-captive-weight 3 --terms "$EVB Yrr Nrr Yvv Nvv"
ev_ynrr_ynvv_oc30|$EV --oem-captive-weight 30 --terms "$EVB Yrr Nrr Yvv Nvv"
ev_ynrr_ynvv_oc100|$EV --oem-captive-weight 100 --terms "$EVB Yrr Nrr Yvv Nvv"
ev_ynrr_ynvv_psi2|$EV --oem-psi-weight 2 --terms "$EVB Yrr Nrr Yvv Nvv"
ev_ynrr_ynvv_psi5|$EV --oem-psi-weight 5 --terms "$EVB Yrr Nrr Yvv Nvv"
ev_ynrr_ynvv_ynvr_reg|$EVR --terms "$EVB Yrr Nrr Yvv Nvv Yvr Nvr"
ev_ynrr_ynvv_ynvr_w30_reg|$BASE --model custom --filter-model custom $HYB --captive-weight 30 --terms "$EVB Yrr Nrr Yvv Nvv Yvr Nvr"
ev_ynrr_ynvv_psi3_oc30|$EV --oem-psi-weight 3 --oem-captive-weight 30 --terms "$EVB Yrr Nrr Yvv Nvv"
ev_ynrr_ynvv_ynvr_w30_psi3|$BASE --model custom --filter-model custom $HYB --captive-weight 30 $HOEM0 --oem-psi-weight 3 --terms "$EVB Yrr Nrr Yvv Nvv Yvr Nvr"
ev_ynrr_ynvv_psi5_oc30|$EV --oem-psi-weight 5 --oem-captive-weight 30 --terms "$EVB Yrr Nrr Yvv Nvv"
ev_ynrr_ynvv_psi10_oc30|$EV --oem-psi-weight 10 --oem-captive-weight 30 --terms "$EVB Yrr Nrr Yvv Nvv"
ev_ynrr_ynvv_psi5_oc30_wake|$EV --oem-psi-weight 5 --oem-captive-weight 30 --refit-wake --terms "$EVB Yrr Nrr Yvv Nvv"
ev_ynrr_ynvv_psi5_oc30_eq|$EV --oem-psi-weight 5 --oem-captive-weight 30 --oem-run-weight equal --terms "$EVB Yrr Nrr Yvv Nvv"
ev_ynrr_ynvv_eq|$EV --oem-run-weight equal --terms "$EVB Yrr Nrr Yvv Nvv"
ev_ynrr_ynvv_psi3_oc30_eq|$EV --oem-psi-weight 3 --oem-captive-weight 30 --oem-run-weight equal --terms "$EVB Yrr Nrr Yvv Nvv"
ev_ynrr_ynvv_psi5_eq|$EV --oem-psi-weight 5 --oem-run-weight equal --terms "$EVB Yrr Nrr Yvv Nvv"
ev_ynrr_ynvv_psi5_oc100_eq|$EV --oem-psi-weight 5 --oem-captive-weight 100 --oem-run-weight equal --terms "$EVB Yrr Nrr Yvv Nvv"
ev_ynrr_ynvv_psi5_oc20_eq|$EV --oem-psi-weight 5 --oem-captive-weight 20 --oem-run-weight equal --terms "$EVB Yrr Nrr Yvv Nvv"
ev_ynrr_ynvv_psi3_eq|$EV --oem-psi-weight 3 --oem-run-weight equal --terms "$EVB Yrr Nrr Yvv Nvv"
ev_ynrr_ynvv_psi3_oc20_eq|$EV --oem-psi-weight 3 --oem-captive-weight 20 --oem-run-weight equal --terms "$EVB Yrr Nrr Yvv Nvv"
ev_ynrr_ynvv_psi2_eq|$EV --oem-psi-weight 2 --oem-run-weight equal --terms "$EVB Yrr Nrr Yvv Nvv"
ev_ynrr_ynvv_psi5_oc25_eq|$EV --oem-psi-weight 5 --oem-captive-weight 25 --oem-run-weight equal --terms "$EVB Yrr Nrr Yvv Nvv"
ev_ynrr_ynvv_psi4_oc25_eq|$EV --oem-psi-weight 4 --oem-captive-weight 25 --oem-run-weight equal --terms "$EVB Yrr Nrr Yvv Nvv"
ev_ynrr_ynvv_psi4_oc30_eq|$EV --oem-psi-weight 4 --oem-captive-weight 30 --oem-run-weight equal --terms "$EVB Yrr Nrr Yvv Nvv"
ev_ynrr_ynvv_psi10_oc30_eq|$EV --oem-psi-weight 10 --oem-captive-weight 30 --oem-run-weight equal --terms "$EVB Yrr Nrr Yvv Nvv"
ev_ynrr_ynvv_psi5_oc30_r1|$EV --oem-psi-weight 5 --oem-captive-weight 30 --oem-r-weight 1 --terms "$EVB Yrr Nrr Yvv Nvv"
ev_ynrr_ynvv_psi5_oc30_r3|$EV --oem-psi-weight 5 --oem-captive-weight 30 --oem-r-weight 3 --terms "$EVB Yrr Nrr Yvv Nvv"
ev_ynrr_ynvv_psi5_oc30_r10|$EV --oem-psi-weight 5 --oem-captive-weight 30 --oem-r-weight 10 --terms "$EVB Yrr Nrr Yvv Nvv"
# "The speed loss, the X terms and run weights in the regression" (docs/kvlcc2-study.md):
# best.params' procedure with more X terms of the catalogue (the speed loss of the 10/10 zigzags)
sg_xvvvv|$EV --oem-psi-weight 5 --oem-captive-weight 30 --terms "$EVB Yrr Nrr Yvv Nvv Xvvvv"
sg_xvd_xrd|$EV --oem-psi-weight 5 --oem-captive-weight 30 --terms "$EVB Yrr Nrr Yvv Nvv Xvdelta Xrdelta"
sg_xuvv_xurr|$EV --oem-psi-weight 5 --oem-captive-weight 30 --terms "$EVB Yrr Nrr Yvv Nvv Xuvv Xurr"
sg_xvvvv_xrd|$EV --oem-psi-weight 5 --oem-captive-weight 30 --terms "$EVB Yrr Nrr Yvv Nvv Xvvvv Xrdelta"
sg_xvvvv_reg|$EVR --terms "$EVB Yrr Nrr Yvv Nvv Xvvvv"
sg_xuvv_xurr_reg|$EVR --terms "$EVB Yrr Nrr Yvv Nvv Xuvv Xurr"
# run weights in the regression (--run-weight) too, with and without the output error's
rw_eq_reg|$EVR --run-weight equal --terms "$EVB Yrr Nrr Yvv Nvv"
rw_eq_both|$EV --oem-psi-weight 5 --oem-captive-weight 30 --run-weight equal --oem-run-weight equal --terms "$EVB Yrr Nrr Yvv Nvv"
rw_eq_regw|$EV --oem-psi-weight 5 --oem-captive-weight 30 --run-weight equal --terms "$EVB Yrr Nrr Yvv Nvv"
rw_eq_both_oc25|$EV --oem-psi-weight 5 --oem-captive-weight 25 --run-weight equal --oem-run-weight equal --terms "$EVB Yrr Nrr Yvv Nvv"
rw_eq_both_oc20|$EV --oem-psi-weight 5 --oem-captive-weight 20 --run-weight equal --oem-run-weight equal --terms "$EVB Yrr Nrr Yvv Nvv"
# "The MMG rudder term": Nrudder for the rudder monomials, or added to best's terms; the inflow scans
mmg_reg|$EVR --terms "$MMGB Yrr Nrr Yvv Nvv"
mmg_psi5_oc30|$EV --oem-psi-weight 5 --oem-captive-weight 30 --terms "$MMGB Yrr Nrr Yvv Nvv"
mmg_add_reg|$EVR --terms "$EVB Yrr Nrr Yvv Nvv Nrudder"
mmg_add_psi5_oc30|$EV --oem-psi-weight 5 --oem-captive-weight 30 --terms "$EVB Yrr Nrr Yvv Nvv Nrudder"
mmg_psi5_oc30_gsym|$EV --oem-psi-weight 5 --oem-captive-weight 30 --terms "$MMGB Yrr Nrr Yvv Nvv" --ship $RS/gsym.ship
mmg_psi5_oc30_gp8|$EV --oem-psi-weight 5 --oem-captive-weight 30 --terms "$MMGB Yrr Nrr Yvv Nvv" --ship $RS/gp8.ship
mmg_psi5_oc30_gm2|$EV --oem-psi-weight 5 --oem-captive-weight 30 --terms "$MMGB Yrr Nrr Yvv Nvv" --ship $RS/gm2.ship
mmg_psi5_oc30_gp8m2|$EV --oem-psi-weight 5 --oem-captive-weight 30 --terms "$MMGB Yrr Nrr Yvv Nvv" --ship $RS/gp8m2.ship
mmg_psi5_oc30_gp5m5|$EV --oem-psi-weight 5 --oem-captive-weight 30 --terms "$MMGB Yrr Nrr Yvv Nvv" --ship $RS/gp5m5.ship
mmg_psi5_oc30_lr5|$EV --oem-psi-weight 5 --oem-captive-weight 30 --terms "$MMGB Yrr Nrr Yvv Nvv" --ship $RS/lr5.ship
mmg_psi5_oc30_lr9|$EV --oem-psi-weight 5 --oem-captive-weight 30 --terms "$MMGB Yrr Nrr Yvv Nvv" --ship $RS/lr9.ship
mmg_psi5_oc30_eta59|$EV --oem-psi-weight 5 --oem-captive-weight 30 --terms "$MMGB Yrr Nrr Yvv Nvv" --ship $RS/eta59.ship
mmg_psi5_oc30_gsym_lr5|$EV --oem-psi-weight 5 --oem-captive-weight 30 --terms "$MMGB Yrr Nrr Yvv Nvv" --ship $RS/gsym_lr5.ship
mmg_psi5_oc30_ghalf|$EV --oem-psi-weight 5 --oem-captive-weight 30 --terms "$MMGB Yrr Nrr Yvv Nvv" --ship $RS/ghalf.ship
mmg_psi5_oc30_grev|$EV --oem-psi-weight 5 --oem-captive-weight 30 --terms "$MMGB Yrr Nrr Yvv Nvv" --ship $RS/grev.ship
mmg_psi5_oc30_ghalf_lr5|$EV --oem-psi-weight 5 --oem-captive-weight 30 --terms "$MMGB Yrr Nrr Yvv Nvv" --ship $RS/ghalf_lr5.ship
mmg_reg_gsym|$EVR --terms "$MMGB Yrr Nrr Yvv Nvv" --ship $RS/gsym.ship
mmg_reg_ghalf|$EVR --terms "$MMGB Yrr Nrr Yvv Nvv" --ship $RS/ghalf.ship
mmg_reg_ghalf_lr5|$EVR --terms "$MMGB Yrr Nrr Yvv Nvv" --ship $RS/ghalf_lr5.ship
mmg_reg_gsym_lr5|$EVR --terms "$MMGB Yrr Nrr Yvv Nvv" --ship $RS/gsym_lr5.ship
mmg_reg_lr5|$EVR --terms "$MMGB Yrr Nrr Yvv Nvv" --ship $RS/lr5.ship
mmg_oc30_ghalf|$EV --oem-captive-weight 30 --terms "$MMGB Yrr Nrr Yvv Nvv" --ship $RS/ghalf.ship
mmg_psi3_oc30_ghalf|$EV --oem-psi-weight 3 --oem-captive-weight 30 --terms "$MMGB Yrr Nrr Yvv Nvv" --ship $RS/ghalf.ship
mmg_add_psi5_oc30_ghalf|$EV --oem-psi-weight 5 --oem-captive-weight 30 --terms "$EVB Yrr Nrr Yvv Nvv Nrudder" --ship $RS/ghalf.ship
mmg_x_psi5_oc30_ghalf|$EV --oem-psi-weight 5 --oem-captive-weight 30 --terms "$(echo $MMGB | sed 's/Xdeltadelta/Xrudder/') Yrr Nrr Yvv Nvv" --ship $RS/ghalf.ship
# "The cross-flow yaw-rate terms with the output error" (docs/kvlcc2-study.md): best.params'
# procedure with the catalogue's v r cross terms and r^3, and their regressions alone
xf_vrr|$EV --oem-psi-weight 5 --oem-captive-weight 30 --terms "$EVB Yrr Nrr Yvv Nvv Yvrr Nvrr"
xf_vvr|$EV --oem-psi-weight 5 --oem-captive-weight 30 --terms "$EVB Yrr Nrr Yvv Nvv Yvvr Nvvr"
xf_vvr_vrr|$EV --oem-psi-weight 5 --oem-captive-weight 30 --terms "$EVB Yrr Nrr Yvv Nvv Yvvr Nvvr Yvrr Nvrr"
xf_rrr|$EV --oem-psi-weight 5 --oem-captive-weight 30 --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr"
xf_vrr_reg|$EVR --terms "$EVB Yrr Nrr Yvv Nvv Yvrr Nvrr"
xf_vvr_reg|$EVR --terms "$EVB Yrr Nrr Yvv Nvv Yvvr Nvvr"
xf_vvr_vrr_reg|$EVR --terms "$EVB Yrr Nrr Yvv Nvv Yvvr Nvvr Yvrr Nvrr"
xf_rrr_reg|$EVR --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr"
xf_nrrr|$EV --oem-psi-weight 5 --oem-captive-weight 30 --terms "$EVB Yrr Nrr Yvv Nvv Nrrr"
xf_nrrr_reg|$EVR --terms "$EVB Yrr Nrr Yvv Nvv Nrrr"
xf_rrr_psi10|$EV --oem-psi-weight 10 --oem-captive-weight 30 --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr"
xf_rrr_oc25|$EV --oem-psi-weight 5 --oem-captive-weight 25 --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr"
# "The neighbours of xf_rrr" (docs/kvlcc2-study.md): best.params (xf_rrr) with Y_vrr N_vrr, with
# the MMG rudder term for the rudder monomials (published inflow and gsym_lr5), its weight grid
xf_rrr_vrr|$EV --oem-psi-weight 5 --oem-captive-weight 30 --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr Yvrr Nvrr"
xf_rrr_vrr_reg|$EVR --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr Yvrr Nvrr"
xf_rrr_mmg|$EV --oem-psi-weight 5 --oem-captive-weight 30 --terms "$MMGB Yrr Nrr Yvv Nvv Yrrr Nrrr"
xf_rrr_mmg_reg|$EVR --terms "$MMGB Yrr Nrr Yvv Nvv Yrrr Nrrr"
xf_rrr_mmg_gsym_lr5|$EV --oem-psi-weight 5 --oem-captive-weight 30 --terms "$MMGB Yrr Nrr Yvv Nvv Yrrr Nrrr" --ship $RS/gsym_lr5.ship
xf_rrr_mmg_reg_gsym_lr5|$EVR --terms "$MMGB Yrr Nrr Yvv Nvv Yrrr Nrrr" --ship $RS/gsym_lr5.ship
xf_rrr_psi3|$EV --oem-psi-weight 3 --oem-captive-weight 30 --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr"
xf_rrr_psi7|$EV --oem-psi-weight 7 --oem-captive-weight 30 --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr"
xf_rrr_oc40|$EV --oem-psi-weight 5 --oem-captive-weight 40 --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr"
xf_rrr_oc20|$EV --oem-psi-weight 5 --oem-captive-weight 20 --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr"
xf_rrr_oc50|$EV --oem-psi-weight 5 --oem-captive-weight 50 --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr"
xf_rrr_psi7_oc40|$EV --oem-psi-weight 7 --oem-captive-weight 40 --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr"
xf_rrr_oc60|$EV --oem-psi-weight 5 --oem-captive-weight 60 --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr"
# "The rudder delay and the added masses under the output error" (docs/kvlcc2-study.md):
# best.params (xf_rrr_oc40) with a rudder-force delay (its regression alone beside it) and
# with the added masses free in the output error (the last --oem-free-masses wins; m3 holds
# N_vdot at its semi-empirical value)
xf_rrr_oc40_d02|$EV --oem-psi-weight 5 --oem-captive-weight 40 --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr" --rudder-delay 0.2
xf_rrr_oc40_d04|$EV --oem-psi-weight 5 --oem-captive-weight 40 --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr" --rudder-delay 0.4
xf_rrr_oc40_d06|$EV --oem-psi-weight 5 --oem-captive-weight 40 --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr" --rudder-delay 0.6
xf_rrr_reg_d02|$EVR --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr" --rudder-delay 0.2
xf_rrr_reg_d04|$EVR --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr" --rudder-delay 0.4
xf_rrr_reg_d06|$EVR --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr" --rudder-delay 0.6
xf_rrr_oc40_m4|$EV --oem-psi-weight 5 --oem-captive-weight 40 --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr" --oem-free-masses Yvdot,Yrdot,Nvdot,Nrdot
xf_rrr_oc40_m2|$EV --oem-psi-weight 5 --oem-captive-weight 40 --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr" --oem-free-masses Yvdot,Nrdot
xf_rrr_oc40_m3|$EV --oem-psi-weight 5 --oem-captive-weight 40 --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr" --oem-free-masses Yvdot,Yrdot,Nrdot
# "The rudder delay and the added masses under the output error", 3. The symmetric masses:
# xf_rrr_oc40 with Y_rdot = N_vdot one parameter
xf_rrr_oc40_m4s|$EV --oem-psi-weight 5 --oem-captive-weight 40 --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr" --oem-free-masses Yvdot,Yrdot=Nvdot,Nrdot
xf_rrr_oc40_m3s|$EV --oem-psi-weight 5 --oem-captive-weight 40 --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr" --oem-free-masses Yrdot=Nvdot,Nrdot
# "The thrust-loaded drift and yaw terms": xf_rrr_oc40 with the monomials T'v', T'r' (untied)
ts_r|$EV --oem-psi-weight 5 --oem-captive-weight 40 --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr Nthrustr"
ts_rv|$EV --oem-psi-weight 5 --oem-captive-weight 40 --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr Nthrustr Nthrustv"
ts_yn|$EV --oem-psi-weight 5 --oem-captive-weight 40 --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr Ythrustr Nthrustr Ythrustv Nthrustv"
ts_yv|$EV --oem-psi-weight 5 --oem-captive-weight 40 --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr Ythrustv"
ts_ynv|$EV --oem-psi-weight 5 --oem-captive-weight 40 --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr Ythrustv Nthrustv"
ts_yn_novv|$EV --oem-psi-weight 5 --oem-captive-weight 40 --terms "$EVB Yrr Nrr Yrrr Nrrr Ythrustr Nthrustr Ythrustv Nthrustv"
ts_ynv_novv|$EV --oem-psi-weight 5 --oem-captive-weight 40 --terms "$EVB Yrr Nrr Yrrr Nrrr Ythrustv Nthrustv"
ts_r_norrr|$EV --oem-psi-weight 5 --oem-captive-weight 40 --terms "$EVB Yrr Nrr Yvv Nvv Nthrustr"
ts_r_yv|$EV --oem-psi-weight 5 --oem-captive-weight 40 --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr Ythrustv Nthrustr"
ts_r_yv_norrr|$EV --oem-psi-weight 5 --oem-captive-weight 40 --terms "$EVB Yrr Nrr Yvv Nvv Ythrustv Nthrustr"
ts_r_psi3|$EV --oem-psi-weight 3 --oem-captive-weight 40 --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr Nthrustr"
ts_r_oc20|$EV --oem-psi-weight 5 --oem-captive-weight 20 --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr Nthrustr"
ts_r_oc60|$EV --oem-psi-weight 5 --oem-captive-weight 60 --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr Nthrustr"
ts_r_s30|$EV --oem-psi-weight 5 --oem-captive-weight 40 --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr Nthrustr" --oem-segment 30
ts_r_rw1|$EV --oem-psi-weight 5 --oem-captive-weight 40 --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr Nthrustr" --oem-r-weight 1
ts_r_st31|$EV --oem-psi-weight 5 --oem-captive-weight 40 --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr Nthrustr" --oem-stability-min -3.1e-5
ts_r_st25|$EV --oem-psi-weight 5 --oem-captive-weight 40 --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr Nthrustr" --oem-stability-min -2.5e-5
ts_r_m4|$EV --oem-psi-weight 5 --oem-captive-weight 40 --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr Nthrustr" --oem-free-masses Yvdot,Yrdot,Nvdot,Nrdot
ts_r_m3|$EV --oem-psi-weight 5 --oem-captive-weight 40 --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr Nthrustr" --oem-free-masses Yvdot,Yrdot,Nrdot
ts_r_m2|$EV --oem-psi-weight 5 --oem-captive-weight 40 --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr Nthrustr" --oem-free-masses Yvdot,Nrdot
ts_r_m4s|$EV --oem-psi-weight 5 --oem-captive-weight 40 --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr Nthrustr" --oem-free-masses Yvdot,Yrdot=Nvdot,Nrdot
ts_r_m3_s30|$EV --oem-psi-weight 5 --oem-captive-weight 40 --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr Nthrustr" --oem-free-masses Yvdot,Yrdot,Nrdot --oem-segment 30
ts_r_m3_s25|$EV --oem-psi-weight 5 --oem-captive-weight 40 --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr Nthrustr" --oem-free-masses Yvdot,Yrdot,Nrdot --oem-segment 25
ts_r_m3_psi7|$EV --oem-psi-weight 7 --oem-captive-weight 40 --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr Nthrustr" --oem-free-masses Yvdot,Yrdot,Nrdot
ts_r_m3_oc60|$EV --oem-psi-weight 5 --oem-captive-weight 60 --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr Nthrustr" --oem-free-masses Yvdot,Yrdot,Nrdot
ts_r_m3_yv|$EV --oem-psi-weight 5 --oem-captive-weight 40 --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr Ythrustv Nthrustr" --oem-free-masses Yvdot,Yrdot,Nrdot
ts_r_m3_psi10|$EV --oem-psi-weight 10 --oem-captive-weight 40 --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr Nthrustr" --oem-free-masses Yvdot,Yrdot,Nrdot
ts_r_m3_psi7_s25|$EV --oem-psi-weight 7 --oem-captive-weight 40 --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr Nthrustr" --oem-free-masses Yvdot,Yrdot,Nrdot --oem-segment 25
ts_r_m3_psi10_s25|$EV --oem-psi-weight 10 --oem-captive-weight 40 --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr Nthrustr" --oem-free-masses Yvdot,Yrdot,Nrdot --oem-segment 25
ts_r_m3_psi7_oc60|$EV --oem-psi-weight 7 --oem-captive-weight 60 --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr Nthrustr" --oem-free-masses Yvdot,Yrdot,Nrdot
ts_r_m3_psi15|$EV --oem-psi-weight 15 --oem-captive-weight 40 --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr Nthrustr" --oem-free-masses Yvdot,Yrdot,Nrdot
ts_r_m3_psi20|$EV --oem-psi-weight 20 --oem-captive-weight 40 --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr Nthrustr" --oem-free-masses Yvdot,Yrdot,Nrdot
ts_r_m3_psi30|$EV --oem-psi-weight 30 --oem-captive-weight 40 --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr Nthrustr" --oem-free-masses Yvdot,Yrdot,Nrdot
ts_r_m3_psi10_oc30|$EV --oem-psi-weight 10 --oem-captive-weight 30 --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr Nthrustr" --oem-free-masses Yvdot,Yrdot,Nrdot
ts_r_m3_psi12|$EV --oem-psi-weight 12 --oem-captive-weight 40 --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr Nthrustr" --oem-free-masses Yvdot,Yrdot,Nrdot
ts_r_m3_psi15_oc30|$EV --oem-psi-weight 15 --oem-captive-weight 30 --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr Nthrustr" --oem-free-masses Yvdot,Yrdot,Nrdot
ts_r_m3_psi15_oc50|$EV --oem-psi-weight 15 --oem-captive-weight 50 --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr Nthrustr" --oem-free-masses Yvdot,Yrdot,Nrdot
ts_r_m3_psi10_oc20|$EV --oem-psi-weight 10 --oem-captive-weight 20 --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr Nthrustr" --oem-free-masses Yvdot,Yrdot,Nrdot
ts_r_psi15|$EV --oem-psi-weight 15 --oem-captive-weight 40 --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr Nthrustr"
ts_r_m4s_psi15|$EV --oem-psi-weight 15 --oem-captive-weight 40 --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr Nthrustr" --oem-free-masses Yvdot,Yrdot=Nvdot,Nrdot
ts_r_m2_psi15|$EV --oem-psi-weight 15 --oem-captive-weight 40 --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr Nthrustr" --oem-free-masses Yvdot,Nrdot
ts_r_m4_psi15|$EV --oem-psi-weight 15 --oem-captive-weight 40 --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr Nthrustr" --oem-free-masses Yvdot,Yrdot,Nvdot,Nrdot
xf_rrr_m3_psi15|$EV --oem-psi-weight 15 --oem-captive-weight 40 --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr" --oem-free-masses Yvdot,Yrdot,Nrdot
ts_r_m3_nvv0_psi10|$EV --oem-psi-weight 10 --oem-captive-weight 40 --terms "$EVB Yrr Nrr Yvv Yrrr Nrrr Nthrustr" --oem-free-masses Yvdot,Yrdot,Nrdot
ts_r_m3_nvv0_psi12|$EV --oem-psi-weight 12 --oem-captive-weight 40 --terms "$EVB Yrr Nrr Yvv Yrrr Nrrr Nthrustr" --oem-free-masses Yvdot,Yrdot,Nrdot
ts_r_m3_nvv0_psi15|$EV --oem-psi-weight 15 --oem-captive-weight 40 --terms "$EVB Yrr Nrr Yvv Yrrr Nrrr Nthrustr" --oem-free-masses Yvdot,Yrdot,Nrdot
ts_r_m3_nvv0_psi20|$EV --oem-psi-weight 20 --oem-captive-weight 40 --terms "$EVB Yrr Nrr Yvv Yrrr Nrrr Nthrustr" --oem-free-masses Yvdot,Yrdot,Nrdot
ts_r_nvv0_reg|$EVR --terms "$EVB Yrr Nrr Yvv Yrrr Nrrr Nthrustr"
ts_r_psi10|$EV --oem-psi-weight 10 --oem-captive-weight 40 --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr Nthrustr"
ts_r_psi20|$EV --oem-psi-weight 20 --oem-captive-weight 40 --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr Nthrustr"
ts_r_psi30|$EV --oem-psi-weight 30 --oem-captive-weight 40 --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr Nthrustr"
ts_r_nvv0_psi15|$EV --oem-psi-weight 15 --oem-captive-weight 40 --terms "$EVB Yrr Nrr Yvv Yrrr Nrrr Nthrustr"
ts_r_nvv0_psi20|$EV --oem-psi-weight 20 --oem-captive-weight 40 --terms "$EVB Yrr Nrr Yvv Yrrr Nrrr Nthrustr"
ts_r_psi15_oc60|$EV --oem-psi-weight 15 --oem-captive-weight 60 --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr Nthrustr"
ts_r_psi40|$EV --oem-psi-weight 40 --oem-captive-weight 40 --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr Nthrustr"
ts_r_psi30_oc60|$EV --oem-psi-weight 30 --oem-captive-weight 60 --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr Nthrustr"
ts_r_psi30_oc80|$EV --oem-psi-weight 30 --oem-captive-weight 80 --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr Nthrustr"
ts_r_nvv0_psi30|$EV --oem-psi-weight 30 --oem-captive-weight 40 --terms "$EVB Yrr Nrr Yvv Yrrr Nrrr Nthrustr"
ts_r_nvv0_psi30_oc60|$EV --oem-psi-weight 30 --oem-captive-weight 60 --terms "$EVB Yrr Nrr Yvv Yrrr Nrrr Nthrustr"
ts_r_nvv0_psi40|$EV --oem-psi-weight 40 --oem-captive-weight 40 --terms "$EVB Yrr Nrr Yvv Yrrr Nrrr Nthrustr"
ts_r_psi30_oc70|$EV --oem-psi-weight 30 --oem-captive-weight 70 --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr Nthrustr"
ts_r_psi30_oc100|$EV --oem-psi-weight 30 --oem-captive-weight 100 --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr Nthrustr"
ts_r_psi30_oc120|$EV --oem-psi-weight 30 --oem-captive-weight 120 --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr Nthrustr"
ts_r_psi20_oc80|$EV --oem-psi-weight 20 --oem-captive-weight 80 --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr Nthrustr"
ts_r_psi40_oc80|$EV --oem-psi-weight 40 --oem-captive-weight 80 --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr Nthrustr"
ts_r_psi30_oc140|$EV --oem-psi-weight 30 --oem-captive-weight 140 --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr Nthrustr"
ts_r_psi30_oc160|$EV --oem-psi-weight 30 --oem-captive-weight 160 --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr Nthrustr"
ts_r_psi25_oc120|$EV --oem-psi-weight 25 --oem-captive-weight 120 --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr Nthrustr"
ts_r_psi35_oc120|$EV --oem-psi-weight 35 --oem-captive-weight 120 --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr Nthrustr"
ts_r_psi40_oc120|$EV --oem-psi-weight 40 --oem-captive-weight 120 --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr Nthrustr"
ts_r_psi35_oc100|$EV --oem-psi-weight 35 --oem-captive-weight 100 --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr Nthrustr"
ts_r_psi35_oc140|$EV --oem-psi-weight 35 --oem-captive-weight 140 --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr Nthrustr"
ts_r_reg|$EVR --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr Nthrustr"
ts_rv_reg|$EVR --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr Nthrustr Nthrustv"
ts_yn_reg|$EVR --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr Ythrustr Nthrustr Ythrustv Nthrustv"
ts_r_yv_reg|$EVR --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr Ythrustv Nthrustr"
ts_yv_reg|$EVR --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr Ythrustv"
ts_ynv_reg|$EVR --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr Ythrustv Nthrustv"
LIST
}

val() { awk -v n="$1" '$1 == n { print $2 }' "$2"; }
if [ "${1:-}" = --drift ]; then
    [ $# -ge 3 ] || { echo "usage: scripts/kvlcc2_cv.sh --drift NAME RUN..." >&2; exit 2; }
    name=$2; shift 2
    opts=$(candidates | awk -F'|' -v n="$name" '$1 == n { sub(/^[^|]*\|/, ""); print; exit }')
    [ -n "$opts" ] || { echo "kvlcc2_cv.sh: no candidate $name" >&2; exit 2; }
    D=$OUT/drift
    mkdir -p "$D"
    printf "%-26s %-10s %8s %9s %10s %11s\n" candidate run rmse_m dpsi_end dr_mean C_prime
    for held in "$@"; do
        [ -f "$K/$held.csv" ] || { echo "kvlcc2_cv.sh: no run $K/$held.csv" >&2; exit 2; }
        train=$(ls $K/Z_*.csv | grep -v "/$held.csv\$" | tr '\n' ' ')
        eval "$VMM identify --ship $SHIP $opts $train --out $D/$name.$held.params" > "$D/$name.$held.log" 2>&1
        dship=$(echo "$opts" | sed -n 's/.*--ship \([^ ]*\).*/\1/p')   # a candidate's own ship, if any
        $VMM simulate --ship ${dship:-$SHIP} --params $D/$name.$held.params --manoeuvre replay:$K/$held.csv \
            --out $D/$name.$held.replay.csv > /dev/null 2>&1
        C=$(sed -n "s/.*course-stability criterion C' \([^ ]*\).*/\1/p" "$D/$name.$held.log" | head -1)
        # measured and replayed rows side by side (the replay is at the run's sample times)
        paste -d, "$K/$held.csv" "$D/$name.$held.replay.csv" | awk -F, -v name="$name" -v held="$held" -v C="${C:-none}" '
            NR == 1 { for (i = 1; i <= NF; i++) { if (!($i in c1)) c1[$i] = i; else c2[$i] = i } next }
            { pi = 3.14159265358979324
              dx = $(c1["x0"]) - $(c2["x0"]); dy = $(c1["y0"]) - $(c2["y0"]); e2 += dx * dx + dy * dy
              d = $(c2["psi"]) - $(c1["psi"]); d = d - 2 * pi * int((d + pi) / (2 * pi) + (d + pi < 0 ? -1 : 0))
              dr += $(c2["r"]) - $(c1["r"]); n++ }
            END { printf "%-26s %-10s %8.2f %9.2f %10.4f %11s\n", name, held, sqrt(e2 / n), d * 180 / pi,
                  dr / n * 180 / pi, C }'
    done
    exit 0
fi
printf "%-26s %9s %9s %9s %8s %8s %8s %8s %8s %8s %8s\n" candidate os_max os_rep_max rmse_med Z35_rmse \
    capX capY capN TD35p TD35s AD35p
candidates | while IFS='|' read -r name opts; do
    if [ $# -gt 0 ]; then
        keep=0; for w in "$@"; do [ "$w" = "$name" ] && keep=1; done
        [ $keep = 1 ] || continue
    fi
    eval "timeout ${CV_TIMEOUT:-3600} $VMM cv --ship $SHIP $opts $RUNS --out $OUT/$name.params" > "$OUT/$name.cv" 2>&1 || { echo "$name: cv failed (see $OUT/$name.cv)"; continue; }
    cship=$(echo "$opts" | sed -n 's/.*--ship \([^ ]*\).*/\1/p')   # a candidate's own ship, if any
    cship=${cship:-$SHIP}
    $VMM captive --ship $cship --params $OUT/$name.params $CAP --open-water $OW --no-table > "$OUT/$name.captive" 2>&1 || true
    for side in 35 -35; do
        timeout 30 $VMM predict --ship $cship --params $OUT/$name.params --manoeuvre turning:$side --speed 1.18 --rev 10.3 \
            --rudder-rate 16 > "$OUT/$name.turn$side" 2>&1 || true
    done
    z35=$(awk '$1 ~ /Z_35_05.csv$/ { print $2 }' "$OUT/$name.cv")
    printf "%-26s %9s %9s %9s %8s %8.4s %8.4s %8.4s %8s %8s %8s\n" "$name" \
        "$(val cv_overshoot_max_error_deg $OUT/$name.cv)" "$(val cv_overshoot_replay_max_error_deg $OUT/$name.cv)" \
        "$(val cv_position_rmse_median_m $OUT/$name.cv)" "$z35" \
        "$(val rms_error_X_rel $OUT/$name.captive)" "$(val rms_error_Y_rel $OUT/$name.captive)" \
        "$(val rms_error_N_rel $OUT/$name.captive)" \
        "$(val tactical_diameter $OUT/$name.turn35)" "$(val tactical_diameter $OUT/$name.turn-35)" \
        "$(val advance $OUT/$name.turn35)"
done
