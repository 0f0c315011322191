"""Tests of the benchmark harness (ltlreact.bench, ``ltlreact bench``) and its benchmarks."""

from __future__ import annotations

import io
import json
import shutil
from pathlib import Path

import pytest

from ltlreact.bench import (
    Case,
    ProgressEvent,
    discover,
    load_benchmark,
    mean_sd,
    run_limited,
    run_suite,
    write_json_atomic,
)
from ltlreact.cli.bench_cmd import ProgressBar
from ltlreact.cli.main import main
from ltlreact.errors import LtlreactError

ROOT = Path(__file__).resolve().parent.parent
BENCH = ROOT / "benchmarks"

TOY = '''
from ltlreact.bench import Case

NAME = "toy"
DESCRIPTION = "a toy benchmark"


def cases(quick):
    return [Case(f"c{i}", {"i": i}, seed=10 + i) for i in range(3 if quick else 4)]


def run_case(case, ctx):
    i = case.params["i"]
    if i == 1:
        raise ValueError("case one fails")
    if i == 3:
        raise KeyboardInterrupt
    return {"square": i * i}


def summarize(records, quick):
    return {"squares": [r["result"]["square"] for r in records]}
'''


@pytest.fixture
def toy_dir(tmp_path: Path) -> Path:
    d = tmp_path / "benchmarks"
    d.mkdir()
    shutil.copy(BENCH / "_machine.py", d / "_machine.py")
    (d / "toy.py").write_text(TOY, encoding="utf-8")
    (d / "_helper.py").write_text("NAME = 'hidden'\ndef run_case(c, x): pass\n",
                                  encoding="utf-8")
    (d / "script.py").write_text("print('not a harness benchmark')\n", encoding="utf-8")
    return d


def _read(path: Path) -> dict:
    return json.loads(path.read_text(encoding="utf-8"))


def test_discover_finds_harness_files_only(toy_dir: Path) -> None:
    assert discover(toy_dir) == {"toy": toy_dir / "toy.py"}
    assert {"table3", "grouping", "baseline"} <= set(discover(BENCH))


def test_suite_writes_complete_json_with_machine_versions_seeds(toy_dir: Path,
                                                                tmp_path: Path) -> None:
    events: list[ProgressEvent] = []
    [path] = run_suite(["toy"], tmp_path / "out", quick=True, bench_dir=toy_dir,
                       progress=events.append)
    doc = _read(path)
    assert doc["format"] == "ltlreact-bench" and doc["benchmark"] == "toy"
    assert doc["status"] == "errors" and doc["errors"] == 1
    assert doc["machine"]["cores"] >= 1 and doc["machine"]["cpu"]
    assert doc["versions"]["python"] and "spot" in doc["versions"]
    assert doc["seeds"] == [10, 11, 12]
    assert [c["status"] for c in doc["cases"]] == ["ok", "error", "ok"]
    assert "case one fails" in doc["cases"][1]["error"]
    assert doc["summary"] == {"squares": [0, 4]}
    assert [e.phase for e in events].count("done") == 3 and events[-1].phase == "end"
    assert not [p for p in path.parent.iterdir() if p.name.endswith(".tmp")]


def test_interrupted_suite_keeps_finished_cases(toy_dir: Path, tmp_path: Path) -> None:
    with pytest.raises(KeyboardInterrupt):
        run_suite(["toy"], tmp_path / "out", quick=False, bench_dir=toy_dir)
    doc = _read(tmp_path / "out" / "toy.json")
    assert doc["status"] == "interrupted"
    assert [c["id"] for c in doc["cases"]] == ["c0", "c1", "c2"]
    assert doc["cases_total"] == 4


def test_unknown_benchmark_is_a_located_error(toy_dir: Path, tmp_path: Path) -> None:
    with pytest.raises(LtlreactError) as exc:
        run_suite(["nope"], tmp_path, bench_dir=toy_dir)
    assert "toy" in str(exc.value)
    with pytest.raises(LtlreactError):
        load_benchmark(toy_dir / "script.py")


def test_write_json_atomic_refuses_nan_and_keeps_old_file(tmp_path: Path) -> None:
    p = write_json_atomic(tmp_path / "x.json", {"a": (1, 2), "b": float("nan")})
    assert _read(p) == {"a": [1, 2], "b": None}
    with pytest.raises(TypeError):
        write_json_atomic(p, {"bad": object()})
    assert _read(p) == {"a": [1, 2], "b": None}
    assert sorted(x.name for x in tmp_path.iterdir()) == ["x.json"]


def _allocate(mb: int) -> int:
    return len(bytearray(mb << 20))


def _fail() -> None:
    raise ValueError("boom")


