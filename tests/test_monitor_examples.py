"""Hand-made traces of both paper examples with known verdicts, and the command line."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from monitors.check import check, check_files
from monitors.cli import main, render
from monitors.spec import Cell, Spec, load_spec
from monitors.trace import parse_trace
from monitors.tracefile import align_lasso, shortest_path, trace_lines, write_trace

ROOT = Path(__file__).resolve().parent.parent
SURV = ROOT / "examples" / "surveillance" / "spec.yaml"
WARE = ROOT / "examples" / "warehouse" / "spec.yaml"


@pytest.fixture(scope="module")
def surv() -> Spec:
    return load_spec(SURV)


@pytest.fixture(scope="module")
def ware() -> Spec:
    return load_spec(WARE)


def at(spec: Spec, prop: str) -> Cell:
    (c,) = spec.propositions[prop].cells
    return c


def tour(spec: Spec, robot: str, start: str, stops: list[str], avoid: list[str] = ()
         ) -> list[Cell]:
    """Return the closed tour start -> stops... (without repeating the first cell)."""
    path = [at(spec, start)]
    for s in stops:
        path += shortest_path(spec, robot, path[-1], at(spec, s), [at(spec, a) for a in avoid])[1:]
    return path[:-1] if path[-1] == path[0] else path


def surveillance_patrol(spec: Spec, ugv_stops: list[str]) -> tuple[list[dict[str, Cell]], int]:
    pre1 = shortest_path(spec, "r1", at(spec, "p8"), at(spec, "p1"), [at(spec, "p9")])[:-1]
    loop1 = tour(spec, "r1", "p1", ugv_stops + ["p1"], ["p9"])
    pre3 = shortest_path(spec, "r3", at(spec, "p10"), at(spec, "p5"))[:-1]
    loop3 = tour(spec, "r3", "p5", ["p6", "p7", "p5"])
    return align_lasso({"r1": pre1, "r2": [at(spec, "p9")], "r3": pre3},
                       {"r1": loop1, "r2": [at(spec, "p9")], "r3": loop3})


NORMAL = {"b1": True, "b2": True, "b3": True, "intrusion": False}


def lines_for(spec: Spec, robots: list[dict[str, Cell]], k: int | None,
              sensors: list[dict[str, bool]] | None = None,
              locs: list[dict[str, Cell | None]] | None = None) -> list[str]:
    n = len(robots)
    return trace_lines(spec, sensors or [NORMAL] * n, locs or [{}] * n, robots, k)


def test_surveillance_patrol_satisfies(surv: Spec) -> None:
    robots, k = surveillance_patrol(surv, ["p2", "p3", "p4"])
    rep = check(surv, parse_trace(lines_for(surv, robots, k), surv))
    assert rep.verdict == "satisfied" and rep.routes == ("spot", "own")
    assert rep.safety == () and rep.exit_code == 0
    q1 = rep.queries[0]
    assert q1.name == "phi1" and q1.activations == 1 and q1.response["max"] == 0


def test_surveillance_missing_patrol_point_is_violated_with_reason(surv: Spec) -> None:
    robots, k = surveillance_patrol(surv, ["p2", "p3"])
    rep = check(surv, parse_trace(lines_for(surv, robots, k), surv))
    assert rep.verdict == "violated" and rep.exit_code == 1
    q = {r.name: r for r in rep.queries}
    assert q["phi1"].verdict == "violated" and q["phi2"].verdict == "satisfied"
    assert "p4 is never visited in the loop" in (q["phi1"].explanation or "")
    assert q["phi1"].loop_environment == (NORMAL,)
    assert q["phi1"].response["unanswered_count"] == 1


def test_low_battery_never_charged_is_violated(surv: Spec) -> None:
    robots, k = surveillance_patrol(surv, ["p2", "p3", "p4"])
    sensors = [NORMAL] * k + [dict(NORMAL, b1=False)] * (len(robots) - k)
    rep = check(surv, parse_trace(lines_for(surv, robots, k, sensors), surv))
    q = {r.name: r for r in rep.queries}
    assert q["phi4"].verdict == "violated"
    assert "p8 is never visited in the loop" in (q["phi4"].explanation or "")
    # !b1 & b2 & !intrusion still activates phi1, which the patrol answers
    assert q["phi1"].verdict == "satisfied"


def test_battery_back_without_charging_breaks_the_environment_model(surv: Spec) -> None:
    robots, k = surveillance_patrol(surv, ["p2", "p3", "p4"])
    sensors = [NORMAL] * len(robots)
    sensors[k + 2] = dict(NORMAL, b1=False)  # b1 drops and comes back at once
    rep = check(surv, parse_trace(lines_for(surv, robots, k, sensors), surv))
    env = list(rep.environment)
    assert env and env[0].kind == "environment" and env[0].sensor == "b1"
    assert env[0].step == k + 3
    # an environment finding is not a robot fault (docs/cli.md): no robot-side safety
    # violation, and the exit code is the verdict's
    assert rep.safety == () and rep.verdict == "satisfied" and rep.exit_code == 0
    data = rep.as_dict()
    assert data["safety"] == [] and data["safety_ok"] is True
    assert [(v["kind"], v["sensor"], v["step"]) for v in data["environment"]] == [
        ("environment", "b1", k + 3)]
    text = render(rep)
    assert "safety: ok" in text and "environment: 1 assumption break(s)" in text
    assert f"step {k + 3}: environment: sensor b1" in text


def test_charging_response_allows_the_return(surv: Spec) -> None:
    robots, k = surveillance_patrol(surv, ["p2", "p3", "p4"])
    robots, k = [robots[0]] * 3 + robots, k + 3  # r1 waits 4 steps on its charger p8
    sensors = [NORMAL] * len(robots)
    for i in (1, 2, 3):  # b1 drops at step 1, r1 charges at steps 1-3, b1 back at 4
        sensors[i] = dict(NORMAL, b1=False)
    rep = check(surv, parse_trace(lines_for(surv, robots, k, sensors), surv))
    assert rep.environment == () and rep.safety == ()
    sensors[3] = NORMAL  # back after 2 charging steps: too early
    rep = check(surv, parse_trace(lines_for(surv, robots, k, sensors), surv))
    assert [(v.sensor, v.step) for v in rep.environment] == [("b1", 3)]
    assert rep.safety == ()


def test_collision_swap_and_illegal_moves(surv: Spec) -> None:
    robots, k = surveillance_patrol(surv, ["p2", "p3", "p4"])
    robots = [dict(r) for r in robots]
    robots[k + 1]["r2"] = robots[k + 1]["r1"]  # r2 teleports onto r1
    rep = check(surv, parse_trace(lines_for(surv, robots, k), surv))
    kinds = {(v.kind, v.step, v.robots) for v in rep.safety}
    assert ("collision", k + 1, ("r1", "r2")) in kinds
    assert ("move", k + 1, ("r2",)) in kinds and ("move", k + 2, ("r2",)) in kinds
    robots = [dict(r) for r in robots]
    robots[k + 1]["r2"] = (4, 4)  # an obstacle
    rep = check(surv, parse_trace(lines_for(surv, robots, k), surv))
    assert ("cell", k + 1) in {(v.kind, v.step) for v in rep.safety}


def test_swap_across_an_edge(surv: Spec) -> None:
    a, b = (0, 3), (1, 3)
    robots = [{"r1": a, "r2": b, "r3": at(surv, "p10")},
              {"r1": b, "r2": a, "r3": at(surv, "p10")}]
    rep = check(surv, parse_trace(lines_for(surv, robots, None), surv))
    assert ("swap", 1, ("r1", "r2")) in {(v.kind, v.step, v.robots) for v in rep.safety}


def test_closing_edge_is_checked(surv: Spec) -> None:
    robots = [{"r1": at(surv, "p8"), "r2": at(surv, "p9"), "r3": at(surv, "p10")},
              {"r1": (4, 1), "r2": at(surv, "p9"), "r3": at(surv, "p10")},
              {"r1": (4, 2), "r2": at(surv, "p9"), "r3": at(surv, "p10")}]
    rep = check(surv, parse_trace(lines_for(surv, robots, 0), surv))  # (4,2) -> (4,0) jumps
    assert ("move", 0, ("r1",)) in {(v.kind, v.step, v.robots) for v in rep.safety}


def test_intruder_location_rules(surv: Spec) -> None:
    robots, k = surveillance_patrol(surv, ["p2", "p3", "p4"])
    n = len(robots)
    locs: list[dict[str, Cell | None]] = [{"intrusion": None} for _ in range(n)]
    locs[3] = {"intrusion": (5, 5)}  # appears in the middle: not an entry
    locs[4] = {"intrusion": (9, 9)}  # jumps
    rep = check(surv, parse_trace(lines_for(surv, robots, k, None, locs), surv))
    found = {(v.kind, v.step) for v in rep.environment}
    assert ("location", 3) in found and ("location", 4) in found
    assert rep.safety == ()


def test_follow_is_adjacent_to_the_intruder(surv: Spec) -> None:
    robots, k = surveillance_patrol(surv, ["p2", "p3", "p4"])
    n = len(robots)
    near = robots[k]["r1"]
    x, y = near
    intruder = next(c for c in [(x + 1, y), (x - 1, y), (x, y + 1), (x, y - 1)]
                    if surv.is_free(c))
    locs = [{"intrusion": None} for _ in range(n)]
    locs[k] = {"intrusion": intruder}
    from monitors.labels import label_word

    word = label_word(surv, parse_trace(lines_for(surv, robots, k, None, locs), surv))
    assert bool(word.values["follow"][k]) and not word.values["follow"][:k].any()


def test_finite_trace_is_inconclusive(surv: Spec, tmp_path: Path) -> None:
    robots, k = surveillance_patrol(surv, ["p2", "p3", "p4"])
    rep = check(surv, parse_trace(lines_for(surv, robots, None), surv))
    assert rep.verdict == "inconclusive" and rep.exit_code == 3  # docs/cli.md
    assert all(q.verdict == "inconclusive" for q in rep.queries)
    assert rep.routes == ("spot", "own") and rep.explanation is None
    path = tmp_path / "t.jsonl"
    write_trace(path, lines_for(surv, robots, None))
    code = main([str(path), "--spec", str(SURV)])
    assert code == 3


def warehouse_lasso(spec: Spec, stay_twice: bool) -> tuple[list[dict[str, Cell]], int]:
    pre1 = shortest_path(spec, "r1", at(spec, "g1"), at(spec, "p2"))[:-1]
    go = shortest_path(spec, "r1", at(spec, "p2"), at(spec, "sd2"))
    back = shortest_path(spec, "r1", at(spec, "sd2"), at(spec, "p2"))
    loop1 = go + back[1:-1]
    if stay_twice:
        loop1 = [loop1[0]] + loop1
    pre3 = shortest_path(spec, "r3", at(spec, "a"), at(spec, "p1_air"))[:-1]
    loop3 = tour(spec, "r3", "p1_air", ["p2_air", "p3_air", "d_air", "p1_air"])
    return align_lasso({"r1": pre1, "r2": [at(spec, "g2")], "r3": pre3},
                       {"r1": loop1, "r2": [at(spec, "g2")], "r3": loop3})


WNORMAL = {"b1": True, "b2": True, "b3": True, "i1": False, "i2": False, "i3": False,
           "d1": False, "d2": False, "d3": False}


@pytest.mark.parametrize("stay_twice, verdict", [(False, "satisfied"), (True, "violated")])
def test_warehouse_item_shuttle(ware: Spec, stay_twice: bool, verdict: str) -> None:
    robots, k = warehouse_lasso(ware, stay_twice)
    sensors = [WNORMAL] * k + [dict(WNORMAL, i2=True)] * (len(robots) - k)
    rep = check(ware, parse_trace(trace_lines(ware, sensors, [{}] * len(robots), robots, k),
                                  ware))
    q = {r.name: r for r in rep.queries}
    assert q["phi2"].verdict == verdict and q["phi9"].verdict == "satisfied"
    assert rep.verdict == verdict
    if stay_twice:
        assert "p2 is true at step" in (q["phi2"].explanation or "")
    assert [v for v in rep.safety if v.kind != "environment"] == []


def write_case(tmp_path: Path, lines: list[str]) -> Path:
    path = tmp_path / "trace.jsonl"
    write_trace(path, lines)
    return path


def test_cli_json_and_exit_codes(surv: Spec, tmp_path: Path, capsys: pytest.CaptureFixture[str]
                                 ) -> None:
    robots, k = surveillance_patrol(surv, ["p2", "p3"])
    path = write_case(tmp_path, lines_for(surv, robots, k))
    assert main([str(path), "--spec", str(SURV), "--json"]) == 1
    data = json.loads(capsys.readouterr().out)
    assert data["verdict"] == "violated"
    assert data["queries"]["phi1"]["verdict"] == "violated"
    assert set(data["queries"]["phi1"]["response"]) >= {"count", "min", "median", "max",
                                                          "unanswered"}
    assert data["safety"] == []
    robots, k = surveillance_patrol(surv, ["p2", "p3", "p4"])
    path = write_case(tmp_path, lines_for(surv, robots, k))
    assert main([str(path), "--spec", str(SURV)]) == 0
    assert "Phi: SATISFIED" in capsys.readouterr().out
    assert check_files(path, SURV).verdict == "satisfied"


def test_python_dash_m_monitors(surv: Spec, tmp_path: Path) -> None:
    robots, k = surveillance_patrol(surv, ["p2", "p3", "p4"])
    path = write_case(tmp_path, lines_for(surv, robots, k))
    res = subprocess.run([sys.executable, "-m", "monitors", str(path), "--spec", str(SURV),
                          "--json"], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    assert json.loads(res.stdout)["verdict"] == "satisfied"


def test_hash_mismatch_is_reported(surv: Spec, tmp_path: Path) -> None:
    robots, k = surveillance_patrol(surv, ["p2", "p3", "p4"])
    lines = lines_for(surv, robots, k)
    head = json.loads(lines[0])
    head["spec_sha256"] = "0" * 64
    path = write_case(tmp_path, [json.dumps(head)] + lines[1:])
    assert main([str(path), "--spec", str(SURV)]) == 2
    assert main([str(path), "--spec", str(SURV), "--no-hash-check"]) == 0


def test_ltlreact_monitor_command(surv: Spec, tmp_path: Path) -> None:
    from ltlreact.cli.main import main as ltlreact_main

    robots, k = surveillance_patrol(surv, ["p2", "p3"])
    path = write_case(tmp_path, lines_for(surv, robots, k))
    assert ltlreact_main(["monitor", str(path), "--spec", str(SURV)]) == 1


def test_near_sensor_follows_the_recorded_location_and_is_false_while_lost(surv: Spec) -> None:
    # docs/spec-format.md: the cells of `follow` are those adjacent to locations[intrusion]
    # at each step, whatever the sensor's value; none while the location is null
    from monitors.labels import label_word

    start = surv.robots["r1"].start
    seen = next(c for c in sorted(surv.near(start), key=str) if start in surv.near(c))
    two_away = {c for x in surv.near(seen) for y in surv.near(x) for c in surv.near(y)}
    far = next(c for c in sorted(two_away, key=str) if c != start and start not in surv.near(c))
    locs: list[dict[str, Cell | None]] = [{"intrusion": x} for x in (seen, seen, None, None,
                                                                     far, seen)]
    values = [True, False, False, True, True, False]
    sensors = [dict(NORMAL, intrusion=v) for v in values]
    robots = [{"r1": start, "r2": at(surv, "p9"), "r3": at(surv, "p10")}] * len(locs)
    trace = parse_trace(lines_for(surv, robots, None, sensors, locs), surv)
    follow = label_word(surv, trace).atom("follow").tolist()
    assert follow == [True, True, False, False, False, True]
