"""Ship, model and run objects, simulation, filtering and identification over the C library."""
from __future__ import annotations

import math
import os
import tempfile
from dataclasses import dataclass, field, asdict
from typing import Any, Callable, Dict, Iterator, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

from ._vmm import ffi, lib
from .errors import Error, UsageError, from_message

PathLike = Union[str, "os.PathLike[str]"]
FloatArray = npt.NDArray[np.float64]
CData = Any  # a cffi object (vmm._vmm.ffi): a C struct, array or pointer
KINDS = {"lvmm": lib.VMM_LVMM, "avmm": lib.VMM_AVMM, "mavmm": lib.VMM_MAVMM}
_KIND_NAME = {v: k for k, v in KINDS.items()}
SHIP_FIELDS = ("L", "B", "T", "CB", "volume", "m", "I_z", "x_G", "rho", "n_prop", "D", "x_p", "x_r",
               "w_p0", "tdf", "lambda", "speed", "rudder_rate", "has_propeller", "kt", "wake_pos", "wake_neg",
               "rudder_eps", "rudder_kappa", "rudder_eta", "rudder_gamma_p", "rudder_gamma_m", "rudder_l_R",
               "rudder_a_H", "rudder_x_H")
ADDED_MASSES = ("Xudot", "Yvdot", "Yrdot", "Nvdot", "Nrdot")


def _new_err() -> CData:
    e = ffi.new("vmm_err *")
    e.sample = -1
    return e


def _raise(err: CData, path: Optional[str] = None) -> None:
    raise from_message(ffi.string(err.msg).decode("utf-8", "replace"), path)


def _check(rc: int, err: CData, path: Optional[str] = None) -> None:
    if rc != 0:
        _raise(err, path)


def _status(st: int, what: str) -> None:
    if st != lib.VMM_OK:
        raise Error("%s: %s" % (what, ffi.string(lib.vmm_status_str(st)).decode()))


def _kind(kind: Union[str, int]) -> int:
    if isinstance(kind, str):
        try:
            return int(KINDS[kind.lower()])
        except KeyError:
            raise UsageError("kind %r: one of lvmm, avmm, mavmm" % kind) from None
    if isinstance(kind, bool) or not isinstance(kind, int) or kind not in _KIND_NAME:
        raise UsageError("kind %r: one of lvmm, avmm, mavmm (or vmm.KINDS' values)" % (kind,))
    return int(kind)


def _choice(value: Any, table: Dict[str, int], what: str) -> int:
    """table[value]; UsageError naming what and the choices otherwise."""
    try:
        return table[value]
    except (KeyError, TypeError):
        raise UsageError("%s %r: one of %s" % (what, value, ", ".join(table))) from None


THRUST_SOURCES = {"given": 0, "rev": 1}
XUDOT_SIGNS = {"published": 0, "physical": 1}
FILTER_SETTINGS = ("q_u", "q_v", "q_r", "e_pos", "e_psi", "h", "gate", "rk4", "forward_only", "n_init", "p0",
                   "keep_cov")


def _setfield(dst: CData, name: str, value: Any, what: str) -> None:
    """dst.name = value; UsageError naming what and name when the C field cannot take the value."""
    try:
        setattr(dst, name, value)
    except (TypeError, OverflowError, ValueError) as e:
        raise UsageError("%s %s=%r: %s" % (what, name, value, e)) from None


