"""The monitor on product lassos (``lasso-product``, docs/trace-format.md).

A product lasso is decided exactly: its verdicts, response times and safety
findings must equal those of the same infinite word written as a joint
lasso (the loop unrolled to the lcm of all the periods, small here), on both
verdict routes. Malformed records are located errors (exit 2). ws40_4+1,
whose joint lasso would have 1.6 million steps, is checked end to end.
"""

from __future__ import annotations

import importlib
import json
import math
from collections.abc import Mapping, Sequence
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from monitors.check import Report, check, check_files
from monitors.cli import main as monitor_main
from monitors.errors import MalformedTrace, MonitorError
from monitors.labels import label_word
from monitors.lasso import Word, evaluate
from monitors.ltl import Formula, ap, to_spot
from monitors.safety import Violation, crt_step, cycle_conflicts
from monitors.spec import Cell, Spec
from monitors.trace import parse_trace
from monitors.tracefile import trace_lines, write_trace

ROOT = Path(__file__).resolve().parents[1]
SENSORS = ("s1", "s2")
PROPS = ("p", "q", "u")
ROBOTS = ("r1", "r2", "r3")  # r1, r2 on the ground, r3 in the air
OBSTACLE = (1, 1)
CELLS = [(x, y) for x in range(3) for y in range(2)]
FREE = [c for c in CELLS if c != OBSTACLE]
STARTS = {"r1": (0, 0), "r2": (2, 1), "r3": (0, 0)}


def boolean(atoms: tuple[str, ...]) -> st.SearchStrategy[Formula]:
    return st.recursive(
        st.sampled_from([ap(x) for x in atoms]),
        lambda sub: st.one_of(
            sub.map(lambda f: Formula("not", (f,))),
            st.tuples(st.sampled_from(["and", "or"]), sub, sub).map(
                lambda t: Formula(t[0], (t[1], t[2])))),
        max_leaves=3)


def temporal(atoms: tuple[str, ...]) -> st.SearchStrategy[Formula]:
    return st.recursive(
        st.sampled_from([ap(x) for x in atoms]),
        lambda sub: st.one_of(
            st.tuples(st.sampled_from(["not", "X", "F", "G"]), sub).map(
                lambda t: Formula(t[0], (t[1],))),
            st.tuples(st.sampled_from(["and", "or", "U", "W"]), sub, sub).map(
                lambda t: Formula(t[0], (t[1], t[2])))),
        max_leaves=4)


def cell_text(c: Cell) -> str:
    return json.dumps(c if isinstance(c, str) else list(c))


def spec_text(props: Mapping[str, tuple[Sequence[Cell], Sequence[str]]],
              queries: Sequence[tuple[str, str]], motion: Mapping[str, int] | None = None,
              extra: str = "") -> str:
    motion = motion or {}
    lines = [f"workspace: {{grid: {{size: [3, 2], obstacles: [{cell_text(OBSTACLE)}]}}}}",
             "robots:"]
    for r in ROBOTS:
        layer = "air" if r == "r3" else "ground"
        lines.append(f"  {r}: {{start: {cell_text(STARTS[r])}, motion: {motion.get(r, 8)}, "
                     f"layer: {layer}}}")
    lines.append("propositions:")
    for p, (cells, robots) in props.items():
        lines.append(f"  {p}: {{cells: [{', '.join(cell_text(c) for c in cells)}], "
                     f"robots: [{', '.join(robots)}]}}")
    lines.append("sensors: {s1: true, s2: false}")
    lines.append("queries:")
    for i, (psi, phi) in enumerate(queries):
        lines.append(f"  - {{name: q{i}, when: '{psi}', then: '{phi}'}}")
    return "\n".join(lines) + "\n" + extra


@st.composite
def product_specs(draw: st.DrawFn) -> Spec:
    props = {}
    for p in PROPS:
        cells = draw(st.lists(st.sampled_from(FREE), min_size=1, max_size=3, unique=True))
        robots = draw(st.lists(st.sampled_from(ROBOTS), min_size=1, max_size=2, unique=True))
        props[p] = (cells, robots)
    queries = [(to_spot(draw(boolean(SENSORS))), to_spot(draw(temporal(PROPS))))
               for _ in range(draw(st.integers(2, 3)))]
    motion = {r: draw(st.sampled_from([4, 8])) for r in ROBOTS}
    return Spec.from_text(spec_text(props, queries, motion), "product.yaml")


