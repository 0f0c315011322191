"""Dispatcher: plans to collision-free, timed, one-step-at-a-time trajectories.

Singh & Saha (Sec. III, Fig. 2) let a dispatcher refine the manager's
high-level plans into low-level collision-free trajectories and cite
cooperative pathfinding for it (D. Silver, "Cooperative Pathfinding",
AIIDE 2005). The planner ignores collisions, so a plan may ask two robots to
share a cell or to swap cells in one step. Here a plan's joint states are
*waypoints*: a group's robots head for the next joint state of their plan,
and the group moves on to the following one when every robot of the group
stands on its cell of it *at the same step* (so every joint state of the
plan is visited, whole, in plan order).

Every time step each robot proposes one action (the next waypoint if it is
one move away, else a step along a shortest path to it). When the proposals
collide, the dispatcher runs windowed cooperative A* (WHCA*): robots in
priority order search space-time paths of ``window`` steps to their
waypoints against a reservation table of the paths already chosen, keyed by
``(layer, cell, t)`` (vertex conflicts) and ``(layer, from, to, t)`` (edge
conflicts, i.e. swaps); robots of different layers never conflict. So a
robot steps aside or detours instead of waiting forever, and only the first
step of each path is executed (the search is redone the next step). A final
pass makes any robot whose step still conflicts wait (collision freedom
never depends on the search).

Priorities: robots with a plan before robots without; the group that has
waited longest first; robots still heading for their waypoint before robots
parked on theirs (a parked robot may be pushed aside and comes back); then
group and robot order, rotated while some group is blocked, so no robot
keeps the lowest priority forever (livelock). Robots of a group waiting for a
plan (or whose planning failed) hold position and are never pushed: the
next plan starts from their cells. Robots of a group without a task (idle)
are pushed aside (a ``sidestep`` record).

A group that makes no progress (neither reaches its next joint state nor
gets closer to it) for ``deadlock_after`` steps is reported: one
``deadlock`` record per episode, naming the robots in the way. The whole
state is :meth:`snapshot` (hashable; the simulator's lasso detection).

>>> from ltlreact.ts import RobotTS
>>> line = {(x, 0): [((x + d, 0), 1) for d in (-1, 1) if 0 <= x + d < 3] for x in range(3)}
>>> a = RobotTS.build("a", line, start=(0, 0), stay_cost=0, labels={})
>>> b = RobotTS.build("b", line, start=(2, 0), stay_cost=0, labels={})
>>> d = Dispatcher({"a": a, "b": b}, {"g1": ("a",), "g2": ("b",)})
>>> d.load("g1", ("a",), (), (((0, 0),), ((1, 0),)))
>>> d.load("g2", ("b",), (), (((2, 0),), ((1, 0),)))
>>> d.step()["a"], d.cells["b"]     # both want (1, 0): g1 has the lower index
((1, 0), (2, 0))

Two robots of one group asked to swap cells (the planner allows it) get
past each other through a free cell:

>>> sq = {(x, y): [((x + dx, y + dy), 1) for dx, dy in ((1, 0), (-1, 0), (0, 1), (0, -1))
...                if 0 <= x + dx < 2 and 0 <= y + dy < 2] for x in range(2) for y in range(2)}
>>> r1 = RobotTS.build("r1", sq, start=(0, 0), stay_cost=0, labels={})
>>> r2 = RobotTS.build("r2", sq, start=(1, 0), stay_cost=0, labels={})
>>> d = Dispatcher({"r1": r1, "r2": r2}, {"g": ("r1", "r2")})
>>> d.load("g", ("r1", "r2"), (), (((0, 0), (1, 0)), ((1, 0), (0, 0))))
>>> [tuple(d.step().values()) for _ in range(3)]
[((1, 0), (1, 1)), ((1, 0), (0, 1)), ((1, 0), (0, 0))]
>>> d.position("g")
(1, 0)

Every loop is bounded: the final pass forces at most one wait per robot
that moves (each forced wait turns a mover into a stayer), and each search
expands every space-time state ``(cell, t)``, ``t <= window``, at most once.
What no wait can repair is a *fault* of the step, never a hang: robots of
one layer standing on one cell (only possible when they start there, which
``ltlreact check`` rejects) stay where they are until one of them moves off,
and a ``dispatcher-fault`` record (``reason``: ``shared-cell``, once per
episode; ``conflict-bound`` / ``search-bound`` if a bound is ever hit, in
which case the robots concerned wait) is logged:

>>> c = RobotTS.build("c", line, start=(0, 0), stay_cost=0, labels={})
>>> e = RobotTS.build("e", line, start=(0, 0), stay_cost=0, labels={})
>>> d = Dispatcher({"c": c, "e": e}, {"g": ("c", "e")})
>>> d.step(), [(x["type"], x["reason"], x["robots"]) for x in d.log]
({'c': (0, 0), 'e': (0, 0)}, [('dispatcher-fault', 'shared-cell', ['c', 'e'])])
"""

