"""The ``keys`` method's compiled searches against its plain-Python reference.

``solve_keys`` explores the abstract product and picks the cheapest cycle in
compiled kernels (the C extension, or numba: ``kernel=``; the C kernel's own
checks are in test_keys_ckernel.py); ``compiled=False`` runs the plain-Python
reference of both
(the search as it was before the kernels, which the exact-engine comparison
in test_planner_fast_keys.py covers). The two must agree on everything: the
abstract graph's size and the lasso itself (same nodes in the same order,
same tie-breaks), or both raise the same error. The instances are larger
than the exact engine could check quickly, with up to 3 robots and several
propositions, so that travellers, timed holds and many-letter products occur.
"""

from __future__ import annotations

import dataclasses
import sys
import time

import pytest
from grid_helpers import box_moves
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from ltlreact.errors import NoPlan, PlannerLimit
from ltlreact.planner.cache import PlannerCache
from ltlreact.planner.methods.keys import native, solve_keys
from ltlreact.testing import ltl_formulas
from ltlreact.ts import RobotTS

CACHE = PlannerCache()
PROPS = ("a", "b", "c", "d")

FORMULAS = st.one_of(
    ltl_formulas(PROPS, max_leaves=6),
    st.builds(lambda p, q, f: f"G F {p} & G({p} -> X(!{p} U {q})) & ({f})",
              st.sampled_from(PROPS), st.sampled_from(PROPS), ltl_formulas(PROPS, max_leaves=3)),
    st.builds(lambda f: f"FG({f})", ltl_formulas(PROPS, max_leaves=6)),
)


