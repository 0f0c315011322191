"""The product method: full on-the-fly product exploration and Dijkstra.

The ``exact`` engine, and the ``fast`` engine's last resort. Simple and
obviously correct, for small instances and for checking the other methods.
Why one module of over 600 lines: the search and the proofs of its claims
(rounds, prefix bound, routes over the automata of ``planner.rounds``) share
the explored product, and the reference is easiest to audit read in one piece.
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
import itertools
import math
import time
from collections.abc import Callable, Container, Iterator, Sequence
from dataclasses import dataclass, field

from ltlreact.errors import LtlreactError, NoPlan, PlannerLimit
from ltlreact.logic.buchi import Buchi
from ltlreact.planner.cache import PlannerCache
from ltlreact.planner.graphs import SearchTimeout, chain, check_time, components, dijkstra
from ltlreact.planner.methods.product.product import Joint, Product, State, explain_no_plan
from ltlreact.planner.model import (
    DEFAULT_LIMITS,
    DEFAULT_OBJECTIVE,
    Limits,
    Objective,
    Plan,
    PlanStats,
)
from ltlreact.planner.rounds import ROUTES, Automata, choose_automata, primitive_period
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


class JointDistances:
    """Cheapest joint paths from the start: Dijkstra over the joint system, settled lazily.

    The joint system has no automaton, so every prefix is counted, not only
    those the automaton reads (for prefix-independent formulas any prefix
    into a valid cycle is a valid prefix).
    """

    def __init__(self, product: Product, max_states: int, deadline: float | None) -> None:
        self.product, self.max_states, self.deadline = product, max_states, deadline
        self.dist: dict[Joint, int] = {product.start: 0}
        self.parent: dict[Joint, Joint | None] = {product.start: None}
        self.order: list[Joint] = []          # settled, by distance
        self._done: set[Joint] = set()
        self._tie = itertools.count(1)
        self._heap: list[tuple[int, int, Joint]] = [(0, 0, product.start)]

    def _settle_next(self) -> Joint | None:
        while self._heap:
            d, _, u = heapq.heappop(self._heap)
            if u in self._done or d > self.dist[u]:
                continue
            self._done.add(u)
            self.order.append(u)
            if len(self.order) & 1023 == 0:
                check_time(self.deadline)
            for v, c, _ in self.product.joint_successors(u):
                nd = d + c
                if nd < self.dist.get(v, nd + 1):
                    if v not in self.dist and len(self.dist) >= self.max_states:
                        raise PlannerLimit(f"the joint system has more than {self.max_states} "
                                           "states", hint="raise --max-states")
                    self.dist[v] = nd
                    self.parent[v] = u
                    heapq.heappush(self._heap, (nd, next(self._tie), v))
            return u
        return None

    def nearest(self, targets: Container[Joint]) -> Joint | None:
        """Return the target nearest to the start (None if none is reachable)."""
        for u in self.order:
            if u in targets:
                return u
        while True:
            nxt = self._settle_next()
            if nxt is None or nxt in targets:
                return nxt

    def full(self) -> dict[Joint, int]:
        """Return the distance of every reachable joint state."""
        while self._settle_next() is not None:
            pass
        return self.dist

    def path(self, target: Joint) -> list[Joint]:
        """Return the joint states start .. ``target`` (``target`` settled)."""
        out = [target]
        while (p := self.parent[out[-1]]) is not None:
            out.append(p)
        return out[::-1]


def _accepting_joints(g: ProductGraph, comp: list[int],
                      acc_in: dict[int, list[tuple[int, int]]]) -> set[Joint]:
    """Return the joint states of the product states in SCCs that hold an accepting edge."""
    good = {comp[b] for b in acc_in}
    return {g.states[v][0] for v in range(len(g.states)) if comp[v] in good}


@dataclass
class _Found:
    """One automaton's searched product."""

    product: Product
    g: ProductGraph
    comp: list[int]
    acc_in: dict[int, list[tuple[int, int]]]
    search: _CycleSearch


