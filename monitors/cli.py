"""The monitor's command line: ``python -m monitors TRACE --spec SPEC [--json]``.

Exit codes (docs/cli.md): 0 satisfied; 1 violated or a robot-side safety
violation; 2 a malformed trace or spec (with the line at fault); 3
inconclusive (a finite trace, or a lasso no route decided within its
bounds, ``--route-timeout``); 4 an internal error (the two routes disagree).
Environment findings (the events break the environment's own assumption) are
listed but do not change the code. A closed stdout (``... | head -1``) ends
the command quietly with code 0.
"""

from __future__ import annotations

import argparse
import difflib
import json
import os
import re
import sys
from collections.abc import Sequence
from typing import NoReturn, TextIO

from monitors.bounds import DEFAULT_TIMEOUT_S, Bounds
from monitors.check import ROUTES, Report, check_files
from monitors.errors import MonitorError, RouteDisagreement
from monitors.safety import Violation
from monitors.spot_route import METHODS, PARTS_ABOVE

__all__ = ["add_arguments", "run", "main", "render", "HELP"]

HELP = "check a trace file against a spec: verdicts (two routes), safety, response times"
_SHOWN = 20


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the monitor's arguments to ``parser``."""
    parser.add_argument("trace", metavar="TRACE", help="trace file (JSON Lines, "
                        "docs/trace-format.md)")
    parser.add_argument("--spec", required=True, help="spec file the trace was made with")
    parser.add_argument("--json", action="store_true", help="print the report as JSON")
    parser.add_argument("--route", "--routes", dest="route", choices=ROUTES, default="both",
                        help="verdict route: Spot, the own evaluator, or both (default; "
                             "they must agree)")
    parser.add_argument("--route-timeout", dest="route_timeout", action="append",
                        default=None, metavar="S",
                        help="time bound per trace per route on a lasso, in seconds "
                             f"(default {DEFAULT_TIMEOUT_S:g}); ROUTE=S bounds one route "
                             "(spot=5), none for no bound; repeatable. A route past its "
                             "bound is reported 'not finished' and the verdict comes from "
                             "the other; neither: inconclusive (exit 3)")
    parser.add_argument("--spot-method", dest="spot_method", choices=METHODS, default="auto",
                        help="how the Spot route checks a formula on a lasso: the automaton "
                             "of its whole negation, its parts (small automata, each on the "
                             "lasso's structure), or auto (default: parts for a formula of "
                             f"over {PARTS_ABOVE} temporal operators)")
    parser.add_argument("--no-hash-check", dest="hash_check", action="store_false",
                        help="accept a trace whose header hash differs from the spec's")


def render(report: Report) -> str:
    """Return the report as text for a terminal."""
    lines = []
    if report.loop_start is None:
        where = "finite, no lasso"
    elif report.parts is not None:
        qs = [p.period for p in report.parts]
        where = (f"parts lasso: {len(report.parts)} parts, each repeating its own loop of "
                 f"{min(qs)}-{max(qs)} steps, all from step {report.loop_start}")
    elif report.periods is None:
        where = f"lasso: loop from step {report.loop_start}"
    else:
        where = (f"product lasso from step {report.loop_start}: each robot repeats its own "
                 f"cycle of {min(report.periods.values())}-{max(report.periods.values())} "
                 "steps")
    lines.append(f"trace {report.trace}: {report.steps} steps ({where}); spec {report.spec}")
    word = report.verdict.upper()
    if report.verdict == "inconclusive":
        word += (" (some continuation of this finite trace satisfies Phi, a pure liveness "
                 "property, and some does not: add a lasso record to get satisfied or "
                 "violated)")
    lines.append(f"Phi: {word}  [routes: {', '.join(report.routes)}"
                 + (f"; verdict from {report.verdict_from}]"
                    if report.verdict_from not in (None, "both") and len(report.routes) == 2
                    else "]"))
    for name, st in report.route_status.items():
        if st.status == "not run":
            continue
        bound = "no time bound" if st.bound_s is None else f"bound {st.bound_s:g} s"
        if st.finished:
            lines.append(f"  route {name}: finished in {st.seconds:.2f} s ({bound})")
        else:
            done = f"{st.decided} of {st.total} decisions" if st.total is not None \
                else f"{st.decided} questions answered"
            lines.append(f"  route {name}: NOT FINISHED within its bound ({bound}; "
                         f"{done} in {st.seconds:.2f} s): {st.reason}")
    if report.explanation:
        lines.append(f"  why: {report.explanation}")
    for q in report.queries:
        r = q.response
        stats = (f"response min {r['min']} median {r['median']} max {r['max']}"
                 if r["answered"] else "response times not computed (the own route did not "
                 "finish)" if r["answered"] is None else "no answered activation")
        un = f", {r['unanswered_count']} unanswered" if r["unanswered_count"] else ""
        src = f" (from {q.verdict_from} only)" if q.verdict_from in ("spot", "own") \
            and report.routes == ("spot", "own") else ""
        lines.append(f"  {q.name}: {q.verdict}{src}; {q.activations} activations, "
                     f"{stats}{un}")
        if q.explanation:
            lines.append(f"    why: {q.explanation}")
            for env in q.loop_environment[:5]:
                shown = ", ".join(f"{k}={'T' if v else 'F'}" for k, v in env.items())
                lines.append(f"    environment on the loop: {shown}")
    lines += _findings("safety", "violation(s)", report.safety,
                       "ok (start, cells, moves, collisions of the robots)")
    lines += _findings("environment", "assumption break(s) (not robot faults; Theorem III.3 "
                       "says nothing about the steps after one)", report.environment,
                       "ok (the events keep the environment model)")
    for w in report.warnings:
        lines.append(f"warning: {w}")
    return "\n".join(lines)


