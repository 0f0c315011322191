"""``gf-cover``'s stay-free case of several robots in plain Python (no numpy), for small instances.

:func:`solve_small` answers what :func:`~.solver.solve_gf` answers when every
stay is free, there are two robots or more and fewer than
``REDUCE_FREE_FROM`` conjuncts (MT*'s phi5 and Q0): per robot the BFS
rows from its start and its key cells, the key matrices ``D`` and ``E``,
Held-Karp from every root with the lexicographic value (moves, entry),
the superset minimum, the min-sum split (:func:`~.cover.combine_sum`) and
the walks entered at their least-entry cells. Each step is the loop of
the kernel it mirrors (:mod:`._kernels`: ``bfs_rows``, ``key_matrices``,
``held_karp``, ``held_karp_root``, ``held_karp_root_bits``,
``superset_min``) over lists, in the same order with the same tie-breaks,
so the plan is the one the numpy route returns
(tests/test_planner_gf_plain.py compares the two). Importing numpy costs
45-60 ms, more than a whole small plan in plain Python; past
:data:`PLAIN_MAX_WORK` (or on any other case) :func:`solve_small` returns
None and the numpy route plans.

May import what :mod:`ltlreact.planner.methods.gf_cover` may, but not numpy.
"""

from __future__ import annotations

import sys
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from ltlreact.errors import NoPlan, NotApplicable
from ltlreact.planner.cache import PlannerCache
from ltlreact.ts import Node, RobotTS

__all__ = ["GFSolution", "assemble", "combine_sum", "solve_small", "PLAIN_MAX_WORK",
           "PLAIN_MAX_WORK_LOADED", "REDUCE_FREE_FROM"]

#: Largest estimated work (BFS cell visits plus Held-Karp inner steps, summed over the
#: robots, :func:`_work`) planned here while the compiled kernels are not loaded. The
#: estimate is loose: measured (load 2), 116,652 units took 19-39 ms, 1.4 M 29 ms and
#: 6.4 M 123 ms plain, against 0.35 s and more for a fresh process's numpy import
#: and kernel load (the same instances took 3-15 ms once those are loaded).
#: MT*'s phi5 and Q0 on its 50x50 maps take at most about 120,000.
PLAIN_MAX_WORK = 2_000_000
#: ... and once the compiled kernels are loaded in the process (a long-running
#: manager re-planning): only small instances, where the numpy route's overhead
#: dominates.
PLAIN_MAX_WORK_LOADED = 400_000
_KERNELS = "ltlreact.planner.methods.gf_cover._kernels"
#: With this many conjuncts or more, :func:`~.solver.solve_gf` splits off each robot's
#: private conjuncts first (``solver.REDUCE_FREE_FROM`` is this value).
REDUCE_FREE_FROM = 9
#: The kernels' missing values: int64 tables, and int32 ones.
_INF = 1 << 60
_INF32 = 1 << 30
#: Key cells per robot the exact search takes (``graph.MAX_KEY_NODES``).
_MAX_KEYS = 40


@dataclass(frozen=True)
class GFSolution:
    """Per-robot paths of an optimal lasso, and what is proven about it."""

    prefix: tuple[tuple[Node, ...], ...]
    suffix: tuple[tuple[Node, ...], ...]
    prefix_optimal: bool
    case: str


def assemble(rbs: Sequence[Any], walks: Sequence[list[int]], entries: Sequence[int],
             zero: bool, case: str, L: int, *, proven: bool) -> GFSolution:
    """Return the lasso: each robot walks to its entry, waits, then repeats its walk.

    ``rbs`` are robots with ``nodes`` and ``path_from_start`` (a
    :class:`~.graph.GfRobot` or a :class:`PlainRobot`). Walks shorter than
    the joint cycle are padded with stays at the entry; with paid stays the
    cycle has ``L`` steps.
    """
    Lj = max([1] + [len(w) for w in walks if len(w) > 1])
    if not zero:
        if Lj > L:
            raise NotApplicable("internal: a walk is longer than the cycle")
        Lj = L
    K = max(entries)
    prefix: list[tuple[Node, ...]] = []
    suffix: list[tuple[Node, ...]] = []
    for rb, walk, e in zip(rbs, walks, entries, strict=True):
        c = walk[0]
        to = rb.path_from_start(c)
        if len(to) - 1 != e:
            raise NotApplicable("internal: entry distance mismatch")
        pos = to + [c] * (K + 1 - len(to))
        prefix.append(tuple(rb.nodes[i] for i in pos[:K]))
        cyc = walk + [c] * (Lj - len(walk)) if len(walk) > 1 else [c] * Lj
        suffix.append(tuple(rb.nodes[i] for i in cyc))
    return GFSolution(prefix=tuple(prefix), suffix=tuple(suffix), prefix_optimal=proven,
                      case=case)


