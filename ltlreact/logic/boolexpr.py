"""Evaluate a query's Boolean condition ``psi`` on sensor values.

The manager's ``update_flags`` (Singh & Saha, Algorithm 1, lines 23-32) reads
``omega^e_{p,k}`` at every step; compiling each condition once into a
closure keeps that cheap. The grammar is Spot's Boolean syntax as
:func:`ltlreact.logic.spot_adapter.parse` prints it (``! & | -> <-> xor``,
``1``/``0``/``true``/``false``, parentheses).

>>> f = compile_condition("(b1 & b2) | (!intrusion & (b1 | b2))")
>>> f({"b1": True, "b2": False, "intrusion": False})
True
>>> f({"b1": True, "b2": False, "intrusion": True})
False
>>> sorted(condition_names("b1 -> !(b2 xor b3)"))
['b1', 'b2', 'b3']
"""

from __future__ import annotations

import re
from collections.abc import Callable, Mapping
from typing import Generic, Protocol, TypeVar

from ltlreact.errors import LtlreactError

__all__ = ["Algebra", "Condition", "Parser", "compile_condition", "condition_names"]

Condition = Callable[[Mapping[str, bool]], bool]

_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
_TOKEN = re.compile(r"\s*(<->|->|xor\b|[!&|()^~]|\"[^\"]+\"|[A-Za-z_][A-Za-z0-9_]*|\d+)")


def _tokens(text: str) -> list[str]:
    out: list[str] = []
    pos = 0
    text = text.rstrip()
    while pos < len(text):
        m = _TOKEN.match(text, pos)
        if m is None:
            raise LtlreactError(f"condition {text!r}: cannot read {text[pos:]!r} at {pos}",
                                hint="a condition uses sensor names, !, &, |, ->, <->, xor")
        tok = m.group(1)
        out.append(tok.strip('"'))
        pos = m.end()
    return out


T = TypeVar("T")


class Algebra(Protocol[T]):
    """What a condition is built into: closures here, BDD nodes in :mod:`ltlreact.logic.bdd`."""

    #: the hint of an error about an unknown name
    names_hint: str

    def const(self, value: bool) -> T: ...

    def var(self, name: str) -> T | None: ...   # None: not a name of this algebra

    def not_(self, a: T) -> T: ...

    def all_(self, parts: list[T]) -> T: ...

    def any_(self, parts: list[T]) -> T: ...

    def iff(self, a: T, b: T) -> T: ...


class Parser(Generic[T]):
    """Recursive descent over the grammar above, building into an :class:`Algebra`."""

    def __init__(self, text: str, algebra: Algebra[T]) -> None:
        self.text = text
        self.toks = _tokens(text)
        self.i = 0
        self.a = algebra

    def peek(self) -> str | None:
        return self.toks[self.i] if self.i < len(self.toks) else None

    def take(self) -> str:
        tok = self.peek()
        if tok is None:
            raise LtlreactError(f"condition {self.text!r} ends early",
                                hint="check the parentheses")
        self.i += 1
        return tok

    def parse(self) -> T:
        f = self.equiv()
        if self.peek() is not None:
            raise LtlreactError(f"condition {self.text!r}: unexpected {self.peek()!r}",
                                hint="check the operators")
        return f

    def equiv(self) -> T:
        left = self.implies()
        while self.peek() in ("<->", "xor", "^"):
            op = self.take()
            left = self.a.iff(left, self.implies())
            if op != "<->":
                left = self.a.not_(left)
        return left

    def implies(self) -> T:
        left = self.disj()
        if self.peek() == "->":
            self.take()
            return self.a.any_([self.a.not_(left), self.implies()])
        return left

    def disj(self) -> T:
        parts = [self.conj()]
        while self.peek() == "|":
            self.take()
            parts.append(self.conj())
        return parts[0] if len(parts) == 1 else self.a.any_(parts)

    def conj(self) -> T:
        parts = [self.unary()]
        while self.peek() == "&":
            self.take()
            parts.append(self.unary())
        return parts[0] if len(parts) == 1 else self.a.all_(parts)

    def unary(self) -> T:
        tok = self.take()
        if tok in ("!", "~"):
            return self.a.not_(self.unary())
        if tok == "(":
            inner = self.equiv()
            if self.take() != ")":
                raise LtlreactError(f"condition {self.text!r}: missing ')'",
                                    hint="check the parentheses")
            return inner
        if tok in ("1", "true"):
            return self.a.const(True)
        if tok in ("0", "false"):
            return self.a.const(False)
        got = self.a.var(tok) if _NAME.fullmatch(tok) else None
        if got is None:
            raise LtlreactError(f"condition {self.text!r}: unexpected {tok!r}",
                                hint=self.a.names_hint)
        return got


class _Closures:
    """Conditions as closures over sensor values (what the manager evaluates each step)."""

    names_hint = "a condition uses sensor names and Boolean operators"

    def const(self, value: bool) -> Condition:
        return lambda v: value

    def var(self, name: str) -> Condition:
        def read(v: Mapping[str, bool]) -> bool:
            try:
                return bool(v[name])
            except KeyError:
                raise LtlreactError(f"condition reads sensor {name!r}, which has no value",
                                    hint="declare the sensor under `sensors:`") from None
        return read

    def not_(self, a: Condition) -> Condition:
        return lambda v: not a(v)

    def all_(self, parts: list[Condition]) -> Condition:
        return lambda v: all(p(v) for p in parts)

    def any_(self, parts: list[Condition]) -> Condition:
        return lambda v: any(p(v) for p in parts)

    def iff(self, a: Condition, b: Condition) -> Condition:
        return lambda v: a(v) == b(v)


def compile_condition(text: str) -> Condition:
    """Return a function from sensor values to the truth of ``text``."""
    return Parser(text, _Closures()).parse()


def condition_names(text: str) -> frozenset[str]:
    """Return the sensor names ``text`` reads."""
    return frozenset(t for t in _tokens(text)
                     if re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", t)
                     and t not in ("xor", "true", "false"))
