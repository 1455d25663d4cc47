#!/bin/sh
# scripts/cross-report.sh -- checks and reports the Cortex-M cross build (run by `make cross`).
#
#   sh scripts/cross-report.sh [REPORT]        (default build/cross-report.txt)
#
# Fails (exit 1) when
#   - an object of build/m4f or build/m7 references malloc calloc realloc free, any stdio
#     function (printf family, puts, fopen ... and newlib's _r / i-variants), exit/abort or
#     __assert_func (assert() prints);
#   - an M4F object references software double arithmetic (__aeabi_d*, __aeabi_*2d,
#     __extendsfdf2 ...) or a double libm function (sqrt, sin, ... instead of sqrtf, sinf);
#   - a .su file lists a "dynamic" (unbounded: VLA, alloca) stack frame;
#   - the M4F filter core's .text (+ .rodata: the models, EKF, RTS and least squares that every
#     firmware links) exceeds its 32 KiB budget, or the whole M4F core (with the optional online
#     adaptation and its kinematic estimators, the fixed-lag smoother, LCM codec and inverse dynamics, which a firmware links only
#     when it calls them: --gc-sections) exceeds 44 KiB (43 KiB until the split-sample noise
#     compensation -- its two half-rate estimators' driver, kinsplit.o, about 1 020 B, and the
#     adaptation's down-date and block integrator, about 440 B -- took it from 43 197 B to
#     44 653 B; 40 KiB until the kinematic estimator's
#     gyro-bias state, about 240 B, and the model catalogue's table, about 120 B, took it past
#     40 960 B; 41 KiB until the MMG rudder term Xrudder/Yrudder/Nrudder -- its feature with
#     the analytic derivatives, the ship's inflow parameters and their check, about 1.9 KB --
#     took it from 41 108 B past 41 984 B; 42 KiB until the rudder term's checks -- the tie's
#     denominator, D and w_p0 for the slipstream -- and its drift going astern, about 110 B, took
#     it from 42 986 B past 43 008 B; the filter core's 32 KiB stays) (frames above 2 KiB
#     already fail the compile through -Wframe-larger-than=2048 -Werror).
# Prints .text/.data/.bss per object and in total (arm-none-eabi-size, Berkeley format:
# text includes .rodata), the deepest stack frame per build from the .su files, and the
# example firmware's size. The report is also written to REPORT.
set -u
NM=${CROSS:-arm-none-eabi-}nm
SIZE=${CROSS:-arm-none-eabi-}size
report=${1:-build/cross-report.txt}
mkdir -p "$(dirname "$report")"
tmp=$report.tmp
: > "$tmp"
fail=0
say() { printf '%s\n' "$*" >> "$tmp"; }

heap_stdio='^_*(malloc|calloc|realloc|free|memalign|posix_memalign|aligned_alloc|sbrk|_sbrk|_sbrk_r|_malloc_r|_calloc_r|_realloc_r|_free_r|[fsv]?[fsv]?n?i?printf|_[fsv]?[fsv]?n?i?printf_r|v?[fs]?i?scanf|_v?[fs]?i?scanf_r|puts|_puts_r|fputs|_fputs_r|putchar|_putchar_r|fputc|_fputc_r|putc|_putc_r|getchar|getc|fgetc|fgets|gets|fopen|_fopen_r|fclose|_fclose_r|fread|_fread_r|fwrite|_fwrite_r|fflush|_fflush_r|fseek|ftell|rewind|setvbuf|setbuf|perror|_perror_r|tmpfile|remove|rename|ungetc|stdout|stderr|stdin|_impure_ptr|__sF|exit|_exit|abort|__assert_func|__assert)$'
soft_double='^(__aeabi_d[a-z0-9]*|__aeabi_[a-z0-9]*2d|__(add|sub|mul|div|neg|extendsf|truncdf|fixdf|fixunsdf|floatsi|floatunsi|floatdi|floatundi|eq|ne|lt|le|gt|ge|unord)df[0-9]*|sqrt|sin|cos|tan|atan|atan2|asin|acos|exp|log|log10|pow|fabs|floor|ceil|fmod|hypot|round|trunc|copysign)$'

check_objs() {  # $1 build dir, $2 extra regex (or empty): every member of $1/libvmm.a
    $NM -u -A "$1"/libvmm.a | awk '{ n = split($1, a, ":"); print a[n-1], $NF }' > "$tmp.und"
    bad=$(awk '{print $2, $1}' "$tmp.und" | grep -E "${heap_stdio%\$}( |\$)" | sort -u)
    if [ -n "$bad" ]; then
        echo "cross: FAIL $1/libvmm.a references heap/stdio (symbol object):" >&2
        echo "$bad" | sed 's/^/    /' >&2; fail=1
    fi
    if [ -n "$2" ]; then
        bad=$(awk '{print $2, $1}' "$tmp.und" | grep -E "${2%\$}( |\$)" | sort -u)
        if [ -n "$bad" ]; then
            echo "cross: FAIL $1/libvmm.a (float build) references software double (symbol object):" >&2
            echo "$bad" | sed 's/^/    /' >&2; fail=1
        fi
    fi
    rm -f "$tmp.und"
}

