"""Exact structural solver for conjunctions of ``GF`` over positive disjunctions.

Implements the ``gf-cover`` method of the fast engine (docs/planning.md,
"The fast engine"). It applies when the formula is equivalent (checked by
Spot, :func:`~ltlreact.logic.spot_adapter.gf_conjuncts`) to
``GF(|D_1) & .. & GF(|D_k)``, every robot's graph is undirected with one
move cost ``mu_i``, and either every stay costs 0 or every stay costs
``mu_i`` (the paper's UGV and UAV groups). Then a lasso satisfies the
formula iff the robots' cycles jointly visit, for every ``j``, a cell where
some proposition of ``D_j`` holds for the robot standing there; the robots
need no synchronisation, so each robot's cycle can be rotated on its own.
A robot's cycle is a closed *walk*: key cells (cells serving a conjunct)
joined by shortest paths. Its *entry* is the cell of the walk closest to
the robot's start, where the prefix joins it.

* All stays free: suffix cost ``sum_i mu_i t_i(S_i)``, where ``t_i(S)`` is
  the fewest moves of a closed walk of robot ``i`` covering the conjuncts
  ``S`` (a generalised TSP on key cells, solved by Held-Karp dynamic
  programming over subsets); the prefix cost is ``sum_i mu_i d_i(S_i)``,
  ``d_i`` the least entry distance among optimal walks (tracked
  lexicographically in the same DP), so both levels of the objective are
  minimised exactly by a min-sum subset convolution.
* All stays cost ``mu_i``: every robot pays every step, so the suffix costs
  ``M * L`` (``M = sum_i mu_i``) with ``L = max(1, max_i t_i(S_i))``: the
  least ``L`` such that the conjuncts split into sets with ``t_i(S_i) <= L``
  (direct for two robots, else bisection with exact inclusion-exclusion
  counts of covering tuples over the subset lattice). The prefix costs
  ``M * K`` with ``K`` the latest entry, and a robot whose walk is shorter
  than ``L`` may detour towards its start: its least entry for a set ``S``
  is ``e_i(S) = min ds_i(c)`` over cells ``c`` and key walks ``a .. b``
  covering ``S`` with ``H(S, a, b) + d(b, c) + d(c, a) <= L`` (the cycle
  through ``c`` that closes the walk), exact by construction: every closed
  walk through ``c`` has that form, with ``b, a`` the key visits around
  ``c``. ``H`` (Held-Karp over first and last key, pruned to walks that can
  still close within ``L``) and a table of the best ``c`` per pair and
  budget give ``e_i`` for every set, and ``K`` is the least value with a
  cover by sets of ``e_i(S_i) <= K``. One robot needs none of this: its walk
  has no slack, and ``(t, d)`` is its optimum.

The loops are compiled (:mod:`ltlreact.planner._gf_kernels`). Costs are
recomputed from the returned paths. References: M. Held and R. M. Karp, "A
dynamic programming approach to sequencing problems", 1962; A. Björklund et
al., "Set partitioning via inclusion-exclusion", 2009.
"""

from __future__ import annotations

import functools
from collections import OrderedDict
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ltlreact.errors import NoPlan
from ltlreact.ts import Node, RobotTS

__all__ = ["NotApplicable", "GFSolution", "solve_gf", "MAX_CONJUNCTS", "MAX_KEY_NODES",
           "MAX_PATH_TABLE", "clear_memo"]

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
_INF = np.int64(1) << np.int64(60)
_INF32 = 1 << 30


def _kernels() -> Any:
    """Import the compiled loops on first use (numba's import costs about 0.2 s)."""
    from ltlreact.planner import _gf_kernels
    return _gf_kernels


class NotApplicable(Exception):
    """Internal: a precondition of the structural solver does not hold."""


@dataclass(frozen=True)
class GFSolution:
    """Per-robot paths of an optimal lasso, and what is proven about it."""

    prefix: tuple[tuple[Node, ...], ...]
    suffix: tuple[tuple[Node, ...], ...]
    prefix_optimal: bool
    case: str


