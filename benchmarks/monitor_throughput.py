"""Throughput of the independent monitor on long lasso traces (surveillance, warehouse).

Builds a lasso trace of examples/surveillance/spec.yaml (r1 patrols p1..p4 and
leaves for its charger p8 whenever its battery b1 drops, r3 patrols p5..p7,
r2 stays parked): scenario ``short-loop`` has a loop of one patrol round,
``long-loop`` a loop of half the trace with battery events inside it. The
``warehouse-*`` scenarios do the same with examples/warehouse/spec.yaml, whose
queries contain ``X`` (no stutter compression): item and delivery events all
along the trace, the loop one serving round with i1 and d1 held
(``warehouse-short-loop``) or half the trace (``warehouse-long-loop``). Times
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
WAREHOUSE = ROOT / "examples" / "warehouse" / "spec.yaml"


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


def build_warehouse(n_steps: int, scenario: str, seed: int) -> tuple[list[str], object]:
    """Return the trace lines and the spec of a ``n_steps`` warehouse lasso (X-formulas).

    r1 serves items (home g1 -> p_k -> sd_k -> g1 with i_k raised until sd_k),
    r2 deliveries (g2 -> sp_k -> d -> g2 with d_k raised until d), the UAV r3
    patrols p1_air..p3_air, d_air and its pad a. ``warehouse-short-loop``: the
    loop is one round serving item 1 and delivery 1 with i1 and d1 held;
    ``warehouse-long-loop``: the loop is half the trace, random items inside.
    """
    from monitors.spec import load_spec
    from monitors.tracefile import shortest_path, trace_lines

    spec = load_spec(WAREHOUSE)
    rng = np.random.default_rng(seed)
    sensors = list(spec.sensors)

    def at(p: str):  # noqa: ANN202
        (c,) = spec.propositions[p].cells
        return c

    def tour(robot: str, stops: list[str]) -> list:
        cells = [at(stops[0])]
        for s in stops[1:]:
            cells += shortest_path(spec, robot, cells[-1], at(s))[1:]
        return cells

    def serve(robot: str, home: str, pick: str, drop: str, flag: str,
              hold: bool) -> tuple[list, list[str | None]]:
        """Return the cells of one round and, per step, the raised sensor."""
        go = tour(robot, [home, pick, drop])
        back = tour(robot, [drop, home])[1:]
        raised: list[str | None] = [flag] * len(go) + [flag if hold else None] * len(back)
        return go + back, raised

    def ground(robot: str, home: str, picks: list[str], drops: list[str], flags: list[str],
               length: int, events: bool) -> tuple[list, list[str | None]]:
        cells: list = []
        raised: list[str | None] = []
        while len(cells) < length:
            if events and rng.random() < 0.3:
                cells += [at(home)] * 3
                raised += [None] * 3
            else:
                k = int(rng.integers(len(picks))) if events else 0
                c, r = serve(robot, home, picks[k], drops[k], flags[k], hold=not events)
                cells += c
                raised += r
        return cells, raised

    patrol = tour("r3", ["a", "p1_air", "p2_air", "p3_air", "d_air", "a"])[:-1]
    plans = {"r1": ("g1", ["p1", "p2", "p3"], ["sd1", "sd2", "sd3"], ["i1", "i2", "i3"]),
             "r2": ("g2", ["sp1", "sp2", "sp3"], ["d", "d", "d"], ["d1", "d2", "d3"])}
    cells: dict[str, list] = {}
    raised: dict[str, list[str | None]] = {}
    long_loop = scenario == "warehouse-long-loop"
    pre_len = n_steps // 2 if long_loop else n_steps - 60
    for r, (home, picks, drops, flags) in plans.items():
        c, rs = ground(r, home, picks, drops, flags, pre_len, True)
        cells[r], raised[r] = [at(home)] + c, [None] + rs  # sensors start at their initial
    k = max(len(c) for c in cells.values())
    for r, (home, *_) in plans.items():
        pad = k - len(cells[r])
        cells[r] += [at(home)] * pad
        raised[r] += [None] * pad
    loop: dict[str, list] = {}
    loop_raised: dict[str, list[str | None]] = {}
    for r, (home, picks, drops, flags) in plans.items():
        length = n_steps - k if long_loop else 1
        loop[r], loop_raised[r] = ground(r, home, picks, drops, flags, length, long_loop)
    period = max(len(c) for c in loop.values())
    period += -period % len(patrol)  # the UAV's loop closes too
    for r, (home, *_) in plans.items():
        pad = period - len(loop[r])
        cells[r] += loop[r] + [at(home)] * pad
        hold = loop_raised[r][-1]
        raised[r] += loop_raised[r] + [hold] * pad
    n = len(cells["r1"])
    uav = [patrol[t % len(patrol)] for t in range(n)]
    robots = [{"r1": cells["r1"][t], "r2": cells["r2"][t], "r3": uav[t]} for t in range(n)]
    rows = []
    for t in range(n):
        row = {s: bool(spec.sensors[s].initial) for s in sensors}
        for r in plans:
            if raised[r][t] is not None:
                row[raised[r][t]] = True
        rows.append(row)
    lines = trace_lines(spec, rows, [{}] * n, robots, k,
                        spec_path=str(WAREHOUSE.relative_to(ROOT)))
    return lines, spec


def measure(n_steps: int, scenario: str, seed: int) -> dict[str, object]:
    """Return the timings and memory of checking one generated trace."""
    from monitors import spot_route
    from monitors.check import check
    from monitors.labels import label_word
    from monitors.lasso import evaluate
    from monitors.safety import check_safety
    from monitors.trace import read_trace

    maker = build_warehouse if scenario.startswith("warehouse") else build
    lines, spec = maker(n_steps, scenario, seed)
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
        memo: dict = {}  # as check() does: Phi reuses the queries' verdicts
        theirs = [spot_route.satisfies(q.formula, word, memo=memo) for q in spec.queries]
        theirs.append(spot_route.satisfies(spec.phi, word, memo=memo))
        t_spot = time.perf_counter() - t0
        t0 = time.perf_counter()
        safety = check_safety(spec, trace)
        t_safety = time.perf_counter() - t0
        t0 = time.perf_counter()
        report = check(spec, trace, route="both")
        t_check = time.perf_counter() - t0
    if own != theirs:
        raise SystemExit(f"routes disagree: own {own}, spot {theirs}")
    return {"scenario": scenario, "requested_steps": n_steps, "steps": trace.n,
            "loop_start": trace.loop_start,
            "trace_bytes": size, "verdict": report.verdict,
            "safety_violations": len(safety),
            "seconds": {"read_trace": round(t_read, 4), "labels": round(t_label, 4),
                        "route_b_own": round(t_own, 4), "route_a_spot": round(t_spot, 4),
                        "safety": round(t_safety, 4), "check_both_routes": round(t_check, 4)},
            "query_verdicts": {q.name: q.verdict for q in report.queries},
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
    for scenario in ("short-loop", "long-loop", "warehouse-short-loop", "warehouse-long-loop"):
        for n in (big // 2, big):
            r = measure(n, scenario, args.seed)
            runs.append(r)
            print(json.dumps(r), flush=True)
    target = 2.0
    full = [r for r in runs if r["requested_steps"] == big]  # lassos end near, not at, big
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
