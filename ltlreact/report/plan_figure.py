"""The figure of ``ltlreact plan --plot``: the workspace and every robot's planned lasso.

A grid is drawn with its obstacles and proposition cells, a roadmap as a
seeded spring layout with its labelled nodes; each robot's prefix is dashed
and its suffix solid (docs/cli.md). Matplotlib runs headless (Agg).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, cast

from ltlreact.errors import LtlreactError
from ltlreact.fileio import write_bytes_atomic
from ltlreact.planner import Plan
from ltlreact.report.escape import mathtext as mt

__all__ = ["check_plottable", "plot_plans"]


def check_plottable(spec: Any, path: Path) -> None:
    """Raise, before any planning, when ``--plot`` cannot draw ``spec`` to ``path``."""
    grid = spec.workspace.grid
    if grid is not None and len(grid.size) != 2:
        raise LtlreactError("--plot draws 2-D grids and graphs, not 3-D workspaces",
                            hint="drop --plot, or plan a 2-D projection of the workspace")
    if path.suffix.lower() not in (".png", ".svg", ".pdf"):
        raise LtlreactError(f"--plot {path}: unknown format {path.suffix or '(none)'!r}",
                            hint="end the file name in .png, .svg or .pdf")
    if not path.parent.is_dir():
        raise LtlreactError(f"--plot {path}: the folder {path.parent} does not exist",
                            hint="create it first, or write the plot elsewhere")


def plot_plans(spec: Any, ts: dict[str, Any], plans: list[Plan], path: Path) -> None:
    """Draw the grid, obstacles, propositions and each robot's prefix and suffix to ``path``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ltlreact.workspace import proposition_cells

    check_plottable(spec, path)
    if spec.workspace.graph is not None:
        _plot_graph(spec, ts, plans, path)
        return
    grid = spec.workspace.grid
    w, h = grid.size
    fig, ax = plt.subplots(figsize=(max(6.0, w * 0.35), max(6.0, h * 0.35)))
    ax.set_xlim(-0.5, w - 0.5)
    ax.set_ylim(-0.5, h - 0.5)
    ax.set_aspect("equal")
    ax.set_xticks(range(w))
    ax.set_yticks(range(h))
    ax.tick_params(labelsize=7)
    ax.grid(True, color="0.9", linewidth=0.5)
    for x, y in spec.obstacles:
        ax.add_patch(plt.Rectangle((x - 0.5, y - 0.5), 1, 1, color="0.2"))
    for name, cells in proposition_cells(spec).items():
        for c in cells:
            if isinstance(c, tuple) and len(c) == 2:
                ax.add_patch(plt.Rectangle((c[0] - 0.5, c[1] - 0.5), 1, 1, color="#ffe9a8",
                                           zorder=0))
                ax.text(c[0], c[1] - 0.46, mt(name), ha="center", va="bottom", fontsize=7,
                        zorder=3)
    colours = plt.get_cmap("tab10")
    k = 0
    stays = False
    for p in plans:
        for r in p.robots:
            pre_nodes, suf_nodes = p.path_of(r)
            pre = [cast(tuple[int, int], c) for c in pre_nodes]
            suf = [cast(tuple[int, int], c) for c in suf_nodes]
            col = colours(k % 10)
            k += 1
            start = cast(tuple[int, int], ts[r].start)
            ax.plot([start[0]], [start[1]], "o", color=col, markersize=7, zorder=4,
                    label=mt(f"{r} (start)"))
            if pre:
                line = list(pre) + [suf[0]]
                ax.plot([c[0] for c in line], [c[1] for c in line], "--", color=col,
                        linewidth=1.2, zorder=2)
            loop = list(suf) + [suf[0]]
            jitter = (k % 5 - 2) * 0.06
            ax.plot([c[0] + jitter for c in loop], [c[1] + jitter for c in loop], "-",
                    color=col, linewidth=2.0, alpha=0.8, zorder=2, label=mt(f"{r} suffix"))
            if len(set(suf)) == 1:
                stays = True
                ax.plot([suf[0][0]], [suf[0][1]], "o", color=col, markersize=13,
                        fillstyle="none", markeredgewidth=1.6, zorder=4)
    ax.set_title(mt(f"{spec.name or 'plan'}: prefix dashed, suffix solid"), fontsize=9)
    ax.legend(handles=_legend_handles(ax, stays), fontsize=7, loc="upper left",
              bbox_to_anchor=(1.01, 1.0))
    fig.tight_layout()
    _save(fig, path)
    plt.close(fig)