class _Graph:
    """A robot's move structure in CSR form, with memoised BFS rows."""

    def __init__(self, ts: RobotTS) -> None:
        self.moves = ts.moves  # kept alive so that its id is not reused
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
        #: start-independent tables (tour lengths, path tables), a few, newest last
        self._tables: OrderedDict[tuple[Any, ...], Any] = OrderedDict()
        self._bytes: dict[tuple[Any, ...], int] = {}

    def memo(self, key: tuple[Any, ...], make: Callable[[], Any]) -> Any:
        """Return the table ``make()`` computes, kept under ``key`` for later re-plans.

        Tour lengths and path tables do not depend on the robot's start, so
        a re-plan from another cell reuses them. At most
        :data:`_MAX_TABLES` are kept (path tables can be tens of MiB).
        """
        got = self._tables.get(key)
        if got is None:
            got = self._tables[key] = make()
            self._bytes[key] = _nbytes(got)
            while len(self._tables) > 1 and (len(self._tables) > _MAX_TABLES
                                             or sum(self._bytes.values()) > _MAX_TABLE_BYTES):
                old, _ = self._tables.popitem(last=False)
                del self._bytes[old]
        else:
            self._tables.move_to_end(key)
        return got

    def trees(self, srcs: Sequence[int]) -> list[tuple[np.ndarray, np.ndarray]]:
        """Return (distances, parents toward the source) from every source, memoised."""
        todo = sorted({s for s in srcs if s not in self._rows})
        if todo:
            if len(self._rows) + len(todo) > 4096:
                self._rows.clear()
            dist, par = _kernels().bfs_rows(self.indptr, self.indices,
                                            np.asarray(todo, dtype=np.int32))
            for i, s in enumerate(todo):
                self._rows[s] = (dist[i], par[i])
        return [self._rows[s] for s in srcs]


#: Bounded memo of move structures (RobotTS.with_start copies share theirs).
_GRAPHS: OrderedDict[int, _Graph] = OrderedDict()
_MAX_GRAPHS = 64
#: Start-independent tables kept per move structure, at most this many ...
_MAX_TABLES = 32
#: ... and of at most this many bytes of arrays in all.
_MAX_TABLE_BYTES = 512 << 20


def _nbytes(obj: Any) -> int:
    """Return the bytes of the numpy arrays in a kept table (arrays, tuples, _Tour)."""
    if isinstance(obj, np.ndarray):
        return int(obj.nbytes)
    if isinstance(obj, tuple):
        return sum(_nbytes(x) for x in obj)
    if isinstance(obj, _Tour):
        return int(obj.H.nbytes)
    return 0


def clear_memo() -> None:
    """Forget memoised move structures and BFS rows (for cold-start measurements)."""
    _GRAPHS.clear()


def _graph(ts: RobotTS) -> _Graph:
    key = id(ts.moves)
    got = _GRAPHS.get(key)
    if got is not None and got.moves is ts.moves:
        _GRAPHS.move_to_end(key)
        return got
    got = _Graph(ts)
    _GRAPHS[key] = got
    while len(_GRAPHS) > _MAX_GRAPHS:
        _GRAPHS.popitem(last=False)
    return got


