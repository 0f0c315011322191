"""Satisfaction reports for papers: tables and figures from runs, fuzz campaigns, benchmarks.

Public API (docs/report.md):

- :func:`build_report` ``(inputs, out, *, formats, route, spec) -> ReportResult``:
  read run directories (docs/closed-loop.md), fuzz campaign directories and
  benchmark results, and write ``report.md``, a self-contained
  ``report.html``, LaTeX tables (booktabs) and the figures (png, svg, pdf).
- :func:`load_run`, :func:`load_bench`, :func:`load_fuzz`, :func:`classify`:
  the readers, each returning frozen records.
- :mod:`ltlreact.report.metrics`: the per-query table, robot phases, plan
  epochs and Table III figures of a run.
- :mod:`ltlreact.report.figures`: :func:`timeline` (like Fig. 3 of Singh &
  Saha) and :func:`trajectories` (like Figs. 4 and 5).
- :mod:`ltlreact.report.plan_figure`: :func:`plot_plans`, the figure of
  ``ltlreact plan --plot`` (a grid or a roadmap and every robot's lasso).

May import: ``ltlreact.errors``, ``ltlreact.fileio``, ``ltlreact.logic``,
``ltlreact.spec``, ``ltlreact.scenarios``, ``ltlreact.workspace``,
``ltlreact.grouping``, ``ltlreact.planner``, ``ltlreact.problem`` and the
independent ``monitors`` (it reads run directories; it never runs the loop).
"""

from __future__ import annotations

from ltlreact.report.data import (
    BenchData,
    FuzzData,
    RunData,
    classify,
    load_bench,
    load_fuzz,
    load_run,
)
from ltlreact.report.figures import timeline, trajectories
from ltlreact.report.render import DEFAULT_FORMATS, FORMATS, ReportResult, build_report, versions

__all__ = [
    "DEFAULT_FORMATS",
    "FORMATS",
    "BenchData",
    "FuzzData",
    "ReportResult",
    "RunData",
    "build_report",
    "classify",
    "load_bench",
    "load_fuzz",
    "load_run",
    "timeline",
    "trajectories",
    "versions",
]
