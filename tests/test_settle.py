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
