"""Exact structural solver for conjunctions of ``GF`` over positive disjunctions.

Implements the ``gf-cover`` method of the fast engine (docs/planning.md,
"The fast engine"). It applies when the formula is equivalent (checked by
Spot, :func:`~ltlreact.logic.spot_adapter.gf_conjuncts`) to
``GF(|D_1) & .. & GF(|D_k)``, every robot's graph is undirected with one
move cost ``mu_i``, and either every stay costs 0 or every stay costs
``mu_i`` (the paper's UGV and UAV groups). Then a lasso satisfies the
formula iff the robots' cycles jointly visit, for every ``j``, a cell where
some proposition of ``D_j`` holds for the robot standing there, and:

* all stays free: suffix cost ``sum_i mu_i t_i(S_i)``, where ``t_i(S)`` is
  the fewest moves of a closed walk of robot ``i`` covering the conjuncts
  ``S`` (a generalised TSP on key cells, solved by Held-Karp dynamic
  programming over subsets); the prefix cost is ``sum_i mu_i d_i(S_i)``
  where ``d_i`` is the distance from the start to the closest cell of an
  optimal walk (tracked lexicographically in the same DP), so both levels
  of the objective are minimised exactly by a min-sum subset convolution;
* all stays cost ``mu_i``: every robot pays every step, so the suffix costs
  ``(sum_i mu_i) * L`` with ``L = max(1, max_i t_i(S_i))``; the least ``L``
  such that the conjuncts split into sets with ``t_i(S_i) <= L`` is found by
  bisection, each test an exact inclusion-exclusion count of covering
  tuples over the subset lattice. The prefix (``(sum_i mu_i) * K`` with
  ``K`` the latest arrival on a cycle) is minimised over the same families
  restricted by ``d_i <= K``; entries using the slack ``L - t_i`` are then
  improved, and the prefix is reported optimal only when it meets a proven
  lower bound.

Costs are recomputed from the returned paths. References: M. Held and
R. M. Karp, "A dynamic programming approach to sequencing problems", 1962;
A. Björklund et al., "Set partitioning via inclusion-exclusion", 2009.
"""

from __future__ import annotations

from collections import OrderedDict, deque
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from ltlreact.errors import NoPlan
from ltlreact.ts import Node, RobotTS

__all__ = ["NotApplicable", "GFSolution", "solve_gf", "MAX_CONJUNCTS", "MAX_KEY_NODES"]

#: Largest number of conjuncts handled (the DP is over 2^k subsets).
MAX_CONJUNCTS = 18
#: Largest number of key cells per robot.
MAX_KEY_NODES = 40
_INF = np.int64(1) << np.int64(60)


class NotApplicable(Exception):
    """Internal: a precondition of the structural solver does not hold."""


@dataclass(frozen=True)
class GFSolution:
    """Per-robot paths of an optimal lasso, and what is proven about it."""

    prefix: tuple[tuple[Node, ...], ...]
    suffix: tuple[tuple[Node, ...], ...]
    prefix_optimal: bool
    prefix_lower_bound: int
    case: str


class _Robot:
    """Integer-indexed view of one robot for the solver."""

    def __init__(self, ts: RobotTS, conj: Sequence[frozenset[str]]) -> None:
        self.ts = ts
        g = _graph(ts)
        self.g = g
        self.nodes = g.nodes
        self.index = g.index
        self.mu = g.mu
        if ts.stay_cost not in (0, self.mu):
            raise NotApplicable("stay cost neither 0 nor the move cost")
        self.adj = g.adj
        self.start = self.index[ts.start]
        self.ds, self.ps = g.bfs(self.start)
        keys: list[int] = []
        masks: list[int] = []
        for n, lab in ts.labels.items():
            i = self.index[n]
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
        self.keys = keys
        self.masks = masks
        self.rows: list[np.ndarray] = []
        self.par: list[list[int]] = []
        for key in keys:
            dk, pk = g.bfs(key)
            self.rows.append(np.asarray(dk, dtype=np.int64))
            self.par.append(pk)
        n = len(keys)
        self.D = np.zeros((n, n), dtype=np.int64)
        for a in range(n):
            self.D[a] = self.rows[a][keys] if n else 0
        ds = np.asarray(self.ds, dtype=np.int64)
        self.dsa = ds
        self.E = np.zeros((n, n), dtype=np.int64)
        big = np.int64(len(self.nodes) + 1)
        for a in range(n):
            for b in range(a, n):
                on = (self.rows[a] + self.rows[b] == self.D[a, b]) & (self.rows[a] >= 0)
                e = int(np.min(np.where(on, ds, big)))
                self.E[a, b] = self.E[b, a] = e

    def path(self, a: int, b: int) -> list[int]:
        """Return a shortest path of node indices from ``a`` to ``b`` (key ``b``'s tree)."""
        kb = self.keys.index(b) if b in self.keys else None
        if kb is not None:
            par = self.par[kb]
            out = [a]
            while out[-1] != b:
                out.append(par[out[-1]])
            return out
        ka = self.keys.index(a)
        par = self.par[ka]
        back = [b]
        while back[-1] != a:
            back.append(par[back[-1]])
        return back[::-1]

    def path_from_start(self, c: int) -> list[int]:
        back = [c]
        while back[-1] != self.start:
            back.append(self.ps[back[-1]])
        return back[::-1]


