"""The product lasso: robots that settle into independent cycles close the trace early."""

from __future__ import annotations

import json
import math

from hypothesis import given
from hypothesis import strategies as st

from ltlreact.sim import LoopConfig, simulate
from ltlreact.sim.settle import cycles_collide
from ltlreact.spec import load_spec


def _brute(a: tuple[int, ...], b: tuple[int, ...]) -> bool:
    for k in range(math.lcm(len(a), len(b))):
        x, y = a[k % len(a)], b[k % len(b)]
        x1, y1 = a[(k + 1) % len(a)], b[(k + 1) % len(b)]
        if x == y or (x != x1 and x == y1 and y == x1):
            return True
    return False


@given(st.lists(st.integers(0, 4), min_size=1, max_size=7).map(tuple),
       st.lists(st.integers(0, 4), min_size=1, max_size=7).map(tuple))
def test_cycles_collide_agrees_with_unrolling_the_joint_period(a, b) -> None:
    assert cycles_collide(a, b) == _brute(a, b)


def test_ws40_4_1_closes_as_a_product_where_the_joint_period_is_1_6_million_steps() -> None:
    spec = load_spec("examples/scalability/ws40_4+1.yaml")
    res = simulate(spec, (), LoopConfig(steps=2000, product_lasso=True))
    assert res.periods is not None and res.loop_start is not None
    lengths = set(res.periods.values())
    assert math.lcm(*lengths) > 1_000_000 and len(res.trace) < 2000
    # the recorded window shows one whole longest cycle, and every robot repeats its own
    k = len(res.trace) - res.loop_start
    assert k >= max(lengths)
    for r, p in res.periods.items():
        cells = [step["robots"][r] for step in res.trace[res.loop_start:]]
        assert all(cells[i] == cells[i + p] for i in range(len(cells) - p))
    assert res.trace_lines()[-1] == {"type": "lasso-product", "loop_start": res.loop_start,
                                     "periods": res.periods}


# ---------------------------------------------------------------------- part lassos (issue 16)

LONG = "tests/data/fuzz_long_loop.yaml"


def test_parts_of_the_case_studies() -> None:
    from ltlreact.problem import problem_from_spec
    from ltlreact.sim.settle import components
    from ltlreact.spec import load_spec

    parts = components(problem_from_spec(load_spec(LONG)))
    assert [p[0] for p in parts] == [("omega1",), ("omega2",), ("omega3",)]
    assert parts[0][2] == ("low",) and parts[1][2] == ("alarm",) and parts[2][2] == ()
    wh = components(problem_from_spec(load_spec("examples/warehouse/spec.yaml")))
    assert [p[1] for p in wh] == [("r1", "r2"), ("r3",)]   # r3 flies: a part of its own


def test_part_lassos_compose_the_run_exactly() -> None:
    """A periodic battery alarm: the parts close after ~650 steps, the joint loop after 6946;
    the composed trace is the unrolled run, step for step, for a whole joint loop and more."""
    from ltlreact.sim import LoopConfig, Schedule, simulate
    from ltlreact.spec import load_spec

    spec = load_spec(LONG)
    sch = Schedule(({"step": 3, "set": {"low": True}},), repeat=(1, 45))
    res = simulate(spec, sch, LoopConfig(steps=500, max_steps=20000))
    parts = res.summary()["lasso_parts"]
    assert res.loop_start is not None and res.periods is None and parts
    k, n = res.loop_start, len(res.trace)
    assert n - k == math.lcm(*(p["period"] for p in parts))
    assert max(p["loop_start"] + p["period"] for p in parts) < 1000 < n
    full = simulate(spec, sch, LoopConfig(steps=n + 200, detect_lasso=False))
    strip = [{x: v for x, v in s.items() if x != "t"} for s in full.trace]
    ours = [{x: v for x, v in s.items() if x != "t"} for s in res.trace]
    assert strip[:n] == ours
    assert all(strip[i] == ours[k + (i - k) % (n - k)] for i in range(n, n + 200))


# ------------------------------------------------- read sets and runs closed on parts (issue 16)

WS20 = "examples/scalability/ws20_4+1.yaml"
#: A periodic ws20_4+1 schedule of the fuzzer (seed 0): its parts close by step ~1,260, its
#: joint loop (the lcm of 682, 806, 186, 372 and 930 steps) is 265,980 steps long.
WS20_PERIODIC = {"events": [
    {"step": 1, "set": {"intrusion2": True}}, {"step": 2, "set": {"bu1": False}},
    {"step": 3, "location": {"intrusion1": [7, 13]}},
    {"step": 4, "location": {"intrusion1": [7, 14]}},
    {"step": 5, "set": {"intrusion3": True}}, {"step": 6, "location": {"intrusion3": [3, 6]}},
    {"step": 7, "location": {"intrusion3": [3, 7]}},
    {"step": 8, "location": {"intrusion4": [17, 7]}},
    {"step": 9, "location": {"intrusion4": [16, 7]}},
    {"step": 10, "location": {"intrusion4": [17, 7]}},
    {"step": 11, "location": {"intrusion4": [18, 7]}}, {"step": 31, "set": {"b3_1": False}},
    {"step": 34, "set": {"intrusion1": True}}, {"step": 48, "set": {"intrusion1": True}}],
    "repeat": (2, 62)}
