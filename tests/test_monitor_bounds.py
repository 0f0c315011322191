"""Per-route bounds: a route past its time or size bound is "not finished", never run on.

The verdict then comes from the route that finished (marked as such); with
neither, the verdict is inconclusive (exit 3) with both reasons. A Spot
route with a time bound runs in a child process, which is killed at the
deadline and reaped: no process outlives the check.
"""

from __future__ import annotations

import json
import os
import time
from pathlib import Path

import pytest

from monitors.bounds import Bounds, NotFinished
from monitors.check import check
from monitors.cli import main
from monitors.errors import MonitorError
from monitors.lasso import Word, evaluate
from monitors.ltl import parse
from monitors.routes import PARENT_ENV
from monitors.spec import Spec
from monitors.trace import parse_trace
from monitors.tracefile import trace_lines, write_trace

SPEC = """workspace: {grid: {size: [3, 2]}}
robots: {r1: {start: [0, 0]}, r2: {start: [0, 1]}}
propositions:
  p: {cells: [[2, 0]], robots: [r1]}
  q: {cells: [[2, 1]], robots: [r2]}
sensors: {b: true}
queries:
  - {name: q1, when: b, then: F p}
  - {name: q2, when: b, then: F q}
"""
TOUR = [(0, 0), (1, 0), (2, 0), (1, 0)]  # r1 visits p; r2 stays at its start, never at q


def spec_and_lines(r2: list[tuple[int, int]] | None = None) -> tuple[Spec, list[str]]:
    spec = Spec.from_text(SPEC, "bounds.yaml")
    r2 = r2 or [(0, 1)] * len(TOUR)
    return spec, trace_lines(spec, [{"b": True}] * len(TOUR), [{}] * len(TOUR),
                             [{"r1": c, "r2": d} for c, d in zip(TOUR, r2, strict=True)], 1)


def workers_of_this_process(parent: int | None = None) -> list[int]:
    """Return the pids of live Spot workers started by this process (or ``parent``)."""
    me = str(os.getpid() if parent is None else parent)
    found = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            env = (entry / "environ").read_bytes().split(b"\0")
            cmd = (entry / "cmdline").read_bytes()
        except OSError:  # gone, or not ours
            continue
        if b"monitors.spot_worker" in cmd and f"{PARENT_ENV}={me}".encode() in env:
            found.append(int(entry.name))
    return found


def test_a_spot_route_past_a_tiny_bound_is_not_finished_and_own_gives_the_verdict() -> None:
    spec, lines = spec_and_lines()
    trace = parse_trace(lines, spec)
    rep = check(spec, trace, bounds=Bounds(timeout_s={"spot": 0.01, "own": None}))
    spot, own = rep.route_status["spot"], rep.route_status["own"]
    assert spot.status == "not finished" and spot.bound_s == 0.01
    assert spot.reason is not None and "0.01 s" in spot.reason
    assert own.finished and own.decided == own.total == 3  # q1, q2 and Phi
    # q2 fails (r2 never reaches q): violated, from the own route alone
    assert rep.verdict == "violated" and rep.verdict_from == "own" and rep.exit_code == 1
    assert [(q.verdict, q.verdict_from) for q in rep.queries] == [
        ("satisfied", "own"), ("violated", "own")]
    data = rep.as_dict()
    assert data["route_status"]["spot"]["status"] == "not finished"
    assert data["verdict_from"] == "own"
    assert any("spot route did not finish" in w for w in rep.warnings)
    assert workers_of_this_process() == []


def test_the_killed_worker_leaves_no_process(tmp_path: Path) -> None:
    # a bound the worker cannot meet (it is still importing Spot), many times over
    spec, lines = spec_and_lines()
    trace = parse_trace(lines, spec)
    for bound in (0.05, 0.1, 0.2):
        rep = check(spec, trace, bounds=Bounds(timeout_s={"spot": bound, "own": None}))
        assert rep.route_status["spot"].status in ("not finished", "finished")
        assert workers_of_this_process() == []


