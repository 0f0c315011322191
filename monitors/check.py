"""Check a trace against a spec: verdicts by two routes, safety, response times.

On a lasso trace every query ``Phi_i`` and ``Phi`` itself get an exact
verdict from route (b), :mod:`monitors.lasso`, and from route (a),
:mod:`monitors.spot_route`; the two must agree, or
:class:`~monitors.errors.RouteDisagreement` is raised with the formula and the
trace. On a finite trace the verdict is the three-valued (LTL3) one
(:mod:`monitors.finite`): Phi is prefix-independent (``G(psi -> F(phi W
!psi))`` is ``FG psi -> FG phi``), so a finite prefix decides it only when Phi
is valid (satisfied) or unsatisfiable (violated, even when every query alone
is satisfiable); otherwise it is ``inconclusive``. Satisfiability is decided
on the same routes: Spot, the own tableau (:mod:`monitors.tableau`), or both,
which must agree.

On a lasso each route works within the time and size bounds of
:class:`~monitors.bounds.Bounds` (:mod:`monitors.routes`; the Spot route in a
child process when it has a time bound). A route that hits one is "not
finished" (:attr:`Report.route_status`); each query's verdict comes from the
routes that decided it (:attr:`QueryResult.verdict_from`), and a query no
route decided is ``inconclusive``, which makes Phi inconclusive unless
another query is violated.

The safety monitors' findings are split: :attr:`Report.safety` holds the
robots' faults (start, cell, move, collision, swap), :attr:`Report.environment`
the steps where the events break the environment's own assumption
(``environment``, ``location``); those are not robot faults and do not change
:attr:`Report.exit_code`.

On a product lasso (``Trace.periods``: from ``loop_start = k`` on the
sensors and locations are constant and robot ``r`` repeats its own cycle of
``P_r`` steps) each query is decided on its own lasso: its atoms are sensors
and propositions of some robots (the ``robots`` of its propositions), so its
word from ``k`` on is periodic with ``L_q = lcm(P_r)`` over those robots,
and the query's lasso is the prefix ``0 .. k-1`` and a loop of ``L_q``
positions where robot ``r`` is at its recorded cell of step
``k + (i mod P_r)``. Queries with the same robots share one word. Phi is the
conjunction of the queries. A query whose ``L_q`` exceeds
:data:`MAX_QUERY_LOOP` is refused with a :class:`~monitors.errors.MonitorError`
(exit 2).

On a parts lasso (``Trace.parts``, a ``lasso-parts`` record: part ``p``'s
robots, sensors and locations repeat with period ``Q_p`` from its own loop
start ``j_p``) each query is decided the same way, on the lasso of its
components (:func:`monitors.labels.word_shape`): prefix ``0 .. K_q - 1``,
``K_q`` the largest ``j_p`` of the parts it reads, and a loop of the lcm of
their ``Q_p``; a query of one part is decided on that part's own lasso, one
that reads two parts on their product. A query whose loop would exceed
:attr:`monitors.bounds.Bounds.max_loop` (or :data:`MAX_QUERY_LOOP`) is
``inconclusive``, with the reason in its explanation and in the warnings.

The response time of an activation (``psi_i`` true at ``t``, false at ``t-1``
or ``t = 0``) is the least ``j - t``, ``j >= t``, with ``phi_i W !psi_i``
holding at ``j``; on a finite trace it uses the finite-trace semantics of
:mod:`monitors.lasso`, so there it reads "answered within the recorded steps".
Activations are those of the recorded steps ``0 .. n-1``; on a lasso the
response is looked up on the infinite word (on a product lasso: on the
query's own lasso, where recorded step ``t >= k`` is position
``k + (t - k) mod L_q``).
"""

from __future__ import annotations

import math
import statistics
import threading
import time
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from types import MappingProxyType
from typing import Any

import numpy as np
from numpy.typing import NDArray

from monitors import finite, spot_route
from monitors.bounds import VERDICT_ROUTES, Bounds, RouteStatus
from monitors.errors import MalformedTrace, MonitorError, RouteDisagreement
from monitors.labels import (
    atom_components,
    atom_robots,
    label_word,
    product_word,
    recorded_word,
    word_shape,
)
from monitors.lasso import Word, evaluate, next_true
from monitors.ltl import Formula, to_spot
from monitors.routes import Job, run_finite, run_own, run_spot
from monitors.safety import ENVIRONMENT_KINDS, Violation, check_safety, unchecked
from monitors.spec import Query, Spec, load_spec
from monitors.trace import Part, Trace, read_trace

