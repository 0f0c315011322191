"""The keys search's C kernel (``_ckeys``) against the plain-Python reference.

The C kernel must return exactly the reference's abstract graph (the nodes
in discovery order, d0, par0, the edges by source, pending moves and
targets) and its cycle, and so the same lasso through ``solve_keys``; past
``max_states`` and past a deadline it stops as the other routes do, and a
malformed table is a ValueError naming the column, never a crash. The
extension must be built wherever a C compiler is present.
"""

from __future__ import annotations

import math
import shutil
import subprocess
import sys
import time
from array import array
from typing import Any

import pytest
from hypothesis import HealthCheck, event, given, settings
from test_fast_keys_compiled import _line, _mtstar_like_phi2, instances

from ltlreact.errors import NoPlan, PlannerLimit
from ltlreact.planner.cache import PlannerCache
from ltlreact.planner.graphs import SearchTimeout
from ltlreact.planner.methods.keys import native, solve_keys
from ltlreact.planner.methods.keys.abstraction import (
    AbstractGraph,
    Expander,
    Holds,
    KeyRobot,
    StateLimit,
    Stepper,
    as_list,
)
from ltlreact.planner.methods.keys.reference import best_cycle, explore
from ltlreact.planner.methods.keys.tables import FlatTables, flat_tables
from ltlreact.ts import RobotTS

CACHE = PlannerCache()

needs_c = pytest.mark.skipif(native.CKEYS is None, reason="the _ckeys extension is not built")


def test_the_extension_is_built_where_a_c_compiler_is() -> None:
    if not (shutil.which("cc") or shutil.which("gcc")):
        pytest.skip("no C compiler on PATH: the install skips the optional _ckeys extension")
    assert native.CKEYS is not None, (
        "a C compiler is present but ltlreact.planner.methods.keys._ckeys did not import: "
        "reinstall (pip install -e .) and read the build's warning")


def _setup(robots: list[RobotTS], formula: str) -> tuple[Expander, list[KeyRobot], list[Any],
                                                          FlatTables | None]:
    """Return what solve_keys searches: the expander, key robots, starts and flat tables."""
    buchi = CACHE.translate(formula)
    group = [r for r in robots if r.propositions & buchi.aps] or robots[:1]
    product = Stepper(buchi)
    rbs = [KeyRobot(r, buchi.aps, [], None) for r in group]
    ex = Expander(rbs, product, Holds(product))
    letter0 = frozenset().union(*(rb.lab[0] for rb in rbs))
    starts = [(q2, t) for q2, (_, t) in ex.holds.long(buchi.init, letter0, 1).items()]
    return ex, rbs, starts, flat_tables(ex, sorted(buchi.aps), buchi.num_states)


def _columns(g: AbstractGraph, n: int) -> tuple[Any, ...]:
    tg = g.tgts if isinstance(g.tgts, list) else g.tgts.tolist()
    return ([g.node(i) for i in range(len(g.d0))], list(g.d0), list(g.par0), g.init_hold,
            as_list(g.ptr), as_list(g.dst), as_list(g.cost), as_list(g.acc),
            as_list(g.pending), [tuple(t) for t in tg])


def _ref_cycle(g: AbstractGraph, rbs: list[KeyRobot]) -> object:
    tg = g.tgts if isinstance(g.tgts, list) else g.tgts.tolist()
    return best_cycle(g.ptr, g.dst, g.cost, g.acc, g.d0, as_list(g.pending),
                      [tuple(t) for t in tg], rbs, g.adj)


def _both(robots: list[RobotTS], formula: str, max_states: int = 20_000) -> tuple[Any, Any]:
    """Return (reference, C) graph columns and cycles, or the exception type both raise."""
    ex, rbs, starts, ft = _setup(robots, formula)
    assert ft is not None
    out = []
    for run in (lambda: explore(ex, starts, len(rbs), max_states, None),
                lambda: native.explore_native(ft, starts, max_states, None)):
        try:
            g = run()
        except StateLimit:
            out.append(StateLimit)
            continue
        cyc = _ref_cycle(g, rbs) if g.adj is not None else native.best_cycle_native(g, rbs)
        out.append((_columns(g, len(rbs)), cyc))
    return out[0], out[1]


