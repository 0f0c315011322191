"""Hypothesis strategies for environment schedules that honour a spec's environment model.

The paper's assumption (Singh & Saha, Sec. II-A3; docs/spec-format.md,
``environment``): a sensor with an environment rule leaves its ``normal``
value by an event and only the robots' response brings it back. So the
schedules drawn here only ever set such a sensor *away* from normal (setting it
again while it is away is a no-op the assumption allows), never back; a
located sensor (an intruder) first appears at one of its ``entries`` and then
moves at most one neighbourhood step per event (``moves``); it never vanishes.
Sensors without a rule are free: any value at any time.

Two classes of schedules:

- finite (:func:`finite_schedules`): finitely many events, then the
  environment stays still (the theorem's usual reading);
- periodic (:func:`periodic_schedules`): a prefix, then one period repeated
  forever (:class:`~ltlreact.sim.Schedule` with ``repeat``); the intruder's
  moves in a period form a closed walk, so every period starts from the same
  location and the closed loop stays finite-state (its trace is a lasso).

Gaps between events are drawn from two ranges, short ones (1 to 3 steps: a
dense burst while the robots are busy responding) and long ones; everything
shrinks towards fewer events, shorter gaps, the first entry and the first
neighbour, and (periodic) a shorter period.

>>> from hypothesis import find
>>> from ltlreact.spec import load_spec
>>> spec = load_spec("examples/surveillance/spec.yaml")
>>> s = find(finite_schedules(spec), lambda s: len(s.events) >= 2)
>>> len(s.events), s.repeat
(2, None)
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from hypothesis import strategies as st

from ltlreact.errors import LtlreactError
from ltlreact.problem import Problem
from ltlreact.sim.environment import TimedEvent
from ltlreact.sim.schedule import Schedule
from ltlreact.ts import Node

__all__ = ["EnvironmentModel", "environment_model", "finite_schedules", "periodic_schedules",
           "schedules", "intruder_walks", "event_gaps"]


@dataclass(frozen=True)
class EnvironmentModel:
    """What a schedule may do: per sensor, its rule's normal value, entries and moves."""

    sensors: Mapping[str, bool]
    normal: Mapping[str, bool]
    entries: Mapping[str, tuple[Node, ...]]
    locations: Mapping[str, Node | None]
    neighbours: Mapping[Node, tuple[Node, ...]]

    @property
    def triggers(self) -> tuple[str, ...]:
        """Return the sensors a schedule may set (ruled ones away from normal, free ones)."""
        return tuple(sorted(self.sensors))

    @property
    def movers(self) -> tuple[str, ...]:
        """Return the located sensors, which may move."""
        return tuple(sorted(self.locations))


def environment_model(spec: Any) -> EnvironmentModel:
    """Return the environment model of ``spec`` (a checked Spec or a Problem).

    Intruder cells are the free cells some robot can stand on; a move goes to
    a neighbouring such cell (4- or 6-neighbourhood, and diagonals when the
    rule says ``moves: 8`` or ``26``).
    """
    if isinstance(spec, Problem):
        problem = spec
    else:
        from ltlreact.problem import problem_from_spec
        problem = problem_from_spec(spec)
    cells: set[Node] = set()
    for ts in problem.robots.values():
        cells.update(ts.nodes)
    diag = any(r.moves in (8, 26) for r in problem.environment.values())
    neighbours: dict[Node, tuple[Node, ...]] = {}
    for c in sorted(cells, key=repr):
        near = [n for n in problem.neighbours.get(c, ()) if n in cells]
        if diag and isinstance(c, tuple):
            near += [d for d in _diagonals(c) if d in cells and d not in near]
        neighbours[c] = tuple(sorted(near, key=repr))
    entries = {s: tuple(e for e in r.entries if e in cells)
               for s, r in problem.environment.items() if r.entries}
    for s, es in entries.items():
        if not es:
            raise LtlreactError(f"no entry of sensor {s!r} is a cell a robot can reach",
                                hint="give the sensor an entry on the robots' free cells")
    return EnvironmentModel(
        sensors=dict(problem.sensors),
        normal={s: r.normal for s, r in problem.environment.items()},
        entries=entries, locations=dict(problem.locations), neighbours=neighbours)


def _diagonals(c: tuple[int, ...]) -> list[tuple[int, ...]]:
    import itertools
    out = []
    for d in itertools.product((-1, 0, 1), repeat=len(c)):
        if sum(map(abs, d)) >= 2:
            out.append(tuple(a + b for a, b in zip(c, d, strict=True)))
    return out


def event_gaps(*, long: int = 60) -> st.SearchStrategy[int]:
    """Return gaps between events: short (1-3 steps, a dense burst) or long (up to ``long``).

    >>> from hypothesis import find
    >>> find(event_gaps(), lambda g: True)
    1
    """
    return st.one_of(st.integers(1, 3), st.integers(4, max(4, long)))


def intruder_walks(model: EnvironmentModel, start: Node, *, max_moves: int = 6,
                   closed: bool = False) -> st.SearchStrategy[tuple[Node, ...]]:
    """Return walks from ``start`` (excluded) along neighbouring cells; ``closed`` ones return.

    A closed walk goes out and retraces its way back, so it ends at ``start``.

    >>> m = EnvironmentModel({}, {}, {}, {}, {(0, 0): ((1, 0),), (1, 0): ((0, 0),)})
    >>> from hypothesis import find
    >>> find(intruder_walks(m, (0, 0), closed=True), lambda w: len(w) > 0)
    ((1, 0), (0, 0))
    """
    @st.composite
    def walk(draw: Any) -> tuple[Node, ...]:
        picks = draw(st.lists(st.integers(0, 25), max_size=max_moves))
        here, out = start, [start]
        for k in picks:
            near = model.neighbours.get(here, ())
            if not near:
                break
            here = near[k % len(near)]
            out.append(here)
        if closed:
            out = out + out[-2::-1]
        return tuple(out[1:])
    return walk()


