"""Benchmark figures for a paper: log-scale plots sized for one column or a page.

Each function takes :class:`~ltlreact.report.data.BenchData` (the result
files of ``benchmarks/``) and returns a matplotlib figure, or None when the
data it needs is absent:

- :func:`grid_figure`: planning time against grid size, ltlreact beside the
  exact engine and the naive product (``baseline``) and beside MT* on MT*'s
  own workspaces (``plan_mtstar``; MT*'s measured times read by
  :func:`ltlreact.report.bench_report.mtstar_measured`);
- :func:`robots_figure`: planning time against the number of robots;
- :func:`table3_figure`: Table III per row, ours against the paper's PT and
  RT, mean ± sd as error bars (``table3``'s ``summary.rows``);
- :func:`replan_figure`: the distribution of re-plan times per row (the
  stretch rows, ``stretch.json``);
- :func:`throughput_figure`: the monitor's and the fuzzer's throughput.
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from typing import Any

import matplotlib

matplotlib.use("Agg")

from matplotlib import patches, ticker  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402

from ltlreact.report.bench_report import by_name, mtstar_measured, number, pick  # noqa: E402
from ltlreact.report.data import BenchData  # noqa: E402
from ltlreact.report.escape import mathtext as mt  # noqa: E402
from ltlreact.report.style import RC, fit_legend, inches, legend_height  # noqa: E402

__all__ = ["grid_figure", "replan_figure", "replan_times", "robots_figure", "table3_figure",
           "throughput_figure"]

_C = {"ltlreact": "#0072B2", "exact": "#D55E00", "naive": "#009E73", "mtstar": "#CC79A7",
      "paper": "#000000", "wait": "#0072B2", "preempt": "#E69F00"}
_ROBOT_MARK = {1: "o", 2: "s", 3: "^"}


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
    budget = number(pick(b.raw, "summary", "budget", "time_s")) or 8.0
    names = {"fast": "ltlreact", "exact": "exact", "naive": "naive"}
    for case in b.raw.get("cases") or ():
        res = case.get("result") or {}
        eng, k = res.get("engine"), int(res.get("robots") or 1)
        if eng not in names:
            continue
        pts = [(p["grid"], p["seconds"]) for p in res.get("points") or ()
               if p.get("status") == "ok" and number(p.get("seconds"))]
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
            ours = [number(pick(r, "ours", "time_s_median")) for r in sel]
            ax.plot(xs, ours, color=_C["ltlreact"], marker=mark, markersize=3.5,
                    linestyle=ls, linewidth=1.0)
            theirs = [measured.get((str(r["map"]), query)) if src is not None
                      else number(pick(r, "mtstar", "time_s")) for r in sel]
            if any(t is not None for t in theirs):
                ax.plot([x for x, t in zip(xs, theirs, strict=True) if t is not None],
                        [t for t in theirs if t is not None], color=_C["mtstar"],
                        marker=mark, markersize=3.5, linestyle=ls, linewidth=1.0)
            ex = [(x, number(pick(r, "exact", "time_s"))) for x, r in zip(xs, sel, strict=True)
                  if pick(r, "exact", "finished")]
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
                        [number(pick(r, "ours", "time_s_median")) for r in rows],
                        color=_C["ltlreact"], marker="s", markersize=3.5, linestyle="--",
                        linewidth=1.0)
                hs.append(Line2D([], [], color=_C["ltlreact"], marker="s", markersize=3.5,
                                 linestyle="--", label="ltlreact, MT* 9 × 9, phi2"))
                theirs = [(int(r["robots"]), measured.get((str(r["map"]), "phi2"))
                           if src is not None else number(pick(r, "mtstar", "time_s")))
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
                t = number(r.get("total_cold_s_median"))
                if row is not None and t is not None and row.ws == 40:
                    n = sum(int(x) for x in row.robots.split("+"))
                    rpts.append((n, t, number(r.get("paper_pt_s"))))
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
    rows = list(pick(b.raw, "summary", "rows") or ())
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
                    d = pick(get(r), key)
                    mean, sd = number(pick(d, "mean")), number(pick(d, "sd")) or 0.0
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
    table3 layout) or ``cases[].result.replan_times_s`` (the stretch
    benchmark's: every re-plan's time, initial plans apart).
    """
    out: dict[str, list[float]] = {}
    for c in b.raw.get("cases") or ():
        res = c.get("result") or {}
        if not isinstance(res, Mapping):
            continue
        row = str(res.get("row") or pick(c, "params", "row"))
        direct = res.get("replan_times_s")
        if isinstance(direct, (list, tuple)):
            vals = [number(v) for v in direct]
            out.setdefault(row, []).extend(v for v in vals if v is not None and v > 0)
            continue
        for resp in res.get("responses") or ():
            groups = resp.get("groups") or ()
            vals = [number(g.get("planning_s")) for g in groups] if groups else \
                [number(resp.get("planning_s"))]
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
                total = sum(number(sec.get(x)) or 0.0 for x in ("read_trace", "check_both_routes"))
                if total and number(r.get("steps")):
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
            ax.bar(range(len(runs)), [number(r.get("examples_per_min")) or 0 for r in runs],
                   width=0.5, color=_C["preempt"])
            ax.set_xticks(range(len(runs)), [mt(p) for p in pol])
            _log_axes(ax, "policy", "examples per minute",
                      f"{'(b) ' if mon is not None else ''}fuzzer ({fz.raw.get('jobs', '?')} "
                      "jobs)")
            ax.set_yscale("linear")
            hs.append(patches.Patch(color=_C["preempt"], label="fuzz examples/min"))
        return _finish(fig, hs, w, h)
