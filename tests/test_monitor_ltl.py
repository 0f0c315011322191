"""Route (b) against Spot on random LTL formulas (the full grammar) and random lassos."""

from __future__ import annotations

import numpy as np
import pytest
import spot
from hypothesis import given
from hypothesis import strategies as st

from monitors.errors import FormulaError
from monitors.lasso import Word, evaluate, evaluate_fixpoint
from monitors.ltl import Formula, ap, parse, to_spot

ATOMS = ("a", "b", "c")

formulas = st.recursive(
    st.sampled_from([ap(x) for x in ATOMS] + [Formula("true"), Formula("false")]),
    lambda sub: st.one_of(
        st.tuples(st.sampled_from(["not", "X", "F", "G"]), sub).map(
            lambda t: Formula(t[0], (t[1],))),
        st.tuples(st.sampled_from(["and", "or", "implies", "equiv", "xor", "U", "W", "R", "M"]),
                  sub, sub).map(lambda t: Formula(t[0], (t[1], t[2])))),
    max_leaves=7)


@st.composite
def words(draw: st.DrawFn, finite: bool = False) -> Word:
    n = draw(st.integers(1, 7))
    k = None if finite else draw(st.integers(0, n - 1))
    vals = {x: np.array(draw(st.lists(st.booleans(), min_size=n, max_size=n)), dtype=np.bool_)
            for x in ATOMS}
    return Word(n, k, vals)


def spot_verdict(f: Formula, w: Word) -> bool:
    """Check ``w`` with Spot directly, without the monitor's compression."""
    aut = spot.translate(spot.formula.Not(spot.formula(to_spot(f))))
    for x in ATOMS:
        aut.register_ap(x)

    def letter(i: int) -> str:
        return " & ".join(x if w.values[x][i] else f"!{x}" for x in ATOMS)

    assert w.loop_start is not None
    pre = "; ".join(letter(i) for i in range(w.loop_start))
    cyc = "; ".join(letter(i) for i in range(w.loop_start, w.n))
    text = (pre + "; " if pre else "") + "cycle{" + cyc + "}"
    word = spot.parse_word(text, aut.get_dict())
    return not aut.intersects(word.as_automaton())


@given(formulas, words())
def test_own_evaluator_agrees_with_spot(f: Formula, w: Word) -> None:
    assert bool(evaluate(f, w)[f][0]) == spot_verdict(f, w)


@given(formulas, st.one_of(words(), words(finite=True)))
def test_closed_form_equals_explicit_fixpoint(f: Formula, w: Word) -> None:
    fast = evaluate(f, w)
    slow = evaluate_fixpoint(f, w)
    for g in f.subformulas():
        assert fast[g].tolist() == slow[g], str(g)


@given(formulas)
def test_printing_round_trips_through_spot_and_own_parser(f: Formula) -> None:
    ours = to_spot(f)
    assert parse(ours) == parse(str(f)) or spot.are_equivalent(spot.formula(ours),
                                                               spot.formula(str(f)))
    assert spot.are_equivalent(spot.formula(ours), spot.formula(str(f)))


@pytest.mark.parametrize("text", [
    "a U b U c", "a -> b -> c", "a U b & c", "F a U b", "!a U b", "a & b | c", "a xor b | c",
    "a <-> b -> c", "a -> b <-> c", "a W b R c", "Fa&Gb", "X!a", "GFXa", "Fp1 & Gfollow",
    "G(!b3 -> F((F p10) W b3))", "a M b", "□(b ⇒ ◇ p) ∧ ○ q", "a => b", "~a || b && c",
    "true U a", "1 & 0 | a", "a xor b & c", "a | b xor c", '"Goal" & F "Xy"',
])
def test_parser_reads_like_spot(text: str) -> None:
    ours = parse(text)
    norm = text
    for sym, rep in {"□": " G ", "◇": " F ", "○": " X ", "∧": " & ", "⇒": " -> "}.items():
        norm = norm.replace(sym, rep)
    assert spot.formula(to_spot(ours)) == spot.formula(norm)


@pytest.mark.parametrize("text", ["a &", "(a | b", "a b", "{a}", "G", ""])
def test_parser_rejects_with_position(text: str) -> None:
    with pytest.raises(FormulaError, match="formula"):
        parse(text)


def test_finite_semantics_of_next_and_until() -> None:
    w = Word.from_letters([{"a"}, {"a"}], None, ATOMS)
    v = evaluate(parse("X a"), w)
    assert v[parse("X a")].tolist() == [True, False]
    assert evaluate(parse("a U b"), w)[parse("a U b")].tolist() == [False, False]
    assert evaluate(parse("a W b"), w)[parse("a W b")].tolist() == [True, True]
