"""The product lasso: robots that settle into independent cycles close the trace early."""

from __future__ import annotations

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
