"""Caches for re-planning: Büchi translations and single-robot shortest-path tables.

The manager re-plans a group whenever a sensor changes and mostly asks for
formulas it has seen before, from robots on the same maps. A
:class:`PlannerCache` keeps the translated automata (keyed by formula) and
Dijkstra tables of single robots (keyed by the robot's move structure and
the source node, so ``RobotTS.with_start`` copies share them). Both are
bounded LRU maps; :data:`DEFAULT_CACHE` is the one :func:`ltlreact.planner.plan`
uses unless given another.

>>> from ltlreact.ts import RobotTS
>>> ts = RobotTS.build("r", {0: [(1, 2)], 1: [(0, 2), (2, 1)], 2: [(1, 1)]},
...                    start=0, stay_cost=0, labels={})
>>> c = PlannerCache()
>>> dict(c.distances(ts, 0))
{0: 0, 1: 2, 2: 3}
>>> _ = c.distances(ts.with_start(2), 0); c.hits["distances"]
1
"""

from __future__ import annotations

import heapq
import itertools
from collections import OrderedDict
from collections.abc import Mapping
from types import MappingProxyType
from typing import Any

from ltlreact.logic import spot_adapter
from ltlreact.logic.buchi import Buchi
from ltlreact.ts import Node, RobotTS

__all__ = ["PlannerCache", "DEFAULT_CACHE", "dijkstra_table"]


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


class PlannerCache:
    """Bounded LRU caches of translations and shortest-path tables."""

    def __init__(self, *, max_formulas: int = 256, max_tables: int = 4096) -> None:
        self.max_formulas = max_formulas
        self.max_tables = max_tables
        self._buchi: OrderedDict[tuple[str, float | None], Buchi] = OrderedDict()
        # id(moves) -> (moves kept alive so the id is not reused, {(source, rev): table})
        self._tables: OrderedDict[tuple[int, Node, bool],
                                  tuple[Mapping[Node, Any], Mapping[Node, int]]] = OrderedDict()
        self.hits = {"translate": 0, "distances": 0}
        self.misses = {"translate": 0, "distances": 0}

    def translate(self, formula: str, *, timeout: float | None = 60.0) -> Buchi:
        """Return the Büchi automaton of ``formula`` (Spot's, via the adapter), cached."""
        key = (formula, timeout)
        got = self._buchi.get(key)
        if got is not None:
            self.hits["translate"] += 1
            self._buchi.move_to_end(key)
            return got
        self.misses["translate"] += 1
        got = spot_adapter.translate(formula, timeout=timeout)
        self._buchi[key] = got
        if len(self._buchi) > self.max_formulas:
            self._buchi.popitem(last=False)
        return got

    def distances(self, ts: RobotTS, source: Node, *, reverse: bool = False) -> Mapping[Node, int]:
        """Return ``dijkstra_table(ts, source, reverse=reverse)`` as a read-only mapping, cached."""
        key = (id(ts.moves), source, reverse)
        got = self._tables.get(key)
        if got is not None and got[0] is ts.moves:
            self.hits["distances"] += 1
            self._tables.move_to_end(key)
            return got[1]
        self.misses["distances"] += 1
        table = MappingProxyType(dijkstra_table(ts, source, reverse=reverse))
        self._tables[key] = (ts.moves, table)
        if len(self._tables) > self.max_tables:
            self._tables.popitem(last=False)
        return table

    def clear(self) -> None:
        """Forget every cached result."""
        self._buchi.clear()
        self._tables.clear()


#: The cache :func:`ltlreact.planner.plan` uses by default.
DEFAULT_CACHE = PlannerCache()
