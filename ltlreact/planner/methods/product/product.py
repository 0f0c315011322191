"""The on-the-fly product of a group's joint transition system and a Büchi automaton.

Implements the product of Singh & Saha, Appendix A, in the Baier-Katoen form
(Principles of Model Checking, Def. 4.62) with transition-based acceptance:
a product state is ``(joint, q)`` where ``q`` is the automaton state *after*
reading the label of ``joint``; the initial states are ``(s_0, q)`` for every
``q0 --L(s_0)--> q``; an edge ``(s, q) -> (s', q')`` exists when ``s -> s'``
is a joint step and ``q --L(s')--> q'`` a Büchi transition, and it is
accepting when that transition is. The joint system is never built: the
product method (:mod:`.search`) expands states with :meth:`Product.successors`;
the key abstraction reads its letters and automaton steps.

Before exploring, every Büchi cube that no reachable joint letter can
satisfy is pruned (a letter is a union of one reachable label per robot, so
the check is exact); :attr:`Product.pruned_edges` counts the dropped edges.

>>> from ltlreact.ts import RobotTS
>>> from ltlreact.logic.buchi import Buchi, BuchiEdge, TRUE_GUARD
>>> ts = RobotTS.build("r", {0: [(1, 1)], 1: [(0, 1)]}, start=0, stay_cost=0,
...                    labels={1: {"a"}})
>>> a = ((frozenset({"a"}), frozenset()),)
>>> gfa = Buchi("GFa", frozenset({"a"}), 0, ((BuchiEdge(0, a, True),
...                                            BuchiEdge(0, TRUE_GUARD, False)),))
>>> p = Product([ts], gfa)
>>> p.initial_states()
(((0,), 0),)
>>> sorted(p.successors(((0,), 0)))
[(((0,), 0), 0, False), (((1,), 0), 1, True)]
"""

from __future__ import annotations

import itertools
import time
from collections.abc import Iterator, Sequence

from ltlreact.errors import LtlreactError, PlannerLimit
from ltlreact.logic.buchi import Buchi, Cube, Guard, guard_holds
from ltlreact.planner.graphs import reachable_nodes
from ltlreact.ts import Node, RobotTS

__all__ = ["Joint", "State", "Product", "needed_robots", "explain_no_plan"]

Joint = tuple[Node, ...]
State = tuple[Joint, int]


def needed_robots(robots: Sequence[RobotTS], aps: frozenset[str]) -> tuple[RobotTS, ...]:
    """Return the robots with a proposition among ``aps``, in their given order."""
    return tuple(r for r in robots if r.propositions & aps)


def _cube_possible(cube: Cube, letters: Sequence[frozenset[frozenset[str]]]) -> bool:
    """Return whether one letter per robot, united, satisfies ``cube`` (exact search)."""
    pos, neg = cube
    options: list[set[frozenset[str]]] = []
    for ls in letters:
        ok = {x & pos for x in ls if neg.isdisjoint(x)}
        if not ok:
            return False
        options.append(ok)

    # what robots i.. can still make true, and the answers per (robot, still needed): with
    # many alike robots (64 in check's limit case) the plain search took seconds per cube
    rest: list[frozenset[str]] = [frozenset()] * (len(options) + 1)
    for i in range(len(options) - 1, -1, -1):
        rest[i] = rest[i + 1].union(*options[i])
    memo: dict[tuple[int, frozenset[str]], bool] = {}

    def cover(i: int, need: frozenset[str]) -> bool:
        if not need:
            return True
        if i == len(options) or not need <= rest[i]:
            return False
        key = (i, need)
        got = memo.get(key)
        if got is None:
            got = memo[key] = any(cover(i + 1, need - x)
                                  for x in sorted(options[i], key=len, reverse=True))
        return got

    return cover(0, pos)


