"""Helpers for the planner tests: 4-neighbour grid moves and a random connected grid."""

from __future__ import annotations

import random
from collections.abc import Iterable
from typing import Any

_STEPS = ((1, 0), (-1, 0), (0, 1), (0, -1))


def grid_moves(free: Iterable[tuple[int, int]], cost: int = 1) -> dict[Any, Any]:
    """Return the 4-neighbour moves among the ``free`` cells, each of ``cost``, cells sorted."""
    cells = set(free)
    return {c: [((c[0] + dx, c[1] + dy), cost) for dx, dy in _STEPS
                if (c[0] + dx, c[1] + dy) in cells] for c in sorted(cells)}


def box_moves(w: int, h: int, blocked: frozenset[tuple[int, int]], cost: int = 1,
              ) -> dict[Any, Any]:
    """Return :func:`grid_moves` of the ``w`` x ``h`` box less the ``blocked`` cells."""
    return grid_moves({(x, y) for x in range(w) for y in range(h)} - blocked, cost)


def connected_grid(rng: random.Random, w: int, h: int, drop: int) -> list[tuple[int, int]]:
    """Return the sorted cells of ``w`` x ``h`` less ``1/drop`` of them at random, kept connected.

    The part connected to the least remaining cell is kept, so every robot
    reaches every key.
    """
    free = {(x, y) for x in range(w) for y in range(h)}
    free -= set(rng.sample(sorted(free), k=len(free) // drop))
    start0 = min(free)
    part, todo = {start0}, [start0]
    while todo:
        x, y = todo.pop()
        for dx, dy in _STEPS:
            c = (x + dx, y + dy)
            if c in free and c not in part:
                part.add(c)
                todo.append(c)
    return sorted(part)
