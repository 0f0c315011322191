"""The ROS 1 adapter of the live node: the only module that imports ``rospy`` (docs/ros.md).

:func:`load_ros1` imports ``rospy`` and the message packages of Debian's ROS 1
(``python3-rospy``, ``python3-rosmaster``, ``python3-geometry-msgs``,
``python3-nav-msgs``, ``python3-std-msgs``). Debian installs them for its own
``/usr/bin/python3``; a virtual environment made from another Python of the
same minor version does not see them, so when ``import rospy`` fails the
adapter appends Debian's folder (where ``dpkg -L python3-rospy`` puts it) to
``sys.path`` -- at the end, so the environment's own packages still come
first -- and tries again. This is the one ``sys.path`` edit of ltlreact, and
only a process that runs a ROS node makes it: no ``.pth`` file puts Debian's
packages in front of every process of the environment. Without ROS the
error names the packages to install.

:class:`Ros1Bridge` is the :class:`~ltlreact.ros.node.Bridge` of
:class:`~ltlreact.ros.node.RealTimeLoop` on ROS 1: it subscribes to the map's
pose, sensor and location topics (writing :class:`~ltlreact.ros.node.Latest`),
publishes each robot's waypoints (``nav_msgs/Path``), each group's plan and
the step's status (``std_msgs/String``, JSON), and says when to stop: a
signal (SIGINT, SIGTERM) or a ROS master that stopped answering.
:func:`run_node` runs one live run; the simulated robots of
:mod:`ltlreact.ros.simrobot` use :func:`load_ros1` too. A ROS 2 adapter
would be a module like this one beside it.
"""

from __future__ import annotations

import importlib
import json
import os
import signal
import sys
import threading
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from types import FrameType, ModuleType
from typing import Any

from ltlreact.errors import LtlreactError
from ltlreact.ros.bag import BOOL_FIELDS, POSITION_FIELDS, get_field, position_of
from ltlreact.ros.mapfile import Channel, RosMap, Transform
from ltlreact.ros.node import Latest, StepOutput, WallClock
from ltlreact.ts import Node

__all__ = ["ROS_PACKAGES", "DEBIAN_DIST", "RosMissing", "MasterMissing", "Ros1", "load_ros1",
           "message_class", "Ros1Bridge", "master_online", "run_node", "DEFAULT_TYPES"]

#: Debian's packages the node needs (``apt-get install ...``).
ROS_PACKAGES = ("python3-rospy", "python3-rosmaster", "python3-roslaunch",
                "python3-geometry-msgs", "python3-nav-msgs", "python3-std-msgs")
#: Where Debian's Python packages are (``dpkg -L python3-rospy``).
DEBIAN_DIST = "/usr/lib/python3/dist-packages"
#: The message type of a topic the map gives no ``type:`` for, by what it carries.
DEFAULT_TYPES = {"robot": "geometry_msgs/msg/PoseStamped", "sensor": "std_msgs/msg/Bool",
                 "location": "geometry_msgs/msg/PointStamped"}


class RosMissing(LtlreactError):
    """ROS 1's Python packages cannot be imported.

    Fix: ``apt-get install`` the packages the message names (Debian, Ubuntu),
    or run ``bash scripts/setup.sh`` as root.
    """

    exit_code = 2


class MasterMissing(LtlreactError):
    """No ROS master answers at ``ROS_MASTER_URI``.

    Fix: start one (``roscore``, or ``rosmaster --core``) or set
    ``ROS_MASTER_URI`` to the running one.
    """

    exit_code = 2


@dataclass(frozen=True)
class Ros1:
    """The imported ROS 1 modules."""

    rospy: ModuleType
    rosgraph: ModuleType
    Path: Any
    PoseStamped: Any
    String: Any
    Bool: Any


def load_ros1() -> Ros1:
    """Import rospy and the message packages (see the module); raise :class:`RosMissing`."""
    try:
        return _import()
    except ImportError:
        pass
    if os.path.isdir(DEBIAN_DIST) and DEBIAN_DIST not in sys.path:
        sys.path.append(DEBIAN_DIST)
    try:
        return _import()
    except ImportError as exc:
        raise RosMissing(
            f"ROS 1 is not installed for this Python ({exc}); looked in the environment and "
            f"in {DEBIAN_DIST}",
            hint=f"install Debian's ROS 1: `apt-get install {' '.join(ROS_PACKAGES)}` (as root "
                 "`bash scripts/setup.sh` does it), then run the command again") from None


