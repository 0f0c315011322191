"""Spec files: models, located loading, the fragment checker (docs/spec-format.md).

Public API (others code against these names):

- :func:`load_spec` ``(path) -> Spec``: raise :class:`~ltlreact.errors.SpecErrors`
  holding every located error.
- :func:`check_file` ``(path) -> CheckResult``: never raise for a bad spec;
  ``.valid``, ``.errors``, ``.groups`` (tuples of query names), ``.to_json()``.
- :class:`Spec` (frozen): ``.robots``, ``.propositions``, ``.sensors``,
  ``.queries`` (each :class:`Query` with ``.name``, ``.psi``, ``.phi`` in
  Spot's syntax), ``.environment``, ``.events_path``, ``.source``, ``.sha256``.
- :func:`load_events` ``(path, spec) -> tuple[Event, ...]``.
- :func:`json_schema`: the JSON Schema of the file format.

>>> spec = load_spec("examples/surveillance/spec.yaml")
>>> [q.name for q in spec.queries]
['phi1', 'phi2', 'phi3', 'phi4', 'phi5', 'phi6']
>>> spec.query("phi6").psi, spec.query("phi6").phi
('!b3', 'Fp10')
>>> check_file("examples/surveillance/spec.yaml").groups
(('phi1', 'phi3', 'phi4', 'phi5'), ('phi2', 'phi6'))
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ltlreact.errors import SpecError
from ltlreact.spec.checker import Limits, check_text, load_event_file, load_events, load_spec
from ltlreact.spec.model import (
    Event,
    Proposition,
    Query,
    Robot,
    Sensor,
    Spec,
    SpecFile,
    Workspace,
    json_schema,
)

__all__ = [
    "CheckResult",
    "Event",
    "Limits",
    "Proposition",
    "Query",
    "Robot",
    "Sensor",
    "Spec",
    "SpecFile",
    "Workspace",
    "check_file",
    "error_json",
    "json_schema",
    "load_event_file",
    "load_events",
    "load_spec",
]


def error_json(e: SpecError) -> dict[str, Any]:
    """Return one error as the JSON object of ``ltlreact check --json``."""
    loc = e.location
    return {
        "file": loc.file if loc else None,
        "line": loc.line if loc else None,
        "column": loc.column if loc else None,
        "path": loc.path if loc else None,
        "kind": type(e).__name__,
        "message": e.message,
        "hint": e.hint,
    }


@dataclass(frozen=True)
class CheckResult:
    """The outcome of checking one spec file."""

    file: str
    valid: bool
    errors: tuple[SpecError, ...] = ()
    groups: tuple[tuple[str, ...], ...] = ()
    group_robots: tuple[tuple[str, ...], ...] = ()
    notes: tuple[str, ...] = ()
    spec: Spec | None = field(default=None, repr=False, compare=False)

    def to_json(self) -> dict[str, Any]:
        """Return the JSON object of ``ltlreact check --json`` for this file."""
        return {
            "file": self.file,
            "valid": self.valid,
            "errors": [error_json(e) for e in self.errors],
            "groups": [list(g) for g in self.groups],
            "group_robots": [list(g) for g in self.group_robots],
            "notes": list(self.notes),
        }


def check_file(path: str | Path, *, limits: Limits | None = None,
               product: bool = True) -> CheckResult:
    """Check the spec file ``path``; return every located error, or the groups.

    Never raises for a bad or unreadable spec (only when Spot is missing).
    """
    from ltlreact.grouping import create_groups
    from ltlreact.spec.checker import _digest, _read

    lim = limits or Limits()
    p = Path(path)
    try:
        text, data = _read(p, lim)
    except SpecError as exc:
        return CheckResult(file=str(p), valid=False, errors=(exc,))
    spec, errors, notes = check_text(text, file=str(p), limits=lim, sha256=_digest(data),
                                     product=product)
    if spec is None:
        return CheckResult(file=str(p), valid=False, errors=tuple(errors), notes=tuple(notes))
    groups = create_groups(spec)
    return CheckResult(file=str(p), valid=True, groups=tuple(g.queries for g in groups),
                       group_robots=tuple(g.robots for g in groups), notes=tuple(notes),
                       spec=spec)
