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

from ltlreact.errors import LtlreactError

__all__ = ["Condition", "compile_condition", "condition_names"]

Condition = Callable[[Mapping[str, bool]], bool]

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


class _Parser:
    def __init__(self, text: str) -> None:
        self.text = text
        self.toks = _tokens(text)
        self.i = 0

    def peek(self) -> str | None:
        return self.toks[self.i] if self.i < len(self.toks) else None

    def take(self) -> str:
        tok = self.peek()
        if tok is None:
            raise LtlreactError(f"condition {self.text!r} ends early",
                                hint="check the parentheses")
        self.i += 1
        return tok

    def parse(self) -> Condition:
        f = self.equiv()
        if self.peek() is not None:
            raise LtlreactError(f"condition {self.text!r}: unexpected {self.peek()!r}",
                                hint="check the operators")
        return f

    def equiv(self) -> Condition:
        left = self.implies()
        while self.peek() in ("<->", "xor", "^"):
            op = self.take()
            right = self.implies()
            if op == "<->":
                left = (lambda a, b: lambda v: a(v) == b(v))(left, right)
            else:
                left = (lambda a, b: lambda v: a(v) != b(v))(left, right)
        return left

    def implies(self) -> Condition:
        left = self.disj()
        if self.peek() == "->":
            self.take()
            right = self.implies()
            return lambda v: (not left(v)) or right(v)
        return left

    def disj(self) -> Condition:
        parts = [self.conj()]
        while self.peek() == "|":
            self.take()
            parts.append(self.conj())
        if len(parts) == 1:
            return parts[0]
        return lambda v: any(p(v) for p in parts)

    def conj(self) -> Condition:
        parts = [self.unary()]
        while self.peek() == "&":
            self.take()
            parts.append(self.unary())
        if len(parts) == 1:
            return parts[0]
        return lambda v: all(p(v) for p in parts)

    def unary(self) -> Condition:
        tok = self.take()
        if tok in ("!", "~"):
            inner = self.unary()
            return lambda v: not inner(v)
        if tok == "(":
            inner = self.equiv()
            if self.take() != ")":
                raise LtlreactError(f"condition {self.text!r}: missing ')'",
                                    hint="check the parentheses")
            return inner
        if tok in ("1", "true"):
            return lambda v: True
        if tok in ("0", "false"):
            return lambda v: False
        if not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", tok):
            raise LtlreactError(f"condition {self.text!r}: unexpected {tok!r}",
                                hint="a condition uses sensor names and Boolean operators")
        name = tok

        def read(v: Mapping[str, bool]) -> bool:
            try:
                return bool(v[name])
            except KeyError:
                raise LtlreactError(f"condition reads sensor {name!r}, which has no value",
                                    hint="declare the sensor under `sensors:`") from None
        return read


def compile_condition(text: str) -> Condition:
    """Return a function from sensor values to the truth of ``text``."""
    return _Parser(text).parse()


def condition_names(text: str) -> frozenset[str]:
    """Return the sensor names ``text`` reads."""
    return frozenset(t for t in _tokens(text)
                     if re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", t)
                     and t not in ("xor", "true", "false"))
