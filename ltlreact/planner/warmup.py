"""Compile or load the planner's numba kernels ahead of the first real planning call.

The ``fast`` engine's inner loops (the ``_kernels`` modules of
:mod:`ltlreact.planner.methods.gf_cover` and :mod:`~ltlreact.planner.methods.keys`,
loaded by :func:`ltlreact.planner.methods.kernels`) are compiled by numba on
their first use and kept in ``__pycache__``: a new machine pays some
seconds once, later processes load the machine code in a fraction of a
second. :func:`load_kernels` pays that cost at a moment of the caller's
choosing: ``scripts/setup.sh`` runs it once after installing (so that the
first ``ltlreact run`` plans at full speed), and the benchmarks run it
before they start their clocks. The calls below reach every compiled route:
one robot, several robots with free and with paid stays, a lone robot's
re-plan from another cell, and the key abstraction. Loading the compiled
modules first makes :func:`~ltlreact.planner.methods.kernels` use them for
every call (small calls would otherwise run interpreted and load nothing).

Run ``python -m ltlreact.planner.warmup`` to do it from a shell.

``_LOADED`` records that this process has loaded the machine code (which,
like an import, is process-wide); it holds no planning result: every call
below uses a new :class:`~ltlreact.planner.cache.PlannerCache`.
"""

from __future__ import annotations

import time

__all__ = ["load_kernels"]

_LOADED: list[float] = []


def load_kernels() -> float:
    """Compile or load the kernels once per process; return the seconds it took (0.0 after)."""
    if _LOADED:
        return 0.0
    from ltlreact.planner import PlannerCache, fast, plan
    from ltlreact.planner.methods import compiled_kernels
    from ltlreact.ts import Node, RobotTS

    t0 = time.perf_counter()
    for method in ("gf_cover", "keys"):  # loaded: every later call of them is compiled
        compiled_kernels(method)
    line: dict[Node, list[tuple[Node, int]]] = {
        x: [(x + d, 1) for d in (-1, 1) if 0 <= x + d < 6] for x in range(6)}
    formula = "FG(F a & F b & F c)"
    for stay in (0, 1):
        robots = [RobotTS.build(f"r{i}", line, start=i, stay_cost=stay,
                                labels={1: {"a"}, 4: {"b"}, 5: {"c"}}) for i in range(3)]
        for n in (1, 2, 3):
            plan(robots[:n], formula, engine="fast", cache=PlannerCache())
        plan([robots[0].with_start(3)], formula, engine="fast", cache=PlannerCache())
    cache = PlannerCache()
    free = [RobotTS.build(f"k{i}", line, start=i, stay_cost=0,
                          labels={1: {"a"}, 4: {"b"}}) for i in range(2)]
    keys_formula = cache.translate("G F a & G(b -> X(!b U a))")
    fast.solve(free, keys_formula, methods=("keys",), cache=cache)
    # where the C kernel is built, the portfolio's keys search runs there: the numba
    # kernels (the fallback without a compiler, and tested against it) are loaded here
    from ltlreact.planner.methods.keys import solve_keys

    solve_keys(free, keys_formula, kernel="numba", cache=cache)
    _LOADED.append(time.perf_counter() - t0)
    return _LOADED[0]


if __name__ == "__main__":  # pragma: no cover - a shell entry point
    print(f"ltlreact: planner kernels ready ({load_kernels():.1f} s)")
