"""The planner's only store of results: :class:`PlannerCache`.

The manager re-plans a group whenever a sensor changes and mostly asks for
formulas it has seen before, from robots on the same maps. A
:class:`PlannerCache` keeps, in bounded LRU maps:

- Spot's answers about formulas (translations, ``gf_conjuncts``,
  prefix independence, atoms), keyed by the formula's canonical text
  (:func:`~ltlreact.logic.spot_adapter.canonical`: Spot orders ``&``
  operands by what the process built before, the canonical text does not);
- per move structure (keyed by content, so equal maps built apart share
  them): single-robot Dijkstra tables and the methods' start-independent
  tables (``gf-cover``'s graphs and tour tables).

Nothing else in the planner keeps results between calls: ``plan(...,
cache=None)`` uses a new cache for that call, and a benchmark's "cold" run
is a run with a new cache.

>>> from ltlreact.ts import RobotTS
>>> ts = RobotTS.build("r", {0: [(1, 2)], 1: [(0, 2), (2, 1)], 2: [(1, 1)]},
...                    start=0, stay_cost=0, labels={})
>>> c = PlannerCache()
>>> dict(c.distances(ts, 0))
{0: 0, 1: 2, 2: 3}
>>> _ = c.distances(ts.with_start(2), 0); c.hits["distances"]
1
>>> c.translate("FG(F b & F a)").formula == c.translate("FG(Fa & Fb)").formula
True
"""

from __future__ import annotations

import dataclasses
from collections import OrderedDict
from collections.abc import Callable, Hashable, Mapping, Sequence
from types import MappingProxyType
from typing import Any, TypeVar

from ltlreact.errors import TranslationLimit
from ltlreact.logic import spot_adapter
from ltlreact.logic.buchi import Buchi
from ltlreact.planner.graphs import MapMemo, dijkstra_table, reachable_nodes
from ltlreact.ts import Node, RobotTS

__all__ = ["PlannerCache", "MovesKey", "PREFIX_CHECK_TIMEOUT_S", "PREFIX_CHECK_MEMORY_MB"]

T = TypeVar("T")

#: Bounds of Spot's prefix-independence check (:meth:`PlannerCache.prefix_independent`):
#: an optimisation, so past them the answer is False rather than a hang or a failed plan.
PREFIX_CHECK_TIMEOUT_S = 5.0
PREFIX_CHECK_MEMORY_MB = 2048


class MovesKey:
    """A move structure by content (node order included), hashed once."""

    __slots__ = ("items", "_hash")

    def __init__(self, moves: Mapping[Node, Any]) -> None:
        self.items = tuple(moves.items())
        self._hash = hash(self.items)

    def __hash__(self) -> int:
        return self._hash

    def __eq__(self, other: object) -> bool:
        return isinstance(other, MovesKey) and (
            self is other or (self._hash == other._hash and self.items == other.items))


class _Lru:
    """A bounded LRU map with hit and miss counts."""

    def __init__(self, size: int) -> None:
        self.size = size
        self.data: OrderedDict[Hashable, Any] = OrderedDict()
        self.hits = 0
        self.misses = 0

    def get(self, key: Hashable, make: Callable[[], T]) -> T:
        if key in self.data:
            self.hits += 1
            self.data.move_to_end(key)
            got: T = self.data[key]
            return got
        self.misses += 1
        value = make()
        self.data[key] = value
        while len(self.data) > self.size:
            self.data.popitem(last=False)
        return value


