"""When the closed loop has settled into independent robot cycles (a product lasso).

After the last event, each group runs its suffix forever, but the joint state
repeats only at the least common multiple of the suffix lengths (1.6 million
steps for the ws40_4+1 scenario). The infinite trace is nonetheless known
much earlier: once

1. no event is left and no environment response is in progress (so the
   sensors and locations never change again),
2. no group has a planning request pending or a re-plan due (so the manager
   loads no other plan: with constant sensors none is ever requested), and
3. every robot of a group with a plan stands on the joint state its group
   last reached, inside the suffix, and no two robots of one layer can ever
   collide or swap on their cycles (decided exactly, pair by pair, with the
   Chinese remainder theorem below), so the dispatcher never deviates from
   the plans,

robot ``r`` is at ``cycle_r[(t - t0) % len(cycle_r)]`` at every step
``t >= t0``. The simulator checks that prediction for one whole longest
cycle before it closes the trace with a ``lasso-product`` record
(docs/trace-format.md); docs/theory.md has the argument that the trace so
closed is the run's infinite word.

>>> cycles_collide(("a", "b"), ("c", "b", "d"))    # both on b at step 1
True
>>> cycles_collide(("a", "b"), ("b", "c", "d", "e"))  # b at odd and even steps apart
False
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Mapping, Sequence
from typing import Any

from ltlreact.ts import Node

__all__ = ["robot_cycles", "planned_cycles", "cycles_collide", "any_collision", "read_set",
           "components", "ComponentWatch"]


def robot_cycles(env: Any, manager: Any, dispatcher: Any) -> dict[str, tuple[Node, ...]] | None:
    """Return each robot's cycle of cells from this step on, or None while not settled.

    Called at the start of a step, before the manager acts: a robot's cycle
    starts with the cell it stands on now.
    """
    cycles = planned_cycles(env, manager, dispatcher)
    if cycles is None:
        return None
    layers = {r: dispatcher.robots[r].layer for r in cycles}
    return None if any_collision(cycles, layers) else cycles


def planned_cycles(env: Any, manager: Any, dispatcher: Any
                   ) -> dict[str, tuple[Node, ...]] | None:
    """Return the robots' cycles if conditions 1-3 hold but for collisions, else None."""
    if env.progress:
        return None
    for gs in manager.groups.values():
        if gs.pending is not None or gs.replan or gs.phase == "planning":
            return None
    cycles: dict[str, tuple[Node, ...]] = {}
    for g in dispatcher.order:
        tr = dispatcher.tracks[g]
        if tr is None:
            continue
        if tr.index < tr.loop_start or tr.arrived:
            return None
        here = tr.seq[tr.index]
        if any(dispatcher.cells[r] != here[i] for i, r in enumerate(tr.robots)):
            return None
        suffix = tr.seq[tr.loop_start:]
        k = tr.index - tr.loop_start
        n = len(suffix)
        for i, r in enumerate(tr.robots):
            cyc = tuple(suffix[(k + j) % n][i] for j in range(n))
            cycles[r] = _shortest_period(cyc)
    for r, c in dispatcher.cells.items():
        cycles.setdefault(r, (c,))       # robots without a plan hold their cells
    return cycles


def _shortest_period(cyc: tuple[Node, ...]) -> tuple[Node, ...]:
    """Return the shortest prefix of ``cyc`` whose repetition is ``cyc``."""
    n = len(cyc)
    for p in range(1, n + 1):
        if n % p == 0 and all(cyc[j] == cyc[j % p] for j in range(n)):
            return cyc[:p]
    return cyc  # pragma: no cover - p = n always matches