class _Robot:
    """Integer-indexed view of one robot for the solver: key cells, masks, distances."""

    def __init__(self, ts: RobotTS, conj: Sequence[frozenset[str]]) -> None:
        self.ts = ts
        g = _graph(ts)
        self.g = g
        self.nodes = g.nodes
        self.mu = g.mu
        if ts.stay_cost not in (0, self.mu):
            raise NotApplicable("stay cost neither 0 nor the move cost")
        self.start = g.index[ts.start]
        (self.ds, self.ps), = g.trees([self.start])
        keys: list[int] = []
        masks: list[int] = []
        for n, lab in ts.labels.items():
            i = g.index[n]
            if self.ds[i] < 0:
                continue
            m = 0
            for j, d in enumerate(conj):
                if lab & d:
                    m |= 1 << j
            if m:
                keys.append(i)
                masks.append(m)
        if len(keys) > MAX_KEY_NODES:
            raise NotApplicable("too many key cells")
        #: every key serves one conjunct, no two the same: Held-Karp runs as a plain TSP
        self.bits = (all(m & (m - 1) == 0 for m in masks) and len(set(masks)) == len(masks))
        order = sorted(range(len(keys)), key=lambda i: (masks[i], keys[i]) if self.bits
                       else keys[i])
        self.keys = [keys[i] for i in order]
        self.masks = [masks[i] for i in order]
        self.masks_a = np.asarray(self.masks, dtype=np.int64)
        trees = g.trees(self.keys)
        self.par = [p for _, p in trees]
        n = len(self.keys)
        cells = len(self.nodes)
        self.rows = (np.stack([d for d, _ in trees]) if n
                     else np.zeros((0, cells), dtype=np.int32))
        keys_a = np.asarray(self.keys, dtype=np.int64)
        self.D, self.E = _kernels().key_matrices(self.rows, keys_a, self.ds)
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


class _Lex:
    """Held-Karp over (covered conjuncts, last key) with lexicographic (moves, entry).

    ``full_only``: only the full set is wanted (one robot), so only keys of
    conjunct 0 are roots and each root's run keeps its parent links.
    """

    def __init__(self, rb: _Robot, k: int, *, full_only: bool, lengths_only: bool = False
                 ) -> None:
        K = _kernels()
        self.rb = rb
        self.k = k
        n = len(rb.keys)
        if lengths_only:
            self.E = np.zeros((n, n), dtype=np.int64)
            self.dsk = np.zeros(n, dtype=np.int64)
            self.sh = np.int64(0)
        else:
            self.E, self.dsk, self.sh = rb.E, rb.dsk, rb.sh
        size = 1 << k
        finite = rb.D[rb.D >= 0]
        top = ((n * (int(finite.max()) if finite.size else 0) + 2) << int(self.sh))
        if top < _INF32:  # int32 halves the table: Held-Karp is memory-bound
            self.H = np.empty((size, n), dtype=np.int32)
            self.inf: Any = np.int32(_INF32)
        else:
            self.H = np.empty((size, n), dtype=np.int64)
            self.inf = _INF
        self._root = -1  # the root whose run self.H holds
        if full_only:
            full = size - 1
            best = np.full(size, _INF, dtype=np.int64)
            self.best_f = np.full(size, -1, dtype=np.int64)
            self.best_v = np.full(size, -1, dtype=np.int64)
            mask_e = (np.int64(1) << self.sh) - 1
            for f in np.nonzero(rb.masks_a & 1)[0].tolist():
                self._run(f)
                row = self.H[full].astype(np.int64)
                fin = row < self.inf
                if not fin.any():
                    continue
                val = np.where(fin, ((row >> self.sh) + rb.D[:, f]) << self.sh
                               | np.minimum(row & mask_e, self.E[:, f]), _INF)
                v = int(np.argmin(val))
                if val[v] < best[full]:
                    best[full] = val[v]
                    self.best_f[full], self.best_v[full] = f, v
            self.T = best
            self.src = np.arange(size, dtype=np.int64)
        else:
            roots = np.ones(n, dtype=np.bool_)
            best, self.best_f, self.best_v = K.held_karp(k, rb.masks_a, rb.D, self.E,
                                                          self.dsk, self.sh, roots, self.H,
                                                          self.inf, rb.bits)
            self._root = n - 1
            best[0] = 0
            self.T, self.src = K.superset_min(best, k)
        fin = self.T < _INF
        self.t = np.where(fin, self.T >> self.sh, _INF)
        self.d = np.where(fin, self.T & ((np.int64(1) << self.sh) - 1), _INF)

    def _run(self, f: int) -> None:
        if self._root != f:
            rb = self.rb
            if rb.bits:
                _kernels().held_karp_root_bits(self.k, rb.masks_a, rb.D, self.E, self.dsk,
                                               self.sh, f, self.H, self.inf)
            else:
                _kernels().held_karp_root(self.k, rb.masks_a, rb.D, self.E, self.dsk,
                                          self.sh, f, self.H, self.inf)
            self._root = f

    def tour(self, mask: int) -> list[int]:
        """Return the key indices of the walk recorded for ``mask``, in order (root first).

        Backtracks through the root's table: a predecessor ``(S', p)`` of
        ``(S, j)`` is one whose extension by ``j`` gives exactly ``H[S, j]``.
        """
        m = int(self.src[mask])
        if m == 0:
            return []
        rb = self.rb
        f = int(self.best_f[m])
        v = int(self.best_v[m])
        self._run(f)
        H, D, E, sh = self.H, rb.D, self.E, int(self.sh)
        emask = (1 << sh) - 1
        mf = rb.masks[f]
        low = mf & -mf
        seq = [v]
        cur_s, cur = m, v
        while not (cur == f and cur_s == mf):
            h = int(H[cur_s, cur])
            mm = rb.masks[cur]
            base = cur_s & ~mm
            found = False
            y = (mm - 1) & mm
            while not found:
                prev = base | y
                if (prev & mf) == mf and (prev & (low - 1)) == 0:
                    col = H[prev]
                    for p in range(len(rb.keys)):
                        hp = int(col[p])
                        if hp >= self.inf:
                            continue
                        w = (((hp >> sh) + int(D[p, cur])) << sh) + min(hp & emask,
                                                                          int(E[p, cur]))
                        if w == h:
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
        """Return the walk of ``mask`` entered at its least-entry cell, and that entry."""
        rb = self.rb
        tour = self.tour(mask)
        if not tour:
            return [rb.start], 0
        # the segment (last, first) of least E, then its closest cell (E is that distance)
        si = min(range(len(tour)), key=lambda i: int(rb.E[tour[i - 1], tour[i]]))
        a, b = tour[si - 1], tour[si]
        on = (rb.rows[a] >= 0) & (rb.rows[a].astype(np.int64) + rb.rows[b] == rb.D[a, b])
        cand = np.where(on & (rb.ds >= 0), rb.ds, _INF32)
        c = int(np.argmin(cand))
        e = int(cand[c])
        if e != int(rb.E[a, b]):
            raise NotApplicable("internal: entry table mismatch")
        order = tour[si:] + tour[:si]
        return rb.walk(order, c), e

