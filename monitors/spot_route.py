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

**Parts** (:func:`satisfies` with ``method="parts"``, the default for a
formula of more than :data:`PARTS_ABOVE` temporal operators, e.g. a query of
sixteen ``F`` conjuncts): the negation of the whole formula is never
translated. The formula is cut, bottom-up, into parts of at most
:data:`PART_TEMPORAL` temporal operators; each inner part ``g`` gets a
fresh atom whose value at every position ``i`` of the lasso is Spot's
verdict on the suffix from ``i``, read off one product of ``aut(!g)`` with
the lasso's finite structure entered at every position (:func:`part_values`:
Spot's SCC decomposition, ``spot.scc_info``, of that product; a position
satisfies ``g`` iff no accepting SCC is reachable from it). The truth of a
formula at ``i`` depends only on the truth of its subformulas at ``i`` and
after, so the formula with its parts replaced by their atoms has the same
verdict; the last, top part is then checked as above. Each product has the
part's small automaton times the lasso; for a stutter-invariant part the
lasso's runs of equal letters are one position each (a suffix from inside
a run is stutter-equivalent to the suffix from its start).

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

from monitors.bounds import NotFinished
from monitors.errors import MonitorError
from monitors.lasso import Word
from monitors.ltl import Formula, ap, to_spot

__all__ = ["available", "require", "spot_version", "compress", "satisfies", "is_valid",
           "is_unsatisfiable", "part_values", "METHODS", "PARTS_ABOVE", "PART_TEMPORAL"]

#: How :func:`satisfies` checks one formula: the automaton of its whole negation,
#: its parts (see the module docstring), or ``auto`` (parts above :data:`PARTS_ABOVE`).
METHODS = ("auto", "whole", "parts")
#: ``auto`` checks a formula of more temporal operators than this by its parts.
PARTS_ABOVE = 8
#: The most temporal operators of one part.
PART_TEMPORAL = 4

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


def satisfies(f: Formula, word: Word, *, memo: dict[Formula, bool] | None = None,
              method: str = "auto", max_states: int | None = None,
              part_temporal: int = PART_TEMPORAL) -> bool:
    """Return Spot's verdict: whether the lasso ``word`` satisfies ``f``.

    A conjunction is decided conjunct by conjunct (first failing one stops).
    ``memo`` keeps the verdicts found on this ``word`` (pass the same dict for
    the same word only), so Phi after its queries costs nothing. ``method``:
    one of :data:`METHODS`. ``max_states``: raise
    :class:`~monitors.bounds.NotFinished` instead of building a product of
    more states (automaton states times lasso positions).
    """
    require()
    if method not in METHODS:
        raise MonitorError(f"unknown Spot-route method {method!r}",
                           hint=f"use one of {', '.join(METHODS)}")
    if word.loop_start is None:
        raise MonitorError("Spot's route needs a lasso word")
    if memo is not None and f in memo:
        return memo[f]
    if f.op == "and":
        verdict = all(satisfies(g, word, memo=memo, method=method, max_states=max_states,
                                part_temporal=part_temporal) for g in f.args)
    elif method == "parts" or (method == "auto" and _temporal(f) > PARTS_ABOVE):
        top, parted = _split(f, word, max_states, part_temporal)
        verdict = _satisfies_one(top, parted, max_states)
    else:
        verdict = _satisfies_one(f, word, max_states)
    if memo is not None:
        memo[f] = verdict
    return verdict


def _temporal(f: Formula) -> int:
    """Return the number of temporal operators of ``f`` (shared subformulas once)."""
    return sum(1 for g in f.subformulas() if g.op in _TEMPORAL)


_TEMPORAL = frozenset(("X", "F", "G", "U", "W", "R", "M"))


def _split(f: Formula, word: Word, max_states: int | None,
           part_temporal: int) -> tuple[Formula, Word]:
    """Return ``f`` with its inner parts replaced by fresh atoms, and the word with them.

    Bottom-up: a node keeps its rebuilt children while it has at most
    ``part_temporal`` temporal operators; past that, each child with a
    temporal operator becomes a part, evaluated at every position of the
    lasso (:func:`part_values`) and replaced by a fresh atom.
    """
    if part_temporal < 1:
        raise MonitorError(f"part_temporal must be >= 1, got {part_temporal}")
    values = dict(word.values)
    taken = set(values) | set(f.atoms())
    fresh: dict[Formula, Formula] = {}  # a part -> its atom
    new: dict[Formula, Formula] = {}
    count: dict[Formula, int] = {}  # temporal operators of the rebuilt node (as a tree)
    current = word

    def atom_for(part: Formula) -> Formula:
        nonlocal current
        got = fresh.get(part)
        if got is None:
            name = f"_part{len(fresh)}"
            while name in taken:
                name = "_" + name
            taken.add(name)
            values[name] = part_values(part, current, max_states)
            current = Word(word.n, word.loop_start, values)
            got = fresh[part] = ap(name)
            count[got] = 0
        return got

    for g in f.subformulas():
        args = tuple(new[a] for a in g.args)
        own = 1 if g.op in _TEMPORAL else 0
        total = own + sum(count[a] for a in args)
        if total > part_temporal:
            args = tuple(atom_for(a) if count[a] else a for a in args)
            total = own
        h = Formula(g.op, args, g.name)
        new[g] = h
        count[h] = total
    return new[f], current


