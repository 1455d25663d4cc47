"""vmm.dask.identify on a LocalCluster of 2 worker processes (127.0.0.1 only)."""
import os
import shutil
import signal

import pytest

import vmm
import vmm.dask

distributed = pytest.importorskip("distributed")


@pytest.fixture(scope="module")
def client():
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                  dashboard_address=None) as cluster, distributed.Client(cluster) as c:
        yield c


@pytest.fixture(scope="module")
def single(ship, runs):
    return vmm.identify(ship, runs, kind="mavmm")


def close(a, b, rel):
    for k, v in b.items():
        assert a[k] == pytest.approx(v, rel=rel, abs=1e-300), k


def test_equals_single_process(client, ship, runs, single):
    lines = []
    res = vmm.dask.identify(client, runs, ship, kind="mavmm", progress=lines.append)
    close(res.model.coefficients(), single.model.coefficients(), 1e-12)
    close(res.model.standard_errors(), single.model.standard_errors(), 1e-12)
    close(res.r2, single.r2, 1e-12)
    assert res.nsamples == single.nsamples and res.filter_dropped == single.filter_dropped
    assert sum("runs filtered" in l for l in lines) == 2 * len(runs)


def test_worker_lost_mid_pass(client, ship, runs, single):
    pids = client.run(os.getpid)
    killed = []

    def progress(line):
        if not killed and "1/" in line and "filtered" in line:
            victim = sorted(pids.values())[0]
            os.kill(victim, signal.SIGKILL)
            killed.append(victim)
    res = vmm.dask.identify(client, runs, ship, kind="mavmm", progress=progress)
    assert killed
    close(res.model.coefficients(), single.model.coefficients(), 1e-12)
    close(res.model.standard_errors(), single.model.standard_errors(), 1e-12)
    client.wait_for_workers(2, timeout=60)


@pytest.fixture
def bad_runs(tmp_path, runs):
    bad = tmp_path / "bad_run.csv"
    lines = open(runs[1]).read().splitlines()
    cols = lines[0].split(",")
    row = lines[7].split(",")
    row[cols.index("y0")] = "north"
    lines[7] = ",".join(row)
    bad.write_text("\n".join(lines) + "\n")
    return [runs[0], str(bad)] + runs[2:], str(bad)


def test_bad_run_names_file_and_line(client, ship, bad_runs):
    paths, bad = bad_runs
    with pytest.raises(vmm.ParseError) as ei:
        vmm.dask.identify(client, paths, ship, kind="mavmm")
    assert ei.value.file == bad and ei.value.line == 8 and ei.value.field == "y0"
    assert list(ei.value.failed) == [bad]


def test_on_error_skip(client, ship, runs, bad_runs):
    paths, bad = bad_runs
    res = vmm.dask.identify(client, paths, ship, kind="mavmm", on_error="skip")
    assert list(res.skipped) == [bad] and ":8:" in res.skipped[bad]
    good = [p for p in paths if p != bad]
    ref = vmm.identify(ship, good, kind="mavmm")
    close(res.model.coefficients(), ref.model.coefficients(), 1e-12)


def test_tree_reduce_one_pass(client, ship, runs):
    ref = vmm.identify(ship, runs, kind="mavmm", passes=1)
    res = vmm.dask.identify(client, runs, ship, kind="mavmm", passes=1, reduce="tree", fan_in=2)
    close(res.model.coefficients(), ref.model.coefficients(), 1e-6)
