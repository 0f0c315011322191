"""Benchmark ``table3``: Table III of Singh & Saha end to end, in the closed loop (Sec. IV-C).

For each of the five scenarios (:mod:`ltlreact.scenarios`, files in
examples/scalability/) and each re-planning policy (``wait``, the paper's,
and ``preempt``), seeded closed-loop runs (:func:`ltlreact.sim.simulate`,
``fast`` engine, in-process planning, one step of plan latency) of 600
steps (WS 20) or 900 steps (WS 40). Each run gets its own seeded schedule of
5 to 7 sensor events on distinct sensors (a battery running low, or an
intruder detected in a quadrant), in the first 60 % of the run; the
environment returns a sensor to normal once the robots have responded.

Per run: #Events (sensor changes applied), PT (total wall time of the
planning calls of the run) and RT per event: from the event to the
completion of the plan answering it, i.e. the first plan of every group the
sensor concerns requested at or after the event. ``RT_steps`` counts the
steps until the plan is in force (waiting for the current suffix loop with
``wait``, plus the plan latency); ``RT_s`` is the waiting time at the
paper's time scale (one step = one second: a cell move) plus the planning
time of that plan. With ``preempt`` the plan is requested at the event, so
``RT_s`` is the planning time and ``RT_steps`` the latency.

Caches (Spot translations, shortest-path tables, and the planner's move
structures and start-free tour tables of a map, which runs of one row share
because equal workspaces share one moves mapping) live for the whole
benchmark process, as they do for the manager during a long mission; the
first run of each row pays them cold, later runs reuse them.
The planner's compiled kernels are loaded once before the first run
(:func:`ltlreact.bench.load_kernels`, reported as ``kernel_load_s``),
outside every PT.
A row whose runs exceed the row's wall budget skips its remaining runs and
says so.

Run: ``.venv/bin/python benchmarks/table3.py --out benchmarks/results [--quick]``
or ``ltlreact bench table3 --out DIR``.
"""

from __future__ import annotations

import random
import sys
import time
from typing import Any

from ltlreact.bench import Case, Context, load_kernels, load_row, mean_sd
from ltlreact.scenarios import ROWS, row

NAME = "table3"
DESCRIPTION = ("Table III end to end: 10 seeded closed-loop runs per row and policy, #Events, "
               "PT and RT (steps and seconds) beside the paper's values")

#: Table III of the paper: #Events, PT (s) and RT (s) as (mean, sd).
PAPER: dict[str, dict[str, tuple[float, float]]] = {
    "ws20_4+1": {"events": (5, 1), "pt_s": (0.12, 0.01), "rt_s": (41.89, 17.62)},
    "ws20_8+2": {"events": (5, 1), "pt_s": (0.27, 0.02), "rt_s": (34.50, 11.60)},
    "ws40_4+1": {"events": (5, 2), "pt_s": (0.11, 0.04), "rt_s": (153.9, 45.00)},
    "ws40_8+2": {"events": (6, 2), "pt_s": (1.11, 0.06), "rt_s": (114.3, 25.59)},
    "ws40_12+4": {"events": (7, 1), "pt_s": (15.26, 4.35), "rt_s": (90.0, 50.79)},
}
POLICIES = ("wait", "preempt")
RUNS = 10
QUICK_RUNS = 1
#: Wall time of one step at the paper's time scale (a trial of 600 steps spans 600 s).
STEP_S = 1.0
#: Wall budget of one row (both policies, all seeds) in a full run.
ROW_BUDGET_S = {"ws20_4+1": 60.0, "ws20_8+2": 90.0, "ws40_4+1": 120.0, "ws40_8+2": 150.0,
                "ws40_12+4": 240.0}
#: Bound on one planning call inside the loop (a call past it fails and the group holds).
PLAN_TIME_LIMIT_S = 30.0

_ROW_SPENT: dict[str, float] = {}
def steps_of(name: str) -> int:
    """Return the run length of row ``name``: 600 steps for WS 20, 900 for WS 40.

    >>> steps_of("ws20_4+1"), steps_of("ws40_12+4")
    (600, 900)
    """
    return 600 if row(name).ws == 20 else 900