@dataclass(frozen=True)
class _Action:
    gap: int
    kind: str            # "set" | "move"
    sensor: str
    value: bool = True
    pick: int = 0


def _actions(model: EnvironmentModel, *, max_events: int, long_gap: int,
             moves: bool = True, min_events: int = 0) -> st.SearchStrategy[list[_Action]]:
    opts: list[st.SearchStrategy[_Action]] = []
    for s in model.triggers:
        if s in model.normal:
            opts.append(st.builds(_Action, gap=event_gaps(long=long_gap), kind=st.just("set"),
                                  sensor=st.just(s), value=st.just(not model.normal[s])))
        else:
            opts.append(st.builds(_Action, gap=event_gaps(long=long_gap), kind=st.just("set"),
                                  sensor=st.just(s), value=st.booleans()))
    if moves:
        for s in model.movers:
            opts.append(st.builds(_Action, gap=event_gaps(long=long_gap), kind=st.just("move"),
                                  sensor=st.just(s), pick=st.integers(0, 25)))
    if not opts:
        return st.just([])
    return st.lists(st.one_of(opts), min_size=min_events, max_size=max(min_events, max_events))


def _events(model: EnvironmentModel, actions: Sequence[_Action], first: int,
            locations: dict[str, Node | None]) -> tuple[list[TimedEvent], int]:
    """Turn actions into one event per step from step ``first``; update ``locations``."""
    out: list[TimedEvent] = []
    t = first - 1
    for a in actions:
        t += a.gap
        sets: tuple[tuple[str, bool], ...] = ()
        loc: tuple[tuple[str, Node | None], ...] = ()
        if a.kind == "set":
            sets = ((a.sensor, a.value),)
            if (a.sensor in model.entries and locations.get(a.sensor) is None
                    and a.value != model.normal.get(a.sensor, not a.value)):
                cell = model.entries[a.sensor][a.pick % len(model.entries[a.sensor])]
                locations[a.sensor] = cell
                loc = ((a.sensor, cell),)
        else:
            here = locations.get(a.sensor)
            near = model.neighbours.get(here, ()) if here is not None else ()
            if not near:
                t -= a.gap
                continue
            cell = near[a.pick % len(near)]
            locations[a.sensor] = cell
            loc = ((a.sensor, cell),)
        out.append(TimedEvent(step=t, set=sets, location=loc))
    return out, t


def finite_schedules(spec: Any, *, max_events: int = 8, long_gap: int = 60,
                     model: EnvironmentModel | None = None) -> st.SearchStrategy[Schedule]:
    """Return finite schedules of up to ``max_events`` admissible events for ``spec``."""
    m = model or environment_model(spec)

    @st.composite
    def build(draw: Any) -> Schedule:
        acts = draw(_actions(m, max_events=max_events, long_gap=long_gap))
        events, _ = _events(m, acts, 1, dict(m.locations))
        return Schedule(tuple(events))
    return build()


def periodic_schedules(spec: Any, *, max_events: int = 6, max_period: int = 80,
                       long_gap: int = 40, max_moves: int = 4,
                       model: EnvironmentModel | None = None) -> st.SearchStrategy[Schedule]:
    """Return schedules with a finite prefix and one period that repeats forever.

    Every period sets some sensors away from normal (again and again, the
    environment never stops) and walks each present intruder along a closed
    walk, so every period begins in the same environment state.
    """
    m = model or environment_model(spec)

    @st.composite
    def build(draw: Any) -> Schedule:
        prefix_acts = draw(_actions(m, max_events=max(0, max_events // 2), long_gap=long_gap))
        locations = dict(m.locations)
        prefix, t = _events(m, prefix_acts, 1, locations)
        start = t + 1 + draw(st.integers(0, 5))
        cycle_acts = draw(_actions(m, max_events=max(1, max_events - len(prefix)),
                                   long_gap=long_gap, moves=False, min_events=1))
        at_start = dict(locations)
        cycle, end = _events(m, cycle_acts, start, locations)
        walks = []
        for s in m.movers:
            here = at_start.get(s)
            if here is not None and locations.get(s) == here:
                walks.append((s, draw(intruder_walks(m, here, max_moves=max_moves,
                                                     closed=True))))
        by_step = {e.step: e for e in cycle}
        for s, walk in walks:
            free = [u for u in range(start, start + 4 * max_period) if u not in by_step]
            for u, cell in zip(free, walk, strict=False):
                by_step[u] = TimedEvent(step=u, location=((s, cell),))
        cycle = [by_step[u] for u in sorted(by_step)]
        end = max([end, *(e.step for e in cycle)])
        period = end - start + 1 + draw(st.integers(0, max_period))
        return Schedule(tuple(prefix + cycle), repeat=(start, period))
    return build()


def schedules(spec: Any, kind: str = "both", **kwargs: Any) -> st.SearchStrategy[Schedule]:
    """Return finite, periodic or ``both`` kinds of schedules for ``spec``."""
    m = kwargs.pop("model", None) or environment_model(spec)
    if kind == "finite":
        return finite_schedules(spec, model=m, **kwargs)
    if kind == "periodic":
        return periodic_schedules(spec, model=m, **kwargs)
    if kind == "both":
        return st.one_of(finite_schedules(spec, model=m), periodic_schedules(spec, model=m))
    raise LtlreactError(f"unknown schedule kind {kind!r}", hint="use finite, periodic or both")
