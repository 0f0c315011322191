"""The manager of Singh & Saha's framework (Algorithm 1) and its planning backends.

- :mod:`ltlreact.manager.core`: :class:`Manager`, Algorithm 1 per group in
  discrete time, with the ``wait`` and ``preempt`` re-planning policies;
- :mod:`ltlreact.manager.workers`: the backends that answer its planning
  requests, in-process or in worker processes.

May import: ``ltlreact.errors``, ``ltlreact.children``, ``ltlreact.ts``,
``ltlreact.problem``, ``ltlreact.planner`` and ``ltlreact.dispatcher``.
See docs/closed-loop.md.
"""

from __future__ import annotations

from ltlreact.manager.core import POLICIES, Backend, GroupState, Manager
from ltlreact.manager.workers import InProcessPlanner, WorkerPool

__all__ = ["Backend", "GroupState", "InProcessPlanner", "Manager", "POLICIES", "WorkerPool"]
