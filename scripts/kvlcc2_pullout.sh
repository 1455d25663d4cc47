#!/bin/sh
# scripts/kvlcc2_pullout.sh -- course stability of KVLCC2 models by the pull-out manoeuvre
# (Burcher; ITTC 7.5-04-02-01): from a steady turn the rudder returns to midships and the yaw
# rate is watched. A course-stable ship's yaw rate decays to 0 after turns to either side; an
# unstable one keeps a residual yaw rate (the height of its spiral loop).
#   scripts/kvlcc2_pullout.sh [PARAMS...]   (default: best.params, mavmm.params of make kvlcc2
#                                            and the published MAVMM)
# Each model: rudder +-RUDDER deg (default 20) at 16 deg/s from t = 5 s to T_ON (default 150 s),
# then back to 0 and held for T_OFF s (default 600 s), constant rev 10.3 1/s from 1.18 m/s
# (the HSVA approach), by vmm simulate --manoeuvre replay: (CVODE). Prints per side the yaw rate
# at the end of the turn (r_turn) and the residual at the end (r_end) in deg/s, r_end/r_turn,
# and the time for |r| to fall below 10 % of r_turn after the rudder is back (t10, s).
set -eu
VMM=${VMM:-build/vmm}
K=${KVLCC2_OUT:-build/kvlcc2}
SHIP=${SHIP:-$K/kvlcc2.ship}
RUDDER=${RUDDER:-20}
T_ON=${T_ON:-150}
T_OFF=${T_OFF:-600}
TMP=${TMPDIR:-/tmp}/kvlcc2_pullout.$$
mkdir -p "$TMP"
trap 'rm -rf "$TMP"' EXIT
[ $# -gt 0 ] || set -- "$K/best.params" "$K/mavmm.params" data/kvlcc2_mavmm.params
printf "%-34s %5s %9s %9s %9s %7s\n" model side r_turn r_end ratio t10
for p in "$@"; do
    ship=$SHIP
    case $p in data/*) ship=data/kvlcc2.ship ;; esac
    for side in 1 -1; do
        # the controls: the rudder ramps at 16 deg/s; psi, x0, y0 only for the initial state
        awk -v s=$side -v a=$RUDDER -v ton=$T_ON -v toff=$T_OFF 'BEGIN {
            pi = atan2(0, -1); print "time,x0,y0,psi,u,v,r,delta,rev"
            for (t = 0; t <= ton + toff + 1e-9; t += 0.5) {
                d = 0
                if (t > 5) d = (t - 5) * 16; if (d > a) d = a
                if (t > ton) { d = a - (t - ton) * 16; if (d < 0) d = 0 }
                printf "%.1f,0,0,0,1.18,0,0,%.9f,10.3\n", t, s * d * pi / 180
            } }' > "$TMP/pull.csv"
        if ! $VMM simulate --ship "$ship" --params "$p" --manoeuvre "replay:$TMP/pull.csv" --out "$TMP/tr.csv" \
            > "$TMP/log" 2>&1; then
            printf "%-34s %5s   simulation failed: %s\n" "$(basename "$p")" "$side" "$(tail -n 1 "$TMP/log")"
            continue
        fi
        awk -F, -v ton=$T_ON -v name="$(basename "$p")" -v side=$side 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
            { t = $c["time"]; r = $c["r"] * 180 / atan2(0, -1)
              if (t <= ton) rt = r
              if (t > ton + 2 && t10 == "" && (r < 0 ? -r : r) < 0.1 * (rt < 0 ? -rt : rt)) t10 = t - ton
              re = r }
            END { printf "%-34s %5s %9.4f %9.4f %9.3f %7s\n", name, (side > 0 ? "port" : "stbd"), rt, re, re / rt,
                         t10 == "" ? "never" : sprintf("%.0f", t10) }' "$TMP/tr.csv"
    done
done
