"""The closed loop: sensors, manager, dispatcher and vehicles, in discrete time.

One time step ``t`` (docs/closed-loop.md, "The timing model"):

1. sensors whose response completed at ``t - 1`` return to normal; the
   events of step ``t`` are applied (from an event file or a seeded
   :class:`~ltlreact.sim.environment.RandomSchedule`);
2. the manager runs Algorithm 1 for every group (plans due at ``t`` are
   applied, flags updated, re-planning requested);
3. step ``t`` of the trace is recorded (every sensor value and location,
   every robot's cell);
4. the pending responses read the robots' cells of step ``t``;
5. the dispatcher moves every robot one action (its next plan state, or a
   wait), collision-free: the cells of step ``t + 1``.

After the last event the loop is deterministic and finite-state; from then
on the whole state (environment, manager flags and pending plans, dispatcher
plans, cursors and waits, robot cells) is hashed at the start of every step,
and the first repetition closes the trace with ``{"type": "lasso",
"loop_start": j}``. A run that does not repeat within ``steps`` ends with a
finite trace.

>>> from ltlreact.spec import load_spec
>>> res = simulate(load_spec("examples/surveillance/spec.yaml"), [], steps=400)
>>> res.loop_start is not None, res.summary()["plans"] >= 2
(True, True)
"""

from __future__ import annotations

import importlib.util
import json
import math
import os
import platform
import time
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ltlreact.dispatcher import FAULT, Dispatcher
from ltlreact.errors import LtlreactError
from ltlreact.fileio import write_atomic
from ltlreact.manager import Manager
from ltlreact.manager.workers import InProcessPlanner, WorkerPool
from ltlreact.problem import PlanFunction, Problem, problem_from_spec
from ltlreact.sim.environment import Environment, RandomSchedule, TimedEvent, as_timed_events
from ltlreact.sim.schedule import Schedule
from ltlreact.sim.settle import any_collision, planned_cycles
from ltlreact.ts import Node

__all__ = ["RunResult", "simulate", "default_engine", "TRACE_FORMAT"]

TRACE_FORMAT = "ltlreact-trace"


def default_engine() -> str:
    """Return ``fast`` when the fast planner engine is installed, else ``exact``."""
    return "fast" if importlib.util.find_spec("ltlreact.planner.fast") else "exact"


def _cell(c: Node | None) -> Any:
    return list(c) if isinstance(c, tuple) else c


def _jsonl(records: Iterable[Mapping[str, Any]]) -> str:
    return "".join(json.dumps(r, default=_cell) + "\n" for r in records)