def _finite(value: Any, what: str, field: Optional[str] = None) -> float:
    """float(value), finite; UsageError naming what (and its .field) otherwise."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise UsageError("%s: %r is not a number" % (what, value), field=field) from None
    if not math.isfinite(v):
        raise UsageError("%s: %r is not finite" % (what, v), field=field)
    return v


def _set_filter_settings(s: CData, values: Dict[str, Any], what: str = "filter setting") -> None:
    """The named fields of a vmm_filter_settings (FILTER_SETTINGS; p0 "method" or "data")."""
    for k, v in values.items():
        if k not in FILTER_SETTINGS:
            raise UsageError("%s %r: one of %s" % (what, k, " ".join(FILTER_SETTINGS)))
        if k == "p0" and isinstance(v, str):
            v = _choice(v, {"method": 0, "data": 1}, "%s p0" % what)
        _setfield(s, k, v, what)


def _b(path: PathLike) -> bytes:
    return os.fsencode(os.fspath(path))


def _f64(a: Any, name: str, ndim: int, cols: Optional[int] = None) -> FloatArray:
    """a as a C-contiguous float64 array (no copy when it already is one); ValueError naming it."""
    arr = np.asarray(a)
    if arr.dtype.kind not in "fiu":
        raise UsageError("%s: dtype %s, expected float64" % (name, arr.dtype))
    arr = np.ascontiguousarray(arr, dtype=np.float64)
    if arr.ndim != ndim or (cols is not None and arr.shape[-1] != cols):
        want = "(n,)" if ndim == 1 else "(n, %s)" % (cols if cols is not None else "k")
        raise UsageError("%s: shape %s, expected %s" % (name, arr.shape, want))
    return arr


def _dptr(arr: FloatArray) -> CData:
    return ffi.cast("double *", ffi.from_buffer(arr))


# ---------------------------------------------------------------------------- ship
class Ship:
    """A ship (vmm/ship.h). Ship.read(path), Ship(**values), .to_dict(), .write(path)."""

    def __init__(self, **values: Any) -> None:
        self._c = ffi.new("vmm_ship *")
        lib.vmm_ship_rudder_defaults(self._c)  # the rudder term's inflow parameters, as a ship file's
        for k, v in values.items():
            self[k] = v
        if values:
            st = lib.vmm_ship_check(self._c)
            issue = ffi.new("vmm_ship_issue *")
            if st == lib.VMM_ERANGE and lib.vmm_ship_plausible(self._c, issue) != lib.VMM_OK:
                raise UsageError("ship field '%s': implausible: %s = %.6g, the plausible range is [%g, %g]" % (
                    ffi.string(issue.field).decode(), ffi.string(issue.ratio).decode(), issue.value, issue.lo,
                    issue.hi), field=ffi.string(issue.field).decode())
            if st == lib.VMM_EINVAL:
                raise UsageError("ship: invalid value (vmm_ship_check: L, B, T, CB <= 1, volume, m, I_z, rho, "
                                 "lambda > 0; n_prop >= 0; tdf < 1; speed, rudder_rate >= 0; x_r != 0; with "
                                 "has_propeller: n_prop >= 1, D > 0, 0 <= w_p0 < 1)")
            _status(st, "ship")
            self._rudder_check()

    def _rudder_check(self) -> None:
        """The rudder inflow (vmm_ship_rudder_check) when a rudder_* field differs from its default,
        as a ship file that gives one is checked: what .write() writes, Ship.read() reads back."""
        d = ffi.new("vmm_ship *")
        lib.vmm_ship_rudder_defaults(d)
        if all(getattr(self._c, k) == getattr(d, k) for k in SHIP_FIELDS if k.startswith("rudder_")
               and k != "rudder_rate"):
            return
        buf, field = ffi.new("char[512]"), ffi.new("const char **")
        if lib.vmm_ship_rudder_problem(buf, 512, self._c, field) != 0:
            raise UsageError("ship %s" % ffi.string(buf).decode("utf-8", "replace"),
                             field=ffi.string(field[0]).decode())

    @classmethod
    def read(cls, path: PathLike) -> "Ship":
        s = cls()
        err = _new_err()
        _check(lib.vmm_ship_read(s._c, _b(path), err), err, os.fspath(path))
        return s

    def write(self, path: PathLike) -> None:
        """Writes the ship file (vmm_ship_write); FileError when it cannot."""
        err = _new_err()
        _check(lib.vmm_ship_write(self._c, _b(path), err), err, os.fspath(path))

    def __getitem__(self, k: str) -> Any:
        if k not in SHIP_FIELDS:
            raise KeyError(k)
        v = getattr(self._c, k)
        return list(v) if k in ("kt", "wake_pos", "wake_neg") else v

    def __setitem__(self, k: str, v: Any) -> None:
        if k not in SHIP_FIELDS:
            raise UsageError("ship field %r: one of %s" % (k, " ".join(SHIP_FIELDS)))
        if k in ("kt", "wake_pos", "wake_neg"):
            arr = getattr(self._c, k)
            vals = list(v)
            if len(vals) != len(arr):
                raise UsageError("ship field %r: %d values expected" % (k, len(arr)))
            for i, x in enumerate(vals):
                arr[i] = _finite(x, "ship field %r" % k, k)
        elif k in ("n_prop", "has_propeller"):
            _setfield(self._c, k, v, "ship field")
        else:
            setattr(self._c, k, _finite(v, "ship field %r" % k, k))

    def __getattr__(self, k: str) -> Any:
        if k.startswith("_") or k not in SHIP_FIELDS:
            raise AttributeError(k)
        return self[k]

    def to_dict(self) -> Dict[str, object]:
        """{field: value} of every ship field (SI units, as in the ship file)."""
        return {k: self[k] for k in SHIP_FIELDS}

    def __reduce__(self) -> Tuple[Any, ...]:
        return (_ship_from_bytes, (bytes(ffi.buffer(self._c)),))


def _ship_from_bytes(b: bytes) -> Ship:
    s = Ship()
    ffi.memmove(s._c, b, len(b))
    return s


# ---------------------------------------------------------------------------- model
class Model:
    """A model of one kind for a ship (vmm/model.h): coefficients, standard errors, flags and the
    added masses, by the method's names (Xu, Yvvdelta, ...)."""

    def __init__(self, kind: Union[str, int], ship: Ship, **coefficients: float) -> None:
        self.ship = ship
        self._c = ffi.new("vmm_model *")
        _status(lib.vmm_model_init(self._c, _kind(kind), ship._c), "model")
        for k, v in coefficients.items():
            self[k] = v
        if coefficients:
            lib.vmm_model_apply_ties(self._c)

    @classmethod
    def _wrap(cls, c: CData, ship: Ship) -> "Model":
        m = cls.__new__(cls)
        m.ship = ship
        m._c = ffi.new("vmm_model *")
        ffi.memmove(m._c, c if isinstance(c, ffi.CData) and ffi.typeof(c).kind == "pointer" else ffi.addressof(c),
                    ffi.sizeof("vmm_model"))
        return m

    @classmethod
    def read(cls, path: PathLike, ship: Ship) -> "Model":
        m = cls("mavmm", ship)
        err = _new_err()
        _check(lib.vmm_params_read(m._c, ship._c, _b(path), err), err, os.fspath(path))
        return m

    def write(self, path: PathLike) -> None:
        """Writes the parameter file (vmm_params_write): coefficients, standard errors, flags."""
        err = _new_err()
        _check(lib.vmm_params_write(self._c, _b(path), err), err, os.fspath(path))

    @property
    def kind(self) -> str:
        return _KIND_NAME[int(self._c.kind)]

    def _terms(self) -> Iterator[Tuple[str, int, int]]:
        buf = ffi.new("char[]", lib.VMM_NAME_MAX)
        for d, n in ((0, self._c.nX), (1, self._c.nYN), (2, self._c.nYN)):
            for k in range(n):
                lib.vmm_model_term_name(buf, lib.VMM_NAME_MAX, self._c, d, k)
                yield ffi.string(buf).decode(), d, k

    def _arrays(self, d: int) -> Tuple[CData, CData, CData]:
        c = self._c
        return ((c.X, c.seX, c.flagX), (c.Y, c.seY, c.flagY), (c.N, c.seN, c.flagN))[d]

    def names(self) -> List[str]:
        """The hydrodynamic terms' names (X, then Y, then N, in the model's order)."""
        return [n for n, _, _ in self._terms()]

    def coefficients(self) -> Dict[str, float]:
        """{name: value} of every hydrodynamic term (prime units)."""
        return {n: self._arrays(d)[0][k] for n, d, k in self._terms()}

    def standard_errors(self) -> Dict[str, float]:
        """{name: standard error} (0 where unknown)."""
        return {n: self._arrays(d)[1][k] for n, d, k in self._terms()}

    def flags(self) -> Dict[str, str]:
        """{name: "free" | "fixed" | "tied"}."""
        names = {0: "free", 1: "fixed", 2: "tied"}
        return {n: names[self._arrays(d)[2][k]] for n, d, k in self._terms()}

    def added_masses(self) -> Dict[str, float]:
        """{Xudot, Yvdot, Yrdot, Nvdot, Nrdot} (prime units)."""
        return {k: getattr(self._c, k) for k in ADDED_MASSES}

    def __getitem__(self, name: str) -> float:
        if name in ADDED_MASSES:
            return float(getattr(self._c, name))
        for n, d, k in self._terms():
            if n == name:
                return float(self._arrays(d)[0][k])
        raise KeyError(name)

    def __setitem__(self, name: str, value: float) -> None:
        if name in ADDED_MASSES:
            setattr(self._c, name, _finite(value, "added mass %r" % name, name))
            return
        for n, d, k in self._terms():
            if n == name:
                self._arrays(d)[0][k] = _finite(value, "coefficient %r" % name, name)
                return
        raise UsageError("coefficient %r: not a term of the %s model" % (name, self.kind))

    def table(self) -> List[Tuple[str, float, float, str]]:
        """(name, value, se, flag) rows in the order of the CLI's coefficient table."""
        f = self.flags()
        se = self.standard_errors()
        return [(n, v, se[n], f[n]) for n, v in self.coefficients().items()]

    def __reduce__(self) -> Tuple[Any, ...]:
        c = self._c
        state = dict(kind=int(c.kind), linear_eom=c.linear_eom, tie_rudder=c.tie_rudder, x_r_prime=c.x_r_prime,
                     am={k: getattr(c, k) for k in ADDED_MASSES},
                     arrays=[[list(a) for a in self._arrays(d)] for d in range(3)])
        return (_model_from_state, (self.ship, state))

    def _uses_thrust(self) -> bool:
        return bool(lib.vmm_model_uses_thrust(self._c))


