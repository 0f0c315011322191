"""The monitor's own, minimal reading of a spec file (docs/spec-format.md).

Independent of ``ltlreact.spec``: the YAML is read with ``yaml.safe_load`` and
only what monitoring needs is taken: the workspace (grid or graph), the robots
(start, motion, layer), the propositions (cells or ``near_sensor``, robots),
the sensors (initial value, location), the queries (``when``/``then``, a whole
``formula``, or one ``phi``) and the ``environment`` model. Anything else is
ignored. Assumptions where the format is silent: a grid robot without
``motion`` moves in the 4-neighbourhood (2-D) or the 6-neighbourhood (3-D).

>>> spec = Spec.from_text('''
... workspace: {grid: {size: [3, 1]}}
... robots: {r1: {start: [0, 0]}}
... propositions: {p: {cells: [[2, 0]], robots: [r1]}}
... sensors: {b: true}
... queries: [{name: q1, when: b, then: F p}]
... ''')
>>> spec.queries[0].name, str(spec.queries[0].phi), sorted(spec.neighbours((1, 0), 4))
('q1', 'F p', [(0, 0), (2, 0)])
"""

from __future__ import annotations

import hashlib
import itertools
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType
from typing import Any, TypeGuard, Union

import yaml

from monitors.errors import FormulaError, MalformedSpec
from monitors.ltl import MAX_CHARS, Formula, conj, eval_boolean, neg, parse

__all__ = ["Cell", "Spec", "Robot", "Proposition", "Sensor", "Query", "ResponseStep",
           "EnvRule", "load_spec", "split_fragment"]

Cell = Union[tuple[int, ...], str]  # noqa: UP007 - a runtime alias on Python 3.10

_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")
_MOTIONS = {2: (4, 8), 3: (6, 26)}
MAX_BYTES = 1 << 20
#: How deep YAML collections may nest, aliases expanded (docs/spec-format.md, "Limits").
MAX_DEPTH = 200
#: How many YAML nodes a spec may have once aliases are expanded.
MAX_NODES = 200_000
#: How many characters an integer may be written with.
MAX_INT_CHARS = 100
#: How many queries the whole-specification form ``phi`` may have (its text: this many
#: times a formula's ``MAX_CHARS``).
MAX_QUERIES = 512
#: Truth-table rows times formula nodes the fragment match may spend on one spec.
_TRUTH_TABLE_BUDGET = 1 << 22


@dataclass(frozen=True)
class Robot:
    """A robot: start cell, motion (neighbourhood size or ``graph``), layer."""

    name: str
    start: Cell
    motion: int | str
    layer: str


@dataclass(frozen=True)
class Proposition:
    """A proposition: its fixed cells, or the sensor it follows, and its robots."""

    name: str
    cells: frozenset[Cell]
    near_sensor: str | None
    robots: frozenset[str]


@dataclass(frozen=True)
class Sensor:
    """A sensor: initial value, and initial location when it reports one."""

    name: str
    initial: bool
    has_location: bool
    location: Cell | None


@dataclass(frozen=True)
class Query:
    """A query ``G(psi -> F(phi W !psi))``."""

    name: str
    psi: Formula
    phi: Formula

    @property
    def formula(self) -> Formula:
        """Return the whole query as one formula."""
        weak = Formula("W", (self.phi, neg(self.psi)))
        return Formula("G", (Formula("implies", (self.psi, Formula("F", (weak,)))),))


@dataclass(frozen=True)
class ResponseStep:
    """One step of a response: some robot of ``robots`` makes ``prop`` true ``stay`` steps."""

    prop: str
    robots: frozenset[str]
    stay: int


@dataclass(frozen=True)
class EnvRule:
    """How one sensor may change: its normal value, response, and location moves."""

    sensor: str
    normal: bool
    response: tuple[ResponseStep, ...]
    entries: frozenset[Cell] | None
    moves: int | str | None


