"""The ``fast`` planning engine: a portfolio of exact methods behind one ``solve``.

Same signature and semantics as :func:`ltlreact.planner.exact.solve`
(docs/planning.md, "The fast engine"). The methods
(:mod:`ltlreact.planner.methods`), each used only where its checked
preconditions make it exact, reported as ``Plan.stats["method"]``:

1. ``gf-cover`` (:mod:`~ltlreact.planner.methods.gf_cover`): formulas
   equivalent to a conjunction of ``GF`` over positive disjunctions (all
   Table III reduced specs, MT*'s phi5), on undirected uniform-cost robots
   whose stays cost 0 or their move cost; used when the product is larger
   than :data:`SMALL_PRODUCT` states, where its combinatorial DP beats search.
   Past its exact search's reach it returns its best plan found with a
   proven lower bound (``optimal`` false, ``gap`` measured against it).
2. ``keys`` (:mod:`~ltlreact.planner.methods.keys`): any formula, on robots
   whose stays are free and whose moves cost one ``mu_i``: the exact
   key-cell abstraction with time-abstracted holds (MT*'s phi2); used when
   the joint system exceeds :data:`KEYS_MIN_PRODUCT` states. Its suffix cost
   is proven optimal; its prefix is proven only when 0.
3. ``product`` (:mod:`~ltlreact.planner.methods.product`): the reference
   on-the-fly product search with Dijkstra, for everything else.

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

import importlib
import time
from collections.abc import Sequence

from ltlreact.errors import NotApplicable, PlannerLimit
from ltlreact.logic.buchi import Buchi
from ltlreact.planner.cache import PlannerCache
from ltlreact.planner.methods import Method, Problem
from ltlreact.planner.model import DEFAULT_LIMITS, DEFAULT_OBJECTIVE, Limits, Objective, Plan
from ltlreact.ts import RobotTS

__all__ = ["solve", "solve_formula", "NotApplicable", "METHODS", "SMALL_PRODUCT",
           "KEYS_MIN_PRODUCT", "PROVE_PREFIX_PRODUCT", "CHEAP_TRANSLATION_CONJUNCTS"]

ENGINE = "fast"
#: The methods of the portfolio, in the order they are tried.
METHODS = ("gf-cover", "keys", "product")
#: The package of each method, imported when the portfolio first asks it (a plan that
#: never reaches a method does not pay for its imports: gf-cover's numpy, keys' tables).
_PACKAGES = {"gf-cover": "ltlreact.planner.methods.gf_cover",
             "keys": "ltlreact.planner.methods.keys",
             "product": "ltlreact.planner.methods.product"}


def _method(name: str) -> Method:
    """Return the method object of ``name``, importing its package on first use."""
    got: Method = importlib.import_module(_PACKAGES[name]).METHOD
    return got
#: Products up to this many (joint state, Büchi state) pairs skip gf-cover (0: never skip).
SMALL_PRODUCT = 0
#: ``keys`` is tried only when the robots have more joint states than this (below,
#: exact is quick and also minimises the prefix at the product level).
KEYS_MIN_PRODUCT = 2_500
#: A gf-cover plan whose prefix is not proven (only when several paid-stay robots need
#: a path table past gf_cover.MAX_PATH_TABLE) is replaced by the product search's when
#: the product has at most this many states. The subset-degeneralised automaton of k GF
#: conjuncts has 2^k states, so this bounds that search to small instances.
PROVE_PREFIX_PRODUCT = 10_000
#: ... and when Spot translates the formula quickly (its automaton has 2^k edges).
CHEAP_TRANSLATION_CONJUNCTS = 6


def _joint_size(robots: Sequence[RobotTS], cache: PlannerCache) -> float:
    size = 1.0
    for r in robots:
        size *= len(cache.reachable(r))
    return size


def _product_size(robots: Sequence[RobotTS], buchi: Buchi, cache: PlannerCache) -> float:
    return float(max(1, buchi.num_states)) * _joint_size(robots, cache)


def solve(robots: Sequence[RobotTS], buchi: Buchi, *, objective: Objective = DEFAULT_OBJECTIVE,
          limits: Limits = DEFAULT_LIMITS, cache: PlannerCache | None = None,
          deadline: float | None = None, methods: Sequence[str] = METHODS) -> Plan:
    """Return an optimal lasso of ``robots`` for ``buchi``; see the module docstring.

    ``methods`` restricts the portfolio (for tests); ``gf-cover`` alone is
    tried regardless of the product size. ``cache=None``: a new cache.
    """
    t0 = time.monotonic()
    problem = Problem(tuple(robots), buchi.formula, buchi, objective, limits,
                      PlannerCache() if cache is None else cache, deadline)
    tried: list[str] = []
    force = "product" not in methods
    if "gf-cover" in methods and (
            force or SMALL_PRODUCT == 0
            or _product_size(problem.robots, buchi, problem.cache) > SMALL_PRODUCT):
        got = _try_gf_cover(problem, tried, force)
        if got is not None:
            return got
    if "keys" in methods and (
            force or _joint_size(problem.robots, problem.cache) > KEYS_MIN_PRODUCT):
        keys = _method("keys")
        if keys.applies(problem):
            try:
                return keys.solve(problem)
            except NotApplicable as exc:
                tried.append(f"keys: {exc}")
    if "product" not in methods:
        raise NotApplicable("; ".join(tried) or "no method applies")
    try:
        got = _method("product").solve(problem)
    except PlannerLimit as exc:
        if isinstance(exc.best, Plan):
            raise PlannerLimit(exc.message, best=_as_fast(exc.best, tried, t0),
                               hint=exc.hint) from None
        raise
    return _as_fast(got, tried, t0)


def _try_gf_cover(problem: Problem, tried: list[str], force: bool) -> Plan | None:
    """Return the gf-cover plan, or None (noting why in ``tried``) to go on."""
    gf = _method("gf-cover")
    if problem.objective.kind != "suffix-then-prefix":
        return None
    if not gf.applies(problem):
        tried.append("gf-cover: not a conjunction of GF")
        return None
    try:
        got = gf.solve(problem)
    except NotApplicable as exc:
        tried.append(f"gf-cover: {exc}")
        return None
    if problem.buchi is None or got.optimal or force \
            or _product_size(problem.robots, problem.buchi, problem.cache) > PROVE_PREFIX_PRODUCT:
        return got
    tried.append("gf-cover: prefix not proven on a small product")
    return None


def _as_fast(p: Plan, tried: list[str], t0: float) -> Plan:
    """Return the product method's plan as the fast engine's."""
    stats = dict(p.stats)
    stats["method"] = "product"
    if tried:
        stats["note"] = "; ".join(tried)
    return Plan.build(robots=p.robots, prefix=p.prefix, suffix=p.suffix,
                      cost_prefix=p.cost_prefix, cost_suffix=p.cost_suffix,
                      objective=p.objective, engine=ENGINE, optimal=p.optimal, gap=p.gap,
                      time_s=time.monotonic() - t0, stats=stats, beta=p.beta, idle=p.idle)


def solve_formula(robots: Sequence[RobotTS], formula: str, *,
                  objective: Objective = DEFAULT_OBJECTIVE,
                  cache: PlannerCache | None = None, deadline: float | None = None) -> Plan:
    """Return the ``gf-cover`` plan of ``formula`` without translating it.

    ``robots`` are those with a proposition of ``formula``. Past the exact
    search's reach (its size, or ``deadline``, a ``time.monotonic()``
    value) the plan is gf-cover's best found with a proven lower bound
    (``optimal`` false, ``gap`` against the bound), still without a
    translation. Raise :class:`~ltlreact.errors.NotApplicable` when
    ``gf-cover`` does not apply (then translate and call :func:`solve`) and
    :class:`~ltlreact.errors.NoPlan` when a conjunct cannot be served.
    """
    cache = PlannerCache() if cache is None else cache
    problem = Problem(tuple(robots), formula, None, objective, DEFAULT_LIMITS, cache, deadline)
    if objective.kind != "suffix-then-prefix":
        raise NotApplicable("gf-cover minimises the paper's objective only")
    gf = _method("gf-cover")
    if not gf.applies(problem):
        raise NotApplicable("not a conjunction of GF")
    if not cache.gf_conjuncts(formula):
        # equivalent to true (FG(a | !a)): no robot is needed; the automaton route knows it
        raise NotApplicable("the formula is equivalent to true")
    got = gf.solve(problem)
    conj = cache.gf_conjuncts(formula) or ()
    if not got.optimal and len(conj) <= CHEAP_TRANSLATION_CONJUNCTS \
            and _joint_size(robots, cache) * 2 ** len(conj) <= PROVE_PREFIX_PRODUCT:
        raise NotApplicable("prefix not proven; the product is small enough to search")
    return got