class _Graph:
    """A robot's move structure as integer adjacency lists, with memoised BFS trees."""

    def __init__(self, ts: RobotTS) -> None:
        self.moves = ts.moves  # kept alive so that its id is not reused
        self.nodes = list(ts.moves)
        self.index = {n: i for i, n in enumerate(self.nodes)}
        costs = {c for succ in ts.moves.values() for _, c in succ}
        if len(costs) > 1 or 0 in costs:
            raise NotApplicable("non-uniform or zero move costs")
        self.mu = costs.pop() if costs else 1
        self.adj: list[list[int]] = [[self.index[v] for v, _ in ts.moves[n]] for n in self.nodes]
        nbrs = [set(vs) for vs in self.adj]
        for u, vs in enumerate(self.adj):
            for v in vs:
                if u not in nbrs[v]:
                    raise NotApplicable("directed moves")
        self._bfs: dict[int, tuple[list[int], list[int]]] = {}

    def bfs(self, src: int) -> tuple[list[int], list[int]]:
        """Return distances (-1: unreachable) and BFS parents from ``src``, memoised."""
        got = self._bfs.get(src)
        if got is None:
            if len(self._bfs) > 4096:
                self._bfs.clear()
            got = self._bfs[src] = _bfs(self.adj, src)
        return got


#: Bounded memo of move structures (RobotTS.with_start copies share theirs).
_GRAPHS: OrderedDict[int, _Graph] = OrderedDict()
_MAX_GRAPHS = 64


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


def _bfs(adj: list[list[int]], src: int) -> tuple[list[int], list[int]]:
    dist = [-1] * len(adj)
    par = [-1] * len(adj)
    dist[src] = 0
    q = deque([src])
    while q:
        u = q.popleft()
        du = dist[u] + 1
        for v in adj[u]:
            if dist[v] < 0:
                dist[v] = du
                par[v] = u
                q.append(v)
    return dist, par