__all__ = ["ROUTES", "MAX_QUERY_LOOP", "QueryResult", "Report", "check", "check_files",
           "explain", "query_robots", "query_loop_length"]

#: ``both`` (default): Spot and the own evaluator, which must agree.
ROUTES = ("both", "spot", "own")
#: On a product lasso, the longest loop of one query's own lasso (positions).
MAX_QUERY_LOOP = 10**6
_MAX_LISTED = 50


@dataclass(frozen=True)
class QueryResult:
    """The verdict of one query, its activations and response times.

    ``loop_length``: the loop of the lasso the query was decided on (``n -
    loop_start`` on a joint lasso, ``L_q`` on a product lasso, None on a
    finite trace). ``verdict_from``: the routes that gave the verdict
    (``both``, ``spot`` or ``own``; None when inconclusive on a lasso).
    """

    name: str
    formula: str
    verdict: str
    activations: int
    response: Mapping[str, Any]
    explanation: str | None = None
    loop_environment: tuple[Mapping[str, bool], ...] = ()
    loop_length: int | None = None
    verdict_from: str | None = None

    def as_dict(self) -> dict[str, Any]:
        """Return the result as JSON-ready data."""
        return {"verdict": self.verdict, "verdict_from": self.verdict_from,
                "formula": self.formula,
                "activations": self.activations, "response": dict(self.response),
                "explanation": self.explanation,
                "loop_environment": [dict(v) for v in self.loop_environment],
                "loop_length": self.loop_length}


@dataclass(frozen=True)
class Report:
    """Everything the monitor found on one trace.

    ``safety`` holds the robots' faults only (kinds ``start``, ``cell``,
    ``move``, ``collision``, ``swap``); ``environment`` holds the events'
    breaks of the environment's own assumption (kinds ``environment`` and
    ``location``, :data:`monitors.safety.ENVIRONMENT_KINDS`), which are not
    robot faults. ``explanation`` says why Phi is violated on a finite trace.
    ``periods`` is the robots' periods of a product lasso (None otherwise),
    ``parts`` the parts of a parts lasso (None otherwise).
    ``route_status`` says what each verdict route did (finished, or not
    finished within its bound and why, with its time); ``verdict_from``
    which routes gave the verdict: ``both``, ``spot`` or ``own`` (every
    decision taken by that route), ``mixed``, or None when inconclusive.
    """

    trace: str
    spec: str
    steps: int
    loop_start: int | None
    verdict: str
    routes: tuple[str, ...]
    queries: tuple[QueryResult, ...]
    safety: tuple[Violation, ...]
    warnings: tuple[str, ...] = field(default=())
    environment: tuple[Violation, ...] = field(default=())
    explanation: str | None = None
    periods: Mapping[str, int] | None = None
    route_status: Mapping[str, RouteStatus] = field(default_factory=dict)
    verdict_from: str | None = None
    parts: tuple[Part, ...] | None = None

    @property
    def lasso_kind(self) -> str | None:
        """Return ``"joint"``, ``"product"``, ``"parts"``, or None for a finite trace."""
        if self.loop_start is None:
            return None
        if self.parts is not None:
            return "parts"
        return "joint" if self.periods is None else "product"

    @property
    def exit_code(self) -> int:
        """Return the exit code of docs/cli.md.

        1 when Phi is violated or a robot-side safety monitor fired, else 3
        when the verdict is inconclusive (a finite trace, or a lasso on which
        no route finished a query within its bounds), else 0. Environment
        findings never change it.
        """
        if self.verdict == "violated" or self.safety:
            return 1
        return 3 if self.verdict == "inconclusive" else 0

    def as_dict(self) -> dict[str, Any]:
        """Return the report as JSON-ready data (the ``--json`` output)."""
        return {"verdict": self.verdict, "trace": self.trace, "spec": self.spec,
                "steps": self.steps, "loop_start": self.loop_start,
                "lasso_kind": self.lasso_kind,
                "periods": dict(self.periods) if self.periods is not None else None,
                "parts": None if self.parts is None else [
                    {"robots": list(p.robots), "sensors": list(p.sensors),
                     "loop_start": p.loop_start, "period": p.period} for p in self.parts],
                "routes": list(self.routes), "verdict_from": self.verdict_from,
                "route_status": {r: st.as_dict() for r, st in self.route_status.items()},
                "explanation": self.explanation,
                "queries": {q.name: q.as_dict() for q in self.queries},
                "safety": [v.as_dict() for v in self.safety],
                "safety_ok": not self.safety,
                "environment": [v.as_dict() for v in self.environment],
                "exit_code": self.exit_code, "warnings": list(self.warnings)}


