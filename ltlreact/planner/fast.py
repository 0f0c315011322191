"""The ``fast`` planning engine: a portfolio of exact methods behind one ``solve``.

Same signature and semantics as :func:`ltlreact.planner.exact.solve`
(docs/planning.md, "The fast engine"). Methods, each used only where its
checked preconditions make it exact, reported as ``Plan.stats["method"]``:

1. ``gf-cover`` (:mod:`ltlreact.planner.fast_gf`): formulas equivalent to a
   conjunction of ``GF`` over positive disjunctions (all Table III reduced
   specs, MT*'s phi5), on undirected uniform-cost robots whose stays cost 0
   or their move cost; used when the product is larger than
   :data:`SMALL_PRODUCT` states, where its combinatorial DP beats search.
2. ``keys`` (:mod:`ltlreact.planner.fast_keys`): any formula, on robots
   whose stays are free and whose moves cost one ``mu_i``: the exact
   key-cell abstraction with time-abstracted holds (MT*'s phi2); used when
   the joint system exceeds :data:`KEYS_MIN_PRODUCT` states. Its suffix cost
   is proven optimal; its prefix is proven only when 0.
3. ``product``: the reference on-the-fly product search with Dijkstra
   (:mod:`ltlreact.planner.exact`), for everything else.

:func:`solve_formula` runs ``gf-cover`` on the formula text alone, so that
:func:`ltlreact.planner.plan` need not translate formulas such as
``FG(F u1 & .. & F u16)`` whose explicit automaton has 2^16 edges.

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
from ltlreact.planner.fast_keys import NotApplicable as KeysNotApplicable
from ltlreact.planner.fast_keys import solve_keys
from ltlreact.planner.model import DEFAULT_LIMITS, DEFAULT_OBJECTIVE, Limits, Objective, Plan
from ltlreact.planner.product import reachable_nodes
from ltlreact.ts import Node, RobotTS

__all__ = ["solve", "solve_formula", "NotApplicable", "METHODS", "SMALL_PRODUCT",
           "KEYS_MIN_PRODUCT", "PROVE_PREFIX_PRODUCT",
           "CHEAP_TRANSLATION_CONJUNCTS"]

ENGINE = "fast"
#: The methods of the portfolio, in the order they are tried.
METHODS = ("gf-cover", "keys", "product")
#: Products up to this many (joint state, Büchi state) pairs skip gf-cover (0: never skip).
SMALL_PRODUCT = 0
#: ``keys`` is tried only when the robots have more joint states than this (below,
#: exact is quick and also minimises the prefix at the product level).
KEYS_MIN_PRODUCT = 2_500
#: A gf-cover plan whose prefix is not proven (only when several paid-stay robots need
#: a path table past fast_gf.MAX_PATH_TABLE) is replaced by the product search's when
#: the product has at most this many states. The subset-degeneralised automaton of k GF
#: conjuncts has 2^k states, so this bounds that search to small instances.
PROVE_PREFIX_PRODUCT = 10_000
#: ... and when Spot translates the formula quickly (its automaton has 2^k edges).
CHEAP_TRANSLATION_CONJUNCTS = 6


def _product_size(robots: Sequence[RobotTS], buchi: Buchi) -> float:
    size = float(max(1, buchi.num_states))
    for r in robots:
        size *= len(reachable_nodes(r))
    return size


def _joint_size(robots: Sequence[RobotTS]) -> float:
    size = 1.0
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


def _lasso_costs(robots: Sequence[RobotTS], prefixes: Sequence[Sequence[Node]],
                 suffixes: Sequence[Sequence[Node]]) -> tuple[int, int]:
    """Return ``(prefix cost, suffix cost)`` of per-robot paths, recomputed from the moves."""
    cost_pre = cost_suf = 0
    for r, pre, suf in zip(robots, prefixes, suffixes, strict=True):
        path = list(pre) + [suf[0]]
        cost_pre += sum(_cost(r, a, b) for a, b in zip(path, path[1:], strict=False))
        cyc = list(suf) + [suf[0]]
        cost_suf += sum(_cost(r, a, b) for a, b in zip(cyc, cyc[1:], strict=False))
    return cost_pre, cost_suf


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
                got = _gf_plan(robots, conj, objective, t0)
            except NotApplicable as exc:
                tried.append(f"gf-cover: {exc}")
            else:
                if got.optimal or force or _product_size(robots, buchi) > PROVE_PREFIX_PRODUCT:
                    return got
                tried.append("gf-cover: prefix not proven on a small product")
        else:
            tried.append("gf-cover: not a conjunction of GF")
    if "keys" in methods and objective.kind == "suffix-then-prefix" and (
            "product" not in methods or _joint_size(robots) > KEYS_MIN_PRODUCT):
        try:
            return _keys_plan(robots, buchi, objective, limits, deadline, t0)
        except KeysNotApplicable as exc:
            tried.append(f"keys: {exc}")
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
    cost_pre, cost_suf = _lasso_costs(robots, sol.prefix, sol.suffix)
    stats = {"method": "gf-cover", "gf_case": sol.case, "conjuncts": len(conj),
             "prefix_optimal": int(sol.prefix_optimal), "lower_bound": float(cost_suf),
             "search_s": time.monotonic() - t0}
    # a prefix of cost 0 meets its only proven lower bound (0): it is optimal
    prefix_optimal = bool(sol.prefix_optimal) or cost_pre == 0
    if not prefix_optimal:
        stats["prefix_lower_bound"] = 0
        stats["note"] = ("suffix cost proven optimal; the prefix is the best found "
                         "(stay-paid robots with slack), proven lower bound 0")
    return Plan.build(robots=[r.name for r in robots],
                      prefix={r.name: p for r, p in zip(robots, sol.prefix, strict=True)},
                      suffix={r.name: s for r, s in zip(robots, sol.suffix, strict=True)},
                      cost_prefix=cost_pre, cost_suffix=cost_suf, objective=objective.kind,
                      engine=ENGINE, optimal=prefix_optimal, gap=0.0,
                      time_s=time.monotonic() - t0, stats=stats, beta=objective.beta)


@functools.lru_cache(maxsize=1024)
def _prefix_independent(formula: str) -> bool:
    """Return whether ``formula`` is equivalent to ``X formula`` (no finite prefix matters)."""
    return spot_adapter.are_equivalent(formula, f"X({formula})")


def _keys_plan(robots: tuple[RobotTS, ...], buchi: Buchi, objective: Objective,
               limits: Limits, deadline: float | None, t0: float) -> Plan:
    sol = solve_keys(robots, buchi, max_states=limits.max_states, deadline=deadline,
                     prefix_independent=_prefix_independent(buchi.formula))
    cost_pre, cost_suf = _lasso_costs(robots, sol.prefix, sol.suffix)
    stats: dict[str, int | float | str] = {
        "method": "keys", "abstract_states": sol.abstract_states,
        "abstract_edges": sol.abstract_edges, "prefix_optimal": int(sol.prefix_optimal),
        "lower_bound": float(cost_suf), "search_s": time.monotonic() - t0}
    # a prefix of cost 0 meets its only proven lower bound (0): it is optimal
    prefix_optimal = bool(sol.prefix_optimal) or cost_pre == 0
    if not prefix_optimal:
        stats["prefix_lower_bound"] = 0
        stats["note"] = ("suffix cost proven optimal; the prefix is the best entry found, "
                         "proven lower bound 0")
    return Plan.build(robots=[r.name for r in robots],
                      prefix={r.name: p for r, p in zip(robots, sol.prefix, strict=True)},
                      suffix={r.name: s for r, s in zip(robots, sol.suffix, strict=True)},
                      cost_prefix=cost_pre, cost_suffix=cost_suf, objective=objective.kind,
                      engine=ENGINE, optimal=prefix_optimal, gap=0.0,
                      time_s=time.monotonic() - t0, stats=stats, beta=objective.beta)


def solve_formula(robots: Sequence[RobotTS], formula: str, *,
                  objective: Objective = DEFAULT_OBJECTIVE) -> Plan:
    """Return the ``gf-cover`` plan of ``formula`` without translating it.

    ``robots`` are those with a proposition of ``formula``. Raise
    :class:`NotApplicable` when ``gf-cover`` does not apply (then translate
    and call :func:`solve`) and :class:`~ltlreact.errors.NoPlan` when a
    conjunct cannot be served.
    """
    t0 = time.monotonic()
    if objective.kind != "suffix-then-prefix":
        raise NotApplicable("gf-cover minimises the paper's objective only")
    conj = _gf_conjuncts(formula)
    if conj is None:
        raise NotApplicable("not a conjunction of GF")
    got = _gf_plan(tuple(robots), conj, objective, t0)
    if not got.optimal and len(conj) <= CHEAP_TRANSLATION_CONJUNCTS \
            and _joint_size(robots) * 2 ** len(conj) <= PROVE_PREFIX_PRODUCT:
        raise NotApplicable("prefix not proven; the product is small enough to search")
    return got
