"""Read a ROS 1 or ROS 2 bag with ``rosbags`` and sample its topics per time step.

:func:`read_bag` opens a ROS 1 bag (``.bag``) or a ROS 2 bag (a directory
with ``metadata.yaml`` and sqlite3 or MCAP storage) with
:class:`rosbags.highlevel.AnyReader`, no ROS installation needed, and
returns each mapped topic's values in time order (:class:`Series`).
:func:`sample` turns them into per-step values (docs/ros.md, "Sampling"):
step ``t`` is the time window ``[T_t - dt/2, T_t + dt/2)`` around
``T_t = start + t * dt``, and its value is the topic's last message before
the window ends (a location: only while that message is younger than its
``timeout``).

Every defect of a bag is a :class:`BagError` (exit 2) that names the bag,
the topic, the time and what to do: a bag that cannot be read, a missing
topic (a location's topic may be absent: the sensor was never located), a
message type the map gives no field for, a field that is not there, a pose
outside the workspace, a clock going backwards.
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ltlreact.errors import Location, LtlreactError
from ltlreact.ros.mapfile import Channel, RosMap

__all__ = ["BagError", "Series", "Samples", "read_bag", "sample", "POSITION_FIELDS", "BOOL_FIELDS",
           "MAX_STEPS", "get_field", "position_of"]

#: The field that holds a position, by message type (a map's ``field:`` overrides it).
POSITION_FIELDS = {
    "geometry_msgs/msg/PoseStamped": "pose.position",
    "geometry_msgs/msg/Pose": "position",
    "geometry_msgs/msg/PoseWithCovarianceStamped": "pose.pose.position",
    "geometry_msgs/msg/PointStamped": "point",
    "geometry_msgs/msg/Point": "",
    "geometry_msgs/msg/TransformStamped": "transform.translation",
    "nav_msgs/msg/Odometry": "pose.pose.position",
}
#: The most steps a trace from a bag may have (a stamp of 0 would otherwise ask for billions).
MAX_STEPS = 1_000_000
#: The field that holds a sensor's value, by message type.
BOOL_FIELDS = {"std_msgs/msg/Bool": "data"}


class BagError(LtlreactError):
    """A bag cannot be turned into a trace: unreadable, a topic missing, a bad message.

    Fix: the message names the bag, the topic and the time; fix the map file
    (topic, field, transform, start) or record the bag again.
    """

    exit_code = 2


def _fmt_time(ns: int) -> str:
    return f"{ns / 1e9:.3f} s"


@dataclass
class Series:
    """One topic's values in time order: ``times`` (ns) and ``values``."""

    topic: str
    msgtype: str
    times: list[int] = field(default_factory=list)
    values: list[Any] = field(default_factory=list)
    #: The topic is not in the bag (allowed for a location: no location at any step).
    absent: bool = False


def get_field(msg: Any, path: str) -> Any:
    """Return the field at the dotted ``path`` of ``msg`` (``""``: the message itself)."""
    cur = msg
    for part in filter(None, path.split(".")):
        cur = getattr(cur, part)
    return cur


def _stamp(msg: Any) -> int | None:
    header = getattr(msg, "header", None)
    stamp = getattr(header, "stamp", None)
    if stamp is None:
        return None
    return int(stamp.sec) * 1_000_000_000 + int(getattr(stamp, "nanosec", 0))


def position_of(value: Any) -> tuple[float, ...]:
    """Return ``(x, y, z)`` of a ``geometry_msgs`` point or vector (z 0 when it has none)."""
    return (float(value.x), float(value.y), float(getattr(value, "z", 0.0)))


@dataclass(frozen=True)
class _Want:
    key: tuple[str, str]            # ("robot" | "sensor" | "location", name)
    channel: Channel
    kind: str                       # "position" | "bool"


def _wanted(rosmap: RosMap) -> list[_Want]:
    out = [_Want(("robot", r), ch, "position") for r, ch in rosmap.robots.items()]
    out += [_Want(("sensor", s), ch, "bool") for s, ch in rosmap.sensors.items()]
    out += [_Want(("location", s), ch, "position") for s, ch in rosmap.locations.items()]
    return out


def _open(bag: Path) -> Any:
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import Stores, get_typestore

    if not bag.exists():
        raise BagError(f"bag {bag} does not exist",
                       hint="give a ROS 1 .bag file or a ROS 2 bag directory (metadata.yaml)")
    try:
        reader = AnyReader([bag], default_typestore=get_typestore(Stores.ROS2_HUMBLE))
        reader.open()
    except Exception as exc:  # rosbags raises several unrelated classes for a bad file
        raise BagError(f"bag {bag} cannot be read: {exc}",
                       hint="give a ROS 1 .bag file or a ROS 2 bag directory (metadata.yaml "
                            "with sqlite3 or MCAP storage); check that the file is complete"
                       ) from None
    return reader


