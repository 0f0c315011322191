"""Benchmark: MT*'s phi2 with 4 robots on a 20x20 and a 40x40 map, warm (issue 15).

Instances (derived at run time from ../shared/benchmarks/mtstar/, never copied):

* ``ws40_r4``: ``ws40_r3.json`` plus a fourth robot ``r4``;
* ``ws20_r4``: ``ws15_r3.json`` grown to 20x20 the way MT*'s ``ws40`` grows
  ``ws30`` (same obstacles, starts and stations; the upload station in the
  far corner moves to the new far corner, ``(14,14)`` -> ``(19,19)``), plus ``r4``.

``r4`` is ``r3`` with its propositions renumbered like the others (``p25..p32``
-> ``p33..p40``: gather ``p33``, upload ``p34``) and its start at the fourth
corner of the other starts, ``(r1.start[0], r2.start[1])``: ``(0,13)`` on
ws20, ``(0,28)`` on ws40. The queries: phi2 for 4 robots (``plan_mtstar.phi2(4)``)
and the reduced spec ``FG(phi2)`` the manager would ask.

Per row: the cold call (new :class:`PlannerCache`), then ``--runs`` warm
calls with the same cache (median and all, wall and process CPU time), the
costs, method, automaton route, abstract states and edges, Spot's check of
the plan (:func:`ltlreact.planner.validate.validate`), and the load average
before the row (the machine is shared). ``--baseline DIR`` runs the same rows
in a child process on the ltlreact tree at ``DIR`` (e.g. a ``git worktree``
of the commit before the change) and records them beside ours, with a
comparison of the costs.

``--same-optimum`` adds the MT* instances (10 maps x phi2, phi5, Q0, each
also as ``FG(..)``): our suffix cost against the one recorded in
``benchmarks/results/plan_mtstar.json`` (exact-confirmed where it finished),
and ``FG(q)`` against ``q``.

Run: ``nice -n 10 .venv/bin/python benchmarks/plan_phi2.py [--baseline DIR] [--same-optimum]``.
Writes benchmarks/results/plan_phi2.json (atomically).
"""

from __future__ import annotations

import argparse
import copy
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

from ltlreact.errors import LtlreactError, PlannerLimit
from ltlreact.planner import Limits, PlannerCache, plan
from ltlreact.planner.validate import validate
from ltlreact.ts import RobotTS

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _machine import machine_info  # noqa: E402
from plan_mtstar import MAPS, PHI5, Q0, load_map, phi2, robots_from_data  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "benchmarks" / "results" / "plan_phi2.json"
MTSTAR_RESULTS = ROOT / "benchmarks" / "results" / "plan_mtstar.json"
DATA = Path(os.environ.get("LTLREACT_MTSTAR_DIR", ROOT.parent / "shared" / "benchmarks" / "mtstar"))

#: name -> (MT* file it extends, side of the grid)
INSTANCES = {"ws20_r4": ("ws15_r3", 20), "ws40_r4": ("ws40_r3", 40)}
TARGET_S = 0.5


def derive(base: str, size: int, data_dir: Path) -> dict[str, Any]:
    """Return the 4-robot workspace ``size x size`` grown from MT*'s ``base`` (module docstring)."""
    data = json.loads((data_dir / f"{base}.json").read_text(encoding="utf-8"))
    out = copy.deepcopy(data)
    old = data["size"][0]
    if data["size"] != [old, old] or size < old:
        raise LtlreactError(f"{base}: cannot grow a {data['size']} map to {size}x{size}")
    if size != old:
        corner, new = [old - 1, old - 1], [size - 1, size - 1]
        for r in out["robots"]:
            r["propositions"] = {k: [new if c == corner else c for c in cells]
                                 for k, cells in r["propositions"].items()}
        out["size"] = [size, size]
    r1, r2, r3 = out["robots"]
    r4 = copy.deepcopy(r3)
    r4["name"] = "r4"
    r4["start"] = [r1["start"][0], r2["start"][1]]
    r4["propositions"] = {(f"p{int(k[1:]) + 8}" if int(k[1:]) >= 25 else k): v
                          for k, v in r3["propositions"].items()}
    blocked = {tuple(c) for c in out["obstacles"]}
    taken = blocked | {tuple(r["start"]) for r in out["robots"]}
    if tuple(r4["start"]) in taken:
        raise LtlreactError(f"{base}: r4's start {r4['start']} is not a free cell")
    out["robots"].append(r4)
    return out


