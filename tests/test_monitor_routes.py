"""Differential tests: route (a) Spot == route (b) own evaluator on random specs and lassos."""

from __future__ import annotations

import numpy as np
import spot
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from monitors.bounds import Bounds
from monitors.check import check
from monitors.lasso import Word, evaluate
from monitors.ltl import Formula, ap, to_spot
from monitors.spec import Spec
from monitors.spot_route import compress, part_values, satisfies
from monitors.trace import parse_trace
from monitors.tracefile import trace_lines

SENSORS = ("s1", "s2")
PROPS = ("p", "q")
CELLS = [(x, y) for x in range(3) for y in range(2)]


def boolean(atoms: tuple[str, ...]) -> st.SearchStrategy[Formula]:
    return st.recursive(
        st.sampled_from([ap(x) for x in atoms]),
        lambda sub: st.one_of(
            sub.map(lambda f: Formula("not", (f,))),
            st.tuples(st.sampled_from(["and", "or"]), sub, sub).map(
                lambda t: Formula(t[0], (t[1], t[2])))),
        max_leaves=3)


def temporal(atoms: tuple[str, ...]) -> st.SearchStrategy[Formula]:
    return st.recursive(
        st.sampled_from([ap(x) for x in atoms]),
        lambda sub: st.one_of(
            st.tuples(st.sampled_from(["not", "X", "F", "G"]), sub).map(
                lambda t: Formula(t[0], (t[1],))),
            st.tuples(st.sampled_from(["and", "or", "U", "W", "R"]), sub, sub).map(
                lambda t: Formula(t[0], (t[1], t[2])))),
        max_leaves=4)


def cell_text(c: tuple[int, int]) -> str:
    return f"[{c[0]}, {c[1]}]"


@st.composite
def fragment_specs(draw: st.DrawFn) -> Spec:
    lines = ["workspace: {grid: {size: [3, 2]}}", "robots:"]
    for r in ("r1", "r2"):
        lines.append(f"  {r}: {{start: {cell_text(draw(st.sampled_from(CELLS)))}, "
                     f"motion: {draw(st.sampled_from([4, 8]))}}}")
    lines.append("propositions:")
    for p in PROPS:
        cells = draw(st.lists(st.sampled_from(CELLS), min_size=1, max_size=3, unique=True))
        robots = draw(st.lists(st.sampled_from(["r1", "r2"]), min_size=1, max_size=2,
                               unique=True))
        lines.append(f"  {p}: {{cells: [{', '.join(map(cell_text, cells))}], "
                     f"robots: [{', '.join(robots)}]}}")
    lines.append("sensors: {s1: true, s2: false}")
    lines.append("queries:")
    for i in range(draw(st.integers(1, 3))):
        psi = to_spot(draw(boolean(SENSORS)))
        phi = to_spot(draw(temporal(PROPS)))
        lines.append(f"  - {{name: q{i}, when: '{psi}', then: '{phi}'}}")
    return Spec.from_text("\n".join(lines) + "\n", "random.yaml")


@st.composite
def lasso_lines(draw: st.DrawFn, spec: Spec) -> list[str]:
    n = draw(st.integers(1, 9))
    k = draw(st.integers(0, n - 1))
    sensors = [{s: draw(st.booleans()) for s in SENSORS} for _ in range(n)]
    robots = [{r: draw(st.sampled_from(CELLS)) for r in ("r1", "r2")} for _ in range(n)]
    return trace_lines(spec, sensors, [{}] * n, robots, k)


@given(st.data())
def test_routes_agree_on_random_fragment_specs(data: st.DataObject) -> None:
    spec = data.draw(fragment_specs())
    trace = parse_trace(data.draw(lasso_lines(spec)), spec)
    both = check(spec, trace, route="both")  # raises RouteDisagreement on a mismatch
    own = check(spec, trace, route="own")
    by_spot = check(spec, trace, route="spot")
    assert [q.verdict for q in own.queries] == [q.verdict for q in by_spot.queries]
    assert own.verdict == by_spot.verdict == both.verdict
    assert both.verdict in ("satisfied", "violated")
    assert (both.verdict == "satisfied") == all(q.verdict == "satisfied" for q in both.queries)


@st.composite
def stuttering_words(draw: st.DrawFn) -> Word:
    """Words with long runs of equal letters and repeated loop periods."""
    blocks = draw(st.lists(st.tuples(st.frozensets(st.sampled_from(PROPS)), st.integers(1, 4)),
                           min_size=1, max_size=5))
    letters = [s for s, m in blocks for _ in range(m)]
    reps = draw(st.integers(1, 3))
    k = draw(st.integers(0, len(letters) - 1))
    letters = letters[:k] + letters[k:] * reps
    return Word.from_letters(letters, k, PROPS)