def _plot_graph(spec: Any, ts: dict[str, Any], plans: list[Plan], path: Path) -> None:
    """Draw a roadmap workspace (a seeded layout), its propositions and the plans' walks."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import networkx as nx

    from ltlreact.workspace import proposition_cells

    g = spec.workspace.graph
    graph = nx.Graph()
    graph.add_nodes_from(g.nodes)
    graph.add_edges_from((u, v) for u, v, _ in g.edges)
    pos = nx.spring_layout(graph, seed=0)
    fig, ax = plt.subplots(figsize=(7.0, 6.0))
    nx.draw_networkx_edges(graph, pos, ax=ax, edge_color="0.8", width=1.0)
    labelled = {c for cells in proposition_cells(spec).values() for c in cells}
    nx.draw_networkx_nodes(graph, pos, ax=ax, node_size=220,
                           node_color=["#ffe9a8" if n in labelled else "0.93" for n in graph])
    names: dict[Any, list[str]] = {}
    for name, cells in proposition_cells(spec).items():
        for c in cells:
            names.setdefault(c, []).append(name)
    nx.draw_networkx_labels(graph, pos, ax=ax, font_size=7,
                            labels={n: mt("\n".join([str(n), *names.get(n, [])]))
                                    for n in graph})
    colours = plt.get_cmap("tab10")
    k = 0
    stays = False
    for p in plans:
        for r in p.robots:
            pre, suf = p.path_of(r)
            col = colours(k % 10)
            k += 1
            start = ts[r].start
            ax.plot(*pos[start], "o", color=col, markersize=11, fillstyle="none",
                    markeredgewidth=2, zorder=4, label=mt(f"{r} start"))
            if pre:
                walk = [start, *pre, suf[0]] if pre[0] != start else [*pre, suf[0]]
                ax.plot([pos[n][0] for n in walk], [pos[n][1] for n in walk], "--", color=col,
                        linewidth=1.2, zorder=2)
            loop = [*suf, suf[0]]
            ax.plot([pos[n][0] for n in loop], [pos[n][1] for n in loop], "-", color=col,
                    linewidth=2.2, alpha=0.8, zorder=3, label=mt(f"{r} suffix"))
            if len(set(suf)) == 1:
                stays = True
                ax.plot(*pos[suf[0]], "o", color=col, markersize=17, fillstyle="none",
                        markeredgewidth=1.6, zorder=4)
    ax.set_title(mt(f"{spec.name or 'plan'}: prefix dashed, suffix solid"), fontsize=9)
    ax.legend(handles=_legend_handles(ax, stays), fontsize=7, loc="upper left",
              bbox_to_anchor=(1.01, 1.0))
    ax.axis("off")
    fig.tight_layout()
    _save(fig, path)
    plt.close(fig)




def _legend_handles(ax: Any, stays: bool) -> list[Any]:
    """Return the legend: each robot's start and suffix, what the line styles and rings mean."""
    from matplotlib.lines import Line2D

    handles, _labels = ax.get_legend_handles_labels()
    handles += [Line2D([], [], color="0.3", linestyle="--", linewidth=1.2, label="prefix"),
                Line2D([], [], color="0.3", linestyle="-", linewidth=2.0,
                       label="suffix (repeated)")]
    if stays:
        handles.append(Line2D([], [], marker="o", color="0.3", fillstyle="none",
                              markersize=10, markeredgewidth=1.6, linestyle="none",
                              label="stays there (one-cell suffix)"))
    return list(handles)


def _save(fig: Any, path: Path) -> None:
    """Write ``fig`` to ``path`` atomically (its format from the suffix); a failed write is an
    :class:`~ltlreact.errors.OutputError` naming the file."""
    import io

    buf = io.BytesIO()
    fig.savefig(buf, format=path.suffix.lower().lstrip("."), dpi=150)
    write_bytes_atomic(path, buf.getvalue())
