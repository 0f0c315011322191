"""The map file: which bag topics give a spec's robots, sensors and locations (docs/ros.md).

A map file is YAML, read with :func:`ltlreact.spec.yamlloc.load_located`, so
every error is a located :class:`~ltlreact.errors.SpecError`
(``FILE:LINE:COLUMN: key.path: what is wrong`` plus a hint), all of them
reported together as :class:`~ltlreact.errors.SpecErrors`.

>>> from ltlreact.spec import load_spec
>>> spec = load_spec("examples/surveillance/spec.yaml")
>>> text = '''
... version: 1
... time_step: 1.0
... transform: {origin: [0, 0], resolution: 1.0}
... robots: {r1: {topic: /r1/pose}, r2: {topic: /r2/pose}, r3: {topic: /r3/pose}}
... sensors: {b1: {topic: /b1}, b2: {topic: /b2}, b3: {topic: /b3},
...           intrusion: {topic: /intrusion}}
... locations: {intrusion: {topic: /intrusion/pose}}
... '''
>>> m = parse_map(text, spec, file="m.yaml")
>>> m.robots["r1"].topic, m.locations["intrusion"].timeout, m.transform.rotation
('/r1/pose', 1.0, 0.0)
>>> parse_map(text.replace("r3: {topic", "r4: {topic"), spec, file="m.yaml")
Traceback (most recent call last):
...
ltlreact.errors.SpecErrors: m.yaml:5:56: robots.r4: unknown robot 'r4'
  hint: the spec's robots are r1, r2, r3 (did you mean r3?)
m.yaml:5:1: robots: robot 'r3' of the spec has no topic
  hint: add `r3: {topic: /r3/pose}` under robots:
"""

from __future__ import annotations

import difflib
import math
import re
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ltlreact.errors import SpecError, SpecErrors
from ltlreact.spec.model import Spec
from ltlreact.spec.yamlloc import KeyPath, Locations, load_located

__all__ = ["Channel", "Transform", "RosMap", "NodeTopics", "load_map", "parse_map", "CLOCKS",
           "LASSO_CHOICES", "MAX_MAP_BYTES"]

#: Where a message's time comes from: its ``header.stamp`` (when it has one) or the bag's.
CLOCKS = ("header", "receive")
#: Which earlier step a recording's last state closes the lasso to.
LASSO_CHOICES = ("earliest", "latest", "none")
#: A map file is small; a larger one is refused before it is parsed.
MAX_MAP_BYTES = 1 << 20


@dataclass(frozen=True)
class Channel:
    """One topic and the field of its messages that gives a value (None: by message type)."""

    topic: str
    field: str | None = None
    type: str | None = None
    #: For locations: seconds a location message stays valid.
    timeout: float = 0.0
    #: For robots, on the live node (``ltlreact ros``): the topic of its waypoints.
    waypoints: str | None = None


@dataclass(frozen=True)
class Transform:
    """World -> cell: ``cell = round(R(-rotation) (p - origin) / resolution)``."""

    origin: tuple[float, ...]
    resolution: float
    rotation: float = 0.0

    def cell(self, point: tuple[float, ...]) -> tuple[int, ...]:
        """Return the cell of the world point ``point`` (2 or 3 coordinates).

        >>> Transform((1.0, 2.0), 0.5, 90.0).cell((1.0, 3.0))
        (2, 0)
        """
        dx = point[0] - self.origin[0]
        dy = point[1] - self.origin[1]
        a = math.radians(self.rotation)
        gx = (math.cos(a) * dx + math.sin(a) * dy) / self.resolution
        gy = (-math.sin(a) * dx + math.cos(a) * dy) / self.resolution
        out = [math.floor(gx + 0.5), math.floor(gy + 0.5)]
        if len(self.origin) == 3:
            gz = (point[2] - self.origin[2]) / self.resolution
            out.append(math.floor(gz + 0.5))
        return tuple(out)

    def point(self, cell: tuple[int, ...]) -> tuple[float, ...]:
        """Return the world point of ``cell``'s centre (the inverse of :meth:`cell`).

        >>> t = Transform((1.0, 2.0), 0.5, 90.0)
        >>> t.cell(t.point((3, 4)))
        (3, 4)
        """
        a = math.radians(self.rotation)
        gx, gy = cell[0] * self.resolution, cell[1] * self.resolution
        out = [self.origin[0] + math.cos(a) * gx - math.sin(a) * gy,
               self.origin[1] + math.sin(a) * gx + math.cos(a) * gy]
        if len(self.origin) == 3:
            out.append(self.origin[2] + (cell[2] if len(cell) > 2 else 0) * self.resolution)
        return tuple(out)


