"""Throughput of the independent monitor on a long lasso trace of the surveillance example.

Builds a lasso trace of examples/surveillance/spec.yaml (r1 patrols p1..p4 and
leaves for its charger p8 whenever its battery b1 drops, r3 patrols p5..p7,
r2 stays parked): scenario ``short-loop`` has a loop of one patrol round,
``long-loop`` a loop of half the trace with battery events inside it. Times
reading the trace, route (a) Spot, route (b) the own evaluator, the safety
monitors and the whole check; measures peak memory with tracemalloc at two
trace lengths to show it grows linearly. Target: each route <= 2 s on
100,000 steps (2-core machine).

    .venv/bin/python benchmarks/monitor_throughput.py [--quick] [--out PATH]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import tempfile
import time
import tracemalloc
from pathlib import Path

import numpy as np
import yaml

ROOT = Path(__file__).resolve().parent.parent
SPEC = ROOT / "examples" / "surveillance" / "spec.yaml"


def build(n_steps: int, scenario: str, seed: int) -> tuple[list[str], object]:
    """Return the trace lines and the spec of a ``n_steps`` lasso."""
    from monitors.spec import load_spec
    from monitors.tracefile import shortest_path, trace_lines

    spec = load_spec(SPEC)
    rng = np.random.default_rng(seed)

    def at(p: str):  # noqa: ANN202
        (c,) = spec.propositions[p].cells
        return c

    avoid = [at("p9")]
    patrol = [at("p1")]
    for s in ("p2", "p3", "p4", "p1"):
        patrol += shortest_path(spec, "r1", patrol[-1], at(s), avoid)[1:]
    patrol = patrol[:-1]
    go = shortest_path(spec, "r1", at("p1"), at("p8"), avoid)
    back = shortest_path(spec, "r1", at("p8"), at("p1"), avoid)
    excursion = go + [at("p8")] * 2 + back[1:-1]  # 3 steps on p8
    uav = [at("p5")]
    for s in ("p6", "p7", "p5"):
        uav += shortest_path(spec, "r3", uav[-1], at(s))[1:]
    uav = uav[:-1]
    pre1 = shortest_path(spec, "r1", at("p8"), at("p1"), avoid)[:-1]
    pre3 = shortest_path(spec, "r3", at("p10"), at("p5"))[:-1]
    k0 = max(len(pre1), len(pre3))

    r1: list = [pre1[0]] * (k0 - len(pre1)) + pre1
    b1: list[bool] = [True] * k0

    def blocks(length: int, events: bool) -> tuple[list, list[bool]]:
        cells: list = []
        batt: list[bool] = []
        while len(cells) < length:
            if events and rng.random() < 0.15:
                cells += excursion
                n_go = len(go) - 1
                batt += [False] * (n_go + 3) + [True] * (len(excursion) - n_go - 3)
            else:
                cells += patrol
                batt += [True] * len(patrol)
        return cells, batt

    if scenario == "short-loop":
        c, b = blocks(n_steps - k0 - 7 * len(patrol), True)
        r1 += c
        b1 += b
        k = len(r1)
        r1 += patrol * 7
        b1 += [True] * (7 * len(patrol))
    else:
        c, b = blocks(n_steps // 2 - k0, True)
        r1 += c
        b1 += b
        k = len(r1)
        c, b = blocks(n_steps - k, True)
        r1 += c
        b1 += b
    while (len(r1) - k) % len(uav):
        r1.append(at("p1"))  # r1 waits on p1 so that the UAV's loop closes too
        b1.append(True)
    n = len(r1)
    r3 = [pre3[0]] * (k0 - len(pre3)) + pre3
    r3 += [uav[i % len(uav)] for i in range(n - len(r3))]
    robots = [{"r1": r1[t], "r2": at("p9"), "r3": r3[t]} for t in range(n)]
    sensors = [{"b1": b1[t], "b2": True, "b3": True, "intrusion": False} for t in range(n)]
    lines = trace_lines(spec, sensors, [{"intrusion": None}] * n, robots, k,
                        spec_path=str(SPEC.relative_to(ROOT)))
    return lines, spec


def measure(n_steps: int, scenario: str, seed: int) -> dict[str, object]:
    """Return the timings and memory of checking one generated trace."""
    from monitors import spot_route
    from monitors.check import check
    from monitors.labels import label_word
    from monitors.lasso import evaluate
    from monitors.safety import check_safety
    from monitors.trace import read_trace

    lines, spec = build(n_steps, scenario, seed)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "trace.jsonl"
        path.write_text("\n".join(lines) + "\n")
        size = path.stat().st_size
        del lines
        tracemalloc.start()  # memory pass (tracemalloc slows allocation down)
        mtrace = read_trace(path, spec)
        check(spec, mtrace, route="both")
        _, peak = tracemalloc.get_traced_memory()
        tracemalloc.stop()
        del mtrace
        t0 = time.perf_counter()  # timing pass
        trace = read_trace(path, spec)
        t_read = time.perf_counter() - t0
        t0 = time.perf_counter()
        word = label_word(spec, trace)
        t_label = time.perf_counter() - t0
        t0 = time.perf_counter()
        values = evaluate(spec.phi, word)
        own = [bool(values[q.formula][0]) for q in spec.queries] + [bool(values[spec.phi][0])]
        t_own = time.perf_counter() - t0
        t0 = time.perf_counter()
        theirs = [spot_route.satisfies(q.formula, word) for q in spec.queries]
        theirs.append(spot_route.satisfies(spec.phi, word))
        t_spot = time.perf_counter() - t0
        t0 = time.perf_counter()
        safety = check_safety(spec, trace)
        t_safety = time.perf_counter() - t0
        t0 = time.perf_counter()
        report = check(spec, trace, route="both")
        t_check = time.perf_counter() - t0
    if own != theirs:
        raise SystemExit(f"routes disagree: own {own}, spot {theirs}")
    return {"scenario": scenario, "steps": trace.n, "loop_start": trace.loop_start,
            "trace_bytes": size, "verdict": report.verdict,
            "safety_violations": len(safety),
            "seconds": {"read_trace": round(t_read, 4), "labels": round(t_label, 4),
                        "route_b_own": round(t_own, 4), "route_a_spot": round(t_spot, 4),
                        "safety": round(t_safety, 4), "check_both_routes": round(t_check, 4)},
            "peak_memory_mib": round(peak / 2**20, 2)}


def machine() -> dict[str, object]:
    """Return machine info and versions."""
    from monitors import spot_route

    return {"python": sys.version.split()[0], "platform": platform.platform(),
            "processor": platform.processor() or platform.machine(), "cpus": os.cpu_count(),
            "load_average": list(os.getloadavg()), "numpy": np.__version__,
            "pyyaml": yaml.__version__, "spot": spot_route.spot_version()}


def main() -> int:
    """Run the benchmark and write its JSON results."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="10,000 steps instead of 100,000")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results" /
                                         "monitor_throughput.json"))
    args = ap.parse_args()
    big = 10_000 if args.quick else 100_000
    runs = []
    for scenario in ("short-loop", "long-loop"):
        for n in (big // 2, big):
            r = measure(n, scenario, args.seed)
            runs.append(r)
            print(json.dumps(r), flush=True)
    target = 2.0
    full = [r for r in runs if r["steps"] >= big]
    result = {
        "benchmark": "monitor_throughput", "quick": args.quick, "seed": args.seed,
        "target_seconds_per_route": target, "machine": machine(), "runs": runs,
        "meets_target": all(r["seconds"]["route_a_spot"] <= target  # type: ignore[index]
                            and r["seconds"]["route_b_own"] <= target  # type: ignore[index]
                            for r in full),
    }
    Path(args.out).write_text(json.dumps(result, indent=2) + "\n")
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
