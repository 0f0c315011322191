"""The models of a spec file (docs/spec-format.md): frozen dataclasses, checked when built.

Two layers: :class:`SpecFile` is the file format exactly as written (the JSON
Schema of ``ltlreact schema`` is generated from it), and :class:`Spec` is the
checked, normalised specification that the rest of ltlreact reads (robot
starts resolved to cells, motions defaulted, sensors in long form, every
query as ``psi``/``phi`` in Spot's syntax).

Every field declares its kind (:mod:`ltlreact.spec.fields`); that one
declaration checks plain YAML data (:func:`from_data`, and the located
errors of :mod:`ltlreact.spec.structure`), checks and normalises the
arguments of each constructor (cells become int tuples, ``s: true`` a
:class:`Sensor`), and gives :func:`json_schema`. Models are frozen (change
one with :func:`dataclasses.replace`, which checks again) and compare and
hash by value.

>>> from_data(Sensor, {"initial": True}).location is None
True
>>> from_data(Robot, {"start": [1, 2], "motion": 8}).start
(1, 2)
>>> Robot(start=[1, 2], motion=5)
Traceback (most recent call last):
...
ltlreact.spec.fields.ModelError: Robot: motion takes one of 4, 8, 6, 26 or 'graph' (got 5)
"""

from __future__ import annotations

import difflib
import json
import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

from ltlreact.spec.fields import (
    Bool,
    CellKind,
    Choice,
    Int,
    Map,
    ModelError,
    ModelKind,
    Opt,
    PathKind,
    Row,
    Seq,
    ShortForm,
    Str,
    check_instance,
    exactly_one,
    from_data,
    json_schema_of,
    spec,
)

__all__ = [
    "NAME_RE",
    "Cell",
    "Grid",
    "Graph",
    "Workspace",
    "Robot",
    "Proposition",
    "Sensor",
    "QueryEntry",
    "ResponseStep",
    "SensorLocationModel",
    "EnvironmentSensor",
    "SpecFile",
    "Query",
    "Spec",
    "Event",
    "EventFile",
    "ModelError",
    "Repeat",
    "from_data",
    "json_schema",
]

#: Names of robots, propositions, sensors and queries.
NAME_RE = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")

#: A grid cell ``(x, y)`` / ``(x, y, z)``, or a roadmap node name (or, for a
#: robot's ``start``, a proposition name).
Cell = tuple[int, ...] | str

_CELL = CellKind()
_CELLS = Seq(_CELL, desc="a list of cells ([x, y], [x, y, z] or names)")
_NAMES = Seq(Str(), desc="a list of names")
_MOTION = Choice(4, 8, 6, 26, "graph")


class _Checked:
    """Check and normalise the declared fields when an instance is built."""

    __slots__ = ()

    def __post_init__(self) -> None:
        check_instance(self)


@dataclass(frozen=True, slots=True, kw_only=True)
class Grid(_Checked):
    """A grid workspace: its size and its obstacles (cell list and/or text map)."""

    size: tuple[int, ...] = field(metadata=spec(
        Seq(Int(ge=1), 2, 3, desc="a list of 2 or 3 integers >= 1"), "[X, Y] or [X, Y, Z]"))
    obstacles: tuple[Cell, ...] = field(default=(), metadata=spec(_CELLS))
    map: str | None = field(default=None, metadata=spec(
        Opt(Str()), "one line per row, top row first: '#' obstacle, '.' free"))


@dataclass(frozen=True, slots=True, kw_only=True)
class Graph(_Checked):
    """A roadmap workspace: nodes and weighted edges ``[u, v, cost]``."""

    nodes: tuple[str, ...] = field(metadata=spec(_NAMES))
    edges: tuple[tuple[str, str, int], ...] = field(default=(), metadata=spec(Seq(
        Row(Str(), Str(), Int(), desc="an edge [u, v, cost] (two node names, an integer)"),
        desc="a list of edges [u, v, cost]")))
    directed: bool = field(default=False, metadata=spec(Bool()))


@dataclass(frozen=True, slots=True, kw_only=True)
class Workspace(_Checked):
    """Exactly one of ``grid`` and ``graph``."""

    grid: Grid | None = field(default=None, metadata=spec(Opt(ModelKind(Grid))))
    graph: Graph | None = field(default=None, metadata=spec(Opt(ModelKind(Graph))))

    _rule = staticmethod(exactly_one("grid", "graph"))


