"""Fuzzing throughput on this machine's pool, on a LocalCluster and through a Dask scheduler.

Examples per minute of ``ltlreact fuzz examples/surveillance/spec.yaml
--examples N --keep-going`` with two workers three ways (issue 16):

- ``pool``: ``--jobs 2``, this machine's forked worker processes;
- ``local``: ``--cluster local --jobs 2``, a Dask LocalCluster of two worker
  processes (its start-up is inside the wall time: a user of ``--jobs`` pays it);
- ``scheduler``: ``--cluster tcp://127.0.0.1:PORT``, a ``dask scheduler`` and
  two ``dask worker --nthreads 1`` processes started before the campaign (as a
  lab cluster would be running; fresh ones every round, so no round inherits
  another's warm caches), stopped afterwards.

The modes run the same examples (the pool runs the cluster's seeded chunks;
the file records whether the schedules of every mode were the same) and are
interleaved, ``--rounds`` rounds of pool, local, scheduler, so that the
load of the shared machine falls on all of them alike; the load average is
recorded before each run. Target: at least 100 examples per minute on 2
cores. Writes ``benchmarks/results/fuzz_cluster.json`` (atomically) with the
machine and the versions.

    nice -n 10 .venv/bin/python benchmarks/fuzz_cluster.py [--examples 100] [--rounds 3]
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _machine import machine_info  # noqa: E402

from ltlreact.fileio import write_atomic  # noqa: E402
from ltlreact.fuzz import FuzzConfig, run_campaign  # noqa: E402

SPEC = "examples/surveillance/spec.yaml"
DASK = Path(sys.executable).with_name("dask")


def _scheduler(tmp: Path) -> tuple[str, list[subprocess.Popen[bytes]]]:
    """Start a scheduler and two workers on 127.0.0.1; return the address and processes."""
    sched = tmp / "scheduler.json"
    procs = [subprocess.Popen([str(DASK), "scheduler", "--host", "127.0.0.1", "--port", "0",
                               "--no-dashboard", "--scheduler-file", str(sched)],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                              start_new_session=True)]
    deadline = time.monotonic() + 30
    while not sched.exists() and time.monotonic() < deadline:
        time.sleep(0.05)
    address = json.loads(sched.read_text())["address"]
    for i in range(2):
        procs.append(subprocess.Popen([str(DASK), "worker", address, "--nthreads", "1",
                                       "--no-dashboard", "--name", f"w{i}", "--host",
                                       "127.0.0.1"], stdout=subprocess.DEVNULL,
                                      stderr=subprocess.DEVNULL, start_new_session=True))
    from distributed import Client
    with Client(address, timeout="30s") as c:
        c.wait_for_workers(2, timeout=60)
    return address, procs


def _stop(procs: list[subprocess.Popen[bytes]]) -> None:
    for p in procs:
        if p.poll() is None:
            try:
                os.killpg(p.pid, signal.SIGTERM)
            except OSError:
                pass
    for p in procs:
        try:
            p.wait(timeout=10)
        except subprocess.TimeoutExpired:
            os.killpg(p.pid, signal.SIGKILL)
            p.wait()


def _one(mode: str, examples: int, schedules: str, policy: str) -> dict[str, Any]:
    procs: list[subprocess.Popen[bytes]] = []
    with tempfile.TemporaryDirectory() as d:
        try:
            cluster = None
            if mode == "local":
                cluster = "local"
            elif mode == "scheduler":
                cluster, procs = _scheduler(Path(d))
            load = os.getloadavg()[0]
            t0 = time.perf_counter()
            res = run_campaign(FuzzConfig(spec=SPEC, out=str(Path(d) / "camp"),
                                          examples=examples, jobs=2, policy=policy,
                                          schedules=schedules, keep_going=True,
                                          cluster=cluster))
            wall = time.perf_counter() - t0
            schedules_run = sorted(
                json.dumps(json.loads(f.read_text())["schedule"], sort_keys=True)
                for f in (Path(d) / "camp" / "results").glob("*.json"))
        finally:
            _stop(procs)
    s = res.summary()
    return {"mode": mode, "cluster": "tcp://127.0.0.1:PORT" if mode == "scheduler" else cluster,
            "examples": s["examples"], "events": s["events"], "wall_s": round(wall, 2),
            "examples_per_min": round(s["examples"] / wall * 60, 1), "verdicts": s["verdicts"],
            "load_before": round(load, 2), "load_after": round(os.getloadavg()[0], 2),
            "target_met": s["examples"] / wall * 60 >= 100,
            "_schedules": schedules_run}


def _summary(runs: list[dict[str, Any]], modes: list[str]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for m in modes:
        rates = sorted(r["examples_per_min"] for r in runs if r["mode"] == m)
        out[m] = {"examples_per_min": rates, "median": rates[len(rates) // 2],
                  "min": rates[0], "max": rates[-1]}
    pool, local = out.get("pool"), out.get("local")
    if pool and local:
        # the pool stays the default of --jobs N unless a LocalCluster is faster in every
        # round's pairing (same examples, adjacent in time)
        pairs = [(a["examples_per_min"], b["examples_per_min"])
                 for a, b in zip([r for r in runs if r["mode"] == "pool"],
                                 [r for r in runs if r["mode"] == "local"], strict=False)]
        out["local_faster_in_every_round"] = all(b > a for a, b in pairs)
        out["jobs_default"] = "local" if out["local_faster_in_every_round"] else "pool"
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--examples", type=int, default=100)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--schedules", default="both", choices=("finite", "periodic", "both"))
    ap.add_argument("--policy", default="wait", choices=("wait", "preempt"))
    ap.add_argument("--modes", default="pool,local,scheduler")
    ap.add_argument("--out", default="benchmarks/results/fuzz_cluster.json")
    args = ap.parse_args()
    modes = args.modes.split(",")
    runs = []
    for k in range(args.rounds):
        for m in modes:
            r = _one(m, args.examples, args.schedules, args.policy)
            r["round"] = k + 1
            runs.append(r)
            print(json.dumps({x: v for x, v in r.items() if x != "_schedules"}), flush=True)
    same = len({tuple(r.pop("_schedules")) for r in runs}) == 1
    out = {"benchmark": "fuzz_cluster", "spec": SPEC, "jobs": 2, "policy": args.policy,
           "schedules": args.schedules, "rounds": args.rounds,
           "command": f"ltlreact fuzz {SPEC} --examples {args.examples} --keep-going "
                      f"--policy {args.policy} --schedules {args.schedules} --jobs 2 "
                      "[--cluster local | --cluster tcp://127.0.0.1:PORT]",
           "same_examples_in_every_run": same,
           "target": "at least 100 examples per minute on 2 cores", "runs": runs,
           "summary": _summary(runs, modes),
           "machine": machine_info(("numpy", "networkx", "PyYAML", "hypothesis", "dask",
                                    "distributed"))}
    write_atomic(args.out, json.dumps(out, indent=2) + "\n")
    print(json.dumps(out["summary"], indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
