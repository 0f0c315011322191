"""Benchmark results as a paper shows them: compact tables and log-scale figures.

Reads the result files of ``benchmarks/`` (docs/benchmarks.md) as
:class:`~ltlreact.report.data.BenchData` and returns, per benchmark, a narrow
table (:class:`BenchTable`: header, rows, caption with the machine and the
versions read from the file) and the figures a reader would rather look at:

- :func:`grid_figure`: planning time against grid size, ltlreact beside the
  exact engine and the naive product (``baseline``) and beside MT* on MT*'s
  own workspaces (``plan_mtstar``; MT*'s measured times read from
  ``../shared/benchmarks/mtstar/README.md`` when that folder is there,
  :func:`mtstar_measured`);
- :func:`robots_figure`: planning time against the number of robots;
- :func:`table3_figure`: Table III per row, ours against the paper's PT and
  RT, mean ± sd as error bars (``table3``'s ``summary.rows``);
- :func:`replan_figure`: the distribution of re-plan times per row (the
  stretch rows, ``stretch.json``);
- :func:`throughput_figure`: the monitor's and the fuzzer's throughput.

:func:`table3_closed_loop` lays ``summary.rows`` out like the paper's Table
III, with the ratio of our PT to the paper's.
"""

from __future__ import annotations

import math
import os
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")

from matplotlib import patches, ticker  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402

from ltlreact.report.data import BenchData  # noqa: E402
from ltlreact.report.escape import mathtext as mt  # noqa: E402
from ltlreact.report.style import RC, fit_legend, inches, legend_height  # noqa: E402

__all__ = ["BenchTable", "bench_tables", "by_name", "grid_figure", "mtstar_measured",
           "provenance", "replan_figure", "replan_times", "robots_figure",
           "table3_closed_loop", "table3_figure", "throughput_figure"]

_C = {"ltlreact": "#0072B2", "exact": "#D55E00", "naive": "#009E73", "mtstar": "#CC79A7",
      "paper": "#000000", "wait": "#0072B2", "preempt": "#E69F00"}
_ROBOT_MARK = {1: "o", 2: "s", 3: "^"}


@dataclass(frozen=True)
class BenchTable:
    """One compact table of a benchmark: its name (the LaTeX file), header, rows, caption."""

    name: str
    header: tuple[str, ...]
    rows: tuple[tuple[str, ...], ...]
    caption: str


def by_name(benches: Sequence[BenchData]) -> dict[str, BenchData]:
    """Return the benchmarks by name (the last file of a name wins)."""
    return {b.benchmark: b for b in benches}


def provenance(b: BenchData) -> str:
    """Return where and with what ``b`` was measured, for its caption.

    Versions come from the file's ``versions`` block, else its ``machine``
    block (both layouts of benchmarks/results/).

    >>> from types import MappingProxyType as M
    >>> b = BenchData(Path("t.json"), "t", M({"cpu": "X", "cores": 2}), (),
    ...               M({"versions": {"python": "3.11.7", "spot": "2.13"}}))
    >>> provenance(b)
    'X, 2 cores; Python 3.11.7, Spot 2.13'
    """
    m, v = b.machine, b.raw.get("versions") or {}
    cpu = m.get("cpu") or m.get("processor") or "unknown CPU"
    cores = m.get("cores") or m.get("cpus")
    py = v.get("python") or m.get("python")
    spot = v.get("spot") or m.get("spot")
    ver = v.get("ltlreact") or m.get("ltlreact")
    parts = [f"{cpu}" + (f", {cores} cores" if cores else "")]
    sw = ", ".join(x for x in (f"Python {py}" if py else "", f"Spot {spot}" if spot else "",
                              f"ltlreact {ver}" if ver else "") if x)
    if sw:
        parts.append(sw)
    date = m.get("date") or b.raw.get("finished") or b.raw.get("timestamp")
    if date:
        parts.append(str(date)[:10])
    if b.raw.get("quick"):
        parts.append("quick (smoke) mode")
    return "; ".join(parts)


def _num(v: Any) -> float | None:
    return float(v) if isinstance(v, int | float) and not isinstance(v, bool) \
        and math.isfinite(float(v)) else None


def _g(d: Any, *keys: str) -> Any:
    for k in keys:
        if not isinstance(d, Mapping):
            return None
        d = d.get(k)
    return d


def _pm(d: Any, digits: int) -> str:
    mean, sd = _num(_g(d, "mean")), _num(_g(d, "sd"))
    if mean is None:
        return "-"
    return f"{mean:.{digits}f} ± {(sd or 0.0):.{digits}f}"


def _f(v: Any, digits: int = 3) -> str:
    x = _num(v)
    return "-" if x is None else f"{x:.{digits}f}"


