"""Exact key-cell abstraction with time-abstracted holds (the fast engine's ``keys`` method).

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

The search (Dijkstra over the abstract product, then the cycle search) runs
in two numba kernels over flat tables of the abstraction (per robot: its
positions and their options grouped by label; per Büchi state and joint
letter: the hold relations, which depend on the hold bound only up to the
relation's pre-period and then periodically). They compute the same graph,
in the same node order, and the same cycle as the plain-Python reference
(``solve_keys(..., compiled=False)``; tests/test_fast_keys_compiled.py
checks that the lassos are identical). The first call in a process imports
numba and loads the compiled kernels from numba's cache (about 0.3 s).
"""

from __future__ import annotations

import heapq
import itertools
import math
import time
from collections import deque
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from ltlreact.errors import NoPlan, PlannerLimit
from ltlreact.logic.buchi import Buchi
from ltlreact.planner.exact import components
from ltlreact.planner.product import Product, explain_no_plan
from ltlreact.ts import Node, RobotTS

__all__ = ["KeySolution", "NotApplicable", "solve_keys"]

Pos = int | tuple[int, int]   # key index, or (to key, hops left)
Rel = dict[int, tuple[bool, int]]   # q' -> (accepting, witness hold length)


class NotApplicable(Exception):
    """Internal: a precondition of the key abstraction does not hold."""


class _Timeout(Exception):
    """Internal: the deadline passed."""


class _Limit(Exception):
    """Internal: more than ``max_states`` abstract states."""


@dataclass(frozen=True)
class KeySolution:
    """Per-robot real paths of the lasso found, and its abstract figures."""

    prefix: tuple[tuple[Node, ...], ...]
    suffix: tuple[tuple[Node, ...], ...]
    abstract_states: int
    abstract_edges: int
    prefix_optimal: bool


class _Robot:
    """Key cells, hops and shortest non-key paths of one robot."""

    def __init__(self, ts: RobotTS, aps: frozenset[str], memo: _ViaMemo | None = None) -> None:
        costs = {c for succ in ts.moves.values() for _, c in succ}
        if ts.stay_cost != 0:
            raise NotApplicable(f"robot {ts.name} pays for stays")
        if len(costs) > 1 or 0 in costs:
            raise NotApplicable(f"robot {ts.name} has non-uniform or zero move costs")
        self.mu = costs.pop() if costs else 1
        self.ts = ts
        reach = {ts.start}
        todo = [ts.start]
        while todo:
            n = todo.pop()
            for v, _ in ts.moves[n]:
                if v not in reach:
                    reach.add(v)
                    todo.append(v)
        cells = [ts.start] + sorted((n for n in reach if n != ts.start and ts.label(n) & aps),
                                    key=repr)
        self.cells: list[Node] = cells
        self.index = {c: i for i, c in enumerate(cells)}
        self.lab = [ts.label(c) & aps for c in cells]
        # an unlabelled start is left for good: it is a plain cell for every path
        self.targets = {c for i, c in enumerate(cells) if i or self.lab[0]}
        # robots on the same map with the same key cells share their searches
        memo = [] if memo is None else memo
        targets = frozenset(self.targets)
        for moves, tg, found in memo:
            if tg == targets and (moves is ts.moves or moves == ts.moves):
                self._found = found
                break
        else:
            self._found = {}
            memo.append((ts.moves, targets, self._found))
        self.hops: list[list[int]] = []
        self.via: list[list[tuple[int, int]]] = []
        self.paths: dict[tuple[int, int], list[Node]] = {}
        for k, c in enumerate(cells):
            hops = sorted({self.index[v] for v, _ in ts.moves[c] if v in self.targets})
            self.hops.append(hops)
            self.via.append(self._via(k, c))
        n = len(cells)
        inf = math.inf
        far = [[0.0 if a == b else inf for b in range(n)] for a in range(n)]
        for a in range(n):
            for b in self.hops[a]:
                far[a][b] = min(far[a][b], self.mu)
            for b, h in self.via[a]:
                far[a][b] = min(far[a][b], self.mu * h)
        for m in range(n):
            fm = far[m]
            for a in range(n):
                fam = far[a][m]
                if fam == inf:
                    continue
                fa = far[a]
                for b in range(n):
                    if fam + fm[b] < fa[b]:
                        fa[b] = fam + fm[b]
        #: ``far[k][k2]``: least cost from key ``k`` to key ``k2`` (a consistent A* bound).
        self.far = far

    def _via(self, k: int, c: Node) -> list[tuple[int, int]]:
        """Return ``(k', h)`` for shortest paths ``k -> k'`` through >= 1 non-key cell."""
        got = self._found.get(c)
        if got is None:
            got = self._found[c] = self._search(c)
        out: list[tuple[int, int]] = []
        for v, h, path in got:
            kv = self.index[v]
            out.append((kv, h))
            self.paths[(k, kv)] = path
        return out

    def _search(self, c: Node) -> list[tuple[Node, int, list[Node]]]:
        """Return ``(cell, hops, path)`` of the nearest targets via >= 1 non-target cell."""
        par: dict[Node, Node] = {}
        q: deque[tuple[Node, int]] = deque()
        for v, _ in self.ts.moves[c]:
            if v not in self.targets and v not in par:
                par[v] = c
                q.append((v, 1))
        out: list[tuple[Node, int, list[Node]]] = []
        found: set[Node] = set()
        while q:
            u, d = q.popleft()
            for v, _ in self.ts.moves[u]:
                if v in self.targets:
                    if v not in found:
                        found.add(v)
                        path = [v, u]
                        while path[-1] != c:
                            path.append(par[path[-1]])
                        out.append((v, d + 1, path[::-1]))
                elif v not in par:
                    par[v] = u
                    q.append((v, d + 1))
        return out

    def cell(self, p: Pos, origin: int) -> Node:
        """Return the real cell of ``p`` (a traveller on the path from key ``origin``)."""
        if isinstance(p, int):
            return self.cells[p]
        k2, r = p
        path = self.paths[(origin, k2)]
        return path[len(path) - 1 - r]

    def options(self, p: Pos) -> list[tuple[Pos, int, frozenset[str], bool]]:
        """Return ``(position, cost, label, changed)`` of the next step from ``p``."""
        empty: frozenset[str] = frozenset()
        if isinstance(p, int):
            out: list[tuple[Pos, int, frozenset[str], bool]] = [(p, 0, self.lab[p], False)]
            out += [(k2, self.mu, self.lab[k2], True) for k2 in self.hops[p]]
            out += [((k2, h - 1), self.mu * h, empty, True) for k2, h in self.via[p]]
            return out
        k2, r = p
        if r == 1:
            return [(k2, 0, self.lab[k2], True), (p, 0, empty, False)]
        return [((k2, r - 1), 0, empty, False)]


#: per map and key-cell set: cell -> its :meth:`_Robot._search`
_Found = dict[Node, list[tuple[Node, int, list[Node]]]]
_ViaMemo = list[tuple[Mapping[Node, Any], frozenset[Node], _Found]]


