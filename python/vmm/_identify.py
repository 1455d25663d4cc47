"""Identification: the whole procedure (vmm_identify) and its map-reduce parts (vmm/host/partial.h)."""
from __future__ import annotations

import functools
import os
from dataclasses import dataclass, field
from typing import Callable, Dict, Iterable, List, Optional, Sequence, Tuple, Union

import numpy as np

from ._vmm import ffi, lib
from .core import Model, Run, Ship, _as_run, _check, _kind, _new_err, _status, _system, brix, KINDS
from .errors import Error, UsageError

_OPT_NAMES = ("kind", "filter_kind", "passes", "initial", "xudot_sign", "thrust_source", "preset", "first",
              "later", "rank_tol", "trim", "acc_span", "progress", "drop_collinear", "output_error", "oem_max_iter")


def identify_options(ship: Ship, *, kind="mavmm", filter_kind="avmm", passes: int = 2, initial: Model = None,
                     xudot_sign: str = "published", thrust_source: str = "given", preset: str = None,
                     first: dict = None, later: dict = None, rank_tol: float = None, trim: float = None,
                     acc_span: float = None, progress: bool = False, drop_collinear: bool = False,
                     output_error: bool = False, oem_max_iter: int = None):
    """A vmm_identify_opts with the CLI's options (vmm identify --help): the covariance preset
    ("wide", "wpcc", "kvlcc2", "refine"), first/later filter settings overrides as dicts."""
    o = ffi.new("vmm_identify_opts *")
    lib.vmm_identify_opts_default(o)
    err = _new_err()
    if preset is not None:
        _check(lib.vmm_identify_opts_ship_preset(o, preset.encode(), err), err)
    o.kind, o.filter_kind, o.passes = _kind(kind), _kind(filter_kind), passes
    o.xudot_sign = {"published": 0, "physical": 1}[xudot_sign]
    o.thrust_source = {"given": 0, "rev": 1}[thrust_source]
    for dst, vals in ((o.first, first), (o.later, later)):
        for k, v in (vals or {}).items():
            setattr(dst, k, v)
    if rank_tol is not None:
        o.rank_tol = rank_tol
    if trim is not None:
        o.trim = trim
    if acc_span is not None:
        o.acc_span = acc_span
    if oem_max_iter is not None:
        o.oem_max_iter = oem_max_iter
    o.progress, o.drop_collinear, o.output_error = int(progress), int(drop_collinear), int(output_error)
    keep = None
    if initial is not None:
        keep = ffi.new("vmm_model *", initial._c[0])
        o.initial = keep
    return o, keep


@dataclass
class Regression:
    """One dof's regression: coefficients b, standard errors se, covariance cov [p, p] of the free
    terms named in names; sigma2, ssr, cond, n."""
    names: List[str]
    b: np.ndarray
    se: np.ndarray
    cov: np.ndarray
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
    oem: Optional[dict] = None
    skipped: Dict[str, str] = field(default_factory=dict)   # dask on_error="skip": run -> message


def _regressions(model: Model, regs, nfree, free_names) -> Dict[str, Regression]:
    out = {}
    for d, dof in enumerate("XYN"):
        r = regs[d]
        p = int(r.p)
        cov = np.array([r.cov[i] for i in range(p * p)]).reshape(p, p)
        out[dof] = Regression(free_names[d], np.array([r.b[i] for i in range(p)]),
                              np.array([r.se[i] for i in range(p)]), cov, r.sigma2, r.ssr, r.cond, int(r.n))
    return out


def _free_names(model: Model):
    fl = model.flags()
    names = [[], [], []]
    for n in model.names():
        if fl[n] == "free":
            names["XYN".index(n[0])].append(n)
    return names


def identify(ship: Ship, runs: Sequence[Union[Run, str, os.PathLike]], **options) -> IdentifyResult:
    """The identification procedure (vmm_identify, as `vmm identify`) over runs (paths or Runs).
    Options as identify_options(). The C work runs with the GIL released."""
    runs = [_as_run(r) for r in runs]
    names = [ffi.new("char[]", (r.path or "run%d" % i).encode()) for i, r in enumerate(runs)]
    o, keep = identify_options(ship, **options)
    res = ffi.new("vmm_identify_result *")
    lib.vmm_identify_result_init(res)
    err = _new_err()
    rp = ffi.new("vmm_run *[]", [r._c for r in runs])
    npp = ffi.new("char *[]", names)
    try:
        _check(lib.vmm_identify(res, ship._c, rp, npp, len(runs), o, err), err)
        model = Model._wrap(ffi.addressof(res.model), ship)
        regressed = Model._wrap(ffi.addressof(res.regressed), ship)
        fmodel = Model._wrap(ffi.addressof(res.filter_model), ship)
        oem = None
        if res.refined:
            oem = dict(cost_start=res.oem.cost_start, cost=res.oem.cost, iterations=res.oem.iterations,
                       converged=bool(res.oem.converged), sigma2=res.oem.sigma2,
                       cov=np.array([res.oem.cov[i] for i in range(res.oem.ncoef ** 2)]).reshape(
                           res.oem.ncoef, res.oem.ncoef),
                       rmse_start=[res.oem.rmse_start[i] for i in range(res.oem.nruns)],
                       rmse=[res.oem.rmse[i] for i in range(res.oem.nruns)])
        return IdentifyResult(model, regressed, fmodel, _regressions(regressed, res.reg, res.nfree, _free_names(regressed)),
                              dict(zip("XYN", res.r2)), res.nsamples, res.nslow, res.nruns,
                              ffi.string(res.dropped).decode(), ffi.string(res.filter_dropped).decode(),
                              ffi.string(res.warning).decode(), bool(res.refined), oem)
    finally:
        lib.vmm_identify_result_free(res)


