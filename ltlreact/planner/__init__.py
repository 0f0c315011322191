"""Optimal prefix-suffix planning for a group of robots (Singh & Saha, Sec. III-A3).

:func:`plan` returns a minimum-cost lasso ``prefix . suffix^omega`` of the
robots' joint transition system whose word satisfies an LTL formula
(normally the reduced spec ``Phi_redc`` of a group). Two engines sit behind
it: ``exact`` (:mod:`ltlreact.planner.exact`, the reference) and ``fast``
(:mod:`ltlreact.planner.fast`, the default, a portfolio of the methods in
:mod:`ltlreact.planner.methods`). Semantics, objective and limits:
docs/planning.md. Results are kept only in a :class:`PlannerCache`: pass
one to share translations and tables between calls (``cache=None``: a new
one for the call).

The planner may import only ``ltlreact.errors``, ``ltlreact.logic`` and
``ltlreact.ts`` (and ``ltlreact.children`` through the logic); never spec,
workspace, grouping, manager, sim or cli.

>>> from ltlreact.ts import RobotTS
>>> line = {(x, 0): [((x + d, 0), 1) for d in (-1, 1) if 0 <= x + d < 4] for x in range(4)}
>>> r1 = RobotTS.build("r1", line, start=(0, 0), stay_cost=0,
...                    labels={(1, 0): {"a"}, (3, 0): {"b"}})
>>> p = plan([r1], "FG(F a & F b)", engine="exact")
>>> p.cost_prefix, p.cost_suffix, p.suffix["r1"]
(1, 4, ((1, 0), (2, 0), (3, 0), (2, 0)))
>>> feasible([r1], "F a & G !b")
True
"""

from __future__ import annotations

import importlib
import time
from collections.abc import Sequence
from typing import Any, Protocol

from ltlreact.errors import LtlreactError, NoPlan, NotApplicable, PlannerLimit
from ltlreact.logic.buchi import Buchi
from ltlreact.planner.cache import PlannerCache
from ltlreact.planner.graphs import reachable_nodes
from ltlreact.planner.methods.product import Product, needed_robots, nonempty
from ltlreact.planner.model import (
    DEFAULT_LIMITS,
    DEFAULT_OBJECTIVE,
    ENGINES,
    Limits,
    Objective,
    Plan,
    PlanStats,
)
from ltlreact.ts import RobotTS

__all__ = ["ENGINES", "Limits", "Objective", "Plan", "PlanStats", "PlannerCache",
           "engine_available", "feasible", "plan"]


class _Engine(Protocol):
    def __call__(self, robots: Sequence[RobotTS], buchi: Buchi, *, objective: Objective,
                 limits: Limits, cache: PlannerCache, deadline: float | None) -> Plan: ...


def engine_available(name: str) -> bool:
    """Return whether engine ``name`` exists (both engines ship with the planner)."""
    return name in ENGINES


def _engine(name: str) -> _Engine:
    if name not in ENGINES:
        raise LtlreactError(f"engine={name!r} is unknown",
                            hint=f"use one of {', '.join(ENGINES)}")
    mod = importlib.import_module(f"ltlreact.planner.{name}")
    solve: _Engine = mod.solve
    return solve


def _check_robots(robots: Sequence[RobotTS]) -> tuple[RobotTS, ...]:
    out = tuple(robots)
    for r in out:
        if not isinstance(r, RobotTS):
            raise LtlreactError(f"robots holds {r!r}, not a RobotTS",
                                hint="build robots with RobotTS.build or "
                                     "ltlreact.workspace.transition_systems")
    names = [r.name for r in out]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise LtlreactError(f"robots {dup} are given more than once",
                            hint="pass each robot of the group once")
    return out


def _complete(p: Plan, robots: tuple[RobotTS, ...], *, engine: str, time_s: float,
              extra: dict[str, Any]) -> Plan:
    """Return ``p`` over all ``robots``: those it lacks stay at their start."""
    prefix = {r.name: (p.prefix[r.name] if r.name in p.prefix else ()) for r in robots}
    suffix = {r.name: (p.suffix[r.name] if r.name in p.suffix else (r.start,)) for r in robots}
    stats = dict(p.stats)
    stats.update(extra)
    return Plan.build(robots=[r.name for r in robots], prefix=prefix, suffix=suffix,
                      cost_prefix=p.cost_prefix, cost_suffix=p.cost_suffix,
                      objective=p.objective, engine=engine, optimal=p.optimal, gap=p.gap,
                      time_s=time_s, stats=stats, beta=p.beta,
                      idle=tuple(p.idle) + tuple(r.name for r in robots if r.name not in p.prefix))