def check_files(trace_path: str | Path, spec_path: str | Path, *, route: str = "both",
                hash_check: bool = True, bounds: Bounds | None = None,
                method: str = "auto") -> Report:
    """Read the spec and the trace files and :func:`check` them."""
    spec = load_spec(spec_path)
    trace = read_trace(trace_path, spec)
    warnings = []
    if trace.header["spec_sha256"].lower() != spec.sha256:
        msg = (f"the trace was written for a spec with sha256 {trace.header['spec_sha256']}, "
               f"but {spec_path} has sha256 {spec.sha256}")
        if hash_check:
            raise MalformedTrace(msg, file=str(trace_path), line=1,
                                 hint="check the trace against the spec it was made with, "
                                      "or pass --no-hash-check")
        warnings.append(msg)
    return check(spec, trace, route=route, warnings=tuple(warnings), bounds=bounds,
                 method=method)


def check(spec: Spec, trace: Trace, *, route: str = "both",
          warnings: tuple[str, ...] = (), bounds: Bounds | None = None,
          method: str = "auto") -> Report:
    """Return the report of ``trace`` against ``spec``.

    ``bounds``: the routes' time and size bounds on a lasso trace (default:
    no time bound, both routes in this process; :mod:`monitors.bounds`).
    ``method``: how the Spot route checks a formula
    (:data:`monitors.spot_route.METHODS`).
    """
    if route not in ROUTES:
        raise MonitorError(f"unknown route {route!r}", hint=f"use one of {', '.join(ROUTES)}")
    if method not in spot_route.METHODS:
        raise MonitorError(f"unknown Spot-route method {method!r}",
                           hint=f"use one of {', '.join(spot_route.METHODS)}")
    bounds = bounds if bounds is not None else Bounds()
    lasso = trace.loop_start is not None
    routes = {"both": ("spot", "own"), "spot": ("spot",), "own": ("own",)}[route]
    missing = None
    if "spot" in routes and not spot_route.available():
        if route == "spot":
            spot_route.require()  # raises the "Spot missing" error
        routes = ("own",)
        missing = "Spot is not installed"
        warnings = warnings + ("Spot is not installed: verdicts from the own evaluator only",)
    results: list[QueryResult] = []
    why: str | None = None
    status: dict[str, RouteStatus] = {}
    verdict_from: str | None
    if lasso:
        results, phi_verdict, status, verdict_from = _lasso_results(spec, trace, routes,
                                                                    bounds, method)
        for r in results:
            if r.verdict == "inconclusive" and r.explanation is not None:
                warnings = warnings + (f"query {r.name} not decided: {r.explanation}",)
        for st in status.values():
            if st.status == "not finished":
                warnings = warnings + (f"the {st.route} route did not finish: {st.reason}",)
    elif any(bounds.timeout_s[r] is not None for r in routes):
        got = run_finite(list(spec.queries), routes, bounds, trace.path)
        status.update(got.status)
        done = tuple(r for r in routes if status[r].finished)
        verdict_from = "both" if len(done) == 2 else done[0] if done else None
        word = label_word(spec, trace)
        values = evaluate(spec.phi, word)
        for q, (verdict, reason) in zip(spec.queries, got.found, strict=True):
            results.append(_query_result(q, verdict, word, values, trace, reason,
                                         verdict_from=verdict_from))
        phi_verdict, why = got.phi
        warnings = warnings + tuple(w for w in got.warnings if w not in warnings)
        for st in status.values():
            if st.status == "not finished":
                warnings = warnings + (f"the {st.route} route did not finish: {st.reason}",)
    else:
        t0 = time.monotonic()
        word = label_word(spec, trace)
        values = evaluate(spec.phi, word)
        decider = finite.Decider(routes, trace.path)
        found = [finite.query_verdict(q, decider) for q in spec.queries]
        verdict_from = "both" if len(routes) == 2 else routes[0]
        for q, (verdict, reason) in zip(spec.queries, found, strict=True):
            results.append(_query_result(q, verdict, word, values, trace, reason,
                                         verdict_from=verdict_from))
        phi_verdict, why = finite.phi_verdict(spec.queries, [v for v, _ in found], decider)
        warnings = warnings + tuple(w for w in decider.warnings if w not in warnings)
        took = time.monotonic() - t0
        for name in routes:  # no time bound: the decisions are bounded by tableau steps
            status[name] = RouteStatus(name, "finished", took, None, len(found), len(found))
    for name in VERDICT_ROUTES:
        if name not in status:
            status[name] = RouteStatus(name, "not run", 0.0, bounds.timeout_s[name], 0, 0,
                                       missing if name == "spot" and missing else
                                       f"not asked for (--route {route})")
    findings = check_safety(spec, trace)
    warnings = warnings + tuple(unchecked(spec, trace))
    return Report(trace=trace.path, spec=spec.path, steps=trace.n, loop_start=trace.loop_start,
                  verdict=phi_verdict, routes=routes, queries=tuple(results),
                  safety=tuple(v for v in findings if v.kind not in ENVIRONMENT_KINDS),
                  warnings=warnings,
                  environment=tuple(v for v in findings if v.kind in ENVIRONMENT_KINDS),
                  explanation=why, periods=trace.periods, parts=trace.parts,
                  route_status=MappingProxyType({r: status[r] for r in VERDICT_ROUTES}),
                  verdict_from=verdict_from)


