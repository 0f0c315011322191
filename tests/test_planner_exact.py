"""The exact (reference) engine: hand-computed optima, objectives, limits, no-plan diagnosis,
and agreement with a brute-force enumeration of short lassos checked by Spot."""

from __future__ import annotations

import itertools

import pytest

from ltlreact.errors import NoPlan, PlannerLimit
from ltlreact.logic import spot_adapter
from ltlreact.planner import Limits, Objective, plan
from ltlreact.planner.graphs import components
from ltlreact.planner.methods.product import Product
from ltlreact.planner.validate import validate
from ltlreact.ts import RobotTS


def line(n: int) -> dict[int, list[tuple[int, int]]]:
    return {x: [(x + d, 1) for d in (-1, 1) if 0 <= x + d < n] for x in range(n)}


def grid(w: int, h: int, obstacles: frozenset[tuple[int, int]] = frozenset()):
    cells = {(x, y) for x in range(w) for y in range(h)} - obstacles
    return {c: [((c[0] + dx, c[1] + dy), 1) for dx, dy in ((1, 0), (-1, 0), (0, 1), (0, -1))
                if (c[0] + dx, c[1] + dy) in cells] for c in cells}


def robot(name, moves, start, labels, stay_cost=0):
    return RobotTS.build(name, moves, start=start, stay_cost=stay_cost,
                         labels={k: {v} if isinstance(v, str) else set(v)
                                 for k, v in labels.items()})


def exact(robots, formula, **kw):
    p = plan(robots, formula, engine="exact", **kw)
    check = validate(p, robots, formula)
    assert check.ok, check.problems
    return p


def test_patrol_on_a_line_suffix_then_prefix():
    r = robot("r", line(4), 0, {1: "a", 3: "b"})
    p = exact([r], "FG(F a & F b)")
    assert (p.cost_suffix, p.cost_prefix) == (4, 1)
    # the suffix starts where the prefix is cheapest: at the a cell
    assert p.prefix["r"] == (0,) and p.suffix["r"][0] == 1
    assert p.optimal and p.gap == 0.0 and p.engine == "exact"


def test_weighted_objective_trades_prefix_for_suffix():
    # a cycle of cost 6 near the start, a free cycle (a & b on one cell) 6 steps away
    r = robot("r", line(10), 6, {5: {"a"}, 8: {"b"}, 0: {"a", "b"}})
    lex = exact([r], "FG(F a & F b)")
    assert (lex.cost_suffix, lex.cost_prefix) == (0, 6)
    w1 = exact([r], "FG(F a & F b)", objective=Objective("weighted", beta=1.0))
    assert (w1.cost_prefix, w1.cost_suffix) == (6, 0) and w1.objective == "weighted"
    w01 = exact([r], "FG(F a & F b)", objective=Objective("weighted", beta=0.1))
    # the start lies on the near cycle 6 -> 8 -> 5 -> 6: no prefix at all
    assert (w01.cost_prefix, w01.cost_suffix) == (0, 6)
    assert w01.value == pytest.approx(0.6)


def test_stay_cost_is_paid_in_the_suffix():
    uav = robot("u", line(3), 1, {1: "a"}, stay_cost=1)
    p = exact([uav], "FG a")
    assert (p.cost_prefix, p.cost_suffix) == (0, 1) and p.suffix["u"] == (1,)


def test_the_start_label_is_read_first():
    r = robot("r", line(3), 0, {0: "a", 1: "b"})
    assert exact([r], "a & FG !a").cost_prefix == 1  # a now, then leave for good
    with pytest.raises(NoPlan):
        plan([r], "b & GF a", engine="exact")  # b is false at the start
    p = exact([r], "X b & G F a")
    assert p.path_of("r")[0][:2] == (0, 1) or p.suffix["r"][:2] == (0, 1)


def test_two_robots_must_meet_on_a_joint_letter():
    r1 = robot("r1", line(5), 0, {4: "a"})
    r2 = robot("r2", line(5), 4, {0: "b"})
    p = exact([r1, r2], "GF(a & b)")
    # both must be at their cells together: r1 walks 4, r2 walks 4; then both stay (cost 0)
    assert (p.cost_prefix, p.cost_suffix) == (8, 0)