def schedule(spec: Any, steps: int, seed: int) -> list[dict[str, Any]]:
    """Return a seeded schedule of 5 to 7 events on distinct sensors in the first 60 % of a run.

    >>> ev = schedule(load_row("ws20_4+1"), 600, seed=3)
    >>> 5 <= len(ev) <= 7, all(1 <= e["step"] <= 360 for e in ev)
    (True, True)
    """
    rng = random.Random(f"table3:{spec.name}:{seed}")
    sensors = sorted(spec.environment)
    n = rng.randint(5, 7)
    chosen = rng.sample(sensors, min(n, len(sensors)))
    at = sorted(rng.sample(range(1, int(steps * 0.6) + 1), len(chosen)))
    return [{"step": t, "set": {s: not spec.environment[s].normal}}
            for t, s in zip(at, chosen, strict=True)]


def _sensors_of_groups(problem: Any) -> dict[str, set[str]]:
    from ltlreact.logic import spot_adapter

    out: dict[str, set[str]] = {}
    for g in problem.groups:
        for q in g.queries:
            for s in spot_adapter.atoms(q.psi):
                out.setdefault(s, set()).add(g.name)
    return out


def _status_changed(problem: Any, trace: list[dict[str, Any]] | None, t: int) -> set[str]:
    """Return the groups some of whose query conditions change value at step ``t``."""
    if trace is None or t < 1 or t >= len(trace):
        return {g.name for g in problem.groups}
    before, after = trace[t - 1]["sensors"], trace[t]["sensors"]
    return {g.name for g in problem.groups
            if any(q.condition(before) != q.condition(after) for q in g.queries)}


def response_times(problem: Any, events: list[dict[str, Any]], planning: list[dict[str, Any]],
                   trace: list[dict[str, Any]] | None = None) -> list[dict[str, Any]]:
    """Return, per applied sensor change, the steps and seconds until the plan answering it.

    A group answers the change when its query conditions change with it (read
    off ``trace``, when given); a change that alters no group's conditions is
    recorded with ``"changes_nothing": True`` and no RT.
    """
    groups_of = _sensors_of_groups(problem)
    plans = [p for p in planning if "requested" in p]
    out = []
    for ev in events:
        if ev.get("type") != "event":
            continue
        t = int(ev["step"])
        changed = _status_changed(problem, trace, t)
        for s in (ev.get("set") or {}):
            concerned = sorted(g for g in groups_of.get(s, ()) if g in changed)
            if not concerned:
                out.append({"step": t, "sensor": s, "groups": [], "answered": False,
                            "changes_nothing": True})
                continue
            per = []
            for g in concerned:
                ans = next((p for p in plans if p["group"] == g and p["requested"] >= t), None)
                if ans is None:
                    per.append({"group": g, "answered": False})
                    continue
                per.append({"group": g, "answered": True, "outcome": ans["outcome"],
                            "rt_steps": int(ans["step"]) - t,
                            "wait_steps": int(ans["requested"]) - t,
                            "planning_s": float(ans.get("planning_s", 0.0))})
            done = [x for x in per if x["answered"]]
            rec: dict[str, Any] = {"step": t, "sensor": s, "groups": per,
                                   "answered": bool(done) and len(done) == len(per)}
            if done:
                worst = max(done, key=lambda x: x["wait_steps"] * STEP_S + x["planning_s"])
                rec.update(rt_steps=max(x["rt_steps"] for x in done),
                           rt_s=round(worst["wait_steps"] * STEP_S + worst["planning_s"], 6),
                           planning_s=round(worst["planning_s"], 6))
            out.append(rec)
    return out


def cases(quick: bool) -> list[Case]:
    """Return one case per (row, policy, seed); quick: one seed of the first row."""
    rows = ROWS[:1] if quick else ROWS
    runs = QUICK_RUNS if quick else RUNS
    return [Case(f"{r.name}/{pol}/seed{seed}",
                 {"row": r.name, "policy": pol, "steps": 120 if quick else steps_of(r.name),
                  "budget_s": None if quick else ROW_BUDGET_S[r.name]}, seed=seed)
            for r in rows for seed in range(1, runs + 1) for pol in POLICIES]