def _timed(robots: list[RobotTS], formula: str, cache: PlannerCache,
           limits: Limits) -> tuple[Any, float, float]:
    t0, c0 = time.perf_counter(), time.process_time()
    try:
        p = plan(robots, formula, cache=cache, limits=limits)
    except PlannerLimit as exc:
        return exc, time.perf_counter() - t0, time.process_time() - c0
    return p, time.perf_counter() - t0, time.process_time() - c0


def _row(name: str, robots: list[RobotTS], query: str, formula: str, runs: int,
         limits: Limits) -> dict[str, Any]:
    load = os.getloadavg()
    cache = PlannerCache()
    first, cold_s, cold_cpu = _timed(robots, formula, cache, limits)
    row: dict[str, Any] = {"map": name, "query": query, "formula": formula,
                           "load_before": list(load), "cold_s": cold_s, "cold_cpu_s": cold_cpu}
    if isinstance(first, PlannerLimit):
        row.update(finished=False, stopped_by=first.message,
                   time_limit_s=limits.time_limit_s)
        return row
    walls, cpus = [], []
    p = first
    for _ in range(runs):
        p, w, c = _timed(robots, formula, cache, limits)
        if isinstance(p, PlannerLimit):
            row.update(finished=False, stopped_by=p.message)
            return row
        walls.append(w)
        cpus.append(c)
    check = validate(p, robots, formula)
    row.update(
        finished=True, warm_s_median=statistics.median(walls), warm_s=walls,
        warm_cpu_s_median=statistics.median(cpus), warm_cpu_s=cpus,
        suffix_cost=p.cost_suffix, prefix_cost=p.cost_prefix, optimal=p.optimal,
        gap=p.gap, method=p.stats.get("method"), automaton=p.stats.get("automaton"),
        abstract_states=p.stats.get("abstract_states"),
        abstract_edges=p.stats.get("abstract_edges"),
        same_as_cold=(p.cost_suffix, p.cost_prefix) == (first.cost_suffix, first.cost_prefix),
        valid=check.ok, problems=list(check.problems),
        meets_target_wall=statistics.median(walls) <= TARGET_S,
        meets_target_cpu=statistics.median(cpus) <= TARGET_S)
    return row


def phi2_rows(runs: int, limits: Limits) -> list[dict[str, Any]]:
    """Return the 4-robot rows: each map x (phi2, FG(phi2))."""
    rows = []
    f = phi2(4)
    for name, (base, size) in INSTANCES.items():
        robots = robots_from_data(derive(base, size, DATA))
        for query, formula in (("phi2", f), ("FG(phi2)", f"FG({f})")):
            row = _row(name, robots, query, formula, runs, limits)
            rows.append(row)
            print(f"{name} {query}: warm {row.get('warm_s_median', float('nan')):.3f} s "
                  f"(cpu {row.get('warm_cpu_s_median', float('nan')):.3f}), cold "
                  f"{row['cold_s']:.2f} s, cost {row.get('suffix_cost')}/{row.get('prefix_cost')}"
                  f", {row.get('automaton')}, load {row['load_before'][0]:.1f}",
                  file=sys.stderr, flush=True)
    return rows


