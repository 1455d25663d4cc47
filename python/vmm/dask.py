"""Fleet-scale identification on a Dask cluster (distributed): one map-reduce per pass.

Each run is read, filtered and smoothed on the worker that processes it; the smoothed samples
stay there (a Dask future) for the pass's two maps, the normal equations and the exact
residuals. Only fixed-size partials (vmm.identify.Partial, Residuals) leave a worker and are
merged in a tree on the workers; the client solves. A lost worker's tasks are recomputed by
Dask from their inputs, which gives the same partials. The output-error refinement
(output_error=True) is one map over the runs per Levenberg-Marquardt evaluation: each worker
simulates its runs and returns their Gauss-Newton products (vmm.identify.OemPartial), the
client adds them in run order and takes the step (refine())."""
from __future__ import annotations

import os
import sys
import time

from typing import Any, Callable, Dict, Iterator, List, Optional, Sequence, Tuple, Union

import numpy as np

from ._vmm import ffi, lib
from .core import CData, FloatArray, Model, PathLike, Ship, brix, _kind
from .errors import Error
from . import _identify as _id


Client = Any  # a distributed.Client
Future = Any  # a distributed.Future


def _w_smooth(ship: Ship, fmodel: Model, path: PathLike, settings_bytes: bytes, trim: float, acc_span: float,
              need_thrust: bool, src: str) -> _id.Smoothed:
    s = ffi.new("vmm_filter_settings *")
    ffi.memmove(s, settings_bytes, len(settings_bytes))
    return _id.smooth(ship, fmodel, os.fspath(path), s, trim=trim, acc_span=acc_span, need_thrust=need_thrust,
                      thrust_source=src, name=os.fspath(path))


def _w_accumulate(ship: Ship, sm: _id.Smoothed, kind: Union[str, int], am_model: Model, src: str) -> _id.Partial:
    return _id.accumulate(ship, sm, kind, am_model, src)


def _w_fold(ship: Ship, prev: Optional[_id.Partial], sm: _id.Smoothed, kind: Union[str, int], am_model: Model,
            src: str) -> _id.Partial:
    """prev + one run, the samples added onto prev in order: the same additions as vmm_identify."""
    if prev is None:
        return _id.accumulate(ship, sm, kind, am_model, src)
    return _id.accumulate_onto(prev, sm)


def _w_merge(*parts: _id.Partial) -> _id.Partial:
    return _id.merge(parts)


def _w_resid(ship: Ship, sm: _id.Smoothed, model: Model, skey: Any) -> _id.Residuals:
    return _id.residuals(ship, sm, model, skey)


def _w_merge_resid(*parts: _id.Residuals) -> _id.Residuals:
    return _id.merge_residuals(parts)


def _w_oem_span(path: PathLike, sm: _id.Smoothed) -> _id.OemSpan:
    """The run's span for the refinement, made on the worker that reads the run."""
    return _id.OemSpan.from_smoothed(path, sm)


def _w_span_x(span: _id.OemSpan) -> FloatArray:
    return span.x_init


def _w_oem(ship: Ship, model: Model, span: _id.OemSpan, params: FloatArray, normal: bool, opts_bytes: bytes,
           src: str) -> _id.OemPartial:
    o = ffi.new("vmm_oem_opts *")
    ffi.memmove(o, opts_bytes, len(opts_bytes))
    return _id.oem_partial(ship, model, span, params, normal, o, src)


def refine(client: Client, ship: Ship, model: Model, spans: Sequence[Future], names: Sequence[str],
           x_init: FloatArray, opts: CData, thrust_source: str = "given",
           say: Callable[[str], None] = lambda m: None,
           stats: Optional[Dict[str, float]] = None) -> Tuple[Model, Dict[str, Any], int]:
    """The output-error refinement of model over a Dask cluster: spans are futures of
    vmm.identify.OemSpan (one per run, on the workers), x_init their start states [n, 6]. Each
    Levenberg-Marquardt evaluation is one map over the spans (vmm_oem_partial_run on the
    worker that holds the span), its partials added in span order on the client (vmm_oem_fit):
    the result is bit for bit vmm_oem_refine's on the same spans. Returns (refined model, the
    result dict as IdentifyResult.oem, the spans dropped). stats, when given, receives
    "evaluations" (maps), "normal" (those with normal equations), "wait_s" (the client waiting
    for partials) and "client_s" (the rest: submitting, adding the partials, stepping)."""
    fit = _id.OemFit(model, names, x_init, opts)
    opts_b = bytes(ffi.buffer(opts))
    st = stats if stats is not None else {}
    for k in ("evaluations", "normal", "wait_s", "client_s"):
        st[k] = 0.0
    t0 = time.perf_counter()

    def evaluate(normal: bool, items: List[Tuple[int, FloatArray]]) -> Iterator[_id.OemPartial]:
        st["evaluations"] += 1
        st["normal"] += int(normal)
        futs = [client.submit(_w_oem, ship, model, spans[r], p, normal, opts_b, thrust_source, pure=False)
                for r, p in items]
        for f in futs:
            t = time.perf_counter()
            q = f.result()
            st["wait_s"] += time.perf_counter() - t
            yield q
            f.release()
    _id.oem_run(fit, evaluate, say)
    st["client_s"] = time.perf_counter() - t0 - st["wait_s"]
    refined, oem = fit.result(ship)
    return refined, oem, fit.ndropped()


