"""Compiled search of the key abstraction (numba; the reference is :mod:`.reference`).

:func:`explore_kernel` builds the abstract product from the flat tables of
:mod:`.compiled`, :func:`cycle_kernel` finds its cheapest accepting cycle;
both compute exactly what the plain-Python reference computes, in the same
order. Numba compiles them on first use and keeps the machine code in
``__pycache__`` (``cache=True``); this module is imported only then, through
:func:`ltlreact.planner.methods.kernels`.
"""

from __future__ import annotations

import heapq
import math
import time

import numpy as np
from numba import njit, objmode

__all__ = ["explore_kernel", "cycle_kernel", "parent_chain", "NO_DEADLINE"]

#: The deadline argument meaning "none".
NO_DEADLINE = math.inf
_NO_DEADLINE = NO_DEADLINE
_monotonic = time.monotonic


@njit(cache=True)
def explore_kernel(radix, gbase, grp_ptr, grp_mask, opt_ptr, o_new, o_cost, o_rs,  # type: ignore[no-untyped-def]
                    o_ready, pos_r, pos_b, letters, step_ok, pl_row, pl_pre, pl_per, pe_ptr,
                    pe_q2, pe_acc, pe_t, pe_long, left0, init_q, nq, max_states, deadline):
    """Dijkstra over the abstract product, as :func:`.reference.explore`.

    Status 1: past max_states, 2: past the deadline. An edge on which a robot
    leaves a start it never re-enters (an unlabelled one) lies on no cycle: it
    is relaxed, not kept.
    """
    n = radix.shape[0]
    z1 = np.zeros(0, np.int64)
    z2 = np.zeros((0, n), np.int64)
    # node columns: positions, q, d0 (-1: not reached yet), par0, done, the marks of the
    # current source's plain and accepting edge to it and their slots, its key, its edges
    cq, cd, cp, cdone, cm0, cm1, ck, cs, ce = (n, n + 1, n + 2, n + 3, n + 4, n + 6, n + 8,
                                               n + 9, n + 10)
    nd = np.empty((1024, n + 11), np.int64)
    ed = np.empty((8192, 3), np.int64)
    hsize = 4096
    # open addressing, key and node id side by side (one cache line per look-up)
    ht = np.full((hsize, 2), -1, np.int64)
    nn = 0
    ne = 0
    heap = [(np.int64(0), np.int64(0))]
    heap.pop()
    for q2 in init_q:
        if nn >= max_states:
            return 1, z2, z1, z1, z1, z1, z1, z1, z1
        key = np.int64(q2)   # every robot at position 0
        h = _slot(ht, hsize, key)
        ht[h, 0] = key
        ht[h, 1] = nn
        cfg0 = np.zeros(n, np.int64)
        _init_node(nd, nn, n, cfg0, q2, key)
        nd[nn, cd] = 0
        heapq.heappush(heap, (np.int64(0), np.int64(nn)))
        nn += 1
    cfg = np.zeros(n, np.int64)
    gsel = np.zeros(n, np.int64)
    glo = np.zeros(n, np.int64)
    ghi = np.zeros(n, np.int64)
    osel = np.zeros(n, np.int64)
    olo = np.zeros(n, np.int64)
    ohi = np.zeros(n, np.int64)
    pops = 0
    while len(heap) > 0:
        d, u = heapq.heappop(heap)
        if nd[u, cdone] == 1 or d > nd[u, cd]:
            continue
        nd[u, cdone] = 1
        pops += 1
        if deadline < _NO_DEADLINE and (pops & 255) == 0:
            with objmode(now="float64"):
                now = _monotonic()
            if now > deadline:
                return 2, z2, z1, z1, z1, z1, z1, z1, z1
        q = nd[u, cq]
        first = ne
        any_acc = False
        at0 = False   # a robot on a start it never re-enters
        for i in range(n):
            if left0[i] == 1 and nd[u, i] == 0:
                at0 = True
        for i in range(n):
            g = gbase[i] + nd[u, i]
            glo[i] = grp_ptr[g]
            ghi[i] = grp_ptr[g + 1]
            gsel[i] = glo[i]
        while True:
            m = 0
            for i in range(n):
                m |= grp_mask[gsel[i]]
            lid = np.searchsorted(letters, m)
            if step_ok[q, lid]:
                for i in range(n):
                    olo[i] = opt_ptr[gsel[i]]
                    ohi[i] = opt_ptr[gsel[i] + 1]
                    osel[i] = olo[i]
                pre = pl_pre[q, lid]
                per = pl_per[q, lid]
                while True:
                    cost = 0
                    rmax = 0
                    for i in range(n):
                        o = osel[i]
                        cost += o_cost[o]
                        if o_rs[o] > rmax:
                            rmax = o_rs[o]
                    if rmax == 0:
                        rmax = 1
                    r = rmax if rmax <= pre + per else pre + 1 + (rmax - pre - 1) % per
                    row = pl_row[q, lid] + r - 1
                    for e in range(pe_ptr[row], pe_ptr[row + 1]):
                        q2 = pe_q2[e]
                        acc = pe_acc[e]
                        key = np.int64(0)
                        if pe_long[e] == 1:
                            for i in range(n):
                                x = o_ready[osel[i]]
                                cfg[i] = x
                                key = key * radix[i] + x
                        else:
                            t1 = pe_t[e] - 1
                            for i in range(n):
                                x = o_new[osel[i]]
                                g = gbase[i] + x
                                rr = pos_r[g]
                                if rr != 0:
                                    x = pos_b[g] + max(1, rr - t1) - 1
                                cfg[i] = x
                                key = key * radix[i] + x
                        key = key * nq + q2
                        h = _slot(ht, hsize, key)
                        v = ht[h, 1]
                        if v == -1:
                            if nn >= max_states:
                                return 1, z2, z1, z1, z1, z1, z1, z1, z1
                            if nn == nd.shape[0]:
                                nd = _grown(nd, nn)
                            v = nn
                            nn += 1
                            ht[h, 0] = key
                            ht[h, 1] = v
                            _init_node(nd, v, n, cfg, q2, key)
                            if 2 * nn > hsize:
                                hsize *= 4
                                ht = _rehash(nd, nn, ck, hsize)
                        cm = cm1 if acc == 1 else cm0
                        keep = True
                        if at0:
                            for i in range(n):
                                if left0[i] == 1 and nd[u, i] == 0 and cfg[i] != 0:
                                    keep = False
                        if not keep:
                            pass
                        elif nd[v, cm] == u:
                            j = nd[v, cm + 1]
                            if cost < ed[j, 1]:
                                ed[j, 1] = cost
                        else:
                            if ne == ed.shape[0]:
                                ed = _grown(ed, ne)
                            nd[v, cm] = u
                            nd[v, cm + 1] = ne
                            ed[ne, 0] = v
                            ed[ne, 1] = cost
                            ed[ne, 2] = acc
                            ne += 1
                            if acc == 1:
                                any_acc = True
                        # relax now (the row of v is at hand): the least cost of u's edges
                        # to v decides, as when relaxing after the expansion
                        dv = d + cost
                        if nd[v, cd] == -1 or dv < nd[v, cd]:
                            nd[v, cd] = dv
                            nd[v, cp] = u
                            heapq.heappush(heap, (dv, v))
                    if not _odometer(osel, olo, ohi):  # the next options in the groups
                        break
            if not _odometer(gsel, glo, ghi):  # the next combination of groups
                break
        if any_acc:
            ne = _drop_dominated(ed, nd, u, first, ne, n)
        nd[u, cs] = first
        nd[u, ce] = ne
    ptr, dst, cst, acs = _csr(nd, ed, nn, ne, n)
    return (0, nd[:nn, :n].copy(), nd[:nn, cq].copy(), nd[:nn, cd].copy(), nd[:nn, cp].copy(),
            ptr, dst, cst, acs)


