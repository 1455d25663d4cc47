"""The package against the CLI on the same files: identify, predict, filter."""
import math
import os

import numpy as np
import pytest

import vmm


def rel(a, b):
    return abs(a - b) / max(abs(b), 1e-300)


def test_identify_equals_cli(cli, runs, ship, tmp_path, root):
    out = tmp_path / "cli.params"
    cli("identify", "--ship", os.path.join(root, "data", "wpcc.ship"), "--model", "mavmm", *runs, "--out", out)
    ref = vmm.Model.read(out, ship)
    res = vmm.identify(ship, runs, kind="mavmm")
    got, want = res.model.coefficients(), ref.coefficients()
    assert list(got) == list(want)
    for k in want:
        assert got[k] == pytest.approx(want[k], rel=1e-12, abs=1e-300), k
    se, sref = res.model.standard_errors(), ref.standard_errors()
    for k in sref:
        assert se[k] == pytest.approx(sref[k], rel=1e-12), k
    assert res.nsamples == 29005
    assert res.filter_dropped.split() == ["Xuvv", "Yuuv", "Yuur", "Nuuv", "Nuur", "Nvvdelta"]


def _cli_metrics(text):
    out = {}
    for line in text.splitlines():
        k, _, v = line.partition(" ")
        try:
            out[k] = float(v)
        except ValueError:
            out[k] = v
    return out


@pytest.mark.parametrize("man", ["turning:35", "zigzag:10/10", "zigzag:-20/20"])
def test_predict_equals_cli(cli, ship, truth, root, man):
    p = cli("predict", "--ship", os.path.join(root, "data", "wpcc.ship"), "--params",
            os.path.join(root, "data", "wpcc_mavmm.params"), "--manoeuvre", man, "--speed", "0.96177",
            "--thrust", "10.8529", "--rudder-rate", "14.9")
    ref = _cli_metrics(p.stdout)
    m = vmm.predict(ship, truth, man, speed=0.96177, thrust=10.8529, rudder_rate=14.9).to_dict()
    assert ref, p.stdout
    for k, v in ref.items():
        if k == "imo":
            assert m["imo"] == v
        elif k in m:
            # the CLI prints 6 significant digits
            assert m[k] == pytest.approx(v, rel=5e-6, abs=1e-9), k


def test_filter_equals_cli(cli, ship, truth, root, tmp_path, runs):
    out = tmp_path / "f.csv"
    cli("filter", "--ship", os.path.join(root, "data", "wpcc.ship"), "--params",
        os.path.join(root, "data", "wpcc_mavmm.params"), runs[0], "--out", out)
    ref = vmm.Run.read(out)
    run = vmm.Run.read(runs[0])
    z = np.column_stack([run["x0"], run["y0"], run["psi"]])
    f = vmm.filter(ship, truth, run["time"], z, run["delta"], run["thrust"])
    for j, name in enumerate(("x0", "y0", "psi", "u", "v", "r")):
        np.testing.assert_allclose(f["x"][:, j], ref[name], rtol=1e-12, atol=1e-14, err_msg=name)
    np.testing.assert_allclose(f["Pdiag"][:, 3], ref["P_u"], rtol=1e-12, atol=1e-18)
    # keep_cov=1: the whole covariance history; its diagonal is the variances above
    g = vmm.filter(ship, truth, run["time"], z, run["delta"], run["thrust"], keep_cov=1)
    np.testing.assert_array_equal(np.diagonal(g["P"], axis1=1, axis2=2), f["Pdiag"])
    np.testing.assert_array_equal(g["P"], np.transpose(g["P"], (0, 2, 1)))


