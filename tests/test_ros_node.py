"""The live node's ROS-free parts: the real-time loop on a fake clock, map checks, stops.

The fake bridge plays the simulator's environment (:class:`ltlreact.sim.Environment`)
and robots that reach their cell at once, so the node's trace must be the
simulator's, step for step, with the same lasso.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from ltlreact.errors import LtlreactError, SpecErrors
from ltlreact.manager import InProcessPlanner
from ltlreact.problem import problem_from_spec
from ltlreact.ros.mapfile import load_map, parse_map
from ltlreact.ros.node import (
    Controller,
    FakeClock,
    Latest,
    NodeConfig,
    RealTimeLoop,
    StepOutput,
)
from ltlreact.sim import Environment, LoopConfig, load_schedule, simulate
from ltlreact.spec import load_spec

ROOT = Path(__file__).resolve().parent.parent
SPEC = ROOT / "examples/surveillance/spec.yaml"
EVENTS = ROOT / "examples/surveillance/events.yaml"
MAP = ROOT / "tests/data/ros/surveillance.map.yaml"


class FakeBridge:
    """Robots that reach their next cell at once; sensors from the simulator's environment."""

    def __init__(self, problem: Any, rosmap: Any, latest: Latest, clock: FakeClock,
                 schedule: Any, *, stop_after: int | None = None, lag: dict[str, int] | None = None,
                 move: bool = True) -> None:
        self.problem, self.rosmap, self.latest, self.clock = problem, rosmap, latest, clock
        self.schedule, self.stop_after, self.lag, self.move = schedule, stop_after, lag or {}, move
        self.env = Environment(problem)
        self.published: list[StepOutput] = []
        self.env.begin(0)
        self._apply(0)
        for r, ts in problem.robots.items():
            latest.put_pose(r, rosmap.transform.point(ts.start))

    def _apply(self, t: int) -> None:
        for ev in self.schedule.at(t):
            self.env.apply(t, ev)
        for s, v in self.env.values.items():
            self.latest.put_sensor(s, v)
        for s, c in self.env.locations.items():
            if c is not None:
                self.latest.put_location(s, self.rosmap.transform.point(c), self.clock.now())

    def publish(self, out: StepOutput, time_s: float, time_step: float) -> None:
        self.published.append(out)
        if self.move:
            for r, c in out.next.items():
                if out.t + 1 != self.lag.get(r):
                    self.latest.put_pose(r, self.rosmap.transform.point(c))
        self.env.respond(out.t, out.here)
        self.env.begin(out.t + 1)
        self._apply(out.t + 1)

    def stop_reason(self) -> str | None:
        if self.stop_after is not None and len(self.published) >= self.stop_after:
            return "signal"
        return None


def _map(spec: Any) -> Any:
    """Return the surveillance map, its location valid 1.5 steps (it is published once a step)."""
    text = MAP.read_text().replace("{topic: /uav/intruder_position}",
                                   "{topic: /uav/intruder_position, timeout: 1.5}")
    return parse_map(text, spec, file=str(MAP))


def _loop(config: NodeConfig, **bridge: Any) -> tuple[RealTimeLoop, FakeBridge, FakeClock]:
    spec = load_spec(SPEC)
    problem = problem_from_spec(spec)
    rosmap = _map(spec)
    clock = FakeClock(1000.0)
    latest = Latest(problem, rosmap, tuple(spec.workspace.grid.size))
    fake = FakeBridge(problem, rosmap, latest, clock, load_schedule(EVENTS, spec), **bridge)
    controller = Controller(problem, InProcessPlanner(problem), config)
    return RealTimeLoop(problem, rosmap, controller, latest, fake, clock, config), fake, clock


@pytest.mark.parametrize("policy", ["wait", "preempt"])
def test_node_trace_is_the_simulators(policy: str) -> None:
    loop, fake, clock = _loop(NodeConfig(policy=policy, stop_at_lasso=True, lasso_after=79,
                                          steps=1000))
    run = loop.run()
    spec = load_spec(SPEC)
    sim = simulate(spec, load_schedule(EVENTS, spec),
                   LoopConfig(policy=policy, product_lasso=False, workers=0, max_steps=5000))
    records = run.trace_records()
    assert run.stop == "lasso"
    assert records[-1] == {"type": "lasso", "loop_start": sim.loop_start}
    assert records[1:-1] == sim.trace
    # one time step per step on the fake clock (planning takes no fake time)
    assert clock.now() == pytest.approx(1000.0 + len(sim.trace) * 1.0)
    assert [p["step"] for p in run.planning] == [p["step"] for p in sim.planning]