# -- phases of the explore kernel -----------------------------------------------------------
# node columns (after the n positions): q, d0 (-1: not reached yet), par0, done, the marks
# of the current source's plain and accepting edge to it and their slots, key, edge range


@njit(cache=True)
def _odometer(sel, lo, hi):  # type: ignore[no-untyped-def]
    """Advance ``sel`` to the next combination (the last digit fastest); False after the last."""
    i = sel.shape[0] - 1
    while i >= 0:
        sel[i] += 1
        if sel[i] < hi[i]:
            return True
        sel[i] = lo[i]
        i -= 1
    return False


@njit(cache=True)
def _slot(ht, hsize, key):  # type: ignore[no-untyped-def]
    """Return the slot of ``key`` in the open-addressing table, or the empty slot it would take."""
    h = (key * 0x2545F4914F6CDD1D) & (hsize - 1)
    while ht[h, 0] != -1 and ht[h, 0] != key:
        h = (h + 1) & (hsize - 1)
    return h


@njit(cache=True)
def _rehash(nd, nn, ck, hsize):  # type: ignore[no-untyped-def]
    """Return a table of ``hsize`` slots holding the keys of nodes ``0 .. nn-1``."""
    ht = np.full((hsize, 2), -1, np.int64)
    for w in range(nn):
        kw = nd[w, ck]
        hw = _slot(ht, hsize, kw)
        ht[hw, 0] = kw
        ht[hw, 1] = w
    return ht


