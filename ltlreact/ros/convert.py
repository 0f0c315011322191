"""A bag and a map file -> the monitor's trace (docs/trace-format.md, docs/ros.md).

:func:`bag_to_trace` samples the bag (:mod:`ltlreact.ros.bag`), turns
poses into cells with the map's transform, and returns the trace records:
the header, one step per time step and, when the recording ends with the
system back in an earlier state, the lasso record closing to that state
(the map's ``lasso:`` says which earlier state when there are several).
:func:`import_bag` does that and writes the trace atomically.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from ltlreact.errors import Location
from ltlreact.fileio import check_output_file, write_atomic
from ltlreact.ros.bag import BagError, read_bag, sample
from ltlreact.ros.mapfile import RosMap, load_map
from ltlreact.spec.model import Spec

__all__ = ["bag_to_trace", "import_bag", "trace_text", "TRACE_FORMAT"]

TRACE_FORMAT = "ltlreact-trace"


def _in_grid(size: tuple[int, ...], cell: tuple[int, ...]) -> bool:
    return all(0 <= c < s for c, s in zip(cell, size, strict=True))


def bag_to_trace(bag: str | Path, spec: Spec, rosmap: RosMap) -> list[dict[str, Any]]:
    """Return the trace records of ``bag`` for ``spec``; raise :class:`BagError`."""
    series = read_bag(bag, rosmap)
    smp = sample(series, rosmap, bag)
    grid = spec.workspace.grid
    if grid is None:  # pragma: no cover - the map's check refuses graph workspaces
        raise BagError("the spec's workspace is a graph", hint="use a grid workspace")
    size = tuple(grid.size)
    dims = len(size)
    where = Location(file=str(bag))

    def cell_of(key: tuple[str, str], t: int) -> list[int] | None:
        pos = smp.values[key][t]
        if pos is None:
            return None
        c = rosmap.transform.cell(pos)[:dims]
        if not _in_grid(size, c):
            ns = smp.times[key][t] or 0
            topic = series[key].topic
            raise BagError(f"topic {topic}: the {key[0]} {key[1]!r} is at world "
                           f"({', '.join(f'{v:.3f}' for v in pos[:dims])}) at {ns / 1e9:.3f} s "
                           f"(step {t}), cell {list(c)}, outside the {'x'.join(map(str, size))} "
                           "workspace",
                           hint="check the map's transform (origin: the world point of cell "
                                "[0, 0]'s centre, resolution, rotation), or cut the bag to the "
                                "time the robots were inside the workspace", location=where)
        return list(c)

    steps: list[dict[str, Any]] = []
    for t in range(smp.n):
        robots: dict[str, Any] = {}
        for r in spec.robots:
            c = cell_of(("robot", r), t)
            if c is None:
                first = series[("robot", r)].times
                raise BagError(
                    f"topic {series[('robot', r)].topic}: no pose of robot {r!r} by step {t} "
                    f"({(smp.start + t * smp.step) / 1e9:.3f} s)"
                    + (f"; its first pose is at {first[0] / 1e9:.3f} s" if first
                       else "; the topic has no message"),
                    hint="set the map's `start:` to a time when every robot has a pose, or "
                         "record the pose topics from the start", location=where)
            robots[r] = c
        sensors: dict[str, bool] = {}
        for s, sensor in spec.sensors.items():
            v = smp.values[("sensor", s)][t]
            sensors[s] = bool(sensor.initial) if v is None else bool(v)
        locations = {s: cell_of(("location", s), t) for s in rosmap.locations}
        steps.append({"type": "step", "t": t, "sensors": sensors, "locations": locations,
                      "robots": robots})
    header: dict[str, Any] = {
        "type": "header", "format": TRACE_FORMAT, "version": 1,
        "spec": str(spec.source) if spec.source else (spec.name or "spec"),
        "spec_sha256": spec.sha256, "robots": list(spec.robots), "sensors": list(spec.sensors),
        "source": "ros-bag", "bag": str(bag), "map": rosmap.source,
        "time_step": rosmap.time_step, "start_s": smp.start / 1e9,
        "warnings": [f"topic {s.topic} (the location of {k[1]!r}) is not in the bag: "
                     f"{k[1]!r} has no location at any step"
                     for k, s in series.items() if s.absent]}
    records: list[dict[str, Any]] = [header, *steps]
    loop = _loop_start(steps, rosmap.lasso)
    if loop is not None:
        records.pop()                   # the last step is the earlier state again
        records.append({"type": "lasso", "loop_start": loop})
    return records


def _state(step: dict[str, Any]) -> tuple[str, str, str]:
    return (json.dumps(step["sensors"], sort_keys=True),
            json.dumps(step["locations"], sort_keys=True),
            json.dumps(step["robots"], sort_keys=True))


def _loop_start(steps: list[dict[str, Any]], how: str) -> int | None:
    """Return the step the last step repeats (``earliest`` or ``latest``), or None."""
    if how == "none" or len(steps) < 2:
        return None
    last = _state(steps[-1])
    same = [j for j in range(len(steps) - 1) if _state(steps[j]) == last]
    if not same:
        return None
    return same[0] if how == "earliest" else same[-1]


def trace_text(records: list[dict[str, Any]]) -> str:
    """Return ``records`` as JSON Lines."""
    return "".join(json.dumps(r) + "\n" for r in records)


def import_bag(bag: str | Path, spec: Spec, map_path: str | Path, out: str | Path
               ) -> list[dict[str, Any]]:
    """Write the trace of ``bag`` to ``out`` (atomically); return its records."""
    check_output_file(out)
    rosmap = load_map(map_path, spec)
    records = bag_to_trace(bag, spec, rosmap)
    write_atomic(out, trace_text(records))
    return records