def _model_from_state(ship: Ship, st: Dict[str, Any]) -> Model:
    m = Model(st["kind"], ship)
    c = m._c
    c.linear_eom, c.tie_rudder, c.x_r_prime = st["linear_eom"], st["tie_rudder"], st["x_r_prime"]
    for k, v in st["am"].items():
        setattr(c, k, v)
    for d in range(3):
        for dst, src in zip(m._arrays(d), st["arrays"][d]):
            for i, v in enumerate(src):
                dst[i] = v
    return m


def brix(ship: Ship, xudot_sign: str = "published") -> Model:
    """The semi-empirical LVMM of the method's sec. 6 (Brix)."""
    m = Model("lvmm", ship)
    sign = _choice(xudot_sign, XUDOT_SIGNS, "xudot_sign")
    _status(lib.vmm_brix(m._c, ship._c, sign), "brix")
    return m


# ---------------------------------------------------------------------------- runs
class Run:
    """A run (time series): columns by name. Run.read(path) keeps the file's line numbers for
    messages; Run.from_columns(time=..., x0=..., ...) or Run(array, names) wrap numpy data (no copy
    when the array is C-contiguous float64)."""

    def __init__(self, data: Any = None, names: Optional[Sequence[str]] = None, path: Optional[str] = None) -> None:
        self.path = path
        self._owned = False
        self._c = ffi.new("vmm_run *")
        lib.vmm_run_init(self._c)
        if data is not None:
            arr = _f64(data, "data", 2, len(names) if names is not None else None)
            if names is None:
                raise UsageError("names: required with data")
            self._keep = [arr, [ffi.new("char[]", n.encode()) for n in names]]
            self._names = ffi.new("char *[]", self._keep[1])
            self._c.n = arr.shape[0]
            self._c.ncol = arr.shape[1]
            self._c.cap = arr.shape[0]
            self._c.names = self._names
            self._c.data = _dptr(arr)
            self._c.lines = ffi.NULL

    @classmethod
    def from_columns(cls, **cols: Any) -> "Run":
        names = list(cols)
        arr = np.column_stack([np.asarray(cols[n], dtype=np.float64) for n in names])
        return cls(arr, names)

    @classmethod
    def read(cls, path: PathLike) -> "Run":
        r = cls(path=os.fspath(path))
        err = _new_err()
        _check(lib.vmm_run_read(r._c, _b(path), err), err, os.fspath(path))
        r._owned = True
        return r

    @classmethod
    def _adopt(cls, c: CData, path: Optional[str] = None) -> "Run":
        r = cls(path=path)
        r._c = c
        r._owned = True
        return r

    def __del__(self) -> None:
        if getattr(self, "_owned", False):
            lib.vmm_run_free(self._c)
            self._owned = False

    def write(self, path: PathLike) -> None:
        """Writes the run file (vmm_run_write, CSV with a header)."""
        err = _new_err()
        _check(lib.vmm_run_write(self._c, _b(path), err), err, os.fspath(path))

    @property
    def columns(self) -> List[str]:
        return [ffi.string(self._c.names[j]).decode() for j in range(self._c.ncol)]

    @property
    def data(self) -> FloatArray:
        """(n, ncol) float64 view of the C data (no copy). The view holds the Run: the C buffer
        lives as long as the view does (`Run.read(p).data` is safe)."""
        n, k = self._c.n, self._c.ncol
        if n == 0:
            return np.zeros((0, k))
        return np.asarray(_RunView(self, int(n), int(k)))

    def __len__(self) -> int:
        return int(self._c.n)

    def __getitem__(self, name: str) -> FloatArray:
        return self.data[:, self.columns.index(name)]

    def to_dict(self) -> Dict[str, FloatArray]:
        """{column: a copy of its values}."""
        d = self.data
        return {n: d[:, j].copy() for j, n in enumerate(self.columns)}

    def to_dataframe(self) -> Any:
        """A pandas DataFrame of a copy of the data."""
        import pandas as pd
        return pd.DataFrame(self.data.copy(), columns=self.columns)

    def __reduce__(self) -> Tuple[Any, ...]:
        return (_run_from_state, (self.data.copy(), self.columns, self.path))


