"""vmm: ship manoeuvring models identified from recorded trajectories (Python binding of the
vmm C library: the same core and host sources, compiled into vmm._vmm by cffi).

    import vmm
    ship = vmm.Ship.read("data/wpcc.ship")
    model = vmm.Model.read("data/wpcc_mavmm.params", ship)
    m = vmm.predict(ship, model, "turning:35", speed=0.96177, thrust=10.8529, rudder_rate=14.9)
    res = vmm.identify(ship, ["data/wpcc_sim/zigzag_10_10.csv", ...], kind="mavmm")

Typed: every public function and class carries type hints (PEP 561: py.typed; vmm._vmm, the
cffi extension, is typed by its stub _vmm.pyi).
Every call into C releases the GIL (cffi does so for each call). Errors raise vmm.Error
(FileError, ParseError with file, line, column, field; UsageError, also a ValueError, for bad
arguments and array shapes)."""
from .errors import Error, FileError, ParseError, UsageError, ComputeError
from .core import (Ship, Model, Run, Metrics, Dynamics, brix, simulate, predict, monte_carlo, filter,
                   filter_settings, dynamics, KINDS)
from ._vmm import ffi as _ffi, lib as _lib
from ._identify import (identify, identify_options, IdentifyResult, Regression, Smoothed, Partial,
                       Residuals, smooth, accumulate, merge, residuals, merge_residuals, solve, finish,
                       OemSpan, OemPartial, OemFit, oem_options, oem_partial, oem_run)

__all__ = ["Error", "FileError", "ParseError", "UsageError", "ComputeError", "Ship", "Model", "Run",
           "Metrics", "brix", "simulate", "predict", "monte_carlo", "filter", "filter_settings",
           "identify", "identify_options", "IdentifyResult", "Regression", "Smoothed", "Partial",
           "Residuals", "smooth", "accumulate", "merge", "residuals", "merge_residuals", "solve",
           "finish", "KINDS", "Dynamics", "OemSpan", "OemPartial", "OemFit", "oem_options", "oem_partial",
           "oem_run", "__version__"]

#: the version of the C library compiled in ("MAJOR.MINOR.PATCH", vmm_version(); = vmm --version's)
__version__: str = _ffi.string(_lib.vmm_version()).decode().split()[0]
