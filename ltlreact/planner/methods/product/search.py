"""The product method: full on-the-fly product exploration and Dijkstra.

The ``exact`` engine, and the ``fast`` engine's last resort. Simple and
obviously correct, for small instances and for checking the other methods.
Steps (docs/planning.md states the objective precisely):

1. Explore every reachable product state by Dijkstra from the initial states
   (this gives ``d0(v)``, the cheapest prefix cost to each state ``v``), up to
   ``Limits.max_states``.
2. Split the explored graph into strongly connected components (Tarjan);
   an accepting cycle lies in one component and uses an accepting edge
   ``a -> b`` of weight ``w`` inside it.
3. For every such target ``b``: forward Dijkstra from ``b`` (``d_b``) and
   backward Dijkstra to the accepting predecessors ``a`` of ``b``, started at
   ``w(a, b)`` (``h_b``), both bounded by the incumbent. For a state ``v``,
   ``d_b(v) + h_b(v)`` is the cheapest closed walk ``v -> a -> b -> v``, so
   every lasso ``init -> v`` then that cycle is a candidate with prefix cost
   ``d0(v)`` and suffix cost ``d_b(v) + h_b(v)``. Every accepting lasso has
   this form for some accepting edge of its cycle, so the best candidate over
   all ``b`` and ``v`` is optimal for the objective.

The search stops at ``Limits.time_limit_s`` with
:class:`~ltlreact.errors.PlannerLimit` carrying the best plan so far and its gap.
"""

from __future__ import annotations

import heapq
import math
import time
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field

from ltlreact.errors import LtlreactError, NoPlan, PlannerLimit
from ltlreact.logic.buchi import Buchi
from ltlreact.planner.cache import PlannerCache
from ltlreact.planner.graphs import SearchTimeout, chain, check_time, components, dijkstra
from ltlreact.planner.methods.product.product import Product, State, explain_no_plan
from ltlreact.planner.model import (
    DEFAULT_LIMITS,
    DEFAULT_OBJECTIVE,
    Limits,
    Objective,
    Plan,
    PlanStats,
)
from ltlreact.ts import RobotTS

__all__ = ["ProductGraph", "explore", "nonempty", "solve"]

ENGINE = "exact"

Edge = tuple[int, int, bool]  # (target index, cost, accepting)


@dataclass
class ProductGraph:
    """The explored reachable product: states by index, edges, prefix distances."""

    states: list[State] = field(default_factory=list)
    index: dict[State, int] = field(default_factory=dict)
    succ: list[list[Edge]] = field(default_factory=list)
    d0: list[float] = field(default_factory=list)
    parent0: list[int] = field(default_factory=list)
    edges: int = 0

    def preds(self) -> list[list[Edge]]:
        """Return the reversed edge lists."""
        pred: list[list[Edge]] = [[] for _ in self.states]
        for u, es in enumerate(self.succ):
            for v, c, acc in es:
                pred[v].append((u, c, acc))
        return pred


def explore(product: Product, *, limits: Limits = DEFAULT_LIMITS,
            deadline: float | None = None) -> ProductGraph:
    """Return the reachable product, explored by Dijkstra from its initial states.

    Raise :class:`PlannerLimit` past ``limits.max_states`` states, and the
    internal timeout past ``deadline`` (a :func:`time.monotonic` value).
    """
    g = ProductGraph()
    heap: list[tuple[float, int]] = []

    def add(s: State, d: float, parent: int) -> int:
        i = len(g.states)
        if i >= limits.max_states:
            raise PlannerLimit(
                f"the product has more than {limits.max_states} states",
                hint="raise --max-states, or use the fast engine")
        g.index[s] = i
        g.states.append(s)
        g.succ.append([])
        g.d0.append(d)
        g.parent0.append(parent)
        return i

    for s in product.initial_states():
        if s not in g.index:
            heapq.heappush(heap, (0, add(s, 0, -1)))
    done = bytearray()
    pops = 0
    while heap:
        d, u = heapq.heappop(heap)
        if u < len(done) and done[u]:
            continue
        if d > g.d0[u]:
            continue
        if len(done) < len(g.states):
            done.extend(bytes(len(g.states) - len(done)))
        done[u] = 1
        pops += 1
        if pops & 1023 == 0:
            check_time(deadline)
        merged: dict[tuple[int, int], bool] = {}
        for s2, c, acc in product.successors(g.states[u]):
            v = g.index.get(s2)
            if v is None:
                v = add(s2, d + c, u)
                heapq.heappush(heap, (d + c, v))
            elif d + c < g.d0[v]:
                g.d0[v] = d + c
                g.parent0[v] = u
                heapq.heappush(heap, (d + c, v))
            merged[(v, c)] = merged.get((v, c), False) or acc
        g.succ[u] = [(v, c, acc) for (v, c), acc in merged.items()]
        g.edges += len(merged)
    return g