def read_bag(bag: str | Path, rosmap: RosMap) -> dict[tuple[str, str], Series]:
    """Return every mapped topic's values, keyed ``(kind, name)``; raise :class:`BagError`."""
    path = Path(bag)
    reader = _open(path)
    try:
        return _read(reader, path, rosmap)
    except LtlreactError:
        raise
    except Exception as exc:  # a damaged chunk found while reading: still no traceback
        raise BagError(f"bag {path} cannot be read to the end: {type(exc).__name__}: {exc}",
                       hint="the bag is damaged or truncated; record it again, or repair it "
                            "(`rosbag reindex`, `ros2 bag reindex`)") from None
    finally:
        try:
            reader.close()
        except Exception:  # pragma: no cover - closing a bag that failed to read
            pass


def _read(reader: Any, bag: Path, rosmap: RosMap) -> dict[tuple[str, str], Series]:
    topics = {c.topic: c for c in reader.connections}
    wants = _wanted(rosmap)
    by_topic: dict[str, list[_Want]] = {}
    absent: list[_Want] = []
    for w in wants:
        conn = topics.get(w.channel.topic)
        if conn is None and w.key[0] == "location":
            absent.append(w)        # never located: a recorder drops a topic without messages
            continue
        if conn is None:
            known = sorted(topics)
            raise BagError(f"topic {w.channel.topic} (the {w.key[0]} {w.key[1]!r} of the map) "
                           "is not in the bag",
                           hint=f"the bag's topics are {', '.join(known) or 'none'}; fix the "
                                "map's topic or record that topic",
                           location=Location(file=str(bag)))
        msgtype = conn.msgtype
        if w.channel.type is not None and w.channel.type != msgtype:
            raise BagError(f"topic {w.channel.topic} carries {msgtype}, but the map says "
                           f"{w.channel.type}", hint="fix the map's type (or leave it out)",
                           location=Location(file=str(bag)))
        table = POSITION_FIELDS if w.kind == "position" else BOOL_FIELDS
        if w.channel.field is None and msgtype not in table:
            kinds = ", ".join(sorted(table))
            raise BagError(f"topic {w.channel.topic}: unknown message type {msgtype} for the "
                           f"{w.key[0]} {w.key[1]!r}",
                           hint=f"give `field:` (the dotted path to a "
                                f"{'point (x, y, z)' if w.kind == 'position' else 'Boolean'}"
                                f" in the message) in the map, or publish one of {kinds}",
                           location=Location(file=str(bag)))
        by_topic.setdefault(w.channel.topic, []).append(w)
    out = {w.key: Series(w.channel.topic, topics[w.channel.topic].msgtype) for w in wants
           if w not in absent}
    out.update({w.key: Series(w.channel.topic, "", absent=True) for w in absent})
    conns = [c for c in reader.connections if c.topic in by_topic]
    last: dict[str, int] = {}
    for conn, bag_ns, raw in reader.messages(connections=conns):
        try:
            msg = reader.deserialize(raw, conn.msgtype)
        except Exception as exc:
            raise BagError(f"topic {conn.topic}: a message at {_fmt_time(bag_ns)} cannot be "
                           f"decoded as {conn.msgtype}: {exc}",
                           hint="the bag is damaged or its message definition is wrong; "
                                "record it again", location=Location(file=str(bag))) from None
        ns = bag_ns
        if rosmap.clock == "header":
            stamp = _stamp(msg)
            ns = stamp if stamp is not None else bag_ns
        prev = last.get(conn.topic)
        if prev is not None and ns < prev:
            raise BagError(f"topic {conn.topic}: the clock goes backwards at "
                           f"{_fmt_time(ns)}, {_fmt_time(prev - ns)} before the previous "
                           f"message ({_fmt_time(prev)})",
                           hint="the robot's clock was reset or jumped (a restarted "
                                "simulation, an NTP step); cut the bag at that time "
                                "(`rosbag filter` / `ros2 bag convert`) or set `clock: "
                                "receive` in the map to use the bag's own time",
                           location=Location(file=str(bag)))
        last[conn.topic] = ns
        for w in by_topic[conn.topic]:
            out[w.key].times.append(ns)
            out[w.key].values.append(_value(w, msg, conn.msgtype, ns, bag))
    return out


