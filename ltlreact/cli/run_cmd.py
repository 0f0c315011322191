"""``ltlreact run``: the main job: check, simulate the bundled events, monitor, summarise.

With no SPEC it runs examples/surveillance/spec.yaml. The outputs go to
``--out`` (default ``runs/<spec name>-<YYYYmmdd-HHMMSS>/``): the run
directory of ``simulate`` plus ``monitor.json`` (the independent monitor's
report). Exit codes (docs/cli.md): 0 Phi satisfied and the robots safe; 1 an
invalid spec, Phi violated or a robot-side safety violation (motion,
collision, ...); 2 bad input; 3 inconclusive (no lasso within ``--steps``); 4
an internal error. Findings about the events breaking the environment
assumption are printed as the monitor prints them and do not fail. Failed
plans are printed with their group, reason and what to try. ``--json``
prints one object (spec, groups, the run's summary, the monitor's verdicts,
outputs, exit code) instead of the text. The job is a list
of stages (:data:`STAGES`), each a function of the shared :class:`Job`; a
later stage (e.g. writing a report) is added by appending one function there.
"""

from __future__ import annotations

import argparse
import json
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ltlreact.cli.common import DEFAULT_SPEC, default_spec, group_label, group_name
from ltlreact.cli.simulate_cmd import (
    add_loop_arguments,
    failed_plans,
    failure_lines,
    load_inputs,
    parts_line,
    simulate_args,
)
from ltlreact.errors import InternalError, LtlreactError
from ltlreact.fileio import check_output_dir

__all__ = ["HELP", "add_arguments", "run", "Job", "STAGES", "DEFAULT_SPEC"]

HELP = "check a spec, simulate its bundled events, monitor the trace and summarise"


class InvalidSpec(LtlreactError):
    """The spec given to ``run`` is not valid (the check stage's verdict, exit 1)."""

    exit_code = 1


@dataclass
class Job:
    """What the stages of ``run`` share."""

    args: argparse.Namespace
    spec_path: Path
    out: Path
    spec: Any = None
    result: Any = None
    report: Any = None
    lines: list[str] = field(default_factory=list)
    exit_code: int = 0
    doc: dict[str, Any] = field(default_factory=dict)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add ``run``'s arguments to ``parser``."""
    parser.add_argument("spec", metavar="SPEC", nargs="?", default=None,
                        help=f"spec file (default {DEFAULT_SPEC})")
    parser.add_argument("--out", default=None,
                        help="output directory (default runs/<spec name>-<timestamp>/)")
    parser.add_argument("--events", default=None,
                        help="event file or random[:RATE] instead of the bundled one")
    parser.add_argument("--route", choices=("both", "spot", "own"), default="both",
                        help="the monitor's verdict route (default both; they must agree)")
    parser.add_argument("--route-timeout", dest="route_timeout", action="append", default=None,
                        metavar="S",
                        help="the monitor's time bound per route, in seconds (default 30, as "
                             "for monitor); ROUTE=S bounds one route, none for no bound. A "
                             "route past its bound is reported 'not finished' and the verdict "
                             "comes from the other")
    parser.add_argument("--json", action="store_true",
                        help="print one JSON object instead of the text summary")
    add_loop_arguments(parser)


def stage_check(job: Job) -> None:
    """Check the spec (every located error, or the groups)."""
    from ltlreact.checking import check_file
    from monitors.bounds import Bounds
    from monitors.errors import MonitorError

    try:    # a bad --route-timeout is a usage error: say so before simulating
        Bounds.parse_timeouts(getattr(job.args, "route_timeout", None) or [])
    except MonitorError as exc:
        raise LtlreactError(str(exc).split("\n")[0], hint=exc.hint) from None
    if not job.spec_path.is_file():
        raise LtlreactError(f"no such spec file: {job.spec_path}",
                            hint="pass the path of a spec file (docs/spec-format.md), or no "
                                 "SPEC for the bundled surveillance example")
    res = check_file(job.spec_path)
    job.doc["spec"] = str(job.spec_path)
    job.doc["valid"] = res.valid
    if not res.valid:
        for e in res.errors:
            job.lines.append(str(e))
        job.doc["errors"] = [str(e) for e in res.errors]
        raise InvalidSpec(f"{job.spec_path} is not a valid spec ({len(res.errors)} errors)",
                          hint=f"run `ltlreact check {job.spec_path}` for details")
    job.doc["groups"] = [{"group": group_name(k), "queries": list(qs), "robots": list(rs)}
                         for k, (qs, rs) in enumerate(zip(res.groups, res.group_robots,
                                                          strict=True))]
    groups = "; ".join(group_label(k, qs, rs) for k, (qs, rs)
                       in enumerate(zip(res.groups, res.group_robots, strict=True)))
    job.lines.append(f"spec {job.spec_path}: valid; groups {groups}")


