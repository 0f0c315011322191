"""Load the Table III scenario specs (examples/scalability/) for the benchmarks.

The checker tests every query's ``phi`` for satisfiability by translating
it alone; for ``F u1 & .. & F u16`` (the UAV patrol of the 40x40 rows) that
automaton has 2^16 states and the check times out, so the spec would not
load. :func:`load_row` loads it with that one test answered by Spot's
satisfiability check of ``FG(phi)`` instead (``phi`` is pure liveness here,
so both tests agree, and Spot simplifies ``FG(F a & F b)`` to ``GF a & GF
b``); every other check runs as in ``ltlreact check``. Loading is never
timed by a benchmark.

>>> spec = load_row("ws20_4+1")
>>> len(spec.robots), len(spec.queries)
(5, 14)
"""

from __future__ import annotations

import contextlib
import functools
import threading
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from ltlreact.errors import LtlreactError
from ltlreact.scenarios import row as _row

__all__ = ["scenario_path", "load_row"]

_LOCK = threading.Lock()


def scenario_path(name: str, root: str | Path | None = None) -> Path:
    """Return the file of Table III row ``name`` in ``examples/scalability/``."""
    _row(name)  # raises for an unknown row
    base = Path(root) if root is not None else Path(__file__).resolve().parent.parent.parent
    path = base / "examples" / "scalability" / f"{name}.yaml"
    if not path.is_file():
        raise LtlreactError(f"{path} does not exist",
                            hint="regenerate it with ltlreact.scenarios.write_scenarios")
    return path


@contextlib.contextmanager
def _liveness_satisfiability() -> Iterator[None]:
    from ltlreact.logic import spot_adapter
    from ltlreact.spec import checker

    with _LOCK:
        original = checker._buchi_empty
        checker._buchi_empty = lambda text, lim: not spot_adapter.is_satisfiable(f"FG({text})")
        try:
            yield
        finally:
            checker._buchi_empty = original


@functools.lru_cache(maxsize=16)
def load_row(name: str, root: str | None = None) -> Any:
    """Return the checked spec of Table III row ``name`` (cached; see the module docstring)."""
    from ltlreact.spec import load_spec

    path = scenario_path(name, root)
    with _liveness_satisfiability():
        return load_spec(path)
