"""``gf-cover``'s view of the robots: move graphs (CSR, BFS rows) and key cells.

:class:`MoveGraph` depends only on a move structure, so a
:class:`~ltlreact.planner.cache.PlannerCache` keeps it (with the tables of
:mod:`.tours` that do not depend on the start) for later re-plans;
:class:`GfRobot` is one robot at its start for one formula.
"""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from ltlreact.errors import NotApplicable
from ltlreact.planner.cache import PlannerCache
from ltlreact.planner.methods import kernels
from ltlreact.planner.methods.gf_cover.plain import key_cells
from ltlreact.ts import RobotTS

__all__ = ["MAX_CONJUNCTS", "MAX_KEY_NODES", "MAX_PATH_TABLE", "INF", "INF32", "MoveGraph",
           "GfRobot", "OutOfReach"]


class OutOfReach(NotApplicable):
    """The exact search applies but is out of reach (its size, or the planner's deadline).

    :class:`~ltlreact.planner.methods.gf_cover.GfCoverMethod` then plans with
    :mod:`.bounded` (the best plan found, with a proven lower bound) instead
    of giving the formula to the automaton route.
    """

#: Largest number of conjuncts handled (the DP is over 2^k subsets).
MAX_CONJUNCTS = 20
#: Largest number of key cells per robot.
MAX_KEY_NODES = 40
#: Largest number of int32 entries in the live rows of the first-key x set x
#: last-key path table behind the stay-paid prefix proof of several robots
#: (2^25 entries: 128 MiB; rows of walks that cannot close within the cycle
#: bound are not stored). Past it the prefix is the best found, and the plan
#: says so.
MAX_PATH_TABLE = 1 << 25
INF = np.int64(1) << np.int64(60)
INF32 = 1 << 30


class MoveGraph:
    """A robot's move structure in CSR form, with memoised BFS rows and start-free tables.

    Kept per move structure by :meth:`~ltlreact.planner.cache.PlannerCache.graph`.
    """

    def __init__(self, ts: RobotTS) -> None:
        self.nodes = list(ts.moves)
        index = self.index = {n: i for i, n in enumerate(self.nodes)}
        succ = [ts.moves[n] for n in self.nodes]
        costs = {c for out in succ for _, c in out}
        if len(costs) > 1 or 0 in costs:
            raise NotApplicable("non-uniform or zero move costs")
        self.mu = costs.pop() if costs else 1
        self.indices = np.fromiter((index[v] for out in succ for v, _ in out), dtype=np.int32)
        deg = np.fromiter((len(out) for out in succ), dtype=np.int32, count=len(succ))
        self.indptr = np.zeros(len(succ) + 1, dtype=np.int32)
        np.cumsum(deg, out=self.indptr[1:])
        # undirected: the edge multiset equals its reverse
        src = np.repeat(np.arange(len(succ), dtype=np.int64), deg)
        n = np.int64(len(succ))
        fwd = np.sort(src * n + self.indices)
        if not np.array_equal(fwd, np.sort(self.indices.astype(np.int64) * n + src)):
            raise NotApplicable("directed moves")
        self._rows: dict[int, tuple[np.ndarray, np.ndarray]] = {}
        #: start-independent tables by kind (tour lengths, path tables), a few, newest last
        self._stores: dict[str, OrderedDict[tuple[Any, ...], Any]] = {
            kind: OrderedDict() for kind in _MAX_TABLES}
        self._bytes: dict[tuple[Any, ...], int] = {}
        #: the last answers of the min-max searches, by question kind: only the order in
        #: which :func:`~.cover.least` probes (the answer does not depend on them)
        self.hints: dict[tuple[Any, ...], int] = {}

    def memo(self, key: tuple[Any, ...], make: Callable[[], Any]) -> Any:
        """Return the table ``make()`` computes, kept under ``key`` for later re-plans.

        Tour lengths and path tables do not depend on the robot's start, so
        a re-plan from another cell reuses them. Path tables (``key[0] ==
        "H"``, one per cycle bound, tens of MiB) are kept apart from the
        tour lengths (a few MiB each) and from the least cycles (``"L"``,
        numbers), so a run of re-plans with new cycle bounds does not push
        out the tour lengths: at most :data:`_MAX_TABLES` of each kind, and
        :data:`_MAX_TABLE_BYTES` in all.
        """
        kind = _KIND.get(key[0], "lengths")
        store = self._stores[kind]
        got = store.get(key)
        if got is None:
            got = store[key] = make()
            self._bytes[key] = _nbytes(got)
            while len(store) > 1 and (len(store) > _MAX_TABLES[kind]
                                      or sum(self._bytes.values()) > _MAX_TABLE_BYTES):
                old, _ = store.popitem(last=False)
                del self._bytes[old]
        else:
            store.move_to_end(key)
        return got

    def trees(self, srcs: Sequence[int]) -> list[tuple[np.ndarray, np.ndarray]]:
        """Return (distances, parents toward the source) from every source, memoised."""
        todo = sorted({s for s in srcs if s not in self._rows})
        if todo:
            if len(self._rows) + len(todo) > 4096:
                self._rows.clear()
            dist, par = kernels("gf_cover").bfs_rows(self.indptr, self.indices,
                                            np.asarray(todo, dtype=np.int32))
            for i, s in enumerate(todo):
                self._rows[s] = (dist[i], par[i])
        return [self._rows[s] for s in srcs]