@dataclass(frozen=True, eq=False)
class Spec:
    """What the monitor reads from a spec file; immutable and validated."""

    path: str
    sha256: str
    kind: str  # "grid" or "graph"
    size: tuple[int, ...]
    obstacles: frozenset[Cell]
    adjacency: Mapping[Cell, frozenset[Cell]]  # graph: successors
    undirected: Mapping[Cell, frozenset[Cell]]  # graph: neighbours either way
    robots: Mapping[str, Robot]
    propositions: Mapping[str, Proposition]
    sensors: Mapping[str, Sensor]
    queries: tuple[Query, ...]
    environment: Mapping[str, EnvRule]

    @classmethod
    def from_text(cls, text: str, path: str = "<spec>") -> Spec:
        """Return the spec written ``text``."""
        return _build(text.encode(), path)

    @property
    def phi(self) -> Formula:
        """Return Phi, the conjunction of all queries."""
        return conj(*(q.formula for q in self.queries))

    def is_cell(self, cell: Cell) -> bool:
        """Return whether ``cell`` is a cell of the workspace (obstacles included)."""
        if self.kind == "graph":
            return isinstance(cell, str) and cell in self.adjacency
        return (isinstance(cell, tuple) and len(cell) == len(self.size)
                and all(0 <= c < s for c, s in zip(cell, self.size, strict=False)))

    def is_free(self, cell: Cell) -> bool:
        """Return whether ``cell`` is in the workspace and not an obstacle."""
        return self.is_cell(cell) and cell not in self.obstacles

    def neighbours(self, cell: Cell, motion: int | str) -> frozenset[Cell]:
        """Return the free cells one move of ``motion`` away from ``cell`` (not ``cell``)."""
        if self.kind == "graph":
            return self.adjacency.get(cell, frozenset())
        if not isinstance(cell, tuple):
            return frozenset()
        out = set()
        for d in itertools.product((-1, 0, 1), repeat=len(cell)):
            manhattan = sum(map(abs, d))
            if manhattan == 0 or (motion in (4, 6) and manhattan != 1):
                continue
            c = tuple(a + b for a, b in zip(cell, d, strict=False))
            if self.is_free(c):
                out.add(c)
        return frozenset(out)

    def near(self, cell: Cell) -> frozenset[Cell]:
        """Return the free cells adjacent to ``cell`` (the cells of a ``near_sensor``)."""
        if self.kind == "graph":
            return self.undirected.get(cell, frozenset())
        return self.neighbours(cell, 4 if len(self.size) == 2 else 6)


def load_spec(path: str | Path) -> Spec:
    """Read the spec file at ``path``; raise :class:`MalformedSpec` on any defect."""
    p = Path(path)
    try:
        data = p.read_bytes()
    except OSError as exc:
        raise MalformedSpec(f"cannot read the spec: {exc.strerror}", file=str(path),
                            hint="check the path given with --spec") from None
    if len(data) > MAX_BYTES:
        raise MalformedSpec("the spec is larger than 1 MiB", file=str(path))
    return _build(data, str(path))


class _Reader:
    def __init__(self, path: str) -> None:
        self.path = path

    def fail(self, key: str, message: str, hint: str | None = None) -> MalformedSpec:
        key = key if len(key) <= 200 else key[:97] + "..." + key[-100:]
        return MalformedSpec(message, file=self.path, path=key, hint=hint)

    def mapping(self, value: Any, key: str) -> Mapping[str, Any]:
        if not isinstance(value, dict):
            raise self.fail(key, f"expected a mapping, got {type(value).__name__}")
        return value

    def sequence(self, value: Any, key: str) -> list[Any]:
        """Return the list ``value`` (``[]`` for a missing, null or other empty one)."""
        if not value:
            return []
        if not isinstance(value, list):
            raise self.fail(key, f"expected a list, got {_short(value)}")
        return value

    def name(self, value: Any, key: str) -> str:
        if not isinstance(value, str) or not _NAME.match(value):
            raise self.fail(key, f"{_short(value)} is not a name ([A-Za-z_][A-Za-z0-9_]*)")
        return value

    def integer(self, value: Any, key: str, minimum: int = 0) -> int:
        if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
            raise self.fail(key, f"expected an integer >= {minimum}, got {_short(value)}")
        return value

    def boolean(self, value: Any, key: str) -> bool:
        if not isinstance(value, bool):
            raise self.fail(key, f"expected true or false, got {_short(value)}")
        return value

    def formula(self, value: Any, key: str, max_chars: int = MAX_CHARS) -> Formula:
        if isinstance(value, bool):
            value = "true" if value else "false"
        if not isinstance(value, str):
            raise self.fail(key, f"expected a formula string, got {_short(value)}")
        try:
            return parse(value, max_chars=max_chars)
        except FormulaError as exc:
            raise FormulaError(exc.message, file=self.path, path=key, hint=exc.hint) from None


