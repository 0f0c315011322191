"""``ltlreact bench --cluster`` (issue 16): a tiny benchmark's cases on a LocalCluster of 2 workers.

The result file must be the serial run's format, its records in case order,
every case accounted for (a failing case is an ``error`` record, as it is
serially), and the cases must really have run in the cluster's worker
processes, not in the test's.
"""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path

import pytest

from ltlreact.bench import run_suite
from ltlreact.cli.main import main

pytest.importorskip("distributed")

ROOT = Path(__file__).resolve().parent.parent

TINY = '''
import os
import time

from ltlreact.bench import Case

NAME = "tiny"
DESCRIPTION = "a tiny benchmark for the cluster test"


def cases(quick):
    return [Case(f"c{i}", {"i": i}, seed=100 + i) for i in range(6)]


def run_case(case, ctx):
    i = case.params["i"]
    if i == 4:
        raise ValueError("case four fails")
    time.sleep(0.2 * (5 - i))          # later cases finish first: records are re-ordered
    return {"square": i * i, "seed": case.seed, "pid": os.getpid()}


def summarize(records, quick):
    return {"squares": [r["result"]["square"] for r in records]}
'''


@pytest.fixture
def tiny_dir(tmp_path: Path) -> Path:
    d = tmp_path / "benchmarks"
    d.mkdir()
    shutil.copy(ROOT / "benchmarks" / "_machine.py", d / "_machine.py")
    (d / "tiny.py").write_text(TINY, encoding="utf-8")
    return d


def test_bench_cases_run_on_a_local_cluster_of_two_workers(tiny_dir: Path,
                                                           tmp_path: Path) -> None:
    [serial] = run_suite(["tiny"], tmp_path / "serial", bench_dir=tiny_dir)
    [path] = run_suite(["tiny"], tmp_path / "cluster", bench_dir=tiny_dir, cluster="local",
                       jobs=2)
    doc, ref = json.loads(path.read_text()), json.loads(serial.read_text())
    # the same format: every key of the serial file, plus the cluster's record
    assert set(doc) - set(ref) == {"cluster"} and set(ref) <= set(doc)
    assert doc["status"] == ref["status"] == "errors" and doc["errors"] == 1
    assert [c["id"] for c in doc["cases"]] == [f"c{i}" for i in range(6)]
    for got, want in zip(doc["cases"], ref["cases"], strict=True):
        assert got["status"] == want["status"] and got["seed"] == want["seed"]
        assert {k: v for k, v in got.get("result", {}).items() if k != "pid"} == \
               {k: v for k, v in want.get("result", {}).items() if k != "pid"}
        assert set(got) - set(want) == {"worker"}
    assert doc["cases"][4]["error"] == "ValueError: case four fails"
    assert doc["summary"] == ref["summary"] == {"squares": [0, 1, 4, 9, 25]}
    pids = {c["result"]["pid"] for c in doc["cases"] if c["status"] == "ok"}
    assert os.getpid() not in pids and 1 <= len(pids) <= 2
    assert doc["cluster"]["address"] == "local" and len(doc["cluster"]["workers"]) == len(pids)


def test_bench_cli_refuses_jobs_without_a_local_cluster(tiny_dir: Path, tmp_path: Path,
                                                        capsys: pytest.CaptureFixture[str]
                                                        ) -> None:
    code = main(["bench", "tiny", "--bench-dir", str(tiny_dir), "--out", str(tmp_path / "o"),
                 "--jobs", "3"])
    assert code == 2 and "--cluster local" in capsys.readouterr().err


@pytest.mark.slow      # the client's 10 s connection timeout
def test_bench_cli_names_an_unreachable_scheduler(tiny_dir: Path, tmp_path: Path,
                                                  capsys: pytest.CaptureFixture[str]) -> None:
    code = main(["bench", "tiny", "--bench-dir", str(tiny_dir), "--out", str(tmp_path / "o"),
                 "--no-progress", "--cluster", "tcp://127.0.0.1:9"])
    err = capsys.readouterr().err
    assert code == 2 and "cannot reach the Dask scheduler at tcp://127.0.0.1:9" in err
    assert "Traceback" not in err