class _RunView:
    """The base of Run.data: numpy's array interface over the C buffer, holding the Run (so that
    vmm_run_free runs only after the last view is gone)."""

    def __init__(self, run: Run, n: int, k: int) -> None:
        self.run = run
        self.__array_interface__ = {"shape": (n, k), "typestr": "<f8", "version": 3,
                                    "data": (int(ffi.cast("uintptr_t", run._c.data)), False)}


def _run_from_state(data: FloatArray, names: List[str], path: Optional[str]) -> Run:
    r = Run(data, names)
    r.path = path
    return r


def _as_run(run: Union[Run, PathLike]) -> Run:
    return run if isinstance(run, Run) else Run.read(run)


# ---------------------------------------------------------------------------- manoeuvres
@dataclass
class Metrics:
    """Manoeuvre metrics (vmm/host/metrics.h): [m], [s], [deg]; NaN where not reached."""
    is_zigzag: bool
    rudder_deg: float
    trigger_deg: float
    advance: float
    transfer: float
    tactical_diameter: float
    t90: float
    t180: float
    first_overshoot: float
    second_overshoot: float
    L_over_V: float
    advance_limit: float
    tactical_diameter_limit: float
    first_overshoot_limit: float
    second_overshoot_limit: float
    imo: str
    speed: float
    thrust: float
    rev: float

    def to_dict(self) -> Dict[str, object]:
        """The metrics as a dict."""
        return asdict(self)


