"""``ltlreact check``: every activation set the environment can produce has a plan (issue 14)."""

from __future__ import annotations

import itertools
import json
from collections import deque
from pathlib import Path

import pytest
from hypothesis import HealthCheck, assume, event, given, settings
from hypothesis import strategies as st

from ltlreact.checking import ActivationError, ActivationLimits, check_file, reachable_values
from ltlreact.checking.feasibility import Feasibility
from ltlreact.cli.main import main
from ltlreact.errors import NoPlan
from ltlreact.planner import Limits, PlannerCache, feasible, plan
from ltlreact.planner.graphs import reachable_nodes
from ltlreact.problem import problem_from_spec, query_status, reduced_spec
from ltlreact.spec import load_event_file, load_spec, validate_text

REPO = Path(__file__).resolve().parent.parent

CONFLICT = """\
version: 1
name: patrol-deliver
workspace: {grid: {size: [5, 5]}}
robots:
  r1: {start: [0, 0]}
propositions:
  a: {cells: [[4, 0]], robots: [r1]}
  b: {cells: [[4, 4]], robots: [r1]}
  pick: {cells: [[0, 4]], robots: [r1]}
  drop: {cells: [[2, 2]], robots: [r1]}
sensors:
  alarm: false
  delivery: false
queries:
  - {name: patrol, when: "!alarm", then: "F a & F b & G !pick"}
  - {name: deliver, when: "delivery", then: "F(pick & F drop)"}
"""

UNSAT_PHI = """\
version: 1
name: unsat-phi
workspace: {grid: {size: [3, 3]}}
robots:
  r1: {start: [0, 0]}
propositions:
  p: {cells: [[2, 2]], robots: [r1]}
sensors: {s: true}
phi: "G(s -> F((F p) W !s)) & G(s -> F((G !p) W !s))"
"""

# r1 may drive from a into the one-way dead end d, where `far` is out of reach
SINK = """\
version: 1
name: sink
workspace:
  graph:
    nodes: [a, b, d]
    edges: [[a, b, 1], [b, a, 1], [a, d, 1]]
    directed: true
robots:
  r1: {start: a}
propositions:
  near: {cells: [d], robots: [r1]}
  far: {cells: [b], robots: [r1]}
sensors: {go: false}
queries:
  - {name: park, when: "go", then: "F near"}
  - {name: tour, when: "!go", then: "F far"}
"""


def _write(tmp_path: Path, text: str, name: str = "spec.yaml") -> Path:
    p = tmp_path / name
    p.write_text(text, encoding="utf-8")
    return p


# ----------------------------------------------------------------------- the issue's specs


def test_the_issue_conflict_is_rejected_with_queries_witness_and_reason(tmp_path: Path) -> None:
    p = _write(tmp_path, CONFLICT)
    r = check_file(p)
    assert not r.valid
    (e,) = r.errors
    assert isinstance(e, ActivationError)
    assert [n for n, _ in e.queries] == ["patrol", "deliver"]
    assert [(loc.line, loc.column) for _, loc in e.queries if loc] == [(15, 42), (16, 45)]
    assert e.witness == {"alarm": False, "delivery": True}
    assert "unsatisfiable as LTL" in e.reason
    text = str(e)
    assert f"patrol ({p}:15:42)" in text and f"deliver ({p}:16:45)" in text
    assert "alarm=false, delivery=true" in text and "hint: guard one in `when`" in text
    assert e.location is not None and e.location.path == "queries[0].then"


def test_the_issue_conflict_through_the_cli(tmp_path: Path,
                                            capsys: pytest.CaptureFixture[str]) -> None:
    p = _write(tmp_path, CONFLICT)
    assert main(["check", str(p)]) == 1
    out = capsys.readouterr().out
    assert "INVALID (1 error)" in out and "patrol" in out and "deliver" in out
    assert main(["check", "--json", str(p)]) == 1
    doc = json.loads(capsys.readouterr().out)
    (err,) = doc["errors"]
    assert err["kind"] == "ActivationError" and err["group"] == "omega1"
    assert [q["name"] for q in err["queries"]] == ["patrol", "deliver"]
    assert all(q["file"] == str(p) and q["line"] for q in err["queries"])
    assert err["witness"] == {"alarm": False, "delivery": True}
    assert err["formula"].startswith("FG(") and "unsatisfiable" in err["reason"]
    assert doc["activation"][0]["unplannable"] == 1


def test_the_guard_the_hint_proposes_makes_it_valid(tmp_path: Path) -> None:
    fixed = CONFLICT.replace('when: "!alarm"', 'when: "!alarm & !delivery"')
    r = check_file(_write(tmp_path, fixed))
    assert r.valid, [str(e) for e in r.errors]


