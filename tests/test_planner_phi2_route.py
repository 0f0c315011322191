"""The ``fg-entry`` route: ``FG(phi)`` planned on the automaton of ``G(phi)`` (issue 15).

The route is sound only when every robot starts unlabelled and reaches every
cell over unlabelled cells (docs/planning.md, "Planning FG(phi) on phi's
automaton"). These tests check that it is taken exactly then, that its
plans match the brute-force lasso reference (:mod:`lasso_reference`, Spot
only) and the other routes, and that a formula whose ``FG(phi)`` and ``phi``
optima differ does not take it (a mutation that skips the check is caught).
"""

from __future__ import annotations

import lasso_reference as ref
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ltlreact.errors import NoPlan
from ltlreact.planner import PlannerCache, plan, rounds
from ltlreact.planner.methods.product import search
from ltlreact.ts import RobotTS

APS = ("a", "b", "c")
NO_FG = tuple(r for r in rounds.ROUTES if r != rounds.FG_ENTRY)


def grid(w: int, h: int) -> dict[tuple[int, int], list[tuple[tuple[int, int], int]]]:
    cells = {(x, y) for x in range(w) for y in range(h)}
    return {c: [((c[0] + dx, c[1] + dy), 1) for dx, dy in ((1, 0), (-1, 0), (0, 1), (0, -1))
                if (c[0] + dx, c[1] + dy) in cells] for c in sorted(cells)}


def robots(spec):
    """Return (RobotTS list, reference robots) from (w, h, start, stay, labels) per robot."""
    tss, refs = [], []
    for i, (w, h, start, stay, labels) in enumerate(spec):
        moves = grid(w, h)
        tss.append(RobotTS.build(f"r{i + 1}", moves, start=start, stay_cost=stay, labels=labels))
        refs.append(ref.Robot(start, stay, moves, {c: frozenset(v) for c, v in labels.items()}))
    return tss, refs


def test_fg_inner_reads_the_reduced_spec_shape() -> None:
    c = PlannerCache()
    assert rounds.fg_inner("FG(a & X b) & FG(c)", c) == "(a & Xb) & (c)"
    assert rounds.fg_inner("FG(G(a -> X(!a U b)) & GF c)", c) is not None
    # not the shape: another conjunct, a disjunction, GF, a lone F
    for f in ("FG a & F b", "FG a | FG b", "GF a", "F a", "true", "FG a & GF b"):
        assert rounds.fg_inner(f, c) is None, f
    # a quoted name with the separator and parentheses inside stays one atom
    assert rounds.fg_inner('FG("x & (y" & b)', c) == '("x & (y" & b)'


def test_unlabelled_entry_is_about_cells_before_the_target() -> None:
    # a corridor 0 - 1 - 2: cell 1 labelled a cuts cell 2 off
    line = {(x, 0): [((x + d, 0), 1) for d in (-1, 1) if 0 <= x + d < 3] for x in range(3)}
    cut = RobotTS.build("r", line, start=(0, 0), stay_cost=0, labels={(1, 0): {"a"}})
    end = RobotTS.build("r", line, start=(0, 0), stay_cost=0, labels={(2, 0): {"a"}})
    on = RobotTS.build("r", line, start=(0, 0), stay_cost=0, labels={(0, 0): {"a"}})
    aps = frozenset({"a"})
    assert not rounds.unlabelled_entry([cut], aps)
    assert rounds.unlabelled_entry([end], aps)      # the labelled cell is only a target
    assert not rounds.unlabelled_entry([on], aps)   # a labelled start is read first
    assert rounds.unlabelled_entry([cut], frozenset({"b"}))   # labels outside the formula


def _corridor():
    # r1 on 0 - 1 - 2 from 0, a at 1, b at 2: G(!a) & GF b from the start has no lasso
    # (the walk to b reads a), FG(G !a & GF b) has one: walk over a, stay on b
    spec = [(3, 1, (0, 0), 0, {(1, 0): {"a"}, (2, 0): {"b"}})]
    return robots(spec), "FG(G !a & GF b)"


def test_a_formula_whose_optima_differ_does_not_take_the_route() -> None:
    (tss, refs), f = _corridor()
    best = ref.optimum(refs, f, 4)
    assert best is not None and (best.suffix, best.prefix) == (0, 2)
    with pytest.raises(NoPlan):   # phi itself, from the start
        plan(tss, "G !a & GF b", engine="exact")
    for engine in ("exact", "fast"):
        p = plan(tss, f, engine=engine, cache=PlannerCache())
        assert p.stats.get("automaton") != rounds.FG_ENTRY, engine
        assert (p.cost_suffix, p.cost_prefix) == (0, 2), engine


def test_mutation_skipping_the_entry_check_is_caught(monkeypatch: pytest.MonkeyPatch) -> None:
    (tss, _), f = _corridor()
    monkeypatch.setattr(rounds, "SKIP_ENTRY_CHECK", True)
    with pytest.raises(NoPlan):
        plan(tss, f, engine="exact", cache=PlannerCache())


def test_the_route_is_taken_on_open_maps() -> None:
    spec = [(3, 3, (0, 0), 0, {(1, 0): {"a"}, (2, 2): {"b"}})]
    (tss, refs) = robots(spec)
    f = "FG(G(a -> X(!a U b)) & GF a)"
    best = ref.optimum(refs, f, 6)
    assert best is not None
    for engine in ("exact", "fast"):
        p = plan(tss, f, engine=engine, cache=PlannerCache())
        assert p.stats.get("automaton") == rounds.FG_ENTRY, engine
        assert (p.cost_suffix, p.cost_prefix) == (best.suffix, best.prefix), engine