def solve(robots: Sequence[RobotTS], buchi: Buchi, *, objective: Objective = DEFAULT_OBJECTIVE,
          limits: Limits = DEFAULT_LIMITS, cache: PlannerCache | None = None,
          deadline: float | None = None, routes: Sequence[str] = ROUTES) -> Plan:
    """Return a lasso of ``robots`` for ``buchi.formula``, optimal over lassos when proven.

    The automata searched are :func:`~ltlreact.planner.rounds.automata_for`'s
    (``routes`` restricts them, for tests); docs/planning.md, "Objective",
    says what is minimised and when ``optimal`` is claimed. Raise
    :class:`NoPlan` when the product has no accepting lasso and
    :class:`PlannerLimit` when a bound stops the search (its ``best`` is the
    best plan found, with its gap, or None).
    """
    t0 = time.monotonic()
    if deadline is None and limits.time_limit_s is not None:
        deadline = t0 + limits.time_limit_s
    cache = PlannerCache() if cache is None else cache
    choice: Automata = choose_automata(robots, buchi, cache,
                                       timeout=limits.translate_timeout_s, routes=routes)
    lexi = objective.kind != "weighted"
    joint: JointDistances | None = None
    found: list[_Found] = []
    try:
        for aut in choice.automata:
            product = Product(robots, aut)
            if joint is None:
                joint = JointDistances(product, limits.max_states, deadline)
            try:
                g = explore(product, limits=limits, deadline=deadline)
            except SearchTimeout:
                raise PlannerLimit("the product exploration ran past the time limit; no plan yet",
                                   hint="raise --time-limit, or use the fast engine") from None
            comp = components(g.succ)
            acc_in = _accepting_in(g, comp)
            if not acc_in:
                continue
            search = _CycleSearch(g, comp, acc_in, objective, deadline,
                                  *_prefix_keys(g, joint, lexi, choice.prefix_independent))
            try:
                search.run()
            except SearchTimeout:
                raise _limit_with_best(product, g, search, objective, t0, choice,
                                       len(choice.automata)) from None
            found.append(_Found(product, g, comp, acc_in, search))
    except SearchTimeout:
        raise PlannerLimit("the joint shortest paths ran past the time limit; no plan yet",
                           hint="raise --time-limit, or use the fast engine") from None
    if not found or joint is None:
        raise NoPlan("no accepting lasso exists: " + explain_no_plan(robots, buchi))
    try:
        return _finish(found, choice, objective, joint, t0)
    except SearchTimeout:
        raise PlannerLimit("the joint shortest paths ran past the time limit",
                           hint="raise --time-limit, or use the fast engine") from None


def _prefix_keys(g: ProductGraph, joint: JointDistances, lexi: bool, pi: bool,
                 ) -> tuple[Callable[[int], float], Callable[[int], float] | None, bool]:
    """Return the prefix cost the search ranks by, the one its lower bound uses, and ``collect``.

    Suffix-then-prefix: prefix-independent formulas rank cycles alone and
    collect the joint states of the cheapest ones (the prefix is then the
    cheapest joint path to any of them); others rank by the product prefix.
    Weighted: by the joint distance (prefix-independent) or the product
    prefix, the lower bound by the joint distance.
    """
    if lexi:
        return ((lambda v: 0.0) if pi and JOINT_PREFIX else g.d0.__getitem__), None, True
    dj = joint.full()
    by_joint: Callable[[int], float] = lambda v: float(dj[g.states[v][0]])  # noqa: E731
    return (by_joint if pi else g.d0.__getitem__), by_joint, False


_Best = tuple[tuple[float, float], int, int, int]  # key, cost_suffix, v, b


