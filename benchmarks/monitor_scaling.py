"""Monitor time and memory against trace length on Table III's largest row, per route.

Simulates ``examples/scalability/ws40_12+4.yaml`` (16 robots, 21 queries)
under seeded random events and checks each trace with the installed
``ltlreact monitor --route R`` as a user would (a new process per check,
so the figure includes start-up). Two kinds of trace per target length N:

- ``finite``: the run cut at exactly N steps, events all along and no lasso
  looked for: the monitor reads every step and answers inconclusive (exit 3);
- ``lasso``: random events until about N/2, then the loop is left to
  close (the horizon may grow to 3N): a real lasso the monitor decides.

Targets (issue "nothing lost, nothing leaked"): time grows linearly with
the length, and at most 30 s for 3,000 steps per route. Writes
``benchmarks/results/monitor_scaling.json`` (machine and versions
included), rewritten after every case.

The ``stretch`` section (issue 15, "a monitor that keeps up"): the stretch
rows (``examples/scalability/stretch/``: 60x60 with 22 robots, 80x80 with 32
robots and 41 queries, UAV queries of 16 ``F`` conjuncts) simulated closed
loop with random events (``random:0.02``, 900 steps, both policies), each
trace checked by the installed ``ltlreact monitor --json`` per route and, for
Spot, per method (``--spot-method whole|parts|auto``), with the default
bound of 30 s per route. Each check records the process time, the route's
own time from the report (``route_status``), its status and the load
average before it. Target: at most 30 s per trace per route.

Each stretch trace is also checked against the same spec with one query
more (``hard_checks``, with ``--no-hash-check``): ``ordered16``, ``when:
bu1, then: (!a1_1 U g1_1) & ...`` (16 ``U`` conjuncts over the row's
propositions), and ``next8``, ``then: (!a1_1 U X g1_1) & ...`` (8
conjuncts with ``X``, so no stutter compression): the automaton of the
whole negation of such a query grows exponentially with the conjuncts,
where its parts stay small.

    .venv/bin/python benchmarks/monitor_scaling.py [--quick] [--out PATH]
    .venv/bin/python benchmarks/monitor_scaling.py --only stretch   # keeps the other cases
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
SPEC = ROOT / "examples" / "scalability" / "ws40_12+4.yaml"
OUT = ROOT / "benchmarks" / "results" / "monitor_scaling.json"
LENGTHS = (1000, 3000, 10000)
STRETCH = ROOT / "examples" / "scalability" / "stretch"
STRETCH_ROWS = ("ws60_16+6", "ws80_24+8")
STRETCH_POLICIES = ("wait", "preempt")
#: (route, Spot method) per stretch check
STRETCH_CHECKS = (("own", None), ("spot", "whole"), ("spot", "parts"), ("spot", "auto"),
                  ("both", "auto"))
TARGET_ROUTE_S = 30.0
HARD_QUERIES = (("ordered16", 16, "(!{a} U {g})"), ("next8", 8, "(!{a} U X {g})"))
ROUTES = ("own", "spot", "both")
TARGET_3K_S = 30.0

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _machine import machine_info  # noqa: E402


def _hard_spec(spec_path: Path, where: Path, name: str, conjuncts: int,
               pattern: str) -> tuple[Path, str]:
    """Write ``spec_path`` with the query ``name`` added; return its path and ``then``.

    ``then`` is the conjunction of ``conjuncts`` copies of ``pattern`` over the
    row's UGV points (``a..``) and ground propositions (``g..``).
    """
    from ltlreact.spec import load_spec

    spec = load_spec(spec_path)
    props = sorted(spec.propositions)
    gs = [p for p in props if p.startswith("g") and not p.startswith("gu")]
    as_ = [p for p in props if p.startswith("a")]
    then = " & ".join(pattern.format(a=as_[i % len(as_)], g=gs[i % len(gs)])
                      for i in range(conjuncts))
    text = spec_path.read_text()
    head, sep, tail = text.partition("\nenvironment:")
    if not sep:
        raise SystemExit(f"{spec_path}: no top-level environment: key after the queries")
    out = where / f"{spec_path.stem}-{name}.yaml"
    out.write_text(f"{head}\n- {{name: {name}, when: bu1, then: '{then}'}}{sep}{tail}")
    return out, then


def _trace(kind: str, n: int, seed: int, where: Path) -> dict[str, Any]:
    """Simulate one trace of ``kind`` near ``n`` steps into ``where``; return its shape."""
    from ltlreact.sim import LoopConfig, simulate
    from ltlreact.spec import load_spec

    spec = load_spec(SPEC)
    if kind == "finite":
        config = LoopConfig(steps=n, max_steps=n, seed=seed, random_rate=0.01,
                            detect_lasso=False)
    else:
        config = LoopConfig(steps=n, max_steps=3 * n, seed=seed, random_rate=0.01,
                            random_last=n // 2)
    t0 = time.perf_counter()
    res = simulate(spec, "random", config)
    res.write(where)
    summary = res.summary()
    return {"kind": kind, "target_steps": n, "steps": len(res.trace),
            "lasso": summary.get("lasso"), "lasso_kind": summary.get("lasso_kind"),
            "simulate_s": round(time.perf_counter() - t0, 3)}


def _monitor(trace: Path, route: str, spec: Path = SPEC,
             flags: tuple[str, ...] = ()) -> dict[str, Any]:
    """Run the installed monitor on ``trace``; return its exit code, seconds and verdict."""
    exe = Path(sys.executable).with_name("ltlreact")
    cmd = [str(exe), "monitor", str(trace), "--spec", str(spec), "--route", route, "--json",
           *flags]
    t0 = time.perf_counter()
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    out, err = proc.communicate(timeout=600)
    seconds = time.perf_counter() - t0
    verdict = None
    report: dict[str, Any] = {}
    try:
        report = json.loads(out)
        verdict = report.get("verdict")
    except (ValueError, AttributeError):
        pass
    got = {"route": route, "exit": proc.returncode, "seconds": round(seconds, 3),
           "verdict": verdict, "stderr": err.decode(errors="replace")[-300:] or None}
    if report.get("route_status"):
        got["route_status"] = {r: {k: st[k] for k in ("status", "seconds", "bound_s", "reason")}
                               for r, st in report["route_status"].items()
                               if st["status"] != "not run"}
        got["verdict_from"] = report.get("verdict_from")
    return got


def _stretch(seed: int, quick: bool, out: Path, result: dict[str, Any]) -> list[dict[str, Any]]:
    """Simulate the stretch rows and check each trace per route and Spot method."""
    from ltlreact.sim import LoopConfig, simulate
    from ltlreact.spec import load_spec

    cases: list[dict[str, Any]] = []
    rows = STRETCH_ROWS[-1:] if quick else STRETCH_ROWS
    with tempfile.TemporaryDirectory(prefix="monitor-stretch-") as tmp:
        for row in rows:
            spec_path = STRETCH / f"{row}.yaml"
            spec = load_spec(spec_path)
            for policy in STRETCH_POLICIES:
                where = Path(tmp) / f"{row}-{policy}"
                config = LoopConfig(policy=policy, seed=seed, steps=900, random_rate=0.02)
                t0 = time.perf_counter()
                res = simulate(spec, "random", config)
                res.write(where)
                summary = res.summary()
                case: dict[str, Any] = {
                    "row": row, "spec": str(spec_path.relative_to(ROOT)), "policy": policy,
                    "seed": seed, "events": "random:0.02", "steps": len(res.trace),
                    "robots": len(spec.robots), "queries": len(spec.queries),
                    "lasso": summary.get("lasso"), "lasso_kind": summary.get("lasso_kind"),
                    "simulate_s": round(time.perf_counter() - t0, 3), "checks": []}
                for route, method in STRETCH_CHECKS:
                    flags = ("--spot-method", method) if method else ()
                    load = os.getloadavg()
                    check = _monitor(where / "trace.jsonl", route, spec_path, flags)
                    check["spot_method"] = method
                    check["load_avg_before"] = [round(x, 2) for x in load]
                    case["checks"].append(check)
                    times = {r: st["seconds"] for r, st in check.get("route_status", {}).items()}
                    print(f"{row} {policy:7s} {case['steps']:5d} steps  {route:4s} "
                          f"{method or '':5s} exit {check['exit']}  process "
                          f"{check['seconds']:6.2f} s  routes {times}  load {load[0]:.2f}",
                          flush=True)
                case["hard_checks"] = []
                for name, conjuncts, pattern in HARD_QUERIES:
                    hard, then = _hard_spec(spec_path, where, name, conjuncts, pattern)
                    for route, method in STRETCH_CHECKS:
                        flags = ("--no-hash-check",) + (("--spot-method", method) if method
                                                        else ())
                        load = os.getloadavg()
                        check = _monitor(where / "trace.jsonl", route, hard, flags)
                        check.update(query=name, then=then, spot_method=method,
                                     load_avg_before=[round(x, 2) for x in load])
                        case["hard_checks"].append(check)
                        times = {r: (st["status"], st["seconds"])
                                 for r, st in check.get("route_status", {}).items()}
                        print(f"{row} {policy:7s} +{name:9s} {route:4s} {method or '':5s} "
                              f"exit {check['exit']}  process {check['seconds']:6.2f} s  "
                              f"routes {times}  load {load[0]:.2f}", flush=True)
                cases.append(case)
                result["stretch"] = {"target": f"<= {TARGET_ROUTE_S:g} s per trace per route",
                                     "cases": cases}
                _write(out, result)
    return cases


def _stretch_summary(cases: list[dict[str, Any]], which: str = "checks",
                     query: str | None = None) -> dict[str, Any]:
    """Return, per route and Spot method, the worst route time and whether all were in time."""
    out: dict[str, Any] = {}
    for route, method in STRETCH_CHECKS:
        key = route if method is None else f"{route}/{method}"
        secs, finished, verdicts = [], 0, set()
        for c in cases:
            for ck in c.get(which, []):
                if ck["route"] != route or ck["spot_method"] != method or \
                        ck.get("query") != query:
                    continue
                verdicts.add(ck["verdict"])
                for st in ck.get("route_status", {}).values():
                    secs.append(st["seconds"])
                    finished += st["status"] == "finished"
        out[key] = {"route_max_s": max(secs, default=None), "route_checks": len(secs),
                    "finished": finished, "verdicts": sorted(v or "none" for v in verdicts),
                    "within_target": bool(secs) and finished == len(secs)
                    and max(secs) <= TARGET_ROUTE_S}
    return out


def _peak_rss_kb(trace: Path, route: str) -> int:
    """Return the peak resident memory of one monitor check (a fresh wrapper process)."""
    code = ("import resource, subprocess, sys; "
            "subprocess.run(sys.argv[1:], capture_output=True); "
            "print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)")
    exe = Path(sys.executable).with_name("ltlreact")
    got = subprocess.run([sys.executable, "-c", code, str(exe), "monitor", str(trace),
                          "--spec", str(SPEC), "--route", route], capture_output=True,
                         text=True, timeout=600, check=True)
    return int(got.stdout.strip())


def _fit(points: list[tuple[int, float]]) -> dict[str, float] | None:
    """Least-squares ``seconds = a + b * steps``; the slope and how far the points are off it."""
    if len(points) < 2:
        return None
    xs, ys = [p[0] for p in points], [p[1] for p in points]
    mx, my = sum(xs) / len(xs), sum(ys) / len(ys)
    sxx = sum((x - mx) ** 2 for x in xs)
    b = sum((x - mx) * (y - my) for x, y in points) / sxx if sxx else 0.0
    a = my - b * mx
    worst = max(abs(y - (a + b * x)) for x, y in points)
    return {"intercept_s": round(a, 4), "s_per_1000_steps": round(b * 1000, 4),
            "max_residual_s": round(worst, 4)}


def main(argv: list[str] | None = None) -> int:
    """Run the cases and write the result file."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="1,000 and 3,000 steps only")
    ap.add_argument("--out", type=Path, default=OUT)
    ap.add_argument("--seed", type=int, default=3)
    ap.add_argument("--only", choices=("all", "lengths", "stretch"), default="all",
                    help="run only one section (the file keeps the other's last results)")
    args = ap.parse_args(argv)
    lengths = LENGTHS[:2] if args.quick else LENGTHS
    result: dict[str, Any] = {"benchmark": "monitor_scaling", "spec": str(SPEC.relative_to(ROOT)),
                              "machine": machine_info(), "seed": args.seed,
                              "target": f"linear growth; <= {TARGET_3K_S:g} s per route at "
                                        "3,000 steps", "cases": []}
    if args.only != "all" and args.out.exists():
        kept = json.loads(args.out.read_text())
        result = kept  # its machine is that of the kept section; the new one has its own
    if args.only != "lengths":
        cases = _stretch(args.seed, args.quick, args.out, result)
        result["stretch"] = {"target": f"<= {TARGET_ROUTE_S:g} s per trace per route",
                             "machine": machine_info(), "cases": cases,
                             "summary": _stretch_summary(cases),
                             "summary_with_extra_query": {
                                 name: _stretch_summary(cases, "hard_checks", name)
                                 for name, _, _ in HARD_QUERIES}}
        _write(args.out, result)
        print(json.dumps(result["stretch"]["summary"], indent=2))
    if args.only == "stretch":
        return 0
    result["cases"] = []
    result["machine"] = machine_info()
    with tempfile.TemporaryDirectory() as tmp:
        for kind in ("finite", "lasso"):
            for n in lengths:
                where = Path(tmp) / f"{kind}-{n}"
                case = _trace(kind, n, args.seed, where)
                case["checks"] = []
                for route in ROUTES:
                    load = os.getloadavg()
                    check = _monitor(where / "trace.jsonl", route)
                    check["load_avg_before"] = [round(x, 2) for x in load]
                    check["peak_rss_mb"] = round(_peak_rss_kb(where / "trace.jsonl", route)
                                                 / 1024, 1)
                    case["checks"].append(check)
                    print(f"{kind:6s} {case['steps']:6d} steps  {route:4s}  "
                          f"exit {check['exit']}  {check['seconds']:7.2f} s  "
                          f"{check['peak_rss_mb']:7.1f} MB", flush=True)
                result["cases"].append(case)
                _write(args.out, result)
    result["summary"] = _summary(result["cases"])
    _write(args.out, result)
    print(json.dumps(result["summary"], indent=2))
    return 0


def _summary(cases: list[dict[str, Any]]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for kind in ("finite", "lasso"):
        for route in ROUTES:
            pts = [(c["steps"], ck["seconds"]) for c in cases if c["kind"] == kind
                   for ck in c["checks"] if ck["route"] == route]
            upto3k = [s for n, s in pts if n <= 4000]
            out[f"{kind}/{route}"] = {"points": pts, "fit": _fit(pts),
                                      "within_target_up_to_3000": all(s <= TARGET_3K_S
                                                                      for s in upto3k)}
    return out


def _write(path: Path, data: dict[str, Any]) -> None:
    from ltlreact.fileio import write_atomic

    path.parent.mkdir(parents=True, exist_ok=True)
    write_atomic(path, json.dumps(data, indent=2) + "\n")


if __name__ == "__main__":
    raise SystemExit(main())
