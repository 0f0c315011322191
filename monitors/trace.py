"""Read a trace file (JSON Lines, docs/trace-format.md) into compact arrays.

Line 1 is the header, lines ``2 .. n+1`` the steps ``t = 0 .. n-1``, and an
optional last line declares the lasso: a joint lasso (``lasso``: steps
``loop_start .. n-1`` repeat) or a product lasso (``lasso-product``: from
``loop_start`` on the sensors and locations stay those of ``loop_start`` and
each robot ``r`` repeats its own cycle of ``periods[r]`` steps; see
:attr:`Trace.periods` and :meth:`Trace.source_step`), or the lassos of
independent parts (``lasso-parts``: from its ``loop_start`` ``j_p`` on, part
``p``'s robots, sensors and locations repeat with its ``period`` ``Q_p``; see
:attr:`Trace.parts` and :meth:`Trace.cycle`). Every defect raises
:class:`~monitors.errors.MalformedTrace` naming the line at fault. Cells are
interned: ``robot_cells[t, r]`` and ``locations[t, s]`` are indices into
``cells`` (``-1`` for a null location). A robot outside the workspace or on an
obstacle is *not* malformed (the safety monitor reports it); a cell of the
wrong shape is.
"""

from __future__ import annotations

import json
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Any, TypeGuard

import numpy as np
from numpy.typing import NDArray

from monitors.errors import MalformedTrace
from monitors.spec import Cell, Spec

__all__ = ["Trace", "Part", "read_trace", "parse_trace", "json_record", "FORMAT", "VERSION",
           "RESERVED_KEYS", "LASSO_TYPES", "MAX_DEPTH"]

FORMAT = "ltlreact-trace"
VERSION = 1
#: How deep the JSON of one line may nest (docs/trace-format.md, "Limits").
MAX_DEPTH = 200
#: Keys with a meaning per record type; other keys are ignored.
RESERVED_KEYS = {
    "header": ("type", "format", "version", "spec", "spec_sha256", "robots", "sensors"),
    "step": ("type", "t", "sensors", "locations", "robots"),
    "lasso": ("type", "loop_start"),
    "lasso-product": ("type", "loop_start", "periods"),
    "lasso-parts": ("type", "parts"),
}
#: The keys of one part of a ``lasso-parts`` record (others, e.g. ``groups``, are ignored).
PART_KEYS = ("robots", "sensors", "loop_start", "period")
#: The record types that close a trace (the last line only).
LASSO_TYPES = ("lasso", "lasso-product", "lasso-parts")


@dataclass(frozen=True)
class Part:
    """One part of a ``lasso-parts`` record: its robots and sensors repeat on their own.

    At every step ``t >= loop_start`` of the infinite word the part's robots'
    cells and its sensors' values and locations are those of the recorded
    step ``loop_start + (t - loop_start) mod period``.
    """

    robots: tuple[str, ...]
    sensors: tuple[str, ...]
    loop_start: int
    period: int


