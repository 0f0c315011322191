"""ltlreact.logic.bdd against explicit sets: closures, maximal elements, projection, counting."""

from __future__ import annotations

import itertools

import pytest
from hypothesis import given
from hypothesis import strategies as st

from ltlreact.logic.bdd import BDD, MAX_VARS, BddLimit
from ltlreact.logic.boolexpr import compile_condition

NAMES = ["x0", "x1", "x2", "x3", "x4"]
Vec = tuple[bool, ...]


def _le(a: Vec, b: Vec) -> bool:
    return all(x <= y for x, y in zip(a, b, strict=True))


def _read(m: BDD, f: int, names: list[str]) -> set[Vec]:
    return {tuple(a[n] for n in names) for a in m.assignments(f, names)}


@given(st.sets(st.tuples(*[st.booleans()] * len(NAMES)), max_size=10))
def test_set_operations_match_explicit_sets(sets: set[Vec]) -> None:
    m = BDD(NAMES)
    f = m.or_(*[m.cube(dict(zip(NAMES, s, strict=True))) for s in sets])
    every = list(itertools.product([False, True], repeat=len(NAMES)))
    assert _read(m, f, NAMES) == sets and m.count(f, NAMES) == len(sets)
    assert _read(m, m.down(f, NAMES), NAMES) == {v for v in every
                                                  if any(_le(v, s) for s in sets)}
    assert _read(m, m.up(f, NAMES), NAMES) == {v for v in every
                                                if any(_le(s, v) for s in sets)}
    assert _read(m, m.maximal(f, NAMES), NAMES) == {
        s for s in sets if not any(t != s and _le(s, t) for t in sets)}
    assert _read(m, m.exists(f, NAMES[3:]), NAMES[:3]) == {s[:3] for s in sets}
    if sets:
        got = m.pick(f, {n: True for n in NAMES})
        assert got is not None
        full = {n: got.get(n, True) for n in NAMES}
        assert tuple(full[n] for n in NAMES) in sets


CONDITIONS = ["x0 & !x1", "x0 | (x1 -> x2)", "!(x0 <-> x3) & x4", "x1 xor x2", "true",
              "false", "(x0 | x1) & (!x0 | x2) & (x3 | !x4)"]


@pytest.mark.parametrize("text", CONDITIONS)
def test_condition_matches_the_compiled_condition(text: str) -> None:
    m = BDD(NAMES)
    f = m.condition(text)
    ev = compile_condition(text)
    want = {v for v in itertools.product([False, True], repeat=len(NAMES))
            if ev(dict(zip(NAMES, v, strict=True)))}
    assert _read(m, f, NAMES) == want


def test_bounds_raise_a_limit() -> None:
    with pytest.raises(BddLimit):
        BDD([f"v{i}" for i in range(MAX_VARS + 1)])
    m = BDD([f"v{i}" for i in range(40)], max_nodes=50)
    with pytest.raises(BddLimit):
        m.and_(*(m.iff(m.var(f"v{i}"), m.var(f"v{i + 20}")) for i in range(20)))