def cycles_collide(a: Sequence[Node], b: Sequence[Node]) -> bool:
    """Return whether robots cycling on ``a`` and ``b`` from step 0 ever meet or swap.

    At step ``k`` they are on ``a[k % len(a)]`` and ``b[k % len(b)]``. Phases
    ``i`` of ``a`` and ``j`` of ``b`` occur at a common step exactly when
    ``i = j (mod gcd(len(a), len(b)))`` (Chinese remainder theorem).
    """
    la, lb = len(a), len(b)
    g = math.gcd(la, lb)
    at: dict[Node, list[int]] = {}
    moves: dict[tuple[Node, Node], list[int]] = {}
    for i, c in enumerate(a):
        at.setdefault(c, []).append(i)
        nxt = a[(i + 1) % la]
        if nxt != c:
            moves.setdefault((c, nxt), []).append(i)
    for j, c in enumerate(b):
        if any((i - j) % g == 0 for i in at.get(c, ())):
            return True                              # one cell at one step
        nxt = b[(j + 1) % lb]
        if nxt != c and any((i - j) % g == 0 for i in moves.get((nxt, c), ())):
            return True                              # a swap: a goes nxt -> c as b goes c -> nxt
    return False


def any_collision(cycles: Mapping[str, Sequence[Node]], layers: Mapping[str, str]) -> bool:
    """Return whether two robots of one layer ever collide on their cycles."""
    names = sorted(cycles)
    for x, r in enumerate(names):
        for s in names[x + 1:]:
            if layers[r] == layers[s] and cycles_collide(cycles[r], cycles[s]):
                return True
    return False


# --------------------------------------------------------------------------- component lassos


def read_set(dispatcher: Any, r: str, here: Node, goal: Node | None) -> frozenset[Node]:
    """Return the cells whose occupancy decides robot ``r``'s greedy move toward ``goal``.

    The dispatcher's greedy move (``Dispatcher._greedy``) takes the first
    neighbour of least distance to the goal, preferring a free one; it stays
    when no neighbour is closer than ``here`` or as close and free. So the
    occupancy of a cell changes the move only when that cell is one of
    several neighbours of least distance, or of the same distance as
    ``here``: those cells are the read set. A robot that follows its plan
    (its goal one move away, or its own cell) reads no cell.

    >>> from ltlreact.dispatcher import Dispatcher
    >>> from ltlreact.ts import RobotTS
    >>> sq = {(x, y): [((x + dx, y + dy), 1) for dx, dy in ((1, 0), (-1, 0), (0, 1), (0, -1))
    ...                if 0 <= x + dx < 3 and 0 <= y + dy < 3] for x in range(3) for y in range(3)}
    >>> d = Dispatcher({"a": RobotTS.build("a", sq, start=(0, 0), stay_cost=0, labels={})},
    ...                {"g": ("a",)})
    >>> sorted(read_set(d, "a", (0, 0), (1, 1)))      # two shortest first steps
    [(0, 1), (1, 0)]
    >>> read_set(d, "a", (0, 0), (1, 0)), read_set(d, "a", (0, 0), (0, 0))
    (frozenset(), frozenset())
    """
    if goal is None or goal == here:
        return frozenset()
    far = 1 << 30
    dist = dispatcher.distances(r, goal)
    d_here = dist.get(here, far)
    near = [n for n, _ in dispatcher.robots[r].moves[here] if n != here]
    if not near:
        return frozenset()
    best = min(dist.get(n, far) for n in near)
    tied = frozenset(n for n in near if dist.get(n, far) == best)
    if best < d_here and len(tied) == 1:
        return frozenset()                  # one strictly closer cell: taken, free or not
    return tied if best <= d_here else frozenset()