def _findings(title: str, what: str, found: tuple[Violation, ...], ok: str) -> list[str]:
    if not found:
        return [f"{title}: {ok}"]
    lines = [f"{title}: {len(found)} {what}"]
    for v in found[:_SHOWN]:
        lines.append(f"  step {v.step}: {v.kind}: {v.message}")
    if len(found) > _SHOWN:
        lines.append(f"  ... and {len(found) - _SHOWN} more (see --json)")
    return lines


def run(args: argparse.Namespace, out: TextIO | None = None,
        err: TextIO | None = None) -> int:
    """Run the monitor for parsed ``args``; return the exit code."""
    out = out if out is not None else sys.stdout
    err = err if err is not None else sys.stderr
    try:
        timeouts = Bounds.parse_timeouts(getattr(args, "route_timeout", None) or [])
        report = check_files(args.trace, args.spec, route=args.route,
                             hash_check=args.hash_check, bounds=Bounds(timeout_s=timeouts),
                             method=getattr(args, "spot_method", "auto"))
    except MonitorError as exc:
        label = "INTERNAL ERROR" if isinstance(exc, RouteDisagreement) else "error"
        print(f"monitor: {label}: {exc}", file=err)
        return exc.exit_code
    text = json.dumps(report.as_dict(), indent=2) if args.json else render(report)
    try:
        print(text, file=out)
        out.flush()
    except BrokenPipeError:  # the reader went away (``| head -1``): what it read is enough
        _silence(out)
        return 0
    return report.exit_code


def _silence(out: TextIO) -> None:
    """Point ``out``'s descriptor at /dev/null, so the interpreter's last flush cannot fail."""
    try:
        fd = out.fileno()
    except (OSError, ValueError):  # a stream without a descriptor (tests, StringIO)
        return
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, fd)
    finally:
        os.close(devnull)


class _Parser(argparse.ArgumentParser):
    """An argument parser whose usage errors name the closest flag (docs/cli.md)."""

    def error(self, message: str) -> NoReturn:
        text = f"{self.prog}: error: {message}"
        m = re.match(r"unrecognized arguments: (\S+)", message)
        if m:
            known = [o for a in self._actions for o in a.option_strings]
            close = difflib.get_close_matches(m.group(1).split("=", 1)[0], known, n=3,
                                              cutoff=0.6)
            if close:
                text += f"\n  hint: did you mean {' or '.join(close)}?"
        self.print_usage(sys.stderr)
        self.exit(2, text + "\n")


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``python -m monitors`` with ``argv``; return the exit code."""
    parser = _Parser(prog="python -m monitors", description=HELP)
    add_arguments(parser)
    args = parser.parse_args(argv)
    try:
        return run(args)
    except KeyboardInterrupt:
        print("monitor: interrupted", file=sys.stderr)
        return 130
