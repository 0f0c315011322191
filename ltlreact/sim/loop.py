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
"loop_start": j}``. A run that does not repeat within the horizon ends with a
finite trace.

>>> from ltlreact.spec import load_spec
>>> res = simulate(load_spec("examples/surveillance/spec.yaml"), [], LoopConfig(steps=400))
>>> res.loop_start is not None, res.summary()["plans"] >= 2
(True, True)
"""

from __future__ import annotations

import json
import math
import os
import platform
import signal
import time
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ltlreact.dispatcher import FAULT, Dispatcher
from ltlreact.errors import LtlreactError
from ltlreact.fileio import write_atomic
from ltlreact.manager import Backend, InProcessPlanner, Manager, WorkerPool
from ltlreact.planner import PlannerCache
from ltlreact.problem import PlanFunction, PlanOutcome, Problem, problem_from_spec
from ltlreact.sim.config import DEFAULT_CONFIG, LoopConfig
from ltlreact.sim.environment import Environment, RandomSchedule, TimedEvent, as_timed_events
from ltlreact.sim.schedule import Schedule
from ltlreact.sim.settle import ComponentWatch, any_collision, planned_cycles
from ltlreact.ts import Node

if TYPE_CHECKING:
    from ltlreact.spec.model import Spec

__all__ = ["RunResult", "simulate", "Events", "TRACE_FORMAT", "PLAN_ADVICE"]

#: What :func:`simulate` takes as events: an event file's records, a schedule, or "random".
Events = Iterable[Any] | Schedule | str

TRACE_FORMAT = "ltlreact-trace"
#: How long a joint lasso composed from the parts' own lassos may be (docs/closed-loop.md).
COMPOSE_STEPS = 100_000


#: What to try when a plan fails, by the planning record's outcome.
PLAN_ADVICE = {
    "no-plan": "the active queries together have no run from the robots' cells; see why with "
               "`ltlreact plan SPEC --sensors ...` for these sensor values, then relax or "
               "split the queries",
    "limit": "a planner bound stopped it; raise --time-limit or --translate-timeout of "
             "`ltlreact plan`, or split the query into smaller ones",
    "error": "the planner failed; rerun with --workers 0 to see the error in this process, "
             "and report it",
}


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
        """Return the trace records: header, steps, and the lasso record if any.

        A run closed on its parts (:attr:`closed_on_parts`) ends with a
        ``lasso-parts`` record: each part's robots, sensors and own lasso.
        """
        out = [self.header, *self.trace]
        if self.loop_start is not None and self.periods is not None:
            out.append({"type": "lasso-product", "loop_start": self.loop_start,
                        "periods": dict(self.periods)})
        elif self.loop_start is not None:
            out.append({"type": "lasso", "loop_start": self.loop_start})
        elif self.closed_on_parts:
            # each part's own lasso (docs/trace-format.md, "Parts lasso"): the run's word
            out.append({"type": "lasso-parts", "parts": [
                {"robots": list(p["robots"]), "sensors": list(p["sensors"]),
                 "loop_start": int(p["loop_start"]), "period": int(p["period"]),
                 "groups": list(p["groups"])} for p in self.extra["lasso_parts"]]})
        return out

    @property
    def closed_on_parts(self) -> bool:
        """Return whether the run closed on its parts' own lassos (no joint trace written)."""
        return self.loop_start is None and "parts_start" in self.extra

    def response_times(self) -> dict[str, list[int]]:
        """Return, per sensor, the steps from each change to its response's completion."""
        out: dict[str, list[int]] = {}
        for e in self.events:
            if e.get("type") == "response-complete":
                out.setdefault(e["sensor"], []).append(int(e["response_steps"]))
        return out

    def failed_plans(self) -> list[dict[str, Any]]:
        """Return one record per failed plan: step, group, active, outcome, reason, try."""
        out = []
        for p in self.planning:
            kind = p.get("outcome")
            if kind in ("planned", "idle", "worker-lost", None) or "group" not in p:
                continue
            message = str(p.get("message") or "")
            out.append({"step": p.get("step"), "group": p["group"],
                        "active": list(p.get("active", ())), "outcome": kind,
                        "reason": message.splitlines()[0] if message else str(kind),
                        "try": PLAN_ADVICE.get(str(kind), PLAN_ADVICE["error"])})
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
            "lasso_kind": ("parts" if self.closed_on_parts else None) if self.loop_start is None
            else ("product" if self.periods is not None else "joint"),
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


