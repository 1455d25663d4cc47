#!/bin/sh
# scripts/kvlcc2_best.sh -- the end of `make kvlcc2`: the captive-force errors (vmm captive) of
# every model the job made and of the published one, the recommended procedure's model
# (docs/kvlcc2-study.md: chosen by leave-one-run-out cross-validation, scripts/kvlcc2_cv.sh)
# written to build/kvlcc2/best.params, and the +-35 deg turning circles of best.params with
# their spread across the candidate procedures (an indicator of extrapolation risk: every
# 35 deg circle is outside the zigzags' envelope, |beta| <= 13 deg).
#   scripts/kvlcc2_best.sh OUT_DIR CAPTIVE_DIR
set -eu
VMM=${VMM:-build/vmm}
K=${1:-build/kvlcc2}
CAPTIVE_DIR=${2:-data/kvlcc2/captive}
CAP=$CAPTIVE_DIR/captive.csv
OW=$CAPTIVE_DIR/open_water_characteristics_captive.csv
SHIP=$K/kvlcc2.ship
RUNS=$(ls $K/Z_*.csv | tr '\n' ' ')
if [ ! -f "$CAP" ]; then
    echo "make kvlcc2: no captive data in $CAPTIVE_DIR (captive.csv): captive errors and best.params skipped" >&2
    exit 0
fi
MAVMM="Xu Xuu Xrr Xvr Xdeltadelta Yv Yr Yu Yur Ythrust Nv Nr Nu Nur Ndelta Nthrustdelta Nthrust Nvvdelta"
XF="$MAVMM Yvvv Nvvv Xvv"
XF2="$XF Yvvr Yvrr Nvvr Nvrr"
HYB="--captive $CAP --captive-open-water $OW"
BASE="--covariances kvlcc2 --thrust-from-rev"
# the prediction conditions of make kvlcc2 (KVLCC2_PREDICT of mk/kvlcc2.mk)
PRED=${VMM_KVLCC2_PREDICT:---speed 1.18 --rev 10.3 --rudder-rate 16 --integrator cvode}
XFRD="$XF Nvdeltadelta Nrdeltadelta Nrrdelta Nvrdelta Ndeltadeltadelta"
# the recommended procedure (docs/kvlcc2-study.md, "Why best = ts_r_psi35_oc140"): cross-flow
# MAVMM with the rudder-inflow coupling N_rdeltadelta (Y_rdeltadelta tied: the rudder's
# yaw-rate-induced drift at large rudder angles), the even-degree (port/starboard asymmetric)
# terms Yrr Nrr Yvv Nvv of a single-screw ship, the cubic yaw-rate terms Yrrr Nrrr and the
# thrust-loaded yaw damping Nthrustr (N_thrustr T' r': the slipstream's part of the yaw damping,
# which grows as the ship slows at constant rev; with it the held-out Z_35_05 reaches 4.30 deg/s
# at the second reversal, measured 4.29, where every model without it stayed at 3.78-3.96),
# hybrid with the captive tests at weight 10, rudder_delay 0 (scripts/kvlcc2_lag.sh, "Rudder lag
# and the tank's reversal"), then the hybrid output error over 20 s segments: no coefficient
# prior (weight 0), N_rdot estimated with the coefficients, the heading residuals weighted 35
# times their sigma's (--oem-psi-weight 35: the overshoots are a heading quantity; with N_thrustr
# the heading weight improves the held-out tracks too) and the captive rows at weight 140 in the
# output error's objective (--oem-captive-weight 140; the regression keeps 10): the heading pulls
# N_vv negative and N_rr towards 0, the captive rows pull N_vv positive and N_rr negative. Chosen
# by the study's ranking (every target met, then the smallest held-out overshoot error, errors
# within 0.05 deg a tie decided by the median RMSE; set aside: N_rr >= 0, |N_vv| >= 1e-4, a mass
# of the wrong sign, a sign change) over a grid of heading weights 5..40 and captive weights
# 40..160: each held-out overshoot within 1.5 deg (max 1.08), held-out Z_35_05 2.78 m, captive
# Y' N' 0.040 / 0.055, the output error converged without a sign change and better than its own
# regression on every cross-validated measure; N_vv +0.09e-3 is near the captive bound (at
# heading weight 30 the captive weight 140 gives +0.11e-3, outside; 160 at 35 is not measured). The choice among some 280 candidates on the same 13 folds is
# optimistic. The AVMM holds 24 Y/N monomials and a model at most 24, so the even terms make it a
# custom model: the earlier bests' terms in the AVMM's order, filtered with itself.
BEST_NAME=ts_r_psi35_oc140
EVB="Xu Xuu Xvv Xrr Xvr Xdeltadelta Xthrust Yv Nv Yr Nr Yvvv Nvvv Yur Nur Ndelta Nvvdelta Nrdeltadelta Nthrustdelta Ythrust Nthrust Yu Nu"
BEST="$BASE --model custom --filter-model custom --terms \"$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr Nthrustr\" $HYB --captive-weight 10 --output-error --oem-prior-weight 0 --oem-segment 20 --oem-free-masses Nrdot --oem-psi-weight 35 --oem-captive-weight 140"

