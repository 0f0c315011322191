"""ltlreact: online planning and independent monitoring for reactive multi-robot systems.

Implements Singh & Saha, "An Online Planning Framework for Multi-Robot
Systems with LTL Specification": specs are conjunctions of queries
``G(psi -> F(phi W !psi))``.
"""

__version__ = "0.1.0"

__all__ = ["__version__"]
