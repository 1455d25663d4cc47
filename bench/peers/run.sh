#!/bin/sh
# bench/peers/run.sh -- the peer comparison of `make bench-peers` (never part of make check).
# Runs the C pipeline (bench_ekf's filter_run_us_per_sample) and the numpy peer
# (bench/peers/ekf_peer.py) on the same simulated wPCC 20/20 zigzag (5001 samples, 100 Hz),
# checks that both give the same smoothed states, and prints both times and their ratio.
# The peer's packages go into bench/peers/.venv (pip from PyPI, created on first use).
# Usage: sh bench/peers/run.sh BUILD_DIR   (run from the project root)
set -eu
build=${1:-build}
here=bench/peers
venv=$here/.venv
out=$build/peers
mkdir -p "$out"
if [ ! -x "$venv/bin/python" ]; then
    echo "bench-peers: creating $venv and installing $(tr '\n' ' ' < $here/requirements.txt)" >&2
    python3 -m venv "$venv"
    "$venv/bin/pip" install --quiet -r "$here/requirements.txt"
fi
c_line=$("$build/bench/bench_ekf" --write-run "$out/run.csv" | grep '^filter_run_us_per_sample')
echo "c_$c_line"
"$build/vmm" filter --ship data/wpcc.ship --params data/wpcc_mavmm.params "$out/run.csv" \
    --out "$out/c_out.csv" --n-init 20 2>/dev/null
py_out=$("$venv/bin/python" $here/ekf_peer.py data/wpcc.ship data/wpcc_mavmm.params "$out/run.csv" \
    --n-init 20 --compare "$out/c_out.csv" --repeat 3)
echo "$py_out"
echo "$c_line" "$py_out" | awk '
    $1 == "filter_run_us_per_sample" { c = $2 }
    { for (i = 1; i <= NF; i++) if ($i == "peer_numpy_filter_run_us_per_sample") p = $(i + 1)
      for (i = 1; i <= NF; i++) if ($i == "peer_max_abs_diff_state") d = $(i + 1) }
    END {
        printf "peer_ratio_numpy_over_c %.1f x\n", p / c
        if (d + 0 > 1e-8) { printf "bench-peers: the peer disagrees with vmm filter (%s)\n", d; exit 1 }
    }'
