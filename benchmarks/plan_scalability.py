"""Benchmark: planning time of the initial plans of Table III (Singh & Saha, Sec. IV-C).

For each of the five rows (scenarios of :mod:`ltlreact.scenarios`, files in
examples/scalability/), plan every group for the initial sensor values with
the ``fast`` engine and record per group and in total the median wall time
of several runs, cold (fresh planner cache and gf-cover memo: Spot
translation, move structures and distance tables included) and warm (cache
kept, as when the manager re-plans). An untimed first pass loads the
compiled kernels (numba's on-disk cache), a one-time cost per process
recorded as ``first_pass_s``.
Targets: every row at most 1/10 of the paper's PT, with optimal plans; and
``fast`` at least 100x faster than ``exact`` on a 2-robot 20x20 patrol.

Run: ``.venv/bin/python benchmarks/plan_scalability.py [--quick] [--runs N]``.
Writes benchmarks/results/plan_scalability.json.
"""

from __future__ import annotations

import argparse
import json
import random
import statistics
import sys
import time
from pathlib import Path
from typing import Any

from ltlreact.errors import PlannerLimit
from ltlreact.planner import Limits, PlannerCache, plan
from ltlreact.problem import problem_from_spec, query_status, reduced_spec
from ltlreact.scenarios import ROWS
from ltlreact.spec import load_spec
from ltlreact.ts import RobotTS

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _machine import machine_info  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "benchmarks" / "results" / "plan_scalability.json"


def _row(name: str, paper_pt: float, runs: int) -> dict[str, Any]:
    spec = load_spec(ROOT / "examples" / "scalability" / f"{name}.yaml")
    pb = problem_from_spec(spec)
    values = dict(pb.sensors)
    groups = []
    cold_totals: list[float] = []
    warm_totals: list[float] = []
    per_group: list[dict[str, Any]] = []
    jobs = []
    for g in pb.groups:
        formula = reduced_spec(g.queries, query_status(g, values))
        jobs.append((g, formula, [pb.robots[r] for r in g.robots]))
    cold = [[0.0] * runs for _ in jobs]
    warm = [[0.0] * runs for _ in jobs]
    plans = [None] * len(jobs)
    # One untimed pass first: it loads the compiled kernels of the planner's methods
    # (numba's on-disk cache; a one-time cost per process, recorded as first_pass_s).
    t0 = time.perf_counter()
    for _, formula, robots in jobs:
        plan(robots, formula, engine="fast", cache=PlannerCache())
    first_pass = time.perf_counter() - t0
    for i in range(runs):
        cache = PlannerCache()  # cold: a new cache (translations, move structures, tables)
        for j, (_, formula, robots) in enumerate(jobs):
            t0 = time.perf_counter()
            p = plan(robots, formula, engine="fast", cache=cache)
            cold[j][i] = time.perf_counter() - t0
            t0 = time.perf_counter()
            p = plan(robots, formula, engine="fast", cache=cache)
            warm[j][i] = time.perf_counter() - t0
            plans[j] = p
    for i in range(runs):
        cold_totals.append(sum(c[i] for c in cold))
        warm_totals.append(sum(w[i] for w in warm))
    for j, (g, formula, robots) in enumerate(jobs):
        p = plans[j]
        assert p is not None
        per_group.append({
            "queries": [q.name for q in g.queries], "robots": [r.name for r in robots],
            "formula": formula,
            "method": p.stats.get("method"), "gf_case": p.stats.get("gf_case"),
            "cost_suffix": p.cost_suffix, "cost_prefix": p.cost_prefix,
            "optimal": p.optimal, "gap": p.gap,
            "suffix_optimal": p.gap == 0.0,
            "cold_s_median": statistics.median(cold[j]),
            "warm_s_median": statistics.median(warm[j]),
        })
        groups.append(g)
    total = statistics.median(cold_totals)
    return {
        "row": name, "paper_pt_s": paper_pt, "target_s": paper_pt / 10,
        "total_cold_s_median": total, "total_warm_s_median": statistics.median(warm_totals),
        "first_pass_s": first_pass,
        "meets_target_cold": total <= paper_pt / 10,
        "meets_target_warm": statistics.median(warm_totals) <= paper_pt / 10,
        "all_suffix_optimal": all(g["gap"] == 0.0 for g in per_group),
        "all_optimal": all(g["optimal"] for g in per_group),
        "meets_target": total <= paper_pt / 10 and all(g["optimal"] for g in per_group),
        "groups": per_group, "runs": runs,
    }


