"""gf-cover's split by private conjuncts against the brute-force lasso optimum.

A conjunct only one robot can serve (a UAV's own charger) is in that robot's
set in every cover, so gf-cover past ``REDUCE_PAID_FROM`` / ``REDUCE_FREE_FROM``
conjuncts covers only the shared conjuncts (solver._reduce). Here the
thresholds are lowered to 1 so small instances take that route, and the
plans are checked against the brute force of tests/test_planner_gf_prefix.py
(no planner code) and against the unreduced route.
"""

from __future__ import annotations

import random

import pytest
from test_planner_gf_prefix import _connected, _cycle, _d0, _grid

import ltlreact.planner.methods.gf_cover as gfc
from ltlreact.planner import fast
from ltlreact.planner.cache import PlannerCache
from ltlreact.planner.methods.gf_cover import solver
from ltlreact.planner.validate import validate
from ltlreact.ts import RobotTS

CACHE = PlannerCache()


def _instance(seed: int, paid: bool) -> tuple[list[RobotTS], list[frozenset[str]]] | None:
    rng = random.Random(f"private:{seed}")
    n = rng.choice([2, 2, 3])
    side = {2: (2, 4), 3: (2, 3)}[n]
    w, h = rng.randint(*side), rng.randint(*side)
    mv = _grid(w, h, {(rng.randrange(w), rng.randrange(h)) for _ in range(rng.randint(0, 2))},
               diag=rng.random() < 0.3)
    if len(mv) < 3 or not _connected(mv):
        return None
    cells = list(mv)
    shared = [f"p{j}" for j in range(rng.randint(0, 3))]
    labels: dict = {}
    for p in shared:
        for _ in range(rng.randint(1, 2)):
            labels.setdefault(rng.choice(cells), set()).add(p)
    robots = []
    own: list[str] = []
    for i in range(n):
        lab = {c: set(v) for c, v in labels.items()}
        if rng.random() < 0.8:  # a private charger
            own.append(f"g{i}")
            lab.setdefault(rng.choice(cells), set()).add(f"g{i}")
        robots.append(RobotTS.build(f"r{i}", mv, start=rng.choice(cells),
                                    stay_cost=1 if paid else 0, labels=lab,
                                    propositions=shared + [f"g{j}" for j in range(n)]))
    if not own or not shared:
        return None
    return robots, [frozenset({p}) for p in shared + own]


#: The brute force's work, about (joint states)^2 x 2^conjuncts x robots: seed 116
#: (729 joint states, 6 conjuncts: 1.0e8) ran past 15 minutes; 85 (5.1e7) finishes.
BRUTE_FORCE_MAX = 60_000_000


@pytest.mark.parametrize("paid", [True, False], ids=["paid", "free"])
@pytest.mark.parametrize("seed", [*range(20), *(pytest.param(s, marks=pytest.mark.slow)
                                               for s in range(20, 120))])
def test_reduced_split_is_the_lasso_optimum(seed: int, paid: bool,
                                            monkeypatch: pytest.MonkeyPatch) -> None:
    got = _instance(seed, paid)
    if got is None:
        pytest.skip("degenerate instance")
    robots, conj = got
    formula = " & ".join("GF(" + " | ".join(sorted(d)) + ")" for d in conj)
    buchi = CACHE.translate(formula)
    plain = fast.solve(robots, buchi, methods=("gf-cover",), cache=PlannerCache())
    monkeypatch.setattr(solver, "REDUCE_PAID_FROM", 1)
    monkeypatch.setattr(solver, "REDUCE_FREE_FROM", 1)
    monkeypatch.setattr(gfc, "USE_PLAIN", False)   # the plain route never splits
    p = fast.solve(robots, buchi, methods=("gf-cover",), cache=PlannerCache())
    assert validate(p, robots, formula).ok
    assert (p.cost_suffix, p.cost_prefix) == (plain.cost_suffix, plain.cost_prefix)
    assert p.optimal == plain.optimal
    d0 = _d0(robots)
    if len(d0) ** 2 * 2 ** len(conj) * len(robots) > BRUTE_FORCE_MAX:
        pytest.skip("equal to the unsplit plan; too large for the brute force")
    for v in d0:
        assert _cycle(robots, v, conj, p.cost_suffix - 1) >= p.cost_suffix
    if p.optimal:
        for v, d in d0.items():
            if d < p.cost_prefix:
                assert _cycle(robots, v, conj, p.cost_suffix) > p.cost_suffix, (v, d)