class _CycleSearch:
    """Step 3 of the module docstring: the best lasso over every accepting target ``b``."""

    def __init__(self, g: ProductGraph, comp: list[int],
                 acc_in: dict[int, list[tuple[int, int]]], objective: Objective,
                 deadline: float | None, pre: Callable[[int], float],
                 lb_pre: Callable[[int], float] | None, collect: bool) -> None:
        self.g, self.comp, self.acc_in = g, comp, acc_in
        self.objective, self.deadline = objective, deadline
        self.pre, self.lb_pre, self.collect = pre, lb_pre, collect
        self.pred = g.preds()
        self.order = sorted(acc_in, key=lambda b: (g.d0[b], b))
        self.wmin = {b: min(w for _, w in acc_in[b]) for b in self.order}
        self.best: _Best | None = None
        self.best_paths: tuple[dict[int, int], dict[int, int]] | None = None
        self.runs = 0
        self.done_b = 0
        #: the least cycle cost seen, and the joint states of cycles of that cost -> (v, b)
        self.cs_min = math.inf
        self.star: dict[Joint, tuple[int, int]] = {}
        #: the least weighted value with ``lb_pre`` as the prefix
        self.lb_value = math.inf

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
            if not self.collect and self.best is not None and self.best[0] == (0.0, 0.0):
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
            key = self.objective.key(self.pre(v), cs)
            if self.best is None or (key, v) < (self.best[0], self.best[2]):
                self.best = (key, cs, v, b)
                improved = True
            if cs < self.cs_min:
                self.cs_min = cs
                self.star = {}
            if self.collect and cs == self.cs_min:
                self.star.setdefault(g.states[v][0], (v, b))
            if self.lb_pre is not None:
                self.lb_value = min(self.lb_value, self.objective.value(self.lb_pre(v), cs))
        if improved:
            self.best_paths = (fpar, bpar)

    def paths(self, b: int, bound: float) -> tuple[dict[int, int], dict[int, int]]:
        """Return the forward and backward trees of target ``b`` (to rebuild its cycles)."""
        g, comp, cb = self.g, self.comp, self.comp[b]
        fwd, fpar = dijkstra(g.succ, [(b, 0)], bound, lambda x: bool(comp[x] == cb),
                             self.deadline)
        sources = [(a, w) for a, w in self.acc_in[b] if a in fwd]
        _, bpar = dijkstra(self.pred, sources, bound, fwd.__contains__, self.deadline)
        return fpar, bpar

    def lower_bound(self) -> float:
        """Return a proven lower bound on the least product cycle value (targets not searched)."""
        if self.best is None:
            return math.inf
        rest = [self.wmin[b] for b in self.order[self.done_b:]]
        scale = self.objective.beta if self.objective.kind == "weighted" else 1.0
        return min(self.best[0][0], min(rest) * scale if rest else math.inf)


def _cycle(product: Product, g: ProductGraph, v: int, b: int,
           paths: tuple[dict[int, int], dict[int, int]]) -> list[Joint]:
    """Return the joint states of the cycle ``v -> .. -> a -> b -> .. -> v`` (from ``v``)."""
    fpar, bpar = paths
    to_a = chain(bpar, v)                                    # v .. a
    from_b = list(reversed(chain(fpar, v)))                  # b .. v
    if from_b[0] != b:
        raise LtlreactError("internal error: the cycle does not pass its accepting edge")
    return [g.states[i][0] for i in (to_a + from_b)[:-1]]   # v .. a b .. (before v)


def _cycle_cost(product: Product, cyc: Sequence[Joint]) -> int:
    return sum(product.step_cost(a, b) for a, b in zip(cyc, list(cyc[1:]) + [cyc[0]],
                                                        strict=True))


#: Test switches (mutation tests set them to reintroduce the faults of issue 20).
#: ``REDUCE_ROUNDS``: cut a cycle walk ``C^k`` to ``C``; ``JOINT_PREFIX``: enter the cycle by
#: the cheapest joint path (prefix-independent formulas), not the cheapest product path.
#: ``FALLBACK_CLAIMS``: treat a search without a one-round proof as if it had one.
REDUCE_ROUNDS = True
JOINT_PREFIX = True
FALLBACK_CLAIMS = False


