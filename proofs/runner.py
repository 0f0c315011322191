"""Run the checks behind Theorem III.3 (docs/theory.md) by name.

>>> names()
('fragment', 'reduction', 'grouping', 'protocol')
>>> [r.status for r in run(["fragment"], quick=True)]
['pass']
"""

from __future__ import annotations

import platform
import time
from collections.abc import Callable, Iterable
from typing import Any

from proofs import _spot
from proofs._result import FAIL, CheckResult, Step
from proofs.fragment import check_fragment
from proofs.grouping import check_grouping
from proofs.protocol import check_protocol, spin_version
from proofs.reduction import check_reduction

__all__ = ["CHECKS", "names", "run", "environment"]

#: Every check, in the order of docs/theory.md: name -> (title, function(quick=...)).
CHECKS: dict[str, tuple[str, Callable[..., CheckResult]]] = {
    "fragment": ("1. fragment lemma", check_fragment),
    "reduction": ("2. reduction lemma", check_reduction),
    "grouping": ("3. grouping lemma", check_grouping),
    "protocol": ("4. manager protocol (Spin)", check_protocol),
}


def names() -> tuple[str, ...]:
    """Return the names of the checks, in order."""
    return tuple(CHECKS)


def run(selected: Iterable[str] | None = None, *, quick: bool = False) -> list[CheckResult]:
    """Run the checks named in ``selected`` (default: all) and return their results.

    A check that raises is a failed result naming the exception, so one broken
    check never hides the others.
    """
    chosen = list(selected) if selected else list(CHECKS)
    unknown = [n for n in chosen if n not in CHECKS]
    if unknown:
        raise KeyError(f"unknown checks {unknown}; known: {', '.join(CHECKS)}")
    results = []
    for name in chosen:
        title, fn = CHECKS[name]
        start = time.perf_counter()
        try:
            results.append(fn(quick=quick))
        except Exception as exc:  # noqa: BLE001 - reported as a failed check
            step = Step("crash", FAIL, f"{type(exc).__name__}: {exc}")
            results.append(CheckResult.of(name, title, [step], time.perf_counter() - start))
    return results


def environment() -> dict[str, Any]:
    """Return the versions and machine the checks ran with."""
    try:
        spot_v: str | None = _spot.version()
    except Exception:  # noqa: BLE001 - reported as missing
        spot_v = None
    return {"python": platform.python_version(), "spot": spot_v, "spin": spin_version(),
            "machine": platform.machine(), "system": platform.system()}