def test_stop_by_signal_keeps_a_finite_trace_or_the_lasso() -> None:
    loop, fake, _ = _loop(NodeConfig(steps=100), stop_after=30)
    run = loop.run()
    recs = run.trace_records()
    assert run.stop == "signal" and len(recs) == 31 and recs[-1]["type"] == "step"
    # stopped while on the loop: the lasso is kept (the last step repeats an earlier one)
    loop, fake, _ = _loop(NodeConfig(lasso_after=79, steps=1000), stop_after=330)
    run = loop.run()
    recs = run.trace_records()
    assert run.stop == "signal" and recs[-1]["type"] == "lasso"
    assert len(recs) - 2 <= 330 and recs[-1]["loop_start"] >= 79


def test_steps_limit_and_checkpoint(tmp_path: Path) -> None:
    spec = load_spec(SPEC)
    loop, _, _ = _loop(NodeConfig(steps=12, checkpoint_every=5))
    loop.out = tmp_path / "run"
    run = loop.run()
    assert run.stop == "steps" and len(run.steps) == 12
    assert (tmp_path / "run" / "trace.jsonl").read_text().count("\n") == 1 + 10
    run.write(tmp_path / "run")
    lines = (tmp_path / "run" / "trace.jsonl").read_text().splitlines()
    assert len(lines) == 13 and '"source": "ros-node"' in lines[0]
    assert spec.sha256 in lines[0]


def test_a_robot_that_does_not_arrive_is_a_located_fault() -> None:
    loop, fake, clock = _loop(NodeConfig(steps=100), lag={"r2": 3})
    run = loop.run()
    assert run.stop == "fault" and len(run.steps) == 3
    assert "robot 'r2' is on cell [6, 1], not on its cell [6, 2]" in (run.message or "")
    assert "5 s after step 3's time" in (run.message or "")
    assert "/r2/waypoints" in (run.message or "")


def test_no_pose_at_start_is_a_fault() -> None:
    spec = load_spec(SPEC)
    problem = problem_from_spec(spec)
    rosmap = load_map(MAP, spec)
    clock = FakeClock(0.0)
    latest = Latest(problem, rosmap, tuple(spec.workspace.grid.size))
    latest.put_pose("r1", (100.0, 100.0))
    fake = FakeBridge.__new__(FakeBridge)
    fake.published, fake.stop_after = [], None
    cfg = NodeConfig()
    loop = RealTimeLoop(problem, rosmap, Controller(problem, InProcessPlanner(problem), cfg),
                        latest, fake, clock, cfg)
    run = loop.run()
    assert run.stop == "fault" and run.steps == []
    assert "robot 'r1' is at world (100.000, 100.000), outside the workspace" in run.message
    assert "robot 'r2' is without a pose on /r2/pose" in run.message
    assert "after its start's time" in run.message
    assert clock.now() == pytest.approx(5.0, abs=0.01)


def test_latest_samples_locations_with_their_timeout() -> None:
    spec = load_spec(SPEC)
    problem = problem_from_spec(spec)
    rosmap = load_map(MAP, spec)
    latest = Latest(problem, rosmap, (11, 11))
    assert latest.sample(0.0).values == dict(problem.sensors)
    latest.put_location("intrusion", rosmap.transform.point((0, 10)), 5.0)
    latest.put_sensor("intrusion", True)
    assert latest.sample(5.5).locations == {"intrusion": (0, 10)}
    assert latest.sample(6.0).locations == {"intrusion": None}   # timeout 1.0 s (time_step)
    assert latest.sample(5.5).values["intrusion"] is True


MAP_TEXT = """\
version: 1
time_step: 0.1
transform: {origin: [0, 0], resolution: 1.0}
robots:
  r1: {topic: /r1/pose, waypoints: /r1/goals}
  r2: {topic: /r2/pose}
  r3: {topic: /r3/pose}
sensors: {b1: {topic: /b1}, b2: {topic: /b2}, b3: {topic: /b3}, intrusion: {topic: /i}}
locations: {intrusion: {topic: /i/pose}}
"""


def test_map_node_section_defaults_and_overrides() -> None:
    spec = load_spec(SPEC)
    m = parse_map(MAP_TEXT, spec, file="m.yaml")
    assert m.node.waypoints("r1", m.robots["r1"]) == "/r1/goals"
    assert m.node.waypoints("r2", m.robots["r2"]) == "/r2/waypoints"
    assert (m.node.status, m.node.plans, m.node.frame_id, m.node.arrival_timeout) == \
        ("/ltlreact/status", "/ltlreact/plans", "map", 5.0)
    m = parse_map(MAP_TEXT + "node: {status: /s, plans: /p, frame_id: world, "
                             "arrival_timeout: 0.5}\n", spec, file="m.yaml")
    assert (m.node.status, m.node.plans, m.node.frame_id, m.node.arrival_timeout) == \
        ("/s", "/p", "world", 0.5)


