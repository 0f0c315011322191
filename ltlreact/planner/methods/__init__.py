"""The planning methods of the ``fast`` portfolio, one package each, behind one interface.

Each method package (:mod:`.gf_cover`, :mod:`.keys`, :mod:`.product`) holds
its Python code and, when it has one, a compiled backend in ``_kernels.py``
(numba), and exports one :class:`Method`: ``applies(problem)`` checks the
cheap preconditions (the objective, the formula's shape), ``solve(problem)``
returns a :class:`~ltlreact.planner.model.Plan` or raises
:class:`~ltlreact.errors.NotApplicable` when a deeper one fails (the
portfolio then tries the next method), :class:`~ltlreact.errors.NoPlan` or
:class:`~ltlreact.errors.PlannerLimit`.

:func:`kernels` is the one way compiled code is loaded: it imports a
method's ``_kernels`` module, whose functions numba compiles on first use or
loads from its on-disk cache. Loaded machine code is process-wide, like any
import; it holds no planning results (those live in a
:class:`~ltlreact.planner.cache.PlannerCache`).

May import: ``ltlreact.errors``, ``ltlreact.logic``, ``ltlreact.ts`` and
the planner's own ``model``, ``cache`` and ``graphs``; never the packages
after the planner (manager, sim, cli) nor spec, workspace or grouping.
"""

from __future__ import annotations

import importlib
import time
from collections.abc import Sequence
from dataclasses import dataclass
from types import ModuleType
from typing import Any, Protocol

from ltlreact.errors import NotApplicable
from ltlreact.logic.buchi import Buchi
from ltlreact.planner.cache import PlannerCache
from ltlreact.planner.model import Limits, Objective, Plan
from ltlreact.ts import Node, RobotTS

__all__ = ["Problem", "Method", "NotApplicable", "kernels", "lasso_costs", "paths_plan"]

ENGINE = "fast"


@dataclass(frozen=True)
class Problem:
    """One planning question: robots (each with a proposition of the formula) and a formula.

    ``buchi`` is None when the formula has not been translated (``gf-cover``
    works from the text).
    """

    robots: tuple[RobotTS, ...]
    formula: str
    buchi: Buchi | None
    objective: Objective
    limits: Limits
    cache: PlannerCache
    deadline: float | None = None


class Method(Protocol):
    """A planning method: ``name`` (``Plan.stats["method"]``), ``applies`` and ``solve``."""

    name: str

    def applies(self, problem: Problem) -> bool:
        """Return whether the method's cheap preconditions hold (no search)."""
        ...

    def solve(self, problem: Problem) -> Plan:
        """Return the method's plan; raise NotApplicable if a deeper precondition fails."""
        ...


def kernels(method: str) -> ModuleType:
    """Return the compiled kernels of ``method`` (``"gf_cover"`` or ``"keys"``), imported once.

    Importing numba costs about 0.2 s, so no method imports its kernels
    before it needs them.
    """
    return importlib.import_module(f"ltlreact.planner.methods.{method}._kernels")


def _cost(ts: RobotTS, a: Node, b: Node) -> int:
    for v, c in ts.successors(a):
        if v == b:
            return c
    raise NotApplicable(f"internal: illegal step {a!r} -> {b!r} of {ts.name}")


def lasso_costs(robots: Sequence[RobotTS], prefixes: Sequence[Sequence[Node]],
                suffixes: Sequence[Sequence[Node]]) -> tuple[int, int]:
    """Return ``(prefix cost, suffix cost)`` of per-robot paths, recomputed from the moves."""
    cost_pre = cost_suf = 0
    for r, pre, suf in zip(robots, prefixes, suffixes, strict=True):
        path = list(pre) + [suf[0]]
        cost_pre += sum(_cost(r, a, b) for a, b in zip(path, path[1:], strict=False))
        cyc = list(suf) + [suf[0]]
        cost_suf += sum(_cost(r, a, b) for a, b in zip(cyc, cyc[1:], strict=False))
    return cost_pre, cost_suf


def paths_plan(problem: Problem, prefix: Sequence[Sequence[Node]],
               suffix: Sequence[Sequence[Node]], *, proven_prefix: bool,
               stats: dict[str, Any], unproven_note: str, t0: float,
               suffix_lower_bound: float | None = None) -> Plan:
    """Return the plan of per-robot paths (suffix-then-prefix objective).

    Costs are recomputed from the robots' moves. The suffix cost is proven
    optimal unless ``suffix_lower_bound`` (a proven bound) is below it: then
    the plan is not optimal and ``gap`` is the difference. A prefix of cost 0
    meets its only proven lower bound (0), so it is optimal too.
    """
    robots, objective = problem.robots, problem.objective
    cost_pre, cost_suf = lasso_costs(robots, prefix, suffix)
    lower = float(cost_suf) if suffix_lower_bound is None else min(float(cost_suf),
                                                                   suffix_lower_bound)
    stats = dict(stats, prefix_optimal=int(proven_prefix), lower_bound=lower,
                 suffix_lower_bound=lower, search_s=time.monotonic() - t0)
    optimal = (proven_prefix or cost_pre == 0) and lower >= cost_suf
    stats["prefix_lower_bound"] = float(cost_pre) if optimal or proven_prefix else 0.0
    if not optimal:
        stats["note"] = unproven_note if lower >= cost_suf else (
            f"suffix cost not proven optimal: proven lower bound {lower:g} "
            f"(product cycle / {stats.get('rounds_bound', '?')} rounds); prefix lower bound 0")
    return Plan.build(robots=[r.name for r in robots],
                      prefix={r.name: p for r, p in zip(robots, prefix, strict=True)},
                      suffix={r.name: s for r, s in zip(robots, suffix, strict=True)},
                      cost_prefix=cost_pre, cost_suffix=cost_suf, objective=objective.kind,
                      engine=ENGINE, optimal=optimal, gap=float(cost_suf) - lower,
                      time_s=time.monotonic() - t0, stats=stats, beta=objective.beta)