class _Tables:
    """Held-Karp over (covered conjuncts, last key cell) with lexicographic (moves, entry)."""

    def __init__(self, rb: _Robot, k: int) -> None:
        self.rb = rb
        self.k = k
        self.big = np.int64(len(rb.nodes) + 1)
        size = 1 << k
        best = np.full(size, _INF, dtype=np.int64)
        self.best_f = np.full(size, -1, dtype=np.int64)
        self.best_v = np.full(size, -1, dtype=np.int64)
        best[0] = 0
        n = len(rb.keys)
        masks = np.asarray(rb.masks, dtype=np.int64)
        for f in range(n):
            low = rb.masks[f] & -rb.masks[f]
            H, _, _ = self._run(f, low, masks, want_parents=False)
            lens = H // self.big
            ents = H % self.big
            fin = H < _INF
            cyc = np.where(fin, (lens + rb.D[:, f][None, :]) * self.big
                           + np.minimum(ents, rb.E[:, f][None, :]), _INF)
            v = np.argmin(cyc, axis=1)
            val = cyc[np.arange(size), v]
            better = val < best
            best[better] = val[better]
            self.best_f[better] = f
            self.best_v[better] = v[better]
        # superset-min closure with the source mask
        self.src = np.arange(size, dtype=np.int64)
        T = best.copy()
        for b in range(k):
            bit = 1 << b
            lo = np.arange(size)[(np.arange(size) & bit) == 0]
            hi = lo | bit
            take = T[hi] < T[lo]
            T[lo[take]] = T[hi[take]]
            self.src[lo[take]] = self.src[hi[take]]
        self.T = T
        self.t = np.where(T < _INF, T // self.big, _INF)
        self.d = np.where(T < _INF, T % self.big, _INF)

    def _run(self, f: int, low: int, masks: np.ndarray, *, want_parents: bool,
             ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        rb = self.rb
        size = 1 << self.k
        n = len(rb.keys)
        big = self.big
        H = np.full((size, n), _INF, dtype=np.int64)
        PV = np.full((size, n), -1, dtype=np.int64) if want_parents else H
        PM = np.full((size, n), -1, dtype=np.int64) if want_parents else H
        allowed = (masks & (low - 1)) == 0
        H[rb.masks[f], f] = rb.dsa[rb.keys[f]]
        pop = _popcounts(self.k)
        base = rb.masks[f]
        idx = np.arange(size)
        cand_masks = idx[((idx & base) == base) & ((idx & (low - 1)) == 0)]
        for p in range(pop[base], self.k + 1):
            Ms = cand_masks[pop[cand_masks] == p]
            if Ms.size == 0:
                continue
            Hl = H[Ms]
            live = (Hl < _INF).any(axis=1)
            Ms = Ms[live]
            if Ms.size == 0:
                continue
            Hl = Hl[live]
            lens = Hl // big
            ents = Hl % big
            key = (lens[:, :, None] + rb.D[None, :, :]) * big + np.minimum(
                ents[:, :, None], rb.E[None, :, :])
            key = np.where((Hl < _INF)[:, :, None], key, _INF)
            vbest = np.argmin(key, axis=1)
            kbest = np.take_along_axis(key, vbest[:, None, :], axis=1)[:, 0, :]
            NM = Ms[:, None] | masks[None, :]
            ok = ((masks[None, :] & ~Ms[:, None]) != 0) & allowed[None, :] & (kbest < _INF)
            if not ok.any():
                continue
            li, ui = np.nonzero(ok)
            tgt_m = NM[li, ui]
            vals = kbest[li, ui]
            np.minimum.at(H, (tgt_m, ui), vals)
            if want_parents:
                hit = H[tgt_m, ui] == vals
                PV[tgt_m[hit], ui[hit]] = vbest[li[hit], ui[hit]]
                PM[tgt_m[hit], ui[hit]] = Ms[li[hit]]
        return H, PV, PM

    def tour(self, mask: int) -> list[int]:
        """Return the key-cell indices of the optimal closed walk recorded for ``mask``."""
        m = int(self.src[mask])
        if m == 0:
            return []
        f = int(self.best_f[m])
        v = int(self.best_v[m])
        rb = self.rb
        low = rb.masks[f] & -rb.masks[f]
        _, PV, PM = self._run(f, low, np.asarray(rb.masks, dtype=np.int64), want_parents=True)
        seq = [v]
        cur_m, cur_v = m, v
        while PV[cur_m, cur_v] >= 0:
            cur_m, cur_v = int(PM[cur_m, cur_v]), int(PV[cur_m, cur_v])
            seq.append(cur_v)
        if (cur_m, cur_v) != (rb.masks[f], f):
            raise NotApplicable("internal: broken tour parents")
        return seq[::-1]


_POP: dict[int, np.ndarray] = {}


def _popcounts(k: int) -> np.ndarray:
    """Return the popcount of every mask below ``2^k`` (cached)."""
    got = _POP.get(k)
    if got is None:
        got = np.zeros(1 << k, dtype=np.int64)
        for b in range(k):
            got[1 << b:2 << b] = got[:1 << b] + 1
        _POP[k] = got
    return got


def _zeta(z: np.ndarray, k: int) -> np.ndarray:
    """Return ``sum_{S subset M} z[S]`` for every ``M`` (in place on a copy)."""
    z = z.copy()
    size = 1 << k
    for b in range(k):
        view = z.reshape(size >> (b + 1), 2, 1 << b)
        view[:, 1, :] += view[:, 0, :]
    return z


#: A prime below 2^31: counts modulo it multiply within int64.
_P = 2_147_483_647


def _coverable_mod(fams: Sequence[np.ndarray], universe: int, k: int) -> bool:
    """Return True only if sets, one per family, can cover ``universe`` (counts mod a prime).

    A nonzero count modulo ``_P`` proves a cover exists; zero is not a proof
    of absence (the count may be a multiple of ``_P``): confirm with
    :func:`_coverable`.
    """
    size = 1 << k
    idx = np.arange(size)
    sub = idx[(idx & ~universe) == 0]
    prod: np.ndarray | None = None
    for fam in fams:
        zs = _zeta(fam.astype(np.int64), k)[sub]  # entries <= 2^k: exact in int64
        prod = zs if prod is None else (prod * zs) % _P
    if prod is None:
        return universe == 0
    parity = (_popcounts(k)[universe & ~sub] & 1).astype(bool)
    total = (int(prod[~parity].sum()) - int(prod[parity].sum())) % _P
    return total != 0


def _coverable_fast(fams: Sequence[np.ndarray], universe: int, k: int) -> bool:
    """Return :func:`_coverable`, deciding by counts mod a prime first (exact either way)."""
    return _coverable_mod(fams, universe, k) or _coverable(fams, universe, k)


def _coverable(fams: Sequence[np.ndarray], universe: int, k: int) -> bool:
    """Return whether sets, one from each family (downward closed), can cover ``universe``."""
    size = 1 << k
    idx = np.arange(size)
    sub = idx[(idx & ~universe) == 0]
    obj = len(fams) * k > 62
    prod: np.ndarray | None = None
    for fam in fams:
        z = _zeta(fam.astype(object if obj else np.uint64), k)[sub]
        prod = z if prod is None else prod * z
    if prod is None:
        return universe == 0
    parity = (_popcounts(k)[universe & ~sub] & 1).astype(bool)
    if obj:
        return bool(sum(int(x) for x in prod[~parity]) - sum(int(x) for x in prod[parity]) != 0)
    with np.errstate(over="ignore"):
        total = prod[~parity].sum(dtype=np.uint64) - prod[parity].sum(dtype=np.uint64)
    return bool(total != 0)


def _recover(fams: Sequence[np.ndarray], universe: int, k: int) -> list[int]:
    """Return one set per family covering ``universe`` (a partition of it)."""
    out: list[int] = []
    rest = universe
    for i, fam in enumerate(fams):
        if i == len(fams) - 1:
            if not fam[rest]:
                raise NotApplicable("internal: recovery failed")
            out.append(rest)
            break
        cands = [s for s in np.nonzero(fam)[0].tolist() if (s & ~rest) == 0]
        cands.sort(key=lambda s: -bin(s).count("1"))
        for s in cands:
            if _coverable_mod(fams[i + 1:], rest & ~s, k) or _coverable(fams[i + 1:],
                                                                         rest & ~s, k):
                out.append(s)
                rest &= ~s
                break
        else:
            raise NotApplicable("internal: recovery failed")
    return out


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
    if zero and k > 12 and len(rbs) > 1:
        raise NotApplicable("too many conjuncts for the min-sum convolution")
    tabs = [_Tables(rb, k) for rb in rbs]
    if zero:
        sets, case = _combine_sum(tabs, full, k), "stay-free"
        lb_ok = True
    else:
        sets, case, lb_ok = _combine_max(tabs, full, k)
    return _build(rbs, tabs, sets, zero, case, lb_ok)


def _combine_sum(tabs: Sequence[_Tables], full: int, k: int) -> list[int]:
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

    Bisection on counts modulo a prime (a "yes" is a proof); the answer's
    minimality is then confirmed by the exact count at ``i - 1``, and the
    bisection redone exactly in the (unlikely) case a "no" was wrong.
    """
    for test in (_coverable_mod, _coverable):
        lo, hi = 0, n - 1
        while lo < hi:
            mid = (lo + hi) // 2
            if test(fams_at(mid), full, k):
                hi = mid
            else:
                lo = mid + 1
        if lo == 0 or not _coverable(fams_at(lo - 1), full, k):
            return lo
    raise NotApplicable("internal: exact bisection inconsistent")


def _combine_max(tabs: Sequence[_Tables], full: int, k: int) -> tuple[list[int], str, bool]:
    """Return per-robot masks with the least max cycle length, then a small latest arrival."""
    vals = sorted({max(1, int(x)) for tb in tabs for x in tb.t if x < _INF})
    if not vals:
        raise NoPlan("the robots cannot jointly serve every conjunct")

    def fams_for(L: int) -> list[np.ndarray]:
        return [tb.t <= L for tb in tabs]

    if not _coverable_fast(fams_for(vals[-1]), full, k):
        raise NoPlan("the robots cannot jointly serve every conjunct")
    L = vals[_least(len(vals), lambda i: fams_for(vals[i]), full, k)]
    # latest arrival K: families {S : some T >= S with t(T) <= L and d(T) <= K}
    closed = []
    for tb in tabs:
        dd = np.where(tb.t <= L, tb.d, _INF)
        size = 1 << k
        idx = np.arange(size)
        for b in range(k):
            bit = 1 << b
            lo_i = idx[(idx & bit) == 0]
            dd[lo_i] = np.minimum(dd[lo_i], dd[lo_i | bit])
        closed.append(dd)
    ks = sorted({int(x) for dd in closed for x in dd if x < _INF})
    K = ks[_least(len(ks), lambda i: [dd <= ks[i] for dd in closed], full, k)]
    fams = [(dd <= K) & (tb.t <= L) for dd, tb in zip(closed, tabs, strict=True)]
    sets = _recover(fams, full, k)
    # remember L for the builder
    for tb in tabs:
        tb.L = L  # type: ignore[attr-defined]
    return sets, "stay-paid", False


def _build(rbs: Sequence[_Robot], tabs: Sequence[_Tables], sets: Sequence[int], zero: bool,
           case: str, _lb_ok: bool) -> GFSolution:
    tours = [tb.tour(s) if s else [] for tb, s in zip(tabs, sets, strict=True)]
    cycles: list[list[int]] = []
    entry_d: list[int] = []
    L = getattr(tabs[0], "L", 1) if not zero else 1
    for rb, tour in zip(rbs, tours, strict=True):
        if not tour:
            cycles.append([rb.start])
            entry_d.append(0)
            continue
        if len(tour) == 1:
            segs = [(tour[0], tour[0])]
        else:
            segs = [(tour[i], tour[(i + 1) % len(tour)]) for i in range(len(tour))]
        tlen = sum(int(rb.D[a, b]) for a, b in segs)
        slack = 0 if zero else max(0, L - tlen)
        best: tuple[int, int, int] | None = None  # (ds, seg index, cell)
        for si, (a, b) in enumerate(segs):
            ra, rbw = rb.rows[a], rb.rows[b]
            on = (ra >= 0) & (ra + rbw <= rb.D[a, b] + slack)
            cand = np.where(on, rb.dsa, _INF)
            c = int(np.argmin(cand))
            if best is None or int(cand[c]) < best[0]:
                best = (int(cand[c]), si, c)
        if best is None:
            raise NotApplicable("internal: no entry")
        _, si, c = best
        a, b = segs[si]
        ka, kb = rb.keys[a], rb.keys[b]
        order = segs[si + 1:] + segs[:si]
        walk = rb.path(c, kb) if c != kb else [c]
        for x, y in order:
            walk.extend(rb.path(rb.keys[x], rb.keys[y])[1:])
        walk.extend(rb.path(ka, c)[1:])
        cyc = walk[:-1] if len(walk) > 1 else walk
        cycles.append(cyc)
        entry_d.append(best[0])
    Lj = max(1, max(len(c) if len(c) > 1 else 0 for c in cycles))
    if not zero:
        Lj = max(Lj, L)
    K = max(entry_d)
    prefix: list[tuple[Node, ...]] = []
    suffix: list[tuple[Node, ...]] = []
    for rb, cyc in zip(rbs, cycles, strict=True):
        c = cyc[0]
        to = rb.path_from_start(c)
        pos = to + [c] * (K + 1 - len(to))
        prefix.append(tuple(rb.nodes[i] for i in pos[:K]))
        full_cyc = cyc + [c] * (Lj - len(cyc)) if len(cyc) > 1 else [c] * Lj
        suffix.append(tuple(rb.nodes[i] for i in full_cyc))
    proven = zero or K == 0
    return GFSolution(prefix=tuple(prefix), suffix=tuple(suffix), prefix_optimal=proven,
                      prefix_lower_bound=0, case=case)
