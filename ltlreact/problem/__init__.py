"""The problem layer: a spec, sensor values and cells -> robots, groups, Phi_redc, requests.

This is the one path from a checked spec to planning questions (Singh &
Saha, Sec. III-A). The CLI, the simulator, the manager, the checker and the
proofs all go through it:

- :mod:`ltlreact.problem.model`: :class:`Problem` (robots' transition
  systems, propositions, queries, groups, environment rules), frozen and
  validated at construction;
- :mod:`ltlreact.problem.build`: :func:`problem_from_spec` (*creategroup*
  and the robots' systems of a spec);
- :mod:`ltlreact.problem.reduce`: each query's status for sensor values
  and :func:`reduced_spec`, the only builder of ``Phi_redc``;
- :mod:`ltlreact.problem.request`: :class:`PlanRequest` for one group from
  given cells, its robots, and :func:`solve` (the planner's answer as a
  :class:`PlanOutcome`).

May import: ``ltlreact.errors``, ``ltlreact.logic``, ``ltlreact.spec``,
``ltlreact.ts``, ``ltlreact.workspace``, ``ltlreact.grouping`` and
``ltlreact.planner``; nothing above (manager, sim, cli, report).
"""

from __future__ import annotations

from ltlreact.problem.build import group_defs, located_sensors, problem_from_spec, query_defs
from ltlreact.problem.model import EnvRule, GroupDef, Problem, PropDef, QueryDef, ResponseRule
from ltlreact.problem.reduce import active_names, query_status, reduced_spec, sensor_values
from ltlreact.problem.request import (
    PlanFunction,
    PlanOutcome,
    PlanRequest,
    near_sensors,
    plan_group,
    plan_request,
    request_robots,
    solve,
)

__all__ = [
    "EnvRule",
    "GroupDef",
    "group_defs",
    "query_defs",
    "PlanFunction",
    "PlanOutcome",
    "PlanRequest",
    "Problem",
    "PropDef",
    "QueryDef",
    "ResponseRule",
    "active_names",
    "located_sensors",
    "near_sensors",
    "plan_group",
    "plan_request",
    "problem_from_spec",
    "query_status",
    "reduced_spec",
    "request_robots",
    "sensor_values",
    "solve",
]