class PlainGraph:
    """A robot's moves as integer adjacency lists (``MoveGraph`` without numpy), BFS memoised.

    ``ok`` is False when the moves are directed or their costs not uniform
    (the numpy route then says why).
    """

    def __init__(self, ts: RobotTS) -> None:
        self.nodes = list(ts.moves)
        index = self.index = {n: i for i, n in enumerate(self.nodes)}
        self.adj = [[index[v] for v, _ in ts.moves[n]] for n in self.nodes]
        costs = {c for out in ts.moves.values() for _, c in out}
        self.mu = next(iter(costs)) if len(costs) == 1 else 1
        fwd = Counter((u, v) for u, out in enumerate(self.adj) for v in out)
        self.ok = 0 not in costs and len(costs) <= 1 and all(
            fwd[(v, u)] == c for (u, v), c in fwd.items())
        self._rows: dict[int, tuple[list[int], list[int], list[int]]] = {}

    def tree(self, s: int) -> tuple[list[int], list[int], list[int]]:
        """Return BFS distances, parents toward ``s`` and the visit order (``bfs_rows``)."""
        got = self._rows.get(s)
        if got is None:
            n = len(self.nodes)
            dist = [-1] * n
            par = [-1] * n
            dist[s] = 0
            order = [s]
            adj = self.adj
            head = 0
            while head < len(order):
                u = order[head]
                head += 1
                du = dist[u] + 1
                for v in adj[u]:
                    if dist[v] < 0:
                        dist[v] = du
                        par[v] = u
                        order.append(v)
            if len(self._rows) >= 4096:
                self._rows.clear()
            got = self._rows[s] = (dist, par, order)
        return got


def key_cells(ts: RobotTS, conj: Sequence[frozenset[str]], index: dict[Node, int],
              ds: Any) -> tuple[list[int], list[int], bool]:
    """Return a robot's key cells, their conjunct masks and whether they are one-hot.

    A key cell is a labelled cell reachable from the start (``ds[i] >= 0``)
    that meets some conjunct (``ds``: distances from the start by cell number, a
    list or an array); its mask has bit ``j`` for conjunct ``j``.
    ``bits``: every key serves one conjunct and no two the same (Held-Karp
    then runs as a plain TSP); the keys are then ordered by mask, else by
    index. Shared by :class:`PlainRobot` and the numpy ``GfRobot``.
    """
    keys: list[int] = []
    masks: list[int] = []
    for n, lab in ts.labels.items():
        i = index[n]
        if ds[i] < 0:
            continue
        m = 0
        for j, d in enumerate(conj):
            if lab & d:
                m |= 1 << j
        if m:
            keys.append(i)
            masks.append(m)
    bits = all(m & (m - 1) == 0 for m in masks) and len(set(masks)) == len(masks)
    order = sorted(range(len(keys)), key=lambda i: (masks[i], keys[i]) if bits else keys[i])
    return [keys[i] for i in order], [masks[i] for i in order], bits


