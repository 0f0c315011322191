"""The fast engine's ``keys`` method (key-cell abstraction, timed holds) against exact.

Random small instances: grids up to 6x6 with obstacles, 1 to 3 robots with
free stays and one move cost each, random formulas with F, G, X, U, W,
negation, conjunction and disjunction, raw or as reduced specs ``FG(..)``.
Properties: the same suffix cost as the exact engine, the same verdict when
no plan exists, and every plan a legal lasso with its stated costs whose
word Spot accepts (:func:`ltlreact.planner.validate.validate`).
"""

from __future__ import annotations

import pytest
from grid_helpers import box_moves
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from ltlreact.errors import NoPlan, PlannerLimit
from ltlreact.planner import Limits, exact, fast
from ltlreact.planner.cache import PlannerCache
from ltlreact.planner.validate import validate
from ltlreact.testing import ltl_formulas
from ltlreact.ts import RobotTS

CACHE = PlannerCache()
PROPS = ("a", "b", "c")
LIMITS = Limits(max_states=150_000, time_limit_s=None)


def _formula(depth: int) -> st.SearchStrategy[str]:
    return ltl_formulas(PROPS, max_leaves=2 ** depth)


#: Raw formulas, recurrence with an X-constraint (MT*'s phi2 shape), and reduced specs.
FORMULAS = st.one_of(
    _formula(3),
    st.builds(lambda p, q, f: f"G F {p} & G({p} -> X(!{p} U {q})) & ({f})",
              st.sampled_from(PROPS), st.sampled_from(PROPS), _formula(2)),
    st.builds(lambda f: f"FG({f})", _formula(3)),
)


@st.composite
def instances(draw: st.DrawFn) -> tuple[list[RobotTS], str]:
    n = draw(st.integers(1, 3))
    side = {1: 6, 2: 5, 3: 3}[n]
    w, h = draw(st.integers(1, side)), draw(st.integers(2, side))
    cells = [(x, y) for x in range(w) for y in range(h)]
    blocked = frozenset(draw(st.sets(st.sampled_from(cells), max_size=len(cells) // 4)))
    free = sorted(set(cells) - blocked) or cells
    if len(free) == len(cells):
        blocked = frozenset()
    robots = []
    for i in range(n):
        labels: dict[tuple[int, int], set[str]] = {}
        for p in draw(st.sets(st.sampled_from(PROPS), min_size=1)):
            for c in draw(st.sets(st.sampled_from(free), min_size=1, max_size=2)):
                labels.setdefault(c, set()).add(p)
        robots.append(RobotTS.build(
            f"r{i + 1}", box_moves(w, h, blocked, draw(st.sampled_from((1, 1, 2)))),
            start=draw(st.sampled_from(free)), stay_cost=0, labels=labels))
    return robots, draw(FORMULAS)


def _needed(robots: list[RobotTS], aps: frozenset[str]) -> list[RobotTS]:
    return [r for r in robots if r.propositions & aps]


@settings(deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(instances())
def test_keys_suffix_cost_equals_exact(inst: tuple[list[RobotTS], str]) -> None:
    robots, formula = inst
    buchi = CACHE.translate(formula)
    group = _needed(robots, buchi.aps)
    if not group:
        return
    try:
        ref = exact.solve(group, buchi, limits=LIMITS)
    except PlannerLimit:
        event("exact hit its bound")
        return
    except NoPlan:
        event("no plan")
        with pytest.raises(NoPlan):
            fast.solve(group, buchi, methods=("keys",))
        return
    got = fast.solve(group, buchi, methods=("keys",))
    event(f"robots {len(group)}, prefix {'<=' if got.cost_prefix <= ref.cost_prefix else '>'}")
    assert got.stats["method"] == "keys"
    assert got.cost_suffix == ref.cost_suffix
    check = validate(got, group, formula)
    assert check.legal, check.problems
    assert check.satisfies, check.problems


def test_keys_times_an_x_constraint_exactly() -> None:
    """A gather letter may not be held twice: the robot must leave and come back."""
    line = {x: [(x + d, 1) for d in (-1, 1) if 0 <= x + d < 3] for x in range(3)}
    r = RobotTS.build("r", line, start=0, stay_cost=0, labels={0: {"a"}, 2: {"b"}})
    f = "G F a & G(a -> X(!a U b))"
    got = fast.solve([r], CACHE.translate(f), methods=("keys",))
    assert got.cost_suffix == 4  # 0 -> 1 -> 2 -> 1 -> 0
    assert validate(got, [r], f).ok


def test_keys_standing_still_is_a_cycle() -> None:
    """MT* reports 2 for Q0 where standing still costs 0 (README); keys finds 0."""
    line = {x: [(x + d, 1) for d in (-1, 1) if 0 <= x + d < 4] for x in range(4)}
    r1 = RobotTS.build("r1", line, start=1, stay_cost=0, labels={0: {"up"}})
    r2 = RobotTS.build("r2", line, start=2, stay_cost=0, labels={3: {"ga"}})
    got = fast.solve([r1, r2], CACHE.translate("G F up & G F ga"), methods=("keys",))
    assert (got.cost_suffix, got.cost_prefix) == (0, 2)


def test_keys_refuses_paid_stays() -> None:
    line = {x: [(x + d, 1) for d in (-1, 1) if 0 <= x + d < 3] for x in range(3)}
    r = RobotTS.build("r", line, start=0, stay_cost=1, labels={2: {"a"}})
    with pytest.raises(fast.NotApplicable):
        fast.solve([r], CACHE.translate("G F a & G(a -> X !a)"), methods=("keys",))
