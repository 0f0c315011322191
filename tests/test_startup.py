"""Start-up: ``ltlreact VERB`` imports its module only; small plans load no numba or numpy."""

from __future__ import annotations

import json
import random
import subprocess
import sys
from pathlib import Path

import pytest
from grid_helpers import connected_grid, grid_moves

from ltlreact.cli.main import COMMANDS, _parser
from ltlreact.errors import NoPlan
from ltlreact.planner import PlannerCache, methods, plan
from ltlreact.planner.methods import gf_cover
from ltlreact.planner.methods.keys import native as keys_native
from ltlreact.ts import RobotTS

_PROBE = ("import sys; from ltlreact.cli.main import _parser; _parser(['plan', 'spec.yaml']); "
          "print(sorted(m for m in ('numba', 'matplotlib', 'monitors', 'networkx', "
          "'ltlreact.sim', 'ltlreact.cli.simulate_cmd') if m in sys.modules))")


def test_plan_parser_imports_no_heavy_module() -> None:
    out = subprocess.run([sys.executable, "-c", _PROBE], capture_output=True, text=True,
                         check=True, timeout=120)
    assert out.stdout.strip() == "[]", out.stdout


@pytest.mark.parametrize("argv", [["--help"], ["plna"], [], ["-h", "plan"]])
def test_help_and_unknown_verbs_still_list_every_verb(argv: list[str]) -> None:
    parser = _parser(argv)
    text = parser.format_help()
    assert all(name in text for name in COMMANDS)


def test_a_verb_alone_parses_as_before() -> None:
    args = _parser(["plan", "s.yaml", "--json"]).parse_args(["plan", "s.yaml", "--json"])
    assert args.command == "plan" and args.json


# --- small instances never load numba; both kernel routes give the same plan -------------

_SMALL_SPEC = """version: 1
workspace: {grid: {size: [6, 5], obstacles: [[2, 2], [3, 2]]}}
robots:
  r1: {start: [0, 0], motion: 4, stay_cost: 0}
  r2: {start: [5, 4], motion: 4, stay_cost: 0}
propositions:
  a: {cells: [[0, 4]], robots: [r1, r2]}
  b: {cells: [[5, 0]], robots: [r1, r2]}
  c: {cells: [[3, 3], [1, 1]], robots: [r1]}
sensors: {}
queries: [{name: q, when: "true", then: "F a & F b & F c"}]
"""

_PLAN_PROBE = ("import sys, json; from ltlreact.cli.main import main; import ltlreact.planner"
               ".methods as m; {setup}; code = main(['plan', sys.argv[1], '--json']); "
               "print(json.dumps(sorted(x for x in ('numba', 'matplotlib', "
               "'ltlreact.planner.methods.gf_cover._kernels') if x in sys.modules)), "
               "file=sys.stderr); sys.exit(code)")


def _plan_process(tmp_path: Path, setup: str = "pass") -> tuple[list[dict[str, object]], list[str]]:
    spec = tmp_path / "spec.yaml"
    spec.write_text(_SMALL_SPEC, encoding="utf-8")
    out = subprocess.run([sys.executable, "-c", _PLAN_PROBE.format(setup=setup), str(spec)],
                         capture_output=True, text=True, timeout=300, check=False)
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout), json.loads(out.stderr.strip().splitlines()[-1])


def test_a_small_plan_loads_neither_numba_nor_the_compiled_kernels(tmp_path: Path) -> None:
    groups, loaded = _plan_process(tmp_path)
    assert loaded == []
    assert groups[0]["cost"] == {"prefix": 5, "suffix": 8}   # the exact engine's optimum


# (the numpy route: gf-cover's plain-Python route would plan this small instance itself)
_NUMPY_ROUTE = "import ltlreact.planner.methods.gf_cover as g; g.USE_PLAIN = False; "


@pytest.mark.parametrize("setup", [_NUMPY_ROUTE + "m.INTERPRET_MAX_WORK['gf_cover'] = -1",
                                   _NUMPY_ROUTE + "m.INTERPRET_BUDGET['gf_cover'] = 1000"])
