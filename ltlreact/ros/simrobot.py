"""Simulated robots for a run of ``ltlreact ros`` without hardware (docs/ros.md).

``python -m ltlreact.ros.simrobot SPEC --map MAP [--robots r1,r2]`` starts one
ROS 1 node that plays the spec's robots (all of them by default): each
stands on its start cell's centre (the map's transform), follows its
waypoints topic (``nav_msgs/Path``, the node's: it heads for the last pose,
reaching it in ``--reach`` of a time step along a straight line) and
publishes its pose on the map's pose topic, ``--rate`` times a second and at
once when it arrives, as the map's type for it (``geometry_msgs/PoseStamped``
by default, or ``nav_msgs/Odometry``, ``geometry_msgs/PoseWithCovarianceStamped``,
``geometry_msgs/PointStamped``). SIGINT and SIGTERM stop it; so does a lost
ROS master.
"""

from __future__ import annotations

import argparse
import math
import signal
import sys
import threading
import time
from collections.abc import Sequence
from typing import Any

from ltlreact.errors import LtlreactError
from ltlreact.ros.mapfile import RosMap, load_map

__all__ = ["SimRobot", "main", "POSE_TYPES"]

#: The pose types a simulated robot publishes, and where the position goes in each.
POSE_TYPES = {"geometry_msgs/msg/PoseStamped": "pose.position",
              "nav_msgs/msg/Odometry": "pose.pose.position",
              "geometry_msgs/msg/PoseWithCovarianceStamped": "pose.pose.position",
              "geometry_msgs/msg/PointStamped": "point"}


class SimRobot:
    """One robot: a position moving in straight lines to its latest waypoint."""

    def __init__(self, name: str, start: tuple[float, ...], reach_s: float) -> None:
        self.name = name
        self.lock = threading.Lock()
        self.pos = start
        self.seg: tuple[tuple[float, ...], tuple[float, ...], float] | None = None
        self.reach_s = reach_s
        self.arrived = threading.Event()

    def go(self, target: tuple[float, ...], now: float) -> None:
        """Head for ``target`` from where the robot is at ``now``."""
        with self.lock:
            here = self._at(now)
            self.pos, self.seg = here, (here, target, now)

    def _at(self, now: float) -> tuple[float, ...]:
        if self.seg is None:
            return self.pos
        a, b, t0 = self.seg
        f = 1.0 if self.reach_s <= 0 else min(1.0, (now - t0) / self.reach_s)
        return tuple(x + f * (y - x) for x, y in zip(a, b, strict=True))

    def at(self, now: float) -> tuple[tuple[float, ...], bool]:
        """Return the position at ``now`` and whether it just reached its target."""
        with self.lock:
            p = self._at(now)
            done = self.seg is not None and now - self.seg[2] >= self.reach_s
            if done:
                self.pos, self.seg = p, None
            return p, done


def _set(msg: Any, path: str, p: tuple[float, ...]) -> None:
    cur = msg
    for part in path.split("."):
        cur = getattr(cur, part)
    cur.x, cur.y, cur.z = p[0], p[1], (p[2] if len(p) > 2 else 0.0)


def _parse(argv: Sequence[str] | None) -> argparse.Namespace:
    ap = argparse.ArgumentParser(prog="python -m ltlreact.ros.simrobot",
                                 description="simulated robots that follow ltlreact ros's "
                                             "waypoints and publish their poses")
    ap.add_argument("spec", metavar="SPEC")
    ap.add_argument("--map", required=True, dest="ros_map", metavar="MAP")
    ap.add_argument("--robots", default=None, help="comma-separated robots (default: all)")
    ap.add_argument("--rate", type=float, default=20.0, help="poses per second (default 20)")
    ap.add_argument("--reach", type=float, default=0.5,
                    help="fraction of a time step a move takes (default 0.5)")
    ap.add_argument("--name", default="ltlreact_simrobot", help="ROS node name")
    return ap.parse_args(argv)


