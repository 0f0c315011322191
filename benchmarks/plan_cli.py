"""Benchmark: the whole ``ltlreact plan`` process on MT*'s workspaces, against ``import spot``.

Instances: the ten data-gathering maps of ../shared/benchmarks/mtstar/ (read
at run time, never copied; format in its README) with the queries phi2,
phi5 and Q0 (30 instances). Each (map, query) is written as a spec file to a
temporary folder: the map's grid and obstacles, each robot with its start,
4-neighbour moves of cost 1 and stays of cost 0 (the README's motion model),
each proposition with its cells and the robots that make it true, and one
query ``when: "true", then: QUERY`` (always active, so the planner plans
``FG QUERY``, which has the same optimal suffix as ``QUERY``).

Timed, as processes started from this script, the installed
``.venv/bin/ltlreact plan SPEC`` with default flags (its output discarded),
and the floor ``python -c "import spot"`` with the same interpreter, both
interleaved in the same run: per instance the median of ``--runs`` (5)
wall times; the floor is the median of every ``import spot`` run (5 before
the instances, one after each timed plan, 5 after), so a change of load
during the run moves both alike. The target is at most 3x the floor on every instance.
Python writes and reads its bytecode cache as it does by default
(``PYTHONDONTWRITEBYTECODE`` is removed from the children's environment).
Every exit code is recorded (``ltlreact plan`` exits 1 when a bound, such
as the default time limit, stops a group). Before the timed runs each spec
is planned once (not timed): that run fills
the on-disk translation cache and numba's cache, as any second call from a
script would find them; ``--cold`` instead gives each timed run an empty
translation cache of its own.

Then one gf-cover instance (ws9_r2 Q0) and two keys instances (ws9_r2 and
ws9_r3 phi2) run once more under ``python -X importtime``: the import time
by package goes to ``import_breakdown``, to show what dominates, with the
packages found in ``sys.modules`` after the plan (``loaded``: importtime
does not see modules loaded through ``importlib.import_module``).

Run: ``nice -n 10 .venv/bin/python benchmarks/plan_cli.py [--quick] [--data DIR]``.
Writes benchmarks/results/plan_cli.json (machine, versions, load average,
per-instance medians, the floor and the ratios).
"""

from __future__ import annotations

import argparse
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _machine import machine_info  # noqa: E402

from ltlreact.fileio import write_atomic  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "benchmarks" / "results" / "plan_cli.json"
DATA = Path(os.environ.get("LTLREACT_MTSTAR_DIR", ROOT.parent / "shared" / "benchmarks" / "mtstar"))
LTLREACT = Path(sys.executable).parent / "ltlreact"
TARGET_RATIO = 3.0

MAPS = ("ws9_r2", "ws15_r2", "ws30_r2", "ws40_r2", "ws50_r2",
        "ws9_r3", "ws15_r3", "ws30_r3", "ws40_r3", "ws50_r3")


def phi2(robots: int) -> str:
    """Return the README's phi2 for 2 or 3 robots."""
    gather = ("p9", "p17", "p25")[:robots]
    upload = ("p10", "p18", "p26")[:robots]
    parts = ["G F p2"] + [f"G({g} -> X(!{g} U {u}))" for g, u in zip(gather, upload, strict=True)]
    parts.append(f"G(p2 -> ({' & '.join(gather)}))")
    return " & ".join(parts)


PHI5 = "G(F p3 & F p4 & F p5 & F p6)"
Q0 = "G F p1 & G F p2"


def queries(robots: int) -> tuple[tuple[str, str], ...]:
    """Return ``(name, formula)`` of the three README queries for ``robots`` robots."""
    return (("phi2", phi2(robots)), ("phi5", PHI5), ("Q0", Q0))


def _cell(c: list[int]) -> str:
    return f"[{int(c[0])}, {int(c[1])}]"


