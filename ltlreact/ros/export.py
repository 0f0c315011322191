"""A trace -> ROS messages -> a ROS 1 or ROS 2 bag (the inverse of the import).

:func:`trace_messages` turns trace records into the messages a robot team
would have recorded: at ``T_t = start + t * dt`` each robot's pose at its
cell's centre (``geometry_msgs/PoseStamped``), each sensor's value
(``std_msgs/Bool``) and each located sensor's location while it has one
(``geometry_msgs/PointStamped``). A lasso trace is written as a recording
that ends back in the loop's first state, one step after its last.
:func:`write_bag` writes them with ``rosbags``' writers (serialised with
``rosbags.typesys``): ``rosbag1`` (a ``.bag`` file), ``mcap`` or ``sqlite3``
(a ROS 2 bag directory). The tests use it for round trips, and a user for
a bag to try the map file on (docs/ros.md).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ltlreact.ros.mapfile import RosMap

__all__ = ["Message", "trace_messages", "unroll", "write_bag", "BAG_KINDS"]

BAG_KINDS = ("rosbag1", "mcap", "sqlite3")


@dataclass(frozen=True)
class Message:
    """One message to write: topic, time (ns, also its header stamp), type and content."""

    topic: str
    ns: int
    msgtype: str
    #: PoseStamped/PointStamped: the world point; Bool: the value; another type: its
    #: fields as a dict.
    value: Any


def unroll(records: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Return the records with a product lasso unrolled into a joint one (the same word)."""
    import math

    last = records[-1]
    if last.get("type") != "lasso-product":
        return records
    steps = [r for r in records if r.get("type") == "step"]
    j, periods = last["loop_start"], last["periods"]
    span = math.lcm(*periods.values())
    out = [records[0], *steps[:j]]
    for t in range(j, j + span):
        s = dict(steps[j])
        s["t"] = t
        s["robots"] = {r: steps[j + (t - j) % periods[r]]["robots"][r] for r in periods}
        out.append(s)
    out.append({"type": "lasso", "loop_start": j})
    return out


def trace_messages(records: list[dict[str, Any]], rosmap: RosMap, *,
                   start_ns: int = 1_000_000_000_000,
                   pose_type: str = "geometry_msgs/msg/PoseStamped") -> list[Message]:
    """Return the messages of a trace (a product lasso is unrolled first).

    ``pose_type`` is ``geometry_msgs/msg/PoseStamped`` or ``nav_msgs/msg/Odometry``.
    """
    records = unroll(records)
    steps = [r for r in records if r.get("type") == "step"]
    last = records[-1]
    if last.get("type") == "lasso":
        steps = [*steps, steps[last["loop_start"]]]
    dt = int(round(rosmap.time_step * 1e9))
    out: list[Message] = []
    tf = rosmap.transform
    for t, step in enumerate(steps):
        ns = start_ns + t * dt
        for r, ch in rosmap.robots.items():
            out.append(Message(ch.topic, ns, pose_type, tf.point(tuple(step["robots"][r]))))
        for s, ch in rosmap.sensors.items():
            out.append(Message(ch.topic, ns, "std_msgs/msg/Bool", bool(step["sensors"][s])))
        for s, ch in rosmap.locations.items():
            loc = step["locations"].get(s)
            if loc is not None:
                out.append(Message(ch.topic, ns, "geometry_msgs/msg/PointStamped",
                                   tf.point(tuple(loc))))
    return out


def _msg(ts: Any, m: Message, frame: str) -> Any:
    types = ts.types
    if isinstance(m.value, dict):                   # any other type, its fields given
        return types[m.msgtype](**m.value)
    if m.msgtype == "std_msgs/msg/Bool":
        return types["std_msgs/msg/Bool"](data=bool(m.value))
    Time = types["builtin_interfaces/msg/Time"]
    Header = types["std_msgs/msg/Header"]
    Point = types["geometry_msgs/msg/Point"]
    x, y, *z = (*m.value, 0.0) if len(m.value) == 2 else m.value
    seq = {"seq": 0} if "seq" in Header.__dataclass_fields__ else {}    # ROS 1's header
    header = Header(stamp=Time(sec=m.ns // 1_000_000_000, nanosec=m.ns % 1_000_000_000),
                    frame_id=frame, **seq)
    point = Point(x=float(x), y=float(y), z=float(z[0]))
    if m.msgtype == "geometry_msgs/msg/PointStamped":
        return types["geometry_msgs/msg/PointStamped"](header=header, point=point)
    Quaternion = types["geometry_msgs/msg/Quaternion"]
    pose = types["geometry_msgs/msg/Pose"](position=point,
                                           orientation=Quaternion(x=0.0, y=0.0, z=0.0, w=1.0))
    if m.msgtype == "nav_msgs/msg/Odometry":
        import numpy as np

        V3 = types["geometry_msgs/msg/Vector3"]
        twist = types["geometry_msgs/msg/Twist"](linear=V3(x=0.0, y=0.0, z=0.0),
                                                 angular=V3(x=0.0, y=0.0, z=0.0))
        cov = np.zeros(36, dtype=np.float64)
        return types["nav_msgs/msg/Odometry"](
            header=header, child_frame_id="base_link",
            pose=types["geometry_msgs/msg/PoseWithCovariance"](pose=pose, covariance=cov),
            twist=types["geometry_msgs/msg/TwistWithCovariance"](twist=twist, covariance=cov))
    return types["geometry_msgs/msg/PoseStamped"](header=header, pose=pose)


def write_bag(path: str | Path, messages: list[Message], kind: str = "mcap", *,
              frame: str = "map", bag_ns: dict[int, int] | None = None) -> Path:
    """Write ``messages`` to a new bag at ``path``; return it.

    ``kind`` is ``rosbag1`` (``path`` a ``.bag`` file), ``mcap`` or ``sqlite3``
    (``path`` a ROS 2 bag directory, which must not exist). Messages are
    written in the order given; their bag time is their ``ns`` unless
    ``bag_ns`` maps a message's index to another.
    """
    from rosbags.typesys import Stores, get_typestore

    p = Path(path)
    if kind not in BAG_KINDS:
        raise ValueError(f"kind must be one of {BAG_KINDS}")
    if kind == "rosbag1":
        from rosbags.rosbag1 import Writer as Writer1

        ts = get_typestore(Stores.ROS1_NOETIC)
        with Writer1(p) as w1:
            conns1: dict[str, Any] = {}
            for i, m in enumerate(messages):
                if m.topic not in conns1:
                    conns1[m.topic] = w1.add_connection(m.topic, m.msgtype, typestore=ts)
                data = ts.serialize_ros1(_msg(ts, m, frame), m.msgtype)
                w1.write(conns1[m.topic], (bag_ns or {}).get(i, m.ns), data)
        return p
    from rosbags.rosbag2 import StoragePlugin
    from rosbags.rosbag2 import Writer as Writer2

    ts = get_typestore(Stores.ROS2_HUMBLE)
    plugin = StoragePlugin.MCAP if kind == "mcap" else StoragePlugin.SQLITE3
    with Writer2(p, version=8, storage_plugin=plugin) as w2:
        conns2: dict[str, Any] = {}
        for i, m in enumerate(messages):
            if m.topic not in conns2:
                conns2[m.topic] = w2.add_connection(m.topic, m.msgtype, typestore=ts)
            data = ts.serialize_cdr(_msg(ts, m, frame), m.msgtype)
            w2.write(conns2[m.topic], (bag_ns or {}).get(i, m.ns), data)
    return p