def same_optimum_rows(limits: Limits) -> list[dict[str, Any]]:
    """Return MT*'s instances: our suffix cost against plan_mtstar.json's, and FG(q) against q."""
    recorded: dict[tuple[str, str], Any] = {}
    if MTSTAR_RESULTS.is_file():
        for r in json.loads(MTSTAR_RESULTS.read_text(encoding="utf-8"))["rows"]:
            recorded[(r["map"], r["query"])] = r
    rows = []
    for name in MAPS:
        robots = load_map(DATA / f"{name}.json")
        for query, formula in (("phi2", phi2(len(robots))), ("phi5", PHI5), ("Q0", Q0)):
            got = {}
            for wrap in (False, True):
                text = f"FG({formula})" if wrap else formula
                p, _, _ = _timed(robots, text, PlannerCache(), limits)
                got[wrap] = None if isinstance(p, PlannerLimit) else {
                    "suffix_cost": p.cost_suffix, "prefix_cost": p.cost_prefix,
                    "automaton": p.stats.get("automaton"), "method": p.stats.get("method"),
                    "valid": validate(p, robots, text).ok}
            rec = recorded.get((name, query))
            ex = rec["exact"] if rec else {}
            row = {"map": name, "query": query, "ours": got[False], "ours_fg": got[True],
                   "recorded_suffix_cost": rec["ours"]["suffix_cost"] if rec else None,
                   "exact_suffix_cost": ex.get("suffix_cost") if ex.get("finished") else None}
            row["equals_recorded"] = (got[False] is not None and rec is not None
                                      and got[False]["suffix_cost"] == row["recorded_suffix_cost"])
            row["fg_equals_plain"] = (got[False] is not None and got[True] is not None
                                      and got[True]["suffix_cost"] == got[False]["suffix_cost"])
            rows.append(row)
            print(f"{name} {query}: {got[False] and got[False]['suffix_cost']} (recorded "
                  f"{row['recorded_suffix_cost']}, FG {got[True] and got[True]['suffix_cost']}"
                  f" via {got[True] and got[True]['automaton']})", file=sys.stderr, flush=True)
    return rows


def _baseline(tree: Path, runs: int) -> list[dict[str, Any]]:
    env = dict(os.environ, PYTHONPATH=str(tree))
    out = subprocess.run([sys.executable, str(Path(__file__).resolve()), "--rows-only",
                          "--runs", str(runs)], env=env, capture_output=True, text=True,
                         check=True, cwd=str(tree))
    rows: list[dict[str, Any]] = json.loads(out.stdout)
    return rows


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark and write its JSON results."""
    ap = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    ap.add_argument("--runs", type=int, default=5, help="warm calls per row")
    ap.add_argument("--time-limit", type=float, default=60.0)
    ap.add_argument("--baseline", type=Path, default=None,
                    help="an ltlreact tree to run the same rows on (before/after)")
    ap.add_argument("--same-optimum", action="store_true")
    ap.add_argument("--rows-only", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if not DATA.is_dir():
        print(f"MT* data folder {DATA} not found; set LTLREACT_MTSTAR_DIR", file=sys.stderr)
        return 2
    limits = Limits(time_limit_s=args.time_limit)
    try:
        return _run(args, limits)
    except (LtlreactError, OSError, subprocess.CalledProcessError) as exc:
        print(f"plan_phi2: {exc}", file=sys.stderr)
        return 2


def _run(args: argparse.Namespace, limits: Limits) -> int:
    if args.rows_only:
        print(json.dumps(phi2_rows(args.runs, limits)))
        return 0
    import ltlreact
    from ltlreact.fileio import write_atomic

    result: dict[str, Any] = {"benchmark": "plan_phi2", "machine": machine_info(),
                              "ltlreact_tree": str(Path(ltlreact.__file__).resolve().parent.parent),
                              "data": str(DATA), "runs": args.runs, "target_s": TARGET_S,
                              "instances": {k: {"from": b, "size": s}
                                            for k, (b, s) in INSTANCES.items()}}
    result["rows"] = phi2_rows(args.runs, limits)
    if args.baseline is not None:
        base = _baseline(args.baseline, args.runs)
        result["baseline"] = {"tree": str(args.baseline), "rows": base}
        result["baseline_comparison"] = [
            {"map": a["map"], "query": a["query"],
             "ours": [a.get("suffix_cost"), a.get("prefix_cost")],
             "baseline": [b.get("suffix_cost"), b.get("prefix_cost")] if b.get("finished")
             else f"not finished: {b.get('stopped_by')}",
             "same_suffix": (b.get("finished", False)
                             and a.get("suffix_cost") == b.get("suffix_cost")),
             "warm_s": [a.get("warm_s_median"), b.get("warm_s_median")],
             "warm_cpu_s": [a.get("warm_cpu_s_median"), b.get("warm_cpu_s_median")]}
            for a, b in zip(result["rows"], base, strict=True)]
    if args.same_optimum:
        result["same_optimum"] = same_optimum_rows(limits)
    result["load_after"] = list(os.getloadavg())
    write_atomic(OUT, json.dumps(result, indent=2) + "\n")
    print(json.dumps({k: v for k, v in result.items() if k in ("baseline_comparison",)},
                     indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