def _import() -> Ros1:
    rospy = importlib.import_module("rospy")
    rosgraph = importlib.import_module("rosgraph")
    nav = importlib.import_module("nav_msgs.msg")
    geo = importlib.import_module("geometry_msgs.msg")
    std = importlib.import_module("std_msgs.msg")
    return Ros1(rospy=rospy, rosgraph=rosgraph, Path=nav.Path, PoseStamped=geo.PoseStamped,
                String=std.String, Bool=std.Bool)


def message_class(msgtype: str) -> Any:
    """Return the ROS 1 class of ``pkg/msg/Name`` (or ``pkg/Name``); raise a clear error."""
    parts = msgtype.split("/")
    pkg, name = parts[0], parts[-1]
    try:
        return getattr(importlib.import_module(f"{pkg}.msg"), name)
    except (ImportError, AttributeError):
        raise LtlreactError(f"message type {msgtype} is not installed for ROS 1",
                            hint=f"install its package (Debian: python3-{pkg.replace('_', '-')})"
                                 ", or publish a type the map file supports (docs/ros.md)"
                            ) from None


def master_online(ros: Ros1, timeout: float = 1.0) -> bool:
    """Return whether the ROS master of ``ROS_MASTER_URI`` answers within ``timeout`` s."""
    import socket

    old = socket.getdefaulttimeout()
    socket.setdefaulttimeout(timeout)
    try:
        return bool(ros.rosgraph.is_master_online())
    except Exception:  # noqa: BLE001 - any failure to answer is "not online"
        return False
    finally:
        socket.setdefaulttimeout(old)


def _channel_type(kind: str, name: str, ch: Channel) -> tuple[str, str]:
    """Return ``(message type, field)`` of a map entry; raise when the type has no known field."""
    msgtype = ch.type or DEFAULT_TYPES[kind]
    table = BOOL_FIELDS if kind == "sensor" else POSITION_FIELDS
    path = ch.field if ch.field is not None else table.get(msgtype)
    if path is None:
        raise LtlreactError(f"topic {ch.topic}: the map gives no field of {msgtype} for the "
                            f"{kind} {name!r}",
                            hint="add `field:` (the dotted path to the value) to its entry, or "
                                 "publish " + ", ".join(sorted(table)))
    return msgtype, path


def _pose(ros: Ros1, frame: str, transform: Transform, cell: Node, stamp: Any) -> Any:
    msg = ros.PoseStamped()
    msg.header.frame_id = frame
    msg.header.stamp = stamp
    p = transform.point(cell if isinstance(cell, tuple) else (cell,))
    msg.pose.position.x, msg.pose.position.y = p[0], p[1]
    msg.pose.position.z = p[2] if len(p) > 2 else 0.0
    msg.pose.orientation.w = 1.0
    return msg


