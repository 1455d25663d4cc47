#!/bin/sh
# scripts/kvlcc2_lag.sh -- the rudder-lag experiment of docs/kvlcc2-study.md without a code
# change: every converted HSVA run's delta column is replaced by delta(t - tau) (linear
# interpolation in the run's time column; the first tau seconds keep the first value), then
# vmm cv runs the given procedure on the shifted runs. Needs `make kvlcc2` first.
#   scripts/kvlcc2_lag.sh NAME "TAUS" [identify options]   e.g.  baseline "0 0.2 0.4" --covariances kvlcc2 --thrust-from-rev
# Prints one line per tau: tau, closed-loop and replay max overshoot error, median RMSE, Z_35_05 RMSE;
# cv details in build/kvlcc2/lag/NAME_TAU.cv.
set -eu
VMM=${VMM:-build/vmm}
K=${KVLCC2_OUT:-build/kvlcc2}
name=$1; taus=$2; shift 2
OUT=$K/lag
mkdir -p "$OUT"
val() { awk -v n="$1" '$1 == n { print $2 }' "$2"; }
for tau in $taus; do
    D=$OUT/runs_$tau
    mkdir -p "$D"
    for f in "$K"/Z_*.csv; do
        [ -f "$D/$(basename "$f")" ] && continue
        awk -F, -v tau="$tau" 'BEGIN { OFS = "," }
            NR == 1 { for (j = 1; j <= NF; j++) { if ($j == "time") jt = j; if ($j == "delta") jd = j }
                      print; next }
            { n++; line[n] = $0; t[n] = $jt + 0; d[n] = $jd + 0 }
            END { k = 1
                  for (i = 1; i <= n; i++) {
                      ts = t[i] - tau
                      if (ts <= t[1]) v = d[1]
                      else { while (k < n && t[k + 1] < ts) k++
                             v = d[k] + (d[k + 1] - d[k]) * (ts - t[k]) / (t[k + 1] - t[k]) }
                      split(line[i], a, ","); a[jd] = sprintf("%.17g", v)
                      s = a[1]; for (j = 2; j <= length(a); j++) s = s "," a[j]; print s } }' "$f" > "$D/$(basename "$f")"
    done
    RUNS=$(ls "$D"/Z_*.csv | tr '\n' ' ')
    cv=$OUT/${name}_$tau.cv
    "$VMM" cv --ship "$K/kvlcc2.ship" "$@" $RUNS --out "$OUT/${name}_$tau.params" > "$cv" 2>&1 || { echo "$name $tau: cv failed ($cv)"; continue; }
    z35=$(awk '/Z_35_05/ { print $2; exit }' "$cv")
    printf "%-16s %5s %8s %8s %8s %8s\n" "$name" "$tau" "$(val cv_overshoot_max_error_deg "$cv")" \
        "$(val cv_overshoot_replay_max_error_deg "$cv")" "$(val cv_position_rmse_median_m "$cv")" "$z35"
done
