"""The monitor on parts lassos (``lasso-parts``, docs/trace-format.md).

A parts lasso is decided exactly: on random words where every robot and
sensor repeats on its own part's loop, the verdicts, response times and
safety findings must equal those of the same infinite word written as a
joint lasso (prefix ``max j_p``, loop ``lcm Q_p``), on both verdict routes.
Malformed records are located errors (exit 2). Runs of the simulator that
close on their parts are judged like the fuzzer judges them in memory, and
like their joint lassos where those are affordable.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
import time
from collections.abc import Mapping, Sequence
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from test_monitor_product import CELLS, ROBOTS, SENSORS, STARTS, product_specs, spec_text

from monitors.bounds import Bounds
from monitors.check import Report, check
from monitors.errors import MalformedTrace
from monitors.safety import Violation
from monitors.spec import Cell, Spec
from monitors.trace import parse_trace
from monitors.tracefile import trace_lines

ROOT = Path(__file__).resolve().parents[1]


class Parts:
    """An infinite word: each part's robots and sensors on the part's own lasso."""

    def __init__(self, parts: Sequence[tuple[tuple[str, ...], tuple[str, ...], int, int]],
                 values: Mapping[str, tuple[Sequence[object], Sequence[object]]]) -> None:
        self.parts = parts  # (robots, sensors, loop_start, period)
        self.values = values  # component -> (prefix values, cycle values)
        self.of = {c: (j, q) for rs, ss, j, q in parts for c in (*rs, *ss)}
        self.k = max(j for *_, j, _ in parts)
        self.length = math.lcm(*(q for *_, q in parts))

    def at(self, c: str, t: int) -> object:
        j, q = self.of[c]
        pre, cyc = self.values[c]
        return pre[t] if t < j else cyc[(t - j) % q]

    def steps(self, n: int) -> tuple[list[dict[str, bool]], list[dict[str, Cell]]]:
        sensors = [{s: bool(self.at(s, t)) for s in SENSORS} for t in range(n)]
        robots = [{r: self.at(r, t) for r in ROBOTS} for t in range(n)]
        return sensors, robots  # type: ignore[return-value]

    def record(self) -> list[dict[str, object]]:
        return [{"robots": list(rs), "sensors": list(ss), "loop_start": j, "period": q}
                for rs, ss, j, q in self.parts]

    def parts_trace(self, spec: Spec, n: int) -> list[str]:
        sensors, robots = self.steps(n)
        return trace_lines(spec, sensors, [{}] * n, robots, None, parts=self.record())

    def joint(self, spec: Spec) -> list[str]:
        n = self.k + self.length
        sensors, robots = self.steps(n)
        return trace_lines(spec, sensors, [{}] * n, robots, self.k)

    def shortest(self) -> int:
        return max(j + q for *_, j, q in self.parts)


@st.composite
def parts_words(draw: st.DrawFn) -> Parts:
    owner = {c: draw(st.integers(0, 2)) for c in (*ROBOTS, *SENSORS)}
    parts = []
    values: dict[str, tuple[list[object], list[object]]] = {}
    for i in sorted(set(owner.values())):
        rs = tuple(r for r in ROBOTS if owner[r] == i)
        ss = tuple(s for s in SENSORS if owner[s] == i)
        j, q = draw(st.integers(0, 3)), draw(st.integers(1, 4))
        for r in rs:
            pre: list[object] = [draw(st.sampled_from(CELLS)) for _ in range(j)]
            cyc: list[object] = [draw(st.sampled_from(CELLS)) for _ in range(q)]
            if draw(st.booleans()):  # mostly no start violation
                (pre if j else cyc)[0] = STARTS[r]
            values[r] = (pre, cyc)
        for s in ss:
            values[s] = ([draw(st.booleans()) for _ in range(j)],
                         [draw(st.booleans()) for _ in range(q)])
        parts.append((rs, ss, j, q))
    return Parts(parts, values)


def _normalised(v: Violation, word: Parts) -> tuple[object, ...]:
    """Return a finding with its step taken modulo the loop of its robots (from their start)."""
    cycles = [word.of[r] for r in v.robots] + ([word.of[v.sensor]] if v.sensor else [])
    k = max((j for j, _ in cycles), default=0)
    period = math.lcm(1, *(q for _, q in cycles))
    step = v.step if v.step < k else k + (v.step - k) % period
    return v.kind, v.robots, v.sensor, step


def _same(a: Report, b: Report, word: Parts, responses: bool) -> None:
    assert a.verdict == b.verdict
    for qa, qb in zip(a.queries, b.queries, strict=True):
        assert (qa.name, qa.verdict) == (qb.name, qb.verdict)
        if responses:  # the same recorded steps: the same activations and response times
            assert qa.activations == qb.activations, qa.name
            assert dict(qa.response) == dict(qb.response), qa.name
    assert {_normalised(v, word) for v in a.safety} == {_normalised(v, word) for v in b.safety}


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(product_specs(), parts_words(), st.integers(0, 2))
def test_parts_lasso_equals_its_joint_expansion(spec: Spec, word: Parts, extra: int) -> None:
    joint = parse_trace(word.joint(spec), spec)
    short = parse_trace(word.parts_trace(spec, word.shortest() + extra), spec)
    full = parse_trace(word.parts_trace(spec, word.k + word.length), spec)
    assert short.lasso_kind == full.lasso_kind == "parts" and joint.lasso_kind == "joint"
    assert short.loop_start == word.k
    for route in ("own", "spot"):
        b = check(spec, joint, route=route)
        a = check(spec, short, route=route)
        assert a.lasso_kind == "parts" and a.parts == short.parts
        _same(a, b, word, responses=False)
        _same(check(spec, full, route=route), b, word, responses=True)
    assert check(spec, short, route="both").verdict == b.verdict


TWO_PARTS = spec_text(
    {"p": ([(2, 0)], ["r1"]), "q": ([(0, 1)], ["r2"]), "u": ([(2, 1)], ["r3"])},
    [("s1", "G F p"), ("s2", "G F q"), ("s1 & s2", "G F q")])


def _two_part_spec() -> Spec:
    """r1 reads s1 (part 0), r2 reads s2 (part 1); q2 reads both parts."""
    return Spec.from_text(TWO_PARTS, "two.yaml")


def _two_part_word(q1: int, q2: int) -> Parts:
    """Part 0: r1, r3, s1 from step 1 every q1; part 1: r2, s2 from step 0 every q2."""
    walk = [(0, 0), (1, 0), (2, 0), (1, 0)] * q1
    back = [(2, 1), (1, 0), (0, 1), (1, 0)] * q2
    return Parts([(("r1", "r3"), ("s1",), 1, q1), (("r2",), ("s2",), 0, q2)], {
        "r1": ([(0, 0)], walk[:q1]), "r3": ([(0, 0)], [(0, 0)] * q1),
        "s1": ([True], [True] * q1), "r2": ([], back[:q2]), "s2": ([], [True] * q2)})


def test_a_query_over_two_parts_is_decided_on_their_product_or_inconclusive() -> None:
    spec = _two_part_spec()
    word = _two_part_word(4, 4)
    trace = parse_trace(word.parts_trace(spec, word.shortest()), spec)
    rep = check(spec, trace)
    assert [q.loop_length for q in rep.queries] == [4, 4, 4]
    assert rep.verdict == "satisfied" and not rep.safety and rep.exit_code == 0
    # a bound below the parts' lcm: the one query over both parts is not decided, and says why
    word = _two_part_word(4, 6)
    trace = parse_trace(word.parts_trace(spec, word.shortest()), spec)
    assert [q.loop_length for q in check(spec, trace).queries] == [4, 6, 12]
    rep = check(spec, trace, bounds=Bounds(max_loop=8))
    assert [q.verdict for q in rep.queries] == ["satisfied", "satisfied", "inconclusive"]
    assert rep.verdict == "inconclusive" and rep.exit_code == 3
    why = rep.queries[2].explanation or ""
    assert "2 parts" in why and "every 12 steps" in why and "max_loop" in why
    assert any("q2 not decided" in w for w in rep.warnings)


def test_collisions_between_parts_are_found_past_the_recorded_steps() -> None:
    """r1 and r2 meet only at a step the recorded trace does not hold (periods 2 and 3)."""
    spec = _two_part_spec()
    word = Parts([(("r1", "r3"), ("s1",), 0, 2), (("r2",), ("s2",), 0, 3)], {
        "r1": ([], [(0, 0), (1, 0)]), "r3": ([], [(0, 0), (0, 0)]), "s1": ([], [True, True]),
        "r2": ([], [(2, 1), (2, 0), (1, 0)]), "s2": ([], [True, True, True])})
    short = check(spec, parse_trace(word.parts_trace(spec, 3), spec))
    joint = check(spec, parse_trace(word.joint(spec), spec))
    found = [(v.kind, v.step, v.robots) for v in short.safety]
    assert ("collision", 5, ("r1", "r2")) in found and short.exit_code == 1
    assert {_normalised(v, word) for v in short.safety} == \
        {_normalised(v, word) for v in joint.safety}


@pytest.mark.parametrize(("cycle", "breaks"), [
    ([(0, 0), (1, 0), (0, 0), (1, 0)], True),   # r1 never on p: s1 returns unanswered
    ([(0, 0), (1, 0), (2, 0), (1, 0)], False),  # r1 on p while s1 is off
])
def test_the_environment_model_is_checked_on_the_sensor_parts_loop(cycle: list[Cell],
                                                                   breaks: bool) -> None:
    """s1 goes off at phase 2 of its part's loop (from step 1, period 4) and back at the
    loop's wrap, step 5, past the 5 recorded steps, forever: it may return to normal only
    after a response of r1 (its part), found on the parts lasso as on the joint one."""
    spec = Spec.from_text(TWO_PARTS + "environment: {s1: {normal: true, response: "
                                      "[{prop: p, robots: [r1]}]}}\n", "env.yaml")
    word = Parts([(("r1", "r3"), ("s1",), 1, 4), (("r2",), ("s2",), 0, 3)], {
        "r1": ([(0, 0)], cycle), "r3": ([(0, 0)], [(0, 0)] * 4),
        "s1": ([True], [True, True, False, False]),
        "r2": ([], [(2, 1)] * 3), "s2": ([], [True] * 3)})
    assert word.shortest() == 5
    short = check(spec, parse_trace(word.parts_trace(spec, 5), spec))
    joint = check(spec, parse_trace(word.joint(spec), spec))
    found = [(v.kind, v.step, v.sensor) for v in short.environment]
    assert found == ([("environment", 5, "s1")] if breaks else [])
    assert {_normalised(v, word) for v in short.environment} == \
        {_normalised(v, word) for v in joint.environment}
    assert not short.safety and short.exit_code == joint.exit_code


# ------------------------------------------------------------------------- malformed records

def _lines() -> tuple[Spec, list[str]]:
    spec = _two_part_spec()
    word = _two_part_word(4, 4)
    return spec, word.parts_trace(spec, word.shortest())


def _with_parts(lines: list[str], parts: object) -> list[str]:
    return [*lines[:-1], json.dumps({"type": "lasso-parts", "parts": parts})]


GOOD = [{"robots": ["r1", "r3"], "sensors": ["s1"], "loop_start": 1, "period": 4},
        {"robots": ["r2"], "sensors": ["s2"], "loop_start": 0, "period": 4}]


@pytest.mark.parametrize(("parts", "message"), [
    (None, "parts must be a non-empty list"),
    ([], "parts must be a non-empty list"),
    ([GOOD[0], 3], "parts[1] must be an object"),
    ([GOOD[0], {"robots": ["r2"], "sensors": ["s2"], "loop_start": 0}],
     "parts[1]: missing period"),
    ([GOOD[0], {**GOOD[1], "robots": "r2"}], "parts[1]: robots must be a list of names"),
    ([GOOD[0], {**GOOD[1], "robots": ["r2", "r9"]}], "parts[1]: unknown robot r9"),
    ([GOOD[0], {**GOOD[1], "robots": ["r2", "r1"]}], "parts[1]: robot r1 is already in "
                                                     "parts[0] (the parts overlap)"),
    ([GOOD[0], {**GOOD[1], "sensors": ["s2", "s1"]}], "parts[1]: sensor s1 is already in parts[0]"),
    ([GOOD[0], {**GOOD[1], "robots": []}], "parts: robot r2 in no part"),
    ([GOOD[0], {**GOOD[1], "sensors": []}], "parts: sensor s2 in no part"),
    ([GOOD[0], {**GOOD[1], "period": 0}], "parts[1]: period must be an integer >= 1, got 0"),
    ([GOOD[0], {**GOOD[1], "period": -2}], "parts[1]: period must be an integer >= 1, got -2"),
    ([GOOD[0], {**GOOD[1], "period": 2.0}], "parts[1]: period must be an integer >= 1, got 2.0"),
    ([GOOD[0], {**GOOD[1], "loop_start": True}], "parts[1]: loop_start must be an integer >= 0"),
    ([GOOD[0], {**GOOD[1], "loop_start": -1}], "parts[1]: loop_start must be an integer >= 0"),
    ([{**GOOD[0], "period": 5}, GOOD[1]],
     "parts[0]: its loop (steps 1..5, loop_start 1, period 5) runs past the trace's end "
     "(steps 0..4)"),
])
def test_malformed_parts_records_are_located(parts: object, message: str) -> None:
    spec, lines = _lines()
    with pytest.raises(MalformedTrace) as info:
        parse_trace(_with_parts(lines, parts), spec, "t.jsonl")
    assert f"t.jsonl:{len(lines)}: {message}" in str(info.value)
    assert parse_trace(_with_parts(lines, GOOD), spec).lasso_kind == "parts"


def test_steps_that_break_a_part_loop_are_located() -> None:
    spec = _two_part_spec()
    word = _two_part_word(4, 4)
    lines = word.parts_trace(spec, 7)  # steps 0..6; part 1 repeats from step 4 on
    rec = json.loads(lines[6 + 1])
    rec["robots"]["r2"] = [0, 0]
    bad = [*lines[:7], json.dumps(rec), *lines[8:]]
    with pytest.raises(MalformedTrace, match=r"t\.jsonl:8: step 6: the robot r2 differs from "
                                             r"step 2, but parts\[1\] repeats every 4 steps"):
        parse_trace(bad, spec, "t.jsonl")
    rec = json.loads(lines[5 + 1])
    rec["sensors"]["s1"] = False
    bad = [*lines[:6], json.dumps(rec), *lines[7:]]
    with pytest.raises(MalformedTrace, match=r"t\.jsonl:7: step 5: the sensor s1 differs"):
        parse_trace(bad, spec, "t.jsonl")
    with pytest.raises(MalformedTrace, match=r":2: a lasso-parts record must be the last"):
        parse_trace([lines[0], lines[-1], *lines[1:-1]], spec, "t.jsonl")


def test_the_monitor_command_reports_a_parts_lasso(tmp_path: Path) -> None:
    spec_path = tmp_path / "two.yaml"
    spec_path.write_text(TWO_PARTS)
    spec = Spec.from_text(TWO_PARTS, str(spec_path))
    word = _two_part_word(4, 6)
    trace = tmp_path / "t.jsonl"
    trace.write_text("\n".join(word.parts_trace(spec, word.shortest())) + "\n")
    out = subprocess.run([sys.executable, "-m", "monitors", str(trace), "--spec", str(spec_path),
                          "--json"], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    assert data["lasso_kind"] == "parts" and data["verdict"] == "satisfied"
    assert [p["period"] for p in data["parts"]] == [4, 6]
    text = subprocess.run([sys.executable, "-m", "monitors", str(trace), "--spec", str(spec_path)],
                          capture_output=True, text=True, timeout=120)
    assert "parts lasso: 2 parts" in text.stdout, text.stdout


# ---------------------------------------------------------- runs of the simulator (issue 16)

LONG = "tests/data/fuzz_long_loop.yaml"


def test_runs_closed_on_parts_are_judged_like_the_fuzzer_and_the_joint_lasso() -> None:
    """The periodic battery alarm of tests/test_settle.py closes jointly (6,946 steps) and on
    its parts (``prefer_parts``): the monitor reading the parts' trace file gives every query
    the fuzzer's in-memory part verdict and the joint lasso's verdict."""
    import monitors
    from ltlreact.fuzz import judge
    from ltlreact.sim import LoopConfig, Schedule, simulate
    from ltlreact.spec import load_spec

    events = Schedule(({"step": 3, "set": {"low": True}},), repeat=(1, 45))
    spec, mspec = load_spec(LONG), monitors.load_spec(LONG)
    cfg = LoopConfig(steps=500, max_steps=20000, workers=0)
    parts = simulate(spec, events, cfg, prefer_parts=True)
    assert parts.closed_on_parts
    lines = [json.dumps(r, default=list) for r in parts.trace_lines()]
    assert json.loads(lines[-1])["type"] == "lasso-parts"
    trace = monitors.parse_trace(lines, mspec, path="parts.jsonl")
    assert trace.lasso_kind == "parts" and trace.n == len(parts.trace)
    rep = monitors.check(mspec, trace)
    fuzz = judge(mspec, parts)
    assert {q.name: q.verdict for q in rep.queries} == fuzz.queries
    assert rep.verdict == fuzz.verdict == "satisfied" and not rep.safety
    joint = simulate(spec, events, cfg)
    assert joint.loop_start is not None and len(joint.trace) > 4 * len(parts.trace)
    jrep = monitors.check(mspec, monitors.parse_trace(
        [json.dumps(r, default=list) for r in joint.trace_lines()], mspec))
    assert [(q.name, q.verdict) for q in jrep.queries] == \
        [(q.name, q.verdict) for q in rep.queries]


WS40 = "examples/scalability/ws40_8+2.yaml"
WS40_EVENTS = "examples/regressions/ws40_8+2-preempt-periodic-starvation.yaml"


@pytest.mark.slow
@pytest.mark.parametrize(("policy", "code"), [("wait", 0), ("preempt", 1)])
def test_ws40_regression_is_decided_by_the_installed_cli(tmp_path: Path, policy: str,
                                                         code: int) -> None:
    """``ltlreact run`` on the ws40_8+2 starvation regression: ``wait`` closes on its parts'
    lassos and the monitor says satisfied (exit 0, once inconclusive, exit 3); ``preempt``
    starves a patrol (exit 1). Measured 10.9 s and 27.4 s at load 1.5 (nice 10)."""
    exe = ROOT / ".venv" / "bin" / "ltlreact"
    t0 = time.monotonic()
    out = subprocess.run([str(exe), "run", WS40, "--events", WS40_EVENTS, "--policy", policy,
                          "--json", "--out", str(tmp_path / "run")], cwd=ROOT,
                         capture_output=True, text=True, timeout=600)
    took = time.monotonic() - t0
    assert out.returncode == code, (out.stderr[-2000:], took)
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    monitor = json.loads((tmp_path / "run" / "monitor.json").read_text())
    if policy == "wait":
        assert summary["lasso_kind"] == "parts" and monitor["lasso_kind"] == "parts"
        assert monitor["verdict"] == "satisfied" and monitor["safety_ok"]
    else:
        assert monitor["verdict"] == "violated"
