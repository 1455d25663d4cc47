"""Identification: the whole procedure (vmm_identify) and its map-reduce parts (vmm/host/partial.h)."""
from __future__ import annotations

import functools
import math
import os
from dataclasses import dataclass, field
from typing import Any, Callable, Dict, Iterable, List, Optional, Sequence, Tuple, Union

import numpy as np

from ._vmm import ffi, lib
from .core import (CData, FloatArray, Model, PathLike, Run, Ship, _as_run, _check, _choice, _dptr, _f64, _kind,
                   _new_err, _set_filter_settings, _setfield, _status, _system, brix, KINDS, THRUST_SOURCES,
                   XUDOT_SIGNS)
from .errors import Error, UsageError, usage_from_message

_OPT_NAMES = ("kind", "filter_kind", "passes", "initial", "xudot_sign", "thrust_source", "preset", "first",
              "later", "rank_tol", "trim", "acc_span", "progress", "drop_collinear", "output_error", "oem_max_iter")


def identify_options(ship: Ship, *, kind: Union[str, int] = "mavmm", filter_kind: Union[str, int] = "avmm",
                     passes: int = 2, initial: Optional[Model] = None, xudot_sign: str = "published",
                     thrust_source: str = "given", preset: Optional[str] = None,
                     first: Optional[Dict[str, Any]] = None, later: Optional[Dict[str, Any]] = None,
                     rank_tol: Optional[float] = None, trim: Optional[float] = None,
                     acc_span: Optional[float] = None, progress: bool = False, drop_collinear: bool = False,
                     output_error: bool = False, oem_max_iter: Optional[int] = None) -> Tuple[CData, CData]:
    """A vmm_identify_opts with the CLI's options (vmm identify --help): the covariance preset
    ("wide", "wpcc", "kvlcc2", "refine"), first/later filter settings overrides as dicts."""
    o = ffi.new("vmm_identify_opts *")
    lib.vmm_identify_opts_default(o)
    err = _new_err()
    if preset is not None:
        _check(lib.vmm_identify_opts_ship_preset(o, preset.encode(), err), err)
    o.kind, o.filter_kind = _kind(kind), _kind(filter_kind)
    _setfield(o, "passes", passes, "identify option")
    o.xudot_sign = _choice(xudot_sign, XUDOT_SIGNS, "xudot_sign")
    o.thrust_source = _choice(thrust_source, THRUST_SOURCES, "thrust_source")
    _set_filter_settings(o.first, first or {}, "first filter setting")
    _set_filter_settings(o.later, later or {}, "later filter setting")
    for name, value in (("rank_tol", rank_tol), ("trim", trim), ("acc_span", acc_span),
                        ("oem_max_iter", oem_max_iter)):
        if value is not None:
            _setfield(o, name, value, "identify option")
    o.progress, o.drop_collinear, o.output_error = int(progress), int(drop_collinear), int(output_error)
    keep = None
    if initial is not None:
        if not isinstance(initial, Model):
            raise UsageError("initial %r: a vmm.Model (e.g. vmm.Model.read(path, ship))" % (initial,))
        keep = ffi.new("vmm_model *", initial._c[0])
        o.initial = keep
    _check_options(o)
    return o, keep


def _check_options(o: CData) -> None:
    """vmm_identify_opts_check: a UsageError naming the field (.field) of the first option out of
    its range (the ranges of vmm identify's options)."""
    err = _new_err()
    if lib.vmm_identify_opts_check(o, err) != 0:
        raise usage_from_message(ffi.string(err.msg).decode("utf-8", "replace"))


@dataclass
class Regression:
    """One dof's regression: coefficients b, standard errors se, covariance cov [p, p] of the free
    terms named in names; sigma2, ssr, cond, n."""
    names: List[str]
    b: FloatArray
    se: FloatArray
    cov: FloatArray
    sigma2: float
    ssr: float
    cond: float
    n: int