class Ros1Bridge:
    """Subscribe to the map's topics, publish the node's, and watch for a stop (the module)."""

    def __init__(self, ros: Ros1, rosmap: RosMap, latest: Latest, clock: WallClock,
                 groups: Mapping[str, tuple[str, ...]]) -> None:
        self.ros, self.rosmap, self.latest, self.clock = ros, rosmap, latest, clock
        rospy, node = ros.rospy, rosmap.node
        self.stop: str | None = None
        self.subs = []
        specs: list[tuple[str, str, Channel]] = [("robot", r, c) for r, c in rosmap.robots.items()]
        specs += [("sensor", s, c) for s, c in rosmap.sensors.items()]
        specs += [("location", s, c) for s, c in rosmap.locations.items()]
        for kind, name, ch in specs:
            msgtype, path = _channel_type(kind, name, ch)
            self.subs.append(rospy.Subscriber(ch.topic, message_class(msgtype),
                                              self._callback(kind, name, path), queue_size=10))
        self.waypoints = {r: rospy.Publisher(node.waypoints(r, ch), ros.Path, queue_size=10)
                          for r, ch in rosmap.robots.items()}
        self.plans = {g: rospy.Publisher(f"{node.plans}/{g}", ros.String, queue_size=10,
                                         latch=True) for g in groups}
        self.status = rospy.Publisher(node.status, ros.String, queue_size=10)

    def _callback(self, kind: str, name: str, path: str) -> Callable[[Any], None]:
        latest = self.latest

        def on_message(msg: Any) -> None:
            try:
                value = get_field(msg, path)
                if kind == "sensor":
                    latest.put_sensor(name, bool(value))
                elif kind == "robot":
                    latest.put_pose(name, position_of(value))
                else:
                    latest.put_location(name, position_of(value), self.clock.now())
            except (AttributeError, TypeError, ValueError) as exc:
                self.ros.rospy.logerr_throttle(5.0, f"ltlreact: {kind} {name!r}: cannot read "
                                                    f"field {path!r}: {exc}")
        return on_message

    def publish(self, out: StepOutput, time_s: float, time_step: float) -> None:
        """Publish the waypoints (this step's cell, the next one), new plans and the status."""
        rospy, frame, tf = self.ros.rospy, self.rosmap.node.frame_id, self.rosmap.transform
        now = rospy.Time.now()
        nxt = now + rospy.Duration.from_sec(time_step)
        for r, pub in self.waypoints.items():
            msg = self.ros.Path()
            msg.header.frame_id, msg.header.stamp = frame, now
            msg.poses = [_pose(self.ros, frame, tf, out.here[r], now),
                         _pose(self.ros, frame, tf, out.next[r], nxt)]
            pub.publish(msg)
        for rec in out.plans:
            pub = self.plans.get(rec.get("group", ""))
            if pub is not None:
                pub.publish(self.ros.String(data=json.dumps(rec, default=_jsonable)))
        self.status.publish(self.ros.String(data=json.dumps(out.status(time_s))))

    def stop_reason(self) -> str | None:
        """Return ``signal``, ``master-lost`` or ``ros-shutdown`` once one happened, else None.

        ``ros-shutdown``: rospy shut the node down (another node registered under
        its name, or ``rosnode kill``).
        """
        if self.stop is None and self.ros.rospy.is_shutdown():
            self.stop = "ros-shutdown"
        return self.stop

    def watch_master(self, every: float = 0.5, misses: int = 3) -> threading.Thread:
        """Start a thread that sets ``master-lost`` after ``misses`` unanswered checks."""
        def watch() -> None:
            missed = 0
            while self.stop is None:
                missed = 0 if master_online(self.ros, timeout=every) else missed + 1
                if missed >= misses:
                    self.stop = "master-lost"
                    return
                threading.Event().wait(every)
        th = threading.Thread(target=watch, name="ltlreact-master-watch", daemon=True)
        th.start()
        return th

    def close(self) -> None:
        """Unregister every subscriber and publisher."""
        for s in self.subs:
            s.unregister()
        for p in [*self.waypoints.values(), *self.plans.values(), self.status]:
            p.unregister()


def _jsonable(x: Any) -> Any:
    return list(x) if isinstance(x, tuple) else str(x)


def init_node(ros: Ros1, name: str) -> None:
    """Register the node ``name`` with the master; raise :class:`MasterMissing` first if none."""
    uri = os.environ.get("ROS_MASTER_URI", "http://localhost:11311")
    if not master_online(ros, timeout=2.0):
        raise MasterMissing(f"no ROS master answers at ROS_MASTER_URI={uri}",
                            hint="start one (`roscore`, or `rosmaster --core -p PORT`) or set "
                                 "ROS_MASTER_URI (and ROS_IP or ROS_HOSTNAME) to the running one")
    ros.rospy.init_node(name, anonymous=False, disable_signals=True)


def run_node(ros: Ros1, loop_factory: Callable[[Ros1Bridge], Any], rosmap: RosMap,
             latest: Latest, clock: WallClock, groups: Mapping[str, tuple[str, ...]], *,
             name: str = "ltlreact") -> Any:
    """Run one live run; SIGINT and SIGTERM stop it cleanly; return the loop's record.

    ``loop_factory(bridge)`` builds the :class:`~ltlreact.ros.node.RealTimeLoop`.
    """
    init_node(ros, name)
    bridge = Ros1Bridge(ros, rosmap, latest, clock, groups)

    def on_signal(signum: int, frame: FrameType | None) -> None:
        bridge.stop = "signal"

    old = {s: signal.signal(s, on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        bridge.watch_master()
        return loop_factory(bridge).run()
    finally:
        for s, h in old.items():
            signal.signal(s, h)
        bridge.stop = bridge.stop or "done"
        try:
            bridge.close()
            ros.rospy.signal_shutdown("ltlreact: run ended")
        except Exception:  # noqa: BLE001 - a master already gone; the run is recorded
            pass
