"""Route (a): the verdict of Spot on a lasso word, every letter a full valuation.

The word of the trace is checked against the automaton of the negated formula
(``aut(!f)`` intersects the word's one-run automaton iff the word violates
``f``). Every letter is the conjunction, over all atoms of ``f``, of the atom
or its negation: a letter that leaves an atom open would make Spot answer
"some completion of the letter satisfies", which is not the trace's verdict.

Before the check the lasso is shortened only in ways that keep its verdict for
the formula checked (:func:`compress`):

1. the loop is replaced by its primitive root (``(uu)^omega = u^omega``) and
   prefix letters equal to the loop's last letter are rotated into the loop
   (``x a (y a)^omega = x (a y)^omega``): the infinite word is unchanged, so
   the verdict of every LTL formula is;
2. only when Spot proves the formula stutter-invariant
   (``spot.is_stutter_invariant``; every ``X``-free formula is), maximal
   blocks of repeated letters are collapsed to one letter. The collapsed word
   is stutter-equivalent to the original, and a stutter-invariant formula
   cannot tell stutter-equivalent words apart. A formula with ``X`` that Spot
   does not prove stutter-invariant is checked on the uncompressed lasso;
3. only when Spot proves ``f == X f`` (prefix independence; every fragment
   query ``G(psi -> F(phi W !psi)) == (FG psi -> FG phi)`` is), the prefix is
   dropped: ``u v^omega |= f`` iff ``v^omega |= f``.

A conjunction is checked conjunct by conjunct (``w |= f & g`` iff ``w |= f``
and ``w |= g``), each against the automaton of its own negation, translated
once per formula and cached, on a word over that conjunct's atoms only (the
letters restricted to a conjunct's atoms are still full valuations of every
atom it has). Checking ``Phi`` as one formula would instead pair the word over
all of Phi's atoms with the union of every query's ``!Phi_i`` automaton: the
product grows with the sum of all the automata times the word, for each query,
and Phi's verdict is then computed twice.

References: Spot 2.13 (``twa_word``, ``is_stutter_invariant``); Peled &
Wilke, "Stutter-invariant temporal properties are expressible without the
next-time operator", IPL 63(5), 1997.
"""

from __future__ import annotations

import functools
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from monitors.errors import MonitorError
from monitors.lasso import Word
from monitors.ltl import Formula, to_spot

__all__ = ["available", "require", "spot_version", "compress", "satisfies", "is_valid",
           "is_unsatisfiable"]

try:  # pragma: no cover - exercised by the environment
    import spot  # isort: skip
    import buddy  # isort: skip

    _SPOT_ERROR: Exception | None = None
except Exception as exc:  # noqa: BLE001 - any failure to import means "missing"
    spot = None
    buddy = None
    _SPOT_ERROR = exc


def available() -> bool:
    """Return whether Spot's Python bindings import."""
    return spot is not None


def spot_version() -> str | None:
    """Return Spot's version, or None without Spot."""
    return str(spot.version()) if spot is not None else None


def require() -> None:
    """Raise :class:`MonitorError` (exit 2, with the fix) when Spot does not import."""
    if spot is None:
        raise MonitorError(f"Spot's Python bindings are not installed ({_SPOT_ERROR})",
                           hint="install spottl, or run with --route own")


@functools.lru_cache(maxsize=256)
def _formula(text: str) -> Any:
    require()
    return spot.formula(text)


@functools.lru_cache(maxsize=256)
def _negated_automaton(f: Formula) -> Any:
    """Return a generalized Büchi automaton of ``!f``, translated once per formula.

    Little simplification and no degeneralization: the product with a word
    needs neither, and ``"Buchi"`` took 14 s on ws40_12+4's ``patrol_uav``
    (sixteen ``F``), against 10 ms.
    """
    return spot.translate(spot.formula.Not(_formula(to_spot(f))), "low", "any")


@functools.lru_cache(maxsize=256)
def _stutter_invariant(g: Formula) -> bool:
    """Return whether ``g`` is proven stutter-invariant (a conjunction: every conjunct)."""
    if g.op == "and":
        return all(_stutter_invariant(a) for a in g.args)
    f = _formula(to_spot(g))
    if f.is_syntactic_stutter_invariant():
        return True
    return bool(spot.is_stutter_invariant(f))


#: Formulas with more temporal operators than this are not tried for prefix
#: independence: ``are_equivalent`` translates ``g`` and ``X g`` both ways, which for
#: ws40_4+1's sixteen-``F`` ``patrol_uav`` did not finish in 15 minutes. The test is only
#: a shortcut (the prefix can then be dropped); without it the word keeps its prefix.
PREFIX_TEST_MAX_TEMPORAL = 8


@functools.lru_cache(maxsize=256)
def _prefix_independent(g: Formula) -> bool:
    """Return whether Spot proves ``g == X g`` (then ``u w |= g`` iff ``w |= g``)."""
    if g.op == "and":
        return all(_prefix_independent(a) for a in g.args)
    temporal = sum(1 for h in g.subformulas() if not h.is_boolean())
    if temporal > PREFIX_TEST_MAX_TEMPORAL:
        return False
    f = _formula(to_spot(g))
    return bool(spot.are_equivalent(f, spot.formula.X(f)))


def _primitive_period(seq: Sequence[int]) -> int:
    """Return the least ``p`` dividing ``len(seq)`` with ``seq`` made of copies of ``seq[:p]``."""
    n = len(seq)
    fail = [0] * n  # Knuth-Morris-Pratt failure function
    j = 0
    for i in range(1, n):
        while j and seq[i] != seq[j]:
            j = fail[j - 1]
        if seq[i] == seq[j]:
            j += 1
        fail[i] = j
    p = n - fail[-1]
    return p if n % p == 0 else n


