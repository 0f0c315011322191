"""The key abstraction as flat int64 columns (no numpy): the compiled searches' input.

:func:`flat_tables` lays out the abstraction (per robot: positions and
their options grouped by label; per Büchi state and joint letter: the hold
relations, which depend on the hold bound only up to the relation's
pre-period and then periodically) as ``array.array('q')`` columns. The C
kernel (:mod:`._ckeys`, through :mod:`.native`) reads them as they are; the
numba kernels (:mod:`.compiled`) read them as numpy arrays.
"""

from __future__ import annotations

import math
from array import array
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, cast

from ltlreact.planner.methods.keys.abstraction import Expander, KeyRobot, Pos

__all__ = ["FlatTables", "flat_tables", "PlanColumns"]

_KEY_LIMIT = 2 ** 62
#: the C kernel's ranges (``COST_MAX``, ``EXACT_MAX >> 17`` in _ckeys.c): sums stay exact
_COST_LIMIT = 2 ** 31
_PEND_LIMIT = 2 ** 36
_MAX_LETTERS = 1 << 16
#: Plan tables a memo keeps (the oldest goes first).
_MEMO_SIZE = 16


@dataclass(frozen=True)
class PlanColumns:
    """The letter and hold-plan columns (they depend on the automaton and the labels only)."""

    letters: array[int]   # sorted letter masks
    step_ok: bytes        # (q, letter) -> has a transition (row-major, nq x letters)
    pl_row: array[int]    # (q, letter) -> first plan row (rmax = 1)
    pl_pre: array[int]    # (q, letter) -> rows before the periodic part
    pl_per: array[int]    # (q, letter) -> period of the plan rows
    pe_ptr: array[int]    # plan row -> its entries
    pe_q2: array[int]
    pe_acc: array[int]
    pe_t: array[int]
    pe_long: array[int]


@dataclass(frozen=True)
class FlatTables:
    """The abstraction as flat columns (the explore kernels' input); see the module docstring."""

    nq: int                   # automaton states
    radix: array[int]         # positions per robot
    gbase: array[int]         # robot -> first global position
    pos_of: tuple[tuple[Pos, ...], ...]   # robot -> local position id -> position
    grp_ptr: array[int]       # global position -> its label groups
    grp_mask: array[int]      # group -> label (bit mask)
    opt_ptr: array[int]       # group -> its options
    o_new: array[int]         # option -> local position after the step
    o_cost: array[int]
    o_rs: array[int]          # hops left after the step (0: at a key)
    o_ready: array[int]       # local position once ready
    pos_r: array[int]         # global position -> hops left (0: at a key)
    pos_b: array[int]         # global position -> local id of (k2, 1), or itself
    pos_tgt: array[int]       # global position -> its key, or the key it goes to
    pos_pend: array[int]      # global position -> moves paid for, still ahead
    plans: PlanColumns
    left0: array[int]         # robot -> 1 if its start (position 0) is left for good

    def __post_init__(self) -> None:
        n = len(self.radix)
        if len(self.gbase) != n or len(self.pos_of) != n or len(self.left0) != n:
            raise ValueError("FlatTables: radix, gbase, pos_of and left0 need one entry a robot")
        if len(self.plans.step_ok) != self.nq * len(self.plans.letters):
            raise ValueError("FlatTables: step_ok needs nq x letters cells")

    @property
    def n(self) -> int:
        """Return the number of robots."""
        return len(self.radix)


def _q(xs: Sequence[int]) -> array[int]:
    return array("q", xs)