@njit(cache=True)
def _grown(a, used):  # type: ignore[no-untyped-def]
    """Return ``a`` with twice the rows, its first ``used`` rows copied."""
    out = np.empty((2 * a.shape[0], a.shape[1]), a.dtype)
    out[:used] = a[:used]
    return out


@njit(cache=True)
def _init_node(nd, v, n, cfg, q2, key):  # type: ignore[no-untyped-def]
    """Write node ``v`` (positions ``cfg``, Büchi state ``q2``), not reached yet."""
    nd[v, :n] = cfg
    nd[v, n] = q2
    nd[v, n + 1] = -1
    nd[v, n + 2] = -1
    nd[v, n + 3] = 0
    nd[v, n + 4] = -1
    nd[v, n + 6] = -1
    nd[v, n + 8] = key
    nd[v, n + 9] = 0
    nd[v, n + 10] = 0


@njit(cache=True)
def _drop_dominated(ed, nd, u, first, ne, n):  # type: ignore[no-untyped-def]
    """Drop ``u``'s plain edges that an accepting one to the same node costs no more than.

    Return the new edge count.
    """
    cm1, ci1 = n + 6, n + 7
    k = first
    for j in range(first, ne):
        v = ed[j, 0]
        if ed[j, 2] == 0 and nd[v, cm1] == u and ed[nd[v, ci1], 1] <= ed[j, 1]:
            continue
        if k != j:
            ed[k, 0] = v
            ed[k, 1] = ed[j, 1]
            ed[k, 2] = ed[j, 2]
            if ed[k, 2] == 1:   # later plain edges to v compare with it at its new slot
                nd[v, ci1] = k
        k += 1
    return k


@njit(cache=True)
def _csr(nd, ed, nn, ne, n):  # type: ignore[no-untyped-def]
    """Return the edges by source id (CSR): pointers, targets, costs, acceptance."""
    cs, ce = n + 9, n + 10
    ptr = np.zeros(nn + 1, np.int64)
    for u in range(nn):
        ptr[u + 1] = ptr[u] + nd[u, ce] - nd[u, cs]
    dst = np.empty(ne, np.int64)
    cst = np.empty(ne, np.int64)
    acs = np.empty(ne, np.int64)
    for u in range(nn):
        o = ptr[u]
        for j in range(nd[u, cs], nd[u, ce]):
            dst[o] = ed[j, 0]
            cst[o] = ed[j, 1]
            acs[o] = ed[j, 2]
            o += 1
    return ptr, dst, cst, acs


