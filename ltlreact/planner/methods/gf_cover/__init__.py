"""The ``gf-cover`` method: exact solver for conjunctions of ``GF`` over positive disjunctions.

The first method of the fast engine (docs/planning.md,
"The fast engine"). It applies when the formula is equivalent (checked by
Spot, :func:`~ltlreact.logic.spot_adapter.gf_conjuncts`) to
``GF(|D_1) & .. & GF(|D_k)``, every robot's graph is undirected with one
move cost ``mu_i``, and either every stay costs 0 or every stay costs
``mu_i`` (the paper's UGV and UAV groups). Then a lasso satisfies the
formula iff the robots' cycles jointly visit, for every ``j``, a cell where
some proposition of ``D_j`` holds for the robot standing there; the robots
need no synchronisation, so each robot's cycle can be rotated on its own.
A robot's cycle is a closed *walk*: key cells (cells serving a conjunct)
joined by shortest paths. Its *entry* is the cell of the walk closest to
the robot's start, where the prefix joins it.

* All stays free: suffix cost ``sum_i mu_i t_i(S_i)``, where ``t_i(S)`` is
  the fewest moves of a closed walk of robot ``i`` covering the conjuncts
  ``S`` (a generalised TSP on key cells, solved by Held-Karp dynamic
  programming over subsets); the prefix cost is ``sum_i mu_i d_i(S_i)``,
  ``d_i`` the least entry distance among optimal walks (tracked
  lexicographically in the same DP), so both levels of the objective are
  minimised exactly by a min-sum subset convolution.
* All stays cost ``mu_i``: every robot pays every step, so the suffix costs
  ``M * L`` (``M = sum_i mu_i``) with ``L = max(1, max_i t_i(S_i))``: the
  least ``L`` such that the conjuncts split into sets with ``t_i(S_i) <= L``
  (direct for two robots, else bisection with exact inclusion-exclusion
  counts of covering tuples over the subset lattice). The prefix costs
  ``M * K`` with ``K`` the latest entry, and a robot whose walk is shorter
  than ``L`` may detour towards its start: its least entry for a set ``S``
  is ``e_i(S) = min ds_i(c)`` over cells ``c`` and key walks ``a .. b``
  covering ``S`` with ``H(S, a, b) + d(b, c) + d(c, a) <= L`` (the cycle
  through ``c`` that closes the walk), exact by construction: every closed
  walk through ``c`` has that form, with ``b, a`` the key visits around
  ``c``. ``H`` (Held-Karp over first and last key, pruned to walks that can
  still close within ``L``) and a table of the best ``c`` per pair and
  budget give ``e_i`` for every set, and ``K`` is the least value with a
  cover by sets of ``e_i(S_i) <= K``. One robot needs none of this: its walk
  has no slack, and ``(t, d)`` is its optimum.

Modules: :mod:`.graph` (move graphs, key cells), :mod:`.tours` (Held-Karp
tables), :mod:`.cover` (splitting the conjuncts among robots),
:mod:`.solver` (:func:`solve_gf`), :mod:`._kernels` (the compiled loops),
all over numpy arrays; :mod:`.plain` (:func:`~.plain.solve_small`): the
stay-free case of several robots over lists, the same loops in the same
order, which the method runs first on small instances so that a small plan
never imports numpy (tests/test_planner_gf_plain.py checks both routes give
the same plans).
Beyond :mod:`.plain`'s case there is no plain-Python reference of the
kernels (tests/test_planner_gf_prefix.py checks the plans against a
brute-force enumeration instead). Costs are recomputed from the returned
paths. References: M. Held and R. M. Karp, "A
dynamic programming approach to sequencing problems", 1962; A. Björklund et
al., "Set partitioning via inclusion-exclusion", 2009.

May import: ``ltlreact.errors``, ``ltlreact.logic``, ``ltlreact.ts``, the
planner's ``model``, ``cache``, ``graphs`` and :mod:`ltlreact.planner.methods`.
"""

from __future__ import annotations

import dataclasses
import importlib
import time
from typing import TYPE_CHECKING, Any

from ltlreact.errors import NotApplicable
from ltlreact.planner.methods import Problem, paths_plan
from ltlreact.planner.methods.gf_cover.plain import solve_small
from ltlreact.planner.model import Plan

if TYPE_CHECKING:
    from ltlreact.planner.methods.gf_cover.bounded import BoundedSolution, solve_bounded
    from ltlreact.planner.methods.gf_cover.graph import (
        MAX_CONJUNCTS,
        MAX_KEY_NODES,
        MAX_PATH_TABLE,
        OutOfReach,
    )
    from ltlreact.planner.methods.gf_cover.solver import GFSolution, solve_gf