def _accepting_in(g: ProductGraph, comp: list[int]) -> dict[int, list[tuple[int, int]]]:
    """Return ``b -> [(a, w)]`` for accepting edges ``a -> b`` inside one component."""
    acc_in: dict[int, list[tuple[int, int]]] = {}
    for a, es in enumerate(g.succ):
        for b, c, acc in es:
            if acc and comp[a] == comp[b]:
                acc_in.setdefault(b, []).append((a, c))
    return acc_in


def nonempty(product: Product, *, limits: Limits = DEFAULT_LIMITS,
             deadline: float | None = None) -> bool:
    """Return whether the product has an accepting lasso.

    On-the-fly emptiness check (Couvreur's SCC-based algorithm, FM 1999, for
    transition-based acceptance): a depth-first search that stops as soon as
    a strongly connected part holding an accepting edge closes, so a
    feasible product is rarely explored in full.
    """
    num: dict[State, int] = {}
    dead: set[State] = set()
    live: list[State] = []
    roots: list[list[int]] = []        # [dfs number, scc accepting, entering edge accepting]
    stack: list[tuple[State, Iterator[tuple[State, int, bool]]]] = []
    pops = 0

    def push(s: State, acc_in: bool) -> None:
        if len(num) >= limits.max_states:
            raise PlannerLimit(f"the product has more than {limits.max_states} states",
                               hint="raise --max-states")
        num[s] = len(num)
        live.append(s)
        roots.append([num[s], 0, int(acc_in)])
        stack.append((s, product.successors(s)))

    try:
        for init in product.initial_states():
            if init in num:
                continue
            push(init, False)
            while stack:
                u, it = stack[-1]
                pops += 1
                if pops & 4095 == 0:
                    check_time(deadline)
                step = next(it, None)
                if step is not None:
                    v, _, acc = step
                    if v in dead:
                        continue
                    if v not in num:
                        push(v, acc)
                        continue
                    merged = int(acc)
                    while roots[-1][0] > num[v]:
                        top = roots.pop()
                        merged |= top[1] | top[2]
                    roots[-1][1] |= merged
                    if roots[-1][1]:
                        return True
                    continue
                stack.pop()
                if roots[-1][0] == num[u]:
                    roots.pop()
                    while True:
                        w = live.pop()
                        dead.add(w)
                        if w == u:
                            break
    except SearchTimeout:
        raise PlannerLimit("the emptiness check ran past the time limit",
                           hint="raise --time-limit") from None
    return False


def solve(robots: Sequence[RobotTS], buchi: Buchi, *, objective: Objective = DEFAULT_OBJECTIVE,
          limits: Limits = DEFAULT_LIMITS, cache: PlannerCache | None = None,
          deadline: float | None = None) -> Plan:
    """Return an optimal lasso of ``robots`` for ``buchi`` (all robots in the product).

    Raise :class:`NoPlan` when the product has no accepting lasso and
    :class:`PlannerLimit` when a bound stops the search (its ``best`` is the
    best plan found, with its gap, or None). ``cache`` is not used: the
    product is built for this call.
    """
    t0 = time.monotonic()
    if deadline is None and limits.time_limit_s is not None:
        deadline = t0 + limits.time_limit_s
    product = Product(robots, buchi)
    try:
        g = explore(product, limits=limits, deadline=deadline)
    except SearchTimeout:
        raise PlannerLimit("the product exploration ran past the time limit; no plan yet",
                           hint="raise --time-limit, or use the fast engine") from None
    comp = components(g.succ)
    acc_in = _accepting_in(g, comp)
    if not acc_in:
        raise NoPlan("no accepting lasso exists: " + explain_no_plan(robots, buchi))
    search = _CycleSearch(g, comp, acc_in, objective, deadline)
    try:
        search.run()
    except SearchTimeout:
        raise _limit_with_best(product, g, search, objective, t0) from None
    if search.best is None or search.best_paths is None:  # unreachable: acc_in is not empty
        raise LtlreactError("internal error: an accepting edge yielded no cycle")
    return _make_plan(product, g, search.best, search.best_paths, objective, optimal=True,
                      gap=0.0, t0=t0, runs=search.runs, lower=search.best[0][0])


_Best = tuple[tuple[float, float], int, int, int]  # key, cost_suffix, v, b


