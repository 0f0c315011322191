"""``gf-cover``'s solver: one optimal lasso for ``GF(|D_1) & .. & GF(|D_k)``.

:func:`solve_gf` picks the case (one robot, all stays free, all stays
paid), combines the tables of :mod:`.tours` and :mod:`.cover`, and
assembles the per-robot paths. The module docstring of
:mod:`ltlreact.planner.methods.gf_cover` says why each case is exact.
"""

from __future__ import annotations

import bisect
import functools
import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ltlreact.errors import NoPlan, NotApplicable
from ltlreact.planner.cache import PlannerCache
from ltlreact.planner.methods import kernels
from ltlreact.planner.methods.gf_cover.cover import (
    combine_sum,
    covers,
    least,
    min_max_pair,
    recover,
)
from ltlreact.planner.methods.gf_cover.graph import (
    INF,
    INF32,
    MAX_CONJUNCTS,
    MAX_PATH_TABLE,
    GfRobot,
    MoveGraph,
    OutOfReach,
)
from ltlreact.planner.methods.gf_cover.plain import REDUCE_FREE_FROM, GFSolution, assemble
from ltlreact.planner.methods.gf_cover.tours import Lex, Tour, key_path, tour_lengths
from ltlreact.ts import RobotTS

__all__ = ["GFSolution", "solve_gf", "assemble"]


def solve_gf(robots: Sequence[RobotTS], conj: Sequence[frozenset[str]],
             cache: PlannerCache, *, deadline: float | None = None) -> GFSolution:
    """Return an optimal lasso for ``GF(|D_1) & ..`` over ``conj``; see the module docstring.

    Tables that do not depend on the starts are kept in ``cache``. Raise
    :class:`~ltlreact.errors.NotApplicable` when a precondition fails,
    :class:`~.graph.OutOfReach` (one of them) when the tables are too large
    or ``deadline`` (``time.monotonic()``) passes between two stages, and
    :class:`~ltlreact.errors.NoPlan` when some conjunct cannot be served.
    """
    k = len(conj)
    if k > MAX_CONJUNCTS and len(robots) == 1:
        raise OutOfReach("too many conjuncts")
    rbs = [GfRobot(r, conj, cache) for r in robots]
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
        small = (len(rb.keys) * (int(finite.max()) if finite.size else 0) + 2) < INF32
        if rb.bits and k >= 2 and small:  # a plain TSP: start-free tables, kept for re-plans
            tour = rb.g.memo(("tour", k, *rb.signature[1:]), functools.partial(Tour, rb, k))
            return _solve_tour(rb, k, zero, tour)
        lex = Lex(rb, k, full_only=True)
        if lex.T[full] >= INF:
            raise NoPlan("the robots cannot jointly serve every conjunct")
        walk, e = lex.entry_walk(full)
        return assemble(rbs, [walk], [e], zero, "stay-free" if zero else "stay-paid",
                         max(1, int(lex.t[full])), proven=True)
    if zero and k >= REDUCE_FREE_FROM:
        return _solve_free_reduced(robots, conj, rbs, cache)
    if zero:
        tabs = [Lex(rb, k, full_only=False) for rb in rbs]
        sets = combine_sum(tabs, full, k)
        walks, entries = zip(*(tb.entry_walk(s) for tb, s in zip(tabs, sets, strict=True)),
                             strict=True)
        return assemble(rbs, list(walks), list(entries), True, "stay-free", 1, proven=True)
    return _solve_paid(rbs, k, full, robots, conj, cache, deadline)


def _check_deadline(deadline: float | None) -> None:
    """Raise :class:`OutOfReach` when ``deadline`` has passed."""
    if deadline is not None and time.monotonic() > deadline:
        raise OutOfReach("the planner's deadline passed during the exact search")


def _solve_tour(rb: GfRobot, k: int, zero: bool, tour: Tour) -> GFSolution:
    """Plan one robot of the plain-TSP case from its start with its (kept) tour tables."""
    if tour.L >= INF:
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
    cand = np.where(on & (rb.ds >= 0), rb.ds, INF32)
    c = int(np.argmin(cand))
    if int(cand[c]) != e:
        raise NotApplicable("internal: entry table mismatch")
    return assemble([rb], [rb.walk(order, c)], [e], zero, "stay-free" if zero else "stay-paid",
                     max(1, tour.L), proven=True)


#: Reduce by private conjuncts past this many conjuncts (paid stays, several robots) ...
REDUCE_PAID_FROM = 17
#: ... and past :data:`REDUCE_FREE_FROM` with free stays (the min-sum convolution is 3^k;
#: defined in :mod:`.plain`, whose plain-Python route stops below it).


