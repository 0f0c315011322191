"""The report's figures: the timeline (like Fig. 3) and the plan epochs (like Figs. 4, 5).

Singh & Saha, Sec. IV-A/B: Fig. 3 is a global timeline of sensor changes,
planner invocations and dispatches; Figs. 4 and 5 draw the grid with its
obstacles and propositions and the robots' plans at successive re-plans.
Figures use matplotlib's Agg backend (no display), the Okabe-Ito palette
(colour-blind safe; M. Okabe and K. Ito, "Color Universal Design", 2008),
line styles as well as colours, labelled axes and legends. Each function
returns a :class:`matplotlib.figure.Figure`; :func:`save` writes it in the
asked formats (vector ``pdf``/``svg`` for LaTeX, ``png`` for the web).
"""

from __future__ import annotations

import io
import math
from collections.abc import Callable, Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")

from matplotlib import patches, patheffects  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402

from ltlreact.fileio import write_bytes_atomic  # noqa: E402
from ltlreact.report.data import RunData  # noqa: E402
from ltlreact.report.escape import mathtext as mt  # noqa: E402
from ltlreact.report.metrics import (  # noqa: E402
    PHASES,
    Window,
    epochs,
    group_key,
    groups_of,
    robot_phases,
    suffix_restarts,
    timeline_window,
)
from ltlreact.report.style import RC, fit_legend, inches, legend_height, wrap  # noqa: E402

__all__ = ["MAX_PANELS", "OKABE_ITO", "PHASE_COLOURS", "ROBOT_STYLES", "changing_sensors",
           "png_bytes", "save", "timeline", "trajectories"]

#: The Okabe-Ito palette, by name.
OKABE_ITO = {"black": "#000000", "orange": "#E69F00", "sky": "#56B4E9", "green": "#009E73",
             "yellow": "#F0E442", "blue": "#0072B2", "vermillion": "#D55E00",
             "purple": "#CC79A7", "grey": "#999999"}

#: Robot colours then line styles: colour i % 7, dash pattern i // 7.
ROBOT_STYLES = ("#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#000000")

#: Timeline colour (and hatch) of each robot phase.
PHASE_COLOURS: Mapping[str, tuple[str, str]] = {
    "prefix": ("#E69F00", ""), "suffix": ("#0072B2", ""), "planning": ("#FFFFFF", "////"),
    "idle": ("#DDDDDD", ""), "no plan": ("#D55E00", "xx"), "start": ("#FFFFFF", "")}

#: At most this many plan-epoch panels are drawn (the first ones; the report says so).
MAX_PANELS = 12

_RC: Any = RC


def _robot_colour(i: int) -> str:
    return ROBOT_STYLES[i % len(ROBOT_STYLES)]


def _segments(values: Sequence[Any]) -> list[tuple[int, int, Any]]:
    """Return ``(start, end, value)`` runs of equal values (``end`` exclusive)."""
    out: list[tuple[int, int, Any]] = []
    start = 0
    for t in range(1, len(values) + 1):
        if t == len(values) or values[t] != values[start]:
            out.append((start, t, values[start]))
            start = t
    return out


def _abnormal(run: RunData, sensor: str) -> bool:
    """Return the sensor value the timeline shades (the non-normal one, else True)."""
    env = run.spec.environment if run.spec is not None else {}
    return not env[sensor].normal if sensor in env else True


def timeline(run: RunData, *, width: str | float = "page",
             window: tuple[int, int | None] | None = None) -> Figure:
    """Return the run's global timeline: sensors, planner per group, robots' phases.

    ``width`` is ``column`` (3.5 in), ``page`` (7 in) or inches; ``window``
    ``(start, end)`` the steps to draw (default: :func:`~ltlreact.report.metrics.timeline_window`,
    the stem, the events and one suffix loop, the repetitions after it marked).
    Only sensors that change in the run get a lane.
    """
    with matplotlib.rc_context(_RC):
        return _timeline(run, inches(width), timeline_window(run, window))


def changing_sensors(run: RunData) -> tuple[str, ...]:
    """Return the sensors whose value changes in the run (or that start shaded)."""
    out = []
    for s in run.sensors:
        vals = run.sensor_values(s)
        if len(set(vals)) > 1 or (vals and vals[0] == _abnormal(run, s)):
            out.append(s)
    return tuple(out)


