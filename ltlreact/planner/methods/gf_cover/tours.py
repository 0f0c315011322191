"""``gf-cover``'s Held-Karp tables: closed key walks per set of conjuncts.

:class:`Lex` runs Held-Karp over (covered conjuncts, last key) with the
lexicographic value (moves, entry distance); :class:`Tour` is the
start-free plain-TSP case of one robot; :func:`key_path` backtracks the
stay-paid path tables of :func:`._kernels.hamiltonian_paths`. The loops are
the compiled kernels of :mod:`._kernels`.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from ltlreact.errors import NotApplicable
from ltlreact.planner.methods import kernels
from ltlreact.planner.methods.gf_cover.graph import INF, INF32, GfRobot

__all__ = ["Lex", "Tour", "tour_lengths", "key_path", "enter"]


class Lex:
    """Held-Karp over (covered conjuncts, last key) with lexicographic (moves, entry).

    ``full_only``: only the full set is wanted (one robot), so only keys of
    conjunct 0 are roots and each root's run keeps its parent links.
    """

    def __init__(self, rb: GfRobot, k: int, *, full_only: bool, lengths_only: bool = False
                 ) -> None:
        K = kernels("gf_cover")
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
        if top < INF32:  # int32 halves the table: Held-Karp is memory-bound
            self.H = np.empty((size, n), dtype=np.int32)
            self.inf: Any = np.int32(INF32)
        else:
            self.H = np.empty((size, n), dtype=np.int64)
            self.inf = INF
        self._root = -1  # the root whose run self.H holds
        if full_only:
            full = size - 1
            best = np.full(size, INF, dtype=np.int64)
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
                               | np.minimum(row & mask_e, self.E[:, f]), INF)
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
        fin = self.T < INF
        self.t = np.where(fin, self.T >> self.sh, INF)
        self.d = np.where(fin, self.T & ((np.int64(1) << self.sh) - 1), INF)

    def _run(self, f: int) -> None:
        if self._root != f:
            rb = self.rb
            if rb.bits:
                kernels("gf_cover").held_karp_root_bits(self.k, rb.masks_a, rb.D, self.E, self.dsk,
                                               self.sh, f, self.H, self.inf)
            else:
                kernels("gf_cover").held_karp_root(self.k, rb.masks_a, rb.D, self.E, self.dsk,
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
        return enter(self.rb, self.tour(mask))


def enter(rb: GfRobot, tour: Sequence[int]) -> tuple[list[int], int]:
    """Return the closed key walk ``tour`` entered at its cell closest to the start, and that entry.

    The entry lies on the segment ``(last, first)`` of least ``E`` after
    rotating the walk; an empty ``tour`` is the robot staying at its start.
    """
    tour = list(tour)
    if not tour:
        return [rb.start], 0
    # the segment (last, first) of least E, then its closest cell (E is that distance)
    si = min(range(len(tour)), key=lambda i: int(rb.E[tour[i - 1], tour[i]]))
    a, b = tour[si - 1], tour[si]
    on = (rb.rows[a] >= 0) & (rb.rows[a].astype(np.int64) + rb.rows[b] == rb.D[a, b])
    cand = np.where(on & (rb.ds >= 0), rb.ds, INF32)
    c = int(np.argmin(cand))
    e = int(cand[c])
    if e != int(rb.E[a, b]):
        raise NotApplicable("internal: entry table mismatch")
    order = tour[si:] + tour[:si]
    return rb.walk(order, c), e


class Tour:
    """One robot whose keys serve distinct single conjuncts: its optimal tours, start-free.

    ``H`` is the length-only Held-Karp table from the key of conjunct 0 and
    ``L`` the optimal tour length; neither depends on the start. An edge
    ``{a, b}`` lies on some optimal tour iff it joins two *tight* states
    (:func:`._kernels.optimal_edges`), and the robot's
    least entry is the least ``E[a, b]`` over those edges: the optimum of
    the lexicographic DP of :class:`Lex`, but only ``E`` depends on the
    start, so a re-plan from another cell reuses the rest. The plan depends
    only on the question (least ``(E, a, b)``, then fixed backtracking), not
    on whether the tables were kept.
    """

    def __init__(self, rb: GfRobot, k: int) -> None:
        n = len(rb.keys)
        self.k = k
        self.D = rb.D
        self.f = 0  # key m serves conjunct m: the root serves conjunct 0
        self.sh = 0  # lengths only
        self.H = np.empty((1 << k, n), dtype=np.int32)
        kernels("gf_cover").held_karp_root_bits(
            k, rb.masks_a, rb.D, np.zeros((n, n), dtype=np.int64), np.zeros(n, dtype=np.int64),
            np.int64(0), self.f, self.H, np.int32(INF32))
        row = self.H[(1 << k) - 1].astype(np.int64)
        self.L = int(np.min(np.where(row < INF32, row + rb.D[:, self.f], INF)))
        self._opt: np.ndarray | None = None
        self._edges: dict[tuple[int, int], tuple[int, int]] = {}

    def optimal(self) -> np.ndarray:
        if self._opt is None:
            self._opt = kernels("gf_cover").optimal_edges(self.H, self.D, self.k, self.f,
                                                 np.int64(self.sh), self.L)
        return self._opt

    def edge(self, a: int, b: int) -> tuple[int, int]:
        """Return (shortest tour through edge ``a -> b``, set covered up to ``a``)."""
        got = self._edges.get((a, b))
        if got is None:
            v, x = kernels("gf_cover").forced_edge(self.H, self.D, self.k, self.f, a, b,
                                          np.int64(self.sh))
            got = self._edges[(a, b)] = (int(v), int(x))
        return got

    def back(self, S: int, j: int) -> list[int]:
        """Return the keys of the root's walk covering exactly ``S`` and ending at ``j``."""
        H, D, sh = self.H, self.D, self.sh
        inf = INF32 >> sh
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


def tour_lengths(rb: GfRobot, k: int) -> np.ndarray:
    """Return the superset-closed fewest moves of a closed walk covering each set."""
    return Lex(rb, k, full_only=False, lengths_only=True).T


def key_path(idx_a: np.ndarray, pool: np.ndarray, masks: Sequence[int], D: np.ndarray, T: int,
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
                if hp < INF32 and hp + int(D[p, cur]) == h:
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
