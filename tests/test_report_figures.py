"""The report's figures read back at print size (issue 17).

Every figure, at one column (3.5 in) and at the page width (7 in): no
artist outside the figure (matplotlib's tight bounding box against the
figure size), every text at least 7 pt; the benchmark report's Table III
equals table3.json and every benchmark caption names the versions.
"""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Any

import pytest

from ltlreact.report import bench_figures as bf
from ltlreact.report import bench_report as br
from ltlreact.report import build_report, load_bench, load_run
from ltlreact.report import figures as figs
from ltlreact.report.metrics import parse_window, timeline_window
from ltlreact.report.style import MIN_FONT_PT, WIDTHS, problems
from ltlreact.sim import LoopConfig, simulate
from ltlreact.spec import load_events, load_spec

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results"


@pytest.fixture(scope="module")
def run(tmp_path_factory: pytest.TempPathFactory) -> Any:
    spec = load_spec(ROOT / "examples" / "surveillance" / "spec.yaml")
    out = tmp_path_factory.mktemp("run") / "surveillance"
    simulate(spec, load_events(spec.events_path, spec),
             LoopConfig(steps=1000, seed=0, workers=0)).write(out)
    return load_run(out)


@pytest.fixture(scope="module")
def benches() -> Any:
    return load_bench(RESULTS)


def _check(fig: Any, width: str) -> None:
    assert abs(fig.get_figwidth() - WIDTHS[width]) < 1e-6 or fig.get_figwidth() <= 3.5
    assert problems(fig) == []


@pytest.mark.parametrize("width", ["column", "page"])
def test_run_figures_fit_and_read_at_print_size(run: Any, width: str) -> None:
    _check(figs.timeline(run, width=width), width)
    _check(figs.trajectories(run, width=width), width)


@pytest.mark.parametrize("width", ["column", "page"])
def test_benchmark_figures_fit_and_read_at_print_size(benches: Any, width: str) -> None:
    named = br.by_name(benches)
    made = [bf.grid_figure(benches, width=width), bf.robots_figure(benches, width=width),
            bf.table3_figure(named["table3"], width=width),
            bf.throughput_figure(benches, width=width),
            bf.replan_figure(named["table3"], width=width)]
    assert all(f is not None for f in made)
    for fig in made:
        _check(fig, width)


def test_problems_finds_small_text_and_clipped_legends() -> None:
    from matplotlib.figure import Figure
    fig = Figure(figsize=(3.5, 2))
    ax = fig.subplots()
    ax.set_title("tiny", fontsize=5)
    ax.legend(handles=ax.plot([0, 1], label="a label far too long " * 6),
              loc="center left", bbox_to_anchor=(0.5, 0.5))
    found = problems(fig)
    assert any("5.0 pt" in p for p in found)
    assert any("outside" in p for p in found)
    assert MIN_FONT_PT == 7


def test_timeline_window_keeps_the_stem_events_and_one_loop(run: Any) -> None:
    win = timeline_window(run)
    last = max(int(e["step"]) for e in run.events if e.get("type") == "event")
    assert win.start == 0 and last < win.end
    if win.end < win.n:       # skipped steps are marked in the axis label
        fig = figs.timeline(run)
        assert "not drawn" in fig.axes[0].get_xlabel()
    given = timeline_window(run, parse_window("10:50"))
    assert (given.start, given.end) == (10, 50)
    fig = figs.timeline(run, window=(10, 50))
    assert tuple(fig.axes[0].get_xlim()) == (10, 50)
    with pytest.raises(Exception, match="START:END"):
        parse_window("50:10")


def test_sensor_lanes_only_for_sensors_that_change(run: Any) -> None:
    fig = figs.timeline(run)
    labels = [t.get_text() for t in fig.axes[0].get_yticklabels()]
    changing = set(figs.changing_sensors(run))
    for s in run.sensors:
        assert any(lab.startswith(f"{s} =") for lab in labels) == (s in changing)


def test_planner_bars_are_readable(run: Any) -> None:
    win = timeline_window(run)
    fig = figs.timeline(run)
    fig.canvas.draw() if hasattr(fig.canvas, "draw") else None
    ax = fig.axes[0]
    from matplotlib.collections import PolyCollection
    greens = [c for c in ax.collections if isinstance(c, PolyCollection)
              and tuple(round(x, 3) for x in c.get_facecolor()[0][:3])
              == (0.0, round(0x9E / 255, 3), round(0x73 / 255, 3))]
    assert greens
    for c in greens:
        for path in c.get_paths():
            xs = path.vertices[:, 0]
            assert xs.max() - xs.min() >= (win.end - win.start) / 121


