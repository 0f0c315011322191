"""Compiled loops of the ``gf-cover`` method (:mod:`ltlreact.planner.methods.gf_cover`).

Each function is a plain loop over integer arrays, compiled by numba
(``cache=True``: the machine code is kept in ``__pycache__`` and reused by
later processes). They hold no planning logic of their own: the module
docstring of :mod:`~ltlreact.planner.methods.gf_cover` states what they compute and
why it is exact.

Conventions: cells and key cells are integer indices; ``-1`` in a distance
row means unreachable; a conjunct set is a bit mask over the ``k``
conjuncts; ``INF`` marks a missing value.
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["INF", "bfs_rows", "key_matrices", "held_karp", "held_karp_root",
           "held_karp_root_bits",
           "superset_min", "hamiltonian_paths", "detour_table", "entry_of_sets",
           "zeta_count", "close_rooted",
           "cover_total_mod", "union_counts_mod", "forced_edge",
           "optimal_edges"]

#: Marks a missing value in int64 tables.
INF = np.int64(1) << np.int64(60)


@njit(cache=True)
def bfs_rows(indptr, indices, srcs):  # type: ignore[no-untyped-def]
    """Return BFS distances and parents (toward the source) from every source, one row each."""
    n = indptr.shape[0] - 1
    m = srcs.shape[0]
    dist = np.full((m, n), -1, np.int32)
    par = np.full((m, n), -1, np.int32)
    queue = np.empty(n, np.int32)
    for r in range(m):
        s = srcs[r]
        dist[r, s] = 0
        head = 0
        tail = 1
        queue[0] = s
        while head < tail:
            u = queue[head]
            head += 1
            du = dist[r, u] + 1
            for e in range(indptr[u], indptr[u + 1]):
                v = indices[e]
                if dist[r, v] < 0:
                    dist[r, v] = du
                    par[r, v] = u
                    queue[tail] = v
                    tail += 1
    return dist, par


@njit(cache=True)
def key_matrices(rows, keys, ds):  # type: ignore[no-untyped-def]
    """Return ``D`` (key-to-key distances) and ``E`` (closest start distance on a shortest path).

    ``E[a, b]`` is the least ``ds[c]`` over the cells ``c`` lying on some
    shortest path between keys ``a`` and ``b``.
    """
    n = keys.shape[0]
    cells = rows.shape[1] if n else 0
    D = np.zeros((n, n), np.int64)
    E = np.zeros((n, n), np.int64)
    for a in range(n):
        for b in range(n):
            D[a, b] = rows[a, keys[b]]
    for a in range(n):
        for b in range(a, n):
            best = INF
            dab = D[a, b]
            for c in range(cells):
                ra = rows[a, c]
                if ra >= 0 and ra + rows[b, c] == dab and ds[c] < best:
                    best = ds[c]
            E[a, b] = best
            E[b, a] = best
    return D, E


@njit(cache=True)
def held_karp_root(k, masks, D, E, dsk, sh, f, H, inf):  # type: ignore[no-untyped-def]
    """Fill ``H[S, j]`` for root key ``f``: the least ``(length << sh) + entry`` of a key walk.

    The walk starts at ``f``, ends at ``j`` and covers exactly ``S``; only
    keys with no conjunct below ``f``'s lowest are used (a walk is rooted
    at a key of its set's lowest conjunct). The *entry* is the least start
    distance of a cell on the walk (``E`` per shortest-path segment, ``dsk``
    at the root), kept below ``2^sh``; ``inf`` marks a missing value, in
    ``H``'s dtype. Only the rows of the sets the root can reach are written
    (all of each such row). Pull form: row ``T`` reads only its
    predecessors' rows, which keeps the table walk cache-friendly.
    """
    n = masks.shape[0]
    big = np.int64(1) << sh
    DT = D.T.copy()
    ET = E.T.copy()
    served = 0
    for m in range(n):
        served |= masks[m]
    mf = masks[f]
    low = mf & -mf
    free = served & ~mf & ~(low - 1)  # conjuncts no key serves never enter a set
    X = 0
    while True:  # submasks in increasing order: every set after its subsets
        T = mf | X
        for m in range(n):
            mm = masks[m]
            best = np.int64(inf)
            if (mm & (low - 1)) == 0 and (mm & ~T) == 0:
                base = T & ~mm
                y = (mm - 1) & mm  # P = base | y over proper submasks y of mm
                while True:
                    P = base | y
                    if (P & mf) == mf:
                        for j in range(n):  # dense and branchless (missing: >= inf)
                            h = np.int64(H[P, j])
                            en = h & (big - 1)
                            e = ET[m, j]
                            e3 = e if e < en else en
                            w = (((h >> sh) + DT[m, j]) << sh) + e3
                            best = w if w < best else best
                    if y == 0:
                        break
                    y = (y - 1) & mm
            H[T, m] = best if best < inf else np.int64(inf)
        if X == 0:
            H[mf, f] = dsk[f]
        if X == free:
            break
        X = (X - free) & free


@njit(cache=True)
def held_karp_root_bits(k, masks, D, E, dsk, sh, f, H, inf):  # type: ignore[no-untyped-def]
    """:func:`held_karp_root` when every key serves one conjunct, no two the same (a TSP).

    Same table; the loops visit only the keys added to each set.
    """
    n = masks.shape[0]
    big = np.int64(1) << sh
    DT = D.T.copy()
    ET = E.T.copy()
    keyof = np.zeros(37, np.int64)  # key serving a conjunct, by its bit's residue mod 37
    served = 0
    for m in range(n):
        keyof[masks[m] % 37] = m
        served |= masks[m]
    mf = masks[f]
    free = served & ~mf & ~(mf - 1)
    X = 0
    while True:
        T = mf | X
        for j in range(n):
            H[T, j] = inf
        if X == 0:
            H[mf, f] = dsk[f]
        xs = X
        while xs:
            bm = xs & -xs
            xs ^= bm
            m = keyof[bm % 37]
            P = T ^ bm
            best = np.int64(inf)
            for j in range(n):  # dense and branchless: rows are reset to inf, LLVM vectorises
                h = np.int64(H[P, j])
                en = h & (big - 1)
                e = ET[m, j]
                e3 = e if e < en else en
                w = (((h >> sh) + DT[m, j]) << sh) + e3
                best = w if w < best else best
            best = best if best < inf else np.int64(inf)
            H[T, m] = best
        if X == free:
            break
        X = (X - free) & free


@njit(cache=True)
def held_karp(k, masks, D, E, dsk, sh, roots, H, inf, bits):  # type: ignore[no-untyped-def]
    """Return, per exact conjunct set, the least ``(length << sh) + entry`` closed walk.

    Runs :func:`held_karp_root` from every key ``f`` with ``roots[f]`` (in
    the scratch table ``H``) and closes each walk back to its root. Also
    returns each set's root and last key.
    """
    size = 1 << k
    n = masks.shape[0]
    big = np.int64(1) << sh
    best = np.full(size, INF, np.int64)
    best_f = np.full(size, -1, np.int64)
    best_v = np.full(size, -1, np.int64)
    served = 0
    for m in range(n):
        served |= masks[m]
    for f in range(n):
        if not roots[f]:
            continue
        if bits:
            held_karp_root_bits(k, masks, D, E, dsk, sh, f, H, inf)
        else:
            held_karp_root(k, masks, D, E, dsk, sh, f, H, inf)
        mf = masks[f]
        low = mf & -mf
        free = served & ~mf & ~(low - 1)
        X = 0
        while True:
            S = mf | X
            for j in range(n):
                h = np.int64(H[S, j])
                if h >= inf:
                    continue
                ln = h >> sh
                en = h & (big - 1)
                e2 = E[j, f] if E[j, f] < en else en
                v = ((ln + D[j, f]) << sh) + e2
                if v < best[S]:
                    best[S] = v
                    best_f[S] = f
                    best_v[S] = j
            if X == free:
                break
            X = (X - free) & free
    return best, best_f, best_v


@njit(cache=True)
def close_rooted(H, D, f):  # type: ignore[no-untyped-def]
    """Return, per set ``X`` of the conjuncts above ``f``'s bit 0, the closed walk from ``f``.

    ``H`` is a lengths-only table of :func:`held_karp_root_bits` from root
    ``f`` serving conjunct 0 (rows ``1 | (X << 1)``); the walk closes back to
    ``f``: ``min_j H[.., j] + D[j, f]`` (``INF`` when there is none).
    """
    half = H.shape[0] // 2
    n = H.shape[1]
    inf = np.int64(1 << 30)
    out = np.full(half, INF, np.int64)
    for X in range(half):
        T = 1 | (X << 1)
        best = INF
        for j in range(n):
            h = np.int64(H[T, j])
            if h < inf:
                v = h + D[j, f]
                if v < best:
                    best = v
        out[X] = best
    return out


@njit(cache=True)
def superset_min(vals, k):  # type: ignore[no-untyped-def]
    """Return ``min over T >= S of vals[T]`` for every ``S``, and the ``T`` attaining it."""
    size = 1 << k
    out = vals.copy()
    src = np.arange(size).astype(np.int64)
    for b in range(k):
        bit = 1 << b
        for S in range(size):
            if S & bit:
                continue
            T = S | bit
            if out[T] < out[S]:
                out[S] = out[T]
                src[S] = src[T]
    return out, src


@njit(cache=True)
def hamiltonian_paths(k, masks, D, limit, bits, max_rows):  # type: ignore[no-untyped-def]
    """Return the fewest moves of key walks from ``a`` to ``b`` covering exactly ``S``.

    Only walks that can still close into a cycle of at most ``limit`` moves
    are kept (a partial walk ``a .. j`` of length ``h`` closes in at least
    ``h + D[j, a]`` moves, by the triangle inequality; so every prefix of a
    kept walk is kept, and the kept values do not depend on ``limit``). The
    table is sparse: ``idx[a, S]`` is the row of ``pool`` holding
    ``(a, S, .)`` (``-1``: no such walk), and ``pool[row, b]`` the moves
    (``2^30``: none). Returns ``(idx, pool, used)``; ``used == -1`` when
    more than ``max_rows`` rows would be needed (the caller then gives up).

    Push form over the kept rows only: a row ``(a, P)`` extends its walks
    ``a .. j`` to every key ``m`` adding a conjunct (``S = P | masks[m]``),
    rows taken in order of ``|S|`` (a row's walks all come from rows of
    smaller sets, so a row is final when its turn comes). Only the kept
    rows are visited, not all ``2^k`` sets. ``bits`` is accepted for the
    callers' signature (the push form needs no special case).
    """
    size = 1 << k
    n = masks.shape[0]
    inf = np.int32(1 << 30)
    idx = np.full((n, size), -1, np.int32)
    cap = max(1, min(max_rows, 1024))
    pool = np.empty((cap, n), np.int32)
    rowS = np.empty(cap, np.int64)
    used = 0
    pop = np.zeros(n, np.int64)
    for m in range(n):
        x = masks[m]
        while x:
            x &= x - 1
            pop[m] += 1
    for a in range(n):
        first = used
        if used == max_rows:
            return idx, pool, -1
        if used == pool.shape[0]:
            bigger = np.empty((min(max_rows, 2 * used), n), np.int32)
            bigger[:used] = pool[:used]
            pool = bigger
            rs = np.empty(bigger.shape[0], np.int64)
            rs[:used] = rowS[:used]
            rowS = rs
        idx[a, masks[a]] = used
        rowS[used] = masks[a]
        for m in range(n):
            pool[used, m] = inf
        pool[used, a] = 0
        used += 1
        # rows of a by set size: count sizes present, then scan per size
        lo = pop[a]
        for level in range(lo, k + 1):
            found = False
            for r in range(first, used):
                S = rowS[r]
                c = 0
                x = S
                while x:
                    x &= x - 1
                    c += 1
                if c != level:
                    continue
                found = True
                for j in range(n):
                    h = np.int64(pool[r, j])
                    if h >= inf:
                        continue
                    for m in range(n):
                        mm = masks[m]
                        if (mm & ~S) == 0:
                            continue
                        v = h + D[j, m]
                        if v + D[m, a] > limit:
                            continue
                        T = S | mm
                        r2 = idx[a, T]
                        if r2 < 0:
                            if used == max_rows:
                                return idx, pool, -1
                            if used == pool.shape[0]:  # grow the pool geometrically
                                bigger = np.empty((min(max_rows, 2 * used), n), np.int32)
                                bigger[:used] = pool[:used]
                                pool = bigger
                                rs = np.empty(bigger.shape[0], np.int64)
                                rs[:used] = rowS[:used]
                                rowS = rs
                            r2 = used
                            idx[a, T] = r2
                            rowS[r2] = T
                            for q in range(n):
                                pool[r2, q] = inf
                            used += 1
                        if v < pool[r2, m]:
                            pool[r2, m] = np.int32(v)
            if not found and level > lo:
                # no row of this size; larger rows may still exist (a key adds several
                # conjuncts), so continue unless none is left
                more = False
                for r in range(first, used):
                    S = rowS[r]
                    c = 0
                    x = S
                    while x:
                        x &= x - 1
                        c += 1
                    if c > level:
                        more = True
                        break
                if not more:
                    break
    return idx, pool, used


@njit(cache=True)
def detour_table(rows, ds, limit):  # type: ignore[no-untyped-def]
    """Return ``R[a, b, r]``: least ``ds[c]`` over cells with ``d(a, c) + d(c, b) <= r``.

    ``rows`` are the key cells' distance rows, ``ds`` the start's; ``r``
    runs from 0 to ``limit``; ``INF`` where no cell qualifies.
    """
    n = rows.shape[0]
    cells = rows.shape[1] if n else 0
    R = np.full((n, n, limit + 1), INF, np.int64)
    for a in range(n):
        for b in range(a, n):
            for c in range(cells):
                ra = rows[a, c]
                rb = rows[b, c]
                if ra < 0 or rb < 0 or ds[c] < 0:
                    continue
                s = ra + rb
                if s <= limit and ds[c] < R[a, b, s]:
                    R[a, b, s] = ds[c]
            for r in range(1, limit + 1):
                if R[a, b, r - 1] < R[a, b, r]:
                    R[a, b, r] = R[a, b, r - 1]
            for r in range(limit + 1):
                R[b, a, r] = R[a, b, r]
    return R


@njit(cache=True)
def entry_of_sets(idx, pool, D, R, masks, limit, k):  # type: ignore[no-untyped-def]
    """Return, per exact set ``S``, the least entry of a closed walk of at most ``limit`` moves.

    A walk ``a .. b`` covering ``S`` (``H = pool[idx[a, S], b]`` moves, see
    :func:`hamiltonian_paths`) closed through a cell ``c`` back to ``a`` has
    ``H + d(b, c) + d(c, a)`` moves; the least ``ds[c]`` with
    ``d(b, c) + d(c, a) <= limit - H`` is ``R[b, a, limit - H]``. Also
    returns the ``(a, b)`` attaining it. Only the sets ``S`` containing
    ``masks[a]`` can have a row of ``a``, so only those are visited.
    """
    size = 1 << k
    n = masks.shape[0]
    inf = np.int32(1 << 30)
    out = np.full(size, INF, np.int64)
    oa = np.full(size, -1, np.int64)
    ob = np.full(size, -1, np.int64)
    full = size - 1
    for a in range(n):
        ma = masks[a]
        free = full & ~ma
        X = 0
        while True:
            S = ma | X
            r = idx[a, S]
            if r >= 0:
                for b in range(n):
                    h = pool[r, b]
                    if h >= inf or h + D[b, a] > limit:
                        continue
                    e = R[b, a, limit - h]
                    if e < out[S]:
                        out[S] = e
                        oa[S] = a
                        ob[S] = b
            if X == free:
                break
            X = (X - free) & free
    return out, oa, ob


@njit(cache=True)
def zeta_count(fam, k):  # type: ignore[no-untyped-def]
    """Return ``z[X] = #{S <= X : fam[S]}`` exactly (at most ``2^k``, so below every prime).

    Equal to the transform modulo any prime ``P > 2^k``: one transform
    serves every prime of the exact checks. int32 (``k <= 30``); the three
    lowest bits are summed within blocks of 8, the others block against
    block (plain adds that vectorise).
    """
    size = 1 << k
    z = np.empty(size, np.int32)
    for S in range(size):
        z[S] = 1 if fam[S] else 0
    low = 3 if k >= 3 else 0
    if low:
        for base in range(0, size, 8):
            a0 = z[base]
            a1 = z[base + 1] + a0
            a2 = z[base + 2] + a0
            a3 = z[base + 3] + a2 + z[base + 1]
            a4 = z[base + 4] + a0
            a5 = z[base + 5] + a4 + z[base + 1]
            a6 = z[base + 6] + a4 + z[base + 2]
            a7 = z[base + 7] + z[base + 6] + z[base + 5] + z[base + 3] + z[base + 4] \
                + z[base + 2] + z[base + 1] + a0
            z[base + 1] = a1
            z[base + 2] = a2
            z[base + 3] = a3
            z[base + 4] = a4
            z[base + 5] = a5
            z[base + 6] = a6
            z[base + 7] = a7
    for b in range(low, k):
        step = 1 << b
        for base in range(0, size, 2 * step):
            for i in range(base, base + step):
                z[i + step] += z[i]
    return z


@njit(cache=True)
def _parity(x):  # type: ignore[no-untyped-def]
    x ^= x >> 32
    x ^= x >> 16
    x ^= x >> 8
    x ^= x >> 4
    x ^= x >> 2
    x ^= x >> 1
    return x & 1


@njit(cache=True)
def _mulmod(a, z, P, c):  # type: ignore[no-untyped-def]
    """Return ``a * z mod P`` for ``a < P = 2^31 - c`` (``0 < c < 2^8``) and ``z < 2^30``.

    ``2^31 = c (mod P)``, so ``v = hi 2^31 + lo = c hi + lo``: two folds and
    a subtraction, no division.
    """
    v = a * z  # < 2^61
    v = (v & 2147483647) + c * (v >> 31)  # < 2^31 + 2^38
    v = (v & 2147483647) + c * (v >> 31)  # < 2^31 + 2^16
    while v >= P:
        v -= P
    return v


@njit(cache=True)
def cover_total_mod(zs, universe, P):  # type: ignore[no-untyped-def]
    """Return, modulo ``P`` (a prime ``2^31 - c``, ``0 < c < 2^8``), the number of tuples
    (a set per family) of union ``universe``.

    ``zs[i]`` is :func:`zeta_count` of family ``i`` (downward closed, counts
    below ``2^30``), so the count is ``sum over X <= universe of
    (-1)^|universe - X| prod_i zs[i, X]`` (inclusion-exclusion); it is
    positive iff the families can cover ``universe``.
    """
    m = zs.shape[0]
    c = np.int64(2147483648) - P
    total = np.int64(0)
    X = 0
    while True:
        prod = np.int64(1)
        for i in range(m):
            prod = _mulmod(prod, np.int64(zs[i, X]), P, c)
        if _parity(universe ^ X):
            total -= prod
            if total < 0:
                total += P
        else:
            total += prod
            if total >= P:
                total -= P
        if X == universe:
            break
        X = (X - universe) & universe
    return total


@njit(cache=True)
def union_counts_mod(zs, k, P):  # type: ignore[no-untyped-def]
    """Return, for every ``Y``, the number of tuples with union exactly ``Y``, modulo ``P``.

    ``P`` as in :func:`cover_total_mod`. The product of the families' zeta
    transforms, Möbius-inverted.
    """
    size = 1 << k
    m = zs.shape[0]
    c = np.int64(2147483648) - P
    g = np.empty(size, np.int64)
    for X in range(size):
        prod = np.int64(1)
        for i in range(m):
            prod = _mulmod(prod, np.int64(zs[i, X]), P, c)
        g[X] = prod
    for b in range(k):
        step = 1 << b
        for base in range(0, size, 2 * step):
            for i in range(base + step, base + 2 * step):
                v = g[i] - g[i - step]
                g[i] = v + P if v < 0 else v
    return g


@njit(cache=True)
def forced_edge(H, D, k, f, a, b, sh):  # type: ignore[no-untyped-def]
    """Return the shortest tour through the edge ``a -> b`` and the set ``X`` before it.

    ``H`` is a table of :func:`held_karp_root_bits` from root ``f`` (lengths
    ``H >> sh``), key ``m`` serving conjunct ``m``: the tour is ``f .. a`` covering
    ``X`` (``H[X, a]``), then ``a -> b``, then ``b .. f`` covering the rest
    and ``f`` (``H[rest, b]``, a walk from the root read backwards).
    """
    size = 1 << k
    full = size - 1
    rf = np.int64(1) << f
    ma = np.int64(1) << a
    mb = np.int64(1) << b
    free = full & ~rf & ~ma & ~mb
    inf = np.int64(1 << 30) >> sh
    best = INF
    bx = -1
    X = 0
    while True:
        S1 = rf | ma | X
        S2 = (full & ~S1) | rf
        h1 = np.int64(H[S1, a]) >> sh
        h2 = np.int64(H[S2, b]) >> sh
        if h1 < inf and h2 < inf:
            v = h1 + D[a, b] + h2
            if v < best:
                best = v
                bx = S1
        if X == free:
            break
        X = (X - free) & free
    return best, bx


@njit(cache=True)
def optimal_edges(H, D, k, f, sh, L):  # type: ignore[no-untyped-def]
    """Return ``opt[a, b]``: whether the key edge ``{a, b}`` lies on some tour of length ``L``.

    ``H`` is a table of :func:`held_karp_root_bits` from root ``f`` (lengths
    ``H >> sh``) and ``L`` the optimal tour length. Marks the *tight* states
    (on some optimal walk) backwards from the closing ones.
    """
    size = 1 << k
    n = H.shape[1]
    full = size - 1
    rf = 1 << f
    inf = np.int64(1 << 30) >> sh
    tight = np.zeros((size, n), np.bool_)
    opt = np.zeros((n, n), np.bool_)
    for j in range(n):
        hj = np.int64(H[full, j]) >> sh
        if hj < inf and hj + D[j, f] == L:
            tight[full, j] = True
            opt[j, f] = True
            opt[f, j] = True
    free = full & ~rf
    X = free
    while True:  # supersets before subsets
        S = rf | X
        for j in range(n):
            if not tight[S, j] or j == f:
                continue
            hj = np.int64(H[S, j]) >> sh
            P = S ^ (1 << j)
            for p in range(n):
                if not (P >> p) & 1:
                    continue
                hp = np.int64(H[P, p]) >> sh
                if hp < inf and hp + D[p, j] == hj:
                    tight[P, p] = True
                    opt[p, j] = True
                    opt[j, p] = True
        if X == 0:
            break
        X = (X - 1) & free
    return opt