def test_past_the_threshold_the_compiled_kernels_are_loaded(tmp_path: Path, setup: str) -> None:
    small, _ = _plan_process(tmp_path)
    groups, loaded = _plan_process(tmp_path, setup)
    assert loaded == ["ltlreact.planner.methods.gf_cover._kernels", "numba"]
    assert [g["cost"] for g in groups] == [g["cost"] for g in small]
    assert [(g["prefix"], g["suffix"]) for g in groups] == [(g["prefix"], g["suffix"])
                                                            for g in small]


def test_the_work_estimate_counts_elements_conjunct_sets_and_sources() -> None:
    import numpy as np

    a = np.zeros((3, 4))
    assert methods._work(("x", "y"), (a, [1, 2])) == 14
    assert methods._work(("k", "x"), (np.int64(3), a)) == 13 << 3   # a numpy scalar is one element
    assert methods._work(("indptr", "srcs"), (a, np.arange(5))) == 17 * 5
    assert methods._work(("x",), (7,)) == 1


def _grid_robots(seed: int, n: int, stay: int) -> list[RobotTS]:
    rng = random.Random(seed)
    w, h = rng.randint(4, 8), rng.randint(3, 7)
    cells = connected_grid(rng, w, h, 6)
    moves = grid_moves(cells)
    robots = []
    for i in range(n):
        labels: dict[tuple[int, int], set[str]] = {}
        for prop in ("a", "b", "c", "d"):
            for c in rng.sample(cells, k=rng.randint(0 if i else 1, 2)):
                labels.setdefault(c, set()).add(prop)
        robots.append(RobotTS.build(f"r{i}", moves, start=rng.choice(cells), stay_cost=stay,
                                    labels=labels, propositions={"a", "b", "c", "d"}))
    return robots


def _plans(monkeypatch: pytest.MonkeyPatch, limit: int, cases: list[tuple[int, int, int]],
           formula: str) -> list[tuple[object, ...]]:
    monkeypatch.setattr(methods, "USE_LOADED", False)
    monkeypatch.setattr(gf_cover, "USE_PLAIN", False)   # the kernels' routes, both with numpy
    monkeypatch.setitem(methods.INTERPRET_MAX_WORK, "gf_cover", limit)
    out: list[tuple[object, ...]] = []
    for seed, n, stay in cases:
        try:
            p = plan(_grid_robots(seed, n, stay), formula, cache=PlannerCache())
        except NoPlan as exc:
            out.append(("no plan", exc.message))
            continue
        assert p.stats.get("method") == "gf-cover"
        out.append((p.cost_prefix, p.cost_suffix, p.optimal, p.prefix, p.suffix))
    return out


@pytest.mark.parametrize("formula", ["FG(F a & F b & F c)", "GF a & GF (b | d) & GF c & GF d"])
def test_interpreted_and_compiled_kernels_plan_the_same(monkeypatch: pytest.MonkeyPatch,
                                                        formula: str) -> None:
    cases = [(seed, n, stay) for seed in range(6) for n, stay in ((1, 0), (2, 0), (3, 0),
                                                                   (2, 1), (3, 1))]
    interpreted = _plans(monkeypatch, 10**12, cases, formula)
    compiled = _plans(monkeypatch, -1, cases, formula)
    assert interpreted == compiled
    assert sum(isinstance(x[0], int) for x in compiled) >= len(cases) // 2


def test_kernels_of_an_unknown_method_are_refused() -> None:
    with pytest.raises(ValueError, match="no compiled kernels"):
        methods.kernels("product")


# --- keys: small instances search in plain Python, with the compiled search's lasso --------

_KEYS_PROBE = """
import json, sys
import ltlreact.planner.methods.keys as keys
{setup}
from ltlreact.planner import plan
from ltlreact.ts import RobotTS
moves = {{(x, y): [((x + dx, y + dy), 1) for dx, dy in ((1, 0), (-1, 0), (0, 1), (0, -1))
                   if 0 <= x + dx < 9 and 0 <= y + dy < 9] for x in range(9) for y in range(9)}}
r1 = RobotTS.build("r1", moves, start=(0, 0), stay_cost=0,
                   labels={{(8, 8): {{"g", "g1"}}, (0, 8): {{"u1"}}}})
r2 = RobotTS.build("r2", moves, start=(8, 0), stay_cost=0,
                   labels={{(8, 8): {{"g", "g2"}}, (4, 0): {{"u2"}}}})
f = "GF g & G(g1 -> X(!g1 U u1)) & G(g2 -> X(!g2 U u2)) & G(g -> (g1 & g2))"
p = plan([r1, r2], f)
print(json.dumps({{"method": p.stats["method"], "cost": [p.cost_prefix, p.cost_suffix],
                  "lasso": repr((p.prefix, p.suffix)), "optimal": p.optimal,
                  "search": p.stats["search"], "numba": "numba" in sys.modules,
                  "numpy": "numpy" in sys.modules}}))
"""


