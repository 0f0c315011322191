"""From a spec to one weighted transition system per robot (paper, Sec. II-A2).

``T^i = (S^i, s0^i, E^i, Pi^i, L^i, w^i)``: ``S^i`` are the obstacle-free
cells (or roadmap nodes), ``E^i`` the moves of the robot's motion model
(4/8-neighbour in the plane, 6/26 in 3-D, or the roadmap's edges), each at
``move_cost`` (times the edge cost on a roadmap), plus staying at
``stay_cost``; ``Pi^i`` are the propositions whose ``robots`` include ``i``
and ``L^i`` puts each on its cells. A ``near_sensor`` proposition (the
paper's ``follow``) holds on the free cells adjacent to where its sensor was
last seen; give the sensors' current locations to follow a moving target.

Public API:

- :func:`transition_systems` ``(spec, locations=None) -> dict[str, RobotTS]``;
  ``locations`` maps sensor name -> cell or None (unseen); sensors not given
  keep their spec ``location``.
- :func:`labels_at` ``(spec, robot_cells, locations=None) -> frozenset[str]``:
  the propositions true in a joint state (``robot_cells``: robot -> cell).
- :func:`proposition_cells` and :class:`Labeling` for repeated look-ups.

>>> from ltlreact.spec import load_spec
>>> spec = load_spec("examples/surveillance/spec.yaml")
>>> ts = transition_systems(spec)
>>> ts["r1"].stay_cost, ts["r3"].stay_cost, len(ts["r3"].successors(ts["r3"].start)) > 4
(0, 1, True)
>>> sorted(labels_at(spec, {r: t.start for r, t in ts.items()}))
['p10', 'p8', 'p9']
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any

from ltlreact.spec import geometry as geo
from ltlreact.spec.model import Spec
from ltlreact.ts import Node, RobotTS

__all__ = ["Locations", "proposition_cells", "transition_systems", "labels_at", "Labeling"]

#: Sensor name -> the cell where it last reported something, or None.
Locations = Mapping[str, Any]


def _as_cell(value: Any) -> Node | None:
    if value is None or isinstance(value, str):
        return value
    return tuple(int(v) for v in value)


def _sensor_cells(spec: Spec, locations: Locations | None) -> dict[str, Node | None]:
    out: dict[str, Node | None] = {n: s.location for n, s in spec.sensors.items()}
    for name, loc in (locations or {}).items():
        if name not in spec.sensors:
            raise KeyError(f"unknown sensor {name!r} in locations")
        out[name] = _as_cell(loc)
    return out


def proposition_cells(spec: Spec, locations: Locations | None = None
                      ) -> dict[str, frozenset[Node]]:
    """Return the cells of every proposition, ``near_sensor`` ones at ``locations``."""
    sensor_at = _sensor_cells(spec, locations)
    out: dict[str, frozenset[Node]] = {}
    for name, p in spec.propositions.items():
        if p.near_sensor is None:
            out[name] = frozenset(p.cells or ())
            continue
        at = sensor_at.get(p.near_sensor)
        if not isinstance(at, (tuple, str)) or not geo.is_cell(spec.workspace, at):
            out[name] = frozenset()
        else:
            out[name] = frozenset(geo.adjacent(spec.workspace, at))
    return out


def transition_systems(spec: Spec, locations: Locations | None = None) -> dict[str, RobotTS]:
    """Return one :class:`~ltlreact.ts.RobotTS` per robot, in spec order."""
    ws = spec.workspace
    cells = proposition_cells(spec, locations)
    free = geo.free_cells(ws)
    adj = geo.edges_of(ws) if ws.graph is not None else None
    out: dict[str, RobotTS] = {}
    # robots of this call with equal moves share one (immutable) mapping; a planner cache
    # keys its tables by the moves' content, so equal maps built by other calls share them
    shared: dict[tuple[Any, int], RobotTS] = {}
    for name, r in spec.robots.items():
        motion = r.motion or 4
        pis = [p for p, prop in spec.propositions.items() if name in prop.robots]
        labels: dict[Node, set[str]] = {}
        for p in pis:
            for c in cells[p]:
                labels.setdefault(c, set()).add(p)
        same = shared.get((motion, r.move_cost))
        if same is not None:   # the moves of an earlier robot: checked once, shared
            out[name] = same.for_robot(name, start=r.start, stay_cost=r.stay_cost,
                                       labels=labels, layer=r.layer, propositions=pis)
            continue
        moves: dict[Node, list[tuple[Node, int]]] = {}
        if adj is not None:
            for n in free:
                moves[n] = [(v, c * r.move_cost) for v, c in adj[str(n)]]
        else:
            table = geo.grid_moves(ws, motion)
            cost = r.move_cost
            for n in free:
                moves[n] = [(v, cost) for v in table[n]]
        ts = RobotTS.build(name, moves, start=r.start, stay_cost=r.stay_cost,
                           labels=labels, layer=r.layer, propositions=pis)
        shared[(motion, r.move_cost)] = ts
        out[name] = ts
    return out


@dataclass(frozen=True)
class Labeling:
    """The labelling function ``L_T`` of a spec at fixed sensor locations."""

    by_robot: Mapping[str, Mapping[Node, frozenset[str]]]

    @classmethod
    def of(cls, spec: Spec, locations: Locations | None = None) -> Labeling:
        """Return the labelling of ``spec`` with ``near_sensor`` cells at ``locations``."""
        cells = proposition_cells(spec, locations)
        by_robot: dict[str, dict[Node, set[str]]] = {r: {} for r in spec.robots}
        for p, prop in spec.propositions.items():
            for r in prop.robots:
                if r in by_robot:
                    for c in cells[p]:
                        by_robot[r].setdefault(c, set()).add(p)
        return cls(MappingProxyType({r: MappingProxyType({c: frozenset(ps)
                                                          for c, ps in m.items()})
                                     for r, m in by_robot.items()}))

    def __call__(self, robot_cells: Mapping[str, Any]) -> frozenset[str]:
        """Return the propositions true when each robot is at its cell."""
        out: set[str] = set()
        for r, c in robot_cells.items():
            if r not in self.by_robot:
                raise KeyError(f"unknown robot {r!r}")
            out |= self.by_robot[r].get(_as_cell(c), frozenset())
        return frozenset(out)


def labels_at(spec: Spec, robot_cells: Mapping[str, Any],
              locations: Locations | None = None) -> frozenset[str]:
    """Return the propositions true when robot ``r`` is at ``robot_cells[r]``.

    Robots not in ``robot_cells`` contribute nothing.
    """
    return Labeling.of(spec, locations)(robot_cells)