def _metrics(c: CData) -> Metrics:
    kw = {f: getattr(c, f) for f in Metrics.__dataclass_fields__ if f not in ("imo", "is_zigzag")}
    return Metrics(is_zigzag=bool(c.is_zigzag), imo={0: "none", 1: "pass", 2: "fail"}[int(c.imo)], **kw)


def _system(ship: Ship, model: Model, thrust_source: str = "given") -> CData:
    sys = ffi.new("vmm_system *")
    src = _choice(thrust_source, THRUST_SOURCES, "thrust_source")
    _status(lib.vmm_system_init(sys, ship._c, model._c, src), "system")
    return sys


def _positive(**values: Optional[float]) -> None:
    """The CLI's checks of --dt, --duration, --rtol (< 1 too) and an atol: finite and > 0 (the C
    library takes a value <= 0 for its default). None: not given."""
    for name, value in values.items():
        hi = 1.0 if name == "rtol" else math.inf
        if value is not None and not (0 < _finite(value, name) < hi):
            raise UsageError("%s %r: must be > 0%s" % (name, value, "" if hi == math.inf else " and < %g" % hi))


def _manoeuvre(ship: Ship, manoeuvre: str, speed: Optional[float], thrust: Optional[float], rev: Optional[float],
               rudder_rate: Optional[float], duration: Optional[float], dt: Optional[float],
               replay: Optional[Union["Run", PathLike]]) -> Tuple[CData, List[Any]]:
    m = ffi.new("vmm_manoeuvre *")
    lib.vmm_manoeuvre_default(m, ship._c)
    keep: List[Any] = []
    _positive(dt=dt, duration=duration)
    if not isinstance(manoeuvre, str):
        raise UsageError("manoeuvre %r: a string, turning:A, zigzag:A/B or replay:FILE" % (manoeuvre,))
    kind, _, arg = manoeuvre.partition(":")
    deg = math.pi / 180
    if kind == "replay":
        if replay is None and not arg:
            raise UsageError("manoeuvre %r: expected replay:RUN.csv or replay=Run" % manoeuvre)
        r = _as_run(replay if replay is not None else arg)
        keep.append(r)
        m.kind = lib.VMM_MAN_REPLAY
        m.replay = r._c
        nm = ffi.new("char[]", (r.path or "replay").encode())
        keep.append(nm)
        m.replay_name = nm
    else:
        # turning:A and zigzag:A/B as the CLI reads them (vmm_manoeuvre_parse: its checks, its messages)
        err = _new_err()
        if lib.vmm_manoeuvre_parse(m, ffi.NULL, manoeuvre.encode(), err) != 0:
            raise UsageError(ffi.string(err.msg).decode("utf-8", "replace"))
    if speed is not None:
        m.speed = speed
    if rudder_rate is not None:
        m.rudder_rate = rudder_rate * deg
    if thrust is not None:
        m.approach, m.thrust = lib.VMM_APPROACH_THRUST, thrust
    if rev is not None:
        m.approach, m.rev = lib.VMM_APPROACH_REV, rev
    if duration is not None:
        m.duration = duration
    if dt is not None:
        m.dt_out = dt
    return m, keep