class PlainRobot:
    """One robot for one formula: key cells, masks, ``D``, ``E`` (``GfRobot`` without numpy)."""

    def __init__(self, ts: RobotTS, conj: Sequence[frozenset[str]], g: PlainGraph) -> None:
        self.ts = ts
        self.g = g
        self.nodes = g.nodes
        self.mu = g.mu
        self.start = g.index[ts.start]
        self.ds, self.ps, _ = g.tree(self.start)
        self.keys, self.masks, self.bits = key_cells(ts, conj, g.index, self.ds)
        trees = [g.tree(k) for k in self.keys]
        self.rows = [t[0] for t in trees]
        self.par = [t[1] for t in trees]
        self._order = [t[2] for t in trees]
        n = len(self.keys)
        self.D = [[self.rows[a][self.keys[b]] for b in range(n)] for a in range(n)]
        self.E = [[0] * n for _ in range(n)]
        for a in range(n):
            for b in range(a, n):
                self.E[a][b] = self.E[b][a] = self._on_path(a, b)[0]
        self.dsk = [self.ds[k] for k in self.keys]
        self.sh = max(1, (len(self.nodes) + 1).bit_length())

    def _on_path(self, a: int, b: int) -> tuple[int, int]:
        """Return the least ``(ds[c], c)`` over cells ``c`` on a shortest ``a``-``b`` path.

        The cells within ``D[a][b]`` of key ``a`` are a prefix of its BFS
        order, so only those are read (``key_matrices`` reads every cell).
        """
        ra, rb, ds = self.rows[a], self.rows[b], self.ds
        dab = self.D[a][b]
        best = (_INF, -1)
        for c in self._order[a]:
            d = ra[c]
            if d > dab:
                break
            if d + rb[c] == dab and ds[c] >= 0 and (ds[c], c) < best:
                best = (ds[c], c)
        return best

    def path(self, a: int, b: int) -> list[int]:
        """Return a shortest path of cell indices from ``a`` to ``b`` (one must be a key)."""
        if a == b:
            return [a]
        if b in self.keys:
            par = self.par[self.keys.index(b)]
            out = [a]
            while out[-1] != b:
                out.append(par[out[-1]])
            return out
        par = self.par[self.keys.index(a)]
        back = [b]
        while back[-1] != a:
            back.append(par[back[-1]])
        return back[::-1]

    def path_from_start(self, c: int) -> list[int]:
        back = [c]
        while back[-1] != self.start:
            back.append(self.ps[back[-1]])
        return back[::-1]

    def walk(self, key_cycle: Sequence[int], c: int) -> list[int]:
        """Return the closed walk entering at cell ``c`` then visiting ``key_cycle`` in order."""
        cells = [self.keys[x] for x in key_cycle]
        walk = self.path(c, cells[0])
        for x, y in zip(cells, cells[1:], strict=False):
            walk.extend(self.path(x, y)[1:])
        walk.extend(self.path(cells[-1], c)[1:])
        return walk[:-1] if len(walk) > 1 else walk


def _root_run(rb: PlainRobot, k: int, f: int, inf: int) -> list[list[int]]:
    """Return Held-Karp's table from root ``f`` (``held_karp_root[_bits]``; unwritten rows: inf)."""
    n, masks, D, E, sh = len(rb.keys), rb.masks, rb.D, rb.E, rb.sh
    big = 1 << sh
    H = [[inf] * n for _ in range(1 << k)]
    served = 0
    for mm in masks:
        served |= mm
    mf = masks[f]
    low = mf & -mf
    cols = [[(D[j][m], E[j][m]) for j in range(n)] for m in range(n)]
    if rb.bits:
        keyof = {mm: m for m, mm in enumerate(masks)}
        free = served & ~mf & ~(mf - 1)
    else:
        free = served & ~mf & ~(low - 1)
    X = 0
    while True:
        T = mf | X
        row = H[T]
        if rb.bits:
            if X == 0:
                row[f] = rb.dsk[f]
            xs = X
            while xs:
                bm = xs & -xs
                xs ^= bm
                m = keyof[bm]
                best = inf
                for h, (dj, e) in zip(H[T ^ bm], cols[m], strict=True):
                    en = h & (big - 1)
                    w = (((h >> sh) + dj) << sh) + (e if e < en else en)
                    if w < best:
                        best = w
                row[m] = best if best < inf else inf
        else:
            for m in range(n):
                mm = masks[m]
                best = inf
                if (mm & (low - 1)) == 0 and (mm & ~T) == 0:
                    base = T & ~mm
                    y = (mm - 1) & mm
                    while True:
                        P = base | y
                        if (P & mf) == mf:
                            for h, (dj, e) in zip(H[P], cols[m], strict=True):
                                en = h & (big - 1)
                                w = (((h >> sh) + dj) << sh) + (e if e < en else en)
                                if w < best:
                                    best = w
                        if y == 0:
                            break
                        y = (y - 1) & mm
                row[m] = best if best < inf else inf
            if X == 0:
                row[f] = rb.dsk[f]
        if X == free:
            break
        X = (X - free) & free
    return H


