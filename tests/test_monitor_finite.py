"""Finite traces: an unsatisfiable Phi is violated, on every route.

Phi is pure liveness (``G(psi -> F(phi W !psi)) == FG psi -> FG phi``), so a
finite prefix extends to a word satisfying Phi iff Phi is satisfiable at all:
``violated`` iff Phi is unsatisfiable, ``satisfied`` iff valid, else
``inconclusive`` (monitors/finite.py). Also: the own tableau
(monitors/tableau.py) against Spot, and the reduction against Spot on the
whole Phi.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import spot
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from monitors import finite, tableau
from monitors.check import check
from monitors.cli import main
from monitors.errors import RouteDisagreement
from monitors.lasso import holds
from monitors.ltl import Formula, ap, conj, parse, to_spot
from monitors.spec import Query, Spec
from monitors.trace import parse_trace
from monitors.tracefile import trace_lines, write_trace

ROUTES = ("both", "own", "spot")


def spec_with(*queries: tuple[str, str]) -> Spec:
    qs = ", ".join(f'{{name: q{i}, when: "{w}", then: "{t}"}}'
                   for i, (w, t) in enumerate(queries, 1))
    return Spec.from_text(f"""
workspace: {{grid: {{size: [3, 1]}}}}
robots: {{r1: {{start: [0, 0]}}}}
propositions: {{a: {{cells: [[2, 0]], robots: [r1]}}, c: {{cells: [[1, 0]], robots: [r1]}}}}
sensors: {{b: true, d: false}}
queries: [{qs}]
""")


def finite_lines(spec: Spec, steps: int = 3) -> list[str]:
    cells = [(0, 0), (1, 0), (2, 0)][:steps]
    return trace_lines(spec, [{"b": True, "d": False}] * len(cells), [{}] * len(cells),
                       [{"r1": c} for c in cells], None)


def run(spec: Spec, route: str = "both"):
    return check(spec, parse_trace(finite_lines(spec), spec), route=route)


@pytest.mark.parametrize("route", ROUTES)
def test_unsatisfiable_phi_of_satisfiable_queries_is_violated(route: str) -> None:
    # each query alone is satisfiable (so inconclusive), their conjunction GF a & FG !a is not
    spec = spec_with(("true", "F a"), ("true", "G !a"))
    rep = run(spec, route)
    assert [q.verdict for q in rep.queries] == ["inconclusive", "inconclusive"]
    assert rep.verdict == "violated" and rep.exit_code == 1
    assert rep.routes == {"both": ("spot", "own"), "own": ("own",), "spot": ("spot",)}[route]
    assert rep.explanation is not None and "q1, q2" in rep.explanation
    assert "no continuation of the trace can satisfy Phi" in rep.explanation


@pytest.mark.parametrize("route", ROUTES)
def test_unsatisfiable_phi_through_a_sensor_in_phi(route: str) -> None:
    # q1 needs FG b, q2 then forbids FG b: the queries share b, decided as one formula
    spec = spec_with(("true", "G b"), ("b", "false"))
    rep = run(spec, route)
    assert [q.verdict for q in rep.queries] == ["inconclusive", "inconclusive"]
    assert rep.verdict == "violated" and "conjunction of queries q1, q2" in rep.explanation


@pytest.mark.parametrize("route", ROUTES)
def test_unsatisfiable_query_is_violated_with_reason(route: str) -> None:
    rep = run(spec_with(("b | !b", "F a & G !a"), ("b", "F c")), route)
    q1, q2 = rep.queries
    assert q1.verdict == "violated" and "always true" in (q1.explanation or "")
    assert q2.verdict == "inconclusive" and rep.verdict == "violated"


@pytest.mark.parametrize("route", ROUTES)
@pytest.mark.parametrize("queries", [
    (("true", "F a"), ("b", "G !a")),  # b can be false infinitely often
    (("true", "F a"), ("true", "F c")),  # a and c visited in turn
    (("b", "F a"), ("!b", "G !a")),  # neither psi is valid
])
def test_satisfiable_phi_stays_inconclusive(route: str, queries) -> None:
    rep = run(spec_with(*queries), route)
    assert rep.verdict == "inconclusive" and rep.exit_code == 3 and rep.explanation is None


@pytest.mark.parametrize("route", ROUTES)
def test_valid_phi_is_satisfied(route: str) -> None:
    rep = run(spec_with(("b & !b", "F a"), ("d", "a | !a")), route)
    assert [q.verdict for q in rep.queries] == ["satisfied", "satisfied"]
    assert rep.verdict == "satisfied" and rep.exit_code == 0


def test_cli_exit_code_and_json_of_the_violation(tmp_path: Path,
                                                 capsys: pytest.CaptureFixture[str]) -> None:
    text = """workspace: {grid: {size: [3, 1]}}