def _keys_plan(setup: str) -> dict[str, object]:
    out = subprocess.run([sys.executable, "-c", _KEYS_PROBE.format(setup=setup)],
                         capture_output=True, text=True, timeout=300, check=False)
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout.strip().splitlines()[-1])


_C_BUILT = keys_native.CKEYS is not None


def test_a_small_keys_plan_loads_no_numba_and_matches_the_compiled_search() -> None:
    plain = _keys_plan("keys.USE_C = False")
    compiled = _keys_plan("keys.USE_C = False; keys.REFERENCE_MAX = -1")
    assert plain["method"] == compiled["method"] == "keys"
    assert (plain["search"], compiled["search"]) == ("python", "numba")
    assert plain["numba"] is False and compiled["numba"] is True
    assert plain["cost"] == compiled["cost"] and plain["lasso"] == compiled["lasso"]
    assert plain["optimal"] == compiled["optimal"]
    if not _C_BUILT:
        return
    c = _keys_plan("pass")   # the default route with the C kernel: every size, no numpy
    assert c["search"] == "c" and c["numba"] is False and c["numpy"] is False
    assert (c["cost"], c["lasso"], c["optimal"]) == (plain["cost"], plain["lasso"],
                                                     plain["optimal"])


def test_keys_uses_the_compiled_search_past_its_bound_or_once_loaded(
        monkeypatch: pytest.MonkeyPatch) -> None:
    from ltlreact.planner.methods import keys
    from ltlreact.ts import RobotTS
    moves = {(x, 0): [((x + d, 0), 1) for d in (-1, 1) if 0 <= x + d < 40] for x in range(40)}
    labels = {(x, 0): {"a"} for x in range(0, 40, 2)}
    r = RobotTS.build("r", moves, start=(1, 0), stay_cost=0, labels=labels)
    monkeypatch.delitem(sys.modules, "ltlreact.planner.methods.keys._kernels", raising=False)
    assert keys.use_compiled([r], {"a"}, 4) is False          # 21 x 4 = 84 pairs
    assert keys.use_compiled([r, r, r], {"a"}, 4) is True      # 21^3 x 4
    assert keys.use_compiled([r], {"b"}, 4) is False           # no key cell but the start
    monkeypatch.setitem(sys.modules, "ltlreact.planner.methods.keys._kernels", sys)
    assert keys.use_compiled([r], {"a"}, 4) is True
    # the C kernel, when built, runs at every size; without it (USE_C off) use_compiled decides
    assert keys.search_route([r], {"a"}, 4) == ("c" if _C_BUILT else "numba")
    monkeypatch.setattr(keys, "USE_C", False)
    assert keys.search_route([r], {"a"}, 4) == "numba"
    monkeypatch.delitem(sys.modules, "ltlreact.planner.methods.keys._kernels")
    assert keys.search_route([r], {"a"}, 4) == "python"
    assert keys.search_route([r, r, r], {"a"}, 4) == "numba"


# --- MT*-like instances: `ltlreact plan` imports neither numpy nor numba --------------------

_GATHER = [[2, 4], [4, 2], [4, 6], [6, 4]]
_UPLOAD = [[0, 0], [8, 8]]


