#!/bin/sh
# tests/test_install.sh -- `make install` into a temporary prefix, then C and C++ programs
# (tests/cxx/) built against the installed tree through pkg-config (static and shared
# libraries) and through CMake's find_package(vmm) (VMM_STATIC OFF and ON), and run; the
# installed vmm --version, man page and uninstall. Run from the project root by tests/run.sh
# as BUILD/tests/test_install (the tree is the binary's: build, build/float).
set -u
t=$(cd "$(dirname "$0")" && pwd)
build=${t%/tests}
build=${build#"$(pwd)/"}
real=double
case $build in */float) real=float ;; esac
tmp=$(mktemp -d "${TMPDIR:-/tmp}/vmm_install.XXXXXX") || exit 1
trap 'rm -rf "$tmp"' EXIT
p=$tmp/prefix
pass=0; fail=0
ok() { pass=$((pass + 1)); echo "[       OK ] $1"; }
bad() { fail=$((fail + 1)); echo "[  FAILED  ] $1"; }
check() { name=$1; shift; if "$@" > "$tmp/out" 2>&1; then ok "$name"; else bad "$name"; sed 's/^/    /' "$tmp/out"; fi; }
echo "[==========] install: make install, pkg-config, CMake, C and C++ consumers"
# the build tree is made already (make check-run); the sub-make only copies
check "make install PREFIX=tmp" env -u MAKEFLAGS -u MFLAGS -u MAKELEVEL \
    make --no-print-directory -s BUILD="$build" REAL=$real install PREFIX="$p"
export PKG_CONFIG_PATH=$p/lib/pkgconfig
check "installed vmm --version" sh -c "'$p/bin/vmm' --version | grep -q '^vmm [0-9]*\.[0-9]*\.[0-9]*'"
check "man -l vmm.1" sh -c "MANWIDTH=80 man -l '$p/share/man/man1/vmm.1' 2>/dev/null | grep -q 'vmm COMMAND'"
check "a man page per command of vmm --help" sh -c "for c in \$('$p/bin/vmm' --help | sed -n 's/^vmm \([a-z][a-z-]*\) .*/\1/p' | grep -vx help); do test -f '$p/share/man/man1/vmm-'\$c.1 || { echo \"no man page vmm-\$c.1\"; exit 1; }; done"
check "every installed C header has extern \"C\" guards" sh -c "grep -L '^extern \"C\" {' \$(find '$p/include' -name '*.h') > '$tmp/noguard'; test ! -s '$tmp/noguard' || { echo 'no extern \"C\" in:'; cat '$tmp/noguard'; exit 1; }"
check "the installed Python LCM types with PYTHONPATH (README): encode and decode a measurement" env \
    PYTHONPATH="$p/lib/python3/dist-packages" /usr/bin/python3 -c \
    'from vmm import measurement_t; m = measurement_t(); m.utime = 42; assert measurement_t.decode(m.encode()).utime == 42'