__all__ = ["GFSolution", "solve_gf", "BoundedSolution", "solve_bounded", "OutOfReach",
           "GfCoverMethod", "METHOD", "MAX_CONJUNCTS", "MAX_KEY_NODES", "MAX_PATH_TABLE"]

#: Where each re-exported name lives. The submodules import numpy, so they are imported
#: when a name is first read (PEP 562) or the method first solves, not with the package:
#: the portfolio asks every formula whether it is a conjunction of GF, and that answer
#: (:meth:`GfCoverMethod.applies`) needs none of them.
_LAZY = {"GFSolution": "solver", "solve_gf": "solver", "BoundedSolution": "bounded",
         "solve_bounded": "bounded", "OutOfReach": "graph", "MAX_CONJUNCTS": "graph",
         "MAX_KEY_NODES": "graph", "MAX_PATH_TABLE": "graph"}


#: Test switch: when False, every instance plans on the numpy route (:func:`solve_gf`).
USE_PLAIN = True


def __getattr__(name: str) -> Any:
    """Return a re-exported name of a submodule, importing that submodule (PEP 562)."""
    where = _LAZY.get(name)
    if where is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(f"{__name__}.{where}"), name)
    globals()[name] = value   # read once; a test may then replace it (monkeypatch)
    return value


def _get(name: str) -> Any:
    """Return the package's ``name`` as it is now (a replaced one included)."""
    return globals()[name] if name in globals() else __getattr__(name)


class GfCoverMethod:
    """The ``gf-cover`` method: the paper's objective, a conjunction of GF (text suffices)."""

    name = "gf-cover"

    def applies(self, problem: Problem) -> bool:
        """Return whether the objective is the paper's and the formula is a conjunction of GF."""
        return (problem.objective.kind == "suffix-then-prefix"
                and problem.cache.gf_conjuncts(problem.formula) is not None)

    def solve(self, problem: Problem) -> Plan:
        """Return the ``gf-cover`` plan (suffix proven; prefix proven unless the stats say).

        Past the exact search's reach (:class:`OutOfReach`), the best plan
        found with a proven lower bound (:mod:`.bounded`): ``optimal`` false,
        ``gap`` the suffix cost minus that bound.
        """
        t0 = time.monotonic()
        conj = problem.cache.gf_conjuncts(problem.formula)
        if conj is None:
            raise NotApplicable("not a conjunction of GF")
        # small stay-free instances in plain Python (no numpy), the others with numpy
        sol = solve_small(problem.robots, conj, problem.cache) if USE_PLAIN else None
        if sol is None:
            out_of_reach = _get("OutOfReach")
            try:
                sol = _get("solve_gf")(problem.robots, conj, problem.cache,
                                       deadline=problem.deadline)
            except out_of_reach as exc:
                return self._bounded(problem, conj, t0, exc.message)
        stats = {"method": self.name, "gf_case": sol.case, "conjuncts": len(conj)}
        return paths_plan(problem, sol.prefix, sol.suffix, proven_prefix=sol.prefix_optimal,
                          stats=stats, t0=t0,
                          unproven_note="suffix cost proven optimal; the prefix is the best "
                                        "found (stay-paid robots with slack), proven lower "
                                        "bound 0")

    def _bounded(self, problem: Problem, conj: tuple[frozenset[str], ...], t0: float,
                 why: str) -> Plan:
        """Return the best plan found past the exact search, with its proven bound."""
        b = _get("solve_bounded")(problem.robots, conj, problem.cache, deadline=problem.deadline)
        stats = {"method": self.name, "gf_case": b.case, "conjuncts": len(conj),
                 "gf_route": "bounded", "gf_bound_conjuncts": len(b.bound_conjuncts),
                 "gf_exact_out_of_reach": why, "gf_solver": b.solver,
                 "gf_bound_by": b.bound_by}
        by = ("CP-SAT's proven bound on the covering/routing model" if b.bound_by == "cp-sat"
              else f"the exact optimum of {len(b.bound_conjuncts)} of the {len(conj)} "
                   "conjuncts")
        got = paths_plan(problem, b.prefix, b.suffix, proven_prefix=False, stats=stats, t0=t0,
                         suffix_lower_bound=b.suffix_lower_bound,
                         unproven_note=f"suffix cost proven optimal (it meets {by}); the "
                                       "prefix is the best found, proven lower bound 0")
        if got.gap > 0:
            note = (f"exact search out of reach ({why}): the best plan found; suffix cost "
                    f"{got.cost_suffix} against a proven lower bound of "
                    f"{b.suffix_lower_bound:g} ({by}); prefix lower bound 0")
            got = dataclasses.replace(got, stats={**got.stats, "note": note})
        return got


#: The method object the portfolio uses.
METHOD = GfCoverMethod()
