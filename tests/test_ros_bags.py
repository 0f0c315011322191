"""Bags to traces (issue 18, part 1): round trips, noise, bad bags, map file errors.

A simulated run of each case study is written to a ROS 1 bag and to ROS 2
bags (MCAP, sqlite3) with ``rosbags``' writers, imported back with the
map files of tests/data/ros/, and must give the same trace (a product lasso
compared in its unrolled, joint form: the same infinite word) and the same
monitor verdict. Noisy recordings (poses between cells, several, duplicate
and missing messages per step, clock jitter) must import to the same
trace; every class of bad bag is exit 2 with the bag, topic, time and a
hint, never a traceback.
"""

from __future__ import annotations

import json
import random
from pathlib import Path
from typing import Any

import pytest

from ltlreact.cli.main import main
from ltlreact.errors import SpecErrors
from ltlreact.ros import (
    BagError,
    Message,
    Transform,
    bag_to_trace,
    load_map,
    parse_map,
    trace_messages,
    unroll,
    write_bag,
)
from ltlreact.sim import LoopConfig, load_schedule, simulate
from ltlreact.spec import load_spec
from monitors.check import check_files

ROOT = Path(__file__).resolve().parent.parent
DATA = ROOT / "tests" / "data" / "ros"
EXAMPLES = ("surveillance", "warehouse")


def _spec_path(name: str) -> str:
    return str(ROOT / "examples" / name / "spec.yaml")


def _map_path(name: str) -> str:
    return str(DATA / f"{name}.map.yaml")


@pytest.fixture(scope="module")
def runs(tmp_path_factory: pytest.TempPathFactory) -> dict[str, tuple[Any, list[dict[str, Any]],
                                                                     Path]]:
    """Each example's spec, simulated trace records (a lasso) and trace file."""
    out = {}
    for name in EXAMPLES:
        spec = load_spec(_spec_path(name))
        events = load_schedule(spec.events_path, spec) if spec.events_path else []
        res = simulate(spec, events, LoopConfig(steps=400, workers=0))
        assert res.loop_start is not None
        d = tmp_path_factory.mktemp(f"sim-{name}")
        res.write(d)
        records = [json.loads(line) for line in (d / "trace.jsonl").read_text().splitlines()]
        out[name] = (spec, records, d / "trace.jsonl")
    return out


def _bag_path(tmp: Path, kind: str) -> Path:
    return tmp / ("run.bag" if kind == "rosbag1" else f"run-{kind}")