class Lasso:
    """An infinite word: a prefix of ``k`` steps, then each robot on its own cycle."""

    def __init__(self, k: int, prefix_cells: Sequence[Mapping[str, Cell]],
                 prefix_sensors: Sequence[Mapping[str, bool]], loop_sensors: Mapping[str, bool],
                 cycles: Mapping[str, Sequence[Cell]]) -> None:
        self.k, self.prefix_cells, self.prefix_sensors = k, prefix_cells, prefix_sensors
        self.loop_sensors, self.cycles = loop_sensors, cycles
        self.periods = {r: len(c) for r, c in cycles.items()}

    def steps(self, n: int) -> tuple[list[Mapping[str, bool]], list[dict[str, Cell]]]:
        sensors = [*self.prefix_sensors, *[self.loop_sensors] * (n - self.k)]
        robots = [dict(c) for c in self.prefix_cells]
        for t in range(self.k, n):
            robots.append({r: c[(t - self.k) % len(c)] for r, c in self.cycles.items()})
        return sensors, robots

    def product(self, spec: Spec, extra: int = 0) -> list[str]:
        n = self.k + max(self.periods.values()) + extra
        sensors, robots = self.steps(n)
        return trace_lines(spec, sensors, [{}] * n, robots, self.k, periods=self.periods)

    def joint(self, spec: Spec) -> list[str]:
        n = self.k + math.lcm(*self.periods.values())
        sensors, robots = self.steps(n)
        return trace_lines(spec, sensors, [{}] * n, robots, self.k)


@st.composite
def lassos(draw: st.DrawFn) -> Lasso:
    k = draw(st.integers(0, 3))
    cell = st.sampled_from(CELLS)
    prefix = [{r: draw(cell) for r in ROBOTS} for _ in range(k)]
    if k and draw(st.booleans()):
        prefix[0] = dict(STARTS)  # mostly no start violation
    sensors = st.fixed_dictionaries({s: st.booleans() for s in SENSORS})
    cycles = {r: draw(st.lists(cell, min_size=1, max_size=4)) for r in ROBOTS}
    return Lasso(k, prefix, [draw(sensors) for _ in range(k)], draw(sensors), cycles)


def normalised(v: Violation, k: int, periods: Mapping[str, int]) -> tuple[object, ...]:
    """Return a finding with its step taken modulo the period of its robots (on the loop)."""
    period = math.lcm(1, *(periods[r] for r in v.robots))
    step = v.step if v.step < k else k + (v.step - k) % period
    return v.kind, v.robots, v.sensor, step


def assert_same(a: Report, b: Report, k: int, periods: Mapping[str, int]) -> None:
    assert a.verdict == b.verdict
    for qa, qb in zip(a.queries, b.queries, strict=True):
        assert (qa.name, qa.verdict, qa.activations) == (qb.name, qb.verdict, qb.activations)
        assert dict(qa.response) == dict(qb.response), qa.name
        assert qa.loop_environment == qb.loop_environment
    for mine, theirs in ((a.safety, b.safety), (a.environment, b.environment)):
        assert {normalised(v, k, periods) for v in mine} == \
            {normalised(v, k, periods) for v in theirs}


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(product_specs(), lassos(), st.integers(0, 2))
def test_product_lasso_equals_its_joint_expansion(spec: Spec, lasso: Lasso, extra: int) -> None:
    product = parse_trace(lasso.product(spec, extra), spec)
    joint = parse_trace(lasso.joint(spec), spec)
    assert product.lasso_kind == "product" and joint.lasso_kind == "joint"
    for route in ("own", "spot"):
        a = check(spec, product, route=route)
        b = check(spec, joint, route=route)
        assert_same(a, b, lasso.k, lasso.periods)
        assert a.lasso_kind == "product" and dict(a.periods or {}) == lasso.periods
    both = check(spec, product, route="both")  # the two routes agree on the product
    assert both.verdict == a.verdict


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(product_specs(), lassos(), st.integers(0, 2))
def test_label_word_of_a_product_lasso_is_its_infinite_word(spec: Spec, lasso: Lasso,
                                                            extra: int) -> None:
    # label_word once read the recorded steps of a product lasso as one joint loop
    product = label_word(spec, parse_trace(lasso.product(spec, extra), spec))
    joint = label_word(spec, parse_trace(lasso.joint(spec), spec))
    assert product.loop_start == joint.loop_start == lasso.k
    assert (joint.n - lasso.k) % (product.n - lasso.k) == 0  # only the propositions' robots
    horizon = lasso.k + 2 * math.lcm(*lasso.periods.values())

    def unrolled(w: Word, a: str) -> list[bool]:
        return [bool(w.atom(a)[i if i < w.n else lasso.k + (i - lasso.k) % (w.n - lasso.k)])
                for i in range(horizon)]

    assert set(product.values) == set(joint.values)
    for a in joint.values:
        assert unrolled(product, a) == unrolled(joint, a), a
    for q in spec.queries:
        assert bool(evaluate(q.formula, product)[q.formula][0]) == \
            bool(evaluate(q.formula, joint)[q.formula][0])


