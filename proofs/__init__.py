"""Machine checks behind Theorem III.3 of Singh & Saha (docs/theory.md).

Four checks, each a function returning a :class:`CheckResult`:

1. :func:`check_fragment`: ``G(psi -> F(phi W !psi))`` is ``FG psi -> FG phi`` (Spot).
2. :func:`check_reduction`: once the environment is constant, ``Phi`` is the
   manager's ``Phi_redc`` (Spot; and ``ltlreact.problem.reduced_spec`` on the examples).
3. :func:`check_grouping`: groups with disjoint robots plan separately, under
   the side condition on shared propositions (Spot; ``ltlreact.grouping``).
4. :func:`check_protocol`: Algorithm 1 as a Promela model (``manager.pml``),
   model-checked with Spin under the ``wait`` and ``preempt`` policies.

``ltlreact prove`` runs them (:func:`proofs.runner.run`). The package uses
Spot directly (``proofs/_spot.py``), not through ltlreact's adapter, so the
checks do not depend on the code they justify.
"""

from __future__ import annotations

from proofs._result import CheckResult, Step
from proofs.fragment import check_fragment
from proofs.grouping import check_grouping
from proofs.protocol import check_protocol
from proofs.reduction import check_reduction

__all__ = ["CheckResult", "Step", "check_fragment", "check_grouping", "check_protocol",
           "check_reduction"]