@dataclass(frozen=True)
class _Side:
    """One robot in a cover over the *shared* conjuncts (see :func:`_reduce`).

    ``rb`` is the robot over its own conjunct list (the shared ones, bits
    ``0 .. ku-1``, then its private ones), ``k`` that list's length and
    ``F`` the mask of its private conjuncts, which every set it takes holds.
    """

    rb: GfRobot
    k: int
    F: int

    def project(self, table: np.ndarray, ku: int) -> np.ndarray:
        """Return ``table[S | F]`` for every set ``S`` of shared conjuncts."""
        return table[np.arange(1 << ku, dtype=np.int64) | self.F]


def _reduce(robots: Sequence[RobotTS], conj: Sequence[frozenset[str]], rbs: Sequence[GfRobot],
            cache: PlannerCache) -> tuple[list[_Side], int, list[int]]:
    """Split the conjuncts into shared ones and each robot's *private* ones.

    A conjunct that only one robot can serve is in that robot's set in every
    cover, so a cover of all conjuncts is a cover of the shared ones (those
    served by two robots or more) by sets ``S_i`` with robot ``i`` taking
    ``S_i`` plus its private conjuncts: the tables over ``2^k`` subsets
    become tables over ``2^(shared + own private)``, and the optimum is the
    same (the same covers, the same walks). Returns the sides, the number of
    shared conjuncts and their indices in ``conj``.
    """
    k = len(conj)
    by = [[i for i, rb in enumerate(rbs) if any(m >> j & 1 for m in rb.masks)] for j in range(k)]
    shared = [j for j in range(k) if len(by[j]) >= 2]
    ku = len(shared)
    sides = []
    for i, ts in enumerate(robots):
        own = [j for j in range(k) if by[j] == [i]]
        sub = [conj[j] for j in shared] + [conj[j] for j in own]
        ki = len(sub)
        sides.append(_Side(GfRobot(ts, sub, cache), ki, ((1 << ki) - 1) ^ ((1 << ku) - 1)))
    return sides, ku, shared


def _side_lengths(sd: _Side, ku: int) -> np.ndarray:
    """Return a side's tour lengths on the sets it can take (those holding its private set ``F``).

    A side always takes its private conjuncts, so only ``t[S | F]`` is read
    (:meth:`_Side.project`). With one private conjunct ``p`` served by one
    key ``g`` (a UAV's charger) and every key serving one conjunct, those
    are the closed walks through ``g``: one Held-Karp run rooted at ``g``
    (``2^ku`` sets, instead of ``2^(ku+1)`` sets from every root: about a
    third of the time on the stretch UAVs), then the superset minimum over
    the sets with ``p``. The same values as :func:`~.tours.tour_lengths`
    there, and ``INF`` on the sets without ``p`` (never read). Otherwise the
    full table of :func:`~.tours.tour_lengths`.
    """
    rb = sd.rb
    n = len(rb.keys)
    top = 1 << ku
    # one key per conjunct, sorted by mask: key m serves shared conjunct m, key ku the private
    if sd.k != ku + 1 or not rb.bits or n != ku + 1 or rb.masks != [1 << m for m in range(n)]:
        return tour_lengths(rb, sd.k)
    perm = np.asarray([ku, *range(ku)], dtype=np.int64)  # the private key first: the root
    D = np.ascontiguousarray(rb.D[np.ix_(perm, perm)])
    masks = np.asarray([1 << m for m in range(n)], dtype=np.int64)
    K = kernels("gf_cover")
    H = np.empty((top << 1, n), dtype=np.int32)
    K.held_karp_root_bits(ku + 1, masks, D, np.zeros((n, n), dtype=np.int64),
                          np.zeros(n, dtype=np.int64), np.int64(0), 0, H, np.int32(INF32))
    with_p, _ = K.superset_min(K.close_rooted(H, D, 0), ku)
    return np.concatenate([np.full(top, INF, dtype=np.int64), with_p])


