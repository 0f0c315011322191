"""Cells, obstacles and neighbourhoods of a workspace (paper, Sec. II-A1).

The checker (reachability) and :mod:`ltlreact.workspace` (transition systems)
share these definitions. Motion ``4``/``8`` moves in the plane of the cell
(in a 3-D grid: within the start's ``z`` layer, as the paper's ground robots
ignore ``z``), ``6``/``26`` moves in 3-D; diagonal moves are allowed next to
obstacles. A text ``map``'s first line is the top row ``y = Y-1``.

>>> from ltlreact.spec.model import from_data
>>> ws = from_data(Workspace, {"grid": {"size": [3, 2], "map": "..#\\n..."}})
>>> sorted(obstacles(ws))
[(2, 1)]
>>> sorted(neighbours(ws, (0, 0), 4))
[(0, 1), (1, 0)]
>>> len(neighbours(ws, (1, 0), 8))
4
"""

from __future__ import annotations

import functools
import itertools
from collections import deque
from collections.abc import Iterable, Mapping
from types import MappingProxyType
from typing import Literal

from ltlreact.spec.model import Workspace

__all__ = [
    "Motion",
    "offsets",
    "obstacles",
    "map_obstacles",
    "is_cell",
    "free_cells",
    "neighbours",
    "grid_moves",
    "edges_of",
    "adjacent",
    "reachable",
]

Motion = Literal[4, 8, 6, 26, "graph"]
Node = tuple[int, ...] | str


def offsets(motion: int, dims: int) -> tuple[tuple[int, ...], ...]:
    """Return the move offsets of ``motion`` in a grid with ``dims`` dimensions.

    >>> len(offsets(4, 2)), len(offsets(8, 2)), len(offsets(6, 3)), len(offsets(26, 3))
    (4, 8, 6, 26)
    >>> offsets(4, 3)[0]
    (-1, 0, 0)
    """
    plane = 2 if motion in (4, 8) else 3
    full = motion in (8, 26)
    out = []
    for d in itertools.product((-1, 0, 1), repeat=plane):
        n = sum(1 for x in d if x)
        if n == 0 or (not full and n != 1):
            continue
        out.append(tuple(d) + (0,) * (dims - plane))
    return tuple(out)


def map_obstacles(text: str, size: tuple[int, ...]) -> frozenset[tuple[int, int]]:
    """Return the ``#`` cells of a text map (first line is the top row).

    Shape is not checked here (the checker does it); extra lines are ignored.
    """
    rows = text.splitlines()
    height = size[1]
    out = set()
    for i, row in enumerate(rows[:height]):
        y = height - 1 - i
        for x, ch in enumerate(row[: size[0]]):
            if ch == "#":
                out.add((x, y))
    return frozenset(out)


@functools.lru_cache(maxsize=16)
def obstacles(ws: Workspace) -> frozenset[tuple[int, ...]]:
    """Return the blocked cells of a grid workspace (empty for a graph).

    Kept for the last few workspaces (they are frozen): the checker, the
    transition systems and the planner's callers all ask for them.
    """
    if ws.grid is None:
        return frozenset()
    blocked: set[tuple[int, ...]] = {c for c in ws.grid.obstacles if isinstance(c, tuple)}
    if ws.grid.map is not None and len(ws.grid.size) == 2:
        blocked |= map_obstacles(ws.grid.map, ws.grid.size)
    return frozenset(blocked)


def is_cell(ws: Workspace, cell: object) -> bool:
    """Return whether ``cell`` names a cell of the workspace (obstacle or not)."""
    if ws.graph is not None:
        return isinstance(cell, str) and cell in ws.graph.nodes
    if ws.grid is None or not isinstance(cell, tuple):
        return False
    size = ws.grid.size
    return len(cell) == len(size) and all(0 <= c < n for c, n in zip(cell, size, strict=True))


def free_cells(ws: Workspace) -> tuple[Node, ...]:
    """Return every obstacle-free cell (graph: every node), in a stable order."""
    if ws.graph is not None:
        return tuple(dict.fromkeys(ws.graph.nodes))
    if ws.grid is None:
        return ()
    blocked = obstacles(ws)
    ranges = [range(n) for n in ws.grid.size]
    return tuple(c for c in itertools.product(*ranges) if c not in blocked)


def edges_of(ws: Workspace) -> dict[str, list[tuple[str, int]]]:
    """Return the roadmap's adjacency ``{u: [(v, cost), ...]}`` (both ways unless directed)."""
    if ws.graph is None:
        return {}
    adj: dict[str, list[tuple[str, int]]] = {n: [] for n in ws.graph.nodes}
    for u, v, c in ws.graph.edges:
        if u not in adj or v not in adj or u == v:
            continue
        adj[u].append((v, c))
        if not ws.graph.directed:
            adj[v].append((u, c))
    return adj


