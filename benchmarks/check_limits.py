"""``ltlreact check`` time and peak memory on specs at the documented limits.

Each case is a spec built from a bundled example and pushed to one limit of
``ltlreact.spec.Limits`` (docs/spec-format.md, "Limits"): the largest grid
(250,000 cells), the most robots (64: the warehouse with 61 more UAVs that
serve every proposition), formulas nested near the depth limit, 4,096
characters of formula, and 512 queries. The installed ``ltlreact check`` runs
on each as a user runs it (a new process; its peak resident memory measured
in a wrapper process). Target (issue "nothing lost, nothing leaked"): at most
60 s and 2 GB each; past a budget, check answers with "not concluded" notes.
Writes ``benchmarks/results/check_limits.json`` (machine and versions).

    .venv/bin/python benchmarks/check_limits.py [--out PATH]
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

import yaml

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "benchmarks" / "results" / "check_limits.json"
TARGET_S, TARGET_MB = 60.0, 2048.0

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _machine import machine_info  # noqa: E402


def _load(name: str) -> dict[str, Any]:
    data = yaml.safe_load((ROOT / "examples" / name / "spec.yaml").read_text(encoding="utf-8"))
    data.pop("events", None)
    return data


def _grid() -> dict[str, Any]:
    d = _load("surveillance")
    d["workspace"] = {"grid": {"size": [500, 500]}}
    return d


def _robots() -> dict[str, Any]:
    d = _load("warehouse")
    w, h = d["workspace"]["grid"]["size"]
    rows = d["workspace"]["grid"].get("map", "").splitlines()
    free = [(x, y) for y in range(h) for x in range(w)
            if not rows or rows[h - 1 - y][x] == "."]
    taken = {tuple(c["cells"][0]) for n, c in d["propositions"].items()
             if n in {r["start"] for r in d["robots"].values() if isinstance(r["start"], str)}}
    spare = [c for c in free if c not in taken]
    for i in range(64 - len(d["robots"])):
        d["robots"][f"u{i}"] = {"start": list(spare[i % len(spare)]), "motion": 8,
                                "move_cost": 1, "stay_cost": 1, "layer": "air"}
    extra = [r for r in d["robots"] if r.startswith("u")]
    for p in d["propositions"].values():
        p["robots"] = list(p["robots"]) + extra
    return d


def _nested() -> dict[str, Any]:
    d = _load("surveillance")
    phi = "p1"
    for i in range(95):   # two operators per round: about 190 deep, under the limit of 200
        phi = f"F({phi} & X p2)" if i % 2 else f"G({phi} | p3)"
    d["queries"][0]["then"] = phi
    return d


def _long() -> dict[str, Any]:
    d = _load("surveillance")
    parts, phi = ["p1", "p2", "p3", "p4"], "F p1"
    i = 0
    while len(phi) < 4000:
        phi += f" & F({parts[i % 4]} & X {parts[(i + 1) % 4]})"
        i += 1
    d["queries"][0]["then"] = phi
    return d


def _queries() -> dict[str, Any]:
    d = _load("surveillance")
    base = list(d["queries"])
    d["queries"] = [{**base[i % len(base)], "name": f"q{i}"} for i in range(512)]
    return d


CASES = {"grid-250000-cells": _grid, "robots-64": _robots, "formula-nested-95-rounds": _nested,
         "formula-4000-chars": _long, "queries-512": _queries}


def _run(spec: Path) -> dict[str, Any]:
    exe = Path(sys.executable).with_name("ltlreact")
    code = ("import json, resource, subprocess, sys, time; t = time.perf_counter(); "
            "r = subprocess.run(sys.argv[1:], capture_output=True, text=True); "
            "print(json.dumps({'exit': r.returncode, 'seconds': time.perf_counter() - t, "
            "'peak_kb': resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss, "
            "'stdout': r.stdout}))")
    got = subprocess.run([sys.executable, "-c", code, str(exe), "check", str(spec), "--json"],
                         capture_output=True, text=True, timeout=900, check=True)
    out = json.loads(got.stdout)
    try:
        doc = json.loads(out["stdout"])
    except ValueError:
        doc = {}
    return {"exit": out["exit"], "seconds": round(out["seconds"], 2),
            "peak_mb": round(out["peak_kb"] / 1024, 1), "valid": doc.get("valid"),
            "errors": len(doc.get("errors", [])), "notes": doc.get("notes", [])[:5]}


def main(argv: list[str] | None = None) -> int:
    """Run every case and write the result file."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=OUT)
    args = ap.parse_args(argv)
    from ltlreact.fileio import write_atomic

    result: dict[str, Any] = {"benchmark": "check_limits", "machine": machine_info(),
                              "target": {"seconds": TARGET_S, "peak_mb": TARGET_MB},
                              "cases": {}}
    with tempfile.TemporaryDirectory() as tmp:
        for name, build in CASES.items():
            spec = Path(tmp) / f"{name}.yaml"
            spec.write_text(yaml.safe_dump(build(), sort_keys=False), encoding="utf-8")
            t0 = time.perf_counter()
            load = round(os.getloadavg()[0], 2)
            case = _run(spec)
            case["load_before"] = load   # the machine is shared: a loaded one runs slower
            case["within_target"] = case["seconds"] <= TARGET_S and case["peak_mb"] <= TARGET_MB
            result["cases"][name] = case
            print(f"{name:20s} exit {case['exit']}  {case['seconds']:6.1f} s  "
                  f"{case['peak_mb']:7.1f} MB  valid {case['valid']}  "
                  f"({time.perf_counter() - t0:.0f} s)", flush=True)
            args.out.parent.mkdir(parents=True, exist_ok=True)
            write_atomic(args.out, json.dumps(result, indent=2) + "\n")
    result["all_within_target"] = all(c["within_target"] for c in result["cases"].values())
    write_atomic(args.out, json.dumps(result, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