def run_case(case: Case, ctx: Context) -> dict[str, Any]:
    """Run one closed-loop run and return its #Events, PT, RT and plan statistics."""
    from ltlreact.planner import Limits
    from ltlreact.problem import problem_from_spec
    from ltlreact.sim import LoopConfig, simulate

    p = case.params
    name = p["row"]
    spent = _ROW_SPENT.get(name, 0.0)
    if p["budget_s"] is not None and spent > p["budget_s"]:
        return {"row": name, "policy": p["policy"], "skipped": True,
                "reason": f"row budget of {p['budget_s']:g} s exhausted ({spent:.1f} s spent)"}
    seed = case.seed if case.seed is not None else 1
    kernel_load = load_kernels()
    spec = load_row(name)
    problem = problem_from_spec(spec)
    events = schedule(spec, steps_of(name), seed)
    if ctx.quick:  # the smoke run: the first events only, shifted into its short horizon
        events = [{"step": 5 + 10 * i, "set": e["set"]} for i, e in enumerate(events[:2])]
    t0 = time.perf_counter()
    limits = Limits(time_limit_s=PLAN_TIME_LIMIT_S, translate_timeout_s=PLAN_TIME_LIMIT_S)
    res = simulate(problem, events, LoopConfig(policy=p["policy"], seed=seed, steps=p["steps"],
                                               engine="fast", limits=limits))
    wall = time.perf_counter() - t0
    _ROW_SPENT[name] = spent + wall
    summ = res.summary()
    made = [x for x in res.planning if x.get("outcome") not in ("idle", "worker-lost")]
    planned = [x for x in made if x.get("outcome") == "planned"]
    rts = response_times(problem, res.events, res.planning, res.trace)
    applied = [e for e in res.events if e.get("type") == "event"]
    answered = [r for r in rts if "rt_s" in r]
    return {
        "row": name, "policy": p["policy"], "skipped": False, "steps": summ["steps"],
        "lasso": summ["lasso"], "events_scheduled": len(events),
        "events": sum(len(e.get("set") or {}) for e in applied),
        "pt_s": summ["planning_s"]["total"], "plans": len(made), "plans_failed":
            len(made) - len(planned), "plans_optimal": sum(1 for x in planned
                                                          if x.get("optimal")),
        "plan_s_max": summ["planning_s"]["max"],
        "rt_steps": mean_sd(r["rt_steps"] for r in answered)["mean"],
        "rt_s": mean_sd(r["rt_s"] for r in answered)["mean"],
        "answer_planning_s": mean_sd(r["planning_s"] for r in answered)["mean"],
        "unanswered": sum(1 for r in rts if "rt_s" not in r and not r.get("changes_nothing")),
        "changes_nothing": sum(1 for r in rts if r.get("changes_nothing")), "responses": rts,
        "responses_completed": sum(len(v) for v in res.response_times().values()),
        "wall_s": round(wall, 6), "kernel_load_s": round(kernel_load, 6),
    }


def _cell(xs: list[Any]) -> dict[str, Any]:
    return mean_sd(xs)