@dataclass(frozen=True, eq=False)
class Trace:
    """A read trace: per-step arrays over the spec's robots and sensors.

    ``loop_start`` is None for a finite trace. With ``periods`` None it is a
    joint lasso: step ``n - 1`` is followed by step ``loop_start``. With
    ``periods`` (robot -> period, from a ``lasso-product`` record) it is a
    product lasso: at every step ``t >= loop_start`` of the infinite word
    the sensors and locations are those of step ``loop_start`` and robot
    ``r`` is at its recorded cell of step
    ``loop_start + (t - loop_start) mod periods[r]`` (validated when read:
    the recorded steps agree with it, and ``n - loop_start >= max(periods)``).
    With ``parts`` (from a ``lasso-parts`` record) every robot and sensor
    belongs to one :class:`Part` and repeats on that part's loop
    (:meth:`cycle`); ``loop_start`` is then the largest part's loop start,
    from which the whole word is periodic (with the lcm of the periods).
    """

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
    periods: Mapping[str, int] | None = None  # a product lasso: robot -> period
    parts: tuple[Part, ...] | None = None  # a parts lasso: each part's own loop

    @property
    def lasso_kind(self) -> str | None:
        """Return ``"joint"``, ``"product"``, ``"parts"``, or None for a finite trace."""
        if self.loop_start is None:
            return None
        if self.parts is not None:
            return "parts"
        return "joint" if self.periods is None else "product"

    def cycle(self, robot: str | None = None, sensor: str | None = None
              ) -> tuple[int, int] | None:
        """Return ``(start, period)``: from ``start`` on the value repeats every ``period``.

        Of ``robot``'s cell, or of ``sensor``'s value and location (both None:
        every sensor, which needs a joint or a product lasso). None on a
        finite trace. Joint lasso: ``(loop_start, n - loop_start)`` for all;
        product lasso: ``(loop_start, periods[robot])``, ``(loop_start, 1)``
        for the sensors; parts lasso: the loop of the component's part.
        """
        k = self.loop_start
        if k is None:
            return None
        if self.parts is not None:
            for p in self.parts:
                if robot in p.robots or (robot is None and sensor in p.sensors):
                    return p.loop_start, p.period
            raise KeyError(f"{robot or sensor!r} belongs to no part of the trace")
        if self.periods is None:
            return k, self.n - k
        return (k, 1) if robot is None else (k, self.periods[robot])

    def source_step(self, t: int, robot: str | None = None, sensor: str | None = None) -> int:
        """Return the recorded step whose value the infinite word has at step ``t``.

        ``robot`` None: the sensors and locations (on a product lasso they
        are those of ``loop_start`` from there on; on a parts lasso name the
        ``sensor``); else that robot's cell. A finite trace has only its
        recorded steps.
        """
        if t < 0 or (self.loop_start is None and t >= self.n):
            raise IndexError(f"step {t} is not a step of the trace")
        cyc = self.cycle(robot, sensor)
        if cyc is None or t < cyc[0]:
            return t
        return cyc[0] + (t - cyc[0]) % cyc[1]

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
    except UnicodeDecodeError as exc:
        raise _not_utf8(path, exc) from None
    return parse_trace(lines, spec, str(path))


def _not_utf8(path: str | Path, exc: UnicodeDecodeError) -> MalformedTrace:
    """Return the error for a trace that is not UTF-8, at the line of its first bad byte."""
    line = column = None
    try:
        with open(path, "rb") as fh:
            data = fh.read()
        data.decode("utf-8")
    except UnicodeDecodeError as again:  # the text reader's offsets are not the file's
        head = data[:again.start]
        line = head.count(b"\n") + 1
        column = len(head[head.rfind(b"\n") + 1:].decode("utf-8", "replace")) + 1
        what = f"byte 0x{data[again.start]:02x} at column {column}"
    except OSError:
        what = exc.reason
    else:  # pragma: no cover - the file changed between the two reads
        what = exc.reason
    return MalformedTrace(f"the trace is not UTF-8 text ({what})", file=str(path), line=line,
                          hint="a trace is UTF-8 JSON Lines; regenerate it")


def parse_trace(lines: Sequence[str], spec: Spec, path: str = "<trace>") -> Trace:
    """Return the trace whose lines (without newlines) are ``lines``."""
    lines = list(lines)
    while lines and not lines[-1].strip():
        lines.pop()
    if not lines:
        raise MalformedTrace("the trace is empty", file=path, line=1,
                             hint="a trace starts with a header record")
    src = _Lines(lines, path)
    header, robots, sensors = _header(src, spec)
    body, loop_start, periods, parts = _lasso(src, robots, sensors)
    if not body:
        raise src.fail(len(lines) + 1, "the trace has no step record",
                       hint="write at least one step after the header")
    steps = _Steps(src, spec, robots, sensors, len(body))
    for t, text in enumerate(body):
        steps.read(t, text)
    if periods is not None and loop_start is not None:
        _check_product(loop_start, periods, robots, steps.values, steps.locs, steps.rcells,
                       steps.cells, src.fail)
    if parts is not None:
        _check_parts(parts, robots, sensors, steps, src.fail)
        loop_start = max(p.loop_start for p in parts)
    return Trace(path=path, header=header, robots=robots, sensors=sensors,
                 located=steps.located, n=len(body), loop_start=loop_start,
                 sensor_values=steps.values, robot_cells=steps.rcells, locations=steps.locs,
                 cells=tuple(steps.cells),
                 periods=MappingProxyType(periods) if periods is not None else None,
                 parts=parts)


