"""Public Hypothesis strategies for fuzzing ltlreact's closed loop, planner and manager.

Import them into your own pytest suites (docs/fuzzing.md):

- environment schedules for a spec that honour its environment model and the
  paper's assumption: :func:`finite_schedules`, :func:`periodic_schedules`,
  :func:`schedules` (``finite`` / ``periodic`` / ``both``), with dense bursts
  (:func:`event_gaps`) and intruder walks (:func:`intruder_walks`);
- random specs in the fragment over random small workspaces:
  :func:`random_specs`, :func:`spec_texts`, with formulas from
  :func:`ltl_formulas` and :func:`bool_formulas`.

May import: ``ltlreact.errors``, ``ltlreact.ts``, ``ltlreact.spec``,
``ltlreact.problem`` and ``ltlreact.sim`` (never ``fuzz``, ``report`` or
``cli``).
"""

from __future__ import annotations

from ltlreact.testing.schedules import (
    EnvironmentModel,
    environment_model,
    event_gaps,
    finite_schedules,
    intruder_walks,
    periodic_schedules,
    schedules,
)
from ltlreact.testing.specs import bool_formulas, ltl_formulas, random_specs, spec_texts

__all__ = ["EnvironmentModel", "bool_formulas", "environment_model", "event_gaps",
           "finite_schedules", "intruder_walks", "ltl_formulas", "periodic_schedules",
           "random_specs", "schedules", "spec_texts"]
