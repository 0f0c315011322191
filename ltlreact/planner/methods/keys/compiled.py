"""The calls of the numba kernels (:mod:`._kernels`) over the abstraction's flat tables.

:func:`kernel_tables` gives :func:`.tables.flat_tables` as numpy arrays;
:func:`explore_compiled` and :func:`best_cycle_compiled` return what the
reference (:mod:`.reference`) returns. The C kernel (:mod:`.native`) reads
the same flat tables without numpy.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from ltlreact.planner.graphs import SearchTimeout
from ltlreact.planner.methods import kernels
from ltlreact.planner.methods.keys.abstraction import (
    AbstractGraph,
    Expander,
    Key,
    KeyRobot,
    Pos,
    StateLimit,
)
from ltlreact.planner.methods.keys.tables import FlatTables, flat_tables

__all__ = ["KernelTables", "kernel_tables", "as_kernel_tables", "explore_compiled",
           "best_cycle_compiled"]


def best_cycle_compiled(graph: AbstractGraph, rbs: Sequence[KeyRobot],
                         ) -> tuple[int, list[tuple[int, bool]]] | None:
    """Return :func:`.reference.best_cycle`'s answer, from the compiled kernel."""
    n = len(rbs)
    kmax = max((len(rb.cells) for rb in rbs), default=0)
    fars = np.full((n, kmax, kmax), np.inf)
    for i, rb in enumerate(rbs):
        k = len(rb.cells)
        fars[i, :k, :k] = np.array(rb.far, np.float64).reshape(k, k)
    def col(x: Any) -> npt.NDArray[np.int64]:   # the plain search's lists, or arrays as they are
        return np.asarray(x, np.int64)

    found, v, to_a, from_b = kernels("keys").cycle_kernel(
        col(graph.ptr), col(graph.dst), col(graph.cost), col(graph.acc), col(graph.d0),
        col(graph.pending), col(graph.tgts).reshape(len(graph.d0), n), fars)
    if not found:
        return None
    # walk v -> .. -> a -> b -> .. -> v
    walk = to_a.tolist() + from_b.tolist()[::-1]
    marks = [False] * (len(to_a) - 1) + [True] + [False] * (len(from_b) - 1)
    return int(v), list(zip(walk[1:], marks, strict=True))



@dataclass(frozen=True)
class KernelTables:
    """The abstraction as numpy arrays (the numba explore kernel's input; :mod:`.tables`)."""

    radix: npt.NDArray[np.int64]      # positions per robot
    gbase: npt.NDArray[np.int64]      # robot -> first global position
    pos_of: tuple[tuple[Pos, ...], ...]   # robot -> local position id -> position
    grp_ptr: npt.NDArray[np.int64]    # global position -> its label groups
    grp_mask: npt.NDArray[np.int64]   # group -> label (bit mask)
    opt_ptr: npt.NDArray[np.int64]    # group -> its options
    o_new: npt.NDArray[np.int64]      # option -> local position after the step
    o_cost: npt.NDArray[np.int64]
    o_rs: npt.NDArray[np.int64]       # hops left after the step (0: at a key)
    o_ready: npt.NDArray[np.int64]    # local position once ready
    pos_r: npt.NDArray[np.int64]      # global position -> hops left (0: at a key)
    pos_b: npt.NDArray[np.int64]      # global position -> local id of (k2, 1), or itself
    pos_tgt: npt.NDArray[np.int64]    # global position -> its key, or the key it goes to
    pos_pend: npt.NDArray[np.int64]   # global position -> moves paid for, still ahead
    letters: npt.NDArray[np.int64]    # sorted letter masks
    step_ok: npt.NDArray[np.bool_]    # (q, letter) -> has a transition
    pl_row: npt.NDArray[np.int64]     # (q, letter) -> first plan row (rmax = 1)
    pl_pre: npt.NDArray[np.int64]     # (q, letter) -> rows before the periodic part
    pl_per: npt.NDArray[np.int64]     # (q, letter) -> period of the plan rows
    pe_ptr: npt.NDArray[np.int64]     # plan row -> its entries
    pe_q2: npt.NDArray[np.int64]
    pe_acc: npt.NDArray[np.int64]
    pe_t: npt.NDArray[np.int64]
    pe_long: npt.NDArray[np.int64]
    left0: npt.NDArray[np.int64]      # robot -> 1 if its start (position 0) is left for good


def kernel_tables(ex: Expander, aps: Sequence[str], nq: int,
                  memo: dict[object, object] | None = None) -> KernelTables | None:
    """Return :func:`.tables.flat_tables` as numpy arrays, or None when they would not fit."""
    ft = flat_tables(ex, aps, nq, memo)
    if ft is None:
        return None
    return as_kernel_tables(ft)


def as_kernel_tables(ft: FlatTables) -> KernelTables:
    """Return the numba kernel's arrays of ``ft`` (copies; the (q, letter) cells 2-D)."""
    pc = ft.plans
    shape = (ft.nq, len(pc.letters))

    def arr(xs: Any) -> npt.NDArray[np.int64]:
        return np.array(xs, np.int64)

    def grid(xs: Any) -> npt.NDArray[np.int64]:
        return arr(xs).reshape(shape)

    step_ok = np.frombuffer(pc.step_ok, np.uint8).astype(np.bool_).reshape(shape)
    return KernelTables(arr(ft.radix), arr(ft.gbase), ft.pos_of, arr(ft.grp_ptr),
                        arr(ft.grp_mask), arr(ft.opt_ptr), arr(ft.o_new), arr(ft.o_cost),
                        arr(ft.o_rs), arr(ft.o_ready), arr(ft.pos_r), arr(ft.pos_b),
                        arr(ft.pos_tgt), arr(ft.pos_pend), arr(pc.letters), step_ok,
                        grid(pc.pl_row), grid(pc.pl_pre), grid(pc.pl_per), arr(pc.pe_ptr),
                        arr(pc.pe_q2), arr(pc.pe_acc), arr(pc.pe_t), arr(pc.pe_long),
                        arr(ft.left0))


def explore_compiled(tb: KernelTables, starts: list[tuple[int, int]], nq: int, max_states: int,
                      deadline: float | None) -> AbstractGraph:
    """Return the abstract product (the same as :func:`.reference.explore`) from the kernel."""
    k = kernels("keys").explore_kernel
    init_q = np.array([q for q, _ in starts], np.int64)
    status, npos, nodeq, d0, par0, ptr, dst, cost, acc = k(
        tb.radix, tb.gbase, tb.grp_ptr, tb.grp_mask, tb.opt_ptr, tb.o_new, tb.o_cost, tb.o_rs,
        tb.o_ready, tb.pos_r, tb.pos_b, tb.letters, tb.step_ok, tb.pl_row, tb.pl_pre,
        tb.pl_per, tb.pe_ptr, tb.pe_q2, tb.pe_acc, tb.pe_t, tb.pe_long, tb.left0, init_q, nq,
        max_states, math.inf if deadline is None else deadline)
    if status == 1:
        raise StateLimit
    if status == 2:
        raise SearchTimeout
    pos_of = tb.pos_of
    glob = npos + tb.gbase[np.newaxis, :]

    def node(i: int) -> Key:
        return tuple(pos_of[r][x] for r, x in enumerate(npos[i].tolist())), int(nodeq[i])

    init_hold = {i: t for i, (_, t) in enumerate(starts)}
    return AbstractGraph(node, d0.tolist(), par0.tolist(), init_hold, ptr, dst, cost, acc,
                  tb.pos_pend[glob].sum(axis=1), tb.pos_tgt[glob])