def _body(records: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """The steps and the lasso record (the header's extra keys differ by writer)."""
    return records[1:]


def _write_trace(path: Path, records: list[dict[str, Any]]) -> Path:
    path.write_text("".join(json.dumps(r) + "\n" for r in records))
    return path


# --- round trips ------------------------------------------------------------------------


@pytest.mark.parametrize("kind", ["rosbag1", "mcap", "sqlite3"])
@pytest.mark.parametrize("name", EXAMPLES)
def test_round_trip_gives_the_same_trace_and_verdict(runs: Any, tmp_path: Path, name: str,
                                                     kind: str) -> None:
    spec, records, trace = runs[name]
    rosmap = load_map(_map_path(name), spec)
    bag = write_bag(_bag_path(tmp_path, kind), trace_messages(records, rosmap), kind)
    got = bag_to_trace(bag, spec, rosmap)
    assert _body(got) == _body(unroll(records))
    assert got[-1]["type"] == "lasso"
    out = _write_trace(tmp_path / "imported.jsonl", got)
    want, have = check_files(trace, _spec_path(name)), check_files(out, _spec_path(name))
    assert have.verdict == want.verdict == "satisfied"
    assert have.exit_code == want.exit_code == 0
    assert [q.verdict for q in have.queries] == [q.verdict for q in want.queries]
    assert have.safety == want.safety == ()


@pytest.mark.parametrize("kind", ["rosbag1", "mcap"])
def test_odometry_poses_round_trip(runs: Any, tmp_path: Path, kind: str) -> None:
    spec, records, _ = runs["warehouse"]
    rosmap = load_map(_map_path("warehouse"), spec)
    msgs = trace_messages(records, rosmap, pose_type="nav_msgs/msg/Odometry")
    bag = write_bag(_bag_path(tmp_path, kind), msgs, kind)
    assert _body(bag_to_trace(bag, spec, rosmap)) == _body(unroll(records))
    text = Path(_map_path("warehouse")).read_text().replace(
        "r2: {topic: /r2/pose}", "r2: {topic: /r2/pose, field: pose.pose.position}")
    assert _body(bag_to_trace(bag, spec, parse_map(text, spec))) == _body(unroll(records))


def test_an_absent_location_topic_is_never_located(runs: Any, tmp_path: Path,
                                                   capsys: pytest.CaptureFixture[str]) -> None:
    spec, records, _ = runs["surveillance"]
    rosmap = load_map(_map_path("surveillance"), spec)
    first = records[:21]
    assert all(r["locations"]["intrusion"] is None for r in first[1:])
    bag = write_bag(tmp_path / "a.bag", trace_messages(first, rosmap), "rosbag1")
    assert main(_import_args(bag, "surveillance", tmp_path / "t.jsonl")) == 0
    assert "/uav/intruder_position (the location of 'intrusion') is not in the bag" in \
        capsys.readouterr().err


def test_import_bag_and_monitor_bag_on_the_command_line(runs: Any, tmp_path: Path,
                                                        capsys: pytest.CaptureFixture[str]
                                                        ) -> None:
    spec, records, _ = runs["warehouse"]
    rosmap = load_map(_map_path("warehouse"), spec)
    bag = write_bag(tmp_path / "wh.bag", trace_messages(records, rosmap), "rosbag1")
    out = tmp_path / "trace.jsonl"
    assert main(["import-bag", str(bag), "--spec", _spec_path("warehouse"), "--map",
                 _map_path("warehouse"), "--out", str(out), "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["lasso"] == records[-1]["loop_start"] and info["steps"] == len(records) - 2
    assert main(["monitor", str(out), "--spec", _spec_path("warehouse")]) == 0
    assert "SATISFIED" in capsys.readouterr().out
    kept = tmp_path / "kept.jsonl"
    assert main(["monitor", "--bag", str(bag), "--map", _map_path("warehouse"), "--spec",
                 _spec_path("warehouse"), "--trace-out", str(kept)]) == 0
    assert "SATISFIED" in capsys.readouterr().out
    assert kept.read_text() == out.read_text()


def test_a_recording_that_does_not_return_is_finite_and_inconclusive(
        runs: Any, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    spec, records, _ = runs["surveillance"]
    rosmap = load_map(_map_path("surveillance"), spec)
    steps = records[1:-1]
    # the first cut after step 30 whose last state is new: the robots are on the way
    n = next(k for k in range(31, len(steps)) if all(
        (s["robots"], s["sensors"], s["locations"]) != (steps[k - 1]["robots"],
                                                         steps[k - 1]["sensors"],
                                                         steps[k - 1]["locations"])
        for s in steps[:k - 1]))
    finite = records[:n + 1]    # header and steps 0..n-1, no lasso
    bag = write_bag(tmp_path / "short-mcap", trace_messages(finite, rosmap), "mcap")
    got = bag_to_trace(bag, spec, rosmap)
    assert _body(got) == finite[1:] and got[-1]["type"] == "step"
    code = main(["monitor", "--bag", str(bag), "--map", _map_path("surveillance"), "--spec",
                 _spec_path("surveillance")])
    text = capsys.readouterr().out
    assert code == 3
    assert "INCONCLUSIVE" in text.upper() and "safety: ok" in text and "phi1" in text


def test_lasso_none_keeps_the_recording_finite(runs: Any, tmp_path: Path) -> None:
    spec, records, _ = runs["warehouse"]
    text = Path(_map_path("warehouse")).read_text() + "lasso: none\n"
    rosmap = parse_map(text, spec, file="m.yaml")
    bag = write_bag(tmp_path / "b-mcap", trace_messages(records, rosmap), "mcap")
    got = bag_to_trace(bag, spec, rosmap)
    assert got[-1]["type"] == "step" and len(got) == len(records)   # one step more, no lasso


# --- noise ------------------------------------------------------------------------------


def _noisy(records: list[dict[str, Any]], rosmap: Any, seed: int) -> list[Message]:
    """The messages of a messy recording of the same run.

    Poses: 1-4 messages per step at T_t + (-0.3 .. 0.3) dt, each off the cell's
    centre by up to 0.35 cells, some sent twice; a pose at every step is kept
    (a missing step's pose would hold the last one). Sensors: only on change
    (and at step 0), some repeated. Every message's time jitters by 0.15 dt.
    """
    rng = random.Random(seed)
    dt = int(rosmap.time_step * 1e9)
    res = rosmap.transform.resolution
    clean = trace_messages(records, rosmap)
    out: list[Message] = []
    last_bool: dict[str, bool] = {}
    for m in clean:
        def jit(offset: float, m: Message = m) -> int:
            return m.ns + int((offset + rng.uniform(-0.15, 0.15)) * dt)
        if m.msgtype == "geometry_msgs/msg/PoseStamped":
            offsets = sorted(rng.sample([-0.3, -0.15, 0.0, 0.15, 0.3], rng.randint(1, 4)))
            for off in offsets:
                p = (m.value[0] + rng.uniform(-0.35, 0.35) * res,
                     m.value[1] + rng.uniform(-0.35, 0.35) * res)
                copy = Message(m.topic, jit(off), m.msgtype, p)
                out += [copy] * (2 if rng.random() < 0.2 else 1)
        elif m.msgtype == "std_msgs/msg/Bool":
            if last_bool.get(m.topic) != m.value or rng.random() < 0.1:
                out.append(Message(m.topic, jit(0.0), m.msgtype, m.value))
            last_bool[m.topic] = m.value
        else:
            out.append(Message(m.topic, jit(0.0), m.msgtype, m.value))
    out.sort(key=lambda m: m.ns)         # a recorder writes in time order
    return out


@pytest.mark.parametrize(("name", "kind"), [("surveillance", "mcap"), ("warehouse", "rosbag1")])
def test_noisy_recordings_import_to_the_same_trace(runs: Any, tmp_path: Path, name: str,
                                                   kind: str) -> None:
    spec, records, _ = runs[name]
    text = Path(_map_path(name)).read_text()
    # the clock starts at step 0's time, not at the first (jittered) message
    rosmap = parse_map(text + "start: 1000.0\n", spec, file="m.yaml")
    bag = write_bag(_bag_path(tmp_path, kind), _noisy(records, rosmap, seed=7), kind)
    assert _body(bag_to_trace(bag, spec, rosmap)) == _body(unroll(records))


def test_a_pose_topic_quieter_than_the_step_holds_the_last_pose(runs: Any,
                                                               tmp_path: Path) -> None:
    spec, records, _ = runs["warehouse"]
    rosmap = load_map(_map_path("warehouse"), spec)
    msgs = trace_messages(records, rosmap)
    # drop r3's pose messages of the steps where it did not move: nothing changes
    steps = [r for r in unroll(records) if r.get("type") == "step"]
    steps.append(steps[unroll(records)[-1]["loop_start"]])
    dt, t0 = int(rosmap.time_step * 1e9), msgs[0].ns
    kept = []
    for m in msgs:
        t = (m.ns - t0) // dt
        if m.topic == "/r3/pose" and t > 0 and steps[t]["robots"]["r3"] == \
                steps[t - 1]["robots"]["r3"]:
            continue
        kept.append(m)
    assert len(kept) < len(msgs)
    bag = write_bag(tmp_path / "quiet-mcap", kept, "mcap")
    assert _body(bag_to_trace(bag, spec, rosmap)) == _body(unroll(records))


def test_the_transform_round_trips_cells() -> None:
    tf = Transform((-2.5, 4.0, 1.0), 0.25, -117.0)
    for cell in [(0, 0, 0), (3, 7, 2), (10, 0, 1), (5, 5, 5)]:
        assert tf.cell(tf.point(cell)) == cell


# --- bad bags ---------------------------------------------------------------------------


def _cli_error(args: list[str], capsys: pytest.CaptureFixture[str]) -> str:
    code = main(args)
    err = capsys.readouterr().err
    assert code == 2, err
    assert "Traceback" not in err and "hint:" in err
    return err


def _import_args(bag: Path, name: str, out: Path, map_path: str | None = None) -> list[str]:
    return ["import-bag", str(bag), "--spec", _spec_path(name), "--map",
            map_path or _map_path(name), "--out", str(out)]


def _small_bag(runs: Any, tmp_path: Path, kind: str = "mcap",
               edit: Any = None) -> tuple[Path, list[Message]]:
    spec, records, _ = runs["surveillance"]
    rosmap = load_map(_map_path("surveillance"), spec)
    msgs = trace_messages(records[:21], rosmap)
    if edit is not None:
        msgs = edit(msgs)
    return write_bag(_bag_path(tmp_path, kind), msgs, kind), msgs


def test_a_missing_topic_is_named(runs: Any, tmp_path: Path,
                                  capsys: pytest.CaptureFixture[str]) -> None:
    bag, _ = _small_bag(runs, tmp_path, edit=lambda ms: [m for m in ms if m.topic != "/r2/pose"])
    err = _cli_error(_import_args(bag, "surveillance", tmp_path / "t.jsonl"), capsys)
    assert str(bag) in err and "/r2/pose" in err and "not in the bag" in err
    assert "/r1/pose" in err                 # the bag's topics are listed
    assert not (tmp_path / "t.jsonl").exists()


def test_an_unknown_message_type_is_named(runs: Any, tmp_path: Path,
                                          capsys: pytest.CaptureFixture[str]) -> None:
    def edit(ms: list[Message]) -> list[Message]:
        return [Message(m.topic, m.ns, "std_msgs/msg/String", {"data": "yes"})
                if m.topic == "/uav/intrusion" else m for m in ms]
    bag, _ = _small_bag(runs, tmp_path, "rosbag1", edit)
    err = _cli_error(_import_args(bag, "surveillance", tmp_path / "t.jsonl"), capsys)
    assert "/uav/intrusion" in err and "unknown message type std_msgs/msg/String" in err
    assert "field:" in err


def test_a_field_that_is_not_there_is_named(runs: Any, tmp_path: Path,
                                            capsys: pytest.CaptureFixture[str]) -> None:
    bag, _ = _small_bag(runs, tmp_path)
    text = Path(_map_path("surveillance")).read_text().replace(
        "r1: {topic: /r1/pose}", "r1: {topic: /r1/pose, field: pose.pos}")
    m = tmp_path / "m.yaml"
    m.write_text(text)
    err = _cli_error(_import_args(bag, "surveillance", tmp_path / "t.jsonl", str(m)), capsys)
    assert "/r1/pose" in err and "no field 'pose.pos'" in err and "header, pose" in err


def test_a_pose_outside_the_workspace_is_named(runs: Any, tmp_path: Path,
                                               capsys: pytest.CaptureFixture[str]) -> None:
    def edit(ms: list[Message]) -> list[Message]:
        return [Message(m.topic, m.ns, m.msgtype, (m.value[0] + 40.0, m.value[1]))
                if m.topic == "/r3/pose" and m.ns >= ms[0].ns + 5_000_000_000 else m
                for m in ms]
    bag, _ = _small_bag(runs, tmp_path, "sqlite3", edit)
    err = _cli_error(_import_args(bag, "surveillance", tmp_path / "t.jsonl"), capsys)
    assert "/r3/pose" in err and "outside the 11x11 workspace" in err
    assert "1005.000 s (step 5)" in err and "transform" in err


def test_a_clock_going_backwards_is_named(runs: Any, tmp_path: Path,
                                          capsys: pytest.CaptureFixture[str]) -> None:
    spec, records, _ = runs["surveillance"]
    rosmap = load_map(_map_path("surveillance"), spec)
    msgs = trace_messages(records[:21], rosmap)
    # r1's header stamps jump back 3 s at step 10 (the bag's own times stay in order)
    back = [Message(m.topic, m.ns - 3_000_000_000, m.msgtype, m.value)
            if m.topic == "/r1/pose" and m.ns >= msgs[0].ns + 10_000_000_000 else m
            for m in msgs]
    bag = write_bag(tmp_path / "b.bag", back, "rosbag1",
                    bag_ns={i: m.ns for i, m in enumerate(msgs)})
    err = _cli_error(_import_args(bag, "surveillance", tmp_path / "t.jsonl"), capsys)
    assert "/r1/pose" in err and "clock goes backwards at 1007.000 s" in err
    assert "clock: receive" in err
    # with the bag's own clock the same bag imports
    text = Path(_map_path("surveillance")).read_text().replace("clock: header", "clock: receive")
    m = tmp_path / "m.yaml"
    m.write_text(text)
    assert main(_import_args(bag, "surveillance", tmp_path / "t.jsonl", str(m))) == 0


def test_a_stamp_of_zero_is_named_not_a_billion_steps(runs: Any, tmp_path: Path,
                                                      capsys: pytest.CaptureFixture[str]) -> None:
    spec, records, _ = runs["surveillance"]
    rosmap = load_map(_map_path("surveillance"), spec)
    msgs = trace_messages(records[:21], rosmap, start_ns=1_700_000_000 * 10**9)
    # r1's battery's first message is stamped 0 s (bag time, no header: a clock not yet set)
    msgs[3] = Message(msgs[3].topic, 0, msgs[3].msgtype, msgs[3].value)
    bag = write_bag(tmp_path / "zero.bag", msgs, "rosbag1")
    err = _cli_error(_import_args(bag, "surveillance", tmp_path / "t.jsonl"), capsys)
    assert "the recording spans 1700000019.000 s" in err
    assert "from 0.000 s (/r1/battery_ok)" in err and "start:" in err


def test_unreadable_and_missing_bags(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    junk = tmp_path / "junk.bag"
    junk.write_bytes(b"#ROSBAG V2.0\n" + b"\x00\xff" * 50)
    err = _cli_error(_import_args(junk, "surveillance", tmp_path / "t.jsonl"), capsys)
    assert "junk.bag cannot be read" in err
    err = _cli_error(_import_args(tmp_path / "nope", "surveillance", tmp_path / "t.jsonl"), capsys)
    assert "does not exist" in err


@pytest.mark.parametrize("kind", ["rosbag1", "mcap", "sqlite3"])
def test_truncated_bags_are_named(runs: Any, tmp_path: Path, kind: str,
                                  capsys: pytest.CaptureFixture[str]) -> None:
    bag, _ = _small_bag(runs, tmp_path, kind)
    data = bag if kind == "rosbag1" else next(f for f in bag.iterdir()
                                               if f.suffix in (".mcap", ".db3"))
    data.write_bytes(data.read_bytes()[: data.stat().st_size // 2])
    err = _cli_error(_import_args(bag, "surveillance", tmp_path / "t.jsonl"), capsys)
    assert str(bag) in err and "cannot be read" in err


def test_a_robot_without_a_pose_at_the_start_is_named(runs: Any, tmp_path: Path,
                                                      capsys: pytest.CaptureFixture[str]) -> None:
    bag, _ = _small_bag(runs, tmp_path, edit=lambda ms: [
        m for m in ms if not (m.topic == "/r2/pose" and m.ns < ms[0].ns + 3_000_000_000)])
    err = _cli_error(_import_args(bag, "surveillance", tmp_path / "t.jsonl"), capsys)
    assert "no pose of robot 'r2' by step 0" in err and "first pose is at 1003.000 s" in err
    assert "start:" in err


def test_bad_bags_through_monitor_bag(runs: Any, tmp_path: Path,
                                      capsys: pytest.CaptureFixture[str]) -> None:
    bag, _ = _small_bag(runs, tmp_path, edit=lambda ms: [m for m in ms if m.topic != "/r1/pose"])
    err = _cli_error(["monitor", "--bag", str(bag), "--map", _map_path("surveillance"), "--spec",
                      _spec_path("surveillance")], capsys)
    assert "/r1/pose" in err
    _cli_error(["monitor", "--bag", str(bag), "--spec", _spec_path("surveillance")], capsys)
    _cli_error(["monitor", "x.jsonl", "--bag", str(bag), "--map", _map_path("surveillance"),
                "--spec", _spec_path("surveillance")], capsys)
    _cli_error(["monitor", "--spec", _spec_path("surveillance")], capsys)


# --- map file errors ----------------------------------------------------------------------


@pytest.mark.parametrize(("edit", "expect"), [
    (("time_step: 1.0", "time_step: -1"), "m.yaml:5:12: time_step: must be > 0"),
    (("rotation: 30.0", "rotation: yes"), "m.yaml:10:13: transform.rotation: must be a number"),
    (("origin: [-2.5, -2.5]", "origin: [1]"), "m.yaml:8:11: transform.origin: origin must be"),
    (("r2: {topic: /r2/pose}", "r2: {topic: r2/pose}"), "m.yaml:13:15: robots.r2.topic"),
    (("b3: {topic: /r3/battery_ok}", "b4: {topic: /r3/battery_ok}"),
     "m.yaml:18:3: sensors.b4: unknown sensor 'b4'"),
    (("clock: header", "clock: wall"), "m.yaml:6:8: clock: clock must be one of"),
    (("  intrusion: {topic: /uav/intruder_position}", "  intrusion: {topic: /a, timeout: 0}"),
     "m.yaml:21:35: locations.intrusion.timeout: must be > 0"),
    (("robots:", "robot:"), "m.yaml:11:1: robot: unknown key 'robot'"),
])
def test_map_file_errors_are_located(edit: tuple[str, str], expect: str) -> None:
    spec = load_spec(_spec_path("surveillance"))
    text = Path(_map_path("surveillance")).read_text()
    assert edit[0] in text
    with pytest.raises(SpecErrors) as info:
        parse_map(text.replace(edit[0], edit[1]), spec, file="m.yaml")
    assert expect in str(info.value), str(info.value)
    assert all(e.hint for e in info.value.errors)


def test_map_file_problems_on_the_command_line(tmp_path: Path,
                                               capsys: pytest.CaptureFixture[str]) -> None:
    bag = tmp_path / "x.bag"
    err = _cli_error(_import_args(bag, "surveillance", tmp_path / "t.jsonl",
                                  str(tmp_path / "nomap.yaml")), capsys)
    assert "nomap.yaml does not exist" in err
    bad = tmp_path / "bad.yaml"
    bad.write_text("version: 1\ntime_step: [1\n")
    err = _cli_error(_import_args(bag, "surveillance", tmp_path / "t.jsonl", str(bad)), capsys)
    assert "bad.yaml:" in err


def test_a_graph_workspace_is_refused_at_the_transform() -> None:
    spec = load_spec(DATA / "graph-spec.yaml")
    text = ("time_step: 1\ntransform: {origin: [0, 0], resolution: 1}\n"
            "robots: {r1: {topic: /p}}\nsensors: {s: {topic: /s}}\n")
    with pytest.raises(SpecErrors, match=r"m.yaml:2:12: transform: the spec's workspace is a "
                                         r"graph"):
        parse_map(text, spec, file="m.yaml")


def test_the_documented_map_file_is_the_tested_one() -> None:
    doc = (ROOT / "docs" / "ros.md").read_text()
    block = doc.split("```yaml\n", 1)[1].split("```", 1)[0]
    tested = Path(_map_path("surveillance")).read_text()
    assert block.splitlines()[1:] == [ln for ln in tested.splitlines() if not ln.startswith("#")]


def test_bag_errors_are_ltlreact_errors() -> None:
    assert issubclass(BagError, Exception) and BagError("x").exit_code == 2
