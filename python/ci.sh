#!/bin/sh
# The Python package's CI step (called by .ci/run): a venv over Debian's numpy, scipy, pandas,
# dask and distributed, the package built from this tree into it, then its pytest suite (which
# compares with the CLI and the wPCC campaign, so both are built first). Fails on any failed
# test and on pytest's "no tests ran" (exit 5).
set -eu
cd "$(dirname "$0")/.."
make -j"$(nproc)" all data
venv=build/py-venv
rm -rf "$venv"
/usr/bin/python3 -m venv --system-site-packages "$venv"
"$venv/bin/pip" install -q --no-build-isolation --no-deps ./python
rc=0
"$venv/bin/python" -m pytest -p no:cacheprovider python/tests || rc=$?
if [ "$rc" -eq 5 ]; then
    echo "python: pytest collected no tests" >&2
    exit 1
fi
exit "$rc"