def part_values(g: Formula, word: Word, max_states: int | None = None) -> NDArray[np.bool_]:
    """Return, per position ``i`` of the lasso ``word``, Spot's verdict on its suffix from ``i``.

    One product of ``aut(!g)`` with the lasso entered at every position (a
    fresh initial state leads to position ``i`` with the automaton's initial
    state, for every ``i``); ``spot.scc_info`` numbers its SCCs in reverse
    topological order, so one pass finds the SCCs that reach an accepting
    one, and position ``i`` satisfies ``g`` iff its entry reaches none. For a
    stutter-invariant ``g`` each run of equal letters (not across the loop's
    start) is one position.
    """
    require()
    k = word.loop_start
    if k is None:
        raise MonitorError("Spot's route needs a lasso word")
    aut = _negated_automaton(g)
    acc = aut.acc()
    if not (acc.is_generalized_buchi() or acc.is_t() or acc.is_f()):  # pragma: no cover
        raise MonitorError(f"Spot's automaton of the negation of {to_spot(g)} has "
                           f"acceptance {aut.get_acceptance()}, not generalized Büchi")
    atoms = sorted(g.atoms())
    n = word.n
    ids, letters = _letters([word.atom(a) for a in atoms], n)
    # the positions of the product: one per run of equal letters when g is stutter-invariant
    if _stutter_invariant(g):
        start = np.ones(n, dtype=np.bool_)
        start[1:] = ids[1:] != ids[:-1]
        start[k] = True
        block = np.cumsum(start) - 1
        heads = np.nonzero(start)[0]
    else:
        block = np.arange(n)
        heads = np.arange(n)
    m = len(heads)
    loop_block = int(block[k])
    ns = aut.num_states()
    if max_states is not None and ns * m > max_states:
        raise NotFinished(f"the product of the automaton of !({_show(g)}) ({ns} states) with "
                          f"the lasso ({m} positions) would have {ns * m:,} states, over the "
                          f"bound of {max_states:,}")
    bvars = [buddy.bdd_ithvar(aut.register_ap(a)) for a in atoms]
    letter_bdds = []
    for row in letters:
        b = buddy.bddtrue
        for v, on in zip(bvars, row, strict=False):
            b = b & (v if on else -v)
        letter_bdds.append(b)
    edges = [[(e.dst, e.cond, e.acc) for e in aut.out(q)] for q in range(ns)]
    fits: dict[tuple[int, int, int], bool] = {}
    prod = spot.make_twa_graph(aut.get_dict())
    prod.copy_acceptance_of(aut)
    prod.new_states(ns * m + 1)
    entry = ns * m
    q0 = aut.get_init_state_number()
    for b in range(m):
        lid = int(ids[heads[b]])
        nxt = b + 1 if b + 1 < m else loop_block
        for q in range(ns):
            for j, (dst, cond, acc) in enumerate(edges[q]):
                key = (lid, q, j)
                ok = fits.get(key)
                if ok is None:
                    ok = fits[key] = (letter_bdds[lid] & cond) != buddy.bddfalse
                if ok:
                    prod.new_edge(b * ns + q, nxt * ns + dst, buddy.bddtrue, acc)
        prod.new_edge(entry, b * ns + q0, buddy.bddtrue)
    prod.set_init_state(entry)
    si = spot.scc_info(prod)
    reach = [False] * si.scc_count()
    for c in range(si.scc_count()):
        reach[c] = bool(si.is_accepting_scc(c)) or any(reach[d] for d in si.succ(c))
    sat = np.array([not reach[si.scc_of(b * ns + q0)] for b in range(m)], dtype=np.bool_)
    return sat[block]


def _show(g: Formula, width: int = 80) -> str:
    text = str(g)
    return text if len(text) <= width else text[: width - 3] + "..."


def _satisfies_one(f: Formula, word: Word, max_states: int | None = None) -> bool:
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
    size = aut.num_states() * (len(prefix) + len(loop))
    if max_states is not None and size > max_states:
        raise NotFinished(f"the product of the automaton of !({_show(f)}) "
                          f"({aut.num_states()} states) with the lasso ({len(prefix)} + "
                          f"{len(loop)} letters) would have {size:,} states, over the bound "
                          f"of {max_states:,}")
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