@dataclass
class IdentifyResult:
    model: Model                 # the identified model (refined when output_error)
    regressed: Model             # the last pass's regression
    filter_model: Model          # the filter model of the last pass
    regressions: Dict[str, Regression]
    r2: Dict[str, float]
    nsamples: int
    nslow: int
    nruns: int
    dropped: str = ""
    filter_dropped: str = ""
    warning: str = ""
    refined: bool = False
    oem: Optional[Dict[str, Any]] = None
    skipped: Dict[str, str] = field(default_factory=dict)   # dask on_error="skip": run -> message


def _regressions(model: Model, regs: CData, nfree: Any, free_names: List[List[str]]) -> Dict[str, Regression]:
    out = {}
    for d, dof in enumerate("XYN"):
        r = regs[d]
        p = int(r.p)
        cov = np.array([r.cov[i] for i in range(p * p)]).reshape(p, p)
        out[dof] = Regression(free_names[d], np.array([r.b[i] for i in range(p)]),
                              np.array([r.se[i] for i in range(p)]), cov, r.sigma2, r.ssr, r.cond, int(r.n))
    return out


def _free_names(model: Model) -> List[List[str]]:
    fl = model.flags()
    names: List[List[str]] = [[], [], []]
    for n in model.names():
        if fl[n] == "free":
            names["XYN".index(n[0])].append(n)
    return names


def identify(ship: Ship, runs: Sequence[Union[Run, PathLike]], **options: Any) -> IdentifyResult:
    """The identification procedure (vmm_identify, as `vmm identify`) over runs (paths or Runs).
    Options as identify_options(). The C work runs with the GIL released."""
    o, keep = identify_options(ship, **options)  # checked before any run is read
    rs = [_as_run(r) for r in runs]
    names = [ffi.new("char[]", (r.path or "run%d" % i).encode()) for i, r in enumerate(rs)]
    res = ffi.new("vmm_identify_result *")
    lib.vmm_identify_result_init(res)
    err = _new_err()
    rp = ffi.new("vmm_run *[]", [r._c for r in rs])
    npp = ffi.new("char *[]", names)
    try:
        _check(lib.vmm_identify(res, ship._c, rp, npp, len(rs), o, err), err)
        model = Model._wrap(ffi.addressof(res.model), ship)
        regressed = Model._wrap(ffi.addressof(res.regressed), ship)
        fmodel = Model._wrap(ffi.addressof(res.filter_model), ship)
        oem = _oem_dict(res.oem) if res.refined else None
        return IdentifyResult(model, regressed, fmodel, _regressions(regressed, res.reg, res.nfree, _free_names(regressed)),
                              dict(zip("XYN", res.r2)), res.nsamples, res.nslow, res.nruns,
                              ffi.string(res.dropped).decode(), ffi.string(res.filter_dropped).decode(),
                              ffi.string(res.warning).decode(), bool(res.refined), oem)
    finally:
        lib.vmm_identify_result_free(res)


def _oem_dict(r: CData) -> Dict[str, Any]:
    """The refinement's result (a vmm_oem_result) as a dict: cost_start, cost, iterations,
    converged, sigma2, cov [ncoef, ncoef] (X, then Y, then N free terms), nobs, nparam, grad_rel,
    step_rel, dropped, sign_changes, per span rmse_start, rmse [m], npos and x_init [nspans, 6]."""
    n = int(r.nruns)
    return dict(cost_start=r.cost_start, cost=r.cost, iterations=int(r.iterations), converged=bool(r.converged),
                sigma2=r.sigma2, cov=np.array([r.cov[i] for i in range(r.ncoef ** 2)]).reshape(r.ncoef, r.ncoef),
                nobs=int(r.nobs), nparam=int(r.nparam), grad_rel=r.grad_rel, step_rel=r.step_rel,
                dropped=ffi.string(r.dropped).decode(), sign_changes=ffi.string(r.sign_changes).decode(),
                rmse_start=[r.rmse_start[i] for i in range(n)], rmse=[r.rmse[i] for i in range(n)],
                npos=[int(r.npos[i]) for i in range(n)],
                x_init=np.array([r.x_init[i] for i in range(6 * n)]).reshape(n, 6))


