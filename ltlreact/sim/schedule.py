"""Event schedules for the closed loop: finite, or periodic (repeating forever).

A finite schedule is a list of timed events, after which the environment stays
still. A periodic schedule also has ``repeat = (start, period)``: the events
of steps ``start <= t < start + period`` happen again at ``t + k * period`` for
every ``k >= 1``, forever. After ``start`` the closed loop is then a
deterministic finite-state system driven by the step's phase
``(t - start) mod period``, so its trace is still a lasso and the monitor's
verdict stays exact (docs/closed-loop.md, "Lasso detection").

>>> s = Schedule((TimedEvent(2, set=(("b3", False),)),), repeat=(0, 5))
>>> [e.step for e in s.at(7)], s.at(8), s.detect_from
([7], (), 0)
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ltlreact.errors import LtlreactError
from ltlreact.sim.environment import TimedEvent, as_timed_events

__all__ = ["Schedule", "load_schedule"]


@dataclass(frozen=True)
class Schedule:
    """Timed events, optionally repeated with ``repeat = (start, period)``."""

    events: tuple[TimedEvent, ...] = ()
    repeat: tuple[int, int] | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "events", as_timed_events(self.events))
        steps = [e.step for e in self.events]
        if len(set(steps)) != len(steps):
            raise LtlreactError(f"two events at one step in {steps}",
                                hint="merge the events of one step into one")
        if self.repeat is not None:
            start, period = self.repeat
            if isinstance(start, bool) or isinstance(period, bool) or start < 0 or period < 1:
                raise LtlreactError(f"repeat={self.repeat!r} is invalid",
                                    hint="pass (start >= 0, period >= 1)")
            late = [s for s in steps if s >= start + period]
            if late:
                raise LtlreactError(
                    f"events at steps {late} come after the first period "
                    f"[{start}, {start + period}) of the repeat",
                    hint="list the prefix and one period only; the period repeats itself")
            object.__setattr__(self, "repeat", (int(start), int(period)))

    @property
    def periodic(self) -> bool:
        """Return whether the schedule repeats forever."""
        return self.repeat is not None

    @property
    def detect_from(self) -> int:
        """Return the first step from which the loop's state may be hashed for a lasso."""
        if self.repeat is not None:
            return self.repeat[0]
        return self.events[-1].step + 1 if self.events else 0

    def phase(self, t: int) -> int:
        """Return the step's phase in the period (0 for a finite schedule)."""
        if self.repeat is None or t < self.repeat[0]:
            return 0
        return (t - self.repeat[0]) % self.repeat[1]

    def at(self, t: int) -> tuple[TimedEvent, ...]:
        """Return the events of step ``t`` (a repeated event carries step ``t``)."""
        src = t
        if self.repeat is not None and t >= self.repeat[0] + self.repeat[1]:
            start, period = self.repeat
            src = start + (t - start) % period
        out = tuple(e for e in self.events if e.step == src)
        if src != t:
            out = tuple(TimedEvent(step=t, set=e.set, location=e.location) for e in out)
        return out

    def to_json(self) -> dict[str, Any]:
        """Return the schedule as an event file's content (``events`` and ``repeat``)."""
        out: dict[str, Any] = {"events": [e.to_json() for e in self.events]}
        if self.repeat is not None:
            out["repeat"] = {"start": self.repeat[0], "period": self.repeat[1]}
        return out


def load_schedule(path: str | Path, spec: Any) -> Schedule:
    """Return the schedule of the event file ``path`` of ``spec`` (periodic when it repeats)."""
    from ltlreact.spec import load_event_file

    ef = load_event_file(path, spec)
    repeat = None if ef.repeat is None else (ef.repeat.start, ef.repeat.period)
    return Schedule(as_timed_events(ef.events), repeat=repeat)
