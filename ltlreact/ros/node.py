"""The manager as a real-time node, without ROS: sample, step, publish, record (docs/ros.md).

``ltlreact ros`` runs the simulator's closed loop (docs/closed-loop.md, "The
timing model") on real time and real topics. Once per time step ``t`` (the
map file's ``time_step``, on a :class:`Clock`) the :class:`RealTimeLoop`:

1. waits until step ``t``'s time and until every robot stands on the cell the
   dispatcher sent it to (its pose's cell, through the map's transform; a
   robot that is not there ``arrival_timeout`` seconds after the step's time
   is a :class:`RuntimeFault`);
2. samples the sensors and locations (:class:`Latest`: each topic's last
   message, the spec's initial value before the first one, a location only
   while its message is younger than its ``timeout``);
3. runs :class:`Controller.step`: the manager's Algorithm 1 for every group
   (:class:`~ltlreact.manager.Manager`, the one the simulator runs), step
   ``t`` of the trace, then the dispatcher's collision-free move
   (:class:`~ltlreact.dispatcher.Dispatcher`), which gives every robot its
   cell for step ``t + 1``;
4. hands the step to the :class:`Bridge` (ROS 1: :mod:`ltlreact.ros.ros1`),
   which publishes the waypoints, the new plans and the status.

The trace is the monitor's (docs/trace-format.md). At the start of every
step the whole state (sensor values, locations, the manager's flags and
pending plans, the dispatcher's plans and cursors; the robots' cells are in
it) is hashed; when it equals the state of an earlier step ``j``, the
sensors and locations have not changed since ``j``, and no sensor of the
spec's ``environment`` model is away from its ``normal`` value (a response
still pending: the environment will change, and its progress is not seen
here), the run has closed a lasso: from ``j`` on it repeats for as long as
the environment stays as it is. The trace then ends with ``{"type":
"lasso", "loop_start": j}`` (at once with ``stop_at_lasso``, else when the
node stops while the run is still on that loop); otherwise it is finite.
Nothing here imports ROS: the tests drive the loop with a fake clock and a
fake bridge.

>>> c = FakeClock(100.0)
>>> c.sleep(0.25); c.now()
100.25
"""

from __future__ import annotations

import json
import threading
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

from ltlreact.dispatcher import Dispatcher
from ltlreact.errors import LtlreactError
from ltlreact.fileio import write_atomic
from ltlreact.manager import POLICIES, Backend, Manager
from ltlreact.planner import ENGINES
from ltlreact.problem import Problem
from ltlreact.ros.convert import TRACE_FORMAT
from ltlreact.ros.mapfile import RosMap
from ltlreact.ts import Node

__all__ = ["NodeConfig", "Latest", "Sample", "Controller", "StepOutput", "Clock", "WallClock",
           "FakeClock", "Bridge", "RealTimeLoop", "NodeRun", "RuntimeFault", "STOP_REASONS"]

#: Why a run ended: a signal, ``--steps``, the lasso, a lost ROS master, the middleware shut
#: the node down, a fault (a robot not on its cell in time).
STOP_REASONS = ("signal", "steps", "lasso", "master-lost", "ros-shutdown", "fault")
#: How often (seconds) the loop looks at the stop flag and the poses while it waits.
POLL_S = 0.005


class RuntimeFault(LtlreactError):
    """The robots did not do what the dispatcher sent them to do in time.

    Fix: check that every robot's navigation follows its waypoints topic and
    publishes its pose, or raise ``node.arrival_timeout`` in the map file.
    """

    exit_code = 1