@dataclass(frozen=True)
class NodeTopics:
    """The live node's own topics and settings (the map's ``node:`` section, docs/ros.md)."""

    #: The frame of every published pose (``header.frame_id``).
    frame_id: str = "map"
    #: Each step's status (``std_msgs/String``, JSON).
    status: str = "/ltlreact/status"
    #: Group ``G``'s current plan is on ``{plans}/G`` (``std_msgs/String``, JSON, latched).
    plans: str = "/ltlreact/plans"
    #: Seconds a robot may take past its step's time to reach its cell (then: a fault).
    arrival_timeout: float = 5.0

    def waypoints(self, robot: str, channel: Channel) -> str:
        """Return the topic of ``robot``'s waypoints (``/ROBOT/waypoints`` by default)."""
        return channel.waypoints or f"/{robot}/waypoints"


@dataclass(frozen=True)
class RosMap:
    """A checked map file."""

    time_step: float
    transform: Transform
    robots: Mapping[str, Channel]
    sensors: Mapping[str, Channel]
    locations: Mapping[str, Channel]
    start: float | None = None
    clock: str = "header"
    lasso: str = "earliest"
    source: str | None = None
    node: NodeTopics = NodeTopics()


_TOP = ("version", "time_step", "start", "clock", "lasso", "transform", "robots", "sensors",
        "locations", "node")
_NODE = ("frame_id", "status", "plans", "arrival_timeout")
_CHANNEL = ("topic", "field", "type")


def _close(word: str, known: list[str]) -> str:
    near = difflib.get_close_matches(word, known, n=1, cutoff=0.5)
    return f" (did you mean {near[0]}?)" if near else ""


class _Checker:
    def __init__(self, locs: Locations) -> None:
        self.locs = locs
        self.errors: list[SpecError] = []

    def err(self, path: KeyPath, message: str, hint: str, *, at_key: bool = False) -> None:
        self.errors.append(SpecError(message, hint=hint,
                                     location=self.locs.location(path, at_key=at_key)))

    def missing(self, path: KeyPath, message: str, hint: str) -> float | None:
        """Record a missing key (a located error); return None for the missing value."""
        self.err(path, message, hint)
        return None

    def number(self, value: Any, path: KeyPath, *, positive: bool = False) -> float | None:
        if isinstance(value, bool) or not isinstance(value, int | float) \
                or not math.isfinite(value):
            self.err(path, f"must be a number, not {value!r}", "write a number such as 1.0")
            return None
        if positive and value <= 0:
            self.err(path, f"must be > 0, not {value!r}", "write a positive number such as 1.0")
            return None
        return float(value)

    def keys(self, data: Mapping[str, Any], allowed: tuple[str, ...], path: KeyPath) -> None:
        for k in data:
            if k not in allowed:
                self.err((*path, k), f"unknown key {k!r}",
                         f"the keys here are {', '.join(allowed)}{_close(str(k), list(allowed))}",
                         at_key=True)

    def mapping(self, data: Any, path: KeyPath, what: str) -> dict[str, Any] | None:
        if not isinstance(data, dict):
            self.err(path, f"must be a mapping ({what}), not {type(data).__name__}",
                     f"write `{format_key(path)}: {{...}}`")
            return None
        return data

    def channel(self, data: Any, path: KeyPath, extra: tuple[str, ...] = (),
                default_timeout: float = 0.0) -> Channel | None:
        d = self.mapping(data, path, "topic: ..., field: ...")
        if d is None:
            return None
        self.keys(d, _CHANNEL + extra, path)
        topic = d.get("topic")
        ok = True
        if not isinstance(topic, str) or not topic.startswith("/"):
            self.err((*path, "topic") if "topic" in d else path,
                     f"needs a topic name starting with '/', not {topic!r}",
                     "write `topic: /name/of/the/topic`")
            ok = False
        for k in ("field", "type"):
            if k in d and not (isinstance(d[k], str) and d[k]):
                self.err((*path, k), f"{k} must be a non-empty string, not {d[k]!r}",
                         "write it like `pose.pose.position`" if k == "field"
                         else "write it like `geometry_msgs/msg/PoseStamped`")
                ok = False
        waypoints = d.get("waypoints")
        if "waypoints" in d and not _topic_name(waypoints):
            self.err((*path, "waypoints"), f"needs a topic name starting with '/', not "
                     f"{waypoints!r}", f"write `waypoints: /{path[-1]}/waypoints`")
            ok = False
        timeout = default_timeout
        if "timeout" in d:
            t = self.number(d["timeout"], (*path, "timeout"), positive=True)
            ok = ok and t is not None
            timeout = t if t is not None else timeout
        if not ok or not isinstance(topic, str):
            return None
        return Channel(topic=topic, field=d.get("field"), type=_norm_type(d.get("type")),
                       timeout=timeout, waypoints=waypoints)

    def table(self, data: Any, path: tuple[str], names: list[str], what: str,
              extra: tuple[str, ...] = (), default_timeout: float = 0.0) -> dict[str, Channel]:
        out: dict[str, Channel] = {}
        d = self.mapping(data if data is not None else {}, path, f"{what} -> topic")
        if d is None:
            return out
        for name, entry in d.items():
            if name not in names:
                self.err((*path, name), f"unknown {what} {name!r}",
                         f"the spec's {what}s are {', '.join(names) or 'none'}"
                         f"{_close(str(name), names)}", at_key=True)
                continue
            ch = self.channel(entry, (*path, name), extra, default_timeout)
            if ch is not None:
                out[name] = ch
        for name in names:
            if name not in d:
                self.err(path, f"{what} {name!r} of the spec has no topic",
                         f"add `{name}: {{topic: /{name}{_SUFFIX.get(what, '')}}}` under "
                         f"{path[0]}:", at_key=True)
        return out


