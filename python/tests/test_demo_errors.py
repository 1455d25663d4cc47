"""The wPCC demo example against the CLI; errors; partials."""
import os
import pickle
import subprocess
import sys

import numpy as np
import pytest

import vmm


def test_wpcc_demo_equals_cli(cli, root, runs, ship, tmp_path):
    cli_out = tmp_path / "cli.params"
    p = cli("identify", "--ship", os.path.join(root, "data", "wpcc.ship"), "--model", "mavmm", "--output-error",
            *[os.path.relpath(r, root) for r in runs], "--out", cli_out)
    py_out = tmp_path / "py.params"
    e = subprocess.run([sys.executable, os.path.join(root, "python", "examples", "wpcc_demo.py"), "--out",
                        str(py_out)], capture_output=True, text=True)
    assert e.returncode == 0, e.stderr
    table = [l for l in p.stdout.splitlines() if not l.startswith("#") or "coefficients" in l or "fixed at 0" in l]
    mine = [l for l in e.stdout.splitlines() if not l.startswith("# turning")]
    assert mine == table
    ref, got = vmm.Model.read(cli_out, ship), vmm.Model.read(py_out, ship)
    for k, v in ref.coefficients().items():
        assert got[k] == pytest.approx(v, rel=1e-9, abs=1e-300), k
    for k, v in ref.standard_errors().items():
        assert got.standard_errors()[k] == pytest.approx(v, rel=1e-9, abs=1e-300), k


@pytest.mark.parametrize("name,cls,line,field", [
    ("run_text_number.csv", vmm.ParseError, 3, "y0"),
    ("run_nonmonotonic.csv", vmm.ParseError, 4, "time"),
])
def test_run_errors(root, name, cls, line, field):
    path = os.path.join(root, "tests", "bad", name)
    with pytest.raises(cls) as ei:
        vmm.Run.read(path)
    assert ei.value.file == path and ei.value.line == line and ei.value.field == field
    assert isinstance(ei.value, vmm.Error)


def test_params_error_names_field(root, ship):
    path = os.path.join(root, "tests", "bad", "params_unknown_name.params")
    with pytest.raises(vmm.ParseError) as ei:
        vmm.Model.read(path, ship)
    assert (ei.value.line, ei.value.column, ei.value.field) == (3, 1, "Xuuu")


def test_missing_file(tmp_path, ship):
    with pytest.raises(vmm.Error) as ei:
        vmm.Run.read(tmp_path / "none.csv")
    assert "none.csv" in str(ei.value)


def test_directory_is_a_file_error(tmp_path, ship):
    """A directory given as a file: FileError (vmm's "read error: Is a directory") with its path."""
    for read in (vmm.Run.read, vmm.Ship.read, lambda p: vmm.Model.read(p, ship)):
        with pytest.raises(vmm.FileError, match="read error") as ei:
            read(tmp_path)
        assert ei.value.file == str(tmp_path)


def test_shapes_raise_value_error(ship, truth):
    t = np.arange(10) * 0.1
    with pytest.raises(ValueError, match="z: shape"):
        vmm.filter(ship, truth, t, np.zeros((10, 2)), np.zeros(10), np.zeros(10))
    with pytest.raises(ValueError, match="delta: 9 values"):
        vmm.filter(ship, truth, t, np.zeros((10, 3)), np.zeros(9), np.zeros(10))
    with pytest.raises(ValueError, match="t: dtype"):
        vmm.filter(ship, truth, np.array(["a"] * 10), np.zeros((10, 3)), np.zeros(10), np.zeros(10))
    with pytest.raises(ValueError, match="thrust: required"):
        vmm.filter(ship, truth, t, np.zeros((10, 3)), np.zeros(10))


@pytest.mark.parametrize("spec", ["turning", "turning:", "turning:35x", "turning:95", "zigzag:10",
                                  "zigzag:10/abc", "zigzag:abc", "zigzag:20/0", "foo:1"])
