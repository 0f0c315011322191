"""The key abstraction of one group: key robots, hold relations, macro edges (Python).

Definitions and the proof of exactness: :mod:`ltlreact.planner.methods.keys`
and docs/planning.md ("Why the key abstraction is exact"). :class:`Expander`
is the plain-Python reference of the macro edges; the compiled search reads
the same options and hold plans as flat tables (:mod:`.compiled`).
"""

from __future__ import annotations

import itertools
import math
import operator
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Union

from ltlreact.errors import NotApplicable
from ltlreact.logic.buchi import Buchi, guard_holds
from ltlreact.planner.cache import PlannerCache
from ltlreact.planner.graphs import MapMemo, bfs_tree, reachable_nodes
from ltlreact.ts import Node, RobotTS

if TYPE_CHECKING:
    from array import array

    import numpy as np
    import numpy.typing as npt

__all__ = ["start_tree", "StartTree", "Pos", "Rel", "Opt", "Key", "Pay", "KeyRobot", "Holds",
           "Expander", "AbstractGraph", "Column", "Move", "Moves", "Group", "StateLimit",
           "ViaMemo", "Stepper", "advance", "pending_moves", "as_list", "kept", "first_least"]

#: A column of the abstract graph: a list (the plain-Python search, which never imports
#: numpy), an ``array('q')`` (the C kernel, which does not either) or an int64 numpy
#: array (the numba kernels).
Column = Union[list[int], "array[int]", "npt.NDArray[np.int64]"]


def as_list(col: Column) -> list[int]:
    """Return ``col`` as a list of Python ints (an array's ``tolist()``, a list itself)."""
    return col if isinstance(col, list) else col.tolist()


class Stepper:
    """The automaton's steps on joint letters, memoised (``Product.step`` without the product).

    The letters the abstraction reads are unions of one robot label each, so
    the cubes the product method prunes (no such letter meets them) never
    hold on them: the answers are the product's.
    """

    def __init__(self, buchi: Buchi) -> None:
        self.buchi = buchi
        self._step: dict[tuple[int, frozenset[str]], tuple[tuple[int, bool], ...]] = {}

    def step(self, q: int, letter: frozenset[str]) -> tuple[tuple[int, bool], ...]:
        """Return ``(q', accepting)`` for each transition of ``q`` enabled by ``letter``."""
        key = (q, letter)
        got = self._step.get(key)
        if got is None:
            merged: dict[int, bool] = {}
            for e in self.buchi.edges[q]:
                if guard_holds(e.guard, letter):
                    merged[e.dst] = merged.get(e.dst, False) or e.accepting
            got = tuple(merged.items())
            self._step[key] = got
        return got


def _search_memo(_: RobotTS) -> MapMemo:
    return MapMemo()


#: Test switch: False runs :meth:`KeyRobot._search` in Python even where the C kernel is built.
C_PATHS = True

#: a robot's cells as ints: id of each cell, the cells by id, neighbours by id (CSR, in
#: the order of the moves)
IntGraph = tuple[dict[Node, int], list[Node], "array[int]", "array[int]"]


def _int_graph(ts: RobotTS) -> IntGraph | None:
    """Return ``ts``'s cells numbered in the order of its moves (None: a move leaves them)."""
    from array import array

    cells = list(ts.moves)
    ids = {c: i for i, c in enumerate(cells)}
    try:
        nbr = array("q", [ids[v] for succ in ts.moves.values() for v, _ in succ])
    except KeyError:
        return None
    ptr = array("q", [0]) * (len(cells) + 1)
    total = 0
    for i, succ in enumerate(ts.moves.values()):
        total += len(succ)
        ptr[i + 1] = total
    return ids, cells, ptr, nbr


