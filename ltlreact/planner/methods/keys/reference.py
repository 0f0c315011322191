"""The key abstraction's plain-Python search (the reference of :mod:`._kernels`).

:func:`explore` builds the abstract product by Dijkstra from the start;
:func:`best_cycle` finds its cheapest accepting cycle (A* per accepting
target, then a backward Dijkstra). The compiled kernels compute the same
graph, in the same node order, and the same cycle
(tests/test_fast_keys_compiled.py).
"""

from __future__ import annotations

import contextlib
import gc
import heapq
import itertools
import math
import operator
import time
from collections.abc import Callable, Iterator, Sequence

from ltlreact.planner.graphs import SearchTimeout, chain, components, dijkstra
from ltlreact.planner.methods.keys.abstraction import (
    AbstractGraph,
    Column,
    Expander,
    Key,
    KeyRobot,
    StateLimit,
    as_list,
    pending_moves,
)

__all__ = ["explore", "best_cycle"]


@contextlib.contextmanager
def _no_cycle_collection() -> Iterator[None]:
    """Pause Python's cyclic garbage collector for the block (restored as it was).

    Both searches allocate tens of thousands of small tuples and lists (the
    graph they return) and free nothing cyclic; each allocation burst made
    the collector walk the whole heap again, about a quarter of
    :func:`explore`'s time on MT*'s 3-robot phi2. Reference counting still
    frees everything acyclic. At the end, the objects allocated meanwhile
    join the oldest generation (``gc.freeze`` then ``gc.unfreeze``, two list
    splices) rather than being walked by the young generation's first
    collection; what is cyclic among them waits for the next full one. Not
    done when the process keeps frozen objects of its own.
    """
    was = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was:
            if gc.get_freeze_count() == 0:
                gc.freeze()
                gc.unfreeze()
            gc.enable()


def explore(ex: Expander, starts: list[tuple[int, int]], n: int, max_states: int,
                deadline: float | None) -> AbstractGraph:
    """Return the abstract product by Dijkstra from the start (the plain-Python reference)."""
    with _no_cycle_collection():
        return _explore(ex, starts, n, max_states, deadline)


