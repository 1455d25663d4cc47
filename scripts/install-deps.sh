#!/bin/sh
# Installs the Debian 12 packages vmm needs (run as root). Idempotent.
set -eu
PKGS="make gcc libc6-dev libcmocka-dev libsundials-dev libsuitesparse-dev liblcm-dev liblcm-bin \
gcc-arm-none-eabi libnewlib-arm-none-eabi binutils-arm-none-eabi clang clang-format libclang-rt-14-dev llvm valgrind gnuplot-nox qemu-user"
missing=""
for p in $PKGS; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
done
if [ -n "$missing" ]; then
  echo "install-deps: installing$missing" >&2
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends $missing
fi