class _Holds:
    """Relations of the Büchi automaton over ``sigma^t`` (eventually periodic), memoised."""

    def __init__(self, product: Product) -> None:
        self.product = product
        self._seq: dict[tuple[int, frozenset[str]], tuple[list[frozenset[tuple[int, bool]]],
                                                         int]] = {}
        self._targets: dict[tuple[int, frozenset[str], int],
                            list[tuple[int, bool, int, bool]]] = {}

    def seq(self, q: int, letter: frozenset[str]) -> tuple[list[frozenset[tuple[int, bool]]], int]:
        """Return ``(S, a)``: ``S[t-1]`` is the relation of ``sigma^t``; from ``a`` on, periodic."""
        key = (q, letter)
        got = self._seq.get(key)
        if got is not None:
            return got
        step = self.product.step
        cur = frozenset(step(q, letter))
        seen: dict[frozenset[tuple[int, bool]], int] = {}
        out: list[frozenset[tuple[int, bool]]] = []
        while cur not in seen:
            seen[cur] = len(out)
            out.append(cur)
            nxt: dict[int, bool] = {}
            for q1, a1 in cur:
                for q2, a2 in step(q1, letter):
                    nxt[q2] = nxt.get(q2, False) or a1 or a2
            cur = frozenset(nxt.items())
        got = (out, seen[cur])
        self._seq[key] = got
        return got

    def at(self, q: int, letter: frozenset[str], t: int) -> frozenset[tuple[int, bool]]:
        """Return the relation of ``sigma^t`` from ``q``."""
        s, a = self.seq(q, letter)
        if t <= len(s):
            return s[t - 1]
        per = len(s) - a
        return s[a + (t - 1 - a) % per]

    def plan(self, q: int, letter: frozenset[str], rmax: int) -> list[tuple[int, bool, int, bool]]:
        """Return ``(q', accepting, t, long)`` of holding ``letter`` (travellers: <= rmax hops).

        The hold until every traveller is ready (``long``), and the shorter
        holds whose relation it does not dominate.
        """
        key = (q, letter, rmax)
        got = self._targets.get(key)
        if got is None:
            lng = self.long(q, letter, rmax)
            got = [(q2, acc, t, True) for q2, (acc, t) in lng.items()]
            for t in range(1, rmax):
                for q2, acc in self.at(q, letter, t):
                    dom = lng.get(q2)
                    if dom is None or (acc and not dom[0]):
                        got.append((q2, acc, t, False))
            self._targets[key] = got
        return got

    def long(self, q: int, letter: frozenset[str], j: int) -> Rel:
        """Return ``union_{t >= j} M_t`` from ``q`` with the least witness ``t``."""
        s, a = self.seq(q, letter)
        out: Rel = {}
        last = max(j, len(s)) + (len(s) - a)
        for t in range(j, last + 1):
            for q2, acc in self.at(q, letter, t):
                old = out.get(q2)
                if old is None or (acc and not old[0]):
                    out[q2] = (acc, t)
        return out


def _advance(p: Pos, t: int) -> Pos:
    if isinstance(p, int):
        return p
    k2, r = p
    return (k2, max(1, r - t))


Opt = tuple[Pos, int, int, Pos]  # position, cost, hops left (0: at a key), when ready
Key = tuple[tuple[Pos, ...], int]   # abstract node: positions, Büchi state
Pay = tuple[tuple[Pos, ...], int]   # positions right after the step, hold length
Succ = list[tuple[Key, int, bool, Pay]]


class _Expander:
    """The macro edges out of one abstract node (the reference, in plain Python)."""

    def __init__(self, rbs: Sequence[_Robot], product: Product, holds: _Holds) -> None:
        self.rbs = rbs
        self.product = product
        self.holds = holds
        self._opts: list[dict[Pos, tuple[tuple[frozenset[str], tuple[Opt, ...]], ...]]] = [
            {} for _ in rbs]

    def options(self, i: int, p: Pos) -> tuple[tuple[frozenset[str], tuple[Opt, ...]], ...]:
        """Return robot ``i``'s next-step options from ``p``, grouped by label."""
        got = self._opts[i].get(p)
        if got is None:
            groups: dict[frozenset[str], list[Opt]] = {}
            for o in self.rbs[i].options(p):
                x = o[0]
                groups.setdefault(o[2], []).append(
                    (x, o[1], 0, x) if isinstance(x, int) else (x, o[1], x[1], (x[0], 1)))
            got = self._opts[i][p] = tuple((lab, tuple(os)) for lab, os in groups.items())
        return got

    def succ(self, pos: tuple[Pos, ...], q: int) -> tuple[Succ, list[Key]]:
        """Return the kept macro edges ``(node, cost, accepting, pay)`` out of ``(pos, q)``.

        Per target and acceptance the cheapest (first on ties); a plain edge is
        dropped where an accepting one to the same node costs no more. Also
        return every target in order of first appearance (the discovery order).
        """
        product, holds = self.product, self.holds
        per = [self.options(i, p) for i, p in enumerate(pos)]
        merged: dict[tuple[Key, bool], tuple[int, Pay]] = {}
        for labs in itertools.product(*per):
            letter = frozenset().union(*(g[0] for g in labs))
            if not product.step(q, letter):
                continue
            for combo in itertools.product(*(g[1] for g in labs)):
                new, costs, rs, ready = zip(*combo, strict=True)
                cost = sum(costs)
                rmax = max(rs) or 1
                for q2, acc, t, is_long in holds.plan(q, letter, rmax):
                    cfg = ready if is_long else tuple(_advance(x, t - 1) for x in new)
                    old = merged.get(((cfg, q2), acc))
                    if old is None or cost < old[0]:
                        merged[((cfg, q2), acc)] = (cost, (new, t))
        kept = [(v, c, a, pay) for (v, a), (c, pay) in merged.items()
                if a or (v, True) not in merged or merged[(v, True)][0] > c]
        return kept, list(dict.fromkeys(v for v, _ in merged))


@dataclass
class _Graph:
    """The explored abstract product: nodes in discovery order, edges by source (CSR)."""

    node: Callable[[int], Key]
    d0: list[int]
    par0: list[int]
    init_hold: dict[int, int]
    ptr: npt.NDArray[np.int64]
    dst: npt.NDArray[np.int64]
    cost: npt.NDArray[np.int64]
    acc: npt.NDArray[np.int64]
    #: node -> moves already paid for but still ahead of the travellers
    pending: npt.NDArray[np.int64]
    #: node -> robot -> its key, or the key it travels to
    tgts: npt.NDArray[np.int64]


