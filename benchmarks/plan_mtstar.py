"""Benchmark: the fast engine on MT*'s workspaces against MT*'s own times and costs.

Instances: the ten data-gathering maps of ../shared/benchmarks/mtstar/ (read
at run time, never copied; format in its README) with the queries phi2,
phi5 and Q0. Semantics (README): 4-neighbour moves cost 1, stays cost 0;
each robot's ``propositions`` map gives the cells where *that* robot makes a
proposition true; the joint label is the union. Per instance:

* our time: median of 3 runs of ``fast.solve`` on the ready automaton (as
  MT* was timed with a ready never claim: no translation counted), and the
  first (cold) run; our suffix and prefix cost and the method used; every
  plan is checked with :func:`ltlreact.planner.validate.validate` (legal
  lasso, stated costs, Spot's verdict on the word);
* MT*'s time and cost (the README's table, transcribed below);
* exact's suffix cost where it finishes within the budget
  (``Limits.max_states`` and a time limit), else the bound it hit;
* the speed-up MT* time / our time and the targets: suffix cost <= MT*'s
  (a lower cost confirmed by exact where it finishes), >= 10x faster where
  MT* takes over 0.5 s, <= 50 ms where MT* takes 0.1 s or less (the README
  rounds; the task counts ws30_r2's 0.10 s among these).

Run: ``.venv/bin/python benchmarks/plan_mtstar.py [--quick] [--data DIR]``.
Writes benchmarks/results/plan_mtstar.json.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time
from pathlib import Path
from typing import Any

from ltlreact.errors import LtlreactError, PlannerLimit
from ltlreact.planner import Limits, exact, fast
from ltlreact.planner.cache import PlannerCache
from ltlreact.planner.methods.product import needed_robots
from ltlreact.planner.validate import validate
from ltlreact.ts import RobotTS

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _machine import machine_info  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "benchmarks" / "results" / "plan_mtstar.json"
DATA = Path(os.environ.get("LTLREACT_MTSTAR_DIR", ROOT.parent / "shared" / "benchmarks" / "mtstar"))

MAPS = ("ws9_r2", "ws15_r2", "ws30_r2", "ws40_r2", "ws50_r2",
        "ws9_r3", "ws15_r3", "ws30_r3", "ws40_r3", "ws50_r3")

#: MT*'s measurements, transcribed from ../shared/benchmarks/mtstar/README.md, section
#: "MT* measured on this machine kind": map -> (phi2 time s, phi2 cost, phi5 time s,
#: phi5 cost, Q0 cost). The README gives no Q0 time.
MTSTAR: dict[str, tuple[float, int, float, int, int]] = {
    "ws9_r2": (0.01, 24, 0.01, 26, 2),
    "ws15_r2": (0.03, 40, 0.01, 34, 2),
    "ws30_r2": (0.10, 72, 0.01, 58, 2),
    "ws40_r2": (0.13, 76, 0.01, 58, 2),
    "ws50_r2": (0.15, 76, 0.01, 58, 2),
    "ws9_r3": (0.58, 36, 0.02, 14, 0),
    "ws15_r3": (1.56, 60, 0.03, 18, 0),
    "ws30_r3": (5.31, 108, 0.05, 30, 0),
    "ws40_r3": (6.84, 114, 0.05, 30, 0),
    "ws50_r3": (8.42, 114, 0.06, 30, 0),
}


def phi2(robots: int) -> str:
    """Return the README's phi2 for 2 or 3 robots (4: r4's gather p33 and upload p34).

    Robot ``i`` (from 1) gathers with ``p(8i+1)`` and uploads with ``p(8i+2)``,
    the README's numbering continued for a fourth robot.
    """
    gather = tuple(f"p{8 * i + 1}" for i in range(1, robots + 1))
    upload = tuple(f"p{8 * i + 2}" for i in range(1, robots + 1))
    parts = ["G F p2"] + [f"G({g} -> X(!{g} U {u}))" for g, u in zip(gather, upload, strict=True)]
    parts.append(f"G(p2 -> ({' & '.join(gather)}))")
    return " & ".join(parts)


PHI5 = "G(F p3 & F p4 & F p5 & F p6)"
Q0 = "G F p1 & G F p2"


def load_map(path: Path) -> list[RobotTS]:
    """Return the robots of one MT* workspace file (README semantics)."""
    return robots_from_data(json.loads(path.read_text(encoding="utf-8")))


def robots_from_data(data: dict[str, Any]) -> list[RobotTS]:
    """Return the robots of one MT* workspace, given as the file's JSON object."""
    w, h = data["size"]
    blocked = {tuple(c) for c in data["obstacles"]}
    free = {(a, b) for a in range(w) for b in range(h)} - blocked
    moves = {c: [((c[0] + dx, c[1] + dy), 1) for dx, dy in ((1, 0), (-1, 0), (0, 1), (0, -1))
                 if (c[0] + dx, c[1] + dy) in free] for c in sorted(free)}
    robots = []
    for r in data["robots"]:
        labels: dict[tuple[int, int], set[str]] = {}
        for prop, cells in r["propositions"].items():
            for c in cells:
                labels.setdefault(tuple(c), set()).add(prop)
        robots.append(RobotTS.build(r["name"], moves, start=tuple(r["start"]), stay_cost=0,
                                    labels=labels, propositions=set(r["propositions"])))
    return robots