robots: {r1: {start: [0, 0]}}
propositions: {a: {cells: [[2, 0]], robots: [r1]}}
sensors: {b: true}
queries: [{name: q1, when: "true", then: "F a"}, {name: q2, when: "true", then: "G !a"}]
"""
    sp = tmp_path / "spec.yaml"
    sp.write_text(text)
    spec = Spec.from_text(text, str(sp))
    tr = tmp_path / "t.jsonl"
    write_trace(tr, trace_lines(spec, [{"b": True}] * 2, [{}] * 2,
                                [{"r1": (0, 0)}, {"r1": (1, 0)}], None))
    for route in ROUTES:
        assert main([str(tr), "--spec", str(sp), "--route", route, "--json"]) == 1
        data = json.loads(capsys.readouterr().out)
        assert data["verdict"] == "violated" and data["exit_code"] == 1
        assert "no continuation" in data["explanation"]
    assert main([str(tr), "--spec", str(sp)]) == 1
    out = capsys.readouterr().out
    assert "Phi: VIOLATED" in out and "  why: no continuation of the trace" in out


def test_routes_that_disagree_on_satisfiability_are_an_internal_error(
        monkeypatch: pytest.MonkeyPatch, tmp_path: Path,
        capsys: pytest.CaptureFixture[str]) -> None:
    spec = spec_with(("true", "F a"), ("true", "G !a"))
    monkeypatch.setattr(tableau, "satisfiable", lambda f, budget=0: True)
    with pytest.raises(RouteDisagreement) as info:
        run(spec, "both")
    assert info.value.exit_code == 4 and "own tableau" in str(info.value)
    assert run(spec, "spot").verdict == "violated"  # one route alone: nothing to compare
    assert run(spec, "own").verdict == "inconclusive"


def test_undecided_tableau_falls_back_to_spot_or_stays_inconclusive(
        monkeypatch: pytest.MonkeyPatch) -> None:
    spec = spec_with(("true", "F a"), ("true", "G !a"))
    real = tableau.satisfiable

    def small(f: Formula, budget: int = tableau.BUDGET) -> bool:
        tableau.witness.cache_clear()
        return real(f, budget=1)

    monkeypatch.setattr(tableau, "satisfiable", small)
    both = run(spec, "both")
    assert both.verdict == "violated"
    assert any("needs more than 1 steps; Spot's answer is used" in w for w in both.warnings)
    own = run(spec, "own")
    assert own.verdict == "inconclusive" and own.exit_code == 3
    assert any("the verdict stays inconclusive" in w for w in own.warnings)


# -- the own tableau against Spot ------------------------------------------------------------

ATOMS = ("a", "b", "c")
formulas = st.recursive(
    st.sampled_from([ap(x) for x in ATOMS] + [Formula("true"), Formula("false")]),
    lambda sub: st.one_of(
        st.tuples(st.sampled_from(["not", "X", "F", "G"]), sub).map(
            lambda t: Formula(t[0], (t[1],))),
        st.tuples(st.sampled_from(["and", "or", "implies", "equiv", "xor", "U", "W", "R", "M"]),
                  sub, sub).map(lambda t: Formula(t[0], (t[1], t[2])))),
    max_leaves=9)


def spot_satisfiable(f: Formula) -> bool:
    return not spot.translate(spot.formula(to_spot(f))).is_empty()


@settings(max_examples=200, deadline=None)
@given(formulas)
def test_tableau_agrees_with_spot_and_its_witness_satisfies(f: Formula) -> None:
    try:
        w = tableau.witness(f)
    except tableau.Undecided:  # a pathological formula past the budget: no answer to compare
        assume(False)
    assert (w is not None) == spot_satisfiable(f)
    if w is not None:
        assert w.loop_start is not None and holds(f, w)


@pytest.mark.parametrize("text, sat", [
    ("G(F a & G !a)", False),
    ("G F a & F G !a", False),
    ("a U b & G !b", False),
    ("G(a -> X !a) & G(!a -> X a)", True),
    ("F G (a xor X a)", True),
    ("G(" + " & ".join(f"F p{i}" for i in range(16)) + ")", True),  # one node, not 2^16
    ("G(" + " & ".join(f"F p{i}" for i in range(8)) + " & G !p0)", False),
    ("F G (b1 | b2) & G F (" + " | ".join(f"G !u{i}" for i in range(16)) + ")", True),
])
def test_tableau_on_known_formulas(text: str, sat: bool) -> None:
    assert tableau.satisfiable(parse(text)) is sat


# -- the reduction against Spot on the whole Phi ---------------------------------------------

SENS = ("b", "d")
boolean = st.recursive(
    st.sampled_from([ap(x) for x in SENS] + [Formula("true"), Formula("false")]),
    lambda sub: st.one_of(
        sub.map(lambda f: Formula("not", (f,))),
        st.tuples(st.sampled_from(["and", "or"]), sub, sub).map(
            lambda t: Formula(t[0], (t[1], t[2])))),
    max_leaves=3)
temporal = st.recursive(
    st.sampled_from([ap(x) for x in ("a", "c", "a", "c", "b")]),
    lambda sub: st.one_of(
        st.tuples(st.sampled_from(["not", "X", "F", "G"]), sub).map(
            lambda t: Formula(t[0], (t[1],))),
        st.tuples(st.sampled_from(["and", "or", "U", "W"]), sub, sub).map(
            lambda t: Formula(t[0], (t[1], t[2])))),
    max_leaves=4)


@settings(max_examples=100, deadline=None)
@given(st.lists(st.tuples(boolean, temporal), min_size=1, max_size=4),
       st.sampled_from([("own",), ("spot",), ("spot", "own")]))
def test_finite_verdict_is_exactly_phis_satisfiability(pairs, routes) -> None:
    queries = [Query(f"q{i}", psi, phi) for i, (psi, phi) in enumerate(pairs)]
    d = finite.Decider(routes)
    verdicts = [finite.query_verdict(q, d)[0] for q in queries]
    got, why = finite.phi_verdict(queries, verdicts, d)
    assume(not d.warnings)  # the own tableau gave up (never seen on formulas this small)
    phi = spot.formula(to_spot(conj(*(q.formula for q in queries))))
    expected = ("violated" if spot.translate(phi).is_empty() else
                "satisfied" if spot.translate(spot.formula.Not(phi)).is_empty() else
                "inconclusive")
    assert got == expected and (why is not None) == (got == "violated")
    for q, v in zip(queries, verdicts, strict=True):
        f = spot.formula(to_spot(q.formula))
        assert (v == "violated") == spot.translate(f).is_empty()
        assert (v == "satisfied") == spot.translate(spot.formula.Not(f)).is_empty()


# -- the bundled specs: satisfiable, decided in milliseconds ---------------------------------

ROOT = Path(__file__).resolve().parent.parent
BUNDLED = sorted(str(p.relative_to(ROOT)) for p in (ROOT / "examples").rglob("*.yaml")
                 if "workspace:" in p.read_text(encoding="utf-8"))


@pytest.mark.parametrize("path", BUNDLED)
def test_bundled_specs_are_inconclusive_on_a_short_finite_trace(path: str) -> None:
    # ws40_12+4's patrol_uav made Spot's default translation of FG psi & GF !phi take 145 s
    from monitors.spec import load_spec

    spec = load_spec(ROOT / path)
    sensors = [{s: v.initial for s, v in spec.sensors.items()}] * 3
    locs = [{s: v.location for s, v in spec.sensors.items() if v.has_location}] * 3
    robots = [{r: v.start for r, v in spec.robots.items()}] * 3
    trace = parse_trace(trace_lines(spec, sensors, locs, robots, None), spec)
    for route in ROUTES:
        rep = check(spec, trace, route=route)
        assert rep.verdict == "inconclusive" and rep.exit_code == 3 and not rep.warnings
