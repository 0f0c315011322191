"""Benchmarks of ltlreact: the harness behind ``ltlreact bench`` (docs/benchmarks.md).

The benchmarks themselves are files of the repository's ``benchmarks/``
directory (``table3``, ``grouping``, ``baseline``); this package runs them
(:func:`run_suite`), bounds the runs that may blow up
(:func:`run_limited`), loads the Table III scenarios (:func:`load_row`) and
computes the statistics they report (:func:`mean_sd`), and loads the
planner's compiled kernels outside the clock (:func:`load_kernels`).

May import: ``ltlreact.errors``, ``ltlreact.fileio``, ``ltlreact.children``,
``ltlreact.spec``, ``ltlreact.scenarios`` and ``ltlreact.planner``; the CLI
sits above it.
"""

from __future__ import annotations

from ltlreact.bench.harness import (
    FORMAT,
    FORMAT_VERSION,
    Benchmark,
    Case,
    Context,
    ProgressEvent,
    default_bench_dir,
    discover,
    load_benchmark,
    machine_info,
    run_benchmark,
    run_suite,
    write_json_atomic,
)
from ltlreact.bench.limited import Limited, run_limited
from ltlreact.bench.specs import load_row, scenario_path
from ltlreact.bench.stats import mean_sd
from ltlreact.planner.warmup import load_kernels

__all__ = [
    "FORMAT",
    "FORMAT_VERSION",
    "Benchmark",
    "Case",
    "Context",
    "Limited",
    "ProgressEvent",
    "default_bench_dir",
    "discover",
    "load_kernels",
    "load_benchmark",
    "load_row",
    "machine_info",
    "mean_sd",
    "run_benchmark",
    "run_limited",
    "run_suite",
    "scenario_path",
    "write_json_atomic",
]