def _oem_warning(oem: Dict[str, Any], ndropped: int, warning: str) -> str:
    """warning with the refinement's own appended, as vmm_identify words them."""
    parts = [warning] if warning else []
    if not oem["converged"]:
        parts.append("the output-error refinement stopped at its iteration limit (%d), not converged"
                     % oem["iterations"])
    if oem["sign_changes"]:
        parts.append("the output-error refinement changed the sign of %.160s" % oem["sign_changes"])
    if ndropped:
        parts.append("output-error refinement: %d segments dropped (their simulation fails): %.120s"
                     % (ndropped, oem["dropped"]))
    return "; ".join(parts)[:255]


# ---------------------------------------------------------------------------- map and reduce
class Smoothed:
    """One run filtered and smoothed for the regression (vmm_smoothed_run): t, x[n, 6], acc[n, 3],
    controls[n, 3]. Stays on the worker that made it in vmm.dask."""

    def __init__(self, name: str, t: FloatArray, x: FloatArray, acc: FloatArray, c: FloatArray) -> None:
        self.name, self.t, self.x, self.acc, self.c = name, t, x, acc, c
        self._cname = ffi.new("char[]", name.encode())

    def _c(self) -> CData:
        d = ffi.new("vmm_smoothed_run *")
        d.n = self.t.shape[0]
        d.t = ffi.cast("double *", ffi.from_buffer(self.t))
        d.x = ffi.cast("double *", ffi.from_buffer(self.x))
        d.acc = ffi.cast("double *", ffi.from_buffer(self.acc))
        d.c = ffi.cast("vmm_controls *", ffi.from_buffer(self.c))
        d.name = self._cname
        return d

    def __reduce__(self) -> Tuple[Any, ...]:
        return (Smoothed, (self.name, self.t, self.x, self.acc, self.c))


def smooth(ship: Ship, filter_model: Model, run: Union[Run, PathLike], settings: CData, *, trim: float = 1.0,
           acc_span: float = 0.1, need_thrust: bool = True, thrust_source: str = "given",
           name: Optional[str] = None) -> Smoothed:
    """One run filtered and smoothed with filter_model (vmm_smoothed_run_filter); settings a
    vmm.filter_settings() or the opts' first/later."""
    r = _as_run(run)
    name = name or r.path or "run"
    sys = _system(ship, filter_model, thrust_source)
    d = ffi.new("vmm_smoothed_run *")
    err = _new_err()
    _check(lib.vmm_smoothed_run_filter(d, r._c, name.encode(), sys, settings, trim, acc_span, int(need_thrust), err),
           err, name)
    try:
        n = d.n

        def arr(p: CData, k: int) -> FloatArray:
            return np.frombuffer(ffi.buffer(p, n * k * 8), dtype=np.float64).copy().reshape(n, k) if k > 1 else \
                np.frombuffer(ffi.buffer(p, n * 8), dtype=np.float64).copy()
        return Smoothed(name, arr(d.t, 1), arr(d.x, 6), arr(d.acc, 3),
                        np.frombuffer(ffi.buffer(d.c, n * ffi.sizeof("vmm_controls")), dtype=np.float64).copy())
    finally:
        lib.vmm_smoothed_run_free(d)


@functools.lru_cache(maxsize=16)
def _setup_cached(key: Tuple[Any, ...]) -> CData:
    ship, kind, am, src = key[0], key[1], key[2], key[3]
    s = ffi.new("vmm_partial_setup *")
    err = _new_err()
    sh = ffi.new("vmm_ship *")
    ffi.memmove(sh, ship, len(ship))
    amm = ffi.new("vmm_model *")
    for k, v in zip(("Xudot", "Yvdot", "Yrdot", "Nvdot", "Nrdot"), am):
        setattr(amm, k, v)
    _check(lib.vmm_partial_setup_init(s, sh, kind, amm, src, err), err)
    return s


