"""The pydantic v2 models of a spec file (docs/spec-format.md).

Two layers: :class:`SpecFile` is the file format exactly as written (the JSON
Schema of ``ltlreact schema`` is generated from it), and :class:`Spec` is the
checked, normalised specification that the rest of ltlreact reads (robot
starts resolved to cells, motions defaulted, sensors in long form, every
query as ``psi``/``phi`` in Spot's syntax). Every model is frozen and refuses
unknown keys.

>>> Sensor.model_validate({"initial": True}).location is None
True
>>> Robot.model_validate({"start": [1, 2], "motion": 8}).start
(1, 2)
"""

from __future__ import annotations

import difflib
import json
import re
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    PlainValidator,
    StrictBool,
    StrictInt,
    StrictStr,
    WithJsonSchema,
    field_validator,
    model_validator,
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
    "Repeat",
    "json_schema",
]

#: Names of robots, propositions, sensors and queries.
NAME_RE = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")

_FROZEN = ConfigDict(frozen=True, extra="forbid")


def _cell(value: Any) -> tuple[int, ...] | str:
    if isinstance(value, str):
        return value
    if isinstance(value, (list, tuple)) and len(value) in (2, 3) and all(
            isinstance(v, int) and not isinstance(v, bool) for v in value):
        return tuple(value)
    raise ValueError("a cell is [x, y] or [x, y, z] (integers), or a name")


#: A grid cell ``(x, y)`` / ``(x, y, z)``, or a roadmap node name (or, for a
#: robot's ``start``, a proposition name).
Cell = Annotated[
    tuple[int, ...] | str,
    PlainValidator(_cell),
    WithJsonSchema({"anyOf": [
        {"type": "array", "items": {"type": "integer"}, "minItems": 2, "maxItems": 3},
        {"type": "string"}]}),
]

Name = Annotated[StrictStr, Field(description="a name matching [A-Za-z_][A-Za-z0-9_]*")]


class Grid(BaseModel):
    """A grid workspace: its size and its obstacles (cell list and/or text map)."""

    model_config = _FROZEN

    size: tuple[StrictInt, ...] = Field(min_length=2, max_length=3)
    obstacles: tuple[Cell, ...] = ()
    map: StrictStr | None = None

    @field_validator("size")
    @classmethod
    def _positive(cls, v: tuple[int, ...]) -> tuple[int, ...]:
        if any(n < 1 for n in v):
            raise ValueError("every dimension of size must be at least 1")
        return v


class Graph(BaseModel):
    """A roadmap workspace: nodes and weighted edges ``[u, v, cost]``."""

    model_config = _FROZEN

    nodes: tuple[StrictStr, ...]
    edges: tuple[tuple[StrictStr, StrictStr, StrictInt], ...] = ()
    directed: StrictBool = False


class Workspace(BaseModel):
    """Exactly one of ``grid`` and ``graph``."""

    model_config = _FROZEN

    grid: Grid | None = None
    graph: Graph | None = None

    @model_validator(mode="after")
    def _one(self) -> Workspace:
        if (self.grid is None) == (self.graph is None):
            raise ValueError("give exactly one of grid and graph")
        return self


class Robot(BaseModel):
    """One robot: start, motion model, costs and collision layer.

    In a loaded :class:`Spec`, ``start`` is always a cell (or graph node) and
    ``motion`` is never None.
    """

    model_config = _FROZEN

    start: Cell
    motion: Literal[4, 8, 6, 26, "graph"] | None = None
    move_cost: StrictInt = Field(default=1, ge=1)
    stay_cost: StrictInt = Field(default=0, ge=0)
    layer: StrictStr = "ground"


class Proposition(BaseModel):
    """Where a proposition holds (``cells`` or ``near_sensor``) and who makes it true."""

    model_config = _FROZEN

    cells: tuple[Cell, ...] | None = None
    near_sensor: StrictStr | None = None
    robots: tuple[StrictStr, ...] = Field(min_length=1)

    @model_validator(mode="after")
    def _one(self) -> Proposition:
        if (self.cells is None) == (self.near_sensor is None):
            raise ValueError("give exactly one of cells and near_sensor")
        return self


class Sensor(BaseModel):
    """A Boolean sensor variable with its initial value and optional location."""

    model_config = _FROZEN

    initial: StrictBool
    location: Cell | None = None


class QueryEntry(BaseModel):
    """A query as written: ``when`` + ``then``, or a whole ``formula``."""

    model_config = _FROZEN

    name: StrictStr
    when: StrictStr | None = None
    then: StrictStr | None = None
    formula: StrictStr | None = None

    @model_validator(mode="after")
    def _form(self) -> QueryEntry:
        parts = (self.when is not None, self.then is not None)
        if self.formula is not None and any(parts):
            raise ValueError("give either when + then, or formula, not both")
        if self.formula is None and not all(parts):
            raise ValueError("give both when and then (or a whole formula)")
        return self