def simulate(ship: Ship, model: Model, manoeuvre: str = "turning:35", *, speed: Optional[float] = None,
             thrust: Optional[float] = None, rev: Optional[float] = None, rudder_rate: Optional[float] = None,
             duration: Optional[float] = None, dt: Optional[float] = None,
             replay: Optional[Union[Run, PathLike]] = None, integrator: str = "cvode",
             rtol: Optional[float] = None, atol: Optional[float] = None, thrust_source: str = "given",
             dataframe: bool = False, _predict: bool = False) -> Tuple[Metrics, Any]:
    """Simulates a manoeuvre ("turning:A", "zigzag:A/B" in degrees, "replay:FILE" or replay=Run).
    speed [m/s], thrust [N], rev [1/s], rudder_rate [deg/s], duration [s], dt [s] as the CLI.
    Returns (Metrics, track): the track a dict of numpy columns, or a pandas DataFrame; metrics
    not reached in the simulated time are NaN (predict() raises instead)."""
    sys = _system(ship, model, thrust_source)
    _positive(rtol=rtol, atol=atol)
    use_rk4 = _choice(integrator, {"cvode": 0, "rk4": 1}, "integrator")
    m, keep = _manoeuvre(ship, manoeuvre, speed, thrust, rev, rudder_rate, duration, dt, replay)
    o = ffi.new("vmm_sim_opts *")
    lib.vmm_sim_opts_default(o)
    if use_rk4:
        o.integrator = lib.VMM_SIM_RK4
    if rtol is not None:
        o.rtol = rtol
    if atol is not None:
        o.atol = atol
    if dt is not None:
        o.dt_out = dt
    out = ffi.new("vmm_metrics *")
    track = ffi.new("vmm_run *")
    lib.vmm_run_init(track)
    err = _new_err()
    if _predict:
        rc = lib.vmm_predict_manoeuvre(out, sys, m, o, track, err)
    else:
        rc = lib.vmm_manoeuvre_run(out, track, sys, m, o, ffi.new("vmm_sim_stats *"), err)
    run = Run._adopt(track)
    _check(rc, err)
    del keep
    return _metrics(out), (run.to_dataframe() if dataframe else run.to_dict())


