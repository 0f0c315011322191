"""The same question gets the same lasso whatever the process did before.

Planned after other calls (other formulas, robots, caches), with Spot
formulas kept alive in an order that changes how Spot prints ``&`` operands,
and in a fresh subprocess: prefix, suffix, costs, method and the formula
reported must all be the same.
"""

from __future__ import annotations

import json
import subprocess
import sys
from typing import Any

from ltlreact.logic import spot_adapter
from ltlreact.planner import PlannerCache, plan
from ltlreact.ts import RobotTS

#: (engine, formula): gf-cover, keys (8x8, two robots: past KEYS_MIN_PRODUCT) and product.
QUESTIONS = (
    ("fast", "FG(F p1 & F p2 & F p3)"),
    ("fast", "GF p1 & GF p3 & G(p4 -> X(!p4 U p2))"),
    ("exact", "F p1 & F p2 & GF p3"),
    ("exact", "GF (p1 & X p2) & GF p3"),
)


def _robots(size: int = 8) -> list[RobotTS]:
    moves = {(x, y): [((x + dx, y + dy), 1) for dx, dy in ((1, 0), (-1, 0), (0, 1), (0, -1))
                      if 0 <= x + dx < size and 0 <= y + dy < size]
             for x in range(size) for y in range(size)}
    labels = {(size - 1, 0): {"p1"}, (0, size - 1): {"p2"}, (size - 1, size - 1): {"p3"},
              (size // 2, size // 2): {"p4"}}
    return [RobotTS.build("r1", moves, start=(0, 0), stay_cost=0, labels=labels),
            RobotTS.build("r2", moves, start=(2, 0), stay_cost=0, labels=labels)]


def answers(cache: PlannerCache | None = None) -> list[dict[str, Any]]:
    """Return every question's lasso as plain data."""
    out = []
    robots = _robots()
    for engine, formula in QUESTIONS:
        p = plan(robots, formula, engine=engine, cache=cache)
        out.append({"prefix": {r: [list(c) for c in p.prefix[r]] for r in sorted(p.prefix)},
                    "suffix": {r: [list(c) for c in p.suffix[r]] for r in sorted(p.suffix)},
                    "cost": [p.cost_prefix, p.cost_suffix], "optimal": p.optimal,
                    "method": p.stats.get("method"), "formula": p.stats.get("formula")})
    return out


def test_same_lasso_after_other_calls_and_with_spot_state() -> None:
    first = answers()
    # other formulas, other robots, another cache, shared between questions
    other = PlannerCache()
    moved = [r.with_start((3, 3)) for r in _robots()]
    for f in ("FG(F p3 & F p1)", "G F p2 & G F p4", "F p4 & G F p1"):
        plan(moved, f, cache=other)
        plan(_robots(5), f, engine="exact", cache=other)
    # Spot formulas kept alive in reverse order: Spot now prints 'Fp3 & Fp2 & Fp1'
    spot = spot_adapter.spot
    kept = [spot.formula(t) for t in ("F p3", "F p2", "F p1", "GF p3", "X(!p4 U p2)",
                                      "p1 & X p2", "G F p1")]
    try:
        assert answers(other) == first
        assert answers(PlannerCache()) == first
    finally:
        del kept


def test_same_lasso_in_a_fresh_process() -> None:
    code = ("import json, tests.test_planner_reproducible as t; "
            "print(json.dumps(t.answers()))")
    got = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, timeout=300)
    assert json.loads(got.stdout) == answers()
