"""Planning requests: one group's robots, from given cells, for its reduced spec.

A :class:`PlanRequest` is the whole question the manager (and ``ltlreact
plan``) asks the planner for one group: the robots, their start cells, the
reduced spec and the locations of the sensors that ``near_sensor``
propositions follow. :func:`plan_request` builds it from a group's status;
:func:`request_robots` gives the robots' transition systems for it;
:func:`plan_group` plans it (raising the planner's errors) and :func:`solve`
turns the answer into a :class:`PlanOutcome` (what a worker process sends
back: a plan as joint states, or why there is none).

>>> from ltlreact.spec import load_spec
>>> from ltlreact.problem import problem_from_spec
>>> pb = problem_from_spec(load_spec("examples/surveillance/spec.yaml"))
>>> g2 = pb.groups[1]
>>> req = plan_request(pb, g2, (True, False), starts=[pb.robots["r3"].start], locations={})
>>> req.robots, req.formula == f"FG({g2.queries[0].phi})"
(('r3',), True)
>>> out = solve(pb, req)
>>> out.kind, out.cost_suffix > 0
('ok', True)
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from ltlreact.errors import LtlreactError, NoPlan, PlannerLimit
from ltlreact.planner import Limits, Objective, Plan, PlannerCache, plan
from ltlreact.problem.model import GroupDef, Problem
from ltlreact.problem.reduce import reduced_spec
from ltlreact.ts import Node, RobotTS

__all__ = ["PlanRequest", "PlanOutcome", "PlanFunction", "near_sensors", "plan_request",
           "request_robots", "plan_group", "solve"]

#: ``plan_fn(robots, formula, engine=..., limits=..., cache=...)`` returns a planner ``Plan``
#: (the default is :func:`ltlreact.planner.plan`; tests inject faulty ones).
PlanFunction = Callable[..., Any]


@dataclass(frozen=True)
class PlanRequest:
    """One planning call: a group's robots from ``starts`` for ``formula``.

    >>> req = PlanRequest(group="g", robots=("r1",), starts=((0, 0),), formula="F G p",
    ...                   locations=(), engine="exact")
    >>> req.key[0]
    'F G p'
    """

    group: str
    robots: tuple[str, ...]
    starts: tuple[Node, ...]
    formula: str
    locations: tuple[tuple[str, Node | None], ...]
    engine: str

    @property
    def key(self) -> tuple[Any, ...]:
        """Return the cache key: formula, robot starts, labels (via locations), engine."""
        return (self.formula, self.robots, self.starts, self.locations, self.engine)


@dataclass(frozen=True)
class PlanOutcome:
    """What a planning call gave: a plan as joint states, or why there is none.

    ``kind`` is ``ok``, ``no-plan``, ``limit`` or ``error``.
    """

    kind: str
    robots: tuple[str, ...] = ()
    joint_prefix: tuple[tuple[Node, ...], ...] = ()
    joint_suffix: tuple[tuple[Node, ...], ...] = ()
    cost_prefix: int = 0
    cost_suffix: int = 0
    engine: str = ""
    optimal: bool = True
    seconds: float = 0.0
    message: str = ""
    cached: bool = field(default=False, compare=False)


def near_sensors(problem: Problem, group: GroupDef, status: Sequence[bool]) -> frozenset[str]:
    """Return the sensors whose location moves a proposition of an active query."""
    props = set().union(*(q.props for q, on in zip(group.queries, status, strict=True) if on))
    return frozenset(s for p in props if (s := problem.props[p].near_sensor) is not None)


def plan_request(problem: Problem, group: GroupDef, status: Sequence[bool], *,
                 starts: Sequence[Node], locations: Mapping[str, Node | None],
                 engine: str = "fast") -> PlanRequest:
    """Return the request for ``group`` at ``status`` from ``starts`` (one per robot)."""
    if len(starts) != len(group.robots):
        raise LtlreactError(f"{len(starts)} start cells for the {len(group.robots)} robots "
                            f"of {group.name}", hint="give one start cell per robot")
    locs = tuple((s, locations.get(s)) for s in sorted(near_sensors(problem, group, status)))
    return PlanRequest(group=group.name, robots=tuple(group.robots), starts=tuple(starts),
                       formula=reduced_spec(group.queries, status), locations=locs,
                       engine=engine)


def request_robots(problem: Problem, request: PlanRequest) -> list[RobotTS]:
    """Return the transition systems of the request's robots, from its start cells."""
    locs = dict(request.locations)
    return [problem.robot_at(r, s, locs)
            for r, s in zip(request.robots, request.starts, strict=True)]


def plan_group(problem: Problem, request: PlanRequest, *, objective: Objective | None = None,
               limits: Limits | None = None, cache: PlannerCache | None = None) -> Plan:
    """Return the planner's plan for ``request``; raise NoPlan or PlannerLimit like it."""
    kwargs: dict[str, Any] = {"engine": request.engine}
    if objective is not None:
        kwargs["objective"] = objective
    if limits is not None:
        kwargs["limits"] = limits
    if cache is not None:
        kwargs["cache"] = cache
    return plan(request_robots(problem, request), request.formula, **kwargs)


def _failed(kind: str, request: PlanRequest, t0: float, message: str) -> PlanOutcome:
    return PlanOutcome(kind, robots=request.robots, engine=request.engine,
                       seconds=time.perf_counter() - t0, message=message)


def solve(problem: Problem, request: PlanRequest, plan_fn: PlanFunction | None = None,
          limits: Any = None, cache: PlannerCache | None = None) -> PlanOutcome:
    """Plan ``request`` now and return its outcome (planner errors become outcomes)."""
    t0 = time.perf_counter()
    try:
        if plan_fn is None:
            got = plan_group(problem, request, limits=limits, cache=cache)
        else:
            kwargs: dict[str, Any] = {"engine": request.engine}
            if limits is not None:
                kwargs["limits"] = limits
            got = plan_fn(request_robots(problem, request), request.formula, **kwargs)
    except NoPlan as exc:
        return _failed("no-plan", request, t0, exc.message)
    except PlannerLimit as exc:
        return _failed("limit", request, t0, exc.message)
    except LtlreactError as exc:
        return _failed("error", request, t0, str(exc))
    seconds = time.perf_counter() - t0
    order = tuple(got.robots)
    idx = [order.index(r) for r in request.robots]
    pre = tuple(tuple(js[i] for i in idx) for js in got.joint_prefix)
    suf = tuple(tuple(js[i] for i in idx) for js in got.joint_suffix)
    return PlanOutcome("ok", robots=request.robots, joint_prefix=pre, joint_suffix=suf,
                       cost_prefix=int(got.cost_prefix), cost_suffix=int(got.cost_suffix),
                       engine=str(got.engine), optimal=bool(got.optimal), seconds=seconds)
