"""``ltlreact import-bag BAG --spec SPEC --map MAP --out TRACE``: a recorded ROS bag -> a trace.

Reads a ROS 1 bag or a ROS 2 bag (sqlite3 or MCAP) with ``rosbags`` (no
ROS installation), samples the map file's topics per time step and writes
the monitor's trace (docs/trace-format.md, docs/ros.md). Exit codes
(docs/cli.md): 0 the trace was written, 2 bad input (a spec, map file or
bag error, named with the file, topic and time, and what to do). ``--json``
prints one object: ``out``, ``steps``, ``lasso`` (the loop's start, or
null for a finite trace) and ``start_s``.
"""

from __future__ import annotations

import argparse
import json
import sys

__all__ = ["HELP", "add_arguments", "run", "add_bag_arguments", "summary", "print_warnings"]

HELP = "turn a recorded ROS 1 or ROS 2 bag into a trace for the monitor"


def add_bag_arguments(parser: argparse.ArgumentParser, *, required: bool) -> None:
    """Add ``--map`` (and, for ``monitor``, ``--bag``)."""
    parser.add_argument("--map", required=required, dest="ros_map", metavar="MAP",
                        help="map file: topics, transform, time step (docs/ros.md)")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add ``import-bag``'s arguments to ``parser``."""
    parser.add_argument("bag", metavar="BAG",
                        help="ROS 1 .bag file, or ROS 2 bag directory (sqlite3 or MCAP)")
    parser.add_argument("--spec", required=True, help="spec file (docs/spec-format.md)")
    add_bag_arguments(parser, required=True)
    parser.add_argument("--out", required=True, metavar="TRACE",
                        help="trace file to write (JSON Lines)")
    parser.add_argument("--json", action="store_true", help="print the result as JSON")


def summary(records: list[dict[str, object]], out: str) -> dict[str, object]:
    """Return what ``--json`` prints for the written ``records``."""
    last = records[-1]
    steps = sum(1 for r in records if r.get("type") == "step")
    return {"out": out, "steps": steps,
            "lasso": last.get("loop_start") if last.get("type") == "lasso" else None,
            "start_s": records[0].get("start_s")}


def print_warnings(records: list[dict[str, object]]) -> None:
    """Print the import's warnings (the header's ``warnings``) to stderr."""
    for w in records[0].get("warnings") or []:  # type: ignore[attr-defined]
        print(f"ltlreact: warning: {w}", file=sys.stderr)


def run(args: argparse.Namespace) -> int:
    """Import the bag; return the exit code."""
    from ltlreact.ros import import_bag
    from ltlreact.spec import load_spec

    spec = load_spec(args.spec)
    records = import_bag(args.bag, spec, args.ros_map, args.out)
    info = summary(records, args.out)
    print_warnings(records)
    if args.json:
        print(json.dumps(info))
    else:
        kind = (f"a lasso (loop from step {info['lasso']})" if info["lasso"] is not None
                else "finite (no return to an earlier state: the monitor will say "
                     "inconclusive)")
        print(f"wrote {args.out}: {info['steps']} steps, {kind}")
    return 0