@dataclass(frozen=True)
class _Group:
    """Queries decided on one lasso word (``pos[t]``: the word's position of step ``t``)."""

    word: Word
    queries: tuple[Query, ...]
    where: str
    pos: NDArray[np.int64] | None = None
    shown: str | None = None


def _lasso_results(spec: Spec, trace: Trace, routes: tuple[str, ...], bounds: Bounds,
                   method: str) -> tuple[list[QueryResult], str, dict[str, RouteStatus],
                                         str | None]:
    """Return the query results, Phi's verdict, the routes' status and where the verdict came from.

    On a joint lasso Phi is decided on the word with the queries (both
    routes, which must agree with the conjunction of the query verdicts); on
    a product lasso it is the conjunction of the queries, each on its own lasso.
    """
    refused: dict[str, str] = {}
    if trace.periods is not None or trace.parts is not None:
        groups, refused = _cycle_groups(spec, trace, bounds)
        joint = False
    else:
        where = f"trace {trace.path}, {trace.n} steps, loop from step {trace.loop_start}"
        groups = [_Group(label_word(spec, trace), tuple(spec.queries), where)]
        joint = True
    jobs = [Job(g.word, tuple(q.formula for q in g.queries) + ((spec.phi,) if joint else ()),
                g.where) for g in groups]
    status: dict[str, RouteStatus] = {}
    spot_verdicts: dict[tuple[int, int], bool] = {}
    own = None
    if "spot" in routes and bounds.timeout_s["spot"] is not None and "own" in routes:
        box: dict[str, Any] = {}  # the Spot child works while the own route runs here
        thread = threading.Thread(target=lambda: box.update(
            out=run_spot(jobs, bounds, method)), daemon=True)
        thread.start()
        own = run_own(jobs, bounds)
        thread.join()
        spot_verdicts, status["spot"] = box["out"]
    else:
        if "spot" in routes:
            spot_verdicts, status["spot"] = run_spot(jobs, bounds, method)
        if "own" in routes:
            own = run_own(jobs, bounds)
    if own is not None:
        status["own"] = own.status
    own_verdicts = own.verdicts if own is not None else {}
    decided: dict[tuple[int, int], tuple[bool, str]] = {}
    for j, job in enumerate(jobs):
        for i, f in enumerate(job.formulas):
            a, b = spot_verdicts.get((j, i)), own_verdicts.get((j, i))
            if a is not None and b is not None and a != b:
                raise RouteDisagreement(
                    f"Spot says the trace {'satisfies' if a else 'violates'} "
                    f"{to_spot(f)}, the own evaluator says it "
                    f"{'satisfies' if b else 'violates'} it ({job.where})", file=trace.path)
            if a is not None or b is not None:
                decided[(j, i)] = (bool(a if a is not None else b),
                                   "both" if a is not None and b is not None
                                   else "spot" if a is not None else "own")
    out: dict[str, QueryResult] = {}
    for j, g in enumerate(groups):
        values = own.values.get(j) if own is not None else None
        for i, q in enumerate(g.queries):
            got = decided.get((j, i))
            verdict = "inconclusive" if got is None else \
                "satisfied" if got[0] else "violated"
            out[q.name] = _query_result(q, verdict, g.word, values, trace, pos=g.pos,
                                        periods_shown=g.shown,
                                        verdict_from=None if got is None else got[1])
    if refused:
        recorded = recorded_word(spec, trace, None)
        for q in spec.queries:
            if q.name in refused:
                res = _query_result(q, "inconclusive", recorded, None, trace)
                out[q.name] = replace(res, explanation=refused[q.name], loop_length=None)
    results = [out[q.name] for q in spec.queries]
    verdicts = [r.verdict for r in results]
    conj = "violated" if "violated" in verdicts else \
        "satisfied" if all(v == "satisfied" for v in verdicts) else "inconclusive"
    phi_verdict = conj
    if joint:
        got = decided.get((0, len(spec.queries)))
        if got is not None:
            phi_verdict = "satisfied" if got[0] else "violated"
            if conj != "inconclusive" and phi_verdict != conj:
                raise RouteDisagreement(
                    f"the verdict of Phi ({phi_verdict}) is not the conjunction of the query "
                    f"verdicts; formula {to_spot(spec.phi)}", file=trace.path)
    froms = {x[1] for x in decided.values()}
    verdict_from = None if phi_verdict == "inconclusive" else \
        "both" if froms == {"both"} else \
        "own" if all(k in own_verdicts for k in decided) else \
        "spot" if all(k in spot_verdicts for k in decided) else "mixed"
    return results, phi_verdict, status, verdict_from


