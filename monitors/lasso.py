"""Route (b): LTL on ultimately periodic words, without automata or Spot.

A :class:`Word` has positions ``0..n-1``; with ``loop_start = k`` it stands
for the infinite word ``w_0 .. w_{k-1} (w_k .. w_{n-1})^omega`` (the successor
of ``n-1`` is ``k``); with ``loop_start = None`` it is a finite word, read with
the finite-trace (LTLf) semantics: ``X`` at the last position is false, ``U``
and ``F`` need their witness inside the word, ``G`` and ``W`` range over the
rest of the word.

:func:`evaluate` computes the truth value of every subformula at every
position, bottom-up. The fixpoint of a temporal operator on a lasso is taken in
closed form: on the word unrolled to ``n + (n - k)`` positions (one extra lap
of the loop), every loop position sees each loop position within the window
that follows it, so ``a U b`` holds at ``i < n`` exactly when the next ``b`` at
or after ``i`` comes no later than the next ``!a`` (both found by one
backward running minimum). :func:`evaluate_fixpoint` computes the same values
by explicit fixpoint iteration (two backward passes around the loop, one over
the prefix), position by position; the tests check the two against each other
and against Spot.

>>> w = Word.from_letters([{"a"}, {"b"}, set()], loop_start=1, atoms=["a", "b"])
>>> holds(parse("a & X b & G F b"), w), holds(parse("F G !b"), w)
(True, False)
"""

from __future__ import annotations

import time
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from monitors.bounds import NotFinished
from monitors.errors import MonitorError
from monitors.ltl import Formula, parse

__all__ = ["Word", "evaluate", "evaluate_fixpoint", "holds", "next_true"]

BoolArray = NDArray[np.bool_]


@dataclass(frozen=True, eq=False)
class Word:
    """An ultimately periodic (or finite) word: one Boolean array per atom."""

    n: int
    loop_start: int | None
    values: Mapping[str, BoolArray] = field(repr=False)

    def __post_init__(self) -> None:
        if self.n < 1:
            raise MonitorError("a word needs at least one position")
        if self.loop_start is not None and not 0 <= self.loop_start < self.n:
            raise MonitorError(f"loop start {self.loop_start} is not in 0..{self.n - 1}")
        for name, arr in self.values.items():
            if arr.shape != (self.n,) or arr.dtype != np.bool_:
                raise MonitorError(f"atom {name}: expected a bool array of length {self.n}")
            arr.setflags(write=False)

    @classmethod
    def from_letters(cls, letters: Sequence[Iterable[str]], loop_start: int | None,
                     atoms: Iterable[str]) -> Word:
        """Return the word whose position ``i`` makes exactly ``letters[i]`` true."""
        sets = [frozenset(x) for x in letters]
        values = {a: np.array([a in s for s in sets], dtype=np.bool_) for a in atoms}
        return cls(len(sets), loop_start, values)

    def atom(self, name: str) -> BoolArray:
        """Return the values of atom ``name`` (an atom the word lacks is an error)."""
        try:
            return self.values[name]
        except KeyError:
            raise MonitorError(f"the word has no valuation for atom {name!r}",
                               hint="every letter must value every atom") from None

    def successor(self, i: int) -> int | None:
        """Return the position after ``i`` (None past the end of a finite word)."""
        if i + 1 < self.n:
            return i + 1
        return self.loop_start

    @property
    def unrolled(self) -> int:
        """Return the length of the window used for temporal operators."""
        return self.n if self.loop_start is None else 2 * self.n - self.loop_start


def _extend(word: Word, a: BoolArray) -> BoolArray:
    if word.loop_start is None:
        return a
    return np.concatenate((a, a[word.loop_start:]))


def next_true(mask: BoolArray) -> NDArray[np.int64]:
    """Return, per index ``i``, the least ``j >= i`` with ``mask[j]`` (``len(mask)`` if none).

    >>> next_true(np.array([False, True, False, False])).tolist()
    [1, 1, 4, 4]
    """
    n = len(mask)
    idx = np.where(mask, np.arange(n, dtype=np.int64), np.int64(n))
    return np.minimum.accumulate(idx[::-1])[::-1]


def _until(word: Word, a: BoolArray, b: BoolArray, weak: bool) -> BoolArray:
    ea, eb = _extend(word, a), _extend(word, b)
    nb = next_true(eb)[: word.n]
    na = next_true(~ea)[: word.n]
    end = len(ea)
    strong = (nb < end) & (nb <= na)
    if weak:
        return strong | (na == end)
    return strong


