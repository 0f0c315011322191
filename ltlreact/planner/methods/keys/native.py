"""The calls of the C kernel (:mod:`._ckeys`): the key search without numpy or numba.

:func:`explore_native` and :func:`best_cycle_native` return what the
reference (:mod:`.reference`) and the numba kernels (:mod:`.compiled`)
return: the same graph in the same node order and the same cycle. The C
module reads :func:`.tables.flat_tables`' ``array('q')`` columns through the
buffer protocol and loads in about a millisecond; :data:`CKEYS` is None when
it was not built (no C compiler at install), and then the search falls back
to plain Python and numba (:func:`ltlreact.planner.methods.keys.search_route`).
"""

from __future__ import annotations

import math
from array import array
from collections.abc import Sequence
from types import ModuleType

from ltlreact.planner.graphs import SearchTimeout
from ltlreact.planner.methods.keys.abstraction import (
    AbstractGraph,
    Key,
    KeyRobot,
    StateLimit,
)
from ltlreact.planner.methods.keys.tables import FlatTables

__all__ = ["CKEYS", "explore_native", "best_cycle_native"]


def _load() -> ModuleType | None:
    try:
        from ltlreact.planner.methods.keys import _ckeys
    except ImportError:
        return None
    return _ckeys


#: The C kernel, or None when the extension was not built.
CKEYS: ModuleType | None = _load()


def _module() -> ModuleType:
    if CKEYS is None:
        raise RuntimeError("the keys C kernel (ltlreact.planner.methods.keys._ckeys) is not "
                           "built; reinstall with a C compiler (docs/install.md)")
    return CKEYS


def explore_native(ft: FlatTables, starts: list[tuple[int, int]], max_states: int,
                   deadline: float | None) -> AbstractGraph:
    """Return the abstract product (the same as :func:`.reference.explore`) from the C kernel."""
    pc = ft.plans
    got = _module().explore(
        ft.radix, ft.gbase, ft.grp_ptr, ft.grp_mask, ft.opt_ptr, ft.o_new, ft.o_cost, ft.o_rs,
        ft.o_ready, ft.pos_r, ft.pos_b, ft.pos_tgt, ft.pos_pend, pc.letters, pc.step_ok,
        pc.pl_row, pc.pl_pre, pc.pl_per, pc.pe_ptr, pc.pe_q2, pc.pe_acc, pc.pe_t, pc.pe_long,
        ft.left0, array("q", [q for q, _ in starts]), ft.nq, max_states,
        math.inf if deadline is None else deadline)
    status, npos, _nodeq, d0, par0, ptr, dst, cost, acc, pending, tgts = got
    if status == 1:
        raise StateLimit
    if status == 2:
        raise SearchTimeout
    pos_of, n = ft.pos_of, ft.n
    nodeq = _nodeq.tolist()

    def node(i: int) -> Key:
        base = i * n
        return tuple(pos_of[r][npos[base + r]] for r in range(n)), nodeq[i]

    init_hold = {i: t for i, (_, t) in enumerate(starts)}
    rows = memoryview(tgts).cast("B").cast("q", [len(d0), n]) if n and len(d0) else tgts
    return AbstractGraph(node, d0.tolist(), par0.tolist(), init_hold, ptr, dst, cost, acc,
                         pending, rows)


def best_cycle_native(graph: AbstractGraph, rbs: Sequence[KeyRobot],
                      ) -> tuple[int, list[tuple[int, bool]]] | None:
    """Return :func:`.reference.best_cycle`'s answer, from the C kernel."""
    n = len(rbs)
    kmax = max((len(rb.cells) for rb in rbs), default=0)
    fars = array("d", [math.inf]) * (n * kmax * kmax)
    for i, rb in enumerate(rbs):
        base = i * kmax * kmax
        for a, row in enumerate(rb.far):
            fars[base + a * kmax: base + a * kmax + len(row)] = array("d", row)
    found, v, to_a, from_b = _module().cycle(
        _col(graph.ptr), _col(graph.dst), _col(graph.cost), _col(graph.acc), _col(graph.d0),
        _col(graph.pending), _flat(graph.tgts, len(graph.d0) * n), fars, n, kmax)
    if not found:
        return None
    # walk v -> .. -> a -> b -> .. -> v
    walk = to_a.tolist() + from_b.tolist()[::-1]
    marks = [False] * (len(to_a) - 1) + [True] + [False] * (len(from_b) - 1)
    return int(v), list(zip(walk[1:], marks, strict=True))


def _col(x: object) -> object:
    """Return ``x`` as a buffer of int64 (a list is packed; arrays are read as they are)."""
    return array("q", x) if isinstance(x, list) else x


def _flat(rows: object, size: int) -> object:
    """Return the targets' rows as one int64 buffer of ``size`` (robot-major per node)."""
    if isinstance(rows, list):
        return array("q", [x for row in rows for x in row])
    if isinstance(rows, memoryview):
        return rows.cast("B").cast("q") if rows.ndim != 1 else rows
    return rows