#: The eight largest primes below 2^31: residues multiply within int64, and
#: ``n`` of them decide exactly whether a count below ``2^(30 n)`` is zero.
_PRIMES = (2_147_483_647, 2_147_483_629, 2_147_483_587, 2_147_483_579, 2_147_483_563,
           2_147_483_549, 2_147_483_543, 2_147_483_497)


def _zetas(fams: Sequence[np.ndarray], k: int, P: int) -> np.ndarray:
    """Return the zeta transforms of ``fams`` modulo ``P`` (one row each; equal ones once)."""
    K = _kernels()
    seen: dict[bytes, np.ndarray] = {}
    rows = []
    for fam in fams:
        key = np.packbits(fam).tobytes()
        z = seen.get(key)
        if z is None:
            z = seen[key] = K.zeta_mod(fam, k, P)
        rows.append(z)
    return np.stack(rows) if rows else np.zeros((0, 1 << k), dtype=np.int64)


def _primes_for(k: int, m: int) -> tuple[int, ...]:
    """Return the primes whose product exceeds ``2^(k m)``, a bound on every count."""
    need = (k * m) // 30 + 1
    if need > len(_PRIMES):
        raise NotApplicable("too many robots and conjuncts for exact cover counts")
    return _PRIMES[:need]


def _covers(fams: Sequence[np.ndarray], universe: int, k: int, *, exact: bool) -> bool:
    """Return whether sets, one from each family (downward closed), can cover ``universe``.

    Counts modulo one prime first: a nonzero count proves a cover. With
    ``exact``, a zero is confirmed modulo enough primes to rule out a
    multiple (otherwise it may be a false "no").
    """
    if not fams:
        return universe == 0
    K = _kernels()
    for P in _primes_for(k, len(fams)) if exact else _PRIMES[:1]:
        if K.cover_total_mod(_zetas(fams, k, P), universe, P) != 0:
            return True
    return False