def test_bad_manoeuvre_as_cli(cli, root, ship, truth, spec):
    """A manoeuvre the CLI refuses raises UsageError with the CLI's message (never a default)."""
    p = cli("predict", "--ship", os.path.join(root, "data", "wpcc.ship"), "--params",
            os.path.join(root, "data", "wpcc_mavmm.params"), "--manoeuvre", spec, check=False)
    assert p.returncode == 2, p.stderr
    for call in (vmm.predict, vmm.simulate):
        with pytest.raises(vmm.UsageError) as ei:
            call(ship, truth, spec)
        assert str(ei.value) and str(ei.value) in p.stderr
    with pytest.raises(vmm.UsageError, match="manoeuvre 35"):
        vmm.predict(ship, truth, 35)  # type: ignore[arg-type]
    with pytest.raises(vmm.UsageError, match="replay=Run"):
        vmm.simulate(ship, truth, "replay")


def test_bad_options_raise_usage_error(ship, truth, runs):
    """A misspelt or mistyped setting or option names itself in a UsageError (a ValueError)."""
    t = np.arange(10) * 0.1
    z, d, th = np.zeros((10, 3)), np.zeros(10), np.zeros(10)
    with pytest.raises(vmm.UsageError, match="filter setting 'gatee': one of q_u"):
        vmm.filter(ship, truth, t, z, d, th, gatee=3.0)
    with pytest.raises(vmm.UsageError, match="filter setting gate='x'"):
        vmm.filter(ship, truth, t, z, d, th, gate="x")
    with pytest.raises(vmm.UsageError, match="p0 'datum': one of method, data"):
        vmm.filter(ship, truth, t, z, d, th, p0="datum")
    with pytest.raises(vmm.UsageError, match="thrust_source 'revs': one of given, rev"):
        vmm.filter(ship, truth, t, z, d, th, thrust_source="revs")
    with pytest.raises(vmm.UsageError, match="later filter setting 'q_w'"):
        vmm.identify(ship, runs[:1], later={"q_w": 1.0})
    with pytest.raises(vmm.UsageError, match="xudot_sign 'negative'"):
        vmm.identify(ship, runs[:1], xudot_sign="negative")
    with pytest.raises(vmm.UsageError, match="identify option passes='two'"):
        vmm.identify(ship, runs[:1], passes="two")
    with pytest.raises(vmm.UsageError, match="kind 7: one of lvmm"):
        vmm.identify(ship, runs[:1], filter_kind=7)
    with pytest.raises(vmm.UsageError, match="initial 'brix.params': a vmm.Model"):
        vmm.identify(ship, runs[:1], initial="brix.params")
    assert vmm.Model(vmm.KINDS["avmm"], ship).kind == "avmm"
    with pytest.raises(vmm.UsageError, match="xudot_sign 'neg'"):
        vmm.brix(ship, "neg")
    f = vmm.dynamics(ship, truth)
    with pytest.raises(vmm.UsageError, match=r"x: 4 values, expected 6"):
        f([0.0, 0.0, 0.0, 1.0], 0.0, 10.0)
    assert f([0.0, 0.0, 0.0, 1.0, 0.0, 0.0], 0.0, 10.0).shape == (6,)


@pytest.mark.parametrize("kw,msg", [
    (dict(dt=0.0), "dt 0.0: must be > 0"), (dict(dt=float("nan")), "dt: nan is not finite"),
    (dict(dt=-0.1), "dt -0.1: must be > 0"), (dict(duration=float("inf")), "duration: inf is not finite"),
    (dict(duration=0.0), "duration 0.0: must be > 0"), (dict(rtol=1.5), r"rtol 1.5: must be > 0 and < 1"),
    (dict(atol=-1e-9), "atol -1e-09: must be > 0"), (dict(integrator="euler"), "integrator 'euler': one of cvode, rk4"),
])
def test_bad_simulation_options(ship, truth, kw, msg):
    """The simulation options the CLI refuses raise a UsageError instead of silently taking the
    C library's default (which a value <= 0 or NaN selects there)."""
    with pytest.raises(vmm.UsageError, match=msg):
        vmm.simulate(ship, truth, "turning:35", **kw)


