#!/bin/sh
# scripts/kvlcc2_lag.sh -- the rudder-lag study of docs/kvlcc2-study.md ("Rudder lag and the
# tank's reversal"). Needs `make kvlcc2` first (the converted runs in build/kvlcc2).
#   scripts/kvlcc2_lag.sh cv    NAME "TAUS" [identify/cv options]
#       vmm cv --rudder-delay TAU (the model's rudder_delay: identification, replay and the
#       closed-loop zigzag all use delta(t - TAU)) for every TAU; one line per TAU: closed-loop
#       and replay max overshoot error [deg], median and Z_35_05 held-out RMSE [m].
#   scripts/kvlcc2_lag.sh r2    NAME "TAUS" [identify options]
#       the 1-D search on the regression's fit: vmm identify --rudder-delay TAU on all 13 runs,
#       the force R^2 per dof for every TAU.
#   scripts/kvlcc2_lag.sh shift NAME "TAUS" [identify/cv options]
#       no model delay: every run's delta column replaced by delta(t - TAU) (linear
#       interpolation in time; the first TAU seconds keep the first value), then vmm cv (the
#       closed-loop zigzag then reverses without the delay: only the replay is consistent).
# Details in build/kvlcc2/lag/MODE_NAME_TAU.*; e.g.
#   scripts/kvlcc2_lag.sh cv baseline "0 0.2 0.4 0.6" --covariances kvlcc2 --thrust-from-rev
set -eu
VMM=${VMM:-build/vmm}
K=${KVLCC2_OUT:-build/kvlcc2}
[ $# -ge 3 ] || { echo "usage: scripts/kvlcc2_lag.sh cv|r2|shift NAME \"TAUS\" [options]" >&2; exit 2; }
mode=$1; name=$2; taus=$3; shift 3
OUT=$K/lag
mkdir -p "$OUT"
[ -f "$K/kvlcc2.ship" ] || { echo "kvlcc2_lag.sh: $K/kvlcc2.ship missing: run make kvlcc2 first" >&2; exit 1; }
val() { awk -v n="$1" '$1 == n { print $2 }' "$2"; }
row() { # TAU CVFILE
    z35=$(awk '/Z_35_05/ { print $2; exit }' "$2")
    printf "%-16s %5s %8s %8s %8s %8s\n" "$name" "$1" "$(val cv_overshoot_max_error_deg "$2")" \
        "$(val cv_overshoot_replay_max_error_deg "$2")" "$(val cv_position_rmse_median_m "$2")" "$z35"
}
printf "%-16s %5s %8s %8s %8s %8s\n" "# $mode" tau os_max os_rep rmse_med Z35
for tau in $taus; do
    base=$OUT/${mode}_${name}_$tau
    case $mode in
    cv)
        "$VMM" cv --ship "$K/kvlcc2.ship" "$@" --rudder-delay "$tau" "$K"/Z_*.csv > "$base.cv" 2>&1 ||
            { echo "$name $tau: cv failed ($base.cv)"; continue; }
        row "$tau" "$base.cv" ;;
    r2)
        "$VMM" identify --ship "$K/kvlcc2.ship" "$@" --rudder-delay "$tau" "$K"/Z_*.csv --out "$base.params" \
            > "$base.log" 2>&1 || { echo "$name $tau: identify failed ($base.log)"; continue; }
        printf "%-16s %5s %s\n" "$name" "$tau" "$(grep -o 'R^2.*' "$base.log")" ;;
    shift)
        D=$OUT/runs_$tau
        mkdir -p "$D"
        for f in "$K"/Z_*.csv; do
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
                          m = split(line[i], a, ","); a[jd] = sprintf("%.17g", v)
                          s = a[1]; for (j = 2; j <= m; j++) s = s "," a[j]; print s } }' "$f" > "$D/$(basename "$f")"
        done
        "$VMM" cv --ship "$K/kvlcc2.ship" "$@" "$D"/Z_*.csv > "$base.cv" 2>&1 ||
            { echo "$name $tau: cv failed ($base.cv)"; continue; }
        row "$tau" "$base.cv" ;;
    *) echo "kvlcc2_lag.sh: mode '$mode': expected cv, r2 or shift" >&2; exit 2 ;;
    esac
done