def _build(data: bytes, path: str) -> Spec:
    r = _Reader(path)
    top = r.mapping(_yaml(data, path), "(top level)")
    for key in ("workspace", "robots", "propositions"):
        if key not in top:
            raise r.fail(key, f"missing required key {key!r}")
    ws = r.mapping(top["workspace"], "workspace")
    kind, size, obstacles, adjacency, undirected = _workspace(r, ws)
    spec_holder: dict[str, Any] = dict(path=path, sha256=hashlib.sha256(data).hexdigest(),
                                       kind=kind, size=size, obstacles=obstacles,
                                       adjacency=adjacency, undirected=undirected)
    probe = Spec(robots={}, propositions={}, sensors={}, queries=(), environment={},
                 **spec_holder)
    c = _Cells(r, probe)
    sensors = _sensors(c, top)
    robots_raw = r.mapping(top["robots"], "robots")
    props = _propositions(c, top, sensors, robots_raw)
    robots = {name: _robot(c, name, v, props) for name, v in robots_raw.items()}
    queries = _queries(r, top)
    _check_atoms(r, queries, sensors, props)
    env: dict[str, EnvRule] = {}
    for s, v in r.mapping(top.get("environment", {}) or {}, "environment").items():
        if s not in sensors:
            raise r.fail(f"environment.{s}", f"{_short(s)} is not a sensor")
        env[s] = _env_rule(c, s, v, props, robots)
    return Spec(robots=MappingProxyType(robots), propositions=MappingProxyType(props),
                sensors=MappingProxyType(sensors), queries=tuple(queries),
                environment=MappingProxyType(env), **spec_holder)


def _yaml(data: bytes, path: str) -> Any:
    """Return the parsed YAML of a spec file; raise a located error if it is not YAML."""
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        head = data[:exc.start]
        column = len(head[head.rfind(b"\n") + 1:].decode("utf-8", "replace")) + 1
        raise MalformedSpec(f"the spec is not UTF-8 text (byte {exc.start}: "
                            f"0x{data[exc.start]:02x})", file=path,
                            line=head.count(b"\n") + 1, column=column,
                            hint="save it as UTF-8") from None
    loader: yaml.SafeLoader | None = None
    try:
        loader = yaml.SafeLoader(text)  # its reader refuses control characters at once
        return _Composer(loader, path).document()
    except yaml.YAMLError as exc:
        raise _yaml_error(exc, text, path) from None
    finally:
        if loader is not None:
            loader.dispose()


def _yaml_error(exc: yaml.YAMLError, text: str, path: str) -> MalformedSpec:
    """Return PyYAML's error as a :class:`MalformedSpec` at its line and column."""
    mark = getattr(exc, "problem_mark", None) or getattr(exc, "context_mark", None)
    if mark is not None:
        return MalformedSpec(f"not valid YAML: {getattr(exc, 'problem', None) or exc}",
                             file=path, line=mark.line + 1, column=mark.column + 1)
    position = getattr(exc, "position", None)
    if isinstance(position, int):  # the reader's error: a character YAML does not allow
        line = text.count("\n", 0, position) + 1
        column = position - (text.rfind("\n", 0, position) + 1) + 1
        char = getattr(exc, "character", None)
        what = f"the character U+{char:04X} is" if isinstance(char, int) else "a character"
        return MalformedSpec(f"not valid YAML: {what} not allowed", file=path, line=line,
                             column=column, hint="remove it, or escape it in a double-quoted "
                                                 "string")
    return MalformedSpec(f"not valid YAML: {exc}", file=path, line=1, column=1)


_SEQ, _MAP = "tag:yaml.org,2002:seq", "tag:yaml.org,2002:map"
_MERGE, _INT = "tag:yaml.org,2002:merge", "tag:yaml.org,2002:int"


