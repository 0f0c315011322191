"""``ltlreact monitor TRACE --spec SPEC [--json]``: the independent trace monitor.

A thin wrapper over :mod:`monitors` (the only ltlreact module that imports it);
``python -m monitors`` takes the same arguments. Exit codes (docs/cli.md): 0
satisfied, 1 violated or a robot-side safety violation, 2 a malformed trace
or spec, 3 inconclusive (a finite trace), 4 an internal error (the two
verdict routes disagree). Environment assumption breaks are listed apart and
do not change the code.

``ltlreact monitor --bag BAG --map MAP --spec SPEC`` first imports a ROS bag
(:mod:`ltlreact.ros`, as ``ltlreact import-bag`` does) into a trace file
(``--trace-out``, or a temporary file removed afterwards) and hands the
monitor that file: :mod:`monitors` never sees a bag.
"""

from __future__ import annotations

import argparse
import os
import tempfile

from monitors import cli as _monitor_cli

__all__ = ["HELP", "add_arguments", "run"]

HELP = _monitor_cli.HELP


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the monitor's arguments to ``parser``, and ``--bag``/``--map``/``--trace-out``."""
    _monitor_cli.add_arguments(parser)
    for action in parser._actions:
        if action.dest == "trace":           # TRACE, or --bag and --map instead
            action.nargs = "?"
            action.default = None
    parser.add_argument("--bag", default=None, metavar="BAG",
                        help="a recorded ROS 1 or ROS 2 bag to import first (instead of TRACE; "
                             "needs --map; docs/ros.md)")
    parser.add_argument("--map", dest="ros_map", default=None, metavar="MAP",
                        help="map file of the bag: topics, transform, time step")
    parser.add_argument("--trace-out", default=None, metavar="TRACE",
                        help="keep the bag's trace in this file (default: a temporary file)")


def run(args: argparse.Namespace) -> int:
    """Run the monitor; return its exit code."""
    from ltlreact.errors import LtlreactError

    bag = getattr(args, "bag", None)
    if bag is None:
        if args.trace is None:
            raise LtlreactError("monitor needs a TRACE file, or --bag BAG with --map MAP",
                                hint="ltlreact monitor TRACE --spec SPEC, or ltlreact monitor "
                                     "--bag BAG --map MAP --spec SPEC")
        if getattr(args, "ros_map", None) is not None:
            raise LtlreactError("--map belongs with --bag", hint="give --bag BAG, or drop --map")
        return _monitor_cli.run(args)
    if args.trace is not None:
        raise LtlreactError(f"give a TRACE ({args.trace}) or --bag, not both",
                            hint="drop TRACE to check the bag, or --bag to check the trace")
    if getattr(args, "ros_map", None) is None:
        raise LtlreactError("--bag needs --map MAP (which topics give the poses and sensors)",
                            hint="write a map file as in docs/ros.md, \"The map file\"")
    from ltlreact.ros import import_bag
    from ltlreact.spec import load_spec

    spec = load_spec(args.spec)
    tmp: str | None = None
    out = args.trace_out
    if out is None:
        name = os.path.basename(os.path.normpath(bag)) or "bag"
        fd, tmp = tempfile.mkstemp(prefix=f"{name}.", suffix=".trace.jsonl")
        os.close(fd)
        out = tmp
    try:
        from ltlreact.cli.import_bag_cmd import print_warnings

        print_warnings(import_bag(bag, spec, args.ros_map, out))
        args.trace = out
        return _monitor_cli.run(args)
    finally:
        if tmp is not None:
            try:
                os.unlink(tmp)
            except OSError:
                pass
