"""The manager: Algorithm 1 of Singh & Saha, per group, in discrete time.

Per group ``omega_p`` the manager keeps ``status_p[k]`` (the last known value
of each query's condition ``psi``), ``replan_p`` and ``ready_p``
(``update_flags``, lines 23-32). When the group is ready and must re-plan it
computes ``Phi_p^redc``, the conjunction of ``F G phi_k`` over the active
queries (``compute_spec_for_planning``, lines 33-39; the paper's
``◇□ phi``; built by :func:`ltlreact.problem.reduced_spec` through
:func:`ltlreact.problem.plan_request`), asks the planner for a plan of the group's robots from their
current cells, and hands the prefix and then the suffix to the dispatcher,
which repeats the suffix while nothing changes (lines 11-16).

Two re-planning policies:

* ``wait`` (the paper's): a group whose flags changed re-plans once its
  robots are *free*, i.e. have finished the current suffix loop; a group
  still in its prefix finishes the prefix and then one whole suffix loop.
  A group with no plan (none yet, nothing active, or planning failed) is
  always free.
* ``preempt``: a group re-plans at once, from its robots' current cells.

Timing: a plan requested at step ``t`` is applied at step
``t + plan_latency``; meanwhile the group's robots hold position. Planning
runs in a :class:`~ltlreact.manager.workers.WorkerPool` (parallel
processes) or in-process (:class:`~ltlreact.manager.workers.InProcessPlanner`).
A group whose planning fails (no plan, planner limit) holds position until
its flags change again; the other groups go on.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, Protocol

from ltlreact.dispatcher import Dispatcher
from ltlreact.errors import LtlreactError
from ltlreact.problem import (
    GroupDef,
    PlanOutcome,
    PlanRequest,
    Problem,
    active_names,
    near_sensors,
    plan_request,
    query_status,
)
from ltlreact.ts import Node

__all__ = ["POLICIES", "Backend", "GroupState", "Manager"]

#: The re-planning policies.
POLICIES = ("wait", "preempt")


class Backend(Protocol):
    """What the manager needs from a planning backend."""

    losses: list[dict[str, Any]]

    def submit(self, rid: int, request: PlanRequest) -> None: ...

    def result(self, rid: int) -> PlanOutcome: ...

    def close(self) -> None: ...


@dataclass
class GroupState:
    """The flags and bookkeeping of one group (Algorithm 1's group variables)."""

    group: GroupDef
    status: tuple[bool, ...]
    replan: bool = False
    ready: bool = False
    phase: str = "idle"            # idle | planning | executing | failed
    pending: tuple[int, int, PlanRequest] | None = None   # (request id, due step, request)
    plan_key: tuple[Any, ...] | None = None
    locs_used: tuple[tuple[str, Node | None], ...] = ()
    located: frozenset[str] = field(default_factory=frozenset)


def _jsonable(c: Node) -> Any:
    return list(c) if isinstance(c, tuple) else c


class Manager:
    """Algorithm 1 for every group; one :meth:`step` per time step."""

    def __init__(self, problem: Problem, dispatcher: Dispatcher, backend: Backend, *,
                 policy: str = "wait", plan_latency: int = 1, engine: str = "exact") -> None:
        if policy not in POLICIES:
            raise LtlreactError(f"policy={policy!r} is invalid",
                                hint=f"pass one of {', '.join(POLICIES)}")
        if isinstance(plan_latency, bool) or not isinstance(plan_latency, int) \
                or plan_latency < 0:
            raise LtlreactError(f"plan_latency={plan_latency!r} is invalid",
                                hint="pass an integer >= 0 (steps)")
        self.problem = problem
        self.dispatcher = dispatcher
        self.backend = backend
        self.policy = policy
        self.plan_latency = plan_latency
        self.engine = engine
        self.groups = {g.name: GroupState(group=g, status=(False,) * len(g.queries))
                       for g in problem.groups}
        self.planning_log: list[dict[str, Any]] = []
        self._rid = 0
        self._losses_seen = 0

    # -- Algorithm 1 -----------------------------------------------------------------------
    def update_flags(self, gs: GroupState, values: Mapping[str, bool],
                     locations: Mapping[str, Node | None]) -> None:
        """Update ``status``, ``replan`` and ``ready`` of one group from the sensors."""
        status = query_status(gs.group, values)
        if status != gs.status:
            gs.status = status
            gs.replan = True
        if gs.phase in ("executing", "planning"):
            used = dict(gs.locs_used if gs.phase == "executing" else gs.pending[2].locations
                        if gs.pending else ())
            for s in near_sensors(self.problem, gs.group, gs.status):
                if locations.get(s) != used.get(s):
                    gs.replan = True
        gs.ready = gs.pending is None and (self.policy == "preempt"
                                           or self.dispatcher.free(gs.group.name))

    def step(self, t: int, values: Mapping[str, bool],
             locations: Mapping[str, Node | None]) -> None:
        """Run one step of the loop of every group at time ``t``."""
        for gs in self.groups.values():
            self._collect(gs, t)
            self.update_flags(gs, values, locations)
            if gs.ready and gs.replan:
                self._replan(gs, t, locations)
                self._collect(gs, t)
        if len(self.backend.losses) > self._losses_seen:
            for loss in self.backend.losses[self._losses_seen:]:
                self.planning_log.append({"step": t, "outcome": "worker-lost", **loss})
            self._losses_seen = len(self.backend.losses)

    def _replan(self, gs: GroupState, t: int, locations: Mapping[str, Node | None]) -> None:
        g = gs.group
        gs.replan = False
        if not any(gs.status):
            self.dispatcher.hold(g.name, idle=True)
            gs.phase, gs.plan_key, gs.locs_used = "idle", None, ()
            self.planning_log.append({"step": t, "group": g.name, "active": [],
                                      "phi_redc": "true", "outcome": "idle",
                                      "robots": list(g.robots)})
            return
        request = plan_request(self.problem, g, gs.status,
                               starts=[self.dispatcher.cells[r] for r in g.robots],
                               locations=locations, engine=self.engine)
        self._rid += 1
        self.backend.submit(self._rid, request)
        self.dispatcher.hold(g.name)
        gs.pending = (self._rid, t + self.plan_latency, request)
        gs.phase = "planning"
        gs.ready = False

    def _collect(self, gs: GroupState, t: int) -> None:
        if gs.pending is None or gs.pending[1] > t:
            return
        rid, _due, request = gs.pending
        gs.pending = None
        out = self.backend.result(rid)
        g = gs.group
        record: dict[str, Any] = {
            "step": t, "requested": t - self.plan_latency, "group": g.name,
            "active": list(active_names(g, gs.status)),
            "phi_redc": request.formula, "robots": list(request.robots),
            "starts": [list(s) if isinstance(s, tuple) else s for s in request.starts],
            "locations": {s: (list(v) if isinstance(v, tuple) else v)
                          for s, v in request.locations},
            "outcome": {"ok": "planned"}.get(out.kind, out.kind), "engine": out.engine,
            "planning_s": round(out.seconds, 6), "cached": out.cached,
        }
        if out.kind == "ok":
            record.update(cost_prefix=out.cost_prefix, cost_suffix=out.cost_suffix,
                          prefix_length=len(out.joint_prefix),
                          suffix_length=len(out.joint_suffix), optimal=out.optimal,
                          plan={"prefix": {r: [js[i] for js in out.joint_prefix]
                                           for i, r in enumerate(out.robots)},
                                "suffix": {r: [js[i] for js in out.joint_suffix]
                                           for i, r in enumerate(out.robots)}})
            # the plan's joint states, for the report's trajectory figures (docs/report.md)
            record.update(prefix=[[_jsonable(c) for c in js] for js in out.joint_prefix],
                          suffix=[[_jsonable(c) for c in js] for js in out.joint_suffix])
            self.dispatcher.load(g.name, out.robots, out.joint_prefix, out.joint_suffix)
            gs.phase, gs.plan_key, gs.locs_used = "executing", request.key, request.locations
        else:
            record["message"] = out.message
            self.dispatcher.hold(g.name)
            gs.phase, gs.plan_key, gs.locs_used = "failed", request.key, request.locations
        self.planning_log.append(record)

    def snapshot(self, t: int) -> tuple[Any, ...]:
        """Return the manager's state at ``t`` as a hashable value (times made relative)."""
        out = []
        for gs in self.groups.values():
            pend = None if gs.pending is None else (gs.pending[1] - t, gs.pending[2].key)
            out.append((gs.status, gs.replan, gs.phase, pend, gs.plan_key, gs.locs_used))
        return tuple(out)