def _ours(robots: list[RobotTS], formula: str, cache: PlannerCache, runs: int) -> dict[str, Any]:
    buchi = cache.translate(formula)
    group = list(needed_robots(robots, buchi.aps))
    times = []
    p = None
    for _ in range(runs):
        t0 = time.perf_counter()
        p = fast.solve(group, buchi, cache=cache)
        times.append(time.perf_counter() - t0)
    if p is None:
        raise LtlreactError("internal: no run")
    check = validate(p, group, formula)
    return {"time_s_median": statistics.median(times), "time_s_first": times[0],
            "times_s": times, "suffix_cost": p.cost_suffix, "prefix_cost": p.cost_prefix,
            "method": p.stats.get("method"), "optimal": p.optimal, "gap": p.gap,
            "abstract_states": p.stats.get("abstract_states"),
            "valid": check.ok, "problems": list(check.problems)}


def _exact(robots: list[RobotTS], formula: str, cache: PlannerCache,
           limits: Limits) -> dict[str, Any]:
    buchi = cache.translate(formula)
    group = list(needed_robots(robots, buchi.aps))
    t0 = time.perf_counter()
    try:
        p = exact.solve(group, buchi, limits=limits)
    except PlannerLimit as exc:
        return {"finished": False, "bound": {"max_states": limits.max_states,
                                             "time_limit_s": limits.time_limit_s},
                "stopped_by": exc.message, "time_s": time.perf_counter() - t0}
    return {"finished": True, "suffix_cost": p.cost_suffix, "prefix_cost": p.cost_prefix,
            "product_states": p.stats.get("product_states"), "time_s": time.perf_counter() - t0}