def _recover(fams: Sequence[np.ndarray], universe: int, k: int) -> list[int]:
    """Return one set per family, disjoint, with union ``universe`` (a cover must exist)."""
    K = _kernels()
    size = 1 << k
    idx = np.arange(size, dtype=np.int64)
    pop = np.zeros(size, dtype=np.int64)
    for b in range(k):
        pop += (idx >> b) & 1
    out: list[int] = []
    rest = universe
    for i in range(len(fams) - 1):
        later = fams[i + 1:]
        subs = idx[(idx & ~rest) == 0]
        cov = np.zeros(size, dtype=np.bool_)
        for P in _primes_for(k, len(later)):
            cov |= K.union_counts_mod(_zetas(later, k, P), k, P) != 0
            ok = fams[i][subs] & cov[rest ^ subs]
            if ok.any():
                s = int(subs[np.argmax(np.where(ok, pop[subs], -1))])
                out.append(s)
                rest ^= s
                break
        else:
            raise NotApplicable("internal: recovery failed")
    if not fams[-1][rest]:
        raise NotApplicable("internal: recovery failed")
    out.append(rest)
    return out


def _combine_sum(tabs: Sequence[_Lex], full: int, k: int) -> list[int]:
    """Return the per-robot masks minimising (sum mu t, sum mu d) lexicographically."""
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


def _least(n: int, fams_at: Callable[[int], list[np.ndarray]], full: int, k: int) -> int:
    """Return the least ``i < n`` whose families cover ``full`` (monotone in ``i``; ``n - 1`` does).

    Bisection on counts modulo one prime (a "yes" is a proof); the answer's
    minimality is then confirmed exactly at ``i - 1``, and the bisection
    redone exactly in the (unlikely) case a "no" was wrong.
    """
    for exact in (False, True):
        lo, hi = 0, n - 1
        while lo < hi:
            mid = (lo + hi) // 2
            if _covers(fams_at(mid), full, k, exact=exact):
                hi = mid
            else:
                lo = mid + 1
        if lo == 0 or not _covers(fams_at(lo - 1), full, k, exact=True):
            return lo
    raise NotApplicable("internal: exact bisection inconsistent")


def solve_gf(robots: Sequence[RobotTS], conj: Sequence[frozenset[str]]) -> GFSolution:
    """Return an optimal lasso for ``GF(|D_1) & ..`` over ``conj``; see the module docstring.

    Raise :class:`NotApplicable` when a precondition fails and
    :class:`~ltlreact.errors.NoPlan` when some conjunct cannot be served.
    """
    k = len(conj)
    if k > MAX_CONJUNCTS:
        raise NotApplicable("too many conjuncts")
    rbs = [_Robot(r, conj) for r in robots]
    zero = all(rb.ts.stay_cost == 0 for rb in rbs)
    paid = all(rb.ts.stay_cost == rb.mu for rb in rbs)
    if not (zero or paid):
        raise NotApplicable("mixed stay costs")
    served = 0
    for rb in rbs:
        for m in rb.masks:
            served |= m
    full = (1 << k) - 1
    if served != full:
        missing = [" | ".join(sorted(conj[j])) for j in range(k) if not served >> j & 1]
        raise NoPlan(f"no robot can reach a cell of {', '.join(missing)}",
                     hint="check which robots may make these propositions true and that "
                          "their cells are reachable")
    if len(rbs) == 1:
        rb = rbs[0]
        finite = rb.D[rb.D >= 0]
        small = (len(rb.keys) * (int(finite.max()) if finite.size else 0) + 2) < _INF32
        if rb.bits and k >= 2 and small:  # a plain TSP: start-free tables, kept for re-plans
            tour = rb.g.memo(("tour", k, *rb.signature[1:]), functools.partial(_Tour, rb, k))
            return _solve_tour(rb, k, zero, tour)
        lex = _Lex(rb, k, full_only=True)
        if lex.T[full] >= _INF:
            raise NoPlan("the robots cannot jointly serve every conjunct")
        walk, e = lex.entry_walk(full)
        return _assemble(rbs, [walk], [e], zero, "stay-free" if zero else "stay-paid",
                         max(1, int(lex.t[full])), proven=True)
    if zero:
        if k > 12:
            raise NotApplicable("too many conjuncts for the min-sum convolution")
        tabs = [_Lex(rb, k, full_only=False) for rb in rbs]
        sets = _combine_sum(tabs, full, k)
        walks, entries = zip(*(tb.entry_walk(s) for tb, s in zip(tabs, sets, strict=True)),
                             strict=True)
        return _assemble(rbs, list(walks), list(entries), True, "stay-free", 1, proven=True)
    return _solve_paid(rbs, k, full)


