"""``ltlreact simulate``: run the closed loop on a spec and write the run directory.

``--events`` takes an event file, or ``random`` / ``random:RATE`` for a
seeded random schedule that respects the environment assumption (RATE: the
probability per step that a sensor at its normal value changes, default
0.01; events stop at ``--random-last``, default half of ``--steps``).
Without ``--events`` the spec's bundled event file (its ``events:`` key) is
used, or no events at all.

Exit codes (docs/cli.md): 0 the run was written, every plan was made and the
trace is a lasso; 1 some plan failed or the dispatcher logged a fault (each
is printed with its group, reason and what to try); 2 bad input; 3 the trace
is finite (no lasso within the horizon: no monitor can decide it). ``--json`` prints the run's
summary (``summary.json``) plus ``out`` and ``failed_plans`` as one object.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from ltlreact.errors import LtlreactError
from ltlreact.manager import POLICIES

__all__ = ["HELP", "add_arguments", "run", "add_loop_arguments", "load_inputs", "simulate_args",
           "progress_line", "failed_plans", "failure_lines", "parts_line"]

HELP = "simulate the closed loop (manager, dispatcher, robots, sensors) and write a trace"


def add_loop_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the options shared by ``simulate`` and ``run``."""
    parser.add_argument("--policy", choices=POLICIES, default="wait",
                        help="re-planning policy: wait (the paper's: re-plan once the suffix "
                             "loop is done) or preempt (re-plan at once); default wait")
    parser.add_argument("--seed", type=int, default=0, help="seed of a random schedule "
                        "(default 0)")
    parser.add_argument("--steps", type=int, default=2000,
                        help="horizon: stop after this many steps without a lasso, unless "
                             "the plans say the loop closes within --max-steps (default 2000)")
    parser.add_argument("--max-steps", type=int, default=200_000,
                        help="how far the horizon may grow to close the lasso: the last "
                             "event's step plus the least common multiple of the groups' "
                             "suffix lengths (default 200000)")
    parser.add_argument("--engine", choices=("exact", "fast"), default=None,
                        help="planner engine (default fast)")
    parser.add_argument("--workers", type=int, default=2,
                        help="planner worker processes (0: plan in-process; default 2)")
    parser.add_argument("--latency", type=int, default=1, dest="plan_latency",
                        help="steps from a planning request to its plan's use (default 1)")
    parser.add_argument("--random-last", type=int, default=None,
                        help="last step of a random schedule (default steps // 2)")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add ``simulate``'s arguments to ``parser``."""
    parser.add_argument("spec", metavar="SPEC", help="spec file (docs/spec-format.md)")
    parser.add_argument("--events", default=None,
                        help="event file, or random / random:RATE (default: the spec's "
                             "bundled event file)")
    parser.add_argument("--out", required=True, help="run directory to write")
    parser.add_argument("--json", action="store_true",
                        help="print the run's summary as one JSON object")
    add_loop_arguments(parser)


def load_inputs(spec_path: str, events: str | None) -> tuple[Any, Any, float | None]:
    """Return ``(spec, events, random rate)`` for the command line's SPEC and --events."""
    from ltlreact.sim import load_schedule
    from ltlreact.spec import load_spec

    spec = load_spec(spec_path)
    rate: float | None = None
    if events is not None and (events == "random" or events.startswith("random:")):
        try:
            rate = float(events.split(":", 1)[1]) if ":" in events else 0.01
        except ValueError:
            raise LtlreactError(f"--events {events}: RATE is not a number",
                                hint="write random or random:0.02") from None
        return spec, "random", rate
    path = Path(events) if events is not None else spec.events_path
    if path is None:
        return spec, (), None
    return spec, load_schedule(path, spec), None


def progress_line(label: str) -> Any:
    """Return a progress callback that redraws one line on stderr when it is a TTY."""
    if not sys.stderr.isatty():
        return None

    def show(done: int, total: int) -> None:
        if done % 100 == 0 or done == total:
            print(f"\r{label}: step {done}/{total}", end="", file=sys.stderr, flush=True)
    return show


