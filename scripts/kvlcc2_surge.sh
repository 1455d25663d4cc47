#!/bin/sh
# scripts/kvlcc2_surge.sh -- the speed loss of a candidate's held-out closed-loop zigzags
# (docs/kvlcc2-study.md, "The speed loss, the X terms and run weights in the regression"):
# for each RUN (e.g. Z_35_05) the model identified without it (scripts/kvlcc2_cv.sh --drift
# NAME RUN: vmm identify with NAME's options) simulates the run's zigzag the way vmm cv does
# (vmm simulate: the run's rudder and trigger, approach speed = mean U before execute (at least
# the first second), mean rev, the first reversal's rudder rate, the run's measured reaction
# from vmm cv's react_s column), and one line per event compares measured / predicted: the
# rudder reversals (the rudder leaves its plateau by 0.5 deg) and the overshoot peaks (the yaw
# rate's sign change after a reversal): time after execute [s], u [m/s], r [deg/s], thrust [N],
# T' = T / (0.5 rho L^2 U^2) and the heading from the approach [deg]. Needs make kvlcc2 and
# scripts/kvlcc2_cv.sh ev_ynrr_ynvv_psi5_oc30 first (its .cv gives the reactions).
#   scripts/kvlcc2_surge.sh NAME RUN...
set -eu
VMM=${VMM:-build/vmm}
K=${KVLCC2_OUT:-build/kvlcc2}
[ $# -ge 2 ] || { echo "usage: scripts/kvlcc2_surge.sh NAME RUN..." >&2; exit 2; }
NAME=$1; shift
D=$K/study/drift
CV=$K/study/ev_ynrr_ynvv_psi5_oc30.cv
[ -f "$CV" ] || { echo "kvlcc2_surge.sh: $CV missing: run scripts/kvlcc2_cv.sh ev_ynrr_ynvv_psi5_oc30 first" >&2; exit 1; }
L=$(awk '$1 == "L" { print $2 }' $K/kvlcc2.ship); RHO=$(awk '$1 == "rho" { print $2 }' $K/kvlcc2.ship)
# the events of a zigzag series (a run file or vmm simulate's output)
EV='BEGIN { FS = ","; pi = 3.14159265358979324; d5 = 0.5 * pi / 180 }
NR == 1 { for (i = 1; i <= NF; i++) if (!($i in c)) c[$i] = i; next }
{ t = $(c["time"]); d = $(c["delta"]); u = $(c["u"]); v = $(c["v"]); r = $(c["r"]); T = $(c["thrust"]); p = $(c["psi"])
  U = sqrt(u * u + v * v)
  if (!ex) { if (d > d5 || d < -d5) { ex = 1; side = d > 0 ? 1 : -1; t0 = t; psi0 = lastp; peak = 0 } else { lastp = p; next } }
  x = side * d; if (x > peak) peak = x
  if (peak > 4 * d5 && x < peak - d5 && nrev < 3) { nrev++; side = -side; peak = 0; want = 1; rs = r > 0 ? 1 : -1; ev("rev" nrev) }
  if (want && r * rs < 0) { want = 0; ev("pk" nrev) } }
function ev(k) { printf "%s %.2f %.4f %.3f %.2f %.6f %.2f\n", k, t - t0, u, r * 180 / pi, T, T / (0.5 * rho * L * L * U * U), (p - psi0) * 180 / pi }'
mkdir -p "$D"
for run in "$@"; do
    [ -f "$K/$run.csv" ] || { echo "kvlcc2_surge.sh: no run $K/$run.csv" >&2; exit 2; }
    P=$D/$NAME.$run.params
    [ -f "$P" ] || scripts/kvlcc2_cv.sh --drift "$NAME" "$run" > /dev/null
    line=$(grep " $K/$run.csv " "$CV")
    man=$(echo "$line" | awk '{ print $4 }'); react=$(echo "$line" | awk '{ print $NF }')
    R=${man%%/*}; rest=${man#*/}; TR=${rest%@*}
    set -- $(awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) if (!($i in c)) c[$i] = i; next }
        { n++; T[n] = $(c["time"]); Dl[n] = $(c["delta"]); u = $(c["u"]); v = $(c["v"]); Us[n] = sqrt(u * u + v * v); Rv[n] = $(c["rev"]) }
        END { pi = 3.14159265358979324; d5 = 0.5 * pi / 180
              for (i = 1; i <= n && Dl[i] <= d5 && Dl[i] >= -d5; i++) {}
              i0 = i; s = Dl[i0] > 0 ? 1 : -1; pk = 0
              for (i = i0; i <= n; i++) { x = s * Dl[i]; if (x > pk) pk = x; if (x < pk - d5) break }
              for (k = i; k <= n && s * Dl[k] > -(pk - d5); k++) {}
              rate = s * (Dl[i - 1] - Dl[k]) / (T[k] - T[i - 1]) * 180 / pi
              for (k = 1; k <= n && (k < i0 || T[k] - T[1] < 1.0); k++) { su += Us[k]; sr += Rv[k]; m++ }
              printf "%d %.10g %.10g %.10g\n", s, su / m, sr / m, rate }' "$K/$run.csv")
    A=$(awk -v s="$1" -v r="$R" 'BEGIN { print s * r }')
    O="--ship $K/kvlcc2.ship --params $P --manoeuvre zigzag:$A/$TR --speed $2 --rev $3 --rudder-rate $4 --reaction $react"
    $VMM simulate $O --dt 0.05 --duration 80 --out "$D/$NAME.$run.zigzag.csv" > /dev/null
    echo "== $NAME $run zigzag:$A/$TR U0 $(printf %.4f "$2") rev $3 rudder rate $(printf %.2f "$4") reaction $react:" \
        "$($VMM predict $O 2>/dev/null | awk '$1 ~ /overshoot$/ { printf "%s %.2f ", $1, $2 }')"
    awk -v L="$L" -v rho="$RHO" "$EV" "$K/$run.csv" > "$D/$NAME.$run.ev_meas"
    awk -v L="$L" -v rho="$RHO" "$EV" "$D/$NAME.$run.zigzag.csv" > "$D/$NAME.$run.ev_pred"
    paste -d' ' "$D/$NAME.$run.ev_meas" "$D/$NAME.$run.ev_pred" | awk '$1 == $8 {
        printf "%-5s t %6.2f/%6.2f  u %.3f/%.3f (%+.1f%%)  r %6.3f/%6.3f  T %5.1f/%5.1f  T%s*1e3 %.3f/%.3f (%+.1f%%)  psi %6.2f/%6.2f\n",
            $1, $2, $9, $3, $10, ($10 / $3 - 1) * 100, $4, $11, $5, $12, "'"'"'", $6 * 1e3, $13 * 1e3, ($13 / $6 - 1) * 100, $7, $14 }'
done