class _Lines:
    """The lines of a trace file, read as JSON records with located errors."""

    def __init__(self, lines: list[str], path: str) -> None:
        self.lines, self.path = lines, path

    def fail(self, line: int, message: str, hint: str | None = None) -> MalformedTrace:
        return MalformedTrace(message, file=self.path, line=line, hint=hint)

    def record(self, i: int) -> dict[str, Any]:
        """Return line ``i`` (0-based) as a JSON object; the last one may be cut off."""
        last = i == len(self.lines) - 1
        rec = json_record(self.lines[i], self.path, i + 1, last)
        if not isinstance(rec, dict):
            raise self.fail(i + 1, f"expected a JSON object, got {type(rec).__name__}")
        return rec


def _header(src: _Lines, spec: Spec) -> tuple[dict[str, Any], tuple[str, ...], tuple[str, ...]]:
    """Return the header record, its robots and its sensors, checked against ``spec``."""
    fail = src.fail
    header = src.record(0)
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
    return header, robots, sensors


def _lasso(src: _Lines, robots: tuple[str, ...], sensors: tuple[str, ...]
           ) -> tuple[list[str], int | None, dict[str, int] | None, tuple[Part, ...] | None]:
    """Return the step lines, the loop start, the product periods and the parts (last line)."""
    lines, fail = src.lines, src.fail
    body = lines[1:]
    if not body:
        return body, None, None, None
    last = src.record(len(lines) - 1)
    if last.get("type") not in LASSO_TYPES:
        return body, None, None, None
    body = body[:-1]
    n_steps = len(body)
    if last["type"] == "lasso-parts":
        if n_steps == 0:
            raise fail(len(lines), "a lasso-parts record needs steps before it")
        parts = _parts(last.get("parts"), robots, sensors, n_steps, len(lines), fail)
        return body, max(p.loop_start for p in parts), None, parts
    loop_start = last.get("loop_start")
    if not _is_int(loop_start):
        raise fail(len(lines), f"loop_start must be an integer, got {loop_start!r}")
    if not 0 <= loop_start < max(n_steps, 1) or n_steps == 0:
        raise fail(len(lines), f"loop_start {loop_start} is out of range: the trace "
                               f"has steps 0..{n_steps - 1}",
                   hint="the loop starts at an existing step")
    if last["type"] != "lasso-product":
        return body, loop_start, None, None
    periods = _periods(last.get("periods"), robots, len(lines), fail)
    need = max(periods.values(), default=1)
    if n_steps - loop_start < need:
        longest = max(periods, key=periods.__getitem__)
        raise fail(len(lines), f"a product lasso needs at least max(periods) = "
                               f"{need} steps from loop_start {loop_start} (the "
                               f"period of {longest}), but the trace has "
                               f"{n_steps - loop_start} (steps {loop_start}.."
                               f"{n_steps - 1})",
                   hint="record every robot's whole cycle once: at least "
                        "loop_start + max(periods) steps")
    return body, loop_start, periods, None