def _c_searches(ts: RobotTS, targets: frozenset[Node], sources: list[Node],
                cache: PlannerCache | None) -> list[list[tuple[Node, int, list[Node]]]] | None:
    """Return :meth:`KeyRobot._search` of every source by the C kernel (None: not built)."""
    from array import array

    from ltlreact.planner.methods.keys import native  # it imports this module

    ck = native.CKEYS
    if ck is None:
        return None
    g = cache.graph(ts, _int_graph) if cache is not None else _int_graph(ts)
    if g is None:
        return None
    ids, cells, ptr, nbr = g
    is_target = bytearray(len(cells))
    for t in targets:
        is_target[ids[t]] = 1
    rp, rc, rh, pp, pc = ck.key_paths(ptr, nbr, is_target, array("q", [ids[c] for c in sources]))
    res_ptr, res_cell, res_hops, path_ptr = rp.tolist(), rc.tolist(), rh.tolist(), pp.tolist()
    path = [cells[x] for x in pc.tolist()]
    return [[(cells[res_cell[r]], res_hops[r], path[path_ptr[r]:path_ptr[r + 1]])
             for r in range(res_ptr[k], res_ptr[k + 1])] for k in range(len(sources))]


class StartTree:
    """:func:`~ltlreact.planner.graphs.bfs_tree` of a robot, from the C kernel's columns."""

    def __init__(self, g: IntGraph, dist: array[int], par: array[int]) -> None:
        self._ids, self._cells = g[0], g[1]
        self._dist, self._par = dist, par

    def __getitem__(self, node: Node) -> tuple[int, Node | None]:
        """Return ``(fewest moves from the start, parent)`` of ``node`` (KeyError: unreached)."""
        i = self._ids[node]
        d = self._dist[i]
        if d < 0:
            raise KeyError(node)
        p = self._par[i]
        return d, (None if p < 0 else self._cells[p])


def start_tree(ts: RobotTS, cache: PlannerCache | None = None,
               ) -> Mapping[Node, tuple[int, Node | None]] | StartTree:
    """Return :func:`~ltlreact.planner.graphs.bfs_tree` of ``ts`` (by the C kernel when built)."""
    from ltlreact.planner.methods.keys import native  # it imports this module

    ck = native.CKEYS
    g = None
    if ck is not None and C_PATHS:
        g = cache.graph(ts, _int_graph) if cache is not None else _int_graph(ts)
    if g is None or ck is None:
        return bfs_tree(ts)
    dist, par = ck.bfs(g[2], g[3], g[0][ts.start])
    return StartTree(g, dist, par)


class StateLimit(Exception):
    """Internal: more than ``max_states`` abstract states."""


Pos = int | tuple[int, int]   # key index, or (to key, hops left)
Rel = dict[int, tuple[bool, int]]   # q' -> (accepting, witness hold length)


class KeyRobot:
    """Key cells, hops and shortest non-key paths of one robot."""

    def __init__(self, ts: RobotTS, aps: frozenset[str], memo: ViaMemo | None = None,
                 cache: PlannerCache | None = None) -> None:
        if ts.stay_cost != 0:
            raise NotApplicable(f"robot {ts.name} pays for stays")
        costs = (cache.graph(ts, _move_costs) if cache is not None else _move_costs(ts))
        if len(costs) > 1 or 0 in costs:
            raise NotApplicable(f"robot {ts.name} has non-uniform or zero move costs")
        self.mu = next(iter(costs)) if costs else 1
        self.ts = ts
        reach = cache.reachable(ts) if cache is not None else reachable_nodes(ts)
        cells = [ts.start] + sorted((n for n, lab in ts.labels.items()
                                     if lab & aps and n != ts.start and n in reach), key=repr)
        self.cells: list[Node] = cells
        self.index = {c: i for i, c in enumerate(cells)}
        self.lab = [ts.label(c) & aps for c in cells]
        # an unlabelled start is left for good: it is a plain cell for every path, so an
        # abstract edge on which the robot leaves it lies on no cycle
        self.targets = {c for i, c in enumerate(cells) if i or self.lab[0]}
        self.leaves_start = not self.lab[0]
        # robots on the same map with the same key cells share their searches (and with a
        # cache, so do later calls: the searches depend on the moves and the key cells only)
        memo = [] if memo is None else memo
        targets = frozenset(self.targets)
        for moves, tg, found in memo:
            if tg == targets and (moves is ts.moves or moves == ts.moves):
                self._found = found
                break
        else:
            self._found = ({} if cache is None
                           else cache.graph(ts, _search_memo).get(targets, dict))
            memo.append((ts.moves, targets, self._found))
        missing = [c for c in cells if c not in self._found]
        if missing and C_PATHS:   # every search at once in C, when the kernel is built
            got = _c_searches(ts, targets, missing, cache)
            if got is not None:
                self._found.update(zip(missing, got, strict=True))
        self.hops: list[list[int]] = []
        self.via: list[list[tuple[int, int]]] = []
        self.paths: dict[tuple[int, int], list[Node]] = {}
        for k, c in enumerate(cells):
            hops = sorted({self.index[v] for v, _ in ts.moves[c] if v in self.targets})
            self.hops.append(hops)
            self.via.append(self._via(k, c))
        #: ``far[k][k2]``: least cost from key ``k`` to key ``k2`` (a consistent A* bound).
        self.far = _key_distances(len(cells), self.mu, self.hops, self.via)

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
        """Return ``(cell, hops, path)`` of the nearest targets via >= 1 non-target cell.

        Breadth-first, one level at a time (the order of a FIFO queue).
        """
        moves, targets = self.ts.moves, self.targets
        par: dict[Node, Node] = {}
        level: list[Node] = []
        for v, _ in moves[c]:
            if v not in targets and v not in par:
                par[v] = c
                level.append(v)
        out: list[tuple[Node, int, list[Node]]] = []
        found: set[Node] = set()
        d = 1
        while level:
            nxt: list[Node] = []
            for u in level:
                for v, _ in moves[u]:
                    if v in targets:
                        if v not in found:
                            found.add(v)
                            path = [v, u]
                            while path[-1] != c:
                                path.append(par[path[-1]])
                            out.append((v, d + 1, path[::-1]))
                    elif v not in par:
                        par[v] = u
                        nxt.append(v)
            level = nxt
            d += 1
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