def stage_simulate(job: Job) -> None:
    """Simulate the spec's bundled events (or --events) and write the run directory."""
    spec, events, rate = load_inputs(str(job.spec_path), job.args.events)
    job.spec = spec
    job.result = simulate_args(job.args, spec, events, rate)
    job.result.write(job.out)
    s = job.result.summary()
    end = (parts_line(s) if s.get("lasso_kind") == "parts" else
           "finite (no repetition)" if not s["lasso"] else
           f"lasso from step {s['loop_start']}" if s.get("lasso_kind") != "product" else
           f"product lasso from step {s['loop_start']}: robot cycles of "
           f"{min(s['lasso_periods'].values())}-{max(s['lasso_periods'].values())} steps")
    job.lines.append(f"simulated {s['steps']} steps ({end}), policy {s['policy']}, "
                     f"{s['plans']} plans ({s['plans_failed']} failed, {s['plans_cached']} "
                     f"cached), planning {s['planning_s']['total']:.3f} s total, "
                     f"max {s['planning_s']['max']:.3f} s")
    job.lines.extend(failure_lines(job.result))
    job.doc["simulation"] = s
    job.doc["failed_plans"] = failed_plans(job.result)
    kinds = s["event_kinds"]
    notes = [f"{kinds[k]} {k}" for k in ("assumption-broken", "deadlock") if kinds.get(k)]
    if s["worker_losses"]:
        notes.append(f"{s['worker_losses']} planner worker(s) lost and restarted")
    if notes:
        job.lines.append("  note: " + ", ".join(notes) + " (see events.jsonl / planning.jsonl)")


def stage_monitor(job: Job) -> None:
    """Check the trace with the independent monitor; write ``monitor.json``."""
    # the submodule, not the package: an editable install made before monitors/__init__.py
    # existed sees ``monitors`` as a namespace package
    from ltlreact.fileio import write_atomic
    from monitors.bounds import Bounds
    from monitors.check import check_files
    from monitors.errors import MonitorError

    try:
        timeouts = Bounds.parse_timeouts(getattr(job.args, "route_timeout", None) or [])
        report = check_files(job.out / "trace.jsonl", job.spec_path, route=job.args.route,
                             bounds=Bounds(timeout_s=timeouts))
    except MonitorError as exc:
        err = (InternalError if exc.exit_code >= 3 else LtlreactError)
        raise err(f"the monitor failed on {job.out / 'trace.jsonl'}: {exc}") from None
    job.report = report
    write_atomic(job.out / "monitor.json", json.dumps(report.as_dict(), indent=2) + "\n")
    robot_side = list(report.safety)        # the monitor keeps the two apart (docs/monitor.md)
    env_side = list(report.environment)
    job.lines.append(f"monitor: Phi {report.verdict.upper()} "
                     f"[routes: {', '.join(report.routes)}]; robot safety "
                     + ("ok" if not robot_side else f"{len(robot_side)} violation(s)"))
    for name, st in report.route_status.items():
        if st.status == "not finished":
            job.lines.append(f"  route {name}: {st.reason or 'not finished'}; "
                             f"the verdict comes from {report.verdict_from or 'no route'}")
    for v in robot_side[:10]:
        job.lines.append(f"  step {v.step}: {v.kind}: {v.message}")
    if env_side:
        job.lines.append(f"environment: {len(env_side)} assumption break(s) (the events, not "
                         "the robots; Theorem III.3 does not cover the steps after them):")
        for v in env_side[:5]:
            job.lines.append(f"  step {v.step}: {v.kind}: {v.message}")
    for q in report.queries:
        r = q.response
        resp = (f"response steps min {r['min']:g} median {r['median']:g} max {r['max']:g}"
                if r.get("answered") else "no answered activation")
        acts = f"{q.activations} activation" + ("" if q.activations == 1 else "s")
        job.lines.append(f"  {q.name}: {q.verdict} ({acts}, {resp})")
    job.doc["monitor"] = report.as_dict()
    if report.verdict == "violated" or robot_side:
        code = 1
    elif report.verdict == "inconclusive":
        code = 3
        need = job.result.extra.get("horizon_needed") if job.result is not None else None
        job.lines.append(
            f"  inconclusive: no lasso within {job.result.summary()['steps']} steps; "
            + (f"the plans repeat together only after about {need} steps: raise --max-steps"
               if need else "the closed loop had not settled: raise --steps"))
    else:
        code = 0
    job.exit_code = code if job.exit_code == 0 else job.exit_code


# -- report stage (owned by ltlreact/report/, docs/report.md) ---------------------------------
def stage_report(job: Job) -> None:
    """Write the run's satisfaction report (Markdown, HTML, PNG) to ``OUT/report/``."""
    from ltlreact.report import build_report

    res = build_report([job.out], job.out / "report", formats=("md", "html", "png"),
                       spec=job.spec_path)
    job.lines.append(f"report: {res.out / 'report.html'} (and report.md, figures/)")
# -- end of the report stage ---------------------------------------------------------------


#: The stages of ``ltlreact run``, in order; each takes the :class:`Job`.
STAGES: list[Callable[[Job], None]] = [stage_check, stage_simulate, stage_monitor,
                                       stage_report]


def run(args: argparse.Namespace) -> int:
    """Run every stage; print the summary and where the outputs went."""
    spec_path = Path(args.spec) if args.spec else default_spec()
    if args.out:
        out = Path(args.out)
    else:
        stem = spec_path.parent.name if spec_path.stem == "spec" else spec_path.stem
        out = Path("runs") / f"{stem}-{time.strftime('%Y%m%d-%H%M%S')}"
    job = Job(args=args, spec_path=spec_path, out=out)
    want_json = bool(getattr(args, "json", False))
    try:
        check_output_dir(out)
        for stage in STAGES:
            stage(job)
    except LtlreactError as exc:
        if not want_json:
            raise
        job.exit_code = exc.exit_code
        job.doc["error"] = str(exc)
    finally:
        if not want_json:
            print("\n".join(job.lines))
        job.lines.clear()
    if want_json:
        job.doc["out"] = str(out)
        job.doc["exit_code"] = job.exit_code
        print(json.dumps(job.doc, indent=2, default=list))
        return job.exit_code
    print(f"outputs: {out}/ (trace.jsonl, planning.jsonl, events.jsonl, summary.json, "
          "monitor.json)")
    return job.exit_code
