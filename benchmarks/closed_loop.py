"""Benchmark the closed loop: steps per second, planning and response times.

Measures (results in benchmarks/results/closed_loop.json, with machine info):

- steps simulated per second for the surveillance example over 10,000
  steps (a random schedule over the whole horizon so the run never closes a
  lasso early; in-process planning with the plan cache, as the fuzzer runs);
- for both case studies and both policies, on the bundled event files:
  planning calls, planning wall time (per call, total, max), and response
  times (steps from a sensor change to the completed response), with
  parallel worker processes as ``ltlreact run`` uses them.

Run: ``.venv/bin/python benchmarks/closed_loop.py``.
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path
from typing import Any

from _machine import machine_info  # the script's folder is on sys.path when run

from ltlreact.sim import LoopConfig, simulate
from ltlreact.spec import load_events, load_spec

ROOT = Path(__file__).resolve().parents[1]

SPECS = {"surveillance": ROOT / "examples/surveillance/spec.yaml",
         "warehouse": ROOT / "examples/warehouse/spec.yaml"}


def throughput(steps: int = 10_000) -> dict[str, Any]:
    spec = load_spec(SPECS["surveillance"])
    cache: dict[Any, Any] = {}
    # warm-up
    simulate(spec, "random", LoopConfig(seed=1, steps=200, random_rate=0.005), cache=cache)
    t0 = time.perf_counter()
    res = simulate(spec, "random", LoopConfig(seed=1, steps=steps, random_rate=0.005,
                                              random_last=steps), cache=cache)
    wall = time.perf_counter() - t0
    s = res.summary()
    return {"example": "surveillance", "steps_requested": steps, "steps": s["steps"],
            "lasso": s["lasso"], "wall_s": round(wall, 3),
            "steps_per_s": round(s["steps"] / wall, 1), "plans": s["plans"],
            "plans_cached": s["plans_cached"], "random_rate": 0.005, "seed": 1}


def per_policy() -> list[dict[str, Any]]:
    out = []
    for name, path in SPECS.items():
        spec = load_spec(path)
        events = load_events(spec.events_path, spec)
        for policy in ("wait", "preempt"):
            res = simulate(spec, events, LoopConfig(policy=policy, steps=5000, workers=2))
            s = res.summary()
            times = [p["planning_s"] for p in res.planning
                     if p.get("outcome") == "planned" and not p.get("cached")]
            out.append({"example": name, "policy": policy, "steps": s["steps"],
                        "loop_start": s["loop_start"], "plans": s["plans"],
                        "plans_failed": s["plans_failed"],
                        "planning_s": {"per_call": times, **s["planning_s"]},
                        "response_steps": s["response_steps"],
                        "wall_s": s["wall_s"]})
    return out


def main() -> int:
    result = {"benchmark": "closed_loop", "machine": machine_info(),
              "throughput": throughput(), "policies": per_policy(),
              "timestamp": time.strftime("%Y-%m-%dT%H:%M:%S")}
    dest = ROOT / "benchmarks/results/closed_loop.json"
    dest.parent.mkdir(parents=True, exist_ok=True)
    dest.write_text(json.dumps(result, indent=2) + "\n")
    print(json.dumps(result["throughput"], indent=2))
    for row in result["policies"]:
        print(row["example"], row["policy"], row["plans"], row["planning_s"]["total"],
              row["response_steps"])
    return 0


if __name__ == "__main__":
    sys.exit(main())