# ---------------------------------------------------------------------------- map and reduce
class Smoothed:
    """One run filtered and smoothed for the regression (vmm_smoothed_run): t, x[n, 6], acc[n, 3],
    controls[n, 3]. Stays on the worker that made it in vmm.dask."""

    def __init__(self, name, t, x, acc, c):
        self.name, self.t, self.x, self.acc, self.c = name, t, x, acc, c
        self._cname = ffi.new("char[]", name.encode())

    def _c(self):
        d = ffi.new("vmm_smoothed_run *")
        d.n = self.t.shape[0]
        d.t = ffi.cast("double *", ffi.from_buffer(self.t))
        d.x = ffi.cast("double *", ffi.from_buffer(self.x))
        d.acc = ffi.cast("double *", ffi.from_buffer(self.acc))
        d.c = ffi.cast("vmm_controls *", ffi.from_buffer(self.c))
        d.name = self._cname
        return d

    def __reduce__(self):
        return (Smoothed, (self.name, self.t, self.x, self.acc, self.c))


def smooth(ship: Ship, filter_model: Model, run: Union[Run, str], settings, *, trim: float = 1.0,
           acc_span: float = 0.1, need_thrust: bool = True, thrust_source: str = "given",
           name: str = None) -> Smoothed:
    """One run filtered and smoothed with filter_model (vmm_smoothed_run_filter); settings a
    vmm.filter_settings() or the opts' first/later."""
    run = _as_run(run)
    name = name or run.path or "run"
    sys = _system(ship, filter_model, thrust_source)
    d = ffi.new("vmm_smoothed_run *")
    err = _new_err()
    _check(lib.vmm_smoothed_run_filter(d, run._c, name.encode(), sys, settings, trim, acc_span, int(need_thrust), err),
           err, name)
    try:
        n = d.n

        def arr(p, k):
            return np.frombuffer(ffi.buffer(p, n * k * 8), dtype=np.float64).copy().reshape(n, k) if k > 1 else \
                np.frombuffer(ffi.buffer(p, n * 8), dtype=np.float64).copy()
        return Smoothed(name, arr(d.t, 1), arr(d.x, 6), arr(d.acc, 3),
                        np.frombuffer(ffi.buffer(d.c, n * ffi.sizeof("vmm_controls")), dtype=np.float64).copy())
    finally:
        lib.vmm_smoothed_run_free(d)


@functools.lru_cache(maxsize=16)
def _setup_cached(key):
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


def _setup(ship: Ship, kind, am_model: Model, thrust_source: str = "given"):
    key = (bytes(ffi.buffer(ship._c)), _kind(kind), tuple(am_model.added_masses().values()),
           {"given": 0, "rev": 1}[thrust_source])
    return _setup_cached(key)


class Partial:
    """The normal equations of some runs (vmm_partial: fixed size, about 3 x 8 x 49^2 bytes,
    picklable; never samples) for one regression template (kind, ship, added masses)."""

    def __init__(self, key, c=None):
        self.key = key
        self._c = ffi.new("vmm_partial *")
        if c is None:
            lib.vmm_partial_init(self._c, _setup_cached(key))
        else:
            ffi.memmove(self._c, c, ffi.sizeof("vmm_partial"))

    @property
    def nused(self):
        return self._c.nused

    @property
    def nruns(self):
        return self._c.nruns

    def __reduce__(self):
        return (Partial, (self.key, bytes(ffi.buffer(self._c))))


class Residuals:
    """Exact residual sums of some runs against one solved model (vmm_partial_resid)."""

    def __init__(self, c=None):
        self._c = ffi.new("vmm_partial_resid *")
        if c is not None:
            ffi.memmove(self._c, c, ffi.sizeof("vmm_partial_resid"))

    def __reduce__(self):
        return (Residuals, (bytes(ffi.buffer(self._c)),))


def _key(ship, kind, am_model, thrust_source="given"):
    return (bytes(ffi.buffer(ship._c)), _kind(kind), tuple(am_model.added_masses().values()),
            {"given": 0, "rev": 1}[thrust_source])


def accumulate(ship: Ship, smoothed: Smoothed, kind="mavmm", am_model: Model = None,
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


def residuals(ship: Ship, smoothed: Smoothed, model: Model, solved_key) -> Residuals:
    r = Residuals()
    s = _solve_setup(solved_key)
    err = _new_err()
    _check(lib.vmm_partial_add_residuals(r._c, s, model._c, smoothed._c(), err), err, smoothed.name)
    return r


def merge_residuals(items: Iterable[Residuals]) -> Residuals:
    out = Residuals()
    for q in items:
        lib.vmm_partial_resid_merge(out._c, q._c)
    return out


_SOLVED = {}


def _solve_setup(solved_key):
    """The setup after the solve's drops: (template key, dropped names) -> setup."""
    key, drops = solved_key
    s = _SOLVED.get(solved_key)
    if s is None:
        s = ffi.new("vmm_partial_setup *", _setup_cached(key)[0])
        if drops:
            raise Error("the residual pass of a model with data-dropped terms runs where it was solved")
        _SOLVED[solved_key] = s
    return s


def solve(ship: Ship, merged: Partial, *, rank_tol: float = 0.0, drop_collinear: bool = False):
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


def finish(model: Model, regs, setup, merged: Partial, resid: Residuals):
    """Exact-residual SSR, se and R^2 into model and regs; returns r2 {X, Y, N}."""
    r2 = ffi.new("double[3]")
    err = _new_err()
    _check(lib.vmm_partial_finish(model._c, regs, r2, setup, merged._c, resid._c, err), err)
    return dict(zip("XYN", r2))
