"""Benchmark results as a paper shows them: compact tables (figures: bench_figures).

Reads the result files of ``benchmarks/`` (docs/benchmarks.md) as
:class:`~ltlreact.report.data.BenchData` and returns, per benchmark, a narrow
table (:class:`BenchTable`: header, rows, caption with the machine and the
versions read from the file). :mod:`ltlreact.report.bench_figures` draws the
figures a reader would rather look at:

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

from ltlreact.report.data import BenchData

__all__ = ["BenchTable", "bench_tables", "by_name", "mtstar_measured", "number", "pick",
           "provenance", "table3_closed_loop"]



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


def number(v: Any) -> float | None:
    return float(v) if isinstance(v, int | float) and not isinstance(v, bool) \
        and math.isfinite(float(v)) else None


def pick(d: Any, *keys: str) -> Any:
    for k in keys:
        if not isinstance(d, Mapping):
            return None
        d = d.get(k)
    return d


def _pm(d: Any, digits: int) -> str:
    mean, sd = number(pick(d, "mean")), number(pick(d, "sd"))
    if mean is None:
        return "-"
    return f"{mean:.{digits}f} ± {(sd or 0.0):.{digits}f}"


def _f(v: Any, digits: int = 3) -> str:
    x = number(v)
    return "-" if x is None else f"{x:.{digits}f}"


def _s(v: Any) -> str:
    """Return seconds with three significant digits (``-`` for none)."""
    x = number(v)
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
    for r in pick(b.raw, "summary", "rows") or ():
        ours = r.get(policy) or {}
        paper = r.get("paper") or {}
        ws = r.get("ws")
        pt, ppt = number(pick(ours, "pt_s", "mean")), number(pick(paper, "pt_s", "mean"))
        ratio = number(ours.get("pt_ratio_to_paper"))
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
    stops = pick(b.raw, "summary", "stops") or {}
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
    budget = pick(b.raw, "summary", "budget") or {}
    return [BenchTable("bench-baseline", ("robots", "engine", "largest grid n", "s at n",
                                          "stopped at n", "why"), tuple(rows),
                       "Baseline: the largest n × n grid each engine solves within "
                       f"{budget.get('time_s', '?')} s and {budget.get('memory_mb', '?')} MB "
                       f"(ltlreact = the fast engine). {b.path.name}: {where}")]


def _grouping_table(b: BenchData, where: str) -> list[BenchTable]:
    rows = []
    for r in pick(b.raw, "summary", "rows") or ():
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
        total = sum(number(sec.get(k)) or 0.0 for k in ("read_trace", "check_both_routes"))
        steps = number(r.get("steps")) or 0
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
             str(r.get("plans")), _s(pick(r, "planning_s", "total")), _s(r.get("wall_s")))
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