def test_run_roundtrip_and_zero_copy(tmp_path, runs):
    run = vmm.Run.read(runs[0])
    d = run.data
    assert d.base is not None and not d.flags.owndata      # a view of the C buffer
    p = tmp_path / "r.csv"
    run.write(p)
    back = vmm.Run.read(p)
    assert back.columns == run.columns
    np.testing.assert_array_equal(back.data, run.data)
    arr = np.ascontiguousarray(run.data)
    wrapped = vmm.Run(arr, run.columns)
    assert wrapped.data.__array_interface__["data"][0] == arr.__array_interface__["data"][0]


def test_ship_and_params_roundtrip(tmp_path, ship, truth):
    ship.write(tmp_path / "s.ship")
    s2 = vmm.Ship.read(tmp_path / "s.ship")
    assert s2.to_dict() == ship.to_dict()
    truth.write(tmp_path / "m.params")
    m2 = vmm.Model.read(tmp_path / "m.params", s2)
    assert m2.coefficients() == truth.coefficients()
    built = vmm.Model("mavmm", ship, **{k: v for k, v in truth.coefficients().items()
                                        if truth.flags()[k] == "free"})
    for k, v in truth.coefficients().items():
        assert built[k] == pytest.approx(v, rel=1e-15, abs=1e-300), k


def test_ship_from_dict_has_the_file_defaults(tmp_path, ship):
    # a ship built from values gets the rudder term's inflow parameters as a ship file without
    # them does (vmm_ship_rudder_defaults); the wPCC file gives none, so both are the defaults
    built = vmm.Ship(**{k: v for k, v in ship.to_dict().items() if not k.startswith("rudder_")
                        or k == "rudder_rate"})
    assert built.to_dict() == ship.to_dict()
    assert built.rudder_eps == 1.09 and built.rudder_gamma_p == 0.64 and built.rudder_l_R == -0.71
    text = (tmp_path / "g.ship")
    ship.write(text)
    with open(text, "a") as f:
        f.write("rudder_gamma_p 0.5\n")
    assert vmm.Ship.read(text).rudder_gamma_p == 0.5
    assert vmm.Ship(**dict(ship.to_dict(), rudder_gamma_p=0.5)).to_dict() == vmm.Ship.read(text).to_dict()


def test_brix_equals_cli(cli, ship, root, tmp_path):
    out = tmp_path / "b.params"
    out.write_text(cli("brix", "--ship", os.path.join(root, "data", "wpcc.ship")).stdout)
    ref = vmm.Model.read(out, ship)
    got = vmm.brix(ship)
    assert got.kind == "lvmm"
    for k, v in ref.coefficients().items():
        assert got[k] == pytest.approx(v, rel=1e-15, abs=1e-300), k


def test_monte_carlo_equals_cli(cli, runs, ship, tmp_path, root):
    out = tmp_path / "mc.params"
    cli("identify", "--ship", os.path.join(root, "data", "wpcc.ship"), "--model", "mavmm", *runs, "--out", out)
    assert os.path.isfile(str(out) + ".cov")
    p = cli("predict", "--ship", os.path.join(root, "data", "wpcc.ship"), "--params", out, "--manoeuvre",
            "turning:35", "--speed", "0.96177", "--thrust", "10.8529", "--monte-carlo", "20", "--seed", "3")
    ref = {}
    for line in p.stdout.splitlines():
        k, _, v = line.partition(" ")
        try:
            ref[k] = float(v)
        except ValueError:
            pass
    got = vmm.monte_carlo(ship, out, "turning:35", n=20, seed=3, speed=0.96177, thrust=10.8529)
    keys = [k for k in ref if k.startswith("tactical_diameter_") or k.startswith("advance_")]
    assert keys
    for k in keys:
        assert got[k] == pytest.approx(ref[k], rel=5e-6), k


def test_version_is_the_cli_s(cli):
    """vmm.__version__ and the installed distribution's version are the C library's, as
    `vmm --version` prints it ("vmm 0.9.0 (git ...)")."""
    from importlib.metadata import version
    want = cli("--version").stdout.split()[1]
    assert vmm.__version__ == want
    assert version("vmm") == want
