"""``ltlreact report`` on a run whose trace closes with a product lasso.

The surveillance example settles into a product lasso (robot cycles of 1, 30
and 14 steps from step 102): the report reads the ``lasso-product`` record,
says in its tables and timeline that the trace is a product lasso, with the
loop start and every robot's period, and exits 0.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from ltlreact.cli.main import main
from ltlreact.errors import ReportInputError
from ltlreact.report import load_run
from ltlreact.report.figures import timeline
from ltlreact.sim import LoopConfig, simulate
from ltlreact.spec import load_events, load_spec

ROOT = Path(__file__).resolve().parents[1]
SPEC = ROOT / "examples" / "surveillance" / "spec.yaml"


def _run(out: Path, product: bool) -> Path:
    spec = load_spec(SPEC)
    events = load_events(spec.events_path, spec)
    simulate(spec, events, LoopConfig(steps=1000, seed=0, workers=0,
                                      product_lasso=product)).write(out)
    return out


@pytest.fixture(scope="module")
def product_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return _run(tmp_path_factory.mktemp("product") / "run", True)


def test_a_product_run_is_read(product_run: Path) -> None:
    summary = json.loads((product_run / "summary.json").read_text())
    assert summary["lasso_kind"] == "product"
    run = load_run(product_run)
    assert run.lasso_kind == "product" and run.loop_start == summary["loop_start"]
    assert dict(run.periods or {}) == summary["lasso_periods"]
    assert len(run.steps) == summary["steps"]
    text = run.lasso_text()
    assert text.startswith(f"a product lasso from step {run.loop_start}: each robot repeats")
    for r, p in summary["lasso_periods"].items():
        assert f"{r} {p}" in text
    legend = [t.get_text() for t in timeline(run).legends[0].get_texts()]
    assert f"product lasso from t = {run.loop_start}" in legend


def test_report_of_a_product_run(product_run: Path, tmp_path: Path) -> None:
    out = tmp_path / "report"
    assert main(["report", str(product_run), "--out", str(out)]) == 0
    md = (out / "report.md").read_text()
    run = load_run(product_run)
    k, periods = run.loop_start, dict(run.periods or {})
    assert re.search(rf"^\| run \| .* \| {k} \(product\) \| ok \|$", md, re.M)
    assert f"a product lasso from step {k}" in md
    assert f"| period from step {k} |" in md
    assert f"Product lasso of run: from step {k} on each robot repeats its own cycle" in md
    for r, p in periods.items():
        assert re.search(rf"^\| {r} \| omega\d+ \| {p} \|$", md, re.M), r
    assert "Phi is **SATISFIED**" in md
    assert (out / "figures" / "run-timeline.png").is_file()
    assert "product lasso" in (out / "report.html").read_text()


def test_a_joint_run_still_reads_as_a_lasso(tmp_path: Path) -> None:
    run = load_run(_run(tmp_path / "joint", False))
    assert run.lasso_kind == "joint" and run.periods is None
    assert run.lasso_text() == (f"a lasso: the loop starts at step {run.loop_start} (loop "
                                f"length {len(run.steps) - run.loop_start} steps)")


def test_malformed_periods_are_located(product_run: Path, tmp_path: Path) -> None:
    bad = tmp_path / "bad"
    bad.mkdir()
    for f in product_run.iterdir():
        (bad / f.name).write_bytes(f.read_bytes())
    lines = (bad / "trace.jsonl").read_text().splitlines()
    record = json.loads(lines[-1])
    lines[-1] = json.dumps({**record, "periods": {r: 0 for r in record["periods"]}})
    (bad / "trace.jsonl").write_text("\n".join(lines) + "\n")
    with pytest.raises(ReportInputError, match="periods") as info:
        load_run(bad)
    where = info.value.location
    assert where is not None and where.line == len(lines)
    assert where.file == str(bad / "trace.jsonl")
