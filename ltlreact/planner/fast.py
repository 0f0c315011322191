"""The ``fast`` planning engine: a portfolio of exact methods behind one ``solve``.

Same signature and semantics as :func:`ltlreact.planner.exact.solve`
(docs/planning.md, "The fast engine"). Methods, each used only where its
checked preconditions make it exact, reported as ``Plan.stats["method"]``:

1. ``gf-cover`` (:mod:`ltlreact.planner.fast_gf`): formulas equivalent to a
   conjunction of ``GF`` over positive disjunctions (all Table III reduced
   specs, MT*'s phi5), on undirected uniform-cost robots whose stays cost 0
   or their move cost; used when the product is larger than
   :data:`SMALL_PRODUCT` states, where its combinatorial DP beats search.
2. ``product``: the reference on-the-fly product search with Dijkstra
   (:mod:`ltlreact.planner.exact`), for everything else.

>>> from ltlreact.ts import RobotTS
>>> from ltlreact.planner.cache import PlannerCache
>>> line = {(x, 0): [((x + d, 0), 1) for d in (-1, 1) if 0 <= x + d < 4] for x in range(4)}
>>> r1 = RobotTS.build("r1", line, start=(0, 0), stay_cost=0,
...                    labels={(1, 0): {"a"}, (3, 0): {"b"}})
>>> b = PlannerCache().translate("FG(F a & F b)")
>>> p = solve([r1], b, methods=("gf-cover",))
>>> p.cost_prefix, p.cost_suffix, p.stats["method"]
(1, 4, 'gf-cover')
"""

from __future__ import annotations

import functools
import time
from collections.abc import Sequence

from ltlreact.errors import PlannerLimit
from ltlreact.logic import spot_adapter
from ltlreact.logic.buchi import Buchi
from ltlreact.planner import exact
from ltlreact.planner.cache import PlannerCache
from ltlreact.planner.fast_gf import NotApplicable, solve_gf
from ltlreact.planner.model import DEFAULT_LIMITS, DEFAULT_OBJECTIVE, Limits, Objective, Plan
from ltlreact.planner.product import reachable_nodes
from ltlreact.ts import Node, RobotTS

__all__ = ["solve", "METHODS", "SMALL_PRODUCT"]

ENGINE = "fast"
#: The methods of the portfolio, in the order they are tried.
METHODS = ("gf-cover", "product")
#: Products up to this many (joint state, Büchi state) pairs skip gf-cover (0: never skip).
SMALL_PRODUCT = 0


def _product_size(robots: Sequence[RobotTS], buchi: Buchi) -> float:
    size = float(max(1, buchi.num_states))
    for r in robots:
        size *= len(reachable_nodes(r))
    return size


@functools.lru_cache(maxsize=1024)
def _gf_conjuncts(formula: str) -> tuple[frozenset[str], ...] | None:
    return spot_adapter.gf_conjuncts(formula)


def _cost(ts: RobotTS, a: Node, b: Node) -> int:
    for v, c in ts.successors(a):
        if v == b:
            return c
    raise NotApplicable(f"internal: illegal step {a!r} -> {b!r} of {ts.name}")


def solve(robots: Sequence[RobotTS], buchi: Buchi, *, objective: Objective = DEFAULT_OBJECTIVE,
          limits: Limits = DEFAULT_LIMITS, cache: PlannerCache | None = None,
          deadline: float | None = None, methods: Sequence[str] = METHODS) -> Plan:
    """Return an optimal lasso of ``robots`` for ``buchi``; see the module docstring.

    ``methods`` restricts the portfolio (for tests); ``gf-cover`` alone is
    tried regardless of the product size.
    """
    t0 = time.monotonic()
    robots = tuple(robots)
    tried: list[str] = []
    force = "product" not in methods
    if "gf-cover" in methods and objective.kind == "suffix-then-prefix" and (
            force or SMALL_PRODUCT == 0 or _product_size(robots, buchi) > SMALL_PRODUCT):
        conj = _gf_conjuncts(buchi.formula)
        if conj is not None:
            try:
                return _gf_plan(robots, conj, objective, t0)
            except NotApplicable as exc:
                tried.append(f"gf-cover: {exc}")
        else:
            tried.append("gf-cover: not a conjunction of GF")
    if "product" not in methods:
        raise NotApplicable("; ".join(tried) or "no method applies")
    try:
        got = exact.solve(robots, buchi, objective=objective, limits=limits, cache=cache,
                          deadline=deadline)
    except PlannerLimit as exc:
        if isinstance(exc.best, Plan):
            raise PlannerLimit(exc.message, best=_rename(exc.best, tried, t0),
                               hint=exc.hint) from None
        raise
    return _rename(got, tried, t0)


def _rename(p: Plan, tried: list[str], t0: float) -> Plan:
    stats = dict(p.stats)
    stats["method"] = "product"
    if tried:
        stats["note"] = "; ".join(tried)
    return Plan.build(robots=p.robots, prefix=p.prefix, suffix=p.suffix,
                      cost_prefix=p.cost_prefix, cost_suffix=p.cost_suffix,
                      objective=p.objective, engine=ENGINE, optimal=p.optimal, gap=p.gap,
                      time_s=time.monotonic() - t0, stats=stats, beta=p.beta, idle=p.idle)


def _gf_plan(robots: tuple[RobotTS, ...], conj: tuple[frozenset[str], ...],
             objective: Objective, t0: float) -> Plan:
    sol = solve_gf(robots, conj)
    cost_pre = 0
    cost_suf = 0
    for r, pre, suf in zip(robots, sol.prefix, sol.suffix, strict=True):
        path = list(pre) + [suf[0]]
        cost_pre += sum(_cost(r, a, b) for a, b in zip(path, path[1:], strict=False))
        cyc = list(suf) + [suf[0]]
        cost_suf += sum(_cost(r, a, b) for a, b in zip(cyc, cyc[1:], strict=False))
    stats = {"method": "gf-cover", "gf_case": sol.case, "conjuncts": len(conj),
             "prefix_optimal": int(sol.prefix_optimal), "lower_bound": float(cost_suf),
             "search_s": time.monotonic() - t0}
    if not sol.prefix_optimal:
        stats["note"] = ("suffix cost proven optimal; the prefix tie-break is the best found "
                         "(stay-paid robots with slack)")
    return Plan.build(robots=[r.name for r in robots],
                      prefix={r.name: p for r, p in zip(robots, sol.prefix, strict=True)},
                      suffix={r.name: s for r, s in zip(robots, sol.suffix, strict=True)},
                      cost_prefix=cost_pre, cost_suffix=cost_suf, objective=objective.kind,
                      engine=ENGINE, optimal=sol.prefix_optimal, gap=0.0,
                      time_s=time.monotonic() - t0, stats=stats, beta=objective.beta)