#: The offsets of every motion in 2-D and 3-D grids (a table: offsets() is pure).
_OFFSETS: dict[tuple[object, int], tuple[tuple[int, ...], ...]] = {
    (m, d): offsets(m, d) for m in (4, 8, 6, 26) for d in (2, 3) if not (m in (6, 26) and d == 2)}


def neighbours(ws: Workspace, cell: Node, motion: Motion,
               blocked: frozenset[tuple[int, ...]] | None = None) -> list[Node]:
    """Return the free cells one move of ``motion`` away from ``cell``."""
    if ws.graph is not None:
        return [v for v, _ in edges_of(ws).get(str(cell), [])]
    if ws.grid is None or not isinstance(cell, tuple) or motion == "graph":
        return []
    blocked = obstacles(ws) if blocked is None else blocked
    size = ws.grid.size
    out: list[Node] = []
    if len(size) == 2 and len(cell) == 2:   # the common case, without tuple building per axis
        w, h = size
        x, y = cell
        for dx, dy in _OFFSETS[(motion, 2)]:
            nx, ny = x + dx, y + dy
            if 0 <= nx < w and 0 <= ny < h and (c2 := (nx, ny)) not in blocked:
                out.append(c2)
        return out
    for off in _OFFSETS.get((motion, len(size))) or offsets(motion, len(size)):
        nxt = tuple(a + b for a, b in zip(cell, off, strict=False))
        if all(0 <= c < n for c, n in zip(nxt, size, strict=False)) and nxt not in blocked:
            out.append(nxt)
    return out


@functools.lru_cache(maxsize=16)
def grid_moves(ws: Workspace, motion: Motion) -> Mapping[Node, tuple[Node, ...]]:
    """Return ``{cell: neighbours(ws, cell, motion)}`` for every free cell of a grid.

    Computed once per workspace and motion, and kept (read-only) for the
    last few: the checker's reachability and every
    robot's transition system with that motion read the same table. Empty
    for a roadmap (use :func:`edges_of`).

    >>> from ltlreact.spec.model import from_data
    >>> ws = from_data(Workspace, {"grid": {"size": [2, 2], "obstacles": [[1, 1]]}})
    >>> grid_moves(ws, 4)[(0, 0)]
    ((0, 1), (1, 0))
    """
    if ws.grid is None:
        return {}
    blocked = obstacles(ws)
    return MappingProxyType({c: tuple(neighbours(ws, c, motion, blocked))
                             for c in free_cells(ws)})


def adjacent(ws: Workspace, cell: Node) -> list[Node]:
    """Return the free cells next to ``cell`` (4-neighbourhood in 2-D, 6 in 3-D, graph neighbours).

    Used for ``near_sensor`` propositions (the paper's ``follow``).
    """
    if ws.graph is not None:
        adj = edges_of(ws)
        if not isinstance(cell, str):
            return []
        out = [v for v, _ in adj.get(cell, [])]
        out += [u for u, vs in adj.items() if any(v == cell for v, _ in vs) and u not in out]
        return [n for n in dict.fromkeys(out) if n != cell]
    if ws.grid is None:
        return []
    return neighbours(ws, cell, 4 if len(ws.grid.size) == 2 else 6)


@functools.lru_cache(maxsize=16)
def _grid_components(ws: Workspace, motion: Motion) -> Mapping[Node, frozenset[Node]]:
    """Return each free cell's connected component under ``motion`` (grid moves are symmetric)."""
    moves = grid_moves(ws, motion)
    comp: dict[Node, frozenset[Node]] = {}
    for cell in moves:
        if cell in comp:
            continue
        seen = {cell}
        todo = deque([cell])
        while todo:
            for n in moves[todo.popleft()]:
                if n not in seen:
                    seen.add(n)
                    todo.append(n)
        part = frozenset(seen)
        for c in part:
            comp[c] = part
    return MappingProxyType(comp)


def reachable(ws: Workspace, start: Node, motion: Motion) -> frozenset[Node]:
    """Return the cells a robot with ``motion`` can reach from ``start`` (breadth-first).

    On a grid, a free start's answer is its connected component, found once
    per workspace and motion for every robot (a grid move can be undone).
    """
    if ws.grid is not None and motion != "graph":
        part = _grid_components(ws, motion).get(start)
        if part is not None:
            return part
    adj = edges_of(ws) if ws.graph is not None else None
    moves = grid_moves(ws, motion) if adj is None and motion != "graph" else {}
    seen = {start}
    todo = deque([start])
    while todo:
        c = todo.popleft()
        nxt: Iterable[Node]
        if adj is not None:
            nxt = (v for v, _ in adj.get(str(c), []))
        else:
            nxt = moves[c] if c in moves else neighbours(ws, c, motion, obstacles(ws))
        for n in nxt:
            if n not in seen:
                seen.add(n)
                todo.append(n)
    return frozenset(seen)