@dataclass(frozen=True, slots=True, kw_only=True)
class Robot(_Checked):
    """One robot: start, motion model, costs and collision layer.

    In a loaded :class:`Spec`, ``start`` is always a cell (or graph node) and
    ``motion`` is never None.
    """

    start: Cell = field(metadata=spec(_CELL, "a cell, a graph node or a one-cell proposition"))
    motion: Literal[4, 8, 6, 26, "graph"] | None = field(default=None, metadata=spec(
        Opt(_MOTION), "neighbourhood: 4 or 8 (2-D), 6 or 26 (3-D), graph"))
    move_cost: int = field(default=1, metadata=spec(Int(ge=1)))
    stay_cost: int = field(default=0, metadata=spec(Int(ge=0)))
    layer: str = field(default="ground", metadata=spec(Str()))


@dataclass(frozen=True, slots=True, kw_only=True)
class Proposition(_Checked):
    """Where a proposition holds (``cells`` or ``near_sensor``) and who makes it true."""

    cells: tuple[Cell, ...] | None = field(default=None, metadata=spec(Opt(_CELLS)))
    near_sensor: str | None = field(default=None, metadata=spec(Opt(Str())))
    robots: tuple[str, ...] = field(metadata=spec(
        Seq(Str(), 1, desc="a list of at least one robot name")))

    _rule = staticmethod(exactly_one("cells", "near_sensor"))


@dataclass(frozen=True, slots=True, kw_only=True)
class Sensor(_Checked):
    """A Boolean sensor variable with its initial value and optional location."""

    initial: bool = field(metadata=spec(Bool()))
    location: Cell | None = field(default=None, metadata=spec(Opt(_CELL)))


def _query_form(v: Mapping[str, Any]) -> str | None:
    parts = (v["when"] is not None, v["then"] is not None)
    if v["formula"] is not None and any(parts):
        return "give either when + then, or formula, not both"
    if v["formula"] is None and not all(parts):
        return "give both when and then (or a whole formula)"
    return None


@dataclass(frozen=True, slots=True, kw_only=True)
class QueryEntry(_Checked):
    """A query as written: ``when`` + ``then``, or a whole ``formula``."""

    name: str = field(metadata=spec(Str()))
    when: str | None = field(default=None, metadata=spec(Opt(Str())))
    then: str | None = field(default=None, metadata=spec(Opt(Str())))
    formula: str | None = field(default=None, metadata=spec(Opt(Str())))

    _rule = staticmethod(_query_form)


@dataclass(frozen=True, slots=True, kw_only=True)
class ResponseStep(_Checked):
    """Some robot of ``robots`` makes ``prop`` true for ``stay`` consecutive steps."""

    prop: str = field(metadata=spec(Str()))
    robots: tuple[str, ...] | None = field(default=None, metadata=spec(Opt(_NAMES)))
    stay: int = field(default=1, metadata=spec(Int(ge=1)))


@dataclass(frozen=True, slots=True, kw_only=True)
class SensorLocationModel(_Checked):
    """How a located sensor's location may appear and move."""

    entries: tuple[Cell, ...] = field(metadata=spec(
        Seq(_CELL, 1, desc="a list of at least one cell")))
    moves: Literal[0, 4, 8, 6, 26] = field(default=4, metadata=spec(Choice(0, 4, 8, 6, 26)))


@dataclass(frozen=True, slots=True, kw_only=True)
class EnvironmentSensor(_Checked):
    """How a sensor may change (away from ``normal``) and the response that restores it."""

    normal: bool = field(metadata=spec(Bool()))
    response: tuple[ResponseStep, ...] = field(default=(), metadata=spec(
        Seq(ModelKind(ResponseStep), desc="a list of response steps {prop, robots, stay}")))
    location: SensorLocationModel | None = field(default=None, metadata=spec(
        Opt(ModelKind(SensorLocationModel))))


@dataclass(frozen=True, slots=True, kw_only=True)
class SpecFile(_Checked):
    """A spec file as written (docs/spec-format.md)."""

    version: Literal[1] = field(default=1, metadata=spec(Choice(1)))
    name: str | None = field(default=None, metadata=spec(Opt(Str())))
    workspace: Workspace = field(metadata=spec(ModelKind(
        Workspace, desc="a mapping with grid or graph")))
    robots: dict[str, Robot] = field(metadata=spec(Map(
        ModelKind(Robot), 1, desc="a mapping of robot names to robots, with at least one",
        entry="robot")))
    propositions: dict[str, Proposition] = field(metadata=spec(Map(
        ModelKind(Proposition), desc="a mapping of proposition names to propositions",
        entry="proposition")))
    sensors: dict[str, Sensor] = field(metadata=spec(Map(ShortForm(
        Sensor, "initial", Bool(), desc="true/false, or {initial, location}"),
        desc="a mapping of sensor names to true/false or {initial, location}", entry="sensor"),
        "true/false, or {initial, location}"))
    queries: tuple[QueryEntry, ...] | None = field(default=None, metadata=spec(Opt(Seq(
        ModelKind(QueryEntry), desc="a list of queries {name, when, then} or {name, formula}"))))
    phi: str | None = field(default=None, metadata=spec(Opt(Str())))
    environment: dict[str, EnvironmentSensor] = field(default_factory=dict, metadata=spec(Map(
        ModelKind(EnvironmentSensor), desc="a mapping of sensor names to {normal, response, "
        "location}", entry="sensor")))
    events: str | None = field(default=None, metadata=spec(Opt(Str())))

    _rule = staticmethod(exactly_one("queries", "phi"))
    _title = "ltlreact spec file"