class _Composer:
    """Build plain data from PyYAML's events with an explicit stack, within the bounds.

    Like ``yaml.safe_load`` (aliases share their anchor's value), but a
    collection nested over :data:`MAX_DEPTH` (aliases expanded), an alias
    inside its own anchor, a document over :data:`MAX_NODES` nodes once
    aliases are expanded, an integer over :data:`MAX_INT_CHARS` characters,
    a duplicate key, a merge key and a second document are errors, each at
    its line and column.
    """

    def __init__(self, loader: yaml.SafeLoader, path: str) -> None:
        self.loader, self.path = loader, path
        self.count = 0
        # anchor -> (value, expanded size, height, still open)
        self.anchors: dict[str, list[Any]] = {}

    def fail(self, event: Any, key: _LazyLabel | str, message: str, hint: str | None = None
             ) -> MalformedSpec:
        mark = event.start_mark
        return MalformedSpec(message, file=self.path, line=mark.line + 1,
                             column=mark.column + 1, path=str(key) or None, hint=hint)

    def _count(self, event: Any, key: _LazyLabel, n: int) -> None:
        self.count += n
        if self.count > MAX_NODES:
            raise self.fail(event, key, f"the document expands to more than {MAX_NODES} "
                            "YAML nodes", hint="remove anchors/aliases that multiply content")

    def _scalar(self, event: Any, key: _LazyLabel) -> Any:
        tag = event.tag
        if tag is None or tag == "!":
            tag = self.loader.resolve(yaml.ScalarNode, event.value, event.implicit)
        if tag == _INT and len(event.value) > MAX_INT_CHARS:
            raise self.fail(event, key, f"an integer written with {len(event.value)} "
                            f"characters, over the limit of {MAX_INT_CHARS}")
        if tag == _MERGE:
            raise self.fail(event, key, "YAML merge keys (<<) are not supported",
                            hint="write the keys out")
        make = self.loader.yaml_constructors.get(tag)
        if make is None or tag in (_SEQ, _MAP):
            raise self.fail(event, key, f"the tag {_short(tag)} is not allowed",
                            hint="use plain YAML: numbers, strings, true/false, lists, mappings")
        node = yaml.ScalarNode(tag, event.value, event.start_mark, event.end_mark,
                               style=event.style)
        return make(self.loader, node)

    def document(self) -> Any:
        """Return the data of the stream's one document (None when it is empty)."""
        ld = self.loader
        ld.get_event()  # the stream's start
        if ld.check_event(yaml.StreamEndEvent):
            return None
        ld.get_event()  # the document's start
        value = self._root()
        ld.get_event()  # the document's end
        if not ld.check_event(yaml.StreamEndEvent):
            raise self.fail(ld.get_event(), "", "the file holds more than one YAML document",
                            hint="remove the '---' or '...' that starts a second document")
        return value

    def _root(self) -> Any:
        ld = self.loader
        # frames: [container, key label, pending key (or _NONE), size, height, anchor]
        stack: list[list[Any]] = []
        while True:
            event: Any = ld.get_event()
            where = _where(stack)
            label = _LazyLabel(where)
            if isinstance(event, yaml.AliasEvent):
                got = self.anchors.get(str(event.anchor))
                if got is None:
                    raise self.fail(event, label, f"the alias *{event.anchor} has no anchor "
                                    "before it")
                value, size, height, still_open = got
                if still_open:
                    raise self.fail(event, label, f"the alias *{event.anchor} refers to a "
                                    "collection that contains it",
                                    hint="write the value out")
                if len(stack) + height > MAX_DEPTH:
                    raise self.fail(event, label, "the document nests collections more than "
                                    f"{MAX_DEPTH} deep once *{event.anchor} is expanded")
                self._count(event, label, size)
            elif isinstance(event, yaml.ScalarEvent):
                self._count(event, label, 1)
                value, size, height = self._scalar(event, label), 1, 0
                if event.anchor is not None:
                    self._anchor(event, label, [value, 1, 0, False])
            elif isinstance(event, (yaml.SequenceStartEvent, yaml.MappingStartEvent)):
                self._count(event, label, 1)
                if len(stack) >= MAX_DEPTH:
                    raise self.fail(event, label, "the document nests collections more than "
                                    f"{MAX_DEPTH} deep")
                tag = event.tag
                is_seq = isinstance(event, yaml.SequenceStartEvent)
                if tag not in (None, "!", _SEQ if is_seq else _MAP):
                    raise self.fail(event, label, f"the tag {_short(tag)} is not allowed",
                                    hint="use plain YAML lists and mappings")
                container: Any = [] if is_seq else {}
                anchor = None
                if event.anchor is not None:
                    anchor = [container, 1, 1, True]
                    self._anchor(event, label, anchor)
                stack.append([container, where, _NONE, 1, 1, anchor, event])
                continue
            else:  # the end of a collection (the parser closes every collection it opens)
                if not stack or not isinstance(event, yaml.CollectionEndEvent):
                    raise self.fail(event, label, "not valid YAML: unexpected "
                                    f"{type(event).__name__}")  # pragma: no cover
                container, _, _, size, height, anchor, _ = stack.pop()
                value = container
                if anchor is not None:
                    anchor[1:] = [size, height, False]
            if not stack:
                return value
            top = stack[-1]
            top[3] += size
            top[4] = max(top[4], height + 1)
            if isinstance(top[0], list):
                top[0].append(value)
            elif top[2] is _NONE:
                if isinstance(value, (list, dict)):
                    raise self.fail(event, _LazyLabel(top[1]), "a mapping key must be a plain "
                                    "name")
                top[2] = (value, event)
            else:
                key, kevent = top[2]
                top[2] = _NONE
                if key in top[0]:
                    raise self.fail(kevent, _LazyLabel(top[1] + (key,)),
                                    f"duplicate key {_short(key)}",
                                    hint=f"remove one of the {_short(key)} entries")
                top[0][key] = value

    def _anchor(self, event: Any, label: _LazyLabel, entry: list[Any]) -> None:
        if event.anchor in self.anchors:
            raise self.fail(event, label, f"the anchor &{event.anchor} is defined twice")
        self.anchors[event.anchor] = entry


