"""vmm.dask.identify on a LocalCluster of 2 worker processes (127.0.0.1 only), the output-error
refinement included, and its map-reduce parts driven in process."""
import os
import pickle
import shutil
import signal

import numpy as np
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


@pytest.fixture(scope="module")
def single_oem(ship, runs):
    return vmm.identify(ship, runs, kind="mavmm", output_error=True)


def same_oem(res, ref):
    """The refinement's result equal to vmm.identify's: the coefficients to 1e-12 relative (they
    come out bit for bit: the partials are added in run order), and every other figure."""
    close(res.model.coefficients(), ref.model.coefficients(), 1e-12)
    close(res.model.standard_errors(), ref.model.standard_errors(), 1e-12)
    close(res.regressed.coefficients(), ref.regressed.coefficients(), 1e-12)
    a, b = res.oem, ref.oem
    assert res.refined and a["iterations"] == b["iterations"] and a["converged"] == b["converged"]
    for k in ("cost_start", "cost", "sigma2", "grad_rel", "step_rel"):
        assert a[k] == pytest.approx(b[k], rel=1e-12), k
    assert a["cov"] == pytest.approx(b["cov"], rel=1e-12, abs=1e-300)
    assert a["x_init"] == pytest.approx(b["x_init"], rel=1e-12)
    assert a["rmse"] == pytest.approx(b["rmse"], rel=1e-12) and a["npos"] == b["npos"]
    assert (a["nobs"], a["nparam"], a["dropped"], a["sign_changes"]) == (b["nobs"], b["nparam"], b["dropped"],
                                                                         b["sign_changes"])
    assert res.warning == ref.warning


def test_output_error_equals_single_process(client, ship, runs, single_oem):
    lines = []
    res = vmm.dask.identify(client, runs, ship, kind="mavmm", output_error=True, progress=lines.append)
    same_oem(res, single_oem)
    assert res.model.coefficients() == single_oem.model.coefficients()  # bit for bit
    its = [l for l in lines if l.startswith("output-error iteration")]
    assert len(its) == single_oem.oem["iterations"] and single_oem.oem["converged"]
    # the refinement moved the model: a test of equal results needs different ones to compare
    assert res.model["Nv"] != pytest.approx(res.regressed["Nv"], rel=1e-3)


def test_output_error_worker_lost(client, ship, runs, single_oem):
    pids = client.run(os.getpid)
    killed = []

    def progress(line):
        if not killed and line.startswith("output-error iteration 2:"):
            victim = sorted(pids.values())[-1]
            os.kill(victim, signal.SIGKILL)
            killed.append(victim)
    res = vmm.dask.identify(client, runs, ship, kind="mavmm", output_error=True, progress=progress)
    assert killed
    same_oem(res, single_oem)
    client.wait_for_workers(2, timeout=60)


def test_output_error_iteration_limit_in_process(ship, runs):
    """The map-reduce parts driven by a plain in-process map (no Dask): the same result as
    vmm.identify at an iteration limit that stops it unconverged (its warning too)."""
    from vmm import _identify as _id
    ref = vmm.identify(ship, runs, kind="mavmm", output_error=True, oem_max_iter=2)
    o, _k = _id.identify_options(ship, kind="mavmm", oem_max_iter=2)
    opts = _id._identify_oem_options(o)
    s = vmm.filter_settings()
    vmm.core.ffi.memmove(s, vmm.core.ffi.buffer(vmm.core.ffi.addressof(o.later)), vmm.core.ffi.sizeof(s[0]))
    sm = [_id.smooth(ship, ref.filter_model, r, s, trim=o.trim, acc_span=o.acc_span, name=r) for r in runs]
    spans = [_id.OemSpan.from_smoothed(r, d) for r, d in zip(runs, sm)]
    fit = _id.OemFit(ref.regressed, runs, np.array([sp.x_init for sp in spans]), opts)
    sizes = []

    def evaluate(normal, items):
        for r, p in items:
            q = _id.oem_partial(ship, ref.regressed, spans[r], p, normal, opts)
            b = pickle.dumps(q)
            sizes.append(len(b))
            q2 = pickle.loads(b)
            assert q2.cost == q.cost and q2.normal == normal
            yield q2
    _id.oem_run(fit, evaluate)
    model, oem = fit.result(ship)
    assert oem["iterations"] == 2 and not oem["converged"] and not ref.oem["converged"]
    assert model.coefficients() == ref.model.coefficients()
    assert oem["cov"] == pytest.approx(ref.oem["cov"], rel=1e-12, abs=1e-300)
    assert "iteration limit (2)" in _id._oem_warning(oem, fit.ndropped(), "") and "iteration limit (2)" in ref.warning
    nc = len([n for n, f in ref.regressed.flags().items() if f == "free"])
    assert max(sizes) < 8 * ((nc + 6) ** 2 + nc + 6) + 200  # only the used block of A travels


def test_oem_partial_rejects_priors(ship, runs, truth):
    from vmm import _identify as _id
    span = _id.OemSpan(vmm.Run.read(runs[0]), runs[0], 0.0, 10.0, np.zeros(6))
    opts = _id.oem_options()
    c = np.eye(3)
    opts.prior_cov = vmm.core.ffi.cast("double *", vmm.core.ffi.from_buffer(c))
    with pytest.raises(vmm.Error, match="prior"):
        _id.oem_partial(ship, truth, span, None, True, opts)
