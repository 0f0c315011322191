"""The checks of a spec that need the planner, and ``check_file`` (what ``ltlreact check`` prints).

- :mod:`ltlreact.checking.core`: :func:`check_file`, :func:`check_text`,
  :class:`CheckResult` and the product-emptiness check (each query alone);
- :mod:`ltlreact.checking.activation`: the activation-set check (every
  conjunction of ``FG phi_k`` the environment can make active has a plan);
- :mod:`ltlreact.checking.lint`: the warnings.

Sits above the problem layer and the planner: may import ``ltlreact.errors``,
``logic``, ``spec``, ``ts``, ``grouping``, ``problem`` and ``planner``.

>>> check_file("examples/surveillance/spec.yaml").groups
(('phi1', 'phi3', 'phi4', 'phi5'), ('phi2', 'phi6'))
"""

from __future__ import annotations

from ltlreact.checking.activation import (
    ActivationError,
    ActivationLimits,
    GroupActivation,
    activation_check,
    reachable_values,
)
from ltlreact.checking.core import (
    Checked,
    CheckResult,
    check_file,
    check_text,
    check_validation,
    product_check,
)
from ltlreact.checking.lint import CheckWarning, lint

__all__ = ["ActivationError", "ActivationLimits", "CheckResult", "CheckWarning", "Checked",
           "GroupActivation", "activation_check", "check_file", "check_text",
           "check_validation", "lint", "product_check", "reachable_values"]
