"""Campaign directories are append-only and owned; Ctrl-C and SIGKILL lose nothing, leak nothing.

Fault injection with the installed ``ltlreact`` as a subprocess: reruns, unrelated
files, SIGINT at random points (exit 130 within 1 s, the counterexample kept),
SIGKILL of the parent (no worker alive 2 s later), keep-going runs and the
example database.
"""

from __future__ import annotations

import json
import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from ltlreact.errors import LtlreactError
from ltlreact.fuzz import FuzzConfig, run_campaign
from ltlreact.spec import load_event_file, load_spec

ROOT = Path(__file__).resolve().parent.parent
LTLREACT = str(Path(sys.executable).with_name("ltlreact"))
TINY = str(ROOT / "tests" / "data" / "fuzz_tiny.yaml")
#: the closed loop cannot satisfy it: every example fails at once (tests/acceptance/data)
MEET = str(ROOT / "tests" / "acceptance" / "data" / "meet.yaml")


def _manifest(d: Path) -> dict:
    return json.loads((d / "manifest.json").read_text())


def test_a_rerun_adds_to_the_earlier_results(tmp_path: Path) -> None:
    a = run_campaign(FuzzConfig(spec=TINY, out=str(tmp_path), examples=4, seed=1))
    first = sorted(p.name for p in (tmp_path / "results").iterdir())
    b = run_campaign(FuzzConfig(spec=TINY, out=str(tmp_path), examples=4, seed=1))
    after = sorted(p.name for p in (tmp_path / "results").iterdir())
    assert (a.run, b.run) == (1, 2)
    assert set(first) < set(after) and len(after) == 8
    assert all(n.startswith("r1-") for n in first)
    man = _manifest(tmp_path)
    assert [r["run"] for r in man["runs"]] == [1, 2]
    assert all(r["ended"] and r["exit_code"] in (0, 3) for r in man["runs"])
    assert {f"results/{n}" for n in after} <= set(man["files"])
    # run 2 explores new examples (seeds derived from --seed and the run number)
    sched = [json.loads((tmp_path / "results" / n).read_text())["schedule"] for n in after]
    assert sched[:4] != sched[4:]


def test_another_campaign_is_refused_unless_fresh(tmp_path: Path) -> None:
    run_campaign(FuzzConfig(spec=TINY, out=str(tmp_path), examples=2))
    (tmp_path / "results" / "notes.txt").write_text("mine\n")
    with pytest.raises(LtlreactError, match="another campaign.*policy") as info:
        run_campaign(FuzzConfig(spec=TINY, out=str(tmp_path), examples=2, policy="preempt"))
    assert "--fresh" in str(info.value)
    assert len(list((tmp_path / "results").glob("r1-*.json"))) == 2   # nothing touched
    res = run_campaign(FuzzConfig(spec=TINY, out=str(tmp_path), examples=2, policy="preempt",
                                  fresh=True))
    assert res.run == 1
    names = sorted(p.name for p in (tmp_path / "results").iterdir())
    assert "notes.txt" in names and len(names) == 3      # the old run's files are gone, not mine
    assert (tmp_path / "hypothesis").is_dir()            # the database is kept


def test_unrelated_files_in_the_output_folders_survive(tmp_path: Path) -> None:
    for rel in ("results/mine.json", "workers/w0/keep.txt", "notes.md", "hypothesis/x.txt"):
        (tmp_path / rel).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / rel).write_text(rel)
    r = subprocess.run([LTLREACT, "fuzz", MEET, "--out", str(tmp_path), "--examples", "3",
                        "--no-progress"], capture_output=True, text=True, timeout=300)
    assert r.returncode == 1, r.stderr
    r = subprocess.run([LTLREACT, "fuzz", MEET, "--out", str(tmp_path), "--examples", "3",
                        "--no-progress", "--jobs", "2"], capture_output=True, text=True,
                       timeout=300)
    assert r.returncode == 1, r.stderr
    for rel in ("results/mine.json", "workers/w0/keep.txt", "notes.md", "hypothesis/x.txt"):
        assert (tmp_path / rel).read_text() == rel
    man = _manifest(tmp_path)
    assert not {"results/mine.json", "workers/w0/keep.txt", "notes.md"} & set(man["files"])
    on_disk = {p.relative_to(tmp_path).as_posix() for p in tmp_path.rglob("*")
               if p.is_file() and "hypothesis" not in p.parts}
    assert on_disk - set(man["files"]) == {"results/mine.json", "workers/w0/keep.txt",
                                           "notes.md"}


def test_a_file_in_the_way_is_refused_before_work(tmp_path: Path) -> None:
    (tmp_path / "summary.json").write_text("{}\n")
    r = subprocess.run([LTLREACT, "fuzz", TINY, "--out", str(tmp_path), "--examples", "2",
                        "--no-progress", "--fresh"], capture_output=True, text=True,
                       timeout=120)
    assert r.returncode == 2 and "summary.json" in r.stderr and "Traceback" not in r.stderr
    assert (tmp_path / "summary.json").read_text() == "{}\n"
    assert not (tmp_path / "results").exists()