@dataclass
class RunResult:
    """Everything one closed-loop run produced; :meth:`write` makes the run directory."""

    problem: Problem
    policy: str
    seed: int | None
    steps: int
    plan_latency: int
    engine: str
    header: dict[str, Any]
    trace: list[dict[str, Any]]
    loop_start: int | None
    planning: list[dict[str, Any]]
    events: list[dict[str, Any]]
    wall_s: float
    last_event_step: int
    extra: dict[str, Any] = field(default_factory=dict)
    #: Robot -> cycle length of a product lasso (None: a joint lasso, or no lasso).
    periods: dict[str, int] | None = None

    def trace_lines(self) -> list[dict[str, Any]]:
        """Return the trace records: header, steps, and the lasso record if any."""
        out = [self.header, *self.trace]
        if self.loop_start is not None and self.periods is not None:
            out.append({"type": "lasso-product", "loop_start": self.loop_start,
                        "periods": dict(self.periods)})
        elif self.loop_start is not None:
            out.append({"type": "lasso", "loop_start": self.loop_start})
        return out

    def response_times(self) -> dict[str, list[int]]:
        """Return, per sensor, the steps from each change to its response's completion."""
        out: dict[str, list[int]] = {}
        for e in self.events:
            if e.get("type") == "response-complete":
                out.setdefault(e["sensor"], []).append(int(e["response_steps"]))
        return out

    def summary(self) -> dict[str, Any]:
        """Return the run's summary (what ``summary.json`` holds)."""
        made = [p for p in self.planning if p.get("outcome") not in ("idle", "worker-lost")]
        times = [p["planning_s"] for p in made if "planning_s" in p and not p.get("cached")]
        kinds: dict[str, int] = {}
        for e in self.events:
            kinds[e["type"]] = kinds.get(e["type"], 0) + 1
        return {
            "spec": self.problem.source, "spec_sha256": self.problem.sha256,
            "name": self.problem.name, "policy": self.policy, "seed": self.seed,
            "engine": self.engine, "plan_latency": self.plan_latency,
            "steps_limit": self.steps, "steps": len(self.trace), "loop_start": self.loop_start,
            "lasso": self.loop_start is not None,
            "lasso_kind": None if self.loop_start is None else (
                "product" if self.periods is not None else "joint"),
            "lasso_periods": self.periods, "last_event_step": self.last_event_step,
            "plans": len(made),
            "plans_failed": sum(1 for p in made if p.get("outcome") != "planned"),
            "plans_cached": sum(1 for p in made if p.get("cached")),
            "planning_s": {"total": round(sum(times), 6),
                           "max": round(max(times), 6) if times else 0.0,
                           "mean": round(sum(times) / len(times), 6) if times else 0.0},
            "response_steps": self.response_times(),
            "event_kinds": kinds,
            "worker_losses": sum(1 for p in self.planning if p.get("outcome") == "worker-lost"),
            "dispatcher_faults": sum(1 for e in self.events if e.get("type") == FAULT),
            "wall_s": round(self.wall_s, 6),
            "steps_per_s": round(len(self.trace) / self.wall_s, 2) if self.wall_s > 0 else None,
            "python": platform.python_version(), **self.extra,
        }

    def write(self, directory: str | Path) -> Path:
        """Write ``trace.jsonl``, ``planning.jsonl``, ``events.jsonl``, ``summary.json``."""
        d = Path(directory)
        d.mkdir(parents=True, exist_ok=True)
        write_atomic(d / "trace.jsonl", _jsonl(self.trace_lines()))
        write_atomic(d / "planning.jsonl", _jsonl(self.planning))
        write_atomic(d / "events.jsonl", _jsonl(self.events))
        write_atomic(d / "summary.json", json.dumps(self.summary(), indent=2,
                                                    default=_cell) + "\n")
        return d


def _problem(spec: Any) -> Problem:
    if isinstance(spec, Problem):
        return spec
    return problem_from_spec(spec)