def _move_costs(ts: RobotTS) -> frozenset[int]:
    return frozenset(c for succ in ts.moves.values() for _, c in succ)


#: per map and key-cell set: cell -> its :meth:`KeyRobot._search`
Found = dict[Node, list[tuple[Node, int, list[Node]]]]
ViaMemo = list[tuple[Mapping[Node, Any], frozenset[Node], Found]]


def _key_distances(n: int, mu: int, hops: list[list[int]], via: list[list[tuple[int, int]]],
                   ) -> list[list[float]]:
    """Return the least cost between every two keys over hops and stretches (Floyd-Warshall)."""
    inf = math.inf
    far = [[0.0 if a == b else inf for b in range(n)] for a in range(n)]
    for a in range(n):
        for b in hops[a]:
            far[a][b] = min(far[a][b], mu)
        for b, h in via[a]:
            far[a][b] = min(far[a][b], mu * h)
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
    return far


class Holds:
    """Relations of the Büchi automaton over ``sigma^t`` (eventually periodic), memoised."""

    def __init__(self, product: Stepper) -> None:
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
            s, a = self.seq(q, letter)
            n, per = len(s), len(s) - a
            for t in range(1, rmax):   # at(q, letter, t), inlined
                for q2, acc in (s[t - 1] if t <= n else s[a + (t - 1 - a) % per]):
                    dom = lng.get(q2)
                    if dom is None or (acc and not dom[0]):
                        got.append((q2, acc, t, False))
            self._targets[key] = got
        return got

    def long(self, q: int, letter: frozenset[str], j: int) -> Rel:
        """Return ``union_{t >= j} M_t`` from ``q`` with the least witness ``t``."""
        s, a = self.seq(q, letter)
        out: Rel = {}
        n, per = len(s), len(s) - a
        last = max(j, n) + per
        for t in range(j, last + 1):   # at(q, letter, t), inlined
            for q2, acc in (s[t - 1] if t <= n else s[a + (t - 1 - a) % per]):
                old = out.get(q2)
                if old is None or (acc and not old[0]):
                    out[q2] = (acc, t)
        return out


def kept(merged: Mapping[int, int], edge: int) -> bool:
    """Return whether edge ``edge`` of :meth:`Expander.edges` is kept (not dominated).

    Accepting edges (odd) are; a plain one is unless an accepting edge to the
    same node costs no more.
    """
    if edge & 1:
        return True
    dom = merged.get(edge | 1)
    return dom is None or dom > merged[edge]


def first_least(keys: list[int], costs: list[int]) -> dict[int, int]:
    """Return ``key -> least cost`` over the pairs, the keys in order of first appearance.

    One ``dict`` of the pairs (each key in its first place, with its last
    cost), then, only where a key repeats, its least cost set again.
    """
    merged = dict(zip(keys, costs, strict=True))
    if len(merged) != len(keys):
        for key, cost in zip(keys, costs, strict=True):
            if cost < merged[key]:
                merged[key] = cost
    return merged