@njit(cache=True)
def _tarjan(ptr, dst):  # type: ignore[no-untyped-def]
    """Return the strongly connected component of every node (iterative Tarjan)."""
    nn = ptr.shape[0] - 1
    index = np.full(nn, -1, np.int64)
    low = np.zeros(nn, np.int64)
    comp = np.full(nn, -1, np.int64)
    on = np.zeros(nn, np.bool_)
    stack = np.empty(nn, np.int64)
    sp = 0
    wu = np.empty(nn, np.int64)
    wi = np.empty(nn, np.int64)
    counter = 0
    ncomp = 0
    for root in range(nn):
        if index[root] != -1:
            continue
        wp = 0
        wu[0] = root
        wi[0] = ptr[root]
        wp = 1
        index[root] = counter
        low[root] = counter
        counter += 1
        stack[sp] = root
        sp += 1
        on[root] = True
        while wp > 0:
            u = wu[wp - 1]
            j = wi[wp - 1]
            if j < ptr[u + 1]:
                wi[wp - 1] = j + 1
                v = dst[j]
                if index[v] == -1:
                    index[v] = counter
                    low[v] = counter
                    counter += 1
                    stack[sp] = v
                    sp += 1
                    on[v] = True
                    wu[wp] = v
                    wi[wp] = ptr[v]
                    wp += 1
                elif on[v] and index[v] < low[u]:
                    low[u] = index[v]
                continue
            wp -= 1
            if wp > 0:
                p = wu[wp - 1]
                if low[u] < low[p]:
                    low[p] = low[u]
            if low[u] == index[u]:
                while True:
                    sp -= 1
                    w = stack[sp]
                    on[w] = False
                    comp[w] = ncomp
                    if w == u:
                        break
                ncomp += 1
    return comp


@njit(cache=True)
def _reverse(ptr, dst, cost, acc, comp):  # type: ignore[no-untyped-def]
    """Return the predecessors (by source order) and the accepting edges inside a component.

    Both by target, as CSR, and only over edges inside a component (the
    backward search never leaves its target's component); and the targets of
    such accepting edges in order of first sight.
    """
    nn = ptr.shape[0] - 1
    pcnt = np.zeros(nn + 1, np.int64)
    acnt = np.zeros(nn + 1, np.int64)
    first_seen = np.full(nn, -1, np.int64)
    border = np.empty(nn, np.int64)
    nb = 0
    for a in range(nn):
        for j in range(ptr[a], ptr[a + 1]):
            b = dst[j]
            if comp[a] != comp[b]:
                continue
            pcnt[b + 1] += 1
            if acc[j] == 1:
                acnt[b + 1] += 1
                if first_seen[b] == -1:
                    first_seen[b] = nb
                    border[nb] = b
                    nb += 1
    pptr = np.cumsum(pcnt)
    aptr = np.cumsum(acnt)
    psrc = np.empty(pptr[nn], np.int64)
    pcst = np.empty(pptr[nn], np.int64)
    asrc = np.empty(aptr[nn], np.int64)
    acst = np.empty(aptr[nn], np.int64)
    pfill = pptr[:-1].copy()
    afill = aptr[:-1].copy()
    for a in range(nn):
        for j in range(ptr[a], ptr[a + 1]):
            b = dst[j]
            if comp[a] != comp[b]:
                continue
            psrc[pfill[b]] = a
            pcst[pfill[b]] = cost[j]
            pfill[b] += 1
            if acc[j] == 1:
                asrc[afill[b]] = a
                acst[afill[b]] = cost[j]
                afill[b] += 1
    return pptr, psrc, pcst, aptr, asrc, acst, border, nb


@njit(cache=True)
def parent_chain(par, v):  # type: ignore[no-untyped-def]
    """Return ``v, par[v], par[par[v]], ..`` up to the node whose parent is -1."""
    n = 1
    x = v
    while par[x] != -1:
        x = par[x]
        n += 1
    out = np.empty(n, np.int64)
    x = v
    out[0] = x
    for m in range(1, n):
        x = par[x]
        out[m] = x
    return out