def summarize(records: list[dict[str, Any]], quick: bool) -> dict[str, Any]:
    """Return the Table III-like rows: per row and policy mean ± sd, the paper, the targets."""
    out = []
    for r in ROWS:
        recs = [x["result"] for x in records if x["result"]["row"] == r.name]
        if not recs:
            continue
        paper = PAPER[r.name]
        entry: dict[str, Any] = {
            "row": r.name, "ws": r.ws, "robots": r.robots, "sensors": r.sensors,
            "propositions": r.propositions, "steps": steps_of(r.name),
            "paper": {k: {"mean": v[0], "sd": v[1]} for k, v in paper.items()},
            "pt_target_s": round(paper["pt_s"][0] / 10, 6)}
        for pol in POLICIES:
            runs = [x for x in recs if x["policy"] == pol and not x.get("skipped")]
            skipped = sum(1 for x in recs if x["policy"] == pol and x.get("skipped"))
            if not runs:
                entry[pol] = {"runs": 0, "skipped": skipped}
                continue
            pt = _cell([x["pt_s"] for x in runs])
            per_event = [e for x in runs for e in x["responses"] if "rt_s" in e]
            plans = sum(x["plans"] for x in runs)
            planned = plans - sum(x["plans_failed"] for x in runs)
            optimal = sum(x["plans_optimal"] for x in runs)
            stats: dict[str, Any] = {
                "runs": len(runs), "skipped": skipped,
                "events": _cell([x["events"] for x in runs]), "pt_s": pt,
                "rt_steps": _cell([e["rt_steps"] for e in per_event]),
                "rt_s": _cell([e["rt_s"] for e in per_event]),
                "answer_planning_s": _cell([e["planning_s"] for e in per_event]),
                "plans": plans, "plans_failed": plans - planned, "plans_optimal": optimal,
                "all_plans_optimal": planned == optimal and plans == planned,
                "unanswered_events": sum(x["unanswered"] for x in runs),
                "events_changing_no_condition": sum(x.get("changes_nothing", 0) for x in runs),
                "pt_ratio_to_paper": round(pt["mean"] / paper["pt_s"][0], 4)
                if pt["mean"] is not None else None,
                "meets_pt_target": pt["mean"] is not None
                and pt["mean"] <= paper["pt_s"][0] / 10,
            }
            if pol == "preempt":
                within = [e for e in per_event
                          if e["rt_s"] <= 1.1 * e["planning_s"] + STEP_S + 1e-9]
                stats["rt_within_pt_plus_step"] = {"events": len(per_event),
                                                   "within": len(within)}
                stats["meets_rt_target"] = bool(per_event) and len(within) == len(per_event)
            entry[pol] = stats
        out.append(entry)
    return {"rows": out, "step_s": STEP_S, "runs_per_row_and_policy": QUICK_RUNS if quick
            else RUNS, "engine": "fast", "plan_time_limit_s": PLAN_TIME_LIMIT_S,
            "rt_definition": "event -> the answering plan of every concerned group is computed: "
                             "waiting steps x step_s + its planning time"}


def _pm(cell: dict[str, Any] | None, digits: int = 2) -> str:
    if not cell or cell.get("mean") is None:
        return "n/a"
    return f"{cell['mean']:.{digits}f} ± {cell['sd']:.{digits}f}"


def markdown_table(doc: dict[str, Any]) -> str:
    """Return the README table (ours vs the paper, ratio per row) of a ``table3.json`` document.

    >>> print(markdown_table({"summary": {"rows": []}}).splitlines()[0][:40])
    | WS | #R | #K | #AP | #Events (ours / pape
    """
    head = ("| WS | #R | #K | #AP | #Events (ours / paper) | PT s, paper | PT s, ours (wait) "
            "| PT ratio ours/paper | PT target 1/10 met | RT s, paper | RT s, ours wait "
            "| RT steps, ours wait | RT s, ours preempt | preempt RT <= 1.1 PT + 1 step "
            "| plans proven optimal (wait) |")
    lines = [head, "|" + "---|" * 15]
    for r in doc["summary"]["rows"]:
        w, p = r.get("wait", {}), r.get("preempt", {})
        paper = r["paper"]
        within = p.get("rt_within_pt_plus_step") or {}
        lines.append(
            f"| {r['ws']} | {r['robots']} | {r['sensors']} | {r['propositions']} "
            f"| {_pm(w.get('events'), 1)} / {paper['events']['mean']:g} ± "
            f"{paper['events']['sd']:g} "
            f"| {paper['pt_s']['mean']:g} ± {paper['pt_s']['sd']:g} | {_pm(w.get('pt_s'), 3)} "
            f"| {w.get('pt_ratio_to_paper', 'n/a')} "
            f"| {'yes' if w.get('meets_pt_target') else 'no'} "
            f"| {paper['rt_s']['mean']:g} ± {paper['rt_s']['sd']:g} | {_pm(w.get('rt_s'), 1)} "
            f"| {_pm(w.get('rt_steps'), 1)} | {_pm(p.get('rt_s'), 3)} "
            f"| {within.get('within', 0)}/{within.get('events', 0)} events "
            f"| {w.get('plans_optimal', 0)}/{w.get('plans', 0)} |")
    return "\n".join(lines)


if __name__ == "__main__":
    import json
    from pathlib import Path

    from ltlreact.cli.main import main

    if sys.argv[1:2] == ["--markdown"]:
        print(markdown_table(json.loads(Path(sys.argv[2]).read_text(encoding="utf-8"))))
        sys.exit(0)
    sys.exit(main(["bench", NAME, "--bench-dir", str(Path(__file__).resolve().parent),
                   *sys.argv[1:]]))
