"""The package is linted (ruff) and type-checked (mypy) as part of the suite."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent


def _tool(name: str) -> str:
    exe = BIN / name
    if exe.exists():
        return str(exe)
    found = shutil.which(name)
    if found is None:
        pytest.fail(f"{name} is not installed; run scripts/setup.sh (it installs the dev extras)")
    return found


def test_ruff_is_clean() -> None:
    targets = [p for p in ("ltlreact", "monitors", "proofs", "tests", "benchmarks")
               if (ROOT / p).exists()]
    res = subprocess.run([_tool("ruff"), "check", *targets], cwd=ROOT,
                         capture_output=True, text=True)
    assert res.returncode == 0, res.stdout + res.stderr


def test_mypy_is_clean() -> None:
    res = subprocess.run([_tool("mypy")], cwd=ROOT, capture_output=True, text=True)
    assert res.returncode == 0, res.stdout + res.stderr
