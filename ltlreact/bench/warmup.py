"""Load the planner's compiled kernels before a benchmark starts its clock.

The first ``fast`` planning call of a process loads numba's machine code for
the planner's inner loops from the on-disk cache (and compiles it on a new
machine). That is a one-time cost of the process, like importing Spot, not
planning work: benchmarks pay it here, outside what they time, and report
it. The calls below reach every compiled route of the planner that the
benchmarks use: one robot, several robots with free and with paid stays, and
a lone robot's re-plan from another cell.
"""

from __future__ import annotations

import time

__all__ = ["load_kernels"]

_LOADED: list[float] = []


def load_kernels() -> float:
    """Load the kernels once per process; return the seconds it took (0.0 afterwards)."""
    if _LOADED:
        return 0.0
    from ltlreact.planner import PlannerCache, plan
    from ltlreact.ts import Node, RobotTS

    t0 = time.perf_counter()
    line: dict[Node, list[tuple[Node, int]]] = {
        x: [(x + d, 1) for d in (-1, 1) if 0 <= x + d < 6] for x in range(6)}
    formula = "FG(F a & F b & F c)"
    for stay in (0, 1):
        robots = [RobotTS.build(f"r{i}", line, start=i, stay_cost=stay,
                                labels={1: {"a"}, 4: {"b"}, 5: {"c"}}) for i in range(3)]
        for n in (1, 2, 3):
            plan(robots[:n], formula, engine="fast", cache=PlannerCache())
        plan([robots[0].with_start(3)], formula, engine="fast", cache=PlannerCache())
    _LOADED.append(time.perf_counter() - t0)
    return _LOADED[0]