def test_label_word_refuses_too_long_a_joint_loop() -> None:
    spec = two_group_spec()
    trace = parse_trace(coprime(spec).product(spec), spec)
    with pytest.raises(MonitorError, match="joint loop is"):
        label_word(spec, trace, max_loop=2)


@settings(max_examples=300, deadline=None)
@given(st.lists(st.integers(0, 3), min_size=1, max_size=6),
       st.lists(st.integers(0, 3), min_size=1, max_size=6))
def test_cycle_conflicts_equal_unrolling_the_joint_period(c1: list[int], c2: list[int]) -> None:
    period = math.lcm(len(c1), len(c2))
    want = set()
    for x in range(period):
        a, b = c1[x % len(c1)], c2[x % len(c2)]
        a2, b2 = c1[(x + 1) % len(c1)], c2[(x + 1) % len(c2)]
        if a == b:
            want.add(("collision", x))
        if a == b2 and b == a2 and a != b:
            want.add(("swap", x))
    found = list(cycle_conflicts(c1, c2))
    assert len(found) == len(set(found))
    assert set(found) == want


@given(st.integers(1, 12), st.integers(1, 12), st.data())
def test_crt_step(p: int, q: int, data: st.DataObject) -> None:
    i, a = data.draw(st.integers(0, p - 1)), data.draw(st.integers(0, q - 1))
    hits = [x for x in range(math.lcm(p, q)) if x % p == i and x % q == a]
    assert crt_step(i, p, a, q) == (hits[0] if hits else None)
    assert len(hits) <= 1 and (bool(hits) == ((i - a) % math.gcd(p, q) == 0))


# -- hand-made product lassos ------------------------------------------------------------------

def two_group_text(extra: str = "") -> str:
    """r1 makes p true, r2 q: queries on r1 alone, on r1 and r2, on the sensors only."""
    props: dict[str, tuple[Sequence[Cell], Sequence[str]]] = {
        "p": ([(0, 0)], ["r1"]), "q": ([(2, 0)], ["r2"]), "u": ([(0, 1)], ["r3"])}
    return spec_text(props, [("s1", "F p"), ("s1", "F p & F q"), ("s2", "F p"), ("!s1", "s2")],
                     extra=extra)


def two_group_spec(extra: str = "") -> Spec:
    return Spec.from_text(two_group_text(extra), "two-groups.yaml")


def coprime(spec: Spec, **changes: object) -> Lasso:
    """r1 cycles over 2 cells, r2 over 3, r3 stays; the sensors: s1 true, s2 false."""
    cycles: dict[str, Sequence[Cell]] = {"r1": [(0, 0), (1, 0)],
                                         "r2": [(2, 1), (2, 0), (2, 1)],
                                         "r3": [(0, 0)]}
    cycles.update(changes)  # type: ignore[arg-type]
    return Lasso(1, [dict(STARTS)], [{"s1": True, "s2": False}], {"s1": True, "s2": False},
                 cycles)


def test_each_query_on_its_own_lasso() -> None:
    spec = two_group_spec()
    lasso = coprime(spec)
    lines = lasso.product(spec)
    assert json.loads(lines[-1]) == {"type": "lasso-product", "loop_start": 1,
                                     "periods": {"r1": 2, "r2": 3, "r3": 1}}
    trace = parse_trace(lines, spec)
    assert (trace.n, trace.loop_start, trace.lasso_kind) == (4, 1, "product")
    assert trace.source_step(1000, "r2") == 1 + 999 % 3 and trace.source_step(1000) == 1
    rep = check(spec, trace)
    assert rep.verdict == "satisfied" and rep.exit_code == 0 and rep.safety == ()
    assert [q.loop_length for q in rep.queries] == [2, 6, 2, 1]
    data = rep.as_dict()
    assert data["lasso_kind"] == "product" and data["periods"] == {"r1": 2, "r2": 3, "r3": 1}
    assert data["queries"]["q1"]["loop_length"] == 6
    joint = check(spec, parse_trace(lasso.joint(spec), spec))
    assert joint.lasso_kind == "joint" and [q.loop_length for q in joint.queries] == [6] * 4
    assert_same(rep, joint, 1, lasso.periods)


