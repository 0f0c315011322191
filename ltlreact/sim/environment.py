"""Sensors and environment: the paper's environment assumption, step by step.

Singh & Saha (Sec. II-A3) assume that a sensor that changed stays changed
until the robots respond. A sensor with a rule in the spec's ``environment``
section leaves its ``normal`` value by an event and returns to it only when
its ``response`` is complete: the response steps in order, each "some robot
of ``robots`` makes ``prop`` true for ``stay`` consecutive steps". The
response is read from the robots' cells of step ``t`` and the sensor is back
to normal at step ``t + 1``. An event that sets a sensor back to normal
before its response is complete breaks the assumption: it is applied and
logged as ``assumption-broken`` (never an error).

:class:`RandomSchedule` draws events online from a seeded generator, only
ones the assumption allows (a normal sensor leaves normal; an intruder
appears at an entry and moves to a neighbouring cell; once its sensor is back
to normal it is lost, and the next one appears at an entry), up to a last step.

Locations (docs/spec-format.md, ``location``; the monitor reads them the same
way): a location *appears* (null -> cell) only at an entry, *moves* (cell ->
cell) only within ``moves``, whatever the sensor's value, and may be *lost*
(cell -> null) at any time.
"""

from __future__ import annotations

import random
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from ltlreact.errors import LtlreactError
from ltlreact.problem import Problem
from ltlreact.ts import Node

__all__ = ["TimedEvent", "Environment", "RandomSchedule", "as_timed_events", "check_rates",
           "MOVE_RATE"]

#: The probability per step that a random schedule's intruder moves.
MOVE_RATE = 0.2


def check_rates(rate: float, move_rate: float = MOVE_RATE) -> None:
    """Raise unless a random schedule's ``rate`` and ``move_rate`` are probabilities."""
    if not isinstance(rate, (int, float)) or not isinstance(move_rate, (int, float)) \
            or not 0.0 <= rate <= 1.0 or not 0.0 <= move_rate <= 1.0:
        raise LtlreactError(f"rate={rate}, move_rate={move_rate} are invalid",
                            hint="pass probabilities in [0, 1]")


@dataclass(frozen=True)
class TimedEvent:
    """Sensor values and locations set at ``step``."""

    step: int
    set: tuple[tuple[str, bool], ...] = ()
    location: tuple[tuple[str, Node | None], ...] = ()

    def to_json(self) -> dict[str, Any]:
        """Return the event as it would appear in an event file."""
        out: dict[str, Any] = {"step": self.step}
        if self.set:
            out["set"] = dict(self.set)
        if self.location:
            out["location"] = {s: (list(v) if isinstance(v, tuple) else v)
                               for s, v in self.location}
        return out


def as_timed_events(events: Any) -> tuple[TimedEvent, ...]:
    """Return ``events`` (spec ``Event`` models, dicts or :class:`TimedEvent`) sorted by step."""
    out = []
    for ev in events:
        if isinstance(ev, TimedEvent):
            out.append(ev)
            continue
        data = ev if isinstance(ev, Mapping) else dict(
            step=ev.step, set=ev.set, location=ev.location)
        loc = {s: (tuple(v) if isinstance(v, list) else v)
               for s, v in (data.get("location") or {}).items()}
        out.append(TimedEvent(step=int(data["step"]), set=tuple(sorted((data.get("set") or {})
                                                                     .items())),
                              location=tuple(sorted(loc.items()))))
    return tuple(sorted(out, key=lambda e: e.step))


def _show(c: Node | None) -> str:
    return str(list(c)) if isinstance(c, tuple) else str(c)


def _diagonal(a: Node, b: Node, moves: int) -> bool:
    if moves not in (8, 26) or not isinstance(a, tuple) or not isinstance(b, tuple):
        return False
    return max(abs(x - y) for x, y in zip(a, b, strict=False)) <= 1