def test_map_node_section_errors_are_located() -> None:
    spec = load_spec(SPEC)
    bad = MAP_TEXT.replace("waypoints: /r1/goals", "waypoints: goals") + \
        "node: {status: 'no topic', arrival_timeout: -1, frame_id: '9 x', topics: 1}\n"
    with pytest.raises(SpecErrors) as exc:
        parse_map(bad, spec, file="m.yaml")
    text = str(exc.value)
    assert "m.yaml:5:36: robots.r1.waypoints: needs a topic name starting with '/'" in text
    assert "m.yaml:10:16: node.status: needs a topic name starting with '/'" in text
    assert "node.arrival_timeout: must be > 0, not -1" in text
    assert "node.frame_id: frame_id must be a frame name" in text
    assert "node.topics: unknown key 'topics'" in text


def test_node_config_is_checked() -> None:
    with pytest.raises(LtlreactError, match="policy='later' is invalid"):
        NodeConfig(policy="later")
    with pytest.raises(LtlreactError, match="steps=0 is invalid"):
        NodeConfig(steps=0)
    with pytest.raises(LtlreactError, match="lasso_after=-1 is invalid"):
        NodeConfig(lasso_after=-1)
    with pytest.raises(LtlreactError, match="engine='slow' is invalid"):
        NodeConfig(engine="slow")


def test_without_rospy_the_error_names_the_apt_packages(monkeypatch: pytest.MonkeyPatch) -> None:
    from ltlreact.ros import ros1

    def missing() -> None:
        raise ImportError("No module named 'rospy'")

    monkeypatch.setattr(ros1, "_import", missing)
    monkeypatch.setattr(ros1, "DEBIAN_DIST", "/nonexistent/dist-packages")
    with pytest.raises(ros1.RosMissing) as exc:
        ros1.load_ros1()
    text = str(exc.value)
    assert "ROS 1 is not installed for this Python (No module named 'rospy')" in text
    assert "apt-get install python3-rospy python3-rosmaster python3-roslaunch " \
           "python3-geometry-msgs python3-nav-msgs python3-std-msgs" in text
    assert exc.value.exit_code == 2


def test_a_topic_type_without_a_known_field_is_refused() -> None:
    from ltlreact.ros.mapfile import Channel
    from ltlreact.ros.ros1 import _channel_type

    assert _channel_type("robot", "r2", Channel("/r2/odom", type="nav_msgs/msg/Odometry")) == \
        ("nav_msgs/msg/Odometry", "pose.pose.position")
    assert _channel_type("sensor", "b1", Channel("/b1")) == ("std_msgs/msg/Bool", "data")
    assert _channel_type("sensor", "b1", Channel("/b1", field="ok", type="my_msgs/msg/Battery")) \
        == ("my_msgs/msg/Battery", "ok")
    with pytest.raises(LtlreactError, match=r"topic /i: the map gives no field of "
                                            r"std_msgs/msg/String for the sensor 'intrusion'"):
        _channel_type("sensor", "intrusion", Channel("/i", type="std_msgs/msg/String"))


def test_ros_verb_without_rospy_is_exit_2(monkeypatch: pytest.MonkeyPatch, tmp_path: Path,
                                          capsys: pytest.CaptureFixture[str]) -> None:
    from ltlreact.cli.main import main
    from ltlreact.ros import ros1

    def missing() -> None:
        raise ImportError("No module named 'rospy'")

    monkeypatch.setattr(ros1, "_import", missing)
    monkeypatch.setattr(ros1, "DEBIAN_DIST", str(tmp_path / "none"))
    live = ROOT / "tests/data/ros/surveillance-live.map.yaml"
    assert main(["ros", str(SPEC), "--map", str(live), "--out", str(tmp_path / "run")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("ltlreact: ROS 1 is not installed for this Python")
    assert "hint: install Debian's ROS 1: `apt-get install python3-rospy" in err


def test_simulated_robot_moves_in_a_straight_line_and_arrives() -> None:
    from ltlreact.ros.simrobot import SimRobot

    bot = SimRobot("r1", (0.0, 0.0, 0.0), reach_s=0.5)
    assert bot.at(10.0) == ((0.0, 0.0, 0.0), False)
    bot.go((1.0, 2.0, 0.0), 10.0)
    assert bot.at(10.25) == ((0.5, 1.0, 0.0), False)
    assert bot.at(10.5) == ((1.0, 2.0, 0.0), True)      # arrived: reported once
    assert bot.at(11.0) == ((1.0, 2.0, 0.0), False)
    bot.go((1.0, 3.0, 0.0), 11.0)
    bot.go((0.0, 2.0, 0.0), 11.25)                      # a new waypoint from mid-way
    assert bot.at(11.5)[0] == pytest.approx((0.5, 2.25, 0.0))