def test_run_limited_reports_each_outcome() -> None:
    assert run_limited(_allocate, 1, timeout_s=30, memory_mb=256).value == 1 << 20
    assert run_limited(_allocate, 4096, timeout_s=30, memory_mb=128).status == "memory"
    got = run_limited(_fail, timeout_s=30, memory_mb=128)
    assert got.status == "error" and "boom" in (got.error or "")
    with pytest.raises(LtlreactError):
        run_limited(_fail, timeout_s=0, memory_mb=128)


def test_case_and_stats_validate() -> None:
    with pytest.raises(LtlreactError):
        Case("")
    with pytest.raises(LtlreactError):
        Case("x", seed=True)  # type: ignore[arg-type]
    assert mean_sd([2, 4]) == {"mean": 3.0, "sd": 1.414214, "n": 2}


def test_progress_bar_writes_one_line_per_case_off_a_terminal() -> None:
    buf = io.StringIO()
    bar = ProgressBar(buf, width=4)
    bar(ProgressEvent("t", 0, 2, "a", "start"))
    bar(ProgressEvent("t", 0, 2, "a", "done", status="ok"))
    bar(ProgressEvent("t", 2, 2, "", "end", status="complete", seconds=1.0,
                      path=Path("t.json")))
    lines = buf.getvalue().splitlines()
    assert lines[0].startswith("[##..] 1/2 t a")
    assert lines[1].startswith("[####] 2/2 t: complete")


def test_naive_product_agrees_with_exact_and_fast_is_never_dearer() -> None:
    from ltlreact.planner import PlannerCache, plan

    bl = load_benchmark(BENCH / "baseline.py").module
    for n, k in ((4, 1), (3, 2)):
        robots, formula = bl.grid_patrol(n, k)
        naive = bl.naive_plan(robots, formula)
        exact = plan(robots, formula, engine="exact", cache=PlannerCache())
        fast = plan(robots, formula, engine="fast", cache=PlannerCache())
        assert naive["cost_suffix"] == exact.cost_suffix
        assert naive["cost_prefix_textbook"] >= exact.cost_prefix or \
            naive["cost_suffix"] < exact.cost_suffix
        assert fast.cost_suffix <= exact.cost_suffix
        assert naive["product_states"] <= naive["joint_states"] * naive["buchi_states"]


def test_table3_response_times_read_the_answering_plan() -> None:
    t3 = load_benchmark(BENCH / "table3.py").module
    from ltlreact.bench import load_row
    from ltlreact.problem import problem_from_spec

    problem = problem_from_spec(load_row("ws20_4+1"))
    events = [{"step": 10, "type": "event", "set": {"b1_1": False}}]
    planning = [
        {"step": 1, "requested": 0, "group": "omega1", "outcome": "planned", "planning_s": 0.5},
        {"step": 31, "requested": 30, "group": "omega1", "outcome": "planned",
         "planning_s": 0.25},
    ]
    [rt] = t3.response_times(problem, events, planning)
    assert rt["answered"] and rt["rt_steps"] == 21
    assert rt["rt_s"] == pytest.approx(20 * t3.STEP_S + 0.25)
    assert t3.response_times(problem, events, planning[:1])[0]["answered"] is False
    # with the trace: the change must alter a condition of the group to be answered by it
    normal = dict(problem.sensors)
    low = {**normal, "b1_1": False}
    trace = [{"sensors": normal}] * 10 + [{"sensors": low}]
    [rt] = t3.response_times(problem, events, planning, trace)
    assert [g["group"] for g in rt["groups"]] == ["omega1"] and rt["rt_steps"] == 21
    [rt] = t3.response_times(problem, events, planning, [{"sensors": normal}] * 11)
    assert rt["changes_nothing"] and "rt_s" not in rt


def test_quick_suite_through_the_cli(tmp_path: Path, capsys: pytest.CaptureFixture[str]
                                     ) -> None:
    code = main(["bench", "table3", "grouping", "baseline", "--quick", "--out",
                 str(tmp_path), "--no-progress"])
    assert code == 0, capsys.readouterr().err
    for name in ("table3", "grouping", "baseline"):
        doc = _read(tmp_path / f"{name}.json")
        assert doc["status"] == "complete" and doc["quick"] is True
        assert doc["cases"] and all(c["status"] == "ok" for c in doc["cases"])
        assert doc["summary"] and "error" not in doc["summary"]
    t3 = _read(tmp_path / "table3.json")["summary"]["rows"][0]
    assert t3["row"] == "ws20_4+1" and t3["wait"]["runs"] == 1
    assert t3["preempt"]["rt_steps"]["mean"] == 1.0  # preempt answers at the event
    gr = _read(tmp_path / "grouping.json")["summary"]["rows"][0]
    assert gr["plan"]["grouped_status"] == "ok"
    bl = _read(tmp_path / "baseline.json")["summary"]
    assert bl["exact_equals_naive"] and bl["fast_never_dearer"]


def test_bench_cli_lists_and_requires_out(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["bench", "--list"]) == 0
    assert "table3" in capsys.readouterr().out
    assert main(["bench", "table3"]) == 2
