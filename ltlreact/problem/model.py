"""The closed loop's view of a specification: robots, queries, groups, environment.

:class:`Problem` is what the manager, the dispatcher and the simulator share:
the robots' transition systems, the propositions (with ``near_sensor``
areas that move with a sensor's location), the queries split into the groups
of *creategroup* (Singh & Saha, Sec. III-A1) and the environment's response
rules (Sec. II-A3). :func:`ltlreact.problem.problem_from_spec` builds one from a
checked :class:`~ltlreact.spec.model.Spec`; tests build small ones directly.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

from ltlreact.errors import LtlreactError
from ltlreact.logic.boolexpr import Condition, compile_condition
from ltlreact.ts import Node, RobotTS

__all__ = ["PropDef", "QueryDef", "GroupDef", "ResponseRule", "EnvRule", "Problem"]


@dataclass(frozen=True)
class PropDef:
    """Where proposition ``name`` holds and which robots make it true."""

    name: str
    robots: frozenset[str]
    cells: frozenset[Node] = frozenset()
    near_sensor: str | None = None


@dataclass(frozen=True)
class QueryDef:
    """One query ``G(psi -> F(phi W !psi))``; ``props`` are the atoms of ``phi``."""

    name: str
    psi: str
    phi: str
    props: frozenset[str]
    condition: Condition = field(compare=False, repr=False, default=lambda v: False)

    @classmethod
    def build(cls, name: str, psi: str, phi: str, props: Iterable[str]) -> QueryDef:
        """Return a query with its condition compiled."""
        return cls(name=name, psi=psi, phi=phi, props=frozenset(props),
                   condition=compile_condition(psi))


@dataclass(frozen=True)
class GroupDef:
    """One group ``omega_p``: its queries (in spec order) and its robots."""

    name: str
    queries: tuple[QueryDef, ...]
    robots: tuple[str, ...]


@dataclass(frozen=True)
class ResponseRule:
    """Some robot of ``robots`` makes ``prop`` true for ``stay`` consecutive steps."""

    prop: str
    robots: frozenset[str]
    stay: int = 1


@dataclass(frozen=True)
class EnvRule:
    """How sensor ``sensor`` leaves ``normal`` and the response that restores it."""

    sensor: str
    normal: bool
    response: tuple[ResponseRule, ...] = ()
    entries: tuple[Node, ...] = ()
    moves: int = 0


@dataclass(frozen=True, eq=False)
class Problem:
    """Everything the closed loop needs to know about one specification."""

    name: str
    robots: Mapping[str, RobotTS]
    props: Mapping[str, PropDef]
    neighbours: Mapping[Node, tuple[Node, ...]]
    sensors: Mapping[str, bool]
    locations: Mapping[str, Node | None]
    queries: tuple[QueryDef, ...]
    groups: tuple[GroupDef, ...]
    environment: Mapping[str, EnvRule]
    source: str | None = None
    sha256: str | None = None
    events_path: str | None = None

    def __post_init__(self) -> None:
        for attr in ("robots", "props", "neighbours", "sensors", "locations", "environment"):
            value = getattr(self, attr)
            if attr == "neighbours" and not isinstance(value, dict | MappingProxyType):
                continue  # a read-only mapping of its own, e.g. build.Adjacency (lazy)
            object.__setattr__(self, attr, MappingProxyType(dict(value)))
        seen: set[str] = set()
        for g in self.groups:
            for r in g.robots:
                if r not in self.robots:
                    raise LtlreactError(f"group {g.name} names robot {r!r}, which is not a robot",
                                        hint="build groups from the spec's robots")
                if r in seen:
                    raise LtlreactError(f"robot {r} is in two groups",
                                        hint="groups are disjoint (creategroup)")
                seen.add(r)
        for q in self.queries:
            for p in q.props:
                if p not in self.props:
                    raise LtlreactError(f"query {q.name} reads proposition {p!r}, "
                                        "which is not defined",
                                        hint="declare it under propositions")
        for s, rule in self.environment.items():
            if s not in self.sensors:
                raise LtlreactError(f"environment names sensor {s!r}, which is not a sensor",
                                    hint="declare it under sensors")
            for step in rule.response:
                if step.prop not in self.props:
                    raise LtlreactError(f"response of {s} names proposition {step.prop!r}, "
                                        "which is not defined",
                                        hint="declare it under propositions")

    @property
    def located(self) -> frozenset[str]:
        """Return the sensors that ``near_sensor`` propositions follow."""
        return frozenset(p.near_sensor for p in self.props.values() if p.near_sensor)

    def prop_cells(self, prop: str, locations: Mapping[str, Node | None]) -> frozenset[Node]:
        """Return the cells where ``prop`` holds given the sensors' locations."""
        pd = self.props[prop]
        if pd.near_sensor is None:
            return pd.cells
        loc = locations.get(pd.near_sensor)
        if loc is None:
            return frozenset()
        return frozenset(self.neighbours.get(loc, ()))

    def holds(self, prop: str, robots: Iterable[str], cells: Mapping[str, Node],
              locations: Mapping[str, Node | None]) -> bool:
        """Return whether one of ``robots`` makes ``prop`` true at ``cells``."""
        where = self.prop_cells(prop, locations)
        return any(cells[r] in where for r in robots if r in cells)

    def robot_at(self, robot: str, start: Node, locations: Mapping[str, Node | None]) -> RobotTS:
        """Return ``robot``'s system from ``start``, ``near_sensor`` labels at ``locations``."""
        ts = self.robots[robot]
        moving = [p for p in self.props.values() if p.near_sensor and robot in p.robots]
        if not moving:
            return ts.with_start(start) if start != ts.start else ts
        labels: dict[Node, set[str]] = {n: set(ls) for n, ls in ts.labels.items()}
        for pd in moving:
            for n in list(labels):
                labels[n].discard(pd.name)
            for c in self.prop_cells(pd.name, locations):
                if c in ts.moves:
                    labels.setdefault(c, set()).add(pd.name)
        return ts.with_labels(labels).with_start(start)
