"""Benchmark ``grouping``: grouped against monolithic specs (Singh & Saha, Sec. III-A1, IV-C).

The paper reports that without grouping, generating the Büchi automaton of
the whole specification took 19 minutes. For each Table III scenario this
benchmark measures, with a time limit that is reported when hit:

- ``translate``: Spot's translation (``spot_adapter.translate(...,
  timeout=...)``, a time- and memory-limited child process) of the whole
  specification ``Phi`` (the conjunction of every query
  ``G(psi -> F(phi W !psi))``) given as one formula, against the
  translations of each group's ``Phi_p`` (the conjunction of its queries):
  time and automaton size;
- ``plan``: planning for the initial sensor values, monolithically (one
  group holding all queries and all robots, ``Phi_redc`` of all active
  queries as one formula) against grouped (each group's ``Phi_redc`` with
  its own robots), with the ``fast`` engine and a fresh planner cache, each
  run in a child process under the time and memory limit.

Run: ``.venv/bin/python benchmarks/grouping.py --out benchmarks/results [--quick]``
or ``ltlreact bench grouping --out DIR``.
"""

from __future__ import annotations

import sys
import time
from typing import Any

from ltlreact.bench import Case, Context, load_kernels, load_row, run_limited
from ltlreact.scenarios import ROWS

NAME = "grouping"
DESCRIPTION = ("grouped vs monolithic: Spot translation time and automaton size of the whole "
               "spec, planning time for the initial sensor values, under a time limit")

FULL = {"translate_timeout_s": 20.0, "group_timeout_s": 4.0, "plan_timeout_s": 20.0,
        "memory_mb": 2048}
QUICK = {"translate_timeout_s": 2.0, "group_timeout_s": 1.0, "plan_timeout_s": 5.0,
         "memory_mb": 1024}


def query_formula(psi: str, phi: str) -> str:
    """Return the query ``G(psi -> F(phi W !psi))`` as one formula.

    >>> query_formula("b", "F p")
    'G((b) -> F((F p) W !(b)))'
    """
    return f"G(({psi}) -> F(({phi}) W !({psi})))"


def _translate(formula: str, timeout: float, memory_mb: int) -> dict[str, Any]:
    """Translate in a limited child: the adapter translates small formulas in-process, unbounded."""
    got = run_limited(_translate_here, formula, timeout, memory_mb, timeout_s=timeout + 2.0,
                      memory_mb=memory_mb + 256)
    if got.ok:
        out: dict[str, Any] = got.value
        return out
    return {"status": "limit" if got.status in ("timeout", "memory") else "error",
            "limit": got.status, "seconds": round(got.seconds, 6), "limit_s": timeout,
            "message": (got.error or "")[-300:]}


def _translate_here(formula: str, timeout: float, memory_mb: int) -> dict[str, Any]:
    from ltlreact.errors import TranslationLimit
    from ltlreact.logic import spot_adapter

    t0 = time.perf_counter()
    try:
        b = spot_adapter.translate(formula, timeout=timeout, memory_mb=memory_mb,
                                   max_states=10_000_000)
    except TranslationLimit as exc:
        return {"status": "limit", "seconds": round(time.perf_counter() - t0, 6),
                "limit_s": timeout, "message": exc.message[-200:]}
    except RuntimeError as exc:  # Spot gave up (e.g. more than 32 acceptance sets)
        text = str(exc)
        status = "spot-acceptance-sets" if "acceptance sets" in text else "spot-error"
        return {"status": status, "seconds": round(time.perf_counter() - t0, 6),
                "limit_s": timeout, "message": text[-300:]}
    return {"status": "ok", "seconds": round(time.perf_counter() - t0, 6),
            "states": b.num_states, "edges": b.num_edges, "aps": len(b.aps)}


def _plan_groups(row: str, jobs: list[tuple[list[str], str]], timeout: float
                 ) -> list[dict[str, Any]]:
    from ltlreact.planner import Limits, PlannerCache, plan
    from ltlreact.workspace import transition_systems

    ts = transition_systems(load_row(row))
    load_kernels()  # one-time per process, outside the clock
    cache = PlannerCache()
    out = []
    for robots, formula in jobs:
        t0 = time.perf_counter()
        p = plan([ts[r] for r in robots], formula, engine="fast", cache=cache,
                 limits=Limits(time_limit_s=timeout, translate_timeout_s=timeout,
                               max_states=20_000_000))
        out.append({"robots": len(robots), "seconds": round(time.perf_counter() - t0, 6),
                    "translate_s": round(float(p.stats.get("translate_s", 0.0)), 6),
                    "cost_suffix": p.cost_suffix, "cost_prefix": p.cost_prefix,
                    "optimal": p.optimal, "method": p.stats.get("method")})
    return out


def cases(quick: bool) -> list[Case]:
    """Return one case per (row, part), part ``translate`` or ``plan``."""
    rows = ROWS[:1] if quick else ROWS
    limits = QUICK if quick else FULL
    return [Case(f"{r.name}/{part}", {"row": r.name, "part": part, **limits})
            for r in rows for part in ("translate", "plan")]