def test_a_spec_whose_phi_is_unsatisfiable_is_rejected(tmp_path: Path) -> None:
    r = check_file(_write(tmp_path, UNSAT_PHI))
    assert not r.valid
    (e,) = r.errors
    assert isinstance(e, ActivationError) and [n for n, _ in e.queries] == ["phi1", "phi2"]
    assert e.witness == {"s": True} and "unsatisfiable as LTL" in e.reason


def test_a_directed_dead_end_is_checked_from_every_reachable_cell(tmp_path: Path) -> None:
    r = check_file(_write(tmp_path, SINK))
    assert not r.valid
    (e,) = r.errors
    assert isinstance(e, ActivationError) and [n for n, _ in e.queries] == ["tour"]
    assert "from r1 at 'd'" in e.message and "far" in e.reason
    assert e.witness == {"go": False}


def test_only_minimal_unplannable_sets_are_reported(tmp_path: Path) -> None:
    text = CONFLICT.replace("  delivery: false\n", "  delivery: false\n  extra: false\n") + \
        '  - {name: more, when: "extra", then: "F drop"}\n'
    r = check_file(_write(tmp_path, text))
    assert [[n for n, _ in e.queries] for e in r.errors
            if isinstance(e, ActivationError)] == [["patrol", "deliver"]]
    assert r.activation[0].unplannable == 2  # {patrol, deliver} and {patrol, deliver, more}


def test_a_sensor_that_starts_away_from_normal_with_no_response_keeps_its_value(
        tmp_path: Path) -> None:
    text = CONFLICT.replace("  alarm: false\n", "  alarm: true\n") + \
        "environment:\n  alarm: {normal: false, response: []}\n"
    r = check_file(_write(tmp_path, text))
    assert r.valid, [str(e) for e in r.errors]
    spec = load_spec(_write(tmp_path, text, "again.yaml"))
    assert reachable_values(spec, problem_from_spec(spec))["alarm"] == frozenset({True})
    assert [w.code for w in r.warnings].count("never-active") == 1


# ------------------------------------------------------------------- bounds and warnings