def evaluate(f: Formula, word: Word, *, deadline: float | None = None,
             known: Mapping[Formula, BoolArray] | None = None) -> dict[Formula, BoolArray]:
    """Return the value of every subformula of ``f`` at every position of ``word``.

    ``deadline`` (a :func:`time.monotonic` instant): raise
    :class:`~monitors.bounds.NotFinished` when it passes (checked between
    subformulas, each one array operation). ``known``: values already
    computed on this word, reused.
    """
    val: dict[Formula, BoolArray] = dict(known) if known else {}
    n = word.n
    for g in f.subformulas():
        if g in val:
            continue
        if deadline is not None and time.monotonic() > deadline:
            raise NotFinished(f"the own evaluator ran past its time bound at subformula "
                              f"{_short(g)} (on a lasso of {n} positions)")
        op = g.op
        args = [val[a] for a in g.args]
        if op == "ap":
            r = word.atom(g.name)
        elif op == "true":
            r = np.ones(n, dtype=np.bool_)
        elif op == "false":
            r = np.zeros(n, dtype=np.bool_)
        elif op == "not":
            r = ~args[0]
        elif op == "and":
            r = np.logical_and.reduce(args)
        elif op == "or":
            r = np.logical_or.reduce(args)
        elif op == "implies":
            r = ~args[0] | args[1]
        elif op == "equiv":
            r = args[0] == args[1]
        elif op == "xor":
            r = args[0] != args[1]
        elif op == "X":
            a = args[0]
            last = a[word.loop_start] if word.loop_start is not None else False
            r = np.concatenate((a[1:], np.array([last], dtype=np.bool_)))
        elif op == "F":
            r = _until(word, np.ones(n, dtype=np.bool_), args[0], weak=False)
        elif op == "G":
            r = _until(word, args[0], np.zeros(n, dtype=np.bool_), weak=True)
        elif op == "U":
            r = _until(word, args[0], args[1], weak=False)
        elif op == "W":
            r = _until(word, args[0], args[1], weak=True)
        elif op == "R":  # a R b == b W (a & b)
            r = _until(word, args[1], args[0] & args[1], weak=True)
        elif op == "M":  # a M b == b U (a & b)
            r = _until(word, args[1], args[0] & args[1], weak=False)
        else:  # pragma: no cover - the parser builds no other node
            raise MonitorError(f"unknown operator {op!r}")
        r.setflags(write=False)
        val[g] = r
    return val


def _short(g: Formula, width: int = 80) -> str:
    text = str(g)
    return text if len(text) <= width else text[: width - 3] + "..."


def holds(f: Formula | str, word: Word) -> bool:
    """Return whether ``word`` (from position 0) satisfies ``f``."""
    g = parse(f) if isinstance(f, str) else f
    return bool(evaluate(g, word)[g][0])


def evaluate_fixpoint(f: Formula, word: Word) -> dict[Formula, list[bool]]:
    """Return the same values as :func:`evaluate`, by explicit fixpoint iteration.

    Slow (pure Python, position by position); the reference the tests use.
    """
    n, k = word.n, word.loop_start
    val: dict[Formula, list[bool]] = {}
    for g in f.subformulas():
        op = g.op
        args = [val[a] for a in g.args]
        if op == "ap":
            r = [bool(x) for x in word.atom(g.name)]
        elif op in ("true", "false"):
            r = [op == "true"] * n
        elif op == "not":
            r = [not x for x in args[0]]
        elif op == "and":
            r = [all(c) for c in zip(*args, strict=False)]
        elif op == "or":
            r = [any(c) for c in zip(*args, strict=False)]
        elif op == "implies":
            r = [(not x) or y for x, y in zip(*args, strict=False)]
        elif op == "equiv":
            r = [x == y for x, y in zip(*args, strict=False)]
        elif op == "xor":
            r = [x != y for x, y in zip(*args, strict=False)]
        elif op == "X":
            r = [args[0][s] if (s := word.successor(i)) is not None else False
                 for i in range(n)]
        else:
            if op == "F":
                hold, stop, least = [True] * n, args[0], True
            elif op == "G":
                hold, stop, least = args[0], [False] * n, False
            elif op in ("U", "W"):
                hold, stop, least = args[0], args[1], op == "U"
            else:  # R, M: b W/U (a & b)
                hold = args[1]
                stop = [x and y for x, y in zip(*args, strict=False)]
                least = op == "M"
            r = _fixpoint(n, k, hold, stop, least)
        val[g] = r
    return val


def _fixpoint(n: int, k: int | None, hold: list[bool], stop: list[bool],
              least: bool) -> list[bool]:
    """Solve ``x_i = stop_i or (hold_i and x_succ(i))`` (least or greatest solution)."""
    x = [False] * n
    if k is None:
        nxt = not least  # past the end of a finite word: U fails, W holds
        for i in range(n - 1, -1, -1):
            x[i] = stop[i] or (hold[i] and nxt)
            nxt = x[i]
        return x
    nxt = not least  # the approximation of x_k: bottom or top
    for _ in range(2):  # two laps around the loop reach the fixpoint
        for i in range(n - 1, k - 1, -1):
            x[i] = stop[i] or (hold[i] and nxt)
            nxt = x[i]
    for i in range(k - 1, -1, -1):
        x[i] = stop[i] or (hold[i] and nxt)
        nxt = x[i]
    return x
