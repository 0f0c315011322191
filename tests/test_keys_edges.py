"""The plain search's macro edges against a straightforward loop over the same moves.

:meth:`Expander.edges` lists a node's keys per row by C-level ``map`` from
per-row move columns and per-(state, letter, hold bounds) hold kinds, then
makes one dict (first place kept, the least cost set again where a key
repeats). The loop below is the definition it shortcuts: every row, every
move (:meth:`Expander.joint`), every hold of ``plan(q, letter, bound)``, the
first of least cost per key, keys in order of first appearance. Both must
give the same dict in the same order (the order is the nodes' discovery
order, which the compiled kernels reproduce) on every node the search
reaches, on instances with travellers, timed holds and repeated keys.
"""

from __future__ import annotations

import gc
from typing import Any

from grid_helpers import box_moves
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from ltlreact.planner.cache import PlannerCache
from ltlreact.planner.methods.keys.abstraction import (
    Expander,
    Holds,
    KeyRobot,
    Stepper,
    advance,
    first_least,
)
from ltlreact.planner.methods.keys.reference import best_cycle, explore
from ltlreact.testing import ltl_formulas
from ltlreact.ts import RobotTS

CACHE = PlannerCache()
PROPS = ("a", "b", "c")

FORMULAS = st.one_of(
    ltl_formulas(PROPS, max_leaves=5),
    st.builds(lambda p, q: f"G F {p} & G({p} -> X(!{p} U {q}))",
              st.sampled_from(PROPS), st.sampled_from(PROPS)),
    st.builds(lambda p, q: f"G F {p} & G({p} -> X X {q})",
              st.sampled_from(PROPS), st.sampled_from(PROPS)),
)


@st.composite
def instances(draw: st.DrawFn) -> tuple[list[RobotTS], str]:
    n = draw(st.integers(1, 3))
    side = {1: 7, 2: 5, 3: 4}[n]
    w, h = draw(st.integers(2, side)), draw(st.integers(2, side))
    cells = [(x, y) for x in range(w) for y in range(h)]
    blocked = frozenset(draw(st.sets(st.sampled_from(cells), max_size=len(cells) // 4)))
    free = sorted(set(cells) - blocked)
    robots = []
    for i in range(n):
        labels: dict[tuple[int, int], set[str]] = {}
        for p in draw(st.sets(st.sampled_from(PROPS), min_size=1)):
            for c in draw(st.sets(st.sampled_from(free), min_size=1, max_size=2)):
                labels.setdefault(c, set()).add(p)
        robots.append(RobotTS.build(f"r{i + 1}", box_moves(w, h, blocked),
                                    start=draw(st.sampled_from(free)), stay_cost=0,
                                    labels=labels))
    return robots, draw(FORMULAS)


def _loop_edges(ex: Expander, pos: tuple[Any, ...], q: int) -> dict[int, int]:
    """Return the macro edges of ``(pos, q)`` by the plain loop (the definition)."""
    merged: dict[int, int] = {}
    for row in ex.steps(pos):
        letter = row[0]
        if not ex.product.step(q, letter):
            continue
        for new, cost, rmax, ready in ex.joint(row):
            for q2, acc, t, is_long in ex.holds.plan(q, letter, rmax):
                cfg = ready if is_long else ex.encode(
                    tuple(advance(x, t - 1) for x in ex.decode(new)))
                key = ((cfg * ex.nq + q2) << 1) | acc
                if key not in merged or cost < merged[key]:
                    merged[key] = cost
    return merged


@settings(deadline=None, max_examples=150,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(instances())
def test_edges_equal_the_plain_loop_in_order(inst: tuple[list[RobotTS], str]) -> None:
    robots, formula = inst
    buchi = CACHE.translate(formula)
    group = [r for r in robots if r.propositions & buchi.aps]
    if not group:
        return
    product = Stepper(buchi)
    rbs = [KeyRobot(r, buchi.aps) for r in group]
    ex = Expander(rbs, product, Holds(product))
    start = tuple(0 for _ in rbs)
    seen = {ex.code((start, q)) for q in range(buchi.num_states)}
    todo = sorted(seen)
    repeated = short = False
    while todo and len(seen) < 400:
        node = ex.key(todo.pop())
        got = ex.edges(*node)
        want = _loop_edges(ex, *node)
        assert list(got.items()) == list(want.items())
        short |= any(k[0] == 0 for k in ex._kinds.values())
        for row in ex.steps(node[0]):
            if row[2] is not None and len(set(row[2][0])) < len(row[2][0]):
                repeated = True
        for e in got:
            if e >> 1 not in seen:
                seen.add(e >> 1)
                todo.append(e >> 1)
    event("a shorter hold" if short else "long holds only")
    event("moves ready at the same positions" if repeated else "distinct moves")


def test_searches_restore_the_collector() -> None:
    buchi = CACHE.translate("G F a & G F b")
    r = RobotTS.build("r", {x: [(x + d, 1) for d in (-1, 1) if 0 <= x + d < 6]
                            for x in range(6)},
                      start=0, stay_cost=0, labels={0: {"a"}, 5: {"b"}})
    product = Stepper(buchi)
    rbs = [KeyRobot(r, buchi.aps)]
    ex = Expander(rbs, product, Holds(product))
    starts = [(q2, t) for q2, (_, t) in ex.holds.long(buchi.init, rbs[0].lab[0], 1).items()]
    for enabled in (True, False):
        (gc.enable if enabled else gc.disable)()
        try:
            g = explore(ex, starts, 1, 1_000, None)
            assert gc.isenabled() is enabled
            best = best_cycle(g.ptr, g.dst, g.cost, g.acc, g.d0, list(g.pending),
                              [tuple(t) for t in g.tgts], rbs, g.adj)
            assert gc.isenabled() is enabled
            assert best is not None
        finally:
            gc.enable()
    assert gc.get_freeze_count() == 0


@given(st.lists(st.tuples(st.integers(0, 6), st.integers(0, 9)), max_size=30))
def test_first_least_is_the_first_of_least_cost_loop(pairs: list[tuple[int, int]]) -> None:
    want: dict[int, int] = {}
    for key, cost in pairs:
        if key not in want or cost < want[key]:
            want[key] = cost
    got = first_least([k for k, _ in pairs], [c for _, c in pairs])
    assert list(got.items()) == list(want.items())


def _queue_search(rb: KeyRobot, c: Any) -> list[tuple[Any, int, list[Any]]]:
    """Return the nearest targets of ``c`` via >= 1 non-target cell, by a FIFO queue."""
    from collections import deque

    par: dict[Any, Any] = {}
    q: deque[tuple[Any, int]] = deque()
    for v, _ in rb.ts.moves[c]:
        if v not in rb.targets and v not in par:
            par[v] = c
            q.append((v, 1))
    out: list[tuple[Any, int, list[Any]]] = []
    found: set[Any] = set()
    while q:
        u, d = q.popleft()
        for v, _ in rb.ts.moves[u]:
            if v in rb.targets:
                if v not in found:
                    found.add(v)
                    path = [v, u]
                    while path[-1] != c:
                        path.append(par[path[-1]])
                    out.append((v, d + 1, path[::-1]))
            elif v not in par:
                par[v] = u
                q.append((v, d + 1))
    return out


@settings(deadline=None, max_examples=150)
@given(instances())
def test_key_searches_equal_a_fifo_queue_search(inst: tuple[list[RobotTS], str]) -> None:
    robots, _ = inst
    for r in robots:
        rb = KeyRobot(r, frozenset(PROPS))
        for c in rb.cells:
            assert rb._search(c) == _queue_search(rb, c)
