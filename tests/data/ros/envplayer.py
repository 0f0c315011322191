"""The simulator's environment as a ROS 1 node, for tests/test_ros_live.py.

``python tests/data/ros/envplayer.py SPEC MAP EVENTS`` plays an event file on
the map's sensor and location topics in step with ``ltlreact ros``: on the
node's status of step ``t`` (its robots' cells) it advances the pending
responses (:meth:`ltlreact.sim.Environment.respond`), returns completed ones
to normal, applies the events of step ``t + 1`` and publishes every sensor
(``std_msgs/Bool``, latched) and every known location
(``geometry_msgs/PointStamped``), exactly the order of one step of the
simulator (docs/closed-loop.md). It lives with the tests because the ``ros``
box may not import ``sim`` (CONTRIBUTING.md, layers).
"""

from __future__ import annotations

import json
import signal
import sys
import threading

from ltlreact.problem import problem_from_spec
from ltlreact.ros.mapfile import load_map
from ltlreact.ros.ros1 import init_node, load_ros1, master_online, message_class
from ltlreact.sim import Environment, load_schedule
from ltlreact.spec import load_spec


def main(spec_path: str, map_path: str, events_path: str) -> int:
    spec = load_spec(spec_path)
    problem = problem_from_spec(spec)
    rosmap = load_map(map_path, spec)
    schedule = load_schedule(events_path, spec)
    ros = load_ros1()
    init_node(ros, "ltlreact_envplayer")
    rospy = ros.rospy
    point = message_class("geometry_msgs/msg/PointStamped")
    sensors = {s: rospy.Publisher(ch.topic, ros.Bool, queue_size=10, latch=True)
               for s, ch in rosmap.sensors.items()}
    locs = {s: rospy.Publisher(ch.topic, point, queue_size=10, latch=True)
            for s, ch in rosmap.locations.items()}
    env = Environment(problem)
    lock = threading.Lock()

    def publish() -> None:
        for s, pub in sensors.items():
            pub.publish(ros.Bool(data=bool(env.values[s])))
        for s, pub in locs.items():
            c = env.locations.get(s)
            if c is not None:
                msg = point()
                msg.header.frame_id, msg.header.stamp = rosmap.node.frame_id, rospy.Time.now()
                p = rosmap.transform.point(c)
                msg.point.x, msg.point.y = p[0], p[1]
                pub.publish(msg)

    def apply(t: int) -> None:
        env.begin(t)
        for ev in schedule.at(t):
            env.apply(t, ev)
        publish()

    def on_status(msg: object) -> None:
        st = json.loads(msg.data)  # type: ignore[attr-defined]
        t = int(st["step"])
        with lock:
            env.respond(t, {r: tuple(c) for r, c in st["robots"].items()})
            apply(t + 1)

    with lock:
        apply(0)
    rospy.Subscriber(rosmap.node.status, ros.String, on_status, queue_size=100)
    stop = threading.Event()
    for s in (signal.SIGINT, signal.SIGTERM):
        signal.signal(s, lambda *_: stop.set())
    while not stop.wait(1.0):
        if not master_online(ros):
            break
    rospy.signal_shutdown("envplayer stopped")
    return 0


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:4]))