def _explore_py(ex: _Expander, starts: list[tuple[int, int]], n: int, max_states: int,
                deadline: float | None) -> _Graph:
    """Return the abstract product by Dijkstra from the start (the plain-Python reference)."""
    nodes: list[Key] = []
    index: dict[Key, int] = {}
    out: list[list[tuple[int, int, bool]]] = []
    d0: list[int] = []
    par0: list[int] = []
    heap: list[tuple[int, int]] = []
    init_hold: dict[int, int] = {}

    def add(key: Key, d: int, parent: int) -> int:
        if len(nodes) >= max_states:
            raise _Limit
        i = len(nodes)
        nodes.append(key)
        index[key] = i
        out.append([])
        d0.append(d)
        par0.append(parent)
        return i

    start = tuple(0 for _ in range(n))
    for q2, t in starts:
        i = add((start, q2), 0, -1)
        init_hold[i] = t
        heap.append((0, i))
    done: set[int] = set()
    pops = 0
    while heap:
        d, u = heapq.heappop(heap)
        if u in done or d > d0[u]:
            continue
        done.add(u)
        pops += 1
        if deadline is not None and pops & 255 == 0 and time.monotonic() > deadline:
            raise _Timeout
        es = out[u]
        kept, seen = ex.succ(*nodes[u])
        for key in seen:
            if key not in index:
                add(key, -1, -1)
        for key, c, a, _ in kept:
            nd = d + c
            v = index[key]
            if d0[v] == -1 or nd < d0[v]:
                d0[v] = nd
                par0[v] = u
                heapq.heappush(heap, (nd, v))
            es.append((v, c, a))
    ptr = np.zeros(len(nodes) + 1, np.int64)
    ptr[1:] = np.cumsum([len(es) for es in out])
    flat = np.array([e for es in out for e in es], np.int64).reshape(-1, 3)
    pending = np.array([_pending(ex.rbs, pos) for pos, _ in nodes], np.int64)
    tgts = np.array([[p if isinstance(p, int) else p[0] for p in pos] for pos, _ in nodes],
                    np.int64).reshape(len(nodes), n)
    return _Graph(nodes.__getitem__, d0, par0, init_hold, ptr, flat[:, 0].copy(),
                  flat[:, 1].copy(), flat[:, 2].copy(), pending, tgts)


def solve_keys(robots: Sequence[RobotTS], buchi: Buchi, *, max_states: int = 2_000_000,
               deadline: float | None = None, prefix_independent: bool = False,
               compiled: bool = True) -> KeySolution:
    """Return an optimal-suffix lasso by the key abstraction; see the module docstring.

    Raise :class:`NotApplicable` when a precondition fails, :class:`NoPlan`
    when no accepting lasso exists and :class:`PlannerLimit` past
    ``max_states`` abstract states or ``deadline``. ``compiled=False`` runs
    the plain-Python reference of the search (the same result, for tests).
    """
    product = Product(robots, buchi)
    memo: _ViaMemo = []
    rbs = [_Robot(r, buchi.aps, memo) for r in robots]
    holds = _Holds(product)
    ex = _Expander(rbs, product, holds)
    n = len(rbs)
    nq = buchi.num_states
    letter0 = frozenset().union(*(rb.lab[0] for rb in rbs))
    starts = [(q2, t) for q2, (_, t) in holds.long(buchi.init, letter0, 1).items()]
    tb = _tables(ex, sorted(buchi.aps), nq) if compiled else None
    try:
        graph = (_explore_compiled(tb, starts, nq, max_states, deadline) if tb is not None
                 else _explore_py(ex, starts, n, max_states, deadline))
    except _Limit:
        raise PlannerLimit(f"the key abstraction has more than {max_states} states",
                           hint="raise --max-states") from None
    except _Timeout:
        raise PlannerLimit("the key abstraction ran past the time limit",
                           hint="raise --time-limit") from None
    if deadline is not None and time.monotonic() > deadline:
        raise PlannerLimit("the key abstraction ran past the time limit",
                           hint="raise --time-limit")
    best = (_best_cycle_compiled(graph, rbs) if compiled else
            _best_cycle(graph.ptr, graph.dst, graph.cost, graph.acc, graph.d0,
                        graph.pending.tolist(), [tuple(t) for t in graph.tgts.tolist()], rbs))
    if best is None:
        raise NoPlan("no accepting lasso exists: " + explain_no_plan(robots, buchi))
    v, cycle = best
    pre_steps = _steps(ex, graph, v)
    cyc_steps: list[tuple[Pos, ...]] = []
    cur = v
    for w, acc in cycle:
        cyc_steps.extend(_hold(_pay(ex, graph, cur, w, acc)))
        cur = w
    pre, suf = _realise(rbs, pre_steps, cyc_steps)
    if prefix_independent:
        pre, suf = _enter_cheapest(rbs, pre, suf)
    pre_cost = sum(_path_cost(rb, list(p) + [s[0]]) for rb, p, s in zip(rbs, pre, suf,
                                                                        strict=True))
    return KeySolution(prefix=tuple(tuple(p) for p in pre), suffix=tuple(tuple(s) for s in suf),
                       abstract_states=len(graph.d0), abstract_edges=int(graph.dst.shape[0]),
                       prefix_optimal=pre_cost == 0 and n > 0)


def _pay(ex: _Expander, graph: _Graph, u: int, w: int, accepting: bool) -> Pay:
    """Return the step and hold of the cheapest edge ``u -> w`` (accepting, if asked)."""
    target = graph.node(w)
    kept = ex.succ(*graph.node(u))[0]
    return min((e for e in kept if e[0] == target and (e[2] or not accepting)),
               key=lambda e: e[1])[3]


def _pending(rbs: Sequence[_Robot], pos: tuple[Pos, ...]) -> int:
    """Return the moves already paid for but still ahead of the travellers."""
    return sum(rb.mu * p[1] for rb, p in zip(rbs, pos, strict=True) if not isinstance(p, int))


def _realise(rbs: Sequence[_Robot], pre_steps: list[tuple[Pos, ...]],
             cyc_steps: list[tuple[Pos, ...]]) -> tuple[list[list[Node]], list[list[Node]]]:
    """Return real prefix and suffix cells; unroll the cycle once where a traveller's path differs.

    ``pre_steps`` ends at the cycle's node, ``cyc_steps`` ends there again.
    """
    origins = [0] * len(rbs)
    last: list[Pos] = list(pre_steps[0])

    def run(steps: list[tuple[Pos, ...]]) -> list[list[Node]]:
        out: list[list[Node]] = [[] for _ in rbs]
        for st in steps:
            for i, (rb, p) in enumerate(zip(rbs, st, strict=True)):
                prev = last[i]
                if isinstance(prev, int) and not isinstance(p, int):
                    origins[i] = prev
                last[i] = p
                out[i].append(rb.cell(p, origins[i]))
        return out

    pre = run(pre_steps)
    first = run(cyc_steps)
    if all(a[-1] == b[-1] for a, b in zip(pre, first, strict=True)):
        return [p[:-1] for p in pre], [[p[-1]] + c[:-1] for p, c in zip(pre, first, strict=True)]
    second = run(cyc_steps)
    return ([p + c[:-1] for p, c in zip(pre, first, strict=True)],
            [[c[-1]] + s2[:-1] for c, s2 in zip(first, second, strict=True)])


