"""``ltlreact monitor TRACE --spec SPEC [--json]``: the independent trace monitor.

A thin wrapper over :mod:`monitors` (the only ltlreact module that imports it);
``python -m monitors`` takes the same arguments. Exit codes (docs/cli.md): 0
satisfied, 1 violated or a robot-side safety violation, 2 a malformed trace
or spec, 3 inconclusive (a finite trace), 4 an internal error (the two
verdict routes disagree). Environment assumption breaks are listed apart and
do not change the code.
"""

from __future__ import annotations

import argparse

from monitors import cli as _monitor_cli

__all__ = ["HELP", "add_arguments", "run"]

HELP = _monitor_cli.HELP


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the monitor's arguments to ``parser``."""
    _monitor_cli.add_arguments(parser)


def run(args: argparse.Namespace) -> int:
    """Run the monitor; return its exit code."""
    return _monitor_cli.run(args)