cap() { # NAME SHIP PARAMS
    $VMM captive --ship "$2" --params "$3" "$CAP" --open-water "$OW" --no-table |
        awk -v n="$1" '{ v[$1] = $2 } END { printf "  %-46s X %.4f  Y %.4f  N %.4f\n", n, v["rms_error_X_rel"], v["rms_error_Y_rel"], v["rms_error_N_rel"] }'
}
mkdir -p "$K/candidates"
# the recommended model in the background (its output error takes most of the time), the
# candidates meanwhile
# (stdout and stderr to separate files, joined after: the report's stdout is block-buffered into a
# file, and a warning on stderr would otherwise land inside one of its lines)
idlog_eval() { # LOG CMDLINE
    eval "$2" > "$1.out" 2> "$1.err" && rc=0 || rc=$?
    cat "$1.out" "$1.err" > "$1"; rm -f "$1.out" "$1.err"; return $rc
}
idlog_eval "$K/best.log" "$VMM identify --ship $SHIP $BEST $RUNS --out $K/best.params" &
best_pid=$!
# other candidate procedures of the study, for the spread of the extrapolated circles
while IFS='|' read -r name opts; do
    idlog_eval "$K/candidates/$name.log" "$VMM identify --ship $SHIP $opts $RUNS --out $K/candidates/$name.params" ||
        echo "  ($name: identification failed, see $K/candidates/$name.log)"
done <<LIST
hybrid_w100|$BASE $HYB --captive-weight 100
xflow_hyb_w30|$BASE --model avmm --terms "$XF" $HYB --captive-weight 30
xflow|$BASE --model avmm --terms "$XF"
xflow_hyb_w100|$BASE --model avmm --terms "$XF" $HYB --captive-weight 100
xflow2_hyb_w100|$BASE --model avmm --terms "$XF2" $HYB --captive-weight 100
xflow_rd_hyb_w100|$BASE --model avmm --terms "$XFRD" $HYB --captive-weight 100
rdr_w10_hoem|$BASE --model avmm --terms "$XF Nrdeltadelta" $HYB --captive-weight 10 --output-error --oem-prior-weight 0 --oem-segment 20 --oem-free-masses Nrdot
ev_ynrr_ynvv|$BASE --model custom --filter-model custom --terms "$EVB Yrr Nrr Yvv Nvv" $HYB --captive-weight 10 --output-error --oem-prior-weight 0 --oem-segment 20 --oem-free-masses Nrdot
ev_ynrr_ynvv_psi5_oc30|$BASE --model custom --filter-model custom --terms "$EVB Yrr Nrr Yvv Nvv" $HYB --captive-weight 10 --output-error --oem-prior-weight 0 --oem-segment 20 --oem-free-masses Nrdot --oem-psi-weight 5 --oem-captive-weight 30
xf_rrr|$BASE --model custom --filter-model custom --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr" $HYB --captive-weight 10 --output-error --oem-prior-weight 0 --oem-segment 20 --oem-free-masses Nrdot --oem-psi-weight 5 --oem-captive-weight 30
xf_rrr_oc40|$BASE --model custom --filter-model custom --terms "$EVB Yrr Nrr Yvv Nvv Yrrr Nrrr" $HYB --captive-weight 10 --output-error --oem-prior-weight 0 --oem-segment 20 --oem-free-masses Nrdot --oem-psi-weight 5 --oem-captive-weight 40
LIST
if ! wait $best_pid; then
    echo "make kvlcc2: the identification of best.params failed:" >&2
    tail -n 5 "$K/best.log" >&2
    exit 1