def _can_end(o: Opt, want: Pos) -> bool:
    """Return whether option ``o`` can end its hold at ``want`` (long or short)."""
    x, _, _, ready = o
    if ready == want or x == want:
        return True
    return (not isinstance(x, int) and not isinstance(want, int) and x[0] == want[0]
            and want[1] <= x[1])


def advance(p: Pos, t: int) -> Pos:
    if isinstance(p, int):
        return p
    k2, r = p
    return (k2, max(1, r - t))


Opt = tuple[Pos, int, int, Pos]  # position, cost, hops left (0: at a key), when ready
Key = tuple[tuple[Pos, ...], int]   # abstract node: positions, Büchi state
Pay = tuple[tuple[Pos, ...], int]   # positions right after the step, hold length
#: one joint step: positions right after it, its cost, the hold bound, positions once
#: ready (both position tuples packed, :meth:`Expander.encode`)
Move = tuple[int, int, int, int]
#: a :meth:`Expander.steps` row's moves with their columns (:meth:`Expander.moves`)
Moves = tuple[list[int], list[int], list[int], frozenset[int]]
#: one label group's options as columns (:meth:`Expander.columns`)
Group = tuple[tuple[int, ...], tuple[int, ...], tuple[int, ...]]
#: one robot's option with its positions as its bits of :meth:`Expander.encode`
Coded = tuple[int, int, int, int]


