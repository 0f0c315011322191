"""ltlreact: online planning and independent monitoring for reactive multi-robot systems.

Implements Singh & Saha, "An Online Planning Framework for Multi-Robot
Systems with LTL Specification": specs are conjunctions of queries
``G(psi -> F(phi W !psi))``.

The package root holds only the version; CONTRIBUTING.md draws the
packages below it and the order in which they may import each other
(tests/test_layering.py checks it).
"""

__version__ = "0.1.0"

__all__ = ["__version__"]