def _setup(ship: Ship, kind: Union[str, int], am_model: Model, thrust_source: str = "given") -> CData:
    key = (bytes(ffi.buffer(ship._c)), _kind(kind), tuple(am_model.added_masses().values()),
           _choice(thrust_source, THRUST_SOURCES, "thrust_source"))
    return _setup_cached(key)


class Partial:
    """The normal equations of some runs (vmm_partial: fixed size, about 3 x 8 x 49^2 bytes,
    picklable; never samples) for one regression template (kind, ship, added masses)."""

    def __init__(self, key: Tuple[Any, ...], c: Any = None) -> None:
        self.key = key
        self._c = ffi.new("vmm_partial *")
        if c is None:
            lib.vmm_partial_init(self._c, _setup_cached(key))
        else:
            ffi.memmove(self._c, c, ffi.sizeof("vmm_partial"))

    @property
    def nused(self) -> int:
        return int(self._c.nused)

    @property
    def nruns(self) -> int:
        return int(self._c.nruns)

    def __reduce__(self) -> Tuple[Any, ...]:
        return (Partial, (self.key, bytes(ffi.buffer(self._c))))


class Residuals:
    """Exact residual sums of some runs against one solved model (vmm_partial_resid)."""

    def __init__(self, c: Any = None) -> None:
        self._c = ffi.new("vmm_partial_resid *")
        if c is not None:
            ffi.memmove(self._c, c, ffi.sizeof("vmm_partial_resid"))

    def __reduce__(self) -> Tuple[Any, ...]:
        return (Residuals, (bytes(ffi.buffer(self._c)),))


def _key(ship: Ship, kind: Union[str, int], am_model: Model, thrust_source: str = "given") -> Tuple[Any, ...]:
    return (bytes(ffi.buffer(ship._c)), _kind(kind), tuple(am_model.added_masses().values()),
            _choice(thrust_source, THRUST_SOURCES, "thrust_source"))


def accumulate(ship: Ship, smoothed: Smoothed, kind: Union[str, int] = "mavmm", am_model: Optional[Model] = None,
               thrust_source: str = "given") -> Partial:
    """One run's normal equations for a regression of `kind` (added masses of am_model, default
    the Brix LVMM's)."""
    key = _key(ship, kind, am_model or brix(ship), thrust_source)
    p = Partial(key)
    err = _new_err()
    _check(lib.vmm_partial_add_run(p._c, _setup_cached(key), smoothed._c(), err), err, smoothed.name)
    return p


def accumulate_onto(prev: Partial, smoothed: Smoothed) -> Partial:
    """prev with one more run's samples added onto it in order (a new Partial)."""
    p = Partial(prev.key, prev._c)
    err = _new_err()
    _check(lib.vmm_partial_add_run(p._c, _setup_cached(prev.key), smoothed._c(), err), err, smoothed.name)
    return p


def merge(partials: Iterable[Partial]) -> Partial:
    """The sum of partials of one template."""
    it = iter(partials)
    first = next(it)
    out = Partial(first.key, first._c)
    err = _new_err()
    for q in it:
        if q.key != out.key:
            raise UsageError("merge: partials of different regression templates")
        _check(lib.vmm_partial_merge(out._c, q._c, err), err)
    return out


def residuals(ship: Ship, smoothed: Smoothed, model: Model, solved_key: Tuple[Any, str]) -> Residuals:
    """One run's exact residual sums against a model solved by solve() (its solved_key)."""
    r = Residuals()
    s = _solve_setup(solved_key)
    err = _new_err()
    _check(lib.vmm_partial_add_residuals(r._c, s, model._c, smoothed._c(), err), err, smoothed.name)
    return r


def merge_residuals(items: Iterable[Residuals]) -> Residuals:
    """The sum of residual sums."""
    out = Residuals()
    for q in items:
        lib.vmm_partial_resid_merge(out._c, q._c)
    return out


