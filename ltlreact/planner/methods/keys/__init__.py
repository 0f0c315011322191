"""The ``keys`` method: the exact key-cell abstraction with time-abstracted holds.

Applies when every robot's stay costs 0 and all its moves cost the same
``mu_i > 0`` (MT*'s workspaces, the paper's UGVs). Proof sketch
(docs/planning.md, "The fast engine"):

* A robot's *key cells* are its reachable cells whose label meets the
  automaton's propositions, and its start. Any run of the robot splits into
  visits to key cells and *stretches* through non-key cells (label empty)
  from a key ``k`` to a key ``k'``. Replacing a stretch of ``l`` steps by a
  shortest ``k -> k'`` path through non-key cells (``h <= l`` hops, ``h >= 2``)
  and waiting at its last interior cell for free leaves the word unchanged
  and costs no more; adjacent keys are a direct hop. So a robot is exactly
  described by ``at k`` or ``go(k, k', r)`` (on the fixed path ``k -> k'``
  with ``r >= 1`` hops left; ``r = 1``: ready to arrive); moving on as early
  as possible dominates waiting (a smaller ``r`` can simulate a larger one).
* A *macro step* is one time step in which at least one robot changes
  (departs, hops, arrives) and the others stay or move on, followed by a
  *hold*: the new joint letter ``sigma`` is read ``t >= 1`` times in all while
  the travellers move on. The automaton's relation ``M_t`` of ``sigma^t`` is
  eventually periodic, so holds of ``t >= J`` (J: when every traveller is
  ready) are one edge with relation ``union_{t >= J} M_t`` (the run picks
  ``t``), and the shorter holds are kept only where their relation is not
  dominated by it. Letters an ``X`` constrains (MT*'s phi2 forbids holding a
  gather letter twice) are thus timed exactly, and stutter-safe ones cost
  nothing extra.
* The abstract product (positions, Büchi state) has the same accepting
  lassos and cycle costs as the real one (each macro edge realises to real
  steps of the same cost, and every real lasso maps to an abstract one of no
  greater cost), so the cheapest accepting cycle found by the exact engine's
  Dijkstra-over-SCCs scheme on it has the optimal suffix cost.

The prefix is the cheapest path into the cycle at a macro-step boundary (real
cost: departures already paid minus the moves still ahead); for
prefix-independent formulas (``f == X f``, every reduced spec ``FG(..)``)
it is then improved by entering the cycle at its cheapest real state. It is
reported ``prefix_optimal`` only when 0.

Modules: :mod:`.abstraction` (key robots, hold relations, the macro edges
in Python), :mod:`.reference` (the plain-Python search), :mod:`.tables`
(the abstraction as flat int64 columns, without numpy), :mod:`.native` and
the C extension ``_ckeys`` (the same search in C over those columns),
:mod:`.compiled` and :mod:`._kernels` (the same search as numba kernels):
all give the same graph, in the same node order, and the same cycle
(tests/test_keys_ckernel.py, tests/test_fast_keys_compiled.py);
:mod:`.solver` (:func:`solve_keys`: search and realisation). The C kernel
is built at install where a C compiler is present and loads in about a
millisecond, so it runs at every size (:func:`search_route`); without it,
small instances (:data:`REFERENCE_MAX`: key-cell combinations times
automaton states) search in plain Python without importing numba and
larger ones load the numba kernels from numba's cache (0.5-1 s once per
process). What does not depend on the start cells is kept in the
caller's :class:`~ltlreact.planner.cache.PlannerCache` for later calls: the
robots' key searches and reach sets (per move structure and key cells) and
the hold-plan tables (with the automata choice). An edge on which a robot
leaves its unlabelled start (never re-entered) lies on no cycle, so it is
relaxed for the prefix and not kept.

May import: ``ltlreact.errors``, ``ltlreact.logic``, ``ltlreact.ts``, the
planner's ``model``, ``cache``, ``graphs``, :mod:`ltlreact.planner.methods`
and the product method's :class:`~ltlreact.planner.methods.product.Product`.
"""

from __future__ import annotations

import math
import sys
import time
from collections.abc import Sequence

from ltlreact.errors import NoPlan
from ltlreact.planner.methods import Problem, lasso_costs, paths_plan
from ltlreact.planner.methods.keys import native
from ltlreact.planner.methods.keys.solver import KeySolution, solve_keys
from ltlreact.planner.methods.product.product import explain_no_plan
from ltlreact.planner.model import Plan
from ltlreact.planner.rounds import choose_automata, primitive_period
from ltlreact.ts import RobotTS