def _candidates(tabs: Sequence[np.ndarray], ku: int) -> list[int]:
    """Return the values a min-max cover over superset-closed ``tabs`` can take, pruned below.

    Every cover gives each robot some set (at least the empty one: value
    ``tab[0]``) and puts every conjunct ``j`` in some robot's set (value at
    least ``min_i tab_i[{j}]``, the tables growing with the set), so the
    optimum is at least the largest of these; smaller values are dropped
    (fewer bisection steps, the same least value).
    """
    lb = max(int(t[0]) for t in tabs)
    for j in range(ku):
        lb = max(lb, min(int(t[1 << j]) for t in tabs))
    seen: set[bytes] = set()
    parts = []
    for t in tabs:  # robots alike have equal tables: each distinct one once
        key = t.tobytes()
        if key not in seen:
            seen.add(key)
            parts.append(t[(t >= lb) & (t < INF)])
    vals = np.concatenate(parts) if parts else np.zeros(0, dtype=np.int64)
    if not vals.size:
        return []
    top = int(vals.max())
    if top - lb <= 4 * vals.size:  # small integers: a histogram instead of a sort
        return (np.flatnonzero(np.bincount(vals - lb, minlength=top - lb + 1)) + lb).tolist()
    return [int(x) for x in np.unique(vals)]


def _hint(g: MoveGraph, key: tuple[Any, ...], vals: Sequence[int]) -> int | None:
    """Return the index in ``vals`` of the answer last given under ``key`` (a probe order only)."""
    last = g.hints.get(key)
    if last is None or not vals:
        return None
    return min(len(vals) - 1, bisect.bisect_left(vals, last))


def _remember(g: MoveGraph, key: tuple[Any, ...], value: int) -> None:
    """Keep ``value`` as the hint of ``key`` (a few hundred at most)."""
    if len(g.hints) >= 256 and key not in g.hints:
        g.hints.clear()
    g.hints[key] = value


