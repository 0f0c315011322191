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
"""

from __future__ import annotations

import heapq
import itertools
import math
import time
from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass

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

    def __init__(self, ts: RobotTS, aps: frozenset[str]) -> None:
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
        par: dict[Node, Node] = {}
        q: deque[tuple[Node, int]] = deque()
        for v, _ in self.ts.moves[c]:
            if v not in self.targets and v not in par:
                par[v] = c
                q.append((v, 1))
        out: list[tuple[int, int]] = []
        found: set[int] = set()
        while q:
            u, d = q.popleft()
            for v, _ in self.ts.moves[u]:
                if v in self.targets:
                    kv = self.index[v]
                    if kv not in found:
                        found.add(kv)
                        out.append((kv, d + 1))
                        path = [v, u]
                        while path[-1] != c:
                            path.append(par[path[-1]])
                        self.paths[(k, kv)] = path[::-1]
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


def solve_keys(robots: Sequence[RobotTS], buchi: Buchi, *, max_states: int = 2_000_000,
               deadline: float | None = None, prefix_independent: bool = False) -> KeySolution:
    """Return an optimal-suffix lasso by the key abstraction; see the module docstring.

    Raise :class:`NotApplicable` when a precondition fails, :class:`NoPlan`
    when no accepting lasso exists and :class:`PlannerLimit` past
    ``max_states`` abstract states or ``deadline``.
    """
    product = Product(robots, buchi)
    rbs = [_Robot(r, buchi.aps) for r in robots]
    holds = _Holds(product)
    n = len(rbs)
    Opt = tuple[Pos, int, int, Pos]  # position, cost, hops left (0: at a key), when ready
    opts: list[dict[Pos, tuple[tuple[frozenset[str], tuple[Opt, ...]], ...]]] = [{} for _ in rbs]

    def options(i: int, p: Pos) -> tuple[tuple[frozenset[str], tuple[Opt, ...]], ...]:
        """Return robot ``i``'s next-step options from ``p``, grouped by label."""
        got = opts[i].get(p)
        if got is None:
            groups: dict[frozenset[str], list[Opt]] = {}
            for o in rbs[i].options(p):
                x = o[0]
                groups.setdefault(o[2], []).append(
                    (x, o[1], 0, x) if isinstance(x, int) else (x, o[1], x[1], (x[0], 1)))
            got = opts[i][p] = tuple((lab, tuple(os)) for lab, os in groups.items())
        return got

    # abstract graph: node = (positions, q)
    nodes: list[tuple[tuple[Pos, ...], int]] = []
    index: dict[tuple[tuple[Pos, ...], int], int] = {}
    succ: list[list[tuple[int, int, bool, tuple[tuple[Pos, ...], int]]]] = []
    d0: list[float] = []
    par0: list[int] = []
    heap: list[tuple[float, int]] = []
    init_hold: dict[int, int] = {}

    def add(key: tuple[tuple[Pos, ...], int], d: float, parent: int) -> int:
        if len(nodes) >= max_states:
            raise PlannerLimit(f"the key abstraction has more than {max_states} states",
                               hint="raise --max-states")
        i = len(nodes)
        nodes.append(key)
        index[key] = i
        succ.append([])
        d0.append(d)
        par0.append(parent)
        return i

    start = tuple(0 for _ in rbs)
    letter0 = frozenset().union(*(rb.lab[0] for rb in rbs))
    for q2, (_, t) in holds.long(buchi.init, letter0, 1).items():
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
            raise PlannerLimit("the key abstraction ran past the time limit",
                               hint="raise --time-limit")
        pos, q = nodes[u]
        per = [options(i, p) for i, p in enumerate(pos)]
        merged: dict[tuple[int, bool], tuple[int, tuple[tuple[Pos, ...], int]]] = {}
        for labs in itertools.product(*per):
            letter = frozenset().union(*(g[0] for g in labs))
            if not product.step(q, letter):
                continue
            for combo in itertools.product(*(g[1] for g in labs)):
                new, costs, rs, ready = zip(*combo, strict=True)
                cost = sum(costs)
                nd = d + cost
                rmax = max(rs) or 1
                for q2, acc, t, is_long in holds.plan(q, letter, rmax):
                    cfg = ready if is_long else tuple(_advance(x, t - 1) for x in new)
                    key = (cfg, q2)
                    v = index.get(key)
                    if v is None:
                        v = add(key, nd, u)
                        heapq.heappush(heap, (nd, v))
                    elif nd < d0[v]:
                        d0[v] = nd
                        par0[v] = u
                        heapq.heappush(heap, (nd, v))
                    old = merged.get((v, acc))
                    if old is None or cost < old[0]:
                        merged[(v, acc)] = (cost, (new, t))
        succ[u] = [(v, c, a, pay) for (v, a), (c, pay) in merged.items()
                   if a or (v, True) not in merged or merged[(v, True)][0] > c]
    edges = sum(len(s) for s in succ)
    best = _best_cycle(succ, d0, [_pending(rbs, nodes[i][0]) for i in range(len(nodes))],
                       [tuple(p if isinstance(p, int) else p[0] for p in nodes[i][0])
                        for i in range(len(nodes))], rbs)
    if best is None:
        raise NoPlan("no accepting lasso exists: " + explain_no_plan(robots, buchi))
    v, cycle = best
    pre_steps = _steps(rbs, nodes, par0, init_hold, v, succ)
    cyc_steps: list[tuple[Pos, ...]] = []
    cur = v
    for w, acc in cycle:
        pay = min((e for e in succ[cur] if e[0] == w and (e[2] or not acc)),
                  key=lambda e: e[1])[3]
        cyc_steps.extend(_hold(pay))
        cur = w
    pre, suf = _realise(rbs, pre_steps, cyc_steps)
    if prefix_independent:
        pre, suf = _enter_cheapest(rbs, pre, suf)
    pre_cost = sum(_path_cost(rb, list(p) + [s[0]]) for rb, p, s in zip(rbs, pre, suf,
                                                                        strict=True))
    return KeySolution(prefix=tuple(tuple(p) for p in pre), suffix=tuple(tuple(s) for s in suf),
                       abstract_states=len(nodes), abstract_edges=edges,
                       prefix_optimal=pre_cost == 0 and n > 0)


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


