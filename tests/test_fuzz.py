"""The fuzzing campaign and ``ltlreact fuzz``: small budgets, counterexamples, a broken planner."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

import monitors
from ltlreact.cli.main import main
from ltlreact.fuzz import FuzzConfig, run_campaign, worker_seed
from ltlreact.planner import plan as real_plan
from ltlreact.spec import load_event_file, load_spec

TINY = "tests/data/fuzz_tiny.yaml"
SURV = "examples/surveillance/spec.yaml"


def test_clean_spec_campaign_passes_and_writes_results(tmp_path: Path) -> None:
    out = tmp_path / "c"
    code = main(["fuzz", TINY, "--examples", "12", "--seed", "3", "--out", str(out),
                 "--no-progress"])
    summary = json.loads((out / "summary.json").read_text())
    # docs/cli.md: 3 when some example found no lasso within the horizon, else 0
    assert code == (3 if summary["verdicts"].get("inconclusive") else 0)
    assert summary["examples"] == 12 and summary["counterexample"] is None
    assert summary["verdicts"].get("violated", 0) == 0
    assert len(list((out / "results").glob("*.json"))) == 12
    assert (out / "hypothesis").is_dir()
    assert not (out / "counterexample.yaml").exists()


def test_jobs_two_runs_the_whole_budget_with_distinct_seeds(tmp_path: Path) -> None:
    res = run_campaign(FuzzConfig(spec=TINY, out=str(tmp_path), examples=14, jobs=2,
                                  schedules="periodic", policy="preempt"))
    assert res.examples == 14 and res.exit_code == 0
    # two chunks (10 and 4 examples), seeded as a cluster's chunks 0 and 1
    assert sorted(w["seed"] for w in res.workers) == sorted(worker_seed(0, i) for i in (0, 1))


def test_the_pool_draws_the_cluster_chunks_examples(tmp_path: Path) -> None:
    """--jobs 2 runs the chunks a Dask cluster would run: the same examples, chunk by chunk."""
    from ltlreact.fuzz.cluster import bundle, run_chunk

    cfg = FuzzConfig(spec=TINY, out=str(tmp_path / "pool"), examples=14, jobs=2,
                     schedules="both", keep_going=True)
    run_campaign(cfg)
    pool = {}
    for p in sorted((tmp_path / "pool" / "results").glob("*.json")):
        r = json.loads(p.read_text())
        pool.setdefault(r["worker"], []).append(r["schedule"])
    chunked = {i: [r["schedule"] for r in run_chunk(cfg, bundle(TINY), i, b, 1, {})["records"]]
               for i, b in enumerate((10, 4))}
    assert pool == chunked


def test_same_seed_same_examples(tmp_path: Path) -> None:
    def scheds(d: Path) -> list:
        run_campaign(FuzzConfig(spec=TINY, out=str(d), examples=6, seed=11))
        return [json.loads(p.read_text())["schedule"]
                for p in sorted((d / "results").glob("*.json"))]
    assert scheds(tmp_path / "a") == scheds(tmp_path / "b")


def _wrong_suffix(robots, formula, **kw):
    """A broken planner: the response target p2 is replaced by p1 (a wrong suffix)."""
    return real_plan(robots, formula.replace("p2", "p1"), **kw)


def test_broken_planner_is_caught_and_shrunk(tmp_path: Path) -> None:
    res = run_campaign(FuzzConfig(spec=TINY, out=str(tmp_path), examples=60,
                                  schedules="finite"), plan_fn=_wrong_suffix)
    assert res.exit_code == 1
    cex = res.counterexample
    assert cex is not None and any("respond violated" in f for f in cex["failures"])
    ef = load_event_file(tmp_path / "counterexample.yaml", load_spec(TINY))
    # shrunk: one event, the alarm, at the first step
    assert [(e.step, e.set) for e in ef.events] == [(1, {"alarm": True})]
    assert (tmp_path / "counterexample" / "trace.jsonl").exists()
    # a rerun tries the saved failure first: it fails on its first example
    again = run_campaign(FuzzConfig(spec=TINY, out=str(tmp_path), examples=60,
                                    schedules="finite"), plan_fn=_wrong_suffix)
    first = json.loads((tmp_path / "results" / "r2-w0-g000001.json").read_text())
    assert again.exit_code == 1 and first["failures"]


def test_counterexample_replays_with_simulate(tmp_path: Path) -> None:
    from ltlreact.sim import LoopConfig, simulate
    out = tmp_path / "f"
    res = run_campaign(FuzzConfig(spec=TINY, out=str(out), examples=60, schedules="finite"),
                       plan_fn=_wrong_suffix)
    assert res.exit_code == 1
    spec = load_spec(TINY)
    replay = simulate(spec, load_event_file(out / "counterexample.yaml", spec).events,
                      LoopConfig(steps=500), plan_fn=_wrong_suffix)
    saved = [json.loads(x) for x in (out / "counterexample" / "trace.jsonl").open()]
    replayed = [json.loads(json.dumps(r, default=list)) for r in replay.trace_lines()]
    assert saved[1:] == replayed[1:]
    assert monitors.check_files(out / "counterexample" / "trace.jsonl", TINY).verdict \
        == "violated"


@pytest.mark.parametrize("policy", ["wait", "preempt"])
def test_surveillance_campaign_finds_no_counterexample(tmp_path: Path, policy: str) -> None:
    # once the swap deadlock of docs/findings.md (the dispatcher now routes robots of one
    # group past each other); the budget is small here, docs/findings.md has the big runs
    out = tmp_path / "f"
    code = main(["fuzz", SURV, "--examples", "15", "--schedules", "finite", "--policy", policy,
                 "--out", str(out), "--no-progress"])
    summary = json.loads((out / "summary.json").read_text())
    assert code == 0 and summary["counterexample"] is None, summary
    assert summary["verdicts"].get("violated", 0) == 0


def test_interrupt_keeps_database_and_finished_results(tmp_path: Path) -> None:
    seen = []

    def stop(rec: dict) -> None:
        seen.append(rec)
        if len(seen) == 3:
            raise KeyboardInterrupt

    res = run_campaign(FuzzConfig(spec=TINY, out=str(tmp_path), examples=50), progress=stop)
    assert res.interrupted and res.exit_code == 130 and res.examples == 3
    assert json.loads((tmp_path / "summary.json").read_text())["interrupted"] is True
    assert (tmp_path / "hypothesis").is_dir()


def test_bad_config_is_an_error() -> None:
    from ltlreact.errors import LtlreactError
    with pytest.raises(LtlreactError, match="schedule class"):
        FuzzConfig(spec=TINY, out="x", schedules="sometimes")
