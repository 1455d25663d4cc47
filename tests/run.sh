#!/bin/sh
# tests/run.sh [-j N] TEST...   Runs CMocka test binaries from the project root, N at a time
# (default: nproc). Each test's stdout and stderr (CMocka's summary is on stderr) go to TEST.log
# beside the binary; the logs are printed whole, in the order given, and one closing line
# "tests: N passed, N failed" follows (before it: the sum of the tests' own run times and the
# wall time). A test runs with VMM set to the vmm program of its own tree (build/tests/test_x ->
# build/vmm, build/asan/tests/test_x -> build/asan/vmm) unless VMM is set already.
# Exit status 0 when every test passed.
now() { date +%s.%N 2>/dev/null || date +%s; }
jobs=$(nproc 2>/dev/null || echo 2)
if [ "${1:-}" = -j ]; then jobs=$2; shift 2; fi
[ $# -gt 0 ] || { echo "usage: sh tests/run.sh [-j N] TEST..." >&2; exit 2; }
start=$(now)
# Start order: the longest first (by the run time in a previous TEST.rc; without one, sanitizer
# builds first), so that a slow test does not start last; the printed order stays as given.
order=$(for t in "$@"; do
  d=$(awk '{ printf "%.3f", $3 - $2 }' "$t.rc" 2>/dev/null)
  [ -n "$d" ] || case $t in */asan/*) d=1000 ;; *) d=0 ;; esac
  printf '%s %s\n' "$d" "$t"
done | sort -k1,1 -g -r -s | cut -d' ' -f2-)
for t in "$@"; do rm -f "$t.log" "$t.rc"; done
# each test: its log, then "status start end" in TEST.rc (no .rc: the runner itself failed)
printf '%s\n' $order | xargs -P "$jobs" -I{} sh -c '
  t=$1
  if [ -n "${VMM:-}" ]; then v=$VMM; else v=${t%/tests/*}/vmm; fi
  a=$(date +%s.%N 2>/dev/null || date +%s)
  VMM=$v "$t" > "$t.log" 2>&1
  rc=$?
  echo "$rc $a $(date +%s.%N 2>/dev/null || date +%s)" > "$t.rc"' sh {}
pass=0; fail=0; failed=""; sum=0
for t in "$@"; do
  [ -f "$t.log" ] && cat "$t.log"
  read -r rc a b < "$t.rc" 2>/dev/null || { rc=127; a=0; b=0; }
  sum=$(awk -v s="$sum" -v a="$a" -v b="$b" 'BEGIN { printf "%.3f", s + b - a }')
  if [ "$rc" -eq 0 ]; then pass=$((pass+1)); else fail=$((fail+1)); failed="$failed $t(exit $rc)"; fi
done
[ -n "$failed" ] && echo "failed:$failed"
awk -v s="$sum" -v a="$start" -v b="$(now)" -v j="$jobs" \
  'BEGIN { printf "run.sh: %.1f s of test time in %.1f s wall, %d at a time\n", s, b - a, j }'
echo "tests: $pass passed, $fail failed"
[ $fail -eq 0 ]
