"""The simulated closed loop: vehicles, sensors, environment, run loop, lasso, run directory.

Public API (docs/closed-loop.md):

- :func:`simulate` ``(spec, events, *, policy, seed, steps, engine, workers,
  plan_latency, ...) -> RunResult``: ``spec`` is a checked
  :class:`~ltlreact.spec.model.Spec` (or a
  :class:`~ltlreact.problem.Problem`); ``events`` the events of an
  event file, or ``"random"``.
- :meth:`RunResult.write` ``(dir)``: ``trace.jsonl`` (the monitor's format,
  docs/trace-format.md), ``planning.jsonl``, ``events.jsonl``,
  ``summary.json``.
- :func:`problem_from_spec`, :class:`Environment`, :class:`RandomSchedule`,
  :class:`Schedule` (finite or periodic event schedules).
"""

from __future__ import annotations

from ltlreact.sim.environment import Environment, RandomSchedule, TimedEvent, as_timed_events
from ltlreact.sim.loop import RunResult, default_engine, simulate
from ltlreact.sim.schedule import Schedule

__all__ = [
    "Environment",
    "RandomSchedule",
    "RunResult",
    "Schedule",
    "TimedEvent",
    "as_timed_events",
    "default_engine",
    "simulate",
]
