"""The example specs the checks run on, and an evaluator for ``psi`` independent of ltlreact's.

>>> holds("(b1 & b2) | ((b1 | b2) & !intrusion)", {"b1"})
True
>>> holds("b1 -> intrusion", {"b1"})
False
"""

from __future__ import annotations

import random
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from proofs import _spot

__all__ = ["ROOT", "EXAMPLES", "example_paths", "holds", "valuations"]

ROOT = Path(__file__).resolve().parents[1]
#: The paper's two case studies.
EXAMPLES = ("examples/surveillance/spec.yaml", "examples/warehouse/spec.yaml")


def example_paths() -> tuple[Path, ...]:
    """Return the example specs that exist in this checkout."""
    return tuple(ROOT / p for p in EXAMPLES if (ROOT / p).exists())


def holds(psi: str, true_atoms: set[str] | frozenset[str]) -> bool:
    """Return whether the Boolean formula ``psi`` holds when exactly ``true_atoms`` hold."""
    spot = _spot.spot

    def ev(f: Any) -> bool:
        k = f.kind()
        if k == spot.op_tt:
            return True
        if k == spot.op_ff:
            return False
        if k == spot.op_ap:
            return str(f.ap_name()) in true_atoms
        args = [ev(f[i]) for i in range(f.size())]
        if k == spot.op_Not:
            return not args[0]
        if k == spot.op_And:
            return all(args)
        if k == spot.op_Or:
            return any(args)
        if k == spot.op_Implies:
            return (not args[0]) or args[1]
        if k == spot.op_Equiv:
            return args[0] == args[1]
        if k == spot.op_Xor:
            return args[0] != args[1]
        raise ValueError(f"{psi!r} is not Boolean: operator {f.kindstr()}")

    return ev(_spot.formula(psi))


def valuations(sensors: list[str], limit: int, seed: int) -> Iterator[dict[str, bool]]:
    """Yield every valuation of ``sensors``, or ``limit`` distinct ones drawn with ``seed``."""
    n = len(sensors)
    total = 1 << n
    if total <= limit:
        codes: list[int] = list(range(total))
    else:
        codes = sorted(random.Random(seed).sample(range(total), limit))
    for code in codes:
        yield {s: bool(code >> i & 1) for i, s in enumerate(sensors)}