_SUFFIX = {"robot": "/pose", "location of sensor": "/pose"}


def _topic_name(x: Any) -> bool:
    """Return whether ``x`` is a ROS topic name: ``/`` then letters, digits, ``_`` and ``/``."""
    return isinstance(x, str) and re.fullmatch(r"(/[A-Za-z][A-Za-z0-9_]*)+", x) is not None


def _node(c: _Checker, data: Any) -> NodeTopics:
    """Return the ``node:`` section (the live node's topics), recording its errors."""
    if data is None:
        return NodeTopics()
    d = c.mapping(data, ("node",), "frame_id, status, plans, arrival_timeout")
    if d is None:
        return NodeTopics()
    c.keys(d, _NODE, ("node",))
    kw: dict[str, Any] = {}
    for k in ("status", "plans"):
        if k in d:
            if _topic_name(d[k]):
                kw[k] = d[k]
            else:
                c.err(("node", k), f"needs a topic name starting with '/', not {d[k]!r}",
                      f"write `{k}: {getattr(NodeTopics, k)}`")
    if "frame_id" in d:
        if isinstance(d["frame_id"], str) and re.fullmatch(r"[A-Za-z_/][A-Za-z0-9_/]*",
                                                           d["frame_id"]):
            kw["frame_id"] = d["frame_id"]
        else:
            c.err(("node", "frame_id"), f"frame_id must be a frame name, not {d['frame_id']!r}",
                  "write `frame_id: map` (the frame of the transform's world coordinates)")
    if "arrival_timeout" in d:
        v = c.number(d["arrival_timeout"], ("node", "arrival_timeout"), positive=True)
        if v is not None:
            kw["arrival_timeout"] = v
    return NodeTopics(**kw)


def format_key(path: KeyPath) -> str:
    return str(path[-1]) if path else "map"


def _norm_type(t: str | None) -> str | None:
    """Return a message type in ROS 2's spelling (``pkg/msg/Name``)."""
    if t is None:
        return None
    parts = t.split("/")
    return f"{parts[0]}/msg/{parts[1]}" if len(parts) == 2 else t