def _hold(pay: tuple[tuple[Pos, ...], int]) -> list[tuple[Pos, ...]]:
    new, t = pay
    return [tuple(_advance(p, s) for p in new) for s in range(t)]


def _steps(ex: _Expander, graph: _Graph, v: int) -> list[tuple[Pos, ...]]:
    """Return the abstract positions of every time step from 0 to node ``v``."""
    chain = [v]
    while graph.par0[chain[-1]] != -1:
        chain.append(graph.par0[chain[-1]])
    chain.reverse()
    start = graph.node(chain[0])[0]
    out = [start] * graph.init_hold[chain[0]]
    for a, b in zip(chain, chain[1:], strict=False):
        out.extend(_hold(_pay(ex, graph, a, b, False)))
    return out


def _dijkstra(adj: Sequence[Sequence[tuple[int, int]]], src: Sequence[tuple[int, int]],
              ok: Sequence[bool], bound: float) -> tuple[dict[int, int], dict[int, int]]:
    dist: dict[int, int] = {}
    par: dict[int, int] = {}
    heap: list[tuple[int, int]] = []
    for s, d in src:
        if d <= bound and d < dist.get(s, d + 1):
            dist[s] = d
            par[s] = -1
            heap.append((d, s))
    heapq.heapify(heap)
    done: set[int] = set()
    while heap:
        d, u = heapq.heappop(heap)
        if u in done:
            continue
        done.add(u)
        for v, c in adj[u]:
            nd = d + c
            if ok[v] and nd <= bound and nd < dist.get(v, nd + 1):
                dist[v] = nd
                par[v] = u
                heapq.heappush(heap, (nd, v))
    return dist, par


def _best_cycle_compiled(graph: _Graph, rbs: Sequence[_Robot],
                         ) -> tuple[int, list[tuple[int, bool]]] | None:
    """Return :func:`_best_cycle`'s answer, from the compiled kernel."""
    n = len(rbs)
    kmax = max((len(rb.cells) for rb in rbs), default=0)
    fars = np.full((n, kmax, kmax), np.inf)
    for i, rb in enumerate(rbs):
        k = len(rb.cells)
        fars[i, :k, :k] = np.array(rb.far, np.float64).reshape(k, k)
    found, v, to_a, from_b = _kernels()["cycle"](
        graph.ptr, graph.dst, graph.cost, graph.acc, np.array(graph.d0, np.int64),
        graph.pending, graph.tgts, fars)
    if not found:
        return None
    # walk v -> .. -> a -> b -> .. -> v
    walk = to_a.tolist() + from_b.tolist()[::-1]
    marks = [False] * (len(to_a) - 1) + [True] + [False] * (len(from_b) - 1)
    return int(v), list(zip(walk[1:], marks, strict=True))


def _best_cycle(ptr: npt.NDArray[np.int64], dst: npt.NDArray[np.int64],
                costs: npt.NDArray[np.int64], accs: npt.NDArray[np.int64], d0: list[int],
                pending: list[int], tgts: list[tuple[int, ...]], rbs: Sequence[_Robot],
                ) -> tuple[int, list[tuple[int, bool]]] | None:
    """Return ``v`` and the cycle's nodes after it (ending at v, the accepting edge marked).

    The least (cycle cost, real prefix cost) over every node ``v`` of a cheapest
    cycle through an accepting edge ``a -> b``: for every ``b``, A* from ``b``
    (the bound: the robots' key-graph distances back to their place in ``b``,
    consistent) up to the incumbent, then Dijkstra backwards from the ``a``
    over the nodes reached.
    """
    ds, cs, acs = dst.tolist(), costs.tolist(), accs.tolist()
    plain = [[(ds[j], cs[j], bool(acs[j])) for j in range(lo, hi)]
             for lo, hi in itertools.pairwise(ptr.tolist())]
    comp = components(plain)
    pred: list[list[tuple[int, int]]] = [[] for _ in plain]
    acc_in: dict[int, list[tuple[int, int]]] = {}
    for a, es in enumerate(plain):
        for b, c, acc in es:
            pred[b].append((a, c))
            if acc and comp[a] == comp[b]:
                acc_in.setdefault(b, []).append((a, c))
    fars = [rb.far for rb in rbs]
    best: tuple[tuple[float, float], int, int, dict[int, int], dict[int, int]] | None = None
    for b in sorted(acc_in, key=lambda x: d0[x]):
        bound = math.inf if best is None else best[0][0]
        if min(w for _, w in acc_in[b]) > bound:
            continue
        cb = comp[b]
        tb = tgts[b]
        hcache: dict[int, float] = {}

        def h(x: int, tb: tuple[int, ...] = tb, hcache: dict[int, float] = hcache) -> float:
            got = hcache.get(x)
            if got is None:
                got = hcache[x] = sum(f[t][u] for f, t, u in zip(fars, tgts[x], tb, strict=True))
            return got

        dist: dict[int, int] = {b: 0}
        fpar: dict[int, int] = {b: -1}
        closed: set[int] = set()
        heap: list[tuple[float, int, int]] = [(0.0, 0, b)]
        while heap:
            f, g, u = heapq.heappop(heap)
            if f > bound:
                break
            if u in closed:
                continue
            closed.add(u)
            for v, c, _ in plain[u]:
                ng = g + c
                if comp[v] == cb and ng < dist.get(v, math.inf):
                    fv = ng + h(v)
                    if fv <= bound:
                        dist[v] = ng
                        fpar[v] = u
                        heapq.heappush(heap, (fv, ng, v))
        sources = [(a, w) for a, w in acc_in[b] if a in closed]
        if not sources:
            continue
        # cheapest closing first, then the nodes of the cheapest cycles (ties included)
        close = min(dist[a] + w for a, w in sources)
        if close > bound:
            continue
        okb = [False] * len(plain)
        for x in closed:
            okb[x] = True
        bwd, bpar = _dijkstra(pred, sources, okb, close)
        for v, hv in bwd.items():
            cost = dist[v] + hv
            if cost > close:
                continue
            key = (float(cost), d0[v] - pending[v])
            if best is None or key < best[0]:
                best = (key, v, b, {x: fpar[x] for x in closed}, bpar)
    if best is None:
        return None
    _, v, b, fpar, bpar = best
    to_a = [v]
    while bpar[to_a[-1]] != -1:
        to_a.append(bpar[to_a[-1]])
    from_b = [v]
    while fpar[from_b[-1]] != -1:
        from_b.append(fpar[from_b[-1]])
    from_b.reverse()
    # walk v -> .. -> a -> b -> .. -> v
    marks = [False] * (len(to_a) - 1) + [True] + [False] * (len(from_b) - 1)
    return v, list(zip((to_a + from_b)[1:], marks, strict=True))