@njit(cache=True)
def cycle_kernel(ptr, dst, cost, acc, d0, pending, tgts, fars):  # type: ignore[no-untyped-def]
    """Return the best cycle as :func:`.reference.best_cycle`: found, v, v .. a, v .. b reversed.

    ``tgts[x]``: robot -> key (target) of node x; ``fars[i]``: robot i's key distances.
    """
    nn = ptr.shape[0] - 1
    n = tgts.shape[1]
    inf = np.inf
    comp = _tarjan(ptr, dst)
    pptr, psrc, pcst, aptr, asrc, acst, border, nb = _reverse(ptr, dst, cost, acc, comp)
    border = border[:nb]
    order = border[np.argsort(d0[border], kind="mergesort")]
    # per-search arrays, valid where their stamp is the search's
    dist = np.zeros(nn, np.int64)
    dstamp = np.full(nn, -1, np.int64)
    fpar = np.zeros(nn, np.int64)
    cstamp = np.full(nn, -1, np.int64)
    closed = np.empty(nn, np.int64)
    bd = np.zeros(nn, np.int64)
    bstamp = np.full(nn, -1, np.int64)
    bpar = np.zeros(nn, np.int64)
    bdone = np.full(nn, -1, np.int64)
    border_ins = np.empty(nn, np.int64)
    found = False
    best_c = inf
    best_p = inf
    best_v = -1
    res_a = np.zeros(0, np.int64)
    res_b = np.zeros(0, np.int64)
    hv = np.zeros(nn, np.float64)
    hstamp = np.full(nn, -1, np.int64)
    for it in range(nb):
        b = order[it]
        bound = best_c if found else inf
        wmin = inf
        for j in range(aptr[b], aptr[b + 1]):
            if acst[j] < wmin:
                wmin = acst[j]
        if wmin > bound:
            continue
        cb = comp[b]
        # A* from b inside its component, f = g + h bounded by the incumbent
        dist[b] = 0
        dstamp[b] = it
        fpar[b] = -1
        ncl = 0
        heap = [(0.0, np.int64(0), np.int64(b))]
        while len(heap) > 0:
            f, g, u = heapq.heappop(heap)
            if f > bound:
                break
            if cstamp[u] == it:
                continue
            cstamp[u] = it
            closed[ncl] = u
            ncl += 1
            for j in range(ptr[u], ptr[u + 1]):
                v = dst[j]
                ng = g + cost[j]
                if comp[v] == cb and (dstamp[v] != it or ng < dist[v]):
                    if hstamp[v] != it:
                        s = 0.0
                        for i in range(n):
                            s += fars[i, tgts[v, i], tgts[b, i]]
                        hv[v] = s
                        hstamp[v] = it
                    fv = ng + hv[v]
                    if fv <= bound:
                        dist[v] = ng
                        dstamp[v] = it
                        fpar[v] = u
                        heapq.heappush(heap, (fv, ng, v))
        close = inf
        for j in range(aptr[b], aptr[b + 1]):
            a = asrc[j]
            if cstamp[a] == it and dist[a] + acst[j] < close:
                close = dist[a] + acst[j]
        if close == inf or close > bound:
            continue
        # Dijkstra backwards from the a (nodes reached only), up to the cheapest closing
        bheap = [(np.int64(0), np.int64(0))]
        bheap.pop()
        nins = 0
        for j in range(aptr[b], aptr[b + 1]):
            a = asrc[j]
            w = acst[j]
            if cstamp[a] != it:
                continue
            if w <= close and (bstamp[a] != it or w < bd[a]):
                if bstamp[a] != it:
                    border_ins[nins] = a
                    nins += 1
                bd[a] = w
                bstamp[a] = it
                bpar[a] = -1
                bheap.append((np.int64(w), np.int64(a)))
        heapq.heapify(bheap)
        while len(bheap) > 0:
            dd, u = heapq.heappop(bheap)
            if bdone[u] == it:
                continue
            bdone[u] = it
            for j in range(pptr[u], pptr[u + 1]):
                v = psrc[j]
                ndd = dd + pcst[j]
                if cstamp[v] == it and ndd <= close and (bstamp[v] != it or ndd < bd[v]):
                    if bstamp[v] != it:
                        border_ins[nins] = v
                        nins += 1
                    bd[v] = ndd
                    bstamp[v] = it
                    bpar[v] = u
                    heapq.heappush(bheap, (ndd, v))
        for k in range(nins):
            v = border_ins[k]
            c = dist[v] + bd[v]
            if c > close:
                continue
            pv = d0[v] - pending[v]
            if not found or c < best_c or (c == best_c and pv < best_p):
                found = True
                best_c = c
                best_p = pv
                best_v = v
                res_a = parent_chain(bpar, v)
                res_b = parent_chain(fpar, v)
    return found, best_v, res_a, res_b