def test_with_a_time_bound_both_routes_finish_and_agree() -> None:
    spec, lines = spec_and_lines(r2=[(0, 1), (1, 1), (2, 1), (1, 1)])
    rep = check(spec, parse_trace(lines, spec), bounds=Bounds.uniform(60.0))
    assert rep.route_status["spot"].finished and rep.route_status["own"].finished
    assert rep.verdict == "satisfied" and rep.verdict_from == "both" and rep.exit_code == 0
    assert all(q.verdict_from == "both" for q in rep.queries)
    assert workers_of_this_process() == []


def test_neither_route_finishing_is_inconclusive_with_both_reasons() -> None:
    spec, lines = spec_and_lines()
    rep = check(spec, parse_trace(lines, spec),
                bounds=Bounds(timeout_s={"spot": 0.01, "own": None}, max_own_cells=1))
    assert rep.verdict == "inconclusive" and rep.verdict_from is None and rep.exit_code == 3
    assert [q.verdict for q in rep.queries] == ["inconclusive", "inconclusive"]
    reasons = {r: rep.route_status[r].reason or "" for r in ("spot", "own")}
    assert "0.01 s" in reasons["spot"] and "over the bound of 1" in reasons["own"]
    # activations are still counted; response times need the own route
    assert rep.queries[0].activations == 1
    assert rep.queries[0].response["answered"] is None


def test_spots_size_bound_stops_the_route_in_process() -> None:
    spec, lines = spec_and_lines()
    rep = check(spec, parse_trace(lines, spec), bounds=Bounds(max_product_states=1))
    spot = rep.route_status["spot"]
    assert spot.status == "not finished" and spot.bound_s is None
    assert spot.reason is not None and "over the bound of 1" in spot.reason
    assert rep.verdict == "violated" and rep.verdict_from == "own"


def test_the_own_route_stops_at_its_deadline() -> None:
    w = Word.from_letters([{"a"}, set()], 0, ["a"])
    f = parse("G F a")
    with pytest.raises(NotFinished, match="time bound"):
        evaluate(f, w, deadline=time.monotonic() - 1)
    assert bool(evaluate(f, w, deadline=time.monotonic() + 60)[f][0])


def test_bounds_are_validated() -> None:
    with pytest.raises(MonitorError, match="positive number"):
        Bounds(timeout_s={"spot": 0.0})
    with pytest.raises(MonitorError, match="unknown route"):
        Bounds(timeout_s={"spott": 1.0})
    with pytest.raises(MonitorError, match="max_own_cells"):
        Bounds(max_own_cells=0)
    with pytest.raises(MonitorError, match="unknown route"):
        Bounds.parse_timeouts(["spot=1", "tableau=2"])
    with pytest.raises(MonitorError, match="positive number"):
        Bounds.parse_timeouts(["nan"])


def cli(tmp_path: Path, lines: list[str], *flags: str) -> int:
    sp, tr = tmp_path / "spec.yaml", tmp_path / "trace.jsonl"
    sp.write_text(SPEC)  # the bytes the lines' header hash was taken of
    write_trace(tr, lines)
    return main([str(tr), "--spec", str(sp), *flags])