def _chain(client: Client, ship: Ship, sms: Sequence[Future], kind: Union[str, int], am_model: Model,
           src: str) -> _id.Partial:
    acc: Optional[Future] = None
    for f in sms:
        acc = client.submit(_w_fold, ship, acc, f, kind, am_model, src, pure=False)
    assert acc is not None
    return acc.result()  # type: ignore[no-any-return]


def _tree(client: Client, futs: List[Future], fn: Callable[..., Any], fan: int = 8) -> Any:
    while len(futs) > 1:
        futs = [client.submit(fn, *futs[i:i + fan], pure=False) for i in range(0, len(futs), fan)]
    return futs[0].result()


def identify(client: Client, run_paths: Sequence[PathLike], ship: Union[Ship, str], *,
             kind: Union[str, int] = "mavmm", filter_kind: Union[str, int] = "avmm", passes: int = 2,
             initial: Optional[Model] = None, xudot_sign: str = "published", thrust_source: str = "given",
             preset: Optional[str] = None, first: Optional[Dict[str, Any]] = None,
             later: Optional[Dict[str, Any]] = None, rank_tol: Optional[float] = None,
             trim: Optional[float] = None, acc_span: Optional[float] = None, drop_collinear: bool = False,
             on_error: str = "raise",
             progress: Union[bool, Callable[[str], None]] = False, reduce: str = "ordered",
             fan_in: int = 8, output_error: bool = False, oem_max_iter: Optional[int] = None,
             oem_stats: Optional[Dict[str, float]] = None) -> _id.IdentifyResult:
    """vmm.identify over a Dask cluster: the same procedure (passes, filter model, covariance
    presets, trim, acc_span) and the same result up to the rounding of the partial sums.
    run_paths are read by the workers (a path every worker can open). on_error="raise" (default)
    stops at the first run that fails, with that run's file:line error; "skip" leaves failing
    runs out (result.skipped names them and their errors). progress: True (stderr) or a
    callable receiving one line per finished run.
    reduce: "ordered" (default) adds the runs' samples onto one accumulation in run order, a
    chain of small tasks after the parallel filtering, so the normal equations are bit for bit
    those of vmm.identify; "tree" accumulates each run alone and merges in a tree of fan_in
    (fully parallel; the sums differ in rounding, which the ill-conditioned regressions amplify:
    about 1e-8 relative on the wPCC MAVMM, more on its AVMM filter model).
    output_error: then the output-error refinement of the last pass's model on every run (as
    vmm.identify(..., output_error=True)), one map over the runs per Levenberg-Marquardt
    evaluation (refine()); oem_max_iter its iteration limit (default 40); oem_stats as
    refine()'s stats."""
    if reduce not in ("ordered", "tree"):
        raise ValueError("reduce %r: 'ordered' or 'tree'" % reduce)
    if on_error not in ("raise", "skip"):
        raise ValueError("on_error %r: 'raise' or 'skip'" % on_error)
    if passes < 1:
        raise ValueError("passes %d: at least 1" % passes)
    import distributed
    as_completed: Any = distributed.as_completed
    if not isinstance(ship, Ship):
        ship = Ship.read(ship)
    say: Callable[[str], None] = ((lambda m: print(m, file=sys.stderr)) if progress is True
                                  else (progress or (lambda m: None)))
    o, _keep = _id.identify_options(ship, kind=kind, filter_kind=filter_kind, passes=passes, initial=initial,
                                    xudot_sign=xudot_sign, thrust_source=thrust_source, preset=preset,
                                    first=first, later=later, rank_tol=rank_tol, trim=trim, acc_span=acc_span,
                                    oem_max_iter=oem_max_iter)
    first_b, later_b = bytes(ffi.buffer(ffi.addressof(o.first))), bytes(ffi.buffer(ffi.addressof(o.later)))
    init = initial if initial is not None else brix(ship, xudot_sign)
    need_thrust = Model(kind, ship)._uses_thrust() or Model(filter_kind, ship)._uses_thrust()
    paths = [os.fspath(p) for p in run_paths]
    skipped: Dict[str, str] = {}
    fmodel = init
    warning = ""
    filter_dropped = ""
    for p in range(1, passes + 1):
        sb = first_b if p == 1 else later_b
        sm = {path: client.submit(_w_smooth, ship, fmodel, path, sb, o.trim, o.acc_span, need_thrust,
                                  thrust_source, pure=False) for path in paths}
        back = {f: path for path, f in sm.items()}
        done = 0
        for f in as_completed(list(sm.values())):
            done += 1
            if f.status == "error":
                e = f.exception()
                path = back[f]
                if on_error == "raise":
                    for g in sm.values():
                        g.cancel()
                    if not isinstance(e, Error):
                        e = Error("%s: %s" % (path, e))
                    e.failed = {path: str(e)}
                    raise e
                skipped[path] = str(e)
                say("pass %d/%d: %s skipped: %s" % (p, passes, path, e))
            else:
                say("pass %d/%d: %d/%d runs filtered" % (p, passes, done, len(sm)))
        paths = [x for x in paths if x not in skipped]
        if not paths:
            raise Error("no run left (%d skipped)" % len(skipped))

        sh: Ship = ship

        def reduce_(k: Union[str, int]) -> _id.Partial:
            if reduce == "ordered":
                return _chain(client, sh, [sm[x] for x in paths], k, init, thrust_source)
            parts = [client.submit(_w_accumulate, sh, sm[x], k, init, thrust_source, pure=False) for x in paths]
            return _tree(client, parts, _w_merge, fan_in)  # type: ignore[no-any-return]
        merged = reduce_(kind)
        model, regs, setup, mp, skey = _id.solve(ship, merged, rank_tol=o.rank_tol, drop_collinear=drop_collinear)
        if p == passes:
            rf = [client.submit(_w_resid, ship, sm[x], model, skey, pure=False) for x in paths]
            resid = _tree(client, rf, _w_merge_resid, fan_in)
            r2 = _id.finish(model, regs, setup, mp, resid)
            final: Model = model
            oem: Optional[Dict[str, Any]] = None
            if output_error:
                say("output-error refinement of the %s on %d runs (%d spans), prior weight 0"
                    % (model.kind, len(paths), len(paths)))
                spans = [client.submit(_w_oem_span, x, sm[x], pure=False) for x in paths]
                x_init = np.array(client.gather([client.submit(_w_span_x, f, pure=False) for f in spans]))
                final, oem, ndropped = refine(client, ship, model, spans, paths, x_init,
                                              _id._identify_oem_options(o), thrust_source, say, oem_stats)
                warning = _id._oem_warning(oem, ndropped, warning)
                for f in spans:
                    f.release()
            res = _id.IdentifyResult(final, model, fmodel,
                                     _id._regressions(model, regs, None, _id._free_names(model)), r2,
                                     int(mp._c.nused), int(mp._c.nslow), len(paths),
                                     ffi.string(setup.dropped).decode(), filter_dropped, warning, output_error, oem,
                                     skipped)
            for f in list(sm.values()) + rf:
                f.release()
            return res
        if _kind(filter_kind) == _kind(kind):
            fmodel = model
        else:
            fmerged = reduce_(filter_kind)
            try:
                fmodel, _r, fsetup, _p, _k = _id.solve(ship, fmerged, rank_tol=o.rank_tol, drop_collinear=True)
                lib.vmm_model_apply_ties(fmodel._c)
                filter_dropped = ffi.string(fsetup.dropped).decode()
            except Error as e:
                warning = ("pass %d: the %s could not be identified for filtering (%.120s); filtering with the %s "
                           "instead" % (p, Model(filter_kind, ship).kind, e, Model(kind, ship).kind))
                fmodel = model
        for f in sm.values():
            f.release()
    raise AssertionError("not reached")