def _assemble(rbs: Sequence[_Robot], walks: Sequence[list[int]], entries: Sequence[int],
              zero: bool, case: str, L: int, *, proven: bool) -> GFSolution:
    """Return the lasso: each robot walks to its entry, waits, then repeats its walk.

    Walks shorter than the joint cycle are padded with stays at the entry;
    with paid stays the cycle has ``L`` steps.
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


def _min_max_pair(a: np.ndarray, b: np.ndarray, full: int) -> tuple[int, int]:
    """Return ``min over S of max(a[S], b[full ^ S])`` and an ``S`` attaining it."""
    idx = np.arange(full + 1)
    v = np.maximum(a, b[full ^ idx])
    s = int(np.argmin(v))
    return int(v[s]), s


class _Tour:
    """One robot whose keys serve distinct single conjuncts: its optimal tours, start-free.

    ``H`` is the length-only Held-Karp table from the key of conjunct 0 and
    ``L`` the optimal tour length; neither depends on the start. An edge
    ``{a, b}`` lies on some optimal tour iff it joins two *tight* states
    (:func:`~ltlreact.planner._gf_kernels.optimal_edges`), and the robot's
    least entry is the least ``E[a, b]`` over those edges: the optimum of
    the lexicographic DP of :class:`_Lex`, but only ``E`` depends on the
    start, so a re-plan from another cell reuses the rest. The plan depends
    only on the question (least ``(E, a, b)``, then fixed backtracking), not
    on whether the tables were kept.
    """

    def __init__(self, rb: _Robot, k: int) -> None:
        n = len(rb.keys)
        self.k = k
        self.D = rb.D
        self.f = 0  # key m serves conjunct m: the root serves conjunct 0
        self.sh = 0  # lengths only
        self.H = np.empty((1 << k, n), dtype=np.int32)
        _kernels().held_karp_root_bits(k, rb.masks_a, rb.D, np.zeros((n, n), dtype=np.int64),
                                       np.zeros(n, dtype=np.int64), np.int64(0), self.f,
                                       self.H, np.int32(_INF32))
        row = self.H[(1 << k) - 1].astype(np.int64)
        self.L = int(np.min(np.where(row < _INF32, row + rb.D[:, self.f], _INF)))
        self._opt: np.ndarray | None = None
        self._edges: dict[tuple[int, int], tuple[int, int]] = {}

    def optimal(self) -> np.ndarray:
        if self._opt is None:
            self._opt = _kernels().optimal_edges(self.H, self.D, self.k, self.f,
                                                 np.int64(self.sh), self.L)
        return self._opt

    def edge(self, a: int, b: int) -> tuple[int, int]:
        """Return (shortest tour through edge ``a -> b``, set covered up to ``a``)."""
        got = self._edges.get((a, b))
        if got is None:
            v, x = _kernels().forced_edge(self.H, self.D, self.k, self.f, a, b,
                                          np.int64(self.sh))
            got = self._edges[(a, b)] = (int(v), int(x))
        return got

    def back(self, S: int, j: int) -> list[int]:
        """Return the keys of the root's walk covering exactly ``S`` and ending at ``j``."""
        H, D, sh = self.H, self.D, self.sh
        inf = _INF32 >> sh
        seq = [j]
        while not (j == self.f and S == 1 << self.f):
            h = int(H[S, j]) >> sh
            P = S ^ (1 << j)
            for p in range(H.shape[1]):
                hp = int(H[P, p]) >> sh
                if P >> p & 1 and hp < inf and hp + int(D[p, j]) == h:
                    S, j = P, p
                    seq.append(p)
                    break
            else:
                raise NotApplicable("internal: broken tour table")
        return seq[::-1]


