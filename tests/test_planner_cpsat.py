"""gf-cover's CP-SAT model of the covering/routing subproblem (``methods/gf_cover/cpsat.py``).

Past the exact search, the bounded route (``methods/gf_cover/bounded.py``)
gives what is left of its time to CP-SAT: per-robot circuits over key cells,
one clause per conjunct. Here the model is held to the exact search's cost
semantics: on small random instances (1-3 robots, 2-6 conjuncts, one robot /
free stays / paid stays) its optimum is ``solve_gf``'s suffix optimum and
its walks, assembled into a lasso, cost what it says; against the brute
force of tests/test_planner_gap.py its bound is at most the optimum and its
cost at least it; two mutations (a bound one too high, a dropped covering
clause) are caught by the same checks; the time limit holds on a large
instance; and a small plan never imports OR-Tools.
"""

from __future__ import annotations

import subprocess
import sys
import time
from collections.abc import Sequence

import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from ortools.sat.python import cp_model
from test_planner_gap import _optimum, _patrol, _small
from test_planner_gf_prefix import _connected, _grid

from ltlreact.errors import NoPlan
from ltlreact.planner.cache import PlannerCache
from ltlreact.planner.methods import lasso_costs
from ltlreact.planner.methods.gf_cover import bounded, cpsat
from ltlreact.planner.methods.gf_cover.graph import GfRobot
from ltlreact.planner.methods.gf_cover.solver import assemble, solve_gf
from ltlreact.planner.methods.gf_cover.tours import enter
from ltlreact.ts import RobotTS

Instance = tuple[list[RobotTS], list[frozenset[str]]]


@st.composite
def instances(draw: st.DrawFn) -> Instance:
    """A small instance: one robot, or 2-3 robots all with free or all with paid stays."""
    case = draw(st.sampled_from(["one", "free", "paid"]))
    n = 1 if case == "one" else draw(st.integers(2, 3))
    w, h = draw(st.integers(2, 4)), draw(st.integers(1, 4))
    obs = draw(st.sets(st.tuples(st.integers(0, w - 1), st.integers(0, h - 1)), max_size=2))
    mv = _grid(w, h, obs, diag=draw(st.booleans()))
    assume(len(mv) >= 2 and _connected(mv))
    cells = sorted(mv)
    k = draw(st.integers(2, 6))
    aps = [f"p{j}" for j in range(k)]
    paid = case == "paid" or (case == "one" and draw(st.booleans()))
    alike = n > 1 and draw(st.booleans())  # same moves and labels: symmetry breaking
    robots: list[RobotTS] = []
    for i in range(n):
        if not (alike and robots):
            mu = draw(st.integers(1, 2))
            labels: dict = {}
            for p in aps:
                for c in draw(st.lists(st.sampled_from(cells), max_size=2)):
                    labels.setdefault(c, set()).add(p)
        moves = {c: [(v, mu) for v, _ in out] for c, out in mv.items()}
        robots.append(RobotTS.build(f"r{i}", moves, start=draw(st.sampled_from(cells)),
                                    stay_cost=mu if paid else 0, labels=labels,
                                    propositions=aps))
    conj = []
    for p in aps:
        other = aps[draw(st.integers(0, k - 1))]
        conj.append(frozenset({p, other}) if draw(st.booleans()) and other != p else
                    frozenset({p}))
    assume(all(any(r.label(c) & d for r in robots for c in r.nodes) for d in conj))
    assume(len(set(conj)) == len(conj))
    return robots, conj


def _setup(robots: Sequence[RobotTS], conj: Sequence[frozenset[str]], cache: PlannerCache
           ) -> tuple[list[GfRobot], bool, bool]:
    """Return the robots as the bounded route sees them, whether stays are free, paid."""
    rbs = [GfRobot(r, conj, cache, max_keys=None) for r in robots]
    zero = all(r.stay_cost == 0 for r in robots)
    return rbs, zero, not zero


def _lasso(rbs: Sequence[GfRobot], sol: cpsat.CoverSolution, zero: bool
           ) -> tuple[tuple[tuple, ...], tuple[tuple, ...]]:
    """Return the solver's walks as a lasso, assembled as the bounded route does."""
    walks, entries = zip(*(enter(rb, list(w)) for rb, w in zip(rbs, sol.walks, strict=True)),
                         strict=True)
    got = assemble(rbs, list(walks), list(entries), zero, "x", max(1, max(sol.lens, default=0)),
                   proven=False)
    return got.prefix, got.suffix