def _s(v: Any) -> str:
    """Return seconds with three significant digits (``-`` for none)."""
    x = _num(v)
    if x is None:
        return "-"
    return f"{x:.3g}" if x < 1000 else f"{x:,.0f}"


# ------------------------------------------------------------------------------- tables

#: The paper's layout of Table III, with our figures beside the paper's.
TABLE3_CLOSED_HEADER = ("WS", "#R", "#K", "#AP", "#Events ours / paper", "PT (s) paper",
                        "PT (s) ours", "ratio", "RT (s) paper", "RT (s) ours")


def table3_closed_loop(b: BenchData, policy: str = "wait") -> list[tuple[str, ...]]:
    """Return the rows of Table III from ``summary.rows`` of a ``table3`` result.

    ``policy`` is ``wait`` (the paper's: a group finishes its suffix loop
    before re-planning) or ``preempt``. PT is the mean ± sd total planning
    time of a run, RT the mean ± sd response time in seconds (one step = one
    second), ratio our mean PT over the paper's.
    """
    out: list[tuple[str, ...]] = []
    for r in _g(b.raw, "summary", "rows") or ():
        ours = r.get(policy) or {}
        paper = r.get("paper") or {}
        ws = r.get("ws")
        pt, ppt = _num(_g(ours, "pt_s", "mean")), _num(_g(paper, "pt_s", "mean"))
        ratio = _num(ours.get("pt_ratio_to_paper"))
        if ratio is None and pt is not None and ppt:
            ratio = pt / ppt
        out.append((f"{ws} × {ws}" if ws is not None else str(r.get("row")),
                    str(r.get("robots", "-")).replace("+", " + "),
                    str(r.get("sensors", "-")), str(r.get("propositions", "-")),
                    f"{_pm(ours.get('events'), 1)} / {_pm(paper.get('events'), 0)}",
                    _pm(paper.get("pt_s"), 2), _pm(ours.get("pt_s"), 3),
                    "-" if ratio is None else f"{ratio:.3f}",
                    _pm(paper.get("rt_s"), 2),
                    _pm(ours.get("rt_s"), 1 if policy == "wait" else 4)))
    return out


def _table3_tables(b: BenchData, where: str) -> list[BenchTable]:
    rows = table3_closed_loop(b, "wait")
    if not rows:
        return []
    s = b.raw.get("summary") or {}
    runs = s.get("runs_per_row_and_policy", "?")
    out = [BenchTable("table3-closed-loop", TABLE3_CLOSED_HEADER, tuple(rows),
                      f"Table III, closed loop under the paper's wait policy: ours beside the "
                      f"paper's (mean ± sd over {runs} runs per row; PT: total planning time "
                      "of a run; RT: event to answering plan, 1 step = 1 s; ratio: our PT / "
                      f"the paper's; the paper's PT and RT are of a ROS/Gazebo system). "
                      f"{b.path.name}: {where}")]
    pre = []
    for r in s.get("rows") or ():
        p = r.get("preempt") or {}
        if not p:
            continue
        within = p.get("rt_within_pt_plus_step") or {}
        pre.append((str(r.get("row")), _pm(p.get("pt_s"), 3),
                    _f(p.get("pt_ratio_to_paper"), 3), _pm(p.get("rt_s"), 4),
                    f"{within.get('within', '-')}/{within.get('events', '-')}",
                    f"{p.get('plans_optimal', '-')}/{p.get('plans', '-')}"))
    if pre:
        out.append(BenchTable("table3-preempt", ("row", "PT (s)", "ratio", "RT (s)",
                                                 "RT ≤ 1.1 PT + 1 step", "plans optimal"),
                              tuple(pre),
                              "Table III rows under the preempt policy (re-plan at once): "
                              f"PT, ratio to the paper's PT, RT. {b.path.name}: {where}"))
    return out


def _baseline_table(b: BenchData, where: str) -> list[BenchTable]:
    stops = _g(b.raw, "summary", "stops") or {}
    rows = []
    for k, engines in stops.items():
        for eng, st in engines.items():
            stopped = st.get("stopped") or {}
            rows.append((k.lstrip("k"), "ltlreact" if eng == "fast" else eng,
                         str(st.get("largest_solved_grid") or "-"),
                         _s(st.get("seconds_at_largest")),
                         str(stopped.get("grid", "-")), str(stopped.get("reason", "-"))))
    if not rows:
        return []
    budget = _g(b.raw, "summary", "budget") or {}
    return [BenchTable("bench-baseline", ("robots", "engine", "largest grid n", "s at n",
                                          "stopped at n", "why"), tuple(rows),
                       "Baseline: the largest n × n grid each engine solves within "
                       f"{budget.get('time_s', '?')} s and {budget.get('memory_mb', '?')} MB "
                       f"(ltlreact = the fast engine). {b.path.name}: {where}")]


