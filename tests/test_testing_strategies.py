"""The public strategies of ltlreact.testing: admissible, periodic, shrinking, random specs."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from hypothesis import HealthCheck, find, given, settings
from hypothesis import strategies as st

import monitors
from ltlreact.errors import NoPlan
from ltlreact.planner import plan
from ltlreact.planner.validate import lasso_word
from ltlreact.problem import problem_from_spec
from ltlreact.sim import LoopConfig, Schedule, simulate
from ltlreact.spec import load_spec
from ltlreact.testing import (
    environment_model,
    finite_schedules,
    intruder_walks,
    ltl_formulas,
    periodic_schedules,
    random_specs,
    schedules,
)
from ltlreact.workspace import transition_systems

SURV = "examples/surveillance/spec.yaml"
SPEC = load_spec(SURV)
PROBLEM = problem_from_spec(SPEC)
MSPEC = monitors.load_spec(SURV)
QUICK = settings(max_examples=10, deadline=None, database=None,
                 suppress_health_check=list(HealthCheck))


def _env_findings(res):
    lines = [json.dumps(r) for r in res.trace_lines()]
    report = monitors.check(MSPEC, monitors.parse_trace(lines, MSPEC), route="own")
    return list(report.environment)


@QUICK
@given(finite_schedules(SPEC, max_events=6, long_gap=30))
def test_finite_schedules_are_admissible(schedule: Schedule) -> None:
    assert schedule.repeat is None
    res = simulate(PROBLEM, schedule, LoopConfig(steps=150), cache=_CACHE)
    assert not [e for e in res.events if e["type"] == "assumption-broken"]
    assert _env_findings(res) == []


_CACHE: dict = {}


@QUICK
@given(periodic_schedules(SPEC, max_events=4, max_period=30))
def test_periodic_schedules_repeat_and_are_admissible(schedule: Schedule) -> None:
    start, period = schedule.repeat
    assert all(e.step < start + period for e in schedule.events)
    # the period's events come back one period later, at the shifted step
    for e in schedule.events:
        if e.step >= start:
            again = schedule.at(e.step + period)
            assert [(x.set, x.location) for x in again] == [(e.set, e.location)]
    res = simulate(PROBLEM, schedule, LoopConfig(steps=600), cache=_CACHE)
    assert not [e for e in res.events if e["type"] == "assumption-broken"]
    if res.loop_start is not None:
        assert res.loop_start >= start
        assert (len(res.trace) - res.loop_start) % period == 0
        assert _env_findings(res) == []


def test_schedules_shrink_to_one_entry_event() -> None:
    s = find(finite_schedules(SPEC), lambda s: any(dict(e.set).get("intrusion")
                                                    for e in s.events),
             settings=settings(database=None, max_examples=500))
    assert [e.to_json() for e in s.events] == [
        {"step": 1, "set": {"intrusion": True}, "location": {"intrusion": [0, 10]}}]


def test_periodic_shrinks_to_small_period() -> None:
    s = find(periodic_schedules(SPEC), lambda s: True, settings=settings(database=None))
    assert s.repeat is not None and s.repeat[1] <= 2 and len(s.events) == 1


def test_intruder_walks_follow_neighbours_and_closed_ones_return() -> None:
    model = environment_model(SPEC)

    @QUICK
    @given(st.sampled_from(sorted(model.neighbours)), st.data())
    def check(start, data) -> None:
        walk = data.draw(intruder_walks(model, start, closed=True))
        here = start
        for c in walk:
            assert c in model.neighbours[here]
            here = c
        assert here == start
    check()


def test_unknown_schedule_kind_is_an_error() -> None:
    from ltlreact.errors import LtlreactError
    with pytest.raises(LtlreactError, match="unknown schedule kind"):
        schedules(SPEC, "sometimes")


def test_ltl_formulas_parse_with_the_monitor() -> None:
    @QUICK
    @given(ltl_formulas(("a", "b")))
    def check(f: str) -> None:
        assert monitors.parse(f) is not None
    check()


def _lasso_word(p, robots):
    pre, loop = lasso_word(p, robots)  # the planner's own reading of its plan's letters
    atoms = set().union(*(t.propositions for t in robots))
    return monitors.Word.from_letters(pre + loop, len(pre), atoms)


@pytest.mark.parametrize("seed", [0])
def test_random_spec_plans_are_sound_and_fast_equals_exact(seed: int) -> None:
    from monitors import spot_route

    @settings(max_examples=8, deadline=None, database=None,
              suppress_health_check=list(HealthCheck))
    @given(random_specs(max_size=4, max_robots=2, max_props=3, max_queries=2, max_leaves=4))
    def check(spec) -> None:
        robots = list(transition_systems(spec).values())
        formula = " & ".join(f"F(G({q.phi}))" for q in spec.queries)
        try:
            exact = plan(robots, formula, engine="exact")
        except NoPlan:
            with pytest.raises(NoPlan):
                plan(robots, formula, engine="fast")
            return
        fast = plan(robots, formula, engine="fast")
        assert fast.cost_prefix + fast.cost_suffix == exact.cost_prefix + exact.cost_suffix
        for p in (exact, fast):
            word = _lasso_word(p, robots)
            assert monitors.holds(formula, word)
            assert spot_route.satisfies(monitors.parse(formula), word)
    check()


def test_docs_example_spec_exists() -> None:
    assert Path(SURV).exists()