def simulate(spec: Spec | Problem, events: Events = (), config: LoopConfig = DEFAULT_CONFIG, *,
             plan_fn: PlanFunction | None = None,
             cache: dict[tuple[Any, ...], PlanOutcome] | None = None,
             planner_cache: PlannerCache | None = None,
             progress: Callable[[int, int], None] | None = None,
             prefer_parts: bool = False) -> RunResult:
    """Run the closed loop on ``spec`` (a :class:`~ltlreact.spec.model.Spec` or a Problem).

    ``events``: event models / dicts / :class:`TimedEvent` (an event file's
    content), a :class:`~ltlreact.sim.schedule.Schedule` (possibly periodic:
    its period repeats forever, the lasso is found all the same), or
    ``"random"`` for a seeded :class:`RandomSchedule`. ``config`` holds the
    settings (:class:`~ltlreact.sim.config.LoopConfig`). With
    ``config.workers == 0`` planning is in-process: ``cache`` (plan outcomes
    by request) and ``planner_cache`` (the planner's translations and
    moves) may be shared between runs. ``plan_fn`` replaces the planner
    (tests); ``progress(done, horizon)`` is called after every step.

    With ``config.max_steps`` the horizon grows from the plans: after the
    last event the joint state repeats within the least common multiple of
    the suffix lengths in use; while that bound (plus the longest suffix
    and the deadlock window) stays within ``max_steps`` the run goes on past
    ``steps``; ``extra["horizon_needed"]`` records the bound of a run that
    stopped without a lasso. ``config.product_lasso`` closes the trace once
    the run has settled into independent robot cycles
    (:mod:`ltlreact.sim.settle`) whose joint period is longer than the
    longest of them, after one longest cycle has confirmed the prediction.
    A run whose parts close on their own lassos (:mod:`ltlreact.sim.settle`)
    is written as the joint lasso they compose when it has at most
    :data:`COMPOSE_STEPS` steps, else it stops on the parts' lassos
    (``RunResult.closed_on_parts``); ``prefer_parts`` stops on them already
    when the joint lasso would be longer than ``config.steps`` (the fuzzer,
    which judges each part on its own lasso: far fewer steps to read).
    """
    if not isinstance(config, LoopConfig):
        raise LtlreactError(f"config={config!r} is not a LoopConfig",
                            hint="pass ltlreact.sim.LoopConfig(steps=..., policy=..., ...)")
    problem = _problem(spec)
    source = _event_source(problem, events, config)
    backend = _backend(problem, config, plan_fn, cache, planner_cache)
    t0 = time.perf_counter()
    try:
        loop = _Loop(problem, source, config, backend, prefer_parts=prefer_parts)
        loop.run(progress)
    finally:
        backend.close()
    return loop.result(time.perf_counter() - t0)


@dataclass(frozen=True)
class _EventSource:
    """The events of a run: fixed (finite or periodic) or drawn at random."""

    schedule: Schedule
    random: RandomSchedule | None
    last_event: int
    by_step: Mapping[int, tuple[TimedEvent, ...]]

    def apply(self, t: int, env: Environment) -> None:
        """Apply the events of step ``t`` to ``env``."""
        events = self.schedule.at(t) if self.schedule.periodic else self.by_step.get(t, ())
        for ev in events:
            env.apply(t, ev)
        if self.random is not None:
            drawn = self.random.draw(t, env)
            if drawn is not None:
                env.apply(t, drawn, origin="random")


def _event_source(problem: Problem, events: Events, config: LoopConfig) -> _EventSource:
    """Return the run's events; raise on an unknown event string."""
    if isinstance(events, str):
        if events != "random":
            raise LtlreactError(f"events={events!r} is invalid",
                                hint="pass event records or 'random'")
        last = config.steps // 2 if config.random_last is None else config.random_last
        drawn = RandomSchedule(problem, seed=0 if config.seed is None else config.seed,
                               last=last, rate=config.random_rate)
        return _EventSource(Schedule(), drawn, last, {})
    schedule = events if isinstance(events, Schedule) else Schedule(as_timed_events(events or ()))
    timed = schedule.events
    last = schedule.detect_from - 1 if schedule.periodic else (timed[-1].step if timed else 0)
    by_step: dict[int, tuple[TimedEvent, ...]] = {}
    for ev in timed:
        by_step[ev.step] = (*by_step.get(ev.step, ()), ev)
    return _EventSource(schedule, None, last, by_step)