def _lasso(f: _Found, v: int, b: int, paths: tuple[dict[int, int], dict[int, int]],
           joint: JointDistances, pi: bool) -> tuple[list[Joint], list[Joint], int, int]:
    """Return ``(prefix, cycle, cost_prefix, cost_suffix)`` of the lasso into ``v``'s cycle."""
    product, g = f.product, f.g
    cyc = _cycle(product, g, v, b, paths)
    if REDUCE_ROUNDS:          # the walk is C^k: C^omega is the same word
        cyc = cyc[:primitive_period(cyc)]
    if pi and JOINT_PREFIX:    # any prefix will do: the cheapest joint path to any cycle state
        s = joint.nearest(set(cyc))
        if s is None:  # unreachable: v's joint state is reachable
            raise LtlreactError("internal error: the cycle is not reachable")
        i = cyc.index(s)
        cyc = cyc[i:] + cyc[:i]
        pre = joint.path(s)[:-1]
        cost_prefix = joint.dist[s]
    else:
        pre = [g.states[i][0] for i in reversed(chain(g.parent0, v))][:-1]
        cost_prefix = int(g.d0[v])
        # roll the prefix's tail into the cycle while it repeats the cycle's last state:
        # the word and the suffix cost stay the same, the prefix gets cheaper
        while pre and pre[-1] == cyc[-1]:
            cost_prefix -= product.step_cost(pre[-1], cyc[0])
            cyc = [cyc[-1]] + cyc[:-1]
            pre.pop()
    return pre, cyc, cost_prefix, _cycle_cost(product, cyc)


def _finish(found: list[_Found], choice: Automata, objective: Objective,
            joint: JointDistances, t0: float) -> Plan:
    """Return the plan of the searched products, with what is proven of it."""
    pi, lexi, rounds = choice.prefix_independent, objective.kind != "weighted", choice.rounds
    cs_min = min(f.search.cs_min for f in found)
    pick: tuple[_Found, int, int]
    star: dict[Joint, tuple[_Found, int, int]] = {}
    for f in found:
        if f.search.cs_min == cs_min:
            for js, (v, b) in f.search.star.items():
                star.setdefault(js, (f, v, b))
    if lexi and pi and JOINT_PREFIX:
        near = joint.nearest(star)
        if near is None:  # unreachable: every product state's joint state is reachable
            raise LtlreactError("internal error: no cheapest cycle is reachable")
        pick = star[near]
    else:
        f = min(found, key=lambda x: x.search.best[0] if x.search.best else (math.inf,))
        if f.search.best is None:
            raise LtlreactError("internal error: an accepting edge yielded no cycle")
        pick = (f, f.search.best[2], f.search.best[3])
    f, v, b = pick
    cs_v = _cs_of(f, v, b)
    pre, cyc, cost_prefix, cost_suffix = _lasso(f, v, b, f.search.paths(b, cs_v), joint, pi)
    one = choice.one_round or FALLBACK_CLAIMS
    suffix_lb = float(cs_min) if one else float(math.ceil(cs_min / rounds))
    if lexi:
        if one and pi:   # the cheapest entry into any cheapest cycle
            prefix_lb = float(cost_prefix)
        elif one:
            near = joint.nearest(star)
            prefix_lb = float(joint.dist[near]) if near is not None else 0.0
        else:
            prefix_lb = _acc_prefix_lb(found, joint)
        suffix_ok = cost_suffix <= suffix_lb
        prefix_ok = suffix_ok and cost_prefix <= prefix_lb
        value_lb = cost_suffix if suffix_ok else suffix_lb
    else:
        beta = objective.beta
        if choice.one_round:
            value_lb = min(f.search.lb_value for f in found)
        else:
            value_lb = _acc_prefix_lb(found, joint) + beta * math.ceil(cs_min / rounds)
        prefix_lb = 0.0
        value = objective.value(cost_prefix, cost_suffix)
        suffix_ok = prefix_ok = value <= value_lb
        value_lb = min(value_lb, value)
    value = objective.value(cost_prefix, cost_suffix)
    return _make_plan(f.product, [r.name for r in f.product.robots], pre, cyc, cost_prefix,
                      cost_suffix, objective, optimal=suffix_ok and prefix_ok,
                      gap=max(0.0, value - value_lb), t0=t0,
                      runs=sum(x.search.runs for x in found),
                      graphs=[x.g for x in found],
                      extra={"lower_bound": float(value_lb),
                             "suffix_lower_bound": float(cost_suffix if suffix_ok
                                                         else suffix_lb),
                             "prefix_lower_bound": float(cost_prefix if prefix_ok
                                                         else prefix_lb),
                             "prefix_optimal": int(prefix_ok), "automaton": choice.route,
                             "rounds_bound": rounds})


