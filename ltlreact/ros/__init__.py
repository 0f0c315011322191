"""ROS bags -> traces: the map file, reading and sampling bags, and the conversion.

Public API (docs/ros.md):

- :func:`load_map` / :func:`parse_map` (:mod:`ltlreact.ros.mapfile`): the
  map file (topics of the robots' poses, the sensors and the located
  sensors' locations; the world-to-cell transform; the time step), checked
  with located errors;
- :func:`read_bag` and :func:`sample` (:mod:`ltlreact.ros.bag`): a ROS 1 or
  ROS 2 (sqlite3, MCAP) bag read with ``rosbags``, no ROS installation,
  sampled per time step; every bad bag is a :class:`BagError` (exit 2);
- :func:`bag_to_trace` / :func:`import_bag` (:mod:`ltlreact.ros.convert`):
  the monitor's trace (docs/trace-format.md), finite or a lasso;
- :func:`trace_messages` / :func:`write_bag` (:mod:`ltlreact.ros.export`):
  a trace written as a bag, for round trips and for trying a map file.

``rosbags`` is imported only inside the functions that read or write a bag.

The manager as a ROS 1 node (``ltlreact ros``, docs/ros.md, "The node"),
in modules of their own (not imported here):

- :mod:`ltlreact.ros.node`: the ROS-free real-time loop: the manager and
  dispatcher of the simulator (:class:`~ltlreact.manager.Manager`,
  :class:`~ltlreact.dispatcher.Dispatcher`) stepped on a clock from sampled
  topics, the trace, the lasso; a ``Bridge`` protocol for the middleware;
- :mod:`ltlreact.ros.ros1`: the ROS 1 bridge, the only module that imports
  ``rospy`` (a ROS 2 adapter would sit beside it);
- :mod:`ltlreact.ros.simrobot`: simulated robots that follow the waypoints;
- ``launch/``: ``surveillance.launch`` in the ``ltlreact_ros`` ROS package.

May import: ``ltlreact.errors``, ``ltlreact.fileio``, ``ltlreact.ts``,
``ltlreact.spec``, ``ltlreact.problem``, ``ltlreact.dispatcher`` and
``ltlreact.manager``; nothing above (sim, cli), and never ``monitors``: the
monitor is handed a trace file.
"""

from __future__ import annotations

from ltlreact.ros.bag import BagError, Series, read_bag, sample
from ltlreact.ros.convert import bag_to_trace, import_bag, trace_text
from ltlreact.ros.export import BAG_KINDS, Message, trace_messages, unroll, write_bag
from ltlreact.ros.mapfile import Channel, RosMap, Transform, load_map, parse_map

__all__ = [
    "BAG_KINDS",
    "BagError",
    "Channel",
    "Message",
    "RosMap",
    "Series",
    "Transform",
    "bag_to_trace",
    "import_bag",
    "load_map",
    "parse_map",
    "read_bag",
    "sample",
    "trace_messages",
    "trace_text",
    "unroll",
    "write_bag",
]