def _steps(rbs: Sequence[_Robot], nodes: list[tuple[tuple[Pos, ...], int]], par0: list[int],
           init_hold: dict[int, int], v: int,
           succ: list[list[tuple[int, int, bool, tuple[tuple[Pos, ...], int]]]],
           ) -> list[tuple[Pos, ...]]:
    """Return the abstract positions of every time step from 0 to node ``v``."""
    chain = [v]
    while par0[chain[-1]] != -1:
        chain.append(par0[chain[-1]])
    chain.reverse()
    start = nodes[chain[0]][0]
    out = [start] * init_hold[chain[0]]
    for a, b in zip(chain, chain[1:], strict=False):
        pay = min((e for e in succ[a] if e[0] == b), key=lambda e: e[1])[3]
        out.extend(_hold(pay))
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


def _best_cycle(succ: Sequence[Sequence[tuple[int, int, bool, object]]], d0: list[float],
                pending: list[int], tgts: list[tuple[int, ...]], rbs: Sequence[_Robot],
                ) -> tuple[int, list[tuple[int, bool]]] | None:
    """Return ``v`` and the cycle's nodes after it (ending at v, the accepting edge marked).

    The least (cycle cost, real prefix cost) over every node ``v`` of a cheapest
    cycle through an accepting edge ``a -> b``: for every ``b``, A* from ``b``
    (the bound: the robots' key-graph distances back to their place in ``b``,
    consistent) up to the incumbent, then Dijkstra backwards from the ``a``
    over the nodes reached.
    """
    plain = [[(v, c, a) for v, c, a, _ in es] for es in succ]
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