def run(maps: tuple[str, ...], runs: int, limits: Limits | None) -> list[dict[str, Any]]:
    """Return one result record per (map, query)."""
    rows = []
    for name in maps:
        robots = load_map(DATA / f"{name}.json")
        t2, c2, t5, c5, cq = MTSTAR[name]
        for query, formula, mt_time, mt_cost in (("phi2", phi2(len(robots)), t2, c2),
                                                 ("phi5", PHI5, t5, c5), ("Q0", Q0, None, cq)):
            cache = PlannerCache()
            ours = _ours(robots, formula, cache, runs)
            ref = _exact(robots, formula, cache, limits) if limits else {"finished": False,
                                                                          "skipped": True}
            t = ours["time_s_median"]
            lower = ours["suffix_cost"] < mt_cost
            row: dict[str, Any] = {
                "map": name, "robots": len(robots), "query": query, "formula": formula,
                "ours": ours, "mtstar": {"time_s": mt_time, "suffix_cost": mt_cost},
                "exact": ref,
                "speedup": (mt_time / t) if mt_time else None,
                "cost_le_mtstar": ours["suffix_cost"] <= mt_cost,
                "lower_than_mtstar": lower,
                "lower_confirmed_by_exact": (ref.get("suffix_cost") == ours["suffix_cost"]
                                             if lower and ref.get("finished") else None),
                # costs are >= 0, so a valid plan of cost 0 is optimal without exact
                "lower_proven": lower and ours["valid"] and (
                    ours["suffix_cost"] == 0 or ref.get("suffix_cost") == ours["suffix_cost"]),
                "equals_exact": (ref["suffix_cost"] == ours["suffix_cost"]
                                 if ref.get("finished") else None),
            }
            if mt_time is not None and mt_time > 0.5:
                row["target"] = "10x faster than MT*"
                row["meets_time_target"] = t * 10 <= mt_time
            elif mt_time is not None and mt_time <= 0.1:  # the brief counts ws30_r2 (0.10 s)
                row["target"] = "within 50 ms"
                row["meets_time_target"] = t <= 0.05
            else:
                row["target"] = None
                row["meets_time_target"] = None
            rows.append(row)
            print(f"{name} {query}: ours {t * 1000:.1f} ms cost {ours['suffix_cost']} "
                  f"({ours['method']}, valid {ours['valid']}); MT* "
                  f"{'-' if mt_time is None else f'{mt_time:.2f} s'} cost {mt_cost}; exact "
                  f"{ref.get('suffix_cost', 'n/a')}; target met: {row['meets_time_target']}",
                  flush=True)
    return rows


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark and write its JSON results."""
    ap = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    ap.add_argument("--quick", action="store_true",
                    help="two maps, one run each, exact with a small budget")
    ap.add_argument("--data", type=Path, default=None, help="the MT* folder")
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--exact-states", type=int, default=400_000)
    ap.add_argument("--exact-time", type=float, default=30.0)
    ap.add_argument("--no-exact", action="store_true")
    args = ap.parse_args(argv)
    global DATA
    if args.data is not None:
        DATA = args.data
    if not DATA.is_dir():
        print(f"MT* data folder {DATA} not found; pass --data DIR", file=sys.stderr)
        return 2
    maps = ("ws9_r2", "ws9_r3") if args.quick else MAPS
    runs = 1 if args.quick else args.runs
    limits = None if args.no_exact else (
        Limits(max_states=50_000, time_limit_s=5.0) if args.quick
        else Limits(max_states=args.exact_states, time_limit_s=args.exact_time))
    rows = run(maps, runs, limits)
    timed = [r for r in rows if r["meets_time_target"] is not None]
    summary = {
        "instances": len(rows),
        "cost_le_mtstar_everywhere": all(r["cost_le_mtstar"] for r in rows),
        "lower_than_mtstar": [f"{r['map']} {r['query']}" for r in rows if r["lower_than_mtstar"]],
        "lower_unconfirmed_by_exact": [f"{r['map']} {r['query']}" for r in rows
                                       if r["lower_than_mtstar"]
                                       and not r["lower_confirmed_by_exact"]],
        "lower_unproven": [f"{r['map']} {r['query']}" for r in rows
                           if r["lower_than_mtstar"] and not r["lower_proven"]],
        "exact_disagrees": [f"{r['map']} {r['query']}" for r in rows
                            if r["equals_exact"] is False],
        "time_targets_met": sum(bool(r["meets_time_target"]) for r in timed),
        "time_targets": len(timed),
        "time_targets_missed": [f"{r['map']} {r['query']}" for r in timed
                                if not r["meets_time_target"]],
        "all_valid": all(r["ours"]["valid"] for r in rows),
    }
    result = {"benchmark": "plan_mtstar", "machine": machine_info(), "quick": args.quick,
              "data": str(DATA), "runs": runs,
              "exact_budget": None if limits is None else {"max_states": limits.max_states,
                                                           "time_limit_s": limits.time_limit_s},
              "summary": summary, "rows": rows}
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text(json.dumps(result, indent=2) + "\n", encoding="utf-8")
    print(json.dumps(summary, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
