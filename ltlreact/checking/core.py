"""The full check of a spec: :mod:`ltlreact.spec`'s checks, the planner's, and the groups.

On top of the spec-level checks it runs the product-emptiness check (each
query's ``F G phi``, what the manager plans for while psi holds, Sec.
III-A2, must have a lasso of the robots of ``Sigma_i``), then, when every
query passes it, the activation-set check
(:mod:`ltlreact.checking.activation`: every conjunction the environment can
make active has a plan) and the warnings (:mod:`ltlreact.checking.lint`).
:func:`check_file` is what ``ltlreact check`` prints.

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

from ltlreact.checking.activation import (
    ActivationError,
    ActivationLimits,
    GroupActivation,
    activation_check,
)
from ltlreact.checking.feasibility import Feasibility
from ltlreact.checking.lint import CheckWarning, lint
from ltlreact.errors import Location, LtlreactError, SpecError
from ltlreact.grouping import sigma
from ltlreact.logic import spot_adapter as sa
from ltlreact.planner import Limits as PlanLimits
from ltlreact.planner import PlannerCache
from ltlreact.planner.model import DEFAULT_LIMITS
from ltlreact.problem import Problem, group_defs, problem_from_spec
from ltlreact.spec import Limits, Spec, Validation, error_json, validate_file, validate_text
from ltlreact.spec.collector import short

__all__ = ["CheckResult", "Checked", "check_file", "check_text", "check_validation",
           "product_check"]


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
    warnings: tuple[CheckWarning, ...] = ()
    activation: tuple[GroupActivation, ...] = ()

    def to_json(self) -> dict[str, Any]:
        """Return the JSON object of ``ltlreact check --json`` for this file."""
        return {
            "file": self.file,
            "valid": self.valid,
            "errors": [_error_json(e) for e in self.errors],
            "groups": [list(g) for g in self.groups],
            "group_robots": [list(g) for g in self.group_robots],
            "notes": list(self.notes),
            "warnings": [w.to_json() for w in self.warnings],
            "activation": [a.to_json() for a in self.activation],
        }


def _error_json(e: SpecError) -> dict[str, Any]:
    doc = error_json(e)
    if isinstance(e, ActivationError):
        doc.update(e.extra_json())
    return doc


@dataclass(frozen=True)
class Checked:
    """Everything the checks above :mod:`ltlreact.spec` found in one spec text."""

    spec: Spec | None
    errors: tuple[SpecError, ...] = ()
    notes: tuple[str, ...] = ()
    warnings: tuple[CheckWarning, ...] = ()
    activation: tuple[GroupActivation, ...] = ()


def check_file(path: str | Path, *, limits: Limits | None = None, product: bool = True,
               activation: ActivationLimits | None = None) -> CheckResult:
    """Check the spec file ``path``; return every located error, or the groups.

    Never raises for a bad or unreadable spec (only when Spot is missing).
    ``product=False`` skips the checks that need the planner (the product
    check and the activation-set check); ``activation`` bounds the latter.
    """
    file = str(Path(path))
    lim = limits or Limits()
    got = check_validation(validate_file(path, limits=lim), product=product, limits=lim,
                           activation=activation, file=file)
    if got.spec is None:
        return CheckResult(file=file, valid=False, errors=got.errors, notes=got.notes,
                           warnings=got.warnings, activation=got.activation)
    groups = group_defs(got.spec)
    return CheckResult(file=file, valid=True,
                       groups=tuple(tuple(q.name for q in g.queries) for g in groups),
                       group_robots=tuple(g.robots for g in groups), notes=got.notes,
                       spec=got.spec, warnings=got.warnings, activation=got.activation)


def check_text(text: str, *, file: str | None = None, base_dir: Path | None = None,
               limits: Limits | None = None, sha256: str | None = None,
               product: bool = True, activation: ActivationLimits | None = None
               ) -> tuple[Spec | None, list[SpecError], list[str]]:
    """Check spec ``text`` like :func:`ltlreact.spec.check_text`, then (``product``) the planner's.

    Return ``(spec or None, errors, notes)``; never raise for bad input
    (:func:`check_validation` gives the warnings and counts too).
    """
    lim = limits or Limits()
    v = validate_text(text, file=file, base_dir=base_dir, limits=lim, sha256=sha256)
    got = check_validation(v, product=product, limits=lim, activation=activation, file=file)
    return got.spec, list(got.errors), list(got.notes)


def check_validation(v: Validation, *, product: bool = True, limits: Limits | None = None,
                     activation: ActivationLimits | None = None,
                     file: str | None = None) -> Checked:
    """Run the planner's checks on a validated spec (product, then activation sets) and lint it.

    The activation-set check runs only when every query passed the product
    check (an unplannable query makes every set holding it unplannable).
    """
    lim = limits or Limits()
    errors = list(v.errors)
    notes: list[str] = []
    warnings: list[CheckWarning] = []
    infos: list[GroupActivation] = []
    if v.spec is None:
        return Checked(None, tuple(errors))
    active: dict[str, bool] | None = None
    if product:
        feas = Feasibility(problem_from_spec(v.spec))
        more, notes = product_check(v.spec, v.phi_locations, budget_s=lim.product_check_s,
                                    cache=feas)
        errors += more
        if not errors:
            more, extra, infos, active = activation_check(
                v.spec, feas.problem, v.phi_locations, limits=activation, cache=feas)
            errors += more
            notes += extra
        elif more:
            notes.append("activation sets not checked: a query has no plan on its own")
    warnings = lint(v.spec, v.phi_locations, file=file, can_be_active=active)
    return Checked(None if errors else v.spec, tuple(errors), tuple(notes), tuple(warnings),
                   tuple(infos))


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
                  *, cache: PlannerCache | Feasibility | None = None,
                  budget_s: float | None = None, problem: Problem | None = None
                  ) -> tuple[list[SpecError], list[str]]:
    """Check that each query's phi has an infinite run on the robots that can serve it.

    Calls :func:`ltlreact.planner.feasible` (through
    :class:`~ltlreact.checking.feasibility.Feasibility`) on ``F G phi`` for
    the robots of ``Sigma_i``, their systems from the problem layer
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
    errors: list[SpecError] = []
    notes: list[str] = []
    sig = sigma(spec)
    if isinstance(cache, Feasibility):
        feas = cache
    else:
        feas = Feasibility(problem if problem is not None else problem_from_spec(spec), cache)
    problem = feas.problem
    deadline = None if budget_s is None else time.monotonic() + budget_s
    skipped: list[str] = []
    for q in spec.queries:
        robots_of = [r for r in spec.robots if r in sig[q.name]]
        if not robots_of:
            continue  # phi names no proposition: satisfiable as LTL means trivially served
        for locs in _candidate_locations(spec, q.phi):
            config = [(r, problem.robots[r].start) for r in robots_of]
            left = None if deadline is None else deadline - time.monotonic()
            if left is not None and left <= 0:
                skipped.append(q.name)
                break
            limits = DEFAULT_LIMITS if left is None else PlanLimits(
                time_limit_s=left, translate_timeout_s=left)
            try:
                ok = feas.feasible(config, locs, f"F G ({q.phi})", limits=limits)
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