#: A finite ws20_4+1 schedule whose composed joint lasso is 37,192 steps (fits in 100,000).
WS20_FINITE = ({"step": 3, "set": {"b2_1": False}}, {"step": 29, "set": {"intrusion2": True}},
               {"step": 34, "set": {"b2_1": False}}, {"step": 37, "set": {"intrusion3": True}},
               {"step": 56, "location": {"intrusion4": [18, 8]}})


@given(st.integers(0, 15), st.integers(0, 15), st.sets(st.integers(0, 15), max_size=8),
       st.sets(st.integers(0, 15), max_size=3))
def test_a_greedy_move_reads_only_its_read_set(here: int, goal: int, occupied: set[int],
                                               walls: set[int]) -> None:
    """Whatever stands outside the read set, the dispatcher's greedy move is the same."""
    from ltlreact.dispatcher import Dispatcher
    from ltlreact.sim.settle import read_set
    from ltlreact.ts import RobotTS

    cells = [(x, y) for x in range(4) for y in range(4) if x * 4 + y not in walls - {here}]
    free = set(cells)
    grid = {c: [((c[0] + dx, c[1] + dy), 1) for dx, dy in ((1, 0), (-1, 0), (0, 1), (0, -1))
                if (c[0] + dx, c[1] + dy) in free] for c in cells}
    start, target = divmod(here, 4), divmod(goal, 4)
    if target not in free:
        target = start
    d = Dispatcher({"a": RobotTS.build("a", grid, start=start, stay_cost=0, labels={})},
                   {"g": ("a",)})
    occ = {("ground", divmod(c, 4)) for c in occupied} | {("ground", start)}
    layer = d.robots["a"].layer
    occ = {(layer, c) for _, c in occ}
    reads = read_set(d, "a", start, target)
    kept = {(layer, c) for _, c in occ if c in reads or c == start}
    assert d._greedy("a", target, occ) == d._greedy("a", target, kept)


def _projection(step: dict, robots: list[str], sensors: list[str]) -> tuple:
    return (tuple(step["robots"][r] for r in robots),
            tuple(step["sensors"][s] for s in sensors),
            tuple(step["locations"].get(s) for s in sensors))


def test_ws20_closes_on_its_parts_and_each_part_repeats_in_the_unrolled_run() -> None:
    """Neighbouring UGVs stand next to each other but read no cell of the other: the parts
    close on their own lassos; the run unrolled 4,000 steps past that agrees with every
    part's loop at every step, and the monitor judges every query on its part's lasso."""
    import monitors
    from ltlreact.fuzz import judge
    from ltlreact.sim import Schedule

    spec = load_spec(WS20)
    sch = Schedule(tuple(WS20_PERIODIC["events"]), repeat=WS20_PERIODIC["repeat"])
    res = simulate(spec, sch, LoopConfig(steps=500, max_steps=20000, workers=0))
    assert res.closed_on_parts and res.summary()["lasso_kind"] == "parts"
    parts = res.extra["lasso_parts"]
    assert len(parts) == 5 and math.lcm(*(p["period"] for p in parts)) > 100_000
    n = len(res.trace)
    full = simulate(spec, sch, LoopConfig(steps=n + 4000, detect_lasso=False, workers=0))
    assert [_projection(s, list(s["robots"]), list(s["sensors"])) for s in full.trace[:n]] == \
           [_projection(s, list(s["robots"]), list(s["sensors"])) for s in res.trace]
    for p in parts:
        j, q = p["loop_start"], p["period"]
        proj = [_projection(s, p["robots"], p["sensors"]) for s in full.trace]
        assert all(proj[t] == proj[j + (t - j) % q] for t in range(j, n + 4000))
    j = judge(monitors.load_spec(WS20), res)
    assert j.verdict == "satisfied" and not j.failures
    assert sorted(j.queries) == sorted(q.name for g in res.problem.groups for q in g.queries)


def test_judging_per_part_gives_the_joint_lassos_verdicts() -> None:
    """The same runs closed jointly (a composed lasso of 6,946 and 37,192 steps) and on their
    parts (``prefer_parts``, as the fuzzer runs them): the monitor's verdict of every
    query is the same, from far fewer steps."""
    import monitors
    from ltlreact.fuzz import judge
    from ltlreact.sim import Schedule

    cases = [(WS20, WS20_FINITE),
             (LONG, Schedule(({"step": 3, "set": {"low": True}},), repeat=(1, 45)))]
    for path, events in cases:
        spec, mspec = load_spec(path), monitors.load_spec(path)
        cfg = LoopConfig(steps=500, max_steps=20000, workers=0)
        joint = simulate(spec, events, cfg)
        assert joint.loop_start is not None and joint.extra["lasso_parts"]
        assert len(joint.trace) > 6000
        parts = simulate(spec, events, cfg, prefer_parts=True)
        assert parts.closed_on_parts and len(parts.trace) < len(joint.trace) // 4
        assert parts.trace == joint.trace[:len(parts.trace)]
        a, b = judge(mspec, joint), judge(mspec, parts)
        assert a.verdict == b.verdict == "satisfied" and a.queries == b.queries
        # the fuzzer's verdict is the monitor's reading of the trace file's lasso-parts record
        lines = [json.dumps(r, default=list) for r in parts.trace_lines()]
        report = monitors.check(mspec, monitors.parse_trace(lines, mspec))
        assert report.lasso_kind == "parts" and report.exit_code == 0