class PlainLex:
    """``tours.Lex(rb, k, full_only=False)`` over lists: per set, the least (moves, entry) walk."""

    def __init__(self, rb: PlainRobot, k: int) -> None:
        self.rb = rb
        self.k = k
        n = len(rb.keys)
        size = 1 << k
        sh = rb.sh
        finite = [x for r in rb.D for x in r if x >= 0]
        top = (n * (max(finite) if finite else 0) + 2) << sh
        self.inf = _INF32 if top < _INF32 else _INF
        best = [_INF] * size
        best_f = [-1] * size
        best_v = [-1] * size
        served = 0
        for mm in rb.masks:
            served |= mm
        big = 1 << sh
        H: list[list[int]] = []
        for f in range(n):   # held_karp: every key a root, each walk closed back to it
            H = _root_run(rb, k, f, self.inf)
            mf = rb.masks[f]
            low = mf & -mf
            free = served & ~mf & ~(low - 1)
            X = 0
            while True:
                S = mf | X
                for j, h in enumerate(H[S]):
                    if h >= self.inf:
                        continue
                    en = h & (big - 1)
                    e2 = rb.E[j][f] if rb.E[j][f] < en else en
                    v = (((h >> sh) + rb.D[j][f]) << sh) + e2
                    if v < best[S]:
                        best[S] = v
                        best_f[S] = f
                        best_v[S] = j
                if X == free:
                    break
                X = (X - free) & free
        self.H, self._root = H, n - 1
        best[0] = 0
        T = list(best)   # superset_min
        src = list(range(size))
        for b in range(k):
            bit = 1 << b
            for S in range(size):
                if S & bit:
                    continue
                if T[S | bit] < T[S]:
                    T[S] = T[S | bit]
                    src[S] = src[S | bit]
        self.best_f, self.best_v, self.T, self.src = best_f, best_v, T, src
        emask = (1 << sh) - 1
        self.t = [x >> sh if x < _INF else _INF for x in T]
        self.d = [x & emask if x < _INF else _INF for x in T]

    def tour(self, mask: int) -> list[int]:
        """Return the key indices of the walk recorded for ``mask``, in order (``Lex.tour``)."""
        m = self.src[mask]
        if m == 0:
            return []
        rb = self.rb
        f, v = self.best_f[m], self.best_v[m]
        if self._root != f:
            self.H, self._root = _root_run(rb, self.k, f, self.inf), f
        H, D, E, sh = self.H, rb.D, rb.E, rb.sh
        emask = (1 << sh) - 1
        mf = rb.masks[f]
        low = mf & -mf
        seq = [v]
        cur_s, cur = m, v
        while not (cur == f and cur_s == mf):
            h = H[cur_s][cur]
            mm = rb.masks[cur]
            base = cur_s & ~mm
            found = False
            y = (mm - 1) & mm
            while not found:
                prev = base | y
                if (prev & mf) == mf and (prev & (low - 1)) == 0:
                    for p, hp in enumerate(H[prev]):
                        if hp >= self.inf:
                            continue
                        if (((hp >> sh) + D[p][cur]) << sh) + min(hp & emask, E[p][cur]) == h:
                            seq.append(p)
                            cur_s, cur = prev, p
                            found = True
                            break
                if y == 0:
                    break
                y = (y - 1) & mm
            if not found:
                raise NotApplicable("internal: broken tour table")
        return seq[::-1]

    def entry_walk(self, mask: int) -> tuple[list[int], int]:
        """Return the walk of ``mask`` entered at its least-entry cell, and that entry.

        As :func:`~.tours.enter` on :meth:`tour`.
        """
        rb = self.rb
        tour = self.tour(mask)
        if not tour:
            return [rb.start], 0
        si = min(range(len(tour)), key=lambda i: rb.E[tour[i - 1]][tour[i]])
        a, b = tour[si - 1], tour[si]
        e, c = rb._on_path(a, b)
        if e != rb.E[a][b]:
            raise NotApplicable("internal: entry table mismatch")
        return rb.walk(tour[si:] + tour[:si], c), e