def test_non_finite_and_implausible_values_named(ship):
    """A NaN, inf or text for a ship field, coefficient or added mass is refused where it is set,
    naming it; an implausible ship names the field of vmm_ship_plausible's first broken bound."""
    d = ship.to_dict()
    assert vmm.Ship(**d).to_dict() == d
    with pytest.raises(vmm.UsageError, match="ship field 'L': nan is not finite") as ei:
        vmm.Ship(**dict(d, L=float("nan")))
    assert ei.value.field == "L"
    with pytest.raises(vmm.UsageError, match="ship field 'kt': inf is not finite"):
        vmm.Ship(**dict(d, kt=[0.0, float("inf"), 0.0]))
    with pytest.raises(vmm.UsageError, match="ship field 'B': 'wide' is not a number"):
        vmm.Ship(**dict(d, B="wide"))
    with pytest.raises(vmm.UsageError, match=r"ship field 'm': implausible: m / \(rho volume\) = 4.41") as ei:
        vmm.Ship(**dict(d, m=4.41 * d["rho"] * d["volume"]))
    assert ei.value.field == "m"
    with pytest.raises(vmm.UsageError, match="ship: invalid value .*CB <= 1"):
        vmm.Ship(**dict(d, CB=1.5))
    with pytest.raises(vmm.UsageError, match="coefficient 'Xu': nan is not finite") as ei:
        vmm.Model("mavmm", ship, Xu=float("nan"))
    assert ei.value.field == "Xu"
    m = vmm.Model("mavmm", ship)
    with pytest.raises(vmm.UsageError, match="added mass 'Nrdot': -inf is not finite"):
        m["Nrdot"] = float("-inf")
    m["Yv"] = -0.02
    assert m["Yv"] == -0.02


def test_ship_rudder_inflow_checked_as_a_ship_file(root, tmp_path):
    """A rudder_* field out of its range is refused where the ship is made, naming it, as a ship
    file giving it is (it was accepted, and .write() wrote a file Ship.read() refused); a ship
    whose rudder fields are the defaults is not checked, as a file that gives none."""
    import vmm
    d = vmm.Ship.read(os.path.join(root, "data", "kvlcc2.ship")).to_dict()
    for k, v, msg in (("rudder_eps", -1.0, r"ship field 'rudder_eps': out of range \(rudder flow-speed ratio"),
                      ("rudder_gamma_p", 1e300, r"field 'rudder_gamma_p': out of range .*1e\+300"),
                      ("rudder_x_H", 5.0, r"field 'rudder_x_H': out of range"),
                      ("rudder_a_H", 1.0, r"field 'rudder_a_H': out of range")):
        with pytest.raises(vmm.UsageError, match=msg) as ei:
            vmm.Ship(**dict(d, **{k: v}))
        assert ei.value.field == k
    with pytest.raises(vmm.UsageError, match=r"field 'rudder_x_H': x_r' \+ a_H x_H' = ") as ei:
        vmm.Ship(**dict(d, x_r=0.5, rudder_eps=1.0))
    assert ei.value.field == "rudder_x_H"
    s = vmm.Ship(**dict(d, x_r=0.5))  # the defaults: usable without the rudder term
    s.write(tmp_path / "s.ship")
    assert vmm.Ship.read(tmp_path / "s.ship").to_dict() == s.to_dict()
    s = vmm.Ship(**dict(d, rudder_gamma_p=0.5))
    s.write(tmp_path / "g.ship")
    assert vmm.Ship.read(tmp_path / "g.ship").to_dict() == s.to_dict()


def test_run_data_outlives_its_run(root, tmp_path):
    """Run.read(p).data (the Run itself not kept) stays the file's values after the Run object is
    gone and its memory could be reused; run in a child: a dangling view used to crash."""
    path = os.path.join(root, "data", "wpcc_sim", "zigzag_10_10.csv")
    code = """
import gc, sys, numpy as np, vmm
d = vmm.Run.read(sys.argv[1]).data
col = vmm.Run.read(sys.argv[1])["psi"]
gc.collect()
junk = [vmm.Run.read(sys.argv[1]) for _ in range(4)]
del junk
gc.collect()
filler = [np.full(10**5, 7.0) for _ in range(20)]
ref = np.loadtxt(sys.argv[1], delimiter=",", skiprows=1)
names = open(sys.argv[1]).readline().strip().split(",")
assert d.shape == ref.shape, (d.shape, ref.shape)
assert np.array_equal(d, ref), "the view changed"
assert np.array_equal(col, ref[:, names.index("psi")])
print("ok")
"""
    p = subprocess.run([sys.executable, "-c", code, path], capture_output=True, text=True)
    assert p.returncode == 0 and p.stdout.strip() == "ok", (p.returncode, p.stdout, p.stderr)