_SOLVED: Dict[Tuple[Any, str], CData] = {}


def _solve_setup(solved_key: Tuple[Any, str]) -> CData:
    """The setup after the solve's drops: (template key, dropped names) -> setup."""
    key, drops = solved_key
    s = _SOLVED.get(solved_key)
    if s is None:
        s = ffi.new("vmm_partial_setup *", _setup_cached(key)[0])
        if drops:
            raise Error("the residual pass of a model with data-dropped terms runs where it was solved")
        _SOLVED[solved_key] = s
    return s


def solve(ship: Ship, merged: Partial, *, rank_tol: float = 0.0,
          drop_collinear: bool = False) -> Tuple[Model, CData, CData, Partial, Tuple[Any, str]]:
    """Solves the merged normal equations: (Model with se from the normal equations, regs, setup,
    solved key). finish() replaces the se by the exact-residual ones."""
    s = ffi.new("vmm_partial_setup *", _setup_cached(merged.key)[0])
    p = Partial(merged.key, merged._c)
    model = Model(merged.key[1], ship)
    regs = ffi.new("vmm_lsq_result[3]")
    err = _new_err()
    before = ffi.string(s.dropped).decode()
    _check(lib.vmm_partial_solve(model._c, regs, s, p._c, rank_tol, int(drop_collinear), err), err)
    after = ffi.string(s.dropped).decode()
    skey = (merged.key, after[len(before):].strip())
    _SOLVED[skey] = s
    return model, regs, s, p, skey


def finish(model: Model, regs: CData, setup: CData, merged: Partial, resid: Residuals) -> Dict[str, float]:
    """Exact-residual SSR, se and R^2 into model and regs; returns r2 {X, Y, N}."""
    r2 = ffi.new("double[3]")
    err = _new_err()
    _check(lib.vmm_partial_finish(model._c, regs, r2, setup, merged._c, resid._c, err), err)
    return dict(zip("XYN", r2))


# ---------------------------------------------------------------------------- output error, map and reduce
def oem_options(*, max_iter: int = 40, sigma_pos: float = 0.05 / 3, sigma_psi: float = 0.5 / 3 * math.pi / 180,
                rtol: Optional[float] = None, gtol: Optional[float] = None, xtol: Optional[float] = None,
                max_step: Optional[float] = None) -> Any:
    """A vmm_oem_opts (vmm/host/oem.h): max_iter, the weights sigma_pos [m] and sigma_psi [rad], the
    convergence tolerances, the largest simulation step max_step [s] (every K-th log sample, K dt <=
    max_step, K odd, each residual against the mean of the K samples around; default 0.05;
    0: every sample); no priors (the distributed refinement has none)."""
    o = ffi.new("vmm_oem_opts *")
    lib.vmm_oem_opts_default(o)
    o.max_iter, o.sigma_pos, o.sigma_psi = max_iter, sigma_pos, sigma_psi
    for k, v in (("rtol", rtol), ("gtol", gtol), ("xtol", xtol), ("max_step", max_step)):
        if v is not None:
            setattr(o, k, v)
    return o


def _identify_oem_options(o: Any) -> Any:
    """The refinement's options as vmm_identify sets them from its own (o a vmm_identify_opts)."""
    return oem_options(max_iter=int(o.oem_max_iter), sigma_pos=o.later.e_pos / 3,
                       sigma_psi=o.later.e_psi / 3 * 3.14159265358979323846 / 180, max_step=float(o.oem_step))