def test_a_violated_query_is_explained_on_its_own_lasso() -> None:
    spec = two_group_spec()
    lasso = coprime(spec, r2=[(2, 1)] * 3)  # r2 never reaches q's cell (2, 0)
    for route in ("own", "spot", "both"):
        rep = check(spec, parse_trace(lasso.product(spec), spec), route=route)
        assert rep.verdict == "violated" and rep.exit_code == 1
        assert [q.verdict for q in rep.queries] == ["satisfied", "violated", "satisfied",
                                                    "satisfied"]
    bad = rep.queries[1]
    assert bad.explanation is not None and "own lasso" in bad.explanation
    assert "q is never visited" in bad.explanation and "steps 1..6" in bad.explanation
    assert bad.loop_environment == ({"s1": True, "s2": False},)


def test_a_collision_after_the_recorded_steps_is_found() -> None:
    spec = two_group_spec()
    # r1 at (1, 0) at odd phases, r2 at (1, 0) at phase 0 of 3: first together at x = 3,
    # step 4, one past the recorded steps 0..3; again every 6 steps
    lasso = coprime(spec, r2=[(1, 0), (2, 1), (2, 1)])
    trace = parse_trace(lasso.product(spec), spec)
    rep = check(spec, trace)
    hits = [v for v in rep.safety if v.kind == "collision"]
    assert [(v.step, v.robots) for v in hits] == [(4, ("r1", "r2"))]
    assert "recurs every 6 steps" in hits[0].message and rep.exit_code == 1
    joint = check(spec, parse_trace(lasso.joint(spec), spec))
    assert [(v.step, v.robots) for v in joint.safety if v.kind == "collision"] == \
        [(4, ("r1", "r2"))]
    # r3 flies: the same cell in another layer is no collision
    lasso = coprime(spec, r3=[(1, 0)])
    assert not [v for v in check(spec, parse_trace(lasso.product(spec), spec)).safety
                if v.kind == "collision"]


def test_a_swap_on_the_cycles_is_found() -> None:
    spec = two_group_spec()
    lasso = coprime(spec, r1=[(0, 0), (1, 0)], r2=[(1, 0), (0, 0)])
    rep = check(spec, parse_trace(lasso.product(spec), spec))
    assert {v.kind for v in rep.safety} >= {"swap"}
    swaps = [v for v in rep.safety if v.kind == "swap"]
    assert [v.step for v in swaps] == [2, 3]  # between 1 -> 2 and 2 -> 3 (the wrap)


def test_the_wrap_of_a_cycle_must_be_a_move() -> None:
    spec = Spec.from_text(spec_text({"p": ([(0, 0)], ["r1"])}, [("s1", "F p")],
                                    motion={"r1": 4}), "wrap.yaml")
    lasso = coprime(spec, r1=[(0, 0), (1, 0), (2, 0)], r2=[(2, 1)])  # (2,0) -> (0,0) jumps
    trace = parse_trace(lasso.product(spec), spec)
    assert trace.n == 4  # the wrap 3 -> 4 (= step 1) is not recorded
    rep = check(spec, trace)
    moves = [v for v in rep.safety if v.kind == "move"]
    assert [(v.step, v.robots) for v in moves] == [(4, ("r1",))]
    assert "wrap of its cycle of 3 steps" in moves[0].message
    joint = check(spec, parse_trace(lasso.joint(spec), spec))
    assert [(v.step, v.robots) for v in joint.safety if v.kind == "move"] == [(1, ("r1",))]
    # with one more lap recorded the wrap is an ordinary transition, reported once
    longer = check(spec, parse_trace(lasso.product(spec, extra=1), spec))
    assert [(v.step, v.robots) for v in longer.safety if v.kind == "move"] == [(4, ("r1",))]