def _cs_of(f: _Found, v: int, b: int) -> int:
    """Return the least cycle cost through ``v`` and target ``b`` (as the search saw it)."""
    if f.search.best is not None and f.search.best[2] == v and f.search.best[3] == b:
        return f.search.best[1]
    return int(f.search.cs_min)


def _acc_prefix_lb(found: list[_Found], joint: JointDistances) -> float:
    """Return the least joint distance to a state of an accepting SCC (a prefix lower bound).

    Every state of a valid cycle lies on an accepting product cycle (its lift), so
    every lasso's prefix ends at one of these joint states.
    """
    targets: set[Joint] = set()
    for f in found:
        targets |= _accepting_joints(f.g, f.comp, f.acc_in)
    near = joint.nearest(targets)
    return float(joint.dist[near]) if near is not None else 0.0


def _limit_with_best(product: Product, g: ProductGraph, search: _CycleSearch,
                     objective: Objective, t0: float, choice: Automata,
                     searches: int) -> PlannerLimit:
    """Return the PlannerLimit of a timed-out cycle search, with its best plan so far."""
    best, paths = search.best, search.best_paths
    if best is None or paths is None:
        return PlannerLimit("the cycle search ran past the time limit; no plan yet",
                            hint="raise --time-limit, or use the fast engine")
    lower = search.lower_bound() if searches == 1 else 0.0
    if not choice.one_round:
        lower = float(math.ceil(lower / choice.rounds))
    if objective.kind == "weighted":
        lower = 0.0   # the prefix part of the bound is not known here
    _, cs, v, b = best
    cyc = _cycle(product, g, v, b, paths)
    pre = [g.states[i][0] for i in reversed(chain(g.parent0, v))][:-1]
    cost_prefix, cost_suffix = int(g.d0[v]), _cycle_cost(product, cyc)
    value = objective.value(cost_prefix, cost_suffix)
    lower = min(lower, value)
    gap = value - lower
    plan = _make_plan(product, [r.name for r in product.robots], pre, cyc, cost_prefix,
                      cost_suffix, objective, optimal=False, gap=gap, t0=t0, runs=search.runs,
                      graphs=[g], extra={"lower_bound": float(lower), "prefix_lower_bound": 0.0,
                                         "automaton": choice.route,
                                         "rounds_bound": choice.rounds})
    return PlannerLimit(
        f"the cycle search ran past the time limit after {search.done_b} of "
        f"{len(search.order)} accepting targets; best plan so far has value {value:g} "
        f"(gap {gap:g})", best=plan, hint="raise --time-limit, or use the fast engine")


def _make_plan(product: Product, names: list[str], jpre: list[Joint], jcyc: list[Joint],
               cost_prefix: int, cost_suffix: int, objective: Objective, *, optimal: bool,
               gap: float, t0: float, runs: int, graphs: list[ProductGraph],
               extra: dict[str, float | int | str]) -> Plan:
    prefix = {r: [j[k] for j in jpre] for k, r in enumerate(names)}
    suffix = {r: [j[k] for j in jcyc] for k, r in enumerate(names)}
    stats = dict(PlanStats(product_states=sum(len(g.states) for g in graphs),
                           product_edges=sum(g.edges for g in graphs),
                           buchi_states=product.buchi.num_states,
                           buchi_edges=product.buchi.num_edges,
                           buchi_edges_pruned=product.pruned_edges, dijkstra_runs=runs + 1,
                           search_s=time.monotonic() - t0).as_mapping())
    stats.update(extra)
    return Plan.build(robots=names, prefix=prefix, suffix=suffix, cost_prefix=cost_prefix,
                      cost_suffix=int(cost_suffix), objective=objective.kind, engine=ENGINE,
                      optimal=optimal, gap=gap, time_s=time.monotonic() - t0, stats=stats,
                      beta=objective.beta)