def spec_text(workspace: dict[str, Any], query: str, formula: str) -> str:
    """Return the spec (YAML) of one MT* workspace with one always-active query.

    A proposition that several robots make true must have the same cells for
    each of them (true of every README map); otherwise it raises ValueError.
    """
    w, h = (int(x) for x in workspace["size"])
    lines = ["version: 1", f"name: mtstar-{query}",
             "workspace:", "  grid:", f"    size: [{w}, {h}]"]
    obstacles = ", ".join(_cell(c) for c in workspace["obstacles"])
    lines.append(f"    obstacles: [{obstacles}]")
    lines.append("robots:")
    cells: dict[str, tuple[tuple[int, int], ...]] = {}
    owners: dict[str, list[str]] = {}
    for r in workspace["robots"]:
        lines.append(f"  {r['name']}: {{start: {_cell(r['start'])}, motion: 4, move_cost: 1, "
                     f"stay_cost: 0}}")
        for prop, where in r["propositions"].items():
            mine = tuple(sorted((int(c[0]), int(c[1])) for c in where))
            if cells.setdefault(prop, mine) != mine:
                raise ValueError(f"proposition {prop} has different cells for different robots")
            owners.setdefault(prop, []).append(r["name"])
    lines.append("propositions:")
    for prop in sorted(cells, key=lambda p: int(p[1:]) if p[1:].isdigit() else p):
        where = ", ".join(f"[{a}, {b}]" for a, b in cells[prop])
        lines.append(f"  {prop}: {{cells: [{where}], robots: [{', '.join(owners[prop])}]}}")
    lines.append("sensors: {}")
    lines.append("queries:")
    lines.append(f'  - {{name: {query}, when: "true", then: "{formula}"}}')
    return "\n".join(lines) + "\n"


def _time(cmd: list[str], env: dict[str, str], codes: list[int] | None = None) -> float:
    """Return the wall time of ``cmd``; its exit code goes to ``codes`` (else must be 0)."""
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env=env,
                          check=False, timeout=600)
    elapsed = time.perf_counter() - t0
    if codes is not None:
        codes.append(proc.returncode)
    elif proc.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} exited {proc.returncode}: "
                           f"{proc.stderr.decode(errors='replace')[-2000:]}")
    return elapsed


def _floor(env: dict[str, str], runs: int) -> list[float]:
    return [_time([sys.executable, "-c", "import spot"], env) for _ in range(runs)]


def import_breakdown(spec: Path, env: dict[str, str]) -> dict[str, Any]:
    """Return the import time of one ``ltlreact plan SPEC`` process by package (-X importtime).

    Self times are summed per top-level package (per subpackage inside
    ltlreact); ``total_ms`` is the sum over all modules, ``wall_s`` the
    process's wall time with the import timer on.
    """
    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, "-X", "importtime", str(LTLREACT), "plan", str(spec)],
                          stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env=env,
                          check=False, timeout=600)
    wall = time.perf_counter() - t0
    per: dict[str, float] = {}
    for line in proc.stderr.decode(errors="replace").splitlines():
        m = re.match(r"import time:\s+(\d+) \|\s+\d+ \| *(\S+)", line)
        if not m:
            continue
        parts = m.group(2).split(".")
        top = ".".join(parts[:2]) if parts[0] == "ltlreact" else parts[0]
        per[top] = per.get(top, 0.0) + int(m.group(1)) / 1000
    top12 = dict(sorted(per.items(), key=lambda kv: -kv[1])[:12])
    loaded = _loaded(spec, env)
    return {"spec": spec.name, "wall_s": wall, "exit": proc.returncode,
            "total_ms": round(sum(per.values()), 1),
            "top_ms": {k: round(v, 1) for k, v in top12.items()},
            "loaded": {p: p in loaded for p in _WATCHED}}


#: Packages whose presence after a plan is recorded (``loaded`` in ``import_breakdown``).
_WATCHED = ("numpy", "numba", "networkx", "matplotlib", "pydantic", "ortools", "spot", "yaml")

_PROBE = """import contextlib, io, sys
from ltlreact.cli.main import main
with contextlib.redirect_stdout(io.StringIO()):
    main(["plan", sys.argv[1]])
print(" ".join(sorted({m.split(".")[0] for m in sys.modules})))
"""


def _loaded(spec: Path, env: dict[str, str]) -> set[str]:
    """Return the top-level packages in ``sys.modules`` after one ``plan`` of ``spec``.

    ``-X importtime`` times only the ``import`` statement's path, not
    ``importlib.import_module`` (how the portfolio loads its method
    packages), so what was loaded is read from ``sys.modules`` instead.
    """
    proc = subprocess.run([sys.executable, "-c", _PROBE, str(spec)], capture_output=True,
                          env=env, check=False, timeout=600)
    lines = proc.stdout.decode(errors="replace").strip().splitlines()
    return set(lines[-1].split()) if lines else set()