class ResponseStep(BaseModel):
    """Some robot of ``robots`` makes ``prop`` true for ``stay`` consecutive steps."""

    model_config = _FROZEN

    prop: StrictStr
    robots: tuple[StrictStr, ...] | None = None
    stay: StrictInt = Field(default=1, ge=1)


class SensorLocationModel(BaseModel):
    """How a located sensor's location may appear and move."""

    model_config = _FROZEN

    entries: tuple[Cell, ...] = Field(min_length=1)
    moves: Literal[0, 4, 8, 6, 26] = 4


class EnvironmentSensor(BaseModel):
    """How a sensor may change (away from ``normal``) and the response that restores it."""

    model_config = _FROZEN

    normal: StrictBool
    response: tuple[ResponseStep, ...] = ()
    location: SensorLocationModel | None = None


def _sensor_short(value: Any) -> Any:
    return {"initial": value} if isinstance(value, bool) else value


SensorEntry = Annotated[
    Sensor,
    Field(json_schema_extra={"description": "true/false, or {initial, location}"}),
]


class SpecFile(BaseModel):
    """A spec file as written (docs/spec-format.md)."""

    model_config = ConfigDict(frozen=True, extra="forbid",
                              json_schema_extra={"title": "ltlreact spec file"})

    version: Literal[1] = 1
    name: StrictStr | None = None
    workspace: Workspace
    robots: dict[StrictStr, Robot] = Field(min_length=1)
    propositions: dict[StrictStr, Proposition]
    sensors: dict[StrictStr, SensorEntry]
    queries: tuple[QueryEntry, ...] | None = None
    phi: StrictStr | None = None
    environment: dict[StrictStr, EnvironmentSensor] = Field(default_factory=dict)
    events: StrictStr | None = None

    @field_validator("sensors", mode="before")
    @classmethod
    def _short_sensors(cls, v: Any) -> Any:
        if isinstance(v, dict):
            return {k: _sensor_short(x) for k, x in v.items()}
        return v

    @model_validator(mode="after")
    def _queries_or_phi(self) -> SpecFile:
        if (self.queries is None) == (self.phi is None):
            raise ValueError("give exactly one of queries and phi")
        return self


class Query(BaseModel):
    """One checked query ``G(psi -> F(phi W !psi))``; formulas in Spot's syntax."""

    model_config = _FROZEN

    name: str
    psi: str
    phi: str

    @property
    def formula(self) -> str:
        """Return the whole query in the fragment's form."""
        return f"G(({self.psi}) -> F(({self.phi}) W !({self.psi})))"


class Spec(BaseModel):
    """A checked specification (what :func:`ltlreact.spec.load_spec` returns)."""

    model_config = ConfigDict(frozen=True, extra="forbid", arbitrary_types_allowed=True)

    name: str | None
    workspace: Workspace
    robots: dict[str, Robot]
    propositions: dict[str, Proposition]
    sensors: dict[str, Sensor]
    queries: tuple[Query, ...]
    environment: dict[str, EnvironmentSensor]
    events_path: Path | None
    source: Path | None
    sha256: str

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


class Event(BaseModel):
    """One timed environment change: sensor values set, and sensor locations."""

    model_config = _FROZEN

    step: StrictInt = Field(ge=0)
    set: dict[StrictStr, StrictBool] = Field(default_factory=dict)
    location: dict[StrictStr, Cell | None] = Field(default_factory=dict)

    @model_validator(mode="after")
    def _nonempty(self) -> Event:
        if not self.set and not self.location:
            raise ValueError("an event sets at least one sensor or location")
        return self


class Repeat(BaseModel):
    """A periodic event file: the events of ``[start, start + period)`` repeat forever."""

    model_config = _FROZEN

    start: StrictInt = Field(ge=0)
    period: StrictInt = Field(ge=1)


class EventFile(BaseModel):
    """An event file: a list of timed sensor changes (optionally repeated forever)."""

    model_config = _FROZEN

    events: tuple[Event, ...]
    repeat: Repeat | None = None


def json_schema() -> dict[str, Any]:
    """Return the JSON Schema of the spec file format.

    >>> sorted(json_schema()["required"])
    ['propositions', 'robots', 'sensors', 'workspace']
    """
    schema = SpecFile.model_json_schema()
    schema["$schema"] = "https://json-schema.org/draft/2020-12/schema"
    # a sensor may be written as its initial value alone
    schema["properties"]["sensors"]["additionalProperties"] = {
        "anyOf": [{"type": "boolean"}, {"$ref": "#/$defs/Sensor"}]}
    json.dumps(schema)  # always serialisable
    return schema