class _CycleSearch:
    """Step 3 of the module docstring: the best lasso over every accepting target ``b``."""

    def __init__(self, g: ProductGraph, comp: list[int],
                 acc_in: dict[int, list[tuple[int, int]]], objective: Objective,
                 deadline: float | None) -> None:
        self.g, self.comp, self.acc_in = g, comp, acc_in
        self.objective, self.deadline = objective, deadline
        self.pred = g.preds()
        self.order = sorted(acc_in, key=lambda b: (g.d0[b], b))
        self.wmin = {b: min(w for _, w in acc_in[b]) for b in self.order}
        self.best: _Best | None = None
        self.best_paths: tuple[dict[int, int], dict[int, int]] | None = None
        self.runs = 0
        self.done_b = 0

    def bound(self) -> float:
        """Return the incumbent's cycle-cost bound (inf before the first)."""
        if self.best is None:
            return math.inf
        if self.objective.kind != "weighted":
            return self.best[0][0]
        return self.best[0][0] / self.objective.beta

    def run(self) -> None:
        """Search every target in order; raise :class:`SearchTimeout` past the deadline."""
        for b in self.order:
            if self.wmin[b] <= self.bound():
                self._target(b)
            self.done_b += 1
            if self.best is not None and self.best[0] == (0.0, 0.0):
                break

    def _target(self, b: int) -> None:
        g, comp, cb = self.g, self.comp, self.comp[b]
        fwd, fpar = dijkstra(g.succ, [(b, 0)], self.bound(), lambda x: bool(comp[x] == cb),
                             self.deadline)
        sources = [(a, w) for a, w in self.acc_in[b] if a in fwd]
        bwd, bpar = dijkstra(self.pred, sources, self.bound(), fwd.__contains__, self.deadline)
        self.runs += 2
        improved = False
        for v, hv in bwd.items():
            cs = fwd[v] + hv
            key = self.objective.key(g.d0[v], cs)
            if self.best is None or (key, v) < (self.best[0], self.best[2]):
                self.best = (key, cs, v, b)
                improved = True
        if improved:
            self.best_paths = (fpar, bpar)

    def lower_bound(self) -> float:
        """Return a proven lower bound on the optimum from the targets not yet searched."""
        if self.best is None:
            return math.inf
        rest = [self.wmin[b] for b in self.order[self.done_b:]]
        scale = self.objective.beta if self.objective.kind == "weighted" else 1.0
        return min(self.best[0][0], min(rest) * scale if rest else math.inf)


def _limit_with_best(product: Product, g: ProductGraph, search: _CycleSearch,
                     objective: Objective, t0: float) -> PlannerLimit:
    """Return the PlannerLimit of a timed-out cycle search, with its best plan so far."""
    best, paths = search.best, search.best_paths
    if best is None or paths is None:
        return PlannerLimit("the cycle search ran past the time limit; no plan yet",
                            hint="raise --time-limit, or use the fast engine")
    lower = search.lower_bound()
    gap = best[0][0] - lower
    plan = _make_plan(product, g, best, paths, objective, optimal=False, gap=gap, t0=t0,
                      runs=search.runs, lower=lower)
    return PlannerLimit(
        f"the cycle search ran past the time limit after {search.done_b} of "
        f"{len(search.order)} accepting targets; best plan so far has value {best[0][0]:g} "
        f"(gap {gap:g})", best=plan, hint="raise --time-limit, or use the fast engine")


def _make_plan(product: Product, g: ProductGraph, best: _Best,
               paths: tuple[dict[int, int], dict[int, int]], objective: Objective, *,
               optimal: bool, gap: float, t0: float, runs: int, lower: float) -> Plan:
    _, cost_suffix, v, b = best
    fpar, bpar = paths
    pre = list(reversed(chain(g.parent0, v)))[:-1]          # init .. (before v)
    to_a = chain(bpar, v)                                    # v .. a
    from_b = list(reversed(chain(fpar, v)))                  # b .. v
    if from_b[0] != b:
        raise LtlreactError("internal error: the cycle does not pass its accepting edge")
    cycle = (to_a + from_b)[:-1]                              # v .. a b .. (before v)
    names = [r.name for r in product.robots]
    jpre = [g.states[i][0] for i in pre]
    jcyc = [g.states[i][0] for i in cycle]
    cost_prefix = int(g.d0[v])
    # roll the prefix's tail into the cycle while it repeats the cycle's last state:
    # the word and the suffix cost stay the same, the prefix gets cheaper
    while jpre and jpre[-1] == jcyc[-1]:
        cost_prefix -= product.step_cost(jpre[-1], jcyc[0])
        jcyc = [jcyc[-1]] + jcyc[:-1]
        jpre.pop()
    prefix = {r: [j[k] for j in jpre] for k, r in enumerate(names)}
    suffix = {r: [j[k] for j in jcyc] for k, r in enumerate(names)}
    stats = PlanStats(product_states=len(g.states), product_edges=g.edges,
                      buchi_states=product.buchi.num_states,
                      buchi_edges=product.buchi.num_edges,
                      buchi_edges_pruned=product.pruned_edges, dijkstra_runs=runs + 1,
                      search_s=time.monotonic() - t0, lower_bound=float(lower))
    return Plan.build(robots=names, prefix=prefix, suffix=suffix, cost_prefix=cost_prefix,
                      cost_suffix=int(cost_suffix), objective=objective.kind, engine=ENGINE,
                      optimal=optimal, gap=gap, time_s=time.monotonic() - t0, stats=stats,
                      beta=objective.beta)