@needs_c
@settings(deadline=None, max_examples=200,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(instances())
def test_c_graph_and_cycle_equal_the_reference(inst: tuple[list[RobotTS], str]) -> None:
    robots, formula = inst
    if not any(r.propositions & CACHE.translate(formula).aps for r in robots):
        return
    ref, got = _both(robots, formula)
    event("limit" if ref is StateLimit else "no cycle" if ref[1] is None else "cycle")
    assert got == ref


@needs_c
@pytest.mark.parametrize("robots", [1, 2, 3])
def test_c_graph_and_cycle_equal_the_reference_on_mtstar_shapes(robots: int) -> None:
    rs, formula = _mtstar_like_phi2(robots)
    ref, got = _both(rs, formula, max_states=100_000)
    assert ref is not StateLimit and ref[1] is not None
    assert got == ref


def _solve(robots: list[RobotTS], formula: str, **kw: Any) -> object:
    buchi = CACHE.translate(formula)
    group = [r for r in robots if r.propositions & buchi.aps]
    try:
        return solve_keys(group, buchi, max_states=20_000,
                          prefix_independent=formula.startswith("FG("), **kw)
    except (NoPlan, PlannerLimit) as exc:
        return type(exc)


@needs_c
@settings(deadline=None, max_examples=100,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(instances())
def test_solve_keys_on_the_c_kernel_gives_the_reference_lasso(
        inst: tuple[list[RobotTS], str]) -> None:
    robots, formula = inst
    if not any(r.propositions & CACHE.translate(formula).aps for r in robots):
        return
    ref = _solve(robots, formula, compiled=False)
    got = _solve(robots, formula, kernel="c")
    if isinstance(got, type):
        assert got == ref
        return
    assert not isinstance(ref, type)
    assert got.search == "c" and ref.search == "python"   # type: ignore[attr-defined]
    assert (got.prefix, got.suffix, got.abstract_states, got.abstract_edges,   # type: ignore[attr-defined]
            got.prefix_optimal) == (ref.prefix, ref.suffix, ref.abstract_states,  # type: ignore[attr-defined]
                                    ref.abstract_edges, ref.prefix_optimal)  # type: ignore[attr-defined]


@needs_c
def test_c_search_stops_at_max_states_and_the_deadline() -> None:
    r = RobotTS.build("r", _line(30), start=0, stay_cost=0, labels={0: {"a"}, 29: {"b"}})
    buchi = CACHE.translate("G F a & G F b")
    assert solve_keys([r], buchi, kernel="c").suffix
    with pytest.raises(PlannerLimit, match="more than 2 states"):
        solve_keys([r], buchi, kernel="c", max_states=2)
    with pytest.raises(PlannerLimit, match="time limit"):
        solve_keys([r], buchi, kernel="c", deadline=time.monotonic() - 1)
    with pytest.raises(NoPlan):
        solve_keys([r], CACHE.translate("G F a & G !a"), kernel="c")


@needs_c
def test_the_c_deadline_is_read_on_the_monotonic_clock_during_the_search() -> None:
    rs, formula = _mtstar_like_phi2(3)
    ex, rbs, starts, ft = _setup(rs, formula)
    assert ft is not None
    g = native.explore_native(ft, starts, 10**6, time.monotonic() + 60)   # far: no effect
    assert len(g.d0) > 256   # enough pops that the clock is read
    with pytest.raises(SearchTimeout):   # passed already: stops at the first clock reading
        native.explore_native(ft, starts, 10**6, time.monotonic() - 1e-3)
    with pytest.raises(StateLimit):
        native.explore_native(ft, starts, len(g.d0) - 1, None)
    assert len(native.explore_native(ft, starts, len(g.d0), None).d0) == len(g.d0)


# --- malformed tables: ValueError naming the column ----------------------------------------

_EXPLORE_COLS = ("radix", "gbase", "grp_ptr", "grp_mask", "opt_ptr", "o_new", "o_cost", "o_rs",
                 "o_ready", "pos_r", "pos_b", "pos_tgt", "pos_pend", "letters", "step_ok",
                 "pl_row", "pl_pre", "pl_per", "pe_ptr", "pe_q2", "pe_acc", "pe_t", "pe_long",
                 "left0", "init_q")


def _explore_args(ft: FlatTables, starts: list[Any]) -> dict[str, Any]:
    pc = ft.plans
    cols = {name: getattr(pc if hasattr(pc, name) else ft, name) for name in _EXPLORE_COLS
            if name != "init_q"}
    out: dict[str, Any] = {k: (v if isinstance(v, bytes) else array("q", v))
                           for k, v in cols.items()}
    out["init_q"] = array("q", [q for q, _ in starts])
    return out


def _call_explore(args: dict[str, Any], nq: int) -> Any:
    assert native.CKEYS is not None
    return native.CKEYS.explore(*(args[k] for k in _EXPLORE_COLS), nq, 10**6, math.inf)


def _mutants(args: dict[str, Any]) -> list[tuple[str, str, Any]]:
    """Return (column, what, mutated column) for targeted breakages of valid tables."""
    out: list[tuple[str, str, Any]] = []

    def setat(col: str, i: int, value: int, what: str) -> None:
        a = array("q", args[col])
        a[i] = value
        out.append((col, what, a))

    out.append(("o_cost", "truncated", array("q", args["o_cost"][:-1])))
    out.append(("pe_q2", "truncated", array("q", args["pe_q2"][:-1])))
    out.append(("grp_ptr", "truncated", array("q", args["grp_ptr"][:-1])))
    out.append(("step_ok", "truncated", args["step_ok"][:-1]))
    setat("o_new", 0, 10**6, "out of range")
    setat("o_ready", len(args["o_ready"]) - 1, -1, "out of range")
    setat("pe_q2", 0, 99, "out of range")
    setat("grp_ptr", 1, 10**6, "out of range")
    setat("opt_ptr", len(args["opt_ptr"]) - 1, 10**6, "past its column")
    setat("pe_ptr", 0, 1, "not starting at 0")
    setat("o_cost", 0, -1, "negative")
    setat("pos_b", 0, 10**9, "out of range")
    setat("pe_acc", 0, 2, "not 0/1")
    setat("init_q", 0, -1, "out of range")
    setat("pl_per", 0, 0, "zero period")
    setat("gbase", 0, 5, "not the running sum")
    setat("letters", 0, 10**12, "unsorted")
    out.append(("o_rs", "float elements", array("d", [0.0] * len(args["o_rs"]))))
    out.append(("radix", "not a buffer", [1, 2, 3]))
    return out


@needs_c
def test_malformed_explore_tables_raise_value_error_naming_the_column() -> None:
    rs, formula = _mtstar_like_phi2(2)
    _, _, starts, ft = _setup(rs, formula)
    assert ft is not None
    args = _explore_args(ft, starts)
    assert _call_explore(args, ft.nq)[0] == 0   # the valid tables
    for col, what, bad in _mutants(args):
        broken = dict(args, **{col: bad})
        if col == "pl_per" and not ft.plans.step_ok[0]:
            continue   # the cell is not read: not malformed
        with pytest.raises(ValueError, match=col) as info:
            _call_explore(broken, ft.nq)
        assert col in str(info.value), (col, what, info.value)
    with pytest.raises(ValueError, match="nq"):
        _call_explore(args, 0)


@needs_c
def test_malformed_cycle_tables_raise_value_error_naming_the_column() -> None:
    rs, formula = _mtstar_like_phi2(2)
    _, rbs, starts, ft = _setup(rs, formula)
    assert ft is not None and native.CKEYS is not None
    g = native.explore_native(ft, starts, 10**6, None)
    n, kmax = len(rbs), max(len(rb.cells) for rb in rbs)
    ok = dict(ptr=g.ptr, dst=g.dst, cost=g.cost, acc=g.acc, d0=array("q", g.d0),
              pending=g.pending, tgts=array("q", [x for row in g.tgts.tolist() for x in row]),
              fars=array("d", [1.0] * (n * kmax * kmax)))
    order = ("ptr", "dst", "cost", "acc", "d0", "pending", "tgts", "fars")

    def call(cols: dict[str, Any], nn: int = n, kk: int = kmax) -> Any:
        assert native.CKEYS is not None
        return native.CKEYS.cycle(*(cols[k] for k in order), nn, kk)

    assert call(ok)[0] is True

    def setat(col: str, i: int, value: Any) -> dict[str, Any]:
        a = array(ok[col].typecode, ok[col])
        a[i] = value
        return dict(ok, **{col: a})

    cases = [("dst", setat("dst", 3, len(g.d0))), ("dst", setat("dst", 0, -1)),
             ("ptr", setat("ptr", 2, 0)), ("ptr", dict(ok, ptr=ok["ptr"][:-1])),
             ("cost", dict(ok, cost=ok["cost"][:-1])), ("cost", setat("cost", 0, -5)),
             ("acc", setat("acc", 0, 3)), ("tgts", setat("tgts", 0, kmax)),
             ("tgts", dict(ok, tgts=ok["tgts"][:-1])), ("fars", setat("fars", 0, math.nan)),
             ("fars", dict(ok, fars=ok["fars"][:-1])), ("d0", dict(ok, d0=ok["d0"][:-1])),
             ("pending", setat("pending", 0, -1))]
    for col, cols in cases:
        with pytest.raises(ValueError, match=col):
            call(cols)
    with pytest.raises(ValueError, match="tgts"):
        call(ok, nn=n + 1)


@needs_c
def test_the_c_kernel_loads_without_numpy_and_fast() -> None:
    probe = ("import sys, time; t = time.perf_counter(); "
             "import ltlreact.planner.methods.keys._ckeys; "
             "print(time.perf_counter() - t, 'numpy' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True,
                         check=True, timeout=120)
    seconds, numpy_loaded = out.stdout.split()
    assert numpy_loaded == "False"
    assert float(seconds) < 0.5   # the package's parents included; the module itself ~1 ms


# --- the key robots' searches (KeyRobot._search) in C ---------------------------------------

def _robot_tables(r: RobotTS, aps: frozenset[str], c_paths: bool,
                  monkeypatch: pytest.MonkeyPatch) -> tuple[Any, ...]:
    from ltlreact.planner.methods.keys import abstraction

    monkeypatch.setattr(abstraction, "C_PATHS", c_paths)
    rb = KeyRobot(r, aps, [], PlannerCache() if c_paths else None)
    return rb.cells, rb.hops, rb.via, rb.paths, rb.far, dict(rb._found)


@needs_c
@settings(deadline=None, max_examples=150,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much,
                                 HealthCheck.function_scoped_fixture])
@given(inst=instances())
def test_c_key_searches_equal_the_python_ones(inst: tuple[list[RobotTS], str],
                                              monkeypatch: pytest.MonkeyPatch) -> None:
    robots, formula = inst
    aps = CACHE.translate(formula).aps
    for r in robots:
        with monkeypatch.context() as m:
            assert _robot_tables(r, aps, True, m) == _robot_tables(r, aps, False, m)


@needs_c
def test_c_key_searches_on_a_large_map_with_an_unlabelled_start(
        monkeypatch: pytest.MonkeyPatch) -> None:
    rs, formula = _mtstar_like_phi2(3)
    aps = CACHE.translate(formula).aps
    for r in rs:
        assert not r.label(r.start)   # the start is left for good, and re-entered by searches
        assert _robot_tables(r, aps, True, monkeypatch) == _robot_tables(r, aps, False,
                                                                         monkeypatch)


@needs_c
def test_malformed_key_path_tables_raise_value_error() -> None:
    assert native.CKEYS is not None
    ptr, nbr, tgt, src = array("q", [0, 1, 2]), array("q", [1, 0]), bytes(2), array("q", [0])
    assert native.CKEYS.key_paths(ptr, nbr, tgt, src)[0].tolist() == [0, 0]
    for col, args in (("nbr", (ptr, array("q", [1, 2]), tgt, src)),
                      ("nbr_ptr", (array("q", [0, 3, 2]), nbr, tgt, src)),
                      ("is_target", (ptr, nbr, bytes(1), src)),
                      ("sources", (ptr, nbr, tgt, array("q", [-1])))):
        with pytest.raises(ValueError, match=col):
            native.CKEYS.key_paths(*args)


def _options_columns(ex: Expander, ft: FlatTables) -> tuple[list[int], ...]:
    """Return the option columns built from Expander.options at every position (the definition)."""
    grp_ptr, grp_mask, opt_ptr, o_new, o_cost, o_rs, o_ready = [0], [], [0], [], [], [], []
    aps = sorted(ex.product.buchi.aps)
    for i, local in enumerate(ft.pos_of):
        lid = {p: j for j, p in enumerate(local)}
        for p in local:
            for lab, os in ex.options(i, p):
                grp_mask.append(sum(1 << aps.index(a) for a in lab))
                for x, c, r, ready in os:
                    o_new.append(lid[x])
                    o_cost.append(c)
                    o_rs.append(r)
                    o_ready.append(lid[ready])
                opt_ptr.append(len(o_new))
            grp_ptr.append(len(grp_mask))
    return grp_ptr, grp_mask, opt_ptr, o_new, o_cost, o_rs, o_ready


@settings(deadline=None, max_examples=150,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(instances())
def test_flat_option_columns_equal_the_expanders_options(inst: tuple[list[RobotTS], str],
                                                         ) -> None:
    robots, formula = inst
    ex, _, _, ft = _setup(robots, formula)
    assert ft is not None
    got = tuple(getattr(ft, k).tolist() for k in ("grp_ptr", "grp_mask", "opt_ptr", "o_new",
                                                 "o_cost", "o_rs", "o_ready"))
    assert got == _options_columns(ex, ft)


@needs_c
@settings(deadline=None, max_examples=100,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(instances())
def test_c_start_trees_equal_bfs_tree(inst: tuple[list[RobotTS], str]) -> None:
    from ltlreact.planner.graphs import bfs_tree
    from ltlreact.planner.methods.keys.abstraction import StartTree, start_tree

    for r in inst[0]:
        want = bfs_tree(r)
        got = start_tree(r, PlannerCache())
        assert isinstance(got, StartTree)
        for node in r.moves:
            if node in want:
                assert got[node] == want[node]
            else:
                with pytest.raises(KeyError):
                    got[node]


@needs_c
def test_malformed_bfs_tables_raise_value_error() -> None:
    assert native.CKEYS is not None
    ptr, nbr = array("q", [0, 1, 1, 1]), array("q", [1])
    dist, par = native.CKEYS.bfs(ptr, nbr, 0)
    assert (dist.tolist(), par.tolist()) == ([0, 1, -1], [-1, 0, -1])
    with pytest.raises(ValueError, match="source"):
        native.CKEYS.bfs(ptr, nbr, 3)
    with pytest.raises(ValueError, match="nbr"):
        native.CKEYS.bfs(ptr, array("q", [7]), 0)


@needs_c
def test_the_c_kernel_leaks_nothing_on_any_path() -> None:
    """Repeated calls (results, StateLimit, the deadline, malformed tables) keep memory flat.

    tracemalloc traces PyMem allocations, so it sees both the kernel's own
    buffers and any Python object left with a reference too many.
    """
    import gc
    import tracemalloc

    rs, formula = _mtstar_like_phi2(2)
    ex, rbs, starts, ft = _setup(rs, formula)
    assert ft is not None and native.CKEYS is not None
    args = _explore_args(ft, starts)
    broken = dict(args, o_new=array("q", [10**6]) * len(args["o_new"]))
    g = native.explore_native(ft, starts, 10**6, None)
    cyc = (array("q", g.ptr), g.dst, g.cost, g.acc, array("q", g.d0), g.pending,
           array("q", [x for row in g.tgts.tolist() for x in row]))
    kmax = max(len(rb.cells) for rb in rbs)
    fars = array("d", [0.0]) * (len(rbs) * kmax * kmax)
    ig = ex.rbs[0]
    graph = abstraction_int_graph(ig.ts)

    def round_() -> None:
        native.best_cycle_native(native.explore_native(ft, starts, 10**6, None), rbs)
        for limit, deadline in ((3, None), (10**6, time.monotonic() - 1)):
            with pytest.raises((StateLimit, SearchTimeout)):
                native.explore_native(ft, starts, limit, deadline)
        with pytest.raises(ValueError):
            _call_explore(broken, ft.nq)
        with pytest.raises(ValueError):
            native.CKEYS.cycle(*cyc[:-1], array("q", [-1]) * len(cyc[-1]), fars, len(rbs), kmax)  # type: ignore[union-attr]
        native.CKEYS.key_paths(graph[2], graph[3], bytes(len(graph[1])), array("q", [0, 1]))  # type: ignore[union-attr]
        native.CKEYS.bfs(graph[2], graph[3], 0)  # type: ignore[union-attr]

    for _ in range(5):
        round_()
    gc.collect()
    tracemalloc.start()
    try:
        for _ in range(3):
            round_()
        gc.collect()
        before = tracemalloc.get_traced_memory()[0]
        for _ in range(60):
            round_()
        gc.collect()
        grown = tracemalloc.get_traced_memory()[0] - before
    finally:
        tracemalloc.stop()
    assert grown < 64 * 1024, f"{grown} bytes more after 60 rounds"


def abstraction_int_graph(ts: RobotTS) -> Any:
    from ltlreact.planner.methods.keys.abstraction import _int_graph

    got = _int_graph(ts)
    assert got is not None
    return got


def _phi2_four_robots() -> tuple[list[RobotTS], str]:
    """Return a 4-robot phi2 on the 9x9 map (41k abstract states: ~0.1 s in C)."""
    from grid_helpers import box_moves

    blocked = frozenset({(3, 3), (5, 5), (6, 6), (1, 7), (7, 1), (2, 2)})
    moves = box_moves(9, 9, blocked, 1)
    gather, upload = ((2, 4), (4, 2), (4, 6), (6, 4)), ((0, 0), (8, 8))
    robots = []
    for i, start in enumerate(((0, 1), (8, 7), (8, 1), (1, 8))):
        labels: dict[tuple[int, int], set[str]] = {}
        for c in gather:
            labels.setdefault(c, set()).update({"p2", f"g{i}"})
        for c in upload:
            labels.setdefault(c, set()).add(f"u{i}")
        robots.append(RobotTS.build(f"r{i + 1}", moves, start=start, stay_cost=0,
                                    labels=labels))
    parts = ["G F p2", *(f"G(g{i} -> X(!g{i} U u{i}))" for i in range(4)),
             "G(p2 -> (g0 & g1 & g2 & g3))"]
    return robots, " & ".join(parts)


@needs_c
@pytest.mark.skipif(not hasattr(__import__("signal"), "setitimer"), reason="no setitimer")
def test_ctrl_c_stops_a_long_c_search() -> None:
    import signal

    rs, formula = _phi2_four_robots()
    _, _, starts, ft = _setup(rs, formula)
    assert ft is not None

    def interrupt(signum: int, frame: object) -> None:
        raise KeyboardInterrupt

    old = signal.signal(signal.SIGALRM, interrupt)
    try:
        t0 = time.perf_counter()
        full = native.explore_native(ft, starts, 10**7, None)
        whole = time.perf_counter() - t0
        assert len(full.d0) > 20_000
        signal.setitimer(signal.ITIMER_REAL, whole / 10)
        t0 = time.perf_counter()
        with pytest.raises(KeyboardInterrupt):
            native.explore_native(ft, starts, 10**7, None)
        assert time.perf_counter() - t0 < 0.6 * whole   # stopped inside the search
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


_MEMORY_PROBE = """
import resource, sys
sys.path.insert(0, {tests!r})
from test_keys_ckernel import _phi2_four_robots, _setup
from ltlreact.planner.methods.keys import native
robots, formula = _phi2_four_robots()
_, _, starts, ft = _setup(robots, "FG(" + formula + ")")   # 67k states, 10M edges: ~1 GB
size = next(int(x.split()[1]) for x in open("/proc/self/status") if x.startswith("VmSize:"))
resource.setrlimit(resource.RLIMIT_AS, ((size << 10) + (200 << 20), resource.RLIM_INFINITY))
try:
    native.explore_native(ft, starts, 10**8, None)
except MemoryError:
    print("MemoryError")
print("alive", len([0] * 1000))
"""


@needs_c
@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc/self/status")
def test_running_out_of_memory_in_c_is_a_clean_memory_error() -> None:
    from pathlib import Path

    probe = _MEMORY_PROBE.format(tests=str(Path(__file__).parent))
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True,
                         timeout=300, check=False)
    assert out.returncode == 0, out.stderr[-2000:]
    assert out.stdout.split() == ["MemoryError", "alive", "1000"]


def test_moves_too_costly_for_the_kernels_plan_in_python() -> None:
    r = RobotTS.build("r", {x: [(x + d, 2 ** 31) for d in (-1, 1) if 0 <= x + d < 4]
                            for x in range(4)}, start=0, stay_cost=0,
                      labels={0: {"a"}, 3: {"b"}})
    buchi = CACHE.translate("G F a & G F b")
    _, _, _, ft = _setup([r], "G F a & G F b")
    assert ft is None   # past the C kernel's cost range: no tables
    sol = solve_keys([r], buchi)
    assert sol.search == "python"
    assert sol.suffix == solve_keys([r], buchi, compiled=False).suffix