# the shared libraries' exported symbols: each named in an installed header (mk/install.mk's
# version scripts keep the internal helpers local), and the API all there
exports_declared() {
  grep -ohE '\<_*vmm_[A-Za-z0-9_]+' $(find "$p/include" -name '*.h') | sort -u > "$tmp/decl"
  nm -D --defined-only "$p"/lib/libvmm.so.*.*.* "$p"/lib/libvmm_host.so.*.*.* | awk '$2 ~ /^[TDBRVW]$/ { print $3 }' |
    grep -vx '_init\|_fini' | sort -u > "$tmp/exported"
  comm -23 "$tmp/exported" "$tmp/decl" > "$tmp/extra"
  echo "$(wc -l < "$tmp/exported") exported"
  test ! -s "$tmp/extra" || { echo "exported, in no installed header:"; cat "$tmp/extra"; return 1; }
  for f in vmm_brix vmm_identify vmm_version vmm_captive_parse vmm_measurement_t_encode; do
    grep -qx "$f" "$tmp/exported" || { echo "$f not exported"; return 1; }
  done
}
check "the shared libraries export what the installed headers declare, nothing else" exports_declared
check "pkg-config --modversion vmm-host" sh -c "pkg-config --modversion vmm-host | grep -qx '[0-9]*\.[0-9]*\.[0-9]*'"
core_c=$(pkg-config --cflags vmm) host_c=$(pkg-config --cflags vmm-host)
core_l=$(pkg-config --libs vmm) host_l=$(pkg-config --libs vmm-host)
# static: the vmm libraries by their archive names, their dependencies from Libs.private
host_s=$(pkg-config --static --libs vmm-host | sed -e 's/-lvmm_host/-l:libvmm_host.a/' -e 's/-lvmm /-l:libvmm.a /')
core_s=$(pkg-config --static --libs vmm | sed -e 's/-lvmm\( \|$\)/-l:libvmm.a\1/')
b=$tmp/bin
mkdir -p "$b"
# shellcheck disable=SC2086
check "cc consumer.c, pkg-config vmm, shared" cc -std=c99 -Wall -Werror $core_c -o "$b/c_shared" tests/cxx/consumer.c $core_l -lm
check "cc consumer.c, pkg-config vmm --static" cc -std=c99 -Wall -Werror $core_c -o "$b/c_static" tests/cxx/consumer.c $core_s
check "c++ consumer.cpp, pkg-config vmm-host, shared" c++ -std=c++11 -Wall -Werror $host_c -o "$b/cxx_shared" tests/cxx/consumer.cpp $host_l
check "c++ consumer.cpp, pkg-config vmm-host --static" c++ -std=c++11 -Wall -Werror $host_c -o "$b/cxx_static" tests/cxx/consumer.cpp $host_s
needs() { readelf -d "$1" | grep -q "NEEDED.*$2"; }
check "shared C program needs libvmm.so.MAJOR" needs "$b/c_shared" 'libvmm\.so\.[0-9]'
check "shared C++ program needs libvmm_host.so.MAJOR" needs "$b/cxx_shared" 'libvmm_host\.so\.[0-9]'
check "static C++ program needs no libvmm" sh -c "! readelf -d '$b/cxx_static' | grep -q 'NEEDED.*libvmm'"
# the README's run-time path for a prefix the loader does not search: -rpath from pkg-config's libdir
rpath="-Wl,-rpath,$(pkg-config --variable=libdir vmm-host)"
check "c++ consumer.cpp, pkg-config vmm-host, shared, -rpath libdir" c++ -std=c++11 -Wall -Werror $host_c -o "$b/cxx_rpath" tests/cxx/consumer.cpp $host_l "$rpath"
check "run cxx_rpath without LD_LIBRARY_PATH" env -u LD_LIBRARY_PATH "$b/cxx_rpath" data/wpcc.ship
for x in c_shared c_static; do check "run $x" env LD_LIBRARY_PATH="$p/lib" "$b/$x"; done
for x in cxx_shared cxx_static; do check "run $x" env LD_LIBRARY_PATH="$p/lib" "$b/$x" data/wpcc.ship; done
# the host API example against the installed tree; its turning circle is vmm predict's on the
# parameter file it wrote
runs="data/wpcc_sim/zigzag_10_10.csv data/wpcc_sim/zigzag_-10_10.csv data/wpcc_sim/zigzag_20_20.csv data/wpcc_sim/zigzag_-20_20.csv data/wpcc_sim/pullout_20.csv"
# its head comment's build line as written, with this prefix for $HOME/.local
excmd=$(sed -n '/^ \*   cc -std=c99/,/pkg-config/p' examples/host/identify_predict.c | sed -e 's/^ \*  *//' -e 's/\\$//' |
    tr '\n' ' ' | sed -e "s|\$HOME/.local|$p|g" -e "s|-o identify_predict |-o '$b/example' |")
check "cc examples/host/identify_predict.c as its head comment says ($excmd)" sh -c "$excmd -Wall -Werror"
# shellcheck disable=SC2086
check "run the host example (identify from data/wpcc_sim, predict)" sh -c \
    "LD_LIBRARY_PATH='$p/lib' '$b/example' data/wpcc.ship '$tmp/ex.params' $runs > '$tmp/ex.txt'"
check "the example's tactical diameter = vmm predict's on its parameter file" sh -c "
  a=\$(sed -n 's/.*tactical diameter \\([0-9.]*\\) m.*/\\1/p' '$tmp/ex.txt')
  b=\$('$p/bin/vmm' predict --ship data/wpcc.ship --params '$tmp/ex.params' --manoeuvre turning:35 | awk '\$1 == \"tactical_diameter\" { printf \"%.3f\", \$2 }')
  echo \"example \$a, vmm predict \$b\"; test -n \"\$a\" && test \"\$a\" = \"\$b\""
if command -v cmake > /dev/null 2>&1; then
  for st in OFF ON; do
    d=$tmp/cmake_$st
    check "cmake find_package(vmm) VMM_STATIC=$st: configure and build" sh -c \
      "cmake -S tests/cxx -B '$d' -DCMAKE_PREFIX_PATH='$p' -DVMM_STATIC=$st > '$d.log' 2>&1 && cmake --build '$d' >> '$d.log' 2>&1 || { cat '$d.log'; exit 1; }"
    check "cmake VMM_STATIC=$st: run consumer_c" env LD_LIBRARY_PATH="$p/lib" "$d/consumer_c"
    check "cmake VMM_STATIC=$st: run consumer_cxx" env LD_LIBRARY_PATH="$p/lib" "$d/consumer_cxx" data/wpcc.ship
  done
else
  bad "cmake not found (apt-get install --no-install-recommends cmake)"
fi
check "make uninstall leaves no file" sh -c "env -u MAKEFLAGS -u MFLAGS -u MAKELEVEL make --no-print-directory -s \
    BUILD='$build' REAL=$real uninstall PREFIX='$p' && test -z \"\$(find '$p' -type f -o -type l)\""
echo "[==========] install: $((pass + fail)) checks"
echo "[  PASSED  ] $pass checks."
[ "$fail" -eq 0 ] || { echo "[  FAILED  ] $fail checks."; exit 1; }