_NONE = object()


class _LazyLabel:
    """A key path, written out only when an error needs it."""

    __slots__ = ("parts",)

    def __init__(self, parts: tuple[Any, ...]) -> None:
        self.parts = parts

    def __str__(self) -> str:
        return _label(self.parts)


def _where(stack: list[list[Any]]) -> tuple[Any, ...]:
    """Return the key path of the value the next event starts, as a tuple."""
    if not stack:
        return ()
    top = stack[-1]
    if isinstance(top[0], list):
        return top[1] + (len(top[0]),)
    if top[2] is _NONE:
        return top[1]
    return top[1] + (top[2][0],)


def _label(parts: tuple[Any, ...]) -> str:
    """Return a key path written ``robots.r1.start`` or ``queries[2].then``."""
    out = ""
    for part in parts:
        if isinstance(part, int) and not isinstance(part, bool):
            out += f"[{part}]"
        else:
            text = str(part)
            text = text if len(text) <= 40 else text[:37] + "..."
            out += f".{text}" if out else text
    return out


def _known(name: Any, names: Mapping[Any, Any]) -> TypeGuard[str]:
    """Return whether ``name`` is a key of ``names`` (False for a list or mapping: no TypeError)."""
    return isinstance(name, str) and name in names


def _short(value: Any) -> str:
    """Return ``repr(value)`` cut to 60 characters."""
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


class _Cells:
    """Read cells of one workspace (grid cells or graph nodes), with the spec's reader."""

    def __init__(self, r: _Reader, probe: Spec) -> None:
        self.r, self.probe = r, probe
        self.kind, self.size = probe.kind, probe.size

    def cell(self, value: Any, key: str) -> Cell:
        if self.kind == "graph":
            if not isinstance(value, str) or value not in self.probe.adjacency:
                raise self.r.fail(key, f"{_short(value)} is not a node of the graph")
            return value
        if (not isinstance(value, list) or len(value) != len(self.size)
                or any(isinstance(c, bool) or not isinstance(c, int) for c in value)):
            raise self.r.fail(key, f"expected a cell of {len(self.size)} integers, got "
                              f"{_short(value)}")
        c = tuple(value)
        if not self.probe.is_cell(c):
            raise self.r.fail(key, f"cell {_short(value)} is outside the {self.size} grid")
        return c


def _sensors(c: _Cells, top: Mapping[str, Any]) -> dict[str, Sensor]:
    r = c.r
    env_raw = top.get("environment") or {}
    env_located = {s for s, v in env_raw.items() if isinstance(v, dict)
                   and v.get("location") is not None} if isinstance(env_raw, dict) else set()
    sensors: dict[str, Sensor] = {}
    for s, v in r.mapping(top.get("sensors", {}) or {}, "sensors").items():
        key = f"sensors.{s}"
        r.name(s, key)
        if isinstance(v, dict):
            init = r.boolean(v.get("initial", False), f"{key}.initial")
            has = "location" in v or s in env_located
            loc = c.cell(v["location"], f"{key}.location") if v.get("location") is not None \
                else None
            sensors[s] = Sensor(s, init, has, loc)
        else:
            sensors[s] = Sensor(s, r.boolean(v, key), s in env_located, None)
    return sensors