def _path_cost(rb: _Robot, path: list[Node]) -> int:
    total = 0
    for a, b in zip(path, path[1:], strict=False):
        if a == b:
            total += rb.ts.stay_cost
        else:
            total += next(c for v, c in rb.ts.moves[a] if v == b)
    return total


def _enter_cheapest(rbs: Sequence[_Robot], pre: list[list[Node]], suf: list[list[Node]],
                    ) -> tuple[list[list[Node]], list[list[Node]]]:
    """Return the lasso re-entered at its cheapest cycle state (prefix-independent formulas)."""
    dists = [_bfs(rb) for rb in rbs]
    length = len(suf[0])
    cur = sum(_path_cost(rb, list(p) + [s[0]]) for rb, p, s in zip(rbs, pre, suf, strict=True))
    best_i, best_c = -1, cur
    for i in range(length):
        c = 0
        for rb, dist, s in zip(rbs, dists, suf, strict=True):
            c += rb.mu * dist[s[i]][0]
        if c < best_c:
            best_i, best_c = i, c
    if best_i < 0:
        return pre, suf
    legs = []
    for dist, s in zip(dists, suf, strict=True):
        cell = s[best_i]
        back = [cell]
        while dist[back[-1]][1] is not None:
            back.append(dist[back[-1]][1])
        legs.append(back[::-1][:-1])   # start .. before the cycle state
    k = max(len(leg) for leg in legs)
    new_pre = []
    for leg, s in zip(legs, suf, strict=True):
        pad = [s[best_i]] * (k - len(leg))
        new_pre.append(leg + pad if leg else pad)
    # robots that arrive early wait on the cycle cell: the padding above precedes the cycle
    new_suf = [s[best_i:] + s[:best_i] for s in suf]
    return new_pre, new_suf


def _bfs(rb: _Robot) -> dict[Node, tuple[int, Node | None]]:
    start = rb.ts.start
    out: dict[Node, tuple[int, Node | None]] = {start: (0, None)}
    q = deque([start])
    while q:
        u = q.popleft()
        for v, _ in rb.ts.moves[u]:
            if v not in out:
                out[v] = (out[u][0] + 1, u)
                q.append(v)
    return out


# -- the compiled search ------------------------------------------------------------------
#
# The kernels below are plain Python over numpy arrays, compiled with numba on first use
# (numba's import costs about 0.3 s, so it is imported only then). They compute exactly
# what _explore_py and the reference _best_cycle compute, in the same order.

_monotonic = time.monotonic
_objmode: Any = None
_JIT: dict[str, Any] = {}
_NO_DEADLINE = math.inf
_KEY_LIMIT = 2 ** 62
_MAX_LETTERS = 1 << 16


def _kernels() -> dict[str, Any]:
    """Return the compiled kernels (compiled, or loaded from numba's cache, once)."""
    if not _JIT:
        global _objmode, _parent_chain
        import numba

        _objmode = numba.objmode
        _parent_chain = numba.njit(cache=True)(_parent_chain)  # called by the cycle kernel
        _JIT["explore"] = numba.njit(cache=True)(_explore_kernel)
        _JIT["cycle"] = numba.njit(cache=True)(_cycle_kernel)
    return _JIT


@dataclass
class _Tables:
    """The abstraction as flat arrays (the explore kernel's input)."""

    radix: npt.NDArray[np.int64]      # positions per robot
    gbase: npt.NDArray[np.int64]      # robot -> first global position
    pos_of: list[list[Pos]]           # robot -> local position id -> position
    grp_ptr: npt.NDArray[np.int64]    # global position -> its label groups
    grp_mask: npt.NDArray[np.int64]   # group -> label (bit mask)
    opt_ptr: npt.NDArray[np.int64]    # group -> its options
    o_new: npt.NDArray[np.int64]      # option -> local position after the step
    o_cost: npt.NDArray[np.int64]
    o_rs: npt.NDArray[np.int64]       # hops left after the step (0: at a key)
    o_ready: npt.NDArray[np.int64]    # local position once ready
    pos_r: npt.NDArray[np.int64]      # global position -> hops left (0: at a key)
    pos_b: npt.NDArray[np.int64]      # global position -> local id of (k2, 1), or itself
    pos_tgt: npt.NDArray[np.int64]    # global position -> its key, or the key it goes to
    pos_pend: npt.NDArray[np.int64]   # global position -> moves paid for, still ahead
    letters: npt.NDArray[np.int64]    # sorted letter masks
    step_ok: npt.NDArray[np.bool_]    # (q, letter) -> has a transition
    pl_row: npt.NDArray[np.int64]     # (q, letter) -> first plan row (rmax = 1)
    pl_pre: npt.NDArray[np.int64]     # (q, letter) -> rows before the periodic part
    pl_per: npt.NDArray[np.int64]     # (q, letter) -> period of the plan rows
    pe_ptr: npt.NDArray[np.int64]     # plan row -> its entries
    pe_q2: npt.NDArray[np.int64]
    pe_acc: npt.NDArray[np.int64]
    pe_t: npt.NDArray[np.int64]
    pe_long: npt.NDArray[np.int64]