def parse_map(text: str, spec: Spec, *, file: str | None = None) -> RosMap:
    """Return the checked map of ``text`` for ``spec``; raise :class:`SpecErrors`."""
    from ltlreact.problem import located_sensors

    data, locs = load_located(text, file=file)
    c = _Checker(locs)
    if not isinstance(data, dict):
        c.err((), "a map file is a mapping (version, time_step, transform, robots, sensors, "
                   "locations)", "see docs/ros.md, \"The map file\"")
        raise SpecErrors(c.errors)
    c.keys(data, _TOP, ())
    if data.get("version", 1) != 1 or isinstance(data.get("version"), bool):
        c.err(("version",), f"unknown version {data.get('version')!r}", "write `version: 1`")
    dt = c.number(data["time_step"], ("time_step",), positive=True) if "time_step" in data \
        else c.missing((), "time_step is missing", "add `time_step: 1.0` (seconds per trace step)")
    start = None
    if data.get("start") is not None:
        start = c.number(data["start"], ("start",))
    clock = data.get("clock", "header")
    if clock not in CLOCKS:
        c.err(("clock",), f"clock must be one of {', '.join(CLOCKS)}, not {clock!r}",
              "header: a message's header.stamp (bag time if it has none); receive: bag time")
    lasso = data.get("lasso", "earliest")
    if lasso not in LASSO_CHOICES:
        c.err(("lasso",), f"lasso must be one of {', '.join(LASSO_CHOICES)}, not {lasso!r}",
              "earliest (default), latest or none (a finite trace)")
    transform = _transform(c, data, spec)
    robots = c.table(data.get("robots"), ("robots",), list(spec.robots), "robot",
                     extra=("waypoints",))
    sensors = c.table(data.get("sensors"), ("sensors",), list(spec.sensors), "sensor")
    located = sorted(located_sensors(spec))
    locations = c.table(data.get("locations"), ("locations",), located, "location of sensor",
                        extra=("timeout",), default_timeout=dt or 1.0)
    node = _node(c, data.get("node"))
    if c.errors or dt is None or transform is None:
        raise SpecErrors(c.errors)
    return RosMap(time_step=dt, transform=transform, robots=robots, sensors=sensors,
                  locations=locations, start=start, clock=clock, lasso=lasso, source=file,
                  node=node)


def _transform(c: _Checker, data: Mapping[str, Any], spec: Spec) -> Transform | None:
    grid = spec.workspace.grid
    if grid is None:
        c.err(("transform",) if "transform" in data else (),
              "the spec's workspace is a graph; bags map poses to grid cells only",
              "use a grid workspace (docs/ros.md, \"Limits\")")
        return None
    dims = len(grid.size)
    if "transform" not in data:
        c.err((), "transform is missing",
              "add `transform: {origin: [0.0, 0.0], resolution: 1.0, rotation: 0.0}`")
        return None
    d = c.mapping(data["transform"], ("transform",), "origin, resolution, rotation")
    if d is None:
        return None
    c.keys(d, ("origin", "resolution", "rotation"), ("transform",))
    origin = d.get("origin")
    o: tuple[float, ...] | None = None
    if not isinstance(origin, list) or len(origin) != dims:
        c.err(("transform", "origin") if "origin" in d else ("transform",),
              f"origin must be a list of {dims} numbers (the world point of cell "
              f"{[0] * dims}'s centre), not {origin!r}",
              f"write `origin: {[0.0] * dims}`")
    else:
        vals = [c.number(v, ("transform", "origin", i)) for i, v in enumerate(origin)]
        o = tuple(v for v in vals if v is not None) if None not in vals else None
    res = c.number(d["resolution"], ("transform", "resolution"), positive=True) \
        if "resolution" in d else c.missing(("transform",), "resolution is missing",
                                            "add `resolution: 1.0` (metres per cell)")
    rot = c.number(d.get("rotation", 0.0), ("transform", "rotation"))
    if o is None or res is None or rot is None:
        return None
    return Transform(origin=o, resolution=res, rotation=rot)


def load_map(path: str | Path, spec: Spec) -> RosMap:
    """Return the checked map file ``path`` for ``spec``; raise located errors."""
    p = Path(path)
    try:
        if p.stat().st_size > MAX_MAP_BYTES:
            raise SpecError(f"{p}: the map file is over {MAX_MAP_BYTES} bytes",
                            hint="a map file names a few topics; check the path")
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise SpecError(f"map file {p} does not exist",
                        hint="check the path given to --map") from None
    except UnicodeDecodeError as exc:
        raise SpecError(f"map file {p} is not UTF-8 text ({exc.reason} at byte {exc.start})",
                        hint="save the map file as UTF-8") from None
    except OSError as exc:
        raise SpecError(f"map file {p}: {exc.strerror or exc}",
                        hint="check the path given to --map") from None
    return parse_map(text, spec, file=str(path))