def _grouping_table(b: BenchData, where: str) -> list[BenchTable]:
    rows = []
    for r in _g(b.raw, "summary", "rows") or ():
        t, p = r.get("translate") or {}, r.get("plan") or {}
        rows.append((str(r.get("row")),
                     f"{t.get('monolithic_status', '-')} ({_s(t.get('monolithic_s'))} s)",
                     f"{t.get('grouped_limits_hit', '-')} limits, {_s(t.get('grouped_s'))} s",
                     f"{p.get('monolithic_status', '-')} ({_s(p.get('monolithic_s'))} s)",
                     f"{p.get('grouped_status', '-')} ({_s(p.get('grouped_s'))} s)"))
    if not rows:
        return []
    return [BenchTable("bench-grouping", ("row", "translate Phi", "translate groups",
                                          "plan Phi", "plan groups"), tuple(rows),
                       "Grouping: Spot's translation and planning of the whole Phi against "
                       f"the groups of creategroup (status, seconds). {b.path.name}: {where}")]


def _mtstar_table(b: BenchData, where: str) -> list[BenchTable]:
    rows = []
    for r in b.raw.get("rows") or ():
        ours, mts, ex = r.get("ours") or {}, r.get("mtstar") or {}, r.get("exact") or {}
        rows.append((str(r.get("map")), str(r.get("query")), _s(ours.get("time_s_median")),
                     _s(mts.get("time_s")), str(ours.get("suffix_cost", "-")),
                     str(mts.get("suffix_cost", "-")),
                     str(ex.get("suffix_cost", "-")) if ex.get("finished") else "-"))
    if not rows:
        return []
    return [BenchTable("bench-plan-mtstar", ("map", "query", "ours (s)", "MT* (s)",
                                             "ours cost", "MT* cost", "exact cost"),
                       tuple(rows),
                       "ltlreact against MT* on MT*'s workspaces: median planning time and "
                       "suffix cost (exact: the product method where it finished). "
                       f"{b.path.name}: {where}")]


def _scalability_table(b: BenchData, where: str) -> list[BenchTable]:
    rows = [(str(r.get("row")), _f(r.get("paper_pt_s"), 2), _s(r.get("total_cold_s_median")),
             _s(r.get("total_warm_s_median")), _s(r.get("target_s")),
             {True: "yes", False: "no"}.get(r.get("meets_target"), "-"))
            for r in b.raw.get("rows") or ()]
    if not rows:
        return []
    return [BenchTable("bench-plan-scalability", ("row", "paper PT (s)", "ours cold (s)",
                                                  "ours warm (s)", "target (s)", "met"),
                       tuple(rows),
                       "Initial plans of the Table III rows: median total planning time, "
                       f"cold and warm planner cache. {b.path.name}: {where}")]


def _monitor_table(b: BenchData, where: str) -> list[BenchTable]:
    rows = []
    for r in b.raw.get("runs") or ():
        sec = r.get("seconds") or {}
        total = sum(_num(sec.get(k)) or 0.0 for k in ("read_trace", "check_both_routes"))
        steps = _num(r.get("steps")) or 0
        rows.append((str(r.get("scenario")), f"{int(steps):,}", _s(sec.get("read_trace")),
                     _s(sec.get("check_both_routes")),
                     f"{steps / total:,.0f}" if total else "-", str(r.get("verdict", "-"))))
    if not rows:
        return []
    return [BenchTable("bench-monitor-throughput", ("scenario", "steps", "read (s)",
                                                    "both routes (s)", "steps/s", "verdict"),
                       tuple(rows),
                       "Monitor throughput: reading a trace and judging it by both routes. "
                       f"{b.path.name}: {where}")]


def _fuzz_table(b: BenchData, where: str) -> list[BenchTable]:
    rows = [(str(r.get("policy")), str(r.get("examples")), _s(r.get("wall_s")),
             _f(r.get("examples_per_min"), 0),
             ", ".join(f"{k} {v}" for k, v in (r.get("verdicts") or {}).items()))
            for r in b.raw.get("runs") or ()]
    if not rows:
        return []
    return [BenchTable("bench-fuzz-throughput", ("policy", "examples", "wall (s)",
                                                 "examples/min", "verdicts"), tuple(rows),
                       f"Fuzz throughput ({b.raw.get('jobs', '?')} jobs, "
                       f"{b.raw.get('steps', '?')} steps per example). {b.path.name}: {where}")]