class OemSpan:
    """The part of one run the refinement fits (vmm_oem_span): the run, rows t0 <= time <= t1 [s],
    the start initial state x_init[6] (SI: x0, y0, psi, u, v, r). Picklable (the run's data
    travel with it): in vmm.dask it is made, and stays, on the worker that reads the run."""

    def __init__(self, run: Run, name: str, t0: float, t1: float, x_init: Sequence[float]) -> None:
        self.run, self.name, self.t0, self.t1 = run, name, float(t0), float(t1)
        self.x_init = np.array(x_init, dtype=np.float64).reshape(6)
        self._cname = ffi.new("char[]", name.encode())

    @classmethod
    def from_smoothed(cls, run: Union[Run, PathLike], smoothed: "Smoothed") -> "OemSpan":
        """The span vmm_identify refines for a run: its smoothed samples' time range and first state."""
        r = _as_run(run)
        return cls(r, smoothed.name, smoothed.t[0], smoothed.t[-1], smoothed.x[0])

    def _c(self) -> Any:
        s = ffi.new("vmm_oem_span *")
        s.run = self.run._c
        s.name = self._cname
        s.t0, s.t1 = self.t0, self.t1
        for j in range(6):
            s.x_init[j] = self.x_init[j]
        return s

    def __reduce__(self) -> Tuple[Any, ...]:
        return (OemSpan, (self.run, self.name, self.t0, self.t1, self.x_init))


_OEM_HEAD = None


def _oem_head() -> int:
    global _OEM_HEAD
    if _OEM_HEAD is None:
        _OEM_HEAD = int(ffi.offsetof("vmm_oem_partial", "g"))
    return _OEM_HEAD


class OemPartial:
    """One span's cost, or cost and Gauss-Newton normal equations, at one parameter vector
    (vmm_oem_partial, fixed size). Pickles as its header, g and the used np x np block of A
    (np = free coefficients + 6; 8 (np^2 + np) + 72 bytes: 4.1 kB for the wPCC MAVMM's 16 free
    terms, 0.25 kB for a cost alone), never samples."""

    def __init__(self, c: Any = None) -> None:
        self._c = ffi.new("vmm_oem_partial *")
        if c is not None:
            ffi.memmove(self._c, c, ffi.sizeof("vmm_oem_partial"))

    @property
    def cost(self) -> float:
        return float(self._c.cost)

    @property
    def failed(self) -> bool:
        return bool(self._c.failed)

    @property
    def normal(self) -> bool:
        return bool(self._c.normal)

    def __reduce__(self) -> Tuple[Any, ...]:
        np_ = int(self._c.np)
        head = bytes(ffi.buffer(self._c, _oem_head()))
        g = bytes(ffi.buffer(self._c.g, 8 * np_))
        a = bytes(ffi.buffer(self._c.A, 8 * np_ * np_)) if self._c.normal else b""
        return (_oem_partial_from, (head, g, a))


def _oem_partial_from(head: bytes, g: bytes, a: bytes) -> OemPartial:
    p = OemPartial()
    ffi.memmove(p._c, head, len(head))
    ffi.memmove(p._c.g, g, len(g))
    ffi.memmove(p._c.A, a, len(a))
    return p


def oem_partial(ship: Ship, start: Model, span: OemSpan, params: Optional[FloatArray], normal: bool,
                opts: Any, thrust_source: str = "given") -> OemPartial:
    """One span's partial of start's refinement at params [nc + 6] (the free coefficients X, Y, N,
    then the span's initial state; None: start's and span.x_init): the cost, and with normal the
    normal equations (vmm_oem_partial_run). A failing simulation is a result (.failed)."""
    q = OemPartial()
    err = _new_err()
    p = ffi.NULL if params is None else _dptr(_f64(params, "params", 1))
    sp = span._c()
    src = _choice(thrust_source, THRUST_SOURCES, "thrust_source")
    _check(lib.vmm_oem_partial_run(q._c, ship._c, start._c, src, sp, p, int(normal), opts, err), err, span.name)
    return q


