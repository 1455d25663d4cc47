"""The package's type hints: mypy --strict over python/vmm (its configuration in
python/pyproject.toml; vmm/_vmm.pyi types the cffi extension). mypy is Debian's python3-mypy
(scripts/install-deps.sh); where it is missing the test skips, except under CI, where it fails."""
import os
import subprocess
import sys

import pytest

HERE = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _mypy_available():
    try:
        import mypy  # noqa: F401
    except ImportError:
        return False
    return True


def test_mypy_strict(tmp_path):
    if not _mypy_available():
        if os.environ.get("CI"):
            pytest.fail("mypy is missing (Debian's python3-mypy: scripts/install-deps.sh)")
        pytest.skip("mypy is not installed (Debian's python3-mypy)")
    p = subprocess.run([sys.executable, "-m", "mypy", "--strict", "--config-file", "pyproject.toml",
                        "--cache-dir", str(tmp_path / "cache"), "vmm"], cwd=HERE, capture_output=True, text=True)
    assert p.returncode == 0, p.stdout + p.stderr
    assert "Success: no issues found" in p.stdout


def test_typed_package_installed():
    """py.typed and the extension's stub ship with the installed package (PEP 561)."""
    import vmm
    d = os.path.dirname(vmm.__file__)
    assert os.path.isfile(os.path.join(d, "py.typed")) and os.path.isfile(os.path.join(d, "_vmm.pyi"))


def test_hints_complete():
    """Every public function and method of the package has its parameters and return annotated
    (what mypy --strict checks as well, here without mypy)."""
    import inspect
    import vmm
    import vmm.dask
    missing = []
    objs = [(n, getattr(vmm, n)) for n in vmm.__all__] + [("dask.identify", vmm.dask.identify),
                                                        ("dask.refine", vmm.dask.refine)]
    for name, obj in objs:
        fns = [(name, obj)] if inspect.isfunction(obj) else []
        if inspect.isclass(obj):
            fns = [("%s.%s" % (name, k), v) for k, v in vars(obj).items()
                   if inspect.isfunction(v) and (not k.startswith("_") or k == "__init__")]
            fns += [("%s.%s" % (name, k), v.fget) for k, v in vars(obj).items() if isinstance(v, property)]
        for fname, f in fns:
            sig = inspect.signature(f)
            for pn, prm in sig.parameters.items():
                if pn in ("self", "cls"):
                    continue
                if prm.annotation is inspect.Parameter.empty:
                    missing.append("%s(%s)" % (fname, pn))
            if sig.return_annotation is inspect.Signature.empty:
                missing.append("%s -> ?" % fname)
    assert not missing, missing
    assert len(objs) > 30