def _solve_tour(rb: _Robot, k: int, zero: bool, tour: _Tour) -> GFSolution:
    """Plan one robot of the plain-TSP case from its start with its (kept) tour tables."""
    if tour.L >= _INF:
        raise NoPlan("the robots cannot jointly serve every conjunct")
    opt = tour.optimal()
    n = len(rb.keys)
    pairs = [(int(rb.E[a, b]), a, b) for a in range(n) for b in range(a + 1, n) if opt[a, b]]
    if not pairs:
        raise NotApplicable("internal: no optimal edge")
    e, a, b = min(pairs)
    v, S1 = tour.edge(a, b)
    if v != tour.L:
        raise NotApplicable("internal: an optimal edge is on no optimal tour")
    first = tour.back(S1, a)  # root .. a
    full = (1 << k) - 1
    second = tour.back((full & ~S1) | (1 << tour.f), b)  # root .. b, walked backwards
    cycle = first + second[::-1][:-1]  # root .. a, b .. (back to the root)
    at = cycle.index(b)
    order = cycle[at:] + cycle[:at]  # b .. a: the entry lies between a and b
    on = (rb.rows[a] >= 0) & (rb.rows[a].astype(np.int64) + rb.rows[b] == rb.D[a, b])
    cand = np.where(on & (rb.ds >= 0), rb.ds, _INF32)
    c = int(np.argmin(cand))
    if int(cand[c]) != e:
        raise NotApplicable("internal: entry table mismatch")
    return _assemble([rb], [rb.walk(order, c)], [e], zero, "stay-free" if zero else "stay-paid",
                     max(1, tour.L), proven=True)


def _tour_lengths(rb: _Robot, k: int) -> np.ndarray:
    """Return the superset-closed fewest moves of a closed walk covering each set."""
    return _Lex(rb, k, full_only=False, lengths_only=True).T