def patrol_20x20(seed: int = 7) -> tuple[list[RobotTS], str]:
    """Return two UGVs on a 20x20 grid with 4 seeded patrol points, and ``GF`` of each."""
    rng = random.Random(seed)
    cells = [(x, y) for x in range(20) for y in range(20)]
    free = set(cells)
    moves = {c: [((c[0] + dx, c[1] + dy), 1) for dx, dy in ((1, 0), (-1, 0), (0, 1), (0, -1))
                 if (c[0] + dx, c[1] + dy) in free] for c in cells}
    pts = rng.sample(cells, 6)
    labels = {pts[i]: {f"a{i + 1}"} for i in range(4)}
    robots = [RobotTS.build(f"r{i + 1}", moves, start=pts[4 + i], stay_cost=0, labels=labels)
              for i in range(2)]
    return robots, "FG(F a1 & F a2 & F a3 & F a4)"


def _versus_exact(quick: bool, exact_states: int = 3_000_000,
                  exact_time: float = 300.0) -> dict[str, Any]:
    robots, formula = patrol_20x20()
    runs = 3 if quick else 5
    tf = []
    for _ in range(runs):
        t0 = time.perf_counter()
        pf = plan(robots, formula, engine="fast", cache=PlannerCache())
        tf.append(time.perf_counter() - t0)
    out: dict[str, Any] = {"instance": "2 UGVs, 20x20, 4 patrol points, seed 7",
                           "formula": formula, "fast_s_median": statistics.median(tf),
                           "fast_cost": [pf.cost_suffix, pf.cost_prefix],
                           "fast_method": pf.stats.get("method")}
    if quick:
        out["exact_s"] = None
        return out
    bound = Limits(max_states=exact_states, time_limit_s=exact_time)
    out["exact_bound"] = {"max_states": bound.max_states, "time_limit_s": bound.time_limit_s}
    t0 = time.perf_counter()
    try:
        pe = plan(robots, formula, engine="exact", cache=PlannerCache(), limits=bound)
    except PlannerLimit as exc:
        te = time.perf_counter() - t0
        best = exc.best
        out.update({"exact_s": None, "exact_finished": False, "exact_stopped_after_s": te,
                    "exact_stopped_by": exc.message,
                    "exact_best_cost": None if best is None else [best.cost_suffix,
                                                                  best.cost_prefix],
                    "speedup_at_least": te / statistics.median(tf)})
        return out
    te = time.perf_counter() - t0
    out.update({"exact_s": te, "exact_finished": True,
                "exact_cost": [pe.cost_suffix, pe.cost_prefix],
                "exact_product_states": pe.stats.get("product_states"),
                "speedup": te / statistics.median(tf),
                "same_suffix_cost": pe.cost_suffix == pf.cost_suffix,
                "same_prefix_cost": pe.cost_prefix == pf.cost_prefix})
    return out


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark and write its JSON results."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="a seconds-long smoke run")
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--no-exact", action="store_true", help="skip the exact-engine comparison")
    ap.add_argument("--exact-states", type=int, default=3_000_000,
                    help="Limits.max_states of the exact run")
    ap.add_argument("--exact-time", type=float, default=300.0,
                    help="time limit (s) of the exact run")
    args = ap.parse_args(argv)
    rows = ROWS[:1] if args.quick else ROWS
    runs = 1 if args.quick else args.runs
    done = []
    for r in rows:
        done.append(_row(r.name, r.paper_pt_s, runs))
        print(f"{r.name}: {done[-1]['total_cold_s_median']:.4f} s cold", flush=True)
    result = {"benchmark": "plan_scalability", "machine": machine_info(), "quick": args.quick,
              "rows": done,
              "fast_vs_exact": _versus_exact(args.quick or args.no_exact, args.exact_states,
                                             args.exact_time)}
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text(json.dumps(result, indent=2) + "\n", encoding="utf-8")
    for r in result["rows"]:
        print(f"{r['row']}: cold {r['total_cold_s_median']:.4f} s, warm "
              f"{r['total_warm_s_median']:.4f} s (target {r['target_s']:.4f} s), "
              f"suffix optimal {r['all_suffix_optimal']}, fully proven {r['all_optimal']}")
    print("fast vs exact:", json.dumps(result["fast_vs_exact"]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
