"""The reduced spec of a group for the current sensor values (Singh & Saha, Sec. III-A2).

``Phi_redc`` is the conjunction of ``FG(phi_k)`` over the queries of the
group whose Boolean condition ``psi_k`` holds now (``true`` when none does):
Algorithm 1's ``compute_spec_for_planning`` (lines 33-39). It is built in
exactly one place, :func:`reduced_spec`; the manager, ``ltlreact plan``, the
report's checks and ``proofs/reduction.py`` all call it.

>>> from ltlreact.spec import load_spec
>>> from ltlreact.problem import problem_from_spec
>>> pb = problem_from_spec(load_spec("examples/surveillance/spec.yaml"))
>>> g1 = pb.groups[0]
>>> query_status(g1, sensor_values(pb, {}))
(True, False, False, False)
>>> status = query_status(g1, sensor_values(pb, {"intrusion": True}))
>>> active_names(g1, status)
('phi1', 'phi3')
>>> phi1, phi3 = g1.queries[0].phi, g1.queries[1].phi
>>> reduced_spec(g1.queries, status) == f"FG({phi1}) & FG({phi3})"
True
>>> reduced_spec(g1.queries, (False,) * 4)
'true'
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from ltlreact.errors import LtlreactError
from ltlreact.problem.model import GroupDef, Problem, QueryDef

__all__ = ["sensor_values", "query_status", "active_names", "reduced_spec"]


def sensor_values(problem: Problem, given: Mapping[str, bool]) -> dict[str, bool]:
    """Return every sensor's value: ``given`` where it says, the initial value elsewhere."""
    unknown = sorted(set(given) - set(problem.sensors))
    if unknown:
        raise LtlreactError(f"unknown sensors {unknown}",
                            hint=f"the spec's sensors are {sorted(problem.sensors)}")
    values = {name: bool(v) for name, v in problem.sensors.items()}
    values.update({k: bool(v) for k, v in given.items()})
    return values


def query_status(group: GroupDef, values: Mapping[str, bool]) -> tuple[bool, ...]:
    """Return whether each query's ``psi`` holds at ``values`` (Algorithm 1's ``status_p``)."""
    return tuple(bool(q.condition(values)) for q in group.queries)


def active_names(group: GroupDef, status: Sequence[bool]) -> tuple[str, ...]:
    """Return the names of the group's queries that ``status`` marks active."""
    return tuple(q.name for q, on in zip(group.queries, status, strict=True) if on)


def reduced_spec(queries: Sequence[QueryDef], status: Sequence[bool]) -> str:
    """Return ``Phi_redc``: the conjunction of ``FG(phi_k)`` over the active queries.

    >>> q1 = QueryDef.build("phi1", "b1", "F p1 & F p2", {"p1", "p2"})
    >>> q2 = QueryDef.build("phi3", "i", "F follow", {"follow"})
    >>> reduced_spec((q1, q2), (True, True))
    'FG(F p1 & F p2) & FG(F follow)'
    """
    if len(queries) != len(status):
        raise LtlreactError(f"{len(status)} status values for {len(queries)} queries",
                            hint="give one value per query of the group")
    parts = [f"FG({q.phi})" for q, on in zip(queries, status, strict=True) if on]
    return " & ".join(parts) if parts else "true"
