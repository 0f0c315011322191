"""A small text progress bar for fuzzing campaigns (no dependency).

>>> import io
>>> buf = io.StringIO()
>>> bar = ProgressBar(4, stream=buf, width=8)
>>> bar.update({"verdict": "satisfied", "phase": "generate"})
>>> "1/4" in buf.getvalue()
True
"""

from __future__ import annotations

import sys
import time
from typing import Any, TextIO

__all__ = ["ProgressBar"]


class ProgressBar:
    """Redraw ``[#####...] n/total  ok/bad  rate`` on one line of ``stream``."""

    def __init__(self, total: int, *, stream: TextIO | None = None, width: int = 30) -> None:
        self.total = total
        self.stream = stream if stream is not None else sys.stderr
        self.width = width
        self.done = 0
        self.shrink = 0
        self.failed = 0
        self.t0 = time.perf_counter()

    def update(self, rec: dict[str, Any]) -> None:
        """Count one finished example record and redraw."""
        if rec.get("phase") == "shrink":
            self.shrink += 1
        else:
            self.done += 1
        if rec.get("failures"):
            self.failed += 1
        fill = min(self.width, self.width * self.done // max(1, self.total))
        rate = self.done / max(1e-9, time.perf_counter() - self.t0) * 60
        extra = f"  shrinking ({self.shrink} runs)" if self.shrink else ""
        self.stream.write(f"\rfuzz [{'#' * fill}{'.' * (self.width - fill)}] "
                          f"{self.done}/{self.total}  failing {self.failed}  "
                          f"{rate:.0f}/min{extra}")
        self.stream.flush()

    def close(self) -> None:
        """End the bar's line."""
        self.stream.write("\n")
        self.stream.flush()
