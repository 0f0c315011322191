"""Dispatcher: plans to collision-free, timed, one-step-at-a-time trajectories.

Singh & Saha (Sec. III, Fig. 2) let a dispatcher refine the manager's plans
into collision-free trajectories and send them incrementally; the paper cites
cooperative pathfinding (D. Silver, "Cooperative Pathfinding", AIIDE 2005)
for it. Here every time step the dispatcher proposes each robot's next plan
state and resolves conflicts with a one-step reservation table keyed by
``(layer, cell)`` (vertex conflicts) and ``(layer, from, to)`` (swaps, the
edge conflicts): robots of different layers never conflict. A group's plan
advances *joint state by joint state*: when a robot of one group must wait
for a robot of another group, its whole group waits (the group's joint word
only stutters, which keeps every X-free formula of the plan); when two robots
of the same group conflict, one waits and the group catches up before taking
its next joint step. Priority goes to the group that has waited longest
(then to the lower group index), so no group starves behind another.

A group blocked for ``deadlock_after`` steps is reported (one ``deadlock``
record per episode, naming the robots in the way); a robot without a task
(its group has no active query) that blocks another group steps aside to a
free neighbouring cell. The dispatcher's whole state is :meth:`snapshot`,
which the simulator hashes for lasso detection.

>>> from ltlreact.ts import RobotTS
>>> line = {(x, 0): [((x + d, 0), 1) for d in (-1, 1) if 0 <= x + d < 3] for x in range(3)}
>>> a = RobotTS.build("a", line, start=(0, 0), stay_cost=0, labels={})
>>> b = RobotTS.build("b", line, start=(2, 0), stay_cost=0, labels={})
>>> d = Dispatcher({"a": a, "b": b}, {"g1": ("a",), "g2": ("b",)})
>>> d.load("g1", ("a",), (), (((0, 0),), ((1, 0),)))
>>> d.load("g2", ("b",), (), (((2, 0),), ((1, 0),)))
>>> d.step()["a"], d.cells["b"]     # both want (1, 0): g1 has the lower index
((1, 0), (2, 0))
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from ltlreact.errors import LtlreactError
from ltlreact.ts import Node, RobotTS

__all__ = ["Dispatcher", "GroupTrack"]


@dataclass
class GroupTrack:
    """A group's plan and where its robots are in it.

    The robots are at ``seq[index]`` (``seq = prefix + suffix``); ``arrived``
    robots have already reached ``seq[index + 1]``.
    """

    robots: tuple[str, ...]
    seq: tuple[tuple[Node, ...], ...]
    loop_start: int
    index: int = 0
    arrived: frozenset[str] = frozenset()
    loops: int = 0

    @property
    def next_index(self) -> int:
        """Return the index of the next joint state (wrapping to the suffix)."""
        return self.index + 1 if self.index + 1 < len(self.seq) else self.loop_start

    @property
    def at_loop_end(self) -> bool:
        """Return whether the robots have just completed the prefix or a suffix loop."""
        return self.index == len(self.seq) - 1 and not self.arrived

    @property
    def stays(self) -> bool:
        """Return whether the plan never moves (a one-state suffix, no prefix)."""
        return len(self.seq) == 1


class Dispatcher:
    """Collision-free step-by-step execution of the groups' plans (see the module)."""

    def __init__(self, robots: Mapping[str, RobotTS], groups: Mapping[str, Sequence[str]], *,
                 deadlock_after: int = 8, sidestep: bool = True) -> None:
        if deadlock_after < 1:
            raise LtlreactError(f"deadlock_after={deadlock_after} is invalid",
                                hint="pass deadlock_after >= 1")
        self.robots = dict(robots)
        self.group_robots = {g: tuple(rs) for g, rs in groups.items()}
        self.group_of = {r: g for g, rs in self.group_robots.items() for r in rs}
        self.order = tuple(self.group_robots)
        self.cells: dict[str, Node] = {r: ts.start for r, ts in self.robots.items()}
        self.tracks: dict[str, GroupTrack | None] = {g: None for g in self.order}
        self.idle: dict[str, bool] = {g: True for g in self.order}
        self.waited: dict[str, int] = {g: 0 for g in self.order}
        self.deadlock_after = deadlock_after
        self.sidestep = sidestep
        self.log: list[dict[str, Any]] = []
        self._reported: set[str] = set()

    # -- what the manager calls ------------------------------------------------------------
    def load(self, group: str, robots: Sequence[str], joint_prefix: Sequence[Sequence[Node]],
             joint_suffix: Sequence[Sequence[Node]]) -> None:
        """Start executing a plan for ``group`` from its first joint state (the robots' cells)."""
        robots = tuple(robots)
        if set(robots) != set(self.group_robots[group]):
            raise LtlreactError(f"plan for {group} names robots {robots}, the group has "
                                f"{self.group_robots[group]}", hint="plan the group's robots")
        seq = tuple(tuple(js) for js in joint_prefix) + tuple(tuple(js) for js in joint_suffix)
        if not joint_suffix:
            raise LtlreactError(f"plan for {group} has an empty suffix",
                                hint="a plan's suffix holds at least one joint state")
        here = tuple(self.cells[r] for r in robots)
        if seq[0] != here:
            raise LtlreactError(f"plan for {group} starts at {seq[0]}, its robots are at {here}",
                                hint="plan from the robots' current cells")
        self.tracks[group] = GroupTrack(robots=robots, seq=seq, loop_start=len(joint_prefix))
        self.idle[group] = False
        self.waited[group] = 0
        self._reported.discard(group)

    def hold(self, group: str, *, idle: bool = False) -> None:
        """Stop ``group``'s plan: its robots hold position (``idle``: they have no task)."""
        self.tracks[group] = None
        self.idle[group] = idle
        self.waited[group] = 0

    def free(self, group: str) -> bool:
        """Return whether ``group`` waits for a new plan: none, or a prefix/suffix loop done."""
        tr = self.tracks[group]
        return tr is None or tr.at_loop_end

    def position(self, group: str) -> tuple[int, int] | None:
        """Return ``(index, completed loops)`` of ``group`` in its plan, or None."""
        tr = self.tracks[group]
        return None if tr is None else (tr.index, tr.loops)

    # -- one time step ---------------------------------------------------------------------
    def _priority(self) -> list[str]:
        return sorted(self.order, key=lambda g: (-self.waited[g], self.order.index(g)))

    def step(self) -> dict[str, Node]:
        """Move every robot one step (or keep it), collision-free; return the new cells."""
        want: dict[str, Node] = dict(self.cells)
        moving: set[str] = set()
        for _g, tr in self.tracks.items():
            if tr is None or tr.stays:
                continue
            nxt = tr.seq[tr.next_index]
            for r, c in zip(tr.robots, nxt, strict=False):
                if r not in tr.arrived and c != self.cells[r]:
                    want[r] = c
                    moving.add(r)
        rank = {g: i for i, g in enumerate(self._priority())}
        if self.sidestep:
            self._sidestep(want, moving, rank)
        blocked_by: dict[str, set[str]] = {}
        while True:
            conflict = self._first_conflict(want, moving, rank)
            if conflict is None:
                break
            loser, winner = conflict
            blocked_by.setdefault(self.group_of.get(loser, loser), set()).add(winner)
            lg = self.group_of.get(loser)
            wg = self.group_of.get(winner)
            if lg is not None and lg != wg:
                tr = self.tracks[lg]
                victims = [r for r in (tr.robots if tr else (loser,)) if r in moving]
            else:
                victims = [loser]
            for r in victims:
                want[r] = self.cells[r]
                moving.discard(r)
        self._advance(want, blocked_by)
        self.cells = want
        return dict(want)

    def _sidestep(self, want: dict[str, Node], moving: set[str], rank: dict[str, int]) -> None:
        targets = {(self.robots[r].layer, want[r]) for r in moving}
        for r, c in self.cells.items():
            g = self.group_of.get(r)
            if r in moving or (g is not None and not self.idle[g]):
                continue
            layer = self.robots[r].layer
            if (layer, c) not in targets:
                continue
            taken = {(self.robots[o].layer, want[o]) for o in self.robots} | targets
            for n, _ in self.robots[r].moves[c]:
                if (layer, n) not in taken:
                    want[r] = n
                    moving.add(r)
                    targets.add((layer, n))
                    self.log.append({"type": "sidestep", "robot": r, "from": c, "to": n})
                    break

    def _key(self, r: str, rank: dict[str, int]) -> tuple[int, int, str]:
        g = self.group_of.get(r)
        return (rank.get(g, len(rank)) if g else len(rank), 0, r)

    def _first_conflict(self, want: dict[str, Node], moving: set[str],
                        rank: dict[str, int]) -> tuple[str, str] | None:
        at: dict[tuple[str, Node], str] = {}
        for r in sorted(want, key=lambda x: self._key(x, rank)):
            key = (self.robots[r].layer, want[r])
            other = at.get(key)
            if other is None:
                at[key] = r
                continue
            # two robots want the same cell: a mover yields; of two movers, the later
            if r in moving:
                return r, other
            return other, r
        for r in sorted(moving, key=lambda x: self._key(x, rank)):
            layer = self.robots[r].layer
            o = at.get((layer, self.cells[r]))
            if o is not None and o != r and o in moving and want[r] == self.cells[o]:
                loser = max((r, o), key=lambda x: self._key(x, rank))
                return loser, (o if loser == r else r)
        return None

    def _advance(self, want: Mapping[str, Node], blocked_by: Mapping[str, set[str]]) -> None:
        for g, tr in self.tracks.items():
            if tr is None or tr.stays:
                continue
            nxt = tr.seq[tr.next_index]
            arrived = frozenset(r for r, c in zip(tr.robots, nxt, strict=False) if want[r] == c)
            progressed = arrived != tr.arrived
            if len(arrived) == len(tr.robots):
                if tr.next_index <= tr.index:
                    tr.loops += 1
                tr.index = tr.next_index
                tr.arrived = frozenset()
                if tr.index == len(tr.seq) - 1:
                    pass
            else:
                tr.arrived = arrived
            if progressed:
                self.waited[g] = 0
                self._reported.discard(g)
            else:
                self.waited[g] = min(self.waited[g] + 1, self.deadlock_after)
                if self.waited[g] >= self.deadlock_after and g not in self._reported:
                    self._reported.add(g)
                    self.log.append({"type": "deadlock", "group": g,
                                     "blocked_by": sorted(blocked_by.get(g, ())),
                                     "waited": self.deadlock_after,
                                     "cells": {r: self.cells[r] for r in tr.robots}})

    def snapshot(self) -> tuple[Any, ...]:
        """Return the dispatcher's whole state as a hashable value."""
        tracks = tuple(
            None if tr is None else (tr.robots, tr.seq, tr.loop_start, tr.index, tr.arrived)
            for tr in (self.tracks[g] for g in self.order))
        return (tuple(sorted(self.cells.items())), tracks,
                tuple(self.idle[g] for g in self.order),
                tuple(self.waited[g] for g in self.order),
                tuple(sorted(self._reported)))
