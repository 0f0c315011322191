"""gf-cover's plain-Python route (no numpy) against its numpy route: the same plans.

:func:`~ltlreact.planner.methods.gf_cover.plain.solve_small` mirrors the
kernels' loops over lists; on every instance it takes it must return
exactly :func:`~ltlreact.planner.methods.gf_cover.solver.solve_gf`'s lasso
(same walks, entries and tie-breaks), and it must decline (None) the cases
it does not cover, so the numpy route plans them and raises its errors.
"""

from __future__ import annotations

import random
import sys

import pytest
from grid_helpers import connected_grid, grid_moves

from ltlreact.planner.cache import PlannerCache
from ltlreact.planner.methods.gf_cover import plain, solver
from ltlreact.ts import RobotTS

PROPS = ("a", "b", "c", "d", "e")


def _robots(seed: int, n: int, stay: int = 0, cost: int = 1,
            ) -> tuple[list[RobotTS], list[frozenset[str]]]:
    """Return ``n`` robots on one random connected grid, with random labels, and conjuncts."""
    rng = random.Random(seed)
    w, h = rng.randint(3, 9), rng.randint(2, 8)
    cells = connected_grid(rng, w, h, 5)
    moves = grid_moves(cells, cost)
    k = rng.randint(1, 5)
    props = PROPS[:k]
    robots = []
    for i in range(n):
        labels: dict[tuple[int, int], set[str]] = {}
        for p in props:   # each proposition on 0-3 cells, several per cell sometimes
            for c in rng.sample(cells, k=min(len(cells), rng.randint(0 if i else 1, 3))):
                labels.setdefault(c, set()).add(p)
        robots.append(RobotTS.build(f"r{i}", moves, start=rng.choice(cells), stay_cost=stay,
                                    labels=labels, propositions=set(props)))
    # conjuncts: single propositions, and now and then a disjunction of two
    conj = [frozenset({p}) if rng.random() < 0.7 else frozenset({p, rng.choice(props)})
            for p in props]
    return robots, conj


@pytest.mark.parametrize("seed", range(80))
def test_plain_route_plans_what_the_numpy_route_plans(seed: int) -> None:
    robots, conj = _robots(seed, 2 + seed % 2)
    got = plain.solve_small(robots, conj, PlannerCache())
    served = {j for r in robots for lab in r.labels.values()
              for j, d in enumerate(conj) if lab & d}
    if len(served) < len(conj):
        assert got is None   # the numpy route raises NoPlan with its message
        return
    assert got is not None
    assert got == solver.solve_gf(robots, conj, PlannerCache())


def test_plain_route_takes_mtstar_like_instances() -> None:
    """Two and three robots on a 9x9 map with MT*'s phi5 shape: the plain route plans them."""
    moves = {(x, y): [((x + dx, y + dy), 1) for dx, dy in ((1, 0), (-1, 0), (0, 1), (0, -1))
                      if 0 <= x + dx < 9 and 0 <= y + dy < 9] for x in range(9) for y in range(9)}
    labels = {(2, 2): {"p3"}, (6, 2): {"p4"}, (2, 6): {"p5"}, (6, 6): {"p6"}}
    conj = [frozenset({p}) for p in ("p3", "p4", "p5", "p6")]
    for starts in (((0, 0), (8, 8)), ((0, 0), (8, 0), (4, 8))):
        robots = [RobotTS.build(f"r{i}", moves, start=s, stay_cost=0, labels=labels)
                  for i, s in enumerate(starts)]
        got = plain.solve_small(robots, conj, PlannerCache())
        assert got is not None and got.prefix_optimal and got.case == "stay-free"
        assert got == solver.solve_gf(robots, conj, PlannerCache())


@pytest.mark.parametrize("case", ["one robot", "paid stays", "directed", "costs", "large"])
def test_plain_route_declines_what_it_does_not_cover(case: str,
                                                     monkeypatch: pytest.MonkeyPatch) -> None:
    robots, conj = _robots(3, 2)
    if case == "one robot":
        robots = robots[:1]
    elif case == "paid stays":
        robots, conj = _robots(3, 2, stay=1)
    elif case == "directed":
        line = {0: [(1, 1)], 1: [(2, 1)], 2: [(0, 1)]}
        robots = [RobotTS.build(f"r{i}", line, start=0, stay_cost=0, labels={2: {"a"}})
                  for i in range(2)]
        conj = [frozenset({"a"})]
    elif case == "costs":
        line = {0: [(1, 1)], 1: [(0, 1), (2, 2)], 2: [(1, 2)]}
        robots = [RobotTS.build(f"r{i}", line, start=0, stay_cost=0, labels={2: {"a"}})
                  for i in range(2)]
        conj = [frozenset({"a"})]
    else:
        monkeypatch.setattr(plain, "PLAIN_MAX_WORK", 10)
        monkeypatch.setattr(plain, "PLAIN_MAX_WORK_LOADED", 10)
    assert plain.solve_small(robots, conj, PlannerCache()) is None


def test_plain_route_takes_less_once_the_compiled_kernels_are_loaded(
        monkeypatch: pytest.MonkeyPatch) -> None:
    robots, conj = _robots(3, 2)
    monkeypatch.setattr(plain, "PLAIN_MAX_WORK_LOADED", 10)
    monkeypatch.delitem(sys.modules, plain._KERNELS, raising=False)
    assert plain.solve_small(robots, conj, PlannerCache()) is not None
    monkeypatch.setitem(sys.modules, plain._KERNELS, sys)
    assert plain.solve_small(robots, conj, PlannerCache()) is None
