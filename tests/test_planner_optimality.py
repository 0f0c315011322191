"""Optimality claims against a brute-force lasso reference (issue 20).

Every engine and method must match :mod:`lasso_reference` (which shares no
code with the planner) wherever it claims ``optimal``, and its proven lower
bounds must not exceed the reference's optimum. Random reduced specs
``FG(phi_1) & FG(phi_2)`` hold X chains, U, W, R, M, safety and nested GF/FG
on 1-3 robots, grids up to 4x4, paid and free stays. The mutation tests
reintroduce each fault of the issue through a switch of the implementation
and check that these checks fail.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import lasso_reference as ref
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ltlreact.errors import NoPlan, NotApplicable
from ltlreact.planner import PlannerCache, fast, plan
from ltlreact.planner import rounds as rounds_mod
from ltlreact.planner.methods import keys as keys_mod
from ltlreact.planner.methods.product import search as search_mod
from ltlreact.ts import RobotTS

DATA = Path(__file__).parent / "data" / "issue20"
ENGINES = ("exact", "fast", "gf-cover", "keys", "product", "fallback")
APS = ("a", "b", "c")


# -- instances ----------------------------------------------------------------------------
def grid(w: int, h: int, blocked: frozenset[tuple[int, int]] = frozenset()):
    cells = [(x, y) for x in range(w) for y in range(h) if (x, y) not in blocked]
    return {c: [((c[0] + dx, c[1] + dy), 1) for dx, dy in ((1, 0), (-1, 0), (0, 1), (0, -1))
                if (c[0] + dx, c[1] + dy) in cells] for c in cells}


def instance(spec: list[tuple[int, int, tuple[int, int], int, dict[tuple[int, int], set[str]]]]):
    """Return (RobotTS list, reference robots) from (w, h, start, stay, labels) per robot."""
    tss, refs = [], []
    for i, (w, h, start, stay, labels) in enumerate(spec):
        moves = grid(w, h)
        tss.append(RobotTS.build(f"r{i + 1}", moves, start=start, stay_cost=stay,
                                 labels=labels))
        refs.append(ref.Robot(start, stay, moves,
                              {c: frozenset(v) for c, v in labels.items()}))
    return tss, refs


def _plans(tss, formula: str):
    """Yield (engine, plan or NoPlan) for every engine and forced method that applies."""
    for engine in ENGINES:
        cache = PlannerCache()
        try:
            if engine in ("exact", "fast"):
                yield engine, plan(tss, formula, engine=engine, cache=cache)
                continue
            buchi = cache.translate(formula)
            group = [r for r in tss if r.propositions & buchi.aps]
            if not group:
                continue
            if engine == "fallback":
                yield engine, search_mod.solve(group, buchi, cache=cache,
                                               routes=("buchi-rounds",))
            else:
                yield engine, fast.solve(group, buchi, cache=cache, methods=(engine,))
        except NotApplicable:
            continue
        except NoPlan as exc:
            yield engine, exc


def violations(tss, refs, formula: str, max_cycle: int) -> list[str]:
    """Return every claim of every engine that the reference refutes."""
    aps = set(ref.relevant_aps(formula))
    busy = [i for i, r in enumerate(tss) if r.propositions & aps]
    rrefs = [refs[i] for i in busy]
    if rrefs:
        best = ref.optimum(rrefs, formula, max_cycle)
    else:   # every robot idle: the word is the empty letter forever
        best = ref.Optimum(0, 0, ((),)) if ref.check_lasso([], formula, [], [()])[0] else None
    out: list[str] = []
    for engine, p in _plans(tss, formula):
        if isinstance(p, NoPlan):
            if best is not None:
                out.append(f"{engine}: NoPlan, the reference has {best}")
            continue
        names = [tss[i].name for i in busy]
        # path_of pads a robot the plan leaves idle (it stays, at no cost): if the formula
        # needed it, the validity or cost check below says so
        jpre = [tuple(p.path_of(n)[0][k] for n in names) for k in range(p.prefix_length)] \
            if names else []
        jsuf = [tuple(p.path_of(n)[1][k] for n in names) for k in range(p.suffix_length)] \
            if names else [()]
        if rrefs:
            ok, cpre, csuf = ref.check_lasso(rrefs, formula, jpre, jsuf)
            if not ok or (cpre, csuf) != (p.cost_prefix, p.cost_suffix):
                out.append(f"{engine}: plan invalid or costs wrong {(ok, cpre, csuf)} vs "
                           f"{(p.cost_prefix, p.cost_suffix)}")
                continue
        if best is None:    # the plan's cycle is longer than the reference looks
            continue
        tag = f"{engine} ({p.stats.get('method', '')}/{p.stats.get('automaton', '')})"
        if p.optimal and (p.cost_suffix, p.cost_prefix) > (best.suffix, best.prefix):
            out.append(f"{tag}: claims optimal ({p.cost_suffix}, {p.cost_prefix}), "
                       f"the reference has ({best.suffix}, {best.prefix})")
        lb = p.cost_suffix - p.gap
        slb = float(p.stats.get("suffix_lower_bound", lb))
        if lb > best.suffix or slb > best.suffix:
            out.append(f"{tag}: suffix lower bound {max(lb, slb)} > optimum {best.suffix}")
        plb = p.stats.get("prefix_lower_bound")
        if plb is not None and slb >= best.suffix and float(plb) > best.prefix:
            out.append(f"{tag}: prefix lower bound {plb} > optimum {best.prefix}")
    return out


# -- the cases ----------------------------------------------------------------------
def x_chain():
    return instance([(2, 1, (0, 0), 1, {(0, 0): {"a", "b"}})]), "FG(F(a & X X X b))"


def entry():
    blocked = frozenset({(1, 1)})
    moves = grid(4, 3, blocked)
    labels = {(0, 0): {"a"}, (2, 2): {"b"}, (3, 1): {"c"}}
    ts = RobotTS.build("r1", moves, start=(2, 0), stay_cost=0, labels=labels)
    r = ref.Robot((2, 0), 0, moves, {c: frozenset(v) for c, v in labels.items()})
    return ([ts], [r]), "FG(F b & F a & G(c -> a))"


def test_x_chain_suffix_is_one_stay() -> None:
    (tss, refs), f = x_chain()
    best = ref.optimum(refs, f, 4)
    assert best is not None and (best.suffix, best.prefix) == (1, 0)
    for engine in ("exact", "fast"):
        p = plan(tss, f, engine=engine)
        assert (p.cost_suffix, p.cost_prefix, p.optimal) == (1, 0, True), engine
    assert violations(tss, refs, f, 4) == []


def test_entry_prefix_is_zero() -> None:
    (tss, refs), f = entry()
    best = ref.optimum(refs, f, 8)
    assert best is not None and (best.suffix, best.prefix) == (8, 0)
    for engine in ("exact", "fast"):
        p = plan(tss, f, engine=engine)
        assert (p.cost_suffix, p.cost_prefix, p.optimal) == (8, 0, True), engine
    assert violations(tss, refs, f, 8) == []


@pytest.mark.parametrize(("name", "cost"), [("x_chain", {"prefix": 0, "suffix": 1}),
                                            ("entry", {"prefix": 0, "suffix": 8})])
def test_cli_regressions(name: str, cost: dict[str, int]) -> None:
    exe = shutil.which("ltlreact") or str(Path(__file__).parents[1] / ".venv/bin/ltlreact")
    for engine in ("exact", "fast"):
        out = subprocess.run([exe, "plan", str(DATA / f"{name}.yaml"), "--engine", engine,
                              "--json"], capture_output=True, text=True, check=True).stdout
        got = json.loads(out)
        groups = got if isinstance(got, list) else [got]
        assert [(g["cost"], g["optimal"], g["gap"], g["unproven"]) for g in groups] == \
            [(cost, True, 0.0, None)], engine


# -- random reduced specs -------------------------------------------------------------------
@st.composite
def phis(draw, depth: int = 3) -> str:
    if depth == 0 or draw(st.integers(0, 3)) == 0:
        a = draw(st.sampled_from(APS))
        return a if draw(st.booleans()) else f"!{a}"
    op = draw(st.sampled_from(["!", "&", "|", "X", "XXX", "F", "G", "U", "W", "R", "M",
                               "GF", "FG", "->"]))
    x = draw(phis(depth - 1))
    if op in ("!", "X", "F", "G", "GF", "FG"):
        return f"{op}({x})"
    if op == "XXX":
        return f"F({x} & X X X {draw(phis(0))})"
    return f"({x}) {op} ({draw(phis(depth - 1))})"


@st.composite
def problems(draw, max_robots: int = 3, max_side: int = 3):
    n = draw(st.integers(1, max_robots))
    side = max(2, max_side - n + 1)
    spec = []
    for _ in range(n):
        w, h = draw(st.integers(1, side)), draw(st.integers(1, side))
        if w * h == 1:
            w = 2
        cells = [(x, y) for x in range(w) for y in range(h)]
        labels: dict[tuple[int, int], set[str]] = {}
        for a in draw(st.lists(st.sampled_from(APS), min_size=1, max_size=3, unique=True)):
            for c in draw(st.lists(st.sampled_from(cells), min_size=1, max_size=2, unique=True)):
                labels.setdefault(c, set()).add(a)
        spec.append((w, h, draw(st.sampled_from(cells)), draw(st.sampled_from([0, 1])), labels))
    # two queries, each active under its own sensor valuation: FG(phi_1) & FG(phi_2)
    queries = [draw(phis()) for _ in range(2)]
    active = draw(st.sampled_from([(0,), (1,), (0, 1)]))
    formula = " & ".join(f"FG({queries[i]})" for i in active)
    return spec, formula


def _cycle_bound(spec) -> int:
    joint = 1
    for w, h, *_ in spec:
        joint *= w * h
    return 6 if joint <= 9 else (5 if joint <= 16 else 4)


def _run(spec, formula: str) -> list[str]:
    tss, refs = instance(spec)
    return violations(tss, refs, formula, _cycle_bound(spec))


@settings(max_examples=25, deadline=None, derandomize=True, database=None)
@given(problems(max_robots=2, max_side=3))
def test_engines_match_the_lasso_reference(case) -> None:
    spec, formula = case
    assert _run(spec, formula) == []


@pytest.mark.slow
@settings(max_examples=300, deadline=None, derandomize=True, database=None)
@given(problems(max_robots=3, max_side=4))
def test_engines_match_the_lasso_reference_broad(case) -> None:
    spec, formula = case
    assert _run(spec, formula) == []


# -- mutations: each fault of issue 20, reintroduced, must be caught ------------------------
def test_mutation_paying_for_every_round_is_caught(monkeypatch: pytest.MonkeyPatch) -> None:
    (tss, refs), f = x_chain()
    assert violations(tss, refs, f, 4) == []
    monkeypatch.setattr(rounds_mod, "ASSUME_ONE_ROUND", True)
    monkeypatch.setattr(search_mod, "REDUCE_ROUNDS", False)
    monkeypatch.setattr(keys_mod, "REDUCE_ROUNDS", False)
    assert any("claims optimal" in v for v in violations(tss, refs, f, 4))


_FRESH = """
import json, sys
import test_planner_optimality as t
from ltlreact.planner import plan, rounds
from ltlreact.planner.methods.product import search
mutant = sys.argv[1] == "mutant"
rounds.ASSUME_ONE_ROUND, search.JOINT_PREFIX = mutant, not mutant
(tss, refs), f = t.entry()
p = plan(tss, f, engine="exact")
print(json.dumps([p.cost_suffix, p.cost_prefix, p.optimal]))
"""


def test_mutation_prefix_over_product_entries_is_caught() -> None:
    # Spot numbers its automaton states by the process's history, which decides ties among
    # product entries: a fresh process replays the run (Spot's NBA, entries ranked
    # by the product prefix, as before the fix)
    (_, refs), f = entry()
    best = ref.optimum(refs, f, 8)
    assert best is not None
    got = {}
    # a fresh translation, not one read back from the on-disk cache of translations (whose
    # state numbers come from the process that wrote it)
    env = dict(os.environ, LTLREACT_NO_CACHE="1")
    for kind in ("fixed", "mutant"):
        out = subprocess.run([sys.executable, "-c", _FRESH, kind], capture_output=True,
                             text=True, check=True, cwd=Path(__file__).parent,
                             env=env).stdout
        suffix, prefix, optimal = json.loads(out)
        got[kind] = optimal and (suffix, prefix) > (best.suffix, best.prefix)
    assert got == {"fixed": False, "mutant": True}


def test_mutation_fallback_claiming_optimal_is_caught(monkeypatch: pytest.MonkeyPatch) -> None:
    # Spot's NBA of this X chain accepts the one-stay cycle only after four rounds (four
    # cells' worth of cost), and the 4-cycle it finds has no shorter root
    spec = [(2, 1, (0, 0), 1, {(0, 0): {"a"}})]
    f = "FG(F(!a & X X X !a))"
    assert _run(spec, f) == []
    monkeypatch.setattr(search_mod, "FALLBACK_CLAIMS", True)
    assert any(v.startswith("fallback") and "claims optimal" in v for v in _run(spec, f))