class Product:
    """The product of the robots' joint transition system and ``buchi``, expanded lazily.

    ``robots`` fixes the order of the joint state tuples. Costs of a joint step
    are the sum of the robots' action costs (stays cost each robot's
    ``stay_cost``).
    """

    def __init__(self, robots: Sequence[RobotTS], buchi: Buchi, *, prune: bool = True,
                 deadline: float | None = None) -> None:
        self.robots: tuple[RobotTS, ...] = tuple(robots)
        names = [r.name for r in self.robots]
        if len(set(names)) != len(names):
            raise LtlreactError(f"robots {names} are not distinct",
                                hint="give each robot of a group once")
        self.buchi = buchi
        self.aps = buchi.aps
        self.start: Joint = tuple(r.start for r in self.robots)
        self.reachable: tuple[frozenset[Node], ...] = tuple(reachable_nodes(r)
                                                           for r in self.robots)
        self._labels = tuple({n: r.label(n) & self.aps for n in r.moves} for r in self.robots)
        self.letters: tuple[frozenset[frozenset[str]], ...] = tuple(
            frozenset(lab[n] for n in reach)
            for lab, reach in zip(self._labels, self.reachable, strict=True))
        #: ``edges[q]``: ``(dst, guard, accepting)`` of the transitions kept after pruning.
        edges: list[tuple[tuple[int, Guard, bool], ...]] = []
        pruned = 0
        for es in buchi.edges:
            if deadline is not None and time.monotonic() > deadline:
                raise PlannerLimit("the time limit ran out while building the product "
                                   f"({len(self.robots)} robots)", hint="raise time_limit_s")
            kept = []
            for e in es:
                guard = tuple(c for c in e.guard if _cube_possible(c, self.letters)) \
                    if prune else e.guard
                if guard:
                    kept.append((e.dst, guard, e.accepting))
                else:
                    pruned += 1
            edges.append(tuple(kept))
        self.edges: tuple[tuple[tuple[int, Guard, bool], ...], ...] = tuple(edges)
        self.pruned_edges = pruned
        self._step: dict[tuple[int, frozenset[str]], tuple[tuple[int, bool], ...]] = {}
        self._succ: tuple[dict[Node, tuple[tuple[Node, int, frozenset[str]], ...]], ...] = \
            tuple({} for _ in self.robots)

    # -- letters and automaton steps -------------------------------------------------
    def letter(self, joint: Joint) -> frozenset[str]:
        """Return the label of ``joint`` restricted to the automaton's propositions."""
        return frozenset().union(*(lab[n] for lab, n in zip(self._labels, joint, strict=True)))

    def step(self, q: int, letter: frozenset[str]) -> tuple[tuple[int, bool], ...]:
        """Return ``(q', accepting)`` for each kept transition of ``q`` enabled by ``letter``."""
        key = (q, letter)
        got = self._step.get(key)
        if got is None:
            merged: dict[int, bool] = {}
            for dst, guard, acc in self.edges[q]:
                if guard_holds(guard, letter):
                    merged[dst] = merged.get(dst, False) or acc
            got = tuple(merged.items())
            self._step[key] = got
        return got

    def initial_states(self) -> tuple[State, ...]:
        """Return the initial product states ``(s_0, q)`` with ``q0 --L(s_0)--> q``."""
        letter = self.letter(self.start)
        return tuple((self.start, q) for q, _ in self.step(self.buchi.init, letter))

    # -- the joint transition system ------------------------------------------------
    def robot_successors(self, i: int, node: Node) -> tuple[tuple[Node, int, frozenset[str]], ...]:
        """Return ``(node', cost, label)`` of robot ``i`` from ``node``, the stay first."""
        cache = self._succ[i]
        got = cache.get(node)
        if got is None:
            lab = self._labels[i]
            got = tuple((v, c, lab[v]) for v, c in self.robots[i].successors(node))
            cache[node] = got
        return got

    def joint_successors(self, joint: Joint) -> Iterator[tuple[Joint, int, frozenset[str]]]:
        """Yield ``(joint', cost, letter')`` for every joint step from ``joint``."""
        per = [self.robot_successors(i, n) for i, n in enumerate(joint)]
        for combo in itertools.product(*per):
            yield (tuple(x[0] for x in combo), sum(x[1] for x in combo),
                   frozenset().union(*(x[2] for x in combo)))

    def successors(self, state: State) -> Iterator[tuple[State, int, bool]]:
        """Yield ``(state', cost, accepting)`` for every product edge from ``state``."""
        joint, q = state
        for nxt, cost, letter in self.joint_successors(joint):
            for q2, acc in self.step(q, letter):
                yield (nxt, q2), cost, acc

    def step_cost(self, a: Joint, b: Joint) -> int:
        """Return the cost of the joint step ``a -> b``; raise if some robot cannot take it."""
        if len(a) != len(self.robots) or len(b) != len(self.robots):
            raise LtlreactError(f"joint states {a!r} -> {b!r} do not have one node per robot",
                                hint=f"give {len(self.robots)} nodes per joint state")
        total = 0
        for r, x, y in zip(self.robots, a, b, strict=True):
            cost = next((c for v, c in r.successors(x) if v == y), None)
            if cost is None:
                raise LtlreactError(f"robot {r.name} cannot move {x!r} -> {y!r}",
                                    hint="consecutive plan states must be legal actions")
            total += cost
        return total


def explain_no_plan(robots: Sequence[RobotTS], buchi: Buchi) -> str:
    """Return why the product of ``robots`` and ``buchi`` may have no accepting lasso.

    Names the propositions that no robot able to serve them can make true, or
    says the fault is a joint one (no run of the group fits the formula).
    """
    missing: list[str] = []
    for ap in sorted(buchi.aps):
        servers = [r for r in robots if ap in r.propositions]
        if not servers:
            missing.append(f"{ap} (no robot of the group has it)")
            continue
        reach = [r for r in servers
                 if any(ap in r.label(n) for n in reachable_nodes(r))]
        if not reach:
            who = ", ".join(r.name for r in servers)
            missing.append(f"{ap} (unreachable for every robot that could serve it: {who})")
    if missing:
        return ("some propositions cannot be made true, which the formula may need: "
                + "; ".join(missing))
    return ("every proposition is reachable, but no joint run of the robots satisfies the "
            "formula (e.g. propositions required at the same time that no placement of the "
            "robots makes true together, or an ordering the workspace forbids)")