def _tables(ex: _Expander, aps: Sequence[str], nq: int) -> _Tables | None:
    """Return the kernel's tables, or None when they would not fit (then: plain Python)."""
    rbs = ex.rbs
    if len(aps) > 62:
        return None
    bit = {a: 1 << i for i, a in enumerate(aps)}

    def mask(lab: frozenset[str]) -> int:
        return sum(bit[a] for a in lab)

    pos_of: list[list[Pos]] = []
    for rb in rbs:
        top: dict[int, int] = {}
        for vs in rb.via:
            for k2, h in vs:
                top[k2] = max(top.get(k2, 0), h - 1)
        ps: list[Pos] = list(range(len(rb.cells)))
        ps += [(k2, r) for k2 in sorted(top) for r in range(1, top[k2] + 1)]
        pos_of.append(ps)
    radix = np.array([len(ps) for ps in pos_of], np.int64)
    if math.prod(int(x) for x in radix) * max(nq, 1) >= _KEY_LIMIT:
        return None
    gbase = np.concatenate(([0], np.cumsum(radix)[:-1])).astype(np.int64)
    grp_ptr, grp_mask, opt_ptr = [0], [], [0]
    o_new, o_cost, o_rs, o_ready, pos_r, pos_b = [], [], [], [], [], []
    pos_tgt: list[int] = []
    pos_pend: list[int] = []
    for i, ps in enumerate(pos_of):
        lid = {p: j for j, p in enumerate(ps)}
        for p in ps:
            for lab, os in ex.options(i, p):
                grp_mask.append(mask(lab))
                for x, c, r, ready in os:
                    o_new.append(lid[x])
                    o_cost.append(c)
                    o_rs.append(r)
                    o_ready.append(lid[ready])
                opt_ptr.append(len(o_new))
            grp_ptr.append(len(grp_mask))
            pos_r.append(0 if isinstance(p, int) else p[1])
            pos_b.append(lid[p] if isinstance(p, int) else lid[(p[0], 1)])
            pos_tgt.append(p if isinstance(p, int) else p[0])
            pos_pend.append(0 if isinstance(p, int) else rbs[i].mu * p[1])
    # every joint letter: one label per robot, united
    letters = {0}
    for rb in rbs:
        labs = {mask(lab) for lab in rb.lab} | {0}
        letters = {m | x for m in letters for x in labs}
        if len(letters) > _MAX_LETTERS:
            return None
    lets = sorted(letters)
    by_mask = {m: frozenset(a for a in aps if bit[a] & m) for m in lets}
    holds = ex.holds
    nl = len(lets)
    step_ok = np.zeros((nq, nl), np.bool_)
    pl_row = np.zeros((nq, nl), np.int64)
    pl_pre = np.zeros((nq, nl), np.int64)
    pl_per = np.ones((nq, nl), np.int64)
    pe_ptr, pe_q2, pe_acc, pe_t, pe_long = [0], [], [], [], []
    for q in range(nq):
        for j, m in enumerate(lets):
            letter = by_mask[m]
            if not ex.product.step(q, letter):
                continue
            step_ok[q, j] = True
            s, a = holds.seq(q, letter)
            per = len(s) - a
            # plan(rmax) depends on rmax only up to a, then through (rmax - a - 1) mod per
            pl_row[q, j] = len(pe_ptr) - 1
            pl_pre[q, j] = a
            pl_per[q, j] = per
            for r in range(1, a + per + 1):
                for q2, acc, t, is_long in holds.plan(q, letter, r):
                    pe_q2.append(q2)
                    pe_acc.append(int(acc))
                    pe_t.append(t)
                    pe_long.append(int(is_long))
                pe_ptr.append(len(pe_q2))

    def arr(xs: list[int]) -> npt.NDArray[np.int64]:
        return np.array(xs, np.int64)

    return _Tables(radix, gbase, pos_of, arr(grp_ptr), arr(grp_mask), arr(opt_ptr), arr(o_new),
                   arr(o_cost), arr(o_rs), arr(o_ready), arr(pos_r), arr(pos_b), arr(pos_tgt),
                   arr(pos_pend), arr(lets),
                   step_ok, pl_row, pl_pre, pl_per, arr(pe_ptr), arr(pe_q2), arr(pe_acc),
                   arr(pe_t), arr(pe_long))


def _explore_compiled(tb: _Tables, starts: list[tuple[int, int]], nq: int, max_states: int,
                      deadline: float | None) -> _Graph:
    """Return the abstract product (the same as :func:`_explore_py`) from the kernel."""
    k = _kernels()["explore"]
    init_q = np.array([q for q, _ in starts], np.int64)
    status, npos, nodeq, d0, par0, ptr, dst, cost, acc = k(
        tb.radix, tb.gbase, tb.grp_ptr, tb.grp_mask, tb.opt_ptr, tb.o_new, tb.o_cost, tb.o_rs,
        tb.o_ready, tb.pos_r, tb.pos_b, tb.letters, tb.step_ok, tb.pl_row, tb.pl_pre,
        tb.pl_per, tb.pe_ptr, tb.pe_q2, tb.pe_acc, tb.pe_t, tb.pe_long, init_q, nq, max_states,
        _NO_DEADLINE if deadline is None else deadline)
    if status == 1:
        raise _Limit
    if status == 2:
        raise _Timeout
    pos_of = tb.pos_of
    glob = npos + tb.gbase[np.newaxis, :]

    def node(i: int) -> Key:
        return tuple(pos_of[r][x] for r, x in enumerate(npos[i].tolist())), int(nodeq[i])

    init_hold = {i: t for i, (_, t) in enumerate(starts)}
    return _Graph(node, d0.tolist(), par0.tolist(), init_hold, ptr, dst, cost, acc,
                  tb.pos_pend[glob].sum(axis=1), tb.pos_tgt[glob])


