"""The planner's one module of plain graph searches (Python; every method uses these).

- :func:`reachable_nodes`, :func:`bfs_tree`, :func:`dijkstra_table`: over a
  robot's moves (a :class:`~ltlreact.ts.RobotTS`).
- :func:`dijkstra` and :func:`components` (iterative Tarjan): over
  integer-indexed adjacency lists whose entries start with ``(target, cost)``
  (the explored product of the product method, the abstract product of the
  key abstraction).

The compiled kernels of the methods have their own loops (numba cannot call
these); tests check that they find the same results.

>>> from ltlreact.ts import RobotTS
>>> ts = RobotTS.build("r", {0: [(1, 2)], 1: [(0, 2), (2, 1)], 2: [(1, 1)]},
...                    start=0, stay_cost=0, labels={})
>>> dijkstra_table(ts, 0), sorted(reachable_nodes(ts))
({0: 0, 1: 2, 2: 3}, [0, 1, 2])
>>> dijkstra([[(1, 2)], [(2, 1)], []], [(0, 0)], 10.0)
({0: 0, 1: 2, 2: 3}, {0: -1, 1: 0, 2: 1})
>>> components([[(1, 1)], [(0, 1)], []])
[0, 0, 1]
"""

from __future__ import annotations

import heapq
import itertools
import time
from collections import deque
from collections.abc import Callable, Mapping, Sequence
from typing import Any

from ltlreact.ts import Node, RobotTS

__all__ = ["SearchTimeout", "check_time", "reachable_nodes", "bfs_tree", "dijkstra_table",
           "dijkstra", "components", "chain", "MapMemo", "MAP_MEMO_SIZE"]

#: Entries a :class:`MapMemo` keeps (the oldest goes first).
MAP_MEMO_SIZE = 64


class MapMemo:
    """A bounded memo of start- or label-dependent tables of one move structure.

    The planner keeps one per move structure and kind in its
    :class:`~ltlreact.planner.cache.PlannerCache` (``cache.graph(ts, maker)``
    with a maker that returns a new, empty memo), so every table still
    belongs to the cache the caller owns; ``key`` must say everything else
    the table depends on.
    """

    __slots__ = ("data",)

    def __init__(self) -> None:
        self.data: dict[Any, Any] = {}

    def get(self, key: Any, make: Callable[[], Any]) -> Any:
        """Return the table of ``key``, made by ``make()`` on a miss."""
        got = self.data.get(key, self)
        if got is self:
            got = make()
            self.data[key] = got
            if len(self.data) > MAP_MEMO_SIZE:
                del self.data[next(iter(self.data))]
        return got


class SearchTimeout(Exception):
    """Internal: a search ran past its deadline (the caller raises PlannerLimit)."""


def check_time(deadline: float | None) -> None:
    """Raise :class:`SearchTimeout` when ``deadline`` (a :func:`time.monotonic` value) passed."""
    if deadline is not None and time.monotonic() > deadline:
        raise SearchTimeout


def reachable_nodes(ts: RobotTS, start: Node | None = None) -> frozenset[Node]:
    """Return the nodes ``ts`` can reach from ``start`` (default: its start)."""
    first = ts.start if start is None else start
    moves = ts.moves
    seen = {first}
    add = seen.add
    stack = [first]
    pop, push = stack.pop, stack.append
    while stack:
        for v, _ in moves[pop()]:
            if v not in seen:
                add(v)
                push(v)
    return frozenset(seen)


def bfs_tree(ts: RobotTS) -> dict[Node, tuple[int, Node | None]]:
    """Return ``node -> (fewest moves from the start, parent)`` (breadth-first)."""
    start = ts.start
    out: dict[Node, tuple[int, Node | None]] = {start: (0, None)}
    q = deque([start])
    while q:
        u = q.popleft()
        for v, _ in ts.moves[u]:
            if v not in out:
                out[v] = (out[u][0] + 1, u)
                q.append(v)
    return out


def dijkstra_table(ts: RobotTS, source: Node, *, reverse: bool = False) -> dict[Node, int]:
    """Return the cost of the cheapest path from ``source`` to every node (to it if ``reverse``)."""
    if reverse:
        preds: dict[Node, list[tuple[Node, int]]] = {n: [] for n in ts.moves}
        for u, succ in ts.moves.items():
            for v, c in succ:
                preds[v].append((u, c))
        adj: Mapping[Node, Any] = preds
    else:
        adj = ts.moves
    dist: dict[Node, int] = {source: 0}
    tie = itertools.count()
    heap: list[tuple[int, int, Node]] = [(0, next(tie), source)]
    done: set[Node] = set()
    while heap:
        d, _, u = heapq.heappop(heap)
        if u in done:
            continue
        done.add(u)
        for v, c in adj[u]:
            nd = d + c
            if nd < dist.get(v, nd + 1):
                dist[v] = nd
                heapq.heappush(heap, (nd, next(tie), v))
    return dist


def _everywhere(_: int) -> bool:
    return True


def dijkstra(adj: Sequence[Sequence[Sequence[Any]]], sources: Sequence[tuple[int, int]],
             bound: float, allowed: Callable[[int], bool] = _everywhere,
             deadline: float | None = None) -> tuple[dict[int, int], dict[int, int]]:
    """Return distances and parents (-1 at a source) of the nodes within ``bound``.

    ``adj[u]`` holds ``(v, cost, ...)`` entries; only nodes with ``allowed(v)``
    are entered (sources always). Raise :class:`SearchTimeout` past ``deadline``.
    """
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
        if deadline is not None and pops & 1023 == 0:
            check_time(deadline)
        for e in adj[u]:
            v = e[0]
            nd = d + e[1]
            if nd <= bound and nd < dist.get(v, nd + 1) and allowed(v):
                dist[v] = nd
                parent[v] = u
                heapq.heappush(heap, (nd, v))
    return dist, parent


def chain(parent: Mapping[int, int] | Sequence[int], v: int) -> list[int]:
    """Return ``v, parent[v], ..`` up to the node whose parent is -1."""
    out = [v]
    while parent[out[-1]] != -1:
        out.append(parent[out[-1]])
    return out


def components(succ: Sequence[Sequence[Sequence[Any]]]) -> list[int]:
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
        index[root] = low[root] = counter
        counter += 1
        stack.append(root)
        on[root] = 1
        # depth-first, each node with an iterator over its edges (where it resumes)
        work: list[tuple[int, Any]] = [(root, iter(succ[root]))]
        while work:
            u, edges = work[-1]
            for e in edges:
                v = e[0]
                if index[v] == -1:
                    index[v] = low[v] = counter
                    counter += 1
                    stack.append(v)
                    on[v] = 1
                    work.append((v, iter(succ[v])))
                    break
                if on[v] and index[v] < low[u]:
                    low[u] = index[v]
            else:
                work.pop()
                if work:
                    p = work[-1][0]
                    if low[u] < low[p]:
                        low[p] = low[u]
                if low[u] == index[u]:
                    while True:
                        w = stack.pop()
                        on[w] = 0
                        comp[w] = ncomp
                        if w == u:
                            break
                    ncomp += 1
    return comp