class OemFit:
    """The client's side of the distributed refinement (vmm_oem_fit): Levenberg-Marquardt exactly
    as vmm_oem_refine, on the normal equations merged from the spans' partials in span order.
    Loop: while fit.need != "done": evaluate every active span's partial (fit.normal tells the
    kind) at fit.params(r), fit.add(r, partial) in span order, fit.next()."""

    def __init__(self, start: Model, names: Sequence[str], x_init: FloatArray, opts: CData) -> None:
        self.start = start
        self._names = [ffi.new("char[]", n.encode()) for n in names]
        self._np = ffi.new("char *[]", self._names)
        self._x = _f64(np.asarray(x_init, dtype=np.float64).reshape(-1), "x_init", 1)
        if self._x.shape[0] != 6 * len(names):
            raise UsageError("x_init: %d values for %d spans" % (self._x.shape[0], len(names)))
        self._c = ffi.new("vmm_oem_fit *")
        self._live = False
        err = _new_err()
        _check(lib.vmm_oem_fit_init(self._c, start._c, len(names), self._np, _dptr(self._x), opts, err), err)
        self._live = True
        self._p = np.empty(int(self._c.nc) + 6)

    def __del__(self) -> None:
        if getattr(self, "_live", False):
            lib.vmm_oem_fit_free(self._c)
            self._live = False

    @property
    def need(self) -> str:
        """"cost", "normal" or "done"."""
        return {lib.VMM_OEM_NEED_COST: "cost", lib.VMM_OEM_NEED_NORMAL: "normal"}.get(int(self._c.need), "done")

    @property
    def normal(self) -> bool:
        return bool(int(self._c.need) == lib.VMM_OEM_NEED_NORMAL)

    @property
    def nruns(self) -> int:
        return int(self._c.nruns)

    @property
    def line(self) -> str:
        """After an accepted step: vmm_oem_refine's progress line for it (else "")."""
        return str(ffi.string(self._c.line).decode())

    def active(self) -> List[int]:
        """The spans the next evaluation needs (every span not dropped)."""
        return [r for r in range(self.nruns) if lib.vmm_oem_fit_active(self._c, r)]

    def params(self, r: int) -> FloatArray:
        """Span r's parameters [nc + 6] for the next evaluation."""
        lib.vmm_oem_fit_params(_dptr(self._p), self._c, r)
        return self._p.copy()

    def add(self, r: int, q: OemPartial) -> None:
        """Adds span r's partial of the current evaluation (the active spans in increasing r)."""
        err = _new_err()
        _check(lib.vmm_oem_fit_add(self._c, r, q._c, err), err)

    def next(self) -> None:
        """Takes the step of vmm_oem_refine after an evaluation; the next need into .need."""
        err = _new_err()
        _check(lib.vmm_oem_fit_next(self._c, err), err)

    def result(self, ship: Ship) -> Tuple[Model, Dict[str, Any]]:
        """(the refined model with its standard errors, the result dict as IdentifyResult.oem)."""
        res = ffi.new("vmm_oem_result *")
        lib.vmm_oem_result_init(res)
        err = _new_err()
        try:
            _check(lib.vmm_oem_fit_result(res, self._c, err), err)
            return Model._wrap(ffi.addressof(res.model), ship), _oem_dict(res)
        finally:
            lib.vmm_oem_result_free(res)

    def ndropped(self) -> int:
        """Spans dropped because their simulation with the start model fails."""
        return int(self._c.ndropped)


Evaluate = Callable[[bool, List[Tuple[int, FloatArray]]], Iterable[OemPartial]]


def oem_run(fit: OemFit, evaluate: Evaluate, say: Callable[[str], None] = lambda m: None) -> None:
    """Drives fit to its end: evaluate(normal, [(r, params), ...]) returns the spans' partials in
    the order asked (a local map, or one on a cluster); say receives the progress lines."""
    while fit.need != "done":
        rs = fit.active()
        n = 0
        for q in evaluate(fit.normal, [(r, fit.params(r)) for r in rs]):  # consumed to its end
            if n >= len(rs):
                raise UsageError("evaluate: more partials than the %d asked for" % len(rs))
            fit.add(rs[n], q)
            n += 1
        if n != len(rs):
            raise UsageError("evaluate: %d partials for the %d asked for" % (n, len(rs)))
        fit.next()
        if fit.line:
            say(fit.line)