def _explore_kernel(radix, gbase, grp_ptr, grp_mask, opt_ptr, o_new, o_cost, o_rs,  # type: ignore[no-untyped-def]
                    o_ready, pos_r, pos_b, letters, step_ok, pl_row, pl_pre, pl_per, pe_ptr,
                    pe_q2, pe_acc, pe_t, pe_long, init_q, nq, max_states, deadline):
    """Dijkstra over the abstract product, as _explore_py. Status 1: max_states, 2: deadline."""
    n = radix.shape[0]
    z1 = np.zeros(0, np.int64)
    z2 = np.zeros((0, n), np.int64)
    # node columns: positions, q, d0 (-1: not reached yet), par0, done, the marks of the
    # current source's plain and accepting edge to it and their slots, its key, its edges
    cq, cd, cp, cdone, cm0, _, cm1, ci1, ck, cs, ce = (n, n + 1, n + 2, n + 3, n + 4, n + 5,
                                                       n + 6, n + 7, n + 8, n + 9, n + 10)
    width = n + 11
    cap = 1024
    nd = np.empty((cap, width), np.int64)
    ecap = 8192
    ed = np.empty((ecap, 3), np.int64)
    hsize = 4096
    hkeys = np.full(hsize, -1, np.int64)
    hvals = np.empty(hsize, np.int64)
    nn = 0
    ne = 0
    heap = [(np.int64(0), np.int64(0))]
    heap.pop()
    for q2 in init_q:
        if nn >= max_states:
            return 1, z2, z1, z1, z1, z1, z1, z1, z1
        key = np.int64(q2)   # every robot at position 0
        h = (key * 0x2545F4914F6CDD1D) & (hsize - 1)
        while hkeys[h] != -1:
            h = (h + 1) & (hsize - 1)
        hkeys[h] = key
        hvals[h] = nn
        nd[nn, :n] = 0
        nd[nn, cq] = q2
        nd[nn, cd] = 0
        nd[nn, cp] = -1
        nd[nn, cdone] = 0
        nd[nn, cm0] = -1
        nd[nn, cm1] = -1
        nd[nn, ck] = key
        nd[nn, cs] = 0
        nd[nn, ce] = 0
        heapq.heappush(heap, (np.int64(0), np.int64(nn)))
        nn += 1
    cfg = np.zeros(n, np.int64)
    gsel = np.zeros(n, np.int64)
    glo = np.zeros(n, np.int64)
    ghi = np.zeros(n, np.int64)
    osel = np.zeros(n, np.int64)
    pops = 0
    while len(heap) > 0:
        d, u = heapq.heappop(heap)
        if nd[u, cdone] == 1 or d > nd[u, cd]:
            continue
        nd[u, cdone] = 1
        pops += 1
        if deadline < _NO_DEADLINE and (pops & 255) == 0:
            with _objmode(now="float64"):
                now = _monotonic()
            if now > deadline:
                return 2, z2, z1, z1, z1, z1, z1, z1, z1
        q = nd[u, cq]
        first = ne
        for i in range(n):
            g = gbase[i] + nd[u, i]
            glo[i] = grp_ptr[g]
            ghi[i] = grp_ptr[g + 1]
            gsel[i] = glo[i]
        while True:
            m = 0
            for i in range(n):
                m |= grp_mask[gsel[i]]
            lid = np.searchsorted(letters, m)
            if step_ok[q, lid]:
                for i in range(n):
                    osel[i] = opt_ptr[gsel[i]]
                pre = pl_pre[q, lid]
                per = pl_per[q, lid]
                while True:
                    cost = 0
                    rmax = 0
                    for i in range(n):
                        o = osel[i]
                        cost += o_cost[o]
                        if o_rs[o] > rmax:
                            rmax = o_rs[o]
                    if rmax == 0:
                        rmax = 1
                    r = rmax if rmax <= pre + per else pre + 1 + (rmax - pre - 1) % per
                    row = pl_row[q, lid] + r - 1
                    for e in range(pe_ptr[row], pe_ptr[row + 1]):
                        q2 = pe_q2[e]
                        acc = pe_acc[e]
                        key = np.int64(0)
                        if pe_long[e] == 1:
                            for i in range(n):
                                x = o_ready[osel[i]]
                                cfg[i] = x
                                key = key * radix[i] + x
                        else:
                            t1 = pe_t[e] - 1
                            for i in range(n):
                                x = o_new[osel[i]]
                                g = gbase[i] + x
                                rr = pos_r[g]
                                if rr != 0:
                                    x = pos_b[g] + max(1, rr - t1) - 1
                                cfg[i] = x
                                key = key * radix[i] + x
                        key = key * nq + q2
                        h = (key * 0x2545F4914F6CDD1D) & (hsize - 1)
                        v = -1
                        while hkeys[h] != -1:
                            if hkeys[h] == key:
                                v = hvals[h]
                                break
                            h = (h + 1) & (hsize - 1)
                        if v == -1:
                            if nn >= max_states:
                                return 1, z2, z1, z1, z1, z1, z1, z1, z1
                            if nn == cap:
                                cap *= 2
                                nd2 = np.empty((cap, width), np.int64)
                                nd2[:nn] = nd[:nn]
                                nd = nd2
                            v = nn
                            nn += 1
                            hkeys[h] = key
                            hvals[h] = v
                            nd[v, :n] = cfg
                            nd[v, cq] = q2
                            nd[v, cd] = -1
                            nd[v, cp] = -1
                            nd[v, cdone] = 0
                            nd[v, cm0] = -1
                            nd[v, cm1] = -1
                            nd[v, ck] = key
                            nd[v, cs] = 0
                            nd[v, ce] = 0
                            if 2 * nn > hsize:
                                hsize *= 4
                                hkeys = np.full(hsize, -1, np.int64)
                                hvals = np.empty(hsize, np.int64)
                                for w in range(nn):
                                    kw = nd[w, ck]
                                    hw = (kw * 0x2545F4914F6CDD1D) & (hsize - 1)
                                    while hkeys[hw] != -1:
                                        hw = (hw + 1) & (hsize - 1)
                                    hkeys[hw] = kw
                                    hvals[hw] = w
                        cm = cm1 if acc == 1 else cm0
                        if nd[v, cm] == u:
                            j = nd[v, cm + 1]
                            if cost < ed[j, 1]:
                                ed[j, 1] = cost
                        else:
                            if ne == ecap:
                                ecap *= 2
                                ed2 = np.empty((ecap, 3), np.int64)
                                ed2[:ne] = ed[:ne]
                                ed = ed2
                            nd[v, cm] = u
                            nd[v, cm + 1] = ne
                            ed[ne, 0] = v
                            ed[ne, 1] = cost
                            ed[ne, 2] = acc
                            ne += 1
                    # the next combination within the groups (the last robot fastest)
                    i = n - 1
                    while i >= 0:
                        osel[i] += 1
                        if osel[i] < opt_ptr[gsel[i] + 1]:
                            break
                        osel[i] = opt_ptr[gsel[i]]
                        i -= 1
                    if i < 0:
                        break
            # the next combination of groups
            i = n - 1
            while i >= 0:
                gsel[i] += 1
                if gsel[i] < ghi[i]:
                    break
                gsel[i] = glo[i]
                i -= 1
            if i < 0:
                break
        # drop the plain edges an accepting one to the same node costs no more than
        k = first
        for j in range(first, ne):
            v = ed[j, 0]
            if ed[j, 2] == 0 and nd[v, cm1] == u and ed[nd[v, ci1], 1] <= ed[j, 1]:
                continue
            if k != j:
                ed[k, 0] = v
                ed[k, 1] = ed[j, 1]
                ed[k, 2] = ed[j, 2]
            k += 1
        ne = k
        nd[u, cs] = first
        nd[u, ce] = ne
        for j in range(first, ne):
            v = ed[j, 0]
            dv = d + ed[j, 1]
            if nd[v, cd] == -1 or dv < nd[v, cd]:
                nd[v, cd] = dv
                nd[v, cp] = u
                heapq.heappush(heap, (dv, v))
    # edges by source id (CSR)
    ptr = np.zeros(nn + 1, np.int64)
    for u in range(nn):
        ptr[u + 1] = ptr[u] + nd[u, ce] - nd[u, cs]
    dst = np.empty(ne, np.int64)
    cst = np.empty(ne, np.int64)
    acs = np.empty(ne, np.int64)
    for u in range(nn):
        o = ptr[u]
        for j in range(nd[u, cs], nd[u, ce]):
            dst[o] = ed[j, 0]
            cst[o] = ed[j, 1]
            acs[o] = ed[j, 2]
            o += 1
    return (0, nd[:nn, :n].copy(), nd[:nn, cq].copy(), nd[:nn, cd].copy(), nd[:nn, cp].copy(),
            ptr, dst, cst, acs)


def _parent_chain(par, v):  # type: ignore[no-untyped-def]
    """Return ``v, par[v], par[par[v]], ..`` up to the node whose parent is -1."""
    n = 1
    x = v
    while par[x] != -1:
        x = par[x]
        n += 1
    out = np.empty(n, np.int64)
    x = v
    out[0] = x
    for m in range(1, n):
        x = par[x]
        out[m] = x
    return out


