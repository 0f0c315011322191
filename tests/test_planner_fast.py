"""The fast engine's gf-cover method against the exact engine on random small instances."""

from __future__ import annotations

import random

import pytest

from ltlreact.errors import PlannerLimit
from ltlreact.planner import exact, fast
from ltlreact.planner.cache import PlannerCache
from ltlreact.planner.validate import validate
from ltlreact.ts import RobotTS

CACHE = PlannerCache()


def _grid(w: int, h: int, obs: set[tuple[int, int]]) -> dict:
    cells = {(x, y) for x in range(w) for y in range(h)} - obs
    return {c: [((c[0] + dx, c[1] + dy), 1) for dx, dy in ((1, 0), (-1, 0), (0, 1), (0, -1))
                if (c[0] + dx, c[1] + dy) in cells] for c in sorted(cells)}


def _instance(seed: int) -> tuple[list[RobotTS], str] | None:
    rng = random.Random(seed)
    w, h = rng.randint(2, 5), rng.randint(2, 5)
    mv = _grid(w, h, {(rng.randrange(w), rng.randrange(h)) for _ in range(rng.randint(0, 3))})
    cells = list(mv)
    if len(cells) < 2:
        return None
    stay = rng.choice([0, 1])
    aps = ["a", "b", "c", "d"][:rng.randint(1, 4)]
    robots = []
    for i in range(rng.randint(1, 3)):
        labels: dict = {}
        for p in aps:
            if rng.random() < 0.8:
                for _ in range(rng.randint(1, 2)):
                    labels.setdefault(rng.choice(cells), set()).add(p)
        robots.append(RobotTS.build(f"r{i}", mv, start=rng.choice(cells), stay_cost=stay,
                                    labels=labels, propositions=aps))
    f = " & ".join(f"GF {p}" if rng.random() < 0.7 else f"GF ({p} | {rng.choice(aps)})"
                   for p in aps)
    return robots, f


@pytest.mark.parametrize("seed", [*range(12), *(pytest.param(s, marks=pytest.mark.slow)
                                               for s in range(12, 60))])
def test_gf_cover_matches_exact(seed: int) -> None:
    got = _instance(seed)
    if got is None:
        pytest.skip("degenerate grid")
    robots, f = got
    b = CACHE.translate(f)
    try:
        e = exact.solve(robots, b)
    except PlannerLimit:
        pytest.skip("exact hit its limit")
    except Exception as exc:  # noqa: BLE001 - both engines must fail alike
        with pytest.raises(type(exc)):
            fast.solve(robots, b, methods=("gf-cover",))
        return
    g = fast.solve(robots, b, methods=("gf-cover",))
    assert g.stats["method"] == "gf-cover"
    assert g.cost_suffix == e.cost_suffix
    # exact's prefix is the product-level optimum, which can exceed the lasso optimum
    assert g.cost_prefix <= e.cost_prefix
    if g.optimal:
        assert g.cost_prefix <= e.cost_prefix
    assert validate(g, robots, f).ok
