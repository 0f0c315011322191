"""``ltlreact ros`` on a real ROS 1 graph: rosmaster, simulated robots, the environment, the node.

Each test starts a ``rosmaster --core`` on a free port of 127.0.0.1 (its
``ROS_HOME`` in ``tmp_path``), the processes it needs, each in its own
process group, and stops every one of them (SIGTERM, then SIGKILL) even when
it fails. The node is the installed ``ltlreact`` command, beside this
Python. Skipped, saying why, without Debian's ROS 1 (``bash
scripts/setup.sh`` installs it as root; docs/ros.md).
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import time
import xmlrpc.client
from collections.abc import Iterator
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
SPEC = ROOT / "examples/surveillance/spec.yaml"
EVENTS = ROOT / "examples/surveillance/events.yaml"
LIVE_MAP = ROOT / "tests/data/ros/surveillance-live.map.yaml"
PLAYER = ROOT / "tests/data/ros/envplayer.py"
BIN = Path(sys.executable).parent
LTLREACT = BIN / "ltlreact"


def _ros_missing() -> str | None:
    """Return why ROS 1 cannot be used here, or None."""
    if shutil.which("rosmaster") is None:
        return "rosmaster is not installed (apt-get install python3-rosmaster; scripts/setup.sh)"
    probe = subprocess.run([sys.executable, "-c", "from ltlreact.ros.ros1 import load_ros1; "
                            "load_ros1()"], capture_output=True, text=True, timeout=60)
    if probe.returncode != 0:
        return f"rospy cannot be imported: {probe.stderr.strip().splitlines()[-1:]}"
    if not LTLREACT.exists():
        return f"the ltlreact command is not installed beside {sys.executable}"
    return None


MISSING = _ros_missing()
pytestmark = pytest.mark.skipif(MISSING is not None, reason=f"ROS 1 not available: {MISSING}")


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


class Graph:
    """A rosmaster and the processes started against it; :meth:`close` stops them all."""

    def __init__(self, tmp: Path) -> None:
        self.tmp = tmp
        self.port = _free_port()
        self.uri = f"http://127.0.0.1:{self.port}"
        self.env = {**os.environ, "ROS_MASTER_URI": self.uri, "ROS_IP": "127.0.0.1",
                    "ROS_HOME": str(tmp / "ros_home"), "PYTHONUNBUFFERED": "1"}
        self.procs: list[tuple[str, subprocess.Popen[bytes]]] = []
        #: Processes the test waited for: their exit is expected.
        self.reaped: set[int] = set()
        self.master = self.start("master", ["rosmaster", "--core", "-p", str(self.port)])
        self.wait_for(lambda: self._state() is not None, "the ROS master to answer")

    def start(self, name: str, cmd: list[str]) -> subprocess.Popen[bytes]:
        self.procs = [(n, p) for n, p in self.procs if n != name or p.poll() is None]
        log = open(self.tmp / f"{name}.log", "wb")  # noqa: SIM115 - closed with the process
        p = subprocess.Popen(cmd, env=self.env, stdout=log, stderr=subprocess.STDOUT,
                             start_new_session=True, cwd=self.tmp)
        log.close()
        self.procs.append((name, p))
        return p

    def log(self, name: str) -> str:
        return (self.tmp / f"{name}.log").read_text(errors="replace")

    def _state(self) -> list[list[list[object]]] | None:
        try:
            code, _, state = xmlrpc.client.ServerProxy(self.uri).getSystemState("/test")
            return state if code == 1 else None
        except OSError:
            return None

    def has(self, kind: int, topic: str, node: str) -> bool:
        """Return whether ``node`` publishes (kind 0) or subscribes (1) ``topic``."""
        state = self._state() or [[], []]
        return any(t == topic and node in nodes for t, nodes in state[kind])  # type: ignore[operator]

    def wait_for(self, cond: object, what: str, timeout: float = 60.0) -> None:
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            if cond():  # type: ignore[operator]
                return
            for name, p in self.procs:
                if p.pid not in self.reaped and p.poll() is not None:
                    pytest.fail(f"{name} exited ({p.returncode}) while waiting for {what}:\n"
                                f"{self.log(name)[-2000:]}")
            time.sleep(0.1)
        pytest.fail(f"timed out waiting for {what}")

    def robots(self) -> None:
        self.start("simrobot", [sys.executable, "-m", "ltlreact.ros.simrobot", str(SPEC),
                                "--map", str(LIVE_MAP), "--rate", "50"])
        self.wait_for(lambda: self.has(0, "/r3/pose", "/ltlreact_simrobot")
                      and self.has(1, "/r3/goals", "/ltlreact_simrobot"), "the robots")

    def wait(self, p: subprocess.Popen[bytes], timeout: float) -> int:
        """Wait for ``p`` to exit (it was meant to); return its exit code."""
        self.reaped.add(p.pid)
        return p.wait(timeout)

    def stop(self, name: str) -> None:
        """Stop the running processes called ``name``."""
        for n, p in self.procs:
            if n == name and p.poll() is None:
                os.killpg(p.pid, signal.SIGTERM)
                self.wait(p, 15)

    def close(self) -> None:
        for _, p in reversed(self.procs):
            if p.poll() is None:
                os.killpg(p.pid, signal.SIGTERM)
        end = time.monotonic() + 10
        for _, p in reversed(self.procs):
            try:
                p.wait(max(0.1, end - time.monotonic()))
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
                p.wait(5)


@pytest.fixture
def graph(tmp_path: Path) -> Iterator[Graph]:
    g = Graph(tmp_path)
    try:
        yield g
    finally:
        g.close()


def _node(graph: Graph, out: Path, *extra: str) -> subprocess.Popen[bytes]:
    return graph.start("node", [str(LTLREACT), "ros", str(SPEC), "--map", str(LIVE_MAP),
                                "--out", str(out), "--json", *extra])


def test_live_surveillance_run_is_satisfied(graph: Graph, tmp_path: Path) -> None:
    graph.start("envplayer", [sys.executable, str(PLAYER), str(SPEC), str(LIVE_MAP), str(EVENTS)])
    graph.wait_for(lambda: graph.has(1, "/ltlreact/status", "/ltlreact_envplayer")
                   and graph.has(0, "/uav/intrusion", "/ltlreact_envplayer"),
                   "the environment player")
    graph.robots()
    out = tmp_path / "run"
    node = _node(graph, out, "--stop-at-lasso", "--lasso-after", "79", "--steps", "1000")
    assert graph.wait(node, 240) == 0, graph.log("node")
    summary = json.loads(graph.log("node").strip().splitlines()[-1])
    assert summary["stop"] == "lasso" and summary["lasso"] is not None
    trace = out / "trace.jsonl"
    steps = [json.loads(x) for x in trace.read_text().splitlines()[1:-1]]
    # the events went through the sensor topics: the intruder was seen and followed, b3 ran low
    assert any(s["sensors"]["intrusion"] and s["locations"]["intrusion"] == [0, 10]
               for s in steps)
    assert any(s["locations"]["intrusion"] == [0, 9] for s in steps)
    assert any(not s["sensors"]["b3"] for s in steps) and steps[-1]["sensors"]["b3"]
    plans = [json.loads(x) for x in (out / "planning.jsonl").read_text().splitlines()]
    assert any("phi3" in p["active"] for p in plans)
    mon = subprocess.run([str(LTLREACT), "monitor", str(trace), "--spec", str(SPEC), "--json"],
                         capture_output=True, text=True, timeout=120)
    assert mon.returncode == 0, mon.stdout + mon.stderr
    report = json.loads(mon.stdout)
    assert report["verdict"] == "satisfied" and report["lasso_kind"] == "joint"
    assert report["safety_ok"] is True and report["environment"] == []


def test_sigint_and_a_lost_master_stop_the_node_with_the_trace_kept(graph: Graph,
                                                                     tmp_path: Path) -> None:
    graph.robots()
    out = tmp_path / "signal"
    node = _node(graph, out)
    graph.wait_for(lambda: graph.has(0, "/ltlreact/status", "/ltlreact"), "the node")
    for topic in ("/r1/waypoints", "/r2/waypoints", "/r3/goals", "/ltlreact/plans/omega1",
                  "/ltlreact/plans/omega2"):
        assert graph.has(0, topic, "/ltlreact"), topic
    for topic in ("/r1/pose", "/r2/pose", "/r3/pose", "/uav/intrusion", "/r1/battery_ok",
                  "/uav/intruder_position"):
        assert graph.has(1, topic, "/ltlreact"), topic
    time.sleep(1.5)
    os.killpg(node.pid, signal.SIGINT)
    assert graph.wait(node, 30) == 0, graph.log("node")
    summary = json.loads(graph.log("node").strip().splitlines()[-1])
    lines = (out / "trace.jsonl").read_text().splitlines()
    assert summary["stop"] == "signal" and len(lines) == summary["steps"] + 1 >= 3
    # the master dies under a running node: it stops by itself, exit 1, the trace written
    graph.stop("simrobot")
    graph.robots()                  # back on their start cells
    out = tmp_path / "lost"
    node = _node(graph, out)
    graph.wait_for(lambda: graph.has(0, "/ltlreact/status", "/ltlreact"), "the node")
    time.sleep(1.0)
    os.killpg(graph.master.pid, signal.SIGKILL)
    graph.wait(graph.master, 10)
    assert graph.wait(node, 30) == 1, graph.log("node")
    summary = json.loads(graph.log("node").strip().splitlines()[-1])
    assert summary["stop"] == "master-lost"
    assert len((out / "trace.jsonl").read_text().splitlines()) == summary["steps"] + 1 >= 3


def test_the_launch_file_resolves_both_nodes(tmp_path: Path) -> None:
    launch = ROOT / "ltlreact/ros/launch"
    env = {**os.environ, "ROS_PACKAGE_PATH": str(launch), "ROS_HOME": str(tmp_path)}
    argv = ["roslaunch", "--args", "", "ltlreact_ros", "surveillance.launch", f"spec:={SPEC}",
            f"map:={LIVE_MAP}", f"out:={tmp_path / 'run'}", "node_args:=--steps 5"]
    lines = {}
    for node in ("/ltlreact", "/ltlreact_simrobot"):
        argv[2] = node
        p = subprocess.run(argv, env=env, capture_output=True, text=True, timeout=60)
        assert p.returncode == 0, p.stdout + p.stderr
        lines[node] = p.stdout
    assert f"{launch}/bin/ltlreact_node {SPEC} --map {LIVE_MAP} --out {tmp_path / 'run'} " \
           "--policy wait --steps 5 __name:=ltlreact" in lines["/ltlreact"]
    assert f"{launch}/bin/ltlreact_simrobot {SPEC} --map {LIVE_MAP}" in lines["/ltlreact_simrobot"]
    assert os.access(launch / "bin/ltlreact_node", os.X_OK)


def test_no_master_is_a_clear_input_error(tmp_path: Path) -> None:
    env = {**os.environ, "ROS_MASTER_URI": f"http://127.0.0.1:{_free_port()}",
           "ROS_IP": "127.0.0.1", "ROS_HOME": str(tmp_path)}
    p = subprocess.run([str(LTLREACT), "ros", str(SPEC), "--map", str(LIVE_MAP), "--out",
                        str(tmp_path / "run")], env=env, capture_output=True, text=True,
                       timeout=120)
    assert p.returncode == 2, p.stdout + p.stderr
    assert "ltlreact: no ROS master answers at ROS_MASTER_URI=http://127.0.0.1:" in p.stderr
    assert "hint: start one (`roscore`, or `rosmaster --core -p PORT`)" in p.stderr
    assert "Traceback" not in p.stderr