def _solve_paid(rbs: Sequence[_Robot], k: int, full: int) -> GFSolution:
    """Several robots that pay for every step: least cycle ``L``, then least latest entry."""
    K = _kernels()
    # superset-closed tour lengths t_i, and L, depend on keys and masks, not on starts
    ts = [rb.g.memo(("t", k, *rb.signature[1:]), functools.partial(_tour_lengths, rb, k))
          for rb in rbs]

    def least_cycle() -> int:
        if len(rbs) == 2:
            got, _ = _min_max_pair(ts[0], ts[1], full)
            return got
        vals = sorted({int(x) for t in ts for x in np.unique(t) if x < _INF})
        if not vals or not _covers([t < _INF for t in ts], full, k, exact=True):
            return int(_INF)
        return vals[_least(len(vals), lambda i: [t <= vals[i] for t in ts], full, k)]

    # keyed by the graphs themselves (kept alive by the key), not their ids
    Lstar = rbs[0].g.memo(("L", k, tuple((rb.g, *rb.signature[1:]) for rb in rbs)),
                          least_cycle)
    if Lstar >= _INF:
        raise NoPlan("the robots cannot jointly serve every conjunct")
    L = max(1, Lstar)
    paths: dict[tuple[Any, ...], tuple[np.ndarray, np.ndarray]] = {}
    es: list[np.ndarray] = []
    picks: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []
    for rb in rbs:
        rows = max(1, MAX_PATH_TABLE // max(1, len(rb.keys)))
        got = rb.g.memo(("H", k, L, *rb.signature[1:]),
                        functools.partial(K.hamiltonian_paths, k, rb.masks_a, rb.D, L, rb.bits,
                                          rows))
        if got[2] < 0:
            return _paid_unproven(rbs, k, full, L, ts)
        idx, pool = got[0], got[1]
        paths[rb.signature] = (idx, pool)
        R = K.detour_table(rb.rows, rb.ds, L)
        e, ea, eb = K.entry_of_sets(idx, pool, rb.D, R, rb.masks_a, L, k)
        e[0] = 0  # no conjunct: the robot stays at its start
        ec, src = K.superset_min(e, k)
        es.append(ec)
        picks.append((src, ea, eb))
    if len(rbs) == 2:
        Kstar, s0 = _min_max_pair(es[0], es[1], full)
        if Kstar >= _INF:
            raise NotApplicable("internal: no entry within the cycle bound")
        sets = [s0, full ^ s0]
    else:
        kv = sorted({int(x) for e in es for x in np.unique(e) if x < _INF})
        Kstar = kv[_least(len(kv), lambda i: [e <= kv[i] for e in es], full, k)]
        sets = _recover([e <= Kstar for e in es], full, k)
    walks: list[list[int]] = []
    entries: list[int] = []
    for rb, s, (src, ea, eb) in zip(rbs, sets, picks, strict=True):
        T = int(src[s])
        if T == 0:
            walks.append([rb.start])
            entries.append(0)
            continue
        a, b = int(ea[T]), int(eb[T])
        idx, pool = paths[rb.signature]
        h = int(pool[idx[a, T], b])
        budget = L - h
        on = ((rb.rows[a] >= 0) & (rb.rows[b] >= 0)
              & (rb.rows[a].astype(np.int64) + rb.rows[b] <= budget) & (rb.ds >= 0))
        cand = np.where(on, rb.ds, _INF32)
        c = int(np.argmin(cand))
        keyseq = _key_path(idx[a], pool, rb.masks, rb.D, T, a, b)
        walks.append(rb.walk(keyseq, c))
        entries.append(int(cand[c]))
    if max(entries) != Kstar:
        raise NotApplicable("internal: recovered entry differs from the optimum")
    return _assemble(rbs, walks, entries, False, "stay-paid", L, proven=True)


def _key_path(idx_a: np.ndarray, pool: np.ndarray, masks: Sequence[int], D: np.ndarray, T: int,
              a: int, b: int) -> list[int]:
    """Return keys ``a .. b`` of a walk covering exactly ``T`` with the table's fewest moves."""
    seq = [b]
    cur_s, cur = T, b
    while not (cur == a and cur_s == masks[a]):
        h = int(pool[idx_a[cur_s], cur])
        mm = masks[cur]
        base = cur_s & ~mm
        found = False
        y = (mm - 1) & mm  # proper submasks of mm, largest first
        while True:
            prev_s = base | y
            r = int(idx_a[prev_s])
            for p in range(len(masks) if r >= 0 else 0):
                hp = int(pool[r, p])
                if hp < _INF32 and hp + int(D[p, cur]) == h:
                    seq.append(p)
                    cur_s, cur = prev_s, p
                    found = True
                    break
            if found or y == 0:
                break
            y = (y - 1) & mm
        if not found:
            raise NotApplicable("internal: broken key path")
    return seq[::-1]


def _paid_unproven(rbs: Sequence[_Robot], k: int, full: int, L: int,
                   ts: Sequence[np.ndarray]) -> GFSolution:
    """Fallback for tables too large to prove the entry: least entries of optimal walks only."""
    tabs = [_Lex(rb, k, full_only=False) for rb in rbs]
    closed = [np.where(tb.t <= L, tb.d, _INF) for tb in tabs]
    closed = [_kernels().superset_min(c, k)[0] for c in closed]
    kv = sorted({int(x) for c in closed for x in np.unique(c) if x < _INF})
    Kf = kv[_least(len(kv), lambda i: [c <= kv[i] for c in closed], full, k)]
    fams = [(c <= Kf) & (t <= L) for c, t in zip(closed, ts, strict=True)]
    sets = _recover(fams, full, k)
    walks, entries = zip(*(tb.entry_walk(s) for tb, s in zip(tabs, sets, strict=True)),
                         strict=True)
    return _assemble(rbs, list(walks), list(entries), False, "stay-paid", L, proven=False)