def _solve_paid(rbs: Sequence[GfRobot], k: int, full: int, robots: Sequence[RobotTS] = (),
                conj: Sequence[frozenset[str]] = (), cache: PlannerCache | None = None,
                deadline: float | None = None) -> GFSolution:
    """Several robots that pay for every step: least cycle ``L``, then least latest entry.

    Past :data:`REDUCE_PAID_FROM` conjuncts the cover runs over the shared
    conjuncts only (:func:`_reduce`); below it every conjunct is shared
    (the plans of the smaller instances stay as they were).
    """
    shared: list[int] = []
    if k >= REDUCE_PAID_FROM and cache is not None:
        sides, ku, shared = _reduce(robots, conj, rbs, cache)
    else:
        sides, ku = [_Side(rb, k, 0) for rb in rbs], k
    if ku > MAX_CONJUNCTS or any(sd.k > MAX_CONJUNCTS for sd in sides):
        raise OutOfReach("too many shared conjuncts")
    rbs = [sd.rb for sd in sides]
    fullu = (1 << ku) - 1
    K = kernels("gf_cover")
    # superset-closed tour lengths t_i, and L, depend on keys and masks, not on starts
    ts_own = [sd.rb.g.memo(("t", sd.k, *sd.rb.signature[1:]),
                           functools.partial(_side_lengths, sd, ku) if shared else
                           functools.partial(tour_lengths, sd.rb, sd.k)) for sd in sides]
    ts = [sd.project(t, ku) for sd, t in zip(sides, ts_own, strict=True)]

    def least_cycle() -> int:
        if len(rbs) == 2:
            got, _ = min_max_pair(ts[0], ts[1], fullu)
            return got
        vals = _candidates(ts, ku)
        if not vals or not covers([t < INF for t in ts], fullu, ku, exact=True):
            return int(INF)
        hkey = ("L", ku, len(rbs))
        got = vals[least(len(vals), lambda i: [t <= vals[i] for t in ts], fullu, ku,
                         hint=_hint(rbs[0].g, hkey, vals))]
        _remember(rbs[0].g, hkey, got)
        return got

    # keyed by the graphs themselves (kept alive by the key), not their ids
    Lstar = rbs[0].g.memo(("L", ku, tuple((sd.rb.g, sd.k, *sd.rb.signature[1:])
                                          for sd in sides)), least_cycle)
    if Lstar >= INF:
        raise NoPlan("the robots cannot jointly serve every conjunct")
    _check_deadline(deadline)
    L = max(1, Lstar)
    paths: dict[tuple[Any, ...], tuple[np.ndarray, np.ndarray]] = {}
    es: list[np.ndarray] = []
    picks: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []
    for sd in sides:
        rb = sd.rb
        rows = max(1, MAX_PATH_TABLE // max(1, len(rb.keys)))
        got = rb.g.memo(("H", sd.k, L, *rb.signature[1:]),
                        functools.partial(K.hamiltonian_paths, sd.k, rb.masks_a, rb.D, L, rb.bits,
                                          rows))
        if got[2] < 0:
            return _paid_unproven(sides, ku, L, ts)
        idx, pool = got[0], got[1]
        paths[rb.signature] = (idx, pool)
        R = K.detour_table(rb.rows, rb.ds, L)
        e, ea, eb = K.entry_of_sets(idx, pool, rb.D, R, rb.masks_a, L, sd.k)
        if sd.F == 0:
            e[0] = 0  # no conjunct: the robot stays at its start
        ec, src = K.superset_min(e, sd.k)
        es.append(sd.project(ec, ku))
        picks.append((sd.project(src, ku), ea, eb))
    _check_deadline(deadline)
    if len(rbs) == 2:
        Kstar, s0 = min_max_pair(es[0], es[1], fullu)
        if Kstar >= INF:
            raise NotApplicable("internal: no entry within the cycle bound")
        sets = [s0, fullu ^ s0]
    else:
        kv = _candidates(es, ku)
        hkey = ("K", ku, tuple(rb.ts.name for rb in rbs))
        Kstar = kv[least(len(kv), lambda i: [e <= kv[i] for e in es], fullu, ku,
                         hint=_hint(rbs[0].g, hkey, kv))]
        _remember(rbs[0].g, hkey, Kstar)
        sets = recover([e <= Kstar for e in es], fullu, ku)
    walks: list[list[int]] = []
    entries: list[int] = []
    for sd, s, (src, ea, eb) in zip(sides, sets, picks, strict=True):
        rb = sd.rb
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
        cand = np.where(on, rb.ds, INF32)
        c = int(np.argmin(cand))
        keyseq = key_path(idx[a], pool, rb.masks, rb.D, T, a, b)
        walks.append(rb.walk(keyseq, c))
        entries.append(int(cand[c]))
    if max(entries) != Kstar:
        raise NotApplicable("internal: recovered entry differs from the optimum")
    return assemble(rbs, walks, entries, False, "stay-paid", L, proven=True)


class _Projected:
    """A :class:`Lex` table seen over the shared conjuncts (what :func:`combine_sum` reads)."""

    def __init__(self, tb: Lex, sd: _Side, ku: int) -> None:
        self.rb = tb.rb
        self.T, self.t, self.d = (sd.project(x, ku) for x in (tb.T, tb.t, tb.d))


def _solve_free_reduced(robots: Sequence[RobotTS], conj: Sequence[frozenset[str]],
                        rbs: Sequence[GfRobot], cache: PlannerCache) -> GFSolution:
    """Several stay-free robots, many conjuncts: the min-sum split over the shared ones."""
    sides, ku, _ = _reduce(robots, conj, rbs, cache)
    if ku > 12 or any(sd.k > MAX_CONJUNCTS for sd in sides):
        raise OutOfReach("too many shared conjuncts for the min-sum convolution")
    tabs = [Lex(sd.rb, sd.k, full_only=False) for sd in sides]
    proj = [_Projected(tb, sd, ku) for tb, sd in zip(tabs, sides, strict=True)]
    sets = combine_sum(proj, (1 << ku) - 1, ku)  # type: ignore[arg-type]
    walks, entries = zip(*(tb.entry_walk(s | sd.F) for tb, sd, s in zip(tabs, sides, sets,
                                                                         strict=True)),
                         strict=True)
    return assemble([sd.rb for sd in sides], list(walks), list(entries), True, "stay-free", 1,
                     proven=True)


def _paid_unproven(sides: Sequence[_Side], ku: int, L: int,
                   ts: Sequence[np.ndarray]) -> GFSolution:
    """Fallback for tables too large to prove the entry: least entries of optimal walks only."""
    fullu = (1 << ku) - 1
    tabs = [Lex(sd.rb, sd.k, full_only=False) for sd in sides]
    closed = [np.where(tb.t <= L, tb.d, INF) for tb in tabs]
    closed = [sd.project(kernels("gf_cover").superset_min(c, sd.k)[0], ku)
              for sd, c in zip(sides, closed, strict=True)]
    kv = sorted({int(x) for c in closed for x in np.unique(c) if x < INF})
    Kf = kv[least(len(kv), lambda i: [c <= kv[i] for c in closed], fullu, ku)]
    fams = [(c <= Kf) & (t <= L) for c, t in zip(closed, ts, strict=True)]
    sets = recover(fams, fullu, ku)
    walks, entries = zip(*(tb.entry_walk(s | sd.F) for tb, sd, s in zip(tabs, sides, sets,
                                                                         strict=True)),
                         strict=True)
    return assemble([sd.rb for sd in sides], list(walks), list(entries), False, "stay-paid", L,
                     proven=False)