def _closed_loop_table(b: BenchData, where: str) -> list[BenchTable]:
    rows = [(str(r.get("example")), str(r.get("policy")), str(r.get("steps")),
             str(r.get("plans")), _s(_g(r, "planning_s", "total")), _s(r.get("wall_s")))
            for r in b.raw.get("policies") or ()]
    tp = b.raw.get("throughput") or {}
    if not rows:
        return []
    extra = (f" Throughput: {_f(tp.get('steps_per_s'), 0)} steps/s over {tp.get('steps')} "
             "steps." if tp else "")
    return [BenchTable("bench-closed-loop", ("example", "policy", "steps", "plans",
                                             "planning (s)", "wall (s)"), tuple(rows),
                       f"Closed loop per policy.{extra} {b.path.name}: {where}")]


def _generic_table(b: BenchData, where: str) -> list[BenchTable]:
    """Return a narrow table of the scalar fields of the first list of records (<= 7)."""
    from ltlreact.report.tables import bench_rows

    out = []
    for name, rows in b.sections[:3]:
        header, cells = bench_rows(rows)
        keep = [i for i, h in enumerate(header) if not h.startswith(("params.", "id"))][:7]
        if not keep or len(rows) > 60:
            continue
        slug = re.sub(r"[^A-Za-z0-9_-]+", "-", f"{b.benchmark}-{name}")
        out.append(BenchTable(f"bench-{slug}", tuple(header[i] for i in keep),
                              tuple(tuple(c[i] for i in keep) for c in cells),
                              f"Benchmark {b.benchmark}, {name} (first {len(keep)} fields). "
                              f"{b.path.name}: {where}"))
    return out


_TABLES = {"table3": _table3_tables, "baseline": _baseline_table,
           "grouping": _grouping_table, "plan_mtstar": _mtstar_table,
           "plan_scalability": _scalability_table, "monitor_throughput": _monitor_table,
           "fuzz_throughput": _fuzz_table, "closed_loop": _closed_loop_table,
           "stretch": _table3_tables}


def bench_tables(b: BenchData) -> list[BenchTable]:
    """Return the compact tables of one benchmark result, captions naming machine, versions."""
    where = provenance(b)
    tables = _TABLES.get(b.benchmark, _generic_table)(b, where)
    if b.benchmark == "stretch":
        tables = [BenchTable(t.name.replace("table3", "stretch"), t.header, t.rows,
                             t.caption.replace("Table III", "Stretch rows (past the paper)"))
                  for t in tables]
    return tables


# ------------------------------------------------------------------------------- MT*

def _mtstar_dirs(near: Sequence[Path]) -> list[Path]:
    env = os.environ.get("LTLREACT_MTSTAR_DIR")
    out = [Path(env)] if env else []
    for base in near:
        for p in [base.resolve(), *base.resolve().parents]:
            out.append(p / "shared" / "benchmarks" / "mtstar")
    return out


def mtstar_measured(near: Sequence[Path] = ()) -> tuple[Path | None, dict[tuple[str, str], float]]:
    """Return MT*'s measured planning times, ``(map, query) -> seconds``, and their file.

    Read from the table of ``shared/benchmarks/mtstar/README.md`` (looked up
    from ``near``'s folders and their parents, and ``$LTLREACT_MTSTAR_DIR``);
    ``(None, {})`` when it is not there.
    """
    for d in _mtstar_dirs([*near, Path.cwd()]):
        f = d / "README.md"
        if not f.is_file():
            continue
        out: dict[tuple[str, str], float] = {}
        head: list[str] = []
        for line in f.read_text(encoding="utf-8").splitlines():
            cells = [c.strip() for c in line.strip().strip("|").split("|")]
            if line.startswith("| map"):
                head = cells
                continue
            if head and line.startswith("| ws"):
                for i, h in enumerate(head):
                    m = re.fullmatch(r"(\w+) time", h)
                    if m and i < len(cells):
                        try:
                            out[(cells[0], m.group(1))] = float(cells[i])
                        except ValueError:
                            pass
        if out:
            return f, out
    return None, {}


# ------------------------------------------------------------------------------- figures

def _fig(width: float, height: float, ncols: int = 1) -> tuple[Figure, list[Any]]:
    fig = Figure(figsize=(width, height), layout="constrained")
    axes = fig.subplots(1, ncols, squeeze=False)[0]
    return fig, list(axes)


def _finish(fig: Figure, handles: Sequence[Any], width: float, base_h: float) -> Figure:
    leg = fit_legend(fig, handles, max_ncol=2 if width < 5 else 4)
    fig.set_figheight(base_h + legend_height(fig, leg))
    return fig


