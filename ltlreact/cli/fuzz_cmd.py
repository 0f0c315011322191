"""``ltlreact fuzz``: fuzz a spec's closed loop with admissible environments (docs/fuzzing.md).

Runs ``--examples`` Hypothesis examples (finite and/or periodic schedules)
through the closed loop, judges every trace with the independent monitor
(both routes) and its safety monitors, prints a progress bar and a summary,
and exits 1 with ``DIR/counterexample.yaml`` (replay with ``ltlreact
simulate SPEC --events DIR/counterexample.yaml``) and its trace when a run
fails. ``DIR/hypothesis`` is the example database: a rerun tries past failures
first. Ctrl-C keeps the database, the finished results and every failing
example found so far (exit 130). The directory is append-only: a rerun of the
same campaign adds run N+1, a different one is refused unless ``--fresh``;
``DIR/manifest.json`` lists every file the campaign wrote.

Exit codes (docs/cli.md): 0 no counterexample and every example concluded;
1 a counterexample; 2 bad input; 3 some examples were inconclusive (no lasso
within the horizon: raise ``--max-steps``; a warning on stderr); 4 a worker
failed; 130 interrupted. ``--cluster ADDRESS|local`` runs the examples on a
Dask cluster (:mod:`ltlreact.fuzz.cluster`). ``--json``
prints the campaign summary (``DIR/summary.json``) as one object.
"""

from __future__ import annotations

import argparse
import json
import sys

from ltlreact.errors import LtlreactError

__all__ = ["HELP", "add_arguments", "run", "format_summary"]

HELP = "fuzz the closed loop of a spec with admissible environment schedules (Hypothesis)"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add ``fuzz``'s arguments to ``parser``."""
    parser.add_argument("spec", metavar="SPEC", help="spec file (docs/spec-format.md)")
    parser.add_argument("--examples", type=int, default=100,
                        help="examples to run, over all workers (default 100)")
    parser.add_argument("--seed", type=int, default=0, help="campaign seed (default 0)")
    parser.add_argument("--policy", choices=("wait", "preempt"), default="wait",
                        help="re-planning policy (default wait)")
    parser.add_argument("--schedules", choices=("finite", "periodic", "both"), default="both",
                        help="schedule class (default both)")
    parser.add_argument("--jobs", type=int, default=1,
                        help="parallel worker processes (default 1); with more than one, "
                             "they run the campaign's seeded chunks of 10 examples, the "
                             "same examples a --cluster runs")
    parser.add_argument("--cluster", metavar="ADDRESS", default=None,
                        help="run the examples on a Dask cluster: a scheduler address "
                             "(tcp://HOST:8786) or 'local' (a LocalCluster of --jobs "
                             "workers); docs/fuzzing.md, \"On a cluster\"")
    parser.add_argument("--steps", type=int, default=500,
                        help="horizon of one run that has not settled (default 500)")
    parser.add_argument("--max-steps", type=int, default=20_000,
                        help="how far a run's horizon may grow, sized from its plans, so "
                             "that its lasso closes (default 20000)")
    parser.add_argument("--engine", choices=("exact", "fast"), default=None,
                        help="planner engine (default fast)")
    parser.add_argument("--keep-going", action="store_true",
                        help="run the whole budget: count every failing example, save the "
                             "smallest one found without shrinking (for statistics and "
                             "throughput)")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    parser.add_argument("--out", required=True,
                        help="campaign directory: append-only, its files listed in "
                             "DIR/manifest.json; a rerun of the same campaign adds run N+1")
    parser.add_argument("--fresh", action="store_true",
                        help="start the campaign directory over: delete the files its "
                             "manifest lists (not the example database, never a file it did "
                             "not write) instead of refusing a different campaign")
    parser.add_argument("--json", action="store_true",
                        help="print the campaign summary as one JSON object")


def format_summary(s: dict[str, object]) -> str:
    """Return the text summary of a campaign summary dict."""
    lines = [f"{s['examples']} examples ({s['shrink_runs']} shrink runs), {s['events']} events, "
             f"{s['wall_s']} s ({s['examples_per_min']} examples/min)",
             "verdicts: " + ", ".join(f"{k} {v}" for k, v in sorted(
                 dict(s["verdicts"]).items())) if s["verdicts"] else "verdicts: none"]  # type: ignore[call-overload]
    slow = list(s["slowest"])  # type: ignore[call-overload]
    if slow:
        lines.append("slowest: " + "; ".join(
            f"w{r['worker']}#{r['example']} {r['wall_s']} s ({r['events']} events, "
            f"{r['steps']} steps)" for r in slow[:3]))
    cl = s.get("cluster")
    if cl:
        c = dict(cl)  # type: ignore[call-overload]
        lines.append(f"cluster {c['address']}: {c['chunks']} chunks on {len(c['workers'])} "
                     f"workers" + (f", lost {len(c['workers_lost'])} workers"
                                   if c["workers_lost"] else "")
                     + (f", resubmitted chunks {c['resubmitted']}" if c["resubmitted"] else ""))
    if s.get("interrupted"):
        lines.append("interrupted: the database, the finished results and every failing "
                     "example found are kept")
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    """Run the campaign; return 1 on a counterexample, 130 when interrupted, else 0."""
    from ltlreact.fileio import check_output_dir
    from ltlreact.fuzz import FuzzConfig, ProgressBar, run_campaign

    if args.jobs < 1 or args.examples < 1 or args.steps < 1:
        raise LtlreactError("--jobs, --examples and --steps must be >= 1",
                            hint="pass positive numbers")
    config = FuzzConfig(spec=args.spec, out=args.out, examples=args.examples, seed=args.seed,
                        policy=args.policy, schedules=args.schedules, jobs=args.jobs,
                        steps=args.steps, engine=args.engine, max_steps=args.max_steps,
                        keep_going=args.keep_going, fresh=args.fresh, cluster=args.cluster)
    check_output_dir(args.out)
    bar = None if args.no_progress or not sys.stderr.isatty() else ProgressBar(args.examples)
    result = run_campaign(config, progress=bar.update if bar else None)
    if bar:
        bar.close()
    s = result.summary()
    if args.json:
        print(json.dumps({**s, "out": str(args.out), "exit_code": result.exit_code},
                         indent=2, default=list))
        return result.exit_code
    print(format_summary(s))
    cex = result.counterexample
    if cex:
        print(f"COUNTEREXAMPLE ({cex['events']} events"
              + (f", repeating {tuple(cex['repeat'])}" if cex["repeat"] else "") + "):")
        for f in cex["failures"][:5]:
            print(f"  {f}")
        print(f"wrote {cex['file']}" + (f" and {cex['trace']}" if cex.get("trace") else ""))
        print(f"replay: ltlreact simulate {args.spec} --events {cex['file']} --policy "
              f"{args.policy} --steps {args.steps} --out RUN")
    elif result.inconclusive:
        print(f"INCONCLUSIVE: {result.inconclusive} of {s['examples']} examples closed no "
              f"lasso within their horizon (up to --max-steps {args.max_steps}), so no "
              f"verdict covers them: neither a pass nor a failure; raise --max-steps (their "
              f"results/ records give the steps run); wrote {args.out}/summary.json",
              file=sys.stderr)
        print(f"inconclusive: {result.inconclusive} of {s['examples']} examples; wrote "
              f"{args.out}/summary.json")
    else:
        print(f"no counterexample; every example concluded; wrote {args.out}/summary.json")
    return result.exit_code
