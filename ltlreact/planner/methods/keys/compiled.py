"""The key abstraction as flat arrays, and the calls of its compiled kernels.

:func:`kernel_tables` lays out the abstraction for :mod:`._kernels` (per
robot: positions and their options grouped by label; per Büchi state and
joint letter: the hold relations, which depend on the hold bound only up to
the relation's pre-period and then periodically); :func:`explore_compiled`
and :func:`best_cycle_compiled` return what the reference
(:mod:`.reference`) returns.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, cast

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

__all__ = ["KernelTables", "kernel_tables", "explore_compiled", "best_cycle_compiled"]

_KEY_LIMIT = 2 ** 62
_MAX_LETTERS = 1 << 16
#: Plan tables a memo keeps (the oldest goes first).
_MEMO_SIZE = 16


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



@dataclass
class KernelTables:
    """The abstraction as flat arrays (the explore kernel's input)."""

    radix: npt.NDArray[np.int64]      # positions per robot
    gbase: npt.NDArray[np.int64]      # robot -> first global position
    pos_of: list[list[Pos]]           # robot -> local position id -> position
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
    """Return the kernel's tables, or None when they would not fit (then: plain Python).

    ``memo`` keeps the letter and hold-plan columns between calls: they depend
    on the automaton, ``aps`` and the robots' key labels only.
    """
    rbs = ex.rbs
    if len(aps) > 62:
        return None
    bit = {a: 1 << i for i, a in enumerate(aps)}

    def mask(lab: frozenset[str]) -> int:
        return sum(bit[a] for a in lab)

    pos_of: list[list[Pos]] = []
    for rb in rbs:
        top: dict[int, int] = {}
        for vs in rb.via:
            for k2, h in vs:
                top[k2] = max(top.get(k2, 0), h - 1)
        ps: list[Pos] = list(range(len(rb.cells)))
        ps += [(k2, r) for k2 in sorted(top) for r in range(1, top[k2] + 1)]
        pos_of.append(ps)
    radix = np.array([len(ps) for ps in pos_of], np.int64)
    if math.prod(int(x) for x in radix) * max(nq, 1) >= _KEY_LIMIT:
        return None
    gbase = np.concatenate(([0], np.cumsum(radix)[:-1])).astype(np.int64)
    grp_ptr, grp_mask, opt_ptr = [0], [], [0]
    o_new, o_cost, o_rs, o_ready, pos_r, pos_b = [], [], [], [], [], []
    pos_tgt: list[int] = []
    pos_pend: list[int] = []
    for i, ps in enumerate(pos_of):
        lid = {p: j for j, p in enumerate(ps)}
        for p in ps:
            for lab, os in ex.options(i, p):
                grp_mask.append(mask(lab))
                for x, c, r, ready in os:
                    o_new.append(lid[x])
                    o_cost.append(c)
                    o_rs.append(r)
                    o_ready.append(lid[ready])
                opt_ptr.append(len(o_new))
            grp_ptr.append(len(grp_mask))
            pos_r.append(0 if isinstance(p, int) else p[1])
            pos_b.append(lid[p] if isinstance(p, int) else lid[(p[0], 1)])
            pos_tgt.append(p if isinstance(p, int) else p[0])
            pos_pend.append(0 if isinstance(p, int) else rbs[i].mu * p[1])
    key = ("keys-plan-tables", ex.product.buchi, tuple(aps),
           tuple(frozenset(mask(lab) for lab in rb.lab) for rb in rbs))
    plans = cast("tuple[Any, ...] | None", memo.get(key) if memo is not None else None)
    if plans is None:
        plans = _plan_tables(ex, rbs, mask, aps, bit, nq)
        if memo is not None:
            memo[key] = plans
            while len(memo) > _MEMO_SIZE:
                del memo[next(iter(memo))]
    if plans is None:
        return None

    def arr(xs: list[int]) -> npt.NDArray[np.int64]:
        return np.array(xs, np.int64)

    lets, step_ok, pl_row, pl_pre, pl_per, pe_ptr, pe_q2, pe_acc, pe_t, pe_long = plans
    return KernelTables(radix, gbase, pos_of, arr(grp_ptr), arr(grp_mask), arr(opt_ptr),
                        arr(o_new), arr(o_cost), arr(o_rs), arr(o_ready), arr(pos_r),
                        arr(pos_b), arr(pos_tgt), arr(pos_pend), lets, step_ok, pl_row,
                        pl_pre, pl_per, pe_ptr, pe_q2, pe_acc, pe_t, pe_long,
                        arr([int(rb.leaves_start) for rb in rbs]))


def _plan_tables(ex: Expander, rbs: Sequence[KeyRobot], mask: Callable[[frozenset[str]], int],
                 aps: Sequence[str], bit: dict[str, int], nq: int) -> tuple[Any, ...] | None:
    """Return the letter and hold-plan columns of :class:`KernelTables` (None: too many)."""
    # every joint letter: one label per robot, united
    letters = {0}
    for rb in rbs:
        labs = {mask(lab) for lab in rb.lab} | {0}
        letters = {m | x for m in letters for x in labs}
        if len(letters) > _MAX_LETTERS:
            return None
    lets = sorted(letters)
    by_mask = {m: frozenset(a for a in aps if bit[a] & m) for m in lets}
    holds = ex.holds
    nl = len(lets)
    step_ok = np.zeros((nq, nl), np.bool_)
    pl_row = np.zeros((nq, nl), np.int64)
    pl_pre = np.zeros((nq, nl), np.int64)
    pl_per = np.ones((nq, nl), np.int64)
    pe_ptr, pe_q2, pe_acc, pe_t, pe_long = [0], [], [], [], []
    for q in range(nq):
        for j, m in enumerate(lets):
            letter = by_mask[m]
            if not ex.product.step(q, letter):
                continue
            step_ok[q, j] = True
            s, a = holds.seq(q, letter)
            per = len(s) - a
            # plan(rmax) depends on rmax only up to a, then through (rmax - a - 1) mod per
            pl_row[q, j] = len(pe_ptr) - 1
            pl_pre[q, j] = a
            pl_per[q, j] = per
            for r in range(1, a + per + 1):
                for q2, acc, t, is_long in holds.plan(q, letter, r):
                    pe_q2.append(q2)
                    pe_acc.append(int(acc))
                    pe_t.append(t)
                    pe_long.append(int(is_long))
                pe_ptr.append(len(pe_q2))

    def arr(xs: list[int]) -> npt.NDArray[np.int64]:
        return np.array(xs, np.int64)

    return (arr(lets), step_ok, pl_row, pl_pre, pl_per, arr(pe_ptr), arr(pe_q2), arr(pe_acc),
            arr(pe_t), arr(pe_long))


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