class _Steps:
    """The step records of a trace, read one by one into arrays of interned cells."""

    def __init__(self, src: _Lines, spec: Spec, robots: tuple[str, ...],
                 sensors: tuple[str, ...], n: int) -> None:
        self.fail, self.spec, self.path = src.fail, spec, src.path
        self.robots, self.sensors = robots, sensors
        self.located = tuple(s for s in spec.sensors if spec.sensors[s].has_location)
        self.robot_set, self.sensor_set = set(robots), set(sensors)
        self.located_set = set(self.located)
        self.cell_ids: dict[Any, int] = {}
        self.cells: list[Cell] = []
        self.values = np.zeros((n, len(sensors)), dtype=np.bool_)
        self.rcells = np.zeros((n, len(robots)), dtype=np.int32)
        self.locs = np.full((n, len(self.located)), -1, dtype=np.int32)
        self.sensor_idx = {s: i for i, s in enumerate(sensors)}

    def intern(self, raw: Any, line: int, what: str) -> int:
        """Return the index of the cell ``raw`` (a node name or a list of integers)."""
        key: Any
        if self.spec.kind == "graph":
            if not isinstance(raw, str):
                raise self.fail(line, f"{what}: expected a node name (string), got {raw!r}")
            key = raw
        else:
            dims = len(self.spec.size)
            if not isinstance(raw, list) or len(raw) != dims or not all(
                    type(c) is int for c in raw):
                raise self.fail(line, f"{what}: expected a cell of {dims} integers, got "
                                      f"{json.dumps(raw)}")
            key = tuple(raw)
        idx = self.cell_ids.get(key)
        if idx is None:
            idx = self.cell_ids[key] = len(self.cells)
            self.cells.append(key)
        return idx

    def read(self, t: int, text: str) -> None:
        """Read the step record ``t`` (line ``t + 2``)."""
        line = t + 2
        rec = self._record(t, text)
        sv = rec.get("sensors")
        if not isinstance(sv, dict) or sv.keys() != self.sensor_set:
            raise self.fail(line, _key_problem(sv, self.sensor_set, "sensors"))
        for s, v in sv.items():
            if v is not True and v is not False:
                raise self.fail(line, f"sensor {s!r}: expected true or false, got "
                                      f"{json.dumps(v)}")
            self.values[t, self.sensor_idx[s]] = v
        self._locations(t, rec.get("locations"))
        rv = rec.get("robots")
        if not isinstance(rv, dict) or rv.keys() != self.robot_set:
            raise self.fail(line, _key_problem(rv, self.robot_set, "robots"))
        for j, rname in enumerate(self.robots):
            self.rcells[t, j] = self.intern(rv[rname], line, f"robot {rname}")

    def _record(self, t: int, text: str) -> dict[str, Any]:
        """Return line ``t + 2`` as a step record numbered ``t``, or raise."""
        line = t + 2
        rec = json_record(text, self.path, line)
        if not isinstance(rec, dict):
            raise self.fail(line, f"expected a JSON object, got {type(rec).__name__}")
        if rec.get("type") != "step":
            kind = rec.get("type")
            if kind in LASSO_TYPES:
                raise self.fail(line, f"a {kind} record must be the last line")
            raise self.fail(line, f"expected a step record, got type {kind!r}")
        raw_t = rec.get("t")
        if not _is_int(raw_t):
            raise self.fail(line, f"t must be a JSON integer (expected t = {t}), got "
                                  f"{'no t' if 't' not in rec else json.dumps(raw_t)}",
                            hint="write the step number without a fraction or quotes, e.g. "
                                 f'"t": {t}')
        if raw_t != t:
            raise self.fail(line, f"expected t = {t} (steps are numbered 0, 1, 2, ...), got "
                                  f"{raw_t}")
        return rec

    def _locations(self, t: int, lv: Any) -> None:
        """Read the located sensors' cells of step ``t``."""
        line = t + 2
        if lv is None and not self.located:
            lv = {}
        if not isinstance(lv, dict) or not self.located_set <= lv.keys():
            raise self.fail(line, _key_problem(lv, self.located_set, "locations", exact=False))
        for j, s in enumerate(self.located):
            raw = lv[s]
            if raw is not None:
                idx = self.intern(raw, line, f"location of {s}")
                if not self.spec.is_cell(self.cells[idx]):
                    raise self.fail(line, f"location of {s}: {json.dumps(raw)} is outside the "
                                          "workspace")
                self.locs[t, j] = idx


def json_record(text: str, path: str, line: int, last: bool = False) -> Any:
    """Return the JSON value of one trace line, within the reader's bounds.

    Nesting over :data:`MAX_DEPTH` (checked without recursion before the
    decoder, whose recursion it would exhaust), a number of over 4,300 digits
    (Python's bound on converting decimal text), ``NaN`` and ``Infinity``
    (not JSON) and invalid JSON are :class:`MalformedTrace` errors at the line
    and column.

    >>> json_record('{"t": [1, 2]}', "x.jsonl", 2)
    {'t': [1, 2]}
    >>> json_record("[" * 300, "x.jsonl", 2)
    Traceback (most recent call last):
    ...
    monitors.errors.MalformedTrace: x.jsonl:2: JSON nested deeper than 200 levels (at column 201)
      hint: see docs/trace-format.md for the record layout
    """
    if text.count("[") + text.count("{") > MAX_DEPTH:
        column = _too_deep(text)
        if column is not None:
            raise MalformedTrace(f"JSON nested deeper than {MAX_DEPTH} levels (at column "
                                 f"{column})", file=path, line=line)
    try:
        return json.loads(text, parse_constant=_not_json)
    except json.JSONDecodeError as exc:
        what = "truncated or invalid JSON" if last else "invalid JSON"
        raise MalformedTrace(f"{what}: {exc.msg} at column {exc.colno}", file=path, line=line,
                             hint="each line is one JSON object; the last line may have been "
                                  "cut off by an interrupted writer" if last else None) from None
    except _NotJson as exc:
        raise MalformedTrace(f"{exc.args[0]} is not a JSON number", file=path, line=line,
                             hint="write numbers as JSON does (no NaN or Infinity)") from None
    except ValueError:  # the decimal-digit bound of int(): "Exceeds the limit ..."
        raise MalformedTrace("a number with too many digits (over 4300)", file=path,
                             line=line, hint="no number of a trace needs that many digits"
                             ) from None
    except RecursionError:  # pragma: no cover - the depth check comes first
        raise MalformedTrace("JSON nested too deep", file=path, line=line) from None