class Expander:
    """The macro edges out of one abstract node (the reference, in plain Python)."""

    def __init__(self, rbs: Sequence[KeyRobot], product: Stepper, holds: Holds) -> None:
        self.rbs = rbs
        self.product = product
        self.holds = holds
        self._opts: list[dict[Pos, tuple[tuple[frozenset[str], tuple[Opt, ...]], ...]]] = [
            {} for _ in rbs]
        self._steps: dict[tuple[Pos, ...], list[list[Any]]] = {}
        self._prefix: dict[tuple[Pos, ...], list[tuple[frozenset[str], tuple[Any, ...],
                                                        tuple[Any, ...]]]] = {}
        self._early: dict[tuple[int, int], int] = {}
        self._enabled: dict[tuple[int, frozenset[str]], bool] = {}
        self._kinds: dict[tuple[int, frozenset[str], frozenset[int]], tuple[int, Any]] = {}
        self._coded: list[dict[Pos, tuple[tuple[Coded, ...], ...]]] = [{} for _ in rbs]
        self._cols: list[dict[Pos, tuple[Group, ...]]] = [{} for _ in rbs]
        # a position tuple is one int: robot i's position number in bits off[i] .. (the
        # positions of a robot: its keys, then (k2, r) for every hop count of a stretch)
        self._plist: list[list[Pos]] = []
        self._pid: list[dict[Pos, int]] = []
        self._off: list[int] = []
        self._mask: list[int] = []
        off = 0
        for rb in rbs:
            top: dict[int, int] = {}
            for vs in rb.via:
                for k2, h in vs:
                    top[k2] = max(top.get(k2, 0), h - 1)
            ps: list[Pos] = list(range(len(rb.cells)))
            ps += [(k2, r) for k2 in sorted(top) for r in range(1, top[k2] + 1)]
            self._plist.append(ps)
            self._pid.append({p: j for j, p in enumerate(ps)})
            self._off.append(off)
            self._mask.append((1 << max(1, len(ps).bit_length())) - 1)
            off += max(1, len(ps).bit_length())
        #: :meth:`edges` names a node by the int ``cfg * nq + q`` (:meth:`code`), ``cfg``
        #: its positions packed (:meth:`encode`): ints hash and add faster than tuples
        self.nq = max(1, product.buchi.num_states)

    def encode(self, cfg: tuple[Pos, ...]) -> int:
        """Return the position tuple ``cfg`` packed into one int (:meth:`decode` inverts it)."""
        return sum(pid[p] << o for pid, p, o in zip(self._pid, cfg, self._off, strict=True))

    def decode(self, c: int) -> tuple[Pos, ...]:
        """Return the position tuple packed in ``c``."""
        return tuple(ps[(c >> o) & m] for ps, o, m in zip(self._plist, self._off, self._mask,
                                                           strict=True))

    def code(self, key: Key) -> int:
        """Return the int naming node ``key`` in :meth:`edges`' answers."""
        return self.encode(key[0]) * self.nq + key[1]

    def key(self, code: int) -> Key:
        """Return the node named ``code`` (the inverse of :meth:`code`)."""
        c, q = divmod(code, self.nq)
        return self.decode(c), q

    def coded(self, i: int, p: Pos) -> tuple[tuple[Coded, ...], ...]:
        """Return :meth:`options` of robot ``i`` at ``p`` with positions packed for robot ``i``.

        Per label group, in order: its options ``(position after the step,
        cost, hops left, position once ready)`` with both positions as robot
        ``i``'s bits of :meth:`encode` (so a joint position is a sum).
        """
        got = self._coded[i].get(p)
        if got is None:
            pid, o = self._pid[i], self._off[i]
            got = self._coded[i][p] = tuple(
                tuple((pid[x] << o, c, r, pid[y] << o) for x, c, r, y in opts)
                for _, opts in self.options(i, p))
        return got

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

    def steps(self, pos: tuple[Pos, ...]) -> list[list[Any]]:
        """Return the joint letters out of ``pos`` (memoised per ``pos``), in product order.

        One row per choice of a label group for each robot, in
        :func:`itertools.product` order (the first robot outermost):
        ``[letter, the groups' options, None, the groups' columns]``
        (:meth:`columns`); :meth:`moves` fills the third slot when the letter
        is first enabled. None of it depends on the automaton state, and a
        position tuple recurs with several states.
        """
        got = self._steps.get(pos)
        if got is None:
            # the product one robot at a time, each letter the union of the prefix's and
            # this robot's label (what frozenset().union(*labels) gives, one union a row);
            # the product of all robots but the last is shared by the positions it prefixes
            if pos:
                groups = self._groups(len(pos) - 1, pos[-1])
                got = [[letter | lab, opts + (os,), None, cols + (cl,)]
                       for letter, opts, cols in self._partial(pos[:-1])
                       for lab, os, cl in groups]
            else:
                got = [[frozenset(), (), None, ()]]
            self._steps[pos] = got
        return got

    def _groups(self, i: int, p: Pos) -> tuple[tuple[frozenset[str], tuple[Coded, ...], Group],
                                               ...]:
        """Return robot ``i``'s label groups at ``p``: label, options packed, columns."""
        return tuple(zip((g[0] for g in self.options(i, p)), self.coded(i, p),
                         self.columns(i, p), strict=True))

    def _partial(self, pre: tuple[Pos, ...],
                 ) -> list[tuple[frozenset[str], tuple[Any, ...], tuple[Any, ...]]]:
        """Return :meth:`steps`' product over the first ``len(pre)`` robots (memoised)."""
        got = self._prefix.get(pre)
        if got is None:
            if pre:
                groups = self._groups(len(pre) - 1, pre[-1])
                got = [(letter | lab, opts + (os,), cols + (cl,))
                       for letter, opts, cols in self._partial(pre[:-1])
                       for lab, os, cl in groups]
            else:
                got = [(frozenset(), (), ())]
            self._prefix[pre] = got
        return got

    def columns(self, i: int, p: Pos) -> tuple[Group, ...]:
        """Return :meth:`coded`'s groups of robot ``i`` at ``p`` as columns.

        Per group: the options' ``2 * nq * (position once ready)`` (robot
        ``i``'s bits), costs and hops left (at least 1: the hold bound of a
        move is the largest), each a tuple in the group's order.
        """
        got = self._cols[i].get(p)
        if got is None:
            nq2 = 2 * self.nq
            got = self._cols[i][p] = tuple(
                (tuple(y * nq2 for _, _, _, y in os), tuple(c for _, c, _, _ in os),
                 tuple(r if r > 1 else 1 for _, _, r, _ in os)) for os in self.coded(i, p))
        return got

    def moves(self, row: list[Any]) -> Moves:
        """Return the combined options of a :meth:`steps` row as columns (made once).

        ``(keys, costs, bounds, distinct bounds)`` over the row's joint moves
        in product order (the first robot outermost): ``keys[j]`` is
        ``2 * nq * (positions once ready)`` of move ``j`` (packed,
        :meth:`encode`: its long holds' edge keys less ``2 * q' + accepting``),
        ``costs[j]`` its cost, ``bounds[j]`` its hold bound (the longest hops
        left, at least 1). :meth:`joint` lists the same moves as tuples.
        """
        got: Moves | None = row[2]
        if got is None:
            groups = iter(row[3])
            gk, gc, gr = next(groups, ((0,), (0,), (1,)))   # no robot: one empty move
            ks, cs, rs = list(gk), list(gc), list(gr)
            for gk, gc, gr in groups:
                if len(gk) == 1:   # most groups: one option (adding 0 changes nothing)
                    k, c, r = gk[0], gc[0], gr[0]
                    if k:
                        ks = list(map(k.__add__, ks))
                    if c:
                        cs = list(map(c.__add__, cs))
                    if r > 1:
                        rs = [a if a >= r else r for a in rs]
                else:
                    ks = [a + k for a in ks for k in gk]
                    cs = [a + c for a in cs for c in gc]
                    rs = [a if a >= r else r for a in rs for r in gr]
            got = row[2] = (ks, cs, rs, frozenset(rs))
        return got

    def joint(self, row: list[Any]) -> list[Move]:
        """Return the moves of a :meth:`steps` row, each ``(positions right after the step,
        cost, longest hops left (at least 1), positions once ready)``, in product order.
        """
        part: list[Move] = [(0, 0, 0, 0)]
        for opts in row[1]:
            part = [(new + x, cost + c, r if r >= rx else rx, ready + y)
                    for new, cost, r, ready in part for x, c, rx, y in opts]
        return [(new, cost, r or 1, ready) for new, cost, r, ready in part]

    def _hold_kind(self, q: int, letter: frozenset[str], bounds: frozenset[int],
                   ) -> tuple[int, Any]:
        """Return how :meth:`edges` makes the keys of a row whose moves have ``bounds``.

        Every hold ``plan(q, letter, r)`` of each bound ``r`` long: ``(1, b)``
        when one bound and one hold (``b``: ``2 * q' + accepting``), ``(2,
        list)`` when one hold per bound (the list indexed by the bound),
        ``(3, list)`` otherwise (each bound's ``b`` in order); ``(0, None)``
        when a shorter hold is among them (its target depends on the step's
        positions, not only on where the robots are once ready).
        """
        out: list[tuple[int, ...]] = [()] * (max(bounds) + 1)
        for rmax in bounds:
            entries = self.holds.plan(q, letter, rmax)
            if not all(e[3] for e in entries):
                return (0, None)
            out[rmax] = tuple(2 * q2 + int(acc) for q2, acc, _, _ in entries)
        if all(len(out[r]) == 1 for r in bounds):
            if len(bounds) == 1:
                return (1, out[next(iter(bounds))][0])
            return (2, [bs[0] if bs else 0 for bs in out])
        return (3, out)

    def edges(self, pos: tuple[Pos, ...], q: int) -> dict[int, int]:
        """Return the macro edges out of ``(pos, q)``: ``2 * node + accepting -> least cost``.

        ``node`` is the target's :meth:`code`. The first of least cost per
        target and acceptance; the keys in order of first appearance (a node's
        first appearance is its discovery order). A plain edge is *kept* only
        where no accepting edge to the same node costs no more (:func:`kept`).
        :meth:`pay` finds an edge's step and hold again for the few edges of
        the lasso.

        The keys are listed in the order of the loop over rows, their moves,
        and each move's holds (with repeats), then made a dict: its keys keep
        their first place, and where a key repeats its least cost is set
        again. Where a row's holds are all long, a hold's key is the move's
        ``keys[j]`` (:meth:`moves`) plus ``2 * q' + accepting``
        (:meth:`_hold_kind`), listed by C-level ``map``/``extend``.
        """
        plan, early, nq = self.holds.plan, self._early, self.nq
        enabled, kinds = self._enabled, self._kinds
        step = self.product.step
        keys: list[int] = []
        cs: list[int] = []
        extend, cextend = keys.extend, cs.extend
        for row in self.steps(pos):
            letter = row[0]
            ek = (q, letter)
            en = enabled.get(ek)
            if en is None:
                en = enabled[ek] = bool(step(q, letter))
            if not en:
                continue
            keys0, costs, bounds, distinct = row[2] or self.moves(row)
            kk = (q, letter, distinct)
            kind = kinds.get(kk)
            if kind is None:
                kind = kinds[kk] = self._hold_kind(q, letter, distinct)
            how, data = kind
            if how == 1:
                extend(map(data.__add__, keys0))
                cextend(costs)
            elif how == 2:
                extend(map(operator.add, keys0, map(data.__getitem__, bounds)))
                cextend(costs)
            elif how == 3:
                extend([x + b for x, r in zip(keys0, bounds, strict=True) for b in data[r]])
                cextend([c for c, r in zip(costs, bounds, strict=True) for _ in data[r]])
            else:
                plans: dict[int, list[tuple[int, bool, int, bool]]] = {}   # by hold bound
                for new, cost, rmax, ready in self.joint(row):
                    entries = plans.get(rmax)
                    if entries is None:
                        entries = plans[rmax] = plan(q, letter, rmax)
                    for q2, acc, t, is_long in entries:
                        if is_long:
                            cfg = ready
                        else:   # a shorter hold: where the travellers are after t steps
                            cfg = early.get((new, t), -1)
                            if cfg < 0:
                                cfg = early[(new, t)] = self.encode(
                                    tuple(advance(x, t - 1) for x in self.decode(new)))
                        keys.append(((cfg * nq + q2) << 1) | acc)
                        cs.append(cost)
        return first_least(keys, cs)

    def pay(self, pos: tuple[Pos, ...], q: int, target: Key, accepting: bool) -> Pay:
        """Return the pay of the cheapest kept edge ``(pos, q) -> target`` (accepting if asked).

        The same edge as the first of least cost among :meth:`edges`' to
        ``target``, found over the options that can end at ``target``'s
        positions only (in :meth:`edges`' order, which filtering keeps).
        """
        product, holds = self.product, self.holds
        tpos, tq = target
        per = []
        for i, p in enumerate(pos):
            want = tpos[i]
            groups = []
            for lab, opts in self.options(i, p):
                fit = tuple(o for o in opts if _can_end(o, want))
                if fit:
                    groups.append((lab, fit))
            per.append(groups)
        merged: dict[bool, tuple[int, Pay]] = {}
        for labs in itertools.product(*per):
            letter = frozenset().union(*(g[0] for g in labs))
            if not product.step(q, letter):
                continue
            for combo in itertools.product(*(g[1] for g in labs)):
                new, costs, rs, ready = zip(*combo, strict=True)
                cost = sum(costs)
                rmax = max(rs) or 1
                for q2, acc, t, is_long in holds.plan(q, letter, rmax):
                    if q2 != tq:
                        continue
                    cfg = ready if is_long else tuple(advance(x, t - 1) for x in new)
                    if cfg != tpos:
                        continue
                    old = merged.get(acc)
                    if old is None or cost < old[0]:
                        merged[acc] = (cost, (new, t))
        kept = [(a, c, pay) for a, (c, pay) in merged.items()
                if a or True not in merged or merged[True][0] > c]
        fit_edges = [(c, pay) for a, c, pay in kept if a or not accepting]
        if not fit_edges:
            raise ValueError("internal: no such edge in the key abstraction")
        return min(fit_edges, key=lambda e: e[0])[1]


@dataclass
class AbstractGraph:
    """The explored abstract product: nodes in discovery order, edges by source (CSR)."""

    node: Callable[[int], Key]
    d0: list[int]
    par0: list[int]
    init_hold: dict[int, int]
    ptr: Column
    dst: Column
    cost: Column
    acc: Column
    #: node -> moves already paid for but still ahead of the travellers
    pending: Column
    #: node -> robot -> its key, or the key it travels to (rows: lists, a 2-D array, or a
    #: 2-D memoryview over the C kernel's flat column)
    tgts: Any
    #: the plain search's adjacency lists ``(target, cost, accepting)`` (the CSR columns
    #: above, by source), which its cycle search reads; None from the compiled search
    adj: list[list[tuple[int, int, bool]]] | None = None



def pending_moves(rbs: Sequence[KeyRobot], pos: tuple[Pos, ...]) -> int:
    """Return the moves already paid for but still ahead of the travellers."""
    return sum(rb.mu * p[1] for rb, p in zip(rbs, pos, strict=True) if not isinstance(p, int))

