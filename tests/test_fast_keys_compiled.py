"""The ``keys`` method's compiled search against its plain-Python reference.

``solve_keys`` explores the abstract product and picks the cheapest cycle in
numba kernels; ``compiled=False`` runs the plain-Python reference of both
(the search as it was before the kernels, which the exact-engine comparison
in test_planner_fast_keys.py covers). The two must agree on everything: the
abstract graph's size and the lasso itself (same nodes in the same order,
same tie-breaks), or both raise the same error. The instances are larger
than the exact engine could check quickly, with up to 3 robots and several
propositions, so that travellers, timed holds and many-letter products occur.
"""

from __future__ import annotations

import time

import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from ltlreact.errors import NoPlan, PlannerLimit
from ltlreact.planner.cache import PlannerCache
from ltlreact.planner.methods.keys import solve_keys
from ltlreact.testing import ltl_formulas
from ltlreact.ts import RobotTS

CACHE = PlannerCache()
PROPS = ("a", "b", "c", "d")

FORMULAS = st.one_of(
    ltl_formulas(PROPS, max_leaves=6),
    st.builds(lambda p, q, f: f"G F {p} & G({p} -> X(!{p} U {q})) & ({f})",
              st.sampled_from(PROPS), st.sampled_from(PROPS), ltl_formulas(PROPS, max_leaves=3)),
    st.builds(lambda f: f"FG({f})", ltl_formulas(PROPS, max_leaves=6)),
)


def _moves(w: int, h: int, blocked: frozenset[tuple[int, int]], cost: int) -> dict:
    free = {(x, y) for x in range(w) for y in range(h)} - blocked
    return {c: [((c[0] + dx, c[1] + dy), cost) for dx, dy in ((1, 0), (-1, 0), (0, 1), (0, -1))
                if (c[0] + dx, c[1] + dy) in free] for c in sorted(free)}


@st.composite
def instances(draw: st.DrawFn) -> tuple[list[RobotTS], str]:
    n = draw(st.integers(1, 3))
    side = {1: 8, 2: 6, 3: 5}[n]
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
        robots.append(RobotTS.build(
            f"r{i + 1}", _moves(w, h, blocked, draw(st.sampled_from((1, 1, 3)))),
            start=draw(st.sampled_from(free)), stay_cost=0, labels=labels))
    return robots, draw(FORMULAS)


def _run(robots: list[RobotTS], formula: str, compiled: bool) -> object:
    buchi = CACHE.translate(formula)
    group = [r for r in robots if r.propositions & buchi.aps]
    try:
        return solve_keys(group, buchi, max_states=20_000, compiled=compiled,
                          prefix_independent=formula.startswith("FG("))
    except (NoPlan, PlannerLimit) as exc:
        return type(exc)


@settings(deadline=None, max_examples=300,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(instances())
def test_compiled_search_equals_reference(inst: tuple[list[RobotTS], str]) -> None:
    robots, formula = inst
    if not any(r.propositions & CACHE.translate(formula).aps for r in robots):
        return
    ref = _run(robots, formula, compiled=False)
    got = _run(robots, formula, compiled=True)
    event("no plan" if ref is NoPlan else "limit" if ref is PlannerLimit else "plan")
    assert got == ref


def _line(n: int) -> dict[int, list[tuple[int, int]]]:
    return {x: [(x + d, 1) for d in (-1, 1) if 0 <= x + d < n] for x in range(n)}


def test_compiled_search_stops_at_max_states() -> None:
    r = RobotTS.build("r", _line(30), start=0, stay_cost=0, labels={0: {"a"}, 29: {"b"}})
    buchi = CACHE.translate("G F a & G F b")
    assert solve_keys([r], buchi).suffix   # the plan exists
    with pytest.raises(PlannerLimit, match="more than 2 states"):
        solve_keys([r], buchi, max_states=2)


def test_compiled_search_stops_at_the_deadline() -> None:
    r = RobotTS.build("r", _line(30), start=0, stay_cost=0, labels={0: {"a"}, 29: {"b"}})
    with pytest.raises(PlannerLimit, match="time limit"):
        solve_keys([r], CACHE.translate("G F a & G F b"), deadline=time.monotonic() - 1)


def test_compiled_search_reports_no_plan() -> None:
    r = RobotTS.build("r", _line(3), start=0, stay_cost=0, labels={2: {"a"}})
    with pytest.raises(NoPlan):
        solve_keys([r], CACHE.translate("G F a & G !a"))