def _robots(args: argparse.Namespace, spec: Any, rosmap: RosMap) -> list[str]:
    names = list(spec.robots) if args.robots is None else \
        [r.strip() for r in args.robots.split(",") if r.strip()]
    unknown = [r for r in names if r not in spec.robots]
    if unknown or not names:
        raise LtlreactError(f"--robots {args.robots!r}: unknown robot(s) {', '.join(unknown)}",
                            hint=f"the spec's robots are {', '.join(spec.robots)}")
    for r in names:
        t = rosmap.robots[r].type or "geometry_msgs/msg/PoseStamped"
        if t not in POSE_TYPES:
            raise LtlreactError(f"robot {r!r}: a simulated robot cannot publish {t}",
                                hint=f"use one of {', '.join(sorted(POSE_TYPES))} in the map")
    if not (args.rate > 0 and math.isfinite(args.rate)) or not 0 <= args.reach <= 1:
        raise LtlreactError(f"--rate {args.rate} / --reach {args.reach} is invalid",
                            hint="pass a rate > 0 and a reach in [0, 1]")
    return names


def run(args: argparse.Namespace) -> int:
    """Run the simulated robots until a signal or a lost master; return the exit code."""
    from ltlreact.problem import problem_from_spec
    from ltlreact.ros.ros1 import init_node, load_ros1, master_online, message_class
    from ltlreact.spec import load_spec

    spec = load_spec(args.spec)
    rosmap = load_map(args.ros_map, spec)
    names = _robots(args, spec, rosmap)
    problem = problem_from_spec(spec)
    ros = load_ros1()
    init_node(ros, args.name)
    rospy, tf, frame = ros.rospy, rosmap.transform, rosmap.node.frame_id
    step = rosmap.time_step
    starts = {r: problem.robots[r].start for r in names}
    bots = {r: SimRobot(r, tf.point(c if isinstance(c, tuple) else (0, 0)), args.reach * step)
            for r, c in starts.items()}     # a grid's cells are tuples (the map refuses graphs)
    stop = threading.Event()
    pubs, subs = {}, []
    for r in names:
        ch = rosmap.robots[r]
        t = ch.type or "geometry_msgs/msg/PoseStamped"
        pubs[r] = (rospy.Publisher(ch.topic, message_class(t), queue_size=10),
                   message_class(t), POSE_TYPES[t])

        def on_path(msg: Any, bot: SimRobot = bots[r]) -> None:
            if msg.poses:
                p = msg.poses[-1].pose.position
                bot.go((p.x, p.y, p.z)[:len(bot.pos)], time.monotonic())
        subs.append(rospy.Subscriber(rosmap.node.waypoints(r, ch), ros.Path, on_path,
                                     queue_size=10))

    def on_signal(signum: int, frame_: Any) -> None:
        stop.set()

    for s in (signal.SIGINT, signal.SIGTERM):
        signal.signal(s, on_signal)
    period, last, last_check = 1.0 / args.rate, 0.0, time.monotonic()
    while not stop.is_set():
        now = time.monotonic()
        due = now - last >= period
        for r, bot in bots.items():
            p, done = bot.at(now)
            if due or done:
                pub, cls, path = pubs[r]
                msg = cls()
                msg.header.frame_id, msg.header.stamp = frame, rospy.Time.now()
                _set(msg, path, p)
                pub.publish(msg)
        if due:
            last = now
        if now - last_check > 1.0:
            last_check = now
            if not master_online(ros, timeout=1.0):
                print("ltlreact.ros.simrobot: the ROS master is gone; stopping", file=sys.stderr)
                break
        stop.wait(min(period, 0.005))
    rospy.signal_shutdown("simrobot stopped")
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``python -m ltlreact.ros.simrobot``; errors are printed without a traceback."""
    args = _parse(argv)
    try:
        return run(args)
    except LtlreactError as exc:
        print(f"ltlreact.ros.simrobot: {exc}", file=sys.stderr)
        return exc.exit_code


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