def _log_axes(ax: Any, xlabel: str, ylabel: str, title: str, logx: bool = False) -> None:
    ax.set_yscale("log")
    if logx:
        ax.set_xscale("log")
    ax.set_xlabel(mt(xlabel))
    ax.set_ylabel(mt(ylabel))
    ax.set_title(mt(title), fontsize=8)
    ax.grid(True, which="major", color="#E5E5E5", linewidth=0.5)
    ax.set_axisbelow(True)


def grid_figure(benches: Sequence[BenchData], *, width: str | float = "page") -> Figure | None:
    """Return planning time against grid size (None without ``baseline``/``plan_mtstar``).

    Panel (a): the baseline instance (``baseline``): ltlreact, the exact
    engine and the naive product for 1, 2, 3 robots, timeouts marked at the
    budget. Panel (b): MT*'s workspaces (``plan_mtstar``): ltlreact beside MT*
    (measured, shared/benchmarks/mtstar) and the exact engine where it finished.
    """
    named = by_name(benches)
    base, mts = named.get("baseline"), named.get("plan_mtstar")
    panels = [p for p in (base, mts) if p is not None]
    if not panels:
        return None
    w = inches(width)
    stacked = w < 5 and len(panels) == 2
    with matplotlib.rc_context(RC):
        h = (2.3 if w < 5 else 2.5) * (2 if stacked else 1)
        fig = Figure(figsize=(w, h), layout="constrained")
        axes = list(fig.subplots(2 if stacked else 1, 1 if stacked else len(panels),
                                 squeeze=False).flat)
        handles: list[Any] = []
        k = 0
        if base is not None:
            handles += _baseline_panel(axes[k], base, tag="(a) " if len(panels) > 1 else "")
            k += 1
        if mts is not None:
            handles += _mtstar_panel(axes[k], mts, tag="(b) " if len(panels) > 1 else "")
        seen: dict[str, Any] = {}
        for hd in handles:
            seen.setdefault(hd.get_label(), hd)
        return _finish(fig, list(seen.values()), w, h)


def _baseline_panel(ax: Any, b: BenchData, tag: str) -> list[Any]:
    budget = _num(_g(b.raw, "summary", "budget", "time_s")) or 8.0
    names = {"fast": "ltlreact", "exact": "exact", "naive": "naive"}
    for case in b.raw.get("cases") or ():
        res = case.get("result") or {}
        eng, k = res.get("engine"), int(res.get("robots") or 1)
        if eng not in names:
            continue
        pts = [(p["grid"], p["seconds"]) for p in res.get("points") or ()
               if p.get("status") == "ok" and _num(p.get("seconds"))]
        stop = [p["grid"] for p in res.get("points") or () if p.get("status") != "ok"]
        c = _C[names[eng]]
        if pts:
            ax.plot(*zip(*pts, strict=True), color=c, marker=_ROBOT_MARK.get(k, "o"),
                    markersize=3.5, linewidth=1.0,
                    linestyle={1: "-", 2: "--", 3: ":"}.get(k, "-"))
        if stop:
            ax.plot([stop[0]], [budget], color=c, marker="x", markersize=5, linestyle="none")
    ax.axhline(budget, color="#888888", linewidth=0.6, linestyle="-.")
    _log_axes(ax, "grid side n (n × n cells)", "planning time (s)",
              f"{tag}baseline instance, 4 patrol points", logx=True)
    hs = [Line2D([], [], color=_C[n], linewidth=1.2, label=n)
          for n in ("ltlreact", "exact", "naive")]
    styles: dict[int, Any] = {1: "-", 2: "--", 3: ":"}
    hs += [Line2D([], [], color="#555555", marker=m, markersize=3.5, linestyle=styles[k],
                  label=f"{k} robot{'s' if k > 1 else ''}")
           for k, m in _ROBOT_MARK.items()]
    hs.append(Line2D([], [], color="#555555", marker="x", linestyle="none",
                     label=f"stopped at the {budget:g} s budget"))
    return hs


def _map_side(name: str) -> int | None:
    m = re.match(r"ws(\d+)_r(\d+)", name)
    return int(m.group(1)) if m else None


