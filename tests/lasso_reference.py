"""A brute-force reference for optimal lassos, sharing no code with the planner (issue 20).

An instance is plain data: per robot a start cell, a stay cost, moves
``cell -> [(cell', cost)]`` and labels ``cell -> set of propositions``. The
joint system, its cycles, their words and the shortest prefixes are built
here; Spot (imported directly) checks every word on fully valued letters.

The formula must be prefix-independent (every reduced spec ``FG(..)`` is);
:func:`optimum` checks that with Spot first. Then ``u . C^omega`` satisfies
it iff ``C^omega`` does, and the lexicographic optimum over lassos whose
cycle has at most ``max_cycle`` joint states is: the least cost of such a
valid cycle, then the least cost of a joint path from the start to any
state of any valid cycle of that cost.
"""

from __future__ import annotations

import heapq
import itertools
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import spot

Cell = tuple[int, int]


@dataclass(frozen=True)
class Robot:
    start: Cell
    stay_cost: int
    moves: Mapping[Cell, Sequence[tuple[Cell, int]]]   # without the stay
    labels: Mapping[Cell, frozenset[str]]

    def actions(self, c: Cell) -> list[tuple[Cell, int]]:
        return [(c, self.stay_cost)] + list(self.moves[c])


@dataclass(frozen=True)
class Optimum:
    suffix: int
    prefix: int
    cycle: tuple[tuple[Cell, ...], ...]


class _Checker:
    """Spot's verdict on ``prefix . cycle^omega`` words of one formula, cached."""

    def __init__(self, formula: str) -> None:
        self.f = spot.formula(formula)
        self.aps = sorted(str(a.ap_name()) for a in spot.atomic_prop_collect(self.f))
        self.neg = spot.translate(spot.formula.Not(self.f))
        self.cache: dict[tuple[tuple[frozenset[str], ...], tuple[frozenset[str], ...]], bool] = {}

    def letter(self, true: frozenset[str]) -> str:
        if not self.aps:
            return "1"
        return " & ".join(f'"{a}"' if a in true else f'!"{a}"' for a in self.aps)

    def accepts(self, prefix: Sequence[frozenset[str]], cycle: Sequence[frozenset[str]]) -> bool:
        key = (tuple(prefix), tuple(cycle))
        got = self.cache.get(key)
        if got is None:
            cyc = "; ".join(self.letter(x) for x in cycle)
            pre = "; ".join(self.letter(x) for x in prefix)
            text = f"{pre}; cycle{{{cyc}}}" if pre else f"cycle{{{cyc}}}"
            word = spot.parse_word(text, self.neg.get_dict())
            got = not bool(self.neg.intersects(word.as_automaton()))
            self.cache[key] = got
        return got


_CHECKERS: dict[str, _Checker] = {}


def formula_aps(formula: str) -> list[str]:
    return _CHECKERS.setdefault(formula, _Checker(formula)).aps


def relevant_aps(formula: str) -> list[str]:
    """Return the propositions the formula's truth depends on.

    ``f`` depends on ``p`` iff ``f`` and ``f`` with ``p`` renamed to a fresh
    ``p'`` differ: when ``f`` ignores ``p`` both ignore ``p`` and ``p'`` and
    agree; when it does not, a word with ``p`` making ``f`` false and ``p'``
    making the copy true separates them. A robot that serves none of these
    propositions may as well stay put (``FG(!c | !a) & FG !a`` ignores ``c``).
    """
    f = spot.formula(formula)

    def rename(ap: str) -> spot.formula:
        fresh = spot.formula.ap(f"{ap}__renamed")

        def walk(g: spot.formula) -> spot.formula:
            if g.kind() == spot.op_ap and str(g.ap_name()) == ap:
                return fresh
            return g.map(walk)
        return walk(f)

    return [a for a in formula_aps(formula) if not spot.are_equivalent(f, rename(a))]


def prefix_independent(formula: str) -> bool:
    f = spot.formula(formula)
    return bool(spot.are_equivalent(f, spot.formula.X(f)))


def _joint_steps(robots: Sequence[Robot],
                 s: tuple[Cell, ...]) -> list[tuple[tuple[Cell, ...], int]]:
    out = []
    for combo in itertools.product(*(r.actions(c) for r, c in zip(robots, s, strict=True))):
        out.append((tuple(x[0] for x in combo), sum(x[1] for x in combo)))
    return out


def _letter(robots: Sequence[Robot], s: tuple[Cell, ...], aps: Sequence[str]) -> frozenset[str]:
    out: set[str] = set()
    for r, c in zip(robots, s, strict=True):
        out |= r.labels.get(c, frozenset())
    return frozenset(out) & frozenset(aps)


def _distances(robots: Sequence[Robot]) -> dict[tuple[Cell, ...], int]:
    start = tuple(r.start for r in robots)
    dist = {start: 0}
    heap = [(0, 0, start)]
    tie = itertools.count(1)
    while heap:
        d, _, u = heapq.heappop(heap)
        if d > dist[u]:
            continue
        for v, c in _joint_steps(robots, u):
            if d + c < dist.get(v, d + c + 1):
                dist[v] = d + c
                heapq.heappush(heap, (d + c, next(tie), v))
    return dist


def optimum(robots: Sequence[Robot], formula: str, max_cycle: int) -> Optimum | None:
    """Return the lexicographic optimum over lassos with cycles of at most ``max_cycle`` states."""
    if not prefix_independent(formula):
        raise ValueError(f"{formula} is not prefix-independent")
    chk = _CHECKERS.setdefault(formula, _Checker(formula))
    dist = _distances(robots)
    states = sorted(dist)
    succ = {s: _joint_steps(robots, s) for s in states}
    word = {s: _letter(robots, s, chk.aps) for s in states}
    # every closed walk c_0 .. c_{L-1} (c_{L-1} -> c_0), grouped by cost
    walks: dict[int, list[tuple[tuple[Cell, ...], ...]]] = {}
    for s0 in states:
        stack: list[tuple[list[tuple[Cell, ...]], int]] = [([s0], 0)]
        while stack:
            path, cost = stack.pop()
            for v, c in succ[path[-1]]:
                if v == s0:
                    walks.setdefault(cost + c, []).append(tuple(path))
                if len(path) < max_cycle:
                    stack.append((path + [v], cost + c))
    for cost in sorted(walks):
        best: Optimum | None = None
        for cyc in walks[cost]:
            if not chk.accepts([], [word[s] for s in cyc]):
                continue
            # a lasso with this cycle: the cheapest joint path to its first state
            pre = dist[cyc[0]]
            if best is None or pre < best.prefix:
                best = Optimum(cost, pre, cyc)
        if best is not None:
            return best
    return None


def check_lasso(robots: Sequence[Robot], formula: str, prefix: Sequence[tuple[Cell, ...]],
                cycle: Sequence[tuple[Cell, ...]]) -> tuple[bool, int, int]:
    """Return (legal and accepted by Spot, prefix cost, suffix cost) of a joint lasso."""
    chk = _CHECKERS.setdefault(formula, _Checker(formula))
    states = list(prefix) + list(cycle)
    if states[0] != tuple(r.start for r in robots):
        return False, 0, 0
    costs = []
    for a, b in zip(states, states[1:] + [cycle[0]], strict=True):
        got = [c for v, c in _joint_steps(robots, a) if v == b]
        if not got:
            return False, 0, 0
        costs.append(min(got))
    ok = chk.accepts([_letter(robots, s, chk.aps) for s in prefix],
                     [_letter(robots, s, chk.aps) for s in cycle])
    return ok, sum(costs[:len(prefix)]), sum(costs[len(prefix):])