def query_robots(spec: Spec, f: Formula) -> frozenset[str]:
    """Return the robots whose cells decide ``f``: the ``robots`` of its propositions."""
    return atom_robots(spec, f.atoms())


def query_loop_length(periods: Mapping[str, int], robots: frozenset[str]) -> int:
    """Return the period of a query's word on a product lasso: ``lcm`` of its robots' periods.

    >>> query_loop_length({"r1": 4, "r2": 6, "r3": 5}, frozenset({"r1", "r2"}))
    12
    >>> query_loop_length({"r1": 4}, frozenset())
    1
    """
    return math.lcm(1, *(periods[r] for r in robots))


def _parts_read(trace: Trace, comps: frozenset[tuple[str, str]]) -> list[int]:
    """Return the indices of the parts of a parts lasso whose components are in ``comps``."""
    assert trace.parts is not None
    return [i for i, p in enumerate(trace.parts)
            if any((("robot", r) in comps) for r in p.robots)
            or any((("sensor", s) in comps) for s in p.sensors)]


def _cycle_groups(spec: Spec, trace: Trace, bounds: Bounds
                  ) -> tuple[list[_Group], dict[str, str]]:
    """Return the lasso groups of a product or parts lasso, and the queries refused.

    Each query is decided on the lasso of its own components
    (:func:`~monitors.labels.word_shape`); queries with the same components
    share one word. On a parts lasso a query whose loop exceeds the bound is
    refused (name -> reason: it is inconclusive); on a product lasso it is an
    error.
    """
    assert trace.loop_start is not None
    limit = min(MAX_QUERY_LOOP, bounds.max_loop)
    comps = {q.name: atom_components(spec, q.formula.atoms()) for q in spec.queries}
    shapes = {q.name: word_shape(spec, trace, q.formula.atoms()) for q in spec.queries}
    refused: dict[str, str] = {}
    for q in spec.queries:
        length = shapes[q.name][1]
        if length <= limit:
            continue
        if trace.parts is None:
            assert trace.periods is not None
            rs = sorted(query_robots(spec, q.formula))
            shown = ", ".join(f"{r} {trace.periods[r]}" for r in rs)
            raise MonitorError(
                f"{trace.path}: query {q.name}'s word on the product lasso repeats only every "
                f"{length:,} steps (the lcm of the periods of its robots: {shown}), "
                f"more than the monitor's bound of {limit:,} positions",
                hint="the monitor decides each query on a lasso with that loop; check a "
                     "trace with shorter cycles, or a finite trace")
        idx = _parts_read(trace, comps[q.name])
        shown = ", ".join(f"parts[{i}] {trace.parts[i].period}" for i in idx)
        refused[q.name] = (
            f"the query reads {len(idx)} parts whose loops repeat together only every "
            f"{length:,} steps (the lcm of their periods: {shown}), more than the monitor's "
            f"bound of {limit:,} positions (max_loop)")
    columns: dict[tuple[str, str], NDArray[np.bool_]] = {}
    by_comps: dict[frozenset[tuple[str, str]], list[Query]] = {}
    for q in spec.queries:
        if q.name not in refused:
            by_comps.setdefault(comps[q.name], []).append(q)
    groups = []
    for cs, queries in by_comps.items():
        k, length = shapes[queries[0].name]
        atoms = set().union(*(q.formula.atoms() for q in queries))
        word = product_word(spec, trace, atoms, length, columns, prefix=k)
        if trace.parts is None:
            assert trace.periods is not None
            rs = sorted(r for kind, r in cs if kind == "robot")
            periods = ", ".join(f"{r} {trace.periods[r]}" for r in rs) or "none"
            where = (f"trace {trace.path}, {trace.n} steps, a product lasso from step {k}; "
                     f"the query's own lasso: loop of {length} steps, steps "
                     f"{k}..{k + length - 1} (periods of its robots: {periods})")
            shown = f"a product lasso: its robots' cycles, periods {periods}"
        else:
            idx = _parts_read(trace, cs)
            periods = ", ".join(f"parts[{i}] from step {trace.parts[i].loop_start} every "
                                f"{trace.parts[i].period}" for i in idx) or "none"
            where = (f"trace {trace.path}, {trace.n} steps, a parts lasso; the query's own "
                     f"lasso: loop of {length} steps, steps {k}..{k + length - 1} (its "
                     f"parts: {periods})")
            shown = f"a parts lasso: its parts' loops, {periods}"
        pos = np.arange(trace.n, dtype=np.int64)
        pos[k:] = k + (pos[k:] - k) % length
        groups.append(_Group(word, tuple(queries), where, pos, shown))
    return groups, refused