def test_too_long_a_query_loop_is_refused(monkeypatch: pytest.MonkeyPatch,
                                          tmp_path: Path, capsys: pytest.CaptureFixture[str]
                                          ) -> None:
    spec = two_group_spec()
    lines = coprime(spec).product(spec)
    # ``monitors.check`` the attribute is the function (monitors/__init__.py), not the module
    monkeypatch.setattr(importlib.import_module("monitors.check"), "MAX_QUERY_LOOP", 5)
    with pytest.raises(MonitorError, match=r"query q1's word .* every 6 steps .* bound of 5"):
        check(spec, parse_trace(lines, spec))
    path = tmp_path / "spec.yaml"
    path.write_text(two_group_text())
    file_spec = Spec.from_text(path.read_text(), str(path))
    write_trace(tmp_path / "t.jsonl", coprime(file_spec).product(file_spec))
    assert monitor_main([str(tmp_path / "t.jsonl"), "--spec", str(path)]) == 2
    assert "bound of 5 positions" in capsys.readouterr().err


# -- malformed product lassos ------------------------------------------------------------------

def _lines() -> tuple[Spec, list[str]]:
    spec = two_group_spec()
    return spec, coprime(spec).product(spec, extra=1)  # steps 0..4, loop from 1


def _with_last(lines: list[str], record: object) -> list[str]:
    return [*lines[:-1], json.dumps(record)]


@pytest.mark.parametrize(("periods", "message"), [
    ([2, 3, 1], "periods must be an object"),
    (None, "periods must be an object mapping every robot to its period, got no periods"),
    ({"r1": 2, "r2": 3, "r3": 1, "r9": 1}, "periods: unknown robot r9"),
    ({"r1": 2, "r2": 3}, "periods: missing r3"),
    ({"r1": 2.0, "r2": 3, "r3": 1}, "the period of r1 must be an integer >= 1, got 2.0"),
    ({"r1": True, "r2": 3, "r3": 1}, "the period of r1 must be an integer >= 1, got true"),
    ({"r1": "2", "r2": 3, "r3": 1}, 'the period of r1 must be an integer >= 1, got "2"'),
    ({"r1": 0, "r2": 3, "r3": 1}, "the period of r1 must be an integer >= 1, got 0"),
    ({"r1": 2, "r2": 3, "r3": -1}, "the period of r3 must be an integer >= 1, got -1"),
    ({"r1": 2, "r2": 6, "r3": 1}, "needs at least max(periods) = 6 steps from loop_start 1 "
                                  "(the period of r2), but the trace has 4"),
])
def test_malformed_periods_are_located(periods: object, message: str) -> None:
    spec, lines = _lines()
    record: dict[str, object] = {"type": "lasso-product", "loop_start": 1}
    if periods is not None:
        record["periods"] = periods
    with pytest.raises(MalformedTrace) as info:
        parse_trace(_with_last(lines, record), spec, "t.jsonl")
    assert message in str(info.value)
    assert info.value.exit_code == 2 and f"t.jsonl:{len(lines)}:" in str(info.value)


def _step(lines: list[str], t: int, **changes: object) -> list[str]:
    rec = json.loads(lines[t + 1])
    for key, value in changes.items():
        rec[key] = {**rec[key], **value}  # type: ignore[dict-item]
    return [*lines[: t + 1], json.dumps(rec), *lines[t + 2:]]


@pytest.mark.parametrize(("t", "changes", "message"), [
    (3, {"sensors": {"s2": True}}, "step 3: the sensors differ from those of step 1"),
    (1, {"sensors": {"s1": False}}, "step 2: the sensors differ from those of step 1"),
    (3, {"robots": {"r1": [2, 0]}}, "step 3: r1 is at [2, 0], but its period 2 puts it where "
                                    "it was at step 1, [0, 0]"),
    (4, {"robots": {"r2": [0, 1]}}, "step 4: r2 is at [0, 1], but its period 3"),
    (2, {"robots": {"r3": [0, 1]}}, "step 2: r3 is at [0, 1], but its period 1"),
])
def test_steps_that_break_the_product_lasso_are_located(t: int, changes: Mapping[str, object],
                                                        message: str) -> None:
    spec, lines = _lines()
    with pytest.raises(MalformedTrace) as info:
        parse_trace(_step(lines, t, **changes), spec, "t.jsonl")
    assert message in str(info.value)
    line = int(message.split(":")[0].split()[1]) + 2
    assert f"t.jsonl:{line}:" in str(info.value)