fi
echo
grep '^# output-error converged\|^# output error: residual weights\|^# hybrid output error\|^# output error: added\|^# output error: course' "$K/best.log" | sed 's/^# /best.params: /' || true
echo
echo "Captive forces (81 static tests of $CAP), RMS error over RMS measured:"
cap "published MAVMM (data/)" data/kvlcc2.ship data/kvlcc2_mavmm.params
cap "training MAVMM (12 runs)" "$K/train.ship" "$K/train_mavmm.params"
cap "final MAVMM (13 runs, mavmm.params)" "$SHIP" "$K/mavmm.params"
cap "best: $BEST_NAME (best.params)" "$SHIP" "$K/best.params"
for p in "$K"/candidates/*.params; do cap "candidate $(basename "$p" .params)" "$SHIP" "$p"; done

turn() { # PARAMS SIDE -> "advance tactical_diameter"
    timeout 30 $VMM predict --ship "$SHIP" --params "$1" --manoeuvre "turning:$2" $PRED 2>/dev/null |
        awk '$2 != "not_reached" { v[$1] = $2 } END { printf "%s %s\n", v["advance"] == "" ? "nan" : v["advance"], v["tactical_diameter"] == "" ? "nan" : v["tactical_diameter"] }'
}
echo
echo "35 deg turning circles [m], vmm predict $PRED:"
rm -f "$K/candidates/turns"
for p in "$K/best.params" "$K/mavmm.params" "$K"/candidates/*.params; do
    name=$(basename "$p" .params)
    set -- $(turn "$p" 35) $(turn "$p" -35)
    printf "  %-22s port: advance %6.2f  tactical diameter %6.2f   stbd: advance %6.2f  tactical diameter %6.2f\n" \
        "$name" "$1" "$2" "$3" "$4"
    echo "$1 $2 $3 $4" >> "$K/candidates/turns"
done
awk '$1 != "nan" && $2 != "nan" && $3 != "nan" && $4 != "nan" {
         if (!n++) for (i = 1; i <= 4; i++) lo[i] = hi[i] = $i
         for (i = 1; i <= 4; i++) { if ($i < lo[i]) lo[i] = $i; if ($i > hi[i]) hi[i] = $i } }
     END { printf "  spread across %d models: port advance %.2f..%.2f, tactical diameter %.2f..%.2f; stbd advance %.2f..%.2f, tactical diameter %.2f..%.2f m\n",
                  n, lo[1], hi[1], lo[2], hi[2], lo[3], hi[3], lo[4], hi[4] }' "$K/candidates/turns"
rm -f "$K/candidates/turns"
echo
echo "Course stability, pull-out from a 20 deg turn (scripts/kvlcc2_pullout.sh; yaw rate [deg/s] at the"
echo "end of the turn and 600 s after the rudder is back at 0):"
VMM=$VMM KVLCC2_OUT=$K SHIP=$SHIP scripts/kvlcc2_pullout.sh "$K/best.params" "$K/mavmm.params" data/kvlcc2_mavmm.params |
    sed 's/^/  /'
echo "wrote $K/best.params ($BEST_NAME; mavmm.params stays the plain MAVMM)"