def _violations(robots: Sequence[RobotTS], conj: Sequence[frozenset[str]],
                rbs: Sequence[GfRobot], zero: bool, sol: cpsat.CoverSolution,
                opt: int) -> list[str]:
    """Return what is wrong with ``sol`` against the true suffix optimum ``opt``."""
    out = []
    if sol.suffix_lower_bound > opt:
        out.append(f"bound {sol.suffix_lower_bound} above the optimum {opt}")
    if sol.cost is None:
        return out
    served = 0
    for rb, w in zip(rbs, sol.walks, strict=True):
        for a in w:
            served |= rb.masks[a]
    if served != (1 << len(conj)) - 1:
        out.append(f"the walks miss conjuncts: served {served:b}")
    prefix, suffix = _lasso(rbs, sol, zero)
    _, cost = lasso_costs(robots, prefix, suffix)
    if cost != sol.cost:
        out.append(f"the lasso costs {cost}, the solver says {sol.cost}")
    if sol.cost < opt:
        out.append(f"cost {sol.cost} below the optimum {opt}")
    if sol.status == "OPTIMAL" and sol.cost != opt:
        out.append(f"claims the optimum with {sol.cost}, the optimum is {opt}")
    return out


@settings(suppress_health_check=[HealthCheck.filter_too_much, HealthCheck.too_slow])
@given(instances())
def test_the_model_optimum_is_the_exact_optimum(inst: Instance) -> None:
    robots, conj = inst
    cache = PlannerCache()
    exact = solve_gf(robots, conj, cache)
    _, opt = lasso_costs(robots, exact.prefix, exact.suffix)
    rbs, zero, paid = _setup(robots, conj, cache)
    sol = cpsat.solve_cover(rbs, len(conj), paid, time_limit_s=10.0, seed=0)
    assert sol.status == "OPTIMAL"
    assert sol.cost == opt and sol.suffix_lower_bound == opt
    assert _violations(robots, conj, rbs, zero, sol, opt) == []


@pytest.mark.parametrize("kind", ["paid", "any", "one"])
@pytest.mark.parametrize("seed", range(8))
def test_bound_and_cost_against_the_brute_force(seed: int, kind: str) -> None:
    """bound <= brute-force optimum <= cost, hinted with a poor plan (each key its own robot)."""
    got = _small(seed, kind)
    if got is None:
        pytest.skip("degenerate, unservable or too large for the brute force")
    robots, conj = got
    cache = PlannerCache()
    rbs, zero, paid = _setup(robots, conj, cache)
    hint = [list(range(len(rb.keys))) for rb in rbs]  # every key: feasible, rarely optimal
    sol = cpsat.solve_cover(rbs, len(conj), paid, time_limit_s=5.0, seed=seed, hint=hint)
    assert sol.cost is not None
    opt = _optimum(robots, conj, sol.cost)
    assert _violations(robots, conj, rbs, zero, sol, opt) == []
    assert sol.status == "OPTIMAL" and sol.cost == opt


def test_a_cut_search_keeps_an_honest_bound() -> None:
    """Stopped early (FEASIBLE), the bound stays below the exact optimum and the cost above."""
    robots, formula = _patrol(4, 12, 2, paid=True)
    cache = PlannerCache()
    conj = list(cache.gf_conjuncts(formula) or ())
    exact = solve_gf(robots, conj, cache)
    _, opt = lasso_costs(robots, exact.prefix, exact.suffix)
    rbs, zero, paid = _setup(robots, conj, cache)
    for limit in (0.05, 0.3):
        sol = cpsat.solve_cover(rbs, len(conj), paid, time_limit_s=limit, seed=1)
        assert _violations(robots, conj, rbs, zero, sol, opt) == []
        assert sol.suffix_lower_bound <= opt <= (sol.cost if sol.cost is not None else opt)


