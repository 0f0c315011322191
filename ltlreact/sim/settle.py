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

import math
from collections.abc import Mapping, Sequence
from typing import Any

from ltlreact.ts import Node

__all__ = ["robot_cycles", "planned_cycles", "cycles_collide", "any_collision"]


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
