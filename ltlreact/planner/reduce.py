"""The reduced spec of a group for the current sensor values (Singh & Saha, Sec. III-A2).

``Phi_redc`` is the conjunction of ``FG(phi_k)`` over the queries of the group
whose Boolean condition ``psi_k`` holds now (``true`` when none does). The
manager and ``ltlreact plan`` both build it here.

>>> from ltlreact.spec import load_spec
>>> from ltlreact.grouping import create_groups
>>> spec = load_spec("examples/surveillance/spec.yaml")
>>> g1 = create_groups(spec)[0]
>>> active_queries(spec, g1, initial_sensor_values(spec))
('phi1',)
>>> reduced_spec(spec, g1, {**initial_sensor_values(spec), "intrusion": True})
'FG(Fp1 & Fp2 & Fp3 & Fp4) & FG(Ffollow)'
"""

from __future__ import annotations

from collections.abc import Mapping

from ltlreact.errors import LtlreactError
from ltlreact.grouping import Group
from ltlreact.logic import spot_adapter
from ltlreact.spec.model import Spec

__all__ = ["initial_sensor_values", "active_queries", "reduced_spec"]


def initial_sensor_values(spec: Spec) -> dict[str, bool]:
    """Return every sensor's initial value."""
    return {name: bool(s.initial) for name, s in spec.sensors.items()}


def _values(spec: Spec, sensor_values: Mapping[str, bool]) -> dict[str, bool]:
    unknown = sorted(set(sensor_values) - set(spec.sensors))
    if unknown:
        raise LtlreactError(f"unknown sensors {unknown}",
                            hint=f"the spec's sensors are {sorted(spec.sensors)}")
    values = initial_sensor_values(spec)
    values.update({k: bool(v) for k, v in sensor_values.items()})
    return values


def active_queries(spec: Spec, group: Group, sensor_values: Mapping[str, bool]
                   ) -> tuple[str, ...]:
    """Return the names of the group's queries whose ``psi`` holds (unset sensors: initial)."""
    values = _values(spec, sensor_values)
    true = {k for k, v in values.items() if v}
    return tuple(name for name in group.queries
                 if spot_adapter.evaluate_boolean(spec.query(name).psi, true))


def reduced_spec(spec: Spec, group: Group, sensor_values: Mapping[str, bool]) -> str:
    """Return ``Phi_redc`` of ``group``: ``FG(phi_1) & ... & FG(phi_k)`` over its active queries."""
    active = active_queries(spec, group, sensor_values)
    if not active:
        return "true"
    return " & ".join(f"FG({spec.query(name).phi})" for name in active)