def components(problem: Any) -> tuple[tuple[tuple[str, ...], tuple[str, ...], tuple[str, ...]],
                                      ...]:
    """Return the closed loop's independent parts: ``(groups, robots, sensors)`` per part.

    Two groups are in one part when they share a sensor; a sensor belongs to
    the groups whose queries read it (``psi``, or a proposition ``near`` it)
    and to the groups of the robots that can make its response. A robot of no
    group is a part of its own (it holds its cell). Robots of one layer in
    different parts meet only through the dispatcher, which
    :class:`ComponentWatch` watches: docs/theory.md, "Part lassos", proves
    that the parts evolve independently while no cooperative round runs and
    no robot of one layer stands a move away from a robot of another part.

    >>> from ltlreact.spec import load_spec
    >>> from ltlreact.problem import problem_from_spec
    >>> [p[0] for p in components(problem_from_spec(load_spec("examples/surveillance/spec.yaml")))]
    [('omega1',), ('omega2',)]
    """
    import re

    parent: dict[str, str] = {}

    def find(x: str) -> str:
        parent.setdefault(x, x)
        while parent[x] != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x

    def join(a: str, b: str) -> None:
        parent[find(a)] = find(b)

    group_of = {r: g.name for g in problem.groups for r in g.robots}

    def owner(r: str) -> str:
        return f"g:{group_of[r]}" if r in group_of else f"r:{r}"

    for r in problem.robots:
        find(owner(r))
    for s in problem.sensors:
        find(f"s:{s}")
    for g in problem.groups:
        find(f"g:{g.name}")
        for q in g.queries:
            for name in re.findall(r"[A-Za-z_][A-Za-z0-9_.]*", q.psi):
                if name in problem.sensors:
                    join(f"g:{g.name}", f"s:{name}")
            for p in q.props:
                near = problem.props[p].near_sensor
                if near is not None:
                    join(f"g:{g.name}", f"s:{near}")
    for s, rule in problem.environment.items():
        for step in rule.response:
            pd = problem.props.get(step.prop)
            for r in set(step.robots) | (set(pd.robots) if pd is not None else set()):
                if r in problem.robots:
                    join(f"s:{s}", owner(r))
            if pd is not None and pd.near_sensor is not None:
                join(f"s:{s}", f"s:{pd.near_sensor}")
    parts: dict[str, tuple[list[str], list[str], list[str]]] = {}
    for g in problem.groups:
        parts.setdefault(find(f"g:{g.name}"), ([], [], []))[0].append(g.name)
    for r in problem.robots:
        parts.setdefault(find(owner(r)), ([], [], []))[1].append(r)
    for s in problem.sensors:
        parts.setdefault(find(f"s:{s}"), ([], [], []))[2].append(s)
    out = [(tuple(gs), tuple(rs), tuple(ss)) for gs, rs, ss in parts.values()]
    return tuple(sorted(out, key=lambda p: (p[0], p[1], p[2])))