@pytest.fixture(scope="module")
def bench_report(tmp_path_factory: pytest.TempPathFactory) -> Any:
    out = tmp_path_factory.mktemp("bench-report")
    return build_report([RESULTS], out, formats=("md", "tex", "pdf", "png"),
                        figure_width="column")


def test_table3_values_equal_table3_json(bench_report: Any) -> None:
    data = json.loads((RESULTS / "table3.json").read_text())
    tex = (bench_report.out / "tables" / "table3-closed-loop.tex").read_text()
    body = tex.split(r"\midrule")[1].split(r"\bottomrule")[0].strip().splitlines()
    rows = data["summary"]["rows"]
    assert len(body) == len(rows)
    for line, r in zip(body, rows, strict=True):
        cells = [c.strip() for c in line.rstrip("\\ ").split(" & ")]
        w = r["wait"]
        assert cells[0] == f"{r['ws']} $\\times$ {r['ws']}"
        assert cells[2] == str(r["sensors"]) and cells[3] == str(r["propositions"])
        assert cells[5] == f"{r['paper']['pt_s']['mean']:.2f} $\\pm$ {r['paper']['pt_s']['sd']:.2f}"
        assert cells[6] == f"{w['pt_s']['mean']:.3f} $\\pm$ {w['pt_s']['sd']:.3f}"
        assert cells[7] == f"{w['pt_ratio_to_paper']:.3f}"
        assert cells[8] == f"{r['paper']['rt_s']['mean']:.2f} $\\pm$ {r['paper']['rt_s']['sd']:.2f}"
        assert cells[9] == f"{w['rt_s']['mean']:.1f} $\\pm$ {w['rt_s']['sd']:.1f}"
    assert bench_report.data["table3_closed_loop"]["rows"][0][6] == \
        f"{rows[0]['wait']['pt_s']['mean']:.3f} ± {rows[0]['wait']['pt_s']['sd']:.3f}"


def test_versions_in_every_benchmark_caption(bench_report: Any) -> None:
    md = (bench_report.out / "report.md").read_text()
    assert "Python ?" not in md and "Spot ?" not in md and "?, ? cores" not in md
    for b in load_bench(RESULTS):
        v = b.raw.get("versions") or b.machine
        tables = br.bench_tables(b)
        assert tables, b.benchmark
        for t in tables:
            assert f"Python {v['python']}" in t.caption and f"Spot {v['spot']}" in t.caption
    figs_ = bench_report.data["figures"]
    assert {"bench-grid-size", "bench-robots", "bench-table3", "bench-throughput"} <= set(figs_)
    for f in figs_.values():
        assert re.search(r"Python \d+\.\d+", f["caption"]) and "Spot 2" in f["caption"]
        assert f["width_in"] == 3.5


def test_mtstar_figures_read_from_the_shared_folder(benches: Any) -> None:
    src, measured = br.mtstar_measured([RESULTS])
    if src is None:
        pytest.skip("shared/benchmarks/mtstar is not on this machine")
    assert measured[("ws9_r2", "phi2")] == 0.01 and ("ws50_r3", "phi5") in measured
    assert not (ROOT / "benchmarks" / "mtstar").exists()     # read there, never copied


def test_stretch_replan_distribution(tmp_path: Path) -> None:
    data = json.loads((RESULTS / "table3.json").read_text())
    data["benchmark"] = "stretch"
    for c in data["cases"]:
        c["result"]["row"] = "ws60_16+6"
    (tmp_path / "stretch.json").write_text(json.dumps(data))
    (stretch,) = load_bench(tmp_path / "stretch.json")
    times = bf.replan_times(stretch)
    assert list(times) == ["ws60_16+6"] and len(times["ws60_16+6"]) > 10
    res = build_report([tmp_path / "stretch.json"], tmp_path / "out", formats=("md", "png"))
    assert (tmp_path / "out" / "figures" / "bench-stretch-replan.png").is_file()
    assert "stretch-closed-loop" not in res.data.get("figures", {})


def test_the_committed_stretch_results_give_their_replan_times() -> None:
    """The stretch benchmark's own layout (``replan_times_s`` per case), not only table3's."""
    (stretch,) = load_bench(RESULTS / "stretch.json")
    times = bf.replan_times(stretch)
    raw = json.loads((RESULTS / "stretch.json").read_text())
    want: dict[str, int] = {}
    for c in raw["cases"]:
        want[c["result"]["row"]] = want.get(c["result"]["row"], 0) + sum(
            1 for v in c["result"]["replan_times_s"] if v > 0)
    assert set(times) == {"ws60_16+6", "ws80_24+8"}
    assert {k: len(v) for k, v in times.items()} == want
    assert bf.replan_figure(stretch) is not None