from __future__ import annotations

import heapq
from collections import deque
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from ltlreact.errors import LtlreactError
from ltlreact.ts import Node, RobotTS

__all__ = ["Dispatcher", "GroupTrack", "FAULT"]

_FAR = 1 << 30

#: The ``type`` of a dispatcher record for what no wait can repair (see the module).
FAULT = "dispatcher-fault"


@dataclass
class GroupTrack:
    """A group's plan and where its robots are in it.

    The group last reached ``seq[index]`` (``seq = prefix + suffix``) and
    heads for ``seq[next_index]``; ``arrived`` robots stand on their cell of
    it now (empty right after a joint state was reached); ``best`` is the
    least total distance to it seen since (progress, for deadlock detection).
    """

    robots: tuple[str, ...]
    seq: tuple[tuple[Node, ...], ...]
    loop_start: int
    index: int = 0
    arrived: frozenset[str] = frozenset()
    loops: int = 0
    best: int | None = None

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

    @property
    def target(self) -> tuple[Node, ...]:
        """Return the joint state the robots head for."""
        return self.seq[0] if self.stays else self.seq[self.next_index]


class Dispatcher:
    """Collision-free step-by-step execution of the groups' plans (see the module)."""

    def __init__(self, robots: Mapping[str, RobotTS], groups: Mapping[str, Sequence[str]], *,
                 deadlock_after: int = 8, sidestep: bool = True, window: int = 8) -> None:
        if isinstance(deadlock_after, bool) or not isinstance(deadlock_after, int) \
                or deadlock_after < 1:
            raise LtlreactError(f"deadlock_after={deadlock_after!r} is invalid",
                                hint="pass an integer deadlock_after >= 1")
        if isinstance(window, bool) or not isinstance(window, int) or window < 1:
            raise LtlreactError(f"window={window!r} is invalid",
                                hint="pass an integer window >= 1 (steps of look-ahead)")
        self.robots = dict(robots)
        self.names = tuple(self.robots)
        self.group_robots = {g: tuple(rs) for g, rs in groups.items()}
        self.group_of = {r: g for g, rs in self.group_robots.items() for r in rs}
        for r in self.group_of:
            if r not in self.robots:
                raise LtlreactError(f"group {self.group_of[r]} names unknown robot {r!r}",
                                    hint="group the dispatcher's robots")
        self.order = tuple(self.group_robots)
        self.cells: dict[str, Node] = {r: ts.start for r, ts in self.robots.items()}
        self.tracks: dict[str, GroupTrack | None] = {g: None for g in self.order}
        self.idle: dict[str, bool] = {g: True for g in self.order}
        self.waited: dict[str, int] = {g: 0 for g in self.order}
        self.deadlock_after = deadlock_after
        self.sidestep = sidestep
        self.window = window
        self.turn = 0
        self.log: list[dict[str, Any]] = []
        #: counters (not part of the state): cooperative searches, detour steps, sidesteps
        self.stats: dict[str, int] = {"searches": 0, "detour_steps": 0, "sidesteps": 0,
                                      "waits_forced": 0, "faults": 0}
        self._reported: set[str] = set()
        #: shared cells already reported (``(layer, cell, robots)``), one record per episode
        self._shared: frozenset[tuple[str, Node, tuple[str, ...]]] = frozenset()
        self._dist: dict[tuple[str, Node], dict[Node, int]] = {}
        self._back: dict[str, dict[Node, list[Node]]] = {}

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
        for k, js in enumerate(seq):
            for r, c in zip(robots, js, strict=False):
                if c not in self.robots[r].moves:
                    raise LtlreactError(f"plan for {group}: joint state {k} puts {r} on "
                                        f"{c!r}, which is not a node of its system",
                                        hint="plan on the robots' transition systems")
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

    # -- distances (true-distance heuristic, Silver's "reverse" search, cached) -------------
    def distances(self, robot: str, goal: Node) -> Mapping[Node, int]:
        """Return the number of moves from every cell to ``goal`` for ``robot`` (reachable ones)."""
        key = (robot, goal)
        out = self._dist.get(key)
        if out is None:
            back = self._back.get(robot)
            if back is None:
                back = {}
                for u, succ in self.robots[robot].moves.items():
                    for v, _ in succ:
                        back.setdefault(v, []).append(u)
                self._back[robot] = back
            out = {goal: 0}
            queue = deque([goal])
            while queue:
                v = queue.popleft()
                for u in back.get(v, ()):
                    if u not in out:
                        out[u] = out[v] + 1
                        queue.append(u)
            self._dist[key] = out
        return out

    def _d(self, robot: str, cell: Node, goal: Node) -> int:
        return self.distances(robot, goal).get(cell, _FAR)

    # -- one time step ---------------------------------------------------------------------
    def _goals(self) -> dict[str, Node | None]:
        """Return each robot's goal cell; None for a robot that must hold position."""
        goals: dict[str, Node | None] = {}
        for r in self.names:
            g = self.group_of.get(r)
            if g is None or (self.tracks[g] is None and self.idle[g]):
                goals[r] = self.cells[r] if self.sidestep else None
            elif self.tracks[g] is None:
                goals[r] = None
        for tr in self.tracks.values():
            if tr is not None:
                for r, c in zip(tr.robots, tr.target, strict=False):
                    # a robot that visited its waypoint parks wherever it is now
                    goals[r] = self.cells[r] if r in tr.arrived else c
        return goals

    def _priority(self, goals: Mapping[str, Node | None]) -> list[str]:
        n_g, n_r = max(1, len(self.order)), max(1, len(self.names))

        def key(r: str) -> tuple[int, int, int, int, int]:
            g = self.group_of.get(r)
            busy = g is not None and self.tracks[g] is not None
            gi = (self.order.index(g) - self.turn) % n_g if g is not None else n_g
            return (0 if busy else 1, -self.waited.get(g, 0) if g else 0,
                    1 if self.cells[r] == goals[r] else 0, gi,
                    (self.names.index(r) - self.turn) % n_r)
        return sorted((r for r in self.names if goals[r] is not None), key=key)

    def _greedy(self, r: str, goal: Node, occupied: set[tuple[str, Node]]) -> Node:
        here = self.cells[r]
        if here == goal:
            return here
        dist = self.distances(r, goal)
        layer = self.robots[r].layer
        best, best_key = here, (dist.get(here, _FAR), 1)
        for n, _ in self.robots[r].moves[here]:
            k = (dist.get(n, _FAR), 1 if (layer, n) in occupied else 0)
            if k < best_key:
                best, best_key = n, k
        return best

    def step(self) -> dict[str, Node]:
        """Move every robot one step (or keep it), collision-free; return the new cells.

        Always returns in bounded time; what no wait can repair is logged as a
        ``dispatcher-fault`` record (see the module), never raised.
        """
        self._check_shared()
        goals = self._goals()
        order = self._priority(goals)
        occupied = {(self.robots[o].layer, c) for o, c in self.cells.items()}
        want = dict(self.cells)
        for r in order:
            g = goals[r]
            if g is not None:
                want[r] = self._greedy(r, g, occupied)
        if self._conflict(want, order) is not None:
            self.stats["searches"] += 1
            want = self._cooperative(goals, order)
        blocked_by = self._resolve(want, order)
        for r in order:
            c, g = self.cells[r], goals[r]
            if want[r] != c and g == c:
                self.stats["sidesteps"] += 1
                self.log.append({"type": "sidestep", "robot": r, "from": c, "to": want[r]})
            elif want[r] != c and want[r] != g and g is not None and \
                    self._d(r, want[r], g) >= self._d(r, c, g):
                self.stats["detour_steps"] += 1
        self._advance(want, goals, blocked_by)
        self.cells = want
        if any(w >= self.deadlock_after for w in self.waited.values()):
            self.turn = (self.turn + 1) % (max(1, len(self.order)) * max(1, len(self.names)))
        return dict(want)

    def _fault(self, reason: str, robots: Sequence[str], **extra: Any) -> None:
        self.stats["faults"] += 1
        self.log.append({"type": FAULT, "reason": reason, "robots": sorted(robots),
                         "cells": {r: self.cells[r] for r in sorted(robots)}, **extra})

    def _check_shared(self) -> None:
        """Log a fault for every new episode of robots of one layer on one cell."""
        on: dict[tuple[str, Node], list[str]] = {}
        for r in self.names:
            on.setdefault((self.robots[r].layer, self.cells[r]), []).append(r)
        shared = frozenset((layer, c, tuple(rs)) for (layer, c), rs in on.items()
                           if len(rs) > 1)
        for layer, c, rs in sorted(shared - self._shared, key=repr):
            self._fault("shared-cell", rs, layer=layer, cell=c)
        self._shared = shared

    def _conflict(self, want: Mapping[str, Node], order: Sequence[str]
                  ) -> tuple[str, str] | None:
        """Return ``(loser, winner)`` of the first vertex or swap conflict of ``want``.

        The loser always moves in ``want`` (so making it wait resolves the
        conflict): robots that stay on a cell they already share are no
        conflict here (no wait can separate them; :meth:`_check_shared`
        reports them).
        """
        rank = {r: i for i, r in enumerate(order)}
        low = len(order)
        at: dict[tuple[str, Node], str] = {}
        for r in sorted(want, key=lambda x: (rank.get(x, low), x)):
            key = (self.robots[r].layer, want[r])
            other = at.get(key)
            if other is None:
                at[key] = r
                continue
            # two robots want one cell: a mover yields to a robot that stays
            if want[r] != self.cells[r]:
                return r, other
            if want[other] != self.cells[other]:
                return other, r
            # both stay on the cell they share: a fault, not a conflict a wait resolves
        for r in sorted(want, key=lambda x: (rank.get(x, low), x)):
            if want[r] == self.cells[r]:
                continue
            o = at.get((self.robots[r].layer, self.cells[r]))
            if o is not None and o != r and want[o] != self.cells[o] \
                    and want[o] == self.cells[r] and want[r] == self.cells[o]:
                loser = max((r, o), key=lambda x: (rank.get(x, low), x))
                return loser, (o if loser == r else r)
        return None

    def _resolve(self, want: dict[str, Node], order: Sequence[str]) -> dict[str, set[str]]:
        """Make robots wait until ``want`` is collision-free; return who blocked whom.

        Each forced wait turns one mover into a stayer, so at most one round
        per mover; should a round not do so (a bug), the step is a
        ``conflict-bound`` fault and every robot waits.
        """
        blocked_by: dict[str, set[str]] = {}
        movers = sum(1 for r, c in want.items() if c != self.cells[r])
        for _ in range(movers + 1):
            conflict = self._conflict(want, order)
            if conflict is None:
                return blocked_by
            loser, winner = conflict
            blocked_by.setdefault(loser, set()).add(winner)
            if want[loser] == self.cells[loser]:
                break                  # no progress: would loop forever
            want[loser] = self.cells[loser]
            self.stats["waits_forced"] += 1
        stuck = sorted(r for r, c in want.items() if c != self.cells[r])
        self._fault("conflict-bound", stuck or sorted(want), rounds=movers + 1)
        want.update(self.cells)
        return blocked_by

    def _cooperative(self, goals: Mapping[str, Node | None], order: Sequence[str]
                     ) -> dict[str, Node]:
        """Return every robot's first step of a windowed cooperative A* (WHCA*) round."""
        vertex: set[tuple[str, Node, int]] = set()
        edge: set[tuple[str, Node, Node, int]] = set()
        static = {(self.robots[r].layer, self.cells[r]) for r in self.names
                  if goals[r] is None}
        occupied = {(self.robots[o].layer, c) for o, c in self.cells.items()}
        want = dict(self.cells)
        w = self.window
        for r in order:
            goal = goals[r]
            if goal is None:
                continue
            path = self._search(r, goal, vertex, edge, static, occupied)
            layer = self.robots[r].layer
            for t in range(1, w + 1):
                c = path[min(t, len(path) - 1)]
                vertex.add((layer, c, t))
                if t < len(path):
                    edge.add((layer, path[t - 1], c, t))
            want[r] = path[1] if len(path) > 1 else path[0]
        return want

    def _search(self, r: str, goal: Node, vertex: set[tuple[str, Node, int]],
                edge: set[tuple[str, Node, Node, int]], static: set[tuple[str, Node]],
                occupied: set[tuple[str, Node]]) -> list[Node]:
        """Return a space-time path of ``r`` from its cell toward ``goal`` (``[cell]``: wait)."""
        ts = self.robots[r]
        layer = ts.layer
        start = self.cells[r]
        dist = self.distances(r, goal)
        if start not in dist:          # the goal is out of reach: stay (if one can)
            goal, dist = start, self.distances(r, start)
        w = self.window

        def settled(c: Node, t: int) -> bool:
            return c == goal and all((layer, c, u) not in vertex for u in range(t + 1, w + 1))

        if settled(start, 0) and (layer, start, 1) not in vertex:
            return [start]
        heap: list[tuple[int, int, int, Node, int]] = [(dist[start], dist[start], 0, start, 0)]
        cost: dict[tuple[Node, int], int] = {(start, 0): 0}
        parent: dict[tuple[Node, int], tuple[Node, int]] = {}
        closed: set[tuple[Node, int]] = set()
        # every space-time state (cell, t <= w) is expanded at most once
        bound = len(ts.moves) * (w + 1)
        tie = 0
        while heap:
            _f, _h, _tie, c, t = heapq.heappop(heap)
            if (c, t) in closed:
                continue               # a stale entry (the heuristic is consistent)
            if len(closed) >= bound:
                self._fault("search-bound", [r], expanded=len(closed))
                return [start]
            closed.add((c, t))
            g = cost[(c, t)]
            if t == w or (t > 0 and settled(c, t)):
                path = [c]
                node = (c, t)
                while node in parent:
                    node = parent[node]
                    path.append(node[0])
                return path[::-1]
            nt = t + 1
            for n in (c, *(m for m, _ in ts.moves[c])):
                if (layer, n) in static or (layer, n, nt) in vertex or n not in dist:
                    continue
                if n != c and (layer, n, c, nt) in edge:
                    continue
                ng = g + 1 + (1 if n != c and n != goal and (layer, n) in occupied else 0)
                if cost.get((n, nt), _FAR) <= ng:
                    continue
                cost[(n, nt)] = ng
                parent[(n, nt)] = (c, t)
                tie += 1
                heapq.heappush(heap, (ng + dist[n], dist[n], tie, n, nt))
        return [start]

    def _advance(self, want: Mapping[str, Node], goals: Mapping[str, Node | None],
                 blocked_by: Mapping[str, set[str]]) -> None:
        for g, tr in self.tracks.items():
            if tr is None:
                continue
            if tr.stays:
                self.waited[g] = 0
                continue
            target = tr.target
            arrived = tr.arrived | frozenset(r for r, c in zip(tr.robots, target, strict=False)
                                             if want[r] == c)
            if len(arrived) == len(tr.robots):
                if tr.next_index <= tr.index:
                    tr.loops += 1
                tr.index = tr.next_index
                tr.arrived = frozenset()
                tr.best = None
                self.waited[g] = 0
                self._reported.discard(g)
                continue
            tr.arrived = arrived
            total = sum(min(self._d(r, want[r], c), len(self.robots[r].moves))
                        for r, c in zip(tr.robots, target, strict=False) if r not in arrived)
            if tr.best is None or total < tr.best:
                tr.best = total
                self.waited[g] = 0
                self._reported.discard(g)
                continue
            self.waited[g] = min(self.waited[g] + 1, self.deadlock_after)
            if self.waited[g] >= self.deadlock_after and g not in self._reported:
                self._reported.add(g)
                self.log.append({"type": "deadlock", "group": g,
                                 "blocked_by": self._in_the_way(tr, want, goals, blocked_by),
                                 "waited": self.deadlock_after,
                                 "cells": {r: self.cells[r] for r in tr.robots},
                                 "target": {r: c for r, c in zip(tr.robots, target,
                                                                 strict=False)}})

    def _in_the_way(self, tr: GroupTrack, want: Mapping[str, Node],
                    goals: Mapping[str, Node | None],
                    blocked_by: Mapping[str, set[str]]) -> list[str]:
        out: set[str] = set()
        where = {(self.robots[o].layer, c): o for o, c in want.items()}
        for r in tr.robots:
            out |= blocked_by.get(r, set())
            g = goals[r]
            if g is None or want[r] == g or r in tr.arrived:
                continue
            nxt = self._greedy(r, g, set())
            o = where.get((self.robots[r].layer, nxt))
            if o is not None and o != r:
                out.add(o)
        return sorted(out)

    def snapshot(self) -> tuple[Any, ...]:
        """Return the dispatcher's whole state as a hashable value."""
        tracks = tuple(
            None if tr is None else (tr.robots, tr.seq, tr.loop_start, tr.index, tr.arrived,
                                     tr.best)
            for tr in (self.tracks[g] for g in self.order))
        return (tuple(sorted(self.cells.items(), key=lambda kv: kv[0])), tracks,
                tuple(self.idle[g] for g in self.order),
                tuple(self.waited[g] for g in self.order),
                tuple(sorted(self._reported)), self.turn,
                tuple(sorted(self._shared, key=repr)))