def _mtstar_panel(ax: Any, b: BenchData, tag: str) -> list[Any]:
    src, measured = mtstar_measured([b.path.parent])
    rows = b.raw.get("rows") or ()
    hs: list[Any] = []
    for query, mark in (("phi2", "o"), ("phi5", "s")):
        for nrob, ls in ((2, "-"), (3, "--")):
            sel = sorted((r for r in rows if r.get("query") == query
                          and int(r.get("robots", 0)) == nrob
                          and _map_side(str(r.get("map"))) is not None),
                         key=lambda r: _map_side(str(r["map"])) or 0)
            if not sel:
                continue
            xs = [_map_side(str(r["map"])) for r in sel]
            ours = [_num(_g(r, "ours", "time_s_median")) for r in sel]
            ax.plot(xs, ours, color=_C["ltlreact"], marker=mark, markersize=3.5,
                    linestyle=ls, linewidth=1.0)
            theirs = [measured.get((str(r["map"]), query)) if src is not None
                      else _num(_g(r, "mtstar", "time_s")) for r in sel]
            if any(t is not None for t in theirs):
                ax.plot([x for x, t in zip(xs, theirs, strict=True) if t is not None],
                        [t for t in theirs if t is not None], color=_C["mtstar"],
                        marker=mark, markersize=3.5, linestyle=ls, linewidth=1.0)
            ex = [(x, _num(_g(r, "exact", "time_s"))) for x, r in zip(xs, sel, strict=True)
                  if _g(r, "exact", "finished")]
            if ex:
                ax.plot(*zip(*ex, strict=True), color=_C["exact"], marker=mark,
                        markersize=4, linestyle="none", fillstyle="none")
    _log_axes(ax, "grid side n (MT* workspaces)", "planning time (s)",
              f"{tag}MT* workspaces, 2 and 3 robots")
    hs += [Line2D([], [], color=_C["ltlreact"], linewidth=1.2, label="ltlreact"),
           Line2D([], [], color=_C["mtstar"], linewidth=1.2,
                  label="MT* (measured)" if src is not None else "MT* (result file)"),
           Line2D([], [], color=_C["exact"], marker="o", fillstyle="none", linestyle="none",
                  label="exact (finished)"),
           Line2D([], [], color="#555555", marker="o", markersize=3.5, linestyle="none",
                  label="phi2 (gather, upload)"),
           Line2D([], [], color="#555555", marker="s", markersize=3.5, linestyle="none",
                  label="phi5 (every station)"),
           Line2D([], [], color="#555555", linestyle="-", label="2 robots"),
           Line2D([], [], color="#555555", linestyle="--", label="3 robots")]
    return hs


def robots_figure(benches: Sequence[BenchData], *, width: str | float = "page"
                  ) -> Figure | None:
    """Return planning time against the number of robots (None without the results).

    ltlreact, exact and naive on the baseline's smallest grid; ltlreact and
    MT* on MT*'s 9 x 9 workspace (phi2); ltlreact's cold initial plans of the
    Table III rows (``plan_scalability``) beside the paper's PT.
    """
    named = by_name(benches)
    base, mts, sc = named.get("baseline"), named.get("plan_mtstar"), \
        named.get("plan_scalability")
    if base is None and mts is None and sc is None:
        return None
    w = inches(width)
    with matplotlib.rc_context(RC):
        h = 2.4 if w < 5 else 2.6
        fig, (ax,) = _fig(w, h)
        hs: list[Any] = []
        if base is not None:
            grid = min((p["grid"] for c in base.raw.get("cases") or ()
                        for p in (c.get("result") or {}).get("points") or ()), default=4)
            for eng, name in (("fast", "ltlreact"), ("exact", "exact"), ("naive", "naive")):
                pts = []
                for c in base.raw.get("cases") or ():
                    res = c.get("result") or {}
                    if res.get("engine") != eng:
                        continue
                    p = next((p for p in res.get("points") or () if p.get("grid") == grid), None)
                    if p is not None and p.get("status") == "ok":
                        pts.append((int(res["robots"]), float(p["seconds"])))
                if pts:
                    ax.plot(*zip(*sorted(pts), strict=True), color=_C[name], marker="o",
                            markersize=3.5, linewidth=1.0)
                    hs.append(Line2D([], [], color=_C[name], marker="o", markersize=3.5,
                                     label=f"{name}, baseline {grid} × {grid}"))
        if mts is not None:
            src, measured = mtstar_measured([mts.path.parent])
            rows = [r for r in mts.raw.get("rows") or () if r.get("query") == "phi2"
                    and _map_side(str(r.get("map"))) == 9]
            if rows:
                rows.sort(key=lambda r: int(r["robots"]))
                ax.plot([int(r["robots"]) for r in rows],
                        [_num(_g(r, "ours", "time_s_median")) for r in rows],
                        color=_C["ltlreact"], marker="s", markersize=3.5, linestyle="--",
                        linewidth=1.0)
                hs.append(Line2D([], [], color=_C["ltlreact"], marker="s", markersize=3.5,
                                 linestyle="--", label="ltlreact, MT* 9 × 9, phi2"))
                theirs = [(int(r["robots"]), measured.get((str(r["map"]), "phi2"))
                           if src is not None else _num(_g(r, "mtstar", "time_s")))
                          for r in rows]
                theirs = [(x, t) for x, t in theirs if t is not None]
                if theirs:
                    ax.plot(*zip(*theirs, strict=True), color=_C["mtstar"], marker="s",
                            markersize=3.5, linestyle="--", linewidth=1.0)
                    hs.append(Line2D([], [], color=_C["mtstar"], marker="s", markersize=3.5,
                                     linestyle="--", label="MT*, 9 × 9, phi2"))
        if sc is not None:
            from ltlreact.scenarios import ROWS

            known = {r.name: r for r in ROWS}
            rpts: list[tuple[int, float, float | None]] = []
            for r in sc.raw.get("rows") or ():
                row = known.get(str(r.get("row")))
                t = _num(r.get("total_cold_s_median"))
                if row is not None and t is not None and row.ws == 40:
                    n = sum(int(x) for x in row.robots.split("+"))
                    rpts.append((n, t, _num(r.get("paper_pt_s"))))
            if rpts:
                rpts.sort()
                pts3 = rpts
                ax.plot([p[0] for p in pts3], [p[1] for p in pts3], color=_C["ltlreact"],
                        marker="^", markersize=4, linestyle=":", linewidth=1.0)
                hs.append(Line2D([], [], color=_C["ltlreact"], marker="^", markersize=4,
                                 linestyle=":", label="ltlreact, Table III 40 × 40 (cold)"))
                paper = [(p[0], p[2]) for p in pts3 if p[2] is not None]
                if paper:
                    ax.plot(*zip(*paper, strict=True), color=_C["paper"], marker="^",
                            markersize=4, linestyle=":", linewidth=1.0, fillstyle="none")
                    hs.append(Line2D([], [], color=_C["paper"], marker="^", markersize=4,
                                     linestyle=":", fillstyle="none",
                                     label="paper PT, Table III 40 × 40"))
        _log_axes(ax, "robots", "planning time (s)", "Planning time against the number of "
                  "robots")
        ax.set_xscale("log")
        ax.xaxis.set_major_formatter(ticker.ScalarFormatter())
        ax.set_xticks([1, 2, 3, 5, 10, 16])
        return _finish(fig, hs, w, h)