#: Start-independent tables kept per move structure, at most this many of each kind ...
_MAX_TABLES = {"lengths": 32, "paths": 32, "answers": 1024}
#: ... the kind of a table by the first item of its key ...
_KIND = {"H": "paths", "L": "answers"}
#: ... and of at most this many bytes of arrays in all.
_MAX_TABLE_BYTES = 512 << 20


def _nbytes(obj: Any) -> int:
    """Return the bytes of the numpy arrays in a kept table (arrays, tuples, Tour)."""
    if isinstance(obj, np.ndarray):
        return int(obj.nbytes)
    if isinstance(obj, tuple):
        return sum(_nbytes(x) for x in obj)
    if isinstance(getattr(obj, "H", None), np.ndarray):  # a Tour
        return int(obj.H.nbytes)
    return 0


class GfRobot:
    """Integer-indexed view of one robot for the solver: key cells, masks, distances."""

    def __init__(self, ts: RobotTS, conj: Sequence[frozenset[str]], cache: PlannerCache, *,
                 max_keys: int | None = MAX_KEY_NODES) -> None:
        self.ts = ts
        g = cache.graph(ts, MoveGraph)
        self.g = g
        self.nodes = g.nodes
        self.mu = g.mu
        if ts.stay_cost not in (0, self.mu):
            raise NotApplicable("stay cost neither 0 nor the move cost")
        self.start = g.index[ts.start]
        (self.ds, self.ps), = g.trees([self.start])
        self.keys, self.masks, self.bits = key_cells(ts, conj, g.index, self.ds)
        if max_keys is not None and len(self.keys) > max_keys:
            raise OutOfReach("too many key cells")
        self.masks_a = np.asarray(self.masks, dtype=np.int64)
        trees = g.trees(self.keys)
        self.par = [p for _, p in trees]
        n = len(self.keys)
        cells = len(self.nodes)
        self.rows = (np.stack([d for d, _ in trees]) if n
                     else np.zeros((0, cells), dtype=np.int32))
        keys_a = np.asarray(self.keys, dtype=np.int64)
        self.D, self.E = kernels("gf_cover").key_matrices(self.rows, keys_a, self.ds)
        self.dsk = self.ds[keys_a].astype(np.int64) if n else np.zeros(0, dtype=np.int64)
        self.sh = np.int64(max(1, (cells + 1).bit_length()))  # entries < 2^sh
        #: robots with equal signatures share every length-only table
        self.signature = (id(g), tuple(self.keys), tuple(self.masks))

    def path(self, a: int, b: int) -> list[int]:
        """Return a shortest path of cell indices from ``a`` to ``b`` (one must be a key)."""
        if a == b:
            return [a]
        if b in self.keys:
            par = self.par[self.keys.index(b)]
            out = [a]
            while out[-1] != b:
                out.append(int(par[out[-1]]))
            return out
        par = self.par[self.keys.index(a)]
        back = [b]
        while back[-1] != a:
            back.append(int(par[back[-1]]))
        return back[::-1]

    def path_from_start(self, c: int) -> list[int]:
        back = [c]
        while back[-1] != self.start:
            back.append(int(self.ps[back[-1]]))
        return back[::-1]

    def walk(self, key_cycle: Sequence[int], c: int) -> list[int]:
        """Return the closed walk entering at cell ``c`` then visiting ``key_cycle`` in order.

        ``c`` lies on a shortest path between the last and the first key
        (or is the only key). The walk starts at ``c`` and omits the return.
        """
        cells = [self.keys[x] for x in key_cycle]
        walk = self.path(c, cells[0])
        for x, y in zip(cells, cells[1:], strict=False):
            walk.extend(self.path(x, y)[1:])
        walk.extend(self.path(cells[-1], c)[1:])
        return walk[:-1] if len(walk) > 1 else walk