@dataclass(frozen=True, slots=True, kw_only=True)
class Query(_Checked):
    """One checked query ``G(psi -> F(phi W !psi))``; formulas in Spot's syntax."""

    name: str = field(metadata=spec(Str()))
    psi: str = field(metadata=spec(Str()))
    phi: str = field(metadata=spec(Str()))

    @property
    def formula(self) -> str:
        """Return the whole query in the fragment's form."""
        return f"G(({self.psi}) -> F(({self.phi}) W !({self.psi})))"


@dataclass(frozen=True, slots=True, kw_only=True)
class Spec(_Checked):
    """A checked specification (what :func:`ltlreact.spec.load_spec` returns)."""

    name: str | None = field(metadata=spec(Opt(Str())))
    workspace: Workspace = field(metadata=spec(ModelKind(Workspace)))
    robots: dict[str, Robot] = field(metadata=spec(Map(ModelKind(Robot))))
    propositions: dict[str, Proposition] = field(metadata=spec(Map(ModelKind(Proposition))))
    sensors: dict[str, Sensor] = field(metadata=spec(Map(ModelKind(Sensor))))
    queries: tuple[Query, ...] = field(metadata=spec(Seq(ModelKind(Query))))
    environment: dict[str, EnvironmentSensor] = field(metadata=spec(
        Map(ModelKind(EnvironmentSensor))))
    events_path: Path | None = field(metadata=spec(Opt(PathKind())))
    source: Path | None = field(metadata=spec(Opt(PathKind())))
    sha256: str = field(metadata=spec(Str()))

    @property
    def obstacles(self) -> frozenset[tuple[int, ...]]:
        """Return the blocked cells of a grid workspace (empty for a graph)."""
        from ltlreact.spec.geometry import obstacles

        return obstacles(self.workspace)

    def query(self, name: str) -> Query:
        """Return the query called ``name``; raise KeyError naming the closest ones."""
        for q in self.queries:
            if q.name == name:
                return q
        known = [q.name for q in self.queries]
        close = difflib.get_close_matches(name, known, n=3, cutoff=0.6)
        lead = f"did you mean {' or '.join(map(repr, close))}? " if close else ""
        raise KeyError(f"unknown query {name!r}; {lead}queries are: {', '.join(known)}")


def _event_nonempty(v: Mapping[str, Any]) -> str | None:
    if not v["set"] and not v["location"]:
        return "an event sets at least one sensor or location"
    return None


@dataclass(frozen=True, slots=True, kw_only=True)
class Event(_Checked):
    """One timed environment change: sensor values set, and sensor locations."""

    step: int = field(metadata=spec(Int(ge=0)))
    set: dict[str, bool] = field(default_factory=dict, metadata=spec(Map(
        Bool(), desc="a mapping of sensor names to true/false")))
    location: dict[str, Cell | None] = field(default_factory=dict, metadata=spec(Map(
        Opt(_CELL), desc="a mapping of sensor names to cells (or null: gone)")))

    _rule = staticmethod(_event_nonempty)


@dataclass(frozen=True, slots=True, kw_only=True)
class Repeat(_Checked):
    """A periodic event file: the events of ``[start, start + period)`` repeat forever."""

    start: int = field(metadata=spec(Int(ge=0)))
    period: int = field(metadata=spec(Int(ge=1)))


@dataclass(frozen=True, slots=True, kw_only=True)
class EventFile(_Checked):
    """An event file: a list of timed sensor changes (optionally repeated forever)."""

    events: tuple[Event, ...] = field(metadata=spec(Seq(
        ModelKind(Event), desc="a list of events {step, set, location}")))
    repeat: Repeat | None = field(default=None, metadata=spec(Opt(ModelKind(Repeat))))


def json_schema() -> dict[str, Any]:
    """Return the JSON Schema (draft 2020-12) of the spec file format.

    >>> sorted(json_schema()["required"])
    ['propositions', 'robots', 'sensors', 'workspace']
    """
    schema = json_schema_of(SpecFile)
    json.dumps(schema)  # always serialisable
    return schema
