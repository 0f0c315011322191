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

    .venv/bin/python benchmarks/monitor_scaling.py [--quick] [--out PATH]
"""

from __future__ import annotations

import argparse
import json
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
ROUTES = ("own", "spot", "both")
TARGET_3K_S = 30.0

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _machine import machine_info  # noqa: E402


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


def _monitor(trace: Path, route: str) -> dict[str, Any]:
    """Run the installed monitor on ``trace``; return its exit code, seconds and peak RSS."""
    exe = Path(sys.executable).with_name("ltlreact")
    cmd = [str(exe), "monitor", str(trace), "--spec", str(SPEC), "--route", route, "--json"]
    t0 = time.perf_counter()
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    out, err = proc.communicate(timeout=600)
    seconds = time.perf_counter() - t0
    verdict = None
    try:
        verdict = json.loads(out).get("verdict")
    except (ValueError, AttributeError):
        pass
    return {"route": route, "exit": proc.returncode, "seconds": round(seconds, 3),
            "verdict": verdict, "stderr": err.decode(errors="replace")[-300:] or None}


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
    args = ap.parse_args(argv)
    lengths = LENGTHS[:2] if args.quick else LENGTHS
    result: dict[str, Any] = {"benchmark": "monitor_scaling", "spec": str(SPEC.relative_to(ROOT)),
                              "machine": machine_info(), "seed": args.seed,
                              "target": f"linear growth; <= {TARGET_3K_S:g} s per route at "
                                        "3,000 steps", "cases": []}
    with tempfile.TemporaryDirectory() as tmp:
        for kind in ("finite", "lasso"):
            for n in lengths:
                where = Path(tmp) / f"{kind}-{n}"
                case = _trace(kind, n, args.seed, where)
                case["checks"] = []
                for route in ROUTES:
                    check = _monitor(where / "trace.jsonl", route)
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
