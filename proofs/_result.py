"""Results of the machine checks: one :class:`CheckResult` per check.

A check is a function returning a :class:`CheckResult`; it is built from
:class:`Step` records, one per sub-claim, each ``pass``, ``fail`` or
``skip`` (with the reason). A check passes when no step failed and at least
one step passed: a check whose every step skipped has not checked anything.

>>> r = CheckResult.of("demo", "a demo", [Step("x", PASS, "ok"), Step("y", SKIP, "no data")], 0.1)
>>> r.status, r.ok
('pass', True)
>>> CheckResult.of("demo", "a demo", [Step("y", SKIP, "no data")], 0.1).status
'fail'
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

__all__ = ["PASS", "FAIL", "SKIP", "Step", "CheckResult", "run_step"]

PASS = "pass"
FAIL = "fail"
SKIP = "skip"
_STATUSES = (PASS, FAIL, SKIP)


@dataclass(frozen=True)
class Step:
    """One sub-claim of a check: its name, its status and what was seen."""

    name: str
    status: str
    detail: str = ""
    seconds: float = 0.0

    def __post_init__(self) -> None:
        if self.status not in _STATUSES:
            raise ValueError(f"step {self.name!r}: status {self.status!r} is not one of "
                             f"{', '.join(_STATUSES)}")

    def to_json(self) -> dict[str, object]:
        """Return the step as a JSON-ready mapping."""
        return {"name": self.name, "status": self.status, "detail": self.detail,
                "seconds": round(self.seconds, 3)}


@dataclass(frozen=True)
class CheckResult:
    """The outcome of one check: every step, the overall status and the time."""

    name: str
    title: str
    status: str
    steps: tuple[Step, ...] = field(default=())
    seconds: float = 0.0

    def __post_init__(self) -> None:
        if self.status not in (PASS, FAIL):
            raise ValueError(f"check {self.name!r}: status {self.status!r} is not pass or fail")
        if self.status == PASS and (not any(s.status == PASS for s in self.steps)
                                    or any(s.status == FAIL for s in self.steps)):
            raise ValueError(f"check {self.name!r}: 'pass' needs a passed step and no failed one")

    @classmethod
    def of(cls, name: str, title: str, steps: Sequence[Step], seconds: float) -> CheckResult:
        """Return the result whose status follows from ``steps``."""
        if any(s.status == FAIL for s in steps):
            status = FAIL
        elif any(s.status == PASS for s in steps):
            status = PASS
        else:
            status = FAIL
            steps = (*steps, Step("nothing-checked", FAIL,
                                  "every step skipped: the check established nothing"))
        return cls(name=name, title=title, status=status, steps=tuple(steps), seconds=seconds)

    @property
    def ok(self) -> bool:
        """Return whether the check passed."""
        return self.status == PASS

    def failures(self) -> tuple[Step, ...]:
        """Return the failed steps."""
        return tuple(s for s in self.steps if s.status == FAIL)

    def step(self, name: str) -> Step:
        """Return the step called ``name``."""
        for s in self.steps:
            if s.name == name:
                return s
        raise KeyError(f"check {self.name}: no step {name!r} "
                       f"(steps: {', '.join(s.name for s in self.steps)})")

    def to_json(self) -> dict[str, object]:
        """Return the result as a JSON-ready mapping."""
        return {"name": self.name, "title": self.title, "status": self.status,
                "seconds": round(self.seconds, 3), "steps": [s.to_json() for s in self.steps]}


def run_step(name: str, body: Callable[[], tuple[str, str]]) -> Step:
    """Run ``body`` (returning ``(status, detail)``) as a timed step.

    An exception inside ``body`` is a failed step that names the exception: a
    check that crashes has not passed.

    >>> run_step("boom", lambda: 1 / 0).status
    'fail'
    """
    start = time.perf_counter()
    try:
        status, detail = body()
    except Exception as exc:  # noqa: BLE001 - any crash is a failed claim, reported
        status, detail = FAIL, f"{type(exc).__name__}: {exc}"
    return Step(name, status, detail, time.perf_counter() - start)
