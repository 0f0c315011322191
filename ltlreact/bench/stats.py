"""Summary statistics of benchmark samples.

>>> mean_sd([1.0, 2.0, 3.0])
{'mean': 2.0, 'sd': 1.0, 'n': 3}
>>> mean_sd([])
{'mean': None, 'sd': None, 'n': 0}
"""

from __future__ import annotations

import statistics
from collections.abc import Iterable

__all__ = ["mean_sd"]


def mean_sd(values: Iterable[float | int | None], digits: int = 6
            ) -> dict[str, float | int | None]:
    """Return the mean, sample standard deviation (0 for one value) and count, rounded."""
    xs = [float(v) for v in values if v is not None]
    if not xs:
        return {"mean": None, "sd": None, "n": 0}
    sd = statistics.stdev(xs) if len(xs) > 1 else 0.0
    return {"mean": round(statistics.fmean(xs), digits), "sd": round(sd, digits), "n": len(xs)}
