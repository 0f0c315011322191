"""The monitor's command line: ``python -m monitors TRACE --spec SPEC [--json]``.

Exit codes: 0 satisfied (or inconclusive, printed as such), 1 violated or a
safety violation, 2 a malformed trace or spec (with the line at fault), 3 an
internal error (the two routes disagree).
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from typing import TextIO

from monitors.check import ROUTES, Report, check_files
from monitors.errors import MonitorError

__all__ = ["add_arguments", "run", "main", "render", "HELP"]

HELP = "check a trace file against a spec: verdicts (two routes), safety, response times"
_SHOWN = 20


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the monitor's arguments to ``parser``."""
    parser.add_argument("trace", metavar="TRACE", help="trace file (JSON Lines, "
                        "docs/trace-format.md)")
    parser.add_argument("--spec", required=True, help="spec file the trace was made with")
    parser.add_argument("--json", action="store_true", help="print the report as JSON")
    parser.add_argument("--route", choices=ROUTES, default="both",
                        help="verdict route: Spot, the own evaluator, or both (default; "
                             "they must agree)")
    parser.add_argument("--no-hash-check", dest="hash_check", action="store_false",
                        help="accept a trace whose header hash differs from the spec's")


def render(report: Report) -> str:
    """Return the report as text for a terminal."""
    lines = []
    where = ("lasso: loop from step " + str(report.loop_start)) if report.loop_start is not None \
        else "finite, no lasso"
    lines.append(f"trace {report.trace}: {report.steps} steps ({where}); spec {report.spec}")
    word = report.verdict.upper()
    if report.verdict == "inconclusive":
        word += (" (a finite trace cannot decide Phi, a pure liveness property: add a lasso "
                 "record to get satisfied or violated)")
    lines.append(f"Phi: {word}  [routes: {', '.join(report.routes)}]")
    for q in report.queries:
        r = q.response
        stats = (f"response min {r['min']} median {r['median']} max {r['max']}"
                 if r["answered"] else "no answered activation")
        un = f", {r['unanswered_count']} unanswered" if r["unanswered_count"] else ""
        lines.append(f"  {q.name}: {q.verdict}; {q.activations} activations, {stats}{un}")
        if q.explanation:
            lines.append(f"    why: {q.explanation}")
            for env in q.loop_environment[:5]:
                shown = ", ".join(f"{k}={'T' if v else 'F'}" for k, v in env.items())
                lines.append(f"    environment on the loop: {shown}")
    if report.safety:
        lines.append(f"safety: {len(report.safety)} violation(s)")
        for v in report.safety[:_SHOWN]:
            lines.append(f"  step {v.step}: {v.kind}: {v.message}")
        if len(report.safety) > _SHOWN:
            lines.append(f"  ... and {len(report.safety) - _SHOWN} more (see --json)")
    else:
        lines.append("safety: ok (motion, collisions, environment model)")
    for w in report.warnings:
        lines.append(f"warning: {w}")
    return "\n".join(lines)


def run(args: argparse.Namespace, out: TextIO | None = None,
        err: TextIO | None = None) -> int:
    """Run the monitor for parsed ``args``; return the exit code."""
    out = out if out is not None else sys.stdout
    err = err if err is not None else sys.stderr
    try:
        report = check_files(args.trace, args.spec, route=args.route,
                             hash_check=args.hash_check)
    except MonitorError as exc:
        label = "INTERNAL ERROR" if exc.exit_code == 3 else "error"
        print(f"monitor: {label}: {exc}", file=err)
        return exc.exit_code
    if args.json:
        print(json.dumps(report.as_dict(), indent=2), file=out)
    else:
        print(render(report), file=out)
    return report.exit_code


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``python -m monitors`` with ``argv``; return the exit code."""
    parser = argparse.ArgumentParser(prog="python -m monitors", description=HELP)
    add_arguments(parser)
    args = parser.parse_args(argv)
    try:
        return run(args)
    except KeyboardInterrupt:
        print("monitor: interrupted", file=sys.stderr)
        return 130