def combine_sum(tabs: Sequence[Any], full: int, k: int) -> list[int]:
    """Return the per-robot masks minimising (sum mu t, sum mu d) lexicographically.

    ``tabs``: per robot, a table with ``T``, ``t``, ``d`` per conjunct set
    (a :class:`~.tours.Lex`, a :class:`PlainLex`, or their projections) and
    its robot ``rb``; the min-sum subset convolution over them.
    """

    if len(tabs) == 1:  # one robot serves everything: no convolution
        if tabs[0].T[full] >= _INF:
            raise NoPlan("the robots cannot jointly serve every conjunct")
        return [full]
    big2 = sum(int(t.rb.mu) * len(t.rb.nodes) for t in tabs) + 1
    size = 1 << k
    inf = 1 << 62
    G = [0 if m == 0 else inf for m in range(size)]
    choice: list[list[int]] = []
    for tb in tabs:
        mu = int(tb.rb.mu)
        val = [inf if tb.T[s] >= _INF else mu * int(tb.t[s]) * big2 + mu * int(tb.d[s])
               for s in range(size)]
        NG = [inf] * size
        ch = [0] * size
        for m in range(size):
            s = m
            best, arg = inf, 0
            while True:
                a = G[m & ~s]
                b = val[s]
                if a < inf and b < inf and a + b < best:
                    best, arg = a + b, s
                if s == 0:
                    break
                s = (s - 1) & m
            NG[m] = best
            ch[m] = arg
        G = NG
        choice.append(ch)
    if G[full] >= inf:
        raise NoPlan("the robots cannot jointly serve every conjunct")
    sets: list[int] = []
    m = full
    for ch in reversed(choice):
        sets.append(ch[m])
        m &= ~ch[m]
    return sets[::-1]


def _work(g: PlainGraph, ts: RobotTS, conj: Sequence[frozenset[str]]) -> int:
    """Return an upper estimate of one robot's steps: BFS rows, then Held-Karp from every root."""
    keys = sum(1 for lab in ts.labels.values() if any(lab & d for d in conj))
    return len(g.nodes) * (1 + keys) + keys ** 3 * (1 << len(conj)) * 2


def solve_small(robots: Sequence[RobotTS], conj: Sequence[frozenset[str]],
                cache: PlannerCache) -> GFSolution | None:
    """Return :func:`~.solver.solve_gf`'s plan for a small stay-free instance, or None.

    None (the numpy route plans, and raises what it raises) unless every
    stay is free, there are two robots or more, fewer than
    :data:`REDUCE_FREE_FROM` conjuncts, the moves are undirected with one
    cost, at most 40 key cells per robot, every conjunct is served, and the
    estimated work is at most :data:`PLAIN_MAX_WORK` (:data:`PLAIN_MAX_WORK_LOADED`
    once the compiled kernels are loaded in this process).
    """
    k = len(conj)
    if len(robots) < 2 or k >= REDUCE_FREE_FROM or any(r.stay_cost != 0 for r in robots):
        return None
    graphs = [cache.graph(r, PlainGraph) for r in robots]
    limit = PLAIN_MAX_WORK_LOADED if _KERNELS in sys.modules else PLAIN_MAX_WORK
    if not all(g.ok for g in graphs) or sum(
            _work(g, r, conj) for g, r in zip(graphs, robots, strict=True)) > limit:
        return None
    rbs = [PlainRobot(r, conj, g) for r, g in zip(robots, graphs, strict=True)]
    served = 0
    for rb in rbs:
        if len(rb.keys) > _MAX_KEYS:
            return None
        for m in rb.masks:
            served |= m
    full = (1 << k) - 1
    if served != full:
        return None
    tabs = [PlainLex(rb, k) for rb in rbs]
    sets = combine_sum(tabs, full, k)  # type: ignore[arg-type]
    walks, entries = zip(*(tb.entry_walk(s) for tb, s in zip(tabs, sets, strict=True)),
                         strict=True)
    return assemble(rbs, list(walks), list(entries), True, "stay-free", 1, proven=True)
