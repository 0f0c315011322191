"""Tests of ``ltlreact report``: every format for both paper examples, content checked.

The run directories are made once per module by the closed loop on the
bundled event files; the report is built once with every format. The tests
compare the report's tables with numbers computed here from the raw run
files and from the independent monitor, parse the HTML and the SVG, read the
PNG and PDF sizes, and check the LaTeX tables' rows.
"""

from __future__ import annotations

import base64
import json
import re
import shutil
from html.parser import HTMLParser
from pathlib import Path
from typing import Any

import pytest
from PIL import Image

import monitors
from ltlreact.cli.main import main
from ltlreact.errors import ReportInputError
from ltlreact.report import build_report, classify, load_run
from ltlreact.report.metrics import _replay, activations, stats
from ltlreact.sim import LoopConfig, simulate
from ltlreact.spec import load_events, load_spec

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ("surveillance", "warehouse")


def _make_run(name: str, out: Path) -> Path:
    spec = load_spec(ROOT / "examples" / name / "spec.yaml")
    events = load_events(spec.events_path, spec)
    simulate(spec, events, LoopConfig(steps=1000, seed=0, workers=0)).write(out)
    return out


@pytest.fixture(scope="module")
def runs(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    base = tmp_path_factory.mktemp("runs")
    return {name: _make_run(name, base / name) for name in EXAMPLES}


@pytest.fixture(scope="module")
def bench(tmp_path_factory: pytest.TempPathFactory) -> Path:
    d = tmp_path_factory.mktemp("bench")
    (d / "plan_scalability.json").write_text(json.dumps({
        "benchmark": "plan_scalability", "machine": {"cpu": "test", "cores": 2},
        "rows": [{"row": "ws20_4+1", "total_cold_s_median": 0.25, "total_warm_s_median": 0.04},
                 {"row": "ws40_8+2", "total_cold_s_median": 0.5}]}))
    return d


@pytest.fixture(scope="module")
def report(runs: dict[str, Path], bench: Path, tmp_path_factory: pytest.TempPathFactory
           ) -> Any:
    out = tmp_path_factory.mktemp("report")
    return build_report([runs["surveillance"], runs["warehouse"], bench], out,
                        formats=("md", "html", "tex", "pdf", "png", "svg"))


def _md_table(text: str, caption_start: str) -> list[list[str]]:
    """Return the body rows of the Markdown table after the caption starting so."""
    lines = text.splitlines()
    i = next(k for k, ln in enumerate(lines) if ln.startswith(f"*{caption_start}"))
    rows = []
    for ln in lines[i + 4:]:
        if not ln.startswith("|"):
            break
        rows.append([c.strip().replace("\\|", "|")
                     for c in re.split(r"(?<!\\)\|", ln.strip())[1:-1]])
    return rows


def test_every_format_written(report: Any) -> None:
    names = {p.relative_to(report.out).as_posix() for p in report.files}
    for base in ("report.md", "report.html", "report.tex", "report.json"):
        assert base in names
    for run in EXAMPLES:
        for fig in ("timeline", "epochs"):
            for ext in ("png", "svg", "pdf"):
                assert f"figures/{run}-{fig}.{ext}" in names
        assert f"tables/{run}-queries.tex" in names
        assert f"inputs/{run}-events.yaml" in names
    assert "tables/table3.tex" in names and "tables/table3-paper.tex" in names
    assert all(p.stat().st_size > 0 for p in report.files)
    assert report.file("report.md") == report.out / "report.md"
    with pytest.raises(ReportInputError, match="was not written"):
        report.file("report.docx")


@pytest.mark.parametrize("run", EXAMPLES)
def test_figures_have_the_expected_size(report: Any, run: str) -> None:
    for fig in ("timeline", "epochs"):
        png = report.out / "figures" / f"{run}-{fig}.png"
        with Image.open(png) as im:
            w, h = im.size
        assert w == 1050          # 7.0 in (a full text width) at 150 dpi
        assert 300 < h < 3000
        assert png.stat().st_size < 400_000
        svg = (report.out / "figures" / f"{run}-{fig}.svg").read_text()
        assert re.search(r'width="504(\.0+)?pt"', svg)     # 7 in in points
        pdf = (report.out / "figures" / f"{run}-{fig}.pdf").read_bytes()
        assert pdf.startswith(b"%PDF")
        box = re.search(rb"/MediaBox \[ *0 0 ([0-9.]+) ([0-9.]+) *\]", pdf)
        assert box is not None and abs(float(box.group(1)) - 504) < 1
        assert abs(float(box.group(2)) - h * 72 / 150) < 2


@pytest.mark.parametrize("run", EXAMPLES)
def test_query_table_holds_the_runs_numbers(report: Any, runs: dict[str, Path],
                                            run: str) -> None:
    md = (report.out / "report.md").read_text()
    rows = {r[0]: r for r in _md_table(md, f"Per-query results of {run}")}
    spec_path = ROOT / "examples" / run / "spec.yaml"
    mon = monitors.check_files(runs[run] / "trace.jsonl", spec_path, route="own")
    planning = [json.loads(ln) for ln in (runs[run] / "planning.jsonl").read_text().splitlines()]
    assert set(rows) == {q.name for q in mon.queries}
    for q in mon.queries:
        row = rows[q.name]
        assert row[4] == str(q.activations)
        assert row[5] == q.verdict
        r = q.response
        want = "-" if r["min"] is None else \
            " / ".join(str(int(r[k])) if float(r[k]).is_integer() else f"{float(r[k]):.1f}"
                       for k in ("min", "median", "max"))
        assert row[6] == want
        served = [p for p in planning if p.get("outcome") == "planned"
                  and q.name in p.get("active", ())]
        assert row[8] == str(len(served))
    assert "**SATISFIED**" in md.split(f"## Run {run}")[1].split("### Queries")[0]


def test_plan_response_time_counts_steps_to_the_serving_plan(runs: dict[str, Path]) -> None:
    rd = load_run(runs["surveillance"])
    from ltlreact.report.metrics import monitor_result, query_rows

    row = next(r for r in query_rows(rd, monitor_result(rd)) if r.name == "phi3")
    act = activations(rd, rd.spec.query("phi3").psi)
    planning = [json.loads(ln) for ln in (runs["surveillance"] / "planning.jsonl")
                .read_text().splitlines()]
    first = min(p["step"] for p in planning
                if "phi3" in p.get("active", ()) and p["step"] >= act[0])
    assert row.plan_response["min"] == first - act[0]
    assert row.plan_response["min"] > 0     # the wait for the running suffix loop


def test_html_parses_and_is_self_contained(report: Any) -> None:
    class P(HTMLParser):
        def __init__(self) -> None:
            super().__init__()
            self.stack: list[str] = []
            self.imgs: list[str] = []
            self.tables = 0
            self.external: list[str] = []

        def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
            a = dict(attrs)
            if tag == "img":
                self.imgs.append(a.get("src") or "")
                return
            if tag in ("link", "script") or (tag == "a" and a.get("href", "").startswith("http")):
                self.external.append(tag)
            if tag not in ("meta",):
                self.stack.append(tag)
            if tag == "table":
                self.tables += 1

        def handle_endtag(self, tag: str) -> None:
            assert self.stack and self.stack[-1] == tag, (tag, self.stack[-3:])
            self.stack.pop()

    p = P()
    p.feed((report.out / "report.html").read_text())
    p.close()
    assert p.stack == []
    assert not p.external
    # 2 runs x (timeline, epochs), and the benchmark's figure (planning time against robots)
    assert len(p.imgs) == 5 == len(report.data["figures"])
    for src in p.imgs:
        head, data = src.split(",", 1)
        assert head == "data:image/png;base64"
        assert base64.b64decode(data)[:8] == b"\x89PNG\r\n\x1a\n"
    assert p.tables >= 10


@pytest.mark.parametrize("run", EXAMPLES)
def test_latex_query_table_has_one_row_per_query(report: Any, run: str) -> None:
    tex = (report.out / "tables" / f"{run}-queries.tex").read_text()
    for cmd in (r"\toprule", r"\midrule", r"\bottomrule", r"\begin{tabular}"):
        assert cmd in tex
    body = tex.split(r"\midrule")[1].split(r"\bottomrule")[0].strip().splitlines()
    names = [q.name for q in load_spec(ROOT / "examples" / run / "spec.yaml").queries]
    assert [ln.split(" & ")[0] for ln in body] == names
    assert all(ln.endswith(r"\\") for ln in body)


def test_table3_rows(report: Any, runs: dict[str, Path]) -> None:
    tex = (report.out / "tables" / "table3.tex").read_text()
    body = tex.split(r"\midrule")[1].split(r"\bottomrule")[0].strip().splitlines()
    assert len(body) == 2                       # one row per spec
    assert any(ln.startswith("11 $\\times$ 11 & 2 + 1 & 4 & 11 &") for ln in body)
    summary = json.loads((runs["surveillance"] / "summary.json").read_text())
    surv = next(ln for ln in body if ln.startswith("11"))
    assert f"{summary['planning_s']['total']:.3f} $\\pm$ 0.000" in surv
    paper = (report.out / "tables" / "table3-paper.tex").read_text()
    assert paper.count(r"\\") - 1 == 5 and "15.26 $\\pm$ 4.35" in paper
    planning = (report.out / "tables" / "table3-planning.tex").read_text()
    assert "20 $\\times$ 20 & 4 + 1 & 9 & 31 & 0.250 & 0.040 & 0.12 $\\pm$ 0.01" in planning


def test_reproducibility_block(report: Any, runs: dict[str, Path]) -> None:
    md = (report.out / "report.md").read_text()
    repro = md.split("## Reproducibility")[1]
    for key in ("python", "spot", "ltlreact", "matplotlib", "numpy"):
        assert f"| {key} |" in repro
    sha = json.loads((runs["surveillance"] / "summary.json").read_text())["spec_sha256"]
    assert sha in repro
    assert "ltlreact simulate" in repro and "ltlreact report" in repro


def test_saved_events_regenerate_the_same_trace(report: Any, runs: dict[str, Path],
                                                tmp_path: Path) -> None:
    spec = load_spec(ROOT / "examples" / "surveillance" / "spec.yaml")
    events = load_events(report.out / "inputs" / "surveillance-events.yaml", spec)
    simulate(spec, events, LoopConfig(steps=1000, seed=0, workers=0)).write(tmp_path)
    assert (tmp_path / "trace.jsonl").read_text() == \
        (runs["surveillance"] / "trace.jsonl").read_text()


def test_cli_report_and_errors(runs: dict[str, Path], tmp_path: Path,
                               capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "r"
    assert main(["report", str(runs["warehouse"]), "--out", str(out), "--formats", "md"]) == 0
    assert "report.md" in capsys.readouterr().out
    assert (out / "report.md").is_file() and not (out / "report.html").exists()
    assert main(["report", str(runs["warehouse"]), "--out", str(out), "--formats", "doc"]) == 2
    assert "unknown format doc" in capsys.readouterr().err
    assert main(["report", str(tmp_path), "--out", str(out)]) == 2
    assert "neither a run" in capsys.readouterr().err


def test_broken_inputs_are_located(runs: dict[str, Path], tmp_path: Path) -> None:
    bad = tmp_path / "bad"
    shutil.copytree(runs["surveillance"], bad)
    lines = (bad / "planning.jsonl").read_text().splitlines()
    lines[1] = lines[1][:-1]
    (bad / "planning.jsonl").write_text("\n".join(lines) + "\n")
    with pytest.raises(ReportInputError) as exc:
        load_run(bad)
    assert exc.value.location is not None and exc.value.location.line == 2
    (bad / "planning.jsonl").write_text((runs["surveillance"] / "planning.jsonl").read_text())
    summary = json.loads((runs["surveillance"] / "summary.json").read_text())
    (bad / "summary.json").write_text(json.dumps({**summary, "spec": "nowhere/spec.yaml"}))
    with pytest.raises(ReportInputError, match="does not exist") as gone:
        load_run(bad)
    assert "nowhere/spec.yaml" in str(gone.value)
    assert classify(runs["surveillance"]) == "run"


def _run_in(tmp_path: Path) -> tuple[Path, Path]:
    """Return a spec copied to ``tmp_path`` and a run of it on its bundled events."""
    src = ROOT / "examples" / "surveillance"
    spec = tmp_path / "spec.yaml"
    spec.write_text((src / "spec.yaml").read_text())
    (tmp_path / "events.yaml").write_text((src / "events.yaml").read_text())
    run = tmp_path / "run"
    assert main(["simulate", str(spec), "--out", str(run), "--workers", "0"]) == 0
    return spec, run


def test_a_comment_added_to_the_spec_still_reports(tmp_path: Path,
                                                   capsys: pytest.CaptureFixture[str]) -> None:
    spec, run = _run_in(tmp_path)
    spec.write_text(spec.read_text() + "# a comment added after the run\n")
    capsys.readouterr()
    out = tmp_path / "out"
    assert main(["report", str(run), "--out", str(out), "--formats", "md"]) == 0
    captured = capsys.readouterr()
    assert "not found" not in captured.err and "does not exist" not in captured.err
    assert f"warning: run: the spec {spec} has changed since the run" in captured.err
    md = (out / "report.md").read_text()
    assert "**Warning**: the spec" in md and "it agrees with everything the run recorded" in md
    assert "**SATISFIED**" in md
    rd = load_run(run)
    assert rd.spec_path == spec and rd.spec_mismatch and len(rd.warnings) == 1


def test_a_spec_whose_content_changed_is_an_error_naming_both_files(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    spec, run = _run_in(tmp_path)
    spec.write_text(spec.read_text().replace('then: "F p10"', 'then: "F p10 & F p5"'))
    capsys.readouterr()
    assert main(["report", str(run), "--out", str(tmp_path / "out"), "--formats", "md"]) == 2
    err = capsys.readouterr().err
    assert "not found" not in err
    assert str(spec) in err and str(run / "summary.json") in err
    assert "group omega2 planned Phi_redc 'FG(Fp10)', the spec gives 'FG(" in err, err
    assert "--spec FILE" in err and "ltlreact simulate" in err
    # a spec with other robots or starts is refused the same way
    spec.write_text(spec.read_text().replace("start: p8,", "start: [0, 0],"))
    with pytest.raises(ReportInputError, match="robot r1 starts at"):
        load_run(run)


def test_fuzz_campaign_with_counterexample(runs: dict[str, Path], tmp_path: Path) -> None:
    camp = tmp_path / "campaign"          # the layout of ltlreact fuzz --out (docs/fuzzing.md)
    camp.mkdir()
    (camp / "summary.json").write_text(json.dumps({
        "config": {"spec": "examples/surveillance/spec.yaml", "policy": "wait", "steps": 500,
                   "seed": 3},
        "examples": 40, "verdicts": {"satisfied": 39, "violated": 1},
        "counterexample": {"failures": ["phi1 violated: p1 is never visited in the loop"]}}))
    (camp / "counterexample.yaml").write_text("events: []\n")
    shutil.copytree(runs["surveillance"], camp / "counterexample")
    shutil.copytree(runs["warehouse"], camp / "workers" / "w0" / "counterexample")
    assert classify(camp) == "fuzz"
    res = build_report([camp], tmp_path / "out", formats=("md", "png"))
    md = (tmp_path / "out" / "report.md").read_text()
    assert "## Fuzz campaign campaign" in md and "| examples | 40 |" in md
    assert "| verdicts.violated | 1 |" in md
    assert "Counterexample failure: phi1 violated: p1 is never visited" in md
    assert "figures/counterexample-timeline.png" in md
    assert (tmp_path / "out" / "figures" / "counterexample-timeline.png").stat().st_size > 1000
    assert res.data["fuzz"][0]["counterexamples"] == [str(camp / "counterexample")]
    assert f"--events {camp / 'counterexample.yaml'}" in md


def test_replay_splits_prefix_and_suffix() -> None:
    seq = [(0, 0), (1, 0), (2, 0), (2, 1)]          # prefix (0,0),(1,0); suffix (2,0),(2,1)
    cells = [(0, 0), (0, 0), (1, 0), (2, 0), (2, 1), (2, 0), (2, 1)]   # waits one step first
    assert _replay(seq, 2, cells) == ["prefix", "prefix", "prefix", "suffix", "suffix",
                                      "suffix", "suffix"]


def test_stats() -> None:
    s = stats([4, 1, 7])
    assert (s["min"], s["median"], s["max"], s["mean"]) == (1, 4, 7, 4.0)
    assert s["sd"] == pytest.approx(3.0)


def test_run_job_ends_with_the_report(runs: dict[str, Path], tmp_path: Path) -> None:
    import argparse

    from ltlreact.cli.run_cmd import STAGES, Job, stage_report

    assert STAGES[-1] is stage_report
    out = tmp_path / "run"
    shutil.copytree(runs["surveillance"], out)
    job = Job(args=argparse.Namespace(), spec_path=ROOT / "examples/surveillance/spec.yaml",
              out=out)
    stage_report(job)
    assert job.lines == [f"report: {out / 'report' / 'report.html'} (and report.md, figures/)"]
    md = (out / "report" / "report.md").read_text()
    assert "## Run run: persistent-surveillance" in md
    assert (out / "report" / "figures" / "run-timeline.png").stat().st_size > 1000


@pytest.mark.slow
def test_ltlreact_run_prints_where_the_report_is(tmp_path: Path,
                                                 capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "job"
    code = main(["run", str(ROOT / "examples/surveillance/spec.yaml"), "--out", str(out),
                 "--workers", "0", "--route", "own"])
    assert code == 0
    assert f"report: {out / 'report' / 'report.html'}" in capsys.readouterr().out
    assert (out / "report" / "report.html").stat().st_size > 10_000


def test_overview_at_the_top(report: Any, runs: dict[str, Path]) -> None:
    md = (report.out / "report.md").read_text()
    rows = {r[0]: r for r in _md_table(md, "Overview")}
    assert set(rows) == set(EXAMPLES)
    assert md.index("*Overview") < md.index("## Run ")
    for run in EXAMPLES:
        mon = monitors.check_files(runs[run] / "trace.jsonl",
                                   ROOT / "examples" / run / "spec.yaml", route="own")
        ok = sum(q.verdict == "satisfied" for q in mon.queries)
        assert rows[run][2] == mon.verdict.upper()
        assert rows[run][3] == f"{ok} of {len(mon.queries)} satisfied"
        assert rows[run][4] == str(mon.steps)


def test_roadmap_workspace(tmp_path: Path) -> None:
    spec = tmp_path / "spec.yaml"
    spec.write_text("""\
version: 1
name: roadmap
workspace:
  graph:
    nodes: [dock, a, b, c]
    edges: [[dock, a, 2], [a, b, 1], [b, c, 1], [c, dock, 2]]
robots:
  r1: {start: dock}
propositions:
  pa: {cells: [a], robots: [r1]}
  pc: {cells: [c], robots: [r1]}
  home: {cells: [dock], robots: [r1]}
sensors:
  low: false
queries:
  - {name: patrol, when: "!low", then: "F pa & F pc"}
  - {name: charge, when: "low", then: "F home"}
""")
    simulate(load_spec(spec), [], LoopConfig(steps=200, workers=0)).write(tmp_path / "run")
    res = build_report([tmp_path / "run"], tmp_path / "out", formats=("md", "png", "tex"),
                       spec=spec)
    md = (tmp_path / "out" / "report.md").read_text()
    rows = {r[0]: r for r in _md_table(md, "Per-query results of run")}
    assert rows["patrol"][4] == "1" and rows["patrol"][5] == "satisfied"
    assert rows["charge"][4] == "0"
    with Image.open(tmp_path / "out" / "figures" / "run-epochs.png") as im:
        assert im.size[0] == 525              # one panel: one column, 3.5 in at 150 dpi
    assert res.data["runs"]["run"]["epochs"] == [1]


def test_a_spec_given_that_differs_is_flagged(runs: dict[str, Path], tmp_path: Path) -> None:
    spec = tmp_path / "spec.yaml"
    spec.write_text((ROOT / "examples/surveillance/spec.yaml").read_text() + "\n# edited\n")
    (tmp_path / "events.yaml").write_text((ROOT / "examples/surveillance/events.yaml")
                                          .read_text())
    assert load_run(runs["surveillance"], spec=spec).spec_mismatch
    assert not load_run(runs["surveillance"]).spec_mismatch
    assert load_run(runs["surveillance"]).warnings == ()
    res = build_report([runs["surveillance"]], tmp_path / "out", formats=("md",), spec=spec,
                       route="own")
    assert f"**Warning**: the spec {spec} has changed since the run" in \
        (tmp_path / "out" / "report.md").read_text()
    assert len(res.data["warnings"]) == 1
    with pytest.raises(ReportInputError, match="given with --spec does not exist"):
        load_run(runs["surveillance"], spec=tmp_path / "none.yaml")


def test_report_route_defaults_to_both(runs: dict[str, Path], tmp_path: Path) -> None:
    import argparse
    import inspect

    from ltlreact.cli import report_cmd
    from ltlreact.report.metrics import monitor_result

    parser = argparse.ArgumentParser()
    report_cmd.add_arguments(parser)
    assert parser.parse_args(["d", "--out", "o"]).route == "both"
    assert inspect.signature(build_report).parameters["route"].default == "both"
    assert inspect.signature(monitor_result).parameters["route"].default == "both"
    res = build_report([runs["warehouse"]], tmp_path / "out", formats=("md",))
    assert res.data["runs"]["warehouse"]["monitor"]["routes"] == ["spot", "own"]
    assert "--route" not in res.data["commands"][-1]


@pytest.mark.parametrize("run", EXAMPLES)
def test_groups_are_named_as_check_lists_them(report: Any, runs: dict[str, Path],
                                             run: str) -> None:
    from ltlreact.grouping import create_groups

    spec = load_spec(ROOT / "examples" / run / "spec.yaml")
    groups = create_groups(spec)
    want = [[f"omega{k + 1}", ", ".join(g.queries), ", ".join(g.robots)]
            for k, g in enumerate(groups)]
    md = (report.out / "report.md").read_text()
    assert _md_table(md, f"Groups of {run}") == want
    names = {f"omega{g.index + 1}" for g in groups}
    group_of = {q: f"omega{g.index + 1}" for g in groups for q in g.queries}
    rows = _md_table(md, f"Per-query results of {run}")
    assert {r[0]: r[1] for r in rows} == group_of
    section = md.split(f"## Run {run}")[1].split("## ")[0]
    used = set(re.findall(r"\bomega\d+\b", section))
    assert used and used <= names
    planning = [json.loads(ln) for ln in (runs[run] / "planning.jsonl").read_text().splitlines()]
    assert {p["group"] for p in planning if "group" in p} <= names
    assert report.data["runs"][run]["groups"] == {
        f"omega{g.index + 1}": {"queries": list(g.queries), "robots": list(g.robots)}
        for g in groups}


def test_sensor_changes_list_the_responses(report: Any) -> None:
    md = (report.out / "report.md").read_text()
    rows = _md_table(md, "Sensor changes of surveillance")
    assert ["47", "intrusion=T", "event", "omega1"] == rows[0][:4]
    assert any(r[1:4] == ["intrusion=F", "response complete", "omega1"] for r in rows)
    assert any(r[1:4] == ["b3=F", "event", "omega2"] for r in rows)


@pytest.mark.parametrize("run", EXAMPLES)
def test_the_runs_own_spec_agrees_with_its_records(runs: dict[str, Path], run: str) -> None:
    from ltlreact.report.data import spec_differences

    rd = load_run(runs[run])
    assert not rd.spec_mismatch and rd.warnings == ()
    assert spec_differences(rd.spec, rd.header, rd.steps, rd.planning, rd.events) == []
    # a visited cell that became an obstacle is a difference
    from dataclasses import replace
    blocked = replace(rd.spec, workspace=replace(rd.spec.workspace, grid=replace(
        rd.spec.workspace.grid, obstacles=(tuple(rd.steps[0]["robots"][rd.robots[0]]),))))
    found = spec_differences(blocked, rd.header, rd.steps, rd.planning, rd.events)
    assert any("not a free cell" in d for d in found), found
