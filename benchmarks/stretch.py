"""Benchmark ``stretch``: the scenario generator past the paper, closed loop, every re-plan timed.

Rows :data:`ltlreact.scenarios.STRETCH_ROWS` (``ws60_16+6``: 60x60, 16 UGVs,
6 UAVs; ``ws80_24+8``: 80x80, 24 UGVs, 8 UAVs, 16 UAV points, 160
obstacles; files in examples/scalability/stretch/), both policies, seeded
random events (``random:0.02`` over the first half of the run, the rate of
the issue that measured the faults), 900 steps, the ``fast`` engine with the
default planner workers of ``ltlreact simulate`` (2). Per run: every
planning call's time (max and p99 over the run), failed plans, plans proven
optimal, plans with a certified gap and the largest relative gap; then the
monitor (``monitors``, independent of ltlreact) on the run's trace, each
route alone and timed, the Spot route bounded by :data:`ROUTE_BOUND_S`
(in a child process: a route past its bound is reported as not finished,
and the verdict is the other route's, marked so).

Targets (issue 15): every re-plan within 1 s, no failed plan, every plan
optimal or with a certified gap of at most 5 %, both routes ``satisfied``
within 30 s per trace.

Run: ``.venv/bin/python benchmarks/stretch.py --out benchmarks/results [--quick]``
or ``ltlreact bench stretch --out DIR``.
"""

from __future__ import annotations

import multiprocessing as mp
import os
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from ltlreact.bench import Case, Context, load_kernels
from ltlreact.scenarios import STRETCH_ROWS

NAME = "stretch"
DESCRIPTION = ("Stretch rows past Table III (60x60 16+6, 80x80 24+8): closed loop with random "
               "events, max/p99 re-plan time, failed plans, optimal/gap counts, monitor routes")

POLICIES = ("wait", "preempt")
RUNS = 10
QUICK_RUNS = 1
STEPS = 900
QUICK_STEPS = 150
#: How far a run may grow past ``STEPS`` to close its lasso (the monitor's exact verdict).
MAX_STEPS = 6000
QUICK_MAX_STEPS = 1500
RATE = 0.02
#: The default planner workers of ``ltlreact simulate``.
WORKERS = 2
#: Bound on one planning call inside the loop.
PLAN_TIME_LIMIT_S = 30.0
#: Bound on one monitor route on one trace.
ROUTE_BOUND_S = 30.0
ROOT = Path(__file__).resolve().parent.parent


def spec_path(name: str) -> Path:
    """Return the spec file of stretch row ``name``."""
    return ROOT / "examples" / "scalability" / "stretch" / f"{name}.yaml"


def cases(quick: bool) -> list[Case]:
    """Return one case per (row, policy, seed); quick: one short run of the first row."""
    rows = STRETCH_ROWS[:1] if quick else STRETCH_ROWS
    runs = QUICK_RUNS if quick else RUNS
    return [Case(f"{r.name}/{pol}/seed{seed}",
                 {"row": r.name, "policy": pol, "steps": QUICK_STEPS if quick else STEPS,
                  "max_steps": QUICK_MAX_STEPS if quick else MAX_STEPS},
                 seed=seed)
            for seed in range(1, runs + 1) for r in rows for pol in POLICIES]


def _route_child(conn: Any, trace: str, spec: str, route: str) -> None:
    from monitors.check import check_files

    t0 = time.perf_counter()
    try:
        rep = check_files(trace, spec, route=route)
        conn.send({"finished": True, "verdict": rep.verdict,
                   "seconds": round(time.perf_counter() - t0, 6)})
    except Exception as exc:  # noqa: BLE001 - reported, not hidden
        conn.send({"finished": True, "verdict": None, "error": f"{type(exc).__name__}: {exc}",
                   "seconds": round(time.perf_counter() - t0, 6)})