def test_the_bound_stops_and_says_how_many_were_not_checked(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    spec = REPO / "examples/surveillance/spec.yaml"
    r = check_file(spec, activation=ActivationLimits(max_sets=1))
    assert r.valid
    (a1, a2) = r.activation
    assert a1.planner_checks == 1 and a1.decided < a1.activation_sets
    assert any("not checked" in n and "omega1" in n for n in r.notes), r.notes
    assert main(["check", "--json", "--max-activation-sets", "1", str(spec)]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert sum(a["not_checked"] for a in doc["activation"]) > 0
    assert any("not checked" in n for n in doc["notes"])


def test_the_time_budget_ends_in_a_note(tmp_path: Path) -> None:
    r = check_file(REPO / "examples/surveillance/spec.yaml",
                   activation=ActivationLimits(budget_s=1e-9))
    assert r.valid and any("were spent" in n for n in r.notes), r.notes


def test_bad_bound_flags_are_usage_errors(capsys: pytest.CaptureFixture[str]) -> None:
    for args in (["--max-activation-sets", "0"], ["--activation-budget", "-1"],
                 ["--activation-budget", "nan"]):
        with pytest.raises(SystemExit) as exc:
            main(["check", *args, str(REPO / "examples/surveillance/spec.yaml")])
        assert exc.value.code == 2
    capsys.readouterr()


def test_warnings_in_text_and_json_keep_exit_0(tmp_path: Path,
                                               capsys: pytest.CaptureFixture[str]) -> None:
    text = CONFLICT.replace('when: "!alarm"', 'when: "!alarm & !delivery"') \
        .replace("  alarm: false\n", "  alarm: false\n  spare: true\n") \
        .replace("  drop: {cells: [[2, 2]], robots: [r1]}\n",
                 "  drop: {cells: [[2, 2]], robots: [r1]}\n"
                 "  idle: {cells: [[1, 1]], robots: [r1]}\n")
    p = _write(tmp_path, text)
    assert main(["check", "--json", str(p)]) == 0
    doc = json.loads(capsys.readouterr().out)
    codes = {w["code"]: w for w in doc["warnings"]}
    assert set(codes) == {"next-or-negation", "unused-proposition", "unread-sensor"}
    assert "pick" in codes["next-or-negation"]["message"]
    assert codes["next-or-negation"]["line"] == 17  # patrol's then, after two added lines
    assert "idle" in codes["unused-proposition"]["message"]
    assert "spare" in codes["unread-sensor"]["message"]
    assert main(["check", str(p)]) == 0
    out = capsys.readouterr().out
    assert out.count("  warning: ") == 3 and "activation sets: " in out


# --------------------------------------------------------------------- the examples stay valid


FAST_EXAMPLES = ["examples/surveillance/spec.yaml", "examples/warehouse/spec.yaml",
                 "examples/scalability/ws20_4+1.yaml", "tests/acceptance/data/grid6.yaml",
                 "tests/acceptance/data/graph.yaml"]
SLOW_EXAMPLES = sorted(str(p.relative_to(REPO)) for p in
                       (REPO / "examples/scalability").rglob("*.yaml")
                       if p.name != "ws20_4+1.yaml")


def _all_plannable(path: str) -> None:
    r = check_file(REPO / path)
    assert r.valid, [str(e) for e in r.errors]
    assert r.activation and all(a.decided == a.activation_sets and a.unplannable == 0
                                for a in r.activation), r.activation
    assert not r.notes, r.notes


@pytest.mark.parametrize("path", FAST_EXAMPLES)
def test_examples_have_every_activation_set_plannable(path: str) -> None:
    _all_plannable(path)


@pytest.mark.slow
@pytest.mark.parametrize("path", SLOW_EXAMPLES)
def test_scalability_rows_have_every_activation_set_plannable(path: str) -> None:
    _all_plannable(path)


def test_the_regression_event_files_run_against_a_valid_spec() -> None:
    """Every regression's event file loads against the spec its Replay line names."""
    import re
    files = sorted((REPO / "examples/regressions").glob("*.yaml"))
    assert len(files) >= 10
    for events in files:
        m = re.search(r"^# Replay: ltlreact simulate (\S+\.yaml)", events.read_text(), re.M)
        assert m is not None, f"{events.name} has no '# Replay: ltlreact simulate SPEC' line"
        load_event_file(events, load_spec(REPO / m.group(1)))


# ------------------------------------------------------- brute force: the planner's own NoPlan


def _brute_force_plannable(text: str) -> tuple[bool, bool]:
    """Return whether every reachable valuation's reduced spec has a plan from every config.

    And whether every query is active at some reachable valuation.
    """
    spec = validate_text(text).spec
    assert spec is not None
    pb = problem_from_spec(spec)
    init = {s: v.initial for s, v in spec.sensors.items()}

    def completable(s: str) -> bool:
        rule = spec.environment[s]
        if not rule.response:
            return False
        for step in rule.response:
            who = step.robots if step.robots is not None else spec.propositions[step.prop].robots
            cells = set(spec.propositions[step.prop].cells or ())
            if not any(cells & reachable_nodes(pb.robots[r]) for r in who):
                return False
        return True

    def succ(v: dict[str, bool]) -> list[dict[str, bool]]:
        out = []
        for s in v:
            rule = spec.environment.get(s)
            if rule is None or v[s] == rule.normal or completable(s):
                out.append({**v, s: not v[s]})
        return out

    seen = {tuple(sorted(init.items()))}
    todo = deque([init])
    while todo:
        for w in succ(todo.popleft()):
            k = tuple(sorted(w.items()))
            if k not in seen:
                seen.add(k)
                todo.append(w)
    cache = PlannerCache()
    answers: dict[tuple[object, ...], bool] = {}
    active = {q.name for key in seen for g in pb.groups
              for q, on in zip(g.queries, query_status(g, dict(key)), strict=True) if on}
    every = active == {q.name for q in spec.queries}
    for key in sorted(seen):
        values = dict(key)
        for g in pb.groups:
            status = query_status(g, values)
            if not any(status):
                continue
            formula = reduced_spec(g.queries, status)
            cells = [sorted(reachable_nodes(pb.robots[r]), key=repr) for r in g.robots]
            for config in itertools.product(*cells):
                k2 = (formula, g.robots, config)
                if k2 not in answers:
                    robots = [pb.robot_at(r, c, {}) for r, c in zip(g.robots, config,
                                                                      strict=True)]
                    try:
                        plan(robots, formula, engine="exact", cache=cache)
                        answers[k2] = True
                    except NoPlan:
                        answers[k2] = False
                if not answers[k2]:
                    return False, every
    return True, every


PHIS = ["F {a}", "G F {a}", "F {a} & F {b}", "G !{a}", "F G {a}", "F({a} & F {b})",
        "{a} U {b}", "F {a} & G !{b}", "G({a} -> F {b})"]


@st.composite
def small_specs(draw: st.DrawFn) -> str:
    """A small graph spec: 3-4 nodes (maybe directed), 1-2 robots, 2-3 sensors, 2-3 queries."""
    n = draw(st.integers(3, 4))
    nodes = [f"n{i}" for i in range(n)]
    directed = draw(st.booleans())
    edges = [(nodes[i], nodes[i + 1]) for i in range(n - 1)]  # everything reachable from n0
    extra = draw(st.lists(st.tuples(st.sampled_from(nodes), st.sampled_from(nodes)),
                          max_size=3))
    edges += [(u, v) for u, v in extra if u != v and (u, v) not in edges
              and (directed or (v, u) not in edges)]
    robots = ["r1", "r2"][:draw(st.integers(1, 2))]
    props = [f"p{i}" for i in range(3)]
    prop_cells = {p: draw(st.sampled_from(nodes)) for p in props}
    prop_robots = {p: draw(st.lists(st.sampled_from(robots), min_size=1, max_size=2,
                                    unique=True)) for p in props}
    sensors = [f"s{i}" for i in range(draw(st.integers(2, 3)))]
    initial = {s: draw(st.booleans()) for s in sensors}
    lit = st.sampled_from(sensors).flatmap(lambda s: st.sampled_from([s, f"!{s}"]))
    psi = st.one_of(lit, st.tuples(lit, st.sampled_from(["&", "|"]), lit)
                    .map(lambda t: f"{t[0]} {t[1]} {t[2]}"))
    queries = []
    for k in range(draw(st.integers(2, 3))):
        a, b = draw(st.permutations(props))[:2]
        phi = draw(st.sampled_from(PHIS)).format(a=a, b=b)
        queries.append(f'  - {{name: q{k}, when: "{draw(psi)}", then: "{phi}"}}')
    env = []
    for s in sensors:
        if draw(st.booleans()):
            resp = draw(st.sampled_from(["[]", "[{prop: p0}]", "[{prop: p1}, {prop: p2}]"]))
            env.append(f"  {s}: {{normal: {str(draw(st.booleans())).lower()}, "
                       f"response: {resp}}}")
    starts = ["n0", "n1"]
    lines = ["version: 1", "workspace:", "  graph:", f"    nodes: [{', '.join(nodes)}]",
             "    edges: [" + ", ".join(f"[{u}, {v}, 1]" for u, v in edges) + "]",
             f"    directed: {str(directed).lower()}", "robots:"]
    lines += [f"  {r}: {{start: {starts[i]}}}" for i, r in enumerate(robots)]
    lines += ["propositions:"]
    lines += [f"  {p}: {{cells: [{prop_cells[p]}], robots: [{', '.join(prop_robots[p])}]}}"
              for p in props]
    lines += ["sensors:"] + [f"  {s}: {str(initial[s]).lower()}" for s in sensors]
    lines += ["queries:"] + queries
    if env:
        lines += ["environment:"] + env
    return "\n".join(lines) + "\n"


def _check_agrees_with_brute_force(tmp_path: Path, text: str) -> None:
    v = validate_text(text)
    assume(v.spec is not None and not v.errors)
    r = check_file(_write(tmp_path, text))
    assume(not any("not concluded" in n or "stopped" in n for n in r.notes))
    plannable, every = _brute_force_plannable(text)
    if any(not isinstance(e, ActivationError) for e in r.errors):
        # the product check rejects a query that has no plan alone from the start, even one
        # the environment never activates (which brute force does not plan)
        assume(every)
    kinds = sorted({type(e).__name__ for e in r.errors})
    event(f"check: {'valid' if r.valid else 'invalid by ' + ', '.join(kinds)}")
    assert r.valid == plannable, (text, [str(e) for e in r.errors])


@settings(max_examples=20, deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture,
                                 HealthCheck.filter_too_much])
@given(text=small_specs())
def test_check_is_valid_iff_brute_force_plans_every_activation_set(tmp_path: Path,
                                                                   text: str) -> None:
    _check_agrees_with_brute_force(tmp_path, text)


@pytest.mark.slow
@settings(max_examples=300, deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture,
                                 HealthCheck.filter_too_much])
@given(text=small_specs())
def test_check_is_valid_iff_brute_force_plans_every_activation_set_many(tmp_path: Path,
                                                                        text: str) -> None:
    _check_agrees_with_brute_force(tmp_path, text)


@settings(max_examples=30, deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(text=small_specs(), which=st.integers(0, 2))
def test_the_checks_feasibility_agrees_with_the_planners(text: str, which: int) -> None:
    v = validate_text(text)
    assume(v.spec is not None)
    pb = problem_from_spec(v.spec)
    feas = Feasibility(pb)
    formulas = [f"FG({q.phi})" for q in v.spec.queries]
    formula = " & ".join(formulas[:which + 1])
    config = [(r, pb.robots[r].start) for r in pb.robots]
    robots = [pb.robot_at(r, c, {}) for r, c in config]
    assert feas.feasible(config, {}, formula, limits=Limits()) == feasible(robots, formula)
