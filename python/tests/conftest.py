"""Fixtures: the repository root, the vmm CLI (the build's, or $VMM) and the wPCC campaign.
Missing data or CLI make the tests fail, never skip (build first: make all data)."""
import os
import subprocess

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DEMO_RUNS = [os.path.join(ROOT, "data", "wpcc_sim", n + ".csv")
             for n in ("zigzag_10_10", "zigzag_-10_10", "zigzag_20_20", "zigzag_-20_20", "pullout_20")]


@pytest.fixture(scope="session")
def root():
    return ROOT


@pytest.fixture(scope="session")
def cli():
    exe = os.environ.get("VMM") or os.path.join(ROOT, "build", "vmm")
    assert os.access(exe, os.X_OK), "the vmm CLI %s is missing: run make all" % exe

    def run(*args, check=True):
        p = subprocess.run([exe] + [str(a) for a in args], cwd=ROOT, capture_output=True, text=True)
        if check:
            assert p.returncode == 0, p.stderr
        return p
    return run


@pytest.fixture(scope="session")
def runs():
    for r in DEMO_RUNS:
        assert os.path.isfile(r), "%s is missing: run make data" % r
    return DEMO_RUNS


@pytest.fixture(scope="session")
def ship():
    import vmm
    return vmm.Ship.read(os.path.join(ROOT, "data", "wpcc.ship"))


@pytest.fixture(scope="session")
def truth(ship):
    import vmm
    return vmm.Model.read(os.path.join(ROOT, "data", "wpcc_mavmm.params"), ship)
