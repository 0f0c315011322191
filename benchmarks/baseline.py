"""Benchmark ``baseline``: planner ``fast`` vs ``exact`` vs the textbook naive product.

The naive baseline is the construction of Singh & Saha, Sec. III-A3, done
the way a user would with networkx: build the whole joint transition system
of the robots as a graph, build the whole (reachable) product with the
Büchi automaton of the formula as a second graph, then run Dijkstra from
every state entered by an accepting transition to find the cheapest
accepting cycle and the cheapest way to reach it. The instance family: an
``n x n`` grid, ``k`` UGVs (4-neighbour moves cost 1, stays cost 0) at
seeded starts, 4 seeded patrol points ``a1..a4`` every robot can visit, and
``FG(F a1 & F a2 & F a3 & F a4)``.

Per engine and robot count the grid grows until one instance runs out of
the time budget or the memory budget (each instance runs in a child
process, :func:`ltlreact.bench.run_limited`: wall clock and ``RLIMIT_AS``),
and the case records where it stopped and why. An instance's ``seconds`` is
the planning call alone: the child imports the planner and (for ``fast``)
loads its compiled kernels first, reported as ``kernel_load_s``. Where several engines
finish the same instance, ``exact`` and ``naive`` (the same product) must
find the same optimal suffix cost; ``fast`` must never be dearer, and may be
cheaper when the cheapest patrol cycle visits the points in an order the
degeneralised automaton only accepts over several turns of the cycle.

Run: ``.venv/bin/python benchmarks/baseline.py --out benchmarks/results [--quick]``
or ``ltlreact bench baseline --out DIR``.
"""

from __future__ import annotations

import random
import sys
import time
from typing import Any

from ltlreact.bench import Case, Context, load_kernels, mean_sd, run_limited
from ltlreact.ts import RobotTS

NAME = "baseline"
DESCRIPTION = ("planner fast vs exact vs a naive networkx product on growing grids and robot "
               "counts, each until its time or memory budget runs out")

SEED = 11
FORMULA = "FG(F a1 & F a2 & F a3 & F a4)"
ENGINES = ("fast", "exact", "naive")
SIZES = (4, 6, 8, 12, 16, 24, 32, 48, 64, 96, 128, 192, 256)
ROBOTS = (1, 2, 3)
FULL = {"time_s": 8.0, "memory_mb": 1536}
QUICK = {"time_s": 2.0, "memory_mb": 512}


def grid_patrol(n: int, k: int, seed: int = SEED) -> tuple[list[RobotTS], str]:
    """Return ``k`` UGVs on an ``n x n`` grid with 4 seeded patrol points, and the formula.

    >>> robots, f = grid_patrol(4, 2)
    >>> [len(r.nodes) for r in robots], f
    ([16, 16], 'FG(F a1 & F a2 & F a3 & F a4)')
    """
    rng = random.Random(f"baseline:{n}:{k}:{seed}")
    cells = [(x, y) for x in range(n) for y in range(n)]
    moves = {c: [((c[0] + dx, c[1] + dy), 1) for dx, dy in ((1, 0), (-1, 0), (0, 1), (0, -1))
                 if 0 <= c[0] + dx < n and 0 <= c[1] + dy < n] for c in cells}
    pts = rng.sample(cells, 4 + k)
    labels = {pts[i]: {f"a{i + 1}"} for i in range(4)}
    robots = [RobotTS.build(f"r{i + 1}", moves, start=pts[4 + i], stay_cost=0, labels=labels)
              for i in range(k)]
    return robots, FORMULA