def test_locations_must_be_constant_on_the_loop() -> None:
    extra = "environment:\n  s2: {normal: false, location: {entries: [[0, 1]], moves: 4}}\n"
    spec = two_group_spec(extra)
    assert spec.sensors["s2"].has_location
    lasso = coprime(spec)
    n = lasso.k + 3
    sensors, robots = lasso.steps(n)
    locations: list[dict[str, Cell | None]] = [{"s2": None}, {"s2": None}, {"s2": (0, 1)},
                                               {"s2": (0, 1)}]
    lines = trace_lines(spec, sensors, locations, robots, 1, periods=lasso.periods)
    with pytest.raises(MalformedTrace, match=r":4: step 2: the locations differ from those "
                                             r"of step 1"):
        parse_trace(lines, spec, "t.jsonl")
    ok = trace_lines(spec, sensors, [{"s2": None}] * n, robots, 1, periods=lasso.periods)
    assert check(spec, parse_trace(ok, spec)).verdict == "satisfied"


def test_a_product_lasso_record_must_be_last_and_in_range() -> None:
    spec, lines = _lines()
    with pytest.raises(MalformedTrace, match=r":3: a lasso-product record must be the last"):
        parse_trace([lines[0], lines[1], lines[-1], *lines[2:]], spec, "t.jsonl")
    record = json.loads(lines[-1])
    for start in (5, -1, "1", 1.0):
        with pytest.raises(MalformedTrace, match="loop_start"):
            parse_trace(_with_last(lines, {**record, "loop_start": start}), spec)


def test_the_cli_reports_a_malformed_product_lasso(tmp_path: Path,
                                                   capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "spec.yaml"
    path.write_text(spec_text({"p": ([(0, 0)], ["r1"])}, [("s1", "F p")]))
    spec = Spec.from_text(path.read_text(), str(path))
    lines = coprime(spec).product(spec)
    write_trace(tmp_path / "ok.jsonl", lines)
    assert monitor_main([str(tmp_path / "ok.jsonl"), "--spec", str(path)]) == 0
    out = capsys.readouterr().out
    assert "SATISFIED" in out
    record = json.loads(lines[-1])
    write_trace(tmp_path / "bad.jsonl", _with_last(lines, {**record, "periods": {"r1": 2}}))
    assert monitor_main([str(tmp_path / "bad.jsonl"), "--spec", str(path)]) == 2
    assert f"bad.jsonl:{len(lines)}: periods: missing r2, r3" in capsys.readouterr().err


# -- closed-loop runs --------------------------------------------------------------------------

def test_surveillance_product_and_joint_lassos_agree(tmp_path: Path) -> None:
    from ltlreact.sim import LoopConfig, simulate
    from ltlreact.spec import load_events, load_spec

    path = ROOT / "examples" / "surveillance" / "spec.yaml"
    spec = load_spec(path)
    events = load_events(spec.events_path, spec)
    reports = {}
    for product in (True, False):
        run = simulate(spec, events, LoopConfig(steps=1000, seed=0, workers=0,
                                                 product_lasso=product))
        run.write(tmp_path / str(product))
        reports[product] = check_files(tmp_path / str(product) / "trace.jsonl", path)
    a, b = reports[True], reports[False]
    assert a.lasso_kind == "product" and b.lasso_kind == "joint" and a.steps < b.steps
    assert a.loop_start == b.loop_start is not None and a.periods is not None
    assert_same(a, b, a.loop_start, a.periods)
    assert a.verdict == "satisfied" and a.exit_code == 0


def test_ws40_product_lasso_end_to_end(tmp_path: Path) -> None:
    from ltlreact.sim import LoopConfig, simulate
    from ltlreact.spec import load_spec

    path = ROOT / "examples" / "scalability" / "ws40_4+1.yaml"
    run = simulate(load_spec(path), (), LoopConfig(steps=2000, product_lasso=True))
    run.write(tmp_path)
    assert run.periods is not None and math.lcm(*run.periods.values()) > 10**6
    rep = check_files(tmp_path / "trace.jsonl", path, route="own")
    assert rep.verdict == "satisfied" and rep.exit_code == 0
    assert rep.safety == () and rep.environment == ()
    assert rep.lasso_kind == "product" and dict(rep.periods or {}) == run.periods
    assert {q.loop_length for q in rep.queries} <= set(run.periods.values())
