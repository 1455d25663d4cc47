#!/bin/sh
# Installs the Debian 12 packages vmm needs (run as root). Idempotent.
# g++ cmake pkg-config man-db: the install test (C++ and CMake consumers, man -l);
# liblcm-java default-jdk-headless (javac, about 265 MB installed) python3-venv: the LCM types
# for Java and Python and their decode test (which also pip-installs PyPI lcm into build/lcm-venv).
set -eu
PKGS="make gcc libc6-dev libcmocka-dev libsundials-dev libsuitesparse-dev liblcm-dev liblcm-bin \
gcc-arm-none-eabi libnewlib-arm-none-eabi binutils-arm-none-eabi clang clang-format libclang-rt-14-dev llvm valgrind gnuplot-nox qemu-user \
g++ cmake pkg-config man-db liblcm-java default-jdk-headless python3-venv zlib1g-dev"
PKGS="$PKGS python3-venv python3-dev python3-setuptools python3-numpy python3-pytest python3-cffi python3-scipy python3-pandas python3-dask python3-distributed python3-mypy"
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