def test_partials_merge_and_pickle(ship, runs):
    """Per-run partials, pickled and merged, solve to the joined accumulation's coefficients."""
    init = vmm.brix(ship)
    o, _ = vmm.identify_options(ship)
    from vmm._vmm import ffi
    sms = [vmm.smooth(ship, init, r, ffi.addressof(o.first), trim=o.trim, acc_span=o.acc_span) for r in runs]
    parts = [pickle.loads(pickle.dumps(vmm.accumulate(ship, s, "mavmm", init))) for s in sms]
    assert len(pickle.dumps(parts[0])) < 100_000          # fixed size, no samples
    chained = parts[0]
    for s in sms[1:]:
        chained = vmm._identify.accumulate_onto(chained, s)
    tree = vmm.merge([vmm.merge(parts[:2]), vmm.merge(parts[2:])])
    assert tree.nused == chained.nused == sum(p.nused for p in parts)
    m1 = vmm.solve(ship, chained)[0].coefficients()
    m2 = vmm.solve(ship, tree)[0].coefficients()
    ref = vmm.identify(ship, runs, passes=1).regressed.coefficients()
    for k in ref:
        assert m1[k] == ref[k], k                        # same additions in the same order
        assert m2[k] == pytest.approx(ref[k], rel=1e-6, abs=1e-12), k


@pytest.mark.parametrize("kw,field,msg", [
    (dict(trim=float("nan")), "trim", "field 'trim': nan: must be a number 0..1e+06"),
    (dict(trim=float("inf")), "trim", "field 'trim': inf: must be a number 0..1e+06"),
    (dict(acc_span=-0.1), "acc_span", "field 'acc_span': -0.1: must be a number 0..1e+06"),
    (dict(oem_max_iter=-1), "oem_max_iter", "field 'oem_max_iter': -1: must be a whole number 1..1000"),
    (dict(passes=0), "passes", "field 'passes': 0: must be a whole number 1..20"),
    (dict(rank_tol=float("nan")), "rank_tol", "field 'rank_tol': nan: must be finite"),
    (dict(later={"q_u": -1.0}), "later.q_u", "field 'later.q_u': must be a finite value >= 0"),
])
def test_identify_options_checked_by_the_library(ship, tmp_path, kw, field, msg):
    """An identify option out of the range the CLI's table states is refused by the library's
    vmm_identify_opts_check: a UsageError with its message and .field, raised before any run is
    read (the run here does not exist)."""
    with pytest.raises(vmm.UsageError) as ei:
        vmm.identify(ship, [str(tmp_path / "missing.csv")], **kw)
    assert ei.value.message.startswith(msg), ei.value.message
    assert ei.value.field == field


def test_identify_options_bad_kind_and_bounds(ship):
    """A kind outside vmm_model_kind (set on the C options, past Python's own check) is the
    library's UsageError naming the field; the bounds of the CLI's ranges pass."""
    from vmm import _identify
    o, _ = vmm.identify_options(ship, trim=0.0, acc_span=1e6, oem_max_iter=1000, passes=20)
    _identify._check_options(o)
    for name, value in (("kind", 7), ("filter_kind", 4), ("xudot_sign", 2), ("thrust_source", 5)):
        o, _ = vmm.identify_options(ship)
        setattr(o, name, value)
        with pytest.raises(vmm.UsageError, match="field '%s': %d: must be" % (name, value)) as ei:
            _identify._check_options(o)
        assert ei.value.field == name
    with pytest.raises(vmm.UsageError, match="kind 7: one of lvmm"):  # Python's own, before
        vmm.identify_options(ship, kind=7)
