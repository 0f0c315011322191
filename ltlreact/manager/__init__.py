"""The manager of Singh & Saha's framework (Algorithm 1) and its planning backends.

See :mod:`ltlreact.manager.core` and docs/closed-loop.md.
"""

from __future__ import annotations

from ltlreact.manager.core import POLICIES, GroupState, Manager, compute_spec_for_planning
from ltlreact.manager.problem import EnvRule, GroupDef, Problem, PropDef, QueryDef, ResponseRule
from ltlreact.manager.workers import (
    InProcessPlanner,
    PlanOutcome,
    PlanRequest,
    WorkerPool,
    solve,
)

__all__ = [
    "EnvRule",
    "GroupDef",
    "GroupState",
    "InProcessPlanner",
    "Manager",
    "POLICIES",
    "PlanOutcome",
    "PlanRequest",
    "Problem",
    "PropDef",
    "QueryDef",
    "ResponseRule",
    "WorkerPool",
    "compute_spec_for_planning",
    "solve",
]