def direct(f: Formula, w: Word) -> bool:
    aut = spot.translate(spot.formula.Not(spot.formula(to_spot(f))))
    for x in PROPS:
        aut.register_ap(x)
    lt = [" & ".join(x if w.values[x][i] else f"!{x}" for x in PROPS) for i in range(w.n)]
    assert w.loop_start is not None
    pre = "".join(x + "; " for x in lt[: w.loop_start])
    word = spot.parse_word(pre + "cycle{" + "; ".join(lt[w.loop_start:]) + "}", aut.get_dict())
    return not aut.intersects(word.as_automaton())


@given(temporal(PROPS), stuttering_words())
def test_compression_keeps_spots_verdict(f: Formula, w: Word) -> None:
    assert satisfies(f, w) == direct(f, w) == bool(evaluate(f, w)[f][0])


def test_compress_is_exact_without_stutter() -> None:
    # x a (y a)^omega == x (a y)^omega; (uu)^omega == u^omega
    assert compress(np.array([5, 1, 2, 1, 2, 1, 2]), 1, stutter=False) == ([5], [1, 2])
    assert compress(np.array([1, 2, 2]), 2, stutter=False) == ([1], [2])
    # with X, runs of letters are kept
    assert compress(np.array([1, 1, 1, 2, 2]), 3, stutter=False) == ([1, 1, 1], [2])
    assert compress(np.array([1, 1, 1, 2, 2]), 3, stutter=True) == ([1], [2])


def test_next_formula_is_not_stutter_compressed() -> None:
    # a a (b)^omega satisfies X a; collapsing the run would make it false
    w = Word.from_letters([{"p"}, {"p"}, set()], 2, PROPS)
    f = Formula("X", (ap("p"),))
    assert satisfies(f, w) is True
    assert direct(f, w) is True


@given(st.lists(temporal(PROPS), min_size=2, max_size=3), stuttering_words())
def test_conjunction_is_checked_conjunct_by_conjunct(fs: list[Formula], w: Word) -> None:
    f = Formula("and", tuple(fs))
    memo: dict[Formula, bool] = {}
    verdict = satisfies(f, w, memo=memo)
    # the whole conjunction, translated at once, gives the same verdict
    assert verdict == direct(f, w) == bool(evaluate(f, w)[f][0])
    assert memo[f] == verdict
    # the conjuncts checked before the first failing one are remembered
    for g in fs:
        if g in memo:
            assert memo[g] == direct(g, w)
        if not direct(g, w):
            assert memo.get(g, False) is False
            break
    memo[f] = not verdict  # the memo is trusted: a stored verdict is returned as is
    assert satisfies(f, w, memo=memo) is (not verdict)


@st.composite
def lasso_words(draw: st.DrawFn) -> Word:
    letters = draw(st.lists(st.frozensets(st.sampled_from(PROPS)), min_size=1, max_size=8))
    k = draw(st.integers(0, len(letters) - 1))
    return Word.from_letters(letters, k, PROPS)


@given(temporal(PROPS), st.one_of(stuttering_words(), lasso_words()))
def test_part_values_are_the_verdicts_on_every_suffix(f: Formula, w: Word) -> None:
    # Spot's verdict at every position at once equals the own evaluator's
    assert part_values(f, w).tolist() == evaluate(f, w)[f].tolist()


@given(st.lists(temporal(PROPS), min_size=1, max_size=3), st.integers(1, 3),
       st.one_of(stuttering_words(), lasso_words()))
def test_the_parts_method_agrees_with_the_whole_automaton(fs: list[Formula], cut: int,
                                                          w: Word) -> None:
    # nested, so that parts are cut at every depth
    f = fs[0]
    for g in fs[1:]:
        f = Formula("U", (Formula("F", (f,)), Formula("G", (g,))))
    whole = satisfies(f, w, method="whole")
    assert satisfies(f, w, method="parts", part_temporal=cut) == whole
    assert whole == bool(evaluate(f, w)[f][0])


@given(st.data())
def test_routes_agree_with_the_parts_method_on_random_specs(data: st.DataObject) -> None:
    spec = data.draw(fragment_specs())
    trace = parse_trace(data.draw(lasso_lines(spec)), spec)
    parts = check(spec, trace, route="both", method="parts")  # raises on a disagreement
    assert parts.verdict == check(spec, trace, route="own").verdict
    assert parts.verdict_from == "both"


@settings(max_examples=8, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.data())
def test_a_time_bounded_check_in_a_worker_gives_the_same_verdicts(data: st.DataObject) -> None:
    # the Spot route in a child process (pickled words, streamed verdicts) == in process
    spec = data.draw(fragment_specs())
    trace = parse_trace(data.draw(lasso_lines(spec)), spec)
    here = check(spec, trace, route="both")
    there = check(spec, trace, route="both", bounds=Bounds.uniform(120.0))
    assert there.route_status["spot"].finished and there.route_status["own"].finished
    assert [q.verdict for q in there.queries] == [q.verdict for q in here.queries]
    assert there.verdict == here.verdict and there.verdict_from == "both"
