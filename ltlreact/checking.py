"""The full check of a spec: :mod:`ltlreact.spec`'s checks, the planner's, and the groups.

This module sits above the planner and the problem layer: it imports
:mod:`ltlreact.spec`, :mod:`ltlreact.grouping`, :mod:`ltlreact.problem` and
:mod:`ltlreact.planner`.
On top of the spec-level checks it runs the product-emptiness check: each
query's ``F G phi`` (what the manager plans for while psi holds, Sec. III-A2)
must have a lasso of the robots of ``Sigma_i``. :func:`check_file` is what
``ltlreact check`` prints.

>>> check_file("examples/surveillance/spec.yaml").groups
(('phi1', 'phi3', 'phi4', 'phi5'), ('phi2', 'phi6'))
"""

from __future__ import annotations

import itertools
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ltlreact.errors import Location, LtlreactError, SpecError
from ltlreact.grouping import sigma
from ltlreact.logic import spot_adapter as sa
from ltlreact.planner import Limits as PlanLimits
from ltlreact.planner import PlannerCache, feasible
from ltlreact.planner.model import DEFAULT_LIMITS
from ltlreact.problem import Problem, group_defs, problem_from_spec
from ltlreact.spec import Limits, Spec, Validation, error_json, validate_file, validate_text
from ltlreact.spec.collector import short

__all__ = ["CheckResult", "check_file", "check_text", "product_check"]


@dataclass(frozen=True)
class CheckResult:
    """The outcome of checking one spec file."""

    file: str
    valid: bool
    errors: tuple[SpecError, ...] = ()
    groups: tuple[tuple[str, ...], ...] = ()
    group_robots: tuple[tuple[str, ...], ...] = ()
    notes: tuple[str, ...] = ()
    spec: Spec | None = field(default=None, repr=False, compare=False)

    def to_json(self) -> dict[str, Any]:
        """Return the JSON object of ``ltlreact check --json`` for this file."""
        return {
            "file": self.file,
            "valid": self.valid,
            "errors": [error_json(e) for e in self.errors],
            "groups": [list(g) for g in self.groups],
            "group_robots": [list(g) for g in self.group_robots],
            "notes": list(self.notes),
        }


def check_file(path: str | Path, *, limits: Limits | None = None,
               product: bool = True) -> CheckResult:
    """Check the spec file ``path``; return every located error, or the groups.

    Never raises for a bad or unreadable spec (only when Spot is missing).
    ``product=False`` skips the product-emptiness check.
    """
    file = str(Path(path))
    lim = limits or Limits()
    spec, errors, notes = _finish(validate_file(path, limits=lim), product, lim)
    if spec is None:
        return CheckResult(file=file, valid=False, errors=tuple(errors), notes=tuple(notes))
    groups = group_defs(spec)
    return CheckResult(file=file, valid=True,
                       groups=tuple(tuple(q.name for q in g.queries) for g in groups),
                       group_robots=tuple(g.robots for g in groups), notes=tuple(notes),
                       spec=spec)


def check_text(text: str, *, file: str | None = None, base_dir: Path | None = None,
               limits: Limits | None = None, sha256: str | None = None,
               product: bool = True) -> tuple[Spec | None, list[SpecError], list[str]]:
    """Check spec ``text`` like :func:`ltlreact.spec.check_text`, then (``product``) the product.

    Return ``(spec or None, errors, notes)``; never raise for bad input.
    """
    lim = limits or Limits()
    v = validate_text(text, file=file, base_dir=base_dir, limits=lim, sha256=sha256)
    return _finish(v, product, lim)


def _finish(v: Validation, product: bool, limits: Limits
            ) -> tuple[Spec | None, list[SpecError], list[str]]:
    """Run the product check on a validated spec; return ``(spec or None, errors, notes)``."""
    errors = list(v.errors)
    notes: list[str] = []
    if product and v.spec is not None:
        more, notes = product_check(v.spec, v.phi_locations, budget_s=limits.product_check_s)
        errors += more
    return (None if errors else v.spec), errors, notes


def _candidate_locations(spec: Spec, phi: str) -> list[dict[str, Any]]:
    """Return sensor locations to check a phi with ``near_sensor`` propositions at.

    For each sensor bound to a proposition of ``phi``: its environment
    ``entries`` (where the target may appear) or else its spec location; at
    most 16 combinations.
    """
    per: list[list[tuple[str, Any]]] = []
    for a in sorted(sa.atoms(phi)):
        s = spec.propositions[a].near_sensor
        if s is None or any(x[0][0] == s for x in per if x):
            continue
        env = spec.environment.get(s)
        if env is not None and env.location is not None:
            per.append([(s, c) for c in env.location.entries])
        else:
            per.append([(s, spec.sensors[s].location)])
    return [dict(combo) for combo in itertools.islice(itertools.product(*per), 16)]


def product_check(spec: Spec, phi_locations: Mapping[str, Location | None] | None = None,
                  *, cache: PlannerCache | None = None, budget_s: float | None = None
                  ) -> tuple[list[SpecError], list[str]]:
    """Check that each query's phi has an infinite run on the robots that can serve it.

    Calls :func:`ltlreact.planner.feasible` on ``F G phi`` for the robots of
    ``Sigma_i``, their systems from the problem layer
    (:meth:`ltlreact.problem.Problem.robot_at`); a phi with ``near_sensor``
    propositions is checked with the sensor at each of its environment entry
    cells (or its spec location).
    Return an error for every infeasible query, placed at
    ``phi_locations[name]``, and notes about checks not concluded. With
    ``budget_s`` the whole check (translations and searches) stops after that
    many seconds, noting the queries it did not conclude: a formula the reader
    accepts can still make the product large (``X X ... X p`` on a big grid),
    and ``check`` must answer.
    """
    where = phi_locations or {}
    cache = PlannerCache() if cache is None else cache
    errors: list[SpecError] = []
    notes: list[str] = []
    sig = sigma(spec)
    problem: Problem = problem_from_spec(spec)
    deadline = None if budget_s is None else time.monotonic() + budget_s
    skipped: list[str] = []
    for q in spec.queries:
        robots_of = [r for r in spec.robots if r in sig[q.name]]
        if not robots_of:
            continue  # phi names no proposition: satisfiable as LTL means trivially served
        for locs in _candidate_locations(spec, q.phi):
            robots = [problem.robot_at(r, problem.robots[r].start, locs) for r in robots_of]
            left = None if deadline is None else deadline - time.monotonic()
            if left is not None and left <= 0:
                skipped.append(q.name)
                break
            limits = DEFAULT_LIMITS if left is None else PlanLimits(
                time_limit_s=left, translate_timeout_s=left)
            try:
                ok = feasible(robots, f"F G ({q.phi})", cache=cache, limits=limits)
            except LtlreactError as exc:
                notes.append(f"{q.name}: product check not concluded: {exc.message}")
                break
            if not ok:
                at = "".join(f" with {s} at {short(c)}" for s, c in locs.items())
                errors.append(SpecError(
                    f"phi of {q.name} is satisfiable, but no infinite run of the robots that "
                    f"can serve it ({', '.join(robots_of)}) satisfies it{at}",
                    hint="check the cells, obstacles and motions of its propositions, "
                         "and which robots serve them",
                    location=where.get(q.name)))
                break
    if skipped:
        notes.append(f"{', '.join(skipped)}: product check not concluded: the check's "
                     f"{budget_s:g} s were spent")
    return errors, notes
