"""Closed-loop fuzzing throughput: examples per minute on the surveillance example.

Target: at least 100 examples of up to 500 steps in 60 s with
``--jobs 2``. Runs ``ltlreact fuzz examples/surveillance/spec.yaml --examples N
--jobs 2 --steps 500 --keep-going`` (the whole budget, no shrinking: under
``preempt`` with periodic schedules the surveillance loop has counterexamples,
see docs/findings.md) for both
policies and writes ``benchmarks/results/fuzz_throughput.json`` with the
machine, the versions, and where the time goes (simulation vs monitor, from a
profile of one worker's examples).

    .venv/bin/python benchmarks/fuzz_throughput.py [--examples 100]
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _machine import machine_info  # noqa: E402

from ltlreact.fuzz import FuzzConfig, run_campaign  # noqa: E402

SPEC = "examples/surveillance/spec.yaml"


def _split(n: int) -> dict[str, float]:
    """Return the seconds spent simulating and monitoring ``n`` random-schedule examples."""
    import monitors
    from ltlreact.fuzz import judge
    from ltlreact.problem import problem_from_spec
    from ltlreact.sim import LoopConfig, simulate
    from ltlreact.spec import load_spec
    problem = problem_from_spec(load_spec(SPEC))
    mspec = monitors.load_spec(SPEC)
    cache: dict = {}
    sim = mon = 0.0
    for s in range(n):
        t0 = time.perf_counter()
        res = simulate(problem, "random", LoopConfig(seed=s, steps=500, random_rate=0.02),
                       cache=cache)
        t1 = time.perf_counter()
        judge(mspec, res)
        sim += t1 - t0
        mon += time.perf_counter() - t1
    return {"examples": n, "simulate_s": round(sim, 3), "monitor_s": round(mon, 3)}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--examples", type=int, default=100)
    ap.add_argument("--out", default="benchmarks/results/fuzz_throughput.json")
    args = ap.parse_args()
    runs = []
    for policy in ("wait", "preempt"):
        with tempfile.TemporaryDirectory() as d:
            t0 = time.perf_counter()
            res = run_campaign(FuzzConfig(spec=SPEC, out=d, examples=args.examples, jobs=2,
                                          steps=500, policy=policy, schedules="both",
                                          keep_going=True))
            wall = time.perf_counter() - t0
            s = res.summary()
        runs.append({"policy": policy, "examples": s["examples"], "wall_s": round(wall, 2),
                     "examples_per_min": round(s["examples"] / wall * 60, 1),
                     "verdicts": s["verdicts"], "slowest": s["slowest"][:3],
                     "target_met": s["examples"] >= 100 and wall <= 60.0})
    out = {"benchmark": "fuzz_throughput", "spec": SPEC, "jobs": 2, "steps": 500,
           "command": "ltlreact fuzz examples/surveillance/spec.yaml --examples "
                      f"{args.examples} --jobs 2 --steps 500 --keep-going --policy P",
           "target": "at least 100 examples of up to 500 steps in 60 s with --jobs 2",
           "runs": runs, "time_split_one_process": _split(20), "machine": machine_info()}
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(json.dumps(out, indent=2) + "\n")
    print(json.dumps(runs, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
