"""Malformed traces and specs: a clear error with the line at fault, never a traceback."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from monitors.cli import main
from monitors.errors import MalformedSpec, MalformedTrace
from monitors.spec import Spec
from monitors.trace import parse_trace
from monitors.tracefile import trace_lines, write_trace

SPEC = """workspace: {grid: {size: [3, 1]}}
robots: {r1: {start: [0, 0]}}
propositions: {p: {cells: [[2, 0]], robots: [r1]}}
sensors: {b: true}
queries: [{name: q1, when: b, then: F p}]
"""


@pytest.fixture()
def spec() -> Spec:
    return Spec.from_text(SPEC)


def good(spec: Spec) -> list[str]:
    cells = [(0, 0), (1, 0), (2, 0), (1, 0)]
    return trace_lines(spec, [{"b": True}] * 4, [{}] * 4, [{"r1": c} for c in cells], 1)


def edit(lines: list[str], i: int, **changes: object) -> list[str]:
    rec = json.loads(lines[i])
    for k, v in changes.items():
        if v is None:
            rec.pop(k, None)
        else:
            rec[k] = v
    return lines[:i] + [json.dumps(rec)] + lines[i + 1:]


CASES = [
    ("missing robots", lambda ls: edit(ls, 2, robots=None), 3, "missing field 'robots'"),
    ("missing sensor", lambda ls: edit(ls, 2, sensors={}), 3, "sensors: missing b"),
    ("unknown robot in step", lambda ls: edit(ls, 2, robots={"r1": [0, 0], "r9": [1, 0]}), 3,
     "unknown r9"),
    ("unknown robot in header", lambda ls: edit(ls, 0, robots=["r1", "r9"]), 1, "unknown robot r9"),
    ("sensor not boolean", lambda ls: edit(ls, 3, sensors={"b": 1}), 4, "expected true or false"),
    ("cell wrong type", lambda ls: edit(ls, 2, robots={"r1": "a"}), 3, "cell of 2 integers"),
    ("cell wrong length", lambda ls: edit(ls, 2, robots={"r1": [0, 0, 0]}), 3, "2 integers"),
    ("t out of order", lambda ls: edit(ls, 2, t=5), 3, "expected t = 1"),
    ("t is a string", lambda ls: edit(ls, 1, t="0"), 2, "expected t = 0"),
    # 3.0 == 3 and True == 1 in Python, but neither is a JSON integer
    ("t is a float", lambda ls: edit(ls, 3, t=2.0), 4, "t must be a JSON integer"),
    ("t is a float at 0", lambda ls: edit(ls, 1, t=0.0), 2, "got 0.0"),
    ("t is true", lambda ls: edit(ls, 2, t=True), 3, "got true"),
    ("t is false", lambda ls: edit(ls, 1, t=False), 2, "got false"),
    ("t missing", lambda ls: edit(ls, 2, t=None), 3, "got no t"),
    ("loop out of range", lambda ls: edit(ls, 5, loop_start=4), 6, "out of range"),
    ("loop negative", lambda ls: edit(ls, 5, loop_start=-1), 6, "out of range"),
    ("loop not int", lambda ls: edit(ls, 5, loop_start="1"), 6, "must be an integer"),
    ("truncated last line", lambda ls: ls[:-1] + [ls[-1][:12]], 6, "truncated"),
    ("truncated step", lambda ls: ls[:3] + [ls[3][:20]], 4, "truncated"),
    ("lasso in the middle", lambda ls: ls[:2] + [ls[-1]] + ls[2:-1], 3, "must be the last"),
    ("no header", lambda ls: ls[1:], 1, "type 'header'"),
    ("wrong format", lambda ls: edit(ls, 0, format="csv"), 1, "format must be"),
    ("wrong version", lambda ls: edit(ls, 0, version=2), 1, "unsupported version"),
    ("version a float", lambda ls: edit(ls, 0, version=1.0), 1, "unsupported version 1.0"),
    ("version true", lambda ls: edit(ls, 0, version=True), 1, "unsupported version true"),
    ("loop_start a float", lambda ls: edit(ls, 5, loop_start=1.0), 6, "must be an integer"),
    ("not an object", lambda ls: ls[:2] + ["[1, 2]"] + ls[3:], 3, "JSON object"),
    ("no steps", lambda ls: ls[:1], 2, "no step record"),
    ("empty", lambda ls: [], 1, "empty"),
]


@pytest.mark.parametrize("name, mutate, line, text", CASES, ids=[c[0] for c in CASES])
def test_malformed_trace_names_the_line(spec: Spec, name: str, mutate, line: int,
                                        text: str) -> None:
    with pytest.raises(MalformedTrace) as info:
        parse_trace(mutate(good(spec)), spec, "t.jsonl")
    assert info.value.line == line
    assert text in str(info.value)
    assert str(info.value).startswith(f"t.jsonl:{line}: ")


def test_extra_keys_are_ignored(spec: Spec) -> None:
    lines = edit(good(spec), 2, note="hello", cost=3)
    assert parse_trace(lines, spec).n == 4


def test_cli_reports_malformed_without_traceback(spec: Spec, tmp_path: Path,
                                                 capsys: pytest.CaptureFixture[str]) -> None:
    sp = tmp_path / "spec.yaml"
    sp.write_text(SPEC)
    lines = good(Spec.from_text(SPEC, str(sp)))
    tr = tmp_path / "t.jsonl"
    write_trace(tr, lines[:-1] + [lines[-1][:10]])
    assert main([str(tr), "--spec", str(sp)]) == 2
    err = capsys.readouterr().err
    assert f"{tr}:6:" in err and "Traceback" not in err
    assert main([str(tmp_path / "missing.jsonl"), "--spec", str(sp)]) == 2
    bad = tmp_path / "bad.yaml"
    bad.write_text(SPEC.replace("then: F p", "then: 'F (p'"))
    assert main([str(tr), "--spec", str(bad)]) == 2
    assert "queries[0].then" in capsys.readouterr().err


@pytest.mark.parametrize("text, key", [
    (SPEC.replace("robots: [r1]", "robots: [r7]"), "propositions.p.robots[0]"),
    (SPEC.replace("size: [3, 1]", "size: [3]"), "workspace.grid.size"),
    (SPEC.replace("when: b", "when: F b"), "queries[0].when"),
    (SPEC.replace("when: b", "when: zz"), "queries[0].when"),
    (SPEC.replace("start: [0, 0]", "start: [5, 0]"), "robots.r1.start"),
    ("- a\n- b\n", "(top level)"),
])
def test_malformed_spec_names_the_key(text: str, key: str) -> None:
    with pytest.raises(MalformedSpec) as info:
        Spec.from_text(text)
    assert info.value.path == key


@pytest.mark.parametrize("t", [2.0, True, "2"])
def test_cli_float_or_bool_step_is_a_located_input_error(tmp_path: Path, t: object,
                                                         capsys: pytest.CaptureFixture[str]
                                                         ) -> None:
    sp = tmp_path / "spec.yaml"
    sp.write_text(SPEC)
    tr = tmp_path / "t.jsonl"
    write_trace(tr, edit(good(Spec.from_text(SPEC, str(sp))), 3, t=t))
    assert main([str(tr), "--spec", str(sp)]) == 2
    err = capsys.readouterr().err
    assert f"{tr}:4: t must be a JSON integer (expected t = 2), got {json.dumps(t)}" in err
    assert "Traceback" not in err