def _backend(problem: Problem, config: LoopConfig, plan_fn: PlanFunction | None,
             cache: dict[tuple[Any, ...], PlanOutcome] | None,
             planner_cache: PlannerCache | None) -> Backend:
    """Return the planning backend: worker processes, or in-process with the caches."""
    if config.workers > 0:
        return WorkerPool(problem, plan_fn, workers=config.workers,
                          groups=[g.name for g in problem.groups], limits=config.limits)
    return InProcessPlanner(problem, plan_fn, limits=config.limits, cache=cache,
                            planner_cache=planner_cache)


def _header(problem: Problem, config: LoopConfig) -> dict[str, Any]:
    """Return the trace's header record (docs/trace-format.md)."""
    return {"type": "header", "format": TRACE_FORMAT, "version": 1,
            "spec": problem.source or problem.name, "spec_sha256": problem.sha256 or "",
            "robots": list(problem.robots), "sensors": list(problem.sensors),
            "policy": config.policy, "seed": config.seed, "plan_latency": config.plan_latency,
            "engine": config.engine}


class _Loop:
    """One run's state: the environment, manager, dispatcher, trace and lasso search."""

    def __init__(self, problem: Problem, source: _EventSource, config: LoopConfig,
                 backend: Backend, *, prefer_parts: bool = False) -> None:
        self.prefer_parts = prefer_parts
        self.problem, self.source, self.config, self.backend = problem, source, config, backend
        self.dispatcher = Dispatcher(problem.robots, {g.name: g.robots for g in problem.groups},
                                     deadlock_after=config.deadlock_after)
        self.manager = Manager(problem, self.dispatcher, backend, policy=config.policy,
                               plan_latency=config.plan_latency, engine=config.engine)
        self.env = Environment(problem)
        self.trace: list[dict[str, Any]] = []
        self.seen: dict[Any, int] = {}
        self.loop_start: int | None = None
        self.periods: dict[str, int] | None = None
        self.limit = config.steps
        self.needed: int | None = None
        #: The parts' own lassos when the trace was composed from them.
        self.parts: list[dict[str, Any]] | None = None
        #: The parts' common start when the run closed on its parts' lassos alone.
        self.parts_start: int | None = None
        self.cycles: tuple[int, ...] = ()
        self.n_disp_log = 0
        self.watch = _ProductWatch(self.env, self.manager, self.dispatcher) \
            if config.detect_lasso and config.product_lasso and not source.schedule.periodic \
            else None
        comp = ComponentWatch(problem, self.env, self.manager, self.dispatcher, source.schedule) \
            if config.detect_lasso and config.product_lasso else None
        self.comp = comp if comp is not None and comp.useful else None

    def run(self, progress: Callable[[int, int], None] | None) -> None:
        """Step until a lasso closes or the horizon is reached."""
        t = -1
        while t + 1 < self.limit:
            t += 1
            if t > self.source.last_event and self._closed(t):
                break
            self._step(t)
            if self.comp is not None and t > self.source.last_event:
                self.comp.after_step(t)
            if progress is not None:
                progress(t + 1, self.limit)

    def _closed(self, t: int) -> bool:
        """Return whether the trace closes before step ``t``; grow the horizon on the way."""
        if self.watch is not None:
            closed = self.watch.step(t)
            if closed is not None:
                self.loop_start, self.periods = closed
                return True
        if not self.config.detect_lasso:
            return False
        if self.config.max_steps is not None:
            self._grow_horizon(t, self.config.max_steps)
        key = (self.env.snapshot(t), self.manager.snapshot(t), self.dispatcher.snapshot(),
               self.source.schedule.phase(t))
        j = self.seen.get(key)
        if j is not None:
            self.loop_start = j
            return True
        self.seen[key] = t
        return self.comp is not None and self.comp.step(t) and self._compose(t)

    def _compose(self, t: int) -> bool:
        """Close the trace from the parts' own lassos (docs/theory.md); False to go on.

        The composed steps must equal the recorded ones from the parts' common start to
        ``t``. A joint lasso is written when it is short (within --steps, or up to
        :data:`COMPOSE_STEPS`), a product lasso when the sensors are constant; otherwise
        the run stops with its recorded (finite) trace and ``extra["lasso_parts"]``: each
        part's word is that of the lasso ``trace[:loop_start + period]`` looping at its
        ``loop_start``, written as the trace's ``lasso-parts`` record
        (:meth:`RunResult.trace_lines`), from which the monitor judges each part.
        """
        comp = self.comp
        assert comp is not None
        start, length, periods = comp.start, comp.loop_length, comp.periods
        settled = all(s["sensors"] == self.trace[start]["sensors"]
                      and s["locations"] == self.trace[start]["locations"]
                      for s in self.trace[min(x[0] for x in comp.lassos if x):])
        # a joint lasso when it is short (within --steps), else a product where one exists
        product = settled and start + length > self.config.steps
        span = max(periods.values()) if product else length
        cap = max(self.limit, COMPOSE_STEPS)
        joint = product or start + length <= (self.config.steps if self.prefer_parts else cap)
        steps = comp.compose(self.trace, max(span, t - start) if joint else t - start)
        if steps[:t - start] != self.trace[start:t]:
            # the parts did not evolve on their own: a bug of the decomposition; say so
            self.env.log.append({"step": t, "type": "component-lasso-mismatch",
                                 "parts": [list(p[0]) for p in comp.parts]})
            self.comp = None
            return False
        self.parts = [{"groups": list(g), "robots": list(r), "sensors": list(x),
                       "loop_start": lasso[0], "period": lasso[1]}
                      for (g, r, x), lasso in zip(comp.parts, comp.lassos, strict=True)
                      if lasso is not None]
        if not joint:
            # no joint trace that short: the run's word is the parts' lassos, judged per part
            self.parts_start = start
            return True
        self.trace[start:] = steps[:span]
        self.loop_start = start
        self.periods = periods if product else None
        return True

    def _grow_horizon(self, t: int, max_steps: int) -> None:
        """Raise the horizon to where the suffixes in use repeat together, within max_steps."""
        repeat = self.source.schedule.repeat
        if repeat is not None and self.comp is not None:
            # a period moves each part's plan phase by a step the plans do not bound: a part's
            # state at the period's start repeats within as many periods as it has states
            self.limit = max(self.limit, max_steps)
        lengths = _suffix_lengths(self.dispatcher) + ((repeat[1],) if repeat is not None else ())
        if lengths == self.cycles:
            return
        self.cycles = lengths
        self.needed = t + math.lcm(*lengths) + max(lengths) + self.config.deadlock_after + 1 \
            if lengths else None
        if self.needed is not None and self.limit < self.needed <= max_steps:
            self.limit = self.needed
        elif self.needed is not None and self.needed > max_steps and (
                self.watch is not None or self.comp is not None):
            # the joint loop is out of reach, but product or part lassos may close far earlier
            self.limit = max(self.limit, max_steps)

    def _step(self, t: int) -> None:
        """Run step ``t``: events, manager, trace record, responses, dispatcher."""
        env, dispatcher = self.env, self.dispatcher
        env.begin(t)
        self.source.apply(t, env)
        if t == self.config.kill_worker_at and isinstance(self.backend, WorkerPool):
            _kill(self.backend)
        self.manager.step(t, env.values, env.locations)
        cells = dispatcher.cells
        self.trace.append({"type": "step", "t": t,
                           "sensors": {s: env.values[s] for s in self.problem.sensors},
                           "locations": {s: _cell(v) for s, v in env.locations.items()},
                           "robots": {r: _cell(c) for r, c in cells.items()}})
        env.respond(t, cells)
        if self.comp is not None and t > self.source.last_event:
            self.comp.before_dispatch(t)        # which cells the robots' moves read
        dispatcher.step()       # bounded; what it cannot repair is a logged fault
        for rec in dispatcher.log[self.n_disp_log:]:
            env.log.append({"step": t, **rec})
        self.n_disp_log = len(dispatcher.log)

    def result(self, wall: float) -> RunResult:
        """Return the run's :class:`RunResult`."""
        config, repeat = self.config, self.source.schedule.repeat
        extra: dict[str, Any] = {"repeat": list(repeat)} if repeat is not None else {}
        if config.max_steps is not None:
            extra["max_steps"] = config.max_steps
            if self.loop_start is None and self.needed is not None and self.parts is None:
                extra["horizon_needed"] = self.needed
        if self.parts is not None:
            extra["lasso_parts"] = self.parts
        if self.parts_start is not None:
            extra["parts_start"] = self.parts_start
        return RunResult(problem=self.problem, policy=config.policy, seed=config.seed,
                         steps=config.steps, plan_latency=config.plan_latency,
                         engine=config.engine, header=_header(self.problem, config),
                         trace=self.trace, loop_start=self.loop_start,
                         planning=self.manager.planning_log, events=self.env.log, wall_s=wall,
                         last_event_step=self.source.last_event, extra=extra,
                         periods=self.periods)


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


def _kill(pool: WorkerPool) -> None:
    """Kill the first planner worker (fault injection)."""
    pid = pool.pids[0]
    if pid is not None:
        os.kill(pid, signal.SIGKILL)