def simulate(spec: Any, events: Any = (), *, policy: str = "wait", seed: int | None = 0,
             steps: int = 1000, engine: str | None = None, workers: int = 0,
             plan_latency: int = 1, plan_fn: PlanFunction | None = None, limits: Any = None,
             cache: dict[tuple[Any, ...], Any] | None = None, random_rate: float = 0.01,
             random_last: int | None = None,
             progress: Callable[[int, int], None] | None = None,
             deadlock_after: int = 8, kill_worker_at: int | None = None,
             detect_lasso: bool = True, max_steps: int | None = None,
             product_lasso: bool = True) -> RunResult:
    """Run the closed loop on ``spec`` (a :class:`~ltlreact.spec.model.Spec` or a Problem).

    ``events``: event models / dicts / :class:`TimedEvent` (an event file's
    content), a :class:`~ltlreact.sim.schedule.Schedule` (possibly periodic:
    its period repeats forever, the lasso is found all the same), or
    ``"random"`` for a seeded :class:`RandomSchedule` (rate
    ``random_rate`` per sensor and step, up to step ``random_last``, default
    ``steps // 2``). ``workers=0`` plans in-process (with ``cache``, a dict
    shared between runs if given); ``workers >= 1`` plans in that many worker
    processes. ``kill_worker_at`` kills the first worker at that step (fault
    injection). ``detect_lasso=False`` runs all ``steps`` (to test lassos).

    ``max_steps`` (at least ``steps``) lets the horizon grow from the plans:
    after the last event the joint state repeats once every group has run
    its suffix a whole number of times, i.e. within the least common
    multiple of the suffix lengths in use. While that bound (plus the
    longest suffix and the deadlock window, for groups still finishing a
    loop) stays within ``max_steps``, the run goes on past ``steps`` until
    the lasso closes; ``extra["horizon_needed"]`` records the bound of a run
    that stopped without a lasso.

    ``product_lasso`` closes the trace earlier, once the run has settled into
    independent robot cycles (:mod:`ltlreact.sim.settle`) whose joint period
    is longer than the longest of them: after one longest cycle has been
    checked against the prediction, the trace ends with a ``lasso-product``
    record giving each robot's period (docs/trace-format.md).
    """
    if isinstance(steps, bool) or not isinstance(steps, int) or steps < 1:
        raise LtlreactError(f"steps={steps!r} is invalid", hint="pass an integer >= 1")
    if max_steps is not None and (isinstance(max_steps, bool) or not isinstance(max_steps, int)
                                  or max_steps < steps):
        raise LtlreactError(f"max_steps={max_steps!r} is invalid",
                            hint=f"pass an integer >= steps ({steps})")
    problem = _problem(spec)
    engine = engine or default_engine()
    schedule: RandomSchedule | None = None
    periodic = Schedule()
    timed: tuple[TimedEvent, ...] = ()
    if isinstance(events, str):
        if events != "random":
            raise LtlreactError(f"events={events!r} is invalid",
                                hint="pass event records or 'random'")
        last = steps // 2 if random_last is None else random_last
        schedule = RandomSchedule(problem, seed=0 if seed is None else seed, last=last,
                                  rate=random_rate)
        last_event = last
    else:
        periodic = events if isinstance(events, Schedule) else Schedule(
            as_timed_events(events or ()))
        timed = periodic.events
        last_event = periodic.detect_from - 1 if periodic.periodic else (
            timed[-1].step if timed else 0)
    by_step: dict[int, list[TimedEvent]] = {}
    for ev in timed:
        by_step.setdefault(ev.step, []).append(ev)
    if schedule is None and periodic.periodic:
        by_step = _PeriodicSteps(periodic)  # type: ignore[assignment]

    dispatcher = Dispatcher(problem.robots, {g.name: g.robots for g in problem.groups},
                            deadlock_after=deadlock_after)
    backend: Any
    if workers > 0:
        backend = WorkerPool(problem, plan_fn, workers=workers,
                             groups=[g.name for g in problem.groups], limits=limits)
    else:
        backend = InProcessPlanner(problem, plan_fn, limits=limits, cache=cache)
    manager = Manager(problem, dispatcher, backend, policy=policy, plan_latency=plan_latency,
                      engine=engine)
    env = Environment(problem)
    sensors = list(problem.sensors)
    header = {"type": "header", "format": TRACE_FORMAT, "version": 1,
              "spec": problem.source or problem.name, "spec_sha256": problem.sha256 or "",
              "robots": list(problem.robots), "sensors": sensors,
              "policy": policy, "seed": seed, "plan_latency": plan_latency, "engine": engine}
    trace: list[dict[str, Any]] = []
    seen: dict[Any, int] = {}
    loop_start: int | None = None
    t0 = time.perf_counter()
    n_disp_log = 0
    limit = steps
    needed: int | None = None
    cycles: tuple[int, ...] = ()
    periods: dict[str, int] | None = None
    watch = _ProductWatch(env, manager, dispatcher) if detect_lasso and product_lasso \
        and not periodic.periodic else None
    try:
        t = -1
        while t + 1 < limit:
            t += 1
            if watch is not None and t > last_event:
                closed = watch.step(t)
                if closed is not None:
                    loop_start, periods = closed
                    break
            if detect_lasso and max_steps is not None and t > last_event:
                lengths = _suffix_lengths(dispatcher) + (
                    (periodic.repeat[1],) if periodic.repeat is not None else ())
                if lengths != cycles:
                    cycles = lengths
                    needed = t + math.lcm(*lengths) + max(lengths) + deadlock_after + 1 \
                        if lengths else None
                    if needed is not None and limit < needed <= max_steps:
                        limit = needed
            if detect_lasso and t > last_event:
                key = (env.snapshot(t), manager.snapshot(t), dispatcher.snapshot(),
                       periodic.phase(t))
                j = seen.get(key)
                if j is not None:
                    loop_start = j
                    break
                seen[key] = t
            env.begin(t)
            for ev in by_step.get(t, ()):
                env.apply(t, ev)
            if schedule is not None:
                drawn = schedule.draw(t, env)
                if drawn is not None:
                    env.apply(t, drawn, origin="random")
            if kill_worker_at is not None and t == kill_worker_at and isinstance(backend,
                                                                                  WorkerPool):
                _kill(backend)
            manager.step(t, env.values, env.locations)
            cells = dispatcher.cells
            trace.append({"type": "step", "t": t, "sensors": {s: env.values[s] for s in sensors},
                          "locations": {s: _cell(v) for s, v in env.locations.items()},
                          "robots": {r: _cell(c) for r, c in cells.items()}})
            env.respond(t, cells)
            dispatcher.step()       # bounded; what it cannot repair is a logged fault
            if len(dispatcher.log) > n_disp_log:
                for rec in dispatcher.log[n_disp_log:]:
                    env.log.append({"step": t, **rec})
                n_disp_log = len(dispatcher.log)
            if progress is not None:
                progress(t + 1, limit)
    finally:
        backend.close()
    wall = time.perf_counter() - t0
    extra: dict[str, Any] = {"repeat": list(periodic.repeat)} if periodic.repeat is not None \
        else {}
    if max_steps is not None:
        extra["max_steps"] = max_steps
        if loop_start is None and needed is not None:
            extra["horizon_needed"] = needed
    return RunResult(problem=problem, policy=policy, seed=seed, steps=steps,
                     plan_latency=plan_latency, engine=engine, header=header, trace=trace,
                     loop_start=loop_start, planning=manager.planning_log, events=env.log,
                     wall_s=wall, last_event_step=last_event, extra=extra, periods=periods)