def test_a_known_bound_is_kept_and_used() -> None:
    """A proven bound given by the caller is returned (at least) and lets the solver stop."""
    robots, formula = _patrol(3, 10, 4, paid=True)
    cache = PlannerCache()
    conj = list(cache.gf_conjuncts(formula) or ())
    exact = solve_gf(robots, conj, cache)
    _, opt = lasso_costs(robots, exact.prefix, exact.suffix)
    rbs, zero, paid = _setup(robots, conj, cache)
    sol = cpsat.solve_cover(rbs, len(conj), paid, time_limit_s=5.0, known_bound=opt)
    assert sol.suffix_lower_bound == opt == sol.cost and sol.status == "OPTIMAL"
    assert _violations(robots, conj, rbs, zero, sol, opt) == []


def _bound_plus_one() -> tuple[object, str, object]:
    """The solver's bound, in suffix cost, one too high."""
    real = cpsat._suffix_bound
    return cpsat, "_suffix_bound", lambda *a: real(*a) + 1


def _no_first_clause() -> tuple[object, str, object]:
    """The model without its first covering clause (conjunct 0's)."""
    real = cp_model.CpModel.add_bool_or
    calls: list[int] = []

    def drop_first(self: cp_model.CpModel, *args: object) -> object:
        calls.append(1)
        return None if len(calls) == 1 else real(self, *args)

    return cp_model.CpModel, "add_bool_or", drop_first


_MUTANTS = {"bound": _bound_plus_one, "clause": _no_first_clause}


def _mutants_caught(monkeypatch: pytest.MonkeyPatch, mutate: str) -> tuple[int, int]:
    """Return (instances tried, instances whose mutated solution the checks reject)."""
    tried = caught = 0
    for seed in range(40):
        got = _small(seed, "paid")
        if got is None:
            continue
        robots, conj = got
        cache = PlannerCache()
        rbs, zero, paid = _setup(robots, conj, cache)
        honest = cpsat.solve_cover(rbs, len(conj), paid, time_limit_s=5.0)
        assert honest.cost is not None
        opt = _optimum(robots, conj, honest.cost)
        assert _violations(robots, conj, rbs, zero, honest, opt) == []
        with monkeypatch.context() as mp:
            mp.setattr(*_MUTANTS[mutate]())
            try:
                bad = cpsat.solve_cover(rbs, len(conj), paid, time_limit_s=5.0)
            except ValueError:  # the solution's own check: a bound above its cost
                caught += 1
            else:
                caught += bool(_violations(robots, conj, rbs, zero, bad, opt))
        tried += 1
        if tried == 8:
            break
    return tried, caught


def test_an_overstated_bound_is_caught(monkeypatch: pytest.MonkeyPatch) -> None:
    """Mutation: the solver's bound plus one must fail the honesty checks on every instance."""
    tried, caught = _mutants_caught(monkeypatch, "bound")
    assert tried == 8 and caught == tried  # solved to optimality: bound + 1 > optimum


def test_a_dropped_covering_clause_is_caught(monkeypatch: pytest.MonkeyPatch) -> None:
    """Mutation: without conjunct 0's clause the walks may skip it; the checks must say so."""
    tried, caught = _mutants_caught(monkeypatch, "clause")
    assert tried == 8 and caught >= 4  # where serving conjunct 0 costs something


def test_the_time_limit_holds_on_a_large_instance() -> None:
    """Eight robots, 30 shared points: the call returns within its limit (loosely: 3x)."""
    robots, formula = _patrol(8, 30, 1, paid=True, side=30)
    cache = PlannerCache()
    conj = list(cache.gf_conjuncts(formula) or ())
    rbs, _, paid = _setup(robots, conj, cache)
    limit = 0.3
    t0 = time.monotonic()
    sol = cpsat.solve_cover(rbs, len(conj), paid, time_limit_s=limit, seed=0)
    assert time.monotonic() - t0 < 3 * (limit + 0.2)
    assert sol.status != "OPTIMAL"  # far out of reach in 0.3 s: the limit, not the search, ended it
    assert sol.suffix_lower_bound >= sum(int(rb.mu) for rb in rbs)  # the trivial bound at least


def test_bad_arguments_are_refused() -> None:
    robots, formula = _patrol(1, 3, 1, paid=False)
    cache = PlannerCache()
    conj = list(cache.gf_conjuncts(formula) or ())
    rbs, _, paid = _setup(robots, conj, cache)
    with pytest.raises(ValueError, match="time_limit_s"):
        cpsat.solve_cover(rbs, len(conj), paid, time_limit_s=0.0)
    with pytest.raises(NoPlan):
        cpsat.solve_cover(rbs, len(conj) + 1, paid, time_limit_s=1.0)  # conjunct 3: no key