def naive_plan(robots: list[RobotTS], formula: str) -> dict[str, Any]:
    """Return the optimal suffix cost (and a textbook prefix cost) by the naive construction.

    >>> robots, f = grid_patrol(4, 1)
    >>> naive_plan(robots, f)["cost_suffix"] > 0
    True
    """
    import itertools

    import networkx as nx

    from ltlreact.logic import spot_adapter
    from ltlreact.logic.buchi import guard_holds

    t0 = time.perf_counter()
    buchi = spot_adapter.translate(formula, timeout=None)
    # 1. the whole joint transition system
    joint = nx.DiGraph()
    per_robot = [list(r.nodes) for r in robots]
    for s in itertools.product(*per_robot):
        labels = (r.label(n) for r, n in zip(robots, s, strict=True))
        joint.add_node(s, label=frozenset().union(*labels))
    for s in list(joint.nodes):
        for combo in itertools.product(*(r.successors(n) for r, n in zip(robots, s, strict=True))):
            joint.add_edge(s, tuple(c[0] for c in combo), weight=sum(c[1] for c in combo))
    t_joint = time.perf_counter() - t0
    # 2. the whole reachable product with the Büchi automaton
    start = tuple(r.start for r in robots)

    def steps(q: int, letter: frozenset[str]) -> list[tuple[int, bool]]:
        return [(e.dst, e.accepting) for e in buchi.edges[q] if guard_holds(e.guard, letter)]

    prod = nx.DiGraph()
    init = [(start, q) for q, _ in steps(buchi.init, joint.nodes[start]["label"])]
    todo = list(init)
    prod.add_nodes_from(init)
    accepting: list[tuple[Any, Any, int]] = []
    while todo:
        u = todo.pop()
        s, q = u
        for s2, data in joint[s].items():
            for q2, acc in steps(q, joint.nodes[s2]["label"]):
                v = (s2, q2)
                if v not in prod:
                    prod.add_node(v)
                    todo.append(v)
                prod.add_edge(u, v, weight=data["weight"])
                if acc:
                    accepting.append((u, v, data["weight"]))
    t_product = time.perf_counter() - t0 - t_joint
    # 3. Dijkstra: from the initial states, and from every state an accepting edge enters
    dist_init = nx.multi_source_dijkstra_path_length(prod, init)
    best: tuple[float, float] | None = None
    by_target: dict[Any, list[tuple[Any, int]]] = {}
    for u, v, w in accepting:
        if u in dist_init:
            by_target.setdefault(v, []).append((u, w))
    runs = 0
    for v, sources in by_target.items():
        dist, paths = nx.single_source_dijkstra(prod, v)
        runs += 1
        for u, w in sources:
            if u not in dist:
                continue
            cyc = w + dist[u]
            pre = min(dist_init.get(c, float("inf")) for c in paths[u])
            key = (cyc, pre)
            if best is None or key < best:
                best = key
    if best is None:
        raise RuntimeError("no accepting lasso")
    return {"cost_suffix": int(best[0]), "cost_prefix_textbook": int(best[1]),
            "joint_states": joint.number_of_nodes(), "joint_edges": joint.number_of_edges(),
            "product_states": prod.number_of_nodes(), "product_edges": prod.number_of_edges(),
            "buchi_states": buchi.num_states, "dijkstra_runs": runs + 1,
            "joint_s": round(t_joint, 6), "product_s": round(t_product, 6)}


def _solve(engine: str, n: int, k: int, seed: int, time_s: float) -> dict[str, Any]:
    robots, formula = grid_patrol(n, k, seed)
    load = load_kernels() if engine == "fast" else 0.0
    from ltlreact.planner import Limits, PlannerCache, plan  # imported before the clock starts

    t0 = time.perf_counter()
    if engine == "naive":
        out = naive_plan(robots, formula)
    else:
        p = plan(robots, formula, engine=engine, cache=PlannerCache(),
                 limits=Limits(max_states=50_000_000, time_limit_s=time_s,
                               translate_timeout_s=time_s))
        out = {"cost_suffix": p.cost_suffix, "cost_prefix": p.cost_prefix,
               "optimal": p.optimal, "method": p.stats.get("method"),
               "product_states": p.stats.get("product_states")}
    out["seconds"] = round(time.perf_counter() - t0, 6)
    out["kernel_load_s"] = round(load, 6)
    return out


def cases(quick: bool) -> list[Case]:
    """Return one case per (engine, robot count): a growing series of grids."""
    budget = QUICK if quick else FULL
    sizes = SIZES[:2] if quick else SIZES
    robots = ROBOTS[:2] if quick else ROBOTS
    return [Case(f"{e}/k{k}", {"engine": e, "robots": k, "sizes": list(sizes),
                               "formula": FORMULA, **budget}, seed=SEED)
            for k in robots for e in ENGINES]


