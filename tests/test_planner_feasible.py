"""feasible(): the structural answer for GF conjunctions agrees with the product check."""

from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st

from ltlreact.logic.spot_adapter import gf_conjuncts, translate
from ltlreact.planner import Limits, feasible
from ltlreact.planner.methods.product import Product, needed_robots, nonempty
from ltlreact.ts import RobotTS

ATOMS = ("a", "b", "c")


def _grid(n: int, blocked: set[tuple[int, int]]) -> dict[tuple[int, int], list]:
    free = [(x, y) for x in range(n) for y in range(n) if (x, y) not in blocked]
    return {c: [((c[0] + dx, c[1] + dy), 1) for dx, dy in ((1, 0), (-1, 0), (0, 1), (0, -1))
                if (c[0] + dx, c[1] + dy) in free] for c in free}


@st.composite
def instances(draw: st.DrawFn) -> tuple[list[RobotTS], str]:
    n = draw(st.integers(2, 4))
    cells = [(x, y) for x in range(n) for y in range(n)]
    blocked = set(draw(st.lists(st.sampled_from(cells), max_size=n)))
    moves = _grid(n, blocked)
    if not moves:
        moves = _grid(n, set())
    free = sorted(moves)
    robots = []
    for i in range(draw(st.integers(1, 2))):
        labels = {c: draw(st.sets(st.sampled_from(ATOMS), max_size=1))
                  for c in draw(st.lists(st.sampled_from(free), max_size=3))}
        robots.append(RobotTS.build(f"r{i}", moves, start=draw(st.sampled_from(free)),
                                    stay_cost=0, labels=labels, propositions=ATOMS))
    conj = draw(st.lists(st.sets(st.sampled_from(ATOMS), min_size=1, max_size=2),
                         min_size=1, max_size=3))
    formula = " & ".join("G F (" + " | ".join(sorted(d)) + ")" for d in conj)
    return robots, formula


@settings(max_examples=40, deadline=None)
@given(instances())
def test_gf_shortcut_agrees_with_the_product(inst: tuple[list[RobotTS], str]) -> None:
    robots, formula = inst
    assert gf_conjuncts(formula) is not None
    buchi = translate(formula)
    product = nonempty(Product(needed_robots(robots, buchi.aps), buchi), limits=Limits(),
                       deadline=None)
    assert feasible(robots, formula) == product


def test_unreachable_proposition_is_infeasible() -> None:
    moves = {(0, 0): [((1, 0), 1)], (1, 0): [((0, 0), 1)], (3, 0): []}
    r = RobotTS.build("r", moves, start=(0, 0), stay_cost=0, labels={(3, 0): {"a"}, (1, 0): {"b"}})
    assert feasible([r], "GF b")
    assert not feasible([r], "GF a & GF b")