class Environment:
    """The sensor values, locations and response progress of one run."""

    def __init__(self, problem: Problem) -> None:
        self.problem = problem
        self.values: dict[str, bool] = dict(problem.sensors)
        self.locations: dict[str, Node | None] = dict(problem.locations)
        # sensor -> (response step index, consecutive steps held, step it changed)
        self.progress: dict[str, tuple[int, int, int]] = {}
        self.resets: tuple[str, ...] = ()
        self.log: list[dict[str, Any]] = []
        for s, rule in problem.environment.items():
            if self.values[s] != rule.normal:
                self.progress[s] = (0, 0, 0)

    def begin(self, t: int) -> None:
        """Return the sensors whose response completed at ``t - 1`` to normal."""
        for s in self.resets:
            self.values[s] = self.problem.environment[s].normal
            self.log.append({"step": t, "type": "response-complete", "sensor": s,
                             "value": self.values[s],
                             "response_steps": t - self.progress[s][2]})
            del self.progress[s]
        self.resets = ()

    def apply(self, t: int, event: TimedEvent, *, origin: str = "events") -> None:
        """Apply one event at step ``t`` and log it (and any broken assumption)."""
        rec: dict[str, Any] = {"step": t, "type": "event", "origin": origin, **event.to_json()}
        rec["step"] = t
        broken = []
        for s, v in event.set:
            if s not in self.values:
                raise LtlreactError(f"event at step {t} sets unknown sensor {s!r}",
                                    hint="use the spec's sensor names")
            rule = self.problem.environment.get(s)
            if v == self.values[s]:
                continue
            self.values[s] = v
            if rule is None:
                continue
            if v != rule.normal:
                self.progress[s] = (0, 0, t)
            elif s in self.progress:
                j = self.progress.pop(s)[0]
                broken.append({"sensor": s, "why": f"set back to {v} before its response was "
                                                   f"complete (step {j + 1} of "
                                                   f"{len(rule.response)} pending)"})
                self.resets = tuple(x for x in self.resets if x != s)
        for s, loc in event.location:
            if s not in self.locations:
                raise LtlreactError(f"event at step {t} gives a location to sensor {s!r}, "
                                    "which has none", hint="give locations to located sensors")
            rule = self.problem.environment.get(s)
            before = self.locations[s]
            self.locations[s] = loc
            if rule is None or not rule.entries or loc is None:
                continue
            if before is None:
                if loc not in rule.entries:
                    broken.append({"sensor": s, "why": f"appears at {_show(loc)}, which is not "
                                                       "an entry"})
            elif rule.moves and loc != before and loc not in self.problem.neighbours.get(
                    before, ()) and not _diagonal(before, loc, rule.moves):
                broken.append({"sensor": s, "why": f"moves from {_show(before)} to "
                                                   f"{_show(loc)}, more than one move"})
        self.log.append(rec)
        for b in broken:
            self.log.append({"step": t, "type": "assumption-broken", **b})

    def respond(self, t: int, cells: Mapping[str, Node]) -> None:
        """Advance every pending response with the robots' cells of step ``t``."""
        resets = []
        for s, (j, held, since) in sorted(self.progress.items()):
            rule = self.problem.environment[s]
            if not rule.response:
                continue
            step = rule.response[j]
            if self.problem.holds(step.prop, step.robots, cells, self.locations):
                held += 1
            else:
                held = 0
            if held >= step.stay:
                j, held = j + 1, 0
                self.log.append({"step": t, "type": "response-step", "sensor": s,
                                 "done": j, "of": len(rule.response), "prop": step.prop})
            if j >= len(rule.response):
                resets.append(s)
            self.progress[s] = (j, held, since)
        self.resets = tuple(resets)

    def snapshot(self, t: int) -> tuple[Any, ...]:
        """Return the environment's state as a hashable value (times made relative)."""
        return (tuple(sorted(self.values.items())),
                tuple(sorted(self.locations.items(), key=lambda kv: kv[0])),
                tuple(sorted((s, j, h) for s, (j, h, _) in self.progress.items())),
                self.resets)


class RandomSchedule:
    """Seeded random events that respect the environment assumption.

    At each step ``1 <= t <= last``, each sensor at its ``normal`` value leaves
    it with probability ``rate``; a located sensor gets a random entry cell
    when it does, and while away from normal its location moves to a random
    neighbouring cell with probability ``move_rate``. A located sensor back at
    normal first loses its location (null) before it may leave normal again.
    """

    def __init__(self, problem: Problem, *, seed: int, last: int, rate: float = 0.01,
                 move_rate: float = MOVE_RATE) -> None:
        check_rates(rate, move_rate)
        self.problem = problem
        self.rng = random.Random(seed)
        self.last = last
        self.rate = rate
        self.move_rate = move_rate

    def draw(self, t: int, env: Environment) -> TimedEvent | None:
        """Return the event of step ``t`` (or None)."""
        if t < 1 or t > self.last:
            return None
        sets: dict[str, bool] = {}
        locs: dict[str, Node | None] = {}
        for s, rule in sorted(self.problem.environment.items()):
            here = env.locations.get(s)
            if env.values[s] == rule.normal:
                if rule.entries and here is not None:
                    # the last intruder is gone: it is lost (null) before a new one can
                    # appear at an entry (a cell -> entry change would be a jump)
                    locs[s] = None
                elif self.rng.random() < self.rate:
                    sets[s] = not rule.normal
                    if rule.entries:
                        locs[s] = self.rng.choice(rule.entries)
            elif rule.moves and here is not None and self.rng.random() < self.move_rate:
                options = [n for n in self.problem.neighbours.get(here, ())
                           if n in self.problem.neighbours]
                free = [n for n in options if any(n in ts.moves for ts in
                                                  self.problem.robots.values())]
                if free:
                    locs[s] = self.rng.choice(free)
        if not sets and not locs:
            return None
        return TimedEvent(step=t, set=tuple(sorted(sets.items())),
                          location=tuple(sorted(locs.items())))