def _explore(ex: Expander, starts: list[tuple[int, int]], n: int, max_states: int,
             deadline: float | None) -> AbstractGraph:
    nodes: list[Key] = []
    cfgs: list[int] = []   # node id -> its positions packed (Expander.encode)
    index: dict[int, int] = {}   # Expander.code(node) -> node id
    out: list[list[tuple[int, int, bool]]] = []
    d0: list[int] = []
    par0: list[int] = []
    heap: list[tuple[int, int]] = []
    init_hold: dict[int, int] = {}
    nq, key = ex.nq, ex.key
    # the bits of each robot that leaves an unlabelled start (position 0: its bits all 0)
    fields = [m << o for rb, m, o in zip(ex.rbs, ex._mask, ex._off, strict=True)
              if rb.leaves_start]

    def add(code: int, d: int, parent: int) -> int:
        if len(nodes) >= max_states:
            raise StateLimit
        i = len(nodes)
        nodes.append(key(code))
        cfgs.append(code // nq)
        index[code] = i
        out.append([])
        d0.append(d)
        par0.append(parent)
        return i

    start = tuple(0 for _ in range(n))
    for q2, t in starts:
        i = add(ex.code((start, q2)), 0, -1)
        init_hold[i] = t
        heap.append((0, i))
    done: set[int] = set()
    pops = 0
    find, push, pop = index.get, heapq.heappush, heapq.heappop
    edges = ex.edges
    while heap:
        d, u = pop(heap)
        if u in done or d > d0[u]:
            continue
        done.add(u)
        pops += 1
        if deadline is not None and pops & 255 == 0 and time.monotonic() > deadline:
            raise SearchTimeout
        es = out[u]
        append = es.append
        pos, q = nodes[u]
        # an edge on which a robot leaves a start it never re-enters lies on no cycle: the
        # bits of the robots that are at such a start in u must stay 0 in a kept edge's target
        cfg = cfgs[u]
        at0 = 0
        for f in fields:
            if not cfg & f:
                at0 |= f
        merged = edges(pos, q)
        dominated = merged.get
        for e, c in merged.items():   # first appearance: the discovery order
            code = e >> 1
            v = find(code)
            if v is None:
                v = add(code, -1, -1)
            if e & 1:
                a = True
            else:   # kept(merged, e), inlined: the loop runs per edge
                dom = dominated(e | 1)
                if dom is not None and dom <= c:
                    continue
                a = False
            nd = d + c
            dv = d0[v]
            if dv == -1 or nd < dv:
                d0[v] = nd
                par0[v] = u
                push(heap, (nd, v))
            if not at0 or not cfgs[v] & at0:
                append((v, c, a))
    ptr = [0]
    for es in out:
        ptr.append(ptr[-1] + len(es))
    dst = [v for es in out for v, _, _ in es]
    cost = [c for es in out for _, c, _ in es]
    acc = [int(a) for es in out for _, _, a in es]
    pending = [pending_moves(ex.rbs, pos) for pos, _ in nodes]
    tgts = [tuple(p if isinstance(p, int) else p[0] for p in pos) for pos, _ in nodes]
    return AbstractGraph(nodes.__getitem__, d0, par0, init_hold, ptr, dst, cost, acc, pending,
                         tgts, out)


def best_cycle(ptr: Column, dst: Column, costs: Column, accs: Column, d0: list[int],
                pending: list[int], tgts: list[tuple[int, ...]], rbs: Sequence[KeyRobot],
                adj: Sequence[Sequence[tuple[int, int, bool]]] | None = None,
                ) -> tuple[int, list[tuple[int, bool]]] | None:
    """Return ``v`` and the cycle's nodes after it (ending at v, the accepting edge marked).

    The least (cycle cost, real prefix cost) over every node ``v`` of a cheapest
    cycle through an accepting edge ``a -> b``: for every ``b``, A* from ``b``
    (the bound: the robots' key-graph distances back to their place in ``b``,
    consistent) up to the incumbent, then Dijkstra backwards from the ``a``
    over the nodes reached. ``adj``: the same edges as adjacency lists
    (:attr:`AbstractGraph.adj`), read instead of the CSR columns when given.
    """
    with _no_cycle_collection():
        return _best_cycle(ptr, dst, costs, accs, d0, pending, tgts, rbs, adj)


def _best_cycle(ptr: Column, dst: Column, costs: Column, accs: Column, d0: list[int],
                pending: list[int], tgts: list[tuple[int, ...]], rbs: Sequence[KeyRobot],
                adj: Sequence[Sequence[tuple[int, int, bool]]] | None,
                ) -> tuple[int, list[tuple[int, bool]]] | None:
    if adj is None:
        ds, cs, acs = as_list(dst), as_list(costs), as_list(accs)
        plain: Sequence[Sequence[tuple[int, int, bool]]] = [
            [(ds[j], cs[j], bool(acs[j])) for j in range(lo, hi)]
            for lo, hi in itertools.pairwise(as_list(ptr))]
    else:
        plain = adj
    comp = components(plain)
    pred: list[list[tuple[int, int]]] = [[] for _ in plain]
    acc_in: dict[int, list[tuple[int, int]]] = {}
    for a, es in enumerate(plain):
        ca = comp[a]
        for b, c, acc in es:
            ac = (a, c)
            pred[b].append(ac)
            if acc and comp[b] == ca:
                got = acc_in.get(b)
                if got is None:
                    acc_in[b] = [ac]
                else:
                    got.append(ac)
    fars = [rb.far for rb in rbs]
    best: tuple[tuple[float, float], int, int, dict[int, int], dict[int, int]] | None = None
    for b in sorted(acc_in, key=lambda x: d0[x]):
        bound = math.inf if best is None else best[0][0]
        if min(w for _, w in acc_in[b]) > bound:
            continue
        dist, fpar, closed = _astar(plain, comp, b, bound, _heuristic(fars, tgts, tgts[b]))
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
        bwd, bpar = dijkstra(pred, sources, close, okb.__getitem__)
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
    to_a = chain(bpar, v)
    from_b = chain(fpar, v)[::-1]
    # walk v -> .. -> a -> b -> .. -> v
    marks = [False] * (len(to_a) - 1) + [True] + [False] * (len(from_b) - 1)
    return v, list(zip((to_a + from_b)[1:], marks, strict=True))


def _heuristic(fars: Sequence[list[list[float]]], tgts: Sequence[tuple[int, ...]],
               tb: tuple[int, ...]) -> Callable[[int], float]:
    """Return the consistent A* bound toward a node with targets ``tb``.

    Memoised per target tuple (nodes whose robots head for the same keys
    share it): ``sum_i fars[i][tgts[x][i]][tb[i]]``, summed in robot order.
    """
    hcache: dict[tuple[int, ...], float] = {}
    get = operator.getitem

    def h(x: int) -> float:
        tx = tgts[x]
        got = hcache.get(tx)
        if got is None:
            got = hcache[tx] = sum(map(get, map(get, fars, tx), tb))
        return got

    return h


def _astar(plain: Sequence[Sequence[tuple[int, int, bool]]], comp: Sequence[int], b: int,
           bound: float, h: Callable[[int], float],
           ) -> tuple[dict[int, int], dict[int, int], set[int]]:
    """Return distances, parents and closed nodes of A* from ``b`` in its component."""
    cb = comp[b]
    dist: dict[int, int] = {b: 0}
    fpar: dict[int, int] = {b: -1}
    closed: set[int] = set()
    heap: list[tuple[float, int, int]] = [(0.0, 0, b)]
    inf, known, push, pop = math.inf, dist.get, heapq.heappush, heapq.heappop
    while heap:
        f, g, u = pop(heap)
        if f > bound:
            break
        if u in closed:
            continue
        closed.add(u)
        for v, c, _ in plain[u]:
            ng = g + c
            if comp[v] == cb and ng < known(v, inf):
                fv = ng + h(v)
                if fv <= bound:
                    dist[v] = ng
                    fpar[v] = u
                    push(heap, (fv, ng, v))
    return dist, fpar, closed