def table3_figure(b: BenchData, *, width: str | float = "page") -> Figure | None:
    """Return Table III per row: our PT and RT (wait, preempt) beside the paper's, ± sd."""
    rows = list(_g(b.raw, "summary", "rows") or ())
    if not rows:
        return None
    w = inches(width)
    with matplotlib.rc_context(RC):
        stacked = w < 5
        h = 4.2 if stacked else 2.5
        fig = Figure(figsize=(w, h), layout="constrained")
        axes = list(fig.subplots(2 if stacked else 1, 1 if stacked else 2, squeeze=False).flat)
        labels = [str(r.get("row")) for r in rows]
        series = (("paper", lambda r: r.get("paper")), ("wait", lambda r: r.get("wait")),
                  ("preempt", lambda r: r.get("preempt")))
        for ax, key, title in ((axes[0], "pt_s", "(a) PT: planning time per run"),
                               (axes[1], "rt_s", "(b) RT: event to answering plan")):
            for j, (name, get) in enumerate(series):
                xs, ys, lo, hi = [], [], [], []
                for i, r in enumerate(rows):
                    d = _g(get(r), key)
                    mean, sd = _num(_g(d, "mean")), _num(_g(d, "sd")) or 0.0
                    if mean is None or mean <= 0:
                        continue
                    xs.append(i + (j - 1) * 0.22)
                    ys.append(mean)
                    lo.append(min(sd, mean * 0.95))      # a log axis: keep the bar above 0
                    hi.append(sd)
                if xs:
                    ax.errorbar(xs, ys, yerr=[lo, hi], color=_C[name], marker="os^"[j],
                                markersize=3.5, linestyle="none", capsize=2, elinewidth=0.8,
                                fillstyle="none" if name == "paper" else "full")
            _log_axes(ax, "Table III row", "seconds", title)
            ax.set_xticks(range(len(rows)), [mt(x) for x in labels], rotation=30, ha="right")
        hs = [Line2D([], [], color=_C["paper"], marker="o", fillstyle="none", linestyle="none",
                     label="paper (ROS/Gazebo)"),
              Line2D([], [], color=_C["wait"], marker="s", linestyle="none",
                     label="ours, wait policy"),
              Line2D([], [], color=_C["preempt"], marker="^", linestyle="none",
                     label="ours, preempt policy")]
        return _finish(fig, hs, w, h)