def _destutter(seq: NDArray[np.int64]) -> NDArray[np.int64]:
    if len(seq) == 0:
        return seq
    keep = np.ones(len(seq), dtype=np.bool_)
    keep[1:] = seq[1:] != seq[:-1]
    return seq[keep]


def compress(ids: NDArray[np.int64], loop_start: int, *,
             stutter: bool) -> tuple[list[int], list[int]]:
    """Return ``(prefix, loop)`` letter ids of a shorter lasso with the same verdict.

    ``stutter`` allows collapsing repeated letters (only for stutter-invariant
    formulas).

    >>> compress(np.array([0, 1, 2, 1, 2]), 1, stutter=False)
    ([0], [1, 2])
    >>> compress(np.array([0, 1, 2, 1, 2]), 3, stutter=False)
    ([0], [1, 2])
    >>> compress(np.array([0, 0, 1, 1, 0]), 2, stutter=True)
    ([], [0, 1])
    """
    prefix = ids[:loop_start]
    loop = ids[loop_start:]
    if stutter:
        prefix, loop = _destutter(prefix), _destutter(loop)
        if len(loop) > 1 and loop[0] == loop[-1]:
            loop = loop[:-1]  # (a y a)^omega and a (y a)^omega are stutter-equivalent
    pre = [int(x) for x in prefix]
    lp = [int(x) for x in loop]
    lp = lp[: _primitive_period(lp)]
    while pre and pre[-1] == lp[-1]:
        pre.pop()
        lp = [lp[-1]] + lp[:-1]
    if stutter:
        while len(pre) > 0 and pre[-1] == lp[0]:
            pre.pop()
    return pre, lp


def _letters(columns: list[NDArray[np.bool_]], n: int
             ) -> tuple[NDArray[np.int64], NDArray[np.bool_]]:
    """Return per-position letter ids and the distinct letters (rows of atom values)."""
    if not columns:
        return np.zeros(n, dtype=np.int64), np.zeros((1, 0), dtype=np.bool_)
    matrix = np.stack(columns, axis=1)
    if len(columns) <= 62:
        codes = matrix.astype(np.int64) @ (np.int64(1) << np.arange(len(columns),
                                                                    dtype=np.int64))
        uniq, first, inverse = np.unique(codes, return_index=True, return_inverse=True)
        return np.asarray(inverse, dtype=np.int64).reshape(-1), matrix[first]
    letters, inverse = np.unique(matrix, axis=0, return_inverse=True)
    return np.asarray(inverse, dtype=np.int64).reshape(-1), letters


def satisfies(f: Formula, word: Word, *, memo: dict[Formula, bool] | None = None) -> bool:
    """Return Spot's verdict: whether the lasso ``word`` satisfies ``f``.

    A conjunction is decided conjunct by conjunct (first failing one stops).
    ``memo`` keeps the verdicts found on this ``word`` (pass the same dict for
    the same word only), so Phi after its queries costs nothing.
    """
    require()
    if word.loop_start is None:
        raise MonitorError("Spot's route needs a lasso word")
    if memo is not None and f in memo:
        return memo[f]
    if f.op == "and":
        verdict = all(satisfies(g, word, memo=memo) for g in f.args)
    else:
        verdict = _satisfies_one(f, word)
    if memo is not None:
        memo[f] = verdict
    return verdict


def _satisfies_one(f: Formula, word: Word) -> bool:
    """Return whether ``word`` satisfies ``f``: one product with the automaton of ``!f``."""
    aut = _negated_automaton(f)
    atoms = sorted(f.atoms())
    start = word.loop_start
    if start is None:
        raise MonitorError("Spot's route needs a lasso word")
    first = 0
    if _prefix_independent(f):  # u v^omega |= f  iff  v^omega |= f
        first, start = start, 0
    ids, letters = _letters([word.atom(a)[first:] for a in atoms], word.n - first)
    prefix, loop = compress(ids, start, stutter=_stutter_invariant(f))
    bvars = [buddy.bdd_ithvar(aut.register_ap(a)) for a in atoms]
    cache: dict[int, Any] = {}

    def letter(i: int) -> Any:
        b = cache.get(i)
        if b is None:
            b = buddy.bddtrue
            for v, on in zip(bvars, letters[i], strict=False):
                b = b & (v if on else -v)
            cache[i] = b
        return b

    w = spot.twa_word(aut.get_dict())
    for i in prefix:
        w.prefix.append(letter(i))
    for i in loop:
        w.cycle.append(letter(i))
    return not bool(aut.intersects(w.as_automaton()))


def is_valid(f: Formula) -> bool:
    """Return whether every infinite word satisfies ``f`` (a conjunction: every conjunct)."""
    require()
    if f.op == "and":
        return all(is_valid(g) for g in f.args)
    return bool(_negated_automaton(f).is_empty())


def is_unsatisfiable(f: Formula) -> bool:
    """Return whether no infinite word satisfies ``f`` (translated once per formula)."""
    require()
    return _unsatisfiable(f)


@functools.lru_cache(maxsize=512)
def _unsatisfiable(f: Formula) -> bool:
    # a generalized Büchi automaton, little simplification: emptiness needs no more, and
    # FG b & GF !(F u1 & ... & F u16) then takes milliseconds, not the 43 s of a
    # degeneralized ("Buchi") or the 145 s of a fully simplified translation
    return bool(spot.translate(_formula(to_spot(f)), "low", "any").is_empty())