# -- random instances: the route against the reference and the other routes -----------------
@st.composite
def suffix_closed(draw) -> str:
    """Return a conjunction of MT*-phi2-like parts (G(x -> X(!x U y)), GF x, G(x -> y))."""
    parts = []
    for _ in range(draw(st.integers(1, 3))):
        x, y = draw(st.permutations(APS))[:2]
        kind = draw(st.sampled_from(["upload", "gf", "implies", "never", "f"]))
        parts.append({"upload": f"G({x} -> X(!{x} U {y}))", "gf": f"GF {x}",
                      "implies": f"G({x} -> {y})", "never": f"G !{x}", "f": f"F {x}"}[kind])
    return " & ".join(parts)


@st.composite
def cases(draw):
    n = draw(st.integers(1, 2))
    spec = []
    for _ in range(n):
        w, h = draw(st.sampled_from([(2, 1), (3, 1), (2, 2), (3, 2)]))
        cells = [(x, y) for x in range(w) for y in range(h)]
        labels: dict[tuple[int, int], set[str]] = {}
        for a in draw(st.lists(st.sampled_from(APS), min_size=1, max_size=3, unique=True)):
            labels.setdefault(draw(st.sampled_from(cells)), set()).add(a)
        spec.append((w, h, draw(st.sampled_from(cells)), draw(st.sampled_from([0, 1])), labels))
    return spec, f"FG({draw(suffix_closed())})"


def _outcome(tss, f: str, engine: str, routes=None):
    try:
        if routes is None:
            p = plan(tss, f, engine=engine, cache=PlannerCache())
        else:
            cache = PlannerCache()
            buchi = cache.translate(f)
            group = [r for r in tss if r.propositions & buchi.aps]
            if not group:
                return None
            p = search.solve(group, buchi, cache=cache, routes=routes)
    except NoPlan:
        return "no plan"
    return p


@settings(max_examples=10, deadline=None, derandomize=True, database=None)
@given(cases())
def test_route_matches_the_reference_and_the_other_routes(case) -> None:
    _check(*case, max_cycle=5)


@pytest.mark.slow
@settings(max_examples=80, deadline=None, derandomize=True, database=None)
@given(cases())
def test_route_matches_the_reference_and_the_other_routes_broad(case) -> None:
    _check(*case, max_cycle=6)


def _check(spec, f: str, max_cycle: int) -> None:
    tss, refs = robots(spec)
    aps = set(ref.relevant_aps(f))
    busy = [i for i, r in enumerate(tss) if r.propositions & aps]
    if not busy:
        return
    tss = [tss[i] for i in busy]
    refs = [refs[i] for i in busy]
    best = ref.optimum(refs, f, max_cycle)
    cache = PlannerCache()
    buchi = cache.translate(f)
    chosen = rounds.choose_automata(tss, buchi, cache)
    entry = rounds.unlabelled_entry(tss, buchi.aps)
    if chosen.route == rounds.FG_ENTRY:
        assert entry
    for engine in ("exact", "fast"):
        got = _outcome(tss, f, engine)
        if best is None:
            # no lasso with a short cycle: nothing to compare
            continue
        assert got != "no plan", engine
        assert got is not None
        ok, cpre, csuf = ref.check_lasso(refs, f, [tuple(got.path_of(r.name)[0][k] for r in tss)
                                                   for k in range(got.prefix_length)],
                                         [tuple(got.path_of(r.name)[1][k] for r in tss)
                                          for k in range(got.suffix_length)])
        assert ok and (cpre, csuf) == (got.cost_prefix, got.cost_suffix), engine
        # the reference looks at cycles of at most max_cycle joint states only
        assert got.cost_suffix <= best.suffix, (engine, got.stats.get("automaton"))
        if got.suffix_length <= max_cycle:
            assert got.cost_suffix == best.suffix, (engine, got.stats.get("automaton"))
            if engine == "exact" and got.optimal:
                assert got.cost_prefix == best.prefix
    other = _outcome(tss, f, "exact", routes=NO_FG)
    mine = _outcome(tss, f, "exact", routes=rounds.ROUTES)
    if best is not None and not isinstance(other, str) and not isinstance(mine, str) \
            and other is not None and mine is not None and other.optimal and mine.optimal:
        assert (mine.cost_suffix, mine.cost_prefix) == (other.cost_suffix, other.cost_prefix)


@settings(max_examples=100, deadline=None, derandomize=True, database=None)
@given(st.booleans(), st.dictionaries(st.integers(0, 5), st.sets(st.sampled_from(APS), max_size=2),
                                      max_size=6), st.sets(st.sampled_from(APS)))
def test_robot_letters_is_every_reachable_label(moving, labels, aps) -> None:
    line = {x: ([(x + d, 1) for d in (-1, 1) if 0 <= x + d < 6] if moving else [])
            for x in range(6)}
    r = RobotTS.build("r", line, start=0, stay_cost=0, labels=labels)
    want = frozenset(r.label(x) & frozenset(aps) for x in rounds.reachable_nodes(r))
    assert rounds.robot_letters([r], frozenset(aps)) == [want]