def flat_tables(ex: Expander, aps: Sequence[str], nq: int,
                memo: dict[object, object] | None = None) -> FlatTables | None:
    """Return the kernels' tables, or None when they would not fit (then: plain Python).

    They do not fit past 62 propositions, 2**62 position combinations times
    automaton states, 65,536 joint letters, or move costs of 2**31 and more.

    ``memo`` keeps the letter and hold-plan columns between calls: they depend
    on the automaton, ``aps`` and the robots' key labels only.
    """
    rbs = ex.rbs
    if len(aps) > 62:
        return None
    bit = {a: 1 << i for i, a in enumerate(aps)}

    def mask(lab: frozenset[str]) -> int:
        return sum(bit[a] for a in lab)

    pos_of: list[tuple[Pos, ...]] = []
    for rb in rbs:
        top: dict[int, int] = {}
        for vs in rb.via:
            for k2, h in vs:
                top[k2] = max(top.get(k2, 0), h - 1)
        ps: list[Pos] = list(range(len(rb.cells)))
        ps += [(k2, r) for k2 in sorted(top) for r in range(1, top[k2] + 1)]
        pos_of.append(tuple(ps))
    radix = [len(ps) for ps in pos_of]
    if math.prod(radix) * max(nq, 1) >= _KEY_LIMIT:
        return None
    gbase = [0] * len(radix)
    for i in range(1, len(radix)):
        gbase[i] = gbase[i - 1] + radix[i - 1]
    grp_ptr, grp_mask, opt_ptr = [0], [], [0]
    o_new, o_cost, o_rs, o_ready, pos_r, pos_b = [], [], [], [], [], []
    pos_tgt: list[int] = []
    pos_pend: list[int] = []
    for i, local in enumerate(pos_of):
        lid = {p: j for j, p in enumerate(local)}
        rb = rbs[i]
        for p in local:
            if isinstance(p, int):
                for lab, os in ex.options(i, p):
                    grp_mask.append(mask(lab))
                    for x, c, r, ready in os:
                        o_new.append(lid[x])
                        o_cost.append(c)
                        o_rs.append(r)
                        o_ready.append(lid[ready])
                    opt_ptr.append(len(o_new))
                pos_r.append(0)
                pos_b.append(lid[p])
                pos_tgt.append(p)
                pos_pend.append(0)
            else:
                # a traveller: Expander.options(i, p) written out (KeyRobot.options grouped
                # by label): (k2, r) moves on to (k2, r - 1), or at r = 1 arrives at k2
                # (its label's group first) or stays ready at (k2, 1)
                k2, hops = p
                one = lid[(k2, 1)]
                if hops > 1:
                    grp_mask.append(0)
                    o_new.append(lid[(k2, hops - 1)])
                    o_cost.append(0)
                    o_rs.append(hops - 1)
                    o_ready.append(one)
                else:
                    m = mask(rb.lab[k2])
                    if m:
                        grp_mask.append(m)
                        o_new.append(k2)
                        o_cost.append(0)
                        o_rs.append(0)
                        o_ready.append(k2)
                        opt_ptr.append(len(o_new))
                        grp_mask.append(0)
                    else:
                        grp_mask.append(0)
                        o_new.append(k2)
                        o_cost.append(0)
                        o_rs.append(0)
                        o_ready.append(k2)
                    o_new.append(one)
                    o_cost.append(0)
                    o_rs.append(1)
                    o_ready.append(one)
                opt_ptr.append(len(o_new))
                pos_r.append(hops)
                pos_b.append(one)
                pos_tgt.append(k2)
                pos_pend.append(rb.mu * hops)
            grp_ptr.append(len(grp_mask))
    if max(o_cost, default=0) >= _COST_LIMIT or max(pos_pend, default=0) >= _PEND_LIMIT:
        return None   # past the kernels' checked ranges (moves of cost 2**31 and more)
    key = ("keys-plan-columns", ex.product.buchi, tuple(aps),
           tuple(frozenset(mask(lab) for lab in rb.lab) for rb in rbs))
    plans = cast("PlanColumns | None", memo.get(key) if memo is not None else None)
    if plans is None:
        plans = _plan_columns(ex, rbs, mask, aps, bit, nq)
        if plans is None:
            return None
        if memo is not None:
            memo[key] = plans
            while len(memo) > _MEMO_SIZE:
                del memo[next(iter(memo))]
    return FlatTables(nq, _q(radix), _q(gbase), tuple(pos_of), _q(grp_ptr), _q(grp_mask),
                      _q(opt_ptr), _q(o_new), _q(o_cost), _q(o_rs), _q(o_ready), _q(pos_r),
                      _q(pos_b), _q(pos_tgt), _q(pos_pend), plans,
                      _q([int(rb.leaves_start) for rb in rbs]))


def _plan_columns(ex: Expander, rbs: Sequence[KeyRobot], mask: Callable[[frozenset[str]], int],
                  aps: Sequence[str], bit: dict[str, int], nq: int) -> PlanColumns | None:
    """Return the letter and hold-plan columns (None: too many letters)."""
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
    step_ok = bytearray(nq * nl)
    pl_row = [0] * (nq * nl)
    pl_pre = [0] * (nq * nl)
    pl_per = [1] * (nq * nl)
    pe_ptr, pe_q2, pe_acc, pe_t, pe_long = [0], [], [], [], []
    for q in range(nq):
        for j, m in enumerate(lets):
            letter = by_mask[m]
            if not ex.product.step(q, letter):
                continue
            cell = q * nl + j
            step_ok[cell] = 1
            s, a = holds.seq(q, letter)
            per = len(s) - a
            # plan(rmax) depends on rmax only up to a, then through (rmax - a - 1) mod per
            pl_row[cell] = len(pe_ptr) - 1
            pl_pre[cell] = a
            pl_per[cell] = per
            for r in range(1, a + per + 1):
                plan: list[Any] = holds.plan(q, letter, r)
                for q2, acc, t, is_long in plan:
                    pe_q2.append(q2)
                    pe_acc.append(int(acc))
                    pe_t.append(t)
                    pe_long.append(int(is_long))
                pe_ptr.append(len(pe_q2))
    return PlanColumns(_q(lets), bytes(step_ok), _q(pl_row), _q(pl_pre), _q(pl_per),
                       _q(pe_ptr), _q(pe_q2), _q(pe_acc), _q(pe_t), _q(pe_long))