def simulate_args(args: argparse.Namespace, spec: Any, events: Any, rate: float | None) -> Any:
    """Run :func:`ltlreact.sim.simulate` with the command line's options."""
    from ltlreact.sim import DEFAULT_ENGINE, LoopConfig, simulate

    if args.workers < 0:
        raise LtlreactError(f"--workers {args.workers} is invalid", hint="pass 0 or more")
    if args.steps < 1:
        raise LtlreactError(f"--steps {args.steps} is invalid", hint="pass 1 or more")
    config = LoopConfig(policy=args.policy, seed=args.seed, steps=args.steps,
                        max_steps=max(args.max_steps, args.steps),
                        engine=args.engine or DEFAULT_ENGINE, workers=args.workers,
                        plan_latency=args.plan_latency,
                        random_rate=rate if rate is not None else 0.01,
                        random_last=args.random_last)
    show = progress_line("simulate")
    result = simulate(spec, events, config, progress=show)
    if show is not None:
        print(file=sys.stderr)
    return result


def failed_plans(result: Any) -> list[dict[str, Any]]:
    """Return one record per failed plan of ``result`` (:meth:`RunResult.failed_plans`)."""
    return list(result.failed_plans())


def failure_lines(result: Any, shown: int = 5) -> list[str]:
    """Return terminal lines for the failed plans and dispatcher faults of ``result``."""
    lines = []
    fails = failed_plans(result)
    for f in fails[:shown]:
        lines.append(f"  plan failed at step {f['step']}: {f['group']} "
                     f"{{{', '.join(f['active'])}}}: {f['outcome']}: {f['reason']}")
        lines.append(f"    try: {f['try']}")
    if len(fails) > shown:
        lines.append(f"  ... and {len(fails) - shown} more failed plans (planning.jsonl)")
    faults = [e for e in result.events if e.get("type") == "dispatcher-fault"]
    for e in faults[:shown]:
        lines.append(f"  dispatcher fault at step {e.get('step')}: {e.get('message', e)}")
    if len(faults) > shown:
        lines.append(f"  ... and {len(faults) - shown} more dispatcher faults (events.jsonl)")
    return lines


def parts_line(s: Mapping[str, Any]) -> str:
    """Return how a run closed on its parts' lassos ended, from its summary."""
    parts = s.get("lasso_parts") or []
    periods = [int(p["period"]) for p in parts]
    return (f"closed on {len(parts)} parts' lassos from step {s.get('parts_start')} "
            f"(periods {min(periods)}-{max(periods)} steps; trace record lasso-parts)"
            if periods else f"closed on its parts' lassos from step {s.get('parts_start')}")


def run(args: argparse.Namespace) -> int:
    """Simulate and write the run directory; return 1 when a plan failed, else 0."""
    from ltlreact.fileio import check_output_dir

    check_output_dir(args.out)
    spec, events, rate = load_inputs(args.spec, args.events)
    result = simulate_args(args, spec, events, rate)
    out = result.write(args.out)
    s = result.summary()
    failed = bool(s["plans_failed"] or s.get("dispatcher_faults"))
    closed = s["lasso"] or s.get("lasso_kind") == "parts"
    code = 1 if failed else (0 if closed else 3)
    if args.json:
        print(json.dumps({**s, "out": str(out), "failed_plans": failed_plans(result),
                          "exit_code": code}, indent=2, default=list))
        return code
    end = (f"lasso from step {s['loop_start']}" if s["lasso"]
           else parts_line(s) if s.get("lasso_kind") == "parts"
           else "no repetition within the horizon (finite trace)")
    print(f"{s['steps']} steps ({end}), {s['plans']} plans ({s['plans_failed']} failed), "
          f"policy {s['policy']}")
    for line in failure_lines(result):
        print(line)
    if not closed and not failed:
        need = s.get("horizon_needed")
        print("  finite trace: " + (f"the plans repeat together only after about {need} "
                                    "steps: raise --max-steps" if need else
                                    "the closed loop had not settled: raise --steps"))
    print(f"wrote {out / 'trace.jsonl'}, planning.jsonl, events.jsonl, summary.json")
    return code
