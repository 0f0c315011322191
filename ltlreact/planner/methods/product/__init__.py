"""The ``product`` method: on-the-fly product of the joint system and the automaton, Dijkstra.

:mod:`.product` holds :class:`Product` (the lazy product of Singh & Saha,
Appendix A), :mod:`.search` the exact search over it (the ``exact``
engine) and the emptiness check behind :func:`ltlreact.planner.feasible`.
Plain Python only: this method has no compiled backend.

May import: ``ltlreact.errors``, ``ltlreact.logic``, ``ltlreact.ts``, the
planner's ``model``, ``cache``, ``graphs`` and :mod:`ltlreact.planner.methods`.
"""

from __future__ import annotations

from ltlreact.planner.methods import Problem
from ltlreact.planner.methods.product.product import Product, explain_no_plan, needed_robots
from ltlreact.planner.methods.product.search import explore, nonempty, solve
from ltlreact.planner.model import Plan

__all__ = ["Product", "explain_no_plan", "needed_robots", "explore", "nonempty", "solve",
           "ProductMethod", "METHOD"]


class ProductMethod:
    """The ``product`` method: any formula, any objective, on the translated automaton."""

    name = "product"

    def applies(self, problem: Problem) -> bool:
        """Return whether the formula is translated (the product needs the automaton)."""
        return problem.buchi is not None

    def solve(self, problem: Problem) -> Plan:
        """Return the exact engine's plan (``Plan.stats`` as :func:`.search.solve` sets them)."""
        if problem.buchi is None:
            raise ValueError("the product method needs the automaton")
        return solve(problem.robots, problem.buchi, objective=problem.objective,
                     limits=problem.limits, cache=problem.cache, deadline=problem.deadline)


#: The method object the portfolio uses.
METHOD = ProductMethod()
