"""Output piped into ``head`` (or a reader that reads nothing) ends quietly (docs/cli.md).

Each pipeline runs under ``bash -c`` without ``pipefail``; the ltlreact side's stderr goes
to a file, and ``${PIPESTATUS[0]}`` (its exit code) to another. A closed pipe must end
the command with no traceback and no ``BrokenPipeError`` (and, docs/cli.md: "exit 0 for
the part it printed"). ``| true`` closes the pipe before the first write, so the write
always meets a closed pipe; ``| head -N`` is what users type.
"""

from __future__ import annotations

import shlex
import sys
from pathlib import Path

import pytest

from acceptance.accept_lib import BY_ID, LTLREACT, SURVEILLANCE, WAREHOUSE, bash, show


@pytest.fixture(scope="module")
def trace(runner) -> Path:
    """The trace of the surveillance ``run`` under ``wait`` (shared with test_examples)."""
    proc = runner.run(BY_ID["surveillance"], "wait")
    path = runner.run_dir(BY_ID["surveillance"], "wait", "text") / "trace.jsonl"
    assert path.is_file(), show(proc)
    return path


def piped(cmd: list[object], reader: str, tmp: Path, cwd: Path, timeout: float = 180):
    """Run ``CMD 2>err | READER``; return (bash process, the command's stderr, its code)."""
    err, rc = tmp / "err.txt", tmp / "rc.txt"
    line = " ".join(shlex.quote(str(c)) for c in cmd)
    proc = bash(f"{line} 2>{shlex.quote(str(err))} | {reader}; "
                f"echo ${{PIPESTATUS[0]}} > {shlex.quote(str(rc))}", cwd=cwd, timeout=timeout)
    return proc, err.read_text(), int(rc.read_text())


def _quiet(proc, err: str, code: int, lines: int | None) -> None:
    where = show(proc) + f"\n--- stderr of the piped command\n{err[-3000:]}\nits exit {code}"
    assert "Traceback" not in err, "traceback on a closed pipe" + where
    assert "BrokenPipeError" not in err and "Broken pipe" not in err, where
    assert "Exception ignored" not in err, where
    assert code == 0, "a closed pipe must end the command with exit 0" + where
    if lines is not None:
        assert len(proc.stdout.splitlines()) == lines, where


def _commands(trace: Path, tmp: Path) -> dict[str, list[object]]:
    return {
        "run": [LTLREACT, "run", SURVEILLANCE, "--out", tmp / "run"],
        "bench-list": [LTLREACT, "bench", "--list"],
        "check": [LTLREACT, "check"],
        "check-json": [LTLREACT, "check", SURVEILLANCE, WAREHOUSE, "--json"],
        "plan-json": [LTLREACT, "plan", WAREHOUSE, "--json"],
        "python-m-monitors": [sys.executable, "-m", "monitors", trace, "--spec", SURVEILLANCE],
        "monitor": [LTLREACT, "monitor", trace, "--spec", SURVEILLANCE],
        "monitor-json": [LTLREACT, "monitor", trace, "--spec", SURVEILLANCE, "--json"],
    }


HEAD = {"run": 3, "bench-list": 2, "check": 1, "check-json": 1, "plan-json": 1,
        "python-m-monitors": 1, "monitor": 1, "monitor-json": 1}


@pytest.mark.parametrize("name", list(HEAD))
def test_head_ends_quietly(name: str, trace: Path, tmp_path: Path, elsewhere: Path) -> None:
    cmd = _commands(trace, tmp_path)[name]
    proc, err, code = piped(cmd, f"head -{HEAD[name]}", tmp_path, elsewhere)
    _quiet(proc, err, code, HEAD[name])


@pytest.mark.parametrize("name", ["check", "plan-json", "python-m-monitors", "monitor-json",
                                  "bench-list", "run"])
def test_a_reader_that_reads_nothing(name: str, trace: Path, tmp_path: Path,
                                     elsewhere: Path) -> None:
    cmd = _commands(trace, tmp_path)[name]
    proc, err, code = piped(cmd, "true", tmp_path, elsewhere)
    _quiet(proc, err, code, 0)