def _timeline(run: RunData, width: float, win: Window) -> Figure:
    groups = groups_of(run)
    phases = robot_phases(run)
    sensors = changing_sensors(run)
    lanes: list[tuple[str, str]] = [("sensor", s) for s in sensors]
    lanes += [("group", g.name) for g in groups]
    lanes += [("robot", r) for r in run.robots]
    height = 0.19 * len(lanes) + 1.25
    fig = Figure(figsize=(width, height), layout="constrained")
    ax = fig.add_subplot()
    ys = {lane: len(lanes) - 1 - i for i, lane in enumerate(lanes)}
    _sensor_lanes(ax, run, sensors, ys)
    _planner_lanes(ax, run, groups, ys, win)
    _robot_lanes(ax, run, phases, ys, win)
    _timeline_axes(ax, run, groups, lanes, ys, win)
    leg = fit_legend(fig, _timeline_legend(run, phases, win), max_ncol=3 if width < 5 else 4)
    title = wrap(f"Timeline of {run.name}: sensors, planner invocations, robots", width * 0.95)
    fig.suptitle(mt(title), fontsize=8)
    extra = legend_height(fig, leg) + 0.16 * title.count("\n")
    fig.set_figheight(height + extra + (0.15 if win.end < win.n and width < 5 else 0))
    return fig


#: Height of a timeline bar, in lanes.
_BAR = 0.7


def _sensor_lanes(ax: Any, run: RunData, sensors: Sequence[str],
                  ys: Mapping[tuple[str, str], int]) -> None:
    """Shade each sensor's lane where it is in its non-normal state."""
    for s in sensors:
        y = ys[("sensor", s)]
        shade = _abnormal(run, s)
        for a, b, v in _segments(run.sensor_values(s)):
            if v == shade:
                ax.broken_barh([(a, b - a)], (y - _BAR / 2, _BAR), facecolors=OKABE_ITO["purple"],
                               edgecolor="none")


def _planner_lanes(ax: Any, run: RunData, groups: Sequence[Any],
                   ys: Mapping[tuple[str, str], int], win: Window) -> None:
    """Draw each group's planner invocations (request to dispatch) and the dispatches.

    A bar is at least 1/120 of the window wide, so a plan computed within a
    step still reads at print size.
    """
    least = max((win.end - win.start) / 120, 0.8)
    for g in groups:
        y = ys[("group", g.name)]
        for p in run.planning:
            if p.get("group") != g.name:
                continue
            step, req = int(p["step"]), int(p.get("requested", p["step"]))
            if step < win.start or req >= win.end:
                continue
            ok = p.get("outcome") in ("planned", "idle")
            ax.broken_barh([(req, max(step - req, least))], (y - _BAR / 2, _BAR),
                           facecolors=OKABE_ITO["green"] if ok else OKABE_ITO["vermillion"],
                           edgecolor="black", linewidth=0.5)
            ax.plot([step], [y + _BAR / 2 + 0.12], marker="v", color="black", markersize=4,
                    linestyle="none", zorder=4)


def _robot_lanes(ax: Any, run: RunData, phases: Mapping[str, Sequence[str]],
                 ys: Mapping[tuple[str, str], int], win: Window) -> None:
    """Draw each robot's phases, its suffix restarts, the loop start and the events."""
    restarts = suffix_restarts(run)
    for r in run.robots:
        y = ys[("robot", r)]
        for a, b, ph in _segments(phases[r]):
            colour, hatch = PHASE_COLOURS[ph]
            ax.broken_barh([(a, b - a)], (y - _BAR / 2, _BAR), facecolors=colour, hatch=hatch,
                           edgecolor="#555555" if hatch or ph == "start" else "none",
                           linewidth=0.4)
        shown = [t for t in restarts[r] if win.start <= t < win.end]
        if shown:
            ax.vlines(shown, y - _BAR / 2, y + _BAR / 2, colors="white", linewidth=0.9)
    if run.loop_start is not None and win.start <= run.loop_start < win.end:
        ax.axvline(run.loop_start, color="black", linestyle=":", linewidth=1.0)
    for e in run.events:
        if e.get("type") == "event" and e.get("set") and win.start <= int(e["step"]) < win.end:
            ax.axvline(int(e["step"]), color=OKABE_ITO["purple"], linewidth=0.6, alpha=0.7)