def _mtstar_like(robots: int, query: str) -> str:
    """Return a spec shaped like benchmarks/plan_cli.py's (a 9x9 map of our own, not MT*'s)."""
    starts = ([0, 1], [8, 7], [8, 1])[:robots]
    names = [f"r{i + 1}" for i in range(robots)]
    everyone = ", ".join(names)
    props = {"p1": (_UPLOAD, everyone), "p2": (_GATHER, everyone)}
    for j, cell in enumerate(_GATHER):
        props[f"p{3 + j}"] = ([cell], everyone)
    for i, name in enumerate(names):   # each robot's own gather and upload propositions
        props[f"p{9 + 8 * i}"] = (_GATHER, name)
        props[f"p{10 + 8 * i}"] = (_UPLOAD, name)
    gather = [f"p{9 + 8 * i}" for i in range(robots)]
    upload = [f"p{10 + 8 * i}" for i in range(robots)]
    formula = {"phi2": " & ".join(["G F p2", *(f"G({g} -> X(!{g} U {u}))"
                                               for g, u in zip(gather, upload, strict=True)),
                                   f"G(p2 -> ({' & '.join(gather)}))"]),
               "phi5": "G(F p3 & F p4 & F p5 & F p6)", "Q0": "G F p1 & G F p2"}[query]
    lines = ["version: 1", "workspace:", "  grid:", "    size: [9, 9]",
             "    obstacles: [[3, 3], [5, 5], [6, 6], [1, 7], [7, 1], [2, 2]]",
             "robots:"]
    lines += [f"  {n}: {{start: {s}, motion: 4, move_cost: 1, stay_cost: 0}}"
              for n, s in zip(names, starts, strict=True)]
    lines.append("propositions:")
    lines += [f"  {p}: {{cells: {cells}, robots: [{who}]}}" for p, (cells, who) in props.items()]
    lines += ["sensors: {}", "queries:", f'  - {{name: {query}, when: "true", then: "{formula}"}}']
    return "\n".join(lines) + "\n"


@pytest.mark.parametrize("robots", [2, 3])
@pytest.mark.parametrize("query", ["phi2", "phi5", "Q0"])
def test_mtstar_like_plans_import_neither_numpy_nor_numba(tmp_path: Path, robots: int,
                                                          query: str) -> None:
    spec = tmp_path / f"r{robots}-{query}.yaml"
    spec.write_text(_mtstar_like(robots, query), encoding="utf-8")
    ltlreact = Path(sys.executable).parent / "ltlreact"   # the installed command, as it runs
    out = subprocess.run([sys.executable, "-c", _RUN_AND_LIST, str(ltlreact), "plan", str(spec),
                          "--json"], capture_output=True, text=True, timeout=300, check=False)
    assert out.returncode == 0, out.stderr[-3000:]
    loaded = json.loads(out.stderr.strip().splitlines()[-1])
    assert "ltlreact.planner.fast" in loaded["planner"]   # the probe saw the planner run
    assert loaded["heavy"] == []
    if query == "phi2":   # the keys method: on the C kernel whenever it is built
        assert ("ltlreact.planner.methods.keys._ckeys" in loaded["planner"]) == _C_BUILT
    (group,) = json.loads(out.stdout)
    # the same plan as the numpy and numba routes (gf-cover on numpy, keys on numba)
    forced = subprocess.run([sys.executable, "-c", _FORCED, str(spec)], capture_output=True,
                            text=True, timeout=300, check=False)
    assert forced.returncode == 0, forced.stderr[-3000:]
    (other,) = json.loads(forced.stdout)
    assert group["engine"] == other["engine"] == "fast"
    assert [group[k] for k in _SAME] == [other[k] for k in _SAME]


#: runs the script argv[1] with the remaining arguments, then lists what it imported
_RUN_AND_LIST = (
    "import json, runpy, sys\n"
    "script = sys.argv[1]; sys.argv = sys.argv[1:]\n"
    "try:\n"
    "    runpy.run_path(script, run_name='__main__')\n"
    "except SystemExit as exc:\n"
    "    code = exc.code\n"
    "else:\n"
    "    code = 0\n"
    "print(json.dumps({'heavy': sorted(m for m in sys.modules if m.split('.')[0] in "
    "('numpy', 'numba')), 'planner': sorted(m for m in sys.modules "
    "if m.startswith('ltlreact.planner'))}), file=sys.stderr)\n"
    "sys.exit(code)\n")
_SAME = ("cost", "prefix", "suffix", "optimal", "gap", "lower_bound")
_FORCED = ("import sys; import ltlreact.planner.methods.gf_cover as g; "
           "import ltlreact.planner.methods.keys as k; g.USE_PLAIN = False; k.USE_C = False; "
           "k.REFERENCE_MAX = -1; "
           "from ltlreact.cli.main import main; sys.exit(main(['plan', sys.argv[1], '--json']))")