def run(maps: tuple[str, ...], runs: int, cold: bool, tmp: Path) -> dict[str, Any]:
    """Return the floor runs and one record per (map, query)."""
    env = dict(os.environ)
    env.pop("LTLREACT_NO_CACHE", None)
    # Python's own bytecode cache, as on a user's machine (a sandbox may turn it off; the
    # uncounted first run then writes the missing __pycache__ files)
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    env["LTLREACT_CACHE_DIR"] = str(tmp / "cache")
    floor_before = _floor(env, 5)
    rows = []
    for name in maps:
        workspace = json.loads((DATA / f"{name}.json").read_text(encoding="utf-8"))
        for query, formula in queries(len(workspace["robots"])):
            spec = tmp / f"{name}-{query}.yaml"
            spec.write_text(spec_text(workspace, query, formula), encoding="utf-8")
            cmd = [str(LTLREACT), "plan", str(spec)]
            codes: list[int] = []
            warm = _time(cmd, env, codes)  # fills the caches; not counted
            times = []
            for i in range(runs):
                if cold:
                    env["LTLREACT_CACHE_DIR"] = str(tmp / f"cold-{name}-{query}-{i}")
                times.append(_time(cmd, env, codes))
                times.append(_time([sys.executable, "-c", "import spot"], env))
            env["LTLREACT_CACHE_DIR"] = str(tmp / "cache")
            plan_times, floor_times = times[0::2], times[1::2]
            med = statistics.median(plan_times)
            rows.append({"map": name, "robots": len(workspace["robots"]), "query": query,
                         "formula": formula, "times_s": plan_times,
                         "median_s": med, "first_uncounted_s": warm,
                         "exit_codes": codes,
                         "floor_times_s": floor_times,
                         "interleaved_floor_median_s": statistics.median(floor_times),
                         "load_average": os.getloadavg()})
            print(f"{name} {query}: median {med:.3f} s (uncounted first {warm:.3f} s), exits "
                  f"{sorted(set(codes))}, "
                  f"import spot {statistics.median(floor_times):.3f} s, "
                  f"load {os.getloadavg()[0]:.2f}", flush=True)
    floor_after = _floor(env, 5)
    imports = [import_breakdown(tmp / f"{name}-{query}.yaml", env)
               for name, query in (("ws9_r2", "Q0"), ("ws9_r2", "phi2"), ("ws9_r3", "phi2"))
               if (tmp / f"{name}-{query}.yaml").is_file()]
    return {"floor_before_s": floor_before, "floor_after_s": floor_after, "rows": rows,
            "import_breakdown": imports}


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark and write its JSON results."""
    ap = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="two maps, three runs each")
    ap.add_argument("--data", type=Path, default=None, help="the MT* folder")
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--cold", action="store_true",
                    help="an empty translation cache for every timed run")
    ap.add_argument("--out", type=Path, default=OUT)
    args = ap.parse_args(argv)
    data = args.data if args.data is not None else DATA
    if not data.is_dir():
        print(f"MT* data folder {data} not found; pass --data DIR", file=sys.stderr)
        return 2
    if not LTLREACT.is_file():
        print(f"{LTLREACT} not found: run with the venv's python", file=sys.stderr)
        return 2
    globals()["DATA"] = data
    maps = ("ws9_r2", "ws9_r3") if args.quick else MAPS
    runs = 3 if args.quick else args.runs
    load_before = os.getloadavg()
    with tempfile.TemporaryDirectory(prefix="ltlreact-plan-cli-") as tmp:
        got = run(maps, runs, args.cold, Path(tmp))
    floor_runs = got["floor_before_s"] + got["floor_after_s"] + [
        t for r in got["rows"] for t in r["floor_times_s"]]
    floor = statistics.median(floor_runs)
    for r in got["rows"]:
        r["ratio"] = r["median_s"] / floor
        r["meets_target"] = r["ratio"] <= TARGET_RATIO
    rows = got["rows"]
    summary = {
        "instances": len(rows),
        "floor_import_spot_s": floor,
        "target": f"median of {runs} at most {TARGET_RATIO:g}x the floor",
        "met": sum(r["meets_target"] for r in rows),
        "missed": [f"{r['map']} {r['query']} ({r['ratio']:.2f}x)" for r in rows
                   if not r["meets_target"]],
        "ratio_max": max(r["ratio"] for r in rows),
        "ratio_median": statistics.median(r["ratio"] for r in rows),
        "median_s_max": max(r["median_s"] for r in rows),
        "nonzero_exits": [f"{r['map']} {r['query']}: {r['exit_codes']}" for r in rows
                          if any(r["exit_codes"])],
    }
    result = {"benchmark": "plan_cli", "machine": machine_info(), "quick": args.quick,
              "cold": args.cold, "data": str(data), "runs": runs,
              "command": f"{LTLREACT} plan SPEC", "floor_command": f"{sys.executable} -c "
              "'import spot'", "load_average_before": load_before,
              "load_average_after": os.getloadavg(), "floor_before_s": got["floor_before_s"],
              "floor_after_s": got["floor_after_s"], "summary": summary,
              "import_breakdown": got["import_breakdown"], "rows": rows}
    write_atomic(args.out, json.dumps(result, indent=2) + "\n")
    print(json.dumps(summary, indent=2))
    print(json.dumps(got["import_breakdown"], indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