def plan(robots: Sequence[RobotTS], formula: str, *, engine: str = "fast",
         objective: Objective = DEFAULT_OBJECTIVE, limits: Limits = DEFAULT_LIMITS,
         cache: PlannerCache | None = None) -> Plan:
    """Return a minimum-cost lasso of ``robots`` whose word satisfies ``formula``.

    Robots without a proposition of ``formula`` stay at their start (prefix
    ``()``, suffix ``(start,)``, no cost). Raise :class:`~ltlreact.errors.NoPlan`
    if no lasso exists (the message says why) and
    :class:`~ltlreact.errors.PlannerLimit` when a bound stops the search
    (``.best`` is the best plan so far, with its gap, or None). ``cache=None``
    uses a new :class:`PlannerCache` for this call.
    """
    t0 = time.monotonic()
    group = _check_robots(robots)
    if not isinstance(objective, Objective) or not isinstance(limits, Limits):
        raise LtlreactError("objective and limits must be Objective and Limits instances",
                            hint="pass Objective(...) and Limits(...)")
    solve = _engine(engine)
    cache = PlannerCache() if cache is None else cache
    deadline = None if limits.time_limit_s is None else t0 + limits.time_limit_s
    if engine == "fast":  # gf-cover needs no automaton (FG(F u1 & .. & F u16) has 2^16 edges)
        got_text = _fast_without_automaton(group, formula, objective, cache, t0, deadline)
        if got_text is not None:
            return got_text
    buchi = cache.translate(formula, timeout=limits.translate_timeout_s)
    t_translate = time.monotonic() - t0
    needed = needed_robots(group, buchi.aps)
    if not needed:  # nothing to move: the exact engine settles the empty product at once
        solve, engine = _engine("exact"), "exact"
    extra = {"translate_s": t_translate, "formula": buchi.formula}
    try:
        got = solve(needed, buchi, objective=objective, limits=limits, cache=cache,
                    deadline=deadline)
    except PlannerLimit as exc:
        if isinstance(exc.best, Plan):
            best = _complete(exc.best, group, engine=engine, time_s=time.monotonic() - t0,
                             extra=extra)
            raise PlannerLimit(exc.message, best=best, hint=exc.hint) from None
        raise
    except NoPlan as exc:
        raise NoPlan(f"no plan for {buchi.formula!r}: {exc.message}", queries=exc.queries,
                     hint=exc.hint) from None
    return _complete(got, group, engine=engine, time_s=time.monotonic() - t0, extra=extra)


def _symmetric(r: RobotTS) -> bool:
    """Return whether every move of ``r`` can be undone (grids, undirected roadmaps)."""
    moves = {(u, v) for u, out in r.moves.items() for v, _ in out}
    return all((v, u) in moves for u, v in moves)


def _gf_feasible(group: Sequence[RobotTS], gf: tuple[frozenset[str], ...]) -> bool:
    """Decide ``GF(|D_1) & .. & GF(|D_k)`` on robots whose moves can all be undone.

    Such a robot can shuttle forever between any cells it can reach, and the
    robots move independently (the planner's joint system has no collision
    constraint), so the conjunction has a lasso iff every ``D_j`` names a
    proposition that some robot makes true on a cell it can reach.
    """
    seen: set[str] = set()
    for r in group:
        for n in reachable_nodes(r):
            seen |= r.label(n)
    return all(d & seen for d in gf)


def _fast_without_automaton(group: tuple[RobotTS, ...], formula: str, objective: Objective,
                            cache: PlannerCache, t0: float,
                            deadline: float | None) -> Plan | None:
    """Return the fast engine's plan from the formula text alone, or None to translate.

    ``deadline`` is the planner's (``limits.time_limit_s`` from ``t0``): gf-cover's
    exact search stops there and returns its bounded plan.
    """
    from ltlreact.planner import fast

    needed = needed_robots(group, cache.atoms(formula))
    if not needed:
        return None
    try:
        got = fast.solve_formula(needed, formula, objective=objective, cache=cache,
                                 deadline=deadline)
    except NotApplicable:
        return None
    except NoPlan as exc:
        raise NoPlan(f"no plan for {cache.canonical(formula)!r}: {exc.message}",
                     queries=exc.queries, hint=exc.hint) from None
    return _complete(got, group, engine="fast", time_s=time.monotonic() - t0,
                     extra={"translate_s": 0.0, "formula": cache.canonical(formula)})


def feasible(robots: Sequence[RobotTS], formula: str, *, limits: Limits = DEFAULT_LIMITS,
             cache: PlannerCache | None = None) -> bool:
    """Return whether some lasso of ``robots`` satisfies ``formula`` (product non-emptiness).

    Raise :class:`~ltlreact.errors.PlannerLimit` when a bound stops the check.
    ``cache=None`` uses a new :class:`PlannerCache` for this call.
    """
    group = _check_robots(robots)
    cache = PlannerCache() if cache is None else cache
    gf = cache.gf_conjuncts(formula)
    if gf is not None and all(_symmetric(r) for r in group):
        return _gf_feasible(group, gf)
    buchi = cache.translate(formula, timeout=limits.translate_timeout_s)
    deadline = None if limits.time_limit_s is None else time.monotonic() + limits.time_limit_s
    return nonempty(Product(needed_robots(group, buchi.aps), buchi, deadline=deadline),
                    limits=limits, deadline=deadline)