def _specs(row: str) -> tuple[Any, list[Any], Any]:
    from ltlreact.grouping import Group, create_groups

    spec = load_row(row)
    groups = list(create_groups(spec))
    mono = Group(index=0, queries=tuple(q.name for q in spec.queries),
                 robots=tuple(spec.robots))
    return spec, groups, mono


def run_case(case: Case, ctx: Context) -> dict[str, Any]:
    """Measure one part of one row, monolithic and grouped."""
    p = case.params
    spec, groups, mono = _specs(p["row"])
    if p["part"] == "translate":
        def whole(names: tuple[str, ...]) -> str:
            return " & ".join(query_formula(spec.query(n).psi, spec.query(n).phi)
                              for n in names)

        monolithic = _translate(whole(mono.queries), p["translate_timeout_s"], p["memory_mb"])
        grouped = [{"queries": list(g.queries), **_translate(whole(g.queries),
                                                             p["group_timeout_s"],
                                                             p["memory_mb"])}
                   for g in groups]
        done = [g for g in grouped if g["status"] == "ok"]
        return {"row": p["row"], "part": "translate", "queries": len(mono.queries),
                "monolithic": monolithic, "grouped": grouped,
                "grouped_all_ok": len(done) == len(grouped),
                "grouped_total_s": round(sum(g["seconds"] for g in grouped), 6),
                "grouped_states_total": sum(g["states"] for g in done),
                "monolithic_limit_hit": monolithic["status"] != "ok"}
    from ltlreact.problem import GroupDef, problem_from_spec, query_status, reduced_spec

    pb = problem_from_spec(spec)
    whole = GroupDef(name="monolithic", queries=pb.queries, robots=tuple(spec.robots))
    values = dict(pb.sensors)
    jobs = [(list(g.robots), reduced_spec(g.queries, query_status(g, values)))
            for g in pb.groups]
    mono_job = [(list(whole.robots), reduced_spec(whole.queries, query_status(whole, values)))]
    limit = p["plan_timeout_s"]
    got_g = run_limited(_plan_groups, p["row"], jobs, limit, timeout_s=limit * len(jobs) + 5,
                        memory_mb=p["memory_mb"])
    got_m = run_limited(_plan_groups, p["row"], mono_job, limit, timeout_s=limit + 5,
                        memory_mb=p["memory_mb"])

    def part(got: Any, n: int) -> dict[str, Any]:
        if not got.ok:
            return {"status": got.status if "PlannerLimit" not in (got.error or "")
                    and "TranslationLimit" not in (got.error or "") else "limit",
                    "seconds": round(got.seconds, 6), "limit_s": limit * n,
                    "message": (got.error or "")[-300:]}
        plans = got.value
        return {"status": "ok", "seconds": round(sum(x["seconds"] for x in plans), 6),
                "translate_s": round(sum(x["translate_s"] for x in plans), 6),
                "cost_suffix": sum(x["cost_suffix"] for x in plans),
                "optimal": all(x["optimal"] for x in plans), "plans": plans}

    grouped = part(got_g, len(jobs))
    monolithic = part(got_m, 1)
    return {"row": p["row"], "part": "plan", "groups": len(groups),
            "formulas": {"grouped": [f for _, f in jobs], "monolithic": mono_job[0][1]},
            "grouped": grouped, "monolithic": monolithic,
            "monolithic_limit_hit": monolithic["status"] != "ok"}


def summarize(records: list[dict[str, Any]], quick: bool) -> dict[str, Any]:
    """Return per row: monolithic vs grouped translation and planning, limits hit."""
    rows: dict[str, dict[str, Any]] = {}
    for r in records:
        res = r["result"]
        row = rows.setdefault(res["row"], {"row": res["row"]})
        m, g = res["monolithic"], res["grouped"]
        if res["part"] == "translate":
            row["translate"] = {
                "monolithic_s": m["seconds"], "monolithic_status": m["status"],
                "monolithic_states": m.get("states"),
                "grouped_s": res["grouped_total_s"], "grouped_all_ok": res["grouped_all_ok"],
                "grouped_states": res["grouped_states_total"],
                "grouped_limits_hit": sum(1 for x in g if x["status"] != "ok"),
                "limit_s": m.get("limit_s")}
        else:
            row["plan"] = {"monolithic_s": m["seconds"], "monolithic_status": m["status"],
                           "grouped_s": g["seconds"], "grouped_status": g["status"],
                           "grouped_cost_suffix": g.get("cost_suffix"),
                           "monolithic_cost_suffix": m.get("cost_suffix"),
                           "grouped_optimal": g.get("optimal"),
                           "speedup": round(m["seconds"] / g["seconds"], 2)
                           if m["status"] == "ok" and g["status"] == "ok" and g["seconds"] > 0
                           else None}
    return {"rows": list(rows.values()), "limits": QUICK if quick else FULL,
            "paper": "monolithic Büchi automaton generation took 19 min (Sec. IV-C)"}


if __name__ == "__main__":
    from pathlib import Path

    from ltlreact.cli.main import main

    sys.exit(main(["bench", NAME, "--bench-dir", str(Path(__file__).resolve().parent),
                   *sys.argv[1:]]))
