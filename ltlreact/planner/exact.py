"""The ``exact`` planning engine: the product method alone.

The reference of the ``fast`` engine, for small instances and for checking
it. The method itself, and what it minimises, is
:mod:`ltlreact.planner.methods.product` (docs/planning.md, "Engines").
"""

from __future__ import annotations

from ltlreact.planner.methods.product.search import solve

__all__ = ["solve"]