def _propositions(c: _Cells, top: Mapping[str, Any], sensors: Mapping[str, Sensor],
                  robots_raw: Mapping[str, Any]) -> dict[str, Proposition]:
    r = c.r
    props: dict[str, Proposition] = {}
    for p, v in r.mapping(top["propositions"], "propositions").items():
        key = f"propositions.{p}"
        r.name(p, key)
        v = r.mapping(v, key)
        rs = v.get("robots")
        if not isinstance(rs, list) or not rs:
            raise r.fail(f"{key}.robots", "expected a non-empty list of robot names")
        for i, x in enumerate(rs):
            if not _known(x, robots_raw):
                raise r.fail(f"{key}.robots[{i}]", f"unknown robot {_short(x)}")
        near = v.get("near_sensor")
        if near is not None:
            if not _known(near, sensors) or not sensors[near].has_location:
                raise r.fail(f"{key}.near_sensor",
                             f"{_short(near)} is not a sensor with a location")
            cells: frozenset[Cell] = frozenset()
        else:
            cs = v.get("cells")
            if not isinstance(cs, list) or not cs:
                raise r.fail(f"{key}.cells", "expected a non-empty list of cells")
            cells = frozenset(c.cell(x, f"{key}.cells[{i}]") for i, x in enumerate(cs))
        props[p] = Proposition(p, cells, near, frozenset(rs))
    return props


def _robot(c: _Cells, name: str, raw: Any, props: Mapping[str, Proposition]) -> Robot:
    r, kind = c.r, c.kind
    key = f"robots.{name}"
    r.name(name, key)
    v = r.mapping(raw, key)
    start = v.get("start")
    if start is None:
        raise r.fail(f"{key}.start", "missing required key 'start'")
    if isinstance(start, str) and kind != "graph" or (kind == "graph" and _known(start, props)):
        if not _known(start, props) or len(props[start].cells) != 1:
            raise r.fail(f"{key}.start", f"{_short(start)} is not a proposition with one cell")
        (st,) = props[start].cells
    else:
        st = c.cell(start, f"{key}.start")
    if kind == "graph":
        motion: int | str = "graph"
        if v.get("motion", "graph") != "graph":
            raise r.fail(f"{key}.motion", "a graph workspace has motion 'graph' only")
    else:
        allowed = _MOTIONS[len(c.size)]
        motion = v.get("motion", allowed[0])
        if motion not in allowed:
            raise r.fail(f"{key}.motion", f"motion {_short(motion)} is not one of {allowed}")
    layer = v.get("layer", "ground")
    if not isinstance(layer, str):
        raise r.fail(f"{key}.layer", f"expected a layer name, got {_short(layer)}")
    return Robot(name, st, motion, layer)


def _check_atoms(r: _Reader, queries: Sequence[Query], sensors: Mapping[str, Sensor],
                 props: Mapping[str, Proposition]) -> None:
    """Raise unless psi reads sensors only and phi propositions or sensors."""
    allowed_atoms = set(sensors) | set(props)
    for i, q in enumerate(queries):
        for a in q.psi.atoms():
            if a not in sensors:
                raise r.fail(f"queries[{i}].when", f"{_short(a)} in psi is not a sensor",
                             hint="psi is a Boolean condition on sensors only")
        for a in q.phi.atoms():
            if a not in allowed_atoms:
                raise r.fail(f"queries[{i}].then", f"{_short(a)} is not a proposition or sensor")


def _env_rule(c: _Cells, s: str, raw: Any, props: dict[str, Proposition],
              robots: Mapping[str, Robot]) -> EnvRule:
    r = c.r
    key = f"environment.{s}"
    v = r.mapping(raw, key)
    normal = r.boolean(v.get("normal"), f"{key}.normal")
    steps = []
    resp = v.get("response", [])
    if not isinstance(resp, list):
        raise r.fail(f"{key}.response", "expected a list of response steps")
    for i, st_raw in enumerate(resp):
        k2 = f"{key}.response[{i}]"
        st_map = r.mapping(st_raw, k2)
        prop = st_map.get("prop")
        if not _known(prop, props):
            raise r.fail(f"{k2}.prop", f"{_short(prop)} is not a proposition")
        rs2 = st_map.get("robots", sorted(props[prop].robots))
        if not isinstance(rs2, list) or any(not _known(x, robots) for x in rs2):
            raise r.fail(f"{k2}.robots", f"expected a list of robots, got {_short(rs2)}")
        steps.append(ResponseStep(prop, frozenset(rs2),
                                  r.integer(st_map.get("stay", 1), f"{k2}.stay", 1)))
    entries, moves = _env_location(c, key, v)
    return EnvRule(s, normal, tuple(steps), entries, moves)