@st.composite
def instances(draw: st.DrawFn) -> tuple[list[RobotTS], str]:
    n = draw(st.integers(1, 3))
    side = {1: 8, 2: 6, 3: 5}[n]
    w, h = draw(st.integers(2, side)), draw(st.integers(2, side))
    cells = [(x, y) for x in range(w) for y in range(h)]
    blocked = frozenset(draw(st.sets(st.sampled_from(cells), max_size=len(cells) // 4)))
    free = sorted(set(cells) - blocked)
    robots = []
    for i in range(n):
        labels: dict[tuple[int, int], set[str]] = {}
        for p in draw(st.sets(st.sampled_from(PROPS), min_size=1)):
            for c in draw(st.sets(st.sampled_from(free), min_size=1, max_size=2)):
                labels.setdefault(c, set()).add(p)
        robots.append(RobotTS.build(
            f"r{i + 1}", box_moves(w, h, blocked, draw(st.sampled_from((1, 1, 3)))),
            start=draw(st.sampled_from(free)), stay_cost=0, labels=labels))
    return robots, draw(FORMULAS)


def _run(robots: list[RobotTS], formula: str, compiled: bool, kernel: str | None = None,
         ) -> object:
    buchi = CACHE.translate(formula)
    group = [r for r in robots if r.propositions & buchi.aps]
    try:
        sol = solve_keys(group, buchi, max_states=20_000, compiled=compiled, kernel=kernel,
                         prefix_independent=formula.startswith("FG("))
    except (NoPlan, PlannerLimit) as exc:
        return type(exc)
    # the search that ran is named; the rest must be the same
    assert sol.search == ("python" if not compiled else kernel), sol.search
    return dataclasses.replace(sol, search="")


KERNELS = [pytest.param("numba"),
           pytest.param("c", marks=pytest.mark.skipif(native.CKEYS is None,
                                                      reason="the _ckeys extension is not built"))]


@settings(deadline=None, max_examples=300,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(instances())
def test_compiled_search_equals_reference(inst: tuple[list[RobotTS], str]) -> None:
    robots, formula = inst
    if not any(r.propositions & CACHE.translate(formula).aps for r in robots):
        return
    ref = _run(robots, formula, compiled=False)
    got = _run(robots, formula, compiled=True, kernel="numba")
    event("no plan" if ref is NoPlan else "limit" if ref is PlannerLimit else "plan")
    assert got == ref


def _line(n: int) -> dict[int, list[tuple[int, int]]]:
    return {x: [(x + d, 1) for d in (-1, 1) if 0 <= x + d < n] for x in range(n)}


@pytest.mark.parametrize("kernel", KERNELS)
def test_compiled_search_stops_at_max_states(kernel: str) -> None:
    r = RobotTS.build("r", _line(30), start=0, stay_cost=0, labels={0: {"a"}, 29: {"b"}})
    buchi = CACHE.translate("G F a & G F b")
    assert solve_keys([r], buchi, kernel=kernel).suffix   # the plan exists
    with pytest.raises(PlannerLimit, match="more than 2 states"):
        solve_keys([r], buchi, max_states=2, kernel=kernel)


@pytest.mark.parametrize("kernel", KERNELS)
def test_compiled_search_stops_at_the_deadline(kernel: str) -> None:
    r = RobotTS.build("r", _line(30), start=0, stay_cost=0, labels={0: {"a"}, 29: {"b"}})
    with pytest.raises(PlannerLimit, match="time limit"):
        solve_keys([r], CACHE.translate("G F a & G F b"), deadline=time.monotonic() - 1,
                   kernel=kernel)


@pytest.mark.parametrize("kernel", KERNELS)
def test_compiled_search_reports_no_plan(kernel: str) -> None:
    r = RobotTS.build("r", _line(3), start=0, stay_cost=0, labels={2: {"a"}})
    with pytest.raises(NoPlan):
        solve_keys([r], CACHE.translate("G F a & G !a"), kernel=kernel)


def _mtstar_like_phi2(robots: int) -> tuple[list[RobotTS], str]:
    """Return MT*-shaped phi2 robots on a 9x9 map of our own (4 gather, 2 upload cells)."""
    blocked = frozenset({(3, 3), (5, 5), (6, 6), (1, 7), (7, 1), (2, 2)})
    moves = box_moves(9, 9, blocked, 1)
    gather, upload = ((2, 4), (4, 2), (4, 6), (6, 4)), ((0, 0), (8, 8))
    out = []
    for i, start in enumerate(((0, 1), (8, 7), (8, 1))[:robots]):
        labels: dict[tuple[int, int], set[str]] = {}
        for c in gather:
            labels.setdefault(c, set()).update({"p2", f"g{i}"})
        for c in upload:
            labels.setdefault(c, set()).add(f"u{i}")
        out.append(RobotTS.build(f"r{i + 1}", moves, start=start, stay_cost=0, labels=labels))
    parts = ["G F p2", *(f"G(g{i} -> X(!g{i} U u{i}))" for i in range(robots)),
             f"G(p2 -> ({' & '.join(f'g{i}' for i in range(robots))}))"]
    return out, "FG(" + " & ".join(parts) + ")"


@pytest.mark.parametrize("robots", [2, 3])
def test_plain_search_serves_mtstar_sizes_with_the_compiled_lasso(
        robots: int, monkeypatch: pytest.MonkeyPatch) -> None:
    """MT*'s phi2 sizes (7 key cells a robot, 8 automaton states) take the plain search now."""
    from ltlreact.planner import plan
    from ltlreact.planner.methods import keys

    rs, formula = _mtstar_like_phi2(robots)
    monkeypatch.delitem(sys.modules, "ltlreact.planner.methods.keys._kernels", raising=False)
    monkeypatch.setattr(keys, "USE_C", False)   # the routes of an install without the C kernel
    aps = frozenset().union(*(r.propositions for r in rs))
    assert not keys.use_compiled(rs, aps, 8)   # 7^3 x 8 = 2,744 pairs at most
    plain = plan(rs, formula, cache=PlannerCache())
    monkeypatch.setattr(keys, "REFERENCE_MAX", -1)
    compiled = plan(rs, formula, cache=PlannerCache())
    runs = [plain, compiled]
    if native.CKEYS is not None:
        monkeypatch.setattr(keys, "USE_C", True)
        runs.append(plan(rs, formula, cache=PlannerCache()))
    assert [p.stats["search"] for p in runs] == ["python", "numba", "c"][:len(runs)]
    for p in runs:
        assert p.stats["method"] == "keys"
        assert p.stats["abstract_states"] == plain.stats["abstract_states"]
        assert (p.prefix, p.suffix, p.cost_prefix, p.cost_suffix, p.optimal) == (
            plain.prefix, plain.suffix, plain.cost_prefix, plain.cost_suffix, plain.optimal)
