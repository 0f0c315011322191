"""The simulated closed loop: sensors, environment, run loop, lasso, run directory.

Public API (docs/closed-loop.md):

- :func:`simulate` ``(spec, events, config=LoopConfig(...), *, plan_fn,
  cache, planner_cache, progress) -> RunResult``: ``spec`` is a checked
  :class:`~ltlreact.spec.model.Spec` (or a
  :class:`~ltlreact.problem.Problem`); ``events`` the events of an event
  file, a :class:`Schedule`, or ``"random"``; :class:`LoopConfig` the
  run's settings, checked when it is made.
- :meth:`RunResult.write` ``(dir)``: ``trace.jsonl`` (the monitor's format,
  docs/trace-format.md), ``planning.jsonl``, ``events.jsonl``,
  ``summary.json``.
- :class:`Environment`, :class:`RandomSchedule`, :class:`Schedule` (finite
  or periodic event schedules), :func:`load_schedule` (an event file);
  :mod:`ltlreact.sim.settle` (product lassos).

May import: ``ltlreact.errors``, ``ltlreact.fileio``, ``ltlreact.ts``,
``ltlreact.spec``, ``ltlreact.planner``, ``ltlreact.dispatcher``,
``ltlreact.problem`` and ``ltlreact.manager``.
"""

from __future__ import annotations

from ltlreact.sim.config import DEFAULT_ENGINE, LoopConfig
from ltlreact.sim.environment import Environment, RandomSchedule, TimedEvent, as_timed_events
from ltlreact.sim.loop import RunResult, simulate
from ltlreact.sim.schedule import Schedule, load_schedule

__all__ = [
    "DEFAULT_ENGINE",
    "Environment",
    "LoopConfig",
    "RandomSchedule",
    "RunResult",
    "Schedule",
    "TimedEvent",
    "as_timed_events",
    "load_schedule",
    "simulate",
]