def _timeline_axes(ax: Any, run: RunData, groups: Sequence[Any],
                   lanes: Sequence[tuple[str, str]], ys: Mapping[tuple[str, str], int],
                   win: Window) -> None:
    """Label the lanes, set the window and grid, separate the kinds of lane, mark the skip."""
    labels = []
    for kind, name in lanes:
        if kind == "sensor":
            labels.append(f"{name} = {'T' if _abnormal(run, name) else 'F'}")
        elif kind == "group":
            g = next(x for x in groups if x.name == name)
            robots = ", ".join(g.robots)
            labels.append(f"planner {name}" + (f" ({robots})" if len(robots) <= 14 else ""))
        else:
            labels.append(f"robot {name}")
    ax.set_yticks([ys[lane] for lane in lanes], [mt(x) for x in labels])
    ax.set_ylim(-0.7, len(lanes) - 0.1)
    ax.set_xlim(win.start, win.end)
    ax.tick_params(axis="y", length=0, pad=2)
    label = "time step"
    if win.end < win.n:
        label += (f" (steps {win.end:,}\u2013{win.n - 1:,} not drawn: "
                  + ("the suffix loops repeat)" if win.why != "given" else "outside --window)"))
        for x in (1.0 - 0.008, 1.0 + 0.002):      # a break mark on the right end of the axis
            ax.plot([x - 0.006, x + 0.006], [-0.025, 0.025], transform=ax.transAxes,
                    color="black", linewidth=0.8, clip_on=False)
    if win.start > 0:
        label = f"{label}; steps 0\u2013{win.start - 1:,} not drawn"
    ax.set_xlabel(wrap(label, ax.figure.get_figwidth() * 0.62))
    ax.grid(axis="x", color="#DDDDDD", linewidth=0.5)
    ax.set_axisbelow(True)
    for sep in (len(run.robots) - 0.5, len(run.robots) + len(groups) - 0.5):
        if 0 < sep < len(lanes) - 0.5:
            ax.axhline(sep, color="#888888", linewidth=0.6)


def _timeline_legend(run: RunData, phases: Mapping[str, Sequence[str]],
                     win: Window) -> list[Any]:
    """Return the timeline's legend handles (robot phases: only those drawn)."""
    handles = [patches.Patch(facecolor=OKABE_ITO["purple"], label="sensor in shaded state"),
               patches.Patch(facecolor=OKABE_ITO["green"], edgecolor="black", linewidth=0.5,
                             label="planner computing"),
               Line2D([], [], marker="v", color="black", linestyle="none", markersize=4,
                      label="plan dispatched")]
    if any(p.get("outcome") not in ("planned", "idle") for p in run.planning
           if "group" in p):
        handles.append(patches.Patch(facecolor=OKABE_ITO["vermillion"], edgecolor="black",
                                     linewidth=0.5, label="planner failed"))
    if run.loop_start is not None and win.start <= run.loop_start < win.end:
        what = "product lasso" if run.periods is not None else "lasso: loop"
        handles.append(Line2D([], [], color="black", linestyle=":", linewidth=1.0,
                              label=f"{what} from t = {run.loop_start}"))
    handles.append(Line2D([], [], color=OKABE_ITO["purple"], linewidth=0.8,
                          label="sensor event"))
    used = {ph for r in run.robots for ph in phases[r][win.start:win.end]}
    names = {"prefix": "robot: prefix", "suffix": "robot: suffix loop (tick: again)",
             "planning": "robot: waiting for a plan", "idle": "robot: idle (no active query)",
             "no plan": "robot: no plan (planner failed)", "start": "robot: before first plan"}
    for ph in PHASES:
        if ph in used:
            colour, hatch = PHASE_COLOURS[ph]
            handles.append(patches.Patch(facecolor=colour, hatch=hatch, edgecolor="#555555",
                                         linewidth=0.4, label=names[ph]))
    return handles


def _grid_geometry(run: RunData) -> tuple[Any, frozenset[Any], dict[str, tuple[Any, ...]]]:
    from ltlreact.spec import geometry as geo

    spec = run.spec
    ws = spec.workspace
    obstacles = geo.obstacles(ws) if ws.grid is not None else frozenset()
    cells = {p: tuple(v.cells or ()) for p, v in spec.propositions.items()}
    return ws, obstacles, cells


