"""The monitor's command line follows docs/cli.md.

Exit codes 0 satisfied, 1 violated or a robot-side safety violation, 2
malformed input, 3 inconclusive, 4 internal error; environment findings are
listed apart and do not change the code; a closed stdout ends quietly.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from monitors import spot_route
from monitors.check import check
from monitors.cli import main, render
from monitors.spec import Cell, Spec
from monitors.trace import parse_trace
from monitors.tracefile import trace_lines, write_trace

ROOT = Path(__file__).resolve().parent.parent

SPEC = """workspace: {grid: {size: [3, 2]}}
robots: {r1: {start: [0, 0]}, r2: {start: [0, 1]}}
propositions:
  p: {cells: [[2, 0]], robots: [r1]}
  g: {cells: [[0, 0]], robots: [r1]}
sensors: {b: true}
queries: [{name: q1, when: b, then: F p}]
environment: {b: {normal: true, response: [{prop: g, stay: 2}]}}
"""
TOUR = [(0, 0), (1, 0), (2, 0), (1, 0)]  # r1 visits p, r2 stays at its start


def lines(spec: Spec, *, r1: list[Cell] = TOUR, r2: list[Cell] | None = None,
          b: list[bool] | None = None, loop: int | None = 1) -> list[str]:
    n = len(r1)
    r2 = r2 or [(0, 1)] * n
    b = b or [True] * n
    return trace_lines(spec, [{"b": v} for v in b], [{}] * n,
                       [{"r1": c, "r2": d} for c, d in zip(r1, r2, strict=True)], loop)


@pytest.fixture()
def files(tmp_path: Path) -> tuple[Path, Spec]:
    sp = tmp_path / "spec.yaml"
    sp.write_text(SPEC)
    return sp, Spec.from_text(SPEC, str(sp))


def cli(tmp_path: Path, sp: Path, trace: list[str], *flags: str) -> int:
    tr = tmp_path / "trace.jsonl"
    write_trace(tr, trace)
    return main([str(tr), "--spec", str(sp), *flags])


def test_exit_codes_0_1_2_3(files, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    sp, spec = files
    assert cli(tmp_path, sp, lines(spec)) == 0
    assert cli(tmp_path, sp, lines(spec, r1=[(0, 0), (1, 0)], loop=0)) == 1  # p never visited
    assert cli(tmp_path, sp, lines(spec)[:-1] + ['{"type": "lasso"']) == 2
    assert cli(tmp_path, sp, lines(spec, loop=None)) == 3  # finite: inconclusive
    out = capsys.readouterr().out
    assert "Phi: INCONCLUSIVE" in out


def test_robot_collision_exits_1_even_when_phi_holds(files, tmp_path: Path,
                                                     capsys: pytest.CaptureFixture[str]) -> None:
    sp, spec = files
    r2 = [(0, 1), (1, 1), (1, 1), (1, 0)]  # on [1, 0] with r1 at step 3
    rep = check(spec, parse_trace(lines(spec, r2=r2), spec))
    assert rep.verdict == "satisfied" and [v.kind for v in rep.safety] == ["collision"]
    assert rep.environment == () and rep.exit_code == 1
    assert cli(tmp_path, sp, lines(spec, r2=r2)) == 1
    out = capsys.readouterr().out
    assert "safety: 1 violation(s)" in out and "environment: ok" in out


def test_environment_break_is_listed_apart_and_keeps_the_exit_code(
        files, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    sp, spec = files
    b = [True, False, True, True]  # b comes back at step 2 without its response (g twice)
    rep = check(spec, parse_trace(lines(spec, b=b), spec))
    assert rep.verdict == "satisfied" and rep.safety == ()
    assert [(v.kind, v.step, v.sensor) for v in rep.environment] == [("environment", 2, "b")]
    assert rep.exit_code == 0
    assert cli(tmp_path, sp, lines(spec, b=b)) == 0
    out = capsys.readouterr().out
    assert "safety: ok" in out
    assert "environment: 1 assumption break(s)" in out and "step 2: environment: " in out
    assert cli(tmp_path, sp, lines(spec, b=b), "--json") == 0
    data = json.loads(capsys.readouterr().out)
    assert data["safety"] == [] and data["safety_ok"] is True and data["exit_code"] == 0
    assert [v["kind"] for v in data["environment"]] == ["environment"]
    # a robot fault and an environment break together: 1, each in its own list
    r2 = [(0, 1), (1, 1), (1, 1), (1, 0)]
    rep = check(spec, parse_trace(lines(spec, b=b, r2=r2), spec))
    assert [v.kind for v in rep.safety] == ["collision"] and len(rep.environment) == 1
    assert rep.exit_code == 1
    text = render(rep)
    assert "safety: 1 violation(s)" in text and "environment: 1 assumption break(s)" in text


def test_route_disagreement_exits_4(files, tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                    capsys: pytest.CaptureFixture[str]) -> None:
    sp, spec = files
    monkeypatch.setattr(spot_route, "satisfies", lambda f, word, **kw: False)
    # without a time bound the Spot route runs in this process, where the patch is
    assert cli(tmp_path, sp, lines(spec), "--route-timeout", "spot=none") == 4
    err = capsys.readouterr().err
    assert "monitor: INTERNAL ERROR: " in err and "Traceback" not in err


def _closed_stdout(cmd: list[str]) -> subprocess.CompletedProcess[str]:
    """Run ``cmd`` with a stdout pipe whose read end is closed before it writes."""
    proc = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)
    assert proc.stdout is not None
    proc.stdout.close()  # the child is still importing: its first write meets a closed pipe
    _, err = proc.communicate(timeout=120)
    return subprocess.CompletedProcess(cmd, proc.returncode, "", err)


@pytest.mark.parametrize("prog", [["-m", "monitors"], ["-m", "ltlreact", "monitor"]],
                         ids=["python -m monitors", "ltlreact monitor"])
@pytest.mark.parametrize("json_flag", [[], ["--json"]], ids=["text", "json"])
def test_closed_stdout_ends_quietly(files, tmp_path: Path, prog: list[str],
                                    json_flag: list[str]) -> None:
    sp, spec = files
    tr = tmp_path / "trace.jsonl"
    write_trace(tr, lines(spec, r1=[(0, 0), (1, 0)], loop=0))  # violated: exit 1 if read
    res = _closed_stdout([sys.executable, *prog, str(tr), "--spec", str(sp), *json_flag])
    assert "Traceback" not in res.stderr and "BrokenPipeError" not in res.stderr, res.stderr
    assert res.returncode == 0  # docs/cli.md: a closed pipe ends the command quietly with 0


def test_pipe_into_head_1(files, tmp_path: Path) -> None:
    sp, spec = files
    tr = tmp_path / "trace.jsonl"
    write_trace(tr, lines(spec))
    # head -1 takes the line echoed first and exits before the monitor writes anything
    res = subprocess.run(["sh", "-c", '{ echo first; exec "$@"; } | head -1', "sh",
                          sys.executable, "-m", "monitors", str(tr), "--spec", str(sp),
                          "--json"], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert res.stdout == "first\n"
    assert "Traceback" not in res.stderr and "Broken pipe" not in res.stderr, res.stderr


def test_unknown_flag_exits_2_with_did_you_mean(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as info:
        main(["trace.jsonl", "--spec", "spec.yaml", "--jsno"])
    assert info.value.code == 2
    err = capsys.readouterr().err
    assert "unrecognized arguments: --jsno" in err and "did you mean --json?" in err