_NO_ORTOOLS = ("import sys; from ltlreact.planner import plan, PlannerCache; "
               "from ltlreact.ts import RobotTS; "
               "import ltlreact.planner.methods.gf_cover.bounded; "
               "line = {(x, 0): [((x + d, 0), 1) for d in (-1, 1) if 0 <= x + d < 5] "
               "for x in range(5)}; "
               "r = RobotTS.build('r1', line, start=(0, 0), stay_cost=0, "
               "labels={(1, 0): {'a'}, (4, 0): {'b'}}); "
               "p = plan([r], 'FG(F a & F b)', cache=PlannerCache()); "
               "print(p.cost_suffix, 'ortools' in sys.modules)")


def test_a_small_plan_does_not_import_ortools() -> None:
    """OR-Tools is imported on the bounded route only (its import costs a few hundred ms)."""
    out = subprocess.run([sys.executable, "-c", _NO_ORTOOLS], capture_output=True, text=True,
                         check=True, timeout=300)
    assert out.stdout.split() == ["6", "False"], out.stdout + out.stderr


# --- the bounded route with the solver (methods/gf_cover/bounded.py) --------------------------


def _exact_suffix(robots: list[RobotTS], conj: list[frozenset[str]]) -> int:
    sol = solve_gf(robots, conj, PlannerCache())
    return lasso_costs(robots, sol.prefix, sol.suffix)[1]


@pytest.mark.parametrize("paid", [False, True])
def test_the_solver_repairs_a_poor_search_and_a_weak_bound(paid: bool,
                                                           monkeypatch: pytest.MonkeyPatch
                                                           ) -> None:
    """No local search and a 2-conjunct bound: the solver's plan and bound take over."""
    robots, formula = _patrol(3, 9, 5, paid=paid)
    cache = PlannerCache()
    conj = list(cache.gf_conjuncts(formula) or ())
    opt = _exact_suffix(robots, conj)
    monkeypatch.setattr(bounded._Search, "improve", lambda self, deadline: None)
    for name in ("BOUND_CONJUNCTS", "BOUND_GROW"):
        monkeypatch.setattr(bounded, name, {"one": 2, "paid": 2, "free": 2})
    monkeypatch.setattr(bounded, "SEARCH_BUDGET_S", 10.0)  # time enough on a loaded machine
    got = bounded.solve_bounded(robots, conj, cache, seed=3)
    _, cost = lasso_costs(robots, got.prefix, got.suffix)
    assert got.solver == "OPTIMAL" and got.bound_by == "cp-sat"
    assert got.suffix_lower_bound == opt == cost


def test_the_solver_is_skipped_without_time(monkeypatch: pytest.MonkeyPatch) -> None:
    """Under :data:`bounded.CPSAT_MIN_S` of budget left, the local search's plan stands."""
    robots, formula = _patrol(3, 9, 5, paid=True)
    cache = PlannerCache()
    conj = list(cache.gf_conjuncts(formula) or ())
    for name in ("BOUND_CONJUNCTS", "BOUND_GROW"):
        monkeypatch.setattr(bounded, name, {"one": 2, "paid": 2, "free": 2})
    monkeypatch.setattr(bounded, "SEARCH_BUDGET_S", bounded.CPSAT_MIN_S / 2)
    got = bounded.solve_bounded(robots, conj, cache)
    assert got.solver == "skipped" and got.bound_by == "subset"
    _, cost = lasso_costs(robots, got.prefix, got.suffix)
    assert got.suffix_lower_bound <= _exact_suffix(robots, conj) <= cost


def test_a_model_too_large_for_the_time_is_not_built() -> None:
    """Eight robots with 90 key cells each (65,000 arcs) in 0.3 s: no model, the caller's bound."""
    robots, formula = _patrol(8, 30, 1, paid=True, side=30, keys_per=3)
    cache = PlannerCache()
    conj = list(cache.gf_conjuncts(formula) or ())
    rbs, _, paid = _setup(robots, conj, cache)
    t0 = time.monotonic()
    sol = cpsat.solve_cover(rbs, len(conj), paid, time_limit_s=0.3, known_bound=17.0)
    assert time.monotonic() - t0 < 0.3
    assert sol.status == "TOO_LARGE" and sol.cost is None and sol.suffix_lower_bound == 17.0