#: Test switch (mutation tests): cut the suffix walk ``C^k`` to its primitive root ``C``.
REDUCE_ROUNDS = True
#: Up to this many (key-cell combination, automaton state) pairs, a process without
#: the compiled kernels loaded searches in plain Python (:mod:`.reference`). Measured
#: in process (spot imported, the translation cached, load 1.4-4): MT*'s phi2 with 2
#: robots (7^2 x 4 = 196) plans in about 13 ms of CPU plain; with 3 robots
#: (7^3 x 8 = 2,744; 3,025 abstract states on each of the five maps) in 0.19-0.21 s
#: of CPU plain, against 0.53-1.16 s wall on the compiled route (importing numba and
#: loading the kernels' machine code dominate); since the plain search's column-wise
#: edges, solve_keys takes 94-119 ms of CPU there (in a ``ltlreact plan`` process, the
#: fastest of 3 runs per map, load 0.8-0.9). Set just above the largest size
#: measured: the abstract graph grows faster than this count (the same maps with an
#: automaton of 27 states, 9,261 pairs, took 14 s plain against 2 s compiled).
REFERENCE_MAX = 3_000
_KERNELS = "ltlreact.planner.methods.keys._kernels"
#: Test switch: False leaves the C kernel unused (the routes are then those of an install
#: without it: plain Python up to :data:`REFERENCE_MAX`, numba past it).
USE_C = True

__all__ = ["KeySolution", "solve_keys", "KeysMethod", "METHOD", "search_route", "use_compiled"]


class KeysMethod:
    """The ``keys`` method: the paper's objective on a translated formula."""

    name = "keys"

    def applies(self, problem: Problem) -> bool:
        """Return whether the objective is the paper's and the formula is translated."""
        return problem.objective.kind == "suffix-then-prefix" and problem.buchi is not None

    def solve(self, problem: Problem) -> Plan:
        """Return the ``keys`` plan (suffix proven when one round is; prefix proven only when 0).

        The automata searched are :func:`~ltlreact.planner.rounds.automata_for`'s;
        without a one-round proof the suffix is a primitive root of the best
        cycle and its lower bound the abstract cycle cost over the round bound.
        """
        t0 = time.monotonic()
        buchi = problem.buchi
        if buchi is None:
            raise ValueError("the keys method needs the automaton")
        choice = choose_automata(problem.robots, buchi, problem.cache,
                                 timeout=problem.limits.translate_timeout_s)
        best: tuple[tuple[int, int], KeySolution] | None = None
        for aut in choice.automata:
            route = search_route(problem.robots, aut.aps, aut.num_states)
            try:
                sol = solve_keys(problem.robots, aut, max_states=problem.limits.max_states,
                                 deadline=problem.deadline,
                                 prefix_independent=choice.prefix_independent,
                                 cache=problem.cache, tables=choice.tables,
                                 compiled=route != "python",
                                 kernel=None if route == "python" else route)
            except NoPlan:
                continue
            pre_c, suf_c = lasso_costs(problem.robots, sol.prefix, sol.suffix)
            if best is None or (suf_c, pre_c) < best[0]:
                best = ((suf_c, pre_c), sol)
        if best is None:
            raise NoPlan("no accepting lasso exists: "
                         + explain_no_plan(problem.robots, buchi))
        (cycle_cost, _), sol = best
        suffix = sol.suffix
        if REDUCE_ROUNDS:   # the walk is C^k: C^omega is the same word
            period = primitive_period(list(zip(*suffix, strict=True)))
            suffix = tuple(s[:period] for s in suffix)
        lower = None if choice.one_round else float(math.ceil(cycle_cost / choice.rounds))
        stats = {"method": self.name, "abstract_states": sol.abstract_states,
                 "abstract_edges": sol.abstract_edges, "automaton": choice.route,
                 "rounds_bound": choice.rounds, "search": sol.search}
        return paths_plan(problem, sol.prefix, suffix, proven_prefix=sol.prefix_optimal,
                          stats=stats, t0=t0, suffix_lower_bound=lower,
                          unproven_note="suffix cost proven optimal; the prefix is the best "
                                        "entry found, proven lower bound 0")


def search_route(robots: Sequence[RobotTS], aps: frozenset[str] | set[str],
                 num_states: int) -> str:
    """Return the search to run: ``"c"``, ``"numba"`` or ``"python"``.

    The C kernel whenever it is built (and :data:`USE_C`): it loads in about
    a millisecond and is the fastest at every size. Otherwise numba where
    :func:`use_compiled` says so, else the plain-Python reference.
    """
    if USE_C and native.CKEYS is not None:
        return "c"
    return "numba" if use_compiled(robots, aps, num_states) else "python"


def use_compiled(robots: Sequence[RobotTS], aps: frozenset[str] | set[str],
                 num_states: int) -> bool:
    """Return whether a process without the C kernel runs numba (see :data:`REFERENCE_MAX`).

    Always once the compiled kernels are loaded in this process; otherwise
    when the robots' key-cell combinations (labelled cells meeting ``aps``,
    plus the start) times ``num_states`` exceed :data:`REFERENCE_MAX`.
    """
    if _KERNELS in sys.modules:
        return True
    size = max(1, num_states)
    for r in robots:
        size *= 1 + sum(1 for lab in r.labels.values() if lab & aps)
        if size > REFERENCE_MAX:
            return True
    return False


#: The method object the portfolio uses.
METHOD = KeysMethod()