def run_case(case: Case, ctx: Context) -> dict[str, Any]:
    """Grow the grid until the engine fails; return every point and where it stopped."""
    p = case.params
    seed = case.seed if case.seed is not None else SEED
    points = []
    stopped: dict[str, Any] | None = None
    for n in p["sizes"]:
        got = run_limited(_solve, p["engine"], n, p["robots"], seed, p["time_s"],
                          timeout_s=p["time_s"] + 2.0, memory_mb=p["memory_mb"])
        point: dict[str, Any] = {"grid": n, "status": got.status,
                                 "wall_s": round(got.seconds, 6),
                                 "peak_rss_mb": None if got.peak_rss_mb is None
                                 else round(got.peak_rss_mb, 1)}
        if got.ok:
            point.update(got.value)
        else:
            err = got.error or ""
            if "PlannerLimit" in err or "TranslationLimit" in err:
                point["status"] = "timeout" if "time" in err or "within" in err else "limit"
            point["error"] = err[:300]
        points.append(point)
        if point["status"] != "ok":
            stopped = {"grid": n, "reason": point["status"], "error": point.get("error")}
            break
    largest = max((q["grid"] for q in points if q["status"] == "ok"), default=None)
    return {"engine": p["engine"], "robots": p["robots"], "points": points,
            "largest_solved_grid": largest, "stopped": stopped,
            "budget": {"time_s": p["time_s"], "memory_mb": p["memory_mb"]}}


def summarize(records: list[dict[str, Any]], quick: bool) -> dict[str, Any]:
    """Return where each engine stops per robot count, and how the finished costs compare."""
    table: dict[str, dict[str, Any]] = {}
    costs: dict[tuple[int, int], dict[str, int]] = {}
    for r in records:
        res = r["result"]
        row = table.setdefault(f"k{res['robots']}", {})
        row[res["engine"]] = {"largest_solved_grid": res["largest_solved_grid"],
                              "stopped": res["stopped"],
                              "seconds_at_largest": next(
                                  (q["seconds"] for q in reversed(res["points"])
                                   if q["status"] == "ok"), None)}
        for q in res["points"]:
            if q["status"] == "ok":
                costs.setdefault((res["robots"], q["grid"]), {})[res["engine"]] = \
                    q["cost_suffix"]
    # exact and naive search the same product: their optima must be equal. fast (the
    # structural gf-cover solver) may find a cheaper lasso whose cycle the product can
    # only represent unrolled, never a dearer one.
    disagree = [{"robots": k, "grid": n, "suffix_costs": c}
                for (k, n), c in sorted(costs.items())
                if "exact" in c and "naive" in c and c["exact"] != c["naive"]]
    fast_worse = [{"robots": k, "grid": n, "suffix_costs": c}
                  for (k, n), c in sorted(costs.items())
                  if "fast" in c and any(c["fast"] > v for e, v in c.items() if e != "fast")]
    fast_cheaper = [{"robots": k, "grid": n, "suffix_costs": c}
                    for (k, n), c in sorted(costs.items())
                    if "fast" in c and any(c["fast"] < v for e, v in c.items() if e != "fast")]
    compared = sum(1 for c in costs.values() if len(c) > 1)
    speed = []
    for r in records:
        res = r["result"]
        if res["engine"] != "fast":
            continue
        for other in records:
            o = other["result"]
            if o["robots"] != res["robots"] or o["engine"] == "fast":
                continue
            for q in o["points"]:
                f = next((x for x in res["points"] if x["grid"] == q["grid"]
                          and x["status"] == "ok"), None)
                if q["status"] == "ok" and f is not None and f["seconds"] > 0:
                    speed.append({"robots": res["robots"], "grid": q["grid"], "vs": o["engine"],
                                  "speedup": round(q["seconds"] / f["seconds"], 2)})
    return {"stops": table, "instances_compared": compared,
            "exact_equals_naive": not disagree, "exact_naive_disagreements": disagree,
            "fast_never_dearer": not fast_worse, "fast_dearer": fast_worse,
            "fast_cheaper_than_product": fast_cheaper, "fast_speedups": speed,
            "speedup_vs_exact": mean_sd(s["speedup"] for s in speed if s["vs"] == "exact"),
            "speedup_vs_naive": mean_sd(s["speedup"] for s in speed if s["vs"] == "naive"),
            "budget": QUICK if quick else FULL}


if __name__ == "__main__":
    from pathlib import Path

    from ltlreact.cli.main import main

    sys.exit(main(["bench", NAME, "--bench-dir", str(Path(__file__).resolve().parent),
                   *sys.argv[1:]]))