def test_unneeded_robots_stay_idle():
    r1 = robot("r1", line(3), 0, {2: "a"})
    r2 = robot("r2", line(3), 1, {0: "z"}, stay_cost=1)
    p = exact([r1, r2], "FG a")
    assert p.idle == ("r2",) and p.suffix["r2"] == (1,) and p.prefix["r2"] == ()
    assert (p.cost_prefix, p.cost_suffix) == (2, 0)


def test_true_lets_everyone_stay():
    r = robot("r", line(3), 2, {0: "a"}, stay_cost=1)
    p = exact([r], "true")
    assert p.idle == ("r",) and (p.cost_prefix, p.cost_suffix) == (0, 0)


def test_unreachable_proposition_is_named():
    walls = frozenset({(1, 0), (1, 1), (1, 2)})
    r = robot("r1", grid(3, 3, walls), (0, 0), {(2, 2): "goal"})
    with pytest.raises(NoPlan) as info:
        plan([r], "GF goal", engine="exact")
    msg = str(info.value)
    assert "goal" in msg and "unreachable for every robot that could serve it: r1" in msg


def test_impossible_joint_letter_is_pruned_and_reported():
    r = robot("r", line(3), 0, {0: "a", 2: "b"})
    prod = Product([r], spot_adapter.translate("GF(a & b)"))
    assert prod.pruned_edges >= 1
    with pytest.raises(NoPlan) as info:
        plan([r], "GF(a & b)", engine="exact")
    assert "no joint run" in str(info.value)


def test_state_limit_raises_planner_limit():
    r1 = robot("r1", grid(6, 6), (0, 0), {(5, 5): "a"})
    r2 = robot("r2", grid(6, 6), (5, 5), {(0, 0): "b"})
    with pytest.raises(PlannerLimit) as info:
        plan([r1, r2], "GF a & GF b", engine="exact", limits=Limits(max_states=100))
    assert info.value.best is None and "100" in str(info.value)


def test_time_limit_raises_planner_limit():
    r1 = robot("r1", grid(8, 8), (0, 0), {(7, 7): "a"})
    r2 = robot("r2", grid(8, 8), (7, 7), {(0, 0): "b"})
    with pytest.raises(PlannerLimit) as info:
        plan([r1, r2], "GF a & GF b", engine="exact", limits=Limits(time_limit_s=1e-6))
    best = info.value.best
    assert best is None or (not best.optimal and validate(best, [r1, r2], "GF a & GF b").ok)


def test_components_of_a_small_graph():
    succ = [[(1, 1, False)], [(0, 1, False), (2, 1, False)], [(2, 0, True)], []]
    comp = components(succ)
    assert comp[0] == comp[1] and len({comp[0], comp[2], comp[3]}) == 3


def _brute_force(r: RobotTS, formula: str, objective: Objective, max_len: int):
    """Return the best (key, k, L) over lassos of at most ``max_len`` states, checked by Spot."""
    best = None
    for n in range(1, max_len + 1):
        for tail in itertools.product(r.nodes, repeat=n - 1):
            states = (r.start,) + tail
            if any(b not in dict(r.successors(a)) for a, b in itertools.pairwise(states)):
                continue
            for k in range(n):
                pre, suf = states[:k], states[k:]
                if suf[0] not in dict(r.successors(suf[-1])):
                    continue
                steps = list(itertools.pairwise(states)) + [(suf[-1], suf[0])]
                costs = [dict(r.successors(a))[b] for a, b in steps]
                cp, cs = sum(costs[:k]), sum(costs[k:])
                key = objective.key(cp, cs)
                if best is not None and key >= best:
                    continue
                if spot_adapter.word_satisfies(formula, [r.label(s) for s in pre],
                                               [r.label(s) for s in suf]):
                    best = key
    return best


@pytest.mark.parametrize("formula", [
    "FG(F a & F b)", "GF a & G(a -> X !a)", "F(a & X X b) & FG !a", "G(a -> X(!a U b)) & GF a",
    "FG(a | b)", "(!b U a) & GF b",
])
@pytest.mark.parametrize("objective", [Objective(), Objective("weighted", beta=2.0)])
def test_exact_matches_brute_force(formula, objective):
    r = robot("r", line(3), 1, {0: "a", 2: "b"})
    p = exact([r], formula, objective=objective)
    assert objective.key(p.cost_prefix, p.cost_suffix) == _brute_force(r, formula, objective, 6)