class PlannerCache:
    """Bounded LRU caches of formula answers and per-map tables; see the module docstring."""

    def __init__(self, *, max_formulas: int = 256, max_tables: int = 4096,
                 max_graphs: int = 64) -> None:
        self.max_formulas = max_formulas
        self.max_tables = max_tables
        self.max_graphs = max_graphs
        self._lru: dict[str, _Lru] = {
            "translate": _Lru(max_formulas), "distances": _Lru(max_tables),
            "canonical": _Lru(4 * max_formulas), "formula": _Lru(4 * max_formulas),
            "graphs": _Lru(max_graphs), "derived": _Lru(max_formulas)}
        # id(moves) -> (moves, its key): the key is built once per mapping object
        self._keys: OrderedDict[int, tuple[Mapping[Node, Any], MovesKey]] = OrderedDict()
        self._interned: dict[MovesKey, MovesKey] = {}

    @property
    def hits(self) -> dict[str, int]:
        """Return the hits per kind of entry."""
        return {k: v.hits for k, v in self._lru.items()}

    @property
    def misses(self) -> dict[str, int]:
        """Return the misses per kind of entry."""
        return {k: v.misses for k, v in self._lru.items()}

    # -- formulas ------------------------------------------------------------------------
    def canonical(self, formula: str) -> str:
        """Return the canonical text of ``formula`` (the key of every formula entry)."""
        return self._lru["canonical"].get(formula, lambda: spot_adapter.canonical(formula))

    def translate(self, formula: str, *, timeout: float | None = 60.0) -> Buchi:
        """Return the Büchi automaton of ``formula`` (Spot's, via the adapter), cached.

        The canonical text is translated, and the automaton's ``formula`` is
        that text, so the answer does not depend on the process's history.
        """
        text = self.canonical(formula)

        def make() -> Buchi:
            got = spot_adapter.translate(text, timeout=timeout)
            return dataclasses.replace(got, formula=text)

        return self._lru["translate"].get((text, timeout), make)

    def translate_parity(self, formula: str, *,
                         timeout: float | None = 60.0) -> spot_adapter.ParityAutomaton:
        """Return Spot's deterministic parity automaton of ``formula`` (via the adapter), cached."""
        text = self.canonical(formula)
        return self._lru["translate"].get(
            ("parity", text, timeout), lambda: spot_adapter.translate_parity(text, timeout=timeout))

    def automata(self, robots: Sequence[RobotTS], buchi: Buchi, *,
                 timeout: float | None = 60.0, routes: Sequence[str] | None = None) -> Any:
        """Return :func:`ltlreact.planner.rounds.automata_for` of ``buchi`` on ``robots``, cached.

        Keyed by the automaton, the joint letters the robots can carry and ``routes``.
        """
        from ltlreact.planner import rounds

        letters = rounds.joint_letters(rounds.robot_letters(robots, buchi.aps, self))
        chosen = rounds.ROUTES if routes is None else tuple(routes)
        if rounds.ASSUME_ONE_ROUND:
            return rounds.automata_for(robots, buchi, self, timeout=timeout, routes=chosen)
        return self._lru["derived"].get(
            (buchi, letters, chosen, timeout),
            lambda: rounds.automata_for(robots, buchi, self, timeout=timeout, routes=chosen))

    def _formula(self, kind: str, formula: str, make: Callable[[str], T]) -> T:
        text = self.canonical(formula)
        return self._lru["formula"].get((kind, text), lambda: make(text))

    def atoms(self, formula: str) -> frozenset[str]:
        """Return the atomic propositions of ``formula``."""
        return self._formula("atoms", formula, spot_adapter.atoms)

    def gf_conjuncts(self, formula: str) -> tuple[frozenset[str], ...] | None:
        """Return :func:`~ltlreact.logic.spot_adapter.gf_conjuncts` of ``formula``."""
        return self._formula("gf", formula, spot_adapter.gf_conjuncts)

    def prefix_independent(self, formula: str) -> bool:
        """Return whether ``formula`` is equivalent to ``X formula`` (no finite prefix matters).

        Only an optimisation rests on a True answer, so a check that Spot does
        not finish within :data:`PREFIX_CHECK_TIMEOUT_S` (or
        :data:`PREFIX_CHECK_MEMORY_MB`) answers False, the answer that is
        always sound.
        """
        def decide(f: str) -> bool:
            try:
                return spot_adapter.are_equivalent(f, f"X({f})", timeout=PREFIX_CHECK_TIMEOUT_S,
                                                   memory_mb=PREFIX_CHECK_MEMORY_MB)
            except TranslationLimit:
                return False

        return self._formula("x", formula, decide)

    # -- move structures -----------------------------------------------------------------
    def moves_key(self, ts: RobotTS) -> MovesKey:
        """Return the content key of ``ts.moves`` (computed once per mapping object)."""
        got = self._keys.get(id(ts.moves))
        if got is not None and got[0] is ts.moves:
            self._keys.move_to_end(id(ts.moves))
            return got[1]
        key = MovesKey(ts.moves)
        # one key object per content, so later look-ups compare by identity
        key = self._interned.setdefault(key, key)
        self._keys[id(ts.moves)] = (ts.moves, key)
        while len(self._keys) > self.max_graphs:
            self._keys.popitem(last=False)
        if len(self._interned) > 4 * self.max_graphs:
            self._interned.clear()
        return key

    def distances(self, ts: RobotTS, source: Node, *, reverse: bool = False) -> Mapping[Node, int]:
        """Return ``dijkstra_table(ts, source, reverse=reverse)`` as a read-only mapping, cached."""
        return self._lru["distances"].get(
            (self.moves_key(ts), source, reverse),
            lambda: MappingProxyType(dijkstra_table(ts, source, reverse=reverse)))

    def reachable(self, ts: RobotTS) -> frozenset[Node]:
        """Return the nodes ``ts`` reaches from its start (:func:`~.graphs.reachable_nodes`), kept.

        Kept per move structure and start: the portfolio, the automaton choice
        and the methods all ask it of the same robots (a 50x50 map: 2 ms each).
        """
        got: frozenset[Node] = self.graph(ts, _reach_memo).get(
            ts.start, lambda: reachable_nodes(ts))
        return got

    def graph(self, ts: RobotTS, make: Callable[[RobotTS], T]) -> T:
        """Return a method's start-independent form of ``ts``'s moves (``make(ts)``), cached.

        ``make`` identifies the kind of table: one entry per (``make``, moves).
        """
        return self._lru["graphs"].get((make, self.moves_key(ts)), lambda: make(ts))

    def clear(self) -> None:
        """Forget every cached result."""
        for lru in self._lru.values():
            lru.data.clear()
        self._keys.clear()
        self._interned.clear()


def _reach_memo(_: RobotTS) -> MapMemo:
    return MapMemo()