def _xy(c: Any) -> tuple[float, float]:
    return float(c[0]), float(c[1])


def _node(c: Any) -> Any:
    return tuple(c) if isinstance(c, list | tuple) else c


def _plan_paths(rec: Mapping[str, Any], robot: str) -> tuple[list[Any], list[Any]] | None:
    if rec.get("outcome") != "planned" or "suffix" not in rec or robot not in rec["robots"]:
        return None
    k = list(rec["robots"]).index(robot)
    pre = [_node(js[k]) for js in rec.get("prefix", ())]
    suf = [_node(js[k]) for js in rec["suffix"]]
    return pre, suf


def _graph_layout(ws: Any) -> dict[Any, tuple[float, float]]:
    """Return node positions of a roadmap in [0, 10]^2 (networkx, seeded: reproducible)."""
    import networkx as nx

    g = nx.Graph()
    g.add_nodes_from(ws.graph.nodes)
    g.add_edges_from((u, v) for u, v, _c in ws.graph.edges)
    raw = nx.spring_layout(g, seed=0)
    xs = [p[0] for p in raw.values()]
    ys = [p[1] for p in raw.values()]
    span = max(max(xs) - min(xs), max(ys) - min(ys), 1e-9)
    return {n: (float((p[0] - min(xs)) / span * 10), float((p[1] - min(ys)) / span * 10))
            for n, p in raw.items()}


def _draw_graph(ax: Any, ws: Any, layout: Mapping[Any, tuple[float, float]]) -> None:
    for u, v, _c in ws.graph.edges:
        (x0, y0), (x1, y1) = layout[u], layout[v]
        ax.plot([x0, x1], [y0, y1], color="#BBBBBB", linewidth=2.5, zorder=0,
                solid_capstyle="round")
    for n, (x, y) in layout.items():
        ax.text(x, y + 0.45, mt(n), fontsize=7, ha="center", va="bottom", color="#333333")
    ax.set_xlim(-1, 11)
    ax.set_ylim(-1, 11)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    ax.set_xlabel("roadmap (layout: networkx spring, seed 0)", labelpad=2)


def _dedupe(path: Sequence[Any]) -> list[Any]:
    out: list[Any] = []
    for c in path:
        if not out or out[-1] != c:
            out.append(c)
    return out


def trajectories(run: RunData, *, max_panels: int = MAX_PANELS,
                 width: str | float = "page") -> Figure:
    """Return one panel per plan epoch: grid, obstacles, propositions, prefixes and suffixes.

    Prefixes are dashed, suffix loops solid with arrows; robots of one cell
    are drawn slightly apart so their paths stay visible.
    """
    with matplotlib.rc_context(_RC):
        return _trajectories(run, max_panels, inches(width))


