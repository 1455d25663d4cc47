#!/bin/sh
# Runs CMocka test binaries from the project root, stderr merged (CMocka's summary is there),
# and prints one closing line "N passed, N failed".
pass=0; fail=0; failed=""
for t in "$@"; do
  out=$("$t" 2>&1); rc=$?
  printf '%s\n' "$out"
  if [ $rc -eq 0 ]; then pass=$((pass+1)); else fail=$((fail+1)); failed="$failed $t"; fi
done
[ -n "$failed" ] && echo "failed:$failed"
echo "tests: $pass passed, $fail failed"
[ $fail -eq 0 ]