def _query_result(q: Query, verdict: str, word: Word,
                  values: Mapping[Formula, NDArray[np.bool_]] | None, trace: Trace,
                  explanation: str | None = None, *, pos: NDArray[np.int64] | None = None,
                  periods_shown: str | None = None,
                  verdict_from: str | None = None) -> QueryResult:
    """Return the result of ``q``; ``pos[t]``: the word's position of recorded step ``t``.

    ``pos`` None: the word's positions are the recorded steps (a joint lasso
    or a finite trace). ``values`` None: the own route did not finish on this
    word, so the activations are counted (``psi`` is Boolean) but the
    response times and the explanation are not computed.
    """
    if pos is None:
        pos = np.arange(trace.n, dtype=np.int64)
    loop_length = None if word.loop_start is None else word.n - word.loop_start
    if values is None:
        psi = evaluate(q.psi, word)[q.psi][pos]
        act = psi.copy()
        act[1:] &= ~psi[:-1]
        count = int(act.sum())
        return QueryResult(q.name, to_spot(q.formula), verdict, count, {
            "count": count, "answered": None, "min": None, "median": None, "max": None,
            "unanswered": [], "unanswered_count": None,
            "note": "not computed: the own route did not finish on this lasso"},
            None, (), loop_length, verdict_from)
    psi = values[q.psi][pos]  # on the recorded steps
    weak = q.formula.args[0].args[1].args[0]  # phi W !psi
    act = psi.copy()
    act[1:] &= ~psi[:-1]
    starts = np.nonzero(act)[0]
    w = values[weak]
    if word.loop_start is not None:
        w = np.concatenate((w, w[word.loop_start:]))
    nxt = next_true(w)[: word.n]
    at = pos[starts]
    times = nxt[at] - at
    answered = nxt[at] < len(w)
    ans = times[answered].tolist()
    response: dict[str, Any] = {
        "count": int(len(starts)), "answered": len(ans),
        "min": min(ans) if ans else None,
        "median": statistics.median(ans) if ans else None,
        "max": max(ans) if ans else None,
        "unanswered": [int(t) for t in starts[~answered][:_MAX_LISTED]],
        "unanswered_count": int((~answered).sum()),
    }
    env: tuple[Mapping[str, bool], ...] = ()
    if verdict == "violated" and word.loop_start is not None:
        k = word.loop_start
        if trace.parts is None:
            sensor_rows = np.unique(trace.sensor_values[k:], axis=0)
            env = tuple({s: bool(v) for s, v in zip(trace.sensors, row, strict=True)}
                        for row in sensor_rows)
        else:  # the sensors the query reads, over its own lasso's loop
            names = [s for s in trace.sensors if s in word.values]
            if names:
                rows = np.unique(np.stack([word.values[s][k:] for s in names], axis=1), axis=0)
                env = tuple({s: bool(v) for s, v in zip(names, row, strict=True)}
                            for row in rows)
        phi_vals = values[q.phi]
        bad = int(np.nonzero(~phi_vals[k:])[0][0]) + k
        own = "" if periods_shown is None else (
            f" of the query's own lasso ({periods_shown}, repeat together every "
            f"{word.n - k} steps)")
        explanation = (f"{q.psi} holds at every step of the loop{own} (steps "
                       f"{k}..{word.n - 1}), but {q.phi} fails at step {bad}: "
                       f"{explain(q.phi, bad, word, values)}")
    return QueryResult(q.name, to_spot(q.formula), verdict, int(len(starts)), response,
                       explanation, env, loop_length, verdict_from)


