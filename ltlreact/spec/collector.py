"""Located errors while checking a file: the collector, name suggestions, short values.

Every rule records its errors in a :class:`Collector`, which places them by
key path (``queries[2].then``) through the file's
:class:`~ltlreact.spec.yamlloc.Locations`. :func:`error_json` is the JSON
object of one error in ``ltlreact check --json``.

>>> short("x" * 100)[-5:], short(7)
('xx...', '7')
>>> cell_text((1, 2)), cell_text("dock")
('[1, 2]', "'dock'")
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Any

from ltlreact.errors import SpecError
from ltlreact.spec.fields import short
from ltlreact.spec.yamlloc import KeyPath, Locations

__all__ = ["Collector", "cell_text", "did_you_mean", "error_json", "short"]


@dataclass
class Collector:
    """The errors found so far in one file, and where its keys and values are written."""

    file: str | None
    locs: Locations
    errors: list[SpecError] = field(default_factory=list)

    def err(self, path: KeyPath, message: str, hint: str, *, at_key: bool = False,
            cls: type[SpecError] = SpecError) -> None:
        """Record an error at ``path`` (its key with ``at_key``, else its value)."""
        self.errors.append(cls(message, hint=hint,
                               location=self.locs.location(path, at_key=at_key)))


def did_you_mean(name: str, known: Iterable[str], hint: str = "") -> str:
    """Return ``hint`` led by the names of ``known`` closest to ``name`` (difflib), if any.

    >>> did_you_mean("sensro", ["sensor", "robot"], "sensors are: sensor")
    "did you mean 'sensor'? sensors are: sensor"
    >>> did_you_mean("zz", ["sensor"], "sensors are: sensor")
    'sensors are: sensor'
    """
    close = difflib.get_close_matches(name, sorted(set(known)), n=3, cutoff=0.6)
    if not close:
        return hint
    lead = "did you mean " + " or ".join(repr(c) for c in close) + "?"
    return f"{lead} {hint}" if hint else lead


def cell_text(c: Any) -> str:
    """Return a cell as written in a spec file: ``[x, y]`` or a node name."""
    return f"[{', '.join(map(str, c))}]" if isinstance(c, tuple) else repr(c)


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