def _trajectories(run: RunData, max_panels: int, fig_width: float) -> Figure:
    if run.spec is None:
        return _message_figure("trajectory panels need the run's spec")
    ws, obstacles, prop_cells = _grid_geometry(run)
    layout = _graph_layout(ws) if ws.grid is None else None
    size = ws.grid.size if ws.grid is not None else (11, 11)

    def pos(c: Any) -> tuple[float, float]:
        return layout[c] if layout is not None else _xy(c)

    eps = epochs(run)[:max_panels]
    if not eps:
        return _message_figure("no plan was made in this run")
    column = fig_width < 5
    ncols = min(len(eps), 2 if column or size[0] > 1.3 * size[1] else 3)
    nrows = math.ceil(len(eps) / ncols)
    aspect = size[1] / size[0]
    width = min(fig_width, 3.5) if ncols == 1 else fig_width   # one map: one column
    column = column or ncols == 1
    panel = width / ncols
    fig = Figure(figsize=(width, (panel * aspect + 0.35) * nrows + (1.3 if column else 0.8)),
                 layout="constrained")
    axes = fig.subplots(nrows, ncols, squeeze=False)
    robots = run.robots
    offset = {r: (i - (len(robots) - 1) / 2) * min(0.5 / max(len(robots), 1), 0.15)
              for i, r in enumerate(robots)}
    near = {p: v.near_sensor for p, v in run.spec.propositions.items() if v.near_sensor}
    # a cell label of 7 pt needs a cell of about 12 pt at the printed size
    small = layout is None and panel * 0.8 / max(size[0], size[1]) * 72 >= 12
    occupied: list[set[Any]] = []
    for ep in eps:
        t = min(ep.step, len(run.steps) - 1)
        here = {_as_tuple(run.cells(r)[t]) for r in robots}
        here |= {_as_tuple(pp[1][0]) for rec in ep.plans.values() for r in robots
                 if r in rec.get("robots", ()) and (pp := _plan_paths(rec, r)) is not None}
        occupied.append(here)
    stays = False
    for k, ep in enumerate(eps):
        ax = axes[k // ncols][k % ncols]
        if layout is None:
            _draw_grid(ax, size, obstacles, ylabel=k % ncols == 0)
        else:
            _draw_graph(ax, ws, layout)
        _draw_props(ax, run, ep.step, prop_cells, near, small, pos, occupied[k])
        for i, r in enumerate(robots):
            rec = next((p for p in ep.plans.values() if r in p.get("robots", ())), None)
            here = run.cells(r)[min(ep.step, len(run.steps) - 1)]
            stays |= _draw_robot(ax, r, _robot_colour(i), offset[r], here,
                                 _plan_paths(rec, r) if rec is not None else None, pos)
        ax.set_title(mt(_panel_title(k, ep.step, ep.changed, ep.plans, width=int(panel * 15))),
                     fontsize=7)
    for k in range(len(eps), nrows * ncols):
        axes[k // ncols][k % ncols].set_axis_off()
    handles = _trajectory_legend(run, eps, near, stays=stays, obstacles=bool(obstacles))
    fit_legend(fig, handles, max_ncol=3 if column else 6)
    return fig


def _as_tuple(c: Any) -> Any:
    return tuple(c) if isinstance(c, list | tuple) else c


def _draw_robot(ax: Any, robot: str, colour: str, d: float, here: Any,
                paths: tuple[list[Any], list[Any]] | None,
                pos: Callable[[Any], tuple[float, float]]) -> bool:
    """Draw one robot's prefix (dashed), suffix loop and cell; return whether it stays put."""
    stays = False
    if paths is not None:
        pre, suf = paths
        pre_line = _dedupe([*pre, suf[0]])
        if len(pre_line) > 1:
            xs, ys = zip(*[pos(c) for c in pre_line], strict=True)
            ax.plot([x + d for x in xs], [y + d for y in ys], color=colour,
                    linestyle=(0, (3, 2)), linewidth=1.1)
        loop = _dedupe([*suf, suf[0]])
        if len(loop) == 1:
            lx, ly = pos(loop[0])
            ax.plot([lx + d], [ly + d], marker="o", markersize=11, color=colour,
                    fillstyle="none", markeredgewidth=1.3, linestyle="none")
            stays = True
        if len(loop) > 1:
            xs, ys = zip(*[pos(c) for c in loop], strict=True)
            ax.plot([x + d for x in xs], [y + d for y in ys], color=colour, linewidth=1.5)
            _arrows(ax, [pos(c) for c in loop], d, d, colour)
        sx, sy = pos(suf[0])
        ax.plot([sx + d], [sy + d], marker="s", markersize=4, color=colour,
                markeredgecolor="black", markeredgewidth=0.4)
    hx, hy = pos(here)
    ax.plot([hx + d], [hy + d], marker="o", markersize=6, color=colour,
            markeredgecolor="black", markeredgewidth=0.6, zorder=5)
    ax.annotate(mt(robot), (hx + d, hy + d), xytext=(3, 3), textcoords="offset points",
                fontsize=7, fontweight="bold", color=colour, zorder=6,
                path_effects=[patheffects.withStroke(linewidth=1.5, foreground="white")])
    return stays


def _trajectory_legend(run: RunData, eps: Sequence[Any], near: Mapping[str, str], *,
                       stays: bool, obstacles: bool) -> list[Any]:
    """Return the legend handles of the plan-epoch panels."""
    handles: list[Any] = [Line2D([], [], color=_robot_colour(i), linewidth=1.5, label=mt(r))
                          for i, r in enumerate(run.robots)]
    handles += [Line2D([], [], color="black", linestyle=(0, (3, 2)), label="prefix"),
                Line2D([], [], color="black", linewidth=1.5, label="suffix loop"),
                Line2D([], [], marker="o", color="grey", linestyle="none",
                       markeredgecolor="black", label="robot at dispatch"),
                Line2D([], [], marker="s", color="grey", linestyle="none",
                       markeredgecolor="black", markersize=4, label="suffix start"),
                *([Line2D([], [], marker="o", color="grey", fillstyle="none",
                          linestyle="none", markersize=9, markeredgewidth=1.3,
                          label="stays there (one-cell suffix)")] if stays else []),
                *([patches.Patch(facecolor="black", label="obstacle")] if obstacles else []),
                patches.Patch(facecolor=OKABE_ITO["yellow"], edgecolor="#8a7f00",
                              label="proposition cell")]
    if any(run.location(s, min(ep.step, len(run.steps) - 1)) is not None
           for ep in eps for s in near.values()):
        handles.append(Line2D([], [], marker="*", color=OKABE_ITO["vermillion"],
                              linestyle="none", markersize=8, label="sensor location"))
    return handles


def _panel_title(k: int, step: int, changed: Sequence[str],
                 plans: Mapping[str, Mapping[str, Any]], width: int) -> str:
    """Return a two-line panel title that fits ``width`` characters per line.

    >>> print(_panel_title(0, 5, ["g1", "g2", "g3"], {"g1": {"active": ["a"]}}, 30))
    (a) t = 5: 3 groups re-planned
    g1: a; g2: idle; g3: idle
    """
    tag = chr(97 + k) if k < 26 else str(k)
    who = ", ".join(changed) if len(changed) <= 2 else f"{len(changed)} groups"
    active = "; ".join(f"{g}: {', '.join(plans.get(g, {}).get('active', ())) or 'idle'}"
                       for g in sorted(changed, key=group_key))
    first = f"({tag}) t = {step}: {who} re-planned"
    if len(active) > width:
        active = active[: max(width - 1, 1)] + "…"
    return f"{first}\n{active}"


def _draw_grid(ax: Any, size: Sequence[int], obstacles: Iterable[Any], *,
               ylabel: bool = True) -> None:
    for c in obstacles:
        ax.add_patch(patches.Rectangle((c[0] - 0.5, c[1] - 0.5), 1, 1, facecolor="black",
                                       edgecolor="none"))
    ax.set_xlim(-0.5, size[0] - 0.5)
    ax.set_ylim(-0.5, size[1] - 0.5)
    ax.set_aspect("equal")
    step = 1 if max(size[:2]) <= 12 else (2 if max(size[:2]) <= 24 else 5)
    ax.set_xticks(range(0, size[0], step))
    ax.set_yticks(range(0, size[1], step))
    ax.vlines([x - 0.5 for x in range(size[0] + 1)], -0.5, size[1] - 0.5, colors="#E5E5E5",
              linewidth=0.4, zorder=0)
    ax.hlines([y - 0.5 for y in range(size[1] + 1)], -0.5, size[0] - 0.5, colors="#E5E5E5",
              linewidth=0.4, zorder=0)
    ax.tick_params(length=2, pad=1)
    ax.set_xlabel("x", labelpad=1)
    if ylabel:
        ax.set_ylabel("y", labelpad=1)


def _draw_props(ax: Any, run: RunData, t: int, cells: Mapping[str, Sequence[Any]],
                near: Mapping[str, str], label: bool,
                pos: Callable[[Any], tuple[float, float]] | None = None,
                occupied: set[Any] | frozenset[Any] = frozenset()) -> None:
    """Draw the proposition cells and their names (7 pt).

    A name goes in the lower part of its cell; where a robot or a suffix
    start is drawn in the cell, the name moves just below the cell (above it
    in the bottom row), so no name sits under a marker.
    """
    if run.spec.workspace.grid is None and pos is not None:
        _draw_graph_props(ax, cells, pos)
        return
    from ltlreact.spec import geometry as geo

    t = min(t, len(run.steps) - 1)
    shown: dict[Any, list[str]] = {}
    for p, cs in cells.items():
        for c in cs:
            shown.setdefault(tuple(c), []).append(p)
    size = run.spec.workspace.grid.size
    font = 7.0
    around: set[Any] = set()
    for p, s in near.items():
        loc = run.location(s, t)
        if loc is not None:
            for c in geo.adjacent(run.spec.workspace, loc):
                shown.setdefault(tuple(c), []).append(p)
                around.add(tuple(c))
            ax.plot([loc[0]], [loc[1]], marker="*", markersize=9, color=OKABE_ITO["vermillion"],
                    markeredgecolor="black", markeredgewidth=0.4, zorder=4)
            if label:     # one label for the cells around the sensor, not one per cell
                ax.annotate(mt(p), (loc[0], loc[1]), xytext=(5, -8), textcoords="offset points",
                            fontsize=font, color=OKABE_ITO["vermillion"], zorder=4,
                            annotation_clip=True,
                            path_effects=[patheffects.withStroke(linewidth=1.5,
                                                                 foreground="white")])
    for c, ps in shown.items():
        ax.add_patch(patches.Rectangle((c[0] - 0.5, c[1] - 0.5), 1, 1,
                                       facecolor=OKABE_ITO["yellow"], alpha=0.55,
                                       edgecolor="#8a7f00", linewidth=0.4))
        static = sorted(set(ps) - (set(near) if c in around else set()))
        if label and static:
            x, ha = (c[0] - 0.45, "left") if c[0] == 0 else \
                (c[0] + 0.45, "right") if c[0] == size[0] - 1 else (c[0], "center")
            y, va = c[1] - 0.46, "bottom"
            if c in occupied:
                y, va = (c[1] + 0.55, "bottom") if c[1] == 0 else (c[1] - 0.55, "top")
            ax.text(x, y, mt("/".join(static)), fontsize=font, ha=ha, va=va,
                    color="#333333", zorder=6, clip_on=True,
                    path_effects=[patheffects.withStroke(linewidth=1.5, foreground="white")])


def _draw_graph_props(ax: Any, cells: Mapping[str, Sequence[Any]],
                      pos: Callable[[Any], tuple[float, float]]) -> None:
    shown: dict[Any, list[str]] = {}
    for p, cs in cells.items():
        for c in cs:
            shown.setdefault(c, []).append(p)
    for c, ps in shown.items():
        x, y = pos(c)
        ax.plot([x], [y], marker="s", markersize=11, color=OKABE_ITO["yellow"], alpha=0.7,
                markeredgecolor="#8a7f00", zorder=1)
        ax.text(x, y - 0.5, mt("/".join(sorted(ps))), fontsize=7, ha="center", va="top",
                color="#333333")


def _arrows(ax: Any, loop: Sequence[tuple[float, float]], dx: float, dy: float,
            colour: str) -> None:
    n = len(loop) - 1
    for j in range(0, n, max(1, n // 4)):
        (x0, y0), (x1, y1) = loop[j], loop[j + 1]
        ax.annotate("", xy=((x0 + x1) / 2 + dx + (x1 - x0) * 0.15,
                            (y0 + y1) / 2 + dy + (y1 - y0) * 0.15),
                    xytext=((x0 + x1) / 2 + dx, (y0 + y1) / 2 + dy),
                    arrowprops={"arrowstyle": "-|>", "color": colour, "lw": 0,
                                "mutation_scale": 8})


def _message_figure(text: str, width: float = 3.5) -> Figure:
    fig = Figure(figsize=(width, 1))
    fig.text(0.5, 0.5, mt(text), ha="center", va="center")
    return fig


def save(fig: Figure, base: Path, formats: Iterable[str]) -> dict[str, Path]:
    """Write ``fig`` as ``base.<fmt>`` for each raster/vector format; return the paths."""
    out = {}
    for fmt in sorted(formats, key=lambda f: f != "png"):
        path = base.with_suffix(f".{fmt}")
        kwargs: dict[str, Any] = {"dpi": 150} if fmt == "png" else {}
        if fmt == "pdf":
            kwargs["metadata"] = {"CreationDate": None}
        if fmt == "svg":
            kwargs["metadata"] = {"Date": None}
        buf = io.BytesIO()
        fig.savefig(buf, format=fmt, **kwargs)
        fig.set_layout_engine("none")   # the layout is done once; later formats reuse it
        out[fmt] = write_bytes_atomic(path, buf.getvalue())
    return out


def png_bytes(fig: Figure, dpi: int = 150) -> bytes:
    """Return ``fig`` as PNG bytes (for embedding in HTML)."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    fig.set_layout_engine("none")
    return buf.getvalue()
