"""Campaigns on a real Dask cluster (issue 16): a scheduler and two workers on 127.0.0.1.

The scheduler and the workers are separate processes started with the
``dask`` command line, as a lab would start them; one worker is SIGKILLed
while it runs a chunk, and the campaign must still account for every example.
Every process the test starts is killed when it ends, also on failure.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import pytest

from ltlreact.fuzz.cluster import chunks as cluster_chunks

ROOT = Path(__file__).resolve().parent.parent
DASK = Path(sys.executable).with_name("dask")
SPEC = ROOT / "examples" / "surveillance" / "spec.yaml"

pytestmark = pytest.mark.skipif(not DASK.exists(), reason="the dask command is not installed")


def _start(args: list[str], log: Path) -> subprocess.Popen[bytes]:
    fh = open(log, "wb")  # noqa: SIM115 - closed by the fixture with the process
    return subprocess.Popen(args, stdout=fh, stderr=subprocess.STDOUT, cwd=ROOT,
                            start_new_session=True)


def _stop(procs: list[subprocess.Popen[bytes]]) -> None:
    for p in procs:
        if p.poll() is None:
            try:
                os.killpg(p.pid, signal.SIGKILL)
            except OSError:
                pass
        p.wait(timeout=10)


@pytest.fixture()
def cluster(tmp_path: Path) -> Iterator[tuple[str, list[subprocess.Popen[bytes]]]]:
    """Yield the scheduler's address and the two worker processes (killed afterwards)."""
    sched_file = tmp_path / "scheduler.json"
    procs = [_start([str(DASK), "scheduler", "--host", "127.0.0.1", "--port", "0",
                     "--no-dashboard", "--scheduler-file", str(sched_file)],
                    tmp_path / "scheduler.log")]
    try:
        deadline = time.monotonic() + 30
        while not sched_file.exists() and time.monotonic() < deadline:
            time.sleep(0.05)
        address = json.loads(sched_file.read_text())["address"]
        for i in range(2):
            procs.append(_start([str(DASK), "worker", address, "--nthreads", "1",
                                 "--no-nanny", "--no-dashboard", "--name", f"w{i}",
                                 "--host", "127.0.0.1"], tmp_path / f"worker{i}.log"))
        _wait_for_workers(address, 2)
        yield address, procs
    finally:
        _stop(procs)


def _wait_for_workers(address: str, n: int, timeout: float = 60) -> None:
    """Return once the scheduler knows ``n`` workers (a campaign then sees them all)."""
    from distributed import Client

    with Client(address, timeout="10s") as client:
        client.wait_for_workers(n, timeout=timeout)


def _busy_worker(address: str, timeout: float = 60) -> str:
    """Return the name of a worker that is running a chunk."""
    from distributed import Client

    with Client(address, timeout="10s") as client:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            info = client.scheduler_info(n_workers=-1)["workers"]
            busy = [a for a, tasks in client.processing().items() if tasks and a in info]
            if len(info) == 2 and busy:
                return str(info[busy[0]]["name"])
            time.sleep(0.05)
    raise AssertionError("no worker became busy")


def test_campaign_survives_a_killed_worker(cluster: tuple[str, list[subprocess.Popen[bytes]]],
                                           tmp_path: Path) -> None:
    address, procs = cluster
    out = tmp_path / "camp"
    cmd = [sys.executable, "-m", "ltlreact", "fuzz", str(SPEC), "--examples", "20",
           "--schedules", "finite", "--keep-going", "--cluster", address, "--out", str(out),
           "--json", "--no-progress"]
    camp = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, cwd=ROOT,
                            start_new_session=True)
    try:
        # kill a worker in the middle of its chunk, once the campaign has started
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and camp.poll() is None:
            if (out / "manifest.json").exists():
                break
            time.sleep(0.05)
        name = _busy_worker(address)
        victim = procs[1 + int(name[1:])]            # procs: scheduler, w0, w1
        os.killpg(victim.pid, signal.SIGKILL)
        stdout, stderr = camp.communicate(timeout=240)
    finally:
        _stop([camp])
    assert camp.returncode in (0, 3), stderr.decode()[-2000:]
    summary = json.loads(stdout)
    assert summary["examples"] == 20
    assert sum(summary["verdicts"].values()) == 20
    results = sorted(p.name for p in (out / "results").glob("r1-*-g*.json"))
    assert len(results) == 20
    chunks = {}
    for name in results:
        rec = json.loads((out / "results" / name).read_text())
        chunks.setdefault(rec["worker"], []).append(rec["example"])
    # every chunk ran whole, once: its examples 1..budget
    budgets = cluster_chunks(20)
    assert sorted(chunks) == list(range(len(budgets)))
    assert all(sorted(chunks[i]) == list(range(1, b + 1)) for i, b in enumerate(budgets))
    assert summary["cluster"]["workers_lost"], summary["cluster"]
    manifest = json.loads((out / "manifest.json").read_text())
    run = manifest["runs"][-1]
    assert run["exit_code"] == camp.returncode and run["examples"] == 20
    assert run["cluster"]["workers_lost"]
    assert all(f"results/{n}" in manifest["files"] for n in results)


def test_ctrl_c_keeps_finished_chunks_and_a_rerun_is_run_2(
        cluster: tuple[str, list[subprocess.Popen[bytes]]], tmp_path: Path) -> None:
    address, _ = cluster
    out = tmp_path / "camp"
    cmd = [sys.executable, "-m", "ltlreact", "fuzz", str(SPEC), "--examples", "200",
           "--schedules", "finite", "--keep-going", "--cluster", address, "--out", str(out),
           "--json", "--no-progress"]
    camp = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, cwd=ROOT,
                            start_new_session=True)
    try:
        deadline = time.monotonic() + 90
        while time.monotonic() < deadline and camp.poll() is None:
            if (out / "results").is_dir() and len(list((out / "results").glob("*.json"))) >= 8:
                break
            time.sleep(0.05)
        t0 = time.monotonic()
        camp.send_signal(signal.SIGINT)
        stdout, stderr = camp.communicate(timeout=60)
        took = time.monotonic() - t0
    finally:
        _stop([camp])
    assert camp.returncode == 130, stderr.decode()[-2000:]
    assert took < 15, took
    summary = json.loads(stdout)
    assert summary["interrupted"] and 8 <= summary["examples"] < 200
    manifest = json.loads((out / "manifest.json").read_text())
    run = manifest["runs"][-1]
    assert run["interrupted"] and run["exit_code"] == 130
    kept = sorted(p.name for p in (out / "results").glob("r1-*.json"))
    assert len(kept) == summary["examples"]
    assert all(f"results/{n}" in manifest["files"] for n in kept)
    # the same campaign again: run 2, next to run 1's files, on new seeds
    again = subprocess.run([*cmd[:cmd.index("200")], "8", *cmd[cmd.index("200") + 1:]],
                           capture_output=True, cwd=ROOT, timeout=240)
    assert again.returncode in (0, 3), again.stderr.decode()[-2000:]
    manifest = json.loads((out / "manifest.json").read_text())
    assert [r["run"] for r in manifest["runs"]] == [1, 2]
    assert len(list((out / "results").glob("r2-*.json"))) == 8
    assert sorted(p.name for p in (out / "results").glob("r1-*.json")) == kept