@dataclass(frozen=True)
class NodeConfig:
    """The settings of a live run (``ltlreact ros``'s options)."""

    policy: str = "wait"
    engine: str = "fast"
    plan_latency: int = 1
    deadlock_after: int = 8
    #: Stop after this many steps (None: until a signal).
    steps: int | None = None
    #: Stop as soon as the run closes a lasso (at a step >= ``lasso_after``).
    stop_at_lasso: bool = False
    #: No lasso closes before this step (e.g. the last scheduled event's).
    lasso_after: int = 0
    #: Write the trace every this many steps while running (0: only at the end).
    checkpoint_every: int = 50

    def __post_init__(self) -> None:
        if self.policy not in POLICIES:
            raise LtlreactError(f"policy={self.policy!r} is invalid",
                                hint=f"pass one of {', '.join(POLICIES)}")
        if self.engine not in ENGINES:
            raise LtlreactError(f"engine={self.engine!r} is invalid",
                                hint=f"pass one of {', '.join(ENGINES)}")
        for name in ("plan_latency", "lasso_after", "checkpoint_every"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < 0:
                raise LtlreactError(f"{name}={v!r} is invalid", hint="pass an integer >= 0")
        if isinstance(self.deadlock_after, bool) or not isinstance(self.deadlock_after, int) \
                or self.deadlock_after < 1:
            raise LtlreactError(f"deadlock_after={self.deadlock_after!r} is invalid",
                                hint="pass an integer >= 1")
        if self.steps is not None and (isinstance(self.steps, bool)
                                       or not isinstance(self.steps, int) or self.steps < 1):
            raise LtlreactError(f"steps={self.steps!r} is invalid",
                                hint="pass an integer >= 1, or None to run until a signal")


class Clock(Protocol):
    """Seconds, monotonic; what the loop schedules its steps on."""

    def now(self) -> float: ...

    def sleep(self, seconds: float) -> None: ...


class WallClock:
    """The machine's monotonic clock."""

    def now(self) -> float:
        """Return the monotonic time in seconds."""
        return time.monotonic()

    def sleep(self, seconds: float) -> None:
        """Sleep ``seconds`` (nothing when it is not positive)."""
        if seconds > 0:
            time.sleep(seconds)


class FakeClock:
    """A clock that moves only when slept on (tests)."""

    def __init__(self, start: float = 0.0) -> None:
        self.t = start

    def now(self) -> float:
        """Return the fake time."""
        return self.t

    def sleep(self, seconds: float) -> None:
        """Move the fake time on by ``seconds``."""
        self.t += max(seconds, 0.0)


@dataclass(frozen=True)
class Sample:
    """What the topics say at one time: sensor values, locations, the robots' cells."""

    values: Mapping[str, bool]
    locations: Mapping[str, Node | None]
    #: Each robot's cell (None: no pose yet); ``outside`` names robots off the grid.
    cells: Mapping[str, Node | None]
    outside: Mapping[str, tuple[float, ...]] = field(default_factory=dict)


def _in_grid(size: tuple[int, ...], cell: tuple[int, ...]) -> bool:
    return len(cell) == len(size) and all(0 <= c < s for c, s in zip(cell, size, strict=True))


class Latest:
    """The last message of every mapped topic, written by the bridge's callbacks.

    Thread-safe (ROS calls back on its own threads). ``put_pose`` and
    ``put_location`` take a world point, ``put_sensor`` a Boolean, each with
    the time it arrived (the loop's clock).
    """

    def __init__(self, problem: Problem, rosmap: RosMap, size: tuple[int, ...]) -> None:
        self.problem, self.rosmap, self.size = problem, rosmap, size
        self._lock = threading.Lock()
        self._poses: dict[str, tuple[float, ...]] = {}
        self._sensors: dict[str, bool] = {}
        self._locs: dict[str, tuple[float, tuple[float, ...]]] = {}

    def put_pose(self, robot: str, point: tuple[float, ...]) -> None:
        """Record ``robot``'s latest position (world coordinates)."""
        with self._lock:
            self._poses[robot] = point

    def put_sensor(self, sensor: str, value: bool) -> None:
        """Record ``sensor``'s latest value."""
        with self._lock:
            self._sensors[sensor] = bool(value)

    def put_location(self, sensor: str, point: tuple[float, ...], when: float) -> None:
        """Record ``sensor``'s latest location (world coordinates), arrived at ``when``."""
        with self._lock:
            self._locs[sensor] = (when, point)

    def _cell(self, point: tuple[float, ...]) -> tuple[int, ...] | None:
        c = self.rosmap.transform.cell(point)[:len(self.size)]
        return c if _in_grid(self.size, c) else None

    def sample(self, now: float) -> Sample:
        """Return the values at ``now`` (docs/ros.md, "The node": sampling)."""
        with self._lock:
            poses, sensors, locs = dict(self._poses), dict(self._sensors), dict(self._locs)
        values = {s: sensors.get(s, v) for s, v in self.problem.sensors.items()}
        locations: dict[str, Node | None] = {}
        for s in self.problem.locations:
            got = locs.get(s)
            ch = self.rosmap.locations.get(s)
            fresh = got is not None and ch is not None and now - got[0] < ch.timeout
            locations[s] = self._cell(got[1]) if fresh and got is not None else None
        cells: dict[str, Node | None] = {}
        outside: dict[str, tuple[float, ...]] = {}
        for r in self.problem.robots:
            p = poses.get(r)
            cells[r] = None if p is None else self._cell(p)
            if p is not None and cells[r] is None:
                outside[r] = p
        return Sample(values=values, locations=locations, cells=cells, outside=outside)


def _cell(c: Node | None) -> Any:
    return list(c) if isinstance(c, tuple) else c


@dataclass(frozen=True)
class StepOutput:
    """One step's results: the trace record, each robot's next cell, new plans and events."""

    t: int
    record: dict[str, Any]
    #: Robot -> its cell at step ``t`` and the one to reach by step ``t + 1``.
    here: Mapping[str, Node]
    next: Mapping[str, Node]
    #: The planning records of this step (one per plan applied, idle or failed group).
    plans: tuple[dict[str, Any], ...]
    events: tuple[dict[str, Any], ...]

    def status(self, time_s: float) -> dict[str, Any]:
        """Return the step's status message (``node.status`` topic, JSON)."""
        return {"step": self.t, "time_s": round(time_s, 6),
                "sensors": self.record["sensors"], "locations": self.record["locations"],
                "robots": self.record["robots"],
                "next": {r: _cell(c) for r, c in self.next.items()}}


class Controller:
    """The manager and the dispatcher of the simulator, stepped from outside."""

    def __init__(self, problem: Problem, backend: Backend, config: NodeConfig) -> None:
        self.problem = problem
        self.dispatcher = Dispatcher(problem.robots, {g.name: g.robots for g in problem.groups},
                                     deadlock_after=config.deadlock_after)
        self.manager = Manager(problem, self.dispatcher, backend, policy=config.policy,
                               plan_latency=config.plan_latency, engine=config.engine)
        self._n_plans = 0
        self._n_disp = 0

    @property
    def cells(self) -> Mapping[str, Node]:
        """Return where the dispatcher has sent every robot (its cell of the coming step)."""
        return self.dispatcher.cells

    def key(self, t: int, values: Mapping[str, bool],
            locations: Mapping[str, Node | None]) -> tuple[Any, ...]:
        """Return the whole state at the start of step ``t`` as a hashable value."""
        return (tuple(sorted(values.items())), tuple(sorted(locations.items(), key=str)),
                self.manager.snapshot(t), self.dispatcher.snapshot())

    def step(self, t: int, values: Mapping[str, bool],
             locations: Mapping[str, Node | None]) -> StepOutput:
        """Run step ``t``: Algorithm 1, the trace record, the dispatcher's move."""
        self.manager.step(t, values, locations)
        here = dict(self.dispatcher.cells)
        record = {"type": "step", "t": t,
                  "sensors": {s: bool(values[s]) for s in self.problem.sensors},
                  "locations": {s: _cell(locations.get(s)) for s in self.problem.locations},
                  "robots": {r: _cell(c) for r, c in here.items()}}
        nxt = self.dispatcher.step()
        plans = tuple(self.manager.planning_log[self._n_plans:])
        self._n_plans = len(self.manager.planning_log)
        events = tuple({"step": t, **rec} for rec in self.dispatcher.log[self._n_disp:])
        self._n_disp = len(self.dispatcher.log)
        return StepOutput(t=t, record=record, here=here, next=nxt, plans=plans, events=events)


class Bridge(Protocol):
    """What the loop needs from a middleware (ROS 1: :class:`ltlreact.ros.ros1.Ros1Bridge`)."""

    def publish(self, out: StepOutput, time_s: float, time_step: float) -> None:
        """Publish step ``out.t``: waypoints, new plans, status."""

    def stop_reason(self) -> str | None:
        """Return why the node must stop (``signal``, ``master-lost``), or None."""


@dataclass
class NodeRun:
    """What a live run recorded; :meth:`trace_records` is the monitor's trace."""

    header: dict[str, Any]
    steps: list[dict[str, Any]] = field(default_factory=list)
    planning: list[dict[str, Any]] = field(default_factory=list)
    events: list[dict[str, Any]] = field(default_factory=list)
    #: ``(step, loop start)`` of the last step whose state closed a lasso.
    lasso_at: tuple[int, int] | None = None
    stop: str | None = None
    message: str | None = None

    def trace_records(self) -> list[dict[str, Any]]:
        """Return the header, the steps and (when the run ended on its loop) the lasso.

        The lasso counts when the last step begun is the one that closed it:
        that step repeats step ``loop_start`` and is left out.
        """
        last = self.steps[-1]["t"] if self.steps else -1
        if self.lasso_at is not None and self.lasso_at[0] in (last, last + 1):
            at, j = self.lasso_at
            return [self.header, *self.steps[:at], {"type": "lasso", "loop_start": j}]
        return [self.header, *self.steps]

    def summary(self) -> dict[str, Any]:
        """Return the run's summary: steps, lasso, why it stopped, plans, late steps."""
        recs = self.trace_records()
        lasso = recs[-1].get("loop_start") if recs[-1].get("type") == "lasso" else None
        return {"steps": sum(1 for r in recs if r.get("type") == "step"), "lasso": lasso,
                "stop": self.stop, "message": self.message,
                "plans": sum(1 for p in self.planning if p.get("outcome") == "planned"),
                "late_steps": sum(1 for e in self.events if e.get("type") == "late")}

    def write(self, out: str | Path) -> None:
        """Write ``trace.jsonl``, ``planning.jsonl`` and ``events.jsonl`` into ``out``."""
        d = Path(out)
        d.mkdir(parents=True, exist_ok=True)
        write_atomic(d / "trace.jsonl", _jsonl(self.trace_records()))
        write_atomic(d / "planning.jsonl", _jsonl(self.planning))
        write_atomic(d / "events.jsonl", _jsonl(self.events))


def _jsonl(records: list[dict[str, Any]]) -> str:
    return "".join(json.dumps(r, default=_cell) + "\n" for r in records)


def _show(c: Node | None) -> str:
    return "no pose" if c is None else str(_cell(c))


class RealTimeLoop:
    """Step a :class:`Controller` on a clock, reading :class:`Latest`, publishing on a bridge."""

    def __init__(self, problem: Problem, rosmap: RosMap, controller: Controller, latest: Latest,
                 bridge: Bridge, clock: Clock, config: NodeConfig, *,
                 header: Mapping[str, Any] | None = None, out: str | Path | None = None
                 ) -> None:
        self.problem, self.rosmap, self.controller = problem, rosmap, controller
        self.latest, self.bridge, self.clock, self.config = latest, bridge, clock, config
        self.out = out
        self.run_ = NodeRun(header={
            "type": "header", "format": TRACE_FORMAT, "version": 1,
            "spec": problem.source or problem.name, "spec_sha256": problem.sha256 or "",
            "robots": list(problem.robots), "sensors": list(problem.sensors),
            "policy": config.policy, "plan_latency": config.plan_latency,
            "engine": config.engine, "source": "ros-node", "map": rosmap.source,
            "time_step": rosmap.time_step, **(header or {})})
        self._seen: dict[Any, int] = {}
        self._inputs: Any = None
        self._changed = 0

    def _wait(self, until: float) -> str | None:
        """Sleep until ``until``; return a stop reason that came meanwhile."""
        while True:
            reason = self.bridge.stop_reason()
            if reason is not None:
                return reason
            left = until - self.clock.now()
            if left <= 0:
                return None
            self.clock.sleep(min(left, 0.05))

    def _arrive(self, t: int, due: float) -> tuple[Sample | None, str | None]:
        """Wait for every robot on its cell of step ``t``; return the sample, or a stop."""
        deadline = due + self.rosmap.node.arrival_timeout
        while True:
            reason = self.bridge.stop_reason()
            if reason is not None:
                return None, reason
            now = self.clock.now()
            smp = self.latest.sample(now)
            want = self.controller.cells
            away = [r for r in self.problem.robots if smp.cells[r] != want[r]]
            if not away:
                return smp, None
            if now >= deadline:
                topic = self.rosmap.node.waypoints(away[0], self.rosmap.robots[away[0]])
                raise RuntimeFault(self._late(t, away, smp, want),
                                   hint=f"check the robot's navigation (it follows {topic} and "
                                        "publishes its pose), the map's transform, or raise "
                                        "node.arrival_timeout in the map file")
            self.clock.sleep(POLL_S)

    def _late(self, t: int, away: list[str], smp: Sample, want: Mapping[str, Node]) -> str:
        what = []
        for r in away:
            if r in smp.outside:
                at = f"at world ({', '.join(f'{v:.3f}' for v in smp.outside[r][:2])}), " \
                     "outside the workspace"
            elif smp.cells[r] is None:
                at = f"without a pose on {self.rosmap.robots[r].topic}"
            else:
                at = f"on cell {_show(smp.cells[r])}"
            mine = "its start cell" if t == 0 else "its cell"
            what.append(f"robot {r!r} is {at}, not on {mine} {_show(want[r])}")
        when = "its start" if t == 0 else f"step {t}"
        return (f"{'; '.join(what)} {self.rosmap.node.arrival_timeout:g} s after {when}'s "
                "time")

    def run(self) -> NodeRun:
        """Run until a stop (signal, steps, lasso, master lost, fault); return the record."""
        run, cfg, dt = self.run_, self.config, self.rosmap.time_step
        start = self.clock.now()
        run.header["start_s"] = round(start, 6)
        due, t = start, 0
        try:
            while True:
                if cfg.steps is not None and t >= cfg.steps:
                    run.stop = "steps"
                    break
                reason = self._wait(due)
                if reason is None:
                    smp, reason = self._arrive(t, due)
                if reason is not None or smp is None:
                    run.stop = reason
                    break
                if self._closes(t, smp) and cfg.stop_at_lasso:
                    run.stop = "lasso"
                    break
                out = self.controller.step(t, smp.values, smp.locations)
                now = self.clock.now()
                self.bridge.publish(out, now, dt)
                run.steps.append(out.record)
                run.planning.extend(out.plans)
                run.events.extend(out.events)
                if cfg.checkpoint_every and self.out is not None \
                        and (t + 1) % cfg.checkpoint_every == 0:
                    run.write(self.out)
                t += 1
                due += dt
                if now > due:
                    run.events.append({"step": t, "type": "late", "by_s": round(now - due, 6)})
                    due = now
        except RuntimeFault as exc:
            run.stop, run.message = "fault", str(exc)
        return run

    def _closes(self, t: int, smp: Sample) -> bool:
        """Hash step ``t``'s state; return whether it closes a lasso (see the module)."""
        inputs = (tuple(sorted(smp.values.items())),
                  tuple(sorted(smp.locations.items(), key=str)))
        if inputs != self._inputs:
            # an earlier state can no longer close a lasso (its loop would hold the change)
            self._inputs, self._changed = inputs, t
            self._seen.clear()
        env = self.problem.environment
        if any(smp.values[s] != rule.normal for s, rule in env.items()):
            return False        # a response is pending: the environment is about to change
        key = self.controller.key(t, smp.values, smp.locations)
        j = self._seen.get(key)
        if j is None:
            self._seen[key] = t
            return False
        if t < self.config.lasso_after:
            return False
        self.run_.lasso_at = (t, j)
        return True
