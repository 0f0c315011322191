"""``ltlreact simulate`` and ``ltlreact run`` from the command line."""

from __future__ import annotations

import json
from pathlib import Path

from ltlreact.cli.main import main

ROOT = Path(__file__).resolve().parents[1]
SURV = ROOT / "examples" / "surveillance" / "spec.yaml"


def test_simulate_writes_a_monitorable_run(tmp_path, capsys) -> None:
    out = tmp_path / "run"
    assert main(["simulate", str(SURV), "--events", "random:0.02", "--seed", "5",
                 "--steps", "300", "--workers", "0", "--out", str(out)]) == 0
    assert "steps" in capsys.readouterr().out
    summary = json.loads((out / "summary.json").read_text())
    # past --steps 300 only to close the lasso, which the plans say happens within --max-steps
    assert summary["seed"] == 5 and (summary["steps"] <= 300 or summary["lasso"])
    assert summary["lasso"]
    from monitors.check import check_files
    report = check_files(out / "trace.jsonl", SURV, route="own")
    assert report.verdict == "satisfied"
    assert not [v for v in report.safety if v.kind not in ("environment", "location")]


def test_run_checks_simulates_monitors_and_summarises(tmp_path, capsys) -> None:
    out = tmp_path / "r"
    code = main(["run", str(SURV), "--out", str(out), "--workers", "2", "--policy", "preempt"])
    text = capsys.readouterr().out
    assert code == 0, text
    assert "Phi SATISFIED" in text and "phi3: satisfied" in text and str(out) in text
    assert json.loads((out / "monitor.json").read_text())["verdict"] == "satisfied"
    assert (out / "planning.jsonl").read_text().count("\n") >= 4


def test_simulate_rejects_a_bad_rate(tmp_path, capsys) -> None:
    code = main(["simulate", str(SURV), "--events", "random:x", "--out", str(tmp_path)])
    assert code == 2 and "RATE" in capsys.readouterr().err


def test_run_bounds_the_monitor_routes(tmp_path, capsys) -> None:
    """``run`` bounds each verdict route as ``monitor`` does: a Spot route past a tiny
    bound is 'not finished', said so in the summary, and the verdict is the own route's."""
    out = tmp_path / "b"
    code = main(["run", str(SURV), "--out", str(out), "--workers", "0",
                 "--route-timeout", "spot=0.001"])
    text = capsys.readouterr().out
    assert code == 0, text
    doc = json.loads((out / "monitor.json").read_text())
    assert doc["verdict"] == "satisfied" and doc["verdict_from"] == "own"
    assert doc["route_status"]["spot"]["status"] == "not finished"
    assert doc["route_status"]["own"]["status"] == "finished"
    assert "route spot: did not finish within its bound of 0.001 s" in text
    assert "the verdict comes from own" in text


def test_run_rejects_a_bad_route_timeout_before_simulating(tmp_path, capsys) -> None:
    out = tmp_path / "x"
    assert main(["run", str(SURV), "--out", str(out), "--route-timeout", "soon"]) == 2
    err = capsys.readouterr().err
    assert "--route-timeout soon" in err and "hint:" in err
    assert not (out / "trace.jsonl").exists()


def _ws20_periodic(tmp_path: Path) -> Path:
    """Write the periodic ws20_4+1 schedule of tests/test_settle.py, which closes on 5 parts."""
    import yaml
    from test_settle import WS20_PERIODIC

    start, period = WS20_PERIODIC["repeat"]
    path = tmp_path / "events.yaml"
    path.write_text(yaml.safe_dump({"events": WS20_PERIODIC["events"],
                                    "repeat": {"start": start, "period": period}}))
    return path


def test_run_and_simulate_say_the_run_closed_on_its_parts(tmp_path, capsys) -> None:
    """A run closed on its parts' lassos: ``run`` says so and the monitor decides it from the
    trace's lasso-parts record (exit 0, not 3); ``simulate`` says so and exits 0."""
    spec = ROOT / "examples" / "scalability" / "ws20_4+1.yaml"
    events = _ws20_periodic(tmp_path)
    out = tmp_path / "r"
    code = main(["run", str(spec), "--events", str(events), "--steps", "500", "--workers", "0",
                 "--out", str(out)])
    text = capsys.readouterr().out
    assert code == 0, text
    assert "closed on 5 parts' lassos from step" in text and "finite" not in text
    assert "Phi SATISFIED" in text
    monitor = json.loads((out / "monitor.json").read_text())
    assert monitor["lasso_kind"] == "parts" and len(monitor["parts"]) == 5
    last = json.loads((out / "trace.jsonl").read_text().splitlines()[-1])
    assert last["type"] == "lasso-parts"
    report = (out / "report" / "report.md").read_text()
    assert "closed on 5 parts' own lassos" in report and "finite (no repetition" not in report
    assert "Parts of " in report     # the table of each part's robots, loop start and period
    sim = tmp_path / "s"
    assert main(["simulate", str(spec), "--events", str(events), "--steps", "500",
                 "--workers", "0", "--out", str(sim)]) == 0
    text = capsys.readouterr().out
    assert "closed on 5 parts' lassos" in text and "finite trace" not in text
