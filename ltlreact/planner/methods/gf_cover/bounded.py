"""``gf-cover`` past the exact search: the best plan found, with a proven lower bound.

When the exact search of :func:`~.solver.solve_gf` is out of reach (too many
shared conjuncts or key cells for its tables, cover counts past its
primes, or the planner's deadline: :class:`~.graph.OutOfReach`),
:func:`solve_bounded` returns a plan of the same lasso form, never
translating the formula:

* **Plan.** Each robot's cycle is a closed walk over key cells joined by
  shortest paths (as in the exact search). The conjuncts are inserted one
  at a time where they cost least (the key of some robot serving them, at
  its cheapest position in that robot's walk; for paid stays the cost is
  the longest walk first, then the sum), then improved by local search
  (2-opt inside a walk; moving a key's visit to another robot or another
  key) until nothing improves or the time budget ends. The entry of each
  walk is its cell closest to the robot's start (:func:`~.tours.enter`).
* **Bound.** For a subset ``Q`` of the conjuncts, every lasso satisfying
  ``GF(|D_1) & .. & GF(|D_k)`` satisfies ``GF(|D_j)`` for every ``j`` in
  ``Q``, so the least suffix cost for ``Q`` (same robots, same costs) is a
  lower bound on the least suffix cost for all the conjuncts. ``Q`` is
  chosen small enough for the exact search (spread out: each next conjunct
  the farthest from those chosen) and solved exactly; its proven optimal
  suffix cost is the bound. While the first half of the time budget lasts,
  larger spread subsets are solved too and the largest bound is kept.
  When even the smallest is out of reach the bound is the trivial one
  (``sum of mu`` per step with paid stays: every cycle has a step; 0 with
  free stays).
* **Solver.** When the plan does not meet the bound and at least
  :data:`CPSAT_MIN_S` of the budget is left, CP-SAT (:mod:`.cpsat`, OR-Tools,
  imported only here) solves the same covering/routing problem (per-robot
  circuits over the key cells, a clause per conjunct, the same costs) in
  the time left, hinted with the local search's plan and given the bound
  as a constraint. Its plan replaces the local search's only if it is
  cheaper (then 2-opt polishes each walk), and the bound is the larger of
  the two (each is proven). A lone robot's tour is usually proven optimal
  there (22 points: gap 1 -> 0).

The search stops at a local optimum or at the deadline, whichever comes
first, so on a slow or loaded machine a cut search may return a worse plan
(with a larger, still honest gap); the bound does not depend on the time.
The plan carries ``optimal=False`` (the prefix is only the best found) and
``gap = suffix cost - bound`` (:func:`~ltlreact.planner.methods.paths_plan`),
``0`` when the bound is met. Tests: tests/test_planner_gap.py checks
``bound <= brute-force optimum <= cost`` on small instances.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ltlreact.errors import NoPlan, NotApplicable
from ltlreact.planner.cache import PlannerCache
from ltlreact.planner.methods import lasso_costs
from ltlreact.planner.methods.gf_cover.graph import GfRobot
from ltlreact.planner.methods.gf_cover.solver import GFSolution, assemble, solve_gf
from ltlreact.planner.methods.gf_cover.tours import enter
from ltlreact.ts import Node, RobotTS

__all__ = ["BoundedSolution", "solve_bounded", "lower_bound", "BOUND_CONJUNCTS", "BOUND_GROW",
           "SEARCH_BUDGET_S", "CPSAT_MIN_S", "CPSAT_IMPORT_S", "CPSAT_MARGIN_S"]

#: Largest subset of the conjuncts solved exactly for the lower bound, by case.
BOUND_CONJUNCTS = {"one": 14, "paid": 14, "free": 8}
#: ... and the largest one tried while the first half of the time budget lasts.
BOUND_GROW = {"one": 18, "paid": 18, "free": 10}
#: Time for the bound and the local search when the planner gives no deadline (seconds).
SEARCH_BUDGET_S = 1.0
#: CP-SAT runs only if at least this much of the budget is left after the local search, ...
CPSAT_MIN_S = 0.3
#: ... plus this much more while OR-Tools is not imported yet (0.2-0.4 s measured) ...
CPSAT_IMPORT_S = 0.3
#: ... and stops this long before the budget ends (walks, entries and the plan to build).
CPSAT_MARGIN_S = 0.1


@dataclass(frozen=True)
class BoundedSolution:
    """Per-robot paths of the best lasso found, its proven suffix lower bound and ``Q``.

    ``solver`` is CP-SAT's status (``OPTIMAL``, ``FEASIBLE``, ``UNKNOWN``, ``TOO_LARGE``) or
    ``skipped``; ``bound_by`` says which bound is the larger: ``subset``
    (the exact optimum of the conjuncts ``Q``) or ``cp-sat``.
    """

    prefix: tuple[tuple[Node, ...], ...]
    suffix: tuple[tuple[Node, ...], ...]
    suffix_lower_bound: float
    bound_conjuncts: tuple[int, ...]
    case: str
    solver: str = "skipped"
    bound_by: str = "subset"


def _walk_len(D: np.ndarray, w: Sequence[int]) -> int:
    """Return the moves of the closed key walk ``w`` (0 for one key or none)."""
    if len(w) < 2:
        return 0
    return int(sum(int(D[w[i - 1], w[i]]) for i in range(len(w))))


class _Search:
    """Per-robot closed key walks covering every conjunct, built greedily and improved."""

    def __init__(self, rbs: Sequence[GfRobot], k: int, paid: bool) -> None:
        self.rbs = rbs
        self.k = k
        self.paid = paid
        self.walks: list[list[int]] = [[] for _ in rbs]
        self.lens = [0 for _ in rbs]
        self.mu = [int(rb.mu) for rb in rbs]

    def score(self, lens: Sequence[int]) -> tuple[int, int]:
        """Return the objective of walks of these lengths (smaller is better)."""
        if self.paid:
            return (max(lens, default=0), sum(lens))
        return (sum(m * x for m, x in zip(self.mu, lens, strict=True)), 0)

    def served(self, skip: tuple[int, int] | None = None) -> int:
        """Return the conjuncts the walks serve (without the visit ``skip = (robot, position)``)."""
        got = 0
        for i, (rb, w) in enumerate(zip(self.rbs, self.walks, strict=True)):
            for p, a in enumerate(w):
                if skip != (i, p):
                    got |= rb.masks[a]
        return got

    def best_insert(self, i: int, a: int) -> tuple[int, int]:
        """Return (added moves, position) of the cheapest insertion of key ``a`` into walk ``i``."""
        D = self.rbs[i].D
        w = self.walks[i]
        if not w:
            return 0, 0
        if len(w) == 1:
            return 2 * int(D[w[0], a]), 1
        prev = np.asarray(w, dtype=np.int64)
        nxt = np.roll(prev, -1)
        delta = D[prev, a] + D[a, nxt] - D[prev, nxt]
        p = int(np.argmin(delta))
        return int(delta[p]), p + 1

    def insert_conjuncts(self, todo: int) -> None:
        """Insert keys until the conjuncts ``todo`` are served, the cheapest insertion first.

        Cheapest by the objective after the insertion, then by the most
        conjuncts of ``todo`` the key serves, then by robot, key, position.
        """
        while todo:
            best: tuple[tuple[int, int], int, int, int, int] | None = None
            for i, rb in enumerate(self.rbs):
                for a, m in enumerate(rb.masks):
                    if not m & todo:
                        continue
                    add, pos = self.best_insert(i, a)
                    lens = list(self.lens)
                    lens[i] += add
                    key = (self.score(lens), -bin(m & todo).count("1"), i, a, pos)
                    if best is None or key < best:
                        best = key
            if best is None:
                raise NoPlan("the robots cannot jointly serve every conjunct")
            _, _, i, a, pos = best
            self.walks[i].insert(pos, a)
            self.lens[i] = _walk_len(self.rbs[i].D, self.walks[i])
            todo &= ~self.rbs[i].masks[a]

    def two_opt(self, i: int) -> bool:
        """Improve walk ``i`` by 2-opt moves; return whether it changed."""
        D = self.rbs[i].D
        w = self.walks[i]
        n = len(w)
        changed = False
        improved = True
        while improved and n >= 4:
            improved = False
            for x in range(n - 1):
                for y in range(x + 2, n if x > 0 else n - 1):
                    a, b, c, d = w[x], w[x + 1], w[y], w[(y + 1) % n]
                    if int(D[a, c]) + int(D[b, d]) < int(D[a, b]) + int(D[c, d]):
                        w[x + 1:y + 1] = w[x + 1:y + 1][::-1]
                        improved = changed = True
        if changed:
            self.lens[i] = _walk_len(D, w)
        return changed

    def relocate(self) -> bool:
        """Move one key visit (its conjuncts) elsewhere if the objective improves; say so."""
        now = self.score(self.lens)
        order = sorted(range(len(self.rbs)), key=lambda i: (-self.lens[i], i))
        for i in order:
            for p in range(len(self.walks[i])):
                lost = self.rbs[i].masks[self.walks[i][p]] & ~self.served(skip=(i, p))
                saved = ([list(w) for w in self.walks], list(self.lens))
                del self.walks[i][p]
                self.lens[i] = _walk_len(self.rbs[i].D, self.walks[i])
                self.insert_conjuncts(lost)  # the removed visit is one way to serve them
                if self.score(self.lens) < now:
                    return True
                self.walks, self.lens = saved
        return False

    def improve(self, deadline: float) -> None:
        """Run 2-opt and relocation until neither improves or ``deadline`` passes."""
        while time.monotonic() < deadline:
            for i in range(len(self.rbs)):
                self.two_opt(i)
            if not self.relocate():
                break


def _spread(rbs: Sequence[GfRobot], k: int, size: int) -> list[int]:
    """Return ``size`` conjuncts, each next one the farthest from those chosen (a spread set)."""
    big = 1 << 40
    dist = np.full((k, k), big, dtype=np.int64)
    for rb in rbs:
        for a, ma in enumerate(rb.masks):
            for b, mb in enumerate(rb.masks):
                d = int(rb.D[a, b])
                for j in range(k):
                    if ma >> j & 1:
                        row = dist[j]
                        for jj in range(k):
                            if mb >> jj & 1 and d < row[jj]:
                                row[jj] = d
    # start from the conjunct with the fewest keys (the most constrained)
    nkeys = [sum(1 for rb in rbs for m in rb.masks if m >> j & 1) for j in range(k)]
    chosen = [min(range(k), key=lambda j: (nkeys[j], j))]
    near = dist[chosen[0]].copy()
    while len(chosen) < min(size, k):
        cand = [j for j in range(k) if j not in chosen]
        j = max(cand, key=lambda j: (int(near[j]), -nkeys[j], -j))
        chosen.append(j)
        near = np.minimum(near, dist[j])
    return sorted(chosen)


def lower_bound(robots: Sequence[RobotTS], conj: Sequence[frozenset[str]], cache: PlannerCache,
                rbs: Sequence[GfRobot], paid: bool, grow_until: float | None = None
                ) -> tuple[float, tuple[int, ...], GFSolution | None]:
    """Return a proven lower bound on the least suffix cost, the conjuncts it solved, their plan.

    The exact optimum of a spread subset ``Q`` (see the module docstring),
    shrunk while the exact search is out of reach; the trivial bound (and
    no plan) when no subset is in reach. Until ``grow_until``
    (``time.monotonic()``), larger spread subsets (two more conjuncts each,
    up to :data:`BOUND_GROW`) are solved too, their exact search stopped at
    that time, and the largest bound is kept (each is a proven bound).
    """
    k = len(conj)
    case = "one" if len(robots) == 1 else ("paid" if paid else "free")
    size = min(k, BOUND_CONJUNCTS[case])
    trivial = float(sum(int(rb.mu) for rb in rbs)) if paid else 0.0
    best: tuple[float, tuple[int, ...], GFSolution | None] = (trivial, (), None)
    while size >= 1:
        Q = tuple(_spread(rbs, k, size))
        try:
            sol = solve_gf(robots, [conj[j] for j in Q], cache)
        except NotApplicable:
            size -= 2
            continue
        _, cost_suf = lasso_costs(robots, sol.prefix, sol.suffix)
        best = (max(trivial, float(cost_suf)), Q, sol)
        break
    size = len(best[1]) + 2
    while (grow_until is not None and best[1] and size <= min(k, BOUND_GROW[case])
           and time.monotonic() < grow_until):
        Q = tuple(_spread(rbs, k, size))
        try:
            sol = solve_gf(robots, [conj[j] for j in Q], cache, deadline=grow_until)
        except NotApplicable:
            break
        _, cost_suf = lasso_costs(robots, sol.prefix, sol.suffix)
        if float(cost_suf) > best[0]:
            best = (float(cost_suf), Q, sol)
        size += 2
    return best


def _seed(rb: GfRobot, cycle: Sequence[Node]) -> list[int]:
    """Return the key visits of ``rb`` along a cell cycle, in order (a key walk no longer)."""
    at = {c: x for x, c in enumerate(rb.keys)}
    out: list[int] = []
    for n in cycle:
        x = at.get(rb.g.index[n])
        if x is not None and x not in out:
            out.append(x)
    return out


def _with_cpsat(rbs: Sequence[GfRobot], k: int, paid: bool, search: _Search, bound: float,
                end: float, seed: int) -> tuple[_Search, float, str, bool]:
    """Give CP-SAT what is left until ``end``; return the cheaper plan, the larger bound.

    Also CP-SAT's status (``skipped`` when it did not run) and whether its
    bound is the larger.
    """
    cost = (sum(search.mu) * max(1, max(search.lens, default=0)) if paid
            else search.score(search.lens)[0])
    need = CPSAT_MIN_S + (0.0 if "ortools.sat.python.cp_model" in sys.modules
                          else CPSAT_IMPORT_S)
    if bound >= cost or end - time.monotonic() < need:
        return search, bound, "skipped", False
    from ltlreact.planner.methods.gf_cover import cpsat  # OR-Tools: a few hundred ms at first

    left = end - CPSAT_MARGIN_S - time.monotonic()
    if left < 0.05:
        return search, bound, "skipped", False
    got = cpsat.solve_cover(rbs, k, paid, time_limit_s=left, seed=seed, hint=search.walks,
                            known_bound=bound)
    if got.cost is not None and got.cost < cost:
        found = _Search(rbs, k, paid)
        found.walks = [list(w) for w in got.walks]
        found.lens = list(got.lens)
        for i in range(len(rbs)):
            found.two_opt(i)
        search = found
    return search, max(bound, got.suffix_lower_bound), got.status, got.suffix_lower_bound > bound


def solve_bounded(robots: Sequence[RobotTS], conj: Sequence[frozenset[str]],
                  cache: PlannerCache, *, deadline: float | None = None,
                  seed: int = 0) -> BoundedSolution:
    """Return the best lasso found for ``GF(|D_1) & ..`` and a proven suffix lower bound.

    The search starts twice: from nothing, and from the exact plan of the
    bound's sub-problem (its key visits, the other conjuncts inserted);
    the better result is kept. ``deadline`` (``time.monotonic()``) ends the
    local search and CP-SAT if it comes before the budget of
    :data:`SEARCH_BUDGET_S`; ``seed`` is CP-SAT's random seed. Raise
    :class:`~ltlreact.errors.NoPlan` when some conjunct cannot be served and
    :class:`~ltlreact.errors.NotApplicable` when a precondition fails.
    """
    k = len(conj)
    rbs = [GfRobot(r, conj, cache, max_keys=None) for r in robots]
    zero = all(rb.ts.stay_cost == 0 for rb in rbs)
    paid = all(rb.ts.stay_cost == rb.mu for rb in rbs)
    if not (zero or paid):
        raise NotApplicable("mixed stay costs")
    full = (1 << k) - 1
    served = 0
    for rb in rbs:
        for m in rb.masks:
            served |= m
    if served != full:
        missing = [" | ".join(sorted(conj[j])) for j in range(k) if not served >> j & 1]
        raise NoPlan(f"no robot can reach a cell of {', '.join(missing)}",
                     hint="check which robots may make these propositions true and that "
                          "their cells are reachable")
    paid = paid and not zero
    start = time.monotonic()
    # the planner's deadline is a hard limit (60 s by default), the search budget a soft
    # one: a re-plan must not spend the whole planner limit on improving a bounded plan
    end = start + SEARCH_BUDGET_S if deadline is None else min(deadline,
                                                                start + SEARCH_BUDGET_S)
    bound, Q, sub = lower_bound(robots, conj, cache, rbs, paid,
                                grow_until=start + (end - start) / 2)
    searches = []
    if sub is not None:
        seeded = _Search(rbs, k, paid)
        seeded.walks = [_seed(rb, cyc) for rb, cyc in zip(rbs, sub.suffix, strict=True)]
        seeded.lens = [_walk_len(rb.D, w) for rb, w in zip(rbs, seeded.walks, strict=True)]
        seeded.insert_conjuncts(full & ~seeded.served())
        searches.append(seeded)
    plain = _Search(rbs, k, paid)
    plain.insert_conjuncts(full)
    searches.append(plain)
    left = max(0.0, end - time.monotonic())
    for n, search in enumerate(searches):  # share the time left
        search.improve(time.monotonic() + left / len(searches) if n + 1 < len(searches)
                       else end)
    search = min(searches, key=lambda x: x.score(x.lens))
    search, bound, status, by_solver = _with_cpsat(rbs, k, paid, search, bound, end, seed)
    walks: list[list[int]] = []
    entries: list[int] = []
    for rb, w in zip(rbs, search.walks, strict=True):
        walk, e = enter(rb, w)
        walks.append(walk)
        entries.append(e)
    L = max(1, max(search.lens, default=0))
    sol = assemble(rbs, walks, entries, zero, "stay-free" if zero else "stay-paid", L,
                   proven=False)
    return BoundedSolution(prefix=sol.prefix, suffix=sol.suffix, suffix_lower_bound=bound,
                           bound_conjuncts=Q, case=sol.case, solver=status,
                           bound_by="cp-sat" if by_solver else "subset")
