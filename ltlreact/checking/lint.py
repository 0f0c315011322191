"""Warnings of ``ltlreact check``: a valid spec that may still not do what it says.

A warning never makes a spec invalid (exit 0); docs/spec-format.md lists them:

- ``next-or-negation``: a query's ``then`` uses ``X`` or negates a proposition
  (in negation normal form). The dispatcher inserts waits (a robot holds its
  cell until another has passed), so the executed run is the plan with some
  states repeated: a formula that counts steps (``X``) or forbids a cell
  (``G !p``: a robot waiting on ``p``'s cell) can be violated by a run whose
  plan satisfied it.
- ``unused-proposition``: a proposition no query's ``then`` names (no plan
  will make it true on purpose; a response that needs it may never complete).
- ``unread-sensor``: a sensor no query's ``when`` reads (and no ``near_sensor``
  proposition follows).
- ``never-active``: a query whose ``when`` is false at every valuation the
  environment can reach (:func:`ltlreact.checking.activation.reachable_values`).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from ltlreact.errors import Location
from ltlreact.logic import spot_adapter as sa
from ltlreact.logic.boolexpr import condition_names
from ltlreact.spec import Spec

__all__ = ["CheckWarning", "lint"]


@dataclass(frozen=True)
class CheckWarning:
    """One warning: a code, what it is about, where, and what to do."""

    code: str
    message: str
    hint: str
    location: Location | None = None

    def __str__(self) -> str:
        where = f"{self.location}: " if self.location and str(self.location) else ""
        return f"{where}{self.message}\n  hint: {self.hint}"

    def to_json(self) -> dict[str, Any]:
        """Return the warning's object in ``check --json``'s ``warnings`` list."""
        loc = self.location
        return {"code": self.code, "file": loc.file if loc else None,
                "line": loc.line if loc else None, "column": loc.column if loc else None,
                "path": loc.path if loc else None, "message": self.message, "hint": self.hint}


def lint(spec: Spec, phi_locations: Mapping[str, Location | None] | None = None,
         file: str | None = None, can_be_active: Mapping[str, bool] | None = None
         ) -> list[CheckWarning]:
    """Return the warnings of ``spec`` (see the module docstring), in spec order."""
    where = phi_locations or {}
    top = Location(file=file) if file else None
    out: list[CheckWarning] = []
    used_props: set[str] = set()
    read_sensors: set[str] = set()
    for q in spec.queries:
        used_props |= sa.atoms(q.phi)
        read_sensors |= condition_names(q.psi)
        uses_next, negated = sa.next_and_negated(q.phi)
        negated &= set(spec.propositions)
        if uses_next or negated:
            what = []
            if uses_next:
                what.append("uses X")
            if negated:
                what.append(f"negates {', '.join(sorted(negated))}")
            out.append(CheckWarning(
                "next-or-negation",
                f"query {q.name}: its `then` {' and '.join(what)}; the dispatcher's inserted "
                "waits (a robot holding its cell while another passes) repeat states of the "
                "plan, which can break a formula that counts steps or forbids a cell",
                "prefer F, G F and U over X; keep forbidden cells off the robots' paths, "
                "or check the closed loop with `ltlreact run`/`fuzz`",
                where.get(q.name) or top))
        if can_be_active is not None and not can_be_active.get(q.name, True):
            out.append(CheckWarning(
                "never-active",
                f"query {q.name} is never active: its `when` is false at every sensor "
                "valuation the environment can reach",
                "check its `when` against the sensors' initial values and `environment`",
                where.get(q.name) or top))
    in_responses = {step.prop for e in spec.environment.values() for step in e.response}
    for p in spec.propositions:
        if p not in used_props:
            extra = " (a response needs it: nothing plans it)" if p in in_responses else ""
            out.append(CheckWarning(
                "unused-proposition", f"proposition {p} is used by no query's `then`{extra}",
                "use it in a `then`, or remove it", top))
    located = {p.near_sensor for p in spec.propositions.values() if p.near_sensor}
    for s in spec.sensors:
        if s not in read_sensors and s not in located:
            out.append(CheckWarning(
                "unread-sensor", f"sensor {s} is read by no query's `when`",
                "use it in a `when`, or remove it", top))
    return out
