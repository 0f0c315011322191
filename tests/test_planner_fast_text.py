"""plan(engine="fast") runs gf-cover on the formula text before any translation (handover 1)."""

from __future__ import annotations

import pytest

from ltlreact.errors import NoPlan
from ltlreact.planner import Objective, PlannerCache, fast, plan
from ltlreact.planner.validate import validate
from ltlreact.ts import RobotTS


def _line(n: int) -> dict:
    return {x: [(x + d, 1) for d in (-1, 1) if 0 <= x + d < n] for x in range(n)}


def test_sixteen_recurrences_are_planned_without_an_automaton() -> None:
    """Spot needs over 60 s for this automaton (2^16 edges); gf-cover needs none."""
    labels = {x: {f"u{x}"} for x in range(1, 17)}
    r = RobotTS.build("uav", _line(17), start=0, stay_cost=0, labels=labels)
    formula = "FG(" + " & ".join(f"F u{i}" for i in range(1, 17)) + ")"
    cache = PlannerCache()
    p = plan([r], formula, engine="fast", cache=cache)
    assert p.stats["method"] == "gf-cover"
    assert p.stats["translate_s"] == 0.0
    assert cache.misses["translate"] == 0
    assert (p.cost_suffix, p.cost_prefix) == (30, 1)
    assert validate(p, [r]).legal


def test_text_route_reports_no_plan_with_the_formula() -> None:
    r = RobotTS.build("r", _line(3), start=0, stay_cost=0, labels={2: {"a"}},
                      propositions={"a", "b"})
    with pytest.raises(NoPlan, match="b"):
        plan([r], "FG(F a & F b)", engine="fast", cache=PlannerCache())


def test_text_route_declines_other_objectives_and_formulas() -> None:
    r = RobotTS.build("r", _line(3), start=0, stay_cost=0, labels={2: {"a"}})
    with pytest.raises(fast.NotApplicable):
        fast.solve_formula([r], "FG(F a)", objective=Objective("weighted", beta=2.0))
    with pytest.raises(fast.NotApplicable):
        fast.solve_formula([r], "G F a & G(a -> X !a)")
    got = plan([r], "G F a & G(a -> X !a)", engine="fast", cache=PlannerCache())
    assert got.cost_suffix == 2 and got.stats["method"] == "product"
