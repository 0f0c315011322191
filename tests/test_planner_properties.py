"""Property tests of the planner on random small instances (issue 3, evidence list).

Random grids up to 6x6 with obstacles, 1 to 3 robots, random phi from a
grammar with F, G, X, U, W, negation, conjunction and disjunction; the
reduced spec is ``FG(phi_1) [& FG(phi_2)]``. Properties: the fast engine's
cost equals the exact engine's (both objectives); every plan is a legal
lasso with its stated costs; its word satisfies the formula, checked by Spot
on fully valued letters (not by the planner's product); where exact finds no
plan, the independent emptiness check agrees.
"""

from __future__ import annotations

from hypothesis import HealthCheck, assume, event, given, settings
from hypothesis import strategies as st

from ltlreact.errors import NoPlan
from ltlreact.planner import Limits, Objective, feasible, plan
from ltlreact.planner.validate import validate
from ltlreact.testing import ltl_formulas
from ltlreact.ts import RobotTS

PROPS = ("a", "b", "c")
#: Keep the joint state space small enough for the exact engine in a unit test.
MAX_JOINT = 2000
LIMITS = Limits(max_states=200_000, time_limit_s=None)


def _formula(depth: int) -> st.SearchStrategy[str]:
    return ltl_formulas(PROPS + ("true",), max_leaves=2 ** depth)


PHI = _formula(3)
#: Patrol-like liveness (the queries of the paper), optionally constrained by a random phi.
PATROL = st.builds(
    lambda ps, extra: " & ".join([f"F {p}" for p in sorted(ps)]
                                 + ([f"({extra})"] if extra else [])),
    st.sets(st.sampled_from(PROPS), min_size=2), st.one_of(st.none(), _formula(2)))


def _moves(w: int, h: int, blocked: frozenset[tuple[int, int]], cost: int):
    free = {(x, y) for x in range(w) for y in range(h)} - blocked
    return {c: [((c[0] + dx, c[1] + dy), cost) for dx, dy in ((1, 0), (-1, 0), (0, 1), (0, -1))
                if (c[0] + dx, c[1] + dy) in free] for c in free}


@st.composite
def instances(draw: st.DrawFn) -> tuple[list[RobotTS], str]:
    n = draw(st.integers(1, 3))
    side = {1: 6, 2: 6, 3: 4}[n]
    w, h = draw(st.integers(1, side)), draw(st.integers(1, side))
    cells = [(x, y) for x in range(w) for y in range(h)]
    blocked = frozenset(draw(st.sets(st.sampled_from(cells), max_size=len(cells) // 4)))
    free = sorted(set(cells) - blocked)
    if not free:
        blocked, free = frozenset(), cells
    while len(free) ** n > MAX_JOINT:
        n -= 1
    where = {p: draw(st.sets(st.sampled_from(free), min_size=1, max_size=2)) for p in PROPS}
    robots = []
    for i in range(n):
        moves = _moves(w, h, blocked, draw(st.sampled_from((1, 1, 2))))
        serves = draw(st.sets(st.sampled_from(PROPS), min_size=1))
        labels: dict[tuple[int, int], set[str]] = {}
        for p in serves:
            for c in where[p]:
                labels.setdefault(c, set()).add(p)
        robots.append(RobotTS.build(f"r{i + 1}", moves, start=draw(st.sampled_from(free)),
                                    stay_cost=draw(st.sampled_from((0, 0, 1))), labels=labels))
    phis = draw(st.lists(st.one_of(PHI, PATROL, PATROL), min_size=1, max_size=2))
    return robots, " & ".join(f"FG({p})" for p in phis)


def _plan_or_none(robots, formula, engine, objective):
    try:
        return plan(robots, formula, engine=engine, objective=objective, limits=LIMITS)
    except NoPlan:
        return None


OBJECTIVES = st.sampled_from((Objective(), Objective("weighted", beta=1.0),
                              Objective("weighted", beta=3.0)))


@settings(suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(instances(), OBJECTIVES)
def test_fast_equals_exact_and_plans_are_checked_lassos(inst, objective):
    robots, formula = inst
    ref = _plan_or_none(robots, formula, "exact", objective)
    got = _plan_or_none(robots, formula, "fast", objective)
    event(f"robots: {len(robots)}")
    event("no plan" if ref is None else f"plan, suffix cost {min(ref.cost_suffix, 3)}+")
    if ref is None:
        assert got is None, f"fast found a plan where exact proved none: {got}"
        assert not feasible(robots, formula, limits=LIMITS)
        return
    assert got is not None, "fast found no plan where exact found one"
    assert feasible(robots, formula, limits=LIMITS)
    # Both are optima over lassos where they claim it (docs/planning.md, "Objective"), so
    # two claims agree; a plan without the claim is never below the other's proven bound.
    for a, b in ((ref, got), (got, ref)):
        if b.optimal:
            assert a.value >= b.value
            if a.optimal and objective.kind != "weighted":
                assert (a.cost_suffix, a.cost_prefix) == (b.cost_suffix, b.cost_prefix)
        assert a.value - a.gap <= b.value       # a's proven bound is below every plan
    for p in (ref, got):
        assert p.gap == 0.0 if p.optimal else p.gap >= 0.0
        check = validate(p, robots, formula)
        assert check.legal, check.problems
        assert check.satisfies, check.problems
        assert check.ok, check.problems


@settings(max_examples=15, suppress_health_check=[HealthCheck.too_slow])
@given(instances())
def test_plans_of_one_robot_only_never_beat_the_group(inst):
    """Adding a robot to a group can only lower the optimal cost (it may stay idle).

    Only for formulas without negation: F, G, X, U, W, & and | are monotone in
    the set of true propositions, so the idle robot's labels cannot hurt; with
    a negation they can (``FG !a`` with both robots starting on ``a``: the
    group must move both, the single robot only itself).
    """
    robots, formula = inst
    assume(len(robots) >= 2 and "!" not in formula)
    alone = _plan_or_none(robots[:1], formula, "exact", Objective())
    group = _plan_or_none(robots, formula, "exact", Objective())
    if alone is not None:
        assert group is not None
        assert (group.cost_suffix, group.cost_prefix) <= (alone.cost_suffix,
                                                          alone.cost_prefix) or any(
            r.stay_cost for r in robots[1:])
