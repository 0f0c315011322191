"""Weighted transition systems of single robots (paper, Sec. II-A2).

A :class:`RobotTS` is ``T^i = (S^i, s0^i, E^i, Pi^i, L^i, w^i)``: nodes are
obstacle-free cells (tuples of ints) or roadmap node names (str), ``moves``
lists for every node its successors other than itself with their costs, and
``stay_cost`` is the cost of the stay action (0 for the paper's UGVs, 1 for
its UAV). The joint transition system of a group is never built eagerly: the
planners explore it on the fly from these per-robot systems.

>>> ts = RobotTS.build("r1", {(0, 0): [((1, 0), 1)], (1, 0): [((0, 0), 1)]},
...                    start=(0, 0), stay_cost=0, labels={(1, 0): {"p"}})
>>> ts.label((1, 0)), ts.label((0, 0))
(frozenset({'p'}), frozenset())
>>> ts.successors((0, 0))
(((0, 0), 0), ((1, 0), 1))
"""

from __future__ import annotations

from collections.abc import Hashable, Iterable, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

__all__ = ["Node", "RobotTS"]

Node = Hashable  # tuple[int, ...] for grid cells, str for roadmap nodes

_EMPTY: frozenset[str] = frozenset()


@dataclass(frozen=True, eq=False)
class RobotTS:
    """One robot's weighted transition system; immutable once built."""

    name: str
    start: Node
    moves: Mapping[Node, tuple[tuple[Node, int], ...]]
    stay_cost: int
    labels: Mapping[Node, frozenset[str]]
    layer: str = "ground"
    propositions: frozenset[str] = field(default=_EMPTY)

    @classmethod
    def build(cls, name: str, moves: Mapping[Node, Iterable[tuple[Node, int]]], *,
              start: Node, stay_cost: int, labels: Mapping[Node, Iterable[str]],
              layer: str = "ground", propositions: Iterable[str] | None = None) -> RobotTS:
        """Return a validated, frozen transition system."""
        frozen_moves: dict[Node, tuple[tuple[Node, int], ...]] = {}
        for node, succ in moves.items():
            out = tuple((v, int(c)) for v, c in succ if v != node)
            for v, c in out:
                if v not in moves:
                    raise ValueError(f"robot {name}: move {node!r} -> {v!r} leaves the system")
                if c < 0:
                    raise ValueError(f"robot {name}: negative cost {c} on {node!r} -> {v!r}")
            frozen_moves[node] = out
        if start not in frozen_moves:
            raise ValueError(f"robot {name}: start {start!r} is not a node of its system")
        if stay_cost < 0:
            raise ValueError(f"robot {name}: negative stay cost {stay_cost}")
        frozen_labels = {n: frozenset(ps) for n, ps in labels.items() if ps}
        for n in frozen_labels:
            if n not in frozen_moves:
                raise ValueError(f"robot {name}: label on {n!r}, which is not a node")
        props = frozenset(propositions) if propositions is not None else frozenset(
            p for ps in frozen_labels.values() for p in ps)
        return cls(name=name, start=start, moves=MappingProxyType(frozen_moves),
                   stay_cost=int(stay_cost), labels=MappingProxyType(frozen_labels),
                   layer=layer, propositions=props)

    @property
    def nodes(self) -> tuple[Node, ...]:
        """Return every node of the system."""
        return tuple(self.moves)

    def label(self, node: Node) -> frozenset[str]:
        """Return the propositions this robot makes true at ``node``."""
        return self.labels.get(node, _EMPTY)

    def successors(self, node: Node) -> tuple[tuple[Node, int], ...]:
        """Return ``(successor, cost)`` pairs of ``node``, the stay action first."""
        return ((node, self.stay_cost),) + self.moves[node]

    def with_start(self, start: Node) -> RobotTS:
        """Return the same system started at ``start``."""
        if start not in self.moves:
            raise ValueError(f"robot {self.name}: start {start!r} is not a node of its system")
        return RobotTS(name=self.name, start=start, moves=self.moves, stay_cost=self.stay_cost,
                       labels=self.labels, layer=self.layer, propositions=self.propositions)

    def for_robot(self, name: str, *, start: Node, stay_cost: int,
                  labels: Mapping[Node, Iterable[str]], layer: str = "ground",
                  propositions: Iterable[str] | None = None) -> RobotTS:
        """Return another robot's system with the same moves (shared, not copied).

        Checked as :meth:`build` checks, except the moves, which this system's
        construction checked already.

        >>> line = RobotTS.build("r1", {0: [(1, 1)], 1: [(0, 1)]}, start=0, stay_cost=0,
        ...                      labels={})
        >>> r2 = line.for_robot("r2", start=1, stay_cost=1, labels={0: {"a"}})
        >>> r2.moves is line.moves, r2.label(0), r2.propositions
        (True, frozenset({'a'}), frozenset({'a'}))
        """
        if start not in self.moves:
            raise ValueError(f"robot {name}: start {start!r} is not a node of its system")
        if stay_cost < 0:
            raise ValueError(f"robot {name}: negative stay cost {stay_cost}")
        frozen_labels = {n: frozenset(ps) for n, ps in labels.items() if ps}
        for n in frozen_labels:
            if n not in self.moves:
                raise ValueError(f"robot {name}: label on {n!r}, which is not a node")
        props = frozenset(propositions) if propositions is not None else frozenset(
            p for ps in frozen_labels.values() for p in ps)
        return RobotTS(name=name, start=start, moves=self.moves, stay_cost=int(stay_cost),
                       labels=MappingProxyType(frozen_labels), layer=layer, propositions=props)

    def with_labels(self, labels: Mapping[Node, Iterable[str]]) -> RobotTS:
        """Return the same system with other labels (e.g. a moved ``follow`` area).

        The moves mapping is shared, not copied (the manager relabels on
        every re-plan); a planner cache finds its tables of those moves again.
        """
        frozen_labels = {n: frozenset(ps) for n, ps in labels.items() if ps}
        for n in frozen_labels:
            if n not in self.moves:
                raise ValueError(f"robot {self.name}: label on {n!r}, which is not a node")
        return RobotTS(name=self.name, start=self.start, moves=self.moves,
                       stay_cost=self.stay_cost, labels=MappingProxyType(frozen_labels),
                       layer=self.layer, propositions=self.propositions)
