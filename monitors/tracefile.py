"""Write trace files (docs/trace-format.md) and plan simple robot paths.

Utilities for tests, benchmarks and hand-made traces; the simulator of
ltlreact writes the same records on its own.

>>> spec = Spec.from_text('''
... workspace: {grid: {size: [3, 1]}}
... robots: {r1: {start: [0, 0]}}
... propositions: {p: {cells: [[2, 0]], robots: [r1]}}
... sensors: {b: true}
... queries: [{name: q1, when: b, then: F p}]
... ''')
>>> shortest_path(spec, "r1", (0, 0), (2, 0))
[(0, 0), (1, 0), (2, 0)]
>>> lines = trace_lines(spec, [{"b": True}] * 2, [{}] * 2, [{"r1": (0, 0)}, {"r1": (1, 0)}], 1)
>>> lines[-1]
'{"type": "lasso", "loop_start": 1}'
"""

from __future__ import annotations

import json
import math
from collections import deque
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

from monitors.errors import MonitorError
from monitors.spec import Cell, Spec

__all__ = ["trace_lines", "write_trace", "shortest_path", "cell_json", "align_lasso"]


def cell_json(cell: Cell | None) -> object:
    """Return ``cell`` as the trace writes it (a list, a node name, or None)."""
    if cell is None or isinstance(cell, str):
        return cell
    return list(cell)


def trace_lines(spec: Spec, sensors: Sequence[Mapping[str, bool]],
                locations: Sequence[Mapping[str, Cell | None]],
                robots: Sequence[Mapping[str, Cell]], loop_start: int | None, *,
                spec_path: str | None = None,
                periods: Mapping[str, int] | None = None,
                parts: Sequence[Mapping[str, Any]] | None = None) -> list[str]:
    """Return the lines of the trace with the given per-step values.

    ``loop_start`` closes the trace with a joint lasso, or, with ``periods``
    (robot -> period), with a product lasso (docs/trace-format.md); ``parts``
    (each with ``robots``, ``sensors``, ``loop_start`` and ``period``; no
    ``loop_start`` argument) with a parts lasso.

    >>> spec = Spec.from_text('''
    ... workspace: {grid: {size: [3, 1]}}
    ... robots: {r1: {start: [0, 0]}}
    ... propositions: {p: {cells: [[2, 0]], robots: [r1]}}
    ... sensors: {b: true}
    ... queries: [{name: q1, when: b, then: F p}]
    ... ''')
    >>> cells = [(0, 0), (1, 0), (2, 0), (1, 0)]
    >>> trace_lines(spec, [{"b": True}] * 4, [{}] * 4, [{"r1": c} for c in cells], 1,
    ...             periods={"r1": 2})[-1]
    '{"type": "lasso-product", "loop_start": 1, "periods": {"r1": 2}}'
    """
    if not len(sensors) == len(locations) == len(robots):
        raise MonitorError("sensors, locations and robots need one entry per step")
    located = [s for s in spec.sensors if spec.sensors[s].has_location]
    out = [json.dumps({"type": "header", "format": "ltlreact-trace", "version": 1,
                       "spec": spec_path or spec.path, "spec_sha256": spec.sha256,
                       "robots": list(spec.robots), "sensors": list(spec.sensors)})]
    for t, (sv, lv, rv) in enumerate(zip(sensors, locations, robots, strict=True)):
        out.append(json.dumps({
            "type": "step", "t": t, "sensors": {s: bool(sv[s]) for s in spec.sensors},
            "locations": {s: cell_json(lv.get(s)) for s in located},
            "robots": {r: cell_json(rv[r]) for r in spec.robots}}))
    if parts is not None:
        if loop_start is not None or periods is not None:
            raise MonitorError("parts take neither a loop_start nor periods")
        out.append(json.dumps({"type": "lasso-parts", "parts": [
            {"robots": list(p["robots"]), "sensors": list(p["sensors"]),
             "loop_start": p["loop_start"], "period": p["period"]} for p in parts]}))
    elif loop_start is not None and periods is not None:
        out.append(json.dumps({"type": "lasso-product", "loop_start": loop_start,
                               "periods": {r: periods[r] for r in spec.robots}}))
    elif loop_start is not None:
        out.append(json.dumps({"type": "lasso", "loop_start": loop_start}))
    elif periods is not None:
        raise MonitorError("periods need a loop_start")
    return out


def write_trace(path: str | Path, lines: Iterable[str]) -> None:
    """Write trace ``lines`` to ``path``, one record per line."""
    with open(path, "w", encoding="utf-8") as fh:
        for line in lines:
            fh.write(line + "\n")


def shortest_path(spec: Spec, robot: str, a: Cell, b: Cell,
                  blocked: Iterable[Cell] = ()) -> list[Cell]:
    """Return a shortest list of cells from ``a`` to ``b`` by ``robot``'s moves."""
    motion = spec.robots[robot].motion
    avoid = set(blocked) - {a, b}
    prev: dict[Cell, Cell | None] = {a: None}
    queue = deque([a])
    while queue:
        u = queue.popleft()
        if u == b:
            path = [u]
            while (p := prev[path[-1]]) is not None:
                path.append(p)
            return path[::-1]
        for v in sorted(spec.neighbours(u, motion), key=str):
            if v not in prev and v not in avoid:
                prev[v] = u
                queue.append(v)
    raise MonitorError(f"robot {robot} cannot reach {b!r} from {a!r}")


def align_lasso(prefixes: Mapping[str, Sequence[Cell]],
                loops: Mapping[str, Sequence[Cell]]) -> tuple[list[dict[str, Cell]], int]:
    """Return per-step robot cells and the loop start of robots on prefix/loop paths.

    Each robot waits at the start of its prefix until every prefix ends at the
    same step ``k``; the joint loop has the least common multiple of the loop
    lengths. ``prefix[-1] -> loop[0]`` and ``loop[-1] -> loop[0]`` must be moves.

    >>> steps, k = align_lasso({"r": [(0, 0)]}, {"r": [(1, 0), (2, 0)]})
    >>> [s["r"] for s in steps], k
    ([(0, 0), (1, 0), (2, 0)], 1)
    """
    k = max(len(p) for p in prefixes.values())
    period = math.lcm(*(len(p) for p in loops.values()))
    out = []
    for t in range(k + period):
        row = {}
        for r, loop in loops.items():
            pre = list(prefixes.get(r, ()))
            wait = k - len(pre)
            if t < wait:
                row[r] = pre[0] if pre else loop[0]
            elif t < k:
                row[r] = pre[t - wait]
            else:
                row[r] = loop[(t - k) % len(loop)]
        out.append(row)
    return out, k