class _NotJson(ValueError):
    pass


def _not_json(name: str) -> Any:
    raise _NotJson(name)


_STRINGS = re.compile(r'"(?:[^"\\]|\\.)*"')
_BRACKETS = re.compile(r"[\[\]{}]")


def _too_deep(text: str) -> int | None:
    """Return the 1-based column where ``text`` nests over :data:`MAX_DEPTH`, or None."""
    depth = 0
    # strings become "" of their own length, so columns stay those of the text
    bare = _STRINGS.sub(lambda m: '"' + " " * (len(m.group(0)) - 2) + '"', text)
    for m in _BRACKETS.finditer(bare):
        depth += 1 if m.group(0) in "[{" else -1
        if depth > MAX_DEPTH:
            return m.start() + 1
    return None


def _periods(raw: Any, robots: tuple[str, ...], line: int, fail: Any) -> dict[str, int]:
    """Return the ``periods`` of a ``lasso-product`` record, checked against the header."""
    if not isinstance(raw, dict):
        raise fail(line, f"periods must be an object mapping every robot to its period, got "
                         f"{'no periods' if raw is None else json.dumps(raw)}",
                   hint='e.g. "periods": {"r1": 4, "r2": 6}')
    unknown = sorted(set(raw) - set(robots))
    if unknown:
        raise fail(line, f"periods: unknown robot {', '.join(unknown)} (the header has "
                         f"{', '.join(robots)})")
    missing = [r for r in robots if r not in raw]
    if missing:
        raise fail(line, f"periods: missing {', '.join(missing)}",
                   hint="a product lasso gives a period for every robot of the header")
    out: dict[str, int] = {}
    for r in robots:
        p = raw[r]
        if not _is_int(p) or p < 1:
            raise fail(line, f"periods: the period of {r} must be an integer >= 1, got "
                             f"{json.dumps(p)}")
        out[r] = p
    return out


def _parts(raw: Any, robots: tuple[str, ...], sensors: tuple[str, ...], n_steps: int,
           line: int, fail: Any) -> tuple[Part, ...]:
    """Return the ``parts`` of a ``lasso-parts`` record, checked against the header.

    Every robot and every sensor of the header belongs to exactly one part;
    each part's ``loop_start`` ``j`` and ``period`` ``Q`` are JSON integers
    with ``0 <= j``, ``Q >= 1`` and ``j + Q <= n`` (its loop is recorded once).
    """
    example = '[{"robots": ["r1"], "sensors": ["b"], "loop_start": 3, "period": 4}, ...]'
    if not isinstance(raw, list) or not raw:
        raise fail(line, f"parts must be a non-empty list of parts, got "
                         f"{'no parts' if raw is None else json.dumps(raw)[:80]}",
                   hint=f'e.g. "parts": {example}')
    out: list[Part] = []
    owner: dict[tuple[str, str], int] = {}
    for i, part in enumerate(raw):
        what = f"parts[{i}]"
        if not isinstance(part, dict):
            raise fail(line, f"{what} must be an object with keys {', '.join(PART_KEYS)}, got "
                             f"{json.dumps(part)[:80]}")
        missing = [k for k in PART_KEYS if k not in part]
        if missing:
            raise fail(line, f"{what}: missing {', '.join(missing)}",
                       hint=f"a part is an object like {example[1:-6]}")
        names: dict[str, tuple[str, ...]] = {}
        for key, known in (("robots", robots), ("sensors", sensors)):
            got = part[key]
            if not isinstance(got, list) or not all(isinstance(x, str) for x in got):
                raise fail(line, f"{what}: {key} must be a list of names, got "
                                 f"{json.dumps(got)[:80]}")
            unknown = sorted(set(got) - set(known))
            if unknown:
                raise fail(line, f"{what}: unknown {key[:-1]} {', '.join(map(_esc, unknown))} "
                                 f"(the header has {', '.join(known) or 'none'})")
            for x in got:
                j = owner.setdefault((key, x), i)
                if j != i or got.count(x) > 1:
                    raise fail(line, f"{what}: {key[:-1]} {x} is already in parts[{j}] (the "
                                     "parts overlap)",
                               hint="every robot and sensor belongs to exactly one part")
            names[key] = tuple(got)
        j, q = part["loop_start"], part["period"]
        if not _is_int(j) or j < 0:
            raise fail(line, f"{what}: loop_start must be an integer >= 0, got {json.dumps(j)}")
        if not _is_int(q) or q < 1:
            raise fail(line, f"{what}: period must be an integer >= 1, got {json.dumps(q)}")
        if j + q > n_steps:
            raise fail(line, f"{what}: its loop (steps {j}..{j + q - 1}, loop_start {j}, period "
                             f"{q}) runs past the trace's end (steps 0..{n_steps - 1})",
                       hint="record every part's loop once: at least loop_start + period "
                            "steps")
        out.append(Part(names["robots"], names["sensors"], j, q))
    for key, known in (("robots", robots), ("sensors", sensors)):
        alone = [x for x in known if (key, x) not in owner]
        if alone:
            raise fail(line, f"parts: {key[:-1]} {', '.join(alone)} in no part",
                       hint="every robot and sensor of the header belongs to one part")
    return tuple(out)


