"""A Büchi automaton as plain Python data, detached from Spot.

The Spot adapter (:mod:`ltlreact.logic.spot_adapter`) translates formulas
into :class:`Buchi`; the planners only ever see this class. Guards are in
disjunctive normal form: a tuple of cubes ``(positive, negative)``, each a
frozenset of atomic propositions. A letter (the set of true propositions)
satisfies a cube when it contains every positive and no negative one.
Acceptance is transition-based (a single Büchi set on edges), which covers
state-based automata too.

>>> g = ((frozenset({"a"}), frozenset({"b"})),)
>>> guard_holds(g, frozenset({"a"})), guard_holds(g, frozenset({"a", "b"}))
(True, False)
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["Cube", "Guard", "BuchiEdge", "Buchi", "guard_holds", "TRUE_GUARD"]

Cube = tuple[frozenset[str], frozenset[str]]
Guard = tuple[Cube, ...]
TRUE_GUARD: Guard = ((frozenset(), frozenset()),)


def guard_holds(guard: Guard, letter: frozenset[str]) -> bool:
    """Return whether ``letter`` satisfies ``guard``."""
    for pos, neg in guard:
        if pos <= letter and neg.isdisjoint(letter):
            return True
    return False


@dataclass(frozen=True)
class BuchiEdge:
    """One transition: to state ``dst`` on letters satisfying ``guard``."""

    dst: int
    guard: Guard
    accepting: bool


@dataclass(frozen=True)
class Buchi:
    """A transition-based Büchi automaton over the propositions ``aps``.

    ``edges[q]`` lists the transitions leaving state ``q``. ``formula`` is the
    formula it was translated from, in Spot's syntax.
    """

    formula: str
    aps: frozenset[str]
    init: int
    edges: tuple[tuple[BuchiEdge, ...], ...]
    #: How Spot's generalized automaton was made a Büchi automaton: "subset"
    #: (order-insensitive, see spot_adapter) or "ordered" (Spot's counter).
    degeneralization: str = "subset"

    @property
    def num_states(self) -> int:
        """Return the number of states."""
        return len(self.edges)

    @property
    def num_edges(self) -> int:
        """Return the number of transitions."""
        return sum(len(es) for es in self.edges)

    def step(self, q: int, letter: frozenset[str]) -> list[tuple[int, bool]]:
        """Return ``(successor, accepting)`` for every transition of ``q`` enabled by ``letter``."""
        return [(e.dst, e.accepting) for e in self.edges[q] if guard_holds(e.guard, letter)]
