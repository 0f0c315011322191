"""Helpers for the spec and checker tests: a small base spec and error look-up."""

from __future__ import annotations

from pathlib import Path

from ltlreact.checking import CheckResult, check_file
from ltlreact.errors import SpecError

BASE = """\
workspace:
  grid:
    size: [5, 4]
    obstacles: [[2, 2]]
robots:
  r1: {start: [0, 0], motion: 4}
  r2: {start: h, motion: 8, stay_cost: 1}
propositions:
  h: {cells: [[4, 3]], robots: [r2]}
  a: {cells: [[0, 3]], robots: [r1]}
  b: {cells: [[4, 0]], robots: [r1, r2]}
sensors:
  s: true
  t: {initial: false}
queries:
  - {name: q1, when: "s", then: "F a & F b"}
  - {name: q2, when: "!s", then: "F h"}
"""


def pos(text: str, needle: str, nth: int = 0) -> tuple[int, int]:
    """Return the 1-based line and column of the ``nth`` occurrence of ``needle``."""
    start = -1
    for _ in range(nth + 1):
        start = text.index(needle, start + 1)
    line = text.count("\n", 0, start) + 1
    col = start - (text.rfind("\n", 0, start) + 1) + 1
    return line, col


def check_text_file(tmp_path: Path, text: str, name: str = "spec.yaml") -> CheckResult:
    """Write ``text`` to a file under ``tmp_path`` and check it."""
    p = tmp_path / name
    p.write_text(text, encoding="utf-8")
    return check_file(p)


def only_error(result: CheckResult) -> SpecError:
    """Return the single error of an invalid result."""
    assert not result.valid, "expected an invalid spec"
    assert len(result.errors) == 1, [str(e) for e in result.errors]
    return result.errors[0]


def where(e: SpecError) -> tuple[int | None, int | None, str | None]:
    """Return ``(line, column, path)`` of an error."""
    loc = e.location
    assert loc is not None
    return loc.line, loc.column, loc.path