def monitor_route(trace: str, spec: str, route: str, bound_s: float) -> dict[str, Any]:
    """Run one monitor route on ``trace`` in a child bounded by ``bound_s`` seconds."""
    ctx = mp.get_context("fork")
    parent, child = ctx.Pipe(duplex=False)
    proc = ctx.Process(target=_route_child, args=(child, trace, spec, route), daemon=True)
    t0 = time.perf_counter()
    proc.start()
    child.close()
    got: dict[str, Any] | None = None
    if parent.poll(bound_s):
        got = parent.recv()
    proc.join(0.5)
    if proc.is_alive():
        proc.kill()
        proc.join()
    if got is None:
        return {"finished": False, "verdict": None, "bound_s": bound_s,
                "seconds": round(time.perf_counter() - t0, 6),
                "note": f"did not finish within its bound of {bound_s:g} s"}
    got["bound_s"] = bound_s
    return got


def _p99(xs: list[float]) -> float | None:
    if not xs:
        return None
    s = sorted(xs)
    return s[min(len(s) - 1, max(0, int(-(-0.99 * len(s) // 1)) - 1))]


def run_case(case: Case, ctx: Context) -> dict[str, Any]:
    """Run one closed-loop run, then both monitor routes on its trace."""
    from ltlreact.planner import Limits
    from ltlreact.sim import LoopConfig, simulate
    from ltlreact.spec import load_spec

    p = case.params
    seed = case.seed if case.seed is not None else 1
    kernel_load = load_kernels()
    path = spec_path(p["row"])
    spec = load_spec(path)
    limits = Limits(time_limit_s=PLAN_TIME_LIMIT_S, translate_timeout_s=PLAN_TIME_LIMIT_S)
    cfg = LoopConfig(policy=p["policy"], seed=seed, steps=p["steps"], engine="fast",
                     limits=limits, workers=WORKERS, random_rate=RATE,
                     max_steps=max(p["steps"], p.get("max_steps", MAX_STEPS)))
    load_before = os.getloadavg()
    t0 = time.perf_counter()
    res = simulate(spec, "random", cfg)
    wall = time.perf_counter() - t0
    load_after = os.getloadavg()
    made = [x for x in res.planning if x.get("outcome") not in ("idle",)]
    planned = [x for x in made if x.get("outcome") == "planned"]
    timed = [x for x in made if not x.get("cached")]
    times = [float(x.get("planning_s", 0.0)) for x in timed]
    # a group's first plan (the initial one, cold in its worker) is not a re-plan
    firsts = {id(next(x for x in timed if x["group"] == g)) for g in {x["group"] for x in timed}}
    replans = [float(x.get("planning_s", 0.0)) for x in timed if id(x) not in firsts]
    gaps = [x for x in planned if not x.get("optimal")]
    rel = []
    for x in gaps:
        g, lb = x.get("gap"), x.get("lower_bound")
        if isinstance(g, (int, float)) and isinstance(lb, (int, float)) and lb > 0:
            rel.append(g / lb)
    out: dict[str, Any] = {
        "row": p["row"], "policy": p["policy"], "steps": len(res.trace),
        "lasso": res.summary()["lasso"], "events": sum(1 for e in res.events
                                                       if e.get("type") == "event"),
        "plans": len(made), "plans_failed": len(made) - len(planned),
        "failed_outcomes": sorted({str(x.get("outcome")) for x in made
                                   if x.get("outcome") != "planned"}),
        "plans_optimal": sum(1 for x in planned if x.get("optimal")),
        "plans_gap": len(gaps), "max_relative_gap": max(rel) if rel else None,
        "plan_s_max": max(times) if times else None, "plan_s_p99": _p99(times),
        "replan_s_max": max(replans, default=None), "replan_s_p99": _p99(replans),
        "initial_s_max": max((float(x.get("planning_s", 0.0)) for x in timed
                              if id(x) in firsts), default=None),
        "wall_s": round(wall, 6),
        # the machine is shared: the 1/5/15-minute load averages around the run
        "load_average": {"before": [round(x, 2) for x in load_before],
                         "after": [round(x, 2) for x in load_after]},
        "kernel_load_s": round(kernel_load, 6), "plan_times_s": [round(t, 6) for t in times],
        "replan_times_s": [round(t, 6) for t in replans],
        "slowest": sorted(({"step": x["step"], "group": x["group"],
                            "s": x.get("planning_s"), "conjuncts": x["phi_redc"].count("F")}
                           for x in timed), key=lambda y: -float(y["s"] or 0))[:5],
    }
    with tempfile.TemporaryDirectory(prefix="stretch-") as tmp:
        res.write(tmp)
        trace = str(Path(tmp) / "trace.jsonl")
        routes = {r: monitor_route(trace, str(path), r, ROUTE_BOUND_S) for r in ("own", "spot")}
    done = [r for r in ("spot", "own") if routes[r].get("verdict")]
    out["monitor"] = {"routes": routes,
                      "verdict": routes[done[0]]["verdict"] if done else None,
                      "verdict_from": done[0] if done else None,
                      "routes_agree": len({routes[r]["verdict"] for r in done}) <= 1}
    return out


def summarize(records: list[dict[str, Any]], quick: bool) -> dict[str, Any]:
    """Return per row and policy: re-plan max/p99, failed plans, optimal/gap counts, monitor."""
    rows = []
    for r in STRETCH_ROWS:
        for pol in POLICIES:
            runs = [x["result"] for x in records
                    if x["result"]["row"] == r.name and x["result"]["policy"] == pol]
            if not runs:
                continue
            times = [t for x in runs for t in x["plan_times_s"]]
            replans = [t for x in runs for t in x["replan_times_s"]]
            mon = [x["monitor"] for x in runs]

            def route(name: str, mon: list[dict[str, Any]] = mon) -> dict[str, Any]:
                rs = [m["routes"][name] for m in mon]
                secs = [x["seconds"] for x in rs if x.get("finished")]
                return {"finished": sum(1 for x in rs if x.get("finished")), "traces": len(rs),
                        "satisfied": sum(1 for x in rs if x.get("verdict") == "satisfied"),
                        "max_s": max(secs) if secs else None,
                        "seconds": [x["seconds"] for x in rs]}
            gaps = [x["max_relative_gap"] for x in runs if x["max_relative_gap"] is not None]
            loads = [v for x in runs for v in (x.get("load_average") or {}).get("after", [])[:1]]
            rows.append({
                "row": r.name, "policy": pol, "runs": len(runs),
                "load_1min_max": max(loads) if loads else None,
                "plans": sum(x["plans"] for x in runs),
                "plans_failed": sum(x["plans_failed"] for x in runs),
                "plans_optimal": sum(x["plans_optimal"] for x in runs),
                "plans_gap": sum(x["plans_gap"] for x in runs),
                "max_relative_gap": max(gaps) if gaps else None,
                "plan_s_max": max(times) if times else None, "plan_s_p99": _p99(times),
                "replan_s_max": max(replans) if replans else None,
                "replan_s_p99": _p99(replans), "replans": len(replans),
                "replans_within_1s": sum(1 for t in replans if t <= 1.0),
                "within_1s": sum(1 for t in times if t <= 1.0), "events": sum(
                    x["events"] for x in runs),
                "monitor_satisfied": sum(1 for m in mon if m["verdict"] == "satisfied"),
                "routes_agree": all(m["routes_agree"] for m in mon),
                "own": route("own"), "spot": route("spot")})
    return {"rows": rows, "workers": WORKERS, "rate": RATE, "steps": QUICK_STEPS if quick
            else STEPS, "route_bound_s": ROUTE_BOUND_S, "plan_time_limit_s": PLAN_TIME_LIMIT_S}


if __name__ == "__main__":
    from ltlreact.cli.main import main

    sys.exit(main(["bench", NAME, "--bench-dir", str(Path(__file__).resolve().parent),
                   *sys.argv[1:]]))
