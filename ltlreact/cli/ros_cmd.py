"""``ltlreact ros SPEC --map MAP --out DIR``: the manager as a ROS 1 node (docs/ros.md).

Subscribes to the map file's pose, sensor and location topics, runs the
manager (Algorithm 1) and the dispatcher in real time, one step per the
map's ``time_step``, publishes every robot's waypoints (``nav_msgs/Path``),
each group's plan and the step's status (``std_msgs/String``, JSON), and
records the run in ``DIR``: ``trace.jsonl`` (the monitor's format,
docs/trace-format.md; ``ltlreact monitor DIR/trace.jsonl --spec SPEC``
checks it), ``planning.jsonl`` and ``events.jsonl``, written atomically
every 50 steps and when the node stops.

It stops on SIGINT or SIGTERM, after ``--steps``, at the lasso with
``--stop-at-lasso``, or when the ROS master stops answering. Exit codes
(docs/cli.md): 0 stopped by a signal, ``--steps`` or the lasso; 1 a robot
did not reach its cell in time, the ROS master was lost, or ROS shut the
node down (another node took its name; the run so far is recorded either
way); 2 bad input (spec, map file, ROS not installed, no
ROS master). ``--json`` prints the run's summary as one object.
"""

from __future__ import annotations

import argparse
import json
from typing import Any

from ltlreact.manager import POLICIES

__all__ = ["HELP", "add_arguments", "run"]

HELP = "run the manager and dispatcher as a ROS 1 node on live topics, recording a trace"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add ``ros``'s arguments to ``parser``."""
    parser.add_argument("spec", metavar="SPEC", help="spec file (docs/spec-format.md)")
    parser.add_argument("--map", required=True, dest="ros_map", metavar="MAP",
                        help="map file: topics, transform, time step, the node's topics "
                             "(docs/ros.md)")
    parser.add_argument("--out", required=True, metavar="DIR",
                        help="run directory to write (trace.jsonl, planning.jsonl, "
                             "events.jsonl)")
    parser.add_argument("--policy", choices=POLICIES, default="wait",
                        help="re-planning policy (default wait, the paper's)")
    parser.add_argument("--engine", choices=("exact", "fast"), default="fast",
                        help="planner engine (default fast)")
    parser.add_argument("--latency", type=int, default=1, dest="plan_latency",
                        help="steps from a planning request to its plan's use (default 1)")
    parser.add_argument("--workers", type=int, default=0,
                        help="planner worker processes (default 0: plan in the node's process)")
    parser.add_argument("--steps", type=int, default=None,
                        help="stop after this many steps (default: run until SIGINT/SIGTERM)")
    parser.add_argument("--stop-at-lasso", action="store_true",
                        help="stop as soon as the run closes a lasso (its state repeats with "
                             "the sensors unchanged)")
    parser.add_argument("--lasso-after", type=int, default=0, metavar="STEP",
                        help="close no lasso before this step (e.g. after the last planned "
                             "event; default 0)")
    parser.add_argument("--name", default="ltlreact", help="ROS node name (default ltlreact)")
    parser.add_argument("--json", action="store_true", help="print the run's summary as JSON")


def _backend(problem: Any, workers: int) -> Any:
    from ltlreact.errors import LtlreactError
    from ltlreact.manager import InProcessPlanner, WorkerPool

    if workers < 0:
        raise LtlreactError(f"--workers {workers} is invalid", hint="pass 0 or more")
    if workers == 0:
        return InProcessPlanner(problem)
    return WorkerPool(problem, None, workers=workers, groups=[g.name for g in problem.groups])


def run(args: argparse.Namespace) -> int:
    """Run the node; return the exit code."""
    from ltlreact.fileio import check_output_dir
    from ltlreact.problem import problem_from_spec
    from ltlreact.ros.mapfile import load_map
    from ltlreact.ros.node import Controller, Latest, NodeConfig, RealTimeLoop, WallClock
    from ltlreact.ros.ros1 import load_ros1, run_node
    from ltlreact.spec import load_spec

    spec = load_spec(args.spec)
    rosmap = load_map(args.ros_map, spec)
    config = NodeConfig(policy=args.policy, engine=args.engine, plan_latency=args.plan_latency,
                        steps=args.steps, stop_at_lasso=args.stop_at_lasso,
                        lasso_after=args.lasso_after)
    out = check_output_dir(args.out)
    ros = load_ros1()
    problem = problem_from_spec(spec)
    grid = spec.workspace.grid
    size = tuple(grid.size) if grid is not None else ()
    clock = WallClock()
    latest = Latest(problem, rosmap, size)
    backend = _backend(problem, args.workers)
    groups = {g.name: tuple(g.robots) for g in problem.groups}
    loop: list[RealTimeLoop] = []

    def make(bridge: Any) -> RealTimeLoop:
        lp = RealTimeLoop(problem, rosmap, Controller(problem, backend, config), latest, bridge,
                          clock, config, header={"ros": "ROS 1", "node": args.name}, out=out)
        loop.append(lp)
        return lp

    try:
        record = run_node(ros, make, rosmap, latest, clock, groups, name=args.name)
    finally:
        backend.close()
        if loop:
            loop[0].run_.stop = loop[0].run_.stop or "error"
            loop[0].run_.write(out)
    info = {"out": str(out), **record.summary()}
    if args.json:
        print(json.dumps(info))
    else:
        kind = (f"a lasso (loop from step {info['lasso']})" if info["lasso"] is not None
                else "finite (the monitor will say inconclusive)")
        print(f"ltlreact ros: stopped ({record.stop}); wrote {out}/trace.jsonl: "
              f"{info['steps']} steps, {kind}; {info['plans']} plans, "
              f"{info['late_steps']} late steps")
        if record.message:
            print(f"ltlreact ros: {record.message}")
    return 1 if record.stop in ("fault", "master-lost", "ros-shutdown") else 0