def _order(word: Word, i: int) -> list[int]:
    """Return the positions from ``i`` on, each loop position once."""
    out: list[int] = []
    seen: set[int] = set()
    p: int | None = i
    while p is not None and p not in seen:
        seen.add(p)
        out.append(p)
        p = word.successor(p)
    return out


def explain(f: Formula, i: int, word: Word, values: Mapping[Formula, NDArray[np.bool_]]) -> str:
    """Return why ``f`` is false at position ``i``, in words."""
    if bool(values[f][i]):
        return f"{f} holds at step {i}"
    k = word.loop_start
    loop = f"in the loop (steps {k}..{word.n - 1})" if k is not None and i >= k else \
        f"from step {i} on"
    op = f.op
    if op == "ap":
        return f"{f.name} is false at step {i}"
    if op == "not" and f.args[0].op == "ap":
        return f"{f.args[0].name} is true at step {i}"
    if op == "false":
        return "false never holds"
    if op == "and":
        bad = next(a for a in f.args if not values[a][i])
        return explain(bad, i, word, values)
    if op == "or":
        return "; and ".join(explain(a, i, word, values) for a in f.args)
    if op == "implies":
        return f"{f.args[0]} holds at step {i}, but {explain(f.args[1], i, word, values)}"
    if op == "X":
        s = word.successor(i)
        return f"there is no step after {i}" if s is None else \
            explain(f.args[0], s, word, values)
    if op == "F":
        a = f.args[0]
        if a.op == "ap":
            return f"{a.name} is never visited {loop}"
        return f"{a} never holds {loop}"
    if op in ("G", "W"):
        a = f.args[0]
        j = next(p for p in _order(word, i) if not values[a][p])
        return explain(a, j, word, values)
    if op == "U":
        a, b = f.args
        path = _order(word, i)
        if not any(values[b][p] for p in path):
            return f"{b} never holds {loop}"
        j = next(p for p in path if not values[a][p])
        return f"{explain(a, j, word, values)} before {b} holds"
    return f"{f} is false at step {i}"
