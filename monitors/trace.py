"""Read a trace file (JSON Lines, docs/trace-format.md) into compact arrays.

Line 1 is the header, lines ``2 .. n+1`` the steps ``t = 0 .. n-1``, and an
optional last line declares the lasso. Every defect raises
:class:`~monitors.errors.MalformedTrace` naming the line at fault. Cells are
interned: ``robot_cells[t, r]`` and ``locations[t, s]`` are indices into
``cells`` (``-1`` for a null location). A robot outside the workspace or on an
obstacle is *not* malformed (the safety monitor reports it); a cell of the
wrong shape is.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TypeGuard

import numpy as np
from numpy.typing import NDArray

from monitors.errors import MalformedTrace
from monitors.spec import Cell, Spec

__all__ = ["Trace", "read_trace", "parse_trace", "FORMAT", "VERSION", "RESERVED_KEYS"]

FORMAT = "ltlreact-trace"
VERSION = 1
#: Keys with a meaning per record type; other keys are ignored.
RESERVED_KEYS = {
    "header": ("type", "format", "version", "spec", "spec_sha256", "robots", "sensors"),
    "step": ("type", "t", "sensors", "locations", "robots"),
    "lasso": ("type", "loop_start"),
}


@dataclass(frozen=True, eq=False)
class Trace:
    """A read trace: per-step arrays over the spec's robots and sensors."""

    path: str
    header: dict[str, Any] = field(repr=False)
    robots: tuple[str, ...]
    sensors: tuple[str, ...]
    located: tuple[str, ...]  # sensors with a location, columns of ``locations``
    n: int
    loop_start: int | None
    sensor_values: NDArray[np.bool_] = field(repr=False)  # (n, len(sensors))
    robot_cells: NDArray[np.int32] = field(repr=False)  # (n, len(robots))
    locations: NDArray[np.int32] = field(repr=False)  # (n, len(located)), -1 = null
    cells: tuple[Cell, ...] = field(repr=False)

    def line_of_step(self, t: int) -> int:
        """Return the line of the trace file holding step ``t``."""
        return t + 2

    def cell(self, t: int, robot: str) -> Cell:
        """Return the cell of ``robot`` at step ``t``."""
        return self.cells[int(self.robot_cells[t, self.robots.index(robot)])]


def read_trace(path: str | Path, spec: Spec) -> Trace:
    """Read the trace file at ``path`` against ``spec``."""
    try:
        with open(path, encoding="utf-8") as fh:
            lines = fh.read().split("\n")
    except OSError as exc:
        raise MalformedTrace(f"cannot read the trace: {exc.strerror}", file=str(path),
                             hint="check the TRACE path") from None
    except UnicodeDecodeError:
        raise MalformedTrace("the trace is not UTF-8 text", file=str(path)) from None
    return parse_trace(lines, spec, str(path))


