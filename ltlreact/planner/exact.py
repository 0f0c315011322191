"""The reference engine: full on-the-fly product exploration and Dijkstra.

Simple and obviously correct, for small instances and for checking the fast
engine. Steps (docs/planning.md states the objective precisely):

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
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field

from ltlreact.errors import LtlreactError, NoPlan, PlannerLimit
from ltlreact.logic.buchi import Buchi
from ltlreact.planner.cache import PlannerCache
from ltlreact.planner.model import (
    DEFAULT_LIMITS,
    DEFAULT_OBJECTIVE,
    Limits,
    Objective,
    Plan,
    PlanStats,
)
from ltlreact.planner.product import Product, State, explain_no_plan
from ltlreact.ts import RobotTS

__all__ = ["ProductGraph", "explore", "components", "nonempty", "solve"]

ENGINE = "exact"

Edge = tuple[int, int, bool]  # (target index, cost, accepting)


class _Timeout(Exception):
    """Internal: the deadline passed."""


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


def _check_time(deadline: float | None) -> None:
    if deadline is not None and time.monotonic() > deadline:
        raise _Timeout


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
            _check_time(deadline)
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


def components(succ: Sequence[Sequence[Edge]]) -> list[int]:
    """Return the strongly connected component id of every node (iterative Tarjan)."""
    n = len(succ)
    index = [-1] * n
    low = [0] * n
    comp = [-1] * n
    on = bytearray(n)
    stack: list[int] = []
    counter = 0
    ncomp = 0
    for root in range(n):
        if index[root] != -1:
            continue
        work = [(root, 0)]
        index[root] = low[root] = counter
        counter += 1
        stack.append(root)
        on[root] = 1
        while work:
            u, i = work[-1]
            es = succ[u]
            if i < len(es):
                work[-1] = (u, i + 1)
                v = es[i][0]
                if index[v] == -1:
                    index[v] = low[v] = counter
                    counter += 1
                    stack.append(v)
                    on[v] = 1
                    work.append((v, 0))
                elif on[v]:
                    low[u] = min(low[u], index[v])
                continue
            work.pop()
            if work:
                p = work[-1][0]
                low[p] = min(low[p], low[u])
            if low[u] == index[u]:
                while True:
                    w = stack.pop()
                    on[w] = 0
                    comp[w] = ncomp
                    if w == u:
                        break
                ncomp += 1
    return comp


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
                    _check_time(deadline)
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
    except _Timeout:
        raise PlannerLimit("the emptiness check ran past the time limit",
                           hint="raise --time-limit") from None
    return False


def _dijkstra(adj: Sequence[Sequence[Edge]], sources: Sequence[tuple[int, int]],
              bound: float, allowed: object, deadline: float | None,
              ) -> tuple[dict[int, int], dict[int, int]]:
    """Return distances and parents of nodes within ``bound``, restricted to ``allowed``.

    ``allowed`` supports ``in`` (a set) or is a ``(comp list, comp id)`` pair.
    """
    if isinstance(allowed, tuple):
        comp, cid = allowed

        def ok(x: int) -> bool:
            return bool(comp[x] == cid)
    else:
        members = allowed

        def ok(x: int) -> bool:
            return x in members  # type: ignore[operator]
    dist: dict[int, int] = {}
    parent: dict[int, int] = {}
    heap: list[tuple[int, int]] = []
    for s, d in sources:
        if d <= bound and d < dist.get(s, d + 1):
            dist[s] = d
            parent[s] = -1
            heap.append((d, s))
    heapq.heapify(heap)
    done: set[int] = set()
    pops = 0
    while heap:
        d, u = heapq.heappop(heap)
        if u in done:
            continue
        done.add(u)
        pops += 1
        if pops & 1023 == 0:
            _check_time(deadline)
        for v, c, _ in adj[u]:
            nd = d + c
            if nd <= bound and nd < dist.get(v, nd + 1) and ok(v):
                dist[v] = nd
                parent[v] = u
                heapq.heappush(heap, (nd, v))
    return dist, parent


def _chain(parent: Mapping[int, int] | Sequence[int], v: int) -> list[int]:
    out = [v]
    while parent[out[-1]] != -1:
        out.append(parent[out[-1]])
    return out


def solve(robots: Sequence[RobotTS], buchi: Buchi, *, objective: Objective = DEFAULT_OBJECTIVE,
          limits: Limits = DEFAULT_LIMITS, cache: PlannerCache | None = None,
          deadline: float | None = None) -> Plan:
    """Return an optimal lasso of ``robots`` for ``buchi`` (all robots in the product).

    Raise :class:`NoPlan` when the product has no accepting lasso and
    :class:`PlannerLimit` when a bound stops the search (its ``best`` is the
    best plan found, with its gap, or None).
    """
    t0 = time.monotonic()
    if deadline is None and limits.time_limit_s is not None:
        deadline = t0 + limits.time_limit_s
    product = Product(robots, buchi)
    try:
        g = explore(product, limits=limits, deadline=deadline)
    except _Timeout:
        raise PlannerLimit("the product exploration ran past the time limit; no plan yet",
                           hint="raise --time-limit, or use the fast engine") from None
    comp = components(g.succ)
    acc_in = _accepting_in(g, comp)
    if not acc_in:
        raise NoPlan("no accepting lasso exists: " + explain_no_plan(robots, buchi))
    pred = g.preds()
    order = sorted(acc_in, key=lambda b: (g.d0[b], b))
    wmin = {b: min(w for _, w in acc_in[b]) for b in order}
    best: tuple[tuple[float, float], int, int, int] | None = None  # key, cost_suffix, v, b
    best_paths: tuple[dict[int, int], dict[int, int]] | None = None
    runs = 0
    done_b = 0
    beta = objective.beta

    def bound() -> float:
        if best is None:
            return math.inf
        return best[0][0] if objective.kind != "weighted" else best[0][0] / beta

    try:
        for b in order:
            if wmin[b] > bound():
                done_b += 1
                continue
            fwd, fpar = _dijkstra(g.succ, [(b, 0)], bound(), (comp, comp[b]), deadline)
            sources = [(a, w) for a, w in acc_in[b] if a in fwd]
            bwd, bpar = _dijkstra(pred, sources, bound(), fwd, deadline)
            runs += 2
            improved = False
            for v, hv in bwd.items():
                cs = fwd[v] + hv
                key = objective.key(g.d0[v], cs)
                if best is None or (key, v) < (best[0], best[2]):
                    best = (key, cs, v, b)
                    improved = True
            if improved:
                best_paths = (fpar, bpar)
            done_b += 1
            if best is not None and best[0] == (0.0, 0.0):
                break
    except _Timeout:
        if best is None or best_paths is None:
            raise PlannerLimit("the cycle search ran past the time limit; no plan yet",
                               hint="raise --time-limit, or use the fast engine") from None
        rest = [wmin[b] for b in order[done_b:]]
        lb_rest = (min(rest) * (beta if objective.kind == "weighted" else 1.0)
                   if rest else math.inf)
        lower = min(best[0][0], lb_rest)
        plan = _make_plan(product, g, best, best_paths, objective, optimal=False,
                          gap=best[0][0] - lower, t0=t0, runs=runs, lower=lower)
        raise PlannerLimit(
            f"the cycle search ran past the time limit after {done_b} of {len(order)} "
            f"accepting targets; best plan so far has value {best[0][0]:g} "
            f"(gap {best[0][0] - lower:g})", best=plan,
            hint="raise --time-limit, or use the fast engine") from None
    if best is None or best_paths is None:  # unreachable: acc_in is not empty
        raise LtlreactError("internal error: an accepting edge yielded no cycle")
    return _make_plan(product, g, best, best_paths, objective, optimal=True, gap=0.0,
                      t0=t0, runs=runs, lower=best[0][0])


def _make_plan(product: Product, g: ProductGraph,
               best: tuple[tuple[float, float], int, int, int],
               paths: tuple[dict[int, int], dict[int, int]], objective: Objective, *,
               optimal: bool, gap: float, t0: float, runs: int, lower: float) -> Plan:
    _, cost_suffix, v, b = best
    fpar, bpar = paths
    pre = list(reversed(_chain(g.parent0, v)))[:-1]          # init .. (before v)
    to_a = _chain(bpar, v)                                    # v .. a
    from_b = list(reversed(_chain(fpar, v)))                  # b .. v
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
