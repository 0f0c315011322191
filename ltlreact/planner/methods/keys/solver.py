"""The ``keys`` method: an optimal-suffix lasso by the key abstraction.

:func:`solve_keys` builds the abstraction (:mod:`.abstraction`), searches
it (the C kernel: :mod:`.native`; numba: :mod:`.compiled`; or the
reference: :mod:`.reference`) and realises the abstract lasso as real
paths. Why it is exact:
:mod:`ltlreact.planner.methods.keys`.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass

from ltlreact.errors import NoPlan, PlannerLimit
from ltlreact.logic.buchi import Buchi
from ltlreact.planner.cache import PlannerCache
from ltlreact.planner.graphs import SearchTimeout
from ltlreact.planner.methods.keys.abstraction import (
    AbstractGraph,
    Expander,
    Holds,
    KeyRobot,
    Pay,
    Pos,
    StateLimit,
    Stepper,
    ViaMemo,
    advance,
    as_list,
    start_tree,
)
from ltlreact.planner.methods.keys.reference import best_cycle, explore
from ltlreact.planner.methods.product.product import explain_no_plan
from ltlreact.ts import Node, RobotTS

__all__ = ["KeySolution", "solve_keys"]


@dataclass(frozen=True)
class KeySolution:
    """Per-robot real paths of the lasso found, and its abstract figures."""

    prefix: tuple[tuple[Node, ...], ...]
    suffix: tuple[tuple[Node, ...], ...]
    abstract_states: int
    abstract_edges: int
    prefix_optimal: bool
    #: the search that ran: "c" (:mod:`.native`), "numba" (:mod:`.compiled`) or "python"
    search: str = "python"



def solve_keys(robots: Sequence[RobotTS], buchi: Buchi, *, max_states: int = 2_000_000,
               deadline: float | None = None, prefix_independent: bool = False,
               compiled: bool = True, kernel: str | None = None,
               cache: PlannerCache | None = None,
               tables: dict[object, object] | None = None) -> KeySolution:
    """Return an optimal-suffix lasso by the key abstraction; see the module docstring.

    Raise :class:`NotApplicable` when a precondition fails, :class:`NoPlan`
    when no accepting lasso exists and :class:`PlannerLimit` past
    ``max_states`` abstract states or ``deadline``. ``compiled=False`` runs
    the plain-Python reference of the search (the same result, for tests);
    otherwise ``kernel`` picks the compiled search: ``"c"`` (the C extension,
    :mod:`.native`) or ``"numba"`` (:mod:`.compiled`); None: C when it is
    built, else numba. Tables too large for the kernels fall back to Python.
    ``cache`` keeps the robots' searches between calls (they do not depend on
    the start cells), ``tables`` the hold-plan tables of the automaton (those
    of :attr:`~ltlreact.planner.rounds.Automata.tables`).
    """
    product = Stepper(buchi)
    memo: ViaMemo = []
    rbs = [KeyRobot(r, buchi.aps, memo, cache) for r in robots]
    holds = Holds(product)
    ex = Expander(rbs, product, holds)
    n = len(rbs)
    nq = buchi.num_states
    letter0 = frozenset().union(*(rb.lab[0] for rb in rbs))
    starts = [(q2, t) for q2, (_, t) in holds.long(buchi.init, letter0, 1).items()]
    search = "python"
    flat = None
    if compiled:   # the numba route only imports numpy: the others need neither
        from ltlreact.planner.methods.keys import native
        from ltlreact.planner.methods.keys.tables import flat_tables

        search = kernel or ("c" if native.CKEYS is not None else "numba")
        if search not in ("c", "numba"):
            raise ValueError(f"unknown keys kernel {kernel!r} (expected 'c' or 'numba')")
        flat = flat_tables(ex, sorted(buchi.aps), nq, tables)
        if flat is None:
            search = "python"
    try:
        if search == "c" and flat is not None:
            graph = native.explore_native(flat, starts, max_states, deadline)
        elif search == "numba" and flat is not None:
            from ltlreact.planner.methods.keys.compiled import as_kernel_tables, explore_compiled

            graph = explore_compiled(as_kernel_tables(flat), starts, nq, max_states, deadline)
        else:
            graph = explore(ex, starts, n, max_states, deadline)
    except StateLimit:
        raise PlannerLimit(f"the key abstraction has more than {max_states} states",
                           hint="raise --max-states") from None
    except SearchTimeout:
        raise PlannerLimit("the key abstraction ran past the time limit",
                           hint="raise --time-limit") from None
    if deadline is not None and time.monotonic() > deadline:
        raise PlannerLimit("the key abstraction ran past the time limit",
                           hint="raise --time-limit")
    if search == "c":
        best = native.best_cycle_native(graph, rbs)
    elif search == "numba":
        from ltlreact.planner.methods.keys.compiled import best_cycle_compiled

        best = best_cycle_compiled(graph, rbs)
    else:
        tgts = graph.tgts if isinstance(graph.tgts, list) else graph.tgts.tolist()
        best = best_cycle(graph.ptr, graph.dst, graph.cost, graph.acc, graph.d0,
                          as_list(graph.pending), [tuple(t) for t in tgts], rbs, graph.adj)
    if best is None:
        raise NoPlan("no accepting lasso exists: " + explain_no_plan(robots, buchi))
    v, cycle = best
    pre_steps = _steps(ex, graph, v)
    cyc_steps: list[tuple[Pos, ...]] = []
    cur = v
    for w, acc in cycle:
        cyc_steps.extend(_hold(_pay(ex, graph, cur, w, acc)))
        cur = w
    pre, suf = _realise(rbs, pre_steps, cyc_steps)
    if prefix_independent:
        pre, suf = _enter_cheapest(rbs, pre, suf, cache)
    pre_cost = sum(_path_cost(rb, list(p) + [s[0]]) for rb, p, s in zip(rbs, pre, suf,
                                                                        strict=True))
    return KeySolution(prefix=tuple(tuple(p) for p in pre), suffix=tuple(tuple(s) for s in suf),
                       abstract_states=len(graph.d0), abstract_edges=len(graph.dst),
                       prefix_optimal=pre_cost == 0 and n > 0, search=search)


def _pay(ex: Expander, graph: AbstractGraph, u: int, w: int, accepting: bool) -> Pay:
    """Return the step and hold of the cheapest edge ``u -> w`` (accepting, if asked)."""
    pos, q = graph.node(u)
    return ex.pay(pos, q, graph.node(w), accepting)


def _realise(rbs: Sequence[KeyRobot], pre_steps: list[tuple[Pos, ...]],
             cyc_steps: list[tuple[Pos, ...]]) -> tuple[list[list[Node]], list[list[Node]]]:
    """Return real prefix and suffix cells; unroll the cycle once where a traveller's path differs.

    ``pre_steps`` ends at the cycle's node, ``cyc_steps`` ends there again.
    """
    origins = [0] * len(rbs)
    last: list[Pos] = list(pre_steps[0])

    def run(steps: list[tuple[Pos, ...]]) -> list[list[Node]]:
        out: list[list[Node]] = [[] for _ in rbs]
        for st in steps:
            for i, (rb, p) in enumerate(zip(rbs, st, strict=True)):
                prev = last[i]
                if isinstance(prev, int) and not isinstance(p, int):
                    origins[i] = prev
                last[i] = p
                out[i].append(rb.cell(p, origins[i]))
        return out

    pre = run(pre_steps)
    first = run(cyc_steps)
    if all(a[-1] == b[-1] for a, b in zip(pre, first, strict=True)):
        return [p[:-1] for p in pre], [[p[-1]] + c[:-1] for p, c in zip(pre, first, strict=True)]
    second = run(cyc_steps)
    return ([p + c[:-1] for p, c in zip(pre, first, strict=True)],
            [[c[-1]] + s2[:-1] for c, s2 in zip(first, second, strict=True)])


def _hold(pay: tuple[tuple[Pos, ...], int]) -> list[tuple[Pos, ...]]:
    new, t = pay
    return [tuple(advance(p, s) for p in new) for s in range(t)]


def _steps(ex: Expander, graph: AbstractGraph, v: int) -> list[tuple[Pos, ...]]:
    """Return the abstract positions of every time step from 0 to node ``v``."""
    chain = [v]
    while graph.par0[chain[-1]] != -1:
        chain.append(graph.par0[chain[-1]])
    chain.reverse()
    start = graph.node(chain[0])[0]
    out = [start] * graph.init_hold[chain[0]]
    for a, b in zip(chain, chain[1:], strict=False):
        out.extend(_hold(_pay(ex, graph, a, b, False)))
    return out



def _path_cost(rb: KeyRobot, path: list[Node]) -> int:
    total = 0
    for a, b in zip(path, path[1:], strict=False):
        if a == b:
            total += rb.ts.stay_cost
        else:
            total += next(c for v, c in rb.ts.moves[a] if v == b)
    return total


def _enter_cheapest(rbs: Sequence[KeyRobot], pre: list[list[Node]], suf: list[list[Node]],
                    cache: PlannerCache | None = None,
                    ) -> tuple[list[list[Node]], list[list[Node]]]:
    """Return the lasso re-entered at its cheapest cycle state (prefix-independent formulas)."""
    dists = [start_tree(rb.ts, cache) for rb in rbs]
    length = len(suf[0])
    cur = sum(_path_cost(rb, list(p) + [s[0]]) for rb, p, s in zip(rbs, pre, suf, strict=True))
    best_i, best_c = -1, cur
    for i in range(length):
        c = 0
        for rb, dist, s in zip(rbs, dists, suf, strict=True):
            c += rb.mu * dist[s[i]][0]
        if c < best_c:
            best_i, best_c = i, c
    if best_i < 0:
        return pre, suf
    legs = []
    for dist, s in zip(dists, suf, strict=True):
        cell = s[best_i]
        back = [cell]
        while dist[back[-1]][1] is not None:
            back.append(dist[back[-1]][1])
        legs.append(back[::-1][:-1])   # start .. before the cycle state
    k = max(len(leg) for leg in legs)
    new_pre = []
    for leg, s in zip(legs, suf, strict=True):
        pad = [s[best_i]] * (k - len(leg))
        new_pre.append(leg + pad if leg else pad)
    # robots that arrive early wait on the cycle cell: the padding above precedes the cycle
    new_suf = [s[best_i:] + s[:best_i] for s in suf]
    return new_pre, new_suf