def _env_location(c: _Cells, key: str, v: Mapping[str, Any]
                  ) -> tuple[frozenset[Cell] | None, int | str | None]:
    """Return the ``entries`` and ``moves`` of an environment rule's location."""
    r = c.r
    entries: frozenset[Cell] | None = None
    moves: int | str | None = None
    if v.get("location") is None:
        return entries, moves
    lrule = r.mapping(v["location"], f"{key}.location")
    if lrule.get("entries") is not None:
        es = lrule["entries"]
        if not isinstance(es, list):
            raise r.fail(f"{key}.location.entries", "expected a list of cells")
        entries = frozenset(c.cell(x, f"{key}.location.entries[{i}]")
                            for i, x in enumerate(es))
    if lrule.get("moves") is not None:
        moves = "graph" if c.kind == "graph" else lrule["moves"]
        if c.kind != "graph" and moves not in _MOTIONS[len(c.size)]:
            raise r.fail(f"{key}.location.moves", f"moves {_short(moves)} is not one of "
                         f"{_MOTIONS[len(c.size)]}")
    return entries, moves


def _workspace(r: _Reader, ws: Mapping[str, Any]) -> tuple[
        str, tuple[int, ...], frozenset[Cell], Mapping[Cell, frozenset[Cell]],
        Mapping[Cell, frozenset[Cell]]]:
    if "grid" in ws:
        g = r.mapping(ws["grid"], "workspace.grid")
        size_raw = g.get("size")
        if not isinstance(size_raw, list) or len(size_raw) not in (2, 3):
            raise r.fail("workspace.grid.size",
                         f"expected [X, Y] or [X, Y, Z], got {_short(size_raw)}")
        size = tuple(r.integer(x, f"workspace.grid.size[{i}]", 1) for i, x in enumerate(size_raw))
        obstacles: set[Cell] = set()
        for i, c in enumerate(r.sequence(g.get("obstacles"), "workspace.grid.obstacles")):
            if not isinstance(c, list) or len(c) != len(size) or any(
                    isinstance(x, bool) or not isinstance(x, int) for x in c):
                raise r.fail(f"workspace.grid.obstacles[{i}]", f"expected a cell, got {_short(c)}")
            obstacles.add(tuple(c))
        if g.get("map") is not None:
            text = g["map"]
            lines = text.splitlines() if isinstance(text, str) else None
            if lines is None or len(size) != 2 or len(lines) != size[1] or any(
                    len(line) != size[0] for line in lines):
                raise r.fail("workspace.grid.map", f"expected {size[1]} lines of "
                             f"{size[0]} characters (2-D grids only)")
            for row, line in enumerate(lines):
                y = size[1] - 1 - row
                for x, ch in enumerate(line):
                    if ch == "#":
                        obstacles.add((x, y))
                    elif ch not in ". ":
                        raise r.fail("workspace.grid.map", f"unknown character {ch!r} at "
                                     f"line {row + 1}", hint="use '#' or '.'")
        return "grid", size, frozenset(obstacles), MappingProxyType({}), MappingProxyType({})
    if "graph" in ws:
        g = r.mapping(ws["graph"], "workspace.graph")
        nodes = g.get("nodes")
        if not isinstance(nodes, list) or not all(isinstance(x, str) for x in nodes):
            raise r.fail("workspace.graph.nodes", "expected a list of node names")
        directed = g.get("directed", False)
        succ: dict[Cell, set[Cell]] = {x: set() for x in nodes}
        und: dict[Cell, set[Cell]] = {x: set() for x in nodes}
        for i, e in enumerate(r.sequence(g.get("edges"), "workspace.graph.edges")):
            if not isinstance(e, list) or len(e) not in (2, 3) or not _known(e[0], succ) or \
                    not _known(e[1], succ):
                raise r.fail(f"workspace.graph.edges[{i}]", f"expected [u, v, cost] of nodes, "
                             f"got {_short(e)}")
            succ[e[0]].add(e[1])
            und[e[0]].add(e[1])
            und[e[1]].add(e[0])
            if not directed:
                succ[e[1]].add(e[0])
        for x in nodes:
            succ[x].discard(x)
            und[x].discard(x)
        return ("graph", (), frozenset(),
                MappingProxyType({k: frozenset(v) for k, v in succ.items()}),
                MappingProxyType({k: frozenset(v) for k, v in und.items()}))
    raise r.fail("workspace", "expected 'grid' or 'graph'")