def predict(ship: Ship, model: Model, manoeuvre: str = "turning:35", **kw: Any) -> Metrics:
    """The metrics of `vmm predict` (advance, transfer, tactical diameter, overshoots, IMO): the
    simulation runs until they are reached (an error if they are not)."""
    return simulate(ship, model, manoeuvre, _predict=True, **kw)[0]


def monte_carlo(ship: Ship, params_path: PathLike, manoeuvre: str = "turning:35", n: int = 100,
                seed: int = 1, **kw: Any) -> Dict[str, Union[float, str]]:
    """`vmm predict --monte-carlo n --seed seed`: n draws from the covariance kept beside the
    parameter file (params_path + ".cov", else its standard errors); {metric_mean|_p2.5|_p97.5: v}."""
    model = Model.read(params_path, ship)
    sys = _system(ship, model, kw.pop("thrust_source", "given"))
    m, keep = _manoeuvre(ship, manoeuvre, kw.pop("speed", None), kw.pop("thrust", None), kw.pop("rev", None),
                         kw.pop("rudder_rate", None), kw.pop("duration", None), kw.pop("dt", None), None)
    o = ffi.new("vmm_sim_opts *")
    lib.vmm_sim_opts_default(o)
    err = _new_err()
    with tempfile.TemporaryDirectory() as d:
        p = os.path.join(d, "mc.txt")
        f = lib.fopen(p.encode(), b"w")
        rc = lib.vmm_predict_monte_carlo(f, sys, m, o, _b(params_path), n, seed, err)
        lib.fclose(f)
        _check(rc, err, os.fspath(params_path))
        out: Dict[str, Union[float, str]] = {}
        for line in open(p):
            parts = line.split()
            if len(parts) == 2 and not line.startswith("#"):
                try:
                    out[parts[0]] = float(parts[1])
                except ValueError:
                    out[parts[0]] = parts[1]
    return out


# ---------------------------------------------------------------------------- filter
def filter_settings(preset: Optional[str] = None, **values: Any) -> CData:
    """A vmm_filter_settings (q_u, q_v, q_r, e_pos, e_psi, h, gate, rk4, forward_only, n_init)."""
    s = ffi.new("vmm_filter_settings *")
    lib.vmm_filter_settings_default(s)
    _set_filter_settings(s, values)
    err = _new_err()
    _check(lib.vmm_filter_settings_check(s, err), err)
    return s