def _cycle_kernel(ptr, dst, cost, acc, d0, pending, tgts, fars):  # type: ignore[no-untyped-def]
    """Return the best cycle as :func:`_best_cycle` does: (found, v, v .. a, v .. b reversed).

    ``tgts[x]``: robot -> key (target) of node x; ``fars[i]``: robot i's key distances.
    """
    nn = ptr.shape[0] - 1
    n = tgts.shape[1]
    inf = np.inf
    # strongly connected components (iterative Tarjan)
    index = np.full(nn, -1, np.int64)
    low = np.zeros(nn, np.int64)
    comp = np.full(nn, -1, np.int64)
    on = np.zeros(nn, np.bool_)
    stack = np.empty(nn, np.int64)
    sp = 0
    wu = np.empty(nn, np.int64)
    wi = np.empty(nn, np.int64)
    counter = 0
    ncomp = 0
    for root in range(nn):
        if index[root] != -1:
            continue
        wp = 0
        wu[0] = root
        wi[0] = ptr[root]
        wp = 1
        index[root] = counter
        low[root] = counter
        counter += 1
        stack[sp] = root
        sp += 1
        on[root] = True
        while wp > 0:
            u = wu[wp - 1]
            j = wi[wp - 1]
            if j < ptr[u + 1]:
                wi[wp - 1] = j + 1
                v = dst[j]
                if index[v] == -1:
                    index[v] = counter
                    low[v] = counter
                    counter += 1
                    stack[sp] = v
                    sp += 1
                    on[v] = True
                    wu[wp] = v
                    wi[wp] = ptr[v]
                    wp += 1
                elif on[v] and index[v] < low[u]:
                    low[u] = index[v]
                continue
            wp -= 1
            if wp > 0:
                p = wu[wp - 1]
                if low[u] < low[p]:
                    low[p] = low[u]
            if low[u] == index[u]:
                while True:
                    sp -= 1
                    w = stack[sp]
                    on[w] = False
                    comp[w] = ncomp
                    if w == u:
                        break
                ncomp += 1
    # predecessors (by source order) and the accepting edges inside a component, by target
    pcnt = np.zeros(nn + 1, np.int64)
    acnt = np.zeros(nn + 1, np.int64)
    first_seen = np.full(nn, -1, np.int64)
    border = np.empty(nn, np.int64)
    nb = 0
    for a in range(nn):
        for j in range(ptr[a], ptr[a + 1]):
            b = dst[j]
            pcnt[b + 1] += 1
            if acc[j] == 1 and comp[a] == comp[b]:
                acnt[b + 1] += 1
                if first_seen[b] == -1:
                    first_seen[b] = nb
                    border[nb] = b
                    nb += 1
    pptr = np.cumsum(pcnt)
    aptr = np.cumsum(acnt)
    psrc = np.empty(pptr[nn], np.int64)
    pcst = np.empty(pptr[nn], np.int64)
    asrc = np.empty(aptr[nn], np.int64)
    acst = np.empty(aptr[nn], np.int64)
    pfill = pptr[:-1].copy()
    afill = aptr[:-1].copy()
    for a in range(nn):
        for j in range(ptr[a], ptr[a + 1]):
            b = dst[j]
            psrc[pfill[b]] = a
            pcst[pfill[b]] = cost[j]
            pfill[b] += 1
            if acc[j] == 1 and comp[a] == comp[b]:
                asrc[afill[b]] = a
                acst[afill[b]] = cost[j]
                afill[b] += 1
    border = border[:nb]
    order = border[np.argsort(d0[border], kind="mergesort")]
    # per-search arrays, valid where their stamp is the search's
    dist = np.zeros(nn, np.int64)
    dstamp = np.full(nn, -1, np.int64)
    fpar = np.zeros(nn, np.int64)
    cstamp = np.full(nn, -1, np.int64)
    closed = np.empty(nn, np.int64)
    bd = np.zeros(nn, np.int64)
    bstamp = np.full(nn, -1, np.int64)
    bpar = np.zeros(nn, np.int64)
    bdone = np.full(nn, -1, np.int64)
    border_ins = np.empty(nn, np.int64)
    found = False
    best_c = inf
    best_p = inf
    best_v = -1
    res_a = np.zeros(0, np.int64)
    res_b = np.zeros(0, np.int64)
    hv = np.zeros(nn, np.float64)
    hstamp = np.full(nn, -1, np.int64)
    for it in range(nb):
        b = order[it]
        bound = best_c if found else inf
        wmin = inf
        for j in range(aptr[b], aptr[b + 1]):
            if acst[j] < wmin:
                wmin = acst[j]
        if wmin > bound:
            continue
        cb = comp[b]
        # A* from b inside its component, f = g + h bounded by the incumbent
        dist[b] = 0
        dstamp[b] = it
        fpar[b] = -1
        ncl = 0
        heap = [(0.0, np.int64(0), np.int64(b))]
        while len(heap) > 0:
            f, g, u = heapq.heappop(heap)
            if f > bound:
                break
            if cstamp[u] == it:
                continue
            cstamp[u] = it
            closed[ncl] = u
            ncl += 1
            for j in range(ptr[u], ptr[u + 1]):
                v = dst[j]
                ng = g + cost[j]
                if comp[v] == cb and (dstamp[v] != it or ng < dist[v]):
                    if hstamp[v] != it:
                        s = 0.0
                        for i in range(n):
                            s += fars[i, tgts[v, i], tgts[b, i]]
                        hv[v] = s
                        hstamp[v] = it
                    fv = ng + hv[v]
                    if fv <= bound:
                        dist[v] = ng
                        dstamp[v] = it
                        fpar[v] = u
                        heapq.heappush(heap, (fv, ng, v))
        close = inf
        for j in range(aptr[b], aptr[b + 1]):
            a = asrc[j]
            if cstamp[a] == it and dist[a] + acst[j] < close:
                close = dist[a] + acst[j]
        if close == inf or close > bound:
            continue
        # Dijkstra backwards from the a (nodes reached only), up to the cheapest closing
        bheap = [(np.int64(0), np.int64(0))]
        bheap.pop()
        nins = 0
        for j in range(aptr[b], aptr[b + 1]):
            a = asrc[j]
            w = acst[j]
            if cstamp[a] != it:
                continue
            if w <= close and (bstamp[a] != it or w < bd[a]):
                if bstamp[a] != it:
                    border_ins[nins] = a
                    nins += 1
                bd[a] = w
                bstamp[a] = it
                bpar[a] = -1
                bheap.append((np.int64(w), np.int64(a)))
        heapq.heapify(bheap)
        while len(bheap) > 0:
            dd, u = heapq.heappop(bheap)
            if bdone[u] == it:
                continue
            bdone[u] = it
            for j in range(pptr[u], pptr[u + 1]):
                v = psrc[j]
                ndd = dd + pcst[j]
                if cstamp[v] == it and ndd <= close and (bstamp[v] != it or ndd < bd[v]):
                    if bstamp[v] != it:
                        border_ins[nins] = v
                        nins += 1
                    bd[v] = ndd
                    bstamp[v] = it
                    bpar[v] = u
                    heapq.heappush(bheap, (ndd, v))
        for k in range(nins):
            v = border_ins[k]
            c = dist[v] + bd[v]
            if c > close:
                continue
            pv = d0[v] - pending[v]
            if not found or c < best_c or (c == best_c and pv < best_p):
                found = True
                best_c = c
                best_p = pv
                best_v = v
                res_a = _parent_chain(bpar, v)
                res_b = _parent_chain(fpar, v)
    return found, best_v, res_a, res_b