def replan_times(b: BenchData) -> dict[str, list[float]]:
    """Return per row the planning times of the plans that answered events (re-plans).

    Read from ``cases[].result.responses[].groups[].planning_s`` (the
    table3 layout, which the stretch benchmark shares).
    """
    out: dict[str, list[float]] = {}
    for c in b.raw.get("cases") or ():
        res = c.get("result") or {}
        if not isinstance(res, Mapping):
            continue
        row = str(res.get("row") or _g(c, "params", "row"))
        for resp in res.get("responses") or ():
            groups = resp.get("groups") or ()
            vals = [_num(g.get("planning_s")) for g in groups] if groups else \
                [_num(resp.get("planning_s"))]
            out.setdefault(row, []).extend(v for v in vals if v is not None and v > 0)
    return {k: v for k, v in out.items() if v}


def replan_figure(b: BenchData, *, width: str | float = "page") -> Figure | None:
    """Return the distribution of re-plan times per row (box plots, log scale)."""
    data = replan_times(b)
    if not data:
        return None
    w = inches(width)
    with matplotlib.rc_context(RC):
        h = 2.4
        fig, (ax,) = _fig(w, h)
        names = list(data)
        ax.boxplot([data[n] for n in names], whis=(5, 95), widths=0.5,
                   flierprops={"marker": ".", "markersize": 2},
                   medianprops={"color": _C["preempt"]})
        _log_axes(ax, "row", "re-plan time (s)",
                  f"Re-plan times per row ({b.path.name}; n = "
                  f"{sum(len(v) for v in data.values())})")
        ax.set_xticks(range(1, len(names) + 1), [mt(n) for n in names])
        hs = [Line2D([], [], color="black", linewidth=1.0, label="box: quartiles"),
              Line2D([], [], color=_C["preempt"], linewidth=1.2, label="median"),
              Line2D([], [], color="black", linewidth=0.6, label="whiskers: 5-95 %")]
        return _finish(fig, hs, w, h)


def throughput_figure(benches: Sequence[BenchData], *, width: str | float = "page"
                      ) -> Figure | None:
    """Return the monitor's throughput (steps/s per scenario) and the fuzzer's (examples/min)."""
    named = by_name(benches)
    mon, fz = named.get("monitor_throughput"), named.get("fuzz_throughput")
    panels = [p for p in (mon, fz) if p is not None]
    if not panels:
        return None
    w = inches(width)
    with matplotlib.rc_context(RC):
        stacked = w < 5 and len(panels) == 2
        h = 2.3 * (2 if stacked else 1)
        fig = Figure(figsize=(w, h), layout="constrained")
        axes = list(fig.subplots(2 if stacked else 1, 1 if stacked else len(panels),
                                 squeeze=False, width_ratios=None if stacked
                                 else ([2, 1] if len(panels) == 2 else [1])).flat)
        k = 0
        hs: list[Any] = []
        if mon is not None:
            ax = axes[k]
            k += 1
            by: dict[str, list[tuple[int, float]]] = {}
            for r in mon.raw.get("runs") or ():
                sec = r.get("seconds") or {}
                total = sum(_num(sec.get(x)) or 0.0 for x in ("read_trace", "check_both_routes"))
                if total and _num(r.get("steps")):
                    size = max(1, round(int(r["steps"]) / 10_000)) * 10   # thousands
                    by.setdefault(str(r["scenario"]), []).append((size, r["steps"] / total))
            names = list(by)
            sizes = sorted({s for v in by.values() for s, _ in v})
            for j, size in enumerate(sizes):
                vals = [dict(by[n]).get(size) for n in names]
                xs = [i + (j - (len(sizes) - 1) / 2) * 0.35 for i in range(len(names))]
                ax.bar([x for x, v in zip(xs, vals, strict=True) if v],
                       [v for v in vals if v], width=0.33,
                       color=["#56B4E9", "#0072B2", "#009E73"][j % 3])
                hs.append(patches.Patch(color=["#56B4E9", "#0072B2", "#009E73"][j % 3],
                                        label=f"monitor, trace of {size}k steps"))
            _log_axes(ax, "scenario", "steps per second", "(a) monitor: read + both routes")
            ax.set_yscale("linear")
            ax.set_xticks(range(len(names)), [mt(n.replace("-", "\n", 1)) for n in names])
        if fz is not None:
            ax = axes[k]
            runs = fz.raw.get("runs") or ()
            pol = [str(r.get("policy")) for r in runs]
            ax.bar(range(len(runs)), [_num(r.get("examples_per_min")) or 0 for r in runs],
                   width=0.5, color=_C["preempt"])
            ax.set_xticks(range(len(runs)), [mt(p) for p in pol])
            _log_axes(ax, "policy", "examples per minute",
                      f"{'(b) ' if mon is not None else ''}fuzzer ({fz.raw.get('jobs', '?')} "
                      "jobs)")
            ax.set_yscale("linear")
            hs.append(patches.Patch(color=_C["preempt"], label="fuzz examples/min"))
        return _finish(fig, hs, w, h)