def _value(w: _Want, msg: Any, msgtype: str, ns: int, bag: Path) -> Any:
    table = POSITION_FIELDS if w.kind == "position" else BOOL_FIELDS
    path = w.channel.field if w.channel.field is not None else table[msgtype]
    where = Location(file=str(bag))
    try:
        value = get_field(msg, path)
    except AttributeError:
        raise BagError(f"topic {w.channel.topic}: {msgtype} has no field {path!r} "
                       f"(message at {_fmt_time(ns)})",
                       hint=f"fix the map's field; {msgtype}'s fields are "
                            f"{', '.join(_fields(msg))}", location=where) from None
    if w.kind == "bool":
        if isinstance(value, bool) or type(value).__name__ == "bool_":
            return bool(value)
        raise BagError(f"topic {w.channel.topic}: field {path!r} of {msgtype} is "
                       f"{type(value).__name__}, not a Boolean (message at {_fmt_time(ns)})",
                       hint="point `field:` at a bool field", location=where)
    try:
        pos = position_of(value)
    except (AttributeError, TypeError, ValueError):
        raise BagError(f"topic {w.channel.topic}: field {path or '(the message)'!r} of "
                       f"{msgtype} is not a point with x and y (message at {_fmt_time(ns)})",
                       hint="point `field:` at a geometry_msgs Point or Vector3", location=where
                       ) from None
    if not all(math.isfinite(v) for v in pos):
        raise BagError(f"topic {w.channel.topic}: a position that is not finite {pos} at "
                       f"{_fmt_time(ns)}", hint="the robot's localisation failed there; cut "
                                                "the bag or fix the recording", location=where)
    return pos


def _fields(msg: Any) -> list[str]:
    return [f for f in getattr(type(msg), "__dataclass_fields__", {}) if f != "__msgtype__"]


@dataclass(frozen=True)
class Samples:
    """Per-step values: ``start`` (ns), ``step`` (ns), ``n`` steps, and per key a list."""

    start: int
    step: int
    n: int
    values: Mapping[tuple[str, str], list[Any]]
    times: Mapping[tuple[str, str], list[int | None]]


def sample(series: Mapping[tuple[str, str], Series], rosmap: RosMap,
           bag: str | Path) -> Samples:
    """Return the value of every key at every step (None: no message yet, or stale)."""
    dt = int(round(rosmap.time_step * 1e9))
    firsts = [s.times[0] for s in series.values() if s.times]
    if not firsts:
        raise BagError("none of the map's topics has a message in the bag",
                       hint="check the map's topics against `ros2 bag info` / `rosbag info`",
                       location=Location(file=str(bag)))
    start = int(round(rosmap.start * 1e9)) if rosmap.start is not None else min(firsts)
    end = max(s.times[-1] for s in series.values() if s.times)
    if end < start:
        raise BagError(f"the map's start ({_fmt_time(start)}) is after the bag's last message "
                       f"({_fmt_time(end)})", hint="set `start:` within the recording",
                       location=Location(file=str(bag)))
    n = (end - start + dt // 2) // dt + 1
    if n > MAX_STEPS:
        first_topic = min((s for s in series.values() if s.times), key=lambda s: s.times[0])
        last_topic = max((s for s in series.values() if s.times), key=lambda s: s.times[-1])
        raise BagError(f"the recording spans {(end - start) / 1e9:.3f} s, {n} steps of "
                       f"{rosmap.time_step} s (over {MAX_STEPS}): from {_fmt_time(start)} "
                       f"({first_topic.topic if rosmap.start is None else 'the map start'}) "
                       f"to {_fmt_time(end)} ({last_topic.topic})",
                       hint="a message stamped before its clock was set (time 0)? set the "
                            "map's `start:`, use `clock: receive`, or a longer time_step",
                       location=Location(file=str(bag)))
    values: dict[tuple[str, str], list[Any]] = {}
    times: dict[tuple[str, str], list[int | None]] = {}
    for key, s in series.items():
        timeout = None
        if key[0] == "location":
            timeout = int(round(rosmap.locations[key[1]].timeout * 1e9))
        vs: list[Any] = []
        ts: list[int | None] = []
        for t in range(n):
            window_end = start + t * dt + (dt + 1) // 2
            i = bisect.bisect_left(s.times, window_end) - 1
            if i < 0 or (timeout is not None and s.times[i] <= window_end - timeout):
                vs.append(None)
                ts.append(None)
            else:
                vs.append(s.values[i])
                ts.append(s.times[i])
        values[key], times[key] = vs, ts
    return Samples(start=start, step=dt, n=n, values=values, times=times)