size_table() {  # $1 build dir, $2 title
    say "## $2: $1/libvmm.a (arm-none-eabi-size; text includes .rodata)"
    $SIZE -t "$1"/libvmm.a | awk '
        NR == 1 { printf "%-24s %8s %8s %8s\n", "object", "text", "data", "bss"; next }
        { n = $6; sub(/ \(ex .*$/, "", n); if ($6 == "(TOTALS)") n = "TOTAL";
          printf "%-24s %8d %8d %8d\n", n, $1, $2, $3 }' >> "$tmp"
    say ""
}

total_text() { $SIZE -t "$1"/libvmm.a | awk '$6 == "(TOTALS)" { print $1 }'; }
# the budget's scope: models + EKF + RTS + least squares, i.e. the core without the LCM codec
# and the inverse-dynamics/regression front end
subset_text() { $SIZE "$1"/libvmm.a | awk 'NR > 1 && $6 !~ /^(lcm_codec|invdyn|adapt|fixlag|kinfilt|kinsplit)\.o/ { t += $1 } END { print t + 0 }'; }
total_heap() { $SIZE -t "$1"/libvmm.a | awk '$6 == "(TOTALS)" { print $2 + $3 }'; }

deepest() {  # $1 build dir -> "bytes function file:line"
    cat "$1"/core/*.su 2>/dev/null | awk -F'\t' '
        { split($1, a, ":"); fn = a[4]; loc = a[1] ":" a[2];
          if ($2 + 0 > best) { best = $2 + 0; name = fn; where = loc } }
        END { printf "%d %s %s\n", best, name, where }'
}

for d in build/m4f build/m7; do
    if [ ! -f "$d/libvmm.a" ]; then echo "cross: $d/libvmm.a missing (run make cross)" >&2; exit 1; fi
done
check_objs build/m4f "$soft_double"
check_objs build/m7 ""
dyn=$(cat build/m4f/core/*.su build/m7/core/*.su 2>/dev/null | awk -F'\t' '$3 ~ /dynamic/ && $3 !~ /bounded/')
if [ -n "$dyn" ]; then echo "cross: FAIL unbounded (dynamic) stack frames:" >&2; echo "$dyn" >&2; fail=1; fi

say "# vmm cross build report ($(${CROSS:-arm-none-eabi-}gcc -dumpversion), -Os -ffunction-sections -fdata-sections)"
say ""
size_table build/m4f "Cortex-M4F, float (-mfpu=fpv4-sp-d16 -mfloat-abi=hard -DVMM_REAL_FLOAT)"
size_table build/m7 "Cortex-M7, double (-mfpu=fpv5-d16 -mfloat-abi=hard)"
m4t=$(total_text build/m4f); m7t=$(total_text build/m7)
m4s=$(deepest build/m4f); m7s=$(deepest build/m7)
say "## deepest stack frame (.su)"
printf "%s\n" "$m4s" | awk '{ printf "m4f: %s bytes in %s (%s)\n", $1, $2, $3 }' >> "$tmp"
printf '%s\n' "$m7s" | awk '{ printf "m7:  %s bytes in %s (%s)\n", $1, $2, $3 }' >> "$tmp"
say ""
say "## budgets"
m4heap=$(total_heap build/m4f)
m4sub=$(subset_text build/m4f)
if [ "$m4sub" -gt 32768 ]; then echo "cross: FAIL M4F filter core .text $m4sub bytes exceeds the 32 KiB budget" >&2; fail=1; fi
if [ "$m4t" -gt 45056 ]; then echo "cross: FAIL M4F core .text $m4t bytes exceeds the 44 KiB budget" >&2; fail=1; fi
printf 'core .text m4f   %6d bytes (budget 45056: %s)\n' "$m4t" "$([ "$m4t" -le 45056 ] && echo ok || echo OVER)" >> "$tmp"
printf '  of which the filter core (models + EKF + RTS + least squares: all but lcm_codec.o, invdyn.o, adapt.o, fixlag.o, kinfilt.o, kinsplit.o) %d bytes (budget 32768: %s)\n' "$m4sub" "$([ "$m4sub" -le 32768 ] && echo ok || echo OVER)" >> "$tmp"
s4=${m4s%% *}; s7=${m7s%% *}; smax=$s4; [ "$s7" -gt "$smax" ] && smax=$s7
printf 'deepest frame    %6d bytes (budget 2048: %s)\n' "$smax" "$([ "$smax" -le 2048 ] && echo ok || echo OVER)" >> "$tmp"
printf 'core .data+.bss  %6d bytes m4f; heap symbols: %s\n' "$m4heap" "$([ $fail -eq 0 ] && echo none || echo SEE ERRORS)" >> "$tmp"
say ""
if [ -f build/firmware/firmware.elf ]; then
    say "## example firmware build/firmware/firmware.elf (nano.specs nosys.specs, --gc-sections)"
    $SIZE build/firmware/firmware.elf | awk 'NR == 1 { printf "%8s %8s %8s\n", "text", "data", "bss"; next }
        { printf "%8d %8d %8d\n", $1, $2, $3 }' >> "$tmp"
    heap=$($NM build/firmware/firmware.elf | awk '$3 ~ /^(_?malloc|_malloc_r|_sbrk|_sbrk_r)$/ { print $3 }' | sort -u | tr '\n' ' ')
    say "heap functions linked: ${heap:-none}"
    say ""
fi
if [ -f build/firmware/qemu-run.txt ]; then
    say "## build/firmware/firmware-qemu.elf under qemu-arm -cpu max (the same loop, 60 simulated s)"
    cat build/firmware/qemu-run.txt >> "$tmp"
fi
# machine-readable lines for the bench target
{
    echo "core_text_bytes_m4f $m4t bytes"
    echo "core_text_bytes_m7 $m7t bytes"
    echo "max_stack_bytes $smax bytes"
    [ -f build/firmware/qemu-run.txt ] && awk '/^stack high-water mark/ { print "firmware_stack_bytes_m4f", $4, "bytes" }' build/firmware/qemu-run.txt
} > build/cross-bench.txt
mv "$tmp" "$report"
cat "$report"
[ $fail -eq 0 ] || { echo "cross: FAILED (see above)" >&2; exit 1; }