def filter(ship: Ship, model: Model, t: npt.ArrayLike, z: npt.ArrayLike, delta: npt.ArrayLike,
           thrust: Optional[npt.ArrayLike] = None, rev: Optional[npt.ArrayLike] = None, *,
           thrust_source: str = "given", acc_span: float = 0.0, **settings: Any) -> Dict[str, FloatArray]:
    """EKF + RTS (or EKF alone with forward_only=1) of measurements z[n, 3] = x0, y0, psi
    ([m], [m], [rad]; NaN: missing) at t[n] [s] with the controls delta[n] [rad], thrust[n] [N],
    rev[n] [1/s]. Returns t, x[n, 6] (x0 y0 psi u v r), Pdiag[n, 6] (the variances of x),
    acc[n, 3], nis; with keep_cov=1 also P[n, 6, 6], the whole covariance of each sample."""
    t = _f64(t, "t", 1)
    n = t.shape[0]
    z = _f64(z, "z", 2, 3)
    if z.shape[0] != n:
        raise UsageError("z: %d rows, t has %d" % (z.shape[0], n))
    c = ffi.new("vmm_controls[]", max(n, 1))
    cols: Dict[str, FloatArray] = {}
    if thrust is None and model._uses_thrust() and thrust_source == "given":
        raise UsageError("thrust: required, the %s model has thrust terms" % model.kind)
    if rev is None and thrust_source == "rev":
        raise UsageError("rev: required with thrust_source='rev'")
    for name, a in (("delta", delta), ("thrust", thrust), ("rev", rev)):
        a = np.zeros(n) if a is None else _f64(a, name, 1)
        if a.shape[0] != n:
            raise UsageError("%s: %d values, t has %d" % (name, a.shape[0], n))
        cols[name] = a
    ca = np.frombuffer(ffi.buffer(c), dtype=np.float64).reshape(-1, 3)
    ca[:n, 0], ca[:n, 1], ca[:n, 2] = cols["delta"], cols["thrust"], cols["rev"]
    sys = _system(ship, model, thrust_source)
    s = filter_settings(**settings)
    res = ffi.new("vmm_filter_result *")
    lib.vmm_filter_result_init(res)
    err = _new_err()
    try:
        rc = lib.vmm_py_filter_run(res, _dptr(t), _dptr(z), c, n, sys, s, err)
        _check(rc, err)
        if acc_span > 0 and lib.vmm_filter_accelerations(res, acc_span):
            raise Error("out of memory")

        def arr(p: CData, k: int) -> FloatArray:
            return np.frombuffer(ffi.buffer(p, n * k * 8), dtype=np.float64).copy()
        out = dict(t=arr(res.t, 1), x=arr(res.x, 6).reshape(n, 6), Pdiag=arr(res.Pdiag, 6).reshape(n, 6),
                   acc=arr(res.acc, 3).reshape(n, 3), nis=arr(res.nis, 1))
        if res.Pup != ffi.NULL:
            P = np.empty((n, 6, 6))
            for k in range(n):
                if lib.vmm_filter_cov(ffi.cast("double *", P[k].ctypes.data), res, k):
                    raise Error("filter: no covariance history")
            out["P"] = P
    finally:
        lib.vmm_filter_result_free(res)
    return out


class Dynamics:
    """The model's equations of motion as f(x[6], delta [rad], thrust [N], rev [1/s]) -> xdot[6]
    (vmm_system_f; SI, earth-fixed x0, y0, psi and body u, v, r); .system is the vmm_system."""

    def __init__(self, ship: Ship, model: Model, thrust_source: str = "given") -> None:
        self.system = _system(ship, model, thrust_source)
        self._xdot = ffi.new("vmm_real[6]")
        self._x = ffi.new("vmm_real[6]")
        self._u = ffi.new("vmm_controls *")

    def __call__(self, x: Sequence[float], delta: float, thrust: float = float("nan"),
                 rev: float = float("nan")) -> FloatArray:
        if len(x) != 6:
            raise UsageError("x: %d values, expected 6 (x0 y0 psi u v r)" % len(x))
        for i in range(6):
            self._x[i] = x[i]
        self._u.delta, self._u.thrust, self._u.rev = delta, thrust, rev
        _status(lib.vmm_system_f(self.system, self._xdot, ffi.NULL, self._x, self._u), "dynamics")
        return np.array([self._xdot[i] for i in range(6)])


def dynamics(ship: Ship, model: Model, thrust_source: str = "given") -> Dynamics:
    """The model's equations of motion as f(x[6], delta [rad], thrust [N], rev [1/s]) -> xdot[6]
    (vmm_system_f; SI, earth-fixed x0, y0, psi and body u, v, r)."""
    return Dynamics(ship, model, thrust_source)