class _ProductWatch:
    """Find the step from which every robot cycles on its own, and confirm it for one cycle."""

    def __init__(self, env: Environment, manager: Manager, dispatcher: Dispatcher) -> None:
        self.env, self.manager, self.dispatcher = env, manager, dispatcher
        self.start: int | None = None
        self.cycles: dict[str, tuple[Node, ...]] = {}
        self.refused: set[Any] = set()

    def _key(self, t: int) -> Any:
        """Return what decides :func:`robot_cycles` up to a common shift of time."""
        out = []
        for g in self.dispatcher.order:
            tr = self.dispatcher.tracks[g]
            if tr is not None:
                n = len(tr.seq) - tr.loop_start
                out.append((g, tr.seq, tr.loop_start, (t - (tr.index - tr.loop_start)) % n))
        held = tuple(sorted((r, c) for r, c in self.dispatcher.cells.items()
                            if self.dispatcher.group_of.get(r) is None
                            or self.dispatcher.tracks[self.dispatcher.group_of[r]] is None))
        return tuple(out), held

    def step(self, t: int) -> tuple[int, dict[str, int]] | None:
        """Return ``(loop start, periods)`` once the product lasso is confirmed at ``t``."""
        cells = self.dispatcher.cells
        if self.start is not None:
            k = t - self.start
            if any(cells[r] != c[k % len(c)] for r, c in self.cycles.items()):
                self.start = None           # the prediction failed: look again
            elif k >= max(len(c) for c in self.cycles.values()):
                return self.start, {r: len(c) for r, c in self.cycles.items()}
            else:
                return None
        cycles = planned_cycles(self.env, self.manager, self.dispatcher)
        if cycles is None:
            return None
        key = self._key(t)                  # the same cycles up to a shift of time
        if key in self.refused:
            return None
        lengths = [len(c) for c in cycles.values()]
        layers = {r: self.dispatcher.robots[r].layer for r in cycles}
        if math.lcm(*lengths) <= max(lengths) or any_collision(cycles, layers):
            # the joint lasso closes as early, or the dispatcher will have to step in
            self.refused.add(key)
            return None
        self.start, self.cycles = t, cycles
        return None


def _suffix_lengths(dispatcher: Dispatcher) -> tuple[int, ...]:
    """Return the suffix lengths of the plans the dispatcher is executing, in group order."""
    return tuple(len(tr.seq) - tr.loop_start for tr in dispatcher.tracks.values()
                 if tr is not None)


class _PeriodicSteps:
    """``by_step`` of a periodic schedule: the events of step ``t``, forever."""

    def __init__(self, schedule: Schedule) -> None:
        self.schedule = schedule

    def get(self, t: int, default: Any = ()) -> tuple[TimedEvent, ...]:
        return self.schedule.at(t) or default


def _kill(pool: WorkerPool) -> None:
    import signal
    pid = pool.pids[0]
    if pid is not None:
        os.kill(pid, signal.SIGKILL)