def parse_trace(lines: Sequence[str], spec: Spec, path: str = "<trace>") -> Trace:
    """Return the trace whose lines (without newlines) are ``lines``."""
    lines = list(lines)
    while lines and not lines[-1].strip():
        lines.pop()
    if not lines:
        raise MalformedTrace("the trace is empty", file=path, line=1,
                             hint="a trace starts with a header record")

    def fail(line: int, message: str, hint: str | None = None) -> MalformedTrace:
        return MalformedTrace(message, file=path, line=line, hint=hint)

    def record(i: int) -> dict[str, Any]:
        text = lines[i]
        try:
            rec = json.loads(text)
        except json.JSONDecodeError as exc:
            last = i == len(lines) - 1
            what = "truncated or invalid JSON" if last else "invalid JSON"
            raise fail(i + 1, f"{what}: {exc.msg} at column {exc.colno}",
                       hint="each line is one JSON object; the last line may have been cut "
                            "off by an interrupted writer" if last else None) from None
        if not isinstance(rec, dict):
            raise fail(i + 1, f"expected a JSON object, got {type(rec).__name__}")
        return rec

    header = record(0)
    if header.get("type") != "header":
        raise fail(1, f"the first record must have type 'header', got {header.get('type')!r}")
    if header.get("format") != FORMAT:
        raise fail(1, f"format must be {FORMAT!r}, got {header.get('format')!r}")
    if not _is_int(header.get("version")) or header["version"] != VERSION:
        raise fail(1, f"unsupported version {json.dumps(header.get('version'))} (this monitor "
                      "reads 1, a JSON integer)")
    for key in ("spec", "spec_sha256"):
        if not isinstance(header.get(key), str):
            raise fail(1, f"header key {key!r} must be a string, got {header.get(key)!r}")
    robots = _names(header.get("robots"), "robots", set(spec.robots), fail)
    sensors = _names(header.get("sensors"), "sensors", set(spec.sensors), fail)
    located = tuple(s for s in spec.sensors if spec.sensors[s].has_location)
    robot_set, sensor_set, located_set = set(robots), set(sensors), set(located)

    body = lines[1:]
    loop_start: int | None = None
    if body:
        last = record(len(lines) - 1)
        if last.get("type") == "lasso":
            body = body[:-1]
            loop_start = last.get("loop_start")
            n_steps = len(body)
            if not _is_int(loop_start):
                raise fail(len(lines), f"loop_start must be an integer, got {loop_start!r}")
            if not 0 <= loop_start < max(n_steps, 1) or n_steps == 0:
                raise fail(len(lines), f"loop_start {loop_start} is out of range: the trace "
                                       f"has steps 0..{n_steps - 1}",
                           hint="the loop starts at an existing step")
    n = len(body)
    if n == 0:
        raise fail(len(lines) + 1, "the trace has no step record",
                   hint="write at least one step after the header")

    cell_ids: dict[Any, int] = {}
    cells: list[Cell] = []
    values = np.zeros((n, len(sensors)), dtype=np.bool_)
    rcells = np.zeros((n, len(robots)), dtype=np.int32)
    locs = np.full((n, len(located)), -1, dtype=np.int32)
    graph = spec.kind == "graph"
    dims = len(spec.size)
    sensor_idx = {s: i for i, s in enumerate(sensors)}

    def intern(raw: Any, line: int, what: str) -> int:
        key: Any
        if graph:
            if not isinstance(raw, str):
                raise fail(line, f"{what}: expected a node name (string), got {raw!r}")
            key = raw
        else:
            if not isinstance(raw, list) or len(raw) != dims or not all(
                    type(c) is int for c in raw):
                raise fail(line, f"{what}: expected a cell of {dims} integers, got "
                                 f"{json.dumps(raw)}")
            key = tuple(raw)
        idx = cell_ids.get(key)
        if idx is None:
            idx = cell_ids[key] = len(cells)
            cells.append(key)
        return idx

    for t, text in enumerate(body):
        line = t + 2
        try:
            rec = json.loads(text)
        except json.JSONDecodeError as exc:
            raise fail(line, f"invalid JSON: {exc.msg} at column {exc.colno}") from None
        if not isinstance(rec, dict):
            raise fail(line, f"expected a JSON object, got {type(rec).__name__}")
        if rec.get("type") != "step":
            kind = rec.get("type")
            if kind == "lasso":
                raise fail(line, "a lasso record must be the last line")
            raise fail(line, f"expected a step record, got type {kind!r}")
        raw_t = rec.get("t")
        if not _is_int(raw_t):
            raise fail(line, f"t must be a JSON integer (expected t = {t}), got "
                             f"{'no t' if 't' not in rec else json.dumps(raw_t)}",
                       hint="write the step number without a fraction or quotes, e.g. "
                            f'"t": {t}')
        if raw_t != t:
            raise fail(line, f"expected t = {t} (steps are numbered 0, 1, 2, ...), got "
                             f"{raw_t}")
        sv = rec.get("sensors")
        if not isinstance(sv, dict) or sv.keys() != sensor_set:
            raise fail(line, _key_problem(sv, sensor_set, "sensors"))
        for s, v in sv.items():
            if v is not True and v is not False:
                raise fail(line, f"sensor {s!r}: expected true or false, got {json.dumps(v)}")
            values[t, sensor_idx[s]] = v
        lv = rec.get("locations")
        if lv is None and not located:
            lv = {}
        if not isinstance(lv, dict) or not located_set <= lv.keys():
            raise fail(line, _key_problem(lv, located_set, "locations", exact=False))
        for j, s in enumerate(located):
            raw = lv[s]
            if raw is not None:
                idx = intern(raw, line, f"location of {s}")
                if not spec.is_cell(cells[idx]):
                    raise fail(line, f"location of {s}: {json.dumps(raw)} is outside the "
                                     "workspace")
                locs[t, j] = idx
        rv = rec.get("robots")
        if not isinstance(rv, dict) or rv.keys() != robot_set:
            raise fail(line, _key_problem(rv, robot_set, "robots"))
        for j, rname in enumerate(robots):
            rcells[t, j] = intern(rv[rname], line, f"robot {rname}")

    return Trace(path=path, header=header, robots=robots, sensors=sensors, located=located,
                 n=n, loop_start=loop_start, sensor_values=values, robot_cells=rcells,
                 locations=locs, cells=tuple(cells))


def _is_int(value: Any) -> TypeGuard[int]:
    """Return whether ``value`` is a JSON integer.

    ``json`` reads ``3.0`` as a float and ``true`` as a bool, and both compare
    equal to an int (``3.0 == 3``, ``True == 1``): neither is an integer of the
    format.

    >>> _is_int(3), _is_int(3.0), _is_int(True)
    (True, False, False)
    """
    return type(value) is int


def _names(raw: Any, key: str, expected: set[str], fail: Any) -> tuple[str, ...]:
    if not isinstance(raw, list) or not all(isinstance(x, str) for x in raw):
        raise fail(1, f"header key {key!r} must be a list of names, got {raw!r}")
    if len(set(raw)) != len(raw):
        raise fail(1, f"header {key}: duplicate names in {raw!r}")
    unknown = sorted(set(raw) - expected)
    if unknown:
        raise fail(1, f"header {key}: unknown {key[:-1]} {', '.join(unknown)} (not in the spec)",
                   hint="check that the trace was written for this spec")
    missing = sorted(expected - set(raw))
    if missing:
        raise fail(1, f"header {key}: the spec's {', '.join(missing)} missing")
    return tuple(raw)


def _key_problem(value: Any, expected: set[str], key: str, exact: bool = True) -> str:
    if value is None:
        return f"missing field {key!r}"
    if not isinstance(value, dict):
        return f"{key!r} must be an object, got {type(value).__name__}"
    missing = sorted(expected - value.keys())
    if missing:
        return f"{key}: missing {', '.join(missing)}"
    unknown = sorted(value.keys() - expected)
    return f"{key}: unknown {', '.join(unknown)}" if exact else f"{key}: malformed"
