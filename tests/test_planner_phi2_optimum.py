"""phi2 and FG(phi2): the keys method and the fg-entry route keep the optimum (issue 15).

MT*'s phi2 (each robot gathers, all at once, and uploads before gathering
again) on MT*'s 9x9 workspaces (read from ../shared/benchmarks/mtstar/ when
present) and on small random grids: the keys method's suffix cost equals the
exact engine's, for ``phi2`` and for the reduced spec ``FG(phi2)`` whether
or not the fg-entry route is taken; and every plan passes Spot's check.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ltlreact.errors import NoPlan
from ltlreact.planner import PlannerCache, fast, plan, rounds
from ltlreact.planner.methods.product import needed_robots, search
from ltlreact.planner.validate import validate
from ltlreact.ts import RobotTS

_SHARED = Path(__file__).resolve().parents[2] / "shared"
DATA = Path(os.environ.get("LTLREACT_MTSTAR_DIR", _SHARED / "benchmarks" / "mtstar"))
NO_FG = tuple(r for r in rounds.ROUTES if r != rounds.FG_ENTRY)


def phi2(gather: list[str], upload: list[str], together: str) -> str:
    parts = [f"G F {together}"] + [f"G({g} -> X(!{g} U {u}))"
                                   for g, u in zip(gather, upload, strict=True)]
    parts.append(f"G({together} -> ({' & '.join(gather)}))")
    return " & ".join(parts)


def mtstar_robots(name: str) -> list[RobotTS]:
    data = json.loads((DATA / f"{name}.json").read_text(encoding="utf-8"))
    w, h = data["size"]
    free = {(a, b) for a in range(w) for b in range(h)} - {tuple(c) for c in data["obstacles"]}
    moves = {c: [((c[0] + dx, c[1] + dy), 1) for dx, dy in ((1, 0), (-1, 0), (0, 1), (0, -1))
                 if (c[0] + dx, c[1] + dy) in free] for c in sorted(free)}
    out = []
    for r in data["robots"]:
        labels: dict[tuple[int, int], set[str]] = {}
        for prop, cells in r["propositions"].items():
            for c in cells:
                labels.setdefault(tuple(c), set()).add(prop)
        out.append(RobotTS.build(r["name"], moves, start=tuple(r["start"]), stay_cost=0,
                                 labels=labels, propositions=set(r["propositions"])))
    return out


def _keys_and_exact(robots: list[RobotTS], formula: str, routes=rounds.ROUTES):
    """Return the group, the keys plan and the exact plan (None where there is no plan)."""
    cache = PlannerCache()
    buchi = cache.translate(formula)
    group = list(needed_robots(robots, buchi.aps))
    try:
        k = fast.solve(group, buchi, cache=cache, methods=("keys",))
    except NoPlan:
        k = None
    try:
        e = search.solve(group, buchi, cache=PlannerCache(), routes=routes)
    except NoPlan:
        e = None
    return group, k, e


@pytest.mark.skipif(not (DATA / "ws9_r2.json").is_file(), reason="MT* data not present")
def test_mtstar_ws9_r2_phi2_and_its_reduced_spec() -> None:
    robots = mtstar_robots("ws9_r2")
    f = phi2(["p9", "p17"], ["p10", "p18"], "p2")
    for formula in (f, f"FG({f})"):
        group, k, e = _keys_and_exact(robots, formula)
        assert k is not None and e is not None
        assert k.cost_suffix == e.cost_suffix == 24, formula   # MT*'s paper: 24
        assert validate(k, group, formula).ok and validate(e, group, formula).ok
    assert k.stats["automaton"] == e.stats["automaton"] == rounds.FG_ENTRY
    p = plan(robots, f"FG({f})", cache=PlannerCache())
    assert p.cost_suffix == 24 and p.stats["automaton"] == rounds.FG_ENTRY


@pytest.mark.slow
@pytest.mark.skipif(not (DATA / "ws9_r2.json").is_file(), reason="MT* data not present")
def test_mtstar_ws9_r2_reduced_spec_without_the_route() -> None:
    robots = mtstar_robots("ws9_r2")
    f = f"FG({phi2(['p9', 'p17'], ['p10', 'p18'], 'p2')})"
    group, k, e = _keys_and_exact(robots, f, routes=NO_FG)
    assert e is not None and e.stats["automaton"] != rounds.FG_ENTRY
    assert e.cost_suffix == 24


# -- small random grids: keys (forced) against exact, on phi2 and FG(phi2) ----------------------
@st.composite
def grids(draw):
    n = draw(st.integers(2, 3))
    w, h = draw(st.sampled_from([(3, 2), (3, 3), (4, 2)]))
    cells = [(x, y) for x in range(w) for y in range(h)]
    moves = {c: [((c[0] + dx, c[1] + dy), 1) for dx, dy in ((1, 0), (-1, 0), (0, 1), (0, -1))
                 if (c[0] + dx, c[1] + dy) in cells] for c in cells}
    gather = draw(st.lists(st.sampled_from(cells), min_size=1, max_size=2, unique=True))
    upload = draw(st.lists(st.sampled_from([c for c in cells if c not in gather]),
                           min_size=1, max_size=2, unique=True))
    robots = []
    for i in range(n):
        labels: dict[tuple[int, int], set[str]] = {}
        for c in gather:
            labels.setdefault(c, set()).update({"t", f"g{i}"})
        for c in upload:
            labels.setdefault(c, set()).add(f"u{i}")
        robots.append(RobotTS.build(f"r{i}", moves, start=draw(st.sampled_from(cells)),
                                    stay_cost=0, labels=labels))
    f = phi2([f"g{i}" for i in range(n)], [f"u{i}" for i in range(n)], "t")
    return robots, draw(st.sampled_from([f, f"FG({f})"]))


@settings(max_examples=8, deadline=None, derandomize=True, database=None)
@given(grids())
def test_keys_equals_exact_on_phi2(case) -> None:
    robots, formula = case
    group, k, e = _keys_and_exact(robots, formula)
    assert (k is None) == (e is None), formula
    if k is None or e is None:
        return
    assert k.cost_suffix == e.cost_suffix, (formula, k.stats.get("automaton"))
    assert validate(k, group, formula).ok
    if formula.startswith("FG("):
        entry = rounds.unlabelled_entry(group, PlannerCache().translate(formula).aps)
        assert (k.stats["automaton"] == rounds.FG_ENTRY) <= entry


def test_a_robot_may_stay_on_its_unlabelled_start_forever() -> None:
    # edges on which a robot leaves its unlabelled start lie on no cycle, but staying there
    # does (the slow optimality run found keys answering NoPlan here)
    from ltlreact.planner.methods.keys import solve_keys

    cache = PlannerCache()
    line = {(x, 0): [((x + d, 0), 1) for d in (-1, 1) if 0 <= x + d < 3] for x in range(3)}
    pair = {(0, 0): [((1, 0), 1)], (1, 0): [((0, 0), 1)]}
    r1 = RobotTS.build("r1", pair, start=(1, 0), stay_cost=0, labels={(0, 0): {"a"}})
    r2 = RobotTS.build("r2", line, start=(1, 0), stay_cost=0,
                       labels={(0, 0): {"b"}, (2, 0): {"c"}})
    for robots, formula, cost in (([r1], "FG(!a)", 0), ([r1, r2], "FG(!a) & GF b & GF c", 4)):
        buchi = cache.translate(formula)
        for compiled in (True, False):
            sol = solve_keys(robots, buchi, compiled=compiled)
            suffix_cost = sum(sum(1 for a, b in zip(s, s[1:] + s[:1], strict=True) if a != b)
                              for s in sol.suffix)
            assert suffix_cost == cost, (formula, compiled)
            assert sol.suffix[0] == ((1, 0),) * len(sol.suffix[0])   # r1 stays on its start
        p = plan(robots, formula, cache=cache)
        assert p.cost_suffix == cost