class ComponentWatch:
    """Find each independent part's own lasso; compose the run's trace from them.

    Called at the start of every step after the last event (before the step
    runs), with the run's state and the steps recorded so far. Each part's
    state (its sensors, locations and responses; its groups' manager state,
    plans, cursors, waits and deadlock reports; its robots' cells) is hashed
    with the schedule's phase; the part's lasso is its first repetition
    ``(j, n)`` whose steps ``j .. n-1`` ran without a cooperative round of
    the dispatcher (the one step that couples layers) and without a change
    of its turn. docs/theory.md proves the composed word is the run's.
    """

    def __init__(self, problem: Any, env: Any, manager: Any, dispatcher: Any,
                 schedule: Any) -> None:
        self.parts = components(problem)
        self.env, self.manager, self.dispatcher, self.schedule = env, manager, dispatcher, schedule
        touched = {x for e in schedule.events for x, _ in (*e.set, *e.location)}
        #: whether a part's state is hashed with the schedule's phase: its sensors have events
        self.timed = [bool(touched & set(p[2])) for p in self.parts]
        self.seen: list[dict[Any, int]] = [{} for _ in self.parts]
        self.lassos: list[tuple[int, int] | None] = [None for _ in self.parts]
        #: every part's state at every step from ``first`` on
        self.keys: list[list[Any]] = [[] for _ in self.parts]
        self.first: int | None = None
        #: per part, the steps whose dispatcher round may have coupled it to another part (a
        #: cooperative search, a turn change, a robot of another part within reach)
        self.coupled: list[list[int]] = [[] for _ in self.parts]
        part_of = {r: i for i, p in enumerate(self.parts) for r in p[1]}
        grouped = {r for g in problem.groups for r in g.robots}
        layers: dict[str, list[str]] = {}
        for r in sorted(grouped):
            layers.setdefault(dispatcher.robots[r].layer, []).append(r)
        #: pairs of robots of one layer in different parts (robots of no group never move)
        self.pairs = [(r, s) for rs in layers.values() for x, r in enumerate(rs)
                      for s in rs[x + 1:] if part_of[r] != part_of[s]]
        self._paired = sorted({r for pair in self.pairs for r in pair})
        self.part_of = part_of
        self.cells: list[dict[str, Node]] = []
        #: per step from ``first`` on: each paired robot's read set (:func:`read_set`)
        self.reads: list[dict[str, frozenset[Node]]] = []
        self._met: tuple[Any, bool] | None = None
        self._searches = dispatcher.stats["searches"]
        self._turn = dispatcher.turn

    @property
    def useful(self) -> bool:
        """Return whether there are at least two parts (else the joint lasso is the same)."""
        return len(self.parts) > 1

    def before_dispatch(self, t: int) -> None:
        """Note, before step ``t``'s dispatcher round, which cells each robot's move reads.

        Called after the manager's step (the goals are those the dispatcher will use), on
        the cells of the start of step ``t`` (which :meth:`step` recorded). A robot of
        another part standing on a cell of a robot's read set couples the two parts.
        """
        d = self.dispatcher
        cells = d.cells
        goals = d._goals()
        reads = {r: read_set(d, r, cells[r], goals.get(r)) for r in self._paired}
        self.reads.append(reads)
        for r, s in self.pairs:
            if cells[s] in reads[r] or cells[r] in reads[s]:
                for i in (self.part_of[r], self.part_of[s]):
                    if not self.coupled[i] or self.coupled[i][-1] != t:
                        self.coupled[i].append(t)

    def after_step(self, t: int) -> None:
        """Note whether step ``t``'s dispatcher round coupled the parts."""
        d = self.dispatcher
        if d.stats["searches"] != self._searches or d.turn != self._turn:
            for c in self.coupled:
                if not c or c[-1] != t:
                    c.append(t)
        self._searches, self._turn = d.stats["searches"], d.turn

    def _key(self, i: int, t: int) -> Any:
        groups, robots, sensors = self.parts[i]
        env, d, m = self.env, self.dispatcher, self.manager
        env_part = (tuple((s, env.values[s]) for s in sensors),
                    tuple((s, env.locations.get(s)) for s in sensors if s in env.locations),
                    tuple((s, j, h) for s, (j, h, _) in sorted(env.progress.items())
                          if s in sensors),
                    tuple(s for s in env.resets if s in sensors))
        man = []
        for g in groups:
            gs = m.groups[g]
            pend = None if gs.pending is None else (gs.pending[1] - t, gs.pending[2].key)
            tr = d.tracks[g]
            man.append((gs.status, gs.replan, gs.phase, pend, gs.plan_key, gs.locs_used,
                        None if tr is None else (tr.seq, tr.loop_start, tr.index, tr.arrived,
                                                 tr.best),
                        d.idle[g], d.waited[g], g in d._reported))
        return (self.schedule.phase(t) if self.timed[i] else 0, d.turn, env_part, tuple(man),
                tuple(d.cells[r] for r in robots))

    def step(self, t: int) -> bool:
        """Look for each part's lasso at the start of step ``t``; return whether all have one.

        A part whose lasso is known is checked at every later step: its state must be the
        one its loop predicts (else another part's cooperative round moved it, and its
        lasso is looked for again), so that every part is on its loop at the start.
        """
        if self.first is None:
            self.first = t
        self.cells.append(dict(self.dispatcher.cells))
        for i in range(len(self.parts)):
            key = self._key(i, t)
            self.keys[i].append(key)
            lasso = self.lassos[i]
            if lasso is not None:
                if key == self.keys[i][lasso[0] + (t - lasso[0]) % lasso[1] - self.first]:
                    continue
                self.lassos[i] = None           # left its loop: look again
            seen = self.seen[i].get(key)
            if seen is not None:
                coupled = self.coupled[i]
                k = bisect.bisect_left(coupled, seen)
                if not (k < len(coupled) and coupled[k] < t):
                    self.lassos[i] = (seen, t - seen)
                    continue
            self.seen[i][key] = t
        return all(x is not None for x in self.lassos) and not self._may_meet()

    def _may_meet(self) -> bool:
        """Return whether two robots of one layer in different parts may ever interact on
        their loops: at phases that occur at one step (phases ``i``, ``k`` of loops
        starting at ``j_a``, ``j_b`` do iff ``j_a + i = j_b + k`` modulo the gcd of the
        loop lengths: the Chinese remainder theorem), one stands on a cell of the other's
        read set, both stand on one cell or head for one cell, or they swap cells."""
        memo = tuple(self.lassos)
        if self._met is not None and self._met[0] == memo:
            return self._met[1]
        self._met = (memo, self._meet())
        return self._met[1]

    def _meet(self) -> bool:
        first = self.first if self.first is not None else 0
        for r, s in self.pairs:
            la, lb = self.lassos[self.part_of[r]], self.lassos[self.part_of[s]]
            if la is None or lb is None:
                return True
            g = math.gcd(la[1], lb[1])
            a, b = self._classes(r, la, g, first), self._classes(s, lb, g, first)
            for rho, (at_a, read_a, next_a, moves_a) in a.items():
                at_b, read_b, next_b, moves_b = b.get(rho, (set(), set(), set(), set()))
                if read_a & at_b or read_b & at_a or at_a & at_b or next_a & next_b \
                        or any((n, c) in moves_b for c, n in moves_a):
                    return True
        return False

    def _classes(self, r: str, lasso: tuple[int, int], g: int, first: int
                 ) -> dict[int, tuple[set[Node], set[Node], set[Node], set[tuple[Node, Node]]]]:
        """Return, per phase class mod ``g``, ``r``'s cells, read sets, next cells and moves."""
        j, q = lasso
        out: dict[int, tuple[set[Node], set[Node], set[Node], set[tuple[Node, Node]]]] = {}
        for i in range(q):
            c = self.cells[j + i - first][r]
            nxt = self.cells[j + (i + 1) % q - first][r]
            at, read, following, moves = out.setdefault((j + i) % g,
                                                        (set(), set(), set(), set()))
            at.add(c)
            read.update(self.reads[j + i - first][r])
            following.add(nxt)
            if nxt != c:
                moves.add((c, nxt))
        return out

    def compose(self, trace: Sequence[Mapping[str, Any]], length: int) -> list[dict[str, Any]]:
        """Return steps ``J .. J+length-1`` of the run from the parts' lassos (``J`` = start)."""
        start = self.start
        out = []
        for u in range(start, start + length):
            rec: dict[str, Any] = {"type": "step", "t": u, "sensors": {}, "locations": {},
                                   "robots": {}}
            for (_, robots, sensors), lasso in zip(self.parts, self.lassos, strict=True):
                assert lasso is not None
                j, q = lasso
                src = trace[j + (u - j) % q]
                for s in sensors:
                    rec["sensors"][s] = src["sensors"][s]
                    if s in src["locations"]:
                        rec["locations"][s] = src["locations"][s]
                for r in robots:
                    rec["robots"][r] = src["robots"][r]
            first = trace[0]
            rec["sensors"] = {s: rec["sensors"][s] for s in first["sensors"]}
            rec["locations"] = {s: rec["locations"][s] for s in first["locations"]}
            rec["robots"] = {r: rec["robots"][r] for r in first["robots"]}
            out.append(rec)
        return out

    @property
    def start(self) -> int:
        """Return the first step from which every part is on its loop."""
        return max(x[0] for x in self.lassos if x is not None)

    @property
    def periods(self) -> dict[str, int]:
        """Return each robot's period: its part's loop length."""
        out: dict[str, int] = {}
        for (_, robots, _), lasso in zip(self.parts, self.lassos, strict=True):
            for r in robots:
                out[r] = lasso[1] if lasso is not None else 1
        return out

    @property
    def loop_length(self) -> int:
        """Return the joint loop's length: the lcm of the parts' loop lengths."""
        return math.lcm(*(x[1] for x in self.lassos if x is not None))