def _esc(name: str) -> str:
    return json.dumps(name)[1:-1]


def _check_parts(parts: tuple[Part, ...], robots: tuple[str, ...], sensors: tuple[str, ...],
                 steps: _Steps, fail: Any) -> None:
    """Check that each part's recorded steps from ``loop_start + period`` on repeat its loop."""
    for i, p in enumerate(parts):
        j, q = p.loop_start, p.period
        cols: list[tuple[str, str, NDArray[Any]]] = [
            ("robot", r, steps.rcells[:, robots.index(r)]) for r in p.robots]
        cols += [("sensor", s, steps.values[:, sensors.index(s)]) for s in p.sensors]
        cols += [("location of", s, steps.locs[:, steps.located.index(s)])
                 for s in p.sensors if s in steps.located]
        for what, name, col in cols:
            tail = col[j:]
            if q >= len(tail):
                continue
            bad = np.nonzero(tail[q:] != tail[:-q])[0]
            if len(bad):
                t = j + q + int(bad[0])
                raise fail(t + 2, f"step {t}: the {what} {name} differs from step {t - q}, "
                                  f"but parts[{i}] repeats every {q} steps from step {j}",
                           hint=f"the part's robots, sensors and locations from step {j} on "
                                f"must repeat every {q} steps")


def _check_product(k: int, periods: Mapping[str, int], robots: tuple[str, ...],
                   values: NDArray[np.bool_], locs: NDArray[np.int32],
                   rcells: NDArray[np.int32], cells: list[Cell], fail: Any) -> None:
    """Check that the recorded steps ``k .. n-1`` agree with the product lasso."""
    for what, arr in (("sensors", values), ("locations", locs)):
        if not arr.shape[1]:
            continue
        diff = np.nonzero((arr[k:] != arr[k]).any(axis=1))[0]
        if len(diff):
            t = k + int(diff[0])
            raise fail(t + 2, f"step {t}: the {what} differ from those of step {k}, but a "
                              f"product lasso from step {k} keeps the {what} constant",
                       hint="a product lasso starts after the last change of the "
                            "environment; write a joint lasso or a finite trace otherwise")
    for i, r in enumerate(robots):
        p = periods[r]
        col = rcells[k:, i]
        if p >= len(col):
            continue
        bad = np.nonzero(col[p:] != col[:-p])[0]
        if len(bad):
            t = k + p + int(bad[0])
            raise fail(t + 2, f"step {t}: {r} is at {json.dumps(_show(cells[int(col[t - k])]))}"
                              f", but its period {p} puts it where it was at step {t - p}, "
                              f"{json.dumps(_show(cells[int(col[t - k - p])]))}",
                       hint=f"the cells of {r} from step {k} on must repeat every {p} steps")


def _show(cell: Cell) -> Any:
    return cell if isinstance(cell, str) else list(cell)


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
