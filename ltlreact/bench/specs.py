"""Load the Table III scenario specs (examples/scalability/) for the benchmarks.

The specs are loaded and checked as ``ltlreact check`` does (the checker
decides the GF-patrol queries without building their exponential automata).
Loading is never timed by a benchmark.

>>> spec = load_row("ws20_4+1")
>>> len(spec.robots), len(spec.queries)
(5, 14)
"""

from __future__ import annotations

import functools
from pathlib import Path
from typing import Any

from ltlreact.errors import LtlreactError
from ltlreact.scenarios import row as _row

__all__ = ["scenario_path", "load_row"]


def scenario_path(name: str, root: str | Path | None = None) -> Path:
    """Return the file of Table III row ``name`` in ``examples/scalability/``."""
    _row(name)  # raises for an unknown row
    base = Path(root) if root is not None else Path(__file__).resolve().parent.parent.parent
    path = base / "examples" / "scalability" / f"{name}.yaml"
    if not path.is_file():
        raise LtlreactError(f"{path} does not exist",
                            hint="regenerate it with ltlreact.scenarios.write_scenarios")
    return path


@functools.lru_cache(maxsize=16)
def load_row(name: str, root: str | None = None) -> Any:
    """Return the checked spec of Table III row ``name`` (cached)."""
    from ltlreact.spec import load_spec

    return load_spec(scenario_path(name, root))
