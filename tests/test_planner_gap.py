"""gf-cover past the exact search: its certified gap, against brute force (issue 15).

When the exact search is out of reach, gf-cover returns the best plan found
with a proven suffix lower bound (``methods/gf_cover/bounded.py``). Here the
route is forced on small instances, and every plan is held to
``bound <= optimum <= cost`` with ``gap = cost - bound`` (relative
``gap / bound``), the optimum from the brute force of
tests/test_planner_gf_prefix.py (joint Dijkstra, no planner code) and, on a
few instances, from the Spot-only lasso reference (tests/lasso_reference.py).
A mutation (a bound one above the true one) must be caught by the same check.
Larger instances (24 conjuncts, 50 key cells, a passed deadline) must get a
plan from the text alone, never from a translation.
"""

from __future__ import annotations

import random
import time

import lasso_reference as ref
import pytest
from test_planner_gf_prefix import _connected, _cycle, _d0, _grid, _instance

import ltlreact.planner.methods.gf_cover as gfc
from ltlreact.planner import Limits, fast, plan
from ltlreact.planner.cache import PlannerCache
from ltlreact.planner.methods.gf_cover import OutOfReach, bounded
from ltlreact.planner.model import Plan
from ltlreact.planner.validate import validate
from ltlreact.ts import RobotTS

CACHE = PlannerCache()


def _formula(conj: list[frozenset[str]]) -> str:
    return " & ".join("GF(" + " | ".join(sorted(d)) + ")" for d in conj)


def _out_of_reach(*_: object, **__: object) -> None:
    raise OutOfReach("forced by the test")


def _forced(robots: list[RobotTS], conj: list[frozenset[str]],
            monkeypatch: pytest.MonkeyPatch) -> Plan:
    """Plan through the method with the exact search forced out of reach (both routes)."""
    monkeypatch.setattr(gfc, "solve_gf", _out_of_reach)
    monkeypatch.setattr(gfc, "USE_PLAIN", False)
    p = fast.solve(robots, CACHE.translate(_formula(conj)), methods=("gf-cover",),
                   cache=PlannerCache())
    monkeypatch.undo()
    return p


def _optimum(robots: list[RobotTS], conj: list[frozenset[str]], cost: int) -> int:
    """Return the least suffix cost of a lasso (brute force), given a valid one of ``cost``."""
    best = cost
    for v in _d0(robots):
        best = min(best, _cycle(robots, v, conj, best - 1))  # only strictly cheaper cycles
    return best


def _violations(p: Plan, robots: list[RobotTS], conj: list[frozenset[str]]) -> list[str]:
    """Return what is dishonest about ``p``'s certificate (empty: nothing)."""
    out = []
    lb = float(p.stats["suffix_lower_bound"])
    opt = _optimum(robots, conj, p.cost_suffix)
    if not lb <= opt:
        out.append(f"bound {lb} above the optimum {opt}")
    if not opt <= p.cost_suffix:
        out.append(f"cost {p.cost_suffix} below the optimum {opt}: not a valid lasso")
    if abs(p.gap - (p.cost_suffix - lb)) > 1e-9:
        out.append(f"gap {p.gap} is not cost {p.cost_suffix} - bound {lb}")
    if float(p.stats["lower_bound"]) != lb:
        out.append("lower_bound differs from suffix_lower_bound")
    if lb > 0 and abs(p.gap / lb - (p.cost_suffix - lb) / lb) > 1e-9:
        out.append("relative gap wrong")
    if p.gap == 0 and p.cost_suffix != opt:
        out.append(f"gap 0 claims the optimum, but {p.cost_suffix} > {opt}")
    if p.optimal and (p.gap > 0 or p.cost_prefix > 0):  # its prefix bound is 0
        out.append("a best-found plan claims optimality")
    return out


#: Largest joint system the brute force runs on (its Dijkstra is per joint state).
BRUTE_JOINT = 200


def _joint(robots: list[RobotTS]) -> int:
    n = 1
    for r in robots:
        n *= len(r.nodes)
    return n


def _small(seed: int, kind: str) -> tuple[list[RobotTS], list[frozenset[str]]] | None:
    got = _instance(seed, paid=kind == "paid", tsp=kind == "one")
    if got is None:
        return None
    robots, conj = got
    if any(not any(r.label(c) & d for r in robots for c in r.nodes) for d in conj):
        return None
    return got if _joint(robots) <= BRUTE_JOINT else None


def _usable(seed: int, kind: str) -> tuple[list[RobotTS], list[frozenset[str]]]:
    got = _small(seed, kind)
    if got is None:
        pytest.skip("degenerate, unservable or too large for the brute force")
    return got


@pytest.mark.parametrize("part", ["all", "half"])
@pytest.mark.parametrize("kind", ["paid", "any", "one"])
@pytest.mark.parametrize("seed", [*range(6), *(pytest.param(s, marks=pytest.mark.slow)
                                               for s in range(6, 100))])
