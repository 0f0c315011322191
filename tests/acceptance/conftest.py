"""Acceptance suite: the installed ``ltlreact`` run as a user runs it.

The helpers (the executable finder, ``cli``, ``monitors_cli``, ``bash``, the
example cases and the :class:`~accept_lib.Runner`) live in ``accept_lib.py``,
a module the tests import (two ``conftest`` modules, tests/ and
tests/acceptance/, cannot both be imported by that name); this file holds the
fixtures: ``runner`` (session-scoped: each ``run``/``simulate`` of an example
is done once, in two background threads started with the session) and
``elsewhere`` (an empty working directory outside the repository).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import pytest

from acceptance.accept_lib import CASES, Case, Runner

_RUNNER: Runner | None = None


def _selected_cases(items: Sequence[pytest.Item]) -> list[Case]:
    """The cases the selected tests read through the ``runner`` (in CASES order)."""
    wanted: set[str] = set()
    for item in items:
        if "runner" not in getattr(item, "fixturenames", ()):
            continue
        spec = getattr(item, "callspec", None)
        case = spec.params.get("case") if spec is not None else None
        if isinstance(case, Case):
            wanted.add(case.id)
    return [c for c in CASES if c.id in wanted]


@pytest.fixture(scope="session")
def runner(request: pytest.FixtureRequest,
           tmp_path_factory: pytest.TempPathFactory) -> Any:
    global _RUNNER
    r = _RUNNER = Runner(tmp_path_factory.mktemp("acceptance-runs"))
    for case in _selected_cases(request.session.items):
        r.prefetch(case)
    yield r
    r.close()


@pytest.fixture(scope="session", autouse=True)
def _start_runner_early(request: pytest.FixtureRequest) -> None:
    """Start the background runs at the session's first acceptance test."""
    if any("runner" in getattr(i, "fixturenames", ()) for i in request.session.items):
        request.getfixturevalue("runner")


@pytest.fixture()
def elsewhere(tmp_path: Path) -> Path:
    """An empty working directory outside the repository."""
    d = tmp_path / "elsewhere"
    d.mkdir()
    return d


def pytest_terminal_summary(terminalreporter: Any, exitstatus: int, config: pytest.Config) -> None:
    """With ``-v``: the wall time of every shared example command (two run at a time)."""
    if _RUNNER is None or not _RUNNER.times or config.option.verbose < 1:
        return
    tr = terminalreporter
    tr.section("acceptance: example commands (wall s, exit code; two at a time)")
    for label, secs, code in sorted(_RUNNER.times):
        tr.write_line(f"{secs:8.1f}  exit {code:>7}  {label}")