def test_cli_route_timeout(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    _, lines = spec_and_lines()
    # Spot cannot start within 10 ms: the own route's verdict, marked, exit 1 (violated)
    assert cli(tmp_path, lines, "--route-timeout", "spot=0.01", "--json") == 1
    data = json.loads(capsys.readouterr().out)
    assert data["route_status"]["spot"]["status"] == "not finished"
    assert data["route_status"]["own"]["status"] == "finished"
    assert data["verdict"] == "violated" and data["verdict_from"] == "own"
    assert cli(tmp_path, lines, "--route-timeout", "spot=0.01") == 1
    out = capsys.readouterr().out
    assert "verdict from own" in out and "route spot: NOT FINISHED" in out
    assert cli(tmp_path, lines, "--routes", "own", "--json") == 1  # --routes: --route
    data = json.loads(capsys.readouterr().out)
    assert data["routes"] == ["own"] and data["route_status"]["spot"]["status"] == "not run"
    # neither route within its bound: inconclusive, exit 3, both reasons
    assert cli(tmp_path, lines, "--route-timeout", "1e-9", "--json") == 3
    data = json.loads(capsys.readouterr().out)
    assert data["verdict"] == "inconclusive"
    assert all(data["route_status"][r]["status"] == "not finished" for r in ("spot", "own"))
    assert all(data["route_status"][r]["reason"] for r in ("spot", "own"))
    # a bad bound is a usage error with the fix
    assert cli(tmp_path, lines, "--route-timeout", "soon") == 2
    assert "expected a positive number" in capsys.readouterr().err
    assert workers_of_this_process() == []


def test_the_scanner_sees_a_live_worker() -> None:
    import subprocess
    import sys

    from monitors.routes import _child_env

    proc = subprocess.Popen([sys.executable, "-m", "monitors.spot_worker"],
                            stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                            stderr=subprocess.DEVNULL, env=_child_env())
    try:
        deadline = time.monotonic() + 30
        while proc.pid not in workers_of_this_process() and time.monotonic() < deadline:
            time.sleep(0.01)
        assert proc.pid in workers_of_this_process()
    finally:
        assert proc.stdin is not None
        proc.stdin.close()  # no jobs: it reports the failure and ends
        out = proc.stdout.read() if proc.stdout is not None else b""
        proc.wait(timeout=30)
    assert b'"error"' in out and proc.returncode == 1
    assert proc.pid not in workers_of_this_process()


def test_the_run_report_says_which_route_did_not_finish() -> None:
    from ltlreact.report.render import _route_bounds_text

    spec, lines = spec_and_lines()
    rep = check(spec, parse_trace(lines, spec),
                bounds=Bounds(timeout_s={"spot": 0.01, "own": None}))
    text = _route_bounds_text(rep.as_dict())
    assert "the spot route did not finish within its bound of 0.01 s" in text
    assert "the verdict comes from the own route" in text
    both = check(spec, parse_trace(lines, spec))
    assert _route_bounds_text(both.as_dict()) == ""


HARD_JOB = """
import numpy as np
from monitors.bounds import Bounds
from monitors.lasso import Word
from monitors.ltl import parse
from monitors.routes import Job, run_spot
rng = np.random.default_rng(1)
k = 8
atoms = ["b"] + [f"u{i}" for i in range(k)] + [f"v{i}" for i in range(k)]
vals = {a: rng.random(600) < 0.3 for a in atoms}
vals["b"] = np.ones(600, dtype=bool)
# one call into Spot's C++ of over a minute (the automaton of the whole negation, with X)
f = parse("G(b -> F(" + " & ".join(f"(u{i} U X v{i})" for i in range(k)) + "))")
job = Job(Word(600, 300, vals), (f,))
"""
HARD_SPOT = HARD_JOB + """
run_spot([job], Bounds.uniform(600.0), method="whole")
"""


def test_a_worker_dies_with_its_parent() -> None:
    import signal
    import subprocess
    import sys

    parent = subprocess.Popen([sys.executable, "-c", HARD_SPOT], stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 60
        while not workers_of_this_process(parent.pid) and time.monotonic() < deadline:
            time.sleep(0.02)
        workers = workers_of_this_process(parent.pid)
        assert len(workers) == 1, "the parent started no Spot worker"
        # let it get past its start (which checks the parent itself) into Spot's C++
        ticks = os.sysconf("SC_CLK_TCK")
        while time.monotonic() < deadline:
            fields = Path(f"/proc/{workers[0]}/stat").read_text().split(") ")[-1].split()
            if (int(fields[11]) + int(fields[12])) / ticks > 0.8:  # utime + stime
                break
            time.sleep(0.05)
        parent.send_signal(signal.SIGKILL)
        parent.wait(timeout=30)
        deadline = time.monotonic() + 30
        while Path(f"/proc/{workers[0]}").exists() and time.monotonic() < deadline:
            time.sleep(0.02)
        state = Path(f"/proc/{workers[0]}/stat")
        gone = not state.exists() or state.read_text().split(") ")[-1].startswith("Z")
        assert gone, "the Spot worker outlived its parent"
    finally:
        if parent.poll() is None:
            parent.kill()
            parent.wait()


def test_a_worker_past_its_bound_is_killed_inside_spot() -> None:
    from monitors.routes import Job, run_spot

    space: dict[str, object] = {}
    exec(HARD_JOB, space)
    job = space["job"]
    assert isinstance(job, Job)
    t0 = time.monotonic()
    verdicts, status = run_spot([job], Bounds(timeout_s={"spot": 2.0}), method="whole")
    took = time.monotonic() - t0
    assert verdicts == {} and status.status == "not finished" and status.bound_s == 2.0
    assert "within its bound of 2 s" in (status.reason or "")
    assert took < 30  # killed at the bound, not after Spot's minute
    assert workers_of_this_process() == []


def test_a_worker_past_its_memory_bound_is_not_finished() -> None:
    spec, lines = spec_and_lines()
    rep = check(spec, parse_trace(lines, spec),
                bounds=Bounds(timeout_s={"spot": 60.0, "own": None}, worker_memory_mb=1))
    spot = rep.route_status["spot"]
    assert spot.status == "not finished", spot
    assert "MemoryError" in (spot.reason or "") or "bad_alloc" in (spot.reason or "")
    assert rep.verdict == "violated" and rep.verdict_from == "own"
    assert workers_of_this_process() == []


FINITE_CASES = [
    ((("true", "F a"), ("true", "G !a")), "violated"),  # GF a & FG !a
    ((("b | !b", "F a & G !a"), ("b", "F c")), "violated"),
    ((("true", "F a"), ("b", "G !a")), "inconclusive"),
    ((("b & !b", "F a"), ("d", "a | !a")), "satisfied"),
]


@pytest.mark.parametrize(("queries", "verdict"), FINITE_CASES)
def test_a_finite_trace_under_bounds_has_the_unbounded_verdicts(queries, verdict) -> None:
    from test_monitor_finite import finite_lines, spec_with

    spec = spec_with(*queries)
    trace = parse_trace(finite_lines(spec), spec)
    free = check(spec, trace)
    bounded = check(spec, trace, bounds=Bounds.uniform(60.0))
    assert free.verdict == bounded.verdict == verdict
    assert [q.verdict for q in free.queries] == [q.verdict for q in bounded.queries]
    assert free.explanation == bounded.explanation
    assert bounded.verdict_from == "both"
    assert all(bounded.route_status[r].finished for r in ("spot", "own"))
    # Spot cut off: the own tableau decides alone
    alone = check(spec, trace, bounds=Bounds(timeout_s={"spot": 0.01, "own": 60.0}))
    assert alone.route_status["spot"].status == "not finished"
    assert alone.verdict == verdict and alone.verdict_from == "own"
    assert workers_of_this_process() == []


def test_a_finite_trace_neither_route_decides_is_inconclusive() -> None:
    from test_monitor_finite import finite_lines, spec_with

    spec = spec_with(("true", "F a"), ("true", "G !a"))  # violated when decided
    rep = check(spec, parse_trace(finite_lines(spec), spec),
                bounds=Bounds(timeout_s={"spot": 0.01, "own": 1e-9}))
    assert rep.verdict == "inconclusive" and rep.exit_code == 3 and rep.verdict_from is None
    assert all(rep.route_status[r].status == "not finished" for r in ("spot", "own"))
    assert "time bound" in (rep.route_status["own"].reason or "")