def test_every_failing_example_is_kept_and_replays(tmp_path: Path) -> None:
    res = run_campaign(FuzzConfig(spec=MEET, out=str(tmp_path), examples=6, keep_going=True))
    kept = sorted((tmp_path / "counterexamples").glob("r1-*.yaml"))
    failed = [json.loads(p.read_text()) for p in (tmp_path / "results").glob("r1-*.json")]
    failed = [r for r in failed if r["failures"]]
    assert failed and len(kept) == len(failed) == res.verdicts.get("violated")
    spec = load_spec(MEET)
    for p in kept:
        load_event_file(p, spec)                 # each is a valid event file
    assert (tmp_path / "counterexample.yaml").is_file()


def test_keep_going_saves_its_failures_to_the_database(tmp_path: Path) -> None:
    run_campaign(FuzzConfig(spec=MEET, out=str(tmp_path), examples=4, keep_going=True))
    entries = [p for p in (tmp_path / "hypothesis").rglob("*") if p.is_file()]
    assert entries
    # a rerun (keep-going too) replays them and does not forget them
    run_campaign(FuzzConfig(spec=MEET, out=str(tmp_path), examples=4, keep_going=True))
    assert [p for p in (tmp_path / "hypothesis").rglob("*") if p.is_file()]


def _wait_for(pred, timeout: float) -> bool:  # type: ignore[no-untyped-def]
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if pred():
            return True
        time.sleep(0.02)
    return False


def _sigint_trial(tmp_path: Path, rng: random.Random, jobs: int) -> tuple[int, float]:
    out = tmp_path / f"c{rng.random():.6f}"
    proc = subprocess.Popen([LTLREACT, "fuzz", MEET, "--out", str(out), "--examples", "400",
                             "--keep-going", "--no-progress", "--jobs", str(jobs)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert _wait_for(lambda: any((out / "counterexamples").glob("*.yaml"))
                         if (out / "counterexamples").is_dir() else False, 120)
        time.sleep(rng.uniform(0.0, 1.5))
        t0 = time.monotonic()
        proc.send_signal(signal.SIGINT)
        proc.communicate(timeout=30)
        took = time.monotonic() - t0
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert (out / "counterexample.yaml").is_file()
    load_event_file(out / "counterexample.yaml", load_spec(MEET))
    summary = json.loads((out / "summary.json").read_text())
    assert summary["interrupted"] and summary["counterexample"]
    return proc.returncode, took


def _sigint_trials(tmp_path: Path, n: int) -> None:
    rng = random.Random(22)
    got = [_sigint_trial(tmp_path, rng, jobs=1 + (i % 2)) for i in range(n)]
    print("SIGINT trials (exit code, seconds):", [(c, round(t, 3)) for c, t in got])
    assert all(c == 130 for c, _ in got), got
    assert max(t for _, t in got) < 1.0, got


def test_sigint_is_honoured_within_a_second_and_keeps_the_counterexample(
        tmp_path: Path) -> None:
    _sigint_trials(tmp_path, 3)


@pytest.mark.slow
def test_sigint_at_random_points_twenty_trials(tmp_path: Path) -> None:
    _sigint_trials(tmp_path, 20)


def _children_of(pid: int) -> list[int]:
    out = []
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                stat = (d / "stat").read_text()
            except OSError:
                continue
            fields = stat.rsplit(")", 1)[1].split()
            if int(fields[1]) == pid and fields[0] != "Z":
                out.append(int(d.name))
    return out


def _alive(pid: int) -> bool:
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return False
    return stat.rsplit(")", 1)[1].split()[0] not in ("Z", "X")


@pytest.mark.skipif(not os.path.exists("/proc/self/stat"), reason="needs Linux /proc")
def test_sigkill_of_the_parent_leaves_no_worker(tmp_path: Path) -> None:
    out = tmp_path / "c"
    proc = subprocess.Popen([LTLREACT, "fuzz", TINY, "--out", str(out), "--examples", "400",
                             "--keep-going", "--no-progress", "--jobs", "2"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        assert _wait_for(lambda: len(_children_of(proc.pid)) >= 2, 60)
        assert _wait_for(lambda: (out / "results").is_dir()
                         and any((out / "results").iterdir()), 120)
        workers = _children_of(proc.pid)
        proc.kill()
        proc.wait()
        time.sleep(2)
        left = [w for w in workers if _alive(w)]
        n = len(list((out / "results").iterdir()))
        time.sleep(1)
        assert left == [] and len(list((out / "results").iterdir())) == n
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
        for w in _children_of(proc.pid):
            os.kill(w, signal.SIGKILL)