def split_fragment(f: Formula, budget: list[int] | None = None
                   ) -> tuple[Formula, Formula] | None:
    """Return ``(psi, phi)`` when ``f`` is ``G(psi -> F(phi W !psi))``, else None.

    ``G(!psi | F(...))`` matches too; the release condition must be equivalent
    to ``!psi`` (checked by truth table; psi is Boolean). ``budget`` (one
    number, shared by the queries of a spec) bounds the truth tables' rows
    times formula nodes; past it the release must be written as ``!psi``.

    >>> psi, phi = split_fragment(parse("G(!b3 -> F((F p10) W b3))"))
    >>> str(psi), str(phi)
    ('!b3', 'F p10')
    """
    if f.op != "G":
        return None
    body = f.args[0]
    cands: list[tuple[Formula, Formula]] = []
    if body.op == "implies":
        cands.append((body.args[0], body.args[1]))
    elif body.op == "or" and len(body.args) == 2:
        for i in (0, 1):
            cands.append((neg(body.args[i]), body.args[1 - i]))
    for psi, rhs in cands:
        if not psi.is_boolean() or rhs.op != "F" or rhs.args[0].op != "W":
            continue
        phi, rel = rhs.args[0].args
        if rel.is_boolean() and _bool_equivalent(rel, neg(psi), budget):
            if psi.op == "not" and psi.args[0].op == "not":
                psi = psi.args[0].args[0]
            return psi, phi
    return None


def _bool_equivalent(a: Formula, b: Formula, budget: list[int] | None = None) -> bool:
    if a == b:
        return True
    names = sorted(a.atoms() | b.atoms())
    if len(names) > 16:
        return False
    size = sum(1 for _ in a.subformulas()) + sum(1 for _ in b.subformulas())
    budget = [_TRUTH_TABLE_BUDGET] if budget is None else budget
    if (size << len(names)) > budget[0]:
        return False
    budget[0] -= size << len(names)
    for bits in itertools.product((False, True), repeat=len(names)):
        v = dict(zip(names, bits, strict=False))
        if eval_boolean(a, v) != eval_boolean(b, v):
            return False
    return True


def _queries(r: _Reader, top: Mapping[str, Any]) -> list[Query]:
    if ("queries" in top) == ("phi" in top):
        raise r.fail("queries", "give exactly one of 'queries' and 'phi'")
    out: list[Query] = []
    budget = [_TRUTH_TABLE_BUDGET]
    if "phi" in top:
        f = r.formula(top["phi"], "phi", MAX_CHARS * MAX_QUERIES)
        parts = f.args if f.op == "and" else (f,)
        for i, part in enumerate(parts, 1):
            m = split_fragment(part, budget)
            if m is None:
                raise FormulaError(f"conjunct {i} of phi, {part}, is not G(psi -> F(phi W !psi))",
                                   file=r.path, path="phi")
            out.append(Query(f"phi{i}", m[0], m[1]))
        return out
    qs = top["queries"]
    if not isinstance(qs, list) or not qs:
        raise r.fail("queries", "expected a non-empty list of queries")
    seen: set[str] = set()
    for i, q in enumerate(qs):
        key = f"queries[{i}]"
        q = r.mapping(q, key)
        name = r.name(q.get("name", f"phi{i + 1}"), f"{key}.name")
        if name in seen:
            raise r.fail(f"{key}.name", f"duplicate query name {_short(name)}")
        seen.add(name)
        if "formula" in q:
            f = r.formula(q["formula"], f"{key}.formula")
            m = split_fragment(f, budget)
            if m is None:
                raise FormulaError(f"{f} is not G(psi -> F(phi W !psi))", file=r.path,
                                   path=f"{key}.formula",
                                   hint="give 'when' (psi) and 'then' (phi) instead")
            out.append(Query(name, m[0], m[1]))
        else:
            if "when" not in q or "then" not in q:
                raise r.fail(key, "a query needs 'when' and 'then', or 'formula'")
            psi = r.formula(q["when"], f"{key}.when")
            if not psi.is_boolean():
                raise FormulaError(f"when: {psi} is not Boolean", file=r.path,
                                   path=f"{key}.when")
            out.append(Query(name, psi, r.formula(q["then"], f"{key}.then")))
    return out