def test_bounded_plan_is_honest(seed: int, kind: str, part: str,
                                monkeypatch: pytest.MonkeyPatch) -> None:
    robots, conj = _usable(seed, kind)
    if part == "half":  # a strict sub-problem: a weaker bound, still a bound
        size = max(1, len(conj) // 2)
        for name in ("BOUND_CONJUNCTS", "BOUND_GROW"):
            monkeypatch.setattr(bounded, name, {"one": size, "paid": size, "free": size})
    p = _forced(robots, conj, monkeypatch)
    assert p.stats.get("gf_route") == "bounded"
    assert validate(p, robots, _formula(conj)).ok
    assert _violations(p, robots, conj) == []
    if part == "all":  # Q is every conjunct: the bound is the optimum itself
        assert p.stats["suffix_lower_bound"] == _optimum(robots, conj, p.cost_suffix)


def _solution_violations(sol: bounded.BoundedSolution, opt: int) -> list[str]:
    """Return what is dishonest about the solver's own bound against the optimum ``opt``."""
    return [] if sol.suffix_lower_bound <= opt else [
        f"bound {sol.suffix_lower_bound} above the optimum {opt}"]


def test_an_overstated_bound_is_caught(monkeypatch: pytest.MonkeyPatch) -> None:
    """Mutation: a bound one above the proven one must fail the honesty check."""
    from ltlreact.planner.methods import lasso_costs

    real = bounded.lower_bound

    def overstated(*args: object, **kwargs: object) -> tuple[float, tuple[int, ...], object]:
        lb, Q, sub = real(*args, **kwargs)  # type: ignore[arg-type]
        return lb + 1, Q, sub

    honest = caught = tried = 0
    for seed in range(16):
        got = _small(seed, "paid")
        if got is None:
            continue
        robots, conj = got
        tried += 1
        sol = bounded.solve_bounded(robots, conj, PlannerCache())
        opt = _optimum(robots, conj, lasso_costs(robots, sol.prefix, sol.suffix)[1])
        honest += not _solution_violations(sol, opt)
        monkeypatch.setattr(bounded, "lower_bound", overstated)
        caught += bool(_solution_violations(bounded.solve_bounded(robots, conj, PlannerCache()),
                                            opt))
        monkeypatch.undo()
        if tried == 6:
            break
    assert tried == 6
    assert honest == tried
    assert caught == tried  # with Q = every conjunct the true bound is the optimum


def _as_reference(r: RobotTS) -> ref.Robot:
    moves = {c: [(v, w) for v, w in r.successors(c) if v != c] for c in r.nodes}
    return ref.Robot(start=r.start, stay_cost=r.stay_cost, moves=moves,
                     labels={c: frozenset(r.label(c)) for c in r.nodes})


@pytest.mark.parametrize("seed", range(3))
def test_bound_against_the_spot_reference(seed: int, monkeypatch: pytest.MonkeyPatch) -> None:
    """bound <= the Spot-only lasso optimum <= cost, on tiny instances (two robots, a line)."""
    rng = random.Random(f"gap-ref:{seed}")
    mv = _grid(3, 1, set(), diag=False)
    cells = list(mv)
    spots = {f"p{j}": rng.choice(cells) for j in range(3)}
    robots = [RobotTS.build(f"r{i}", mv, start=rng.choice(cells), stay_cost=1,
                            labels={c: {p for p, x in spots.items() if x == c} for c in cells
                                    if c in spots.values()},
                            propositions=sorted(spots)) for i in range(2)]
    conj = [frozenset({p}) for p in sorted(spots)]
    monkeypatch.setattr(bounded, "BOUND_CONJUNCTS", {"one": 2, "paid": 2, "free": 2})
    p = _forced(robots, conj, monkeypatch)
    max_cycle = 4
    best = ref.optimum([_as_reference(r) for r in robots], _formula(conj), max_cycle=max_cycle)
    assert best is not None  # two robots on three cells: a cycle of at most 2 states serves all
    lb = float(p.stats["suffix_lower_bound"])
    assert lb <= best.suffix
    if p.suffix_length <= max_cycle:
        assert best.suffix <= p.cost_suffix
    assert p.gap == p.cost_suffix - lb


def _patrol(n_robots: int, k: int, seed: int, *, paid: bool, keys_per: int = 1,
            side: int = 12) -> tuple[list[RobotTS], str]:
    """Robots on one grid sharing ``k`` patrol points (``keys_per`` cells each)."""
    rng = random.Random(f"patrol:{seed}")
    mv = _grid(side, side, set(), diag=True)
    assert _connected(mv)
    cells = list(mv)
    labels: dict = {}
    for j in range(k):
        for c in rng.sample(cells, keys_per):
            labels.setdefault(c, set()).add(f"u{j}")
    aps = [f"u{j}" for j in range(k)]
    robots = [RobotTS.build(f"r{i}", mv, start=rng.choice(cells), stay_cost=1 if paid else 0,
                            labels=labels, propositions=aps) for i in range(n_robots)]
    return robots, "FG(" + " & ".join(f"F u{j}" for j in range(k)) + ")"


def _serves_every_conjunct(p: Plan, robots: list[RobotTS], k: int) -> bool:
    seen: set[str] = set()
    for r in robots:
        for c in p.suffix[r.name]:
            seen |= r.label(c)
    return all(f"u{j}" in seen for j in range(k))


@pytest.mark.parametrize(("n", "k", "paid", "keys_per"), [
    (3, 24, True, 1),    # 24 shared conjuncts: past MAX_CONJUNCTS
    (1, 22, False, 1),   # one robot, 22 conjuncts
    (2, 3, True, 20),    # 60 key cells: past MAX_KEY_NODES
], ids=["shared-24", "one-22", "keys-60"])
def test_out_of_reach_plans_from_the_text(n: int, k: int, paid: bool, keys_per: int) -> None:
    robots, formula = _patrol(n, k, 1, paid=paid, keys_per=keys_per)
    t0 = time.monotonic()
    p = plan(robots, formula, limits=Limits(time_limit_s=20.0), cache=PlannerCache())
    assert time.monotonic() - t0 < 20.0
    assert p.stats["method"] == "gf-cover" and p.stats["gf_route"] == "bounded"
    assert p.stats["translate_s"] == 0.0  # never translated
    assert p.gap >= 0 and p.optimal == (p.gap == 0 and p.cost_prefix == 0)  # CP-SAT may prove it
    lb = float(p.stats["suffix_lower_bound"])
    assert 0 < lb <= p.cost_suffix and p.gap == p.cost_suffix - lb
    assert _serves_every_conjunct(p, robots, k)
    assert validate(p, robots).ok  # legal lasso, costs as stated


def test_bounded_is_no_better_than_the_exact_optimum() -> None:
    """In reach of both: bound <= exact optimum <= best found (paid, 4 robots, 12 points)."""
    robots, formula = _patrol(4, 12, 2, paid=True)
    cache = PlannerCache()
    conj = list(cache.gf_conjuncts(formula) or ())
    exact = gfc.solve_gf(robots, conj, cache)
    from ltlreact.planner.methods import lasso_costs

    _, opt = lasso_costs(robots, exact.prefix, exact.suffix)
    got = bounded.solve_bounded(robots, conj, cache)
    _, cost = lasso_costs(robots, got.prefix, got.suffix)
    assert got.suffix_lower_bound <= opt <= cost
    assert (cost - got.suffix_lower_bound) / got.suffix_lower_bound <= 0.25


def test_a_passed_deadline_gives_the_bounded_plan() -> None:
    """The exact search stops at the planner's deadline; the plan still comes, with its bound."""
    robots, formula = _patrol(3, 10, 3, paid=True)
    cache = PlannerCache()
    buchi_free = cache.gf_conjuncts(formula)
    assert buchi_free is not None
    from ltlreact.planner.methods import Problem
    from ltlreact.planner.model import DEFAULT_LIMITS, DEFAULT_OBJECTIVE

    problem = Problem(tuple(robots), formula, None, DEFAULT_OBJECTIVE, DEFAULT_LIMITS, cache,
                      time.monotonic() - 1.0)
    p = gfc.METHOD.solve(problem)
    assert p.stats["gf_route"] == "bounded"
    assert "deadline" in str(p.stats["gf_exact_out_of_reach"])
    assert float(p.stats["suffix_lower_bound"]) <= p.cost_suffix
    assert _serves_every_conjunct(p, robots, 10)


def test_plan_gives_its_deadline_to_the_formula_route(monkeypatch) -> None:
    """``plan`` passes ``limits.time_limit_s`` (from its start) to gf-cover's text route, so
    the exact cover search stops at the planner's limit and returns its bounded plan."""
    import time

    from ltlreact.planner import fast, plan
    from ltlreact.planner.model import Limits
    from ltlreact.ts import RobotTS

    seen: list[float | None] = []
    real = fast.solve_formula

    def spy(*args, **kwargs):
        seen.append(kwargs.get("deadline"))
        return real(*args, **kwargs)

    monkeypatch.setattr(fast, "solve_formula", spy)
    line = {(x, 0): [((x + d, 0), 1) for d in (-1, 1) if 0 <= x + d < 4] for x in range(4)}
    r = RobotTS.build("r1", line, start=(0, 0), stay_cost=0,
                      labels={(1, 0): {"a"}, (3, 0): {"b"}})
    t0 = time.monotonic()
    p = plan([r], "FG(F a & F b)", limits=Limits(time_limit_s=7.0))
    assert p.cost_suffix == 4 and seen and seen[0] is not None
    assert t0 + 6.5 < seen[0] <= time.monotonic() + 7.0
    plan([r], "FG(F a & F b)", limits=Limits(time_limit_s=None))
    assert seen[-1] is None
